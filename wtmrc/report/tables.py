"""Tables for the book: rows of dicts rendered as Markdown.

The chapters show tables generated from the package's objects; this module
only formats them, so that a chapter cell stays one line: :func:`markdown_table`
renders any rows, and the presets below (one per table of the book that has
more than a couple of columns) fix each table's columns, headers and formats.
Headers are short so that a table fits the page; what a short header means is
said in the chapter's text. A value that does
not apply to a row (``None`` or NaN) is shown as :data:`NOT_APPLICABLE`, and a
table that has such a cell ends with one line that explains the mark.
"""

from __future__ import annotations

import math
from typing import Mapping, Sequence

from wtmrc.study.metrics import NOT_APPLICABLE
from wtmrc.study.runlog import METRIC_DISPLAY

__all__ = [
    "region_ts_error_table",
    "NOT_APPLICABLE",
    "is_missing",
    "markdown_table",
    "quantity_table",
    "table_one_table",
    "design_summary_table",
    "torque_row_table",
    "certificate_table",
    "tracking_spread_table",
    "controllers_table",
    "controllability_table",
    "drift_table",
    "coordinates_table",
    "model_following_table",
    "pi_schedule_table",
    "paired_metrics_table",
    "elastic_poles_table",
    "comparison_frt_table",
    "monte_carlo_table",
    "turbine_parameter_table",
    "pitch_comparison_table",
    "rule_inputs_table",
    "design_rules_table",
    "scenario_rows_table",
    "measured_scenario_table",
    "measured_estimator_table",
    "measured_diagnostic_table",
    "measured_pi_table",
    "noise_sweep_table",
    "rosco_settings_table",
    "rosco_steady_table",
    "rosco_wind_field_table",
    "ended_early_table",
    "openfast_regulation_table",
    "openfast_del_table",
    "openfast_difference_table",
    "torque_following_table",
    "pitch_band_table",
    "openfast_seed_table",
    "openfast_wind_table",
    "production_table",
    "table_edge_table",
    "drive_train_table",
    "openfast_gust_table",
    "openfast_frt_table",
    "openfast_frt_drive_train_table",
    "overspeed_table",
    "overspeed_summary_table",
    "schedule_agreement_table",
    "exported_check_table",
    "frt_mechanical_table",
    "frt_electrical_table",
    "frt_damping_table",
    "frt_sensitivity_table",
    "turbine_parameters_table",
    "steady_state_comparison_table",
    "formulation_table",
    "verification_table",
    "speed_increase_sweep_table",
    "speed_increase_controllers_table",
    "speed_increase_quantities_table",
    "drive_train_mode_table",
    "results_turbulent_table",
    "results_gust_table",
    "results_simultaneous_table",
    "results_frt_table",
    "torsion_damping_table",
    "SPEED_INCREASE_QUANTITIES",
    "PI_SCHEDULE_SPEEDS",
]


def is_missing(value) -> bool:
    """True for ``None``, a NaN float and :data:`NOT_APPLICABLE` (the values a table shows as the mark)."""
    if value is None:
        return True
    if isinstance(value, str):
        return value == NOT_APPLICABLE
    try:
        return isinstance(value, (float, int)) and math.isnan(value)
    except TypeError:  # pragma: no cover - exotic numeric types
        return False


def _cell(value, fmt: str | None) -> str:
    if is_missing(value):
        return NOT_APPLICABLE
    if isinstance(value, bool) or type(value).__name__ == "bool_":
        return "yes" if value else "no"
    if fmt == "math":
        return f"${value}$"
    if fmt is not None and not isinstance(value, str):
        text = format(value, fmt)
        # rounding noise such as -2.004e-13 (a difference of two equal numbers) is a zero
        if isinstance(value, float) and value != 0.0 and abs(value) < 1e-9 and "e" in text:
            text = format(0.0, fmt)
        return text
    return str(value)


def markdown_table(rows: Sequence[Mapping], columns: Mapping[str, str], formats: Mapping[str, str] | None = None,
                   *, missing: str = "not applicable", note: str | None = None):
    """Render ``rows`` as a Markdown table (an ``IPython.display.Markdown`` if IPython is there).

    Parameters
    ----------
    rows : sequence of mappings
        One mapping per row.
    columns : mapping
        Row key -> column header, in display order.
    formats : mapping, optional
        Row key -> format spec (``".3f"``, ``".4g"``) for numeric cells, or
        ``"math"`` to show the cell as inline LaTeX (``$...$``). Booleans show
        as yes/no; a formatted float below 1e-9 in magnitude that would print in
        exponent form (rounding noise) shows as zero.
    missing : str, optional
        What :data:`NOT_APPLICABLE` means in this table; written under the
        table when a cell is ``None`` or NaN.
    note : str, optional
        A line written under the table (what its short headers stand for).

    Returns
    -------
    IPython.display.Markdown or str
    """
    formats = dict(formats or {})
    missing_keys = [key for key in columns if rows and key not in rows[0]]
    if missing_keys:
        raise ValueError(f"columns {missing_keys} are not keys of the rows (keys: {sorted(rows[0])})")
    lines = ["| " + " | ".join(columns.values()) + " |", "|" + "---|" * len(columns)]
    any_missing = False
    for row in rows:
        cells = [_cell(row[key], formats.get(key)) for key in columns]
        any_missing = any_missing or NOT_APPLICABLE in cells
        lines.append("| " + " | ".join(cells) + " |")
    text = "\n".join(lines)
    if any_missing:
        text += f"\n\n{NOT_APPLICABLE}: {missing}."
    if note:
        text += f"\n\n{note}"
    try:
        from IPython.display import Markdown
    except ImportError:  # pragma: no cover - IPython is in the book's environment
        return text
    return Markdown(text)


def quantity_table(values: Mapping, quantities: Sequence[tuple], *, missing: str = "not applicable"):
    """One row per quantity of a result mapping: ``quantity | value | unit``.

    Parameters
    ----------
    values : mapping
        The result (for example a scenario summary).
    quantities : sequence of (key, label, unit, format)
        Which entries to show, in order; ``format`` as in :func:`markdown_table`.
    missing : str, optional
        As in :func:`markdown_table`.

    Returns
    -------
    IPython.display.Markdown or str
    """
    unknown = [q[0] for q in quantities if q[0] not in values]
    if unknown:
        raise ValueError(f"quantities {unknown} are not keys of the values (keys: {sorted(values)})")
    rows = [{"quantity": label, "value": _cell(values[key], fmt), "unit": unit}
            for key, label, unit, fmt in quantities]
    return markdown_table(rows, {"quantity": "quantity", "value": "value", "unit": "unit"}, missing=missing)


# ---------------------------------------------------------------------------------------------
# Presets: one per table of the book. Each takes the rows a package function returns.

def _fixed(places: int, *keys) -> dict:
    return {k: f".{places}f" for k in keys}


def table_one_table(rows: Sequence[Mapping]):
    """The paper's Table I (rows of :func:`wtmrc.design.table_one`): one column per design.

    Parameters
    ----------
    rows : sequence of mappings
        Keys ``parameter``, ``omega_r``, ``torque``, ``unit``.

    Returns
    -------
    IPython.display.Markdown or str
    """
    return markdown_table(rows, {"parameter": "", "omega_r": "K_bar_j,omega_r", "torque": "K_bar_j,T_g", "unit": "unit"},
                          {"omega_r": "g", "torque": "g"})


def design_summary_table(rows: Sequence[Mapping]):
    """Designs and their closed loops (rows of :func:`wtmrc.report.design_summary_rows` or of
    :func:`wtmrc.design.summary_rows`).

    The first column is the controller when the rows have one (several controllers), else the
    design's numbers of rules and active pairs are shown.

    Parameters
    ----------
    rows : sequence of mappings

    Returns
    -------
    IPython.display.Markdown or str
    """
    first = {"controller": "controller", "design": "design"} if rows and "controller" in rows[0] else \
        {"design": "design", "rules": "rules", "pairs": "pairs"}
    hinf = {"frozen_hinf": "max frozen H∞ (p.u.)"} if rows and "controller" in rows[0] else {}
    return markdown_table(rows, {**first, "gamma": "γ (p.u.)", **hinf, "re_min": "min Re", "re_max": "max Re",
                                 "damping_min": "min damping", "verified": "verified"},
                          {"gamma": "g", **_fixed(3, "frozen_hinf", "re_min", "re_max", "damping_min")})


