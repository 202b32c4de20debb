"""An OpenFAST case of the NREL 5 MW, written from the model files of the ``rosco`` wheel.

The model is the land-based NREL 5 MW that ships in NREL's PyPI wheel ``rosco`` 2.10.6,
``Examples/Test_Cases/NREL-5MW/`` (FAST certification test 18, kept current by ROSCO and
written for OpenFAST 5: ElastoDyn with tower and blade modes, AeroDyn 15, InflowWind,
ServoDyn). :func:`write_case` copies it into a case folder and edits, in OpenFAST's keyed
input lines ``VALUE  KEY - comment``, only what a run needs:

* the ``.fst``: ``TMax``, ``DT``, the binary output (``OutFileFmt = 4``, uncompressed:
  the channels as float64), ``DT_Out``, no echo and no summary files;
* ServoDyn: the controller as a Bladed-style DISCON library (``DLL_FileName``,
  ``DLL_InFile``, ``DLL_DT``), its parameter file (and the library, unless it must stay where
  it is: :class:`CaseController`) copied into ``controller/``;
* InflowWind: the wind as a uniform wind file (``WindType = 2``, ``wind.uni``) of a
  :class:`wtmrc.plant.WindSeries` at hub height, or a TurbSim full-field box (``WindType = 3``,
  ``wind.bts``; :func:`turbsim_input` writes TurbSim's input from the wheel's example);
* ElastoDyn: the initial rotor speed and pitch;
* the ``OutList`` of ElastoDyn, ServoDyn, InflowWind and AeroDyn: :data:`OUTPUT_CHANNELS`.

Everything else is the model as shipped (no shear, the yaw and tower DOFs on, BEM with
unsteady aerodynamics). This module writes files and runs nothing; :mod:`wtmrc.sim.openfast`
runs a case and reads its output. It uses no ``openfast_io`` (NREL's reader and writer on
PyPI pulls in ROSCO's toolbox dependencies); the edits are the few keyed lines above.
"""

from __future__ import annotations

import importlib.metadata
import math
import re
import shutil
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from wtmrc._validation import check_positive
from wtmrc.exceptions import OpenFASTCaseError
from wtmrc.plant.wind import WindSeries, check_wind_series

__all__ = ["TURBSIM_TEMPLATE", "turbsim_input", "MODEL_FOLDER", "MODEL_FST", "OUTPUT_CHANNELS", "CASE_NAME", "CaseController", "model_folder",
           "set_keys", "key_value", "set_outlist", "uniform_wind_text", "write_case", "OpenFASTCase"]

#: The model's folder inside the ``rosco`` distribution, and its ``.fst``.
MODEL_FOLDER = "Examples/Test_Cases/NREL-5MW"
MODEL_FST = "NREL-5MW.fst"
#: The TurbSim input file of the rosco distribution that :func:`turbsim_input` edits (IEC Kaimal, class B, 90 m hub).
TURBSIM_TEMPLATE = "Examples/Test_Cases/Wind/90m_12mps_twr.inp"
#: The root name of a written case (``wtmrc.fst``, its output ``wtmrc.outb``).
CASE_NAME = "wtmrc"
#: The model's input files by module (the names the shipped ``.fst`` gives them).
_FILES = {"elastodyn": "NRELOffshrBsline5MW_Onshore_ElastoDyn.dat",
          "servodyn": "NRELOffshrBsline5MW_Onshore_ServoDyn.dat",
          "inflowwind": "NRELOffshrBsline5MW_InflowWind.dat",
          "aerodyn": "NRELOffshrBsline5MW_Onshore_AeroDyn15.dat"}
#: The output channels a case asks of each module (OpenFAST's names; units as OpenFAST writes them).
OUTPUT_CHANNELS = {
    "elastodyn": ("RotSpeed", "GenSpeed", "BldPitch1", "RotTorq", "TwrBsMxt", "TwrBsMyt", "RootMxb1", "RootMyb1"),
    "servodyn": ("GenPwr", "GenTq"),
    "inflowwind": ("Wind1VelX",),
    "aerodyn": ("RtVAvgxh",),
}
#: The model files a case needs (the rest of the folder: BeamDyn, IceDyn, README, ROSCO's own files, is
#: not copied).
_COPIED = (MODEL_FST, *_FILES.values(), "NRELOffshrBsline5MW_Onshore_ElastoDyn_Tower.dat",
           "NRELOffshrBsline5MW_Blade.dat", "NRELOffshrBsline5MW_AeroDyn_blade.dat", "Airfoils")
