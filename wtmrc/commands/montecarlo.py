"""Monte Carlo comparison of the controllers on the turbulent scenario (seeds x wind speeds x controllers).

``--scenario production`` runs the production scenario instead (the same wind at rated references, any
mean wind speed from cut-in to cut-out for mrc-envelope, pi, pi-cp, pi-rosco, pi-rosco-exact and rosco;
default wind speeds 4 6 8 10 11.4 12 14 18 22; the PI baselines run NREL's torque law below rated, on
either kind of measurements).

Runs the paper's turbulent scenario (100 s, torque-reference steps) for every
seed, mean wind speed and controller on both cores, with a progress bar on
stderr, writes the summary table as CSV (``--csv``, default
``montecarlo.csv``) and prints it: per controller, wind speed and metric the
mean over the seeds and the 95 % t-based confidence interval of the mean
(the CSV also has the 2.5 / 97.5 percentiles of the runs). Both controllers
see the same wind for a given seed. Runs that diverge are counted and left
out of the statistics (``--strict``: an error instead). Controllers: mrc-2dof
(the book's default), mrc-tracking-error, mrc-block-diagonal (the first
reproduction), pi (ROSCO-tuned gain-scheduled PI, constant torque), pi-cp
(constant power), pi-fl (no partial-load torque fallback), pi-rosco and pi-rosco-exact
(ROSCO's generator-speed filter; ROSCO's linear-fit and the exact per-point schedule).

Every output path is checked before the first run (exit 2). Each finished run
is written at once to a run log next to the output, ``<--runs-csv or
--csv>.partial``; Ctrl-C stops the campaign within a second or two (exit 130)
and keeps the log, and ``--resume`` continues it without redoing the finished
runs. The runs go to ``--workers`` threads of this process (the built-in controllers and
DISCON libraries run in the compiled kernel, which releases the GIL), to a local Dask
cluster of ``--workers`` processes with ``--executor processes``, or, with
``--scheduler tcp://HOST:PORT``, to an existing cluster started with ``dask
scheduler`` and ``dask worker tcp://HOST:PORT`` (the same wtmrc installed on
every worker); the files written are the same either way
(wtmrc.study.montecarlo.campaign_executor). An address that is
not of that form exits with status 2, a scheduler that does not answer within
5 s with status 1. Once the summary (and ``--runs-csv``) are written, each to a temporary
file renamed into place, the log is removed. At most 100,000 runs
(wtmrc._validation.MAX_RUNS).
"""

from __future__ import annotations

from wtmrc._io import check_output_paths, write_text
from wtmrc._validation import check_scheduler_address
from wtmrc.commands._cache_option import add_cache_argument
from wtmrc.commands._turbine_option import add_turbine_argument, check_estimated_measurements, turbine_of
from wtmrc.measure.measured import MEASUREMENTS
from wtmrc.plant.wind import check_wind_field
from wtmrc.study.cluster import silence_logs
from wtmrc.study.montecarlo import (
    CAMPAIGN_SCENARIOS,
    LOCAL_EXECUTORS,
    campaign_executor,
    monte_carlo,
)
from wtmrc.study.registry import is_discon, names
from wtmrc.study.runlog import log_path_for
from wtmrc.study.scenarios import TORQUE_REFERENCES

NAME = "montecarlo"


