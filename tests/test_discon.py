"""DISCON libraries in the simulator: a tiny C library for the call sequence and failures, NREL's ROSCO for the physics."""

import math
import os
import shutil
import subprocess
import sys
import tempfile

import numpy as np
import pytest

from wtmrc.cli import main
from wtmrc.control.discon import ROSCO_INSTALL, SCRATCH_PREFIX, DisconController, rosco_library
from wtmrc.control.discon_step import D_SAMPLE_EVERY
from wtmrc.exceptions import DisconFailed, DisconInputError
from wtmrc.measure.discon_sensors import MeasuredDiscon
from wtmrc.measure.sensors import NREL5MW_SENSORS, Sensors
from wtmrc.plant.turbine import default_aerodynamics, nrel5mw, operating_point
from wtmrc.plant.turbines import load_turbine
from wtmrc.sim.simulator import simulate, simulate_batch
from wtmrc.study.measured_runs import with_measurements
from wtmrc.study.montecarlo import monte_carlo
from wtmrc.study.registry import build, campaign_controller, check_controller_name
from wtmrc.study.scenarios import turbulent_run

# The test library: its parameter file holds a mode word and a log path; every call appends
# "status time interval generator_speed rotor_speed pitch torque wind calls" to the log.
C_SOURCE = r"""
#include <stdio.h>
#include <string.h>
static int calls = 0;
static float pitch0, torque0;
void DISCON(float *swap, int *fail, char *infile, char *outname, char *msg) {
    char mode[32] = "", log[1024] = "";
    FILE *f = fopen(infile, "r");
    if (f) { if (fscanf(f, "%31s %1023s", mode, log) < 1) mode[0] = 0; fclose(f); }
    int status = (int)swap[0];
    calls++;
    if (log[0]) {
        FILE *g = fopen(log, "a");
        fprintf(g, "%d %.9g %.9g %.9g %.9g %.9g %.9g %.9g %d\n", status, swap[1], swap[2], swap[19], swap[20],
                swap[3], swap[22], swap[26], calls);
        fclose(g);
    }
    if (status == 0) { pitch0 = swap[3]; torque0 = swap[22]; }
    swap[44] = pitch0;
    swap[46] = torque0;
    *fail = 0;
    if (!strcmp(mode, "reject") && status == 0) { *fail = -1; strcpy(msg, "bad parameter file"); }
    if (!strcmp(mode, "fail") && swap[1] >= 0.5f) { *fail = -1; strcpy(msg, "stopped at half a second"); }
    if (!strcmp(mode, "warn")) { *fail = 1; strcpy(msg, "just a warning"); }
    if (!strcmp(mode, "print")) { printf("hello from the library\n"); }
}
"""


@pytest.fixture(scope="module")
def clib(tmp_path_factory):
    """The test DISCON library and one without a DISCON symbol, compiled with the system cc."""
    cc = shutil.which("cc")
    if cc is None:
        pytest.fail("the DISCON tests need a C compiler (cc) to build their test library")
    d = tmp_path_factory.mktemp("clib")
    (d / "hold.c").write_text(C_SOURCE)
    (d / "none.c").write_text("int other(void) { return 0; }\n")
    for name in ("hold", "none"):
        subprocess.run([cc, "-shared", "-fPIC", "-O1", "-o", str(d / f"lib{name}.so"), str(d / f"{name}.c")],
                       check=True)
    return d


class PythonLoopDiscon(DisconController):
    """The same controller run by the simulator's Python loop (a subclass is not compiled)."""


@pytest.fixture(params=["compiled", "python"])
def discon_class(request):
    """The DISCON controller as the compiled kernel runs it (it calls the library itself) and as the Python loop does."""
    return DisconController if request.param == "compiled" else PythonLoopDiscon


def _infile(tmp_path, mode, log=None):
    path = tmp_path / f"{mode}.in"
    path.write_text(f"{mode} {'' if log is None else log}\n")
    return path


