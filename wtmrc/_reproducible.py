"""The settings under which wtmrc computes the same bits on every x86-64 machine.

Three libraries under wtmrc choose their floating-point code by the processor
they run on, and the choices differ in the last bit of a result. A long
simulation amplifies a last bit into a visible change: without these settings
a figure of the book differs between two machines even though every package
version is the same. Measured on the book's scenarios and designs (the results
compared bit for bit, machines emulated with the libraries' own switches):

=====================  ==============================================  ============================================
library                what it chooses by the processor                what changes without the setting
=====================  ==============================================  ============================================
OpenBLAS (numpy's,     its kernels: Prescott, Nehalem, Sandybridge,    every LMI synthesis (Clarabel calls scipy's
scipy's and SCS's      Haswell, SkylakeX, ...                          LAPACK) and the c_Q table's coefficients, so
copies)                                                                every controller's gains and every run
numpy (2.4)            float64 ``exp``, ``log``, ``power``, ``tan``,    wind fields and scenario inputs, so the runs;
                       ``arctan``, ... take SVML code on AVX-512       the gains do not change
                       (``X86_V4``); ``tanh`` and the FFT differ
                       on AVX2 (``X86_V3``)
glibc's libm           FMA variants of ``sin``, ``cos``, ``exp``,      turbulent wind fields, on a processor
                       ``log``, ``pow``, ... where the processor has    without FMA (older than about 2013, some
                       FMA                                             Pentium, Celeron and Atom models)
=====================  ==============================================  ============================================

Two other suspects change nothing. The simulation kernel (:mod:`wtmrc.sim.kernel`)
gives the same bits compiled by numba for an AVX-512 host (LLVM's ``znver4``),
for ``haswell`` and for ``generic`` x86-64: it is compiled without ``fastmath``, so LLVM neither
reorders its arithmetic nor fuses it into FMA on any target (``NUMBA_CPU_NAME``
needs no setting). OpenBLAS gives the same bits on one thread as on two for the
problem sizes here; it runs on one all the same.

The settings, as environment variables (:data:`ENVIRONMENT`, read by each
library when it loads, so before numpy is imported):

``OPENBLAS_CORETYPE=Nehalem``
    OpenBLAS's SSE kernels on every machine. OpenBLAS does not check a forced
    core type against the processor (a missing instruction would crash), so it
    must be one that every machine can run: these kernels need no more than
    x86-64-v2 (SSE4.2), which numpy 2.4's wheels need anyway.
``OPENBLAS_NUM_THREADS=1``
    One thread: the problems are small (no time lost) and a threaded sum is
    split by the number of threads.
``NPY_ENABLE_CPU_FEATURES=X86_V2``
    numpy's baseline loops only (x86-64-v2, compiled into the wheel): no
    dispatch to its AVX2 or AVX-512 loops. numpy refuses to start when both
    ``NPY_ENABLE_CPU_FEATURES`` and ``NPY_DISABLE_CPU_FEATURES`` are set, so a
    user's ``NPY_DISABLE_CPU_FEATURES`` is left alone.

and one that only the dynamic loader reads, when a process starts
(:data:`START_ENVIRONMENT`):

``GLIBC_TUNABLES=glibc.cpu.hwcaps=-FMA,-FMA4``
    libm's code without FMA on every machine, as a processor without FMA runs it.

The command line (:func:`wtmrc.cli.main`) applies :data:`ENVIRONMENT` with
:func:`apply` before anything imports numpy; the processes it starts (the
Monte Carlo's workers) inherit it. A variable already set in the environment is
kept: setting, say, ``OPENBLAS_CORETYPE`` yourself chooses other bits. It does
not set ``GLIBC_TUNABLES``: set in a running process it would reach the
workers but not the process itself. ``dev.py`` exports all four to the book
build and the tests. A script of your own gets the book's bits when run as::

    OPENBLAS_CORETYPE=Nehalem OPENBLAS_NUM_THREADS=1 NPY_ENABLE_CPU_FEATURES=X86_V2 \\
    GLIBC_TUNABLES=glibc.cpu.hwcaps=-FMA,-FMA4 python script.py

The bits still depend on the versions of the packages (``environment.txt``
pins them), on the C library (another glibc release may round a libm function
differently; other systems have other libms) and, for the feature names above,
on numpy 2.4.
"""

from __future__ import annotations

import os
import sys
from typing import Mapping, MutableMapping

__all__ = ["ENVIRONMENT", "START_ENVIRONMENT", "apply"]

#: Variables read by OpenBLAS and numpy when they load (see the module's docstring).
ENVIRONMENT: Mapping[str, str] = {
    "OPENBLAS_CORETYPE": "Nehalem",
    "OPENBLAS_NUM_THREADS": "1",
    "NPY_ENABLE_CPU_FEATURES": "X86_V2",
}

#: Variables read only when a process starts (by glibc's dynamic loader).
START_ENVIRONMENT: Mapping[str, str] = {
    "GLIBC_TUNABLES": "glibc.cpu.hwcaps=-FMA,-FMA4",
}

#: A variable of :data:`ENVIRONMENT` -> the user's variable that rules it out (numpy accepts only one of the two).
_EXCLUDED_BY = {"NPY_ENABLE_CPU_FEATURES": "NPY_DISABLE_CPU_FEATURES"}


def apply(environ: MutableMapping[str, str] | None = None, modules: Mapping | None = None) -> dict[str, str]:
    """Set :data:`ENVIRONMENT`'s variables that ``environ`` lacks, if numpy is not imported yet.

    Parameters
    ----------
    environ : mutable mapping, optional
        Default :data:`os.environ`.
    modules : mapping, optional
        The imported modules; default :data:`sys.modules`. Once ``"numpy"`` is
        among them nothing is set: OpenBLAS and numpy have read their settings,
        and only some of them would still take effect (scipy's OpenBLAS loads later).

    Returns
    -------
    dict
        The variables set (name -> value); empty when nothing was.
    """
    environ = os.environ if environ is None else environ
    if "numpy" in (sys.modules if modules is None else modules):
        return {}
    wanted = {}
    for name, value in ENVIRONMENT.items():
        rival = _EXCLUDED_BY.get(name)
        if not environ.get(name) and not (rival and environ.get(rival)):
            wanted[name] = value
    environ.update(wanted)
    return wanted
