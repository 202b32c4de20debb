"""The designs of a synthesis formulation: the rotor-speed and torque designs and their combination.

:func:`formulation_designs` solves the two Table I designs adapted to a
formulation (and to a turbine file's own specifications) and combines them; the
controller assembled from them is :func:`wtmrc.design.controller.mrc_controller`.
"""

from __future__ import annotations

from wtmrc.design.designs import CombinedDesign, Design, combine, design, torque_row_design
from wtmrc.design.limits import SolveBudget
from wtmrc.design.specs import design_specs, design_specs_for

__all__ = ["formulation_designs"]



def formulation_designs(formulation: str, *, turbine=None, solver: str = "CLARABEL",
                        budget: SolveBudget | None = None) -> tuple[Design, Design, CombinedDesign]:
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
        The cvxpy solver (:data:`wtmrc.design.LMI_SOLVERS`).
    budget : wtmrc.design.SolveBudget, optional
        Shared by every solve of the three: with a deadline, all of them end by it
        (:mod:`wtmrc.design.limits`); its progress lines name each design as it is solved.

    Raises
    ------
    wtmrc.exceptions.SynthesisError
        If a synthesis is infeasible or not certified, or a solve stopped at a limit.
    """
    if turbine is None:
        where, specs = {}, None
    else:
        where, specs = {"turbine": turbine.params, "aero": turbine.aero()}, design_specs_for(turbine)
    spec_w, spec_t = design_specs(formulation, specs)
    rotor = design(spec_w, solver=solver, formulation=formulation, budget=budget, **where)
    if formulation == "tracking-error":
        torque = torque_row_design(rotor, spec_t, solver=solver, budget=budget, **where)
    else:
        torque = design(spec_t, solver=solver, formulation=formulation, budget=budget, **where)
    return rotor, torque, combine(rotor, torque, budget=budget)
