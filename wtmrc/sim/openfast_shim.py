"""A grid that removes the generator torque on OpenFAST: a DISCON library around the controller's.

OpenFAST's ServoDyn applies the torque a DISCON library demands (record 47) as the generator torque
and reports the applied torque back (record 23). To let the grid take the torque away for a fault's
interval whatever the controller demands (what :class:`wtmrc.sim.GridFault` ``"remove-torque"`` does
in wtmrc's simulator), :func:`torque_removal` puts a small C library (``torque_shim.c``, beside this
module) between ServoDyn and the controller: it passes every call through to the controller's own
library, with the controller's own parameter file, and then writes 0 into record 47 for
``start <= t < end`` (``t`` = record 2). The controller is not told; it sees the loss in the
measured torque at its next call, as on a real grid.

The shim is compiled once with the system's C compiler (as ``wtmrc export-discon`` compiles,
linked with libdl) and cached by the sha256 of its source, the generated avrSWAP header and the
compile command (:func:`wtmrc.export.library.cached_library`, :func:`shim_library`). Its parameter file (:func:`shim_text`) names the controller's library,
the controller's parameter file and the interval.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

from wtmrc._io import write_text
from wtmrc._validation import check_positive
from wtmrc.exceptions import OpenFASTCaseError
from wtmrc.sim.openfast_case import CaseController

__all__ = [
    "SHIM_LIBRARY",
    "SHIM_MAGIC",
    "SHIM_PARAMETERS",
    "SHIM_SOURCE",
    "shim_library",
    "shim_text",
    "torque_removal",
]

#: The shim's C source (package data beside this module), its compiled library and parameter file names.
SHIM_SOURCE, SHIM_LIBRARY, SHIM_PARAMETERS = "torque_shim.c", "libwtmrc_torque_shim.so", "torque_shim.in"
#: The first line of the shim's parameter file.
SHIM_MAGIC = "wtmrc-torque-shim 1"
#: Linked after the source: libdl (dlopen), libm.
_LIBRARIES = ("dl", "m")


def shim_library(*, cc: str | None = None) -> Path:
    """The compiled shim, built once and cached by its source, header and compile command
    (:func:`wtmrc.export.library.cached_library`).

    Raises
    ------
    wtmrc.exceptions.ExportError
        No C compiler, or the compile failed.
    """
    # the export's compile step: at the top it would hang the exporter's modules (the MRC's chain) under here
    # layers: the longest import chain would grow by this module
    from wtmrc.export import library as export

    return export.cached_library(Path(__file__).with_name(SHIM_SOURCE).read_bytes(), export.header_text(),
                                 source_name=SHIM_SOURCE, library_name=SHIM_LIBRARY, cc=cc, libraries=_LIBRARIES)


def _path_word(path) -> str:
    text = os.fspath(path)
    if not text or "\n" in text or "#" in text or text != text.strip():
        raise OpenFASTCaseError(f"the torque shim cannot name the path {text!r} (empty, a line break, '#' or blanks "
                                "at an end)")
    return text


def shim_text(library, infile, start: float, end: float) -> str:
    """The shim's parameter file: the controller's ``library`` and ``infile`` (relative to the shim's file or
    absolute) and the interval ``[start, end)`` in s in which the demanded torque is overwritten by 0.

    Raises
    ------
    ValueError
        For ``start < 0`` or ``end <= start``.
    """
    start = check_positive("start", start, allow_zero=True)
    end = float(end)
    if not (math.isfinite(end) and end > start):
        raise ValueError(f"end must be finite and after start = {start!r} s, got {end!r}")
    return (f"{SHIM_MAGIC}\n# written by wtmrc.sim.openfast_shim: the grid removes the generator torque\n"
            f"library {_path_word(library)}\ninfile {_path_word(infile)}\n"
            f"remove_torque {start!r} {end!r}  # s: record 47 is 0 for start <= t < end\n")


def torque_removal(controller: CaseController, start: float, end: float, folder, *, cc: str | None = None
                   ) -> CaseController:
    """``controller`` with the grid removing its generator torque for ``start <= t < end``, as a case controller.

    Writes the shim's parameter file into ``folder`` (created) and returns the shim as the case's library,
    the file as its infile, and ``controller``'s infile, files and (where it is copied) library as the
    files beside it in the case's ``controller/`` folder, named by their file names; a library that stays
    where it is (``copy_library=False``, ROSCO's) is named by its absolute path and listed as
    ``external``.

    Raises
    ------
    wtmrc.exceptions.OpenFASTCaseError
        If two of the controller's files have the same name (they would overwrite each other beside the
        shim) or one is named ``torque_shim.in``.
    """
    if not isinstance(controller, CaseController):
        raise TypeError(f"controller must be a CaseController, got {type(controller).__name__}")
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    beside = [Path(controller.infile), *map(Path, controller.files)]
    if controller.copy_library:
        beside.append(Path(controller.library))
        library = Path(controller.library).name
        external = tuple(controller.external)
    else:
        library = Path(controller.library).resolve()
        external = (library, *controller.external)
    names = [p.name for p in beside] + [SHIM_PARAMETERS, SHIM_LIBRARY]
    clash = sorted({n for n in names if names.count(n) > 1})
    if clash:
        raise OpenFASTCaseError(f"controller {controller.name!r}: files named {', '.join(clash)} twice beside the shim")
    infile = write_text(folder / SHIM_PARAMETERS, shim_text(library, Path(controller.infile).name, start, end))
    return CaseController(f"{controller.name}+torque-removal", shim_library(cc=cc), infile, tuple(beside),
                          external=external)
