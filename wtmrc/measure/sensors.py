"""What a turbine controller measures: noisy, sampled, quantised and delayed signals.

The paper's controller, and every simulation of this package by default, gets
the exact plant state. A turbine's controller gets, at its sampling rate,

* the generator speed (an encoder on the high-speed shaft),
* the rotor speed, only where the turbine has a low-speed-shaft sensor (ROSCO's
  NREL 5 MW controller does not use one: it divides the generator speed by
  the gear ratio),
* the blade pitch angle (the pitch drives' encoders, collective here),
* the generator torque (the converter's own estimate of it).

Each sensor here has zero-mean white Gaussian noise of a given standard
deviation, then, where it matters, a quantisation to a resolution and a delay
of whole samples; everything is sampled at :attr:`SensorSettings.sample_rate`
(100 Hz, the simulator's step).

Levels (:data:`NREL5MW_SENSORS`)
--------------------------------
The NREL 5 MW definition (Jonkman, Butterfield, Musial and Scott, NREL/TP-500-38060,
2009) specifies no sensors, and neither ROSCO (Abbas et al., Wind Energ. Sci. 7,
53-73, 2022) nor its NREL 5 MW ``DISCON.IN``: ROSCO's estimator carries a
measurement-noise *weight* ``R_m = 0.02 (rad/s)^2`` on the rotor speed, a tuning
value, not a sensor specification. No published noise level for the NREL 5 MW
class was found, so **the default levels below are assumptions**, each with the
reason it is plausible; every one is a parameter, and :meth:`SensorSettings.scaled` scales them all for a sweep.

* **generator speed**: noise sigma 0.1 rad/s (0.08 % of rated 122.9 rad/s,
  about 1 rpm); no quantisation, no delay. An incremental encoder with pulse
  timing at 100 Hz resolves far below 1 rpm; the noise stands for encoder
  jitter and the shaft vibration it sees.
* **rotor speed**: not measured by default; if fitted, sigma 0.01 rad/s (0.8 %
  of rated 1.267 rad/s). A low-speed-shaft sensor with few teeth has a coarser
  relative resolution than the generator encoder: 10 times worse here.
* **pitch angle**: sigma 0.05 deg, quantum 0.022 deg (360 deg / 2**14).
  Absolute pitch encoders of 14 bit over a turn resolve 0.022 deg; the noise
  stands for the spread of the three blades around the collective value.
* **generator torque**: sigma 0.5 % of rated (215 N m), delay one sample
  (10 ms). The converter reports its own torque estimate: half a per cent
  accuracy and one sample of communication delay.

Random numbers
--------------
Each :class:`Sensors` draws from its own stream:
``numpy.random.default_rng(numpy.random.SeedSequence(seed, spawn_key=(SENSOR_STREAM,)))``,
the child of the run's seed that :meth:`numpy.random.SeedSequence.spawn` would
create with the fixed key :data:`SENSOR_STREAM`. The turbulence of the same seed
(``default_rng(seed)``, :func:`wtmrc.plant.turbulent_wind`) is a different stream,
so sensor noise and wind are independent, and the same seed gives the same noise
whatever else changes. :meth:`Sensors.reset` restarts the stream.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

import numpy as np

from wtmrc._validation import check_finite, check_positive
from wtmrc.plant.turbine import nrel5mw
from wtmrc.measure import steps as layout
from wtmrc.measure.steps import sensor_reading

__all__ = ["SENSOR_STREAM", "SIGNALS", "SensorSettings", "NREL5MW_SENSORS", "Measurement", "Sensors", "sample_due",
           "turbine_sensors"]

#: Spawn key of the sensor-noise stream (ASCII "SENS"): fixed, so that a seed's noise never changes.
SENSOR_STREAM = 0x53454E53

#: The measured signals, in the order of :class:`Measurement`.
SIGNALS = ("generator_speed", "rotor_speed", "pitch", "generator_torque")

_DRAW_BLOCK = 4096  # samples of noise drawn at once (numpy once per 41 s at 100 Hz)


@dataclass(frozen=True)
class SensorSettings:
    """Noise, resolution and delay of each sensor, and the sampling rate (SI).

    Parameters
    ----------
    sample_rate : float
        Samples per second of every sensor, Hz (> 0; default 100 Hz).
    generator_speed_noise : float
        Standard deviation of the generator-speed noise, rad/s (>= 0).
    generator_speed_quantum : float
        Resolution of the generator-speed reading, rad/s (>= 0; 0: none).
    rotor_speed_measured : bool
        Whether the turbine has a rotor-speed sensor (default False, as ROSCO's
        NREL 5 MW controller).
    rotor_speed_noise, rotor_speed_quantum : float
        As for the generator speed, rad/s.
    pitch_noise, pitch_quantum : float
        Pitch-angle noise (standard deviation) and resolution, rad.
    generator_torque_noise, generator_torque_quantum : float
        Generator-torque noise and resolution, N m.
    generator_speed_delay, rotor_speed_delay, pitch_delay, generator_torque_delay : int
        Delay of each signal in whole samples (>= 0).

    Raises
    ------
    ValueError
        For a noise level, resolution or rate below zero or not finite (naming
        the field and the value), or a delay that is not a whole number >= 0.
    """

    sample_rate: float = 100.0
    generator_speed_noise: float = 0.1
    generator_speed_quantum: float = 0.0
    generator_speed_delay: int = 0
    rotor_speed_measured: bool = False
    rotor_speed_noise: float = 0.01
    rotor_speed_quantum: float = 0.0
    rotor_speed_delay: int = 0
    pitch_noise: float = math.radians(0.05)
    pitch_quantum: float = math.radians(360.0 / 2**14)
    pitch_delay: int = 0
    generator_torque_noise: float = 0.005 * 43093.55
    generator_torque_quantum: float = 0.0
    generator_torque_delay: int = 1

    def __post_init__(self):
        object.__setattr__(self, "sample_rate", check_positive("sample_rate", self.sample_rate))
        if not isinstance(self.rotor_speed_measured, (bool, np.bool_)):
            raise TypeError(f"rotor_speed_measured must be True or False, got {self.rotor_speed_measured!r}")
        object.__setattr__(self, "rotor_speed_measured", bool(self.rotor_speed_measured))
        for sig in SIGNALS:
            for kind in ("noise", "quantum"):
                name = f"{sig}_{kind}"
                object.__setattr__(self, name, check_positive(name, getattr(self, name), allow_zero=True))
            name = f"{sig}_delay"
            d = getattr(self, name)
            if isinstance(d, bool) or not isinstance(d, (int, np.integer)) or d < 0:
                raise ValueError(f"{name} must be a whole number of samples >= 0, got {d!r}")
            object.__setattr__(self, name, int(d))

    @property
    def sample_period(self) -> float:
        """``1 / sample_rate`` in s."""
        return 1.0 / self.sample_rate

    def noise(self, signal: str) -> float:
        """Standard deviation of ``signal`` (one of :data:`SIGNALS`)."""
        return getattr(self, f"{_check_signal(signal)}_noise")

    def scaled(self, factor: float) -> "SensorSettings":
        """The same sensors with every noise level multiplied by ``factor`` (>= 0; for sweeps)."""
        f = check_positive("factor", factor, allow_zero=True)
        return replace(self, **{f"{s}_noise": f * getattr(self, f"{s}_noise") for s in SIGNALS})

    @classmethod
    def ideal(cls, **changes) -> "SensorSettings":
        """No noise, no quantisation, no delay (rotor speed measured): the exact state, sampled."""
        kw = {f.name: 0 for f in fields(cls) if f.name.endswith(("_noise", "_quantum", "_delay"))}
        kw["rotor_speed_measured"] = True
        kw.update(changes)
        return cls(**kw)


def _check_signal(signal: str) -> str:
    if signal not in SIGNALS:
        raise ValueError(f"signal must be one of {SIGNALS}, got {signal!r}")
    return signal


#: The assumed NREL 5 MW-class sensors of the module docstring.
NREL5MW_SENSORS = SensorSettings()


def turbine_sensors(params, sensors: SensorSettings = NREL5MW_SENSORS) -> SensorSettings:
    """``sensors`` with the same *relative* accuracy on another turbine: an assumption, not a specification.

    The speed noise and resolution scale with the rated generator (rotor) speed and the torque's
    with the rated generator torque, each against the NREL 5 MW's; the pitch encoder, the delays
    and the sampling rate stay. For the NREL 5 MW itself this returns ``sensors`` unchanged (the
    factors are 1). No published sensor levels were found for any turbine here (module docstring).

    Parameters
    ----------
    params : wtmrc.plant.TurbineParameters
    sensors : SensorSettings, optional
        The NREL 5 MW-class levels (:data:`NREL5MW_SENSORS`) by default.
    """
    ref = nrel5mw()
    if params == ref:
        return sensors
    speed = params.omega_g_rated / ref.omega_g_rated
    rotor = params.omega_r_rated / ref.omega_r_rated
    torque = params.T_g_rated / ref.T_g_rated
    return replace(sensors, generator_speed_noise=speed * sensors.generator_speed_noise,
                   generator_speed_quantum=speed * sensors.generator_speed_quantum,
                   rotor_speed_noise=rotor * sensors.rotor_speed_noise,
                   rotor_speed_quantum=rotor * sensors.rotor_speed_quantum,
                   generator_torque_noise=torque * sensors.generator_torque_noise,
                   generator_torque_quantum=torque * sensors.generator_torque_quantum)


@dataclass(frozen=True)
class Measurement:
    """One sample of the sensors (SI). ``rotor_speed`` is ``None`` where the turbine has no such sensor."""

    time: float
    generator_speed: float
    rotor_speed: float | None
    pitch: float
    generator_torque: float


def sample_due(t: float, count: int, period: float) -> bool:
    """Whether sample number ``count`` (from 0, taken at ``count * period``) is due at the step starting at ``t``.

    Counting samples, not adding ``period`` to a next-sample time, keeps the times exact: a sum of
    9,172 periods of 10 ms misses 91.72 s by more than the tolerance (1e-9 of a period), and a
    sample would be skipped.
    """
    return t >= (count - 1e-9) * period


class Sensors:
    """The measurement model: :class:`SensorSettings` plus a seeded noise stream and delay lines.

    Parameters
    ----------
    settings : SensorSettings
    seed : int
        The run's seed (non-negative integer); the noise comes from its own
        stream (module docstring).

    Notes
    -----
    Call :meth:`measure` once per sample with the true values; it returns the
    noisy, quantised, delayed :class:`Measurement`. The delay lines start
    filled with the first sample (the turbine has been running), so a
    delayed signal is defined from the first sample on.
    """

    def __init__(self, settings: SensorSettings = NREL5MW_SENSORS, *, seed: int):
        if not isinstance(settings, SensorSettings):
            raise TypeError(f"settings must be a SensorSettings, got {type(settings).__name__}")
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
        self.settings = settings
        self.seed = int(seed)
        s = settings
        self._sigma = [s.generator_speed_noise, s.rotor_speed_noise, s.pitch_noise, s.generator_torque_noise]
        self._quantum = [s.generator_speed_quantum, s.rotor_speed_quantum, s.pitch_quantum, s.generator_torque_quantum]
        self._delay = [s.generator_speed_delay, s.rotor_speed_delay, s.pitch_delay, s.generator_torque_delay]
        self.reset()

    def reset(self) -> None:
        """Restart the noise stream from the seed and empty the delay lines."""
        self._rng = self._stream()
        self._block: list[float] = []
        self._k = 0
        self._lines: list[list[float]] | None = None

    def _normals(self) -> list[float]:
        k = self._k
        if k + 4 > len(self._block):
            self._block = self._rng.standard_normal(4 * _DRAW_BLOCK).tolist()
            k = 0
        self._k = k + 4
        return self._block[k:k + 4]

    def write_kernel_row(self, e, o_noise: int, n_samples: int) -> int:
        """The sensors' part of a compiled kernel row ``e`` (:mod:`wtmrc.measure.steps`' layout); the offset after it.

        Writes the noise levels, quanta and delays (``E_SIG``, ``E_Q``, ``E_DEL``), the
        :meth:`normals` of ``n_samples`` samples from offset ``o_noise`` and, after them, room for as
        many raw readings (the delay lines), with both offsets (``E_O_NOISE``, ``E_O_RAW``).
        """
        n = int(n_samples)
        o_raw = o_noise + 4 * n
        e[layout.E_SIG:layout.E_DEL + 4] = self.flat_parameters()  # E_SIG, E_Q, E_DEL: 4 each, in a row
        e[layout.E_O_NOISE], e[layout.E_O_RAW] = o_noise, o_raw
        e[o_noise:o_raw] = self.normals(n).ravel()
        return o_raw + 4 * n

    def _stream(self) -> np.random.Generator:
        """A new generator at the start of this seed's sensor stream (module docstring)."""
        return np.random.default_rng(np.random.SeedSequence(self.seed, spawn_key=(SENSOR_STREAM,)))

    def normals(self, n_samples: int) -> np.ndarray:
        """The standard normals of the first ``n_samples`` samples after :meth:`reset`, shape ``(n_samples, 4)``.

        Drawn from a fresh copy of the stream in the blocks :meth:`measure` draws, so that
        sample ``k`` gets exactly the noise :meth:`measure` would give it (the compiled
        simulator draws the noise of a run beforehand). The stream of this object is not touched.
        """
        rng = self._stream()
        n = int(n_samples)
        blocks = [rng.standard_normal(4 * _DRAW_BLOCK) for _ in range(-(-n // _DRAW_BLOCK))]
        flat = np.concatenate(blocks) if blocks else np.zeros(0)
        return flat[:4 * n].reshape(n, 4)

    def flat_parameters(self) -> list[float]:
        """The twelve numbers that make the readings: noise standard deviations, quantisation steps, delays.

        Four of each, in the order of :data:`SIGNALS`: the noise in the signal's unit, the
        quantum likewise (0: none), the delay in samples (as a float). What the simulator's
        compiled kernel reads (:mod:`wtmrc.measure.steps`, ``E_SIG`` to ``E_DEL + 4``).
        """
        return [*map(float, self._sigma), *map(float, self._quantum), *map(float, self._delay)]

    def measure(self, t: float, generator_speed: float, rotor_speed: float, pitch: float,
                generator_torque: float) -> Measurement:
        """One sample of every sensor from the true values (rad/s, rad/s, rad, N m) at time ``t`` (s)."""
        true = [generator_speed, rotor_speed, pitch, generator_torque]
        noise = self._normals()
        out = []
        for i in range(4):
            out.append(float(sensor_reading(true[i], self._sigma[i], noise[i], self._quantum[i])))
        if self._lines is None:
            self._lines = [[out[i]] * self._delay[i] for i in range(4)]
        for i in range(4):
            line = self._lines[i]
            if line:
                line.append(out[i])
                out[i] = line.pop(0)
        rotor = out[1] if self.settings.rotor_speed_measured else None
        return Measurement(float(t), out[0], rotor, out[2], out[3])

    def __repr__(self) -> str:
        return f"Sensors(seed={self.seed}, settings={self.settings})"
