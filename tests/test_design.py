"""Tests of wtmrc.design: the paper's Table I designs, K_MT, the shipped controller, the CLI.

The two designs are solved once per module (fixture ``designs``, about 1.5 s).
"""

import importlib.util
import json
import math
import os
import re
import subprocess
import sys
import time

import numpy as np
import pytest

from wtmrc.design.controller import COMBINED_STATE_NAMES, MRCController
from wtmrc.design.designs import (
    combine,
    rotor_speed_design,
    torque_design,
    tracking_eigenvalue_spread,
)
from wtmrc.design.specs import ROTOR_SPEED_SPEC, TORQUE_SPEC, DesignSpec, table_one
from wtmrc.design import DRegion, limits
from wtmrc.study import registry


@pytest.fixture(scope="module")
def designs():
    """The first reproduction's designs: Table I as printed, block-diagonal X."""
    rotor = rotor_speed_design(formulation="block-diagonal")
    torque = torque_design(formulation="block-diagonal")
    return rotor, torque, combine(rotor, torque)


def test_table_one_is_generated_from_the_specs():
    rows = {r["parameter"]: r for r in table_one()}
    assert (rows["alpha_min"]["omega_r"], rows["alpha_min"]["torque"]) == (0.1, 0.2)
    assert (rows["alpha_max"]["omega_r"], rows["alpha_max"]["torque"]) == (1.0, 2.0)
    assert (rows["theta"]["omega_r"], rows["theta"]["torque"]) == (1.51, 1.51)
    assert (rows["gamma"]["omega_r"], rows["gamma"]["torque"]) == (3.0, 1.5)
    assert (rows["tau_T_g"]["omega_r"], rows["tau_T_g"]["torque"]) == (None, 0.3)
    assert (rows["tau_omega_r"]["omega_r"], rows["tau_omega_r"]["torque"]) == (10.0, 4.0)
    assert TORQUE_SPEC.tau_T_g_act == TORQUE_SPEC.tau_T_g     # the paper's choice
    assert ROTOR_SPEED_SPEC.inputs == ("beta",)
    assert TORQUE_SPEC.inputs == ("beta", "T_g_d")


def test_spec_validation():
    with pytest.raises(ValueError, match=r"tau_omega_r must be > 0"):
        DesignSpec(name="x", label="x", model="one_mass", inputs=("beta",), tau_omega_r=0.0,
                   tau_T_g=None, tau_T_g_act=None, alpha_min=0.1, alpha_max=1.0, theta=1.0, gamma=1.0)
    with pytest.raises(ValueError, match=r"alpha_min must be smaller than alpha_max"):
        DesignSpec(name="x", label="x", model="one_mass", inputs=("beta",), tau_omega_r=1.0,
                   tau_T_g=None, tau_T_g_act=None, alpha_min=2, alpha_max=1.0, theta=1.0, gamma=1.0)
    with pytest.raises(ValueError, match=r"model must be 'one_mass' or 'drive_train_actuator'"):
        DesignSpec(name="x", label="x", model="two_mass", inputs=("beta",), tau_omega_r=1.0,
                   tau_T_g=None, tau_T_g_act=None, alpha_min=0.1, alpha_max=1.0, theta=1.0, gamma=1.0)
    with pytest.raises(ValueError, match=r"gamma must be > 0"):
        DesignSpec(name="x", label="x", model="one_mass", inputs=("beta",), tau_omega_r=1.0,
                   tau_T_g=None, tau_T_g_act=None, alpha_min=0.1, alpha_max=1.0, theta=1.0, gamma=-1.0)


def test_both_paper_designs_hold_with_the_papers_gamma_and_verify(designs):
    rotor, torque, _ = designs
    for d, spec in ((rotor, ROTOR_SPEED_SPEC), (torque, TORQUE_SPEC)):
        assert d.verification.passed, d.verification.summary()
        assert d.gains.status == "optimal"
        assert d.gamma == spec.gamma                          # the paper's value, not changed
        assert d.gains.families == ("alpha_min", "alpha_max", "cone", "hinf")
        for row in d.verification.eigen_rows:
            assert spec.region.contains(row.eigenvalues).all()
        # every frozen pair's true H-inf norm is below the certified bound
        assert d.frozen_hinf_norms().max() < spec.gamma
    assert rotor.aug.state_names == ("omega_r", "omega_r_ref", "x_I_omega")
    assert torque.aug.state_names == COMBINED_STATE_NAMES
    assert rotor.K.shape == (14, 1, 3) and torque.K.shape == (14, 2, 8)


