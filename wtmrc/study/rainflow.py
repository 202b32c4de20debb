"""Rainflow counting (ASTM E1049-85, section 5.4.4) of a load signal into its Miner damage sum.

:func:`rainflow_damage` is the sum ``sum_i n_i S_i^m`` over the cycles of a signal: the
reversals (the first and the last sample count as reversals, a run of equal samples as one),
then the three-point rule on a stack of reversals: a range ``X`` (the newest two) not smaller
than the range ``Y`` before it closes ``Y`` as a full cycle (``n = 1``), or as a half cycle
(``n = 0.5``) when ``Y`` holds the first reversal; what is left at the end counts as half cycles.
The sum runs in the order in which the cycles are found.

The count is compiled with numba (``nogil``, so that a Monte Carlo's threads count in parallel)
on its first call and cached on disk like the simulation kernel; without numba the same code
runs as Python. The damage-equivalent load of :func:`wtmrc.study.metrics.damage_equivalent_load`
is built on it.
"""

from __future__ import annotations

import functools

import numpy as np

__all__ = ["rainflow_damage"]


def _damage(load: np.ndarray, m: float) -> float:
    """``sum n_i S_i^m`` of ``load`` (float64, contiguous): reversals, then the three-point rule."""
    n = load.shape[0]
    if n < 2:
        return 0.0
    # reversals: the first sample, each sample where the slope changes sign, the last sample
    # (a signal of two samples has only its first: it has no turning point and no last reversal)
    rev = np.empty(n)
    count = 1
    rev[0] = load[0]
    x = load[1]
    d_last = x - load[0]
    for k in range(2, n):
        x_next = load[k]
        if x_next == x:
            continue
        d_next = x_next - x
        if d_last * d_next < 0.0:
            rev[count] = x
            count += 1
        x = x_next
        d_last = d_next
    if n > 2:
        rev[count] = load[n - 1]
        count += 1
    # the three-point rule on a stack of reversals; ``first`` is the oldest reversal still held
    stack = np.empty(count)
    first = 0
    top = 0
    damage = 0.0
    for k in range(count):
        stack[top] = rev[k]
        top += 1
        while top - first >= 3:
            x_range = abs(stack[top - 1] - stack[top - 2])
            y_range = abs(stack[top - 2] - stack[top - 3])
            if x_range < y_range:
                break
            if top - first == 3:  # Y holds the first reversal: a half cycle, the first reversal dropped
                if y_range > 0.0:
                    damage += 0.5 * y_range ** m
                first += 1
            else:  # a full cycle: Y's two reversals leave the stack, the newest stays
                if y_range > 0.0:
                    damage += 1.0 * y_range ** m
                stack[top - 3] = stack[top - 1]
                top -= 2
    for k in range(first, top - 1):  # the residue: half cycles
        y_range = abs(stack[k] - stack[k + 1])
        if y_range > 0.0:
            damage += 0.5 * y_range ** m
    return damage


@functools.lru_cache(maxsize=None)
def _counter():
    """:func:`_damage` compiled (numba, ``nogil``, cached on disk), or as Python without numba.

    A per-process cache of the compiled function: compiled on the first count, not at import."""
    try:
        import numba
    except ImportError:  # pragma: no cover - numba is a pinned dependency
        return _damage
    return numba.njit(cache=True, nogil=True)(_damage)


def rainflow_damage(load, m: float) -> float:
    """The Miner damage sum ``sum_i n_i S_i^m`` of ``load`` by rainflow counting (see the module).

    Parameters
    ----------
    load : array_like, shape (n,)
        The load signal, finite (the caller validates it).
    m : float
        The Wöhler exponent, ``> 0`` (the caller validates it).

    Returns
    -------
    float
        The sum over the cycles of their count (1 or 0.5) times their range (peak to valley) to
        the power ``m``; 0 for fewer than three samples or a constant signal.
    """
    return float(_counter()(np.ascontiguousarray(load, dtype=np.float64), float(m)))
