"""Solve the paper's two controller designs, combine them into K_MT and verify all three.

Prints a summary (feasibility, gamma, D-region, closed-loop eigenvalue range,
verification) to stdout. With ``--json PATH`` also writes one JSON object with
the keys ``omega_r`` (rotor-speed design), ``torque`` (torque design) and
``combined`` (K_MT). Each holds ``rules`` (m/s), ``state_names`` (the order of
the augmented state ``[x, x_r, x_I]`` used by every matrix), ``input_names``,
``submodels`` (per rule ``A_bar`` and ``B_bar`` as nested lists, SI, pitch in
rad), ``gains`` (per rule ``K_bar`` for ``u = -sum h_j K_bar_j x_bar``, SI),
``reference_poles`` (``[re, im]`` pairs), ``eigenvalues`` (a list of
``{"i", "j", "values"}``: the closed-loop eigenvalues of plant plus integrator
for the active pair ``A_bar_i - B_bar_i K_bar_j``; the reference poles are
listed separately), ``d_region`` (``alpha_min``, ``alpha_max`` in 1/s,
``theta`` in rad), ``gamma`` (the H-infinity bound that holds, per unit;
``null`` for ``combined``), ``verified`` (bool), ``solver_status`` and
``solve_seconds``, and ``formulation``. ``combined`` also reports its ``analysis_lmi`` and its
``feedforward`` (per rule ``K_w`` for ``u += sum h_j K_w,j w``; zeros except for the
tracking-error formulation). The top level also has ``controller`` and ``formulation``. For the
controller over the whole region (``mrc-envelope``) the object also has ``partial_load``, the
partial-load family (torque input, rules below rated), in the same form.
``--controller NAME`` chooses the controller (default mrc-2dof, the book's).
A verified result is kept in the design cache (wtmrc.design) and loaded from it,
verified again, by the next call with the same inputs; ``--no-cache`` solves afresh.

The command always ends: each solve runs with its solver's fixed iteration
limit (``wtmrc.design.SOLVER_SETTINGS``: Clarabel 200, SCS 5000, ...) and a
time limit, and all the solves of the command (the designs, the two stages of
the torque row's input bound, a culprit search, the analysis LMI of K_MT) share
one deadline, ``--time-limit`` seconds (default 45) from the command's start:
each solve gets what is left, and none starts without time left. A design
stopped at a limit is a failure: exit status 1, no gains, one line on stderr
with the design, the solver's status and the limit it stopped at. As each solve
starts, a line on stderr names the design and the stage (``--no-progress``: none;
stdout is the summary alone). A solver that is not one of ``--solver``'s or not installed is refused
before any work (exit status 2).
"""

from __future__ import annotations

import json
import sys
import time

from wtmrc._io import check_output_paths, write_text
from wtmrc._validation import check_positive
from wtmrc.commands._cache_option import add_cache_argument
from wtmrc.commands._turbine_option import add_turbine_argument, turbine_of
from wtmrc.design import cache
from wtmrc.design.limits import LMI_SOLVERS, SolveBudget, check_lmi_solver
from wtmrc.exceptions import SynthesisError, VerificationError
from wtmrc.study.registry import DEFAULT_CONTROLLER, check_controller_name, designs, is_envelope, names

NAME = "design"

#: cvxpy solvers that handle the semidefinite LMI problems (the design refuses others, and one
#: that is not installed, before any work). Clarabel is the default, SCS the documented fallback.
SOLVERS = LMI_SOLVERS

#: Default of ``--time-limit``: seconds all the solves of the command may take, from its start. Python's
#: start-up (before it) and the compilation of the last solve (before its solver's clock starts) add a few
#: seconds: measured on two loaded cores, ``--time-limit 15`` ended after 19 s, so 45 ends within a minute.
TIME_LIMIT_DEFAULT = 45.0


