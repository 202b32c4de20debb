"""Tests of wtmrc.design.limits: every solve has an iteration and a time limit, and says which stopped it.

The problems are tiny SDPs and the small random TS family of test_lmi.py (a second or two each);
``wtmrc design --solver SCS`` as a command is tested in test_design.py.
"""

import math
import time

import numpy as np
import pytest

from wtmrc.design import (
    DRegion,
    LMI_SOLVERS,
    SOLVER_SETTINGS,
    TIME_LIMIT,
    SolveBudget,
    SynthesisOptions,
    analyse,
    check_lmi_solver,
    minimal_gamma,
    synthesize,
    verify,
)
from wtmrc.design._lmi_tools import solve
from wtmrc.design.mrc import augment, first_order_reference
from wtmrc.exceptions import SynthesisError

from _lmi_helpers import random_family

REGION = DRegion(0.2, 5.0, 1.0)


@pytest.fixture(scope="module")
def aug():
    return augment(random_family(), first_order_reference(2.0, 0.5))


def _sdp(n=40, seed=1):
    """A small semidefinite problem (nearest correlation-like matrix) that SCS needs many iterations for."""
    import cvxpy as cp

    rng = np.random.default_rng(seed)
    G = rng.normal(size=(n, n))
    S = G + G.T
    X = cp.Variable((n, n), symmetric=True)
    return cp.Problem(cp.Minimize(cp.sum(cp.abs(X - S)) + cp.trace(X)), [X >> 0, cp.diag(X) <= 1.0])


def _expired():
    return SolveBudget(time_limit=10.0, deadline=time.monotonic() - 1.0)


# ----------------------------------------------------------------- the fixed settings
def test_clarabel_settings_are_its_own_defaults_so_its_results_do_not_change():
    import clarabel

    defaults = clarabel.DefaultSettings()
    assert SOLVER_SETTINGS["CLARABEL"] == {"max_iter": defaults.max_iter}
    assert math.isinf(defaults.time_limit)          # the time limit is the only setting added


def test_every_lmi_solver_has_an_iteration_limit():
    assert set(SOLVER_SETTINGS) == set(LMI_SOLVERS)
    for solver, settings in SOLVER_SETTINGS.items():
        flat = {**settings, **settings.get("mosek_params", {})}
        assert any(k in flat for k in ("max_iter", "max_iters", "MSK_IPAR_INTPNT_MAX_ITERATIONS", "BarIterLimit",
                                       "maxIteration")), solver


def test_settings_take_the_smaller_time_limit_and_the_callers_options():
    budget = SolveBudget(time_limit=30.0)
    settings, limit, by_deadline = budget.settings("SCS")
    assert settings == {"max_iters": 5000, "time_limit_secs": 30.0} and limit == 30.0 and not by_deadline
    settings, limit, _ = budget.settings("SCS", {"max_iters": 10, "time_limit_secs": 5.0})
    assert settings == {"max_iters": 10, "time_limit_secs": 5.0} and limit == 5.0
    settings, _, _ = budget.settings("MOSEK", {"mosek_params": {"MSK_IPAR_NUM_THREADS": 2}})
    assert settings["mosek_params"] == {"MSK_IPAR_INTPNT_MAX_ITERATIONS": 400, "MSK_IPAR_NUM_THREADS": 2,
                                        "MSK_DPAR_OPTIMIZER_MAX_TIME": 30.0}
    assert SOLVER_SETTINGS["MOSEK"]["mosek_params"]["MSK_IPAR_NUM_THREADS"] == 1     # not changed in place
    settings, _, _ = budget.settings("CVXOPT")
    assert settings == {"max_iters": 100}                                           # CVXOPT takes no time limit
    soon = SolveBudget.within(8.0)
    settings, limit, by_deadline = soon.settings("CLARABEL")
    assert 7.0 < limit <= 8.0 and settings["time_limit"] == limit and by_deadline


def test_a_budget_refuses_bad_values():
    with pytest.raises(ValueError, match=r"time_limit must be > 0, got 0"):
        SolveBudget(time_limit=0)
    with pytest.raises(ValueError, match=r"deadline must be a finite number, got nan"):
        SolveBudget(deadline=math.nan)
    with pytest.raises(TypeError, match=r"progress must be callable, got str"):
        SolveBudget(progress="stderr")
    with pytest.raises(ValueError, match=r"seconds must be > 0, got -5"):
        SolveBudget.within(-5)
    with pytest.raises(TypeError, match=r"budget must be a SolveBudget, got float"):
        SynthesisOptions(budget=50.0)


def test_only_installed_lmi_solvers_are_accepted(monkeypatch):
    import cvxpy as cp

    from wtmrc.design import limits

    assert check_lmi_solver("scs") == "SCS"
    found = {s for s in LMI_SOLVERS if check_installed(s)}
    assert found == {s for s in LMI_SOLVERS if s in cp.installed_solvers()}     # what cvxpy finds
    with pytest.raises(ValueError, match=r"--solver must be one of CLARABEL, SCS, MOSEK, .* got 'OSQP'"):
        check_lmi_solver("OSQP", "--solver")                # installed, but no semidefinite cone
    with pytest.raises(TypeError, match=r"solver must be a solver name \(str\), got 3"):
        check_lmi_solver(3)
    monkeypatch.setitem(limits.SOLVER_MODULES, "SCS", "wtmrc_no_such_module")
    with pytest.raises(ValueError, match=r"solver SCS is not installed \(no Python module 'wtmrc_no_such_module'\); "
                                         r"installed LMI solvers: CLARABEL$"):
        check_lmi_solver("SCS")


