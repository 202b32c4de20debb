"""The paper's simulation scenarios, one function each.

===================  ====================================================================
name                 what (paper section)
===================  ====================================================================
``turbulent``        IEC NTM turbulence (class I B, 90 m hub), torque-reference steps
                     (Results, "Turbulent Wind Conditions")
``gust``             IEC extreme operating gust (class I B), constant references
                     (Results, "Wind Gusts")
``frt``              16 m/s, torque reference to 0 p.u. for 150 ms, tau_T_g = 25 ms
                     (Results, "Fault Ride Through Scenario")
``simultaneous``     16 m/s, torque and rotor-speed references -0.1 p.u. at 10 s, back
                     at 50 s (Results, "Simultaneous Reference Change")
``speed-increase``   16 m/s, rotor-speed reference 0.5 -> 1 p.u. with tau_omega_r = 10 s,
                     constant torque (Discussion)
``production``       the turbulent wind of ``turbulent`` from cut-in to cut-out at rated
                     references (all the power the wind allows), 600 s (not the paper's)
===================  ====================================================================

Every function returns a :class:`wtmrc.sim.SimulationResult` and never raises on a
divergence unless asked (``raise_on_divergence=True``): a chapter can show a run
that fails. :func:`run` dispatches by name (the ``wtmrc simulate`` command).

The numbers computed from the runs (summaries, the drive-train mode, the
model-following scores) are in :mod:`wtmrc.study`; its names stay importable
from here. :func:`model_following_summary` and :func:`speed_increase_sweep` run the
scenarios and score them.

Controllers
-----------
``controller`` may be

* ``None``: the book's default controller (``"mrc-2dof"``, :mod:`wtmrc.study.registry`),
  wrapped in :class:`wtmrc.control.MRCPDCController` with the ``anti_windup`` (default: the
  controller's own, on for the two-degree-of-freedom law, off for the paper's laws) and
  ``coordinates`` (default ``"deviation"``, see :class:`~wtmrc.control.MRCPDCController` and
  the Results chapter) options;
* a name of :data:`wtmrc.study.registry.CONTROLLERS`: an MRC controller (wrapped the
  same way) or a PI baseline;
* an MRC gain object (``rules``, ``K``, ``reference``, e.g. a design result):
  wrapped the same way;
* any :class:`wtmrc.control.Controller` (e.g. the PI baseline): used as it is.

Another turbine
---------------
Every scenario takes ``turbine=`` (a :class:`wtmrc.plant.Turbine`, a shipped
name such as ``"iea15mw"`` or a turbine file): its parameters, table,
simulation step and actuator time constant go to the simulation, its IEC class,
category, hub height and rotor diameter to the wind models, and ``controller=None``
means that turbine's own MRC (:func:`wtmrc.study.registry.gains`). Without it, everything is
the NREL 5 MW's, as before.

Scenarios that change the reference model (``frt``: ``tau_T_g = 25 ms``;
``speed-increase``: ``tau_omega_r = 10 s``) call the controller's
``with_reference_time_constants`` (the feedback gains stay unchanged, as in the paper); a
controller without a reference model (no such method) runs unchanged.
"""

from __future__ import annotations

import functools
import inspect
import math
from dataclasses import dataclass, field

import numpy as np

from wtmrc._validation import MAX_SIM_STEPS, check_in_range, check_positive, check_size
from wtmrc.control.pi import PARTIAL_LOAD_NREL, PIBaseline
from wtmrc.measure.measured import EstimatedMeasurements
from wtmrc.plant.operating_strategy import operating_strategy, strategy_operating_point, strategy_range
from wtmrc.plant.ts import DEFAULT_RULES
from wtmrc.plant.turbine import default_aerodynamics, full_load_range, nrel5mw
from wtmrc.plant.turbines import load_turbine
from wtmrc.plant.wind import (
    WindSeries,
    check_wind_field,
    check_wind_series,
    extreme_operating_gust,
    plant_wind,
    ramp_wind,
    turbulent_wind,
)
from wtmrc.sim import simulator as sim
from wtmrc.plant.converter import ConverterParameters
from wtmrc.sim.inputs import ElectricalGrid, GridFault, References, Steps, VoltageProfile
from wtmrc.sim.simulator import simulate
from wtmrc.study import evaluation
from wtmrc.study.registry import CONTROLLERS, DEFAULT_CONTROLLER, gains, is_discon, resolve

# the summaries live in wtmrc.study; importable from here as before (chapters, plots, tests)
from wtmrc.study.evaluation import (
    MODEL_FOLLOWING_TARGETS,
    drive_train_oscillation,
    frt_summary,
    gust_summary,
    simultaneous_summary,
    speed_increase_summary,
    turbulent_summary,
)

__all__ = [
    "SCENARIOS",
    "TURBULENT_TORQUE_STEPS",
    "TORQUE_REFERENCES",
    "turbulent_torque_steps",
    "TURBULENT_SPEEDS",
    "GUST_SPEEDS",
    "DEFAULT_SEED",
    "turbulent",
    "turbulent_run",
    "turbulent_family",
    "PRODUCTION_SPEEDS",
    "production",
    "production_run",
    "production_range",
    "check_production_speed",
    "TURBULENT_SCENARIOS",
    "SETPOINT_FRACTIONS",
    "SETPOINT_DURATION",
    "STRATEGY_WIND_FIELD",
    "available_power",
    "setpoint",
    "setpoint_references",
    "setpoint_run",
    "RAMP_LOW",
    "RAMP_HIGH",
    "RAMP_HOLD",
    "RAMP_DURATION",
    "ramp",
    "ramp_run",
    "gust",
    "gust_wind",
    "GUST_T_START",
    "gust_family",
    "frt",
    "frt_references",
    "FRT_GRIDS",
    "FRT_FAULT_START",
    "FRT_FAULT_DURATION",
    "FRT_TAU_T_G",
    "simultaneous",
    "speed_increase",
    "run",
    "ScenarioOptions",
    "speed_increase_sweep",
    "linear_drive_train_mode",
    "model_following_summary",
]

#: The fault ride through's grid treatments (:func:`frt`): the paper's emulation, the converter model.
FRT_GRIDS = ("emulation", "electrical")
#: The paper's fault: its start and length (s) and the reference model's torque time constant during the
#: scenario (s).
FRT_FAULT_START, FRT_FAULT_DURATION, FRT_TAU_T_G = 2.0, 0.15, 0.025
#: Onset of the gust scenario's extreme operating gust, s.
GUST_T_START = 5.0

#: The wind ramp (:func:`ramp`): from 4 to 24 m/s and back, crossing rated twice, 30 s held before, between
#: and after; the default duration of 890 s makes each ramp 400 s long (0.05 m/s per s).
RAMP_LOW, RAMP_HIGH, RAMP_HOLD = 4.0, 24.0, 30.0
RAMP_DURATION = 3.0 * RAMP_HOLD + 2.0 * (RAMP_HIGH - RAMP_LOW) / 0.05

