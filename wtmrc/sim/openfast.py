"""OpenFAST as an optional plant: find the executable, run a case, read its binary output, cache results.

OpenFAST (NREL's aeroelastic code: ElastoDyn's tower, blade and drive-train modes, AeroDyn's
blade-element momentum, InflowWind, ServoDyn loading the controller as a DISCON library) is
not a Python package: :func:`find_openfast` finds an OpenFAST 5 executable, in this order,

1. ``$WTMRC_OPENFAST``: the executable, or a folder holding ``openfast``;
2. ``openfast`` on ``PATH``;
3. ``bin/openfast`` of the cache that ``python3 dev.py openfast`` builds
   (``$XDG_CACHE_HOME/wtmrc/openfast-5.0.0``, default ``~/.cache/wtmrc/openfast-5.0.0``).

:func:`run_case` writes the case (:func:`wtmrc.sim.openfast_case.write_case`) in a scratch
folder, runs OpenFAST there (its standard output into ``openfast.log``), reads the binary
output (:func:`read_outb`) and returns an :class:`OpenFASTResult`: the columns of
:data:`OPENFAST_COLUMNS`, SI units (OpenFAST writes rpm, kN m and kW; converted). Where a
column has the name of a column of :data:`wtmrc.sim.COLUMNS` it means the same quantity.

Results are cached on disk by their inputs: the sha256 of every file of the written case
(the model files as edited, the wind file, the controller library and its parameter files)
and of the OpenFAST executable, and OpenFAST's version. A second identical run reads the
cache (``runs/`` in the OpenFAST cache folder, or ``$WTMRC_OPENFAST_CACHE_DIR``);
``WTMRC_OPENFAST_NO_CACHE=1`` runs every case afresh and stores its result over the entry
(``WTMRC_NO_CACHE`` is about the design cache and does not apply here). Deleting the folder is always safe.
"""

from __future__ import annotations

import functools
import hashlib
import os
import re
import shutil
import struct
import subprocess
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from wtmrc._io import atomic_write
from wtmrc.exceptions import OpenFASTCaseError, OpenFASTFailed, OpenFASTNotFound
from wtmrc.plant.wind import WindSeries
from wtmrc.sim.openfast_case import (
    CASE_NAME,
    CaseController,
    OpenFASTCase,
    turbsim_input,
    write_case,
)

__all__ = ["OPENFAST_VERSION", "BUILD_COMMAND", "OPENFAST_COLUMNS", "openfast_cache_dir",
           "find_openfast", "openfast_version", "read_outb", "OpenFASTResult", "run_case", "case_digest",
           "find_turbsim", "turbsim_box"]

#: The OpenFAST release ``python3 dev.py openfast`` builds (and the major version :func:`find_openfast` accepts).
OPENFAST_VERSION = "5.0.0"
BUILD_COMMAND = "python3 dev.py openfast"
#: The line OpenFAST ends a run that succeeded with.
_NORMAL_END = "OpenFAST terminated normally"
#: Seconds an OpenFAST run may take before it counts as hung.
RUN_TIMEOUT = 3600.0

#: The result's columns: ``name: (OpenFAST channel, its unit in the file, factor to SI)``, in CSV order.
OPENFAST_COLUMNS = {
    "time": ("Time", "(s)", 1.0),
    "wind_speed": ("Wind1VelX", "(m/s)", 1.0),                 # hub height, the inflow's input
    "rotor_speed": ("RotSpeed", "(rpm)", np.pi / 30.0),        # rad/s
    "generator_speed": ("GenSpeed", "(rpm)", np.pi / 30.0),    # rad/s
    "generator_torque": ("GenTq", "(kN-m)", 1e3),              # N m
    "pitch_deg": ("BldPitch1", "(deg)", 1.0),                  # deg, blade 1 (collective)
    "shaft_torque": ("RotTorq", "(kN-m)", 1e3),                # N m, low-speed shaft
    "electrical_power": ("GenPwr", "(kW)", 1e3),               # W
    "rotor_average_wind_speed": ("RtVAvgxh", "(m/s)", 1.0),    # disk-averaged relative wind, x of the hub
    "tower_base_fa_moment": ("TwrBsMyt", "(kN-m)", 1e3),       # N m, fore-aft (about the tower's y)
    "tower_base_ss_moment": ("TwrBsMxt", "(kN-m)", 1e3),       # N m, side-side (about the tower's x)
    "blade_root_flap_moment": ("RootMyb1", "(kN-m)", 1e3),     # N m, flapwise, blade 1 (blade axes)
    "blade_root_edge_moment": ("RootMxb1", "(kN-m)", 1e3),     # N m, edgewise, blade 1 (blade axes)
}
#: What :func:`read_outb` understands: FAST's binary output formats by their file ID (NWTC_IO.f90, WrBinFAST).
_FORMATS = {1: "with time (packed int16 channels, int32 time)", 2: "without time (packed int16)",
            3: "without time, not packed (float64)", 4: "without time, channel length given (packed int16)"}


