"""List the shipped turbines, or print one as a turbine file.

``wtmrc turbine list`` prints one line per shipped turbine (name and title).
``wtmrc turbine show NAME|FILE`` prints the turbine as a TOML turbine file (every
quantity with its unit and source, the rotor-performance table as an absolute
path) that ``--turbine FILE`` accepts unchanged:
``wtmrc turbine show iea15mw > t.toml; wtmrc operating-points --turbine t.toml``.
"""

from __future__ import annotations

from wtmrc.commands._turbine_option import turbine_of
from wtmrc.plant.turbines import list_turbines, to_toml

NAME = "turbine"


def add_arguments(parser):
    parser.add_argument("action", metavar="ACTION", help="list or show")
    parser.add_argument("name", nargs="?", metavar="NAME|FILE", help="the turbine to show (show only)")


def run(args) -> int:

    if args.action == "list":
        if args.name:
            raise ValueError("'wtmrc turbine list' takes no NAME")
        for row in list_turbines():
            print(f"{row['name']:10s} {row['title']}")
        return 0
    if args.action == "show":
        if not args.name:
            raise ValueError("'wtmrc turbine show' needs a NAME or FILE (see 'wtmrc turbine list')")
        args.turbine = args.name
        print(to_toml(turbine_of(args)), end="")
        return 0
    raise ValueError(f"unknown action {args.action!r}; choose list or show")
