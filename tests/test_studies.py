"""Tests of wtmrc.report: the computations behind the IEA 15 MW and measured-signals chapters, on synthetic
data (no simulation; the chapters run them for real and assert their claims)."""

from __future__ import annotations

import numpy as np
import pytest

from wtmrc.report import studies


class _Result:
    def __init__(self, t, v):
        self.time = t
        self.wind_speed = v

    def __len__(self):
        return self.time.size


class _Wrapper:
    """What :func:`wtmrc.measure.estimate_columns` reads: a history of held samples."""

    def __init__(self, t, v_hat):
        self._h = {"time": t, "wind_speed_estimate": v_hat, "rotor_speed_estimate": 0 * t,
                   "torsion_angle_estimate": 0 * t, "premise_estimate": v_hat}

    def history(self):
        return self._h


def test_estimate_lag_finds_a_known_delay_and_its_cost():
    t = np.arange(0.0, 60.0, 0.02)
    v = 16.0 + np.sin(2 * np.pi * 0.5 * t)
    delay = 0.16
    wrapper = _Wrapper(t, 16.0 + np.sin(2 * np.pi * 0.5 * (t - delay)))
    out = studies.measured_estimate_lag(_Result(t, v), wrapper, after=10.0)
    assert out["lag"] == pytest.approx(delay, abs=1e-9)
    assert out["rms_shifted"] < 1e-9
    # a sine of amplitude 1 against itself delayed: RMS = sqrt(2) |sin(pi f delay)|
    assert out["rms_of_lag"] == pytest.approx(np.sqrt(2) * abs(np.sin(np.pi * 0.5 * delay)), rel=1e-3)


def test_measured_estimator_rows_label_every_estimator_in_order():
    errors = {k: float(n) for n, k in enumerate(studies.MEASURED_ESTIMATORS)}
    data = {"errors": {"point": errors, "rotor-effective": {k: 10 * v for k, v in errors.items()}}}
    rows = studies.measured_estimator_rows(data)
    assert [r["estimator"] for r in rows] == list(studies.MEASURED_ESTIMATORS.values())
    assert [r["point"] for r in rows] == [0.0, 1.0, 2.0, 3.0]
    assert [r["rotor-effective"] for r in rows] == [0.0, 10.0, 20.0, 30.0]


def test_iea15mw_rows_read_each_scenario_summary():
    keys = {"turbulent": ("speed_rms_error", "torque_rms_error_settled"), "gust": ("speed_max", "pitch_min_deg"),
            "frt": ("torque_min", "speed_max")}
    summaries = {s: {c: {k: (n + 1) * (1 if c == "mrc" else -1) for n, k in enumerate(ks)} for c in ("mrc", "pi")}
                 for s, ks in keys.items()}
    rows = studies.iea15mw_rows(summaries)
    assert len(rows) == 6
    assert rows[0]["what"].startswith("turbulence: rotor-speed") and rows[0]["mrc"] == 1 and rows[0]["pi"] == -1
    assert rows[3]["what"] == "gust: min pitch (deg)" and rows[3]["mrc"] == 2
    assert rows[4]["what"].startswith("FRT: lowest generator torque") and rows[4]["pi"] == -1


def test_measured_noise_sweep_runs_each_wind_field_and_factor():
    rows = studies.measured_noise_sweep((0.0, 1.0), wind_speed=14.0, seed=2, duration=8.0)
    assert [(r["wind_field"], r["factor"]) for r in rows] == [
        ("point", 0.0), ("point", 1.0), ("rotor-effective", 0.0), ("rotor-effective", 1.0)]
    assert not any(r["diverged"] for r in rows)
    by = {(r["wind_field"], r["factor"]): r for r in rows}
    # noise costs accuracy, and the smooth wind is the easier one to estimate
    for field in ("point", "rotor-effective"):
        assert by[(field, 0.0)]["wind_rms"] < by[(field, 1.0)]["wind_rms"]
    assert by[("rotor-effective", 1.0)]["wind_rms"] < by[("point", 1.0)]["wind_rms"]
    with pytest.raises(ValueError, match="wind_field must be one of point, rotor-effective, got 'hub'"):
        studies.measured_noise_sweep((1.0,), wind_fields=("hub",))


# --- the chapters' row builders (design, MRC, results, comparison, IEA 15 MW, measured) -----------------------


class _Check:
    def __init__(self, ok):
        self.passed = self.feasible = ok


