"""The chapter "Tower and blades"'s computations on synthetic runs (no OpenFAST needed)."""

from types import SimpleNamespace

import numpy as np
import pytest

from wtmrc.plant.turbine import nrel5mw
from wtmrc.report import openfast_comparison as oc
from wtmrc.report import tables

P = nrel5mw()


def _run(dt, *, pitch_amp=0.0, pitch_hz=0.3, speed_pu=1.0, torque_pu=1.0, tower_hz=0.32, t_end=100.0):
    t = np.arange(0.0, t_end + dt / 2, dt)
    ones = np.ones_like(t)
    return SimpleNamespace(
        time=t, rotor_speed=speed_pu * P.omega_r_rated * ones, generator_speed=speed_pu * P.omega_g_rated * ones,
        rotor_average_wind_speed=16.0 + np.sin(2 * np.pi * 0.1 * t), pitch_deg=10.0 + pitch_amp * np.sin(2 * np.pi * pitch_hz * t),
        electrical_power=P.P_el_rated * ones, generator_torque=torque_pu * P.T_g_rated * ones,
        generator_torque_ref_model=P.T_g_rated * ones, shaft_torque=4e6 * ones,
        tower_base_fa_moment=5e7 * np.sin(2 * np.pi * tower_hz * t), blade_root_flap_moment=1e7 * ones)


def test_load_rows_of_a_run_at_rated_and_a_pitch_sinusoid():
    of = {("mrc-2dof", 16.0): _run(0.01, pitch_amp=2.0)}
    three = {("mrc-2dof", 16.0): _run(0.02, pitch_amp=1.0)}
    rows = oc.load_rows(of, three)
    assert [r["plant"] for r in rows] == ["OpenFAST", "3-DOF"]
    a, b = rows
    assert a["max_overspeed_pct"] == pytest.approx(0.0, abs=1e-9) and a["rms_speed_error_pct"] == pytest.approx(0.0, abs=1e-9)
    # 0.3 Hz x 90 s: 27 periods of 4 * amplitude each
    assert a["pitch_travel_deg"] == pytest.approx(27 * 8.0, rel=0.01)
    assert b["pitch_travel_deg"] == pytest.approx(27 * 4.0, rel=0.01)
    # 0.32 x 90 cycles of range 100 MN m in 90 s, m = 4, 1 Hz: DEL = 100 (0.32)^(1/4) MN m
    assert a["del_tower_base_fa_mnm"] == pytest.approx(100.0 * 0.32**0.25, rel=0.02)
    assert np.isnan(b["del_tower_base_fa_mnm"]) and np.isnan(b["del_blade_root_flap_mnm"])
    text = getattr(tables.openfast_del_table(rows), "data", "")
    assert "no tower" in text
    assert "pitch travel" in getattr(tables.openfast_regulation_table(rows), "data", "")


def test_differences_and_bands_find_what_was_put_in():
    of = {("rosco", 14.0): _run(0.01, pitch_amp=2.0, pitch_hz=0.35, speed_pu=1.02)}
    three = {("rosco", 14.0): _run(0.02, pitch_amp=1.0, pitch_hz=0.35)}
    (d,) = oc.difference_rows(of, three)
    assert d["rotor_speed_pct"] == pytest.approx(2.0, rel=1e-6)
    assert d["pitch_deg"] == pytest.approx(1.0 / np.sqrt(2.0), rel=0.02)
    (b,) = oc.pitch_band_rows(of, three)
    assert 0.27 < b["tower_hz"] < 0.37
    assert b["openfast_0.25_0.45"] == pytest.approx(2.0, rel=0.1)      # a sinusoid's variance A^2 / 2
    assert b["three_dof_0.25_0.45"] == pytest.approx(0.5, rel=0.1)
    assert b["openfast_0_0.1"] < 0.05 and b["openfast_0.45_3"] < 0.05
    text = getattr(tables.pitch_band_table([b]), "data", "")
    assert text.count("| rosco |") == 2 and "0.25-0.45 Hz" in text


