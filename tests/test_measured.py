"""The compiled form of :class:`wtmrc.measure.EstimatedMeasurements` (issue 12's cost target).

Every check compares the compiled kernel (sensors, drive-train observer, premise
filter and the inner law in :mod:`wtmrc.sim.kernel`) with the wrapper's own Python
methods on the same run: a subclass of the inner controller forces the Python
path (only the built-in classes compile).
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

from wtmrc.study import registry
from wtmrc.sim import kernel as K
from wtmrc.study import scenarios
from wtmrc.control.pi import PIBaseline
from wtmrc.measure.measured import EstimatedMeasurements, divergence_message
from wtmrc.study.measured_runs import with_measurements
from wtmrc.measure.sensors import NREL5MW_SENSORS
from wtmrc.control.mrc_controller import MRCPDCController

pytestmark = pytest.mark.skipif(not K.HAVE_NUMBA, reason="the compiled path needs numba")


class _PythonMRC(MRCPDCController):
    """The same law; a subclass, so the simulator runs it through its Python methods."""


class _PythonPI(PIBaseline):
    """The same PI; a subclass, so the simulator runs it through its Python methods."""


def _python_twin(controller):
    twin = copy.copy(controller)
    twin.__class__ = _PythonMRC if isinstance(controller, MRCPDCController) else _PythonPI
    return twin


def _pair(inner, sensors=NREL5MW_SENSORS, *, seed=1, **options):
    compiled = EstimatedMeasurements(inner, sensors, seed=seed, **options)
    python = EstimatedMeasurements(_python_twin(inner), sensors, seed=seed, **options)
    return compiled, python


def _assert_same(run, wrappers, columns=("rotor_speed", "generator_speed", "generator_torque", "pitch_deg")):
    (rc, wc), (rp, wp) = [(run(w), w) for w in wrappers]
    assert rc.diverged == rp.diverged and len(rc) == len(rp)
    for c in columns:
        np.testing.assert_allclose(getattr(rc, c), getattr(rp, c), rtol=0, atol=1e-9 * max(1.0, np.abs(getattr(rp, c)).max()))
    hc, hp = wc.history(), wp.history()
    assert set(hc) == set(hp)
    for k in hc:
        np.testing.assert_allclose(hc[k], hp[k], rtol=1e-12, atol=1e-12)
    return rc, rp, wc, wp


def test_the_default_wrapper_compiles_and_equals_its_python_methods():
    inner = registry.build()
    compiled, python = _pair(inner, seed=3)
    assert compiled.kernel_estimator is not None
    run = lambda w: scenarios.turbulent(14.0, seed=3, duration=15.0, controller=w)  # noqa: E731
    rc, rp, wc, wp = _assert_same(run, (compiled, python))
    assert not rc.diverged
    # the wrapper's state after the run is the Python one's
    assert wc.premise_estimate == pytest.approx(wp.premise_estimate, abs=1e-12)
    assert wc.plant_estimate == pytest.approx(wp.plant_estimate, abs=1e-9)
    assert wc.observer.state == pytest.approx(wp.observer.state, abs=1e-9)


def test_compiled_pi_with_rosco_filter_and_other_sensors_equal_python():
    # a PI with ROSCO's discrete speed filter on the measured speed, the rotor speed measured,
    # the generator speed quantised and delayed
    from dataclasses import replace

    sensors = replace(NREL5MW_SENSORS, rotor_speed_measured=True, generator_speed_quantum=0.05,
                      generator_speed_delay=2, pitch_delay=1)
    compiled = with_measurements("pi-rosco", "estimated", seed=2, sensors=sensors)
    assert compiled.speed_filter is not None and type(compiled.controller) is PIBaseline
    python = EstimatedMeasurements(_python_twin(compiled.controller), sensors, seed=2,
                                   speed_filter=copy.deepcopy(compiled.speed_filter))
    run = lambda w: scenarios.turbulent(16.0, seed=2, duration=12.0, controller=w)  # noqa: E731
    _assert_same(run, (compiled, python))


def test_compiled_gust_and_frt_equal_python():
    inner = registry.build()
    _assert_same(lambda w: scenarios.gust(16.0, controller=w, duration=16.0), _pair(inner, seed=4))
    _assert_same(lambda w: scenarios.frt(16.0, controller=w, duration=4.0), _pair(inner, seed=4))


def test_compiled_loss_of_track_is_reported_as_python_reports_it():
    inner = registry.build()
    sensors = NREL5MW_SENSORS.scaled(100.0)  # 5 deg of pitch noise: the reading leaves the table
    run = lambda w: scenarios.turbulent(16.0, seed=1, duration=10.0, controller=w)  # noqa: E731
    rc, rp, wc, wp = _assert_same(run, _pair(inner, sensors))
    assert rc.diverged and rc.diverged_at == rp.diverged_at
    assert divergence_message(rc, wc) == divergence_message(rp, wp)
    assert "drive-train observer got a pitch of" in divergence_message(rc, wc)
    assert wc.lost_track.time == wp.lost_track.time


def test_what_does_not_compile_runs_as_python():
    from wtmrc.plant.turbine import Aerodynamics, nrel5mw

    inner = registry.build()
    p = nrel5mw()
    aero = Aerodynamics(p)
    for options in ({"monitors": ("ekf",)}, {"wind_estimator": "ekf"}, {"on_lost_track": "raise"}):
        w = EstimatedMeasurements(inner, seed=1, **options)
        assert w.kernel_estimator(p, aero, 0.01, 100) is None, options
    w = EstimatedMeasurements(inner, seed=1)
    assert w.kernel_estimator(p, aero, 0.01, 100) is not None
    assert w.kernel_estimator(p, aero, 0.005, 100) is None        # samples every other step: Python
    assert EstimatedMeasurements(_python_twin(inner), seed=1).kernel_estimator(p, aero, 0.01, 100) is None


def test_the_estimator_row_keeps_the_sensor_and_filter_blocks_contiguous():
    from wtmrc.measure import steps as layout

    # kernel_estimator writes Sensors.flat_parameters and LowPassFilter.flat_parameters as one block each
    assert (layout.E_Q, layout.E_DEL, layout.E_ROW) == (layout.E_SIG + 4, layout.E_SIG + 8, layout.E_SIG + 12)
    assert (layout.E_SF_A, layout.E_SF_U, layout.E_SF_Y, layout.E_Y) == (
        layout.E_SF_B + 3, layout.E_SF_B + 5, layout.E_SF_B + 7, layout.E_SF_B + 9)


def test_sensor_normals_are_the_noise_measure_draws():
    from wtmrc.measure.sensors import Sensors

    s = Sensors(NREL5MW_SENSORS, seed=7)
    n = 4096 + 5  # across a block boundary
    pre = s.normals(n)
    got = []
    for _ in range(n):
        got.append(s._normals())
    np.testing.assert_array_equal(pre, np.array(got))
