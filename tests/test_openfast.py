"""OpenFAST as an optional plant: the case writer, the binary-output reader, the runs.

The writer and reader tests need no OpenFAST: the reader is checked on ``.outb`` files this test
writes byte by byte as OpenFAST's ``WrBinFAST`` (modules/nwtc-library/src/NWTC_IO.f90, v5.0.0) does.
The runs need an OpenFAST 5 executable (``python3 dev.py openfast``) and are skipped without one.
"""

from __future__ import annotations

import math
import struct
from pathlib import Path

import numpy as np
import pytest

from wtmrc.control.discon import rosco_library
from wtmrc.exceptions import OpenFASTCaseError, OpenFASTFailed, OpenFASTNotFound
from wtmrc.plant.wind import WindSeries, constant_wind
from wtmrc.sim import openfast as of
from wtmrc.sim.openfast_case import (
    OUTPUT_CHANNELS,
    key_value,
    model_folder,
    set_keys,
    set_outlist,
    uniform_wind_text,
    write_case,
)
from wtmrc.study import openfast_runs as runs
from wtmrc.study.scenarios import frt, gust, turbulent_run

# ------------------------------------------------------------------------------------------------
# A writer of FAST's binary output, as WrBinFAST writes it (stream access, little-endian)
# ------------------------------------------------------------------------------------------------


def _pad(text: str, width: int) -> bytes:
    return text.ljust(width)[:width].encode("latin-1")


def write_outb(path: Path, names, units, time, values, file_id: int) -> None:
    """``values``: (steps, channels) without time; ``names``/``units`` with ``Time`` first."""
    values = np.asarray(values, dtype=np.float64)
    n_steps, n_channels = values.shape
    width = max(max(len(n) for n in names), max(len(u) for u in units)) if file_id == 4 else 10
    out = [struct.pack("<h", file_id)]
    if file_id == 4:
        out.append(struct.pack("<h", width))
    out.append(struct.pack("<ii", n_channels, n_steps))
    if file_id == 1:
        t_min, t_max = float(np.min(time)), float(np.max(time))
        t_scale = 131071.0 / (t_max - t_min)
        t_offset = -65536.0 - t_scale * t_min
        out.append(struct.pack("<dd", t_scale, t_offset))
    else:
        out.append(struct.pack("<dd", float(time[0]), float(time[1] - time[0])))
    if file_id != 3:
        lo, hi = values.min(axis=0).astype(np.float32), values.max(axis=0).astype(np.float32)
        scale = (np.float32(65535.0) / (hi - lo)).astype(np.float32)
        offset = (np.float32(-32768.0) - scale * lo).astype(np.float32)
        out += [scale.astype("<f4").tobytes(), offset.astype("<f4").tobytes()]
    desc = "Predictions were generated on a test machine using OpenFAST-v5.0.0"
    out += [struct.pack("<i", len(desc)), desc.encode()]
    out += [b"".join(_pad(n, width) for n in names), b"".join(_pad(u, width) for u in units)]
    if file_id == 1:
        out.append(np.rint(t_scale * np.asarray(time) + t_offset).astype("<i4").tobytes())
    if file_id == 3:
        out.append(values.astype("<f8").tobytes())
    else:
        packed = np.clip(np.rint(scale * values.astype(np.float32) + offset), -32768, 32767).astype("<i2")
        out.append(packed.tobytes())
    path.write_bytes(b"".join(out))


NAMES = ["Time", "RotSpeed", "GenTq"]
UNITS = ["(s)", "(rpm)", "(kN-m)"]
TIME = np.arange(0.0, 1.0, 0.01)
VALUES = np.column_stack([12.1 + 0.1 * np.sin(TIME), 43.09 + np.cos(3 * TIME)])


def test_reader_returns_the_unpacked_channels_exactly(tmp_path):
    path = tmp_path / "x.outb"
    write_outb(path, NAMES, UNITS, TIME, VALUES, 3)
    channels, units = of.read_outb(path)
    assert list(channels) == NAMES and units == dict(zip(NAMES, UNITS))
    np.testing.assert_array_equal(channels["RotSpeed"], VALUES[:, 0])
    np.testing.assert_array_equal(channels["GenTq"], VALUES[:, 1])
    np.testing.assert_allclose(channels["Time"], TIME, rtol=0, atol=1e-12)


