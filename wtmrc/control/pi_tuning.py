"""Pi tuning: from the former ``baseline`` module."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wtmrc._validation import check_in_range, check_increasing, check_positive
from wtmrc.plant.models import OneMassModel
from wtmrc.plant.turbine import (
    Aerodynamics,
    TurbineParameters,
    full_load_range,
    steady_state,
)

#: Closed-loop natural frequency of ROSCO's NREL 5 MW pitch loop, rad/s.
OMEGA_N = 0.6


#: Closed-loop damping ratio of ROSCO's NREL 5 MW pitch loop.
ZETA = 0.7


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

    At each wind speed the full-load steady state (:func:`wtmrc.plant.steady_state`:
    rated speed, rated torque, pitch from the table) is linearised with
    :meth:`wtmrc.plant.OneMassModel.jacobians` (the same spline derivatives the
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


#: Generator-torque laws above rated.
TORQUE_MODES = ("constant_torque", "constant_power")
