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
the gains fixed (:func:`wtmrc.design.analyse`).

Units of the synthesis
----------------------
The LMIs are solved in per-unit coordinates (:class:`wtmrc.design.Scaling`):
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
from dataclasses import dataclass, replace

import numpy as np

from wtmrc.design.controller import COMBINED_STATE_NAMES, paper_form
from wtmrc.design.limits import TIME_LIMIT, SolveBudget
from wtmrc.design.mrc import (
    AugmentedTS,
    augment,
    error_system,
    first_order_reference,
    tracking_solution,
)
from wtmrc.design.region import DRegion
from wtmrc.design.scaling import Scaling
from wtmrc.design.specs import DesignSpec, design_specs
from wtmrc.design.synthesis import PDCGains, SynthesisOptions, minimal_gamma, synthesize
from wtmrc.design.verification import (
    AnalysisResult,
    Verification,
    FixedGains,
    analyse,
    hinf_norm,
    verify,
)
from wtmrc.exceptions import SynthesisError
from wtmrc.plant.models import DriveTrainActuatorModel, OneMassModel
from wtmrc.plant.operating_strategy import operating_strategy, strategy_operating_points
from wtmrc.plant.ts import TSModel
from wtmrc.plant.turbine import Aerodynamics, nrel5mw

__all__ = [
    "design_problem",
    "CombinedDesign",
    "Design",
    "combine",
    "combined_feedback",
    "design",
    "rigid_body_decoupled",
    "torque_row_design",
    "per_unit_scaling",
    "rotor_speed_design",
    "smallest_gamma",
    "summary_rows",
    "torque_design",
    "tracking_eigenvalue_spread",
]


# =============================================================================
# One design
# =============================================================================
class _OnAugmentedTS:
    """The rule positions and state names of a design, those of its augmented TS model ``aug``."""

    @property
    def rules(self) -> np.ndarray:
        """Premise values of the rules, as the augmented TS model holds them."""
        return self.aug.rules

    @property
    def state_names(self) -> tuple[str, ...]:
        """Names of the augmented state."""
        return self.aug.state_names


@dataclass(frozen=True, eq=False)
class Design(_OnAugmentedTS):
    """A solved and verified design.

    Attributes
    ----------
    spec : DesignSpec
    ts : wtmrc.plant.TSModel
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
                             "compile_seconds": float(self.gains.compile_seconds),
                             "formulation": self.gains.formulation})

    def frozen_hinf_norms(self) -> np.ndarray:
        """H-infinity norm (p.u.) from ``w`` to ``epsilon`` of every frozen pair ``(i, j)``.

        The LMI bound ``gamma`` holds for time-varying memberships and must be
        at least as large as each of these.
        """
        Ks = self.scaling.gain_to_scaled(self.K)
        if self.gains.formulation == "tracking-error":
            # the tracking-error system of the one-degree-of-freedom law (wtmrc.design.error_system)

            saug = self.scaling.scaled_model(self.aug)
            sc = error_system(saug, tracking_solution(saug))
            Ks = Ks[:, :, self.aug.controllable_index]
        else:
            sc = self.scaling.scale(self.aug)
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


def design_problem(spec: DesignSpec, turbine=None, aero=None):
    """``(ts, aug, scaling)`` of a design specification: its TS model, augmented system and per-unit scaling."""
    turbine = nrel5mw() if turbine is None else turbine
    aero = Aerodynamics(turbine) if aero is None else aero
    if spec.model == "one_mass":
        model = OneMassModel(turbine, aero)
    else:
        model = DriveTrainActuatorModel(turbine, aero, tau_T_g_act=spec.tau_T_g_act)
    if spec.operating_region == "partial-load":
        points = strategy_operating_points(aero, spec.rules, operating_strategy(aero))
        ts = TSModel.from_operating_points(model, points)
    else:
        ts = TSModel.from_model(model, rules=spec.rules)
    if tuple(ts.input_names) != spec.inputs:
        ts = ts.with_inputs(list(spec.inputs))
    if spec.outputs is not None and tuple(ts.output_names) != spec.outputs:
        ts = ts.with_outputs(spec.outputs)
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
    region: DRegion | None = None,
    options: SynthesisOptions | None = None,
    **settings,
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
    region : DRegion, optional
        Override ``spec.region``.
    options : SynthesisOptions, optional
        Passed to :func:`wtmrc.design.synthesize` (default: the tracking-error
        formulation); its ``margin`` is replaced by ``spec.margin``.
    **settings
        Fields of :class:`~wtmrc.design.SynthesisOptions` as keywords (``solver``,
        ``formulation``, ``input_ball``, ``budget``, ...), replacing those of ``options``.
        The budget's progress lines name the design (``spec.label``).

    Raises
    ------
    wtmrc.exceptions.SynthesisError
        If the LMIs are infeasible or not certified, or a solve stopped at a limit
        (:mod:`wtmrc.design.limits`); the message starts with ``spec.label``.
    """
    t0 = time.perf_counter()
    opts = SynthesisOptions.of(options, settings)
    budget = (opts.budget if opts.budget is not None else SolveBudget()).labelled(spec.label)
    opts = replace(opts, margin=spec.margin, budget=budget)
    ts, aug, scaling = design_problem(spec, turbine, aero)
    g = spec.gamma if gamma is None else gamma
    try:
        gains = synthesize(aug, spec.region if region is None else region, None if minimise_gamma else g,
                           minimise_gamma=minimise_gamma, scaling=scaling,
                           active_pairs=ts.memberships.active_pairs(), options=opts)
    except SynthesisError as exc:
        raise SynthesisError(f"{spec.label}: {exc}", status=exc.status, culprit=exc.culprit) from exc
    ver = verify(aug, gains)
    return Design(spec=spec, ts=ts, aug=aug, scaling=scaling, gains=gains, verification=ver,
                  gamma=gains.gamma, seconds=time.perf_counter() - t0)


