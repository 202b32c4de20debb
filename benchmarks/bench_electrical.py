"""Timings of the electrical grid treatment: what the converter model adds to a 100 s run.

Run with ``python benchmarks/bench_electrical.py``. The book's controller (``mrc-2dof``) and
the PI baseline run the same 100 s turbulent wind (16 m/s, seed 1) on the default plant and
on the electrical grid (:class:`wtmrc.sim.inputs.ElectricalGrid`: the converter model of
:mod:`wtmrc.plant.converter`, a 0 p.u. dip of 150 ms at 50 s), compiled (median and best of
5) and through the Python twin (one run each, a controller subclass). Target: the electrical
grid costs at most 2x the default run, compiled.
"""

from __future__ import annotations

from _timing import timed


def main() -> None:
    from wtmrc.control.pi import PIBaseline
    from wtmrc.plant.turbine import nrel5mw
    from wtmrc.plant.wind import turbulent_wind
    from wtmrc.sim.inputs import ElectricalGrid, VoltageProfile
    from wtmrc.sim.simulator import simulate
    from wtmrc.study.registry import resolve

    p = nrel5mw()
    wind = turbulent_wind(16.0, 100.0, seed=1)
    grid = ElectricalGrid(VoltageProfile.dip(50.0, 0.15))
    controllers = {"mrc-2dof": resolve("mrc-2dof"), "pi": PIBaseline.tuned(p)}
    for name, ctrl in controllers.items():
        simulate(ctrl, wind, duration=1.0)  # kernel load or compile, both paths
        simulate(ctrl, wind, duration=1.0, grid=grid)
        base = timed(lambda: simulate(ctrl, wind, initial_wind=16.0))
        el = timed(lambda: simulate(ctrl, wind, initial_wind=16.0, grid=grid))
        print(f"{name:9s} compiled, 100 s: default {base[0] * 1e3:7.1f} ms (best {base[1] * 1e3:.1f}), "
              f"electrical {el[0] * 1e3:7.1f} ms (best {el[1] * 1e3:.1f}): ratio {el[0] / base[0]:.2f} "
              f"(target <= 2)")
    pi = controllers["pi"]

    class PythonPI(PIBaseline):  # a subclass runs through the Python twin
        pass

    twin = PythonPI(pi.schedule, p)
    base = timed(lambda: simulate(twin, wind, initial_wind=16.0), repeats=1)
    el = timed(lambda: simulate(twin, wind, initial_wind=16.0, grid=grid), repeats=1)
    print(f"pi        Python twin, 100 s: default {base[0]:.2f} s, electrical {el[0]:.2f} s: "
          f"ratio {el[0] / base[0]:.2f}")


if __name__ == "__main__":
    main()
