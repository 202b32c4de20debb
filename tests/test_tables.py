"""Tests of wtmrc.report."""

from types import SimpleNamespace

import pytest

import math

from wtmrc.report.tables import NOT_APPLICABLE, markdown_table, quantity_table


def test_markdown_table_formats_columns_in_order():
    out = markdown_table([{"a": 1.23456, "b": "x"}, {"a": 2.0, "b": None}], {"b": "B", "a": "A"}, {"a": ".2f"})
    text = getattr(out, "data", out)
    assert text.splitlines() == ["| B | A |", "|---|---|", "| x | 1.23 |", f"| {NOT_APPLICABLE} | 2.00 |", "",
                                 f"{NOT_APPLICABLE}: not applicable."]


def test_unknown_column_is_refused():
    with pytest.raises(ValueError, match=r"columns \['c'\] are not keys of the rows"):
        markdown_table([{"a": 1}], {"c": "C"})


def test_math_cells_are_inline_latex():
    out = markdown_table([{"s": "J_r"}], {"s": "Symbol"}, {"s": "math"})
    assert getattr(out, "data", out).splitlines()[-1] == "| $J_r$ |"


def test_nan_and_none_show_one_explained_mark():
    out = getattr(markdown_table([{"a": math.nan}, {"a": None}, {"a": 1.0}], {"a": "A"}, {"a": ".3g"},
                                 missing="never settles"), "data", None)
    lines = out.splitlines()
    assert lines[2:5] == [f"| {NOT_APPLICABLE} |", f"| {NOT_APPLICABLE} |", "| 1 |"]
    assert lines[-1] == f"{NOT_APPLICABLE}: never settles." and "nan" not in out


def test_rounding_noise_prints_as_zero_and_real_small_values_survive():
    out = getattr(markdown_table([{"a": -2.004e-13}, {"a": 3e-5}], {"a": "A"}, {"a": ".4g"}), "data")
    assert out.splitlines()[2:] == ["| 0 |", "| 3e-05 |"]


def test_quantity_table_rows_and_unknown_key():
    out = getattr(quantity_table({"x": 1.23456, "ok": True}, [("x", "speed", "p.u.", ".2f"), ("ok", "fine", "", None)]),
                  "data")
    assert out.splitlines()[2:] == ["| speed | 1.23 | p.u. |", "| fine | yes |  |"]
    with pytest.raises(ValueError, match=r"quantities \['y'\] are not keys"):
        quantity_table({"x": 1}, [("y", "Y", "", None)])


# --- presets: each table of the book, its header line and a formatted row ------------------------------------

from wtmrc.report import tables  # noqa: E402


def _lines(out):
    return getattr(out, "data", out).splitlines()


