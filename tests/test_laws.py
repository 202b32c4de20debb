"""The control laws written once (:mod:`wtmrc.control.laws`): Python and compiled copies agree, and the layers hold."""

from __future__ import annotations

import ast
import pathlib

import numpy as np
import pytest
from _sim_helpers import lqr_gains, scheduled_lqr_controller

import wtmrc
from wtmrc.control import laws
from wtmrc.control.mrc_controller import MRCPDCController
from wtmrc.control.pi import PIBaseline
from wtmrc.design.pdc import law_command
from wtmrc.plant.turbine import nrel5mw
from wtmrc.sim import kernel as K

PACKAGE = pathlib.Path(wtmrc.__file__).parent


@pytest.fixture(scope="module")
def mrc():
    return MRCPDCController(lqr_gains(), anti_windup=True, partial_load=True, derate=True)


@pytest.fixture(scope="module")
def pi():
    return PIBaseline.tuned(nrel5mw(), speed_filter_tau=0.6)


def _states(n_controller, rng, z_values):
    """Sample states around the rated operating point, the premise ``z`` last."""
    p = nrel5mw()
    base = [p.omega_r_rated, p.omega_g_rated, p.T_g_rated / (p.k_S * p.n_G), p.T_g_rated]
    for z in z_values:
        x = [b * (1.0 + 0.1 * rng.standard_normal()) for b in base]
        yield x + [0.1 * rng.standard_normal() for _ in range(n_controller)] + [float(z)]


def _same(a, b):
    assert np.array_equal(np.asarray(a, dtype=float), np.asarray(b, dtype=float), equal_nan=True)


def test_the_compiled_laws_are_the_python_laws(mrc, pi):
    rng = np.random.default_rng(1)
    p = nrel5mw()
    w0, w1 = p.omega_r_rated, p.T_g_rated
    for ctrl, cmd, der in ((mrc, "mrc_command", "mrc_derivatives"), (pi, "pi_command", "pi_derivatives")):
        cp = ctrl.kernel_parameters
        # at rules (f == 0), between them, and beyond both ends of the schedule
        for s in _states(ctrl.n_states, rng, (5.0, 12.0, 13.3, 16.0, 21.7, 24.0, 30.0)):
            z = s[-1]
            _same(getattr(laws, cmd)(cp.tolist(), s, z, w0, w1), getattr(K.compiled(), cmd)(cp, np.array(s), z, w0, w1))
            u = getattr(laws, cmd)(cp.tolist(), s, z, w0, w1)
            ua = (u[0] - 0.01, u[1] + 100.0)  # a saturated actuator: the anti-windup stops are exercised
            out_py = [0.0] * len(s)
            out_c = np.zeros(len(s))
            getattr(laws, der)(cp.tolist(), s, z, w0, w1, u[0], u[1], ua[0], ua[1], out_py)
            getattr(K.compiled(), der)(cp, np.array(s), z, w0, w1, u[0], u[1], ua[0], ua[1], out_c)
            _same(out_py, out_c)
    s = next(_states(mrc.n_states, rng, (15.0,)))
    _same(laws.mrc_output(mrc.kernel_parameters.tolist(), s, w0, w1),
          K.compiled().mrc_output(mrc.kernel_parameters, np.array(s), w0, w1))


@pytest.fixture(scope="module")
def scheduled():
    return scheduled_lqr_controller()


def test_the_compiled_scheduled_law_is_the_python_law(scheduled):
    rng = np.random.default_rng(2)
    p = nrel5mw()
    cp = scheduled.kernel_parameters
    assert laws.mrc_schedule_offset(cp.tolist()) > 0
    for s in _states(scheduled.n_states, rng, (5.0, 12.0, 12.5, 20.0)):
        z = s[-1]
        for name in ("mrc_command",):
            _same(laws.mrc_command(cp.tolist(), s, z, p.omega_r_rated, p.T_g_rated),
                  getattr(K.compiled(), name)(cp, np.array(s), z, p.omega_r_rated, p.T_g_rated))
        out_py, out_c = [0.0] * len(s), np.zeros(len(s))
        laws.mrc_derivatives(cp.tolist(), s, z, p.omega_r_rated, p.T_g_rated, 0.0, 1.0, 0.0, 1.0, out_py)
        K.compiled().mrc_derivatives(cp, np.array(s), z, p.omega_r_rated, p.T_g_rated, 0.0, 1.0, 0.0, 1.0, out_c)
        _same(out_py, out_c)