_TORQUE_ROW = {"omega_r": "ω_r", "omega_g": "ω_g", "delta_theta": "Δθ", "T_g": "T_g", "rigid-body speed": "rigid-body speed"}


def torque_row_table(rows: Sequence[Mapping], wind_speed: float = 16.0):
    """The torque row of ``K_MT`` per controller (rows of :func:`wtmrc.report.design_torque_rows`).

    Parameters
    ----------
    rows : sequence of mappings
    wind_speed : float, optional
        The rule the rows are at (m/s), for the first header.

    Returns
    -------
    IPython.display.Markdown or str
    """
    return markdown_table(rows, {"controller": f"torque row of K_MT at {wind_speed:g} m/s (p.u./p.u.)", **_TORQUE_ROW},
                          _fixed(3, *_TORQUE_ROW))


def certificate_table(rows: Sequence[Mapping], *, pairs: int = 40):
    """What certifies each ``K_MT`` (rows of :func:`wtmrc.report.design_certificate_rows`).

    Parameters
    ----------
    rows : sequence of mappings
    pairs : int, optional
        Number of active pairs, for the first header.

    Returns
    -------
    IPython.display.Markdown or str
    """
    return markdown_table(rows, {"controller": "controller", "eigenvalues": f"all {pairs} pairs in the region",
                                 "tanaka_wang": "LMI, Tanaka-Wang", "per_pair": "LMI, per pair",
                                 "decay_pairs": "certified decay, per pair (1/s)",
                                 "decay_sym": "certified decay, Tanaka-Wang (1/s)"},
                          _fixed(3, "decay_pairs", "decay_sym"),
                          note="The two analysis LMIs ask for decay rate 0.1 and the cone; the certified decays "
                               "are the largest rates each proves (Tanaka-Wang: with the cone).")


def tracking_spread_table(rows: Sequence[Mapping], controller: str = "mrc-2dof"):
    """How far each closed-loop eigenvalue of ``K_MT`` moves over the pairs
    (rows of :func:`wtmrc.design.tracking_eigenvalue_spread`).

    Parameters
    ----------
    rows : sequence of mappings
        Keys ``eigenvalue`` (complex), ``spread``, ``min_real``, ``max_real``, ``reference``.
    controller : str, optional
        Named in the first header.

    Returns
    -------
    IPython.display.Markdown or str
    """
    shown = [{**r, "eigenvalue": f"{r['eigenvalue'].real:.3f}{r['eigenvalue'].imag:+.3f}j"} for r in rows]
    return markdown_table(shown, {"eigenvalue": f"mean eigenvalue ({controller})", "spread": "max deviation over the pairs",
                                  "min_real": "min Re", "max_real": "max Re", "reference": "reference pole"},
                          {"spread": ".2e", **_fixed(3, "min_real", "max_real")})


def controllers_table(controllers: Mapping, kind: str | None = "mrc"):
    """The registry of controllers: name and what it is.

    Parameters
    ----------
    controllers : mapping
        Name -> registry entry (:data:`wtmrc.study.CONTROLLERS`: each with ``kind`` and ``description``).
    kind : str or None
        Only the entries of this kind (``"mrc"``, ``"pi"``); ``None``: all of them.

    Returns
    -------
    IPython.display.Markdown or str
    """
    return markdown_table([{"name": k, "what": e.description} for k, e in controllers.items()
                           if kind is None or e.kind == kind],
                          {"name": "controller", "what": "what it is"})


def controllability_table(rows: Sequence[Mapping], names: Sequence[str]):
    """Controllability of augmented models (rows of :func:`wtmrc.report.controllability_rows`).

    Parameters
    ----------
    rows : sequence of mappings
    names : sequence of str
        One label per row (which model).

    Returns
    -------
    IPython.display.Markdown or str
    """
    return markdown_table([{"model": n, **r} for n, r in zip(names, rows, strict=True)],
                          {"model": "augmented model", "rules": "rules", "states": "states of the controllable part",
                           "inputs": "inputs", "controllable": "controllable at every rule"})


def drift_table(drift: Mapping[str, float], *, duration: float, wind_speed: float):
    """The largest drift from the steady state at constant wind (:func:`wtmrc.report.steady_drift`).

    Parameters
    ----------
    drift : mapping
        Quantity (with its unit) -> drift.
    duration, wind_speed : float
        Of the run (s, m/s), for the header.

    Returns
    -------
    IPython.display.Markdown or str
    """
    return markdown_table([{"quantity": k, "drift": v} for k, v in drift.items()],
                          {"quantity": f"largest drift over {duration:g} s at {wind_speed:g} m/s", "drift": "value"},
                          {"drift": ".1e"})


def coordinates_table(rows: Sequence[Mapping]):
    """Turbulent runs under the two control laws (rows of :func:`wtmrc.report.coordinates_rows`).

    Parameters
    ----------
    rows : sequence of mappings

    Returns
    -------
    IPython.display.Markdown or str
    """
    return markdown_table(rows, {"coordinates": "law", "wind_speed": "mean wind (m/s)",
                                 "torque_rms_error_settled": "T_g RMS error, settled (p.u.)",
                                 "speed_max": "max rotor speed (p.u.)", "speed_rms_error": "rotor speed RMS error (p.u.)"},
                          {"wind_speed": ".0f", **_fixed(3, "torque_rms_error_settled", "speed_max", "speed_rms_error")})


def _score(value) -> str:
    return f"{value[0]:.3f} .. {value[1]:.3f}" if isinstance(value, tuple) else f"{value:.4f}"


def model_following_table(scores: Mapping[str, Sequence[Mapping]]):
    """The model-following targets and each controller's values, a ✗ where one is missed.

    Parameters
    ----------
    scores : mapping
        Controller name -> rows of :func:`wtmrc.study.model_following_summary` (the same
        quantities in the same order for every controller); the first controller's rows give the
        scenarios, quantities and targets.

    Returns
    -------
    IPython.display.Markdown or str
    """
    names = list(scores)
    first = scores[names[0]]
    if any(len(scores[n]) != len(first) for n in names):
        raise ValueError("every controller needs the same rows")
    rows = [{"scenario": r["scenario"], "quantity": f"{r['quantity']} ({r['unit']})", "target": r["target"],
             **{n: _score(scores[n][k]["value"]) + ("" if scores[n][k]["met"] else " ✗") for n in names}}
            for k, r in enumerate(first)]
    return markdown_table(rows, {"scenario": "scenario", "quantity": "quantity", "target": "target",
                                 **{n: n for n in names}})


#: Wind speeds (m/s) of the PI's gain schedule shown in the comparison chapter.
PI_SCHEDULE_SPEEDS = (12.0, 13.0, 14.0, 16.0, 18.0, 20.0, 22.0, 25.0)


def pi_schedule_table(schedule, wind_speeds=PI_SCHEDULE_SPEEDS):
    """The PI's gain schedule at some wind speeds (:meth:`wtmrc.control.PIGainSchedule.table_rows`).

    Parameters
    ----------
    schedule : wtmrc.control.PIGainSchedule
    wind_speeds : sequence of float, optional

    Returns
    -------
    IPython.display.Markdown or str
    """
    return markdown_table(schedule.table_rows(list(wind_speeds)),
                          {"wind_speed": "v (m/s)", "pitch_deg": "pitch (deg)", "kp": "K_P (s)", "ki": "K_I (-)",
                           "A": "A (1/s)", "B_beta": "B_β (1/s²)", "pole": "closed-loop pole (1/s)"},
                          {"wind_speed": ".1f", "pitch_deg": ".2f", "kp": ".5f", "ki": ".5f", "A": ".4f", "B_beta": ".4f"})


