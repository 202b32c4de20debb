"""Tests of wtmrc.report.whole_region: the events over the region on ideal and on estimated measurements."""

from __future__ import annotations

import pytest

from wtmrc.measure.measured import EstimatedMeasurements
from wtmrc.plant.turbine import nrel5mw
from wtmrc.report import whole_region as wr


def test_event_labels_name_the_measurements():
    assert wr.event_label("mrc-envelope") == "mrc-envelope"
    assert wr.event_label("mrc-envelope", "estimated") == "mrc-envelope, estimated"


def test_unknown_measurements_are_refused_before_any_run():
    with pytest.raises(ValueError, match="measurements must be one of .*got 'noisy'"):
        wr.ramp_runs(measurements="noisy")


def test_a_gust_below_rated_on_estimated_measurements_runs_the_wrapped_controller():
    runs = wr.gust_runs(wr.REGION_ESTIMATED_CONTROLLERS, (8.0,), measurements="estimated")
    assert list(runs) == [("mrc-envelope, estimated", 8.0)]
    result = runs["mrc-envelope, estimated", 8.0]
    assert not result.diverged
    ideal = wr.gust_runs(("mrc-envelope",), (8.0,))["mrc-envelope", 8.0]
    # the same gust, another controller input: the sensors' noise moves the torque
    assert result.generator_torque.shape == ideal.generator_torque.shape
    assert abs(result.generator_torque - ideal.generator_torque).max() > 1e-3 * nrel5mw().T_g_rated
    assert isinstance(wr._controller("mrc-envelope", "estimated"), EstimatedMeasurements)
