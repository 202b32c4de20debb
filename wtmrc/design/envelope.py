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
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from wtmrc._validation import check_int_in_range
from wtmrc.design.assembly import formulation_designs
from wtmrc.design.designs import INPUT_BALL, CombinedDesign, Design, design
from wtmrc.design.specs import DesignSpec, design_specs
from wtmrc.exceptions import SynthesisError
from wtmrc.plant.operating_strategy import OperatingStrategy, operating_strategy, region_boundaries
from wtmrc.plant.region_ts import MIN_REGION_RULES, region_rules
from wtmrc.plant.turbine import Aerodynamics, nrel5mw

__all__ = [
    "ENVELOPE_RULES",
    "EnvelopeDesigns",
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