@pytest.mark.parametrize("file_id", [1, 2, 4])
def test_reader_unpacks_the_int16_formats_to_their_resolution(tmp_path, file_id):
    path = tmp_path / "x.outb"
    write_outb(path, NAMES, UNITS, TIME, VALUES, file_id)
    channels, _ = of.read_outb(path)
    for k, name in enumerate(NAMES[1:]):
        step = (VALUES[:, k].max() - VALUES[:, k].min()) / 65535.0  # one count of the packed channel
        np.testing.assert_allclose(channels[name], VALUES[:, k], rtol=0, atol=step)
        assert np.max(np.abs(channels[name] - VALUES[:, k])) > 0  # packed: not exact (checks the branch)
    np.testing.assert_allclose(channels["Time"], TIME, rtol=0, atol=1e-5)


def test_reader_refuses_a_truncated_file_and_an_unknown_format(tmp_path):
    path = tmp_path / "x.outb"
    write_outb(path, NAMES, UNITS, TIME, VALUES, 3)
    path.write_bytes(path.read_bytes()[:-8])
    with pytest.raises(OpenFASTCaseError, match="values expected"):
        of.read_outb(path)
    path.write_bytes(struct.pack("<h", 7) + b"\0" * 64)
    with pytest.raises(OpenFASTCaseError, match="unknown FAST binary format ID 7"):
        of.read_outb(path)


def test_si_columns_convert_rpm_and_kilo_units_and_check_the_unit(tmp_path):
    names = ["Time"] + [ch for ch, _, _ in list(of.OPENFAST_COLUMNS.values())[1:]]
    units = ["(s)"] + [u for _, u, _ in list(of.OPENFAST_COLUMNS.values())[1:]]
    values = np.tile(np.linspace(1.0, 2.0, len(names) - 1), (5, 1))
    path = tmp_path / "x.outb"
    write_outb(path, names, units, np.arange(5) * 0.01, values, 3)
    cols = of._si_columns(*of.read_outb(path), path)
    assert cols["rotor_speed"][0] == pytest.approx(values[0, names.index("RotSpeed") - 1] * math.pi / 30, rel=1e-15)
    assert cols["tower_base_fa_moment"][0] == pytest.approx(values[0, names.index("TwrBsMyt") - 1] * 1e3, rel=1e-15)
    assert cols["electrical_power"][0] == pytest.approx(values[0, names.index("GenPwr") - 1] * 1e3, rel=1e-15)
    units[names.index("GenTq")] = "(N-m)"
    write_outb(path, names, units, np.arange(5) * 0.01, values, 3)
    with pytest.raises(OpenFASTCaseError, match="'GenTq' is in \\(N-m\\), expected \\(kN-m\\)"):
        of._si_columns(*of.read_outb(path), path)


# ------------------------------------------------------------------------------------------------
# The keyed-line editor and the case writer
# ------------------------------------------------------------------------------------------------

SAMPLE = ('------- header -------\n'
          '         60   TMax            - Total run time (s)\n'
          '"DISCON_LIB_PATH"    DLL_FileName - Name of the library\n'
          '          0   BlPitch(1)  - Blade 1 initial pitch (degrees)\n'
          '              OutList      - The next line(s)\n'
          '"GenPwr"                  - power\n'
          'END of input file\n')


def test_set_keys_replaces_only_the_value_and_keeps_the_comment():
    text = set_keys(SAMPLE, {"TMax": 20.0, "DLL_FileName": "controller/lib.so", "BlPitch(1)": 11.5})
    assert "         20   TMax            - Total run time (s)\n" in text
    assert '"controller/lib.so"    DLL_FileName - Name of the library\n' in text
    assert key_value(text, "BlPitch(1)") == "11.5" and key_value(text, "DLL_FileName") == "controller/lib.so"
    assert text.splitlines()[0] == SAMPLE.splitlines()[0]
    with pytest.raises(OpenFASTCaseError, match="no line 'VALUE  DT - ...'"):
        set_keys(SAMPLE, {"DT": 0.005})


def test_set_outlist_replaces_the_channels_up_to_end():
    text = set_outlist(SAMPLE, ["GenTq", "GenPwr"])
    assert text.endswith('OutList      - The next line(s)\n"GenTq"\n"GenPwr"\nEND of input file\n')
    with pytest.raises(OpenFASTCaseError, match="no OutList"):
        set_outlist("1 TMax - x\n", ["A"])


