"""Performance and load metrics of a closed-loop run.

Pure functions on numpy arrays (SI units: s, rad, rad/s, N m, W) and one
aggregate, :func:`compute_metrics`, that turns a simulation record into a
frozen :class:`RunMetrics`.

Conventions shared by every function below:

* ``t`` is a strictly increasing time vector in s; it may be non-uniform.
* Signals are treated as **piecewise linear** between samples. A time window
  ``[t_start, t_end]`` (default: the whole record) must lie inside the record
  and have ``t_end > t_start``; when a window end falls between two samples
  the signals are linearly interpolated there, so that every window-based
  metric integrates over exactly ``t_end - t_start`` seconds.
* Time averages are trapezoidal: ``<x> = (1/T) * sum_k (x_k + x_{k+1})/2 *
  (t_{k+1} - t_k)`` with ``T = t_end - t_start``. Densely sampled stretches
  therefore do not weigh more than sparsely sampled ones.
* Bad input (unequal lengths, non-increasing time, NaN/inf, empty windows,
  out-of-range parameters) raises :class:`ValueError` naming the parameter,
  before any work is done.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from typing import Any, NamedTuple

import numpy as np

from wtmrc._validation import (
    as_vector,
    check_finite,
    check_in_range,
    check_increasing,
    check_positive,
)
from wtmrc.study.rainflow import rainflow_damage

__all__ = [
    "DecayEstimate",
    "METRIC_UNITS",
    "Overspeed",
    "RunMetrics",
    "compute_metrics",
    "damage_equivalent_load",
    "damping_from_log_decrement",
    "decay_ratio",
    "max_overshoot",
    "max_overspeed",
    "oscillation_decay",
    "peak_rate",
    "pitch_travel",
    "rms_error",
    "settling_time",
    "std",
    "step_settling_times",
    "time_mean",
    "NOT_APPLICABLE",
]

#: The mark shown for a value that does not apply (``None`` or NaN): a metric of no event, an interval
#: of fewer than two values.
NOT_APPLICABLE = "—"


# --------------------------------------------------------------------------- helpers
def _time(t, name: str = "t") -> np.ndarray:
    """Time vector: finite, strictly increasing, at least two samples."""
    return check_increasing(name, t, min_length=2)


def _signal(name: str, y, n: int) -> np.ndarray:
    """Signal of the same length as the time vector, finite."""
    return as_vector(name, y, length=n)


def _bounds(t: np.ndarray, t_start, t_end) -> tuple[float, float]:
    """Resolve and check a window ``[t_start, t_end]`` inside the record."""
    t0, t1 = float(t[0]), float(t[-1])
    a = t0 if t_start is None else check_finite("t_start", t_start)
    b = t1 if t_end is None else check_finite("t_end", t_end)
    if not t0 <= a <= t1:
        raise ValueError(f"t_start must lie in the record [{t0:g}, {t1:g}] s, got {t_start!r}")
    if not t0 <= b <= t1:
        raise ValueError(f"t_end must lie in the record [{t0:g}, {t1:g}] s, got {t_end!r}")
    if b <= a:
        raise ValueError(
            f"the window [t_start, t_end] = [{a:g}, {b:g}] s is empty: t_end must exceed t_start"
        )
    return a, b


def _window(t: np.ndarray, a: float, b: float, *signals: np.ndarray):
    """Restrict ``t`` and ``signals`` to ``[a, b]``, interpolating at the ends."""
    inner = (t > a) & (t < b)
    tw = np.concatenate(([a], t[inner], [b]))
    out = [np.concatenate(([np.interp(a, t, y)], y[inner], [np.interp(b, t, y)])) for y in signals]
    return tw, out


def _trapezoid(t: np.ndarray, y: np.ndarray) -> float:
    """Trapezoidal integral of samples ``y`` over ``t``."""
    return float(0.5 * np.sum((y[1:] + y[:-1]) * np.diff(t)))


def _prepare(t, t_start, t_end, **signals):
    """Validate ``t`` and the named signals, and cut them to the window."""
    t = _time(t)
    arrays = [_signal(name, y, t.shape[0]) for name, y in signals.items()]
    a, b = _bounds(t, t_start, t_end)
    tw, out = _window(t, a, b, *arrays)
    return tw, out


# --------------------------------------------------------------------------- averages
def time_mean(t, y, t_start=None, t_end=None) -> float:
    """Time average of ``y`` over a window (trapezoidal).

    Parameters
    ----------
    t : array_like, shape (n,)
        Strictly increasing time in s (may be non-uniform), ``n >= 2``.
    y : array_like, shape (n,)
        Signal, any unit.
    t_start, t_end : float, optional
        Window in s; default the whole record.

    Returns
    -------
    float
        ``(1/T) * integral_{t_start}^{t_end} y dt`` with ``T = t_end - t_start``,
        in the unit of ``y``.
    """
    tw, (yw,) = _prepare(t, t_start, t_end, y=y)
    return _trapezoid(tw, yw) / (tw[-1] - tw[0])


def std(t, y, t_start=None, t_end=None) -> float:
    """Time-weighted standard deviation of ``y`` over a window.

    Parameters
    ----------
    t : array_like, shape (n,)
        Strictly increasing time in s (may be non-uniform), ``n >= 2``.
    y : array_like, shape (n,)
        Signal, any unit.
    t_start, t_end : float, optional
        Window in s; default the whole record.

    Returns
    -------
    float
        ``sqrt(<(y - <y>)^2>)`` with ``<.>`` the trapezoidal time average of
        :func:`time_mean` (a population standard deviation, no ``n - 1``
        correction), in the unit of ``y``. On a uniform grid it differs from
        ``numpy.std(y)`` only by the half weight of the two end samples.
    """
    tw, (yw,) = _prepare(t, t_start, t_end, y=y)
    duration = tw[-1] - tw[0]
    mean = _trapezoid(tw, yw) / duration
    variance = _trapezoid(tw, (yw - mean) ** 2) / duration
    return math.sqrt(max(variance, 0.0))


def rms_error(t, y, y_ref, t_start=None, t_end=None) -> float:
    """Time-weighted root-mean-square tracking error over a window.

    Parameters
    ----------
    t : array_like, shape (n,)
        Strictly increasing time in s (may be non-uniform), ``n >= 2``.
    y : array_like, shape (n,)
        Measured signal.
    y_ref : array_like, shape (n,) or float
        Reference, same unit as ``y``; a scalar is a constant reference.
    t_start, t_end : float, optional
        Window in s; default the whole record.

    Returns
    -------
    float
        ``sqrt((1/T) * integral_{t_start}^{t_end} (y - y_ref)^2 dt)``, the
        integral taken by the trapezoidal rule on the samples of ``e = y -
        y_ref`` (linearly interpolated at the window ends), ``T = t_end -
        t_start``. Unit of ``y``.
    """
    t = _time(t)
    y = _signal("y", y, t.shape[0])
    if np.ndim(y_ref) == 0:
        y_ref = np.full(y.shape, check_finite("y_ref", y_ref))
    else:
        y_ref = _signal("y_ref", y_ref, t.shape[0])
    a, b = _bounds(t, t_start, t_end)
    tw, (ew,) = _window(t, a, b, y - y_ref)
    return math.sqrt(max(_trapezoid(tw, ew**2) / (b - a), 0.0))


# --------------------------------------------------------------------------- extremes
class Overspeed(NamedTuple):
    """Maximum overspeed: ``absolute`` in rad/s and ``relative`` (-) to rated."""

    absolute: float
    relative: float


def max_overshoot(y, y_ref) -> float:
    """Largest excess of ``y`` over its reference.

    Parameters
    ----------
    y : array_like, shape (n,)
        Signal, ``n >= 1``.
    y_ref : array_like, shape (n,) or float
        Reference (same unit); a scalar is a constant reference.

    Returns
    -------
    float
        ``max_k (y_k - y_ref_k)``. Negative when ``y`` stays below the
        reference throughout.
    """
    y = as_vector("y", y)
    if y.shape[0] == 0:
        raise ValueError("y must contain at least one sample, got an empty array")
    if np.ndim(y_ref) == 0:
        ref = np.full(y.shape, check_finite("y_ref", y_ref))
    else:
        ref = as_vector("y_ref", y_ref, length=y.shape[0])
    return float(np.max(y - ref))


def max_overspeed(t, omega, omega_rated, t_start=None, t_end=None) -> Overspeed:
    """Maximum rotor overspeed over a window.

    Parameters
    ----------
    t : array_like, shape (n,)
        Strictly increasing time in s, ``n >= 2``.
    omega : array_like, shape (n,)
        Rotor speed in rad/s.
    omega_rated : float
        Rated rotor speed in rad/s, ``> 0``.
    t_start, t_end : float, optional
        Window in s; default the whole record.

    Returns
    -------
    Overspeed
        ``absolute = max(omega) - omega_rated`` in rad/s and ``relative =
        absolute / omega_rated`` (-), the maximum taken over the
        piecewise-linear signal in the window. Negative values mean the rotor
        never reached rated speed.
    """
    rated = check_positive("omega_rated", omega_rated)
    _, (ow,) = _prepare(t, t_start, t_end, omega=omega)
    excess = float(np.max(ow)) - rated
    return Overspeed(absolute=excess, relative=excess / rated)


def pitch_travel(t, pitch, t_start=None, t_end=None) -> float:
    """Accumulated pitch travel ``integral |d pitch / dt| dt`` over a window.

    Parameters
    ----------
    t : array_like, shape (n,)
        Strictly increasing time in s, ``n >= 2``.
    pitch : array_like, shape (n,)
        Blade pitch angle in rad (the package convention).
    t_start, t_end : float, optional
        Window in s; default the whole record.

    Returns
    -------
    float
        Total variation ``sum_k |pitch_{k+1} - pitch_k|`` of the
        piecewise-linear pitch signal in the window, in **rad**. The result is
        linear in the input unit: pitch in degrees gives degrees (as
        :func:`compute_metrics` does with ``pitch_deg``).
    """
    _, (pw,) = _prepare(t, t_start, t_end, pitch=pitch)
    return float(np.sum(np.abs(np.diff(pw))))


def peak_rate(t, x, t_start=None, t_end=None) -> float:
    """Largest absolute rate of change of ``x`` over a window.

    Parameters
    ----------
    t : array_like, shape (n,)
        Strictly increasing time in s, ``n >= 2``.
    x : array_like, shape (n,)
        Signal (e.g. pitch in rad).
    t_start, t_end : float, optional
        Window in s; default the whole record.

    Returns
    -------
    float
        ``max_k |x_{k+1} - x_k| / (t_{k+1} - t_k)``, the largest slope of the
        piecewise-linear signal, in unit of ``x`` per s (rad/s for pitch in
        rad).
    """
    tw, (xw,) = _prepare(t, t_start, t_end, x=x)
    return float(np.max(np.abs(np.diff(xw) / np.diff(tw))))


# --------------------------------------------------------------------------- settling
def settling_time(
    t, y, t_step, y_final, tolerance=0.02, y_initial=None, t_end=None
) -> float:
    """Settling time of a step response.

    Parameters
    ----------
    t : array_like, shape (n,)
        Strictly increasing time in s, ``n >= 2``.
    y : array_like, shape (n,)
        Response.
    t_step : float
        Time of the step in s, inside ``[t[0], t_end)``.
    y_final : float
        Value the response should settle to.
    tolerance : float, optional
        Half-width of the settling band relative to the step size, in
        ``(0, 1)``; default 0.02 (the 2 % band).
    y_initial : float, optional
        Value before the step; default ``y`` linearly interpolated at
        ``t_step``. Must differ from ``y_final``.
    t_end : float, optional
        End of the record considered, in s; default ``t[-1]``.

    Returns
    -------
    float
        ``t_s - t_step`` in s, where ``t_s`` is the earliest time after
        ``t_step`` from which the piecewise-linear ``y`` stays within
        ``|y - y_final| <= tolerance * |y_final - y_initial|`` up to ``t_end``
        (only samples with ``t_step <= t <= t_end`` are considered; the band
        crossing is linearly interpolated between the last sample outside the
        band and the next one). 0 if every such sample is already in the
        band. **NaN if the response does not settle within the record**, that
        is, if the last sample considered is outside the band.
    """
    t = _time(t)
    y = _signal("y", y, t.shape[0])
    tol = check_in_range("tolerance", tolerance, 0.0, 1.0, low_open=True, high_open=True)
    y_fin = check_finite("y_final", y_final)
    t_stop = float(t[-1]) if t_end is None else check_finite("t_end", t_end)
    if not t[0] <= t_stop <= t[-1]:
        raise ValueError(f"t_end must lie in the record [{t[0]:g}, {t[-1]:g}] s, got {t_end!r}")
    ts = check_finite("t_step", t_step)
    if not t[0] <= ts < t_stop:
        raise ValueError(
            f"t_step must lie in [{t[0]:g}, {t_stop:g}) s (record start to t_end), got {t_step!r}"
        )
    y_ini = float(np.interp(ts, t, y)) if y_initial is None else check_finite("y_initial", y_initial)
    step = y_fin - y_ini
    if step == 0.0:
        raise ValueError(
            f"y_initial must differ from y_final (step size 0 has no settling band), "
            f"got y_initial = y_final = {y_fin!r}"
        )
    return _settle(t, y, ts, t_stop, y_fin, tol * abs(step))


def _settle(t, y, t_step, t_stop, y_final, band) -> float:
    """Core of :func:`settling_time` (inputs already checked)."""
    sel = (t >= t_step) & (t <= t_stop)
    tk, ek = t[sel], y[sel] - y_final
    if tk.shape[0] == 0:
        return math.nan
    outside = np.flatnonzero(np.abs(ek) > band)
    if outside.shape[0] == 0:
        return 0.0
    k = int(outside[-1])
    if k == tk.shape[0] - 1:
        return math.nan
    edge = band if ek[k] > band else -band
    frac = (ek[k] - edge) / (ek[k] - ek[k + 1])
    return float(tk[k] + frac * (tk[k + 1] - tk[k]) - t_step)


def step_settling_times(
    t, y, y_ref, tolerance=0.02, min_step=None
) -> list[tuple[float, float]]:
    """Settling time after every step of a piecewise-constant reference.

    Parameters
    ----------
    t : array_like, shape (n,)
        Strictly increasing time in s, ``n >= 2``.
    y : array_like, shape (n,)
        Response (e.g. generator torque in N m).
    y_ref : array_like, shape (n,)
        Piecewise-constant reference (same unit).
    tolerance : float, optional
        Settling band relative to each step size, in ``(0, 1)``; default 0.02.
    min_step : float, optional
        A sample-to-sample change ``|y_ref[k] - y_ref[k-1]| > min_step`` is a
        step. Default ``0.01 * (max(y_ref) - min(y_ref))``; a smoothly varying
        reference then has no steps.

    Returns
    -------
    list of (float, float)
        One ``(t_step, settling_time)`` pair per step, in time order.
        Consecutive changing samples form one step; ``t_step`` is the time of
        the first sample after the step begins (the first sample that differs
        from the old level), the step goes from the level before the run,
        ``y_initial``, to the level at its end, ``y_final``. The settling time
        is that of :func:`settling_time` with these values, the record for
        each step ending at the next step (or at ``t[-1]``): NaN if ``y`` does
        not settle in the band ``tolerance * |y_final - y_initial|`` around the
        *reference* level before the next step. Empty list if no step.
    """
    t = _time(t)
    y = _signal("y", y, t.shape[0])
    ref = _signal("y_ref", y_ref, t.shape[0])
    tol = check_in_range("tolerance", tolerance, 0.0, 1.0, low_open=True, high_open=True)
    if min_step is None:
        threshold = 0.01 * float(np.max(ref) - np.min(ref))
    else:
        threshold = check_positive("min_step", min_step, allow_zero=True)
    jumps = np.flatnonzero(np.abs(np.diff(ref)) > threshold) + 1  # first sample at new value
    if jumps.shape[0] == 0:
        return []
    # Merge runs of consecutive changing samples into one step.
    runs: list[tuple[int, int]] = []
    first = last = int(jumps[0])
    for k in jumps[1:]:
        k = int(k)
        if k == last + 1:
            last = k
        else:
            runs.append((first, last))
            first = last = k
    runs.append((first, last))
    out: list[tuple[float, float]] = []
    for j, (first, last) in enumerate(runs):
        t_step = float(t[first])
        t_stop = float(t[runs[j + 1][0]]) if j + 1 < len(runs) else float(t[-1])
        y_ini, y_fin = float(ref[first - 1]), float(ref[last])
        step = y_fin - y_ini
        if step == 0.0 or t_stop <= t_step:
            out.append((t_step, math.nan))
            continue
        out.append((t_step, _settle(t, y, t_step, t_stop, y_fin, tol * abs(step))))
    return out


# --------------------------------------------------------------------------- fatigue
def damage_equivalent_load(t, load, m=4.0, f_eq=1.0, t_start=None, t_end=None) -> float:
    """Damage-equivalent load (DEL) by rainflow counting.

    Parameters
    ----------
    t : array_like, shape (n,)
        Strictly increasing time in s, ``n >= 2``.
    load : array_like, shape (n,)
        Load signal (e.g. shaft torque in N m).
    m : float, optional
        Wöhler (S-N curve) exponent, ``> 0``; default 4 (steel shaft).
    f_eq : float, optional
        Equivalent load frequency in Hz, ``> 0``; default 1 Hz.
    t_start, t_end : float, optional
        Window in s; default the whole record.

    Returns
    -------
    float
        ``DEL = (sum_i n_i S_i^m / (f_eq T))^(1/m)`` in the unit of ``load``,
        with ``T = t_end - t_start`` the record length and ``(S_i, n_i)`` the
        ranges (peak to valley, *not* amplitudes) and counts from rainflow
        counting of the windowed signal after ASTM E1049-85 §5.4.4
        (:func:`wtmrc.study.rainflow.rainflow_damage`, compiled; full cycles
        count 1, the residual half cycles 0.5, the first and last samples are
        reversals). No mean-stress correction,
        no binning. It is the range of the sinusoid at ``f_eq`` that would
        do the same Miner damage in ``T``; a cosine of amplitude ``A`` at
        ``f_eq`` over whole periods gives exactly ``2 A``.
    """
    exponent = check_positive("m", m)
    freq = check_positive("f_eq", f_eq)
    tw, (lw,) = _prepare(t, t_start, t_end, load=load)
    duration = float(tw[-1] - tw[0])
    return (rainflow_damage(lw, exponent) / (freq * duration)) ** (1.0 / exponent)


# --------------------------------------------------------------------------- decay
@dataclass(frozen=True)
class DecayEstimate:
    """Decay of an oscillation about its final value (see :func:`oscillation_decay`).

    Attributes
    ----------
    y_final : float
        Value the oscillation is taken about.
    peak_times : tuple of float
        Times (s) of the half-wave peaks used, ``t_1 < ... < t_n``.
    peak_deviations : tuple of float
        Signed deviations ``y(t_i) - y_final`` at those peaks (alternating sign).
    decay_ratio : float
        Per-period amplitude ratio ``(a_n / a_1)^(2 / (n - 1))``, ``a_i =
        |peak_deviations[i]|``; for ``n = 3`` the classic second peak / first
        peak of the same sign. NaN if fewer than two peaks were found.
    log_decrement : float
        ``delta = -ln(decay_ratio)`` (per period).
    damping_ratio : float
        ``zeta = delta / sqrt(4 pi^2 + delta^2)``, exact for a linear
        second-order mode ``exp(-zeta wn t) cos(wd t)``.
    damped_period : float
        ``2 (t_n - t_1) / (n - 1)`` in s.
    """

    y_final: float
    peak_times: tuple[float, ...]
    peak_deviations: tuple[float, ...]
    decay_ratio: float
    log_decrement: float
    damping_ratio: float
    damped_period: float


def damping_from_log_decrement(delta) -> float:
    """Damping ratio from the logarithmic decrement per period.

    Parameters
    ----------
    delta : float
        ``ln(x_k / x_{k+1})`` for peaks one damped period apart, ``>= 0``.

    Returns
    -------
    float
        ``zeta = delta / sqrt(4 pi^2 + delta^2)`` (-), the inverse of
        ``delta = 2 pi zeta / sqrt(1 - zeta^2)``.
    """
    d = check_positive("delta", delta, allow_zero=True)
    return d / math.sqrt(4.0 * math.pi**2 + d**2)


def _refine_peak(t: np.ndarray, a: np.ndarray, k: int) -> tuple[float, float]:
    """Vertex of the parabola through samples ``k-1, k, k+1`` of ``a``."""
    tt = t[k - 1 : k + 2] - t[k]
    aa = a[k - 1 : k + 2]
    c2, c1, c0 = np.polyfit(tt, aa, 2)
    if c2 >= 0.0:
        return float(t[k]), float(a[k])
    tv = -c1 / (2.0 * c2)
    if not tt[0] <= tv <= tt[2]:
        return float(t[k]), float(a[k])
    return float(t[k] + tv), float(c0 - c1**2 / (4.0 * c2))


def oscillation_decay(
    t, y, t_start, t_end=None, y_final=None, final_fraction=0.25, n_peaks=3
) -> DecayEstimate:
    """Decay of the oscillation of ``y`` about its final value after an event.

    The decay ratio and damping-ratio estimate are defined in the Notes.

    Parameters
    ----------
    t : array_like, shape (n,)
        Strictly increasing time in s, ``n >= 2``.
    y : array_like, shape (n,)
        Signal (e.g. drive-train torsion angle in rad).
    t_start : float
        Time of the event in s.
    t_end : float, optional
        End of the window in s; default ``t[-1]``.
    y_final : float, optional
        Value the oscillation decays to; default estimated as in step 2 of
        the Notes.
    final_fraction : float, optional
        Fraction of the window used to estimate ``y_final``, in ``(0, 1]``.
    n_peaks : int, optional
        Largest number of half-wave peaks used, ``>= 2``; default 3
        (second / first peak of the same sign).

    Returns
    -------
    DecayEstimate
        With ``decay_ratio``, ``log_decrement``, ``damping_ratio`` and
        ``damped_period`` NaN if fewer than two peaks are found (no
        oscillation in the window).

    Notes
    -----
    1. Window ``[t_start, t_end]`` (default to the end of the record).
    2. ``y_final``: given, or the time average of ``y`` over the last
       ``final_fraction`` of the window.
    3. The deviation ``e = y - y_final`` is split into half-waves at its sign
       changes (``e >= 0`` counts as positive). In each half-wave the sample of
       largest ``|e|`` is a peak, kept only if it is not the first or last
       sample of the window (a maximum at the window edge is no extremum). Its
       time and amplitude are refined by the parabola through it and its two
       neighbours.
    4. With the first ``n = min(n_peaks, found)`` peak amplitudes ``a_1 ...
       a_n`` (alternating in sign, half a period apart):
       ``decay_ratio = (a_n / a_1)^(2 / (n - 1))`` per period,
       ``log_decrement = -ln(decay_ratio)``, ``damping_ratio = delta /
       sqrt(4 pi^2 + delta^2)``.
    """
    t = _time(t)
    y = _signal("y", y, t.shape[0])
    if t_start is None:
        raise ValueError("t_start is missing; the time of the event (s) is required")
    frac = check_in_range("final_fraction", final_fraction, 0.0, 1.0, low_open=True)
    if isinstance(n_peaks, bool) or not isinstance(n_peaks, (int, np.integer)) or n_peaks < 2:
        raise ValueError(f"n_peaks must be an integer >= 2, got {n_peaks!r}")
    a, b = _bounds(t, t_start, t_end)
    tw, (yw,) = _window(t, a, b, y)
    if y_final is None:
        c = b - frac * (b - a)
        tf, (yf,) = _window(tw, c, b, yw) if c > a else (tw, [yw])
        y_fin = _trapezoid(tf, yf) / (tf[-1] - tf[0])
    else:
        y_fin = check_finite("y_final", y_final)
    e = yw - y_fin
    positive = e >= 0.0
    edges = np.concatenate(([0], np.flatnonzero(positive[1:] != positive[:-1]) + 1, [e.shape[0]]))
    mag = np.abs(e)
    times: list[float] = []
    devs: list[float] = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        k = int(lo + np.argmax(mag[lo:hi]))
        if k == 0 or k == e.shape[0] - 1 or mag[k] == 0.0:
            continue
        tp, ap = _refine_peak(tw, mag, k)
        times.append(tp)
        devs.append(math.copysign(ap, e[k]))
        if len(times) == n_peaks:
            break
    n = len(times)
    if n < 2:
        nan = math.nan
        return DecayEstimate(y_fin, tuple(times), tuple(devs), nan, nan, nan, nan)
    ratio = (abs(devs[-1]) / abs(devs[0])) ** (2.0 / (n - 1))
    delta = -math.log(ratio)
    zeta = delta / math.sqrt(4.0 * math.pi**2 + delta**2)
    period = 2.0 * (times[-1] - times[0]) / (n - 1)
    return DecayEstimate(y_fin, tuple(times), tuple(devs), ratio, delta, zeta, period)


def decay_ratio(t, y, t_start, t_end=None, y_final=None, final_fraction=0.25, n_peaks=3) -> float:
    """Per-period decay ratio of the oscillation of ``y`` after an event.

    Shorthand for ``oscillation_decay(...).decay_ratio``; see
    :func:`oscillation_decay` for the exact definition and parameters. With
    the default ``n_peaks=3`` it is the amplitude of the second peak of the
    deviation ``y - y_final`` divided by the first peak of the same sign, one
    damped period earlier. NaN if no oscillation is found.
    """
    return oscillation_decay(t, y, t_start, t_end, y_final, final_fraction, n_peaks).decay_ratio


# --------------------------------------------------------------------------- aggregate
METRIC_UNITS: dict[str, str] = {
    "rotor_speed_rms_error": "rad/s",
    "max_overspeed": "rad/s",
    "max_overspeed_relative": "-",
    "generator_torque_rms_error": "N m",
    "torque_settling_time_mean": "s",
    "n_torque_steps": "-",
    "electrical_power_std": "W",
    "pitch_travel_deg": "deg",
    "peak_pitch_rate_deg_s": "deg/s",
    "shaft_torque_std": "N m",
    "shaft_torque_del": "N m",
    "torsion_decay_ratio": "-",
    "torsion_damping_ratio": "-",
}
"""Unit of every scalar entry of :meth:`RunMetrics.to_dict`."""


@dataclass(frozen=True)
class RunMetrics:
    """Metrics of one closed-loop run (see :func:`compute_metrics`).

    Attributes
    ----------
    rotor_speed_rms_error : float
        :func:`rms_error` of ``rotor_speed`` vs ``rotor_speed_ref``, rad/s.
    max_overspeed : float
        ``max(rotor_speed) - rated_rotor_speed``, rad/s (:func:`max_overspeed`).
    max_overspeed_relative : float
        ``max_overspeed / rated_rotor_speed`` (-).
    generator_torque_rms_error : float
        :func:`rms_error` of ``generator_torque`` vs ``generator_torque_ref``, N m.
    torque_settling_time_mean : float
        Mean of the settling times after the generator-torque reference
        steps, s; NaN if there is no step or any step did not settle.
    torque_settling_times : tuple of (float, float)
        ``(t_step, settling_time)`` per step (:func:`step_settling_times`).
    electrical_power_std : float
        :func:`std` of ``electrical_power``, W.
    pitch_travel_deg : float
        :func:`pitch_travel` of ``pitch_deg``, deg.
    peak_pitch_rate_deg_s : float
        :func:`peak_rate` of ``pitch_deg``, deg/s.
    shaft_torque_std : float
        :func:`std` of ``shaft_torque``, N m.
    shaft_torque_del : float
        :func:`damage_equivalent_load` of ``shaft_torque``, N m.
    torsion_decay_ratio, torsion_damping_ratio : float or None
        :func:`oscillation_decay` of ``torsion_angle`` from ``t_event``; None
        when the record has no torsion angle or no ``t_event`` was given.
        Meaningful when the angle oscillates about a level; after a grid fault
        with a rate-limited torque recovery the angle follows a slow ramp for
        seconds and these numbers describe the ramp, not the 2.2 Hz mode: use
        :func:`wtmrc.study.evaluation.torsion_rate_decay` (torsion rate) there.
    """

    rotor_speed_rms_error: float
    max_overspeed: float
    max_overspeed_relative: float
    generator_torque_rms_error: float
    torque_settling_time_mean: float
    torque_settling_times: tuple[tuple[float, float], ...]
    electrical_power_std: float
    pitch_travel_deg: float
    peak_pitch_rate_deg_s: float
    shaft_torque_std: float
    shaft_torque_del: float
    torsion_decay_ratio: float | None = None
    torsion_damping_ratio: float | None = None

    def to_dict(self, include_lists: bool = False) -> dict[str, Any]:
        """Flat dictionary for tables (units in :data:`METRIC_UNITS`).

        Parameters
        ----------
        include_lists : bool, optional
            Also include ``torque_settling_times`` as a list of
            ``[t_step, settling_time]`` pairs (JSON friendly). Default False:
            scalars only, with the number of steps as ``n_torque_steps``.

        Returns
        -------
        dict
            Field name -> value, in the order of :data:`METRIC_UNITS`.
        """
        raw = asdict(self)
        steps = raw.pop("torque_settling_times")
        out: dict[str, Any] = {}
        for key in METRIC_UNITS:
            out[key] = len(steps) if key == "n_torque_steps" else raw[key]
        if include_lists:
            out["torque_settling_times"] = [list(pair) for pair in steps]
        return out


REQUIRED_KEYS = (
    "time",
    "rotor_speed",
    "rotor_speed_ref",
    "generator_torque",
    "generator_torque_ref",
    "electrical_power",
    "pitch_deg",
    "shaft_torque",
)

_MISSING = object()


def _field(record, key: str):
    """``record[key]`` or ``record.key``; ``_MISSING`` if neither exists."""
    if isinstance(record, Mapping):
        return record.get(key, _MISSING)
    value = getattr(record, key, _MISSING)
    if value is _MISSING:
        try:
            value = record[key]
        except (KeyError, IndexError, TypeError, ValueError):
            return _MISSING
    return value


def _divergence_time(record) -> str:
    """Best description of when a diverged run stopped."""
    for key in ("diverged_at", "t_diverged", "divergence_time"):
        value = _field(record, key)
        if value is not _MISSING and value is not None:
            try:
                return f"{float(value):g}"
            except (TypeError, ValueError):
                pass
    time = _field(record, "time")
    if time is not _MISSING:
        try:
            arr = np.asarray(time, dtype=float)
            if arr.size:
                return f"{float(arr.reshape(-1)[-1]):g}"
        except (TypeError, ValueError):
            pass
    return "?"


def compute_metrics(
    result_like,
    rated_rotor_speed,
    *,
    t_start=None,
    t_end=None,
    t_event=None,
    settling_tolerance=0.02,
    del_exponent=4.0,
    del_frequency=1.0,
) -> RunMetrics:
    """All metrics of one run.

    Parameters
    ----------
    result_like : mapping or object
        A record of equal-length 1-D arrays, accessed as ``result_like[key]``
        (mapping) or ``result_like.key`` (attribute), with at least ``time``
        (s), ``rotor_speed``, ``rotor_speed_ref`` (rad/s),
        ``generator_torque``, ``generator_torque_ref``, ``shaft_torque``
        (N m), ``electrical_power`` (W), ``pitch_deg`` (deg) and optionally
        ``torsion_angle`` (rad). If it has a true ``diverged`` key/attribute
        the run is refused; the divergence time is read from ``diverged_at``,
        ``t_diverged`` or ``divergence_time`` (else the last ``time``).
    rated_rotor_speed : float
        Rated rotor speed in rad/s, ``> 0`` (NREL 5 MW: 12.1 rpm).
    t_start, t_end : float, optional
        Evaluation window in s (e.g. to skip an initial transient); default
        the whole record. Every metric uses this window; the torque steps
        are those inside it.
    t_event : float, optional
        Time of an event (e.g. a grid fault) from which the decay of the
        torsion oscillation is measured, inside the window; needs
        ``torsion_angle``.
    settling_tolerance : float, optional
        Relative settling band for the torque steps, default 0.02.
    del_exponent, del_frequency : float, optional
        Wöhler exponent and equivalent frequency (Hz) of the shaft-torque
        DEL; default 4 and 1 Hz.

    Returns
    -------
    RunMetrics

    Raises
    ------
    ValueError
        If the run diverged, a key is missing, the arrays differ in length,
        contain NaN/inf, time is not strictly increasing, or a parameter is
        out of range.
    """
    diverged = _field(result_like, "diverged")
    if diverged is not _MISSING and bool(diverged):
        raise ValueError(
            f"metrics requested on a run that diverged at t = {_divergence_time(result_like)} s; "
            "result_like.diverged must be false"
        )
    rated = check_positive("rated_rotor_speed", rated_rotor_speed)
    check_in_range("settling_tolerance", settling_tolerance, 0.0, 1.0, low_open=True, high_open=True)
    check_positive("del_exponent", del_exponent)
    check_positive("del_frequency", del_frequency)

    data: dict[str, np.ndarray] = {}
    for key in REQUIRED_KEYS:
        value = _field(result_like, key)
        if value is _MISSING or value is None:
            raise ValueError(
                f"result_like is missing the key {key!r}; required keys are {', '.join(REQUIRED_KEYS)}"
            )
        data[key] = as_vector(f"result_like[{key!r}]", value)
    torsion = _field(result_like, "torsion_angle")
    if torsion is not _MISSING and torsion is not None:
        data["torsion_angle"] = as_vector("result_like['torsion_angle']", torsion)
    n = data["time"].shape[0]
    for key, arr in data.items():
        if arr.shape[0] != n:
            raise ValueError(
                f"result_like[{key!r}] must have the length of result_like['time'] ({n}), "
                f"got length {arr.shape[0]}"
            )
    t = check_increasing("result_like['time']", data["time"], min_length=2)
    a, b = _bounds(t, t_start, t_end)
    tw, cut = _window(t, a, b, *(data[k] for k in data if k != "time"))
    w = dict(zip([k for k in data if k != "time"], cut))

    steps = step_settling_times(
        tw, w["generator_torque"], w["generator_torque_ref"], tolerance=settling_tolerance
    )
    settle = [s for _, s in steps]
    settle_mean = float(np.mean(settle)) if settle and not any(math.isnan(s) for s in settle) else math.nan
    over = max_overspeed(tw, w["rotor_speed"], rated)

    decay = damping = None
    if t_event is not None:
        if "torsion_angle" not in w:
            raise ValueError("t_event needs result_like['torsion_angle'], which the record does not have")
        te = check_finite("t_event", t_event)
        if not a <= te < b:
            raise ValueError(f"t_event must lie in the window [{a:g}, {b:g}) s, got {t_event!r}")
        est = oscillation_decay(tw, w["torsion_angle"], te)
        decay, damping = est.decay_ratio, est.damping_ratio

    return RunMetrics(
        rotor_speed_rms_error=rms_error(tw, w["rotor_speed"], w["rotor_speed_ref"]),
        max_overspeed=over.absolute,
        max_overspeed_relative=over.relative,
        generator_torque_rms_error=rms_error(tw, w["generator_torque"], w["generator_torque_ref"]),
        torque_settling_time_mean=settle_mean,
        torque_settling_times=tuple((float(a_), float(s_)) for a_, s_ in steps),
        electrical_power_std=std(tw, w["electrical_power"]),
        pitch_travel_deg=pitch_travel(tw, w["pitch_deg"]),
        peak_pitch_rate_deg_s=peak_rate(tw, w["pitch_deg"]),
        shaft_torque_std=std(tw, w["shaft_torque"]),
        shaft_torque_del=damage_equivalent_load(
            tw, w["shaft_torque"], m=del_exponent, f_eq=del_frequency
        ),
        torsion_decay_ratio=decay,
        torsion_damping_ratio=damping,
    )
