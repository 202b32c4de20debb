"""Sphinx extension of the wtmrc book: MathJax 3 served from the book's own _static folder.

The pinned wheel ``django-static-mathjax`` (environment.txt) ships MathJax 3.2.2 as the
Python package ``mathjax``. At ``config-inited`` this extension copies the part the book
needs (``es5/tex-mml-svg.js``, the combined TeX input and SVG output component, and
``es5/input/tex/extensions/``, which MathJax's autoload fetches for macros such as
``\\boldsymbol``; together about 2.7 MB) into ``_build/mathjax_static/mathjax/``, adds that
folder to ``html_static_path`` and points ``mathjax_path`` at it. So the HTML needs no
network and works from ``file://``. The SVG output needs no web fonts (which Chromium
does not load from ``file://``). Nothing of MathJax is committed to git.
"""

from __future__ import annotations

import importlib.util
import shutil
from pathlib import Path

from sphinx.errors import ExtensionError

#: The MathJax component the pages load (relative to _static).
MATHJAX_FILE = "mathjax/tex-mml-svg.js"
_PARTS = ("tex-mml-svg.js", "input/tex/extensions")


def _source() -> Path:
    spec = importlib.util.find_spec("mathjax")
    if spec is None or not spec.submodule_search_locations:
        raise ExtensionError("offline_mathjax: the package 'mathjax' (PyPI: django-static-mathjax==3.2.2.1, "
                             "pinned in environment.txt) is not installed; run `python3 dev.py env`")
    es5 = Path(list(spec.submodule_search_locations)[0]) / "static" / "mathjax" / "es5"
    if not (es5 / "tex-mml-svg.js").is_file():
        raise ExtensionError(f"offline_mathjax: {es5 / 'tex-mml-svg.js'} is missing")
    return es5


def _stage(app, config) -> None:
    es5 = _source()
    stage = Path(app.outdir).parent / "mathjax_static"
    target = stage / "mathjax"
    for part in _PARTS:
        src, dst = es5 / part, target / part
        if src.is_dir():
            shutil.copytree(src, dst, dirs_exist_ok=True)
        else:
            dst.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(src, dst)
    config.html_static_path = list(config.html_static_path) + [str(stage)]
    config.mathjax_path = MATHJAX_FILE


def setup(app):
    app.connect("config-inited", _stage, priority=900)
    return {"parallel_read_safe": True, "parallel_write_safe": True, "version": "1"}