def test_uniform_wind_file_holds_the_series_and_covers_the_run():
    wind = WindSeries([0.0, 0.05, 0.1], [15.0, 15.5, 16.25], name="w")
    rows = [ln.split("\t") for ln in uniform_wind_text(wind, t_end=0.5).splitlines() if not ln.startswith("!")]
    assert [(float(r[0]), float(r[1])) for r in rows] == [(0.0, 15.0), (0.05, 15.5), (0.1, 16.25), (0.5, 16.25)]
    assert all(len(r) == 8 and r[2:] == ["0"] * 6 for r in rows)


@pytest.fixture(scope="module")
def written_case(tmp_path_factory):
    root = tmp_path_factory.mktemp("case")
    ctl = runs.case_controller("rosco", root / "ctl")
    wind = constant_wind(16.0, 10.0, 0.05)
    return write_case(root / "case", wind, ctl, duration=10.0, rotor_speed=1.2671090369478832, pitch=0.2)


def test_the_written_case_edits_the_keys_it_needs(written_case):
    folder = written_case.folder
    fst = (folder / "wtmrc.fst").read_text()
    assert [key_value(fst, k) for k in ("TMax", "DT", "DT_Out", "OutFileFmt", "Echo")] == \
        ["10", "0.005", "0.01", "4", "False"]
    servo = (folder / "NRELOffshrBsline5MW_Onshore_ServoDyn.dat").read_text()
    assert Path(key_value(servo, "DLL_FileName")) == rosco_library().resolve()  # where its own libraries are
    assert written_case.external == (rosco_library().resolve(),)
    assert key_value(servo, "DLL_InFile") == "controller/DISCON.IN" and key_value(servo, "DLL_DT") == "0.01"
    inflow = (folder / "NRELOffshrBsline5MW_InflowWind.dat").read_text()
    assert key_value(inflow, "WindType") == "2" and key_value(inflow, "Filename_Uni") == "wind.uni"
    elasto = (folder / "NRELOffshrBsline5MW_Onshore_ElastoDyn.dat").read_text()
    assert float(key_value(elasto, "RotSpeed")) == pytest.approx(12.1, rel=1e-10)
    assert float(key_value(elasto, "BlPitch(3)")) == pytest.approx(math.degrees(0.2), rel=1e-10)
    for name, module in (("NRELOffshrBsline5MW_Onshore_ElastoDyn.dat", "elastodyn"),
                         ("NRELOffshrBsline5MW_Onshore_AeroDyn15.dat", "aerodyn")):
        text = (folder / name).read_text()
        listed = text.split("OutList", 1)[1].splitlines()[1:len(OUTPUT_CHANNELS[module]) + 2]
        assert listed == [f'"{c}"' for c in OUTPUT_CHANNELS[module]] + [listed[-1]] and listed[-1].startswith("END")
    disc = (folder / "controller" / "DISCON.IN").read_text(encoding="latin-1")
    assert "0                   ! LoggingLevel" in disc and (folder / "controller" / "Cp_Ct_Cq.NREL5MW.txt").is_file()
    # every file the model's .fst and modules name is in the case
    for name in ("NRELOffshrBsline5MW_Onshore_ElastoDyn_Tower.dat", "NRELOffshrBsline5MW_Blade.dat",
                 "NRELOffshrBsline5MW_AeroDyn_blade.dat", "Airfoils/DU21_A17.dat"):
        assert name in written_case.files and (folder / name).is_file()


def test_the_case_digest_ignores_what_a_run_leaves_and_sees_every_input(written_case, tmp_path):
    exe = tmp_path / "openfast"
    exe.write_bytes(b"not really")
    key = of.case_digest(written_case, exe, "v5.0.0")
    (written_case.folder / "wtmrc.outb").write_bytes(b"left by a run")
    assert of.case_digest(written_case, exe, "v5.0.0") == key
    assert of.case_digest(written_case, exe, "v5.0.1") != key
    wind = written_case.folder / "wind.uni"
    before = wind.read_bytes()
    wind.write_bytes(before.replace(b"16.0", b"16.5", 1))
    assert of.case_digest(written_case, exe, "v5.0.0") != key
    wind.write_bytes(before)


def test_a_step_that_does_not_divide_the_controller_interval_is_refused(tmp_path):
    ctl = runs.case_controller("rosco", tmp_path / "ctl")
    with pytest.raises(OpenFASTCaseError, match="controller_dt = 0.01 s is not a whole multiple of dt = 0.00625"):
        write_case(tmp_path / "case", constant_wind(16.0, 5.0), ctl, duration=5.0, rotor_speed=1.2, pitch=0.2,
                   dt=0.00625)


