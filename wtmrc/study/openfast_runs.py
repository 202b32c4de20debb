"""The book's scenarios and controllers on OpenFAST's NREL 5 MW (:mod:`wtmrc.sim.openfast`).

==============================  ==========================================================================
scenario                        what
==============================  ==========================================================================
``turbulent``                   the hub-height series of :func:`wtmrc.study.scenarios.turbulent_run` (IEC
                                NTM class I B, Kaimal, 0.05 s samples, the same seed gives the same
                                series), uniform over the rotor; the MRC library carries the scenario's
                                torque-reference steps
``turbulent-rated``             the ``turbulent`` scenario's wind, constant rated references (as ROSCO,
                                which has no torque-reference input, always runs: the paired comparison)
``steady``                      a constant wind; constant rated references
``turbulent-full-field``        a TurbSim full-field box of the same mean speed, IEC class B normal
                                turbulence and seed (another generator: another realisation than
                                ``turbulent``'s), 15 x 15 points over 145 m
                                (:func:`wtmrc.sim.openfast.turbsim_box`, cached), the turbulent
                                scenario's references
``turbulent-full-field-rated``  the ``turbulent-full-field`` box at constant rated references (the paired
                                comparison with ROSCO on the full-field wind)
``gust``                        the hub-height extreme operating gust of :func:`wtmrc.study.scenarios.gust`
                                (:func:`wtmrc.study.scenarios.gust_wind`: IEC class I B, 90 m hub, 126 m
                                rotor, onset 5 s, 0.05 s samples), uniform over the rotor; constant
                                rated references
``frt``                         the paper's fault ride through as :func:`wtmrc.study.scenarios.frt`
                                emulates it (MRC only): a constant wind, the torque reference 0 p.u. for
                                150 ms from 2 s, the reference model's ``tau_T_g`` 25 ms, and inside the
                                fault the library's torque-demand rate limit lifted
                                (:class:`wtmrc.export.parameters.FaultInterval`); the demand stays in
                                ``[0, T_g_max]`` there, because ServoDyn applies it as the generator
                                torque (the 3-DOF plant keeps its torque state, behind the actuator lag,
                                in that range, and lets the demand itself go negative)
``frt-remove-torque``           a constant wind; the grid removes the generator torque for the same
                                150 ms (:func:`wtmrc.sim.openfast_shim.torque_removal`: record 47 is 0
                                there whatever the controller demands), both controllers; the MRC
                                library carries the ``frt`` scenario's references, ``tau_T_g`` and lifted
                                limits (the demand unclipped, as :func:`wtmrc.study.scenarios.frt` with
                                ``fault_mode="remove-torque"`` lifts them)
==============================  ==========================================================================

The default durations are the 3-DOF scenarios': 100 s, 30 s for ``gust``
(:func:`wtmrc.study.scenarios.gust`), 10 s for the fault ride throughs
(:func:`wtmrc.study.scenarios.frt`).

Controllers (:data:`OPENFAST_CONTROLLERS`), both as Bladed-style DISCON libraries that ServoDyn
loads every 0.01 s:

* ``rosco``: NREL's compiled ROSCO 2.10.6 (the ``rosco`` wheel's ``libdiscon.so``) with the NREL 5 MW's
  ``DISCON.IN`` shipped in ``wtmrc/data`` (``LoggingLevel 0``) and its Cp/Ct/Cq table beside it;
* an MRC name (``mrc-2dof``, ...): the library ``wtmrc export-discon`` builds (the MRC PDC law on its
  drive-train observer, the estimators of :class:`wtmrc.measure.EstimatedMeasurements`), exported into a
  temporary folder.

The plant starts at the mean wind's full-load steady state of wtmrc's own model (rated rotor speed and
the table's pitch), as :func:`wtmrc.study.scenarios.turbulent_run` does.
"""

from __future__ import annotations

import inspect
import re
import tempfile
from pathlib import Path