def openfast_cache_dir() -> Path:
    """``$XDG_CACHE_HOME/wtmrc/openfast-5.0.0`` (default ``~/.cache``): where ``python3 dev.py openfast`` builds."""
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "wtmrc" / f"openfast-{OPENFAST_VERSION}"


def _candidates():
    env = os.environ.get("WTMRC_OPENFAST")
    if env:
        path = Path(env)
        yield "WTMRC_OPENFAST", path / "openfast" if path.is_dir() else path
        return
    on_path = shutil.which("openfast")
    if on_path:
        yield "PATH", Path(on_path)
    yield "the cache", openfast_cache_dir() / "bin" / "openfast"


_VERSIONS: dict = {}


def openfast_version(executable) -> str:
    """The version OpenFAST's banner names (``openfast -v``), e.g. ``"v5.0.0"``; cached per file and mtime.

    Raises
    ------
    wtmrc.exceptions.OpenFASTNotFound
        If the program does not run or names no version.
    """
    path = Path(executable)
    key = (str(path), path.stat().st_mtime_ns)
    if key not in _VERSIONS:
        try:
            done = subprocess.run([str(path), "-v"], capture_output=True, text=True, timeout=60)
        except OSError as exc:
            raise OpenFASTNotFound(f"{path} does not run: {exc.strerror or exc}; build OpenFAST with "
                                   f"`{BUILD_COMMAND}`") from None
        m = re.search(r"OpenFAST-(v?\d+\.\d+\.\d+\S*)", done.stdout + done.stderr)
        if m is None:
            raise OpenFASTNotFound(f"{path} printed no OpenFAST version for `-v`; is it OpenFAST?")
        _VERSIONS[key] = m.group(1)
    return _VERSIONS[key]


def find_openfast() -> Path:
    """The OpenFAST 5 executable: ``$WTMRC_OPENFAST``, ``PATH``, then the cache (see the module docstring).

    Raises
    ------
    wtmrc.exceptions.OpenFASTNotFound
        If none is found (the message names ``python3 dev.py openfast``), or the one found is not
        OpenFAST 5.x (the model's ``.fst`` is written for OpenFAST 5).
    """
    looked = []
    for where, path in _candidates():
        if path.is_file() and os.access(path, os.X_OK):
            version = openfast_version(path)
            if not version.lstrip("v").startswith("5."):
                raise OpenFASTNotFound(f"{path} (from {where}) is OpenFAST {version}; the NREL 5 MW model needs "
                                       f"OpenFAST 5: build it with `{BUILD_COMMAND}`")
            return path
        looked.append(f"{path} ({where})")
    raise OpenFASTNotFound(f"no OpenFAST executable (looked at {', '.join(looked)}); build OpenFAST "
                           f"{OPENFAST_VERSION} with `{BUILD_COMMAND}` (about 40 minutes, once per machine) or set "
                           "WTMRC_OPENFAST to an OpenFAST 5 executable")


