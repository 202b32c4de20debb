"""Tests of wtmrc.design: hit, miss, corrupt and stale entries recomputed, the verifier on load, off switches."""

from __future__ import annotations

import dataclasses
import os
import subprocess
import sys

import numpy as np
import pytest

from wtmrc.design import assembly, cache, designs, specs
from wtmrc.study import registry

NAME = "mrc-block-diagonal"  # the quickest synthesis (about 2 s)
FORMULATION = registry.CONTROLLERS[NAME].formulation


@pytest.fixture(scope="module")
def real():
    """One real controller and one real design triple (synthesised once for the module)."""
    with cache.disabled():
        return {"controller": registry.mrc(NAME), "designs": registry.designs(NAME)}


@pytest.fixture
def counted(real, tmp_path, monkeypatch):
    """The cache on, in a temporary folder; the synthesis replaced by the real results, counted."""
    monkeypatch.delenv(cache.ENV_OFF, raising=False)
    monkeypatch.setenv(cache.ENV_DIR, str(tmp_path / "cache"))
    calls = {"controller": 0, "designs": 0}

    def fake_controller(designs, **kwargs):
        calls["controller"] += 1
        return real["controller"]

    def fake_designs(formulation, **kwargs):
        calls["designs"] += 1
        return real["designs"]

    monkeypatch.setattr(registry, "mrc_controller", fake_controller)
    monkeypatch.setattr(registry, "_solve", lambda formulation, *args: real["designs"])
    monkeypatch.setattr(assembly, "formulation_designs", fake_designs)  # what the cache solves on a miss
    return calls


def _entries():
    return sorted(cache.cache_dir().glob("*.pickle"))


def test_a_hit_returns_the_stored_controller_without_synthesis(counted, real):
    first = registry.mrc(NAME)
    assert counted["controller"] == 1 and len(_entries()) == 1
    again = registry.mrc(NAME)
    assert counted["controller"] == 1  # loaded, not synthesised
    assert again is not real["controller"] and np.array_equal(again.K, real["controller"].K)
    assert np.array_equal(again.K_w, first.K_w) and again.name == NAME and again.verified
    assert not again.K.flags.writeable  # rebuilt through the class, as a new controller is
    d1 = registry.designs(NAME)
    d2 = registry.designs(NAME)
    assert counted["designs"] == 1 and len(_entries()) == 2
    assert np.array_equal(d2[2].K, d1[2].K) and d2[0].gamma == d1[0].gamma


def test_a_changed_specification_is_a_miss(counted, monkeypatch):
    registry.mrc(NAME)
    registry.mrc(NAME)
    assert counted["controller"] == 1
    monkeypatch.setattr(specs, "TORQUE_SPEC", dataclasses.replace(specs.TORQUE_SPEC, gamma=1.6))
    registry.mrc(NAME)
    assert counted["controller"] == 2 and len(_entries()) == 2
    registry.mrc(NAME, solver="SCS")  # the solver is part of the key
    assert counted["controller"] == 3


def test_the_turbine_data_are_part_of_the_key(tmp_path):
    from wtmrc.plant.turbines import load_turbine, to_toml

    t = load_turbine("nrel5mw")
    base = cache._key("controller", NAME, FORMULATION, t, "CLARABEL")
    assert base == cache._key("controller", NAME, FORMULATION, load_turbine("nrel5mw"), "CLARABEL")
    other = tmp_path / "t.toml"
    text = to_toml(t)
    assert f'title = "{t.title}"' in text
    other.write_text(text.replace(f'title = "{t.title}"', 'title = "a copy"', 1))
    assert cache._key("controller", NAME, FORMULATION, load_turbine(other), "CLARABEL") != base
    assert cache._key("controller", NAME, FORMULATION, None, "CLARABEL")["turbine"] == "default"