def test_presets_fix_headers_and_formats():
    cases = [
        (tables.table_one_table([{"parameter": "gamma", "omega_r": 3.0, "torque": 1.5, "unit": "p.u."}]),
         "|  | K_bar_j,omega_r | K_bar_j,T_g | unit |", "| gamma | 3 | 1.5 | p.u. |"),
        (tables.torque_row_table([{"controller": "a", "omega_r": 1, "omega_g": -1, "delta_theta": 0.5, "T_g": 0.25,
                                   "rigid-body speed": 0.0}]),
         "| torque row of K_MT at 16 m/s (p.u./p.u.) | ω_r | ω_g | Δθ | T_g | rigid-body speed |",
         "| a | 1.000 | -1.000 | 0.500 | 0.250 | 0.000 |"),
        (tables.coordinates_table([{"coordinates": "deviation", "wind_speed": 16.0, "torque_rms_error_settled": 0.01,
                                    "speed_max": 1.1, "speed_rms_error": 0.02}]),
         "| law | mean wind (m/s) | T_g RMS error, settled (p.u.) | max rotor speed (p.u.) | rotor speed RMS error (p.u.) |",
         "| deviation | 16 | 0.010 | 1.100 | 0.020 |"),
        (tables.drift_table({"pitch (deg)": 1.5e-8}, duration=30.0, wind_speed=16.0),
         "| largest drift over 30 s at 16 m/s | value |", "| pitch (deg) | 1.5e-08 |"),
        (tables.controllers_table({"pi": SimpleNamespace(kind="pi", description="the baseline")}, kind=None),
         "| controller | what it is |", "| pi | the baseline |"),
        (tables.controllability_table([{"rules": 14, "states": 3, "inputs": 1, "controllable": True}], ["speed"]),
         "| augmented model | rules | states of the controllable part | inputs | controllable at every rule |",
         "| speed | 14 | 3 | 1 | yes |"),
        (tables.paired_metrics_table([{"metric": "m", "unit": "u", "mrc": 1.23456, "pi": 2.0}]),
         "| metric | unit | MRC PDC | PI baseline |", "| m | u | 1.235 | 2 |"),
        (tables.paired_metrics_table([{"metric": "m", "unit": "u", "mrc": 1.0, "pi": 2.0}], {"mrc": "MRC", "pi": "PI"},
                                     metric="turbulence"), "| turbulence | unit | MRC | PI |", "| m | u | 1 | 2 |"),
        (tables.turbine_parameter_table([{"parameter": "R", "reference": 63.0, "turbine": 120.0, "source": "doc"}]),
         "| parameter (SI) | NREL 5 MW | IEA 15 MW | source (IEA 15 MW) |", "| R | 63 | 120 | doc |"),
        (tables.pitch_comparison_table([{"wind_speed": 12.0, "pitch_deg": 6.3, "pitch_reference_deg": 6.25,
                                         "pitch_difference_deg": 0.05}]),
         "| v (m/s) | pitch, table (deg) | pitch, OpenFAST (deg) | difference (deg) |", "| 12.0 | 6.30 | 6.25 | +0.05 |"),
        (tables.rule_inputs_table([{"turbine": "a", "omega_pc": 0.6, "tau_T_g_act": 0.3, "drive_train_mode": -1.0,
                                    "f_dt": 2.216, "zeta_dt": 0.05, "reach": 4.17}]),
         "| turbine | omega_pc (rad/s) | tau_T_g,act (s) | drive-train mode (1/s) | f (Hz) | damping | reach, abs(lambda) tau_act |",
         "| a | 0.6 | 0.3 | -1 | 2.22 | 0.0500 | 4.2 |"),
        (tables.design_rules_table([{"parameter": "gamma", "unit": "p.u.", "nrel5mw omega_r": 3.0, "nrel5mw torque": 1.5,
                                     "iea15mw omega_r": 3.0, "iea15mw torque": 1.5}]),
         "|  | unit | NREL K_omega_r | NREL K_T_g | IEA K_omega_r | IEA K_T_g |", "| gamma | p.u. | 3 | 1.5 | 3 | 1.5 |"),
        (tables.scenario_rows_table([{"what": "x", "mrc": 1.0, "pi": 2.0}]), "|  | MRC | PI |", "| x | 1.000 | 2.000 |"),
        (tables.scenario_rows_table([{"what": "x", "a": 1.0}], {"a": "A"}, ".4f"), "|  | A |", "| x | 1.0000 |"),
        (tables.measured_scenario_table([{"what": "q", "ideal": 0.1, "estimated": 0.2}]),
         "| quantity | ideal measurements | estimated |", "| q | 0.1000 | 0.2000 |"),
        (tables.measured_estimator_table([{"estimator": "e", "point": 0.7, "rotor-effective": 0.25}]),
         "| wind estimator | hub-height point wind (m/s) | rotor-effective wind (m/s) |", "| e | 0.700 | 0.250 |"),
        (tables.measured_diagnostic_table([{"quantity": "lag", "value": 0.15, "unit": "s"}]),
         "| quantity | value | unit |", "| lag | 0.150 | s |"),
        (tables.measured_pi_table([{"controller": "pi", "measurements": "ideal", "speed_rms": 0.01, "speed_max": 1.05,
                                    "pitch_travel": 100.04}]),
         "| controller | measurements | rotor-speed RMS error (p.u.) | max rotor speed (p.u.) | pitch travel (deg) |",
         "| pi | ideal | 0.0100 | 1.050 | 100.0 |"),
    ]
    for out, header, row in cases:
        lines = _lines(out)
        assert lines[0] == header and lines[2] == row, lines


def test_design_summary_table_by_controller_or_by_design():
    row = {"design": "torque design", "rules": 14, "pairs": 40, "gamma": 1.5, "frozen_hinf": 0.8721, "re_min": -1.3,
           "re_max": -0.25, "damping_min": 0.079, "verified": True}
    both = _lines(tables.design_summary_table([{"controller": "a", **row}]))
    assert both[0] == "| controller | design | γ (p.u.) | max frozen H∞ (p.u.) | min Re | max Re | min damping | verified |"
    assert both[2] == "| a | torque design | 1.5 | 0.872 | -1.300 | -0.250 | 0.079 | yes |"
    one = _lines(tables.design_summary_table([row]))
    assert one[0] == "| design | rules | pairs | γ (p.u.) | min Re | max Re | min damping | verified |"
    assert one[2] == "| torque design | 14 | 40 | 1.5 | -1.300 | -0.250 | 0.079 | yes |"