def test_a_rule_schedule_sets_the_references_and_stills_unused_integrators(scheduled, mrc):
    p = nrel5mw()
    cp = scheduled.kernel_parameters.tolist()
    r0 = float(scheduled.rules[0])
    # at the first rule its own references, capped by the operator's; without a schedule the operator's
    assert laws.mrc_references(cp, r0, p.omega_r_rated, p.T_g_rated) == pytest.approx(
        (0.8 * p.omega_r_rated, 0.6 * p.T_g_rated))
    assert laws.mrc_references(cp, r0, 0.5 * p.omega_r_rated, p.T_g_rated)[0] == 0.5 * p.omega_r_rated
    assert laws.mrc_references(mrc.kernel_parameters.tolist(), r0, 1.0, 2.0) == (1.0, 2.0)
    assert laws.mrc_schedule_offset(mrc.kernel_parameters.tolist()) == -1
    s = next(_states(scheduled.n_states, np.random.default_rng(3), (r0,)))
    out = [0.0] * len(s)
    laws.mrc_derivatives(cp, s, r0, p.omega_r_rated, p.T_g_rated, 0.0, 1.0, 0.0, 1.0, out)
    l = scheduled.n_ref
    assert out[5 + l] == 0.0 and out[4 + l] != 0.0


def test_a_power_below_the_rules_moves_the_gains_to_the_first_full_load_rule(scheduled, mrc):
    p = nrel5mw()
    cp = scheduled.kernel_parameters.tolist()
    r0, r1 = (float(r) for r in scheduled.rules[:2])
    q = laws.mrc_schedule_offset(cp)
    k, f = laws.mrc_segment(cp, r0)
    w, T = p.omega_r_rated, p.T_g_rated
    available = 0.8 * 0.6   # the first rule's references, in rated speed x rated torque
    band = laws.SETPOINT_BAND
    # the operator asks for rated power, or exactly what the rule allows: the wind's premise
    assert laws._derated_premise(cp, q, k, f, r0, w, T) == r0
    assert laws._derated_premise(cp, q, k, f, r0, w, available * T) == r0
    # half the band below: half-way to the first full-load rule; a whole band or more: that rule
    assert laws._derated_premise(cp, q, k, f, r0, w, available * (1 - band / 2) * T) == pytest.approx(
        0.5 * (r0 + r1))
    assert laws._derated_premise(cp, q, k, f, r0, w, available * (1 - band) * T) == pytest.approx(r1)
    assert laws._derated_premise(cp, q, k, f, r0, w, 0.1 * T) == r1
    # the same premise for the controller's start (mrc_gain_premise); a law without a schedule keeps z
    assert laws.mrc_gain_premise(cp, r0, w, 0.1 * T) == r1 and laws.mrc_gain_premise(cp, r0, w, T) == r0
    # at a full-load rule the premise stays where it is
    k1, f1 = laws.mrc_segment(cp, r1)
    assert laws._derated_premise(cp, q, k1, f1, r1, w, 0.1 * T) == r1
    # the torque reference is the operator's power at the rule's speed, not the operator's torque
    assert laws.mrc_references(cp, r0, w, 0.3 * T) == pytest.approx((0.8 * w, 0.3 / 0.8 * T))
    assert laws.mrc_references(cp, r1, w, 0.3 * T) == pytest.approx((w, 0.3 * T))
    assert laws.mrc_gain_premise(mrc.kernel_parameters.tolist(), r0, w, 0.1 * T) == r0


def test_the_compiled_derated_law_is_the_python_law(scheduled):
    rng = np.random.default_rng(4)
    p = nrel5mw()
    cp = scheduled.kernel_parameters
    r0, r1 = (float(r) for r in scheduled.rules[:2])
    for s in _states(scheduled.n_states, rng, (r0, 0.5 * (r0 + r1), r1)):
        z = s[-1]
        for share in (0.47, 0.465, 0.2):
            w0, w1 = p.omega_r_rated, share * p.T_g_rated
            _same(laws.mrc_command(cp.tolist(), s, z, w0, w1), K.compiled().mrc_command(cp, np.array(s), z, w0, w1))
            out_py, out_c = [0.0] * len(s), np.zeros(len(s))
            laws.mrc_derivatives(cp.tolist(), s, z, w0, w1, 0.0, 1.0, 0.1, 1.0, out_py)
            K.compiled().mrc_derivatives(cp, np.array(s), z, w0, w1, 0.0, 1.0, 0.1, 1.0, out_c)
            _same(out_py, out_c)
    # derated at the partial-load rule, the law is the first full-load rule's (same state, same references)
    s = next(_states(scheduled.n_states, rng, (r0,)))
    w0, w1 = p.omega_r_rated, 0.2 * p.T_g_rated
    o = laws.mrc_law_offset(cp.tolist())
    wa, wb = laws.mrc_references(cp.tolist(), r0, w0, w1)
    k1, f1 = laws.mrc_segment(cp.tolist(), r1)
    assert laws.mrc_command(cp.tolist(), s, r0, w0, w1) == pytest.approx(
        law_command(cp.tolist(), o, k1, f1, s, 0, wa, wb))


