"""The exported DISCON library (wtmrc.export): the C port against the Python controller, the parameter
file, the command.

The C compiler is part of the test environment (the image has gcc): without it these tests fail with the
install hint, they do not skip.
"""

from __future__ import annotations

import math
import shutil
import subprocess

import numpy as np
import pytest
from _sim_helpers import scheduled_lqr_controller

from wtmrc import cli
from wtmrc.control import avrswap
from wtmrc.control.discon import DisconController
from wtmrc.exceptions import ExportError
from wtmrc.export.library import DISCON_LIBRARY, DISCON_PARAMETERS, compiler, export_discon, header_text
from wtmrc.export.parameters import (
    PARAMETER_FORMAT_VERSION,
    FaultInterval,
    exported_controller,
    parameter_text,
    read_parameters,
)
from wtmrc.export.replay import DisconLibrary, replay, replay_differences
from wtmrc.measure.measured import EstimatedMeasurements
from wtmrc.measure.sensors import SensorSettings
from wtmrc.plant.cq_table import cq_table_of
from wtmrc.plant.turbine import nrel5mw
from wtmrc.sim.inputs import References
from wtmrc.study.measured_runs import with_measurements
from wtmrc.study.metrics import compute_metrics
from wtmrc.study.registry import build
from wtmrc.study.scenarios import (
    FRT_FAULT_DURATION,
    FRT_FAULT_START,
    FRT_TAU_T_G,
    TURBULENT_TORQUE_STEPS,
    frt,
    frt_references,
    turbulent,
)

#: Tolerances of the replay (the task's): pitch in deg, torque in p.u. of rated torque.
PITCH_TOLERANCE_DEG = 0.01
TORQUE_TOLERANCE_PU = 1e-3
SEED = 3


@pytest.fixture(scope="module")
def params():
    return nrel5mw()


@pytest.fixture(scope="module")
def mrc():
    return build("mrc-2dof")


@pytest.fixture(scope="module")
def turbulent_refs(params):
    return References.per_unit(params, 1.0, TURBULENT_TORQUE_STEPS)


@pytest.fixture(scope="module")
def exported(tmp_path_factory, mrc, turbulent_refs):
    """mrc-2dof (default estimators) exported with the turbulent scenario's torque steps."""
    compiler()  # fails with the install hint where there is no C compiler
    folder = tmp_path_factory.mktemp("export")
    return export_discon(mrc, folder, references=turbulent_refs, title="test")


def _private_copy(files, tmp_path, name="lib.so"):
    """A copy of the library under its own name: a DISCON keeps its state per loaded file."""
    path = tmp_path / name
    shutil.copyfile(files["library"], path)
    return DisconLibrary(path, files["parameters"])


def _steady_records(params, op, wind):
    return dict(TIME=0.0, COMMUNICATION_INTERVAL=0.01, GENERATOR_SPEED=op[0] * params.n_G, ROTOR_SPEED=op[0],
                BLADE1_PITCH=op[1], GENERATOR_TORQUE=op[2], HUB_WIND_SPEED=wind)


# --------------------------------------------------------------------------------------
# The C port against the Python controller, sample by sample
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize("wind_speed, duration", [(16.0, 100.0), (12.0, 40.0)])
def test_replay_matches_the_python_controller(exported, mrc, params, tmp_path, wind_speed, duration):
    wrapper = EstimatedMeasurements(mrc, seed=SEED)
    result = turbulent(wind_speed, seed=SEED, duration=duration, controller=wrapper, output_dt=0.01)
    assert not result.diverged, result.message
    lib = _private_copy(exported, tmp_path)
    demands = replay(lib, result, wrapper, params)
    diff = replay_differences(result, demands, params)
    print(f"\nreplay {wind_speed:g} m/s, {duration:g} s, seed {SEED}: max |d pitch| = {diff['pitch_deg']:.3g} deg, "
          f"max |d torque| = {diff['torque_pu']:.3g} p.u.")
    assert diff["pitch_deg"] < PITCH_TOLERANCE_DEG
    assert diff["torque_pu"] < TORQUE_TOLERANCE_PU
    if wind_speed == 12.0:  # the run visits what only this wind speed exercises
        speed_pu = result.generator_speed / params.omega_g_rated
        assert speed_pu.min() < 0.90, "the derating band was not reached"
        assert np.any(result.pitch_deg <= math.degrees(params.beta_min) + 1e-9), "the pitch never saturated"
        assert np.any(result.pitch_command_deg < math.degrees(params.beta_min) - 0.1), "no anti-windup episode"


