"""The built-in control laws as flat functions: the MRC PDC controller and the PI baseline.

Each law reads its controller's parameters from one flat row ``cp`` (the
layouts below, filled by :class:`wtmrc.control.mrc_controller.MRCPDCController`
and :class:`wtmrc.control.pi.PIBaseline` as ``kernel_parameters``) and the
simulator's state vector ``s = [omega_r, omega_g, delta_theta, T_g, x_c..., z]``
(``x_c`` the controller's state, ``z`` the premise).

The functions are written once and run two ways: as plain Python here (the
classes' protocol methods call them on Python lists) and compiled with numba
by the simulator's kernel (:mod:`wtmrc.sim.kernel` builds compiled copies from
these code objects, with the compiled leaf functions as callees). They use
scalars and indexables only, so both ways do the same arithmetic in the same
order.
"""

from __future__ import annotations

import math

from wtmrc.control.partial_load import derated_torque_reference, partial_load_torque
from wtmrc.design.pdc import FLAT_HEADER, law_command
from wtmrc.plant.memberships import segment
from wtmrc.plant.operating_strategy import SLIP_SPEED_RATIO, torque_law

#: Controller kinds: any Python object (the Python twin only), the MRC PDC controller, the PI baseline,
#: those two on estimated measurements (:class:`wtmrc.measure.measured.EstimatedMeasurements`
#: around them), and a DISCON library (:class:`wtmrc.control.discon.DisconController`, whose entry
#: point the compiled kernel calls: :mod:`wtmrc.control.discon_step`) on ideal and on measured signals
#: (:class:`wtmrc.measure.discon_sensors.MeasuredDiscon` around it).
KIND_PYTHON, KIND_MRC, KIND_PI, KIND_MRC_EST, KIND_PI_EST, KIND_DISCON, KIND_DISCON_MEASURED = 0, 1, 2, 3, 4, 5, 6
#: The inner law's kind of an estimated kind (``kind - ESTIMATED``).
ESTIMATED = 2


def is_estimated(kind) -> bool:
    """Whether ``kind`` is a built-in law on estimated measurements (``KIND_MRC_EST``, ``KIND_PI_EST``)."""
    return kind == KIND_MRC_EST or kind == KIND_PI_EST

# --------------------------------------------------------------------------------------
# The MRC PDC controller's row: a head, the reference model, then PDCLaw.flat()
# --------------------------------------------------------------------------------------
#: Offsets in the MRC row: number of reference-model states ``l``, anti-windup on, partial-load
#: fallback on, the integrator driving each input (two), gear ratio ``n_G``, the fallback's fine
#: pitch, its optimal-mode constant ``c2``, derating on, the derating band (two).
(MRC_L, MRC_ANTI_WINDUP, MRC_PARTIAL_LOAD, MRC_AW_INDEX, MRC_N_G, MRC_FINE_PITCH, MRC_C2, MRC_DERATE,
 MRC_BAND) = (0, 1, 2, 3, 5, 6, 7, 8, 9)
#: Length of the MRC row's head; then ``A_r (l*l), E_r (l*2), C_r (2*l), F_r (2*2)``, the PDC law and,
#: for a law with a rule schedule (:class:`wtmrc.design.RuleSchedule`), the schedule block
#: ``[N, w_omega (N), w_T (N), integrator_omega (N), integrator_T (N)]`` at the end of the row.
MRC_HEAD = 11
#: Offsets inside the PDC law's block (:meth:`wtmrc.design.pdc.PDCLaw.flat`): number of rules,
#: length of ``x_bar``; the rules start at ``FLAT_HEADER``.
LAW_N, LAW_NB = 0, 1
#: The slip-speed ratio of the MRC controller's partial-load fallback.
MRC_SLIP = SLIP_SPEED_RATIO
#: Share of the available power over which a law with a rule schedule moves its gains' premise from the
#: wind to the first full-load rule when the operator asks for less power than the rules allow (:func:`mrc_command`).
SETPOINT_BAND = 0.05

