"""A controller on what the turbine measures: sensors, estimators, then the controller, as one :class:`wtmrc.control.Controller`.

:class:`EstimatedMeasurements` wraps any simulation controller (the MRC PDC
controller :class:`wtmrc.control.MRCPDCController`, the PI baseline
:class:`wtmrc.control.PIBaseline`, a user's own). At every sample its
``command``

1. turns the true plant state the simulator passes into a noisy, quantised,
   delayed :class:`wtmrc.measure.Measurement` (generator speed, rotor speed if
   fitted, pitch, generator torque; :class:`wtmrc.measure.Sensors`, seeded
   from the run's seed in a stream of its own);
2. runs the wind-speed estimator and, if asked, further "monitor" wind
   estimators on the same measurements (for comparison; they do not feed the
   controller). By default (``wind_estimator="observer"``) the wind is the
   fifth state of the drive-train Kalman filter
   (:class:`wtmrc.measure.DriveTrainObserver` with ``wind_state=True``):
   measured on turbulent runs it has the smallest error of the three
   (``tests/test_estimation.py``, the chapter "On measured signals"); ROSCO's EKF
   (``"ekf"``, :class:`wtmrc.measure.WindSpeedEKF`) and the TS observer of
   Gauterin et al. (``"ts"``, :class:`wtmrc.measure.TSWindObserver`) are the
   alternatives;
3. builds the premise from the wind estimate through the same first-order
   filter the simulator uses on the true wind (``tau_premise``, 2 s), so the
   controller's premise is the estimated counterpart of the simulator's;
4. runs the drive-train observer (:class:`wtmrc.measure.DriveTrainObserver`)
   for ``[omega_r, omega_g, delta_theta, T_g]`` (the same filter as in 2. by
   default);
5. calls the inner controller with the estimated plant state and the
   estimated premise.

Discrete estimators, integrated controller
------------------------------------------
The estimators are discrete-time filters updated inside ``command`` at the
sensors' sampling rate (100 Hz: every step of the default simulation, as on a
turbine's controller), not states of the ODE: their state is this object's,
the wrapper's :attr:`state_names` are the inner controller's, and the
simulator integrates only those. Between samples the estimates are held, and
the inner controller's ``derivatives`` gets the held estimates (a sampled
controller). The pitch the sensor reads at a sample is the pitch the
simulator applied over the previous step (the wrapper learns it from
``u_applied``); the torque demand the observer's actuator model gets is the
applied demand, which the controller knows.

``initial_state`` restarts the noise stream and puts every estimator at the
true initial steady state, so a run is reproducible and starts bumpless.

When an estimator loses track
-----------------------------
An estimator that loses track raises :class:`wtmrc.measure.EstimatorLostTrack`.
With ``on_lost_track="diverge"`` (default) the wrapper keeps it in
:attr:`lost_track` and returns a non-finite command, which today's simulator
reports as a divergence at that time ("non-finite controller command ... at
t = ..."); with ``"raise"`` the exception propagates out of
:func:`wtmrc.sim.simulate` (for a simulator that turns it into its own
divergence report). A monitor that loses track stops being updated and is
recorded as NaN; the run goes on.

Certification: see :mod:`wtmrc.measure` ("What is and is not certified").
"""

from __future__ import annotations

import math

import numpy as np

from wtmrc._io import write_columns
from wtmrc._validation import check_finite, check_positive
from wtmrc.control.mrc_controller import MRCPDCController
from wtmrc.control.pi import PIBaseline
from wtmrc.control.speed_filter import LowPassFilter
from wtmrc.exceptions import EstimatorLostTrack
from wtmrc.measure import steps as layout
from wtmrc.measure.estimation import (
    DriveTrainObserver,
    TSWindObserver,
    WindSpeedEKF,
)
from wtmrc.measure.sensors import NREL5MW_SENSORS, SIGNALS, Sensors, SensorSettings, sample_due
from wtmrc.plant.cq_table import cq_table_of
from wtmrc.plant.turbine import Aerodynamics, default_aerodynamics, nrel5mw

