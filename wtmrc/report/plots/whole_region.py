"""Figures of the chapter "The TS model from cut-in to cut-out"."""

from __future__ import annotations

import numpy as np

from wtmrc.plant.turbine import RPM, PowerCurve
from wtmrc.report.plots._style import paper_style
from wtmrc.report.plots.design import draw_region_lines

__all__ = ["plot_cp_surface", "plot_envelope_synthesis", "plot_frozen_poles", "plot_operating_strategy", "plot_ramp",
           "plot_region_ts_error"]

_REGION_COLOURS = {1.5: "0.93", 2.0: "0.86", 2.5: "0.93", 3.0: "white"}


def plot_operating_strategy(curve: PowerCurve, rules=None):
    """Rotor speed, pitch, generator torque and electrical power against wind speed.

    Parameters
    ----------
    curve : PowerCurve
        :func:`wtmrc.plant.operating_strategy.strategy_curve` (its ``region`` shades the regions).
    rules : sequence of OperatingPoint, optional
        Linearisation points to mark (e.g. a TS model's ``operating_points``).
    """
    import matplotlib.pyplot as plt

    panels = (("rotor_speed", 1 / RPM, "rotor speed (rpm)"), ("pitch", 180 / np.pi, "pitch (deg)"),
              ("generator_torque", 1e-3, "generator torque (kN m)"), ("electrical_power", 1e-6, "power (MW)"))
    with paper_style():
        fig, axes = plt.subplots(2, 2, sharex=True, figsize=(9.0, 5.6))
        for ax, (name, scale, label) in zip(axes.ravel(), panels):
            for region in np.unique(curve.region):
                inside = curve.wind_speed[curve.region == region]
                ax.axvspan(inside[0], inside[-1], color=_REGION_COLOURS.get(float(region), "white"), lw=0, zorder=0)
            ax.plot(curve.wind_speed, getattr(curve, name) * scale, color="0.15")
            if rules is not None:
                ax.plot([op.wind_speed for op in rules], [getattr(op, name) * scale for op in rules], "o",
                        color="tab:red", ms=3.5, label="linearisation points")
            ax.set_ylabel(label)
        for region in np.unique(curve.region):
            inside = curve.wind_speed[curve.region == region]
            axes[0, 0].text(0.5 * (inside[0] + inside[-1]), 1.01, f"{float(region):g}", ha="center", va="bottom",
                            transform=axes[0, 0].get_xaxis_transform(), fontsize=8)
        if rules is not None:
            axes[0, 1].legend(loc="upper left")
        for ax in axes[1]:
            ax.set_xlabel("wind speed $v$ (m/s)")
        fig.tight_layout()
    return fig


def plot_region_ts_error(rows: list[dict]):
    """The TS model's error over the region against the number of rules, one line per premise.

    Parameters
    ----------
    rows : list of dict
        :func:`wtmrc.plant.region_ts.region_error_sweep` (rows of one spacing).

    Left: the torque residual along the trajectory and the pitch-sensitivity error; right: the
    torque error next to the trajectory, with what the exact local linearisation leaves (dashed).
    """
    import matplotlib.pyplot as plt

    premises = list(dict.fromkeys(r["premise"] for r in rows))
    colours = dict(zip(premises, ("tab:red", "tab:blue", "tab:green")))
    with paper_style():
        fig, (left, right) = plt.subplots(1, 2, figsize=(9.0, 3.8), sharex=True)
        for premise in premises:
            mine = [r for r in rows if r["premise"] == premise]
            n = [r["n_rules"] for r in mine]
            c = colours[premise]
            left.plot(n, [r["torque_error_pct"] for r in mine], "o-", color=c, label=f"{premise}: torque residual")
            left.plot(n, [r["pitch_gain_error_pct"] for r in mine], "s:", color=c, ms=4,
                      label=f"{premise}: $\\partial T_r/\\partial\\beta$")
            right.plot(n, [r["perturbed_pct"] for r in mine], "o-", color=c, label=premise)
        floor = [r for r in rows if r["premise"] == premises[0]]
        right.plot([r["n_rules"] for r in floor], [r["floor_pct"] for r in floor], "--", color="0.4",
                   label="exact local linearisation")
        left.set_ylabel("largest error along the trajectory (%)")
        right.set_ylabel("largest torque error next to it (% of rated)")
        for ax in (left, right):
            ax.set_yscale("log")
            ax.set_xlabel("number of rules")
            ax.legend(fontsize=7)
        fig.tight_layout()
    return fig


