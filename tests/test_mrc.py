"""Tests of wtmrc.design: reference models and the augmented TS model of eq. MRC_TS_full."""

import numpy as np
import pytest

from wtmrc.design.mrc import (
    AugmentedTS,
    ReferenceModel,
    augment,
    first_order_reference,
    split_gain,
    stack_gain,
)


def random_plant(seed=0, N=3, n=3, m=2, q=2):
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(N, n, n))
    B = rng.normal(size=(N, n, m))
    C = rng.normal(size=(N, q, n))
    return A, B, C


# ----------------------------------------------------------------- reference
def test_first_order_reference_is_the_papers_diag_form():
    r1 = first_order_reference(10.0)
    assert r1.A_r.tolist() == [[-0.1]]
    assert r1.E_r.tolist() == [[0.1]]
    assert r1.C_r.tolist() == [[1.0]]
    assert r1.F_r.tolist() == [[0.0]]
    assert r1.state_names == ("omega_r_ref",)
    r2 = first_order_reference(4.0, 0.3)
    assert np.allclose(r2.A_r, np.diag([-0.25, -1 / 0.3]))
    assert np.allclose(r2.E_r, -r2.A_r)
    assert np.array_equal(r2.C_r, np.eye(2))
    assert r2.state_names == ("omega_r_ref", "T_g_ref")
    assert np.allclose(r2.dc_gain(), np.eye(2))           # unit static gain
    assert np.allclose(r2.time_constants, [0.3, 4.0])


@pytest.mark.parametrize("args, name", [((0.0,), "tau_omega_r"), ((-1.0,), "tau_omega_r"),
                                        ((4.0, 0.0), "tau_T_g"), ((4.0, -0.3), "tau_T_g")])
def test_non_positive_time_constants_are_refused(args, name):
    with pytest.raises(ValueError, match=rf"{name} must be > 0"):
        first_order_reference(*args)


def test_reference_model_shapes_are_validated():
    with pytest.raises(ValueError, match=r"A_r must be square"):
        ReferenceModel(np.zeros((1, 2)), [[1.0]], [[1.0]])
    with pytest.raises(ValueError, match=r"E_r must have shape \(1, 'any'\)"):
        ReferenceModel([[-1.0]], np.ones((2, 1)), [[1.0]])
    with pytest.raises(ValueError, match=r"C_r must have shape \('any', 1\)"):
        ReferenceModel([[-1.0]], [[1.0]], np.ones((1, 2)))
    with pytest.raises(ValueError, match=r"F_r must have shape \(1, 1\)"):
        ReferenceModel([[-1.0]], [[1.0]], [[1.0]], F_r=np.ones((2, 2)))
    with pytest.raises(ValueError, match=r"A_r must be Hurwitz"):
        ReferenceModel([[0.5]], [[1.0]], [[1.0]])
    with pytest.raises(ValueError, match=r"state_names must have 1 entries"):
        ReferenceModel([[-1.0]], [[1.0]], [[1.0]], state_names=("a", "b"))


def test_reference_arrays_are_read_only():
    r = first_order_reference(10.0)
    with pytest.raises(ValueError):
        r.A_r[0, 0] = 1.0


# ----------------------------------------------------------------- augment
def test_augmented_blocks_follow_eq_MRC_TS_full():
    A, B, C = random_plant()
    ref = first_order_reference(2.0, 0.5)
    aug = augment((A, B, C), ref)
    n, l, q = 3, 2, 2
    assert isinstance(aug, AugmentedTS)
    assert aug.A_bar.shape == (3, n + l + q, n + l + q)
    for i in range(3):
        assert np.array_equal(aug.A_bar[i][:n, :n], A[i])
        assert np.array_equal(aug.A_bar[i][:n, n:], np.zeros((n, l + q)))
        assert np.array_equal(aug.A_bar[i][n:n + l, n:n + l], ref.A_r)
        assert np.array_equal(aug.A_bar[i][n + l:, :n], -C[i])
        assert np.array_equal(aug.A_bar[i][n + l:, n:n + l], ref.C_r)
        assert np.array_equal(aug.A_bar[i][n + l:, n + l:], np.zeros((q, q)))
        assert np.array_equal(aug.B_bar[i], np.vstack([B[i], np.zeros((l + q, 2))]))
        # E_i = 0, F_i = 0, F_r = 0 (the paper's case)
        assert np.array_equal(aug.E_bar[i], np.vstack([np.zeros((n, 2)), ref.E_r, np.zeros((q, 2))]))
        assert np.array_equal(aug.C_bar[i], np.hstack([-C[i], ref.C_r, np.zeros((q, q))]))
        assert np.array_equal(aug.F_bar[i], np.zeros((q, 2)))
    assert aug.state_names == ("x1", "x2", "x3", "omega_r_ref", "T_g_ref", "x_I_y1", "x_I_y2")
    assert aug.controllable_index.tolist() == [0, 1, 2, 5, 6]


