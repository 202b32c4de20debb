"""The simulation loop compiled ahead of time: a library that loads without numba.

A process that simulates pays numba's import and the load of the kernel's cached
machine code, about 0.9 s on the 2-core machine, for a 100 s run that itself takes
0.02 s. So the loop of one batch (:func:`wtmrc.sim.kernel.run_batch`, with every
function it calls) is also compiled once by numba's ahead-of-time compiler
(``numba.pycc``) into a Python extension module (:func:`wtmrc.sim.kernel.library_run_batch`).
It is kept where numba keeps its cache of the same source: in the package's
``__pycache__`` folder (``wtmrc/sim/__pycache__/wtmrc_kernel-<stamp>/``), or under
``$NUMBA_CACHE_DIR`` when that is set, with a stamp of the kernel's source
(:func:`wtmrc.sim.kernel.source_stamp`), of the installed numba and llvmlite, of numpy's
version and of the Python (:func:`library_folder`). A later process imports it in about a
millisecond and never imports numba. Where neither folder can be written (a read-only
install without ``NUMBA_CACHE_DIR``) there is no library and the kernel runs through numba's JIT.

It is the same source as the numba kernel, lowered by the same LLVM, for the generic
x86-64 processor and without ``fastmath`` (as the JIT: see :mod:`wtmrc._reproducible`),
and gives the JIT's results bit for bit (``tests/test_aot.py`` compares both on the
built-in controller kinds). Like the JIT's loop it releases the GIL while it runs, so the
threads of a Monte Carlo, or of :func:`wtmrc.sim.simulate_batch` with ``threads > 1``,
integrate at once.

Building takes about 25 s on one core with numba's cache empty (15 s with it filled),
once after an install or a change, and says so on stderr (the commands' cold-start line,
``wtmrc.commands._cold_start``, which starts it in a process of its own at once so that
it runs beside the design of the command's controller; :func:`building` tells a process that
the build is under way, and ``wtmrc simulate`` then runs its short batch as Python instead of
waiting for it: :func:`wtmrc.sim.simulate_batch`'s ``while_building="python"``). It needs a C compiler and
setuptools, which ``numba.pycc`` uses to link the module. Where they are missing the
build's error is kept in the folder (:data:`FAILED`, so that it is not tried again by every
process) and the kernel runs through numba's JIT, with the same results; delete the folder
to try again. Like numba's cache, the library is not the design cache: ``WTMRC_NO_CACHE``
and ``WTMRC_CACHE_DIR`` leave it alone.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib.machinery
import importlib.util
import logging
import os
import shutil
import sys
import tempfile
import warnings
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from wtmrc._io import process_runs


__all__ = ["MODULE_NAME", "FAILED", "BUILDER", "library_folder", "load", "build", "start_build", "building", "loaded"]

#: The extension module's name; its file is this name with the interpreter's extension suffix.
MODULE_NAME = "wtmrc_kernel"
#: What a failed build leaves in its folder (the error), so that later processes go straight to the JIT.
FAILED = "failed.txt"
#: Where :func:`start_build` notes the process it started (its PID), until that process has taken the build's lock.
BUILDER = "builder.pid"


def _package_stamp(name: str) -> bytes:
    """Where ``name`` is installed, and its version file's size and time: changes with an upgrade."""
    spec = importlib.util.find_spec(name)
    if spec is None or spec.origin is None:
        return b""
    folder = os.path.dirname(spec.origin)
    parts = [folder]
    for file in ("__init__.py", "_version.py"):
        with contextlib.suppress(OSError):
            st = os.stat(os.path.join(folder, file))
            parts.append(f"{file}:{st.st_size}:{st.st_mtime_ns}")
    return "|".join(parts).encode()


