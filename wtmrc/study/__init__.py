"""Studies: the paper's scenarios (also on OpenFAST), metrics, the power curve by bins, evaluation, Monte Carlo campaigns, the run log, the Dask cluster."""

from __future__ import annotations

from wtmrc._exports import public_face

#: Module -> the public names it gives this subpackage (and ``wtmrc``), in ``__all__``'s order.
_EXPORTS = {
    "formulations": ("formulation_study",),
    "metrics": (
        "DecayEstimate", "METRIC_UNITS", "Overspeed", "RunMetrics", "compute_metrics",
        "damage_equivalent_load", "damping_from_log_decrement", "decay_ratio", "max_overshoot",
        "max_overspeed", "oscillation_decay", "peak_rate", "pitch_travel", "rms_error", "settling_time",
        "std", "step_settling_times", "time_mean", "NOT_APPLICABLE",
    ),
    "rainflow": ("rainflow_damage",),
    "pole_analysis": (
        "elastic_closed_loop_poles", "mrc_closed_loop_poles", "frozen_trajectory_poles", "drive_train_damping",
        "open_loop_drive_train_mode",
    ),
    "evaluation": (
        "MODEL_FOLLOWING_TARGETS", "drive_train_oscillation", "frt_summary", "gust_summary",
        "linear_drive_train_mode", "model_following_scores", "simultaneous_summary", "speed_increase_summary",
        "turbulent_summary", "compare_runs", "torsion_rate_decay", "RAMP_TORQUE_WINDOW", "RAMP_FINE_PITCH_MARGIN",
        "ramp_summary", "SETPOINT_SETTLE", "setpoint_summary",
    ),
    "runlog": (
        "LOG_COLUMNS", "RunLog", "campaign_settings", "log_path_for", "RunRecord", "SUMMARY_METRICS",
        "METRIC_DISPLAY",
    ),
    "cluster": ("Cluster", "open_cluster", "CONNECT_TIMEOUT"),
    "scenarios": (
        "SCENARIOS", "TURBULENT_TORQUE_STEPS", "TORQUE_REFERENCES", "turbulent_torque_steps", "TURBULENT_SPEEDS", "GUST_SPEEDS", "DEFAULT_SEED", "turbulent",
        "turbulent_run", "turbulent_family", "gust", "gust_family", "frt", "simultaneous", "speed_increase",
        "run", "ScenarioOptions", "speed_increase_sweep", "model_following_summary", "PRODUCTION_SPEEDS",
        "production", "production_run", "production_range", "check_production_speed", "RAMP_LOW", "RAMP_HIGH",
        "RAMP_HOLD", "RAMP_DURATION", "ramp", "ramp_run", "SETPOINT_FRACTIONS", "SETPOINT_DURATION", "STRATEGY_WIND_FIELD", "available_power", "setpoint",
        "setpoint_references", "setpoint_run",
    ),
    "power_curve": ("IEC_BIN_WIDTH", "BinnedPowerCurve", "window_means", "bin_power_curve", "binned_power_curve"),
    "measured_runs": ("with_measurements", "campaign_measurements"),
    "estimates": ("turbulent_estimates",),
    "openfast_runs": ("OPENFAST_SCENARIOS", "OPENFAST_CONTROLLERS", "openfast_run", "scenario_wind", "initial_state",
                      "case_controller"),
    "montecarlo": (
        "CampaignOptions", "DEFAULT_CONTROLLERS", "DEFAULT_SEEDS", "SUMMARY_COLUMNS", "seed_list", "run_one",
        "run_batch", "CHUNK", "run_chunk", "MonteCarloResult", "monte_carlo", "sample_statistics", "CAMPAIGN_SCENARIOS",
        "ended_early_rows",
    ),
}

__all__, __getattr__, __dir__ = public_face(__name__, _EXPORTS)