def test_the_turbulent_wind_is_the_series_of_wtmrcs_own_scenario():
    _, wind, _ = turbulent_run(16.0, seed=3, duration=20.0, controller="pi")
    assert runs.scenario_wind("turbulent", 16.0, seed=3, duration=20.0) == wind


def test_the_model_ships_in_the_rosco_wheel():
    assert (model_folder() / "NREL-5MW.fst").is_file()


def test_find_openfast_names_the_build_command(monkeypatch, tmp_path):
    monkeypatch.setenv("WTMRC_OPENFAST", str(tmp_path))  # a folder without openfast
    with pytest.raises(OpenFASTNotFound, match="python3 dev.py openfast"):
        of.find_openfast()
    fake = tmp_path / "openfast"
    fake.write_text("#!/bin/sh\necho 'OpenFAST-v4.2.1'\n")
    fake.chmod(0o755)
    with pytest.raises(OpenFASTNotFound, match="is OpenFAST v4.2.1; the NREL 5 MW model needs OpenFAST 5"):
        of.find_openfast()


# ------------------------------------------------------------------------------------------------
# Runs (need OpenFAST 5)
# ------------------------------------------------------------------------------------------------


def _openfast_or_skip():
    try:
        return of.find_openfast()
    except OpenFASTNotFound as exc:
        pytest.skip(str(exc))


@pytest.fixture()
def fresh_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("WTMRC_OPENFAST_CACHE_DIR", str(tmp_path / "runs"))
    return tmp_path / "runs"


#: ROSCO on OpenFAST's NREL 5 MW holds rated rotor speed (12.1 rpm, Jonkman et al. 2009, NREL/TP-500-38060,
#: Table 1-1) at 16 m/s; its pitch there lies near wtmrc's steady state of the static c_Q table (11.97 deg),
#: not on it: a 20 s run of the shipped case ended at 11.2 deg (../shared/openfast/README.md), so the
#: tolerance is 1 deg, the size of the difference between the aeroelastic model and the table.
RATED_RPM = 12.1


def test_rosco_holds_rated_speed_at_16_ms_and_a_second_run_reads_the_cache(fresh_cache):
    exe = _openfast_or_skip()
    result = runs.openfast_run("steady", "rosco", wind_speed=16.0, duration=8.0, executable=exe)
    assert not result.cached and result.version.startswith("v5.")
    assert result.time[0] == 0.0 and result.time[-1] == pytest.approx(8.0)
    last = result.time >= 5.0
    rpm = np.mean(result.rotor_speed[last]) * 30 / math.pi
    assert rpm == pytest.approx(RATED_RPM, rel=0.01)
    _, pitch = runs.initial_state(16.0)
    assert abs(np.mean(result.pitch_deg[last]) - math.degrees(pitch)) < 1.0
    assert np.all(result.wind_speed == 16.0)
    assert 4.5e6 < np.mean(result.electrical_power[last]) < 5.5e6  # about rated power (5 MW)
    assert np.mean(result.tower_base_fa_moment[last]) > 1e7  # thrust bends the tower downwind: tens of MN m
    again = runs.openfast_run("steady", "rosco", wind_speed=16.0, duration=8.0, executable=exe)
    assert again.cached and again.key == result.key
    for name in result.columns:
        np.testing.assert_array_equal(again.data[name], result.data[name])


def test_the_mrc_library_runs_in_openfast_without_an_error(fresh_cache):
    exe = _openfast_or_skip()
    result = runs.openfast_run("steady", "mrc-2dof", wind_speed=16.0, duration=5.0, executable=exe)
    assert result.time[-1] == pytest.approx(5.0)
    assert np.all(np.isfinite(result.rotor_speed)) and np.all(result.rotor_speed > 0)
    assert result.generator_torque[0] == pytest.approx(43093.55, rel=1e-6)  # started at rated, not at 0


# ------------------------------------------------------------------------------------------------
# run_case with a stand-in executable (no OpenFAST needed): the cache, the failure path
# ------------------------------------------------------------------------------------------------

