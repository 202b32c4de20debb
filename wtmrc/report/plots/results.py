"""Figures of the chapters "Results" and "Discussion" (the paper's figures 6 to 9 and more).

Each ``plot_*`` function takes simulation results (:class:`wtmrc.sim.SimulationResult`)
and returns a matplotlib figure; nothing is simulated here (the chapters and
:mod:`wtmrc.report` run the scenarios).
Signals are shown in per unit of the rated values (rotor speed 12.1 rpm,
generator speed 1173.7 rpm, generator torque 43 093.55 N m, electrical power
5 MW), pitch in degrees, wind in m/s.
"""

from __future__ import annotations

import numpy as np

from wtmrc.plant.turbine import default_aerodynamics, nrel5mw
from wtmrc.report.plots._style import paper_style

__all__ = [
    "plot_turbulent",
    "plot_gust",
    "plot_frt",
    "plot_frt_limits",
    "plot_coordinates",
    "plot_simultaneous",
    "plot_speed_increase",
    "plot_windup",
]

#: Time window (s) of the zoomed fault-ride-through figures.
FRT_WINDOW = (1.0, 7.0)

#: Colours per wind speed (the paper colours its lines by wind speed).
SPEED_COLOURS = {12.0: "tab:blue", 14.0: "tab:orange", 16.0: "tab:green", 18.0: "tab:red"}


def _params(params):

    return nrel5mw() if params is None else params


def _colour(v, k):
    return SPEED_COLOURS.get(float(v), f"C{k}")


def _mark_divergence(ax, result):
    if result.diverged:
        ax.axvline(result.diverged_at, color="k", lw=0.8, ls=":")


def plot_turbulent(runs: dict, params=None):
    """Paper Fig. ``turb_testcase_3``: turbulence with torque-reference steps, one colour per mean speed.

    Panels from top: wind speed, generator torque (reference dashed, actual
    solid), rotor speed, pitch, electrical power.

    Parameters
    ----------
    runs : dict
        ``{mean wind speed: SimulationResult}`` (:func:`wtmrc.study.turbulent_family`).
    params : TurbineParameters, optional
    """
    import matplotlib.pyplot as plt

    p = _params(params)
    with paper_style():
        fig, axes = plt.subplots(5, 1, figsize=(7.5, 10.5), sharex=True)
        for k, (v, r) in enumerate(runs.items()):
            c = _colour(v, k)
            pu = r.per_unit(p)
            label = f"{v:g} m/s" + (" (diverged)" if r.diverged else "")
            axes[0].plot(r.time, r.wind_speed, color=c, lw=0.8, label=label)
            axes[1].plot(r.time, pu["generator_torque"], color=c, lw=1.0)
            axes[2].plot(r.time, pu["rotor_speed"], color=c, lw=1.0)
            axes[3].plot(r.time, r.pitch_deg, color=c, lw=1.0)
            axes[4].plot(r.time, pu["electrical_power"], color=c, lw=1.0)
            for ax in axes:
                _mark_divergence(ax, r)
        first = next(iter(runs.values()))
        pu = first.per_unit(p)
        axes[1].plot(first.time, pu["generator_torque_ref"], color="k", ls="--", lw=1.0, label="reference $w$")
        axes[2].plot(first.time, pu["rotor_speed_ref"], color="k", ls="--", lw=1.0)
        axes[0].set_ylabel("wind $v$ (m/s)")
        axes[1].set_ylabel("$T_g$ (p.u.)")
        axes[2].set_ylabel("$\\omega_r$ (p.u.)")
        axes[3].set_ylabel("pitch $\\beta$ (deg)")
        axes[4].set_ylabel("$P_{el}$ (p.u.)")
        axes[4].set_xlabel("time (s)")
        axes[0].legend(ncol=4, loc="upper center", fontsize=8)
        axes[1].legend(loc="upper right", fontsize=8)
        axes[4].set_xlim(first.time[0], first.time[-1])
        fig.align_ylabels(axes)
        fig.tight_layout()
    return fig


