"""The computations of the chapter "Tower and blades" (``book/openfast.md``).

The book's turbulent scenario on OpenFAST's NREL 5 MW (ElastoDyn's tower and blades, AeroDyn,
the same hub-height wind, uniform over the rotor: :mod:`wtmrc.study.openfast_runs`) under two DISCON
libraries, ``mrc-2dof`` as ``wtmrc export-discon`` builds it and NREL's ROSCO, beside wtmrc's own
3-DOF plant with the same libraries on the same wind:

- :func:`openfast_campaign` runs (or reads from the result cache) every OpenFAST case;
- :func:`three_dof_campaign` runs the same libraries in wtmrc's simulator;
- :func:`load_rows` gives the speed, pitch, power and load metrics of both plants;
- :func:`difference_rows` the RMS differences of rotor speed and pitch between the plants;
- :func:`torque_following_rows` how closely the MRC's generator torque follows its reference model;
- :func:`pitch_band_rows` splits the pitch's variance into frequency bands (where the plants differ)
  and finds the tower's fore-aft frequency in OpenFAST's tower-base moment;
- :func:`seed_campaigns` and :func:`three_dof_seed_campaigns` run those campaigns for several seeds,
  :func:`seed_rows` scores every run and :func:`paired_seed_rows` gives the paired statistics of
  ``mrc-2dof`` against ROSCO over the seeds (means and 95 % Student-t intervals of the difference);
- :func:`overspeed_rows` says where each run's largest rotor speed lies and whether the pitch was at its
  rate limit just before;
- :func:`drive_train_rows` finds the drive-train mode on each plant and how much the pitch moves there;
- :func:`wind_rows` compares the rotor-averaged wind of the hub-height and the full-field cases;
- :func:`openfast_figures` draws the chapter's two figures (the chapter and ``wtmrc figures`` both);
- :func:`openfast_event_runs` and :func:`three_dof_event_runs` run the events (the gust, the fault
  ride throughs) on both plants, :func:`event_rows` and :func:`openfast_event_rows` give their
  numbers (overspeed and pitch peak in the gust; speed rise, torque dip and recovery, shaft-torque
  peak and the drive-train oscillation's decay in the fault ride through), and
  :func:`openfast_event_figures` draws them.

Every metric skips the first :data:`T_SKIP` s, where the tower and blades of OpenFAST leave the
rigid model's steady state they start from.
"""

from __future__ import annotations

import math
import tempfile
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from wtmrc.control.partial_load import DERATING_BAND
from wtmrc.plant.turbine import nrel5mw
from wtmrc.report.plots.openfast import plot_openfast_against_3dof, plot_openfast_event, plot_openfast_loads
from wtmrc.sim.kernel import start_library_build
from wtmrc.study.evaluation import drive_train_oscillation
from wtmrc.study.metrics import damage_equivalent_load, max_overspeed, pitch_travel, rms_error, std
from wtmrc.study.montecarlo import sample_statistics
from wtmrc.study.openfast_runs import (
    EVENT_SCENARIOS,
    case_controller,
    check_combination,
    default_duration,
    fault_interval,
    openfast_run,
)
from wtmrc.study.registry import build
from wtmrc.study.scenarios import GUST_SPEEDS, TURBULENT_TORQUE_STEPS, frt, gust, turbulent, turbulent_torque_steps

__all__ = ["OPENFAST_WIND_SPEEDS", "OPENFAST_SEED", "OPENFAST_SEEDS", "FULL_FIELD_SEEDS", "COMPARED", "T_SKIP", "T_AFTER_STEP",
           "WOHLER_EXPONENTS", "REGULATION_METRICS", "LOAD_METRICS", "SEED_METRICS", "openfast_campaign",
           "three_dof_campaign", "seed_campaigns",
           "three_dof_seed_campaigns", "load_rows", "seed_rows", "paired_seed_rows", "difference_rows",
           "torque_following_rows", "wind_rows", "PITCH_BANDS", "pitch_band_rows", "DRIVE_TRAIN_BAND",
           "RATE_LIMIT_FRACTION", "drive_train_rows", "T_BEFORE_PEAK", "overspeed_rows",
           "seed_overspeed_rows", "overspeed_summary_rows", "openfast_figures",
           "EVENT_CONTROLLERS", "OPENFAST_FAULT_START", "STEADY_WINDOW", "OSCILLATION_WINDOW", "RECOVERY_FRACTION", "event_controllers", "openfast_event_runs",
           "three_dof_event_runs", "event_rows", "openfast_event_rows", "openfast_event_figures",
           "FAULT_SPEEDS", "FAULT_SCENARIOS", "ChapterRuns", "chapter_runs", "openfast_cases"]

