"""Shared plot style and byte-stable figure saving.

Nothing here changes matplotlib's global state at import: :func:`paper_style`
applies :data:`PAPER_RC` only inside a ``with`` block, and :func:`save_figure`
writes a PNG whose bytes depend only on what was drawn (no software version or
date in the metadata, fixed resolution), so a rebuild of the book does not
change the committed figures.
"""

from __future__ import annotations

import contextlib
from pathlib import Path
from typing import Iterator

from wtmrc._io import atomic_write

__all__ = ["DPI", "PAPER_RC", "paper_style", "save_figure"]

#: Resolution of every saved figure, dots per inch.
DPI = 150

#: rcParams of the book's figures (used by :func:`paper_style`).
PAPER_RC: dict[str, object] = {
    "figure.figsize": (6.4, 4.0),
    "figure.dpi": 100,
    "savefig.dpi": DPI,
    "font.size": 10,
    "axes.titlesize": 11,
    "axes.labelsize": 10,
    "legend.fontsize": 9,
    "xtick.labelsize": 9,
    "ytick.labelsize": 9,
    "axes.grid": True,
    "grid.alpha": 0.4,
    "grid.linewidth": 0.6,
    "lines.linewidth": 1.4,
    "legend.frameon": False,
    "axes.spines.top": False,
    "axes.spines.right": False,
}


@contextlib.contextmanager
def paper_style() -> Iterator[None]:
    """Apply the book's plot style inside a ``with`` block.

    Examples
    --------
    >>> import matplotlib.pyplot as plt
    >>> with paper_style():
    ...     fig, ax = plt.subplots()
    """
    import matplotlib as mpl

    with mpl.rc_context(PAPER_RC):
        yield


def save_figure(fig, path) -> Path:
    """Write ``fig`` as a byte-stable PNG and return its path.

    Parent folders are created; the PNG goes to a temporary file in the same
    folder, renamed into place when complete (:func:`wtmrc._io.atomic_write`). The PNG has a fixed resolution (:data:`DPI`)
    and no ``Software`` metadata, so saving the same drawing twice, or drawing
    it again from scratch, gives identical bytes. The figure is not closed: the
    caller decides (a notebook cell usually still wants to show it).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure to save.
    path : str or os.PathLike
        Target file; its suffix must be ``.png``.

    Returns
    -------
    pathlib.Path
        The path written.

    Raises
    ------
    ValueError
        If ``path`` does not end in ``.png``.
    """
    path = Path(path)
    if path.suffix.lower() != ".png":
        raise ValueError(f"path must end in '.png', got {str(path)!r}")

    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_write(path, "wb") as fh:  # a failed write leaves any previous figure as it was
        fig.savefig(fh, format="png", dpi=DPI, metadata={"Software": None}, bbox_inches="tight")
    return path
