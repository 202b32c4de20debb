"""One line on stderr for each slow first step of a command: compiling the kernel, designing a controller.

A first ``wtmrc simulate`` after an install or an upgrade compiles the simulation
kernel into a library (:mod:`wtmrc.sim.aot`; kept afterwards, its compile logged on
:data:`wtmrc.sim.kernel.LOGGER`) and, with an empty design cache,
designs its controller (:mod:`wtmrc.design`); both take seconds, and
:func:`announce_cold_start` says so while they happen (the modules' loggers, shown on
stderr within the block). The library's build starts at once, in a process of its own,
so that it runs beside the design on a second core; a short simulation that comes before
the build is done runs as Python meanwhile (:data:`wtmrc.sim.kernel.PYTHON_WHILE_BUILDING_STEPS`,
said on the same logger), and the build goes on after the command ends. A warm start prints nothing.
"""

from __future__ import annotations

import contextlib
import logging
import sys

from wtmrc.sim.kernel import LOGGER as KERNEL_LOGGER
from wtmrc.sim.kernel import start_library_build

#: The logger that says when a controller is designed (:mod:`wtmrc.study.registry`).
DESIGN_LOGGER = "wtmrc.study.registry"


class _Once(logging.Filter):
    """Lets each message through once (one line for the many functions numba compiles)."""

    def __init__(self):
        super().__init__()
        self.said = set()

    def filter(self, record):
        said = record.msg in self.said
        self.said.add(record.msg)
        return not said


@contextlib.contextmanager
def announce_cold_start(prog: str, *, build_kernel: bool = True):
    """Within the block, ``PROG: compiling ...`` (once) and ``PROG: designing ...`` lines on stderr.

    ``build_kernel``: first start building the kernel's library in the background if it is
    missing (:func:`wtmrc.sim.kernel.start_library_build`), so that on a fresh install it compiles while the
    command designs its controller.
    """
    formatter = logging.Formatter(f"{prog}: %(message)s")
    design, kernel = logging.StreamHandler(sys.stderr), logging.StreamHandler(sys.stderr)
    kernel.addFilter(_Once())
    saved = []
    for name, handler in ((DESIGN_LOGGER, design), (KERNEL_LOGGER, kernel)):
        handler.setFormatter(formatter)
        logger = logging.getLogger(name)
        saved.append((logger, handler, logger.level))
        logger.addHandler(handler)
        logger.setLevel(logging.INFO)
    try:
        if build_kernel:
            start_library_build()
        yield
    finally:
        for logger, handler, level in saved:
            logger.removeHandler(handler)
            logger.setLevel(level)
