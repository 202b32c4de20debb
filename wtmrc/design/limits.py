"""Bounds on the LMI solves: every solve ends, and says why it ended.

Each solver the designs accept (:data:`LMI_SOLVERS`) is called with fixed
settings (:data:`SOLVER_SETTINGS`): an iteration limit, and one thread where
the solver would otherwise choose its number from the machine. The iteration
limit is the deterministic bound: a solve that reaches it ends the same way on
every run, however loaded the machine. A time limit is passed as well, where the solver takes one
(:data:`TIME_OPTIONS`): the per-solve limit of a :class:`SolveBudget`, or what
is left of its deadline, whichever is smaller. It is the safety net of a slow
or loaded machine; a solve it stops gets the status :data:`TIME_LIMIT` and
never yields gains.

A :class:`SolveBudget` travels with the synthesis options
(:class:`wtmrc.design.SynthesisOptions`, ``budget=``) to every solve of a
design: the synthesis, the two stages of an input bound, the culprit search,
the gamma bisection and the analysis LMI of the combined controller. With a
deadline (``wtmrc design --time-limit``) the whole set of designs ends within
it: before each solve the time left is checked, and a solve is only started
with time left. CVXOPT and SDPA take no time limit: their solves are bounded by
their iteration limits alone (interior-point methods: at most a hundred
iterations), and the deadline by the check before each solve.

The statuses are cvxpy's (``"optimal"``, ``"optimal_inaccurate"``,
``"infeasible"``, ``"user_limit"``, ...) except :data:`TIME_LIMIT`;
:class:`SolveOutcome` also says whether the solver stopped at a limit.
Clarabel's settings are its own defaults written out (200 iterations), so its
results do not change. SCS's iteration limit is 5 000 instead of its default
100 000: the block-diagonal designs need 2 025 and 575 iterations (and pass the
verifier), while on the tracking-error torque design one SCS iteration takes 4
to 12 ms (two cores, idle to loaded) and 13 000 iterations still end inaccurate,
so that 100 000 would run for ten minutes or more per solve.
"""

from __future__ import annotations

import importlib.util
import math
import time
from dataclasses import dataclass, replace
from typing import Callable

from wtmrc._validation import check_finite, check_positive

__all__ = ["DEFAULT_TIME_LIMIT", "LMI_SOLVERS", "SOLVER_SETTINGS", "SolveBudget", "SolveOutcome", "TIME_LIMIT",
           "TIME_OPTIONS", "check_lmi_solver"]

#: Solvers of semidefinite (LMI) problems the designs accept, each with fixed settings below.
LMI_SOLVERS = ("CLARABEL", "SCS", "MOSEK", "CVXOPT", "COPT", "SDPA")

#: Fixed settings per solver (cvxpy's names for them): the iteration limit, one thread where the solver
#: would use more. Options a caller passes (``solver_options``) replace these.
SOLVER_SETTINGS = {
    "CLARABEL": {"max_iter": 200},                     # Clarabel's own default, written out
    "SCS": {"max_iters": 5000},                        # SCS's default is 100 000
    "MOSEK": {"mosek_params": {"MSK_IPAR_INTPNT_MAX_ITERATIONS": 400, "MSK_IPAR_NUM_THREADS": 1}},
    "CVXOPT": {"max_iters": 100},
    "COPT": {"BarIterLimit": 500, "Threads": 1},
    "SDPA": {"maxIteration": 100, "numThreads": 1},
}

#: Where each solver's iteration limit sits in :data:`SOLVER_SETTINGS` (MOSEK: in ``mosek_params``).
ITERATION_OPTIONS = {"CLARABEL": "max_iter", "SCS": "max_iters", "MOSEK": "MSK_IPAR_INTPNT_MAX_ITERATIONS",
                     "CVXOPT": "max_iters", "COPT": "BarIterLimit", "SDPA": "maxIteration"}

#: The time-limit option of each solver that has one, s (MOSEK: in ``mosek_params``); CVXOPT and SDPA have none.
TIME_OPTIONS = {"CLARABEL": "time_limit", "SCS": "time_limit_secs", "MOSEK": "MSK_DPAR_OPTIMIZER_MAX_TIME",
                "COPT": "TimeLimit"}

#: Per-solve time limit of a :class:`SolveBudget` made without one, s (the slowest design solve of the
#: package takes about 5 s with Clarabel).
DEFAULT_TIME_LIMIT = 120.0

