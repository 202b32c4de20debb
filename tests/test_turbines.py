"""Tests of wtmrc.plant: turbine files, the shipped turbines, validation, round trip."""

import hashlib
import math
from dataclasses import fields
from importlib import resources

import numpy as np
import pytest

from wtmrc.plant.operating_strategy import strategy_operating_point, strategy_range
from wtmrc.plant.turbine import (
    RPM,
    Aerodynamics,
    RotorPerformance,
    TurbineParameters,
    full_load_range,
    nrel5mw,
    steady_state,
)
from wtmrc.exceptions import TurbineFileError
from wtmrc.plant.turbines import SHIPPED, list_turbines, load_turbine, to_toml

#: sha256 of the IEA 15 MW table as shipped by ROSCO (commit fc11f439; shared/data/README.md).
IEA_SHA256 = "536345ba152428c42aac6bcee87d11f23685a31d2c9c1d264adb8df61fff25e1"


def test_shipped_iea_table_is_the_rosco_file_unchanged():
    data = resources.files("wtmrc").joinpath("data", "Cp_Ct_Cq.IEA15MW.txt").read_bytes()
    assert hashlib.sha256(data).hexdigest() == IEA_SHA256


def test_notice_names_the_licence_of_the_iea_table():
    notice = resources.files("wtmrc").joinpath("data", "NOTICE.md").read_text(encoding="utf-8")
    assert "Cp_Ct_Cq.IEA15MW.txt" in notice and "Apache License, Version 2.0" in notice and IEA_SHA256 in notice


def test_nrel_file_equals_the_code_defaults_exactly():
    t = load_turbine("nrel5mw")
    assert t.params == nrel5mw()
    for f in fields(TurbineParameters):
        assert getattr(t.params, f.name) == getattr(nrel5mw(), f.name)   # bit for bit
    assert t.hub_height == 90.0 and t.tau_T_g_act == 0.3 and t.dt == 0.01
    assert t.rules == tuple(float(v) for v in range(12, 26))


def test_nrel_file_holds_the_papers_table_one():
    from wtmrc.design.specs import ROTOR_SPEED_SPEC, TORQUE_SPEC, design_specs_for

    rotor, torque = design_specs_for(load_turbine("nrel5mw"))
    assert rotor == ROTOR_SPEED_SPEC and torque == TORQUE_SPEC


def test_nrel_table_from_the_file_is_the_shipped_table():
    import numpy as np

    a, b = load_turbine("nrel5mw").performance(), RotorPerformance.nrel5mw()
    for name in ("pitch", "tsr", "cp", "ct", "cq"):
        assert np.array_equal(getattr(a, name), getattr(b, name))


def test_list_names_the_shipped_turbines():
    rows = list_turbines()
    assert [r["name"] for r in rows] == list(SHIPPED) == ["nrel5mw", "iea15mw", "nrel5mw-ccblade"]
    assert all(r["title"] for r in rows)


def test_iea_parameters_are_those_of_the_sources():
    """shared/data/README.md (ROSCO commit fc11f439: IEA15MW.yaml, DISCON.IN, ElastoDyn)."""
    t = load_turbine("iea15mw")
    p = t.params
    assert (p.R, p.n_G, p.J_r, p.J_g) == (120.97, 1.0, 310619488.0, 1836784.0)
    assert p.k_S == pytest.approx(6.97376449e10) and p.d_S == pytest.approx(4.9418406e7)
    assert p.omega_r_rated == pytest.approx(7.56 * RPM, rel=1e-3)
    assert p.eta_el * p.T_g_rated * p.omega_g_rated == pytest.approx(15e6, rel=1e-5)
    assert t.hub_height == 150.0 and (t.iec_class, t.iec_category) == ("I", "B")
    assert t.baseline == {"omega_n": 0.2, "zeta": 1.0}
    assert t.constant_power is False  # IEA15MW.yaml leaves VS_ConstPower at ROSCO's default 0
    assert t.rotor_diameter == pytest.approx(241.94)


@pytest.mark.parametrize("name", SHIPPED)
def test_round_trip_through_toml(name, tmp_path):
    t = load_turbine(name)
    path = tmp_path / "elsewhere" / "t.toml"
    path.parent.mkdir()
    path.write_text(to_toml(t), encoding="utf-8")
    back = load_turbine(path)
    assert back == t
    assert to_toml(back) == to_toml(t)
    # ROSCO's NREL5MW.yaml sets VS_ConstPower 1; the turbine file says so and keeps saying it
    assert back.constant_power is name.startswith("nrel5mw")
    assert ("constant_power = true" in to_toml(t)) is name.startswith("nrel5mw")
    assert back.wind_field == t.wind_field and back.sources.get("wind_field") == t.sources.get("wind_field")