def check_installed(solver):
    try:
        check_lmi_solver(solver)
    except ValueError:
        return False
    return True


# ----------------------------------------------------------------- one solve
def test_scs_stops_at_its_iteration_limit_and_says_so():
    out = solve(_sdp(), "SCS", SolveBudget(), "test", max_iters=3)
    assert out.status == "optimal_inaccurate" and out.stopped_at == "iterations" and out.iterations == 3
    assert "SCS stopped at its iteration limit, 3 iterations" in out.explain()


@pytest.mark.parametrize("solver", ["SCS", "CLARABEL"])
def test_a_time_limited_solve_is_never_a_result(solver):
    prob = _sdp(n=60)
    out = solve(prob, solver, SolveBudget(time_limit=1e-4), "test")
    assert out.status == TIME_LIMIT and out.stopped_at == "time"
    assert f"{solver} stopped at its time limit of 0.0001 s per solve" in out.explain()


def test_no_solve_starts_after_the_deadline():
    lines = []
    prob = _sdp(n=5)
    budget = SolveBudget(time_limit=10.0, deadline=time.monotonic() - 1.0, progress=lines.append, label="a design")
    out = solve(prob, "CLARABEL", budget, "the stage")
    assert out.status == TIME_LIMIT and out.stopped_at == "deadline" and prob.status is None
    assert lines == ["a design: the stage: not started, the time allowed is used up"]
    assert "used up before this one" in out.explain()


def test_each_solve_says_what_it_solves_with_which_limits(aug):
    lines = []
    g = synthesize(aug, REGION, gamma=2.0, formulation="block-diagonal",
                   budget=SolveBudget(time_limit=60.0, progress=lines.append, label="small"))
    assert g.status == "optimal"
    assert lines == ["small: LMI synthesis (CLARABEL, at most 200 iterations, time limit 60 s)"]


# ----------------------------------------------------------------- through a synthesis
def test_a_budget_does_not_change_clarabels_gains(aug):
    free = synthesize(aug, REGION, gamma=2.0)
    bounded = synthesize(aug, REGION, gamma=2.0, budget=SolveBudget.within(30.0))
    assert np.array_equal(free.K, bounded.K) and np.array_equal(free.X_c, bounded.X_c)


def test_a_synthesis_stopped_at_the_iteration_limit_is_an_error_without_a_culprit_search(aug):
    lines = []
    with pytest.raises(SynthesisError, match=r"solver status 'optimal_inaccurate' \(SCS stopped at its "
                                             r"iteration limit, 2 iterations\); no culprit search") as err:
        synthesize(aug, REGION, gamma=2.0, solver="SCS", solver_options={"max_iters": 2},
                   budget=SolveBudget(progress=lines.append))
    assert err.value.status == "optimal_inaccurate" and err.value.culprit is None
    assert len(lines) == 1                   # the synthesis alone: no re-solve per constraint family


def test_a_synthesis_after_the_deadline_is_a_time_limit_error(aug):
    with pytest.raises(SynthesisError, match=r"solver status 'time_limit' \(the time allowed for the solves "
                                             r"was used up before this one\)") as err:
        synthesize(aug, REGION, gamma=2.0, budget=_expired())
    assert err.value.status == TIME_LIMIT


def test_a_gamma_bisection_cut_short_raises_instead_of_guessing(aug):
    with pytest.raises(SynthesisError, match=r"gamma bisection was cut short at gamma = 1000: solver status "
                                             r"'time_limit'"):
        minimal_gamma(aug, REGION, budget=_expired())


def test_an_analysis_stopped_by_the_deadline_reports_the_status(aug):
    g = synthesize(aug, REGION, formulation="block-diagonal")
    res = analyse(aug, g.K, REGION, budget=_expired())
    assert not res.feasible and res.status == TIME_LIMIT and res.X_c is None
    assert analyse(aug, g.K, REGION, budget=SolveBudget(time_limit=60.0)).feasible


def test_scs_iteration_limit_leaves_room_for_the_block_diagonal_design():
    """SCS's 5000 iterations: the block-diagonal rotor-speed design needs about 2000 and verifies."""
    from wtmrc.design.designs import rotor_speed_design

    d = rotor_speed_design(formulation="block-diagonal", solver="SCS", budget=SolveBudget(time_limit=120.0))
    assert d.gains.status == "optimal" and d.verification.passed and verify(d.aug, d.gains).passed


def test_an_infeasible_inaccurate_verdict_at_the_iteration_limit_still_names_the_culprit():
    # The paper's LMIs as printed, on its rotor-speed design: Clarabel ends them "infeasible_inaccurate"
    # at its 200 iterations, every run; that is a refusal, and the re-solves name the decay bound.
    from wtmrc.design.specs import ROTOR_SPEED_SPEC
    from wtmrc.study.formulations import formulation_study

    [row] = formulation_study(specs=[ROTOR_SPEED_SPEC], formulations=("as-printed",), rtol=2e-2)
    assert row["status"] in ("infeasible", "infeasible_inaccurate") and not row["paper_holds"]
    assert row["culprit"] is not None and "alpha_min" in row["culprit"]
