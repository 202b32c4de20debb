"""Tests of wtmrc.control: ROSCO's pole-placement rule, the schedule, the PI in the loop."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from wtmrc.control import pi as baseline
from wtmrc.control.pi_tuning import OMEGA_N, ZETA, pi_gains, tune_pitch_pi
from wtmrc.plant.models import OneMassModel
from wtmrc.plant.turbine import Aerodynamics, nrel5mw, steady_state


@pytest.fixture(scope="module")
def params():
    return nrel5mw()


@pytest.fixture(scope="module")
def schedule(params):
    return tune_pitch_pi(params)


# ----------------------------------------------------------------------------- pole placement
def test_rosco_values_are_the_defaults():
    # Abbas et al. (2022), ROSCO's NREL 5 MW tuning: omega_pc = 0.6 rad/s, zeta_pc = 0.7.
    assert OMEGA_N == 0.6 and ZETA == 0.7


def test_poles_of_every_frozen_linearisation_are_placed_exactly(schedule):
    wd = OMEGA_N * math.sqrt(1 - ZETA**2)
    expected = np.array([-ZETA * OMEGA_N - 1j * wd, -ZETA * OMEGA_N + 1j * wd])
    poles = schedule.closed_loop_poles()
    assert poles.shape == (len(schedule), 2)
    np.testing.assert_allclose(poles, np.broadcast_to(expected, poles.shape), atol=1e-12)
    np.testing.assert_allclose(np.abs(poles), OMEGA_N, rtol=1e-12)
    np.testing.assert_allclose(-poles.real / np.abs(poles), ZETA, rtol=1e-12)


def test_poles_placed_on_the_model_jacobian_with_independent_closed_loop(params, schedule):
    """Rebuild the loop from OneMassModel.jacobians and the gains; eigenvalues by python-control."""
    import control

    model = OneMassModel(params)
    aero = model.aero
    for k in (0, len(schedule) // 2, len(schedule) - 1):
        op = steady_state(aero, schedule.wind_speed[k])
        A, B, _ = model.jacobians(*model.equilibrium(op))
        a, b = A[0, 0], B[0, 0]  # pitch column
        kp, ki = schedule.gains(op.pitch)
        n = params.n_G
        # state [delta omega_r, integral of e], e = -n_G delta omega_r, delta beta = kp e + ki int e
        Acl = np.array([[a - b * kp * n, b * ki], [-n, 0.0]])
        wn, zeta, _ = control.damp(control.ss(Acl, np.zeros((2, 1)), np.eye(2), 0), doprint=False)
        np.testing.assert_allclose(wn, OMEGA_N, rtol=1e-10)
        np.testing.assert_allclose(zeta, ZETA, rtol=1e-10)


def test_pi_gains_rule_and_other_specifications():
    A, B, n = -0.2, -0.9, 97.0
    kp, ki = pi_gains(A, B, n, omega_n=1.1, zeta=0.5)
    assert kp == pytest.approx((2 * 0.5 * 1.1 + A) / (n * B))
    assert ki == pytest.approx(1.1**2 / (n * B))
    poly = np.poly1d([1.0, n * B * kp - A, n * B * ki])
    np.testing.assert_allclose(sorted(np.abs(poly.roots)), [1.1, 1.1])


def test_custom_specification_places_poles(params):
    sched = tune_pitch_pi(params, wind_speeds=[13.0, 17.0, 21.0], omega_n=0.4, zeta=1.0)
    np.testing.assert_allclose(sched.closed_loop_poles(), -0.4, atol=2e-7)  # double pole


# ----------------------------------------------------------------------------- schedule
def test_schedule_monotonic_and_sign_convention(schedule):
    assert np.all(np.diff(schedule.wind_speed) > 0)
    assert np.all(np.diff(schedule.pitch) > 0)
    # e = omega_g,ref - omega_g: an overspeed (e < 0) must pitch to feather, so both gains < 0
    assert np.all(schedule.kp < 0) and np.all(schedule.ki < 0)
    # the pitch sensitivity grows with pitch, so the gain magnitudes fall monotonically
    assert np.all(np.diff(np.abs(schedule.kp)) < 0)
    assert np.all(np.diff(np.abs(schedule.ki)) < 0)
    assert np.all(schedule.A < 0) and np.all(schedule.B_beta < 0)


def test_schedule_interpolates_and_holds_end_values(schedule):
    kp0, ki0 = schedule.gains(schedule.pitch[0] - 0.1)
    assert (kp0, ki0) == (schedule.kp[0], schedule.ki[0])
    kp1, _ = schedule.gains(schedule.pitch[-1] + 0.1)
    assert kp1 == schedule.kp[-1]
    mid = 0.5 * (schedule.pitch[3] + schedule.pitch[4])
    assert schedule.gains(mid)[0] == pytest.approx(0.5 * (schedule.kp[3] + schedule.kp[4]))


def test_magnitude_close_to_rosco_nrel5mw(schedule):
    # ROSCO's NREL 5 MW DISCON.IN lists PC_GS_KP of about -0.02 s near fine pitch and -0.002 s
    # near 23 deg. The exact schedule is not ROSCO's rule in full (no constant-power term, other
    # operating points, no fit: up to 21 % apart), so only the order of magnitude is compared here;
    # tests/test_pi_tuning.py compares schedule="rosco" with the DISCON.IN itself.
    assert -0.04 < schedule.kp[0] < -0.01
    assert -0.004 < schedule.kp[-1] < -0.001


def test_constant_power_poles_shift_right(schedule):
    ct = schedule.closed_loop_poles("constant_torque")
    cp = schedule.closed_loop_poles("constant_power")
    assert np.all(cp.real > ct.real) and np.all(cp.real < 0)
    with pytest.raises(ValueError, match="torque_mode"):
        schedule.closed_loop_poles("constant_speed")


def test_as_json_keys_and_units(schedule):
    out = schedule.as_json()
    assert set(out) >= {"pitch_rad", "kp", "ki"}
    assert len(out["pitch_rad"]) == len(out["kp"]) == len(out["ki"]) == len(schedule)
    json.dumps(out)


def test_tuning_errors(params):
    with pytest.raises(ValueError, match="wind_speeds"):
        tune_pitch_pi(params, wind_speeds=[10.0, 12.0])
    with pytest.raises(ValueError, match="wind_speeds"):
        tune_pitch_pi(params, wind_speeds=[14.0, 13.0])
    with pytest.raises(ValueError, match="omega_n"):
        tune_pitch_pi(params, omega_n=0.0)
    with pytest.raises(ValueError, match="zeta"):
        tune_pitch_pi(params, zeta=-1)
    with pytest.raises(TypeError, match="params must be a TurbineParameters, got str"):
        tune_pitch_pi("nrel5mw")
    with pytest.raises(ValueError, match="B_beta"):
        pi_gains(-0.1, 0.0, 97.0)


def test_cli_json(capsys):
    from wtmrc.commands import baseline as cmd
    import argparse

    parser = argparse.ArgumentParser()
    cmd.add_arguments(parser)
    assert cmd.run(parser.parse_args(["--json"])) == 0
    out = json.loads(capsys.readouterr().out)
    sched = tune_pitch_pi(nrel5mw())
    np.testing.assert_allclose(out["pitch_rad"], sched.pitch)
    np.testing.assert_allclose(out["kp"], sched.kp)
    np.testing.assert_allclose(out["ki"], sched.ki)
    assert cmd.run(parser.parse_args([])) == 0
    assert "kp (s)" in capsys.readouterr().out


# ----------------------------------------------------------------------------- elastic model
def test_elastic_model_keeps_the_pitch_pair_and_is_stable(params, schedule):
    from wtmrc.study.pole_analysis import elastic_closed_loop_poles, open_loop_drive_train_mode

    poles = elastic_closed_loop_poles(schedule, params)
    assert poles.shape == (len(schedule), 5)
    assert np.all(poles.real < 0)
    pair = poles[:, :2]  # the slowest pair: the pitch loop
    np.testing.assert_allclose(np.abs(pair), OMEGA_N, rtol=2e-3)
    np.testing.assert_allclose(-pair.real / np.abs(pair), ZETA, rtol=2e-3)
    # the drive-train mode stays near 13.9 rad/s but loses damping to the PI on omega_g
    dt = poles[:, -1]
    zeta_dt = -dt.real / np.abs(dt)
    ol = open_loop_drive_train_mode(params, 16.0)
    assert abs(ol.imag - 13.95) < 0.05 and 0.045 < -ol.real / abs(ol) < 0.055
    assert np.all(zeta_dt < 0.045) and np.all(zeta_dt > 0.02)
    # a first-order filter on the measured speed gives one more (real) pole
    assert elastic_closed_loop_poles(schedule, params, speed_filter_tau=0.5).shape == (len(schedule), 6)


# ----------------------------------------------------------------------------- in the loop
def _sim(controller, wind, **kw):
    from wtmrc.sim.simulator import simulate

    return simulate(controller, wind, **kw)


@pytest.mark.parametrize("v", [12.5, 16.0, 23.0])
@pytest.mark.parametrize(
    "options",
    [{}, {"schedule_on": "premise"}, {"torque_mode": "constant_power"}, {"speed_filter_tau": 0.2}],
    ids=["default", "premise", "constant-power", "filtered"],
)
def test_pi_holds_the_steady_state_at_constant_wind(params, schedule, v, options):
    from wtmrc.control.pi import PIBaseline

    ctrl = PIBaseline(schedule, params, **options)
    res = _sim(ctrl, v, duration=10.0)
    assert not res.diverged, res.message
    op = steady_state(Aerodynamics(params), v)
    np.testing.assert_allclose(res.rotor_speed, params.omega_r_rated, rtol=1e-10)
    np.testing.assert_allclose(res.pitch_deg, op.pitch_deg, atol=1e-8)
    np.testing.assert_allclose(res.generator_torque, params.T_g_rated, rtol=1e-10)


def test_pi_rejects_a_wind_step(params, schedule):
    from wtmrc.control.pi import PIBaseline
    from wtmrc.plant.wind import step_wind

    res = _sim(PIBaseline(schedule, params), step_wind([16.0, 17.0], [2.0], 40.0))
    assert not res.diverged
    assert res.rotor_speed.max() < 1.03 * params.omega_r_rated  # 1.5 % overspeed for a 1 m/s step
    assert abs(res.rotor_speed[-1] / params.omega_r_rated - 1) < 1e-4  # integral action
    assert res.pitch_deg[-1] == pytest.approx(steady_state(Aerodynamics(params), 17.0).pitch_deg, abs=1e-2)


def test_partial_load_fallback_prevents_the_stall(params, schedule):
    from wtmrc.control.pi import PIBaseline
    from wtmrc.plant.wind import step_wind

    lull = step_wind([13.0, 8.0], [2.0], 30.0)
    with_fallback = _sim(PIBaseline(schedule, params), lull)
    assert not with_fallback.diverged
    assert with_fallback.rotor_speed.min() > 0.7 * params.omega_r_rated
    assert with_fallback.generator_torque[-1] < 0.6 * params.T_g_rated
    without = _sim(PIBaseline(schedule, params, partial_load=False), lull)
    assert without.diverged and "tip-speed ratio" in without.message


def test_optimal_mode_constant_matches_the_report(params):
    from wtmrc.plant.operating_strategy import optimal_mode_constant

    # NREL report (Jonkman et al. 2009, sec. 7.4): 0.0255764 N m/rpm^2 with c_P = 0.482;
    # the table's c_P,max is 0.466, so K is about 0.466/0.482 of it (and lambda* differs a little).
    k_report = 0.0255764 / (2 * math.pi / 60) ** 2
    assert optimal_mode_constant(params) == pytest.approx(k_report, rel=0.08)


def test_controller_errors(params, schedule):
    from wtmrc.control.pi import PIBaseline

    with pytest.raises(ValueError, match="torque_mode"):
        PIBaseline(schedule, params, torque_mode="optimal")
    with pytest.raises(ValueError, match="schedule_on"):
        PIBaseline(schedule, params, schedule_on="rotor_speed")
    with pytest.raises(TypeError, match="schedule must be a PIGainSchedule, got dict"):
        PIBaseline({"kp": []}, params)
    with pytest.raises(ValueError, match="speed_filter_tau"):
        PIBaseline(schedule, params, speed_filter_tau=0.0)
    with pytest.raises(ValueError, match="beta_max"):
        PIBaseline(schedule, params, beta_max=-1.0)
    ctrl = PIBaseline(schedule, params)
    x0 = (params.omega_r_rated, params.omega_g_rated, 0.0, params.T_g_rated)
    with pytest.raises(ValueError, match="bumpless"):  # torque demand cannot equal u0
        ctrl.initial_state(x0, (0.1, 0.5 * params.T_g_rated), 16.0, (params.omega_r_rated, params.T_g_rated))


def test_tuned_classmethod_and_protocol(params):
    from wtmrc.control.pi import PIBaseline
    from wtmrc.control.protocol import Controller

    ctrl = PIBaseline.tuned(params, omega_n=0.5, zeta=0.8)
    assert isinstance(ctrl, Controller)
    assert ctrl.schedule.omega_n == 0.5 and ctrl.state_names == ("beta_I",)
    np.testing.assert_allclose(np.abs(ctrl.schedule.closed_loop_poles()), 0.5, rtol=1e-12)


def test_a_zeta_that_would_flip_the_sign_of_kp_is_refused(capsys):
    # issue 10, item 9: baseline --zeta 0.01 gave kp > 0 while the help says both gains are negative
    from wtmrc.cli import main

    with pytest.raises(ValueError, match=r"zeta = 0.01 with omega_n = 0.6 rad/s .* K_P would turn positive"):
        tune_pitch_pi(nrel5mw(), zeta=0.01)
    assert main(["baseline", "--zeta", "0.01"]) == 2
    assert "the smallest zeta for this omega_n is 0.4" in capsys.readouterr().err
    schedule = tune_pitch_pi(nrel5mw(), zeta=0.45)  # just above the bound: both gains negative
    assert np.all(schedule.kp < 0) and np.all(schedule.ki < 0)


def test_derated_torque_reference_is_the_operators_above_the_band_and_optimal_mode_below(params):
    from wtmrc.control.partial_load import DERATING_BAND, derated_torque_reference
    from wtmrc.plant.operating_strategy import optimal_mode_constant

    c2 = optimal_mode_constant(params) * params.omega_g_rated**2 / params.T_g_rated
    w_ref, T_ref = params.omega_g_rated, params.T_g_rated
    r_lo, r_hi = DERATING_BAND
    for r in (r_hi, 0.95, 1.0, 1.2):
        assert derated_torque_reference(r * w_ref, w_ref, T_ref, c2) == T_ref
    for r in (0.5, 0.8, r_lo):
        assert derated_torque_reference(r * w_ref, w_ref, T_ref, c2) == pytest.approx(T_ref * c2 * r * r, rel=1e-12)
    # continuous at both band edges and increasing with the speed through the band
    r = np.linspace(0.7, 1.0, 3001)
    T = np.array([derated_torque_reference(x * w_ref, w_ref, T_ref, c2) for x in r])
    assert np.all(np.diff(T) >= 0.0) and np.max(np.abs(np.diff(T))) < 2e-3 * T_ref  # no jump: 12 T_ref per unit r at most
    # a lower torque reference derates in proportion
    assert derated_torque_reference(0.87 * w_ref, w_ref, 0.5 * T_ref, c2) == pytest.approx(
        0.5 * derated_torque_reference(0.87 * w_ref, w_ref, T_ref, c2))
# --------------------------------------------------------------------------------------
# ROSCO's linear fit (issue 12): A and B fitted linearly in wind speed, and ROSCO's speed filter
# --------------------------------------------------------------------------------------


def test_linear_fit_schedule_is_roscos_rule_on_fitted_lines():
    from wtmrc.control.pi_tuning import pi_gains, tune_pitch_pi
    from wtmrc.plant.turbine import nrel5mw

    p = nrel5mw()
    exact = tune_pitch_pi(p)
    lin = tune_pitch_pi(p, fit="linear")
    assert exact.fit == "exact" and lin.fit == "linear"
    # the linearisation itself is the same; only the gains come from straight lines through it
    assert np.array_equal(exact.A, lin.A) and np.array_equal(exact.B_beta, lin.B_beta)
    v = exact.wind_speed
    X = np.column_stack([v, np.ones_like(v)])
    a_line = X @ np.linalg.lstsq(X, exact.A, rcond=None)[0]
    b_line = X @ np.linalg.lstsq(X, exact.B_beta, rcond=None)[0]
    kp, ki = pi_gains(a_line, b_line, p.n_G)
    assert np.allclose(lin.kp, kp, rtol=1e-9) and np.allclose(lin.ki, ki, rtol=1e-9)
    # exact schedule: the poles sit where asked at every point; the fit moves them, most near rated
    target = -0.7 * 0.6 + 1j * 0.6 * np.sqrt(1 - 0.49)
    assert np.allclose(exact.closed_loop_poles()[:, 1], target, atol=1e-9)
    err = np.abs(lin.closed_loop_poles()[:, 1] - target)
    assert err[0] > 0.1 and err[0] == err.max()  # measured: 12 m/s pole -0.31 +/- 0.39j
    assert np.median(err) < 0.03
    assert abs(lin.kp[0] / exact.kp[0] - 1.0) > 0.2  # K_P 27 % lower at 12 m/s


def test_named_baselines_old_names_unchanged_rosco_names_filtered():
    from wtmrc.study.registry import names, pi
    from wtmrc.control.pi_tuning import tune_pitch_pi
    from wtmrc.control.speed_filter import ROSCO_NREL5MW_CORNER
    from wtmrc.plant.turbine import nrel5mw

    p = nrel5mw()
    assert {"pi", "pi-cp", "pi-fl", "pi-rosco", "pi-rosco-exact"} <= set(names("pi"))
    exact = tune_pitch_pi(p)
    for name in ("pi", "pi-cp", "pi-fl"):
        c = pi(name, p)
        assert c.speed_filter_tau is None and c.schedule.fit == "exact"
        assert np.array_equal(c.schedule.kp, exact.kp)
    r = pi("pi-rosco", p)
    assert r.schedule.fit == "linear" and r.speed_filter_tau == pytest.approx(1.0 / ROSCO_NREL5MW_CORNER)
    e = pi("pi-rosco-exact", p)
    assert e.schedule.fit == "exact" and e.speed_filter_tau == r.speed_filter_tau
    assert r.with_speed_filter_tau(None).state_names == ("beta_I",) and r.state_names == ("beta_I", "omega_g_filtered")
    with pytest.raises(ValueError, match="fit must be one of .*'exact', 'linear'.* got 'quadratic'"):
        tune_pitch_pi(p, fit="quadratic")
    with pytest.raises(ValueError, match="fit='linear' needs at least 2 wind speeds, got 1"):
        tune_pitch_pi(p, wind_speeds=[16.0], fit="linear")


def test_rosco_pi_on_sensors_filters_the_measured_speed_once():
    from wtmrc.study.measured_runs import with_measurements
    from wtmrc.control.speed_filter import ROSCO_NREL5MW_CORNER

    w = with_measurements("pi-rosco", "estimated", seed=2)
    assert w.controller.speed_filter_tau is None and w.controller.schedule.fit == "linear"
    assert w.speed_filter is not None and w.speed_filter.corner == pytest.approx(ROSCO_NREL5MW_CORNER)
    from wtmrc.study import scenarios

    r = scenarios.turbulent(16.0, seed=2, duration=20.0, controller=w)
    ideal = scenarios.turbulent(16.0, seed=2, duration=20.0, controller="pi-rosco")
    assert not r.diverged and not ideal.diverged

    def speed_rms(res):
        return float(np.sqrt(np.mean((res.rotor_speed / res.rotor_speed[0] - 1.0) ** 2)))

    # ROSCO's discrete filter on the noisy samples regulates as its continuous twin on the exact speed
    assert speed_rms(r) == pytest.approx(speed_rms(ideal), rel=0.05)
