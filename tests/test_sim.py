"""Tests of wtmrc.sim: closed-loop simulation, controller adapter, limits, divergence, CSV."""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest
from _sim_helpers import FakeMRC, lqr_gains
from scipy.interpolate import RectBivariateSpline

from wtmrc.exceptions import SimulationDiverged
from wtmrc.design.mrc import first_order_reference
from wtmrc.sim.simulator import COLUMNS, operating_point, simulate
from wtmrc.control.protocol import Controller
from wtmrc.sim.inputs import GridFault, References, Steps
from wtmrc.control.mrc_controller import MRCPDCController
from wtmrc.plant.cq_table import PiecewiseBicubic
from wtmrc.plant.turbine import Aerodynamics, RotorPerformance, nrel5mw, steady_state
from wtmrc.plant.wind import WindSeries, extreme_operating_gust, step_wind, turbulent_wind

P = nrel5mw()
AERO = Aerodynamics(P)


@pytest.fixture(scope="module")
def gains():
    return lqr_gains()


@pytest.fixture(scope="module")
def controller(gains):
    return MRCPDCController(gains, coordinates="deviation")


# ------------------------------------------------------------------ fast bicubic
def test_piecewise_bicubic_equals_the_spline():
    perf = RotorPerformance.nrel5mw()
    fast = PiecewiseBicubic(perf.tsr, perf.pitch, perf.cq)
    spline = RectBivariateSpline(perf.tsr, perf.pitch, perf.cq, kx=3, ky=3, s=0)
    rng = np.random.default_rng(0)
    x = rng.uniform(perf.tsr[0], perf.tsr[-1], 2000)
    y = rng.uniform(perf.pitch[0], perf.pitch[-1], 2000)
    # include grid points, knots and the table's corners
    x = np.concatenate([x, perf.tsr, np.full(perf.pitch.size, perf.tsr[-1]), [perf.tsr[0]]])
    y = np.concatenate([y, np.full(perf.tsr.size, perf.pitch[0]), perf.pitch, [perf.pitch[-1]]])
    ours = np.array([fast(a, b) for a, b in zip(x.tolist(), y.tolist())])
    ref = spline.ev(x, y)
    assert np.max(np.abs(ours - ref)) < 1e-12 * np.max(np.abs(ref))
    # the spline interpolates the table
    assert fast(float(perf.tsr[5]), float(perf.pitch[7])) == pytest.approx(perf.cq[5, 7], abs=1e-13)


def test_piecewise_bicubic_refuses_points_outside():
    perf = RotorPerformance.nrel5mw()
    fast = PiecewiseBicubic(perf.tsr, perf.pitch, perf.cq)
    with pytest.raises(ValueError, match=r"tip-speed ratio .*, pitch .* rad lies outside the rotor-performance table"):
        fast(1.9, 0.0)
    with pytest.raises(ValueError, match=r"tip-speed ratio .*, pitch .* rad lies outside the rotor-performance table"):
        fast(7.0, math.radians(31.0))


# ------------------------------------------------------------------ operating points
def test_operating_point_generalises_steady_state():
    for v in (12.0, 16.0, 24.0):
        ours = operating_point(AERO, v)
        ref = steady_state(AERO, v)
        assert ours.pitch == pytest.approx(ref.pitch, abs=1e-10)
        assert ours.rotor_torque == pytest.approx(P.n_G * P.T_g_rated, rel=1e-10)
    half = operating_point(AERO, 16.0, 0.5 * P.omega_r_rated, P.T_g_rated)
    assert AERO.rotor_torque(16.0, half.rotor_speed, half.pitch) == pytest.approx(P.n_G * P.T_g_rated, rel=1e-10)
    assert half.dTr_dpitch < 0  # feathering flank


def test_operating_point_below_rated_is_refused():
    with pytest.raises(ValueError, match="too low"):
        operating_point(AERO, 10.0)
    with pytest.raises(ValueError, match="outside the rotor-performance table"):
        operating_point(AERO, 3.0)


# ------------------------------------------------------------------ adapter
def test_controller_protocol_is_fulfilled(controller):
    assert isinstance(controller, Controller)
    assert controller.state_names == ("omega_r_ref", "T_g_ref", "x_I_omega_r", "x_I_T_g")


