"""Figures of the chapter "Wind turbine specifications" (the paper's figures 2 and 3)."""

from __future__ import annotations

import numpy as np

from wtmrc.plant.ts import TSModel, approximation_error
from wtmrc.plant.turbine import (
    Aerodynamics,
    power_curve,
    report_steady_state,
    steady_state,
)
from wtmrc.report.plots._style import paper_style

__all__ = ["plot_operating_points", "plot_pitch_curve", "plot_ts_error"]


def plot_operating_points(aero: Aerodynamics, ts: TSModel):
    """Paper figure 2: operating points on the power curve (left) and on the c_Q surface (right).

    Parameters
    ----------
    aero : Aerodynamics
    ts : TSModel
        Its ``operating_points`` are marked.
    """
    import matplotlib.pyplot as plt

    p = aero.params
    curve = power_curve(aero)
    ops = ts.operating_points
    perf = aero.performance
    with paper_style():
        fig = plt.figure(figsize=(10.0, 4.2))
        ax = fig.add_subplot(1, 2, 1)
        ax.plot(curve.wind_speed, curve.electrical_power / 1e6, color="0.2", label="steady-state power curve")
        ax.plot([op.wind_speed for op in ops], [op.electrical_power / 1e6 for op in ops], "o",
                color="tab:red", label="linearisation points $c_{0,i}$")
        ax.axvline(p.v_rated, color="0.6", ls=":", lw=1)
        ax.set_xlabel("wind speed $v$ (m/s)")
        ax.set_ylabel("electrical power $P_{el}$ (MW)")
        ax.set_xlim(p.v_cut_in, p.v_cut_out)
        ax.legend(loc="lower right")

        ax2 = fig.add_subplot(1, 2, 2)
        tsr = np.linspace(2.0, 10.0, 161)
        beta = np.radians(np.linspace(-5.0, 30.0, 141))
        T, B = np.meshgrid(tsr, beta, indexing="ij")
        cq = perf.torque_coefficient(T, B)
        levels = np.arange(0.0, float(cq.max()) + 0.005, 0.005)
        filled = ax2.contourf(T, np.degrees(B), cq, levels=levels, cmap="viridis", extend="min")
        fig.colorbar(filled, ax=ax2, label="torque coefficient $c_Q$", ticks=np.arange(0.0, levels[-1], 0.02))
        ridge = [np.degrees(perf.ridge_pitch(x)) for x in tsr]
        ax2.plot(tsr, ridge, color="white", ls="--", lw=1.2, label="ridge: largest $c_Q$ for each TSR")
        ax2.plot([op.tsr for op in ops], [op.pitch_deg for op in ops], "o", color="tab:red", ms=5,
                 label="linearisation points")
        ax2.set_xlabel("TSR $\\lambda$")
        ax2.set_ylabel("pitch $\\beta$ (deg)")
        ax2.set_ylim(-5, 30)
        ax2.grid(False)
        ax2.legend(loc="upper right", fontsize=8, labelcolor="white")
        fig.tight_layout()
    return fig


def plot_pitch_curve(aero: Aerodynamics, ts: TSModel):
    """Paper figure 3: steady-state pitch against wind speed with the linearisation points.

    The NREL report's steady-state pitch (Jonkman et al. 2009, Table 7-2) is
    drawn for comparison.
    """
    import matplotlib.pyplot as plt

    p = aero.params
    speeds = np.linspace(12.0, p.v_cut_out, 131)
    pitch = [steady_state(aero, v).pitch_deg for v in speeds]
    ref = [r for r in report_steady_state()]
    with paper_style():
        fig, ax = plt.subplots(figsize=(6.4, 4.0))
        ax.plot(speeds, pitch, color="0.2", label="steady state from the $c_Q$ table")
        ax.plot([r["wind_speed"] for r in ref], [r["pitch_deg"] for r in ref], "x", color="tab:blue",
                label="NREL report (Jonkman et al. 2009)")
        ax.plot(ts.rules, [op.pitch_deg for op in ts.operating_points], "o", color="tab:red",
                mfc="none", label="linearisation points $c_{0,i}$")
        ax.set_xlabel("wind speed $v$ (m/s)")
        ax.set_ylabel("pitch $\\beta_r$ (deg)")
        ax.legend(loc="lower right")
        fig.tight_layout()
    return fig


def plot_ts_error(ts: TSModel, step: float = 0.05):
    """How far the TS model is from the nonlinear model between the rules.

    Top: aerodynamic-torque residual of the TS model at the nonlinear steady
    states, in % of rated torque. Bottom: relative error of the blended pitch
    sensitivity ``dT_r/dbeta``.
    """
    import matplotlib.pyplot as plt

    lo, hi = ts.memberships.range
    speeds = np.linspace(lo, hi, int(round((hi - lo) / step)) + 1)
    err = approximation_error(ts, speeds)
    with paper_style():
        fig, axes = plt.subplots(2, 1, sharex=True, figsize=(6.4, 4.6))
        axes[0].plot(speeds, 100 * err["torque_error_rel"], color="tab:red")
        axes[0].set_ylabel("torque residual\n(% of rated)")
        axes[1].plot(speeds, 100 * err["pitch_gain_error_rel"], color="tab:blue")
        axes[1].set_ylabel("error of $\\partial T_r/\\partial\\beta$ (%)")
        axes[1].set_xlabel("wind speed $v$ (m/s)")
        for ax in axes:
            for v in ts.rules:
                ax.axvline(v, color="0.8", lw=0.6, zorder=0)
        fig.tight_layout()
    return fig