#: The power-setpoint scenario (:func:`setpoint`): the fraction of the available power the operator asks
#: for, stepping every 60 s, over 240 s.
SETPOINT_FRACTIONS = Steps(1.0, (60.0, 120.0, 180.0), (0.6, 1.0, 0.6))
SETPOINT_DURATION = 240.0

#: The wind the rotor sees in the scenarios over the whole region (production, setpoint) unless a call
#: says otherwise, on every turbine: the rotor-effective wind (:func:`wtmrc.plant.plant_wind`). The
#: turbulent scenario keeps the turbine's own (the NREL 5 MW's hub-height point series, the paper's).
STRATEGY_WIND_FIELD = "rotor-effective"

#: Mean wind speeds of the paper's turbulence and gust figures (m/s).
TURBULENT_SPEEDS = (12.0, 14.0, 16.0, 18.0)
GUST_SPEEDS = (12.0, 14.0, 16.0, 18.0)

#: Seed of the turbulent wind series (one realisation of the Kaimal phases; the same
#: seed for every mean speed, so the four series differ in mean and level only).
DEFAULT_SEED = 1

#: Torque reference of the turbulent scenario in p.u. of rated torque. 1.0, at 10 s
#: 0.5, then +/-0.1 p.u. steps every 10 s (0.6, 0.5, 0.4, 0.5) and at 60 s back to
#: 1.0. The paper says "varied around the new reference with +/-0.1 p.u. steps every
#: 10 seconds" without the order; this is our choice (up, back, down, back).
TURBULENT_TORQUE_STEPS = Steps(1.0, (10.0, 20.0, 30.0, 40.0, 50.0, 60.0), (0.5, 0.6, 0.5, 0.4, 0.5, 1.0))

#: The torque references of a turbulent campaign: the paper's steps (:data:`TURBULENT_TORQUE_STEPS`), or
#: rated torque throughout (for a controller without a torque-reference input, such as ROSCO).
TORQUE_REFERENCES = {"steps": TURBULENT_TORQUE_STEPS, "rated": Steps(1.0)}


def turbulent_torque_steps(torque_reference: str) -> Steps:
    """The torque reference (p.u.) of :data:`TORQUE_REFERENCES` called ``torque_reference``."""
    if torque_reference not in TORQUE_REFERENCES:
        raise ValueError(f"torque_reference must be one of {', '.join(TORQUE_REFERENCES)}, got {torque_reference!r}")
    return TORQUE_REFERENCES[torque_reference]


def _sim_kwargs(options: dict) -> dict:
    allowed = {
        "params", "aero", "dt", "output_dt", "tau_premise", "tau_T_g_act", "beta_max",
        "rotor_speed_limit", "raise_on_divergence", "while_building",
    }
    unknown = sorted(set(options) - allowed)
    if unknown:
        raise ValueError(f"unknown simulation option(s) {unknown}; allowed are {sorted(allowed)}")
    for name in ("dt", "output_dt"):  # checked again by simulate(); here before the controller is built
        if name in options:
            check_positive(name, options[name])
    return options


def _params(options):

    return options.get("params") or nrel5mw()


#: Wind-model site of the scenarios without a turbine: the NREL 5 MW's (class I B, 90 m hub, 126 m rotor).
_NREL_SITE = {"wind_class": "I", "category": "B", "hub_height": 90.0, "rotor_diameter": 126.0,
              "wind_field": "point", "turbine": None}


def _with_turbine(options: dict) -> tuple[dict, dict]:
    """Expand the ``turbine`` option (a :class:`wtmrc.plant.Turbine`, a shipped name or a file).

    Returns the options with the turbine's ``params``, ``aero``, ``dt`` and
    ``tau_T_g_act`` filled in (options given explicitly win) and the wind-model
    site (IEC class, category, hub height, rotor diameter, the default wind field);
    without a turbine the options unchanged and the NREL 5 MW's site.
    """
    turbine = options.pop("turbine", None)
    if turbine is None:
        return options, dict(_NREL_SITE)

    t = load_turbine(turbine)
    return {**t.simulation_options(), **options}, {**t.wind_options(), "wind_field": t.wind_field, "turbine": t}


# --------------------------------------------------------------------------------------
# Scenarios
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Setting:
    """What every scenario function starts from: its wind speed and duration checked, the
    ``turbine`` option expanded and the simulation options checked (:meth:`start`)."""

    wind_speed: float   # m/s: the mean, initial or constant wind speed
    duration: float     # s
    options: dict       # simulation options for simulate(), checked (turbine's filled in)
    site: dict          # wind-model site (IEC class, category, hub height, rotor diameter, wind field, turbine)

    @classmethod
    def start(cls, wind_speed, duration, options: dict) -> "_Setting":
        """Checks in this order, all before any wind is generated or controller built."""
        v = check_positive("wind_speed", wind_speed)
        options, site = _with_turbine(options)
        duration = check_positive("duration", duration)
        return cls(v, duration, _sim_kwargs(options), site)

    @property
    def params(self):
        """The turbine parameters of the run (the NREL 5 MW's without ``params`` or ``turbine``)."""
        return _params(self.options)

    def run(self, controller, wind, references, *, anti_windup, coordinates, taus=None, **run) -> tuple:
        """Resolve ``controller`` (see the module docstring) on the site's turbine, with the
        reference time constants ``taus``: the run as ``(controller, wind, options)``, an entry of
        :func:`wtmrc.sim.simulate_batch` and the arguments of :func:`wtmrc.sim.simulate`;
        ``wind=None``: the constant wind speed."""
        ctrl = resolve(controller, anti_windup=anti_windup, coordinates=coordinates,
                                  turbine=self.site["turbine"], aero=self.options.get("aero"), **(taus or {}))
        return (ctrl, self.wind_speed if wind is None else wind,
                {"duration": self.duration, "references": references, **run, **self.options})

    def simulate(self, controller, wind, references, **kwargs):
        """:meth:`run`, simulated."""
        ctrl, wind, options = self.run(controller, wind, references, **kwargs)
        return simulate(ctrl, wind, **options)


