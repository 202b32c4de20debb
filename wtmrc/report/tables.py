"""Tables for the book: rows of dicts rendered as Markdown.

The chapters show tables generated from the package's objects; this module
only formats them, so that a chapter cell stays one line. A value that does
not apply to a row (``None`` or NaN) is shown as :data:`NOT_APPLICABLE`, and a
table that has such a cell ends with one line that explains the mark.
"""

from __future__ import annotations

import math
from typing import Mapping, Sequence

from wtmrc.study.metrics import NOT_APPLICABLE

__all__ = ["NOT_APPLICABLE", "is_missing", "markdown_table", "quantity_table"]



def is_missing(value) -> bool:
    """True for ``None``, a NaN float and :data:`NOT_APPLICABLE` (the values a table shows as the mark)."""
    if value is None:
        return True
    if isinstance(value, str):
        return value == NOT_APPLICABLE
    try:
        return isinstance(value, (float, int)) and math.isnan(value)
    except TypeError:  # pragma: no cover - exotic numeric types
        return False


def _cell(value, fmt: str | None) -> str:
    if is_missing(value):
        return NOT_APPLICABLE
    if isinstance(value, bool) or type(value).__name__ == "bool_":
        return "yes" if value else "no"
    if fmt == "math":
        return f"${value}$"
    if fmt is not None and not isinstance(value, str):
        text = format(value, fmt)
        # rounding noise such as -2.004e-13 (a difference of two equal numbers) is a zero
        if isinstance(value, float) and value != 0.0 and abs(value) < 1e-9 and "e" in text:
            text = format(0.0, fmt)
        return text
    return str(value)


def markdown_table(rows: Sequence[Mapping], columns: Mapping[str, str], formats: Mapping[str, str] | None = None,
                   *, missing: str = "not applicable"):
    """Render ``rows`` as a Markdown table (an ``IPython.display.Markdown`` if IPython is there).

    Parameters
    ----------
    rows : sequence of mappings
        One mapping per row.
    columns : mapping
        Row key -> column header, in display order.
    formats : mapping, optional
        Row key -> format spec (``".3f"``, ``".4g"``) for numeric cells, or
        ``"math"`` to show the cell as inline LaTeX (``$...$``). Booleans show
        as yes/no; a formatted float below 1e-9 in magnitude that would print in
        exponent form (rounding noise) shows as zero.
    missing : str, optional
        What :data:`NOT_APPLICABLE` means in this table; written under the
        table when a cell is ``None`` or NaN.

    Returns
    -------
    IPython.display.Markdown or str
    """
    formats = dict(formats or {})
    missing_keys = [key for key in columns if rows and key not in rows[0]]
    if missing_keys:
        raise ValueError(f"columns {missing_keys} are not keys of the rows (keys: {sorted(rows[0])})")
    lines = ["| " + " | ".join(columns.values()) + " |", "|" + "---|" * len(columns)]
    any_missing = False
    for row in rows:
        cells = [_cell(row[key], formats.get(key)) for key in columns]
        any_missing = any_missing or NOT_APPLICABLE in cells
        lines.append("| " + " | ".join(cells) + " |")
    text = "\n".join(lines)
    if any_missing:
        text += f"\n\n{NOT_APPLICABLE}: {missing}."
    try:
        from IPython.display import Markdown
    except ImportError:  # pragma: no cover - IPython is in the book's environment
        return text
    return Markdown(text)


def quantity_table(values: Mapping, quantities: Sequence[tuple], *, missing: str = "not applicable"):
    """One row per quantity of a result mapping: ``quantity | value | unit``.

    Parameters
    ----------
    values : mapping
        The result (for example a scenario summary).
    quantities : sequence of (key, label, unit, format)
        Which entries to show, in order; ``format`` as in :func:`markdown_table`.
    missing : str, optional
        As in :func:`markdown_table`.

    Returns
    -------
    IPython.display.Markdown or str
    """
    unknown = [q[0] for q in quantities if q[0] not in values]
    if unknown:
        raise ValueError(f"quantities {unknown} are not keys of the values (keys: {sorted(values)})")
    rows = [{"quantity": label, "value": _cell(values[key], fmt), "unit": unit}
            for key, label, unit, fmt in quantities]
    return markdown_table(rows, {"quantity": "quantity", "value": "value", "unit": "unit"}, missing=missing)
