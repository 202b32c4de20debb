"""The ``wtmrc`` command line.

Sub-commands are the modules of :mod:`wtmrc.commands` named in
:data:`COMMAND_MODULES`; see that package's docstring for the contract each
module fulfils. Exit status: 0 on success, 2 on a usage error or a
:class:`ValueError` raised by a command (reported as ``wtmrc: error: ...`` on
stderr, without a traceback).
"""

from __future__ import annotations

import argparse
import importlib
import sys
from types import ModuleType
from typing import Sequence

import wtmrc

__all__ = ["COMMAND_MODULES", "build_parser", "main"]

#: Module names (in :mod:`wtmrc.commands`) of the sub-commands, in help order.
COMMAND_MODULES: tuple[str, ...] = ("operating_points", "simulate", "figures", "design", "baseline", "montecarlo", "turbine")


def _load_commands() -> list[ModuleType]:
    return [importlib.import_module(f"wtmrc.commands.{name}") for name in COMMAND_MODULES]


def build_parser(commands: Sequence[ModuleType] | None = None) -> argparse.ArgumentParser:
    """Return the top-level parser with one sub-parser per command module.

    Parameters
    ----------
    commands : sequence of modules, optional
        Command modules to register; by default those named in
        :data:`COMMAND_MODULES`.
    """
    if commands is None:
        commands = _load_commands()
    parser = argparse.ArgumentParser(
        prog="wtmrc",
        description="Model reference control of wind turbines with Takagi-Sugeno fuzzy systems.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {wtmrc.__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for module in commands:
        doc = (module.__doc__ or "").strip()
        summary = doc.splitlines()[0] if doc else None
        cmd = sub.add_parser(module.NAME, help=summary, description=doc or None,
                             formatter_class=argparse.RawDescriptionHelpFormatter)
        module.add_arguments(cmd)
        cmd.set_defaults(_run=module.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit status.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments without the program name; by default ``sys.argv[1:]``.
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        status = args._run(args)
    except ValueError as exc:
        print(f"{parser.prog}: error: {exc}", file=sys.stderr)
        return 2
    return 0 if status is None else int(status)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
