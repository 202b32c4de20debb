"""Tests of wtmrc.sim.aot and the kernel's library: the loop compiled ahead of time, loaded without numba."""

from __future__ import annotations

import json
import logging
import os
import subprocess
import sys

import numpy as np
import pytest

from wtmrc.sim import aot
from wtmrc.sim import kernel as K
from wtmrc.study.scenarios import run as run_scenario

pytestmark = pytest.mark.skipif(not K.HAVE_NUMBA, reason="the library is compiled by numba")


@pytest.fixture(scope="module")
def library():
    """The kernel's library (built here if this source has none yet: about 25 s)."""
    fn = K.library_run_batch()
    assert aot.load(K.library_folder()) is not None and not hasattr(fn, "py_func"), \
        f"the kernel's library could not be built (see {K.library_folder()}); got numba's {fn!r}"
    return fn


def _jit(monkeypatch):
    monkeypatch.setattr(K, "library_run_batch", lambda: K.compiled().run_batch)


# the built-in kinds through the library and through numba's JIT: the MRC and the PI laws on ideal and on
# estimated measurements, the whole-region controller in partial load, the converter of the fault ride through
CASES = {
    "mrc-2dof turbulent": dict(name="turbulent", wind_speed=16.0, seed=3, duration=20.0, controller="mrc-2dof"),
    "pi turbulent": dict(name="turbulent", wind_speed=18.0, seed=4, duration=20.0, controller="pi"),
    "mrc-envelope production 8 m/s": dict(name="production", wind_speed=8.0, seed=5, duration=20.0,
                                          controller="mrc-envelope"),
    "frt with the converter": dict(name="frt", duration=5.0, grid="electrical"),
}


@pytest.mark.parametrize("case", CASES, ids=list(CASES))
def test_the_library_gives_the_jits_bits(library, monkeypatch, case):
    options = dict(CASES[case])
    with_library = run_scenario(options.pop("name"), **options).to_dict()
    _jit(monkeypatch)
    with_jit = run_scenario(CASES[case]["name"], **options).to_dict()
    assert list(with_library) == list(with_jit)
    for column in with_library:
        assert np.array_equal(np.asarray(with_library[column]), np.asarray(with_jit[column]), equal_nan=True), column


def test_the_library_gives_the_jits_bits_on_estimated_measurements(library, monkeypatch):
    from wtmrc.study.measured_runs import with_measurements

    def one():
        controller = with_measurements("mrc-2dof", "estimated", seed=2)
        return run_scenario("turbulent", wind_speed=15.0, seed=2, duration=20.0, controller=controller).to_dict()

    a = one()
    _jit(monkeypatch)
    b = one()
    assert all(np.array_equal(np.asarray(a[c]), np.asarray(b[c]), equal_nan=True) for c in a)


def test_the_library_releases_the_gil(library, monkeypatch):
    # a Monte Carlo's threads call it at once: numba.pycc is built with the JIT's nogil (aot._compile). A thread
    # that counts while the library integrates 3000 s gets the whole call if the GIL is released, and about
    # one switch interval (5 ms) of it if the GIL is held (measured: 20 times fewer counts for a 0.1 s call)
    import threading
    import time

    from wtmrc.plant.wind import constant_wind
    from wtmrc.sim.simulator import simulate_batch
    from wtmrc.study import registry

    captured = {}

    def spy(*args):
        captured["args"] = args
        return library(*args)

    monkeypatch.setattr(K, "library_run_batch", lambda: spy)
    simulate_batch([(registry.resolve("mrc-2dof"), constant_wind(16.0, duration=3000.0))])
    counted, stop = [0], threading.Event()

    def count():
        while not stop.is_set():
            counted[0] += 1

    counter = threading.Thread(target=count)
    counter.start()
    time.sleep(0.1)
    rate = counted[0] / 0.1  # counts per second with this thread waiting
    before, t0 = counted[0], time.perf_counter()
    library(*captured["args"])
    during, dt = counted[0] - before, time.perf_counter() - t0
    stop.set()
    counter.join()
    assert dt > 0.05
    assert during > rate * dt / 10, (during, rate, dt)


def test_a_simulation_imports_no_numba_once_the_library_is_built(library):
    code = ("from wtmrc.study.scenarios import run\nrun('turbulent', duration=2.0)\n"
            "import json, sys\nprint(json.dumps(sorted(m for m in sys.modules if m.split('.')[0] in "
            "('numba', 'llvmlite'))))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert json.loads(out.strip().splitlines()[-1]) == []


# --------------------------------------------------------------------------------------
# the folder, a failed build, the background build
# --------------------------------------------------------------------------------------


def test_the_folder_follows_numba_cache_dir_and_the_stamp(monkeypatch, tmp_path):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    a = aot.library_folder("source a", "/nowhere")
    assert a.parent == tmp_path and a.name.startswith(aot.MODULE_NAME + "-")
    assert aot.library_folder("source b", "/nowhere") != a
    monkeypatch.delenv("NUMBA_CACHE_DIR")
    assert aot.library_folder("source a", tmp_path) == tmp_path / "__pycache__" / a.name


def test_a_read_only_package_without_numba_cache_dir_has_no_folder(monkeypatch, tmp_path):
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    monkeypatch.setattr(os, "access", lambda path, mode: False)
    assert aot.library_folder("source", tmp_path) is None


def test_a_failed_build_is_said_kept_and_not_tried_again(tmp_path, caplog):
    calls = []

    def exports():
        calls.append(1)
        raise ValueError("no compiler here")

    with caplog.at_level(logging.WARNING, logger="wtmrc.test"):
        assert aot.loaded(tmp_path, exports, "wtmrc.test") is None
    assert calls == [1]
    assert "no compiler here" in (tmp_path / aot.FAILED).read_text()
    assert "could not build the kernel's library" in caplog.text and "numba's JIT" in caplog.text
    assert aot.loaded(tmp_path, exports, "wtmrc.test") is None and calls == [1]
    with pytest.raises(RuntimeError, match="no compiler here"):
        aot.build(tmp_path, exports, "wtmrc.test")
    assert aot.start_build(tmp_path, "wtmrc.sim.kernel", "build_library", "wtmrc.test") is False


def test_start_build_does_nothing_where_the_library_is(library):
    assert K.start_library_build() is False


def test_building_is_true_while_the_lock_is_held_or_the_started_process_runs(tmp_path):
    import fcntl

    assert not aot.building(tmp_path)
    with open(tmp_path / "lock", "a+b") as fh:  # another open file's lock: a build under way
        fcntl.flock(fh, fcntl.LOCK_EX)
        assert aot.building(tmp_path)
        (tmp_path / aot.FAILED).write_text("no compiler here\n")
        assert not aot.building(tmp_path)  # a failed build is over
        (tmp_path / aot.FAILED).unlink()
        library = aot._library_file(tmp_path)
        library.write_bytes(b"")
        assert not aot.building(tmp_path)  # the library is there
        library.unlink()
    assert not aot.building(tmp_path)
    # the process start_build started, before it takes the lock: its PID in BUILDER
    child = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)"])
    try:
        (tmp_path / aot.BUILDER).write_text(f"{child.pid}\n")
        assert aot.building(tmp_path)
    finally:
        child.kill()
        child.wait()
    assert not aot.building(tmp_path)
    (tmp_path / aot.BUILDER).write_text("not a pid\n")
    assert not aot.building(tmp_path)


def test_library_pending_is_false_once_the_library_is_there(library):
    assert not K.library_pending()
