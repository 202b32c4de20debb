"""Tests of wtmrc.design: D-region, synthesis, verification, analysis, error paths.

All problems here are small random TS families (seeded), so the file runs in
a few seconds; the paper's designs are tested in test_design.py.
"""

import dataclasses
import math

import numpy as np
import pytest

from wtmrc.exceptions import SynthesisError
from wtmrc.design import (
    DRegion,
    Scaling,
    analyse,
    check_controllable,
    hinf_norm,
    minimal_gamma,
    synthesize,
    verify,
)
from wtmrc.design.mrc import augment, first_order_reference
from wtmrc.plant.memberships import neighbour_pairs

from _lmi_helpers import random_family

BD = "block-diagonal"

REGION = DRegion(0.2, 5.0, 1.0)



@pytest.fixture(scope="module")
def aug():
    return augment(random_family(), first_order_reference(2.0, 0.5))


@pytest.fixture(scope="module")
def gains(aug):
    return synthesize(aug, REGION, gamma=2.0, formulation=BD)


# ----------------------------------------------------------------- D-region
def test_region_matrices_are_chilali_gahinet_strip_and_cone():
    reg = DRegion(0.1, 1.0, 1.51)
    L, M = reg.strip()
    assert np.array_equal(L, np.diag([0.2, -2.0])) and np.array_equal(M, np.diag([1.0, -1.0]))
    L, M = reg.cone()
    s, c = math.sin(1.51), math.cos(1.51)
    assert np.array_equal(L, np.zeros((2, 2)))
    assert np.allclose(M, [[s, c], [-c, s]])
    assert reg.min_damping == pytest.approx(0.0608, abs=5e-5)      # "at least 6 % damping"
    assert reg.families == ("alpha_min", "alpha_max", "cone")


def test_region_membership_agrees_with_the_characteristic_function():
    reg = DRegion(0.1, 1.0, 1.51)
    rng = np.random.default_rng(2)
    z = rng.uniform(-1.5, 0.2, 400) + 1j * rng.uniform(-20, 20, 400)
    inside = reg.contains(z)
    char = reg.characteristic(z)
    from_lmi = np.all(np.array([v < 0 for v in char.values()]), axis=0)
    assert np.array_equal(inside, from_lmi)
    # damping of points inside the cone is at least cos(theta)
    zeta = -z.real / np.abs(z)
    assert np.all(zeta[inside] >= reg.min_damping)
    # boundary points are not inside: the reference pole -0.1 against alpha_min = 0.1
    assert not reg.contains([-0.1])[0]
    assert reg.contains([-0.5 + 0.1j])[0]
    assert not reg.contains([-0.05 + 1j])[0]      # damping 0.05 < 0.0608


@pytest.mark.parametrize("kwargs, message", [
    (dict(alpha_min=1.0, alpha_max=0.5, theta=1.0), r"alpha_min must be smaller than alpha_max, got alpha_min = 1"),
    (dict(alpha_min=1.0, alpha_max=1.0, theta=1.0), r"alpha_min must be smaller than alpha_max"),
    (dict(alpha_min=-0.1, alpha_max=1.0, theta=1.0), r"alpha_min must be >= 0, got -0.1"),
    (dict(alpha_min=0.1, alpha_max=-1.0, theta=1.0), r"alpha_max must be > 0, got -1.0"),
    (dict(alpha_min=0.1, alpha_max=1.0, theta=0.0), r"theta must lie in \(0, 1.5708\] rad, got 0.0"),
    (dict(alpha_min=0.1, alpha_max=1.0, theta=-1.0), r"theta must lie in \(0, 1.5708\] rad"),
    (dict(alpha_min=0.1, alpha_max=1.0, theta=2.0), r"theta must lie in \(0, 1.5708\] rad, got 2.0"),
    (dict(alpha_min=0.1, alpha_max=None, theta=1.0), r"alpha_max is missing"),
    (dict(alpha_min=float("nan"), alpha_max=1.0, theta=1.0), r"alpha_min must be a finite number"),
])
def test_region_validation(kwargs, message):
    with pytest.raises(ValueError, match=message):
        DRegion(**kwargs)


def test_region_without_upper_bound_or_cone():
    reg = DRegion(0.5)
    assert reg.families == ("alpha_min",)
    assert set(reg.lmi_matrices()) == {"alpha_min"}
    assert reg.contains([-1e6 + 1e6j])[0]


