"""The designs of a synthesis formulation: the rotor-speed and torque designs and their combination.

:func:`formulation_designs` solves the two Table I designs adapted to a
formulation (and to a turbine file's own specifications) and combines them; the
controller assembled from them is :func:`wtmrc.design.controller.mrc_controller`.
"""

from __future__ import annotations

from wtmrc.design.designs import CombinedDesign, Design, combine, design, torque_row_design
from wtmrc.design.specs import design_specs, design_specs_for

__all__ = ["formulation_designs"]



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
