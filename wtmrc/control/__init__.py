"""The control laws: the Controller protocol, the MRC PDC controller, the PI baseline and its tuning, the partial-load laws, ROSCO's speed filter."""

from __future__ import annotations

from wtmrc.control.discon import (  # noqa: F401
    ROSCO_INSTALL,
    DisconController,
    rosco_library,
)
from wtmrc.control.mrc_controller import (  # noqa: F401
    MRCPDCController,
)
from wtmrc.control.partial_load import (  # noqa: F401
    DERATING_BAND,
    derated_torque_reference,
    optimal_mode_constant,
    partial_load_torque,
)
from wtmrc.control.pi import (  # noqa: F401
    PIBaseline,
)
from wtmrc.control.pi_tuning import (  # noqa: F401
    DEFAULT_SCHEDULE_WIND_SPEEDS,
    OMEGA_N,
    SCHEDULE_FITS,
    SCHEDULE_VARIABLES,
    TORQUE_MODES,
    ZETA,
    PIGainSchedule,
    pi_gains,
    tune_pitch_pi,
)
from wtmrc.control.protocol import (  # noqa: F401
    Controller,
)
from wtmrc.control.speed_filter import (  # noqa: F401
    ROSCO_NREL5MW_CORNER,
    ROSCO_NREL5MW_FILTER_ORDER,
    LowPassFilter,
    lowpass_step,
    rosco_pi_baseline,
)

__all__ = [
    "Controller",
    "optimal_mode_constant",
    "partial_load_torque",
    "DERATING_BAND",
    "derated_torque_reference",
    "ROSCO_NREL5MW_CORNER",
    "ROSCO_NREL5MW_FILTER_ORDER",
    "LowPassFilter",
    "lowpass_step",
    "rosco_pi_baseline",
    "OMEGA_N",
    "ZETA",
    "SCHEDULE_FITS",
    "DEFAULT_SCHEDULE_WIND_SPEEDS",
    "pi_gains",
    "PIGainSchedule",
    "tune_pitch_pi",
    "SCHEDULE_VARIABLES",
    "TORQUE_MODES",
    "PIBaseline",
    "MRCPDCController",
    "DisconController",
    "ROSCO_INSTALL",
    "rosco_library",
]
