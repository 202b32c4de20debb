"""Tests of wtmrc.design.envelope: the synthesis over the whole operating region."""

from dataclasses import replace

import numpy as np
import pytest

from wtmrc.design.envelope import (
    ENVELOPE_RULES,
    envelope_designs,
    family_rows,
    input_authority,
    partial_load_design,
    partial_load_rules,
    partial_load_spec,
    pitch_loop_status,
)
from wtmrc.design.specs import DesignSpec, design_specs
from wtmrc.exceptions import SynthesisError
from wtmrc.plant.models import DriveTrainActuatorModel
from wtmrc.plant.operating_strategy import operating_strategy, region_boundaries, strategy_operating_point, strategy_range
from wtmrc.plant.region_ts import region_ts
from wtmrc.plant.turbine import Aerodynamics, nrel5mw

PARAMS = nrel5mw()
AERO = Aerodynamics(PARAMS)
RATED = region_boundaries(AERO, operating_strategy(AERO))["2.5/3"]


@pytest.fixture(scope="module")
def ts24():
    return region_ts(DriveTrainActuatorModel(PARAMS, AERO), ENVELOPE_RULES)


@pytest.fixture(scope="module")
def partial():
    return partial_load_design()


def test_pitch_authority_changes_sign_below_rated(ts24):
    b = input_authority(ts24, "beta")
    assert b.shape == (ENVELOPE_RULES,)
    assert np.all(b[ts24.v0 < region_boundaries(AERO)["2/2.5"]] > 0)
    assert np.all(b[ts24.v0 > RATED] < 0) and np.all(np.diff(b[ts24.v0 > RATED]) < 0)
    # the torque demand moves the rotor only through the actuator and the shaft
    assert np.all(input_authority(ts24, "T_g_d") == 0.0)
    assert np.all(input_authority(ts24, "T_g_d", "T_g") > 0.0)


def test_input_authority_names_a_bad_input_or_state(ts24):
    with pytest.raises(ValueError, match=r"input_name must be one of \('beta', 'T_g_d'\), got 'pitch'"):
        input_authority(ts24, "pitch")
    with pytest.raises(ValueError, match="state_name must be one of"):
        input_authority(ts24, "beta", "omega")


def test_partial_load_rules_are_the_region_rules_up_to_rated():
    rules = partial_load_rules(AERO)
    assert len(rules) == 11 and rules[-1] == RATED
    assert rules[0] == strategy_range(AERO, operating_strategy(AERO))[0]
    assert all(a < b for a, b in zip(rules, rules[1:]))
    with pytest.raises(ValueError, match="n_rules"):
        partial_load_rules(AERO, 3)


def test_partial_load_spec_is_the_torque_design_on_the_torque_alone():
    spec, torque = partial_load_spec(AERO), design_specs("tracking-error")[1]
    assert spec.inputs == ("T_g_d",) and spec.outputs == ("omega_r",) and spec.tau_T_g is None
    assert spec.operating_region == "partial-load" and spec.integrator_names == ("x_I_omega",)
    assert (spec.region, spec.gamma, spec.tau_omega_r, spec.tau_T_g_act) == (
        torque.region, torque.gamma, torque.tau_omega_r, torque.tau_T_g_act)


def test_design_spec_refuses_an_unknown_operating_region():
    with pytest.raises(ValueError, match="operating_region must be one of .*'full-load'.*got 'everywhere'"):
        replace(design_specs()[1], operating_region="everywhere")
    assert isinstance(replace(design_specs()[1], operating_region="partial-load"), DesignSpec)


def test_partial_load_design_is_certified_on_the_strategys_steady_states(partial):
    assert partial.verification.passed and partial.gamma == 2.0
    assert partial.aug.input_names == ("T_g_d",) and partial.aug.output_names == ("omega_r",)
    assert partial.K.shape == (11, 1, 6)
    for i, v in enumerate(partial.ts.v0):
        op = strategy_operating_point(AERO, v)
        assert partial.ts.x0[i, 0] == pytest.approx(op.rotor_speed, rel=1e-9)
        assert partial.ts.u0[i, 0] == pytest.approx(op.generator_torque, rel=1e-9)
    region = partial.spec.region
    for _, _, ev in partial.eigenvalues():
        assert np.all(ev.real <= -region.alpha_min) and np.all(ev.real >= -region.alpha_max)
        assert np.all(np.abs(ev.imag) <= np.tan(region.theta) * np.abs(ev.real))


def test_partial_load_design_reports_an_infeasible_region_with_its_status():
    spec = replace(partial_load_spec(AERO), alpha_min=1.9, alpha_max=2.0, theta=0.2, label="tight design")
    with pytest.raises(SynthesisError, match="tight design: .*status") as info:
        partial_load_design(spec=spec)
    assert info.value.status in ("infeasible", "infeasible_inaccurate", "solver_error")


def test_the_pitch_cannot_be_the_speed_input_below_rated():
    assert pitch_loop_status() == "infeasible"


def test_envelope_designs_certify_each_family_alone():
    env = envelope_designs()
    rows = {r["family"]: r for r in family_rows(env)}
    assert set(rows) == {"partial load", "full load"}
    assert rows["partial load"]["v_to"] == RATED < rows["full load"]["v_from"] == 12.0
    assert rows["full load"]["v_to"] == 25.0 and rows["full load"]["inputs"] == "beta, T_g_d"
    assert rows["partial load"]["certified"] and rows["full load"]["certified"]
    assert all(r["slowest_pole"] < -0.2 for r in rows.values())
    with pytest.raises(ValueError, match="n_rules"):
        envelope_designs(n_rules=2)
