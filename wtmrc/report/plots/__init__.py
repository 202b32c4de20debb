"""Figures of the book, one module per chapter group; :mod:`wtmrc.plots._style` holds the shared style and :func:`~wtmrc.plots._style.save_figure`."""
