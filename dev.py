#!/usr/bin/env python3
"""Developer entry point of wtmrc: install, build the book, run the tests.

Standard library only; needs Python 3.11.0 or newer (checked first)::

    python3 dev.py env            # create .venv, install environment.txt and the package
    python3 dev.py book           # env, then execute every chapter and build the HTML book
    python3 dev.py test [ARGS]    # env, then unit tests + every chapter under nbval;
                                  # ARGS go to pytest (e.g. -k turbine, -x)
    python3 dev.py chapter NAME   # env, then re-execute book/NAME.md alone and regenerate
                                  # its figures in figures/ (e.g. NAME = results_frt)
    python3 dev.py openfast       # build OpenFAST 5.0.0 and TurbSim once per machine (the
                                  # aeroelastic plant of wtmrc.sim.openfast; book, test and
                                  # chapter openfast run this first: a no-op once built)

``env`` creates ``.venv`` in the repository if it is missing, then runs
``pip install --no-deps -r environment.txt`` (fully pinned: every package is
listed, so pip resolves nothing; ``--no-deps`` keeps the declared dependencies
of ``rosco``, about 1.4 GB that loading its library does not need, out) and
``pip install --no-deps -e .``. It skips both when the stamp file
``.venv/wtmrc-install.sha256`` holds the sha256 of environment.txt and
pyproject.toml as last installed; a changed environment.txt recreates .venv,
a changed pyproject.toml only reinstalls the package.

``book`` runs ``jupyter-book build . --all -W -n --keep-going``: every chapter
is executed (``execute_notebooks: force`` in _config.yml, and ``--all`` so that
Sphinx does not skip chapters whose source did not change), figures/ is
regenerated, and a cell that raises fails the build. One exception saves the
second execution of a chapter: when ``test`` has just executed the chapters on
the very same sources (the digest of :data:`SOURCES` it recorded in
``_build/nbval/sources.sha256`` equals the digest now), ``book`` builds from
those executions instead: each chapter that passed under nbval goes into a
jupyter-cache (``_build/jupyter_cache``), its figures are copied from
``_build/nbval/figures`` into figures/, and the build runs with
``execute_notebooks: cache`` (a derived ``_build/_config.cached.yml``), which
executes only the chapters not in the cache. Prints the path of the HTML on
success; exits with the build's status.

``test`` converts every chapter named in _toc.yml (``book/*.md``, MyST
notebooks) with jupytext into ``_build/nbval/book/*.ipynb`` (so a chapter's
``../figures`` lands in ``_build/nbval/figures``, not in the committed
figures/), then runs one pytest over ``tests`` and those notebooks with
``--nbval-lax --nbval-current-env``, in parallel (pytest-xdist, one worker
per core up to :data:`MAX_TEST_WORKERS`, ``--dist loadfile`` so that a
chapter's cells run in order in one kernel; ``ARGS`` such as ``-n 0`` come
last and override; the 25 slowest are listed at the end). The plugin ``tests/chapter_record.py`` keeps each chapter
that passed as executed, for ``book``. Exits with pytest's status.

``chapter NAME`` executes one chapter (jupytext to read it, nbclient to run it,
in ``book/`` so that its ``../figures`` is the repository's figures/), writes the
executed notebook to ``_build/chapters/NAME.ipynb`` and lists the figures of
the registry (``wtmrc.report``) that the chapter wrote, saying which
changed. Exits 2 for a name that is not a chapter of _toc.yml.

Before ``test``, before ``book`` when it executes the chapters, and before ``chapter openfast``,
:func:`openfast_cases` runs ``wtmrc.report.openfast_comparison.openfast_cases()`` in its own process: every
OpenFAST case of the chapter "Tower and blades" (without their 3-DOF twins, which the chapter computes),
read from OpenFAST's result cache or, the first time on a machine, run and stored there (about 45 to 60
minutes on two cores), so that no chapter cell waits for OpenFAST beyond its timeout (:data:`CELL_TIMEOUT`,
the book's 600 s).

``openfast`` builds OpenFAST 5.0.0 and TurbSim from their source release into
``$XDG_CACHE_HOME/wtmrc/openfast-5.0.0`` (default ``~/.cache/wtmrc/openfast-5.0.0``,
platformdirs' cache folder of wtmrc on Linux): the tarball is unpacked into ``src/``,
configured in ``build/`` with exactly :data:`OPENFAST_CMAKE_FLAGS` and built with
``make -j2 openfast turbsim`` (logs ``cmake.log``, ``make.log``; about 40 minutes on two
cores), the two executables are copied to ``bin/`` and the stamp ``build.json`` records the
version, the tarball's sha256 and the flags. With the stamp and ``bin/`` in place it does
nothing; a finished ``build/`` with the same flags is installed without a rebuild. The
tarball is ``../shared/openfast/openfast-5.0.0-src-trimmed.tar.gz`` (checked against its
sha256) or, where that is missing, OpenFAST's published release saved as
``openfast-5.0.0.tar.gz`` in the cache folder. It needs gfortran, CMake, make and
LAPACK/OpenBLAS (exit 2 naming the apt-get line when one is missing) and no ``.venv``.

All export MPLBACKEND=Agg, PYTHONHASHSEED=0, OMP_NUM_THREADS=1,
WTMRC_CACHE_DIR=_build/design_cache (a design cache of the run's own, emptied
when ``test``, ``book`` or ``chapter`` starts: every controller is synthesised
afresh, once per run, and then shared by the chapters, the tests and the
commands they start, each verified again when it is loaded) and the
settings that make the floating point the same on every x86-64 processor
(OPENBLAS_CORETYPE=Nehalem, OPENBLAS_NUM_THREADS=1, NPY_ENABLE_CPU_FEATURES=X86_V2,
GLIBC_TUNABLES=glibc.cpu.hwcaps=-FMA,-FMA4; why: wtmrc/_reproducible.py) to every
child process, and put .venv's bin folder first on PATH. The chapters' figures
do not depend on the kernel's backend: each is saved to figures/ and shown on
its page by a ``{figure}`` directive.
"""