# --------------------------------------------------------------------------------------
# The gain-scheduled PI baseline's row: a head, then the schedule
# --------------------------------------------------------------------------------------
#: Offsets in the PI row: ``n_G``, scheduled on pitch, constant power, partial-load law (0 off,
#: :data:`PI_LAW_FALLBACK` or :data:`PI_LAW_NREL`), its region-3 pitch, its ``c2``, its slip-speed
#: ratio, ``beta_min``, ``beta_max``, conditional integration on, speed filter on, its time constant,
#: ``T_g_max``, number of schedule points, then the seven arguments of
#: :func:`wtmrc.plant.operating_strategy.torque_law` after ``omega_g`` (from ``PI_LAW``; zeros unless
#: the law is :data:`PI_LAW_NREL`).
(PI_N_G, PI_ON_PITCH, PI_CONSTANT_POWER, PI_PARTIAL_LOAD, PI_REGION3_PITCH, PI_C2, PI_SLIP, PI_BETA_MIN,
 PI_BETA_MAX, PI_CONDITIONAL, PI_FILTERED, PI_FILTER_TAU, PI_T_G_MAX, PI_N_GRID, PI_LAW) = range(15)
#: The PI's partial-load laws in its row: the fallback relative to the references
#: (:func:`wtmrc.control.partial_load.partial_load_torque`, regions 2 / 2.5) and the operating
#: strategy's law (:func:`wtmrc.plant.operating_strategy.torque_law`, regions 1.5 / 2 / 2.5).
PI_LAW_FALLBACK, PI_LAW_NREL = 1.0, 2.0
#: Length of the PI row's head; then ``grid (n), kp (n), ki (n)``. Controller state
#: ``[beta_I(, omega_g_filtered)]``.
PI_HEAD = PI_LAW + 7


# --------------------------------------------------------------------------------------
# MRC PDC
# --------------------------------------------------------------------------------------


def mrc_law_offset(cp):
    """Offset of the PDC law's block in the MRC row ``cp``."""
    l = int(cp[MRC_L])
    return MRC_HEAD + l * l + 4 * l + 4


def mrc_schedule_offset(cp):
    """Offset of the rule schedule's block in the MRC row ``cp`` (after the PDC law), or -1 if it has none."""
    o = mrc_law_offset(cp)
    n = int(cp[o + LAW_N])
    nb = int(cp[o + LAW_NB])
    end = o + FLAT_HEADER + n * (1 + 2 * nb + 4 + nb + 2) + 2
    if len(cp) > end:
        return end
    return -1


def mrc_segment(cp, z):
    """``(k, f)`` of :func:`wtmrc.plant.segment` on the rules of the MRC row ``cp``'s PDC law at the premise ``z``."""
    o = mrc_law_offset(cp)
    n = int(cp[o + LAW_N])
    return segment(cp[o + FLAT_HEADER:o + FLAT_HEADER + n], z)


def _schedule_blend(cp, q, block, k, f):
    """The schedule's ``block``-th per-rule column blended with the law's memberships ``(k, f)``."""
    c = q + 1 + block * int(cp[q])
    if f == 0.0:
        return cp[c + k]
    return (1.0 - f) * cp[c + k] + f * cp[c + k + 1]


def _scheduled_references(cp, q, k, f, w0, w1):
    """:func:`mrc_references` for the schedule offset ``q`` and the memberships ``(k, f)`` already known."""
    if q < 0:
        return w0, w1
    omega = min(_schedule_blend(cp, q, 0, k, f), w0)
    torque = _schedule_blend(cp, q, 1, k, f)
    if omega > 0.0:
        return omega, min(torque, w0 * w1 / omega)
    return omega, min(torque, w1)


