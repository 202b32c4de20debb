"""Timing of ``wtmrc montecarlo``: the 160-run campaign as a user runs it, and its parts.

Run with ``.venv/bin/python benchmarks/bench_montecarlo.py [--seeds N] [--workers K] [--cluster]``
(about 2 minutes on the 2-core machine). Prints:

* the start-up and shut-down of the local Dask cluster alone (``wtmrc.study.open_cluster``: the
  processes a campaign with a DISCON controller runs on; the built-in controllers run on threads);
* the wall time of ``wtmrc montecarlo --seeds N`` (default 20: 20 seeds x 4 wind speeds x
  2 controllers = 160 runs of 100 s, on ``--workers`` threads), a fresh process each time,
  including imports and the controller design, with a temporary design cache: cold (empty
  cache: the design is solved) and warm (loaded from the cache, verified);
* the per-run wall times measured inside the workers (median, sum);
* with ``--cluster``: the same campaign with ``--seeds 4`` against a ``dask scheduler`` and
  two ``dask worker`` processes started here on loopback, and whether its CSV files are
  byte-identical to those of the local run (the issue 11 target).

The issue 11 target is 6 s wall for the 160 runs on 2 cores (it was 23-32 s with the
hand-written process pool).
"""

from __future__ import annotations

import argparse
import csv
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

BIN = Path(sys.executable).parent


def _env(cache: str) -> dict:
    return {**os.environ, "MPLBACKEND": "Agg", "PYTHONHASHSEED": "0", "OMP_NUM_THREADS": "1",
            "WTMRC_CACHE_DIR": cache, "WTMRC_NO_CACHE": ""}


def _campaign(folder: Path, tag: str, env: dict, *args) -> float:
    cmd = [str(BIN / "wtmrc"), "montecarlo", "--no-progress", "--csv", str(folder / f"{tag}.csv"),
           "--runs-csv", str(folder / f"{tag}-runs.csv"), *args]
    t0 = time.perf_counter()
    subprocess.run(cmd, env=env, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def _cluster_startup(workers) -> None:
    from wtmrc.study.cluster import open_cluster

    t0 = time.perf_counter()
    with open_cluster(workers or min(2, os.cpu_count() or 1)) as c:
        t1 = time.perf_counter()
        n = c.n_workers
    t2 = time.perf_counter()
    print(f"local Dask cluster, {n} workers: start {t1 - t0:.2f} s, close {t2 - t1:.2f} s (this process, "
          "dask already imported: the first start also pays its import, ~0.5 s)")


def _per_run(seeds: int, workers) -> None:
    from wtmrc.study.montecarlo import monte_carlo

    r = monte_carlo(seeds, workers=workers, progress=False)
    for c in r.controllers:
        times = [x.wall_time for x in r.runs if x.controller == c]
        print(f"  {c:<9} per run (in the workers): median {statistics.median(times):.3f} s, sum {sum(times):.1f} s")
    print(f"  monte_carlo() called from this process (no interpreter start-up or imports): {r.elapsed:.1f} s "
          f"with {r.workers} worker(s); diverged runs: {len(r.diverged_runs)}")


def _remote(folder: Path, env: dict) -> None:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    address = f"tcp://127.0.0.1:{port}"
    procs = [subprocess.Popen([str(BIN / "dask"), "scheduler", "--host", "127.0.0.1", "--port", str(port),
                               "--dashboard-address", "127.0.0.1:0", "--no-show"], env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        time.sleep(2.0)
        for _ in range(2):
            procs.append(subprocess.Popen([str(BIN / "dask"), "worker", address, "--nthreads", "1",
                                           "--no-dashboard"], env=env, stdout=subprocess.DEVNULL,
                                          stderr=subprocess.DEVNULL))
        time.sleep(3.0)
        t_local = _campaign(folder, "local4", env, "--seeds", "4")
        t_remote = _campaign(folder, "remote4", env, "--seeds", "4", "--scheduler", address)
        same = all((folder / f"local4{s}.csv").read_bytes() == (folder / f"remote4{s}.csv").read_bytes()
                   for s in ("", "-runs"))
        print(f"--seeds 4: local {t_local:.1f} s, on `dask scheduler` + 2 `dask worker` at {address} "
              f"{t_remote:.1f} s; CSV files byte-identical: {same}")
    finally:
        for p in reversed(procs):  # the processes started here, by their id
            p.terminate()
        for p in procs:
            try:
                p.wait(10)
            except subprocess.TimeoutExpired:
                p.kill()


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--cluster", action="store_true",
                        help="also run --seeds 4 on a dask scheduler + 2 dask workers and compare the CSV files")
    args = parser.parse_args(argv)
    print(f"wtmrc montecarlo benchmark: {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}")
    extra = [] if args.workers is None else ["--workers", str(args.workers)]
    with tempfile.TemporaryDirectory(prefix="wtmrc-bench-mc-") as tmp:
        folder = Path(tmp)
        env = _env(str(folder / "cache"))
        os.environ.update({k: env[k] for k in ("WTMRC_CACHE_DIR", "WTMRC_NO_CACHE", "OMP_NUM_THREADS")})
        _cluster_startup(args.workers)
        cold = _campaign(folder, "cold", env, "--seeds", str(args.seeds), *extra)
        warm = _campaign(folder, "warm", env, "--seeds", str(args.seeds), *extra)
        with open(folder / "warm-runs.csv", newline="") as fh:
            n = sum(1 for _ in csv.reader(fh)) - 1
        same = (folder / "cold.csv").read_bytes() == (folder / "warm.csv").read_bytes()
        print(f"wtmrc montecarlo --seeds {args.seeds} ({n} runs), wall time including start-up: "
              f"cold cache {cold:.1f} s, warm cache {warm:.1f} s (same summary: {same})")
        _per_run(args.seeds, args.workers)
        if args.cluster:
            _remote(folder, env)


if __name__ == "__main__":
    main()