from __future__ import annotations

import sys

#: Oldest Python the project supports (README, pyproject.toml's requires-python).
MIN_PYTHON = (3, 11, 0)

if sys.version_info < MIN_PYTHON:
    sys.exit(f"dev.py: wtmrc needs Python {'.'.join(map(str, MIN_PYTHON))} or newer; this is Python "
             f"{sys.version.split()[0]} ({sys.executable}). Run dev.py with a newer interpreter, "
             "e.g. `python3.11 dev.py book`.")

import hashlib  # noqa: E402
import os  # noqa: E402
import shutil  # noqa: E402
import subprocess  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

ROOT = Path(__file__).resolve().parent
VENV = ROOT / ".venv"
BIN = VENV / ("Scripts" if os.name == "nt" else "bin")
PYTHON = BIN / ("python.exe" if os.name == "nt" else "python")
STAMP = VENV / "wtmrc-install.sha256"
NBVAL_DIR = ROOT / "_build" / "nbval"
# WTMRC_CACHE_DIR: the book and the tests synthesise every controller afresh, into a design cache of their
# own that _export_env() empties when they start (wtmrc/design/cache.py; the tests' conftest.py uses
# the cache only when it is this folder).
# OPENBLAS_*, NPY_ENABLE_CPU_FEATURES, GLIBC_TUNABLES: the same floating-point code on every x86-64 machine,
# so figures/ has the same bytes wherever the book is built (wtmrc/_reproducible.py says why; a test keeps
# the two lists equal).
DESIGN_CACHE_DIR = ROOT / "_build" / "design_cache"
ENV_VARS = {"MPLBACKEND": "Agg", "PYTHONHASHSEED": "0", "OMP_NUM_THREADS": "1",
            "WTMRC_NO_CACHE": "0", "WTMRC_CACHE_DIR": str(DESIGN_CACHE_DIR),
            "OPENBLAS_CORETYPE": "Nehalem", "OPENBLAS_NUM_THREADS": "1", "NPY_ENABLE_CPU_FEATURES": "X86_V2",
            "GLIBC_TUNABLES": "glibc.cpu.hwcaps=-FMA,-FMA4"}