#: Status of a solve stopped by its time limit or by the deadline (never a result, whatever the solver said).
TIME_LIMIT = "time_limit"

#: A solve is not started with less time than this left before the deadline, s.
MIN_SOLVE_SECONDS = 0.5


#: The Python module cvxpy imports for each solver: whether it is installed is whether it can be found
#: (without importing it or cvxpy, so that a design the cache holds costs neither).
SOLVER_MODULES = {"CLARABEL": "clarabel", "SCS": "scs", "MOSEK": "mosek", "CVXOPT": "cvxopt", "COPT": "coptpy",
                  "SDPA": "sdpap"}


def check_lmi_solver(solver, name: str = "solver") -> str:
    """``solver`` upper-cased, if it is one of :data:`LMI_SOLVERS` and installed (``SOLVER_MODULES``).

    Raises
    ------
    TypeError
        If ``solver`` is not a string.
    ValueError
        If it is not an LMI solver of :data:`LMI_SOLVERS` or not installed (the message lists the
        installed ones).
    """
    if not isinstance(solver, str):
        raise TypeError(f"{name} must be a solver name (str), got {solver!r}")
    upper = solver.upper()
    installed = [s for s in LMI_SOLVERS if importlib.util.find_spec(SOLVER_MODULES[s]) is not None]
    if upper not in LMI_SOLVERS:
        raise ValueError(f"{name} must be one of {', '.join(LMI_SOLVERS)} (solvers of LMI problems), got {solver!r}")
    if upper not in installed:
        raise ValueError(f"{name} {upper} is not installed (no Python module {SOLVER_MODULES[upper]!r}); "
                         f"installed LMI solvers: {', '.join(installed) or 'none'}")
    return upper


@dataclass(frozen=True, eq=False)
class SolveBudget:
    """How long the solves of a design may take, and whom to tell what is being solved.

    Attributes
    ----------
    time_limit : float
        Per-solve time limit, s, passed to the solver (:data:`TIME_OPTIONS`).
    deadline : float, optional
        A ``time.monotonic()`` instant by which every solve must have ended: each solve gets at most
        what is left, and none is started with less than ``MIN_SOLVE_SECONDS`` left (its status
        is then :data:`TIME_LIMIT`). ``None``: no deadline.
    progress : callable, optional
        Called with one line of text as each solve starts (what is solved, with which solver and
        limits); ``wtmrc design`` prints them on stderr.
    label : str
        What the lines name first (the design: "rotor-speed design", ...); see :meth:`labelled`.

    Raises
    ------
    ValueError
        For a time limit that is not a positive number, or a deadline that is not a finite number.
    TypeError
        For a ``progress`` that is not callable.
    """

    time_limit: float = DEFAULT_TIME_LIMIT
    deadline: float | None = None
    progress: Callable[[str], None] | None = None
    label: str = ""

    def __post_init__(self):
        object.__setattr__(self, "time_limit", check_positive("time_limit", self.time_limit))
        if self.deadline is not None:
            object.__setattr__(self, "deadline", check_finite("deadline", self.deadline))
        if self.progress is not None and not callable(self.progress):
            raise TypeError(f"progress must be callable, got {type(self.progress).__name__}")

    @classmethod
    def within(cls, seconds: float, *, progress=None, start: float | None = None) -> "SolveBudget":
        """A budget whose solves all end within ``seconds`` of ``start`` (default now, ``time.monotonic()``).

        Raises
        ------
        ValueError
            If ``seconds`` is not a positive number.
        """
        seconds = check_positive("seconds", seconds)
        start = time.monotonic() if start is None else start
        return cls(time_limit=seconds, deadline=start + seconds, progress=progress)

    def labelled(self, label: str) -> "SolveBudget":
        """The same budget, its progress lines naming ``label``."""
        return replace(self, label=label)

    def remaining(self) -> float:
        """Seconds left before the deadline (``inf`` without one)."""
        return math.inf if self.deadline is None else self.deadline - time.monotonic()

    def note(self, text: str) -> None:
        """Hand one progress line (prefixed with the label) to ``progress``, if there is one."""
        if self.progress is not None:
            self.progress(f"{self.label}: {text}" if self.label else text)

    def settings(self, solver: str, options=None) -> tuple[dict, float, bool]:
        """``(settings, time limit, limited by the deadline)`` of a solve with ``solver`` starting now.

        ``settings``: :data:`SOLVER_SETTINGS` with ``options`` over them and the time limit (the
        smaller of :attr:`time_limit`, what is left of the deadline and a time limit in ``options``).
        """
        settings = {k: (dict(v) if isinstance(v, dict) else v) for k, v in SOLVER_SETTINGS.get(solver, {}).items()}
        for key, value in dict(options or {}).items():
            if key == "mosek_params" and isinstance(value, dict):
                settings.setdefault("mosek_params", {}).update(value)
            else:
                settings[key] = value
        left = self.remaining()
        limit = min(self.time_limit, left)
        option = TIME_OPTIONS.get(solver)
        if option is not None:
            where = settings.setdefault("mosek_params", {}) if solver == "MOSEK" else settings
            given = where.get(option)
            if given is not None and 0 < float(given) < limit:
                limit = float(given)
            where[option] = float(limit)
        return settings, limit, left <= self.time_limit and limit == left


