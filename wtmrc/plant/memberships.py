"""Triangular membership functions of the Takagi-Sugeno rules on one premise variable.

The one definition of how a premise value ``z`` (the wind speed) weights the
rules: :func:`segment` (plain arithmetic, compiled by the simulator's kernel),
:class:`TriangularMemberships` (the vectorised form the TS model and the PDC
laws evaluate) and :func:`neighbour_pairs` (the rule pairs that can be active
together). Kept apart from :mod:`wtmrc.plant.ts` so that a control law needs
only these weights, not the turbine's linearisation.
"""

from __future__ import annotations

import numpy as np

from wtmrc._validation import check_increasing

__all__ = ["TriangularMemberships", "neighbour_pairs", "rule_index", "segment", "segment_weights"]

_OUTSIDE = ("refuse", "saturate")


def neighbour_pairs(n_rules: int) -> tuple[tuple[int, int], ...]:
    """Pairs ``(i, j)`` that can have ``h_i h_j != 0`` for triangular memberships on one premise.

    Only neighbouring rules overlap, so the pairs are ``(i, i)`` and ``(i, i +/- 1)``, sorted.
    """
    pairs = [(i, i) for i in range(n_rules)]
    pairs += [(i, i + 1) for i in range(n_rules - 1)] + [(i + 1, i) for i in range(n_rules - 1)]
    return tuple(sorted(pairs))


def rule_index(rules, wind_speed: float) -> int:
    """The position of the rule ``wind_speed`` among ``rules`` (premise values, m/s).

    Raises
    ------
    ValueError
        When ``wind_speed`` is not one of ``rules`` (the message lists them).
    """
    centers = [float(r) for r in np.asarray(rules, dtype=float).ravel()]
    try:
        return centers.index(float(wind_speed))
    except ValueError:
        raise ValueError(f"wind_speed = {wind_speed!r} is not a rule; the rules are "
                         f"{', '.join(f'{r:g}' for r in centers)} m/s") from None


def segment(centers, z):
    """Where ``z`` lies among the rules: ``(k, f)``, rule ``k`` weighted ``1 - f``, rule ``k + 1`` ``f``.

    The one definition of the triangular memberships (``outside="saturate"``):
    ``(0, 0.0)`` at and below the first centre, ``(N - 2, 1.0)`` at and above the
    last, ``(0, 0.0)`` for one rule. ``centers`` is any indexable of floats,
    strictly increasing. Plain arithmetic, so that the simulator's compiled
    kernel (:mod:`wtmrc.sim.kernel`) compiles this same function.
    """
    n = len(centers)
    if n == 1 or z <= centers[0]:
        return 0, 0.0
    if z >= centers[n - 1]:
        return n - 2, 1.0
    lo = 0
    hi = n - 1
    while hi - lo > 1:  # centers[lo] <= z < centers[hi]
        mid = (lo + hi) // 2
        if centers[mid] <= z:
            lo = mid
        else:
            hi = mid
    return lo, (z - centers[lo]) / (centers[lo + 1] - centers[lo])


def segment_weights(centers):
    """``z -> (k, 1 - f, f)``: :func:`segment` on fixed ``centers`` (a list), as the estimators call it."""

    def weights(z):
        k, f = segment(centers, z)
        return k, 1.0 - f, f

    return weights


class TriangularMemberships:
    """Triangular membership functions on one premise variable.

    Rule ``i`` peaks (``h_i = 1``) at ``centers[i]`` and falls linearly to 0 at
    the neighbouring centres, so ``sum_i h_i(z) = 1`` on ``[centers[0],
    centers[-1]]`` and at most two neighbouring rules are active at once. The
    first and last functions are shoulders: they saturate at 1 at both ends of
    the range.

    Parameters
    ----------
    centers : array_like
        Premise values of the rules, strictly increasing.
    outside : {"refuse", "saturate"}
        What happens for a premise outside ``[centers[0], centers[-1]]``:
        ``"refuse"`` (default) raises :class:`ValueError`; ``"saturate"`` holds
        the end rule (``h_0 = 1`` below the range, ``h_N-1 = 1`` above), as a
        controller running on a measured premise must.
    """

    def __init__(self, centers, *, outside: str = "refuse"):
        self.centers = check_increasing("rules", centers, min_length=1)
        if outside not in _OUTSIDE:
            raise ValueError(f"outside must be one of {_OUTSIDE}, got {outside!r}")
        self.outside = outside
        self._others: dict = {}  # with_outside's memberships, by policy

    @property
    def n_rules(self) -> int:
        return int(self.centers.size)

    @property
    def range(self) -> tuple[float, float]:
        return float(self.centers[0]), float(self.centers[-1])

    def with_outside(self, outside: str) -> "TriangularMemberships":
        """The same functions with another policy outside the range (``self`` for its own policy).

        Built once per policy and kept: a sweep of the TS model's error asks for it at every
        evaluation of the model.
        """
        if outside == self.outside:
            return self
        other = self._others.get(outside)
        if other is None:
            other = self._others[outside] = TriangularMemberships(self.centers, outside=outside)
        return other

    def __call__(self, z):
        """Weights ``h(z)``: shape ``(N,)`` for a scalar premise, ``(K, N)`` for ``K`` premises."""
        z_arr = np.asarray(z, dtype=float)
        scalar = z_arr.ndim == 0
        z1 = np.atleast_1d(z_arr)
        lo, hi = self.range
        if not np.all(np.isfinite(z1)):
            raise ValueError(f"premise z must be finite, got {z!r}")
        if self.outside == "refuse" and (np.any(z1 < lo) or np.any(z1 > hi)):
            bad = z1[(z1 < lo) | (z1 > hi)][0]
            raise ValueError(
                f"premise z = {bad:g} lies outside the rule range [{lo:g}, {hi:g}] "
                "(outside='refuse'; use outside='saturate' to hold the end rules)"
            )
        c = self.centers
        w = np.zeros((z1.size, c.size))
        if c.size == 1:
            w[:] = 1.0
        else:
            centers = c.tolist()
            for row, zz in enumerate(z1.tolist()):
                k, frac = segment(centers, zz)
                w[row, k] = 1.0 - frac
                w[row, k + 1] += frac
        return w[0] if scalar else w

    def active_pairs(self) -> tuple[tuple[int, int], ...]:
        """All pairs ``(i, j)`` with ``h_i h_j != 0`` somewhere (:func:`neighbour_pairs`)."""
        return neighbour_pairs(self.n_rules)

    def __repr__(self) -> str:
        return f"TriangularMemberships(centers={self.centers.tolist()}, outside={self.outside!r})"
