"""Figures of the chapter "The same controller on the IEA 15 MW" (``book/iea15mw.md``).

:func:`plot_figures` draws the chapter's figures from the designs and runs that
:func:`wtmrc.report.iea15mw_study` computed; nothing is computed here.
"""

from __future__ import annotations

from wtmrc.report.plots.comparison import plot_frt_pair, plot_paired_runs
from wtmrc.report.plots.design import plot_eigenvalues

__all__ = ["FIGURES", "plot_figures"]

#: File names of the chapter's figures.
FIGURES = ("iea15mw_eigenvalues.png", "iea15mw_turbulent.png", "iea15mw_gust.png", "iea15mw_frt.png")


def plot_figures(data: dict) -> dict:
    """The chapter's four figures (file name -> matplotlib figure) from ``data``, the result of
    :func:`wtmrc.report.iea15mw_study`."""

    d = data
    p = d["turbine"].params
    figs = [
        plot_eigenvalues(d["rotor"], d["torque"], d["combined"]),
        plot_paired_runs(d["turbulent"], p, title=f"{d['turbine'].title}: turbulence, 16 m/s mean"),
        plot_paired_runs(d["gust"], p, title=f"{d['turbine'].title}: extreme operating gust from 16 m/s"),
        plot_frt_pair(d["frt"], p, window=(1.0, 8.0)),
    ]
    return dict(zip(FIGURES, figs))
