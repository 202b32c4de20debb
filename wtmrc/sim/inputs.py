"""The simulator's inputs: piecewise-constant references, grid-fault intervals, the grid voltage."""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass

import numpy as np

from wtmrc._validation import check_finite, check_positive
from wtmrc.plant.converter import ConverterParameters


@dataclass(frozen=True)
class Steps:
    """A piecewise-constant signal: ``initial`` until ``times[0]``, then ``values[k]`` from ``times[k]``.

    Parameters
    ----------
    initial : float
        Value before the first step.
    times : sequence of float
        Step times in s, strictly increasing, ``>= 0``.
    values : sequence of float
        Value from each step time on; same length as ``times``.
    """

    initial: float
    times: tuple = ()
    values: tuple = ()

    def __post_init__(self):
        object.__setattr__(self, "initial", check_finite("initial", self.initial))
        times = tuple(float(t) for t in self.times)
        values = tuple(float(v) for v in self.values)
        if len(times) != len(values):
            raise ValueError(f"times and values must have the same length, got {len(times)} and {len(values)}")
        for k, t in enumerate(times):
            if not math.isfinite(t) or t < 0:
                raise ValueError(f"step times must be finite and >= 0 s, got {t!r} at index {k}")
            if k and t <= times[k - 1]:
                raise ValueError(f"step times must be strictly increasing, got {times}")
        for k, v in enumerate(values):
            if not math.isfinite(v):
                raise ValueError(f"step values must be finite, got {v!r} at index {k}")
        object.__setattr__(self, "times", times)
        object.__setattr__(self, "values", values)

    def at(self, t: float) -> float:
        """Value at time ``t`` (a step at ``t_k`` is in force from ``t_k`` on)."""
        k = bisect.bisect_right(self.times, t)
        return self.initial if k == 0 else self.values[k - 1]

    __call__ = at

    def sample(self, t) -> np.ndarray:
        """Values at the times ``t`` (array), as :meth:`at` (a step at ``t_k`` in force from ``t_k`` on)."""
        k = np.searchsorted(np.asarray(self.times, dtype=float), np.asarray(t, dtype=float), side="right")
        return np.concatenate([[self.initial], np.asarray(self.values, dtype=float)])[k]

    def scaled(self, factor: float) -> "Steps":
        """The same steps with every value multiplied by ``factor``."""
        return Steps(self.initial * factor, self.times, tuple(v * factor for v in self.values))


@dataclass(frozen=True)
class References:
    """The reference signal ``w = [omega_r_ref, T_g_ref]`` in SI (rad/s, N m)."""

    rotor_speed: Steps
    generator_torque: Steps

    def __post_init__(self):
        for name in ("rotor_speed", "generator_torque"):
            if not isinstance(getattr(self, name), Steps):
                raise TypeError(f"References.{name} must be a Steps, got {type(getattr(self, name)).__name__}")
        if self.rotor_speed.initial <= 0 or any(v <= 0 for v in self.rotor_speed.values):
            raise ValueError("the rotor-speed reference must stay > 0 rad/s")

    @classmethod
    def constant(cls, rotor_speed: float, generator_torque: float) -> "References":
        """Constant references (rad/s, N m)."""
        return cls(Steps(rotor_speed), Steps(generator_torque))

    @classmethod
    def per_unit(cls, params, rotor_speed=1.0, generator_torque=1.0) -> "References":
        """References in per unit of rated rotor speed and rated generator torque.

        ``rotor_speed`` and ``generator_torque`` are each a number or a
        :class:`Steps` in p.u.
        """
        def steps(v):
            return v if isinstance(v, Steps) else Steps(float(v))

        return cls(
            steps(rotor_speed).scaled(params.omega_r_rated), steps(generator_torque).scaled(params.T_g_rated)
        )

    def at(self, t: float) -> tuple[float, float]:
        return (self.rotor_speed.at(t), self.generator_torque.at(t))

    @property
    def step_times(self) -> tuple[float, ...]:
        return tuple(sorted(set(self.rotor_speed.times) | set(self.generator_torque.times)))


#: Treatments of a grid-fault interval (see the module docstring).
GRID_FAULT_MODES = ("lift-limits", "keep-limits", "remove-torque")


@dataclass(frozen=True)
class GridFault:
    """A grid-fault interval ``[start, end)`` in s and its treatment.

    Parameters
    ----------
    start, end : float
        ``0 <= start < end``.
    mode : {"lift-limits", "keep-limits", "remove-torque"}
        ``"lift-limits"`` (default): inside the interval the torque demand's
        rate limit and range are lifted (any value); the generator torque stays
        within ``[0, T_g_max]``.
        ``"keep-limits"``: the turbine's limits apply throughout.
        ``"remove-torque"``: the generator torque is held at 0 inside the
        interval (the grid removes it), the demand's limits lifted as for
        ``"lift-limits"``.
    """

    start: float
    end: float
    mode: str = "lift-limits"

    def __post_init__(self):
        s = check_positive("start", self.start, allow_zero=True)
        e = check_finite("end", self.end)
        if e <= s:
            raise ValueError(f"a grid fault must end after it starts, got start={s:g} s, end={e:g} s")
        if self.mode not in GRID_FAULT_MODES:
            raise ValueError(f"mode must be one of {GRID_FAULT_MODES}, got {self.mode!r}")
        object.__setattr__(self, "start", s)
        object.__setattr__(self, "end", e)

    def active(self, t: float) -> bool:
        """Whether ``t`` lies inside the interval."""
        return self.start <= t < self.end