def plot_envelope_synthesis(wind_speeds, pitch_authority, rated_wind_speed: float, partial_load):
    """Why the region needs two families, and the partial-load family's closed loop.

    Parameters
    ----------
    wind_speeds, pitch_authority : array_like
        The whole-region TS model's rules and :func:`wtmrc.design.envelope.input_authority` of the
        pitch on the rotor speed there ((rad/s^2)/rad).
    rated_wind_speed : float
        Where full load begins (m/s), drawn as a line.
    partial_load : wtmrc.design.Design
        :func:`wtmrc.design.envelope.partial_load_design`.

    Left: the pitch's authority on the rotor's acceleration against wind speed, on a symmetric
    log scale (its sign changes below rated). Right: the closed-loop eigenvalues of every active
    pair of the partial-load family with its D-region's lines.
    """
    import matplotlib.pyplot as plt

    v = np.asarray(wind_speeds, dtype=float)
    b = np.asarray(pitch_authority, dtype=float)
    with paper_style():
        fig, (left, right) = plt.subplots(1, 2, figsize=(9.0, 3.8))
        left.axvspan(v[0], rated_wind_speed, color="0.9", lw=0, zorder=0)
        left.plot(v, b, "o-", color="0.15", ms=3.5)
        left.axhline(0.0, color="0.4", lw=0.6)
        left.axvline(rated_wind_speed, color="tab:red", lw=0.8, ls="--", label="rated wind speed")
        left.set_yscale("symlog", linthresh=1e-2)
        left.set_xlabel("wind speed $v$ (m/s)")
        left.set_ylabel(r"$\partial\dot\omega_r/\partial\beta$ (rad/s$^2$ per rad)")
        left.text(0.25, 0.92, "partial load", transform=left.transAxes, ha="center", fontsize=8)
        left.legend(loc="lower left", fontsize=7)
        eigs = np.concatenate([ev for (_, _, ev) in partial_load.eigenvalues()])
        region = partial_load.spec.region
        re_min = 1.15 * min(eigs.real.min(), -region.alpha_max)
        im_max = 1.1 * max(np.abs(eigs.imag).max(), 1.0)
        right.plot(eigs.real, eigs.imag, "x", color="tab:blue", ms=4, mew=0.9, ls="none",
                   label="closed loop, all pairs (i, j)")
        ref = np.asarray(partial_load.aug.reference.poles, dtype=complex)
        right.plot(ref.real, ref.imag, "o", mfc="none", color="tab:blue", ms=7, ls="none", label="reference pole")
        draw_region_lines(right, region, re_min=re_min, im_max=im_max)
        right.axhline(0, color="0.5", lw=0.5)
        right.axvline(0, color="0.5", lw=0.5)
        right.set_xlim(re_min, 0.1 * abs(re_min))
        right.set_ylim(-im_max, im_max)
        right.set_xlabel(r"Re $\lambda$ (1/s)")
        right.set_ylabel(r"Im $\lambda$ (1/s)")
        right.set_title("partial-load family", fontsize=9)
        right.legend(loc="upper left", fontsize=7)
        fig.tight_layout()
    return fig


def plot_ramp(runs: dict, params):
    """The wind ramp of each controller: wind, rotor speed, pitch and generator torque against time.

    Parameters
    ----------
    runs : dict
        ``{controller name: SimulationResult}`` of :func:`wtmrc.study.ramp`.
    params : TurbineParameters
        For rated speed and torque (dashed lines) and the per-unit torque.
    """
    import matplotlib.pyplot as plt

    colours = ("tab:green", "tab:blue", "tab:orange")
    with paper_style():
        fig, axes = plt.subplots(4, 1, sharex=True, figsize=(8.0, 7.6))
        first = next(iter(runs.values()))
        axes[0].plot(first.time, first.wind_speed, color="0.2")
        axes[0].set_ylabel("wind (m/s)")
        for k, (name, r) in enumerate(runs.items()):
            c = colours[k % len(colours)]
            axes[1].plot(r.time, r.rotor_speed / RPM, color=c, lw=1.0, label=name)
            axes[2].plot(r.time, r.pitch_deg, color=c, lw=1.0)
            axes[3].plot(r.time, r.generator_torque / params.T_g_rated, color=c, lw=1.0)
        axes[1].axhline(params.omega_r_rated / RPM, color="0.4", lw=0.7, ls="--")
        axes[3].axhline(1.0, color="0.4", lw=0.7, ls="--")
        axes[1].set_ylabel("rotor speed (rpm)")
        axes[2].set_ylabel("pitch (deg)")
        axes[3].set_ylabel("torque (p.u.)")
        axes[3].set_xlabel("time (s)")
        axes[1].legend(loc="lower center", fontsize=8)
        fig.tight_layout()
    return fig


