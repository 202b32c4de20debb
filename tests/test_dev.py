"""Tests of dev.py's checks that run before any install: the interpreter and the chapter name."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_old_python_is_refused_with_the_version_needed():
    code = ("import sys; sys.version_info = (3, 10, 12, 'final', 0); sys.argv = ['dev.py', 'env']; "
            f"exec(compile(open({str(ROOT / 'dev.py')!r}).read(), 'dev.py', 'exec'), {{'__name__': '__main__'}})")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 1
    assert "wtmrc needs Python 3.11.0 or newer" in proc.stderr and proc.stderr.count("\n") == 1


def test_unknown_chapter_exits_2_and_lists_the_chapters():
    proc = subprocess.run([sys.executable, str(ROOT / "dev.py"), "chapter", "nope"], capture_output=True, text=True)
    assert proc.returncode == 2
    assert "'nope' is not a chapter of _toc.yml" in proc.stderr and "results_frt" in proc.stderr