@pytest.mark.parametrize("coordinates", ["absolute", "deviation"])
@pytest.mark.parametrize("z0", [13.3, 16.0, 30.0])
def test_bumpless_start(gains, coordinates, z0):
    ctrl = MRCPDCController(gains, coordinates=coordinates)
    v = min(z0, 24.0)
    op = operating_point(AERO, v)
    x0 = [op.rotor_speed, op.rotor_speed * P.n_G, op.generator_torque / (P.k_S * P.n_G), op.generator_torque]
    w0 = (P.omega_r_rated, P.T_g_rated)
    xc0 = ctrl.initial_state(x0, (op.pitch, op.generator_torque), z0, w0)
    u = ctrl.command(0.0, xc0, x0, z0, w0)
    assert u[0] == pytest.approx(op.pitch, abs=1e-9)
    assert u[1] == pytest.approx(op.generator_torque, rel=1e-9)
    d = ctrl.derivatives(0.0, xc0, x0, z0, w0, u, u)
    assert np.max(np.abs(d[:2] / np.array(w0))) < 1e-12 and np.max(np.abs(d[2:] / np.array(w0))) < 1e-12


def test_gain_blending_saturates_outside_the_rules(gains):
    ctrl = MRCPDCController(gains)
    np.testing.assert_array_equal(ctrl.gain(5.0), gains.K[0])
    np.testing.assert_array_equal(ctrl.gain(40.0), gains.K[-1])
    np.testing.assert_allclose(ctrl.gain(13.0), 0.5 * (gains.K[0] + gains.K[1]))


def test_adapter_validates_its_input(gains):
    with pytest.raises(ValueError, match="mrc.K must have shape"):
        MRCPDCController(FakeMRC(gains.rules, gains.K[:, :, :7], gains.reference))
    with pytest.raises(TypeError, match="reference must be a ReferenceModel"):
        MRCPDCController(FakeMRC(gains.rules, gains.K, None))
    with pytest.raises(ValueError, match="strictly increasing"):
        MRCPDCController(FakeMRC(gains.rules[::-1], gains.K, gains.reference))
    with pytest.raises(ValueError, match="2 inputs and 2 outputs"):
        MRCPDCController(FakeMRC(gains.rules, gains.K[:, :, :7], first_order_reference(4.0)))
    with pytest.raises(ValueError, match="coordinates"):
        MRCPDCController(gains, coordinates="polar")
    bad = gains.K.copy()
    bad[:, :, 6:] = 0.0
    with pytest.raises(ValueError, match="singular"):
        simulate(MRCPDCController(FakeMRC(gains.rules, bad, gains.reference)), 16.0, duration=1.0)


# ------------------------------------------------------------------ steady state
@pytest.mark.parametrize("coordinates", ["absolute", "deviation"])
@pytest.mark.parametrize("v", [12.5, 16.0, 21.3])
def test_constant_wind_holds_the_steady_state(gains, coordinates, v):
    r = simulate(MRCPDCController(gains, coordinates=coordinates), v, duration=20.0)
    op = operating_point(AERO, v)
    assert not r.diverged and r.message == "ok"
    assert np.max(np.abs(r.rotor_speed / op.rotor_speed - 1)) < 1e-9
    assert np.max(np.abs(r.generator_torque / op.generator_torque - 1)) < 1e-9
    assert np.max(np.abs(r.pitch_deg - op.pitch_deg)) < 1e-7
    assert np.max(np.abs(r.premise - v)) < 1e-12
    assert np.allclose(r.electrical_power, P.eta_el * op.generator_torque * op.generator_speed, rtol=1e-9)
    assert np.allclose(r.shaft_torque, P.n_G * op.generator_torque, rtol=1e-8)
    assert r.time[-1] == pytest.approx(20.0) and np.allclose(np.diff(r.time), 0.02)


# ------------------------------------------------------------------ limits
def test_pitch_rate_limit_and_lower_bound(controller):
    wind = extreme_operating_gust(12.0, t_start=2.0, duration=20.0)
    r = simulate(controller, wind, output_dt=0.01)
    assert not r.diverged
    rate = np.diff(r.pitch_deg) / np.diff(r.time)
    assert np.max(np.abs(rate)) <= 8.0 + 1e-9
    assert r.pitch_deg.min() >= 0.0
    assert r.pitch_deg.min() == 0.0 and r.pitch_command_deg.min() < 0.0  # the limit was active


