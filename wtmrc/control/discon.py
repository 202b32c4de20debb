"""Any Bladed-style DISCON controller library as a :class:`wtmrc.control.protocol.Controller`.

A DISCON library (NREL's ROSCO, a Bladed or QBlade controller, one exported
from wtmrc) is a shared object with one C entry point,
``void DISCON(float *avrSWAP, int *aviFAIL, char *accINFILE, char *avcOUTNAME,
char *avcMSG)``. :class:`DisconController` loads one with ``ctypes``, fills
the records of :data:`wtmrc.control.avrswap.RECORDS` before each call and
takes the pitch and torque demands back. The simulator's compiled kernel calls
the library's entry point itself (:meth:`DisconController.kernel_row` gives it
the addresses; :mod:`wtmrc.control.discon_step` holds the steps of a call, which
the kernel and this class's own :meth:`~DisconController.command` both run), so
a run with a DISCON library costs about what the library's calls cost; a
subclass, or a simulator without numba, runs it through the Python loop, with
the same results to the bit (tested).

Each instance is its own library: a library keeps its state in static (Fortran
``SAVE``) variables, and ROSCO refuses a second initialisation, so every run
(every :meth:`DisconController.initial_state`) loads its own copy of the
library file from a scratch directory of its own (``tempfile.mkdtemp``, inside
this process's folder :func:`scratch_parent`),
with its own copy of the parameter file and of the files that file names
(ROSCO keeps one of them open, and every loaded copy shares one Fortran
runtime, which refuses a file open twice). Whatever the library writes goes
there too (``avcOUTNAME`` names a file inside it); the directory is removed at
the end of the run (:meth:`~DisconController.finish`), by
:meth:`~DisconController.close` or when the object is garbage collected, so
nothing is left in the working directory. A process that is killed (a Monte
Carlo's worker process at Ctrl-C) cannot remove its directories; the next
process that starts a library removes the folders of processes that no longer
run. The library's standard output (ROSCO
prints a banner, its warnings and a status line every 10 s) goes to a file
there too: file descriptor 1 is redirected while a library runs (around each
call in the Python loop, around the whole run in the kernel; runs on several
threads share one redirection, :data:`STANDARD_OUTPUT`, and a thread of the same
process printing meanwhile writes into that file).

NREL's ROSCO: :func:`rosco_library` finds ``libdiscon.so`` of the PyPI wheel
``rosco`` (:data:`ROSCO_INSTALL`); :mod:`wtmrc.study.registry` runs it as the
``rosco`` controller with the turbine's ``DISCON.IN``.
"""

from __future__ import annotations

import _ctypes
import contextlib
import ctypes
import importlib.util
import math
import os
import re
import shutil
import tempfile
import threading
import warnings
import weakref
from pathlib import Path

import numpy as np

from wtmrc._io import process_runs
from wtmrc._validation import check_positive
from wtmrc.control import avrswap as R
from wtmrc.control import discon_step as D
from wtmrc.exceptions import DisconFailed, DisconInputError
from wtmrc.plant.turbine import nrel5mw

__all__ = ["DEFAULT_INTERVAL", "FILE_KEYS", "LIFECYCLE_LOCK", "ROSCO_INSTALL", "SCRATCH_PREFIX", "STANDARD_OUTPUT",
           "scratch_parent", "DisconController",
           "SharedRedirect", "check_library", "rosco_library"]

#: Default communication interval, s: 100 Hz, the NREL 5 MW's simulation step.
DEFAULT_INTERVAL = 0.01

#: Keys of a ROSCO-format parameter file whose value is a file name (relative to that file): the copy
#: of the parameter file in the scratch directory names a copy of each file there instead.
FILE_KEYS = ("PerfFileName", "OL_Filename")

_FILE_LINE = re.compile(r'^(\s*)"([^"]*)"(\s*!\s*(\w+).*)$')
_VALUE_LINE = re.compile(r'^(\s*)(\S+)(\s+!\s*(\w+).*)$')


