"""The MRC controller as a DISCON shared library: C source, parameter file, compile step.

:func:`~wtmrc.export.library.export_discon` writes the generic C library (wtmrc's MRC PDC law and its
estimators, ported to C99), its avrSWAP header, the compiled
``libwtmrc_discon.so`` and the design's parameter file, which OpenFAST's
ServoDyn, Bladed or QBlade load as any Bladed-style controller;
:func:`~wtmrc.export.replay.replay` checks a library against a Python run, call by call.
"""

from __future__ import annotations

from wtmrc._exports import public_face

#: Module -> the public names it gives this subpackage (and ``wtmrc``), in ``__all__``'s order.
_EXPORTS = {
    "wtmrc.exceptions": ("ExportError",),
    "library": (
        "DISCON_COMPILE_FLAGS", "DISCON_HEADER", "DISCON_LIBRARY", "DISCON_PARAMETERS", "DISCON_SOURCE",
        "compile_library", "compiler", "export_discon", "header_text",
    ),
    "parameters": (
        "PARAMETER_FORMAT_VERSION", "PARAMETER_MAGIC", "FaultInterval", "exported_controller", "parameter_text",
        "read_parameters", "schedule_rows", "write_parameters",
    ),
    "replay": ("DisconLibrary", "replay", "replay_differences"),
}

__all__, __getattr__, __dir__ = public_face(__name__, _EXPORTS)