def turbulent_run(
    wind_speed: float = 16.0,
    *,
    seed: int = DEFAULT_SEED,
    duration: float = 100.0,
    wind=None,
    torque_steps: Steps = TURBULENT_TORQUE_STEPS,
    controller=None,
    anti_windup: bool | None = None,
    coordinates: str = "deviation",
    wind_field: str | None = None,
    **options,
):
    """The turbulent scenario as a run, ``(controller, wind, options)``: an entry of
    :func:`wtmrc.sim.simulate_batch` (:func:`turbulent` simulates it; a Monte Carlo batches them).

    Turbulent wind with torque-reference steps (paper Fig. ``turb_testcase_3``).

    Parameters
    ----------
    wind_speed : float
        Mean wind speed in m/s (the paper: 12, 14, 16, 18).
    seed : int
        Seed of the turbulence (:func:`wtmrc.plant.turbulent_wind`, IEC class I B,
        hub height 90 m, Kaimal spectrum, 0.05 s samples).
    duration : float
        Simulated time in s (100).
    wind : WindSeries, optional
        Use this series instead of generating one (e.g. a user's CSV).
    torque_steps : Steps
        Torque reference in p.u. (:data:`TURBULENT_TORQUE_STEPS`); the rotor-speed
        reference stays at 1 p.u.
    controller, anti_windup, coordinates
        See the module docstring.
    wind_field : {"point", "rotor-effective"}, optional
        What the rotor sees (:func:`wtmrc.plant.plant_wind`): the hub-height series
        itself (the paper's chapters) or its rotor-effective wind, the generated
        series or ``wind`` low-passed with ``tau = 1.3 R / V_mean``. Default: the
        turbine's (:attr:`wtmrc.plant.Turbine.wind_field`: ``"point"`` for the
        NREL 5 MW, ``"rotor-effective"`` for the IEA 15 MW).
    **options
        Passed to :func:`wtmrc.sim.simulate` (``dt``, ``output_dt``,
        ``raise_on_divergence``, ...).

    Notes
    -----
    The plant starts in the steady state of the **mean** wind speed (the series'
    first sample may lie below rated wind, where there is no full-load steady
    state), so the first seconds carry a small start-up transient.
    """

    if wind_field is not None:
        check_wind_field(wind_field)
    setting = _Setting.start(wind_speed, duration, options)
    wind = _turbulent_series(setting, seed, wind, wind_field)
    refs = References.per_unit(setting.params, 1.0, torque_steps)
    return setting.run(controller, wind, refs, anti_windup=anti_windup, coordinates=coordinates,
                       initial_wind=setting.wind_speed)


def _turbulent_series(setting: _Setting, seed, wind, wind_field):
    """The rotor's wind of a turbulent scenario: the IEC series of ``seed`` (or ``wind``) as ``wind_field`` has it."""
    site = setting.site
    if wind is None:
        wind = turbulent_wind(setting.wind_speed, setting.duration, 0.05, seed=seed, category=site["category"],
                              hub_height=site["hub_height"])
    else:
        check_wind_series(wind)
    return plant_wind(wind, site["wind_field"] if wind_field is None else wind_field, setting.params.R)


def turbulent(
    wind_speed: float = 16.0,
    *,
    seed: int = DEFAULT_SEED,
    duration: float = 100.0,
    wind=None,
    torque_steps: Steps = TURBULENT_TORQUE_STEPS,
    controller=None,
    anti_windup: bool | None = None,
    coordinates: str = "deviation",
    wind_field: str | None = None,
    **options,
):
    """Turbulent wind with torque-reference steps (paper Fig. ``turb_testcase_3``), simulated:
    :func:`turbulent_run` (the same parameters) through :func:`wtmrc.sim.simulate`."""
    controller, wind, options = turbulent_run(
        wind_speed, seed=seed, duration=duration, wind=wind, torque_steps=torque_steps, controller=controller,
        anti_windup=anti_windup, coordinates=coordinates, wind_field=wind_field, **options)
    return simulate(controller, wind, **options)


def turbulent_family(speeds=TURBULENT_SPEEDS, **kwargs) -> dict:
    """:func:`turbulent` for each mean wind speed: ``{speed: SimulationResult}``."""
    return {float(v): turbulent(v, **kwargs) for v in speeds}


def gust_wind(wind_speed: float = 16.0, *, duration: float = 30.0, t_start: float = GUST_T_START,
              site: dict | None = None) -> WindSeries:
    """The gust scenario's hub-height wind: the IEC 61400-1 extreme operating gust, 0.05 s samples.

    ``site``: the wind model's ``wind_class``, ``category``, ``hub_height`` and ``rotor_diameter``
    (default the NREL 5 MW's: class I B, 90 m hub, 126 m rotor); :func:`gust` and the OpenFAST gust
    (:mod:`wtmrc.study.openfast_runs`) both take their wind from here.
    """
    site = _NREL_SITE if site is None else site
    return extreme_operating_gust(wind_speed, t_start=t_start, duration=duration, dt=0.05,
                                  **{k: site[k] for k in ("wind_class", "category", "hub_height", "rotor_diameter")})


#: Mean wind speeds of the production study (m/s): partial load (regions 1.5, 2, 2.5: 4 to 11.4) and
#: full load (12 to 22).
PRODUCTION_SPEEDS = (4.0, 6.0, 8.0, 10.0, 11.4, 12.0, 14.0, 18.0, 22.0)

#: The controller names of :data:`wtmrc.study.registry.CONTROLLERS` that run below rated in ``production``.
_BELOW_RATED_HINT = "mrc-envelope, pi, pi-cp, pi-rosco, pi-rosco-exact or rosco"


def _runs_below_rated(controller) -> tuple[bool, str]:
    """``(runs below rated, label)`` of anything a scenario accepts as ``controller``.

    MRC controllers (names, gain objects, a :class:`~wtmrc.control.MRCPDCController`: anything with
    ``rules``) and a PI baseline without partial-load law (``pi-fl``) do not; the other PI
    baselines, DISCON libraries (``rosco``, ``discon:LIB``) and any other controller object do.
    """
    if controller is None or isinstance(controller, str):
        name = DEFAULT_CONTROLLER if controller is None else controller
        if is_discon(name):
            return True, repr(name)
        entry = CONTROLLERS[name]
        if entry.kind == "pi":
            return entry.options.get("partial_load", True) is not False, repr(name)
        return bool(entry.options.get("envelope", False)), repr(name)
    if isinstance(controller, PIBaseline):
        return controller.partial_load is not False, "PIBaseline(partial_load=False)"
    inner = getattr(controller, "controller", controller)  # a controller on estimated measurements
    mrc = getattr(controller, "mrc", None)
    if any(getattr(c, "schedule", None) is not None for c in (controller, inner, mrc, getattr(inner, "mrc", None))):
        return True, type(controller).__name__  # rules over the whole region (a rule schedule)
    if getattr(controller, "rules", None) is not None or getattr(mrc, "rules", None) is not None or (
            inner is not controller and getattr(inner, "rules", None) is not None):
        return False, type(controller).__name__
    return True, type(controller).__name__


def _strategy_fits(aero) -> str:
    """``""`` if the NREL 5 MW's torque law below rated (:mod:`wtmrc.plant.operating_strategy`) fits this
    turbine, else why not."""
    try:
        operating_strategy(aero).transition_speed(aero.params)
    except ValueError as exc:
        return str(exc)
    return ""


