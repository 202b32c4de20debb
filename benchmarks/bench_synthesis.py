"""Timing of the LMI synthesis: every named controller, and both block-diagonal designs for 5 to 40 rules.

Run: ``python benchmarks/bench_synthesis.py`` (``--rules 5 10`` to choose the
rule counts, ``--repeat 3`` for the best of several runs).

For each design it prints the problem set-up time (building the LMI
coefficient matrices), cvxpy's compile time (``problem.solve`` wall time minus
the solver's own time), the solver time and the numpy verification time.
Targets: the paper's two designs + combination + verification under 3 s wall; 40 rules
under 30 s per design; both families of the whole operating region under 10 s.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np


def _time_design(spec, rules, repeat):
    from dataclasses import replace

    from wtmrc.design.designs import design_problem
    from wtmrc.design import synthesize, verify

    spec = replace(spec, rules=tuple(float(r) for r in rules))
    best = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        ts, aug, scaling = design_problem(spec)
        t1 = time.perf_counter()
        gains = synthesize(aug, spec.region, spec.gamma, margin=spec.margin, scaling=scaling,
                           active_pairs=ts.memberships.active_pairs(), check=False, formulation="block-diagonal")
        t2 = time.perf_counter()
        ver = verify(aug, gains)
        t3 = time.perf_counter()
        row = {
            "model": t1 - t0,
            "setup": (t2 - t1) - gains.compile_seconds - gains.solve_seconds,
            "compile": gains.compile_seconds,
            "solve": gains.solve_seconds,
            "verify": t3 - t2,
            "total": t3 - t0,
            "pairs": len(gains.active_pairs),
            "passed": ver.passed,
        }
        if best is None or row["total"] < best["total"]:
            best = row
    return best


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rules", type=int, nargs="+", default=[5, 10, 20, 40])
    parser.add_argument("--repeat", type=int, default=1)
    args = parser.parse_args(argv)

    t0 = time.perf_counter()
    import cvxpy  # noqa: F401  (import time reported separately)

    os.environ["WTMRC_NO_CACHE"] = "1"  # time the syntheses, not the design cache
    from wtmrc.design.specs import ROTOR_SPEED_SPEC, TORQUE_SPEC
    from wtmrc.study.registry import designs as controller_designs
    from wtmrc.study.registry import mrc as controller
    from wtmrc.study.registry import names

    print(f"import cvxpy: {time.perf_counter() - t0:.2f} s")

    # every named controller, end to end (both designs + K_MT + analysis LMI + verification)
    for name in names("mrc"):
        times = []
        for _ in range(args.repeat):
            t = time.perf_counter()
            ctrl = controller(name)
            times.append(time.perf_counter() - t)
        print(f"controller({name!r}): {min(times):.2f} s wall (target < 3 s), verified={ctrl.verified}")
        t = time.perf_counter()
        rotor, torque, comb = controller_designs(name)
        print(f"  rotor-speed design {rotor.seconds:.2f} s (compile {rotor.gains.compile_seconds:.2f}, "
              f"solve {rotor.gains.solve_seconds:.2f}); torque design {torque.seconds:.2f} s "
              f"(compile {torque.gains.compile_seconds:.2f}, solve {torque.gains.solve_seconds:.2f}); "
              f"combination + analysis {time.perf_counter() - t - rotor.seconds - torque.seconds:.2f} s")

    # the whole operating region: the partial-load family and the full-load one (target: 10 s)
    from wtmrc.design.envelope import envelope_designs

    times = []
    for _ in range(args.repeat):
        env = envelope_designs()
        times.append(env.seconds)
    print(f"envelope_designs(): {min(times):.2f} s wall (target <= 10 s); partial load "
          f"{env.partial_load.seconds:.2f} s, verified={env.partial_load.verification.passed}; "
          f"full load verified={env.full_load.verified}")

    header = (f"{'design':<12} {'rules':>5} {'pairs':>5} {'model':>7} {'setup':>7} {'compile':>8} "
              f"{'solve':>7} {'verify':>7} {'total':>7}  verified")
    print()
    print(header)
    print("-" * len(header))
    for spec in (ROTOR_SPEED_SPEC, TORQUE_SPEC):
        for n in args.rules:
            rules = np.linspace(12.0, 25.0, n)
            r = _time_design(spec, rules, args.repeat)
            print(f"{spec.name:<12} {n:>5d} {r['pairs']:>5d} {r['model']:>7.2f} {r['setup']:>7.2f} "
                  f"{r['compile']:>8.2f} {r['solve']:>7.2f} {r['verify']:>7.3f} {r['total']:>7.2f}  {r['passed']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
