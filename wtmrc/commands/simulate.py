"""Run one of the paper's scenarios on the nonlinear turbine and write the time series as CSV.

Scenarios: turbulent (IEC NTM class I B, torque-reference steps), gust (IEC
extreme operating gust), frt (torque reference to 0 p.u. for 150 ms), simultaneous
(torque and rotor-speed references -0.1 p.u. at 10 s, back at 50 s),
speed-increase (rotor-speed reference 0.5 -> 1 p.u.), production (the turbulent wind at rated
references, 600 s, any mean wind from cut-in to cut-out for a controller that runs below rated:
mrc-envelope, the PI baselines with the NREL torque law below rated, rosco; another MRC controller only
in its full-load rules) and ramp (the wind from ``--wind`` (4 m/s) to 24 m/s and back over
``--duration`` (890 s: 0.05 m/s per s, 30 s held at each end and at the top), for a controller that runs
below rated) and setpoint (production's wind, 240 s, the operator asking for 1.0, 0.6, 1.0, 0.6 of the
power the wind allows at ``--wind``, stepping every 60 s). The gust below the full-load region, for
such a controller, starts in the operating strategy's steady state. ``--controller NAME`` chooses the
controller: mrc-2dof (the book's default), mrc-2dof-no-derating, mrc-2dof-pl, mrc-tracking-error,
mrc-block-diagonal (the first reproduction), mrc-envelope (the whole region), or a PI baseline (pi, pi-cp, pi-fl; pi-rosco and
pi-rosco-exact with ROSCO's generator-speed filter, ROSCO's linear-fit and the exact per-point
schedule), rosco (NREL's compiled ROSCO 2.10.6 with the turbine's DISCON.IN, from the PyPI
wheel rosco: `pip install --no-deps rosco==2.10.6`; it has no torque-reference input and
ignores the scenarios' torque-reference steps) or discon:LIB[:INFILE], any Bladed-style DISCON
library LIB with its parameter file INFILE (paths relative to the working directory); an
unknown name exits with status 2 and lists the known ones. A DISCON library that cannot be
loaded, has no DISCON symbol or rejects its parameter file at the first call exits with
status 2; one that fails later in the run (aviFAIL < 0) with status 1 and its own message.

The CSV has a header row with the columns of wtmrc.sim.COLUMNS (SI units, pitch
in degrees). Exit status 0 on success, 1 if the simulation diverged (the CSV then
holds the run up to the divergence and the reason is printed on stderr), 2 on bad
input: checked before the run (the output path, the wind file, contradictory
options such as --seed or --wind with --wind-file, a wind outside the full-load
region and the controller's rules, a wind file that does not cover the run,
--output-dt above the duration, more than wtmrc._validation.MAX_SIM_STEPS
steps). The CSV is written to a temporary file and renamed into place.

``--grid electrical`` (frt only) replaces the paper's emulation of the fault (the torque
reference to 0 p.u. for 150 ms, the default ``--grid emulation``) by a grid voltage dip to
0 p.u. for 150 ms at 2 s and the full-converter model (wtmrc.plant.converter: the
generator-side torque loop, the DC link with its chopper, the grid side with the K-factor
reactive current): the references stay at 1 p.u. and the generator torque is what the
converter delivers. The CSV then adds the columns grid_voltage (p.u.), dc_link_voltage (V),
chopper_power (W), grid_active_power (W), grid_reactive_current (p.u.),
generator_torque_setpoint (N m) and generator_energy, chopper_energy, grid_energy (J from 0).

``--measurements estimated`` runs the controller on what the turbine measures
(wtmrc.measure.EstimatedMeasurements: NREL 5 MW-class sensors with noise, a
wind-speed estimate for the premise, a drive-train observer for the torsion
angle and the rotor speed); the sensor noise is seeded from --seed (default 1)
in a stream of its own (in every scenario), and --sensor-noise scales every noise level. The CSV
then adds the columns wind_speed_estimate, rotor_speed_estimate and
torsion_angle_estimate, and its premise column is the premise the controller
got, built from the wind estimate. An estimator that loses track (its estimate
leaves the rotor table's range) ends the run like a divergence, with its time
(exit 1). The default, ideal, is the paper's assumption: the exact state. A DISCON
controller (rosco, discon:...) runs its own estimators: it gets the sensor readings
(wtmrc.measure.discon_sensors.MeasuredDiscon, the same noise for the same seed) and its CSV
has the columns of wtmrc.sim.COLUMNS only.
"""

from __future__ import annotations

