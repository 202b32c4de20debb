"""The paper's two controller designs, their combination and the shipped controller.

Table I of the paper defines two LMI syntheses:

* the **rotor-speed design** ``K_bar_omega_r``: 1-DOF drive train, pitch input
  only, reference ``tau_omega_r = 10 s``, D-region ``alpha_min = 0.1``,
  ``alpha_max = 1``, ``theta = 1.51 rad``, ``gamma = 3``;
* the **torque design** ``K_bar_T_g``: 3-DOF drive train with the generator
  torque actuator (``tau_T_g_act = tau_T_g = 0.3 s``), inputs
  ``[beta, T_g_d]``, reference ``diag(tau_omega_r = 4 s, tau_T_g = 0.3 s)``,
  ``alpha_min = 0.2``, ``alpha_max = 2``, ``theta = 1.51 rad``, ``gamma = 1.5``.

:func:`combine` builds the paper's ``K_MT`` (eq. ``Full_MRC_K``): the pitch
row from the rotor-speed design, the torque row from the torque design, with
zeros where a row would otherwise see the other channel's reference and
integrator. ``K_MT`` did not come out of one LMI problem, so its closed loop
is checked again: eigenvalues of every active pair and an analysis LMI with
the gains fixed (:func:`wtmrc.lmi.analyse`).

Units of the synthesis
----------------------
The LMIs are solved in per-unit coordinates (:class:`wtmrc.lmi.Scaling`):
each plant state divided by its full-load operating value (rated rotor speed
1.267 rad/s, rated generator speed, rated shaft torsion, rated generator
torque 43 093.55 N m), the pitch in rad, ``T_g_d`` per rated torque, the
reference states, the reference signal ``w``, the tracking error and the
integrator states (per second) per rated rotor speed and rated torque. The
paper does not say in which units ``gamma`` is meant; here ``gamma`` is the
L2 gain from ``w`` (p.u.) to ``epsilon`` (p.u.). The returned gains are SI.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from wtmrc._validation import check_positive
from wtmrc.lmi import (
    AnalysisResult,
    DRegion,
    PDCGains,
    Scaling,
    Verification,
    analyse,
    hinf_norm,
    minimal_gamma,
    synthesize,
    verify,
)
from wtmrc.mrc import AugmentedTS, ReferenceModel, augment, first_order_reference

__all__ = [
    "COMBINED_STATE_NAMES",
    "CombinedDesign",
    "Design",
    "DesignSpec",
    "MRCController",
    "ROTOR_SPEED_SPEC",
    "TORQUE_SPEC",
    "combine",
    "design",
    "gamma_study",
    "paper_controller",
    "per_unit_scaling",
    "rotor_speed_design",
    "smallest_gamma",
    "summary_rows",
    "table_one",
    "torque_design",
    "tracking_eigenvalue_spread",
]

#: State order of the combined controller ``K_MT`` (and of :class:`MRCController`).
COMBINED_STATE_NAMES = (
    "omega_r", "omega_g", "delta_theta", "T_g",      # plant
    "omega_r_ref", "T_g_ref",                        # reference model
    "x_I_omega", "x_I_T",                            # integrals of the tracking errors
)

_DEFAULT_RULES = tuple(float(v) for v in range(12, 26))


@dataclass(frozen=True)
class DesignSpec:
    """One column of the paper's Table I, plus what the table leaves implicit.

    Attributes
    ----------
    name : str
        ``"omega_r"`` or ``"torque"`` (also the JSON key of the CLI).
    label : str
        Human-readable name.
    model : str
        ``"one_mass"`` (1-DOF) or ``"drive_train_actuator"`` (3-DOF + actuator).
    inputs : tuple of str
        Inputs of the TS model used (``("beta",)`` for the rotor-speed design).
    tau_omega_r, tau_T_g : float
        Reference time constants, s (``tau_T_g`` ``None`` for the 1-DOF design).
    tau_T_g_act : float or None
        Generator-torque actuator time constant of the design model, s (the
        paper: ``tau_T_g_act = tau_T_g``).
    alpha_min, alpha_max, theta, gamma : float
        D-region (1/s, 1/s, rad) and H-infinity bound (per unit).
    rules : tuple of float
        Wind speeds of the TS rules, m/s (the paper does not state them; the
        default is :data:`wtmrc.ts.DEFAULT_RULES`, 12 to 25 m/s).
    margin : float
        Strictness margin of the LMIs.
    """

    name: str
    label: str
    model: str
    inputs: tuple[str, ...]
    tau_omega_r: float
    tau_T_g: float | None
    tau_T_g_act: float | None
    alpha_min: float
    alpha_max: float
    theta: float
    gamma: float
    rules: tuple[float, ...] = _DEFAULT_RULES
    margin: float = 1e-6

    def __post_init__(self):
        if self.model not in ("one_mass", "drive_train_actuator"):
            raise ValueError(f"model must be 'one_mass' or 'drive_train_actuator', got {self.model!r}")
        check_positive("tau_omega_r", self.tau_omega_r)
        if self.tau_T_g is not None:
            check_positive("tau_T_g", self.tau_T_g)
        if self.tau_T_g_act is not None:
            check_positive("tau_T_g_act", self.tau_T_g_act)
        check_positive("gamma", self.gamma)
        DRegion(self.alpha_min, self.alpha_max, self.theta)     # validates
        object.__setattr__(self, "rules", tuple(float(r) for r in self.rules))
        object.__setattr__(self, "inputs", tuple(self.inputs))

    @property
    def region(self) -> DRegion:
        return DRegion(self.alpha_min, self.alpha_max, self.theta)

    def reference(self) -> ReferenceModel:
        return first_order_reference(self.tau_omega_r, self.tau_T_g)

    @property
    def integrator_names(self) -> tuple[str, ...]:
        return ("x_I_omega",) if self.tau_T_g is None else ("x_I_omega", "x_I_T")


#: Rotor-speed design of Table I (column ``K_bar_omega_r``).
ROTOR_SPEED_SPEC = DesignSpec(
    name="omega_r", label="rotor-speed design", model="one_mass", inputs=("beta",),
    tau_omega_r=10.0, tau_T_g=None, tau_T_g_act=None,
    alpha_min=0.1, alpha_max=1.0, theta=1.51, gamma=3.0,
)

#: Torque design of Table I (column ``K_bar_T_g``).
TORQUE_SPEC = DesignSpec(
    name="torque", label="torque design", model="drive_train_actuator", inputs=("beta", "T_g_d"),
    tau_omega_r=4.0, tau_T_g=0.3, tau_T_g_act=0.3,
    alpha_min=0.2, alpha_max=2.0, theta=1.51, gamma=1.5,
)


def table_one(specs=(ROTOR_SPEED_SPEC, TORQUE_SPEC)) -> list[dict]:
    """The paper's Table I generated from the design specs: one dict per row."""
    rows = [
        ("alpha_min", "alpha_min", "1/s"), ("alpha_max", "alpha_max", "1/s"),
        ("theta", "theta", "rad"), ("gamma", "gamma", "p.u."),
        ("tau_T_g", "tau_T_g", "s"), ("tau_omega_r", "tau_omega_r", "s"),
    ]
    out = []
    for label, attr, unit in rows:
        row = {"parameter": label, "unit": unit}
        for spec in specs:
            row[spec.name] = getattr(spec, attr)
        out.append(row)
    return out