def test_torque_following_leaves_out_the_steps():
    of = {("mrc-2dof", 16.0): _run(0.01, torque_pu=1.01), ("rosco", 16.0): _run(0.01)}
    three = {("mrc-2dof", 16.0): _run(0.02), ("reference model", 16.0): _run(0.02)}
    (row,) = oc.torque_following_rows(of, three)
    assert row["openfast_rms_pu"] == pytest.approx(0.01, rel=1e-6) and row["three_dof_rms_pu"] == pytest.approx(0.0)
    assert row["openfast_max_overspeed_pct"] == pytest.approx(0.0, abs=1e-9)
    assert row["derated_pct"] == 0.0 and row["openfast_rms_full_load_pu"] == pytest.approx(0.01, rel=1e-6)
    assert "derating" in getattr(tables.torque_following_table([row]), "data", "")


def test_torque_following_separates_the_derating():
    # the OpenFAST run is slow (0.8 p.u.: inside the derating) from 30 to 50 s, with a torque error there only
    slow = _run(0.01)
    inside = (slow.time >= 30.0) & (slow.time < 50.0)
    slow.generator_speed = np.where(inside, 0.8, 1.0) * P.omega_g_rated
    slow.generator_torque = np.where(inside, 0.9, 1.0) * P.T_g_rated
    (row,) = oc.torque_following_rows({("mrc-2dof", 12.0): slow},
                                      {("mrc-2dof", 12.0): _run(0.02), ("reference model", 12.0): _run(0.02)})
    kept = 90.0 - 6 * oc.T_AFTER_STEP          # after T_SKIP, the 3 s after each of the six steps left out
    in_kept = 20.0 - oc.T_AFTER_STEP * 2       # the steps at 30 and 40 s fall inside
    assert row["derated_pct"] == pytest.approx(100.0 * in_kept / kept, rel=0.01)
    assert row["openfast_rms_full_load_pu"] == pytest.approx(0.0, abs=1e-12)
    assert row["openfast_rms_pu"] == pytest.approx(0.1 * np.sqrt(in_kept / kept), rel=0.01)


def test_paired_seed_rows_give_the_paired_interval():
    rows = []
    for seed, (a, b) in enumerate([(5.0, 7.0), (6.0, 8.5), (5.5, 7.5)], start=1):
        for c, x in (("mrc-2dof", a), ("rosco", b)):
            rows.append({"controller": c, "wind_speed": 16.0, "plant": "OpenFAST", "seed": seed,
                         "max_overspeed_pct": x})
        rows.append({"controller": "mrc-2dof", "wind_speed": 16.0, "plant": "3-DOF", "seed": seed,
                     "max_overspeed_pct": 99.0})
    (r,) = oc.paired_seed_rows(rows, ("max_overspeed_pct",))
    d = np.array([-2.0, -2.5, -2.0])
    half = 4.302652729911275 * d.std(ddof=1) / np.sqrt(3)   # t(0.975, 2 degrees of freedom)
    assert r["n"] == 3 and r["mean_a"] == pytest.approx(5.5) and r["ratio"] == pytest.approx(5.5 / 23.0 * 3)
    assert r["diff_mean"] == pytest.approx(d.mean()) and r["diff_high"] == pytest.approx(d.mean() + half)
    assert r["better"] == "mrc-2dof"
    text = getattr(tables.openfast_seed_table([r]), "data", "")
    assert "| max overspeed (%) | 16 | 3 | 5.5 | 7.7 |" in text


def test_wind_rows_one_per_wind_and_speed():
    runs = {("mrc-2dof", 16.0): _run(0.01), ("rosco", 16.0): _run(0.01)}
    (r,) = oc.wind_rows(("full field", runs))
    assert r["wind"] == "full field" and r["rotor_wind_std"] == pytest.approx(1.0 / np.sqrt(2.0), rel=0.01)
    assert "rotor-averaged" in getattr(tables.openfast_wind_table([r]), "data", "")


def test_three_dof_campaign_refuses_other_scenarios():
    with pytest.raises(ValueError, match="scenario must be turbulent or turbulent-rated, got 'steady'"):
        oc.three_dof_campaign(scenario="steady")


# --------------------------------------------------------------------------------------
# The events' numbers (synthetic runs with known answers)
# --------------------------------------------------------------------------------------