from wtmrc._io import check_input_file, check_output_paths
from wtmrc._validation import check_finite
from wtmrc.commands._cache_option import add_cache_argument
from wtmrc.commands._cold_start import announce_cold_start
from wtmrc.commands._turbine_option import add_turbine_argument, check_estimated_measurements, turbine_of
from wtmrc.control.discon import DisconController
from wtmrc.measure.discon_sensors import MeasuredDiscon
from wtmrc.measure.measured import (
    MEASUREMENTS,
    WIND_ESTIMATORS,
    divergence_message,
    sensors_scaled,
    write_csv,
)
from wtmrc.measure.sensors import turbine_sensors
from wtmrc.plant.wind import WindSeries, check_wind_field
from wtmrc.study.measured_runs import with_measurements
from wtmrc.study.registry import DEFAULT_CONTROLLER, build, check_controller_name, is_discon, names
from wtmrc.study.scenarios import FRT_GRIDS, SCENARIOS, TURBULENT_SCENARIOS
from wtmrc.study.scenarios import run as run_scenario

NAME = "simulate"


def add_arguments(parser):
    parser.add_argument("scenario", metavar="NAME",
                        help="turbulent, gust, frt, simultaneous, speed-increase or production")
    parser.add_argument("--wind", type=float, metavar="V",
                        help="mean (turbulent, production), initial (gust) or constant wind speed in m/s (default 16)")
    parser.add_argument("--seed", type=int, metavar="S",
                        help="turbulence seed (turbulent and production only; default 1); with --measurements estimated also the "
                             "seed of the sensor noise, in any scenario")
    parser.add_argument("--duration", type=float, metavar="T", help="simulated time in s (scenario default)")
    parser.add_argument("--wind-file", metavar="CSV",
                        help="use this wind series (CSV with columns time, wind_speed) instead of the scenario's")
    parser.add_argument("--wind-field", default=None, metavar="FIELD",
                        help="turbulent, production and setpoint only: what the rotor sees, point (the hub-height series, "
                             "the paper's) or rotor-effective (the series low-passed with 1.3 R / V, "
                             "wtmrc.plant.plant_wind; the CSV's wind_speed is then the rotor-effective wind); "
                             "default for turbulent the turbine file's wind_field (point for nrel5mw, "
                             "rotor-effective for iea15mw), for production and setpoint rotor-effective")
    parser.add_argument("--dt", type=float, default=None,
                        help="integration step in s (default: the turbine's, 0.01 for the NREL 5 MW)")
    parser.add_argument("--output-dt", type=float, default=0.02, help="recording interval in s (default 0.02)")
    parser.add_argument("--controller", default=None, metavar="NAME",
                        help=f"one of {', '.join(names())} (default {DEFAULT_CONTROLLER}, the book's), or "
                             "discon:LIB[:INFILE], a DISCON library and its parameter file; rosco (NREL's "
                             "compiled ROSCO) has no torque-reference input and ignores the torque-reference steps")
    parser.add_argument("--anti-windup", action="store_true", default=None,
                        help="conditional integration while an actuator limit is active (default: on for "
                             "mrc-2dof, off for the paper's laws)")
    parser.add_argument("--coordinates", default="deviation",
                        help="'deviation' (default: about the blended operating points) or 'absolute' "
                             "(the paper's equation on the absolute states)")
    parser.add_argument("--measurements", default="ideal", metavar="KIND",
                        help="ideal (default: the exact state, the paper's assumption) or estimated (sensors with "
                             "noise, estimated wind and drive-train states)")
    parser.add_argument("--sensor-noise", type=float, default=None, metavar="FACTOR",
                        help="with --measurements estimated: factor on every sensor noise level (default 1, the "
                             "NREL 5 MW-class levels of wtmrc.measure; 0 for noise-free sensors)")
    parser.add_argument("--wind-estimator", default=None, metavar="NAME",
                        help="with --measurements estimated: observer (default), ekf, ekf-sensors or ts")
    parser.add_argument("--grid", default="emulation", metavar="KIND",
                        help="frt only: emulation (default: the paper's, the torque reference to 0 p.u.) or "
                             "electrical (a grid voltage dip through the converter model; CSV with the converter's "
                             "columns)")
    parser.add_argument("--out", required=True, metavar="FILE.csv", help="where to write the time series")
    add_cache_argument(parser)
    add_turbine_argument(parser)