_FAKE = '''#!{python}
import sys
sys.path.insert(0, {root!r})
if sys.argv[1:] == ["-v"]:
    print(" OpenFAST-v5.0.0 (stand-in)")
    sys.exit(0)
if {fail!r}:
    print("FAST_Solution:SrvD_UpdateStates:a stand-in failure")
    print("Aborting OpenFAST.")
    sys.exit(1)
import numpy as np
from tests.test_openfast import write_outb
from wtmrc.sim.openfast import OPENFAST_COLUMNS
cols = list(OPENFAST_COLUMNS.values())
t = np.arange(0.0, 1.0 + 1e-9, 0.01)
values = np.column_stack([np.full_like(t, k + 1.0) for k in range(len(cols) - 1)])
write_outb(__import__("pathlib").Path("wtmrc.outb"), [c[0] for c in cols], [c[1] for c in cols], t, values, 3)
print("OpenFAST terminated normally.")
'''


def _fake_openfast(folder: Path, *, fail: bool = False) -> Path:
    exe = folder / "openfast"
    exe.write_text(_FAKE.format(python=__import__("sys").executable, root=str(Path(__file__).parents[1]), fail=fail))
    exe.chmod(0o755)
    return exe


def _run_fake(exe, tmp_path, **kwargs):
    ctl = runs.case_controller("rosco", tmp_path / "ctl")
    return of.run_case(constant_wind(16.0, 1.0), ctl, duration=1.0, rotor_speed=1.2671, pitch=0.2,
                       executable=exe, **kwargs)


def test_run_case_converts_stores_and_then_reads_the_cache(tmp_path, fresh_cache, monkeypatch):
    exe = _fake_openfast(tmp_path)
    first = _run_fake(exe, tmp_path)
    assert not first.cached and first.version == "v5.0.0" and len(list(fresh_cache.glob("*.npz"))) == 1
    assert first.rotor_speed[0] == pytest.approx(2.0 * math.pi / 30)  # channel 2 (RotSpeed) = 2 rpm
    assert first.generator_torque[0] == pytest.approx(4.0e3) and first.pitch_deg[0] == 5.0
    second = _run_fake(exe, tmp_path)
    assert second.cached and second.key == first.key and second.wall_time == first.wall_time
    monkeypatch.setenv("WTMRC_OPENFAST_NO_CACHE", "1")
    assert not _run_fake(exe, tmp_path).cached
    csv = tmp_path / "r.csv"
    first.to_csv(csv)
    assert csv.read_text().splitlines()[0].split(",") == list(of.OPENFAST_COLUMNS)


def test_a_failed_run_names_its_log_and_keeps_the_case(tmp_path, fresh_cache):
    exe = _fake_openfast(tmp_path, fail=True)
    with pytest.raises(OpenFASTFailed, match="exit 1.*FAST_Solution:SrvD_UpdateStates:a stand-in failure") as info:
        _run_fake(exe, tmp_path)
    assert info.value.log.is_file() and (info.value.log.parent / "wtmrc.fst").is_file()
    __import__("shutil").rmtree(info.value.log.parent)
    assert not (fresh_cache.exists() and list(fresh_cache.glob("*.npz")))  # nothing cached of a failure


def test_the_mrc_library_starts_at_its_torque_reference_when_no_torque_is_measured(tmp_path):
    """OpenFAST's ServoDyn sends the previous step's generator torque, 0 at its first call: the library
    takes that as not measured and starts at its torque reference (rated here), not at zero torque."""
    from wtmrc.control import avrswap
    from wtmrc.export.replay import DisconLibrary
    from wtmrc.plant.turbine import nrel5mw

    ctl = runs.case_controller("mrc-2dof", tmp_path, scenario="steady")
    params = nrel5mw()
    omega, pitch = runs.initial_state(16.0)
    lib = DisconLibrary(ctl.library, ctl.infile)
    fail, msg = lib.call(0, TIME=0.0, COMMUNICATION_INTERVAL=0.01, GENERATOR_SPEED=omega * params.n_G,
                         ROTOR_SPEED=omega, GENERATOR_TORQUE=0.0, HUB_WIND_SPEED=16.0, BLADE1_PITCH=pitch,
                         BLADE2_PITCH=pitch, BLADE3_PITCH=pitch)
    assert fail == 0, msg
    assert lib[avrswap.DEMANDED_GENERATOR_TORQUE] == pytest.approx(params.T_g_rated, rel=1e-6)
    assert lib[avrswap.DEMANDED_PITCH] == pytest.approx(pitch, rel=1e-6)


