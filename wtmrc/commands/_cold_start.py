"""One line on stderr for each slow first step of a command: compiling the kernel, designing a controller.

A first ``wtmrc simulate`` after an install or an upgrade compiles the simulation
kernel with numba (cached afterwards, :mod:`wtmrc.sim.kernel`) and, with an empty design
cache, designs its controller (:mod:`wtmrc.design`); both take seconds, and
:func:`announce_cold_start` says so while they happen. A warm start prints nothing.
"""

from __future__ import annotations

import contextlib
import logging
import sys

#: The logger that says when a controller is designed (:mod:`wtmrc.study.registry`).
DESIGN_LOGGER = "wtmrc.study.registry"


@contextlib.contextmanager
def announce_cold_start(prog: str):
    """Within the block, ``PROG: compiling ...`` (once) and ``PROG: designing ...`` lines on stderr."""
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter(f"{prog}: %(message)s"))
    logger = logging.getLogger(DESIGN_LOGGER)
    level = logger.level
    logger.addHandler(handler)
    logger.setLevel(logging.INFO)
    try:
        with _compile_note(prog):
            yield
    finally:
        logger.removeHandler(handler)
        logger.setLevel(level)


@contextlib.contextmanager
def _compile_note(prog: str):
    """numba's compile events (a cache miss): one line at the first."""
    try:
        from numba.core import event
    except ImportError:  # pragma: no cover - numba is a dependency; without it nothing is compiled
        yield
        return

    class Note(event.Listener):
        said = False

        def on_start(self, ev):
            if not self.said:
                self.said = True
                where = getattr(getattr(ev.data.get("dispatcher"), "stats", None), "cache_path", None)
                print(f"{prog}: compiling the simulation kernel with numba (once after an install or a change; "
                      f"cached afterwards{f' in {where}' if where else ''})", file=sys.stderr, flush=True)

        def on_end(self, ev):
            pass

    with event.install_listener("numba:compile", Note()):
        yield