def _derated_premise(cp, q, k, f, z, w0, w1):
    """The premise of the law's gains with a rule schedule (offset ``q``, memberships ``(k, f)`` at ``z``).

    ``z`` where the operator's power ``w0 w1`` is at least the rules' references' power at ``z`` (their
    speed times their torque); where it is less, moved from ``z`` towards the first full-load rule (the
    first whose torque integrator is on), linearly over :data:`SETPOINT_BAND` of that power and all the
    way below it. There the pitch holds the rotor speed and the torque follows the operator's power:
    a setpoint below what the wind allows. At or above the first full-load rule, ``z``.
    """
    available = _schedule_blend(cp, q, 0, k, f) * _schedule_blend(cp, q, 1, k, f)
    asked = w0 * w1
    if asked >= available:
        return z
    d = (available - asked) / (SETPOINT_BAND * available)
    if d > 1.0:
        d = 1.0
    n = int(cp[q])
    c = q + 1 + 3 * n
    o = mrc_law_offset(cp) + FLAT_HEADER
    z_full = z
    for i in range(n):
        if cp[c + i] != 0.0:
            z_full = cp[o + i]
            break
    if z_full <= z:
        return z
    return z + d * (z_full - z)


def mrc_references(cp, z, w0, w1):
    """The references the law follows: the operator's ``(w0, w1)``, or with a rule schedule the rules'
    references blended at the premise ``z``, the speed capped by the operator's speed and the torque by
    the operator's power ``w0 w1`` at that speed (above rated, where the rules' speed is rated, the
    operator's torque)."""
    q = mrc_schedule_offset(cp)
    if q < 0:
        return w0, w1
    k, f = mrc_segment(cp, z)
    return _scheduled_references(cp, q, k, f, w0, w1)


def mrc_gain_premise(cp, z, w0, w1):
    """The premise at which the law takes its gains for the operator's references ``(w0, w1)``: ``z``, or
    with a rule schedule where the operator asks for less power than the rules allow, the premise moved
    towards the first full-load rule (:func:`mrc_command`)."""
    q = mrc_schedule_offset(cp)
    if q < 0:
        return z
    k, f = mrc_segment(cp, z)
    return _derated_premise(cp, q, k, f, z, w0, w1)


def _scheduled_point(cp, q, k, f, z, w0, w1):
    """``(k, f, w0, w1)`` of a law with a rule schedule (offset ``q``, memberships ``(k, f)`` at ``z``): the
    memberships at the gains' premise (:func:`_derated_premise`) and the references at ``z``
    (:func:`mrc_references`)."""
    zl = _derated_premise(cp, q, k, f, z, w0, w1)
    w0, w1 = _scheduled_references(cp, q, k, f, w0, w1)
    if zl != z:
        k, f = mrc_segment(cp, zl)
    return k, f, w0, w1


def _partial_load_limit(cp, beta, omega_g, w0, w1):
    """The region-2 / 2.5 torque if the partial-load fallback is active, else ``inf``.

    (The lead's fallback logic of MRCPDCController, one function.)
    """
    if cp[MRC_PARTIAL_LOAD] == 0.0:
        return math.inf
    w_ref = cp[MRC_N_G] * w0
    if omega_g >= w_ref or beta >= cp[MRC_FINE_PITCH]:
        return math.inf
    return partial_load_torque(omega_g, w_ref, w1, cp[MRC_C2], MRC_SLIP)


def mrc_torque_reference(cp, omega_g, w0, w1):
    """The torque reference the reference model sees: derated in partial load if ``derate``, else ``w1``.

    (:func:`wtmrc.control.partial_load.derated_torque_reference` of the measured generator speed.)
    """
    if cp[MRC_DERATE] == 0.0:
        return w1
    return derated_torque_reference(omega_g, cp[MRC_N_G] * w0, w1, cp[MRC_C2], (cp[MRC_BAND], cp[MRC_BAND + 1]))