PIP = ["-m", "pip", "--disable-pip-version-check", "--no-input"]
#: What an execution of the chapters depends on (files and folders of the repository; caches
#: such as __pycache__ left out): the chapters that ``test`` executed serve ``book`` only when the
#: digest of these is unchanged.
SOURCES = ("wtmrc", "book", "_ext", "_config.yml", "_toc.yml", "environment.txt", "pyproject.toml", "dev.py")
EXECUTED_DIR = NBVAL_DIR / "executed"
DIGEST_FILE = NBVAL_DIR / "sources.sha256"
CACHE_DIR = ROOT / "_build" / "jupyter_cache"
CACHED_CONFIG = ROOT / "_build" / "_config.cached.yml"
#: Seconds a chapter's cell may run under nbval before it counts as hung: the book's 600 s
#: (_config.yml) doubled, since the chapters share the cores with the other tests there.
CELL_TIMEOUT = 1200
#: Most pytest-xdist workers ``test`` starts (one per core up to this).
MAX_TEST_WORKERS = 4

# Runs inside .venv (which has PyYAML and jupytext): lists the files of _toc.yml
# and converts each chapter to an .ipynb below _build/nbval, mirroring its path.
_CONVERT = r"""
import shutil, sys
from pathlib import Path
import jupytext, yaml

root, out = Path(sys.argv[1]), Path(sys.argv[2])
toc = yaml.safe_load((root / "_toc.yml").read_text(encoding="utf-8"))
names = []
def walk(node):
    if isinstance(node, dict):
        for key, value in node.items():
            if key in ("root", "file") and isinstance(value, str):
                names.append(value)
            else:
                walk(value)
    elif isinstance(node, list):
        for item in node:
            walk(item)
walk(toc)
for name in names:
    stem = root / name
    src = stem if stem.suffix in (".md", ".ipynb") else None
    if src is None:
        found = [p for p in (stem.with_suffix(".md"), stem.with_suffix(".ipynb")) if p.is_file()]
        if not found:
            sys.exit(f"dev.py: _toc.yml names {name!r} but neither {name}.md nor {name}.ipynb exists")
        src = found[0]
    dst = (out / src.relative_to(root)).with_suffix(".ipynb")
    dst.parent.mkdir(parents=True, exist_ok=True)
    if src.suffix == ".ipynb":
        shutil.copyfile(src, dst)
    else:
        jupytext.write(jupytext.read(src), dst, fmt="ipynb")
    print(f"  {src.relative_to(root)} -> {dst.relative_to(root)}")
"""


# Runs inside .venv: executes one MyST chapter with nbclient (as the book build does) in the
# folder given, and writes the executed notebook.
_EXECUTE = r"""
import sys
import jupytext, nbclient, nbformat
src, out, cwd = sys.argv[1:4]
nb = jupytext.read(src)
try:
    nbclient.NotebookClient(nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": cwd}}).execute()
finally:
    nbformat.write(nb, out)
"""


