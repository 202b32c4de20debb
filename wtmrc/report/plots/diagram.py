"""The paper's Fig. 1: the block diagram of the MRC PDC control structure.

:func:`plot_mrc_structure` draws, with matplotlib, the loop that
:func:`wtmrc.design.augment` and the PDC law implement: the plant, the reference
model driven by the reference signal ``w``, the sum for the tracking error
``epsilon = y_r - y``, its integrator ``x_I``, the stacked state
``x_bar = [x, x_r, x_I]`` and the PDC gain block with premise ``z``. Given an
:class:`~wtmrc.design.AugmentedTS`, the signal labels carry its dimensions and the
gain block its number of rules. An optional dashed feed-forward block
``Gamma(z)`` from the reference model (``x_r`` and ``w``) to ``u`` shows a
two-degree-of-freedom law; it is off by default (the paper has none).
"""

from __future__ import annotations

from wtmrc.report.plots._style import paper_style

__all__ = ["plot_mrc_structure"]


def _dim(label: str, n: int | None) -> str:
    return label if n is None else rf"{label} \in \mathbb{{R}}^{{{n}}}"


def plot_mrc_structure(aug=None, *, feedforward: bool = False):
    """Draw the MRC PDC control structure (the paper's Fig. 1).

    Parameters
    ----------
    aug : wtmrc.design.AugmentedTS, optional
        If given, the labels show its dimensions (plant states ``n``, reference
        states ``l``, integrators ``q``, inputs, reference signals) and the
        gain block its number of rules ``N_r``.
    feedforward : bool, optional
        Also draw a dashed feed-forward block ``Gamma(z)`` from ``x_r`` and
        ``w`` to ``u`` (a two-degree-of-freedom law). Default ``False``.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle, FancyBboxPatch

    n = l = q = m = p = None
    rules = r"N_r"
    if aug is not None:
        n, l, q, m, p = aug.n_plant, aug.n_reference, aug.n_outputs, aug.n_inputs, aug.n_disturbances
        rules = str(aug.n_rules)

    with paper_style():
        fig, ax = plt.subplots(figsize=(7.2, 4.6))
    ax.set_xlim(0, 12)
    ax.set_ylim(-1.7, 6.4)
    ax.set_aspect("equal")
    ax.axis("off")
    arrow = dict(arrowstyle="-|>", color="black", lw=1.2, shrinkA=0, shrinkB=0, mutation_scale=11)
    line = dict(color="black", lw=1.2)

    def block(x, y, w, h, text, dashed=False, size=10):
        ax.add_patch(FancyBboxPatch((x - w / 2, y - h / 2), w, h, boxstyle="square,pad=0", fill=False,
                                    lw=1.6, ls="--" if dashed else "-", ec="black"))
        ax.text(x, y, text, ha="center", va="center", fontsize=size)

    def go(points, label=None, at=None, offset=(0.0, 0.15), ha="center", head=True):
        xs, ys = zip(*points)
        if len(points) > 2:
            ax.plot(xs[:-1], ys[:-1], **line)
        ax.annotate("", xy=points[-1], xytext=points[-2], arrowprops=arrow if head else dict(arrow, arrowstyle="-"))
        if label:
            lx, ly = at if at is not None else points[-2]
            ax.text(lx + offset[0], ly + offset[1], f"${label}$", ha=ha, va="bottom", fontsize=10)

    # blocks: reference model, plant, PDC gains, sum, integrator
    block(4.5, 5.0, 3.6, 1.1, "$\\dot{x}_r = A_r x_r + E_r w$\n$y_r = C_r x_r + F_r w$")
    block(4.5, 3.0, 3.6, 1.1, "$\\dot{x} = f(x, u)$\n$y = h(x)$")
    block(5.4, 0.0, 5.4, 1.0, rf"$-\sum_{{i=1}}^{{{rules}}} h_i(z)\,[K_{{x,i}},\ K_{{x_r,i}},\ -K_{{I,i}}]$")
    ax.add_patch(Circle((9.4, 3.25), 0.2, fill=False, lw=1.6))
    block(9.4, 2.0, 0.7, 0.7, r"$\int$", size=13)

    # w into the reference model, u into the plant
    go([(0.4, 5.0), (2.7, 5.0)], _dim("w", p), at=(0.6, 5.0), ha="left")
    u_x = 1.4
    ax.plot([2.7, u_x, u_x], [0.0, 0.0, 3.0], **line)
    go([(u_x, 3.0), (2.7, 3.0)], _dim("u", m), at=(1.45, 2.55), offset=(0.0, 0.0), ha="left")

    # y to the sum (minus), y_r to the sum (plus), epsilon to the integrator
    go([(6.3, 3.25), (9.2, 3.25)], _dim("y", q), at=(6.5, 3.25), ha="left")
    ax.text(8.95, 3.0, r"$-$", fontsize=11, ha="center", va="top")
    go([(6.3, 5.25), (9.4, 5.25), (9.4, 3.45)], _dim("y_r", q), at=(6.5, 5.25), ha="left")
    ax.text(9.55, 3.55, r"$+$", fontsize=11, ha="left", va="bottom")
    go([(9.4, 3.05), (9.4, 2.35)], r"\epsilon = y_r - y", at=(9.5, 2.55), offset=(0.05, 0.0), ha="left")

    # the stacked state: x, x_r and x_I onto the bus, the bus into the gain block
    bus_y = 0.9
    ax.plot([7.3, 10.1], [bus_y, bus_y], color="black", lw=3.5, solid_capstyle="butt")
    go([(6.3, 2.75), (7.6, 2.75), (7.6, bus_y)])
    ax.text(6.5, 2.65, f"${_dim('x', n)}$", ha="left", va="top", fontsize=10)
    go([(6.3, 4.75), (8.5, 4.75), (8.5, bus_y)])
    ax.text(6.5, 4.65, f"${_dim('x_r', l)}$", ha="left", va="top", fontsize=10)
    go([(9.4, 1.65), (9.4, bus_y)], _dim("x_I", q), at=(9.45, 1.1), offset=(0.05, 0.0), ha="left")
    go([(10.1, bus_y), (10.9, bus_y), (10.9, 0.0), (8.1, 0.0)])
    ax.text(11.0, 0.45, r"$\bar{x} = [x;\ x_r;\ x_I]$", fontsize=10, ha="left", va="center", rotation=90)

    # premise into the gain block
    go([(5.4, -1.3), (5.4, -0.5)], "z", at=(5.45, -1.2), offset=(0.08, 0.0), ha="left")

    if feedforward:
        # dashed two-degree-of-freedom path: Gamma(z) fed by w and x_r, added to u
        dashed = dict(arrow, ls="--")
        block(1.3, 4.0, 1.9, 0.7, "feedforward\n$\\Gamma(z)$", dashed=True, size=9)
        ax.annotate("", xy=(0.8, 4.35), xytext=(0.8, 5.0), arrowprops=dashed)
        ax.plot([3.1, 3.1], [4.45, 4.0], color="black", lw=1.2, ls="--")
        ax.annotate("", xy=(2.25, 4.0), xytext=(3.1, 4.0), arrowprops=dashed)
        ax.text(3.15, 4.05, r"$x_r$", fontsize=9, ha="left", va="bottom")
        ax.add_patch(Circle((2.2, 3.0), 0.12, fill=False, lw=1.2))
        ax.annotate("", xy=(2.2, 3.12), xytext=(2.2, 3.65), arrowprops=dashed)
    return fig