# ----------------------------------------------------------------- helpers
def test_neighbour_pairs():
    assert neighbour_pairs(3) == ((0, 0), (0, 1), (1, 0), (1, 1), (1, 2), (2, 1), (2, 2))


def test_hinf_norm_of_known_systems():
    assert hinf_norm([[-1.0]], [[1.0]], [[1.0]]) == pytest.approx(1.0, rel=1e-6)
    # lightly damped second-order system: peak 1 / (2 zeta sqrt(1 - zeta^2))
    wn, zeta = 2.0, 0.05
    A = [[0, 1], [-wn**2, -2 * zeta * wn]]
    peak = 1 / (2 * zeta * math.sqrt(1 - zeta**2))
    assert hinf_norm(A, [[0], [wn**2]], [[1, 0]]) == pytest.approx(peak, rel=1e-5)
    assert hinf_norm([[1.0]], [[1.0]], [[1.0]]) == math.inf


def test_controllability_check_names_the_submodel():
    A = np.array([[[-1.0, 0.0], [0.0, -2.0]]])
    B = np.array([[[1.0], [0.0]]])
    with pytest.raises(ValueError, match=r"submodel 0 \(r\): .* not controllable, mode -2"):
        check_controllable(A, B, names=["r"])


# ----------------------------------------------------------------- synthesis
def test_synthesis_passes_its_verification(aug, gains):
    ver = verify(aug, gains)
    assert ver.passed, ver.summary()
    fams = {r.family for r in ver.lmi_rows}
    assert fams == {"X_c > 0", "X > 0", "alpha_min", "alpha_max", "cone", "hinf"}
    assert len(ver.eigen_rows) == len(neighbour_pairs(4))
    assert all(r.margin > 0 for r in ver.lmi_rows)
    assert gains.status == "optimal" and gains.gamma == 2.0
    # the reference poles are reported, not counted
    assert np.allclose(np.sort(ver.reference_poles.real), [-2.0, -0.5])
    # every eigenvalue of every active pair lies in the region
    for row in ver.eigen_rows:
        assert REGION.contains(row.eigenvalues).all()
    assert gains.K.shape == (4, 2, 7)
    assert gains.gain([0.25, 0.75, 0, 0]) == pytest.approx(0.25 * gains.K[0] + 0.75 * gains.K[1])
    assert [row["passed"] for row in ver.table()] == [True] * len(ver.table())


def test_x_is_block_diagonal_and_k_is_m_x_inverse(aug, gains):
    idx_c, idx_r = aug.controllable_index, aug.reference_index
    assert np.array_equal(gains.X[np.ix_(idx_c, idx_r)], np.zeros((5, 2)))
    assert np.allclose(gains.X[np.ix_(idx_c, idx_c)], gains.X_c)
    Ks = gains.scaling.gain_to_scaled(gains.K)
    for j in range(4):
        assert np.allclose(Ks[j] @ gains.X, gains.M[j], atol=1e-9)


def test_region_only_synthesis_normalises_x_and_leaves_k_xr_zero(aug):
    g = synthesize(aug, REGION, formulation=BD)
    assert g.gamma is None and "hinf" not in g.families
    assert np.linalg.eigvalsh(g.X_c).min() >= 1 - 1e-7       # X_c >= I
    assert np.array_equal(g.K[:, :, aug.reference_index], np.zeros((4, 2, 2)))
    assert verify(aug, g).passed


def test_block_diagonal_x_cannot_beat_the_reference_models_gain(aug):
    """With X = blkdiag(X_c, X_r) the reference block of the H-inf LMI is the
    bounded-real LMI of the reference model alone: gamma > ||G_r||_inf = 1."""
    g = synthesize(aug, REGION, minimise_gamma=True, formulation=BD)
    assert g.minimised and 1.0 < g.gamma < 1.01
    assert verify(aug, g).passed
    with pytest.raises(SynthesisError) as err:
        synthesize(aug, REGION, gamma=0.9, formulation=BD)
    assert err.value.status == "infeasible" and err.value.culprit == "hinf"
    # in the coordinates x - Pi x_r the bound goes away, and the gains still verify
    g2 = synthesize(aug, REGION, minimise_gamma=True, reference_map="output", formulation=BD)
    assert g2.gamma < 0.9 and verify(aug, g2).passed
    assert not np.allclose(g2.X[np.ix_(aug.plant_index, aug.reference_index)], 0)


