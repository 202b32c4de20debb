"""Figures of the chapter "Comparison with a gain-scheduled PI baseline".

Each ``plot_*`` function takes objects the package computed (a
:class:`wtmrc.control.PIGainSchedule`, simulation results, a
:class:`wtmrc.study.MonteCarloResult`) and returns a matplotlib figure;
nothing is simulated here. Signals are in per unit of the rated values (rotor
speed 12.1 rpm, generator torque 43 093.55 N m, electrical power 5 MW), pitch
in degrees, shaft torque in MN m.
"""

from __future__ import annotations

import math

import numpy as np

from wtmrc.plant.turbine import nrel5mw
from wtmrc.report.plots._style import paper_style
from wtmrc.study.runlog import METRIC_DISPLAY, SUMMARY_METRICS

__all__ = [
    "CONTROLLER_COLOURS",
    "CONTROLLER_LABELS",
    "plot_gain_schedule",
    "plot_paired_runs",
    "plot_frt_pair",
    "plot_intervals",
    "FIGURES",
    "plot_figures",
    "ROSCO_FIGURES",
    "plot_rosco_figures",
]

#: Colour of each controller name (wtmrc.study.montecarlo.CONTROLLERS) in every figure.
CONTROLLER_COLOURS = {"mrc": "tab:blue", "mrc-aw": "tab:cyan", "pi": "tab:red", "pi-cp": "tab:orange",
                      "pi-fl": "tab:pink", "rosco": "tab:purple"}
#: Legend label of each controller name.
CONTROLLER_LABELS = {"mrc": "MRC PDC", "mrc-aw": "MRC PDC + anti-windup", "pi": "PI baseline",
                     "pi-cp": "PI, constant power", "pi-fl": "PI, no partial-load fallback",
                     "rosco": "NREL ROSCO 2.10.6"}

def _params(params):

    return nrel5mw() if params is None else params


def _style(name, k):
    return CONTROLLER_COLOURS.get(name, f"C{k}"), CONTROLLER_LABELS.get(name, name)


def plot_gain_schedule(schedule, linear=None):
    """Gains ``K_P`` (s) and ``K_I`` (-) over the scheduling pitch, and the frozen closed-loop poles.

    Parameters
    ----------
    schedule : wtmrc.control.PIGainSchedule
        The exact per-point schedule.
    linear : wtmrc.control.PIGainSchedule, optional
        ROSCO's linear-fit schedule (``tune_pitch_pi(..., fit="linear")``), drawn dashed
        with its frozen closed-loop poles.
    """
    import matplotlib.pyplot as plt

    pitch = np.degrees(schedule.pitch)
    with paper_style():
        fig, axes = plt.subplots(1, 3, figsize=(10.0, 3.4))
        axes[0].plot(pitch, schedule.kp, "o-", ms=3, color="tab:red", label="exact per point")
        axes[0].set_ylabel("$K_P$ (s)")
        axes[1].plot(pitch, schedule.ki, "o-", ms=3, color="tab:purple", label="exact per point")
        axes[1].set_ylabel("$K_I$ (-)")
        if linear is not None:
            lp = np.degrees(linear.pitch)
            axes[0].plot(lp, linear.kp, "--", color="0.3", label="ROSCO's linear fit")
            axes[1].plot(lp, linear.ki, "--", color="0.3", label="ROSCO's linear fit")
            for ax in axes[:2]:
                ax.legend(fontsize=7)
        for ax in axes[:2]:
            ax.set_xlabel("scheduling pitch $\\beta$ (deg)")
        ax = axes[2]
        poles = schedule.closed_loop_poles().ravel()
        cp = schedule.closed_loop_poles("constant_power").ravel()
        ax.plot(poles.real, poles.imag, "x", color="tab:red", ms=8, label="constant torque (tuning plant)")
        ax.plot(cp.real, cp.imag, "+", color="tab:orange", ms=8, label="constant power")
        if linear is not None:
            lin = linear.closed_loop_poles().ravel()
            ax.plot(lin.real, lin.imag, ".", color="0.3", ms=4, label="linear fit, constant torque")
        t = np.linspace(-math.pi / 2, math.pi / 2, 100) + math.pi
        ax.plot(schedule.omega_n * np.cos(t), schedule.omega_n * np.sin(t), color="0.6", lw=0.8,
                label=f"$|s| = \\omega_n$ = {schedule.omega_n:g} rad/s")
        ax.set_xlabel("Re (1/s)")
        ax.set_ylabel("Im (1/s)")
        ax.set_aspect("equal")
        ax.legend(fontsize=6, loc="center left")  # the left of the half circle is empty
        fig.tight_layout()
    return fig


