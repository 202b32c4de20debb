"""What a user waits for, side by side: start-up, one simulation, a cold first run, the 160-run Monte Carlo.

Run with ``.venv/bin/python benchmarks/bench_startup.py [--repeat N]`` (about a minute with
``--repeat 3`` on the 2-core machine, most of it the cold runs). Every row is a fresh process
(``wtmrc ...`` as a user types it, imports included), timed ``--repeat`` times; the table shows
the median and the best (:func:`_timing.timed`) and the target beside it:

* ``wtmrc --help``;
* ``wtmrc simulate turbulent --duration 100 --out F``, warm: the compiled kernel and the
  controller's design are in their caches (``NUMBA_CACHE_DIR``, ``WTMRC_CACHE_DIR``, both
  temporary directories of this benchmark, filled by one untimed call first);
* the same, cold: both caches empty (new temporary directories for every call), so the
  kernel's library is built (:mod:`wtmrc.sim.aot`, in a process of its own beside the design),
  the controller is designed and the run, shorter than the build, runs as Python meanwhile
  (:data:`wtmrc.sim.kernel.PYTHON_WHILE_BUILDING_STEPS`); the build the call leaves running
  is waited for before the next call (untimed), so that it does not load the other rows;
* ``wtmrc montecarlo --seeds 20 --no-progress --csv F``: 160 runs of 100 s (20 seeds x 4 wind
  speeds x 2 controllers) with warm caches;
* one 100 s run inside a process that has already run one (``wtmrc.study.scenarios.run("turbulent")``, the run
  ``simulate turbulent`` makes): what a simulation itself costs, the unit of the last column,
  which gives each row as a multiple of it (the Monte Carlo's 160 runs are 160 of them).

The processes get ``PYTHONPATH`` from this one: ``PYTHONPATH=$PWD`` measures a worktree. They
do not get ``PYTHONDONTWRITEBYTECODE``: a user's Python keeps each module's compiled bytecode
(an install by pip compiles it), and without it every start-up compiles the package's source again.
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _timing import timed

#: Row label -> target wall time in s (the project's targets for start-up and the campaign).
TARGETS = {
    "wtmrc --help": 0.2,
    "simulate turbulent, warm": 0.5,
    "simulate turbulent, cold": 15.0,
    "montecarlo --seeds 20 (160 runs)": 3.0,
    "one 100 s run, in-process": None,
}

#: Times one 100 s turbulent run in a process that has made one already; prints the median and the best in s.
IN_PROCESS = """
import sys
sys.path.insert(0, {bench!r})
from _timing import timed
from wtmrc.study.scenarios import run as run_scenario

def one():
    return run_scenario("turbulent", duration=100.0, controller="mrc-2dof")

one()
median, best, _ = timed(one, {repeat})
print(median, best)
"""


def _command() -> list[str]:
    script = Path(sys.executable).with_name("wtmrc")
    return [str(script)] if script.exists() else [sys.executable, "-m", "wtmrc"]


def _seconds(t: float) -> str:
    """``t`` in s, 8 characters: 3 decimals below 1 s, else 2."""
    return f"{t:7.3f}s" if t < 1.0 else f"{t:7.2f}s"


def _wait_for_builds(numba_cache: Path, timeout: float = 300.0) -> None:
    """Wait until no library in ``numba_cache`` is being built (:func:`wtmrc.sim.aot.building`)."""
    from wtmrc.sim import aot

    deadline = time.monotonic() + timeout
    while any(aot.building(f) for f in numba_cache.glob(f"{aot.MODULE_NAME}-*")):
        if time.monotonic() > deadline:
            raise RuntimeError(f"the kernel's library in {numba_cache} was still building after {timeout:g} s")
        time.sleep(0.2)


def _run(args, env) -> None:
    subprocess.run(args, env=env, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, metavar="N", help="calls per row (default 3)")
    args = parser.parse_args(argv)
    if args.repeat < 1:
        parser.error(f"--repeat must be at least 1, got {args.repeat}")
    wtmrc = _command()
    print(f"wtmrc start-up benchmark: {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}, "
          f"{args.repeat} fresh processes per row, wtmrc = {' '.join(wtmrc)}")
    with tempfile.TemporaryDirectory(prefix="wtmrc-bench-startup-") as tmp:
        tmp = Path(tmp)
        base = {**os.environ, "MPLBACKEND": "Agg", "PYTHONHASHSEED": "0", "OMP_NUM_THREADS": "1", "WTMRC_NO_CACHE": ""}
        base.pop("PYTHONDONTWRITEBYTECODE", None)  # a user's shell: Python keeps the modules' bytecode, as pip does
        warm = {**base, "NUMBA_CACHE_DIR": str(tmp / "numba"), "WTMRC_CACHE_DIR": str(tmp / "design")}
        simulate = [*wtmrc, "simulate", "turbulent", "--duration", "100", "--out", str(tmp / "t.csv")]
        campaign = [*wtmrc, "montecarlo", "--seeds", "20", "--no-progress", "--csv", str(tmp / "mc.csv")]
        _run(simulate, warm)  # fill the caches
        _run([*wtmrc, "montecarlo", "--seeds", "1", "--wind", "14", "--no-progress", "--csv", str(tmp / "w.csv")], warm)
        _wait_for_builds(tmp / "numba")  # a short first simulate leaves the library building in the background

        def cold():
            """One cold call, timed alone; then (untimed) the library's build it left running in the background,
            so that it does not load the next rows."""
            folder = Path(tempfile.mkdtemp(prefix="cold-", dir=tmp))
            start = time.perf_counter()
            _run(simulate, {**base, "NUMBA_CACHE_DIR": str(folder / "numba"), "WTMRC_CACHE_DIR": str(folder / "design")})
            seconds = time.perf_counter() - start
            _wait_for_builds(folder / "numba")
            shutil.rmtree(folder, ignore_errors=True)
            return seconds

        colds = [cold() for _ in range(args.repeat)]
        rows = {
            "wtmrc --help": timed(lambda: _run([*wtmrc, "--help"], warm), args.repeat),
            "simulate turbulent, warm": timed(lambda: _run(simulate, warm), args.repeat),
            "simulate turbulent, cold": (statistics.median(colds), min(colds), None),
            "montecarlo --seeds 20 (160 runs)": timed(lambda: _run(campaign, warm), args.repeat),
        }
        code = IN_PROCESS.format(bench=str(Path(__file__).resolve().parent), repeat=args.repeat)
        out = subprocess.run([sys.executable, "-c", code], env=warm, check=True, stdout=subprocess.PIPE, text=True)
        run, best = (float(x) for x in out.stdout.split()[-2:])
        rows["one 100 s run, in-process"] = (run, best, None)
    print(f"  {'':<34} {'median':>8} {'best':>8} {'target':>8} {'met':>4} {'x one run':>10}")
    for label, (median, best, _) in rows.items():
        target = TARGETS[label]
        goal = f"{target:7.1f}s" if target is not None else f"{'':8}"
        met = ("yes" if median <= target else "no") if target is not None else ""
        print(f"  {label:<34} {_seconds(median)} {_seconds(best)} {goal} {met:>4} {median / run:10.1f}")
    print(f"  (the in-process row: {args.repeat} runs in one process after a first one; the Monte Carlo's "
          f"160 runs are {160 * run:.1f} s of such runs on one core)")


if __name__ == "__main__":
    main()