def add_arguments(parser):
    parser.add_argument("--seeds", type=int, default=20, metavar="N", help="number of seeds, 1 .. N (default 20)")
    parser.add_argument("--wind", type=float, nargs="+", metavar="V",
                        help="mean wind speeds in m/s (default 12 14 16 18; production: 4 6 8 10 11.4 12 14 18 22)")
    parser.add_argument("--controllers", nargs="+", default=["mrc-2dof", "pi"], metavar="NAME",
                        help=f"controllers to compare, of {', '.join(names())} (default: mrc-2dof pi)")
    parser.add_argument("--duration", type=float, default=100.0, metavar="T", help="seconds per run (default 100)")
    parser.add_argument("--t-start", type=float, default=None, metavar="T",
                        help="start of the metrics window in s (default: the whole run)")
    parser.add_argument("--workers", type=int, default=None, metavar="K",
                        help="threads, or with --executor processes worker processes of a local Dask cluster "
                             "(default: 2 or the CPU count; 1: this thread alone)")
    parser.add_argument("--executor", choices=LOCAL_EXECUTORS, default=None,
                        help="threads (the default with numba) or processes (a local Dask cluster: for a DISCON "
                             "library that is not safe on threads); same results")
    parser.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT",
                        help="run on an existing Dask cluster (`dask scheduler`, `dask worker tcp://HOST:PORT`) "
                             "instead of a local one; same results")
    parser.add_argument("--csv", default="montecarlo.csv", metavar="PATH", help="summary CSV (default montecarlo.csv)")
    parser.add_argument("--runs-csv", default=None, metavar="PATH", help="also write one row per run")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument("--strict", action="store_true", help="a diverged run is an error (exit status 2)")
    parser.add_argument("--measurements", default="ideal", metavar="KIND",
                        help="ideal (default: the exact state) or estimated (sensors with noise and estimators, "
                             "wtmrc.measure; turbines with the NREL 5 MW's parameters)")
    parser.add_argument("--wind-field", default=None, metavar="FIELD",
                        help="what the rotor sees: point (the hub-height series) or rotor-effective (the series "
                             "low-passed with 1.3 R / V, wtmrc.plant.plant_wind); default for turbulent the turbine "
                             "file's wind_field (point for nrel5mw, rotor-effective for iea15mw), for production "
                             "rotor-effective on every turbine")
    parser.add_argument("--torque-reference", default="steps", metavar="KIND",
                        help="steps (default: the paper's torque-reference steps) or rated (rated torque "
                             "throughout, for a controller without a torque-reference input such as rosco)")
    parser.add_argument("--scenario", default="turbulent", metavar="NAME",
                        help="turbulent (default: the paper's) or production (rated references from cut-in to "
                             "cut-out, the plant starting in the operating strategy's steady state)")
    add_cache_argument(parser)
    add_turbine_argument(parser)
    parser.add_argument("--resume", action="store_true",
                        help="continue an interrupted campaign from its run log (<--runs-csv or --csv>.partial)")


def run(args) -> int:
    if args.measurements not in MEASUREMENTS:
        raise ValueError(f"--measurements must be one of {', '.join(MEASUREMENTS)}, got {args.measurements!r}")
    if args.measurements == "estimated":
        check_estimated_measurements(args, all(map(is_discon, args.controllers)))

    if args.wind_field is not None:
        check_wind_field(args.wind_field, "--wind-field")
    if args.torque_reference not in TORQUE_REFERENCES:
        raise ValueError(f"--torque-reference must be one of {', '.join(TORQUE_REFERENCES)}, "
                         f"got {args.torque_reference!r}")
    if args.scenario not in CAMPAIGN_SCENARIOS:
        raise ValueError(f"--scenario must be one of {', '.join(CAMPAIGN_SCENARIOS)}, got {args.scenario!r}")
    if args.scheduler is not None:

        check_scheduler_address("--scheduler", args.scheduler)
    log_path = log_path_for(args.csv, args.runs_csv) if (args.csv or "").strip() else None
    paths = check_output_paths(**{"--csv": args.csv, "--runs-csv": args.runs_csv, "run log": log_path})
    if campaign_executor(args.controllers, args.workers, args.scheduler, args.executor) in ("processes", "cluster"):
        silence_logs()  # dask's: the command's stderr is the progress bar and one line of result
    result = monte_carlo(
        args.seeds, wind_speeds=args.wind, controllers=args.controllers, duration=args.duration,
        t_start=args.t_start, workers=args.workers, progress=not args.no_progress, turbine=turbine_of(args),
        log_path=paths["run log"], resume=args.resume, measurements=args.measurements,
        scheduler=args.scheduler, executor=args.executor, wind_field=args.wind_field,
        torque_reference=args.torque_reference, scenario=args.scenario,
    )
    try:
        text = result.summary_text(strict=args.strict)
    except ValueError as exc:  # --strict and a run diverged: the finished runs stay in the log
        raise ValueError(f"{exc}; the {len(result.runs)} runs are kept in {str(paths['run log'])!r} "
                         "(--resume without --strict reuses them)") from None
    write_text(paths["--csv"], result.summary_csv())
    if args.runs_csv:
        write_text(paths["--runs-csv"], result.runs_csv())
    paths["run log"].unlink(missing_ok=True)
    print(text)
    print(f"summary written to {args.csv}" + (f", runs to {args.runs_csv}" if args.runs_csv else "")
          + f"; wall time {result.elapsed:.1f} s with {result.workers} worker(s)")
    return 0
