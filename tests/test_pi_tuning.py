"""Tests of wtmrc.control.pi_tuning's ROSCO schedule and wtmrc.control.discon_schedule.

Reference values: the pitch gain schedules (PC_GS_angles, PC_GS_KP, PC_GS_KI) and VS_ConstPower of
the DISCON.IN files that ROSCO 2.10.6 writes with its own tuning and ships in its wheel
(Examples/Test_Cases/NREL-5MW/DISCON.IN and
Examples/Test_Cases/IEA-15-240-RWT/IEA-15-240-RWT-UMaineSemi/IEA-15-240-RWT-UMaineSemi_DISCON.IN),
shipped unchanged as wtmrc/data/rosco/NREL5MW_DISCON.IN and IEA15MW_DISCON.IN and read here.
"""

from __future__ import annotations

import argparse
import json

import numpy as np
import pytest

from wtmrc.commands import baseline as cmd
from wtmrc.control.discon_schedule import read_discon_gain_schedule, schedule_agreement, shipped_discon
from wtmrc.control.pi_tuning import (
    ROSCO_GAIN_SCHEDULE_POINTS,
    pi_gains,
    rosco_constant_power_term,
    rosco_operating_torque,
    rosco_schedule_wind_speeds,
    rosco_turbine_schedule,
    tune_pitch_pi,
)
from wtmrc.exceptions import DisconFileError
from wtmrc.plant.turbine import nrel5mw
from wtmrc.plant.turbines import load_turbine

#: Agreement of ``schedule="rosco"`` with ROSCO's shipped DISCON.IN, as measured (see
#: :func:`test_rosco_schedule_agrees_with_roscos_shipped_discon`): largest relative differences of
#: K_P (points with |K_P| >= 10 % of its largest) and K_I, and of the pitch angles (rad).
#: NREL 5 MW: 1.51 %, 0.28 %, 0.00089 rad; IEA 15 MW: 1.38 %, 0.58 %, 0.0011 rad.
AGREEMENT = {
    "nrel5mw": {"kp_max_rel": 0.02, "ki_max_rel": 0.005, "kp_max_of_peak": 0.006, "pitch_max_abs": 0.0015},
    "iea15mw": {"kp_max_rel": 0.02, "ki_max_rel": 0.008, "kp_max_of_peak": 0.01, "pitch_max_abs": 0.0015},
}


def _rosco(name):
    return rosco_turbine_schedule(load_turbine(name))


@pytest.mark.parametrize("name", ["nrel5mw", "iea15mw"])
def test_rosco_schedule_agrees_with_roscos_shipped_discon(name):
    ref = read_discon_gain_schedule(shipped_discon(name))
    assert len(ref) == ROSCO_GAIN_SCHEDULE_POINTS
    # the turbine file says what ROSCO's file says about constant power (NREL 5 MW: VS_ConstPower 1)
    assert ref.constant_power is load_turbine(name).constant_power is (name == "nrel5mw")
    schedule = _rosco(name)
    assert schedule.schedule == "rosco" and schedule.fit == "linear" and len(schedule) == len(ref)
    got = schedule_agreement(schedule, ref)
    for key, limit in AGREEMENT[name].items():
        assert got[key] < limit, (key, got)
    # the sign change of ROSCO's IEA 15 MW K_P near 24 m/s is reproduced at the same point
    np.testing.assert_array_equal(np.sign(schedule.gains(ref.pitch)[0]), np.sign(ref.kp))


def test_without_the_constant_power_term_the_nrel5mw_kp_misses_roscos_by_far():
    ref = read_discon_gain_schedule(shipped_discon("nrel5mw"))
    t = load_turbine("nrel5mw")
    no_term = tune_pitch_pi(t.params, t.aero(), schedule="rosco", **t.baseline)
    linear = tune_pitch_pi(t.params, t.aero(), fit="linear", **t.baseline)
    assert no_term.constant_power_term == 0.0
    # K_I does not see the term; K_P misses by up to 19 % without it, as the package's linear fit does
    assert schedule_agreement(no_term, ref)["ki_max_rel"] < AGREEMENT["nrel5mw"]["ki_max_rel"]
    assert schedule_agreement(no_term, ref)["kp_max_rel"] > 0.15
    kp, _ = linear.gains(ref.pitch)
    assert np.all(np.abs(kp) < np.abs(ref.kp)) and 0.08 < np.max(1 - kp / ref.kp) < 0.2