def test_wind_field_of_the_shipped_turbines():
    """The NREL 5 MW keeps the paper's hub-height point series; the IEA 15 MW's 242 m rotor sees the
    rotor-effective wind, and its file says why."""
    assert load_turbine("nrel5mw").wind_field == "point"
    assert "wind_field" not in to_toml(load_turbine("nrel5mw"))
    iea = load_turbine("iea15mw")
    assert iea.wind_field == "rotor-effective" and "ROSCO" in iea.sources["wind_field"]


@pytest.mark.parametrize("name", SHIPPED)
def test_rules_start_at_the_first_whole_speed_above_the_tables_rated_wind(name):
    t = load_turbine(name)
    lo, hi = full_load_range(t.aero())
    assert t.rules[0] == math.floor(lo) + 1 and t.rules[-1] == hi
    assert all(b - a == 1.0 for a, b in zip(t.rules, t.rules[1:]))


# -- the table-edge bug -------------------------------------------------------------------


@pytest.mark.parametrize("name", SHIPPED)
def test_full_load_region_works_with_the_default_outside_policy(name):
    """Issue 13: the rated-wind search evaluated the table's own edge (tsr = 14.5 refused)."""
    t = load_turbine(name)
    aero = t.aero()
    assert aero.performance.outside == "refuse"
    lo, hi = full_load_range(aero)
    assert lo < 12.0 < hi
    for v in (lo, 12.0, 18.0, hi):
        op = steady_state(aero, v)
        assert 0.0 <= op.pitch < math.radians(30)
        assert op.rotor_torque == pytest.approx(t.params.rotor_torque_rated, rel=1e-9)


def test_nrel_rated_wind_speed_unchanged_by_the_edge_fix():
    lo, _ = full_load_range(Aerodynamics(nrel5mw()))
    assert lo == pytest.approx(11.45, abs=0.01)


# -- validation of TurbineParameters --------------------------------------------------------


@pytest.mark.parametrize(
    "change, match",
    [
        ({"T_g_max": 40000.0}, r"T_g_max must be at least T_g_rated = 43093\.55 N m, got 40000\.0"),
        ({"beta_min": -100.0}, r"beta_min must lie in \[-0\.174533, 0\.174533\] rad .*got -100\.0"),
        ({"omega_r_cut_in": 13 * RPM}, r"omega_r_cut_in must be below omega_r_rated"),
        ({"v_cut_in": 12.0}, r"v_cut_in < v_rated < v_cut_out"),
    ],
)
def test_turbine_parameters_refuse_inconsistent_values(change, match):
    with pytest.raises(ValueError, match=match):
        nrel5mw(**change)


@pytest.mark.parametrize("change, match", [({"J_r": True}, r"J_r must be a number, got True \(a boolean\)"),
                                           ({"k_S": False}, r"k_S must be a number, got False")])
def test_turbine_parameters_refuse_a_bool_as_a_wrong_type(change, match):
    with pytest.raises(TypeError, match=match):
        nrel5mw(**change)


# -- malformed files -------------------------------------------------------------------------


def _write(tmp_path, text):
    path = tmp_path / "bad.toml"
    path.write_text(text, encoding="utf-8")
    return path


def _edit(tmp_path, old, new, name="nrel5mw"):
    text = to_toml(load_turbine(name))
    assert old in text
    return _write(tmp_path, text.replace(old, new, 1))


