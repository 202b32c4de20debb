"""Tests of wtmrc.study: every metric on signals with a known exact answer.

Expected values are derived by hand from the definitions in the docstrings
(trapezoidal time averages, piecewise-linear signals, ASTM E1049-85 rainflow
rules); the derivations are given next to each test.
"""

from __future__ import annotations

import json
import math
from types import SimpleNamespace

import numpy as np
import pytest

from wtmrc.study import metrics as M


# --------------------------------------------------------------------------- rms_error
def test_rms_constant_error_on_nonuniform_grid():
    t = np.array([0.0, 0.01, 0.5, 3.0, 3.1, 10.0])
    assert M.rms_error(t, t * 0 + 2.5, np.zeros_like(t)) == pytest.approx(2.5, rel=1e-15)
    assert M.rms_error(t, t * 0 - 2.5, 0.0) == pytest.approx(2.5, rel=1e-15)


def test_rms_sine_over_whole_periods_is_amplitude_over_sqrt2():
    # The trapezoidal rule is exact for sin^2 on a uniform grid over whole periods.
    t = np.linspace(0.0, 4.0, 401)
    y = 1.0 + 0.3 * np.sin(2 * np.pi * t)
    assert M.rms_error(t, y, 1.0) == pytest.approx(0.3 / math.sqrt(2), rel=1e-12)


def test_rms_is_time_weighted_on_nonuniform_grid():
    # e = [0, 1, 1, 2] at t = [0, 0.1, 1, 3]: integral of e^2 by trapezoids
    # = 0.1*(0+1)/2 + 0.9*(1+1)/2 + 2*(1+4)/2 = 0.05 + 0.9 + 5 = 5.95 over 3 s.
    t = np.array([0.0, 0.1, 1.0, 3.0])
    e = np.array([0.0, 1.0, 1.0, 2.0])
    assert M.rms_error(t, e, 0.0) == pytest.approx(math.sqrt(5.95 / 3.0), rel=1e-14)


def test_rms_window_interpolates_at_the_ends():
    # e = t sampled at 0, 1, 2; window [0.5, 1.5]: samples 0.5, 1, 1.5 ->
    # 0.5*(0.25+1)/2 + 0.5*(1+2.25)/2 = 1.125 over 1 s.
    t = np.array([0.0, 1.0, 2.0])
    assert M.rms_error(t, t, 0.0, t_start=0.5, t_end=1.5) == pytest.approx(math.sqrt(1.125))


# --------------------------------------------------------------------------- means, std
def test_std_constant_sine_and_nonuniform():
    t = np.linspace(0.0, 3.0, 301)
    assert M.std(t, np.full_like(t, 7.0)) == 0.0
    assert M.std(t, 5.0 + 2.0 * np.cos(2 * np.pi * t)) == pytest.approx(2.0 / math.sqrt(2), rel=1e-12)
    # y = [0, 0, 2] at t = [0, 1, 1.5]: mean = (0.5*(0+2)/2)/1.5 = 1/3;
    # (y - 1/3)^2 = [1/9, 1/9, 25/9] -> integral 1*(2/9)/2 + 0.5*(26/9)/2 = 5/6,
    # variance = (5/6)/1.5 = 5/9.
    tn, yn = np.array([0.0, 1.0, 1.5]), np.array([0.0, 0.0, 2.0])
    assert M.time_mean(tn, yn) == pytest.approx(1.0 / 3.0)
    assert M.std(tn, yn) == pytest.approx(math.sqrt(5.0) / 3.0)


# --------------------------------------------------------------------------- extremes
def test_max_overshoot():
    y = np.array([0.0, 1.0, 3.0, 2.0])
    assert M.max_overshoot(y, 1.0) == 2.0
    assert M.max_overshoot(y, np.array([0.0, 0.0, 3.5, 1.0])) == 1.0
    assert M.max_overshoot(y, 10.0) == -7.0