def library_folder(source_stamp: str, source_folder) -> Path | None:
    """The folder of the library of the source ``source_stamp`` for this numba, numpy and Python; ``None``
    where there is none to write (see the module's docstring).

    Beside numba's cache of the same source: under ``$NUMBA_CACHE_DIR`` when that is set, else in the
    ``__pycache__`` folder of ``source_folder`` (the package's), if it can be written.
    """
    base = os.environ.get("NUMBA_CACHE_DIR", "").strip()
    if base:
        base = Path(base)
    else:
        base = Path(source_folder) / "__pycache__"
        if not os.access(base if base.is_dir() else base.parent, os.W_OK):
            return None
    h = hashlib.sha256(source_stamp.encode())
    for part in (_package_stamp("numba"), _package_stamp("llvmlite"), np.__version__.encode(), sys.version.encode(),
                 sys.implementation.cache_tag.encode(), os.uname().machine.encode()):
        h.update(b"\0" + part)
    return base / f"{MODULE_NAME}-{h.hexdigest()[:24]}"


def _library_file(folder: Path) -> Path:
    return folder / (MODULE_NAME + importlib.machinery.EXTENSION_SUFFIXES[0])


def load(folder: Path):
    """The built library's module, or ``None`` if ``folder`` holds none."""
    path = _library_file(folder)
    if not path.is_file():
        return None
    spec = importlib.util.spec_from_file_location(MODULE_NAME, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def build(folder: Path, exports, logger: str) -> Path:
    """Compile the library into ``folder`` and return its file.

    ``exports()`` gives the functions, ``{name: (Python function, numba signature)}``
    (called only when a build is needed: it imports numba). Concurrent builds of one
    folder wait for each other (a file lock); the file appears whole or not at all; a
    failure is kept in :data:`FAILED`. Says what it does on the logger named ``logger``.

    Raises
    ------
    RuntimeError
        If numba is not available, or numba.pycc cannot compile or link the module (the
        reason in the message; a C compiler and setuptools are needed).
    """
    folder = Path(folder)
    target = _library_file(folder)
    folder.mkdir(parents=True, exist_ok=True)
    with _locked(folder / "lock"):
        if target.is_file():
            return target
        if (folder / FAILED).is_file():
            raise RuntimeError((folder / FAILED).read_text(encoding="utf-8").strip())
        logging.getLogger(logger).info(_COMPILING, folder)
        try:
            _compile(target, exports())
        except Exception as exc:
            message = f"could not build the kernel's library in {folder}: {type(exc).__name__}: {exc}"
            with contextlib.suppress(OSError):
                (folder / FAILED).write_text(message + "\n", encoding="utf-8")
            raise RuntimeError(message) from exc
    return target


#: The line a build says (with its folder).
_COMPILING = "compiling the simulation kernel into a library (about 25 s, once after an install or a change; kept in %s)"


def _compile(target: Path, exports: dict) -> None:
    """numba.pycc's build of ``exports`` into the extension module ``target`` (through a scratch folder beside it)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # pycc's pending deprecation and setuptools' notes
        from numba.pycc import CC
        from numba.pycc import compiler as pycc_compiler

        class ReleasedFlags(pycc_compiler.Flags):
            """The compile flags numba.pycc uses, with the GIL released while the loop runs (as the JIT's)."""

            def __init__(self, *args, **kwargs):
                super().__init__(*args, **kwargs)
                self.release_gil = True

        class OverlappedCC(CC):
            """numba.pycc's module builder, with its C helpers compiled by gcc in a thread of their own while numba
            and LLVM compile the Python (the helpers do not depend on it: 4.8 s of gcc that a second core absorbs)."""

            def _compile_object_files(self, build_dir):
                with ThreadPoolExecutor(1) as pool:
                    helpers = pool.submit(CC._compile_mixins, self, tempfile.mkdtemp(dir=build_dir))
                    objects, exports = super()._compile_object_files(build_dir)
                    self._helper_objects = helpers.result()
                return objects, exports

            def _compile_mixins(self, build_dir):
                return self._helper_objects

        work = Path(tempfile.mkdtemp(prefix="build-", dir=target.parent))
        try:
            cc = OverlappedCC(MODULE_NAME)
            cc.output_dir = str(work)
            cc.target_cpu = "generic"
            for name, (function, signature) in exports.items():
                cc.export(name, signature)(function)
            # numba.pycc builds its Flags() itself: its module's name for the class is swapped for the
            # duration of the compile (the threads of a Monte Carlo then integrate at once)
            with contextlib.redirect_stdout(sys.stderr), _swapped(pycc_compiler, "Flags", ReleasedFlags):
                cc.compile()
            built = work / target.name
            if not built.is_file():
                raise RuntimeError(f"numba.pycc wrote no {target.name}")
            os.replace(built, target)
        finally:
            shutil.rmtree(work, ignore_errors=True)


@contextlib.contextmanager
def _swapped(module, name: str, value):
    """``module.name`` is ``value`` within the block."""
    saved = getattr(module, name)
    setattr(module, name, value)
    try:
        yield
    finally:
        setattr(module, name, saved)


@contextlib.contextmanager
def _locked(path: Path):
    """An exclusive lock on ``path`` within the block (where the platform has ``fcntl``)."""
    with open(path, "a+b") as fh:
        try:
            import fcntl
        except ImportError:  # pragma: no cover - not Linux or macOS
            yield
            return
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


def start_build(folder: Path, module: str, function: str, logger: str) -> bool:
    """Start ``module.function(folder)`` (a :func:`build`) in a process of its own if ``folder`` holds no
    library yet (nor a failure); return whether one was started.

    A command that will simulate calls this first: on a fresh install the build then runs
    on the second core while the command designs its controller, and the first simulation
    waits for it (:func:`build`'s lock) instead of building after the design. Says so on
    the logger named ``logger``.
    """
    folder = Path(folder)
    if _library_file(folder).is_file() or (folder / FAILED).is_file():
        return False
    with contextlib.suppress(OSError):
        folder.mkdir(parents=True, exist_ok=True)
        logging.getLogger(logger).info(_COMPILING, folder)
        code = f"import sys; from {module} import {function}; {function}(sys.argv[1])"
        # a process of its own session, its output to /dev/null, nobody waiting for it (posix_spawn: no Popen
        # object left to warn that it still runs; a command that ends first leaves it to finish)
        quiet = [(os.POSIX_SPAWN_OPEN, fd, os.devnull, os.O_RDWR, 0) for fd in (0, 1, 2)]
        pid = os.posix_spawn(sys.executable, [sys.executable, "-P", "-c", code, str(folder)], os.environ,
                             file_actions=quiet, setsid=True)
        (folder / BUILDER).write_text(f"{pid}\n", encoding="ascii")
        return True
    return False


def building(folder: Path) -> bool:
    """Whether the library of ``folder`` is being built right now, by another process or thread.

    True while ``folder`` holds neither the library nor a failure and either the build's lock is
    held (:func:`build`) or the process :func:`start_build` started still runs (it takes the lock
    a moment after it starts). A process that asks the library then waits for that build.
    """
    folder = Path(folder)
    if _library_file(folder).is_file() or (folder / FAILED).is_file():
        return False
    return _lock_held(folder / "lock") or _builder_runs(folder / BUILDER)


def _lock_held(path: Path) -> bool:
    """Whether another open file holds the exclusive lock on ``path`` (False where there is no ``fcntl``)."""
    try:
        import fcntl
        with open(path, "rb") as fh:
            try:
                fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                return True
            fcntl.flock(fh, fcntl.LOCK_UN)
    except (ImportError, OSError):  # no lock file yet, or no fcntl
        pass
    return False


def _builder_runs(path: Path) -> bool:
    """Whether the process whose PID ``path`` holds still runs (a child of this process that has ended is reaped)."""
    try:
        pid = int(path.read_text(encoding="ascii"))
    except (OSError, ValueError):
        return False
    try:
        return os.waitpid(pid, os.WNOHANG) == (0, 0)
    except ChildProcessError:  # not this process's child: started by another command
        return process_runs(pid)


def loaded(folder: Path, exports, logger: str):
    """The library's module in ``folder``, built first if needed (:func:`build`); ``None`` if it cannot be built.

    A build that fails says why on the logger named ``logger`` (a warning) and leaves its
    reason in :data:`FAILED`; a folder with that file is not built again.
    """
    with contextlib.suppress(OSError, ImportError):
        module = load(folder)
        if module is not None:
            return module
    try:
        return load(build(folder, exports, logger).parent)
    except (RuntimeError, OSError, ImportError) as exc:
        logging.getLogger(logger).warning("%s; the kernel runs through numba's JIT", exc)
        return None
