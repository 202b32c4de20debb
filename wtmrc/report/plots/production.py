"""Figure of the production study: the binned power curves against the static curve."""

from __future__ import annotations

from wtmrc.plant.turbine import PowerCurve
from wtmrc.report.plots._style import paper_style

__all__ = ["plot_power_curves"]


def plot_power_curves(static: PowerCurve, curves: dict, *, window: float | None = None):
    """Electrical power against wind speed: the static curve and each controller's binned curve.

    Parameters
    ----------
    static : PowerCurve
        :func:`wtmrc.plant.operating_strategy.strategy_curve` (the steady states).
    curves : dict
        ``{label: BinnedPowerCurve}`` (:func:`wtmrc.study.binned_power_curve`, or
        :meth:`wtmrc.report.production.ProductionStudy.power_curve`): points at each bin's mean wind
        speed and mean power.
    window : float, optional
        The averaging window, s, named in the axis label.
    """
    import matplotlib.pyplot as plt

    markers = ("o", "s", "^", "D", "v")
    with paper_style():
        fig, ax = plt.subplots(figsize=(7.0, 4.2))
        ax.plot(static.wind_speed, static.electrical_power * 1e-6, color="0.15", lw=1.2, label="static curve")
        for k, (label, curve) in enumerate(curves.items()):
            ax.plot(curve.wind_speed, curve.electrical_power * 1e-6, markers[k % len(markers)], ms=4, mfc="none",
                    label=f"{label} (bins of {curve.bin_width:g} m/s)")
        what = "wind speed" if window is None else f"{window:g} s mean wind speed"
        ax.set_xlabel(f"{what} (m/s)")
        ax.set_ylabel("electrical power (MW)")
        lo = min([float(static.wind_speed[0])] + [float(c.wind_speed.min()) for c in curves.values()])
        hi = max([float(static.wind_speed[-1])] + [float(c.wind_speed.max()) for c in curves.values()])
        ax.set_xlim(lo - 0.25, hi + 0.25)
        ax.legend(loc="lower right")
        fig.tight_layout()
    return fig
