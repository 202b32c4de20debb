"""Nonlinear closed-loop simulation: 3-DOF drive train + torque actuator + a controller.

Plant
-----
The elastic drive train with the generator-torque actuator,
:class:`wtmrc.plant.DriveTrainActuatorModel` (state ``[omega_r, omega_g,
delta_theta, T_g]``, input ``[beta, T_g_d]``, the turbine's
``tau_T_g_act``, 0.3 s for the NREL 5 MW), through the same right-hand side,
:func:`wtmrc.plant.plant_rhs`, with
the aerodynamic torque ``T_r = rho/2 pi R^3 v^2 c_Q(lambda, beta)`` of the
rotor-performance table. Around it the simulation adds what the paper's
simulation has and the linear design does not:

* premise ``z``: the wind speed through a first-order filter,
  ``dz/dt = (v - z) / tau_z``, ``tau_z = 2 s`` (the paper's emulated wind
  observer);
* pitch: the command is saturated to ``[beta_min, beta_max]`` (``beta_min``
  of :class:`~wtmrc.plant.TurbineParameters`, 0 deg) and rate limited to
  ``beta_rate_max`` (8 deg/s);
* generator torque: the demand is rate limited to ``T_g_rate_max``
  (15 kN m/s) and saturated to ``[0, T_g_max]`` in normal operation; see
  "Grid faults" below.

Controller protocol
-------------------
Any object that fulfils :class:`Controller` can be simulated: the paper's MRC
PDC controller through :class:`MRCPDCController`, a gain-scheduled PI baseline,
or a user's own.

Kernel and batches
------------------
:func:`simulate_batch` integrates several runs in one call of the kernel and
:func:`simulate` is a batch of one. The loop, RK4, the c_Q lookup, the limits and faults and the
built-in controllers (:class:`MRCPDCController`, :class:`wtmrc.control.PIBaseline`)
are one kernel source, :mod:`wtmrc.sim.kernel`, compiled with numba: a batch on one
thread, or on several Python threads, runs the library that numba's ahead-of-time
compiler builds from it (:mod:`wtmrc.sim.aot`: about 25 s once after an install, then
loaded without numba). Any other controller runs through the Python twin of the same
loop, calling its methods.

References
----------
The reference signal ``w = [omega_r_ref, T_g_ref]`` (rad/s, N m) is piecewise
constant, :class:`References`; the MRC controller's reference model turns it
into the smooth ``y_r`` that the plant output tracks.

Grid faults
-----------
The turbine table's torque rate limit (15 kN m/s) forbids reaching 0 p.u.
within the paper's 150 ms fault (it allows 0.05 p.u. in 150 ms), yet the paper's
fault ride through does: a grid fault removes the torque electrically, it is
not a torque command the converter ramps. A scenario therefore declares
:class:`GridFault` intervals, with one of three treatments:

``"lift-limits"`` (default, the paper's emulation through the reference channel)
    inside the interval the torque demand's rate limit and range are lifted: the
    demand may take any value (the 0.3 s actuator lag stands for the converter's
    current loop, which a grid fault does not hold to the mechanical rate limit; to
    make that lag follow a 25 ms reference exactly, the model-matching feedforward
    overdrives it by ``tau_act / tau_T_g = 12`` at the fault's start, and the Results
    chapter reports the demand); the generator torque itself stays within
    ``[0, T_g_max]`` (no motoring);
``"keep-limits"``
    the turbine's limits apply throughout (to show their effect);
``"remove-torque"``
    the grid removes the torque: the generator torque is 0 during the
    interval whatever the controller demands (limits on the demand lifted as
    for ``"lift-limits"``); after it the actuator follows the demand from 0.

Outside the intervals the turbine's limits apply.

The electrical grid
-------------------
``grid=ElectricalGrid(voltage, converter)`` (:class:`wtmrc.sim.inputs.ElectricalGrid`)
replaces the emulation by the converter model of :mod:`wtmrc.plant.converter` for
the whole run: the grid is a voltage source with a profile
(:class:`~wtmrc.sim.inputs.VoltageProfile`), the torque state ``T_g`` becomes the
generator-side converter's torque set point (the controller's demand through the
turbine's rate limit, range and actuator lag, as in normal operation; the
controller sees it), and the drive train feels the torque that converter delivers,
limited by its current loop and by the DC link when the grid cannot take the power
and the chopper cannot burn it. The converter runs its own sub-steps (at most
2 ms) inside each step with the generator speed and set point held; the drive train
gets the step's mean converter torque. It is a treatment of its own, not a
:class:`GridFault` mode, because it acts through the whole run (its states, losses
and DC link), not only inside an interval; the two exclude each other. The result
then has the columns :data:`ELECTRICAL_COLUMNS` besides :data:`COLUMNS`, and its
``generator_torque`` and ``electrical_power`` are the converter's.
"""

from __future__ import annotations

import contextlib
import logging
import math
import os
from concurrent.futures import ThreadPoolExecutor
from typing import Sequence

import numpy as np

from wtmrc._io import write_columns
from wtmrc._validation import (
    MAX_SIM_STEPS,
    as_vector,
    check_finite,
    check_int_in_range,
    check_positive,
    check_size,
)
from wtmrc.control.discon import DisconController
from wtmrc.control.laws import is_estimated
from wtmrc.control.mrc_controller import MRCPDCController
from wtmrc.control.pi import PIBaseline
from wtmrc.exceptions import SimulationDiverged
from wtmrc.measure.discon_sensors import MeasuredDiscon
from wtmrc.plant.converter import C_H, C_N_SUB, X_SIZE, check_initial_power, converter_initial_state
from wtmrc.plant.cq_table import PiecewiseBicubic, cq_table_of
from wtmrc.plant.models import plant_coefficients, plant_rhs
from wtmrc.plant.turbine import (
    Aerodynamics,
    OperatingPoint,
    default_aerodynamics,
    nrel5mw,
    operating_point,
)
from wtmrc.plant.wind import WindSeries
from wtmrc.sim import kernel as K
from wtmrc.sim.inputs import ElectricalGrid, GridFault, References