def plot_gust(runs: dict, params=None):
    """Paper Fig. ``gusts_paper``: wind (top left), pitch (top right), rotor speed (bottom left), torque (bottom right).

    Parameters
    ----------
    runs : dict
        ``{initial wind speed: SimulationResult}`` (:func:`wtmrc.study.gust_family`).
    """
    import matplotlib.pyplot as plt

    p = _params(params)
    with paper_style():
        fig, axes = plt.subplots(2, 2, figsize=(9.0, 6.0), sharex=True)
        for k, (v, r) in enumerate(runs.items()):
            c = _colour(v, k)
            pu = r.per_unit(p)
            label = f"$v_g$ = {v:g} m/s" + (" (diverged)" if r.diverged else "")
            axes[0, 0].plot(r.time, r.wind_speed, color=c, label=label)
            axes[0, 1].plot(r.time, r.pitch_deg, color=c)
            axes[1, 0].plot(r.time, pu["rotor_speed"], color=c)
            axes[1, 1].plot(r.time, pu["generator_torque"], color=c)
            for ax in axes.ravel():
                _mark_divergence(ax, r)
        axes[0, 0].set_ylabel("wind $v$ (m/s)")
        axes[0, 1].set_ylabel("pitch $\\beta$ (deg)")
        axes[1, 0].set_ylabel("rotor speed $\\omega_r$ (p.u.)")
        axes[1, 1].set_ylabel("generator torque $T_g$ (p.u.)")
        for ax in axes[1]:
            ax.set_xlabel("time (s)")
        axes[0, 0].legend(fontsize=8)
        fig.tight_layout()
    return fig


def plot_frt(result, params=None, *, window=None):
    """Paper Fig. ``FRT_150ms``: rotor and generator speed, torque input, torsion angle, pitch.

    Layout as the paper's centre and right columns: speeds (top left), torque
    (bottom left: reference ``w``, reference-model output ``y_r``, demand
    ``T_g,d`` and actual ``T_g``), drive-train torsion angle (top right),
    pitch (bottom right).

    Parameters
    ----------
    result : SimulationResult
        :func:`wtmrc.study.frt`.
    window : (float, float), optional
        Time axis limits in s; the whole run by default.
    """
    import matplotlib.pyplot as plt

    p = _params(params)
    r = result
    pu = r.per_unit(p)
    with paper_style():
        fig, axes = plt.subplots(2, 2, figsize=(9.5, 6.0), sharex=True)
        ax = axes[0, 0]
        ax.plot(r.time, pu["rotor_speed"], label="rotor $\\omega_r$")
        ax.plot(r.time, pu["generator_speed"], ls="--", label="generator $\\omega_g$")
        ax.set_ylabel("speed (p.u.)")
        ax.legend(fontsize=8)
        ax = axes[1, 0]
        ax.plot(r.time, pu["generator_torque_ref"], color="k", lw=0.9, ls=":", label="reference $w$")
        ax.plot(r.time, pu["generator_torque_ref_model"], color="0.5", lw=1.0, label="reference model $y_r$")
        ax.plot(r.time, pu["generator_torque_demand"], color="tab:purple", lw=1.0, label="demand $T_{g,d}$")
        ax.plot(r.time, pu["generator_torque"], color="tab:red", lw=1.4, label="actual $T_g$")
        ax.set_ylabel("generator torque (p.u.)")
        ax.legend(fontsize=8, loc="lower right")
        ax = axes[0, 1]
        ax.plot(r.time, 1e3 * r.torsion_angle, color="tab:brown")
        ax.set_ylabel("torsion angle $\\Delta\\theta$ (mrad)")
        ax = axes[1, 1]
        ax.plot(r.time, r.pitch_deg, color="tab:green")
        ax.set_ylabel("pitch $\\beta$ (deg)")
        for a in axes[1]:
            a.set_xlabel("time (s)")
        for a in axes.ravel():
            _mark_divergence(a, r)
        if window is not None:
            axes[1, 1].set_xlim(*window)
        else:
            axes[1, 1].set_xlim(r.time[0], r.time[-1])
        fig.tight_layout()
    return fig


_MODE_LABELS = {
    "lift-limits": "limits lifted in the fault (paper's emulation)",
    "keep-limits": "turbine limits kept (15 kN m/s, $T_{g,d} \\geq 0$)",
    "remove-torque": "torque removed by the grid",
}


