"""A reduced-order electrical model of a full-converter turbine: generator-side converter, DC link, grid side.

Structure
---------
The grid side follows the block structure of the generic full-converter (Type 4)
models for power-system stability studies: the WECC second-generation models
(REGC_A, the converter interface; REEC_A, the electrical control) and IEC 61400-27-1
(its Type 4 generator set, Q control and current limitation). The generic models
have no DC link; here the generator-side converter, the DC link and its chopper are
modelled, so that a turbine whose chopper takes the full power and one whose
generator power follows the grid power (``P_ch_max = 0``) are parameter settings of
one model.

Per unit: grid voltage ``V`` in p.u. of nominal, grid currents ``i_p``, ``i_q``
in p.u. of the rated current at nominal voltage, base power ``S_b``; everything
else SI (N m, rad/s, V, J, W).

Equations (``x = [T_c, E, i_p, i_q, e_gen, e_ch, e_grid]``, state of :func:`converter_rhs`)
-------------------------------------------------------------------------------------------
1. Generator-side converter, the torque (current) loop: the converter's torque
   ``T_c`` follows the set point ``T_set`` (the turbine's torque actuator output)
   with the current loop's time constant ``tau_gen``, within its current limit
   ``T_gen_max``::

       dT_c/dt = (min(max(T_set, 0), T_gen_max) - T_c) / tau_gen

   The torque it delivers is further limited when the DC-link voltage climbs into
   the band ``[v_red_start, v_red_end]`` (the generator-side converter's DC
   overvoltage power reduction)::

       T_e = min(T_c, T_gen_max * clip((v_red_end - v) / (v_red_end - v_red_start), 0, 1))

2. DC link, the capacitor's energy balance (``E = C v^2 / 2``)::

       dE/dt = P_gen - P_grid - P_ch,   P_gen = eta_el T_e omega_g

   ``eta_el`` the turbine's electrical efficiency: every loss (generator, both
   converters) is lumped before the DC link; the grid-side converter is lossless.
3. Chopper (braking resistor), proportional to the overvoltage in its band::

       P_ch = P_ch_max * clip((v - v_ch_on) / (v_ch_full - v_ch_on), 0, 1)

4. DC-voltage control of the grid-side converter, with the generator power fed
   forward (a proportional energy loop; a PI in practice, the feed-forward makes
   the proportional loop exact in steady state)::

       P_grid_cmd = P_gen + (E - E_ref) / tau_dc

5. Grid-side converter: reactive current injection, current limits with
   reactive-current priority, current lags, the active current's rate limit::

       dV = V_0 - V
       i_q_cmd = min(K * (dV - o * dead_band), I_q_max) if dV > dead_band else 0
                 (o = 1 with dead_band_offset, else 0)
       i_p_max = sqrt(I_max^2 - i_q_cmd^2)
       i_p_cmd = clip(P_grid_cmd / (S_b max(V, V_floor)), 0, i_p_max)
       di_p/dt = min((i_p_cmd - i_p) / T_conv, rr_ip),  di_q/dt = (i_q_cmd - i_q) / T_conv
       P_grid = S_b V i_p,  Q = V i_q (p.u.)

6. Bookkeeping: ``e_gen``, ``e_ch``, ``e_grid`` integrate ``P_gen``, ``P_ch``,
   ``P_grid`` (J), so the energy balance of any interval is
   ``Delta e_gen = Delta e_ch + Delta e_grid + Delta E``.

What was checked against which source
-------------------------------------
Neither the WECC model specifications nor the text of IEC 61400-27-1 were at hand;
the grid side was checked against public implementations and data models of them:

* [ANDES] the open-source ANDES power-system simulator (CURENT), its ``REGCA1`` and
  ``REECA1`` models (stated there to implement PSS/E's REGCA1/REECA1, PSLF's
  REGC_A/REEC_A), and its ``DeadBand1`` block;
* [PSD] the PowerSimulationsDynamics.jl documentation (NREL-Sienna), "Generic
  Renewable Converter Type A" (REGC_A's equations) and PowerSystems.jl's REGCA1 fields;
* [CIM] the CGMES/CIM data-model classes of IEC 61400-27-1 (``WindGenType4IEC``,
  ``WindContCurrLimIEC``, ``WindContQIEC``, ``WindContPType4bIEC``), as published
  in cimpy and the Smart Data Models: the parameters' names and meanings;
* [Dynawo] RTE's Dynawo Modelica library (``Dynawo.Electrical.Controls.IEC``) and its
  IEC Type 4B example with an infinite bus (``WT4BCurrentSource2015``): the blocks and
  one published parameter set.

Block by block:

* Grid-side current lags (eq. 5): REGC_A puts first-order lags of one time constant
  ``Tg`` on both current commands [ANDES, PSD]; IEC's Type 4 generator set has the
  same ``Tg`` [CIM, Dynawo]. Matches. Value: ``T_conv`` 20 ms is an assumption;
  ANDES's default ``Tg`` is 0.1 s, the Dynawo IEC example's 0.01 s.
* Active current rate limit (eq. 5): REGC_A limits the rise of the ``Ip`` lag's
  state by ``Rrpwr`` with no limit on its fall [ANDES]; IEC has ``dipmax`` [CIM]. The
  first version of this model limited the command before the lag instead; it now
  limits the state, as both do. Value: ``rr_ip`` 10 p.u./s is ANDES's default
  ``Rrpwr``; the Dynawo IEC example uses ``dipmax`` 1 p.u./s, which makes the power
  recovery about ten times slower (see the chapter's sensitivity study). Whether
  REGC_A applies the limit only after a voltage recovery (as its parameter's name
  suggests) or always (as ANDES does, and this model) was not checked.
* Reactive current injection (eq. 5): REEC_A injects ``Kqv`` times the dead-banded
  voltage error ``Vref0 - V_filt`` while the voltage is below ``Vdip`` (or above
  ``Vup``), limited to ``[Iql1, Iqh1]`` [ANDES]; the sign (capacitive current for an
  undervoltage, generator convention) matches. REEC_A's dead band is continuous
  (``DeadBand1``: 0 at the band's edge, slope ``Kqv`` beyond it), which
  ``dead_band_offset=True`` reproduces; the default here, ``K dV`` outside the band
  with a jump at its edge, is how this model reads the German grid code's rule (``K``
  at least 2 outside a 0.1 p.u. band), not checked against the grid code's text. At
  the deep dips of the chapter (0 and 0.2 p.u.) both forms reach ``I_q_max``, so
  the choice does not show there. IEC's Q control has ``Kqv`` and the dip threshold
  ``uqdip`` [CIM]; the Dynawo example uses ``Kqv`` = 2 and ``uqdip`` = 0.9, as this
  model's defaults (``K`` = 2, ``dead_band`` = 0.1). IEC's exact UVRT injection law
  (its modes and post-fault current) was not checked.
* Current limits with reactive-current priority (eq. 5): REEC_A with ``PQFLAG = 0``
  sets ``Ipmax = sqrt(Imax^2 - Iqcmd^2)``, ``Ipmin = 0``, ``Iqmax = Imax`` [ANDES]; IEC
  has the priority switch ``Mqpri`` and ``imax``, ``imaxdip`` [CIM, Dynawo]. Matches.
  Values: ``I_max`` 1.1 and ``I_q_max`` 1.0 are assumptions; the Dynawo example
  uses ``imax = imaxdip`` = 1.3 and ``iqh1`` = 1.05.
* Power to current (eq. 5): REEC_A divides the power order by the voltage held at
  or above 0.01 p.u. [ANDES]; ``V_floor`` = 0.01 matches.
* Generator side, DC link, chopper, DC-voltage loop (eqs. 1-4): no counterpart in
  either generic model (neither has a DC-link state [ANDES, Dynawo]); every value
  is this model's assumption (:class:`ConverterParameters`). IEC's Type 4B carries a
  two-mass drive train and an aerodynamic-power lag, its Type 4A none [CIM, Dynawo];
  that Type 4A stands for a generator decoupled by its chopper and Type 4B for one
  whose power follows the grid's is this model's reading, not the standard's words.

Simplifications
---------------
* Not modelled from REGC_A: the low-voltage active current management (the active
  current scaled down below ``Lvpnt1`` and to 0 below ``Lvpnt0``, 0.8 and 0.4 p.u. by
  ANDES's defaults: there REGC_A would deliver no active power at 0.2 p.u., this
  model does), the low-voltage power logic (``LVPL``) and the high-voltage reactive
  current management. From REEC_A: the voltage filter ``Trv`` (the injection here
  acts on the unfiltered voltage), the injection at overvoltage, the Q and V PI
  loops (unity power factor outside a dip), the voltage-dependent current limits
  (``VDL1``, ``VDL2``), the power-order freeze during a dip and the post-dip holds.
  From IEC: the phase-locked loop, ``imaxdip`` apart from ``imax``, the UVRT modes
  and post-fault reactive current, the protection.
* No converter switching, no grid impedance: the grid is an ideal voltage source
  ``V(t)`` (positive sequence, balanced); the converter's currents are injected into
  it as commanded.
* The commands (items 4 and 5) are computed once per sub-step (``h`` of at most
  :data:`MAX_SUBSTEP`, a 500 Hz digital converter control) and held over it;
  the states are integrated with RK4 on those sub-steps.
* The chopper has no thermal (energy) limit; its energy is reported.
* No DC-link trip: its voltage limits ``[v_dc_min, v_dc_max]`` are reported
  against, not enforced.

Parameters without a published NREL 5 MW value are assumptions (stated in
:class:`ConverterParameters`): a 690 V low-voltage converter's DC link.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wtmrc._validation import check_finite, check_positive

__all__ = ["ConverterParameters", "MAX_SUBSTEP", "OUTPUT_NAMES", "simulate_converter", "reactive_current_command",
           "delivered_torque", "chopper_power", "dc_voltage", "converter_rhs", "converter_commands",
           "converter_step", "converter_outputs", "converter_initial_state", "check_initial_power",
           "CONVERTER_FUNCTIONS"]

#: Largest converter sub-step in s (the converter's commands are held this long at most).
MAX_SUBSTEP = 0.002

#: Layout of the converter row (:meth:`ConverterParameters.row`).
(C_ON, C_S_B, C_ETA, C_TAU_GEN, C_T_GEN_MAX, C_C_DC, C_E_REF, C_TAU_DC, C_V_CH_ON, C_V_CH_FULL, C_P_CH_MAX,
 C_V_RED_START, C_V_RED_END, C_T_CONV, C_K, C_V0, C_DEAD_BAND, C_I_MAX, C_I_Q_MAX, C_RR_IP, C_V_FLOOR,
 C_DB_OFFSET, C_N_SUB, C_H, C_SIZE) = range(25)

#: Converter state: the generator-side torque, the DC-link energy, the grid currents, three energies,
#: then the held active-current command (recorded; the rate limit acts on ``i_p`` itself).
(X_T_C, X_E, X_I_P, X_I_Q, X_E_GEN, X_E_CH, X_E_GRID, X_IP_CMD, X_SIZE) = range(9)

#: What :func:`converter_outputs` returns, in order.
OUTPUT_NAMES = ("generator_torque", "dc_link_voltage", "chopper_power", "grid_active_power",
                "grid_reactive_current", "generator_power")


@dataclass(frozen=True)
class ConverterParameters:
    """The full converter of a 5 MW-class turbine (SI; grid quantities in p.u.).

    Parameters
    ----------
    S_b : float
        Base power in W: the converter's rated active power at nominal voltage,
        ``i = 1`` p.u. (default 5 MW, the NREL 5 MW's ``P_el_rated``).
    tau_gen : float
        Generator-side current (torque) loop time constant in s (10 ms; assumption:
        a current loop of some 100 rad/s bandwidth).
    T_gen_max : float
        Generator-side current limit in torque terms, N m (the NREL 5 MW's
        maximum generator torque, 47 402.91 N m).
    C_dc : float
        DC-link capacitance in F (0.1 F; assumption: 60 kJ stored at 1100 V, 12 ms of
        rated power).
    v_dc_ref : float
        DC-link voltage set point in V (1100 V; assumption: a 690 V converter).
    v_dc_min, v_dc_max : float
        DC-link voltage limits in V that the run is reported against (0.85 and
        1.35 times the set point; assumption: below the 1700 V rating of the
        converter's semiconductors).
    tau_dc : float
        DC-voltage control time constant in s (40 ms: with ``T_conv`` a loop of
        damping ratio 0.7).
    v_ch_on, v_ch_full : float
        The chopper's band in V: on above ``v_ch_on``, full power at ``v_ch_full``
        (1.10 and 1.20 times the set point; assumption).
    P_ch_max : float
        The chopper's power in W (5.5 MW, 1.1 p.u.; assumption: rated for the full
        generator power, the usual design of a full-converter turbine's FRT; 0 gives
        a turbine whose generator power follows the grid power).
    v_red_start, v_red_end : float
        The band in V in which the generator-side converter reduces its torque to 0
        (1.20 to 1.30 times the set point; assumption).
    T_conv : float
        Grid-side current lag in s (20 ms, assumption; the role of REGC_A's and IEC's
        ``Tg``).
    K : float
        Reactive-current gain (grid code's K factor, p.u. current per p.u. voltage
        drop; 2: the least the German grid codes ask for as this model reads them, and
        the Dynawo IEC example's ``Kqv``).
    V_0 : float
        Pre-fault voltage in p.u. (1).
    dead_band : float
        Voltage dead band in p.u. (0.1: the injection starts below 0.9 p.u., IEC's
        ``uqdip`` in the Dynawo example).
    I_max : float
        Grid-side current limit in p.u. (1.1; assumption).
    I_q_max : float
        Reactive-current limit in p.u. (1.0; assumption).
    rr_ip : float
        Largest rate of rise of the active current in p.u./s (10: ANDES's default
        REGC_A ``Rrpwr``; IEC's ``dipmax``).
    V_floor : float
        Smallest voltage used to turn power into current, p.u. (0.01, REEC_A's).
    dead_band_offset : bool
        False (default): ``K dV`` outside the dead band; True: REEC_A's continuous
        dead band, ``K (dV - dead_band)``.
    """

    S_b: float = 5.0e6
    tau_gen: float = 0.01
    T_gen_max: float = 47402.91
    C_dc: float = 0.1
    v_dc_ref: float = 1100.0
    v_dc_min: float = 935.0
    v_dc_max: float = 1485.0
    tau_dc: float = 0.04
    v_ch_on: float = 1210.0
    v_ch_full: float = 1320.0
    P_ch_max: float = 5.5e6
    v_red_start: float = 1320.0
    v_red_end: float = 1430.0
    T_conv: float = 0.02
    K: float = 2.0
    V_0: float = 1.0
    dead_band: float = 0.1
    I_max: float = 1.1
    I_q_max: float = 1.0
    rr_ip: float = 10.0
    V_floor: float = 0.01
    dead_band_offset: bool = False

    def __post_init__(self):
        for name in ("S_b", "tau_gen", "T_gen_max", "C_dc", "v_dc_ref", "v_dc_min", "v_dc_max", "tau_dc",
                     "v_ch_on", "v_ch_full", "v_red_start", "v_red_end", "T_conv", "V_0", "I_max", "rr_ip",
                     "V_floor"):
            object.__setattr__(self, name, check_positive(name, getattr(self, name)))
        for name in ("P_ch_max", "K", "dead_band", "I_q_max"):
            object.__setattr__(self, name, check_positive(name, getattr(self, name), allow_zero=True))
        order = ("v_dc_min", "v_dc_ref", "v_ch_on", "v_ch_full", "v_red_end", "v_dc_max")
        values = [getattr(self, n) for n in order]
        for a, b, va, vb in zip(order, order[1:], values, values[1:]):
            if not va < vb:
                raise ValueError(f"the DC-link voltages must increase as {' < '.join(order)}; "
                                 f"got {a} = {va:g} V, {b} = {vb:g} V")
        if not self.v_ch_on <= self.v_red_start < self.v_red_end:
            raise ValueError(f"v_red_start must lie in [v_ch_on, v_red_end) = [{self.v_ch_on:g}, "
                             f"{self.v_red_end:g}) V, got {self.v_red_start:g} V")
        if not isinstance(self.dead_band_offset, bool):
            raise TypeError(f"dead_band_offset must be a bool, got {type(self.dead_band_offset).__name__}")
        if self.I_q_max > self.I_max:
            raise ValueError(f"I_q_max must not exceed I_max = {self.I_max:g} p.u., got {self.I_q_max:g}")

    @classmethod
    def for_turbine(cls, params, **changes) -> "ConverterParameters":
        """The default converter scaled to a turbine's ratings (base power, torque limit, chopper power)."""
        base = {"S_b": params.P_el_rated, "T_gen_max": params.T_g_max, "P_ch_max": 1.1 * params.P_el_rated}
        base.update(changes)
        return cls(**base)

    @property
    def E_ref(self) -> float:
        """DC-link energy at the voltage set point, J."""
        return 0.5 * self.C_dc * self.v_dc_ref ** 2

    def row(self, eta_el: float, dt: float) -> np.ndarray:
        """The flat row the converter functions read, for the turbine's ``eta_el`` and a step ``dt``."""
        eta = check_positive("eta_el", eta_el)
        dt = check_positive("dt", dt)
        n_sub = max(1, math.ceil(dt / MAX_SUBSTEP - 1e-9))
        r = np.zeros(C_SIZE)
        r[C_ON] = 1.0
        r[C_S_B], r[C_ETA], r[C_TAU_GEN], r[C_T_GEN_MAX] = self.S_b, eta, self.tau_gen, self.T_gen_max
        r[C_C_DC], r[C_E_REF], r[C_TAU_DC] = self.C_dc, self.E_ref, self.tau_dc
        r[C_V_CH_ON], r[C_V_CH_FULL], r[C_P_CH_MAX] = self.v_ch_on, self.v_ch_full, self.P_ch_max
        r[C_V_RED_START], r[C_V_RED_END], r[C_T_CONV] = self.v_red_start, self.v_red_end, self.T_conv
        r[C_K], r[C_V0], r[C_DEAD_BAND] = self.K, self.V_0, self.dead_band
        r[C_I_MAX], r[C_I_Q_MAX], r[C_RR_IP], r[C_V_FLOOR] = self.I_max, self.I_q_max, self.rr_ip, self.V_floor
        r[C_DB_OFFSET] = 1.0 if self.dead_band_offset else 0.0
        r[C_N_SUB], r[C_H] = n_sub, dt / n_sub
        return r


# --------------------------------------------------------------------------------------
# The model as flat functions (plain arithmetic: the simulator's kernel compiles them)
# --------------------------------------------------------------------------------------


def _clip01(a):
    return min(max(a, 0.0), 1.0)


def reactive_current_command(c, V):
    """Eq. 5: the reactive current in p.u. the grid code asks for at voltage ``V`` (K-factor rule, limited).

    Outside the dead band ``K (V_0 - V)``, or with ``dead_band_offset`` REEC_A's continuous form
    ``K (V_0 - V - dead_band)``; 0 inside it and for an overvoltage.
    """
    dv = c[C_V0] - V
    if dv <= c[C_DEAD_BAND]:
        return 0.0
    return min(c[C_K] * (dv - c[C_DB_OFFSET] * c[C_DEAD_BAND]), c[C_I_Q_MAX])


def delivered_torque(c, T_c, v):
    """Eq. 1: the torque the generator-side converter delivers at DC-link voltage ``v``."""
    f = _clip01((c[C_V_RED_END] - v) / (c[C_V_RED_END] - c[C_V_RED_START]))
    return min(T_c, c[C_T_GEN_MAX] * f)


def chopper_power(c, v):
    """Eq. 3: the chopper's power in W at DC-link voltage ``v``."""
    return c[C_P_CH_MAX] * _clip01((v - c[C_V_CH_ON]) / (c[C_V_CH_FULL] - c[C_V_CH_ON]))


def dc_voltage(c, E):
    """The DC-link voltage in V of the stored energy ``E``."""
    return math.sqrt(2.0 * max(E, 0.0) / c[C_C_DC])


def converter_rhs(c, T_c, E, i_p, i_q, V, omega_g, T_set, ip_cmd, iq_cmd):
    """Eqs. 1-3, 5, 6: the derivatives of ``[T_c, E, i_p, i_q, e_gen, e_ch, e_grid]`` (a tuple of 7).

    The active current's lag rises at most ``rr_ip`` per second (the rate limit acts on the lag's
    state, as REGC_A's ``rrpwr`` and IEC 61400-27-1's ``dipmax`` do).
    """
    v = dc_voltage(c, E)
    P_gen = c[C_ETA] * delivered_torque(c, T_c, v) * omega_g
    P_ch = chopper_power(c, v)
    P_grid = c[C_S_B] * V * i_p
    target = min(max(T_set, 0.0), c[C_T_GEN_MAX])
    dip = min((ip_cmd - i_p) / c[C_T_CONV], c[C_RR_IP])
    return ((target - T_c) / c[C_TAU_GEN], P_gen - P_grid - P_ch, dip,
            (iq_cmd - i_q) / c[C_T_CONV], P_gen, P_ch, P_grid)


def converter_commands(c, x, V, omega_g):
    """Eqs. 4, 5: the held grid-side current commands ``(i_p_cmd, i_q_cmd)``; the new ``i_p_cmd`` into ``x``."""
    v = dc_voltage(c, x[X_E])
    P_gen = c[C_ETA] * delivered_torque(c, x[X_T_C], v) * omega_g
    P_cmd = P_gen + (x[X_E] - c[C_E_REF]) / c[C_TAU_DC]
    iq_cmd = reactive_current_command(c, V)
    ip_max = math.sqrt(max(c[C_I_MAX] * c[C_I_MAX] - iq_cmd * iq_cmd, 0.0))
    ip_cmd = min(max(P_cmd / (c[C_S_B] * max(V, c[C_V_FLOOR])), 0.0), ip_max)
    x[X_IP_CMD] = ip_cmd
    return ip_cmd, iq_cmd


def converter_step(c, x, volt, j0, omega_g, T_set):
    """Integrate the converter over one simulator step: ``C_N_SUB`` RK4 sub-steps of ``C_H``.

    ``volt[j0 + i]`` is the grid voltage at the start of sub-step ``i`` (``i = 0 ..
    n_sub``); ``omega_g`` and ``T_set`` are held. Updates ``x`` in place and returns the
    mean torque the generator-side converter delivered over the step (what the drive
    train feels), ``e_gen`` difference / (``eta_el omega_g dt``) when ``omega_g > 0``.
    """
    h = c[C_H]
    n_sub = int(c[C_N_SUB])
    e0 = x[X_E_GEN]
    for i in range(n_sub):
        V = volt[j0 + i]
        Vm = 0.5 * (V + volt[j0 + i + 1])
        Ve = volt[j0 + i + 1]
        ip_cmd, iq_cmd = converter_commands(c, x, V, omega_g)
        y0, y1, y2, y3 = x[0], x[1], x[2], x[3]
        k1 = converter_rhs(c, y0, y1, y2, y3, V, omega_g, T_set, ip_cmd, iq_cmd)
        k2 = converter_rhs(c, y0 + 0.5 * h * k1[0], y1 + 0.5 * h * k1[1], y2 + 0.5 * h * k1[2],
                           y3 + 0.5 * h * k1[3], Vm, omega_g, T_set, ip_cmd, iq_cmd)
        k3 = converter_rhs(c, y0 + 0.5 * h * k2[0], y1 + 0.5 * h * k2[1], y2 + 0.5 * h * k2[2],
                           y3 + 0.5 * h * k2[3], Vm, omega_g, T_set, ip_cmd, iq_cmd)
        k4 = converter_rhs(c, y0 + h * k3[0], y1 + h * k3[1], y2 + h * k3[2], y3 + h * k3[3], Ve, omega_g,
                           T_set, ip_cmd, iq_cmd)
        for m in range(7):
            x[m] = x[m] + h / 6.0 * (k1[m] + 2.0 * (k2[m] + k3[m]) + k4[m])
    if omega_g > 0.0:
        return (x[X_E_GEN] - e0) / (c[C_ETA] * omega_g * h * n_sub)
    return delivered_torque(c, x[X_T_C], dc_voltage(c, x[X_E]))


def converter_outputs(c, x, V, omega_g):
    """The recorded quantities at one instant, in the order of :data:`OUTPUT_NAMES`.

    ``(T_e, v_dc, P_ch, P_grid, i_q, P_gen)``: N m, V, W, W, p.u., W.
    """
    v = dc_voltage(c, x[X_E])
    T_e = delivered_torque(c, x[X_T_C], v)
    return T_e, v, chopper_power(c, v), c[C_S_B] * V * x[X_I_P], x[X_I_Q], c[C_ETA] * T_e * omega_g


def converter_initial_state(c, x, T_g, omega_g, V):
    """The steady state into ``x`` for generator torque ``T_g``, speed ``omega_g`` and voltage ``V``.

    Raises nothing: the caller checks that ``V`` lies outside the dead band (no reactive
    current) and that the power can be exported.
    """
    T = min(max(T_g, 0.0), c[C_T_GEN_MAX])
    ip = c[C_ETA] * T * omega_g / (c[C_S_B] * max(V, c[C_V_FLOOR]))
    x[X_T_C] = T
    x[X_E] = c[C_E_REF]
    x[X_I_P] = ip
    x[X_I_Q] = reactive_current_command(c, V)
    x[X_E_GEN] = 0.0
    x[X_E_CH] = 0.0
    x[X_E_GRID] = 0.0
    x[X_IP_CMD] = ip


#: The functions the simulator's kernel compiles (in call order: callees first).
CONVERTER_FUNCTIONS = ("_clip01", "reactive_current_command", "delivered_torque", "chopper_power", "dc_voltage",
                       "converter_rhs", "converter_commands", "converter_step", "converter_outputs",
                       "converter_initial_state")


def check_initial_power(conv: ConverterParameters, T_g: float, omega_g: float, eta_el: float, V: float) -> None:
    """``ValueError`` unless the converter can export the initial power at voltage ``V`` without reactive current."""
    V = check_finite("initial grid voltage", V)
    if conv.V_0 - V > conv.dead_band:
        raise ValueError(f"the grid voltage at t = 0 must lie within the dead band of V_0 = {conv.V_0:g} p.u. "
                         f"(a dip must start after the run does), got {V:g} p.u.")
    ip = eta_el * T_g * omega_g / (conv.S_b * max(V, conv.V_floor))
    if ip > conv.I_max:
        raise ValueError(f"the initial power needs an active current of {ip:.3g} p.u. at {V:g} p.u. voltage, "
                         f"above the converter's I_max = {conv.I_max:g} p.u.")


def simulate_converter(conv: ConverterParameters, voltage, *, omega_g: float, T_set: float, eta_el: float,
                       duration: float, dt: float = 0.01) -> dict:
    """The converter alone: constant generator speed and torque set point, a grid voltage profile.

    Parameters
    ----------
    conv : ConverterParameters
    voltage : callable or object with ``sample(t)``
        The grid voltage in p.u. at the times ``t`` (an array), e.g.
        :class:`wtmrc.sim.inputs.VoltageProfile`.
    omega_g, T_set : float
        Generator speed (rad/s) and torque set point (N m), held.
    eta_el : float
        Electrical efficiency (the turbine's).
    duration, dt : float
        Length and step in s; the converter runs its sub-steps of at most
        :data:`MAX_SUBSTEP` inside each step.

    Returns
    -------
    dict of arrays
        ``time``, ``grid_voltage`` and the :data:`OUTPUT_NAMES` at every step, and the
        energies ``e_gen``, ``e_ch``, ``e_grid``, ``e_dc`` (J, from 0; ``e_dc`` the DC
        link's stored energy minus its initial value).
    """
    duration = check_positive("duration", duration)
    c = conv.row(eta_el, dt)
    n_sub = int(c[C_N_SUB])
    n = math.ceil(duration / dt - 1e-9)
    t_sub = np.arange(n * n_sub + 1) * c[C_H]
    sample = getattr(voltage, "sample", voltage)
    volt = np.asarray(sample(t_sub), dtype=float)
    check_initial_power(conv, T_set, omega_g, eta_el, float(volt[0]))
    x = np.zeros(X_SIZE)
    converter_initial_state(c, x, T_set, omega_g, volt[0])
    names = ("time", "grid_voltage") + OUTPUT_NAMES + ("e_gen", "e_ch", "e_grid", "e_dc")
    out = {k: np.zeros(n + 1) for k in names}
    E0 = x[X_E]
    for k in range(n + 1):
        V = volt[k * n_sub]
        row = (k * dt, V) + converter_outputs(c, x, V, omega_g) + (x[X_E_GEN], x[X_E_CH], x[X_E_GRID], x[X_E] - E0)
        for name, value in zip(names, row):
            out[name][k] = value
        if k < n:
            converter_step(c, x, volt, k * n_sub, omega_g, T_set)
    return out
