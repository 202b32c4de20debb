"""The production study: the PI baseline, NREL's ROSCO and the whole region's MRC, and their power curves.

The controllers run the ``production`` scenario (:func:`wtmrc.study.production`: turbulent IEC
wind at rated references, the plant starting in the operating strategy's steady state) at the
mean wind speeds of :data:`wtmrc.study.scenarios.PRODUCTION_SPEEDS` for a few seeds, the same
wind for each (a paired comparison). Each run is reduced at once to what the tables need: its mean
electrical power after ``t_start`` and its ``window``-s means of wind speed and power (the power
curve by bins, :mod:`wtmrc.study.power_curve`; shorter windows than IEC 61400-12-1's 10 minutes).

- :func:`production_study` runs the campaign (two threads: the compiled kernel releases the GIL);
- :func:`production_rows`: the mean power per wind speed of each controller, the paired difference
  and the static curve's power (:func:`wtmrc.plant.strategy_curve`) at the same mean wind speed;
- :func:`production_curve_rows`: the binned power curves against the static curve;
- :func:`production_figure` draws them (``wtmrc.report.plots.production.plot_power_curves``), for the
  chapter and ``wtmrc figures`` alike;
- :func:`region_campaigns` runs one controller over the region on both kinds of measurements, and
  :func:`region_campaign_rows` counts the runs that ended early, and why.
"""

from __future__ import annotations

import math
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field, replace

import numpy as np

from wtmrc.measure.measured import check_measurements
from wtmrc.plant.operating_strategy import strategy_curve
from wtmrc.plant.turbine import default_aerodynamics, nrel5mw
from wtmrc.plant.turbines import load_turbine, turbine_digest
from wtmrc.plant.wind import check_wind_field
from wtmrc.report.plots.production import plot_power_curves
from wtmrc.sim.simulator import simulate_batch
from wtmrc.study.metrics import time_mean
from wtmrc.study.measured_runs import campaign_measurements
from wtmrc.study.montecarlo import ended_early_rows, monte_carlo, reusable_runs, sample_statistics, seed_list
from wtmrc.study.power_curve import BinnedPowerCurve, bin_power_curve, window_means
from wtmrc.study.registry import campaign_controller, check_controller_name
from wtmrc.study.scenarios import (
    PRODUCTION_SPEEDS,
    STRATEGY_WIND_FIELD,
    check_production_speed,
    production_run,
)

__all__ = [
    "PRODUCTION_CONTROLLERS",
    "REGION_CAMPAIGN_MEASUREMENTS",
    "REGION_CAMPAIGN_SEEDS",
    "REGION_CAMPAIGN_SPEEDS",
    "region_campaign_rows",
    "region_campaigns",
    "PRODUCTION_SEEDS",
    "PRODUCTION_DURATION",
    "PRODUCTION_WINDOW",
    "PRODUCTION_T_START",
    "PRODUCTION_WIND_FIELD",
    "ProductionRun",
    "ProductionStudy",
    "production_study",
    "production_rows",
    "production_curve_rows",
    "table_edge_rows",
    "production_figure",
    "REGION_THREE_METRICS",
    "region_three_rows",
]

#: The controllers of the study: the package's gain-scheduled PI (the NREL torque law below rated), ROSCO and
#: the TS model-reference controller over the whole region.
PRODUCTION_CONTROLLERS = ("pi", "rosco", "mrc-envelope")
#: The metrics of the full-load comparison of the whole region's controller with ``mrc-2dof``
#: (:func:`region_three_rows`): rotor-speed tracking, torque tracking, power fluctuation.
REGION_THREE_METRICS = ("rotor_speed_rms_error", "generator_torque_rms_error", "electrical_power_std")
#: Seeds per mean wind speed (1 .. 12: 216 runs of 600 s, 45 to 90 s on two shared cores).
PRODUCTION_SEEDS = 12
#: Length of every run of the study, s (IEC 61400-12-1's 10-minute means).
PRODUCTION_DURATION = 600.0
#: Averaging window of the power curve by bins, s (IEC 61400-12-1: 600 s).
PRODUCTION_WINDOW = 60.0
#: Start of the evaluation in every run, s: the first minute (the start-up from the mean wind's steady
#: state into the series' own wind) is left out.
PRODUCTION_T_START = 60.0
#: The wind the rotor sees in the study: the production scenario's own default, the rotor-effective wind
#: (:data:`wtmrc.study.scenarios.STRATEGY_WIND_FIELD`). On the hub-height point series, the lulls below
#: about 3.1 m/s take the tip-speed ratio past the table's 14.5 at the generator's cut-in speed and end the
#: run (measured: every run at 4 and 6 m/s).
PRODUCTION_WIND_FIELD = STRATEGY_WIND_FIELD
#: Mean wind speeds of the campaigns over the region (m/s): partial load, around rated, full load.
REGION_CAMPAIGN_SPEEDS = (6.0, 8.0, 10.0, 11.4, 12.0, 14.0, 18.0, 22.0)
#: Turbulence seeds per mean wind speed of those campaigns.
REGION_CAMPAIGN_SEEDS = 50
#: Measurement kinds of those campaigns.
REGION_CAMPAIGN_MEASUREMENTS = ("ideal", "estimated")


