"""The exported DISCON library: its C source, the generated header, the compile step, the export.

:func:`export_discon` writes into a folder

* ``wtmrc_discon.c``: the hand-written, generic C99 source shipped with the
  package (:data:`DISCON_SOURCE`): wtmrc's MRC PDC law (:mod:`wtmrc.control.laws`) and
  its estimators (:mod:`wtmrc.measure.steps`, the simulator kernel's sample,
  actuator limits and Runge-Kutta step of the controller states), ported
  function by function with the same arithmetic in the same order;
* ``wtmrc_discon.h``: the avrSWAP record numbers as ``#define`` lines,
  generated from :data:`wtmrc.control.avrswap.RECORDS` (:func:`header_text`),
  so every record number is written once;
* ``libwtmrc_discon.so``: the two compiled with the system's C compiler
  (``$CC`` or ``cc``, ``-std=c99 -O2 -ffp-contract=off -shared -fPIC -lm``);
* ``wtmrc_discon.in``: the design's parameter file (:mod:`wtmrc.export.parameters`).

The library's only external symbol is ``DISCON``; it has no global
constructor and writes no file. Everything is built in a temporary folder
inside the target and moved into place once the compile succeeded, so a
failure leaves the folder as it was. The compiled library depends only on the
source, the header and the compile command, not on the design, so it is
compiled once per machine and copied from there (:func:`cached_library`: the
compile is deterministic, the copy has the same bytes as a fresh compile).

The call contract
-----------------
``STATUS`` (record 1) 0: the library reads the parameter file named by
``accINFILE`` and initialises in the steady state of that call's records:
generator speed (record 20; rotor speed ``omega_g / n_G``, torsion
``T_g / (k_S n_G)``), pitch (record 4), generator torque (record 23) and the
hub wind speed (record 27, the wind of that steady state: the observer's wind
state, the premise and the bumpless start; never read again). It takes no
sample at that call and demands that pitch and torque. A torque <= 0 counts
as not measured (OpenFAST's ServoDyn sends the previous step's torque, 0 at
its first call): the library then starts at its (derated) torque reference. ``STATUS`` 1: one sample
of the sensors: generator speed (20), rotor speed (21; used only where the
design's observer corrects with a rotor-speed reading), pitch (4; 33 and 34 are
not read) and generator torque (23), as :class:`wtmrc.measure.sensors.Sensors`
gives them; the time (record 2) is rounded to the sample grid of the first
call. It runs the observer, the premise filter and the MRC law, applies the
plant's rate limits and saturations and returns the limited demands: pitch in
records 45 and 42-44 (rad), generator torque in 47 (N m), 35 = 1, 36 = 0,
46 = 48 = 0, 55 = 56 = 0 (no override), 65 = 0 (no logging channels).
``STATUS`` -1 frees the state. Record 3 (the communication interval) must equal
the parameter file's sample period. A failure (a file that does not read, an
observer that lost track) is ``aviFAIL = -1`` with the reason in ``avcMSG``.

A sampled controller
--------------------
One call is one sample: one command and one Runge-Kutta step of the
controller's states over the sample period, the command held in between. This
is what :func:`wtmrc.sim.simulate` does with estimated measurements where its
step equals the sensors' period (the NREL 5 MW's 0.01 s, and the replay of
``tests/test_export_discon.py`` agrees with it to float32 rounding); with a
shorter simulator step (the IEA 15 MW turbine file's 0.002 s) the Python
wrapper holds the estimates but evaluates the law at every step, so the two
then differ by that sampling.

Grid faults: the library applies the turbine's limits throughout, unless its parameter file
carries a fault interval (``fault=``, :class:`wtmrc.export.parameters.FaultInterval`): inside it
the torque demand's rate limit and range are lifted as the simulator lifts them for a
:class:`wtmrc.sim.GridFault` ``"lift-limits"`` (the demand is the law's command, which may be
negative; the simulator keeps its own generator torque in ``[0, T_g_max]`` behind the actuator
lag), or, with ``clip_demand``, the rate limit only (the demand stays in ``[0, T_g_max]``: for
OpenFAST, whose ServoDyn applies the demand as the generator torque). The pitch limits stay.
"""