def _checked_file(what: str, path) -> Path:
    """``path`` as an absolute :class:`Path` of an existing file, else :class:`DisconInputError`."""
    p = Path(os.fsdecode(path)).expanduser()
    if not p.is_file():
        raise DisconInputError(f"{what} {str(path)!r} is not a file")
    return p.resolve()


def check_library(library) -> Path:
    """The absolute path of ``library`` if it is a shared library with a ``DISCON`` symbol.

    Loading it runs no controller code (a DISCON library initialises at its
    first call); it also loads the libraries it depends on, found through its
    own run path, so that a copy of it elsewhere finds them loaded.

    Raises
    ------
    DisconInputError
        For a missing file, a file the dynamic loader refuses (not a shared
        library, or one for another machine) or one without ``DISCON``.
    """
    path = _checked_file("DISCON library", library)
    _load(path)
    return path


def _load(path: Path) -> ctypes.CDLL:
    try:
        lib = ctypes.CDLL(str(path), mode=os.RTLD_LOCAL | os.RTLD_NOW)
    except OSError as exc:
        reason = str(exc).split(": ", 1)[-1] if str(exc).startswith(str(path)) else str(exc)
        raise DisconInputError(f"DISCON library {str(path)!r} cannot be loaded as a shared library: {reason}") from None
    if not hasattr(lib, "DISCON"):
        raise DisconInputError(f"DISCON library {str(path)!r} has no DISCON symbol (the Bladed-style entry point "
                               "void DISCON(float *avrSWAP, int *aviFAIL, char *accINFILE, char *avcOUTNAME, "
                               "char *avcMSG))")
    return lib


def _text(buffer) -> str:
    """A C string buffer as one line of text."""
    return " ".join(buffer.value.decode("utf-8", "replace").split())


class SharedRedirect:
    """File descriptor 1 of the process, redirected while any DISCON library runs, restored when none does.

    A library prints through file descriptor 1 (C's ``stdout``, Fortran's unit 6), which the whole
    process shares, so runs on several threads (a Monte Carlo on threads) share one redirection:
    the first of them to enter points descriptor 1 at its file, the others write there too, and
    the last to leave restores it. A Python thread that prints meanwhile writes into that file.
    """

    def __init__(self):
        self._lock = threading.Lock()
        self._count = 0
        self._saved = None

    @contextlib.contextmanager
    def redirected(self, fd: int, flushes=()):
        with self._lock:
            if self._count == 0:
                self._saved = os.dup(1)
                os.dup2(fd, 1)
            self._count += 1
        try:
            yield
        finally:
            for flush in flushes:  # buffered output written now, into the file, not at exit
                flush(None)
            with self._lock:
                self._count -= 1
                if self._count == 0:
                    os.dup2(self._saved, 1)
                    os.close(self._saved)
                    self._saved = None


#: The process's one redirection of file descriptor 1 (a resource of the process, so one object).
STANDARD_OUTPUT = SharedRedirect()
#: Held around a library's first and last calls: there a library reads and closes its files, and
#: every loaded copy of a Fortran library shares one runtime, whose unit numbers two copies
#: initialising at once on two threads could both take.
LIFECYCLE_LOCK = threading.Lock()


#: The name of a process's folder of scratch directories in the temporary folder: ``SCRATCH_PREFIX + PID``.
SCRATCH_PREFIX = "wtmrc-discon-pid"
#: Held while a process's scratch folder is created, swept or removed (threads of one process share it).
_SCRATCH_LOCK = threading.Lock()


