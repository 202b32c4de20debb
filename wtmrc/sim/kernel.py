"""The simulator's integration loop and the built-in controllers as one kernel source.

:func:`run_batch` integrates ``N`` runs in lockstep (one time loop, the runs
inside it, each with its own divergence flag) with the fixed-step RK4 scheme,
the sampled-and-held input, the actuator limits and the grid-fault treatments
that :func:`wtmrc.sim.simulate` documents. Everything is fed with arrays
(:mod:`wtmrc.sim` prepares them); the kernel allocates nothing.

The same source runs two ways:

* compiled with numba (``njit(cache=True)``), for the built-in controller kinds
  (:data:`KIND_MRC`: :class:`wtmrc.control.MRCPDCController`, :data:`KIND_PI`:
  :class:`wtmrc.control.PIBaseline`); the leaf functions
  it calls are the package's own (:func:`wtmrc.plant.plant_rhs`,
  :func:`wtmrc.plant.segment`, :func:`wtmrc.design.law_command`,
  :func:`wtmrc.control.partial_load_torque`,
  :func:`wtmrc.control.derated_torque_reference`), compiled here;
* as plain Python (:data:`PY`, a twin of every function of this module built
  from the same code objects, the leaf functions uncompiled), for any other
  :class:`wtmrc.control.Controller` (:data:`KIND_PYTHON`): the loop then calls the
  controller's methods. The Python protocol methods of
  :class:`~wtmrc.control.MRCPDCController` and :class:`~wtmrc.control.PIBaseline`
  call the same twins.

Without numba installed (or with ``WTMRC_NO_JIT=1``) every run takes the
Python path; results are the same to rounding.
"""

from __future__ import annotations

import math
import os
import types

import numpy as np

from wtmrc.control.partial_load import derated_torque_reference as _derate_py
from wtmrc.control.partial_load import partial_load_torque as _plt_py
from wtmrc.design.pdc import law_command as _law_command_py
from wtmrc.plant.models import plant_rhs as _plant_rhs_py
from wtmrc.plant.ts import segment as _segment_py

try:  # pragma: no cover - numba is a dependency; the fallback keeps the package importable
    if os.environ.get("WTMRC_NO_JIT", "") not in ("", "0"):
        raise ImportError("WTMRC_NO_JIT is set")
    from numba import njit as _njit

    HAVE_NUMBA = True

    def _jit(f):
        return _njit(cache=True)(f)

    def _jit_inline(f):  # small leaf functions: inlined where called (no call overhead)
        return _njit(cache=True, inline="always")(f)
except ImportError:  # pragma: no cover
    HAVE_NUMBA = False

    def _jit(f):
        return f

    _jit_inline = _jit

#: Controller kinds: any Python object (the Python twin only), the MRC PDC controller, the PI baseline,
#: and those two on estimated measurements (:class:`wtmrc.measure.EstimatedMeasurements` around them).
KIND_PYTHON, KIND_MRC, KIND_PI, KIND_MRC_EST, KIND_PI_EST = 0, 1, 2, 3, 4
#: The inner law's kind of an estimated kind (``kind - ESTIMATED``).
ESTIMATED = 2

#: Run status codes (``status`` of :func:`run_batch`).
RUNNING, OK, BAD_COMMAND, OUTSIDE_TABLE, BAD_STATE, BAD_SPEED = -1, 0, 1, 2, 3, 4

#: Layout of a run's plant row ``P[r]``.
(P_COEF, P_K_AERO, P_R, P_T_MAX, P_BETA_LO, P_BETA_HI, P_D_BETA, P_D_T, P_OMEGA_MAX, P_TAU_Z, P_ETA,
 P_N, P_KS, P_DS, P_SIZE) = (0, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23)

#: Number of recorded columns (:data:`wtmrc.sim.COLUMNS`, same order).
N_COLUMNS = 18

segment = _jit_inline(_segment_py)
plant_rhs = _jit_inline(_plant_rhs_py)
law_command = _jit(_law_command_py)
partial_load_torque = _jit_inline(_plt_py)
derated_torque_reference = _jit_inline(_derate_py)


# --------------------------------------------------------------------------------------
# c_Q lookup (wtmrc.plant.PiecewiseBicubic's cells)
# --------------------------------------------------------------------------------------


