"""Gain-scheduled PI baseline: the industry-standard full-load controller.

A collective-pitch PI controller on the generator-speed error, scheduled on
the blade pitch, with constant generator torque (or, as an option, constant
power) above rated. It is tuned by pole placement on our own linearisation of
the same rotor-performance table the MRC design uses, with the pole-placement rule of NREL's
ROSCO toolbox (Abbas et al., "A reference open-source controller for fixed and
floating offshore wind turbines", Wind Energ. Sci. 7, 53-73, 2022; ROSCO's
NREL 5 MW tuning uses ``omega_pc = 0.6 rad/s``, ``zeta_pc = 0.7``). The code
here is our own; only the rule is ROSCO's. Below rated wind the torque falls
back on the NREL 5 MW baseline's region-2 / 2.5 law (:class:`PIBaseline`,
``partial_load``), so that a lull does not stall the rotor.

Derivation (our sign convention)
--------------------------------
The stiff drive train (:class:`wtmrc.plant.OneMassModel`) with constant
generator torque, linearised at a full-load operating point
``(v_0, omega_r0, beta_0)`` and frozen there, is

.. math:: \\dot{\\delta\\omega_r} = A\\,\\delta\\omega_r + B_\\beta\\,\\delta\\beta,
          \\qquad A = \\frac{\\partial T_r/\\partial\\omega_r}{J},
          \\quad B_\\beta = \\frac{\\partial T_r/\\partial\\beta}{J},

with ``J = J_r + n_G**2 J_g`` the drive-train inertia referred to the rotor
(both partials are negative in full load). The controller measures the
generator speed ``omega_g = n_G omega_r`` and acts on the error

.. math:: e = \\omega_{g,\\mathrm{ref}} - \\omega_g = -n_G\\,\\delta\\omega_r
          \\quad(\\text{reference minus measurement, rad/s}),

.. math:: \\beta = \\beta_I + K_P\\,e, \\qquad \\dot\\beta_I = K_I\\,e .

(the integral gain sits inside the integral, as in ROSCO, so a change of the
scheduled gain does not make the pitch jump). Then ``delta beta = K_P e +
K_I int e dt`` and, differentiating the plant once,

.. math:: \\ddot{\\delta\\omega_r} = (A - n_G B_\\beta K_P)\\,\\dot{\\delta\\omega_r}
          - n_G B_\\beta K_I\\,\\delta\\omega_r ,

so the characteristic polynomial of the frozen closed loop is

.. math:: s^2 + (n_G B_\\beta K_P - A)\\,s + n_G B_\\beta K_I .

Matching it to ``s**2 + 2 zeta omega_n s + omega_n**2`` gives ROSCO's rule

.. math:: K_P = \\frac{2\\zeta\\omega_n + A}{n_G B_\\beta}, \\qquad
          K_I = \\frac{\\omega_n^2}{n_G B_\\beta} .

Sign convention: with ``e = omega_g,ref - omega_g`` and ``B_beta < 0`` both
gains are **negative** (an overspeed, ``e < 0``, pitches towards feather),
which is also how ROSCO's ``DISCON.IN`` lists ``PC_GS_KP`` and ``PC_GS_KI``.
Units, as ROSCO states them: ``K_P`` in s (rad of pitch per rad/s of generator
speed), ``K_I`` dimensionless (rad of pitch per rad of integrated generator
speed). ``K_P < 0`` needs ``2 zeta omega_n + A > 0``, i.e. the aerodynamic
damping ``-A`` below ``2 zeta omega_n = 0.84 rad/s``; it is 0.05 to 0.53 rad/s
over the NREL 5 MW full-load region.

The gains are computed at the steady states of a wind-speed grid and scheduled
on the pitch of those steady states (the pitch is a monotonic function of the
wind speed in full load); between grid points they are interpolated linearly,
outside the grid the end values are held (as ROSCO does).

Constant power: with ``T_g = P / omega_g`` the torque falls when the speed
rises, ``d T_g / d omega_r = -n_G T_g0 / omega_g0``, which adds
``+ n_G**2 T_g0 / (J omega_g0) = n_G T_g0 / (J omega_r0)`` (about
+0.075 1/s at rated) to ``A``. ROSCO's tuning adds its own version of this term,
``P_rated / (J omega_r,rated**2)`` with the electrical rated power (0.071 1/s),
when the turbine's ROSCO controller runs constant power (``VS_ConstPower = 1``,
as ROSCO's NREL 5 MW does), so its shipped NREL 5 MW gains are tuned on the
constant-power plant. :func:`tune_pitch_pi`'s default ``"exact"`` schedule is
tuned on the constant-torque plant in either torque mode (``pi-cp`` too);
``schedule="rosco", constant_power=True`` follows ROSCO.
:meth:`PIGainSchedule.closed_loop_poles` reports where the poles then are.
"""