@pytest.mark.parametrize(
    "old, new, match",
    [
        ('J_r = { value = 38759227.0', 'J_r = { value = true', r"parameters\.J_r\.value: must be a number, got True"),
        ('unit = "rad/s", source = "the paper\'s turbine table: 1173.7 rpm"', 'unit = "rpm"',
         r"parameters\.omega_g_rated\.unit: must be 'rad/s' \(SI\), got 'rpm'"),
        ("T_g_max = { value = 47402.91", "T_g_max = { value = 4.0",
         r"parameters: T_g_max must be at least T_g_rated"),
        ("beta_min = { value = 0.0", "beta_min = { value = -100.0", r"parameters: beta_min must lie in"),
        ("hub_height = { value = 90.0", "hub_height = { value = -90.0", r"hub_height\.value must be > 0, got -90\.0"),
        ("format = 1", "format = 2", r"format: must be 1 .*got 2"),
        ('category = "B"', 'category = "Q"', r"iec: .*category"),
        ("alpha_max = 1.0", "alpha_max = 0.05", r"design\.omega_r: .*alpha_max"),
        ("gamma = 3.0", "gamma = \"three\"", r"design\.omega_r\.gamma: must be a number, got 'three'"),
        ("[rules]\n", "[rules]\ncolour = 1\n", r"rules\.colour: unknown key; allowed are wind_speeds, source"),
        ("wind_speeds = [12.0, 13.0", "wind_speeds = [13.0, 12.0", r"rules\.wind_speeds: must be strictly increasing"),
        ("dt = { value = 0.01", "dt = { value = 0.5", r"dt\.value: must be <= 0\.05 s, got 0\.5"),
        ("constant_power = true", "constant_power = 1",
         r"baseline\.constant_power: must be true or false, got 1"),
        ("[rules]\n", 'wind_field = "full-field"\n\n[rules]\n',
         r"wind_field: wind_field must be one of point, rotor-effective, got 'full-field'"),
        ("[rules]\n", 'wind_field = 3\n\n[rules]\n', r"wind_field: wind_field must be one of .*got 3"),
    ],
)
def test_malformed_files_name_key_value_and_what_is_allowed(tmp_path, old, new, match):
    with pytest.raises(TurbineFileError, match=match):
        load_turbine(_edit(tmp_path, old, new))


def test_missing_and_unknown_keys(tmp_path):
    text = to_toml(load_turbine("nrel5mw"))
    no_rho = "\n".join(ln for ln in text.splitlines() if not ln.startswith("rho ="))
    with pytest.raises(TurbineFileError, match=r"parameters\.rho: is missing"):
        load_turbine(_write(tmp_path, no_rho))
    with pytest.raises(TurbineFileError, match=r"parameters\.rotor_mass: unknown key; allowed are P_el_rated"):
        load_turbine(_write(tmp_path, text + "rotor_mass = { value = 1.0, unit = \"kg\" }\n"))


def test_not_toml_missing_table_and_unknown_name(tmp_path):
    with pytest.raises(TurbineFileError, match="not a valid TOML file"):
        load_turbine(_write(tmp_path, "name = = 3"))
    path = _edit(tmp_path, 'table = "', 'table = "nowhere/')
    with pytest.raises(TurbineFileError, match=r"table: no file .*nowhere"):
        load_turbine(path)
    with pytest.raises(ValueError, match=r"turbine 'vestas' is neither a shipped turbine \(nrel5mw, iea15mw, nrel5mw-ccblade\) nor a file"):
        load_turbine("vestas")


def test_a_shown_turbine_file_travels(tmp_path):
    """A shipped turbine's file names its table by package reference, so it loads from any folder."""
    from wtmrc.plant.turbines import PACKAGE_DATA

    text = to_toml(load_turbine("iea15mw"))
    [line] = [x for x in text.splitlines() if x.startswith("table =")]
    assert line == f'table = "{PACKAGE_DATA}Cp_Ct_Cq.IEA15MW.txt"' and "/" not in line
    (tmp_path / "elsewhere").mkdir()
    path = tmp_path / "elsewhere" / "t.toml"
    path.write_text(text, encoding="utf-8")
    assert load_turbine(path) == load_turbine("iea15mw")


def test_a_relative_table_is_read_from_the_turbine_files_folder(tmp_path):
    shipped = load_turbine("nrel5mw")
    (tmp_path / "tables").mkdir()
    (tmp_path / "tables" / "cp.txt").write_bytes(shipped.table.read_bytes())
    text = to_toml(shipped).replace('table = "wtmrc:Cp_Ct_Cq.NREL5MW.txt"', 'table = "tables/cp.txt"')
    path = tmp_path / "t.toml"
    path.write_text(text, encoding="utf-8")
    assert load_turbine(path).table == (tmp_path / "tables" / "cp.txt").resolve()
    with pytest.raises(TurbineFileError, match=r"table.*wtmrc:NAME names a table shipped"):
        bad = tmp_path / "bad.toml"
        bad.write_text(text.replace("tables/cp.txt", "wtmrc:no_such_table.txt"), encoding="utf-8")
        load_turbine(bad)