def test_max_overspeed_absolute_and_relative():
    t = np.array([0.0, 1.0, 2.0])
    omega = np.array([1.0, 1.3, 1.2])
    over = M.max_overspeed(t, omega, 1.2)
    assert over.absolute == pytest.approx(0.1)
    assert over.relative == pytest.approx(0.1 / 1.2)
    absolute, relative = M.max_overspeed(t, omega, 1.2, t_start=1.5)  # 1.25 at t = 1.5
    assert absolute == pytest.approx(0.05) and relative == pytest.approx(0.05 / 1.2)
    assert M.max_overspeed(t, omega, 2.0).absolute == pytest.approx(-0.7)


def test_pitch_travel_and_peak_rate():
    t = np.array([0.0, 0.5, 1.0, 2.0])
    pitch = np.array([0.0, 0.1, 0.05, 0.2])
    assert M.pitch_travel(t, pitch) == pytest.approx(0.3)
    # slopes 0.2, -0.1, 0.15 rad/s
    assert M.peak_rate(t, pitch) == pytest.approx(0.2)
    # sine sampled at its peaks: travel = 4 A per period
    ts = np.linspace(0.0, 5.0, 2001)
    assert M.pitch_travel(ts, 0.1 * np.sin(2 * np.pi * ts)) == pytest.approx(4 * 0.1 * 5, rel=1e-12)
    # steepest chord of A sin(w t) on a grid through its zero: A sin(w dt) / dt
    dt = ts[1] - ts[0]
    expected = 0.1 * math.sin(2 * np.pi * dt) / dt
    assert M.peak_rate(ts, 0.1 * np.sin(2 * np.pi * ts)) == pytest.approx(expected, rel=1e-12)
    assert expected == pytest.approx(0.1 * 2 * np.pi, rel=(2 * np.pi * dt) ** 2 / 6)


# --------------------------------------------------------------------------- settling
def test_settling_time_of_a_ramp_is_exact():
    # 0 until t = 1, linear to 1 at t = 2, then 1: |y - 1| <= 0.02 from y = 0.98.
    t = np.array([0.0, 1.0, 2.0, 5.0])
    y = np.array([0.0, 0.0, 1.0, 1.0])
    assert M.settling_time(t, y, 1.0, 1.0) == pytest.approx(0.98)
    assert M.settling_time(t, y, 1.0, 1.0, tolerance=0.05, y_initial=0.0) == pytest.approx(0.95)


def test_settling_time_with_overshoot():
    # last sample outside the band: t = 3 (e = -0.1), next t = 4 (e = +0.01):
    # crossing of e = -0.02 at 3 + 0.08/0.11 s.
    t = np.arange(6.0)
    y = np.array([0.0, 0.0, 1.5, 0.9, 1.01, 1.0])
    assert M.settling_time(t, y, 1.0, 1.0) == pytest.approx(2.0 + 0.08 / 0.11)


def test_settling_time_first_order_is_tau_ln50():
    tau = 0.4
    t = np.linspace(0.0, 5.0, 50001)
    y = np.where(t < 1.0, 0.0, 1.0 - np.exp(-(t - 1.0) / tau))
    assert M.settling_time(t, y, 1.0, 1.0) == pytest.approx(tau * math.log(50.0), rel=1e-6)


def test_settling_time_never_settles_or_already_settled():
    t = np.linspace(0.0, 10.0, 1001)
    assert math.isnan(M.settling_time(t, np.sin(t), 0.0, 1.0, y_initial=0.0))
    assert M.settling_time(t, np.full_like(t, 1.0), 0.0, 1.0, y_initial=0.0) == 0.0