@_jit_inline
def bicubic(bx, by, cells, ny, x, y):
    """Value of the piecewise bicubic at ``(x, y)`` inside the grid (cells flat, 16 per cell)."""
    i, _ = segment(bx, x)
    j, _ = segment(by, y)
    o = (i * ny + j) * 16
    dx = x - bx[i]
    dy = y - by[j]
    r0 = cells[o] + dy * (cells[o + 1] + dy * (cells[o + 2] + dy * cells[o + 3]))
    r1 = cells[o + 4] + dy * (cells[o + 5] + dy * (cells[o + 6] + dy * cells[o + 7]))
    r2 = cells[o + 8] + dy * (cells[o + 9] + dy * (cells[o + 10] + dy * cells[o + 11]))
    r3 = cells[o + 12] + dy * (cells[o + 13] + dy * (cells[o + 14] + dy * cells[o + 15]))
    return r0 + dx * (r1 + dx * (r2 + dx * r3))


# --------------------------------------------------------------------------------------
# The MRC PDC controller (wtmrc.control.MRCPDCController; its flat parameters: mrc_layout)
# --------------------------------------------------------------------------------------
# cp = [l, anti_windup, partial_load, aw_0, aw_1, n_G, fine_pitch, c2, derate, band_lo, band_hi,
#       A_r (l*l), E_r (l*2), C_r (2*l), F_r (2*2), PDCLaw.flat()]
MRC_HEAD = 11


@_jit
def mrc_law_offset(cp):
    l = int(cp[0])
    return MRC_HEAD + l * l + 4 * l + 4


@_jit
def _partial_load_limit(cp, beta, omega_g, w0, w1):
    """The region-2 / 2.5 torque if the partial-load fallback is active, else ``inf``.

    (The lead's fallback logic of MRCPDCController, one function.)
    """
    if cp[2] == 0.0:
        return math.inf
    w_ref = cp[5] * w0
    if omega_g >= w_ref or beta >= cp[6]:
        return math.inf
    return partial_load_torque(omega_g, w_ref, w1, cp[7], 1.0 / 1.1)


@_jit
def mrc_torque_reference(cp, omega_g, w0, w1):
    """The torque reference the reference model sees: derated in partial load if ``derate``, else ``w1``.

    (:func:`wtmrc.control.derated_torque_reference` of the measured generator speed.)
    """
    if cp[8] == 0.0:
        return w1
    return derated_torque_reference(omega_g, cp[5] * w0, w1, cp[7], (cp[9], cp[10]))


@_jit
def mrc_command(cp, s, z, w0, w1):
    """``(beta_cmd, T_g_d)`` for the state vector ``s = [x_plant (4), x_r, x_I, z]`` (``x_bar = s[:-1]``)."""
    w1 = mrc_torque_reference(cp, s[1], w0, w1)
    o = mrc_law_offset(cp)
    n = int(cp[o])
    k, f = segment(cp[o + 4:o + 4 + n], z)
    beta, T_d = law_command(cp, o, k, f, s, 0, w0, w1)
    lim = _partial_load_limit(cp, beta, s[1], w0, w1)
    if T_d <= lim:
        return beta, T_d
    return beta, lim


@_jit
def mrc_output(cp, s, w0, w1):
    """The reference model's output ``y_r = C_r x_r + F_r w`` (``x_r = s[4:4 + l]``)."""
    l = int(cp[0])
    oc = MRC_HEAD + l * l + 2 * l
    of = oc + 2 * l
    y0 = 0.0
    y1 = 0.0
    for j in range(l):
        y0 += cp[oc + j] * s[4 + j]
        y1 += cp[oc + l + j] * s[4 + j]
    return y0 + cp[of] * w0 + cp[of + 1] * w1, y1 + cp[of + 2] * w0 + cp[of + 3] * w1


@_jit
def mrc_derivatives(cp, s, z, w0, w1, uc0, uc1, ua0, ua1, out):
    """``dxc/dt`` into ``out[4:4 + l + 2]``: reference model, integrators (with the fallback's and the anti-windup's stops)."""
    w1 = mrc_torque_reference(cp, s[1], w0, w1)
    l = int(cp[0])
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
    if cp[2] != 0.0:
        lim = _partial_load_limit(cp, uc0, s[1], w0, w1)
        if uc1 >= lim and e1 > 0.0:
            e1 = 0.0  # conditional integration while the fallback limits the torque
    if cp[1] != 0.0:
        o = mrc_law_offset(cp)
        n = int(cp[o])
        nb = int(cp[o + 1])
        k, f = segment(cp[o + 4:o + 4 + n], z)
        a = 1.0 - f
        o_k = o + 4 + n
        for inp in range(2):
            gap = (uc0 - ua0) if inp == 0 else (uc1 - ua1)
            if gap == 0.0:
                continue
            j = int(cp[3 + inp])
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
# The gain-scheduled PI baseline (wtmrc.control.PIBaseline; its flat parameters)
# --------------------------------------------------------------------------------------
# cp = [n_G, schedule_on_pitch, constant_power, partial_load, region3_pitch, c2, slip_speed_ratio,
#       beta_min, beta_max, conditional_integration, filtered, speed_filter_tau, T_g_max, n_grid,
#       grid (n), kp (n), ki (n)]; controller state [beta_I(, omega_g_filtered)]
PI_HEAD = 14