def _log(path):
    return np.loadtxt(path, ndmin=2)


def _op(v):
    return operating_point(default_aerodynamics(nrel5mw()), v)


# --------------------------------------------------------------------------------------
# call sequence, interval, end call, files
# --------------------------------------------------------------------------------------


def test_call_sequence_interval_and_end(clib, tmp_path, discon_class):
    log = tmp_path / "calls.log"
    c = discon_class(clib / "libhold.so", _infile(tmp_path, "hold", log), interval=0.03)
    r = simulate(c, 16.0, duration=0.3)
    rows = _log(log)
    status, t = rows[:, 0], rows[:, 1]
    assert status[0] == 0 and status[-1] == -1 and np.all(status[1:-1] == 1)
    np.testing.assert_allclose(t[:-1], np.arange(0, 0.3 + 1e-9, 0.03), atol=1e-6)  # every 3 steps of 10 ms
    assert t[-1] == pytest.approx(0.3)
    np.testing.assert_allclose(rows[:, 2], 0.03, rtol=1e-6)  # record 3
    assert rows[-1, 8] == len(rows)  # one library instance counted every call
    op = _op(16.0)
    # the held demands are the first call's readings: the steady state, so the plant stays there
    assert r.pitch_deg[-1] == pytest.approx(math.degrees(op.pitch), abs=1e-4)
    assert r.generator_torque[-1] == pytest.approx(op.generator_torque, rel=1e-6)
    assert c.scratch_directory is None


def test_interval_must_be_a_multiple_of_dt(clib, tmp_path):
    c = DisconController(clib / "libhold.so", _infile(tmp_path, "hold"), interval=0.015)
    with pytest.raises(DisconInputError, match=r"interval 0.015 s .* multiple of the simulation step dt = 0.01 s"):
        simulate(c, 16.0, duration=0.1)


def test_each_run_its_own_library_and_no_files_left(clib, tmp_path, monkeypatch):
    cwd = tmp_path / "cwd"
    cwd.mkdir()
    monkeypatch.chdir(cwd)
    logs = [tmp_path / "a.log", tmp_path / "b.log"]
    cs = [DisconController(clib / "libhold.so", _infile_named(tmp_path, f"i{i}", p)) for i, p in enumerate(logs)]
    simulate_batch([(c, 16.0, {"duration": 0.1}) for c in cs])
    simulate(cs[0], 16.0, duration=0.05)
    first = _log(logs[0])
    # 11 calls + the end call, then a second run: a fresh copy counts from 1 again
    assert list(first[:, 8]) == list(range(1, 13)) + list(range(1, 8))
    assert list(_log(logs[1])[:, 8]) == list(range(1, 13))
    assert os.listdir(cwd) == []
    scratch = []
    c = DisconController(clib / "libhold.so", _infile_named(tmp_path, "gc", None))
    c.initial_state((1.2, 120.0, 0.0, 4e4), (0.2, 4e4), 16.0, (0, 0))
    scratch.append(c.scratch_directory)
    assert scratch[0].is_dir()
    del c
    assert not scratch[0].exists()


def _infile_named(tmp_path, name, log):
    path = tmp_path / f"{name}.in"
    path.write_text(f"hold {'' if log is None else log}\n")
    return path


@pytest.mark.parametrize("subclass", ["", "class C(DisconController): pass\nDisconController = C\n"])
def test_library_stdout_goes_to_the_scratch_directory(clib, tmp_path, subclass):
    code = ("import sys; from wtmrc.control.discon import DisconController; from wtmrc.sim.simulator import simulate\n"
            f"{subclass}c = DisconController({str(clib / 'libhold.so')!r}, {str(_infile(tmp_path, 'print'))!r}); "
            "r = simulate(c, 16.0, duration=0.05); print('done')")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout == "done\n"


