"""Tests of wtmrc.plant: right-hand sides, equilibria and Jacobians."""

import numpy as np
import pytest

from wtmrc.plant.models import DriveTrainActuatorModel, DriveTrainModel, OneMassModel
from wtmrc.plant.turbine import Aerodynamics, nrel5mw, steady_state

PARAMS = nrel5mw()
AERO = Aerodynamics(PARAMS)
MODELS = [OneMassModel(PARAMS, AERO), DriveTrainModel(PARAMS, AERO), DriveTrainActuatorModel(PARAMS, AERO)]


def _central_difference(f, z, rel=1e-5, floor=1e-7):
    cols = []
    for k in range(z.size):
        h = max(abs(z[k]) * rel, floor)
        dz = np.zeros_like(z)
        dz[k] = h
        cols.append((f(z + dz) - f(z - dz)) / (2 * h))
    return np.array(cols).T


@pytest.mark.parametrize("model", MODELS, ids=lambda m: type(m).__name__)
@pytest.mark.parametrize("v", [12.0, 13.7, 18.0, 25.0])
def test_operating_point_is_an_equilibrium(model, v):
    x0, u0, v0 = model.equilibrium(steady_state(AERO, v))
    dx = model.rhs(x0, u0, v0)
    scale = np.maximum(np.abs(x0), 1.0)
    assert np.all(np.abs(dx) / scale < 1e-12)


@pytest.mark.parametrize("model", MODELS, ids=lambda m: type(m).__name__)
@pytest.mark.parametrize("v", [12.0, 15.5, 22.0])
def test_jacobians_match_finite_differences(model, v):
    """Relative error below 1e-5, as the issue asks; at a point off the equilibrium too."""
    x0, u0, v0 = model.equilibrium(steady_state(AERO, v))
    x0 = x0 * 1.01  # off-equilibrium, to exercise every term
    u0 = u0 + np.array([0.01, 100.0])
    A, B, B_d = model.jacobians(x0, u0, v0)
    A_fd = _central_difference(lambda x: model.rhs(x, u0, v0), x0)
    B_fd = _central_difference(lambda u: model.rhs(x0, u, v0), u0)
    B_d_fd = _central_difference(lambda s: model.rhs(x0, u0, s[0]), np.array([v0]))
    for exact, approx in ((A, A_fd), (B, B_fd), (B_d, B_d_fd)):
        assert np.max(np.abs(exact - approx)) / np.max(np.abs(exact)) < 1e-5


def test_drive_train_mode_open_loop():
    """Brief: open-loop drive-train mode about -0.71 +/- 13.9j rad/s (5 % damping)."""
    A, _, _ = MODELS[1].jacobians(*MODELS[1].equilibrium(steady_state(AERO, 16.0)))
    eig = np.linalg.eigvals(A)
    mode = eig[np.argmax(eig.imag)]
    assert mode.real == pytest.approx(-0.71, abs=0.01)
    assert mode.imag == pytest.approx(13.9, abs=0.1)
    assert -mode.real / abs(mode) == pytest.approx(0.05, abs=0.002)


def test_three_dof_rotor_pole_equals_one_dof_pole():
    """The slow rotor pole of the elastic model is the stiff model's pole (J_1DOF)."""
    op = steady_state(AERO, 16.0)
    A1, _, _ = MODELS[0].jacobians(*MODELS[0].equilibrium(op))
    A3, _, _ = MODELS[1].jacobians(*MODELS[1].equilibrium(op))
    real = np.linalg.eigvals(A3)
    slow = real[np.argmin(np.abs(real))]
    assert slow.real == pytest.approx(A1[0, 0], rel=1e-3)