def production_range(controller=None, *, turbine=None, aero=None) -> tuple[float, float]:
    """The mean wind speeds (m/s) at which ``production`` runs ``controller`` (as a scenario takes it).

    A controller that runs below rated (:data:`PRODUCTION_SPEEDS`' partial load: the PI baselines with
    a partial-load law, ``rosco``, a DISCON library, a controller object without rules): from the
    turbine's cut-in to cut-out where the table holds the operating strategy's steady state
    (:func:`wtmrc.plant.strategy_range`: 3.19 to 25 m/s for the NREL 5 MW, the table ending at
    tip-speed ratio 14.5 above 3 m/s). An MRC controller (full-load rules) or ``pi-fl``: the
    full-load region of the table, and of the MRC's rules, as :func:`turbulent` has it. For a turbine
    the NREL 5 MW's torque law does not fit (the IEA 15 MW), the full-load region for every controller.
    """
    t = None if turbine is None else load_turbine(turbine)
    aero = aero if aero is not None else (t.aero() if t is not None else default_aerodynamics(nrel5mw()))
    below, _ = _runs_below_rated(controller)
    lo, hi = full_load_range(aero)
    if below and not _strategy_fits(aero):
        return strategy_range(aero)
    rules = getattr(controller, "rules", None)
    if rules is None and (controller is None or (isinstance(controller, str) and not is_discon(controller)
                                                 and CONTROLLERS[controller].kind == "mrc")):
        rules = DEFAULT_RULES if t is None else t.rules
    if rules is not None and len(rules):
        lo, hi = max(lo, float(np.min(rules))), min(hi, float(np.max(rules)))
    return float(lo), float(hi)


def check_production_speed(controller, v: float, turbine=None, aero=None, *, scenario: str = "production") -> None:
    """``ValueError`` naming the controller, the wind speed and the range if ``production`` (or another
    ``scenario`` over the whole region: ``ramp``, a gust below rated) cannot run ``controller`` at the wind
    speed ``v`` (m/s; :func:`production_range`)."""
    lo, hi = production_range(controller, turbine=turbine, aero=aero)
    if lo <= v <= hi:
        return
    below, label = _runs_below_rated(controller)
    a = aero if aero is not None else (load_turbine(turbine).aero() if turbine is not None else
                                       default_aerodynamics(nrel5mw()))
    reason = _strategy_fits(a)
    if not below:
        what = "the full-load region" if isinstance(controller, PIBaseline) or (
            isinstance(controller, str) and CONTROLLERS[controller].kind == "pi") else "the full-load region and its rules"
        raise ValueError(
            f"controller {label} runs in full load only ({lo:g} .. {hi:g} m/s: {what}); "
            f"the {scenario} scenario at wind_speed = {v:g} m/s needs a controller that runs below rated "
            f"({_BELOW_RATED_HINT})")
    if reason:
        raise ValueError(
            f"wind_speed = {v:g} m/s: the {scenario} scenario runs this turbine in full load only ({lo:g} .. {hi:g} "
            f"m/s): the NREL 5 MW's torque law below rated does not fit it ({reason})")
    raise ValueError(f"wind_speed must lie in [{lo:g}, {hi:g}] m/s for controller {label} (cut-in to cut-out, "
                     f"where the rotor-performance table holds the operating strategy's steady state), got {v!r}")


def production_run(
    wind_speed: float = 16.0,
    *,
    seed: int = DEFAULT_SEED,
    duration: float = 600.0,
    wind=None,
    controller=None,
    anti_windup: bool | None = None,
    coordinates: str = "deviation",
    wind_field: str | None = None,
    **options,
):
    """The production scenario as a run, ``(controller, wind, options)``: an entry of
    :func:`wtmrc.sim.simulate_batch` (:func:`production` simulates it).

    The turbulent wind of :func:`turbulent_run` (the same generator, IEC class, category and hub
    height, ``seed``, ``wind`` and ``wind_field``) with **no reference steps**: rated rotor speed and
    rated torque throughout, the operator asking for all the power the wind allows. Any mean wind
    speed of :func:`production_range` (cut-in to cut-out for a controller that runs below rated; the
    full-load region for an MRC controller or ``pi-fl``, refused before any work otherwise).

    The plant starts in the operating strategy's steady state at the mean wind speed
    (:func:`wtmrc.plant.strategy_operating_point`: fine pitch and the NREL torque law below rated,
    the full-load steady state above). A PI baseline with the reference-relative fallback
    (``partial_load=True``: ``pi``, ``pi-cp``, ``pi-rosco``, ``pi-rosco-exact``) runs here with the
    strategy's law instead (``partial_load="nrel"``, :meth:`wtmrc.control.PIBaseline.with_partial_load`:
    regions 1.5, 2 and 2.5 below rated, the pitch at fine, its pitch PI above), so that its steady
    states are the strategy's, also on estimated measurements (inside its
    :class:`wtmrc.measure.EstimatedMeasurements`, the law on the measured generator speed); ``rosco`` runs
    its own torque law.

    Parameters
    ----------
    wind_speed : float
        Mean wind speed in m/s (default 16, where the default controller runs).
    seed, wind, controller, anti_windup, coordinates, **options
        As for :func:`turbulent_run`.
    wind_field : {"point", "rotor-effective"}, optional
        As for :func:`turbulent_run`, but the default is :data:`STRATEGY_WIND_FIELD` (the rotor-effective
        wind) on every turbine: on the NREL 5 MW's hub-height point series a lull takes the tip-speed ratio
        past the rotor table's 14.5 and ends most runs at 4 to 8 m/s (measured: seed 1 at 8 m/s ends at
        82 s), a limit of the point series over a 126 m rotor, not of the controllers.
    duration : float
        Simulated time in s (600: the 10-minute period of IEC 61400-12-1's averages).

    Raises
    ------
    ValueError
        For a mean wind speed outside :func:`production_range` (naming the controller, the wind speed
        and the range), and as :func:`turbulent_run`; before any wind is generated or controller built.
    """
    return _turbulent_strategy_run("production", wind_speed, seed, duration, wind, wind_field, controller,
                                   anti_windup, coordinates, options)


def _turbulent_strategy_run(scenario, wind_speed, seed, duration, wind, wind_field, controller, anti_windup,
                            coordinates, options, references_of=None):
    """A turbulent run over the whole region (``production``, ``setpoint``): the checks in the order of
    :func:`production_run`, the wind of :func:`turbulent_run`, then :func:`_strategy_run` with the references
    ``references_of(aero, mean wind speed)`` (default rated)."""
    wind_field = STRATEGY_WIND_FIELD if wind_field is None else check_wind_field(wind_field)
    setting = _Setting.start(wind_speed, duration, options)
    aero = setting.options.get("aero") or default_aerodynamics(setting.params)
    check_production_speed(controller, setting.wind_speed, setting.site["turbine"], aero, scenario=scenario)
    wind = _turbulent_series(setting, seed, wind, wind_field)
    refs = None if references_of is None else references_of(aero, setting.wind_speed)
    return _strategy_run(setting, aero, controller, wind, anti_windup, coordinates, references=refs)


def _strategy_run(setting: _Setting, aero, controller, wind, anti_windup, coordinates, *, initial_wind=None,
                  references=None):
    """The run of a scenario over the whole region (default at rated references): the plant in the operating
    strategy's steady state at ``initial_wind`` (default the setting's wind speed), a PI baseline with the
    strategy's torque law below rated (see :func:`production_run`)."""
    v0 = setting.wind_speed if initial_wind is None else initial_wind
    initial = strategy_operating_point(aero, v0) if not _strategy_fits(aero) else None
    refs = References.per_unit(setting.params) if references is None else references
    ctrl, wind, run = setting.run(controller, wind, refs, anti_windup=anti_windup,
                                  coordinates=coordinates, initial_wind=v0, initial_point=initial)
    inner = ctrl.controller if isinstance(ctrl, EstimatedMeasurements) else ctrl  # on estimated measurements too
    if isinstance(inner, PIBaseline) and inner.partial_load is True and initial is not None:
        nrel = inner.with_partial_load(PARTIAL_LOAD_NREL)
        ctrl = nrel if inner is ctrl else ctrl.with_controller(nrel)
    return ctrl, wind, run


