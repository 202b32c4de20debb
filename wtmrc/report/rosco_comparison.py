"""The computations of the chapter "Against NREL's ROSCO" (``book/rosco.md``).

NREL's compiled ROSCO (PyPI ``rosco`` 2.10.6, its ``libdiscon.so`` with the
turbine's shipped ``DISCON.IN``) runs in wtmrc's simulator through the DISCON
interface (:class:`wtmrc.control.discon.DisconController`), on the same plant,
limits and wind as every other controller:

- :func:`rosco_settings_rows` reads what the shipped ``DISCON.IN`` switches on;
- :func:`rosco_steady_rows` runs ROSCO in constant wind against the turbine's
  operating points;
- :func:`rosco_schedule_rows` compares the pitch gain schedules (ROSCO's own
  tuning rule in wtmrc, ``pi-rosco``'s) with the shipped one;
- :func:`rosco_paired_runs` runs one turbulent wind under each controller;
- :func:`rosco_monte_carlo` is the chapter's paired campaign, at rated torque
  (ROSCO has no torque-reference input);
- :func:`rosco_wind_field_rows` runs ROSCO on the IEA 15 MW with the hub-height point wind and
  with the rotor-effective wind, and counts the runs that end early;
- :func:`exported_library_check` exports ``mrc-2dof`` as a DISCON library
  (:mod:`wtmrc.export`) and runs it in the same campaign harness beside the
  Python controller it came from.
"""

from __future__ import annotations

import math
import tempfile
import time

from wtmrc.control.discon_schedule import (
    read_discon_gain_schedule,
    read_discon_settings,
    schedule_agreement,
    shipped_discon,
)
from wtmrc.control.pi_tuning import rosco_turbine_schedule, tune_pitch_pi
from wtmrc.export.library import export_discon
from wtmrc.plant.turbines import load_turbine
from wtmrc.plant.wind import WIND_FIELDS
from wtmrc.sim.simulator import operating_point, simulate
from wtmrc.study.measured_runs import with_measurements
from wtmrc.study.montecarlo import monte_carlo
from wtmrc.study.registry import build
from wtmrc.study.runlog import SUMMARY_METRICS
from wtmrc.study.scenarios import turbulent, turbulent_torque_steps

__all__ = [
    "ROSCO_SETTINGS",
    "ROSCO_STEADY_SPEEDS",
    "ROSCO_SEEDS",
    "ROSCO_CONTROLLERS",
    "ESTIMATED_CONTROLLERS",
    "EXPORT_SEEDS",
    "NO_SETTLING",
    "rosco_settings_rows",
    "rosco_steady_rows",
    "rosco_schedule_rows",
    "rosco_paired_runs",
    "rosco_monte_carlo",
    "WIND_FIELD_SEEDS",
    "rosco_wind_field_rows",
    "exported_library_check",
]

#: The switches of a ROSCO ``DISCON.IN`` that decide what runs in full load and around rated.
ROSCO_SETTINGS = ("VS_ControlMode", "VS_ConstPower", "PC_ControlMode", "SS_Mode", "PS_Mode", "WE_Mode",
                  "PRC_Mode", "Fl_Mode", "TD_Mode", "IPC_ControlMode")
#: Constant wind speeds of the steady-state check, m/s.
ROSCO_STEADY_SPEEDS = (13.0, 16.0, 20.0)
#: Turbulence seeds per mean wind speed of the chapter's campaign.
ROSCO_SEEDS = 50
#: The controllers of the chapter's campaign: the book's MRC, ROSCO, and the re-implemented PI.
ROSCO_CONTROLLERS = ("mrc-2dof", "rosco", "pi-rosco")
#: The controllers of the campaign on estimated measurements: the book's MRC and ROSCO.
ESTIMATED_CONTROLLERS = ROSCO_CONTROLLERS[:2]
#: Seeds per mean wind speed of the IEA 15 MW wind-field check.
WIND_FIELD_SEEDS = 20
#: Seeds per mean wind speed of the exported library's check.
EXPORT_SEEDS = 10
#: What an empty torque-settling cell of the chapter's campaigns means.
NO_SETTLING = "no value: no run's torque settles within 2 % (at rated torque there is no reference step)"


def rosco_settings_rows(turbine="nrel5mw", names=ROSCO_SETTINGS) -> list[dict]:
    """``name``, ``value``, ``meaning`` of the switches ``names`` in the turbine's ``DISCON.IN``."""
    t = load_turbine(turbine)
    return read_discon_settings(t.discon, names)


def rosco_steady_rows(turbine="nrel5mw", wind_speeds=ROSCO_STEADY_SPEEDS, *, duration: float = 60.0) -> list[dict]:
    """ROSCO in constant wind: where it settles, against the turbine's operating point.

    Returns
    -------
    list of dict
        Per wind speed (m/s): ``generator_speed_rpm``, ``generator_torque_knm``, ``power_mw``
        (electrical) and ``pitch_deg`` at the end of ``duration`` s; ``pitch_op_deg``, the pitch of
        the turbine's steady state at rated speed and torque (:func:`wtmrc.plant.turbine.operating_point`),
        ``pitch_error_deg`` the difference; ``pitch_range_deg`` the pitch's peak-to-peak over the
        run (0: a bumpless start and no drift).
    """
    t = load_turbine(turbine)
    rows = []
    for v in wind_speeds:
        r = simulate(build("rosco", t), float(v), duration=duration, **t.simulation_options())
        op = operating_point(t.aero(), float(v))
        rows.append({"wind_speed": float(v), "generator_speed_rpm": r.generator_speed[-1] * 30.0 / math.pi,
                     "generator_torque_knm": r.generator_torque[-1] / 1e3, "power_mw": r.electrical_power[-1] / 1e6,
                     "pitch_deg": r.pitch_deg[-1], "pitch_op_deg": math.degrees(op.pitch),
                     "pitch_error_deg": r.pitch_deg[-1] - math.degrees(op.pitch),
                     "pitch_range_deg": float(r.pitch_deg.max() - r.pitch_deg.min()), "diverged": r.diverged})
    return rows