# Runs inside .venv: puts the chapters that nbval executed (and recorded) into a fresh
# jupyter-cache, copies their figures into figures/ and writes the config that builds from it.
_SEED = r"""
import shutil, sys
from pathlib import Path
import nbformat, yaml
from jupyter_cache import get_cache
from jupyter_cache.base import CacheBundleIn
from wtmrc.report.figures import FIGURES

root, executed, cache_dir, figures_src, config_out = map(Path, sys.argv[1:6])
shutil.rmtree(cache_dir, ignore_errors=True)
cache = get_cache(str(cache_dir))
seeded, missing = [], []
for path in sorted((executed / "book").glob("*.ipynb")):
    name = path.stem
    files = [f.file for f in FIGURES if f.chapter == name]
    if not (root / "book" / f"{name}.md").is_file() or any(not (figures_src / f).is_file() for f in files):
        missing.append(name)
        continue
    nb = nbformat.read(path, as_version=4)
    cache.cache_notebook_bundle(CacheBundleIn(nb, str(root / "book" / f"{name}.md")),
                                check_validity=False, overwrite=True)
    for f in files:
        src, dst = figures_src / f, root / "figures" / f
        if not dst.is_file() or dst.read_bytes() != src.read_bytes():
            shutil.copyfile(src, dst)
    seeded.append(name)
config = yaml.safe_load((root / "_config.yml").read_text(encoding="utf-8"))
config["execute"]["execute_notebooks"] = "cache"
config["execute"]["cache"] = str(cache_dir)
local = config.get("sphinx", {}).get("local_extensions") or {}
for ext, path in local.items():  # jupyter-book resolves these against the config file's folder
    local[ext] = str((root / path).resolve())
config_out.write_text(yaml.safe_dump(config, sort_keys=False), encoding="utf-8")
print(f"dev.py: {len(seeded)} chapters from the test run: {' '.join(seeded)}")
if missing:
    print(f"dev.py: executed again (a figure missing from the test run): {' '.join(missing)}")
"""


def _say(message: str) -> None:
    print(f"dev.py: {message}", flush=True)


def _run(cmd: list[str | Path]) -> int:
    return subprocess.call([str(c) for c in cmd], cwd=ROOT)


def ensure_env() -> int:
    """Create .venv if missing and install the pinned stack plus the package.

    The stamp holds one line per file, ``<sha256>  environment.txt`` and
    ``<sha256>  pyproject.toml``. When environment.txt changed, .venv is
    recreated from scratch (so that no unpinned leftovers survive); when only
    pyproject.toml changed, only the package is reinstalled.
    """
    want = {name: _file_sha256(ROOT / name) for name in ("environment.txt", "pyproject.toml")}
    have = {}
    if PYTHON.exists() and STAMP.exists():
        for line in STAMP.read_text().splitlines():
            digest, _, name = line.partition("  ")
            have[name] = digest
    if have == want:
        _say(f"environment up to date ({VENV.name}, stamp {STAMP.name})")
        return 0
    start = time.monotonic()
    if have.get("environment.txt") != want["environment.txt"]:
        _say(f"creating {VENV} with {sys.executable} (Python {sys.version.split()[0]})")
        status = _run([sys.executable, "-m", "venv", "--clear", VENV])
        if status:
            return status
        _say("pip install --no-deps -r environment.txt (quiet; errors are shown)")
        status = _run([PYTHON, *PIP, "install", "-q", "--no-deps", "-r", "environment.txt"])
        if status:
            _say(f"pip install --no-deps -r environment.txt failed (exit {status})")
            return status
    _say("pip install --no-deps -e .")
    status = _run([PYTHON, *PIP, "install", "-q", "--no-deps", "-e", "."])
    if status:
        _say(f"pip install --no-deps -e . failed (exit {status})")
        return status
    STAMP.write_text("".join(f"{digest}  {name}\n" for name, digest in want.items()))
    _say(f"install took {time.monotonic() - start:.1f} s")
    return 0


def source_digest() -> str:
    """sha256 over the paths and bytes of the files of :data:`SOURCES` (sorted; caches left out)."""
    digest = hashlib.sha256()
    for name in SOURCES:
        path = ROOT / name
        files = [path] if path.is_file() else sorted(
            p for p in path.rglob("*")
            if p.is_file() and "__pycache__" not in p.parts and not p.name.endswith((".pyc", ".nbi", ".nbc"))
        )
        for file in files:
            digest.update(file.relative_to(ROOT).as_posix().encode() + b"\0")
            digest.update(file.read_bytes() + b"\0")
    return digest.hexdigest()