def test_step_settling_times_two_steps_first_order():
    tau = 0.5
    t = np.linspace(0.0, 12.0, 24001)
    ref = np.where(t < 2.0, 0.0, np.where(t < 6.0, 1.0, 3.0))
    # exact first-order response y' = (ref - y)/tau, y(0) = 0
    y1 = np.where(t < 2.0, 0.0, 1.0 - np.exp(-(t - 2.0) / tau))
    y6 = 1.0 - math.exp(-4.0 / tau)
    y = np.where(t < 6.0, y1, 3.0 - (3.0 - y6) * np.exp(-(t - 6.0) / tau))
    steps = M.step_settling_times(t, y, ref)
    assert [s for s, _ in steps] == pytest.approx([2.0, 6.0])
    # 2 %-band of the step size: |y - level| = dev0 exp(-s/tau) = 0.02 |step|
    assert steps[0][1] == pytest.approx(tau * math.log(50.0), rel=1e-5)
    assert steps[1][1] == pytest.approx(tau * math.log((3.0 - y6) / 0.04), rel=1e-5)


def test_step_settling_times_merges_runs_and_flags_unsettled():
    t = np.arange(10.0)
    ref = np.array([0, 0, 0.5, 1, 1, 1, 1, 5, 5, 5], dtype=float)  # 0 -> 1 over two samples
    y = np.array([0, 0, 0, 0.5, 0.99, 1, 1, 1, 2, 3], dtype=float)
    steps = M.step_settling_times(t, y, ref)
    assert len(steps) == 2
    # first step at t = 2 (first new sample), settles in 0.02 band: 0.5 -> 0.99
    # crossing y = 0.98 at 3 + 0.48/0.49 s.
    assert steps[0] == pytest.approx((2.0, 1.0 + 0.48 / 0.49))
    assert steps[1][0] == 7.0 and math.isnan(steps[1][1])
    assert M.step_settling_times(t, y, np.ones(10)) == []
    # a fine ramp is no step with the default threshold (1 % of the range) ...
    assert M.step_settling_times(np.arange(200.0), np.zeros(200), np.linspace(0, 1, 200)) == []
    # ... but with min_step = 0 its changing samples merge into one step
    assert len(M.step_settling_times(t, y, np.linspace(0.0, 1.0, 10), min_step=0.0)) == 1


# --------------------------------------------------------------------------- DEL
def test_del_cosine_whole_periods_is_exactly_the_range():
    # A cos(2 pi t) over N whole periods: reversals A, -A, ..., A (2N+1 points),
    # rainflow gives 2N half cycles of range 2A = N cycles; T = N s, f_eq = 1 Hz.
    A = 3.0
    for n in (1, 2, 7):
        t = np.linspace(0.0, n, 200 * n + 1)
        assert M.damage_equivalent_load(t, A * np.cos(2 * np.pi * t)) == pytest.approx(2 * A, rel=1e-12)


def test_del_sine_whole_periods_with_half_cycle_end_effects():
    # A sin(2 pi t) over N periods: reversals 0, A, -A, ..., A, -A, 0.
    # Rainflow: half cycle of range A (0 -> A), 2N - 1 half cycles of 2A,
    # half cycle of A (-A -> 0). Sum n S^m = (N - 1/2)(2A)^m + A^m, T = N:
    # DEL = 2A ((N - 1/2 + 2^-m) / N)^(1/m).
    A, m = 2.5, 4.0
    for n in (1, 3, 10):
        t = np.linspace(0.0, n, 400 * n + 1)
        expected = 2 * A * ((n - 0.5 + 2.0**-m) / n) ** (1 / m)
        assert M.damage_equivalent_load(t, A * np.sin(2 * np.pi * t), m=m) == pytest.approx(expected, rel=1e-12)
    # ... and converges to 2A for long records
    t = np.linspace(0.0, 1000.0, 40001)
    assert M.damage_equivalent_load(t, A * np.sin(2 * np.pi * t)) == pytest.approx(2 * A, rel=2e-4)