def read_outb(path) -> tuple[dict, dict]:
    """Read FAST's binary output file (``.outb``, every format of ``_FORMATS``).

    Returns
    -------
    (channels, units) : (dict, dict)
        ``{name: float64 array}`` including ``"Time"``, and ``{name: unit}`` as written (e.g. ``"(rpm)"``).

    Raises
    ------
    wtmrc.exceptions.OpenFASTCaseError
        A file that is too short or has an unknown format ID.
    """
    path = Path(path)
    data = path.read_bytes()
    pos = 0

    def take(fmt: str):
        nonlocal pos
        size = struct.calcsize(fmt)
        if pos + size > len(data):
            raise OpenFASTCaseError(f"{path}: the file ends at byte {len(data)}, inside its header or data "
                                    "(a run that stopped while writing?)")
        out = struct.unpack_from(fmt, data, pos)
        pos += size
        return out

    def array(dtype, count: int) -> np.ndarray:
        nonlocal pos
        size = np.dtype(dtype).itemsize * count
        if pos + size > len(data):
            raise OpenFASTCaseError(f"{path}: {count} values expected at byte {pos}, the file has {len(data)} bytes")
        out = np.frombuffer(data, dtype=dtype, count=count, offset=pos)
        pos += size
        return out

    (file_id,) = take("<h")
    if file_id not in _FORMATS:
        raise OpenFASTCaseError(f"{path}: unknown FAST binary format ID {file_id}; known: "
                                + ", ".join(f"{k} ({v})" for k, v in _FORMATS.items()))
    name_len = take("<h")[0] if file_id == 4 else 10
    n_channels, n_steps = take("<ii")
    if file_id == 1:
        time_scale, time_offset = take("<dd")
    else:
        time_first, time_step = take("<dd")
    if file_id != 3:
        scale = array("<f4", n_channels).astype(np.float64)
        offset = array("<f4", n_channels).astype(np.float64)
    (desc_len,) = take("<i")
    array("u1", desc_len)
    names = array("u1", (n_channels + 1) * name_len).tobytes().decode("latin-1")
    units = array("u1", (n_channels + 1) * name_len).tobytes().decode("latin-1")
    names = [names[i:i + name_len].strip() for i in range(0, len(names), name_len)]
    units = [units[i:i + name_len].strip() for i in range(0, len(units), name_len)]
    if file_id == 1:
        t = (array("<i4", n_steps).astype(np.float64) - time_offset) / time_scale
    else:
        t = time_first + time_step * np.arange(n_steps, dtype=np.float64)
    if file_id == 3:
        values = array("<f8", n_channels * n_steps).reshape(n_steps, n_channels)
    else:
        packed = array("<i2", n_channels * n_steps).reshape(n_steps, n_channels).astype(np.float64)
        values = (packed - offset) / scale
    channels = {names[0]: t}
    channels.update({name: np.ascontiguousarray(values[:, k]) for k, name in enumerate(names[1:])})
    return channels, dict(zip(names, units))


def _si_columns(channels: dict, units: dict, source) -> dict:
    out = {}
    for name, (channel, unit, factor) in OPENFAST_COLUMNS.items():
        if channel not in channels:
            raise OpenFASTCaseError(f"{source}: no channel {channel!r} (for {name}); channels are "
                                    f"{', '.join(channels)}")
        if units[channel].lower() != unit.lower():
            raise OpenFASTCaseError(f"{source}: channel {channel!r} is in {units[channel]}, expected {unit}")
        out[name] = np.asarray(channels[channel], dtype=np.float64) * factor
    return out


@dataclass(frozen=True)
class OpenFASTResult:
    """One OpenFAST run: the columns of :data:`OPENFAST_COLUMNS` (SI; pitch in degrees).

    Every column is an attribute (a read-only 1-D array): ``result.rotor_speed``.

    Attributes
    ----------
    data : dict
        ``{column: array}``.
    version : str
        OpenFAST's version (``"v5.0.0"``).
    key : str
        The cache key: sha256 of the case's files, the executable and the version.
    cached : bool
        Read from the result cache (no OpenFAST run).
    wall_time : float
        Seconds the OpenFAST run took (the original run's, for a cached result).
    """

    data: dict
    version: str
    key: str
    cached: bool = False
    wall_time: float = float("nan")
    columns: tuple = field(default=tuple(OPENFAST_COLUMNS), init=False)

    def __post_init__(self):
        for name in self.columns:
            self.data[name].setflags(write=False)

    def __getattr__(self, name):
        if name.startswith("_") or name not in OPENFAST_COLUMNS:
            raise AttributeError(name)
        return self.data[name]

    def to_csv(self, path) -> None:
        """Write the columns as CSV (a header row, then one row per sample; Python's shortest float repr)."""
        cols = [self.data[k].tolist() for k in self.columns]
        with atomic_write(path) as fh:
            fh.write(",".join(self.columns) + "\n")
            for row in zip(*cols):
                fh.write(",".join(repr(x) for x in row) + "\n")


@functools.lru_cache(maxsize=64)
def _sha256_of(path: str, size: int, mtime_ns: int) -> str:
    """The file's sha256, remembered per path, size and modification time (the executable and the
    libraries that every case key hashes: read once per process, not once per case)."""
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _sha256_file(path: Path) -> str:
    st = os.stat(path)
    return _sha256_of(str(Path(path).resolve()), st.st_size, st.st_mtime_ns)