from __future__ import annotations

import hashlib
import os
import shlex
import shutil
import subprocess
import tempfile
from pathlib import Path

from wtmrc._io import check_output_dir, write_text
from wtmrc._validation import check_positive
from wtmrc.control.avrswap import RECORDS
from wtmrc.design.cache import cache_dir
from wtmrc.exceptions import ExportError
from wtmrc.export.parameters import (
    PARAMETER_FORMAT_VERSION,
    FaultInterval,
    write_parameters,
)

__all__ = ["DISCON_SOURCE", "DISCON_HEADER", "DISCON_LIBRARY", "DISCON_PARAMETERS", "DISCON_COMPILE_FLAGS",
           "header_text", "compiler", "compile_library", "cached_library", "export_discon"]

#: File names in the export folder.
DISCON_SOURCE, DISCON_HEADER = "wtmrc_discon.c", "wtmrc_discon.h"
DISCON_LIBRARY, DISCON_PARAMETERS = "libwtmrc_discon.so", "wtmrc_discon.in"
#: Flags of the compile (``-ffp-contract=off``: no fused multiply-add, the arithmetic as written).
DISCON_COMPILE_FLAGS = ("-std=c99", "-O2", "-ffp-contract=off", "-shared", "-fPIC")
#: What to install when there is no C compiler.
INSTALL_HINT = "install a C compiler (Debian: apt-get install gcc) or set CC"


def header_text() -> str:
    """The C header: ``WTMRC_R_<NAME>`` per record of :data:`~wtmrc.control.avrswap.RECORDS`; the format version."""
    lines = ["/* Generated by wtmrc.export.library.header_text from wtmrc.control.avrswap.RECORDS: do not edit. */",
             "/* Bladed avrSWAP record numbers, from 1 (the C index is number - 1). */",
             "#ifndef WTMRC_DISCON_H", "#define WTMRC_DISCON_H", "",
             f"#define WTMRC_FORMAT_VERSION {PARAMETER_FORMAT_VERSION}"]
    for r in RECORDS:
        lines.append(f"#define WTMRC_R_{r.name} {r.number}  /* {r.direction}, {r.unit}: {r.description} */")
    lines += ["", "#endif", ""]
    return "\n".join(lines)


def compiler(cc: str | None = None) -> list[str]:
    """The C compiler command: ``cc``, else ``$CC``, else ``cc`` (split like a shell; its program must exist).

    Raises
    ------
    wtmrc.exceptions.ExportError
        If the program is not found, naming it and what to install.
    """
    spec = cc if cc is not None else (os.environ.get("CC") or "cc")
    words = shlex.split(spec)
    if not words or shutil.which(words[0]) is None:
        raise ExportError(f"no C compiler: {spec!r} (CC) was not found; {INSTALL_HINT}")
    return words


def compile_library(source: Path, output: Path, *, cc: str | None = None, libraries=("m",)) -> Path:
    """Compile ``source`` (with its header beside it) into the shared library ``output``.

    ``libraries``: linked as ``-lNAME`` after the source (default libm only, the export's).

    Raises
    ------
    wtmrc.exceptions.ExportError
        No compiler, or the compile failed (its first error line in the message).
    """
    source, output = Path(source).resolve(), Path(output).resolve()  # the compiler runs in the source's folder
    cmd = compiler(cc) + list(DISCON_COMPILE_FLAGS) + ["-o", str(output), str(source)] + [f"-l{n}" for n in libraries]
    try:
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=120, cwd=str(Path(source).parent))
    except OSError as exc:
        raise ExportError(f"the C compiler {cmd[0]!r} could not run: {exc.strerror or exc}; {INSTALL_HINT}") from None
    except subprocess.TimeoutExpired:
        raise ExportError(f"the C compiler {cmd[0]!r} took more than 120 s") from None
    if done.returncode != 0:
        errors = [ln for ln in (done.stderr or done.stdout).splitlines() if "error" in ln.lower()]
        first = errors[0] if errors else (done.stderr or done.stdout or "no output").strip().splitlines()[0]
        raise ExportError(f"compiling {Path(source).name} failed ({cmd[0]} exit {done.returncode}): {first.strip()}")
    return Path(output)