def add_arguments(parser):

    parser.add_argument("--json", metavar="PATH", help="write the designs as one JSON object to PATH")
    parser.add_argument("--controller", default=DEFAULT_CONTROLLER, metavar="NAME",
                        help=f"which MRC controller's designs: {', '.join(names('mrc'))} (default {DEFAULT_CONTROLLER})")
    parser.add_argument("--solver", default="CLARABEL", type=str.upper,
                        help=f"cvxpy solver, one of {', '.join(SOLVERS)} that is installed: CLARABEL (default) or "
                             "SCS, a fallback that must pass the verifier (often it does not: a failed synthesis "
                             "is exit status 1)")
    parser.add_argument("--time-limit", type=float, default=TIME_LIMIT_DEFAULT, metavar="SECONDS",
                        help="seconds all the solves may take, from the command's start (default "
                             f"{TIME_LIMIT_DEFAULT:g}); each solve also stops at its solver's fixed iteration "
                             "limit. A design stopped at a limit fails (exit status 1, its status on stderr)")
    parser.add_argument("--no-progress", action="store_true",
                        help="no line on stderr as each solve starts (which design, which stage, which limits)")
    add_cache_argument(parser)
    add_turbine_argument(parser)


def _summary(name, label, record, seconds=None) -> str:
    import numpy as np

    reg = record["d_region"]
    vals = np.array([complex(*v) for e in record["eigenvalues"] for v in e["values"]])
    zeta = (-vals.real / np.abs(vals)).min()
    gamma = "n/a (combination)" if record["gamma"] is None else f"{record['gamma']:g} p.u."
    return (
        f"{label} [{name}]: {len(record['rules'])} rules {record['rules'][0]:g}..{record['rules'][-1]:g} m/s, "
        f"{len(record['eigenvalues'])} active pairs\n"
        f"  D-region alpha_min={reg['alpha_min']:g} alpha_max={reg['alpha_max']:g} "
        f"theta={reg['theta']:g} rad (damping >= {np.cos(reg['theta']):.4f}); gamma {gamma}\n"
        f"  closed-loop eigenvalues (plant + integrator): Re in [{vals.real.min():.4f}, {vals.real.max():.4f}], "
        f"min damping {zeta:.4f}; reference poles {[complex(*p) for p in record['reference_poles']]}\n"
        f"  solver status {record['solver_status']}, solve {record['solve_seconds']:.3f} s; "
        f"verified: {record['verified']}"
    )


def run(args) -> int:
    start = time.monotonic()
    check_controller_name(args.controller, "mrc")
    solver = check_lmi_solver(args.solver, "--solver")
    limit = check_positive("--time-limit", args.time_limit)
    out = check_output_paths(**{"--json": args.json}).get("--json")
    turbine = turbine_of(args)

    def progress(text):
        print(f"wtmrc design [{time.monotonic() - start:5.1f} s]: {text}", file=sys.stderr, flush=True)

    budget = SolveBudget.within(limit, progress=None if args.no_progress else progress, start=start)
    t0 = time.perf_counter()
    try:
        if is_envelope(args.controller):  # the whole region: both families, through their own cache entry
            env = cache.envelope_designs(turbine=turbine, solver=solver, budget=budget)
            rotor, torque, comb, partial = env.rotor, env.torque, env.full_load, env.partial_load
        else:
            (rotor, torque, comb), partial = designs(args.controller, turbine=turbine, solver=solver,
                                                     budget=budget), None
    except (SynthesisError, VerificationError) as exc:
        print(f"wtmrc design: synthesis with {args.solver} failed: {' '.join(str(exc).split())}", file=sys.stderr)
        return 1
    keys = ["omega_r", "torque", "combined"]
    report = {"omega_r": rotor.to_json(), "torque": torque.to_json(), "combined": comb.to_json(),
              "controller": args.controller, "formulation": comb.formulation}
    if partial is not None:
        report["partial_load"] = partial.to_json()
        keys.insert(0, "partial_load")
    seconds = time.perf_counter() - t0
    for key in keys:
        print(_summary(key, report[key]["label"], report[key]))
    ok = all(report[k]["verified"] for k in keys)
    print(f"all verified: {ok} ({seconds:.2f} s)")
    if out is not None:
        write_text(out, json.dumps(report, indent=1) + "\n")
        print(f"wrote {out}")
    return 0 if ok else 1