def test_reference_poles_sit_on_or_outside_the_region_as_the_brief_says(designs):
    rotor, torque, _ = designs
    assert rotor.aug.reference.poles == pytest.approx([-0.1])           # on alpha_min = 0.1
    assert not rotor.verification.reference_in_region.any()
    assert torque.aug.reference.poles == pytest.approx([-1 / 0.3, -0.25])
    assert torque.verification.reference_in_region.tolist() == [False, True]   # -3.33 < -alpha_max


def test_torque_design_damps_the_drive_train_mode(designs):
    _, torque, _ = designs
    open_loop = np.linalg.eigvals(torque.ts.A[0])
    dt_mode = open_loop[np.argmax(open_loop.imag)]
    assert dt_mode.real == pytest.approx(-0.71, abs=0.02) and dt_mode.imag == pytest.approx(13.9, abs=0.2)
    assert -dt_mode.real / abs(dt_mode) < math.cos(1.51)                # 5 % < 6.08 %: must be moved
    ev = np.concatenate([row.eigenvalues for row in torque.verification.eigen_rows])
    assert (-ev.real / np.abs(ev)).min() > math.cos(1.51)


def test_combined_controller_is_the_papers_K_MT(designs):
    rotor, torque, comb = designs
    K = comb.K
    assert K.shape == (14, 2, 8)
    assert comb.state_names == COMBINED_STATE_NAMES
    # row 1: [k_x, 0 0 0, k_xr, 0, k_I, 0] from the rotor-speed design
    assert np.array_equal(K[:, 0, [0, 4, 6]], rotor.K[:, 0, :])
    assert np.all(K[:, 0, [1, 2, 3, 5, 7]] == 0)
    # row 2: the torque design's second row with zeros on omega_r_ref and x_I_omega
    assert np.array_equal(K[:, 1, [0, 1, 2, 3, 5, 7]], torque.K[:, 1, [0, 1, 2, 3, 5, 7]])
    assert np.all(K[:, 1, [4, 6]] == 0)
    assert comb.aug.reference.time_constants == pytest.approx([0.3, 10.0])


def test_combined_controller_passes_eigenvalue_and_analysis_checks(designs):
    _, _, comb = designs
    assert comb.region == DRegion(0.1, 2.0, 1.51)
    assert comb.eigen_check.passed
    assert comb.analysis.feasible and comb.analysis.relaxation == "symmetric"
    assert comb.verified
    # the stricter one-LMI-per-pair analysis does not reach alpha = 0.1 ...
    assert not comb.analysis_per_pair().feasible
    # ... but does hold just below it
    assert comb.analysis_per_pair(DRegion(0.09, 2.0, 1.51)).feasible


def test_tracking_eigenvalues_claim_holds_only_for_the_reference_poles(designs):
    _, _, comb = designs
    rows = tracking_eigenvalue_spread(comb)
    assert len(rows) == 8
    ref = [r for r in rows if r["reference"]]
    assert sorted(r["eigenvalue"].real for r in ref) == pytest.approx([-1 / 0.3, -0.1])
    assert all(r["spread"] < 1e-12 for r in ref)
    moving = [r for r in rows if not r["reference"]]
    assert len(moving) == 6 and min(r["spread"] for r in moving) > 0.05