# =============================================================================
# One design
# =============================================================================
@dataclass(frozen=True, eq=False)
class Design:
    """A solved and verified design.

    Attributes
    ----------
    spec : DesignSpec
    ts : wtmrc.ts.TSModel
        The TS model (restricted to ``spec.inputs``).
    aug : AugmentedTS
    scaling : Scaling
        Per-unit scaling of the synthesis.
    gains : PDCGains
    verification : Verification
    gamma : float
        The H-infinity bound the gains satisfy (per unit).
    seconds : float
        Wall time of building, solving and verifying.
    """

    spec: DesignSpec
    ts: object
    aug: AugmentedTS
    scaling: Scaling
    gains: PDCGains
    verification: Verification
    gamma: float
    seconds: float

    @property
    def K(self) -> np.ndarray:
        """Gains ``K_bar_j`` (N, m, nb), SI."""
        return self.gains.K

    @property
    def rules(self) -> np.ndarray:
        return self.aug.rules

    @property
    def state_names(self) -> tuple[str, ...]:
        return self.aug.state_names

    def eigenvalues(self) -> list[tuple[int, int, np.ndarray]]:
        """``(i, j, eigenvalues of the controllable part)`` for every active pair."""
        return [(r.i, r.j, r.eigenvalues) for r in self.verification.eigen_rows]

    def closed_loop_eigenvalues(self) -> list[tuple[int, int, np.ndarray]]:
        """``(i, j, all eigenvalues of A_bar_i - B_bar_i K_bar_j)`` (reference poles included)."""
        return [(i, j, np.sort_complex(np.linalg.eigvals(self.aug.closed_loop(self.K, i, j))))
                for (i, j) in self.gains.active_pairs]

    def to_json(self) -> dict:
        """JSON-ready record (see ``wtmrc design --json``)."""
        return _design_json(self.spec.name, self.aug, self.K, self.spec.region, self.eigenvalues(),
                            self.gamma, self.verification.passed, self.gains.status,
                            self.gains.solve_seconds,
                            {"label": self.spec.label, "gamma_paper": self.spec.gamma,
                             "compile_seconds": float(self.gains.compile_seconds)})

    def frozen_hinf_norms(self) -> np.ndarray:
        """H-infinity norm (p.u.) from ``w`` to ``epsilon`` of every frozen pair ``(i, j)``.

        The LMI bound ``gamma`` holds for time-varying memberships and must be
        at least as large as each of these.
        """
        sc = self.scaling.scale(self.aug)
        Ks = self.scaling.gain_to_scaled(self.K)
        return np.array([
            hinf_norm(sc["A"][i] - sc["B"][i] @ Ks[j], sc["E"][i], sc["C"][i], sc["F"][i])
            for (i, j) in self.gains.active_pairs
        ])