def test_the_command_refuses_bad_input_and_a_missing_openfast_with_exit_2(tmp_path, monkeypatch, capsys):
    from wtmrc import cli

    out = str(tmp_path / "out")
    assert cli.main(["openfast", "run", "storm", "--controller", "rosco", "--out", out]) == 2
    assert "SCENARIO must be one of turbulent, turbulent-rated, steady" in capsys.readouterr().err
    assert cli.main(["openfast", "run", "frt", "--controller", "rosco", "--out", out]) == 2
    err = capsys.readouterr().err
    assert "ROSCO has no torque-reference input" in err and "frt-remove-torque" in err and err.count("\n") == 1
    assert cli.main(["openfast", "run", "gust", "--controller", "mrc-2dof", "--seed", "4", "--out", out]) == 2
    assert "--seed applies to the turbulent scenarios only" in capsys.readouterr().err
    assert cli.main(["openfast", "run", "gust", "--controller", "rosco", "--fault-start", "20", "--out", out]) == 2
    assert "--fault-start applies to frt and frt-remove-torque only" in capsys.readouterr().err
    assert cli.main(["openfast", "run", "steady", "--controller", "pi", "--out", out]) == 2
    assert "--controller must be one of rosco, mrc-2dof" in capsys.readouterr().err
    monkeypatch.setenv("WTMRC_OPENFAST", str(tmp_path))
    assert cli.main(["openfast", "run", "steady", "--controller", "rosco", "--out", out]) == 2
    err = capsys.readouterr().err
    assert "no OpenFAST executable" in err and "python3 dev.py openfast" in err and err.count("\n") == 1


def test_the_command_writes_the_result_csv(tmp_path, fresh_cache, capsys):
    from wtmrc import cli

    exe = _openfast_or_skip()
    assert cli.main(["openfast", "run", "steady", "--controller", "rosco", "--duration", "2", "--out",
                     str(tmp_path)]) == 0
    lines = (tmp_path / "result.csv").read_text().splitlines()
    assert lines[0].split(",") == list(of.OPENFAST_COLUMNS) and len(lines) == 1 + 201
    assert "OpenFAST ran" in capsys.readouterr().err and exe.is_file()


def test_the_turbsim_input_edits_the_wheels_example():
    from wtmrc.sim.openfast_case import turbsim_input

    text = turbsim_input(14.0, seed=7, duration=60.0, grid_points=11)
    assert [key_value(text, k) for k in ("RandSeed1", "NumGrid_Z", "NumGrid_Y", "URef", "AnalysisTime",
                                         "UsableTime", "IECturbc", "TurbModel", "IEC_WindType", "WrADTWR")] == \
        ["7", "11", "11", "14", "60", "60", "B", "IECKAI", "NTM", "True"]


def test_a_full_field_box_runs_and_is_generated_once(fresh_cache):
    exe = _openfast_or_skip()
    result = runs.openfast_run("turbulent-full-field", "rosco", wind_speed=16.0, duration=3.0, executable=exe)
    assert result.time[-1] == pytest.approx(3.0) and np.std(result.wind_speed) > 0.1  # a turbulent hub wind
    boxes = list((fresh_cache / "boxes").glob("*.bts"))
    assert len(boxes) == 1
    mtime = boxes[0].stat().st_mtime_ns
    assert of.turbsim_box(16.0, seed=1, duration=3.0) == boxes[0] and boxes[0].stat().st_mtime_ns == mtime


# ------------------------------------------------------------------------------------------------
# The events: the gust and the fault ride throughs
# ------------------------------------------------------------------------------------------------


def test_the_gust_wind_is_the_series_of_wtmrcs_own_gust_scenario():
    run = gust(14.0, duration=20.0, controller="pi", output_dt=0.05)
    wind = runs.scenario_wind("gust", 14.0, duration=20.0)
    np.testing.assert_array_equal(wind.at(run.time), run.wind_speed)
    assert wind.wind_speed.min() < 13.0 and wind.wind_speed.max() > 18.0   # the EOG: 12.5 and 18.2 m/s (V_gust 5.7)
    assert runs.scenario_wind("frt-remove-torque", 16.0).wind_speed.tolist() == [16.0] * 201   # 10 s, 0.05 s


def test_the_event_scenarios_take_the_3dof_scenarios_durations_and_refuse_rosco_on_frt(tmp_path):
    assert (runs.default_duration("gust"), runs.default_duration("frt"), runs.default_duration("steady")) == \
        (30.0, 10.0, 100.0)
    assert runs.fault_interval() == (2.0, 2.15) and runs.fault_interval(20.0) == (20.0, 20.15)
    assert runs.default_duration("frt-remove-torque", 20.0) == 28.0     # as long after the fault as frt's 10 s
    with pytest.raises(ValueError, match="fault_start applies to frt and frt-remove-torque only, not to 'gust'"):
        runs.openfast_run("gust", "rosco", fault_start=20.0, executable=tmp_path / "no-such-openfast")
    with pytest.raises(ValueError, match="ROSCO has no torque-reference input: run ROSCO on frt-remove-torque"):
        runs.openfast_run("frt", "rosco", executable=tmp_path / "no-such-openfast")   # before anything runs
    with pytest.raises(ValueError, match="duration must exceed the fault's end, 2.15 s"):
        runs.openfast_run("frt", "mrc-2dof", duration=2.0, executable=tmp_path / "no-such-openfast")


