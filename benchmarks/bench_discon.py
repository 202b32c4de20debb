"""Cost of NREL's ROSCO through the DISCON interface: one call, and a 100 s turbulent run.

Run with ``.venv/bin/python benchmarks/bench_discon.py`` (about half a minute; needs the ``rosco``
wheel). Prints medians of repeated runs (and the best; a shared machine):

* one DISCON call from the simulator's compiled kernel, which calls the library itself (the
  records written, the library called, the demands read): the 100 s run with ROSCO called every
  10 ms less the same run with ROSCO called every 10 s, per call saved; the Python loop's call
  (:meth:`wtmrc.control.discon.DisconController.command`, for a subclass or without numba); and
  the bare library call (target: at most 20 us a call);
* a 100 s turbulent run at 16 m/s with ``rosco`` (10,001 calls; target: at most 0.3 s) in the
  compiled kernel, and the same run through the Python loop.
"""

from _timing import timed

from wtmrc.control.discon import DisconController
from wtmrc.plant.turbine import default_aerodynamics, nrel5mw, operating_point
from wtmrc.study import registry, scenarios


class _PythonLoop(DisconController):
    """ROSCO through the simulator's Python loop (a subclass is not compiled)."""


def _rosco(cls=DisconController, interval=None):
    c = registry.build("rosco")
    return cls(c.library, c.infile, params=c.params, interval=c.interval if interval is None else interval,
               performance_table=c.performance_table, settings=c.settings)


def call_cost(n=20000):
    c = registry.build("rosco")
    p = nrel5mw()
    op = operating_point(default_aerodynamics(p), 16.0)
    x = (op.rotor_speed, op.rotor_speed * p.n_G, op.generator_torque / (p.k_S * p.n_G), op.generator_torque)
    c.initial_state(x, (op.pitch, op.generator_torque), 16.0, (op.rotor_speed, op.generator_torque))
    c.plant_inputs(0.0, (op.pitch, op.generator_torque), 16.0)
    c.command(0.0, (), x, 16.0, None)
    c.command(0.01, (), x, 16.0, None)  # the interval is one step from here on: every command calls

    def calls():
        for k in range(2, n + 2):
            c.command(k * 0.01, (), x, 16.0, None)

    run = c._run
    fn, args = run.fn, run.args

    def raw():
        for _ in range(n):
            fn(*args)

    per_call, per_raw = timed(calls, 3)[0] / n, timed(raw, 3)[0] / n
    c.close()
    return per_call, per_raw


def _run(controller, duration=100.0):
    return lambda: scenarios.turbulent(16.0, seed=1, duration=duration, controller=controller())


def main():
    per_call, per_raw = call_cost()
    _run(_rosco, 1.0)()  # warm-up (compiles the kernel if its cache is cold)
    rosco, rosco_best, _ = timed(_run(_rosco))
    sparse = timed(_run(lambda: _rosco(interval=10.0)))[0]
    python, python_best, _ = timed(_run(lambda: _rosco(_PythonLoop)), 3)
    kernel_call = (rosco - sparse) / (10001 - 11)
    print(f"one DISCON call from the compiled kernel: {kernel_call * 1e6:.1f} us (the run calling every 10 ms less "
          f"the run calling every 10 s, per call); from the Python loop: median {per_call * 1e6:.1f} us; the bare "
          f"library call {per_raw * 1e6:.1f} us (target <= 20 us)")
    print(f"100 s turbulent run with rosco: median {rosco:.3f} s, best {rosco_best:.3f} s in the compiled kernel "
          f"(target <= 0.3 s); through the Python loop: median {python:.3f} s, best {python_best:.3f} s")


if __name__ == "__main__":
    main()
