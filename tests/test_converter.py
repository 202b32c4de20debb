"""Tests of the full-converter model (wtmrc.plant.converter), the grid voltage and the electrical grid treatment."""

from __future__ import annotations

import math

import numpy as np
import pytest
from _sim_helpers import lqr_gains

from wtmrc.control.mrc_controller import MRCPDCController
from wtmrc.control.pi import PIBaseline
from wtmrc.plant.converter import ConverterParameters, simulate_converter
from wtmrc.plant.turbine import nrel5mw
from wtmrc.sim.inputs import ElectricalGrid, GridFault, VoltageProfile
from wtmrc.sim.simulator import COLUMNS, ELECTRICAL_COLUMNS, simulate

P = nrel5mw()
CONV = ConverterParameters.for_turbine(P)
RATED = dict(omega_g=P.omega_g_rated, T_set=P.T_g_rated, eta_el=P.eta_el)


def _run(conv=CONV, voltage=None, duration=1.5, dt=0.01, **kw):
    voltage = VoltageProfile.dip(0.5, 0.15) if voltage is None else voltage
    return simulate_converter(conv, voltage, duration=duration, dt=dt, **{**RATED, **kw})


def _balance_from_records(out, conv, i0, i1):
    """Energies over samples ``i0 .. i1`` from the recorded powers (trapezoid) and the DC-link voltage."""
    t = out["time"][i0:i1 + 1]
    e = {k: float(np.trapezoid(out[k][i0:i1 + 1], t))
         for k in ("generator_power", "chopper_power", "grid_active_power")}
    v0, v1 = out["dc_link_voltage"][i0], out["dc_link_voltage"][i1]
    e["dc"] = 0.5 * conv.C_dc * (v1 * v1 - v0 * v0)
    return e


# ------------------------------------------------------------------ the model alone
def test_rated_steady_state_balances():
    """Generator power = grid power + losses, the DC link at its set point, no chopper, no reactive current."""
    out = _run(voltage=VoltageProfile(), duration=2.0)
    P_mech = P.T_g_rated * P.omega_g_rated
    losses = (1.0 - P.eta_el) * P_mech
    np.testing.assert_allclose(out["grid_active_power"] + losses, P_mech, rtol=1e-12)
    np.testing.assert_allclose(out["generator_torque"], P.T_g_rated, rtol=1e-12)
    np.testing.assert_allclose(out["dc_link_voltage"], CONV.v_dc_ref, rtol=1e-12)
    assert np.all(out["chopper_power"] == 0.0) and np.all(out["grid_reactive_current"] == 0.0)
    # the NREL 5 MW's rated electrical power (Jonkman et al. 2009, NREL/TP-500-38060, Table 1-1: 5 MW)
    assert out["grid_active_power"][-1] == pytest.approx(5.0e6, rel=1e-6)


@pytest.mark.parametrize("chopper", [1.1, 0.3, 0.0])
@pytest.mark.parametrize("residual", [0.0, 0.2])
def test_dip_energy_balance_closes(chopper, residual):
    """Over the dip and its recovery: generator energy = chopper's + grid's + DC link's, to 1 %, from the records."""
    conv = ConverterParameters.for_turbine(P, P_ch_max=chopper * P.P_el_rated)
    out = _run(conv, VoltageProfile.dip(0.5, 0.15, residual=residual), duration=1.5, dt=0.002)
    i0, i1 = 240, 500  # 0.48 s .. 1.0 s: the dip (0.5 .. 0.65 s) and the recovery
    e = _balance_from_records(out, conv, i0, i1)
    rest = e["chopper_power"] + e["grid_active_power"] + e["dc"]
    assert rest == pytest.approx(e["generator_power"], rel=0.01)
    # the model's own energy integrals close to rounding
    d = {k: out[k][i1] - out[k][i0] for k in ("e_gen", "e_ch", "e_grid", "e_dc")}
    assert d["e_ch"] + d["e_grid"] + d["e_dc"] == pytest.approx(d["e_gen"], rel=1e-9)
    # the DC link stays within its limits
    assert CONV.v_dc_min <= out["dc_link_voltage"].min() and out["dc_link_voltage"].max() <= CONV.v_dc_max


