"""Test helper for the simulation tests: a controller designed here, not the paper's.

``lqr_gains`` designs MRC gains (same shape and meaning as ``wtmrc.design``'s: ``K``
(N, 2, 8) on ``x_bar = [x, x_r, x_I]`` with ``K_bar = [K_x, K_xr, -K_I]``) by LQR on
each rule's controllable part (plant plus integrators) in per unit, with a unit feedforward of the reference model's torque state to the torque demand
(and no other reference-state gain). It only serves to exercise the simulation before and
independently of the LMI design.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from wtmrc.plant.models import DriveTrainActuatorModel
from wtmrc.design.mrc import ReferenceModel, augment, first_order_reference
from wtmrc.plant.ts import TSModel
from wtmrc.plant.turbine import nrel5mw


@dataclass(frozen=True)
class FakeMRC:
    rules: np.ndarray
    K: np.ndarray
    reference: ReferenceModel
    taus: tuple = (4.0, 0.3)

    def with_reference_time_constants(self, tau_omega_r=None, tau_T_g=None):
        taus = (tau_omega_r or self.taus[0], tau_T_g or self.taus[1])
        return replace(self, reference=first_order_reference(*taus), taus=taus)


def lqr_gains(rules=(12.0, 14.0, 16.0, 18.0, 20.0, 22.0, 24.0), taus=(4.0, 0.3),
              q=(10.0, 0.0, 1.0, 0.1, 10.0, 10.0), feedforward=1.0) -> FakeMRC:
    import control

    p = nrel5mw()
    ts = TSModel.from_model(DriveTrainActuatorModel(p), rules)
    ref = first_order_reference(*taus)
    Ac, Bc = augment(ts, ref).controllable_part()
    sx = np.array([p.omega_r_rated, p.omega_g_rated, p.T_g_rated / (p.k_S * p.n_G), p.T_g_rated,
                   p.omega_r_rated, p.T_g_rated])
    su = np.array([np.radians(10.0), p.T_g_rated])
    gains = []
    for i in range(len(rules)):
        A = Ac[i] / sx[:, None] * sx[None, :]
        B = Bc[i] / sx[:, None] * su[None, :]
        K, _, _ = control.lqr(A, B, np.diag(q), np.eye(2))
        Kc = (su[:, None] * K) / sx[None, :]
        Kb = np.zeros((2, 8))
        Kb[:, :4] = Kc[:, :4]
        Kb[:, 6:] = Kc[:, 4:]
        Kb[1, 5] = -feedforward  # T_g_d += feedforward * T_g_ref (reference-model state)
        gains.append(Kb)
    return FakeMRC(np.asarray(rules, dtype=float), np.array(gains), ref, tuple(taus))


def scheduled_lqr_controller():
    """``lqr_gains`` with a rule schedule (:class:`wtmrc.design.RuleSchedule`), as an
    :class:`~wtmrc.control.MRCPDCController`: the first rule a partial-load one (references 0.8 and
    0.6 of rated, its torque integrator unused), the others full-load rules at rated references."""
    import types

    from wtmrc.control.mrc_controller import MRCPDCController
    from wtmrc.design.controller import RuleSchedule

    g = lqr_gains()
    p = nrel5mw()
    n = g.rules.size
    x0 = np.tile([p.omega_r_rated, p.omega_g_rated, p.T_g_rated / (p.k_S * p.n_G), p.T_g_rated], (n, 1))
    refs = np.tile([p.omega_r_rated, p.T_g_rated], (n, 1))
    refs[0] = [0.8 * p.omega_r_rated, 0.6 * p.T_g_rated]
    integrators = np.ones((n, 2))
    integrators[0, 1] = 0.0
    sched = RuleSchedule(x0=x0, u0=np.tile([0.0, p.T_g_rated], (n, 1)), references=refs, integrators=integrators)
    return MRCPDCController(types.SimpleNamespace(rules=g.rules, K=g.K, reference=g.reference, schedule=sched),
                            anti_windup=True)
