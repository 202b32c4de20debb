"""Tests of wtmrc.report."""

import pytest

import math

from wtmrc.report.tables import NOT_APPLICABLE, markdown_table, quantity_table


def test_markdown_table_formats_columns_in_order():
    out = markdown_table([{"a": 1.23456, "b": "x"}, {"a": 2.0, "b": None}], {"b": "B", "a": "A"}, {"a": ".2f"})
    text = getattr(out, "data", out)
    assert text.splitlines() == ["| B | A |", "|---|---|", "| x | 1.23 |", f"| {NOT_APPLICABLE} | 2.00 |", "",
                                 f"{NOT_APPLICABLE}: not applicable."]


def test_unknown_column_is_refused():
    with pytest.raises(ValueError, match=r"columns \['c'\] are not keys of the rows"):
        markdown_table([{"a": 1}], {"c": "C"})


def test_math_cells_are_inline_latex():
    out = markdown_table([{"s": "J_r"}], {"s": "Symbol"}, {"s": "math"})
    assert getattr(out, "data", out).splitlines()[-1] == "| $J_r$ |"


def test_nan_and_none_show_one_explained_mark():
    out = getattr(markdown_table([{"a": math.nan}, {"a": None}, {"a": 1.0}], {"a": "A"}, {"a": ".3g"},
                                 missing="never settles"), "data", None)
    lines = out.splitlines()
    assert lines[2:5] == [f"| {NOT_APPLICABLE} |", f"| {NOT_APPLICABLE} |", "| 1 |"]
    assert lines[-1] == f"{NOT_APPLICABLE}: never settles." and "nan" not in out


def test_rounding_noise_prints_as_zero_and_real_small_values_survive():
    out = getattr(markdown_table([{"a": -2.004e-13}, {"a": 3e-5}], {"a": "A"}, {"a": ".4g"}), "data")
    assert out.splitlines()[2:] == ["| 0 |", "| 3e-05 |"]


def test_quantity_table_rows_and_unknown_key():
    out = getattr(quantity_table({"x": 1.23456, "ok": True}, [("x", "speed", "p.u.", ".2f"), ("ok", "fine", "", None)]),
                  "data")
    assert out.splitlines()[2:] == ["| speed | 1.23 | p.u. |", "| fine | yes |  |"]
    with pytest.raises(ValueError, match=r"quantities \['y'\] are not keys"):
        quantity_table({"x": 1}, [("y", "Y", "", None)])
