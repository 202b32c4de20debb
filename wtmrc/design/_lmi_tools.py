"""Pieces the LMI modules share (:mod:`wtmrc.design`, :mod:`wtmrc.design`).

The formulation names, the active pairs of rules, the basis of a symmetric
matrix variable, and a bounded solve that reports the solver's trouble (and the
limit it stopped at) as a :class:`~wtmrc.design.SolveOutcome`.
"""

from __future__ import annotations

import math
import time

import numpy as np

from wtmrc.design.limits import (
    ITERATION_OPTIONS,
    MIN_SOLVE_SECONDS,
    TIME_OPTIONS,
    SolveBudget,
    SolveOutcome,
    not_started,
    outcome,
)
from wtmrc.plant.memberships import neighbour_pairs

#: Synthesis formulations (see :mod:`wtmrc.design` and the chapter *Constraint LMI optimisation*).
FORMULATIONS = ("tracking-error", "block-diagonal", "as-printed")


def check_pairs(active_pairs, n_rules: int) -> tuple[tuple[int, int], ...]:
    """The active pairs ``(i, j)``: ``None`` for neighbouring rules, ``"all"``, or a checked list."""
    if active_pairs is None:
        return neighbour_pairs(n_rules)
    if isinstance(active_pairs, str):
        if active_pairs != "all":
            raise ValueError(f"active_pairs must be a list of (i, j) or 'all', got {active_pairs!r}")
        return tuple((i, j) for i in range(n_rules) for j in range(n_rules))
    pairs = []
    for pair in active_pairs:
        try:
            i, j = (int(v) for v in pair)
        except (TypeError, ValueError):
            raise ValueError(f"active_pairs entries must be (i, j) integer pairs, got {pair!r}") from None
        if not (0 <= i < n_rules and 0 <= j < n_rules):
            raise ValueError(f"active pair {(i, j)} is out of range for {n_rules} rules")
        pairs.append((i, j))
    if not pairs:
        raise ValueError("active_pairs is empty")
    for i in range(n_rules):
        if (i, i) not in pairs:
            raise ValueError(f"active_pairs must contain every (i, i); ({i}, {i}) is missing")
    return tuple(sorted(set(pairs)))


def solve(problem, solver: str, budget: SolveBudget | None = None, stage: str = "LMI problem",
          **options) -> SolveOutcome:
    """Solve a cvxpy problem within ``budget`` and say how it ended (never raises on solver trouble).

    The solver gets its fixed settings and a time limit (:meth:`wtmrc.design.SolveBudget.settings`;
    ``options`` replace the fixed settings); with a deadline and too little time left, nothing is
    solved and the status is :data:`wtmrc.design.TIME_LIMIT`. ``stage`` names the solve in the
    budget's progress line. cvxpy's "Solution may be inaccurate" warning is silenced here because
    the status it warns about (``*_inaccurate``) is returned and treated as "no result" by every caller.
    """
    import warnings

    import cvxpy as cp

    budget = SolveBudget() if budget is None else budget
    if budget.remaining() < MIN_SOLVE_SECONDS:
        budget.note(f"{stage}: not started, the time allowed is used up")
        return not_started(solver)
    settings, limit, by_deadline = budget.settings(solver, options)
    where = settings.get("mosek_params", {}) if solver == "MOSEK" else settings
    iters = where.get(ITERATION_OPTIONS.get(solver))
    bounds = [solver] + ([f"at most {iters} iterations"] if iters is not None else []) \
        + ([f"time limit {limit:.0f} s"] if solver in TIME_OPTIONS else [])
    budget.note(f"{stage} ({', '.join(bounds)})")
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Solution may be inaccurate", category=UserWarning)
        try:
            problem.solve(solver=solver, **settings)
        except cp.error.SolverError:
            # cvxpy keeps the statistics of the last solve that returned: nothing to read here
            return SolveOutcome("solver_error", solver, seconds=time.perf_counter() - t0)
    return outcome(problem, solver, str(problem.status), settings, limit, by_deadline, time.perf_counter() - t0)


def solver_seconds(problem) -> float:
    """The solver's own time of the last solve of ``problem``, s (``nan`` if it reports none)."""
    stats = problem.solver_stats
    return float(stats.solve_time) if (stats is not None and stats.solve_time is not None) else math.nan


def sym(F: np.ndarray) -> np.ndarray:
    """The symmetric part of ``F``."""
    return 0.5 * (F + F.T)


def svec_basis(n: int) -> np.ndarray:
    """``D`` with ``X.reshape(-1) = D @ x`` for a symmetric ``X`` parameterised by
    its upper-triangular entries ``x`` (row by row)."""
    rows, cols = np.triu_indices(n)
    D = np.zeros((n * n, rows.size))
    for k, (r, c) in enumerate(zip(rows, cols)):
        D[r * n + c, k] = 1.0
        D[c * n + r, k] = 1.0
    return D
