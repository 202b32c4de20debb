"""Cost of one call of the exported DISCON library (``wtmrc export-discon``), through ctypes from Python.

Run with ``.venv/bin/python benchmarks/bench_export_discon.py [--calls N]``. Exports mrc-2dof
(design cache as configured) into a temporary folder, initialises the library in the steady state
at 16 m/s (STATUS 0) and times ``--calls`` STATUS 1 calls one by one (``time.perf_counter_ns``
around the bare ctypes call, records preset, the readings of a steady turbine with small changes
so the observer works every call): median, 10 % and 90 % quantiles. Also the cost of the export
itself (parameter file, compile).
"""

from __future__ import annotations

import argparse
import ctypes
import os
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from wtmrc.control import avrswap
from wtmrc.export.library import export_discon
from wtmrc.export.replay import DisconLibrary
from wtmrc.plant.turbine import default_aerodynamics, nrel5mw, operating_point
from wtmrc.study.registry import build


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=10_000)
    args = parser.parse_args(argv)
    print(f"exported DISCON call benchmark: {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}")
    p = nrel5mw()
    op = operating_point(default_aerodynamics(p), 16.0, p.omega_r_rated, p.T_g_rated)
    controller = build("mrc-2dof")
    with tempfile.TemporaryDirectory(prefix="wtmrc-bench-discon-") as tmp:
        t0 = time.perf_counter()
        files = export_discon(controller, Path(tmp))
        print(f"  export (parameter file, compile): {time.perf_counter() - t0:.2f} s")
        lib = DisconLibrary(files["library"], files["parameters"])
        fail, msg = lib.call(0, TIME=0.0, COMMUNICATION_INTERVAL=0.01, GENERATOR_SPEED=op.rotor_speed * p.n_G,
                             ROTOR_SPEED=op.rotor_speed, BLADE1_PITCH=op.pitch, GENERATOR_TORQUE=op.generator_torque,
                             HUB_WIND_SPEED=16.0)
        assert fail == 0, msg
        rng = np.random.default_rng(1)
        speeds = (op.rotor_speed * p.n_G + 0.1 * rng.standard_normal(args.calls)).tolist()
        f, swap, fail_ref, infile, out, message = (lib.function, lib.swap, lib.fail, lib.infile, lib.outname,
                                                   lib.message)

        fail_p = ctypes.byref(fail_ref)
        swap[avrswap.STATUS - 1] = 1
        times = []
        for k in range(args.calls):
            swap[avrswap.TIME - 1] = 0.01 * (k + 1)
            swap[avrswap.GENERATOR_SPEED - 1] = speeds[k]
            t = time.perf_counter_ns()
            f(swap, fail_p, infile, out, message)
            times.append(time.perf_counter_ns() - t)
            if fail_ref.value:
                raise RuntimeError(message.value.decode())
        lib.call(-1)
    q = np.quantile(times, [0.1, 0.9]) / 1e3
    print(f"  one DISCON call (ctypes): median {statistics.median(times) / 1e3:.2f} us, "
          f"10 % {q[0]:.2f} us, 90 % {q[1]:.2f} us ({args.calls} calls)")


if __name__ == "__main__":
    main()