class _Combined:
    """What the design chapter's row builders read of a CombinedDesign."""

    def __init__(self, k16, scale, ok=True):
        self.rules = (12.0, 16.0)
        self.K = np.zeros((2, 2, 8))
        self.K[1, 1, :4] = k16
        self.scaling = type("S", (), {"state": np.array([*scale, 1, 1, 1, 1], dtype=float)})()
        self.eigen_check = self.analysis = _Check(ok)
        self._ok = ok

    def analysis_per_pair(self):
        return _Check(not self._ok)

    def largest_certified_decay(self, kind, with_cone=False):
        return {"pairs": 0.2, "symmetric": 0.3 if with_cone else None}[kind]


def test_torque_row_pu_scales_by_the_state_scaling_and_rated_torque():
    p = type("P", (), {"T_g_rated": 2.0})()
    row = studies.torque_row_pu(_Combined([1.0, -1.0, 0.5, 2.0], [4.0, 4.0, 2.0, 1.0]), p)
    assert row == {"omega_r": 2.0, "omega_g": -2.0, "delta_theta": 0.5, "T_g": 1.0, "rigid-body speed": 0.0}
    rows = studies.design_torque_rows({"a": (None, None, _Combined([1, 1, 0, 0], [1, 1, 1, 1]))}, p)
    assert rows == [{"controller": "a", "omega_r": 0.5, "omega_g": 0.5, "delta_theta": 0.0, "T_g": 0.0,
                     "rigid-body speed": 1.0}]


def test_regulator_input_map_and_torsion_gains_read_the_rule():
    sol = type("Sol", (), {"Gamma_x": np.arange(8.0).reshape(2, 2, 2), "Gamma_w": -np.arange(8.0).reshape(2, 2, 2)})()
    assert studies.regulator_input_map(sol, (12.0, 16.0)).tolist() == [[4.0, 5.0, -4.0, -5.0], [6.0, 7.0, -6.0, -7.0]]
    with pytest.raises(ValueError, match="wind_speed = 14.0 is not a rule"):
        studies.regulator_input_map(sol, (12.0, 16.0), wind_speed=14.0)
    combined = _Combined([0.0, 0.0, 3.0, 0.0], [1.0] * 4)
    combined.state_names = ("omega_r", "omega_g", "delta_theta", "T_g", "a", "b", "c", "d")
    combined.K[0, 1, 2] = -1.0
    p = type("P", (), {"k_S": 2.0, "n_G": 0.5})()
    assert studies.torsion_gain_range(combined, p) == (-3.0, 1.0)


def test_step_halving_difference_runs_the_step_and_its_half(monkeypatch):
    calls = []

    def turbulent(v, *, dt, **kw):
        calls.append((v, dt, kw["seed"], kw["duration"], kw["output_dt"]))
        return type("R", (), {"shaft_torque": np.array([1.0, 2.0]) * (1 + dt)})()

    monkeypatch.setattr(studies.scenarios, "turbulent", turbulent)
    t = type("T", (), {"params": type("P", (), {"T_g_rated": 0.5})()})()
    diff = studies.step_halving_difference(t, "ctrl", dt=0.002, wind_speed=12.0, seed=3, duration=5.0)
    assert calls == [(12.0, 0.002, 3, 5.0, 0.01), (12.0, 0.001, 3, 5.0, 0.01)]
    assert diff == pytest.approx(2.0 * 0.001 / 0.5)


def test_design_rows_carry_the_controller_name(monkeypatch):
    monkeypatch.setattr(studies, "summary_rows", lambda *ds: [{"design": d} for d in ds])
    monkeypatch.setattr(studies, "tracking_eigenvalue_spread", lambda c: ["spread", c])
    designs = {"a": ("r", "t", "c"), "b": ("r2", "t2", "c2")}
    assert studies.design_summary_rows(designs) == [
        {"controller": "a", "design": "r"}, {"controller": "a", "design": "t"}, {"controller": "a", "design": "c"},
        {"controller": "b", "design": "r2"}, {"controller": "b", "design": "t2"}, {"controller": "b", "design": "c2"}]
    assert studies.design_tracking_spread(designs) == {"a": ["spread", "c"], "b": ["spread", "c2"]}


def test_design_certificate_rows_read_each_check():
    rows = studies.design_certificate_rows({"a": (None, None, _Combined([0] * 4, [1] * 4, ok=True))})
    assert rows == [{"controller": "a", "eigenvalues": True, "tanaka_wang": True, "per_pair": False,
                     "decay_pairs": 0.2, "decay_sym": 0.3}]


class _Augmented:
    def __init__(self, A, B):
        self.rules = (12.0, 14.0)
        self.n_rules = 2
        self._AB = (np.array([A, A], dtype=float), np.array([B, B], dtype=float))

    def controllable_part(self):
        return self._AB


