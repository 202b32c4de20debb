"""The nbval plugin that keeps the executed chapters for the book (tests/chapter_record.py)."""

import pytest

from chapter_record import _ends_quiet


@pytest.mark.parametrize("source, quiet", [
    ('save(fig, "a.png");', True),
    ('x = 1\nsave(fig, "a.png");  # the figure\n\n', True),
    ('save(fig, "a.png")', False),
    ("tables.frt_table(rows)", False),
    ("for a in b:\n    f(a);\ng(a)", False),
    ("", False),
])
def test_a_cell_ending_in_a_semicolon_shows_no_value(source, quiet):
    # IPython leaves out such a cell's value; nbval's executions do not, so the plugin does
    assert _ends_quiet(source) is quiet