#: Radius (per unit) of the ball of deviations that the least input bound of the torque-row
#: design covers (:func:`torque_row_design`, Tanaka and Wang's constraint on the control input).
INPUT_BALL = 0.1


def torque_row_design(rotor: Design, spec: DesignSpec | None = None, **kwargs) -> Design:
    """The torque design of the tracking-error controller: its torque row, for the loop it will run in.

    The paper solves the torque design with a free pitch row and then replaces
    that row by the rotor-speed design's. Here the pitch row is fixed to the
    rotor-speed design's in the synthesis (``M_j[0] = K_omega,j X``, linear), so
    the torque row is chosen for the combined loop; and among the feasible
    torque rows the synthesis takes the least input bound
    (``input_ball = INPUT_BALL``, ``input_weights = (0, 1)``: the torque row
    only). A fixed ``gamma`` alone would leave the row wherever the solver's
    interior point lands (the first reproduction's torque loop).

    Parameters
    ----------
    rotor : Design
        The rotor-speed design (tracking-error formulation).
    spec : DesignSpec, optional
        Default: the torque spec of :func:`design_specs` ("tracking-error").
    **kwargs
        Passed to :func:`design` (``turbine``, ``aero``, ``solver``).
    """
    spec = design_specs("tracking-error")[1] if spec is None else spec
    if rotor.gains.formulation != "tracking-error":
        raise ValueError(f"rotor must be a tracking-error design, got {rotor.gains.formulation!r}")
    N = rotor.K.shape[0]
    pitch_row = np.zeros((N, 6))
    pitch_row[:, 0] = rotor.K[:, 0, 0]          # e_omega_r
    pitch_row[:, 4] = rotor.K[:, 0, 2]          # x_I_omega
    return design(spec, formulation="tracking-error", fixed_feedback={0: pitch_row},
                  input_ball=INPUT_BALL, input_weights=(0.0, 1.0), **kwargs)


def rotor_speed_design(*, formulation: str = "tracking-error", **kwargs) -> Design:
    """The paper's rotor-speed design (Table I, column ``K_bar_omega_r``) in ``formulation``."""
    return design(design_specs(formulation)[0], formulation=formulation, **kwargs)


def torque_design(*, formulation: str = "tracking-error", **kwargs) -> Design:
    """The paper's torque design (Table I, column ``K_bar_T_g``) in ``formulation``, on its own.

    With the tracking-error formulation ``gamma`` is
    :data:`TRACKING_ERROR_TORQUE_GAMMA` (:func:`design_specs`). The controller
    itself uses :func:`torque_row_design`, the same spec solved for the combined loop.
    """
    return design(design_specs(formulation)[1], formulation=formulation, **kwargs)


def smallest_gamma(spec: DesignSpec, *, rtol: float = 1e-3, gamma_max: float = 1e3, turbine=None,
                   aero=None, reference_map=None, formulation: str = "tracking-error",
                   budget: SolveBudget | None = None) -> tuple[float, PDCGains]:
    """Smallest ``gamma`` (per unit) for which ``spec``'s LMIs hold and verify (bisection,
    see :func:`wtmrc.design.minimal_gamma`; ``budget`` bounds its solves)."""
    ts, aug, scaling = design_problem(spec, turbine, aero)
    budget = (budget if budget is not None else SolveBudget()).labelled(f"{spec.label}, smallest gamma")
    return minimal_gamma(aug, spec.region, rtol=rtol, gamma_max=gamma_max, margin=spec.margin,
                         scaling=scaling, active_pairs=ts.memberships.active_pairs(),
                         reference_map=reference_map, formulation=formulation, budget=budget)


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


