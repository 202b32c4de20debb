"""Figures of the chapters "Constraint LMI optimisation" and "Controller design specifications".

* :func:`plot_d_region`: the D-region of the paper's figure, shaded where the
  Chilali-Gahinet characteristic function ``L + z M + conj(z) M^T`` of the
  *same* :class:`~wtmrc.design.DRegion` object the solver uses is negative
  definite, with its boundary lines.
* :func:`plot_eigenvalues`: the results section's eigenvalue figure: closed-loop
  eigenvalues of every active pair for the rotor-speed design, the torque
  design and the combined ``K_MT``, the constraint lines in black.
"""

from __future__ import annotations

import math

import numpy as np

from wtmrc.design.region import DRegion
from wtmrc.report.plots._style import paper_style

__all__ = ["draw_region_lines", "plot_d_region", "plot_eigenvalues"]


def draw_region_lines(ax, region, *, re_min: float, im_max: float, color="black", lw=1.0, label=True):
    """Draw the boundary of ``region`` (strip lines and cone rays) on ``ax``."""
    t = math.tan(region.theta)
    x = np.array([re_min, 0.0])
    # cone rays |Im| = tan(theta) |Re|, clipped to the axes
    ax.plot(x, -t * x, color=color, lw=lw, ls="-", label="constraints" if label else None)
    ax.plot(x, t * x, color=color, lw=lw, ls="-")
    for alpha in (region.alpha_min, region.alpha_max):
        if math.isfinite(alpha):
            ax.axvline(-alpha, color=color, lw=lw, ls="--")


def plot_d_region(regions, *, titles=None, re_range=None, im_range=None, n: int = 401):
    """Shade each D-region from its LMI matrices and draw its boundary.

    Parameters
    ----------
    regions : DRegion or sequence of DRegion
        The regions exactly as passed to :func:`wtmrc.design.synthesize`; one panel each.
    titles : sequence of str, optional
    re_range, im_range : (float, float), optional
        Axes limits (1/s); by default ``1.6 alpha_max`` to the left and the
        cone's height at ``alpha_max`` up and down.
    n : int
        Grid points per axis of the shading.
    """
    import matplotlib.pyplot as plt


    if isinstance(regions, DRegion):
        regions = [regions]
    titles = list(titles) if titles is not None else [None] * len(regions)
    with paper_style():
        fig, axes = plt.subplots(1, len(regions), figsize=(5.0 * len(regions), 4.2), squeeze=False)
        for ax, region, title in zip(axes[0], regions, titles):
            a_max = region.alpha_max if math.isfinite(region.alpha_max) else 2 * max(region.alpha_min, 0.5)
            rr = re_range if re_range is not None else (-1.6 * a_max, 0.3 * a_max)
            h = min(math.tan(region.theta) * a_max, 1e3)
            ir = im_range if im_range is not None else (-1.25 * h, 1.25 * h)
            re = np.linspace(*rr, n)
            im = np.linspace(*ir, n)
            R, I = np.meshgrid(re, im)
            char = region.characteristic(R + 1j * I)
            worst = np.max(np.stack(list(char.values())), axis=0)     # < 0 inside every family
            ax.contourf(R, I, (worst < 0).astype(float), levels=[0.5, 1.5], colors=["tab:orange"], alpha=0.35)
            ax.contour(R, I, worst, levels=[0.0], colors=["tab:orange"], linewidths=2.0)
            draw_region_lines(ax, region, re_min=rr[0], im_max=ir[1], lw=0.8)
            ax.axhline(0, color="0.3", lw=0.6)
            ax.axvline(0, color="0.3", lw=0.6)
            ax.annotate(rf"$-\alpha_{{min}} = {-region.alpha_min:g}$", xy=(-region.alpha_min, 0.9 * ir[1]),
                        xytext=(4, 0), textcoords="offset points", fontsize=9)
            if math.isfinite(region.alpha_max):
                ax.annotate(rf"$-\alpha_{{max}} = {-region.alpha_max:g}$", xy=(-region.alpha_max, 0.9 * ir[1]),
                            xytext=(4, 0), textcoords="offset points", fontsize=9)
            ax.annotate(rf"cone $\theta = {region.theta:g}$ rad: $|{{\rm Im}}\,\lambda| \leq "
                        rf"{math.tan(region.theta):.1f}\,|{{\rm Re}}\,\lambda|$",
                        xy=(rr[0], 0.55 * ir[0]), xytext=(4, 0), textcoords="offset points", fontsize=8)
            ax.set_xlim(*rr)
            ax.set_ylim(*ir)
            ax.set_xlabel(r"Re $\lambda$ (1/s)")
            ax.set_ylabel(r"Im $\lambda$ (1/s)")
            ax.set_title(title or f"damping $\\geq \\cos\\theta = {region.min_damping:.4f}$")
        fig.tight_layout()
    return fig