#: Names accepted for ``wind_estimator`` (``"observer"``: the drive-train observer's own wind state) and
#: ``monitors`` (``"ekf"``: ROSCO's EKF with ROSCO's noise settings; ``"ekf-sensors"``: the same EKF
#: with its measurement variance from the sensor model, :meth:`wtmrc.measure.WindSpeedEKF.from_sensors`;
#: ``"ts"``: the TS observer).
WIND_ESTIMATORS = ("ekf", "ekf-sensors", "ts", "observer")


#: What a simulation's controller gets: the exact plant state (``"ideal"``, the paper's assumption and the
#: default everywhere) or :class:`EstimatedMeasurements` around the controller (``"estimated"``).
MEASUREMENTS = ("ideal", "estimated")


#: Columns a CSV of an ``estimated`` run adds to :data:`wtmrc.sim.COLUMNS` (:func:`write_csv`).
ESTIMATE_COLUMNS = ("wind_speed_estimate", "rotor_speed_estimate", "torsion_angle_estimate")


#: Targets on the turbulent scenario with estimated measurements (the chapter "On measured signals"): RMS error of the wind
#: estimate after 10 s (m/s) and the torque's RMS error against the reference model without the 3 s
#: after each reference step (p.u., ``torque_rms_error_settled`` of :func:`wtmrc.study.turbulent_summary`).
WIND_ESTIMATE_TARGET = 0.5


TORQUE_TARGET = 0.015


#: What the wrapper does when its wind estimator loses track.
LOST_TRACK_MODES = ("diverge", "raise")


def _make_estimator(spec, params, aero, dt, sensors):
    if isinstance(spec, str):
        if spec == "ekf":
            return WindSpeedEKF(params, aero, dt=dt)
        if spec == "ekf-sensors":
            return WindSpeedEKF.from_sensors(sensors, params, aero)
        if spec == "ts":
            return TSWindObserver(None, params, aero, dt=dt)
        raise ValueError(f"wind estimator must be one of {WIND_ESTIMATORS} or an estimator object, got {spec!r}")
    for name in ("reset", "update"):
        if not callable(getattr(spec, name, None)):
            raise ValueError(f"a wind estimator must have a method {name!r}; {type(spec).__name__} has not")
    return spec


