"""Figures of the chapter "The fault ride through with an electrical model".

:func:`plot_electrical_frt` draws one case three ways (the paper's emulation, the converter model
without a chopper and with one, :func:`wtmrc.report.frt_electrical.frt_electrical_runs`); nothing is
simulated here.
"""

from __future__ import annotations

from wtmrc.plant.turbine import nrel5mw
from wtmrc.report.plots._style import paper_style

__all__ = ["RUN_STYLES", "ELECTRICAL_FRT_TITLES", "plot_electrical_frt"]

#: Titles of the chapter's two figures, by voltage profile (``wtmrc.report.frt_electrical.VOLTAGE_PROFILES``).
ELECTRICAL_FRT_TITLES = {"zero": "mrc-2dof at 16 m/s: the grid voltage to 0 p.u. for 150 ms",
                         "grid-code": "mrc-2dof at 16 m/s: the grid voltage to 0.2 p.u. for 150 ms, recovering to 0.9 p.u."}

#: Colour and line style of each run of :func:`plot_electrical_frt`.
RUN_STYLES = {"emulation": ("0.35", "--"), "no chopper": ("tab:red", "-"), "chopper": ("tab:blue", "-")}


def plot_electrical_frt(runs: dict, params=None, *, window=(1.5, 6.0), title: str | None = None):
    """Grid voltage, generator and shaft torque, rotor speed, pitch, DC link, chopper, grid power and current.

    Parameters
    ----------
    runs : dict
        ``{"emulation" | "no chopper" | "chopper": SimulationResult}``; the electrical quantities are drawn
        for the runs that have them.
    params : TurbineParameters, optional
    window : (float, float)
        Time axis limits, s.
    title : str, optional
    """
    import matplotlib.pyplot as plt

    p = nrel5mw() if params is None else params
    electrical = {k: r for k, r in runs.items() if "dc_link_voltage" in r.columns}
    with paper_style():
        fig, axes = plt.subplots(4, 2, figsize=(9.5, 9.0), sharex=True)
        panels = [
            (axes[0, 0], "grid voltage (p.u.)", lambda r: r.grid_voltage, electrical),
            (axes[0, 1], "generator torque (p.u.)", lambda r: r.generator_torque / p.T_g_rated, runs),
            (axes[1, 0], "shaft torque (p.u.)", lambda r: r.shaft_torque / (p.n_G * p.T_g_rated), runs),
            (axes[1, 1], "rotor speed (p.u.)", lambda r: r.rotor_speed / p.omega_r_rated, runs),
            (axes[2, 0], "pitch (deg)", lambda r: r.pitch_deg, runs),
            (axes[2, 1], "DC-link voltage (V)", lambda r: r.dc_link_voltage, electrical),
            (axes[3, 0], "chopper power (MW)", lambda r: r.chopper_power / 1e6, electrical),
            (axes[3, 1], "grid: active power -, reactive current : (p.u.)", None, electrical),
        ]
        for ax, label, signal, shown in panels:
            for name, r in shown.items():
                colour, ls = RUN_STYLES.get(name, ("k", "-"))
                if signal is None:
                    ax.plot(r.time, r.grid_active_power / p.P_el_rated, color=colour, lw=1.1)
                    ax.plot(r.time, r.grid_reactive_current, color=colour, lw=1.1, ls=":")
                else:
                    ax.plot(r.time, signal(r), color=colour, ls=ls, lw=1.1, label=name)
            ax.set_ylabel(label, fontsize=8)
        axes[0, 1].legend(fontsize=8, loc="lower right")
        for ax in axes[3]:
            ax.set_xlabel("time (s)")
            ax.set_xlim(*window)
        if title:
            fig.suptitle(title, fontsize=10)
        fig.tight_layout()
    return fig