# --------------------------------------------------------------------------------------
# failures: one line each, the right exit status, nothing written
# --------------------------------------------------------------------------------------


def test_bad_libraries_are_refused(clib, tmp_path):
    text = tmp_path / "text.so"
    text.write_text("not a library\n")
    with pytest.raises(DisconInputError, match="cannot be loaded as a shared library"):
        DisconController(text)
    with pytest.raises(DisconInputError, match="has no DISCON symbol"):
        DisconController(clib / "libnone.so")
    with pytest.raises(DisconInputError, match="is not a file"):
        DisconController(tmp_path / "missing.so")
    with pytest.raises(DisconInputError, match="parameter file .* is not a file"):
        DisconController(clib / "libhold.so", tmp_path / "missing.in")
    c = DisconController(clib / "libhold.so", _infile(tmp_path, "reject"))
    with pytest.raises(DisconInputError, match="rejected its first call .*: bad parameter file"):
        simulate(c, 16.0, duration=0.1)


def test_failure_during_the_run_and_warning(clib, tmp_path, discon_class):
    c = discon_class(clib / "libhold.so", _infile(tmp_path, "fail"))
    with pytest.raises(DisconFailed, match=r"failed at t = 0.5 s: stopped at half a second") as info:
        simulate(c, 16.0, duration=1.0)
    assert info.value.time == pytest.approx(0.5)
    assert isinstance(info.value, RuntimeError)
    assert c.scratch_directory is None
    c = discon_class(clib / "libhold.so", _infile(tmp_path, "warn"))
    with pytest.warns(RuntimeWarning, match="just a warning") as record:
        simulate(c, 16.0, duration=0.2)
    assert len(record) == 1


@pytest.mark.parametrize("make, status, message", [
    (lambda d, t: f"discon:{t / 'missing.so'}", 2, "is not a file"),
    (lambda d, t: f"discon:{_text_file(t)}", 2, "cannot be loaded as a shared library"),
    (lambda d, t: f"discon:{d / 'libnone.so'}", 2, "has no DISCON symbol"),
    (lambda d, t: f"discon:{d / 'libhold.so'}:{_infile(t, 'reject')}", 2, "bad parameter file"),
    (lambda d, t: f"discon:{d / 'libhold.so'}:{_infile(t, 'fail')}", 1, "stopped at half a second"),
])
def test_cli_exit_status(clib, tmp_path, capsys, make, status, message):
    out = tmp_path / "out" / "x.csv"
    out.parent.mkdir()
    code = main(["simulate", "turbulent", "--controller", make(clib, tmp_path), "--duration", "2",
                 "--out", str(out)])
    err = capsys.readouterr().err
    assert code == status
    assert message in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert os.listdir(out.parent) == []


def _text_file(tmp_path):
    path = tmp_path / "text.so"
    path.write_text("text\n")
    return path


def test_specs_are_checked_and_picklable(clib, tmp_path, monkeypatch):
    monkeypatch.chdir(clib)
    spec = "discon:libhold.so"
    assert check_controller_name(spec) == spec
    recipe, options = campaign_controller(spec)
    assert recipe == f"discon:{clib / 'libhold.so'}" and options == {}
    with pytest.raises(ValueError, match="not a file"):
        check_controller_name("discon:nothing.so")


# --------------------------------------------------------------------------------------
# estimated measurements: the sensor readings, the same stream as EstimatedMeasurements
# --------------------------------------------------------------------------------------