def _export_env() -> None:
    os.environ.update(ENV_VARS)
    shutil.rmtree(DESIGN_CACHE_DIR, ignore_errors=True)  # every run synthesises its controllers afresh
    os.environ["VIRTUAL_ENV"] = str(VENV)
    os.environ["PATH"] = str(BIN) + os.pathsep + os.environ.get("PATH", "")


#: Runs inside .venv: every OpenFAST case of the chapter "Tower and blades", read from its result cache or
#: run once and stored there (wtmrc.report.openfast_comparison.openfast_cases).
_OPENFAST_CASES = "from wtmrc.report.openfast_comparison import openfast_cases; openfast_cases()"


def openfast_cases() -> int:
    """Fill the OpenFAST result cache with the chapter's cases before any chapter runs (outside a cell timeout:
    a first run on a machine takes 45 to 60 minutes on two cores; later ones read the cache in seconds)."""
    start = time.monotonic()
    _say("the OpenFAST cases of the chapter 'Tower and blades' (read from ~/.cache/wtmrc/openfast-5.0.0/runs; "
         "the first time on a machine they run: about 45 to 60 minutes on two cores)")
    status = _run([PYTHON, "-c", _OPENFAST_CASES])
    _say(f"OpenFAST cases took {time.monotonic() - start:.1f} s (exit {status})")
    return status


def book() -> int:
    """Build the HTML book, executing every chapter that the last test run did not execute on these sources."""
    _export_env()
    start = time.monotonic()
    config = []
    recorded = DIGEST_FILE.is_file() and DIGEST_FILE.read_text().strip() == source_digest()
    if recorded and any((EXECUTED_DIR / "book").glob("*.ipynb")):
        status = _run([PYTHON, "-c", _SEED, ROOT, EXECUTED_DIR, CACHE_DIR, NBVAL_DIR / "figures", CACHED_CONFIG])
        if status:
            return status
        config = ["--config", CACHED_CONFIG]
    else:
        _say("executing every chapter (no test run on these sources to build from)")
        status = openfast_cases()
        if status:
            return status
    status = _run([BIN / "jupyter-book", "build", ".", "--all", "-W", "-n", "--keep-going", *config])
    index = ROOT / "_build" / "html" / "index.html"
    _say(f"book build took {time.monotonic() - start:.1f} s (exit {status})")
    if status == 0:
        print(index)
    else:
        _say("book build FAILED")
    return status


def test(pytest_args: list[str]) -> int:
    """Run the unit tests and every chapter of _toc.yml under nbval."""
    _export_env()
    start = time.monotonic()
    shutil.rmtree(NBVAL_DIR, ignore_errors=True)
    _say(f"converting the chapters of _toc.yml into {NBVAL_DIR.relative_to(ROOT)}")
    status = _run([PYTHON, "-c", _CONVERT, ROOT, NBVAL_DIR]) or openfast_cases()
    if status:
        return status
    digest = source_digest()
    workers = min(os.cpu_count() or 1, MAX_TEST_WORKERS)
    status = _run([
        PYTHON, "-m", "pytest", NBVAL_DIR / "book", "tests",
        "--nbval-lax", "--nbval-current-env", f"--nbval-cell-timeout={CELL_TIMEOUT}",
        "-p", "no:cacheprovider", "-p", "tests.chapter_record", "-n", str(workers), "--dist", "loadfile",
        "--durations=25",
        *pytest_args,
    ])
    if source_digest() == digest:
        DIGEST_FILE.write_text(digest + "\n")
    else:
        _say("the sources changed during the test run: its chapters will not serve the book")
    _say(f"tests took {time.monotonic() - start:.1f} s (exit {status})")
    return status