def test_non_zero_E_F_and_F_r_are_supported():
    A, B, C = random_plant(N=2)
    E = np.ones((2, 3, 1))
    F = 2 * np.ones((2, 2, 1))
    ref = ReferenceModel([[-1.0]], [[1.0]], [[1.0], [0.5]], F_r=[[3.0], [4.0]])
    aug = augment((A, B, C), ref, E=E, F=F)
    assert np.array_equal(aug.E_bar[0][:3], E[0])
    assert np.array_equal(aug.E_bar[0][4:], ref.F_r - F[0])
    assert np.array_equal(aug.F_bar[1], ref.F_r - F[1])


def test_augment_accepts_objects_dicts_and_single_matrices():
    A, B, C = random_plant(N=1)

    class TS:
        pass

    ts = TS()
    ts.A, ts.B, ts.C, ts.rules = A, B, C, [12.0]
    ts.state_names, ts.input_names, ts.output_names = ("a", "b", "c"), ("u1", "u2"), ("y1", "y2")
    a1 = augment(ts, first_order_reference(1.0, 2.0))
    a2 = augment({"A": A, "B": B, "C": C}, first_order_reference(1.0, 2.0))
    a3 = augment((A[0], B[0], C[0]), first_order_reference(1.0, 2.0))
    assert np.array_equal(a1.A_bar, a2.A_bar) and np.array_equal(a1.A_bar, a3.A_bar)
    assert a1.state_names[:3] == ("a", "b", "c") and a1.rules.tolist() == [12.0]
    assert a1.state_names[-2:] == ("x_I_y1", "x_I_y2")


def test_augment_errors():
    A, B, C = random_plant()
    with pytest.raises(ValueError, match=r"reference has 1 outputs but the plant has q = 2"):
        augment((A, B, C), first_order_reference(1.0))
    with pytest.raises(ValueError, match=r"B must hold 3 submodels, got 2"):
        augment((A, B[:2], C), first_order_reference(1.0, 2.0))
    with pytest.raises(ValueError, match=r"C must have shape \('N', 'any', 3\)"):
        augment((A, B, C[:, :, :2]), first_order_reference(1.0, 2.0))
    with pytest.raises(TypeError, match=r"reference must be a ReferenceModel"):
        augment((A, B, C), "tau")
    with pytest.raises(ValueError, match=r"plant has no 'C' submodel matrices"):
        augment({"A": A, "B": B}, first_order_reference(1.0, 2.0))
    with pytest.raises(ValueError, match=r"E must have shape"):
        augment((A, B, C), first_order_reference(1.0, 2.0), E=np.ones((3, 2, 2)))


def test_closed_loop_eigenvalues_split_into_reference_and_controllable_part():
    A, B, C = random_plant(seed=3)
    ref = first_order_reference(2.0, 0.5)
    aug = augment((A, B, C), ref)
    K = np.random.default_rng(1).normal(size=(3, 2, aug.n_states))
    for i in range(3):
        for j in range(3):
            full = np.sort_complex(np.linalg.eigvals(aug.closed_loop(K, i, j)))
            ctrl, refp = aug.closed_loop_eigenvalues(K, i, j)
            assert np.allclose(np.sort_complex(np.concatenate([ctrl, refp])), full)
            assert np.allclose(np.sort(refp.real), [-2.0, -0.5])


def test_gain_blocks_use_the_papers_sign_of_K_I():
    A, B, C = random_plant()
    aug = augment((A, B, C), first_order_reference(2.0, 0.5))
    K_x, K_xr, K_I = np.ones((2, 3)), 2 * np.ones((2, 2)), 3 * np.ones((2, 2))
    K_bar = stack_gain(K_x, K_xr, K_I)
    assert K_bar.shape == (2, 7)
    assert np.all(K_bar[:, 5:] == -3)
    back = split_gain(aug, K_bar)
    assert all(np.array_equal(a, b) for a, b in zip(back, (K_x, K_xr, K_I)))
    with pytest.raises(ValueError, match=r"K_bar must have 7 columns"):
        split_gain(aug, np.ones((2, 6)))


def test_control_law_is_minus_the_blended_gain_times_the_state():
    A, B, C = random_plant()
    aug = augment((A, B, C), first_order_reference(2.0, 0.5))
    K = np.random.default_rng(4).normal(size=(3, 2, 7))
    h = np.array([0.0, 0.3, 0.7])
    x = np.arange(7.0)
    assert np.allclose(aug.control(K, h, x), -(0.3 * K[1] + 0.7 * K[2]) @ x)
    with pytest.raises(ValueError, match=r"weights must have length 3"):
        aug.control(K, [1.0], x)
    with pytest.raises(ValueError, match=r"K must have shape \(3, 2, 7\)"):
        aug.control(K[:, :, :6], h, x)