def test_torque_limits_and_rate_limit(controller):
    refs = References.per_unit(P, 1.0, Steps(1.0, (1.0, 4.0), (0.3, 1.1)))
    r = simulate(controller, 16.0, duration=8.0, references=refs, output_dt=0.01)
    assert r.generator_torque.min() >= 0.0 and r.generator_torque.max() <= P.T_g_max
    assert r.generator_torque_demand.min() >= 0.0 and r.generator_torque_demand.max() <= P.T_g_max
    rate = np.diff(r.generator_torque_demand) / 0.01
    assert np.max(np.abs(rate)) <= P.T_g_rate_max * (1 + 1e-9)
    assert np.max(np.abs(rate)) == pytest.approx(P.T_g_rate_max)  # the limit was active


def test_grid_fault_lifts_the_torque_limits(gains):
    ctrl = MRCPDCController(gains.with_reference_time_constants(tau_T_g=0.025), coordinates="deviation")
    refs = References.per_unit(P, 1.0, Steps(1.0, (1.0, 1.15), (0.0, 1.0)))
    lifted = simulate(ctrl, 16.0, duration=3.0, references=refs, grid_faults=[GridFault(1.0, 1.15)], output_dt=0.01)
    kept = simulate(ctrl, 16.0, duration=3.0, references=refs,
                    grid_faults=[GridFault(1.0, 1.15, mode="keep-limits")], output_dt=0.01)
    inside = (lifted.time >= 1.0) & (lifted.time < 1.15)
    assert np.max(np.abs(np.diff(lifted.generator_torque_demand[inside]))) > 10 * P.T_g_rate_max * 0.01
    assert lifted.generator_torque.min() >= 0.0
    assert lifted.generator_torque.min() < kept.generator_torque.min() - 0.1 * P.T_g_rated
    # the turbine's rate limit allows only 0.05 p.u. in 150 ms
    assert kept.generator_torque[inside].min() > 0.94 * P.T_g_rated


def test_step_halving_changes_little(gains):
    ctrl = MRCPDCController(gains.with_reference_time_constants(tau_T_g=0.025), coordinates="deviation")
    refs = References.per_unit(P, 1.0, Steps(1.0, (1.0, 1.15), (0.0, 1.0)))
    kw = dict(duration=4.0, references=refs, grid_faults=[GridFault(1.0, 1.15)], output_dt=0.02)
    a = simulate(ctrl, 16.0, dt=0.01, **kw)
    b = simulate(ctrl, 16.0, dt=0.005, **kw)
    assert np.max(np.abs(a.generator_torque - b.generator_torque)) / P.T_g_rated < 0.01
    assert np.max(np.abs(a.rotor_speed - b.rotor_speed)) / P.omega_r_rated < 2e-3


def test_anti_windup_option_stops_the_integrator(gains):
    wind = extreme_operating_gust(12.0, t_start=2.0, duration=20.0)
    plain = simulate(MRCPDCController(gains, coordinates="deviation"), wind)
    aw = simulate(MRCPDCController(gains, coordinates="deviation", anti_windup=True), wind)
    # while the pitch sits at 0 deg the plain integrator winds the command further below 0
    assert aw.pitch_command_deg.min() > plain.pitch_command_deg.min()


# ------------------------------------------------------------------ divergence
class _Unstable:
    """Holds the pitch at its initial value and the torque at zero: the rotor runs away."""

    state_names = ()

    def initial_state(self, x_plant0, u0, z0, refs0):
        self.beta0 = u0[0]
        return []

    def command(self, t, xc, x_plant, z, refs):
        return (self.beta0, 0.0 if t > 1.0 else refs[1])

    def derivatives(self, t, xc, x_plant, z, refs, u_cmd, u_applied):
        return []

    def reference_output(self, t, xc, refs):
        return refs


def test_divergence_is_reported_with_time_and_state():
    r = simulate(_Unstable(), 16.0, duration=60.0)
    assert r.diverged and 1.0 < r.diverged_at < 60.0
    assert "rotor speed" in r.message and "t = " in r.message and "1.3" in r.message
    assert r.final_state["omega_r"] > 1.3 * P.omega_r_rated
    assert r.time[-1] <= r.diverged_at
    with pytest.raises(SimulationDiverged, match="rotor speed") as info:
        simulate(_Unstable(), 16.0, duration=60.0, raise_on_divergence=True)
    assert info.value.result.diverged


