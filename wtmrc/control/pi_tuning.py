"""The PI baseline's gain schedule: ROSCO's pole-placement rule on this package's linearisation.

:func:`pi_gains` is the rule (derived in :mod:`wtmrc.control.pi`); :func:`tune_pitch_pi`
applies it along the full-load region and returns a :class:`PIGainSchedule`. Two schedules
(:data:`SCHEDULES`):

* ``"exact"`` (default): this package's schedule. The full-load steady states (rated speed,
  rated torque) at :data:`DEFAULT_SCHEDULE_WIND_SPEEDS`, the constant-torque plant in either
  torque mode, the poles placed exactly at every point (``fit="exact"``) or from ROSCO's
  straight lines in wind speed (``fit="linear"``).
* ``"rosco"``: the schedule ROSCO's tuning (``rosco.toolbox.controller``, version 2.10.6)
  gives for the turbine: its operating points (:func:`rosco_schedule_wind_speeds`,
  :func:`rosco_operating_torque`), its straight-line fit of ``A`` and ``B_beta`` in wind
  speed, and, when the turbine's ROSCO controller runs constant power above rated
  (``VS_ConstPower = 1``, as for ROSCO's NREL 5 MW), ROSCO's constant-power term
  ``P_rated / (J omega_r,rated**2)`` added to ``A`` (:func:`rosco_constant_power_term`).

The linearisation is this package's either way (:meth:`wtmrc.plant.OneMassModel.jacobians`
on the shipped table's splines); ROSCO differentiates the c_P table by central differences.
How close the ``"rosco"`` schedule comes to the gains ROSCO ships in its ``DISCON.IN``
files: :mod:`wtmrc.control.discon_schedule`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wtmrc._validation import check_in_range, check_increasing, check_positive
from wtmrc.plant.models import OneMassModel
from wtmrc.plant.turbine import (
    Aerodynamics,
    TurbineParameters,
    default_aerodynamics,
    full_load_range,
    operating_point,
    steady_state,
)

#: Closed-loop natural frequency of ROSCO's NREL 5 MW pitch loop, rad/s.
OMEGA_N = 0.6


#: Closed-loop damping ratio of ROSCO's NREL 5 MW pitch loop.
ZETA = 0.7

#: The largest ``omega_n`` (rad/s) and ``zeta`` the tuning accepts: a pitch loop of 100 rad/s (16 Hz) is far
#: beyond any pitch actuator and the drive train's first mode (about 2 Hz), and beyond these the gains' squares
#: and products leave floating point.
OMEGA_N_MAX = 100.0
ZETA_MAX = 100.0


#: How :func:`tune_pitch_pi` computes the gains: exactly at each point, or ROSCO's straight-line fit in wind speed.
SCHEDULE_FITS = ("exact", "linear")


#: The gain schedules :func:`tune_pitch_pi` computes (module docstring).
SCHEDULES = ("exact", "rosco")


#: ROSCO's number of pitch gain-schedule points (``PC_GS_n``, the toolbox's default, which
#: neither ROSCO's NREL 5 MW nor its IEA 15 MW tuning file changes).
ROSCO_GAIN_SCHEDULE_POINTS = 30


#: Wind speeds (m/s) of the operating points the schedule is tuned at:
#: 12 to 25 m/s in 0.5 m/s steps. ROSCO starts 0.5 m/s above rated; 12 m/s is
#: 0.55 m/s above this table's rated wind speed (11.45 m/s).
DEFAULT_SCHEDULE_WIND_SPEEDS = tuple(12.0 + 0.5 * k for k in range(27))


def _check_poles(omega_n, zeta) -> tuple[float, float]:
    """``(omega_n, zeta)`` as floats in ``(0, OMEGA_N_MAX]`` and ``(0, ZETA_MAX]``, else ``ValueError``."""
    return (check_in_range("omega_n", omega_n, 0.0, OMEGA_N_MAX, low_open=True, unit="rad/s"),
            check_in_range("zeta", zeta, 0.0, ZETA_MAX, low_open=True))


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
    omega_n, zeta = _check_poles(omega_n, zeta)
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
    schedule : {"exact", "rosco"}
        Which rule made the schedule (:data:`SCHEDULES`).
    constant_power_term : float
        What the tuning added to ``A`` (1/s): ``0`` (the constant-torque plant), or ROSCO's
        constant-power term (:func:`rosco_constant_power_term`). ``A`` itself never includes it.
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
    schedule: str = "exact"
    constant_power_term: float = 0.0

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

        With ``"constant_torque"`` (the tuning plant of the ``"exact"`` schedule) and ``fit="exact"`` they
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

        Gains are for the error ``e = omega_g,ref - omega_g`` in rad/s and pitch in rad. A
        ``"rosco"`` schedule adds ``schedule``, ``fit`` and ``constant_power_term`` (1/s, what
        the tuning added to ``A``); an ``"exact"`` one has the keys it always had.
        """
        out = {
            "pitch_rad": [float(x) for x in self.pitch],
            "kp": [float(x) for x in self.kp],
            "ki": [float(x) for x in self.ki],
            "wind_speed": [float(x) for x in self.wind_speed],
            "omega_n": self.omega_n,
            "zeta": self.zeta,
            "error": "omega_g_ref - omega_g (rad/s, generator speed)",
            "units": {"pitch_rad": "rad", "kp": "s", "ki": "-", "wind_speed": "m/s"},
        }
        if self.schedule != "exact":
            out.update(schedule=self.schedule, fit=self.fit, constant_power_term=self.constant_power_term)
            out["units"]["constant_power_term"] = "1/s"
        return out