@dataclass(frozen=True)
class ProductionRun:
    """One run of the study, reduced: its mean power and window means (NaN and empty if it did not finish).

    ``ran`` is False when the seed's wind series does not exist (:func:`wtmrc.plant.turbulent_wind`
    refuses a realisation that reaches 0 m/s; at 4 m/s, sigma 1.2 m/s, some seeds do): the run is
    then counted apart from the divergences, with the generator's message. ``tsr_max``: the largest
    tip-speed ratio the run reached, the sample where it left the table included.
    """

    controller: str
    wind_speed: float
    seed: int
    diverged: bool
    message: str
    mean_power: float          # W, time mean over [t_start, duration]
    window_wind: np.ndarray    # m/s, window means
    window_power: np.ndarray   # W, window means
    ran: bool = True
    tsr_max: float = math.nan  # largest tip-speed ratio of the run (up to where it ended); NaN if it did not run

    @property
    def finished(self) -> bool:
        """Whether the run ran to its end."""
        return self.ran and not self.diverged


@dataclass(frozen=True)
class ProductionStudy:
    """The runs of :func:`production_study`, its settings, and the static curve of the turbine's operating
    strategy (:func:`wtmrc.plant.strategy_curve`) they are measured against, computed once."""

    controllers: tuple
    wind_speeds: tuple
    seeds: tuple
    duration: float
    window: float
    t_start: float
    wind_field: str
    runs: tuple
    static: object             # PowerCurve: the operating strategy's steady states (strategy_curve)
    turbine: str = "nrel5mw"   # the turbine's name, as its file gives it
    table_tsr_max: float = math.nan  # the top of the turbine's rotor-performance table (tip-speed ratio)
    measurements: str = "ideal"      # what the controllers see (wtmrc.study.with_measurements)
    # what a run depends on besides its controller, wind speed and seed (production_study's reuse)
    settings: dict | None = field(default=None, compare=False)

    def run(self, controller: str, wind_speed: float, seed: int) -> ProductionRun:
        """The run of one controller, mean wind speed and seed (``ValueError`` if it is not in the study)."""
        for r in self.runs:
            if r.controller == controller and r.wind_speed == float(wind_speed) and r.seed == seed:
                return r
        raise ValueError(f"no run for controller {controller!r}, wind speed {wind_speed!r}, seed {seed!r}")

    def at(self, wind_speeds) -> "ProductionStudy":
        """The study restricted to ``wind_speeds`` (each one of its own): the runs are those of a study at
        these speeds alone, since a run does not depend on the others of its campaign.

        Raises
        ------
        ValueError
            If a wind speed is not one of the study's.
        """
        speeds = tuple(float(v) for v in wind_speeds)
        missing = [v for v in speeds if v not in self.wind_speeds]
        if missing:
            raise ValueError(f"wind_speeds: {missing} m/s not in the study's {list(self.wind_speeds)}")
        return replace(self, wind_speeds=speeds, runs=tuple(r for r in self.runs if r.wind_speed in speeds))

    def ended_early_rows(self) -> list[dict]:
        """The runs that ended early, and why (:func:`wtmrc.study.montecarlo.ended_early_rows`)."""
        return ended_early_rows(self.runs, self.controllers, self.wind_speeds)

    def divergences(self) -> dict:
        """``{(controller, wind_speed): number of diverged runs}``."""
        return {(c, v): sum(1 for s in self.seeds if self.run(c, v, s).diverged)
                for c in self.controllers for v in self.wind_speeds}

    def power_curve(self, controller: str, wind_speeds=None) -> BinnedPowerCurve:
        """The binned power curve of ``controller`` from its runs that did not diverge (at ``wind_speeds``,
        default all of the study's)."""
        speeds = self.wind_speeds if wind_speeds is None else tuple(float(v) for v in wind_speeds)
        kept = [r for r in self.runs if r.controller == controller and r.wind_speed in speeds and r.finished]
        if not kept:
            raise ValueError(f"no run of {controller!r} finished at {list(speeds)} m/s")
        return bin_power_curve(np.concatenate([r.window_wind for r in kept]),
                               np.concatenate([r.window_power for r in kept]), window=self.window)


