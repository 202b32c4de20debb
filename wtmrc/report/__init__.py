"""Reporting: tables, the registry of the book's figures, the chapters' studies, the plots."""

from __future__ import annotations

from wtmrc._exports import public_face

#: Module -> the public names it gives this subpackage (and ``wtmrc``), in ``__all__``'s order.
_EXPORTS = {
    "tables": (
        "is_missing", "markdown_table", "quantity_table", "table_one_table", "design_summary_table",
        "torque_row_table", "certificate_table", "tracking_spread_table", "controllers_table",
        "controllability_table", "drift_table", "coordinates_table", "model_following_table",
        "pi_schedule_table", "paired_metrics_table", "elastic_poles_table", "comparison_frt_table",
        "monte_carlo_table", "turbine_parameter_table", "pitch_comparison_table", "rule_inputs_table",
        "design_rules_table", "scenario_rows_table", "measured_scenario_table", "measured_estimator_table",
        "measured_diagnostic_table", "measured_pi_table", "noise_sweep_table", "rosco_settings_table",
        "rosco_steady_table", "rosco_wind_field_table", "ended_early_table", "schedule_agreement_table", "exported_check_table",
        "frt_mechanical_table",
        "frt_electrical_table", "frt_damping_table", "frt_sensitivity_table", "turbine_parameters_table",
        "steady_state_comparison_table", "formulation_table", "verification_table", "speed_increase_sweep_table",
        "speed_increase_controllers_table", "speed_increase_quantities_table", "SPEED_INCREASE_QUANTITIES",
        "drive_train_mode_table", "results_turbulent_table", "results_gust_table", "results_simultaneous_table", "results_frt_table", "torsion_damping_table",
        "openfast_regulation_table", "openfast_del_table", "openfast_difference_table", "torque_following_table", "pitch_band_table",
        "openfast_seed_table", "openfast_wind_table", "production_table", "table_edge_table", "envelope_family_table", "derated_table", "frozen_poles_table", "ramp_table", "region_gust_table", "setpoint_table", "drive_train_table",
        "openfast_gust_table", "openfast_frt_table", "overspeed_table", "overspeed_summary_table", "openfast_frt_drive_train_table",
    ),
    "rosco_comparison": (
        "ROSCO_SETTINGS", "ROSCO_STEADY_SPEEDS", "ROSCO_SEEDS", "ROSCO_CONTROLLERS", "ESTIMATED_CONTROLLERS",
        "EXPORT_SEEDS", "NO_SETTLING", "WIND_FIELD_SEEDS",
        "rosco_settings_rows", "rosco_steady_rows", "rosco_schedule_rows", "rosco_paired_runs", "rosco_monte_carlo",
        "rosco_wind_field_rows", "exported_library_check",
    ),
    "production": (
        "PRODUCTION_CONTROLLERS", "PRODUCTION_SEEDS", "PRODUCTION_DURATION", "PRODUCTION_WINDOW", "PRODUCTION_T_START",
        "PRODUCTION_WIND_FIELD", "ProductionRun", "ProductionStudy", "production_study", "production_rows",
        "production_curve_rows", "table_edge_rows", "production_figure", "REGION_THREE_METRICS", "region_three_rows",
        "REGION_CAMPAIGN_SPEEDS", "REGION_CAMPAIGN_SEEDS", "REGION_CAMPAIGN_MEASUREMENTS", "region_campaigns",
        "region_campaign_rows",
    ),
    "openfast_comparison": (
        "OPENFAST_WIND_SPEEDS", "OPENFAST_SEED", "OPENFAST_SEEDS", "FULL_FIELD_SEEDS", "COMPARED", "T_SKIP", "T_AFTER_STEP",
        "WOHLER_EXPONENTS", "REGULATION_METRICS", "LOAD_METRICS", "SEED_METRICS", "openfast_campaign",
        "three_dof_campaign", "seed_campaigns",
        "three_dof_seed_campaigns", "load_rows", "seed_rows", "paired_seed_rows", "difference_rows",
        "torque_following_rows", "wind_rows", "PITCH_BANDS", "pitch_band_rows", "DRIVE_TRAIN_BAND",
        "RATE_LIMIT_FRACTION", "drive_train_rows", "T_BEFORE_PEAK", "overspeed_rows", "seed_overspeed_rows",
        "overspeed_summary_rows", "openfast_figures", "EVENT_CONTROLLERS", "OPENFAST_FAULT_START",
        "STEADY_WINDOW", "OSCILLATION_WINDOW", "RECOVERY_FRACTION", "event_controllers", "openfast_event_runs", "three_dof_event_runs",
        "event_rows", "openfast_event_rows", "openfast_event_figures",
    ),
    "whole_region": ("REGION_EVENT_CONTROLLERS", "REGION_ESTIMATED_CONTROLLERS", "REGION_GUST_SPEEDS", "event_label",
                     "cp_surface_figure", "gust_rows", "gust_runs", "ramp_figure", "ramp_runs",
                     "REGION_SETPOINT_SPEEDS", "setpoint_rows", "synthesis_figure", "FROZEN_STEP", "frozen_poles",
                     "frozen_poles_figure", "frozen_rows"),
    "frt_electrical": (
        "FRT_START", "FRT_DURATION", "VOLTAGE_PROFILES", "CHOPPERS", "electrical_frt_summary", "emulation_summary",
        "PROFILE_LABELS", "CHOPPER_LABELS", "CONTROLLERS",
        "frt_electrical_study", "frt_electrical_runs", "case_rows", "damping_by_controller", "damping_rows",
        "SENSITIVITY", "SENSITIVITY_DURATION", "frt_sensitivity_study", "sensitivity_by",
    ),
    "figures": (
        "FigureSpec", "FIGURES", "GROUPS", "check_groups", "files", "spec", "save", "mrc_diagram_model",
    ),
    "wtmrc.exceptions": ("UnknownGroupError",),
    "studies": (
        "DESIGN_CONTROLLERS", "design_study", "design_summary_rows", "torque_row_pu", "design_torque_rows",
        "regulator_input_map", "torsion_gain_range", "step_halving_difference",
        "design_certificate_rows", "drive_train_mode_rows", "frt_summary_rows", "design_tracking_spread",
        "controllability_rows", "coordinates_rows",
        "steady_drift", "COMPARISON_SEEDS", "COMPARISON_TURBULENT", "COMPARISON_FAULT_END",
        "COMPARISON_FRT_METRICS", "comparison_study", "comparison_monte_carlo", "comparison_frt_rows",
        "comparison_verdicts", "comparison_elastic_poles", "comparison_pole_rows", "IEA15MW_PARAMETERS",
        "iea15mw_parameter_rows", "iea15mw_rule_inputs", "iea15mw_controller_summaries",
        "iea15mw_controller_rows", "measured_estimate_diagnostics", "measured_diagnostic_rows",
        "iea15mw_study", "iea15mw_controller_runs", "iea15mw_summaries", "iea15mw_rows",
        "MEASURED_ESTIMATORS", "MEASURED_PI_NAMES", "MEASURED_NOISE_FACTORS", "measured_study",
        "measured_scenario_rows", "measured_estimator_rows", "measured_pi_rows", "measured_noise_sweep",
        "measured_noise_sources", "measured_estimate_lag", "measured_monte_carlo",
    ),
}

__all__, __getattr__, __dir__ = public_face(__name__, _EXPORTS)