def test_del_scales_with_f_eq_and_m():
    # N cycles of range 2A in T = N / f0: DEL = 2A (f0 / f_eq)^(1/m)
    A, f0 = 1.0, 0.5
    t = np.linspace(0.0, 20.0, 4001)  # 10 periods of 2 s
    y = A * np.cos(2 * np.pi * f0 * t)
    assert M.damage_equivalent_load(t, y, f_eq=f0) == pytest.approx(2 * A, rel=1e-12)
    assert M.damage_equivalent_load(t, y, m=10.0, f_eq=1.0) == pytest.approx(2 * A * 0.5**0.1, rel=1e-12)


def test_del_constant_is_zero():
    t = np.linspace(0.0, 10.0, 11)
    assert M.damage_equivalent_load(t, np.full_like(t, 4.2e6)) == 0.0


def test_del_two_level_block_signal():
    # levels a, b, half period each, N = 6 periods of P = 10 s, ending at level a:
    # reversals a, b, ..., b, a -> N full cycles of range |b - a|, T = N P:
    # DEL = |b - a| (1 / (P f_eq))^(1/m).
    a, b, period, n = 1.0e6, 3.0e6, 10.0, 6
    k = np.arange(n * 100 + 1)  # 100 samples per period, dt = 0.1 s
    t = k * period / 100
    y = np.where((k % 100) < 50, a, b)
    assert y[-1] == a
    assert M.damage_equivalent_load(t, y) == pytest.approx((b - a) * 0.1**0.25, rel=1e-12)


def test_del_astm_e1049_rainflow_example():
    # The rainflow-counting example of ASTM E1049-85 (2011), 5.4.4:
    # -2, 1, -3, 5, -1, 3, -4, 4, -2 counts ranges 3 (0.5), 4 (1.5), 6 (0.5),
    # 8 (1.0), 9 (0.5) (re-derived by hand from the counting rules).
    y = np.array([-2, 1, -3, 5, -1, 3, -4, 4, -2], dtype=float)
    t = np.arange(9.0)  # T = 8 s
    damage = 0.5 * 3**4 + 1.5 * 4**4 + 0.5 * 6**4 + 1.0 * 8**4 + 0.5 * 9**4
    assert damage == 8449.0
    assert M.damage_equivalent_load(t, y) == pytest.approx((damage / 8.0) ** 0.25, rel=1e-14)


# --------------------------------------------------------------------------- decay
@pytest.mark.parametrize("zeta", [0.01, 0.05, 0.1, 0.3, 0.6])
def test_decay_recovers_damping_of_exact_damped_sinusoid(zeta):
    wn = 2 * np.pi * 1.3
    wd = wn * math.sqrt(1 - zeta**2)
    t = np.linspace(0.0, 80.0, 40001)
    y = np.exp(-zeta * wn * t) * np.cos(wd * t)
    est = M.oscillation_decay(t, y, 0.0)
    assert est.damping_ratio == pytest.approx(zeta, rel=1e-2)
    assert est.decay_ratio == pytest.approx(math.exp(-2 * np.pi * zeta / math.sqrt(1 - zeta**2)), rel=1e-3)
    assert est.damped_period == pytest.approx(2 * np.pi / wd, rel=1e-3)
    assert len(est.peak_times) == 3
    assert est.peak_deviations[0] < 0 < est.peak_deviations[1]  # alternating signs
    assert M.decay_ratio(t, y, 0.0) == est.decay_ratio


def test_decay_with_offset_event_time_and_coarse_sampling():
    zeta, wn = 0.05, 2 * np.pi
    wd = wn * math.sqrt(1 - zeta**2)
    t = np.arange(0.0, 100.0, 0.05)  # 20 samples per period, not commensurate with it
    s = np.clip(t - 10.0, 0.0, None)
    y = 0.3 + np.where(t < 10.0, 0.0, np.exp(-zeta * wn * s) * np.sin(wd * s + 0.4))
    est = M.oscillation_decay(t, y, 10.0)
    assert est.y_final == pytest.approx(0.3, abs=1e-6)
    assert est.damping_ratio == pytest.approx(zeta, rel=1e-2)
    two = M.oscillation_decay(t, y, 10.0, y_final=0.3, n_peaks=2)
    assert two.damping_ratio == pytest.approx(zeta, rel=1e-2)


