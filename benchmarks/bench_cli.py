"""Timing of ``wtmrc simulate turbulent`` (100 s) as a user runs it: cold and warm design cache.

Run with ``.venv/bin/python benchmarks/bench_cli.py [--repeat N]``. Each call is a fresh
process (imports included), with a temporary design cache (``WTMRC_CACHE_DIR``): "cold"
is the first call (the controller is synthesised and stored), "warm" the calls after it
(the controller is loaded and verified again, :mod:`wtmrc.design`), "off" the same with
``--no-cache``. Also the import time of the command line alone (``wtmrc --version``).
Best and median of ``--repeat`` calls (the machine is shared). The issue 11 target: warm at
most 1.5 s wall (3.4 s before the cache: 2.6 s synthesis, 0.5 s imports).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

WTMRC = str(Path(sys.executable).parent / "wtmrc")


def _time(args, env) -> float:
    t0 = time.perf_counter()
    subprocess.run([WTMRC, *args], env=env, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args(argv)
    print(f"wtmrc simulate turbulent benchmark: {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}")
    with tempfile.TemporaryDirectory(prefix="wtmrc-bench-cli-") as tmp:
        env = {**os.environ, "MPLBACKEND": "Agg", "PYTHONHASHSEED": "0", "OMP_NUM_THREADS": "1",
               "WTMRC_CACHE_DIR": str(Path(tmp) / "cache"), "WTMRC_NO_CACHE": ""}
        sim = ["simulate", "turbulent", "--out", str(Path(tmp) / "t.csv")]
        rows = {"cold": [_time(sim, env)]}
        rows["warm"] = [_time(sim, env) for _ in range(args.repeat)]
        rows["off (--no-cache)"] = [_time(sim + ["--no-cache"], env) for _ in range(args.repeat)]
        rows["imports (wtmrc --version)"] = [_time(["--version"], env) for _ in range(args.repeat)]
        for label, t in rows.items():
            print(f"  {label:<26} best {min(t):.2f} s, median {statistics.median(t):.2f} s wall ({len(t)} calls)")


if __name__ == "__main__":
    main()