def test_paper_controller_record_and_reference_swap():
    ctrl = registry.mrc("mrc-block-diagonal")
    assert isinstance(ctrl, MRCController)
    assert ctrl.verified
    assert ctrl.K.shape == (14, 2, 8) and ctrl.rules.tolist() == [float(v) for v in range(12, 26)]
    assert ctrl.state_names == COMBINED_STATE_NAMES
    assert ctrl.reference.A_r.shape == ctrl.reference.E_r.shape == ctrl.reference.C_r.shape == (2, 2)
    assert ctrl.time_constants == pytest.approx((10.0, 0.3))
    h = np.zeros(14)
    h[3], h[4] = 0.4, 0.6
    assert ctrl.gain(h) == pytest.approx(0.4 * ctrl.K[3] + 0.6 * ctrl.K[4])
    frt = ctrl.with_reference_time_constants(tau_T_g=0.025)
    assert frt.time_constants == pytest.approx((10.0, 0.025))
    assert np.array_equal(frt.K, ctrl.K) and frt.verified == ctrl.verified
    assert ctrl.time_constants == pytest.approx((10.0, 0.3))            # the original is unchanged
    with pytest.raises(ValueError, match=r"tau_T_g must be > 0"):
        ctrl.with_reference_time_constants(tau_T_g=0.0)
    with pytest.raises(ValueError, match=r"weights must have length 14"):
        ctrl.gain([1.0])
    row = ctrl.rule_row(16.0)
    assert list(row) == list(COMBINED_STATE_NAMES) and list(row.values()) == ctrl.K[4, 1].tolist()
    assert list(ctrl.rule_row(25.0, "beta").values()) == ctrl.K[13, 0].tolist()
    with pytest.raises(ValueError, match=r"wind_speed = 16.5 is not a rule; the rules are 12, 13, .* 25 m/s"):
        ctrl.rule_row(16.5)
    with pytest.raises(ValueError, match=r"input_name = 'T_g' is not an input .* allowed: beta, T_g_d"):
        ctrl.rule_row(16.0, "T_g")
    with pytest.raises(ValueError):
        ctrl.K[0, 0, 0] = 1.0


def test_combine_refuses_mismatched_designs(designs):
    rotor, torque, _ = designs
    with pytest.raises(ValueError, match=r"rotor must be a 1-DOF, pitch-only design"):
        combine(torque, torque)
    with pytest.raises(ValueError, match=r"torque must be a 3-DOF \+ actuator design"):
        combine(rotor, rotor)


def test_cli_writes_the_documented_json(tmp_path, capsys, monkeypatch):
    from wtmrc import cli

    monkeypatch.setenv("WTMRC_NO_CACHE", "1")  # every design is solved, whatever the run's design cache holds
    path = tmp_path / "design.json"
    assert cli.main(["design", "--json", str(path)]) == 0
    out, err = capsys.readouterr()
    assert "all verified: True" in out and "wtmrc design [" not in out
    # stderr: one line as each solve starts
    stages = [line.split("]: ", 1)[1] for line in err.splitlines()]
    assert [s.split(" (")[0] for s in stages] == [
        "rotor-speed design: LMI synthesis", "torque design: stage 1 of 2, the least input bound",
        "torque design: stage 2 of 2, feasibility inside the input bound", "combined controller K_MT: analysis LMI"]
    assert all("CLARABEL, at most " in s for s in stages)
    assert cli.main(["design", "--no-progress"]) == 0
    out2, err2 = capsys.readouterr()
    assert err2 == "" and "all verified: True" in out2
    data = json.loads(path.read_text())
    assert set(data) == {"omega_r", "torque", "combined", "controller", "formulation"}
    assert data["controller"] == "mrc-2dof" and data["formulation"] == "tracking-error"
    keys = {"rules", "submodels", "gains", "reference_poles", "eigenvalues", "d_region", "gamma",
            "verified", "solver_status", "solve_seconds", "state_names"}
    for name, n in (("omega_r", 3), ("torque", 8), ("combined", 8)):
        rec = data[name]
        assert keys <= set(rec)
        assert rec["verified"] is True
        assert len(rec["submodels"]) == len(rec["rules"]) == len(rec["gains"]) == 14
        assert np.array(rec["submodels"][0]["A_bar"]).shape == (n, n)
        assert len(rec["state_names"]) == n
        e = rec["eigenvalues"][0]
        assert set(e) == {"i", "j", "values"} and len(e["values"][0]) == 2
    assert data["omega_r"]["gamma"] == 3.0 and data["torque"]["gamma"] == 2.0   # 1.5 does not hold here
    assert all(data[k]["formulation"] == "tracking-error" for k in ("omega_r", "torque", "combined"))
    assert data["combined"]["gamma"] is None
    assert data["torque"]["d_region"] == {"alpha_min": 0.2, "alpha_max": 2.0, "theta": 1.51}
    assert data["combined"]["state_names"] == list(COMBINED_STATE_NAMES)


