"""Figures of the chapter "On measured signals" (``book/measured.md``).

The ``plot_*`` functions take what :mod:`wtmrc.report` computed
(:func:`wtmrc.report.measured_study`, :func:`wtmrc.report.measured_noise_sweep`,
:func:`wtmrc.report.measured_monte_carlo`) and return matplotlib figures;
nothing is simulated in them. Signals are in per unit of the rated values,
pitch in degrees.
"""

from __future__ import annotations

import numpy as np

from wtmrc.measure.measured import TORQUE_TARGET, WIND_ESTIMATE_TARGET
from wtmrc.plant.turbine import nrel5mw
from wtmrc.report.plots._style import paper_style
from wtmrc.report.plots.comparison import plot_intervals

__all__ = [
    "FIGURES",
    "plot_scenarios",
    "plot_estimators",
    "plot_pi",
    "plot_noise_sweep",
    "plot_figures",
]

#: File names of the chapter's figures, in chapter order.
FIGURES = ("measured_scenarios.png", "measured_estimators.png", "measured_pi.png", "measured_montecarlo.png",
           "measured_noise_sweep.png")

_KIND = {"ideal": ("0.45", "ideal (exact state)"), "estimated": ("tab:blue", "estimated")}


def plot_scenarios(data: dict):
    """The book's controller on ideal and estimated measurements: turbulence, gust, FRT (columns);
    rotor speed, generator torque with its reference model, pitch (rows)."""
    import matplotlib.pyplot as plt


    p = nrel5mw()
    titles = {"turbulent": f"turbulence, {data['wind_speed']:g} m/s, seed {data['seed']}",
              "gust": f"gust from {data['wind_speed']:g} m/s", "frt": "fault ride through"}
    windows = {"turbulent": None, "gust": None, "frt": (1.0, 6.0)}
    with paper_style():
        fig, axes = plt.subplots(3, 3, figsize=(11.0, 7.2), sharex="col")
        for j, (scen, pair) in enumerate(data["mrc"].items()):
            for kind, r in pair.items():
                colour, label = _KIND[kind]
                t = r.time
                keep = slice(None) if windows[scen] is None else (t >= windows[scen][0]) & (t <= windows[scen][1])
                axes[0, j].plot(t[keep], r.rotor_speed[keep] / p.omega_r_rated, color=colour, lw=1.0, label=label)
                axes[1, j].plot(t[keep], r.generator_torque[keep] / p.T_g_rated, color=colour, lw=1.0, label=label)
                axes[2, j].plot(t[keep], r.pitch_deg[keep], color=colour, lw=1.0)
                if kind == "ideal":
                    axes[1, j].plot(t[keep], r.generator_torque_ref_model[keep] / p.T_g_rated, "k--", lw=0.8,
                                    label="reference model")
            axes[0, j].set_title(titles[scen], fontsize=10)
            axes[2, j].set_xlabel("time (s)")
        axes[0, 0].set_ylabel("rotor speed (p.u.)")
        axes[1, 0].set_ylabel("generator torque (p.u.)")
        axes[2, 0].set_ylabel("pitch (deg)")
        axes[1, 0].legend(fontsize=7, loc="lower left")
        fig.tight_layout()
    return fig


def plot_estimators(data: dict, window=(20.0, 35.0)):
    """Each wind estimate against the wind the rotor sees (top: the hub-height point series; bottom: the
    rotor-effective wind as the plant's input), in a window of the turbulent run."""
    import matplotlib.pyplot as plt

    runs = (("hub-height point wind", data["mrc"]["turbulent"]["estimated"], data["wrapper"]),
            ("rotor-effective wind", data["effective"]["result"], data["effective"]["wrapper"]))
    colours = {"observer": "tab:blue", "ekf": "tab:red", "ekf-sensors": "tab:orange", "ts": "tab:green"}
    with paper_style():
        fig, axes = plt.subplots(2, 1, figsize=(8.0, 5.6), sharex=True)
        for a, (title, r, w) in zip(axes, runs):
            h = w.history()
            keep = (r.time >= window[0]) & (r.time <= window[1])
            a.plot(r.time[keep], r.wind_speed[keep], color="k", lw=1.6, label="wind the rotor sees")
            hk = (h["time"] >= window[0]) & (h["time"] <= window[1])
            for k, label in data["estimator_labels"].items():
                key = "wind_speed_estimate" if k == "observer" else f"wind_speed_estimate_{k}"
                a.plot(h["time"][hk], h[key][hk], color=colours[k], lw=0.9, label=label)
            a.set_ylabel("wind speed (m/s)")
            a.set_title(title, fontsize=10)
        axes[1].legend(fontsize=7, ncol=2, loc="lower left")
        axes[1].set_xlabel("time (s)")
        fig.tight_layout()
    return fig