@_jit
def pi_gains(cp, x):
    """``(K_P, K_I)`` at the scheduling value ``x``: linear interpolation, end values held."""
    n = int(cp[13])
    og = PI_HEAD
    op = og + n
    oi = op + n
    k, f = segment(cp[og:og + n], x)
    if f == 0.0:
        return cp[op + k], cp[oi + k]
    if f == 1.0:
        return cp[op + k + 1], cp[oi + k + 1]
    return (cp[op + k] + f * (cp[op + k + 1] - cp[op + k]), cp[oi + k] + f * (cp[oi + k + 1] - cp[oi + k]))


@_jit
def pi_command(cp, s, z, w0, w1):
    """``(beta_cmd, T_g_d)`` of the PI baseline, state ``s = [x_plant (4), beta_I(, omega_g_f), z]``."""
    w_ref = cp[0] * w0
    omega_g = s[5] if cp[10] != 0.0 else s[1]
    kp, _ = pi_gains(cp, s[4] if cp[1] != 0.0 else z)
    beta = s[4] + kp * (w_ref - omega_g)
    if cp[2] != 0.0:
        T_d = w1 * w_ref / omega_g if omega_g > 0.0 else cp[12]
    else:
        T_d = w1
    if cp[3] != 0.0 and omega_g < w_ref and beta < cp[4]:
        below = partial_load_torque(omega_g, w_ref, w1, cp[5], cp[6])
        if below < T_d:
            T_d = below
    return beta, T_d


@_jit
def pi_derivatives(cp, s, z, w0, w1, uc0, uc1, ua0, ua1, out):
    """``d beta_I / dt`` (ROSCO's anti-windup) and the speed filter into ``out[4:]``."""
    beta_I = s[4]
    filtered = cp[10] != 0.0
    omega_g = s[5] if filtered else s[1]
    e = cp[0] * w0 - omega_g
    _, ki = pi_gains(cp, beta_I if cp[1] != 0.0 else z)
    d = ki * e
    if (beta_I <= cp[7] and d < 0.0) or (beta_I >= cp[8] and d > 0.0):
        d = 0.0
    elif cp[9] != 0.0:
        gap = uc0 - ua0
        if gap != 0.0 and d * gap > 0.0:
            d = 0.0
    out[4] = d
    if filtered:
        out[5] = (s[1] - s[5]) / cp[11]


# --------------------------------------------------------------------------------------
# A controller on estimated measurements (wtmrc.measure.EstimatedMeasurements, compiled case:
# the default drive-train observer with the wind as its fifth state, no monitors)
# --------------------------------------------------------------------------------------
# e = EST[r]: parameters, the estimator's state, then per sample the sensor noise (4, drawn beforehand
# from the sensors' own stream), the raw readings (4, the delay lines) and the history (7: t, wind
# estimate, premise estimate, omega_r, omega_g, delta_theta, T_g). Written by
# EstimatedMeasurements.kernel_estimator, read back by EstimatedMeasurements.kernel_finished.
(E_M, E_NR, E_ACT, E_ZG, E_LOST_AFTER, E_DT) = (0, 1, 2, 3, 4, 5)
E_C, E_SIG, E_Q, E_DEL, E_ROW = 6, 15, 19, 23, 27          # 9 observer coefficients, 4, 4, 4, 3 rows
E_X, E_Z, E_SINCE, E_HAVE_IN, E_PIN, E_TIN, E_NS = 30, 35, 36, 37, 38, 39, 40
E_LOST, E_LOST_T, E_LOST_V, E_LOST_W, E_LOST_B, E_LOST_SINCE = 41, 42, 43, 44, 45, 46
E_O_K, E_O_CEN, E_O_NOISE, E_O_RAW, E_O_HIST = 47, 48, 49, 50, 51  # offsets of the per-sample parts
E_XH = 53                                                  # the 4 plant estimates the controller gets
E_SF, E_SF_B, E_SF_A, E_SF_U, E_SF_Y = 57, 58, 61, 63, 65  # speed filter: on, b (3), a (2), inputs, outputs
E_Y, E_INN, E_YROW = 67, 71, 74  # scratch: the sample's readings (4), innovations (3); reading of each row (3)
E_HEAD = 77
#: Loss-of-track codes (``e[E_LOST]``): not finite or non-positive rotor speed, pitch outside the
#: table, wind outside the table's tip-speed range for ``lost_after`` s.
LOST_NOT_FINITE, LOST_PITCH, LOST_OUTSIDE = 1, 2, 3
#: Columns of the estimator's history per sample.
N_HISTORY = 7


