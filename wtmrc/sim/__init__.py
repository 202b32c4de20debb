"""The simulator: the compiled kernel, simulate and simulate_batch, the reference and grid-fault inputs."""

from __future__ import annotations

from wtmrc.sim.inputs import (  # noqa: F401
    GRID_FAULT_MODES,
    GridFault,
    References,
    Steps,
)
from wtmrc.sim.simulator import (  # noqa: F401
    COLUMNS,
    PLANT_STATE_NAMES,
    RUN_OPTIONS,
    SimulationResult,
    plant_derivative,
    simulate,
    simulate_batch,
)

__all__ = [
    "Steps",
    "References",
    "GRID_FAULT_MODES",
    "GridFault",
    "COLUMNS",
    "SimulationResult",
    "PLANT_STATE_NAMES",
    "plant_derivative",
    "simulate",
    "RUN_OPTIONS",
    "simulate_batch",
]
