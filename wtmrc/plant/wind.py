"""Wind inputs: hub-height wind-speed series and the IEC 61400-1 wind models.

Everything here produces or transforms a :class:`WindSeries`, a sampled
hub-height (or rotor-effective) longitudinal wind speed ``V(t)`` in m/s that a
simulation evaluates with ``series(t)``.

Conventions
-----------
- SI units: time in s, wind speed in m/s, lengths in m, frequency in Hz.
- Wind speed is the horizontal speed along the rotor axis, positive towards the
  rotor; it must be strictly positive everywhere (the aerodynamics divide by it).
- All generated series start at ``t = 0`` and are sampled on the uniform grid
  ``t_k = k dt``. If ``duration`` is not a multiple of ``dt`` the grid is
  extended to the next multiple, so a series always covers ``[0, duration]``.
- Between samples a series is interpolated linearly; outside its time span it
  holds its first and last values (see :meth:`WindSeries.at`).
- Randomness only through ``numpy.random.default_rng(seed)`` with an explicit
  integer seed.

Models and sources
------------------
IEC 61400-1:2005 (ed. 3) and IEC 61400-1:2019 (ed. 4) give the same formulas
for what is implemented here:

- normal turbulence model (NTM): ``sigma_1 = I_ref (0.75 V_hub + 5.6)``;
- turbulence scale parameter ``Lambda_1 = 0.7 z`` for ``z <= 60 m``, else 42 m;
- Kaimal spectrum of the longitudinal component
  ``S(f) = 4 sigma^2 (L / V) / (1 + 6 f L / V)^(5/3)``, ``L = 8.1 Lambda_1``;
- extreme operating gust (EOG), with ``V_e1 = 0.8 V_e50 = 0.8 * 1.4 V_ref`` at
  hub height.
"""

from __future__ import annotations

import bisect
import csv
import math
import os
from dataclasses import dataclass
from types import MappingProxyType
from typing import Mapping

import numpy as np

from wtmrc._io import atomic_write
from wtmrc._validation import (
    MAX_WIND_SAMPLES,
    as_vector,
    check_increasing,
    check_positive,
    check_size,
)

__all__ = [
    "REFERENCE_TURBULENCE_INTENSITY",
    "REFERENCE_WIND_SPEED",
    "EOG_SHAPE_MAX",
    "EOG_SHAPE_MIN",
    "IECClass",
    "WindSeries",
    "constant_wind",
    "eog_amplitude",
    "extreme_operating_gust",
    "kaimal_spectrum",
    "reference_turbulence_intensity",
    "reference_wind_speed",
    "rotor_effective_filter",
    "sigma_1",
    "ramp_wind",
    "step_wind",
    "turbulence_scale",
    "turbulent_wind",
    "WIND_FIELDS",
    "check_wind_field",
    "check_wind_series",
    "plant_wind",
]

#: Reference turbulence intensity ``I_ref`` per IEC 61400-1 turbulence
#: category (ed. 3 table 1; ``"A+"`` exists in ed. 4 only).
REFERENCE_TURBULENCE_INTENSITY: Mapping[str, float] = MappingProxyType(
    {"A+": 0.18, "A": 0.16, "B": 0.14, "C": 0.12}
)

#: Reference wind speed ``V_ref`` (m/s) per IEC 61400-1 wind turbine class.
REFERENCE_WIND_SPEED: Mapping[str, float] = MappingProxyType(
    {"I": 50.0, "II": 42.5, "III": 37.5}
)

#: Extremes of the EOG shape function ``g(x) = sin(3 pi x) (1 - cos(2 pi x))``
#: on ``0 <= x <= 1``: the maximum 0.72448602... is reached at x = 0.23406 and
#: 0.76594 (the two dips of the gust), the minimum -2 at x = 1/2 (its peak).
EOG_SHAPE_MAX = 0.7244860247099
EOG_SHAPE_MIN = -2.0

# Relative slack when deciding whether duration is a multiple of dt.
_GRID_RTOL = 1e-9


# --------------------------------------------------------------------------
# IEC class look-ups
# --------------------------------------------------------------------------


def _lookup(name: str, value, table: Mapping[str, float], what: str) -> tuple[str, float]:
    """Return ``(key, table[key])`` for a case-insensitive string key."""
    allowed = ", ".join(repr(k) for k in table)
    if not isinstance(value, str):
        raise TypeError(f"{name} must be a string naming an IEC 61400-1 {what} ({allowed}), got {value!r}")
    key = value.strip().upper()
    if key not in table:
        raise ValueError(f"{name} must be an IEC 61400-1 {what}, one of {allowed}, got {value!r}")
    return key, table[key]


def reference_turbulence_intensity(category: str) -> float:
    """Reference turbulence intensity ``I_ref`` of an IEC turbulence category.

    Parameters
    ----------
    category : {'A+', 'A', 'B', 'C'}
        Turbulence category (case-insensitive). ``'A+'`` (0.18) exists in
        ed. 4 only; A, B, C give 0.16, 0.14, 0.12.

    Returns
    -------
    float
        ``I_ref`` (dimensionless).
    """
    return _lookup("category", category, REFERENCE_TURBULENCE_INTENSITY, "turbulence category")[1]


