"""``--measurements ideal|estimated`` of ``wtmrc simulate`` and ``wtmrc montecarlo`` (issue 12).

Runs are a few seconds of the turbulent scenario (16 m/s) in this process, so the
controller design is solved once.
"""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest

from wtmrc.cli import main
from wtmrc.measure.measured import ESTIMATE_COLUMNS
from wtmrc.plant.turbines import turbine_digest
from wtmrc.sim.simulator import COLUMNS


def _read(path):
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    header, body = rows[0], np.array(rows[1:], dtype=float)
    return header, {k: body[:, i] for i, k in enumerate(header)}


def _simulate(tmp_path, *extra, name="turbulent"):
    out = tmp_path / "run.csv"
    return main(["simulate", name, "--duration", "5", "--out", str(out), *extra]), out


@pytest.mark.parametrize("extra, match", [
    (["--measurements", "noisy"], r"--measurements must be one of ideal, estimated, got 'noisy'"),
    (["--measurements", "estimated", "--sensor-noise", "-0.5"], r"--sensor-noise must be >= 0 .* got -0\.5"),
    (["--measurements", "estimated", "--sensor-noise", "nan"], r"--sensor-noise must be a finite number, got nan"),
    (["--measurements", "estimated", "--sensor-noise", "inf"], r"--sensor-noise must be a finite number, got inf"),
    (["--sensor-noise", "2"], r"--sensor-noise applies to --measurements estimated only"),
    (["--wind-estimator", "ekf"], r"--wind-estimator applies to --measurements estimated only"),
    (["--measurements", "estimated", "--wind-estimator", "kalman"], r"--wind-estimator must be one of .* got 'kalman'"),
    (["--measurements", "estimated", "--turbine", "iea15mw"], r"NREL 5 MW's parameters only.*'iea15mw'"),
])
def test_simulate_bad_measurement_options_exit_2_naming_the_value(tmp_path, capsys, extra, match):
    import re

    status, out = _simulate(tmp_path, *extra)
    err = capsys.readouterr().err
    assert status == 2 and re.search(match, err), err
    assert not out.exists()  # refused before the run


def test_simulate_estimated_adds_the_estimates_and_the_premise_is_the_estimate(tmp_path, capsys):
    status, out = _simulate(tmp_path, "--measurements", "estimated", "--seed", "3")
    assert status == 0, capsys.readouterr().err
    header, est = _read(out)
    assert header == list(COLUMNS) + list(ESTIMATE_COLUMNS)
    for k in ESTIMATE_COLUMNS:
        assert np.all(np.isfinite(est[k]))
    (tmp_path / "ideal").mkdir()
    status, out_ideal = _simulate(tmp_path / "ideal", "--seed", "3")
    assert status == 0
    header_i, ideal = _read(out_ideal)
    assert header_i == list(COLUMNS)
    # the premise column is the controller's premise, built from the estimate: close to, not equal to, the true one
    z_true = ideal["premise"]
    diff = np.abs(est["premise"] - z_true)
    assert 0.0 < diff.max() < 1.0
    assert abs(est["wind_speed_estimate"] - est["wind_speed"]).mean() < 1.5  # it tracks the wind
    assert np.abs(est["rotor_speed_estimate"] - est["rotor_speed"]).max() < 0.02 * est["rotor_speed"].mean()
    assert np.array_equal(est["wind_speed"], ideal["wind_speed"])  # the same wind for the same seed


def test_simulate_estimated_is_reproducible_and_the_seed_sets_the_noise(tmp_path, capsys):
    runs = []
    for i, seed in enumerate(("2", "2", "4")):
        out = tmp_path / f"{i}.csv"
        assert main(["simulate", "turbulent", "--duration", "2", "--measurements", "estimated", "--seed", seed,
                     "--out", str(out)]) == 0
        runs.append(out.read_bytes())
    assert runs[0] == runs[1] and runs[0] != runs[2]
    capsys.readouterr()


def test_simulate_estimator_losing_track_is_a_divergence_with_its_time(tmp_path, capsys):
    # 100 times the sensor noise: the pitch reads 5 deg of noise and leaves the table (-5 .. 30 deg)
    status, out = _simulate(tmp_path, "--measurements", "estimated", "--sensor-noise", "100")
    err = capsys.readouterr().err
    assert status == 1
    assert "diverged: the drive-train observer got a pitch of" in err and "at t = " in err, err
    t_lost = float(err.split("at t = ")[1].split(" s")[0])
    header, body = _read(out)
    assert 0.0 < t_lost < 5.0 and body["time"][-1] <= t_lost + 1e-9  # the CSV holds the run up to it


