"""The production scenario, the NREL torque law of the PI baseline and the power curve by bins."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from wtmrc.cli import main
from wtmrc.control.pi import PIBaseline
from wtmrc.plant.operating_strategy import (
    REPORT_CUT_IN_GENERATOR_SPEED,
    REPORT_REGION2_GENERATOR_SPEED,
    operating_strategy,
    strategy_operating_point,
    strategy_range,
    torque_law,
)
from wtmrc.plant.turbine import RPM, Aerodynamics, nrel5mw
from wtmrc.plant.turbines import load_turbine, to_toml
from wtmrc.plant.wind import WindSeries
from wtmrc.report import production as pr
from wtmrc.report import tables
from wtmrc.sim import kernel
from wtmrc.sim.simulator import simulate
from wtmrc.study import registry
from wtmrc.study import scenarios as sc
from wtmrc.study.montecarlo import monte_carlo
from wtmrc.study.power_curve import bin_power_curve, binned_power_curve, window_means

P = nrel5mw()
AERO = Aerodynamics(P)
STRATEGY = operating_strategy(AERO)


def _constant(v, duration=120.0):
    return WindSeries(np.array([0.0, duration]), np.array([v, v]))


# ------------------------------------------------------------------ the torque law, written once
def test_torque_law_is_the_reports_law_with_this_packages_constants():
    K, w_ci, w_2, w_t, w_sync, w_r, T_r = STRATEGY.law_parameters(P)
    assert (w_ci, w_2) == (REPORT_CUT_IN_GENERATOR_SPEED, REPORT_REGION2_GENERATOR_SPEED)
    assert torque_law(0.99 * w_ci, K, w_ci, w_2, w_t, w_sync, w_r, T_r) == 0.0
    assert torque_law(w_ci, K, w_ci, w_2, w_t, w_sync, w_r, T_r) == 0.0
    assert torque_law(w_2, K, w_ci, w_2, w_t, w_sync, w_r, T_r) == pytest.approx(K * w_2**2, rel=1e-14)
    assert torque_law(1000 * RPM, K, w_ci, w_2, w_t, w_sync, w_r, T_r) == K * (1000 * RPM) * (1000 * RPM)
    # region 2.5 meets the parabola at the transition speed, and reaches rated torque at rated speed
    assert torque_law(w_t, K, w_ci, w_2, w_t, w_sync, w_r, T_r) == pytest.approx(K * w_t**2, rel=1e-12)
    assert torque_law(np.nextafter(w_r, 0), K, w_ci, w_2, w_t, w_sync, w_r, T_r) == pytest.approx(T_r, rel=1e-12)
    assert torque_law(1.2 * w_r, K, w_ci, w_2, w_t, w_sync, w_r, T_r) == T_r
    w = np.linspace(0.0, 1.3 * w_r, 2001)
    assert np.array_equal(STRATEGY.generator_torque(P, w), [torque_law(x, K, w_ci, w_2, w_t, w_sync, w_r, T_r) for x in w])


def _pi_torque(controller, omega_g, law):
    """The torque demand of the PI's law ``law`` (Python or compiled) at rated references, integrator at fine."""
    s = np.array([omega_g / P.n_G, omega_g, 0.0, 0.0, P.beta_min, 8.0])
    return law(controller.kernel_parameters, s, 8.0, P.omega_r_rated, P.T_g_rated)[1]


@pytest.mark.parametrize("law", [lambda: registry.pi("pi").law_command, lambda: kernel.compiled().pi_command],
                         ids=["python", "compiled"])
def test_the_pis_nrel_law_is_the_strategys_in_python_and_in_the_kernel(law):
    c = registry.pi("pi").with_partial_load("nrel")
    f = law()
    speeds = np.linspace(600 * RPM, P.omega_g_rated * (1 - 1e-9), 400)
    want = STRATEGY.generator_torque(P, speeds)
    got = np.array([_pi_torque(c, w, f) for w in speeds])
    assert np.array_equal(got, want)