def scratch_parent() -> Path:
    """This process's folder of scratch directories, ``SCRATCH_PREFIX + PID`` in the temporary folder.

    Created when a library is first started in a process; then the folders of processes that no
    longer run are removed (what a killed process left). Closing the last run removes the folder
    again when it is empty.
    """
    root = Path(tempfile.gettempdir())
    parent = root / f"{SCRATCH_PREFIX}{os.getpid()}"
    with _SCRATCH_LOCK:
        if not parent.is_dir():
            parent.mkdir(mode=0o700, exist_ok=True)
            for stale in root.glob(f"{SCRATCH_PREFIX}*"):
                pid = stale.name[len(SCRATCH_PREFIX):]
                if pid.isdigit() and int(pid) != os.getpid() and not process_runs(int(pid)):
                    shutil.rmtree(stale, ignore_errors=True)
    return parent


def _new_scratch_directory() -> Path:
    """A fresh scratch directory inside :func:`scratch_parent` (created again if a close removed it meanwhile)."""
    while True:
        parent = scratch_parent()
        try:
            return Path(tempfile.mkdtemp(prefix="run-", dir=parent))
        except FileNotFoundError:  # the folder emptied and removed by another thread's close: again
            continue


def _remove_scratch_directory(directory: Path) -> None:
    """Remove a run's scratch directory, and its process's folder when that is empty now."""
    shutil.rmtree(directory, ignore_errors=True)
    with _SCRATCH_LOCK:
        try:
            directory.parent.rmdir()
        except OSError:  # other runs' directories are still there, or it is gone
            pass


class _Instance:
    """One run's copy of the library: its scratch directory, handle, swap array and string buffers."""

    def __init__(self, library: Path, infile: Path | None, performance_table: Path | None, settings: dict):
        self.directory = _new_scratch_directory()
        self.handle = None
        self.stdout = None
        try:
            copy = self.directory / library.name
            shutil.copyfile(library, copy)
            lib = _load(copy)
            self.handle = lib._handle
            self.fn = lib.DISCON
            self.fn.restype = None
            self.flushes = _flushes(lib)
            name = _copy_infile(infile, self.directory, performance_table, settings) if infile is not None else ""
            self.stdout = os.open(self.directory / "stdout.txt", os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o600)
        except BaseException:
            self.close()
            raise
        self.swap = (ctypes.c_float * R.SWAP_SIZE)()
        self.fail = (ctypes.c_int32 * 1)()
        self.infile = ctypes.create_string_buffer(os.fsencode(name))
        self.outname = ctypes.create_string_buffer(os.fsencode(str(self.directory / "discon")))
        self.message = ctypes.create_string_buffer(R.MESSAGE_SIZE)
        self.warning = ctypes.create_string_buffer(R.MESSAGE_SIZE)
        self.args = (self.swap, self.fail, self.infile, self.outname, self.message)
        # what the flat functions of wtmrc.control.discon_step index (the ctypes arrays themselves: faster
        # to index one element than numpy views)
        self.views = (self.swap, self.fail, self.message, self.warning)

    def addresses(self) -> tuple:
        """The addresses of ``DISCON`` and of its buffers, in the row's order (``D_FN`` to ``D_WARNING``)."""
        named = (("DISCON", ctypes.cast(self.fn, ctypes.c_void_p).value), ("avrSWAP", ctypes.addressof(self.swap)),
                 ("aviFAIL", ctypes.addressof(self.fail)), ("accINFILE", ctypes.addressof(self.infile)),
                 ("avcOUTNAME", ctypes.addressof(self.outname)), ("avcMSG", ctypes.addressof(self.message)),
                 ("the warning's copy", ctypes.addressof(self.warning)))
        return tuple(D.check_address(name, a) for name, a in named)

    def output_redirected(self):
        """A context manager: file descriptor 1 into the scratch directory's ``stdout.txt`` while it runs
        (:data:`STANDARD_OUTPUT`), the libraries' buffered output flushed at its end."""
        return STANDARD_OUTPUT.redirected(self.stdout, self.flushes)

    def call(self) -> None:
        """One call of ``DISCON``, the library's standard output into the scratch directory."""
        with self.output_redirected():
            self.fn(*self.args)

    def close(self) -> None:
        handle, self.handle = self.handle, None
        if handle is not None:
            _dlclose(handle)
        if self.stdout is not None:
            os.close(self.stdout)
        self.stdout = None
        if self.directory is not None:
            _remove_scratch_directory(self.directory)
            self.directory = None


