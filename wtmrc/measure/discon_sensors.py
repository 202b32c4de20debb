"""A DISCON controller on what the turbine's sensors read: :class:`MeasuredDiscon`.

With ``--measurements estimated`` every other controller runs inside
:class:`wtmrc.measure.measured.EstimatedMeasurements` (sensors, then wtmrc's
estimators, then the controller). A DISCON library runs its own estimators, as
on a turbine, so :class:`MeasuredDiscon` gives it the *sensor readings* in its
records, not wtmrc's estimates; the sensors are the same
(:class:`wtmrc.measure.sensors.Sensors`, seeded the same way and sampled in the
same order), so a DISCON run and a Python controller run with the same seed see
the same noise.
"""

from __future__ import annotations

import numpy as np

from wtmrc.control import discon_step as D
from wtmrc.control.discon import DisconController
from wtmrc.measure import steps as layout
from wtmrc.measure.sensors import NREL5MW_SENSORS, Sensors, SensorSettings, sample_due
from wtmrc.plant.turbine import nrel5mw

__all__ = ["MeasuredDiscon"]


class MeasuredDiscon:
    """A :class:`~wtmrc.control.discon.DisconController` fed with sensor readings, as a Controller.

    Parameters
    ----------
    discon : DisconController
    sensors : SensorSettings
        Default :data:`wtmrc.measure.NREL5MW_SENSORS`.
    seed : int
        The run's seed: the noise stream is ``Sensors(sensors, seed=seed)``'s, exactly as in
        :class:`~wtmrc.measure.measured.EstimatedMeasurements`.
    params : TurbineParameters, optional
        For the gear ratio (NREL 5 MW by default).

    Raises
    ------
    TypeError
        If ``discon`` is not a :class:`DisconController`.

    Notes
    -----
    **The sampling contract** (what a DISCON library that runs wtmrc's estimators inside must
    assume to reproduce ``EstimatedMeasurements``). Sample ``j`` is taken at the first simulator
    step at or after ``t_j = j / sensors.sample_rate`` (every step at the defaults, 100 Hz with
    ``dt = 0.01`` s), one call ``Sensors.measure(t, omega_g, omega_r, beta, T_g)`` per sample, in
    that order, with the true generator speed, rotor speed, the pitch the simulator applied over the
    previous step (``u0``'s pitch at ``t = 0``) and the true generator torque (the actuator's
    output). Sample 0 is taken in the first ``command``, at ``t = 0``, as
    ``EstimatedMeasurements`` takes it (the same values, the same stream position). The records of a
    DISCON call get the latest sample:

    * 20 ``GENERATOR_SPEED``: the measured generator speed;
    * 21 ``ROTOR_SPEED``: the rotor-speed sensor's reading if the settings have one
      (``rotor_speed_measured``), else the measured generator speed divided by ``params.n_G``
      (what ``EstimatedMeasurements`` gives its wind estimators);
    * 4, 33, 34 ``BLADE1/2/3_PITCH``: the measured pitch;
    * 23 ``GENERATOR_TORQUE``: the measured generator torque (delayed one sample by default);
    * 27 ``HUB_WIND_SPEED``: the true hub-height wind speed, in both modes, as OpenFAST gives it
      (a library that reproduces wtmrc's estimators must not use it);
    * 11 ``DEMANDED_PITCH_CURRENT``: the true applied pitch (the demand the plant applies).

    ``EstimatedMeasurements`` gives its estimators, at sample ``j``, the *previous* sample's measured
    pitch and torque (sample 0's own at ``j = 0``) and the drive-train observer the torque demand the
    simulator applied over the previous step (after its rate limit and saturation): a library must
    keep its previous readings and its own last torque demand to do the same (its demand differs from
    the applied one only while a limit acts).

    **The calls.** The first DISCON call (``STATUS = 0``, ``t = 0``, in ``initial_state``) gets
    the true steady state the run starts in, where ``EstimatedMeasurements`` starts its own
    estimators; every sample is then a ``STATUS = 1`` call, sample 0 at ``t = 0`` included (two
    calls at ``t = 0``), later ones every ``discon.interval``.
    """

    def __init__(self, discon: DisconController, sensors: SensorSettings = NREL5MW_SENSORS, *, seed: int,
                 params=None):
        if not isinstance(discon, DisconController):
            raise TypeError(f"discon must be a DisconController, got {type(discon).__name__}")
        if not isinstance(sensors, SensorSettings):
            raise TypeError(f"sensors must be a SensorSettings, got {type(sensors).__name__}")
        self.discon = self.controller = discon
        self.sensor_settings = sensors
        self.sensors = Sensors(sensors, seed=seed)
        self.seed = self.sensors.seed
        self.params = nrel5mw() if params is None else params
        self.period = sensors.sample_period
        self.state_names = ()
        self.lost_track = None  # no wtmrc estimator runs here (divergence_message asks)
        self._beta = 0.0
        self._samples = 0
        self._readings = None

    def _sample(self, t, x_plant) -> tuple:
        m = self.sensors.measure(t, x_plant[1], x_plant[0], self._beta, x_plant[3])
        w_r = m.rotor_speed if m.rotor_speed is not None else m.generator_speed / self.params.n_G
        return (m.generator_speed, w_r, m.pitch, m.generator_torque)

    def initial_state(self, x_plant0, u0, z0, refs0):
        self.sensors.reset()
        self._beta = float(u0[0])
        self._readings = None
        self._samples = 0
        return self.discon.initial_state(x_plant0, u0, z0, refs0, sample_at_start=True)

    def plant_inputs(self, t, u_applied, wind_speed) -> None:
        self._beta = u_applied[0]
        self.discon.plant_inputs(t, u_applied, wind_speed)

    def command(self, t, xc, x_plant, z, refs):
        if sample_due(t, self._samples, self.period):
            self._samples += 1
            self._readings = self._sample(t, x_plant)
        return self.discon.command(t, xc, x_plant, z, refs, readings=self._readings)

    def derivatives(self, t, xc, x_plant, z, refs, u_cmd, u_applied):
        return ()

    def reference_output(self, t, xc, refs):
        return refs

    def kernel_rows(self, dt: float, n_steps: int):
        """``(DISCON row, sensor row)`` for the simulator's compiled kernel, or ``None`` where this wrapper
        runs as Python (a sample period that is no whole multiple of ``dt``, or a subclass of
        DisconController inside).

        After ``initial_state``. The sensor row is :mod:`wtmrc.measure.steps`' layout with the
        sensors' part only (:meth:`wtmrc.measure.sensors.Sensors.write_kernel_row`): the kernel takes
        sample ``j`` at step ``j k`` (``k`` = period / ``dt``), the steps :func:`sample_due` gives, with
        the same readings (``_est_read``) as ``Sensors.measure``.
        """
        k = round(self.period / dt)
        if type(self.discon) is not DisconController or k < 1 or abs(k * dt - self.period) > 1e-9 * self.period:
            return None
        row = self.discon.kernel_row(dt)
        row[D.D_ROTOR_MEASURED] = 1.0 if self.sensor_settings.rotor_speed_measured else 0.0
        row[D.D_N_G] = self.params.n_G
        row[D.D_SAMPLE_EVERY] = k
        n = int(n_steps) // k + 1
        e = np.zeros(layout.E_HEAD + 8 * n)  # the head, then the noise and the raw readings of n samples
        self.sensors.write_kernel_row(e, layout.E_HEAD, n)
        return row, e

    def kernel_output(self):
        return self.discon.kernel_output()

    def kernel_finished(self, row) -> None:
        self.discon.kernel_finished(row)

    def finish(self, t) -> None:
        self.discon.finish(t)

    def close(self) -> None:
        self.discon.close()

    def __repr__(self) -> str:
        return f"MeasuredDiscon({self.discon!r}, seed={self.seed})"
