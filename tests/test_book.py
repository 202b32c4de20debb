"""Browser-free checks of the book's sources: what .ci/check_pages.py checks in Chromium, here
without building the book (figures of the registry shown as {figure}: tests/test_figures.py)."""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parent.parent
CONFIG = yaml.safe_load((ROOT / "_config.yml").read_text(encoding="utf-8"))


def _chapters():
    names = re.findall(r"(?:file|root):\s*(\S+)", (ROOT / "_toc.yml").read_text(encoding="utf-8"))
    return [ROOT / f"{n}.md" for n in names]


def _load_extension():
    spec = importlib.util.spec_from_file_location("offline_mathjax", ROOT / "_ext" / "offline_mathjax.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_mathjax_is_served_locally():
    sphinx = CONFIG["sphinx"]
    assert sphinx["local_extensions"]["offline_mathjax"] == "_ext"
    assert "mathjax_path" not in sphinx.get("config", {}), "mathjax_path is set by _ext/offline_mathjax.py"
    ext = _load_extension()
    assert not ext.MATHJAX_FILE.startswith(("http:", "https:", "//"))
    es5 = ext._source()                       # the pinned wheel is installed and has the file
    assert (es5 / Path(ext.MATHJAX_FILE).name).stat().st_size > 1_000_000


def test_no_math_in_headings():
    # Sphinx writes headings into the navigation as plain text: math there shows as raw \(...\)
    for path in _chapters():
        for line in path.read_text(encoding="utf-8").splitlines():
            if line.startswith("#") and not line.startswith("#|"):
                assert "$" not in line, f"{path.name}: {line}"


def test_display_math_is_labelled_where_the_paper_numbers_it():
    labels = set()
    for path in _chapters():
        labels |= set(re.findall(r"^\s*\$\$ \((eq-[A-Za-z0-9_-]+)\)\s*$", path.read_text(encoding="utf-8"), re.M))
    paper = {"eq-TorqueRotor", "eq-ODE_1massDT", "eq-ODE_3DOF_WTmdl", "eq-GenTorque_Dynamic", "eq-Ref_mdl_lin_ol",
             "eq-MRC_TS_full", "eq-TS_PDC_MRC_full_K_law", "eq-MRC_TS_CFS_cl_compact", "eq-MRC-D-LMI-all"}
    assert paper <= labels, paper - labels


def test_every_citation_is_in_the_bibliography():
    bib = (ROOT / "book" / "references.bib").read_text(encoding="utf-8")
    keys = set(re.findall(r"^@\w+\{([^,]+),", bib, re.M))
    cited = set()
    for path in _chapters():
        cited |= set(re.findall(r"\{cite(?::[pt])?\}`([^`]+)`", path.read_text(encoding="utf-8")))
    assert cited and cited <= keys, cited - keys
    for key in ("brunner_mrc_ts", "jonkman2009", "iec61400-1", "abbas2022rosco", "tanaka2001", "chilali1996",
                "francis1977"):
        assert key in cited, key
    assert CONFIG["bibtex_bibfiles"] == ["book/references.bib"]