def plot_frt_limits(runs: dict, params=None, *, window=None):
    """The grid-fault treatments compared: generator torque (solid), demand (dashed) and rotor speed.

    Parameters
    ----------
    runs : dict
        ``{mode: SimulationResult}`` of :func:`wtmrc.study.frt` with
        ``fault_mode=mode``.
    window : (float, float), optional
        Time axis limits in s.
    """
    import matplotlib.pyplot as plt

    p = _params(params)
    colours = {"lift-limits": "tab:red", "keep-limits": "tab:blue", "remove-torque": "tab:gray"}
    with paper_style():
        fig, axes = plt.subplots(1, 2, figsize=(10.0, 3.8), sharex=True)
        for k, (mode, r) in enumerate(runs.items()):
            c = colours.get(mode, f"C{k}")
            pu = r.per_unit(p)
            axes[0].plot(r.time, pu["generator_torque"], color=c, label=_MODE_LABELS.get(mode, mode))
            axes[0].plot(r.time, pu["generator_torque_demand"], color=c, lw=0.8, ls="--")
            axes[1].plot(r.time, pu["rotor_speed"], color=c)
        first = next(iter(runs.values()))
        pu = first.per_unit(p)
        axes[0].plot(first.time, pu["generator_torque_ref_model"], color="k", lw=0.8, ls=":",
                     label="reference model $y_r$ ($\\tau_{T_g}$ = 25 ms)")
        axes[0].set_ylabel("$T_g$ (solid), $T_{g,d}$ (dashed) (p.u.)")
        axes[1].set_ylabel("rotor speed $\\omega_r$ (p.u.)")
        axes[0].legend(fontsize=7, loc="lower right")
        for a in axes:
            a.set_xlabel("time (s)")
        if window is not None:
            axes[0].set_xlim(*window)
        fig.tight_layout()
    return fig


def plot_coordinates(runs: dict, params=None):
    """The control law in deviation and in absolute coordinates, same turbulent wind.

    Parameters
    ----------
    runs : dict
        ``{label: SimulationResult}`` (e.g. ``{"deviation": ..., "absolute": ...}``).
    """
    import matplotlib.pyplot as plt

    p = _params(params)
    with paper_style():
        fig, axes = plt.subplots(3, 1, figsize=(7.5, 6.5), sharex=True)
        for k, (label, r) in enumerate(runs.items()):
            pu = r.per_unit(p)
            axes[0].plot(r.time, pu["generator_torque"], color=f"C{k}", label=label)
            axes[1].plot(r.time, pu["rotor_speed"], color=f"C{k}")
            axes[2].plot(r.time, r.pitch_deg, color=f"C{k}")
        first = next(iter(runs.values()))
        axes[0].plot(first.time, first.per_unit(p)["generator_torque_ref"], color="k", ls="--", lw=0.9,
                     label="reference $w$")
        axes[0].set_ylabel("$T_g$ (p.u.)")
        axes[1].set_ylabel("$\\omega_r$ (p.u.)")
        axes[2].set_ylabel("pitch $\\beta$ (deg)")
        axes[2].set_xlabel("time (s)")
        axes[2].set_xlim(first.time[0], first.time[-1])
        axes[0].legend(fontsize=8, ncol=3, loc="upper right")
        fig.align_ylabels(axes)
        fig.tight_layout()
    return fig


def plot_simultaneous(result, params=None):
    """Paper Fig. ``simult_ref_change``: pitch (top), the two references and responses (middle), power (bottom)."""
    import matplotlib.pyplot as plt

    p = _params(params)
    r = result
    pu = r.per_unit(p)
    with paper_style():
        fig, axes = plt.subplots(4, 1, figsize=(7.0, 8.5), sharex=True)
        axes[0].plot(r.time, r.pitch_deg, color="tab:green")
        axes[0].set_ylabel("pitch $\\beta$ (deg)")
        for ax, key, name in ((axes[1], "rotor_speed", "$\\omega_r$"), (axes[2], "generator_torque", "$T_g$")):
            ax.plot(r.time, pu[key + "_ref"], color="k", lw=0.9, ls=":", label="reference $w$")
            ax.plot(r.time, pu[key + "_ref_model"], color="0.5", lw=1.0, label="reference model $y_r$")
            ax.plot(r.time, pu[key], color="tab:red", lw=1.3, label="response")
            ax.set_ylabel(f"{name} (p.u.)")
        axes[1].legend(fontsize=8, loc="lower right")
        axes[3].plot(r.time, pu["electrical_power"], color="tab:purple")
        axes[3].set_ylabel("$P_{el}$ (p.u.)")
        axes[3].set_xlabel("time (s)")
        axes[3].set_xlim(r.time[0], r.time[-1])
        for a in axes:
            _mark_divergence(a, r)
        fig.align_ylabels(axes)
        fig.tight_layout()
    return fig


