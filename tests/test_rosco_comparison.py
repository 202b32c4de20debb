"""The computations of the chapter "Against NREL's ROSCO" (wtmrc.report.rosco_comparison), small."""

from __future__ import annotations

import math

import pytest

from wtmrc.control.discon_schedule import read_discon_settings
from wtmrc.exceptions import DisconFileError
from wtmrc.plant.turbines import load_turbine
from wtmrc.report import rosco_comparison as rc
from wtmrc.report import tables


def test_settings_are_read_from_the_turbines_discon_file():
    rows = rc.rosco_settings_rows()
    assert [r["name"] for r in rows] == list(rc.ROSCO_SETTINGS)
    flags = {r["name"]: r["value"] for r in rows}
    # NREL's shipped NREL 5 MW DISCON.IN (ROSCO 2.10.6): constant power, set-point smoothing, peak shaving, EKF
    assert (flags["VS_ConstPower"], flags["SS_Mode"], flags["PS_Mode"], flags["WE_Mode"]) == ("1", "1", "1", "2")
    assert rows[3]["meaning"].startswith("Setpoint Smoother mode")
    assert "| SS_Mode | 1 |" in str(tables.rosco_settings_table(rows).data)


def test_a_missing_setting_is_named(tmp_path):
    with pytest.raises(DisconFileError, match="no entry NOT_A_MODE"):
        read_discon_settings(load_turbine("nrel5mw").discon, ["SS_Mode", "NOT_A_MODE"])


def test_schedule_rows_compare_both_schedules_with_the_shipped_one():
    rule, pi_rosco = rc.rosco_schedule_rows()
    assert rule["schedule"] == "ROSCO's rule" and rule["kp_max_rel"] < 0.02
    assert pi_rosco["kp_max_rel"] > 0.15  # no constant-power term on the constant-torque plant


def test_exported_library_runs_beside_its_python_controller():
    check = rc.exported_library_check(1, wind_speeds=[16.0], duration=20.0, workers=1)
    mc = check["campaign"]
    assert mc.controllers == (check["names"]["python"], check["names"]["exported"]) and len(mc.runs) == 2
    worst = check["max_relative_difference"]
    assert math.isnan(worst["torque_settling_time_mean"])
    assert max(d for d in worst.values() if d == d) < 1e-5
    assert "largest relative difference" in str(tables.exported_check_table(check).data)


def test_wind_field_rows_count_the_runs_that_end_early_and_why():
    rows = rc.rosco_wind_field_rows(seeds=[4, 5], wind_speeds=[12.0])  # seed 4 leaves the IEA table on the point wind
    assert [(r["wind_field"], r["wind_speed"], r["runs"]) for r in rows] == [("point", 12.0, 2),
                                                                              ("rotor-effective", 12.0, 2)]
    for r in rows:
        assert r["ended_early"] == r["left_table"] + r["overspeed"] + r["other"] == len(r["seeds_ended"])
    assert rows[0]["seeds_ended"] == [4] and rows[0]["left_table"] == 1
    assert rows[1]["ended_early"] == 0
    out = tables.rosco_wind_field_table(rows)
    text = getattr(out, "data", out)
    assert "rotor-effective" in text and "none" in text