def _reduce(name, v, seed, result, window, t_start) -> ProductionRun:
    if isinstance(result, str):  # no wind series for this seed
        return ProductionRun(name, v, seed, False, result, math.nan, np.zeros(0), np.zeros(0), ran=False)
    tsr_max = float(np.max(result.tip_speed_ratio))
    if result.diverged:
        return ProductionRun(name, v, seed, True, result.message, math.nan, np.zeros(0), np.zeros(0),
                             tsr_max=tsr_max)
    return ProductionRun(name, v, seed, False, "", time_mean(result.time, result.electrical_power, t_start),
                         window_means(result.time, result.wind_speed, window, t_start=t_start),
                         window_means(result.time, result.electrical_power, window, t_start=t_start),
                         tsr_max=tsr_max)


def production_study(controllers=PRODUCTION_CONTROLLERS, wind_speeds=PRODUCTION_SPEEDS, seeds=PRODUCTION_SEEDS, *,
                     duration: float = PRODUCTION_DURATION, window: float = PRODUCTION_WINDOW,
                     t_start: float = PRODUCTION_T_START, wind_field: str = PRODUCTION_WIND_FIELD,
                     workers: int = 2, turbine=None, measurements: str = "ideal", reuse=()) -> ProductionStudy:
    """Run ``production`` for every controller, mean wind speed and seed; keep each run's reduction.

    Parameters
    ----------
    controllers : sequence of str
        Names of :data:`wtmrc.study.registry.CONTROLLERS` that run below rated (``pi``, ``rosco``, ...).
    wind_speeds : sequence of float
        Mean wind speeds, m/s (:data:`wtmrc.study.scenarios.PRODUCTION_SPEEDS`).
    seeds : int or sequence of int
        A count ``N`` (seeds 1 .. N) or the seeds (:func:`wtmrc.study.seed_list`).
    duration, window, t_start : float
        Run length, averaging window and start of the evaluation, s; ``t_start + window <= duration``.
    wind_field : {"point", "rotor-effective"}
        What the rotor sees (:data:`PRODUCTION_WIND_FIELD`).
    workers : int
        Threads.
    turbine : str or wtmrc.plant.Turbine, optional
        Another turbine (a shipped name, :data:`wtmrc.plant.SHIPPED`, or a turbine file): its plant, its
        controllers and its operating strategy; default the paper's NREL 5 MW.
    measurements : {"ideal", "estimated"}
        What the controllers see (:func:`wtmrc.study.with_measurements`, the sensors' noise seeded by the
        run's seed, the estimators on the turbine's table): the exact state, or what the turbine measures.
    reuse : ProductionStudy or sequence of them
        Earlier studies of the same settings (duration, window, evaluation start, wind field, turbine,
        measurements): a run one of them holds (same controller, wind speed and seed) is taken from it
        instead of run again; the result is the same as without.

    Raises
    ------
    ValueError
        For an unknown controller, a wind speed a controller cannot run (:func:`wtmrc.study.production_range`),
        a window that does not fit ``[t_start, duration]``, a study in ``reuse`` of other settings; before any run.
    TypeError
        For an entry of ``reuse`` that is not a :class:`ProductionStudy`.
    """
    names = tuple(check_controller_name(c) for c in controllers)
    check_measurements(measurements)
    seed_tuple = seed_list(seeds)
    speeds = tuple(float(v) for v in wind_speeds)
    check_wind_field(wind_field)
    if not (0.0 <= t_start and t_start + window <= duration):
        raise ValueError(f"need 0 <= t_start and t_start + window <= duration, got t_start = {t_start!r}, "
                         f"window = {window!r}, duration = {duration!r}")
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers must be an integer >= 1, got {workers!r}")
    plant = None if turbine is None else load_turbine(turbine)
    aero = default_aerodynamics(nrel5mw()) if plant is None else plant.aero()
    where = {} if plant is None else {"turbine": plant, "params": plant.params, "dt": plant.dt}
    settings = {"duration": float(duration), "window": float(window), "t_start": float(t_start),
                "wind_field": wind_field, "measurements": measurements,
                "turbine": None if plant is None else turbine_digest(plant)}
    lent = reusable_runs(reuse, settings, ProductionStudy)
    specs = {n: campaign_controller(n, where.get("params"), plant) for n in names}
    groups = [(n, v) for n in names for v in speeds]
    for n, v in groups:  # every wind speed checked for every controller before any run
        check_production_speed(n, v, None, aero)

    def one_group(group):
        name, v = group
        controller, options = specs[name]
        entries, missing = {}, {}
        for s in seed_tuple:
            if (name, v, s) in lent:
                continue
            seen, own = campaign_measurements(controller, options, measurements, seed=s, params=where.get("params"),
                                              turbine=plant)
            try:
                entries[s] = production_run(v, seed=s, duration=duration, controller=seen, wind_field=wind_field,
                                            **where, **own)
            except ValueError as exc:  # the speed is checked above: only the wind series can be refused here
                missing[s] = f"not run: {exc}"
        results = dict(zip(entries, simulate_batch(list(entries.values())))) if entries else {}
        return [lent[name, v, s] if (name, v, s) in lent
                else _reduce(name, v, s, missing[s] if s in missing else results[s], window, t_start)
                for s in seed_tuple]

    with ThreadPoolExecutor(workers, thread_name_prefix="wtmrc-production") as pool:
        runs = tuple(r for chunk in pool.map(one_group, groups) for r in chunk)
    return ProductionStudy(names, speeds, seed_tuple, float(duration), float(window), float(t_start), wind_field,
                           runs, strategy_curve(aero), "nrel5mw" if plant is None else plant.name,
                           float(aero.performance.tsr[-1]), measurements, settings)


