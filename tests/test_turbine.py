"""Tests of wtmrc.plant: parameters, rotor-performance table, steady state."""

import hashlib
import math
from importlib import resources

import numpy as np
import pytest

from wtmrc.plant.turbine import (
    RPM,
    Aerodynamics,
    RotorPerformance,
    TurbineParameters,
    full_load_operating_points,
    full_load_range,
    nrel5mw,
    power_curve,
    rated_wind_speed,
    report_steady_state,
    steady_state,
    turbine_table,
)

SHIPPED_SHA256 = "a8d9c2d88bd1d9073287256b042d7752d2202a01e611c08e283b9109504caf5b"


@pytest.fixture(scope="module")
def aero():
    return Aerodynamics(nrel5mw())


# -- parameters -------------------------------------------------------------------------


def test_parameters_are_the_papers_table_in_si():
    p = nrel5mw()
    assert p.n_G == 97 and p.R == 63
    assert p.J_r == 38759227.0  # the paper's (NREL report) value, not ROSCO's 38677040.6
    assert p.omega_r_rated == pytest.approx(12.1 * 2 * math.pi / 60)
    assert p.omega_g_rated == pytest.approx(1173.7 * 2 * math.pi / 60)
    assert p.beta_rate_max == pytest.approx(math.radians(8))


def test_rated_values_are_consistent():
    """Jonkman et al. (2009), NREL/TP-500-38060, Table 1-1: 5 MW, 12.1 rpm, gear 97:1, 94.4 % efficiency."""
    p = nrel5mw()
    # mechanical power = rated generator torque x rated generator speed
    assert p.T_g_rated * p.omega_g_rated == pytest.approx(p.P_mech_rated, rel=2e-4)
    assert p.eta_el * p.P_mech_rated == pytest.approx(p.P_el_rated, rel=2e-4)
    assert p.omega_g_rated / p.omega_r_rated == pytest.approx(p.n_G, rel=1e-3)


def test_drive_train_constants_are_low_speed_values_over_gear_ratio_squared():
    """NREL report Table 5-1: shaft stiffness 867,637,000 N m/rad, damping 6,215,000 N m s/rad (LSS)."""
    p = nrel5mw()
    assert p.k_S_low_speed == pytest.approx(8.67637e8, rel=1e-4)
    assert p.d_S_low_speed == pytest.approx(6.215e6, rel=1e-4)


def test_drive_train_free_free_mode_is_about_2_2_hz_with_5_percent_damping():
    p = nrel5mw()
    inv = 1 / p.J_r + 1 / (p.n_G**2 * p.J_g)
    omega_n = math.sqrt(p.k_S_low_speed * inv)
    zeta = p.d_S_low_speed * inv / (2 * omega_n)
    assert omega_n / (2 * math.pi) == pytest.approx(2.2, abs=0.05)
    assert zeta == pytest.approx(0.05, abs=0.002)


@pytest.mark.parametrize("name", ["J_r", "k_S", "R", "n_G", "T_g_rated"])
def test_non_positive_parameter_is_refused(name):
    with pytest.raises(ValueError, match=f"{name} must be > 0, got -1"):
        TurbineParameters(**{name: -1.0})


def test_missing_parameter_is_refused():
    with pytest.raises(ValueError, match="J_g is missing"):
        TurbineParameters(J_g=None)


def test_non_finite_parameter_is_refused():
    with pytest.raises(ValueError, match="rho must be a finite number"):
        TurbineParameters(rho=float("nan"))


def test_wind_speed_order_is_checked():
    with pytest.raises(ValueError, match="v_cut_in < v_rated < v_cut_out"):
        TurbineParameters(v_rated=30.0)


def test_turbine_table_lists_every_row_of_the_paper_in_its_units():
    rows = {r["name"]: r for r in turbine_table(nrel5mw())}
    assert len(rows) == 21  # the paper's table has 21 rows
    assert rows["omega_g_rated"]["value"] == pytest.approx(1173.7)
    assert rows["omega_g_rated"]["unit"] == "rpm"
    assert rows["P_el_rated"]["value"] == pytest.approx(5.0)
    assert rows["beta_rate_max"]["value"] == pytest.approx(8.0)
    assert "rho" not in rows


# -- rotor performance -------------------------------------------------------------------


def test_shipped_table_is_the_rosco_file_unchanged():
    data = resources.files("wtmrc").joinpath("data", "Cp_Ct_Cq.NREL5MW.txt").read_bytes()
    assert hashlib.sha256(data).hexdigest() == SHIPPED_SHA256


def test_table_grid_and_peak():
    perf = RotorPerformance.nrel5mw()
    assert perf.tsr[0] == 2.0 and perf.tsr[-1] == 14.5 and perf.tsr.size == 26
    assert np.degrees(perf.pitch[[0, -1]]) == pytest.approx([-5, 30])
    cp_max, tsr, pitch = perf.peak_power_coefficient()
    # The table's peak is lower than the report's c_P,opt = 0.482 at TSR 7.55 (Jonkman et al. 2009, Fig. 7-?)
    assert cp_max == pytest.approx(0.466, abs=5e-4)
    assert tsr == 7.5 and pitch == 0.0
    assert cp_max < nrel5mw().c_P_opt