#: Mean wind speeds of the chapter's turbulent runs, m/s (the paper's).
OPENFAST_WIND_SPEEDS = (12.0, 14.0, 16.0, 18.0)
#: The turbulence seed of the single-realisation runs (the figures, the plants' differences, the torque steps).
OPENFAST_SEED = 1
#: The seeds of the paired comparison with ROSCO (five realisations per wind speed).
OPENFAST_SEEDS = (1, 2, 3, 4, 5)
#: The seeds of the comparison on TurbSim's full-field wind (three boxes per wind speed).
FULL_FIELD_SEEDS = (1, 2, 3)
#: The controllers compared, both as DISCON libraries.
COMPARED = ("mrc-2dof", "rosco")
#: Seconds left out at the start of every metric.
T_SKIP = 10.0
#: Seconds after each torque-reference step left out of the model-following error.
T_AFTER_STEP = 3.0
#: Frequency bands of the pitch's variance, Hz: the wind's slow part, the speed loop, around the tower's
#: first fore-aft mode (about 0.3 Hz), above it.
PITCH_BANDS = ((0.0, 0.1), (0.1, 0.25), (0.25, 0.45), (0.45, 3.0))
#: Wöhler exponents of the damage-equivalent loads: steel tower and shaft 4, composite blades 10.
WOHLER_EXPONENTS = {"tower_base_fa_moment": 4.0, "blade_root_flap_moment": 10.0, "shaft_torque": 4.0}
#: The metrics of :func:`load_rows` that :func:`paired_seed_rows` compares (every one lower-is-better):
#: speed regulation, pitch and power, and the damage-equivalent loads.
REGULATION_METRICS = ("max_overspeed_pct", "rms_speed_error_pct", "pitch_travel_deg", "power_std_pu")
LOAD_METRICS = ("del_tower_base_fa_mnm", "del_blade_root_flap_mnm", "del_shaft_mnm")
SEED_METRICS = REGULATION_METRICS + LOAD_METRICS


def _key_list(controllers, wind_speeds):
    return [(c, float(v)) for c in controllers for v in wind_speeds]


def openfast_campaign(wind_speeds=OPENFAST_WIND_SPEEDS, controllers=COMPARED, *, scenario: str = "turbulent-rated",
                      seed: int = OPENFAST_SEED, duration: float = 100.0, workers: int = 2) -> dict:
    """``{(controller, wind speed): OpenFASTResult}``: a turbulent ``scenario`` on OpenFAST.

    ``"turbulent-rated"`` (default): the book's turbulent wind at constant rated references, the
    paired comparison with ROSCO, which has no torque-reference input; ``"turbulent"``: the MRC
    with the scenario's torque-reference steps (:mod:`wtmrc.study.openfast_runs`).

    The cases run as ``workers`` OpenFAST processes at once; a case whose inputs were run before is
    read from the result cache (:func:`wtmrc.sim.openfast.run_case`).
    """
    return _openfast_cases(scenario, _key_list(controllers, wind_speeds), workers, seed=seed, duration=duration)


def _openfast_cases(scenario: str, keys, workers: int, **options) -> dict:
    """``{(controller, wind speed): openfast_run(scenario, ...)}`` on ``workers`` threads (OpenFAST processes)."""
    for c in dict.fromkeys(k[0] for k in keys):  # each controller designed once, before the threads need it
        if c != "rosco":
            build(c)

    def one(key):
        return openfast_run(scenario, key[0], wind_speed=key[1], **options)

    with ThreadPoolExecutor(max(1, int(workers))) as pool:
        return dict(zip(keys, pool.map(one, keys)))


def three_dof_campaign(wind_speeds=OPENFAST_WIND_SPEEDS, controllers=COMPARED, *, scenario: str = "turbulent-rated",
                       seed: int = OPENFAST_SEED, duration: float = 100.0) -> dict:
    """``{(controller, wind speed): SimulationResult}``: the same libraries on wtmrc's 3-DOF plant.

    The same hub-height wind, seed and references as :func:`openfast_campaign`'s ``scenario``; the
    records of each call are the plant's true values, as OpenFAST's are; the MRC library is
    exported as the OpenFAST cases export it. For ``"turbulent"`` (the torque steps, which
    :func:`torque_following_rows` measures against) also ``{("reference model", v): ...}``:
    ``mrc-2dof`` itself, whose ``generator_torque_ref_model`` column is its reference model's torque
    (it sees only the references, the same in every plant).
    """
    if scenario not in ("turbulent", "turbulent-rated"):
        raise ValueError(f"scenario must be turbulent or turbulent-rated, got {scenario!r}")
    steps = turbulent_torque_steps("steps" if scenario == "turbulent" else "rated")
    out = {}
    with tempfile.TemporaryDirectory(prefix="wtmrc-openfast-3dof-") as folder:
        specs = {}
        for c in dict.fromkeys(controllers):
            if c == "rosco":
                specs[c] = "rosco"
            else:  # the library and parameter file the OpenFAST cases load
                ctl = case_controller(c, f"{folder}/{c}", scenario=scenario)
                specs[c] = f"discon:{ctl.library}:{ctl.infile}"
        for c, v in _key_list(controllers, wind_speeds):
            out[(c, v)] = turbulent(v, seed=seed, duration=duration, controller=specs[c], torque_steps=steps)
    if scenario == "turbulent":
        for v in wind_speeds:
            out[("reference model", float(v))] = turbulent(float(v), seed=seed, duration=duration,
                                                           controller="mrc-2dof", torque_steps=steps)
    return out


def seed_campaigns(seeds=OPENFAST_SEEDS, **options) -> dict:
    """``{seed: openfast_campaign(seed=seed, **options)}`` for each of ``seeds``."""
    return {int(s): openfast_campaign(seed=int(s), **options) for s in seeds}


def three_dof_seed_campaigns(seeds=OPENFAST_SEEDS, **options) -> dict:
    """``{seed: three_dof_campaign(seed=seed, **options)}`` for each of ``seeds``."""
    return {int(s): three_dof_campaign(seed=int(s), **options) for s in seeds}


def _window(t):
    return t >= T_SKIP