def rosco_schedule_wind_speeds(params: TurbineParameters, points: int = ROSCO_GAIN_SCHEDULE_POINTS) -> np.ndarray:
    """ROSCO's pitch-schedule wind speeds (m/s): ``points`` steps from ``v_rated`` to ``v_cut_out``, rated left out.

    ROSCO's toolbox spaces ``PC_GS_n + 1`` speeds evenly from its tuning file's ``v_rated`` to
    ``v_max`` and tunes the pitch loop at all but the first (``v_above_rated[1:]``). Here
    ``v_rated`` and ``v_cut_out`` are the turbine's, which for the shipped turbines are ROSCO's
    (11.4 and 25 m/s for the NREL 5 MW, 10.74 and 25 m/s for the IEA 15 MW).
    """
    if isinstance(points, bool) or not isinstance(points, int) or points < 2:
        raise ValueError(f"points must be an integer of at least 2, got {points!r}")
    return np.linspace(params.v_rated, params.v_cut_out, points + 1)[1:]


def rosco_operating_torque(aero: Aerodynamics) -> float:
    """Generator torque (N m) of ROSCO's above-rated operating points.

    ROSCO's toolbox holds the rotor at rated speed above rated and keeps the aerodynamic power
    it has at ``v_rated`` on fine pitch, ``P = rho pi R**2 c_P(lambda_rated, beta_min)
    v_rated**3 / 2`` with ``lambda_rated = omega_r,rated R / v_rated`` (its ``Cp_op =
    Cp_rated (TSR / TSR_rated)**3``); the pitch of each point delivers that power. This is the
    generator torque ``P / (n_G omega_r,rated)`` of that rotor torque. It is not the rated
    torque: 1.2 % less for the NREL 5 MW (ROSCO's ``v_rated`` of 11.4 m/s lies below the
    table's 11.45 m/s), 4.6 % more for the IEA 15 MW. ROSCO's ``min_pitch`` defaults to the
    table's c_P-maximising pitch; here it is ``beta_min`` (both 0 for the shipped turbines).
    """
    p = aero.params
    tsr_rated = p.omega_r_rated * p.R / p.v_rated
    c_p = float(aero.performance.power_coefficient(tsr_rated, p.beta_min))
    power = 0.5 * p.rho * math.pi * p.R**2 * c_p * p.v_rated**3
    return power / (p.n_G * p.omega_r_rated)


