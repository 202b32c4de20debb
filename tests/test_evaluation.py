"""Tests of wtmrc.study: each summary on synthetic runs whose answer is known.

The runs are :class:`wtmrc.sim.SimulationResult` objects built here from chosen
signals (no simulation): an error of known RMS outside the settle windows, a
first-order step of known time constant, a damped sinusoid of known frequency and
damping, a pitch that crosses the c_Q ridge at a known time. The file runs in about a
second; the scenarios themselves are tested in test_scenarios.py.
"""

import math

import numpy as np
import pytest

from _sim_helpers import lqr_gains
from wtmrc.study import evaluation, scenarios
from wtmrc.design.mrc import augment
from wtmrc.plant.models import DriveTrainActuatorModel
from wtmrc.sim.simulator import COLUMNS, SimulationResult
from wtmrc.plant.ts import TSModel
from wtmrc.plant.turbine import Aerodynamics, nrel5mw

P = nrel5mw()


def result(t, *, diverged=False, message="ok", info=None, **columns) -> SimulationResult:
    """A run with the given columns (SI, arrays or constants); the others at rated values."""
    t = np.asarray(t, dtype=float)
    rated = {
        "wind_speed": 16.0, "premise": 16.0, "rotor_speed": P.omega_r_rated, "generator_speed": P.omega_g_rated,
        "generator_torque": P.T_g_rated, "generator_torque_ref": P.T_g_rated,
        "generator_torque_ref_model": P.T_g_rated, "generator_torque_demand": P.T_g_rated,
        "rotor_speed_ref": P.omega_r_rated, "rotor_speed_ref_model": P.omega_r_rated, "pitch_deg": 10.0,
        "pitch_command_deg": 10.0, "rotor_torque": P.rotor_torque_rated, "tip_speed_ratio": 7.0,
        "shaft_torque": P.n_G * P.T_g_rated, "electrical_power": P.P_el_rated, "torsion_angle": 0.0,
    }
    data = {"time": t}
    for name in COLUMNS[1:]:
        value = columns.pop(name, rated[name])
        data[name] = np.broadcast_to(np.asarray(value, dtype=float), t.shape).copy()
    assert not columns, f"unknown columns {sorted(columns)}"
    return SimulationResult(data, diverged=diverged, diverged_at=t[-1] if diverged else None, message=message,
                            final_state={}, info=info or {})


# ---------------------------------------------------------------------------------- turbulent
def stepped_run(error_outside=0.02, error_inside=0.5, settle=3.0):
    """Torque reference steps at 10 and 20 s; the torque error is ``error_inside`` p.u. within
    ``settle`` s after each step and ``error_outside`` p.u. elsewhere."""
    t = np.arange(0.0, 40.0, 0.01)
    ref = np.where(t < 10.0, 1.0, np.where(t < 20.0, 0.5, 0.6)) * P.T_g_rated
    in_window = ((t >= 10.0) & (t < 10.0 + settle)) | ((t >= 20.0) & (t < 20.0 + settle))
    err = np.where(in_window, error_inside, error_outside) * P.T_g_rated
    return t, result(t, generator_torque=ref + err, generator_torque_ref=ref, generator_torque_ref_model=ref)


def test_turbulent_settled_rms_leaves_out_the_settle_window_after_each_step():
    t, r = stepped_run()
    row, = evaluation.turbulent_summary({16.0: r}, P)
    assert row["wind_speed"] == 16.0 and row["diverged"] is False
    assert row["torque_rms_error_settled"] == pytest.approx(0.02, rel=1e-12)
    # the whole record: 6 s of 0.5 p.u. in 40 s (trapezoidal rule: within one sample)
    assert row["torque_rms_error"] == pytest.approx(math.sqrt((6.0 * 0.5**2 + 34.0 * 0.02**2) / 40.0), rel=2e-3)
    assert row["torque_max_error"] == pytest.approx(0.5)


def test_turbulent_settle_window_length_is_honoured():
    _, r = stepped_run(settle=3.0)
    row, = evaluation.turbulent_summary({16.0: r}, P, settle=1.0)
    # 2 s of each 3 s window now count: mean of squares over the kept 38 s
    assert row["torque_rms_error_settled"] == pytest.approx(math.sqrt((4.0 * 0.5**2 + 34.0 * 0.02**2) / 38.0),
                                                            rel=1e-3)