def _toc_chapters() -> list[str]:
    """Chapter names (``book/NAME.md``) of _toc.yml, read without PyYAML."""
    import re

    text = (ROOT / "_toc.yml").read_text(encoding="utf-8")
    return [m.split("/", 1)[1] for m in re.findall(r"(?:file|root):\s*(book/[A-Za-z0-9_]+)\s*$", text, re.M)]


def chapter(name: str) -> int:
    """Re-execute one chapter and regenerate its figures in figures/."""
    _export_env()
    src = ROOT / "book" / f"{name}.md"
    out = ROOT / "_build" / "chapters" / f"{name}.ipynb"
    out.parent.mkdir(parents=True, exist_ok=True)
    listing = (f"from wtmrc.report.figures import FIGURES; "
               f"print(' '.join(f.file for f in FIGURES if f.chapter == {name!r}))")
    names = subprocess.run([str(PYTHON), "-c", listing], cwd=ROOT, capture_output=True, text=True).stdout.split()
    before = {n: (ROOT / "figures" / n).read_bytes() if (ROOT / "figures" / n).exists() else None for n in names}
    if name == "openfast" and openfast_cases():
        return 1
    start = time.monotonic()
    status = _run([PYTHON, "-c", _EXECUTE, src, out, ROOT / "book"])
    _say(f"chapter {name} took {time.monotonic() - start:.1f} s (exit {status}); executed notebook: "
         f"{out.relative_to(ROOT)}")
    for n in names:
        path = ROOT / "figures" / n
        state = "missing" if not path.exists() else ("unchanged" if path.read_bytes() == before[n] else "changed")
        _say(f"  figures/{n}: {state}")
    return status


#: The OpenFAST release ``openfast`` builds, its source tarballs and the build's exact settings.
OPENFAST_VERSION = "5.0.0"
OPENFAST_TRIMMED = ROOT.parent / "shared" / "openfast" / f"openfast-{OPENFAST_VERSION}-src-trimmed.tar.gz"
OPENFAST_TRIMMED_SHA256 = "cbb8e9d9ee36f5b346174d5bcd3085965bb9888f7a5125d3f685f37f1dc1db10"
OPENFAST_RELEASE_URL = f"https://github.com/OpenFAST/openfast/archive/refs/tags/v{OPENFAST_VERSION}.tar.gz"
OPENFAST_CMAKE_FLAGS = ("-DCMAKE_BUILD_TYPE=Release", "-DBUILD_SHARED_LIBS=OFF", "-DBLA_VENDOR=OpenBLAS",
                        f"-DGIT_DESCRIBE=v{OPENFAST_VERSION}", "-DBUILD_TESTING=OFF")
OPENFAST_TARGETS = ("openfast", "turbsim")
#: The executables the build makes (paths in build/) and their names in bin/.
OPENFAST_PRODUCTS = {"openfast": "glue-codes/openfast/openfast", "turbsim": "modules/turbsim/turbsim"}
OPENFAST_APT = "apt-get install gfortran cmake liblapack-dev libopenblas-dev"
#: A make.log changed this recently without its closing "build exit N" line: a build is running.
OPENFAST_BUSY_SECONDS = 600


def openfast_cache() -> Path:
    """``$XDG_CACHE_HOME/wtmrc/openfast-VERSION`` (default ``~/.cache``): platformdirs' user cache of wtmrc."""
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "wtmrc" / f"openfast-{OPENFAST_VERSION}"


def _file_sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _can_apt_get() -> bool:
    """Whether this process may install Debian packages itself (root, with apt-get)."""
    return hasattr(os, "geteuid") and os.geteuid() == 0 and shutil.which("apt-get") is not None