def test_cli_design_with_scs_ends_within_its_time_limit(tmp_path):
    """SCS on the tracking-error designs: the command ends by its deadline, with the status, or verified."""
    limit = 8.0
    path = tmp_path / "d.json"
    argv = [sys.executable, "-m", "wtmrc", "design", "--solver", "SCS", "--no-cache", "--time-limit", str(limit),
            "--json", str(path)]
    # the bound: the deadline, plus the interpreter's start-up and the compilation of the last solve
    run = subprocess.run(argv, capture_output=True, text=True, env=dict(os.environ), timeout=limit + 45.0)
    lines = run.stderr.splitlines()
    # the solves that started (a stage the deadline left no time for says "not started", at any time)
    starts = [float(m.group(1)) for m in (re.match(r"wtmrc design \[\s*([0-9.]+) s\]: .*\(SCS, ", x) for x in lines)
              if m]
    assert starts and max(starts) < limit - limits.MIN_SOLVE_SECONDS   # no solve starts after the deadline
    assert all("(SCS, " in x or "not started, the time allowed is used up" in x
               for x in lines if x.startswith("wtmrc design ["))
    assert any("rotor-speed design: LMI synthesis (SCS, at most 5000 iterations" in x for x in lines)
    if run.returncode == 0:                           # SCS did succeed: then the verifier passed
        assert "all verified: True" in run.stdout
        assert all(json.loads(path.read_text())[k]["verified"] for k in ("omega_r", "torque", "combined"))
    else:
        assert run.returncode == 1, run.stderr
        assert run.stdout == "" and not path.exists()  # no gains
        last = re.fullmatch(r"wtmrc design: synthesis with SCS failed: (rotor-speed|torque) design: LMI synthesis "
                            r"did not succeed: solver status '(\w+)'(.*)", lines[-1])
        assert last, lines[-1]
        status, rest = last.group(2), last.group(3)
        if status in ("infeasible", "infeasible_inaccurate") and not rest.startswith(" ("):
            # a verdict before any limit (a fast machine): the culprit search names a family, or ran out of time
            assert re.fullmatch(r"(; feasible without: [\w,]+)?(; culprit search stopped at the time limit)?",
                                rest), rest
        else:                                         # stopped at a limit on its way: which one is said
            assert re.match(r" \(.*(limit|deadline|used up)", rest), rest


def test_cli_refuses_a_solver_or_time_limit_before_any_work(capsys, monkeypatch):
    from wtmrc import cli
    from wtmrc.commands import design as command

    def no_work(*args, **kwargs):
        raise AssertionError("designs solved")

    monkeypatch.setattr(command, "designs", no_work)
    for argv, match in ((["--solver", "osqp"], r"--solver must be one of CLARABEL, SCS, MOSEK, CVXOPT, COPT, SDPA "
                                                r"\(solvers of LMI problems\), got 'OSQP'"),
                        (["--time-limit", "0"], r"--time-limit must be > 0, got 0"),
                        (["--time-limit", "inf"], r"--time-limit must be a finite number, got inf")):
        assert cli.main(["design", "--no-cache"] + argv) == 2
        err = capsys.readouterr().err
        assert re.search(match, err), err
        assert "wtmrc design [" not in err
    missing = [s for s, mod in (("MOSEK", "mosek"), ("COPT", "coptpy"), ("SDPA", "sdpap"), ("CVXOPT", "cvxopt"))
               if importlib.util.find_spec(mod) is None]
    if missing:
        assert cli.main(["design", "--solver", missing[0].lower()]) == 2
        assert re.search(rf"--solver {missing[0]} is not installed .*; installed LMI solvers: CLARABEL",
                         capsys.readouterr().err)


def test_combine_stopped_by_the_deadline_is_a_synthesis_error(designs):
    from wtmrc.design import TIME_LIMIT, SolveBudget
    from wtmrc.exceptions import SynthesisError

    rotor, torque, _ = designs
    late = SolveBudget(deadline=time.monotonic() - 1.0)
    with pytest.raises(SynthesisError, match=r"combined controller K_MT: the analysis LMI was stopped: solver status "
                                             r"'time_limit'") as err:
        combine(rotor, torque, budget=late)
    assert err.value.status == TIME_LIMIT


# ----------------------------------------------------------------- the book's default controller
@pytest.fixture(scope="module")
def default_designs():
    return registry.designs("mrc-2dof")