def test_the_lmi_bound_dominates_every_frozen_hinf_norm(aug, gains):
    sc = gains.scaling.scale(aug)
    for (i, j) in gains.active_pairs:
        Acl = sc["A"][i] - sc["B"][i] @ gains.scaling.gain_to_scaled(gains.K)[j]
        assert hinf_norm(Acl, sc["E"][i], sc["C"][i], sc["F"][i]) <= gains.gamma


def test_bisection_finds_the_smallest_verified_gamma(aug):
    gamma, g = minimal_gamma(aug, REGION, rtol=1e-2, formulation=BD)
    assert 1.0 < gamma < 1.02
    assert verify(aug, g).passed and g.gamma == gamma


def test_scaling_changes_the_units_not_the_closed_loop(aug):
    sc = Scaling(state=[10.0, 0.1, 2.0, 1.0, 3.0, 5.0, 0.5], input=[2.0, 0.25],
                 disturbance=[1.0, 3.0], error=[5.0, 0.5])
    g = synthesize(aug, REGION, scaling=sc)
    assert verify(aug, g).passed
    Ks = sc.gain_to_scaled(g.K)
    assert np.allclose(sc.gain_to_si(Ks), g.K)
    # K = T_u K_s T_x^-1
    assert np.allclose(g.K[0], np.diag(sc.input) @ Ks[0] @ np.diag(1 / sc.state))
    # eigenvalues in SI equal those of the scaled closed loop
    scaled = sc.scale(aug)
    ev_si = np.sort_complex(np.linalg.eigvals(aug.A_bar[1] - aug.B_bar[1] @ g.K[2]))
    ev_s = np.sort_complex(np.linalg.eigvals(scaled["A"][1] - scaled["B"][1] @ Ks[2]))
    assert np.allclose(ev_si, ev_s)
    with pytest.raises(ValueError, match=r"scaling.state has length 2, the augmented model needs 7"):
        synthesize(aug, REGION, scaling=Scaling([1.0, 1.0], [1.0, 1.0], [1.0, 1.0], [1.0, 1.0]))
    with pytest.raises(ValueError, match=r"scaling.input must be > 0 everywhere"):
        Scaling([1.0], [0.0], [1.0], [1.0])


def test_scs_fallback_returns_only_verified_gains(aug):
    try:
        g = synthesize(aug, REGION, gamma=2.0, solver="SCS")
    except SynthesisError as err:          # allowed: SCS may be inaccurate, never silently wrong
        assert err.status != "optimal"
    else:
        assert g.solver == "SCS" and verify(aug, g).passed


# ----------------------------------------------------------------- verifier must fail
def test_verifier_fails_when_a_pole_leaves_the_cone(aug, gains):
    # a gain that leaves damping below cos(theta): destroy damping of pair (0, 0)
    sc = gains.scaling.scale(aug)
    bad = np.array(gains.K)
    idx_c = aug.controllable_index
    # replace K_c,0 by a pole-placement gain with poles at -1 +/- 10j (damping 0.1 < cos(1.0))
    import control

    Ac, Bc = sc["A"][0][np.ix_(idx_c, idx_c)], sc["B"][0][idx_c]
    Kc = control.place(Ac, Bc, [-1 + 10j, -1 - 10j, -1.5, -2.0, -2.5])
    bad[0][:, idx_c] = Kc
    ver = verify(aug, dataclasses.replace(gains, K=bad))
    assert not ver.passed
    failing = ver.failures()
    assert any(getattr(r, "family", None) == "cone" for r in failing)
    assert any(getattr(r, "i", None) == 0 and r.worst_slack["cone"] < 0
               for r in ver.eigen_rows if not r.passed)
    table = {row["check"]: row for row in ver.table()}
    assert not table["eigenvalues cone"]["passed"]


def test_verifier_fails_when_x_is_not_positive_definite(aug, gains):
    ver = verify(aug, dataclasses.replace(gains, X_c=-gains.X_c))
    assert not ver.passed
    row = [r for r in ver.lmi_rows if r.family == "X_c > 0"][0]
    assert not row.passed and row.extreme > 0 and row.margin < 0


def test_verifier_fails_for_too_small_a_gamma(aug, gains):
    ver = verify(aug, gains, gamma=0.5)
    assert not ver.passed
    assert all(not r.passed for r in ver.lmi_rows if r.family == "hinf")


def test_verifier_tolerance_demands_a_margin(aug, gains):
    worst = min(r.margin for r in verify(aug, gains).lmi_rows)
    assert verify(aug, gains, tol=0.5 * worst).passed
    assert not verify(aug, gains, tol=2 * worst).passed


