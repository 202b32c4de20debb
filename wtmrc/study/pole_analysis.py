"""Pole analysis: from the former ``baseline`` module."""

from __future__ import annotations

import numpy as np

from wtmrc._validation import check_positive
from wtmrc.control.pi_tuning import PIGainSchedule
from wtmrc.design.mrc import augment
from wtmrc.plant.models import DriveTrainActuatorModel
from wtmrc.plant.ts import TSModel
from wtmrc.plant.turbine import Aerodynamics, TurbineParameters, steady_state


def elastic_closed_loop_poles(schedule: PIGainSchedule, params: TurbineParameters, aero: Aerodynamics | None = None,
                              *, speed_filter_tau: float | None = None, tau_T_g_act: float | None = None) -> np.ndarray:
    """Eigenvalues of the PI on the frozen elastic model, one row per schedule point.

    The plant is :class:`wtmrc.plant.DriveTrainActuatorModel` (3-DOF drive
    train plus torque actuator) linearised at each operating point of the
    schedule, with constant torque demand; the PI acts on the generator speed
    (optionally through a first-order filter of time constant
    ``speed_filter_tau``). The tuning model is the stiff 1-DOF one, so these
    poles are *not* placed exactly: they show what the placement is worth on
    the model the simulation uses (the pitch-loop pair near ``omega_n``,
    ``zeta``, the drive-train mode near 13.9 rad/s, the actuator pole
    ``-1/tau_T_g_act``).

    Returns
    -------
    ndarray, shape (N, 5) or (N, 6) with the filter; complex, sorted by
    increasing magnitude.
    """

    model = DriveTrainActuatorModel(params, aero, tau_T_g_act=tau_T_g_act)
    tau_f = None if speed_filter_tau is None else check_positive("speed_filter_tau", speed_filter_tau)
    out = []
    for k in range(len(schedule)):
        op = steady_state(model.aero, float(schedule.wind_speed[k]))
        A, B, _ = model.jacobians(*model.equilibrium(op))
        kp, ki = float(schedule.kp[k]), float(schedule.ki[k])
        b = B[:, 0]
        n = 6 if tau_f is not None else 5
        M = np.zeros((n, n))
        M[:4, :4] = A
        M[:4, 4] = b  # beta_I
        meas = 5 if tau_f is not None else 1  # index of the measured generator speed
        # beta = beta_I + kp (w_ref - omega_g,meas);  d beta_I/dt = ki (w_ref - omega_g,meas)
        M[:4, meas] += -kp * b
        M[4, meas] = -ki
        if tau_f is not None:
            M[5, 1] = 1.0 / tau_f
            M[5, 5] = -1.0 / tau_f
        ev = np.linalg.eigvals(M)
        out.append(ev[np.lexsort((ev.imag, np.abs(ev)))])
    return np.array(out)


def mrc_closed_loop_poles(mrc, params: TurbineParameters, aero: Aerodynamics | None = None,
                          *, tau_T_g_act: float | None = None) -> np.ndarray:
    """For comparison: the MRC PDC controller's frozen closed loops on the same elastic model.

    For each rule ``i`` of ``mrc`` (``rules``, ``K``, ``reference``, e.g.
    :func:`wtmrc.study.registry.gains` of ``"mrc-block-diagonal"``), the eigenvalues of the
    controllable part of ``A_bar_i - B_bar_i K_i`` (plant plus integrators,
    :meth:`wtmrc.design.AugmentedTS.closed_loop_eigenvalues`) of the augmented
    model built from :class:`wtmrc.plant.DriveTrainActuatorModel` at the rule's
    operating point. The reference-model poles are left out (not
    controllable). Rows sorted by increasing magnitude, shape ``(N, 6)``.
    """

    model = DriveTrainActuatorModel(params, aero, tau_T_g_act=tau_T_g_act)
    rules = np.asarray(mrc.rules, dtype=float)
    aug = augment(TSModel.from_model(model, rules), mrc.reference)
    out = []
    for i in range(rules.size):
        ev, _ = aug.closed_loop_eigenvalues(mrc.K, i, i)
        out.append(ev[np.lexsort((ev.imag, np.abs(ev)))])
    return np.array(out)


def drive_train_damping(poles, band=(10.0, 20.0)) -> np.ndarray:
    """Damping ratio of the drive-train pair in each row of ``poles``.

    The drive-train pair is the eigenvalue with the largest imaginary part
    inside ``band`` (rad/s; the free-free torsion mode of the NREL 5 MW model is
    near 13.9 rad/s). NaN for a row without one.
    """
    poles = np.atleast_2d(np.asarray(poles))
    out = np.full(poles.shape[0], np.nan)
    for k, row in enumerate(poles):
        inside = row[(row.imag >= band[0]) & (row.imag <= band[1])]
        if inside.size:
            p = inside[np.argmax(inside.imag)]
            out[k] = -p.real / abs(p)
    return out


def open_loop_drive_train_mode(params: TurbineParameters, wind_speed: float, aero: Aerodynamics | None = None,
                               *, tau_T_g_act: float | None = None) -> complex:
    """The drive-train eigenvalue (positive imaginary part) of the frozen elastic model at fixed pitch and torque demand."""

    model = DriveTrainActuatorModel(params, aero, tau_T_g_act=tau_T_g_act)
    A, _, _ = model.jacobians(*model.equilibrium(steady_state(model.aero, wind_speed)))
    ev = np.linalg.eigvals(A)
    return complex(ev[np.argmax(ev.imag)])

