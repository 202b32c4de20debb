"""Tests of wtmrc.study: determinism (seeds, worker count), statistics, error paths, CLI."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from wtmrc.study import montecarlo as mc
from wtmrc.study.evaluation import compare_runs
from wtmrc.study.runlog import RunRecord
from wtmrc.study.montecarlo import MonteCarloResult, monte_carlo, seed_list

# Short runs: the torque steps of the turbulent scenario are at 10 .. 60 s, 12 s covers one.
SHORT = {"duration": 12.0, "wind_speeds": (14.0, 18.0), "progress": False}


@pytest.fixture(scope="module")
def one_worker():
    return monte_carlo(2, controllers=("pi", "mrc-block-diagonal"), workers=1, **SHORT)


def test_same_seeds_same_table_whatever_the_worker_count(one_worker):
    two = monte_carlo(2, controllers=("pi", "mrc-block-diagonal"), workers=2, **SHORT)
    three = monte_carlo(2, controllers=("pi", "mrc-block-diagonal"), workers=3, **SHORT)  # threads
    assert two.workers == 2 and three.workers == 3 and one_worker.workers == 1
    assert one_worker.summary_csv() == two.summary_csv() == three.summary_csv()
    assert one_worker.runs_csv() == two.runs_csv() == three.runs_csv()
    again = monte_carlo([1, 2], controllers=("pi", "mrc-block-diagonal"), workers=1, **SHORT)
    assert again.summary_csv() == one_worker.summary_csv()


def test_controllers_see_the_same_wind_and_seeds_differ(one_worker):
    r = one_worker
    assert r.seeds == (1, 2) and r.controllers == ("pi", "mrc-block-diagonal") and r.wind_speeds == (14.0, 18.0)
    assert len(r.runs) == 2 * 2 * 2
    assert [(x.controller, x.wind_speed, x.seed) for x in r.runs][:3] == [("pi", 14.0, 1), ("pi", 14.0, 2), ("pi", 18.0, 1)]
    a, b = r.metrics("pi", 14.0, 1), r.metrics("pi", 14.0, 2)
    assert a["rotor_speed_rms_error"] != b["rotor_speed_rms_error"]
    # a run on its own gives the same numbers as inside the Monte Carlo
    from wtmrc.control.pi import PIBaseline

    alone = mc.run_one(PIBaseline.tuned(), "pi", 14.0, 1, duration=12.0)
    assert alone.metrics == r.metrics("pi", 14.0, 1)


def test_interval_definitions(one_worker):
    from scipy import stats

    rows = {(x["controller"], x["wind_speed"], x["metric"]): x for x in one_worker.summary()}
    row = rows[("pi", 18.0, "rotor_speed_rms_error")]
    v = one_worker.values("pi", 18.0, "rotor_speed_rms_error")
    half = stats.t.ppf(0.975, 1) * np.std(v, ddof=1) / math.sqrt(2)
    assert row["n"] == 2 and row["n_diverged"] == 0
    assert row["mean"] == pytest.approx(v.mean())
    assert row["ci_low"] == pytest.approx(v.mean() - half) and row["ci_high"] == pytest.approx(v.mean() + half)
    assert row["p2_5"] == pytest.approx(np.percentile(v, 2.5)) and row["p97_5"] == pytest.approx(np.percentile(v, 97.5))
    diff = {(x["wind_speed"], x["metric"]): x for x in one_worker.paired_differences("mrc-block-diagonal", "pi")}
    d = one_worker.values("mrc-block-diagonal", 18.0, "shaft_torque_del") - one_worker.values("pi", 18.0, "shaft_torque_del")
    assert diff[(18.0, "shaft_torque_del")]["mean"] == pytest.approx(d.mean())
    assert "95 % t-interval of the mean" in one_worker.summary_text()


def test_stats_helper_small_samples():
    s = mc.sample_statistics([1.0])
    assert s["n"] == 1 and s["mean"] == 1.0 and math.isnan(s["ci_low"])
    s = mc.sample_statistics([math.nan, 2.0, 4.0])
    assert s["n"] == 2 and s["mean"] == 3.0
    assert mc.sample_statistics([])["n"] == 0


def _fake_result(diverged_seed=2):
    metrics = {k: 1.0 for k in mc.SUMMARY_METRICS}
    nan = {k: math.nan for k in mc.SUMMARY_METRICS}
    runs = tuple(
        RunRecord("pi", 16.0, s, s == diverged_seed, "simulation diverged: test" if s == diverged_seed else "ok",
                  nan if s == diverged_seed else dict(metrics))
        for s in (1, 2, 3)
    )
    return MonteCarloResult(runs, ("pi",), (16.0,), (1, 2, 3), 100.0, None, 1, 0.0)


def test_diverged_runs_are_counted_and_their_metrics_refused():
    r = _fake_result()
    rows = r.summary()
    assert all(x["n_diverged"] == 1 and x["n"] == 2 for x in rows)
    with pytest.raises(ValueError, match="diverged: controller 'pi', 16 m/s, seed 2"):
        r.metrics("pi", 16.0, 2)
    with pytest.raises(ValueError, match="1 run\\(s\\) that diverged"):
        r.values("pi", 16.0, "shaft_torque_del")
    with pytest.raises(ValueError, match="that diverged"):
        r.summary(strict=True)
    assert r.values("pi", 16.0, "shaft_torque_del", skip_diverged=True).tolist() == [1.0, 1.0]
    assert "pi 16 m/s: 1 of 3 (seeds 2)" in r.summary_text()
    assert r.divergence_counts() == {("pi", 16.0): 1}


def test_a_real_divergence_is_reported():
    # without its partial-load fallback the PI stalls the rotor in the lulls of 12 m/s turbulence (seed 17)
    r = monte_carlo([17], wind_speeds=[12.0], controllers=["pi-fl"], duration=100.0, workers=1, progress=False)
    assert r.runs[0].diverged and "tip-speed ratio" in r.runs[0].message
    with pytest.raises(ValueError, match="diverged"):
        r.metrics("pi-fl", 12.0, 17)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"seeds": 0}, "at least 1"),
        ({"seeds": -3}, "at least 1"),
        ({"seeds": []}, "must not be empty"),
        ({"seeds": [1, 1]}, "must not repeat"),
        ({"seeds": [1.5]}, "non-negative integers"),
        ({"controllers": ("mrc-2dof", "lqr")}, "unknown controller 'lqr'"),
        ({"controllers": ()}, "at least one controller"),
        ({"controllers": ("pi", "pi")}, "must not repeat"),
        ({"wind_speeds": (-1.0,)}, "wind_speeds"),
        ({"duration": 0.0}, "duration"),
        ({"t_start": 50.0, "duration": 20.0}, "t_start"),
        ({"workers": 0}, "workers"),
        ({"executor": "cluster"}, r"executor must be one of threads, processes .* got 'cluster'"),
    ],
)
def test_error_paths(kwargs, match):
    kwargs = {"progress": False, **kwargs}
    with pytest.raises(ValueError, match=match):
        monte_carlo(**kwargs)


def test_seeds_of_the_wrong_type():
    with pytest.raises(TypeError, match="seeds must be a count >= 1 or a sequence of seeds, got True"):
        monte_carlo(seeds=True, progress=False)


def test_campaign_executor_threads_with_numba_processes_when_asked():
    from wtmrc.sim.kernel import HAVE_NUMBA

    compiled = "threads" if HAVE_NUMBA else "processes"
    assert mc.campaign_executor(("mrc-2dof", "pi"), 2) == compiled
    assert mc.campaign_executor(("pi", "rosco"), 2) == compiled  # DISCON libraries run in the kernel too
    assert mc.campaign_executor("rosco", None) == compiled
    assert mc.campaign_executor("rosco", 2, executor="processes") == "processes"
    assert mc.campaign_executor(("pi", "rosco"), 1, executor="processes") == "serial"
    assert mc.campaign_executor(("pi", "rosco"), 1) == "serial"
    assert mc.campaign_executor(("pi",), 1, "tcp://127.0.0.1:8786") == "cluster"
    assert set(mc.EXECUTORS) == {"serial", "threads", "processes", "cluster"}
    with pytest.raises(ValueError, match="unknown controller 'lqr'"):
        mc.campaign_executor(("lqr",), 2)


def test_an_error_in_a_thread_stops_the_campaign(monkeypatch):
    real, calls = mc.run_chunk, []

    def failing(tasks, specs, options):
        calls.append(tasks[0][1][2])
        if tasks[0][1][2] == 3:
            raise RuntimeError("run 3 failed")
        return real(tasks, specs, options)

    monkeypatch.setattr(mc, "run_chunk", failing)
    with pytest.raises(RuntimeError, match="run 3 failed"):
        monte_carlo(40, wind_speeds=(14.0,), controllers=("pi",), duration=2.0, workers=2, progress=False)
    assert 3 in calls and len(calls) < 20  # the chunks not yet started were dropped


def test_seed_list():
    assert seed_list(3) == (1, 2, 3)
    assert seed_list([5, 0]) == (5, 0)


def test_cli(tmp_path, capsys):
    from wtmrc import cli

    out = tmp_path / "mc.csv"
    runs = tmp_path / "runs.csv"
    status = cli.main(["montecarlo", "--seeds", "1", "--wind", "16", "--duration", "5", "--controllers", "pi",
                       "--csv", str(out), "--runs-csv", str(runs), "--workers", "1", "--no-progress"])
    assert status == 0
    text = capsys.readouterr().out
    assert "rotor_speed_rms_error" in text and "no run diverged" in text
    assert out.read_text().startswith("controller,wind_speed,metric,unit,n,n_diverged,mean,ci_low,ci_high,p2_5,p97_5")
    assert len(runs.read_text().splitlines()) == 2
    for argv, message in (
        (["montecarlo", "--seeds", "0"], "the number of seeds must be at least 1, got 0"),
        (["montecarlo", "--controllers", "lqr"], "unknown controller 'lqr'"),
    ):
        assert cli.main(argv) == 2
        err = capsys.readouterr().err.strip()
        assert err.startswith("wtmrc: error: ") and message in err and "\n" not in err


def test_cli_strict_divergence_exits_2(tmp_path, capsys):
    from wtmrc import cli

    argv = ["montecarlo", "--seeds", "17", "--wind", "12", "--controllers", "pi-fl", "--workers", "2",
            "--no-progress", "--csv", str(tmp_path / "x.csv")]
    # seeds 1..17 at 12 m/s: several stall without the fallback; --strict makes it an error
    assert cli.main(argv + ["--strict"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("wtmrc: error: metrics requested on") and "\n" not in err
    assert "the 17 runs are kept in" in err and (tmp_path / "x.csv.partial").exists()


def test_plots_and_paired_runs(one_worker, tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from wtmrc.control.pi import PIBaseline
    from wtmrc.control.pi_tuning import tune_pitch_pi
    from wtmrc.report.plots._style import save_figure
    from wtmrc.report.plots.comparison import (
        plot_frt_pair,
        plot_gain_schedule,
        plot_intervals,
        plot_paired_runs,
    )
    from wtmrc.study.scenarios import frt, turbulent
    from wtmrc.plant.turbine import nrel5mw

    p = nrel5mw()
    pi = PIBaseline(tune_pitch_pi(p), p)
    runs = {"pi": turbulent(16.0, seed=1, duration=5.0, controller=pi),
            "pi-cp": turbulent(16.0, seed=1, duration=5.0, controller=PIBaseline.tuned(p, torque_mode="constant_power"))}
    faults = {"pi": frt(controller=pi, duration=4.5, fault_mode="remove-torque")}
    for k, fig in enumerate((plot_gain_schedule(pi.schedule), plot_paired_runs(runs, p, title="t"),
                             plot_frt_pair(faults, p), plot_intervals(one_worker), plot_intervals(_fake_result()))):
        a = save_figure(fig, tmp_path / f"a{k}.png").read_bytes()
        assert save_figure(fig, tmp_path / f"b{k}.png").read_bytes() == a  # byte-stable
        plt.close(fig)
    rows = compare_runs(runs, p)
    assert rows[0]["key"] == "diverged" and rows[0]["pi"] == "no"
    assert {r["key"] for r in rows[1:]} == set(mc.SUMMARY_METRICS)
    with_decay = compare_runs(faults, p, t_event=2.15)
    decay = {r["key"]: r["pi"] for r in with_decay}
    assert 0.5 < decay["torsion_decay_ratio"] < 0.95 and 1.0 < decay["torsion_damping_ratio"] < 10.0


def test_comparison_rows(one_worker):
    rows = one_worker.comparison("mrc-block-diagonal", "pi")
    assert len(rows) == len(mc.SUMMARY_METRICS) * 2
    assert {r["better"] for r in rows} <= {"mrc-block-diagonal", "pi", "-", "—"}
    r = next(x for x in rows if x["key"] == "rotor_speed_rms_error" and x["wind_speed"] == 18.0)
    assert r["diff_mean"] == pytest.approx(r["mean_a"] - r["mean_b"])
    with pytest.raises(ValueError, match="not in this result"):
        one_worker.comparison("mrc-block-diagonal", "pi-cp")


# ------------------------------------------------------------------ issue 10: runs that fail cleanly
def test_leaving_the_table_at_24_and_25_m_s_is_a_counted_divergence():
    # item 1: 3 of 12 seeds at 24/25 m/s raised a raw ValueError from record() and ended the campaign
    r = monte_carlo(6, wind_speeds=(24.0, 25.0), controllers=("mrc-block-diagonal",), workers=1, progress=False)
    bad = r.diverged_runs
    assert len(bad) >= 2 and len(bad) < len(r.runs)
    for run in bad:
        assert "left the rotor-performance table" in run.message and "t = " in run.message
        assert "pitch" in run.message and "outside the table's -5 .. 30 deg" in run.message
    rows = {(row["wind_speed"], row["metric"]): row for row in r.summary()}
    assert rows[(24.0, "pitch_travel_deg")]["n_diverged"] + rows[(25.0, "pitch_travel_deg")]["n_diverged"] == len(bad)


def test_cli_campaign_at_24_m_s_writes_its_csv(tmp_path, capsys):
    from wtmrc.cli import main

    csv_path = tmp_path / "mc.csv"
    assert main(["montecarlo", "--seeds", "2", "--wind", "24", "--controllers", "mrc-block-diagonal", "--no-progress",
                 "--workers", "1", "--csv", str(csv_path)]) == 0
    assert csv_path.exists() and not (tmp_path / "mc.csv.partial").exists()
    assert "diverged runs (left out of the statistics): mrc-block-diagonal 24 m/s: 1 of 2 (seeds 1)" in capsys.readouterr().out


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(seeds=10**9), r"too many Monte Carlo runs: seeds x wind speeds x controllers = 1000000000 x 4 x 2"),
        (dict(seeds=2, duration=1e9), r"too many simulation steps"),
        (dict(seeds=2, wind_speeds=[30.0]), r"wind_speeds must lie in \[12, 25\] m/s"),
        (dict(seeds=2, wind_speeds=[11.0], controllers=["pi"]), r"wind_speeds must lie in \[11.4"),
    ],
)
def test_sizes_and_speeds_are_checked_before_any_run(kwargs, match):
    # item 5: --seeds 1000000000 was a MemoryError; item 6: speeds as operating-points checks them
    with pytest.raises(ValueError, match=match):
        monte_carlo(progress=False, **kwargs)


#: ``wtmrc montecarlo`` options of a campaign on threads (the default) and one on processes (a DISCON library).
_ON = {"threads": ("--controllers", "pi"),
       "processes": ("--controllers", "rosco", "--torque-reference", "rated", "--executor", "processes")}


def _start_campaign(tmp_path, *extra, on="threads"):
    """``wtmrc montecarlo`` in its own process group, with SIGINT at its default (a terminal's Ctrl-C)."""
    import signal
    import subprocess
    import sys

    def default_sigint():
        signal.signal(signal.SIGINT, signal.SIG_DFL)

    csv_path = tmp_path / "mc.csv"
    proc = subprocess.Popen(
        [sys.executable, "-m", "wtmrc", "montecarlo", "--seeds", "10000", *_ON[on], "--wind", "14",
         "--duration", "30", "--workers", "2", "--no-progress", "--csv", str(csv_path), *extra],
        preexec_fn=default_sigint, start_new_session=True, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    log = tmp_path / "mc.csv.partial"
    import time

    t0 = time.time()
    while time.time() - t0 < 60:
        if log.exists() and len(log.read_text().splitlines()) >= 2 + 4:
            break
        time.sleep(0.05)
    else:
        import os
        import signal

        os.killpg(proc.pid, signal.SIGKILL)  # the parent and its workers
        proc.communicate()
        pytest.fail("the campaign did not log 4 runs within 60 s")
    return proc, log


@pytest.mark.parametrize("on", ["threads", "processes"])
@pytest.mark.parametrize("target", ["parent", "group"])
def test_ctrl_c_stops_within_2_s_leaves_no_worker_and_keeps_the_runs(tmp_path, target, on):
    # item 2: SIGINT to the parent left the workers at 100 % CPU; to the group it lost every run
    import os
    import signal
    import time

    psutil = pytest.importorskip("psutil")
    proc, log = _start_campaign(tmp_path, on=on)
    workers = psutil.Process(proc.pid).children(recursive=True)
    if on == "threads":
        assert workers == []  # the runs are threads of the campaign's process
    else:
        assert len(workers) >= 2  # the local Dask cluster's worker processes
    t0 = time.perf_counter()
    if target == "group":
        os.killpg(proc.pid, signal.SIGINT)
    else:
        os.kill(proc.pid, signal.SIGINT)
    out, err = proc.communicate(timeout=30)
    elapsed = time.perf_counter() - t0
    assert proc.returncode == 130 and elapsed < 2.0
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith("wtmrc: interrupted: ") and "runs finished, kept in" in err and "--resume" in err
    time.sleep(0.2)
    alive = [p.pid for p in workers if p.is_running() and p.status() != psutil.STATUS_ZOMBIE]
    assert alive == []
    kept = int(err.split("interrupted: ")[1].split(" of ")[0])
    assert kept >= 4 and len(log.read_text().splitlines()) == 2 + kept
    assert not (tmp_path / "mc.csv").exists()


def test_a_killed_worker_is_named_and_the_runs_are_kept(tmp_path):
    # item 5: a killed worker gave the misleading "call under __main__" message
    import os
    import signal

    psutil = pytest.importorskip("psutil")
    proc, log = _start_campaign(tmp_path, on="processes")
    worker = next(p for p in psutil.Process(proc.pid).children() if "resource_tracker" not in " ".join(p.cmdline()))
    os.kill(worker.pid, signal.SIGKILL)
    out, err = proc.communicate(timeout=30)
    assert proc.returncode == 1 and err.count("\n") == 1 and "Traceback" not in err
    # the killed worker is named with its signal; which signal is reported races with the pool's SIGTERM
    # of the other workers (seen once in CI: 15 instead of 9), so the number itself is not pinned
    assert re.search(r"worker process was killed by signal (9|15)\b", err) and "__main__" not in err
    assert "kept in" in err and log.exists()
    proc2_kids = [p for p in psutil.process_iter() if p.pid == worker.pid and p.status() != psutil.STATUS_ZOMBIE]
    assert proc2_kids == []


def _reference_files(main, argv, tmp_path):
    """Run the campaign ``argv`` to the end once: its summary and runs CSV, then removed for the run under test."""
    assert main(argv) == 0
    reference = (tmp_path / "mc.csv").read_text(), (tmp_path / "runs.csv").read_text()
    for f in ("mc.csv", "runs.csv"):
        (tmp_path / f).unlink()
    return reference


def test_cli_resume_continues_without_redoing(tmp_path, monkeypatch, capsys):
    from wtmrc.cli import main
    from wtmrc.exceptions import CampaignInterrupted

    argv = ["montecarlo", "--seeds", "3", "--controllers", "pi", "--wind", "14", "--duration", "6",
            "--workers", "1", "--no-progress", "--csv", str(tmp_path / "mc.csv"),
            "--runs-csv", str(tmp_path / "runs.csv")]
    reference = _reference_files(main, argv, tmp_path)
    real, calls = mc.run_batch, []

    def interrupting(runs, **kwargs):
        calls.extend(r[3] for r in runs)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(runs, **kwargs)

    monkeypatch.setattr(mc, "run_batch", interrupting)
    assert main(argv) == 130
    assert "interrupted: 1 of 3 runs finished, kept in" in capsys.readouterr().err
    assert (tmp_path / "runs.csv.partial").exists() and not (tmp_path / "mc.csv").exists()
    assert main(argv) == 2  # the log is not silently overwritten
    assert "add --resume" in capsys.readouterr().err
    calls.clear()
    monkeypatch.setattr(mc, "run_batch", lambda runs, **k: (calls.extend(r[3] for r in runs), real(runs, **k))[1])
    assert main(argv + ["--resume"]) == 0
    assert calls == [2, 3]
    assert ((tmp_path / "mc.csv").read_text(), (tmp_path / "runs.csv").read_text()) == reference
    assert not (tmp_path / "runs.csv.partial").exists()


def test_ctrl_c_on_threads_keeps_the_finished_runs_and_resume_completes(tmp_path, monkeypatch, capsys):
    from wtmrc.cli import main

    argv = ["montecarlo", "--seeds", "8", "--controllers", "pi", "--wind", "14", "--duration", "4",
            "--workers", "2", "--no-progress", "--csv", str(tmp_path / "mc.csv"),
            "--runs-csv", str(tmp_path / "runs.csv")]
    reference = _reference_files(main, argv, tmp_path)
    real, calls = mc.run_batch, []

    def interrupting(runs, **kwargs):  # in a worker thread: the chunk of seeds 5, 6 is the Ctrl-C
        if 5 in [r[3] for r in runs]:
            raise KeyboardInterrupt
        return real(runs, **kwargs)

    monkeypatch.setattr(mc, "run_batch", interrupting)
    assert main(argv) == 130
    err = capsys.readouterr().err
    assert "interrupted: " in err and "runs finished, kept in" in err
    logged = {int(line.split(",")[2]) for line in (tmp_path / "runs.csv.partial").read_text().splitlines()[2:]}
    assert 5 not in logged and 6 not in logged and not (tmp_path / "mc.csv").exists()
    monkeypatch.setattr(mc, "run_batch", lambda runs, **k: (calls.extend(r[3] for r in runs), real(runs, **k))[1])
    assert main(argv + ["--resume"]) == 0
    assert sorted(calls) == sorted(set(range(1, 9)) - logged)  # nothing run twice
    assert ((tmp_path / "mc.csv").read_text(), (tmp_path / "runs.csv").read_text()) == reference


# ------------------------------------------------------------------ issue 11: the Dask engine
#: A test cluster without dashboard, its HTTP server on a free loopback port (not 8787, which may be taken).
_NO_HTTP = {"dashboard_address": None, "scheduler_kwargs": {"dashboard": False, "dashboard_address": "127.0.0.1:0"}}


def test_run_chunk_is_the_unit_of_work():
    from wtmrc.plant.turbine import nrel5mw
    from wtmrc.study.registry import campaign_controller

    p = nrel5mw()
    specs = {"pi": campaign_controller("pi", p)}
    options = {"duration": 5.0, "t_start": None, "params": p, "dt": 0.01}
    out = mc.run_chunk([(7, ("pi", 14.0, 1)), (3, ("pi", 14.0, 2))], specs, options)
    assert [i for i, _ in out] == [7, 3] and [r.seed for _, r in out] == [1, 2]
    from wtmrc.control.pi import PIBaseline

    assert out[0][1].metrics == mc.run_one(PIBaseline.tuned(), "pi", 14.0, 1, duration=5.0).metrics


def test_an_existing_cluster_gives_byte_identical_files(tmp_path, capsys):
    # a cluster started apart from the campaign (as `dask scheduler` + `dask worker` would), its address passed
    from distributed import LocalCluster

    from wtmrc.cli import main

    argv = ["montecarlo", "--seeds", "2", "--wind", "14", "18", "--duration", "6", "--controllers", "pi",
            "mrc-block-diagonal", "--no-progress"]
    out = {}
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, silence_logs=50, **_NO_HTTP) as cluster:
        for where, extra in (("local", ["--workers", "2"]), ("remote", ["--scheduler", cluster.scheduler_address])):
            files = tmp_path / f"{where}.csv", tmp_path / f"{where}-runs.csv"
            assert main(argv + extra + ["--csv", str(files[0]), "--runs-csv", str(files[1])]) == 0
            out[where] = tuple(f.read_bytes() for f in files)
            assert "with 2 worker(s)" in capsys.readouterr().out
    assert out["local"] == out["remote"]
    assert out["local"][1].count(b"\n") == 1 + 2 * 2 * 2


@pytest.mark.parametrize("address", ["127.0.0.1:8786", "http://127.0.0.1:8786", "tcp://127.0.0.1", "tcp://h:70000",
                                     "tcp://:8786", ""])
def test_a_malformed_scheduler_address_exits_2(tmp_path, capsys, address):
    from wtmrc.cli import main

    assert main(["montecarlo", "--seeds", "1", "--scheduler", address, "--csv", str(tmp_path / "x.csv")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("wtmrc: error: --scheduler must be an address tcp://HOST:PORT") and repr(address) in err
    assert "\n" not in err and not (tmp_path / "x.csv.partial").exists()
    with pytest.raises(ValueError, match="scheduler must be an address tcp://HOST:PORT"):
        monte_carlo(1, controllers=("pi",), scheduler=address, progress=False)


def test_an_unreachable_scheduler_exits_1_naming_it(tmp_path, capsys, monkeypatch):
    import socket
    import time

    from wtmrc.study import cluster
    from wtmrc.cli import main

    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        address = f"tcp://127.0.0.1:{s.getsockname()[1]}"
    monkeypatch.setattr(cluster, "CONNECT_TIMEOUT", 1.0)
    t0 = time.perf_counter()
    assert main(["montecarlo", "--seeds", "1", "--wind", "14", "--controllers", "pi", "--no-progress",
                 "--scheduler", address, "--csv", str(tmp_path / "x.csv")]) == 1
    assert time.perf_counter() - t0 < 10.0
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"wtmrc: error: no Dask scheduler answered at {address!r} within 1 s")
    assert "\n" not in err and "Traceback" not in err and not (tmp_path / "x.csv").exists()


def test_a_scheduler_without_workers_is_named(monkeypatch):
    from distributed import LocalCluster

    from wtmrc.study import cluster
    from wtmrc.exceptions import ClusterUnavailable

    monkeypatch.setattr(cluster, "CONNECT_TIMEOUT", 0.5)
    with LocalCluster(n_workers=0, processes=False, protocol="tcp://", silence_logs=50, **_NO_HTTP) as empty:
        with pytest.raises(ClusterUnavailable, match="has no worker"):
            monte_carlo(1, wind_speeds=(14.0,), controllers=("pi",), duration=2.0, progress=False,
                        scheduler=empty.scheduler_address)


def test_torque_reference_rated_holds_rated_torque_and_is_checked():
    from wtmrc.control.pi import PIBaseline

    steps = mc.run_one(PIBaseline.tuned(), "pi", 16.0, 1, duration=12.0)
    rated = mc.run_one(PIBaseline.tuned(), "pi", 16.0, 1, duration=12.0, torque_reference="rated")
    # the paper's first step (to 0.5 p.u. at 10 s) changes the torque the PI tracks; at rated it does not
    assert steps.metrics["generator_torque_rms_error"] != rated.metrics["generator_torque_rms_error"]
    with pytest.raises(ValueError, match="torque_reference must be one of steps, rated, got 'ramp'"):
        monte_carlo(1, controllers=("pi",), torque_reference="ramp", progress=False)


def test_ended_early_rows_count_the_runs_that_ended_by_reason():
    from wtmrc.study.montecarlo import MonteCarloResult
    from wtmrc.study.runlog import RunRecord

    messages = {1: "", 2: "the operating point left the rotor-performance table at t = 3 s: tip-speed ratio 14.6",
                3: "rotor speed 1.31 p.u. above the limit 1.3 at t = 9 s", 4: "the drive-train observer lost track"}
    runs = tuple(RunRecord(c, v, s, bool(m), m) for c in ("a", "b") for v in (6.0, 8.0) for s, m in messages.items()
                 if c == "a" or v == 8.0 or not m)
    mc = MonteCarloResult(runs, ("a", "b"), (6.0, 8.0), tuple(messages), 10.0, None, 1, 0.0)
    rows = {(r["controller"], r["wind_speed"]): r for r in mc.ended_early_rows()}
    assert rows["a", 6.0] == {"controller": "a", "wind_speed": 6.0, "runs": 4, "ended_early": 3, "left_table": 1,
                              "overspeed": 1, "other": 1, "seeds_ended": [2, 3, 4]}
    assert rows["b", 6.0]["runs"] == 1 and rows["b", 6.0]["ended_early"] == 0 and rows["b", 6.0]["seeds_ended"] == []
    assert rows["b", 8.0]["ended_early"] == 3


def test_a_campaign_reuses_the_runs_of_an_earlier_one_of_the_same_settings(monkeypatch):
    """The lent runs are not run again, and the result is the campaign's without them."""
    settings = {"controllers": ("pi",), "duration": 5.0, "progress": False, "workers": 1}
    first = monte_carlo(2, wind_speeds=(16.0,), **settings)
    plain = monte_carlo(3, wind_speeds=(16.0, 18.0), **settings)
    ran = []
    execute = mc._execute

    def counting(pending, *args, **kwargs):
        ran.extend(task for _, task in pending)
        return execute(pending, *args, **kwargs)

    monkeypatch.setattr(mc, "_execute", counting)
    again = monte_carlo(3, wind_speeds=(16.0, 18.0), reuse=first, **settings)
    assert ran == [("pi", 16.0, 3), ("pi", 18.0, 1), ("pi", 18.0, 2), ("pi", 18.0, 3)]
    assert again.runs_csv() == plain.runs_csv() and again.summary_csv() == plain.summary_csv()
    assert again.settings == plain.settings == first.settings


def test_reuse_refuses_a_campaign_of_other_settings_before_any_run(monkeypatch):
    first = monte_carlo(1, wind_speeds=(16.0,), controllers=("pi",), duration=5.0, progress=False, workers=1)
    other_table = monte_carlo(1, wind_speeds=(16.0,), controllers=("pi",), duration=5.0, progress=False, workers=1,
                              turbine="nrel5mw-ccblade")   # the NREL 5 MW's parameters, another table
    monkeypatch.setattr(mc, "_execute", lambda *a, **k: pytest.fail("a run started"))
    with pytest.raises(ValueError, match=r"reuse\[0\] has other settings .*'duration': \(5\.0, 6\.0\)"):
        monte_carlo(1, wind_speeds=(16.0,), controllers=("pi",), duration=6.0, progress=False, workers=1, reuse=first)
    with pytest.raises(ValueError, match=r"'measurements': \(None, 'estimated'\)"):
        monte_carlo(1, wind_speeds=(16.0,), controllers=("pi",), duration=5.0, progress=False, workers=1,
                    measurements="estimated", reuse=[first])
    with pytest.raises(ValueError, match=r"'turbine': \('[0-9a-f]{16}', None\)"):
        monte_carlo(1, wind_speeds=(16.0,), controllers=("pi",), duration=5.0, progress=False, workers=1,
                    reuse=other_table)
    with pytest.raises(TypeError, match=r"reuse\[1\] must be a MonteCarloResult, got dict"):
        monte_carlo(1, wind_speeds=(16.0,), controllers=("pi",), duration=5.0, progress=False, workers=1,
                    reuse=[first, {}])


def test_a_log_of_another_table_is_not_resumed(tmp_path):
    """nrel5mw-ccblade has the NREL 5 MW's parameters and another table: its log names the table."""
    log = tmp_path / "mc.partial"
    settings = {"wind_speeds": (16.0,), "controllers": ("pi",), "duration": 2.0, "progress": False, "workers": 1}
    monte_carlo(1, log_path=log, turbine="nrel5mw-ccblade", **settings)
    with pytest.raises(ValueError, match="other settings.*turbine"):
        monte_carlo(1, log_path=log, resume=True, turbine="nrel5mw", **settings)
    assert monte_carlo(1, log_path=log, resume=True, turbine="nrel5mw-ccblade", **settings).runs