def _static_power(curve, v) -> np.ndarray:
    """The static ``curve``'s electrical power at wind speeds ``v`` (W; NaN outside the strategy's range)."""
    v = np.asarray(v, dtype=float)
    out = np.interp(v, curve.wind_speed, curve.electrical_power)
    return np.where((v < curve.wind_speed[0]) | (v > curve.wind_speed[-1]), math.nan, out)


def production_rows(study: ProductionStudy, a: str = "pi", b: str = "rosco") -> list[dict]:
    """One row per mean wind speed: the mean power of ``a`` and ``b`` and their paired difference.

    Keys: ``wind_speed`` (m/s), ``static_power`` (the static curve at that mean wind speed, W), and for
    each controller ``c`` of ``(a, b)``: ``{c}_power`` (mean over its finished runs of the run's mean
    power after ``t_start``, W), ``{c}_low``, ``{c}_high`` (95 % t-interval of that mean), ``{c}_n``
    (finished runs), ``{c}_diverged``, ``{c}_not_run`` (seeds without a wind series); ``difference``,
    ``difference_low``, ``difference_high``, ``difference_n``: the per-seed ``a - b`` over the seeds where
    both finished (W).
    """
    for c in (a, b):
        if c not in study.controllers:
            raise ValueError(f"controller {c!r} is not in this study ({', '.join(study.controllers)})")
    static = _static_power(study.static, study.wind_speeds)
    rows = []
    for v, p_static in zip(study.wind_speeds, static):
        row = {"wind_speed": v, "static_power": float(p_static)}
        for c in (a, b):
            runs = [study.run(c, v, s) for s in study.seeds]
            st = sample_statistics([r.mean_power for r in runs if r.finished])
            row.update({f"{c}_power": st["mean"], f"{c}_low": st["ci_low"], f"{c}_high": st["ci_high"],
                        f"{c}_n": st["n"], f"{c}_diverged": sum(r.diverged for r in runs),
                        f"{c}_not_run": sum(not r.ran for r in runs)})
        pairs = [(study.run(a, v, s), study.run(b, v, s)) for s in study.seeds]
        d = sample_statistics([ra.mean_power - rb.mean_power for ra, rb in pairs if ra.finished and rb.finished])
        row.update({"difference": d["mean"], "difference_low": d["ci_low"], "difference_high": d["ci_high"],
                    "difference_n": d["n"]})
        rows.append(row)
    return rows