def load_rows(openfast: dict, three_dof: dict | None = None) -> list[dict]:
    """Per controller, wind speed and plant: speed regulation, pitch, power and the loads' DELs.

    ``max_overspeed_pct`` and ``rms_speed_error_pct`` (rotor speed against rated, % of rated),
    ``pitch_travel_deg``, ``power_std_pu`` (electrical power, p.u. of rated), and the
    damage-equivalent loads (1 Hz, :data:`WOHLER_EXPONENTS`) of the tower-base fore-aft and the
    blade-root flap moments (OpenFAST only: the 3-DOF plant has neither) and of the low-speed
    shaft torque, ``del_*_mnm`` in MN m; all after :data:`T_SKIP`.
    """
    p = nrel5mw()
    w_rated, P_rated = p.omega_r_rated, p.P_el_rated
    plants = [("OpenFAST", openfast)] + ([("3-DOF", three_dof)] if three_dof is not None else [])
    rows = []
    for (c, v) in openfast:
        for plant, runs in plants:
            r = runs[(c, v)]
            t = np.asarray(r.time)
            kw = {"t_start": T_SKIP}
            row = {"controller": c, "wind_speed": v, "plant": plant,
                   "max_overspeed_pct": 100.0 * max_overspeed(t, r.rotor_speed, w_rated, **kw).relative,
                   "rms_speed_error_pct": 100.0 * rms_error(t, r.rotor_speed, w_rated, **kw) / w_rated,
                   "pitch_travel_deg": pitch_travel(t, r.pitch_deg, **kw),
                   "power_std_pu": std(t, r.electrical_power, **kw) / P_rated}
            for name, m in WOHLER_EXPONENTS.items():
                key = "del_" + name.removesuffix("_moment").removesuffix("_torque") + "_mnm"
                has = plant == "OpenFAST" or name == "shaft_torque"
                row[key] = damage_equivalent_load(t, getattr(r, name), m=m, **kw) / 1e6 if has else math.nan
            rows.append(row)
    return rows


def seed_rows(openfast_by_seed: dict, three_dof_by_seed: dict | None = None) -> list[dict]:
    """:func:`load_rows` of every seed's campaigns (:func:`seed_campaigns`), each row with its ``seed``."""
    rows = []
    for seed, runs in openfast_by_seed.items():
        three_dof = None if three_dof_by_seed is None else three_dof_by_seed[seed]
        rows += [{**r, "seed": int(seed)} for r in load_rows(runs, three_dof)]
    return rows


def paired_seed_rows(rows, metrics=SEED_METRICS, *, a: str = "mrc-2dof", b: str = "rosco",
                     plant: str = "OpenFAST") -> list[dict]:
    """Paired statistics of ``a`` against ``b`` over the seeds, per metric and wind speed.

    ``rows`` as :func:`seed_rows` gives them. Each row: ``metric``, ``wind_speed``, ``n`` (seeds with
    both runs), ``mean_a`` and ``mean_b``, ``ratio`` (``mean_a / mean_b``), and the per-seed difference
    ``a - b``: ``diff_mean``, ``diff_low`` and ``diff_high`` (its 95 % Student-t interval,
    :func:`wtmrc.study.montecarlo.sample_statistics`) and ``better``: ``a`` or ``b`` when the interval
    lies below or above 0 (every metric is lower-is-better), ``"-"`` when it holds 0.
    """
    by = {(r["controller"], r["wind_speed"], r["seed"]): r for r in rows if r["plant"] == plant}
    winds = sorted({k[1] for k in by})
    out = []
    for m in metrics:
        for v in winds:
            seeds = sorted(s for (c, w, s) in by if c == a and w == v and (b, v, s) in by)
            xa = [by[(a, v, s)][m] for s in seeds]
            xb = [by[(b, v, s)][m] for s in seeds]
            d = sample_statistics([x - y for x, y in zip(xa, xb)])
            better = a if d["ci_high"] < 0 else b if d["ci_low"] > 0 else "-"
            mean_a, mean_b = float(np.mean(xa)), float(np.mean(xb))
            out.append({"metric": m, "wind_speed": v, "n": len(seeds), "mean_a": mean_a, "mean_b": mean_b,
                        "ratio": mean_a / mean_b, "diff_mean": d["mean"], "diff_low": d["ci_low"],
                        "diff_high": d["ci_high"], "better": better})
    return out


def wind_rows(*campaigns) -> list[dict]:
    """Per wind speed and campaign: the standard deviation of OpenFAST's rotor-averaged wind after
    :data:`T_SKIP` (m/s), ``rotor_wind_std``, for each ``(label, campaign)`` of ``campaigns`` (one
    controller's run per wind speed: the first found)."""
    rows, seen = [], set()
    for label, runs in campaigns:
        for (c, v), r in runs.items():
            if (label, v) in seen:
                continue
            seen.add((label, v))
            t = np.asarray(r.time)
            rows.append({"wind": label, "wind_speed": v,
                         "rotor_wind_std": std(t, r.rotor_average_wind_speed, t_start=T_SKIP)})
    return rows


def difference_rows(openfast: dict, three_dof: dict) -> list[dict]:
    """Per controller and wind speed: the RMS difference between the plants after :data:`T_SKIP`.

    OpenFAST's records interpolated on the 3-DOF run's times: ``rotor_speed_pct`` (% of rated),
    ``pitch_deg`` and ``generator_torque_pu`` (p.u. of rated torque).
    """
    p = nrel5mw()
    rows = []
    for (c, v), of in openfast.items():
        r = three_dof[(c, v)]
        t = np.asarray(r.time)
        keep = _window(t)

        def rms(name, scale):
            a = np.interp(t, of.time, getattr(of, name))
            return float(np.sqrt(np.mean((a[keep] - np.asarray(getattr(r, name))[keep]) ** 2))) / scale

        rows.append({"controller": c, "wind_speed": v, "rotor_speed_pct": 100.0 * rms("rotor_speed", p.omega_r_rated),
                     "pitch_deg": rms("pitch_deg", 1.0), "generator_torque_pu": rms("generator_torque", p.T_g_rated)})
    return rows