from __future__ import annotations

import math

import numpy as np

from wtmrc._validation import check_finite, check_positive
from wtmrc.control.laws import KIND_PI, PI_LAW_FALLBACK, PI_LAW_NREL, pi_command, pi_derivatives
from wtmrc.control.laws import pi_gains as _law_gains
from wtmrc.control.protocol import FlatLawController
from wtmrc.control.pi_tuning import (
    SCHEDULE_VARIABLES,
    TORQUE_MODES,
    PIGainSchedule,
    tune_pitch_pi,
)
from wtmrc.plant.operating_strategy import SLIP_SPEED_RATIO, operating_strategy, optimal_mode_constant
from wtmrc.plant.turbine import Aerodynamics, TurbineParameters, default_aerodynamics, nrel5mw


#: The partial-load law of :class:`PIBaseline` that is the operating strategy's (regions 1.5 / 2 / 2.5).
PARTIAL_LOAD_NREL = "nrel"
#: Allowed values of ``PIBaseline(partial_load=...)`` and their codes in the kernel's row.
_LAW_CODES = {False: 0.0, True: PI_LAW_FALLBACK, PARTIAL_LOAD_NREL: PI_LAW_NREL}


def _check_partial_load(value):
    """``value`` as a key of :data:`_LAW_CODES` (a bool or ``"nrel"``), else ``ValueError``."""
    if isinstance(value, (bool, np.bool_, int, np.integer)) and value in (0, 1):
        return bool(value)
    if value == PARTIAL_LOAD_NREL:
        return PARTIAL_LOAD_NREL
    raise ValueError(f"partial_load must be True, False or {PARTIAL_LOAD_NREL!r}, got {value!r}")


