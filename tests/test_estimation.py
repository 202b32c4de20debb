"""Tests of wtmrc.measure, wtmrc.measure and wtmrc.control.

Closed-loop runs are 10 to 40 s of the turbulent scenario (16 m/s, IEC class I B, seed 1)
with the current default MRC controller; the RMS bounds below were measured with
margin (report of issue 12) and fail if an estimator stops tracking.
"""

import math
from dataclasses import replace

import numpy as np
import pytest

from wtmrc.study import registry
from wtmrc.study import scenarios
from wtmrc.exceptions import EstimatorLostTrack
from wtmrc.measure import estimation
from wtmrc.measure.estimation import (
    DEFAULT_OBSERVER_REGION,
    DriveTrainObserver,
    TorqueCoefficient,
    TSWindObserver,
    WindSpeedEKF,
    default_wind_observer_design,
    design_ts_wind_observer,
    verify_ts_wind_observer,
    wind_observer_model,
)
from wtmrc.exceptions import SimulationDiverged
from wtmrc.design import DRegion
from wtmrc.measure.measured import EstimatedMeasurements, wind_estimate_errors
from wtmrc.measure.sensors import NREL5MW_SENSORS, SensorSettings
from wtmrc.control.speed_filter import ROSCO_NREL5MW_CORNER, LowPassFilter, rosco_pi_baseline
from wtmrc.plant.turbine import Aerodynamics, nrel5mw, steady_state
from wtmrc.plant.turbines import load_turbine


@pytest.fixture(scope="module")
def design():
    return default_wind_observer_design()


@pytest.fixture(scope="module")
def turbulent_run():
    w = EstimatedMeasurements(registry.build(), seed=1, monitors=_monitors())
    r = scenarios.turbulent(16.0, seed=1, duration=40.0, controller=w)
    return r, w


def _monitors():
    one = design_ts_wind_observer(wind_observer_model(pitch_offsets=(0.0,)))
    return {"ekf": "ekf", "ekf_sensors": "ekf-sensors", "ts": "ts", "ts_one_premise": TSWindObserver(one)}


def test_torque_coefficient_partials_match_the_table():
    aero = Aerodynamics(nrel5mw())
    tc = TorqueCoefficient(aero)
    for v, w, b in [(16.0, 1.267, 0.2), (12.0, 1.2, 0.05), (22.0, 1.3, 0.35)]:
        assert tc.torque(v, w, b) == pytest.approx(aero.rotor_torque_partials(v, w, b), rel=1e-9, abs=1e-6)


def test_ts_observer_design_is_verified_in_numpy(design):
    ver = design.verification
    assert ver.passed
    region = design.region
    assert np.all(region.contains(ver.eigenvalues.ravel()))
    # independent recomputation of the eigenvalues of A_i - L_i C
    m = design.model
    for i in range(m.rules.size):
        ev = np.linalg.eigvals(m.A[i] - design.L[i] @ m.C)
        assert np.all(-ev.real > region.alpha_min) and np.all(-ev.real < region.alpha_max)
        assert np.all(np.abs(ev.imag) <= math.tan(region.theta) * -ev.real)
    assert all(r.extreme < 0 for r in ver.lmi_rows)
    assert np.linalg.eigvalsh(design.X)[0] >= 1.0 - 1e-6


def test_ts_observer_verifier_rejects_bad_gains(design):
    bad = verify_ts_wind_observer(design.model, 0.0 * design.L, design.X, design.region)
    assert not bad.passed  # A_i alone has a pole at 0: outside alpha_min
    assert bad.worst_slack["alpha_min"] < 0


def test_ts_observer_region_is_honoured():
    region = DRegion(alpha_min=2.0, alpha_max=20.0, theta=math.acos(0.8))
    d = design_ts_wind_observer(wind_observer_model(pitch_offsets=(0.0,)), region=region)
    assert d.verification.passed
    assert np.all(-d.verification.eigenvalues.real > 2.0)


def test_estimators_converge_from_a_wrong_wind_at_steady_state():
    p = nrel5mw()
    aero = Aerodynamics(p)
    op = steady_state(aero, 16.0)
    ekf = WindSpeedEKF(p, aero)
    ts = TSWindObserver(params=p, aero=aero, prediction="nonlinear")
    ekf.reset(op.rotor_speed, 18.0)
    ts.reset(op.rotor_speed, 18.0)
    for k in range(3000):  # 30 s of exact measurements of the 16 m/s steady state
        v_ekf = ekf.update(0.01 * k, op.rotor_speed, op.pitch, op.generator_torque)
        v_ts = ts.update(0.01 * k, op.rotor_speed, op.pitch, op.generator_torque)
    assert v_ekf == pytest.approx(16.0, abs=0.1)  # ROSCO's R_m = 0.02 makes the EKF slow
    assert v_ts == pytest.approx(16.0, abs=0.05)