def test_generator_torque_enters_as_high_speed_shaft_torque():
    """Correction of the paper: -T_g/J_g (not -n_G T_g/J_g) so that T_r = n_G T_g in steady state."""
    _, B, _ = MODELS[1].jacobians(*MODELS[1].equilibrium(steady_state(AERO, 16.0)))
    assert B[1, 1] == pytest.approx(-1.0 / PARAMS.J_g)
    x0, _, _ = MODELS[1].equilibrium(steady_state(AERO, 16.0))
    assert MODELS[1].shaft_torque(x0) == pytest.approx(PARAMS.n_G * PARAMS.T_g_rated)


def test_actuator_model_structure():
    model = MODELS[2]
    A, B, _ = model.jacobians(*model.equilibrium(steady_state(AERO, 16.0)))
    assert A[3, 3] == pytest.approx(-1 / 0.3) and B[3, 1] == pytest.approx(1 / 0.3)
    assert model.C.tolist() == [[1, 0, 0, 0], [0, 0, 0, 1]]


def test_rhs_is_vectorised_over_turbines():
    model = MODELS[2]
    ops = [steady_state(AERO, v) for v in (12.0, 16.0, 20.0)]
    X = np.stack([model.equilibrium(op)[0] for op in ops], axis=1)
    U = np.stack([model.equilibrium(op)[1] for op in ops], axis=1)
    V = np.array([op.wind_speed for op in ops])
    many = model.rhs(X * 1.01, U, V)
    one = np.stack([model.rhs(X[:, k] * 1.01, U[:, k], V[k]) for k in range(3)], axis=1)
    assert many == pytest.approx(one, rel=1e-12)


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="tau_T_g_act must be > 0, got 0"):
        DriveTrainActuatorModel(PARAMS, tau_T_g_act=0.0)
    with pytest.raises(ValueError, match=r"x0 must have length 3, got length 2"):
        MODELS[1].jacobians([1.0, 2.0], [0.1, 4e4], 16.0)
    with pytest.raises(ValueError, match="v0 must be > 0"):
        MODELS[0].jacobians([1.2], [0.1, 4e4], -3.0)
    with pytest.raises(TypeError, match="params must be a TurbineParameters"):
        OneMassModel({"J_r": 1.0})


def test_the_simulator_uses_the_models_plant_away_from_equilibrium():
    """One plant: the simulator's derivative equals DriveTrainActuatorModel.rhs at random states
    far from any steady state (speeds 0.7..1.2 p.u., torsion and torque off their balance)."""
    from wtmrc.sim.simulator import plant_derivative
    from wtmrc.plant.turbine import Aerodynamics, nrel5mw

    p = nrel5mw()
    aero = Aerodynamics(p)
    model = DriveTrainActuatorModel(p, aero)
    rng = np.random.default_rng(11)
    for _ in range(20):
        v = rng.uniform(8.0, 24.0)
        w_r = rng.uniform(0.7, 1.2) * p.omega_r_rated
        x = np.array([w_r, p.n_G * w_r * rng.uniform(0.97, 1.03), rng.uniform(0.0, 8e-3),
                      rng.uniform(0.2, 1.0) * p.T_g_max])
        u = np.array([np.radians(rng.uniform(0.0, 25.0)), rng.uniform(0.0, 1.0) * p.T_g_max])
        want = model.rhs(x, u, v)
        got = plant_derivative(x, u, v, params=p, aero=aero)
        assert np.all(np.abs(want) > 1e-6)    # away from equilibrium: every derivative is non-zero
        np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-12 * np.abs(want).max())


def test_actuator_time_constant_is_a_turbine_parameter():
    from wtmrc.plant.turbine import nrel5mw

    assert nrel5mw().tau_T_g_act == 0.3
    assert DriveTrainActuatorModel(nrel5mw(tau_T_g_act=0.1)).tau_T_g_act == 0.1
    assert DriveTrainActuatorModel(nrel5mw(tau_T_g_act=0.1), tau_T_g_act=0.2).tau_T_g_act == 0.2
    with pytest.raises(ValueError, match="tau_T_g_act"):
        nrel5mw(tau_T_g_act=0.0)
