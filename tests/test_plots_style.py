"""Tests of wtmrc.report.plots._style: byte-stable PNGs and a style without global side effects."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib as mpl  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from wtmrc.report.plots import _style  # noqa: E402
from wtmrc.report.plots._style import DPI, PAPER_RC, paper_style, save_figure  # noqa: E402


def _draw():
    """A figure with lines, text, a legend, a log axis and an image: the usual ingredients."""
    with paper_style():
        fig, (ax1, ax2) = plt.subplots(2, 1)
        t = np.linspace(0.0, 10.0, 500)
        ax1.plot(t, np.sin(2.0 * np.pi * 0.3 * t), label="$\\omega_r$ / rad s$^{-1}$")
        ax1.plot(t, np.cos(t), "--", label="reference")
        ax1.set_xlabel("time / s")
        ax1.legend()
        ax1.set_title("Rotor speed")
        ax2.loglog(np.logspace(-2, 1, 50), np.logspace(-2, 1, 50) ** -1.66)
        ax2.imshow(np.arange(12.0).reshape(3, 4), extent=(0.1, 1, 0.1, 1), aspect="auto")
    return fig


def test_save_same_figure_twice_identical_bytes(tmp_path):
    fig = _draw()
    a = save_figure(fig, tmp_path / "a.png")
    b = save_figure(fig, tmp_path / "b.png")
    plt.close(fig)
    assert a.read_bytes() == b.read_bytes()


def test_figure_drawn_twice_from_scratch_identical_bytes(tmp_path):
    fig1 = _draw()
    a = save_figure(fig1, tmp_path / "a.png")
    plt.close(fig1)
    fig2 = _draw()
    b = save_figure(fig2, tmp_path / "b.png")
    plt.close(fig2)
    assert a.read_bytes() == b.read_bytes()


def test_png_has_no_software_metadata_and_fixed_dpi(tmp_path):
    from PIL import Image

    fig = _draw()
    path = save_figure(fig, tmp_path / "fig.png")
    plt.close(fig)
    assert b"matplotlib" not in path.read_bytes().lower()
    with Image.open(path) as img:
        assert "Software" not in img.info
        assert img.info["dpi"] == pytest.approx((DPI, DPI), abs=0.05)  # stored as pixels per metre


def test_save_figure_creates_parents_returns_path_and_keeps_figure_open(tmp_path):
    fig = _draw()
    target = tmp_path / "deep" / "er" / "fig.png"
    out = save_figure(fig, str(target))
    assert out == target
    assert target.is_file()
    assert plt.fignum_exists(fig.number)
    plt.close(fig)


def test_save_figure_rejects_non_png(tmp_path):
    fig = _draw()
    with pytest.raises(ValueError, match=r"path must end in '\.png'.*fig\.pdf"):
        save_figure(fig, tmp_path / "fig.pdf")
    plt.close(fig)
    assert not (tmp_path / "fig.pdf").exists()


def test_paper_style_does_not_leak_into_global_rcparams():
    before = dict(mpl.rcParams)
    with paper_style():
        for key, value in PAPER_RC.items():
            got = mpl.rcParams[key]
            if isinstance(value, tuple):
                assert tuple(got) == value
            else:
                assert got == value
    assert dict(mpl.rcParams) == before


def test_importing_style_module_leaves_rcparams_alone():
    import importlib

    before = dict(mpl.rcParams)
    importlib.reload(_style)
    assert dict(mpl.rcParams) == before
