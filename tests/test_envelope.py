"""Tests of wtmrc.design.envelope: the synthesis over the whole operating region."""

from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

from wtmrc.control.mrc_controller import MRCPDCController
from wtmrc.design.controller import RuleSchedule, envelope_controller
from wtmrc.design.envelope import (
    ENVELOPE_RULES,
    derated_check,
    derated_rows,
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
from wtmrc.plant.wind import constant_wind
from wtmrc.sim.simulator import simulate_batch
from wtmrc.study.pole_analysis import frozen_trajectory_poles, mrc_closed_loop_poles
from wtmrc.study.registry import CONTROLLERS, gains
from wtmrc.study.scenarios import check_production_speed, production_range, production_run

PARAMS = nrel5mw()
AERO = Aerodynamics(PARAMS)
RATED = region_boundaries(AERO, operating_strategy(AERO))["2.5/3"]


@pytest.fixture(scope="module")
def ts24():
    return region_ts(DriveTrainActuatorModel(PARAMS, AERO), ENVELOPE_RULES)


@pytest.fixture(scope="module")
def env():
    return envelope_designs()


@pytest.fixture(scope="module")
def partial(env):
    return env.partial_load


@pytest.fixture(scope="module")
def controller(env):
    return envelope_controller(env)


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


def test_envelope_designs_certify_each_family_alone(env):
    rows = {r["family"]: r for r in family_rows(env)}
    assert set(rows) == {"partial load", "full load"}
    assert rows["partial load"]["v_to"] == RATED < rows["full load"]["v_from"] == 12.0
    assert rows["full load"]["v_to"] == 25.0 and rows["full load"]["inputs"] == "beta, T_g_d"
    assert rows["partial load"]["certified"] and rows["full load"]["certified"]
    assert all(r["slowest_pole"] < -0.2 for r in rows.values())
    with pytest.raises(ValueError, match="n_rules"):
        envelope_designs(n_rules=2)


def test_envelope_controller_is_the_two_families_in_one_law(env, controller):
    n_p = env.partial_load.K.shape[0]
    assert controller.rules.tolist() == env.partial_load.ts.rules.tolist() + env.full_load.rules.tolist()
    assert np.all(np.diff(controller.rules) > 0) and controller.verified and controller.two_dof
    # below rated: no pitch row, and neither the torque reference nor its integrator fed back
    assert np.all(controller.K[:n_p, 0] == 0.0) and np.all(controller.K[:n_p, 1, [5, 7]] == 0.0)
    assert np.array_equal(controller.K[n_p:], env.full_load.K) and np.array_equal(controller.K_w[n_p:], env.full_load.K_w)
    sched = controller.schedule
    assert sched.integrators[:n_p].tolist() == [[1.0, 0.0]] * n_p and np.all(sched.integrators[n_p:] == 1.0)
    p = nrel5mw()
    assert np.all(sched.references[n_p:] == [p.omega_r_rated, p.T_g_rated])
    for i, v in enumerate(env.partial_load.ts.rules):
        op = strategy_operating_point(AERO, v)
        assert sched.references[i].tolist() == pytest.approx([op.rotor_speed, op.generator_torque], rel=1e-12)
        assert sched.u0[i].tolist() == pytest.approx([op.pitch, op.generator_torque], rel=1e-12)


def test_rule_schedule_refuses_bad_shapes_and_weights():
    good = dict(x0=np.zeros((2, 4)), u0=np.zeros((2, 2)), references=np.ones((2, 2)), integrators=np.ones((2, 2)))
    assert RuleSchedule(**good).n_rules == 2
    with pytest.raises(ValueError, match=r"u0 must have shape \(N, 2\)"):
        RuleSchedule(**{**good, "u0": np.zeros((3, 2))})
    with pytest.raises(ValueError, match="integrators must be 0 or 1"):
        RuleSchedule(**{**good, "integrators": np.full((2, 2), 0.5)})
    with pytest.raises(ValueError, match="references must contain only finite numbers"):
        RuleSchedule(**{**good, "references": np.full((2, 2), np.nan)})


def test_a_scheduled_controller_refuses_what_it_cannot_run(controller):
    with pytest.raises(ValueError, match="coordinates must be 'deviation'"):
        MRCPDCController(controller, coordinates="absolute")
    with pytest.raises(ValueError, match=r"partial_load and derate False \(got False, True\)"):
        MRCPDCController(controller, derate=True)
    with pytest.raises(ValueError, match="keeps the reference model"):
        controller.with_reference_time_constants(tau_T_g=0.025)


@pytest.mark.parametrize("v", [4.0, 6.0, 9.0, 10.5, 11.7, 13.0, 20.0])
def test_envelope_holds_the_strategys_steady_state_in_constant_wind(controller, v):
    run = production_run(v, wind=constant_wind(v, 60.0), controller=MRCPDCController(controller), duration=60.0,
                         wind_field="point")
    r = simulate_batch([run])[0]
    assert r.message == "ok"
    op = strategy_operating_point(AERO, v)
    speed = np.asarray(r["rotor_speed"]) / op.rotor_speed - 1.0
    torque = np.asarray(r["generator_torque"]) / op.generator_torque - 1.0
    # exact where a rule sits on the strategy's linear part (region 2) or the strategy is rated;
    # elsewhere below rated within what the rules' linear interpolation of the speed reference leaves
    exact = v in (9.0, 11.7, 13.0, 20.0)
    assert np.abs(speed).max() < (1e-9 if exact else 1e-3)
    assert np.abs(torque).max() < (1e-9 if exact else 0.015)
    assert np.all(np.asarray(r["pitch_deg"]) >= 0.0)
    if v < RATED:
        assert np.all(np.asarray(r["pitch_deg"]) == 0.0)


def test_envelope_runs_production_from_cut_in_to_cut_out():
    assert CONTROLLERS["mrc-envelope"].kind == "mrc"
    lo, hi = production_range("mrc-envelope")
    assert (lo, hi) == strategy_range(AERO, operating_strategy(AERO))
    check_production_speed("mrc-envelope", 5.0)
    with pytest.raises(ValueError, match=r"controller 'mrc-2dof' runs in full load only .*mrc-envelope"):
        check_production_speed("mrc-2dof", 5.0)
    assert gains("mrc-envelope").schedule is not None


def test_simulate_production_with_the_envelope_on_the_command_line(tmp_path, capsys):
    from wtmrc.cli import main

    out = tmp_path / "p.csv"
    assert main(["simulate", "production", "--controller", "mrc-envelope", "--wind", "7", "--duration", "60",
                 "--wind-field", "rotor-effective",
                 "--out", str(out)]) == 0
    assert "ok" in capsys.readouterr().out and out.stat().st_size > 0
    assert main(["simulate", "production", "--controller", "mrc-2dof", "--wind", "7", "--out", str(out)]) == 2
    assert "mrc-envelope" in capsys.readouterr().err


def test_the_envelopes_designs_are_cached_and_verified_again(tmp_path, monkeypatch):
    from wtmrc.design import cache

    monkeypatch.setenv(cache.ENV_DIR, str(tmp_path))
    monkeypatch.setenv(cache.ENV_OFF, "0")
    first = cache.envelope_designs()
    assert sorted(p.name.split("-")[0] for p in tmp_path.glob("*.pickle")) == ["designs", "envelope"]
    again = cache.envelope_designs()
    assert again is not first and np.array_equal(again.partial_load.K, first.partial_load.K)
    # a damaged entry is not trusted: it is solved again
    for path in tmp_path.glob("envelope-*.pickle"):
        path.write_bytes(path.read_bytes()[:-10])
    assert np.array_equal(cache.envelope_designs().partial_load.K, first.partial_load.K)


def test_the_pi_runs_nrels_torque_law_below_rated_on_estimated_measurements_too():
    # in the production scenario the PI baseline's fallback is swapped for the strategy's law, also inside its
    # estimated-measurements wrapper: the same sensors and seed around the PI with partial_load="nrel"
    from wtmrc.control.pi import PARTIAL_LOAD_NREL
    from wtmrc.measure.measured import EstimatedMeasurements
    from wtmrc.study.measured_runs import with_measurements
    from wtmrc.study.montecarlo import CampaignOptions
    from wtmrc.study.scenarios import production_run

    wrapped = with_measurements("pi", "estimated", seed=4)
    ctrl, _, _ = production_run(8.0, seed=4, duration=20.0, controller=wrapped)
    assert isinstance(ctrl, EstimatedMeasurements) and ctrl.seed == wrapped.seed == 4
    assert ctrl.controller.partial_load == PARTIAL_LOAD_NREL and wrapped.controller.partial_load is True
    assert ctrl.sensor_settings == wrapped.sensor_settings and ctrl._spec == wrapped._spec
    ideal, _, _ = production_run(8.0, seed=4, duration=20.0, controller="pi")
    assert ideal.partial_load == PARTIAL_LOAD_NREL
    opts = CampaignOptions(seeds=2, controllers=("mrc-envelope", "pi", "rosco"), scenario="production",
                           measurements="estimated", wind_speeds=(8.0,))
    assert opts.controllers == ("mrc-envelope", "pi", "rosco")


def test_ramp_wind_rises_holds_and_falls_back():
    from wtmrc.plant.wind import ramp_wind

    w = ramp_wind(4.0, 24.0, 890.0, 30.0)
    assert w(0.0) == w(30.0) == 4.0 and w(430.0) == w(460.0) == 24.0 and w(860.0) == w(890.0) == 4.0
    assert w(230.0) == pytest.approx(14.0) and w(660.0) == pytest.approx(14.0)
    with pytest.raises(ValueError, match="high must exceed low = 4 m/s, got 3"):
        ramp_wind(4.0, 3.0, 890.0, 30.0)
    with pytest.raises(ValueError, match=r"duration must exceed 3 hold = 90 s .*got 80"):
        ramp_wind(4.0, 24.0, 80.0, 30.0)
    with pytest.raises(ValueError, match="hold must be a finite number of seconds >= 0, got -1"):
        ramp_wind(4.0, 24.0, 890.0, -1.0)


def test_ramp_refuses_a_full_load_controller_and_ends_outside_the_range():
    from wtmrc.study.scenarios import ramp_run, run

    with pytest.raises(ValueError, match=r"controller 'mrc-2dof' runs in full load only .* the ramp scenario at"):
        run("ramp", controller="mrc-2dof")
    with pytest.raises(ValueError, match=r"wind_speed must lie in \[3.18\d*, 25\] m/s for controller 'pi'"):
        ramp_run(4.0, high=26.0, controller="pi")
    with pytest.raises(ValueError, match=r"wind_speed must lie in \[12, 25\] m/s"):
        run("gust", wind_speed=8.0, controller="mrc-2dof")


def test_the_envelope_crosses_rated_twice_in_the_ramp_within_its_limits():
    from wtmrc.study.evaluation import ramp_summary
    from wtmrc.study.scenarios import run

    [row] = ramp_summary({"mrc-envelope": run("ramp", controller="mrc-envelope", duration=490.0)})
    assert not row["diverged"]
    assert row["speed_low_limit"] < row["speed_min"] and row["speed_max"] < row["speed_high_limit"]
    assert row["torque_jump"] < 0.05
    for key in ("pitch_leaves_fine_at", "pitch_at_fine_below"):
        assert RATED - 0.5 < row[key] < RATED + 1.0, row


def test_a_gust_below_rated_starts_in_the_strategys_steady_state():
    from wtmrc.study.scenarios import run

    r = run("gust", wind_speed=8.0, controller="mrc-envelope")
    op = strategy_operating_point(AERO, 8.0)
    assert r.message == "ok" and r.rotor_speed[0] == pytest.approx(op.rotor_speed, rel=1e-9)
    assert np.all(r.pitch_deg == 0.0) and r.rotor_speed.max() > 1.05 * op.rotor_speed


def test_setpoint_references_ask_for_a_share_of_the_available_power_at_rated_speed():
    from wtmrc.study.scenarios import SETPOINT_FRACTIONS, available_power, setpoint_references

    refs = setpoint_references(AERO, 8.0)
    op = strategy_operating_point(AERO, 8.0)
    t = SETPOINT_FRACTIONS.times[0]
    for when, share in ((0.0, 1.0), (t, 0.6)):
        w0, w1 = refs.at(when)
        assert w0 == pytest.approx(PARAMS.omega_r_rated)
        # the power of the two references, as in full load: eta_el n_G omega_r,ref T_g,ref
        assert PARAMS.eta_el * PARAMS.n_G * w0 * w1 == pytest.approx(share * op.electrical_power, rel=1e-12)
    assert available_power(AERO, 8.0) == pytest.approx(op.electrical_power)
    # above rated it is the share of rated torque
    assert setpoint_references(AERO, 16.0).at(t) == pytest.approx((PARAMS.omega_r_rated, 0.6 * PARAMS.T_g_rated))


@pytest.mark.parametrize("v", [8.0, 16.0])
def test_setpoint_is_followed_where_the_wind_allows(v):
    from wtmrc.study.evaluation import setpoint_summary
    from wtmrc.study.scenarios import run

    r = run("setpoint", wind_speed=v, controller="mrc-envelope", wind_field="rotor-effective")
    [row] = setpoint_summary({("mrc-envelope", v): r}, AERO)
    assert not row["diverged"] and row["error"] < 0.02 and 0.3 < row["counted"] < 1.0


def test_setpoint_below_rated_takes_the_full_load_gains_and_the_pitch():
    from wtmrc.study.scenarios import run

    r = run("setpoint", wind_speed=8.0, controller="mrc-envelope", wind_field="rotor-effective", duration=120.0)
    low = (r.time > 70.0) & (r.time < 120.0)   # the operator asks for 0.6 of the available power
    assert r.pitch_deg[low].max() > 2.0 and r.pitch_deg[r.time < 55.0].min() >= 0.0
    assert np.all(r.rotor_speed[low] < PARAMS.omega_r_rated)


def test_the_setpoint_needs_a_controller_over_the_region():
    from wtmrc.study.scenarios import run

    with pytest.raises(ValueError, match=r"controller 'mrc-2dof' runs in full load only .* the setpoint scenario"):
        run("setpoint", wind_speed=8.0, controller="mrc-2dof")


# -- the derated operating points --------------------------------------------------------------


def test_derated_check_certifies_the_full_load_gains_above_a_wind_speed(env):
    rows = {r["fraction"]: r for r in derated_rows(env, (0.6, 0.9))}
    for f, row in rows.items():
        assert row["gain_rule"] == env.full_load.rules[0] and row["slowest_pole"] < 0.0
        assert env.partial_load.ts.v0[0] < row["certified_from"] < RATED
        assert 0.0 < row["pitch_deg_min"] < row["pitch_deg_max"]
    # a smaller share pitches further and is certified from a lower wind speed
    assert rows[0.6]["pitch_deg_max"] > rows[0.9]["pitch_deg_max"]
    assert rows[0.6]["certified_from"] <= rows[0.9]["certified_from"]
    # from cut-in no one Lyapunov matrix covers the points, and the check says so instead of raising
    check = derated_check(env, (0.6,))
    assert not check.certified and check.analysis.status == "infeasible"
    assert check.pitch.shape == check.slowest_pole.shape == (1, env.partial_load.ts.v0.size)


@pytest.mark.parametrize("fractions", [(1.0,), (0.0,), (0.5, 1.2)])
def test_derated_check_refuses_a_share_outside_0_1(env, fractions):
    with pytest.raises(ValueError, match=r"fractions must lie in \(0, 1\)"):
        derated_check(env, fractions)


# -- the frozen closed loops along the trajectory -------------------------------------------------


def test_frozen_loops_at_full_load_rules_are_the_rules_closed_loops(env, controller):
    full = env.full_load
    rules = [13.0, 18.0, 25.0]
    frozen = frozen_trajectory_poles(controller, rules)
    at_rules = mrc_closed_loop_poles(SimpleNamespace(rules=full.rules, K=full.K, reference=full.aug.reference), PARAMS)
    for k, v in enumerate(rules):
        expected = at_rules[int(np.flatnonzero(full.rules == v)[0])]
        np.testing.assert_allclose(frozen["poles"][k], expected, rtol=1e-9, atol=1e-12)
    assert np.all(frozen["torque_weight"] == 1.0)


def test_frozen_loops_hold_the_torque_integrator_still_below_rated_and_bring_it_back_across_the_passage(controller):
    v = np.array([4.0, 8.0, 11.0, 11.5, 11.75, 12.0])
    frozen = frozen_trajectory_poles(controller, v)
    below = v < RATED
    assert np.all(frozen["torque_weight"][below] == 0.0) and np.all(frozen["torque_integrator"][below] == 0.0)
    # the other modes decay faster than the partial-load family's alpha_min in partial load too
    assert np.all(frozen["slowest"] < -0.2)
    assert 0.0 < frozen["torque_weight"][3] < frozen["torque_weight"][4] < frozen["torque_weight"][5] == 1.0
    assert 0.0 > frozen["torque_integrator"][3] > frozen["torque_integrator"][4] > frozen["torque_integrator"][5]