@pytest.mark.parametrize("law", [lambda: registry.pi("pi").law_command, lambda: kernel.compiled().pi_command],
                         ids=["python", "compiled"])
def test_the_pis_nrel_law_is_capped_at_the_references_power(law):
    c = registry.pi("pi").with_partial_load("nrel")
    f = law()
    share = 0.3   # a power setpoint of 0.3 p.u.: the torque reference at rated speed
    for rpm in (700.0, 900.0, 1100.0):
        w = rpm * RPM
        s = np.array([w / P.n_G, w, 0.0, 0.0, P.beta_min, 8.0])
        T = f(c.kernel_parameters, s, 8.0, P.omega_r_rated, share * P.T_g_rated)[1]
        want = min(float(STRATEGY.generator_torque(P, w)), share * P.T_g_rated * P.omega_g_rated / w)
        assert T == pytest.approx(want, rel=1e-12), rpm
    assert T * w == pytest.approx(share * P.T_g_rated * P.omega_g_rated)  # 1100 rpm: the power, not the torque


def test_the_fallback_differs_from_the_strategys_law_only_in_region_1_5():
    old, new = registry.pi("pi"), registry.pi("pi").with_partial_load("nrel")
    assert old.partial_load is True and new.partial_load == "nrel" and old.kernel_parameters[3] == 1.0
    f = old.law_command
    w_t = STRATEGY.transition_speed(P)
    for rpm in (900.0, 1000.0, 1140.0, 1150.0, 1170.0):
        w = rpm * RPM
        assert _pi_torque(old, w, f) == pytest.approx(_pi_torque(new, w, f), rel=1e-12), rpm
    assert w_t / RPM > 1140.0
    for rpm in (680.0, 750.0, 850.0):  # region 1.5: the fallback keeps the parabola, above the strategy's line
        assert _pi_torque(old, rpm * RPM, f) > 1.05 * _pi_torque(new, rpm * RPM, f), rpm


def test_partial_load_values_are_checked():
    with pytest.raises(ValueError, match="partial_load must be True, False or 'nrel', got 'jonkman'"):
        registry.pi("pi").with_partial_load("jonkman")


class _PythonPI(PIBaseline):
    """A subclass: the simulator runs it in its Python loop (the kernel only compiles the built-in class)."""


@pytest.mark.parametrize("v", [4.0, 7.0, 10.0, 11.2])
def test_the_pi_holds_the_strategys_steady_state_below_rated_compiled_and_in_python(v):
    op = strategy_operating_point(AERO, v)
    runs = []
    for c in (registry.pi("pi").with_partial_load("nrel"),
              _PythonPI(registry.pi("pi").schedule, P, partial_load="nrel")):
        r = simulate(c, v, duration=20.0, initial_wind=v, initial_point=op)
        assert not r.diverged
        assert np.max(np.abs(r.rotor_speed - op.rotor_speed)) < 1e-9 * op.rotor_speed
        assert np.max(np.abs(r.electrical_power - op.electrical_power)) < 1e-6 * op.electrical_power
        assert np.all(r.pitch_deg == 0.0)
        runs.append(r)
    assert np.allclose(runs[0].generator_torque, runs[1].generator_torque, rtol=1e-12, atol=0.0)


def test_the_fallback_has_no_bumpless_start_in_region_1_5():
    op = strategy_operating_point(AERO, 5.0)  # 730 rpm: region 1.5
    with pytest.raises(ValueError, match="no bumpless start below rated.*partial_load='nrel'"):
        simulate(registry.pi("pi"), 5.0, duration=1.0, initial_wind=5.0, initial_point=op)


def test_initial_point_must_be_at_the_initial_wind():
    op = strategy_operating_point(AERO, 8.0)
    with pytest.raises(ValueError, match="initial_point is the steady state at 8.0 m/s.*initial_wind = 9.0"):
        simulate(registry.pi("pi"), 9.0, duration=1.0, initial_wind=9.0, initial_point=op)
    with pytest.raises(TypeError, match="initial_point must be an OperatingPoint"):
        simulate(registry.pi("pi"), 8.0, duration=1.0, initial_point=(1.0, 2.0))


