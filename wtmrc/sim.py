"""Nonlinear closed-loop simulation: 3-DOF drive train + torque actuator + a controller.

Plant
-----
The elastic drive train with the generator-torque actuator,
:class:`wtmrc.models.DriveTrainActuatorModel` (state ``[omega_r, omega_g,
delta_theta, T_g]``, input ``[beta, T_g_d]``, the turbine's
``tau_T_g_act``, 0.3 s for the NREL 5 MW), through the same right-hand side,
:func:`wtmrc.models.plant_rhs`, with
the aerodynamic torque ``T_r = rho/2 pi R^3 v^2 c_Q(lambda, beta)`` of the
rotor-performance table. Around it the simulation adds what the paper's
simulation has and the linear design does not:

* premise ``z``: the wind speed through a first-order filter,
  ``dz/dt = (v - z) / tau_z``, ``tau_z = 2 s`` (the paper's emulated wind
  observer);
* pitch: the command is saturated to ``[beta_min, beta_max]`` (``beta_min``
  of :class:`~wtmrc.turbine.TurbineParameters`, 0 deg) and rate limited to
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
:func:`simulate_batch` integrates several runs in lockstep and :func:`simulate`
is a batch of one. The loop, RK4, the c_Q lookup, the limits and faults and the
built-in controllers (:class:`MRCPDCController`, :class:`wtmrc.baseline.PIBaseline`)
are one kernel source, :mod:`wtmrc._kernel`, compiled with numba (cached on disk;
the first call in a fresh environment compiles for about 10 s). Any other
controller runs through the Python twin of the same loop, calling its methods.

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
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field
from typing import Protocol, Sequence, runtime_checkable

import numpy as np

from ._validation import MAX_SIM_STEPS, as_vector, check_finite, check_positive, check_size
from .models import plant_coefficients, plant_rhs
from .turbine import operating_point

__all__ = [
    "Controller",
    "MRCPDCController",
    "Steps",
    "References",
    "GridFault",
    "GRID_FAULT_MODES",
    "PiecewiseBicubic",
    "COLUMNS",
    "SimulationResult",
    "simulate",
    "simulate_batch",
    "RUN_OPTIONS",
]


# ======================================================================================
# Controller protocol
# ======================================================================================


@runtime_checkable
class Controller(Protocol):
    """What :func:`simulate` needs from a controller.

    The simulation owns the plant, the premise filter and the actuator limits;
    the controller owns its own states (reference model, integrators, filters)
    and computes the commanded input. All values are SI (rad, rad/s, N m, s).
    For speed the simulator passes **plain Python lists / tuples of floats**
    (never numpy arrays) and accepts any sequence of floats in return; keep
    per-call work small (a 100 s run calls :meth:`derivatives` 40 000 times).

    Arguments shared by the methods
    -------------------------------
    t : float
        Time in s.
    xc : sequence of float, length ``n_states``
        The controller's own state.
    x_plant : sequence of float, length 4
        Plant state ``[omega_r, omega_g, delta_theta, T_g]`` (rad/s, rad/s,
        rad, N m), measured without noise (the paper's ideal measurement). The
        tracked output is ``y = [omega_r, T_g] = [x_plant[0], x_plant[3]]``.
    z : float
        Premise: the filtered wind speed in m/s (the same signal for every
        controller; a controller scheduled on something else may ignore it).
    refs : (float, float)
        Reference signal ``w = (omega_r_ref, T_g_ref)`` at ``t`` (rad/s, N m),
        piecewise constant.

    Attributes
    ----------
    state_names : tuple of str
        Names of the controller states; ``n_states = len(state_names)`` (may
        be 0).

    Notes
    -----
    Sampling: :meth:`command` is called once per integration step ``dt`` at the step's
    start, and the limited input is held over the step (a sampled controller,
    as on a turbine; 100 Hz by default). :meth:`derivatives` is called at every
    stage of the integrator, with the input held over the step.
    """

    state_names: tuple[str, ...]

    def initial_state(self, x_plant0, u0, z0, refs0) -> Sequence[float]:
        """Controller state at ``t = 0`` for a bumpless start.

        The plant starts in the steady state ``x_plant0`` with the input
        ``u0 = (beta_0, T_g_d0)`` (rad, N m) at the wind speed ``z0``; the
        returned state must make ``command(0, xc0, x_plant0, z0, refs0)``
        equal ``u0`` and :meth:`derivatives` zero, so that a constant wind
        holds the steady state. Raise :class:`ValueError` if that is
        impossible (for example a singular integral gain).
        """

    def command(self, t, xc, x_plant, z, refs) -> tuple[float, float]:
        """Commanded input ``(beta_cmd, T_g_d)`` in (rad, N m), before any limit."""

    def derivatives(self, t, xc, x_plant, z, refs, u_cmd, u_applied) -> Sequence[float]:
        """``dxc/dt``, length ``n_states``.

        ``u_cmd`` is the last :meth:`command` output, ``u_applied`` the input
        the plant actually receives after saturation and rate limits (both
        held over the step); a controller with anti-windup compares the two,
        one without ignores them.
        """

    def reference_output(self, t, xc, refs) -> tuple[float, float]:
        """The signal the plant output is made to track, ``(omega_r, T_g)``.

        For a model reference controller this is the reference model's output
        ``y_r``; a controller without a reference model returns ``refs``.
        Recorded as ``rotor_speed_ref_model`` / ``generator_torque_ref_model``.
        """


def _as_float_list(name: str, value, length: int) -> list[float]:
    out = [float(a) for a in value]
    if len(out) != length:
        raise ValueError(f"{name} must have length {length}, got {len(out)}")
    if not all(math.isfinite(a) for a in out):
        raise ValueError(f"{name} must contain only finite numbers, got {out}")
    return out


# ======================================================================================
# The paper's MRC PDC controller as a Controller
# ======================================================================================


class MRCPDCController:
    """The paper's MRC PDC controller (its Fig. 1) as a :class:`Controller`.

    Control law (paper eq. ``TS_PDC_MRC_full_K_law``)::

        u = [beta_cmd, T_g_d] = - sum_i h_i(z) K_bar_i x_bar,
        x_bar = [x, x_r, x_I],   K_bar_i = [K_x,i, K_xr,i, -K_I,i],

    with the plant state ``x = [omega_r, omega_g, delta_theta, T_g]``, the
    reference-model state ``x_r`` (``dx_r/dt = A_r x_r + E_r w``,
    ``y_r = C_r x_r + F_r w``) and the integrals ``x_I`` of the tracking error
    ``eps = y_r - y``, ``y = [omega_r, T_g]``. The controller state is
    ``xc = [x_r, x_I]``. By default (``coordinates="deviation"``) the law
    acts on deviations from the rules' operating points, blended with the
    same memberships; ``coordinates="absolute"`` is the paper's equation
    taken literally on the absolute states (see below).

    Gain blending: ``h_i(z)`` are triangular memberships on the rules' premise
    values, ``sum_i h_i = 1``, at most two neighbouring rules active. Outside
    the rule range they **saturate**: the first (last) rule's gain is used for
    ``z`` below (above) the range, as a controller on a measured premise must
    (the design's guarantee holds only inside the range).

    Bumpless start: :meth:`Controller.initial_state` puts the reference model in its
    steady state for ``w(0)`` and solves ``-K_bar_I(z0) x_I0 = u0 + K_x(z0)
    x0 + K_xr(z0) x_r0`` for the integrator states, so that ``u(0) = u0``.

    Parameters
    ----------
    mrc : MRCController-like
        Anything with ``rules`` (N,) premise values in m/s (strictly
        increasing), ``K`` (N, 2, 4 + l + 2) gains in SI for ``x_bar``, and
        ``reference`` (a :class:`wtmrc.mrc.ReferenceModel` with ``l`` states,
        2 inputs, 2 outputs), e.g. ``wtmrc.design.paper_controller()``.
    anti_windup : bool
        ``False`` (default, as in the paper: it has none): the integrators
        integrate the tracking error whatever the actuators do. ``True``:
        conditional integration; the integrator that drives input ``k`` (the
        largest ``|K_I|`` entry of row ``k``) stops while ``u_applied[k] !=
        u_cmd[k]`` (saturated or rate limited) and its error would push the
        command further past the applied value.

    coordinates : {"deviation", "absolute"}
        ``"deviation"`` (default): ``u = u_0(z) - K(z) (x_bar - x_bar_0(z))``
        with ``x_bar_0,i = [x_0,i, x_r,ss, 0]`` and ``u_0,i`` the operating
        point of rule ``i`` (``x_r,ss`` the reference model's steady state for
        rated speed and torque), ``x_bar_0(z)`` and ``u_0(z)`` blended with
        the memberships: the local linear laws the LMI design is for, put
        together. ``"absolute"``: the paper's eq. literally, ``u = -K(z)
        x_bar`` on the absolute states, the affine terms of the TS model left
        to the integrators. The two agree at constant premise; when ``z``
        moves between rules, the absolute form's command moves by
        ``(K_i - K_j) x_bar``, which for the paper's torque row (gains of
        order 1e5 to 1e6 on speeds and torsion) is tens of kN m that the
        integrators must work off (the Results chapter shows it).
    aero : Aerodynamics, optional
        For ``coordinates="deviation"``: where the rules' operating points
        come from (the NREL 5 MW table by default); also the turbine of the
        partial-load fallback and of the derating.
    partial_load : bool, optional
        Limit the torque demand by the PI baseline's region-2 / 2.5 law at fine
        pitch and low speed (:func:`wtmrc.baseline.partial_load_torque`);
        ``None``: ``mrc.partial_load``.
    derate : bool, optional
        Derate the torque reference that enters the reference model (and the
        feedforward) by :func:`wtmrc.baseline.derated_torque_reference` of the
        measured generator speed, so that in partial load the reference model
        asks for a torque the rotor can give; ``None``: ``mrc.derate``. Above
        0.95 p.u. speed it changes nothing.

    Raises
    ------
    ValueError
        On shapes that do not fit, non-finite gains or rules not increasing.
    """

    N_PLANT = 4

    def __init__(self, mrc, *, anti_windup: bool | None = None, coordinates: str = "deviation", aero=None,
                 partial_load: bool | None = None, derate: bool | None = None):
        from ._validation import check_increasing
        from .mrc import ReferenceModel
        from .pdc import PDCLaw

        ref = getattr(mrc, "reference", None)
        if not isinstance(ref, ReferenceModel):
            raise ValueError(f"mrc.reference must be a ReferenceModel, got {type(ref).__name__}")
        if ref.n_inputs != 2 or ref.n_outputs != 2:
            raise ValueError(
                f"the reference model must have 2 inputs and 2 outputs (omega_r, T_g), got "
                f"{ref.n_inputs} inputs and {ref.n_outputs} outputs"
            )
        rules = check_increasing("mrc.rules", getattr(mrc, "rules", None), min_length=1)
        l = ref.n_states
        nb = self.N_PLANT + l + 2
        K = np.asarray(getattr(mrc, "K", None), dtype=float)
        if K.shape != (rules.size, 2, nb):
            raise ValueError(f"mrc.K must have shape ({rules.size}, 2, {nb}) for {rules.size} rules, got {K.shape}")
        if not np.all(np.isfinite(K)):
            raise ValueError("mrc.K must contain only finite numbers")
        K_w = getattr(mrc, "feedforward", None)
        K_w = np.zeros((rules.size, 2, ref.n_inputs)) if K_w is None else np.asarray(K_w, dtype=float)
        if K_w.shape != (rules.size, 2, ref.n_inputs):
            raise ValueError(f"mrc.feedforward must have shape ({rules.size}, 2, {ref.n_inputs}), got {K_w.shape}")
        if not np.all(np.isfinite(K_w)):
            raise ValueError("mrc.feedforward must contain only finite numbers")
        if coordinates not in ("absolute", "deviation"):
            raise ValueError(f"coordinates must be 'absolute' or 'deviation', got {coordinates!r}")
        if anti_windup is None:
            anti_windup = bool(getattr(mrc, "anti_windup", False))
        if partial_load is None:
            partial_load = bool(getattr(mrc, "partial_load", False))
        if derate is None:
            derate = bool(getattr(mrc, "derate", False))
        if derate and np.any(ref.F_r != 0.0):
            raise ValueError("derate=True needs a reference model without feedthrough (F_r = 0): the recorded "
                             "reference output could not see the derated reference")
        self.mrc = mrc
        self.reference = ref
        self.rules = rules
        self.K = K
        self.K_w = K_w
        self.anti_windup = bool(anti_windup)
        self.partial_load = bool(partial_load)
        self.derate = bool(derate)
        self.coordinates = coordinates
        self.n_ref = l
        self.state_names = tuple(ref.state_names) + ("x_I_omega_r", "x_I_T_g")
        self._aero = aero
        # the turbine of the operating points and of the fallback: the given table, else the
        # controller's own (``mrc.aero``), else the shipped NREL 5 MW table
        turbine_aero = aero if aero is not None else getattr(mrc, "aero", None)
        if turbine_aero is None and (coordinates == "deviation" or self.partial_load or self.derate):
            from .turbine import nrel5mw

            turbine_aero = _default_aero(nrel5mw())
        if coordinates == "deviation":
            ops = _rule_operating_points(turbine_aero, rules.tolist())
            self.law = PDCLaw.deviation(rules, K, ref, ops, turbine_aero.params, K_w=K_w)
        else:
            self.law = PDCLaw(rules, K, K_w=K_w)
        fallback = [0.0, 0.0, 0.0]
        if self.partial_load or self.derate:
            from .baseline import optimal_mode_constant

            p_pl = turbine_aero.params
            fallback = [p_pl.n_G, p_pl.beta_min + math.radians(1.0),
                        optimal_mode_constant(p_pl, turbine_aero) * p_pl.omega_g_rated**2 / p_pl.T_g_rated]
        # which integrator drives which input (for the anti-windup option)
        KI = np.abs(K[:, :, self.N_PLANT + l:]).sum(axis=0)
        self._aw_index = [int(np.argmax(KI[k])) for k in range(2)]
        from .baseline import DERATING_BAND

        head = [float(l), float(self.anti_windup), float(self.partial_load), *map(float, self._aw_index), *fallback,
                float(self.derate), *map(float, DERATING_BAND)]
        self.kernel_parameters = np.concatenate(
            [head, ref.A_r.ravel(), ref.E_r.ravel(), ref.C_r.ravel(), ref.F_r.ravel(), self.law.flat()])
        self._cp = self.kernel_parameters.tolist()

    #: Kind of compiled kernel that runs this controller (:mod:`wtmrc._kernel`).
    kernel_kind = 1

    @property
    def n_states(self) -> int:
        return len(self.state_names)

    def with_reference_time_constants(self, tau_omega_r=None, tau_T_g=None) -> "MRCPDCController":
        """A copy with another reference model and the same gains (``mrc.with_reference_time_constants``)."""
        if not hasattr(self.mrc, "with_reference_time_constants"):
            raise ValueError(f"{type(self.mrc).__name__} cannot change its reference time constants")
        mrc = self.mrc.with_reference_time_constants(tau_omega_r=tau_omega_r, tau_T_g=tau_T_g)
        return MRCPDCController(mrc, anti_windup=self.anti_windup, coordinates=self.coordinates, aero=self._aero,
                                partial_load=self.partial_load, derate=self.derate)

    def gain(self, z: float) -> np.ndarray:
        """Blended gain ``sum_i h_i(z) K_bar_i`` (2, 4 + l + 2), memberships saturating."""
        return self.law.gain_at(z)

    def initial_state(self, x_plant0, u0, z0, refs0):
        x0 = np.asarray(_as_float_list("x_plant0", x_plant0, 4))
        u0 = np.asarray(_as_float_list("u0", u0, 2))
        from ._kernel import PY

        w0 = _as_float_list("refs0", refs0, 2)
        w0 = np.array([w0[0], PY.mrc_torque_reference(self._cp, x0[1], w0[0], w0[1])])
        z0 = check_finite("z0", z0)
        ref = self.reference
        xr0 = -np.linalg.solve(ref.A_r, ref.E_r @ w0)
        n, l = self.N_PLANT, self.n_ref
        law = self.law
        h = law.weights(z0)
        Kb = law.gain(h)
        xb_off, u_off = law.offsets(z0)
        KbI = Kb[:, n + l:]
        u_off = u_off + np.tensordot(h, law.K_w, axes=1) @ (w0 - law.w0)
        # u0 = u_off - Kb (x_bar - x_bar_off), solved for the integrator part of x_bar
        rhs = (u_off - u0) - Kb[:, :n] @ (x0 - xb_off[:n]) - Kb[:, n:n + l] @ (xr0 - xb_off[n:n + l])
        if abs(np.linalg.det(KbI)) < 1e-12 * max(1.0, np.abs(KbI).max()) ** 2:
            raise ValueError(
                f"the integral gain at z0 = {z0:g} m/s is singular, K_I = {(-KbI).tolist()}: "
                "no integrator state gives a bumpless start"
            )
        xI0 = np.linalg.solve(KbI, rhs) + xb_off[n + l:]
        return xr0.tolist() + xI0.tolist()

    # The protocol methods run the kernel's own functions (their Python twins, wtmrc._kernel.PY):
    # the simulator runs the compiled ones on the same parameters.
    @staticmethod
    def _s(xc, x_plant, z):
        return [float(a) for a in x_plant] + [float(a) for a in xc] + [float(z)]

    def command(self, t, xc, x_plant, z, refs):
        from ._kernel import PY

        return PY.mrc_command(self._cp, self._s(xc, x_plant, z), float(z), refs[0], refs[1])

    def reference_output(self, t, xc, refs):
        from ._kernel import PY

        return PY.mrc_output(self._cp, [0.0] * 4 + [float(a) for a in xc], refs[0], refs[1])

    def derivatives(self, t, xc, x_plant, z, refs, u_cmd, u_applied):
        from ._kernel import PY

        s = self._s(xc, x_plant, z)
        out = [0.0] * len(s)
        PY.mrc_derivatives(self._cp, s, float(z), refs[0], refs[1], u_cmd[0], u_cmd[1], u_applied[0],
                           u_applied[1], out)
        return out[4:-1]


# ======================================================================================
# Reference signals and grid faults
# ======================================================================================


@dataclass(frozen=True)
class Steps:
    """A piecewise-constant signal: ``initial`` until ``times[0]``, then ``values[k]`` from ``times[k]``.

    Parameters
    ----------
    initial : float
        Value before the first step.
    times : sequence of float
        Step times in s, strictly increasing, ``>= 0``.
    values : sequence of float
        Value from each step time on; same length as ``times``.
    """

    initial: float
    times: tuple = ()
    values: tuple = ()

    def __post_init__(self):
        object.__setattr__(self, "initial", check_finite("initial", self.initial))
        times = tuple(float(t) for t in self.times)
        values = tuple(float(v) for v in self.values)
        if len(times) != len(values):
            raise ValueError(f"times and values must have the same length, got {len(times)} and {len(values)}")
        for k, t in enumerate(times):
            if not math.isfinite(t) or t < 0:
                raise ValueError(f"step times must be finite and >= 0 s, got {t!r} at index {k}")
            if k and t <= times[k - 1]:
                raise ValueError(f"step times must be strictly increasing, got {times}")
        for k, v in enumerate(values):
            if not math.isfinite(v):
                raise ValueError(f"step values must be finite, got {v!r} at index {k}")
        object.__setattr__(self, "times", times)
        object.__setattr__(self, "values", values)

    def at(self, t: float) -> float:
        """Value at time ``t`` (a step at ``t_k`` is in force from ``t_k`` on)."""
        k = bisect.bisect_right(self.times, t)
        return self.initial if k == 0 else self.values[k - 1]

    __call__ = at

    def sample(self, t) -> np.ndarray:
        """Values at the times ``t`` (array), as :meth:`at` (a step at ``t_k`` in force from ``t_k`` on)."""
        k = np.searchsorted(np.asarray(self.times, dtype=float), np.asarray(t, dtype=float), side="right")
        return np.concatenate([[self.initial], np.asarray(self.values, dtype=float)])[k]

    def scaled(self, factor: float) -> "Steps":
        """The same steps with every value multiplied by ``factor``."""
        return Steps(self.initial * factor, self.times, tuple(v * factor for v in self.values))


@dataclass(frozen=True)
class References:
    """The reference signal ``w = [omega_r_ref, T_g_ref]`` in SI (rad/s, N m)."""

    rotor_speed: Steps
    generator_torque: Steps

    def __post_init__(self):
        for name in ("rotor_speed", "generator_torque"):
            if not isinstance(getattr(self, name), Steps):
                raise ValueError(f"References.{name} must be a Steps, got {type(getattr(self, name)).__name__}")
        if self.rotor_speed.initial <= 0 or any(v <= 0 for v in self.rotor_speed.values):
            raise ValueError("the rotor-speed reference must stay > 0 rad/s")

    @classmethod
    def constant(cls, rotor_speed: float, generator_torque: float) -> "References":
        """Constant references (rad/s, N m)."""
        return cls(Steps(rotor_speed), Steps(generator_torque))

    @classmethod
    def per_unit(cls, params, rotor_speed=1.0, generator_torque=1.0) -> "References":
        """References in per unit of rated rotor speed and rated generator torque.

        ``rotor_speed`` and ``generator_torque`` are each a number or a
        :class:`Steps` in p.u.
        """
        def steps(v):
            return v if isinstance(v, Steps) else Steps(float(v))

        return cls(
            steps(rotor_speed).scaled(params.omega_r_rated), steps(generator_torque).scaled(params.T_g_rated)
        )

    def at(self, t: float) -> tuple[float, float]:
        return (self.rotor_speed.at(t), self.generator_torque.at(t))

    @property
    def step_times(self) -> tuple[float, ...]:
        return tuple(sorted(set(self.rotor_speed.times) | set(self.generator_torque.times)))


#: Treatments of a grid-fault interval (see the module docstring).
GRID_FAULT_MODES = ("lift-limits", "keep-limits", "remove-torque")


@dataclass(frozen=True)
class GridFault:
    """A grid-fault interval ``[start, end)`` in s and its treatment.

    Parameters
    ----------
    start, end : float
        ``0 <= start < end``.
    mode : {"lift-limits", "keep-limits", "remove-torque"}
        ``"lift-limits"`` (default): inside the interval the torque demand's
        rate limit and range are lifted (any value); the generator torque stays
        within ``[0, T_g_max]``.
        ``"keep-limits"``: the turbine's limits apply throughout.
        ``"remove-torque"``: the generator torque is held at 0 inside the
        interval (the grid removes it), the demand's limits lifted as for
        ``"lift-limits"``.
    """

    start: float
    end: float
    mode: str = "lift-limits"

    def __post_init__(self):
        s = check_positive("start", self.start, allow_zero=True)
        e = check_finite("end", self.end)
        if e <= s:
            raise ValueError(f"a grid fault must end after it starts, got start={s:g} s, end={e:g} s")
        if self.mode not in GRID_FAULT_MODES:
            raise ValueError(f"mode must be one of {GRID_FAULT_MODES}, got {self.mode!r}")
        object.__setattr__(self, "start", s)
        object.__setattr__(self, "end", e)

    def active(self, t: float) -> bool:
        """Whether ``t`` lies inside the interval."""
        return self.start <= t < self.end


# ======================================================================================
# Fast scalar evaluation of the torque coefficient
# ======================================================================================


class _OutsideTable(Exception):
    """Raised inside the integrator when (tsr, pitch) leaves the rotor-performance table."""


class PiecewiseBicubic:
    """Scalar evaluation of a bicubic interpolating spline, cell by cell.

    A :class:`scipy.interpolate.RectBivariateSpline` of degree 3 in both
    variables is a polynomial of degree 3 in each variable on every cell
    between neighbouring knots. This class builds, once, the 16 polynomial
    coefficients of every cell (from 4 x 4 values of the spline inside the
    cell, an exact fit) and then evaluates one point with a bisection and a
    two-dimensional Horner scheme on Python floats: about 1 us per call,
    against about 10 us for ``RectBivariateSpline.ev`` on a scalar (numpy
    overhead). ``__call__`` returns the same values as the spline to
    rounding (tested to 1e-12 relative).

    Parameters
    ----------
    x, y : array_like
        Grid of the table (strictly increasing), e.g. TSR and pitch (rad).
    values : array_like, shape (len(x), len(y))
        Table values.

    Notes
    -----
    Points outside ``[x[0], x[-1]] x [y[0], y[-1]]`` raise
    :class:`ValueError` (the simulation turns that into a divergence
    report); the spline itself is the same as
    :class:`wtmrc.turbine.RotorPerformance` uses (``kx = ky = 3``, ``s = 0``).
    """

    def __init__(self, x, y, values):
        from scipy.interpolate import RectBivariateSpline

        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        spline = RectBivariateSpline(x, y, np.asarray(values, dtype=float), kx=3, ky=3, s=0)
        self.spline = spline
        tx, ty = spline.get_knots()
        bx, by = np.unique(tx), np.unique(ty)
        frac = np.array([0.125, 0.375, 0.625, 0.875])
        nx, ny = bx.size - 1, by.size - 1
        hx, hy = np.diff(bx), np.diff(by)
        # sample points inside every cell, offsets from the cell's lower corner
        ox = hx[:, None] * frac[None, :]  # (nx, 4)
        oy = hy[:, None] * frac[None, :]  # (ny, 4)
        px = bx[:-1, None] + ox
        py = by[:-1, None] + oy
        F = spline(px.ravel(), py.ravel(), grid=True).reshape(nx, 4, ny, 4)
        # Vandermonde in local offsets: F[i,a,j,b] = sum_pq C[i,j,p,q] ox[i,a]^p oy[j,b]^q
        Vx = ox[:, :, None] ** np.arange(4)  # (nx, 4, 4)
        Vy = oy[:, :, None] ** np.arange(4)
        iVx = np.linalg.inv(Vx)
        iVy = np.linalg.inv(Vy)
        C = np.einsum("ipa,iajb,jqb->ijpq", iVx, F, iVy)
        self._bx = bx.tolist()
        self._by = by.tolist()
        self._cells = [[tuple(C[i, j].ravel().tolist()) for j in range(ny)] for i in range(nx)]
        self._nx1, self._ny1 = nx - 1, ny - 1
        self.x_range = (float(bx[0]), float(bx[-1]))
        self.y_range = (float(by[0]), float(by[-1]))
        #: ``(x knots, y knots, cells (nx ny 16,))`` and the number of y cells: what the kernel's
        #: :func:`wtmrc._kernel.bicubic` evaluates (the simulator passes these arrays).
        self.arrays = (np.ascontiguousarray(bx), np.ascontiguousarray(by), np.ascontiguousarray(C.reshape(-1)))
        self.ny = int(ny)
        self._flat = self.arrays[2].tolist()

    def __call__(self, x: float, y: float) -> float:
        from ._kernel import PY

        bx, by = self._bx, self._by
        if not (bx[0] <= x <= bx[-1] and by[0] <= y <= by[-1]):
            raise ValueError(
                f"tip-speed ratio {x:.6g}, pitch {y:.6g} rad lies outside the rotor-performance table "
                f"(tip-speed ratio {bx[0]:g} .. {bx[-1]:g}, pitch {by[0]:.6g} .. {by[-1]:.6g} rad)"
            )
        return PY.bicubic(bx, by, self._flat, self.ny, x, y)


# ======================================================================================
# Operating points
# ======================================================================================


# ======================================================================================
# Result
# ======================================================================================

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
        self._data = {k: np.asarray(data[k], dtype=float) for k in COLUMNS}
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
            raise KeyError(f"no column {name!r}; columns are {', '.join(COLUMNS)}") from None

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
        """Write the columns of :data:`COLUMNS` as CSV (header row, then one row per sample).

        Numbers use Python's shortest round-trip representation. The file is
        written to a temporary file and renamed into place (:func:`wtmrc._io.atomic_write`).
        """
        from ._io import atomic_write

        cols = [self._data[k].tolist() for k in COLUMNS]
        with atomic_write(path) as fh:  # a failed write leaves any previous file as it was
            fh.write(",".join(COLUMNS) + "\n")
            fh.writelines(",".join(repr(c[i]) for c in cols) + "\n" for i in range(len(cols[0])))

    def __repr__(self) -> str:
        t = self._data["time"]
        span = f"t = {t[0]:g} .. {t[-1]:g} s" if t.size else "empty"
        return f"SimulationResult({t.size} samples, {span}, diverged={self.diverged}, message={self.message!r})"


# ======================================================================================
# Simulation
# ======================================================================================

PLANT_STATE_NAMES = ("omega_r", "omega_g", "delta_theta", "T_g", "premise")


def _wind_function(wind):
    from .wind import WindSeries

    if isinstance(wind, WindSeries):
        return wind.at, wind
    if isinstance(wind, (int, float)) and not isinstance(wind, bool):
        v = check_positive("wind", wind)
        return (lambda t: v), None
    raise ValueError(f"wind must be a WindSeries or a wind speed in m/s (> 0), got {type(wind).__name__}")


def plant_derivative(x, u, v, *, params=None, aero=None, tau_T_g_act=None) -> np.ndarray:
    """The simulator's plant derivative ``dx/dt`` at one point, through the code :func:`simulate` runs.

    ``x = [omega_r, omega_g, delta_theta, T_g]``, ``u = [beta, T_g_d]`` (rad, N m),
    wind speed ``v`` (m/s); the actuator limits are not applied (a state inside
    ``(0, T_g_max)``). For tests against :class:`wtmrc.models.DriveTrainActuatorModel`.
    """
    from .turbine import Aerodynamics, nrel5mw

    p = nrel5mw() if params is None else params
    aero = Aerodynamics(p) if aero is None else aero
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
    dt: float = 0.01,
    output_dt: float = 0.02,
    tau_premise: float = 2.0,
    tau_T_g_act: float | None = None,
    beta_max: float = math.radians(90.0),
    rotor_speed_limit: float = 1.3,
    initial_wind: float | None = None,
    raise_on_divergence: bool = False,
) -> SimulationResult:
    """Simulate the nonlinear turbine under ``controller``.

    Parameters
    ----------
    controller : Controller
        E.g. ``MRCPDCController(wtmrc.design.paper_controller())``.
    wind : WindSeries or float
        Hub-height wind speed: a series (constant, steps, gust, turbulence,
        a user's CSV via :meth:`wtmrc.wind.WindSeries.from_csv`) or a constant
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
    raise_on_divergence : bool
        ``False`` (default): a divergence ends the run and is reported in the
        result (``diverged``, ``diverged_at``, ``message``, ``final_state``).
        ``True``: raise :class:`wtmrc.exceptions.SimulationDiverged` (its
        ``result`` attribute holds the partial result).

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
    (:func:`wtmrc.turbine.operating_point`), the premise at the initial wind speed and the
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
            duration=duration, references=references, params=params, aero=aero, grid_faults=grid_faults,
            tau_premise=tau_premise, tau_T_g_act=tau_T_g_act, beta_max=beta_max,
            rotor_speed_limit=rotor_speed_limit, initial_wind=initial_wind))],
        dt=dt, output_dt=output_dt, raise_on_divergence=raise_on_divergence,
    )[0]