def table_edge_rows(*studies: ProductionStudy) -> list[dict]:
    """Where the runs of each study end: per turbine, controller and mean wind speed the runs, the runs that
    ended early, their seeds, and the largest tip-speed ratio any run reached against the top of the turbine's
    rotor-performance table (the same campaign on turbines whose tables differ in range)."""
    rows = []
    for study in studies:
        for c in study.controllers:
            for v in study.wind_speeds:
                runs = [study.run(c, v, s) for s in study.seeds]
                ran = [r for r in runs if r.ran]
                rows.append({"turbine": study.turbine, "controller": c, "wind_speed": v,
                             "table_tsr_max": study.table_tsr_max,
                             "n": len(ran), "diverged": sum(r.diverged for r in ran),
                             "diverged_seeds": tuple(r.seed for r in ran if r.diverged),
                             "tsr_max": max((r.tsr_max for r in ran), default=math.nan)})
    return rows


def production_curve_rows(study: ProductionStudy) -> list[dict]:
    """The binned power curve of every controller against the static curve, one row per controller and bin.

    Keys: ``controller``, ``bin_centre``, ``wind_speed`` (mean window wind in the bin, m/s),
    ``electrical_power`` (W), ``count`` (windows), ``static_power`` (the static curve at the bin's mean
    wind, W; NaN outside its range) and ``ratio`` (``electrical_power / static_power``).
    """
    rows = []
    for c in study.controllers:
        curve = study.power_curve(c)
        static = _static_power(study.static, curve.wind_speed)
        for row, p_static in zip(curve.rows(), static):
            rows.append({"controller": c, **row, "static_power": float(p_static),
                         "ratio": row["electrical_power"] / p_static if p_static > 0 else math.nan})
    return rows


def production_figure(study: ProductionStudy):
    """The binned power curve of every controller of ``study`` against the static curve (a figure)."""
    return plot_power_curves(study.static, {c: study.power_curve(c) for c in study.controllers},
                             window=study.window)


def region_three_rows(result, a: str = "mrc-envelope", b: str = "mrc-2dof", metrics=REGION_THREE_METRICS) -> list[dict]:
    """The paired comparison of ``a`` and ``b`` (:meth:`wtmrc.study.MonteCarloResult.comparison`) on ``metrics``."""
    return [r for r in result.comparison(a, b) if r["key"] in metrics]


def region_campaigns(controller: str = "mrc-envelope", speeds=REGION_CAMPAIGN_SPEEDS, seeds=REGION_CAMPAIGN_SEEDS,
                     *, measurements=REGION_CAMPAIGN_MEASUREMENTS, turbine=None, reuse=None) -> dict:
    """``controller`` in the production scenario over the region, on each kind of measurements.

    One :func:`wtmrc.study.monte_carlo` per kind, ``{kind: MonteCarloResult}``: seeds 1 to ``seeds`` at
    each mean wind speed, with the energy study's runs (:data:`PRODUCTION_DURATION`, the metrics from
    :data:`PRODUCTION_T_START`, :data:`PRODUCTION_WIND_FIELD`); ``turbine`` another table's turbine (e.g.
    ``"nrel5mw-ccblade"``; its estimators take that table). ``reuse``: ``{kind: campaigns}``, earlier
    campaigns of these settings on that kind whose runs are taken instead of run again (the region-3
    comparison's, :func:`wtmrc.study.monte_carlo`'s ``reuse``).
    """
    reuse = {} if reuse is None else dict(reuse)
    return {kind: monte_carlo(seeds, wind_speeds=speeds, controllers=(controller,), duration=PRODUCTION_DURATION,
                              t_start=PRODUCTION_T_START, measurements=kind, wind_field=PRODUCTION_WIND_FIELD,
                              scenario="production", turbine=turbine, progress=False, reuse=reuse.get(kind, ()))
            for kind in measurements}


def region_campaign_rows(campaigns: dict, controller: str = "mrc-envelope") -> list[dict]:
    """The runs of ``controller`` that ended early, and why, in each campaign of ``campaigns``.

    ``campaigns``: ``{label: study or sequence of studies}``, the studies
    :class:`~wtmrc.study.MonteCarloResult` (:func:`region_campaigns`) or :class:`ProductionStudy` (the energy
    campaigns). One row per label and mean wind speed, in increasing wind speed: ``measurements`` (the label)
    and the keys of :func:`wtmrc.study.montecarlo.ended_early_rows` but ``controller``.
    """
    rows = []
    for label, studies in campaigns.items():
        studies = tuple(studies) if isinstance(studies, (tuple, list)) else (studies,)
        found = [r for study in studies for r in study.ended_early_rows() if r["controller"] == controller]
        rows += [{"measurements": label, **{k: x for k, x in r.items() if k != "controller"}}
                 for r in sorted(found, key=lambda r: r["wind_speed"])]
    return rows