def reference_wind_speed(wind_class: str) -> float:
    """Reference wind speed ``V_ref`` (m/s) of an IEC wind turbine class.

    Parameters
    ----------
    wind_class : {'I', 'II', 'III'}
        Wind turbine class (case-insensitive): 50, 42.5 or 37.5 m/s. Class S
        (values specified by the designer) has no table value and is refused.

    Returns
    -------
    float
        ``V_ref`` in m/s.
    """
    return _lookup("wind_class", wind_class, REFERENCE_WIND_SPEED, "wind turbine class")[1]


@dataclass(frozen=True)
class IECClass:
    """An IEC 61400-1 wind turbine class and turbulence category, e.g. I B.

    Parameters
    ----------
    wind_class : {'I', 'II', 'III'}
        Wind turbine class (sets ``V_ref``).
    category : {'A+', 'A', 'B', 'C'}
        Turbulence category (sets ``I_ref``).

    Notes
    -----
    The NREL 5 MW reference turbine is usually treated as class I B.
    Names are stored upper-case.
    """

    wind_class: str = "I"
    category: str = "B"

    def __post_init__(self):
        key_c, _ = _lookup("wind_class", self.wind_class, REFERENCE_WIND_SPEED, "wind turbine class")
        key_t, _ = _lookup("category", self.category, REFERENCE_TURBULENCE_INTENSITY, "turbulence category")
        object.__setattr__(self, "wind_class", key_c)
        object.__setattr__(self, "category", key_t)

    @property
    def v_ref(self) -> float:
        """Reference wind speed ``V_ref`` in m/s."""
        return REFERENCE_WIND_SPEED[self.wind_class]

    @property
    def i_ref(self) -> float:
        """Reference turbulence intensity ``I_ref``."""
        return REFERENCE_TURBULENCE_INTENSITY[self.category]

    @property
    def v_e50(self) -> float:
        """50-year extreme wind speed at hub height, ``1.4 V_ref``, in m/s."""
        return 1.4 * self.v_ref

    @property
    def v_e1(self) -> float:
        """1-year extreme wind speed at hub height, ``0.8 V_e50``, in m/s."""
        return 0.8 * self.v_e50

    def sigma_1(self, v_hub):
        """NTM standard deviation at ``v_hub``; see :func:`sigma_1`."""
        return sigma_1(v_hub, self.category)


# --------------------------------------------------------------------------
# Normal turbulence model
# --------------------------------------------------------------------------