from wtmrc._validation import check_positive
from wtmrc.control.discon import rosco_library
from wtmrc.export.library import export_discon
from wtmrc.export.parameters import FaultInterval
from wtmrc.measure.measured import EstimatedMeasurements
from wtmrc.measure.sensors import NREL5MW_SENSORS
from wtmrc.plant.turbine import default_aerodynamics, nrel5mw, steady_state
from wtmrc.plant.turbines import load_turbine
from wtmrc.plant.wind import WindSeries, constant_wind, turbulent_wind
from wtmrc.sim.inputs import References
from wtmrc.sim.openfast import OpenFASTResult, find_openfast, run_case, turbsim_box
from wtmrc.sim.openfast_case import CaseController
from wtmrc.sim.openfast_shim import torque_removal
from wtmrc.study.registry import build, check_controller_name, is_envelope, names
from wtmrc.study.scenarios import (
    DEFAULT_SEED,
    FRT_FAULT_DURATION,
    FRT_FAULT_START,
    FRT_TAU_T_G,
    TURBULENT_TORQUE_STEPS,
    frt,
    frt_references,
    gust,
    gust_wind,
)

__all__ = ["OPENFAST_SCENARIOS", "OPENFAST_CONTROLLERS", "EVENT_SCENARIOS", "FRT_SCENARIOS", "SEEDED_SCENARIOS",
           "default_duration", "check_combination", "fault_interval", "scenario_wind", "initial_state",
           "case_controller", "openfast_run"]

#: The scenarios :func:`openfast_run` knows.
OPENFAST_SCENARIOS = ("turbulent", "turbulent-rated", "steady", "turbulent-full-field", "turbulent-full-field-rated",
                      "gust", "frt", "frt-remove-torque")
#: The scenarios whose wind is a TurbSim full-field box.
_FULL_FIELD = ("turbulent-full-field", "turbulent-full-field-rated")
#: The event scenarios (their default durations are the 3-DOF scenarios').
EVENT_SCENARIOS = ("gust", "frt", "frt-remove-torque")
#: The fault ride throughs.
FRT_SCENARIOS = ("frt", "frt-remove-torque")
#: The scenarios whose wind a seed draws.
SEEDED_SCENARIOS = ("turbulent", "turbulent-rated", "turbulent-full-field", "turbulent-full-field-rated")
#: Wind samples of the scenarios (s): the turbulent scenario's.
WIND_DT = 0.05
#: Simulated time of the scenarios without an event, s.
DEFAULT_DURATION = 100.0


def default_duration(scenario: str, fault_start: float | None = None) -> float:
    """The scenario's default simulated time, s: :func:`wtmrc.study.scenarios.gust`'s and
    :func:`~wtmrc.study.scenarios.frt`'s for the events (for a fault later than the default 2 s, as much
    longer), ``DEFAULT_DURATION`` (100 s) otherwise."""
    _check_scenario(scenario)
    if scenario == "gust":
        return float(inspect.signature(gust).parameters["duration"].default)
    if scenario in FRT_SCENARIOS:
        shift = 0.0 if fault_start is None else fault_interval(fault_start)[0] - FRT_FAULT_START
        return float(inspect.signature(frt).parameters["duration"].default) + shift
    return DEFAULT_DURATION


def fault_interval(fault_start: float | None = None) -> tuple[float, float]:
    """``(start, end)`` of the fault ride throughs' fault, s: :func:`wtmrc.study.scenarios.frt`'s 150 ms from
    ``fault_start`` (default its 2 s)."""
    start = FRT_FAULT_START if fault_start is None else check_positive("fault_start", fault_start)
    return start, start + FRT_FAULT_DURATION


def check_combination(scenario: str, controller: str) -> None:
    """Refuse, before any work, a scenario or controller :func:`openfast_run` does not know, and ROSCO on ``frt``.

    Raises
    ------
    ValueError
        Naming the scenario or controller and what is allowed.
    """
    _check_scenario(scenario)
    if controller == "rosco":
        if scenario == "frt":
            raise ValueError("the frt scenario emulates the fault through the torque reference, and ROSCO has no "
                             "torque-reference input: run ROSCO on frt-remove-torque (the grid removes the torque)")
        return
    check_controller_name(controller, "mrc")
    if is_envelope(controller):
        raise ValueError(f"controller {controller!r} runs on the package's own plant only: the exported DISCON "
                         "library does not carry its rule schedule")