def test_rosco_pieces():
    t = load_turbine("nrel5mw")
    p = t.params
    v = rosco_schedule_wind_speeds(p)
    assert v.size == 30 and v[0] == pytest.approx(11.4 + 13.6 / 30) and v[-1] == 25.0
    # ROSCO's term: P_rated / (J omega_rated^2), electrical rated power
    assert rosco_constant_power_term(p) == pytest.approx(5e6 / (p.J_1DOF * p.omega_r_rated**2))
    torque = rosco_operating_torque(t.aero())
    assert 0.98 < torque / p.T_g_rated < 0.995  # ROSCO's v_rated (11.4 m/s) lies below the table's
    s = _rosco("nrel5mw")
    np.testing.assert_allclose(s.generator_torque, torque)
    np.testing.assert_allclose(s.rotor_speed, p.omega_r_rated)
    assert s.constant_power_term == pytest.approx(rosco_constant_power_term(p))
    # A is the plant's linearisation; the term is in the gains only: on the constant-power plant
    # the poles come close to the specification, on the constant-torque one they are damped more
    cp, ct = s.closed_loop_poles("constant_power")[:, 1], s.closed_loop_poles()[:, 1]
    assert np.all(ct.real < cp.real)
    fewer = tune_pitch_pi(p, t.aero(), schedule="rosco", wind_speeds=[14.0, 18.0, 22.0])
    assert fewer.wind_speed.tolist() == [14.0, 18.0, 22.0]


def _cli(capsys, *argv):
    parser = argparse.ArgumentParser()
    cmd.add_arguments(parser)
    code = cmd.run(parser.parse_args(list(argv)))
    return code, capsys.readouterr().out


def test_cli_schedule_rosco_and_exact_unchanged(capsys):
    code, out = _cli(capsys, "--json", "--schedule", "rosco")
    assert code == 0
    got = json.loads(out)
    expected = _rosco("nrel5mw")
    np.testing.assert_allclose(got["kp"], expected.kp)
    np.testing.assert_allclose(got["ki"], expected.ki)
    np.testing.assert_allclose(got["pitch_rad"], expected.pitch)
    assert got["schedule"] == "rosco" and got["fit"] == "linear"
    assert got["constant_power_term"] == pytest.approx(expected.constant_power_term) and got["constant_power_term"] > 0
    # the default is the exact schedule, with the keys it always had and the package's own tuning
    _, default = _cli(capsys, "--json")
    _, exact = _cli(capsys, "--json", "--schedule", "exact")
    assert default == exact
    keys = {"pitch_rad", "kp", "ki", "wind_speed", "omega_n", "zeta", "error", "units"}
    assert set(json.loads(exact)) == keys
    assert set(json.loads(exact)["units"]) == {"pitch_rad", "kp", "ki", "wind_speed"}
    np.testing.assert_allclose(json.loads(exact)["kp"], tune_pitch_pi(load_turbine("nrel5mw").params).kp)
    code, table = _cli(capsys, "--schedule", "rosco", "--turbine", "iea15mw")
    assert code == 0 and len(table.strip().splitlines()) == 2 + ROSCO_GAIN_SCHEDULE_POINTS