@_jit
def est_sample(e, t, s, u, p, cq, ny):
    """One sample: sensors, then the drive-train Kalman filter with its wind state, then the premise filter.

    The compiled :meth:`wtmrc.measure.EstimatedMeasurements._sample` (with
    :meth:`wtmrc.measure.Sensors.measure`, :class:`wtmrc.measure.DriveTrainObserver`'s
    ``update`` and its table guard). Returns False if the observer lost track (the
    reason in ``e[E_LOST:]``).
    """
    bx, by, cells = cq
    j = int(e[E_NS])
    o_n = int(e[E_O_NOISE]) + 4 * j
    o_r = int(e[E_O_RAW])
    for i in range(4):
        if i == 0:
            tr = s[1]
        elif i == 1:
            tr = s[0]
        elif i == 2:
            tr = u[0]
        else:
            tr = s[3]
        y = tr + e[E_SIG + i] * e[o_n + i]
        q = e[E_Q + i]
        if q > 0.0:
            y = q * np.rint(y / q)
        e[o_r + 4 * j + i] = y
    for i in range(4):  # the delay lines: the reading of d samples ago (the first one before that)
        d = int(e[E_DEL + i])
        e[E_Y + i] = e[o_r + 4 * (j - d if j >= d else 0) + i]
    m_pitch = e[E_Y + 2]
    pitch = e[E_PIN] if e[E_HAVE_IN] != 0.0 else m_pitch
    # the table guard on the wind state
    w = e[E_X]
    v = e[E_X + 4]
    R = p[P_R]
    if not (math.isfinite(v) and math.isfinite(w)) or w <= 0.0:
        code = LOST_NOT_FINITE
    elif not (by[0] <= pitch <= by[len(by) - 1]):
        code = LOST_PITCH
    else:
        code = 0
        v_lo = w * R / bx[len(bx) - 1]
        v_hi = w * R / bx[0]
        if v_lo <= v <= v_hi:
            e[E_SINCE] = math.nan
        else:
            if math.isnan(e[E_SINCE]):
                e[E_SINCE] = t
            if t - e[E_SINCE] >= e[E_LOST_AFTER]:
                code = LOST_OUTSIDE
            v = min(max(v, v_lo), v_hi)
    if code != 0:
        e[E_LOST] = code
        e[E_LOST_T] = t
        e[E_LOST_V] = v
        e[E_LOST_W] = w
        e[E_LOST_B] = pitch
        e[E_LOST_SINCE] = e[E_SINCE]
        return False
    # prediction (semi-implicit Euler, the actuator exactly)
    dt = e[E_DT]
    w_g = e[E_X + 1]
    dth = e[E_X + 2]
    T_g = e[E_X + 3]
    T_r = p[P_K_AERO] * v * v * bicubic(bx, by, cells, ny, w * R / v, pitch)
    w_r1 = w + dt * (T_r * e[E_C + 7] - e[E_C] * w + e[E_C + 1] * w_g - e[E_C + 2] * dth)
    w_g1 = w_g + dt * (e[E_C + 3] * w - e[E_C + 4] * w_g + e[E_C + 5] * dth - T_g * e[E_C + 6])
    dth1 = dth + dt * (w_r1 - w_g1 * e[E_C + 8])
    T_g1 = T_g + e[E_ACT] * (u[1] - T_g)
    e[E_X] = w_r1
    e[E_X + 1] = w_g1
    e[E_X + 2] = dth1
    e[E_X + 3] = T_g1
    e[E_X + 4] = v
    # correction with the blended steady-state gains
    m = int(e[E_M])
    nr = int(e[E_NR])
    k, f = segment(e[int(e[E_O_CEN]):int(e[E_O_CEN]) + nr], v)
    ha = 1.0 - f
    o_k = int(e[E_O_K])
    for r in range(m):
        e[E_INN + r] = e[E_Y + int(e[E_YROW + r])] - e[E_X + int(e[E_ROW + r])]
    for i in range(5):
        g1 = 0.0
        for r in range(m):
            g1 += e[o_k + (k * 5 + i) * m + r] * e[E_INN + r]
        if f != 0.0:
            g2 = 0.0
            for r in range(m):
                g2 += e[o_k + ((k + 1) * 5 + i) * m + r] * e[E_INN + r]
            e[E_X + i] = e[E_X + i] + ha * g1 + f * g2
        else:
            e[E_X + i] = e[E_X + i] + g1
    v = e[E_X + 4]
    e[E_Z] = e[E_Z] + e[E_ZG] * (v - e[E_Z])
    for i in range(4):
        e[E_XH + i] = e[E_X + i]
    if e[E_SF] != 0.0:  # the controller's generator speed: the measured one through the speed filter
        m_gen = e[E_Y]
        y = (e[E_SF_B] * m_gen + e[E_SF_B + 1] * e[E_SF_U] + e[E_SF_B + 2] * e[E_SF_U + 1]
             + e[E_SF_A] * e[E_SF_Y] + e[E_SF_A + 1] * e[E_SF_Y + 1])
        e[E_SF_U + 1] = e[E_SF_U]
        e[E_SF_U] = m_gen
        e[E_SF_Y + 1] = e[E_SF_Y]
        e[E_SF_Y] = y
        e[E_XH + 1] = y
    e[E_HAVE_IN] = 1.0
    e[E_PIN] = m_pitch
    e[E_TIN] = e[E_Y + 3]
    o_h = int(e[E_O_HIST]) + N_HISTORY * j
    e[o_h] = t
    e[o_h + 1] = v
    e[o_h + 2] = e[E_Z]
    for i in range(4):
        e[o_h + 3 + i] = e[E_XH + i]
    e[E_NS] = j + 1
    return True