def torque_following_rows(openfast: dict, three_dof: dict, controller: str = "mrc-2dof") -> list[dict]:
    """How closely ``controller``'s generator torque follows its reference model, on both plants.

    RMS of ``T_g - T_g,ref model`` in p.u. of rated torque, after :data:`T_SKIP` and without the
    :data:`T_AFTER_STEP` s after each torque-reference step (at 10, 20, ..., 60 s), on the campaigns of
    the ``"turbulent"`` scenario (the steps). The reference model's torque is ``mrc-2dof``'s own
    (``("reference model", v)`` of :func:`three_dof_campaign`). Also ``openfast_max_overspeed_pct`` and
    ``three_dof_max_overspeed_pct``, the run's largest rotor speed above rated on each plant (% of
    rated, after :data:`T_SKIP`).

    Below ``DERATING_BAND[1]`` of rated generator speed the MRC derates its torque reference by the
    measured speed (:func:`wtmrc.control.partial_load.derated_torque_reference`) before its reference
    model: there the reference model's torque depends on the plant's own speed, and the 3-DOF run's is
    not the one the library ran on OpenFAST. So also ``derated_pct``, the share of the kept samples at
    which the OpenFAST run or the reference run is below that speed (%), and ``openfast_rms_full_load_pu``
    and ``three_dof_rms_full_load_pu``, the RMS over the other samples (NaN if none).
    """
    p = nrel5mw()
    steps = np.asarray(TURBULENT_TORQUE_STEPS.times)
    rows = []
    for (c, v), of in openfast.items():
        if c != controller:
            continue
        ref = three_dof[("reference model", v)]
        t = np.asarray(ref.time)
        keep = _window(t) & ~np.any((t[:, None] >= steps) & (t[:, None] < steps + T_AFTER_STEP), axis=1)
        target = np.asarray(ref.generator_torque_ref_model)
        slow = p.omega_g_rated * DERATING_BAND[1]
        derated = (np.interp(t, of.time, of.generator_speed) < slow) | (np.asarray(ref.generator_speed) < slow)
        row = {"controller": c, "wind_speed": v, "derated_pct": 100.0 * float(np.mean(derated[keep]))}
        for plant, run in (("openfast", of), ("three_dof", three_dof[(c, v)])):
            row[f"{plant}_max_overspeed_pct"] = 100.0 * max_overspeed(np.asarray(run.time), run.rotor_speed,
                                                                      p.omega_r_rated, t_start=T_SKIP).relative
        for plant, series in (("openfast", np.interp(t, of.time, of.generator_torque)),
                              ("three_dof", np.asarray(three_dof[(c, v)].generator_torque))):
            error = (series - target) / p.T_g_rated
            row[f"{plant}_rms_pu"] = float(np.sqrt(np.mean(error[keep] ** 2)))
            full = keep & ~derated
            row[f"{plant}_rms_full_load_pu"] = float(np.sqrt(np.mean(error[full] ** 2))) if np.any(full) else math.nan
        rows.append(row)
    return rows


def _spectrum(t, y):
    """Welch's power spectral density of ``y`` after :data:`T_SKIP` (its own sample rate; 20.48 s segments)."""
    from scipy.signal import welch

    t = np.asarray(t)
    keep = _window(t)
    fs = 1.0 / float(t[1] - t[0])
    return welch(np.asarray(y)[keep], fs=fs, nperseg=int(round(20.48 * fs)))


def _band_variance(f, psd, lo: float, hi: float) -> float:
    """The variance of a signal in ``lo <= f < hi`` from its spectral density (``f`` evenly spaced)."""
    return float(np.sum(psd[(f >= lo) & (f < hi)]) * (f[1] - f[0]))


def _at_rate_limit(run, p) -> np.ndarray:
    """Per step of ``run`` (``len(time) - 1``): whether the pitch moved at :data:`RATE_LIMIT_FRACTION` of its
    rate limit ``p.beta_rate_max`` or faster."""
    t, beta = np.asarray(run.time), np.asarray(run.pitch_deg)
    return np.abs(np.diff(beta) / np.diff(t)) >= RATE_LIMIT_FRACTION * math.degrees(p.beta_rate_max)


def pitch_band_rows(openfast: dict, three_dof: dict, bands=PITCH_BANDS) -> list[dict]:
    """Per controller and wind speed: the pitch's variance (deg^2) in each band on both plants.

    ``openfast_<lo>_<hi>`` and ``three_dof_<lo>_<hi>``, from Welch's spectral density of the pitch
    after :data:`T_SKIP`; ``tower_hz``, the frequency of the largest peak above 0.1 Hz of
    OpenFAST's tower-base fore-aft moment (its first fore-aft mode).
    """
    rows = []
    for (c, v), of in openfast.items():
        row = {"controller": c, "wind_speed": v}
        f_t, p_t = _spectrum(of.time, of.tower_base_fa_moment)
        above = f_t > 0.1
        row["tower_hz"] = float(f_t[above][np.argmax(p_t[above])])
        for plant, run in (("openfast", of), ("three_dof", three_dof[(c, v)])):
            f, p = _spectrum(run.time, run.pitch_deg)
            for lo, hi in bands:
                row[f"{plant}_{lo:g}_{hi:g}"] = _band_variance(f, p, lo, hi)
        rows.append(row)
    return rows


