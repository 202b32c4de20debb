"""Tests of wtmrc.report: one list of figures for the chapters and for `wtmrc figures`."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402

from wtmrc.commands import figures as command  # noqa: E402
from wtmrc.report import figures  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
FIGURE = re.compile(r"^```\{figure\} \.\./figures/([A-Za-z0-9_.-]+)\s*$", re.M)
SAVE = re.compile(r"\"([A-Za-z0-9_.-]+\.png)\"\)")


def _chapters() -> list[Path]:
    names = re.findall(r"file:\s*(\S+)|root:\s*(\S+)", (ROOT / "_toc.yml").read_text(encoding="utf-8"))
    return [ROOT / f"{a or b}.md" for a, b in names]


def _referenced() -> dict[str, str]:
    """figure file -> chapter that shows it with a {figure} directive."""
    out = {}
    for path in _chapters():
        for name in FIGURE.findall(path.read_text(encoding="utf-8")):
            assert name not in out, f"{name} is shown twice ({out.get(name)}, {path.stem})"
            out[name] = path.stem
    return out


def test_registered_files_are_exactly_the_figures_the_chapters_show():
    shown = _referenced()
    assert set(figures.files()) == set(shown)
    assert {f.file: f.chapter for f in figures.FIGURES} == shown


def test_chapters_save_exactly_the_figures_they_show():
    for path in _chapters():
        text = path.read_text(encoding="utf-8")
        assert "save_figure(" not in text, f"{path.name} saves a figure outside the registry"
        assert set(SAVE.findall(text)) == set(FIGURE.findall(text)), path.name


def test_every_figure_is_named_captioned_and_referred_to():
    text = "\n".join(p.read_text(encoding="utf-8") for p in _chapters())
    blocks = re.findall(r"^```\{figure\} [^\n]+\n((?:(?!^```).*\n)*?)^```$", text, re.M)
    assert len(blocks) == len(figures.FIGURES)
    for block in blocks:
        name = re.search(r"^:name: (\S+)$", block, re.M)
        assert name, block
        caption = block.split("\n\n", 1)[1].strip()
        assert caption, f"{name.group(1)} has no caption"
        assert f"{{numref}}`{name.group(1)}`" in text, f"no {{numref}} refers to {name.group(1)}"
    paper = [f for f in figures.FIGURES if f.paper_figure]
    for f in paper:
        assert f"Regenerated paper Fig. {f.paper_figure}:" in text, f.file
    assert sorted(f.paper_figure for f in paper) == list(range(1, 10))


def test_groups_cover_every_figure_and_unknown_group_is_refused():
    assert set(figures.GROUPS) == {f.group for f in figures.FIGURES}
    assert sum(len(figures.files(g)) for g in figures.GROUPS) == len(figures.FIGURES)
    with pytest.raises(figures.UnknownGroupError, match=r"unknown figure group\(s\) 'baseline'; the groups are turbine"):
        command.make("unused", ["baseline"])


def test_save_refuses_an_unregistered_name_and_closes_the_figure(tmp_path):
    fig, ax = plt.subplots()
    with pytest.raises(ValueError, match="'nope.png' is not in wtmrc.report.FIGURES"):
        figures.save(fig, "nope.png", tmp_path)
    path = figures.save(fig, "d_region.png", tmp_path)
    assert path == tmp_path / "d_region.png" and path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not plt.fignum_exists(fig.number)


def test_make_writes_exactly_the_groups_files(tmp_path):
    written = command.make(tmp_path, ["mrc"])
    assert sorted(p.name for p in written) == sorted(figures.files("mrc"))
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(figures.files("mrc"))
    # byte-stable: the committed file is what the package draws
    assert (tmp_path / "mrc_structure.png").read_bytes() == (ROOT / "figures" / "mrc_structure.png").read_bytes()


def test_cli_unknown_group_exits_2_with_one_line(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "wtmrc", "figures", "--out", str(tmp_path), "--only", "montecarlo"],
                          capture_output=True, text=True)
    assert proc.returncode == 2
    assert proc.stderr.strip().count("\n") == 0 and "the groups are turbine, mrc, design, results, comparison" in proc.stderr
    assert not list(tmp_path.iterdir())


def test_comparison_figure_is_the_same_from_the_chapter_and_from_wtmrc_figures(tmp_path):
    """The comparison group is set up once (wtmrc.report.comparison_study): the chapter's cells and
    ``wtmrc figures --only comparison`` write the same bytes (short turbulent runs keep this cheap)."""
    from wtmrc.report.plots.comparison import plot_figures
    from wtmrc.report.studies import comparison_study

    name = "comparison_turbulent_12_seed6.png"
    # the chapter's path: its set-up cell, then save(figs[name], name)
    data = comparison_study(duration=5.0)
    chapter = figures.save(plot_figures(data, names=[name])[name], name, tmp_path / "chapter")
    # the path of `wtmrc figures` (the producer of the group that its make calls)
    (cli,) = command.comparison_figures(tmp_path / "cli", [name], duration=5.0)
    assert chapter.name == cli.name == name
    assert chapter.read_bytes() == cli.read_bytes()
    assert data["turbulent_12"]["mrc"].time[-1] <= 5.0 + 1e-9
