"""The subpackages' public faces: curated names, each module imported on first use."""

import subprocess
import sys

import pytest

from wtmrc._exports import public_face


def test_importing_one_module_does_not_import_its_whole_stage():
    code = ("import sys, wtmrc.study.metrics, wtmrc.study; "
            "print(sorted(m for m in sys.modules if m.startswith('wtmrc.study.')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    # the metrics and the one module they import (the rainflow count), not the scenarios or the Monte Carlo
    assert eval(out) == ["wtmrc.study.metrics", "wtmrc.study.rainflow"]  # noqa: S307 - our own printed list


def test_a_name_imports_its_module_on_first_use():
    import wtmrc.study
    from wtmrc.study import metrics

    assert wtmrc.study.NOT_APPLICABLE is metrics.NOT_APPLICABLE
    assert "NOT_APPLICABLE" in dir(wtmrc.study)
    with pytest.raises(AttributeError, match="module 'wtmrc.study' has no attribute 'not_a_name'"):
        wtmrc.study.not_a_name  # noqa: B018


def test_one_name_from_two_modules_is_refused():
    with pytest.raises(ValueError, match="exports 'x' from both a and b"):
        public_face("wtmrc.fake", {"a": ("x",), "b": ("y", "x")})


def test_star_import_gives_the_curated_names():
    namespace: dict = {}
    exec("from wtmrc.sim import *", namespace)  # noqa: S102
    import wtmrc.sim

    assert sorted(k for k in namespace if not k.startswith("__")) == sorted(wtmrc.sim.__all__)