def test_closed_loop_estimates_track_the_wind(turbulent_run):
    r, w = turbulent_run
    assert not r.diverged, r.message
    e = wind_estimate_errors(r, w, after=10.0)
    sigma = float(np.std(r.wind_speed[r.time >= 10.0]))
    # measured (16 m/s, seed 1, 40 s, sigma 2.56 m/s): observer about 0.75, EKF 1.4, TS 1.0 m/s; the TS
    # observer with the wind as its only premise 3.3 m/s (biased: estimation.DEFAULT_PITCH_OFFSETS)
    assert e["wind_speed"] < 0.45 * sigma
    assert e["wind_speed_ekf"] < 0.7 * sigma
    assert e["wind_speed_ts"] < 0.6 * sigma
    assert e["wind_speed_ts_one_premise"] > 1.5 * e["wind_speed_ts"]
    # the EKF with the sensors' variance instead of ROSCO's weight R_m = 0.02 (measured 1.4 -> 1.1 m/s here)
    assert e["wind_speed_ekf_sensors"] < 0.85 * e["wind_speed_ekf"]
    assert not w.monitor_lost
    assert e["premise"] < 0.2  # the premise the controller gets, against the true premise
    assert e["rotor_speed"] < 0.01 * r.rotor_speed.mean()
    assert e["torsion_angle"] < 0.1 * np.std(r.torsion_angle) + 1e-4
    h = w.history()
    assert h["time"].size == 4001 and np.all(np.isfinite(h["wind_speed_estimate"]))
    assert w.wind_speed_estimate == h["wind_speed_estimate"][-1]


def test_closed_loop_is_deterministic_by_seed():
    runs = []
    for seed in (1, 1, 2):
        w = EstimatedMeasurements(registry.build(), seed=seed)
        r = scenarios.turbulent(16.0, seed=1, duration=10.0, controller=w)  # same wind, sensor seed varies
        runs.append((r.generator_torque, w.history()["wind_speed_estimate"]))
    assert np.array_equal(runs[0][0], runs[1][0]) and np.array_equal(runs[0][1], runs[1][1])
    assert not np.array_equal(runs[0][1], runs[2][1])


def test_ideal_sensors_give_near_exact_states():
    w = EstimatedMeasurements(registry.build(), SensorSettings.ideal(), seed=1)
    r = scenarios.turbulent(16.0, seed=1, duration=20.0, controller=w)
    e = wind_estimate_errors(r, w, after=5.0)
    assert e["rotor_speed"] < 1e-4 and e["torsion_angle"] < 5e-5  # torsion about 4.8e-3 rad
    assert e["premise"] < 0.05


def test_pi_with_rosco_filter_runs_on_measurements():
    from wtmrc.control.pi import PIBaseline

    p = nrel5mw()
    ideal = scenarios.turbulent(16.0, seed=2, duration=20.0, controller=rosco_pi_baseline())
    w = EstimatedMeasurements(PIBaseline.tuned(), seed=2, wind_estimator="ekf", speed_filter=LowPassFilter(dt=0.01))
    r = scenarios.turbulent(16.0, seed=2, duration=20.0, controller=w)
    assert not r.diverged, r.message

    def speed_rms(res):
        return float(np.sqrt(np.mean((res.rotor_speed / p.omega_r_rated - 1.0) ** 2)))

    # ROSCO's filter on the noisy sampled speed regulates as its continuous twin on the exact one
    assert speed_rms(r) == pytest.approx(speed_rms(ideal), rel=0.05)
    with pytest.raises(ValueError, match="filters the generator speed itself"):
        EstimatedMeasurements(rosco_pi_baseline(), seed=2, speed_filter=LowPassFilter(dt=0.01))