def mrc_command(cp, s, z, w0, w1):
    """``(beta_cmd, T_g_d)`` for the state vector ``s = [x_plant (4), x_r, x_I, z]`` (``x_bar = s[:-1]``)."""
    o = mrc_law_offset(cp)
    q = mrc_schedule_offset(cp)
    k, f = mrc_segment(cp, z)
    if q >= 0:
        k, f, w0, w1 = _scheduled_point(cp, q, k, f, z, w0, w1)
    w1 = mrc_torque_reference(cp, s[1], w0, w1)
    beta, T_d = law_command(cp, o, k, f, s, 0, w0, w1)
    lim = _partial_load_limit(cp, beta, s[1], w0, w1)
    if T_d <= lim:
        return beta, T_d
    return beta, lim


def mrc_output(cp, s, w0, w1):
    """The reference model's output ``y_r = C_r x_r + F_r w`` (``x_r = s[4:4 + l]``)."""
    l = int(cp[MRC_L])
    oc = MRC_HEAD + l * l + 2 * l
    of = oc + 2 * l
    y0 = 0.0
    y1 = 0.0
    for j in range(l):
        y0 += cp[oc + j] * s[4 + j]
        y1 += cp[oc + l + j] * s[4 + j]
    return y0 + cp[of] * w0 + cp[of + 1] * w1, y1 + cp[of + 2] * w0 + cp[of + 3] * w1


def mrc_derivatives(cp, s, z, w0, w1, uc0, uc1, ua0, ua1, out):
    """``dxc/dt`` into ``out[4:4 + l + 2]``: reference model, integrators (with the fallback's and the anti-windup's
    stops; with a rule schedule each integrator weighted by the rules that use it)."""
    q = mrc_schedule_offset(cp)
    k, f = 0, 0.0
    if q >= 0 or cp[MRC_ANTI_WINDUP] != 0.0:
        k, f = mrc_segment(cp, z)
    if q >= 0:
        k, f, w0, w1 = _scheduled_point(cp, q, k, f, z, w0, w1)
    w1 = mrc_torque_reference(cp, s[1], w0, w1)
    l = int(cp[MRC_L])
    oa = MRC_HEAD
    oe = oa + l * l
    for i in range(l):
        acc = 0.0
        for j in range(l):
            acc += cp[oa + i * l + j] * s[4 + j]
        out[4 + i] = acc + cp[oe + 2 * i] * w0 + cp[oe + 2 * i + 1] * w1
    y0, y1 = mrc_output(cp, s, w0, w1)
    e0 = y0 - s[0]
    e1 = y1 - s[3]
    if q >= 0:
        e0 = e0 * _schedule_blend(cp, q, 2, k, f)
        e1 = e1 * _schedule_blend(cp, q, 3, k, f)
    if cp[MRC_PARTIAL_LOAD] != 0.0:
        lim = _partial_load_limit(cp, uc0, s[1], w0, w1)
        if uc1 >= lim and e1 > 0.0:
            e1 = 0.0  # conditional integration while the fallback limits the torque
    if cp[MRC_ANTI_WINDUP] != 0.0:
        o = mrc_law_offset(cp)
        n = int(cp[o + LAW_N])
        nb = int(cp[o + LAW_NB])
        a = 1.0 - f
        o_k = o + FLAT_HEADER + n
        for inp in range(2):
            gap = (uc0 - ua0) if inp == 0 else (uc1 - ua1)
            if gap == 0.0:
                continue
            j = int(cp[MRC_AW_INDEX + inp])
            col = 4 + l + j
            kb = a * cp[o_k + (k * 2 + inp) * nb + col]
            if f != 0.0:
                kb = kb + f * cp[o_k + ((k + 1) * 2 + inp) * nb + col]
            else:
                kb = kb + 0.0
            du = -kb * (e0 if j == 0 else e1)  # rate of change of u_cmd[inp] caused by x_I[j]
            if du * gap > 0.0:
                if j == 0:
                    e0 = 0.0
                else:
                    e1 = 0.0
    out[4 + l] = e0
    out[5 + l] = e1


