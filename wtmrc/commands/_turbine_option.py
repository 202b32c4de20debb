"""The ``--turbine NAME|FILE`` option shared by the sub-commands, and its resolution.

One place for the option's spelling, default and help, and for turning it (and
an optional ``--table``) into a :class:`wtmrc.plant.Turbine` and its
aerodynamics. Light at import time (the CLI imports every command module).
"""

from __future__ import annotations

from wtmrc._io import check_input_file
from wtmrc.plant.turbine import Aerodynamics, RotorPerformance, nrel5mw
from wtmrc.plant.turbines import load_turbine

DEFAULT = "nrel5mw"


def add_turbine_argument(parser) -> None:
    """Add ``--turbine NAME|FILE`` (default ``nrel5mw``, the paper's turbine)."""
    parser.add_argument(
        "--turbine", default=DEFAULT, metavar="NAME|FILE",
        help="a shipped turbine (see 'wtmrc turbine list') or a turbine file "
             "(TOML, as printed by 'wtmrc turbine show'); default nrel5mw, the paper's turbine",
    )


def turbine_of(args):
    """The :class:`wtmrc.plant.Turbine` named by ``args.turbine``."""

    try:
        return load_turbine(getattr(args, "turbine", None) or DEFAULT)
    except OSError as exc:
        raise ValueError(f"cannot read the turbine file {args.turbine!r}: {exc.strerror or exc}") from None


def check_estimated_measurements(args, discon_only: bool) -> None:
    """Refuse ``--measurements estimated`` for a built-in controller on ``args.turbine`` unless the turbine has
    the NREL 5 MW's parameters (the sensor levels and estimator models are theirs; any rotor-performance table,
    whose estimators then take it); ``discon_only``: every controller is a DISCON library, which runs on any
    turbine's sensors."""
    if discon_only or turbine_of(args).params == nrel5mw():
        return
    raise ValueError("--measurements estimated is defined for turbines with the NREL 5 MW's parameters only (its "
                     "sensor levels and estimator models; any rotor-performance table, e.g. nrel5mw-ccblade: the "
                     f"estimators take the turbine's own), got --turbine {args.turbine!r}; a DISCON controller "
                     "(rosco, discon:LIB) runs on any turbine's sensors (wtmrc.measure.turbine_sensors)")


def aero_of(args, turbine):
    """The turbine's aerodynamics, with the table of ``args.table`` (if the command has it) instead."""


    table = getattr(args, "table", None)
    if table is None:
        return turbine.aero()
    path = check_input_file("--table", table, what="the table")
    try:
        return Aerodynamics(turbine.params, RotorPerformance.from_file(path))
    except OSError as exc:
        raise ValueError(f"cannot read the table {table!r}: {exc.strerror or exc}") from None
