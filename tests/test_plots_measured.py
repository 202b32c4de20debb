"""Tests of wtmrc.plots.measured: the measured chapter's helpers on synthetic data (no simulation)."""

from __future__ import annotations

import numpy as np
import pytest

from wtmrc.plots import measured


class _Result:
    def __init__(self, t, v):
        self.time = t
        self.wind_speed = v

    def __len__(self):
        return self.time.size


class _Wrapper:
    """What :func:`wtmrc.measured.estimate_columns` reads: a history of held samples."""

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
    out = measured.estimate_lag(_Result(t, v), wrapper, after=10.0)
    assert out["lag"] == pytest.approx(delay, abs=1e-9)
    assert out["rms_shifted"] < 1e-9
    # a sine of amplitude 1 against itself delayed: RMS = sqrt(2) |sin(pi f delay)|
    assert out["rms_of_lag"] == pytest.approx(np.sqrt(2) * abs(np.sin(np.pi * 0.5 * delay)), rel=1e-3)


def test_figure_names_are_registered_in_the_measured_group():
    from wtmrc.plots import registry

    assert set(measured.FIGURES) == set(registry.files("measured"))
    assert all(registry.spec(name).chapter == "measured" for name in measured.FIGURES)
