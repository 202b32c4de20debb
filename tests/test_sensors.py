"""Tests of wtmrc.measure: noise statistics, quantisation, delay, seeding, bad input."""

import math

import numpy as np
import pytest

from wtmrc.measure.sensors import (
    NREL5MW_SENSORS,
    SENSOR_STREAM,
    Sensors,
    SensorSettings,
    sample_due,
    turbine_sensors,
)
from wtmrc.plant.turbine import nrel5mw
from wtmrc.plant.turbines import load_turbine


def _samples(settings, n=20000, seed=3, true=(122.9, 1.267, 0.1, 43093.55)):
    s = Sensors(settings, seed=seed)
    rows = [s.measure(k * 0.01, *true) for k in range(n)]
    return np.array([[m.generator_speed, m.rotor_speed if m.rotor_speed is not None else np.nan, m.pitch,
                      m.generator_torque] for m in rows])


def test_noise_statistics_match_the_settings():
    st = SensorSettings(rotor_speed_measured=True, pitch_quantum=0.0, generator_torque_delay=0)
    true = np.array([122.9, 1.267, 0.1, 43093.55])
    y = _samples(st, true=tuple(true))
    sigma = np.array([st.generator_speed_noise, st.rotor_speed_noise, st.pitch_noise, st.generator_torque_noise])
    n = y.shape[0]
    # mean within 4 standard errors, standard deviation within 3 % (20 000 samples: se of std 0.5 %)
    assert np.all(np.abs(y.mean(axis=0) - true) < 4 * sigma / math.sqrt(n))
    assert np.allclose(y.std(axis=0), sigma, rtol=0.03)
    # white: lag-1 autocorrelation near 0
    e = y[:, 0] - true[0]
    assert abs(np.corrcoef(e[:-1], e[1:])[0, 1]) < 0.03


def test_flat_parameters_are_noise_quantum_delay_in_signal_order():
    s = SensorSettings(generator_speed_noise=1.0, rotor_speed_noise=2.0, pitch_noise=3.0, generator_torque_noise=4.0,
                       generator_speed_quantum=0.5, rotor_speed_quantum=0.0, pitch_quantum=0.25,
                       generator_torque_quantum=0.125, generator_speed_delay=1, rotor_speed_delay=0, pitch_delay=2,
                       generator_torque_delay=3)
    assert Sensors(s, seed=1).flat_parameters() == [1.0, 2.0, 3.0, 4.0, 0.5, 0.0, 0.25, 0.125, 1.0, 0.0, 2.0, 3.0]


def test_quantisation_and_rotor_speed_absent_by_default():
    y = _samples(NREL5MW_SENSORS, n=500)
    q = NREL5MW_SENSORS.pitch_quantum
    assert np.allclose(y[:, 2] / q, np.round(y[:, 2] / q), atol=1e-9)
    assert np.all(np.isnan(y[:, 1]))  # no rotor-speed sensor on the NREL 5 MW default


def test_delay_of_whole_samples():
    st = SensorSettings.ideal(generator_torque_delay=2)
    s = Sensors(st, seed=0)
    out = [s.measure(0.01 * k, 100.0, 1.0, 0.0, 1000.0 + k).generator_torque for k in range(6)]
    assert out == [1000.0, 1000.0, 1000.0, 1001.0, 1002.0, 1003.0]


def test_determinism_by_seed_and_own_stream():
    a = _samples(NREL5MW_SENSORS, n=300, seed=7)
    b = _samples(NREL5MW_SENSORS, n=300, seed=7)
    c = _samples(NREL5MW_SENSORS, n=300, seed=8)
    assert np.array_equal(a, b, equal_nan=True)
    assert not np.allclose(a[:, 0], c[:, 0])
    # the sensor stream is not the wind's default_rng(seed) stream
    wind_first = np.random.default_rng(7).standard_normal(4)
    ours = np.random.default_rng(np.random.SeedSequence(7, spawn_key=(SENSOR_STREAM,))).standard_normal(4)
    assert not np.allclose(wind_first, ours)
    first = (a[0, 0] - 122.9) / NREL5MW_SENSORS.generator_speed_noise
    assert first == pytest.approx(ours[0], rel=1e-9)


def test_reset_restarts_the_stream():
    s = Sensors(NREL5MW_SENSORS, seed=2)
    first = [s.measure(0.0, 100.0, 1.0, 0.1, 4e4).generator_speed for _ in range(5)]
    s.reset()
    again = [s.measure(0.0, 100.0, 1.0, 0.1, 4e4).generator_speed for _ in range(5)]
    assert first == again


def test_scaled_and_ideal():
    st = NREL5MW_SENSORS.scaled(2.0)
    assert st.generator_speed_noise == pytest.approx(0.2)
    y = _samples(SensorSettings.ideal(), n=10)
    assert np.all(y == np.array([122.9, 1.267, 0.1, 43093.55]))


@pytest.mark.parametrize("name, value, match", [
    ("generator_speed_noise", -0.1, "generator_speed_noise must be >= 0, got -0.1"),
    ("pitch_noise", float("nan"), "pitch_noise must be a finite number, got nan"),
    ("generator_torque_noise", float("inf"), "generator_torque_noise must be a finite number, got inf"),
    ("rotor_speed_quantum", -1.0, "rotor_speed_quantum must be >= 0"),
    ("sample_rate", 0.0, "sample_rate must be > 0"),
    ("generator_torque_delay", 0.5, "generator_torque_delay must be a whole number"),
])
def test_bad_settings(name, value, match):
    with pytest.raises(ValueError, match=match):
        SensorSettings(**{name: value})


def test_settings_of_the_wrong_type():
    with pytest.raises(TypeError, match="rotor_speed_measured must be True or False, got 'yes'"):
        SensorSettings(rotor_speed_measured="yes")


def test_bad_seed_and_settings_type():
    with pytest.raises(ValueError, match="seed must be a non-negative integer, got -1"):
        Sensors(NREL5MW_SENSORS, seed=-1)
    with pytest.raises(TypeError, match="settings must be a SensorSettings"):
        Sensors({"generator_speed_noise": 0.1}, seed=1)
    with pytest.raises(ValueError, match="factor must be >= 0"):
        NREL5MW_SENSORS.scaled(-1.0)


def test_samples_are_counted_not_summed():
    # 100 s at 100 Hz: every one of the 10,001 steps (t = k dt) is a sample; a next-sample time built by
    # adding 10 ms periods drifts past 91.72 s by more than the tolerance and skips that sample
    count = 0
    for k in range(10001):
        if sample_due(k * 0.01, count, 0.01):
            count += 1
    assert count == 10001
    assert not sample_due(0.0149, 2, 0.01) and sample_due(0.02, 2, 0.01)


def test_turbine_sensors_keep_the_relative_accuracy():
    assert turbine_sensors(nrel5mw()) is NREL5MW_SENSORS
    p = load_turbine("iea15mw").params
    s = turbine_sensors(p)
    ref = nrel5mw()
    assert s.generator_speed_noise / p.omega_g_rated == pytest.approx(0.1 / ref.omega_g_rated)
    assert s.generator_torque_noise / p.T_g_rated == pytest.approx(0.005)
    assert (s.pitch_noise, s.pitch_quantum, s.generator_torque_delay) == (
        NREL5MW_SENSORS.pitch_noise, NREL5MW_SENSORS.pitch_quantum, NREL5MW_SENSORS.generator_torque_delay)