def _pairs_json(eigs) -> list[dict]:
    return [{"i": int(i), "j": int(j), "values": _complex_json(ev)} for (i, j, ev) in eigs]


def _complex_json(values) -> list[list[float]]:
    return [[float(z.real), float(z.imag)] for z in np.asarray(values, dtype=complex)]


def _region_json(region: DRegion) -> dict:
    return {"alpha_min": region.alpha_min,
            "alpha_max": region.alpha_max if math.isfinite(region.alpha_max) else None,
            "theta": region.theta}


def _design_json(spec_name, aug, K, region, eigs, gamma, verified, status, seconds, extra=None):
    out = {
        "name": spec_name,
        "rules": aug.rules.tolist(),
        "state_names": list(aug.state_names),
        "input_names": list(aug.input_names),
        "submodels": [{"rule": float(r), "A_bar": aug.A_bar[k].tolist(), "B_bar": aug.B_bar[k].tolist()}
                      for k, r in enumerate(aug.rules)],
        "gains": [{"rule": float(r), "K_bar": K[k].tolist()} for k, r in enumerate(aug.rules)],
        "reference_poles": _complex_json(aug.reference.poles),
        "eigenvalues": _pairs_json(eigs),
        "d_region": _region_json(region),
        "gamma": gamma,
        "verified": bool(verified),
        "solver_status": status,
        "solve_seconds": float(seconds),
    }
    if extra:
        out.update(extra)
    return out


def _build(spec: DesignSpec, turbine=None, aero=None):
    from wtmrc.models import DriveTrainActuatorModel, OneMassModel
    from wtmrc.ts import TSModel
    from wtmrc.turbine import Aerodynamics, nrel5mw

    turbine = nrel5mw() if turbine is None else turbine
    aero = Aerodynamics(turbine) if aero is None else aero
    if spec.model == "one_mass":
        model = OneMassModel(turbine, aero)
    else:
        model = DriveTrainActuatorModel(turbine, aero, tau_T_g_act=spec.tau_T_g_act)
    ts = TSModel.from_model(model, rules=spec.rules)
    if tuple(ts.input_names) != spec.inputs:
        ts = ts.with_inputs(list(spec.inputs))
    aug = augment(ts, spec.reference(), integrator_names=spec.integrator_names)
    scaling = per_unit_scaling(aug, ts, turbine)
    return ts, aug, scaling