#: A line ``VALUE  KEY - comment``: the value (a quoted string or one word), the key.
_KEYED = re.compile(r'^(\s*)("[^"]*"|\S+)(\s+)([A-Za-z_][A-Za-z0-9_()]*)(\s.*|)$')


def model_folder() -> Path:
    """The NREL 5 MW OpenFAST model of the installed ``rosco`` wheel (:data:`MODEL_FOLDER`).

    Raises
    ------
    wtmrc.exceptions.OpenFASTCaseError
        If ``rosco`` is not installed or its distribution has no such folder.
    """
    try:
        dist = importlib.metadata.distribution("rosco")
    except importlib.metadata.PackageNotFoundError:
        raise OpenFASTCaseError("the NREL 5 MW OpenFAST model ships in the rosco wheel, which is not installed; "
                                "install it with `pip install --no-deps rosco==2.10.6`") from None
    folder = Path(dist.locate_file(MODEL_FOLDER))
    if not (folder / MODEL_FST).is_file():
        raise OpenFASTCaseError(f"the installed rosco distribution has no {MODEL_FOLDER}/{MODEL_FST} "
                                f"(looked in {folder}); reinstall `pip install --no-deps rosco==2.10.6`")
    return folder


def _format(value) -> str:
    if isinstance(value, bool):
        return "True" if value else "False"
    if isinstance(value, Path):
        return f'"{value.as_posix()}"'
    if isinstance(value, str):
        return value if value.startswith('"') else f'"{value}"'
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    return format(float(value), ".12g")


def set_keys(text: str, values: dict, *, what: str = "input file") -> str:
    """``text`` with the value of each keyed line ``VALUE  KEY - comment`` of ``values`` replaced.

    Parameters
    ----------
    text : str
        An OpenFAST input file.
    values : dict
        ``{KEY: value}``: a str is written quoted (unless it already is), a bool as True/False,
        a number as Python's shortest repr, a Path quoted with forward slashes. The first line of each
        key is changed; the rest of the line (spacing, key, comment) is kept.
    what : str
        The file's name for the error message.

    Raises
    ------
    wtmrc.exceptions.OpenFASTCaseError
        If a key has no line in ``text``.
    """
    lines = text.splitlines(keepends=True)
    done = set()
    for i, line in enumerate(lines):
        body = line.rstrip("\r\n")
        m = _KEYED.match(body)
        if m is None or m.group(4) not in values or m.group(4) in done:
            continue
        key = m.group(4)
        lines[i] = f"{m.group(1)}{_format(values[key])}{m.group(3)}{key}{m.group(5)}{line[len(body):]}"
        done.add(key)
    missing = [k for k in values if k not in done]
    if missing:
        raise OpenFASTCaseError(f"{what} has no line 'VALUE  {missing[0]} - ...'; keys to set: {', '.join(values)}")
    return "".join(lines)


def key_value(text: str, key: str) -> str:
    """The value (as written, quotes removed) of the first keyed line of ``key`` in ``text``.

    Raises
    ------
    wtmrc.exceptions.OpenFASTCaseError
        If there is no such line.
    """
    for line in text.splitlines():
        m = _KEYED.match(line)
        if m is not None and m.group(4) == key:
            return m.group(2).strip('"')
    raise OpenFASTCaseError(f"no line 'VALUE  {key} - ...'")


def set_outlist(text: str, channels, *, what: str = "input file") -> str:
    """``text`` with the lines between its ``OutList`` line and the closing ``END`` replaced by ``channels``.

    Raises
    ------
    wtmrc.exceptions.OpenFASTCaseError
        If ``text`` has no ``OutList`` line followed by an ``END`` line.
    """
    lines = text.splitlines(keepends=True)
    start = next((i for i, ln in enumerate(lines) if re.match(r"^\s*OutList\b", ln)), None)
    if start is None:
        raise OpenFASTCaseError(f"{what} has no OutList line")
    end = next((i for i in range(start + 1, len(lines)) if lines[i].lstrip().upper().startswith("END")), None)
    if end is None:
        raise OpenFASTCaseError(f"{what}: the OutList has no closing END line")
    return "".join(lines[:start + 1] + [f'"{c}"\n' for c in channels] + lines[end:])