def _flushes(lib) -> tuple:
    """The flush functions of the runtimes ``lib`` may print through: C's ``fflush`` and, for a
    Fortran library, gfortran's ``FLUSH`` (both flush every stream or unit when given NULL)."""
    out = [ctypes.CDLL(None).fflush]
    for name in ("_gfortran_flush_i4",):
        if hasattr(lib, name):
            out.append(getattr(lib, name))
    for f in out:
        f.restype = None
    return tuple(out)


def _dlclose(handle) -> None:
    try:
        _ctypes.dlclose(handle)
    except (AttributeError, OSError):  # pragma: no cover - platforms without dlclose
        pass


def _setting_lines(lines: list, settings: dict) -> dict:
    """``{key: line index}`` of the ROSCO-format lines ``VALUE ! KEY`` of ``settings``' keys."""
    found = {}
    for i, line in enumerate(lines):
        m = _VALUE_LINE.match(line.rstrip("\r\n"))
        if m is not None and m.group(4) in settings and m.group(4) not in found:
            found[m.group(4)] = i
    return found


def _check_settings(infile: Path | None, settings: dict) -> dict:
    """``settings`` as ``{str: str}`` if ``infile`` has a line for each key, else :class:`DisconInputError`."""
    settings = {str(k): str(v) for k, v in settings.items()}
    if settings and infile is None:
        raise DisconInputError("settings need a DISCON parameter file (infile) to change")
    if settings:
        found = _setting_lines(infile.read_bytes().decode("latin-1").splitlines(), settings)
        missing = sorted(set(settings) - set(found))
        if missing:
            raise DisconInputError(f"DISCON parameter file {str(infile)!r} has no line 'VALUE ! {missing[0]}' "
                                   "(settings change lines of ROSCO's format)")
    return settings


def _copy_infile(infile: Path, directory: Path, performance_table: Path | None, settings: dict) -> str:
    """Copy ``infile`` into ``directory`` with its :data:`FILE_KEYS` files copied beside it; the copy's path.

    Lines of ROSCO's form ``"NAME"  ! KEY - ...`` with ``KEY`` in :data:`FILE_KEYS` and an existing
    ``NAME`` (relative to ``infile``'s folder) name the copy instead; ``performance_table``, if given,
    replaces the ``PerfFileName`` file; lines ``VALUE ! KEY`` of a key of ``settings`` get its value.
    Any other text is copied unchanged.
    """
    lines = infile.read_bytes().decode("latin-1").splitlines(keepends=True)
    for key, i in _setting_lines(lines, settings).items():
        m = _VALUE_LINE.match(lines[i].rstrip("\r\n"))
        lines[i] = f"{m.group(1)}{settings[key]}{m.group(3)}{lines[i][len(lines[i].rstrip(chr(13) + chr(10))):]}"
    for i, line in enumerate(lines):
        m = _FILE_LINE.match(line.rstrip("\r\n"))
        if m is None or m.group(4) not in FILE_KEYS:
            continue
        source = performance_table if (m.group(4) == "PerfFileName" and performance_table is not None) else None
        if source is None:
            named = Path(m.group(2))
            source = named if named.is_absolute() else infile.parent / named
            if not source.is_file():
                continue  # "unused", or a file the library will report missing itself
        target = directory / f"{m.group(4)}_{source.name}"
        shutil.copyfile(source, target)
        ending = line[len(line.rstrip("\r\n")):]
        lines[i] = f'{m.group(1)}"{target}"{m.group(3)}{ending}'
    copy = directory / infile.name
    copy.write_bytes("".join(lines).encode("latin-1"))
    return str(copy)


