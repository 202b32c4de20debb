"""Steady operating points of the full-load region (rated speed and torque, pitch from the table).

Prints a JSON list, one object per wind speed, with the keys ``wind_speed``
(m/s), ``pitch_deg``, ``rotor_speed`` (rad/s), ``generator_torque`` (N m,
high-speed shaft), ``dTr_dpitch`` (N m/rad), ``dTr_drotor_speed`` (N m s/rad)
and ``dTr_dwind`` (N m s/m). Without ``--json`` a table is printed instead.
"""

from __future__ import annotations

from wtmrc.commands._turbine_option import add_turbine_argument, aero_of, turbine_of
from wtmrc.plant.turbine import full_load_operating_points

NAME = "operating-points"


def add_arguments(parser):
    parser.add_argument(
        "--wind", type=float, nargs="+", metavar="V",
        help="wind speeds in m/s (default: the turbine's TS rules; NREL 5 MW: 12 to 25 in 1 m/s steps)",
    )
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    parser.add_argument(
        "--table", metavar="PATH",
        help="a ROSCO-format Cp_Ct_Cq file to use instead of the turbine's table",
    )
    add_turbine_argument(parser)


def run(args) -> int:
    import json


    turbine = turbine_of(args)
    aero = aero_of(args, turbine)
    speeds = args.wind if args.wind else list(turbine.rules)
    points = full_load_operating_points(aero, speeds)
    if args.json:
        print(json.dumps([op.as_json() for op in points], indent=2))
        return 0
    print(f"{'v (m/s)':>8} {'pitch (deg)':>12} {'omega_r (rad/s)':>16} {'T_g (N m)':>11} "
          f"{'dTr/dbeta':>12} {'dTr/domega':>12} {'dTr/dv':>12}")
    for op in points:
        print(f"{op.wind_speed:8.2f} {op.pitch_deg:12.3f} {op.rotor_speed:16.4f} {op.generator_torque:11.2f} "
              f"{op.dTr_dpitch:12.4g} {op.dTr_drotor_speed:12.4g} {op.dTr_dwind:12.4g}")
    return 0
