"""Tests of wtmrc.design: the one PDC law (memberships, gain blend, operating-point offsets)."""

import numpy as np
import pytest

from wtmrc.plant.models import DriveTrainActuatorModel
from wtmrc.design.mrc import first_order_reference
from wtmrc.design.pdc import PDCLaw
from wtmrc.plant.memberships import TriangularMemberships, rule_index, segment
from wtmrc.plant.ts import TSModel
from wtmrc.plant.turbine import Aerodynamics, nrel5mw


def _law(two_dof=True):
    rng = np.random.default_rng(5)
    rules = [12.0, 14.0, 17.0, 20.0]
    K = rng.normal(size=(4, 2, 8))
    K_w = rng.normal(size=(4, 2, 2)) if two_dof else None
    return PDCLaw(rules, K, K_w=K_w, x_bar0=rng.normal(size=(4, 8)), u0=rng.normal(size=(4, 2)),
                  w0=[1.2, 4e4])


def test_segment_is_the_saturating_triangular_membership():
    c = [12.0, 14.0, 17.0, 20.0]
    mf = TriangularMemberships(c, outside="saturate")
    for z in (5.0, 12.0, 13.0, 14.0, 15.5, 19.999, 20.0, 31.0):
        k, f = segment(c, z)
        h = np.zeros(4)
        h[k] += 1.0 - f
        h[k + 1] += f
        np.testing.assert_array_equal(mf(z), h)
    assert segment(c, 5.0) == (0, 0.0) and segment(c, 40.0) == (2, 1.0)
    assert segment([16.0], 3.0) == (0, 0.0)


def test_rule_index_finds_a_rule_and_names_the_rules_otherwise():
    assert rule_index(np.array([12.0, 13.0, 14.0]), 13) == 1 and rule_index((16.0,), 16.0) == 0
    with pytest.raises(ValueError, match=r"wind_speed = 12.5 is not a rule; the rules are 12, 13 m/s"):
        rule_index([12.0, 13.0], 12.5)


def test_gain_blends_two_neighbours_and_holds_the_end_rules():
    law = _law()
    np.testing.assert_allclose(law.gain_at(13.0), 0.5 * (law.K[0] + law.K[1]), rtol=1e-15)
    np.testing.assert_array_equal(law.gain_at(3.0), law.K[0])
    np.testing.assert_array_equal(law.gain_at(30.0), law.K[-1])


@pytest.mark.parametrize("two_dof", [True, False])
def test_scalar_command_equals_the_matrix_form(two_dof):
    law = _law(two_dof)
    rng = np.random.default_rng(9)
    for z in (11.0, 12.0, 15.0, 18.5, 20.0, 26.0):
        xb = rng.normal(size=8)
        w = np.array([1.3, 4.2e4])
        h = law.weights(z)
        want = (h @ law.u0 + np.tensordot(h, law.K_w, axes=1) @ (w - law.w0)
                - np.tensordot(h, law.K, axes=1) @ (xb - h @ law.x_bar0))
        np.testing.assert_allclose(law.command(z, xb, w), want, rtol=1e-12, atol=1e-12)


def test_offsets_come_from_the_ts_models_own_turbine():
    """A turbine with another rotor inertia and gearbox gives other offsets: not a default NREL aero."""
    p = nrel5mw(n_G=90.0)
    ts = TSModel.from_model(DriveTrainActuatorModel(p, Aerodynamics(p)), [14.0, 18.0])
    ref = first_order_reference(4.0, 0.3)
    law = PDCLaw.from_ts(ts, np.zeros((2, 2, 8)), ref)
    np.testing.assert_array_equal(law.x_bar0[:, :4], ts.x0)
    np.testing.assert_array_equal(law.u0, ts.u0)
    assert law.w0.tolist() == [p.omega_r_rated, p.T_g_rated]
    np.testing.assert_allclose(law.x_bar0[0, 1], 90.0 * p.omega_r_rated)


def test_bad_shapes_are_refused():
    with pytest.raises(ValueError, match="K must have shape"):
        PDCLaw([12.0, 13.0], np.zeros((3, 2, 8)))
    with pytest.raises(ValueError, match="x_bar0 must have shape"):
        PDCLaw([12.0, 13.0], np.zeros((2, 2, 8)), x_bar0=np.zeros((2, 7)))
    with pytest.raises(ValueError, match="weights"):
        _law().gain([1.0])