def _controllers() -> tuple:
    return ("rosco", *(n for n in names("mrc") if not is_envelope(n)))


#: The controllers :func:`openfast_run` knows: ``rosco`` and the registry's MRC names.
OPENFAST_CONTROLLERS = _controllers()


def _check_scenario(scenario: str) -> str:
    if scenario not in OPENFAST_SCENARIOS:
        raise ValueError(f"scenario must be one of {', '.join(OPENFAST_SCENARIOS)}, got {scenario!r}")
    return scenario


def scenario_wind(scenario: str, wind_speed: float = 16.0, *, seed: int = DEFAULT_SEED,
                  duration: float | None = None) -> WindSeries:
    """The hub-height wind of ``scenario``: for ``turbulent`` the series :func:`wtmrc.study.scenarios.turbulent_run`
    generates for the NREL 5 MW (class I B, 90 m hub), for ``gust`` :func:`wtmrc.study.scenarios.gust_wind`
    (the gust scenario's), for ``steady`` and the fault ride throughs a constant ``wind_speed``
    (``turbulent-full-field`` has a box, not a series: :func:`wtmrc.sim.openfast.turbsim_box`);
    ``duration`` default :func:`default_duration`."""
    _check_scenario(scenario)
    if scenario in _FULL_FIELD:
        raise ValueError(f"the {scenario} scenario's wind is a TurbSim box (wtmrc.sim.openfast.turbsim_box), "
                         "not a WindSeries")
    duration = default_duration(scenario) if duration is None else duration
    if scenario == "gust":
        return gust_wind(wind_speed, duration=duration)
    if scenario == "steady" or scenario in FRT_SCENARIOS:
        return constant_wind(wind_speed, duration, WIND_DT)
    return turbulent_wind(wind_speed, duration, WIND_DT, seed=seed, category="B", hub_height=90.0)


def initial_state(wind_speed: float) -> tuple[float, float]:
    """``(rotor_speed [rad/s], pitch [rad])`` of wtmrc's full-load steady state at ``wind_speed``."""
    op = steady_state(default_aerodynamics(nrel5mw()), wind_speed)
    return float(op.rotor_speed), float(op.pitch)


def _rosco(folder: Path) -> CaseController:
    turbine = load_turbine("nrel5mw")
    text = Path(turbine.discon).read_text(encoding="latin-1")
    quiet, count = re.subn(r"(?m)^(\s*)\d+(\s+!\s*LoggingLevel\b)", r"\g<1>0\g<2>", text)
    if count != 1:
        raise ValueError(f"{turbine.discon} has no line 'N ! LoggingLevel'")
    infile = folder / "DISCON.IN"
    infile.write_text(quiet, encoding="latin-1")
    table = Path(turbine.table)
    performance = re.search(r'(?m)^\s*"([^"]*)"\s+!\s*PerfFileName\b', quiet)
    if performance is None or Path(performance.group(1)).name != performance.group(1):
        raise ValueError(f"{turbine.discon}: PerfFileName is not a plain file name beside it")
    copy = folder / performance.group(1)
    copy.write_bytes(table.read_bytes())
    return CaseController("rosco", rosco_library(), infile, (copy,), copy_library=False)