# ------------------------------------------------------------------ the production scenario
def test_production_starts_in_the_strategys_steady_state_at_rated_references():
    r = sc.production(8.0, controller="pi", seed=3, duration=30.0, wind_field="rotor-effective")
    op = strategy_operating_point(AERO, 8.0)
    assert r.rotor_speed[0] == op.rotor_speed and r.generator_torque[0] == op.generator_torque
    assert np.all(r.generator_torque_ref == P.T_g_rated) and np.all(r.rotor_speed_ref == P.omega_r_rated)
    assert np.all(r.pitch_deg == 0.0) and not r.diverged  # 8 m/s: fine pitch throughout
    # the same wind as the turbulent scenario of the same seed and field (without its torque steps)
    _, wind_t, _ = sc.turbulent_run(8.0, seed=3, duration=30.0, controller="pi", wind_field="rotor-effective")
    _, wind_p, _ = sc.production_run(8.0, seed=3, duration=30.0, controller="pi", wind_field="rotor-effective")
    assert np.array_equal(wind_t.wind_speed, wind_p.wind_speed) and np.array_equal(wind_t.time, wind_p.time)


def test_the_scenarios_over_the_region_default_to_the_rotor_effective_wind():
    # production and setpoint: the rotor-effective wind on every turbine; turbulent: the turbine's (point here)
    def wind(run, **kw):
        return run(8.0, seed=3, duration=30.0, controller="pi", **kw)[1].wind_speed

    effective = wind(sc.production_run, wind_field="rotor-effective")
    assert sc.STRATEGY_WIND_FIELD == "rotor-effective"
    assert np.array_equal(wind(sc.production_run), effective) and np.array_equal(wind(sc.setpoint_run), effective)
    assert not np.array_equal(wind(sc.production_run, wind_field="point"), effective)
    assert np.array_equal(wind(sc.turbulent_run), wind(sc.turbulent_run, wind_field="point"))
    from wtmrc.study.montecarlo import CampaignOptions
    assert CampaignOptions(seeds=1, controllers=("pi",), scenario="production").wind_field == "rotor-effective"
    assert CampaignOptions(seeds=1, controllers=("pi",)).wind_field == "point"


def test_production_runs_the_pi_with_the_strategys_law_and_leaves_turbulent_alone():
    ctrl, _, options = sc.production_run(8.0, controller="pi", duration=10.0)
    assert isinstance(ctrl, PIBaseline) and ctrl.partial_load == "nrel"
    assert options["initial_point"] == strategy_operating_point(AERO, 8.0)
    ctrl, _, options = sc.turbulent_run(16.0, controller="pi", duration=10.0)
    assert ctrl.partial_load is True and "initial_point" not in options


def test_production_full_load_matches_the_full_load_start():
    _, _, options = sc.production_run(16.0, controller="pi", duration=10.0)
    assert options["initial_point"].pitch > 0.1 and options["initial_point"].rotor_speed == P.omega_r_rated


@pytest.mark.parametrize("controller, match", [
    ("mrc-2dof", (r"controller 'mrc-2dof' runs in full load only \(12 \.\. 25 m/s: the full-load region and its "
                  r"rules\); the production scenario at wind_speed = 8 m/s needs a controller that runs below rated")),
    ("pi-fl", r"controller 'pi-fl' runs in full load only \(11.4471 \.\. 25 m/s: the full-load region\)"),
])
def test_production_refuses_full_load_controllers_below_their_range_before_any_work(controller, match, monkeypatch):
    def no_work(*args, **kwargs):
        raise AssertionError("a controller was built")

    monkeypatch.setattr(sc, "resolve", no_work)
    monkeypatch.setattr(sc, "turbulent_wind", no_work)
    with pytest.raises(ValueError, match=match):
        sc.production(8.0, controller=controller)
    with pytest.raises(ValueError, match=match):
        sc.run("production", wind_speed=8.0, controller=controller, seed=2)


