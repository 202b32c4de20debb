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
from wtmrc.plant.models import rule_operating_points

__all__ = ["COMBINED_STATE_NAMES", "MRCController", "RuleSchedule", "envelope_controller", "mrc_controller", "paper_form"]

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
class RuleSchedule:
    """Per-rule operating points, references and integrators of a law over rules of different kinds.

    A controller whose rules are not all full-load rules at rated references (the whole
    region's: partial-load rules below rated, full-load ones above) carries, per rule ``i``:

    Attributes
    ----------
    x0 : (N, 4) ndarray
        The plant's operating point (``omega_r, omega_g, delta_theta, T_g``, SI).
    u0 : (N, 2) ndarray
        The inputs there (``beta, T_g_d``).
    references : (N, 2) ndarray
        The references ``w_i = (omega_r, T_g)`` the rule is designed for (the operating point's
        rotor speed and torque below rated, rated above). The law blends them with the memberships
        into the reference it follows, capped by the operator's references.
    integrators : (N, 2) ndarray
        1 where the rule's gains use the integrator ``x_I_omega`` / ``x_I_T``, else 0. The law
        blends them too and integrates each tracking error only by that weight, so that an
        integrator no active rule feeds back stands still instead of drifting.

    Raises
    ------
    ValueError
        On shapes that do not fit, entries that are not finite or integrator weights other than 0 and 1.
    """

    x0: np.ndarray
    u0: np.ndarray
    references: np.ndarray
    integrators: np.ndarray

    def __post_init__(self):
        n = np.shape(self.x0)[0] if np.ndim(self.x0) == 2 else -1
        for name, cols in (("x0", 4), ("u0", 2), ("references", 2), ("integrators", 2)):
            arr = np.array(getattr(self, name), dtype=float)
            if arr.shape != (n, cols):
                raise ValueError(f"{name} must have shape (N, {cols}) with N the rows of x0, got {arr.shape}")
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"{name} must contain only finite numbers")
            arr.flags.writeable = False
            object.__setattr__(self, name, arr)
        if not np.all((self.integrators == 0.0) | (self.integrators == 1.0)):
            raise ValueError(f"integrators must be 0 or 1, got {self.integrators.tolist()}")

    @property
    def n_rules(self) -> int:
        return int(self.x0.shape[0])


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
    schedule : RuleSchedule or None
        Per-rule operating points, references and integrators (the whole region's controller);
        ``None``: every rule a full-load rule at rated references, operating points from ``aero``.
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
    schedule: RuleSchedule | None = None

    def __post_init__(self):
        rules = np.array(self.rules, dtype=float)
        K = np.array(self.K, dtype=float)
        if K.shape != (rules.size, 2, 8):
            raise ValueError(f"K must have shape ({rules.size}, 2, 8), got {K.shape}")
        if not isinstance(self.reference, ReferenceModel):
            raise TypeError(f"reference must be a ReferenceModel, got {type(self.reference).__name__}")
        if self.reference.n_states != 2:
            raise ValueError(f"reference must have 2 states, got {self.reference.n_states}")
        K_w = np.zeros((rules.size, 2, 2)) if self.K_w is None else np.array(self.K_w, dtype=float)
        if K_w.shape != (rules.size, 2, 2):
            raise ValueError(f"K_w must have shape ({rules.size}, 2, 2), got {K_w.shape}")
        if self.schedule is not None:
            if not isinstance(self.schedule, RuleSchedule):
                raise TypeError(f"schedule must be a RuleSchedule, got {type(self.schedule).__name__}")
            if self.schedule.n_rules != rules.size:
                raise ValueError(f"schedule must hold {rules.size} rules, got {self.schedule.n_rules}")
            if self.partial_load or self.derate:
                raise ValueError("a controller with a rule schedule runs below rated by its own rules: "
                                 "partial_load and derate must be False")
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
        if self.schedule is not None:
            raise ValueError(f"{self.name or 'this controller'}: a controller with a rule schedule keeps the reference "
                             "model its rules were designed for")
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


def _partial_load_rows(partial):
    """``(K, K_w)`` of the partial-load family in the combined controller's layout (2 inputs, 8 states).

    The family's gains on ``[omega_r, omega_g, delta_theta, T_g, omega_r_ref, x_I_omega]`` become the
    torque row; the pitch row, the torque reference and its integrator get zeros (the pitch stays
    at its operating point, fine pitch).
    """
    aug = partial.aug
    n = aug.n_plant
    K_c = np.concatenate([partial.K[:, :, :n], partial.K[:, :, n + aug.n_reference:]], axis=2)
    K_bar, K_w1 = tracking_gains(aug, tracking_solution(aug), K_c)
    if not np.allclose(K_bar, partial.K, rtol=1e-9, atol=1e-9 * np.abs(partial.K).max()):
        raise ValueError("the partial-load design's gains are not of the tracking-error form")
    N = partial.K.shape[0]
    cols = [COMBINED_STATE_NAMES.index(s) for s in ("omega_r", "omega_g", "delta_theta", "T_g", "omega_r_ref",
                                                     "x_I_omega")]
    K = np.zeros((N, 2, len(COMBINED_STATE_NAMES)))
    K[:, 1, cols] = partial.K[:, 0, :]
    K_w = np.zeros((N, 2, 2))
    K_w[:, 1, 0] = K_w1[:, 0, 0]
    return K, K_w


def envelope_controller(designs, *, name: str = "mrc-envelope") -> MRCController:
    """One controller over the whole region: the two families as one PDC law with a rule schedule.

    The rules are the partial-load family's (cut-in to rated wind) followed by the full-load
    family's (12 to 25 m/s); between the last of one and the first of the other the memberships
    blend the two. Each rule carries its operating point and references
    (:class:`~wtmrc.design.RuleSchedule`): below rated the strategy's steady state, its rotor speed
    as the speed reference and its torque as the torque reference; above rated the paper's rated
    references. The law follows the rules' references blended at the premise, capped by the
    operator's (rated unless a scenario lowers them; the torque by the operator's power at the rules'
    speed, :func:`wtmrc.control.laws.mrc_references`), with the model-matching feedforward and
    anti-windup of ``mrc-2dof`` and no static derating: below rated the torque moves the rotor speed,
    the pitch rests at fine and the torque integrator stands still. Where the operator asks for less
    power than the rules allow, the gains are taken at a premise moved to the first full-load rule
    (pitch on the speed, torque on the power; :func:`wtmrc.design.envelope.derated_check` says where
    that is certified).

    ``designs`` is a :class:`wtmrc.design.envelope.EnvelopeDesigns` (the partial-load design, the
    full-load rotor-speed and torque designs and their ``K_MT``). ``verified`` says that each family
    passed its own checks; no certificate covers the blend between them
    (:mod:`wtmrc.design.envelope`). Like the rest of this module it solves no LMI.
    """
    partial, full = designs.partial_load, designs.full_load
    K_p, K_w_p = _partial_load_rows(partial)
    aero = designs.torque.ts.model.aero
    params = aero.params
    ops_p = partial.ts.operating_points
    x0_p = np.asarray(partial.ts.x0, dtype=float)
    u0_p = np.array([[op.pitch, op.generator_torque] for op in ops_p])
    w_p = np.array([[op.rotor_speed, op.generator_torque] for op in ops_p])
    ops_f = rule_operating_points(aero, full.rules.tolist())
    x0_f = np.array([np.asarray(x, dtype=float) for x, _ in ops_f])
    u0_f = np.array([np.asarray(u, dtype=float) for _, u in ops_f])
    w_f = np.tile([params.omega_r_rated, params.T_g_rated], (full.rules.size, 1))
    rules = np.concatenate([partial.ts.rules, full.rules])
    schedule = RuleSchedule(
        x0=np.concatenate([x0_p, x0_f]), u0=np.concatenate([u0_p, u0_f]), references=np.concatenate([w_p, w_f]),
        integrators=np.concatenate([np.tile([1.0, 0.0], (rules.size - full.rules.size, 1)),
                                    np.ones((full.rules.size, 2))]))
    verified = bool(partial.verification.passed and designs.rotor.verification.passed
                    and designs.torque.verification.passed and full.verified)
    notes = (f"{name}: the partial-load family (torque input, {partial.ts.rules.size} rules from "
             f"{partial.ts.rules[0]:.2f} to {partial.ts.rules[-1]:.2f} m/s, gamma {partial.gamma:g}) and the "
             f"full-load K_MT ({full.rules.size} rules, gamma rotor speed {designs.rotor.gamma:g}, torque "
             f"{designs.torque.gamma:g}) in one PDC law with a rule schedule; each family verified alone, "
             "the blend between them not certified.")
    return MRCController(
        rules=rules, K=np.concatenate([K_p, full.K]), reference=full.aug.reference,
        K_w=np.concatenate([K_w_p, full.K_w]), formulation="tracking-error", two_dof=True, anti_windup=True,
        name=name, verified=verified, notes=notes, aero=aero, schedule=schedule,
        gammas={"partial_load": partial.gamma, "omega_r": designs.rotor.gamma, "torque": designs.torque.gamma})