def _missing_build_tools() -> list[str]:
    missing = [tool for tool in ("gfortran", "cmake", "make") if shutil.which(tool) is None]
    try:
        listing = subprocess.run(["ldconfig", "-p"], capture_output=True, text=True).stdout
    except OSError:
        listing = ""
    dirs = ("/usr/lib/x86_64-linux-gnu", "/lib/x86_64-linux-gnu", "/usr/lib64", "/usr/lib", "/usr/local/lib")
    for lib in ("liblapack.so", "libopenblas.so"):
        if f"{lib} " not in listing and not any(Path(d, lib).exists() for d in dirs):
            missing.append(lib)
    return missing


def _cmake_cache_flags(build: Path) -> dict:
    """The settings of :data:`OPENFAST_CMAKE_FLAGS` as ``build/CMakeCache.txt`` holds them."""
    want = {flag[2:].split("=", 1)[0] for flag in OPENFAST_CMAKE_FLAGS}
    found = {}
    cache = build / "CMakeCache.txt"
    if cache.is_file():
        for line in cache.read_text(errors="replace").splitlines():
            key, sep, value = line.partition("=")
            name = key.split(":", 1)[0]
            if sep and name in want:
                found[name] = value
    return found


def _finished_build(build: Path) -> bool:
    """A build/ whose products exist and whose CMakeCache.txt has exactly :data:`OPENFAST_CMAKE_FLAGS`."""
    want = dict(flag[2:].split("=", 1) for flag in OPENFAST_CMAKE_FLAGS)
    return (all((build / rel).is_file() for rel in OPENFAST_PRODUCTS.values())
            and _cmake_cache_flags(build) == want)


def _openfast_tarball(cache: Path) -> tuple[Path, str] | None:
    """The source tarball and its sha256, or None (after saying what to download)."""
    if OPENFAST_TRIMMED.is_file():
        digest = _file_sha256(OPENFAST_TRIMMED)
        if digest != OPENFAST_TRIMMED_SHA256:
            _say(f"{OPENFAST_TRIMMED} has sha256 {digest}, not {OPENFAST_TRIMMED_SHA256}: not building from it")
            return None
        return OPENFAST_TRIMMED, digest
    release = cache / f"openfast-{OPENFAST_VERSION}.tar.gz"
    if release.is_file():
        return release, _file_sha256(release)
    _say(f"no OpenFAST source: {OPENFAST_TRIMMED} is missing; download OpenFAST's source release "
         f"{OPENFAST_RELEASE_URL} and save it as {release}, then run `python3 dev.py openfast` again")
    return None


