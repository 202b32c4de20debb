"""Gain-scheduled PI baseline: the industry-standard full-load controller.

A collective-pitch PI controller on the generator-speed error, scheduled on
the blade pitch, with constant generator torque (or, as an option, constant
power) above rated. It is tuned by pole placement on our own linearisation of
the same rotor-performance table the MRC design uses, with the rule of NREL's
ROSCO toolbox (Abbas et al., "A reference open-source controller for fixed and
floating offshore wind turbines", Wind Energ. Sci. 7, 53-73, 2022; ROSCO's
NREL 5 MW tuning uses ``omega_pc = 0.6 rad/s``, ``zeta_pc = 0.7``). The code
here is our own; only the rule is ROSCO's. Below rated wind the torque falls
back on the NREL 5 MW baseline's region-2 / 2.5 law (:class:`PIBaseline`,
``partial_load``), so that a lull does not stall the rotor.

Derivation (our sign convention)
--------------------------------
The stiff drive train (:class:`wtmrc.models.OneMassModel`) with constant
generator torque, linearised at a full-load operating point
``(v_0, omega_r0, beta_0)`` and frozen there, is

.. math:: \\dot{\\delta\\omega_r} = A\\,\\delta\\omega_r + B_\\beta\\,\\delta\\beta,
          \\qquad A = \\frac{\\partial T_r/\\partial\\omega_r}{J},
          \\quad B_\\beta = \\frac{\\partial T_r/\\partial\\beta}{J},

with ``J = J_r + n_G**2 J_g`` the drive-train inertia referred to the rotor
(both partials are negative in full load). The controller measures the
generator speed ``omega_g = n_G omega_r`` and acts on the error

.. math:: e = \\omega_{g,\\mathrm{ref}} - \\omega_g = -n_G\\,\\delta\\omega_r
          \\quad(\\text{reference minus measurement, rad/s}),

.. math:: \\beta = \\beta_I + K_P\\,e, \\qquad \\dot\\beta_I = K_I\\,e .

(the integral gain sits inside the integral, as in ROSCO, so a change of the
scheduled gain does not make the pitch jump). Then ``delta beta = K_P e +
K_I int e dt`` and, differentiating the plant once,

.. math:: \\ddot{\\delta\\omega_r} = (A - n_G B_\\beta K_P)\\,\\dot{\\delta\\omega_r}
          - n_G B_\\beta K_I\\,\\delta\\omega_r ,

so the characteristic polynomial of the frozen closed loop is

.. math:: s^2 + (n_G B_\\beta K_P - A)\\,s + n_G B_\\beta K_I .

Matching it to ``s**2 + 2 zeta omega_n s + omega_n**2`` gives ROSCO's rule

.. math:: K_P = \\frac{2\\zeta\\omega_n + A}{n_G B_\\beta}, \\qquad
          K_I = \\frac{\\omega_n^2}{n_G B_\\beta} .

Sign convention: with ``e = omega_g,ref - omega_g`` and ``B_beta < 0`` both
gains are **negative** (an overspeed, ``e < 0``, pitches towards feather),
which is also how ROSCO's ``DISCON.IN`` lists ``PC_GS_KP`` and ``PC_GS_KI``.
Units, as ROSCO states them: ``K_P`` in s (rad of pitch per rad/s of generator
speed), ``K_I`` dimensionless (rad of pitch per rad of integrated generator
speed). ``K_P < 0`` needs ``2 zeta omega_n + A > 0``, i.e. the aerodynamic
damping ``-A`` below ``2 zeta omega_n = 0.84 rad/s``; it is 0.05 to 0.53 rad/s
over the NREL 5 MW full-load region.

The gains are computed at the steady states of a wind-speed grid and scheduled
on the pitch of those steady states (the pitch is a monotonic function of the
wind speed in full load); between grid points they are interpolated linearly,
outside the grid the end values are held (as ROSCO does).

Constant power: with ``T_g = P / omega_g`` the torque falls when the speed
rises, ``d T_g / d omega_r = -n_G T_g0 / omega_g0``, which adds
``+ n_G**2 T_g0 / (J omega_g0) = n_G T_g0 / (J omega_r0)`` (about
+0.075 1/s at rated) to ``A``. ROSCO tunes on the constant-torque plant in
either mode; so does :func:`tune_pitch_pi`.
:meth:`PIGainSchedule.closed_loop_poles` reports where the poles then are.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ._validation import as_vector, check_finite, check_in_range, check_increasing, check_positive
from .turbine import Aerodynamics, TurbineParameters, full_load_range, steady_state

__all__ = [
    "OMEGA_N",
    "ZETA",
    "TORQUE_MODES",
    "DEFAULT_SCHEDULE_WIND_SPEEDS",
    "PIGainSchedule",
    "tune_pitch_pi",
    "pi_gains",
    "PIBaseline",
    "optimal_mode_constant",
    "elastic_closed_loop_poles",
    "open_loop_drive_train_mode",
    "mrc_closed_loop_poles",
    "drive_train_damping",
    "SCHEDULE_VARIABLES",
    "SCHEDULE_FITS",
    "BASELINES",
    "BASELINE_OPTIONS",
    "baseline_controller",
    "partial_load_torque",
    "DERATING_BAND",
    "derated_torque_reference",
]

#: Closed-loop natural frequency of ROSCO's NREL 5 MW pitch loop, rad/s.
OMEGA_N = 0.6
#: Closed-loop damping ratio of ROSCO's NREL 5 MW pitch loop.
ZETA = 0.7
#: Generator-torque laws above rated.
TORQUE_MODES = ("constant_torque", "constant_power")
#: How :func:`tune_pitch_pi` computes the gains: exactly at each point, or ROSCO's straight-line fit in wind speed.
SCHEDULE_FITS = ("exact", "linear")
#: Wind speeds (m/s) of the operating points the schedule is tuned at:
#: 12 to 25 m/s in 0.5 m/s steps. ROSCO starts 0.5 m/s above rated; 12 m/s is
#: 0.55 m/s above this table's rated wind speed (11.45 m/s).
DEFAULT_SCHEDULE_WIND_SPEEDS = tuple(12.0 + 0.5 * k for k in range(27))


def pi_gains(A, B_beta, n_G, omega_n: float = OMEGA_N, zeta: float = ZETA, *, allow_positive_kp: bool = False):
    """ROSCO's pole-placement rule for the frozen 1-DOF loop (see the module docstring).

    Parameters
    ----------
    A : float or array_like
        ``(dT_r/domega_r) / J`` in 1/s.
    B_beta : float or array_like
        ``(dT_r/dbeta) / J`` in 1/s^2 (rad/s per s per rad); must be nonzero.
    n_G : float
        Gear ratio (generator speed per rotor speed).
    omega_n, zeta : float
        Desired natural frequency (rad/s) and damping ratio of the closed loop.

    Returns
    -------
    (K_P, K_I)
        ``K_P = (2 zeta omega_n + A) / (n_G B_beta)`` in s and
        ``K_I = omega_n**2 / (n_G B_beta)`` (dimensionless), for the error
        ``e = omega_g,ref - omega_g`` (rad/s) and pitch in rad.

    Raises
    ------
    ValueError
        If ``2 zeta omega_n`` does not exceed the aerodynamic damping ``-A`` at
        every point: ``K_P`` would change sign there (positive: an overspeed
        pitches towards stall), against the sign convention that both gains
        are negative. ``allow_positive_kp=True`` returns the gains anyway
        (ROSCO's rule does: with ROSCO's own IEA 15 MW inputs it gives
        ``K_P > 0`` on this table from about 22 m/s, and the poles are still
        placed where asked).
    """
    omega_n = check_positive("omega_n", omega_n)
    zeta = check_positive("zeta", zeta)
    n_G = check_positive("n_G", n_G)
    A = np.asarray(A, dtype=float)
    B = np.asarray(B_beta, dtype=float)
    if np.any(~np.isfinite(A)) or np.any(~np.isfinite(B)):
        raise ValueError("A and B_beta must be finite")
    if np.any(B == 0):
        raise ValueError("B_beta must be nonzero: the pitch has no effect on the rotor torque there")
    damping = -A  # aerodynamic damping of the frozen loop, 1/s
    if not allow_positive_kp and np.any(2.0 * zeta * omega_n <= damping):
        k = int(np.argmax(damping))
        raise ValueError(
            f"zeta = {zeta:g} with omega_n = {omega_n:g} rad/s gives 2 zeta omega_n = {2 * zeta * omega_n:.4g} 1/s, "
            f"not above the aerodynamic damping -A = {float(np.ravel(damping)[k]):.4g} 1/s: K_P would turn positive "
            f"(an overspeed would pitch towards stall); the smallest zeta for this omega_n is "
            f"{float(np.max(damping)) / (2 * omega_n):.4g} (exclusive)"
        )
    kp = (2.0 * zeta * omega_n + A) / (n_G * B)
    ki = omega_n**2 / (n_G * B)
    if kp.ndim == 0:
        return float(kp), float(ki)
    return kp, ki


@dataclass(frozen=True)
class PIGainSchedule:
    """Gain schedule of the pitch PI controller (arrays over the operating points).

    Attributes
    ----------
    wind_speed : ndarray
        Wind speeds of the operating points, m/s (increasing).
    pitch : ndarray
        Steady-state pitch at those points, rad (increasing): the scheduling variable.
    kp : ndarray
        Proportional gain, s (negative; see the module docstring for the sign).
    ki : ndarray
        Integral gain, dimensionless (negative).
    A, B_beta : ndarray
        The frozen 1-DOF linearisation, 1/s and 1/s^2.
    omega_n, zeta : float
        The closed-loop specification.
    n_G : float
        Gear ratio.
    J : float
        Drive-train inertia referred to the rotor, kg m^2.
    generator_torque : ndarray
        Steady-state generator torque (N m), for the constant-power poles.
    rotor_speed : ndarray
        Steady-state rotor speed (rad/s).
    fit : {"exact", "linear"}
        How the gains were computed from ``A`` and ``B_beta`` (:data:`SCHEDULE_FITS`): at each point
        (``"exact"``), or from straight lines fitted to them in wind speed (``"linear"``, ROSCO's);
        ``A`` and ``B_beta`` are the exact linearisation either way, so that :meth:`closed_loop_poles`
        shows where the fitted gains put the poles.
    """

    wind_speed: np.ndarray
    pitch: np.ndarray
    kp: np.ndarray
    ki: np.ndarray
    A: np.ndarray
    B_beta: np.ndarray
    omega_n: float
    zeta: float
    n_G: float
    J: float
    generator_torque: np.ndarray
    rotor_speed: np.ndarray
    fit: str = "exact"

    def __len__(self) -> int:
        return int(self.pitch.size)

    def gains(self, pitch):
        """``(K_P, K_I)`` at a pitch (rad): linear interpolation, end values held outside."""
        kp = np.interp(pitch, self.pitch, self.kp)
        ki = np.interp(pitch, self.pitch, self.ki)
        if np.ndim(kp) == 0:
            return float(kp), float(ki)
        return kp, ki

    def closed_loop_matrices(self, torque_mode: str = "constant_torque") -> np.ndarray:
        """Frozen closed-loop matrices, shape ``(N, 2, 2)``, state ``[delta omega_r, beta_I]``.

        ``d/dt delta omega_r = (A - n_G B K_P) delta omega_r + B beta_I``,
        ``d/dt beta_I = -n_G K_I delta omega_r``; with ``torque_mode =
        "constant_power"`` the torque law's ``+ n_G T_g0 / (J omega_r0)`` is
        added to ``A``.
        """
        if torque_mode not in TORQUE_MODES:
            raise ValueError(f"torque_mode must be one of {TORQUE_MODES}, got {torque_mode!r}")
        A = self.A.copy()
        if torque_mode == "constant_power":
            A = A + self.n_G * self.generator_torque / (self.J * self.rotor_speed)
        n = self.n_G
        M = np.zeros((len(self), 2, 2))
        M[:, 0, 0] = A - n * self.B_beta * self.kp
        M[:, 0, 1] = self.B_beta
        M[:, 1, 0] = -n * self.ki
        return M

    def closed_loop_poles(self, torque_mode: str = "constant_torque") -> np.ndarray:
        """Eigenvalues of each frozen closed loop, shape ``(N, 2)`` (complex, rad/s).

        With ``"constant_torque"`` (the tuning plant) and ``fit="exact"`` they
        are ``-zeta omega_n +/- j omega_n sqrt(1 - zeta**2)`` at every point,
        to rounding; with ROSCO's ``fit="linear"`` only near the points where
        the fitted lines cross the exact ``A`` and ``B_beta``.
        """
        ev = np.linalg.eigvals(self.closed_loop_matrices(torque_mode))
        order = np.argsort(ev.imag, axis=1)
        return np.take_along_axis(ev, order, axis=1)

    def table_rows(self, wind_speeds=None) -> list[dict]:
        """Rows for a table: ``wind_speed``, ``pitch_deg``, ``kp``, ``ki``, ``A``, ``B_beta`` and the pole ``pole``.

        ``wind_speeds`` selects points of the schedule (default: all);
        ``pole`` is the upper closed-loop pole as text ``"re +/- im j"``.
        """
        poles = self.closed_loop_poles()
        rows = []
        for k in range(len(self)):
            v = float(self.wind_speed[k])
            if wind_speeds is not None and not any(abs(v - w) < 1e-9 for w in wind_speeds):
                continue
            pole = poles[k, 1]
            rows.append({
                "wind_speed": v, "pitch_deg": math.degrees(self.pitch[k]), "kp": float(self.kp[k]),
                "ki": float(self.ki[k]), "A": float(self.A[k]), "B_beta": float(self.B_beta[k]),
                "pole": f"{pole.real:.4f} +/- {abs(pole.imag):.4f}j",
            })
        return rows

    def as_json(self) -> dict:
        """The keys of ``wtmrc baseline --json``: ``pitch_rad``, ``kp`` (s), ``ki`` (-), and the rest.

        Gains are for the error ``e = omega_g,ref - omega_g`` in rad/s and pitch in rad.
        """
        return {
            "pitch_rad": [float(x) for x in self.pitch],
            "kp": [float(x) for x in self.kp],
            "ki": [float(x) for x in self.ki],
            "wind_speed": [float(x) for x in self.wind_speed],
            "omega_n": self.omega_n,
            "zeta": self.zeta,
            "error": "omega_g_ref - omega_g (rad/s, generator speed)",
            "units": {"pitch_rad": "rad", "kp": "s", "ki": "-", "wind_speed": "m/s"},
        }


def tune_pitch_pi(
    params: TurbineParameters,
    aero: Aerodynamics | None = None,
    *,
    wind_speeds=None,
    omega_n: float = OMEGA_N,
    zeta: float = ZETA,
    allow_positive_kp: bool = False,
    fit: str = "exact",
) -> PIGainSchedule:
    """Tune the gain-scheduled pitch PI by ROSCO's pole-placement rule.

    ``allow_positive_kp``: see :func:`pi_gains` (a turbine's own ROSCO inputs set it).

    ``fit`` (:data:`SCHEDULE_FITS`): ``"exact"`` (default, this package's
    schedule so far) places the poles exactly at every point; ``"linear"`` is
    ROSCO's tuning (``ROSCO_toolbox``, ``ControllerTypes.second_order_PI`` with
    ``linearize=True``): least-squares straight lines ``A(v)`` and
    ``B_beta(v)`` over the schedule's wind speeds, and the gains from those
    lines. The fit smooths the schedule; the poles then sit where the lines
    put them (:meth:`PIGainSchedule.closed_loop_poles`).

    At each wind speed the full-load steady state (:func:`wtmrc.turbine.steady_state`:
    rated speed, rated torque, pitch from the table) is linearised with
    :meth:`wtmrc.models.OneMassModel.jacobians` (the same spline derivatives the
    TS model uses), and :func:`pi_gains` places the poles of the frozen loop.

    Parameters
    ----------
    params : TurbineParameters
    aero : Aerodynamics, optional
        Default ``Aerodynamics(params)`` (the shipped NREL 5 MW table).
    wind_speeds : array_like, optional
        Operating points, m/s, strictly increasing, inside the full-load
        region; default :data:`DEFAULT_SCHEDULE_WIND_SPEEDS`.
    omega_n, zeta : float
        Closed-loop natural frequency (rad/s) and damping; default ROSCO's
        NREL 5 MW values 0.6 rad/s and 0.7.

    Returns
    -------
    PIGainSchedule

    Raises
    ------
    ValueError
        For a wind speed outside the full-load region, non-increasing wind
        speeds, or a pitch schedule that is not strictly increasing.
    """
    from .models import OneMassModel

    if not isinstance(params, TurbineParameters):
        raise ValueError(f"params must be a TurbineParameters, got {type(params).__name__}")
    omega_n = check_positive("omega_n", omega_n)
    zeta = check_positive("zeta", zeta)
    if fit not in SCHEDULE_FITS:
        raise ValueError(f"fit must be one of {SCHEDULE_FITS}, got {fit!r}")
    aero = aero if aero is not None else Aerodynamics(params)
    speeds = check_increasing(
        "wind_speeds", DEFAULT_SCHEDULE_WIND_SPEEDS if wind_speeds is None else wind_speeds, min_length=1
    )
    lo, hi = full_load_range(aero)
    for v in speeds:
        check_in_range("wind_speeds", v, lo, hi, unit="m/s (the full-load region of this table)")
    model = OneMassModel(params, aero)
    rows = []
    for v in speeds:
        op = steady_state(aero, float(v))
        A, B, _ = model.jacobians(*model.equilibrium(op))
        rows.append((op.pitch, A[0, 0], B[0, 0], op.generator_torque, op.rotor_speed))
    pitch, a, b, tg, wr = (np.array(col) for col in zip(*rows))
    if pitch.size > 1 and np.any(np.diff(pitch) <= 0):
        raise ValueError("the steady-state pitch is not strictly increasing over wind_speeds; cannot schedule on it")
    if fit not in SCHEDULE_FITS:
        raise ValueError(f"fit must be one of {SCHEDULE_FITS}, got {fit!r}")
    a_tune, b_tune = a, b
    if fit == "linear":
        if speeds.size < 2:
            raise ValueError(f"fit='linear' needs at least 2 wind speeds, got {speeds.size}")
        a_tune = np.polyval(np.polyfit(speeds, a, 1), speeds)
        b_tune = np.polyval(np.polyfit(speeds, b, 1), speeds)
    kp, ki = pi_gains(a_tune, b_tune, params.n_G, omega_n, zeta, allow_positive_kp=allow_positive_kp)
    return PIGainSchedule(
        wind_speed=speeds.copy(),
        pitch=pitch,
        kp=np.atleast_1d(kp),
        ki=np.atleast_1d(ki),
        A=a,
        B_beta=b,
        omega_n=omega_n,
        zeta=zeta,
        n_G=params.n_G,
        J=params.J_1DOF,
        generator_torque=tg,
        rotor_speed=wr,
        fit=fit,
    )


SCHEDULE_VARIABLES = ("pitch", "premise")


def elastic_closed_loop_poles(schedule: PIGainSchedule, params: TurbineParameters, aero: Aerodynamics | None = None,
                              *, speed_filter_tau: float | None = None, tau_T_g_act: float | None = None) -> np.ndarray:
    """Eigenvalues of the PI on the frozen elastic model, one row per schedule point.

    The plant is :class:`wtmrc.models.DriveTrainActuatorModel` (3-DOF drive
    train plus torque actuator) linearised at each operating point of the
    schedule, with constant torque demand; the PI acts on the generator speed
    (optionally through a first-order filter of time constant
    ``speed_filter_tau``). The tuning model is the stiff 1-DOF one, so these
    poles are *not* placed exactly: they show what the placement is worth on
    the model the simulation uses (the pitch-loop pair near ``omega_n``,
    ``zeta``, the drive-train mode near 13.9 rad/s, the actuator pole
    ``-1/tau_T_g_act``).

    Returns
    -------
    ndarray, shape (N, 5) or (N, 6) with the filter; complex, sorted by
    increasing magnitude.
    """
    from .models import DriveTrainActuatorModel

    model = DriveTrainActuatorModel(params, aero, tau_T_g_act=tau_T_g_act)
    tau_f = None if speed_filter_tau is None else check_positive("speed_filter_tau", speed_filter_tau)
    out = []
    for k in range(len(schedule)):
        op = steady_state(model.aero, float(schedule.wind_speed[k]))
        A, B, _ = model.jacobians(*model.equilibrium(op))
        kp, ki = float(schedule.kp[k]), float(schedule.ki[k])
        b = B[:, 0]
        n = 6 if tau_f is not None else 5
        M = np.zeros((n, n))
        M[:4, :4] = A
        M[:4, 4] = b  # beta_I
        meas = 5 if tau_f is not None else 1  # index of the measured generator speed
        # beta = beta_I + kp (w_ref - omega_g,meas);  d beta_I/dt = ki (w_ref - omega_g,meas)
        M[:4, meas] += -kp * b
        M[4, meas] = -ki
        if tau_f is not None:
            M[5, 1] = 1.0 / tau_f
            M[5, 5] = -1.0 / tau_f
        ev = np.linalg.eigvals(M)
        out.append(ev[np.lexsort((ev.imag, np.abs(ev)))])
    return np.array(out)


def mrc_closed_loop_poles(mrc, params: TurbineParameters, aero: Aerodynamics | None = None,
                          *, tau_T_g_act: float | None = None) -> np.ndarray:
    """For comparison: the MRC PDC controller's frozen closed loops on the same elastic model.

    For each rule ``i`` of ``mrc`` (``rules``, ``K``, ``reference``, e.g.
    :func:`wtmrc.design.paper_controller`), the eigenvalues of the
    controllable part of ``A_bar_i - B_bar_i K_i`` (plant plus integrators,
    :meth:`wtmrc.mrc.AugmentedTS.closed_loop_eigenvalues`) of the augmented
    model built from :class:`wtmrc.models.DriveTrainActuatorModel` at the rule's
    operating point. The reference-model poles are left out (not
    controllable). Rows sorted by increasing magnitude, shape ``(N, 6)``.
    """
    from .models import DriveTrainActuatorModel
    from .mrc import augment
    from .ts import TSModel

    model = DriveTrainActuatorModel(params, aero, tau_T_g_act=tau_T_g_act)
    rules = np.asarray(mrc.rules, dtype=float)
    aug = augment(TSModel.from_model(model, rules), mrc.reference)
    out = []
    for i in range(rules.size):
        ev, _ = aug.closed_loop_eigenvalues(mrc.K, i, i)
        out.append(ev[np.lexsort((ev.imag, np.abs(ev)))])
    return np.array(out)


def drive_train_damping(poles, band=(10.0, 20.0)) -> np.ndarray:
    """Damping ratio of the drive-train pair in each row of ``poles``.

    The drive-train pair is the eigenvalue with the largest imaginary part
    inside ``band`` (rad/s; the free-free torsion mode of the NREL 5 MW model is
    near 13.9 rad/s). NaN for a row without one.
    """
    poles = np.atleast_2d(np.asarray(poles))
    out = np.full(poles.shape[0], np.nan)
    for k, row in enumerate(poles):
        inside = row[(row.imag >= band[0]) & (row.imag <= band[1])]
        if inside.size:
            p = inside[np.argmax(inside.imag)]
            out[k] = -p.real / abs(p)
    return out


def open_loop_drive_train_mode(params: TurbineParameters, wind_speed: float, aero: Aerodynamics | None = None,
                               *, tau_T_g_act: float | None = None) -> complex:
    """The drive-train eigenvalue (positive imaginary part) of the frozen elastic model at fixed pitch and torque demand."""
    from .models import DriveTrainActuatorModel

    model = DriveTrainActuatorModel(params, aero, tau_T_g_act=tau_T_g_act)
    A, _, _ = model.jacobians(*model.equilibrium(steady_state(model.aero, wind_speed)))
    ev = np.linalg.eigvals(A)
    return complex(ev[np.argmax(ev.imag)])


def optimal_mode_constant(params: TurbineParameters, aero: Aerodynamics | None = None) -> float:
    """``K = rho pi R**5 c_P,max / (2 lambda*^3 n_G**3)`` in N m / (rad/s)^2 (generator side).

    The optimal-mode torque law ``T_g = K omega_g**2`` of the NREL 5 MW baseline
    (Jonkman et al. 2009, section 7.4), with ``c_P,max`` and ``lambda*`` the
    peak of the table along fine pitch (refined on a 2001-point TSR grid): 2.31
    N m s^2 for the shipped table (the report: 0.0255764 N m/rpm^2 = 2.332 N m s^2
    with its c_P,max = 0.482).
    """
    aero = aero if aero is not None else Aerodynamics(params)
    perf = aero.performance
    grid = np.linspace(*perf.tsr_range, 2001)
    cp = perf.power_coefficient(grid, np.full_like(grid, params.beta_min))
    k = int(np.argmax(cp))
    return float(params.rho * math.pi * params.R**5 * cp[k] / (2.0 * grid[k] ** 3 * params.n_G**3))


class PIBaseline:
    """Gain-scheduled PI pitch controller plus constant torque (or power): a :class:`wtmrc.sim.Controller`.

    Pitch (module docstring for the derivation and the sign convention)::

        e      = n_G omega_r,ref - omega_g          (generator speed error, rad/s)
        beta   = beta_I + K_P(s) e                  (command, rad; the simulator limits it)
        dbeta_I/dt = K_I(s) e                       (anti-windup: see below)

    with ``omega_r,ref`` the rotor-speed reference ``w[0]`` (steps; no
    reference model) and ``omega_g`` the measured generator speed, the same
    ideal measurement the MRC controller gets (optionally through a first-order
    low-pass filter, ``speed_filter_tau``). The scheduling variable ``s`` is

    * ``"pitch"`` (default, as ROSCO): the integrator state ``beta_I``, which
      is the low-frequency part of the pitch command and equals the pitch in
      steady state; the gains are interpolated over :attr:`PIGainSchedule.pitch`;
    * ``"premise"``: the filtered wind speed ``z`` the MRC controller's
      memberships use, interpolated over :attr:`PIGainSchedule.wind_speed`.

    Outside the schedule the end gains are held.

    Generator torque demand (above rated there is no torque loop):

    * ``"constant_torque"`` (default): ``T_g,d = T_g,ref`` (the reference signal
      ``w[1]``, steps), so a torque-reference step reaches the generator
      through the actuator lag and rate limit only;
    * ``"constant_power"``: ``T_g,d = T_g,ref n_G omega_r,ref / omega_g``, the
      torque that keeps the power at its reference value (ROSCO's
      ``VS_ConstPower``).

    Partial-load fallback (``partial_load=True``, default): when the
    pitch command ``beta`` is within 1 deg of fine pitch and the generator
    speed is below its reference, the wind is below rated and a pitch loop
    alone cannot hold the speed; then the torque demand is limited to the NREL
    5 MW baseline's region-2 / 2.5 law (Jonkman et al. 2009, NREL/TP-500-38060,
    section 7.4: region 3 when the pitch is at least 1 deg above fine pitch or
    the speed at rated), written relative to the references,
    ``r = omega_g / (n_G omega_r,ref)``::

        T_g,d = min(T_g,d, T_g,ref * max(c_2 r**2, (r - r_s) / (1 - r_s)))

    with ``c_2 = K omega_g,rated**2 / T_g,rated``, ``K = rho pi R**5 c_P,max /
    (2 lambda*^3 n_G**3)`` the optimal-mode constant from the table's peak
    power coefficient at fine pitch (0.81 for this table), and ``r_s = 1/1.1``
    (the line of region 2.5 reaches zero torque at the synchronous speed of a
    10 % slip, as in Jonkman's baseline). With rated references this is
    Jonkman's law; above rated it is inactive. Without it
    (``partial_load=False``) the constant torque stalls the rotor in a deep
    lull (the 12 m/s turbulence reaches 5.5 m/s).

    Anti-windup (ROSCO's): ``beta_I`` is held inside ``[beta_min, beta_max]``
    (its derivative is zeroed at a bound when it points outwards); in
    addition, with ``conditional_integration=True`` (default) integration
    stops while the applied pitch differs from the command (saturated or rate
    limited) and the error would drive the command further away.

    Parameters
    ----------
    schedule : PIGainSchedule
        From :func:`tune_pitch_pi`.
    params : TurbineParameters
        For ``n_G`` and ``beta_min``.
    torque_mode : {"constant_torque", "constant_power"}
    schedule_on : {"pitch", "premise"}
    beta_max : float
        Upper bound of the integrator in rad (default 90 deg, the simulator's
        default upper pitch limit).
    speed_filter_tau : float or None
        Time constant (s) of a first-order low-pass filter on the measured
        generator speed; None (default) for none (the MRC's measurement).
    conditional_integration : bool
        See above.
    partial_load : bool
        Use the partial-load torque fallback above (default True).
    aero : Aerodynamics, optional
        The table for ``c_P,max`` of the fallback (the shipped NREL 5 MW one by default).

    Raises
    ------
    ValueError
        For an unknown ``torque_mode`` or ``schedule_on``, a schedule or
        params of the wrong type, or a non-positive filter time constant.
    """

    def __init__(
        self,
        schedule: PIGainSchedule,
        params: TurbineParameters,
        *,
        torque_mode: str = "constant_torque",
        schedule_on: str = "pitch",
        beta_max: float = math.radians(90.0),
        speed_filter_tau: float | None = None,
        conditional_integration: bool = True,
        partial_load: bool = True,
        aero: Aerodynamics | None = None,
    ):
        if not isinstance(schedule, PIGainSchedule):
            raise ValueError(f"schedule must be a PIGainSchedule, got {type(schedule).__name__}")
        if not isinstance(params, TurbineParameters):
            raise ValueError(f"params must be a TurbineParameters, got {type(params).__name__}")
        if torque_mode not in TORQUE_MODES:
            raise ValueError(f"torque_mode must be one of {TORQUE_MODES}, got {torque_mode!r}")
        if schedule_on not in SCHEDULE_VARIABLES:
            raise ValueError(f"schedule_on must be one of {SCHEDULE_VARIABLES}, got {schedule_on!r}")
        self.schedule = schedule
        self.params = params
        self.torque_mode = torque_mode
        self.schedule_on = schedule_on
        self.beta_min = params.beta_min
        self.beta_max = check_finite("beta_max", beta_max)
        if self.beta_max <= self.beta_min:
            raise ValueError(f"beta_max must exceed beta_min = {self.beta_min!r} rad, got {beta_max!r}")
        self.speed_filter_tau = None if speed_filter_tau is None else check_positive("speed_filter_tau", speed_filter_tau)
        self.conditional_integration = bool(conditional_integration)
        self.state_names = ("beta_I",) if self.speed_filter_tau is None else ("beta_I", "omega_g_filtered")
        self._n = params.n_G
        grid = schedule.pitch if schedule_on == "pitch" else schedule.wind_speed
        self._grid = [float(a) for a in grid]
        self._kp = [float(a) for a in schedule.kp]
        self._ki = [float(a) for a in schedule.ki]
        self._last = len(self._grid) - 1
        self._constant_power = torque_mode == "constant_power"
        self.partial_load = bool(partial_load)
        self.region3_pitch = self.beta_min + math.radians(1.0)
        self.slip_speed_ratio = 1.0 / 1.1
        self.k_optimal = optimal_mode_constant(params, aero)
        self.c2 = self.k_optimal * params.omega_g_rated**2 / params.T_g_rated
        self._sync_kernel_parameters()

    def _sync_kernel_parameters(self) -> None:
        """The law's parameters as the simulator's kernel reads them (:func:`wtmrc._kernel.pi_command`).

        Called again by whatever changes an attribute they hold (:meth:`with_speed_filter_tau`).
        """
        filt = self.speed_filter_tau
        self.kernel_parameters = np.array(
            [self._n, float(self.schedule_on == "pitch"), float(self._constant_power), float(self.partial_load),
             self.region3_pitch, self.c2, self.slip_speed_ratio, self.beta_min, self.beta_max,
             float(self.conditional_integration), float(filt is not None), 1.0 if filt is None else filt,
             self.params.T_g_max, float(len(self._grid))] + self._grid + self._kp + self._ki)
        self._cp = self.kernel_parameters.tolist()

    #: Kind of compiled kernel that runs this controller (:mod:`wtmrc._kernel`).
    kernel_kind = 2

    @classmethod
    def tuned(cls, params: TurbineParameters | None = None, aero: Aerodynamics | None = None, **kwargs) -> "PIBaseline":
        """Tune with :func:`tune_pitch_pi` (ROSCO's 0.6 rad/s, 0.7) and build the controller.

        ``kwargs`` go to the constructor, except ``wind_speeds``, ``omega_n``,
        ``zeta`` and ``fit``, which go to :func:`tune_pitch_pi`.
        """
        from .turbine import nrel5mw

        params = nrel5mw() if params is None else params
        tune_kw = {k: kwargs.pop(k) for k in ("wind_speeds", "omega_n", "zeta", "fit") if k in kwargs}
        return cls(tune_pitch_pi(params, aero, **tune_kw), params, **kwargs)

    @property
    def n_states(self) -> int:
        return len(self.state_names)

    def with_speed_filter_tau(self, tau: float | None) -> "PIBaseline":
        """The same controller with the continuous speed filter's time constant ``tau`` (s; None: no filter)."""
        import copy

        new = copy.copy(self)
        new.speed_filter_tau = None if tau is None else check_positive("speed_filter_tau", tau)
        new.state_names = ("beta_I",) if new.speed_filter_tau is None else ("beta_I", "omega_g_filtered")
        new._sync_kernel_parameters()
        return new

    # -- helpers ------------------------------------------------------------------------
    def _gains(self, s: float) -> tuple[float, float]:
        from ._kernel import PY

        return PY.pi_gains(self._cp, float(s))

    def _speed(self, xc, x_plant) -> float:
        return x_plant[1] if self.speed_filter_tau is None else xc[1]

    def gains_at(self, xc, z) -> tuple[float, float]:
        """``(K_P, K_I)`` in force for controller state ``xc`` and premise ``z``."""
        return self._gains(xc[0] if self.schedule_on == "pitch" else z)

    # -- Controller protocol -----------------------------------------------------------
    def initial_state(self, x_plant0, u0, z0, refs0):
        x = [float(a) for a in x_plant0]
        beta0, T0 = float(u0[0]), float(u0[1])
        z0 = check_finite("z0", z0)
        e0 = self._n * float(refs0[0]) - x[1]
        beta_I = beta0
        for _ in range(50):  # beta_I = beta0 - K_P(beta_I) e0 (a fixed point; e0 = 0 in steady state)
            kp, _ = self.gains_at([beta_I], z0)
            new = beta0 - kp * e0
            if abs(new - beta_I) <= 1e-15:
                break
            beta_I = new
        xc = [beta_I] if self.speed_filter_tau is None else [beta_I, x[1]]
        u = self.command(0.0, xc, x, z0, refs0)
        if abs(u[0] - beta0) > 1e-9 or abs(u[1] - T0) > 1e-6 * max(1.0, abs(T0)):
            raise ValueError(
                f"no bumpless start: the PI baseline commands {u} at t = 0 but the steady state needs "
                f"{(beta0, T0)} (torque_mode={self.torque_mode!r})"
            )
        return xc

    # The law itself is the simulator kernel's (its Python twin here, compiled in the simulator).
    def _s(self, xc, x_plant, z):
        return [float(a) for a in x_plant] + [float(a) for a in xc] + [float(z)]

    def command(self, t, xc, x_plant, z, refs):
        from ._kernel import PY

        return PY.pi_command(self._cp, self._s(xc, x_plant, z), float(z), refs[0], refs[1])

    def derivatives(self, t, xc, x_plant, z, refs, u_cmd, u_applied):
        from ._kernel import PY

        s = self._s(xc, x_plant, z)
        out = [0.0] * len(s)
        PY.pi_derivatives(self._cp, s, float(z), refs[0], refs[1], u_cmd[0], u_cmd[1], u_applied[0],
                          u_applied[1], out)
        return out[4:-1]

    def reference_output(self, t, xc, refs):
        return (refs[0], refs[1])

    def __repr__(self) -> str:
        return (f"PIBaseline(torque_mode={self.torque_mode!r}, schedule_on={self.schedule_on!r}, "
                f"partial_load={self.partial_load}, "
                f"omega_n={self.schedule.omega_n:g}, zeta={self.schedule.zeta:g}, points={len(self.schedule)})")


def partial_load_torque(omega_g: float, omega_g_ref: float, T_g_ref: float, c2: float,
                        slip_speed_ratio: float = 1.0 / 1.1) -> float:
    """The NREL 5 MW baseline's region-2 / 2.5 torque relative to the references.

    ``T_g,ref * max(c_2 r**2, (r - r_s) / (1 - r_s))`` with ``r = omega_g / omega_g,ref``
    (Jonkman et al. 2009, NREL/TP-500-38060, section 7.4; see :class:`PIBaseline`).
    The fallback torque limit of the PI baseline and of the MRC controllers
    (:class:`wtmrc.sim.MRCPDCController`, ``partial_load``).
    """
    r = omega_g / omega_g_ref
    return T_g_ref * max(c2 * r * r, (r - slip_speed_ratio) / (1.0 - slip_speed_ratio))


#: Generator-speed band, in p.u. of the speed reference, of the MRC's torque-reference derating
#: (:func:`derated_torque_reference`): below its lower end the optimal-mode torque, above its upper
#: end the operator's reference, linear in between.
DERATING_BAND = (0.85, 0.90)


def derated_torque_reference(omega_g: float, omega_g_ref: float, T_g_ref: float, c2: float,
                             band: tuple[float, float] = DERATING_BAND) -> float:
    """The torque reference that a partial-load rotor can follow, for the MRC's reference model.

    With ``r = omega_g / omega_g,ref`` and ``(r_lo, r_hi) = band``::

        T_g,ref                                    for r >= r_hi
        T_g,ref * ((1 - f) c_2 r**2 + f),          f = (r - r_lo) / (r_hi - r_lo), r_lo < r < r_hi
        T_g,ref * c_2 r**2                          for r <= r_lo

    ``c_2 r**2`` is the optimal-mode law of the NREL 5 MW baseline in p.u. of the
    reference (:func:`optimal_mode_constant`, Jonkman et al. 2009, section 7.4), the
    torque at which the rotor neither stalls nor races in partial load; the band is
    the region 2.5 transition, put below the speed dips of full-load operation
    (which stay above 0.95 p.u. at 14-18 m/s) so that it leaves the full-load
    behaviour alone. Used by :class:`wtmrc.sim.MRCPDCController` with
    ``derate=True`` (the book's ``mrc-2dof``).
    """
    r_lo, r_hi = band
    r = omega_g / omega_g_ref
    if r >= r_hi:
        return T_g_ref
    optimal = c2 * r * r
    if r <= r_lo:
        return T_g_ref * optimal
    f = (r - r_lo) / (r_hi - r_lo)
    return T_g_ref * ((1.0 - f) * optimal + f)


#: The PI baselines by name (``wtmrc simulate --controller``, ``wtmrc montecarlo --controllers``).
#: ``pi``, ``pi-cp`` and ``pi-fl`` are unchanged since the comparison chapter (per-point schedule, no
#: speed filter: they act on the exact generator speed like the MRC); ``pi-rosco`` is tuned and filtered
#: as ROSCO's NREL 5 MW controller (issue 12), ``pi-rosco-exact`` the same with the per-point schedule.
BASELINES = {
    "pi": "gain-scheduled PI (ROSCO tuning, 0.6 rad/s, 0.7), constant torque, partial-load torque fallback",
    "pi-cp": "gain-scheduled PI (ROSCO tuning, 0.6 rad/s, 0.7), constant power, partial-load torque fallback",
    "pi-fl": "gain-scheduled PI (ROSCO tuning, 0.6 rad/s, 0.7), constant torque, no partial-load fallback",
    "pi-rosco": "gain-scheduled PI as ROSCO tunes it (A, B fitted linearly in wind speed), ROSCO's "
                "generator-speed low-pass filter (0.25 Hz), constant torque, partial-load torque fallback",
    "pi-rosco-exact": "pi-rosco with the exact per-point schedule instead of ROSCO's linear fit",
}

#: What each name of :data:`BASELINES` means: keywords of :func:`tune_pitch_pi` and of :class:`PIBaseline`.
#: ROSCO's filter here is the PI's own continuous first-order filter at ROSCO's NREL 5 MW corner
#: (:data:`wtmrc.speed_filter.ROSCO_NREL5MW_CORNER`); on sampled sensors
#: :func:`wtmrc.measured.with_measurements` replaces it by ROSCO's discrete filter.
BASELINE_OPTIONS = {
    "pi": ({}, {}),
    "pi-cp": ({}, {"torque_mode": "constant_power"}),
    "pi-fl": ({}, {"partial_load": False}),
    "pi-rosco": ({"fit": "linear"}, {"speed_filter_tau": "rosco"}),
    "pi-rosco-exact": ({"fit": "exact"}, {"speed_filter_tau": "rosco"}),
}


def _controller_options(options: dict) -> dict:
    from .speed_filter import ROSCO_NREL5MW_CORNER

    return {k: (1.0 / ROSCO_NREL5MW_CORNER if v == "rosco" else v) for k, v in options.items()}


def baseline_controller(name: str, params: TurbineParameters, aero: Aerodynamics | None = None, *,
                        turbine=None) -> PIBaseline:
    """The PI baseline ``name`` of :data:`BASELINES`, tuned for ``params`` (or for ``turbine``'s own ROSCO inputs)."""
    if name not in BASELINES:
        raise ValueError(f"unknown baseline {name!r}; known baselines: {', '.join(BASELINES)}")
    tune, options = BASELINE_OPTIONS[name]
    options = _controller_options(options)
    if turbine is not None:
        return turbine.baseline_controller(fit=tune.get("fit", "exact"), **options)
    schedule = tune_pitch_pi(params, aero, **tune)
    return PIBaseline(schedule, params, aero=aero, **options)