def case_digest(case: OpenFASTCase, executable, version: str) -> str:
    """sha256 over the relative paths and bytes of the files of ``case`` (``case.files``), the bytes of the
    files it loads from outside (``case.external``: ROSCO's library), the executable's sha256 and
    ``version``: the key of a run in the result cache. Inside the case's files the absolute paths of
    those outside files are replaced by their names before hashing, so that the same case in another
    folder or clone (another ``.venv``) has the same key."""
    digest = hashlib.sha256(f"wtmrc-openfast-result-2\0{version}\0{_sha256_file(Path(executable))}\0".encode())
    outside = [(str(Path(p)).encode(), f"<outside:{Path(p).name}>".encode()) for p in case.external]
    for name in case.files:
        digest.update(name.encode() + b"\0")
        data = (case.folder / name).read_bytes()
        for path, placeholder in outside:
            data = data.replace(path, placeholder)
        digest.update(hashlib.sha256(data).hexdigest().encode() + b"\0")
    for path in case.external:
        digest.update(b"external\0" + _sha256_file(Path(path)).encode() + b"\0")
    return digest.hexdigest()


def _results_dir() -> Path:
    env = os.environ.get("WTMRC_OPENFAST_CACHE_DIR")
    return Path(env) if env else openfast_cache_dir() / "runs"


def _cache_enabled() -> bool:
    return os.environ.get("WTMRC_OPENFAST_NO_CACHE", "") in ("", "0")


def _load_cached(key: str, version: str):
    path = _results_dir() / f"{key}.npz"
    if not _cache_enabled() or not path.is_file():
        return None
    try:
        with np.load(path) as npz:
            data = {name: np.array(npz[name], dtype=np.float64) for name in OPENFAST_COLUMNS}
            wall = float(npz["__wall_time"])
    except (OSError, KeyError, ValueError):
        return None  # a damaged entry: run again
    return OpenFASTResult(data, version, key, cached=True, wall_time=wall)


def _store(result: OpenFASTResult) -> None:
    folder = _results_dir()
    folder.mkdir(parents=True, exist_ok=True)
    with atomic_write(folder / f"{result.key}.npz", "wb", encoding=None, newline=None) as fh:
        np.savez(fh, __wall_time=np.float64(result.wall_time), **result.data)


def _log_tail(log: Path, lines: int = 8) -> str:
    try:
        text = log.read_text(errors="replace").strip().splitlines()
    except OSError:
        return "(no log)"
    return " | ".join(ln.strip() for ln in text[-lines:] if ln.strip())


def run_case(wind: WindSeries, controller: CaseController, *, duration: float, rotor_speed: float, pitch: float,
             dt: float = 0.005, controller_dt: float = 0.01, output_dt: float = 0.01, folder=None,
             executable=None) -> OpenFASTResult:
    """Write the NREL 5 MW case, run OpenFAST on it (or read the cached result) and read its output.

    Parameters
    ----------
    wind, controller, duration, rotor_speed, pitch, dt, controller_dt, output_dt
        See :func:`wtmrc.sim.openfast_case.write_case`.
    folder : path, optional
        Write and run the case there and keep it (default: a scratch folder, removed after a run that
        succeeded and kept, named in the error, after one that failed).
    executable : path, optional
        The OpenFAST executable (default :func:`find_openfast`).

    Returns
    -------
    OpenFASTResult

    Raises
    ------
    wtmrc.exceptions.OpenFASTNotFound
        No OpenFAST 5 executable.
    wtmrc.exceptions.OpenFASTFailed
        OpenFAST exited with an error (a non-zero exit, "Aborting OpenFAST", no "OpenFAST terminated
        normally" line) or wrote no output: the message has the log's last lines (a fatal error of
        ``FAST_Solution`` among them).
    """
    exe = Path(executable) if executable is not None else find_openfast()
    version = openfast_version(exe)
    scratch = folder is None
    case_dir = Path(tempfile.mkdtemp(prefix="wtmrc-openfast-")) if scratch else Path(folder)
    keep = False
    try:
        case = write_case(case_dir, wind, controller, duration=duration, rotor_speed=rotor_speed, pitch=pitch,
                          dt=dt, controller_dt=controller_dt, output_dt=output_dt)
        for stale in (f"{CASE_NAME}.outb", "openfast.log"):
            (case_dir / stale).unlink(missing_ok=True)
        key = case_digest(case, exe, version)
        cached = _load_cached(key, version)
        if cached is not None:
            return cached
        log = case_dir / "openfast.log"
        start = time.perf_counter()
        with open(log, "w") as fh:
            try:
                status = subprocess.call([str(exe), case.fst.name], cwd=case_dir, stdout=fh, stderr=subprocess.STDOUT,
                                         timeout=RUN_TIMEOUT)
            except subprocess.TimeoutExpired:
                keep = True
                raise OpenFASTFailed(f"OpenFAST ran more than {RUN_TIMEOUT:.0f} s on {case.fst}; log {log}",
                                     log=log) from None
        wall = time.perf_counter() - start
        text = log.read_text(errors="replace")
        outb = case_dir / f"{CASE_NAME}.outb"
        # "FAST_Solution" alone is no error: OpenFAST also prints warnings under it (the DLL_DT notice)
        if status != 0 or "Aborting OpenFAST" in text or _NORMAL_END not in text or not outb.is_file():
            keep = True
            raise OpenFASTFailed(f"OpenFAST failed on {case.fst} (exit {status}; log {log}): {_log_tail(log)}",
                                 log=log)
        channels, units = read_outb(outb)
        result = OpenFASTResult(_si_columns(channels, units, outb), version, key, wall_time=wall)
        _store(result)
        return result
    finally:
        if scratch and not keep:
            shutil.rmtree(case_dir, ignore_errors=True)