@_jit
def est_state(e, s, out):
    """The state the inner controller sees: the held plant estimates, its own states of ``s``, the estimated premise."""
    n = len(s)
    for i in range(4):
        out[i] = e[E_XH + i]
    for i in range(4, n - 1):
        out[i] = s[i]
    out[n - 1] = e[E_Z]


# --------------------------------------------------------------------------------------
# Any other controller (Python twin only; the compiled versions are never called)
# --------------------------------------------------------------------------------------


@_jit
def py_command(objs, r, t, s, w0, w1):
    return math.nan, math.nan


@_jit
def py_derivatives(objs, r, t, s, w0, w1, uc0, uc1, ua0, ua1, out):
    pass


@_jit
def py_output(objs, r, t, s, w0, w1):
    return math.nan, math.nan


def _py_command(objs, r, t, s, w0, w1):
    u = objs[r].command(t, s[4:-1], (s[0], s[1], s[2], s[3]), s[-1], (w0, w1))
    return float(u[0]), float(u[1])


def _py_derivatives(objs, r, t, s, w0, w1, uc0, uc1, ua0, ua1, out):
    d = objs[r].derivatives(t, s[4:-1], (s[0], s[1], s[2], s[3]), s[-1], (w0, w1), (uc0, uc1), (ua0, ua1))
    for i in range(len(out) - 5):
        out[4 + i] = float(d[i])


def _py_output(objs, r, t, s, w0, w1):
    y = objs[r].reference_output(t, s[4:-1], (w0, w1))
    return y[0], y[1]


# --------------------------------------------------------------------------------------
# One stage, one record, the loop
# --------------------------------------------------------------------------------------


@_jit
def command(kind, cp, objs, r, t, s, w0, w1):
    if kind == KIND_MRC:
        return mrc_command(cp, s, s[len(s) - 1], w0, w1)
    if kind == KIND_PI:
        return pi_command(cp, s, s[len(s) - 1], w0, w1)
    return py_command(objs, r, t, s, w0, w1)


@_jit
def reference_output(kind, cp, objs, r, t, s, w0, w1):
    if kind > ESTIMATED:  # the reference model does not see the measurements
        kind -= ESTIMATED
    if kind == KIND_MRC:
        return mrc_output(cp, s, w0, w1)
    if kind == KIND_PI:
        return w0, w1
    return py_output(objs, r, t, s, w0, w1)


