"""Tests of wtmrc.design: the paper's Table I designs, K_MT, the shipped controller, the CLI.

The two designs are solved once per module (fixture ``designs``, about 1.5 s).
"""

import json
import math

import numpy as np
import pytest

from wtmrc.design import (
    COMBINED_STATE_NAMES,
    ROTOR_SPEED_SPEC,
    TORQUE_SPEC,
    DesignSpec,
    MRCController,
    combine,
    paper_controller,
    rotor_speed_design,
    table_one,
    torque_design,
    tracking_eigenvalue_spread,
)
from wtmrc.lmi import DRegion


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
    ctrl = paper_controller()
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
    with pytest.raises(ValueError):
        ctrl.K[0, 0, 0] = 1.0


def test_combine_refuses_mismatched_designs(designs):
    rotor, torque, _ = designs
    with pytest.raises(ValueError, match=r"rotor must be a 1-DOF, pitch-only design"):
        combine(torque, torque)
    with pytest.raises(ValueError, match=r"torque must be a 3-DOF \+ actuator design"):
        combine(rotor, rotor)


def test_cli_writes_the_documented_json(tmp_path, capsys):
    from wtmrc import cli

    path = tmp_path / "design.json"
    assert cli.main(["design", "--json", str(path)]) == 0
    out = capsys.readouterr().out
    assert "all verified: True" in out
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