def test_leaving_the_table_is_a_divergence():
    class Feather(_Unstable):
        def command(self, t, xc, x_plant, z, refs):
            return (math.radians(60.0), refs[1])

    r = simulate(Feather(), 16.0, duration=20.0)
    assert r.diverged and "rotor-performance table" in r.message and "pitch 30" in r.message


@pytest.mark.parametrize("output_dt", [0.01, 0.02, 0.05])
def test_pitch_leaving_the_table_at_a_recorded_step_is_a_divergence(output_dt):
    # issue 10, item 1: record() evaluated c_Q at a pitch beyond the table and raised a raw
    # ValueError whenever the crossing fell on a recorded step (always, with output_dt = dt)
    class Feather(_Unstable):
        def command(self, t, xc, x_plant, z, refs):
            return (math.radians(60.0), refs[1])

    r = simulate(Feather(), 16.0, duration=20.0, output_dt=output_dt)
    assert r.diverged and r.diverged_at is not None and 2.0 < r.diverged_at < 3.0
    assert "pitch 30.0" in r.message and "outside the table's -5 .. 30 deg" in r.message
    assert "tip-speed ratio" not in r.message  # only the quantity that left is named
    assert r.final_state["pitch"] > math.radians(30.0)
    assert r.time[-1] == pytest.approx(r.diverged_at) and math.isnan(r.rotor_torque[-1])


def test_tip_speed_ratio_leaving_the_table_names_the_ratio():
    # a wind step to 2 m/s drives the tip-speed ratio beyond the table's 14.5 at once
    wind = WindSeries([0.0, 1.0, 1.001, 5.0], [16.0, 16.0, 2.0, 2.0])
    r = simulate(_Unstable(), wind, duration=5.0, output_dt=0.01)
    assert r.diverged and "tip-speed ratio" in r.message and "outside the table's 2 .. 14.5" in r.message


def test_leaving_the_table_at_the_last_step_is_still_a_divergence():
    class Feather(_Unstable):
        def command(self, t, xc, x_plant, z, refs):
            return (math.radians(60.0), refs[1])

    # the pitch passes 30 deg at the step t = 2.25 s (not a recorded one with output_dt = 0.02):
    # a run ending there used to stop without evaluating that step
    r = simulate(Feather(), 16.0, duration=2.25, output_dt=0.02)
    assert r.diverged and r.diverged_at == pytest.approx(2.25) and "pitch 30.05 deg" in r.message
    assert r.time[-1] == pytest.approx(2.25)  # the step where it left is recorded


def test_beta_max_below_the_initial_pitch_is_refused():
    # issue 10, item 9: the pitch jumped from 12 deg to beta_max at t = 0, ignoring the rate limit
    with pytest.raises(ValueError, match=r"beta_max = 0.1 rad \(5.73 deg\) lies below the pitch of the initial "
                                         r"steady state, .* \(11.97 deg\) at 16 m/s"):
        simulate(_Unstable(), 16.0, duration=5.0, beta_max=0.1)
    r = simulate(_Unstable(), 16.0, duration=1.0, beta_max=math.radians(13.0))  # above it: runs
    assert not r.diverged and max(r.pitch_deg) <= 13.0


def test_sizes_are_checked_before_anything_is_allocated():
    # issue 10, item 5: simulate --duration 1e9 allocated a 74.5 GiB array
    with pytest.raises(ValueError, match=r"too many simulation steps: duration / dt = 1e\+09 s / 0.01 s"):
        simulate(_Unstable(), 16.0, duration=1e9)
    with pytest.raises(ValueError, match="output_dt must not exceed duration = 5 s"):
        simulate(_Unstable(), 16.0, duration=5.0, output_dt=100.0)


def test_non_finite_command_is_a_divergence():
    class Nan(_Unstable):
        def command(self, t, xc, x_plant, z, refs):
            return (math.nan, refs[1]) if t > 0.5 else (self.beta0, refs[1])

    r = simulate(Nan(), 16.0, duration=2.0)
    assert r.diverged and "non-finite" in r.message and r.diverged_at == pytest.approx(0.51)