def _scatter_design(ax, eigs, ref_poles, region, *, color, label, re_min, im_max):
    vals = np.concatenate([ev for (_, _, ev) in eigs])
    ax.plot(vals.real, vals.imag, "x", color=color, ms=4, mew=0.9, label=label, ls="none")
    ax.plot(np.real(ref_poles), np.imag(ref_poles), "o", mfc="none", color=color, ms=7, mew=1.0,
            ls="none", label="reference poles")
    draw_region_lines(ax, region, re_min=re_min, im_max=im_max)
    ax.axhline(0, color="0.5", lw=0.5)
    ax.axvline(0, color="0.5", lw=0.5)


def plot_eigenvalues(rotor, torque, combined):
    """The results section's eigenvalue figure.

    Columns: rotor-speed design ``lambda_omega_r``, torque design
    ``lambda_T_g``, combined ``lambda_MT``. Top row: all eigenvalues of every
    active pair ``(i, j)`` (crosses: plant plus integrator; circles: reference
    poles, which no gain moves); bottom row: zoom on the slow eigenvalues.
    Constraint lines of the region each is checked against in black (dashed:
    ``alpha_min``, ``alpha_max``; solid: the cone).
    """
    import matplotlib.pyplot as plt

    cases = [
        (rotor.eigenvalues(), rotor.aug.reference.poles, rotor.spec.region, "tab:blue",
         r"rotor-speed design $\lambda_{i,\omega_r}$"),
        (torque.eigenvalues(), torque.aug.reference.poles, torque.spec.region, "tab:red",
         r"torque design $\lambda_{i,T_g}$"),
        (combined.eigenvalues(), combined.aug.reference.poles, combined.region, "tab:green",
         r"combined $\lambda_{i,MT}$"),
    ]
    with paper_style():
        fig, axes = plt.subplots(2, 3, figsize=(11.0, 6.6))
        for col, (eigs, ref, region, color, title) in enumerate(cases):
            vals = np.concatenate([ev for (_, _, ev) in eigs] + [np.asarray(ref, dtype=complex)])
            re_min = 1.15 * min(vals.real.min(), -region.alpha_max if math.isfinite(region.alpha_max) else 0)
            im_max = 1.1 * max(np.abs(vals.imag).max(), 1.0)
            top, bottom = axes[0, col], axes[1, col]
            _scatter_design(top, eigs, ref, region, color=color, label="closed loop, all pairs (i, j)",
                            re_min=re_min, im_max=im_max)
            top.set_xlim(re_min, 0.1 * abs(re_min))
            top.set_ylim(-im_max, im_max)
            top.set_title(title)
            zoom_re = 1.15 * min(-region.alpha_max if math.isfinite(region.alpha_max) else -1.0, -1.0)
            _scatter_design(bottom, eigs, ref, region, color=color, label=None, re_min=zoom_re - 2, im_max=2)
            bottom.set_xlim(zoom_re, 0.1)
            bottom.set_ylim(-1.5, 1.5)
            bottom.set_xlabel(r"Re $\lambda$ (1/s)")
            if col == 0:
                top.set_ylabel(r"Im $\lambda$ (1/s)")
                bottom.set_ylabel(r"Im $\lambda$ (1/s), zoom")
            top.legend(loc="lower left", fontsize=7, frameon=True)
        fig.tight_layout()
    return fig
