"""Timings of wtmrc.sim: scenarios, one run against real time, and batches of N runs.

Run with ``python benchmarks/bench_sim.py``. The paper's controller is designed
once (``wtmrc.study.registry.mrc("mrc-block-diagonal")``, timed separately); then

* every scenario of :mod:`wtmrc.study` several times (median and best wall
  time, speed-up over real time);
* one 100 s turbulent run (12 m/s) through :func:`wtmrc.sim.simulate` (target:
  at least 500x real time, in process);
* :func:`wtmrc.sim.simulate_batch` with N = 1, 10, 40, 160 runs of 100 s (seeds x
  wind speeds), on one thread and on two, wall time per run and the ratio to N
  single runs (target: a batch of 40 well under 40 single runs);
* the kernel's first call in this process (numba loading its on-disk cache, or
  compiling on a cold cache: run once with ``NUMBA_CACHE_DIR`` pointing at an
  empty folder to see the compile cost).
"""

from __future__ import annotations

import time

from _timing import timed

_T0 = time.perf_counter()


def main() -> None:
    from wtmrc.study import scenarios
    from wtmrc.control.mrc_controller import MRCPDCController
    from wtmrc.sim.simulator import simulate, simulate_batch
    from wtmrc.plant.wind import turbulent_wind

    print(f"import wtmrc.sim, wtmrc.study: {time.perf_counter() - _T0:.2f} s")
    from wtmrc.study.registry import mrc

    start = time.perf_counter()
    gains = mrc("mrc-block-diagonal")
    print(f"mrc('mrc-block-diagonal') (LMI design, once): {time.perf_counter() - start:.2f} s")
    ctrl = MRCPDCController(gains, partial_load=True, anti_windup=True)
    start = time.perf_counter()
    simulate(ctrl, 16.0, duration=0.1)
    print(f"first simulate() in this process (kernel load or compile): {time.perf_counter() - start:.2f} s")

    cases = [
        ("turbulent 12 m/s", lambda c: scenarios.turbulent(12.0, controller=c)),
        ("turbulent 18 m/s", lambda c: scenarios.turbulent(18.0, controller=c)),
        ("gust 12 m/s", lambda c: scenarios.gust(12.0, controller=c)),
        ("frt", lambda c: scenarios.frt(controller=c)),
        ("simultaneous", lambda c: scenarios.simultaneous(controller=c)),
        ("speed-increase", lambda c: scenarios.speed_increase(controller=c)),
        ("turbulent 16, absolute", lambda c: scenarios.turbulent(16.0, controller=c, coordinates="absolute")),
        ("turbulent 16, anti-windup", lambda c: scenarios.turbulent(16.0, controller=c, anti_windup=True)),
    ]
    print(f"{'scenario':28s} {'simulated':>10s} {'median':>9s} {'best':>9s} {'x real time':>12s}  end")
    for name, run in cases:
        med, best, r = timed(lambda: run(gains))
        sim_t = float(r.time[-1])
        print(f"{name:28s} {sim_t:8.1f} s {med:7.3f} s {best:7.3f} s {sim_t / med:10.0f} x  {r.message[:48]}")

    wind = turbulent_wind(12.0, duration=100.0, seed=1)
    med, best, r = timed(lambda: simulate(ctrl, wind, initial_wind=12.0), repeats=7)
    single = med
    print(f"{'simulate(), 100 s turb. 12':28s} {100.0:8.1f} s {med:7.3f} s {best:7.3f} s {100.0 / med:10.0f} x"
          "   (target >= 500 x)")

    winds = [(turbulent_wind(v, duration=100.0, seed=s), v) for s in range(40) for v in (12.0, 14.0, 18.0, 22.0)]
    print(f"{'batch':10s} {'runs':>5s} {'threads':>7s} {'wall':>9s} {'per run':>9s} {'x real time':>12s}"
          f" {'/ N single':>10s}")
    for n in (1, 10, 40, 160):
        runs = [(ctrl, w, {"initial_wind": v}) for w, v in winds[:n]]
        for threads in (1, 2):
            if threads > 1 and n == 1:
                continue
            simulate_batch(runs[:2], threads=threads)  # load (or compile) the kernel first
            med, best, res = timed(lambda: simulate_batch(runs, threads=threads), repeats=3 if n <= 40 else 1)
            print(f"{'':10s} {n:5d} {threads:7d} {med:7.3f} s {med / n:7.4f} s {100.0 * n / med:10.0f} x"
                  f" {med / (n * single):10.2f}   ({sum(r.diverged for r in res)} diverged)")


if __name__ == "__main__":
    main()