# ----------------------------------------------------------------- regulator equations
def test_regulator_equations_hold_for_a_random_family():
    from wtmrc.design.mrc import regulator_equations, tracking_solution

    A, B, C = random_plant(3, N=3, n=3, m=2, q=2)
    A = A - 4 * np.eye(3)                      # keep the exosystem's eigenvalues away from the zeros
    ref = first_order_reference(2.0, 0.5)
    Pi, Gamma = regulator_equations(A[0], B[0], C[0], ref)
    S = np.block([[ref.A_r, ref.E_r], [np.zeros((2, 4))]])
    assert np.allclose(A[0] @ Pi + B[0] @ Gamma, Pi @ S, atol=1e-10)
    assert np.allclose(C[0] @ Pi, np.hstack([ref.C_r, ref.F_r]), atol=1e-12)
    # random submodels have different solutions: the common Pi is their mean, Gamma least squares,
    # and the residual says how far that is from exact
    sol = tracking_solution(augment((A, B, C), ref))
    assert not sol.common and sol.spread > 1e-3 and sol.max_residual > 0


def test_the_turbine_models_have_one_exact_common_pi():
    """The premise enters only the rotor-speed row, where the pitch acts: Pi is rule independent."""
    from wtmrc.design.designs import design_problem
    from wtmrc.design.specs import design_specs
    from wtmrc.design.mrc import tracking_solution

    for spec in design_specs():
        _, aug, _ = design_problem(spec)
        sol = tracking_solution(aug)
        assert sol.common and sol.max_residual < 1e-9 * np.abs(aug.A).max()
        assert np.allclose(aug.C[0] @ sol.Pi_x, aug.reference.C_r)
        assert np.allclose(aug.C[0] @ sol.Pi_w, 0.0)


def test_torque_feedforward_is_the_actuator_inversion():
    """With tau_T_g = tau_act the torque row of the w-feedforward passes w_T through:
    T_g,d = x_r,T + tau_act dx_r,T/dt (the issue's formula), for any reference time constant."""
    from wtmrc.design.designs import design_problem
    from wtmrc.design.specs import design_specs
    from wtmrc.design.mrc import tracking_solution

    _, aug, _ = design_problem(design_specs()[1])
    tau_act = 0.3
    for tau_T in (0.3, 0.025):
        ref = first_order_reference(10.0, tau_T)
        sol = tracking_solution(augment((aug.A, aug.B, aug.C), ref, rules=aug.rules))
        # Gamma x_r + Gamma_w w on the torque row: (1 - tau_act/tau_T) x_r,T + tau_act/tau_T w_T
        assert np.allclose(sol.Gamma_x[:, 1, 1], 1 - tau_act / tau_T)
        assert np.allclose(sol.Gamma_w[:, 1, 1], tau_act / tau_T)
        assert np.allclose(sol.Gamma_x[:, 1, 0], 0) and np.allclose(sol.Gamma_w[:, 1, 0], 0)


def test_a_reference_pole_at_a_transmission_zero_is_named():
    from wtmrc.design.mrc import regulator_equations

    # y = x1 of x1' = -x1 + u ... with a zero at s = -2: G(s) = (s + 2) / ((s + 1)(s + 3))
    A = np.array([[-1.0, 0.0], [0.0, -3.0]])
    B = np.array([[1.0], [1.0]])
    C = np.array([[0.5, 0.5]])                  # G = 0.5/(s+1) + 0.5/(s+3) = (s + 2)/((s+1)(s+3))
    ref = ReferenceModel([[-2.0]], [[2.0]], [[1.0]])
    with pytest.raises(ValueError, match=r"rule 13: the regulator equations have no solution: the exosystem "
                                         r"eigenvalue -2 is a transmission zero"):
        regulator_equations(A, B, C, ref, rule=13)
    with pytest.raises(ValueError, match=r"as many inputs as tracked outputs"):
        regulator_equations(A, np.ones((2, 2)), C, ref)


def test_tracking_gains_are_the_papers_law_in_error_coordinates():
    from wtmrc.design.mrc import error_system, tracking_gains, tracking_solution

    A, B, C = random_plant(5, N=2, n=3, m=2, q=2)
    aug = augment((A - 4 * np.eye(3), B, C), first_order_reference(2.0, 0.5))
    sol = tracking_solution(aug)
    rng = np.random.default_rng(1)
    K_c = rng.normal(size=(2, 2, 5))
    K_bar, K_w = tracking_gains(aug, sol, K_c)
    x, xr, xI, w = rng.normal(size=3), rng.normal(size=2), rng.normal(size=2), rng.normal(size=2)
    xbar = np.concatenate([x, xr, xI])
    e = x - sol.Pi_x @ xr - sol.Pi_w @ w
    j = 1
    u_paper = -K_bar[j] @ xbar + K_w[j] @ w
    u_error = sol.Gamma_x[j] @ xr + sol.Gamma_w[j] @ w - K_c[j] @ np.concatenate([e, xI])
    assert np.allclose(u_paper, u_error)
    es = error_system(aug, sol)
    assert es["A"].shape == (2, 5, 5) and np.allclose(es["E"][:, :3], -sol.Pi_x @ aug.reference.E_r)