def plot_speed_increase(result, aero=None):
    """Discussion: rotor-speed increase 0.5 -> 1 p.u. at constant torque, and its path over the c_Q surface.

    Panels: rotor speed (reference, reference model, response), pitch,
    aerodynamic torque against rated, and the trajectory ``(lambda(t),
    beta(t))`` on the map of ``c_Q`` with the ridge (largest ``c_Q`` for each
    TSR): to the right of the ridge less pitch means more torque, to its left
    less torque.
    """
    import matplotlib.pyplot as plt


    aero = default_aerodynamics(nrel5mw()) if aero is None else aero
    p = aero.params
    perf = aero.performance
    r = result
    pu = r.per_unit(p)
    with paper_style():
        fig, axes = plt.subplots(2, 2, figsize=(10.0, 7.0))
        ax = axes[0, 0]
        ax.plot(r.time, pu["rotor_speed_ref"], color="k", lw=0.9, ls=":", label="reference $w$")
        ax.plot(r.time, pu["rotor_speed_ref_model"], color="0.5", label="reference model $y_r$")
        ax.plot(r.time, pu["rotor_speed"], color="tab:red", label="response")
        ax.set_ylabel("rotor speed $\\omega_r$ (p.u.)")
        ax.legend(fontsize=8)
        ax = axes[0, 1]
        ax.plot(r.time, r.pitch_deg, color="tab:green", label="applied")
        ax.plot(r.time, r.pitch_command_deg, color="tab:green", lw=0.8, ls="--", label="command")
        ax.set_ylim(max(float(np.min(r.pitch_command_deg)), -60.0) - 2.0, float(np.max(r.pitch_deg)) + 3.0)
        ax.set_ylabel("pitch $\\beta$ (deg)")
        ax.legend(fontsize=8)
        ax = axes[1, 0]
        ax.plot(r.time, r.rotor_torque / p.rotor_torque_rated, color="tab:blue", label="aerodynamic $T_r$")
        ax.plot(r.time, pu["generator_torque"], color="tab:red", ls="--", label="generator $n_G T_g$")
        ax.set_ylabel("torque (p.u. of rated)")
        ax.set_xlabel("time (s)")
        ax.legend(fontsize=8)
        for a in (axes[0, 0], axes[0, 1], axes[1, 0]):
            _mark_divergence(a, r)
            a.set_xlim(r.time[0], r.time[-1])
        axes[0, 1].set_xlabel("time (s)")
        ax = axes[1, 1]
        lam_hi = max(8.0, float(np.nanmax(r.tip_speed_ratio)) + 0.5)
        tsr = np.linspace(perf.tsr_range[0], min(lam_hi, perf.tsr_range[1]), 121)
        beta = np.radians(np.linspace(0.0, 30.0, 121))
        T, B = np.meshgrid(tsr, beta, indexing="ij")
        cq = perf.torque_coefficient(T, B)
        levels = np.arange(0.0, float(cq.max()) + 0.005, 0.005)
        filled = ax.contourf(T, np.degrees(B), cq, levels=levels, cmap="viridis", extend="min")
        fig.colorbar(filled, ax=ax, label="$c_Q$")
        ridge = [np.degrees(perf.ridge_pitch(x)) for x in tsr]
        ax.plot(tsr, ridge, color="white", ls="--", lw=1.2, label="ridge")
        ax.plot(r.tip_speed_ratio, r.pitch_deg, color="tab:red", lw=1.6, label="trajectory")
        ax.plot(r.tip_speed_ratio[:1], r.pitch_deg[:1], "o", color="tab:red", ms=5)
        ax.set_xlabel("TSR $\\lambda$")
        ax.set_ylabel("pitch $\\beta$ (deg)")
        ax.set_ylim(0, 30)
        ax.grid(False)
        ax.legend(fontsize=8, loc="upper right", labelcolor="white")
        fig.tight_layout()
    return fig


def plot_windup(plain, with_aw, params=None):
    """The 12 m/s gust without and with the anti-windup option: pitch command and rotor speed."""
    import matplotlib.pyplot as plt

    p = _params(params)
    with paper_style():
        fig, axes = plt.subplots(1, 2, figsize=(9.5, 3.6), sharex=True)
        for r, label, c in ((plain, "no anti-windup (paper)", "tab:blue"),
                            (with_aw, "conditional integration", "tab:orange")):
            axes[0].plot(r.time, r.pitch_deg, color=c, label=label)
            axes[0].plot(r.time, r.pitch_command_deg, color=c, lw=0.8, ls="--")
            axes[1].plot(r.time, r.per_unit(p)["rotor_speed"], color=c)
        axes[0].set_ylabel("pitch (solid), command (dashed) (deg)")
        axes[1].set_ylabel("rotor speed $\\omega_r$ (p.u.)")
        axes[0].legend(fontsize=8)
        for a in axes:
            a.set_xlabel("time (s)")
        fig.tight_layout()
    return fig