# ----------------------------------------------------------------- analysis
def test_analysis_certifies_synthesised_gains_and_refuses_bad_ones(aug, gains):
    res = analyse(aug, gains.K, REGION, scaling=gains.scaling)
    assert res.feasible and res.status == "optimal" and res.verification.passed
    res_sym = analyse(aug, gains.K, REGION, relaxation="symmetric")
    assert res_sym.feasible
    unstable = np.zeros_like(gains.K)          # open loop: the integrators sit at 0
    res = analyse(aug, unstable, REGION)
    assert not res.feasible and res.X_c is None
    with pytest.raises(ValueError, match=r"relaxation must be 'pairs' or 'symmetric'"):
        analyse(aug, gains.K, REGION, relaxation="tanaka")
    with pytest.raises(ValueError, match=r"families must be among"):
        analyse(aug, gains.K, REGION, families=("hinf",))


# ----------------------------------------------------------------- errors
def test_infeasible_region_raises_synthesis_error_with_status_and_culprit(aug):
    # DRegion refuses alpha_min >= alpha_max; bypass that check to reach the LMIs
    contradictory = DRegion(0.2, 5.0, 1.0)
    object.__setattr__(contradictory, "alpha_min", 3.0)
    object.__setattr__(contradictory, "alpha_max", 1.0)
    with pytest.raises(SynthesisError) as err:
        synthesize(aug, contradictory)
    assert err.value.status in ("infeasible", "infeasible_inaccurate")
    assert set(err.value.culprit.split(",")) == {"alpha_min", "alpha_max"}
    assert isinstance(err.value, RuntimeError)


def test_bad_input_is_refused_before_solving(aug):
    with pytest.raises(ValueError, match=r"gamma must be > 0, got 0"):
        synthesize(aug, REGION, gamma=0)
    with pytest.raises(ValueError, match=r"gamma must be > 0, got -1"):
        synthesize(aug, REGION, gamma=-1)
    with pytest.raises(ValueError, match=r"margin must be > 0"):
        synthesize(aug, REGION, margin=0.0)
    with pytest.raises(TypeError, match=r"region must be a DRegion"):
        synthesize(aug, (0.1, 1.0, 1.0))
    with pytest.raises(TypeError, match=r"aug must be an AugmentedTS"):
        synthesize(random_family(), REGION)
    with pytest.raises(ValueError, match=r"solver must be one of CLARABEL, SCS, .* got 'NOSUCH'"):
        synthesize(aug, REGION, solver="NOSUCH")
    with pytest.raises(ValueError, match=r"solver must be one of .*\(solvers of LMI problems\), got 'SCIPY'"):
        synthesize(aug, REGION, solver="SCIPY")           # installed, but no semidefinite cone
    with pytest.raises(ValueError, match=r"active pair \(0, 9\) is out of range for 4 rules"):
        synthesize(aug, REGION, active_pairs=[(0, 0), (0, 9)])
    with pytest.raises(ValueError, match=r"\(1, 1\) is missing"):
        synthesize(aug, REGION, active_pairs=[(0, 0)])
    with pytest.raises(ValueError, match=r"reference_map must be None, 'output'"):
        synthesize(aug, REGION, reference_map="nope", formulation=BD)
    with pytest.raises(ValueError, match=r"reference_map must have shape \(3, 2\)"):
        synthesize(aug, REGION, reference_map=np.ones((2, 2)), formulation=BD)


def test_uncontrollable_plant_plus_integrator_is_refused_before_solving():
    A, B, C = random_family(N=2)
    B = B.copy()
    B[1] = 0.0                                             # rule 1 has no input at all
    aug = augment((A, B, C), first_order_reference(2.0, 0.5), rules=[12.0, 14.0])
    with pytest.raises(ValueError, match=r"submodel 1 \(rule 14\): .* not controllable"):
        synthesize(aug, REGION)
    # a plant with a zero at s = 0 makes the integrator uncontrollable
    A = np.array([[[-1.0]]])
    B = np.array([[[1.0]]])
    C = np.array([[[0.0]]])
    aug = augment((A, B, C), first_order_reference(1.0))
    with pytest.raises(ValueError, match=r"not controllable, mode 0"):
        synthesize(aug, REGION)


