"""Nonlinear drive-train models of the paper and their Jacobians.

Three models, each with a right-hand side ``rhs(x, u, v)`` usable by an ODE
integrator and analytic Jacobians ``jacobians(x0, u0, v0) -> (A, B, B_d)``
computed from the spline derivatives of the rotor-performance table:

* :class:`OneMassModel` -- the stiff (1-DOF) drive train, paper eq. ``ODE_1massDT``,
  ``x = [omega_r]``, ``u = [beta, T_g]``.
* :class:`DriveTrainModel` -- the elastic (3-DOF) drive train, paper eq.
  ``ODE_3DOF_WTmdl``, ``x = [omega_r, omega_g, delta_theta]``, ``u = [beta, T_g]``.
* :class:`DriveTrainActuatorModel` -- the 3-DOF model plus the first-order
  generator-torque actuator, paper eqs. ``GenTorque_Dynamic`` and
  ``TS_3DOF_TgDynamic``, ``x = [omega_r, omega_g, delta_theta, T_g]``,
  ``u = [beta, T_g_d]``.

The disturbance is the wind speed ``v``. All arrays are SI (pitch in rad).
``rhs`` is vectorised: ``x`` may have shape ``(n,)`` or ``(n, K)`` for ``K``
independent turbines (``u`` then ``(m, K)``, ``v`` scalar or ``(K,)``).

Corrections to the paper's eq. ``ODE_3DOF_WTmdl`` (stated in the book):

1. the generator equation divides by ``J_g``, not ``J_r`` (the paper's own
   Jacobian ``TS_3DOF_WT_DT`` already has ``1/J_g``);
2. the generator torque enters the generator equation as ``- T_g``, not
   ``- n_G T_g``: ``T_g`` (43 093.55 N m rated) is the high-speed-shaft torque,
   and the shaft torque referred to that shaft is
   ``k_S n_G delta_theta + d_S (n_G omega_r - omega_g)``. With ``- n_G T_g``
   the steady state would need ``T_r = n_G**2 T_g``, contradicting the 1-DOF
   model's ``T_r = n_G T_g`` and the rated values of the turbine table. The
   input matrices (paper eqs. ``3DOF_Input_Matrix``, ``TS_3DOF_TgDynamic``)
   accordingly carry ``-1/J_g`` where the paper has ``-n_G/J_g``.
"""

from __future__ import annotations

import numpy as np

from wtmrc._validation import as_vector, check_positive
from wtmrc.plant.turbine import (
    Aerodynamics,
    OperatingPoint,
    TurbineParameters,
    default_aerodynamics,
    steady_state,
)

__all__ = ["OneMassModel", "DriveTrainModel", "DriveTrainActuatorModel", "plant_coefficients", "plant_rhs"]


def plant_coefficients(params: TurbineParameters, tau_T_g_act: float | None = None) -> tuple:
    """The constants of :func:`plant_rhs` for ``params`` (a tuple of 10 floats).

    ``tau_T_g_act`` defaults to ``params.tau_T_g_act``.
    """
    p = params
    tau = p.tau_T_g_act if tau_T_g_act is None else check_positive("tau_T_g_act", tau_T_g_act)
    n, kS, dS = p.n_G, p.k_S, p.d_S
    return (dS * n * n / p.J_r, dS * n / p.J_r, kS * n * n / p.J_r,
            dS * n / p.J_g, dS / p.J_g, kS * n / p.J_g, 1.0 / n, p.J_r, p.J_g, float(tau))


def plant_rhs(c, w_r, w_g, dth, T_g, T_r, T_g_d):
    """Right-hand side of the elastic drive train with the torque actuator (the one plant).

    ``c`` from :func:`plant_coefficients`; the states ``omega_r, omega_g,
    delta_theta, T_g``, the aerodynamic torque ``T_r`` and the torque demand
    ``T_g_d`` are floats or arrays of one shape (one entry per run: vectorised
    over runs). Returns ``(domega_r, domega_g, ddelta_theta, dT_g)``; for the
    3-DOF model without actuator ignore the last entry.

    Plain arithmetic only, so that the same function serves the models of this
    module (numpy arrays) and the simulator's compiled kernel
    (:mod:`wtmrc.sim.kernel`, which compiles it with numba).
    """
    a11, a12, a13, a21, a22, a23, inv_n, J_r, J_g, tau = c
    return (
        T_r / J_r - a11 * w_r + a12 * w_g - a13 * dth,
        a21 * w_r - a22 * w_g + a23 * dth - T_g / J_g,
        w_r - w_g * inv_n,
        (T_g_d - T_g) / tau,
    )


