"""Inputs: from the former ``sim`` module."""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass

import numpy as np

from wtmrc._validation import check_finite, check_positive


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
                raise ValueError(f"References.{name} must be a Steps, got {type(getattr(self, name)).__name__}")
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

