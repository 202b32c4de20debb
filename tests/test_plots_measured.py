"""Tests of wtmrc.plots.measured and wtmrc.plots.iea15mw: the drawing of the beyond-the-paper chapters
(their computations: tests/test_studies.py)."""

from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402

from wtmrc.plots import iea15mw, measured  # noqa: E402


def test_figure_names_are_registered_in_their_groups():
    from wtmrc import figures

    assert set(measured.FIGURES) == set(figures.files("measured"))
    assert all(figures.spec(name).chapter == "measured" for name in measured.FIGURES)
    assert set(iea15mw.FIGURES) == set(figures.files("iea15mw"))
    assert all(figures.spec(name).chapter == "iea15mw" for name in iea15mw.FIGURES)


def test_plot_noise_sweep_marks_the_runs_that_ended_early():
    rows = [{"factor": 0.0, "diverged": False, "diverged_at": None, "wind_rms": 0.2, "torque_rms_error_settled": 0.01},
            {"factor": 10.0, "diverged": False, "diverged_at": None, "wind_rms": 0.5, "torque_rms_error_settled": 0.02},
            {"factor": 100.0, "diverged": True, "diverged_at": 3.5, "wind_rms": math.nan,
             "torque_rms_error_settled": math.nan}]
    fig = measured.plot_noise_sweep(rows)
    try:
        for ax in fig.axes:
            assert [t.get_text() for t in ax.texts] == [" lost at 3.5 s"]
            assert ax.get_xscale() == "log"
    finally:
        plt.close(fig)