def paired_metrics_table(rows: Sequence[Mapping], labels: Mapping[str, str] | None = None, *,
                         metric: str = "metric", missing: str = "not applicable"):
    """Metrics of one scenario under two controllers (rows of ``wtmrc.study.evaluation.compare_runs``).

    Parameters
    ----------
    rows : sequence of mappings
    labels : mapping, optional
        Controller key -> header; ``{"mrc": "MRC PDC", "pi": "PI baseline"}`` by default.
    metric : str, optional
        Header of the metric column (it may name the scenario).
    missing : str, optional
        As in :func:`markdown_table`.

    Returns
    -------
    IPython.display.Markdown or str
    """
    labels = dict(labels or {"mrc": "MRC PDC", "pi": "PI baseline"})
    return markdown_table(rows, {"metric": metric, "unit": "unit", **labels}, {k: ".4g" for k in labels},
                          missing=missing)


def elastic_poles_table(rows: Sequence[Mapping]):
    """Ranges over the full-load rules of the frozen closed loops (rows of :func:`wtmrc.report.comparison_pole_rows`).

    Damping ratios in ``%`` are shown in per cent with two decimals, ``rad/s`` with four, others with two;
    a range whose ends are equal is shown once.

    Parameters
    ----------
    rows : sequence of mappings
        Keys ``quantity``, ``low``, ``high``, ``unit``.

    Returns
    -------
    IPython.display.Markdown or str
    """
    def shown(r):
        scale, fmt = {"%": (100.0, ".2f"), "rad/s": (1.0, ".4f")}.get(r["unit"], (1.0, ".2f"))
        lo, hi = format(scale * r["low"], fmt), format(scale * r["high"], fmt)
        return lo if lo == hi else f"{lo} to {hi}"
    return markdown_table([{**r, "range": shown(r)} for r in rows],
                          {"quantity": "frozen closed loop, full-load rules", "range": "value", "unit": "unit"})


def comparison_frt_table(rows: Sequence[Mapping]):
    """The FRT metrics of both treatments (rows of :func:`wtmrc.report.comparison_frt_rows`).

    Parameters
    ----------
    rows : sequence of mappings

    Returns
    -------
    IPython.display.Markdown or str
    """
    cols = {"mrc": "MRC, removed", "pi": "PI, removed", "mrc_emulated": "MRC, emulated", "pi_emulated": "PI, emulated"}
    return markdown_table(rows, {"metric": "metric", "unit": "unit", **cols}, {k: ".4g" for k in cols},
                          note="removed: the grid removes the torque for 150 ms; emulated: the paper's emulation "
                               "through the reference channel, torque-demand limits lifted.")


def monte_carlo_table(rows: Sequence[Mapping], a: str, b: str, *, missing: str = "not applicable"):
    """A paired campaign's comparison (rows of :meth:`wtmrc.study.MonteCarloResult.comparison`).

    Metric and unit share one column so that the three intervals fit the page.

    Parameters
    ----------
    rows : sequence of mappings
    a, b : str
        Headers of the two controllers (the comparison's ``a`` and ``b``).
    missing : str, optional
        As in :func:`markdown_table`.

    Returns
    -------
    IPython.display.Markdown or str
    """
    shown = [{**r, "metric": f"{r['metric']} ({r['unit']})" if r["unit"] else r["metric"]} for r in rows]
    return markdown_table(shown, {"metric": "metric", "wind_speed": "v (m/s)", "a": a, "b": b,
                                  "difference": f"{a} − {b}", "better": "better"},
                          {"wind_speed": ".0f"}, missing=missing,
                          note="Each cell: mean [95 % confidence interval]; better: the controller with the lower "
                               "mean where the interval of the paired difference excludes 0, - where it does not.")


def turbine_parameter_table(rows: Sequence[Mapping], reference: str = "NREL 5 MW", turbine: str = "IEA 15 MW"):
    """Two turbines' parameters and the second's sources (rows of :func:`wtmrc.report.iea15mw_parameter_rows`).

    Parameters
    ----------
    rows : sequence of mappings
    reference, turbine : str, optional
        Headers of the two turbines.

    Returns
    -------
    IPython.display.Markdown or str
    """
    return markdown_table(rows, {"parameter": "parameter (SI)", "reference": reference, "turbine": turbine,
                                 "source": f"source ({turbine})"}, {"reference": ".5g", "turbine": ".5g"})


def pitch_comparison_table(rows: Sequence[Mapping]):
    """Steady-state pitch from the table against a reference (rows of :func:`wtmrc.plant.pitch_comparison`).

    Parameters
    ----------
    rows : sequence of mappings

    Returns
    -------
    IPython.display.Markdown or str
    """
    return markdown_table(rows, {"wind_speed": "v (m/s)", "pitch_deg": "pitch, table (deg)",
                                 "pitch_reference_deg": "pitch, OpenFAST (deg)", "pitch_difference_deg": "difference (deg)"},
                          {"pitch_deg": ".2f", "pitch_reference_deg": ".2f", "pitch_difference_deg": "+.2f"})


def rule_inputs_table(rows: Sequence[Mapping]):
    """What the design rules start from, per turbine (rows of :func:`wtmrc.report.iea15mw_rule_inputs`).

    Parameters
    ----------
    rows : sequence of mappings

    Returns
    -------
    IPython.display.Markdown or str
    """
    return markdown_table(rows, {"turbine": "turbine", "omega_pc": "omega_pc (rad/s)", "tau_T_g_act": "tau_T_g,act (s)",
                                 "drive_train_mode": "drive-train mode (1/s)", "f_dt": "f (Hz)", "zeta_dt": "damping",
                                 "reach": "reach, abs(lambda) tau_act"},
                          {"drive_train_mode": ".4g", "f_dt": ".2f", "zeta_dt": ".4f", "reach": ".1f"})


def design_rules_table(rows: Sequence[Mapping]):
    """Table I from the rules for two turbines (rows of :func:`wtmrc.design.rules_table`).

    Parameters
    ----------
    rows : sequence of mappings

    Returns
    -------
    IPython.display.Markdown or str
    """
    cols = {"nrel5mw omega_r": "NREL K_omega_r", "nrel5mw torque": "NREL K_T_g", "iea15mw omega_r": "IEA K_omega_r",
            "iea15mw torque": "IEA K_T_g"}
    return markdown_table(rows, {"parameter": "", "unit": "unit", **cols}, {k: "g" for k in cols})


def scenario_rows_table(rows: Sequence[Mapping], columns: Mapping[str, str] | None = None, fmt: str = ".3f"):
    """Scenario numbers per controller (rows of :func:`wtmrc.report.iea15mw_rows` or
    :func:`wtmrc.report.iea15mw_controller_rows`).

    Parameters
    ----------
    rows : sequence of mappings
    columns : mapping, optional
        Controller key -> header; ``{"mrc": "MRC", "pi": "PI"}`` by default.
    fmt : str, optional
        Format of every number.

    Returns
    -------
    IPython.display.Markdown or str
    """
    columns = dict(columns or {"mrc": "MRC", "pi": "PI"})
    return markdown_table(rows, {"what": "", **columns}, {k: fmt for k in columns})


def measured_scenario_table(rows: Sequence[Mapping]):
    """The book's controller on ideal and on estimated measurements (rows of :func:`wtmrc.report.measured_scenario_rows`).

    Parameters
    ----------
    rows : sequence of mappings

    Returns
    -------
    IPython.display.Markdown or str
    """
    return markdown_table(rows, {"what": "quantity", "ideal": "ideal measurements", "estimated": "estimated"},
                          {"ideal": ".4f", "estimated": ".4f"})


def measured_estimator_table(rows: Sequence[Mapping]):
    """RMS error of each wind estimator on both winds (rows of :func:`wtmrc.report.measured_estimator_rows`).

    Parameters
    ----------
    rows : sequence of mappings

    Returns
    -------
    IPython.display.Markdown or str
    """
    return markdown_table(rows, {"estimator": "wind estimator", "point": "hub-height point wind (m/s)",
                                 "rotor-effective": "rotor-effective wind (m/s)"},
                          {"point": ".3f", "rotor-effective": ".3f"})


