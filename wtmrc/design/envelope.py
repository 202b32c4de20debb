"""The synthesis over the whole operating region: which input moves the rotor where, and two families.

Below rated wind the pitch rests at fine, where the power coefficient peaks over pitch: there
``dc_Q/dbeta`` is about zero, and the pitch's effect on the rotor's acceleration is one to three
orders smaller than above rated and of the **opposite sign** in region 2
(:func:`input_authority` along :func:`wtmrc.plant.region_ts.region_ts`). The paper's
rotor-speed design, solved with its own specification over the rules below rated instead, is
infeasible (:func:`pitch_loop_status`). The synthesis over the region is therefore split where
the operating strategy splits the inputs:

* the **partial-load family** (:func:`partial_load_design`): the rules of the whole-region TS
  model from cut-in to rated wind (regions 1.5, 2, 2.5), the 3-DOF drive train with the torque
  actuator, input ``T_g_d`` only (the pitch held at fine: the input constraint), output
  ``omega_r``, the reference model ``tau_omega_r`` of the torque design, its D-region and
  ``gamma``, and the least input bound (Tanaka and Wang's input constraint) as in the torque row
  of the full-load design;
* the **full-load family**: the paper's design (:func:`wtmrc.design.formulation_designs`, the
  rotor-speed and the torque designs and their ``K_MT``) over its rules from 12 to 25 m/s.

Each family is certified by its own Lyapunov matrix over its own rules
(:func:`wtmrc.design.verify`). No certificate covers the passage between them at rated wind:
their tracking errors live in different state spaces (one integrator below rated, two above).
That is the weakest statement that holds, and :func:`family_rows` says it for each family.
:func:`wtmrc.design.envelope_controller` puts both families into one law (``mrc-envelope``).

Where the operator asks for less power than the wind allows below rated, the law takes the gains
of the first full-load rule (pitch on the rotor speed, torque on the power; the premise shift of
:mod:`wtmrc.control.laws`). :func:`derated_check` certifies those gains at the operating points
of such setpoints (:func:`wtmrc.plant.derated_operating_points`): one Lyapunov matrix for all of
them, the analysis LMI with the gains fixed; the passage into and out of that mode is not covered.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace

import numpy as np

from wtmrc._validation import check_int_in_range
from wtmrc.design.assembly import formulation_designs
from wtmrc.design.designs import INPUT_BALL, CombinedDesign, Design, design
from wtmrc.design.mrc import augment
from wtmrc.design.region import DRegion
from wtmrc.design.specs import DesignSpec, design_specs
from wtmrc.design.verification import AnalysisResult, analyse
from wtmrc.exceptions import SynthesisError
from wtmrc.plant.operating_strategy import (OperatingStrategy, derated_operating_points, operating_strategy,
                                            region_boundaries)
from wtmrc.plant.region_ts import MIN_REGION_RULES, region_rules
from wtmrc.plant.ts import TSModel
from wtmrc.plant.turbine import Aerodynamics, nrel5mw

__all__ = [
    "DERATED_FRACTIONS",
    "DeratedCheck",
    "ENVELOPE_RULES",
    "EnvelopeDesigns",
    "derated_check",
    "derated_rows",
    "envelope_designs",
    "family_rows",
    "input_authority",
    "partial_load_rules",
    "partial_load_spec",
    "partial_load_design",
    "pitch_loop_spec",
    "pitch_loop_status",
]

#: Rules of the whole-region TS model the partial-load family takes its rules from (the TS
#: chapter's choice for the whole region: 24 rules, 11 of them from cut-in to rated wind).
ENVELOPE_RULES = 24
#: Shares of the available power at which :func:`derated_check` linearises the derated operating points:
#: from the book's lower setpoint (0.6) down to half and up to 0.9 (near 1 the pitch rests at fine again).
DERATED_FRACTIONS = (0.5, 0.6, 0.7, 0.8, 0.9)


def input_authority(ts, input_name: str, state_name: str = "omega_r") -> np.ndarray:
    """``d(d state/dt)/d input`` of every rule of ``ts``: how strongly one input moves one state.

    For ``input_name="beta"`` and the rotor speed this is ``(dT_r/dbeta) / J`` in (rad/s^2)/rad:
    negative where more pitch slows the rotor (full load), about zero at the optimum of the
    power coefficient (region 2, pitch at fine).

    Raises
    ------
    ValueError
        If ``input_name`` or ``state_name`` is not one of the TS model's.
    """
    if input_name not in ts.input_names:
        raise ValueError(f"input_name must be one of {ts.input_names}, got {input_name!r}")
    if state_name not in ts.state_names:
        raise ValueError(f"state_name must be one of {ts.state_names}, got {state_name!r}")
    return ts.B[:, ts.state_names.index(state_name), ts.input_names.index(input_name)].copy()


def partial_load_rules(aero: Aerodynamics, n_rules: int = ENVELOPE_RULES,
                       strategy: OperatingStrategy | None = None) -> tuple[float, ...]:
    """Wind speeds (m/s) of the rules of the whole-region TS model from cut-in up to rated wind.

    :func:`wtmrc.plant.region_ts.region_rules` of ``n_rules`` rules, those at or below the
    boundary of regions 2.5 and 3 (which is one of them).
    """
    n = check_int_in_range("n_rules", n_rules, MIN_REGION_RULES, 500)
    strategy = operating_strategy(aero) if strategy is None else strategy
    rated = region_boundaries(aero, strategy)["2.5/3"]
    rules = region_rules(aero, n, strategy)
    return tuple(float(v) for v in rules[rules <= rated])


def partial_load_spec(aero: Aerodynamics, n_rules: int = ENVELOPE_RULES, *,
                      torque_spec: DesignSpec | None = None) -> DesignSpec:
    """The partial-load design's specification: the torque design's, on the torque input alone.

    Parameters
    ----------
    aero : Aerodynamics
        The turbine and table whose operating strategy gives the rules.
    n_rules : int
        Rules of the whole-region TS model (:func:`partial_load_rules`).
    torque_spec : DesignSpec, optional
        The full-load torque design's specification whose reference time constant
        ``tau_omega_r``, actuator ``tau_T_g_act``, D-region and ``gamma`` are kept (default: the
        tracking-error torque design of :func:`wtmrc.design.design_specs`).
    """
    base = design_specs("tracking-error")[1] if torque_spec is None else torque_spec
    return replace(base, name="partial_load", label="partial-load design", inputs=("T_g_d",),
                   outputs=("omega_r",), tau_T_g=None, rules=partial_load_rules(aero, n_rules),
                   operating_region="partial-load")


def partial_load_design(*, turbine=None, aero=None, n_rules: int = ENVELOPE_RULES,
                        spec: DesignSpec | None = None, **settings) -> Design:
    """The partial-load family: PDC gains on the generator torque for the rules below rated wind.

    Parameters
    ----------
    turbine, aero : optional
        Turbine parameters and aerodynamics (NREL 5 MW by default).
    n_rules : int
        Rules of the whole-region TS model (:func:`partial_load_rules`); ignored with ``spec``.
    spec : DesignSpec, optional
        Default :func:`partial_load_spec`.
    **settings
        Passed to :func:`wtmrc.design.design` (``solver``, ``budget``, ...).

    Raises
    ------
    wtmrc.exceptions.SynthesisError
        If the LMIs are infeasible or not certified (with the solver's status).
    """
    turbine = nrel5mw() if turbine is None else turbine
    aero = Aerodynamics(turbine) if aero is None else aero
    spec = partial_load_spec(aero, n_rules) if spec is None else spec
    settings = {"input_ball": INPUT_BALL, "input_weights": (1.0,), **settings}
    return design(spec, turbine=turbine, aero=aero, formulation="tracking-error", **settings)


def pitch_loop_spec(aero: Aerodynamics, n_rules: int = ENVELOPE_RULES) -> DesignSpec:
    """The paper's rotor-speed design (pitch input, 1-DOF, Table I) on the partial-load rules instead."""
    return replace(design_specs("tracking-error")[0], name="pitch_partial_load",
                   label="rotor-speed design below rated", rules=partial_load_rules(aero, n_rules),
                   operating_region="partial-load")


def pitch_loop_status(*, turbine=None, aero=None, n_rules: int = ENVELOPE_RULES, **settings) -> str:
    """What the synthesis says of the pitch as the rotor-speed input below rated: ``"certified"``
    or the solver's status of the failed synthesis (:func:`pitch_loop_spec`).

    ``settings`` go to :func:`wtmrc.design.design` (``solver``, ``budget``, ...).
    """
    turbine = nrel5mw() if turbine is None else turbine
    aero = Aerodynamics(turbine) if aero is None else aero
    try:
        design(pitch_loop_spec(aero, n_rules), turbine=turbine, aero=aero, formulation="tracking-error", **settings)
    except SynthesisError as exc:
        return str(exc.status)
    return "certified"


@dataclass(frozen=True, eq=False)
class EnvelopeDesigns:
    """The two families of the whole region.

    Attributes
    ----------
    partial_load : Design
        :func:`partial_load_design`.
    rotor, torque : Design
        The full-load rotor-speed and torque designs (tracking-error formulation).
    full_load : CombinedDesign
        Their ``K_MT``, the full-load family.
    seconds : float
        Wall time of the whole design, s.
    """

    partial_load: Design
    rotor: Design
    torque: Design
    full_load: CombinedDesign
    seconds: float


def envelope_designs(*, turbine=None, n_rules: int = ENVELOPE_RULES, solver: str = "CLARABEL",
                     budget=None, full_load=None) -> EnvelopeDesigns:
    """Both families for a turbine (:class:`wtmrc.plant.Turbine`, default the NREL 5 MW and Table I).

    ``full_load``, if given, is the ``(rotor, torque, combined)`` of
    :func:`wtmrc.design.formulation_designs` (tracking-error) for that turbine, already solved.

    Raises
    ------
    wtmrc.exceptions.SynthesisError
        If either family's LMIs are infeasible or not certified.
    """
    t0 = time.perf_counter()
    where = {} if turbine is None else {"turbine": turbine.params, "aero": turbine.aero()}
    partial = partial_load_design(n_rules=n_rules, solver=solver, budget=budget, **where)
    if full_load is None:
        full_load = formulation_designs("tracking-error", turbine=turbine, solver=solver, budget=budget)
    rotor, torque, combined = full_load
    if combined.formulation != "tracking-error":
        raise ValueError(f"full_load must be of the tracking-error formulation, got {combined.formulation!r}")
    return EnvelopeDesigns(partial_load=partial, rotor=rotor, torque=torque, full_load=combined,
                           seconds=time.perf_counter() - t0)


def family_rows(designs: EnvelopeDesigns) -> list[dict]:
    """One row per family: its rules, inputs, outputs, ``gamma``, certificate and slowest pole.

    ``certified`` is what holds for that family alone: the synthesis LMIs re-checked by the numpy
    verifier and every active pair's eigenvalues in the D-region (partial load), or the analysis
    LMI of ``K_MT`` with the gains fixed and the pairs' eigenvalues (full load).
    """
    rows = []
    p = designs.partial_load
    for name, dsg, rules, inputs, outputs, gamma, certified, eigs in (
        ("partial load", p, p.ts.v0, p.aug.input_names, p.aug.output_names, p.gamma,
         p.verification.passed, p.eigenvalues()),
        ("full load", designs.full_load, designs.rotor.ts.v0, designs.torque.aug.input_names,
         designs.torque.aug.output_names, max(designs.rotor.gamma, designs.torque.gamma),
         designs.full_load.verified, designs.full_load.eigenvalues()),
    ):
        slowest = max(float(np.max(ev.real)) for (_, _, ev) in eigs)
        rows.append({
            "family": name, "n_rules": len(rules), "v_from": float(rules[0]), "v_to": float(rules[-1]),
            "inputs": ", ".join(inputs), "outputs": ", ".join(outputs), "gamma": float(gamma),
            "certified": bool(certified), "slowest_pole": slowest,
        })
    return rows


@dataclass(frozen=True, eq=False)
class DeratedCheck:
    """The full-load gains the law runs at a setpoint below what the wind allows, checked there.

    Attributes
    ----------
    fractions : tuple of float
        Shares of the available power.
    wind_speeds : ndarray
        The wind speeds (m/s) at which each share is linearised.
    pitch : ndarray
        ``(fractions, wind_speeds)`` steady pitch of the derated points, rad.
    gain_rule : float
        The premise (m/s) whose gains the law takes there: the first full-load rule.
    analysis : AnalysisResult
        One ``X_c`` for the closed loops ``A_i - B_i K`` of every derated point ``i`` with those
        gains, in the full-load family's D-region (decay and cone). With one gain for all points it
        holds for any time-varying blend of them.
    slowest_pole : ndarray
        ``(fractions, wind_speeds)`` largest real part of each point's closed-loop eigenvalues, 1/s.
    """

    fractions: tuple
    wind_speeds: np.ndarray
    pitch: np.ndarray
    gain_rule: float
    analysis: AnalysisResult
    slowest_pole: np.ndarray

    @property
    def certified(self) -> bool:
        return bool(self.analysis.feasible)


def derated_check(designs: EnvelopeDesigns, fractions=DERATED_FRACTIONS, wind_speeds=None,
                  **settings) -> DeratedCheck:
    """Check the first full-load rule's ``K_MT`` at derated operating points below rated wind.

    The points are :func:`wtmrc.plant.derated_operating_points` of each share in ``fractions`` at
    ``wind_speeds`` (default the partial-load family's rules): the strategy's rotor speed, the share of
    its torque, the pitch off fine. They are linearised with the torque design's plant (3-DOF drive
    train and actuator), augmented with the combined reference model, and checked with
    :func:`wtmrc.design.analyse` (one Lyapunov matrix, the full-load family's D-region). ``settings``
    go to :func:`~wtmrc.design.analyse` (``solver``, ``budget``). An infeasible analysis is reported in
    the result, not raised.

    Raises
    ------
    ValueError
        If a share is not in (0, 1), or a wind speed lies outside the operating strategy's range.
    """
    shares = tuple(float(f) for f in fractions)
    for f in shares:
        if not 0.0 < f < 1.0:
            raise ValueError(f"fractions must lie in (0, 1) (shares of the power the wind allows), got {f!r}")
    full, torque = designs.full_load, designs.torque
    model = torque.ts.model
    winds = np.asarray(designs.partial_load.ts.v0 if wind_speeds is None else wind_speeds, dtype=float)
    families = [TSModel.from_operating_points(model, derated_operating_points(model.aero, winds, f)) for f in shares]
    plant = {"A": np.concatenate([t.A for t in families]), "B": np.concatenate([t.B for t in families]),
             "C": np.concatenate([t.C for t in families]), "rules": np.concatenate([t.rules for t in families]),
             "state_names": torque.ts.state_names, "input_names": torque.ts.input_names,
             "output_names": torque.ts.output_names}
    aug = augment(plant, full.aug.reference, integrator_names=full.aug.state_names[-2:])
    K = np.repeat(full.K[:1], aug.n_rules, axis=0)
    analysis = analyse(aug, K, full.region, families=("alpha_min", "cone"), relaxation="pairs",
                       active_pairs=[(i, i) for i in range(aug.n_rules)], scaling=full.scaling, **settings)
    poles = [np.max(np.linalg.eigvals(aug.A_bar[i] - aug.B_bar[i] @ K[i]).real) for i in range(aug.n_rules)]
    pitch = np.array([[op.pitch for op in t.operating_points] for t in families])
    return DeratedCheck(fractions=shares, wind_speeds=winds, pitch=pitch, gain_rule=float(full.rules[0]),
                        analysis=analysis, slowest_pole=np.reshape(poles, pitch.shape))


def derated_rows(designs: EnvelopeDesigns, fractions=DERATED_FRACTIONS, **settings) -> list[dict]:
    """One row per share of the available power: where :func:`derated_check` certifies it.

    For each share, the points at the partial-load family's rules from a lowest one up to rated wind
    are checked together; ``certified_from`` is the lowest rule (m/s) from which one Lyapunov matrix
    certifies them (found by bisection over the rules; NaN if not even the rule at rated wind alone),
    ``slowest_pole`` the largest real part over every rule's frozen closed loop (1/s), ``pitch_deg``
    the pitch range of the points (deg), ``gain_rule`` the premise of the gains (m/s).
    """
    winds = np.asarray(designs.partial_load.ts.v0, dtype=float)
    rows = []
    for f in fractions:
        every = derated_check(designs, (f,), **settings)
        if every.certified:
            first = 0
        else:
            lo, hi = 0, winds.size  # points from winds[hi] up are certified, from winds[lo] not
            while hi - lo > 1:
                mid = (lo + hi) // 2
                if derated_check(designs, (f,), winds[mid:], **settings).certified:
                    hi = mid
                else:
                    lo = mid
            first = hi  # winds.size if no tested set of rules was certified
        rows.append({"fraction": float(f), "certified_from": float(winds[first]) if first < winds.size else math.nan,
                     "v_to": float(winds[-1]), "slowest_pole": float(every.slowest_pole.max()),
                     "pitch_deg_min": float(np.degrees(every.pitch.min())),
                     "pitch_deg_max": float(np.degrees(every.pitch.max())), "gain_rule": every.gain_rule})
    return rows