def plot_pi(data: dict):
    """Left: the two PI schedules (``K_P`` over wind speed: exact per point and ROSCO's linear fit,
    ``data["schedules"]``); right: rotor speed of the PIs and the MRC on estimated measurements in the
    same turbulence."""
    import matplotlib.pyplot as plt


    p = nrel5mw()
    exact, linear = data["schedules"]["exact"], data["schedules"]["linear"]
    colours = {"mrc-2dof": "tab:blue", "pi-rosco": "tab:red", "pi-rosco-exact": "tab:purple"}
    with paper_style():
        fig, axes = plt.subplots(1, 2, figsize=(10.0, 3.6), gridspec_kw={"width_ratios": [1, 1.6]})
        axes[0].plot(exact.wind_speed, -exact.kp, "o-", ms=3, color="tab:purple", label="exact per point")
        axes[0].plot(linear.wind_speed, -linear.kp, "s-", ms=3, color="tab:red", label="ROSCO: A, B linear in v")
        axes[0].set_xlabel("wind speed (m/s)")
        axes[0].set_ylabel("$-K_P$ (s)")
        axes[0].legend(fontsize=8)
        runs = {"mrc-2dof": data["mrc"]["turbulent"]["estimated"],
                **{n: pair["estimated"] for n, pair in data["pi"].items()}}
        for name, r in runs.items():
            axes[1].plot(r.time, r.rotor_speed / p.omega_r_rated, color=colours.get(name), lw=1.0, label=name)
        axes[1].set_xlabel("time (s)")
        axes[1].set_ylabel("rotor speed (p.u.)")
        axes[1].set_title("on estimated measurements", fontsize=10)
        axes[1].legend(fontsize=8)
        fig.tight_layout()
    return fig


_SWEEP_STYLE = {"point": ("o-", "tab:blue", "point series"), "rotor-effective": ("s--", "tab:green", "rotor-effective wind")}


def plot_noise_sweep(rows: list[dict]):
    """Wind-estimate and torque errors over the factor on the sensor noise, one line per wind field
    (rows of :func:`wtmrc.report.measured_noise_sweep`); the runs that ended early marked."""
    import matplotlib.pyplot as plt


    fields = list(dict.fromkeys(r.get("wind_field", "point") for r in rows))
    with paper_style():
        fig, axes = plt.subplots(1, 2, figsize=(9.0, 3.4))
        for a, key, target, label in ((axes[0], "wind_rms", WIND_ESTIMATE_TARGET, "wind-estimate RMS error (m/s)"),
                                      (axes[1], "torque_rms_error_settled", TORQUE_TARGET,
                                       "torque RMS error, settled (p.u.)")):
            for field in fields:
                own = [r for r in rows if r.get("wind_field", "point") == field]
                f = np.array([max(r["factor"], 0.3) for r in own])  # 0 drawn at 0.3 on the log axis
                marker, color, name = _SWEEP_STYLE[field]
                a.plot(f, np.array([r[key] for r in own]), marker, ms=4, color=color, label=name)
            a.axhline(target, color="tab:red", ls=":", lw=0.9, label="target")
            lost = {}
            for r in rows:
                if r["diverged"]:
                    lost.setdefault(max(r["factor"], 0.3), []).append(r["diverged_at"])
            for x, times in lost.items():
                a.axvline(x, color="0.4", ls=":", lw=1.0)
                a.text(x, a.get_ylim()[1], " lost at " + ", ".join(f"{t:.2g}" for t in times) + " s", rotation=90,
                       va="top", fontsize=7, color="0.3")
            a.set_xscale("log")
            a.set_xlabel("factor on every sensor noise level (0 drawn at 0.3)")
            a.set_ylabel(label)
            a.legend(fontsize=7, loc="center left")
        fig.tight_layout()
    return fig


def plot_figures(data: dict, sweep: list[dict], campaign) -> dict:
    """The chapter's figures (file name -> matplotlib figure)."""

    figs = [plot_scenarios(data), plot_estimators(data), plot_pi(data),
            plot_intervals(campaign, ["rotor_speed_rms_error", "max_overspeed_relative", "pitch_travel_deg"]),
            plot_noise_sweep(sweep)]
    return dict(zip(FIGURES, figs))
