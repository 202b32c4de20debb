"""The simulator: the compiled kernel, simulate and simulate_batch, the reference, grid-fault and grid-voltage inputs; OpenFAST as an optional plant."""

from __future__ import annotations

from wtmrc._exports import public_face

#: Module -> the public names it gives this subpackage (and ``wtmrc``), in ``__all__``'s order.
_EXPORTS = {
    "inputs": ("Steps", "References", "GRID_FAULT_MODES", "GridFault", "VoltageProfile", "ElectricalGrid"),
    "simulator": (
        "COLUMNS", "ELECTRICAL_COLUMNS", "SimulationResult", "PLANT_STATE_NAMES", "plant_derivative", "simulate", "RUN_OPTIONS",
        "simulate_batch",
    ),
    "openfast": ("OPENFAST_COLUMNS", "OpenFASTResult", "find_openfast", "openfast_version", "read_outb", "run_case",
                 "case_digest", "openfast_cache_dir"),
    "openfast_case": ("CaseController", "OpenFASTCase", "write_case", "model_folder"),
}

__all__, __getattr__, __dir__ = public_face(__name__, _EXPORTS)