def test_decay_without_oscillation_is_nan():
    t = np.linspace(0.0, 10.0, 1001)
    est = M.oscillation_decay(t, np.exp(-t), 0.0)
    assert math.isnan(est.decay_ratio) and math.isnan(est.damping_ratio)


def test_damping_from_log_decrement_inverts_definition():
    for zeta in (0.0, 0.02, 0.5, 0.9):
        delta = 2 * np.pi * zeta / math.sqrt(1 - zeta**2)
        assert M.damping_from_log_decrement(delta) == pytest.approx(zeta, abs=1e-15)


# --------------------------------------------------------------------------- compute_metrics
RATED = 12.1 * 2 * np.pi / 60  # NREL 5 MW rated rotor speed (Jonkman et al. 2009, Table 1-1)


def _record(**overrides):
    t = np.linspace(0.0, 100.0, 10001)
    tau = 0.3
    ref_q = np.where(t < 20.0, 4.0e4, np.where(t < 60.0, 4.3e4, 4.1e4))
    q = np.empty_like(t)
    q[t < 20.0] = 4.0e4
    m1 = (t >= 20.0) & (t < 60.0)
    q[m1] = 4.3e4 - 3.0e3 * np.exp(-(t[m1] - 20.0) / tau)
    q60 = 4.3e4 - 3.0e3 * math.exp(-40.0 / tau)
    m2 = t >= 60.0
    q[m2] = 4.1e4 + (q60 - 4.1e4) * np.exp(-(t[m2] - 60.0) / tau)
    zeta, wn = 0.08, 2 * np.pi * 1.7
    wd = wn * math.sqrt(1 - zeta**2)
    s = np.clip(t - 50.0, 0.0, None)
    rec = {
        "time": t,
        "rotor_speed": RATED + 0.05 * np.sin(2 * np.pi * t / 10.0),
        "rotor_speed_ref": np.full_like(t, RATED),
        "generator_torque": q,
        "generator_torque_ref": ref_q,
        "electrical_power": 5.0e6 + 1.0e5 * np.cos(2 * np.pi * t / 5.0),
        "pitch_deg": 10.0 + 2.0 * np.sin(2 * np.pi * t / 20.0),
        "shaft_torque": 4.0e6 + 2.0e5 * np.cos(2 * np.pi * t),
        "torsion_angle": 0.01 + np.where(t < 50.0, 0.0, 1e-3 * np.exp(-zeta * wn * s) * np.sin(wd * s)),
        "diverged": False,
    }
    rec.update(overrides)
    return rec


def test_compute_metrics_known_values():
    rec = _record()
    res = M.compute_metrics(rec, RATED, t_event=50.0)
    assert res.rotor_speed_rms_error == pytest.approx(0.05 / math.sqrt(2), rel=1e-12)
    assert res.max_overspeed == pytest.approx(0.05, rel=1e-12)
    assert res.max_overspeed_relative == pytest.approx(0.05 / RATED, rel=1e-12)
    assert res.generator_torque_rms_error == M.rms_error(rec["time"], rec["generator_torque"], rec["generator_torque_ref"])
    assert [s for s, _ in res.torque_settling_times] == pytest.approx([20.0, 60.0])
    assert res.torque_settling_times[0][1] == pytest.approx(0.3 * math.log(50.0), rel=2e-3)
    assert res.torque_settling_time_mean == pytest.approx(0.3 * math.log(50.0), rel=2e-3)
    assert res.electrical_power_std == pytest.approx(1.0e5 / math.sqrt(2), rel=1e-12)
    assert res.pitch_travel_deg == pytest.approx(4 * 2.0 * 5, rel=1e-12)
    assert res.peak_pitch_rate_deg_s == pytest.approx(2.0 * 2 * np.pi / 20.0, rel=1e-5)
    assert res.shaft_torque_std == pytest.approx(2.0e5 / math.sqrt(2), rel=1e-12)
    assert res.shaft_torque_del == pytest.approx(4.0e5, rel=1e-12)
    assert res.torsion_damping_ratio == pytest.approx(0.08, rel=1e-2)
    table = res.to_dict()
    assert list(table) == list(M.METRIC_UNITS)
    assert table["n_torque_steps"] == 2
    json.dumps(res.to_dict(include_lists=True))
    with pytest.raises(AttributeError):
        res.max_overspeed = 0.0  # frozen