def uniform_wind_text(wind: WindSeries, *, t_end: float | None = None) -> str:
    """InflowWind's uniform wind file (``WindType = 2``) of ``wind``: the horizontal speed at the reference
    height, no direction, shear or gust (columns Time, Wind Speed, Wind Dir, Vert Speed, Horiz Shear, Vert
    Shear, LinV Shear, Gust Speed).

    ``t_end``: where the series ends before it, its last speed is held there (InflowWind holds the last
    line too; written out so that the file covers the run).
    """
    check_wind_series(wind)
    t, v = np.asarray(wind.time, dtype=float), np.asarray(wind.wind_speed, dtype=float)
    if t_end is not None and t[-1] < t_end:
        t, v = np.append(t, t_end), np.append(v, v[-1])
    head = ["! wtmrc: a WindSeries as InflowWind's uniform wind (hub-height horizontal speed only)",
            f"! {wind.name or 'wind'}: {len(t)} samples, {t[0]:.6g} to {t[-1]:.6g} s",
            "! Time  Wind  Wind  Vert.  Horiz.  Vert.  LinV  Gust",
            "!       Speed Dir   Speed  Shear   Shear  Shear Speed",
            "! (s)   (m/s) (deg) (m/s)  (-)     (-)    (-)   (m/s)"]
    rows = [f"{ti!r}\t{vi!r}\t0\t0\t0\t0\t0\t0" for ti, vi in zip(t.tolist(), v.tolist())]
    return "\n".join(head + rows) + "\n"


@dataclass(frozen=True)
class CaseController:
    """A Bladed-style DISCON controller for a case: its library, its input file and the files beside it.

    Parameters
    ----------
    name : str
        A label (``"rosco"``, ``"mrc-2dof"``).
    library : Path
        The shared library (``DISCON`` entry point).
    infile : Path
        The parameter file ServoDyn passes to it (``DLL_InFile``).
    files : tuple of Path
        Further files the parameter file names by a path relative to itself (ROSCO's ``PerfFileName``):
        copied beside the copy of ``infile``.
    copy_library : bool
        Copy the library into the case (default). False: ServoDyn loads it where it is, by its absolute
        path, for a library that finds its own dependencies relative to its location (the ``rosco``
        wheel's ``libdiscon.so`` loads its bundled libgfortran through ``RPATH $ORIGIN/../../rosco.libs``).
    external : tuple of Path
        Further files loaded where they are, by the absolute path a file of the case names them with
        (an inner library of :func:`wtmrc.sim.openfast_shim.torque_removal`): not copied; the case's
        digest hashes their bytes, not their paths (:attr:`OpenFASTCase.external`).
    """

    name: str
    library: Path
    infile: Path
    files: tuple = ()
    copy_library: bool = True
    external: tuple = ()

    def __post_init__(self):
        for what, path in (("library", self.library), ("infile", self.infile),
                           *(("files", f) for f in self.files), *(("external", f) for f in self.external)):
            if not Path(path).is_file():
                raise OpenFASTCaseError(f"controller {self.name!r}: {what} {str(path)!r} is not a file")


@dataclass(frozen=True)
class OpenFASTCase:
    """A written case: its folder and ``.fst``, the settings it was written with, the files written
    (relative paths, sorted: what the case is, without anything a run leaves beside them) and the files
    outside the folder it loads (``external``: a library not copied, by absolute path)."""

    folder: Path
    fst: Path
    duration: float
    dt: float
    controller_dt: float
    output_dt: float
    files: tuple = ()
    external: tuple = ()


def _check_steps(duration: float, dt: float, controller_dt: float, output_dt: float) -> None:
    for name, value in (("controller_dt", controller_dt), ("output_dt", output_dt)):
        ratio = value / dt
        if abs(ratio - round(ratio)) > 1e-9 * ratio or round(ratio) < 1:
            raise OpenFASTCaseError(f"{name} = {value!r} s is not a whole multiple of dt = {dt!r} s "
                                    "(ServoDyn calls the controller, and OpenFAST writes, every k-th step)")
    if duration < 2 * output_dt:
        raise OpenFASTCaseError(f"duration = {duration!r} s is shorter than two output steps ({output_dt!r} s)")