def test_full_chopper_keeps_the_torque_and_no_chopper_removes_it():
    full = _run()
    none = _run(ConverterParameters.for_turbine(P, P_ch_max=0.0))
    dip = (full["time"] >= 0.53) & (full["time"] < 0.65)
    np.testing.assert_allclose(full["generator_torque"][dip], P.T_g_rated, rtol=1e-9)
    assert full["chopper_power"][dip].min() > 0.99 * P.P_el_rated
    assert np.all(none["generator_torque"][dip] < 0.01 * P.T_g_rated)
    assert np.all(none["chopper_power"] == 0.0)


@pytest.mark.parametrize("K", [2.0, 4.0])
@pytest.mark.parametrize("residual", [0.0, 0.2, 0.5, 0.75, 0.85, 0.95])
def test_reactive_current_follows_the_k_factor_rule(K, residual):
    conv = ConverterParameters.for_turbine(P, K=K)
    out = _run(conv, VoltageProfile.dip(0.5, 0.5, residual=residual), duration=1.2)
    dv = 1.0 - residual
    expected = 0.0 if dv <= conv.dead_band else min(K * dv, conv.I_q_max)
    i_end = int(round(0.99 / 0.01))  # 0.49 s into the dip: the 20 ms current lag has settled
    assert out["grid_reactive_current"][i_end] == pytest.approx(expected, abs=1e-6)
    # within the limits all the time; the active current gives way (reactive-current priority)
    i_q = out["grid_reactive_current"]
    i_p = out["grid_active_power"] / (conv.S_b * np.maximum(out["grid_voltage"], conv.V_floor))
    assert i_q.max() <= conv.I_q_max + 1e-12
    assert np.all(np.hypot(i_p, i_q) <= conv.I_max + 1e-9)


@pytest.mark.parametrize("rr_ip", [1.0, 10.0])
def test_active_current_recovers_at_its_ramp_rate(rr_ip):
    """The rate limit acts on the active current itself (REGC_A's rrpwr, IEC's dipmax), and it binds."""
    conv = ConverterParameters.for_turbine(P, rr_ip=rr_ip)
    out = _run(conv, duration=2.5, dt=0.002)
    after = (out["time"] >= 0.65) & (out["time"] < 2.0)
    i_p = out["grid_active_power"][after] / conv.S_b
    slope = np.diff(i_p) / 0.002
    assert slope.max() <= rr_ip * (1.0 + 1e-9)
    assert slope.max() >= 0.99 * rr_ip  # the lag alone would rise faster: the limit is what holds it back
    # during the dip at 0 p.u. the active current sits at what the reactive current leaves, sqrt(I_max^2 -
    # I_q_max^2) (no power flows at 0 p.u.); from there it ramps to 90 % of rated power at rr_ip
    ip_dip = math.sqrt(conv.I_max ** 2 - conv.I_q_max ** 2)
    assert out["grid_reactive_current"][(out["time"] > 0.6) & (out["time"] < 0.65)] == pytest.approx(conv.I_q_max,
                                                                                                   abs=0.01)
    back = out["time"][(out["time"] > 0.65) & (out["grid_active_power"] >= 0.9 * P.P_el_rated)][0] - 0.65
    ramp = (0.9 - ip_dip) / rr_ip
    assert ramp <= back < ramp + 0.05


@pytest.mark.parametrize("residual", [0.0, 0.5, 0.75, 0.85])
def test_dead_band_offset_is_reec_a_continuous_rule(residual):
    """With ``dead_band_offset`` the injection starts from 0 at the band's edge: K (dV - dead band)."""
    conv = ConverterParameters.for_turbine(P, dead_band_offset=True)
    out = _run(conv, VoltageProfile.dip(0.5, 0.5, residual=residual), duration=1.2)
    dv = 1.0 - residual
    expected = 0.0 if dv <= conv.dead_band else min(conv.K * (dv - conv.dead_band), conv.I_q_max)
    assert out["grid_reactive_current"][99] == pytest.approx(expected, abs=1e-6)
    with pytest.raises(TypeError, match="dead_band_offset must be a bool"):
        ConverterParameters(dead_band_offset=1)


