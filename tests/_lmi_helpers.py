"""Test helper for the LMI tests: a small random TS family, not the paper's."""

from __future__ import annotations

import numpy as np


def random_family(seed=0, N=4, n=3, m=2, q=2, spread=0.05):
    """A TS family whose submodels differ by ``spread`` (relative) from a common one: ``(A, B, C)``."""
    rng = np.random.default_rng(seed)
    A0, B0 = rng.normal(size=(n, n)), rng.normal(size=(n, m))
    A = np.array([A0 + spread * rng.normal(size=(n, n)) for _ in range(N)])
    B = np.array([B0 + spread * rng.normal(size=(n, m)) for _ in range(N)])
    C = np.tile(np.eye(q, n), (N, 1, 1))
    return A, B, C
