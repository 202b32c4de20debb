"""Tests of wtmrc.report.frt_electrical: the fault ride through on the converter model against the emulation."""

from __future__ import annotations

import math

import pytest

from wtmrc.plant.converter import ConverterParameters
from wtmrc.plant.turbine import nrel5mw
from wtmrc.report import frt_electrical as fe
from wtmrc.report.frt_electrical import electrical_frt_summary, frt_electrical_study
from wtmrc.study import scenarios

P = nrel5mw()


@pytest.fixture(scope="module")
def rows():
    return frt_electrical_study(controllers=("mrc-2dof", "pi", "pi-rosco"), winds=(16.0,), profiles=("zero",))


def _row(rows, controller, grid, chopper):
    (r,) = [r for r in rows if r["controller"] == controller and r["grid"] == grid and r["chopper"] == chopper]
    return r


def test_targets_of_the_electrical_fault_ride_through(rows):
    """mrc-2dof at 16 m/s on a 0 p.u. dip of 150 ms: the run ends, the DC link stays within its limits, the
    power is back to 90 % within 1 s, and without a chopper the torsion decays at least as fast as both PI
    baselines'."""
    for chopper in ("full", "none"):
        r = _row(rows, "mrc-2dof", "zero", chopper)
        assert not r["diverged"] and r["v_dc_within"]
        assert r["power_recovery"] <= 1.0
    mrc = _row(rows, "mrc-2dof", "zero", "none")
    for pi in ("pi", "pi-rosco"):
        assert mrc["damping_ratio"] >= _row(rows, pi, "zero", "none")["damping_ratio"], pi


def test_the_chopper_decides_what_the_drive_train_sees(rows):
    full, none = _row(rows, "mrc-2dof", "zero", "full"), _row(rows, "mrc-2dof", "zero", "none")
    emu = _row(rows, "mrc-2dof", "emulation", None)
    assert full["torque_min"] > 0.99 and math.isnan(full["damping_ratio"]) and full["chopper_energy"] > 0.0
    assert none["torque_min"] < 0.01 and none["chopper_energy"] == 0.0
    # the converter removes the torque faster than the emulation's 25 ms reference model does, and excites the
    # torsion more; it gives it back sooner, so the speed peak is lower
    assert none["torque_fall_time"] < emu["torque_fall_time"]
    assert none["first_peak"] > emu["first_peak"]
    assert none["speed_max"] < emu["speed_max"]


def test_grid_code_profile_keeps_what_the_residual_voltage_allows():
    conv = ConverterParameters.for_turbine(P, P_ch_max=0.0)
    from wtmrc.report.frt_electrical import VOLTAGE_PROFILES

    r = scenarios.frt(controller="pi", grid="electrical", voltage=VOLTAGE_PROFILES["grid-code"], converter=conv,
                      duration=6.0)
    s = electrical_frt_summary(r, conv, P)
    # 0.2 p.u. voltage, reactive current 1.0 p.u. first: 0.2 sqrt(1.1^2 - 1) p.u. of active power, no more
    # (no chopper: the generator delivers what the grid takes)
    late = (r.time >= 2.1) & (r.time < 2.15)
    allowed = 0.2 * math.sqrt(conv.I_max ** 2 - conv.I_q_max ** 2) * conv.S_b
    assert r.electrical_power[late] == pytest.approx(allowed, rel=0.02)
    assert 0.05 < s["torque_min"] < 0.1
    assert s["v_dc_within"] and s["iq_max"] == pytest.approx(conv.I_q_max, abs=1e-3)


def test_case_and_damping_rows_select_and_scale():
    rows = [
        {"controller": "mrc-2dof", "wind": 16.0, "grid": "emulation", "chopper": None, "first_peak": 43093.55,
         "torque_fall_time": 0.04, "damping_ratio": 0.04},
        {"controller": "mrc-2dof", "wind": 16.0, "grid": "zero", "chopper": "none", "first_peak": 2 * 43093.55,
         "torque_fall_time": 0.02, "chopper_energy": 0.0, "damping_ratio": 0.039},
        {"controller": "mrc-2dof", "wind": 16.0, "grid": "grid-code", "chopper": "none", "first_peak": 0.0,
         "torque_fall_time": 0.06, "chopper_energy": 0.0, "damping_ratio": 0.068},
        {"controller": "pi", "wind": 16.0, "grid": "zero", "chopper": "none", "first_peak": 1.0,
         "torque_fall_time": 0.02, "chopper_energy": 0.0, "damping_ratio": 0.032},
        {"controller": "pi", "wind": 16.0, "grid": "grid-code", "chopper": "none", "first_peak": 1.0,
         "torque_fall_time": 0.06, "chopper_energy": 0.0, "damping_ratio": 0.03},
    ]
    case = fe.case_rows(rows, "mrc-2dof", 16.0)
    assert [r["case"] for r in case] == ["emulation", "0 p.u. dip, no chopper", "grid-code profile, no chopper"]
    assert case[0]["first_peak_pu"] == pytest.approx(1.0) and case[1]["torque_fall_ms"] == pytest.approx(20.0)
    assert case[0]["chopper_energy_mj"] is None
    assert fe.damping_rows(rows) == [{"controller": "mrc-2dof", "wind": 16.0, "zero": 0.039, "grid-code": 0.068},
                                     {"controller": "pi", "wind": 16.0, "zero": 0.032, "grid-code": 0.03}]


def test_sensitivity_study_varies_one_value_at_a_time():
    """The default row first; the IEC example's active-current ramp (1 p.u./s) slows the power's return to what
    the ramp from sqrt(I_max^2 - I_q_max^2) allows; the generator-side current loop changes nothing."""
    from wtmrc.report import tables

    rows = fe.frt_sensitivity_study(choppers=("none",), sweep={"rr_ip": (1.0,), "tau_gen": (0.02,)})
    assert [(r["parameter"], r["value"]) for r in rows] == [("default", None), ("rr_ip", 1.0), ("tau_gen", 0.02)]
    by = fe.sensitivity_by(rows)
    base, slow, loop = by[("default", None)], by[("rr_ip", 1.0)], by[("tau_gen", 0.02)]
    assert not any(r["diverged"] for r in rows) and all(r["v_dc_within"] for r in rows)
    conv = ConverterParameters.for_turbine(P)
    ramp = (0.9 - math.sqrt(conv.I_max ** 2 - conv.I_q_max ** 2)) / 1.0
    assert ramp <= slow["power_recovery"] < ramp + 0.05 and base["power_recovery"] < 0.1
    assert loop["first_peak_pu"] == pytest.approx(base["first_peak_pu"], abs=1e-3)
    assert base["torque_fall_ms"] == pytest.approx(1e3 * base["torque_fall_time"])
    text = getattr(tables.frt_sensitivity_table(rows), "data", None) or str(tables.frt_sensitivity_table(rows))
    assert "(default)" in text and "rr_ip" in text
    with pytest.raises(ValueError, match="profile must be one of"):
        fe.frt_sensitivity_study(profile="deep")
    with pytest.raises(ValueError, match="choppers must be keys of"):
        fe.frt_sensitivity_study(choppers=("half",))