def test_production_range_is_cut_in_to_cut_out_where_the_table_holds():
    lo, hi = sc.production_range("pi")
    assert (lo, hi) == strategy_range(AERO) and 3.18 < lo < 3.19 and hi == 25.0
    assert sc.production_range("rosco") == (lo, hi)
    assert sc.production_range("mrc-2dof") == (12.0, 25.0)
    with pytest.raises(ValueError, match=r"wind_speed must lie in \[3.18707, 25\] m/s for controller 'pi'"):
        sc.run("production", wind_speed=3.0, controller="pi")
    with pytest.raises(ValueError, match="does not fit it"):
        sc.check_production_speed("pi", 8.0, turbine="iea15mw")


# ------------------------------------------------------------------ the power curve by bins
def test_window_means_of_a_ramp_are_its_midpoints():
    t = np.linspace(0.0, 600.0, 30001)
    means = window_means(t, 4.0 + t / 300.0, 60.0, t_start=30.0)
    assert means.size == 9  # 30 .. 570 s: nine whole windows, the last 30 s left out
    assert np.allclose(means, 4.0 + (30.0 + 60.0 * np.arange(9) + 30.0) / 300.0, rtol=0, atol=1e-12)


@pytest.mark.parametrize("window, t_start, match", [
    (0.0, None, "window must be > 0"),
    (700.0, None, "no whole window"),
    (60.0, 600.0, "t_start must lie in the record"),
])
def test_window_means_are_checked(window, t_start, match):
    t = np.linspace(0.0, 600.0, 601)
    with pytest.raises(ValueError, match=match):
        window_means(t, t, window, t_start=t_start)


def test_bins_are_half_metre_wide_centred_on_multiples_of_a_half():
    v = np.array([3.74, 3.76, 4.24, 4.26, 4.2499, 11.75, 11.76])
    p = np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0])
    curve = bin_power_curve(v, p)
    assert curve.bin_centre.tolist() == [3.5, 4.0, 4.5, 12.0]
    assert curve.count.tolist() == [1, 3, 1, 2]
    assert curve.wind_speed.tolist() == pytest.approx([3.74, (3.76 + 4.24 + 4.2499) / 3, 4.26, 11.755])
    assert curve.electrical_power.tolist() == pytest.approx([1.0, (2.0 + 3.0 + 5.0) / 3, 4.0, 6.5])
    with pytest.raises(ValueError, match="same length"):
        bin_power_curve(v, p[:-1])
    with pytest.raises(ValueError, match="finite"):
        bin_power_curve([math.nan], [1.0])