def per_unit_scaling(aug: AugmentedTS, ts, turbine) -> Scaling:
    """The per-unit scaling of the designs (see the module docstring)."""
    state = np.abs(np.asarray(ts.x0, dtype=float)).max(axis=0)
    state = np.where(state > 0, state, 1.0)
    unit_of = {"beta": 1.0, "T_g": turbine.T_g_rated, "T_g_d": turbine.T_g_rated}
    inputs = [unit_of[name] for name in aug.input_names]
    out_of = {"omega_r": turbine.omega_r_rated, "T_g": turbine.T_g_rated}
    outputs = [out_of[name] for name in aug.output_names]
    return Scaling.per_unit(aug, state=state, input=inputs, output=outputs)


def design(
    spec: DesignSpec,
    *,
    turbine=None,
    aero=None,
    gamma: float | None = None,
    minimise_gamma: bool = False,
    solver: str = "CLARABEL",
    reference_map=None,
) -> Design:
    """Build the TS model of ``spec``, solve the synthesis LMIs and verify them.

    Parameters
    ----------
    spec : DesignSpec
    turbine, aero : optional
        Turbine parameters and aerodynamics (NREL 5 MW by default).
    gamma : float, optional
        Override ``spec.gamma`` (the book uses this to show what else holds).
    minimise_gamma : bool
        Minimise ``gamma`` instead of imposing it.
    solver, reference_map :
        See :func:`wtmrc.lmi.synthesize`.

    Raises
    ------
    wtmrc.exceptions.SynthesisError
        If the LMIs are infeasible or not certified.
    """
    t0 = time.perf_counter()
    ts, aug, scaling = _build(spec, turbine, aero)
    g = spec.gamma if gamma is None else gamma
    gains = synthesize(aug, spec.region, None if minimise_gamma else g, minimise_gamma=minimise_gamma,
                       margin=spec.margin, scaling=scaling, solver=solver,
                       reference_map=reference_map, active_pairs=ts.memberships.active_pairs())
    ver = verify(aug, gains)
    return Design(spec=spec, ts=ts, aug=aug, scaling=scaling, gains=gains, verification=ver,
                  gamma=gains.gamma, seconds=time.perf_counter() - t0)


def rotor_speed_design(**kwargs) -> Design:
    """The paper's rotor-speed design (Table I, column ``K_bar_omega_r``)."""
    return design(ROTOR_SPEED_SPEC, **kwargs)


def torque_design(**kwargs) -> Design:
    """The paper's torque design (Table I, column ``K_bar_T_g``)."""
    return design(TORQUE_SPEC, **kwargs)


def smallest_gamma(spec: DesignSpec, *, rtol: float = 1e-3, gamma_max: float = 1e3, turbine=None,
                   aero=None, reference_map=None) -> tuple[float, PDCGains]:
    """Smallest ``gamma`` (per unit) for which ``spec``'s LMIs hold and verify (bisection,
    see :func:`wtmrc.lmi.minimal_gamma`)."""
    ts, aug, scaling = _build(spec, turbine, aero)
    return minimal_gamma(aug, spec.region, rtol=rtol, gamma_max=gamma_max, margin=spec.margin,
                         scaling=scaling, active_pairs=ts.memberships.active_pairs(),
                         reference_map=reference_map)


def summary_rows(*designs) -> list[dict]:
    """One row per design (a :class:`Design` or :class:`CombinedDesign`) for the book's tables.

    Keys: ``design``, ``rules``, ``pairs``, ``gamma`` (the bound that holds,
    per unit; ``None`` for ``K_MT``), ``frozen_hinf`` (largest H-infinity norm
    of a frozen pair, per unit), ``re_min``, ``re_max`` (real parts of the
    plant-plus-integrator eigenvalues over all pairs), ``damping_min``,
    ``verified``, ``status``, ``solve_seconds``.
    """
    rows = []
    for d in designs:
        eig = np.concatenate([ev for (_, _, ev) in d.eigenvalues()])
        combined = isinstance(d, CombinedDesign)
        rows.append({
            "design": "combined K_MT" if combined else d.spec.label,
            "rules": int(d.rules.size),
            "pairs": len(d.eigenvalues()),
            "gamma": None if combined else d.gamma,
            "frozen_hinf": None if combined else float(d.frozen_hinf_norms().max()),
            "re_min": float(eig.real.min()),
            "re_max": float(eig.real.max()),
            "damping_min": float((-eig.real / np.abs(eig)).min()),
            "verified": bool(d.verified if combined else d.verification.passed),
            "status": d.analysis.status if combined else d.gains.status,
            "solve_seconds": float(d.analysis.solve_seconds if combined else d.gains.solve_seconds),
        })
    return rows