#: Columns of a :class:`SimulationResult` (SI; pitch in degrees), in CSV order.
COLUMNS = (
    "time",                       # s
    "wind_speed",                 # m/s, hub height (the plant's input)
    "premise",                    # m/s, filtered wind speed z
    "rotor_speed",                # rad/s
    "generator_speed",            # rad/s
    "torsion_angle",              # rad, low-speed shaft
    "generator_torque",           # N m, actual (actuator output)
    "generator_torque_ref",       # N m, reference signal w (steps)
    "generator_torque_ref_model", # N m, reference-model output y_r
    "generator_torque_demand",    # N m, demand applied to the actuator (after limits)
    "rotor_speed_ref",            # rad/s, reference signal w
    "rotor_speed_ref_model",      # rad/s, reference-model output y_r
    "pitch_deg",                  # deg, applied pitch
    "pitch_command_deg",          # deg, controller's command before limits
    "rotor_torque",               # N m, aerodynamic torque
    "tip_speed_ratio",            # -
    "shaft_torque",               # N m, low-speed shaft
    "electrical_power",           # W, eta_el T_g omega_g
)

#: Further columns of a run on the electrical grid (``grid=ElectricalGrid(...)``), in CSV order.
ELECTRICAL_COLUMNS = (
    "grid_voltage",               # p.u.
    "dc_link_voltage",            # V
    "chopper_power",              # W
    "grid_active_power",          # W
    "grid_reactive_current",      # p.u. of rated current
    "generator_torque_setpoint",  # N m, the generator-side converter's set point (the actuator state)
    "generator_energy",           # J from t = 0: what the generator delivered into the DC link
    "chopper_energy",             # J from t = 0
    "grid_energy",                # J from t = 0: active energy into the grid
)


class SimulationResult:
    """Time series of one closed-loop run, and how it ended.

    Every name in :data:`COLUMNS` is an attribute (a 1-D numpy array, SI;
    pitch in degrees) and an item (``result["rotor_speed"]``).

    Attributes
    ----------
    diverged : bool
        The run stopped early (see :func:`simulate`).
    diverged_at : float or None
        Time of the stop in s.
    message : str
        ``"ok"`` or what went wrong, with the time and the state.
    final_state : dict
        Plant, premise and controller state (name -> value) at the end, or at
        the divergence (the offending values included).
    info : dict
        Settings of the run (dt, output_dt, controller, wind name, ...).
    """

    def __init__(self, data: dict, *, diverged: bool, diverged_at, message: str, final_state: dict, info: dict):
        if all(k in data for k in ELECTRICAL_COLUMNS):
            self.columns = COLUMNS + ELECTRICAL_COLUMNS
        self._data = {k: np.asarray(data[k], dtype=float) for k in self.columns}
        self.diverged = bool(diverged)
        self.diverged_at = None if diverged_at is None else float(diverged_at)
        self.message = message
        self.final_state = dict(final_state)
        self.info = dict(info)

    columns = COLUMNS

    def __getattr__(self, name):
        data = self.__dict__.get("_data")
        if data is not None and name in data:
            return data[name]
        raise AttributeError(name)

    def __getitem__(self, name):
        try:
            return self._data[name]
        except KeyError:
            raise KeyError(f"no column {name!r}; columns are {', '.join(self.columns)}") from None

    def __len__(self) -> int:
        return int(self._data["time"].size)

    def to_dict(self) -> dict:
        """Columns as a dict of arrays (copies)."""
        return {k: v.copy() for k, v in self._data.items()}

    def per_unit(self, params) -> dict:
        """Rotor speed, torques and power in p.u. of the rated values (dict of arrays)."""
        d = self._data
        return {
            "rotor_speed": d["rotor_speed"] / params.omega_r_rated,
            "rotor_speed_ref": d["rotor_speed_ref"] / params.omega_r_rated,
            "rotor_speed_ref_model": d["rotor_speed_ref_model"] / params.omega_r_rated,
            "generator_speed": d["generator_speed"] / params.omega_g_rated,
            "generator_torque": d["generator_torque"] / params.T_g_rated,
            "generator_torque_ref": d["generator_torque_ref"] / params.T_g_rated,
            "generator_torque_ref_model": d["generator_torque_ref_model"] / params.T_g_rated,
            "generator_torque_demand": d["generator_torque_demand"] / params.T_g_rated,
            "electrical_power": d["electrical_power"] / params.P_el_rated,
        }

    def to_csv(self, path) -> None:
        """Write the columns (:data:`COLUMNS`, then any :data:`ELECTRICAL_COLUMNS`) as CSV (a header row, then one row per sample).

        Numbers use Python's shortest round-trip representation. The file is
        written to a temporary file and renamed into place (:func:`wtmrc._io.write_columns`).
        """

        write_columns(path, self.columns, [self._data[k].tolist() for k in self.columns])

    def __repr__(self) -> str:
        t = self._data["time"]
        span = f"t = {t[0]:g} .. {t[-1]:g} s" if t.size else "empty"
        return f"SimulationResult({t.size} samples, {span}, diverged={self.diverged}, message={self.message!r})"


PLANT_STATE_NAMES = ("omega_r", "omega_g", "delta_theta", "T_g", "premise")


def _wind_function(wind):

    if isinstance(wind, WindSeries):
        return wind.at, wind
    if isinstance(wind, (int, float)) and not isinstance(wind, bool):
        v = check_positive("wind", wind)
        return (lambda t: v), None
    raise TypeError(f"wind must be a WindSeries or a wind speed in m/s (> 0), got {type(wind).__name__}")


