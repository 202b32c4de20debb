"""A root of a scalar function in a bracket: Brent's method.

Brent (*Algorithms for Minimization without Derivatives*, 1973, chapter 4):
keep a bracket ``[b, c]`` with ``f(b) f(c) <= 0`` and ``|f(b)| <= |f(c)|``;
step from ``b`` by inverse quadratic interpolation through the last three
points (the secant when only two differ), unless that step leaves the
bracket's nearer three quarters or shrinks the steps too slowly, in which
case bisect. It converges as fast as the secant method on smooth functions
and never slower than about twice bisection.
"""

from __future__ import annotations

import math
import sys

__all__ = ["brent", "EPS"]

#: Machine epsilon of a float.
EPS = sys.float_info.epsilon


def brent(f, a: float, b: float, *, xtol: float = 1e-12, rtol: float = 4 * EPS, maxiter: int = 500) -> float:
    """A root of ``f`` in ``[a, b]``, where ``f(a)`` and ``f(b)`` differ in sign.

    Parameters
    ----------
    f : callable
        ``float -> float``, continuous on ``[a, b]``.
    a, b : float
        The bracket (either order).
    xtol, rtol : float
        Absolute and relative tolerance: the returned ``x`` is within
        ``xtol + rtol |x|`` of a sign change of ``f`` (a root for a continuous
        ``f``); ``rtol`` is at least ``4 EPS``. A point where ``f`` is exactly 0
        ends the search at once.
    maxiter : int
        Most evaluations of ``f`` after the two at the ends.

    Returns
    -------
    float

    Raises
    ------
    ValueError
        If the bracket or the tolerances are not finite, ``xtol < 0``,
        ``rtol < 4 EPS``, ``maxiter`` is not an integer >= 0, ``f(a)`` and
        ``f(b)`` have the same sign (or one is NaN), or ``f`` is NaN at a
        point of the search.
    RuntimeError
        If the tolerance is not met after ``maxiter`` evaluations (not for a
        continuous ``f``: bisection alone would need about 2100 halvings to
        reach ``xtol = 0`` from the largest float).
    """
    a, b = float(a), float(b)
    if not (math.isfinite(a) and math.isfinite(b)):
        raise ValueError(f"the bracket [a, b] must be finite, got [{a!r}, {b!r}]")
    if not (math.isfinite(xtol) and xtol >= 0):
        raise ValueError(f"xtol must be a finite number >= 0, got {xtol!r}")
    if not (math.isfinite(rtol) and rtol >= 4 * EPS):
        raise ValueError(f"rtol must be a finite number >= 4 EPS = {4 * EPS:.3g}, got {rtol!r}")
    if isinstance(maxiter, bool) or not isinstance(maxiter, int):
        raise TypeError(f"maxiter must be an integer >= 0, got {maxiter!r}")
    if maxiter < 0:
        raise ValueError(f"maxiter must be an integer >= 0, got {maxiter!r}")
    fa, fb = float(f(a)), float(f(b))
    if fa == 0.0:
        return a
    if fb == 0.0:
        return b
    if not (fa < 0.0 < fb or fb < 0.0 < fa):
        raise ValueError(
            f"f(a) and f(b) must differ in sign: f({a!r}) = {fa!r}, f({b!r}) = {fb!r} (no root is bracketed)"
        )
    c, fc = a, fa  # the bracket is [b, c] (either order); a is the previous b
    step = last = b - a  # this step and the one before it
    for k in range(maxiter + 1):
        if (fb > 0.0) == (fc > 0.0):  # the sign change is between a and b: start again from there
            c, fc = a, fa
            step = last = b - a
        if abs(fc) < abs(fb):  # b is the best point
            a, fa = b, fb
            b, fb = c, fc
            c, fc = a, fa
        tol = 0.5 * (xtol + rtol * abs(b))
        half = 0.5 * (c - b)
        if abs(half) <= tol or fb == 0.0:
            return b
        if k == maxiter:
            break
        if abs(last) >= tol and abs(fa) > abs(fb):
            s = fb / fa
            if a == c:  # two distinct points: secant
                p, q = 2.0 * half * s, 1.0 - s
            else:  # three: inverse quadratic interpolation
                qa, r = fa / fc, fb / fc
                p = s * (2.0 * half * qa * (qa - r) - (b - a) * (r - 1.0))
                q = (qa - 1.0) * (r - 1.0) * (s - 1.0)
            if p > 0.0:
                q = -q
            else:
                p = -p
            # accept the interpolation if it stays well inside the bracket and
            # the step is less than half the step before last
            if 2.0 * p < min(3.0 * half * q - abs(tol * q), abs(last * q)):
                last, step = step, p / q
            else:
                step = last = half
        else:
            step = last = half
        a, fa = b, fb
        b += step if abs(step) > tol else math.copysign(tol, half)
        fb = float(f(b))
        if math.isnan(fb):
            raise ValueError(f"f({b!r}) is NaN: no root can be found")
    raise RuntimeError(f"brent: no convergence in the bracket [{b!r}, {c!r}] after the allowed evaluations")
