"""The estimator's sampling steps as flat functions, and the compiled estimator's row layout.

:class:`wtmrc.measure.measured.EstimatedMeasurements` writes its estimator row
(:meth:`~wtmrc.measure.measured.EstimatedMeasurements.kernel_estimator`) in the
layout below, and the simulator's compiled kernel (:mod:`wtmrc.sim.kernel`)
reads and updates it sample by sample.
"""

from __future__ import annotations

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
