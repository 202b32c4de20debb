"""The control laws: the Controller protocol, the MRC PDC controller, the PI baseline and its tuning, the partial-load laws, ROSCO's speed filter, a DISCON.IN's gain schedule."""

from __future__ import annotations

from wtmrc._exports import public_face

#: Module -> the public names it gives this subpackage (and ``wtmrc``), in ``__all__``'s order.
_EXPORTS = {
    "discon": ("DisconController", "ROSCO_INSTALL", "rosco_library"),
    "protocol": ("Controller",),
    "partial_load": (
        "partial_load_torque", "DERATING_BAND", "derated_torque_reference",
    ),
    "speed_filter": (
        "ROSCO_NREL5MW_CORNER", "ROSCO_NREL5MW_FILTER_ORDER", "LowPassFilter", "lowpass_step",
        "rosco_pi_baseline",
    ),
    "pi_tuning": (
        "OMEGA_N", "ZETA", "SCHEDULE_FITS", "DEFAULT_SCHEDULE_WIND_SPEEDS", "pi_gains", "PIGainSchedule",
        "tune_pitch_pi", "SCHEDULES", "ROSCO_GAIN_SCHEDULE_POINTS", "rosco_schedule_wind_speeds",
        "rosco_operating_torque", "rosco_constant_power_term", "rosco_turbine_schedule", "SCHEDULE_VARIABLES", "TORQUE_MODES",
    ),
    "wtmrc.exceptions": ("DisconFileError", "DisconInputError", "DisconFailed"),
    "discon_schedule": (
        "SHIPPED_DISCON", "DisconGainSchedule", "read_discon_gain_schedule", "read_discon_settings",
        "schedule_agreement", "shipped_discon",
    ),
    "pi": ("PIBaseline",),
    "mrc_controller": ("MRCPDCController",),
}

__all__, __getattr__, __dir__ = public_face(__name__, _EXPORTS)