class _LosesTrackAt:
    """A wind estimator that raises like a real one once t >= t_lost."""

    def __init__(self, t_lost):
        self.t_lost = t_lost
        self.rotor_speed = 1.267

    def reset(self, rotor_speed, wind_speed):
        self.v = wind_speed

    def update(self, t, rotor_speed, pitch, torque):
        if t >= self.t_lost:
            raise EstimatorLostTrack(f"lost at t = {t:.4g} s", time=t, estimator="stub", wind_speed=-1.0,
                                     rotor_speed=rotor_speed)
        return self.v


def test_lost_track_is_a_divergence_with_its_time():
    w = EstimatedMeasurements(registry.build(), seed=1, wind_estimator=_LosesTrackAt(2.0))
    r = scenarios.turbulent(16.0, seed=1, duration=10.0, controller=w)
    assert r.diverged and r.diverged_at == pytest.approx(2.0)
    assert isinstance(w.lost_track, EstimatorLostTrack) and w.lost_track.time == pytest.approx(2.0)
    w = EstimatedMeasurements(registry.build(), seed=1, wind_estimator=_LosesTrackAt(2.0),
                              on_lost_track="raise")
    with pytest.raises(SimulationDiverged, match="lost at t = 2 s"):
        scenarios.turbulent(16.0, seed=1, duration=10.0, controller=w)


def test_estimators_report_leaving_the_table():
    ekf = WindSpeedEKF(lost_after=0.0)
    ekf.reset(1.267, 3.0)  # tip-speed ratio 26.6: beyond the table's 14.5
    with pytest.raises(EstimatorLostTrack, match="lost track at t = 4.5 s") as info:
        ekf.update(4.5, 1.267, 0.1, 4e4)
    assert info.value.time == 4.5 and info.value.wind_speed == 3.0
    # by default an estimate is projected onto the table and reported after 1 s outside it
    p = nrel5mw()
    op = steady_state(Aerodynamics(p), 16.0)
    ts = TSWindObserver(params=p)
    ts.reset(op.rotor_speed, 16.0)
    with pytest.raises(EstimatorLostTrack, match=r"TS wind observer lost track .* \(outside since t = 2\.\d+ s\)") as info:
        for k in range(200, 400):  # the rotor speed read as 8 times too small: the estimate runs away
            ts.update(0.01 * k, op.rotor_speed / 8, op.pitch, op.generator_torque)
    since = float(str(info.value).split("outside since t = ")[1].split(" s")[0])
    assert info.value.time - since == pytest.approx(1.0, abs=0.011)


def test_ekf_from_sensors_takes_the_sensor_variance():
    p = nrel5mw()
    ekf = WindSpeedEKF.from_sensors(NREL5MW_SENSORS, p)
    assert ekf.r == pytest.approx((0.1 / p.n_G) ** 2, rel=1e-12)  # generator-speed sigma over the gear ratio
    fitted = SensorSettings(rotor_speed_measured=True, rotor_speed_noise=0.02, rotor_speed_quantum=0.01)
    assert WindSpeedEKF.from_sensors(fitted, p).r == pytest.approx(0.02**2 + 0.01**2 / 12, rel=1e-12)
    assert WindSpeedEKF.from_sensors(SensorSettings.ideal(), p).r == pytest.approx((1e-6 * p.omega_r_rated) ** 2)
    assert WindSpeedEKF.from_sensors(SensorSettings(sample_rate=50.0), p).dt == pytest.approx(0.02)
    with pytest.raises(TypeError, match="sensors must be a SensorSettings, got dict"):
        WindSpeedEKF.from_sensors({}, p)
    with pytest.raises(ValueError, match="from_sensors sets r_rotor_speed and dt"):
        WindSpeedEKF.from_sensors(NREL5MW_SENSORS, p, r_rotor_speed=0.02)


def test_turbulent_estimates_rows_and_the_rotor_effective_wind():
    from wtmrc.study.estimates import turbulent_estimates
    from wtmrc.plant.wind import rotor_effective_filter, turbulent_wind

    point, eff = (turbulent_estimates(speeds=(14.0,), seeds=(2,), duration=25.0, monitors=("ts",), wind_field=x)[0]
                  for x in ("point", "rotor-effective"))
    for row in (point, eff):
        assert not row["diverged"] and row["seed"] == 2 and row["wind_speed"] == 14.0
        assert 0.0 < row["torque_rms_error_settled"] < 0.015
    # the rotor-effective wind is the filtered series of the same seed; the rotor sees less of the turbulence
    w = rotor_effective_filter(turbulent_wind(14.0, 25.0, 0.05, seed=2), 63.0)
    assert eff["wind_std"] == pytest.approx(float(np.std(w.wind_speed[w.time >= 10.0])), rel=0.05)
    assert eff["wind_std"] < 0.8 * point["wind_std"]
    # measured (issue 12, 100 s, seeds 1-5): 0.62-0.82 m/s against the point wind, 0.25-0.26 against the rotor-effective
    assert eff["wind_rms"] < 0.5 < point["wind_rms"]
    with pytest.raises(ValueError, match="wind_field must be one of point, rotor-effective, got 'disc'"):
        turbulent_estimates(speeds=(14.0,), seeds=(2,), duration=1.0, wind_field="disc")