def gamma_study(specs=None, reference_maps=(None, "steady_state", "output"), *, rtol: float = 5e-3,
                gamma_max: float = 10.0) -> list[dict]:
    """Does the paper's ``gamma`` hold, and what is the smallest that does?

    For each spec and each synthesis formulation (``reference_map``, see
    :func:`wtmrc.lmi.synthesize`) the smallest verified ``gamma`` is found by
    bisection. Rows: ``design``, ``formulation``, ``gamma_paper``,
    ``paper_holds`` (the paper's value is at least the smallest that holds),
    ``gamma_min``.
    """
    specs = (ROTOR_SPEED_SPEC, TORQUE_SPEC) if specs is None else specs
    names = {None: "block-diagonal X", "steady_state": "x - Pi x_r, Pi steady state",
             "output": "x - Pi x_r, C Pi = C_r"}
    rows = []
    for spec in specs:
        for rm in reference_maps:
            g, _ = smallest_gamma(spec, rtol=rtol, gamma_max=gamma_max, reference_map=rm)
            rows.append({"design": spec.label, "formulation": names.get(rm, str(rm)),
                         "gamma_paper": spec.gamma, "paper_holds": bool(spec.gamma >= g),
                         "gamma_min": g})
    return rows


# =============================================================================
# Combination
# =============================================================================
@dataclass(frozen=True, eq=False)
class CombinedDesign:
    """The combined controller ``K_MT`` of eq. ``Full_MRC_K`` and its checks.

    Attributes
    ----------
    rotor, torque : Design
    aug : AugmentedTS
        The 3-DOF + actuator plant augmented with the combined reference
        ``diag(rotor.spec.tau_omega_r, torque.spec.tau_T_g)``, state order
        :data:`COMBINED_STATE_NAMES`.
    K : (N, 2, 8) ndarray
        ``K_MT,j`` in SI.
    region : DRegion
        The region the combined closed loop is checked against: the smaller
        ``alpha_min``, the larger ``alpha_max``, the cone of both designs.
    analysis : AnalysisResult
        One ``X_c`` for the blended closed loop: decay ``region.alpha_min``
        and the cone, Tanaka and Wang's relaxation (``G_ii`` and
        ``(G_ij + G_ji)/2``); see :meth:`analysis_per_pair` for the stricter
        one-LMI-per-pair version.
    eigen_check : Verification
        Eigenvalues of the controllable part of every active pair against
        ``region``, with the analysis LMI rows when feasible.
    """

    rotor: Design
    torque: Design
    aug: AugmentedTS
    K: np.ndarray
    region: DRegion
    analysis: AnalysisResult
    eigen_check: Verification
    scaling: Scaling

    @property
    def rules(self) -> np.ndarray:
        return self.aug.rules

    @property
    def state_names(self) -> tuple[str, ...]:
        return self.aug.state_names

    @property
    def active_pairs(self):
        return tuple((r.i, r.j) for r in self.eigen_check.eigen_rows)

    @property
    def verified(self) -> bool:
        """Analysis LMI feasible and every pair's eigenvalues inside ``region``."""
        return bool(self.analysis.feasible and self.eigen_check.passed)

    def eigenvalues(self) -> list[tuple[int, int, np.ndarray]]:
        return [(r.i, r.j, r.eigenvalues) for r in self.eigen_check.eigen_rows]

    def to_json(self) -> dict:
        """JSON-ready record (see ``wtmrc design --json``); ``gamma`` is ``None``:
        ``K_MT`` is not the solution of an H-infinity problem."""
        return _design_json(
            "combined", self.aug, self.K, self.region, self.eigenvalues(), None, self.verified,
            self.analysis.status, self.analysis.solve_seconds,
            {"label": "combined controller K_MT",
             "analysis_lmi": {"feasible": bool(self.analysis.feasible),
                              "families": list(self.analysis.families),
                              "relaxation": self.analysis.relaxation,
                              "decay_rate": self.region.alpha_min, "theta": self.region.theta}})

    def analysis_per_pair(self, region: DRegion | None = None) -> AnalysisResult:
        """The analysis LMI with one LMI per active pair ``(i, j)`` (more conservative)."""
        return analyse(self.aug, self.K, self.region if region is None else region,
                       families=("alpha_min", "cone"), relaxation="pairs",
                       active_pairs=self.active_pairs, scaling=self.scaling)

    def largest_certified_decay(self, relaxation: str = "pairs", *, rtol: float = 1e-3,
                                with_cone: bool = False) -> float:
        """Largest ``alpha`` for which the analysis LMI (decay ``alpha``) is feasible, by bisection."""
        lo, hi = 0.0, 2.0 * self.region.alpha_max
        def ok(alpha):
            reg = DRegion(alpha, math.inf, self.region.theta)
            fam = ("alpha_min", "cone") if with_cone else ("alpha_min",)
            return analyse(self.aug, self.K, reg, families=fam, relaxation=relaxation,
                           active_pairs=self.active_pairs, scaling=self.scaling).feasible
        if not ok(lo):
            return math.nan
        while hi - lo > rtol * max(hi, 1e-9):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if ok(mid) else (lo, mid)
        return lo


