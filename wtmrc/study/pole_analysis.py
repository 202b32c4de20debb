"""Frozen closed-loop poles on the elastic model (the 3-DOF drive train with its torque actuator).

The PI at its schedule points and the MRC PDC law at its rules
(:func:`elastic_closed_loop_poles`, :func:`mrc_closed_loop_poles`), the drive-train mode's
damping, and a law's frozen loops along the operating strategy's trajectory, between its rules too
(:func:`frozen_trajectory_poles`).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from wtmrc._validation import as_vector, check_positive
from wtmrc.control.pi_tuning import PIGainSchedule
from wtmrc.design.mrc import augment
from wtmrc.design.pdc import PDCLaw
from wtmrc.plant.models import DriveTrainActuatorModel
from wtmrc.plant.operating_strategy import strategy_operating_point, strategy_range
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


def frozen_trajectory_poles(mrc, wind_speeds, *, tau_T_g_act: float | None = None) -> dict[str, np.ndarray]:
    """The MRC PDC law's frozen closed loops along the operating strategy's trajectory.

    At each wind speed ``v`` the plant (:class:`wtmrc.plant.DriveTrainActuatorModel`, the
    simulation's 3-DOF drive train and torque actuator) is linearised at the strategy's steady
    state (:func:`wtmrc.plant.strategy_operating_point`: fine pitch and the torque law below
    rated, the full-load steady state above), not at a rule: between two rules the loop is the
    true linearisation under the blended law. The law is the one the simulator runs with the
    premise held at ``v``: the gains ``sum_j h_j(v) K_j`` and, for a controller with a rule
    schedule (:class:`wtmrc.design.RuleSchedule`, e.g. ``mrc-envelope``), each tracking error
    integrated by its blended weight ``sum_j h_j(v) w_j`` (an integrator no active rule uses
    stands still: its mode is 0). The reference-model poles are left out (not controllable).

    A frozen analysis: each loop is the closed loop for a constant wind. It says nothing of how
    fast the premise may move (the LMI certificate of a family does), and it is not a certificate.

    Parameters
    ----------
    mrc : wtmrc.design.MRCController
        The law (``rules``, ``K``, ``reference``, ``aero``, ``schedule``).
    wind_speeds : array_like
        Wind speeds in m/s, inside the strategy's range (:func:`wtmrc.plant.strategy_range`).
    tau_T_g_act : float, optional
        Torque actuator time constant in s (default the turbine's).

    Returns
    -------
    dict
        ``wind_speed`` (N,); ``poles`` (N, 6) the controllable part's eigenvalues (plant and both
        integrators), sorted by increasing magnitude; ``torque_integrator`` (N,) the real part of
        the mode in which the torque integrator ``x_I_T`` participates most, and ``slowest`` (N,)
        the largest real part of the other five; ``torque_weight`` (N,) the weight by which the law
        integrates the torque's tracking error.

    Raises
    ------
    ValueError
        For no wind speeds or wind speeds outside the strategy's range, before any linearisation.
    """
    aero = mrc.aero
    v = as_vector("wind_speeds", wind_speeds)
    lo, hi = strategy_range(aero)
    if v.size == 0:
        raise ValueError("wind_speeds must hold at least one wind speed")
    if v.min() < lo or v.max() > hi:
        raise ValueError(f"wind_speeds must lie in the strategy's range [{lo:.4g}, {hi:.4g}] m/s, got "
                         f"{v.min():g} to {v.max():g} m/s")
    model = DriveTrainActuatorModel(aero.params, aero, tau_T_g_act=tau_T_g_act)
    aug = augment(TSModel.from_operating_points(model, [strategy_operating_point(aero, float(x)) for x in v]),
                  mrc.reference)
    law = PDCLaw(mrc.rules, mrc.K)
    weights_of = (np.ones((law.rules.size, 2)) if mrc.schedule is None else mrc.schedule.integrators)
    idx, integrators = aug.controllable_index, aug.integrator_index
    t_int = int(np.flatnonzero(idx == integrators[1])[0])  # x_I_T's place in the controllable part
    out = {"wind_speed": v, "poles": [], "torque_integrator": [], "slowest": [], "torque_weight": []}
    for k, x in enumerate(v):
        h = law.weights(float(x))
        weight = h @ weights_of
        A = aug.A_bar[k].copy()
        A[integrators, :] *= weight[:, None]
        Acl = (A - aug.B_bar[k] @ law.gain(h))[np.ix_(idx, idx)]
        ev, left, right = scipy.linalg.eig(Acl, left=True, right=True)
        share = np.abs(left.conj() * right)
        mode = int(np.argmax(share[t_int] / share.sum(axis=0)))
        out["poles"].append(ev[np.lexsort((ev.imag, np.abs(ev)))])
        out["torque_integrator"].append(float(ev[mode].real))
        out["slowest"].append(float(np.delete(ev, mode).real.max()))
        out["torque_weight"].append(float(weight[1]))
    return {key: np.array(val) for key, val in out.items()}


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

