"""Estimators for what a turbine does not measure: the rotor-effective wind speed and the drive-train states.

Three estimators, each a discrete-time filter updated once per sample (100 Hz)
from the measurements of :mod:`wtmrc.measure`, all on the same rotor-performance
table (:class:`wtmrc.plant.Aerodynamics`) the plant uses:

:class:`WindSpeedEKF`
    ROSCO's wind-speed estimator (Abbas et al., "A reference open-source
    controller for fixed and floating offshore wind turbines", Wind Energ. Sci.
    7, 53-73, 2022; ROSCO ``WE_Mode = 2``): an extended Kalman filter on the
    stiff (1-DOF) drive train with the states rotor speed, turbulent wind
    ``v_t`` (a first-order Gauss-Markov process of time constant
    ``2 L / (pi v_m)``, ``L = 6 R``) and mean wind ``v_m`` (a random walk); the
    wind is ``v = v_t + v_m``. Measurement: the rotor speed (or the generator
    speed over the gear ratio); inputs: the measured pitch and generator torque.
    The process and measurement covariances default to ROSCO's (``Ti = 0.18``,
    ``Q = diag(1e-5, pi v_m^3 Ti^2 / L, 2^2/600)``, ``R_m = 0.02``). Unlike ROSCO,
    which approximates the Jacobian from ``c_P`` and a table of first-order
    poles, the Jacobian here is the exact one of the same bicubic ``c_Q`` spline
    (:meth:`wtmrc.plant.Aerodynamics.rotor_torque_partials`). The code is ours; the model and
    the noise settings are ROSCO's.

:class:`TSWindObserver`
    The Takagi-Sugeno observer of Gauterin, Kammerer, Kuehn and Schulte
    ("Effective wind speed estimation: comparison between Kalman filter and
    Takagi-Sugeno observer techniques", ISA Transactions 62, 60-72, 2016): the
    1-DOF drive train extended by the wind speed as a constant-disturbance state,
    ``x = [omega_r, v]``, linearised on a grid of wind speeds and pitch offsets
    into an affine TS model, with one observer gain ``L_i`` per rule from an LMI
    problem: a common Lyapunov matrix and Chilali and Gahinet's D-region form
    with :class:`wtmrc.design.DRegion` on the observer poles
    (:func:`design_ts_wind_observer`, verified in numpy by
    :func:`verify_ts_wind_observer`). The premises are the observer's own wind
    estimate and the measured pitch's offset from the pitch schedule at that
    estimate (:data:`DEFAULT_PITCH_OFFSETS` says why the second premise is
    there; with ``pitch_offsets=(0.0,)`` the wind estimate is the only one).

:class:`DriveTrainObserver`
    A Kalman filter for the drive-train states that are not measured (the
    torsion angle, and the rotor speed where there is no rotor-speed sensor) on
    the 3-DOF + actuator model :class:`wtmrc.plant.DriveTrainActuatorModel`:
    nonlinear prediction with the aerodynamic torque at the wind estimate,
    steady-state Kalman gains per operating point (discrete Riccati equation of
    the linearised sampled model) blended with triangular memberships of the
    wind estimate; measurements generator speed and torque (and rotor speed if
    measured), inputs measured pitch and the torque demand.

What is and is not certified
----------------------------
* :func:`verify_ts_wind_observer` certifies, for the TS model with a **known**
  premise, that every frozen observer error dynamics ``A_i - L_i C`` has its
  poles in the D-region and that one quadratic Lyapunov function decays at
  ``alpha_min`` for any time-varying blend of the rules. It does **not**
  certify the observer with its estimated premise ``h(v_hat)`` against a plant
  that moves with ``h(v)``: the mismatch ``sum (h_i(v) - h_i(v_hat)) (A_i x + ...)``
  is an extra input to the error dynamics, bounded only while ``v_hat`` stays
  near ``v`` (Gauterin et al. treat it as a perturbation, without a bound);
  nor the TS model's approximation error against the nonlinear table.
* The EKF has no stability certificate at all (none exists in general for an
  EKF); its behaviour is measured, not proven.
* The drive-train observer's frozen error dynamics ``(I - K_i C) A_d,i`` are
  stable per operating point (a Riccati solution); blending and the
  nonlinearity are not covered.
* The closed loop of the MRC or PI controller **with** any of these
  estimators is not certified by anything in this package: the separation
  principle holds for linear time-invariant systems, and it does not carry over
  to a TS controller whose premise is estimated (the controller's memberships
  then depend on the estimation error). The controller's own LMI certificate
  (:mod:`wtmrc.design`) assumes the true state and the true premise. What the
  package shows for the loop with estimators is simulation evidence.

Losing track
------------
Each estimator keeps its wind estimate inside the range where the table
defines it (tip-speed ratio ``omega_r R / v`` inside the table) by projecting
it onto that range; an estimate that stays outside for ``lost_after`` seconds
(default 1 s), or is not finite, raises :class:`EstimatorLostTrack`, a :class:`wtmrc.exceptions.SimulationDiverged`
carrying the time, the estimator and the value, so that a simulation can
report it as a divergence with its time (:class:`wtmrc.measure.EstimatedMeasurements`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from wtmrc._validation import as_vector, check_increasing, check_positive
from wtmrc.design.region import DRegion
from wtmrc.design.verification import LMIRow
from wtmrc.exceptions import EstimatorLostTrack, SynthesisError, VerificationError
from wtmrc.measure.sensors import SensorSettings
from wtmrc.measure.steps import (
    LOST_NOT_FINITE,
    LOST_OUTSIDE,
    LOST_PITCH,
    observer_correct,
    observer_predict,
    table_guard,
)
from wtmrc.plant.cq_table import cq_table_of, table_digest
from wtmrc.plant.memberships import segment_weights
from wtmrc.plant.models import plant_coefficients
from wtmrc.plant.turbine import (
    Aerodynamics,
    TurbineParameters,
    default_aerodynamics,
    full_load_range,
    nrel5mw,
    steady_state,
)
from wtmrc.plant.wind import kaimal_spectrum, sigma_1

__all__ = [
    "TorqueCoefficient",
    "WindSpeedEKF",
    "DEFAULT_OBSERVER_RULES",
    "DEFAULT_OBSERVER_REGION",
    "DEFAULT_PITCH_OFFSETS",
    "WindObserverModel",
    "wind_observer_model",
    "TSWindObserverDesign",
    "ObserverVerification",
    "design_ts_wind_observer",
    "default_wind_observer_design",
    "verify_ts_wind_observer",
    "TSWindObserver",
    "DriveTrainObserver",
    "wind_noise_intensity",
]


# ======================================================================================
# c_Q with partials, fast scalar evaluation
# ======================================================================================


class TorqueCoefficient:
    """``c_Q(lambda, beta)`` and its two partial derivatives at one point, on Python floats.

    The same bicubic spline as :class:`wtmrc.plant.RotorPerformance`, evaluated
    cell by cell through the polynomial coefficients of
    :class:`wtmrc.plant.PiecewiseBicubic` (a few microseconds per call).

    Parameters
    ----------
    aero : Aerodynamics
    """

    def __init__(self, aero: Aerodynamics):
        self._pb = cq_table_of(aero)
        self.tsr_range = self._pb.x_range
        self.pitch_range = self._pb.y_range
        p = aero.params
        self.k_aero = 0.5 * p.rho * math.pi * p.R**3
        self.R = p.R

    def inside(self, lam: float, beta: float) -> bool:
        lo, hi = self.tsr_range
        plo, phi = self.pitch_range
        return lo <= lam <= hi and plo <= beta <= phi

    def __call__(self, lam: float, beta: float) -> tuple[float, float, float]:
        """``(c_Q, dc_Q/dlambda, dc_Q/dbeta)``; raises ValueError outside the table."""
        return self._pb.partials(lam, beta)

    def torque(self, v: float, omega_r: float, beta: float) -> tuple[float, float, float, float]:
        """``(T_r, dT_r/dv, dT_r/domega_r, dT_r/dbeta)`` as :meth:`wtmrc.plant.Aerodynamics.rotor_torque_partials`."""
        R = self.R
        lam = omega_r * R / v
        cq, cl, cb = self(lam, beta)
        k = self.k_aero
        return k * v * v * cq, k * (2.0 * v * cq - omega_r * R * cl), k * v * R * cl, k * v * v * cb


def _lost(name: str, t: float, v: float, w: float, tsr_range, R: float) -> EstimatorLostTrack:
    lam = w * R / v if v else math.inf
    return EstimatorLostTrack(
        f"the {name} lost track at t = {t:.4g} s: wind estimate {v:.4g} m/s, rotor speed {w:.4g} rad/s, "
        f"tip-speed ratio {lam:.4g} outside the table's {tsr_range[0]:g} .. {tsr_range[1]:g}",
        time=t, estimator=name, wind_speed=v, rotor_speed=w,
    )


#: The reason :meth:`_TableGuard.lost` names for each loss-of-track code of :func:`wtmrc.measure.steps.table_guard`.
LOST_REASONS = {LOST_NOT_FINITE: "not finite", LOST_PITCH: "pitch", LOST_OUTSIDE: "outside"}


class _TableGuard:
    """Keeps a wind estimate inside the table; reports a loss of track (module docstring, "Losing track").

    The estimate is projected onto the wind range where the tip-speed ratio
    ``omega_r R / v`` lies inside the table; if it stays outside for
    ``lost_after`` seconds (or is not finite, or the rotor speed is not
    positive, or the pitch is outside the table), :class:`EstimatorLostTrack`
    is raised.
    """

    def __init__(self, name: str, cq: TorqueCoefficient, lost_after: float):
        self.name = name
        self.cq = cq
        self.lost_after = check_positive("lost_after", lost_after, allow_zero=True)
        self.since = None

    def reset(self):
        self.since = None

    def __call__(self, t: float, v: float, w: float, beta: float) -> float:
        cq = self.cq
        (lo, hi), (plo, phi) = cq.tsr_range, cq.pitch_range
        code, v, since = table_guard(t, v, w, beta, lo, hi, plo, phi, cq.R,
                                     math.nan if self.since is None else self.since, self.lost_after)
        self.since = None if math.isnan(since) else since
        if code != 0:
            raise self.lost(LOST_REASONS[code], t, v, w, beta, since=self.since)
        return v

    def lost(self, why: str, t: float, v: float, w: float, beta: float, *, since: float | None = None):
        """The :class:`EstimatorLostTrack` for ``why`` (``"not finite"``, ``"pitch"`` or ``"outside"``
        the table's tip-speed range since ``since``); also what the compiled simulator reports."""
        cq = self.cq
        if why == "pitch":
            plo, phi = cq.pitch_range
            return EstimatorLostTrack(
                f"the {self.name} got a pitch of {math.degrees(beta):.4g} deg at t = {t:.4g} s, outside the "
                f"table's {math.degrees(plo):g} .. {math.degrees(phi):g} deg",
                time=t, estimator=self.name, wind_speed=v, rotor_speed=w,
            )
        exc = _lost(self.name, t, v, w, cq.tsr_range, cq.R)
        if why == "outside":
            exc.args = (exc.args[0] + f" (outside since t = {since:.4g} s)",)
        return exc


# ======================================================================================
# ROSCO's extended Kalman filter
# ======================================================================================


class WindSpeedEKF:
    """ROSCO's extended Kalman filter for the rotor-effective wind speed (module docstring).

    State ``[omega_r, v_t, v_m]``, ``v = v_t + v_m``; discretised as ROSCO does
    (explicit Euler at the sample period ``dt``)::

        omega_r+ = omega_r + dt (T_r(v, omega_r, beta) - n_G T_g) / J
        v_t+     = v_t - dt pi v_m / (2 L) v_t
        v_m+     = v_m
        P+       = F_d P F_d^T + dt Q,   F_d = I + dt dF/dx

    then the measurement update with ``y = omega_r`` (measured rotor speed, or
    generator speed over ``n_G``) and variance ``R_m``.

    Parameters
    ----------
    params : TurbineParameters, optional
    aero : Aerodynamics, optional
    dt : float
        Sample period in s (0.01).
    turbulence_intensity : float
        ROSCO's ``Ti`` (0.18) in ``Q_22 = pi v_m^3 Ti^2 / L``.
    length_scale : float, optional
        ``L`` in m; default ROSCO's ``6 R``.
    q_rotor_speed, q_mean_wind : float
        ``Q_11`` ((rad/s)^2/s, ROSCO 1e-5) and ``Q_33`` ((m/s)^2/s, ROSCO 2^2/600).
    r_rotor_speed : float
        ``R_m`` in (rad/s)^2 (ROSCO 0.02).
    lost_after : float
        Seconds outside the table before the loss of track is reported (module docstring).
    """

    name = "wind-speed EKF"

    def __init__(self, params: TurbineParameters | None = None, aero: Aerodynamics | None = None, *,
                 dt: float = 0.01, turbulence_intensity: float = 0.18, length_scale: float | None = None,
                 q_rotor_speed: float = 1e-5, q_mean_wind: float = 2.0**2 / 600.0, r_rotor_speed: float = 0.02,
                 lost_after: float = 1.0):
        p = nrel5mw() if params is None else params
        self.params = p
        self.aero = default_aerodynamics(p) if aero is None else aero
        self.dt = check_positive("dt", dt)
        self.Ti = check_positive("turbulence_intensity", turbulence_intensity)
        self.L = 6.0 * p.R if length_scale is None else check_positive("length_scale", length_scale)
        self.q11 = check_positive("q_rotor_speed", q_rotor_speed)
        self.q33 = check_positive("q_mean_wind", q_mean_wind)
        self.r = check_positive("r_rotor_speed", r_rotor_speed)
        self._cq = TorqueCoefficient(self.aero)
        self._guard = _TableGuard(self.name, self._cq, lost_after)
        self._J = p.J_1DOF
        self._n = p.n_G
        self.reset(p.omega_r_rated, 16.0)

    @classmethod
    def from_sensors(cls, sensors, params: TurbineParameters | None = None, aero: Aerodynamics | None = None,
                     **kwargs) -> "WindSpeedEKF":
        """The EKF with its measurement variance ``R_m`` taken from the sensor model instead of ROSCO's 0.02.

        ROSCO's ``R_m = 0.02 (rad/s)^2`` is a tuning weight: on the rotor speed
        it stands for a standard deviation of 0.14 rad/s, 11 % of rated speed.
        The sensors of :data:`wtmrc.measure.NREL5MW_SENSORS` read the
        generator speed to 0.1 rad/s, i.e. the rotor speed to ``0.1 / n_G =
        1.0e-3 rad/s``: ``R_m = (sigma^2 + q^2 / 12) / n_G^2`` (noise and
        quantisation of the generator-speed sensor, or of the rotor-speed
        sensor where fitted, unscaled). The sample period is the sensors'.
        Measured on the turbulent scenario (12 and 18 m/s, seed 1, 60 s): RMS
        error of the wind estimate 0.75 and 1.14 m/s, against 1.39 and 1.61 m/s
        with ROSCO's weight.
        """

        if not isinstance(sensors, SensorSettings):
            raise TypeError(f"sensors must be a SensorSettings, got {type(sensors).__name__}")
        p = nrel5mw() if params is None else params
        if sensors.rotor_speed_measured:
            r = sensors.rotor_speed_noise**2 + sensors.rotor_speed_quantum**2 / 12.0
        else:
            r = (sensors.generator_speed_noise**2 + sensors.generator_speed_quantum**2 / 12.0) / p.n_G**2
        r = max(r, (1e-6 * p.omega_r_rated) ** 2)  # ideal sensors: a tiny floor keeps the update regular
        if "r_rotor_speed" in kwargs or "dt" in kwargs:
            raise ValueError("from_sensors sets r_rotor_speed and dt from the sensors; use the constructor instead")
        return cls(p, aero, dt=sensors.sample_period, r_rotor_speed=r, **kwargs)

    def reset(self, rotor_speed: float, wind_speed: float) -> None:
        """Start at ``(omega_r, v_t = 0, v_m = wind_speed)`` with ROSCO's ``P_0 = diag(0.01, 0.01, 1)``."""
        self._x = [float(rotor_speed), 0.0, float(wind_speed)]
        self._P = [[0.01, 0.0, 0.0], [0.0, 0.01, 0.0], [0.0, 0.0, 1.0]]
        self._guard.reset()

    @property
    def wind_speed(self) -> float:
        return self._x[1] + self._x[2]

    @property
    def rotor_speed(self) -> float:
        return self._x[0]

    def update(self, t: float, rotor_speed: float, pitch: float, generator_torque: float) -> float:
        """One sample: predict with the inputs, correct with the measured rotor speed; returns ``v_hat``.

        Raises
        ------
        EstimatorLostTrack
            If the estimate leaves the table (module docstring).
        """
        w, vt, vm = self._x
        v = self._guard(t, vt + vm, w, pitch)
        vm = v - vt
        dt, J, L = self.dt, self._J, self.L
        T_r, d_v, d_w, _ = self._cq.torque(v, w, pitch)
        a = math.pi * vm / (2.0 * L)
        # prediction
        w_p = w + dt * (T_r - self._n * generator_torque) / J
        vt_p = vt - dt * a * vt
        f11 = 1.0 + dt * d_w / J
        f12 = dt * d_v / J
        f22 = 1.0 - dt * a
        f23 = -dt * math.pi * vt / (2.0 * L)
        F = ((f11, f12, f12), (0.0, f22, f23), (0.0, 0.0, 1.0))
        P = self._P
        FP = [[sum(F[i][k] * P[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
        Pp = [[sum(FP[i][k] * F[j][k] for k in range(3)) for j in range(3)] for i in range(3)]
        Pp[0][0] += dt * self.q11
        Pp[1][1] += dt * math.pi * vm**3 * self.Ti**2 / L
        Pp[2][2] += dt * self.q33
        # measurement update, H = [1, 0, 0]
        S = Pp[0][0] + self.r
        K = [Pp[0][0] / S, Pp[1][0] / S, Pp[2][0] / S]
        e = rotor_speed - w_p
        self._x = [w_p + K[0] * e, vt_p + K[1] * e, vm + K[2] * e]
        self._P = [[Pp[i][j] - K[i] * Pp[0][j] for j in range(3)] for i in range(3)]
        return self._x[1] + self._x[2]


# ======================================================================================
# Takagi-Sugeno observer (Gauterin et al. 2016)
# ======================================================================================

#: Wind speeds (m/s) of the observer's linearisation points: 7 to 11 m/s below rated
#: (rated rotor speed, fine pitch, the torque that balances the rotor) and the full-load
#: steady states 12 to 25 m/s, 1 m/s apart.
DEFAULT_OBSERVER_RULES = tuple(float(v) for v in range(7, 26))

#: Pitch offsets (rad) of the TS observer's second premise ``beta - beta_s(v)``: -5, 0, +5 deg.
#: With the wind as the only premise (offset 0 alone) the pitch's deviation from its schedule is
#: extrapolated linearly from ``beta_s(v)`` and the wind estimate is biased (measured on the 16 m/s,
#: seed 1 turbulence with exact rotor speed: 3.3 m/s RMS, bias -1.3 m/s; with these offsets 1.07 m/s,
#: bias -0.04 m/s).
DEFAULT_PITCH_OFFSETS = tuple(math.radians(d) for d in (-5.0, 0.0, 5.0))

#: D-region of the observer poles: decay between 1 and 10 1/s, damping at least 0.7.
DEFAULT_OBSERVER_REGION = DRegion(alpha_min=1.0, alpha_max=10.0, theta=math.acos(0.7))


@dataclass(frozen=True, eq=False)
class WindObserverModel:
    """Affine TS model of the 1-DOF drive train with the wind as a state, ``x = [omega_r, v]``.

    ``dx/dt = sum_k h_k (A_k x + B_k u + a_k)``, ``u = [beta, T_g]``,
    ``y = C x = omega_r``; row 2 of every ``A_k``, ``B_k``, ``a_k`` is zero (the
    wind as a constant disturbance, Gauterin et al.'s model).

    The rules form a grid: wind speeds ``rules`` (premise ``v``) times pitch
    offsets ``pitch_offsets`` from the pitch schedule (premise ``beta -
    beta_s(v)``, ``beta_s`` the pitch of the linearisation points at offset 0,
    interpolated); rule ``k = i * M + j`` is wind ``i``, offset ``j``. With the
    single offset 0 (Gauterin's one premise) the memberships depend on ``v``
    only.

    Attributes
    ----------
    rules : ndarray (N,)
        Wind speeds of the linearisation points, m/s.
    pitch_offsets : ndarray (M,)
        Pitch offsets, rad (strictly increasing).
    schedule_pitch : ndarray (N,)
        ``beta_s`` at ``rules``, rad.
    A : ndarray (N M, 2, 2); B : ndarray (N M, 2, 2); a : ndarray (N M, 2); C : ndarray (1, 2)
    x0, u0 : ndarray (N M, 2)
        Linearisation points ``[omega_r, v]`` and ``[beta, T_g]``.
    """

    rules: np.ndarray
    A: np.ndarray
    B: np.ndarray
    a: np.ndarray
    C: np.ndarray
    x0: np.ndarray
    u0: np.ndarray
    pitch_offsets: np.ndarray = field(default_factory=lambda: np.zeros(1))
    schedule_pitch: np.ndarray | None = None

    @property
    def n_rules(self) -> int:
        """Number of submodels, ``N M``."""
        return int(self.A.shape[0])


def _linearisation_point(aero: Aerodynamics, v: float):
    """``(omega_r, beta, T_g)``: the full-load steady state, or below it rated speed, fine pitch, balancing torque."""
    p = aero.params
    lo, _ = full_load_range(aero)
    if v >= lo:
        op = steady_state(aero, v)
        return op.rotor_speed, op.pitch, op.generator_torque
    w, b = p.omega_r_rated, p.beta_min
    return w, b, aero.rotor_torque(v, w, b) / p.n_G


def wind_observer_model(params: TurbineParameters | None = None, aero: Aerodynamics | None = None,
                        rules=DEFAULT_OBSERVER_RULES, pitch_offsets=DEFAULT_PITCH_OFFSETS) -> WindObserverModel:
    """Linearise the 1-DOF model with the wind as a state at ``rules`` (m/s) x ``pitch_offsets`` (rad).

    Every point is an equilibrium (``f(x0, u0) = 0``): at wind ``v`` the rotor
    speed and pitch ``beta_s(v)`` of the full-load steady state (below the
    full-load region rated speed and fine pitch), the pitch moved by the offset
    (held inside the table), and the generator torque that balances the rotor
    there (torque enters linearly, so the model stays exact in it).
    """
    p = nrel5mw() if params is None else params
    aero = default_aerodynamics(p) if aero is None else aero
    centers = check_increasing("rules", rules, min_length=2)
    offsets = check_increasing("pitch_offsets", pitch_offsets, min_length=1)
    lo_pitch, hi_pitch = float(aero.performance.pitch[0]), float(aero.performance.pitch[-1])
    J, n = p.J_1DOF, p.n_G
    A, B, a, x0, u0, sched = [], [], [], [], [], []
    for v in centers.tolist():
        w, b_s, _ = _linearisation_point(aero, v)
        sched.append(b_s)
        for d in offsets.tolist():
            b = min(max(b_s + d, lo_pitch), hi_pitch)
            Tg = aero.rotor_torque(v, w, b) / n
            Tr, d_v, d_w, d_b = aero.rotor_torque_partials(v, w, b)
            Ai = np.array([[d_w / J, d_v / J], [0.0, 0.0]])
            Bi = np.array([[d_b / J, -n / J], [0.0, 0.0]])
            xi, ui = np.array([w, v]), np.array([b, Tg])
            f0 = np.array([(Tr - n * Tg) / J, 0.0])
            A.append(Ai), B.append(Bi), x0.append(xi), u0.append(ui)
            a.append(f0 - Ai @ xi - Bi @ ui)
    return WindObserverModel(rules=centers, A=np.stack(A), B=np.stack(B), a=np.stack(a),
                             C=np.array([[1.0, 0.0]]), x0=np.stack(x0), u0=np.stack(u0),
                             pitch_offsets=offsets, schedule_pitch=np.array(sched))


@dataclass(frozen=True)
class ObserverVerification:
    """Numpy check of a TS observer design (:func:`verify_ts_wind_observer`).

    Attributes
    ----------
    passed : bool
    lmi_rows : tuple of LMIRow
        ``X > 0`` and every region LMI per rule, with its largest eigenvalue.
    eigenvalues : ndarray (N, 2)
        Eigenvalues of ``A_i - L_i C`` per rule.
    worst_slack : dict
        Smallest region slack over all rules per family (positive: inside).
    """

    passed: bool
    lmi_rows: tuple
    eigenvalues: np.ndarray
    worst_slack: dict

    def worst_margins(self) -> dict:
        """Smallest LMI margin (``-largest eigenvalue``) per family."""
        out: dict = {}
        for r in self.lmi_rows:
            out[r.family] = min(out.get(r.family, math.inf), r.margin)
        return out


@dataclass(frozen=True, eq=False)
class TSWindObserverDesign:
    """Observer gains ``L`` (N, 2, 1) in SI, the certificate ``X`` (scaled coordinates) and its check."""

    model: WindObserverModel
    L: np.ndarray
    X: np.ndarray
    region: DRegion
    scaling: np.ndarray
    status: str
    verification: ObserverVerification


def _region_blocks(region: DRegion, Z: "np.ndarray | object", X, kron):
    """Chilali-Gahinet ``kron(L, X) + kron(M, Z) + kron(M^T, Z^T)`` per family (numpy or cvxpy)."""
    out = {}
    for name, (Lr, M) in region.lmi_matrices().items():
        out[name] = kron(Lr, X) + kron(M, Z) + kron(M.T, Z.T)
    return out


def _scaling(model: WindObserverModel) -> np.ndarray:
    """``T = diag(1 / omega_r,rated, 1 / 10 m/s)`` (the rated speed: the largest of the points)."""
    return np.diag([1.0 / float(model.x0[:, 0].max()), 0.1])


def design_ts_wind_observer(model: WindObserverModel | None = None, region: DRegion = DEFAULT_OBSERVER_REGION,
                            *, margin: float = 1e-6, solver: str = "CLARABEL") -> TSWindObserverDesign:
    """Observer gains ``L_i`` with all poles of ``A_i - L_i C`` in ``region`` and one common Lyapunov matrix.

    Dual of the state-feedback problem: ``eig(A_i - L_i C) = eig(A_i^T - C^T L_i^T)``,
    so with ``Z_i = A_i^T X - C^T W_i`` (``W_i = L_i^T X``) the region LMI
    ``kron(L, X) + kron(M, Z_i) + kron(M^T, Z_i^T) <= -margin I`` is linear in
    ``(X, W_i)``, for every family of :meth:`wtmrc.design.DRegion.lmi_matrices` and every rule
    (the observer error has one sum: ``C`` is common, so no pairs). ``X >= I``
    normalises the homogeneous problem; the objective minimises ``sum_i ||W_i||_F``
    (small gains, poles near the slow edge ``alpha_min``). Solved in scaled
    coordinates ``x_s = T x``, ``T = diag(1 / omega_r,rated, 1 / 10 m/s)``,
    ``y_s = y / omega_r,rated``; the gains are mapped back to SI as
    ``L = T^-1 L_s / omega_r,rated``.

    Raises
    ------
    SynthesisError
        If the solver does not return an optimal solution.
    VerificationError
        If the numpy check fails.
    """
    import cvxpy as cp

    model = wind_observer_model() if model is None else model
    if not isinstance(region, DRegion):
        raise TypeError(f"region must be a DRegion, got {type(region).__name__}")
    margin = check_positive("margin", margin)
    Tm = _scaling(model)
    Ti = np.linalg.inv(Tm)
    S = Tm[0, 0]
    As = np.einsum("ij,njk,kl->nil", Tm, model.A, Ti)
    Cs = S * model.C @ Ti
    X = cp.Variable((2, 2), symmetric=True)
    W = [cp.Variable((1, 2)) for _ in range(model.n_rules)]
    cons = [X >> np.eye(2)]
    for i in range(model.n_rules):
        Z = As[i].T @ X - Cs.T @ W[i]
        for F in _region_blocks(region, Z, X, cp.kron).values():
            k = F.shape[0]
            Fs = 0.5 * (F + F.T)
            cons.append(Fs << -margin * np.eye(k))
    prob = cp.Problem(cp.Minimize(sum(cp.norm(Wi, "fro") for Wi in W)), cons)
    try:
        prob.solve(solver=solver)
    except cp.error.SolverError as exc:
        raise SynthesisError(f"observer LMI: solver {solver} failed ({exc})", status="solver_error") from None
    if prob.status != "optimal":
        raise SynthesisError(f"observer LMI not solved: status {prob.status!r} for {region}", status=str(prob.status))
    Xv = np.asarray(X.value)
    Xv = 0.5 * (Xv + Xv.T)
    Ls = np.stack([np.linalg.solve(Xv, np.asarray(Wi.value).T) for Wi in W])  # (N, 2, 1), scaled
    L = np.einsum("ij,njk->nik", Ti, Ls) * S
    ver = verify_ts_wind_observer(model, L, Xv, region)
    if not ver.passed:
        raise VerificationError(f"observer design failed its numpy check: worst margins {ver.worst_margins()}, "
                                f"worst slack {ver.worst_slack}")
    return TSWindObserverDesign(model=model, L=L, X=Xv, region=region, scaling=Tm, status=str(prob.status),
                                verification=ver)


_DEFAULT_DESIGNS: dict = {}


def default_wind_observer_design(params: TurbineParameters | None = None,
                                 aero: Aerodynamics | None = None) -> TSWindObserverDesign:
    """:func:`design_ts_wind_observer` on :func:`wind_observer_model` with the defaults, solved once per turbine.

    The design is deterministic (fixed solver and settings), so reusing it only
    saves the 1 to 3 s of the LMI solve; the cache key is the turbine
    parameters and the rotor-performance table object.
    """
    p = nrel5mw() if params is None else params
    aero = default_aerodynamics(p) if aero is None else aero
    key = (p, id(aero.performance))
    if key not in _DEFAULT_DESIGNS:
        _DEFAULT_DESIGNS[key] = (design_ts_wind_observer(wind_observer_model(p, aero)), aero.performance)
    return _DEFAULT_DESIGNS[key][0]


def verify_ts_wind_observer(model: WindObserverModel, L, X, region: DRegion, *, tol: float = 0.0) -> ObserverVerification:
    """Recompute, in numpy, ``X > 0``, every region LMI and every eigenvalue of ``A_i - L_i C``.

    ``L`` in SI (N, 2, 1); ``X`` in the scaled coordinates of
    :func:`design_ts_wind_observer`. An LMI passes iff its largest eigenvalue is
    ``< -tol``; an eigenvalue iff every region slack is ``> tol``.
    """
    L = np.asarray(L, dtype=float)
    n = model.n_rules
    if L.shape != (n, 2, 1):
        raise ValueError(f"L must have shape ({n}, 2, 1), got {L.shape}")
    X = np.asarray(X, dtype=float)
    if X.shape != (2, 2):
        raise ValueError(f"X must have shape (2, 2), got {X.shape}")
    Tm = _scaling(model)
    Ti = np.linalg.inv(Tm)
    rows = []
    ext = float(np.linalg.eigvalsh(-0.5 * (X + X.T))[-1])
    rows.append(LMIRow("X > 0", None, None, ext, -ext, ext < -tol))
    eigs = []
    slack_all: dict = {}
    for i in range(n):
        Acl = model.A[i] - L[i] @ model.C
        Acl_s = Tm @ Acl @ Ti  # same eigenvalues, scaled coordinates of X
        Z = Acl_s.T @ X
        for name, F in _region_blocks(region, Z, X, np.kron).items():
            e = float(np.linalg.eigvalsh(0.5 * (F + F.T))[-1])
            rows.append(LMIRow(name, i, None, e, -e, e < -tol))
        ev = np.linalg.eigvals(Acl)
        eigs.append(np.sort_complex(ev))
        for k, val in region.slack(ev).items():
            slack_all[k] = min(slack_all.get(k, math.inf), float(np.min(val)))
    passed = all(r.passed for r in rows) and all(v > tol for v in slack_all.values())
    return ObserverVerification(passed=passed, lmi_rows=tuple(rows), eigenvalues=np.array(eigs), worst_slack=slack_all)


class TSWindObserver:
    """The TS wind observer of Gauterin et al. (2016) running at the sample rate (module docstring).

    ``dx_hat/dt = sum_k h_k (A_k x_hat + B_k u + a_k + L_k (y - omega_hat))``,
    ``x_hat = [omega_hat, v_hat]``, integrated with explicit Euler at ``dt``;
    ``h_k`` triangular on the rules in ``v_hat`` (and, for a model with pitch
    offsets, products with triangular functions of ``beta - beta_s(v_hat)``),
    held at the end rules outside them.
    ``prediction="nonlinear"`` replaces the blended affine model by the table's
    torque (a TS-scheduled nonlinear observer, not Gauterin's) for comparison.

    Parameters
    ----------
    design : TSWindObserverDesign, optional
        Default :func:`default_wind_observer_design` (solved once per turbine).
    params, aero : optional
        The turbine (for ``prediction="nonlinear"`` and the lost-track check).
    dt : float
        Sample period, s.
    prediction : {"ts", "nonlinear"}
    lost_after : float
        Seconds outside the table before the loss of track is reported (module docstring).
    """

    name = "TS wind observer"

    def __init__(self, design: TSWindObserverDesign | None = None, params: TurbineParameters | None = None,
                 aero: Aerodynamics | None = None, *, dt: float = 0.01, prediction: str = "ts",
                 lost_after: float = 1.0):
        if prediction not in ("ts", "nonlinear"):
            raise ValueError(f"prediction must be 'ts' or 'nonlinear', got {prediction!r}")
        p = nrel5mw() if params is None else params
        self.params = p
        self.aero = default_aerodynamics(p) if aero is None else aero
        self.design = default_wind_observer_design(p, self.aero) if design is None else design
        if not isinstance(self.design, TSWindObserverDesign):
            raise TypeError(f"design must be a TSWindObserverDesign, got {type(self.design).__name__}")
        self.dt = check_positive("dt", dt)
        self.prediction = prediction
        m = self.design.model
        self._weights = segment_weights(m.rules.tolist())
        self._M = int(m.pitch_offsets.size)
        self._pitch_weights = segment_weights(m.pitch_offsets.tolist())
        self._sched = m.schedule_pitch.tolist() if m.schedule_pitch is not None else [0.0] * m.rules.size
        self._coef = [
            (m.A[i, 0, 0], m.A[i, 0, 1], m.B[i, 0, 0], m.B[i, 0, 1], m.a[i, 0], self.design.L[i, 0, 0],
             self.design.L[i, 1, 0])
            for i in range(m.n_rules)
        ]
        self._cq = TorqueCoefficient(self.aero)
        self._guard = _TableGuard(self.name, self._cq, lost_after)
        self._J, self._n = p.J_1DOF, p.n_G
        self.reset(p.omega_r_rated, 16.0)

    def reset(self, rotor_speed: float, wind_speed: float) -> None:
        self._x = [float(rotor_speed), float(wind_speed)]
        self._guard.reset()

    @property
    def wind_speed(self) -> float:
        return self._x[1]

    @property
    def rotor_speed(self) -> float:
        return self._x[0]

    def update(self, t: float, rotor_speed: float, pitch: float, generator_torque: float) -> float:
        """One Euler step with the measured rotor speed, pitch and torque; returns ``v_hat``."""
        w, v = self._x
        v = self._guard(t, v, w, pitch)
        k, ha, hb = self._weights(v)
        M = self._M
        if M == 1:
            terms = [(ha, k), (hb, k + 1)] if hb else [(1.0, k)]
        else:
            sched = self._sched
            b_s = ha * sched[k] + (hb * sched[k + 1] if hb else 0.0)
            j, ga, gb = self._pitch_weights(pitch - b_s)
            terms = [(ha * ga, k * M + j)]
            if gb:
                terms.append((ha * gb, k * M + j + 1))
            if hb:
                terms.append((hb * ga, (k + 1) * M + j))
                if gb:
                    terms.append((hb * gb, (k + 1) * M + j + 1))
        c = [0.0] * 7
        for h, idx in terms:
            if h:
                ci = self._coef[idx]
                for q in range(7):
                    c[q] += h * ci[q]
        a11, a12, b1, b2, aff, l1, l2 = c
        e = rotor_speed - w
        if self.prediction == "ts":
            dw = a11 * w + a12 * v + b1 * pitch + b2 * generator_torque + aff
        else:
            T_r = self._cq.torque(v, w, pitch)[0]
            dw = (T_r - self._n * generator_torque) / self._J
        dt = self.dt
        self._x = [w + dt * (dw + l1 * e), v + dt * l2 * e]
        return self._x[1]


# ======================================================================================
# Drive-train state observer (Kalman filter on the 3-DOF + actuator model)
# ======================================================================================


_OBSERVER_GAINS: dict = {}  # the observer's settings, turbine and table digest -> its gains (a few per process)


class DriveTrainObserver:
    """Kalman filter for ``[omega_r, omega_g, delta_theta, T_g]`` (and optionally ``v``) from measured speeds and torque.

    Prediction over one sample ``dt`` (semi-implicit Euler: the speeds first,
    then the torsion with the new speeds, which keeps the 2.2 Hz drive-train
    mode from being amplified by the discretisation; the actuator exactly)::

        omega_r+ = omega_r + dt (T_r(v, omega_r, beta) - d n^2 omega_r + d n omega_g - k n^2 dtheta) / J_r
        omega_g+ = omega_g + dt (d n omega_r - d omega_g + k n dtheta - T_g) / J_g
        dtheta+  = dtheta + dt (omega_r+ - omega_g+ / n)
        T_g+     = T_g + (1 - exp(-dt / tau)) (T_g,d - T_g)
        v+       = v                      (only with wind_state=True: a random walk)

    ``v`` is the wind estimate of a separate wind estimator (``wind_state=False``,
    default) or the filter's own fifth state (``wind_state=True``: a Kalman
    filter on the 3-DOF + actuator model extended by the wind, which sees the
    rotor's acceleration through the shaft torsion and needs no 1-DOF
    simplification). Correction ``x+ = x- + K(v) (y - C x-)``, ``y = [omega_g,
    T_g]`` (and ``omega_r`` first when measured), with ``K`` blended from the
    steady-state Kalman gains of the linearised prediction map at each rule
    (discrete Riccati equation, :func:`scipy.linalg.solve_discrete_are`).

    Parameters
    ----------
    sensors : SensorSettings
        Measurement-noise variances ``R`` and whether the rotor speed is measured.
    params, aero : optional
    rules : array_like
        Wind speeds of the gain schedule (default :data:`DEFAULT_OBSERVER_RULES`).
    wind_state : bool
        Estimate the wind as a state (see above).
    wind_error : float
        Standard deviation (m/s) of the error of the wind that drives the rotor
        equation, its process noise through ``dT_r/dv``: the external
        estimate's error (default 1 m/s) or, with ``wind_state``, the model
        error (default 0.1 m/s).
    wind_noise : float
        With ``wind_state``: intensity of the wind's random walk, (m/s)^2/s
        (default 4: a 2 m/s standard deviation after 1 s; the bandwidth knob.
        Measured on the turbulent scenario, 12 and 18 m/s, seed 1: RMS error
        against the hub wind 0.62 / 0.83 m/s at 2, 0.63 / 0.81 at 5, 0.78 /
        0.89 at 25, 1.2 at 100: a lower intensity lags the wind, a higher one passes more noise).
    tau_T_g_act : float, optional
        Actuator time constant of the model, s; default the turbine's ``params.tau_T_g_act``
        (0.3 s for the NREL 5 MW, the simulator's).
    q_other : float
        Small process noise on the other three states (relative, default 1e-3
        of the rotor-equation level) so that the Riccati equation is regular.
    lost_after : float
        Seconds outside the table before the loss of track is reported (module docstring).

    Notes
    -----
    The one-sample delay of the torque measurement is not modelled (it is
    treated as noise); the torque error it causes is at most the actuator's
    change in 10 ms.
    """

    name = "drive-train observer"

    def __init__(self, sensors, params: TurbineParameters | None = None, aero: Aerodynamics | None = None, *,
                 rules=DEFAULT_OBSERVER_RULES, wind_state: bool = False, wind_error: float | None = None,
                 wind_noise: float = 4.0, tau_T_g_act: float | None = None, q_other: float = 1e-3,
                 lost_after: float = 1.0):
        if not isinstance(sensors, SensorSettings):
            raise TypeError(f"sensors must be a SensorSettings, got {type(sensors).__name__}")
        p = nrel5mw() if params is None else params
        self.params = p
        self.aero = default_aerodynamics(p) if aero is None else aero
        self.sensors = sensors
        self.dt = sensors.sample_period
        self.tau = p.tau_T_g_act if tau_T_g_act is None else check_positive("tau_T_g_act", tau_T_g_act)
        self.wind_state = bool(wind_state)
        if wind_error is None:
            wind_error = 0.1 if self.wind_state else 1.0
        wind_error = check_positive("wind_error", wind_error)
        wind_noise = check_positive("wind_noise", wind_noise)
        q_other = check_positive("q_other", q_other)
        centers = check_increasing("rules", rules, min_length=2)
        self.rules = centers
        self._cq = TorqueCoefficient(self.aero)
        self._guard = _TableGuard(self.name, self._cq, lost_after)
        n = p.n_G
        a11, a12, a13, a21, a22, a23, inv_n, J_r, J_g, _ = plant_coefficients(p)
        self._c = (a11, a12, a13, a21, a22, a23, 1.0 / J_g, 1.0 / J_r, inv_n)
        self._act = 1.0 - math.exp(-self.dt / self.tau)
        self.measured_rotor = sensors.rotor_speed_measured
        rows = ([0] if self.measured_rotor else []) + [1, 3]
        self._rows = rows
        nx = 5 if self.wind_state else 4
        self.n_states = nx
        C = np.zeros((len(rows), nx))
        for r, s_ in enumerate(rows):
            C[r, s_] = 1.0
        var = {0: sensors.rotor_speed_noise**2, 1: sensors.generator_speed_noise**2, 3: sensors.generator_torque_noise**2}
        # a floor on R: quantisation (q^2/12) and a tiny regulariser so that ideal sensors stay regular
        quant = {0: sensors.rotor_speed_quantum, 1: sensors.generator_speed_quantum, 3: sensors.generator_torque_quantum}
        scale = {0: p.omega_r_rated, 1: p.omega_g_rated, 3: p.T_g_rated}
        Rm = np.diag([var[k] + quant[k] ** 2 / 12.0 + (1e-6 * scale[k]) ** 2 for k in rows])
        key = (p, self.aero.params, table_digest(self.aero), sensors, tuple(centers.tolist()), self.wind_state,
               wind_error, wind_noise, self.tau, q_other)
        K = _OBSERVER_GAINS.get(key)
        if K is None:
            K = self._steady_state_gains(C, Rm, wind_error, wind_noise, q_other)
            K.flags.writeable = False
            if len(_OBSERVER_GAINS) >= 64:
                _OBSERVER_GAINS.clear()
            K = _OBSERVER_GAINS.setdefault(key, K)
        self.K = K
        self._K_flat = self.K.ravel().tolist()  # rule, state, reading (observer_correct's layout)
        self._weights = segment_weights(centers.tolist())
        x_init = [p.omega_r_rated, p.omega_g_rated, p.T_g_rated / (p.k_S * n), p.T_g_rated]
        self.reset(x_init + ([16.0] if self.wind_state else []))

    def _steady_state_gains(self, C, Rm, wind_error, wind_noise, q_other) -> np.ndarray:
        """The steady-state Kalman gain at each rule (class docstring): ``(rules, states, readings)``."""
        from scipy.linalg import solve_discrete_are

        p, n, nx = self.params, self.params.n_G, self.n_states
        gains = []
        for v in self.rules.tolist():
            w, b, Tg = _linearisation_point(self.aero, v)
            x0 = [w, w * n, Tg / (p.k_S * n), Tg] + ([v] if self.wind_state else [])
            Ad = self._jacobian(x0, b, Tg, v)
            d_v = self.aero.rotor_torque_partials(v, w, b)[1]
            q_w = (self.dt * d_v * wind_error / p.J_r) ** 2
            q = [q_w, q_other * q_w * n * n, q_other * q_w * self.dt**2, q_other * (1e-3 * p.T_g_rated) ** 2]
            if self.wind_state:
                q.append(wind_noise * self.dt)
            Q = np.diag(q)
            P = solve_discrete_are(Ad.T, C.T, Q, Rm)
            K = P @ C.T @ np.linalg.inv(C @ P @ C.T + Rm)
            err = np.linalg.eigvals((np.eye(nx) - K @ C) @ Ad)
            if np.max(np.abs(err)) >= 1.0:
                raise VerificationError(f"drive-train observer at {v:g} m/s is not stable: |eig| = {np.abs(err).max():.6f}")
            gains.append(K)
        return np.stack(gains)

    def _step(self, x, beta, T_d, v):
        """The prediction map (class docstring) on Python floats; returns the new state."""
        w_r, w_g, dth, T_g = x[0], x[1], x[2], x[3]
        if self.wind_state:
            v = x[4]
        T_r = self._cq.torque(v, w_r, beta)[0]
        w_r1, w_g1, dth1, T_g1 = observer_predict(self._c, self._act, self.dt, T_r, w_r, w_g, dth, T_g, T_d)
        return [w_r1, w_g1, dth1, T_g1, v] if self.wind_state else [w_r1, w_g1, dth1, T_g1]

    def _jacobian(self, x0, beta, T_d, v) -> np.ndarray:
        """Jacobian of :meth:`_step` in the state, by central differences (steps relative to each state)."""
        nx = len(x0)
        J = np.zeros((nx, nx))
        for j in range(nx):
            h = 1e-6 * max(abs(x0[j]), 1e-6)
            xp, xm = list(x0), list(x0)
            xp[j] += h
            xm[j] -= h
            J[:, j] = (np.array(self._step(xp, beta, T_d, v)) - np.array(self._step(xm, beta, T_d, v))) / (2 * h)
        return J

    def reset(self, state, wind_speed: float | None = None) -> None:
        """Start at ``state = [omega_r, omega_g, delta_theta, T_g]`` (and ``wind_speed`` for the wind state)."""
        x = [float(a) for a in as_vector("state", state)]
        if self.wind_state and len(x) == 4:
            if wind_speed is None:
                raise ValueError("wind_speed is required to reset an observer with a wind state")
            x.append(float(wind_speed))
        if len(x) != self.n_states:
            raise ValueError(f"state must have length {self.n_states}, got {len(x)}")
        self._x = x
        self._guard.reset()

    @property
    def state(self) -> list[float]:
        return list(self._x)

    @property
    def wind_speed(self) -> float:
        """The wind state (``wind_state=True`` only)."""
        if not self.wind_state:
            raise AttributeError("this observer has no wind state (wind_state=False)")
        return self._x[4]

    @property
    def rotor_speed(self) -> float:
        return self._x[0]

    # -- the filter as flat numbers (the simulator's compiled estimator row) ----------------
    @property
    def coefficients(self) -> tuple:
        """The prediction's coefficients ``(a11, a12, a13, a21, a22, a23, 1 / J_g, 1 / J_r, 1 / n)``.

        From :func:`wtmrc.plant.models.plant_coefficients`; the ``c`` of
        :func:`wtmrc.measure.steps.observer_predict`.
        """
        return self._c

    @property
    def actuator_gain(self) -> float:
        """``1 - exp(-dt / tau)``: the exact step of the torque actuator over one sample."""
        return self._act

    @property
    def corrected_states(self) -> list[int]:
        """The state each measured reading corrects (``[0, 1, 3]`` with the rotor speed measured, else ``[1, 3]``)."""
        return list(self._rows)

    @property
    def lost_after(self) -> float:
        """Seconds the wind estimate may stay outside the table before the loss of track is reported."""
        return self._guard.lost_after

    @property
    def outside_since(self) -> float:
        """When the wind estimate left the table's tip-speed range (s; NaN while inside)."""
        return math.nan if self._guard.since is None else self._guard.since

    def restore(self, state, outside_since: float) -> None:
        """Continue from ``state`` (as :attr:`state`) and :attr:`outside_since`, as after the samples that led there."""
        x = [float(a) for a in state]
        if len(x) != self.n_states:
            raise ValueError(f"state must have length {self.n_states}, got {len(x)}")
        self._x = x
        self._guard.since = None if math.isnan(outside_since) else float(outside_since)

    def lost_track(self, code: int, t: float, v: float, w: float, beta: float, *,
                   since: float = math.nan) -> EstimatorLostTrack:
        """The :class:`EstimatorLostTrack` the observer raises for a loss-of-track ``code`` (:mod:`wtmrc.measure.steps`).

        ``v``, ``w``, ``beta`` are the wind estimate, the rotor speed and the
        pitch at time ``t``, ``since`` the time the estimate left the table (NaN: never).
        """
        return self._guard.lost(LOST_REASONS[code], t, v, w, beta, since=None if math.isnan(since) else since)

    def update(self, t: float, measurement, pitch: float, torque_demand: float, wind_speed: float | None = None):
        """One sample: predict over ``dt`` with the previous inputs, correct with ``measurement``.

        ``measurement`` is a :class:`wtmrc.measure.Measurement`; ``pitch``
        (rad) and ``torque_demand`` (N m) are the inputs that acted over the
        last sample; ``wind_speed`` is the external wind estimate (m/s; not
        used with ``wind_state``). Returns the state (list).

        Raises
        ------
        EstimatorLostTrack
            With ``wind_state``, if the wind estimate leaves the table.
        """
        if self.wind_state:
            v = self._x[4] = self._guard(t, self._x[4], self._x[0], pitch)
        else:
            v = wind_speed
            self._guard(t, v, self._x[0], pitch)  # an external estimate: checked, not changed
        x = self._step(self._x, pitch, torque_demand, v)
        y = ([measurement.rotor_speed] if self.measured_rotor else []) + [measurement.generator_speed,
                                                                         measurement.generator_torque]
        e = [y[r] - x[s_] for r, s_ in enumerate(self._rows)]
        k, ha, hb = self._weights(v)
        observer_correct(x, 0, self._K_flat, 0, len(x), len(e), k, ha, hb, e, 0)
        self._x = x
        return x


def wind_noise_intensity(mean_speed: float, time_scale: float, *, category: str = "B", hub_height: float = 90.0,
                         rotor_effective: bool = False, rotor_radius: float = 63.0, gamma: float = 1.3,
                         f_max: float = 10.0) -> float:
    """Random-walk intensity (m/s)^2/s that matches IEC turbulence over ``time_scale``: ``D(T) / T``.

    A random walk of intensity ``q`` has increments of variance ``q T`` over
    ``T`` seconds; the turbulence has ``D(T) = 2 int S(f) |H(f)|^2 (1 - cos 2
    pi f T) df`` (its structure function), ``S`` the Kaimal spectrum of
    :func:`wtmrc.plant.kaimal_spectrum` with ``sigma_1`` of ``category``, and
    ``|H|^2 = 1 / (1 + (2 pi f tau)^2)``, ``tau = gamma R / V``, for the
    rotor-effective wind of :func:`wtmrc.plant.rotor_effective_filter`
    (``rotor_effective=True``), else 1. Integrated up to ``f_max`` (the
    Nyquist frequency of the generated series' 0.05 s samples).

    This is the physical reading of :class:`DriveTrainObserver`'s
    ``wind_noise``: for the point (hub-height) series at the scale of the
    observer's measured lag, 0.15 s, it gives 1.9, 3.4 and 4.3 (m/s)^2/s at 12,
    16 and 18 m/s, around the default 4; the rotor-effective wind is smooth
    (``D`` grows like ``T^2``), about 0.03 to 0.1 at ``T = 1`` s, and an
    observer told so is about twice as accurate on it (measured, 12 and 18
    m/s, seed 1, 60 s: 0.09 and 0.12 m/s at ``wind_noise = 0.1``, against 0.26
    at 4).
    """
    from scipy.integrate import quad


    v = check_positive("mean_speed", mean_speed)
    T = check_positive("time_scale", time_scale)
    f_max = check_positive("f_max", f_max)
    sigma = float(sigma_1(v, category))
    tau = check_positive("gamma", gamma) * check_positive("rotor_radius", rotor_radius) / v

    def spectrum(f):
        h2 = 1.0 / (1.0 + (2.0 * math.pi * f * tau) ** 2) if rotor_effective else 1.0
        return kaimal_spectrum(f, v, sigma, hub_height) * h2

    # D = 2 (int S - int S cos(2 pi f T)); the oscillating part with QUADPACK's cosine weight
    total = quad(spectrum, 0.0, f_max, limit=500)[0]
    oscillating = quad(spectrum, 0.0, f_max, weight="cos", wvar=2.0 * math.pi * T, limit=500)[0]
    return 2.0 * (total - oscillating) / T