# =============================================================================
# Combination
# =============================================================================
@dataclass(frozen=True, eq=False)
class CombinedDesign(_OnAugmentedTS):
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
    formulation : str
        The two designs' formulation.
    K_w : (N, 2, 2) ndarray
        Model-matching feedforward of the reference signal (tracking-error
        formulation; zeros otherwise), SI: ``u += sum_j h_j K_w,j w``.
    K_c : (N, 2, 6) ndarray
        The feedback part on ``[x, x_I]`` (:func:`combined_feedback`), SI.
    regulator : wtmrc.design.RegulatorSolution or None
        Regulator equations of the combined plant and reference (tracking-error).
    """

    rotor: Design
    torque: Design
    aug: AugmentedTS
    K: np.ndarray
    region: DRegion
    analysis: AnalysisResult
    eigen_check: Verification
    scaling: Scaling
    formulation: str = "block-diagonal"
    K_w: np.ndarray | None = None
    K_c: np.ndarray | None = None
    regulator: object = None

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
             "formulation": self.formulation,
             "feedforward": [{"rule": float(r), "K_w": np.asarray(self.K_w)[k].tolist()}
                             for k, r in enumerate(self.aug.rules)],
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
            res = analyse(self.aug, self.K, reg, families=fam, relaxation=relaxation,
                          active_pairs=self.active_pairs, scaling=self.scaling)
            if res.status == TIME_LIMIT:
                raise SynthesisError(f"the decay bisection was cut short at alpha = {alpha:g}: solver status "
                                     f"{res.status!r}", status=res.status)
            return res.feasible
        if not ok(lo):
            return math.nan
        while hi - lo > rtol * max(hi, 1e-9):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if ok(mid) else (lo, mid)
        return lo


def combined_feedback(rotor: Design, torque: Design) -> np.ndarray:
    """The feedback part of ``K_MT`` on ``xi = [x, x_I]`` (paper eq. ``Full_MRC_K``), SI.

    Row 1 (pitch): the rotor-speed design's gains on ``omega_r`` and
    ``x_I_omega``, zeros elsewhere; row 2 (``T_g_d``): the torque design's
    second row on ``[omega_r, omega_g, delta_theta, T_g]`` and ``x_I_T``, zero
    on ``x_I_omega``. Shape ``(N, 2, 6)``. Entries of ``K_bar = [K_x, K_xr, -K_I]``
    are taken as they are, so the paper's sign convention carries over.
    """
    Kw, Kt = rotor.K, torque.K
    N = Kw.shape[0]
    K_c = np.zeros((N, 2, 6))
    K_c[:, 0, 0] = Kw[:, 0, 0]          # k_x,omega on omega_r
    K_c[:, 0, 4] = Kw[:, 0, 2]          # -k_I,omega on x_I_omega
    K_c[:, 1, :4] = Kt[:, 1, :4]        # K_x,T_g
    K_c[:, 1, 5] = Kt[:, 1, 7]          # -k_I,T_g on x_I_T
    return K_c


def rigid_body_decoupled(K_c, params) -> np.ndarray:
    """``K_c`` with the torque row's response to a rigid-body speed error removed.

    A rigid-body speed change moves ``omega_r`` by ``d`` and ``omega_g`` by
    ``n_G d``; the torque row's response to it, ``s = k_omega_r + n_G k_omega_g``
    (N m per rad/s of rotor speed), is taken out in equal per-unit shares of the
    two speed gains, which leaves the twist-rate part
    ``k (n_G omega_r - omega_g)`` (the drive-train damper) as it is. Then the
    generator torque does not move for a slow rotor-speed error: rotor speed
    is the pitch channel's job, as the paper's decoupling of the channels in
    eq. ``Full_MRC_K`` intends.
    """
    K_c = np.array(K_c, dtype=float)
    w_r, w_g = params.omega_r_rated, params.omega_g_rated
    s = K_c[..., 1, 0] * w_r + K_c[..., 1, 1] * w_g      # torque per p.u. of rigid-body speed
    K_c[..., 1, 0] -= 0.5 * s / w_r
    K_c[..., 1, 1] -= 0.5 * s / w_g
    return K_c


def combine(rotor: Design, torque: Design, *, turbine=None, aero=None,
            decouple: bool | None = None, budget: SolveBudget | None = None) -> CombinedDesign:
    """``K_MT`` of eq. ``Full_MRC_K`` from the two designs, and its checks.

    The feedback on ``[x, x_I]`` is :func:`combined_feedback` (the paper's
    row-and-zero pattern). The reference gains depend on the formulation of
    the two designs:

    * block-diagonal (and any design without a regulator solution): the
      paper's eq. literally, ``k_xr,omega`` on ``omega_r_ref`` in row 1 and
      ``k_xr,T_g`` on ``T_g_ref`` in row 2, zeros on the other channel's
      reference;
    * tracking-error: the feedback acts on ``e = x - Pi x_r`` with ``Pi`` and
      ``Gamma`` from the regulator equations of the *combined* plant and
      reference model (:func:`wtmrc.design.tracking_solution`), so ``K_xr`` and the
      model-matching feedforward ``K_w`` follow from :func:`wtmrc.design.tracking_gains`.
      (Taking the torque design's ``K_xr`` entries as they are would leave the
      feedback acting on a rotor-speed error measured against the torque
      design's own 4 s reference, not the combined 10 s one.)

    ``decouple`` (default: on for the tracking-error formulation) removes the
    torque row's response to a rigid-body speed error
    (:func:`rigid_body_decoupled`). The combined controller is certified
    afterwards in every case (analysis LMI and eigenvalues), as the paper asks.
    ``budget`` bounds the analysis LMI's solve (:func:`wtmrc.design.analyse`).

    Raises
    ------
    ValueError
        For designs that do not fit together.
    wtmrc.exceptions.SynthesisError
        If the analysis LMI's solve was stopped by a time limit (status
        :data:`wtmrc.design.TIME_LIMIT`): it has then certified nothing either way.
    """
    if rotor.aug.n_states != 3 or rotor.aug.n_inputs != 1:
        raise ValueError("rotor must be a 1-DOF, pitch-only design (3 augmented states, 1 input)")
    if torque.aug.n_states != 8 or torque.aug.n_inputs != 2:
        raise ValueError("torque must be a 3-DOF + actuator design (8 augmented states, 2 inputs)")
    if not np.array_equal(rotor.rules, torque.rules):
        raise ValueError(f"the designs must share their rules, got {rotor.rules} and {torque.rules}")
    forms = {rotor.gains.formulation, torque.gains.formulation}
    if len(forms) != 1:
        raise ValueError(f"both designs must use the same formulation, got {sorted(forms)}")
    formulation = forms.pop()
    reference = first_order_reference(rotor.spec.tau_omega_r, torque.spec.tau_T_g)
    aug = augment(torque.ts, reference, integrator_names=("x_I_omega", "x_I_T"))
    if aug.state_names != COMBINED_STATE_NAMES:
        raise ValueError(f"unexpected state order {aug.state_names}")
    K_c = combined_feedback(rotor, torque)
    if decouple is None:
        decouple = formulation == "tracking-error"
    if decouple:
        K_c = rigid_body_decoupled(K_c, torque.ts.model.params)
    K, K_w, regulator = paper_form(aug, K_c, formulation, rotor.K, torque.K)
    scaling = Scaling.per_unit(aug, state=torque.scaling.state[:4], input=torque.scaling.input,
                               output=torque.scaling.error)
    rs, ts_ = rotor.spec, torque.spec
    region = DRegion(min(rs.alpha_min, ts_.alpha_min), max(rs.alpha_max, ts_.alpha_max),
                     max(rs.theta, ts_.theta))
    pairs = torque.ts.memberships.active_pairs()
    budget = (budget if budget is not None else SolveBudget()).labelled("combined controller K_MT")
    res = analyse(aug, K, region, families=("alpha_min", "cone"), relaxation="symmetric",
                  active_pairs=pairs, scaling=scaling, budget=budget)
    if res.status == TIME_LIMIT:
        raise SynthesisError(f"combined controller K_MT: the analysis LMI was stopped: solver status {res.status!r}",
                             status=res.status)
    if res.feasible:
        eigen_check = res.verification
    else:

        holder = FixedGains(K=K, X_c=np.eye(aug.controllable_index.size), X=np.eye(8),
                             scaling=scaling, region=region, gamma=None, families=(),
                             active_pairs=pairs)
        eigen_check = verify(aug, holder, region, families=())
    return CombinedDesign(rotor=rotor, torque=torque, aug=aug, K=K, region=region,
                          analysis=res, eigen_check=eigen_check, scaling=scaling,
                          formulation=formulation, K_w=K_w, K_c=K_c, regulator=regulator)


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
