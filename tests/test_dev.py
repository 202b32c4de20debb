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


def _dev_module():
    import importlib.util

    spec = importlib.util.spec_from_file_location("dev_under_test", ROOT / "dev.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _openfast(tmp_path, *extra):
    env = {"PATH": "/usr/bin:/bin", "XDG_CACHE_HOME": str(tmp_path), "HOME": str(tmp_path)}
    return subprocess.run([sys.executable, str(ROOT / "dev.py"), "openfast", *extra], capture_output=True, text=True,
                          env=env)


def test_openfast_cache_is_the_packages_and_follows_xdg(tmp_path, monkeypatch):
    from wtmrc.sim.openfast import OPENFAST_VERSION, openfast_cache_dir

    dev = _dev_module()
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert dev.openfast_cache() == openfast_cache_dir() == tmp_path / "wtmrc" / f"openfast-{OPENFAST_VERSION}"
    assert dev.OPENFAST_VERSION == OPENFAST_VERSION


def test_openfast_installs_a_finished_build_with_the_same_flags_and_then_does_nothing(tmp_path):
    dev = _dev_module()
    build = tmp_path / "wtmrc" / f"openfast-{dev.OPENFAST_VERSION}" / "build"
    for rel in dev.OPENFAST_PRODUCTS.values():
        (build / rel).parent.mkdir(parents=True, exist_ok=True)
        (build / rel).write_text("#!/bin/sh\n")
    flags = [f[2:].split("=", 1) for f in dev.OPENFAST_CMAKE_FLAGS]
    (build / "CMakeCache.txt").write_text("".join(f"{k}:STRING={v}\n" for k, v in flags[:-1]))
    assert not dev._finished_build(build)  # one flag missing: not this build
    (build / "CMakeCache.txt").write_text("".join(f"{k}:STRING={v}\n" for k, v in flags))
    assert dev._finished_build(build)
    if not dev.OPENFAST_TRIMMED.is_file():
        proc = _openfast(tmp_path)
        assert proc.returncode == 2 and dev.OPENFAST_RELEASE_URL in proc.stdout
        return
    proc = _openfast(tmp_path)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "installing the finished build" in proc.stdout
    stamp = __import__("json").loads((build.parent / "build.json").read_text())
    assert stamp["tarball_sha256"] == dev.OPENFAST_TRIMMED_SHA256 and stamp["cmake_flags"] == list(dev.OPENFAST_CMAKE_FLAGS)
    assert all((build.parent / "bin" / name).is_file() for name in dev.OPENFAST_PRODUCTS)
    again = _openfast(tmp_path)
    assert again.returncode == 0 and "nothing to do" in again.stdout


def test_openfast_without_the_build_tools_names_the_apt_packages(tmp_path):
    env = {"PATH": str(tmp_path), "XDG_CACHE_HOME": str(tmp_path), "HOME": str(tmp_path)}
    proc = subprocess.run([sys.executable, str(ROOT / "dev.py"), "openfast"], capture_output=True, text=True, env=env)
    dev = _dev_module()
    if not dev.OPENFAST_TRIMMED.is_file():
        assert proc.returncode == 2 and dev.OPENFAST_RELEASE_URL in proc.stdout
        return
    assert proc.returncode == 2
    assert "apt-get install gfortran cmake liblapack-dev libopenblas-dev" in proc.stdout
    assert proc.stdout.count("\n") == 1


def test_the_openfast_cases_run_before_the_chapters_in_a_process_of_their_own(monkeypatch):
    dev = _dev_module()
    calls = []
    monkeypatch.setattr(dev, "_run", lambda cmd: calls.append([str(c) for c in cmd]) or 0)
    monkeypatch.setattr(dev, "_export_env", lambda: None)
    monkeypatch.setattr(dev.shutil, "rmtree", lambda *a, **k: None)
    monkeypatch.setattr(dev, "DIGEST_FILE", Path("/nonexistent/sources.sha256"))  # never written: source_digest moves
    monkeypatch.setattr(dev, "source_digest", iter(["a", "b"]).__next__)
    assert dev.test(["-k", "nothing"]) == 0
    converted, cases, pytest_run = calls
    assert cases == [str(dev.PYTHON), "-c", dev._OPENFAST_CASES] and "openfast_cases()" in dev._OPENFAST_CASES
    assert "pytest" in pytest_run and pytest_run[-2:] == ["-k", "nothing"]
    # a failing OpenFAST step stops the tests before pytest runs
    calls.clear()
    monkeypatch.setattr(dev, "_run", lambda cmd: calls.append(cmd) or (3 if dev._OPENFAST_CASES in cmd else 0))
    assert dev.test([]) == 3 and len(calls) == 2