def measured_diagnostic_table(rows: Sequence[Mapping]):
    """What limits the wind estimate (rows of :func:`wtmrc.report.measured_diagnostic_rows`).

    Parameters
    ----------
    rows : sequence of mappings

    Returns
    -------
    IPython.display.Markdown or str
    """
    return markdown_table(rows, {"quantity": "quantity", "value": "value", "unit": "unit"}, {"value": ".3f"})


def measured_pi_table(rows: Sequence[Mapping]):
    """The book's controller and the PI baselines on both measurements (rows of :func:`wtmrc.report.measured_pi_rows`).

    Parameters
    ----------
    rows : sequence of mappings

    Returns
    -------
    IPython.display.Markdown or str
    """
    return markdown_table(rows, {"controller": "controller", "measurements": "measurements",
                                 "speed_rms": "rotor-speed RMS error (p.u.)", "speed_max": "max rotor speed (p.u.)",
                                 "pitch_travel": "pitch travel (deg)"},
                          {"speed_rms": ".4f", "speed_max": ".3f", "pitch_travel": ".1f"})


def noise_sweep_table(rows: Sequence[Mapping]):
    """The sensor-noise sweep (rows of :func:`wtmrc.report.measured_noise_sweep`).

    Parameters
    ----------
    rows : sequence of mappings

    Returns
    -------
    IPython.display.Markdown or str
    """
    return markdown_table(rows, {"wind_field": "rotor's wind", "factor": "noise factor",
                                 "wind_rms": "wind estimate, RMS (m/s)", "torque_rms_error_settled": "torque, RMS (p.u.)",
                                 "speed_rms": "rotor speed, RMS (p.u.)", "message": "run"},
                          {"factor": "g", "wind_rms": ".3f", "torque_rms_error_settled": ".4f", "speed_rms": ".4f"},
                          missing="the run ended when the estimator lost track",
                          note="RMS errors: of the wind estimate against the wind the plant got, of the torque "
                               "against the reference model (settled), of the rotor speed against rated.")


def rosco_settings_table(rows: Sequence[Mapping]):
    """A ``DISCON.IN``'s switches (:func:`wtmrc.report.rosco_comparison.rosco_settings_rows`)."""
    return markdown_table(rows, {"name": "entry", "value": "value", "meaning": "what the file says it means"})


def rosco_steady_table(rows: Sequence[Mapping]):
    """ROSCO in constant wind against the operating points (:func:`~wtmrc.report.rosco_comparison.rosco_steady_rows`)."""
    return markdown_table(rows, {"wind_speed": "v (m/s)", "generator_speed_rpm": "ω_g (rpm)",
                                 "generator_torque_knm": "T_g (kN m)", "power_mw": "P_el (MW)",
                                 "pitch_deg": "β ROSCO (deg)", "pitch_op_deg": "β steady state (deg)",
                                 "pitch_error_deg": "difference (deg)"},
                          {"wind_speed": ".0f", "generator_speed_rpm": ".2f", "generator_torque_knm": ".3f",
                           "power_mw": ".4f", "pitch_deg": ".4f", "pitch_op_deg": ".4f", "pitch_error_deg": ".1e"})


def ended_early_table(rows: Sequence[Mapping], label: str, heading: str, *, wind_format: str = ".0f"):
    """Runs that end early and why (:meth:`wtmrc.study.MonteCarloResult.ended_early_rows`), the rows told apart
    by their ``label`` key (shown as ``heading``)."""
    shown = [{**r, "seeds": ", ".join(str(s) for s in r["seeds_ended"]) or "none"} for r in rows]
    return markdown_table(shown, {label: heading, "wind_speed": "v (m/s)", "runs": "runs",
                                  "ended_early": "ended early", "left_table": "left the table",
                                  "overspeed": "rotor speed > 1.3 p.u.", "other": "other", "seeds": "seeds"},
                          {"wind_speed": wind_format})


def rosco_wind_field_table(rows: Sequence[Mapping]):
    """ROSCO's runs that end early, by wind field (:func:`~wtmrc.report.rosco_comparison.rosco_wind_field_rows`)."""
    return ended_early_table(rows, "wind_field", "wind field")


def schedule_agreement_table(rows: Sequence[Mapping]):
    """Gain schedules against a shipped one (:func:`~wtmrc.report.rosco_comparison.rosco_schedule_rows`)."""
    shown = [{**r, "kp": 100 * r["kp_max_rel"], "ki": 100 * r["ki_max_rel"]} for r in rows]
    return markdown_table(shown, {"schedule": "schedule", "kp": "largest K_P difference (%)",
                                  "ki": "largest K_I difference (%)", "pitch_max_abs": "largest pitch difference (rad)"},
                          {"kp": ".2f", "ki": ".2f", "pitch_max_abs": ".4f"},
                          missing="the two schedules are tabulated on different pitch angles (interpolated on the "
                                  "shipped ones)")


def exported_check_table(check: Mapping):
    """The exported library against its Python controller (:func:`~wtmrc.report.rosco_comparison.exported_library_check`)."""
    rows = [{"metric": METRIC_DISPLAY.get(m, (m,))[0], "difference": d}
            for m, d in check["max_relative_difference"].items()]
    return markdown_table(rows, {"metric": "metric", "difference": "largest relative difference over the runs"},
                          {"difference": ".1e"}, missing="no run defines it (the torque never settles within 2 %)")


def frt_mechanical_table(rows: Sequence[Mapping]):
    """The drive train's side of the fault cases (:func:`wtmrc.report.frt_electrical.case_rows`)."""
    return markdown_table(rows, {"case": "case", "torque_min": "lowest T_g (p.u.)", "torque_fall_ms": "T_g to 0.1 p.u. (ms)",
                                 "first_peak_pu": "first torsion peak (p.u.)", "damping_ratio": "damping ratio",
                                 "speed_max": "max ω_r (p.u.)", "pitch_max_deg": "max β (deg)"},
                          {"torque_min": ".3f", "torque_fall_ms": ".0f", "first_peak_pu": ".3f", "damping_ratio": ".3f",
                           "speed_max": ".3f", "pitch_max_deg": ".2f"},
                          missing="the torque does not fall to 0.1 p.u., or there is no oscillation to measure",
                          note="First torsion peak: the generator's acceleration torque n_G⁻¹ T_shaft − T_g after the "
                               "voltage's return (the fault's end for the emulation), per rated torque.")


def frt_electrical_table(rows: Sequence[Mapping]):
    """The converter's side of the fault cases (:func:`wtmrc.report.frt_electrical.case_rows`, electrical rows)."""
    shown = [r for r in rows if r["grid"] != "emulation"]
    return markdown_table(shown, {"case": "case", "v_dc_min": "min V_dc (V)", "v_dc_max": "max V_dc (V)",
                                  "v_dc_within": "within limits", "chopper_energy_mj": "chopper energy (MJ)",
                                  "iq_max": "max reactive current (p.u.)", "power_recovery": "power back to 90 % (s)"},
                          {"v_dc_min": ".0f", "v_dc_max": ".0f", "chopper_energy_mj": ".2f", "iq_max": ".3f",
                           "power_recovery": ".2f"},
                          note="Power back to 90 %: from the voltage's return above 0.9 p.u. to the grid power's "
                               "return above 90 % of its pre-fault value.")


def frt_damping_table(rows: Sequence[Mapping]):
    """Damping ratios of the torsion after the fault (:func:`wtmrc.report.frt_electrical.damping_rows`)."""
    return markdown_table(rows, {"controller": "controller", "wind": "v (m/s)", "zero": "0 p.u. dip",
                                 "grid-code": "grid-code profile"},
                          {"wind": ".0f", "zero": ".3f", "grid-code": ".3f"})