def available_power(aero, wind_speed: float) -> float:
    """The electrical power the wind allows at ``wind_speed`` (W): the operating strategy's steady state."""
    return float(strategy_operating_point(aero, wind_speed).electrical_power)


def setpoint_references(aero, wind_speed: float, fractions: Steps = SETPOINT_FRACTIONS) -> References:
    """Rated rotor speed and a power setpoint of ``fractions`` x the power the wind allows at ``wind_speed``.

    The setpoint is the power of the two references, ``P_ref = eta_el n_G omega_r,ref T_g,ref``, as in
    full load: rated rotor speed and the torque reference ``fractions x P* / (eta_el omega_g,rated)``,
    ``P*`` the power the wind allows at ``wind_speed`` (:func:`available_power`). Above rated that is
    ``fractions x`` rated torque; below rated it is less than the strategy's torque there, because the
    strategy's speed is below rated.
    """
    p = aero.params
    share = available_power(aero, wind_speed) / (p.eta_el * p.omega_g_rated * p.T_g_rated)
    torque = Steps(fractions.initial * share, fractions.times, tuple(f * share for f in fractions.values))
    return References.per_unit(p, 1.0, torque)


def setpoint_run(
    wind_speed: float = 16.0,
    *,
    seed: int = DEFAULT_SEED,
    duration: float = SETPOINT_DURATION,
    wind=None,
    controller=None,
    anti_windup: bool | None = None,
    coordinates: str = "deviation",
    wind_field: str | None = None,
    **options,
):
    """The power-setpoint scenario as a run, ``(controller, wind, options)`` (:func:`setpoint` simulates it).

    The production scenario's turbulent wind and start (:func:`production_run`), but the operator asks
    for :data:`SETPOINT_FRACTIONS` of the power the wind allows at the mean wind speed (1.0, from 60 s
    0.6, from 120 s 1.0, from 180 s 0.6), as a torque reference (:func:`setpoint_references`). Any mean
    wind speed of :func:`production_range`; the rotor-effective wind unless ``wind_field`` says otherwise
    (:data:`STRATEGY_WIND_FIELD`, as for the production scenario).
    """
    return _turbulent_strategy_run("setpoint", wind_speed, seed, duration, wind, wind_field, controller,
                                   anti_windup, coordinates, options, setpoint_references)


def setpoint(wind_speed: float = 16.0, *, duration: float = SETPOINT_DURATION, **kwargs):
    """The power-setpoint scenario (:func:`setpoint_run`, the same parameters), simulated."""
    controller, wind, options = setpoint_run(wind_speed, duration=duration, **kwargs)
    return simulate(controller, wind, **options)


def ramp_run(
    wind_speed: float = RAMP_LOW,
    *,
    duration: float = RAMP_DURATION,
    high: float = RAMP_HIGH,
    hold: float = RAMP_HOLD,
    controller=None,
    anti_windup: bool | None = None,
    coordinates: str = "deviation",
    **options,
):
    """The wind ramp as a run, ``(controller, wind, options)`` (:func:`ramp` simulates it).

    The wind rises linearly from ``wind_speed`` to ``high`` and falls back
    (:func:`wtmrc.plant.ramp_wind`, held ``hold`` s before, between and after the ramps; with the
    defaults from 4 to 24 m/s at 0.05 m/s per s, crossing rated twice), at rated references, the
    plant starting in the operating strategy's steady state at ``wind_speed``. For a controller that
    runs below rated (:func:`production_range`: ``mrc-envelope``, the PI baselines with their
    partial-load law, ``rosco``), both ends within its range.

    Raises
    ------
    ValueError
        For ends outside the controller's range (naming both), ``high`` not above ``wind_speed``, a
        ``duration`` not above ``3 hold``; before any controller is built.
    """
    setting = _Setting.start(wind_speed, duration, options)
    aero = setting.options.get("aero") or default_aerodynamics(setting.params)
    wind = ramp_wind(setting.wind_speed, high, setting.duration, hold)
    for v in (setting.wind_speed, high):
        check_production_speed(controller, v, setting.site["turbine"], aero, scenario="ramp")
    return _strategy_run(setting, aero, controller, wind, anti_windup, coordinates)


def ramp(wind_speed: float = RAMP_LOW, *, duration: float = RAMP_DURATION, **kwargs):
    """The wind ramp (:func:`ramp_run`, the same parameters), simulated."""
    controller, wind, options = ramp_run(wind_speed, duration=duration, **kwargs)
    return simulate(controller, wind, **options)


def production(
    wind_speed: float = 16.0,
    *,
    seed: int = DEFAULT_SEED,
    duration: float = 600.0,
    wind=None,
    controller=None,
    anti_windup: bool | None = None,
    coordinates: str = "deviation",
    wind_field: str | None = None,
    **options,
):
    """The production scenario (turbulent wind from cut-in to cut-out at rated references), simulated:
    :func:`production_run` (the same parameters) through :func:`wtmrc.sim.simulate`."""
    controller, wind, options = production_run(
        wind_speed, seed=seed, duration=duration, wind=wind, controller=controller, anti_windup=anti_windup,
        coordinates=coordinates, wind_field=wind_field, **options)
    return simulate(controller, wind, **options)


def gust(
    wind_speed: float = 16.0,
    *,
    duration: float = 30.0,
    t_start: float = GUST_T_START,
    wind=None,
    controller=None,
    anti_windup: bool | None = None,
    coordinates: str = "deviation",
    **options,
):
    """IEC 61400-1 extreme operating gust (class I B, 90 m hub, 126 m rotor) at constant references.

    Parameters
    ----------
    wind_speed : float
        Hub-height wind speed before the gust, m/s (the paper: 12, 14, 16, 18). Below the full-load
        region, for a controller that runs below rated (:func:`production_range`), the plant starts
        in the operating strategy's steady state and a PI baseline runs the strategy's torque law.
    duration : float
        Simulated time in s (30).
    t_start : float
        Gust onset in s (5); the gust lasts 10.5 s.
    wind : WindSeries, optional
        Use this series instead.
    controller, anti_windup, coordinates, **options
        As for :func:`turbulent`.
    """

    setting = _Setting.start(wind_speed, duration, options)
    if wind is None:
        wind = gust_wind(setting.wind_speed, duration=setting.duration, t_start=t_start, site=setting.site)
    else:
        check_wind_series(wind)
    aero = setting.options.get("aero") or default_aerodynamics(setting.params)
    v0 = float(wind(0.0))
    if v0 < full_load_range(aero)[0] and _runs_below_rated(controller)[0]:  # below rated: the strategy's start
        ctrl, wind, run = _strategy_run(setting, aero, controller, wind, anti_windup, coordinates, initial_wind=v0)
        return simulate(ctrl, wind, **run)
    refs = References.per_unit(setting.params)
    return setting.simulate(controller, wind, refs, anti_windup=anti_windup, coordinates=coordinates)