def _positive_array(name: str, value, *, allow_zero: bool = False) -> np.ndarray:
    """Finite float array (any shape) with all entries > 0 (>= 0)."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number or an array of numbers, got {value!r}") from None
    if not np.all(np.isfinite(arr)):
        k = int(np.argmin(np.isfinite(arr).ravel()))
        raise ValueError(f"{name} must be finite, got {arr.ravel()[k]!r} at index {k}")
    bad = arr < 0 if allow_zero else arr <= 0
    if np.any(bad):
        k = int(np.argmax(bad.ravel()))
        allowed = ">= 0" if allow_zero else "> 0"
        raise ValueError(f"{name} must be {allowed}, got {arr.ravel()[k]!r} at index {k}")
    return arr


def _scalar_or_array(arr: np.ndarray):
    return float(arr) if arr.ndim == 0 else arr


def sigma_1(v_hub, category: str = "B"):
    """Longitudinal turbulence standard deviation of the IEC normal turbulence model.

    ``sigma_1 = I_ref (0.75 V_hub + 5.6)`` (IEC 61400-1 ed. 3 eq. 11, ed. 4 the same).

    Parameters
    ----------
    v_hub : float or array_like
        Mean (10-min) hub-height wind speed in m/s, > 0.
    category : {'A+', 'A', 'B', 'C'}
        Turbulence category.

    Returns
    -------
    float or numpy.ndarray
        ``sigma_1`` in m/s, same shape as ``v_hub``.
    """
    i_ref = reference_turbulence_intensity(category)
    v = _positive_array("v_hub", v_hub)
    return _scalar_or_array(i_ref * (0.75 * v + 5.6))


def turbulence_scale(hub_height: float = 90.0) -> float:
    """IEC turbulence scale parameter ``Lambda_1`` in m.

    ``Lambda_1 = 0.7 z`` for hub heights ``z <= 60 m``, ``42 m`` above.

    Parameters
    ----------
    hub_height : float
        Hub height ``z`` in m, > 0.

    Returns
    -------
    float
        ``Lambda_1`` in m.
    """
    z = check_positive("hub_height", hub_height)
    return 0.7 * z if z <= 60.0 else 42.0


def kaimal_spectrum(f, v_hub: float, sigma: float, hub_height: float = 90.0):
    """One-sided Kaimal spectrum of the longitudinal wind component (IEC 61400-1 annex B/C).

    ``S(f) = 4 sigma^2 (L / V) / (1 + 6 f L / V)^(5/3)`` with the integral
    scale ``L = 8.1 Lambda_1``. Its integral over ``0 <= f < inf`` is
    ``sigma^2``.

    Parameters
    ----------
    f : float or array_like
        Frequency in Hz, >= 0.
    v_hub : float
        Mean hub-height wind speed ``V`` in m/s, > 0.
    sigma : float
        Standard deviation of the longitudinal component in m/s, > 0
        (usually :func:`sigma_1`).
    hub_height : float
        Hub height in m (sets ``Lambda_1``, see :func:`turbulence_scale`).

    Returns
    -------
    float or numpy.ndarray
        ``S(f)`` in (m/s)^2/Hz, same shape as ``f``.
    """
    freq = _positive_array("f", f, allow_zero=True)
    v = check_positive("v_hub", v_hub)
    s = check_positive("sigma", sigma)
    length = 8.1 * turbulence_scale(hub_height)
    a = length / v
    return _scalar_or_array(4.0 * s * s * a / (1.0 + 6.0 * freq * a) ** (5.0 / 3.0))


# --------------------------------------------------------------------------
# The series type
# --------------------------------------------------------------------------


def _first_nonfinite(arr: np.ndarray) -> int | None:
    bad = ~np.isfinite(arr)
    return int(np.argmax(bad)) if bad.any() else None


@dataclass(frozen=True, eq=False)
class WindSeries:
    """A sampled wind-speed time series ``V(t)``.

    Parameters
    ----------
    time : array_like
        Sample times in s, strictly increasing, at least 2; may start at any
        ``t0`` and need not be uniform.
    wind_speed : array_like
        Wind speed in m/s at each sample, finite and > 0, same length as
        ``time``.
    name : str, optional
        A label (kept by :meth:`to_csv` / :meth:`from_csv`).

    Raises
    ------
    ValueError
        On a length mismatch, fewer than 2 samples, a non-finite entry, a time
        that does not increase, or a speed <= 0; the message names the array
        and the first offending index.

    Notes
    -----
    The arrays are copied and made read-only. Evaluate the series with
    ``series(t)`` (same as :meth:`at`): linear interpolation between samples,
    and the first / last value held constant before / after the series.
    Two series compare equal when their times, speeds and names are equal.
    """

    time: np.ndarray
    wind_speed: np.ndarray
    name: str | None = None

    def __post_init__(self):
        t = self._column("time", self.time)
        v = self._column("wind_speed", self.wind_speed)
        if t.shape[0] != v.shape[0]:
            raise ValueError(
                f"time and wind_speed must have the same length, got {t.shape[0]} and {v.shape[0]}"
            )
        if t.shape[0] < 2:
            raise ValueError(f"a WindSeries needs at least 2 samples, got {t.shape[0]}")
        t = check_increasing("time", t, min_length=2)
        if np.any(v <= 0):
            k = int(np.argmax(v <= 0))
            raise ValueError(
                f"wind_speed must be > 0 m/s, got {v[k]!r} at index {k} (time {t[k]:g} s)"
            )
        if self.name is not None and not isinstance(self.name, str):
            raise TypeError(f"name must be a string or None, got {self.name!r}")
        t = t.copy()
        v = v.copy()
        t.flags.writeable = False
        v.flags.writeable = False
        object.__setattr__(self, "time", t)
        object.__setattr__(self, "wind_speed", v)
        object.__setattr__(self, "_lists", (t.tolist(), v.tolist()))

    @staticmethod
    def _column(name: str, value) -> np.ndarray:
        try:
            arr = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"{name} must be a vector of numbers, got {value!r}") from None
        if arr.ndim == 1:
            k = _first_nonfinite(arr)
            if k is not None:
                raise ValueError(f"{name} must contain only finite numbers, got {arr[k]!r} at index {k}")
        return as_vector(name, arr)

    # -- evaluation --------------------------------------------------------

    def at(self, t):
        """Wind speed at time(s) ``t`` by linear interpolation.

        Parameters
        ----------
        t : float or array_like
            Time(s) in s, finite. Any shape.

        Returns
        -------
        float or numpy.ndarray
            Wind speed in m/s (a float for a scalar ``t``). Before the first
            sample the first value is returned, after the last sample the last
            value (zero-order hold outside; no extrapolation, no error).
        """
        if isinstance(t, (float, int)) and not isinstance(t, bool):
            # scalar fast path (a simulation calls this at every step)
            times, speeds = self._lists
            if not math.isfinite(t):
                raise ValueError(f"t must be a finite number, got {t!r}")
            if t <= times[0]:
                return speeds[0]
            if t >= times[-1]:
                return speeds[-1]
            k = bisect.bisect_right(times, t)
            t_a, t_b = times[k - 1], times[k]
            v_a = speeds[k - 1]
            return v_a + (speeds[k] - v_a) * ((t - t_a) / (t_b - t_a))
        arr = np.asarray(t, dtype=float)
        if not np.all(np.isfinite(arr)):
            k = int(np.argmin(np.isfinite(arr).ravel()))
            raise ValueError(f"t must contain only finite numbers, got {arr.ravel()[k]!r} at index {k}")
        out = np.interp(arr, self.time, self.wind_speed)
        return float(out) if out.ndim == 0 else out

    __call__ = at

    # -- properties and statistics ----------------------------------------

    @property
    def duration(self) -> float:
        """Time span ``time[-1] - time[0]`` in s."""
        return float(self.time[-1] - self.time[0])

    @property
    def t_start(self) -> float:
        """First sample time in s."""
        return float(self.time[0])

    @property
    def t_end(self) -> float:
        """Last sample time in s."""
        return float(self.time[-1])

    def _trapz(self, values: np.ndarray) -> float:
        return float(0.5 * np.dot(values[1:] + values[:-1], np.diff(self.time)))

    def mean(self) -> float:
        """Time-weighted mean wind speed in m/s (trapezoidal rule over the samples)."""
        return self._trapz(self.wind_speed) / self.duration

    def std(self) -> float:
        """Time-weighted standard deviation in m/s (trapezoidal rule).

        ``sqrt(trapz((V - mean)^2, t) / duration)``. For a uniform series
        whose last sample repeats the first (as :func:`turbulent_wind` makes)
        this is exactly the population standard deviation of one period,
        ``numpy.std(wind_speed[:-1])``.
        """
        dev = self.wind_speed - self.mean()
        return math.sqrt(self._trapz(dev * dev) / self.duration)

    def __len__(self) -> int:
        return int(self.time.shape[0])

    def __eq__(self, other):
        if not isinstance(other, WindSeries):
            return NotImplemented
        return (
            self.name == other.name
            and np.array_equal(self.time, other.time)
            and np.array_equal(self.wind_speed, other.wind_speed)
        )

    __hash__ = None

    def __repr__(self) -> str:
        return (
            f"WindSeries(name={self.name!r}, {len(self)} samples, "
            f"t = {self.t_start:g} .. {self.t_end:g} s, "
            f"V = {self.wind_speed.min():.3g} .. {self.wind_speed.max():.3g} m/s)"
        )

    # -- CSV ---------------------------------------------------------------

    def to_csv(self, path) -> None:
        """Write the series as CSV with header ``time,wind_speed``.

        Numbers are written with Python's shortest round-trip representation,
        so :meth:`from_csv` gives back identical arrays. A name, if any, is
        written first as a comment line ``# name: <name>``.

        Parameters
        ----------
        path : str or os.PathLike
            File to write (overwritten).
        """

        with atomic_write(path) as fh:  # a failed write leaves any previous file as it was
            if self.name is not None:
                fh.write(f"# name: {self.name}\n")
            fh.write("time,wind_speed\n")
            fh.writelines(f"{t!r},{v!r}\n" for t, v in zip(self.time.tolist(), self.wind_speed.tolist()))

    @classmethod
    def from_csv(cls, path, *, name: str | None = None) -> "WindSeries":
        """Read a series from a CSV file with a header row.

        The header must contain the columns ``time`` (s) and ``wind_speed``
        (m/s), in any order; other columns are ignored. Blank lines and lines
        starting with ``#`` are skipped; a comment ``# name: <name>`` before
        the header sets the name. The file is read as UTF-8; a byte-order mark
        (as spreadsheet programs write) is skipped.

        Parameters
        ----------
        path : str or os.PathLike
            File to read.
        name : str, optional
            Overrides the name found in the file.

        Raises
        ------
        ValueError
            Naming the file and the missing column, or the file, line number
            and column of a value that is not a number, or the file and the
            first bad sample (see :class:`WindSeries`), or the file when it is
            not UTF-8 text (e.g. a binary file).
        """
        fname = os.fspath(path)
        try:
            with open(fname, "rb") as fb:
                raw = fb.read()
        except IsADirectoryError:
            raise ValueError(f"{fname}: is a folder, not a wind CSV file") from None
        try:
            text = raw.decode("utf-8-sig")
        except UnicodeDecodeError as exc:
            raise ValueError(
                f"{fname}: not a UTF-8 text file (byte {exc.start} cannot be decoded); a wind CSV file is needed"
            ) from None
        if "\0" in text:
            raise ValueError(f"{fname}: contains NUL characters (a binary file?); a wind CSV file is needed")
        return cls._parse_csv(text, fname, name)

    @classmethod
    def _parse_csv(cls, text: str, fname: str, name) -> "WindSeries":
        import io

        file_name = None
        header = None
        times: list[float] = []
        speeds: list[float] = []
        rows = csv.reader(io.StringIO(text, newline=""))
        lineno = 0
        while True:
            try:
                row = next(rows)
            except StopIteration:
                break
            except csv.Error as exc:
                raise ValueError(f"{fname}, line {lineno + 1}: not valid CSV ({exc})") from None
            lineno = rows.line_num
            if not row or all(not cell.strip() for cell in row):
                continue
            first = row[0].strip()
            if first.startswith("#"):
                comment = ",".join(row).strip().lstrip("#").strip()
                if header is None and comment.lower().startswith("name:"):
                    file_name = comment[5:].strip()
                continue
            if header is None:
                header = [cell.strip() for cell in row]
                missing = [c for c in ("time", "wind_speed") if c not in header]
                if missing:
                    raise ValueError(
                        f"{fname}: header (line {lineno}) lacks the column "
                        f"{missing[0]!r}; it needs 'time' and 'wind_speed', got {header}"
                    )
                i_t, i_v = header.index("time"), header.index("wind_speed")
                continue
            values = []
            for col, idx in (("time", i_t), ("wind_speed", i_v)):
                cell = row[idx].strip() if idx < len(row) else ""
                try:
                    values.append(float(cell))
                except ValueError:
                    raise ValueError(
                        f"{fname}, line {lineno}: column {col!r} must be a number, got {cell!r}"
                    ) from None
            times.append(values[0])
            speeds.append(values[1])
        if header is None:
            raise ValueError(f"{fname}: no header row found; the file needs the columns 'time' and 'wind_speed'")
        try:
            return cls(np.array(times), np.array(speeds), name=name if name is not None else file_name)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{fname}: {exc} (index counts data rows from 0)") from None


# --------------------------------------------------------------------------
# Deterministic series
# --------------------------------------------------------------------------


def _grid(duration, dt) -> tuple[float, float, int]:
    """Check ``duration`` and ``dt``; return them and the number of intervals."""
    duration = check_positive("duration", duration)
    dt = check_positive("dt", dt)
    if dt > duration:
        raise ValueError(
            f"dt must not exceed duration ({duration!r} s), got {dt!r} s (dt: the wind series' sample step)"
        )
    check_size("wind samples", duration / dt, MAX_WIND_SAMPLES, f"duration / dt = {duration:g} s / {dt:g} s")
    n = math.ceil(duration / dt * (1.0 - _GRID_RTOL))
    return duration, dt, n


def constant_wind(speed: float, duration: float, dt: float = 0.05) -> WindSeries:
    """A constant wind speed on ``0 <= t <= duration``.

    Parameters
    ----------
    speed : float
        Wind speed in m/s, > 0.
    duration : float
        Length in s, > 0.
    dt : float
        Sample interval in s, ``0 < dt <= duration``.

    Returns
    -------
    WindSeries
    """
    speed = check_positive("speed", speed)
    duration, dt, n = _grid(duration, dt)
    t = dt * np.arange(n + 1)
    return WindSeries(t, np.full(n + 1, speed), name=f"constant {speed:g} m/s")


def ramp_wind(low: float, high: float, duration: float, hold: float, dt: float = 0.05) -> WindSeries:
    """A slow wind ramp from ``low`` up to ``high`` and back, held for ``hold`` s before, between and after.

    ``V = low`` up to ``hold``, a linear rise to ``high`` until the middle of the ramps, ``high`` for
    ``hold`` s, the same fall back to ``low`` and ``low`` for the last ``hold`` s; each ramp takes
    ``(duration - 3 hold) / 2`` s.

    Raises
    ------
    ValueError
        Unless ``0 < low < high``, ``hold >= 0`` and ``duration > 3 hold``, or for a bad ``dt``.
    """
    low, high = check_positive("low", low), check_positive("high", high)
    if not high > low:
        raise ValueError(f"high must exceed low = {low:g} m/s, got {high!r}")
    if isinstance(hold, bool) or not isinstance(hold, (int, float)) or not math.isfinite(hold) or hold < 0:
        raise ValueError(f"hold must be a finite number of seconds >= 0, got {hold!r}")
    duration = check_positive("duration", duration)
    if not duration > 3.0 * hold:
        raise ValueError(f"duration must exceed 3 hold = {3.0 * hold:g} s (the holds before, between and after "
                         f"the ramps), got {duration!r}")
    duration, dt, n = _grid(duration, dt)
    ramp = 0.5 * (duration - 3.0 * hold)
    knots_t = [0.0, hold, hold + ramp, 2.0 * hold + ramp, 2.0 * hold + 2.0 * ramp, duration]
    knots_v = [low, low, high, high, low, low]
    t = dt * np.arange(n + 1)
    return WindSeries(t, np.interp(t, knots_t, knots_v), name=f"ramp {low:g} to {high:g} m/s")


def step_wind(levels, step_times, duration: float, dt: float = 0.05) -> WindSeries:
    """Piecewise-constant wind with steps between ``levels`` at ``step_times``.

    ``V(t) = levels[0]`` up to ``step_times[0]``, ``levels[1]`` from one
    sample interval after it up to ``step_times[1]``, and so on: each step
    starts exactly at its step time and, because the series is interpolated
    linearly, ramps to the new level over the sample interval that follows
    (exactly ``[t_s, t_s + dt]`` when ``t_s`` is on the grid). Use a small
    ``dt`` for a sharper step.

    Parameters
    ----------
    levels : array_like
        Wind speeds in m/s, > 0; one more than ``step_times``.
    step_times : float or array_like
        Times of the steps in s, strictly increasing, ``0 <= t_s < duration``.
    duration : float
        Length in s, > 0.
    dt : float
        Sample interval in s, ``0 < dt <= duration``.

    Returns
    -------
    WindSeries
    """
    lv = as_vector("levels", levels)
    ts = as_vector("step_times", step_times)
    if lv.shape[0] != ts.shape[0] + 1:
        raise ValueError(
            f"levels must have one entry more than step_times, got {lv.shape[0]} levels "
            f"and {ts.shape[0]} step times"
        )
    if np.any(lv <= 0):
        k = int(np.argmax(lv <= 0))
        raise ValueError(f"levels must be > 0 m/s, got {lv[k]!r} at index {k}")
    if ts.shape[0] > 1:
        check_increasing("step_times", ts)
    duration, dt, n = _grid(duration, dt)
    outside = (ts < 0) | (ts >= duration)
    if np.any(outside):
        k = int(np.argmax(outside))
        raise ValueError(f"step_times must lie in [0, duration={duration:g}) s, got {ts[k]!r} at index {k}")
    t = dt * np.arange(n + 1)
    # a sample at exactly t_s still has the old level: "<=" side of the step
    idx = np.searchsorted(ts, t, side="left")
    return WindSeries(t, lv[idx], name="steps " + " -> ".join(f"{x:g}" for x in lv) + " m/s")


# --------------------------------------------------------------------------
# Turbulence
# --------------------------------------------------------------------------


def _check_seed(seed) -> int:
    if seed is None:
        raise ValueError("seed is required: pass a non-negative integer so that the series is reproducible")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise TypeError(f"seed must be a non-negative integer, got {seed!r}")
    if seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    return int(seed)


def turbulent_wind(
    mean_speed: float,
    duration: float,
    dt: float = 0.05,
    *,
    seed: int,
    category: str = "B",
    hub_height: float = 90.0,
    sigma: float | None = None,
    scaling: str = "exact",
) -> WindSeries:
    """A single-point hub-height turbulent wind series with the Kaimal spectrum.

    Spectral synthesis: ``u(t_n) = sum_k A_k cos(2 pi f_k t_n + phi_k)`` at
    the frequencies ``f_k = k / T`` of the period ``T = N dt`` (the Nyquist
    bin and the mean bin are left empty), with deterministic amplitudes
    ``A_k = sqrt(2 S(f_k) / T)`` from :func:`kaimal_spectrum` and phases
    ``phi_k`` drawn uniformly on ``[0, 2 pi)`` from
    ``numpy.random.default_rng(seed)``; evaluated by one inverse real FFT.

    Parameters
    ----------
    mean_speed : float
        Mean hub-height wind speed in m/s, > 0.
    duration : float
        Length in s, > 0. Extended to the next multiple of ``dt``.
    dt : float
        Sample interval in s, ``0 < dt <= duration``.
    seed : int
        Seed for ``numpy.random.default_rng`` (required, non-negative).
    category : {'A+', 'A', 'B', 'C'}
        IEC turbulence category; gives ``sigma = sigma_1(mean_speed, category)``.
    hub_height : float
        Hub height in m (sets the Kaimal length scale).
    sigma : float, optional
        Standard deviation in m/s; overrides the category's ``sigma_1``.
    scaling : {'exact', 'spectrum'}
        ``'exact'`` (default): the amplitudes are scaled by one common factor
        so that the realised standard deviation equals ``sigma`` exactly. The
        spectrum keeps the Kaimal shape but its level is raised by the variance
        the record cannot hold (mostly frequencies below ``1/T``): the
        spectral level is multiplied by about 1.10 for 600 s and 1.58 for
        100 s (12 m/s, 90 m hub height; the factor does not depend on the seed).
        ``'spectrum'``: amplitudes straight from the Kaimal spectrum; the
        periodogram matches ``S(f)`` and the realised standard deviation is
        ``sigma`` times the square root of the resolved fraction of the
        spectrum (below ``sigma``, and the more so the shorter the record).

    Returns
    -------
    WindSeries
        ``N + 1`` samples on ``t = 0, dt, ..., N dt``. The series is periodic
        with period ``N dt``: its last sample repeats the first. Over one
        period (``wind_speed[:-1]``, or :meth:`WindSeries.mean` /
        :meth:`WindSeries.std`) the mean is ``mean_speed`` and the population
        standard deviation is the scaled value above, both exact to rounding,
        for every seed.

    Raises
    ------
    ValueError
        For bad parameters, or if the realisation would contain a wind speed
        <= 0 (nothing is clipped): use a higher mean speed, a lower
        turbulence level or another seed.

    Notes
    -----
    Because the amplitudes are deterministic and only the phases are random,
    every realisation has exactly the same periodogram and variance; the
    values are close to Gaussian (a sum of many independent cosines) but not
    exactly. The cost is one FFT of length ``N``: about 0.2 ms for 100 s and
    1 ms for 600 s at 0.05 s.
    """
    mean_speed = check_positive("mean_speed", mean_speed)
    seed = _check_seed(seed)
    if scaling not in ("exact", "spectrum"):
        raise ValueError(f"scaling must be 'exact' or 'spectrum', got {scaling!r}")
    if sigma is None:
        sig = sigma_1(mean_speed, category)
    else:
        reference_turbulence_intensity(category)  # still reject an unknown name
        sig = check_positive("sigma", sigma)
    z = check_positive("hub_height", hub_height)
    duration, dt, n = _grid(duration, dt)
    n_comp = (n - 1) // 2  # k = 1 .. n_comp; the Nyquist bin (n even) stays empty
    if n_comp < 1:
        raise ValueError(
            f"duration / dt must give at least 3 sample intervals for turbulence, got {n} "
            f"(duration={duration!r} s, dt={dt!r} s)"
        )
    period = n * dt
    f = np.arange(1, n_comp + 1) / period
    amp = np.sqrt(2.0 * kaimal_spectrum(f, mean_speed, sig, z) / period)
    if scaling == "exact":
        amp *= sig / math.sqrt(0.5 * float(np.dot(amp, amp)))
    phase = np.random.default_rng(seed).uniform(0.0, 2.0 * np.pi, n_comp)
    spec = np.zeros(n // 2 + 1, dtype=complex)
    spec[1 : n_comp + 1] = (0.5 * n) * amp * np.exp(1j * phase)
    u = np.fft.irfft(spec, n)
    v = np.empty(n + 1)
    v[:n] = mean_speed + u
    v[n] = v[0]
    k = int(np.argmin(v))
    if v[k] <= 0:
        raise ValueError(
            f"turbulent_wind: the realisation for seed={seed} reaches {v[k]:.3g} m/s at t={k * dt:g} s; "
            f"wind speed must stay > 0 (mean_speed={mean_speed:g} m/s, sigma={sig:.3g} m/s). "
            "Nothing is clipped: raise mean_speed, lower the turbulence or pick another seed"
        )
    t = dt * np.arange(n + 1)
    label = f"sigma {sig:.3g} m/s" if sigma is not None else f"IEC {category.strip().upper()}"
    return WindSeries(t, v, name=f"Kaimal {mean_speed:g} m/s, {label}, seed {seed}")


# --------------------------------------------------------------------------
# Rotor-effective wind
# --------------------------------------------------------------------------


def rotor_effective_filter(
    series: WindSeries,
    rotor_radius: float = 63.0,
    *,
    gamma: float = 1.3,
    mean_speed: float | None = None,
) -> WindSeries:
    """Low-pass a point (hub-height) series to approximate the rotor-effective wind.

    A rotor averages the wind over its disc: eddies smaller than the rotor
    cancel, so the rotor "feels" less high-frequency energy than a point
    series carries. Under Taylor's frozen turbulence an eddy of the rotor's
    size passes in ``R / V`` seconds, which makes the filter time constant
    proportional to ``R / V``. This function uses the simplest filter of that
    family, a first-order low-pass

    ``tau dV_eff/dt = V - V_eff``, ``tau = gamma R / V_mean``,

    a simplification of the rotor-effective wind filters of the wind-farm and
    estimation literature (for example Knudsen, Bak and Svenstrup, "Prediction
    models for wind speed at turbine locations in a wind farm", Wind Energy
    14, 2011, whose filter has the same ``gamma R / V`` time scale but a
    higher order). ``gamma`` is a modelling choice of order one.

    Parameters
    ----------
    series : WindSeries
        Point wind speed.
    rotor_radius : float
        Rotor radius ``R`` in m (63 m for the NREL 5 MW).
    gamma : float
        Dimensionless time-constant factor, > 0.
    mean_speed : float, optional
        ``V_mean`` in m/s for ``tau``; default: the series' time-weighted mean.

    Returns
    -------
    WindSeries
        Same time samples. The filter starts at rest at the first value
        (``V_eff(t0) = V(t0)``) and is integrated exactly for the piecewise
        linear input, so it is correct on non-uniform grids. It delays the
        wind by about ``tau``. Speeds stay > 0 (a convex combination of
        positive inputs).
    """
    check_wind_series(series, "series")
    r = check_positive("rotor_radius", rotor_radius)
    g = check_positive("gamma", gamma)
    vm = series.mean() if mean_speed is None else check_positive("mean_speed", mean_speed)
    tau = g * r / vm
    t, u = series.time, series.wind_speed
    h = np.diff(t)
    a = np.exp(-h / tau)
    # exact step response to a linear input ramp over [t_k, t_k+1]:
    # y1 = a y0 + (1 - a) u0 + (u1 - u0) (1 - tau (1 - a) / h)
    beta = 1.0 - tau * (-np.expm1(-h / tau)) / h
    alpha = (1.0 - a) - beta
    if np.allclose(h, h[0], rtol=1e-9, atol=0.0):
        from scipy.signal import (
            lfilter,  # here, not at import: scipy.signal costs 0.3 s to import
        )

        a0, b0, b1 = float(a[0]), float(beta[0]), float(alpha[0])
        y, _ = lfilter([b0, b1], [1.0, -a0], u, zi=[(1.0 - b0) * u[0]])
    else:
        y = np.empty_like(u)
        y[0] = u[0]
        for k in range(h.shape[0]):
            y[k + 1] = a[k] * y[k] + alpha[k] * u[k] + beta[k] * u[k + 1]
    base = series.name if series.name is not None else "wind"
    return WindSeries(t, y, name=f"{base}, rotor-effective (tau={tau:.3g} s)")


# --------------------------------------------------------------------------
# Extreme operating gust
# --------------------------------------------------------------------------


def eog_amplitude(
    v_hub: float,
    wind_class: str = "I",
    category: str = "B",
    hub_height: float = 90.0,
    rotor_diameter: float = 126.0,
) -> float:
    """Magnitude ``V_gust`` of the IEC 61400-1 extreme operating gust.

    ``V_gust = min(1.35 (V_e1 - V_hub), 3.3 sigma_1 / (1 + 0.1 D / Lambda_1))``
    with ``V_e1 = 0.8 * 1.4 V_ref`` (hub height), ``sigma_1`` of the normal
    turbulence model at ``V_hub`` (a standard deviation in m/s, not the
    turbulence intensity) and ``D`` the rotor diameter.

    Parameters
    ----------
    v_hub : float
        Hub-height wind speed in m/s, ``0 < v_hub < V_e1``.
    wind_class, category : str
        IEC wind turbine class and turbulence category (see :class:`IECClass`).
    hub_height : float
        Hub height in m (sets ``Lambda_1``).
    rotor_diameter : float
        Rotor diameter ``D`` in m.

    Returns
    -------
    float
        ``V_gust`` in m/s: the peak-to-trough range of the gust is
        ``0.37 (EOG_SHAPE_MAX - EOG_SHAPE_MIN) V_gust = 1.008 V_gust``.
    """
    iec = IECClass(wind_class, category)
    v = check_positive("v_hub", v_hub)
    if v >= iec.v_e1:
        raise ValueError(
            f"v_hub must be below V_e1 = {iec.v_e1:g} m/s for wind class {iec.wind_class}, got {v_hub!r}"
        )
    lam = turbulence_scale(hub_height)
    d = check_positive("rotor_diameter", rotor_diameter)
    return min(1.35 * (iec.v_e1 - v), 3.3 * iec.sigma_1(v) / (1.0 + 0.1 * d / lam))


def extreme_operating_gust(
    v_hub: float,
    t_start: float = 10.0,
    duration: float = 40.0,
    dt: float = 0.05,
    wind_class: str = "I",
    category: str = "B",
    hub_height: float = 90.0,
    rotor_diameter: float = 126.0,
    T: float = 10.5,
) -> WindSeries:
    """IEC 61400-1 extreme operating gust (EOG) at hub height.

    ``V(t) = V_hub - 0.37 V_gust sin(3 pi tau / T) (1 - cos(2 pi tau / T))``
    for ``0 <= tau = t - t_start <= T``, ``V_hub`` otherwise, with ``V_gust``
    from :func:`eog_amplitude`. The gust first dips to
    ``V_hub - 0.268 V_gust`` at ``tau = 0.234 T``, rises to
    ``V_hub + 0.74 V_gust`` at ``tau = T / 2``, dips again at ``0.766 T``
    and returns to ``V_hub`` at ``tau = T``.

    Parameters
    ----------
    v_hub : float
        Hub-height wind speed in m/s, ``0 < v_hub < V_e1``.
    t_start : float
        Gust onset in s, ``0 <= t_start`` and ``t_start + T <= duration``.
    duration : float
        Series length in s, > 0.
    dt : float
        Sample interval in s, ``0 < dt <= duration``; the samples are
        ``t = k dt`` (the shape is sampled, not integrated).
    wind_class, category : str
        IEC wind turbine class and turbulence category (I B for the NREL 5 MW).
    hub_height, rotor_diameter : float
        In m (90 and 126 for the NREL 5 MW).
    T : float
        Gust period in s (10.5 s in the standard), > 0.

    Returns
    -------
    WindSeries

    Raises
    ------
    ValueError
        For bad parameters, a gust that does not fit in the series, or a gust
        whose dip would reach 0 m/s.
    """
    v = check_positive("v_hub", v_hub)
    vg = eog_amplitude(v, wind_class, category, hub_height, rotor_diameter)
    period = check_positive("T", T)
    duration, dt, n = _grid(duration, dt)
    t0 = check_positive("t_start", t_start, allow_zero=True)
    if t0 + period > duration * (1.0 + _GRID_RTOL):
        raise ValueError(
            f"t_start + T must not exceed duration={duration:g} s so that the whole gust is in the "
            f"series, got t_start={t_start!r} s, T={T!r} s"
        )
    if v - 0.37 * EOG_SHAPE_MAX * vg <= 0:
        raise ValueError(f"v_hub={v_hub!r} m/s is too low: the gust dip would reach <= 0 m/s")
    t = dt * np.arange(n + 1)
    tau = t - t0
    inside = (tau >= 0) & (tau <= period)
    x = tau[inside] / period
    speed = np.full(n + 1, v)
    speed[inside] = v - 0.37 * vg * np.sin(3 * np.pi * x) * (1 - np.cos(2 * np.pi * x))
    return WindSeries(t, speed, name=f"EOG {v:g} m/s (V_gust {vg:.3g} m/s)")


#: What the rotor of a turbulent run sees (:func:`plant_wind`): the hub-height ``"point"`` series
#: (the paper's chapters, the default) or its ``"rotor-effective"`` wind (:func:`rotor_effective_filter`).
WIND_FIELDS = ("point", "rotor-effective")


def check_wind_field(value, name: str = "wind_field") -> str:
    """``value`` if it is one of :data:`WIND_FIELDS`, else ``ValueError`` naming ``name``, the value and the allowed ones."""
    if not isinstance(value, str) or value not in WIND_FIELDS:
        raise ValueError(f"{name} must be one of {', '.join(WIND_FIELDS)}, got {value!r}")
    return value


def check_wind_series(value, name: str = "wind") -> WindSeries:
    """``value`` if it is a :class:`WindSeries`, else ``TypeError`` naming ``name`` and the type it got."""
    if not isinstance(value, WindSeries):
        raise TypeError(f"{name} must be a WindSeries, got {type(value).__name__}")
    return value


def plant_wind(series: WindSeries, wind_field: str = "point", rotor_radius: float = 63.0) -> WindSeries:
    """The wind the simulated rotor sees: ``series`` itself (``"point"``) or its rotor-effective wind.

    The simulator's aerodynamics are a single-point model: whatever series
    drives it acts on the whole rotor at once. Fed the hub-height point
    series, the rotor feels every eddy up to the series' 10 Hz, which a 126 m
    rotor averages out; ``"rotor-effective"`` feeds it
    :func:`rotor_effective_filter` of the series instead (first-order,
    ``tau = 1.3 R / V_mean``, ``V_mean`` the series' mean), the wind a
    rotor-average quantity such as a wind-speed estimate can follow.

    Parameters
    ----------
    series : WindSeries
        The point (hub-height) series.
    wind_field : {"point", "rotor-effective"}
    rotor_radius : float
        Rotor radius ``R`` in m (63 m for the NREL 5 MW).
    """
    check_wind_field(wind_field)
    if wind_field == "point":
        return series
    return rotor_effective_filter(series, rotor_radius)

