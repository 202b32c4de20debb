"""Sweep of issue 10's probes: every one ends without a traceback and without lost results.

Run with ``python benchmarks/sweep_failures.py`` (about 1.5 minutes on two cores;
``--quick`` leaves out the SCS synthesis, up to its 45 s ``--time-limit``). Each probe runs ``python -m wtmrc``
in a fresh temporary folder (or calls the API) and checks the exit status, that
stderr holds at most one message line and no traceback, and what must be on disk
afterwards (the results that must not be lost). Prints one line per probe and a
total; exit status 1 if any probe fails.
"""

from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

PY = [sys.executable, "-m", "wtmrc"]


def _default_sigint():
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _run(argv, cwd, timeout=300):
    t0 = time.perf_counter()
    proc = subprocess.run(PY + argv, cwd=cwd, capture_output=True, text=True, timeout=timeout)
    return proc.returncode, proc.stderr, time.perf_counter() - t0


def _message_lines(err: str) -> list[str]:
    return [line for line in err.splitlines()
            if line.strip() and not line.startswith(("usage:", " ", "monte carlo:", "wtmrc design ["))]


def cli_probes(quick: bool):
    """(item, argv, allowed exit statuses, files that must exist afterwards, setup)."""
    wind10 = "time,wind_speed\n0,16\n10,16\n"
    bom = "\ufefftime,wind_speed\n0,16\n10,16.5\n"
    probes = [
        ("1", ["montecarlo", "--seeds", "2", "--wind", "24", "--controllers", "mrc-block-diagonal", "--no-progress"], {0},
         ["montecarlo.csv"], {}),
        ("1", ["montecarlo", "--seeds", "6", "--wind", "24", "25", "--controllers", "mrc-block-diagonal", "--no-progress",
               "--runs-csv", "runs.csv"], {0}, ["montecarlo.csv", "runs.csv"], {}),
        ("3", ["montecarlo", "--seeds", "20", "--csv", "nodir/x.csv"], {2}, [], {}),
        ("3", ["montecarlo", "--seeds", "2", "--runs-csv", "nodir/r.csv"], {2}, [], {}),
        ("4", ["montecarlo", "--seeds", "2", "--csv", "s.csv", "--runs-csv", "s.csv"], {2}, [], {}),
        ("4", ["simulate", "frt", "--out", "/dev/null"], {2}, [], {}),
        ("5", ["operating-points", "--table", "missing.txt"], {2}, [], {}),
        ("5", ["operating-points", "--table", "."], {2}, [], {}),
        ("5", ["baseline", "--table", "missing.txt"], {2}, [], {}),
        ("5", ["baseline", "--table", "."], {2}, [], {}),
        ("5", ["design", "--json", "nodir/d.json"], {2}, [], {}),
        ("5", ["design", "--solver", "NOPE"], {2}, [], {}),
        ("5", ["figures", "--out", "/proc/wtmrc-figures"], {2}, [], {}),
        ("5", ["simulate", "frt", "--duration", "1e9", "--out", "o.csv"], {2}, [], {}),
        ("5", ["simulate", "turbulent", "--duration", "1e9", "--out", "o.csv"], {2}, [], {}),
        ("5", ["montecarlo", "--seeds", "1000000000"], {2}, [], {}),
        ("6", ["simulate", "frt", "--wind", "30", "--out", "o.csv"], {2}, [], {}),
        ("6", ["simulate", "gust", "--wind", "8", "--out", "o.csv"], {2}, [], {}),
        ("6", ["montecarlo", "--seeds", "2", "--wind", "30"], {2}, [], {}),
        ("7", ["simulate", "turbulent", "--wind-file", "w10.csv", "--out", "o.csv"], {2}, [], {"w10.csv": wind10}),
        ("7", ["simulate", "turbulent", "--seed", "3", "--wind-file", "w10.csv", "--duration", "10", "--out", "o.csv"],
         {2}, [], {"w10.csv": wind10}),
        ("7", ["simulate", "frt", "--duration", "5", "--output-dt", "100", "--out", "o.csv"], {2}, [], {}),
        ("7", ["figures", "--out", ""], {2}, [], {}),
        ("8", ["simulate", "turbulent", "--duration", "0.01", "--output-dt", "0.01", "--out", "o.csv"], {2}, [], {}),
        ("8", ["simulate", "frt", "--wind-file", "w.bin", "--out", "o.csv"], {2}, [], {"w.bin": b"\x89PNG\r\n\xff\xfe"}),
        ("8", ["simulate", "frt", "--wind-file", "bom.csv", "--out", "o.csv"], {0}, ["o.csv"], {"bom.csv": bom}),
        ("9", ["baseline", "--zeta", "0.01"], {2}, [], {}),
        ("ok", ["simulate", "frt", "--out", "o.csv"], {0}, ["o.csv"], {}),
    ]
    if not quick:
        probes.append(("5", ["design", "--solver", "SCS", "--json", "d.json"], {0, 1}, [], {}))
    return probes


