"""The designed controller: the combined MRC PDC gains with the law's options, as the simulation runs them.

:class:`MRCController` is what a design delivers and what the design cache
stores: the rules, ``K_MT`` per rule, the reference model, the feedforward and
the law's options. :func:`mrc_controller` assembles one from the designs of a
formulation, :func:`paper_form` writes a feedback on ``[x, x_I]`` in the paper's
form. Neither solves an LMI: reading a controller from the cache needs no
synthesis.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from wtmrc._validation import check_positive
from wtmrc.design.mrc import (
    AugmentedTS,
    ReferenceModel,
    augment,
    first_order_reference,
    tracking_gains,
    tracking_solution,
)
from wtmrc.design.pdc import PDCLaw
from wtmrc.plant.memberships import rule_index

__all__ = ["COMBINED_STATE_NAMES", "MRCController", "mrc_controller", "paper_form"]

#: State order of the combined controller ``K_MT`` (and of :class:`MRCController`).
COMBINED_STATE_NAMES = (
    "omega_r", "omega_g", "delta_theta", "T_g",      # plant
    "omega_r_ref", "T_g_ref",                        # reference model
    "x_I_omega", "x_I_T",                            # integrals of the tracking errors
)


def paper_form(aug: AugmentedTS, K_c, formulation: str, K_rotor=None, K_torque=None):
    """``(K_bar, K_w, regulator)`` of the combined controller for feedback gains ``K_c`` on ``[x, x_I]``.

    The tracking-error formulation rebuilds the reference gains and the
    feedforward from the regulator equations of ``aug`` (so this also serves a
    reference model with other time constants, the FRT scenario); otherwise
    the reference gains are the two designs' own (``K_rotor``, ``K_torque``).
    """

    N = K_c.shape[0]
    if formulation == "tracking-error":
        regulator = tracking_solution(aug)
        K, K_w = tracking_gains(aug, regulator, K_c)
        return K, K_w, regulator
    if K_rotor is None or K_torque is None:
        raise ValueError(f"the {formulation} formulation needs both designs' gains")
    K = np.zeros((N, 2, 8))
    K[:, :, :4] = K_c[:, :, :4]
    K[:, :, 6:] = K_c[:, :, 4:]
    K[:, 0, 4] = K_rotor[:, 0, 1]       # k_xr,omega on omega_r_ref
    K[:, 1, 5] = K_torque[:, 1, 5]      # k_xr,T_g on T_g_ref
    return K, np.zeros((N, 2, 2)), None


@dataclass(frozen=True, eq=False)
class MRCController:
    """The combined MRC PDC controller for simulation.

    Control law, with ``x_bar`` in the order :data:`COMBINED_STATE_NAMES` (SI),
    ``z`` the (filtered) wind speed and ``h_j`` triangular memberships on
    ``rules``::

        u = [beta, T_g_d] = -sum_j h_j(z) K_j x_bar  +  sum_j h_j(z) K_w,j w

    The first term is the paper's law (eq. ``TS_PDC_MRC_full_K_law``); the
    second, present when ``two_dof`` is true, is the model-matching
    feedforward of the reference signal ``w`` (two degrees of freedom).

    Attributes
    ----------
    rules : (N,) ndarray
        Wind speeds of the rules, m/s.
    K : (N, 2, 8) ndarray
        ``K_MT,j`` in SI.
    reference : ReferenceModel
        ``diag(tau_omega_r, tau_T_g)`` first-order reference (A_r, E_r, C_r 2x2).
    K_w : (N, 2, 2) ndarray
        Feedforward gains of ``w`` (zeros for a one-degree-of-freedom law).
    formulation : str
        Synthesis formulation (``wtmrc.design.FORMULATIONS``).
    two_dof : bool
        Whether the feedforward ``K_w`` is applied.
    anti_windup : bool
        The simulation default for this controller (conditional integration
        while an actuator limit holds the input; on for the 2-DOF law, off for
        the paper's laws, which have none).
    name : str
        The controller's name in :data:`CONTROLLERS`.
    partial_load : bool
        The simulation default of the PI's partial-load torque fallback.
    derate : bool
        The simulation default of the partial-load torque-reference derating
        (:func:`wtmrc.control.derated_torque_reference`; on for ``mrc-2dof``).
    aero : Aerodynamics or None
        The turbine and table the design linearised (:class:`wtmrc.plant.Aerodynamics`):
        :class:`wtmrc.control.MRCPDCController` takes the rules' operating points and the
        partial-load laws from it, so that the law runs on the designed turbine.
    K_c : (N, 2, 6) ndarray or None
        Tracking-error formulation: the feedback on ``[e, x_I]``; with
        ``plant`` it rebuilds ``K`` and ``K_w`` for another reference model.
    plant : tuple of ndarray or None
        ``(A, B, C)`` stacks of the design's TS model (SI), for that rebuild.
    state_names : tuple of str
    verified : bool
        Both designs passed :func:`wtmrc.design.verify`, the analysis LMI of
        ``K_MT`` is feasible and every pair's eigenvalues lie in the region.
    gammas : dict
        The H-infinity bounds (per unit) the two designs were solved with.
    notes : str
        What was used and why (see the book's design chapter).
    """

    rules: np.ndarray
    K: np.ndarray
    reference: ReferenceModel
    state_names: tuple[str, ...] = COMBINED_STATE_NAMES
    verified: bool = False
    gammas: dict = field(default_factory=dict)
    notes: str = ""
    input_names: tuple[str, ...] = ("beta", "T_g_d")
    K_w: np.ndarray | None = None
    formulation: str = "block-diagonal"
    two_dof: bool = False
    anti_windup: bool = False
    name: str = ""
    K_c: np.ndarray | None = None
    plant: tuple | None = None
    partial_load: bool = False
    derate: bool = False
    aero: object = None

    def __post_init__(self):
        rules = np.array(self.rules, dtype=float)
        K = np.array(self.K, dtype=float)
        if K.shape != (rules.size, 2, 8):
            raise ValueError(f"K must have shape ({rules.size}, 2, 8), got {K.shape}")
        if not isinstance(self.reference, ReferenceModel) or self.reference.n_states != 2:
            raise ValueError("reference must be a ReferenceModel with 2 states")
        K_w = np.zeros((rules.size, 2, 2)) if self.K_w is None else np.array(self.K_w, dtype=float)
        if K_w.shape != (rules.size, 2, 2):
            raise ValueError(f"K_w must have shape ({rules.size}, 2, 2), got {K_w.shape}")
        for arr in (rules, K, K_w):
            arr.flags.writeable = False
        object.__setattr__(self, "rules", rules)
        object.__setattr__(self, "K", K)
        object.__setattr__(self, "K_w", K_w)

    def gain(self, weights) -> np.ndarray:
        """``sum_j h_j K_j`` (2, 8) for membership weights ``h`` (N,) (:meth:`wtmrc.design.PDCLaw.gain`)."""

        return PDCLaw(self.rules, self.K).gain(weights)

    def rule_row(self, wind_speed: float, input_name: str = "T_g_d") -> dict[str, float]:
        """The row ``input_name`` of ``K_MT`` at the rule ``wind_speed``, by state name (SI).

        Parameters
        ----------
        wind_speed : float
            One of :attr:`rules`, m/s.
        input_name : str, optional
            One of :attr:`input_names` (default the torque demand).

        Returns
        -------
        dict
            ``{state name: gain}`` in the order of :attr:`state_names` (``u = -K x``).
        """
        if input_name not in self.input_names:
            raise ValueError(f"input_name = {input_name!r} is not an input of the controller; "
                             f"allowed: {', '.join(self.input_names)}")
        row = self.K[rule_index(self.rules, wind_speed), self.input_names.index(input_name)]
        return {name: float(k) for name, k in zip(self.state_names, row)}

    @property
    def feedforward(self) -> np.ndarray:
        """The ``w`` gains the law applies: ``K_w`` for a 2-DOF law, zeros otherwise."""
        return self.K_w if self.two_dof else np.zeros_like(self.K_w)

    @property
    def time_constants(self) -> tuple[float, float]:
        """``(tau_omega_r, tau_T_g)`` of the reference model, s."""
        return tuple(float(-1.0 / d) for d in np.diag(self.reference.A_r))

    def with_reference_time_constants(self, tau_omega_r=None, tau_T_g=None) -> "MRCController":
        """A copy with another reference model and the *same feedback* gains.

        The paper's fault-ride-through scenario sets ``tau_T_g = 25 ms`` without
        re-synthesising. For the block-diagonal formulation the copy keeps
        ``K`` as it is (the paper's reading). For the tracking-error
        formulation the feedback on ``[e, x_I]`` stays, and the parts that
        come from the reference model, ``Pi`` and ``Gamma`` (so ``K_xr``) and
        the feedforward ``K_w``, are recomputed from the regulator equations for
        the new reference: model matching is defined by the reference model.
        The copy's ``verified`` stays that of the design: the reference poles
        are not part of the controllable part, so the closed-loop stability
        certificate does not depend on them (the H-infinity bound does).
        """
        t_w, t_t = self.time_constants
        t_w = t_w if tau_omega_r is None else check_positive("tau_omega_r", tau_omega_r)
        t_t = t_t if tau_T_g is None else check_positive("tau_T_g", tau_T_g)
        reference = first_order_reference(t_w, t_t)
        if self.formulation != "tracking-error" or self.K_c is None or self.plant is None:
            return replace(self, reference=reference)
        aug = augment(self.plant, reference, rules=self.rules, integrator_names=("x_I_omega", "x_I_T"))
        K, K_w, _ = paper_form(aug, np.asarray(self.K_c), "tracking-error")
        return replace(self, reference=reference, K=K, K_w=K_w)


def mrc_controller(designs, *, name: str, two_dof: bool = False, anti_windup: bool = False,
                   partial_load: bool = False, derate: bool = False) -> MRCController:
    """The :class:`~wtmrc.design.MRCController` of ``designs`` with the law's options.

    Parameters
    ----------
    designs : tuple
        ``(rotor, torque, combined)`` of :func:`formulation_designs`.
    name : str
        The controller's name (recorded in the controller and its notes).
    two_dof, anti_windup, partial_load, derate : bool
        The fields of the same names of :class:`~wtmrc.design.MRCController`.
    """
    rotor, torque, comb = designs
    formulation = comb.formulation
    verified = bool(rotor.verification.passed and torque.verification.passed and comb.verified)
    where = {"tracking-error": "one Lyapunov matrix on [e, x_I] for the D-region and the H-infinity LMI "
                               "of the tracking-error system",
             "block-diagonal": "D-region LMIs on plant + integrator, H-infinity LMI on the whole augmented "
                               "model, block-diagonal X"}[formulation]
    notes = (
        f"{name}: K_MT of eq. Full_MRC_K from the Table I designs (gamma: rotor speed {rotor.gamma:g}, "
        f"torque {torque.gamma:g}, per unit); {where}; reference model diag(tau_omega_r = "
        f"{rotor.spec.tau_omega_r:g} s, tau_T_g = {torque.spec.tau_T_g:g} s)"
        + ("; plus the model-matching feedforward of w" if two_dof else "")
        + ("; torque reference derated in partial load." if derate else ".")
    )
    ts = torque.ts
    return MRCController(
        rules=comb.rules, K=comb.K, reference=comb.aug.reference, state_names=comb.state_names,
        verified=verified, gammas={"omega_r": rotor.gamma, "torque": torque.gamma}, notes=notes,
        K_w=comb.K_w, formulation=formulation, two_dof=bool(two_dof), anti_windup=bool(anti_windup),
        partial_load=bool(partial_load), derate=bool(derate), aero=ts.model.aero,
        name=name,
        K_c=comb.K_c, plant=(np.array(ts.A), np.array(ts.B), np.array(ts.C)),
    )
