"""The ``wtmrc`` command line.

Sub-commands are the modules of :mod:`wtmrc.commands` named in
:data:`COMMAND_MODULES`; see that package's docstring for the contract each
module fulfils. Only the command that runs is imported: the others are listed
from their source (``NAME`` and the docstring's first line), so ``wtmrc --help``
and a usage error never import the package's numerical parts. Before anything
imports numpy, :func:`main` sets the variables of :mod:`wtmrc._reproducible`
that the environment lacks (OpenBLAS's kernels and threads, numpy's SIMD
loops), so that a result has the same bits on every x86-64 machine. Every
failure is one line on stderr, never a traceback:

====  ==========================================================================
exit  meaning
====  ==========================================================================
0     success
1     the work failed: a simulation diverged, a synthesis failed
      (:class:`~wtmrc.exceptions.SynthesisError`), a DISCON library failed
      during a run (:class:`~wtmrc.exceptions.DisconFailed`), OpenFAST failed
      (:class:`~wtmrc.exceptions.OpenFASTFailed`), a file could not be written
      (disk full, ...), memory ran out, or an unexpected internal error (set
      ``WTMRC_TRACEBACK=1`` to see its traceback)
2     bad input: a usage error or a :class:`ValueError` raised by a command, or no
      OpenFAST 5 executable (:class:`~wtmrc.exceptions.OpenFASTNotFound`)
      (``wtmrc: error: ...``)
130   interrupted (Ctrl-C); a Monte Carlo keeps its finished runs (``--resume``)
====  ==========================================================================
"""

from __future__ import annotations

import argparse
import ast
import atexit
import gc
import importlib
import importlib.util
import os
import sys
from types import ModuleType
from pathlib import Path
from typing import Sequence

from wtmrc._version import __version__
from wtmrc._io import describe_os_error
from wtmrc._reproducible import apply as apply_reproducible_settings
from wtmrc.exceptions import (
    ClusterUnavailable,
    DisconFailed,
    OpenFASTFailed,
    OpenFASTNotFound,
    SimulationDiverged,
    SynthesisError,
    WorkerDied,
)

__all__ = ["COMMAND_MODULES", "build_parser", "main"]

#: Module names (in :mod:`wtmrc.commands`) of the sub-commands, in help order.
COMMAND_MODULES: tuple[str, ...] = ("operating_points", "simulate", "figures", "design", "baseline", "montecarlo", "turbine",
                                    "export_discon", "openfast")


def _load_commands() -> list[ModuleType]:
    return [importlib.import_module(f"wtmrc.commands.{name}") for name in COMMAND_MODULES]


def _listed(name: str) -> tuple[str, str]:
    """``(NAME, docstring)`` of the command module ``name``, read from its source without importing it."""
    full = f"wtmrc.commands.{name}"
    if full in sys.modules:  # already imported (or registered by a test)
        module = sys.modules[full]
        return module.NAME, module.__doc__ or ""
    tree = ast.parse(Path(importlib.util.find_spec(full).origin).read_text(encoding="utf-8"))
    command = next(ast.literal_eval(node.value) for node in tree.body if isinstance(node, ast.Assign)
                   and any(isinstance(t, ast.Name) and t.id == "NAME" for t in node.targets))
    return command, ast.get_docstring(tree, clean=False) or ""


def _add_command(sub, command: str, doc: str):
    doc = doc.strip()
    return sub.add_parser(command, help=doc.splitlines()[0] if doc else None, description=doc or None,
                          formatter_class=argparse.RawDescriptionHelpFormatter)


def build_parser(commands: Sequence[ModuleType] | None = None, *,
                 argv: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """Return the top-level parser with one sub-parser per command module.

    Parameters
    ----------
    commands : sequence of modules, optional
        Command modules to register, each with its arguments; by default those named in
        :data:`COMMAND_MODULES`.
    argv : sequence of str, optional
        The arguments about to be parsed: then only the command they name (their first
        argument that is not an option) is imported and given its arguments; the other
        commands are listed by name and summary only.
    """
    if commands is None and argv is None:
        commands = _load_commands()
    parser = argparse.ArgumentParser(
        prog="wtmrc",
        description="Model reference control of wind turbines with Takagi-Sugeno fuzzy systems.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    if commands is not None:
        for module in commands:
            cmd = _add_command(sub, module.NAME, module.__doc__ or "")
            module.add_arguments(cmd)
            cmd.set_defaults(_run=module.run)
        return parser
    chosen = next((a for a in argv if not a.startswith("-")), None)
    for name in COMMAND_MODULES:
        command, doc = _listed(name)
        if command != chosen:
            _add_command(sub, command, doc)
            continue
        module = importlib.import_module(f"wtmrc.commands.{name}")
        cmd = _add_command(sub, module.NAME, module.__doc__ or "")
        module.add_arguments(cmd)
        cmd.set_defaults(_run=module.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit status.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments without the program name; by default ``sys.argv[1:]``: then the process ends
        with this call (the console script, ``python -m wtmrc``), and its last garbage collection
        skips the objects it made (numba's compiler leaves a large graph of them, whose collection
        at exit took 0.3 to 0.6 s; the exit handlers still run first).
    """
    apply_reproducible_settings()  # before a command imports numpy; does nothing once numpy is imported
    if argv is None:
        atexit.register(gc.freeze)
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(argv=argv)
    args = parser.parse_args(argv)
    prog = parser.prog

    def fail(text: str, status: int) -> int:
        print(f"{prog}: {' '.join(str(text).split())}", file=sys.stderr)
        return status

    try:
        # layers: the design cache (and with it the design subpackage) only once a command runs
        from wtmrc.design.cache import disabled

        with disabled(getattr(args, "no_cache", False)):  # --no-cache (commands/_cache_option.py)
            status = args._run(args)
    except KeyboardInterrupt as exc:
        return fail(str(exc) or "interrupted", 130)
    except (ValueError, OpenFASTNotFound) as exc:  # no OpenFAST 5: like a missing compiler, the user's to install
        return fail(f"error: {exc}", 2)
    except BrokenPipeError:  # `wtmrc ... | head`: the reader left; not an error worth a message
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 1
    except OSError as exc:

        name = f" {exc.filename!r}:" if getattr(exc, "filename", None) else ""
        return fail(f"error:{name} {describe_os_error(exc)}", 1)
    except MemoryError:
        return fail("error: out of memory; ask for a smaller run", 1)
    except Exception as exc:  # noqa: BLE001 - the command line never shows a traceback

        if isinstance(exc, (SynthesisError, SimulationDiverged, WorkerDied, ClusterUnavailable, DisconFailed,
                            OpenFASTFailed)):
            return fail(f"error: {exc}", 1)
        if os.environ.get("WTMRC_TRACEBACK"):
            raise
        return fail(f"internal error: {type(exc).__name__}: {exc} (a bug; WTMRC_TRACEBACK=1 shows the traceback)", 1)
    return 0 if status is None else int(status)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