# ------------------------------------------------------------------ inputs and errors
def test_wind_series_input(controller):
    wind = step_wind([16.0, 17.0], [1.0], duration=5.0)
    r = simulate(controller, wind)
    assert r.time[-1] == pytest.approx(5.0) and not r.diverged
    assert r.wind_speed[-1] == 17.0 and 16.0 < r.premise[-1] < 17.0


@pytest.mark.parametrize(
    "kwargs, error, match",
    [
        (dict(duration=-1.0), ValueError, "duration must be > 0"),
        (dict(duration=5.0, dt=-0.01), ValueError, "dt must be > 0"),
        (dict(duration=5.0, dt=0.1), ValueError, "dt must be <= 0.05"),
        (dict(duration=5.0, output_dt=0.015), ValueError, "multiple of dt"),
        (dict(duration=5.0, tau_premise=0.0), ValueError, "tau_premise must be > 0"),
        (dict(duration=5.0, references="rated"), TypeError, "references must be a References"),
        (dict(duration=5.0, grid_faults=[(1, 2)]), TypeError, "GridFault"),
        (dict(), ValueError, "duration is required"),
    ],
)
def test_bad_arguments(controller, kwargs, error, match):
    with pytest.raises(error, match=match):
        simulate(controller, 16.0, **kwargs)


def test_bad_wind_and_controller(controller):
    with pytest.raises(ValueError, match="too low"):
        simulate(controller, 9.0, duration=1.0)
    with pytest.raises(TypeError, match="wind must be a WindSeries or a wind speed in m/s"):
        simulate(controller, "16", duration=1.0)
    with pytest.raises(ValueError, match="wind must be > 0"):
        simulate(controller, -3.0, duration=1.0)
    with pytest.raises(TypeError, match="Controller protocol"):
        simulate(object(), 16.0, duration=1.0)
    with pytest.raises(ValueError, match="finite"):
        WindSeries([0.0, 1.0], [16.0, math.nan])


def test_steps_and_references_validation():
    s = Steps(1.0, (1.0, 2.0), (0.5, 0.7))
    assert [s.at(t) for t in (0.0, 1.0, 1.5, 2.0, 9.0)] == [1.0, 0.5, 0.5, 0.7, 0.7]
    with pytest.raises(ValueError, match="strictly increasing"):
        Steps(1.0, (2.0, 1.0), (0.5, 0.7))
    with pytest.raises(ValueError, match=">= 0"):
        Steps(1.0, (-1.0,), (0.5,))
    with pytest.raises(ValueError, match="same length"):
        Steps(1.0, (1.0,), (0.5, 0.7))
    with pytest.raises(ValueError, match="> 0 rad/s"):
        References.per_unit(P, Steps(1.0, (1.0,), (0.0,)))
    with pytest.raises(ValueError, match="must end after"):
        GridFault(2.0, 1.0)


# ------------------------------------------------------------------ output
def test_csv_output(controller, tmp_path):
    r = simulate(controller, 16.0, duration=1.0, output_dt=0.1)
    path = tmp_path / "run.csv"
    r.to_csv(path)
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    assert tuple(rows[0]) == COLUMNS
    for name in ("time", "wind_speed", "premise", "rotor_speed", "generator_speed", "torsion_angle",
                 "generator_torque", "generator_torque_ref", "rotor_speed_ref", "pitch_deg", "shaft_torque",
                 "electrical_power"):
        assert name in rows[0]
    assert len(rows) == 1 + 11
    back = np.array(rows[1:], dtype=float)
    np.testing.assert_array_equal(back[:, COLUMNS.index("rotor_speed")], r.rotor_speed)
    assert r["pitch_deg"] is r.pitch_deg and len(r) == 11
    with pytest.raises(KeyError, match="no column"):
        r["nope"]


def test_grid_fault_removing_the_torque(gains):
    ctrl = MRCPDCController(gains.with_reference_time_constants(tau_T_g=0.025))
    refs = References.per_unit(P, 1.0, Steps(1.0, (1.0, 1.15), (0.0, 1.0)))
    r = simulate(ctrl, 16.0, duration=3.0, references=refs, output_dt=0.01,
                 grid_faults=[GridFault(1.0, 1.15, mode="remove-torque")])
    inside = (r.time >= 1.0) & (r.time < 1.15)
    assert np.all(r.generator_torque[inside] == 0.0) and r.generator_torque[~inside].min() >= 0.0
    assert r.generator_torque[-1] > 0.9 * P.T_g_rated
    # the torque step excites the drive-train mode: the torsion angle swings
    assert np.ptp(r.torsion_angle[r.time > 1.0]) > 0.5 * P.T_g_rated / (P.k_S * P.n_G)
    with pytest.raises(ValueError, match="mode must be one of"):
        GridFault(1.0, 2.0, mode="ignore")


