"""The estimator's sampling steps as flat functions, and the compiled estimator's row layout.

:class:`wtmrc.measure.measured.EstimatedMeasurements` writes its estimator row
(:meth:`~wtmrc.measure.measured.EstimatedMeasurements.kernel_estimator`) in the
layout below, and the simulator's compiled kernel (:mod:`wtmrc.sim.kernel`)
reads and updates it sample by sample.
"""

from __future__ import annotations

import math

import numpy as np

# The estimator row e = EST[r] of the compiled kernel: parameters, the estimator's state, then per
# sample the sensor noise (4, drawn beforehand from the sensors' own stream), the raw readings (4, the
# delay lines) and the history (7: t, wind estimate, premise estimate, omega_r, omega_g, delta_theta,
# T_g). Written by EstimatedMeasurements.kernel_estimator, read back by EstimatedMeasurements.kernel_finished.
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


# --------------------------------------------------------------------------------------
# The steps: plain arithmetic on scalars and indexables (Python here, compiled by the kernel)
# --------------------------------------------------------------------------------------


def sensor_reading(true, sigma, noise, quantum):
    """One sensor's reading: ``true`` plus ``sigma`` times the standard normal ``noise``, quantised to ``quantum`` (if > 0).

    The rounding is to the nearest multiple, ties to even (as Python's ``round``).
    """
    y = true + sigma * noise
    if quantum > 0.0:
        y = quantum * np.rint(y / quantum)
    return y


def table_guard(t, v, w, beta, tsr_lo, tsr_hi, pitch_lo, pitch_hi, R, since, lost_after):
    """The table guard on a wind estimate: ``(code, v, since)``.

    ``code`` is 0 while the estimator keeps track (``v`` then projected onto the
    wind range where the tip-speed ratio ``w R / v`` lies in ``[tsr_lo,
    tsr_hi]``), else :data:`LOST_NOT_FINITE`, :data:`LOST_PITCH` or
    :data:`LOST_OUTSIDE` (``v`` then as given). ``since`` is the time the
    estimate left that range (NaN while inside): pass back the returned one.
    """
    if not (math.isfinite(v) and math.isfinite(w)) or w <= 0.0:
        return LOST_NOT_FINITE, v, since
    if not (pitch_lo <= beta <= pitch_hi):
        return LOST_PITCH, v, since
    v_lo = w * R / tsr_hi
    v_hi = w * R / tsr_lo
    if v_lo <= v <= v_hi:
        return 0, v, math.nan
    if math.isnan(since):
        since = t
    if t - since >= lost_after:
        return LOST_OUTSIDE, v, since
    return 0, min(max(v, v_lo), v_hi), since


def observer_predict(c, act, dt, T_r, w_r, w_g, dth, T_g, T_d):
    """The drive-train observer's prediction over ``dt``: ``(omega_r, omega_g, delta_theta, T_g)``.

    Semi-implicit Euler (the speeds first, then the torsion with the new
    speeds), the actuator exactly (``act = 1 - exp(-dt / tau)``). ``c`` are the
    observer's coefficients ``(a11, a12, a13, a21, a22, a23, 1 / J_g, 1 / J_r,
    1 / n)`` (:attr:`wtmrc.measure.estimation.DriveTrainObserver.coefficients`),
    ``T_r`` the aerodynamic torque, ``T_d`` the torque demand.
    """
    w_r1 = w_r + dt * (T_r * c[7] - c[0] * w_r + c[1] * w_g - c[2] * dth)
    w_g1 = w_g + dt * (c[3] * w_r - c[4] * w_g + c[5] * dth - T_g * c[6])
    dth1 = dth + dt * (w_r1 - w_g1 * c[8])
    T_g1 = T_g + act * (T_d - T_g)
    return w_r1, w_g1, dth1, T_g1


def observer_correct(x, o_x, K, o_k, nx, m, k, ha, hb, inn, o_inn):
    """The observer's correction in place: ``x[o_x + i] += (ha K_k + hb K_k+1) inn`` for ``i < nx``.

    ``K[o_k:]`` are the steady-state gains of every rule, flat (rule, state,
    reading), ``inn[o_inn:o_inn + m]`` the ``m`` innovations, ``(k, ha, hb)``
    the rule and the weights of the wind estimate. The innovation's weights are
    blended, not the gains (one rule only where ``hb == 0``).
    """
    for i in range(nx):
        g1 = 0.0
        for r in range(m):
            g1 += K[o_k + (k * nx + i) * m + r] * inn[o_inn + r]
        if hb != 0.0:
            g2 = 0.0
            for r in range(m):
                g2 += K[o_k + ((k + 1) * nx + i) * m + r] * inn[o_inn + r]
            x[o_x + i] = x[o_x + i] + ha * g1 + hb * g2
        else:
            x[o_x + i] = x[o_x + i] + g1


#: The steps the kernel compiles (:mod:`wtmrc.sim.kernel`).
STEP_FUNCTIONS = ("sensor_reading", "table_guard", "observer_predict", "observer_correct")