def plant_derivative(x, u, v, *, params=None, aero=None, tau_T_g_act=None) -> np.ndarray:
    """The simulator's plant derivative ``dx/dt`` at one point, through the code :func:`simulate` runs.

    ``x = [omega_r, omega_g, delta_theta, T_g]``, ``u = [beta, T_g_d]`` (rad, N m),
    wind speed ``v`` (m/s); the actuator limits are not applied (a state inside
    ``(0, T_g_max)``). For tests against :class:`wtmrc.plant.DriveTrainActuatorModel`.
    """

    p = nrel5mw() if params is None else params
    aero = default_aerodynamics(p) if aero is None else aero
    x = as_vector("x", x, length=4)
    u = as_vector("u", u, length=2)
    v = check_positive("v", v)
    perf = aero.performance
    cq = PiecewiseBicubic(perf.tsr, perf.pitch, perf.cq)
    coef = plant_coefficients(p, tau_T_g_act)
    T_r = 0.5 * p.rho * math.pi * p.R**3 * v * v * cq(x[0] * p.R / v, u[0])
    return np.array(plant_rhs(coef, x[0], x[1], x[2], x[3], T_r, u[1]))


def _table_exit(lam, beta, tsr_lo, tsr_hi, pit_lo, pit_hi, t) -> str:
    """The divergence message when ``(lam, beta)`` lies outside the c_Q table, else ``""``.

    Names the quantity that left (tip-speed ratio, pitch or both) with the table's range.
    """
    parts = []
    if not tsr_lo <= lam <= tsr_hi:
        parts.append(f"tip-speed ratio {lam:.4g} outside the table's {tsr_lo:g} .. {tsr_hi:g}")
    if not pit_lo <= beta <= pit_hi:
        parts.append(f"pitch {math.degrees(beta):.4g} deg outside the table's "
                     f"{math.degrees(pit_lo):g} .. {math.degrees(pit_hi):g} deg")
    if not parts:
        return ""
    return f"the operating point left the rotor-performance table at t = {t:.4g} s: " + " and ".join(parts)


def simulate(
    controller,
    wind,
    *,
    duration: float | None = None,
    references: References | None = None,
    params=None,
    aero=None,
    grid_faults: Sequence[GridFault] = (),
    grid: ElectricalGrid | None = None,
    dt: float = 0.01,
    output_dt: float = 0.02,
    tau_premise: float = 2.0,
    tau_T_g_act: float | None = None,
    beta_max: float = math.radians(90.0),
    rotor_speed_limit: float = 1.3,
    initial_wind: float | None = None,
    initial_point: OperatingPoint | None = None,
    raise_on_divergence: bool = False,
    while_building: str = "wait",
) -> SimulationResult:
    """Simulate the nonlinear turbine under ``controller``.

    Parameters
    ----------
    controller : Controller
        E.g. ``MRCPDCController(wtmrc.study.registry.mrc("mrc-block-diagonal"))``.
    wind : WindSeries or float
        Hub-height wind speed: a series (constant, steps, gust, turbulence,
        a user's CSV via :meth:`wtmrc.plant.WindSeries.from_csv`) or a constant
        in m/s.
    duration : float, optional
        Simulated time in s, > 0; by default the end of the wind series
        (required for a constant wind).
    references : References, optional
        ``w(t)``; by default constant rated rotor speed and rated torque.
    params : TurbineParameters, optional
        NREL 5 MW by default.
    aero : Aerodynamics, optional
        Rotor-performance table; the shipped NREL 5 MW one by default.
    grid_faults : sequence of GridFault
        Intervals in which the torque limits are lifted (module docstring).
    grid : ElectricalGrid, optional
        The electrical grid treatment (module docstring, "The electrical grid"):
        the converter model and the grid's voltage profile; excludes ``grid_faults``.
    dt : float
        Integration step in s (default 0.01; see Notes).
    output_dt : float
        Recording interval in s, a multiple of ``dt`` (default 0.02 s: 23
        samples per period of the 2.2 Hz drive-train mode).
    tau_premise : float
        Time constant of the premise filter in s (the paper: 2 s).
    tau_T_g_act : float, optional
        Generator-torque actuator time constant in s; by default the turbine's,
        ``params.tau_T_g_act`` (0.3 s); a number overrides it.
    beta_max : float
        Upper pitch limit in rad (90 deg). The table ends at 30 deg: a pitch
        beyond it is reported as a divergence, not clamped. It must not lie
        below the pitch of the initial steady state (the run would otherwise
        start with a pitch jump that ignores the rate limit): that is refused.
    rotor_speed_limit : float
        Divergence threshold on the rotor speed in p.u. of rated (1.3).
    initial_wind : float, optional
        Wind speed of the initial steady state; default ``wind(0)``.
    initial_point : OperatingPoint, optional
        The plant's initial steady state instead of the one at ``initial_wind`` and ``w(0)``
        (e.g. :func:`wtmrc.plant.strategy_operating_point` below rated, where the references ask
        for more than the wind gives); its wind speed must be ``initial_wind`` (the premise's start).
    raise_on_divergence : bool
        ``False`` (default): a divergence ends the run and is reported in the
        result (``diverged``, ``diverged_at``, ``message``, ``final_state``).
        ``True``: raise :class:`wtmrc.exceptions.SimulationDiverged` (its
        ``result`` attribute holds the partial result).
    while_building : {"wait", "python"}
        What the run does while the kernel's library is being built in another
        process (:func:`wtmrc.sim.kernel.library_pending`): ``"wait"`` for it
        (default), or ``"python"``: run the built-in laws as Python meanwhile
        if the run has at most :data:`wtmrc.sim.kernel.PYTHON_WHILE_BUILDING_STEPS`
        steps, with the same results (what ``wtmrc simulate`` does).

    Returns
    -------
    SimulationResult

    Raises
    ------
    ValueError
        For bad arguments, or if there is no full-load steady state for the
        initial wind and references (e.g. a wind below rated); also for more
        than :data:`wtmrc._validation.MAX_SIM_STEPS` steps (``duration / dt``),
        an ``output_dt`` above ``duration``, or a ``beta_max`` below the
        initial steady-state pitch; all before anything is allocated.

    Notes
    -----
    *Initial state.* The plant starts in the steady state at the initial wind
    speed with the rotor speed and torque of ``w(0)``
    (:func:`wtmrc.plant.operating_point`), the premise at the initial wind speed and the
    controller in its :meth:`Controller.initial_state`, so that a constant wind
    holds the steady state (no start-up transient).

    *Integrator.* Classical fourth-order Runge-Kutta with a fixed step ``dt``
    on the plant, the premise filter and the controller states. The controller
    command is sampled at the start of each step and the limited input held
    over it (a 100 Hz digital controller at ``dt = 0.01``; the hold adds a delay
    of ``dt / 2 = 5 ms``, a 4 deg phase lag at the 2.2 Hz drive-train mode).
    ``dt = 0.01`` resolves the drive-train mode (13.9 rad/s: ``|lambda| dt =
    0.14``) and the FRT reference pole (1 / 25 ms = 40 rad/s: 0.4), both well
    inside RK4's accuracy range. Halving ``dt`` changes the FRT scenario's
    generator torque by about 0.002 p.u. (0.03 p.u. when the grid removes the
    torque and the recovery is rate limited) and its rotor speed by less than
    1e-3 p.u.; the differences halve again with ``dt``: they are those of a
    faster-sampled controller (hold, discrete limiters), not integration
    errors (``tests/test_sim.py::test_step_halving_changes_little``).

    *Non-smooth elements*, applied once per step to the held input, in this
    order: pitch rate limit (``beta_rate_max dt`` per step) then saturation to
    ``[beta_min, beta_max]``; torque-demand rate limit (``T_g_rate_max dt``,
    lifted inside a grid fault) then saturation to ``[0, T_g_max]``
    (none inside a grid fault). The generator torque state
    is kept within ``[0, T_g_max]`` (its derivative is zeroed at a bound when
    it points outwards).

    *Divergence* ends the run: a non-finite state, a rotor speed above
    ``rotor_speed_limit`` times rated or at or below 0, or a tip-speed ratio
    or pitch outside the rotor-performance table.
    """
    return simulate_batch(
        [(controller, wind, dict(
            duration=duration, references=references, params=params, aero=aero, grid_faults=grid_faults, grid=grid,
            tau_premise=tau_premise, tau_T_g_act=tau_T_g_act, beta_max=beta_max,
            rotor_speed_limit=rotor_speed_limit, initial_wind=initial_wind, initial_point=initial_point))],
        dt=dt, output_dt=output_dt, raise_on_divergence=raise_on_divergence, while_building=while_building,
    )[0]