def test_controllability_rows_count_and_refuse_an_uncontrollable_model():
    ok = _Augmented([[0.0, 1.0], [0.0, 0.0]], [[0.0], [1.0]])
    assert studies.controllability_rows(ok, ok) == [{"rules": 2, "states": 2, "inputs": 1, "controllable": True}] * 2
    with pytest.raises(ValueError):
        studies.controllability_rows(_Augmented([[-1.0, 0.0], [0.0, -2.0]], [[1.0], [0.0]]))


def test_coordinates_rows_tag_each_family(monkeypatch):
    monkeypatch.setattr(studies, "turbulent_summary", lambda runs: [{"wind_speed": v} for v in runs])
    rows = studies.coordinates_rows({"deviation": {12.0: 0, 16.0: 0}, "absolute": {12.0: 0}})
    assert rows == [{"coordinates": "deviation", "wind_speed": 12.0}, {"coordinates": "deviation", "wind_speed": 16.0},
                    {"coordinates": "absolute", "wind_speed": 12.0}]


def test_steady_drift_is_the_largest_departure_from_the_steady_state(monkeypatch):
    op = type("Op", (), {"rotor_speed": 1.0, "pitch_deg": 10.0, "generator_torque": 100.0})()
    monkeypatch.setattr(studies, "operating_point", lambda aero, v: op)
    r = type("R", (), {"rotor_speed": np.array([1.0, 1.5]), "pitch_deg": np.array([9.0, 10.0]),
                       "generator_torque": np.array([100.0, 100.0])})()
    assert studies.steady_drift(r, None, 16.0) == {"rotor speed (rad/s)": 0.5, "pitch (deg)": 1.0,
                                                   "generator torque (N m)": 0.0}


def test_comparison_verdicts_keep_the_wind_speed_order():
    rows = [{"key": "a", "wind_speed": 12.0, "better": "pi"}, {"key": "a", "wind_speed": 14.0, "better": "-"},
            {"key": "b", "wind_speed": 12.0, "better": "mrc"}]
    assert studies.comparison_verdicts(rows) == {"a": ["pi", "-"], "b": ["mrc"]}


def test_comparison_frt_rows_put_both_treatments_side_by_side(monkeypatch):
    def fake(runs, params, *, t_event):
        assert t_event == studies.COMPARISON_FAULT_END
        return [{"key": k, "metric": k.upper(), "unit": "u", "mrc": runs["mrc"] + n, "pi": runs["pi"] + n, "mrc_si": 0}
                for n, k in enumerate(("diverged", "max_overspeed_relative", "torsion_decay_ratio"))]
    monkeypatch.setattr(studies, "compare_runs", fake)
    rows = studies.comparison_frt_rows({"turbine": None, "frt_removed": {"mrc": 0, "pi": 10},
                                        "frt_emulated": {"mrc": 100, "pi": 110}})
    assert rows == [{"key": "max_overspeed_relative", "metric": "MAX_OVERSPEED_RELATIVE", "unit": "u", "mrc": 1,
                     "pi": 11, "mrc_emulated": 101, "pi_emulated": 111},
                    {"key": "torsion_decay_ratio", "metric": "TORSION_DECAY_RATIO", "unit": "u", "mrc": 2,
                     "pi": 12, "mrc_emulated": 102, "pi_emulated": 112}]


def test_comparison_monte_carlo_passes_the_chapter_campaign(monkeypatch):
    seen = {}
    monkeypatch.setattr(studies, "campaign", lambda seeds, **kw: seen.update(seeds=seeds, **kw) or "mc")
    assert studies.comparison_monte_carlo(duration=5.0) == "mc"
    assert seen == {"seeds": studies.COMPARISON_SEEDS, "controllers": ("mrc-block-diagonal", "pi"),
                    "progress": False, "duration": 5.0}


def test_iea15mw_parameter_rows_and_rule_inputs(monkeypatch):
    class T:
        def __init__(self, name, x):
            self.name, self.params, self.sources = name, type("P", (), {"R": x})(), {"parameters.R": f"doc {x}"}
    rows = studies.iea15mw_parameter_rows(T("a", 1.0), T("b", 2.0), keys=("R",))
    assert rows == [{"parameter": "R", "reference": 1.0, "turbine": 2.0, "source": "doc 2.0"}]
    monkeypatch.setattr(studies, "rule_inputs", lambda t: {"f_dt": t.params.R})
    assert studies.iea15mw_rule_inputs(T("a", 1.0), T("b", 2.0)) == [{"turbine": "a", "f_dt": 1.0},
                                                                     {"turbine": "b", "f_dt": 2.0}]