class EstimatedMeasurements:
    """Sensors + estimators + a controller, as a :class:`wtmrc.control.Controller` (module docstring).

    Parameters
    ----------
    controller : Controller
        The inner controller, e.g. ``wtmrc.study.registry.build()`` or
        ``wtmrc.control.PIBaseline.tuned()``.
    sensors : SensorSettings
        Default :data:`wtmrc.measure.NREL5MW_SENSORS`.
    seed : int
        The run's seed (the noise stream is derived from it).
    wind_estimator : {"ekf", "ekf-sensors", "ts", "observer"} or estimator
        Feeds the premise. ``"observer"`` (default): the drive-train
        observer with the wind as its fifth state (:class:`DriveTrainObserver`
        with ``wind_state=True``); ``"ekf"``: ROSCO's EKF with ROSCO's noise
        settings; ``"ekf-sensors"``: the same EKF with the measurement variance
        of ``sensors`` (:meth:`wtmrc.measure.WindSpeedEKF.from_sensors`); ``"ts"``: the TS
        observer with its default design.
    monitors : sequence of {"ekf", "ekf-sensors", "ts"} or dict name -> estimator
        Further wind estimators run on the same measurements, recorded only.
    state_observer : bool
        Estimate the drive-train states with :class:`DriveTrainObserver`
        (default). ``False``: the controller gets the measured generator speed
        and torque, the wind estimator's rotor speed and the steady-state
        torsion ``T_g / (k_S n_G)`` of the measured torque.
    speed_filter : LowPassFilter or None
        If given, the generator speed passed to the controller is the measured
        one through this filter (ROSCO's, for the PI: ``PIBaseline.tuned()``
        with ``speed_filter=LowPassFilter()``); the other states stay as above.
        Refused for a controller that filters the speed itself (a PI with
        ``speed_filter_tau``, e.g. :func:`wtmrc.control.rosco_pi_baseline`):
        filtering twice adds lag (measured: 6.4 % against 4.3 % rotor-speed RMS
        at 16 m/s).
    params, aero : optional
        The turbine (NREL 5 MW and its table by default).
    tau_premise : float
        Time constant of the premise filter on the wind estimate, s (2).
    on_lost_track : {"diverge", "raise"}
    record : bool
        Keep the estimates of every sample (:meth:`history`).
    observer_options : dict, optional
        Keywords of :class:`DriveTrainObserver` (``wind_noise``, ``wind_error``, ...), e.g.
        ``{"wind_noise": wtmrc.measure.wind_noise_intensity(v, 1.0, rotor_effective=True)}``
        for a plant that sees the rotor-effective wind.

    Raises
    ------
    ValueError
        For a controller without the protocol's methods, bad sensor settings,
        an unknown estimator name or lost-track mode.
    """

    def __init__(self, controller, sensors: SensorSettings = NREL5MW_SENSORS, *, seed: int,
                 wind_estimator="observer", monitors=(), state_observer: bool = True,
                 speed_filter: LowPassFilter | None = None, params=None, aero=None, tau_premise: float = 2.0,
                 on_lost_track: str = "diverge", record: bool = True, observer_options: dict | None = None):

        for name in ("initial_state", "command", "derivatives", "reference_output"):
            if not callable(getattr(controller, name, None)):
                raise TypeError(f"controller must implement the Controller protocol; it has no method {name!r}")
        if not isinstance(sensors, SensorSettings):
            raise TypeError(f"sensors must be a SensorSettings, got {type(sensors).__name__}")
        if on_lost_track not in LOST_TRACK_MODES:
            raise ValueError(f"on_lost_track must be one of {LOST_TRACK_MODES}, got {on_lost_track!r}")
        if speed_filter is not None and not isinstance(speed_filter, LowPassFilter):
            raise TypeError(f"speed_filter must be a LowPassFilter or None, got {type(speed_filter).__name__}")
        if speed_filter is not None and getattr(controller, "speed_filter_tau", None) is not None:
            raise ValueError(
                "the controller filters the generator speed itself (speed_filter_tau = "
                f"{controller.speed_filter_tau:g} s); pass speed_filter=None or a controller without its own filter"
            )
        self.controller = controller
        self.sensor_settings = sensors
        self.params = nrel5mw() if params is None else params
        self.aero = default_aerodynamics(self.params) if aero is None else aero
        self.sensors = Sensors(sensors, seed=seed)
        self.seed = self.sensors.seed
        dt = sensors.sample_period
        if speed_filter is not None and abs(speed_filter.dt - dt) > 1e-12:
            raise ValueError(f"speed_filter.dt = {speed_filter.dt:g} s must equal the sample period {dt:g} s")
        if observer_options is not None and not isinstance(observer_options, dict):
            raise ValueError(f"observer_options must be a dict or None, got {type(observer_options).__name__}")
        self._spec = dict(wind_estimator=wind_estimator, monitors=monitors, state_observer=state_observer,
                          speed_filter=speed_filter, tau_premise=tau_premise, on_lost_track=on_lost_track,
                          record=record, observer_options=observer_options)
        self.joint = isinstance(wind_estimator, str) and wind_estimator == "observer"
        if self.joint and not state_observer:
            raise ValueError("wind_estimator='observer' needs state_observer=True (the observer estimates the wind)")
        self.estimator = None if self.joint else _make_estimator(wind_estimator, self.params, self.aero, dt, sensors)
        items = monitors.items() if isinstance(monitors, dict) else ((m, m) for m in monitors)
        self.monitors = {}
        for k, v in items:
            if v == "observer":
                raise ValueError("monitors must be 'ekf', 'ts' or estimator objects; 'observer' can only feed the premise")
            self.monitors[str(k)] = _make_estimator(v, self.params, self.aero, dt, sensors)
        self.observer = (DriveTrainObserver(sensors, self.params, self.aero, wind_state=self.joint,
                                            **(observer_options or {}))
                         if state_observer else None)
        self.speed_filter = speed_filter
        self.tau_premise = check_positive("tau_premise", tau_premise)
        self._premise_gain = 1.0 - math.exp(-dt / self.tau_premise)
        self.on_lost_track = on_lost_track
        self.record = bool(record)
        self.period = dt
        self.state_names = tuple(controller.state_names)
        self.lost_track: EstimatorLostTrack | None = None
        self.monitor_lost: dict = {}
        self._log: list = []
        self._xhat = [0.0] * 4
        self._zhat = self._vhat = 0.0
        self._inputs = None

    # ------------------------------------------------------------------ estimates
    @property
    def n_states(self) -> int:
        return len(self.state_names)

    @property
    def rules(self):
        """The inner controller's rules (``None`` for a controller without), for :func:`wtmrc.study.run`'s range check."""
        return getattr(self.controller, "rules", None)

    @property
    def wind_speed_estimate(self) -> float:
        """The wind estimate feeding the premise, m/s (latest sample)."""
        return self._vhat

    @property
    def premise_estimate(self) -> float:
        """The premise the controller gets: the wind estimate through the premise filter, m/s."""
        return self._zhat

    @property
    def rotor_speed_estimate(self) -> float:
        return self._xhat[0]

    @property
    def generator_speed_estimate(self) -> float:
        return self._xhat[1]

    @property
    def torsion_angle_estimate(self) -> float:
        return self._xhat[2]

    @property
    def plant_estimate(self) -> tuple:
        """``(omega_r, omega_g, delta_theta, T_g)`` as passed to the controller."""
        return tuple(self._xhat)

    # ------------------------------------------------------------------ protocol
    def initial_state(self, x_plant0, u0, z0, refs0):
        x0 = [float(a) for a in x_plant0]
        z0 = float(z0)
        self.sensors.reset()
        if self.estimator is not None:
            self.estimator.reset(x0[0], z0)
        for m in self.monitors.values():
            m.reset(x0[0], z0)
        if self.observer is not None:
            self.observer.reset(x0, z0)
        if self.speed_filter is not None:
            self.speed_filter.reset(x0[1])
        self._xhat = list(x0)
        self._vhat = z0
        self._zhat = z0
        self._beta = float(u0[0])
        self._T_d = float(u0[1])
        self._inputs = None  # (pitch, torque) measured at the previous sample
        self._samples = 0
        self.lost_track = None
        self.monitor_lost = {}
        self._log = []
        return self.controller.initial_state(x_plant0, u0, z0, refs0)

    def _sample(self, t, x_plant):
        m = self.sensors.measure(t, x_plant[1], x_plant[0], self._beta, x_plant[3])
        y = m.rotor_speed if m.rotor_speed is not None else m.generator_speed / self.params.n_G
        pitch, torque = self._inputs if self._inputs is not None else (m.pitch, m.generator_torque)
        try:
            if self.estimator is not None:
                v = self.estimator.update(t, y, pitch, torque)
                if self.observer is not None:
                    xh = list(self.observer.update(t, m, pitch, self._T_d, v))
            else:
                xh = list(self.observer.update(t, m, pitch, self._T_d))
                v = xh.pop()
        except EstimatorLostTrack as exc:
            self.lost_track = exc
            if self.on_lost_track == "raise":
                raise
            return
        mon = []
        for name, est in self.monitors.items():
            if name in self.monitor_lost:
                mon.append(math.nan)
                continue
            try:
                mon.append(est.update(t, y, pitch, torque))
            except EstimatorLostTrack as exc:
                self.monitor_lost[name] = exc
                mon.append(math.nan)
        self._vhat = v
        self._zhat += self._premise_gain * (v - self._zhat)
        if self.observer is None:
            p = self.params
            xh = [self.estimator.rotor_speed, m.generator_speed, m.generator_torque / (p.k_S * p.n_G), m.generator_torque]
        if self.speed_filter is not None:
            xh[1] = self.speed_filter(m.generator_speed)
        self._xhat = xh
        self._inputs = (m.pitch, m.generator_torque)
        if self.record:
            self._log.append((t, v, self._zhat, xh[0], xh[1], xh[2], xh[3], *mon))

    def command(self, t, xc, x_plant, z, refs):
        if sample_due(t, self._samples, self.period):
            self._samples += 1
            if self.lost_track is None:
                self._sample(t, x_plant)
        if self.lost_track is not None:
            return (math.nan, math.nan)
        return self.controller.command(t, xc, self._xhat, self._zhat, refs)

    def derivatives(self, t, xc, x_plant, z, refs, u_cmd, u_applied):
        self._beta = u_applied[0]
        self._T_d = u_applied[1]
        return self.controller.derivatives(t, xc, self._xhat, self._zhat, refs, u_cmd, u_applied)

    def reference_output(self, t, xc, refs):
        return self.controller.reference_output(t, xc, refs)

    # ------------------------------------------------------------------ compiled simulation
    def kernel_estimator(self, params, aero, dt: float, n_steps: int):
        """The estimator row of the simulator's compiled kernel, or ``None`` where this wrapper runs as Python.

        :func:`wtmrc.sim.simulate` calls it after ``initial_state``. The
        compiled form covers the default configuration: the drive-train observer
        feeding the premise (``wind_estimator="observer"``), no monitors, with or without
        ``speed_filter``, ``on_lost_track="diverge"``, a sample every simulation
        step, the plant's own turbine and table, and the built-in MRC PDC
        controller or PI baseline inside (not a subclass). Anything else runs
        through this object's Python methods; the results are the same to
        rounding (``tests/test_measured.py``). The noise of the whole
        run is drawn beforehand from the sensors' stream
        (:meth:`wtmrc.measure.Sensors.normals`).
        """
        obs = self.observer
        if not (self.joint and obs is not None and not self.monitors and self.on_lost_track == "diverge"
                and type(self.controller) in (MRCPDCController, PIBaseline)):
            return None
        if abs(dt - self.period) > 1e-12 * self.period or cq_table_of(aero) is not cq_table_of(self.aero):
            return None
        try:
            if params != self.params:
                return None
        except (ValueError, TypeError):  # parameters that do not compare: not the same turbine for sure
            return None
        rows = obs.corrected_states
        m, nr, n1 = len(rows), len(obs.rules), int(n_steps) + 1
        o_k = layout.E_HEAD
        o_cen = o_k + nr * 5 * m
        o_noise = o_cen + nr
        o_raw = o_noise + 4 * n1
        o_hist = o_raw + 4 * n1
        e = np.zeros(o_hist + layout.N_HISTORY * n1)
        e[layout.E_M], e[layout.E_NR], e[layout.E_ACT], e[layout.E_ZG] = m, nr, obs.actuator_gain, self._premise_gain
        e[layout.E_LOST_AFTER], e[layout.E_DT] = obs.lost_after, obs.dt
        e[layout.E_C:layout.E_C + 9] = obs.coefficients
        e[layout.E_ROW:layout.E_ROW + m] = rows
        # the reading each row is corrected with (its index in the sensors' order, SIGNALS)
        reading = {0: SIGNALS.index("rotor_speed"), 1: SIGNALS.index("generator_speed"),
                   3: SIGNALS.index("generator_torque")}
        e[layout.E_YROW:layout.E_YROW + m] = [reading[row] for row in rows]
        e[layout.E_X:layout.E_X + 5] = obs.state
        e[layout.E_Z] = self._zhat
        e[layout.E_SINCE] = obs.outside_since
        if self._inputs is not None:
            e[layout.E_HAVE_IN], e[layout.E_PIN], e[layout.E_TIN] = 1.0, *self._inputs
        e[layout.E_O_K], e[layout.E_O_CEN], e[layout.E_O_HIST] = o_k, o_cen, o_hist
        self.sensors.write_kernel_row(e, o_noise, n1)
        e[layout.E_XH:layout.E_XH + 4] = self._xhat
        sf = self.speed_filter
        if sf is not None:
            e[layout.E_SF] = 1.0
            e[layout.E_SF_B:layout.E_SF_Y + 2] = sf.flat_parameters()  # E_SF_B, _A, _U, _Y: 3, 2, 2, 2 in a row
        e[o_k:o_cen] = obs.K.ravel()
        e[o_cen:o_noise] = obs.rules
        return e

    def kernel_finished(self, e) -> None:
        """Take back the estimates, the history and a loss of track from the compiled run (row ``e``)."""
        obs = self.observer
        n = int(e[layout.E_NS])
        if self.record:  # the history as the array history() builds from the Python path's tuples
            o = int(e[layout.E_O_HIST])
            self._log = e[o:o + layout.N_HISTORY * n].reshape(n, layout.N_HISTORY).copy()
        x = e[layout.E_X:layout.E_X + 5].tolist()
        obs.restore(x, float(e[layout.E_SINCE]))
        self._xhat = e[layout.E_XH:layout.E_XH + 4].tolist()
        self._vhat = x[4]
        if self.speed_filter is not None:
            self.speed_filter.restore(e[layout.E_SF_U:layout.E_SF_U + 2], e[layout.E_SF_Y:layout.E_SF_Y + 2])
        self._zhat = float(e[layout.E_Z])
        if e[layout.E_HAVE_IN] != 0.0:
            self._inputs = (float(e[layout.E_PIN]), float(e[layout.E_TIN]))
        code = int(e[layout.E_LOST])
        if code:
            self.lost_track = obs.lost_track(code, float(e[layout.E_LOST_T]), float(e[layout.E_LOST_V]),
                                             float(e[layout.E_LOST_W]), float(e[layout.E_LOST_B]),
                                             since=float(e[layout.E_LOST_SINCE]))

    # ------------------------------------------------------------------ helpers
    def with_controller(self, controller) -> "EstimatedMeasurements":
        """The same wrapper (sensors, seed, estimators, options) around another ``controller``."""
        return EstimatedMeasurements(controller, self.sensor_settings, seed=self.seed, params=self.params,
                                     aero=self.aero, **self._spec)

    def with_reference_time_constants(self, tau_omega_r=None, tau_T_g=None) -> "EstimatedMeasurements":
        """The same wrapper around ``controller.with_reference_time_constants(...)`` (for the scenarios)."""
        return self.with_controller(
            self.controller.with_reference_time_constants(tau_omega_r=tau_omega_r, tau_T_g=tau_T_g))

    def history(self) -> dict:
        """Estimates of every sample since ``initial_state``: a dict of arrays.

        Keys: ``time``, ``wind_speed_estimate``, ``premise_estimate``,
        ``rotor_speed_estimate``, ``generator_speed_estimate``,
        ``torsion_angle_estimate``, ``generator_torque_estimate`` and
        ``wind_speed_estimate_<name>`` per monitor.
        """
        keys = ["time", "wind_speed_estimate", "premise_estimate", "rotor_speed_estimate",
                "generator_speed_estimate", "torsion_angle_estimate", "generator_torque_estimate"]
        keys += [f"wind_speed_estimate_{name}" for name in self.monitors]
        if len(self._log) == 0:
            return {k: np.zeros(0) for k in keys}
        cols = np.array(self._log, dtype=float).T
        return dict(zip(keys, cols))

    def __repr__(self) -> str:
        return (f"EstimatedMeasurements({type(self.controller).__name__}, estimator={type(self.estimator).__name__}, "
                f"monitors={list(self.monitors)}, observer={self.observer is not None}, seed={self.seed})")


