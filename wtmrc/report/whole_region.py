"""The study behind the synthesis figure of the chapter "The TS model from cut-in to cut-out".

:func:`synthesis_figure` is called by the chapter and by ``wtmrc figures`` alike, so both write
the same file.
"""

from __future__ import annotations

from wtmrc.design.envelope import ENVELOPE_RULES, input_authority, partial_load_design
from wtmrc.plant.models import DriveTrainActuatorModel
from wtmrc.plant.operating_strategy import region_boundaries
from wtmrc.plant.region_ts import region_ts
from wtmrc.plant.turbine import Aerodynamics, nrel5mw
from wtmrc.report.plots.whole_region import plot_envelope_synthesis

__all__ = ["synthesis_figure"]


def synthesis_figure(partial_load=None, *, n_rules: int = ENVELOPE_RULES):
    """The pitch's authority over the whole region and the partial-load family's closed loop (NREL 5 MW).

    Parameters
    ----------
    partial_load : wtmrc.design.Design, optional
        :func:`wtmrc.design.envelope.partial_load_design` of ``n_rules`` rules, designed here if not given.
    n_rules : int
        Rules of the whole-region TS model.
    """
    turbine = nrel5mw()
    model = DriveTrainActuatorModel(turbine, Aerodynamics(turbine))
    ts = region_ts(model, n_rules)
    partial_load = partial_load_design(n_rules=n_rules) if partial_load is None else partial_load
    rated = region_boundaries(model.aero)["2.5/3"]
    return plot_envelope_synthesis(ts.v0, input_authority(ts, "beta"), rated, partial_load)
