"""The settings of wtmrc._reproducible: what they set, that they reach the libraries, and the bits they fix.

The machines are emulated with the libraries' own switches: OpenBLAS's and
numpy's choice of code (``OPENBLAS_CORETYPE``, ``NPY_ENABLE_CPU_FEATURES``) and
glibc's view of the processor (``GLIBC_TUNABLES``). The first two are the very
variables the settings fix, so under the settings those machines run the same
code by construction; what is tested there is that the settings reach OpenBLAS
and numpy, and that without them the short run below sees the difference.
"""

from __future__ import annotations

import importlib.util
import os
import platform
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from wtmrc._reproducible import ENVIRONMENT, START_ENVIRONMENT, apply

ROOT = Path(__file__).resolve().parent.parent

#: Every variable the settings or the emulations use: removed from a child's environment first.
_VARIABLES = (*ENVIRONMENT, *START_ENVIRONMENT, "NPY_DISABLE_CPU_FEATURES", "OMP_NUM_THREADS")

#: A short run that reads OpenBLAS (the c_Q table), numpy's SIMD loops and libm (the turbulent wind): on a processor
#: with AVX-512 each of OPENBLAS_CORETYPE, NPY_ENABLE_CPU_FEATURES and glibc's FMA changes its bits; on one with AVX2
#: only (an AMD EPYC), glibc's FMA does.
_RUN = """
import sys
import numpy as np
from wtmrc.study.scenarios import turbulent
r = turbulent(12.0, seed=1, duration=60.0, controller="pi")
np.save(sys.argv[1], np.stack([r[c] for c in r.columns]))
"""

#: What OpenBLAS (numpy's and scipy's copies) and numpy chose, after wtmrc's command line started.
_CHOICES = """
import ctypes, json, os, sys
from wtmrc.cli import main
try:
    main(["--version"])
except SystemExit:
    pass
import numpy, scipy.linalg
from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__
cores = {}
for line in open("/proc/self/maps"):
    path = line.split()[-1]
    if "openblas" in os.path.basename(path) and path not in cores:
        lib = ctypes.CDLL(path)
        for prefix, suffix in (("scipy_openblas", "64_"), ("scipy_openblas", ""), ("openblas", "")):
            try:
                name = getattr(lib, prefix + "_get_corename" + suffix)
                threads = getattr(lib, prefix + "_get_num_threads" + suffix)
            except AttributeError:
                continue
            name.restype = ctypes.c_char_p
            cores[path] = [name().decode(), threads()]
            break
print(json.dumps({"cores": list(cores.values()), "dispatch": [f for f in __cpu_dispatch__ if __cpu_features__[f]]}))
"""


def _linux_x86_64_with(*flags):
    if sys.platform != "linux" or platform.machine() != "x86_64":
        return False
    have = next((line.split(":", 1)[1].split() for line in Path("/proc/cpuinfo").read_text().splitlines()
                 if line.startswith("flags")), [])
    return all(f in have for f in flags)


needs_avx2 = pytest.mark.skipif(not _linux_x86_64_with("avx2", "fma"),
                                reason="emulates an AVX2 machine: needs Linux on an x86-64 processor with AVX2 and FMA")


def _environment(**variables) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in _VARIABLES}
    env.update(PYTHONPATH=str(ROOT) + os.pathsep + env.get("PYTHONPATH", ""), OMP_NUM_THREADS="1", **variables)
    return env


def _one_cpu():
    os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})


def _runs(tmp_path, environments: dict, one_cpu=()) -> dict:
    """The short run in one child process per environment, side by side: name -> recorded columns.

    The children named in ``one_cpu`` see one CPU only (numba's, OpenBLAS's and Clarabel's thread counts).
    """
    procs = {}
    for name, env in environments.items():
        out = tmp_path / f"{name}.npy"
        procs[name] = (out, subprocess.Popen([sys.executable, "-c", _RUN, str(out)], env=env, cwd=tmp_path,
                                             stderr=subprocess.PIPE, text=True,
                                             preexec_fn=_one_cpu if name in one_cpu else None))
    results = {}
    for name, (out, proc) in procs.items():
        _, err = proc.communicate(timeout=300)
        assert proc.returncode == 0, f"{name}: {err}"
        results[name] = np.load(out)
    return results


# --------------------------------------------------------------------------------------
# apply
# --------------------------------------------------------------------------------------


