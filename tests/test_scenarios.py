"""Tests of wtmrc.study and of the ``wtmrc simulate`` / ``wtmrc figures`` commands."""

from __future__ import annotations

import csv
import importlib.util
import subprocess
import sys

import numpy as np
import pytest
from _sim_helpers import lqr_gains

from wtmrc.study import registry
from wtmrc.study import scenarios as sc
from wtmrc.cli import main
from wtmrc.sim.simulator import COLUMNS
from wtmrc.control.mrc_controller import MRCPDCController
from wtmrc.plant.turbine import nrel5mw
from wtmrc.plant.turbines import load_turbine
from wtmrc.plant.wind import WindSeries

P = nrel5mw()
HAVE_DESIGN = importlib.util.find_spec("wtmrc.design") is not None


@pytest.fixture(scope="module")
def gains():
    return lqr_gains()


def test_turbulent_reference_pattern(gains):
    r = sc.turbulent(16.0, controller=gains, duration=70.0, output_dt=0.1)
    t = r.time
    ref = r.generator_torque_ref / P.T_g_rated
    for t_probe, want in ((5, 1.0), (15, 0.5), (25, 0.6), (35, 0.5), (45, 0.4), (55, 0.5), (65, 1.0)):
        assert ref[np.searchsorted(t, t_probe)] == pytest.approx(want)
    assert np.all(r.rotor_speed_ref == P.omega_r_rated)
    assert 14.0 < r.wind_speed.mean() < 18.0 and r.wind_speed.std() > 1.0  # IEC B at 16 m/s: sigma 2.46 m/s
    assert not r.diverged


def test_turbulent_is_deterministic_per_seed(gains):
    a = sc.turbulent(14.0, controller=gains, duration=5.0, seed=3)
    b = sc.turbulent(14.0, controller=gains, duration=5.0, seed=3)
    c = sc.turbulent(14.0, controller=gains, duration=5.0, seed=4)
    np.testing.assert_array_equal(a.rotor_speed, b.rotor_speed)
    assert not np.array_equal(a.wind_speed, c.wind_speed)


def test_turbulent_wind_field_feeds_the_rotor_effective_wind(gains):
    from wtmrc.plant.wind import rotor_effective_filter, turbulent_wind

    r = sc.turbulent(14.0, controller=gains, duration=20.0, seed=3, wind_field="rotor-effective")
    w = rotor_effective_filter(turbulent_wind(14.0, 20.0, 0.05, seed=3), P.R)
    np.testing.assert_allclose(r.wind_speed, w(r.time), rtol=0, atol=1e-12)
    # a user's series is filtered the same way
    s = sc.turbulent(14.0, controller=gains, duration=20.0, wind=turbulent_wind(14.0, 20.0, 0.05, seed=3),
                     wind_field="rotor-effective")
    np.testing.assert_array_equal(s.rotor_speed, r.rotor_speed)
    with pytest.raises(ValueError, match="wind_field must be one of point, rotor-effective, got 'mean'"):
        sc.turbulent(14.0, controller=gains, duration=1.0, wind_field="mean")
    with pytest.raises(ValueError, match="wind_field 'rotor-effective' applies to the turbulent scenarios only"):
        sc.run("gust", wind_field="rotor-effective", controller=gains)
    assert not sc.run("frt", wind_field="point", controller=gains, duration=2.5).diverged


def test_turbulent_wind_field_defaults_to_the_turbines():
    from wtmrc.plant.wind import rotor_effective_filter, turbulent_wind

    iea = load_turbine("iea15mw")
    _, wind, _ = sc.turbulent_run(16.0, seed=2, duration=10.0, controller="pi", turbine=iea)
    point = turbulent_wind(16.0, 10.0, 0.05, seed=2, category="B", hub_height=iea.hub_height)
    t = np.linspace(0.0, 10.0, 201)
    np.testing.assert_array_equal(wind(t), rotor_effective_filter(point, iea.params.R)(t))
    _, given, _ = sc.turbulent_run(16.0, seed=2, duration=10.0, controller="pi", turbine=iea, wind_field="point")
    np.testing.assert_array_equal(given(t), point(t))
    _, nrel, _ = sc.turbulent_run(16.0, seed=2, duration=10.0, controller="pi")
    np.testing.assert_array_equal(nrel(t), turbulent_wind(16.0, 10.0, 0.05, seed=2)(t))