def test_the_frt_controllers_carry_the_fault(tmp_path):
    from wtmrc.export.parameters import read_parameters

    mrc = runs.case_controller("mrc-2dof", tmp_path / "frt", scenario="frt")
    data = read_parameters(mrc.infile)
    assert data["fault"]["lift_torque_limits"].tolist() == [2.0, 2.15] and data["fault"]["clip_demand"][0] == 1
    assert data["references"]["schedule"].reshape(-1, 3)[:, 2].tolist()[1] == 0.0
    shimmed = runs.case_controller("mrc-2dof", tmp_path / "remove", scenario="frt-remove-torque")
    assert shimmed.library.name == "libwtmrc_torque_shim.so" and shimmed.external == ()
    assert sorted(p.name for p in shimmed.files) == ["libwtmrc_discon.so", "wtmrc_discon.in"]
    assert read_parameters(shimmed.files[0])["fault"]["clip_demand"][0] == 0   # the shim zeroes it; unclipped inside
    text = shimmed.infile.read_text()
    assert "library libwtmrc_discon.so\n" in text and "infile wtmrc_discon.in\n" in text and "remove_torque 2.0 2.15" in text
    rosco = runs.case_controller("rosco", tmp_path / "rosco", scenario="frt-remove-torque")
    assert rosco.external == (rosco_library().resolve(),)     # stays where its own libraries are
    assert f"library {rosco_library().resolve()}\n" in rosco.infile.read_text()
    case = write_case(tmp_path / "case", constant_wind(16.0, 3.0), rosco, duration=3.0, rotor_speed=1.2671, pitch=0.2)
    assert {"controller/torque_shim.in", "controller/DISCON.IN", "controller/Cp_Ct_Cq.NREL5MW.txt",
            "controller/libwtmrc_torque_shim.so"} <= set(case.files)
    assert case.external == (rosco_library().resolve(),)


def _shim_records(**extra):
    return dict(TIME=0.0, COMMUNICATION_INTERVAL=0.01, GENERATOR_SPEED=122.9, ROTOR_SPEED=1.267, BLADE1_PITCH=0.2,
                GENERATOR_TORQUE=43093.55, HUB_WIND_SPEED=16.0, **extra)


@pytest.mark.parametrize("text, expected", [
    ("wtmrc-torque-shim 1\nlibrary lib.so\ninfile x.in\n", "ends early: missing the line remove_torque"),
    ("wtmrc-torque-shim 2\n", "is not version 1: 2"),
    ("wtmrc-torque-shim 1\nlibrary lib.so\ninfile x.in\nremove_torque 2.15 2.0\n",
     "remove_torque must be two numbers START END (s), 0 <= START < END; got 2.15 2.0"),
    ("wtmrc-torque-shim 1\ninfile x.in\n", "line 'library VALUE' expected, found 'infile x.in'"),
    ("wtmrc-torque-shim 1\nlibrary missing.so\ninfile x.in\nremove_torque 2 3\n", "its library does not load"),
])
def test_a_bad_shim_parameter_file_fails_with_one_line(tmp_path, fresh_cache, text, expected):
    from wtmrc.export.replay import DisconLibrary
    from wtmrc.sim.openfast_shim import shim_library

    path = tmp_path / "shim.in"
    path.write_text(text)
    fail, msg = DisconLibrary(shim_library(), path).call(0, **_shim_records())
    assert fail < 0 and expected in msg and "\n" not in msg and msg.startswith("wtmrc_torque_shim: parameter file")


