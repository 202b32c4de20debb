"""The IEA-15-240-RWT through the pipeline: steady state, design rules, designs, scenarios.

Reference values: steady-state blade pitch of the IEA-15-240-RWT as computed by OpenFAST, file
``OpenFAST/outputs/IEA-15-240-RWT_steady.yaml`` (``BldPitch1``, ``mean``) of the repository
IEAWindTask37/IEA-15-240-RWT (commit 7d268dc05a9ffa1d4f6820db70abb0cbc6353ed7), rounded to
0.01 deg. That model has elastic blades; ours is the rigid rotor of ROSCO's Cp/Ct/Cq table.
"""

import math

import pytest

from wtmrc.study import registry
from wtmrc.design.design_rules import derive_design, drive_train_mode
from wtmrc.plant.turbine import pitch_comparison, steady_state
from wtmrc.plant.turbines import load_turbine

#: wind speed (m/s) -> steady-state pitch (deg), IEA-15-240-RWT OpenFAST steady states (see above).
IEA_DOC_PITCH_DEG = {12.0: 6.30, 13.0: 8.38, 14.0: 10.11, 15.0: 11.64, 17.5: 14.95, 20.0: 17.84,
                     22.5: 20.47, 25.0: 22.91}
#: rotor speed in region 3 of the same file (GenSpeed mean, rpm; direct drive).
IEA_DOC_RPM = 7.557


@pytest.fixture(scope="module")
def iea():
    return load_turbine("iea15mw")


def test_steady_state_pitch_within_0_6_deg_of_the_documentation(iea):
    aero = iea.aero()
    rows = pitch_comparison(aero, IEA_DOC_PITCH_DEG)
    assert [r["wind_speed"] for r in rows] == list(IEA_DOC_PITCH_DEG)
    assert max(abs(r["pitch_difference_deg"]) for r in rows) < 0.6
    for v, ref in IEA_DOC_PITCH_DEG.items():
        op = steady_state(aero, v)
        assert op.pitch_deg - ref == pytest.approx(rows[list(IEA_DOC_PITCH_DEG).index(v)]["pitch_difference_deg"])
        assert op.rotor_speed * 60 / (2 * math.pi) == pytest.approx(IEA_DOC_RPM, abs=0.01)


def test_operating_points_command_meets_the_target(capsys):
    import json

    from wtmrc.cli import main

    assert main(["operating-points", "--turbine", "iea15mw", "--json",
                 "--wind", *[str(v) for v in IEA_DOC_PITCH_DEG]]) == 0
    rows = json.loads(capsys.readouterr().out)
    worst = max(abs(r["pitch_deg"] - IEA_DOC_PITCH_DEG[r["wind_speed"]]) for r in rows)
    assert worst < 0.6


def test_drive_train_mode_is_the_31_hz_torsion(iea):
    """shared/data/README.md: k_S = 6.97e10 N m/rad, J_r = 3.1e8, J_g = 1.84e6 kg m^2 -> about 31 Hz."""
    p = iea.params
    mode = drive_train_mode(iea)
    undamped = math.sqrt(p.k_S * (1 / p.J_r + 1 / p.J_g)) / (2 * math.pi)
    assert abs(mode) / (2 * math.pi) == pytest.approx(undamped, rel=0.01)
    assert 30.5 < mode.imag / (2 * math.pi) < 31.5
    # the simulation step of the turbine file resolves it (RK4: |lambda| dt well below 1)
    assert abs(mode) * iea.dt < 0.4 and abs(mode) * 0.01 > 1.9


def test_rules_of_thumb_reproduce_table_one_for_the_nrel_5mw():
    assert derive_design("nrel5mw") == load_turbine("nrel5mw").design


def test_iea_file_holds_what_the_rules_of_thumb_give(iea):
    assert derive_design(iea) == iea.design
    d = iea.design
    # pitch loop three times slower than the NREL 5 MW's, as ROSCO's omega_pc (0.2 against 0.6 rad/s)
    assert d["omega_r"]["alpha_max"] == pytest.approx(1.0 / 3, rel=1e-2)
    # the strip holds the open-loop 31 Hz mode (Re -13.5 1/s); the cone keeps its damping
    mode = drive_train_mode(iea)
    assert d["torque"]["alpha_max"] > -mode.real
    assert math.cos(d["torque"]["theta"]) < -mode.real / abs(mode)


@pytest.fixture(scope="module")
def gains(iea):
    from wtmrc.study.registry import gains

    return gains(None, iea)


def test_both_designs_and_k_mt_verified(gains):
    assert gains.verified
    assert gains.rules.tolist() == list(load_turbine("iea15mw").rules)


def test_turbulent_gust_and_frt_run_without_divergence(iea, gains):
    from wtmrc.study import scenarios

    r = scenarios.turbulent(18.0, seed=2, duration=40.0, turbine=iea)
    assert not r.diverged and r.info["dt"] == iea.dt
    row = scenarios.turbulent_summary({18.0: r}, iea.params)[0]
    assert 0.85 < row["speed_min"] and row["speed_max"] < 1.2
    g = scenarios.gust(14.0, turbine=iea)
    assert not g.diverged
    f = scenarios.frt(16.0, turbine=iea)
    assert not f.diverged


def test_iea_gust_uses_its_own_rotor_and_site(iea):
    from wtmrc.plant.wind import eog_amplitude

    g = __import__("wtmrc.study", fromlist=["gust"]).gust(16.0, turbine=iea, duration=20.0,
                                                             controller=registry.pi("pi", turbine=iea))
    amp = eog_amplitude(16.0, "I", "B", 150.0, iea.rotor_diameter)
    assert amp < eog_amplitude(16.0, "I", "B", 90.0, 126.0)       # larger rotor, smaller gust
    assert g.wind_speed.max() == pytest.approx(16.0 + 0.37 * amp * 2.0, rel=5e-3)
