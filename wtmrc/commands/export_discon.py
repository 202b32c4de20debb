"""Export an MRC controller with its estimators as a Bladed-style DISCON shared library (C).

Writes into ``--out DIR``: ``wtmrc_discon.c`` (the generic C99 source),
``wtmrc_discon.h`` (the avrSWAP record numbers), ``libwtmrc_discon.so`` (compiled
with ``$CC`` or ``cc``) and ``wtmrc_discon.in`` (the design's parameter file:
pass its path as the controller's input file, ``accINFILE``). The library runs
the MRC PDC law on the drive-train observer's estimates from the sensor
readings in its records (see wtmrc.export.library for the call contract), as
``wtmrc simulate --measurements estimated`` runs it. ``--scenario turbulent``
puts that scenario's torque-reference steps into the reference schedule
(default: constant rated rotor speed and torque). MRC controllers only; a
missing C compiler or a failed compile is exit status 2, and nothing is left
in DIR.
"""

from __future__ import annotations

import sys
import time

from wtmrc._io import check_output_dir
from wtmrc.commands._cache_option import add_cache_argument
from wtmrc.commands._turbine_option import add_turbine_argument, turbine_of
from wtmrc.export.library import compiler, export_discon
from wtmrc.measure.measured import EstimatedMeasurements
from wtmrc.measure.sensors import NREL5MW_SENSORS
from wtmrc.sim.inputs import References
from wtmrc.study.registry import DEFAULT_CONTROLLER, build, check_controller_name, names
from wtmrc.study.scenarios import TURBULENT_TORQUE_STEPS

NAME = "export-discon"

#: The scenarios whose references the library can carry: their reference steps, no grid faults and
#: the controller's own reference model (frt and speed-increase change it, and frt has grid faults).
SCHEDULE_SCENARIOS = ("turbulent", "gust")


def add_arguments(parser):
    parser.add_argument("--controller", default=DEFAULT_CONTROLLER, metavar="NAME",
                        help=f"the MRC controller: {', '.join(names('mrc'))} (default {DEFAULT_CONTROLLER})")
    parser.add_argument("--scenario", default=None, choices=SCHEDULE_SCENARIOS,
                        help="take the reference schedule of this scenario (turbulent: its torque steps; "
                             "default constant rated rotor speed and torque)")
    parser.add_argument("--out", required=True, metavar="DIR", help="the folder to write the four files into")
    add_cache_argument(parser)
    add_turbine_argument(parser)


def run(args) -> int:
    start = time.perf_counter()
    name = args.controller
    if name in names("pi"):
        raise ValueError(f"--controller {name!r} is a PI baseline; export-discon exports MRC controllers only: "
                         f"{', '.join(names('mrc'))}")
    check_controller_name(name, "mrc")
    compiler()  # no compiler: the error before any work, and before the folder is created
    turbine = turbine_of(args)
    folder = check_output_dir("--out", args.out)
    params, aero = turbine.params, turbine.aero()
    refs = None
    if args.scenario == "turbulent":
        refs = References.per_unit(params, 1.0, TURBULENT_TORQUE_STEPS)
    inner = build(name, turbine)
    wrapper = EstimatedMeasurements(inner, NREL5MW_SENSORS, seed=0, params=params, aero=aero, record=False)
    title = f"controller {name}, turbine {turbine.name}, references {args.scenario or 'constant rated'}"
    files = export_discon(wrapper, folder, references=refs, title=title)
    for key in ("library", "parameters", "source", "header"):
        print(f"{key:>10}: {files[key]}")
    print(f"exported {name} for {turbine.name} in {time.perf_counter() - start:.1f} s", file=sys.stderr)
    return 0