def write_case(folder, wind: WindSeries, controller: CaseController, *, duration: float, rotor_speed: float,
               pitch: float, dt: float = 0.005, controller_dt: float = 0.01, output_dt: float = 0.01,
               model=None) -> OpenFASTCase:
    """Write the NREL 5 MW case of ``wind`` and ``controller`` into ``folder`` (created; files replaced).

    Parameters
    ----------
    folder : str or os.PathLike
        The case folder.
    wind : WindSeries or Path
        The hub-height wind (uniform over the rotor: InflowWind's uniform wind file), or the path of a
        TurbSim full-field box (``.bts``, :func:`wtmrc.sim.openfast.turbsim_box`), copied into the case
        as ``wind.bts`` (``WindType = 3``).
    controller : CaseController
        The DISCON controller: the library, its parameter file and their files are copied into
        ``folder/controller/``, so the case holds everything it runs.
    duration : float
        ``TMax``, s.
    rotor_speed : float
        Initial rotor speed, rad/s (ElastoDyn ``RotSpeed``, rpm in the file).
    pitch : float
        Initial collective pitch, rad (ElastoDyn ``BlPitch(1..3)``, degrees in the file).
    dt : float
        OpenFAST's step (``DT``), s. The model ships 0.00625 s; the default 0.005 s divides the
        controller's 0.01 s.
    controller_dt : float
        ServoDyn's ``DLL_DT``: the controller's communication interval, a multiple of ``dt`` (the MRC
        library exported by ``wtmrc export-discon`` samples at 0.01 s and refuses another interval).
    output_dt : float
        ``DT_Out``, a multiple of ``dt``.
    model : path, optional
        The model folder (default :func:`model_folder`).

    Returns
    -------
    OpenFASTCase

    Raises
    ------
    wtmrc.exceptions.OpenFASTCaseError
        A step that does not divide, a model file without a key to edit, a missing controller file.
    """
    duration, dt = check_positive("duration", duration), check_positive("dt", dt)
    controller_dt, output_dt = check_positive("controller_dt", controller_dt), check_positive("output_dt", output_dt)
    check_positive("rotor_speed", rotor_speed)
    _check_steps(duration, dt, controller_dt, output_dt)
    model = Path(model) if model is not None else model_folder()
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    for name in _COPIED:
        source, target = model / name, folder / name
        if source.is_dir():
            shutil.rmtree(target, ignore_errors=True)
            shutil.copytree(source, target)
        else:
            shutil.copyfile(source, target)
    ctl_dir = folder / "controller"
    shutil.rmtree(ctl_dir, ignore_errors=True)
    ctl_dir.mkdir()
    if controller.copy_library:
        library = ctl_dir / Path(controller.library).name
        shutil.copyfile(controller.library, library)
        dll_name, external = f"controller/{library.name}", ()
    else:
        library = Path(controller.library).resolve()
        dll_name, external = library, (library,)
    external += tuple(Path(p).resolve() for p in controller.external)
    infile = ctl_dir / Path(controller.infile).name
    shutil.copyfile(controller.infile, infile)
    for extra in controller.files:
        shutil.copyfile(extra, ctl_dir / Path(extra).name)

    def edit(name: str, values: dict, channels=None) -> None:
        path = folder / name
        text = set_keys(path.read_text(encoding="latin-1"), values, what=name)
        if channels is not None:
            text = set_outlist(text, channels, what=name)
        path.write_text(text, encoding="latin-1")

    edit(MODEL_FST, {"Echo": False, "TMax": duration, "DT": dt, "SumPrint": False, "SttsTime": max(duration, 1.0),
                     "DT_Out": output_dt, "TStart": 0.0, "OutFileFmt": 4})
    (folder / MODEL_FST).rename(folder / f"{CASE_NAME}.fst")
    edit(_FILES["servodyn"], {"DLL_FileName": dll_name, "DLL_InFile": f"controller/{infile.name}",
                              "DLL_DT": controller_dt, "SumPrint": False}, OUTPUT_CHANNELS["servodyn"])
    for stale in ("wind.uni", "wind.bts"):
        (folder / stale).unlink(missing_ok=True)
    if isinstance(wind, WindSeries):
        wind_file = "wind.uni"
        (folder / wind_file).write_text(uniform_wind_text(wind, t_end=duration), encoding="ascii")
        inflow = {"WindType": 2, "Filename_Uni": wind_file, "RefHt_Uni": 90.0}
    else:
        if not (isinstance(wind, (str, Path)) and str(wind).endswith(".bts") and Path(wind).is_file()):
            raise OpenFASTCaseError(f"wind must be a WindSeries or the path of a TurbSim .bts file, got {wind!r}")
        wind_file = "wind.bts"
        shutil.copyfile(wind, folder / wind_file)
        inflow = {"WindType": 3, "FileName_BTS": wind_file}
    edit(_FILES["inflowwind"], {**inflow, "SumPrint": False}, OUTPUT_CHANNELS["inflowwind"])
    pitch_deg = math.degrees(float(pitch))
    edit(_FILES["elastodyn"], {"RotSpeed": float(rotor_speed) * 30.0 / math.pi, "BlPitch(1)": pitch_deg,
                               "BlPitch(2)": pitch_deg, "BlPitch(3)": pitch_deg, "SumPrint": False},
         OUTPUT_CHANNELS["elastodyn"])
    edit(_FILES["aerodyn"], {"SumPrint": False}, OUTPUT_CHANNELS["aerodyn"])
    written = [f"{CASE_NAME}.fst", wind_file, f"controller/{infile.name}",
               *(f"controller/{Path(p).name}" for p in controller.files)]
    if controller.copy_library:
        written.append(f"controller/{library.name}")
    for name in _COPIED[1:]:
        path = folder / name
        written += ([p.relative_to(folder).as_posix() for p in path.rglob("*") if p.is_file()] if path.is_dir()
                    else [name])
    return OpenFASTCase(folder, folder / f"{CASE_NAME}.fst", duration, dt, controller_dt, output_dt,
                        tuple(sorted(set(written))), external)


