"""The studies behind the figures of the chapter "The TS model from cut-in to cut-out".

:func:`synthesis_figure` and :func:`ramp_figure` are called by the chapter and by ``wtmrc figures``
alike, so both write the same files; :func:`ramp_runs` and :func:`gust_runs` run the events over the
region for the controllers that run below rated, on ideal or on estimated measurements.
"""

from __future__ import annotations

import numpy as np

from wtmrc.design.controller import envelope_controller
from wtmrc.design.envelope import ENVELOPE_RULES, envelope_designs, input_authority, partial_load_design
from wtmrc.plant.models import DriveTrainActuatorModel
from wtmrc.plant.region_ts import region_ts
from wtmrc.plant.turbine import Aerodynamics, nrel5mw
from wtmrc.plant.operating_strategy import region_boundaries, strategy_curve, strategy_range
from wtmrc.report.plots.whole_region import plot_cp_surface, plot_envelope_synthesis, plot_frozen_poles, plot_ramp
from wtmrc.study.evaluation import gust_summary, setpoint_summary
from wtmrc.study.measured_runs import with_measurements
from wtmrc.study.pole_analysis import frozen_trajectory_poles
from wtmrc.study.scenarios import gust, ramp, setpoint

__all__ = ["FROZEN_STEP", "REGION_ESTIMATED_CONTROLLERS", "REGION_EVENT_CONTROLLERS", "REGION_GUST_SPEEDS", "event_label",
           "frozen_poles", "frozen_poles_figure", "frozen_rows", "cp_surface_figure", "gust_rows", "gust_runs",
           "ramp_figure", "ramp_runs", "REGION_SETPOINT_SPEEDS", "setpoint_rows", "synthesis_figure"]

#: The controllers of the events over the region: the whole region's MRC and the PI with NREL's torque law.
REGION_EVENT_CONTROLLERS = ("mrc-envelope", "pi")
#: The controllers of the events on estimated measurements: the whole region's MRC only (the PI runs them on
#: ideal measurements; the energy campaign compares both on estimated ones).
REGION_ESTIMATED_CONTROLLERS = ("mrc-envelope",)
#: Wind-speed step (m/s) of the frozen closed loops along the trajectory.
FROZEN_STEP = 0.05
#: Initial wind speeds of the extreme operating gusts over the region (m/s): partial load and the report's rated.
REGION_GUST_SPEEDS = (8.0, 11.4)
#: Mean wind speeds of the power-setpoint runs over the region (m/s): partial and full load.
REGION_SETPOINT_SPEEDS = (8.0, 16.0)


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


def event_label(controller: str, measurements: str = "ideal") -> str:
    """The name of a run in the event tables: the controller's, with ``", estimated"`` on estimated measurements."""
    return controller if measurements == "ideal" else f"{controller}, {measurements}"


def _controller(name: str, measurements: str, seed: int = 1):
    """The controller ``name`` on ``measurements`` (the sensors' noise seeded by ``seed``)."""
    return with_measurements(name, measurements, seed=seed)


def frozen_poles(designs=None, *, step: float = FROZEN_STEP) -> dict:
    """:func:`wtmrc.study.pole_analysis.frozen_trajectory_poles` of ``mrc-envelope`` (built from ``designs``,
    :func:`wtmrc.design.envelope.envelope_designs`, designed here if not given) every ``step`` m/s of the
    strategy's range, with the rated wind speed and the families' certified decay rates."""
    designs = envelope_designs() if designs is None else designs
    controller = envelope_controller(designs)
    aero = controller.aero
    lo, hi = strategy_range(aero)
    speeds = np.round(np.arange(np.ceil(lo / step) * step, hi + step / 2, step), 6)
    return {"poles": frozen_trajectory_poles(controller, speeds), "rules": np.asarray(controller.rules),
            "rated": region_boundaries(aero)["2.5/3"],
            "decay_bounds": {"partial load: alpha_min": designs.partial_load.spec.region.alpha_min,
                             "full load (K_MT): alpha_min": designs.full_load.region.alpha_min}}