def test_iea15mw_controller_summaries_and_rows(monkeypatch):
    monkeypatch.setattr(studies, "iea15mw_summaries", lambda d: {s: d[s] for s in ("turbulent", "gust", "frt")})
    data = {s: {"mrc": "old", "pi": f"pi-{s}"} for s in ("turbulent", "gust", "frt")}
    out = studies.iea15mw_controller_summaries(data, {"turbulent": "new", "gust": "new", "frt": "new"})
    assert out["gust"] == {"mrc": "new", "pi": "pi-gust"}
    keys = {"turbulent": ("speed_rms_error", "torque_rms_error_settled"), "gust": ("speed_max", "pitch_min_deg"),
            "frt": ("torque_min", "speed_max")}
    first = {s: {c: {k: 1.0 if c == "mrc" else 3.0 for k in ks} for c in ("mrc", "pi")} for s, ks in keys.items()}
    other = {s: {c: {k: 2.0 for k in ks} for c in ("mrc", "pi")} for s, ks in keys.items()}
    rows = studies.iea15mw_controller_rows(first, other, "two")
    assert len(rows) == 6 and rows[0] == {"what": rows[0]["what"], "two": 2.0, "mrc-block-diagonal": 1.0, "pi": 3.0}


def test_measured_diagnostics_and_their_rows(monkeypatch):
    monkeypatch.setattr(studies, "wind_noise_intensity", lambda v, tau: 3.4)
    monkeypatch.setattr(studies, "turbulent_summary", lambda runs: [{"torque_rms_error_settled": 0.004}])
    monkeypatch.setattr(studies, "wind_estimate_errors", lambda r, w, after: {"premise": 0.05})
    monkeypatch.setattr(studies, "measured_estimate_lag", lambda r, w, after: {"lag": 0.15, "rms_shifted": 0.35,
                                                                                "rms_of_lag": 0.9})
    monkeypatch.setattr(studies, "measured_noise_sources", lambda **kw: {"generator speed only": 0.7,
                                                                         "all but generator speed": 0.3})
    monkeypatch.setattr(studies, "measured_noise_sweep", lambda f, **kw: [{"wind_rms": 0.71}])
    data = {"wind_speed": 16.0, "seed": 1, "after": 10.0, "wrapper": None, "effective": {"result": None},
            "mrc": {"turbulent": {"estimated": None}}}
    d = studies.measured_estimate_diagnostics(data)
    assert d["point_wind_noise"] == 3.4 and d["effective_torque_rms"] == 0.004 and d["premise_rms"] == 0.05
    assert d["lag"]["lag"] == 0.15 and d["sources"]["all but generator speed"] == 0.3 and d["all_noise_rms"] == 0.71
    rows = studies.measured_diagnostic_rows(d)
    assert [r["value"] for r in rows] == [0.15, 0.35, 0.9, 0.71, 0.7, 0.3, 0.05]
    assert all(r["unit"] in ("s", "m/s") for r in rows)


def test_comparison_elastic_poles_and_their_rows(monkeypatch):
    pi = np.array([[-0.42 + 0.43j, -1 + 14j], [-0.42 + 0.43j, -1 + 15j]])
    mrc = np.array([[-0.3 + 0.4j, -1.4 + 14j], [-0.4 + 0.3j, -1.4 + 14j]])
    monkeypatch.setattr(studies, "elastic_closed_loop_poles", lambda schedule, p: pi)
    monkeypatch.setattr(studies, "mrc_closed_loop_poles", lambda gains, p: mrc)
    monkeypatch.setattr(studies, "open_loop_drive_train_mode", lambda p, v: complex(-0.3, 4.0))
    monkeypatch.setattr(studies, "drive_train_damping", lambda poles: -poles[:, 1].real / np.abs(poles[:, 1]))
    out = studies.comparison_elastic_poles({"turbine": None, "schedule": None, "mrc": None})
    assert out["open_loop_damping"] == pytest.approx(0.3 / abs(complex(-0.3, 4.0)))
    assert np.allclose(out["pi_pitch_speed"], abs(-0.42 + 0.43j)) and np.allclose(out["mrc_slow_speed"], 0.5)
    assert np.allclose(out["mrc_slow_damping"], [0.6, 0.8])
    rows = studies.comparison_pole_rows(out)
    assert [r["unit"] for r in rows] == ["%", "%", "%", "rad/s", "rad/s", "-"]
    assert rows[0]["low"] == rows[0]["high"] and rows[0]["quantity"].endswith("16 m/s")
    assert (rows[5]["low"], rows[5]["high"]) == pytest.approx((0.6, 0.8))