def test_shipped_turbines_name_their_discon_file_and_it_round_trips(tmp_path):
    # the DISCON.IN files are byte-identical copies of ROSCO 2.10.6's (sha256 of the wheel's files)
    want = {"nrel5mw": "5930369e0d8a35d5f2d1f26356a14243c9b5b9c40495255ca2580bb2d712cb17",
            "iea15mw": "575a7128ad30be02e78622c660eba6e01099ece91da6cd96459e23277ea895c0"}
    for name, digest in want.items():
        t = load_turbine(name)
        assert hashlib.sha256(t.discon.read_bytes()).hexdigest() == digest
        text = to_toml(t)
        assert f'discon = "wtmrc:rosco/{t.discon.name}"' in text
        path = tmp_path / f"{name}.toml"
        path.write_text(text)
        assert load_turbine(path) == t
    bad = tmp_path / "bad.toml"
    bad.write_text(to_toml(load_turbine("nrel5mw")).replace("wtmrc:rosco/NREL5MW_DISCON.IN", "nothing.IN"))
    with pytest.raises(TurbineFileError, match="discon: no file"):
        load_turbine(bad)


# -- the NREL 5 MW with the CCBlade table ------------------------------------------------------

#: sha256 of wtmrc/data/Cp_Ct_Cq.NREL5MW.CCBlade.txt as tools/ccblade_table.py writes it (two runs, the same bytes)
CCBLADE_SHA256 = "785ae4ceb4fc87e6b1ee7d673812124a2cca0d1aede484211bca320b1ade1c14"


def test_the_ccblade_table_is_the_file_the_tool_wrote():
    data = resources.files("wtmrc").joinpath("data", "Cp_Ct_Cq.NREL5MW.CCBlade.txt").read_bytes()
    assert hashlib.sha256(data).hexdigest() == CCBLADE_SHA256


def test_the_ccblade_table_is_the_shipped_rotor_where_the_nrel5mw_runs():
    shipped, wide = (load_turbine(n).aero().performance for n in ("nrel5mw", "nrel5mw-ccblade"))
    assert (wide.tsr[0], wide.tsr[-1], wide.tsr.size) == (0.5, 24.5, 49)
    assert np.array_equal(wide.pitch, shipped.pitch)
    rows = [int(np.flatnonzero(np.isclose(wide.tsr, x))[0]) for x in shipped.tsr]
    diff = wide.cp[rows] - shipped.cp
    # region 2 and the passage to rated (tip-speed ratio 6 to 10, pitch -1 to 3 deg): within 0.004
    near = np.ix_((shipped.tsr >= 6) & (shipped.tsr <= 10), np.abs(np.degrees(shipped.pitch) - 1) <= 2)
    assert np.abs(diff[near]).max() < 0.004
    assert wide.cp.max() == pytest.approx(shipped.cp.max(), abs=5e-4)
    # not a copy: the two BEM runs part at high pitch and high tip-speed ratio (0.066 at 14.5 and 12 deg)
    assert 0.05 < np.abs(diff).max() < 0.07
    # beyond the shipped table the rotor at fine pitch brakes: c_P turns negative past a tip-speed ratio of 18
    fine = wide.cp[:, int(np.flatnonzero(wide.pitch == 0.0)[0])]
    assert fine[wide.tsr == 18.0][0] > 0.0 > fine[wide.tsr == 18.5][0]


def test_the_ccblade_table_holds_the_strategy_down_to_cut_in():
    shipped, wide = (load_turbine(n) for n in ("nrel5mw", "nrel5mw-ccblade"))
    assert strategy_range(wide.aero()) == (3.0, 25.0) == (wide.params.v_cut_in, wide.params.v_cut_out)
    with pytest.raises(ValueError, match=r"wind_speed must lie in \[3.18707, 25\] m/s"):
        strategy_operating_point(shipped.aero(), 3.0)
    op = strategy_operating_point(wide.aero(), 3.0)
    assert op.tsr == pytest.approx(15.34, abs=0.01) and op.electrical_power > 0.0
    # the same rated wind speed and the same rules as the shipped turbine
    assert full_load_range(wide.aero())[0] == pytest.approx(full_load_range(shipped.aero())[0], abs=0.01)
    assert wide.rules == shipped.rules