class _DriveTrainBase:
    """Common parts: parameters, names, output matrix, equilibrium."""

    state_names: tuple[str, ...] = ()
    input_names: tuple[str, ...] = ()
    output_names: tuple[str, ...] = ("omega_r",)
    disturbance_names: tuple[str, ...] = ("v",)

    def __init__(self, params: TurbineParameters, aero: Aerodynamics | None = None):
        if not isinstance(params, TurbineParameters):
            raise TypeError(f"params must be a TurbineParameters, got {type(params).__name__}")
        self.params = params
        self.aero = aero if aero is not None else default_aerodynamics(params)

    @property
    def n_states(self) -> int:
        return len(self.state_names)

    @property
    def n_inputs(self) -> int:
        return len(self.input_names)

    @property
    def C(self) -> np.ndarray:
        """Output matrix (constant): picks the outputs out of the state."""
        C = np.zeros((len(self.output_names), self.n_states))
        for row, name in enumerate(self.output_names):
            C[row, self.state_names.index(name)] = 1.0
        return C

    def output(self, x):
        """``y = C x``."""
        return self.C @ np.asarray(x, dtype=float)

    def _check_point(self, x0, u0, v0):
        x0 = as_vector("x0", x0, length=self.n_states)
        u0 = as_vector("u0", u0, length=self.n_inputs)
        v0 = check_positive("v0", v0)
        return x0, u0, v0

    def equilibrium(self, op: OperatingPoint):
        """``(x0, u0, v0)`` of this model at a steady operating point."""
        raise NotImplementedError

    def __repr__(self) -> str:
        return f"{type(self).__name__}(states={self.state_names}, inputs={self.input_names})"


class OneMassModel(_DriveTrainBase):
    """Stiff drive train (paper eq. ``ODE_1massDT``).

    ``J_1DOF domega_r/dt = T_r(v, omega_r, beta) - n_G T_g``, with
    ``J_1DOF = J_r + n_G**2 J_g``.
    """

    state_names = ("omega_r",)
    input_names = ("beta", "T_g")

    def rhs(self, x, u, v):
        """``dx/dt`` for state ``x = [omega_r]``, input ``u = [beta, T_g]``, wind ``v``."""
        p = self.params
        x = np.asarray(x, dtype=float)
        u = np.asarray(u, dtype=float)
        T_r = self.aero.rotor_torque(v, x[0], u[0])
        return np.stack([(T_r - p.n_G * u[1]) / p.J_1DOF])

    def jacobians(self, x0, u0, v0):
        """``(A, B, B_d)`` of eq. ``1DOF_model_matrices`` at ``(x0, u0, v0)``."""
        x0, u0, v0 = self._check_point(x0, u0, v0)
        p = self.params
        _, d_v, d_w, d_b = self.aero.rotor_torque_partials(v0, x0[0], u0[0])
        J = p.J_1DOF
        A = np.array([[d_w / J]])
        B = np.array([[d_b / J, -p.n_G / J]])
        B_d = np.array([[d_v / J]])
        return A, B, B_d

    def equilibrium(self, op: OperatingPoint):
        return np.array([op.rotor_speed]), np.array([op.pitch, op.generator_torque]), op.wind_speed


class DriveTrainModel(_DriveTrainBase):
    """Elastic two-mass drive train (paper eq. ``ODE_3DOF_WTmdl``, corrected).

    .. code-block:: text

        J_r domega_r/dt = T_r - d_S n_G^2 omega_r + d_S n_G omega_g - k_S n_G^2 delta_theta
        J_g domega_g/dt = d_S n_G omega_r - d_S omega_g + k_S n_G delta_theta - T_g
        ddelta_theta/dt = omega_r - omega_g / n_G

    ``omega_g`` is the generator (high-speed shaft) speed, ``delta_theta`` the
    shaft torsion angle referred to the low-speed shaft, ``k_S`` and ``d_S``
    the high-speed-shaft stiffness and damping of the turbine table.
    """

    state_names = ("omega_r", "omega_g", "delta_theta")
    input_names = ("beta", "T_g")

    def shaft_torque(self, x):
        """Low-speed-shaft torque ``n_G^2 (k_S delta_theta + d_S (omega_r - omega_g/n_G))`` in N m."""
        p = self.params
        x = np.asarray(x, dtype=float)
        return p.n_G**2 * (p.k_S * x[2] + p.d_S * (x[0] - x[1] / p.n_G))

    def _mechanics(self, x, T_r, T_g):
        dw_r, dw_g, ddth, _ = plant_rhs(plant_coefficients(self.params, 1.0), x[0], x[1], x[2], T_g, T_r, T_g)
        return dw_r, dw_g, ddth

    def rhs(self, x, u, v):
        """``dx/dt`` for ``x = [omega_r, omega_g, delta_theta]``, ``u = [beta, T_g]``."""
        x = np.asarray(x, dtype=float)
        u = np.asarray(u, dtype=float)
        T_r = self.aero.rotor_torque(v, x[0], u[0])
        return np.stack(np.broadcast_arrays(*self._mechanics(x, T_r, u[1])))

    def _mechanics_jacobian(self, d_w):
        p = self.params
        n = p.n_G
        return np.array(
            [
                [(d_w - p.d_S * n**2) / p.J_r, p.d_S * n / p.J_r, -p.k_S * n**2 / p.J_r],
                [p.d_S * n / p.J_g, -p.d_S / p.J_g, p.k_S * n / p.J_g],
                [1.0, -1.0 / n, 0.0],
            ]
        )

    def jacobians(self, x0, u0, v0):
        """``(A, B, B_d)`` of eqs. ``TS_3DOF_WT_DT`` and ``3DOF_Input_Matrix`` (corrected)."""
        x0, u0, v0 = self._check_point(x0, u0, v0)
        p = self.params
        _, d_v, d_w, d_b = self.aero.rotor_torque_partials(v0, x0[0], u0[0])
        A = self._mechanics_jacobian(d_w)
        B = np.array([[d_b / p.J_r, 0.0], [0.0, -1.0 / p.J_g], [0.0, 0.0]])
        B_d = np.array([[d_v / p.J_r], [0.0], [0.0]])
        return A, B, B_d

    def equilibrium(self, op: OperatingPoint):
        p = self.params
        x0 = np.array([op.rotor_speed, op.rotor_speed * p.n_G, op.generator_torque / (p.k_S * p.n_G)])
        return x0, np.array([op.pitch, op.generator_torque]), op.wind_speed