def turbsim_input(wind_speed: float, *, seed: int, duration: float, grid_points: int = 15, grid_size: float = 145.0,
                  time_step: float = 0.05, turbulence: str = "B") -> str:
    """TurbSim's input for an IEC normal-turbulence (Kaimal) box at the NREL 5 MW's 90 m hub.

    The ``rosco`` wheel's example (:data:`TURBSIM_TEMPLATE`: IECKAI, NTM, 61400-1 Ed. 3, power-law
    profile) with the mean speed ``URef``, ``RandSeed1 = seed``, ``AnalysisTime = UsableTime = duration``,
    a square grid of ``grid_points`` by ``grid_points`` over ``grid_size`` m (default 15 x 15 over 145 m,
    about 10 m between points, where the example has 31 x 31: a 100 s box at 16 m/s took about 10 s
    here), ``time_step`` and the IEC turbulence category; the ``.bts`` holds the tower points below the
    grid too, which AeroDyn's tower nodes need. A TurbSim seed gives another realisation than the same
    seed of :func:`wtmrc.plant.turbulent_wind`: the two generators differ.
    """
    check_positive("wind_speed", wind_speed)
    check_positive("duration", duration)
    if int(grid_points) != grid_points or grid_points < 3:
        raise OpenFASTCaseError(f"grid_points must be an integer >= 3, got {grid_points!r}")
    text = Path(importlib.metadata.distribution("rosco").locate_file(TURBSIM_TEMPLATE)).read_text(encoding="latin-1")
    return set_keys(text, {"RandSeed1": int(seed), "WrADTWR": True, "WrADFF": True, "NumGrid_Z": int(grid_points),
                           "NumGrid_Y": int(grid_points), "TimeStep": float(time_step),
                           "AnalysisTime": float(duration), "UsableTime": float(duration),
                           "GridHeight": float(grid_size), "GridWidth": float(grid_size), "URef": float(wind_speed),
                           "IECturbc": turbulence}, what=TURBSIM_TEMPLATE)