# ----------------------------------------------------------------------------- error paths
def test_unknown_schedule_and_contradictions_are_refused():
    p = load_turbine("nrel5mw").params
    with pytest.raises(ValueError, match=r"schedule must be one of \('exact', 'rosco'\), got 'ROSCO'"):
        tune_pitch_pi(p, schedule="ROSCO")
    with pytest.raises(ValueError, match="schedule='rosco' fits A and B_beta linearly .* fit='exact' does not apply"):
        tune_pitch_pi(p, schedule="rosco", fit="exact")
    with pytest.raises(ValueError, match="constant_power=True applies to schedule='rosco' only"):
        tune_pitch_pi(p, constant_power=True)
    with pytest.raises(TypeError, match="constant_power must be True or False, got 1"):
        tune_pitch_pi(p, schedule="rosco", constant_power=1)
    with pytest.raises(ValueError, match=r"wind_speeds must lie in \(11.4, 25\] m/s \(ROSCO's above-rated region"):
        tune_pitch_pi(p, schedule="rosco", wind_speeds=[11.4, 12.0])
    with pytest.raises(ValueError, match="points must be an integer of at least 2, got 1"):
        rosco_schedule_wind_speeds(p, 1)


def test_cli_unknown_schedule_exits_2(capsys):
    parser = argparse.ArgumentParser()
    cmd.add_arguments(parser)
    with pytest.raises(SystemExit) as exc:
        parser.parse_args(["--schedule", "linear"])
    assert exc.value.code == 2
    assert "invalid choice: 'linear'" in capsys.readouterr().err


def _discon(tmp_path, drop=(), replace=None):
    lines = shipped_discon("nrel5mw").read_text().splitlines()
    kept = [ln for ln in lines if not any(f"! {key}" in ln.replace("\t", " ") for key in drop)]
    text = "\n".join(kept)
    if replace:
        text = text.replace(*replace)
    path = tmp_path / "DISCON.IN"
    path.write_text(text)
    return path


def test_discon_without_the_gain_schedule_is_refused(tmp_path):
    path = _discon(tmp_path, drop=("PC_GS_KP", "PC_GS_KI"))
    with pytest.raises(DisconFileError,
                       match=r"DISCON.IN: no PC_GS_KP, PC_GS_KI entry: not a DISCON.IN with a pitch gain"):
        read_discon_gain_schedule(path)
    with pytest.raises(DisconFileError, match="PC_GS_n: must be one positive integer, got '30.5'"):
        read_discon_gain_schedule(_discon(tmp_path, replace=("30                  ! PC_GS_n", "30.5 ! PC_GS_n")))
    with pytest.raises(DisconFileError, match="PC_GS_angles: has 30 values, PC_GS_n says 29"):
        read_discon_gain_schedule(_discon(tmp_path, replace=("30                  ! PC_GS_n", "29 ! PC_GS_n")))
    with pytest.raises(DisconFileError, match="PC_GS_angles: must be numbers"):
        read_discon_gain_schedule(_discon(tmp_path, replace=("0.057        0.084", "0.057        x")))
    with pytest.raises(DisconFileError, match="PC_GS_angles: must be strictly increasing"):
        read_discon_gain_schedule(_discon(tmp_path, replace=("0.057        0.084", "0.090        0.084")))
    with pytest.raises(ValueError, match="cannot read the DISCON.IN file .* it does not exist"):
        read_discon_gain_schedule(tmp_path / "missing.IN")
    with pytest.raises(ValueError, match=r"name must be one of \('nrel5mw', 'iea15mw'\), got 'nrel'"):
        shipped_discon("nrel")
    assert isinstance(DisconFileError("x"), ValueError)


@pytest.mark.parametrize("omega_n, zeta, match", [
    (1.3407807929942597e154, 0.7, r"omega_n must lie in \(0, 100\] rad/s, got 1.34"),   # omega_n**2 overflows
    (0.0, 0.7, r"omega_n must lie in \(0, 100\] rad/s, got 0"),
    (0.6, 1e300, r"zeta must lie in \(0, 100\], got 1e\+300"),
    (0.6, float("nan"), "zeta must be a finite number, got nan"),
])
def test_pole_placement_outside_its_range_is_refused(omega_n, zeta, match):
    with pytest.raises(ValueError, match=match):
        pi_gains(-0.1, -1.0, 97.0, omega_n, zeta)
    with pytest.raises(ValueError, match=match):
        tune_pitch_pi(nrel5mw(), omega_n=omega_n, zeta=zeta)
