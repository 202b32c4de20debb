"""The design: model-reference augmentation, PDC laws, LMI regions, scaling, solver limits, synthesis, verification, the designed controllers and their cache, the two design families of the whole operating region."""

from __future__ import annotations

from wtmrc._exports import public_face

#: Module -> the public names it gives this subpackage (and ``wtmrc``), in ``__all__``'s order.
_EXPORTS = {
    "mrc": (
        "AugmentedTS", "ReferenceModel", "RegulatorSolution", "error_system", "regulator_equations",
        "tracking_gains", "tracking_solution", "augment", "first_order_reference", "split_gain", "stack_gain",
    ),
    "pdc": ("PDCLaw", "law_command", "FLAT_HEADER"),
    "region": ("DRegion",),
    "scaling": ("Scaling",),
    "limits": (
        "DEFAULT_TIME_LIMIT", "LMI_SOLVERS", "SOLVER_SETTINGS", "SolveBudget", "SolveOutcome", "TIME_LIMIT",
        "TIME_OPTIONS", "check_lmi_solver",
    ),
    "verification": (
        "AnalysisResult", "EigenRow", "FixedGains", "LMIRow", "Verification", "analyse", "check_controllable",
        "hinf_norm", "verify",
    ),
    "synthesis": (
        "FAMILIES", "SynthesisOptions", "FORMULATIONS", "INPUT_BOUND_BACKOFF", "PDCGains", "minimal_gamma",
        "synthesize",
    ),
    "specs": (
        "DesignSpec", "OPERATING_REGIONS", "ROTOR_SPEED_SPEC", "TORQUE_SPEC", "TRACKING_ERROR_TORQUE_GAMMA", "design_specs", "table_one",
        "design_specs_for", "design_regions_for",
    ),
    "designs": (
        "CombinedDesign", "Design", "combine", "combined_feedback", "design", "rigid_body_decoupled",
        "torque_row_design", "design_problem", "per_unit_scaling", "rotor_speed_design", "smallest_gamma",
        "summary_rows", "torque_design", "tracking_eigenvalue_spread",
    ),
    "controller": ("COMBINED_STATE_NAMES", "MRCController", "RuleSchedule", "envelope_controller", "mrc_controller",
                   "paper_form"),
    "assembly": ("formulation_designs",),
    "envelope": (
        "ENVELOPE_RULES", "EnvelopeDesigns", "envelope_designs", "family_rows", "input_authority",
        "partial_load_rules", "partial_load_spec", "partial_load_design", "pitch_loop_spec", "pitch_loop_status",
    ),
    "design_rules": (
        "ROTOR_GAMMA", "TORQUE_GAMMA", "derive_design", "drive_train_mode", "rule_inputs", "rules_table",
    ),
    "cache": ("cache_dir", "enabled", "disabled", "ENV_DIR", "ENV_OFF"),
}

__all__, __getattr__, __dir__ = public_face(__name__, _EXPORTS)