def gust_family(speeds=GUST_SPEEDS, **kwargs) -> dict:
    """:func:`gust` for each initial wind speed: ``{speed: SimulationResult}``."""
    return {float(v): gust(v, **kwargs) for v in speeds}


def frt_references(params, fault_start: float = FRT_FAULT_START,
                   fault_duration: float = FRT_FAULT_DURATION) -> References:
    """The emulated fault's references: rated rotor speed, the torque reference 0 p.u. from ``fault_start``
    for ``fault_duration`` s, rated torque before and after (:func:`frt`, and the exported library of the
    OpenFAST fault ride through)."""
    t0 = check_positive("fault_start", fault_start, allow_zero=True)
    t1 = t0 + check_positive("fault_duration", fault_duration)
    return References.per_unit(params, 1.0, Steps(1.0, (t0, t1), (0.0, 1.0)))


def frt(
    wind_speed: float = 16.0,
    *,
    duration: float = 10.0,
    fault_start: float = FRT_FAULT_START,
    fault_duration: float = FRT_FAULT_DURATION,
    tau_T_g: float = FRT_TAU_T_G,
    fault_mode: str = "lift-limits",
    wind=None,
    controller=None,
    anti_windup: bool | None = None,
    coordinates: str = "deviation",
    grid: str = "emulation",
    voltage: VoltageProfile | None = None,
    converter: ConverterParameters | None = None,
    **options,
):
    """Fault ride through: the torque reference drops to 0 p.u. for 150 ms (or the grid voltage does).

    The reference model's torque time constant is set to ``tau_T_g`` (25 ms),
    the gains are unchanged (paper). The fault interval is declared as a
    :class:`wtmrc.sim.GridFault` with ``fault_mode``: ``"lift-limits"``
    (default; the paper's emulation: the torque is taken down through the
    reference channel, and inside the fault the torque-demand rate limit is
    lifted and the demand may go negative, the generator torque staying in
    ``[0, T_g_max]``), ``"keep-limits"`` (the turbine's limits throughout) or
    ``"remove-torque"`` (the grid removes the generator torque for the
    interval, whatever the controller does).

    With ``grid="electrical"`` the fault is the grid's instead: the grid voltage
    drops to 0 p.u. for the fault interval (or follows ``voltage``) and the
    converter model (:class:`wtmrc.sim.inputs.ElectricalGrid`) sets what torque the
    generator can deliver; the references stay at 1 p.u., the reference model is not
    changed and the controller is not told of the fault.

    Parameters
    ----------
    wind_speed : float
        Constant wind in m/s (16).
    duration : float
        Simulated time in s (10).
    fault_start, fault_duration : float
        Fault interval in s (2 s, 0.15 s).
    tau_T_g : float
        Reference-model torque time constant during the scenario, s (0.025).
    fault_mode : str
        See above.
    wind : float or WindSeries, optional
        Instead of the constant ``wind_speed``.
    controller, anti_windup, coordinates, **options
        As for :func:`turbulent`.
    grid : {"emulation", "electrical"}
        The paper's emulation through the reference channel (default) or the
        converter model on a grid voltage dip.
    voltage : VoltageProfile, optional
        With ``grid="electrical"``: the grid voltage (default
        ``VoltageProfile.dip(fault_start, fault_duration)``, 0 p.u.).
    converter : ConverterParameters, optional
        With ``grid="electrical"``: the converter (default: the turbine's,
        :meth:`~wtmrc.plant.converter.ConverterParameters.for_turbine`).
    """
    if grid not in FRT_GRIDS:
        raise ValueError(f"grid must be one of {', '.join(FRT_GRIDS)}, got {grid!r}")
    if grid == "emulation" and (voltage is not None or converter is not None):
        raise ValueError("voltage and converter apply to grid='electrical' only")
    if grid == "electrical" and fault_mode != "lift-limits":
        raise ValueError(f"fault_mode applies to grid='emulation' only (the electrical grid has no torque-limit "
                         f"treatment), got fault_mode={fault_mode!r}")
    setting = _Setting.start(wind_speed, duration, options)
    t0 = check_positive("fault_start", fault_start, allow_zero=True)
    dt_f = check_positive("fault_duration", fault_duration)
    if t0 + dt_f >= setting.duration:
        raise ValueError("the fault must end before the run: fault_start + fault_duration < duration = "
                         f"{setting.duration:g} s")
    if grid == "electrical":
        profile = VoltageProfile.dip(t0, dt_f) if voltage is None else voltage
        return setting.simulate(controller, wind, References.per_unit(setting.params), anti_windup=anti_windup,
                                coordinates=coordinates, grid=ElectricalGrid(profile, converter))
    fault = GridFault(t0, t0 + dt_f, mode=fault_mode)
    refs = frt_references(setting.params, t0, dt_f)
    return setting.simulate(controller, wind, refs, anti_windup=anti_windup, coordinates=coordinates,
                            taus={"tau_T_g": tau_T_g}, grid_faults=(fault,))


def simultaneous(
    wind_speed: float = 16.0,
    *,
    duration: float = 90.0,
    step: float = -0.1,
    t_down: float = 10.0,
    t_up: float = 50.0,
    wind=None,
    controller=None,
    anti_windup: bool | None = None,
    coordinates: str = "deviation",
    **options,
):
    """Simultaneous reference change: torque and rotor speed ``step`` p.u. at ``t_down``, back at ``t_up``.

    Parameters
    ----------
    wind_speed : float
        Constant wind in m/s (16).
    duration : float
        Simulated time in s (90).
    step : float
        Change of both references in p.u. (-0.1).
    t_down, t_up : float
        Times of the change and of the return, s (10, 50).
    wind, controller, anti_windup, coordinates, **options
        As for :func:`frt`.
    """
    setting = _Setting.start(wind_speed, duration, options)
    step = check_in_range("step", step, -0.5, 0.5)
    if not 0 <= t_down < t_up < setting.duration:
        raise ValueError(f"need 0 <= t_down < t_up < duration, got {t_down!r}, {t_up!r}, {setting.duration!r}")
    change = Steps(1.0, (t_down, t_up), (1.0 + step, 1.0))
    refs = References.per_unit(setting.params, change, change)
    return setting.simulate(controller, wind, refs, anti_windup=anti_windup, coordinates=coordinates)


