"""The TS model over the whole operating region (wtmrc.plant.region_ts, the premises of wtmrc.plant.ts)."""

from __future__ import annotations

import numpy as np
import pytest

from wtmrc.plant.models import DriveTrainActuatorModel
from wtmrc.plant.operating_strategy import (
    region_boundaries,
    strategy_operating_points,
    strategy_range,
)
from wtmrc.plant.region_ts import region_error_sweep, region_rules, region_ts
from wtmrc.plant.ts import (
    DEFAULT_RULES,
    TSModel,
    approximation_error,
    perturbed_approximation_error,
)
from wtmrc.plant.turbine import Aerodynamics, full_load_operating_points, nrel5mw


@pytest.fixture(scope="module")
def model():
    p = nrel5mw()
    return DriveTrainActuatorModel(p, Aerodynamics(p))


def test_rules_hold_the_ends_and_the_region_boundaries(model):
    aero = model.aero
    fixed = [strategy_range(aero)[0], *region_boundaries(aero).values(), 25.0]
    assert np.array_equal(region_rules(aero, 5), fixed)
    for n in (6, 12, 31):
        rules = region_rules(aero, n)
        assert rules.size == n and np.all(np.diff(rules) > 0) and set(fixed) <= set(rules.tolist())
    # spaced in pitch above rated: denser just above rated than spaced in wind
    by_pitch, by_wind = region_rules(aero, 16), region_rules(aero, 16, full_load_spacing="wind")
    first = lambda r: r[r > fixed[3]][0]
    assert first(by_pitch) < first(by_wind)


def test_from_model_is_from_operating_points_with_the_wind_premise(model):
    a = TSModel.from_model(model, DEFAULT_RULES)
    b = TSModel.from_operating_points(model, full_load_operating_points(model.aero, DEFAULT_RULES))
    assert a.premise == b.premise == "wind_speed"
    for name in ("rules", "A", "B", "B_d", "a", "x0", "u0", "v0"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name


def test_the_ts_model_is_exact_at_its_rules_over_the_whole_region(model):
    for premise in ("wind_speed", "speed_and_pitch"):
        ts = region_ts(model, 12, premise)
        err = approximation_error(ts, ts.v0, operating_points=ts.operating_points)
        assert np.max(np.abs(err["torque_error_rel"])) < 1e-9, premise
        assert np.max(np.abs(err["pitch_gain_error_rel"])) < 1e-9, premise


def test_rotor_speed_and_tip_speed_ratio_cannot_schedule_the_whole_region(model):
    # the rotor speed rests at rated over region 3, the tip-speed ratio at its optimum over region 2
    with pytest.raises(ValueError, match=r"premise 'rotor_speed' must increase strictly .* have 1.26711 and 1.26711"):
        region_ts(model, 12, "rotor_speed")
    with pytest.raises(ValueError, match="premise 'tip_speed_ratio' must increase strictly"):
        region_ts(model, 12, "tip_speed_ratio")
    with pytest.raises(ValueError, match="premise must be one of 'wind_speed'"):
        region_ts(model, 12, "pitch")
    with pytest.raises(ValueError, match=r"n_rules must be .*5.*500"):
        region_rules(model.aero, 4)
    with pytest.raises(ValueError, match="full_load_spacing must be one of"):
        region_rules(model.aero, 8, full_load_spacing="log")


def test_error_decreases_with_more_rules(model):
    rows = region_error_sweep(model, [8, 16, 32], step=0.25)
    for premise in ("wind_speed", "speed_and_pitch"):
        errs = [r["torque_error_pct"] for r in rows if r["premise"] == premise]
        assert errs[0] > errs[1] > errs[2], (premise, errs)
        assert errs[2] < 0.5
        near = [r["perturbed_pct"] for r in rows if r["premise"] == premise]
        floor = [r["floor_pct"] for r in rows if r["premise"] == premise]
        # next to the trajectory more rules help only down to what the linearisation leaves
        assert near[0] >= near[2] >= floor[2] > 0


def test_perturbed_error_counts_the_corners_inside_the_table(model):
    ts = region_ts(model, 8)
    speeds = np.array([3.2, 8.0, 16.0])
    ops = strategy_operating_points(model.aero, speeds)
    near = perturbed_approximation_error(ts, speeds, operating_points=ops)
    assert near["corners"].tolist()[1:] == [8, 8] and near["corners"][0] < 8  # TSR 14.5 at 3.2 m/s
    assert np.all(np.isfinite(near["torque_error_rel"])) and np.all(near["floor_rel"] > 0)
    with pytest.raises(ValueError, match="operating_points must be the steady states at wind_speeds"):
        perturbed_approximation_error(ts, speeds[:2], operating_points=ops)
    with pytest.raises(ValueError, match="rotor_speed must be > 0, got 0.0"):
        perturbed_approximation_error(ts, speeds, operating_points=ops, rotor_speed=0.0)