def _start_campaign(cwd: Path, runs_logged: int):
    """A long ``wtmrc montecarlo`` in its own process group, once ``runs_logged`` runs are in its log."""
    proc = subprocess.Popen(PY + ["montecarlo", "--seeds", "10000", "--no-progress"], cwd=cwd,
                            preexec_fn=_default_sigint, start_new_session=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    log = cwd / "montecarlo.csv.partial"
    t0 = time.time()
    while time.time() - t0 < 90 and not (log.exists() and len(log.read_text().splitlines()) >= 2 + runs_logged):
        time.sleep(0.05)
    return proc, log


def interrupt_probe(target: str, cwd: Path) -> tuple[bool, str]:
    """Ctrl-C (SIGINT) to the parent or its group: exit 130 within 2 s, no worker left, runs kept."""
    import psutil

    proc, log = _start_campaign(cwd, runs_logged=4)
    kids = psutil.Process(proc.pid).children(recursive=True)
    t1 = time.perf_counter()
    (os.killpg if target == "group" else os.kill)(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    stop = time.perf_counter() - t1
    time.sleep(0.3)
    alive = [k.pid for k in kids if k.is_running() and k.status() != psutil.STATUS_ZOMBIE]
    try:
        reported = int(err.split("interrupted: ")[1].split(" of ")[0])
    except (IndexError, ValueError):
        reported = -1
    kept = len(log.read_text().splitlines()) - 2 if log.exists() else 0
    ok = (proc.returncode == 130 and stop < 2.0 and not alive and reported == kept and kept > 0
          and "Traceback" not in err and len(_message_lines(err)) == 1)
    # resume: only the missing runs of a smaller grid are run, the log is then removed
    rc, err2, _ = _run(["montecarlo", "--seeds", "3", "--wind", "12", "--no-progress", "--resume"], cwd)
    ok = ok and rc == 0 and (cwd / "montecarlo.csv").exists() and not log.exists()
    return ok, (f"exit {proc.returncode}, stopped in {stop:.2f} s, {len(alive)} worker(s) left, "
                f"{kept} runs kept (message says {reported}); --resume exit {rc}")


def killed_worker_probe(cwd: Path) -> tuple[bool, str]:
    import psutil

    proc, log = _start_campaign(cwd, runs_logged=2)
    worker = next(p for p in psutil.Process(proc.pid).children() if "resource_tracker" not in " ".join(p.cmdline()))
    os.kill(worker.pid, signal.SIGKILL)
    _, err = proc.communicate(timeout=60)
    kept = len(log.read_text().splitlines()) - 2 if log.exists() else 0
    ok = (proc.returncode == 1 and "killed by signal 9" in err and "__main__" not in err and kept > 0
          and "Traceback" not in err and len(_message_lines(err)) == 1)
    return ok, f"exit {proc.returncode}, {kept} runs kept: {err.strip()[:90]}..."


def api_probes() -> list[tuple[str, str, bool, str]]:
    import numpy as np

    from wtmrc.study import registry
    from wtmrc.study import scenarios as sc
    from wtmrc.plant.cq_table import PiecewiseBicubic
    from wtmrc.sim.simulator import simulate

    out = []

    def expect_error(item, label, fn, words):
        try:
            fn()
        except ValueError as exc:
            out.append((item, label, all(w in str(exc) for w in words), str(exc)[:100]))
        except Exception as exc:  # noqa: BLE001 - a probe reports anything else as a failure
            out.append((item, label, False, f"{type(exc).__name__}: {exc}"[:100]))
        else:
            out.append((item, label, False, "accepted"))

    try:
        r = sc.run("turbulent", seed=np.int64(3), duration=2.0)
        out.append(("9", "scenarios.run(seed=np.int64(3))", not r.diverged, "ok"))
    except Exception as exc:  # noqa: BLE001
        out.append(("9", "scenarios.run(seed=np.int64(3))", False, f"{type(exc).__name__}: {exc}"[:100]))
    expect_error("9", 'scenarios.run(wind_speed="16")', lambda: sc.run("frt", wind_speed="16"), ["wind_speed"])
    expect_error("9", "simulate(beta_max=0.1)",
                 lambda: simulate(registry.build(), 16.0, duration=5.0, beta_max=0.1), ["beta_max", "pitch"])
    expect_error("8", "c_Q outside the table names the quantities",
                 lambda: PiecewiseBicubic([2, 3, 4, 5], [0, 0.1, 0.2, 0.3], np.ones((4, 4)))(2.38, 0.5237),
                 ["tip-speed ratio", "pitch"])
    from wtmrc.plant.turbine import TurbineParameters

    expect_error("9", "TurbineParameters(J_r=True)", lambda: TurbineParameters(J_r=True), ["J_r", "bool"])
    r = simulate(registry.build(), 16.0, duration=20.0, output_dt=0.01)
    out.append(("1", "simulate at 16 m/s, output_dt = dt", not r.diverged, r.message))
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="leave out the SCS synthesis (up to 45 s)")
    args = parser.parse_args()
    tracebacks = lost = failed = total = 0
    for item, argv, allowed, must_exist, setup in cli_probes(args.quick):
        with tempfile.TemporaryDirectory() as d:
            for name, content in setup.items():
                (Path(d) / name).write_bytes(content if isinstance(content, bytes) else content.encode("utf-8"))
            rc, err, seconds = _run(argv, d)
            tb = "Traceback" in err or "internal error" in err
            missing = [f for f in must_exist if not (Path(d) / f).exists()]
            one_line = len(_message_lines(err)) <= 1
            ok = rc in allowed and not tb and not missing and one_line
            total += 1
            tracebacks += tb
            lost += bool(missing)
            failed += not ok
            msg = (_message_lines(err) or ["(no message)"])[-1]
            print(f"[{'ok' if ok else 'FAIL'}] item {item:>2} exit {rc} {seconds:5.1f} s  wtmrc {' '.join(argv)}"
                  f"\n         {msg[:150]}")
    for target in ("parent", "group"):
        with tempfile.TemporaryDirectory() as d:
            ok, text = interrupt_probe(target, Path(d))
            total += 1
            failed += not ok
            lost += not ok
            print(f"[{'ok' if ok else 'FAIL'}] item  2 Ctrl-C to the {target}: {text}")
    with tempfile.TemporaryDirectory() as d:
        ok, text = killed_worker_probe(Path(d))
        total += 1
        failed += not ok
        print(f"[{'ok' if ok else 'FAIL'}] item  5 killed worker: {text}")
    for item, label, ok, text in api_probes():
        total += 1
        failed += not ok
        print(f"[{'ok' if ok else 'FAIL'}] item {item:>2} {label}: {text}")
    print(f"{total} probes: {failed} failed, {tracebacks} tracebacks, {lost} with lost results")
    return 1 if failed or tracebacks or lost else 0


if __name__ == "__main__":
    sys.exit(main())
