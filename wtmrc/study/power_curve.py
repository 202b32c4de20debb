"""The power curve by the method of bins (IEC 61400-12-1), from simulated runs.

IEC 61400-12-1 measures a power curve from averages over consecutive periods (normally
10 minutes) of the hub-height wind speed and the electrical power, sorted into wind-speed bins
0.5 m/s wide, centred on multiples of 0.5 m/s; each bin's point is the mean wind speed and the
mean power of the periods in it, with their count. Here the periods are **shorter** than the
standard's 10 minutes (a parameter, ``window``; e.g. 60 s windows of a 600 s run), so that a few
simulated runs give enough periods; a shorter window keeps more of the turbulence inside each
average and spreads the periods over more bins. No air-density normalisation and no
turbulence-intensity or site correction are applied (the simulated air density is the
turbine's, constant).

:func:`window_means` cuts one record into windows and averages each (trapezoidal time means,
:func:`wtmrc.study.metrics.time_mean`); :func:`bin_power_curve` bins pairs of window means;
:func:`binned_power_curve` does both for finished runs (their ``wind_speed`` column: the wind the
plant was given, the hub-height series or its rotor-effective wind, as the scenario's
``wind_field`` says).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wtmrc._validation import check_positive
from wtmrc.study.metrics import time_mean

__all__ = ["IEC_BIN_WIDTH", "BinnedPowerCurve", "window_means", "bin_power_curve", "binned_power_curve"]

#: Width of IEC 61400-12-1's wind-speed bins, m/s (centred on its multiples).
IEC_BIN_WIDTH = 0.5


def window_means(t, y, window: float, *, t_start: float | None = None) -> np.ndarray:
    """Time means of ``y`` over consecutive windows of ``window`` s from ``t_start`` (default ``t[0]``).

    The windows are ``[t_start + k window, t_start + (k + 1) window]`` for every ``k`` whose window
    ends inside the record; a last, shorter part is left out.

    Raises
    ------
    ValueError
        For a non-positive ``window``, a ``t_start`` outside the record, or a window longer than
        the record from ``t_start`` (no whole window), and as :func:`wtmrc.study.metrics.time_mean`.
    """
    w = check_positive("window", window)
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ValueError(f"t must be a 1-D array of at least 2 samples, got shape {t.shape}")
    a = float(t[0]) if t_start is None else float(t_start)
    if not t[0] <= a < t[-1]:
        raise ValueError(f"t_start must lie in the record [{t[0]:g}, {t[-1]:g}) s, got {t_start!r}")
    n = math.floor((float(t[-1]) - a) / w + 1e-9)
    if n < 1:
        raise ValueError(f"window = {w:g} s is longer than the record from t_start = {a:g} s to "
                         f"{t[-1]:g} s: no whole window")
    return np.array([time_mean(t, y, a + k * w, min(a + (k + 1) * w, float(t[-1]))) for k in range(n)])


@dataclass(frozen=True)
class BinnedPowerCurve:
    """A power curve by the method of bins: one entry per occupied bin, in order of wind speed.

    Attributes
    ----------
    bin_centre : numpy.ndarray
        Bin centres, m/s (multiples of ``bin_width``).
    wind_speed : numpy.ndarray
        Mean of the window-mean wind speeds in each bin, m/s.
    electrical_power : numpy.ndarray
        Mean of the window-mean electrical powers in each bin, W.
    count : numpy.ndarray
        Number of windows in each bin (int).
    window : float
        Averaging window, s (NaN when the means were given directly).
    bin_width : float
        Bin width, m/s.
    """

    bin_centre: np.ndarray
    wind_speed: np.ndarray
    electrical_power: np.ndarray
    count: np.ndarray
    window: float
    bin_width: float

    def __len__(self) -> int:
        return int(self.bin_centre.size)

    def rows(self) -> list[dict]:
        """One dict per bin: ``bin_centre``, ``wind_speed`` (m/s), ``electrical_power`` (W), ``count``."""
        return [{"bin_centre": float(c), "wind_speed": float(v), "electrical_power": float(p), "count": int(n)}
                for c, v, p, n in zip(self.bin_centre, self.wind_speed, self.electrical_power, self.count)]


def bin_power_curve(wind_means, power_means, *, bin_width: float = IEC_BIN_WIDTH,
                    window: float = math.nan) -> BinnedPowerCurve:
    """Bin pairs of window means (wind speed in m/s, power in W) into bins of ``bin_width`` m/s.

    Bin ``k`` holds the means with ``(k - 1/2) bin_width <= v < (k + 1/2) bin_width``, centred on
    ``k bin_width``. Empty bins are left out.

    Raises
    ------
    ValueError
        For arrays of different lengths, no pair, a non-finite value, or a non-positive ``bin_width``.
    """
    width = check_positive("bin_width", bin_width)
    v = np.asarray(wind_means, dtype=float).ravel()
    p = np.asarray(power_means, dtype=float).ravel()
    if v.size != p.size:
        raise ValueError(f"wind_means and power_means must have the same length, got {v.size} and {p.size}")
    if v.size == 0:
        raise ValueError("no window means to bin: give at least one (wind speed, power) pair")
    if not (np.all(np.isfinite(v)) and np.all(np.isfinite(p))):
        raise ValueError("wind_means and power_means must be finite (a diverged run has no power curve)")
    k = np.floor(v / width + 0.5).astype(int)
    keys = np.unique(k)
    return BinnedPowerCurve(
        bin_centre=keys * width,
        wind_speed=np.array([float(np.mean(v[k == j])) for j in keys]),
        electrical_power=np.array([float(np.mean(p[k == j])) for j in keys]),
        count=np.array([int(np.sum(k == j)) for j in keys]),
        window=float(window), bin_width=width,
    )


def binned_power_curve(results, window: float = 60.0, *, t_start: float | None = None,
                       bin_width: float = IEC_BIN_WIDTH) -> BinnedPowerCurve:
    """The power curve by bins of finished runs: their ``window``-s means of wind speed and power, binned.

    Parameters
    ----------
    results : SimulationResult or sequence of SimulationResult
        Runs with the columns ``time``, ``wind_speed`` and ``electrical_power``
        (:class:`wtmrc.sim.SimulationResult`), e.g. of the ``production`` scenario over wind speeds
        and seeds.
    window : float
        Averaging window, s (60; IEC 61400-12-1 uses 600 s).
    t_start : float, optional
        Start of the first window in each run, s (default the start of the record): leave out the
        start-up transient.
    bin_width : float
        m/s (:data:`IEC_BIN_WIDTH`).

    Raises
    ------
    ValueError
        For no runs, a run that diverged (naming it), or a window that does not fit a run
        (:func:`window_means`).
    """
    runs = [results] if hasattr(results, "electrical_power") else list(results)
    if not runs:
        raise ValueError("results must hold at least one run")
    v_all, p_all = [], []
    for i, r in enumerate(runs):
        if getattr(r, "diverged", False):
            raise ValueError(f"run {i} diverged ({r.message}): a diverged run has no power curve; leave it out "
                             "and count it")
        v_all.append(window_means(r.time, r.wind_speed, window, t_start=t_start))
        p_all.append(window_means(r.time, r.electrical_power, window, t_start=t_start))
    return bin_power_curve(np.concatenate(v_all), np.concatenate(p_all), bin_width=bin_width, window=window)
