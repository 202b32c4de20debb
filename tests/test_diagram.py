"""Tests of wtmrc.report.plots.diagram: the MRC block diagram (the paper's Fig. 1)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402

from wtmrc.report.plots.diagram import plot_mrc_structure  # noqa: E402
from wtmrc.report.figures import mrc_diagram_model  # noqa: E402


def _texts(fig):
    return [t.get_text() for t in fig.axes[0].texts]


def _dashed(fig):
    return [p for p in fig.axes[0].patches if p.get_linestyle() not in ("-", "solid")]


def test_diagram_labels_come_from_the_augmented_model():
    aug = mrc_diagram_model()
    fig = plot_mrc_structure(aug)
    texts = " ".join(_texts(fig))
    plt.close(fig)
    assert rf"x \in \mathbb{{R}}^{{{aug.n_plant}}}" in texts and aug.n_plant == 4
    assert rf"x_I \in \mathbb{{R}}^{{{aug.n_outputs}}}" in texts
    assert rf"\sum_{{i=1}}^{{{aug.n_rules}}}" in texts and aug.n_rules == 14
    assert r"\epsilon = y_r - y" in texts


def test_feedforward_is_off_by_default_and_dashed_when_on():
    plain = plot_mrc_structure()
    with_ff = plot_mrc_structure(feedforward=True)
    try:
        assert not any("Gamma" in t for t in _texts(plain)) and not _dashed(plain)
        assert any("feedforward" in t and "Gamma(z)" in t for t in _texts(with_ff))
        assert len(_dashed(with_ff)) == 1
        assert r"\sum_{i=1}^{N_r}" in " ".join(_texts(plain))   # no model: symbolic rule count
    finally:
        plt.close(plain)
        plt.close(with_ff)
