"""The operating strategy from cut-in to cut-out (wtmrc.plant.operating_strategy)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wtmrc.plant.models import DriveTrainActuatorModel, OneMassModel
from wtmrc.plant.operating_strategy import (
    REPORT_CUT_IN_GENERATOR_SPEED,
    REPORT_OPTIMAL_MODE_CONSTANT,
    REPORT_REGION2_GENERATOR_SPEED,
    OperatingStrategy,
    derated_operating_points,
    operating_strategy,
    optimal_mode_constant,
    region_boundaries,
    strategy_curve,
    strategy_operating_point,
    strategy_operating_points,
    strategy_range,
)
from wtmrc.plant.turbine import (
    RPM,
    Aerodynamics,
    fine_pitch_peak,
    nrel5mw,
    rated_wind_speed,
    steady_state,
)


@pytest.fixture(scope="module")
def aero():
    return Aerodynamics(nrel5mw())


@pytest.fixture(scope="module")
def curve(aero):
    return strategy_curve(aero)


def test_report_reference_values(aero):
    p = aero.params
    # NREL/TP-500-38060 (Jonkman et al. 2009), table 1-1 and section 7.4
    assert p.v_cut_in == 3.0 and p.v_rated == 11.4 and p.v_cut_out == 25.0
    assert REPORT_CUT_IN_GENERATOR_SPEED == pytest.approx(670 * 2 * math.pi / 60)
    assert REPORT_REGION2_GENERATOR_SPEED == pytest.approx(1.3 * REPORT_CUT_IN_GENERATOR_SPEED, rel=1e-3)
    # the paper's cut-in rotor speed 6.9 rpm is the report's 670 rpm over the gear ratio, rounded
    assert abs(REPORT_CUT_IN_GENERATOR_SPEED / p.n_G - p.omega_r_cut_in) < 0.01 * RPM
    # the table reaches rated torque at rated speed from 11.45 m/s, not the report's 11.4
    assert 11.44 < rated_wind_speed(aero) < 11.46
    # K: the report's 0.0255764 N m/rpm^2 (c_P 0.482) against the table's (c_P 0.466)
    assert REPORT_OPTIMAL_MODE_CONSTANT == pytest.approx(2.3323, rel=1e-4)
    assert optimal_mode_constant(p, aero) == pytest.approx(REPORT_OPTIMAL_MODE_CONSTANT, rel=0.08)
    assert optimal_mode_constant(p, aero) < REPORT_OPTIMAL_MODE_CONSTANT


def test_the_table_does_not_reach_3_m_s(aero):
    lo, hi = strategy_range(aero)
    # at 3 m/s the cut-in generator speed alone asks for TSR 15.2; the table ends at 14.5
    assert REPORT_CUT_IN_GENERATOR_SPEED / aero.params.n_G * aero.params.R / 3.0 > 15.1
    assert 3.15 < lo < 3.25 and hi == 25.0
    assert strategy_operating_point(aero, lo).tsr == pytest.approx(aero.performance.tsr_range[1], abs=1e-6)


def test_every_point_is_a_steady_state(aero):
    speeds = np.linspace(strategy_range(aero)[0], 25.0, 60)
    for model in (OneMassModel(aero.params, aero), DriveTrainActuatorModel(aero.params, aero)):
        for op in strategy_operating_points(aero, speeds):
            f = model.rhs(*model.equilibrium(op))
            assert np.max(np.abs(f[:1])) * aero.params.J_r < 1e-6 * aero.params.rotor_torque_rated, op
            assert np.max(np.abs(f)) < 1e-9


def test_derated_points_deliver_the_share_at_the_strategys_speed_with_the_pitch_off_fine(aero):
    speeds = (4.0, 8.0, 11.0)
    model = DriveTrainActuatorModel(aero.params, aero)
    for f in (0.5, 0.9):
        for op, ref in zip(derated_operating_points(aero, speeds, f), strategy_operating_points(aero, speeds)):
            assert op.rotor_speed == ref.rotor_speed and op.generator_torque == pytest.approx(f * ref.generator_torque)
            assert op.electrical_power == pytest.approx(f * ref.electrical_power)
            assert op.pitch > ref.pitch + math.radians(1.0) and op.dTr_dpitch < 0.0  # feathering side
            assert np.max(np.abs(model.rhs(*model.equilibrium(op)))) < 1e-9


@pytest.mark.parametrize("fraction, match", [(0.0, r"fraction must lie in \(0, 1\)"),
                                             (1.0, r"fraction must lie in \(0, 1\)"),
                                             (math.nan, "fraction must be a finite number")])
def test_derated_points_refuse_a_share_outside_0_1(aero, fraction, match):
    with pytest.raises(ValueError, match=match):
        derated_operating_points(aero, (8.0,), fraction)
    with pytest.raises(ValueError, match=r"wind_speed must lie in"):
        derated_operating_points(aero, (8.0, 40.0), 0.5)


def test_region2_runs_at_the_tables_optimal_tsr_and_fine_pitch(aero, curve):
    _, tsr_opt, _ = fine_pitch_peak(aero.performance, aero.params.beta_min)
    region2 = curve.region == 2.0
    assert region2.sum() > 20
    # c_Q's spline and c_P's differ a little between the grid points: within 0.005 of lambda*
    assert np.max(np.abs(curve.tsr[region2] - tsr_opt)) < 0.005
    assert np.all(curve.pitch[curve.region < 3] == aero.params.beta_min)


def test_region3_is_the_full_load_steady_state(aero, curve):
    for v in (rated_wind_speed(aero), 12.0, 18.0, 25.0):
        assert strategy_operating_point(aero, v) == steady_state(aero, v)
    assert np.all(curve.pitch[curve.region == 3.0] >= 0)


def test_regions_follow_in_order_and_the_curves_are_continuous(aero, curve):
    assert list(dict.fromkeys(curve.region.tolist())) == [1.5, 2.0, 2.5, 3.0]
    bounds = region_boundaries(aero)
    p = aero.params
    assert list(bounds) == ["1.5/2", "2/2.5", "2.5/3"]
    assert bounds["1.5/2"] < bounds["2/2.5"] < bounds["2.5/3"] == rated_wind_speed(aero)
    strategy = operating_strategy(aero)
    w_t = strategy.transition_speed(p)
    for key, w_g in (("1.5/2", strategy.region2_speed), ("2/2.5", w_t), ("2.5/3", p.omega_g_rated)):
        v = bounds[key]
        below, at, above = strategy_operating_points(aero, [v - 1e-7, v, v + 1e-7])
        assert at.generator_speed == pytest.approx(w_g, rel=1e-9)
        for name in ("rotor_speed", "pitch", "generator_torque", "electrical_power"):
            scale = {"rotor_speed": p.omega_r_rated, "pitch": 1.0, "generator_torque": p.T_g_rated,
                     "electrical_power": p.P_el_rated}[name]
            assert abs(getattr(above, name) - getattr(below, name)) < 1e-5 * scale, (key, name)
    # monotone: speed, torque and power never fall with the wind
    for series in (curve.rotor_speed, curve.generator_torque, curve.electrical_power, curve.pitch):
        assert np.all(np.diff(series) >= -1e-9)


def test_torque_law_pieces(aero):
    p = aero.params
    s = operating_strategy(aero)
    assert s.generator_torque(p, 0.99 * s.cut_in_speed) == 0.0
    assert s.generator_torque(p, s.region2_speed) == pytest.approx(s.optimal_mode_constant * s.region2_speed**2)
    assert s.generator_torque(p, p.omega_g_rated) == pytest.approx(p.T_g_rated)
    w = np.linspace(s.cut_in_speed, p.omega_g_rated, 400)
    assert np.all(np.diff(s.generator_torque(p, w)) > 0)
    assert 1140 < s.transition_speed(p) / RPM < 1150


def test_bad_input_is_refused(aero):
    with pytest.raises(ValueError, match=r"wind_speed must lie in \[3.18\d*, 25\] m/s \(cut-in to cut-out"):
        strategy_operating_point(aero, 3.0)
    with pytest.raises(ValueError, match=r"wind_speed must lie in .* got 25.5"):
        strategy_operating_point(aero, 25.5)
    with pytest.raises(ValueError, match="wind_speed must lie in"):
        strategy_operating_points(aero, [5.0, 30.0])
    with pytest.raises(ValueError, match="wind_speed must be a finite number, got nan"):
        strategy_operating_point(aero, float("nan"))
    with pytest.raises(ValueError, match="cut_in_speed must be below region2_speed"):
        OperatingStrategy(2.0, cut_in_speed=100.0, region2_speed=90.0)
    with pytest.raises(ValueError, match=r"slip_speed_ratio must lie in \(0, 1\)"):
        OperatingStrategy(2.0, slip_speed_ratio=1.0)
    with pytest.raises(ValueError, match="optimal_mode_constant must be > 0, got -1.0"):
        OperatingStrategy(-1.0)
    with pytest.raises(ValueError, match="never meets the optimal-mode parabola"):
        operating_strategy(aero, optimal_mode_constant=40.0).transition_speed(aero.params)