def test_wind_noise_intensity_is_the_structure_function_of_iec_turbulence():
    from wtmrc.measure.estimation import wind_noise_intensity
    from wtmrc.plant.wind import sigma_1

    # for T much longer than the integral time scale L / V the increments decorrelate: D -> 2 sigma^2
    v = 16.0
    assert wind_noise_intensity(v, 2000.0) * 2000.0 == pytest.approx(2 * float(sigma_1(v, "B")) ** 2, rel=0.02)
    # the point series at the observer's lag (0.15 s): around DriveTrainObserver's default 4 (m/s)^2/s
    point = [wind_noise_intensity(s, 0.15) for s in (12.0, 16.0, 18.0)]
    assert 1.5 < point[0] < point[1] < point[2] < 5.0
    # the rotor-effective wind is smooth: D ~ T^2 for short T, and far smaller
    eff = [wind_noise_intensity(16.0, t, rotor_effective=True) for t in (0.5, 1.0)]
    assert eff[1] / eff[0] == pytest.approx(2.0, rel=0.1) and eff[1] < 0.05 * wind_noise_intensity(16.0, 1.0)
    with pytest.raises(ValueError, match="time_scale must be > 0, got 0"):
        wind_noise_intensity(16.0, 0.0)
    with pytest.raises(ValueError, match="observer_options must be a dict or None, got list"):
        EstimatedMeasurements(registry.build(), seed=1, observer_options=[("wind_noise", 1.0)])


def test_observer_told_the_rotor_effective_wind_tracks_it_better():
    from wtmrc.measure.estimation import wind_noise_intensity
    from wtmrc.study.estimates import turbulent_estimates

    rows = [turbulent_estimates(speeds=(18.0,), seeds=(3,), duration=30.0, monitors=(), wind_field="rotor-effective",
                                observer_options=o)[0]
            for o in (None, lambda v: {"wind_noise": wind_noise_intensity(v, 1.0, rotor_effective=True)})]
    # measured (100 s, seeds 1-5, 12-18 m/s): 0.25-0.26 m/s with the default 4 (m/s)^2/s, 0.08-0.11 with D(1 s)/1 s
    assert rows[1]["wind_rms"] < 0.6 * rows[0]["wind_rms"]
    assert rows[1]["torque_rms_error_settled"] < 0.015


def test_low_pass_filter():
    f = LowPassFilter(ROSCO_NREL5MW_CORNER, 0.01)
    assert f.dc_gain() == pytest.approx(1.0, rel=1e-12)
    f.reset(0.0)
    y = [f(1.0) for _ in range(100)]  # 1 s step: 1 - exp(-w t)
    assert y[-1] == pytest.approx(1.0 - math.exp(-ROSCO_NREL5MW_CORNER * 1.0), abs=2e-3)
    g = LowPassFilter(2.0, 0.01, order=2, damping=0.7)
    assert g.dc_gain() == pytest.approx(1.0, rel=1e-12)
    # magnitude at the corner: first order 1/sqrt(2)
    w = ROSCO_NREL5MW_CORNER
    zc = np.exp(1j * w * 0.01)
    b0, b1, _, a1, _ = f.flat_parameters()[:5]
    H = (b0 + b1 / zc) / (1 - a1 / zc)
    assert abs(H) == pytest.approx(1 / math.sqrt(2), rel=1e-3)


def test_low_pass_filter_flat_parameters_and_restore():
    f = LowPassFilter(2.0, 0.01, order=2, damping=0.7)
    f.reset(1.0)
    f(2.0)
    flat = f.flat_parameters()
    assert len(flat) == 9 and flat[5:] == [2.0, 1.0, f.value, 1.0]
    g = LowPassFilter(2.0, 0.01, order=2, damping=0.7)
    g.restore(flat[5:7], flat[7:9])
    assert g.flat_parameters() == flat and g(3.0) == f(3.0)
    with pytest.raises(ValueError, match="inputs and outputs must hold 2 values each, got 1 and 2"):
        g.restore([1.0], [1.0, 2.0])