def test_turbulent_speed_rms_range_and_fine_pitch_share():
    t = np.arange(0.0, 20.0, 0.001)
    speed = P.omega_r_rated * (1.0 + 0.03 * np.sin(2 * np.pi * 0.5 * t))
    pitch = np.where(t < 5.0, 0.0, 4.0)        # at beta_min = 0 deg for a quarter of the time
    row, = evaluation.turbulent_summary({14.0: result(t, rotor_speed=speed, generator_speed=P.n_G * speed,
                                                      pitch_deg=pitch)}, P)
    assert row["speed_rms_error"] == pytest.approx(0.03 / math.sqrt(2), rel=1e-4)  # whole periods
    assert row["speed_max"] == pytest.approx(1.03, abs=1e-6) and row["speed_min"] == pytest.approx(0.97, abs=1e-6)
    assert row["fine_pitch_share"] == pytest.approx(0.25, abs=1e-3)
    assert row["pitch_min_deg"] == 0.0


def test_power_from_speed_splits_the_power_variance_between_its_factors():
    t = np.arange(0.0, 20.0, 0.01)
    wobble = 1.0 + 0.02 * np.sin(2 * np.pi * 0.3 * t)
    only_speed = result(t, generator_speed=P.omega_g_rated * wobble)
    only_torque = result(t, generator_torque=P.T_g_rated * wobble)
    both = result(t, generator_speed=P.omega_g_rated * wobble, generator_torque=P.T_g_rated * wobble)
    rows = evaluation.turbulent_summary({1.0: only_speed, 2.0: only_torque, 3.0: both}, P)
    share = {r["wind_speed"]: r["power_from_speed"] for r in rows}
    assert share[1.0] == pytest.approx(1.0) and share[2.0] == pytest.approx(0.0)
    assert share[3.0] == pytest.approx(0.5)
    steady, = evaluation.turbulent_summary({4.0: result(t)}, P)
    assert math.isnan(steady["power_from_speed"])               # constant power: no deviation to explain


# ---------------------------------------------------------------------------------- gust
def test_gust_summary_finds_the_dip_before_the_peak_and_the_first_fine_pitch():
    t = np.arange(0.0, 20.0, 0.01)
    # dip at 3 s, peak at 6 s, a deeper dip at 12 s (after the peak: not the gust's first dip)
    wind = 14.0 - 1.0 * np.exp(-((t - 3.0) / 0.5) ** 2) + 6.0 * np.exp(-((t - 6.0) / 1.0) ** 2) \
        - 3.0 * np.exp(-((t - 12.0) / 0.5) ** 2)
    pitch = np.where((t >= 4.0) & (t < 5.0), 0.0, 8.0)
    torque = P.T_g_rated * (1.0 + 0.02 * np.sin(t))
    row, = evaluation.gust_summary({14.0: result(t, wind_speed=wind, pitch_deg=pitch, generator_torque=torque)}, P)
    assert row["t_wind_min"] == pytest.approx(3.0, abs=0.011)
    assert row["t_wind_max"] == pytest.approx(6.0, abs=0.011)
    assert row["wind_min"] == pytest.approx(11.0, abs=1e-3)     # the later dip is the minimum of the series
    assert row["t_fine_pitch"] == pytest.approx(4.0, abs=1e-9)
    assert row["torque_min"] == pytest.approx(0.98, abs=1e-4) and row["torque_max"] == pytest.approx(1.02, abs=1e-4)


def test_gust_summary_without_fine_pitch_says_none():
    t = np.arange(0.0, 5.0, 0.01)
    row, = evaluation.gust_summary({16.0: result(t, wind_speed=16.0 + np.sin(t))}, P)
    assert row["t_fine_pitch"] is None and row["pitch_min_deg"] == 10.0


# ---------------------------------------------------------------------------------- drive train
def ringing(t, t0, f_hz=2.2, zeta=0.05, amp=5.0e4):
    """``n_G^-1 T_shaft - T_g``: a damped sinusoid after ``t0`` (N m)."""
    wd = 2 * np.pi * f_hz
    wn = wd / math.sqrt(1 - zeta**2)
    s = np.clip(t - t0, 0.0, None)
    return np.where(t >= t0, amp * np.exp(-zeta * wn * s) * np.sin(wd * s), 0.0)


def test_drive_train_oscillation_of_a_known_damped_sinusoid():
    t = np.arange(0.0, 6.0, 0.0005)
    r = result(t, shaft_torque=P.n_G * (P.T_g_rated + ringing(t, 1.0)))
    d = evaluation.drive_train_oscillation(r, 1.0, 5.0, P)
    assert d["frequency_hz"] == pytest.approx(2.2, rel=1e-2)
    assert d["damping_ratio"] == pytest.approx(0.05, rel=5e-2)
    assert 0.0 < d["first_peak"] <= 5.0e4