def openfast_regulation_table(rows: Sequence[Mapping]):
    """Speed, pitch and power of each run (:func:`~wtmrc.report.openfast_comparison.load_rows`' rows given)."""
    return markdown_table(rows, {"controller": "controller", "wind_speed": "v (m/s)", "plant": "plant",
                                 "max_overspeed_pct": "max overspeed (%)", "rms_speed_error_pct": "RMS ω_r error (%)",
                                 "pitch_travel_deg": "pitch travel (deg)", "power_std_pu": "power std (p.u.)"},
                          {"wind_speed": ".0f", "max_overspeed_pct": ".1f", "rms_speed_error_pct": ".2f",
                           "pitch_travel_deg": ".0f", "power_std_pu": ".3f"})


def openfast_del_table(rows: Sequence[Mapping]):
    """The damage-equivalent loads of each run (:func:`~wtmrc.report.openfast_comparison.load_rows`' rows given)."""
    return markdown_table(rows, {"controller": "controller", "wind_speed": "v (m/s)", "plant": "plant",
                                 "del_tower_base_fa_mnm": "tower-base fore-aft, m = 4 (MN m)",
                                 "del_blade_root_flap_mnm": "blade-root flap, m = 10 (MN m)",
                                 "del_shaft_mnm": "low-speed shaft, m = 4 (MN m)"},
                          {"wind_speed": ".0f", "del_tower_base_fa_mnm": ".1f", "del_blade_root_flap_mnm": ".2f",
                           "del_shaft_mnm": ".2f"},
                          missing="the 3-DOF plant has no tower and no flexible blades")


def openfast_difference_table(rows: Sequence[Mapping]):
    """RMS differences between the plants (:func:`~wtmrc.report.openfast_comparison.difference_rows`)."""
    return markdown_table(rows, {"controller": "controller", "wind_speed": "v (m/s)",
                                 "rotor_speed_pct": "rotor speed (% of rated)", "pitch_deg": "pitch (deg)",
                                 "generator_torque_pu": "generator torque (p.u.)"},
                          {"wind_speed": ".0f", "rotor_speed_pct": ".2f", "pitch_deg": ".2f",
                           "generator_torque_pu": ".3f"})


def pitch_band_table(rows: Sequence[Mapping], bands=((0.0, 0.1), (0.1, 0.25), (0.25, 0.45), (0.45, 3.0))):
    """The pitch's variance by frequency band, one row per run and plant
    (:func:`~wtmrc.report.openfast_comparison.pitch_band_rows`)."""
    shown = []
    for r in rows:
        for plant, label in (("openfast", "OpenFAST"), ("three_dof", "3-DOF")):
            shown.append({"controller": r["controller"], "wind_speed": r["wind_speed"], "plant": label,
                          **{f"b{k}": r[f"{plant}_{lo:g}_{hi:g}"] for k, (lo, hi) in enumerate(bands)}})
    columns = {"controller": "controller", "wind_speed": "v (m/s)", "plant": "plant"}
    columns.update({f"b{k}": f"{lo:g}-{hi:g} Hz (deg²)" for k, (lo, hi) in enumerate(bands)})
    return markdown_table(shown, columns, {"wind_speed": ".0f", **{f"b{k}": ".2f" for k in range(len(bands))}})


def torque_following_table(rows: Sequence[Mapping]):
    """The MRC's torque against its reference model (:func:`~wtmrc.report.openfast_comparison.torque_following_rows`)."""
    return markdown_table(rows, {"wind_speed": "v (m/s)", "openfast_rms_pu": "RMS, OpenFAST (p.u.)",
                                 "three_dof_rms_pu": "RMS, 3-DOF (p.u.)", "derated_pct": "derating (% of time)",
                                 "openfast_rms_full_load_pu": "RMS, OpenFAST, not derating (p.u.)",
                                 "openfast_max_overspeed_pct": "max overspeed, OpenFAST (%)",
                                 "three_dof_max_overspeed_pct": "max overspeed, 3-DOF (%)"},
                          {"wind_speed": ".0f", "openfast_rms_pu": ".4f", "three_dof_rms_pu": ".4f",
                           "derated_pct": ".0f", "openfast_rms_full_load_pu": ".4f",
                           "openfast_max_overspeed_pct": ".1f", "three_dof_max_overspeed_pct": ".1f"},
                          missing="never out of the derating")


#: Labels of :data:`wtmrc.report.openfast_comparison.SEED_METRICS` (display label, format).
_SEED_METRIC_LABELS = {"max_overspeed_pct": ("max overspeed (%)", ".1f"),
                       "rms_speed_error_pct": ("RMS ω_r error (%)", ".2f"),
                       "pitch_travel_deg": ("pitch travel (deg)", ".0f"),
                       "power_std_pu": ("power std (p.u.)", ".3f"),
                       "del_tower_base_fa_mnm": ("tower-base fore-aft DEL (MN m)", ".1f"),
                       "del_blade_root_flap_mnm": ("blade-root flap DEL (MN m)", ".2f"),
                       "del_shaft_mnm": ("shaft DEL (MN m)", ".2f")}


def openfast_seed_table(rows: Sequence[Mapping], a: str = "mrc-2dof", b: str = "ROSCO"):
    """``a`` against ``b`` over the seeds (:func:`~wtmrc.report.openfast_comparison.paired_seed_rows`):
    the means, their ratio and the paired difference with its 95 % interval."""
    shown = []
    for r in rows:
        label, fmt = _SEED_METRIC_LABELS[r["metric"]]
        shown.append({"metric": label, "wind_speed": r["wind_speed"], "n": r["n"], "a": format(r["mean_a"], fmt),
                      "b": format(r["mean_b"], fmt), "ratio": r["ratio"],
                      "difference": f"{r['diff_mean']:{fmt}} [{r['diff_low']:{fmt}}, {r['diff_high']:{fmt}}]",
                      "better": {"mrc-2dof": a, "rosco": b}.get(r["better"], r["better"])})
    return markdown_table(shown, {"metric": "metric", "wind_speed": "v (m/s)", "n": "seeds", "a": a, "b": b,
                                  "ratio": f"{a} / {b}", "difference": "difference [95 % interval]",
                                  "better": "lower"},
                          {"wind_speed": ".0f", "ratio": ".2f"},
                          note="lower: the controller whose value is lower with 95 % confidence (paired "
                               "t-interval over the seeds), - where the interval holds 0")


def openfast_wind_table(rows: Sequence[Mapping]):
    """OpenFAST's rotor-averaged wind by wind field (:func:`~wtmrc.report.openfast_comparison.wind_rows`)."""
    return markdown_table(rows, {"wind": "wind", "wind_speed": "v (m/s)",
                                 "rotor_wind_std": "std of the rotor-averaged relative wind (m/s)"},
                          {"wind_speed": ".0f", "rotor_wind_std": ".2f"})


def frt_sensitivity_table(rows: Sequence[Mapping]):
    """The fault with one converter value changed at a time (:func:`wtmrc.report.frt_electrical.frt_sensitivity_study`)."""
    shown = [{**r, "value": "(default)" if r["value"] is None else f"{r['value']:g}",
              "parameter": "all at default" if r["parameter"] == "default" else r["parameter"]} for r in rows]
    return markdown_table(shown, {"chopper": "chopper", "parameter": "changed", "value": "to", "v_dc_max": "max V_dc (V)",
                                  "torque_fall_ms": "T_g to 0.1 p.u. (ms)", "first_peak_pu": "first torsion peak (p.u.)",
                                  "speed_max": "max ω_r (p.u.)", "power_recovery": "power back to 90 % (s)",
                                  "damping_ratio": "damping ratio"},
                          {"v_dc_max": ".0f", "torque_fall_ms": ".0f", "first_peak_pu": ".3f", "speed_max": ".4f",
                           "power_recovery": ".2f", "damping_ratio": ".3f"},
                          missing="the torque does not fall to 0.1 p.u., or there is no oscillation to measure",
                          note="Defaults: C_dc 0.1 F, tau_gen 10 ms, I_max 1.1 p.u., K 2, rr_ip 10 p.u./s.")


def turbine_parameters_table(rows: Sequence[Mapping]):
    """The paper's turbine table (:func:`wtmrc.plant.turbine_table`)."""
    return markdown_table(rows, {"description": "Description", "symbol": "Symbol", "value": "Value", "unit": "Unit"},
                          {"value": ".8g", "symbol": "math"})


