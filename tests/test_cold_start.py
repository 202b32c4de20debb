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