def test_measured_discon_gets_the_sensor_readings(clib, tmp_path, discon_class):
    log = tmp_path / "m.log"
    c = discon_class(clib / "libhold.so", _infile(tmp_path, "hold", log))
    w = with_measurements(c, "estimated", seed=7)
    assert isinstance(w, MeasuredDiscon)
    r = simulate(w, 16.0, duration=0.2, output_dt=0.01)
    first, rows = _log(log)[0], _log(log)[1:-1]  # the first call, then the samples (without the end call)
    op = _op(16.0)
    # the first call (STATUS 0) gets the true steady state, where wtmrc's own estimators start
    np.testing.assert_allclose(first[3:8], np.array([r.generator_speed[0], r.rotor_speed[0], op.pitch,
                                                     r.generator_torque[0], r.wind_speed[0]], dtype=np.float32),
                               rtol=1e-6)
    sensors = Sensors(NREL5MW_SENSORS, seed=7)
    beta = op.pitch  # the pitch applied before the first step
    want = []
    for k in range(len(rows)):
        m = sensors.measure(r.time[k], r.generator_speed[k], r.rotor_speed[k],
                            math.radians(r.pitch_deg[k - 1]) if k else beta, r.generator_torque[k])
        want.append((m.generator_speed, m.generator_speed / nrel5mw().n_G, m.pitch, m.generator_torque))
    np.testing.assert_allclose(rows[:, 3:7], np.array(want, dtype=np.float32), rtol=1e-6)
    np.testing.assert_allclose(rows[:, 7], np.float32(r.wind_speed[:len(rows)]), rtol=1e-6)  # true hub wind


# --------------------------------------------------------------------------------------
# NREL's ROSCO (the rosco wheel is part of the environment: a missing wheel fails, with the hint)
# --------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def rosco():
    try:
        return rosco_library()
    except DisconInputError as exc:
        pytest.fail(f"{exc} (the environment installs it: python3 dev.py env)")


def test_rosco_install_hint():
    assert ROSCO_INSTALL == "pip install --no-deps rosco==2.10.6"


@pytest.mark.parametrize("turbine", ["nrel5mw", "iea15mw"])
def test_rosco_steady_state(rosco, turbine):
    # The operating points are wtmrc's steady state of the turbine's own Cp/Ct/Cq table, which ROSCO
    # also reads: ROSCO must hold rated generator speed at their pitch.
    t = load_turbine(turbine)
    c = build("rosco", t)
    for v in (13.0, 16.0, 20.0):
        r = simulate(c, v, duration=60.0, **t.simulation_options())
        op = operating_point(t.aero(), v)
        assert not r.diverged, r.message
        assert r.generator_speed[-1] == pytest.approx(t.params.omega_g_rated, rel=1e-4)
        assert r.pitch_deg[-1] == pytest.approx(math.degrees(op.pitch), abs=0.3)
        assert r.pitch_deg[0] == pytest.approx(math.degrees(op.pitch), abs=1e-4)  # bumpless start
        assert np.ptp(r.pitch_deg) < 0.05


def test_rosco_instances_share_no_state(rosco):
    runs = [turbulent_run(16.0, seed=s, duration=20.0, controller="rosco") for s in (1, 2)]
    alone = [simulate(c, w, **o) for c, w, o in runs]
    together = simulate_batch(runs)
    for a, b in zip(alone, together):
        np.testing.assert_array_equal(a.pitch_deg, b.pitch_deg)
        np.testing.assert_array_equal(a.generator_torque, b.generator_torque)
    assert not np.array_equal(alone[0].pitch_deg, alone[1].pitch_deg)


def test_rosco_montecarlo_on_two_workers(rosco, tmp_path):
    result = monte_carlo(2, wind_speeds=[16.0], controllers=["rosco"], duration=10.0, workers=2, progress=False)
    assert len(result.runs) == 2
    assert not any(r.diverged for r in result.runs)
    assert result.workers == 2