def rosco_constant_power_term(params: TurbineParameters) -> float:
    """ROSCO's constant-power term (1/s): what its tuning adds to ``A`` when ``VS_ConstPower`` is on.

    ``n_G**2 / J * P_rated / (n_G**2 omega_r,rated**2) = P_rated / (J omega_r,rated**2)``
    (``rosco.toolbox.controller``, 2.10.6), with ROSCO's ``rated_power``, the electrical rated
    power ``P_el_rated``: 0.0711 1/s for the NREL 5 MW. A constant-power torque law
    ``T_g = P / omega_g`` adds ``n_G T_g0 / (J omega_r0)`` to the plant's ``A``, the
    mechanical power over ``J omega_r0**2`` (:meth:`PIGainSchedule.closed_loop_matrices`),
    6 % more for the NREL 5 MW; ROSCO's term takes the electrical power.
    """
    return params.P_el_rated / (params.J_1DOF * params.omega_r_rated**2)


def _check_rule(schedule, fit, constant_power) -> str:
    """The fit a schedule uses; ValueError for a combination that is not one."""
    if schedule not in SCHEDULES:
        raise ValueError(f"schedule must be one of {SCHEDULES}, got {schedule!r}")
    if fit is not None and fit not in SCHEDULE_FITS:
        raise ValueError(f"fit must be one of {SCHEDULE_FITS}, got {fit!r}")
    if not isinstance(constant_power, bool):
        raise TypeError(f"constant_power must be True or False, got {constant_power!r}")
    if schedule == "rosco":
        if fit == "exact":
            raise ValueError("schedule='rosco' fits A and B_beta linearly in wind speed (ROSCO's rule); "
                             "fit='exact' does not apply to it (use schedule='exact')")
        return "linear"
    if constant_power:
        raise ValueError("constant_power=True applies to schedule='rosco' only; the 'exact' schedule is "
                         "tuned on the constant-torque plant in either torque mode")
    return fit or "exact"


