"""The plant: turbine data and aerodynamics, turbine files, the nonlinear models, the TS model, the wind, the converter."""

from __future__ import annotations

from wtmrc._exports import public_face

#: Module -> the public names it gives this subpackage (and ``wtmrc``), in ``__all__``'s order.
_EXPORTS = {
    "turbine": (
        "TurbineParameters", "nrel5mw", "turbine_table", "RotorPerformance", "Aerodynamics", "OperatingPoint",
        "steady_state", "operating_point", "full_load_operating_points", "full_load_range",
        "rated_wind_speed", "fine_pitch_peak", "PowerCurve", "power_curve", "report_steady_state", "steady_state_comparison",
        "pitch_comparison", "RPM", "BETA_MIN_LIMIT",
    ),
    "cq_table": ("bicubic", "PiecewiseBicubic", "cq_table_of"),
    "models": (
        "OneMassModel", "DriveTrainModel", "DriveTrainActuatorModel", "plant_coefficients", "plant_rhs",
    ),
    "converter": ("ConverterParameters", "MAX_SUBSTEP", "OUTPUT_NAMES", "simulate_converter"),
    "operating_strategy": (
        "SLIP_SPEED_RATIO", "REPORT_CUT_IN_GENERATOR_SPEED", "REPORT_REGION2_GENERATOR_SPEED",
        "REPORT_OPTIMAL_MODE_CONSTANT", "REGIONS", "optimal_mode_constant", "torque_law", "OperatingStrategy",
        "operating_strategy", "strategy_range", "region_boundaries", "strategy_operating_point",
        "strategy_operating_points", "derated_operating_points", "strategy_curve",
    ),
    "ts": ("DEFAULT_RULES", "PREMISES", "TSModel", "approximation_error", "approximation_error_peaks",
           "perturbed_approximation_error"),
    "region_ts": ("MIN_REGION_RULES", "SWEEP_RULE_COUNTS", "FULL_LOAD_SPACINGS", "region_rules", "region_ts", "region_error_sweep"),
    "memberships": ("TriangularMemberships", "segment", "segment_weights", "neighbour_pairs", "rule_index"),
    "wind": (
        "REFERENCE_TURBULENCE_INTENSITY", "REFERENCE_WIND_SPEED", "EOG_SHAPE_MAX", "EOG_SHAPE_MIN",
        "IECClass", "WindSeries", "constant_wind", "eog_amplitude", "extreme_operating_gust",
        "kaimal_spectrum", "reference_turbulence_intensity", "reference_wind_speed", "rotor_effective_filter",
        "sigma_1", "ramp_wind", "step_wind", "turbulence_scale", "turbulent_wind", "WIND_FIELDS", "check_wind_field", "check_wind_series",
        "plant_wind",
    ),
    "turbines": (
        "PACKAGE_DATA", "PARAMETER_UNITS", "SHIPPED", "Turbine", "list_turbines", "load_turbine",
        "resolve_table", "table_reference", "to_toml",
    ),
    "wtmrc.exceptions": ("TurbineFileError",),
}

__all__, __getattr__, __dir__ = public_face(__name__, _EXPORTS)