def run(args) -> int:
    import sys


    if args.scenario not in SCENARIOS:
        raise ValueError(f"unknown scenario {args.scenario!r}; choose one of {', '.join(SCENARIOS)}")

    name = DEFAULT_CONTROLLER if args.controller is None else check_controller_name(args.controller)
    if args.coordinates not in ("absolute", "deviation"):
        raise ValueError(f"--coordinates must be 'absolute' or 'deviation', got {args.coordinates!r}")
    if args.wind_file and args.seed is not None:
        raise ValueError("--seed and --wind-file exclude each other: the seed draws a turbulent wind, "
                         "the file replaces it")
    if args.wind_file and args.wind is not None:
        raise ValueError("--wind and --wind-file exclude each other: the file sets the wind")

    if args.wind_field is not None:
        check_wind_field(args.wind_field, "--wind-field")
    if args.wind_field not in (None, "point") and args.scenario not in TURBULENT_SCENARIOS:
        raise ValueError(f"--wind-field {args.wind_field} applies to the turbulent scenarios only "
                         f"({', '.join(TURBULENT_SCENARIOS)}), not to {args.scenario!r}")
    if args.grid not in FRT_GRIDS:
        raise ValueError(f"--grid must be one of {', '.join(FRT_GRIDS)}, got {args.grid!r}")
    if args.grid != "emulation" and args.scenario != "frt":
        raise ValueError(f"--grid {args.grid} applies to the frt scenario only, not to {args.scenario!r}")
    wrap = _measurement_options(args)
    out = check_output_paths(**{"--out": args.out})["--out"]
    wind = None
    if args.wind_file:
        path = check_input_file("--wind-file", args.wind_file, what="the wind file")
        try:
            wind = WindSeries.from_csv(path)
        except OSError as exc:
            raise ValueError(f"cannot read the wind file {args.wind_file!r}: {exc.strerror or exc}") from None
    with announce_cold_start(f"wtmrc simulate {args.scenario}"):  # a first run compiles, a cold cache designs
        result, controller = _simulate(args, name, wrap, wind)
    if wrap is None or isinstance(controller, MeasuredDiscon):
        result.to_csv(out)
        message = result.message
    else:

        write_csv(result, controller, out)
        message = divergence_message(result, controller)
    if result.diverged:
        print(f"wtmrc simulate {args.scenario}: {message}; wrote {len(result)} samples to {args.out}",
              file=sys.stderr)
        return 1
    print(f"wtmrc simulate {args.scenario}: ok, {len(result)} samples "
          f"(t = 0 .. {result.time[-1]:g} s) written to {args.out}")
    return 0


def _simulate(args, name, wrap, wind):
    """``(result, controller)``: the scenario's run with the controller ``name`` (estimated measurements with ``wrap``)."""
    controller = name
    turbine = turbine_of(args)
    if wrap is not None:

        inner = build(name, turbine, anti_windup=args.anti_windup, coordinates=args.coordinates)
        if isinstance(inner, DisconController) and args.wind_estimator is not None:
            raise ValueError(f"--wind-estimator does not apply to {name!r}: a DISCON library runs its own estimators "
                             "on the sensor readings")
        # the NREL 5 MW's sensors, scaled to the turbine's ratings (the same for the NREL 5 MW itself)
        sensors = sensors_scaled(wrap["noise_scale"], turbine_sensors(turbine.params), name="--sensor-noise")
        controller = with_measurements(inner, "estimated", seed=1 if args.seed is None else args.seed,
                                       sensors=sensors, wind_estimator=wrap["wind_estimator"], params=turbine.params,
                                       aero=turbine.aero())
    # with estimated measurements the seed also seeds the sensors, so it is no error outside the turbulent scenario
    seed = args.seed if wrap is None or args.scenario in TURBULENT_SCENARIOS else None
    result = run_scenario(
        args.scenario, wind_speed=args.wind, seed=seed, duration=args.duration, wind=wind,
        output_dt=args.output_dt, anti_windup=args.anti_windup, coordinates=args.coordinates,
        controller=controller, turbine=turbine, while_building="python",  # a first run does not wait for the build
        **({} if args.dt is None else {"dt": args.dt}),
        **({} if args.wind_field is None else {"wind_field": args.wind_field}),
        **({} if args.grid == "emulation" else {"grid": args.grid}),
    )
    return result, controller


def _measurement_options(args):
    """``None`` for ideal measurements, else the sensors and the wind estimator; ValueError on bad values."""

    if args.measurements not in MEASUREMENTS:
        raise ValueError(f"--measurements must be one of {', '.join(MEASUREMENTS)}, got {args.measurements!r}")
    if args.measurements == "ideal":
        for option, value in (("--sensor-noise", args.sensor_noise), ("--wind-estimator", args.wind_estimator)):
            if value is not None:
                raise ValueError(f"{option} applies to --measurements estimated only")
        return None
    check_estimated_measurements(args, is_discon(args.controller or DEFAULT_CONTROLLER))
    estimator = "observer" if args.wind_estimator is None else args.wind_estimator
    if estimator not in WIND_ESTIMATORS:
        raise ValueError(f"--wind-estimator must be one of {', '.join(WIND_ESTIMATORS)}, got {estimator!r}")
    scale = 1.0 if args.sensor_noise is None else check_finite("--sensor-noise", args.sensor_noise)
    sensors_scaled(scale, name="--sensor-noise")  # a bad factor is refused before any work
    return {"noise_scale": scale, "wind_estimator": estimator}