def test_certificate_and_frt_tables_explain_their_short_headers():
    cert = _lines(tables.certificate_table([{"controller": "a", "eigenvalues": True, "tanaka_wang": True,
                                             "per_pair": False, "decay_pairs": 0.0971, "decay_sym": 0.12}]))
    assert cert[2] == "| a | yes | yes | no | 0.097 | 0.120 |" and "decay rate 0.1 and the cone" in cert[-1]
    frt = _lines(tables.comparison_frt_table([{"metric": "m", "unit": "%", "mrc": 3.2, "pi": 5.4, "mrc_emulated": 0.6,
                                               "pi_emulated": 3.8}]))
    assert frt[0] == "| metric | unit | MRC, removed | PI, removed | MRC, emulated | PI, emulated |"
    assert frt[-1].startswith("removed: the grid removes the torque")


def test_tracking_spread_table_prints_the_eigenvalue():
    out = _lines(tables.tracking_spread_table([{"eigenvalue": complex(-0.46, 0.718), "spread": 0.218, "min_real": -0.57,
                                                "max_real": -0.267, "reference": False}]))
    assert out[0].startswith("| mean eigenvalue (mrc-2dof) |") and out[2] == "| -0.460+0.718j | 2.18e-01 | -0.570 | -0.267 | no |"


def test_model_following_table_marks_a_missed_target():
    scores = {"a": [{"scenario": "s", "quantity": "q", "unit": "p.u.", "target": "< 1", "value": 0.5, "met": True}],
              "b": [{"scenario": "s", "quantity": "q", "unit": "p.u.", "target": "< 1", "value": (0.9, 1.2), "met": False}]}
    out = _lines(tables.model_following_table(scores))
    assert out[0] == "| scenario | quantity | target | a | b |" and out[2] == "| s | q (p.u.) | < 1 | 0.5000 | 0.900 .. 1.200 ✗ |"
    with pytest.raises(ValueError, match="same rows"):
        tables.model_following_table({"a": scores["a"], "b": []})


def test_monte_carlo_table_merges_metric_and_unit():
    rows = [{"metric": "speed", "unit": "rpm", "wind_speed": 16.0, "a": "1 [0, 2]", "b": "2 [1, 3]", "difference": "-1",
             "better": "mrc"}, {"metric": "ratio", "unit": "", "wind_speed": 12.0, "a": "1", "b": "1", "difference": "0",
                                "better": "-"}]
    out = _lines(tables.monte_carlo_table(rows, "MRC", "PI"))
    assert out[0] == "| metric | v (m/s) | MRC | PI | MRC − PI | better |"
    assert out[2] == "| speed (rpm) | 16 | 1 [0, 2] | 2 [1, 3] | -1 | mrc |" and out[3].startswith("| ratio | 12 |")


def test_noise_sweep_table_and_pi_schedule_table():
    row = {"wind_field": "point", "factor": 100.0, "wind_rms": math.nan, "torque_rms_error_settled": math.nan,
           "speed_rms": math.nan, "message": "lost"}
    out = _lines(tables.noise_sweep_table([row]))
    assert out[0] == "| rotor's wind | noise factor | wind estimate, RMS (m/s) | torque, RMS (p.u.) | rotor speed, RMS (p.u.) | run |"
    assert out[2] == f"| point | 100 | {NOT_APPLICABLE} | {NOT_APPLICABLE} | {NOT_APPLICABLE} | lost |"
    assert any("estimator lost track" in line for line in out)

    class Schedule:
        def table_rows(self, speeds):
            return [{"wind_speed": v, "pitch_deg": 3.65, "kp": -0.0252, "ki": -0.01151, "A": -0.0518, "B_beta": -0.3224,
                     "pole": "-0.42"} for v in speeds]
    sched = _lines(tables.pi_schedule_table(Schedule(), (12.0,)))
    assert sched[0].startswith("| v (m/s) | pitch (deg) | K_P (s) |") and sched[2] == \
        "| 12.0 | 3.65 | -0.02520 | -0.01151 | -0.0518 | -0.3224 | -0.42 |"


def test_elastic_poles_table_shows_ranges_in_their_units():
    rows = [{"quantity": "open loop", "low": 0.0508, "high": 0.0508, "unit": "%"},
            {"quantity": "PI", "low": 0.022, "high": 0.0413, "unit": "%"},
            {"quantity": "modulus", "low": 0.59951, "high": 0.60019, "unit": "rad/s"},
            {"quantity": "zeta", "low": 0.411, "high": 0.58, "unit": "-"}]
    out = _lines(tables.elastic_poles_table(rows))
    assert out[0] == "| frozen closed loop, full-load rules | value | unit |"
    assert out[2:] == ["| open loop | 5.08 | % |", "| PI | 2.20 to 4.13 | % |", "| modulus | 0.5995 to 0.6002 | rad/s |",
                       "| zeta | 0.41 to 0.58 | - |"]