def case_controller(name: str, folder, *, scenario: str = "turbulent", fault_start: float | None = None
                    ) -> CaseController:
    """The DISCON controller ``name`` of :data:`OPENFAST_CONTROLLERS`, its files written into ``folder``.

    ``rosco``: ROSCO's library and a copy of the NREL 5 MW's ``DISCON.IN`` (``LoggingLevel 0``) with its
    performance table. An MRC name: ``wtmrc export-discon``'s library and parameter file, with the torque
    steps of the turbulent scenario in its references for ``turbulent`` and ``turbulent-full-field``
    (constant rated references for ``turbulent-rated``, ``turbulent-full-field-rated``, ``steady`` and
    ``gust``); for the fault ride
    throughs the ``frt`` scenario's references (torque 0 p.u. in the fault), ``tau_T_g`` and the fault
    interval (module docstring), the fault from ``fault_start`` (default 2 s). For ``frt-remove-torque``
    the controller stands behind the torque shim (:func:`wtmrc.sim.openfast_shim.torque_removal`).

    Raises
    ------
    ValueError
        As :func:`check_combination`.
    """
    check_combination(scenario, name)
    start, end = fault_interval(fault_start)
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    if name == "rosco":
        ctl = _rosco(folder)
    else:
        turbine = load_turbine("nrel5mw")
        params, aero = turbine.params, turbine.aero()
        options = {}
        if scenario in ("turbulent", "turbulent-full-field"):
            options["references"] = References.per_unit(params, 1.0, TURBULENT_TORQUE_STEPS)
        elif scenario in FRT_SCENARIOS:
            options = {"references": frt_references(params, start), "tau_T_g": FRT_TAU_T_G,
                       "fault": FaultInterval(start, end, clip_demand=scenario == "frt")}
        wrapper = EstimatedMeasurements(build(name, turbine), NREL5MW_SENSORS, seed=0, params=params, aero=aero,
                                        record=False)
        files = export_discon(wrapper, folder, title=f"controller {name}, turbine nrel5mw, references {scenario}",
                              **options)
        ctl = CaseController(name, files["library"], files["parameters"])
    if scenario == "frt-remove-torque":
        return torque_removal(ctl, start, end, folder / "shim")
    return ctl


def openfast_run(scenario: str, controller: str, *, wind_speed: float = 16.0, seed: int = DEFAULT_SEED,
                 duration: float | None = None, fault_start: float | None = None, folder=None,
                 **options) -> OpenFASTResult:
    """Run ``scenario`` with ``controller`` on OpenFAST's NREL 5 MW (cached on disk by its inputs).

    Parameters
    ----------
    scenario : str
        One of :data:`OPENFAST_SCENARIOS` (module docstring).
    controller : str
        ``"rosco"`` or an MRC name (``"mrc-2dof"``); ``frt`` refuses ``"rosco"`` (:func:`check_combination`).
    wind_speed : float
        Mean (turbulent), initial (gust) or constant wind speed, m/s, in the full-load region.
    seed : int
        Seed of the turbulence (the same series as :func:`wtmrc.study.scenarios.turbulent`).
    duration : float, optional
        Simulated time, s (default :func:`default_duration`).
    fault_start : float, optional
        The fault ride throughs only: the fault's start, s (default :func:`wtmrc.study.scenarios.frt`'s 2 s,
        which on OpenFAST lies inside the start-up transient of the shaft's torsion: ElastoDyn starts the
        drive train untwisted, at zero shaft torque).
    folder : path, optional
        Keep the case there (default: a scratch folder; see :func:`wtmrc.sim.openfast.run_case`).
    **options
        ``dt``, ``controller_dt``, ``output_dt``, ``executable`` of :func:`wtmrc.sim.openfast.run_case`.

    Returns
    -------
    wtmrc.sim.openfast.OpenFASTResult
    """
    check_combination(scenario, controller)
    if fault_start is not None and scenario not in FRT_SCENARIOS:
        raise ValueError(f"fault_start applies to {' and '.join(FRT_SCENARIOS)} only, not to {scenario!r}")
    end = fault_interval(fault_start)[1]
    duration = default_duration(scenario, fault_start) if duration is None else duration
    if scenario in FRT_SCENARIOS and not end < duration:
        raise ValueError(f"duration must exceed the fault's end, {end:g} s, got {duration!r}")
    rotor_speed, pitch = initial_state(wind_speed)
    options.setdefault("executable", find_openfast())  # before the controller is built or exported
    if scenario in _FULL_FIELD:
        wind = turbsim_box(wind_speed, seed=seed, duration=duration)
    else:
        wind = scenario_wind(scenario, wind_speed, seed=seed, duration=duration)
    with tempfile.TemporaryDirectory(prefix="wtmrc-openfast-controller-") as tmp:
        ctl = case_controller(controller, tmp, scenario=scenario, fault_start=fault_start)
        return run_case(wind, ctl, duration=duration, rotor_speed=rotor_speed, pitch=pitch, folder=folder, **options)