def test_compute_metrics_attribute_record_and_window():
    rec = _record()
    rec.pop("torsion_angle")
    res = M.compute_metrics(SimpleNamespace(**rec), RATED, t_start=30.0, t_end=90.0)
    assert res.torsion_decay_ratio is None and res.torsion_damping_ratio is None
    assert [s for s, _ in res.torque_settling_times] == pytest.approx([60.0])
    assert res.shaft_torque_del == pytest.approx(4.0e5, rel=1e-12)  # 60 whole periods
    assert res.pitch_travel_deg == pytest.approx(4 * 2.0 * 3, rel=1e-12)


# --------------------------------------------------------------------------- errors
def test_compute_metrics_refuses_diverged_runs():
    with pytest.raises(ValueError, match=r"diverged at t = 42\.5 s"):
        M.compute_metrics(_record(diverged=True, diverged_at=42.5), RATED)
    with pytest.raises(ValueError, match=r"diverged at t = 100 s"):
        M.compute_metrics(SimpleNamespace(**_record(diverged=np.True_)), RATED)


def test_compute_metrics_bad_records():
    with pytest.raises(ValueError, match=r"missing the key 'shaft_torque'"):
        rec = _record()
        del rec["shaft_torque"]
        M.compute_metrics(rec, RATED)
    with pytest.raises(ValueError, match=r"result_like\['pitch_deg'\] must have the length .* got length 10"):
        M.compute_metrics(_record(pitch_deg=np.zeros(10)), RATED)
    bad = _record()["rotor_speed"].copy()
    bad[7] = np.nan
    with pytest.raises(ValueError, match=r"result_like\['rotor_speed'\] must contain only finite"):
        M.compute_metrics(_record(rotor_speed=bad), RATED)
    t = _record()["time"].copy()
    t[5] = t[4]
    with pytest.raises(ValueError, match=r"result_like\['time'\] must be strictly increasing"):
        M.compute_metrics(_record(time=t), RATED)
    with pytest.raises(ValueError, match=r"rated_rotor_speed must be > 0, got -1"):
        M.compute_metrics(_record(), -1.0)
    rec = _record()
    del rec["torsion_angle"]
    with pytest.raises(ValueError, match=r"t_event needs result_like\['torsion_angle'\]"):
        M.compute_metrics(rec, RATED, t_event=50.0)
    with pytest.raises(ValueError, match=r"t_event must lie in the window"):
        M.compute_metrics(_record(), RATED, t_start=60.0, t_event=50.0)


T3 = np.array([0.0, 1.0, 2.0])
Y3 = np.array([1.0, 2.0, 3.0])