# ---------------------------------------------------------------------------------------
# Batch simulation: one loop for N runs, each with its own result and divergence
# ---------------------------------------------------------------------------------------


def _assert_same(a, b, tol=1e-9):
    assert len(a) == len(b) and a.message == b.message and a.diverged_at == b.diverged_at
    for name in COLUMNS:
        x, y = a[name], b[name]
        np.testing.assert_array_equal(np.isnan(x), np.isnan(y))
        scale = max(np.nanmax(np.abs(x)), 1.0)
        assert np.nanmax(np.abs(x - y)) <= tol * scale, name
    assert a.final_state.keys() == b.final_state.keys()
    for k, v in a.final_state.items():
        assert abs(v - b.final_state[k]) <= tol * max(abs(v), 1.0), k


def _turbulence(v, seed, duration=20.0):
    from wtmrc.plant.wind import turbulent_wind

    return turbulent_wind(v, duration=duration, seed=seed)


def test_batch_of_one_is_the_single_run(controller):
    from wtmrc.sim.simulator import simulate_batch

    wind = _turbulence(16.0, 1)
    single = simulate(controller, wind)
    (batch,) = simulate_batch([(controller, wind)])
    _assert_same(single, batch)
    assert batch.info == single.info


def test_batch_of_three_equals_three_single_runs(gains):
    """Seeds x wind speeds x controllers of one kind, one of them diverging early: each run its own."""
    from wtmrc.sim.simulator import simulate_batch

    runs = [
        (MRCPDCController(gains), _turbulence(14.0, 2), {}),
        (MRCPDCController(gains, anti_windup=True, partial_load=True), _turbulence(20.0, 3), {}),
        (MRCPDCController(gains), 16.0, {"duration": 20.0, "rotor_speed_limit": 1.0000001,
                                         "references": References.per_unit(P, rotor_speed=Steps(1.0, (1.0,), (1.2,)))}),
    ]
    batch = simulate_batch(runs)
    assert batch[2].diverged and not batch[0].diverged and not batch[1].diverged
    assert len(batch[2]) < len(batch[0])
    for (c, w, kw), b in zip(runs, batch):
        _assert_same(simulate(c, w, **kw), b)


def test_compiled_kernel_equals_its_python_twin(gains):
    """A subclass runs through the Python twin of the same loop and the controller's methods."""
    from wtmrc.control.pi import PIBaseline

    class PythonMRC(MRCPDCController):
        pass

    class PythonPI(PIBaseline):
        pass

    wind = _turbulence(13.0, 4)
    _assert_same(simulate(MRCPDCController(gains, partial_load=True, anti_windup=True), wind),
                 simulate(PythonMRC(gains, partial_load=True, anti_windup=True), wind))
    pi = PIBaseline.tuned(P)
    _assert_same(simulate(pi, wind), simulate(PythonPI(pi.schedule, P), wind))
    # a copy with another speed filter runs the kernel with the copy's parameters
    _assert_same(simulate(pi.with_speed_filter_tau(0.6), wind),
                 simulate(PythonPI(pi.schedule, P, speed_filter_tau=0.6), wind))


def test_batch_arguments_are_checked_with_the_runs_index(controller):
    from wtmrc.sim.simulator import simulate_batch

    with pytest.raises(ValueError, match=r"runs\[1\]: duration is required"):
        simulate_batch([(controller, 16.0, {"duration": 5.0}), (controller, 16.0)])
    with pytest.raises(ValueError, match=r"runs\[0\]: unknown option 'seed'"):
        simulate_batch([(controller, 16.0, {"seed": 2})])
    with pytest.raises(ValueError, match=r"runs\[1\]: output_dt must be a positive multiple"):
        simulate_batch([(controller, 16.0, {"duration": 1.0}), (controller, 16.0, {"duration": 1.0, "dt": 0.015})])
    with pytest.raises(TypeError, match=r"runs\[1\]: references must be a References"):
        simulate_batch([(controller, 16.0, {"duration": 1.0}), (controller, 16.0, {"duration": 1.0, "references": 1})])


