"""Gain schedule of the PI baseline (ROSCO's pole-placement rule on our linearisation).

``--schedule exact`` (default) is the package's schedule: steady states at rated torque, the
constant-torque plant, poles placed exactly at every point. ``--schedule rosco`` is the
schedule ROSCO's own tuning gives for the turbine: ROSCO's operating points (30 from
``v_rated`` to cut-out), A and B fitted linearly in wind speed, and ROSCO's constant-power
term when the turbine's ROSCO controller runs constant power above rated (the turbine file's
``[baseline] constant_power``, set for the NREL 5 MW); its JSON also has ``schedule``, ``fit``
and ``constant_power_term`` (1/s).

With ``--json`` prints ``{"pitch_rad": [...], "kp": [...], "ki": [...], ...}``:
the scheduling pitch in rad, ``kp`` in s and ``ki`` dimensionless, for the
error ``e = omega_g,ref - omega_g`` (generator speed in rad/s, reference minus
measurement) and pitch in rad, ``beta = beta_I + kp e``, ``d beta_I / dt = ki e``.
Both gains are negative (an overspeed pitches to feather), as in ROSCO's
DISCON.IN; a ``--zeta`` / ``--omega-n`` so small that ``kp`` would turn
positive at some operating point (``2 zeta omega_n`` below the aerodynamic
damping there) is refused with exit status 2. Also ``wind_speed`` (m/s) of each operating point, ``omega_n``,
``zeta``. Without ``--json`` a table with the frozen closed-loop poles is
printed.
"""

from __future__ import annotations

from wtmrc.commands._turbine_option import add_turbine_argument, aero_of, turbine_of
from wtmrc.control.pi_tuning import SCHEDULES, tune_pitch_pi

NAME = "baseline"


def add_arguments(parser):
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    parser.add_argument("--omega-n", type=float, default=None, metavar="W",
                        help="closed-loop natural frequency in rad/s (default: the turbine's ROSCO value, "
                             "0.6 for the NREL 5 MW)")
    parser.add_argument("--zeta", type=float, default=None,
                        help="closed-loop damping ratio (default: the turbine's ROSCO value, 0.7 for the NREL 5 MW)")
    parser.add_argument("--schedule", choices=SCHEDULES, default="exact",
                        help="exact: the package's schedule (default); rosco: the one ROSCO's tuning gives "
                             "for the turbine (its operating points, linear fit, constant-power term)")
    parser.add_argument("--wind", type=float, nargs="+", metavar="V",
                        help="wind speeds (m/s) of the operating points (default: 12 to 25 in 0.5 m/s steps; "
                             "with --schedule rosco, ROSCO's 30 from v_rated to cut-out)")
    parser.add_argument("--table", metavar="PATH",
                        help="a ROSCO-format Cp_Ct_Cq file to use instead of the turbine's table")
    add_turbine_argument(parser)


def run(args) -> int:
    import json
    import math

    turbine = turbine_of(args)
    omega_n = turbine.baseline["omega_n"] if args.omega_n is None else args.omega_n
    zeta = turbine.baseline["zeta"] if args.zeta is None else args.zeta
    # the turbine file's own ROSCO inputs are taken as ROSCO takes them; a --zeta / --omega-n of the
    # user's that would turn K_P positive is refused
    rosco = {"schedule": "rosco", "constant_power": turbine.constant_power} if args.schedule == "rosco" else {}
    schedule = tune_pitch_pi(turbine.params, aero_of(args, turbine), wind_speeds=args.wind,
                             omega_n=omega_n, zeta=zeta,
                             allow_positive_kp=args.zeta is None and args.omega_n is None, **rosco)
    if args.json:
        print(json.dumps(schedule.as_json(), indent=2))
        return 0
    poles = schedule.closed_loop_poles()
    print("e = omega_g,ref - omega_g (rad/s); beta = beta_I + kp e, d beta_I/dt = ki e (rad)")
    print(f"{'v (m/s)':>8} {'pitch (deg)':>12} {'kp (s)':>11} {'ki (-)':>11} {'poles (1/s)':>22}")
    for k in range(len(schedule)):
        pole = poles[k, 1]
        print(f"{schedule.wind_speed[k]:8.2f} {math.degrees(schedule.pitch[k]):12.3f} {schedule.kp[k]:11.5f} "
              f"{schedule.ki[k]:11.5f} {pole.real:10.4f} +/- {abs(pole.imag):.4f}j")
    return 0