def plot_paired_runs(runs: dict, params=None, *, title: str | None = None):
    """The same scenario (same wind) under several controllers, one colour each.

    Panels from top: wind speed, rotor speed, generator torque (reference
    dashed), pitch, shaft torque.

    Parameters
    ----------
    runs : dict
        ``{controller name: SimulationResult}``.
    params : TurbineParameters, optional
    title : str, optional
    """
    import matplotlib.pyplot as plt

    p = _params(params)
    with paper_style():
        fig, axes = plt.subplots(5, 1, figsize=(7.5, 10.0), sharex=True)
        first = max(runs.values(), key=lambda r: r.time[-1])  # the longest run (a diverged one stops early)
        axes[0].plot(first.time, first.wind_speed, color="0.3", lw=0.8)
        for k, (name, r) in enumerate(runs.items()):
            colour, label = _style(name, k)
            if r.diverged:
                label += f" (diverged at {r.diverged_at:.1f} s)"
            pu = r.per_unit(p)
            axes[1].plot(r.time, pu["rotor_speed"], color=colour, lw=1.0, label=label)
            axes[2].plot(r.time, pu["generator_torque"], color=colour, lw=1.0)
            axes[3].plot(r.time, r.pitch_deg, color=colour, lw=1.0)
            axes[4].plot(r.time, 1e-6 * r.shaft_torque, color=colour, lw=0.8)
            if r.diverged:
                for ax in axes:
                    ax.axvline(r.diverged_at, color=colour, lw=0.8, ls=":")
        pu = first.per_unit(p)
        axes[1].plot(first.time, pu["rotor_speed_ref"], color="k", ls="--", lw=0.9)
        axes[2].plot(first.time, pu["generator_torque_ref"], color="k", ls="--", lw=0.9, label="reference $w$")
        axes[0].set_ylabel("wind $v$ (m/s)")
        axes[1].set_ylabel("$\\omega_r$ (p.u.)")
        axes[2].set_ylabel("$T_g$ (p.u.)")
        axes[3].set_ylabel("pitch $\\beta$ (deg)")
        axes[4].set_ylabel("shaft torque (MN m)")
        axes[4].set_xlabel("time (s)")
        axes[1].legend(fontsize=8, loc="upper right")
        axes[2].legend(fontsize=8, loc="lower right")
        axes[4].set_xlim(first.time[0], first.time[-1])
        if title:
            axes[0].set_title(title)
        fig.align_ylabels(axes)
        fig.tight_layout()
    return fig


def plot_frt_pair(runs: dict, params=None, *, window=(1.0, 7.0)):
    """Fault ride through under several controllers: generator torque, rotor speed, torsion angle, pitch.

    Parameters
    ----------
    runs : dict
        ``{controller name: SimulationResult}`` of :func:`wtmrc.study.frt`.
    window : (float, float)
        Time axis limits in s.
    """
    import matplotlib.pyplot as plt

    p = _params(params)
    with paper_style():
        fig, axes = plt.subplots(2, 2, figsize=(9.5, 6.0), sharex=True)
        for k, (name, r) in enumerate(runs.items()):
            colour, label = _style(name, k)
            pu = r.per_unit(p)
            axes[0, 0].plot(r.time, pu["generator_torque"], color=colour, label=label)
            axes[0, 0].plot(r.time, pu["generator_torque_demand"], color=colour, ls="--", lw=0.8)
            axes[1, 0].plot(r.time, pu["rotor_speed"], color=colour)
            axes[0, 1].plot(r.time, 1e3 * r.torsion_angle, color=colour)
            axes[1, 1].plot(r.time, r.pitch_deg, color=colour)
        first = next(iter(runs.values()))
        axes[0, 0].plot(first.time, first.per_unit(p)["generator_torque_ref"], color="k", ls=":", lw=0.9,
                        label="reference $w$")
        axes[0, 0].set_ylabel("$T_g$ (solid), $T_{g,d}$ (dashed) (p.u.)")
        axes[1, 0].set_ylabel("rotor speed $\\omega_r$ (p.u.)")
        axes[0, 1].set_ylabel("torsion angle $\\Delta\\theta$ (mrad)")
        axes[1, 1].set_ylabel("pitch $\\beta$ (deg)")
        for a in axes[1]:
            a.set_xlabel("time (s)")
        axes[0, 0].legend(fontsize=8, loc="lower right")
        axes[1, 1].set_xlim(*window)
        fig.tight_layout()
    return fig