@dataclass(frozen=True)
class VoltageProfile:
    """The grid voltage in p.u., piecewise linear through ``(times[k], values[k])``.

    Before the first time it is ``values[0]``, after the last ``values[-1]``. A time
    given twice is a jump: the second value is in force from that time on.

    Parameters
    ----------
    times : sequence of float
        Non-decreasing times in s, ``>= 0``; no time more than twice.
    values : sequence of float
        Voltages in p.u., ``>= 0``; same length as ``times``.
    """

    times: tuple = (0.0,)
    values: tuple = (1.0,)

    def __post_init__(self):
        times = tuple(float(t) for t in self.times)
        values = tuple(float(v) for v in self.values)
        if not times or len(times) != len(values):
            raise ValueError(f"times and values must be non-empty and of the same length, got {len(times)} "
                             f"and {len(values)}")
        for k, t in enumerate(times):
            if not math.isfinite(t) or t < 0:
                raise ValueError(f"voltage times must be finite and >= 0 s, got {t!r} at index {k}")
            if k and t < times[k - 1]:
                raise ValueError(f"voltage times must not decrease, got {times}")
            if k > 1 and t == times[k - 2]:
                raise ValueError(f"a voltage time may appear at most twice (a jump), got {t!r} three times")
        for k, v in enumerate(values):
            if not math.isfinite(v) or v < 0:
                raise ValueError(f"voltages must be finite and >= 0 p.u., got {v!r} at index {k}")
        object.__setattr__(self, "times", times)
        object.__setattr__(self, "values", values)

    @classmethod
    def dip(cls, start: float, duration: float, *, residual: float = 0.0, recovery: float = 0.0,
            recovered: float = 1.0, nominal: float = 1.0) -> "VoltageProfile":
        """A voltage dip: ``nominal`` until ``start``, ``residual`` for ``duration``, then a ramp.

        The voltage jumps to ``residual`` at ``start``, jumps back at ``start + duration``
        to ``residual`` if ``recovery > 0`` (else to ``nominal``), then rises linearly to
        ``recovered`` over ``recovery`` s and on to ``nominal`` at once.

        Examples: the paper's fault, ``dip(2.0, 0.15)`` (0 p.u. for 150 ms); a grid-code
        profile, ``dip(2.0, 0.15, residual=0.2, recovery=1.35, recovered=0.9)`` (0.2 p.u.
        for 150 ms, then a ramp to 0.9 p.u. at 1.5 s after the fault's start).
        """
        t0 = check_positive("start", start, allow_zero=True)
        d = check_positive("duration", duration)
        r = check_positive("recovery", recovery, allow_zero=True)
        if t0 == 0.0:
            raise ValueError("a dip must start after 0 s (the run starts in steady state at nominal voltage)")
        t1 = t0 + d
        if r == 0.0:
            return cls((t0, t0, t1, t1), (nominal, residual, residual, nominal))
        return cls((t0, t0, t1, t1 + r, t1 + r), (nominal, residual, residual, recovered, nominal))

    def sample(self, t) -> np.ndarray:
        """Voltages at the times ``t`` (array)."""
        tt = np.asarray(self.times)
        vv = np.asarray(self.values)
        t = np.asarray(t, dtype=float)
        k = np.searchsorted(tt, t, side="right") - 1
        inside = (k >= 0) & (k < tt.size - 1)
        kk = np.clip(k, 0, max(tt.size - 2, 0))
        out = np.where(k < 0, vv[0], vv[-1]).astype(float)
        if tt.size > 1:
            t0, t1, v0, v1 = tt[kk], tt[kk + 1], vv[kk], vv[kk + 1]
            span = np.where(t1 > t0, t1 - t0, 1.0)
            out = np.where(inside, v0 + (v1 - v0) * (t - t0) / span, out)
        return out

    def at(self, t: float) -> float:
        """The voltage at ``t`` (p.u.)."""
        return float(self.sample(np.array([t]))[0])


@dataclass(frozen=True)
class ElectricalGrid:
    """The grid as a voltage source behind the turbine's full converter (the electrical grid treatment).

    With it, :func:`wtmrc.sim.simulator.simulate` runs the converter model of
    :mod:`wtmrc.plant.converter` for the whole run: the controller's torque demand is the
    set point of the generator-side converter, and the generator torque is what that
    converter delivers given the DC link, the chopper and what the grid takes.

    Parameters
    ----------
    voltage : VoltageProfile
        The grid voltage (default: 1 p.u. throughout).
    converter : ConverterParameters, optional
        By default :meth:`~wtmrc.plant.converter.ConverterParameters.for_turbine` of the
        simulated turbine.
    """

    voltage: VoltageProfile = VoltageProfile()
    converter: ConverterParameters | None = None

    def __post_init__(self):
        if not isinstance(self.voltage, VoltageProfile):
            raise TypeError(f"voltage must be a VoltageProfile, got {type(self.voltage).__name__}")
        if self.converter is not None and not isinstance(self.converter, ConverterParameters):
            raise TypeError(f"converter must be a ConverterParameters, got {type(self.converter).__name__}")

    def converter_for(self, params) -> ConverterParameters:
        """The converter of a run on the turbine ``params``."""
        return ConverterParameters.for_turbine(params) if self.converter is None else self.converter