def test_the_shim_passes_rosco_through_and_removes_the_torque_in_the_simulator(tmp_path, fresh_cache):
    """scenarios.frt(fault_mode="remove-torque"): the plant already holds the generator torque at 0 in the fault,
    so the shim around ROSCO, which zeroes the demand there too, changes nothing up to the fault's end. After
    it the runs part, and that is the simulator's doing, not the shim's: the simulator's demand rate limit
    (15 kN m/s) starts from the last applied demand, the shim's 0, where without the shim it starts from
    ROSCO's own demand (OpenFAST's ServoDyn has no such limit: there ROSCO's demand is applied at once)."""
    import shutil

    from wtmrc.control.discon import DisconController, check_library
    from wtmrc.plant.turbine import nrel5mw
    from wtmrc.plant.turbines import load_turbine
    from wtmrc.sim.openfast_shim import shim_library, shim_text

    p, turbine = nrel5mw(), load_turbine("nrel5mw")
    check_library(rosco_library())     # its libgfortran loaded, so that a copy elsewhere finds it
    inner = tmp_path / "libdiscon_copy.so"     # its own instance (a DISCON keeps its state per loaded file)
    shutil.copyfile(rosco_library(), inner)
    shutil.copyfile(turbine.discon, tmp_path / "DISCON.IN")
    shutil.copyfile(turbine.table, tmp_path / Path(turbine.table).name)
    (tmp_path / "shim.in").write_text(shim_text(inner, tmp_path / "DISCON.IN", *runs.fault_interval()))
    plain = frt(controller="rosco", fault_mode="remove-torque", duration=4.0, output_dt=0.01)
    shim = frt(controller=DisconController(shim_library(), tmp_path / "shim.in"), fault_mode="remove-torque",
               duration=4.0, output_dt=0.01)
    assert not plain.diverged and not shim.diverged
    t = plain.time
    start, end = runs.fault_interval()
    inside, before = (t >= start) & (t < end), t < end
    for name in ("rotor_speed", "generator_speed", "generator_torque", "pitch_deg", "shaft_torque"):
        np.testing.assert_array_equal(getattr(shim, name)[before], getattr(plain, name)[before], err_msg=name)
    assert np.all(shim.generator_torque_demand[inside] == 0.0) and np.all(plain.generator_torque[inside] == 0.0)
    assert np.all(plain.generator_torque_demand[inside] > 0.9 * p.T_g_rated)   # ROSCO's own demand, lifted
    step = p.T_g_rate_max * 0.01      # one 0.01 s step of the rate limit
    after = np.flatnonzero(t >= end)[:10]
    np.testing.assert_allclose(shim.generator_torque_demand[after], step * np.arange(1, 11), rtol=1e-6)
    assert np.max(np.abs(shim.generator_torque - plain.generator_torque)) > 0.5 * p.T_g_rated


def test_openfast_applies_the_shims_zero_torque_and_the_mrc_frt_ends_normally(fresh_cache):
    exe = _openfast_or_skip()
    start, end = runs.fault_interval()
    rosco = runs.openfast_run("frt-remove-torque", "rosco", wind_speed=16.0, duration=3.0, executable=exe)
    t, tq = rosco.time, rosco.generator_torque
    assert np.all(tq[(t > start + 1e-6) & (t < end - 1e-6)] == 0.0)
    assert np.all(tq[(t > 1.5) & (t < start)] > 40e3) and np.all(tq[(t > end + 0.005) & (t < 2.5)] > 40e3)
    # the chapter's numbers of it: ServoDyn applies ROSCO's demand again at once, the 3-DOF plant's actuator lags
    from wtmrc.report import openfast_comparison as oc

    three = oc.three_dof_event_runs("frt-remove-torque", (16.0,), ("rosco",), duration=3.0)
    of_row, three_row = oc.event_rows("frt-remove-torque", {("rosco", 16.0): rosco}, three)
    assert of_row["torque_min_pu"] == 0.0 == three_row["torque_min_pu"]
    assert of_row["recovery_s"] <= 0.011 and three_row["recovery_s"] > 0.3
    assert of_row["speed_rise_pu"] > 0.01 and three_row["speed_rise_pu"] > 0.01
    mrc = runs.openfast_run("frt", "mrc-2dof", wind_speed=16.0, duration=3.0, executable=exe)
    t, tq = mrc.time, mrc.generator_torque
    assert mrc.time[-1] == pytest.approx(3.0) and np.all(np.isfinite(mrc.rotor_speed))
    assert np.all(tq >= 0.0) and np.all(tq <= 1.1 * 43093.55 * (1 + 1e-6))   # the demand clipped: no motoring
    # the rate limit lifted: the torque at 0 from the first call in the fault on (its 0 p.u. reference, overdriven)
    assert np.all(tq[(t > start + 0.005) & (t < start + 0.05)] == 0.0)