#: What :func:`simulate_batch` does while the kernel's library is being built in another process: wait for it,
#: or run a short batch of the built-in laws as Python meanwhile.
WHILE_BUILDING = ("wait", "python")

#: Keywords of :func:`simulate` that a run of :func:`simulate_batch` may set for itself.
RUN_OPTIONS = ("duration", "references", "params", "aero", "grid_faults", "grid", "tau_premise", "tau_T_g_act",
               "beta_max", "rotor_speed_limit", "initial_wind", "initial_point", "dt", "output_dt")


def _check_steps(dt, output_dt) -> tuple[float, float, int]:
    """``(dt, output_dt, every)`` checked (``output_dt`` a multiple of ``dt``)."""
    dt = check_positive("dt", dt)
    if dt > 0.05:
        raise ValueError(f"dt must be <= 0.05 s to resolve the 2.2 Hz drive-train mode, got {dt!r}")
    output_dt = check_positive("output_dt", output_dt)
    every = round(output_dt / dt)
    if every < 1 or abs(every * dt - output_dt) > 1e-9 * output_dt:
        raise ValueError(f"output_dt must be a positive multiple of dt = {dt:g} s, got {output_dt!r}")
    return dt, output_dt, every


class _Run:
    """One run of a batch: its checked arguments, initial state and the kernel's input rows."""


def _check_protocol(controller) -> None:
    """``ValueError`` unless ``controller`` has the methods of the Controller protocol."""
    for name in ("initial_state", "command", "derivatives", "reference_output"):
        if not callable(getattr(controller, name, None)):
            raise TypeError(f"controller must implement the Controller protocol; it has no method {name!r}")


def _initial_state(controller, aero, p, v0, w0, beta_hi, initial_point=None):
    """``(op, x, u0, xc)``: the steady state at wind ``v0`` and references ``w0`` (or ``initial_point``),
    and the controller's state."""
    if initial_point is None:
        op = operating_point(aero, v0, w0[0], w0[1])
    elif not isinstance(initial_point, OperatingPoint):
        raise TypeError(f"initial_point must be an OperatingPoint, got {type(initial_point).__name__}")
    elif initial_point.wind_speed != v0:
        raise ValueError(f"initial_point is the steady state at {initial_point.wind_speed!r} m/s, the run starts "
                         f"at initial_wind = {v0!r} m/s: they must be the same")
    else:
        op = initial_point
    if op.pitch > beta_hi:
        raise ValueError(
            f"beta_max = {beta_hi:.6g} rad ({math.degrees(beta_hi):.4g} deg) lies below the pitch of the initial "
            f"steady state, {op.pitch:.6g} rad ({math.degrees(op.pitch):.4g} deg) at {v0:g} m/s: the run would "
            "start with a pitch jump that ignores the rate limit; raise beta_max or lower the initial wind"
        )
    n, kS = p.n_G, p.k_S
    x = [op.rotor_speed, op.rotor_speed * n, op.generator_torque / (kS * n), op.generator_torque]
    u0 = (op.pitch, op.generator_torque)
    xc = [float(a) for a in controller.initial_state(tuple(x), u0, float(v0), w0)]
    if len(xc) != len(getattr(controller, "state_names", ())):
        raise ValueError(
            f"controller.initial_state returned {len(xc)} states but controller.state_names has "
            f"{len(getattr(controller, 'state_names', ()))}"
        )
    return op, x, u0, xc