def steady_state_comparison_table(rows: Sequence[Mapping]):
    """The table's steady state against the NREL report's (:func:`wtmrc.plant.steady_state_comparison`)."""
    return markdown_table(rows, {"wind_speed": "v (m/s)", "pitch_report_deg": "pitch, report (deg)",
                                 "pitch_deg": "pitch, table (deg)", "pitch_difference_deg": "difference (deg)",
                                 "dP_dpitch_ratio": "dP/dbeta table / report"},
                          {"wind_speed": ".1f", "pitch_report_deg": ".2f", "pitch_deg": ".2f",
                           "pitch_difference_deg": "+.2f", "dP_dpitch_ratio": ".2f"})


def formulation_table(rows: Sequence[Mapping]):
    """Feasibility at the paper's gamma and the smallest gamma, per design and formulation
    (:func:`wtmrc.study.formulation_study`)."""
    return markdown_table(rows, {"design": "design", "formulation": "formulation", "gamma_paper": "paper's γ",
                                 "status": "status at the paper's γ", "culprit": "feasible without",
                                 "gamma_min": "smallest γ (p.u.)"}, {"gamma_min": ".3f"})


_F_LARGEST = "largest eigenvalue of F (F<0 required)"


def verification_table(rows: Sequence[Mapping]):
    """The numpy verification of a design, one row per kind of check (:meth:`wtmrc.design.Verification.table`)."""
    return markdown_table(rows, {"check": "check", "count": "count", _F_LARGEST: "largest eigenvalue of F",
                                 "margin": "margin", "passed": "passed"}, {_F_LARGEST: ".3e", "margin": ".3e"})


def speed_increase_sweep_table(rows: Sequence[Mapping]):
    """The speed-increase scenario over reference time constants and start speeds
    (:func:`wtmrc.study.speed_increase_sweep`)."""
    return markdown_table(rows, {"tau_omega_r": "τ_ωr (s)", "speed_from": "from (p.u.)", "diverged": "diverged",
                                 "speed_max": "max ω_r (p.u.)", "rotor_torque_max": "max T_r (p.u.)",
                                 "t_ridge": "crosses the ridge at (s)"},
                          {"tau_omega_r": ".0f", "speed_from": ".1f", "speed_max": ".3f", "rotor_torque_max": ".2f",
                           "t_ridge": ".1f"})


def speed_increase_controllers_table(summaries: Mapping[str, Mapping]):
    """The speed-increase scenario per controller: ``{name: wtmrc.study.speed_increase_summary(...)}``."""
    rows = [{"controller": n, **s} for n, s in summaries.items()]
    return markdown_table(rows, {"controller": "controller", "diverged": "diverged", "speed_max": "max ω_r (p.u.)",
                                 "speed_end": "ω_r at the end (p.u.)", "rotor_torque_max": "max T_r (p.u.)",
                                 "t_ridge": "crosses the ridge at (s)",
                                 "pitch_command_min_deg": "lowest pitch command (deg)"},
                          {"speed_max": ".3f", "speed_end": ".3f", "rotor_torque_max": ".2f", "t_ridge": ".1f",
                           "pitch_command_min_deg": ".0f"})


#: The quantities of the speed-increase run's summary the discussion shows, as :func:`quantity_table` takes them.
SPEED_INCREASE_QUANTITIES = (
    ("speed_start", "rotor speed at the start", "p.u.", ".3f"),
    ("speed_max", "highest rotor speed", "p.u.", ".3f"),
    ("t_speed_max", "... reached at", "s", ".2f"),
    ("speed_end", "rotor speed when the run stops", "p.u.", ".3f"),
    ("rotor_torque_max", "highest aerodynamic torque", "p.u.", ".2f"),
    ("t_ridge", "path crosses the $c_Q$ ridge at", "s", ".2f"),
    ("t_fine_pitch", "pitch reaches 0 deg at", "s", ".2f"),
    ("pitch_command_min_deg", "lowest pitch command", "deg", ".0f"),
)


def speed_increase_quantities_table(summary: Mapping):
    """The speed-increase run's numbers (:func:`wtmrc.study.speed_increase_summary`), one row each."""
    return quantity_table(summary, SPEED_INCREASE_QUANTITIES)


def drive_train_mode_table(rows: Sequence[Mapping]):
    """The torque design's drive-train mode open and closed loop (:func:`wtmrc.report.studies.drive_train_mode_rows`)."""
    return markdown_table(rows, {"loop": "loop", "re_min": "Re min (1/s)", "re_max": "Re max (1/s)",
                                 "im_min": "Im min (rad/s)", "im_max": "Im max (rad/s)", "zeta_min": "ζ min",
                                 "zeta_max": "ζ max", "fastest": "fastest pole, Re (1/s)"},
                          {"re_min": ".3f", "re_max": ".3f", "im_min": ".2f", "im_max": ".2f", "zeta_min": ".4f",
                           "zeta_max": ".4f", "fastest": ".3f"},
                          note="Over the rules, the upper pole of the drive-train mode; fastest pole: the actuator's "
                               "open loop, every closed-loop eigenvalue of the active pairs closed loop.")


def _by_controller(summaries: Mapping) -> list[dict]:
    """``{controller: row or rows}`` as one list of rows, each with its ``controller``."""
    rows = []
    for name, value in summaries.items():
        for row in ([value] if isinstance(value, Mapping) else value):
            rows.append({"controller": name, **row})
    return rows


def results_turbulent_table(rows: Sequence[Mapping]):
    """The turbulent scenario per controller and wind speed: ``{name: wtmrc.study.turbulent_summary(...)}``."""
    return markdown_table(_by_controller(rows), {"controller": "controller", "wind_speed": "mean wind (m/s)",
                                                 "torque_rms_error": "T_g RMS error (p.u.)",
                                                 "torque_rms_error_settled": "... without 3 s after steps",
                                                 "torque_max_error": "T_g max error (p.u.)",
                                                 "speed_rms_error": "ω_r RMS error (p.u.)",
                                                 "speed_min": "min ω_r (p.u.)", "speed_max": "max ω_r (p.u.)",
                                                 "fine_pitch_share": "time at 0 deg",
                                                 "power_from_speed": "power variance from speed"},
                                                {"wind_speed": ".0f", "torque_rms_error": ".3f",
                                                 "torque_rms_error_settled": ".4f", "torque_max_error": ".2f",
                                                 "speed_rms_error": ".3f", "speed_min": ".3f",
                                                 "speed_max": ".3f", "fine_pitch_share": ".0%",
                                                 "power_from_speed": ".0%"})


def results_gust_table(rows: Sequence[Mapping]):
    """The gust scenario per controller and wind speed: ``{name: wtmrc.study.gust_summary(...)}``."""
    return markdown_table(_by_controller(rows), {"controller": "controller", "wind_speed": "v_g (m/s)",
                                                 "wind_min": "min wind (m/s)", "wind_max": "max wind (m/s)",
                                                 "pitch_min_deg": "min pitch (deg)",
                                                 "t_fine_pitch": "pitch at 0 deg from (s)",
                                                 "speed_min": "min ω_r (p.u.)", "speed_max": "max ω_r (p.u.)",
                                                 "torque_min": "min T_g (p.u.)", "torque_max": "max T_g (p.u.)"},
                                                {"wind_speed": ".0f", "wind_min": ".2f", "wind_max": ".2f",
                                                 "pitch_min_deg": ".2f", "t_fine_pitch": ".2f",
                                                 "speed_min": ".3f", "speed_max": ".3f", "torque_min": ".3f",
                                                 "torque_max": ".3f"})