#: Where the drive-train torsion mode is looked for, Hz (the 3-DOF plant puts it at 2.2 Hz).
DRIVE_TRAIN_BAND = (1.0, 3.0)
#: A pitch rate counts as at its limit from this fraction of ``beta_rate_max`` on.
RATE_LIMIT_FRACTION = 0.9


def drive_train_rows(openfast: dict, three_dof: dict, band=DRIVE_TRAIN_BAND) -> list[dict]:
    """Per controller and wind speed: where each plant's drive-train mode lies and how the pitch answers it.

    After :data:`T_SKIP`, on each plant (``openfast_*``, ``three_dof_*``): ``*_hz``, the largest peak of the
    generator speed's spectral density in ``band`` (the torsion mode, in 0.05 Hz bins); ``*_pitch_var``,
    the pitch's variance in ``band`` (deg^2); ``*_rate_limited_pct``, the share of samples at which the
    pitch moves at :data:`RATE_LIMIT_FRACTION` of its rate limit or faster (%).
    """
    p = nrel5mw()
    lo, hi = band
    rows = []
    for (c, v), of in openfast.items():
        row = {"controller": c, "wind_speed": v}
        for plant, run in (("openfast", of), ("three_dof", three_dof[(c, v)])):
            f, ps = _spectrum(run.time, run.generator_speed)
            inside = (f >= lo) & (f < hi)
            row[f"{plant}_hz"] = float(f[inside][np.argmax(ps[inside])])
            row[f"{plant}_pitch_var"] = _band_variance(*_spectrum(run.time, run.pitch_deg), lo, hi)
            limited = _at_rate_limit(run, p)
            row[f"{plant}_rate_limited_pct"] = 100.0 * float(np.mean(limited[_window(np.asarray(run.time)[1:])]))
        rows.append(row)
    return rows


#: Seconds before a run's largest rotor speed in which :func:`overspeed_rows` looks at the pitch rate.
T_BEFORE_PEAK = 3.0


def overspeed_rows(*campaigns) -> list[dict]:
    """Where each run's largest rotor speed lies and what the pitch did just before it.

    For each ``(plant label, campaign)`` of ``campaigns`` and each of its runs: ``plant``, ``controller``,
    ``wind_speed``, ``t_peak`` (s, after :data:`T_SKIP`), ``speed_pu`` (the largest rotor speed, p.u. of
    rated), ``torque_pu`` (the generator torque then, p.u. of rated) and ``rate_limited_pct``, the share of
    the :data:`T_BEFORE_PEAK` s before the peak at which the pitch moved at :data:`RATE_LIMIT_FRACTION` of
    its rate limit or faster (%). The ``("reference model", v)`` entries of a 3-DOF campaign are skipped.
    """
    p = nrel5mw()
    rows = []
    for plant, runs in campaigns:
        for (c, v), r in runs.items():
            if c == "reference model":
                continue
            t = np.asarray(r.time)
            w = np.where(_window(t), np.asarray(r.rotor_speed), -np.inf)
            k = int(np.argmax(w))
            before = (t[1:] > t[k] - T_BEFORE_PEAK) & (t[1:] <= t[k])
            rows.append({"plant": plant, "controller": c, "wind_speed": v, "t_peak": float(t[k]),
                         "speed_pu": float(w[k] / p.omega_r_rated),
                         "torque_pu": float(np.asarray(r.generator_torque)[k] / p.T_g_rated),
                         "rate_limited_pct": 100.0 * float(np.mean(_at_rate_limit(r, p)[before]))})
    return rows


def seed_overspeed_rows(openfast_by_seed: dict, three_dof_by_seed: dict) -> list[dict]:
    """:func:`overspeed_rows` of every seed's runs on both plants, each row with its ``seed``."""
    rows = []
    for seed, runs in openfast_by_seed.items():
        pairs = (("OpenFAST", runs), ("3-DOF", three_dof_by_seed[seed]))
        rows += [{**r, "seed": int(seed)} for r in overspeed_rows(*pairs)]
    return rows


def overspeed_summary_rows(rows, *, above_pct: float = 10.0) -> list[dict]:
    """Per plant and controller, over :func:`seed_overspeed_rows`' rows: ``runs``, ``above`` (the runs whose
    largest rotor speed exceeds rated by more than ``above_pct`` %), ``largest_pu`` (the largest of all) and
    the share of the :data:`T_BEFORE_PEAK` s before each run's peak at the pitch rate limit: ``rate_median``,
    ``rate_min``, ``rate_max`` (%)."""
    out = []
    for plant, c in dict.fromkeys((r["plant"], r["controller"]) for r in rows):
        own = [r for r in rows if r["plant"] == plant and r["controller"] == c]
        rate = [r["rate_limited_pct"] for r in own]
        out.append({"plant": plant, "controller": c, "runs": len(own),
                    "above": sum(r["speed_pu"] > 1.0 + above_pct / 100.0 for r in own),
                    "largest_pu": max(r["speed_pu"] for r in own), "rate_median": float(np.median(rate)),
                    "rate_min": min(rate), "rate_max": max(rate)})
    return out


def openfast_figures(openfast_by_seed: dict, three_dof_by_seed: dict, *, controller: str = "mrc-2dof",
                     wind_speed: float = 16.0, seed: int = OPENFAST_SEED) -> dict:
    """``{file name: figure}``: ``controller`` at ``wind_speed`` and ``seed`` on both plants, and the loads
    on OpenFAST over every seed (:func:`seed_campaigns`, :func:`three_dof_seed_campaigns`)."""
    key = (controller, float(wind_speed))
    return {"openfast_16.png": plot_openfast_against_3dof(openfast_by_seed[seed][key], three_dof_by_seed[seed][key]),
            "openfast_loads.png": plot_openfast_loads(seed_rows(openfast_by_seed))}