@_jit
def stage(kind, cp, objs, r, p, cq, ny, v, ts, s, beta, T_d, w0, w1, uc0, uc1, hold_T, out, e, sh):
    """``ds/dt`` into ``out``; returns ``lam`` and whether ``(lam, beta)`` lies inside the table.

    For an estimated kind the controller's derivatives see :func:`est_state` (built in ``sh``)."""
    bx, by, cells = cq
    w_r = s[0]
    T_g = s[3]
    lam = w_r * p[P_R] / v
    if not (bx[0] <= lam <= bx[len(bx) - 1] and by[0] <= beta <= by[len(by) - 1]):
        return lam, False
    T_r = p[P_K_AERO] * v * v * bicubic(bx, by, cells, ny, lam, beta)
    dw_r, dw_g, ddth, dT = plant_rhs(
        (p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], p[8], p[9]), w_r, s[1], s[2], T_g, T_r, T_d)
    if hold_T or (T_g <= 0.0 and dT < 0.0) or (T_g >= p[P_T_MAX] and dT > 0.0):
        dT = 0.0
    out[0] = dw_r
    out[1] = dw_g
    out[2] = ddth
    out[3] = dT
    z = s[len(s) - 1]
    out[len(s) - 1] = (v - z) / p[P_TAU_Z]
    if kind == KIND_MRC:
        mrc_derivatives(cp, s, z, w0, w1, uc0, uc1, beta, T_d, out)
    elif kind == KIND_PI:
        pi_derivatives(cp, s, z, w0, w1, uc0, uc1, beta, T_d, out)
    elif kind == KIND_MRC_EST:
        est_state(e, s, sh)
        mrc_derivatives(cp, sh, sh[len(sh) - 1], w0, w1, uc0, uc1, beta, T_d, out)
    elif kind == KIND_PI_EST:
        est_state(e, s, sh)
        pi_derivatives(cp, sh, sh[len(sh) - 1], w0, w1, uc0, uc1, beta, T_d, out)
    else:
        py_derivatives(objs, r, ts, s, w0, w1, uc0, uc1, beta, T_d, out)
    return lam, True


@_jit
def record(kind, cp, objs, r, p, cq, ny, rec, j, t, v, s, beta, T_d, w0, w1, uc0):
    bx, by, cells = cq
    w_r = s[0]
    w_g = s[1]
    dth = s[2]
    T_g = s[3]
    lam = w_r * p[P_R] / v
    y0, y1 = reference_output(kind, cp, objs, r, t, s, w0, w1)
    o = j * N_COLUMNS
    rec[o] = t
    rec[o + 1] = v
    rec[o + 2] = s[len(s) - 1]
    rec[o + 3] = w_r
    rec[o + 4] = w_g
    rec[o + 5] = dth
    rec[o + 6] = T_g
    rec[o + 7] = w1
    rec[o + 8] = y1
    rec[o + 9] = T_d
    rec[o + 10] = w0
    rec[o + 11] = y0
    rec[o + 12] = math.degrees(beta)
    rec[o + 13] = math.degrees(uc0)
    if bx[0] <= lam <= bx[len(bx) - 1] and by[0] <= beta <= by[len(by) - 1]:
        rec[o + 14] = p[P_K_AERO] * v * v * bicubic(bx, by, cells, ny, lam, beta)
    else:  # outside: the run diverges here
        rec[o + 14] = math.nan
    rec[o + 15] = lam
    n = p[P_N]
    rec[o + 16] = n * n * (p[P_KS] * dth + p[P_DS] * (w_r - w_g * p[6]))
    rec[o + 17] = p[P_ETA] * T_g * w_g