def results_simultaneous_table(rows: Sequence[Mapping]):
    """The simultaneous reference change per controller: ``{name: wtmrc.study.simultaneous_summary(...)}``."""
    return markdown_table(_by_controller(rows), {"controller": "controller", "power_drop": "power drop (p.u.)",
                                                 "t90_torque": "torque t90 (s)",
                                                 "t90_speed": "generator-speed t90 (s)",
                                                 "t90_power": "power t90 (s)", "torque_min": "min T_g (p.u.)",
                                                 "pitch_change_deg": "pitch change (deg)"},
                                                {"power_drop": ".3f", "t90_torque": ".2f", "t90_speed": ".1f",
                                                 "t90_power": ".1f", "torque_min": ".3f",
                                                 "pitch_change_deg": ".2f"})


def results_frt_table(rows: Sequence[Mapping]):
    """The fault ride through per controller and fault treatment (:func:`wtmrc.report.studies.frt_summary_rows`)."""
    return markdown_table(rows, {"controller": "controller", "mode": "fault treatment",
                                                 "reference_model_at_fault_end": "y_r at 150 ms (p.u.)",
                                                 "torque_at_fault_end": "T_g at 150 ms (p.u.)",
                                                 "torque_min": "min T_g (p.u.)",
                                                 "demand_min": "min T_g,d (p.u.)",
                                                 "speed_max": "max ω_r (p.u.)",
                                                 "frequency_hz": "torsion mode (Hz)",
                                                 "damping_ratio": "damping after the fault"},
                                                {"reference_model_at_fault_end": ".3f",
                                                 "torque_at_fault_end": ".3f", "torque_min": ".3f",
                                                 "demand_min": ".2f", "speed_max": ".4f", "frequency_hz": ".2f",
                                                 "damping_ratio": ".3f"})


def torsion_damping_table(rows: Sequence[Mapping]):
    """The torsion mode after the fault, one row per case (``case``, ``frequency_hz``, ``damping_ratio``)."""
    return markdown_table(rows, {"case": "", "frequency_hz": "torsion mode (Hz)",
                                 "damping_ratio": "damping ratio"},
                                {"frequency_hz": ".2f", "damping_ratio": ".3f"})


def region_ts_error_table(rows: Sequence[Mapping]):
    """The TS model's error over the whole region (:func:`wtmrc.plant.region_ts.region_error_sweep`)."""
    return markdown_table(rows, {"spacing": "full-load rules in", "premise": "premise", "n_rules": "rules",
                                 "torque_error_pct": "torque residual (%)", "full_load_pct": "of it above rated (%)",
                                 "partial_load_pct": "below rated (%)", "pitch_gain_error_pct": "dT_r/dbeta error (%)",
                                 "perturbed_pct": "next to it (%)", "floor_pct": "linearisation floor (%)"},
                          {"torque_error_pct": ".2f", "full_load_pct": ".2f", "partial_load_pct": ".2f",
                           "pitch_gain_error_pct": ".1f", "perturbed_pct": ".1f", "floor_pct": ".1f"},
                          note="torque errors in % of rated aerodynamic torque, largest over the trajectory "
                               "(0.05 m/s grid); next to it: rotor speed +/-5 %, pitch +/-1 deg, wind +/-5 %")


def production_table(rows: Sequence[Mapping], a: str = "pi", b: str = "rosco"):
    """Mean electrical power of two controllers in the production scenario against the static curve
    (:func:`~wtmrc.report.production.production_rows`), kW."""
    shown = []
    for r in rows:
        row = {"wind_speed": r["wind_speed"], "static": r["static_power"] / 1e3}
        for c in (a, b):
            n, lost = r[f"{c}_n"], r[f"{c}_diverged"]
            row[c] = (f"{r[f'{c}_power'] / 1e3:.0f} [{r[f'{c}_low'] / 1e3:.0f}, {r[f'{c}_high'] / 1e3:.0f}]"
                      if n >= 2 else None)
            notes = [f"{lost} ended early"] * bool(lost) + [f"{r[f'{c}_not_run']} without wind"] * bool(r[f"{c}_not_run"])
            row[f"{c}_runs"] = f"{n}" + (f" ({', '.join(notes)})" if notes else "")
        row["difference"] = (f"{r['difference'] / 1e3:.1f} [{r['difference_low'] / 1e3:.1f}, "
                             f"{r['difference_high'] / 1e3:.1f}]" if r["difference_n"] >= 2 else None)
        shown.append(row)
    return markdown_table(shown, {"wind_speed": "v (m/s)", "static": "static curve (kW)", a: f"{a} (kW)",
                                  f"{a}_runs": f"{a} runs", b: f"{b} (kW)", f"{b}_runs": f"{b} runs",
                                  "difference": f"{a} - {b}, paired (kW)"},
                          {"wind_speed": ".1f", "static": ".0f"}, missing="fewer than two runs that finished",
                          note="runs: those that finished; the means over them, with 95 % t-intervals; without "
                               "wind: a seed whose series would reach 0 m/s (the generator refuses it)")


def table_edge_table(rows: Sequence[Mapping]):
    """Where the production runs end on each rotor-performance table (:func:`~wtmrc.report.production.table_edge_rows`)."""
    shown = [dict(r, diverged_seeds=", ".join(str(s) for s in r["diverged_seeds"]) or "none") for r in rows]
    return markdown_table(shown, {"turbine": "turbine", "controller": "controller", "wind_speed": "v (m/s)",
                                  "table_tsr_max": "table ends at TSR", "n": "runs", "diverged": "ended early",
                                  "diverged_seeds": "seeds ended", "tsr_max": "largest TSR reached"},
                          {"wind_speed": ".1f", "table_tsr_max": ".1f", "tsr_max": ".2f"},
                          note="largest TSR reached: over every run, up to the sample where a run left the table")


def envelope_family_table(rows: Sequence[Mapping]):
    """The two design families of the whole region (:func:`~wtmrc.design.envelope.family_rows`)."""
    return markdown_table(rows, {"family": "family", "n_rules": "rules", "v_from": "from (m/s)", "v_to": "to (m/s)",
                                 "inputs": "inputs", "outputs": "outputs", "gamma": "gamma (p.u.)",
                                 "certified": "certified alone", "slowest_pole": "slowest pole (1/s)"},
                          {"v_from": ".2f", "v_to": ".2f", "gamma": ".2f", "slowest_pole": ".3f"},
                          note="certified alone: that family's LMIs re-checked by the numpy verifier and every active "
                               "pair's eigenvalues in its D-region; no certificate covers the passage between them")


def derated_table(rows: Sequence[Mapping]):
    """Where the first full-load rule's gains are certified at derated points (:func:`~wtmrc.design.envelope.derated_rows`)."""
    return markdown_table(rows, {"fraction": "share of the available power", "certified_from": "certified from (m/s)",
                                 "v_to": "to (m/s)", "pitch_deg_min": "pitch min (deg)", "pitch_deg_max": "pitch max (deg)",
                                 "slowest_pole": "slowest frozen pole (1/s)"},
                          {"fraction": ".2f", "certified_from": ".2f", "v_to": ".2f", "pitch_deg_min": ".2f",
                           "pitch_deg_max": ".2f", "slowest_pole": ".3f"},
                          note="certified: one Lyapunov matrix for the closed loops of the derated points at that share, "
                               "from the wind speed given up to rated, in the full-load family's D-region; slowest frozen "
                               "pole: over every partial-load rule from cut-in")


def frozen_poles_table(rows: Sequence[Mapping]):
    """The frozen closed loops of the whole-region law at chosen wind speeds (:func:`wtmrc.report.whole_region.frozen_rows`)."""
    return markdown_table(rows, {"wind_speed": "v (m/s)", "slowest": "slowest mode without x_I_T (1/s)",
                                 "torque_integrator": "x_I_T's mode (1/s)", "torque_weight": "x_I_T's weight"},
                          {"wind_speed": ".2f", "slowest": ".3f", "torque_integrator": ".3g", "torque_weight": ".2f"},
                          note="real parts of the eigenvalues of the plant linearised at the strategy's steady state under "
                               "the law with the premise held at v; x_I_T: the torque's tracking-error integrator")