def combine(rotor: Design, torque: Design, *, turbine=None, aero=None) -> CombinedDesign:
    """``K_MT`` of eq. ``Full_MRC_K`` from the two designs, and its checks.

    Row 1 (pitch) is ``[k_x,omega, 0 0 0, k_xr,omega, 0, k_I,omega, 0]`` from the
    rotor-speed design; row 2 (``T_g_d``) is the torque design's second row
    with zeros on ``omega_r_ref`` and ``x_I_omega`` (entries of
    ``K_bar = [K_x, K_xr, -K_I]`` taken as they are, so the paper's sign
    convention carries over).
    """
    if rotor.aug.n_states != 3 or rotor.aug.n_inputs != 1:
        raise ValueError("rotor must be a 1-DOF, pitch-only design (3 augmented states, 1 input)")
    if torque.aug.n_states != 8 or torque.aug.n_inputs != 2:
        raise ValueError("torque must be a 3-DOF + actuator design (8 augmented states, 2 inputs)")
    if not np.array_equal(rotor.rules, torque.rules):
        raise ValueError(f"the designs must share their rules, got {rotor.rules} and {torque.rules}")
    Kw, Kt = rotor.K, torque.K
    N = Kw.shape[0]
    K = np.zeros((N, 2, 8))
    K[:, 0, 0] = Kw[:, 0, 0]            # k_x,omega on omega_r
    K[:, 0, 4] = Kw[:, 0, 1]            # k_xr,omega on omega_r_ref
    K[:, 0, 6] = Kw[:, 0, 2]            # -k_I,omega on x_I_omega
    K[:, 1, :4] = Kt[:, 1, :4]          # K_x,T_g
    K[:, 1, 5] = Kt[:, 1, 5]            # k_xr,T_g on T_g_ref
    K[:, 1, 7] = Kt[:, 1, 7]            # -k_I,T_g on x_I_T

    reference = first_order_reference(rotor.spec.tau_omega_r, torque.spec.tau_T_g)
    aug = augment(torque.ts, reference, integrator_names=("x_I_omega", "x_I_T"))
    if aug.state_names != COMBINED_STATE_NAMES:
        raise ValueError(f"unexpected state order {aug.state_names}")
    scaling = Scaling.per_unit(aug, state=torque.scaling.state[:4], input=torque.scaling.input,
                               output=torque.scaling.error)
    rs, ts_ = rotor.spec, torque.spec
    region = DRegion(min(rs.alpha_min, ts_.alpha_min), max(rs.alpha_max, ts_.alpha_max),
                     max(rs.theta, ts_.theta))
    pairs = torque.ts.memberships.active_pairs()
    res = analyse(aug, K, region, families=("alpha_min", "cone"), relaxation="symmetric",
                  active_pairs=pairs, scaling=scaling)
    if res.feasible:
        eigen_check = res.verification
    else:
        from wtmrc.lmi import _FixedGains

        holder = _FixedGains(K=K, X_c=np.eye(aug.controllable_index.size), X=np.eye(8),
                             scaling=scaling, region=region, gamma=None, families=(),
                             active_pairs=pairs)
        eigen_check = verify(aug, holder, region, families=())
    return CombinedDesign(rotor=rotor, torque=torque, aug=aug, K=K, region=region,
                          analysis=res, eigen_check=eigen_check, scaling=scaling)


