"""Cost of NREL's ROSCO through the DISCON interface: one call, and a 100 s turbulent run.

Run with ``.venv/bin/python benchmarks/bench_discon.py`` (about half a minute; needs the ``rosco``
wheel). Prints, best of five (a shared machine):

* one DISCON call from the simulator (:meth:`wtmrc.control.discon.DisconController.command` at a
  call step: the records written, the library called with its standard output redirected, the
  demands read), and the bare library call for comparison (target: at most 20 us a call);
* a 100 s turbulent run at 16 m/s with ``rosco`` (10,001 calls; target: at most 0.3 s), and the
  same run with a controller that only returns held demands: the cost of the simulator's Python
  loop alone, which the DISCON run cannot go below.
"""

from _timing import timed

from wtmrc.plant.turbine import default_aerodynamics, nrel5mw, operating_point
from wtmrc.study import registry, scenarios


class _Hold:
    """The cheapest Python controller: the initial demands, held (the Python loop's floor)."""

    state_names = ()

    def initial_state(self, x_plant0, u0, z0, refs0):
        self.u = tuple(u0)
        return ()

    def command(self, t, xc, x_plant, z, refs):
        return self.u

    def derivatives(self, t, xc, x_plant, z, refs, u_cmd, u_applied):
        return ()

    def reference_output(self, t, xc, refs):
        return refs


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


def main():
    per_call, per_raw = call_cost()
    print(f"one DISCON call from the simulator: median {per_call * 1e6:.1f} us (bare library call {per_raw * 1e6:.1f} us; "
          f"target <= 20 us)")
    scenarios.turbulent(16.0, seed=1, duration=1.0, controller="rosco")  # warm-up
    rosco, rosco_best, _ = timed(lambda: scenarios.turbulent(16.0, seed=1, duration=100.0, controller="rosco"))
    hold = timed(lambda: scenarios.turbulent(16.0, seed=1, duration=40.0, controller=_Hold()))[0] * 2.5
    print(f"100 s turbulent run with rosco: median {rosco:.3f} s, best {rosco_best:.3f} s (target <= 0.3 s); the "
          f"simulator's Python loop alone (held demands, 40 s scaled to 100 s): median {hold:.3f} s")


if __name__ == "__main__":
    main()