def _kernel_law(run: _Run, compiled: bool) -> None:
    """Set ``run.kind``, ``run.cp`` and ``run.est``: which law the kernel runs, with which parameters
    (``compiled`` False: every controller as Python, as without numba)."""
    controller, p, aero, dt, n_steps = run.controller, run.params, run.aero, run.dt, run.n_steps
    # the built-in controllers (not subclasses, which may override the law) run compiled, and so do
    # they on estimated measurements where the wrapper's estimators have a compiled form
    builtin = compiled and type(controller) in (MRCPDCController, PIBaseline)
    run.kind = controller.kernel_kind if builtin else K.KIND_PYTHON
    run.cp = controller.kernel_parameters if builtin else np.zeros(1)
    run.est = np.zeros(1)
    if compiled and type(controller) is DisconController:  # the kernel calls the library itself
        run.kind = K.KIND_DISCON
        run.cp = controller.kernel_row(dt)
        return
    if compiled and type(controller) is MeasuredDiscon:
        rows = controller.kernel_rows(dt, n_steps)
        if rows is not None:
            run.kind = K.KIND_DISCON_MEASURED
            run.cp, run.est = rows
        return
    if compiled and not builtin and callable(getattr(controller, "kernel_estimator", None)):
        est = controller.kernel_estimator(p, aero, dt, n_steps)
        if est is not None:
            run.kind = controller.controller.kernel_kind + K.ESTIMATED
            run.cp = controller.controller.kernel_parameters
            run.est = est


def _plant_row(p, tau_a, dt, beta_hi, limit, tau_z) -> np.ndarray:
    """The kernel's plant row: drive-train coefficients, limits and rates per step."""
    row = np.zeros(K.P_SIZE)
    row[:10] = plant_coefficients(p, tau_a)
    row[K.P_K_AERO] = 0.5 * p.rho * math.pi * p.R**3
    row[K.P_R] = p.R
    row[K.P_T_MAX] = p.T_g_max
    row[K.P_BETA_LO] = p.beta_min
    row[K.P_BETA_HI] = beta_hi
    row[K.P_D_BETA] = p.beta_rate_max * dt
    row[K.P_D_T] = p.T_g_rate_max * dt
    row[K.P_OMEGA_MAX] = limit * p.omega_r_rated
    row[K.P_TAU_Z] = tau_z
    row[K.P_ETA] = p.eta_el
    row[K.P_N], row[K.P_KS], row[K.P_DS] = p.n_G, p.k_S, p.d_S
    return row


def _input_rows(run: _Run, wind_at, series, refs, faults, n_steps, dt) -> None:
    """Set the run's wind (at every Runge-Kutta stage), reference and grid-fault rows."""
    t = np.arange(n_steps + 1) * dt
    stage_times = np.concatenate([t, t + dt / 2.0, t + dt])
    run.wind = series.at(stage_times) if series is not None else np.full(stage_times.size, float(wind_at(0.0)))
    run.refs = np.stack([refs.rotor_speed.sample(t), refs.generator_torque.sample(t)], axis=1).ravel()
    flags = np.zeros(t.size, dtype=np.int64)
    for f in faults:
        if f.mode == "keep-limits":
            continue
        inside = (f.start <= t) & (t < f.end)
        flags[inside] = np.maximum(flags[inside], 2 if f.mode == "remove-torque" else 1)
    run.fault = flags


def _prepare(controller, wind, dt, output_dt, every, *, duration=None, references=None, params=None, aero=None,
             grid_faults=(), grid=None, tau_premise=2.0, tau_T_g_act=None, beta_max=math.radians(90.0),
             rotor_speed_limit=1.3, initial_wind=None, initial_point=None) -> _Run:
    """Check one run's arguments (all before any work) and build its initial state and input rows."""

    _check_protocol(controller)
    p = nrel5mw() if params is None else params
    if aero is None:
        aero = default_aerodynamics(p)
    wind_at, series = _wind_function(wind)
    if duration is None:
        if series is None:
            raise ValueError("duration is required for a constant wind")
        duration = series.t_end
    duration = check_positive("duration", duration)
    tau_z = check_positive("tau_premise", tau_premise)
    tau_a = p.tau_T_g_act if tau_T_g_act is None else check_positive("tau_T_g_act", tau_T_g_act)
    limit = check_positive("rotor_speed_limit", rotor_speed_limit)
    beta_hi = check_finite("beta_max", beta_max)
    if beta_hi <= p.beta_min:
        raise ValueError(f"beta_max must exceed beta_min = {p.beta_min!r} rad, got {beta_max!r}")
    refs = References.per_unit(p) if references is None else references
    if not isinstance(refs, References):
        raise TypeError(f"references must be a References, got {type(refs).__name__}")
    faults = tuple(grid_faults)
    for f in faults:
        if not isinstance(f, GridFault):
            raise TypeError(f"grid_faults must hold GridFault objects, got {type(f).__name__}")
    if grid is not None:
        if not isinstance(grid, ElectricalGrid):
            raise TypeError(f"grid must be an ElectricalGrid or None, got {type(grid).__name__}")
        if faults:
            raise ValueError("grid_faults and an electrical grid exclude each other: the electrical grid models "
                             "the fault through its voltage profile")
    n_steps = check_size("simulation steps", math.ceil(duration / dt - 1e-9), MAX_SIM_STEPS,
                         f"duration / dt = {duration:g} s / {dt:g} s")
    if output_dt > duration:
        raise ValueError(f"output_dt must not exceed duration = {duration:g} s (one sample only), got {output_dt!r}")

    v0 = wind_at(0.0) if initial_wind is None else check_positive("initial_wind", initial_wind)
    op, x, u0, xc = _initial_state(controller, aero, p, v0, refs.at(0.0), beta_hi, initial_point)
    run = _Run()
    run.controller, run.series, run.params, run.faults, run.op = controller, series, p, faults, op
    run.n_steps, run.limit, run.tau_z, run.tau_a, run.v0 = n_steps, limit, tau_z, tau_a, v0
    run.duration = duration
    run.dt, run.output_dt, run.every = dt, output_dt, every
    run.cq = cq_table_of(aero)
    run.state0 = x + xc + [float(v0)]  # the kernel's order: x_bar = [x, x_c] first, the premise last
    run.u0 = u0
    run.aero = aero
    run.plant = _plant_row(p, tau_a, dt, beta_hi, limit, tau_z)
    _input_rows(run, wind_at, series, refs, faults, n_steps, dt)
    _converter_rows(run, grid, p, x, dt, n_steps)
    return run