#: Keywords of :func:`simulate` that a run of :func:`simulate_batch` may set for itself.
RUN_OPTIONS = ("duration", "references", "params", "aero", "grid_faults", "tau_premise", "tau_T_g_act",
               "beta_max", "rotor_speed_limit", "initial_wind", "dt", "output_dt")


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

_CQ_CACHE: dict = {}  # content hash of a c_Q table -> its PiecewiseBicubic (a few tables per process)


def _cq_of(aero) -> PiecewiseBicubic:
    """The :class:`PiecewiseBicubic` of ``aero``'s c_Q table, built once per table content."""
    import hashlib

    perf = aero.performance
    h = hashlib.sha1()
    for arr in (perf.tsr, perf.pitch, perf.cq):
        h.update(np.ascontiguousarray(arr, dtype=float).tobytes())
    key = h.hexdigest()
    cq = _CQ_CACHE.get(key)
    if cq is None:
        if len(_CQ_CACHE) >= 16:
            _CQ_CACHE.clear()
        cq = _CQ_CACHE[key] = PiecewiseBicubic(perf.tsr, perf.pitch, perf.cq)
    return cq


_AERO_CACHE: dict = {}  # TurbineParameters -> Aerodynamics with the shipped table


def _default_aero(params):
    """``Aerodynamics(params)`` (the shipped table), read once per parameter set."""
    from .turbine import Aerodynamics

    aero = _AERO_CACHE.get(params)
    if aero is None:
        if len(_AERO_CACHE) >= 16:
            _AERO_CACHE.clear()
        aero = _AERO_CACHE[params] = Aerodynamics(params)
    return aero


