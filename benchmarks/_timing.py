"""The benchmarks' one timer: the median and the best of repeated runs of a callable.

A benchmark script runs as ``python benchmarks/NAME.py``, so this folder is on ``sys.path``
and ``from _timing import timed`` finds it. Report the median: a single best run overstates
what a user sees.
"""

from __future__ import annotations

import statistics
import time


def timed(fn, repeats: int = 5):
    """``(median, best, result)``: the wall time of ``fn()`` in s over ``repeats`` calls, and its last result."""
    runs, result = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        result = fn()
        runs.append(time.perf_counter() - start)
    return statistics.median(runs), min(runs), result
