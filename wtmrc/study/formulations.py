"""The formulation study of the chapter *Constraint LMI optimisation*: each Table I column under each
synthesis formulation, its least certified gamma, optionally on a local Dask cluster."""

from __future__ import annotations

from wtmrc._validation import check_int_in_range
from wtmrc.design.designs import design_problem
from wtmrc.design.specs import ROTOR_SPEED_SPEC, TORQUE_SPEC
from wtmrc.design.synthesis import minimal_gamma, synthesize
from wtmrc.exceptions import SynthesisError
from wtmrc.study.cluster import open_cluster

__all__ = ["formulation_study"]


def formulation_study(specs=None, formulations=("as-printed", "block-diagonal", "tracking-error"), *,
                      rtol: float = 5e-3, gamma_max: float = 10.0, workers: int = 1) -> list[dict]:
    """Does each formulation hold with Table I, and what is the smallest ``gamma`` that does?

    For each Table I spec and each formulation: the solver's verdict at the paper's
    ``gamma`` (``status``; ``culprit``, the constraint family whose removal alone
    makes the problem solvable) and, where some ``gamma <= gamma_max`` holds, the
    smallest verified one by bisection (``gamma_min``, else ``None``). Rows:
    ``design``, ``formulation``, ``gamma_paper``, ``status``, ``culprit``,
    ``paper_holds``, ``gamma_min``.

    ``workers > 1`` solves the (spec, formulation) cells on a local Dask cluster of that
    many processes (:func:`wtmrc.study.open_cluster`); each cell is solved exactly as in
    this process, so the rows are the same.
    """

    specs = (ROTOR_SPEED_SPEC, TORQUE_SPEC) if specs is None else tuple(specs)
    workers = check_int_in_range("workers", workers, 1, 64)
    cells = [(spec, form, rtol, gamma_max) for spec in specs for form in formulations]
    if workers == 1:
        return [_study_cell(*cell) for cell in cells]
    with open_cluster(workers) as cluster:
        # the slowest cells first (the torque design's), so that the two workers finish together
        order = sorted(range(len(cells)), key=lambda i: cells[i][0].tau_T_g_act is None)
        futures = {i: cluster.client.submit(_study_cell, *cells[i], pure=False) for i in order}
        return [futures[i].result() for i in range(len(cells))]


def _study_cell(spec, form, rtol, gamma_max) -> dict:
    """One row of :func:`formulation_study`."""
    ts, aug, scaling = design_problem(spec)
    try:
        g = synthesize(aug, spec.region, spec.gamma, margin=spec.margin, scaling=scaling,
                       formulation=form, active_pairs=ts.memberships.active_pairs())
        status, culprit = g.status, None
    except SynthesisError as err:
        status, culprit = err.status, err.culprit
    try:
        g_min, _ = minimal_gamma(aug, spec.region, rtol=rtol, gamma_max=gamma_max, margin=spec.margin,
                                 scaling=scaling, active_pairs=ts.memberships.active_pairs(),
                                 formulation=form)
    except SynthesisError:
        g_min = None
    return {"design": spec.label, "formulation": form, "gamma_paper": spec.gamma,
            "status": status, "culprit": culprit, "paper_holds": status == "optimal",
            "gamma_min": g_min}