@pytest.mark.parametrize(
    "call, pattern",
    [
        (lambda: M.rms_error(T3, Y3, np.zeros(2)), r"y_ref must have length 3, got length 2"),
        (lambda: M.rms_error(T3, np.zeros(4), Y3), r"y must have length 3, got length 4"),
        (lambda: M.rms_error([0.0, 2.0, 1.0], Y3, Y3), r"t must be strictly increasing"),
        (lambda: M.rms_error(T3, [1.0, np.nan, 2.0], Y3), r"y must contain only finite numbers"),
        (lambda: M.rms_error(T3, Y3, Y3, t_start=1.0, t_end=1.0), r"window .* is empty"),
        (lambda: M.rms_error(T3, Y3, Y3, t_start=-1.0), r"t_start must lie in the record"),
        (lambda: M.rms_error(T3, Y3, Y3, t_end=3.0), r"t_end must lie in the record"),
        (lambda: M.rms_error([0.0], [1.0], [1.0]), r"t needs at least 2 values"),
        (lambda: M.std(T3, Y3, t_start=2.0, t_end=0.5), r"window .* is empty"),
        (lambda: M.max_overshoot([], 1.0), r"y must contain at least one sample"),
        (lambda: M.max_overshoot(Y3, np.zeros(2)), r"y_ref must have length 3"),
        (lambda: M.max_overspeed(T3, Y3, 0.0), r"omega_rated must be > 0, got 0.0"),
        (lambda: M.max_overspeed(T3, [1.0, np.inf, 1.0], 1.0), r"omega must contain only finite"),
        (lambda: M.pitch_travel(T3, Y3[:2]), r"pitch must have length 3"),
        (lambda: M.peak_rate([0.0, 0.0, 1.0], Y3), r"t must be strictly increasing"),
        (lambda: M.damage_equivalent_load(T3, Y3, m=0.0), r"m must be > 0, got 0.0"),
        (lambda: M.damage_equivalent_load(T3, Y3, m=-4.0), r"m must be > 0, got -4.0"),
        (lambda: M.damage_equivalent_load(T3, Y3, f_eq=0.0), r"f_eq must be > 0, got 0.0"),
        (lambda: M.damage_equivalent_load(T3, Y3, f_eq=-1.0), r"f_eq must be > 0"),
        (lambda: M.damage_equivalent_load(T3, [0.0, np.nan, 1.0]), r"load must contain only finite"),
        (lambda: M.damage_equivalent_load(T3, Y3, t_start=1.5, t_end=1.5), r"window .* is empty"),
        (lambda: M.settling_time(T3, Y3, 0.0, 3.0, tolerance=0.0), r"tolerance must lie in \(0, 1\)"),
        (lambda: M.settling_time(T3, Y3, 0.0, 3.0, tolerance=1.0), r"tolerance must lie in \(0, 1\)"),
        (lambda: M.settling_time(T3, Y3, 2.0, 3.0), r"t_step must lie in \[0, 2\) s"),
        (lambda: M.settling_time(T3, Y3, 0.0, 1.0), r"y_initial must differ from y_final"),
        (lambda: M.settling_time(T3, Y3, 0.0, np.nan), r"y_final must be a finite number"),
        (lambda: M.settling_time(T3, Y3, 0.0, 3.0, t_end=5.0), r"t_end must lie in the record"),
        (lambda: M.step_settling_times(T3, Y3, Y3[:2]), r"y_ref must have length 3"),
        (lambda: M.step_settling_times(T3, Y3, Y3, min_step=-1.0), r"min_step must be >= 0"),
        (lambda: M.oscillation_decay(T3, Y3, None), r"t_start is missing"),
        (lambda: M.oscillation_decay(T3, Y3, 5.0), r"t_start must lie in the record"),
        (lambda: M.oscillation_decay(T3, Y3, 0.0, final_fraction=0.0), r"final_fraction must lie in \(0, 1\]"),
        (lambda: M.oscillation_decay(T3, Y3, 0.0, n_peaks=1), r"n_peaks must be an integer >= 2, got 1"),
        (lambda: M.decay_ratio(T3, Y3, 0.0, n_peaks=2.5), r"n_peaks must be an integer >= 2"),
        (lambda: M.damping_from_log_decrement(-0.1), r"delta must be >= 0"),
    ],
)
def test_bad_input_raises_value_error_naming_the_parameter(call, pattern):
    with pytest.raises(ValueError, match=pattern):
        call()