def plot_cp_surface(performance, curve: PowerCurve, rules=None):
    """The power coefficient over tip-speed ratio and pitch, with the operating trajectory and the rules.

    Parameters
    ----------
    performance : RotorPerformance
        The rotor-performance table (:attr:`wtmrc.plant.Aerodynamics.performance`): its grid and ``c_P``.
    curve : PowerCurve
        :func:`wtmrc.plant.operating_strategy.strategy_curve`: the trajectory ``(tsr, pitch)`` over wind speed,
        coloured by region.
    rules : sequence of OperatingPoint, optional
        Linearisation points to mark (a TS model's ``operating_points``).
    """
    import matplotlib.pyplot as plt

    tsr, pitch = np.asarray(performance.tsr), np.degrees(np.asarray(performance.pitch))
    cp = np.clip(np.asarray(performance.cp), 0.0, None)
    colours = {1.5: "tab:purple", 2.0: "tab:green", 2.5: "tab:orange", 3.0: "tab:blue"}
    with paper_style():
        fig, ax = plt.subplots(figsize=(7.6, 4.8))
        filled = ax.contourf(tsr, pitch, cp.T, levels=np.arange(0.0, float(cp.max()) + 0.03, 0.03), cmap="Greys")
        ax.contour(tsr, pitch, cp.T, levels=[0.1, 0.2, 0.3, 0.4, 0.45], colors="0.35", linewidths=0.6)
        fig.colorbar(filled, ax=ax, label="$c_P$")
        for region in np.unique(curve.region):
            inside = curve.region == region
            x, y = curve.tsr[inside], np.degrees(curve.pitch[inside])
            style = {"ls": "none", "marker": "D", "ms": 9} if np.ptp(x) < 1e-3 and np.ptp(y) < 1e-3 else {"lw": 2.2}
            ax.plot(x, y, color=colours.get(float(region), "tab:red"), label=f"region {float(region):g}", **style)
        if rules is not None:
            ax.plot([op.tsr for op in rules], [np.degrees(op.pitch) for op in rules], "o", color="tab:red", ms=4,
                    mfc="white", label="linearisation points")
        ax.set_xlabel(r"tip-speed ratio $\lambda$")
        ax.set_ylabel(r"pitch $\beta$ (deg)")
        ax.set_xlim(tsr[0], tsr[-1])
        ax.set_ylim(pitch[0], min(pitch[-1], 1.1 * float(np.degrees(curve.pitch.max())) + 2.0))
        ax.legend(loc="upper right", fontsize=8)
        fig.tight_layout()
    return fig


def plot_frozen_poles(frozen: dict, rules, rated_wind_speed: float, decay_bounds: dict):
    """The whole-region law's frozen closed loops along the operating trajectory.

    Parameters
    ----------
    frozen : dict
        :func:`wtmrc.study.pole_analysis.frozen_trajectory_poles` (``wind_speed``, ``slowest``,
        ``torque_integrator``).
    rules : array_like
        The law's rules (m/s), marked on the wind-speed axis.
    rated_wind_speed : float
        Where full load begins (m/s), drawn as a line.
    decay_bounds : dict
        ``{label: alpha_min}``: the families' certified decay rates (1/s), drawn as lines.

    The decay rate ``-Re lambda`` of the slowest mode without the torque integrator, and of the
    torque integrator's own mode, against wind speed (log scale: the integrator's rate falls to 0
    below rated, where it stands still).
    """
    import matplotlib.pyplot as plt

    v = np.asarray(frozen["wind_speed"], dtype=float)
    with paper_style():
        fig, ax = plt.subplots(figsize=(7.0, 3.6))
        ax.axvspan(v[0], rated_wind_speed, color="0.93", lw=0, zorder=0)
        ax.plot(v, -np.asarray(frozen["slowest"]), color="tab:blue", lw=1.4,
                label="slowest mode without the torque integrator")
        rate = -np.asarray(frozen["torque_integrator"])
        shown = rate > 0.0
        ax.plot(v[shown], rate[shown], color="tab:orange", lw=1.4, label="torque integrator's mode")
        for (label, alpha), ls in zip(decay_bounds.items(), ("--", ":")):
            ax.axhline(alpha, color="0.35", lw=0.8, ls=ls, label=label)
        ax.axvline(rated_wind_speed, color="tab:red", lw=0.8, ls="--", label="rated wind speed")
        r = np.asarray(rules, dtype=float)
        ax.plot(r, np.full(r.shape, 1.3e-3), "|", color="0.2", ms=8, mew=1.0, label="rules")
        ax.set_yscale("log")
        ax.set_ylim(1e-3, 2.0)
        ax.set_xlim(v[0], v[-1])
        ax.set_xlabel("wind speed $v$ (m/s)")
        ax.set_ylabel(r"decay rate $-$Re $\lambda$ (1/s)")
        ax.text(0.22, 0.93, "partial load: the torque integrator stands still", transform=ax.transAxes,
                ha="center", fontsize=7)
        ax.legend(loc="center right", fontsize=7, ncol=2)
        fig.tight_layout()
    return fig