def test_spline_interpolates_the_table_at_grid_points():
    perf = RotorPerformance.nrel5mw()
    T, P = np.meshgrid(perf.tsr, perf.pitch, indexing="ij")
    assert perf.torque_coefficient(T, P) == pytest.approx(perf.cq, abs=1e-12)
    assert perf.power_coefficient(T, P) == pytest.approx(perf.cp, abs=1e-12)


def test_power_and_torque_coefficients_agree():
    """c_P = lambda c_Q up to the table's rounding (6 decimals)."""
    perf = RotorPerformance.nrel5mw()
    assert np.max(np.abs(perf.cp - perf.cq * perf.tsr[:, None])) < 0.012


def test_spline_derivatives_match_finite_differences():
    perf = RotorPerformance.nrel5mw()
    lam, beta, h = 5.3, math.radians(11.3), 1e-6
    d_lam = (perf.torque_coefficient(lam + h, beta) - perf.torque_coefficient(lam - h, beta)) / (2 * h)
    d_beta = (perf.torque_coefficient(lam, beta + h) - perf.torque_coefficient(lam, beta - h)) / (2 * h)
    assert perf.torque_coefficient(lam, beta, dtsr=1) == pytest.approx(d_lam, rel=1e-6)
    assert perf.torque_coefficient(lam, beta, dpitch=1) == pytest.approx(d_beta, rel=1e-6)


def test_derivative_orders_are_checked_by_name():
    perf = RotorPerformance.nrel5mw()
    with pytest.raises(ValueError, match=r"dtsr must be an integer in \[0, 3\], got 4"):
        perf.torque_coefficient(7.0, 0.0, dtsr=4)
    with pytest.raises(ValueError, match=r"dpitch must be an integer in \[0, 3\], got -1"):
        perf.power_coefficient(np.array([7.0]), np.array([0.0]), dpitch=-1)


def test_a_pickle_holds_the_tables_not_the_splines():
    import pickle

    perf = RotorPerformance.nrel5mw(outside="clamp")
    perf.power_coefficient(7.0, 0.0), perf.torque_coefficient(7.0, 0.0)  # the splines are built on first use
    data = pickle.dumps(perf)
    assert b"BicubicSpline" not in data
    back = pickle.loads(data)
    assert back.outside == "clamp" and back.source == perf.source
    lam, beta = np.array([3.3, 7.1, 12.9]), np.array([0.0, 0.1, 0.4])
    for name in ("power_coefficient", "thrust_coefficient", "torque_coefficient"):
        ours, theirs = getattr(back, name), getattr(perf, name)
        np.testing.assert_array_equal(ours(lam, beta, dpitch=1), theirs(lam, beta, dpitch=1))
    # a pickle of an earlier version carried its splines: they are rebuilt from the tables
    state = dict(perf.__getstate__(), _splines={"cq": "a spline of another implementation"})
    old = RotorPerformance.__new__(RotorPerformance)
    old.__setstate__(state)
    assert old.torque_coefficient(7.1, 0.1) == perf.torque_coefficient(7.1, 0.1)


def test_outside_table_is_refused_by_default():
    perf = RotorPerformance.nrel5mw()
    with pytest.raises(ValueError, match=r"tsr = 15 lies outside the rotor-performance table \[2, 14.5\]"):
        perf.torque_coefficient(15.0, 0.0)
    with pytest.raises(ValueError, match=r"pitch = 35 deg lies outside"):
        perf.torque_coefficient(5.0, math.radians(35))


def test_clamp_policy_uses_the_table_edge():
    perf = RotorPerformance.nrel5mw(outside="clamp")
    assert perf.torque_coefficient(20.0, 0.0) == pytest.approx(perf.torque_coefficient(14.5, 0.0))
    with pytest.raises(ValueError, match="outside must be one of"):
        RotorPerformance.nrel5mw(outside="extrapolate")


@pytest.mark.parametrize("outside", ["refuse", "clamp"])
def test_one_point_gives_the_numbers_of_an_array_of_points(outside):
    # a single float pair takes a path of its own (no arrays); it must give the array path's bits,
    # on the table's edges too, for the coefficients and their derivatives
    perf = RotorPerformance.nrel5mw(outside=outside)
    tsr = [2.0, 2.3, 7.5, 9.87654321, 14.5]
    pitch = [math.radians(-5.0), 0.0, 0.0123, math.radians(17.3), math.radians(30.0)]
    for evaluate in (perf.power_coefficient, perf.thrust_coefficient, perf.torque_coefficient):
        for order in ({}, {"dtsr": 1}, {"dpitch": 2}):
            points = evaluate(np.array(tsr), np.array(pitch), **order)
            for k, (t, b) in enumerate(zip(tsr, pitch)):
                one = evaluate(t, b, **order)
                assert isinstance(one, float)
                assert one == points[k]
                assert evaluate(np.float64(t), np.float64(b), **order) == one


