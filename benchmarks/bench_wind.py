"""Timings of wtmrc.plant: turbulence generation and series evaluation.

Run with ``python benchmarks/bench_wind.py``. Prints the median and the best
of several repeats (wall clock, ``time.perf_counter``).
"""

from __future__ import annotations

import statistics
import time

import numpy as np

from wtmrc.plant import wind


def _time(fn, repeats: int = 7, number: int = 20) -> tuple[float, float]:
    """Return (median, best) seconds per call of ``fn``."""
    runs = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(number):
            fn()
        runs.append((time.perf_counter() - start) / number)
    return statistics.median(runs), min(runs)


def main() -> None:
    dt = 0.05
    print(f"wtmrc.plant benchmarks (numpy {np.__version__})")
    for duration in (100.0, 600.0):
        med, best = _time(lambda: wind.turbulent_wind(12.0, duration, dt, seed=1))
        n = round(duration / dt) + 1
        print(f"turbulent_wind   {duration:5.0f} s at dt={dt} s ({n:6d} samples): "
              f"median {med * 1e3:7.3f} ms, best {best * 1e3:7.3f} ms")
    series = wind.turbulent_wind(12.0, 600.0, dt, seed=1)
    med, best = _time(lambda: wind.rotor_effective_filter(series))
    print(f"rotor_effective_filter  600 s:                    median {med * 1e3:7.3f} ms, best {best * 1e3:7.3f} ms")
    med, best = _time(lambda: wind.extreme_operating_gust(12.0, duration=40.0, dt=dt))
    print(f"extreme_operating_gust   40 s:                    median {med * 1e3:7.3f} ms, best {best * 1e3:7.3f} ms")
    med, best = _time(lambda: series(123.456), number=10000)
    print(f"WindSeries(t) scalar, 12001-sample series:        median {med * 1e6:7.3f} us, best {best * 1e6:7.3f} us")
    times = np.linspace(0.0, 600.0, 100_001)
    med, best = _time(lambda: series(times))
    print(f"WindSeries(t) vector of 100001 times:             median {med * 1e3:7.3f} ms, best {best * 1e3:7.3f} ms")


if __name__ == "__main__":
    main()
