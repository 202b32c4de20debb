"""Run a scenario on OpenFAST's NREL 5 MW (tower, blades, drive train) with a DISCON controller.

``wtmrc openfast run SCENARIO --controller NAME --out DIR`` writes an OpenFAST case of the
land-based NREL 5 MW (the model of the rosco wheel; wtmrc.sim.openfast_case), runs OpenFAST 5
on it, reads its binary output and writes DIR/result.csv: the columns time, wind_speed,
rotor_speed, generator_speed (rad/s), generator_torque (N m), pitch_deg, shaft_torque (N m),
electrical_power (W) as wtmrc simulate names them, and rotor_average_wind_speed (m/s),
tower_base_fa_moment, tower_base_ss_moment, blade_root_flap_moment, blade_root_edge_moment
(N m). SCENARIO: turbulent (the hub-height series of `wtmrc simulate turbulent` for the same
--wind and --seed, uniform over the rotor; an MRC library carries its torque-reference steps),
turbulent-rated (the same wind, constant rated references), steady (a constant wind), turbulent-full-field (a TurbSim box of the same mean speed, IEC
class B and seed, 15 x 15 points over 145 m, generated once and cached), turbulent-full-field-rated (that box at
constant rated references); the events gust (the
extreme operating gust of `wtmrc simulate gust`, 30 s), frt (the paper's fault ride through as
`wtmrc simulate frt` emulates it, MRC controllers only, 10 s) and frt-remove-torque (the grid
removes the generator torque for the same 150 ms, both controllers, 10 s). NAME: rosco (NREL's ROSCO 2.10.6 with the NREL 5 MW's DISCON.IN)
or an MRC controller (mrc-2dof, ...: exported as `wtmrc export-discon` does, into a temporary
folder). --duration defaults to the scenario's (100 s, gust 30 s, the fault ride throughs 10 s). OpenFAST is found through WTMRC_OPENFAST, PATH, then the cache that
`python3 dev.py openfast` builds; results are cached by their inputs
(WTMRC_OPENFAST_NO_CACHE=1 runs afresh). Exit 0 on success, 1 if OpenFAST failed (the last
lines of its log on stderr), 2 on bad input or when no OpenFAST 5 is found.
"""

from __future__ import annotations

import sys
import time

from wtmrc._io import check_output_dir
from wtmrc.commands._cache_option import add_cache_argument
from wtmrc.study.openfast_runs import (
    OPENFAST_CONTROLLERS,
    FRT_SCENARIOS,
    OPENFAST_SCENARIOS,
    SEEDED_SCENARIOS,
    check_combination,
    default_duration,
    openfast_run,
)
from wtmrc.study.scenarios import DEFAULT_SEED

NAME = "openfast"


def add_arguments(parser):
    parser.add_argument("action", metavar="ACTION", choices=("run",), help="run")
    parser.add_argument("scenario", metavar="SCENARIO", help=f"{' or '.join(OPENFAST_SCENARIOS)}")
    parser.add_argument("--controller", required=True, metavar="NAME",
                        help=f"the DISCON controller: {', '.join(OPENFAST_CONTROLLERS)}")
    parser.add_argument("--wind", type=float, default=16.0, metavar="V",
                        help="mean (turbulent), initial (gust) or constant wind speed in m/s (default 16)")
    parser.add_argument("--seed", type=int, default=DEFAULT_SEED, metavar="S",
                        help=f"seed of the turbulence (default {DEFAULT_SEED}; turbulent only)")
    parser.add_argument("--duration", type=float, default=None, metavar="T",
                        help="simulated time in s (default the scenario's: 100, gust 30, frt and frt-remove-torque 10)")
    parser.add_argument("--fault-start", type=float, default=None, metavar="T",
                        help="frt and frt-remove-torque: the fault's start in s (default 2, as wtmrc simulate frt; "
                             "on OpenFAST that lies in the shaft's start-up transient)")
    parser.add_argument("--out", required=True, metavar="DIR", help="the folder to write result.csv into")
    add_cache_argument(parser)


def run(args) -> int:
    start = time.perf_counter()
    if args.scenario not in OPENFAST_SCENARIOS:
        raise ValueError(f"SCENARIO must be one of {', '.join(OPENFAST_SCENARIOS)}, got {args.scenario!r}")
    if args.controller not in OPENFAST_CONTROLLERS:
        raise ValueError(f"--controller must be one of {', '.join(OPENFAST_CONTROLLERS)}, got {args.controller!r}")
    if args.scenario not in SEEDED_SCENARIOS and args.seed != DEFAULT_SEED:
        raise ValueError(f"--seed applies to the turbulent scenarios only ({', '.join(SEEDED_SCENARIOS)}), "
                         f"not to {args.scenario}")
    check_combination(args.scenario, args.controller)
    if args.fault_start is not None and args.scenario not in FRT_SCENARIOS:
        raise ValueError(f"--fault-start applies to {' and '.join(FRT_SCENARIOS)} only, not to {args.scenario}")
    duration = default_duration(args.scenario, args.fault_start) if args.duration is None else args.duration
    folder = check_output_dir("--out", args.out)
    result = openfast_run(args.scenario, args.controller, wind_speed=args.wind, seed=args.seed, duration=duration,
                          fault_start=args.fault_start)
    path = folder / "result.csv"
    result.to_csv(path)
    print(path)
    how = "read from the cache" if result.cached else f"OpenFAST ran {result.wall_time:.1f} s"
    print(f"openfast {args.scenario} {args.controller} {args.wind:g} m/s, {duration:g} s: {how} "
          f"({result.version}); {time.perf_counter() - start:.1f} s in all", file=sys.stderr)
    return 0