# --------------------------------------------------------------------------------------
# Gain-scheduled PI
# --------------------------------------------------------------------------------------


def pi_gains(cp, x):
    """``(K_P, K_I)`` at the scheduling value ``x``: linear interpolation, end values held."""
    n = int(cp[PI_N_GRID])
    og = PI_HEAD
    op = og + n
    oi = op + n
    k, f = segment(cp[og:og + n], x)
    if f == 0.0:
        return cp[op + k], cp[oi + k]
    if f == 1.0:
        return cp[op + k + 1], cp[oi + k + 1]
    return (cp[op + k] + f * (cp[op + k + 1] - cp[op + k]), cp[oi + k] + f * (cp[oi + k + 1] - cp[oi + k]))


def pi_command(cp, s, z, w0, w1):
    """``(beta_cmd, T_g_d)`` of the PI baseline, state ``s = [x_plant (4), beta_I(, omega_g_f), z]``."""
    w_ref = cp[PI_N_G] * w0
    omega_g = s[5] if cp[PI_FILTERED] != 0.0 else s[1]
    kp, _ = pi_gains(cp, s[4] if cp[PI_ON_PITCH] != 0.0 else z)
    beta = s[4] + kp * (w_ref - omega_g)
    if cp[PI_CONSTANT_POWER] != 0.0:
        T_d = w1 * w_ref / omega_g if omega_g > 0.0 else cp[PI_T_G_MAX]
    else:
        T_d = w1
    if cp[PI_PARTIAL_LOAD] != 0.0 and omega_g < w_ref and beta < cp[PI_REGION3_PITCH]:
        if cp[PI_PARTIAL_LOAD] == PI_LAW_NREL:
            below = torque_law(omega_g, cp[PI_LAW], cp[PI_LAW + 1], cp[PI_LAW + 2], cp[PI_LAW + 3], cp[PI_LAW + 4],
                               cp[PI_LAW + 5], cp[PI_LAW + 6])
            if omega_g > 0.0:
                T_d = w1 * w_ref / omega_g  # the strategy's law capped at the references' power, not their torque
        else:
            below = partial_load_torque(omega_g, w_ref, w1, cp[PI_C2], cp[PI_SLIP])
        if below < T_d:
            T_d = below
    return beta, T_d


def pi_derivatives(cp, s, z, w0, w1, uc0, uc1, ua0, ua1, out):
    """``d beta_I / dt`` (ROSCO's anti-windup) and the speed filter into ``out[4:]``."""
    beta_I = s[4]
    filtered = cp[PI_FILTERED] != 0.0
    omega_g = s[5] if filtered else s[1]
    e = cp[PI_N_G] * w0 - omega_g
    _, ki = pi_gains(cp, beta_I if cp[PI_ON_PITCH] != 0.0 else z)
    d = ki * e
    if (beta_I <= cp[PI_BETA_MIN] and d < 0.0) or (beta_I >= cp[PI_BETA_MAX] and d > 0.0):
        d = 0.0
    elif cp[PI_CONDITIONAL] != 0.0:
        gap = uc0 - ua0
        if gap != 0.0 and d * gap > 0.0:
            d = 0.0
    out[4] = d
    if filtered:
        out[5] = (s[1] - s[5]) / cp[PI_FILTER_TAU]


#: The laws the kernel compiles (in this order; each may call the ones before it).
LAW_FUNCTIONS = ("is_estimated", "mrc_law_offset", "mrc_schedule_offset", "mrc_segment", "_schedule_blend",
                 "_scheduled_references", "_derated_premise", "mrc_references", "mrc_gain_premise", "_scheduled_point",
                 "_partial_load_limit", "mrc_torque_reference", "mrc_command", "mrc_output",
                 "mrc_derivatives", "pi_gains", "pi_command", "pi_derivatives")