class DriveTrainActuatorModel(DriveTrainModel):
    """Elastic drive train plus generator-torque actuator (paper eq. ``TS_3DOF_TgDynamic``).

    Adds ``dT_g/dt = (T_g_d - T_g) / tau_T_g_act`` (eq. ``GenTorque_Dynamic``);
    the outputs are ``y = [omega_r, T_g]`` (eq. ``TS_3DOF_TgDynamic_Output``).

    Parameters
    ----------
    params : TurbineParameters
    aero : Aerodynamics, optional
    tau_T_g_act : float, optional
        Actuator time constant in s; by default the turbine's,
        ``params.tau_T_g_act`` (0.3 s for the NREL 5 MW, the paper's torque design).
    """

    state_names = ("omega_r", "omega_g", "delta_theta", "T_g")
    input_names = ("beta", "T_g_d")
    output_names = ("omega_r", "T_g")

    def __init__(self, params: TurbineParameters, aero: Aerodynamics | None = None, *,
                 tau_T_g_act: float | None = None):
        super().__init__(params, aero)
        self.tau_T_g_act = params.tau_T_g_act if tau_T_g_act is None else check_positive("tau_T_g_act", tau_T_g_act)

    @property
    def coefficients(self) -> tuple:
        """The constants of :func:`plant_rhs` for this model."""
        return plant_coefficients(self.params, self.tau_T_g_act)

    def rhs(self, x, u, v):
        """``dx/dt`` for ``x = [omega_r, omega_g, delta_theta, T_g]``, ``u = [beta, T_g_d]``."""
        x = np.asarray(x, dtype=float)
        u = np.asarray(u, dtype=float)
        T_r = self.aero.rotor_torque(v, x[0], u[0])
        return np.stack(np.broadcast_arrays(*plant_rhs(self.coefficients, x[0], x[1], x[2], x[3], T_r, u[1])))

    def jacobians(self, x0, u0, v0):
        """``(A, B, B_d)`` of eqs. ``TS_3DOF_TgDynamic`` and ``TS_3DOF_TgDynamic_Input`` (corrected)."""
        x0, u0, v0 = self._check_point(x0, u0, v0)
        p = self.params
        _, d_v, d_w, d_b = self.aero.rotor_torque_partials(v0, x0[0], u0[0])
        tau = self.tau_T_g_act
        A = np.zeros((4, 4))
        A[:3, :3] = self._mechanics_jacobian(d_w)
        A[1, 3] = -1.0 / p.J_g
        A[3, 3] = -1.0 / tau
        B = np.array([[d_b / p.J_r, 0.0], [0.0, 0.0], [0.0, 0.0], [0.0, 1.0 / tau]])
        B_d = np.array([[d_v / p.J_r], [0.0], [0.0], [0.0]])
        return A, B, B_d

    def equilibrium(self, op: OperatingPoint):
        x3, u, v = super().equilibrium(op)
        return np.append(x3, op.generator_torque), u, v

    def __repr__(self) -> str:
        return f"{super().__repr__()[:-1]}, tau_T_g_act={self.tau_T_g_act:g})"


_OFFSET_CACHE: dict = {}  # (id(aero), rules) -> (aero, operating points (x_0, u_0) of the rules)


def rule_operating_points(aero, rules) -> list:
    """``(x_0,i, u_0,i)`` of :class:`DriveTrainActuatorModel` at each rule's steady state."""
    key = (id(aero), tuple(rules))
    hit = _OFFSET_CACHE.get(key)
    if hit is not None and hit[0] is aero:
        return hit[1]
    model = DriveTrainActuatorModel(aero.params, aero)
    ops = [tuple(a.copy() for a in model.equilibrium(steady_state(aero, v))[:2]) for v in rules]
    if len(_OFFSET_CACHE) >= 64:
        _OFFSET_CACHE.clear()
    _OFFSET_CACHE[key] = (aero, ops)
    return ops
