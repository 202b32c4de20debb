"""What a campaign costs per run, on ideal and on estimated measurements.

The energy campaign of the chapter "The TS model from cut-in to cut-out" at a smaller size:
``production_study(("mrc-envelope", "pi"), (6, 8, 10), SEEDS)`` (600 s runs, rotor-effective wind),
on both kinds of measurements, each timed whole (wall, two threads) after a warm-up that solves
the designs and builds the kernel's library. An estimated run builds its drive-train observer;
the observer's Kalman gains depend only on the turbine, its table and the sensor settings, so a
process solves them once (19 Riccati equations) and every later run reuses them.

Run with ``.venv/bin/python benchmarks/bench_campaign.py [--seeds N] [--repeat K]`` (defaults 10
and 2; about 20 s), under the settings of ``dev.py`` (``MPLBACKEND=Agg`` and the others of
``wtmrc/_reproducible.py``) for numbers comparable with the book's.
"""

import argparse
import time

from wtmrc.report.production import production_study

CONTROLLERS = ("mrc-envelope", "pi")
SPEEDS = (6.0, 8.0, 10.0)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10, help="seeds per wind speed and controller (10)")
    parser.add_argument("--repeat", type=int, default=2, help="timings per kind; the best is printed (2)")
    args = parser.parse_args()
    production_study(CONTROLLERS, (8.0,), 1, measurements="estimated")  # warm-up: designs, library
    runs = len(CONTROLLERS) * len(SPEEDS) * args.seeds
    best = {}
    for kind in ("ideal", "estimated"):
        times = []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            production_study(CONTROLLERS, SPEEDS, args.seeds, measurements=kind)
            times.append(time.perf_counter() - t0)
        best[kind] = min(times)
        print(f"{kind:9s}: {runs} runs of 600 s in {best[kind]:.2f} s, {1e3 * best[kind] / runs:.1f} ms a run "
              f"(best of {args.repeat})", flush=True)
    print(f"estimated / ideal: {best['estimated'] / best['ideal']:.2f}")


if __name__ == "__main__":
    main()