def plot_intervals(result, metrics=None, *, ncols: int = 3):
    """Monte Carlo means and their 95 % t-intervals over the mean wind speed, one panel per metric.

    Parameters
    ----------
    result : wtmrc.study.MonteCarloResult
    metrics : sequence of str, optional
        Default: every metric of :data:`wtmrc.study.runlog.SUMMARY_METRICS` except
        the absolute overspeed (the relative one is shown).
    ncols : int
        Panels per row.
    """
    import matplotlib.pyplot as plt


    if metrics is None:
        metrics = [m for m in SUMMARY_METRICS if m != "max_overspeed"]
    rows = {(r["controller"], r["wind_speed"], r["metric"]): r for r in result.summary()}
    nrows = int(math.ceil(len(metrics) / ncols))
    speeds = np.array(result.wind_speeds)
    n_c = len(result.controllers)
    offsets = (np.arange(n_c) - (n_c - 1) / 2) * 0.25
    with paper_style():
        fig, axes = plt.subplots(nrows, ncols, figsize=(3.4 * ncols, 2.6 * nrows), squeeze=False)
        for a, m in zip(axes.ravel(), metrics):
            label, scale, unit = METRIC_DISPLAY.get(m, (m, 1.0, ""))
            for k, c in enumerate(result.controllers):
                colour, clabel = _style(c, k)
                mean = np.array([rows[(c, v, m)]["mean"] for v in speeds]) * scale
                lo = np.array([rows[(c, v, m)]["ci_low"] for v in speeds]) * scale
                hi = np.array([rows[(c, v, m)]["ci_high"] for v in speeds]) * scale
                yerr = np.vstack([mean - lo, hi - mean])
                yerr = np.where(np.isfinite(yerr), yerr, 0.0)
                a.errorbar(speeds + offsets[k], mean, yerr=yerr, fmt="o", ms=4, capsize=3, color=colour,
                           label=clabel)
            missing = [CONTROLLER_LABELS.get(c, c) for c in result.controllers
                       if all(rows[(c, v, m)]["n"] == 0 for v in speeds)]
            if missing:
                a.text(0.02, 0.02, "no value (n = 0): " + ", ".join(missing), transform=a.transAxes, fontsize=7,
                       color="0.35", va="bottom")
            a.set_title(label, fontsize=9)
            a.set_ylabel(unit)
            a.set_xticks(speeds)
            a.set_xlabel("mean wind (m/s)", fontsize=8)
        for a in axes.ravel()[len(metrics):]:
            a.set_visible(False)
        axes[0, 0].legend(fontsize=7)
        fig.suptitle(f"mean and 95 % t-interval of the mean over {len(result.seeds)} seeds", fontsize=10)
        fig.tight_layout()
    return fig


#: The chapter's figures, in book order, and the key of :func:`wtmrc.report.comparison_study` each draws
#: (``None``: the Monte Carlo campaign).
FIGURES = {"comparison_gain_schedule.png": "schedule", "comparison_turbulent_16.png": "turbulent_16",
           "comparison_turbulent_12_seed6.png": "turbulent_12", "comparison_frt.png": "frt_removed",
           "comparison_montecarlo.png": None}


def plot_figures(data: dict, campaign=None, names=None) -> dict:
    """The comparison chapter's figures (file name -> matplotlib figure).

    Parameters
    ----------
    data : dict
        The result of :func:`wtmrc.report.comparison_study`.
    campaign : wtmrc.study.MonteCarloResult, optional
        :func:`wtmrc.report.comparison_monte_carlo`; needed for ``comparison_montecarlo.png`` only.
    names : sequence of str, optional
        The files to draw (default: every one of :data:`FIGURES` that ``data`` and ``campaign`` allow).

    Returns
    -------
    dict
    """
    if names is None:
        names = [n for n, key in FIGURES.items() if key is not None or campaign is not None]
    unknown = [n for n in names if n not in FIGURES]
    if unknown:
        raise ValueError(f"{unknown} are not figures of the comparison chapter ({', '.join(FIGURES)})")
    p = data["turbine"]
    out = {}
    for name in names:
        key = FIGURES[name]
        if key == "schedule":
            out[name] = plot_gain_schedule(data["schedule"], data["linear"])
        elif key in data["turbulent_cases"]:
            v, seed = data["turbulent_cases"][key]
            out[name] = plot_paired_runs(data[key], p, title=f"turbulent scenario, {v:g} m/s, seed {seed}")
        elif key == "frt_removed":
            out[name] = plot_frt_pair(data[key], p)
        else:
            if campaign is None:
                raise ValueError(f"{name} needs the Monte Carlo campaign")
            out[name] = plot_intervals(campaign)
    return out


#: File names of the figures of the chapter "Against NREL's ROSCO", in the order :func:`plot_rosco_figures` draws them.
ROSCO_FIGURES = ("rosco_turbulent_16.png", "rosco_montecarlo.png", "rosco_montecarlo_estimated.png")


def plot_rosco_figures(runs: dict, campaign, campaign_estimated, *, wind_speed: float = 16.0, seed: int = 1) -> dict:
    """``{file name: figure}`` of :data:`ROSCO_FIGURES`.

    Parameters
    ----------
    runs : dict
        ``{controller name: SimulationResult}`` of one turbulent wind
        (:func:`wtmrc.report.rosco_comparison.rosco_paired_runs`).
    campaign, campaign_estimated : wtmrc.study.MonteCarloResult
        The chapter's campaigns on ideal and on estimated measurements.
    wind_speed, seed
        Of ``runs``, for the title.
    """
    title = f"turbulent scenario at rated torque, {wind_speed:g} m/s, seed {seed}"
    # at rated torque there is no reference step, so no torque settles: no settling-time panel
    metrics = [m for m in SUMMARY_METRICS if m not in ("max_overspeed", "torque_settling_time_mean")]
    figs = (plot_paired_runs(runs, title=title), plot_intervals(campaign, metrics),
            plot_intervals(campaign_estimated, metrics))
    return dict(zip(ROSCO_FIGURES, figs))