def test_binned_power_curve_of_synthetic_runs():
    t = np.linspace(0.0, 240.0, 2401)
    # two runs: constant 5 m/s with 1 MW, and a square wave between 6 and 8 m/s every 60 s with v**3 kW
    square = np.where((t // 60.0) % 2 == 0, 6.0, 8.0)
    runs = [SimpleNamespace(time=t, wind_speed=np.full_like(t, 5.0), electrical_power=np.full_like(t, 1e6),
                            diverged=False),
            SimpleNamespace(time=t, wind_speed=square, electrical_power=1e3 * square**3, diverged=False)]
    curve = binned_power_curve(runs, 60.0, t_start=0.0)
    # the square wave's windows are 6 or 8 m/s except for the sample at each switch (trapezoid: 0.1 s ramps)
    assert curve.bin_centre.tolist() == [5.0, 6.0, 8.0] and curve.count.tolist() == [4, 2, 2]
    assert curve.electrical_power[0] == pytest.approx(1e6, rel=1e-12)
    assert curve.wind_speed[1] == pytest.approx(6.0, abs=2e-3) and curve.wind_speed[2] == pytest.approx(8.0, abs=2e-3)
    assert curve.electrical_power[2] == pytest.approx(512e3, rel=2e-3)
    assert curve.rows()[0] == {"bin_centre": 5.0, "wind_speed": pytest.approx(5.0), "electrical_power":
                               pytest.approx(1e6), "count": 4}
    with pytest.raises(ValueError, match="run 1 diverged"):
        binned_power_curve([runs[0], SimpleNamespace(**{**vars(runs[1]), "diverged": True, "message": "x"})])


# ------------------------------------------------------------------ the study and the command line
def test_production_study_rows_and_figure():
    from wtmrc.plant.operating_strategy import strategy_curve
    from wtmrc.report.plots.production import plot_power_curves
    from wtmrc.report.production import (
        production_curve_rows,
        production_rows,
        production_study,
    )

    study = production_study(("pi", "rosco"), (8.0, 14.0), (1, 2), duration=120.0, window=30.0, t_start=30.0)
    assert study.divergences() == {("pi", 8.0): 0, ("pi", 14.0): 0, ("rosco", 8.0): 0, ("rosco", 14.0): 0}
    rows = production_rows(study)
    assert [r["wind_speed"] for r in rows] == [8.0, 14.0] and rows[1]["static_power"] == pytest.approx(5e6)
    for r in rows:
        d = [study.run("pi", r["wind_speed"], s).mean_power - study.run("rosco", r["wind_speed"], s).mean_power
             for s in (1, 2)]
        assert r["difference"] == pytest.approx(np.mean(d)) and r["pi_n"] == r["rosco_n"] == 2
    curve_rows = production_curve_rows(study)
    assert {r["controller"] for r in curve_rows} == {"pi", "rosco"}
    assert sum(r["count"] for r in curve_rows if r["controller"] == "pi") == 2 * 2 * 3
    fig = plot_power_curves(strategy_curve(AERO), {c: study.power_curve(c) for c in study.controllers}, window=30.0)
    assert len(fig.axes[0].lines) == 3
    with pytest.raises(ValueError, match="controller 'mrc-2dof' runs in full load only"):
        production_study(("mrc-2dof",), (8.0,), 1)
    # a study restricted to one of its wind speeds is that wind speed's study (the runs do not depend on each other)
    alone = production_study(("pi", "rosco"), (14.0,), (1, 2), duration=120.0, window=30.0, t_start=30.0)
    part = study.at((14.0,))
    assert part.wind_speeds == (14.0,) and len(part.runs) == len(alone.runs) == 4
    for a, b in zip(part.runs, alone.runs):
        assert (a.controller, a.seed, a.mean_power, a.tsr_max) == (b.controller, b.seed, b.mean_power, b.tsr_max)
        assert np.array_equal(a.window_power, b.window_power)
    with pytest.raises(ValueError, match=r"wind_speeds: \[10.0\] m/s not in the study's \[8.0, 14.0\]"):
        study.at((10.0,))


def test_cli_simulate_production(tmp_path, capsys):
    out = tmp_path / "p.csv"
    # seed 1 at 8 m/s: on the point series a lull takes the tip-speed ratio past the table's 14.5 at 82 s;
    # the scenario's default, the rotor-effective wind, runs through
    assert main(["simulate", "production", "--controller", "mrc-envelope", "--wind", "8", "--duration", "100",
                 "--out", str(out)]) == 0
    assert "wtmrc simulate production: ok" in capsys.readouterr().out
    assert main(["simulate", "production", "--controller", "mrc-envelope", "--wind", "8", "--duration", "100",
                 "--wind-field", "point", "--out", str(out)]) == 1
    assert "tip-speed ratio 14.6" in capsys.readouterr().err
    assert main(["simulate", "production", "--controller", "pi", "--wind", "8", "--seed", "2", "--duration", "30",
                 "--out", str(out)]) == 0
    assert "wtmrc simulate production: ok" in capsys.readouterr().out
    assert main(["simulate", "production", "--controller", "mrc-2dof", "--wind", "8", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("wtmrc: error: controller 'mrc-2dof' runs in full load only") and err.count("\n") == 1


def test_monte_carlo_of_production(tmp_path, capsys):
    from wtmrc.study.metrics import std
    from wtmrc.study.montecarlo import monte_carlo

    result = monte_carlo([1, 2], wind_speeds=(8.0, 14.0), controllers=("pi", "rosco"), duration=30.0,
                         scenario="production", progress=False, wind_field="rotor-effective")
    assert not result.diverged_runs and len(result.runs) == 8
    # the runs are production's: its wind, its start, rated references
    run = sc.production(8.0, controller="pi", seed=2, duration=30.0, wind_field="rotor-effective")
    assert result.metrics("pi", 8.0, 2)["electrical_power_std"] == std(run.time, run.electrical_power)
    with pytest.raises(ValueError, match="controller 'mrc-2dof' runs in full load only"):
        monte_carlo(1, wind_speeds=(8.0,), controllers=("mrc-2dof",), scenario="production", progress=False)
    with pytest.raises(ValueError, match="torque_reference applies to the turbulent scenario only"):
        monte_carlo(1, controllers=("pi",), scenario="production", torque_reference="rated", progress=False)
    with pytest.raises(ValueError, match="scenario must be one of turbulent, production, got 'gust'"):
        monte_carlo(1, controllers=("pi",), scenario="gust", progress=False)
    csv = tmp_path / "mc.csv"
    assert main(["montecarlo", "--scenario", "production", "--seeds", "1", "--wind", "6", "12",
                 "--controllers", "pi", "rosco", "--duration", "20", "--wind-field", "rotor-effective", "--no-progress",
                 "--csv", str(csv)]) == 0
    assert "no run diverged" in capsys.readouterr().out and csv.read_text().count("\n") == 1 + 2 * 2 * 10


# -- the study on two rotor tables -------------------------------------------------------------


def test_a_lull_past_the_shipped_tables_edge_runs_on_the_ccblade_table():
    # seed 8 at 6 m/s: the rotor-effective wind starts in a lull where the tip-speed ratio passes 14.5
    short = dict(duration=600.0, window=60.0, t_start=60.0)
    shipped = pr.production_study(("pi",), (6.0,), (8,), **short)
    wide = pr.production_study(("pi",), (6.0,), (8,), turbine="nrel5mw-ccblade", **short)
    assert (shipped.turbine, wide.turbine) == ("nrel5mw", "nrel5mw-ccblade")
    ended, ran = pr.table_edge_rows(shipped, wide)
    assert (ended["table_tsr_max"], ended["diverged"], ended["diverged_seeds"]) == (14.5, 1, (8,))
    assert "tip-speed ratio" in shipped.run("pi", 6.0, 8).message and ended["tsr_max"] > 14.5
    assert (ran["table_tsr_max"], ran["diverged"], ran["diverged_seeds"]) == (24.5, 0, ())
    assert 14.5 < ran["tsr_max"] < 24.5 and wide.run("pi", 6.0, 8).mean_power > 0.0
    shown = tables.table_edge_table([ended, ran])
    assert "| nrel5mw | pi | 6.0 | 14.5 | 1 | 1 | 8 |" in shown.data
    with pytest.raises(ValueError, match="turbine 'vestas' is neither a shipped turbine"):
        pr.production_study(("pi",), (6.0,), (8,), turbine="vestas", **short)


def test_the_table_edge_of_a_turbine_file_by_another_name(tmp_path):
    # the study keeps its table's top: a turbine file whose name is no shipped turbine's reports it too
    text = to_toml(load_turbine("nrel5mw-ccblade")).replace('name = "nrel5mw-ccblade"', 'name = "my-rotor"')
    (tmp_path / "t.toml").write_text(text, encoding="utf-8")
    study = pr.production_study(("pi",), (6.0,), (8,), duration=600.0, window=60.0, t_start=60.0,
                                turbine=tmp_path / "t.toml")
    (row,) = pr.table_edge_rows(study)
    assert (row["turbine"], row["table_tsr_max"], row["diverged"]) == ("my-rotor", 24.5, 0)


def test_region_campaigns_run_both_measurement_kinds_and_count_the_ended_runs():
    campaigns = pr.region_campaigns(speeds=(12.0,), seeds=2)
    assert list(campaigns) == list(pr.REGION_CAMPAIGN_MEASUREMENTS) == ["ideal", "estimated"]
    for mc in campaigns.values():
        assert mc.duration == pr.PRODUCTION_DURATION and mc.t_start == pr.PRODUCTION_T_START
        assert mc.controllers == ("mrc-envelope",) and mc.seeds == (1, 2)
    ideal, estimated = campaigns["ideal"].runs[0], campaigns["estimated"].runs[0]
    assert ideal.metrics != estimated.metrics   # the sensors' noise and the estimators change the run
    rows = pr.region_campaign_rows(campaigns)
    assert [(r["measurements"], r["wind_speed"], r["runs"], r["ended_early"]) for r in rows] == [
        ("ideal", 12.0, 2, 0), ("estimated", 12.0, 2, 0)]


def test_production_study_on_estimated_measurements():
    ideal = pr.production_study(("mrc-envelope", "pi"), (8.0,), 2)
    estimated = pr.production_study(("mrc-envelope", "pi"), (8.0,), 2, measurements="estimated")
    assert ideal.measurements == "ideal" and estimated.measurements == "estimated"
    for c in ("mrc-envelope", "pi"):
        for s in (1, 2):
            a, b = ideal.run(c, 8.0, s), estimated.run(c, 8.0, s)
            assert not a.diverged and not b.diverged
            # the sensors' noise changes the power a little, not the operating point
            assert a.mean_power != b.mean_power and abs(b.mean_power / a.mean_power - 1.0) < 0.02, (c, s)
    with pytest.raises(ValueError, match="measurements must be one of"):
        pr.production_study(("pi",), (8.0,), 1, measurements="noisy")
    # the ended runs of a production study, alone or beside a Monte Carlo's, for one controller
    rows = pr.region_campaign_rows({"estimated": estimated, "both": (ideal, estimated)}, controller="pi")
    assert [(r["measurements"], r["wind_speed"], r["runs"], r["ended_early"]) for r in rows] == [
        ("estimated", 8.0, 2, 0), ("both", 8.0, 2, 0), ("both", 8.0, 2, 0)]


def test_a_study_reuses_the_runs_of_an_earlier_one_of_the_same_settings(monkeypatch):
    """The lent runs are not run again, and the study equals the one without them."""
    short = {"duration": 90.0, "window": 30.0, "t_start": 30.0}
    first = pr.production_study(("pi",), (8.0,), (1, 2), **short)
    plain = pr.production_study(("pi",), (8.0, 14.0), (1, 2, 3), **short)
    ran = []
    batch = pr.simulate_batch

    def counting(runs):
        ran.append(len(runs))
        return batch(runs)

    monkeypatch.setattr(pr, "simulate_batch", counting)
    again = pr.production_study(("pi",), (8.0, 14.0), (1, 2, 3), reuse=first, **short)
    assert sorted(ran) == [1, 3]   # seed 3 at 8 m/s, all three at 14 m/s
    for a, b in zip(again.runs, plain.runs):
        assert (a.controller, a.wind_speed, a.seed, a.mean_power) == (b.controller, b.wind_speed, b.seed, b.mean_power)
        assert np.array_equal(a.window_power, b.window_power)
    with pytest.raises(ValueError, match=r"reuse\[0\] has other settings .*'window': \(30\.0, 60\.0\)"):
        pr.production_study(("pi",), (8.0,), (1,), duration=90.0, window=60.0, t_start=30.0, reuse=first)
    with pytest.raises(TypeError, match=r"reuse\[0\] must be a ProductionStudy, got MonteCarloResult"):
        pr.production_study(("pi",), (8.0,), (1,), reuse=[_campaign()], **short)


def _campaign():
    return monte_carlo(1, wind_speeds=(16.0,), controllers=("pi",), duration=1.0, progress=False, workers=1)