def _converter_rows(run: _Run, grid, p, x, dt, n_steps) -> None:
    """The run's converter row, state and sub-step voltages (one zero each without an electrical grid)."""
    run.grid = grid
    if grid is None:
        run.ce, run.xe, run.volt = np.zeros(1), np.zeros(1), np.zeros(1)
        return
    conv = grid.converter_for(p)
    run.ce = conv.row(p.eta_el, dt)
    run.volt = grid.voltage.sample(np.arange(n_steps * int(run.ce[C_N_SUB]) + 1) * run.ce[C_H])
    check_initial_power(conv, x[3], x[1], p.eta_el, float(run.volt[0]))
    run.xe = np.zeros(X_SIZE)
    converter_initial_state(run.ce, run.xe, x[3], x[1], run.volt[0])


def simulate_batch(runs, *, dt: float = 0.01, output_dt: float = 0.02,
                   raise_on_divergence: bool = False, threads: int = 1,
                   while_building: str = "wait") -> list[SimulationResult]:
    """Simulate several runs in one call of the kernel, each with its own divergence flag.

    Parameters
    ----------
    runs : sequence of ``(controller, wind)`` or ``(controller, wind, options)``
        One entry per run. ``controller`` and ``wind`` as for :func:`simulate`;
        ``options`` a dict of :func:`simulate` keywords for this run only
        (:data:`RUN_OPTIONS`: ``duration``, ``references``, ``params``,
        ``aero``, ``grid_faults``, ``grid``, ``tau_premise``, ``tau_T_g_act``,
        ``beta_max``, ``rotor_speed_limit``, ``initial_wind``, ``initial_point``, and ``dt``,
        ``output_dt`` to override the batch's), e.g. the ``options`` of
        :meth:`wtmrc.plant.Turbine.simulation_options` plus a scenario's.
    dt, output_dt : float
        Integration step and recording interval in s of every run that does
        not set its own (as for :func:`simulate`).
    raise_on_divergence : bool
        ``True``: after all runs are done, raise
        :class:`wtmrc.exceptions.SimulationDiverged` for the first diverged run
        (in the order of ``runs``; its ``result`` attribute holds that run's
        partial result).
    threads : int
        Number of threads over which the runs of a compiled group are spread
        (default 1: one thread, the runs one after another; a Monte Carlo that already
        runs one thread or process per core keeps it): Python threads, each
        running the compiled loop over a block of the runs. At most the cores
        this process may run on. Several Python threads may also call at once
        and integrate in parallel (the compiled kernel releases the GIL), as a
        Monte Carlo on threads does. The results do not depend on ``threads``.
    while_building : {"wait", "python"}
        As for :func:`simulate`, for the whole batch (``"python"``: if the
        batch has at most :data:`wtmrc.sim.kernel.PYTHON_WHILE_BUILDING_STEPS`
        steps over all its runs).

    Returns
    -------
    list of SimulationResult
        In the order of ``runs``; each equals what :func:`simulate` returns for
        that run alone (to rounding: ``simulate`` is a batch of one).

    Raises
    ------
    ValueError
        For a bad argument of any run (the message names the run's index),
        before any run is integrated.

    Notes
    -----
    Runs whose step, recording interval, number of steps, controller kind and
    rotor-performance table agree are integrated by one call of the
    kernel (:func:`wtmrc.sim.kernel.run_batch`,
    compiled with numba for :class:`MRCPDCController`; any other controller
    runs through the same loop as Python and its own methods). Runs that differ
    there are integrated in separate groups; a run that diverges stops while
    the others go on.
    """

    steps = _check_steps(dt, output_dt)

    threads = check_int_in_range("threads", threads, 1, _max_threads())
    if while_building not in WHILE_BUILDING:
        raise ValueError(f"while_building must be one of {', '.join(WHILE_BUILDING)}, got {while_building!r}")
    runs = list(runs)
    if not runs:
        raise ValueError("runs must hold at least one (controller, wind[, options]) entry")
    prepared = []
    for i, entry in enumerate(runs):
        if not isinstance(entry, (tuple, list)) or len(entry) not in (2, 3):
            raise ValueError(f"runs[{i}] must be (controller, wind) or (controller, wind, options), got {entry!r}")
        options = dict(entry[2]) if len(entry) == 3 and entry[2] is not None else {}
        unknown = sorted(set(options) - set(RUN_OPTIONS))
        if unknown:
            raise ValueError(f"runs[{i}]: unknown option {unknown[0]!r}; allowed are {', '.join(RUN_OPTIONS)}")
        with _run_index(i, len(runs)):
            own = steps
            if "dt" in options or "output_dt" in options:
                own = _check_steps(options.pop("dt", steps[0]), options.pop("output_dt", steps[1]))
            prepared.append(_prepare(entry[0], entry[1], *own, **options))
    compiled = K.HAVE_NUMBA and not (while_building == "python" and _python_while_building(prepared))
    for i, run in enumerate(prepared):
        with _run_index(i, len(runs)):
            _kernel_law(run, compiled)

    groups: dict = {}
    for i, run in enumerate(prepared):
        key = (run.n_steps, run.dt, run.every, run.kind, len(run.state0), id(run.cq))
        groups.setdefault(key, []).append(i)
    results: list = [None] * len(prepared)
    for (n_steps, dt_g, every_g, kind, ns, _), members in groups.items():
        group = [prepared[i] for i in members]
        outputs = _integrate(K, group, kind, n_steps, ns, dt_g, every_g, threads)
        for i, run, out in zip(members, group, outputs):
            results[i] = _result(run, out)
    if raise_on_divergence:
        for r in results:
            if r.diverged:
                exc = SimulationDiverged(f"{r.message}; state: {r.final_state}")
                exc.result = r
                raise exc
    return results


@contextlib.contextmanager
def _run_index(i: int, n: int):
    """A ``TypeError`` or ``ValueError`` of run ``i`` of ``n`` (``n > 1``) with ``runs[i]: `` in front, type kept."""
    try:
        yield
    except (TypeError, ValueError) as exc:
        if n == 1:
            raise
        raise type(exc)(f"runs[{i}]: {exc}") from None