_OFFSET_CACHE: dict = {}  # (id(aero), rules) -> (aero, operating points (x_0, u_0) of the rules)


def _rule_operating_points(aero, rules) -> list:
    """``(x_0,i, u_0,i)`` of :class:`wtmrc.models.DriveTrainActuatorModel` at each rule's steady state."""
    from .models import DriveTrainActuatorModel
    from .turbine import steady_state

    key = (id(aero), tuple(rules))
    hit = _OFFSET_CACHE.get(key)
    if hit is not None and hit[0] is aero:
        return hit[1]
    model = DriveTrainActuatorModel(aero.params, aero)
    ops = [tuple(a.copy() for a in model.equilibrium(steady_state(aero, v))[:2]) for v in rules]
    if len(_OFFSET_CACHE) >= 64:
        _OFFSET_CACHE.clear()
    _OFFSET_CACHE[key] = (aero, ops)
    return ops


class _Run:
    """One run of a batch: its checked arguments, initial state and the kernel's input rows."""


def _prepare(controller, wind, dt, output_dt, every, *, duration=None, references=None, params=None, aero=None,
             grid_faults=(), tau_premise=2.0, tau_T_g_act=None, beta_max=math.radians(90.0),
             rotor_speed_limit=1.3, initial_wind=None) -> _Run:
    """Check one run's arguments (all before any work) and build its initial state and input rows."""
    from . import _kernel as K
    from .turbine import nrel5mw

    for name in ("initial_state", "command", "derivatives", "reference_output"):
        if not callable(getattr(controller, name, None)):
            raise ValueError(f"controller must implement the Controller protocol; it has no method {name!r}")
    p = nrel5mw() if params is None else params
    if aero is None:
        aero = _default_aero(p)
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
        raise ValueError(f"references must be a References, got {type(refs).__name__}")
    faults = tuple(grid_faults)
    for f in faults:
        if not isinstance(f, GridFault):
            raise ValueError(f"grid_faults must hold GridFault objects, got {type(f).__name__}")
    n_steps = check_size("simulation steps", math.ceil(duration / dt - 1e-9), MAX_SIM_STEPS,
                         f"duration / dt = {duration:g} s / {dt:g} s")
    if output_dt > duration:
        raise ValueError(f"output_dt must not exceed duration = {duration:g} s (one sample only), got {output_dt!r}")

    # ---------------------------------------------------------------- initial state
    v0 = wind_at(0.0) if initial_wind is None else check_positive("initial_wind", initial_wind)
    w0 = refs.at(0.0)
    op = operating_point(aero, v0, w0[0], w0[1])
    if op.pitch > beta_hi:
        raise ValueError(
            f"beta_max = {beta_hi:.6g} rad ({math.degrees(beta_hi):.4g} deg) lies below the pitch of the initial "
            f"steady state, {op.pitch:.6g} rad ({math.degrees(op.pitch):.4g} deg) at {v0:g} m/s: the run would "
            "start with a pitch jump that ignores the rate limit; raise beta_max or lower the initial wind"
        )
    n, kS, dS, R = p.n_G, p.k_S, p.d_S, p.R
    x = [op.rotor_speed, op.rotor_speed * n, op.generator_torque / (kS * n), op.generator_torque]
    z = float(v0)
    u0 = (op.pitch, op.generator_torque)
    xc = [float(a) for a in controller.initial_state(tuple(x), u0, z, w0)]
    if len(xc) != len(getattr(controller, "state_names", ())):
        raise ValueError(
            f"controller.initial_state returned {len(xc)} states but controller.state_names has "
            f"{len(getattr(controller, 'state_names', ()))}"
        )

    # ---------------------------------------------------------------- kernel rows
    run = _Run()
    run.controller, run.series, run.params, run.faults, run.op = controller, series, p, faults, op
    run.n_steps, run.limit, run.tau_z, run.tau_a, run.v0 = n_steps, limit, tau_z, tau_a, v0
    run.duration = duration
    run.dt, run.output_dt, run.every = dt, output_dt, every
    run.cq = _cq_of(aero)
    run.state0 = x + xc + [z]  # the kernel's order: x_bar = [x, x_c] first, the premise last
    run.u0 = u0
    from .baseline import PIBaseline

    # the built-in controllers (not subclasses, which may override the law) run compiled, and so do
    # they on estimated measurements where the wrapper's estimators have a compiled form
    compiled = K.HAVE_NUMBA and type(controller) in (MRCPDCController, PIBaseline)
    run.kind = controller.kernel_kind if compiled else K.KIND_PYTHON
    run.cp = controller.kernel_parameters if compiled else np.zeros(1)
    run.est = np.zeros(1)
    if K.HAVE_NUMBA and not compiled and callable(getattr(controller, "kernel_estimator", None)):
        est = controller.kernel_estimator(p, aero, dt, n_steps)
        if est is not None:
            run.kind = controller.controller.kernel_kind + K.ESTIMATED
            run.cp = controller.controller.kernel_parameters
            run.est = est
    row = np.zeros(K.P_SIZE)
    row[:10] = plant_coefficients(p, tau_a)
    row[K.P_K_AERO] = 0.5 * p.rho * math.pi * R**3
    row[K.P_R] = R
    row[K.P_T_MAX] = p.T_g_max
    row[K.P_BETA_LO] = p.beta_min
    row[K.P_BETA_HI] = beta_hi
    row[K.P_D_BETA] = p.beta_rate_max * dt
    row[K.P_D_T] = p.T_g_rate_max * dt
    row[K.P_OMEGA_MAX] = limit * p.omega_r_rated
    row[K.P_TAU_Z] = tau_z
    row[K.P_ETA] = p.eta_el
    row[K.P_N], row[K.P_KS], row[K.P_DS] = n, kS, dS
    run.plant = row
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
    return run