def ramp_table(rows: Sequence[Mapping]):
    """The wind ramp's band, torque jumps and pitch (rows of :func:`wtmrc.study.evaluation.ramp_summary`)."""
    return markdown_table(rows, {"controller": "controller", "speed_min": "speed min (rpm)",
                                 "speed_max": "speed max (rpm)", "torque_jump": "torque jump (p.u.)",
                                 "pitch_rate_max": "pitch rate max (deg/s)",
                                 "pitch_leaves_fine_at": "pitch leaves fine at (m/s)",
                                 "pitch_at_fine_below": "back at fine below (m/s)"},
                          {"speed_min": ".2f", "speed_max": ".2f", "torque_jump": ".4f", "pitch_rate_max": ".2f",
                           "pitch_leaves_fine_at": ".2f", "pitch_at_fine_below": ".2f"},
                          note="torque jump: the largest change of generator torque within 0.1 s; the pitch counts "
                               "as off fine above 0.1 deg")


def region_gust_table(rows: Sequence[Mapping]):
    """The extreme operating gusts over the region (rows of :func:`wtmrc.report.whole_region.gust_rows`)."""
    return markdown_table(rows, {"controller": "controller", "wind_speed": "v (m/s)", "wind_max": "gust peak (m/s)",
                                 "speed_max": "speed max (p.u.)", "speed_min": "speed min (p.u.)",
                                 "torque_max": "torque max (p.u.)", "diverged": "diverged"},
                          {"wind_speed": ".1f", "wind_max": ".1f", "speed_max": ".3f", "speed_min": ".3f",
                           "torque_max": ".3f"})


def setpoint_table(rows: Sequence[Mapping]):
    """How closely the power follows the setpoint (rows of :func:`wtmrc.study.evaluation.setpoint_summary`), % of rated."""
    shown = [{**r, "error": 100 * r["error"], "error_low": 100 * r["error_low"], "error_high": 100 * r["error_high"],
              "counted": 100 * r["counted"]} for r in rows]
    return markdown_table(shown, {"controller": "controller", "wind_speed": "v (m/s)", "error": "mean error (%)",
                                  "error_high": "at 1.0 (%)", "error_low": "at 0.6 (%)", "counted": "counted (%)"},
                          {"wind_speed": ".0f", "error": ".2f", "error_high": ".2f", "error_low": ".2f", "counted": ".0f"},
                          note="error: the mean distance of the power from the setpoint, in % of rated power, over the "
                               "samples 10 s or more after each step where the wind allows the setpoint; counted: their "
                               "share of the run")


def drive_train_table(rows: Sequence[Mapping]):
    """The drive-train mode on both plants and the pitch's answer to it
    (:func:`~wtmrc.report.openfast_comparison.drive_train_rows`)."""
    return markdown_table(rows, {"controller": "controller", "wind_speed": "v (m/s)",
                                 "openfast_hz": "mode, OpenFAST (Hz)", "three_dof_hz": "mode, 3-DOF (Hz)",
                                 "openfast_pitch_var": "pitch 1-3 Hz, OpenFAST (deg²)",
                                 "three_dof_pitch_var": "pitch 1-3 Hz, 3-DOF (deg²)",
                                 "openfast_rate_limited_pct": "at the rate limit, OpenFAST (%)",
                                 "three_dof_rate_limited_pct": "at the rate limit, 3-DOF (%)"},
                          {"wind_speed": ".0f", "openfast_hz": ".2f", "three_dof_hz": ".2f",
                           "openfast_pitch_var": ".3f", "three_dof_pitch_var": ".3f",
                           "openfast_rate_limited_pct": ".1f", "three_dof_rate_limited_pct": ".1f"},
                          note="mode: the largest peak of the generator speed's spectrum in 1-3 Hz (0.05 Hz bins); "
                               "at the rate limit: pitch moving at 90 % of its 8 deg/s limit or faster")


def openfast_gust_table(rows: Sequence[Mapping]):
    """The gust on both plants (:func:`~wtmrc.report.openfast_comparison.openfast_event_rows`' ``gust`` rows)."""
    shown = [r for r in rows if r["scenario"] == "gust"]
    return markdown_table(shown, {"controller": "controller", "wind_speed": "v (m/s)", "plant": "plant",
                                  "max_overspeed_pu": "max overspeed (p.u.)", "pitch_max_deg": "pitch peak (deg)",
                                  "pitch_min_deg": "lowest pitch (deg)"},
                          {"wind_speed": ".0f", "max_overspeed_pu": ".3f", "pitch_max_deg": ".1f", "pitch_min_deg": ".1f"})


def openfast_frt_table(rows: Sequence[Mapping]):
    """The fault ride throughs on both plants (:func:`~wtmrc.report.openfast_comparison.openfast_event_rows`'
    ``frt`` and ``frt-remove-torque`` rows)."""
    shown = [{**r, "case": f"{r['controller']}, {r['scenario']}"} for r in rows if r["scenario"] != "gust"]
    return markdown_table(shown, {"case": "controller, scenario", "wind_speed": "v (m/s)", "plant": "plant",
                                  "speed_rise_pu": "speed rise (p.u.)", "torque_at_fault_end_pu": "T_g at fault end (p.u.)",
                                  "recovery_s": "T_g back to 90 % (s)", "shaft_peak_pu": "shaft-torque swing (p.u.)"},
                          {"wind_speed": ".0f", "speed_rise_pu": ".3f", "torque_at_fault_end_pu": ".2f",
                           "recovery_s": ".2f", "shaft_peak_pu": ".2f"},
                          missing="not back within the run",
                          note="shaft-torque swing: the largest deviation from its value before the fault")


def openfast_frt_drive_train_table(rows: Sequence[Mapping]):
    """The drive train around the fault ride throughs (:func:`~wtmrc.report.openfast_comparison.openfast_event_rows`'
    ``frt`` and ``frt-remove-torque`` rows): the pitch before the fault, the oscillation after it."""
    shown = [{**r, "case": f"{r['controller']}, {r['scenario']}"} for r in rows if r["scenario"] != "gust"]
    return markdown_table(shown, {"case": "controller, scenario", "wind_speed": "v (m/s)", "plant": "plant",
                                  "pitch_std_before_deg": "pitch std before the fault (deg)",
                                  "oscillation_hz": "oscillation after it (Hz)", "oscillation_damping": "its damping ratio"},
                          {"wind_speed": ".0f", "pitch_std_before_deg": ".3f", "oscillation_hz": ".2f",
                           "oscillation_damping": ".3f"},
                          note="before the fault: the 10 s of constant wind before it; after it: the drive-train "
                               "oscillation of the generator's acceleration torque over the 4 s after the fault")


def overspeed_table(rows: Sequence[Mapping]):
    """Each run's largest rotor speed and the pitch rate before it (:func:`~wtmrc.report.openfast_comparison.overspeed_rows`)."""
    return markdown_table(rows, {"controller": "controller", "wind_speed": "v (m/s)", "plant": "plant",
                                 "speed_pu": "largest rotor speed (p.u.)", "t_peak": "at (s)",
                                 "torque_pu": "T_g then (p.u.)", "rate_limited_pct": "pitch at its rate limit before (%)"},
                          {"wind_speed": ".0f", "speed_pu": ".3f", "t_peak": ".1f", "torque_pu": ".2f",
                           "rate_limited_pct": ".0f"},
                          note="before: the 3 s before the largest rotor speed; at its rate limit: within 10 % of 8 deg/s")


def overspeed_summary_table(rows: Sequence[Mapping], above_pct: float = 10.0):
    """The runs' largest rotor speeds by plant (:func:`~wtmrc.report.openfast_comparison.overspeed_summary_rows`)."""
    shown = [{**r, "rate": f"{r['rate_median']:.0f} ({r['rate_min']:.0f} to {r['rate_max']:.0f})"} for r in rows]
    return markdown_table(shown, {"controller": "controller", "plant": "plant", "runs": "runs",
                                  "above": f"above {above_pct:g} % of rated", "largest_pu": "largest rotor speed (p.u.)",
                                  "rate": "pitch at its rate limit before the peak, % (median, range)"},
                          {"largest_pu": ".3f"},
                          note="before the peak: the 3 s before each run's largest rotor speed")
