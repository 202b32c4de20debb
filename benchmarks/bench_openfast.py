"""Wall time of OpenFAST runs of the NREL 5 MW, and how far each controller lets the rotor speed stray.

Run with ``.venv/bin/python benchmarks/bench_openfast.py [WIND ...]`` (default 16 m/s; needs OpenFAST 5,
``python3 dev.py openfast``). For each wind speed, the 100 s turbulent scenario (seed 1) with ``rosco``
and ``mrc-2dof``, each run afresh (``WTMRC_OPENFAST_NO_CACHE=1``: the cache is not read; the result is
stored), then once more from the cache. Prints the OpenFAST wall time, the whole call's time (the MRC's export
included), the largest rotor-speed deviation from rated (12.1 rpm) in per cent, and the mean pitch.
"""

import math
import os
import sys
import time

import numpy as np

from wtmrc.study.openfast_runs import openfast_run

RATED = 12.1 * math.pi / 30


def main(winds) -> None:
    for v in winds:
        for name in ("rosco", "mrc-2dof"):
            os.environ["WTMRC_OPENFAST_NO_CACHE"] = "1"
            start = time.perf_counter()
            r = openfast_run("turbulent", name, wind_speed=v, seed=1, duration=100.0)
            total = time.perf_counter() - start
            os.environ.pop("WTMRC_OPENFAST_NO_CACHE")
            dev = 100 * np.max(np.abs(r.rotor_speed / RATED - 1))
            print(f"{v:5.1f} m/s {name:9s} OpenFAST {r.wall_time:6.1f} s, call {total:6.1f} s; "
                  f"max |rotor speed - rated| {dev:5.2f} %; mean pitch {np.mean(r.pitch_deg):5.2f} deg", flush=True)
            start = time.perf_counter()
            openfast_run("turbulent", name, wind_speed=v, seed=1, duration=100.0)
            print(f"{'':9s} {name:9s} second call (cache) {time.perf_counter() - start:6.2f} s", flush=True)


if __name__ == "__main__":
    main([float(a) for a in sys.argv[1:]] or [16.0])