def _fault_run(*, dt=0.01, zeta=0.05, hz=2.2, amp_pu=0.2, rise_pu=0.04, recovery=1.0):
    """A fault at [2, 2.15) s: the torque 0 inside, back as a ramp over ``recovery`` s, the rotor speed rising
    by ``rise_pu``, the shaft torque ringing after the fault at ``hz`` with damping ``zeta``."""
    t = np.arange(0.0, 10.0 + dt / 2, dt)
    start, end = oc.fault_interval()
    torque = np.where(t < start, 1.0, np.where(t < end, 0.0, np.clip((t - end) / recovery, 0.0, 1.0)))
    speed = 1.0 + rise_pu * np.clip((t - start) / 0.5, 0.0, 1.0) * np.exp(-np.clip(t - start - 0.5, 0.0, None))
    wn = 2 * np.pi * hz / np.sqrt(1 - zeta**2)
    ring = np.where(t >= end, amp_pu * np.exp(-zeta * wn * (t - end)) * np.sin(2 * np.pi * hz * (t - end)), 0.0)
    shaft_pu = torque + ring   # the generator's acceleration torque shaft / n_G - T_g is the ring alone
    return SimpleNamespace(time=t, rotor_speed=speed * P.omega_r_rated, pitch_deg=12.0 + 0.0 * t,
                           generator_torque=torque * P.T_g_rated, shaft_torque=shaft_pu * P.n_G * P.T_g_rated)


def test_event_rows_of_a_fault_find_what_was_put_in():
    rows = oc.event_rows("frt-remove-torque", {("rosco", 16.0): _fault_run()}, {("rosco", 16.0): _fault_run(zeta=0.1)})
    assert [(r["plant"], r["scenario"], r["controller"]) for r in rows] == [
        ("OpenFAST", "frt-remove-torque", "rosco"), ("3-DOF", "frt-remove-torque", "rosco")]
    a, b = rows
    assert a["torque_before_pu"] == 1.0 and a["torque_min_pu"] == 0.0 and a["torque_at_fault_end_pu"] == 0.0
    assert a["recovery_s"] == pytest.approx(oc.RECOVERY_FRACTION * 1.0, abs=0.011)   # the ramp reaches 0.9 at 0.9 s
    assert a["speed_rise_pu"] == pytest.approx(0.04, abs=1e-3) and a["speed_before_pu"] == 1.0
    assert a["oscillation_hz"] == pytest.approx(2.2, rel=0.01)
    assert a["oscillation_damping"] == pytest.approx(0.05, abs=0.005)
    assert b["oscillation_damping"] == pytest.approx(0.1, abs=0.01)
    assert a["oscillation_first_peak_pu"] == pytest.approx(0.2 * np.exp(-0.05 * np.pi / 2), rel=0.02)  # a quarter period on
    assert a["shaft_peak_pu"] == pytest.approx(1.0, abs=1e-9)   # the shaft torque's dip to 0 in the fault
    assert a["pitch_std_before_deg"] == 0.0
    # a pitch oscillating before the fault: its standard deviation over the run before it (shorter than 10 s)
    wobbly = _fault_run()
    wobbly.pitch_deg = 12.0 + 0.5 * np.sqrt(2.0) * np.sin(2 * np.pi * 1.5 * wobbly.time)
    (w,) = oc.event_rows("frt", {("mrc-2dof", 16.0): wobbly})
    assert w["pitch_std_before_deg"] == pytest.approx(0.5, rel=0.03)
    text = getattr(tables.openfast_frt_drive_train_table([w]), "data", "")
    assert "| mrc-2dof, frt | 16 | OpenFAST | 0.5" in text and "damping" in text
    assert "shaft-torque swing" in getattr(tables.openfast_frt_table(rows), "data", "")