def test_parameters_are_checked():
    with pytest.raises(ValueError, match="tau_gen"):
        ConverterParameters(tau_gen=0.0)
    with pytest.raises(ValueError, match="must increase"):
        ConverterParameters(v_ch_on=1000.0, v_dc_ref=1100.0)
    with pytest.raises(ValueError, match="I_q_max must not exceed I_max"):
        ConverterParameters(I_q_max=1.2, I_max=1.1)
    with pytest.raises(ValueError, match="dead band"):
        _run(voltage=VoltageProfile((0.0,), (0.5,)))
    with pytest.raises(ValueError, match="active current"):
        _run(T_set=2.0 * P.T_g_rated)


# ------------------------------------------------------------------ the grid voltage
def test_voltage_profile():
    v = VoltageProfile.dip(2.0, 0.15)
    np.testing.assert_array_equal(v.sample([0.0, 1.999, 2.0, 2.149, 2.15, 5.0]), [1, 1, 0, 0, 1, 1])
    g = VoltageProfile.dip(2.0, 0.15, residual=0.2, recovery=1.35, recovered=0.9)
    assert g.at(2.1) == 0.2 and g.at(2.15) == pytest.approx(0.2) and g.at(3.5 - 1e-9) == pytest.approx(0.9)
    assert g.at(2.15 + 0.675) == pytest.approx(0.55) and g.at(3.6) == 1.0
    with pytest.raises(ValueError, match="must not decrease"):
        VoltageProfile((1.0, 0.5), (1.0, 1.0))
    with pytest.raises(ValueError, match=">= 0 p.u."):
        VoltageProfile((0.0,), (-0.1,))
    with pytest.raises(ValueError, match="after 0 s"):
        VoltageProfile.dip(0.0, 0.1)
    with pytest.raises(TypeError, match="VoltageProfile"):
        ElectricalGrid(voltage=1.0)


# ------------------------------------------------------------------ the electrical grid in the simulator
@pytest.fixture(scope="module")
def controller():
    return MRCPDCController(lqr_gains(), coordinates="deviation")


def test_nominal_grid_holds_the_steady_state(controller):
    r = simulate(controller, 16.0, duration=3.0, grid=ElectricalGrid())
    assert r.columns == COLUMNS + ELECTRICAL_COLUMNS
    np.testing.assert_allclose(r.rotor_speed, r.rotor_speed[0], rtol=1e-9)
    np.testing.assert_allclose(r.generator_torque, r.generator_torque_setpoint, rtol=1e-9)
    np.testing.assert_allclose(r.grid_active_power, r.electrical_power, rtol=1e-9)
    assert simulate(controller, 16.0, duration=1.0).columns == COLUMNS


def test_electrical_fault_ride_through(controller):
    """Without a chopper the converter removes the torque; the energy balance closes; the run ends."""
    grid = ElectricalGrid(VoltageProfile.dip(1.0, 0.15), ConverterParameters.for_turbine(P, P_ch_max=0.0))
    r = simulate(controller, 16.0, duration=4.0, grid=grid, output_dt=0.01)
    assert not r.diverged
    inside = (r.time >= 1.04) & (r.time < 1.15)
    assert r.generator_torque[inside].max() < 0.01 * P.T_g_rated
    assert r.generator_torque_setpoint[inside].min() > 0.9 * P.T_g_rated  # the controller's set point stays
    assert r.rotor_speed.max() > 1.005 * r.rotor_speed[0]
    conv = grid.converter_for(P)
    assert conv.v_dc_min <= r.dc_link_voltage.min() and r.dc_link_voltage.max() <= conv.v_dc_max
    v0, v1 = r.dc_link_voltage[0], r.dc_link_voltage[-1]
    dc = 0.5 * conv.C_dc * (v1 * v1 - v0 * v0)
    assert r.chopper_energy[-1] + r.grid_energy[-1] + dc == pytest.approx(r.generator_energy[-1], rel=1e-9)
    # and from the recorded powers
    e_gen = np.trapezoid(r.electrical_power, r.time)
    assert np.trapezoid(r.grid_active_power, r.time) + dc == pytest.approx(e_gen, rel=0.01)