def test_bad_input():
    ctrl = registry.build()
    with pytest.raises(ValueError, match="wind estimator must be one of"):
        EstimatedMeasurements(ctrl, seed=1, wind_estimator="kalman")
    with pytest.raises(ValueError, match="on_lost_track must be one of"):
        EstimatedMeasurements(ctrl, seed=1, on_lost_track="ignore")
    with pytest.raises(TypeError, match="controller must implement the Controller protocol"):
        EstimatedMeasurements(object(), seed=1)
    with pytest.raises(TypeError, match="sensors must be a SensorSettings"):
        EstimatedMeasurements(ctrl, {"pitch_noise": 0.1}, seed=1)
    with pytest.raises(ValueError, match="seed must be a non-negative integer"):
        EstimatedMeasurements(ctrl, seed=-3)
    with pytest.raises(ValueError, match="needs state_observer=True"):
        EstimatedMeasurements(ctrl, seed=1, state_observer=False)
    with pytest.raises(TypeError, match="region must be a DRegion"):
        design_ts_wind_observer(region=(1.0, 10.0))
    with pytest.raises(ValueError, match="prediction must be 'ts' or 'nonlinear'"):
        TSWindObserver(prediction="exact")
    with pytest.raises(TypeError, match="sensors must be a SensorSettings"):
        DriveTrainObserver(None)
    with pytest.raises(ValueError, match="r_rotor_speed must be > 0, got -1"):
        WindSpeedEKF(r_rotor_speed=-1)
    with pytest.raises(ValueError, match="order must be 1 or 2, got 3"):
        LowPassFilter(order=3)
    with pytest.raises(ValueError, match="rules must be strictly increasing"):
        wind_observer_model(rules=[12.0, 11.0])
    from wtmrc.measure.measured import check_measurements, sensors_scaled
    from wtmrc.study.measured_runs import with_measurements

    with pytest.raises(ValueError, match="measurements must be one of ideal, estimated, got 'exact'"):
        with_measurements(ctrl, "exact")
    with pytest.raises(ValueError, match="measurements must be one of ideal, estimated, got None"):
        check_measurements(None)
    assert with_measurements(ctrl, "ideal") is ctrl
    assert isinstance(with_measurements(ctrl, "estimated", seed=4), EstimatedMeasurements)
    for bad, text in ((-1.0, "noise_scale must be >= 0"), (math.nan, "noise_scale must be a finite number"),
                      (math.inf, "noise_scale must be a finite number")):
        with pytest.raises(ValueError, match=text):
            sensors_scaled(bad)
    assert sensors_scaled(2.0).pitch_noise == pytest.approx(2 * NREL5MW_SENSORS.pitch_noise)
    with pytest.raises(ValueError, match="speed_filter.dt"):
        EstimatedMeasurements(ctrl, seed=1, speed_filter=LowPassFilter(dt=0.02))


def test_observers_of_the_same_settings_share_their_gains_and_others_get_their_own(monkeypatch):
    # the Kalman gains depend on the turbine, its table and the settings only: solved once per process
    first = DriveTrainObserver(NREL5MW_SENSORS, wind_state=True)
    again = DriveTrainObserver(NREL5MW_SENSORS, nrel5mw(), Aerodynamics(nrel5mw()), wind_state=True)
    assert again.K is first.K and not first.K.flags.writeable
    noisier = DriveTrainObserver(replace(NREL5MW_SENSORS, generator_speed_noise=4 * NREL5MW_SENSORS.generator_speed_noise),
                                 wind_state=True)
    slower = DriveTrainObserver(NREL5MW_SENSORS, wind_state=True, wind_noise=1.0)
    other_table = DriveTrainObserver(NREL5MW_SENSORS, wind_state=True,
                                     aero=load_turbine("nrel5mw-ccblade").aero())
    for other in (noisier, slower, other_table):
        assert other.K is not first.K and not np.array_equal(other.K, first.K)
    # solved afresh, the gains are the kept ones to the last bit
    kept = first.K
    monkeypatch.setattr(estimation, "_OBSERVER_GAINS", {})
    assert np.array_equal(DriveTrainObserver(NREL5MW_SENSORS, wind_state=True).K, kept)