# --------------------------------------------------------------------------------------
# The events: the gust and the fault ride throughs on both plants
# --------------------------------------------------------------------------------------

#: The controllers of each event scenario (``frt`` emulates the fault through the torque reference, which
#: ROSCO does not have).
EVENT_CONTROLLERS = {"gust": COMPARED, "frt": ("mrc-2dof",), "frt-remove-torque": COMPARED}
#: The chapter's fault start on OpenFAST, s: after the start-up transient of the shaft's torsion (ElastoDyn
#: starts the drive train untwisted, at zero shaft torque, and it rings for 10 s or more), where the 3-DOF
#: scenario's 2 s would put the fault inside it.
OPENFAST_FAULT_START = 20.0
#: Seconds before the fault in which the constant-wind run's pitch is measured (how still it holds).
STEADY_WINDOW = 10.0
#: Seconds after the fault's end over which the drive-train oscillation's decay is measured.
OSCILLATION_WINDOW = 4.0
#: The generator torque counts as recovered once it is back at this fraction of its value before the fault.
RECOVERY_FRACTION = 0.9
#: The 3-DOF runs' recording step, s (the 2.2 Hz drive-train mode resolved, as OpenFAST's 0.01 s output).
_EVENT_OUTPUT_DT = 0.01


def event_controllers(scenario: str, controllers=None) -> tuple:
    """``controllers`` (default :data:`EVENT_CONTROLLERS` of ``scenario``), each checked against the scenario."""
    if scenario not in EVENT_SCENARIOS:
        raise ValueError(f"scenario must be one of {', '.join(EVENT_SCENARIOS)}, got {scenario!r}")
    chosen = tuple(EVENT_CONTROLLERS[scenario] if controllers is None else controllers)
    for c in chosen:
        check_combination(scenario, c)
    return chosen


def openfast_event_runs(scenario: str, wind_speeds=GUST_SPEEDS, controllers=None, *, duration: float | None = None,
                        fault_start: float | None = None, workers: int = 2) -> dict:
    """``{(controller, wind speed): OpenFASTResult}``: an event ``scenario`` on OpenFAST (cached on disk).

    ``duration`` default the scenario's (:func:`wtmrc.study.openfast_runs.default_duration`); ``fault_start``
    (the fault ride throughs) default 2 s.
    """
    keys = _key_list(event_controllers(scenario, controllers), wind_speeds)
    return _openfast_cases(scenario, keys, workers, duration=duration, fault_start=fault_start)


def three_dof_event_runs(scenario: str, wind_speeds=GUST_SPEEDS, controllers=None, *,
                         duration: float | None = None, fault_start: float | None = None) -> dict:
    """``{(controller, wind speed): SimulationResult}``: the same event on wtmrc's 3-DOF plant.

    :func:`wtmrc.study.scenarios.gust` or :func:`~wtmrc.study.scenarios.frt` (``fault_mode``
    ``"lift-limits"`` for ``frt``, ``"remove-torque"`` for ``frt-remove-torque``) with the controller by
    its name (``mrc-2dof`` the Python controller on ideal measurements, ``rosco`` ROSCO's library), from
    the same steady state as the OpenFAST case, recorded every 0.01 s.
    """
    chosen = event_controllers(scenario, controllers)
    d = default_duration(scenario, fault_start) if duration is None else duration
    start = fault_interval(fault_start)[0]
    out = {}
    for c, v in _key_list(chosen, wind_speeds):
        if scenario == "gust":
            out[(c, v)] = gust(v, duration=d, controller=c, output_dt=_EVENT_OUTPUT_DT)
        else:
            mode = "lift-limits" if scenario == "frt" else "remove-torque"
            out[(c, v)] = frt(v, duration=d, fault_start=start, controller=c, fault_mode=mode,
                              output_dt=_EVENT_OUTPUT_DT)
    return out


def _gust_numbers(run, p) -> dict:
    t, w = np.asarray(run.time), np.asarray(run.rotor_speed)
    k = int(np.argmax(w))
    j = int(np.argmax(run.pitch_deg))
    return {"speed_max_pu": float(w[k] / p.omega_r_rated), "max_overspeed_pu": float(w[k] / p.omega_r_rated - 1.0),
            "t_speed_max": float(t[k]), "pitch_max_deg": float(run.pitch_deg[j]), "t_pitch_max": float(t[j]),
            "pitch_min_deg": float(np.min(run.pitch_deg))}


def _frt_numbers(run, p, fault_start=None) -> dict:
    start, end = fault_interval(fault_start)
    t = np.asarray(run.time)
    w = np.asarray(run.rotor_speed) / p.omega_r_rated
    tq = np.asarray(run.generator_torque) / p.T_g_rated
    shaft = np.asarray(run.shaft_torque) / (p.n_G * p.T_g_rated)
    k0 = int(np.searchsorted(t, start)) - 1           # the last sample before the fault
    k1 = int(np.searchsorted(t, end)) - 1             # the last sample inside it
    after = t >= start
    back = np.flatnonzero((t >= end) & (tq >= RECOVERY_FRACTION * tq[k0]))
    osc = drive_train_oscillation(run, end, min(end + OSCILLATION_WINDOW, float(t[-1])), p)
    before = (t >= start - STEADY_WINDOW) & (t < start)
    return {"pitch_std_before_deg": float(np.std(np.asarray(run.pitch_deg)[before])),
            "speed_before_pu": float(w[k0]), "speed_max_pu": float(np.max(w[after])),
            "speed_rise_pu": float(np.max(w[after]) - w[k0]), "t_speed_max": float(t[after][np.argmax(w[after])]),
            "torque_before_pu": float(tq[k0]), "torque_min_pu": float(np.min(tq[after])),
            "torque_at_fault_end_pu": float(tq[k1]),
            "recovery_s": float(t[back[0]] - end) if back.size else math.nan,
            "shaft_peak_pu": float(np.max(np.abs(shaft[after] - shaft[k0]))),
            "pitch_max_deg": float(np.max(run.pitch_deg[after])),
            "oscillation_hz": osc["frequency_hz"], "oscillation_damping": osc["damping_ratio"],
            "oscillation_first_peak_pu": osc["first_peak"] / p.T_g_rated}


