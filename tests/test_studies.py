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