def simulate_batch(runs, *, dt: float = 0.01, output_dt: float = 0.02,
                   raise_on_divergence: bool = False, threads: int = 1) -> list[SimulationResult]:
    """Simulate several runs in lockstep: one time loop, each run with its own divergence flag.

    Parameters
    ----------
    runs : sequence of ``(controller, wind)`` or ``(controller, wind, options)``
        One entry per run. ``controller`` and ``wind`` as for :func:`simulate`;
        ``options`` a dict of :func:`simulate` keywords for this run only
        (:data:`RUN_OPTIONS`: ``duration``, ``references``, ``params``,
        ``aero``, ``grid_faults``, ``tau_premise``, ``tau_T_g_act``,
        ``beta_max``, ``rotor_speed_limit``, ``initial_wind``, and ``dt``,
        ``output_dt`` to override the batch's), e.g. the ``options`` of
        :meth:`wtmrc.turbines.Turbine.simulation_options` plus a scenario's.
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
        (default 1: one thread, the lockstep loop; a Monte Carlo that already
        runs one process per core should keep it). At most the number of
        threads numba has (``numba.config.NUMBA_NUM_THREADS``, the cores).
        With numba's default (workqueue) threading layer, do not call with
        ``threads > 1`` from several Python threads at once.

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
    rotor-performance table agree are integrated in lockstep by one call of the
    kernel (:func:`wtmrc._kernel.run_batch`,
    compiled with numba for :class:`MRCPDCController`; any other controller
    runs through the same loop as Python and its own methods). Runs that differ
    there are integrated in separate groups; a run that diverges stops while
    the others go on.
    """
    from . import _kernel as K
    from .exceptions import SimulationDiverged

    steps = _check_steps(dt, output_dt)
    from ._validation import check_int_in_range

    threads = check_int_in_range("threads", threads, 1, _max_threads())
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
        try:
            own = steps
            if "dt" in options or "output_dt" in options:
                own = _check_steps(options.pop("dt", steps[0]), options.pop("output_dt", steps[1]))
            prepared.append(_prepare(entry[0], entry[1], *own, **options))
        except ValueError as exc:
            if len(runs) == 1:
                raise
            raise type(exc)(f"runs[{i}]: {exc}") from None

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