def _close_all(instances: list) -> None:
    while instances:
        instances.pop().close()


class DisconController:
    """A DISCON library as a controller of the simulator (module docstring).

    Parameters
    ----------
    library : path
        The shared library (``.so``) with the ``DISCON`` entry point.
    infile : path, optional
        Its parameter file, passed as ``accINFILE`` (a copy in the scratch
        directory: see :data:`FILE_KEYS`); none by default (``accINFILE`` empty).
    params : TurbineParameters, optional
        The simulated turbine (NREL 5 MW by default): gear ratio, pitch limits
        and rates, drive-train stiffness and damping, generator efficiency.
    interval : float
        Communication interval in s (> 0; default :data:`DEFAULT_INTERVAL`): the
        library is called every ``interval / dt`` simulator steps, which must be
        a whole number (checked at the run's second step, where ``dt`` is seen:
        :class:`DisconInputError` otherwise, before any output), and its demands
        are held in between.
    performance_table : path, optional
        A Cp/Ct/Cq table that replaces the file the parameter file names as
        ``PerfFileName`` (the registry gives ROSCO the simulated turbine's own).
    settings : dict, optional
        ``{KEY: value}``: values that replace those of the parameter file's lines ``VALUE ! KEY``
        (ROSCO's format) in the run's copy, e.g. ``{"LoggingLevel": 0}``; the file itself is not
        changed. A key without such a line is refused.
    name : str, optional
        How messages name it (default the library's file name).

    Raises
    ------
    DisconInputError
        For a missing library or parameter file, a library the loader refuses
        or one without ``DISCON`` (all at construction); a parameter file the
        library rejects at its first call (in :meth:`initial_state`).

    Notes
    -----
    **Records** (Bladed's numbers, :data:`wtmrc.control.avrswap.RECORDS`; float32 as the interface
    defines). Written once per run: ``COMMUNICATION_INTERVAL`` (3), ``MIN_PITCH`` (6,
    ``params.beta_min``), ``MAX_PITCH`` (7, 90 deg, the simulator's default), ``MIN_PITCH_RATE`` and
    ``MAX_PITCH_RATE`` (8, 9, ``-/+ params.beta_rate_max``), ``PITCH_ACTUATOR_TYPE`` (10, 0),
    ``YAW_ERROR`` (24, 0), ``PITCH_CONTROL_TYPE`` (28, 0: collective), ``MESSAGE_LENGTH``,
    ``INFILE_LENGTH``, ``OUTNAME_LENGTH`` (49-51), ``NUMBER_OF_BLADES`` (61, 3); every other record
    not listed here is 0. Written before every call:

    ========================  ====  ==============================================================
    record                    no.   value
    ========================  ====  ==============================================================
    STATUS                    1     0 at the first call, 1 while running, -1 at the last
    TIME                      2     the simulation time ``t`` of the call, s
    BLADE1/2/3_PITCH          4,    the pitch reading (all three the collective pitch), rad
                              33,
                              34
    DEMANDED_PITCH_CURRENT    11    the pitch the plant applies (true value), rad
    SHAFT_POWER               14    low-speed shaft torque times rotor speed (true values), W
    ELECTRICAL_POWER          15    ``params.eta_el`` times the torque and speed readings, W
    GENERATOR_SPEED           20    the generator-speed reading, rad/s
    ROTOR_SPEED               21    the rotor-speed reading, rad/s
    GENERATOR_TORQUE          23    the generator-torque reading, N m
    HUB_WIND_SPEED            27    the true hub-height wind speed at ``t`` (as OpenFAST gives
                                    it; also with estimated measurements), m/s
    AZIMUTH                   60    the rotor azimuth, the true rotor speed integrated, rad
    ========================  ====  ==============================================================

    Read after every call: ``DEMANDED_PITCH`` (45, the collective pitch demand, rad) and
    ``DEMANDED_GENERATOR_TORQUE`` (47, N m): the command ``(beta_cmd, T_g_d)``, held until the next
    call; the simulator then applies its rate limits and saturations. The other outputs of the
    table (35, 36, 42-44, 46, 48, 55, 56, 65) have no counterpart in the 3-DOF plant (collective
    position-controlled pitch, no brake, no yaw) and are not used.

    **Readings.** Run alone (ideal measurements), the readings are the true values: the plant's
    ``omega_g``, ``omega_r``, ``T_g`` (the actuator's output) and the pitch applied over the
    previous step (:meth:`plant_inputs`). With ``--measurements estimated``
    :class:`wtmrc.measure.discon_sensors.MeasuredDiscon` passes the sensor readings instead (its
    docstring gives the sampling contract).

    **Call sequence and start.** :meth:`initial_state` loads a fresh copy and makes the first
    call (``STATUS = 0``, ``t = 0``) with the initial steady state: ``x_plant0``'s speeds and
    torque, ``u0``'s pitch and the initial wind ``z0`` as hub wind speed; it returns ``()`` (the
    library's state is its own: :attr:`state_names` is empty). The demands of that call are the
    command at ``t = 0`` (ROSCO's NREL 5 MW controller answers the steady state with ``u0`` to
    float32 rounding: a bumpless start). Then the library is called at ``t = k interval``
    (``STATUS = 1``) and, from :meth:`finish`, once more at the run's last time (``STATUS = -1``),
    which the simulator calls after the run. ``aviFAIL < 0`` stops the run with
    :class:`wtmrc.exceptions.DisconFailed` (a :class:`RuntimeError`) carrying the library's
    ``avcMSG``; ``aviFAIL > 0`` is a :class:`RuntimeWarning` with it, shown once per run.
    """

    state_names: tuple[str, ...] = ()

    def __init__(self, library, infile=None, *, params=None, interval: float = DEFAULT_INTERVAL,
                 performance_table=None, settings: dict | None = None, name: str | None = None):
        self.library = check_library(library)
        self.infile = None if infile is None else _checked_file("DISCON parameter file", infile)
        self.performance_table = (None if performance_table is None
                                  else _checked_file("performance table", performance_table))
        self.settings = _check_settings(self.infile, settings or {})
        self.params = nrel5mw() if params is None else params
        self.interval = check_positive("interval", interval)
        self.name = self.library.name if name is None else str(name)
        self._origin = _load(self.library)  # keeps the library's own dependencies loaded for the copies
        self._instances: list = []
        self._finalizer = weakref.finalize(self, _close_all, self._instances)
        self._run = None

    # ------------------------------------------------------------------ resources
    @property
    def scratch_directory(self) -> Path | None:
        """The scratch directory of the current run (``None`` between runs)."""
        return None if self._run is None else self._run.directory

    def close(self) -> None:
        """Unload the current run's library copy and remove its scratch directory (idempotent)."""
        _close_all(self._instances)
        self._run = None

    def __enter__(self) -> "DisconController":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # ------------------------------------------------------------------ calls
    def _start(self) -> _Instance:
        self.close()
        run = _Instance(self.library, self.infile, self.performance_table, self.settings)
        self._instances.append(run)
        self._run = run
        s = run.swap
        p = self.params
        s[R.COMMUNICATION_INTERVAL - 1] = self.interval
        s[R.MIN_PITCH - 1] = p.beta_min
        s[R.MAX_PITCH - 1] = math.pi / 2
        s[R.MIN_PITCH_RATE - 1] = -p.beta_rate_max
        s[R.MAX_PITCH_RATE - 1] = p.beta_rate_max
        s[R.NUMBER_OF_BLADES - 1] = 3
        s[R.MESSAGE_LENGTH - 1] = R.MESSAGE_SIZE
        s[R.INFILE_LENGTH - 1] = len(run.infile.value) + 1
        s[R.OUTNAME_LENGTH - 1] = len(run.outname.value) + 1
        n = p.n_G
        row = self._row = [0.0] * D.D_SIZE  # a list: the Python loop indexes it faster than an array
        row[D.D_FN:D.D_WARNING + 1] = run.addresses()
        row[D.D_INTERVAL] = self.interval
        row[D.D_SHAFT_K], row[D.D_SHAFT_D], row[D.D_INV_N] = n * n * p.k_S, n * n * p.d_S, 1.0 / n
        row[D.D_ETA] = p.eta_el
        row[D.D_BETA] = row[D.D_V] = math.nan
        return run

    def _call(self, status: int, t: float, x, readings) -> tuple:
        """Fill the per-call records, call the library, check ``aviFAIL``; the demands ``(pitch, torque)``."""
        run = self._run
        row = self._row
        sw, fail, message, warning = run.views
        D.discon_records(row, sw, fail, status, t, x[0], x[1], x[2], *readings)
        run.call()
        D.discon_answer(row, sw, fail, message, warning, status, t, x[0])
        self._report()
        return (row[D.D_PITCH_DEMAND], row[D.D_TORQUE_DEMAND])

    def _report(self) -> None:
        """Warn once for the first warning the row holds; raise for a failure it holds."""
        row = self._row
        if row[D.D_WARNED] == 1.0:
            row[D.D_WARNED] = 2.0  # shown
            text = _text(self._run.warning) or "aviFAIL > 0 without a message"
            warnings.warn(f"DISCON library {self.name} at t = {row[D.D_WARN_T]:.6g} s: {text}", RuntimeWarning,
                          stacklevel=5)
        if row[D.D_FAIL] == 0.0:
            return
        status, t = row[D.D_FAIL_STATUS], float(row[D.D_FAIL_T])
        text = _text(self._run.message) or f"aviFAIL = {int(row[D.D_FAIL])} without a message"
        self.close()
        if status == 0.0:
            raise DisconInputError(f"DISCON library {self.name} rejected its first call"
                                   f"{'' if self.infile is None else f' with {str(self.infile)!r}'}: {text}")
        raise DisconFailed(f"DISCON library {self.name} failed at t = {t:.6g} s: {text}", time=t)

    # ------------------------------------------------------------------ protocol
    def initial_state(self, x_plant0, u0, z0, refs0, *, sample_at_start: bool = False):
        """Load a fresh copy and make the first call (``STATUS = 0``) on the steady state; returns ``()``.

        ``sample_at_start``: the first :meth:`command` (``t = 0``) calls the library again
        (``STATUS = 1``) with its readings, instead of holding the first call's demands: the sensor
        wrapper's sample 0, taken where wtmrc's own estimators take theirs.
        """
        x = tuple(float(a) for a in x_plant0)
        self._start()
        row = self._row
        row[D.D_BETA] = float(u0[0])
        row[D.D_V] = float(z0)
        with LIFECYCLE_LOCK:
            self._call(0, 0.0, x, (x[1], x[0], row[D.D_BETA], x[3]))
        row[D.D_SAMPLE_AT_START] = 1.0 if sample_at_start else 0.0
        return ()

    def plant_inputs(self, t, u_applied, wind_speed) -> None:
        """What the simulator's loop passes before each :meth:`command`: the pitch and torque demand
        applied over the previous step (``u0`` at ``t = 0``) and the hub wind speed at ``t``."""
        self._row[D.D_BETA] = u_applied[0]
        self._row[D.D_V] = wind_speed

    def command(self, t, xc, x_plant, z, refs, *, readings=None):
        """The held demands; every ``interval`` the library's new ones.

        ``readings`` (``(omega_g, omega_r, beta, T_g)``), if given, replace the true values of
        ``x_plant`` and the applied pitch in the records (the sensor wrapper's latest sample).
        """
        row = self._row
        if row[D.D_EVERY] == 0.0 and row[D.D_STEP] == 1.0:
            row[D.D_EVERY] = self._steps_per_call(t)
        if D.discon_due(row):
            if readings is None:
                readings = (x_plant[1], x_plant[0], row[D.D_BETA], x_plant[3])
            return self._call(1, t, x_plant, readings)
        return (row[D.D_PITCH_DEMAND], row[D.D_TORQUE_DEMAND])

    def _steps_per_call(self, dt: float) -> int:
        k = round(self.interval / dt)
        if k < 1 or abs(k * dt - self.interval) > 1e-9 * self.interval:
            self.close()
            raise DisconInputError(f"the communication interval {self.interval:g} s of DISCON library {self.name} "
                                   f"must be a whole multiple of the simulation step dt = {dt:g} s")
        return k

    def derivatives(self, t, xc, x_plant, z, refs, u_cmd, u_applied):
        return ()

    def reference_output(self, t, xc, refs):
        """``refs``: a DISCON has no reference model (ROSCO ignores the torque reference)."""
        return refs

    # ------------------------------------------------------------------ the compiled kernel
    def kernel_row(self, dt: float) -> np.ndarray:
        """The run's row (:mod:`wtmrc.control.discon_step`) for the compiled kernel, which calls the library
        itself: after :meth:`initial_state`, with the communication interval in steps of ``dt``.

        Raises :class:`DisconInputError` (before the run) if the interval is no whole multiple of ``dt``.
        """
        self._row[D.D_EVERY] = self._steps_per_call(dt)
        return np.array(self._row)

    def kernel_output(self):
        """A context manager: the library's standard output into its scratch directory while the kernel runs."""
        return self._run.output_redirected()

    def kernel_finished(self, row) -> None:
        """The kernel's row back: warn for a warning, raise :class:`DisconFailed` for a failure (module docstring)."""
        self._row = [float(a) for a in row[:D.D_SIZE]]
        self._report()

    def finish(self, t) -> None:
        """The last call (``STATUS = -1``) at time ``t`` with the last records, then :meth:`close`.

        The simulator calls it after the run (also after a divergence). Does nothing if no run is open.
        """
        if self._run is None:
            return
        try:
            run = self._run
            sw, fail, message, warning = run.views
            sw[D.I_STATUS] = -1
            sw[D.I_TIME] = t
            fail[0] = 0
            with LIFECYCLE_LOCK:
                run.call()
            D.discon_answer(self._row, sw, fail, message, warning, -1, float(t), 0.0)
            self._report()
        finally:
            self.close()

    def __repr__(self) -> str:
        infile = "" if self.infile is None else f", infile={str(self.infile)!r}"
        return f"DisconController({str(self.library)!r}{infile}, interval={self.interval:g})"


#: How to install NREL's compiled ROSCO (its declared dependencies are not needed to load the library).
ROSCO_INSTALL = "pip install --no-deps rosco==2.10.6"


def rosco_library() -> Path:
    """The path of NREL's compiled ROSCO, ``rosco/lib/libdiscon.so`` of the PyPI wheel ``rosco``.

    Raises
    ------
    DisconInputError
        If the ``rosco`` package is not installed (the message names :data:`ROSCO_INSTALL`) or has no
        compiled library.
    """
    spec = importlib.util.find_spec("rosco")
    if spec is None or not spec.submodule_search_locations:
        raise DisconInputError(f"NREL's ROSCO library is not installed; install it with `{ROSCO_INSTALL}`")
    for folder in spec.submodule_search_locations:
        path = Path(folder) / "lib" / "libdiscon.so"
        if path.is_file():
            return path
    raise DisconInputError(f"the installed rosco package has no lib/libdiscon.so; reinstall it with `{ROSCO_INSTALL}`")
