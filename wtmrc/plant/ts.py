"""Takagi-Sugeno model from local linearisation along steady operating points.

The nonlinear model is linearised at steady operating points ``c_0,i`` (one per
rule; the paper's premise ``z = v``, the wind speed, along the full-load region;
other premises of :data:`PREMISES` and any operating points with
:meth:`TSModel.from_operating_points`) and the submodels are blended by
triangular membership functions (paper eqs. ``Cont_TS_System`` and
``Cont_TS_System_with_affine_terms``)::

    dx/dt = sum_i h_i(z) (A_i x + B_i u + B_d,i v + a_i),
    a_i   = -A_i x_0,i - B_i u_0,i - B_d,i v_0,i .

The affine TS model reproduces the nonlinear right-hand side exactly at every
operating point (there it is zero, since each ``c_0,i`` is an equilibrium).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from itertools import product

import numpy as np

from wtmrc._validation import check_finite, check_increasing, check_positive
from wtmrc.plant.memberships import TriangularMemberships, rule_index
from wtmrc.plant.turbine import OperatingPoint, full_load_operating_points, steady_state

__all__ = ["DEFAULT_RULES", "PREMISES", "TSModel", "approximation_error", "approximation_error_peaks",
           "perturbed_approximation_error"]

#: The premise variables a TS model can be scheduled on, name -> what it is. Each is a function of
#: the state, the inputs and the wind (:meth:`TSModel.premise_value`):
#:
#: * ``"wind_speed"``: ``v``, the paper's premise (a controller gets it from an estimator);
#: * ``"rotor_speed"``: ``omega_r`` (rad/s), measured;
#: * ``"tip_speed_ratio"``: ``omega_r R / v``, the c_Q surface's own coordinate;
#: * ``"speed_and_pitch"``: ``omega_r / omega_r,rated + (beta - beta_min) / (1 rad)``, both
#:   measured: the rotor speed where the pitch rests at fine, the pitch where the speed rests at
#:   rated, so it grows along a strategy that holds one of them still in each region.
#:
#: The rules' premise values must increase strictly along the operating points
#: (:meth:`TSModel.from_operating_points` refuses otherwise).
PREMISES = {
    "wind_speed": "wind speed v (m/s)",
    "rotor_speed": "rotor speed omega_r (rad/s)",
    "tip_speed_ratio": "tip-speed ratio omega_r R / v",
    "speed_and_pitch": "omega_r / omega_r,rated + (beta - beta_min) / rad",
}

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
    premise : str
        The premise variable, a key of :data:`PREMISES` (``"wind_speed"`` by default).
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
    premise: str = "wind_speed"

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
        return cls.from_operating_points(model, full_load_operating_points(model.aero, centers))

    @classmethod
    def from_operating_points(cls, model, operating_points, premise: str = "wind_speed") -> "TSModel":
        """Linearise ``model`` at the given steady operating points, one rule each.

        Parameters
        ----------
        model : OneMassModel, DriveTrainModel or DriveTrainActuatorModel
        operating_points : sequence of OperatingPoint
            Steady states (e.g. :func:`wtmrc.plant.operating_strategy.strategy_operating_points`),
            in the order of their premise values.
        premise : str
            A key of :data:`PREMISES`; each rule's centre is its operating point's premise value.

        Raises
        ------
        ValueError
            If ``premise`` is unknown, or the premise values do not increase strictly along the
            operating points (naming the first two rules that break it): a premise that stays
            constant over part of the trajectory cannot tell those rules apart.
        """
        if premise not in PREMISES:
            raise ValueError(f"premise must be one of {', '.join(map(repr, PREMISES))}, got {premise!r}")
        ops = tuple(operating_points)
        if not ops:
            raise ValueError("operating_points must hold at least one operating point, got none")
        eq = [model.equilibrium(op) for op in ops]
        centers = np.array([_premise(premise, model.params, model.input_names, *e) for e in eq])
        for k in range(centers.size - 1):
            if not centers[k] < centers[k + 1]:
                raise ValueError(
                    f"premise {premise!r} must increase strictly along the operating points, but rule {k} "
                    f"(v = {ops[k].wind_speed:g} m/s) and rule {k + 1} (v = {ops[k + 1].wind_speed:g} m/s) "
                    f"have {centers[k]:.6g} and {centers[k + 1]:.6g}")
        mats = [model.jacobians(*e) for e in eq]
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
            operating_points=ops, model=model, premise=premise,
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

    def with_outputs(self, names) -> "TSModel":
        """The same TS model keeping only the outputs ``names`` (rows of ``C``), in that order."""
        names = tuple(names)
        unknown = [n for n in names if n not in self.output_names]
        if unknown or not names or len(set(names)) != len(names):
            raise ValueError(f"outputs must be distinct names from {self.output_names}, got {names}")
        keep = [self.output_names.index(n) for n in names]
        return replace(self, C=self.C[:, keep, :], output_names=names)

    def weights(self, z, *, outside: str | None = None):
        """Membership weights at premise ``z`` (see :class:`TriangularMemberships`)."""
        mf = self.memberships if outside is None else self.memberships.with_outside(outside)
        return mf(z)

    def premise_value(self, x, u, v) -> float:
        """The premise ``z`` of this model at state ``x``, inputs ``u`` (this model's) and wind ``v``."""
        params = self.model.params if self.model is not None else None
        return _premise(self.premise, params, self.input_names, x, u, v)

    def rhs(self, x, u, v, z=None, *, outside: str | None = None):
        """``dx/dt`` of the affine TS model; the premise ``z`` defaults to :meth:`premise_value`."""
        x = np.asarray(x, dtype=float)
        u = np.asarray(u, dtype=float)
        v = check_finite("v", v)
        h = self.weights(self.premise_value(x, u, v) if z is None else z, outside=outside)
        local = self.A @ x + self.B @ u + self.B_d[:, :, 0] * v + self.a
        return h @ local

    def __repr__(self) -> str:
        return (
            f"TSModel(rules={self.rules.tolist()}, premise={self.premise!r}, states={self.state_names}, "
            f"inputs={self.input_names}, outputs={self.output_names})"
        )


def _premise(premise: str, params, input_names, x, u, v) -> float:
    """The value of ``premise`` (a key of :data:`PREMISES`) at ``(x, u, v)``."""
    if premise == "wind_speed":
        return float(v)
    omega_r = float(np.asarray(x, dtype=float)[0])
    if premise == "rotor_speed":
        return omega_r
    if params is None:
        raise ValueError(f"premise {premise!r} needs the turbine's parameters: build the TS model with "
                         "TSModel.from_operating_points")
    if premise == "tip_speed_ratio":
        return omega_r * params.R / float(v)
    if "beta" not in input_names:
        raise ValueError(f"premise {premise!r} needs the pitch among the inputs, which are {tuple(input_names)}")
    beta = float(np.asarray(u, dtype=float)[list(input_names).index("beta")])
    return omega_r / params.omega_r_rated + (beta - params.beta_min)


def _points(ts: TSModel, wind_speeds, operating_points):
    """The wind speeds as an array and the steady state at each (given, or the full-load one)."""
    speeds = np.atleast_1d(np.asarray(wind_speeds, dtype=float))
    if operating_points is None:
        return speeds, [steady_state(ts.model.aero, float(v)) for v in speeds]
    ops = list(operating_points)
    if len(ops) != speeds.size or any(op.wind_speed != v for op, v in zip(ops, speeds)):
        raise ValueError(f"operating_points must be the steady states at wind_speeds, one each: got {len(ops)} "
                         f"for {speeds.size} wind speeds")
    return speeds, ops


def _held(ts: TSModel, model):
    """``(keep, dropped, u_0 of the rules, B of the dropped inputs)`` for the inputs left out of ``ts``."""
    keep = [model.input_names.index(n) for n in ts.input_names]
    dropped = [k for k in range(len(model.input_names)) if k not in keep]
    full = [model.equilibrium(o) for o in ts.operating_points]
    u0_full = np.stack([e[1] for e in full])
    B_dropped = np.stack([model.jacobians(*e)[1][:, dropped] for e in full])
    return keep, dropped, u0_full, B_dropped


def _ts_rhs(ts: TSModel, model, held, x, u_full, v, *, outside: str | None = None) -> np.ndarray:
    """``dx/dt`` of ``ts`` at the model's full input ``u_full`` (inputs left out act through ``u - u_0,i``)."""
    keep, dropped, u0_full, B_dropped = held
    z = _premise(ts.premise, model.params, model.input_names, x, u_full, v)
    h = ts.weights(z, outside=outside)
    extra = h @ np.einsum("nij,nj->ni", B_dropped, u_full[dropped] - u0_full[:, dropped])
    return ts.rhs(x, u_full[keep], v, z, outside=outside) + extra


def _inertia(ts: TSModel, model) -> float:
    return model.params.J_1DOF if ts.n_states == 1 else model.params.J_r


def approximation_error(ts: TSModel, wind_speeds, *, operating_points=None) -> dict:
    """How far the affine TS model is from the nonlinear model along the steady states.

    At each wind speed ``v`` the nonlinear model's steady state ``(x_ss, u_ss)``
    has ``f(x_ss, u_ss, v) = 0``; the TS model gives ``f_TS(x_ss, u_ss, v)``, its
    premise taken at that steady state.
    The residual of the rotor-speed equation, times the rotor inertia the model
    uses, is an aerodynamic-torque error in N m. Also compared: the TS model's
    blended pitch sensitivity ``sum h_i B_i[0, 0]`` against the nonlinear
    model's Jacobian at ``v``.

    Parameters
    ----------
    ts : TSModel
    wind_speeds : array_like
        m/s.
    operating_points : sequence of OperatingPoint, optional
        The steady states at ``wind_speeds`` (e.g. along an operating strategy,
        :func:`wtmrc.plant.operating_strategy.strategy_operating_points`); by default the
        full-load ones, :func:`wtmrc.plant.turbine.steady_state`.

    Returns
    -------
    dict
        ``wind_speed``, ``torque_error`` (N m), ``torque_error_rel`` (relative
        to rated aerodynamic torque), ``pitch_gain_error_rel`` (relative error
        of ``dT_r/dbeta``).

    Raises
    ------
    ValueError
        If a steady state's premise lies outside the rules' range.
    """
    model = ts.model
    if model is None:
        raise ValueError("ts has no nonlinear model attached (build it with TSModel.from_model)")
    speeds, ops = _points(ts, wind_speeds, operating_points)
    lo, hi = ts.memberships.range
    out = {"wind_speed": speeds, "torque_error": [], "torque_error_rel": [], "pitch_gain_error_rel": []}
    inertia = _inertia(ts, model)
    held = _held(ts, model)
    beta_col = ts.input_names.index("beta") if "beta" in ts.input_names else None
    for op in ops:
        x_ss, u_ss, v = model.equilibrium(op)
        z = _premise(ts.premise, model.params, model.input_names, x_ss, u_ss, v)
        if not lo <= z <= hi:
            unit = " m/s" if ts.premise == "wind_speed" else ""
            raise ValueError(f"{'wind_speed' if ts.premise == 'wind_speed' else 'premise ' + ts.premise} = "
                             f"{z:g}{unit} lies outside the rule range [{lo:g}, {hi:g}]")
        torque_err = float(_ts_rhs(ts, model, held, x_ss, u_ss, v)[0] * inertia)
        out["torque_error"].append(torque_err)
        out["torque_error_rel"].append(torque_err / model.params.rotor_torque_rated)
        if beta_col is None:
            out["pitch_gain_error_rel"].append(np.nan)
            continue
        B_true = model.jacobians(x_ss, u_ss, v)[1]
        b_ts = float(ts.weights(z) @ ts.B[:, 0, beta_col])
        out["pitch_gain_error_rel"].append((b_ts - B_true[0, 0]) / B_true[0, 0])
    return {k: np.asarray(val) for k, val in out.items()}


def perturbed_approximation_error(ts: TSModel, wind_speeds, *, operating_points=None,
                                  rotor_speed: float = 0.05, pitch: float = math.radians(1.0),
                                  wind: float = 0.05) -> dict:
    """How far the TS model is from the nonlinear model next to the steady states.

    At each steady state the rotor speed is moved by ``+/- rotor_speed`` (relative), the
    pitch by ``+/- pitch`` (rad) and the wind by ``+/- wind`` (relative): the 8 corners
    of that box. There the nonlinear model's state derivative is no longer zero; the TS
    model's, with its premise taken at the moved point (outside the rules it holds the end
    rule), is compared with it, as an aerodynamic-torque error (the rotor-speed equation's
    difference times the inertia). The nonlinearity sits in the aerodynamic torque only, so
    the other states are left at the steady state.

    Even the exact linearisation at the steady state itself misses the curvature: its error
    at the same corners, ``floor_rel``, is what no number of rules can go below.

    Parameters
    ----------
    ts : TSModel
    wind_speeds : array_like
        m/s.
    operating_points : sequence of OperatingPoint, optional
        As for :func:`approximation_error`.
    rotor_speed, pitch, wind : float
        Half-widths of the box: relative, rad, relative (default 5 %, 1 deg, 5 %).

    Returns
    -------
    dict
        ``wind_speed``; ``torque_error_rel`` and ``floor_rel``, the largest magnitude over the
        corners at each wind speed, relative to rated aerodynamic torque; ``corners``, how many
        of the 8 lie inside the rotor-performance table (the others are left out; NaN where none).
    """
    model = ts.model
    if model is None:
        raise ValueError("ts has no nonlinear model attached (build it with TSModel.from_model)")
    for name, value in (("rotor_speed", rotor_speed), ("pitch", pitch), ("wind", wind)):
        check_positive(name, value)
    speeds, ops = _points(ts, wind_speeds, operating_points)
    perf, p = model.aero.performance, model.params
    (tsr_lo, tsr_hi), (pitch_lo, pitch_hi) = perf.tsr_range, perf.pitch_range
    inertia, rated = _inertia(ts, model), p.rotor_torque_rated
    held = _held(ts, model)
    beta_col = model.input_names.index("beta")
    out = {"wind_speed": speeds, "torque_error_rel": [], "floor_rel": [], "corners": []}
    for op in ops:
        x_ss, u_ss, v_ss = model.equilibrium(op)
        A, B, B_d = model.jacobians(x_ss, u_ss, v_ss)
        worst, floor, count = 0.0, 0.0, 0
        for s_w, s_b, s_v in product((-1.0, 1.0), repeat=3):
            x = x_ss.copy()
            x[0] *= 1.0 + s_w * rotor_speed
            u = u_ss.copy()
            u[beta_col] += s_b * pitch
            v = v_ss * (1.0 + s_v * wind)
            if not (tsr_lo <= x[0] * p.R / v <= tsr_hi and pitch_lo <= u[beta_col] <= pitch_hi):
                continue
            count += 1
            f_true = model.rhs(x, u, v)
            f_ts = _ts_rhs(ts, model, held, x, u, v, outside="saturate")
            f_lin = A @ (x - x_ss) + B @ (u - u_ss) + B_d[:, 0] * (v - v_ss)
            worst = max(worst, abs(f_ts[0] - f_true[0]) * inertia / rated)
            floor = max(floor, abs(f_lin[0] - f_true[0]) * inertia / rated)
        out["torque_error_rel"].append(worst if count else np.nan)
        out["floor_rel"].append(floor if count else np.nan)
        out["corners"].append(count)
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