def openfast() -> int:
    """Build OpenFAST and TurbSim into :func:`openfast_cache` once; see the module docstring."""
    cache = openfast_cache()
    bin_dir, stamp, build = cache / "bin", cache / "build.json", cache / "build"
    if stamp.is_file() and all((bin_dir / name).is_file() for name in OPENFAST_PRODUCTS):
        _say(f"OpenFAST {OPENFAST_VERSION} already built: {bin_dir} (stamp {stamp}); nothing to do")
        return 0
    make_log = cache / "make.log"
    if not _finished_build(build) and make_log.is_file():
        lines = make_log.read_text(errors="replace").splitlines()
        age = time.time() - make_log.stat().st_mtime
        if not (lines and lines[-1].startswith("build exit")) and age < OPENFAST_BUSY_SECONDS:
            _say(f"a build of OpenFAST is running in {build} ({make_log} written {age:.0f} s ago); "
                 "run `python3 dev.py openfast` again when it ended")
            return 1
    source = _openfast_tarball(cache)
    if source is None:
        return 2
    tarball, digest = source
    start = time.monotonic()
    if _finished_build(build):
        _say(f"installing the finished build in {build} (same flags; no rebuild)")
    else:
        missing = _missing_build_tools()
        if missing and _can_apt_get():
            _say(f"{', '.join(missing)} missing: `{OPENFAST_APT}` (running as root)")
            env = {**os.environ, "DEBIAN_FRONTEND": "noninteractive"}
            apt = ["apt-get", "install", "-y", "-q", *OPENFAST_APT.split()[2:]]
            if subprocess.call(apt, env=env, stdout=subprocess.DEVNULL):
                subprocess.call(["apt-get", "update", "-q"], env=env, stdout=subprocess.DEVNULL)
                subprocess.call(apt, env=env, stdout=subprocess.DEVNULL)
            missing = _missing_build_tools()
        if missing:
            _say(f"cannot build OpenFAST: {', '.join(missing)} missing; install them with `{OPENFAST_APT}`")
            return 2
        import tarfile

        src = cache / "src"
        tree = src / f"openfast-{OPENFAST_VERSION}"
        if not (tree / "CMakeLists.txt").is_file():
            _say(f"unpacking {tarball} into {src}")
            shutil.rmtree(src, ignore_errors=True)
            src.mkdir(parents=True)
            with tarfile.open(tarball) as tar:
                tar.extractall(src, filter="data")
            tops = [p for p in src.iterdir() if p.is_dir()]
            if len(tops) == 1 and tops[0] != tree:  # a release archive's own top folder name
                tops[0].rename(tree)
        build.mkdir(parents=True, exist_ok=True)
        _say(f"building OpenFAST {OPENFAST_VERSION} and TurbSim in {build} (about 40 minutes on two cores; "
             f"logs {cache / 'cmake.log'}, {make_log})")
        for log, cmd in ((cache / "cmake.log", ["cmake", f"../src/openfast-{OPENFAST_VERSION}",
                                                *OPENFAST_CMAKE_FLAGS]),
                         (make_log, ["make", "-j2", *OPENFAST_TARGETS])):
            with open(log, "w") as fh:
                status = subprocess.call(cmd, cwd=build, stdout=fh, stderr=subprocess.STDOUT)
                fh.write(f"build exit {status}\n")
            if status:
                tail = log.read_text(errors="replace").splitlines()[-6:]
                _say(f"{cmd[0]} failed (exit {status}); the end of {log}:\n" + "\n".join(tail))
                return 1
    bin_dir.mkdir(parents=True, exist_ok=True)
    for name, rel in OPENFAST_PRODUCTS.items():
        shutil.copy2(build / rel, bin_dir / name)
    record = {"version": OPENFAST_VERSION, "tarball": tarball.name, "tarball_sha256": digest,
              "cmake_flags": list(OPENFAST_CMAKE_FLAGS), "targets": list(OPENFAST_TARGETS),
              "executables": {name: str(bin_dir / name) for name in OPENFAST_PRODUCTS}}
    import json

    stamp.write_text(json.dumps(record, indent=2) + "\n")
    _say(f"OpenFAST {OPENFAST_VERSION} installed in {bin_dir} in {time.monotonic() - start:.0f} s (stamp {stamp})")
    return 0


def main(argv: list[str]) -> int:
    commands = ("env", "book", "test", "chapter", "openfast")
    bad = (not argv or argv[0] not in commands or (argv[0] in ("env", "book", "openfast") and argv[1:])
           or (argv[0] == "chapter" and len(argv) != 2))
    if bad:
        usage = __doc__.split("``env`` creates")[0]
        print(usage.rstrip(), file=sys.stderr)
        return 2
    if argv[0] == "chapter" and argv[1] not in _toc_chapters():
        print(f"dev.py: {argv[1]!r} is not a chapter of _toc.yml; the chapters are "
              f"{', '.join(_toc_chapters())}", file=sys.stderr)
        return 2
    if argv[0] == "openfast":  # needs no .venv
        return openfast()
    status = ensure_env()
    if status or argv[0] == "env":
        return status
    # the chapter "Tower and blades" runs OpenFAST: built once per machine (a no-op once built)
    if argv[0] in ("book", "test") or (argv[0] == "chapter" and argv[1] == "openfast"):
        status = openfast()
        if status:
            return status
    if argv[0] == "book":
        return book()
    if argv[0] == "chapter":
        return chapter(argv[1])
    return test(argv[1:])


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