def test_electrical_grid_compiled_equals_python_twin():
    class PythonPI(PIBaseline):
        pass

    pi = PIBaseline.tuned(P)
    grid = ElectricalGrid(VoltageProfile.dip(0.5, 0.15, residual=0.2, recovery=0.5, recovered=0.9),
                          ConverterParameters.for_turbine(P, P_ch_max=0.3 * P.P_el_rated))
    a = simulate(pi, 14.0, duration=2.0, grid=grid)
    b = simulate(PythonPI(pi.schedule, P), 14.0, duration=2.0, grid=grid)
    for name in a.columns:
        np.testing.assert_allclose(a[name], b[name], rtol=1e-9, atol=1e-6, err_msg=name)


def test_electrical_grid_is_checked(controller):
    with pytest.raises(ValueError, match="exclude each other"):
        simulate(controller, 16.0, duration=1.0, grid=ElectricalGrid(), grid_faults=(GridFault(0.5, 0.6),))
    with pytest.raises(TypeError, match="ElectricalGrid"):
        simulate(controller, 16.0, duration=1.0, grid="electrical")
    assert math.isfinite(CONV.E_ref)


# ------------------------------------------------------------------ the frt scenario and the command line
def test_frt_on_the_electrical_grid_and_its_checks():
    from wtmrc.study import scenarios

    r = scenarios.frt(controller="pi", grid="electrical", duration=4.0,
                      converter=ConverterParameters.for_turbine(P, P_ch_max=0.0))
    assert not r.diverged and r.columns == COLUMNS + ELECTRICAL_COLUMNS
    assert np.all(r.generator_torque_ref == P.T_g_rated)  # the reference channel is not used
    inside = (r.time >= 2.04) & (r.time < 2.15)
    assert np.all(r.grid_voltage[inside] == 0.0) and r.generator_torque[inside].max() < 0.01 * P.T_g_rated
    with pytest.raises(ValueError, match="grid must be one of"):
        scenarios.frt(grid="ac")
    with pytest.raises(ValueError, match="apply to grid='electrical' only"):
        scenarios.frt(converter=CONV)
    with pytest.raises(ValueError, match="fault_mode applies to grid='emulation' only"):
        scenarios.frt(grid="electrical", fault_mode="remove-torque")


def test_simulate_frt_electrical_writes_the_converter_columns(tmp_path, capsys):
    import csv

    from wtmrc.cli import main

    out = tmp_path / "frt.csv"
    assert main(["simulate", "frt", "--grid", "electrical", "--wind", "12", "--controller", "pi",
                 "--duration", "3", "--out", str(out)]) == 0
    with open(out, newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert list(rows[0]) == list(COLUMNS + ELECTRICAL_COLUMNS)
    V = np.array([float(r["grid_voltage"]) for r in rows])
    assert V.min() == 0.0 and V[0] == 1.0
    assert float(rows[0]["dc_link_voltage"]) == pytest.approx(CONV.v_dc_ref)
    assert max(float(r["chopper_power"]) for r in rows) > 0.9 * P.P_el_rated  # the default full-power chopper
    assert max(float(r["grid_reactive_current"]) for r in rows) == pytest.approx(CONV.I_q_max, abs=0.01)
    assert main(["simulate", "gust", "--grid", "electrical", "--out", str(tmp_path / "g.csv")]) == 2
    assert "applies to the frt scenario only" in capsys.readouterr().err
    assert main(["simulate", "frt", "--grid", "dc", "--out", str(tmp_path / "g.csv")]) == 2