def tracking_eigenvalue_spread(combined: CombinedDesign) -> list[dict]:
    """How much each closed-loop eigenvalue of ``K_MT`` varies over the active pairs.

    The paper remarks that "the eigenvalues of the tracking channels do not
    vary over the TS submodel combinations". For every active pair the 8
    eigenvalues of the whole closed loop are matched to those of the first
    pair (minimum total distance) and, per eigenvalue, the spread
    ``max |lambda - mean|`` over the pairs is reported, together with the
    states that dominate its eigenvector in per-unit coordinates (entries at
    least 0.3 of the largest) and whether it is a reference-model pole.

    Returns
    -------
    list of dict
        Keys ``eigenvalue`` (mean over the pairs), ``spread``, ``min_real``,
        ``max_real``, ``dominant_states``, ``reference`` (bool), sorted by
        real part.
    """
    from scipy.optimize import linear_sum_assignment

    aug, K = combined.aug, combined.K
    tx = combined.scaling.state
    pairs = combined.active_pairs
    A0 = aug.closed_loop(K, *pairs[0])
    ref_ev, ref_vec = np.linalg.eig(A0 * tx[None, :] / tx[:, None])   # per-unit coordinates
    order = np.lexsort((ref_ev.imag, ref_ev.real))
    ref_ev, ref_vec = ref_ev[order], ref_vec[:, order]
    tracks = [ref_ev]
    for (i, j) in pairs[1:]:
        ev = np.linalg.eigvals(aug.closed_loop(K, i, j))
        _, col = linear_sum_assignment(np.abs(ref_ev[:, None] - ev[None, :]))
        tracks.append(ev[col])
    tracks = np.array(tracks)                      # (pairs, 8)
    ref_poles = aug.reference.poles
    rows = []
    for k in range(tracks.shape[1]):
        vals = tracks[:, k]
        mean = vals.mean()
        v = np.abs(ref_vec[:, k])
        v = v / v.max()
        dominant = tuple(aug.state_names[s] for s in np.argsort(-v) if v[s] >= 0.3)
        rows.append({
            "eigenvalue": complex(mean),
            "spread": float(np.max(np.abs(vals - mean))),
            "min_real": float(vals.real.min()),
            "max_real": float(vals.real.max()),
            "dominant_states": dominant,
            "reference": bool(np.min(np.abs(ref_poles - mean)) < 1e-9 and np.max(np.abs(vals - mean)) < 1e-9),
        })
    return rows


