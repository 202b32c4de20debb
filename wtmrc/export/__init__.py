"""The MRC controller as a DISCON shared library: C source, parameter file, compile step.

:func:`export_discon` writes the generic C library (wtmrc's MRC PDC law and its
estimators, ported to C99), its avrSWAP header, the compiled
``libwtmrc_discon.so`` and the design's parameter file, which OpenFAST's
ServoDyn, Bladed or QBlade load as any Bladed-style controller;
:func:`replay` checks a library against a Python run, call by call.
"""

from __future__ import annotations

from wtmrc.export.library import (  # noqa: F401
    DISCON_COMPILE_FLAGS,
    DISCON_HEADER,
    DISCON_LIBRARY,
    DISCON_PARAMETERS,
    DISCON_SOURCE,
    compile_library,
    compiler,
    export_discon,
    header_text,
)
from wtmrc.export.parameters import (  # noqa: F401
    PARAMETER_FORMAT_VERSION,
    PARAMETER_MAGIC,
    exported_controller,
    parameter_text,
    read_parameters,
    schedule_rows,
    write_parameters,
)
from wtmrc.export.replay import DisconLibrary, replay, replay_differences  # noqa: F401

__all__ = [
    "DISCON_COMPILE_FLAGS", "DISCON_HEADER", "DISCON_LIBRARY", "DISCON_PARAMETERS", "DISCON_SOURCE",
    "compile_library", "compiler", "export_discon", "header_text",
    "PARAMETER_FORMAT_VERSION", "PARAMETER_MAGIC", "exported_controller", "parameter_text", "read_parameters",
    "schedule_rows", "write_parameters",
    "DisconLibrary", "replay", "replay_differences",
]
