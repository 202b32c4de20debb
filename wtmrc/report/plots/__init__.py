"""Figures of the book, one module per chapter group; :mod:`wtmrc.report.plots._style` holds the shared style and :func:`~wtmrc.report.plots._style.save_figure`."""
