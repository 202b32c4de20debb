"""Mrc controller: from the former ``sim`` module."""

from __future__ import annotations

import math

import numpy as np

from wtmrc._validation import check_finite, check_increasing
from wtmrc.control.laws import (KIND_MRC, mrc_command, mrc_derivatives, mrc_gain_premise, mrc_output, mrc_references,
                                mrc_torque_reference)
from wtmrc.control.partial_load import DERATING_BAND
from wtmrc.control.protocol import FlatLawController
from wtmrc.design.mrc import ReferenceModel
from wtmrc.design.pdc import PDCLaw
from wtmrc.plant.models import rule_operating_points
from wtmrc.plant.operating_strategy import optimal_mode_constant
from wtmrc.plant.turbine import default_aerodynamics, nrel5mw


def _as_float_list(name: str, value, length: int) -> list[float]:
    out = [float(a) for a in value]
    if len(out) != length:
        raise ValueError(f"{name} must have length {length}, got {len(out)}")
    if not all(math.isfinite(a) for a in out):
        raise ValueError(f"{name} must contain only finite numbers, got {out}")
    return out


def _scheduled_law(rules, K, K_w, reference, schedule, params) -> PDCLaw:
    """The PDC law of a rule schedule: each rule's offsets at its own operating point and references.

    ``x_bar_0,i = [x_0,i, x_r,ss(w_i), 0]``; the feedforward acts relative to the rated references
    ``w_0`` (the law's one ``w0``), so each rule's input offset absorbs ``K_w,i (w_0 - w_i)``: at
    the rule, ``u = u_0,i + K_w,i (w - w_i) - K_i (x_bar - x_bar_0,i)``.
    """
    w_rated = np.array([params.omega_r_rated, params.T_g_rated])
    W = np.asarray(schedule.references, dtype=float)
    xr_ss = -np.linalg.solve(reference.A_r, reference.E_r @ W.T).T
    x_bar0 = np.concatenate([np.asarray(schedule.x0, dtype=float), xr_ss, np.zeros((W.shape[0], 2))], axis=1)
    u0 = np.asarray(schedule.u0, dtype=float) - np.einsum("nij,nj->ni", K_w, W - w_rated)
    return PDCLaw(rules, K, K_w=K_w, x_bar0=x_bar0, u0=u0, w0=w_rated)