@_jit
def run_batch(kind, CP, objs, P, cq, ny, WIND, REFS, FAULT, S, U, n_steps, dt, every,
              REC, NREC, STATUS, STOP, INFO, work, EST):
    """Integrate every run of the batch from ``k = 0`` to ``n_steps`` (see :func:`wtmrc.sim.simulate_batch`).

    Per run ``r``: ``CP[r]`` controller parameters, ``P[r]`` plant row,
    ``WIND[r]`` the wind at ``k dt``, ``k dt + dt/2`` and ``k dt + dt``
    (three blocks of ``n_steps + 1``), ``REFS[r]`` the references at ``k dt``
    (``2 (n_steps + 1)``, interleaved), ``FAULT[r]`` 0 / 1 (limits lifted) /
    2 (torque removed) at ``k dt``, ``S[r]`` the state (in: initial, out:
    final), ``U[r]`` the applied ``(beta, T_g_d)`` (in: ``u_0``, out: last),
    ``REC[r]`` the records (``N_COLUMNS`` per sample), ``NREC[r]`` their
    number, ``STATUS[r]``, ``STOP[r]`` the time of a stop, ``INFO[r]`` the
    values a message names. ``work`` holds 6 rows of scratch (state length).
    ``EST[r]`` the estimator of an estimated kind (:func:`est_sample`; unused otherwise).
    The state of a run is ``[omega_r, omega_g, delta_theta, T_g, x_c..., z]``
    (``x_c`` the controller's state, ``z`` the premise).
    """
    n_runs = len(S)
    ns = len(S[0])
    n1 = n_steps + 1
    h2 = dt / 2.0
    h6 = dt / 6.0
    k1 = work[0]
    k2 = work[1]
    k3 = work[2]
    k4 = work[3]
    s2 = work[4]
    sh = work[5]
    for r in range(n_runs):
        STATUS[r] = RUNNING
        NREC[r] = 0
    for k in range(n1):
        t = k * dt
        for r in range(n_runs):
            if STATUS[r] != RUNNING:
                continue
            s = S[r]
            p = P[r]
            cp = CP[r]
            wr = WIND[r]
            u = U[r]
            w0 = REFS[r][2 * k]
            w1 = REFS[r][2 * k + 1]
            e = EST[r]
            if kind > ESTIMATED:  # sample the sensors, update the estimates, command on them
                if est_sample(e, t, s, u, p, cq, ny):
                    est_state(e, s, sh)
                    uc0, uc1 = command(kind - ESTIMATED, cp, objs, r, t, sh, w0, w1)
                else:  # lost track: a non-finite command ends the run (the reason is in e)
                    uc0, uc1 = math.nan, math.nan
            else:
                uc0, uc1 = command(kind, cp, objs, r, t, s, w0, w1)
            fault = FAULT[r][k]
            hold_T = fault == 2
            if hold_T:
                s[3] = 0.0
            beta = u[0]
            T_d = u[1]
            # pitch: rate limit, then saturation
            b_new = min(max(uc0, beta - p[P_D_BETA]), beta + p[P_D_BETA])
            beta = min(max(b_new, p[P_BETA_LO]), p[P_BETA_HI])
            # torque demand: rate limit (not in a fault), then saturation
            if fault != 0:
                T_d = uc1
            else:
                T_new = min(max(uc1, T_d - p[P_D_T]), T_d + p[P_D_T])
                T_d = min(max(T_new, 0.0), p[P_T_MAX])
            u[0] = beta
            u[1] = T_d
            if not (math.isfinite(beta) and math.isfinite(T_d)):
                STATUS[r] = BAD_COMMAND
                STOP[r] = t
                INFO[r][0] = uc0
                INFO[r][1] = uc1
                continue
            bx, by, _ = cq
            v = wr[k]
            lam_t = s[0] * p[P_R] / v
            outside = not (bx[0] <= lam_t <= bx[len(bx) - 1] and by[0] <= beta <= by[len(by) - 1])
            if k % every == 0 or outside:
                record(kind, cp, objs, r, p, cq, ny, REC[r], NREC[r], t, v, s, beta, T_d, w0, w1, uc0)
                NREC[r] += 1
            if outside:
                STATUS[r] = OUTSIDE_TABLE
                STOP[r] = t
                INFO[r][0] = lam_t
                INFO[r][1] = beta
                continue
            if k == n_steps:
                STATUS[r] = OK
                continue
            vm = wr[n1 + k]
            ve = wr[2 * n1 + k]
            lam, ok = stage(kind, cp, objs, r, p, cq, ny, v, t, s, beta, T_d, w0, w1, uc0, uc1, hold_T, k1, e, sh)
            ts = t
            if ok:
                for i in range(ns):
                    s2[i] = s[i] + h2 * k1[i]
                ts = t + h2
                lam, ok = stage(kind, cp, objs, r, p, cq, ny, vm, ts, s2, beta, T_d, w0, w1, uc0, uc1, hold_T, k2, e, sh)
            if ok:
                for i in range(ns):
                    s2[i] = s[i] + h2 * k2[i]
                lam, ok = stage(kind, cp, objs, r, p, cq, ny, vm, ts, s2, beta, T_d, w0, w1, uc0, uc1, hold_T, k3, e, sh)
            if ok:
                for i in range(ns):
                    s2[i] = s[i] + dt * k3[i]
                ts = t + dt
                lam, ok = stage(kind, cp, objs, r, p, cq, ny, ve, ts, s2, beta, T_d, w0, w1, uc0, uc1, hold_T, k4, e, sh)
            if not ok:
                STATUS[r] = OUTSIDE_TABLE
                STOP[r] = ts
                INFO[r][0] = lam
                INFO[r][1] = beta
                continue
            for i in range(ns):
                s[i] = s[i] + h6 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i])
            if s[3] < 0.0:
                s[3] = 0.0
            elif s[3] > p[P_T_MAX]:
                s[3] = p[P_T_MAX]
            finite = True
            for i in range(ns):
                if not math.isfinite(s[i]):
                    finite = False
            t1 = t + dt
            if not finite:
                STATUS[r] = BAD_STATE
                STOP[r] = t1
                continue
            if s[0] > p[P_OMEGA_MAX] or s[0] <= 0.0:
                STATUS[r] = BAD_SPEED
                STOP[r] = t1
                INFO[r][0] = s[0]
                continue