@pytest.mark.parametrize("damage", ["truncate", "flip", "garbage", "empty", "header"])
def test_a_corrupted_entry_is_recomputed_and_rewritten(counted, damage):
    registry.mrc(NAME)
    [path] = _entries()
    data = path.read_bytes()
    broken = {
        "truncate": data[: len(data) // 2],
        "flip": data[:-100] + bytes([data[-100] ^ 0xFF]) + data[-99:],
        "garbage": b"\x00\xff" * 500,
        "empty": b"",
        "header": data.replace(b'"sha256"', b'"sha257"', 1),
    }[damage]
    path.write_bytes(broken)
    assert registry.mrc(NAME).verified
    assert counted["controller"] == 2  # recomputed
    assert path.read_bytes() == data  # and rewritten
    registry.mrc(NAME)
    assert counted["controller"] == 2


def test_an_entry_that_fails_the_verifier_is_not_trusted(counted, real):
    # a well-formed entry (right key, right checksum) whose gains destabilise the loop: only the
    # numpy verifier can tell
    registry.mrc(NAME)
    [path] = _entries()
    key = cache._key("controller", NAME, FORMULATION, None, "CLARABEL")
    bad = dataclasses.replace(real["controller"], K=-np.asarray(real["controller"].K))
    cache._write(path, key, bad)
    assert cache._read(path, key) is not None  # readable ...
    got = registry.mrc(NAME)
    assert counted["controller"] == 2 and np.array_equal(got.K, real["controller"].K)  # ... but recomputed
    # the same for a design triple whose certificate X_c no longer fits its gains
    registry.designs(NAME)
    path = next(p for p in _entries() if p.name.startswith("designs-"))
    rotor, torque, comb = real["designs"]
    wrong = dataclasses.replace(rotor, gains=dataclasses.replace(rotor.gains, X_c=-rotor.gains.X_c))
    cache._write(path, cache._key("designs", FORMULATION, FORMULATION, None, "CLARABEL"), (wrong, torque, comb))
    registry.designs(NAME)
    assert counted["designs"] == 2


def test_a_stale_version_is_recomputed(counted, monkeypatch):
    from wtmrc import _version

    registry.mrc(NAME)
    [old] = _entries()
    monkeypatch.setattr(_version, "__version__", "999.0")
    registry.mrc(NAME)
    assert counted["controller"] == 2 and len(_entries()) == 2
    # an entry of the old version under the new name (a renamed or copied file): its stored key says stale
    new = next(p for p in _entries() if p != old)
    new.write_bytes(old.read_bytes())
    registry.mrc(NAME)
    assert counted["controller"] == 3 and new.read_bytes() != old.read_bytes()
    # a changed source file of the package is a new key too, whatever the version
    monkeypatch.setattr(cache, "_package_digest", lambda: "0" * 64)
    registry.mrc(NAME)
    assert counted["controller"] == 4


def test_the_environment_variable_turns_it_off(counted, monkeypatch):
    monkeypatch.setenv(cache.ENV_OFF, "1")
    assert not cache.enabled()
    registry.mrc(NAME)
    registry.mrc(NAME)
    assert counted["controller"] == 2 and _entries() == []
    monkeypatch.setenv(cache.ENV_OFF, "0")
    assert cache.enabled()


def test_the_flag_turns_it_off(counted, monkeypatch, tmp_path, capsys):
    from wtmrc.cli import main

    out = ["--json", str(tmp_path / "d.json")]
    assert main(["design", "--controller", NAME, "--no-cache"] + out) == 0
    assert counted["designs"] == 1 and _entries() == []
    assert main(["design", "--controller", NAME] + out) == 0
    assert main(["design", "--controller", NAME] + out) == 0
    assert counted["designs"] == 2 and len(_entries()) == 1
    assert "all verified: True" in capsys.readouterr().out
    # simulate builds its controller through registry.gains (kept per process: cleared here)
    monkeypatch.setattr(registry, "_TURBINE_GAINS", {})
    sim = ["simulate", "turbulent", "--controller", NAME, "--duration", "1", "--out", str(tmp_path / "s.csv")]
    assert main(sim + ["--no-cache"]) == 0
    assert counted["controller"] == 1 and len(_entries()) == 1
    monkeypatch.setattr(registry, "_TURBINE_GAINS", {})
    assert main(sim) == 0
    assert counted["controller"] == 2 and len(_entries()) == 2
    with cache.disabled():
        assert not cache.enabled()
    assert cache.enabled()


def test_an_unusable_cache_folder_never_fails(counted, monkeypatch, tmp_path):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    monkeypatch.setenv(cache.ENV_DIR, str(blocker / "cache"))
    assert registry.mrc(NAME).verified and registry.mrc(NAME).verified
    assert counted["controller"] == 2


def test_the_default_folder_is_the_users_cache_folder(monkeypatch):
    import platformdirs

    monkeypatch.delenv(cache.ENV_DIR, raising=False)
    assert str(cache.cache_dir()) == platformdirs.user_cache_dir("wtmrc", appauthor=False)


def test_a_real_entry_passes_the_verifier(real):
    # the checks on load accept what the synthesis produced (else the cache would never hit)
    assert cache._check_controller(real["controller"], NAME, None) is not None
    assert cache._check_designs(real["designs"], designs) is real["designs"]
    assert cache._check_controller(real["controller"], "mrc-2dof", None) is None  # another name


def test_a_controller_read_from_the_cache_imports_no_synthesis(real, tmp_path, monkeypatch):
    # start-up: a stored controller is verified again in numpy; neither the synthesis nor cvxpy is imported
    monkeypatch.delenv(cache.ENV_OFF, raising=False)
    monkeypatch.setenv(cache.ENV_DIR, str(tmp_path / "cache"))
    registry.mrc(NAME)  # stores it (computed in this process by the fixture's designs, or solved)
    code = ("import sys; from wtmrc.study import registry; registry.mrc(%r); "
            "print(sorted(m for m in ('cvxpy', 'wtmrc.design.synthesis', 'wtmrc.design.designs', "
            "'wtmrc.design.assembly') if m in sys.modules))" % NAME)
    env = {**os.environ, cache.ENV_DIR: str(tmp_path / "cache")}
    env.pop(cache.ENV_OFF, None)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True).stdout
    assert out.strip() == "[]"


def test_the_key_covers_every_subpackage_and_the_data():
    # A change to the plant (or to any other stage) changes a design as much as one to the
    # synthesis does: the digest is over all of wtmrc, not only over wtmrc/design.
    root, files = cache._package_files()
    names = {p.relative_to(root).as_posix() for p in files}
    assert root.name == "wtmrc"
    assert {"plant/turbine.py", "design/synthesis.py", "sim/kernel.py", "data/Cp_Ct_Cq.NREL5MW.txt"} <= names
    assert not any("__pycache__" in n for n in names)