def speed_increase(
    wind_speed: float = 16.0,
    *,
    duration: float = 60.0,
    speed_from: float = 0.5,
    speed_to: float = 1.0,
    t_step: float = 5.0,
    tau_omega_r: float = 10.0,
    torque: float = 1.0,
    wind=None,
    controller=None,
    anti_windup: bool | None = None,
    coordinates: str = "deviation",
    **options,
):
    """Rotor-speed increase from ``speed_from`` to ``speed_to`` p.u. at constant torque (Discussion).

    The plant starts in the steady state at ``speed_from`` p.u. rotor speed and
    ``torque`` p.u. generator torque (high pitch on the feathering flank of the
    c_Q ridge at a low tip-speed ratio); at ``t_step`` the rotor-speed reference
    steps to ``speed_to``, shaped by the reference model with ``tau_omega_r``.

    Parameters
    ----------
    wind_speed : float
        Constant wind in m/s (16).
    duration : float
        Simulated time in s (60).
    speed_from, speed_to : float
        Rotor-speed reference before / after the step, p.u. (0.5, 1.0).
    t_step : float
        Time of the step, s (5).
    tau_omega_r : float
        Reference-model rotor-speed time constant, s (10).
    torque : float
        Constant torque reference, p.u. (1.0).
    wind, controller, anti_windup, coordinates, **options
        As for :func:`frt`.
    """
    setting = _Setting.start(wind_speed, duration, options)
    a = check_in_range("speed_from", speed_from, 0.1, 1.3)
    b = check_in_range("speed_to", speed_to, 0.1, 1.3)
    tq = check_in_range("torque", torque, 0.0, 1.1)
    if not 0 <= t_step < setting.duration:
        raise ValueError(f"t_step must lie in [0, duration = {setting.duration:g}) s, got {t_step!r}")
    refs = References.per_unit(setting.params, Steps(a, (t_step,), (b,)), tq)
    return setting.simulate(controller, wind, refs, anti_windup=anti_windup, coordinates=coordinates,
                            taus={"tau_omega_r": tau_omega_r})


#: Scenario name (as on the command line) -> function.
SCENARIOS = {
    "turbulent": turbulent,
    "gust": gust,
    "frt": frt,
    "simultaneous": simultaneous,
    "speed-increase": speed_increase,
    "production": production,
    "ramp": ramp,
    "setpoint": setpoint,
}

#: Default wind speed of each scenario (m/s).
_DEFAULT_WIND = {"turbulent": 16.0, "gust": 16.0, "frt": 16.0, "simultaneous": 16.0, "speed-increase": 16.0,
                 "production": 16.0, "ramp": RAMP_LOW, "setpoint": 16.0}

#: The scenarios of turbulent wind: a seed, a wind field, a series' mean as their wind speed.
TURBULENT_SCENARIOS = ("turbulent", "production", "setpoint")


@dataclass(frozen=True)
class ScenarioOptions:
    """What :func:`run` is asked for, checked in ``__post_init__``, all before any wind is generated.

    Attributes
    ----------
    name : str
        A key of :data:`SCENARIOS`.
    wind_speed, seed, duration, wind
        As for :func:`run` (None: the scenario's own).
    options : dict
        The other keyword arguments of the scenario function.
    arguments : dict
        Derived: the keyword arguments the scenario function is called with.
    speed : float
        Derived: its first argument (mean, initial or constant wind speed, m/s).

    Raises
    ------
    ValueError
        As listed for :func:`run`; each message names the parameter, the value and what is allowed.
    TypeError
        If ``options`` is not a dict.
    """

    name: str
    wind_speed: float | None = None
    seed: int | None = None
    duration: float | None = None
    wind: WindSeries | None = None
    options: dict = field(default_factory=dict)
    arguments: dict = field(init=False, repr=False)
    speed: float = field(init=False)

    def __post_init__(self):
        if not isinstance(self.options, dict):
            raise TypeError(f"options must be a dict of keyword arguments, got {type(self.options).__name__}")
        if self.name not in SCENARIOS:
            raise ValueError(f"unknown scenario {self.name!r}; choose one of {', '.join(SCENARIOS)}")
        args = self._checked_arguments()
        func = SCENARIOS[self.name]
        run_duration = args.get("duration", inspect.signature(func).parameters["duration"].default)
        _check_steps(self.name, args, run_duration, self.wind is None)
        turbine = None if args.get("turbine") is None else load_turbine(args["turbine"])
        params = turbine.params if turbine is not None and args.get("params") is None else _params(args)
        aero = args.get("aero") or (turbine.aero() if turbine is not None else default_aerodynamics(params))
        if self.wind is not None:
            _check_series(self.wind, run_duration, params)
            args["wind"] = self.wind
        object.__setattr__(self, "arguments", args)
        object.__setattr__(self, "speed", self._checked_speed(args.get("controller"), turbine, aero))

    def _checked_arguments(self) -> dict:
        """The options with ``wind_field``, ``seed``, ``wind`` and ``duration`` checked and merged."""
        name, args = self.name, dict(self.options)
        field = args.pop("wind_field", None)  # None: the turbine's
        if field is not None:
            if check_wind_field(field) != "point" and name not in TURBULENT_SCENARIOS:
                raise ValueError(f"wind_field {field!r} applies to the turbulent scenarios only "
                                 f"({', '.join(TURBULENT_SCENARIOS)}), not to {name!r} (the gust is a rotor-wide "
                                 "event, the other scenarios have constant wind)")
            if name in TURBULENT_SCENARIOS:
                args["wind_field"] = field
        if self.seed is not None:
            if name not in TURBULENT_SCENARIOS:
                raise ValueError(f"--seed applies to the turbulent scenarios only ({', '.join(TURBULENT_SCENARIOS)}), "
                                 f"not to {name!r}")
            if self.wind is not None:
                raise ValueError("seed and a wind series exclude each other: the seed draws a turbulent wind, "
                                 "the series replaces it (--seed with --wind-file)")
            if isinstance(self.seed, bool) or not isinstance(self.seed, (int, np.integer)) or self.seed < 0:
                raise ValueError(f"seed must be a non-negative integer (numpy integers too), got {self.seed!r}")
            args["seed"] = int(self.seed)
        if self.wind is not None:
            check_wind_series(self.wind)
            if self.wind_speed is not None:
                raise ValueError("wind_speed and a wind series exclude each other: the series sets the wind "
                                 "(--wind with --wind-file)")
        if self.duration is not None:
            args["duration"] = check_positive("duration", self.duration)
        return args

    def _checked_speed(self, controller, turbine, aero) -> float:
        """The scenario's wind speed, its initial value checked against the table and the controller's rules."""
        wind, name = self.wind, self.name
        v = _DEFAULT_WIND[name] if self.wind_speed is None else self.wind_speed
        if isinstance(v, (str, bytes)) or isinstance(v, bool):
            raise TypeError(f"wind_speed must be a number in m/s, got {v!r}")
        if wind is not None and name in TURBULENT_SCENARIOS:
            v = wind.mean()
        if name in ("production", "ramp", "setpoint"):
            check_production_speed(controller, check_positive("wind_speed", v), turbine, aero, scenario=name)
            return v
        initial = float(wind(0.0)) if wind is not None and name != "turbulent" else v
        if name == "gust" and _runs_below_rated(controller)[0] and initial < full_load_range(aero)[0]:
            check_production_speed(controller, check_positive("wind_speed", initial), turbine, aero, scenario=name)
            return v
        rules = getattr(controller, "rules", None)
        if rules is None and (controller is None or (isinstance(controller, str) and controller.startswith("mrc"))):
            rules = DEFAULT_RULES if turbine is None else turbine.rules
        lo, hi = full_load_range(aero)
        if rules is not None and len(rules):
            lo, hi = max(lo, float(np.min(rules))), min(hi, float(np.max(rules)))
            where = "m/s (the full-load region of this table and the controller's rules)"
        else:
            where = "m/s (the full-load region of this table)"
        what = "the wind series' initial wind speed" if wind is not None and name != "turbulent" else (
            "the wind series' mean wind speed" if wind is not None else "wind_speed")
        check_in_range(what, initial, lo, hi, unit=where)
        return v