class PIBaseline(FlatLawController):
    """Gain-scheduled PI pitch controller plus constant torque (or power): a :class:`wtmrc.control.Controller`.

    Pitch (module docstring for the derivation and the sign convention)::

        e      = n_G omega_r,ref - omega_g          (generator speed error, rad/s)
        beta   = beta_I + K_P(s) e                  (command, rad; the simulator limits it)
        dbeta_I/dt = K_I(s) e                       (anti-windup: see below)

    with ``omega_r,ref`` the rotor-speed reference ``w[0]`` (steps; no
    reference model) and ``omega_g`` the measured generator speed, the same
    ideal measurement the MRC controller gets (optionally through a first-order
    low-pass filter, ``speed_filter_tau``). The scheduling variable ``s`` is

    * ``"pitch"`` (default, as ROSCO): the integrator state ``beta_I``, which
      is the low-frequency part of the pitch command and equals the pitch in
      steady state; the gains are interpolated over :attr:`PIGainSchedule.pitch`;
    * ``"premise"``: the filtered wind speed ``z`` the MRC controller's
      memberships use, interpolated over :attr:`PIGainSchedule.wind_speed`.

    Outside the schedule the end gains are held.

    Generator torque demand (above rated there is no torque loop):

    * ``"constant_torque"`` (default): ``T_g,d = T_g,ref`` (the reference signal
      ``w[1]``, steps), so a torque-reference step reaches the generator
      through the actuator lag and rate limit only;
    * ``"constant_power"``: ``T_g,d = T_g,ref n_G omega_r,ref / omega_g``, the
      torque that keeps the power at its reference value (ROSCO's
      ``VS_ConstPower``).

    Partial-load fallback (``partial_load=True``, default): when the
    pitch command ``beta`` is within 1 deg of fine pitch and the generator
    speed is below its reference, the wind is below rated and a pitch loop
    alone cannot hold the speed; then the torque demand is limited to the NREL
    5 MW baseline's region-2 / 2.5 law (Jonkman et al. 2009, NREL/TP-500-38060,
    section 7.4: region 3 when the pitch is at least 1 deg above fine pitch or
    the speed at rated), written relative to the references,
    ``r = omega_g / (n_G omega_r,ref)``::

        T_g,d = min(T_g,d, T_g,ref * max(c_2 r**2, (r - r_s) / (1 - r_s)))

    with ``c_2 = K omega_g,rated**2 / T_g,rated``, ``K = rho pi R**5 c_P,max /
    (2 lambda*^3 n_G**3)`` the optimal-mode constant from the table's peak
    power coefficient at fine pitch (0.77 for this table), and ``r_s = 1/1.1``
    (the line of region 2.5 reaches zero torque at the synchronous speed of a
    10 % slip, as in Jonkman's baseline). With rated references this is
    Jonkman's law; above rated it is inactive. Without it
    (``partial_load=False``) the constant torque stalls the rotor in a deep
    lull (the 12 m/s turbulence reaches 5.5 m/s).

    ``partial_load="nrel"``: the same condition, with the operating strategy's law in place of
    the fallback, ``T_g,d = min(T_g,d, T_g(omega_g))``, ``T_g`` the NREL 5 MW baseline's law of
    regions 1.5, 2 and 2.5 (:func:`wtmrc.plant.operating_strategy.torque_law`, the law whose steady
    states :func:`wtmrc.plant.operating_strategy.strategy_operating_point` solves for), in absolute
    terms (not relative to the references): the whole-region scenario ``production`` runs it, at
    rated references. The fallback (``True``) differs from it only below 871 rpm, region 1.5, where
    it keeps the parabola (at rated references; also by rounding, as it is written relative to them).

    A run that starts below rated (the pitch at fine and the speed below its reference, as the
    strategy's steady state below rated is) starts with the integrator at fine pitch and the command
    below it, which the simulator's pitch limit holds at fine.

    Anti-windup (ROSCO's): ``beta_I`` is held inside ``[beta_min, beta_max]``
    (its derivative is zeroed at a bound when it points outwards); in
    addition, with ``conditional_integration=True`` (default) integration
    stops while the applied pitch differs from the command (saturated or rate
    limited) and the error would drive the command further away.

    Parameters
    ----------
    schedule : PIGainSchedule
        From :func:`tune_pitch_pi`.
    params : TurbineParameters
        For ``n_G`` and ``beta_min``.
    torque_mode : {"constant_torque", "constant_power"}
    schedule_on : {"pitch", "premise"}
    beta_max : float
        Upper bound of the integrator in rad (default 90 deg, the simulator's
        default upper pitch limit).
    speed_filter_tau : float or None
        Time constant (s) of a first-order low-pass filter on the measured
        generator speed; None (default) for none (the MRC's measurement).
    conditional_integration : bool
        See above.
    partial_load : bool or "nrel"
        ``True`` (default): the partial-load torque fallback above; ``False``: none; ``"nrel"``: the
        operating strategy's law (regions 1.5 / 2 / 2.5) instead of the fallback.
    aero : Aerodynamics, optional
        The table for ``c_P,max`` of the fallback and of the strategy's law (the shipped NREL 5 MW one
        by default).

    Raises
    ------
    ValueError
        For an unknown ``torque_mode``, ``schedule_on`` or ``partial_load``, a non-positive filter time
        constant, or ``partial_load="nrel"`` for a turbine the strategy's law does not fit
        (:meth:`wtmrc.plant.operating_strategy.OperatingStrategy.transition_speed`).
    TypeError
        For a ``schedule`` or ``params`` of the wrong type.
    """

    def __init__(
        self,
        schedule: PIGainSchedule,
        params: TurbineParameters,
        *,
        torque_mode: str = "constant_torque",
        schedule_on: str = "pitch",
        beta_max: float = math.radians(90.0),
        speed_filter_tau: float | None = None,
        conditional_integration: bool = True,
        partial_load: bool | str = True,
        aero: Aerodynamics | None = None,
    ):
        if not isinstance(schedule, PIGainSchedule):
            raise TypeError(f"schedule must be a PIGainSchedule, got {type(schedule).__name__}")
        if not isinstance(params, TurbineParameters):
            raise TypeError(f"params must be a TurbineParameters, got {type(params).__name__}")
        if torque_mode not in TORQUE_MODES:
            raise ValueError(f"torque_mode must be one of {TORQUE_MODES}, got {torque_mode!r}")
        if schedule_on not in SCHEDULE_VARIABLES:
            raise ValueError(f"schedule_on must be one of {SCHEDULE_VARIABLES}, got {schedule_on!r}")
        self.schedule = schedule
        self.params = params
        self.torque_mode = torque_mode
        self.schedule_on = schedule_on
        self.beta_min = params.beta_min
        self.beta_max = check_finite("beta_max", beta_max)
        if self.beta_max <= self.beta_min:
            raise ValueError(f"beta_max must exceed beta_min = {self.beta_min!r} rad, got {beta_max!r}")
        self.speed_filter_tau = None if speed_filter_tau is None else check_positive("speed_filter_tau", speed_filter_tau)
        self.conditional_integration = bool(conditional_integration)
        self.state_names = ("beta_I",) if self.speed_filter_tau is None else ("beta_I", "omega_g_filtered")
        self._n = params.n_G
        grid = schedule.pitch if schedule_on == "pitch" else schedule.wind_speed
        self._grid = [float(a) for a in grid]
        self._kp = [float(a) for a in schedule.kp]
        self._ki = [float(a) for a in schedule.ki]
        self._last = len(self._grid) - 1
        self._constant_power = torque_mode == "constant_power"
        self.partial_load = _check_partial_load(partial_load)
        self.region3_pitch = self.beta_min + math.radians(1.0)
        self.slip_speed_ratio = SLIP_SPEED_RATIO
        self._aero = aero
        self.k_optimal = optimal_mode_constant(params, aero)
        self.c2 = self.k_optimal * params.omega_g_rated**2 / params.T_g_rated
        self._law = self._strategy_law()
        self._sync_kernel_parameters()

    def _strategy_law(self) -> list:
        """The arguments of the strategy's torque law (zeros unless ``partial_load="nrel"``)."""
        if self.partial_load != PARTIAL_LOAD_NREL:
            return [0.0] * 7
        aero = self._aero if self._aero is not None else default_aerodynamics(self.params)
        return list(operating_strategy(aero).law_parameters(self.params))

    def _sync_kernel_parameters(self) -> None:
        """The law's parameters as the simulator's kernel reads them (:func:`wtmrc.control.laws.pi_command`).

        Called again by whatever changes an attribute they hold (:meth:`with_speed_filter_tau`).
        """
        filt = self.speed_filter_tau
        self.kernel_parameters = np.array(
            [self._n, float(self.schedule_on == "pitch"), float(self._constant_power), _LAW_CODES[self.partial_load],
             self.region3_pitch, self.c2, self.slip_speed_ratio, self.beta_min, self.beta_max,
             float(self.conditional_integration), float(filt is not None), 1.0 if filt is None else filt,
             self.params.T_g_max, float(len(self._grid))] + self._law + self._grid + self._kp + self._ki)
        self._cp = self.kernel_parameters.tolist()

    #: Kind of compiled kernel that runs this controller (:mod:`wtmrc.sim.kernel`).
    kernel_kind = KIND_PI

    @classmethod
    def tuned(cls, params: TurbineParameters | None = None, aero: Aerodynamics | None = None, **kwargs) -> "PIBaseline":
        """Tune with :func:`tune_pitch_pi` (ROSCO's 0.6 rad/s, 0.7) and build the controller.

        ``kwargs`` go to the constructor, except ``wind_speeds``, ``omega_n``,
        ``zeta``, ``fit``, ``schedule`` and ``constant_power``, which go to :func:`tune_pitch_pi`.
        """
        params = nrel5mw() if params is None else params
        tune_keys = ("wind_speeds", "omega_n", "zeta", "fit", "schedule", "constant_power")
        tune_kw = {k: kwargs.pop(k) for k in tune_keys if k in kwargs}
        return cls(tune_pitch_pi(params, aero, **tune_kw), params, **kwargs)

    @property
    def n_states(self) -> int:
        return len(self.state_names)

    def with_speed_filter_tau(self, tau: float | None) -> "PIBaseline":
        """The same controller with the continuous speed filter's time constant ``tau`` (s; None: no filter)."""
        import copy

        new = copy.copy(self)
        new.speed_filter_tau = None if tau is None else check_positive("speed_filter_tau", tau)
        new.state_names = ("beta_I",) if new.speed_filter_tau is None else ("beta_I", "omega_g_filtered")
        new._sync_kernel_parameters()
        return new

    def with_partial_load(self, partial_load) -> "PIBaseline":
        """The same controller with the partial-load law ``partial_load`` (``True``, ``False`` or ``"nrel"``)."""
        import copy

        new = copy.copy(self)
        new.partial_load = _check_partial_load(partial_load)
        new._law = new._strategy_law()
        new._sync_kernel_parameters()
        return new

    # -- helpers ------------------------------------------------------------------------
    def _gains(self, s: float) -> tuple[float, float]:
        return _law_gains(self._cp, float(s))

    def _speed(self, xc, x_plant) -> float:
        return x_plant[1] if self.speed_filter_tau is None else xc[1]

    def gains_at(self, xc, z) -> tuple[float, float]:
        """``(K_P, K_I)`` in force for controller state ``xc`` and premise ``z``."""
        return self._gains(xc[0] if self.schedule_on == "pitch" else z)

    # -- Controller protocol -----------------------------------------------------------
    def initial_state(self, x_plant0, u0, z0, refs0):
        x = [float(a) for a in x_plant0]
        beta0, T0 = float(u0[0]), float(u0[1])
        z0 = check_finite("z0", z0)
        e0 = self._n * float(refs0[0]) - x[1]
        if e0 > 0.0 and beta0 <= self.beta_min:
            return self._start_below_rated(x, beta0, T0, z0, refs0)
        beta_I = beta0
        for _ in range(50):  # beta_I = beta0 - K_P(beta_I) e0 (a fixed point; e0 = 0 in steady state)
            kp, _ = self.gains_at([beta_I], z0)
            new = beta0 - kp * e0
            if abs(new - beta_I) <= 1e-15:
                break
            beta_I = new
        xc = [beta_I] if self.speed_filter_tau is None else [beta_I, x[1]]
        u = self.command(0.0, xc, x, z0, refs0)
        if abs(u[0] - beta0) > 1e-9 or abs(u[1] - T0) > 1e-6 * max(1.0, abs(T0)):
            raise ValueError(
                f"no bumpless start: the PI baseline commands {u} at t = 0 but the steady state needs "
                f"{(beta0, T0)} (torque_mode={self.torque_mode!r})"
            )
        return xc

    def _start_below_rated(self, x, beta0, T0, z0, refs0):
        """The state of a start below rated: the integrator at fine pitch, its command at or below fine."""
        xc = [self.beta_min] if self.speed_filter_tau is None else [self.beta_min, x[1]]
        u = self.command(0.0, xc, x, z0, refs0)
        if u[0] > beta0 + 1e-9 or abs(u[1] - T0) > 1e-6 * max(1.0, abs(T0)):
            raise ValueError(
                f"no bumpless start below rated: the PI baseline commands {u} at t = 0 but the steady state "
                f"needs {(beta0, T0)} (pitch at fine; partial_load={self.partial_load!r}: the steady state of "
                "wtmrc.plant.operating_strategy needs partial_load='nrel')"
            )
        return xc

    # command and derivatives (FlatLawController) run the law of wtmrc.control.laws as Python;
    # the simulator's kernel compiles the same code.
    law_command = staticmethod(pi_command)
    law_derivatives = staticmethod(pi_derivatives)

    def reference_output(self, t, xc, refs):
        return (refs[0], refs[1])

    def __repr__(self) -> str:
        return (f"PIBaseline(torque_mode={self.torque_mode!r}, schedule_on={self.schedule_on!r}, "
                f"partial_load={self.partial_load}, "
                f"omega_n={self.schedule.omega_n:g}, zeta={self.schedule.zeta:g}, points={len(self.schedule)})")