# ----------------------------------------------------------------- formulations
def test_tracking_error_gamma_has_no_floor_of_one(aug):
    """One X on [e, x_I]: the H-inf LMI sees the tracking error, gamma can go below 1."""
    gamma, g = minimal_gamma(aug, REGION, rtol=1e-2, formulation="tracking-error")
    assert gamma < 0.9 and g.formulation == "tracking-error"
    ver = verify(aug, g)
    assert ver.passed and ver.worst_margins()["hinf"] > 0
    assert g.X.shape == g.X_c.shape == (5, 5)            # one Lyapunov matrix for every LMI
    # the frozen tracking-error systems' true H-inf norms are below the bound
    from wtmrc.design.mrc import error_system, tracking_solution

    es = error_system(aug, tracking_solution(aug))
    for (i, j) in g.active_pairs:
        Kc = g.K[j][:, aug.controllable_index]
        assert hinf_norm(es["A"][i] - es["B"][i] @ Kc, es["E"][i], es["C"][i], es["F"][i]) <= gamma


def test_as_printed_is_infeasible_when_a_reference_pole_is_outside_the_region(aug):
    """u cannot move the reference poles (-0.5, -2): with alpha_min = 2.2 the whole-state LMIs fail."""
    with pytest.raises(SynthesisError, match=r"solver status") as err:
        synthesize(aug, DRegion(2.2, 5.0, 1.0), gamma=2.0, formulation="as-printed")
    assert err.value.status in ("infeasible", "infeasible_inaccurate", "solver_error")
    assert err.value.culprit is not None and "alpha_min" in err.value.culprit


def test_unknown_formulation_is_refused(aug):
    with pytest.raises(ValueError, match=r"formulation must be one of tracking-error, block-diagonal, as-printed"):
        synthesize(aug, REGION, gamma=2.0, formulation="diagonal")
    with pytest.raises(ValueError, match=r"reference_map applies to the block-diagonal formulation only"):
        synthesize(aug, REGION, gamma=2.0, reference_map="output")


def test_input_bound_picks_smaller_gains_and_fixed_rows_hold(aug):
    free = synthesize(aug, REGION, gamma=2.0)
    least = synthesize(aug, REGION, gamma=2.0, input_ball=0.1)
    assert verify(aug, least).passed
    idx = aug.controllable_index
    assert np.abs(least.K[:, :, idx]).max() < np.abs(free.K[:, :, idx]).max()
    # fix the first input's feedback to the free design's and synthesise the second row only
    fixed = {0: free.K[:, 0, :][:, idx]}
    g = synthesize(aug, REGION, gamma=2.0, fixed_feedback=fixed, input_ball=0.1, input_weights=(0.0, 1.0))
    assert verify(aug, g).passed
    assert np.allclose(g.K[:, 0, :][:, idx], fixed[0], rtol=1e-6, atol=1e-8)
    with pytest.raises(ValueError, match=r"fixed_feedback\[0\] must be a finite \(4, 5\) array"):
        synthesize(aug, REGION, gamma=2.0, fixed_feedback={0: np.ones((4, 3))})
    with pytest.raises(ValueError, match=r"input_weights must be >= 0 and not all 0"):
        synthesize(aug, REGION, gamma=2.0, input_ball=0.1, input_weights=(0.0, 0.0))


def test_synthesis_options_are_checked_when_made(aug):
    from wtmrc.design.synthesis import SynthesisOptions

    with pytest.raises(ValueError, match=r"margin must be > 0"):
        SynthesisOptions(margin=0.0)
    with pytest.raises(ValueError, match=r"formulation must be one of .*; got 'diagonal'"):
        SynthesisOptions(formulation="diagonal")
    with pytest.raises(TypeError, match=r"solver must be a solver name"):
        SynthesisOptions(solver=3)
    with pytest.raises(TypeError, match=r"check must be a bool"):
        SynthesisOptions(check="yes")
    with pytest.raises(TypeError, match=r"unknown synthesis option\(s\) tolerance"):
        synthesize(aug, REGION, gamma=2.0, tolerance=1e-3)
    with pytest.raises(TypeError, match=r"options must be a SynthesisOptions"):
        synthesize(aug, REGION, gamma=2.0, options={"solver": "SCS"})
    # an options object and keywords give the same problem as the keywords alone
    opts = SynthesisOptions(formulation=BD)
    a = synthesize(aug, REGION, gamma=2.0, options=opts)
    b = synthesize(aug, REGION, gamma=2.0, formulation=BD)
    assert np.array_equal(a.K, b.K) and a.formulation == BD