# --------------------------------------------------------------------------------------
# The Python twin: the same code objects, the leaf functions uncompiled
# --------------------------------------------------------------------------------------

_KERNEL_FUNCTIONS = ("bicubic", "mrc_law_offset", "_partial_load_limit", "mrc_torque_reference", "mrc_command", "mrc_output",
                     "mrc_derivatives", "pi_gains", "pi_command", "pi_derivatives", "est_sample", "est_state", "command",
                     "reference_output", "stage", "record", "run_batch")


def _python_twin() -> types.SimpleNamespace:
    ns = dict(globals())
    ns.update(segment=_segment_py, plant_rhs=_plant_rhs_py, law_command=_law_command_py,
              partial_load_torque=_plt_py, derated_torque_reference=_derate_py, py_command=_py_command, py_derivatives=_py_derivatives,
              py_output=_py_output)
    for name in _KERNEL_FUNCTIONS:
        f = globals()[name]
        f = getattr(f, "py_func", f)
        ns[name] = types.FunctionType(f.__code__, ns, name, f.__defaults__, f.__closure__)
    return types.SimpleNamespace(**{name: ns[name] for name in _KERNEL_FUNCTIONS + ("segment",)})


#: The Python twin of the kernel (same source): ``PY.run_batch``, ``PY.mrc_command``, ...
PY = _python_twin()


# --------------------------------------------------------------------------------------
# Several threads: the same loop, one run per task
# --------------------------------------------------------------------------------------

if HAVE_NUMBA:
    from numba import prange as _prange

    @_njit(cache=True, parallel=True)
    def run_batch_threads(kind, CP, P, cq, ny, WIND, REFS, FAULT, S, U, n_steps, dt, every,
                          REC, NREC, STATUS, STOP, INFO, WORK, EST):
        """:func:`run_batch` on each run separately, the runs spread over numba's threads (``WORK[r]`` per run)."""
        dummy = CP[0, :1]
        for r in _prange(len(S)):
            run_batch(kind, CP[r:r + 1], dummy, P[r:r + 1], cq, ny, WIND[r:r + 1], REFS[r:r + 1], FAULT[r:r + 1],
                      S[r:r + 1], U[r:r + 1], n_steps, dt, every, REC[r:r + 1], NREC[r:r + 1], STATUS[r:r + 1],
                      STOP[r:r + 1], INFO[r:r + 1], WORK[r], EST[r:r + 1])


# --------------------------------------------------------------------------------------
# Cache housekeeping: numba checks only this file's time stamp, not the leaf functions'
# --------------------------------------------------------------------------------------


def _dependency_stamp() -> str:
    """A hash of the source of the leaf functions compiled into the kernel (from other modules)."""
    import hashlib
    import inspect

    h = hashlib.sha256()
    for f in (_segment_py, _plant_rhs_py, _law_command_py, _plt_py, _derate_py):
        h.update(inspect.getsource(f).encode())
    return h.hexdigest()


def _refresh_cache() -> None:
    """Drop the kernel's cached machine code when a leaf function changed since it was compiled.

    numba invalidates a cached function when its own source file changes; the
    kernel also inlines :func:`wtmrc.plant.segment`, :func:`wtmrc.plant.plant_rhs`,
    :func:`wtmrc.design.law_command`, :func:`wtmrc.control.partial_load_torque` and
    :func:`wtmrc.control.derated_torque_reference`
    from other files, so a stamp of their source is kept next to the cache and
    the cache is flushed when it differs. Never fails: housekeeping only.
    """
    try:
        cache = run_batch._cache
        path = os.path.join(cache._cache_path, "wtmrc_kernel.dependencies")
        stamp = _dependency_stamp()
        try:
            with open(path, encoding="ascii") as fh:
                if fh.read() == stamp:
                    return
        except OSError:
            pass
        for name in _KERNEL_FUNCTIONS + ("run_batch_threads",):
            d = globals().get(name)
            if d is not None and hasattr(d, "_cache"):
                d._cache.flush()
        os.makedirs(cache._cache_path, exist_ok=True)
        with open(path, "w", encoding="ascii") as fh:
            fh.write(stamp)
    except Exception:  # pragma: no cover - a read-only or unusual cache location
        pass


if HAVE_NUMBA:
    _refresh_cache()