def test_simulate_gust_with_estimates_runs_to_the_end(tmp_path, capsys):
    out = tmp_path / "gust.csv"
    assert main(["simulate", "gust", "--measurements", "estimated", "--out", str(out)]) == 0
    assert "ok, 1501 samples (t = 0 .. 30 s)" in capsys.readouterr().out


def test_montecarlo_measurements(tmp_path, capsys):
    csv_path = tmp_path / "mc.csv"
    base = ["montecarlo", "--seeds", "1", "--wind", "16", "--duration", "3", "--controllers", "mrc-2dof",
            "--workers", "1", "--no-progress", "--csv", str(csv_path)]
    assert main(base + ["--measurements", "sampled"]) == 2
    assert "--measurements must be one of ideal, estimated, got 'sampled'" in capsys.readouterr().err
    assert main(base + ["--measurements", "estimated", "--turbine", "iea15mw"]) == 2
    assert "NREL 5 MW's parameters only" in capsys.readouterr().err
    values = {}
    for kind in ("ideal", "estimated"):
        runs = tmp_path / f"{kind}.csv"
        assert main(base + ["--measurements", kind, "--runs-csv", str(runs)]) == 0
        header, body = _read_runs(runs)
        values[kind] = body
    capsys.readouterr()
    # the sensors change the run: the speed error is not the ideal one, and both are finite
    a, b = values["ideal"]["rotor_speed_rms_error"], values["estimated"]["rotor_speed_rms_error"]
    assert math.isfinite(a) and math.isfinite(b) and a != b


def _read_runs(path):
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 1
    row = rows[0]
    return list(row), {k: (float(v) if k.endswith(("error", "std", "del")) else v) for k, v in row.items()}


def test_montecarlo_log_of_estimated_runs_is_not_resumed_as_ideal(tmp_path, capsys):
    csv_path = tmp_path / "mc.csv"
    base = ["montecarlo", "--seeds", "1", "--wind", "16", "--duration", "2", "--controllers", "pi",
            "--workers", "1", "--no-progress", "--csv", str(csv_path)]
    log = tmp_path / "mc.csv.partial"  # where an interrupted campaign leaves its log: one of estimated runs
    from wtmrc.study.runlog import RunLog, campaign_settings
    from wtmrc.plant.turbine import nrel5mw

    settings = campaign_settings(duration=2.0, t_start=None, dt=0.01, params=nrel5mw())
    settings["turbine"] = turbine_digest("nrel5mw")  # the command's campaigns run on its turbine file
    RunLog(log, {**settings, "measurements": "estimated"}, resume=False).close()
    assert main(base + ["--resume"]) == 2
    assert "other settings" in capsys.readouterr().err and "measurements" in log.read_text()
    assert main(base + ["--resume", "--measurements", "estimated"]) == 0
    capsys.readouterr()


def test_simulate_estimated_seed_seeds_the_sensors_in_any_scenario(tmp_path, capsys):
    outs = []
    for seed in ("2", "3"):
        out = tmp_path / f"frt{seed}.csv"
        assert main(["simulate", "frt", "--duration", "2.5", "--measurements", "estimated", "--seed", seed,
                     "--out", str(out)]) == 0
        outs.append(_read(out)[1])
    assert not np.array_equal(outs[0]["generator_torque"], outs[1]["generator_torque"])
    assert np.array_equal(outs[0]["wind_speed"], outs[1]["wind_speed"])
    # with ideal measurements the seed still belongs to the turbulent scenario only
    assert main(["simulate", "frt", "--duration", "2.5", "--seed", "2", "--out", str(tmp_path / "i.csv")]) == 2
    assert "--seed applies to the turbulent scenarios only (turbulent, production, setpoint)" in capsys.readouterr().err


# --- --wind-field point|rotor-effective: what the simulated rotor sees (issue 12's wind-estimate target) ---


@pytest.mark.parametrize("name, value, match", [
    ("turbulent", "disc", r"--wind-field must be one of point, rotor-effective, got 'disc'"),
    # the gust is a rotor-wide event: the filter is refused outside the turbulent scenario
    ("gust", "rotor-effective", r"--wind-field rotor-effective applies to the turbulent scenarios only \(turbulent, production, setpoint\), not to 'gust'"),
])
def test_simulate_bad_wind_field_exits_2_naming_the_value(tmp_path, capsys, name, value, match):
    import re

    status, out = _simulate(tmp_path, "--wind-field", value, name=name)
    err = capsys.readouterr().err
    assert status == 2 and re.search(match, err), err
    assert not out.exists()