def test_replay_with_a_rotor_speed_sensor(mrc, params, turbulent_refs, tmp_path):
    """An observer that also corrects with the rotor-speed reading (record 21): three readings."""
    wrapper = EstimatedMeasurements(mrc, SensorSettings(rotor_speed_measured=True), seed=SEED)
    assert wrapper.observer.corrected_states == [0, 1, 3]
    result = turbulent(14.0, seed=SEED, duration=30.0, controller=wrapper, output_dt=0.01)
    files = export_discon(wrapper, tmp_path, references=turbulent_refs)
    diff = replay_differences(result, replay(DisconLibrary(files["library"], files["parameters"]), result,
                                             wrapper, params), params)
    assert diff["pitch_deg"] < PITCH_TOLERANCE_DEG and diff["torque_pu"] < TORQUE_TOLERANCE_PU, diff


def test_the_library_exports_one_symbol(exported):
    nm = shutil.which("nm")
    assert nm is not None, "nm (binutils, installed with gcc) is needed to list the library's symbols"
    out = subprocess.run([nm, "-D", "--defined-only", str(exported["library"])], capture_output=True, text=True,
                         check=True).stdout
    assert [line.split()[-1] for line in out.splitlines() if line.strip()] == ["DISCON"]


def test_status_zero_demands_the_steady_state_and_nothing_is_written_to_the_cwd(exported, params, tmp_path,
                                                                                  monkeypatch):
    cwd = tmp_path / "cwd"
    cwd.mkdir()
    monkeypatch.chdir(cwd)
    lib = _private_copy(exported, tmp_path)
    fail, msg = lib.call(0, **_steady_records(params, (1.2, 0.2, 40000.0), 16.0))
    assert (fail, msg) == (0, "")
    assert lib[avrswap.DEMANDED_PITCH] == pytest.approx(0.2, abs=1e-7)
    assert lib[avrswap.DEMANDED_BLADE3_PITCH] == lib[avrswap.DEMANDED_PITCH]
    assert lib[avrswap.DEMANDED_GENERATOR_TORQUE] == pytest.approx(40000.0)
    assert (lib[avrswap.GENERATOR_CONTACTOR], lib[avrswap.PITCH_OVERRIDE], lib[avrswap.TORQUE_OVERRIDE]) == (1, 0, 0)
    assert lib.call(-1) == (0, "")
    assert list(cwd.iterdir()) == []


def test_status_one_before_the_first_call_fails(exported, tmp_path):
    lib = _private_copy(exported, tmp_path)
    fail, msg = lib.call(1, TIME=0.0)
    assert fail < 0 and "before the first call" in msg


def test_a_communication_interval_other_than_the_sample_period_fails(exported, params, tmp_path):
    lib = _private_copy(exported, tmp_path)
    records = {**_steady_records(params, (1.2, 0.2, 40000.0), 16.0), "COMMUNICATION_INTERVAL": 0.02}
    fail, msg = lib.call(0, **records)
    assert fail < 0 and "communication interval" in msg and "sample_period" in msg


# --------------------------------------------------------------------------------------
# The parameter file
# --------------------------------------------------------------------------------------


def test_parameter_file_round_trip(mrc, turbulent_refs, params):
    wrapper = exported_controller(mrc)
    data = read_parameters(parameter_text(wrapper, references=turbulent_refs))
    cp = np.asarray(mrc.kernel_parameters)
    law = mrc.law
    np.testing.assert_array_equal(data["pdc_law"]["K"], law.K.ravel())
    np.testing.assert_array_equal(data["pdc_law"]["rules"], law.rules)
    np.testing.assert_array_equal(data["pdc_law"]["x_bar0"], law.x_bar0.ravel())
    np.testing.assert_array_equal(data["pdc_law"]["K_w"], law.K_w.ravel())
    np.testing.assert_array_equal(data["mrc"]["A_r"], mrc.reference.A_r.ravel())
    assert data["mrc"]["derate"][0] == 1.0 and data["mrc"]["optimal_mode_c2"][0] == cp[7]
    np.testing.assert_array_equal(data["observer"]["gains"], wrapper.observer.K.ravel())
    np.testing.assert_array_equal(data["observer"]["rules"], wrapper.observer.rules)
    np.testing.assert_array_equal(data["cq_table"]["cells"], cq_table_of(wrapper.aero).arrays[2])
    schedule = data["references"]["schedule"].reshape(-1, 3)
    assert schedule[0].tolist() == [0.0, params.omega_r_rated, params.T_g_rated]
    assert schedule[1:, 0].tolist() == list(TURBULENT_TORQUE_STEPS.times)
    np.testing.assert_allclose(schedule[1:, 2], np.array(TURBULENT_TORQUE_STEPS.values) * params.T_g_rated)