def test_frt_summary_on_a_fault_with_a_known_torque_decay():
    t = np.arange(0.0, 8.0, 0.001)
    t0, t1, tau = 2.0, 2.15, 0.025
    pu = np.where((t >= t0) & (t < t1), np.exp(-(t - t0) / tau), 1.0)
    r = result(t, generator_torque=pu * P.T_g_rated, generator_torque_ref_model=pu * P.T_g_rated,
               generator_torque_demand=(pu - 0.1) * P.T_g_rated,
               shaft_torque=P.n_G * (pu * P.T_g_rated + ringing(t, t1)),
               info={"grid_faults": [(t0, t1, "lift-limits")]})
    s = evaluation.frt_summary(r, P)
    assert (s["fault_start"], s["fault_end"], s["mode"]) == (t0, t1, "lift-limits")
    k_end = int(np.searchsorted(t, t1)) - 1                    # the last sample inside the fault
    assert s["torque_at_fault_end"] == pytest.approx(math.exp(-(t[k_end] - t0) / tau))
    assert s["torque_at_fault_end"] < 0.01
    assert s["t_torque_zero"] == pytest.approx(tau * math.log(100.0), abs=1.5e-3)
    assert s["demand_min"] == pytest.approx(s["torque_min"] - 0.1)
    assert s["frequency_hz"] == pytest.approx(2.2, rel=2e-2) and s["damping_ratio"] == pytest.approx(0.05, rel=0.1)


# ---------------------------------------------------------------------------------- simultaneous
def test_simultaneous_t90_of_known_first_order_steps():
    t = np.arange(0.0, 90.0, 0.001)
    tau_t, tau_s = 0.4, 2.0

    def first_order(tau):
        after = (t >= 10.0) & (t < 50.0)
        return np.where(after, 1.0 - 0.1 * (1.0 - np.exp(-(t - 10.0) / tau)), 1.0)

    torque, speed = first_order(tau_t), first_order(tau_s)
    r = result(t, generator_torque=torque * P.T_g_rated, generator_speed=speed * P.omega_g_rated,
               electrical_power=torque * speed * P.P_el_rated, pitch_deg=np.where(t < 10.0, 5.0, 7.0))
    s = evaluation.simultaneous_summary(r, P)
    assert s["t90_torque"] == pytest.approx(tau_t * math.log(10.0), abs=2e-3)
    assert s["t90_speed"] == pytest.approx(tau_s * math.log(10.0), abs=2e-3)
    assert s["power_before"] == pytest.approx(1.0) and s["power_changed"] == pytest.approx(0.81, abs=1e-6)
    assert s["power_drop"] == pytest.approx(0.19, abs=1e-6)
    assert s["torque_min"] == pytest.approx(0.9, abs=1e-6)
    assert s["pitch_change_deg"] == pytest.approx(2.0)


# ---------------------------------------------------------------------------------- speed increase
def test_speed_increase_summary_finds_the_ridge_crossing():
    aero = Aerodynamics(P)
    t = np.arange(0.0, 10.0, 0.01)
    tsr = np.full(t.shape, 4.0)                                  # low TSR: the ridge at about 5 deg
    ridge = math.degrees(aero.performance.ridge_pitch(4.0))
    assert ridge > 2.0
    pitch = np.where(t < 4.0, ridge + 2.0, np.where(t < 8.0, ridge - 1.0, 0.0))
    speed = P.omega_r_rated * (0.5 + 0.2 * np.exp(-((t - 6.0) / 1.0) ** 2))
    r = result(t, tip_speed_ratio=tsr, pitch_deg=pitch, pitch_command_deg=pitch - 50.0, rotor_speed=speed,
               rotor_torque=P.rotor_torque_rated * (1.0 + 0.3 * np.exp(-((t - 3.0) / 0.5) ** 2)),
               diverged=True, message="left the table")
    s = evaluation.speed_increase_summary(r, aero)
    assert s["diverged"] is True and s["message"] == "left the table" and s["end"] == pytest.approx(t[-1])
    assert s["t_ridge"] == pytest.approx(4.0, abs=1e-9)
    assert s["t_fine_pitch"] == pytest.approx(8.0, abs=1e-9)
    assert s["t_speed_max"] == pytest.approx(6.0, abs=0.011) and s["speed_max"] == pytest.approx(0.7, abs=1e-4)
    assert s["speed_start"] == pytest.approx(0.5, abs=1e-6)
    assert s["rotor_torque_max"] == pytest.approx(1.3, abs=1e-4)
    assert s["pitch_command_min_deg"] == pytest.approx(-50.0)