def test_simulate_rotor_effective_wind_is_the_filtered_series_and_estimates_follow_it(tmp_path, capsys):
    from wtmrc.plant.wind import rotor_effective_filter, turbulent_wind

    out = tmp_path / "eff.csv"
    assert main(["simulate", "turbulent", "--duration", "20", "--seed", "2", "--wind", "14", "--wind-field",
                 "rotor-effective", "--measurements", "estimated", "--out", str(out)]) == 0, capsys.readouterr().err
    _, eff = _read(out)
    w = rotor_effective_filter(turbulent_wind(14.0, 20.0, 0.05, seed=2), 63.0)
    # the CSV's wind is the wind the plant got: the rotor-effective series of the same seed
    assert np.max(np.abs(eff["wind_speed"] - w(eff["time"]))) < 1e-9
    point = tmp_path / "point.csv"
    assert main(["simulate", "turbulent", "--duration", "20", "--seed", "2", "--wind", "14",
                 "--measurements", "estimated", "--out", str(point)]) == 0
    _, pt = _read(point)
    after = eff["time"] >= 10.0

    def rms(d):
        return float(np.sqrt(np.mean((d["wind_speed_estimate"][after] - d["wind_speed"][after]) ** 2)))

    # issue 12's target (0.5 m/s) is met against the rotor-effective wind, missed against the point series
    assert rms(eff) < 0.5 < rms(pt)


def test_montecarlo_wind_field(tmp_path, capsys):
    base = ["montecarlo", "--seeds", "1", "--wind", "16", "--duration", "3", "--controllers", "pi",
            "--workers", "1", "--no-progress", "--csv", str(tmp_path / "mc.csv")]
    assert main(base + ["--wind-field", "hub"]) == 2
    assert "--wind-field must be one of point, rotor-effective, got 'hub'" in capsys.readouterr().err
    values = {}
    for field in ("point", "rotor-effective"):
        runs = tmp_path / f"{field}.csv"
        assert main(base + ["--wind-field", field, "--runs-csv", str(runs)]) == 0
        values[field] = _read_runs(runs)[1]["rotor_speed_rms_error"]
    capsys.readouterr()
    # the smooth wind moves the rotor less
    assert 0.0 < values["rotor-effective"] < values["point"]


def test_a_discon_controller_runs_on_another_turbines_sensors(tmp_path, capsys):
    # ROSCO runs its own estimators, so it needs only the sensors: on the IEA 15 MW the NREL 5 MW-class
    # levels scaled to its ratings (wtmrc.measure.turbine_sensors); the wtmrc estimators stay NREL 5 MW only
    out = tmp_path / "r.csv"
    base = ["simulate", "turbulent", "--wind", "16", "--duration", "20", "--turbine", "iea15mw",
            "--measurements", "estimated", "--out", str(out)]
    assert main(base + ["--controller", "rosco"]) == 0
    assert main(base + ["--controller", "mrc-2dof"]) == 2
    assert "NREL 5 MW's parameters only" in capsys.readouterr().err
    mc = ["montecarlo", "--seeds", "1", "--wind", "16", "--duration", "10", "--turbine", "iea15mw", "--workers", "1",
          "--no-progress", "--measurements", "estimated", "--csv", str(tmp_path / "mc.csv")]
    assert main(mc + ["--controllers", "rosco"]) == 0
    assert "no run diverged" in capsys.readouterr().out


def test_estimated_measurements_run_on_the_nrel5mw_with_another_table(tmp_path, capsys, monkeypatch):
    # nrel5mw-ccblade is the NREL 5 MW with CCBlade's wider table: its sensors are the NREL 5 MW's, and its
    # estimators take its own table (a lull past the shipped table's tip-speed ratio 14.5 is inside it)
    import wtmrc.study.measured_runs as R
    import wtmrc.study.montecarlo as M
    from wtmrc.plant.turbines import load_turbine

    out = tmp_path / "p.csv"
    assert main(["simulate", "production", "--controller", "mrc-envelope", "--wind", "6", "--seed", "8",
                 "--duration", "20", "--turbine", "nrel5mw-ccblade", "--measurements", "estimated",
                 "--out", str(out)]) == 0
    assert "ok, 1001 samples" in capsys.readouterr().out
    mc = ["montecarlo", "--scenario", "production", "--controllers", "mrc-envelope", "--seeds", "1", "--wind", "6",
          "--duration", "10", "--turbine", "nrel5mw-ccblade", "--workers", "1", "--no-progress",
          "--measurements", "estimated", "--csv", str(tmp_path / "mc.csv")]
    assert main(mc) == 0
    assert "no run diverged" in capsys.readouterr().out
    turbine = load_turbine("nrel5mw-ccblade")
    captured = []
    real = R.with_measurements
    monkeypatch.setattr(R, "with_measurements", lambda *a, **k: captured.append(k) or real(*a, **k))
    (record,) = M.run_batch([("mrc-envelope", "mrc-envelope", 6.0, 1, {})], duration=5.0, params=turbine.params,
                            measurements="estimated", turbine=turbine, scenario="production")
    assert not record.diverged and captured[0]["aero"] is turbine.aero()