def test_default_controller_is_certified_and_decoupled(default_designs):
    from wtmrc.plant.turbine import nrel5mw

    rotor, torque, comb = default_designs
    assert rotor.verification.passed and torque.verification.passed
    assert comb.formulation == "tracking-error"
    # the certificate the issue asks for: analysis LMI feasible, every pair's eigenvalues in the region
    assert comb.analysis.feasible and comb.eigen_check.passed and comb.verified
    assert comb.region.alpha_min == 0.1 and comb.region.alpha_max == 2.0
    p = nrel5mw()
    # the torque row does not see a rigid-body speed error (omega_g = n_G omega_r)
    rigid = comb.K[:, 1, 0] + p.n_G * comb.K[:, 1, 1]
    assert np.abs(rigid).max() < 1e-9 * np.abs(comb.K[:, 1, 1]).max() * p.n_G
    # the paper's zeros of eq. Full_MRC_K on the feedback part
    assert np.all(comb.K_c[:, 0, 1:4] == 0) and np.all(comb.K_c[:, 0, 5] == 0) and np.all(comb.K_c[:, 1, 4] == 0)
    # the pitch row is the rotor-speed design's, in the torque-row synthesis too
    assert np.allclose(torque.K[:, 0, 0], rotor.K[:, 0, 0]) and np.allclose(torque.K[:, 0, 6], rotor.K[:, 0, 2])
    ctrl = registry.mrc("mrc-2dof")
    assert ctrl.verified and ctrl.two_dof and ctrl.anti_windup
    assert np.array_equal(ctrl.feedforward, ctrl.K_w) and np.any(ctrl.K_w != 0)


def test_frt_reference_rebuilds_the_feedforward_not_the_feedback():
    ctrl = registry.mrc("mrc-2dof")
    frt = ctrl.with_reference_time_constants(tau_T_g=0.025)
    assert frt.time_constants == pytest.approx((10.0, 0.025))
    assert np.array_equal(frt.K_c, ctrl.K_c)                     # feedback unchanged
    # K_w = Gamma_w + K_e Pi_w; the torque row of Gamma_w is T_g,d = x_r,T + tau_act dx_r,T/dt,
    # i.e. tau_act / tau_T on w_T
    from wtmrc.design.mrc import augment, tracking_solution

    for c, tau in ((ctrl, 0.3), (frt, 0.025)):
        sol = tracking_solution(augment(c.plant, c.reference, rules=c.rules))
        gamma_w = c.K_w - c.K_c[:, :, :4] @ sol.Pi_w[None]
        assert np.allclose(gamma_w[:, 1, 1], 0.3 / tau, rtol=1e-6)
        assert np.allclose(gamma_w, sol.Gamma_w)
    one_dof = registry.mrc("mrc-block-diagonal").with_reference_time_constants(tau_T_g=0.025)
    assert not one_dof.two_dof and np.all(one_dof.feedforward == 0)


def test_unknown_controller_name_lists_the_known_ones():
    with pytest.raises(ValueError, match=r"unknown controller .lqr.; known controllers: mrc-2dof, "
                                         r"mrc-2dof-no-derating, mrc-2dof-pl, "
                                         r"mrc-tracking-error, mrc-block-diagonal"):
        registry.check_controller_name("lqr", "mrc")


def test_formulation_study_on_two_workers_gives_the_same_rows():
    from wtmrc.study.formulations import formulation_study

    kwargs = dict(specs=[ROTOR_SPEED_SPEC], formulations=("block-diagonal", "tracking-error"), rtol=0.1)
    rows = formulation_study(**kwargs)
    assert [r["formulation"] for r in rows] == ["block-diagonal", "tracking-error"]
    assert all(r["paper_holds"] and r["gamma_min"] is not None for r in rows)
    assert formulation_study(**kwargs, workers=2) == rows
    with pytest.raises(ValueError, match="workers"):
        formulation_study(**kwargs, workers=0)


def test_controllers_of_one_formulation_share_their_designs(monkeypatch):
    monkeypatch.setenv("WTMRC_NO_CACHE", "1")  # the controllers are computed from the designs, not loaded
    designs = registry.designs("mrc-2dof")
    for name in ("mrc-2dof-no-derating", "mrc-tracking-error"):
        shared, own = registry.mrc(name, designs=lambda: designs), registry.mrc(name)
        np.testing.assert_array_equal(shared.K, own.K)
        np.testing.assert_array_equal(shared.K_w, own.K_w)
        assert (shared.derate, shared.two_dof, shared.notes) == (own.derate, own.two_dof, own.notes)
    with pytest.raises(ValueError, match="designs are of the 'tracking-error' formulation; 'mrc-block-diagonal' needs"):
        registry.mrc("mrc-block-diagonal", designs=lambda: designs)