def event_rows(scenario: str, openfast: dict, three_dof: dict | None = None, *,
               fault_start: float | None = None) -> list[dict]:
    """The numbers of an event's runs, one row per controller, wind speed and plant.

    Every row: ``scenario``, ``controller``, ``wind_speed``, ``plant`` (``"OpenFAST"``, ``"3-DOF"``).

    ``gust``: ``speed_max_pu`` (largest rotor speed, p.u. of rated), ``max_overspeed_pu`` (the same less 1),
    ``t_speed_max`` (s), ``pitch_max_deg`` (the pitch's peak) and ``t_pitch_max``, ``pitch_min_deg``.

    ``frt``, ``frt-remove-torque`` (the fault of :func:`wtmrc.study.openfast_runs.fault_interval` from
    ``fault_start``, default 2 s; the rows then also hold ``fault_start``): ``pitch_std_before_deg`` (the
    pitch's standard deviation in the constant wind of the :data:`STEADY_WINDOW` s before the fault, or
    of the whole run before it if shorter);
    ``speed_before_pu`` (the last sample before the fault), ``speed_max_pu`` and ``speed_rise_pu`` (the
    largest rotor speed from the fault's start on, and its rise over ``speed_before_pu``), ``t_speed_max``;
    ``torque_before_pu``, ``torque_min_pu`` (the dip), ``torque_at_fault_end_pu`` (the last sample inside
    the fault), ``recovery_s`` (s from the fault's end until the generator torque is back at
    :data:`RECOVERY_FRACTION` of ``torque_before_pu``, NaN if not within the run); ``shaft_peak_pu`` (the
    largest deviation of the low-speed shaft torque from its value before the fault, p.u. of rated shaft
    torque ``n_G T_g_rated``); ``pitch_max_deg``; the drive-train oscillation after the fault
    (:func:`wtmrc.study.evaluation.drive_train_oscillation` of the generator's acceleration torque over
    :data:`OSCILLATION_WINDOW` s from the fault's end): ``oscillation_hz``, ``oscillation_damping``
    (damping ratio from the decay of its first peaks) and ``oscillation_first_peak_pu`` (p.u. of rated
    generator torque). All from the recorded samples (OpenFAST's every 0.01 s).
    """
    if scenario not in EVENT_SCENARIOS:
        raise ValueError(f"scenario must be one of {', '.join(EVENT_SCENARIOS)}, got {scenario!r}")
    p = nrel5mw()
    plants = [("OpenFAST", openfast)] + ([("3-DOF", three_dof)] if three_dof is not None else [])
    rows = []
    for (c, v) in openfast:
        for plant, runs in plants:
            row = {"scenario": scenario, "controller": c, "wind_speed": float(v), "plant": plant}
            if scenario == "gust":
                row.update(_gust_numbers(runs[(c, v)], p))
            else:
                row.update({"fault_start": fault_interval(fault_start)[0], **_frt_numbers(runs[(c, v)], p, fault_start)})
            rows.append(row)
    return rows


def openfast_event_rows(wind_speeds=GUST_SPEEDS, scenarios=EVENT_SCENARIOS, controllers=None, *,
                        duration: float | None = None, fault_start: float | None = None, workers: int = 2) -> list[dict]:
    """:func:`event_rows` of each event scenario at ``wind_speeds``, on OpenFAST and on the 3-DOF plant.

    ``controllers`` default each scenario's :data:`EVENT_CONTROLLERS`; ``duration`` default the scenario's;
    ``fault_start`` (the fault ride throughs only) default 2 s.
    """
    rows = []
    for scenario in scenarios:
        chosen = event_controllers(scenario, controllers)
        start = fault_start if scenario != "gust" else None
        of = openfast_event_runs(scenario, wind_speeds, chosen, duration=duration, fault_start=start, workers=workers)
        rows += _rows_with_twins(scenario, of, wind_speeds, chosen, duration=duration, fault_start=start)
    return rows


def _rows_with_twins(scenario: str, openfast: dict, wind_speeds, controllers, *, duration=None, fault_start=None):
    """:func:`event_rows` of an event's OpenFAST runs ``openfast`` and of their 3-DOF twins, run here."""
    three = three_dof_event_runs(scenario, wind_speeds, controllers, duration=duration, fault_start=fault_start)
    return event_rows(scenario, openfast, three, fault_start=fault_start)


