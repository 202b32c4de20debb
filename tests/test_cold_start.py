"""Tests of wtmrc.commands._cold_start: the stderr lines of a first run (compiling the kernel, designing)."""

from __future__ import annotations

import logging

import pytest

from wtmrc.commands._cold_start import DESIGN_LOGGER, KERNEL_LOGGER, announce_cold_start


def test_a_compile_is_announced_once_and_only_inside_the_block(capsys):
    numba = pytest.importorskip("numba")
    from wtmrc.sim import kernel

    kernel.compiled()  # its numba listener says when numba compiles
    with announce_cold_start("wtmrc test", build_kernel=False):
        numba.njit(lambda x: x + 1)(1)
        numba.njit(lambda x: x + 2)(1)
    numba.njit(lambda x: x + 3)(1)
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("wtmrc test: compiling the simulation kernel with numba")
    logger = logging.getLogger(KERNEL_LOGGER)
    assert logger.handlers == [] and logger.level == logging.NOTSET  # the block restores the logger


def test_each_kernel_message_is_said_once(capsys):
    logger = logging.getLogger(KERNEL_LOGGER)
    with announce_cold_start("wtmrc test", build_kernel=False):
        for _ in range(2):
            logger.info("compiling %s", "a")
            logger.info("running %d steps as Python", 10)
    assert capsys.readouterr().err.splitlines() == ["wtmrc test: compiling a", "wtmrc test: running 10 steps as Python"]


def test_nothing_compiled_nothing_said(capsys):
    with announce_cold_start("wtmrc test", build_kernel=False):
        pass
    assert capsys.readouterr().err == ""


def test_designing_a_controller_is_announced(capsys):
    from wtmrc.design.cache import disabled
    from wtmrc.study import registry

    with disabled(), announce_cold_start("wtmrc test", build_kernel=False):
        registry.mrc("mrc-2dof", designs=lambda: registry._formulation_designs(registry.CONTROLLERS["mrc-2dof"].formulation))
    err = capsys.readouterr().err
    assert err.startswith("wtmrc test: designing the controller mrc-2dof (LMI synthesis")
    assert "the design cache is off" in err and err.count("\n") == 1
    logger = logging.getLogger(DESIGN_LOGGER)
    assert logger.handlers == [] and logger.level == logging.NOTSET  # the block restores the logger


def test_a_first_simulate_runs_as_python_while_the_library_builds(tmp_path, capsys, monkeypatch):
    # the kernel's library building in another process (here: pretended): wtmrc simulate's short run does not
    # wait for it, a Monte Carlo's does
    from wtmrc.cli import main
    from wtmrc.sim import kernel

    if not kernel.HAVE_NUMBA:
        pytest.skip("without numba every run is Python")
    calls = []
    python_loop = kernel.PY.run_batch
    monkeypatch.setattr(kernel.PY, "run_batch", lambda *a: calls.append(a[0]) or python_loop(*a))
    monkeypatch.setattr(kernel, "library_pending", lambda: True)
    assert main(["simulate", "turbulent", "--duration", "5", "--out", str(tmp_path / "t.csv")]) == 0
    err = capsys.readouterr().err
    assert calls == [kernel.KIND_PYTHON]
    assert "still being built in another process: these 500 steps run as Python meanwhile" in err
    assert main(["montecarlo", "--seeds", "1", "--wind", "16", "--duration", "5", "--controllers", "mrc-2dof",
                 "--workers", "1", "--no-progress", "--csv", str(tmp_path / "mc.csv")]) == 0
    assert calls == [kernel.KIND_PYTHON]