def tune_pitch_pi(
    params: TurbineParameters,
    aero: Aerodynamics | None = None,
    *,
    wind_speeds=None,
    omega_n: float = OMEGA_N,
    zeta: float = ZETA,
    allow_positive_kp: bool = False,
    fit: str | None = None,
    schedule: str = "exact",
    constant_power: bool = False,
) -> PIGainSchedule:
    """Tune the gain-scheduled pitch PI by ROSCO's pole-placement rule.

    At each wind speed a full-load steady state is linearised with
    :meth:`wtmrc.plant.OneMassModel.jacobians` (the same spline derivatives the TS model
    uses), and :func:`pi_gains` places the poles of the frozen loop.

    Parameters
    ----------
    params : TurbineParameters
    aero : Aerodynamics, optional
        Default ``Aerodynamics(params)`` (the shipped NREL 5 MW table).
    wind_speeds : array_like, optional
        Operating points, m/s, strictly increasing; default :data:`DEFAULT_SCHEDULE_WIND_SPEEDS`
        (``"exact"``: inside the table's full-load region) or
        :func:`rosco_schedule_wind_speeds` (``"rosco"``: from ``v_rated`` to ``v_cut_out``).
    omega_n, zeta : float
        Closed-loop natural frequency (rad/s) and damping; default ROSCO's NREL 5 MW values
        0.6 rad/s and 0.7.
    allow_positive_kp : bool
        See :func:`pi_gains` (a turbine's own ROSCO inputs set it).
    fit : {"exact", "linear"}, optional
        ``"exact"`` (the default of the ``"exact"`` schedule) places the poles exactly at every
        point; ``"linear"`` is ROSCO's fit (``ControllerTypes.second_order_PI`` with
        ``linearize=True``): least-squares straight lines ``A(v)`` and ``B_beta(v)`` over the
        schedule's wind speeds, and the gains from those lines. The fit smooths the schedule;
        the poles then sit where the lines put them (:meth:`PIGainSchedule.closed_loop_poles`).
        The ``"rosco"`` schedule always fits.
    schedule : {"exact", "rosco"}
        :data:`SCHEDULES` (module docstring). ``"exact"``: steady states at rated torque, the
        constant-torque plant. ``"rosco"``: ROSCO's rule, at ROSCO's operating points
        (:func:`rosco_operating_torque`), fitted linearly, with ROSCO's constant-power term
        when ``constant_power`` is set.
    constant_power : bool
        ``"rosco"`` only: the turbine's ROSCO controller runs constant power above rated
        (ROSCO's ``VS_ConstPower``; :attr:`wtmrc.plant.Turbine.constant_power`, ``True`` for
        the NREL 5 MW), so ROSCO's tuning adds :func:`rosco_constant_power_term` to ``A``.

    Returns
    -------
    PIGainSchedule

    Raises
    ------
    ValueError
        For an unknown ``schedule`` or ``fit``, ``fit="exact"`` with ``schedule="rosco"``,
        ``constant_power`` with ``schedule="exact"``, a wind speed outside the schedule's
        region, non-increasing wind speeds, or a pitch schedule that is not strictly increasing.
    """
    if not isinstance(params, TurbineParameters):
        raise TypeError(f"params must be a TurbineParameters, got {type(params).__name__}")
    omega_n, zeta = _check_poles(omega_n, zeta)
    fit = _check_rule(schedule, fit, constant_power)
    aero = aero if aero is not None else default_aerodynamics(params)
    rosco = schedule == "rosco"
    default = rosco_schedule_wind_speeds(params) if rosco else DEFAULT_SCHEDULE_WIND_SPEEDS
    speeds = check_increasing("wind_speeds", default if wind_speeds is None else wind_speeds, min_length=1)
    lo, hi = (params.v_rated, params.v_cut_out) if rosco else full_load_range(aero)
    region = "ROSCO's above-rated region, v_rated to v_cut_out" if rosco else "the full-load region of this table"
    for v in speeds:
        check_in_range("wind_speeds", v, lo, hi, low_open=rosco, unit=f"m/s ({region})")
    if fit == "linear" and speeds.size < 2:
        raise ValueError(f"fit='linear' needs at least 2 wind speeds, got {speeds.size}")
    model = OneMassModel(params, aero)
    torque = rosco_operating_torque(aero) if rosco else None
    rows = []
    for v in speeds:
        op = operating_point(aero, float(v), None, torque) if rosco else steady_state(aero, float(v))
        A, B, _ = model.jacobians(*model.equilibrium(op))
        rows.append((op.pitch, A[0, 0], B[0, 0], op.generator_torque, op.rotor_speed))
    pitch, a, b, tg, wr = (np.array(col) for col in zip(*rows))
    if pitch.size > 1 and np.any(np.diff(pitch) <= 0):
        raise ValueError("the steady-state pitch is not strictly increasing over wind_speeds; cannot schedule on it")
    term = rosco_constant_power_term(params) if constant_power else 0.0
    a_tune, b_tune = a + term, b
    if fit == "linear":
        a_tune = np.polyval(np.polyfit(speeds, a_tune, 1), speeds)
        b_tune = np.polyval(np.polyfit(speeds, b, 1), speeds)
    kp, ki = pi_gains(a_tune, b_tune, params.n_G, omega_n, zeta, allow_positive_kp=allow_positive_kp)
    return PIGainSchedule(
        wind_speed=speeds.copy(), pitch=pitch, kp=np.atleast_1d(kp), ki=np.atleast_1d(ki), A=a, B_beta=b,
        omega_n=omega_n, zeta=zeta, n_G=params.n_G, J=params.J_1DOF, generator_torque=tg, rotor_speed=wr,
        fit=fit, schedule=schedule, constant_power_term=term,
    )


SCHEDULE_VARIABLES = ("pitch", "premise")


#: Generator-torque laws above rated.
TORQUE_MODES = ("constant_torque", "constant_power")


def rosco_turbine_schedule(turbine) -> PIGainSchedule:
    """The gain schedule ROSCO's own tuning rule gives for a :class:`wtmrc.plant.Turbine`.

    :func:`tune_pitch_pi` with ``schedule="rosco"`` on the turbine's parameters and table, its
    ROSCO settings (``[baseline]``: ``omega_n``, ``zeta``, ``constant_power``) and, as ROSCO does,
    a positive ``K_P`` allowed where the rule gives one (the IEA 15 MW's near 22 m/s).
    """
    return tune_pitch_pi(turbine.params, turbine.aero(), schedule="rosco", constant_power=turbine.constant_power,
                         allow_positive_kp=True, **turbine.baseline)
