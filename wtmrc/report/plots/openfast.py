"""Figures of the chapter "Tower and blades" (OpenFAST's NREL 5 MW against the 3-DOF plant)."""

from __future__ import annotations

import numpy as np

from wtmrc.plant.turbine import RPM, nrel5mw
from wtmrc.report.plots._style import paper_style

__all__ = ["plot_openfast_against_3dof", "plot_openfast_event", "plot_openfast_loads"]

_PLANTS = (("OpenFAST", "tab:blue", "-"), ("3-DOF", "0.35", "--"))


def plot_openfast_against_3dof(openfast, three_dof, *, title: str = ""):
    """One controller on one wind, the two plants: rotor speed, pitch, generator torque, tower-base moment.

    Parameters
    ----------
    openfast : OpenFASTResult
        :func:`wtmrc.report.openfast_comparison.openfast_campaign`'s run.
    three_dof : SimulationResult
        The same controller and wind on wtmrc's 3-DOF plant
        (:func:`wtmrc.report.openfast_comparison.three_dof_campaign`).
    """
    import matplotlib.pyplot as plt

    panels = (("rotor_speed", 1 / RPM, "rotor speed (rpm)"), ("pitch_deg", 1.0, "pitch (deg)"),
              ("generator_torque", 1e-3, "generator torque (kN m)"))
    with paper_style():
        fig, axes = plt.subplots(4, 1, sharex=True, figsize=(8.0, 7.4))
        for ax, (name, scale, label) in zip(axes, panels):
            for (plant, colour, style), run in zip(_PLANTS, (openfast, three_dof)):
                ax.plot(run.time, np.asarray(getattr(run, name)) * scale, color=colour, ls=style, lw=0.9, label=plant)
            ax.set_ylabel(label)
        axes[0].legend(loc="upper right", ncol=2)
        axes[3].plot(openfast.time, np.asarray(openfast.tower_base_fa_moment) * 1e-6, color="tab:blue", lw=0.9)
        axes[3].set_ylabel("tower-base fore-aft\nmoment (MN m)")
        axes[3].set_xlabel("time (s)")
        if title:
            axes[0].set_title(title)
        fig.tight_layout()
    return fig


def plot_openfast_loads(rows: list[dict], controllers=("mrc-2dof", "rosco")):
    """Damage-equivalent loads on OpenFAST against the mean wind speed, one line per controller.

    The line joins the means over the runs at each wind speed (the seeds of
    :func:`wtmrc.report.openfast_comparison.seed_rows`), the dots are the runs.

    Parameters
    ----------
    rows : list of dict
        :func:`wtmrc.report.openfast_comparison.load_rows` or ``seed_rows`` (their ``OpenFAST`` rows are drawn).
    """
    import matplotlib.pyplot as plt

    panels = (("del_tower_base_fa_mnm", "tower-base fore-aft DEL,\nm = 4 (MN m)"),
              ("del_blade_root_flap_mnm", "blade-root flap DEL,\nm = 10 (MN m)"),
              ("del_shaft_mnm", "low-speed shaft DEL,\nm = 4 (MN m)"),
              ("pitch_travel_deg", "pitch travel (deg)"))
    colours = {"mrc-2dof": "tab:red", "rosco": "tab:green"}
    with paper_style():
        fig, axes = plt.subplots(1, 4, figsize=(11.0, 3.2))
        for ax, (key, label) in zip(axes, panels):
            for c in controllers:
                shown = [r for r in rows if r["controller"] == c and r["plant"] == "OpenFAST"]
                winds = sorted({r["wind_speed"] for r in shown})
                means = [np.mean([r[key] for r in shown if r["wind_speed"] == v]) for v in winds]
                colour = colours.get(c, "0.3")
                ax.plot(winds, means, "-", color=colour, lw=1.2, label=c)
                ax.plot([r["wind_speed"] for r in shown], [r[key] for r in shown], "o", color=colour, ms=3,
                        alpha=0.6)
            ax.set_ylabel(label)
            ax.set_xlabel("mean wind speed (m/s)")
            ax.set_ylim(bottom=0.0)
        axes[0].legend(loc="lower right")
        fig.tight_layout()
    return fig


_EVENT_COLOURS = ("tab:red", "tab:green", "tab:purple", "tab:orange")


def plot_openfast_event(runs: dict, *, title: str = "", t_range=None):
    """An event (the gust, a fault ride through) on both plants: rotor speed, pitch, generator and shaft torque.

    Parameters
    ----------
    runs : dict
        ``{(label, plant): result}``, ``plant`` ``"OpenFAST"`` (an OpenFASTResult, solid) or ``"3-DOF"``
        (a SimulationResult, dashed); one colour per label, in the order of first appearance
        (:func:`wtmrc.report.openfast_comparison.openfast_event_figures`).
    title : str
        Above the first panel.
    t_range : (float, float), optional
        The time axis' limits, s (default the whole runs).
    """
    import matplotlib.pyplot as plt

    p = nrel5mw()
    panels = (("rotor_speed", 1.0 / p.omega_r_rated, "rotor speed (p.u.)"), ("pitch_deg", 1.0, "pitch (deg)"),
              ("generator_torque", 1.0 / p.T_g_rated, "generator torque (p.u.)"),
              ("shaft_torque", 1.0 / (p.n_G * p.T_g_rated), "low-speed shaft\ntorque (p.u.)"))
    labels = list(dict.fromkeys(label for label, _ in runs))
    styles = {"OpenFAST": "-", "3-DOF": "--"}
    with paper_style():
        fig, axes = plt.subplots(4, 1, sharex=True, figsize=(8.0, 7.4))
        for ax, (name, scale, ylabel) in zip(axes, panels):
            for (label, plant), run in runs.items():
                colour = _EVENT_COLOURS[labels.index(label) % len(_EVENT_COLOURS)]
                ax.plot(run.time, np.asarray(getattr(run, name)) * scale, color=colour, ls=styles[plant], lw=0.9,
                        label=f"{label} ({plant})")
            ax.set_ylabel(ylabel)
        axes[0].legend(loc="upper right", ncol=2, fontsize="small")
        axes[3].set_xlabel("time (s)")
        if t_range is not None:
            axes[3].set_xlim(*t_range)
        if title:
            axes[0].set_title(title)
        fig.tight_layout()
    return fig