def _python_while_building(prepared) -> bool:
    """With ``while_building="python"``: whether this batch runs as Python because the kernel's library is being
    built in another process
    (:func:`wtmrc.sim.kernel.library_pending`) and the batch is short enough not to wait for it
    (:data:`wtmrc.sim.kernel.PYTHON_WHILE_BUILDING_STEPS`; DISCON libraries always wait: their records of the
    reference model differ between the two paths). Says so on :data:`wtmrc.sim.kernel.LOGGER`."""
    steps = sum(r.n_steps for r in prepared)
    if steps > K.PYTHON_WHILE_BUILDING_STEPS or any(
            isinstance(r.controller, (DisconController, MeasuredDiscon)) for r in prepared):
        return False
    if not K.library_pending():
        return False
    logging.getLogger(K.LOGGER).info(
        "the simulation kernel's library is still being built in another process: these %d steps run as Python "
        "meanwhile (the same results, a few seconds)", steps)
    return True


def _max_threads() -> int:
    """The cores this process may run on."""
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1))


def _padded(rows) -> np.ndarray:
    """The 1-D arrays ``rows`` as the rows of one array, zero-padded to the longest."""
    out = np.zeros((len(rows), max(r.size for r in rows)))
    for i, r in enumerate(rows):
        out[i, :r.size] = r
    return out


def _integrate(K, group, kind, n_steps, ns, dt, every, threads=1):
    """Run one group through the kernel; per run ``(records (n, 18), status, stop, info, state, u, converter
    records (n, 11) or None)``."""
    N = len(group)
    n1 = n_steps + 1
    n_rec = n_steps // every + 2
    CP = _padded([r.cp for r in group])
    EST = _padded([r.est for r in group])
    P = np.stack([r.plant for r in group])
    WIND = np.stack([r.wind for r in group])
    REFS = np.stack([r.refs for r in group])
    FAULT = np.stack([r.fault for r in group])
    S = np.array([r.state0 for r in group], dtype=float)
    U = np.array([r.u0 for r in group], dtype=float)
    REC = np.zeros((N, n_rec * K.N_COLUMNS))
    NREC = np.zeros(N, dtype=np.int64)
    STATUS = np.zeros(N, dtype=np.int64)
    STOP = np.zeros(N)
    INFO = np.zeros((N, 2))
    work = np.zeros((6, ns))
    CE = _padded([r.ce for r in group])
    XE = _padded([r.xe for r in group])
    VOLT = _padded([r.volt for r in group])
    REC_EL = np.zeros((N, n_rec * K.N_EL_COLUMNS if any(r.grid is not None for r in group) else 1))
    cq = group[0].cq
    if kind == K.KIND_PYTHON:
        args = [CP.tolist(), P.tolist(), tuple(a.tolist() for a in cq.arrays),
                WIND.tolist(), REFS.tolist(), FAULT.tolist(), S.tolist(), U.tolist(), REC.tolist(),
                NREC.tolist(), STATUS.tolist(), STOP.tolist(), INFO.tolist(), work.tolist(), XE.tolist(),
                REC_EL.tolist()]
        CPl, Pl, cql, Wl, Rl, Fl, Sl, Ul, RECl, NRl, STl, SPl, INl, wl, XEl, RELl = args
        objs = [_python_controller(r.controller, Ul[i], Wl[i], dt) for i, r in enumerate(group)]
        try:
            K.PY.run_batch(kind, CPl, objs, Pl, cql, cq.ny, Wl, Rl, Fl, Sl, Ul, n_steps, dt, every,
                           RECl, NRl, STl, SPl, INl, wl, EST.tolist(), CE.tolist(), XEl, VOLT.tolist(), RELl)
        except BaseException:
            _close_controllers(group)
            raise
        _finish_controllers(group, STl, SPl, n_steps * dt)
        S, U, NREC, STATUS, STOP, INFO = (np.array(a) for a in (Sl, Ul, NRl, STl, SPl, INl))
        REC = np.array(RECl)
        REC_EL = np.array(RELl)
    elif kind in (K.KIND_DISCON, K.KIND_DISCON_MEASURED):
        args = (CP, np.zeros(1), P, cq.arrays, cq.ny, WIND, REFS, FAULT, S, U, n_steps, dt, every, REC, NREC, STATUS,
                STOP, INFO, work, EST, CE, XE, VOLT, REC_EL)
        _integrate_discon(K, group, args, CP, STATUS, STOP, n_steps * dt)
    elif threads > 1 and N > 1:
        _on_threads(K.library_run_batch(), min(threads, N), kind, cq, n_steps, dt, every, ns,
                    (CP, P, WIND, REFS, FAULT, S, U, REC, NREC, STATUS, STOP, INFO, EST, CE, XE, VOLT, REC_EL))
    else:
        K.library_run_batch()(kind, CP, np.zeros(1), P, cq.arrays, cq.ny, WIND, REFS, FAULT, S, U, n_steps, dt, every,
                    REC, NREC, STATUS, STOP, INFO, work, EST, CE, XE, VOLT, REC_EL)
    # the Python function, not the kernel's compiled copy: calling that from here would load a second
    # cached function from numba's cache for one comparison
    if is_estimated(kind):  # the estimators' state and history go back to their wrappers
        for i, r in enumerate(group):
            r.controller.kernel_finished(EST[i, :r.est.size])
    return [(REC[i, :NREC[i] * K.N_COLUMNS].reshape(-1, K.N_COLUMNS), int(STATUS[i]), float(STOP[i]),
             INFO[i].tolist(), S[i].tolist(), U[i].tolist(),
             REC_EL[i, :NREC[i] * K.N_EL_COLUMNS].reshape(-1, K.N_EL_COLUMNS) if r.grid is not None else None)
            for i, r in enumerate(group)]