# =============================================================================
# The shipped controller
# =============================================================================
@dataclass(frozen=True, eq=False)
class MRCController:
    """The combined MRC PDC controller for simulation.

    Control law ``u = [beta, T_g_d] = -sum_j h_j(z) K_j x_bar`` with
    ``x_bar`` in the order :data:`COMBINED_STATE_NAMES` (SI), ``z`` the
    (filtered) wind speed and ``h_j`` triangular memberships on ``rules``.

    Attributes
    ----------
    rules : (N,) ndarray
        Wind speeds of the rules, m/s.
    K : (N, 2, 8) ndarray
        ``K_MT,j`` in SI.
    reference : ReferenceModel
        ``diag(tau_omega_r, tau_T_g)`` first-order reference (A_r, E_r, C_r 2x2).
    state_names : tuple of str
    verified : bool
        Both designs passed :func:`wtmrc.lmi.verify`, the analysis LMI of
        ``K_MT`` is feasible and every pair's eigenvalues lie in the region.
    gammas : dict
        The H-infinity bounds (per unit) the two designs were solved with.
    notes : str
        What was used and why (see the book's design chapter).
    """

    rules: np.ndarray
    K: np.ndarray
    reference: ReferenceModel
    state_names: tuple[str, ...] = COMBINED_STATE_NAMES
    verified: bool = False
    gammas: dict = field(default_factory=dict)
    notes: str = ""
    input_names: tuple[str, ...] = ("beta", "T_g_d")

    def __post_init__(self):
        rules = np.array(self.rules, dtype=float)
        K = np.array(self.K, dtype=float)
        if K.shape != (rules.size, 2, 8):
            raise ValueError(f"K must have shape ({rules.size}, 2, 8), got {K.shape}")
        if not isinstance(self.reference, ReferenceModel) or self.reference.n_states != 2:
            raise ValueError("reference must be a ReferenceModel with 2 states")
        rules.flags.writeable = False
        K.flags.writeable = False
        object.__setattr__(self, "rules", rules)
        object.__setattr__(self, "K", K)

    def gain(self, weights) -> np.ndarray:
        """``sum_j h_j K_j`` (2, 8) for membership weights ``h`` (N,)."""
        from wtmrc._validation import as_vector

        h = as_vector("weights", weights, length=self.rules.size)
        return np.tensordot(h, self.K, axes=1)

    @property
    def time_constants(self) -> tuple[float, float]:
        """``(tau_omega_r, tau_T_g)`` of the reference model, s."""
        return tuple(float(-1.0 / d) for d in np.diag(self.reference.A_r))

    def with_reference_time_constants(self, tau_omega_r=None, tau_T_g=None) -> "MRCController":
        """A copy with another reference model and the *same* gains.

        The paper's fault-ride-through scenario sets ``tau_T_g = 25 ms`` without
        re-synthesising. The copy's ``verified`` stays that of the design:
        the reference poles are not part of the controllable part, so the
        closed-loop stability certificate does not depend on them (the
        H-infinity bound does).
        """
        t_w, t_t = self.time_constants
        t_w = t_w if tau_omega_r is None else check_positive("tau_omega_r", tau_omega_r)
        t_t = t_t if tau_T_g is None else check_positive("tau_T_g", tau_T_g)
        return replace(self, reference=first_order_reference(t_w, t_t))


def paper_controller(*, turbine=None, aero=None, solver: str = "CLARABEL", specs=None) -> MRCController:
    """Design, combine and verify the paper's controller (about 1 to 2 s).

    Both Table I designs are solved with the paper's parameters (``gamma = 3``
    and ``gamma = 1.5`` hold in the per-unit formulation of this package, see
    the design chapter); the combined ``K_MT`` is checked with the analysis
    LMI and the closed-loop eigenvalues. Nothing is cached between calls.
    ``specs = (rotor_speed_spec, torque_spec)`` replaces Table I (another
    turbine: :meth:`wtmrc.turbines.Turbine.design_specs`).
    """
    rotor_spec, torque_spec = (ROTOR_SPEED_SPEC, TORQUE_SPEC) if specs is None else specs
    rotor = design(rotor_spec, turbine=turbine, aero=aero, solver=solver)
    torque = design(torque_spec, turbine=turbine, aero=aero, solver=solver)
    comb = combine(rotor, torque)
    verified = bool(rotor.verification.passed and torque.verification.passed and comb.verified)
    notes = (
        f"K_MT of eq. Full_MRC_K from the Table I designs with the paper's gamma "
        f"(rotor speed {rotor.gamma:g}, torque {torque.gamma:g}, per unit); D-region LMIs on "
        f"plant + integrator, H-infinity LMI on the whole augmented model, block-diagonal X; "
        f"reference model diag(tau_omega_r = {rotor.spec.tau_omega_r:g} s, "
        f"tau_T_g = {torque.spec.tau_T_g:g} s)."
    )
    return MRCController(
        rules=comb.rules, K=comb.K, reference=comb.aug.reference, state_names=comb.state_names,
        verified=verified, gammas={"omega_r": rotor.gamma, "torque": torque.gamma}, notes=notes,
    )