def _max_threads() -> int:
    try:
        from numba import config

        return max(1, int(config.NUMBA_NUM_THREADS))
    except ImportError:  # pragma: no cover
        return 1


def _padded(rows) -> np.ndarray:
    """The 1-D arrays ``rows`` as the rows of one array, zero-padded to the longest."""
    out = np.zeros((len(rows), max(r.size for r in rows)))
    for i, r in enumerate(rows):
        out[i, :r.size] = r
    return out


def _integrate(K, group, kind, n_steps, ns, dt, every, threads=1):
    """Run one group through the kernel; per run ``(records (n, 18), status, stop, info, state, u)``."""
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
    cq = group[0].cq
    if kind == K.KIND_PYTHON:
        args = [[r.controller for r in group], CP.tolist(), P.tolist(), tuple(a.tolist() for a in cq.arrays),
                WIND.tolist(), REFS.tolist(), FAULT.tolist(), S.tolist(), U.tolist(), REC.tolist(),
                NREC.tolist(), STATUS.tolist(), STOP.tolist(), INFO.tolist(), work.tolist()]
        objs, CPl, Pl, cql, Wl, Rl, Fl, Sl, Ul, RECl, NRl, STl, SPl, INl, wl = args
        K.PY.run_batch(kind, CPl, objs, Pl, cql, cq.ny, Wl, Rl, Fl, Sl, Ul, n_steps, dt, every,
                       RECl, NRl, STl, SPl, INl, wl, EST.tolist())
        S, U, NREC, STATUS, STOP, INFO = (np.array(a) for a in (Sl, Ul, NRl, STl, SPl, INl))
        REC = np.array(RECl)
    elif threads > 1 and N > 1:
        import numba

        before = numba.get_num_threads()
        numba.set_num_threads(min(threads, N))
        try:
            K.run_batch_threads(kind, CP, P, cq.arrays, cq.ny, WIND, REFS, FAULT, S, U, n_steps, dt, every,
                                REC, NREC, STATUS, STOP, INFO, np.zeros((N, 6, ns)), EST)
        finally:
            numba.set_num_threads(before)
    else:
        K.run_batch(kind, CP, np.zeros(1), P, cq.arrays, cq.ny, WIND, REFS, FAULT, S, U, n_steps, dt, every,
                    REC, NREC, STATUS, STOP, INFO, work, EST)
    if kind > K.ESTIMATED:  # the estimators' state and history go back to their wrappers
        for i, r in enumerate(group):
            r.controller.kernel_finished(EST[i, :r.est.size])
    return [(REC[i, :NREC[i] * K.N_COLUMNS].reshape(-1, K.N_COLUMNS), int(STATUS[i]), float(STOP[i]),
             INFO[i].tolist(), S[i].tolist(), U[i].tolist()) for i in range(N)]


def _result(run, out) -> SimulationResult:
    from . import _kernel as K

    rec, status, stop, info, s, u = out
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
    return SimulationResult(data, diverged=status != K.OK, diverged_at=diverged_at, message=message,
                            final_state=final, info=info_d)
