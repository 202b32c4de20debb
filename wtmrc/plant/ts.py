"""Takagi-Sugeno model from local linearisation along the full-load region.

The nonlinear model is linearised at steady operating points ``c_0,i`` (one per
rule, premise ``z = v`` the wind speed) and the submodels are blended by
triangular membership functions (paper eqs. ``Cont_TS_System`` and
``Cont_TS_System_with_affine_terms``)::

    dx/dt = sum_i h_i(z) (A_i x + B_i u + B_d,i v + a_i),
    a_i   = -A_i x_0,i - B_i u_0,i - B_d,i v_0,i .

The affine TS model reproduces the nonlinear right-hand side exactly at every
operating point (there it is zero, since each ``c_0,i`` is an equilibrium).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from wtmrc._validation import check_finite, check_increasing
from wtmrc.plant.memberships import TriangularMemberships, rule_index
from wtmrc.plant.turbine import OperatingPoint, full_load_operating_points, steady_state

__all__ = ["DEFAULT_RULES", "TSModel", "approximation_error", "approximation_error_peaks"]

#: Default rule set, the premise values (wind speeds, m/s) of the operating points.
#: 12 to 25 m/s in 1 m/s steps: the full-load region the paper's scenarios use
#: (turbulence and gusts starting at 12..18 m/s) up to cut-out, on the grid of
#: the NREL report's steady-state table. The paper does not state its count;
#: its figures 2 and 3 show points spread over the full-load region.
DEFAULT_RULES = tuple(float(v) for v in range(12, 26))

@dataclass(frozen=True, eq=False)
class TSModel:
    """Takagi-Sugeno model: stacked submodels, affine terms and memberships.

    Attributes
    ----------
    rules : ndarray, shape (N,)
        Premise value (wind speed, m/s) of each rule.
    A, B, B_d, C : ndarray
        Submodel matrices, shapes ``(N, n, n)``, ``(N, n, m)``, ``(N, n, 1)``,
        ``(N, q, n)``.
    a : ndarray, shape (N, n)
        Affine terms ``a_i = -A_i x_0,i - B_i u_0,i - B_d,i v_0,i``.
    x0, u0, v0 : ndarray
        Operating points ``c_0,i``.
    state_names, input_names, output_names : tuple of str
    memberships : TriangularMemberships
    operating_points : tuple of OperatingPoint
    model : object
        The nonlinear model the submodels were linearised from.
    """

    rules: np.ndarray
    A: np.ndarray
    B: np.ndarray
    B_d: np.ndarray
    C: np.ndarray
    a: np.ndarray
    x0: np.ndarray
    u0: np.ndarray
    v0: np.ndarray
    state_names: tuple
    input_names: tuple
    output_names: tuple
    memberships: TriangularMemberships
    operating_points: tuple = field(default=())
    model: object = None

    @classmethod
    def from_model(cls, model, rules=DEFAULT_RULES) -> "TSModel":
        """Linearise ``model`` at the full-load steady state of each rule's wind speed.

        Parameters
        ----------
        model : OneMassModel, DriveTrainModel or DriveTrainActuatorModel
        rules : array_like
            Wind speeds of the operating points (m/s), strictly increasing, all
            inside the full-load region of the model's rotor-performance table.

        Raises
        ------
        ValueError
            If ``rules`` is not strictly increasing or a rule lies outside the
            full-load region.
        """
        centers = check_increasing("rules", rules, min_length=1)
        ops = full_load_operating_points(model.aero, centers)
        mats = [model.jacobians(*model.equilibrium(op)) for op in ops]
        eq = [model.equilibrium(op) for op in ops]
        A = np.stack([m[0] for m in mats])
        B = np.stack([m[1] for m in mats])
        B_d = np.stack([m[2] for m in mats])
        x0 = np.stack([e[0] for e in eq])
        u0 = np.stack([e[1] for e in eq])
        v0 = np.array([e[2] for e in eq])
        a = -(np.einsum("nij,nj->ni", A, x0) + np.einsum("nij,nj->ni", B, u0) + B_d[:, :, 0] * v0[:, None])
        C = np.repeat(model.C[None], centers.size, axis=0)
        return cls(
            rules=centers, A=A, B=B, B_d=B_d, C=C, a=a, x0=x0, u0=u0, v0=v0,
            state_names=tuple(model.state_names), input_names=tuple(model.input_names),
            output_names=tuple(model.output_names), memberships=TriangularMemberships(centers),
            operating_points=tuple(ops), model=model,
        )

    @property
    def n_rules(self) -> int:
        return int(self.rules.size)

    @property
    def n_states(self) -> int:
        return int(self.A.shape[1])

    @property
    def n_inputs(self) -> int:
        return int(self.B.shape[2])

    def open_loop_poles(self, wind_speed: float | None = None) -> np.ndarray:
        """Eigenvalues of every submodel ``A_i``, shape ``(N, n)``, sorted by real part.

        With ``wind_speed`` (one of :attr:`rules`, m/s), that rule's only, shape ``(n,)``.
        """
        poles = np.linalg.eigvals(self.A)
        order = np.argsort(poles.real, axis=1, kind="stable")
        poles = np.take_along_axis(poles, order, axis=1)
        return poles if wind_speed is None else poles[rule_index(self.rules, wind_speed)]

    def with_inputs(self, names) -> "TSModel":
        """The same TS model keeping only the inputs ``names`` (others held at ``u_0,i``).

        The affine terms absorb the dropped inputs' operating values, so the
        model still equals the nonlinear one at every operating point.
        """
        names = tuple(names)
        unknown = [n for n in names if n not in self.input_names]
        if unknown or not names:
            raise ValueError(f"inputs must be a non-empty subset of {self.input_names}, got {names}")
        keep = [self.input_names.index(n) for n in names]
        dropped = [k for k in range(self.n_inputs) if k not in keep]
        a = self.a + np.einsum("nij,nj->ni", self.B[:, :, dropped], self.u0[:, dropped])
        return replace(self, B=self.B[:, :, keep], u0=self.u0[:, keep], a=a, input_names=names)

    def weights(self, z, *, outside: str | None = None):
        """Membership weights at premise ``z`` (see :class:`TriangularMemberships`)."""
        mf = self.memberships if outside is None else self.memberships.with_outside(outside)
        return mf(z)

    def rhs(self, x, u, v, z=None, *, outside: str | None = None):
        """``dx/dt`` of the affine TS model; the premise ``z`` defaults to ``v``."""
        x = np.asarray(x, dtype=float)
        u = np.asarray(u, dtype=float)
        v = check_finite("v", v)
        h = self.weights(v if z is None else z, outside=outside)
        local = self.A @ x + self.B @ u + self.B_d[:, :, 0] * v + self.a
        return h @ local

    def __repr__(self) -> str:
        return (
            f"TSModel(rules={self.rules.tolist()}, states={self.state_names}, "
            f"inputs={self.input_names}, outputs={self.output_names})"
        )


def approximation_error(ts: TSModel, wind_speeds) -> dict:
    """How far the affine TS model is from the nonlinear model along the steady states.

    At each wind speed ``v`` the nonlinear model's steady state ``(x_ss, u_ss)``
    has ``f(x_ss, u_ss, v) = 0``; the TS model gives ``f_TS(x_ss, u_ss, v)``.
    The residual of the rotor-speed equation, times the rotor inertia the model
    uses, is an aerodynamic-torque error in N m. Also compared: the TS model's
    blended pitch sensitivity ``sum h_i B_i[0, 0]`` against the nonlinear
    model's Jacobian at ``v``.

    Returns
    -------
    dict
        ``wind_speed``, ``torque_error`` (N m), ``torque_error_rel`` (relative
        to rated aerodynamic torque), ``pitch_gain_error_rel`` (relative error
        of ``dT_r/dbeta``).
    """
    model = ts.model
    if model is None:
        raise ValueError("ts has no nonlinear model attached (build it with TSModel.from_model)")
    speeds = np.atleast_1d(np.asarray(wind_speeds, dtype=float))
    lo, hi = ts.memberships.range
    out = {"wind_speed": speeds, "torque_error": [], "torque_error_rel": [], "pitch_gain_error_rel": []}
    inertia = model.params.J_1DOF if ts.n_states == 1 else model.params.J_r
    keep = [model.input_names.index(n) for n in ts.input_names]
    dropped = [k for k in range(len(model.input_names)) if k not in keep]
    full = [model.equilibrium(o) for o in ts.operating_points]
    u0_full = np.stack([e[1] for e in full])
    B_dropped = np.stack([model.jacobians(*e)[1][:, dropped] for e in full])
    beta_col = ts.input_names.index("beta") if "beta" in ts.input_names else None
    for v in speeds:
        if not lo <= v <= hi:
            raise ValueError(f"wind_speed = {v:g} m/s lies outside the rule range [{lo:g}, {hi:g}]")
        x_ss, u_ss, _ = model.equilibrium(steady_state(model.aero, float(v)))
        h = ts.weights(v)
        # inputs left out of the TS model act through their deviation from u_0,i
        held = h @ np.einsum("nij,nj->ni", B_dropped, u_ss[dropped] - u0_full[:, dropped])
        torque_err = float((ts.rhs(x_ss, u_ss[keep], v) + held)[0] * inertia)
        out["torque_error"].append(torque_err)
        out["torque_error_rel"].append(torque_err / model.params.rotor_torque_rated)
        if beta_col is None:
            out["pitch_gain_error_rel"].append(np.nan)
            continue
        B_true = model.jacobians(x_ss, u_ss, v)[1]
        b_ts = float(h @ ts.B[:, 0, beta_col])
        out["pitch_gain_error_rel"].append((b_ts - B_true[0, 0]) / B_true[0, 0])
    return {k: np.asarray(val) for k, val in out.items()}


def approximation_error_peaks(error: dict) -> dict[str, float]:
    """The largest magnitudes of an :func:`approximation_error` result, in per cent.

    Parameters
    ----------
    error : dict
        What :func:`approximation_error` returns.

    Returns
    -------
    dict
        ``torque_error_pct``: the largest ``|torque_error_rel|`` (per cent of rated aerodynamic
        torque); ``pitch_gain_error_pct``: the largest ``|pitch_gain_error_rel|`` (per cent; NaN
        when the TS model has no pitch input).
    """
    return {"torque_error_pct": 100 * float(np.max(np.abs(error["torque_error_rel"]))),
            "pitch_gain_error_pct": 100 * float(np.max(np.abs(error["pitch_gain_error_rel"])))}