def test_runs_with_their_own_step_are_integrated_apart(controller):
    from wtmrc.sim.simulator import simulate_batch

    a, b = simulate_batch([(controller, 16.0, {"duration": 2.0}),
                           (controller, 16.0, {"duration": 2.0, "dt": 0.005, "output_dt": 0.01})])
    assert a.info["dt"] == 0.01 and b.info["dt"] == 0.005 and len(b) == 2 * len(a) - 1
    _assert_same(b, simulate(controller, 16.0, duration=2.0, dt=0.005, output_dt=0.01))
    with pytest.raises(ValueError, match="at least one"):
        simulate_batch([])


def test_actuator_time_constant_comes_from_the_turbine(controller):
    slow = simulate(controller, 16.0, duration=5.0, params=nrel5mw(tau_T_g_act=0.6),
                    references=References.per_unit(P, generator_torque=Steps(1.0, (1.0,), (0.9,))))
    same = simulate(controller, 16.0, duration=5.0, tau_T_g_act=0.6,
                    references=References.per_unit(P, generator_torque=Steps(1.0, (1.0,), (0.9,))))
    fast = simulate(controller, 16.0, duration=5.0,
                    references=References.per_unit(P, generator_torque=Steps(1.0, (1.0,), (0.9,))))
    _assert_same(slow, same)
    assert slow.info["tau_T_g_act"] == 0.6 and fast.info["tau_T_g_act"] == 0.3
    assert np.abs(slow.generator_torque - fast.generator_torque).max() > 10.0


def test_threads_give_the_same_results(gains):
    from wtmrc.sim.simulator import _max_threads, simulate_batch

    runs = [(MRCPDCController(gains), _turbulence(v, s, duration=5.0)) for v, s in ((14.0, 5), (18.0, 6), (22.0, 7))]
    alone = simulate_batch(runs)
    for threads in sorted({min(2, _max_threads()), min(3, _max_threads())}):  # blocks of one and of two runs
        for a, b in zip(alone, simulate_batch(runs, threads=threads)):
            _assert_same(a, b, tol=0.0)
    with pytest.raises(ValueError, match=r"threads must be an integer in \[1, "):
        simulate_batch(runs, threads=0)
    with pytest.raises(ValueError, match=r"threads must be an integer in \[1, "):
        simulate_batch(runs, threads=_max_threads() + 1)


def test_python_threads_integrate_at_once_with_the_same_results(gains):
    # the compiled kernel releases the GIL (a Monte Carlo runs its chunks on threads): concurrent calls of
    # simulate_batch give each run the numbers it has alone
    from concurrent.futures import ThreadPoolExecutor

    from wtmrc.sim import kernel as K
    from wtmrc.sim.simulator import simulate_batch

    if K.HAVE_NUMBA:
        assert K.compiled().run_batch.targetoptions["nogil"] is True  # the JIT's; the library's: tests/test_aot.py
    runs = [(MRCPDCController(gains), _turbulence(v, s, duration=5.0)) for v, s in ((14.0, 5), (18.0, 6), (22.0, 7))]
    alone = [simulate_batch([run])[0] for run in runs]
    with ThreadPoolExecutor(3) as pool:
        together = list(pool.map(lambda run: simulate_batch([run])[0], runs * 2))
    for a, b in zip(alone * 2, together):
        _assert_same(a, b, tol=0.0)