def openfast_event_figures(wind_speed: float = 16.0, *, fault_start: float | None = OPENFAST_FAULT_START) -> dict:
    """``{file name: figure}``: the gust and the fault ride throughs at ``wind_speed`` on both plants.

    ``openfast_gust_<v>.png``: both controllers in the gust; ``openfast_frt_<v>.png``: ``mrc-2dof`` on
    ``frt`` and both controllers on ``frt-remove-torque`` (the fault from ``fault_start``, default
    :data:`OPENFAST_FAULT_START`), from 1 s before the fault to 3 s after it.
    """
    v = float(wind_speed)
    start = fault_interval(fault_start)[0]
    figures = {}
    for name, scenarios, t_range in (("gust", ("gust",), None),
                                     ("frt", ("frt", "frt-remove-torque"), (start - 1.0, start + 3.0))):
        runs = {}
        for scenario in scenarios:
            kw = {} if scenario == "gust" else {"fault_start": fault_start}
            of = openfast_event_runs(scenario, (v,), **kw)
            three = three_dof_event_runs(scenario, (v,), **kw)
            for (c, _), r in of.items():
                label = c if name == "gust" else f"{c}, {scenario}"
                runs[(label, "OpenFAST")] = r
                runs[(label, "3-DOF")] = three[(c, v)]
        title = f"{'extreme operating gust' if name == 'gust' else 'fault ride through'} at {v:g} m/s"
        figures[f"openfast_{name}_{v:g}.png"] = plot_openfast_event(runs, title=title, t_range=t_range)
    return figures


#: Mean wind speeds of the chapter's fault ride throughs on OpenFAST, m/s.
FAULT_SPEEDS = (12.0, 16.0)
#: The chapter's fault ride throughs: the paper's (the torque reference to 0 p.u.) and the one that removes
#: the demanded torque.
FAULT_SCENARIOS = ("frt", "frt-remove-torque")


@dataclass(frozen=True)
class ChapterRuns:
    """The runs of the chapter "Tower and blades" (:func:`chapter_runs`), on OpenFAST and on the 3-DOF plant.

    ``by_seed``, ``three_by_seed``: :func:`seed_campaigns` and :func:`three_dof_seed_campaigns` (constant
    rated references); ``stepped``, ``stepped_3dof``: ``mrc-2dof`` with the torque steps; ``field_by_seed``:
    the TurbSim full field over :data:`FULL_FIELD_SEEDS`; ``gust_rows``, ``fault_rows``:
    :func:`openfast_event_rows` of the gusts at :data:`OPENFAST_WIND_SPEEDS` and the fault ride throughs
    (:data:`FAULT_SCENARIOS` at :data:`FAULT_SPEEDS`, the fault at :data:`OPENFAST_FAULT_START`).
    """

    by_seed: dict
    three_by_seed: dict
    stepped: dict
    stepped_3dof: dict
    field_by_seed: dict
    gust_rows: list
    fault_rows: list


def openfast_cases(workers: int = 2) -> dict:
    """Run (or read back) every OpenFAST case of :func:`chapter_runs`, without their 3-DOF twins.

    The one list of the chapter's OpenFAST cases: ``{"by_seed": seed_campaigns, "stepped": mrc-2dof
    with the torque steps, "field_by_seed": the TurbSim full field, scenario: openfast_event_runs}`` for
    the gust at :data:`OPENFAST_WIND_SPEEDS` and each of :data:`FAULT_SCENARIOS` at :data:`FAULT_SPEEDS`.
    A first call on a machine runs them (about 45 to 60 minutes on two cores) and fills the result
    cache (:func:`wtmrc.sim.openfast.run_case`); later calls read them back in seconds.
    ``python3 dev.py test``, ``book`` and ``chapter openfast`` make this call before the chapter runs, so
    that no cell of it waits for OpenFAST longer than the cell timeout. The twins are simulations of
    wtmrc's own plant: the chapter computes them, and this call leaves them out so that it does not wait
    for the kernel's library, which builds meanwhile in a process of its own on a fresh install
    (:func:`wtmrc.sim.kernel.start_library_build`) and is ready, or nearly, when the tests need it.
    """
    start_library_build()
    cases = {
        "by_seed": seed_campaigns(workers=workers),
        "stepped": openfast_campaign(controllers=("mrc-2dof",), scenario="turbulent", workers=workers),
        "field_by_seed": seed_campaigns(FULL_FIELD_SEEDS, scenario="turbulent-full-field-rated", workers=workers),
        "gust": openfast_event_runs("gust", OPENFAST_WIND_SPEEDS, workers=workers),
    }
    for scenario in FAULT_SCENARIOS:
        cases[scenario] = openfast_event_runs(scenario, FAULT_SPEEDS, fault_start=OPENFAST_FAULT_START,
                                              workers=workers)
    return cases


def chapter_runs(workers: int = 2) -> ChapterRuns:
    """Every OpenFAST case of the chapter "Tower and blades" (:func:`openfast_cases`) and its 3-DOF twins.

    The OpenFAST cases are read from the result cache where :func:`openfast_cases` (or an earlier call)
    left them, else run (about 45 to 60 minutes on two cores the first time on a machine).
    """
    cases = openfast_cases(workers)
    faults = [row for scenario in FAULT_SCENARIOS
              for row in _rows_with_twins(scenario, cases[scenario], FAULT_SPEEDS, None,
                                          fault_start=OPENFAST_FAULT_START)]
    return ChapterRuns(
        by_seed=cases["by_seed"],
        three_by_seed=three_dof_seed_campaigns(),
        stepped=cases["stepped"],
        stepped_3dof=three_dof_campaign(controllers=("mrc-2dof",), scenario="turbulent"),
        field_by_seed=cases["field_by_seed"],
        gust_rows=_rows_with_twins("gust", cases["gust"], OPENFAST_WIND_SPEEDS, None),
        fault_rows=faults,
    )
