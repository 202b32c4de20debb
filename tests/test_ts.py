"""Tests of wtmrc.plant: memberships, submodels, affine terms, approximation error."""

import numpy as np
import pytest

from wtmrc.plant.models import DriveTrainActuatorModel, OneMassModel
from wtmrc.plant.memberships import TriangularMemberships
from wtmrc.plant.ts import DEFAULT_RULES, TSModel, approximation_error, approximation_error_peaks
from wtmrc.plant.turbine import Aerodynamics, nrel5mw, steady_state

PARAMS = nrel5mw()
AERO = Aerodynamics(PARAMS)


@pytest.fixture(scope="module")
def ts4():
    return TSModel.from_model(DriveTrainActuatorModel(PARAMS, AERO))


def test_memberships_are_a_partition_of_unity():
    mf = TriangularMemberships([12, 14, 17, 25])
    z = np.linspace(12, 25, 1001)
    h = mf(z)
    assert h.shape == (1001, 4)
    assert np.allclose(h.sum(axis=1), 1.0)
    assert np.all(h >= 0)
    assert np.all((h > 0).sum(axis=1) <= 2)  # only neighbours overlap
    assert mf(14.0).tolist() == [0, 1, 0, 0]
    assert mf(15.5) == pytest.approx([0, 0.5, 0.5, 0])


def test_memberships_saturate_at_both_ends_when_asked():
    mf = TriangularMemberships([12, 14, 16], outside="saturate")
    assert mf(5.0).tolist() == [1, 0, 0]
    assert mf(40.0).tolist() == [0, 0, 1]


def test_premise_outside_rule_range_is_refused_by_default():
    mf = TriangularMemberships(DEFAULT_RULES)
    with pytest.raises(ValueError, match=r"premise z = 11.5 lies outside the rule range \[12, 25\]"):
        mf(11.5)
    with pytest.raises(ValueError, match="premise z must be finite"):
        mf(float("nan"))


def test_active_pairs_are_neighbours():
    pairs = TriangularMemberships([1, 2, 3]).active_pairs()
    assert pairs == ((0, 0), (0, 1), (1, 0), (1, 1), (1, 2), (2, 1), (2, 2))


@pytest.mark.parametrize("rules", [[12, 12, 13], [14, 13], [12, float("nan")]])
def test_rules_must_be_strictly_increasing(rules):
    with pytest.raises(ValueError, match="rules must"):
        TriangularMemberships(rules)


def test_rules_outside_full_load_region_are_refused():
    with pytest.raises(ValueError, match="wind_speed must lie in"):
        TSModel.from_model(OneMassModel(PARAMS, AERO), rules=[10, 12, 14])


def test_submodels_are_the_jacobians_at_the_operating_points(ts4):
    model = ts4.model
    for i, v in enumerate(ts4.rules):
        x0, u0, v0 = model.equilibrium(steady_state(AERO, v))
        A, B, B_d = model.jacobians(x0, u0, v0)
        assert np.array_equal(ts4.A[i], A) and np.array_equal(ts4.B[i], B)
        assert np.array_equal(ts4.x0[i], x0)


def test_open_loop_poles_sorted_per_rule_and_at_one_rule(ts4):
    poles = ts4.open_loop_poles()
    assert poles.shape == (ts4.n_rules, 4) and np.all(np.diff(poles.real, axis=1) >= 0)
    assert np.array_equal(ts4.open_loop_poles(wind_speed=16.0), poles[4])
    assert np.sort_complex(poles[4]) == pytest.approx(np.sort_complex(np.linalg.eigvals(ts4.A[4])))
    with pytest.raises(ValueError, match="wind_speed = 16.5 is not a rule"):
        ts4.open_loop_poles(wind_speed=16.5)


def test_ts_model_equals_nonlinear_model_at_operating_points(ts4):
    model = ts4.model
    rng = np.random.default_rng(0)
    for i, v in enumerate(ts4.rules):
        x0, u0, _ = ts4.x0[i], ts4.u0[i], ts4.v0[i]
        assert np.allclose(ts4.rhs(x0, u0, v), model.rhs(x0, u0, v), atol=1e-9)
        # and to first order around it
        dx = rng.normal(size=4) * np.array([1e-4, 1e-2, 1e-7, 1.0])
        exact = model.rhs(x0 + dx, u0, v)
        assert np.allclose(ts4.rhs(x0 + dx, u0, v), exact, atol=1e-6)


def test_with_inputs_keeps_the_model_exact_at_operating_points():
    ts1 = TSModel.from_model(OneMassModel(PARAMS, AERO)).with_inputs(["beta"])
    assert ts1.B.shape == (len(DEFAULT_RULES), 1, 1)
    for i, v in enumerate(ts1.rules):
        assert abs(ts1.rhs(ts1.x0[i], ts1.u0[i], v)[0]) < 1e-12
    with pytest.raises(ValueError, match="inputs must be a non-empty subset"):
        ts1.with_inputs(["pitch"])


def test_with_outputs_keeps_the_rows_of_c_asked_for(ts4):
    ts = ts4.with_outputs(["T_g", "omega_r"])
    assert ts.output_names == ("T_g", "omega_r")
    assert np.array_equal(ts.C[:, 0], ts4.C[:, 1]) and np.array_equal(ts.C[:, 1], ts4.C[:, 0])
    assert np.array_equal(ts.A, ts4.A)
    for bad in (["P"], [], ["omega_r", "omega_r"]):
        with pytest.raises(ValueError, match="outputs must be distinct names from"):
            ts4.with_outputs(bad)


def test_approximation_error_vanishes_at_rules_and_is_small_between(ts4):
    speeds = np.arange(12.0, 25.01, 0.25)
    err = approximation_error(ts4, speeds)
    on_rule = np.isin(speeds, ts4.rules)
    assert np.all(np.abs(err["torque_error_rel"][on_rule]) < 1e-9)
    assert np.max(np.abs(err["torque_error_rel"])) < 0.02  # below 2 % of rated torque everywhere
    assert np.max(np.abs(err["pitch_gain_error_rel"])) < 0.03


def test_approximation_error_peaks_are_the_largest_magnitudes_in_per_cent():
    error = {"torque_error_rel": np.array([0.001, -0.014, 0.0]), "pitch_gain_error_rel": np.array([0.02, -0.01])}
    assert approximation_error_peaks(error) == pytest.approx({"torque_error_pct": 1.4, "pitch_gain_error_pct": 2.0})
    no_pitch = approximation_error_peaks({"torque_error_rel": np.zeros(2), "pitch_gain_error_rel": np.full(2, np.nan)})
    assert no_pitch["torque_error_pct"] == 0.0 and np.isnan(no_pitch["pitch_gain_error_pct"])


def test_memberships_with_another_policy_are_built_once_and_keep_their_own():
    mf = TriangularMemberships([12.0, 16.0, 20.0])
    assert mf.with_outside("refuse") is mf
    sat = mf.with_outside("saturate")
    assert sat is mf.with_outside("saturate") and sat.outside == "saturate" and mf.outside == "refuse"
    np.testing.assert_array_equal(sat(14.5), mf(14.5))
    np.testing.assert_array_equal(sat(30.0), [0.0, 0.0, 1.0])
    with pytest.raises(ValueError, match="lies outside the rule range"):
        mf(30.0)
    with pytest.raises(ValueError, match="outside must be one of"):
        mf.with_outside("clip")
