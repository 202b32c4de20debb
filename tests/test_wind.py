"""Tests of wtmrc.plant.

External reference values: IEC 61400-1:2005 (ed. 3), section 6.3 (normal
turbulence model, eq. 11; turbulence scale parameter, eq. 5; extreme operating
gust, eqs. 16-17) and annex B (Kaimal spectrum). Ed. 4 (2019) has the same
formulas. The hand-computed numbers below are worked out in the comments.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.signal import welch

from wtmrc.plant import wind as w
from wtmrc.plant.wind import WindSeries

# ---------------------------------------------------------------------------
# IEC tables and formulas (IEC 61400-1 ed. 3 table 1, eq. 11, eq. 5)
# ---------------------------------------------------------------------------


def test_iec_tables():
    assert w.reference_turbulence_intensity("A") == 0.16
    assert w.reference_turbulence_intensity("b") == 0.14
    assert w.reference_turbulence_intensity("C") == 0.12
    assert w.reference_turbulence_intensity("A+") == 0.18  # ed. 4
    assert w.reference_wind_speed("I") == 50.0
    assert w.reference_wind_speed("II") == 42.5
    assert w.reference_wind_speed("iii") == 37.5
    iec = w.IECClass("i", "b")
    assert (iec.wind_class, iec.category) == ("I", "B")
    assert iec.v_e50 == pytest.approx(70.0)
    assert iec.v_e1 == pytest.approx(56.0)


def test_sigma_1_hand_values():
    # IEC 61400-1 ed. 3 eq. 11: sigma_1 = I_ref (0.75 V_hub + 5.6)
    assert w.sigma_1(12.0, "B") == pytest.approx(0.14 * (9.0 + 5.6))  # 2.044 m/s
    assert w.sigma_1(12.0, "B") == pytest.approx(2.044)
    assert w.sigma_1(18.0, "A") == pytest.approx(0.16 * (13.5 + 5.6))
    np.testing.assert_allclose(w.sigma_1([4.0, 24.0], "C"), [0.12 * 8.6, 0.12 * 23.6])


def test_turbulence_scale():
    # IEC 61400-1 ed. 3 eq. 5: Lambda_1 = 0.7 z (z <= 60 m), 42 m above
    assert w.turbulence_scale(90.0) == 42.0
    assert w.turbulence_scale(60.0) == pytest.approx(42.0)
    assert w.turbulence_scale(30.0) == pytest.approx(21.0)


def test_kaimal_integral_and_value():
    sig, v = 2.044, 12.0
    L = 8.1 * 42.0
    # value at f = 0.1 Hz by hand
    expected = 4 * sig**2 * (L / v) / (1 + 6 * 0.1 * L / v) ** (5 / 3)
    assert w.kaimal_spectrum(0.1, v, sig, 90.0) == pytest.approx(expected)
    # the one-sided spectrum integrates to sigma^2; closed form of the tail:
    # int_0^F S df = sigma^2 (1 - (1 + 6 F L / V)^(-2/3))
    f = np.linspace(0, 5.0, 200001)
    area = np.trapezoid(w.kaimal_spectrum(f, v, sig, 90.0), f)
    assert area == pytest.approx(sig**2 * (1 - (1 + 6 * 5.0 * L / v) ** (-2 / 3)), rel=1e-5)
    assert area == pytest.approx(sig**2, rel=0.02)


# ---------------------------------------------------------------------------
# WindSeries
# ---------------------------------------------------------------------------


def test_series_interpolation_and_hold():
    s = WindSeries([10.0, 11.0, 13.0], [8.0, 10.0, 6.0], name="x")
    assert s.duration == 3.0
    assert s(10.5) == pytest.approx(9.0)
    assert s.at(12.0) == pytest.approx(8.0)
    assert isinstance(s(11), float)
    # held outside the span
    assert s(0.0) == 8.0 and s(-1e9) == 8.0
    assert s(13.5) == 6.0 and s(1e9) == 6.0
    np.testing.assert_allclose(s(np.array([[9.0, 10.5], [12.0, 20.0]])), [[8.0, 9.0], [8.0, 6.0]])
    # scalar fast path agrees with numpy.interp everywhere
    t = np.random.default_rng(3).uniform(8, 15, 500)
    np.testing.assert_allclose([s(float(x)) for x in t], np.interp(t, s.time, s.wind_speed), rtol=0, atol=1e-14)


def test_series_is_frozen_and_copies():
    t = np.array([0.0, 1.0])
    v = np.array([5.0, 6.0])
    s = WindSeries(t, v)
    t[0] = -1.0
    assert s.time[0] == 0.0
    with pytest.raises(ValueError):
        s.wind_speed[0] = 1.0  # read-only array
    with pytest.raises(AttributeError):
        s.name = "y"
    assert s == WindSeries([0.0, 1.0], [5.0, 6.0])
    assert s != WindSeries([0.0, 1.0], [5.0, 6.5])


@pytest.mark.parametrize(
    ("time", "speed", "match"),
    [
        ([0.0, 1.0, np.nan], [1.0, 2.0, 3.0], r"time must contain only finite.*index 2"),
        ([0.0, 1.0, 2.0], [1.0, np.inf, 3.0], r"wind_speed must contain only finite.*index 1"),
        ([0.0, 2.0, 1.0], [1.0, 2.0, 3.0], r"time must be strictly increasing.*entry 2"),
        ([0.0, 1.0, 1.0], [1.0, 2.0, 3.0], r"time must be strictly increasing.*entry 2"),
        ([0.0, 1.0, 2.0], [1.0, 0.0, 3.0], r"wind_speed must be > 0.*index 1"),
        ([0.0, 1.0, 2.0], [1.0, 2.0, -3.0], r"wind_speed must be > 0.*index 2"),
        ([0.0, 1.0, 2.0], [1.0, 2.0], r"same length, got 3 and 2"),
        ([0.0], [1.0], r"at least 2 samples"),
        ([[0.0, 1.0]], [[1.0, 2.0]], r"time must be one-dimensional"),
        (["a", "b"], [1.0, 2.0], r"time must be a vector of numbers"),
    ],
)
def test_series_validation(time, speed, match):
    with pytest.raises(ValueError, match=match):
        WindSeries(time, speed)


def test_series_bad_name_and_bad_t():
    with pytest.raises(TypeError, match="name must be a string"):
        WindSeries([0.0, 1.0], [1.0, 1.0], name=3)
    s = WindSeries([0.0, 1.0], [1.0, 2.0])
    with pytest.raises(ValueError, match="t must be a finite number"):
        s(float("nan"))
    with pytest.raises(ValueError, match=r"t must contain only finite.*index 1"):
        s([0.5, np.nan])


def test_series_statistics():
    s = WindSeries([0.0, 1.0, 3.0], [2.0, 4.0, 4.0])
    # trapezoid: (3 + 8) / 3
    assert s.mean() == pytest.approx(11.0 / 3.0)
    assert s.std() > 0


# ---------------------------------------------------------------------------
# CSV
# ---------------------------------------------------------------------------


def test_csv_round_trip(tmp_path):
    s = w.turbulent_wind(10.0, 20.0, 0.05, seed=7)
    path = tmp_path / "wind.csv"
    s.to_csv(path)
    back = WindSeries.from_csv(path)
    assert back == s  # bit-identical arrays, same name
    assert back.time.tobytes() == s.time.tobytes()
    assert WindSeries.from_csv(path, name="other").name == "other"
    unnamed = WindSeries([0.5, 1.5], [3.0, 4.0])
    unnamed.to_csv(path)
    assert WindSeries.from_csv(path) == unnamed


def test_csv_column_order_extras_and_comments(tmp_path):
    path = tmp_path / "w.csv"
    path.write_text("# logged at the met mast\n\nwind_speed, time ,dir\n7.0,100.0,270\n8.0,101.0,271\n\n")
    s = WindSeries.from_csv(path)
    np.testing.assert_array_equal(s.time, [100.0, 101.0])
    np.testing.assert_array_equal(s.wind_speed, [7.0, 8.0])
    assert s.name is None


def test_csv_errors(tmp_path):
    p = tmp_path / "a.csv"
    p.write_text("t,wind_speed\n0,1\n1,2\n")
    with pytest.raises(ValueError, match=r"a\.csv.*lacks the column 'time'"):
        WindSeries.from_csv(p)
    p.write_text("time,speed\n0,1\n1,2\n")
    with pytest.raises(ValueError, match=r"a\.csv.*lacks the column 'wind_speed'"):
        WindSeries.from_csv(p)
    p.write_text("time,wind_speed\n0,1\n1,x2\n")
    with pytest.raises(ValueError, match=r"a\.csv, line 3: column 'wind_speed' must be a number, got 'x2'"):
        WindSeries.from_csv(p)
    p.write_text("time,wind_speed\n0,1\n1\n")
    with pytest.raises(ValueError, match=r"a\.csv, line 3: column 'wind_speed' must be a number, got ''"):
        WindSeries.from_csv(p)
    p.write_text("# only a comment\n")
    with pytest.raises(ValueError, match=r"a\.csv: no header row"):
        WindSeries.from_csv(p)
    p.write_text("time,wind_speed\n0,1\n2,2\n1,3\n")
    with pytest.raises(ValueError, match=r"a\.csv: time must be strictly increasing"):
        WindSeries.from_csv(p)
    p.write_text("time,wind_speed\n0,1\n1,-2\n")
    with pytest.raises(ValueError, match=r"a\.csv: wind_speed must be > 0.*index 1"):
        WindSeries.from_csv(p)


def test_csv_with_a_byte_order_mark_is_read(tmp_path):
    # issue 10, item 8: spreadsheet programs write a UTF-8 byte-order mark before the header
    p = tmp_path / "bom.csv"
    p.write_bytes("\ufefftime,wind_speed\n0,16\n1,17\n".encode("utf-8"))
    s = WindSeries.from_csv(p)
    np.testing.assert_array_equal(s.wind_speed, [16.0, 17.0])


def test_binary_wind_file_names_the_file(tmp_path):
    # issue 10, item 8: a UTF-8 decode error without the file's name
    p = tmp_path / "wind.bin"
    p.write_bytes(bytes(range(256)) * 4)
    with pytest.raises(ValueError, match=r"wind\.bin: not a UTF-8 text file \(byte 128"):
        WindSeries.from_csv(p)
    p.write_bytes(b"time,wind_speed\n0,1\x00\n")
    with pytest.raises(ValueError, match=r"wind\.bin: contains NUL characters"):
        WindSeries.from_csv(p)


def test_generated_series_sizes_are_limited():
    # issue 10, item 5: a 1e9 s series would allocate 2e10 samples
    with pytest.raises(ValueError, match=r"too many wind samples: duration / dt = 1e\+09 s / 0.05 s"):
        w.turbulent_wind(16.0, 1e9, 0.05, seed=1)


# ---------------------------------------------------------------------------
# Deterministic series
# ---------------------------------------------------------------------------


def test_constant_wind():
    s = w.constant_wind(11.4, 10.0, 0.1)
    assert len(s) == 101 and s.duration == pytest.approx(10.0)
    assert np.all(s.wind_speed == 11.4)
    # duration not a multiple of dt: extended to the next multiple
    assert w.constant_wind(5.0, 1.0, 0.3).t_end == pytest.approx(1.2)
    assert len(w.constant_wind(5.0, 1.0, 1.0)) == 2


def test_step_wind():
    s = w.step_wind([10.0, 14.0, 12.0], [5.0, 20.0], 30.0, 0.1)
    assert s(5.0) == 10.0  # starts exactly at the step time
    assert s(5.1) == pytest.approx(14.0)  # reached one dt later
    assert s(5.05) == pytest.approx(12.0)
    assert s(19.9) == pytest.approx(14.0) and s(20.1) == pytest.approx(12.0)
    assert s(0.0) == 10.0 and s(30.0) == 12.0
    assert w.step_wind([8.0, 9.0], 2.0, 4.0, 1.0).wind_speed.tolist() == [8.0, 8.0, 8.0, 9.0, 9.0]


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (dict(levels=[10.0, 12.0], step_times=[1.0, 2.0]), r"levels must have one entry more"),
        (dict(levels=[10.0, 0.0], step_times=[1.0]), r"levels must be > 0.*index 1"),
        (dict(levels=[1.0, 2.0, 3.0], step_times=[3.0, 2.0]), r"step_times must be strictly increasing"),
        (dict(levels=[1.0, 2.0], step_times=[10.0]), r"step_times must lie in \[0, duration=10\)"),
        (dict(levels=[1.0, 2.0], step_times=[-1.0]), r"step_times must lie in"),
        (dict(levels=[1.0, 2.0], step_times=[1.0], duration=0.0), r"duration must be > 0"),
        (dict(levels=[1.0, 2.0], step_times=[1.0], dt=-0.1), r"dt must be > 0"),
        (dict(levels=[1.0, 2.0], step_times=[1.0], dt=20.0), r"dt must not exceed duration"),
    ],
)
def test_step_wind_errors(kwargs, match):
    args = dict(duration=10.0, dt=0.1) | kwargs
    with pytest.raises(ValueError, match=match):
        w.step_wind(**args)


@pytest.mark.parametrize(
    ("args", "match"),
    [
        ((0.0, 10.0), r"speed must be > 0"),
        ((-3.0, 10.0), r"speed must be > 0"),
        ((5.0, -1.0), r"duration must be > 0"),
        ((5.0, 0.0), r"duration must be > 0"),
        ((5.0, 10.0, 0.0), r"dt must be > 0"),
        ((5.0, 10.0, 11.0), r"dt must not exceed duration"),
        ((5.0, float("nan")), r"duration must be a finite number"),
    ],
)
def test_constant_wind_errors(args, match):
    with pytest.raises(ValueError, match=match):
        w.constant_wind(*args)


# ---------------------------------------------------------------------------
# Turbulence
# ---------------------------------------------------------------------------


def test_turbulence_exact_statistics():
    # scaling='exact' (default): realised mean and std are exact, for any seed
    sig = w.sigma_1(12.0, "B")
    for seed in (0, 1, 2):
        s = w.turbulent_wind(12.0, 100.0, 0.05, seed=seed)
        assert len(s) == 2001 and s.t_start == 0.0 and s.t_end == pytest.approx(100.0)
        assert s.wind_speed[-1] == s.wind_speed[0]  # periodic
        assert np.mean(s.wind_speed[:-1]) == pytest.approx(12.0, rel=1e-12)
        assert np.std(s.wind_speed[:-1]) == pytest.approx(sig, rel=1e-12)
        assert s.mean() == pytest.approx(12.0, rel=1e-12)
        assert s.std() == pytest.approx(sig, rel=1e-12)
    s = w.turbulent_wind(18.0, 600.0, seed=4, category="A")
    assert s.std() == pytest.approx(0.16 * (0.75 * 18 + 5.6), rel=1e-12)
    s = w.turbulent_wind(18.0, 60.0, seed=4, sigma=1.5)
    assert s.std() == pytest.approx(1.5, rel=1e-12)


def test_turbulence_spectrum_mode_std():
    # scaling='spectrum': the std is sigma_1 times the root of the resolved part of the
    # Kaimal spectrum (frequencies k/T, k = 1 .. N/2 - 1), again the same for every seed
    n, dt = 12000, 0.05
    T = n * dt
    f = np.arange(1, n // 2) / T
    resolved = np.sum(w.kaimal_spectrum(f, 12.0, 2.044, 90.0)) / T
    s = w.turbulent_wind(12.0, T, dt, seed=5, scaling="spectrum")
    assert s.std() ** 2 == pytest.approx(resolved, rel=1e-10)
    # between 85 and 95 % of sigma_1^2 for 10 min (closed-form integral from 1/T: 0.896)
    assert 0.85 * 2.044**2 < resolved < 0.95 * 2.044**2


def _welch_ratio(scaling, seeds, T=600.0, dt=0.05, band=(0.02, 1.0)):
    v, sig, z = 12.0, w.sigma_1(12.0, "B"), 90.0
    ratios = []
    for seed in seeds:
        s = w.turbulent_wind(v, T, dt, seed=seed, scaling=scaling)
        f, p = welch(s.wind_speed[:-1], fs=1 / dt, nperseg=2048)
        sel = (f >= band[0]) & (f <= band[1])
        ratios.append(p[sel] / w.kaimal_spectrum(f[sel], v, sig, z))
    # least-squares level in log space over the band, averaged over seeds
    return float(np.exp(np.mean(np.log(np.mean(ratios, axis=0)))))


def test_turbulence_spectrum_matches_kaimal():
    # Welch PSD in 0.02..1 Hz over 3 seeds; the 'spectrum' mode reproduces the Kaimal
    # level, the 'exact' mode the Kaimal shape scaled by sigma^2 / resolved variance
    r_spec = _welch_ratio("spectrum", (11, 12, 13))
    assert r_spec == pytest.approx(1.0, abs=0.2)
    r_exact = _welch_ratio("exact", (11, 12, 13))
    s_spec = w.turbulent_wind(12.0, 600.0, seed=1, scaling="spectrum")
    level = (w.sigma_1(12.0) / s_spec.std()) ** 2  # 1.10 for 600 s
    assert r_exact / r_spec == pytest.approx(level, rel=1e-6)
    assert level == pytest.approx(1.10, abs=0.01)
    # and the shape: the slope in the inertial range is -5/3 within 10 %
    s = w.turbulent_wind(12.0, 600.0, seed=3, scaling="spectrum")
    f, p = welch(s.wind_speed[:-1], fs=20.0, nperseg=2048)
    sel = (f >= 0.5) & (f <= 5.0)
    slope = np.polyfit(np.log(f[sel]), np.log(p[sel]), 1)[0]
    assert slope == pytest.approx(-5 / 3, rel=0.1)


def test_turbulence_roughly_gaussian():
    s = w.turbulent_wind(12.0, 600.0, seed=9)
    x = (s.wind_speed[:-1] - 12.0) / w.sigma_1(12.0)
    skew = np.mean(x**3)
    kurt = np.mean(x**4)
    # one 10-min record: low-frequency components dominate, so loose bounds
    assert abs(skew) < 0.6 and 2.0 < kurt < 4.5


def test_turbulence_determinism():
    a = w.turbulent_wind(12.0, 100.0, seed=42)
    b = w.turbulent_wind(12.0, 100.0, seed=42)
    c = w.turbulent_wind(12.0, 100.0, seed=43)
    assert a.wind_speed.tobytes() == b.wind_speed.tobytes()
    assert a.time.tobytes() == b.time.tobytes()
    assert a.wind_speed.tobytes() != c.wind_speed.tobytes()
    assert w.turbulent_wind(12.0, 100.0, seed=np.int64(42)) == a


def test_turbulence_refuses_nonpositive_speed():
    # 2 m/s with a 2 m/s standard deviation reaches 0 somewhere for seed 0
    with pytest.raises(ValueError, match=r"seed=0 reaches .* m/s at t=.*Nothing is clipped"):
        w.turbulent_wind(2.0, 600.0, seed=0, sigma=2.0)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (dict(mean_speed=0.0), r"mean_speed must be > 0"),
        (dict(mean_speed=-5.0), r"mean_speed must be > 0"),
        (dict(duration=0.0), r"duration must be > 0"),
        (dict(dt=0.0), r"dt must be > 0"),
        (dict(dt=200.0), r"dt must not exceed duration"),
        (dict(dt=50.0), r"at least 3 sample intervals"),
        (dict(seed=None), r"seed is required"),
        (dict(seed=-1), r"seed must be a non-negative integer"),
        (dict(category="D"), r"category must be an IEC 61400-1 turbulence category"),
        (dict(hub_height=0.0), r"hub_height must be > 0"),
        (dict(sigma=-1.0), r"sigma must be > 0"),
        (dict(sigma=1.0, category="Z"), r"category must be"),
        (dict(scaling="expectation"), r"scaling must be 'exact' or 'spectrum'"),
    ],
)
def test_turbulence_errors(kwargs, match):
    args = dict(mean_speed=12.0, duration=100.0, dt=0.05, seed=1) | kwargs
    with pytest.raises(ValueError, match=match):
        w.turbulent_wind(**args)


@pytest.mark.parametrize("seed", [1.5, True, "1"])
def test_turbulence_seed_of_the_wrong_type(seed):
    with pytest.raises(TypeError, match=f"seed must be a non-negative integer, got {seed!r}"):
        w.turbulent_wind(12.0, 100.0, 0.05, seed=seed)


def test_a_category_that_is_not_a_string_is_a_type_error():
    with pytest.raises(TypeError, match=r"category must be a string"):
        w.turbulent_wind(mean_speed=12.0, duration=100.0, dt=0.05, seed=1, category=2)


def test_iec_name_errors():
    with pytest.raises(ValueError, match=r"wind_class must be an IEC 61400-1 wind turbine class.*'IV'"):
        w.reference_wind_speed("IV")
    with pytest.raises(ValueError, match=r"wind_class must be"):
        w.IECClass("S", "B")
    with pytest.raises(ValueError, match=r"v_hub must be > 0"):
        w.sigma_1(0.0)
    with pytest.raises(ValueError, match=r"v_hub must be > 0.*index 1"):
        w.sigma_1([3.0, -1.0])
    with pytest.raises(ValueError, match=r"f must be >= 0"):
        w.kaimal_spectrum(-0.1, 12.0, 2.0)
    with pytest.raises(ValueError, match=r"sigma must be > 0"):
        w.kaimal_spectrum(0.1, 12.0, 0.0)
    with pytest.raises(ValueError, match=r"hub_height must be > 0"):
        w.turbulence_scale(-90.0)


# ---------------------------------------------------------------------------
# Rotor-effective filter
# ---------------------------------------------------------------------------


def test_rotor_filter_step_response():
    # first-order low-pass, tau = gamma R / V_mean: step from 10 to 12 m/s
    s = w.step_wind([10.0, 12.0], [10.0], 60.0, 0.01)
    tau = 1.3 * 63.0 / 11.0
    r = w.rotor_effective_filter(s, 63.0, mean_speed=11.0)
    assert r.name.endswith(f"(tau={tau:.3g} s)")
    np.testing.assert_array_equal(r.time, s.time)
    assert r(10.0) == pytest.approx(10.0)
    # exact solution for the ramp [10, 10.01] followed by a constant input
    for t in (15.0, 30.0, 50.0):
        exact = 12.0 - 2.0 * (tau / 0.01) * (np.exp(-(t - 10.01) / tau) - np.exp(-(t - 10.0) / tau))
        assert r(t) == pytest.approx(exact, rel=1e-9)
    # non-uniform grid gives the same values at shared times
    nonuni = WindSeries(np.r_[s.time[:1001], s.time[1001::7]], np.r_[s.wind_speed[:1001], s.wind_speed[1001::7]])
    r2 = w.rotor_effective_filter(nonuni, 63.0, mean_speed=11.0)
    t_shared = s.time[1001 + 7 * 571]  # 49.98 s, a sample of both grids
    assert r2(t_shared) == pytest.approx(r(t_shared), rel=1e-12)


def test_rotor_filter_reduces_high_frequency():
    s = w.turbulent_wind(12.0, 600.0, seed=2)
    r = w.rotor_effective_filter(s)
    assert r.mean() == pytest.approx(s.mean(), abs=0.2)
    assert r.std() < s.std()
    assert np.std(np.diff(r.wind_speed)) < 0.05 * np.std(np.diff(s.wind_speed))
    assert np.all(r.wind_speed > 0)


def test_rotor_filter_errors():
    s = w.constant_wind(10.0, 10.0)
    with pytest.raises(TypeError, match=r"series must be a WindSeries"):
        w.rotor_effective_filter([1.0, 2.0])
    with pytest.raises(ValueError, match=r"rotor_radius must be > 0"):
        w.rotor_effective_filter(s, 0.0)
    with pytest.raises(ValueError, match=r"gamma must be > 0"):
        w.rotor_effective_filter(s, gamma=-1.0)
    with pytest.raises(ValueError, match=r"mean_speed must be > 0"):
        w.rotor_effective_filter(s, mean_speed=0.0)


# ---------------------------------------------------------------------------
# Extreme operating gust (IEC 61400-1 ed. 3, 6.3.2.2, eqs. 16 and 17)
# ---------------------------------------------------------------------------

# Hand computation for V_hub = 12 m/s, class I B, z = 90 m, D = 126 m:
#   sigma_1  = 0.14 (0.75 * 12 + 5.6)            = 2.044 m/s   (NTM, a std, not I_ref)
#   Lambda_1 = 42 m                              (z > 60 m)
#   V_e1     = 0.8 * 1.4 * 50                    = 56 m/s
#   3.3 sigma_1 / (1 + 0.1 D / Lambda_1)         = 6.7452 / 1.3 = 5.188615 m/s
#   1.35 (V_e1 - V_hub) = 1.35 * 44              = 59.4 m/s
#   V_gust = min(59.4, 5.188615)                 = 5.188615 m/s
# A variant that puts I_ref = 0.14 in place of sigma_1 would give 0.355 m/s.
V_GUST_12 = 3.3 * 2.044 / 1.3

# Extremes of g(x) = sin(3 pi x)(1 - cos(2 pi x)) on [0, 1]: at x = 1/2,
# g = sin(3 pi / 2)(1 - cos pi) = -1 * 2 = -2 (gust peak); the maximum,
# where dg/dx = 0 near x = 0.234, is 0.724486 (root of dg/dx found with
# brentq in test_eog_shape_constant, independently of wtmrc).
G_MAX = 0.7244860247


def test_eog_amplitude_hand_value():
    assert V_GUST_12 == pytest.approx(5.18862, abs=1e-5)
    assert w.eog_amplitude(12.0) == pytest.approx(V_GUST_12, rel=1e-12)
    assert w.eog_amplitude(12.0, "I", "B", 90.0, 126.0) == pytest.approx(5.188615, abs=1e-6)
    # the other branch: close to V_e1 the 1.35 (V_e1 - V_hub) term is the smaller
    assert w.eog_amplitude(54.0) == pytest.approx(1.35 * 2.0)
    # low hub: Lambda_1 = 0.7 * 40 = 28 m, class III A, D = 40 m, V = 8 m/s
    sig = 0.16 * (0.75 * 8 + 5.6)
    assert w.eog_amplitude(8.0, "III", "A", 40.0, 40.0) == pytest.approx(3.3 * sig / (1 + 0.1 * 40 / 28))


def test_eog_shape_constant():
    # dg/dx = 3 pi cos(3 pi x)(1 - cos 2 pi x) + 2 pi sin(3 pi x) sin(2 pi x) = 0 near 0.234
    def dg(x):
        return 3 * np.pi * np.cos(3 * np.pi * x) * (1 - np.cos(2 * np.pi * x)) + 2 * np.pi * np.sin(
            3 * np.pi * x
        ) * np.sin(2 * np.pi * x)

    x_star = brentq(dg, 0.1, 0.3, xtol=1e-14)
    g_star = np.sin(3 * np.pi * x_star) * (1 - np.cos(2 * np.pi * x_star))
    assert x_star == pytest.approx(0.2340579, abs=1e-7)
    assert g_star == pytest.approx(G_MAX, abs=1e-9)
    # the module's constant matches the independent value
    assert w.EOG_SHAPE_MAX == pytest.approx(g_star, abs=1e-12)
    assert w.EOG_SHAPE_MIN == -2.0


def test_eog_series():
    s = w.extreme_operating_gust(12.0, t_start=10.0, duration=40.0, dt=0.001)
    vg = V_GUST_12
    # starts and ends at V_hub, exactly V_hub outside the gust
    assert s(0.0) == 12.0 and s(10.0) == pytest.approx(12.0, abs=1e-12)
    assert s(20.5) == pytest.approx(12.0, abs=1e-9) and s(40.0) == 12.0
    assert np.all(s.wind_speed[s.time < 10.0] == 12.0)
    assert np.all(s.wind_speed[s.time > 20.5 + 1e-9] == 12.0)
    # peak rise 0.74 V_gust at t_start + T/2 = 15.25 s
    assert s.wind_speed.max() == pytest.approx(12.0 + 0.74 * vg, abs=1e-9)  # 15.8396 m/s
    assert s.time[np.argmax(s.wind_speed)] == pytest.approx(15.25, abs=1e-9)
    # dips 0.37 * 0.724486 V_gust = 1.39087 m/s below V_hub, at tau = 0.234 T and 0.766 T
    assert s.wind_speed.min() == pytest.approx(12.0 - 0.37 * G_MAX * vg, abs=1e-6)  # 10.6091 m/s
    assert s.wind_speed.min() == pytest.approx(10.6091, abs=1e-4)
    assert s.wind_speed.min() < 11.4  # below the NREL 5 MW rated wind speed
    assert s(10.0 + 0.2340579 * 10.5) == pytest.approx(s(10.0 + 0.7659421 * 10.5), abs=1e-9)
    # a point by hand: tau = T/4 -> g = sin(3 pi/4)(1 - cos(pi/2)) = sqrt(2)/2
    assert s(10.0 + 10.5 / 4) == pytest.approx(12.0 - 0.37 * vg * math.sqrt(2) / 2, abs=1e-9)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (dict(v_hub=0.0), r"v_hub must be > 0"),
        (dict(v_hub=56.0), r"v_hub must be below V_e1 = 56 m/s"),
        (dict(v_hub=0.5), r"gust dip would reach <= 0"),
        (dict(wind_class="IV"), r"wind_class must be"),
        (dict(category="E"), r"category must be"),
        (dict(t_start=-1.0), r"t_start must be >= 0"),
        (dict(t_start=35.0), r"t_start \+ T must not exceed duration=40"),
        (dict(duration=-1.0), r"duration must be > 0"),
        (dict(dt=0.0), r"dt must be > 0"),
        (dict(dt=41.0), r"dt must not exceed duration"),
        (dict(T=0.0), r"T must be > 0"),
        (dict(rotor_diameter=-126.0), r"rotor_diameter must be > 0"),
        (dict(hub_height=0.0), r"hub_height must be > 0"),
    ],
)
def test_eog_errors(kwargs, match):
    args = dict(v_hub=12.0, t_start=10.0, duration=40.0, dt=0.05) | kwargs
    with pytest.raises(ValueError, match=match):
        w.extreme_operating_gust(**args)


def test_plant_wind_is_the_series_or_its_rotor_effective_wind():
    s = w.turbulent_wind(16.0, 30.0, 0.05, seed=4)
    assert w.plant_wind(s) is s and w.plant_wind(s, "point", 63.0) is s
    eff = w.plant_wind(s, "rotor-effective", 63.0)
    ref = w.rotor_effective_filter(s, 63.0)
    assert np.array_equal(eff.wind_speed, ref.wind_speed) and np.array_equal(eff.time, s.time)
    with pytest.raises(ValueError, match=r"wind_field must be one of point, rotor-effective, got 'Point'"):
        w.plant_wind(s, "Point")
    with pytest.raises(ValueError, match=r"wind_field must be one of point, rotor-effective, got None"):
        w.check_wind_field(None)


def test_check_wind_series_passes_a_series_and_names_a_wrong_type():
    s = w.constant_wind(10.0, 10.0)
    assert w.check_wind_series(s) is s
    with pytest.raises(TypeError, match=r"^wind must be a WindSeries, got float$"):
        w.check_wind_series(12.0)
    with pytest.raises(TypeError, match=r"^series must be a WindSeries, got list$"):
        w.check_wind_series([1.0], "series")