def test_gust_family(gains):
    runs = sc.gust_family((12.0, 18.0), controller=gains)
    assert set(runs) == {12.0, 18.0}
    low = runs[12.0]
    assert low.wind_speed.min() < 11.4  # the 12 m/s gust dips below rated wind
    assert low.pitch_deg.min() == 0.0  # and the pitch reaches its lower bound
    assert np.all(low.generator_torque_ref == P.T_g_rated)


def test_frt_changes_only_the_reference_time_constant(gains):
    r = sc.frt(controller=gains, output_dt=0.01)
    assert r.info["grid_faults"] == [(2.0, 2.15, "lift-limits")]
    inside = (r.time >= 2.0) & (r.time < 2.15)
    assert np.all(r.generator_torque_ref[inside] == 0.0)
    # tau_T_g = 25 ms: the reference model is down to e^-6 of rated after 150 ms
    k = np.searchsorted(r.time, 2.15) - 1
    assert r.generator_torque_ref_model[k] / P.T_g_rated < 0.01
    kept = sc.frt(controller=gains, fault_mode="keep-limits")
    assert kept.info["grid_faults"] == [(2.0, 2.15, "keep-limits")]


def test_simultaneous_and_speed_increase_references(gains):
    r = sc.simultaneous(controller=gains, duration=60.0, output_dt=0.1)
    k = np.searchsorted(r.time, 30.0)
    assert r.rotor_speed_ref[k] == pytest.approx(0.9 * P.omega_r_rated)
    assert r.generator_torque_ref[k] == pytest.approx(0.9 * P.T_g_rated)
    assert r.rotor_speed_ref[-1] == pytest.approx(P.omega_r_rated)
    s = sc.speed_increase(controller=gains, duration=10.0)
    assert s.rotor_speed[0] == pytest.approx(0.5 * P.omega_r_rated)  # starts in the 0.5 p.u. steady state
    assert s.rotor_speed_ref[-1] == pytest.approx(P.omega_r_rated)


def test_run_dispatch_and_errors(gains):
    r = sc.run("frt", controller=gains, duration=3.0)
    assert r.time[-1] == pytest.approx(3.0)
    with pytest.raises(ValueError, match="unknown scenario 'storm'"):
        sc.run("storm")
    with pytest.raises(ValueError, match="turbulent scenarios only"):
        sc.run("gust", seed=3, controller=gains)
    with pytest.raises(ValueError, match="seed must be a non-negative integer"):
        sc.run("turbulent", seed=-1, controller=gains)
    with pytest.raises(ValueError, match="duration must be > 0"):
        sc.run("turbulent", duration=-5.0, controller=gains)
    with pytest.raises(ValueError, match="fault must end before the run"):
        sc.frt(duration=2.1, controller=gains)
    with pytest.raises(ValueError, match="unknown simulation option"):
        sc.gust(controller=gains, speed=3)
    with pytest.raises(ValueError, match="too low"):
        sc.simultaneous(9.0, controller=gains)
    with pytest.raises(ValueError, match="controller must be None"):
        sc.gust(controller=object())


def test_ready_controllers_are_used_as_they_are(gains):
    ctrl = MRCPDCController(gains, coordinates="absolute", anti_windup=True)
    r = sc.frt(controller=ctrl, duration=3.0)
    assert r.info["controller"] == "MRCPDCController"
    # its own options are kept, not replaced by the scenario's defaults
    assert registry.resolve(ctrl) is ctrl
    retimed = registry.resolve(ctrl, tau_T_g=0.025)
    assert (retimed.coordinates, retimed.anti_windup) == ("absolute", True)
    # an MRCPDCController changes its reference time constants on request
    assert registry.resolve(ctrl, tau_T_g=0.025).reference.time_constants.min() == pytest.approx(0.025)


def test_user_wind_series(gains, tmp_path):
    t = np.arange(0.0, 20.01, 0.5)
    wind = WindSeries(t, 15.0 + np.sin(t))
    r = sc.run("turbulent", wind=wind, controller=gains, duration=20.0)
    np.testing.assert_allclose(r.wind_speed[::25], wind(r.time[::25]))