@pytest.mark.parametrize("measurements", ["ideal", "estimated"])
def test_rosco_compiled_equals_the_python_loop(rosco, measurements):
    """The kernel's own DISCON call gives the Python loop's run bit for bit: same records, same call times."""
    results = []
    for cls in (DisconController, PythonLoopDiscon):
        c, wind, options = turbulent_run(14.0, seed=3, duration=30.0, controller="rosco")
        own = cls(c.library, c.infile, params=c.params, interval=c.interval,
                  performance_table=c.performance_table, settings=c.settings)
        results.append(simulate(with_measurements(own, measurements, seed=3), wind, **options))
    compiled, python = results
    assert not compiled.diverged and compiled.message == python.message
    for name in ("pitch_deg", "generator_torque", "rotor_speed", "torsion_angle"):
        np.testing.assert_array_equal(compiled[name], python[name], err_msg=name)


def test_rosco_iea15mw_on_sensors_compiled_equals_the_python_loop(rosco, monkeypatch):
    """The IEA 15 MW's 2 ms step and the sensors' 10 ms period: the kernel samples every 5th step, as the loop does."""
    from wtmrc.measure.sensors import turbine_sensors
    from wtmrc.study.scenarios import run

    t = load_turbine("iea15mw")

    def one():
        inner = build("rosco", t)
        controller = with_measurements(inner, "estimated", seed=2, sensors=turbine_sensors(t.params), params=t.params)
        return run("turbulent", wind_speed=14.0, seed=2, duration=10.0, controller=controller, turbine=t)

    rows = []
    original = MeasuredDiscon.kernel_rows
    monkeypatch.setattr(MeasuredDiscon, "kernel_rows", lambda self, dt, n: rows.append(original(self, dt, n)) or rows[-1])
    compiled = one()
    assert rows and rows[0] is not None and rows[0][0][D_SAMPLE_EVERY] == 5  # it did run compiled
    monkeypatch.setattr(MeasuredDiscon, "kernel_rows", lambda self, dt, n_steps: None)  # the Python loop
    python = one()
    assert not compiled.diverged
    for name in ("pitch_deg", "generator_torque", "rotor_speed"):
        np.testing.assert_array_equal(compiled[name], python[name], err_msg=name)


@pytest.mark.parametrize("wind, seed, measurements", [(12.0, 4, "ideal"), (18.0, 12, "estimated")])
def test_rosco_iea15mw_default_command_runs_where_the_point_wind_ended_it(rosco, tmp_path, wind, seed,
                                                                          measurements):
    # On the hub-height point series these runs ended early (the tip-speed ratio left the table at
    # 12 m/s, seed 4; the rotor overspeeded at 18 m/s, seed 12): the IEA 15 MW's file makes the
    # rotor-effective wind its default, and `--wind-field point` still gives the point series.
    args = ["simulate", "turbulent", "--controller", "rosco", "--turbine", "iea15mw", "--wind", str(wind),
            "--seed", str(seed), "--measurements", measurements]
    assert main([*args, "--out", str(tmp_path / "a.csv")]) == 0
    assert main([*args, "--wind-field", "point", "--out", str(tmp_path / "b.csv")]) == 1


def test_scratch_directories_live_in_a_folder_per_process_that_a_killed_process_leaves_to_the_next(
        clib, tmp_path, monkeypatch):
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True,
                          check=True)
    stale = tmp_path / f"{SCRATCH_PREFIX}{int(dead.stdout)}"  # what a killed worker left: a run's directory
    (stale / "run-x").mkdir(parents=True)
    (stale / "run-x" / "libdiscon.so").write_bytes(b"\0")
    living = tmp_path / f"{SCRATCH_PREFIX}1"  # pid 1 runs: left alone
    living.mkdir()
    c = DisconController(clib / "libhold.so", _infile_named(tmp_path, "p", None))
    c.initial_state((1.2, 120.0, 0.0, 4e4), (0.2, 4e4), 16.0, (0, 0))
    ours = tmp_path / f"{SCRATCH_PREFIX}{os.getpid()}"
    assert c.scratch_directory.parent == ours and c.scratch_directory.is_dir()
    assert not stale.exists() and living.is_dir()
    c.close()
    assert not ours.exists()  # the last run's close removes the empty folder