# ---------------------------------------------------------------------------------- linear mode
def test_linear_drive_train_mode_is_the_closed_loop_torsion_mode_of_the_nearest_rule():
    gains = lqr_gains()
    mode = evaluation.linear_drive_train_mode(gains, 15.2, P)
    assert mode["rule"] == 16.0
    i = list(gains.rules).index(16.0)
    aug = augment(TSModel.from_model(DriveTrainActuatorModel(P), [16.0]), gains.reference)
    ev = np.linalg.eigvals(aug.A_bar[0] - aug.B_bar[0] @ gains.K[i])
    top = ev[np.argmax(ev.imag)]
    assert mode["frequency_hz"] == pytest.approx(top.imag / (2 * math.pi))
    assert mode["damping_ratio"] == pytest.approx(-top.real / abs(top))
    assert 1.5 < mode["frequency_hz"] < 3.0 and 0.0 < mode["damping_ratio"] < 1.0   # the ~2.2 Hz torsion mode


# ---------------------------------------------------------------------------------- scores
def test_model_following_scores_apply_each_target():
    turb = [{"wind_speed": 12.0, "torque_rms_error_settled": 0.005},
            {"wind_speed": 18.0, "torque_rms_error_settled": 0.02}]
    gusts = [{"torque_min": 0.98, "torque_max": 1.01}, {"torque_min": 0.99, "torque_max": 1.02}]
    rows = evaluation.model_following_scores(turb, gusts, {"t90_torque": None, "power_drop": 0.21},
                                             {"torque_at_fault_end": 0.04})
    got = {(r["scenario"], r["quantity"]): (r["value"], r["met"]) for r in rows}
    assert len(rows) == len(turb) + 4
    q_turb = evaluation.MODEL_FOLLOWING_TARGETS[0][1]
    assert got[("turbulent 12 m/s", q_turb)] == (0.005, True)
    assert got[("turbulent 18 m/s", q_turb)] == (0.02, False)
    assert got[("gust", evaluation.MODEL_FOLLOWING_TARGETS[2][1])] == ((0.98, 1.02), True)
    assert got[("simultaneous", "torque t90")] == (math.inf, False)        # never reached
    assert got[("simultaneous", "power drop")] == (0.21, True)
    assert got[("frt", evaluation.MODEL_FOLLOWING_TARGETS[5][1])] == (0.04, True)
    assert all(r["unit"] in ("p.u.", "s") and r["target"] for r in rows)


def test_model_following_scores_the_speed_against_the_first_reproduction():
    turb = [{"wind_speed": 12.0, "torque_rms_error_settled": 0.005, "speed_rms_error": 0.05},
            {"wind_speed": 14.0, "torque_rms_error_settled": 0.005, "speed_rms_error": 0.036}]
    first = [{"wind_speed": 12.0, "speed_rms_error": 0.085}, {"wind_speed": 14.0, "speed_rms_error": 0.032}]
    args = ([{"torque_min": 0.98, "torque_max": 1.01}], {"t90_torque": 0.9, "power_drop": 0.2},
            {"torque_at_fault_end": 0.0})
    rows = evaluation.model_following_scores(turb, *args, speed_baseline_rows=first)
    q = evaluation.MODEL_FOLLOWING_TARGETS[1][1]
    got = {r["scenario"]: (r["value"], r["met"]) for r in rows if r["quantity"] == q}
    assert got["turbulent 12 m/s"] == (pytest.approx(0.05 / 0.085), True)
    assert got["turbulent 14 m/s"] == (pytest.approx(0.036 / 0.032), False)      # 12.5 % worse: missed
    assert len(rows) == 2 * len(turb) + 4
    with pytest.raises(ValueError, match="speed_baseline_rows has no run at 14 m/s"):
        evaluation.model_following_scores(turb, *args, speed_baseline_rows=first[:1])


def test_scenarios_keeps_the_moved_names():
    for name in ("turbulent_summary", "gust_summary", "frt_summary", "simultaneous_summary",
                 "speed_increase_summary", "drive_train_oscillation", "MODEL_FOLLOWING_TARGETS"):
        assert getattr(scenarios, name) is getattr(evaluation, name)
    gains = lqr_gains()
    assert scenarios.linear_drive_train_mode(gains, 16.0, P) == evaluation.linear_drive_train_mode(gains, 16.0, P)