class MRCPDCController(FlatLawController):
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
        ``reference`` (a :class:`wtmrc.design.ReferenceModel` with ``l`` states,
        2 inputs, 2 outputs), e.g. ``wtmrc.study.registry.mrc("mrc-block-diagonal")``.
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
        pitch and low speed (:func:`wtmrc.control.partial_load_torque`);
        ``None``: ``mrc.partial_load``.
    derate : bool, optional
        Derate the torque reference that enters the reference model (and the
        feedforward) by :func:`wtmrc.control.derated_torque_reference` of the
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

        ref = getattr(mrc, "reference", None)
        if not isinstance(ref, ReferenceModel):
            raise TypeError(f"mrc.reference must be a ReferenceModel, got {type(ref).__name__}")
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

            turbine_aero = default_aerodynamics(nrel5mw())
        self.schedule = getattr(mrc, "schedule", None)
        if self.schedule is not None:
            if coordinates != "deviation" or self.partial_load or self.derate:
                raise ValueError("a controller with a rule schedule runs in deviation coordinates on its own rules: "
                                 f"coordinates must be 'deviation' (got {coordinates!r}), partial_load and derate "
                                 f"False (got {self.partial_load}, {self.derate})")
            if turbine_aero is None:
                turbine_aero = default_aerodynamics(nrel5mw())
            self.law = _scheduled_law(rules, K, K_w, ref, self.schedule, turbine_aero.params)
        elif coordinates == "deviation":
            ops = rule_operating_points(turbine_aero, rules.tolist())
            self.law = PDCLaw.deviation(rules, K, ref, ops, turbine_aero.params, K_w=K_w)
        else:
            self.law = PDCLaw(rules, K, K_w=K_w)
        fallback = [0.0, 0.0, 0.0]
        if self.partial_load or self.derate:

            p_pl = turbine_aero.params
            fallback = [p_pl.n_G, p_pl.beta_min + math.radians(1.0),
                        optimal_mode_constant(p_pl, turbine_aero) * p_pl.omega_g_rated**2 / p_pl.T_g_rated]
        # which integrator drives which input (for the anti-windup option)
        # (with a rule schedule, over the rules that use both integrators)
        both = slice(None) if self.schedule is None else np.all(self.schedule.integrators == 1.0, axis=1)
        KI = np.abs(K[both, :, self.N_PLANT + l:]).sum(axis=0)
        self._aw_index = [int(np.argmax(KI[k])) for k in range(2)]

        head = [float(l), float(self.anti_windup), float(self.partial_load), *map(float, self._aw_index), *fallback,
                float(self.derate), *map(float, DERATING_BAND)]
        blocks = [head, ref.A_r.ravel(), ref.E_r.ravel(), ref.C_r.ravel(), ref.F_r.ravel(), self.law.flat()]
        if self.schedule is not None:  # laws.MRC_HEAD's schedule block
            blocks += [[float(rules.size)], self.schedule.references.T.ravel(), self.schedule.integrators.T.ravel()]
        self.kernel_parameters = np.concatenate(blocks)
        self._cp = self.kernel_parameters.tolist()

    #: Kind of compiled kernel that runs this controller (:mod:`wtmrc.sim.kernel`).
    kernel_kind = KIND_MRC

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
        w0 = _as_float_list("refs0", refs0, 2)
        z0 = check_finite("z0", z0)
        z_gain = mrc_gain_premise(self._cp, z0, w0[0], w0[1])
        w0 = mrc_references(self._cp, z0, w0[0], w0[1])
        w0 = np.array([w0[0], mrc_torque_reference(self._cp, x0[1], w0[0], w0[1])])
        ref = self.reference
        xr0 = -np.linalg.solve(ref.A_r, ref.E_r @ w0)
        n, l = self.N_PLANT, self.n_ref
        law = self.law
        h = law.weights(z_gain)
        Kb = law.gain(h)
        xb_off, u_off = law.offsets(z_gain)
        KbI = Kb[:, n + l:]
        u_off = u_off + np.tensordot(h, law.K_w, axes=1) @ (w0 - law.w0)
        # u0 = u_off - Kb (x_bar - x_bar_off), solved for the integrator part of x_bar
        rhs = (u_off - u0) - Kb[:, :n] @ (x0 - xb_off[:n]) - Kb[:, n:n + l] @ (xr0 - xb_off[n:n + l])
        if abs(np.linalg.det(KbI)) >= 1e-12 * max(1.0, np.abs(KbI).max()) ** 2:
            xI = np.linalg.solve(KbI, rhs)
        else:
            # an integrator no rule at z0 uses (a rule schedule's partial load) starts at zero
            xI = np.linalg.lstsq(KbI, rhs, rcond=None)[0] if self.schedule is not None else None
            if xI is None or np.abs(KbI @ xI - rhs).max() > 1e-9 * max(1.0, np.abs(rhs).max()):
                raise ValueError(
                    f"the integral gain at z0 = {z0:g} m/s is singular, K_I = {(-KbI).tolist()}: "
                    "no integrator state gives a bumpless start"
                )
        xI0 = xI + xb_off[n + l:]
        return xr0.tolist() + xI0.tolist()

    # command and derivatives (FlatLawController) run the laws of wtmrc.control.laws as Python:
    # the simulator runs the compiled ones on the same parameters.
    law_command = staticmethod(mrc_command)
    law_derivatives = staticmethod(mrc_derivatives)

    def reference_output(self, t, xc, refs):
        return mrc_output(self._cp, [0.0] * 4 + [float(a) for a in xc], refs[0], refs[1])