def _broken(exported, tmp_path, change):
    text = change(exported["parameters"].read_text())
    path = tmp_path / "broken.in"
    path.write_text(text)
    return path


@pytest.mark.parametrize("change, expected", [
    (lambda s: s.replace(f"wtmrc-discon-parameters {PARAMETER_FORMAT_VERSION}", "wtmrc-discon-parameters 99", 1),
     "is version 99; this library reads version 1"),
    (lambda s: s[: len(s) // 2], "ends inside the values of cells"),
    (lambda s: s[: s.index("[references]")], "ends early: missing [references]"),
    (lambda s: s.replace("gear_ratio 1 ", "gear_ratio 2 1.0 ", 1), "gear_ratio has count 2, expected 1"),
    (lambda s: s.replace("[observer]", "1.5\n[observer]", 1), "'[observer]' expected, found '1.5'"),
    (lambda s: s + "extra 1 2.0\n", "has data after the last entry"),
    (lambda s: s.replace("readings_used 1 2", "readings_used 1 3", 1), "corrected_states has count 2, expected 3"),
])
def test_a_wrong_parameter_file_fails_with_a_message(exported, params, tmp_path, change, expected):
    path = _broken(exported, tmp_path, change)
    shutil.copyfile(exported["library"], tmp_path / "lib.so")
    lib = DisconLibrary(tmp_path / "lib.so", path)
    fail, msg = lib.call(0, **_steady_records(params, (1.2, 0.2, 40000.0), 16.0))
    assert fail < 0
    assert expected in msg, msg


def test_a_missing_parameter_file_fails(exported, params, tmp_path):
    shutil.copyfile(exported["library"], tmp_path / "lib.so")
    lib = DisconLibrary(tmp_path / "lib.so", tmp_path / "missing.in")
    fail, msg = lib.call(0, **_steady_records(params, (1.2, 0.2, 40000.0), 16.0))
    assert fail < 0 and "cannot be opened" in msg


def test_read_parameters_refuses_another_version(exported):
    text = exported["parameters"].read_text().replace("wtmrc-discon-parameters 1", "wtmrc-discon-parameters 2", 1)
    with pytest.raises(ExportError, match="version 2; this wtmrc reads version 1"):
        read_parameters(text)


def test_the_header_names_every_record():
    text = header_text()
    for record in avrswap.RECORDS:
        assert f"#define WTMRC_R_{record.name} {record.number} " in text
    assert f"#define WTMRC_FORMAT_VERSION {PARAMETER_FORMAT_VERSION}" in text


@pytest.mark.parametrize("options, match", [
    ({"wind_estimator": "ekf"}, "drive-train observer with its own wind state"),
    ({"monitors": ("ekf",)}, "no monitor"),
])
def test_unsupported_estimator_options_are_refused(mrc, options, match):
    with pytest.raises(ExportError, match=match):
        exported_controller(EstimatedMeasurements(mrc, seed=1, **options))


def test_a_pi_baseline_is_refused():
    with pytest.raises(ExportError, match="MRC PDC controller"):
        exported_controller(build("pi"))


def test_a_law_with_a_rule_schedule_is_refused():
    with pytest.raises(ExportError, match="rule schedule"):
        exported_controller(scheduled_lqr_controller())


# --------------------------------------------------------------------------------------
# The command
# --------------------------------------------------------------------------------------


def test_command_writes_the_four_files(tmp_path, capsys):
    out = tmp_path / "out"
    assert cli.main(["export-discon", "--controller", "mrc-2dof", "--scenario", "turbulent", "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == sorted(
        ["wtmrc_discon.c", "wtmrc_discon.h", DISCON_LIBRARY, DISCON_PARAMETERS])
    assert "libwtmrc_discon.so" in capsys.readouterr().out


def _fails_with_one_line(argv, capsys, *needles):
    assert cli.main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    for needle in needles:
        assert needle in err


def test_command_refuses_a_pi_controller(tmp_path, capsys):
    out = tmp_path / "out"
    _fails_with_one_line(["export-discon", "--controller", "pi", "--out", str(out)], capsys, "PI baseline")
    assert not out.exists()


def test_command_without_a_compiler(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("CC", "/nonexistent")
    out = tmp_path / "out"
    _fails_with_one_line(["export-discon", "--out", str(out)], capsys, "/nonexistent", "apt-get install gcc")
    assert not out.exists()


def test_command_with_a_failing_compiler_leaves_nothing(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("CC", "false")
    out = tmp_path / "out"
    out.mkdir()
    _fails_with_one_line(["export-discon", "--out", str(out)], capsys, "failed")
    assert list(out.iterdir()) == []


# --------------------------------------------------------------------------------------
# closed loop: the exported library in the simulator, through the DISCON controller
# --------------------------------------------------------------------------------------


@pytest.mark.parametrize("wind_speed", [12.0, 16.0])
def test_closed_loop_through_the_discon_controller_reproduces_the_python_controller(exported, params, wind_speed):
    """What one would load in OpenFAST is what the book measured: the library, run by the simulator's
    DISCON controller on the simulator's sensor readings (its estimators inside), against mrc-2dof on
    the same sensors, wind and seed, over the paper's 100 s (12 m/s: derating and the fine-pitch limit)."""
    python = turbulent(wind_speed, seed=SEED, controller=with_measurements("mrc-2dof", "estimated", seed=SEED))
    library = DisconController(exported["library"], exported["parameters"])
    c = turbulent(wind_speed, seed=SEED, controller=with_measurements(library, "estimated", seed=SEED))
    assert not python.diverged and not c.diverged and len(c.time) == len(python.time)
    torque = np.max(np.abs(c.generator_torque - python.generator_torque)) / params.T_g_rated
    pitch = np.max(np.abs(c.pitch_deg - python.pitch_deg))
    assert torque < TORQUE_TOLERANCE_PU and pitch < PITCH_TOLERANCE_DEG, (torque, pitch)
    a = compute_metrics(python, params.omega_r_rated)
    b = compute_metrics(c, params.omega_r_rated)
    for key in ("rotor_speed_rms_error", "max_overspeed_relative", "generator_torque_rms_error",
                "electrical_power_std", "pitch_travel_deg", "shaft_torque_std"):
        assert f"{getattr(a, key):.3g}" == f"{getattr(b, key):.3g}", key


def test_command_accepts_a_relative_output_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert cli.main(["export-discon", "--controller", "mrc-2dof", "--out", "out"]) == 0
    assert (tmp_path / "out" / DISCON_LIBRARY).is_file()


# --------------------------------------------------------------------------------------
# The fault ride through: reference schedule, tau_T_g and the fault interval in the file
# --------------------------------------------------------------------------------------

FAULT = FaultInterval(FRT_FAULT_START, FRT_FAULT_START + FRT_FAULT_DURATION)


@pytest.fixture(scope="module")
def exported_frt(tmp_path_factory, mrc, params):
    """mrc-2dof exported as the paper's fault ride through needs it (and once without the fault interval)."""
    folder = tmp_path_factory.mktemp("export-frt")
    with_fault = export_discon(mrc, folder / "fault", references=frt_references(params), tau_T_g=FRT_TAU_T_G,
                               fault=FAULT)
    without = export_discon(mrc, folder / "no-fault", references=frt_references(params), tau_T_g=FRT_TAU_T_G)
    return with_fault, without


def test_the_frt_file_holds_a_150_ms_step_the_25_ms_reference_model_and_the_interval(exported_frt, mrc, params):
    data = read_parameters(exported_frt[0]["parameters"])
    schedule = data["references"]["schedule"].reshape(-1, 3)
    w, T = params.omega_r_rated, params.T_g_rated
    assert schedule.tolist() == [[0.0, w, T], [2.0, w, 0.0], [2.15, w, T]]   # read back to the same doubles
    assert schedule[2, 0] == FRT_FAULT_START + FRT_FAULT_DURATION
    # on the library's sample grid t = k 0.01 s the torque reference is 0 for k = 200 ... 214: 15 samples, 150 ms
    grid = np.arange(1001) * 0.01
    zero = (grid >= schedule[1, 0]) & (grid < schedule[2, 0])
    assert np.flatnonzero(zero).tolist() == list(range(200, 215))
    fast = mrc.with_reference_time_constants(tau_T_g=FRT_TAU_T_G)
    np.testing.assert_array_equal(data["mrc"]["A_r"], fast.reference.A_r.ravel())
    assert not np.array_equal(data["mrc"]["A_r"], mrc.reference.A_r.ravel())
    assert data["fault"]["lift_torque_limits"].tolist() == [2.0, 2.15] and data["fault"]["clip_demand"].tolist() == [0]
    assert "[fault]" not in exported_frt[1]["parameters"].read_text()


def test_without_the_new_options_the_parameter_file_is_unchanged(mrc, turbulent_refs):
    """Default: no tau_T_g, no fault: the same text as before the options existed (so the OpenFAST cases of the
    existing scenarios keep their parameter files)."""
    plain = parameter_text(mrc, references=turbulent_refs, title="t")
    assert parameter_text(mrc, references=turbulent_refs, title="t", tau_T_g=None, fault=None) == plain
    assert "[fault]" not in plain and plain.rstrip().splitlines()[-1].startswith("  ")   # ends inside the schedule


@pytest.mark.parametrize("kwargs, error, match", [
    ({"fault": (2.0, 2.15)}, TypeError, "fault must be a FaultInterval or None, got tuple"),
    ({"tau_T_g": 0.0}, ValueError, "tau_T_g must be > 0, got 0"),
])
def test_bad_frt_options_are_refused_before_any_work(mrc, tmp_path, kwargs, error, match):
    with pytest.raises(error, match=match):
        export_discon(mrc, tmp_path / "out", **kwargs)
    assert not (tmp_path / "out").exists()


def test_a_fault_interval_is_checked():
    with pytest.raises(ValueError, match="FaultInterval end must be finite and after start = 2.0 s, got 1.0"):
        FaultInterval(2.0, 1.0)
    with pytest.raises(ValueError, match="FaultInterval start must be >= 0"):
        FaultInterval(-0.1, 1.0)
    with pytest.raises(TypeError, match="clip_demand must be True or False, got 1"):
        FaultInterval(0.0, 1.0, clip_demand=1)


@pytest.mark.parametrize("change, expected", [
    (lambda s: s.replace("clip_demand 1 0", "clip_demand 1 2"), "clip_demand = 2, expected a whole number in [0, 1]"),
    (lambda s: s.replace("lift_torque_limits 2 2.0 2.15", "lift_torque_limits 2 2.15 2.0"),
     "lift_torque_limits must be start >= 0 and end > start"),
    (lambda s: s + "extra 1 2.0\n", "has data after the last entry (clip_demand)"),
    (lambda s: s.replace("[fault]", "[faults]"), "has data after the last entry (schedule)"),
])
def test_a_wrong_fault_section_fails_with_a_message(exported_frt, params, tmp_path, change, expected):
    path = _broken(exported_frt[0], tmp_path, change)
    shutil.copyfile(exported_frt[0]["library"], tmp_path / "lib.so")
    fail, msg = DisconLibrary(tmp_path / "lib.so", path).call(0, **_steady_records(params, (1.2, 0.2, 40000.0), 16.0))
    assert fail < 0 and expected in msg, msg


def test_the_frt_through_the_discon_controller_reproduces_the_python_controller(exported_frt, params):
    """The paper's emulated fault (scenarios.frt, lift-limits) with the exported library in the simulator, through
    the DISCON controller on the simulator's sensor readings, against mrc-2dof on the same sensors and seed: the
    library carries the 150 ms torque-reference step, tau_T_g = 25 ms and the interval in which it lifts its
    torque-demand limits, as the simulator lifts them for the Python controller. Without the interval (the
    turbine's limits throughout in the library) it does not: the check can fail."""
    python = frt(controller=with_measurements("mrc-2dof", "estimated", seed=SEED), output_dt=0.01)
    runs = [frt(controller=with_measurements(DisconController(f["library"], f["parameters"]), "estimated", seed=SEED),
                output_dt=0.01) for f in exported_frt]
    assert not python.diverged and not any(r.diverged for r in runs)
    (torque, pitch), (torque_no, _) = [
        (np.max(np.abs(r.generator_torque - python.generator_torque)) / params.T_g_rated,
         np.max(np.abs(r.pitch_deg - python.pitch_deg))) for r in runs]
    print(f"\nfrt through the library: max |d torque| = {torque:.3g} p.u., max |d pitch| = {pitch:.3g} deg; "
          f"without the fault interval {torque_no:.3g} p.u.")
    assert torque < TORQUE_TOLERANCE_PU and pitch < PITCH_TOLERANCE_DEG, (torque, pitch)
    demand = np.max(np.abs(runs[0].generator_torque_demand - python.generator_torque_demand)) / params.T_g_rated
    assert demand < TORQUE_TOLERANCE_PU and np.min(runs[0].generator_torque_demand) < -5 * params.T_g_rated
    assert torque_no > 0.1   # with the turbine's limits the library cannot follow the 25 ms reference model