def cached_library(source: bytes, header: str, *, source_name: str = DISCON_SOURCE,
                   library_name: str = DISCON_LIBRARY, cc: str | None = None, libraries=("m",)) -> Path:
    """The library compiled from C ``source`` and its ``header`` (:data:`DISCON_HEADER`), compiled once.

    Kept under ``cache_dir() / "discon" / <sha256 of source, header and compile command>``
    (:func:`wtmrc.design.cache.cache_dir`; deleting it is always safe); a compile that fails leaves nothing
    there. Callers copy the file (or load it) from the returned path.

    Raises
    ------
    wtmrc.exceptions.ExportError
        No C compiler, or the compile failed.
    """
    command = [*compiler(cc), *DISCON_COMPILE_FLAGS, *(f"-l{n}" for n in libraries)]
    digest = hashlib.sha256(b"wtmrc-c-library-1\0" + source + b"\0" + header.encode() + b"\0"
                            + "\0".join(command).encode()).hexdigest()
    target = cache_dir() / "discon" / digest / library_name
    if target.is_file():
        return target
    target.parent.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix=".wtmrc-compile-", dir=target.parent))
    try:
        (work / source_name).write_bytes(source)
        write_text(work / DISCON_HEADER, header)
        compile_library(work / source_name, work / library_name, cc=cc, libraries=libraries)
        os.replace(work / library_name, target)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return target


def export_discon(controller, folder, *, references=None, beta_max: float | None = None, title: str = "",
                  tau_T_g: float | None = None, fault=None, cc: str | None = None) -> dict:
    """Write the source, header, compiled library and parameter file of ``controller`` into ``folder``.

    Parameters
    ----------
    controller : EstimatedMeasurements or MRCPDCController
        See :func:`wtmrc.export.parameters.exported_controller`.
    folder : str or os.PathLike
        A writable folder, created if missing (files in it of the same names are replaced).
    references, beta_max, title, tau_T_g, fault
        See :func:`wtmrc.export.parameters.parameter_text` (default: the design's reference model and no
        fault interval, the file as without these options).
    cc : str, optional
        The C compiler (default ``$CC``, else ``cc``).

    Returns
    -------
    dict
        ``source``, ``header``, ``library``, ``parameters``: the paths written.

    Raises
    ------
    wtmrc.exceptions.ExportError
        An unsupported controller, no C compiler or a failed compile; nothing is
        then left in ``folder``.
    """
    compiler(cc)  # before any work
    if fault is not None and not isinstance(fault, FaultInterval):
        raise TypeError(f"fault must be a FaultInterval or None, got {type(fault).__name__}")
    if tau_T_g is not None:
        check_positive("tau_T_g", tau_T_g)
    folder = check_output_dir("folder", folder)
    options = {"references": references, "title": title, "tau_T_g": tau_T_g, "fault": fault}
    if beta_max is not None:
        options["beta_max"] = beta_max
    tmp = Path(tempfile.mkdtemp(prefix=".wtmrc-export-", dir=folder))
    try:
        write_parameters(tmp / DISCON_PARAMETERS, controller, **options)
        source, header = Path(__file__).with_name(DISCON_SOURCE).read_bytes(), header_text()
        (tmp / DISCON_SOURCE).write_bytes(source)
        write_text(tmp / DISCON_HEADER, header)
        shutil.copyfile(cached_library(source, header, cc=cc), tmp / DISCON_LIBRARY)
        out = {}
        for key, name in (("source", DISCON_SOURCE), ("header", DISCON_HEADER), ("parameters", DISCON_PARAMETERS),
                          ("library", DISCON_LIBRARY)):
            os.replace(tmp / name, folder / name)
            out[key] = folder / name
        return out
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