def test_run_accepts_numpy_seeds_and_refuses_string_speeds(gains):
    # issue 10, item 9: seed=np.int64(3) was refused, wind_speed="16" accepted
    a = sc.run("turbulent", seed=np.int64(3), controller=gains, duration=2.0)
    b = sc.run("turbulent", seed=3, controller=gains, duration=2.0)
    np.testing.assert_array_equal(a.wind_speed, b.wind_speed)
    with pytest.raises(TypeError, match="wind_speed must be a number in m/s, got '16'"):
        sc.run("frt", wind_speed="16", controller=gains, duration=2.0)
    with pytest.raises(TypeError, match="wind_speed must be a finite number, got the string '16'"):
        sc.frt("16", controller=gains, duration=2.0)


@pytest.mark.parametrize("v", [30.0, 11.0, 2.0])
def test_run_refuses_winds_outside_the_full_load_region_as_operating_points_does(gains, v, capsys):
    # issue 10, item 6: simulate frt --wind 30 ran, operating-points refuses it
    with pytest.raises(ValueError, match=r"wind_speed must lie in \[12, 25\] m/s \(the full-load region"):
        sc.run("frt", wind_speed=v, duration=2.0)
    assert main(["operating-points", "--wind", str(v)]) == 2
    assert "wind_speed must lie in [11.4" in capsys.readouterr().err


def test_a_wind_series_must_cover_the_run_and_excludes_seed_and_speed(gains):
    # issue 10, item 7: a 0-10 s series in a 100 s run was padded with its last value
    short = WindSeries([0.0, 10.0], [16.0, 16.0])
    with pytest.raises(ValueError, match=r"the wind series covers t = 0 .. 10 s, the run needs 0 .. 100 s"):
        sc.run("turbulent", wind=short, controller=gains)
    late = WindSeries([1.0, 20.0], [16.0, 16.0])
    with pytest.raises(ValueError, match=r"covers t = 1 .. 20 s"):
        sc.run("frt", wind=late, controller=gains, duration=5.0)
    with pytest.raises(ValueError, match="seed and a wind series exclude each other"):
        sc.run("turbulent", wind=short, seed=2, controller=gains, duration=5.0)
    with pytest.raises(ValueError, match="wind_speed and a wind series exclude each other"):
        sc.run("frt", wind=short, wind_speed=16.0, controller=gains, duration=5.0)
    storm = WindSeries([0.0, 5.0, 10.0], [16.0, 30.0, 16.0])
    with pytest.raises(ValueError, match=r"must stay within \[3, 25\] m/s .* got 30 m/s"):
        sc.run("frt", wind=storm, controller=gains, duration=10.0)


def test_short_durations_name_the_right_dt(gains):
    # issue 10, item 8: "dt must not exceed duration ... got 0.05 s" named the wind's step, not --dt
    with pytest.raises(ValueError, match=r"duration must be at least 0.05 s \(the sample step of the generated wind\)"):
        sc.run("turbulent", duration=0.01, output_dt=0.01, controller=gains)
    with pytest.raises(ValueError, match=r"output_dt must not exceed duration = 5 s, got 100"):
        sc.run("frt", duration=5.0, output_dt=100.0, controller=gains)
    with pytest.raises(ValueError, match=r"too many simulation steps: duration / dt = 1e\+09 s / 0.01 s"):
        sc.run("turbulent", duration=1e9, controller=gains)


# ------------------------------------------------------------------ command line
def _write(path, text):
    path.write_text(text, encoding="utf-8")
    return str(path)