def frozen_poles_figure(frozen=None):
    """The frozen closed loops of ``mrc-envelope`` along the trajectory (:func:`frozen_poles`, run here if not given)."""
    frozen = frozen_poles() if frozen is None else frozen
    return plot_frozen_poles(frozen["poles"], frozen["rules"], frozen["rated"], frozen["decay_bounds"])


def frozen_rows(frozen: dict, speeds) -> list[dict]:
    """Rows of :func:`frozen_poles` at the wind speeds ``speeds`` (each the nearest computed one)."""
    poles = frozen["poles"]
    rows = []
    for v in speeds:
        k = int(np.argmin(np.abs(poles["wind_speed"] - float(v))))
        rows.append({"wind_speed": float(poles["wind_speed"][k]), "slowest": float(poles["slowest"][k]),
                     "torque_integrator": float(poles["torque_integrator"][k]),
                     "torque_weight": float(poles["torque_weight"][k])})
    return rows


def ramp_runs(controllers=REGION_EVENT_CONTROLLERS, *, measurements: str = "ideal") -> dict:
    """:func:`wtmrc.study.ramp` (4 to 24 m/s and back) for each controller on ``measurements`` (``"ideal"`` or
    ``"estimated"``, the sensors seeded by 1): ``{event_label(name, measurements): SimulationResult}``."""
    return {event_label(c, measurements): ramp(controller=_controller(c, measurements)) for c in controllers}


def ramp_figure(runs=None):
    """The wind ramp of each controller (:func:`ramp_runs`, run here if not given)."""
    return plot_ramp(ramp_runs() if runs is None else runs, nrel5mw())


def gust_runs(controllers=REGION_EVENT_CONTROLLERS, speeds=REGION_GUST_SPEEDS, *, measurements: str = "ideal") -> dict:
    """The extreme operating gust at each initial wind speed for each controller on ``measurements`` (as
    :func:`ramp_runs`): ``{(event_label(name, measurements), v): SimulationResult}``."""
    return {(event_label(c, measurements), float(v)): gust(v, controller=_controller(c, measurements))
            for c in controllers for v in speeds}


def gust_rows(runs: dict) -> list[dict]:
    """:func:`wtmrc.study.evaluation.gust_summary` of :func:`gust_runs`, each row with its ``controller``."""
    rows = []
    for (c, v), r in runs.items():
        rows += [{"controller": c, **row} for row in gust_summary({v: r})]
    return rows


def cp_surface_figure(n_rules: int = ENVELOPE_RULES):
    """The NREL 5 MW's ``c_P`` table with the operating strategy's trajectory and the ``n_rules`` rules on it."""
    turbine = nrel5mw()
    model = DriveTrainActuatorModel(turbine, Aerodynamics(turbine))
    ts = region_ts(model, n_rules)
    return plot_cp_surface(model.aero.performance, strategy_curve(model.aero), ts.operating_points)


def setpoint_rows(controllers=REGION_EVENT_CONTROLLERS, speeds=REGION_SETPOINT_SPEEDS, *, seed: int = 1,
                  wind_field: str = "rotor-effective", measurements: str = "ideal") -> list[dict]:
    """:func:`wtmrc.study.setpoint` for each controller and mean wind speed (one seed of the wind and, on
    estimated measurements, of the sensors), reduced by :func:`wtmrc.study.evaluation.setpoint_summary`;
    each row's ``controller`` is :func:`event_label`."""
    runs = {(event_label(c, measurements), float(v)):
            setpoint(v, seed=seed, controller=_controller(c, measurements, seed), wind_field=wind_field)
            for c in controllers for v in speeds}
    turbine = nrel5mw()
    return setpoint_summary(runs, Aerodynamics(turbine))