def test_event_rows_of_a_gust_and_the_refusals():
    run = _run(0.01, t_end=30.0)
    run.rotor_speed = P.omega_r_rated * (1.0 + 0.08 * np.exp(-((run.time - 12.0) ** 2)))
    run.pitch_deg = 10.0 + 5.0 * np.exp(-((run.time - 13.0) ** 2))
    (row,) = oc.event_rows("gust", {("mrc-2dof", 14.0): run})
    assert row["max_overspeed_pu"] == pytest.approx(0.08, rel=1e-6) and row["t_speed_max"] == pytest.approx(12.0)
    assert row["pitch_max_deg"] == pytest.approx(15.0) and row["t_pitch_max"] == pytest.approx(13.0)
    with pytest.raises(ValueError, match="scenario must be one of gust, frt, frt-remove-torque"):
        oc.event_rows("turbulent", {})
    with pytest.raises(ValueError, match="ROSCO has no torque-reference input"):
        oc.event_controllers("frt", ("rosco",))
    assert oc.event_controllers("frt") == ("mrc-2dof",) and oc.event_controllers("gust") == ("mrc-2dof", "rosco")


def test_drive_train_rows_find_the_mode_and_the_rate_limit():
    import math

    of, three = _run(0.01), _run(0.01)
    of.generator_speed = P.omega_g_rated * (1.0 + 0.01 * np.sin(2 * np.pi * 1.7 * of.time))
    three.generator_speed = P.omega_g_rated * (1.0 + 0.01 * np.sin(2 * np.pi * 2.2 * three.time))
    # a 1.6 Hz pitch sinusoid whose peak rate is the rate limit: at >= 90 % of it for 2 acos(0.9) / pi of the time
    amplitude = math.degrees(P.beta_rate_max) / (2 * np.pi * 1.6)
    of.pitch_deg = 10.0 + amplitude * np.sin(2 * np.pi * 1.6 * of.time)
    (r,) = oc.drive_train_rows({("mrc-2dof", 16.0): of}, {("mrc-2dof", 16.0): three})
    assert abs(r["openfast_hz"] - 1.7) <= 0.05 and abs(r["three_dof_hz"] - 2.2) <= 0.05
    assert r["openfast_pitch_var"] == pytest.approx(amplitude**2 / 2, rel=0.05) and r["three_dof_pitch_var"] < 1e-9
    assert r["openfast_rate_limited_pct"] == pytest.approx(100 * 2 * math.acos(0.9) / np.pi, abs=2.0)
    assert r["three_dof_rate_limited_pct"] == 0.0
    assert "rate limit" in getattr(tables.drive_train_table([r]), "data", "")


def test_overspeed_rows_find_the_peak_and_the_rate_before_it():
    import math

    run = _run(0.01)
    run.rotor_speed = P.omega_r_rated * (1.0 + 0.1 * np.exp(-((run.time - 50.0) ** 2)))
    run.rotor_speed[100] = 2.0 * P.omega_r_rated      # a spike at 1 s, inside the start-up left out
    limit = math.degrees(P.beta_rate_max)
    run.pitch_deg = 10.0 + np.where((run.time > 48.5) & (run.time <= 50.0), limit * (run.time - 48.5), 0.0)
    (r,) = oc.overspeed_rows(("OpenFAST", {("mrc-2dof", 16.0): run, ("reference model", 16.0): run}))
    assert r["t_peak"] == pytest.approx(50.0) and r["speed_pu"] == pytest.approx(1.1)
    assert r["torque_pu"] == pytest.approx(1.0) and r["rate_limited_pct"] == pytest.approx(50.0, abs=1.0)
    assert "rate limit" in getattr(tables.overspeed_table([r]), "data", "")


def test_overspeed_summary_counts_the_runs_above_the_limit():
    rows = [{"plant": "OpenFAST", "controller": "mrc-2dof", "speed_pu": s, "rate_limited_pct": r}
            for s, r in ((1.05, 10.0), (1.12, 90.0), (1.101, 50.0))]
    (r,) = oc.overspeed_summary_rows(rows)
    assert (r["runs"], r["above"], r["largest_pu"]) == (3, 2, 1.12)
    assert (r["rate_median"], r["rate_min"], r["rate_max"]) == (50.0, 10.0, 90.0)
    assert "| mrc-2dof | OpenFAST | 3 | 2 | 1.120 | 50 (10 to 90) |" in getattr(tables.overspeed_summary_table([r]), "data", "")