def test_apply_sets_what_the_environment_lacks_and_keeps_what_it_has():
    env = {"OPENBLAS_CORETYPE": "Haswell", "OPENBLAS_NUM_THREADS": ""}
    assert apply(env, modules={}) == {"OPENBLAS_NUM_THREADS": "1", "NPY_ENABLE_CPU_FEATURES": "X86_V2"}
    assert env == {"OPENBLAS_CORETYPE": "Haswell", "OPENBLAS_NUM_THREADS": "1", "NPY_ENABLE_CPU_FEATURES": "X86_V2"}


def test_apply_leaves_numpy_alone_when_the_user_disabled_features():
    # numpy refuses to start with both NPY_ENABLE_CPU_FEATURES and NPY_DISABLE_CPU_FEATURES set
    env = {"NPY_DISABLE_CPU_FEATURES": "X86_V4"}
    assert "NPY_ENABLE_CPU_FEATURES" not in apply(env, modules={})
    assert "NPY_ENABLE_CPU_FEATURES" not in env and env["OPENBLAS_CORETYPE"] == "Nehalem"


def test_apply_sets_nothing_once_numpy_is_imported():
    env = {}
    assert apply(env, modules={"numpy": np}) == {} and env == {}


def test_dev_py_exports_the_same_settings():
    spec = importlib.util.spec_from_file_location("_dev_under_test", ROOT / "dev.py")
    dev = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(dev)
    wanted = {**ENVIRONMENT, **START_ENVIRONMENT}
    assert {k: dev.ENV_VARS.get(k) for k in wanted} == wanted


def test_the_kernel_is_compiled_without_fastmath():
    # fastmath lets LLVM reorder sums and fuse into FMA where the target has it: host-dependent bits
    from wtmrc.sim import kernel

    if not kernel.HAVE_NUMBA:
        pytest.skip("numba is not installed (or WTMRC_NO_JIT is set)")
    found = [v for v in vars(kernel.compiled()).values() if hasattr(v, "targetoptions")]
    assert len(found) > 20 and "run_batch" in {f.py_func.__name__ for f in found}
    assert [f.py_func.__name__ for f in found if f.targetoptions.get("fastmath")] == []


# --------------------------------------------------------------------------------------
# the libraries and the bits
# --------------------------------------------------------------------------------------


@pytest.mark.skipif(sys.platform != "linux" or platform.machine() != "x86_64", reason="Linux on x86-64 only")
def test_the_command_line_sets_openblas_and_numpy_before_they_load():
    import json

    out = subprocess.run([sys.executable, "-c", _CHOICES], env=_environment(), capture_output=True, text=True,
                         check=True, cwd=ROOT)
    choices = json.loads(out.stdout.splitlines()[-1])  # after the line of --version
    assert len(choices["cores"]) == 2, choices  # numpy's and scipy's copies
    assert choices["cores"] == [["Nehalem", 1], ["Nehalem", 1]]
    assert choices["dispatch"] == []  # numpy 2.4: baseline X86_V2 only, none of X86_V3, X86_V4, AVX512_*


@needs_avx2
def test_without_the_settings_the_short_run_sees_the_machine(tmp_path):
    # the host's own choices against all the settings: different bits on any processor with AVX2 and FMA, with
    # AVX-512 or without it (on an AMD EPYC without AVX-512 only libm's FMA code changes this run's bits; OpenBLAS's
    # Haswell kernels and numpy's X86_V3 loops give the Nehalem and X86_V2 bits there)
    runs = _runs(tmp_path, {"host": _environment(), "settings": _environment(**ENVIRONMENT, **START_ENVIRONMENT)})
    assert runs["host"].shape == runs["settings"].shape
    assert runs["host"].tobytes() != runs["settings"].tobytes()


@needs_avx2
def test_with_the_settings_the_short_run_has_the_same_bytes_on_an_older_machine(tmp_path):
    # the older machine: an x86-64 without FMA, AVX2 or AVX-512 as glibc sees it (libm, string functions), one CPU;
    # under OpenBLAS's and numpy's settings, not under the host's choices (those are the settings themselves)
    older = dict(ENVIRONMENT, GLIBC_TUNABLES="glibc.cpu.hwcaps=-FMA,-FMA4,-AVX,-AVX2,-AVX512F,-AVX512CD,-AVX512BW,"
                                             "-AVX512DQ,-AVX512VL,-ERMS,-BMI1,-BMI2")
    runs = _runs(tmp_path, {"host": _environment(**ENVIRONMENT, **START_ENVIRONMENT), "older": _environment(**older)},
                 one_cpu={"older"})
    assert runs["host"].shape == runs["older"].shape
    assert runs["host"].tobytes() == runs["older"].tobytes()
