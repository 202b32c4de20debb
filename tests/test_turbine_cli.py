"""Tests of the turbine command and of the shared --turbine option."""

import json

import pytest

from wtmrc.cli import main


def _out(capsys, argv):
    status = main(argv)
    out, err = capsys.readouterr()
    return status, out, err


def test_turbine_list_names_the_shipped_turbines(capsys):
    status, out, _ = _out(capsys, ["turbine", "list"])
    assert status == 0
    names = [line.split()[0] for line in out.splitlines()]
    assert names == ["nrel5mw", "iea15mw", "nrel5mw-ccblade"]


@pytest.mark.parametrize("name", ["nrel5mw", "iea15mw", "nrel5mw-ccblade"])
def test_show_prints_a_file_that_turbine_accepts_unchanged(capsys, tmp_path, monkeypatch, name):
    status, text, _ = _out(capsys, ["turbine", "show", name])
    assert status == 0 and text.startswith("# wtmrc turbine file")
    monkeypatch.chdir(tmp_path)          # saved somewhere else than the package data
    (tmp_path / "t.toml").write_text(text, encoding="utf-8")
    _, by_file, _ = _out(capsys, ["operating-points", "--turbine", "t.toml", "--json"])
    _, by_name, _ = _out(capsys, ["operating-points", "--turbine", name, "--json"])
    assert by_file == by_name
    from wtmrc.plant.turbines import load_turbine

    # by default the turbine's own TS rules (NREL 5 MW: 12 to 25 m/s; IEA 15 MW: from 11 m/s)
    assert [p["wind_speed"] for p in json.loads(by_file)] == list(load_turbine(name).rules)
    _, again, _ = _out(capsys, ["turbine", "show", "t.toml"])
    assert again == text


def test_default_turbine_is_the_nrel_5mw_unchanged(capsys):
    _, default, _ = _out(capsys, ["operating-points", "--json"])
    _, named, _ = _out(capsys, ["operating-points", "--json", "--turbine", "nrel5mw"])
    assert default == named
    _, default, _ = _out(capsys, ["baseline", "--json"])
    _, named, _ = _out(capsys, ["baseline", "--json", "--turbine", "nrel5mw"])
    assert default == named and json.loads(default)["omega_n"] == 0.6


def test_baseline_uses_roscos_iea_inputs(capsys):
    status, out, _ = _out(capsys, ["baseline", "--turbine", "iea15mw", "--json"])
    data = json.loads(out)
    assert status == 0 and data["omega_n"] == 0.2 and data["zeta"] == 1.0
    assert {"pitch_rad", "kp", "ki"} <= set(data)
    assert all(k < 0 for k in data["ki"])
    # ROSCO's rule K_P = (2 zeta omega_n + A) / (n_G B): with 2 zeta omega_n = 0.4 rad/s the
    # aerodynamic damping -A of the IEA 15 MW exceeds it at high wind, and K_P changes sign there
    assert data["kp"][0] < 0 < data["kp"][-1]


@pytest.mark.parametrize("argv, match", [
    (["turbine", "show"], "needs a NAME or FILE"),
    (["turbine", "show", "vestas"], "neither a shipped turbine"),
    (["turbine", "frobnicate"], "unknown action 'frobnicate'; choose list or show"),
    (["operating-points", "--turbine", "missing.toml"], "turbine 'missing.toml' is neither"),
])
def test_bad_turbine_arguments_exit_2_with_one_line(capsys, argv, match):
    status, _, err = _out(capsys, argv)
    assert status == 2
    assert match in err and err.count("\n") == 1


def test_malformed_turbine_file_names_the_key(capsys, tmp_path):
    _, text, _ = _out(capsys, ["turbine", "show", "iea15mw"])
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace('J_g = { value = 1836784.0', 'J_g = { value = "heavy"'), encoding="utf-8")
    status, _, err = _out(capsys, ["operating-points", "--turbine", str(bad)])
    assert status == 2 and "parameters.J_g.value: must be a number, got 'heavy'" in err


def test_every_simulation_command_takes_the_turbine_option():
    from wtmrc.cli import build_parser

    parser = build_parser()
    for argv in (["operating-points"], ["design"], ["baseline"], ["montecarlo"],
                 ["simulate", "gust", "--out", "x.csv"]):
        args = parser.parse_args(argv + ["--turbine", "iea15mw"])
        assert args.turbine == "iea15mw"


def test_simulate_takes_the_iea_turbine(capsys, tmp_path):
    out = tmp_path / "frt.csv"
    status, text, _ = _out(capsys, ["simulate", "frt", "--turbine", "iea15mw", "--duration", "3", "--out", str(out)])
    assert status == 0 and "ok" in text
    header = out.read_text().splitlines()[0]
    assert header.startswith("time,")
    assert len(out.read_text().splitlines()) == 3 / 0.02 + 2     # header + samples at 0.02 s


