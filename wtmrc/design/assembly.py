"""From Table I to a shipped controller: a turbine's specifications, the designs of one
formulation, and the :class:`~wtmrc.design.MRCController` assembled from them.

Nothing here knows controller names: which formulation and which law options a
named controller has is the registry's (:mod:`wtmrc.study.registry`).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from wtmrc.design.designs import (
    ROTOR_SPEED_SPEC,
    TORQUE_SPEC,
    CombinedDesign,
    Design,
    DesignSpec,
    MRCController,
    combine,
    design,
    design_specs,
    torque_row_design,
)
from wtmrc.design.region import DRegion

__all__ = ["design_regions_for", "design_specs_for", "formulation_designs", "mrc_controller"]


def design_specs_for(turbine) -> tuple[DesignSpec, DesignSpec]:
    """``(rotor_speed_spec, torque_spec)`` of a :class:`wtmrc.plant.Turbine` from its ``design`` tables.

    The rules are the turbine's ``rules``, the torque design's actuator time
    constant its ``tau_T_g_act``; the other values are Table I's unless the
    turbine file gives them.
    """
    w, t = turbine.design["omega_r"], turbine.design["torque"]
    rotor = replace(ROTOR_SPEED_SPEC, rules=turbine.rules, **w)
    torque = replace(TORQUE_SPEC, rules=turbine.rules, tau_T_g_act=turbine.tau_T_g_act, **t)
    return rotor, torque


def design_regions_for(turbine) -> dict:
    """``{"omega_r": DRegion, "torque": DRegion}`` of a turbine's two design tables.

    Raises
    ------
    ValueError
        If a table's ``alpha_min``, ``alpha_max``, ``theta`` do not make a D-region.
    """
    return {name: DRegion(d["alpha_min"], d["alpha_max"], d["theta"]) for name, d in turbine.design.items()}


def formulation_designs(formulation: str, *, turbine=None, solver: str = "CLARABEL"
                        ) -> tuple[Design, Design, CombinedDesign]:
    """The rotor-speed design, the torque design and their combination in ``formulation``.

    Parameters
    ----------
    formulation : str
        A synthesis formulation (``wtmrc.design.FORMULATIONS``); both Table I
        designs are adapted to it (:func:`wtmrc.design.design_specs`). In the
        tracking-error formulation the torque design is the torque row of the
        rotor-speed one (:func:`wtmrc.design.torque_row_design`).
    turbine : wtmrc.plant.Turbine, optional
        Its parameters, table and specifications (:func:`design_specs_for`); default
        the NREL 5 MW and Table I.
    solver : str
        The cvxpy solver.

    Raises
    ------
    wtmrc.exceptions.SynthesisError
        If a synthesis is infeasible or not certified.
    """
    if turbine is None:
        where, specs = {}, None
    else:
        where, specs = {"turbine": turbine.params, "aero": turbine.aero()}, design_specs_for(turbine)
    spec_w, spec_t = design_specs(formulation, specs)
    rotor = design(spec_w, solver=solver, formulation=formulation, **where)
    if formulation == "tracking-error":
        torque = torque_row_design(rotor, spec_t, solver=solver, **where)
    else:
        torque = design(spec_t, solver=solver, formulation=formulation, **where)
    return rotor, torque, combine(rotor, torque)


def mrc_controller(designs, *, name: str, two_dof: bool = False, anti_windup: bool = False,
                   partial_load: bool = False, derate: bool = False) -> MRCController:
    """The :class:`~wtmrc.design.MRCController` of ``designs`` with the law's options.

    Parameters
    ----------
    designs : tuple
        ``(rotor, torque, combined)`` of :func:`formulation_designs`.
    name : str
        The controller's name (recorded in the controller and its notes).
    two_dof, anti_windup, partial_load, derate : bool
        The fields of the same names of :class:`~wtmrc.design.MRCController`.
    """
    rotor, torque, comb = designs
    formulation = comb.formulation
    verified = bool(rotor.verification.passed and torque.verification.passed and comb.verified)
    where = {"tracking-error": "one Lyapunov matrix on [e, x_I] for the D-region and the H-infinity LMI "
                               "of the tracking-error system",
             "block-diagonal": "D-region LMIs on plant + integrator, H-infinity LMI on the whole augmented "
                               "model, block-diagonal X"}[formulation]
    notes = (
        f"{name}: K_MT of eq. Full_MRC_K from the Table I designs (gamma: rotor speed {rotor.gamma:g}, "
        f"torque {torque.gamma:g}, per unit); {where}; reference model diag(tau_omega_r = "
        f"{rotor.spec.tau_omega_r:g} s, tau_T_g = {torque.spec.tau_T_g:g} s)"
        + ("; plus the model-matching feedforward of w" if two_dof else "")
        + ("; torque reference derated in partial load." if derate else ".")
    )
    ts = torque.ts
    return MRCController(
        rules=comb.rules, K=comb.K, reference=comb.aug.reference, state_names=comb.state_names,
        verified=verified, gammas={"omega_r": rotor.gamma, "torque": torque.gamma}, notes=notes,
        K_w=comb.K_w, formulation=formulation, two_dof=bool(two_dof), anti_windup=bool(anti_windup),
        partial_load=bool(partial_load), derate=bool(derate), aero=ts.model.aero,
        name=name,
        K_c=comb.K_c, plant=(np.array(ts.A), np.array(ts.B), np.array(ts.C)),
    )