def test_a_short_batch_runs_as_python_while_the_library_is_built_if_asked(gains, monkeypatch, caplog):
    # a first wtmrc simulate after an install: the library builds in another process, and a short run asked to
    # (while_building="python") does not wait for it: it runs as Python, with the compiled run's numbers bit for
    # bit (ideal and estimated measurements). A batch longer than the bound, or one not asked to, waits.
    import logging

    from wtmrc.control.pi import PIBaseline
    from wtmrc.sim import kernel as K
    from wtmrc.sim.simulator import simulate_batch
    from wtmrc.study.measured_runs import with_measurements

    if not K.HAVE_NUMBA:
        pytest.skip("without numba every run is Python")
    runs = [(MRCPDCController(gains, partial_load=True, anti_windup=True), _turbulence(13.0, 4)),
            (PIBaseline.tuned(P), _turbulence(17.0, 5)),
            (with_measurements(MRCPDCController(gains), "estimated", seed=3), _turbulence(15.0, 6))]
    compiled = [simulate_batch([run])[0] for run in runs]
    calls = []
    python_loop = K.PY.run_batch
    monkeypatch.setattr(K.PY, "run_batch", lambda *a: calls.append(a[0]) or python_loop(*a))
    monkeypatch.setattr(K, "library_pending", lambda: True)
    with caplog.at_level(logging.INFO, logger=K.LOGGER):
        meanwhile = [simulate_batch([run], while_building="python")[0] for run in runs]
    assert calls == [K.KIND_PYTHON] * 3
    assert caplog.text.count("still being built in another process: these 2000 steps run as Python") == 3
    for a, b in zip(compiled, meanwhile):
        _assert_same(a, b, tol=0.0)
    # not asked (the default, a Monte Carlo's chunks), or longer than the bound: compiled, as it waits
    _assert_same(simulate(*runs[0]), compiled[0], tol=0.0)
    monkeypatch.setattr(K, "PYTHON_WHILE_BUILDING_STEPS", 1999)
    _assert_same(simulate(*runs[0], while_building="python"), compiled[0], tol=0.0)
    assert calls == [K.KIND_PYTHON] * 3
    with pytest.raises(ValueError, match="while_building must be one of wait, python, got 'later'"):
        simulate(*runs[0], while_building="later")


# ------------------------------------------------------------------ partial-load derating
@pytest.fixture(scope="module")
def two_dof_gains():
    from wtmrc.study.registry import gains

    return gains("mrc-2dof-no-derating")


def test_derating_keeps_the_rotor_turning_in_a_lull_and_the_torque_on_its_reference_model(two_dof_gains):
    lull = step_wind([13.0, 8.0], [2.0], 30.0)
    derated = simulate(MRCPDCController(two_dof_gains, derate=True), lull)
    assert not derated.diverged and derated.rotor_speed.min() > 0.75 * P.omega_r_rated
    # the reference model asks for the optimal-mode torque of the slower rotor, and the torque follows it
    assert derated.generator_torque[-1] < 0.5 * P.T_g_rated
    assert np.max(np.abs(derated.generator_torque - derated.generator_torque_ref_model)) < 0.02 * P.T_g_rated
    assert np.all(derated.generator_torque_ref == P.T_g_rated)      # the operator's reference is recorded as given
    held = simulate(MRCPDCController(two_dof_gains, derate=False), lull)
    assert held.diverged and "tip-speed ratio" in held.message       # rated torque in a lull: the rotor stalls


def test_derating_changes_nothing_in_full_load(two_dof_gains):
    wind = turbulent_wind(16.0, 30.0, 0.05, seed=3)
    a = simulate(MRCPDCController(two_dof_gains, derate=True), wind, initial_wind=16.0)
    b = simulate(MRCPDCController(two_dof_gains, derate=False), wind, initial_wind=16.0)
    assert a.generator_speed.min() > 0.95 * P.omega_g_rated
    np.testing.assert_array_equal(a.generator_torque, b.generator_torque)


def test_derating_needs_a_reference_model_without_feedthrough(two_dof_gains):
    from dataclasses import replace

    ref = two_dof_gains.reference
    bad = replace(two_dof_gains, reference=replace(ref, F_r=np.eye(2)))
    with pytest.raises(ValueError, match="derate=True needs a reference model without feedthrough"):
        MRCPDCController(bad, derate=True)


def test_the_law_runs_on_the_turbine_its_design_linearised():
    # issue 11: MRCPDCController took the rules' operating points from the NREL 5 MW table whatever the
    # design's turbine; the MRCController now carries its design's Aerodynamics
    from wtmrc.study.registry import gains as turbine_gains
    from wtmrc.plant.turbines import load_turbine

    iea = load_turbine("iea15mw")
    gains = turbine_gains("mrc-2dof", iea)
    assert gains.aero.params == iea.params
    law = MRCPDCController(gains).law
    np.testing.assert_array_equal(law.u0, MRCPDCController(gains, aero=iea.aero()).law.u0)
    assert np.all(law.u0[:, 1] > 1e7)            # the IEA 15 MW's rated torque (19.8 MN m), not the NREL's
