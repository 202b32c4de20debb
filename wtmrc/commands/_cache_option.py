"""The ``--no-cache`` option of the sub-commands that design a controller (design, simulate, montecarlo).

:func:`wtmrc.cli.main` runs a command whose arguments have ``no_cache`` set
inside :func:`wtmrc.design.disabled`; ``WTMRC_NO_CACHE=1`` does the same for
every command.
"""

from __future__ import annotations


def add_cache_argument(parser) -> None:
    """Add ``--no-cache``: design afresh, neither read nor write the design cache (:mod:`wtmrc.design`)."""
    parser.add_argument(
        "--no-cache", action="store_true",
        help="synthesise the controller afresh instead of loading it from the design cache "
             "(~/.cache/wtmrc, verified when loaded); WTMRC_NO_CACHE=1 does the same",
    )