def test_the_classes_run_the_laws(mrc):
    p = nrel5mw()
    x = [p.omega_r_rated, p.omega_g_rated, p.T_g_rated / (p.k_S * p.n_G), p.T_g_rated]
    xc = [0.0] * mrc.n_states
    refs = (p.omega_r_rated, p.T_g_rated)
    assert mrc.command(0.0, xc, x, 15.0, refs) == laws.mrc_command(mrc.kernel_parameters.tolist(), x + xc + [15.0],
                                                                    15.0, *refs)
    assert mrc.kernel_kind == laws.KIND_MRC and PIBaseline.kernel_kind == laws.KIND_PI


def test_the_compiled_estimator_steps_are_the_python_steps():
    from wtmrc.control.speed_filter import lowpass_step
    from wtmrc.measure import steps

    for args in ((1.2, 0.01, -0.7, 0.0), (0.1234, 0.0, 0.3, 3.8e-4), (5.0, 2.0, 0.25, 1.0)):
        _same(steps.sensor_reading(*args), K.compiled().sensor_reading(*args))
    nan = float("nan")
    table = (2.0, 18.0, -0.1, 1.6, 63.0)  # tip-speed range, pitch range, R
    for t, v, w, beta, since in ((1.0, 11.0, 1.2, 0.1, nan),     # inside
                                 (1.0, 2.0, 1.2, 0.1, nan),      # outside: projected, the time noted
                                 (3.0, 2.0, 1.2, 0.1, 1.5),      # outside for too long: lost
                                 (1.0, 11.0, 1.2, 2.0, nan),     # pitch outside the table
                                 (1.0, nan, 1.2, 0.1, nan), (1.0, 11.0, -1.0, 0.1, 0.5)):
        py = steps.table_guard(t, v, w, beta, *table, since, 1.0)
        _same(py, K.compiled().table_guard(t, v, w, beta, *table, since, 1.0))
    c = np.linspace(0.5, 4.5, 9)
    _same(steps.observer_predict(c, 0.03, 0.01, 4e6, 1.2, 1e2, 1e-3, 4e4, 4.1e4),
          K.compiled().observer_predict(c, 0.03, 0.01, 4e6, 1.2, 1e2, 1e-3, 4e4, 4.1e4))
    rng = np.random.default_rng(2)
    gains = rng.standard_normal(3 * 5 * 2)
    for hb in (0.0, 0.37):
        x_py, x_c = [1.0, 2.0, 3.0, 4.0, 5.0], np.array([1.0, 2.0, 3.0, 4.0, 5.0])
        steps.observer_correct(x_py, 0, gains.tolist(), 0, 5, 2, 1, 1.0 - hb, hb, [0.3, -0.2], 0)
        K.compiled().observer_correct(x_c, 0, gains, 0, 5, 2, 1, 1.0 - hb, hb, np.array([0.3, -0.2]), 0)
        _same(x_py, x_c)
    b, a = [0.1, 0.2, 0.05], [0.5, 0.15]
    u_py, y_py, u_c, y_c = [1.0, 2.0], [3.0, 4.0], np.array([1.0, 2.0]), np.array([3.0, 4.0])
    _same(lowpass_step(b, a, u_py, y_py, 1.5), K.compiled().lowpass_step(np.array(b), np.array(a), u_c, y_c, 1.5))
    _same(u_py + y_py, np.concatenate([u_c, y_c]))


def _imported_modules(path: pathlib.Path):
    """Every module an ``import`` statement of the file names (at any depth), relative imports resolved."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = ".".join(path.relative_to(PACKAGE.parent).with_suffix("").parts[:-1])
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from (a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")
                base = ".".join(parts[:len(parts) - node.level + 1] + ([base] if base else []))
            yield base
            yield from (f"{base}.{a.name}" for a in node.names)  # from wtmrc import sim


@pytest.mark.parametrize("layer", ["control", "measure", "plant"])
def test_lower_layers_import_nothing_from_sim(layer):
    bad = [(str(path.relative_to(PACKAGE)), name)
           for path in sorted((PACKAGE / layer).rglob("*.py"))
           for name in _imported_modules(path)
           if name == "wtmrc.sim" or name.startswith("wtmrc.sim.")]
    assert bad == []