@pytest.mark.parametrize(
    "argv, match",
    [
        (["simulate", "hurricane"], "unknown scenario 'hurricane'"),
        (["simulate", "frt", "--duration", "-1"], "duration must be > 0"),
        (["simulate", "gust", "--dt", "-0.01"], "dt must be > 0"),
        (["simulate", "frt", "--output-dt", "0"], "output_dt must be > 0"),
        (["simulate", "gust", "--seed", "2"], "turbulent scenarios only"),
        (["simulate", "frt", "--coordinates", "polar"], "--coordinates"),
    ],
)
def test_simulate_usage_errors_exit_2(argv, match, tmp_path, capsys):
    assert main(argv + ["--out", str(tmp_path / "o.csv")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("wtmrc: error: ") and match in err and err.count("\n") == 1


@pytest.mark.parametrize(
    "text, match",
    [
        ("time,speed\n0,16\n1,16\n", "lacks the column 'wind_speed'"),
        ("time,wind_speed\n0,16\n1,nan\n", "finite"),
        ("time,wind_speed\n0,16\n0,16\n", "strictly increasing"),
        ("time,wind_speed\n0,16\n1,-2\n", "must be > 0"),
    ],
)
def test_simulate_bad_wind_file_exit_2(text, match, tmp_path, capsys):
    path = _write(tmp_path / "wind.csv", text)
    assert main(["simulate", "turbulent", "--wind-file", path, "--out", str(tmp_path / "o.csv")]) == 2
    err = capsys.readouterr().err
    assert match in err and "Traceback" not in err


@pytest.mark.parametrize(
    "argv, match",
    [
        (["simulate", "frt", "--wind", "30"], "wind_speed must lie in [12, 25] m/s"),
        (["simulate", "turbulent", "--seed", "2", "--wind-file", "W"], "--seed and --wind-file exclude each other"),
        (["simulate", "frt", "--wind", "16", "--wind-file", "W"], "--wind and --wind-file exclude each other"),
        (["simulate", "turbulent", "--wind-file", "W"], "the wind series covers t = 0 .. 10 s, the run needs 0 .. 100 s"),
        (["simulate", "frt", "--duration", "5", "--output-dt", "100"], "output_dt must not exceed duration = 5 s"),
        (["simulate", "turbulent", "--duration", "1e9"], "too many simulation steps"),
        (["simulate", "frt", "--wind-file", "."], "cannot read the wind file '.': it is a folder"),
        (["simulate", "frt", "--wind-file", "BIN"], "not a UTF-8 text file"),
    ],
)
def test_simulate_refuses_contradictions_before_running(argv, match, tmp_path, capsys):
    wind = _write(tmp_path / "w.csv", "time,wind_speed\n0,16\n10,16\n")
    binary = tmp_path / "w.bin"
    binary.write_bytes(b"\x89PNG\r\n\x1a\n\xff\xfe")
    argv = [{"W": wind, "BIN": str(binary)}.get(a, a) for a in argv]
    out = tmp_path / "o.csv"
    assert main(argv + ["--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("wtmrc: error: ") and match in err and err.count("\n") == 1
    assert not out.exists()


def test_simulate_accepts_a_wind_file_with_a_byte_order_mark(tmp_path, capsys):
    path = tmp_path / "w.csv"
    path.write_bytes("\ufefftime,wind_speed\n0,16\n10,16.5\n".encode("utf-8"))
    assert main(["simulate", "frt", "--wind-file", str(path), "--out", str(tmp_path / "o.csv")]) == 0
    assert "ok, 501 samples" in capsys.readouterr().out


def test_simulate_missing_wind_file_exit_2(tmp_path, capsys):
    assert main(["simulate", "gust", "--wind-file", str(tmp_path / "none.csv"), "--out", str(tmp_path / "o.csv")]) == 2
    assert "cannot read the wind file" in capsys.readouterr().err


def test_simulate_without_traceback_in_a_subprocess(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "wtmrc", "simulate", "nope", "--out", str(tmp_path / "o.csv")],
                          capture_output=True, text=True)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr and "unknown scenario" in proc.stderr


@pytest.mark.skipif(not HAVE_DESIGN, reason="wtmrc.design (the paper's controller) is not installed")
def test_simulate_writes_the_csv(tmp_path, capsys):
    out = tmp_path / "frt.csv"
    assert main(["simulate", "frt", "--duration", "3", "--out", str(out)]) == 0
    assert "ok" in capsys.readouterr().out
    with open(out, newline="") as fh:
        rows = list(csv.reader(fh))
    assert tuple(rows[0]) == COLUMNS and len(rows) == 1 + 151


def test_figures_usage_errors(tmp_path, capsys):
    assert main(["figures", "--out", str(tmp_path), "--only", "nothing"]) == 2
    assert "unknown figure group" in capsys.readouterr().err
    f = tmp_path / "file"
    f.write_text("x")
    assert main(["figures", "--out", str(f), "--only", "turbine"]) == 2


@pytest.mark.skipif(not HAVE_DESIGN, reason="wtmrc.design (the paper's controller) is not installed")
def test_simulate_reports_a_divergence_with_exit_1(tmp_path, capsys):
    out = tmp_path / "speed.csv"
    assert main(["simulate", "speed-increase", "--duration", "30", "--controller", "mrc-block-diagonal",
                 "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert "diverged" in err and "rotor-performance table" in err and "Traceback" not in err
    with open(out, newline="") as fh:
        assert tuple(next(csv.reader(fh))) == COLUMNS
