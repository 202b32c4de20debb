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
==============================  ==========================================================================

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

import re
import tempfile
from pathlib import Path

from wtmrc.control.discon import rosco_library
from wtmrc.export.library import export_discon
from wtmrc.measure.measured import EstimatedMeasurements
from wtmrc.measure.sensors import NREL5MW_SENSORS
from wtmrc.plant.turbine import default_aerodynamics, nrel5mw, steady_state
from wtmrc.plant.turbines import load_turbine
from wtmrc.plant.wind import WindSeries, constant_wind, turbulent_wind
from wtmrc.sim.inputs import References
from wtmrc.sim.openfast import OpenFASTResult, find_openfast, run_case, turbsim_box
from wtmrc.sim.openfast_case import CaseController
from wtmrc.study.registry import build, check_controller_name, names
from wtmrc.study.scenarios import DEFAULT_SEED, TURBULENT_TORQUE_STEPS

__all__ = ["OPENFAST_SCENARIOS", "OPENFAST_CONTROLLERS", "scenario_wind", "initial_state", "case_controller",
           "openfast_run"]

#: The scenarios :func:`openfast_run` knows.
OPENFAST_SCENARIOS = ("turbulent", "turbulent-rated", "steady", "turbulent-full-field", "turbulent-full-field-rated")
#: The scenarios whose wind is a TurbSim full-field box.
_FULL_FIELD = ("turbulent-full-field", "turbulent-full-field-rated")
#: Wind samples of the scenarios (s): the turbulent scenario's.
WIND_DT = 0.05


def _controllers() -> tuple:
    return ("rosco", *names("mrc"))


#: The controllers :func:`openfast_run` knows: ``rosco`` and the registry's MRC names.
OPENFAST_CONTROLLERS = _controllers()


def _check_scenario(scenario: str) -> str:
    if scenario not in OPENFAST_SCENARIOS:
        raise ValueError(f"scenario must be one of {', '.join(OPENFAST_SCENARIOS)}, got {scenario!r}")
    return scenario


def scenario_wind(scenario: str, wind_speed: float = 16.0, *, seed: int = DEFAULT_SEED,
                  duration: float = 100.0) -> WindSeries:
    """The hub-height wind of ``scenario``: for ``turbulent`` the series :func:`wtmrc.study.scenarios.turbulent_run`
    generates for the NREL 5 MW (class I B, 90 m hub), for ``steady`` a constant ``wind_speed``
    (``turbulent-full-field`` has a box, not a series: :func:`wtmrc.sim.openfast.turbsim_box`)."""
    _check_scenario(scenario)
    if scenario in _FULL_FIELD:
        raise ValueError(f"the {scenario} scenario's wind is a TurbSim box (wtmrc.sim.openfast.turbsim_box), "
                         "not a WindSeries")
    if scenario == "steady":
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


def case_controller(name: str, folder, *, scenario: str = "turbulent") -> CaseController:
    """The DISCON controller ``name`` of :data:`OPENFAST_CONTROLLERS`, its files written into ``folder``.

    ``rosco``: ROSCO's library and a copy of the NREL 5 MW's ``DISCON.IN`` (``LoggingLevel 0``) with its
    performance table. An MRC name: ``wtmrc export-discon``'s library and parameter file, with the torque
    steps of the turbulent scenario in its references for ``turbulent`` and ``turbulent-full-field``
    (constant rated references for ``turbulent-rated``, ``turbulent-full-field-rated`` and ``steady``).
    """
    _check_scenario(scenario)
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    if name == "rosco":
        return _rosco(folder)
    check_controller_name(name, "mrc")
    turbine = load_turbine("nrel5mw")
    params, aero = turbine.params, turbine.aero()
    stepped = scenario in ("turbulent", "turbulent-full-field")
    refs = References.per_unit(params, 1.0, TURBULENT_TORQUE_STEPS) if stepped else None
    wrapper = EstimatedMeasurements(build(name, turbine), NREL5MW_SENSORS, seed=0, params=params, aero=aero,
                                    record=False)
    files = export_discon(wrapper, folder, references=refs,
                          title=f"controller {name}, turbine nrel5mw, references {scenario}")
    return CaseController(name, files["library"], files["parameters"])


def openfast_run(scenario: str, controller: str, *, wind_speed: float = 16.0, seed: int = DEFAULT_SEED,
                 duration: float = 100.0, folder=None, **options) -> OpenFASTResult:
    """Run ``scenario`` with ``controller`` on OpenFAST's NREL 5 MW (cached on disk by its inputs).

    Parameters
    ----------
    scenario : str
        One of :data:`OPENFAST_SCENARIOS`.
    controller : str
        ``"rosco"`` or an MRC name (``"mrc-2dof"``).
    wind_speed : float
        Mean (turbulent) or constant (steady) wind speed, m/s, in the full-load region.
    seed : int
        Seed of the turbulence (the same series as :func:`wtmrc.study.scenarios.turbulent`).
    duration : float
        Simulated time, s.
    folder : path, optional
        Keep the case there (default: a scratch folder; see :func:`wtmrc.sim.openfast.run_case`).
    **options
        ``dt``, ``controller_dt``, ``output_dt``, ``executable`` of :func:`wtmrc.sim.openfast.run_case`.

    Returns
    -------
    wtmrc.sim.openfast.OpenFASTResult
    """
    _check_scenario(scenario)
    if controller != "rosco":
        check_controller_name(controller, "mrc")
    rotor_speed, pitch = initial_state(wind_speed)
    options.setdefault("executable", find_openfast())  # before the controller is built or exported
    if scenario in _FULL_FIELD:
        wind = turbsim_box(wind_speed, seed=seed, duration=duration)
    else:
        wind = scenario_wind(scenario, wind_speed, seed=seed, duration=duration)
    with tempfile.TemporaryDirectory(prefix="wtmrc-openfast-controller-") as tmp:
        ctl = case_controller(controller, tmp, scenario=scenario)
        return run_case(wind, ctl, duration=duration, rotor_speed=rotor_speed, pitch=pitch, folder=folder, **options)
