"""Tests of wtmrc.report.plots.measured and wtmrc.report.plots.iea15mw: the drawing of the beyond-the-paper chapters
(their computations: tests/test_studies.py)."""

from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402

from wtmrc.report.plots import iea15mw, measured  # noqa: E402


def test_figure_names_are_registered_in_their_groups():
    from wtmrc.report import figures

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


def test_plot_noise_sweep_draws_one_line_per_wind_field():
    rows = [{"wind_field": field, "factor": f, "diverged": f == 100.0, "diverged_at": 2.0 if f == 100.0 else None,
             "wind_rms": math.nan if f == 100.0 else 0.1 * (k + 1), "torque_rms_error_settled": 0.01}
            for k, field in enumerate(("point", "rotor-effective")) for f in (0.0, 1.0, 100.0)]
    fig = measured.plot_noise_sweep(rows)
    try:
        ax = fig.axes[0]
        labels = [line.get_label() for line in ax.get_lines()]
        assert "point series" in labels and "rotor-effective wind" in labels
        assert [t.get_text() for t in ax.texts] == [" lost at 2, 2 s"]
    finally:
        plt.close(fig)