def _on_threads(run_batch, threads, kind, cq, n_steps, dt, every, ns, rows) -> None:
    """``run_batch`` on ``threads`` Python threads, each over a contiguous block of the runs with scratch rows of
    its own. ``rows``: the per-run arrays, in :func:`~wtmrc.sim.kernel.run_batch`'s order. The compiled loop
    releases the GIL, and the runs share nothing but the read-only table, so each run's numbers are those of a
    batch of one."""
    bounds = np.linspace(0, len(rows[0]), threads + 1).astype(int)

    def block(lo, hi):
        (CP, P, WIND, REFS, FAULT, S, U, REC, NREC, STATUS, STOP, INFO, EST, CE, XE, VOLT,
         REC_EL) = (a[lo:hi] for a in rows)
        run_batch(kind, CP, np.zeros(1), P, cq.arrays, cq.ny, WIND, REFS, FAULT, S, U, n_steps, dt, every,
                  REC, NREC, STATUS, STOP, INFO, np.zeros((6, ns)), EST, CE, XE, VOLT, REC_EL)

    with ThreadPoolExecutor(threads, thread_name_prefix="wtmrc-simulate") as pool:
        for done in [pool.submit(block, lo, hi) for lo, hi in zip(bounds[:-1], bounds[1:])]:
            done.result()


def _integrate_discon(K, group, args, CP, STATUS, STOP, t_end) -> None:
    """One group of DISCON runs through the compiled kernel (``args``: :func:`~wtmrc.sim.kernel.run_batch`'s
    after ``kind``), on one thread, the libraries' standard output into the first run's scratch directory;
    then each run's answer (a warning, a failure) and its last call."""
    try:
        with group[0].controller.kernel_output():
            K.library_run_batch()(group[0].kind, *args)
        for i, r in enumerate(group):
            r.controller.kernel_finished(CP[i])
    except BaseException:
        _close_controllers(group)
        raise
    _finish_controllers(group, STATUS, STOP, t_end)


class _FedController:
    """A controller with the optional ``plant_inputs`` method, as the Python loop calls it.

    Before each :meth:`command` the controller's ``plant_inputs(t, u_applied, wind_speed)`` gets
    the input applied over the previous step (``u0`` at ``t = 0``: the loop's row ``u``, which the
    loop updates in place) and the hub wind speed at ``t`` (the first block of the loop's wind row).
    The other methods are the controller's own.
    """

    def __init__(self, controller, u, wind, dt):
        self.controller = controller
        self.state_names = controller.state_names
        self.derivatives = controller.derivatives
        self.reference_output = controller.reference_output
        self._plant_inputs = controller.plant_inputs
        self._command = controller.command
        self._u, self._wind, self._dt = u, wind, dt

    def command(self, t, xc, x_plant, z, refs):
        u = self._u
        self._plant_inputs(t, (u[0], u[1]), self._wind[round(t / self._dt)])
        return self._command(t, xc, x_plant, z, refs)


def _python_controller(controller, u, wind, dt):
    """What the Python loop calls: ``controller``, fed first (:class:`_FedController`) if it has ``plant_inputs``."""
    if callable(getattr(controller, "plant_inputs", None)):
        return _FedController(controller, u, wind, dt)
    return controller


def _finish_controllers(group, status, stop, t_end) -> None:
    """Call the optional ``finish(t)`` of each run's controller with the run's last time (its stop, or the end)."""
    for i, r in enumerate(group):
        finish = getattr(r.controller, "finish", None)
        if callable(finish):
            finish(t_end if status[i] in (K.OK, K.RUNNING) else stop[i])


def _close_controllers(group) -> None:
    """After a run raised: the optional ``close()`` of each run's controller (a library's files are removed)."""
    for r in group:
        close = getattr(r.controller, "close", None)
        if callable(close):
            close()


def _result(run, out) -> SimulationResult:

    rec, status, stop, info, s, u, rec_el = out
    p = run.params
    cq = run.cq
    message, diverged_at = "ok", None
    if status == K.BAD_COMMAND:
        message = f"non-finite controller command {(info[0], info[1])} at t = {stop:.4g} s"
    elif status == K.OUTSIDE_TABLE:
        message = _table_exit(info[0], info[1], *cq.x_range, *cq.y_range, stop)
    elif status == K.BAD_STATE:
        message = f"non-finite state at t = {stop:.4g} s"
    elif status == K.BAD_SPEED:
        message = (
            f"rotor speed {info[0]:.4g} rad/s ({info[0] / p.omega_r_rated:.3f} p.u.) at t = {stop:.4g} s left the "
            f"allowed range (0, {run.limit:g}] p.u."
        )
    if status != K.OK:
        diverged_at = stop
        message = "simulation diverged: " + message
    names = PLANT_STATE_NAMES + tuple(run.controller.state_names)
    final = dict(zip(names, (float(a) for a in s[:4] + s[-1:] + s[4:-1])))
    final["pitch"] = float(u[0])
    final["generator_torque_demand"] = float(u[1])
    info_d = {
        "dt": run.dt, "output_dt": run.output_dt, "duration": run.duration,
        "tau_premise": run.tau_z, "tau_T_g_act": run.tau_a, "controller": type(run.controller).__name__,
        "wind": run.series.name if run.series is not None else f"constant {run.v0:g} m/s",
        "grid_faults": [(f.start, f.end, f.mode) for f in run.faults],
        "initial_operating_point": run.op,
    }
    data = {name: np.ascontiguousarray(rec[:, c]) for c, name in enumerate(COLUMNS)}
    if rec_el is not None:
        data.update(_electrical_columns(rec_el))
        info_d["grid"] = "electrical"
    return SimulationResult(data, diverged=status != K.OK, diverged_at=diverged_at, message=message,
                            final_state=final, info=info_d)



def _electrical_columns(rec_el) -> dict:
    """The columns of a run on the electrical grid from the kernel's converter records.

    ``generator_torque`` and ``electrical_power`` become the converter's (what the drive
    train feels, what the generator delivers); the set point gets a column of its own.
    """
    order = ("generator_torque", "dc_link_voltage", "chopper_power", "grid_active_power", "grid_reactive_current",
             "electrical_power", "grid_voltage", "generator_torque_setpoint", "generator_energy", "chopper_energy",
             "grid_energy")
    return {name: np.ascontiguousarray(rec_el[:, c]) for c, name in enumerate(order)}