def wind_estimate_errors(result, wrapper: EstimatedMeasurements, *, after: float = 10.0) -> dict:
    """RMS errors of the wrapper's estimates against the simulation ``result``, from ``after`` s on.

    Each estimate (held between samples) is taken at the result's output times.

    Returns
    -------
    dict
        ``wind_speed`` (the premise estimator against the hub wind, m/s),
        ``premise`` (estimated against true premise, m/s), ``rotor_speed``
        (rad/s), ``torsion_angle`` (rad) and ``wind_speed_<name>`` per monitor
        (NaN if it lost track).
    """
    after = check_positive("after", after, allow_zero=True)
    h = wrapper.history()
    t = result.time
    mask = t >= after
    if not mask.any() or h["time"].size == 0:
        raise ValueError(f"no samples after {after:g} s to compare (the run has {t.size} samples)")
    idx = _held(h["time"], t[mask])

    def rms(est, true):
        return float(np.sqrt(np.mean((est[idx] - true[mask]) ** 2)))

    out = {
        "wind_speed": rms(h["wind_speed_estimate"], result.wind_speed),
        "premise": rms(h["premise_estimate"], result.premise),
        "rotor_speed": rms(h["rotor_speed_estimate"], result.rotor_speed),
        "torsion_angle": rms(h["torsion_angle_estimate"], result.torsion_angle),
    }
    for name in wrapper.monitors:
        out[f"wind_speed_{name}"] = rms(h[f"wind_speed_estimate_{name}"], result.wind_speed)
    return out