def test_user_file_is_read(tmp_path):
    src = resources.files("wtmrc").joinpath("data", "Cp_Ct_Cq.NREL5MW.txt").read_text()
    path = tmp_path / "mine.txt"
    path.write_text(src)
    perf = RotorPerformance.from_file(path)
    assert perf.cq.shape == (26, 36)
    assert str(path) in perf.source


@pytest.mark.parametrize(
    "mutate, message",
    [
        (lambda lines: lines.__setitem__(4, lines[4].replace("0.0", "zero", 1)), r"line 5: 'zero' is not a number"),
        (lambda lines: lines.__setitem__(12, " ".join(lines[12].split()[:-1])), r"line 13: 35 values, expected 36"),
        (lambda lines: lines.__setitem__(20, ""), r"line 21: the power coefficient table ends after 8 rows"),
        (lambda lines: lines.__setitem__(70, "# nothing here"), r"no comment line containing 'torque coefficient'"),
    ],
)
def test_malformed_file_names_file_and_line(tmp_path, mutate, message):
    lines = resources.files("wtmrc").joinpath("data", "Cp_Ct_Cq.NREL5MW.txt").read_text().splitlines()
    mutate(lines)
    path = tmp_path / "bad.txt"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(ValueError, match=message) as info:
        RotorPerformance.from_file(path)
    assert "bad.txt" in str(info.value)


# -- aerodynamics and steady state ---------------------------------------------------------


def test_rotor_torque_partials_match_finite_differences(aero):
    v, w, b = 17.3, 1.21, math.radians(13.0)
    T, d_v, d_w, d_b = aero.rotor_torque_partials(v, w, b)
    assert T == pytest.approx(aero.rotor_torque(v, w, b))
    for value, f, x, h in (
        (d_v, lambda s: aero.rotor_torque(s, w, b), v, 1e-4),
        (d_w, lambda s: aero.rotor_torque(v, s, b), w, 1e-6),
        (d_b, lambda s: aero.rotor_torque(v, w, s), b, 1e-6),
    ):
        assert value == pytest.approx((f(x + h) - f(x - h)) / (2 * h), rel=1e-6)


def test_steady_state_balances_rated_torque(aero):
    p = aero.params
    for op in full_load_operating_points(aero, [12, 16, 25]):
        assert op.rotor_speed == p.omega_r_rated
        assert op.generator_torque == p.T_g_rated
        assert op.rotor_torque == pytest.approx(p.n_G * p.T_g_rated, rel=1e-10)
        assert op.electrical_power == pytest.approx(p.P_el_rated, rel=2e-4)
        assert op.dTr_dpitch < 0 and op.dTr_drotor_speed < 0 and op.dTr_dwind > 0


def test_steady_state_pitch_against_the_nrel_report(aero):
    """Jonkman et al. (2009), NREL/TP-500-38060, Table 7-2: steady-state pitch in region 3.

    The static table reproduces the report's pitch within about 0.5 deg from 12 to 25 m/s.
    """
    for row in report_steady_state():
        if row["wind_speed"] < 12:
            continue
        op = steady_state(aero, row["wind_speed"])
        assert abs(op.pitch_deg - row["pitch_deg"]) < 0.5, row


def test_pitch_sensitivity_is_smaller_than_the_reports_frozen_wake_value(aero):
    """Report Table 7-2 (frozen-wake linearisation) against the static table: 15 to 60 % smaller."""
    for row in report_steady_state():
        if row["wind_speed"] < 12:
            continue
        op = steady_state(aero, row["wind_speed"])
        ratio = op.dTr_dpitch * op.rotor_speed / row["dP_dpitch"]
        assert 0.4 < ratio < 0.85, (row["wind_speed"], ratio)


def test_full_load_region_starts_near_rated_wind_speed(aero):
    lo, hi = full_load_range(aero)
    assert hi == 25.0
    assert lo == pytest.approx(rated_wind_speed(aero))
    assert 11.4 < lo < 11.5  # the table's lower c_P,max moves rated wind speed up slightly


@pytest.mark.parametrize("v", [10.0, 11.4, 25.5, float("nan")])
def test_steady_state_outside_full_load_region_is_refused(aero, v):
    with pytest.raises(ValueError, match="wind_speed"):
        steady_state(aero, v)


def test_power_curve_is_monotonic_and_reaches_rated_power(aero):
    pc = power_curve(aero)
    p = aero.params
    assert pc.wind_speed[0] == p.v_cut_in and pc.wind_speed[-1] == p.v_cut_out
    assert np.all(np.diff(pc.electrical_power) >= -1e-6)
    full = pc.region == 3
    assert np.allclose(pc.electrical_power[full], p.eta_el * p.T_g_rated * p.n_G * p.omega_r_rated)
    assert np.all(pc.pitch[~full] == p.beta_min)
    assert np.all(pc.rotor_speed <= p.omega_r_rated + 1e-12)
    assert pc.rotor_speed[0] == pytest.approx(6.9 * RPM)