def _check_steps(name: str, args: dict, run_duration: float, generated_wind: bool) -> None:
    """The number of steps, the generated wind's sample step and ``output_dt`` against the duration."""
    dt = check_positive("dt", args.get("dt", inspect.signature(sim.simulate).parameters["dt"].default))
    check_size("simulation steps", math.ceil(run_duration / dt - 1e-9), MAX_SIM_STEPS,
               f"duration / dt = {run_duration:g} s / {dt:g} s")
    if generated_wind and name in ("turbulent", "production", "gust") and run_duration < 0.05:
        raise ValueError(f"duration must be at least 0.05 s (the sample step of the generated wind), "
                         f"got {run_duration!r}")
    output_dt = args.get("output_dt")
    if output_dt is not None and check_positive("output_dt", output_dt) > run_duration:
        raise ValueError(f"output_dt must not exceed duration = {run_duration:g} s, got {output_dt!r}")


def _check_series(wind: WindSeries, run_duration: float, params) -> None:
    """A wind series must cover ``[0, run_duration]`` and stay within cut-in .. cut-out there."""
    if wind.t_start > 0.0 or wind.t_end < run_duration:
        raise ValueError(
            f"the wind series covers t = {wind.t_start:g} .. {wind.t_end:g} s, the run needs 0 .. "
            f"{run_duration:g} s: give a longer series or a shorter duration"
        )
    used = wind.wind_speed[(wind.time >= 0.0) & (wind.time <= run_duration)]
    lo_w, hi_w = params.v_cut_in, params.v_cut_out
    bad = used[(used < lo_w) | (used > hi_w)]
    if bad.size:
        raise ValueError(
            f"the wind series must stay within [{lo_w:g}, {hi_w:g}] m/s (cut-in..cut-out) during the run, "
            f"got {bad[0]:g} m/s"
        )


def run(name: str, *, wind_speed: float | None = None, seed: int | None = None, duration: float | None = None,
        wind=None, **kwargs):
    """Run the scenario ``name`` (a key of :data:`SCENARIOS`).

    Parameters
    ----------
    name : str
        Scenario name.
    wind_speed : float, optional
        Mean (turbulent), initial (gust) or constant wind speed in m/s.
    seed : int, optional
        Turbulence seed (``turbulent`` and ``production`` only).
    duration : float, optional
        Simulated time in s; the scenario's default otherwise.
    wind : WindSeries, optional
        A wind series to use instead of the scenario's own.
    **kwargs
        Passed to the scenario function.

    Raises
    ------
    ValueError
        For an unknown name, a ``wind_field`` other than ``"point"`` given to a
        scenario without turbulence, a seed given to a scenario without turbulence or
        together with ``wind``, a ``wind_speed`` together with ``wind`` (the
        series decides the wind), a wind speed outside the full-load region of
        the table or the controller's rules (checked as
        :func:`wtmrc.plant.full_load_operating_points` does), a ``wind``
        series that does not cover ``[0, duration]`` or leaves ``[v_cut_in,
        v_cut_out]``, too many simulation steps
        (:data:`wtmrc._validation.MAX_SIM_STEPS`), or bad parameters; all
        before any wind is generated.
    """
    request = ScenarioOptions(name, wind_speed, seed, duration, wind, kwargs)
    return SCENARIOS[name](request.speed, **request.arguments)


# --------------------------------------------------------------------------------------
# Runs scored: the evaluation of wtmrc.study on the scenarios' runs
# --------------------------------------------------------------------------------------


def speed_increase_sweep(taus=(10.0, 20.0, 40.0), starts=(0.5, 0.7, 0.9), **kwargs) -> list[dict]:
    """:func:`speed_increase` for each reference time constant and start speed.

    Rows with ``tau_omega_r`` (s), ``speed_from`` (p.u.) and the keys of
    :func:`wtmrc.study.speed_increase_summary`.
    """
    rows = []
    for tau in taus:
        for a in starts:
            r = speed_increase(tau_omega_r=tau, speed_from=a, **kwargs)
            rows.append({"tau_omega_r": float(tau), "speed_from": float(a), **speed_increase_summary(r, kwargs.get("aero"))})
    return rows


def linear_drive_train_mode(controller=None, wind_speed: float = 16.0, params=None) -> dict:
    """:func:`wtmrc.study.linear_drive_train_mode` of ``controller`` (an MRC gain object;
    default: the book's controller, :func:`wtmrc.study.registry.gains`)."""
    return evaluation.linear_drive_train_mode(gains() if controller is None else controller,
                                              wind_speed, params)


def model_following_summary(controller=None, *, speeds=TURBULENT_SPEEDS, seed: int = DEFAULT_SEED) -> list[dict]:
    """The paper's scenarios run with ``controller`` and scored against
    :data:`wtmrc.study.MODEL_FOLLOWING_TARGETS` (:func:`wtmrc.study.model_following_scores`).

    Returns one row per quantity (turbulent: one per mean wind speed): ``scenario``,
    ``quantity``, ``unit``, ``value`` (a number, or ``(min, max)`` for the gust torque
    range), ``target`` (text) and ``met`` (bool). The rotor-speed rows are relative to the
    first reproduction (``"mrc-block-diagonal"``) on the same turbulent winds. The 12 m/s
    gust, which dips below rated wind, is reported in the gust section, not scored.
    """
    ctrl = resolve(controller)
    return evaluation.model_following_scores(
        turbulent_summary({v: turbulent(v, seed=seed, controller=ctrl) for v in speeds}),
        gust_summary({v: gust(v, controller=ctrl) for v in (14.0, 16.0, 18.0)}),
        simultaneous_summary(simultaneous(controller=ctrl)),
        frt_summary(frt(controller=ctrl, fault_mode="lift-limits")),
        speed_baseline_rows=_first_reproduction_turbulent(tuple(float(v) for v in speeds), int(seed)),
    )


@functools.lru_cache(maxsize=8)
def _first_reproduction_turbulent(speeds: tuple, seed: int) -> list[dict]:
    """:func:`turbulent_summary` of ``"mrc-block-diagonal"`` (the reference of the speed targets), once per process."""
    return turbulent_summary({v: turbulent(v, seed=seed, controller="mrc-block-diagonal") for v in speeds})