def rosco_schedule_rows(turbine="nrel5mw") -> list[dict]:
    """How close two pitch gain schedules come to the turbine's shipped ROSCO one.

    ``"ROSCO's rule"``: :func:`wtmrc.control.tune_pitch_pi` with ``schedule="rosco"`` and the
    turbine's constant-power setting; ``"pi-rosco"``: the re-implemented PI's schedule (ROSCO's
    linear fit on the constant-torque plant). Each row holds :func:`schedule_agreement`'s keys
    (largest relative differences of K_P and K_I, largest pitch difference in rad).
    """
    t = load_turbine(turbine)
    reference = read_discon_gain_schedule(shipped_discon(turbine))
    schedules = {
        "ROSCO's rule": rosco_turbine_schedule(t),
        "pi-rosco": tune_pitch_pi(t.params, t.aero(), fit="linear", allow_positive_kp=True, **t.baseline),
    }
    return [{"schedule": name, **schedule_agreement(s, reference)} for name, s in schedules.items()]


def rosco_paired_runs(wind_speed: float = 16.0, seed: int = 1, *, controllers=ROSCO_CONTROLLERS,
                      duration: float = 100.0) -> dict:
    """``{name: SimulationResult}``: the turbulent scenario at rated torque under each controller."""
    steps = turbulent_torque_steps("rated")
    return {name: turbulent(wind_speed, seed=seed, duration=duration, torque_steps=steps, controller=name)
            for name in controllers}


def rosco_monte_carlo(seeds=ROSCO_SEEDS, *, controllers=ROSCO_CONTROLLERS, measurements: str = "ideal",
                      **options):
    """The chapter's paired campaign at rated torque (:func:`wtmrc.study.monte_carlo`, no progress bar)."""
    return monte_carlo(seeds, controllers=controllers, measurements=measurements, torque_reference="rated",
                       progress=False, **options)


def rosco_wind_field_rows(turbine="iea15mw", seeds=WIND_FIELD_SEEDS, *, wind_fields=WIND_FIELDS, **options):
    """ROSCO on ``turbine`` with each wind field: how many turbulent runs end early, and why.

    One campaign per field (:func:`rosco_monte_carlo`'s settings, ``rosco`` only, seeds 1 to
    ``seeds`` at each of the campaign's wind speeds). Returns one row per field and mean wind
    speed: ``wind_field`` and the keys of
    :meth:`wtmrc.study.MonteCarloResult.ended_early_rows` but ``controller``.
    """
    rows = []
    for field in wind_fields:
        mc = rosco_monte_carlo(seeds, controllers=("rosco",), turbine=turbine, wind_field=field, **options)
        rows += [{"wind_field": field, **{k: x for k, x in r.items() if k != "controller"}} for r in mc.ended_early_rows()]
    return rows


def exported_library_check(seeds=EXPORT_SEEDS, *, controller: str = "mrc-2dof", **options) -> dict:
    """Export ``controller`` as a DISCON library and run it beside the Python controller, on sensors.

    The library (:func:`wtmrc.export.library.export_discon`, rated references) is written to a
    temporary folder, removed afterwards, and run by the campaign as ``discon:LIB:INFILE`` with
    estimated measurements, beside ``controller`` on the same sensors, winds and seeds.

    Returns
    -------
    dict
        ``export_seconds`` (writing and compiling); ``campaign`` (the
        :class:`~wtmrc.study.MonteCarloResult`; the library's runs under the name ``"exported"``
        in ``names``); ``names`` (``{"python": controller, "exported": the discon spec}``);
        ``max_relative_difference``: per summary metric, the largest ``|exported / python - 1|``
        over the runs (0 where both are 0; runs where neither defines it left out, NaN if no run does).
    """
    wrapped = with_measurements(controller, "estimated", seed=1)
    with tempfile.TemporaryDirectory(prefix="wtmrc-exported-") as folder:
        t0 = time.perf_counter()
        files = export_discon(wrapped, folder, title=f"{controller}, rated references")
        seconds = time.perf_counter() - t0
        spec = f"discon:{files['library']}:{files['parameters']}"
        mc = monte_carlo(seeds, controllers=(controller, spec), measurements="estimated", torque_reference="rated",
                         progress=False, **options)
    runs = {(r.controller, r.wind_speed, r.seed): r for r in mc.runs}
    worst = {}
    for m in SUMMARY_METRICS:
        diffs = []
        for (name, v, s), a in runs.items():
            if name != controller:
                continue
            x, y = a.metrics[m], runs[(spec, v, s)].metrics[m]
            if math.isnan(x) and math.isnan(y):  # neither defined (no settling within 2 %)
                continue
            diffs.append(0.0 if x == y else abs(y / x - 1.0) if x else math.inf)
        worst[m] = max(diffs, default=math.nan)
    return {"export_seconds": seconds, "campaign": mc, "names": {"python": controller, "exported": spec},
            "max_relative_difference": worst}