@dataclass(frozen=True, eq=False)
class SolveOutcome:
    """How a solve ended.

    Attributes
    ----------
    status : str
        cvxpy's status, or :data:`TIME_LIMIT` if a time limit or the deadline stopped the solve (or
        left no time to start it).
    solver : str
    stopped_at : {None, "iterations", "time", "deadline"}
        The limit the solver stopped at: its iteration limit, its per-solve time limit, or the time
        left before the deadline (``None``: it stopped at a verdict).
    limit : float or None
        That limit (iterations, or s).
    iterations : int or None
        Iterations the solver reported.
    seconds : float
        Wall time of the solve (cvxpy's compilation included), s.
    """

    status: str
    solver: str
    stopped_at: str | None = None
    limit: float | None = None
    iterations: int | None = None
    seconds: float = 0.0

    def explain(self) -> str:
        """The status and, if the solver stopped at a limit, which (for messages)."""
        text = f"solver status {self.status!r}"
        if self.stopped_at == "iterations":
            return text + f" ({self.solver} stopped at its iteration limit, {self.limit:.0f} iterations)"
        if self.stopped_at == "time":
            return text + f" ({self.solver} stopped at its time limit of {self.limit:.3g} s per solve)"
        if self.stopped_at == "deadline":
            if not self.limit:
                return text + " (the time allowed for the solves was used up before this one)"
            return text + (f" ({self.solver} stopped at the deadline, after {self.limit:.3g} s: what was left "
                           "of the time allowed for the solves)")
        return text


def not_started(solver: str) -> SolveOutcome:
    """The outcome of a solve the deadline left no time for."""
    return SolveOutcome(TIME_LIMIT, solver, stopped_at="deadline", limit=0.0)


def outcome(problem, solver: str, status: str, settings: dict, time_limit: float, by_deadline: bool,
            seconds: float) -> SolveOutcome:
    """The :class:`SolveOutcome` of a finished ``problem.solve`` with ``settings`` (see :meth:`SolveBudget.settings`)."""
    stats = problem.solver_stats
    iterations = getattr(stats, "num_iters", None) if stats is not None else None
    solve_time = getattr(stats, "solve_time", None) if stats is not None else None
    if status in ("optimal", "infeasible", "unbounded"):           # a verdict
        return SolveOutcome(status, solver, iterations=iterations, seconds=seconds)
    option = ITERATION_OPTIONS.get(solver)
    where = settings.get("mosek_params", {}) if solver == "MOSEK" else settings
    max_iter = where.get(option)
    info = ""
    extra = getattr(stats, "extra_stats", None) if stats is not None else None
    if isinstance(extra, dict) and isinstance(extra.get("info"), dict):
        info = str(extra["info"].get("status", ""))          # SCS: "solved (inaccurate - reached max_iters)"
    timed = solver in TIME_OPTIONS and math.isfinite(time_limit)
    spent = solve_time if solve_time is not None else seconds
    if "time_limit" in info or (timed and not info and spent >= 0.98 * time_limit):
        return SolveOutcome(TIME_LIMIT, solver, stopped_at="deadline" if by_deadline else "time",
                            limit=time_limit, iterations=iterations, seconds=seconds)
    if "max_iters" in info or (max_iter is not None and iterations is not None and iterations >= max_iter):
        return SolveOutcome(status, solver, stopped_at="iterations", limit=max_iter, iterations=iterations,
                            seconds=seconds)
    return SolveOutcome(status, solver, iterations=iterations, seconds=seconds)