def _held(sample_times, times) -> np.ndarray:
    """Index of the sample in force at each of ``times`` (estimates are held between samples)."""
    return np.clip(np.searchsorted(sample_times, np.asarray(times) + 1e-9, side="right") - 1, 0, sample_times.size - 1)


def check_measurements(value) -> str:
    """``value`` if it is one of :data:`MEASUREMENTS`, else ``ValueError`` naming it and the allowed ones."""
    if not isinstance(value, str) or value not in MEASUREMENTS:
        raise ValueError(f"measurements must be one of {', '.join(MEASUREMENTS)}, got {value!r}")
    return value


def sensors_scaled(noise_scale: float = 1.0, sensors: SensorSettings = NREL5MW_SENSORS, *,
                   name: str = "noise_scale") -> SensorSettings:
    """``sensors`` with every noise level times ``noise_scale`` (finite, >= 0; ``name`` in the error)."""

    x = check_finite(name, noise_scale)
    if x < 0:
        raise ValueError(f"{name} must be >= 0 (a factor on the sensors' noise levels), got {noise_scale!r}")
    return sensors.scaled(x)


def estimate_columns(result, wrapper: EstimatedMeasurements) -> dict:
    """The estimates at the result's output times: :data:`ESTIMATE_COLUMNS` and ``premise`` (the controller's).

    Each estimate is the one in force (held since its sample); the
    ``premise`` is the one the controller got, built from the wind estimate.
    """
    h = wrapper.history()
    t = result.time
    if h["time"].size == 0:
        nan = np.full(t.shape, math.nan)
        return {k: nan for k in ESTIMATE_COLUMNS + ("premise",)}
    idx = _held(h["time"], t)
    late = t < h["time"][0] - 1e-9
    out = {}
    for key in ESTIMATE_COLUMNS + ("premise_estimate",):
        col = h[key][idx].copy()
        col[late] = math.nan
        out["premise" if key == "premise_estimate" else key] = col
    return out


def write_csv(result, wrapper: EstimatedMeasurements, path) -> None:
    """The result's CSV (:meth:`wtmrc.sim.SimulationResult.to_csv`) for a run on estimated measurements.

    The columns of :data:`wtmrc.sim.COLUMNS` and then :data:`ESTIMATE_COLUMNS`;
    the ``premise`` column is the premise the controller got (the wind
    estimate through the premise filter), not the filtered true wind. Written
    to a temporary file and renamed into place.
    """
    est = estimate_columns(result, wrapper)
    columns = result.columns
    names = list(columns) + list(ESTIMATE_COLUMNS)
    cols = [(est["premise"] if k == "premise" else result[k]).tolist() for k in columns]
    cols += [est[k].tolist() for k in ESTIMATE_COLUMNS]
    write_columns(path, names, cols)


def divergence_message(result, wrapper=None) -> str:
    """Why ``result`` diverged: the estimator's loss of track (with its time) if that was the cause, else the simulator's."""
    lost = getattr(wrapper, "lost_track", None)
    if lost is not None:
        return f"diverged: {lost}"
    return result.message