def find_turbsim(openfast=None) -> Path:
    """TurbSim: beside the OpenFAST executable ``openfast`` (default :func:`find_openfast`), then ``PATH``,
    then the cache's ``bin/``.

    Raises
    ------
    wtmrc.exceptions.OpenFASTNotFound
        If there is none (the message names ``python3 dev.py openfast``, which builds both).
    """
    exe = Path(openfast) if openfast is not None else find_openfast()
    candidates = [exe.parent / "turbsim", Path(shutil.which("turbsim") or "/nonexistent"),
                  openfast_cache_dir() / "bin" / "turbsim"]
    for path in candidates:
        if path.is_file() and os.access(path, os.X_OK):
            return path
    raise OpenFASTNotFound(f"no TurbSim executable (looked at {', '.join(map(str, candidates[::2]))} and PATH); "
                           f"`{BUILD_COMMAND}` builds it with OpenFAST")


def turbsim_box(wind_speed: float, *, seed: int, duration: float, grid_points: int = 15, executable=None,
                **options) -> Path:
    """A TurbSim full-field box (``.bts``) of :func:`wtmrc.sim.openfast_case.turbsim_input`, generated once.

    The box is cached by its input file's bytes and TurbSim's sha256 (``boxes/`` beside the result cache;
    ``WTMRC_OPENFAST_NO_CACHE=1`` generates it again): the path of the cached file is returned.

    Raises
    ------
    wtmrc.exceptions.OpenFASTNotFound
        No TurbSim.
    wtmrc.exceptions.OpenFASTFailed
        TurbSim failed (the log's last lines).
    """
    exe = Path(executable) if executable is not None else find_turbsim()
    text = turbsim_input(wind_speed, seed=seed, duration=duration, grid_points=grid_points, **options)
    key = hashlib.sha256(f"wtmrc-turbsim-box-1\0{_sha256_file(exe)}\0{text}".encode()).hexdigest()
    boxes = _results_dir() / "boxes"
    target = boxes / f"{key}.bts"
    if _cache_enabled() and target.is_file():
        return target
    boxes.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix="wtmrc-turbsim-"))
    log = work / "turbsim.log"
    (work / "box.inp").write_text(text, encoding="latin-1")
    with open(log, "w") as fh:
        status = subprocess.call([str(exe), "box.inp"], cwd=work, stdout=fh, stderr=subprocess.STDOUT,
                                 timeout=RUN_TIMEOUT)
    if status != 0 or not (work / "box.bts").is_file():
        raise OpenFASTFailed(f"TurbSim failed on {work / 'box.inp'} (exit {status}; log {log}): {_log_tail(log)}",
                             log=log)
    shutil.move(str(work / "box.bts"), str(target))
    shutil.rmtree(work, ignore_errors=True)
    return target
