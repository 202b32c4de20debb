"""The control laws: the Controller protocol, the MRC PDC controller, the PI baseline and its tuning, the partial-load laws, ROSCO's speed filter, a DISCON.IN's gain schedule."""

from __future__ import annotations

from wtmrc.control.discon_schedule import (  # noqa: F401
    SHIPPED_DISCON,
    DisconGainSchedule,
    read_discon_gain_schedule,
    schedule_agreement,
    shipped_discon,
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
    ROSCO_GAIN_SCHEDULE_POINTS,
    SCHEDULE_VARIABLES,
    SCHEDULES,
    TORQUE_MODES,
    ZETA,
    PIGainSchedule,
    pi_gains,
    rosco_constant_power_term,
    rosco_operating_torque,
    rosco_schedule_wind_speeds,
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
from wtmrc.exceptions import DisconFileError  # noqa: F401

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
    "SCHEDULES",
    "ROSCO_GAIN_SCHEDULE_POINTS",
    "rosco_schedule_wind_speeds",
    "rosco_operating_torque",
    "rosco_constant_power_term",
    "DisconFileError",
    "SHIPPED_DISCON",
    "DisconGainSchedule",
    "read_discon_gain_schedule",
    "schedule_agreement",
    "shipped_discon",
    "SCHEDULE_VARIABLES",
    "TORQUE_MODES",
    "PIBaseline",
    "MRCPDCController",
]
