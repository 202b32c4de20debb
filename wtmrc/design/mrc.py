"""Model reference control (MRC) in Takagi-Sugeno form.

The paper's control structure (its Fig. 1) compares the output ``y`` of the
plant with the output ``y_r`` of a linear *reference model*

.. math::

    \\dot x_r = A_r x_r + E_r w, \\qquad y_r = C_r x_r + F_r w,

and integrates the tracking error ``epsilon = y_r - y`` into ``x_I``. With the
TS submodels ``(A_i, B_i, C_i, E_i, F_i)`` of the plant this gives the
augmented TS model of the paper's eq. (MRC_TS_full), state
``x_bar = [x, x_r, x_I]``:

.. math::

    \\bar A_i = \\begin{bmatrix} A_i & 0 & 0 \\\\ 0 & A_r & 0 \\\\ -C_i & C_r & 0 \\end{bmatrix},\\quad
    \\bar B_i = \\begin{bmatrix} B_i \\\\ 0 \\\\ 0 \\end{bmatrix},\\quad
    \\bar E_i = \\begin{bmatrix} E_i \\\\ E_r \\\\ F_r - F_i \\end{bmatrix},\\quad
    \\bar C_i = [-C_i,\\ C_r,\\ 0],\\quad \\bar F_i = F_r - F_i,

and the PDC law ``u = -sum_j h_j K_bar_j x_bar`` with
``K_bar_j = [K_x,j, K_xr,j, -K_I,j]``.

The paper states that ``E_i``, ``F_i`` and ``F_r`` are zero for its designs
(the reference signal ``w`` does not enter the plant); :func:`augment` uses
zeros unless other matrices are passed, and supports non-zero ones.

The reference states are driven only by ``w``: they are not controllable from
``u``, and the eigenvalues of every closed-loop matrix
``A_bar_i - B_bar_i K_bar_j`` are those of ``A_r`` together with those of the
*controllable part* (plant plus integrator, see
:meth:`AugmentedTS.controllable_part`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from wtmrc._validation import as_matrix, as_stack, as_vector, check_positive

__all__ = [
    "AugmentedTS",
    "ReferenceModel",
    "RegulatorSolution",
    "error_system",
    "regulator_equations",
    "tracking_gains",
    "tracking_solution",
    "augment",
    "first_order_reference",
    "split_gain",
    "stack_gain",
]


def _frozen(arr: np.ndarray) -> np.ndarray:
    arr = np.array(arr, dtype=float, copy=True)
    arr.flags.writeable = False
    return arr


def _names(name: str, given, count: int, default_prefix: str) -> tuple[str, ...]:
    if given is None:
        return tuple(f"{default_prefix}{k + 1}" for k in range(count))
    names = tuple(str(s) for s in given)
    if len(names) != count:
        raise ValueError(f"{name} must have {count} entries, got {len(names)}: {names!r}")
    if len(set(names)) != len(names):
        raise ValueError(f"{name} must be distinct, got {names!r}")
    return names


@dataclass(frozen=True, eq=False)
class ReferenceModel:
    """Linear reference model ``x_r' = A_r x_r + E_r w``, ``y_r = C_r x_r + F_r w``.

    Parameters
    ----------
    A_r : (l, l) array_like
        State matrix; it must be Hurwitz (the reference must be stable).
    E_r : (l, p) array_like
        Input matrix of the reference signal ``w``.
    C_r : (q, l) array_like
        Output matrix; ``q`` is the number of tracked plant outputs.
    F_r : (q, p) array_like, optional
        Feed-through; zero (the paper's choice) when omitted.
    state_names : sequence of str, optional
        Names of the reference states (default ``x_r1, x_r2, ...``).

    Notes
    -----
    The arrays are stored as read-only copies; equality is identity.
    """

    A_r: np.ndarray
    E_r: np.ndarray
    C_r: np.ndarray
    F_r: np.ndarray | None = None
    state_names: tuple[str, ...] | None = None

    def __post_init__(self):
        A_r = as_matrix("A_r", self.A_r)
        if A_r.shape[0] != A_r.shape[1]:
            raise ValueError(f"A_r must be square, got shape {A_r.shape}")
        l = A_r.shape[0]
        E_r = as_matrix("E_r", self.E_r, shape=(l, None))
        C_r = as_matrix("C_r", self.C_r, shape=(None, l))
        p, q = E_r.shape[1], C_r.shape[0]
        F_r = np.zeros((q, p)) if self.F_r is None else as_matrix("F_r", self.F_r, shape=(q, p))
        poles = np.linalg.eigvals(A_r)
        if np.any(poles.real >= 0):
            raise ValueError(
                f"A_r must be Hurwitz (the reference model must be stable), got eigenvalues {poles}"
            )
        names = _names("state_names", self.state_names, l, "x_r")
        object.__setattr__(self, "A_r", _frozen(A_r))
        object.__setattr__(self, "E_r", _frozen(E_r))
        object.__setattr__(self, "C_r", _frozen(C_r))
        object.__setattr__(self, "F_r", _frozen(F_r))
        object.__setattr__(self, "state_names", names)

    @property
    def n_states(self) -> int:
        """Number of reference states ``l``."""
        return self.A_r.shape[0]

    @property
    def n_inputs(self) -> int:
        """Number of reference signals ``p`` (columns of ``E_r``)."""
        return self.E_r.shape[1]

    @property
    def n_outputs(self) -> int:
        """Number of reference outputs ``q`` (rows of ``C_r``)."""
        return self.C_r.shape[0]

    @property
    def poles(self) -> np.ndarray:
        """Eigenvalues of ``A_r`` (sorted by real part, then imaginary part)."""
        ev = np.linalg.eigvals(self.A_r)
        return ev[np.lexsort((ev.imag, ev.real))]

    @property
    def time_constants(self) -> np.ndarray:
        """``-1/Re(pole)`` for each reference pole, in s."""
        return -1.0 / self.poles.real

    def dc_gain(self) -> np.ndarray:
        """Static gain ``F_r - C_r A_r^-1 E_r`` from ``w`` to ``y_r``."""
        return self.F_r - self.C_r @ np.linalg.solve(self.A_r, self.E_r)

    def __repr__(self) -> str:
        return (
            f"ReferenceModel(l={self.n_states}, p={self.n_inputs}, q={self.n_outputs}, "
            f"poles={np.round(self.poles, 6).tolist()}, state_names={self.state_names})"
        )


def first_order_reference(tau_omega_r, tau_T_g=None) -> ReferenceModel:
    """The paper's first-order reference model(s).

    ``first_order_reference(tau_omega_r)`` is the rotor-speed reference
    ``A_r = -1/tau``, ``E_r = 1/tau``, ``C_r = 1`` (unit static gain);
    ``first_order_reference(tau_omega_r, tau_T_g)`` is the torque design's
    ``A_r = diag(-1/tau_omega_r, -1/tau_T_g)``, ``E_r = -A_r``, ``C_r = I``.

    Parameters
    ----------
    tau_omega_r : float
        Time constant of the rotor-speed reference, s (> 0).
    tau_T_g : float, optional
        Time constant of the generator-torque reference, s (> 0).

    Returns
    -------
    ReferenceModel
        With state names ``("omega_r_ref",)`` or ``("omega_r_ref", "T_g_ref")``.
    """
    taus = [check_positive("tau_omega_r", tau_omega_r)]
    names = ["omega_r_ref"]
    if tau_T_g is not None:
        taus.append(check_positive("tau_T_g", tau_T_g))
        names.append("T_g_ref")
    inv = 1.0 / np.asarray(taus)
    return ReferenceModel(
        A_r=np.diag(-inv), E_r=np.diag(inv), C_r=np.eye(len(taus)), state_names=tuple(names)
    )


def _plant_arrays(plant) -> dict[str, Any]:
    """Read A, B, C (and optional E, F, names, rules) from a TS-like object."""
    if isinstance(plant, dict):
        get = plant.get
    elif isinstance(plant, (tuple, list)):
        if len(plant) != 3:
            raise ValueError(f"plant given as a sequence must be (A, B, C), got {len(plant)} items")
        data = dict(zip(("A", "B", "C"), plant))
        get = data.get
    else:
        def get(key, default=None):
            return getattr(plant, key, default)
    out = {key: get(key) for key in ("A", "B", "C", "E", "F", "rules",
                                        "state_names", "input_names", "output_names")}
    for key in ("A", "B", "C"):
        if out[key] is None:
            raise ValueError(f"plant has no {key!r} submodel matrices")
    return out


@dataclass(frozen=True, eq=False)
class AugmentedTS:
    """Augmented TS model of eq. (MRC_TS_full), state ``[x, x_r, x_I]``.

    Use :func:`augment` to build one. All stacks are indexed by rule first.

    Attributes
    ----------
    A_bar, B_bar, E_bar, C_bar, F_bar : ndarray
        ``(N, nb, nb)``, ``(N, nb, m)``, ``(N, nb, p)``, ``(N, q, nb)``,
        ``(N, q, p)`` with ``nb = n + l + q``.
    A, B, C : ndarray
        The plant submodels ``(N, n, n)``, ``(N, n, m)``, ``(N, q, n)``.
    reference : ReferenceModel
    rules : ndarray
        Rule labels (premise values, e.g. wind speeds in m/s), ``(N,)``.
    state_names, input_names, output_names : tuple of str
        ``state_names`` lists the augmented state in order: plant states,
        reference states, integrator states.
    """

    A_bar: np.ndarray
    B_bar: np.ndarray
    E_bar: np.ndarray
    C_bar: np.ndarray
    F_bar: np.ndarray
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    reference: ReferenceModel
    rules: np.ndarray
    state_names: tuple[str, ...]
    input_names: tuple[str, ...]
    output_names: tuple[str, ...]

    # ----------------------------------------------------------- dimensions
    @property
    def n_rules(self) -> int:
        return self.A_bar.shape[0]

    @property
    def n_plant(self) -> int:
        """Plant states ``n``."""
        return self.A.shape[1]

    @property
    def n_reference(self) -> int:
        """Reference states ``l``."""
        return self.reference.n_states

    @property
    def n_outputs(self) -> int:
        """Tracked outputs ``q`` (= integrator states)."""
        return self.C.shape[1]

    @property
    def n_states(self) -> int:
        """Augmented states ``n + l + q``."""
        return self.A_bar.shape[1]

    @property
    def n_inputs(self) -> int:
        return self.B.shape[2]

    @property
    def n_disturbances(self) -> int:
        """Reference signals ``p`` (the H-infinity input ``w``)."""
        return self.E_bar.shape[2]

    # ----------------------------------------------------------- index sets
    @property
    def plant_index(self) -> np.ndarray:
        return np.arange(self.n_plant)

    @property
    def reference_index(self) -> np.ndarray:
        return np.arange(self.n_plant, self.n_plant + self.n_reference)

    @property
    def integrator_index(self) -> np.ndarray:
        return np.arange(self.n_plant + self.n_reference, self.n_states)

    @property
    def controllable_index(self) -> np.ndarray:
        """Indices of plant and integrator states (the part ``u`` can move)."""
        return np.concatenate([self.plant_index, self.integrator_index])

    # ----------------------------------------------------------- sub-systems
    def controllable_part(self) -> tuple[np.ndarray, np.ndarray]:
        """``(A_c, B_c)``: plant plus integrator, state ``[x, x_I]``.

        ``A_c,i = [[A_i, 0], [-C_i, 0]]``, ``B_c,i = [[B_i], [0]]``. The
        closed-loop matrix ``A_bar_i - B_bar_i K_bar_j`` is block triangular
        in the order ``[x, x_I | x_r]`` with diagonal blocks
        ``A_c,i - B_c,i K_c,j`` and ``A_r``, where ``K_c,j`` are the columns
        of ``K_bar_j`` on ``[x, x_I]``.
        """
        idx = self.controllable_index
        return self.A_bar[:, idx][:, :, idx], self.B_bar[:, idx, :]

    def control(self, K, weights, x_bar) -> np.ndarray:
        """The PDC law ``u = -sum_j h_j K_bar_j x_bar`` (eq. TS_PDC_MRC_full_K_law).

        Parameters
        ----------
        K : (N, m, nb) array_like
            Gains ``K_bar_j = [K_x,j, K_xr,j, -K_I,j]``.
        weights : (N,) array_like
            Membership weights ``h_j(z)``.
        x_bar : (nb,) array_like
            Augmented state ``[x, x_r, x_I]`` in the order of :attr:`state_names`.
        """
        K = np.asarray(K, dtype=float)
        if K.shape != (self.n_rules, self.n_inputs, self.n_states):
            raise ValueError(
                f"K must have shape {(self.n_rules, self.n_inputs, self.n_states)}, got {K.shape}")

        x_bar = as_vector("x_bar", x_bar, length=self.n_states)
        h = as_vector("weights", weights, length=self.n_rules)
        return -np.tensordot(h, K, axes=1) @ x_bar

    def closed_loop(self, K, i: int, j: int | None = None) -> np.ndarray:
        """``A_bar_i - B_bar_i K_j`` for a gain stack ``K`` (N, m, nb) or one gain (m, nb)."""
        K = np.asarray(K, dtype=float)
        Kj = K if K.ndim == 2 else K[i if j is None else j]
        return self.A_bar[i] - self.B_bar[i] @ Kj

    def closed_loop_eigenvalues(self, K, i: int, j: int) -> tuple[np.ndarray, np.ndarray]:
        """Eigenvalues of pair ``(i, j)``: ``(controllable part, reference part)``."""
        Acl = self.closed_loop(K, i, j)
        idx = self.controllable_index
        ref = self.reference_index
        return np.linalg.eigvals(Acl[np.ix_(idx, idx)]), np.linalg.eigvals(Acl[np.ix_(ref, ref)])

    def __repr__(self) -> str:
        return (
            f"AugmentedTS(N={self.n_rules}, n={self.n_plant}, l={self.n_reference}, "
            f"q={self.n_outputs}, m={self.n_inputs}, p={self.n_disturbances}, "
            f"state_names={self.state_names})"
        )


def augment(
    plant,
    reference: ReferenceModel,
    *,
    E=None,
    F=None,
    rules=None,
    integrator_names: Sequence[str] | None = None,
) -> AugmentedTS:
    """Build the augmented TS model of eq. (MRC_TS_full).

    Parameters
    ----------
    plant : TSModel, object, dict or tuple
        Anything with stacked submodel matrices ``A`` (N, n, n), ``B``
        (N, n, m), ``C`` (N, q, n): a :class:`wtmrc.plant.TSModel`, any object or
        dict with those keys, or a tuple ``(A, B, C)``. Single matrices are
        treated as one submodel. Optional attributes ``E``, ``F``, ``rules``,
        ``state_names``, ``input_names``, ``output_names`` are used when
        present. (``B_d``, the wind-disturbance matrix of a TS model, is not
        the reference input and is ignored.)
    reference : ReferenceModel
        Must have ``q`` outputs, one per plant output.
    E, F : array_like, optional
        ``E_i`` (N, n, p) and ``F_i`` (N, q, p), the direct effect of ``w`` on
        the plant and its output; zero by default (the paper's case).
    rules : array_like, optional
        Rule labels; defaults to ``plant.rules`` or ``0, 1, ...``.
    integrator_names : sequence of str, optional
        Names of the integrator states; default ``x_I_<output name>``.

    Returns
    -------
    AugmentedTS
    """
    if not isinstance(reference, ReferenceModel):
        raise TypeError(f"reference must be a ReferenceModel, got {type(reference).__name__}")
    data = _plant_arrays(plant)
    A = as_stack("A", data["A"], n_rules=None, shape=(None, None))
    N, n = A.shape[0], A.shape[1]
    if A.shape[2] != n:
        raise ValueError(f"A must hold square matrices, got shape {A.shape}")
    B = as_stack("B", data["B"], n_rules=N, shape=(n, None))
    C = as_stack("C", data["C"], n_rules=N, shape=(None, n))
    m, q = B.shape[2], C.shape[1]
    l, p = reference.n_states, reference.n_inputs
    if reference.n_outputs != q:
        raise ValueError(
            f"reference has {reference.n_outputs} outputs but the plant has q = {q} outputs "
            "(C_r must have one row per plant output)"
        )
    E = data["E"] if E is None else E
    F = data["F"] if F is None else F
    E = np.zeros((N, n, p)) if E is None else as_stack("E", E, n_rules=N, shape=(n, p))
    F = np.zeros((N, q, p)) if F is None else as_stack("F", F, n_rules=N, shape=(q, p))

    rules = data["rules"] if rules is None else rules
    rules = np.arange(N, dtype=float) if rules is None else as_vector("rules", rules, length=N)
    state_names = _names("plant state_names", data["state_names"], n, "x")
    input_names = _names("input_names", data["input_names"], m, "u")
    output_names = _names("output_names", data["output_names"], q, "y")
    if integrator_names is None:
        integrator_names = tuple(f"x_I_{name}" for name in output_names)
    integrator_names = _names("integrator_names", integrator_names, q, "x_I")

    nb = n + l + q
    A_bar = np.zeros((N, nb, nb))
    A_bar[:, :n, :n] = A
    A_bar[:, n:n + l, n:n + l] = reference.A_r
    A_bar[:, n + l:, :n] = -C
    A_bar[:, n + l:, n:n + l] = reference.C_r
    B_bar = np.zeros((N, nb, m))
    B_bar[:, :n, :] = B
    E_bar = np.zeros((N, nb, p))
    E_bar[:, :n, :] = E
    E_bar[:, n:n + l, :] = reference.E_r
    E_bar[:, n + l:, :] = reference.F_r - F
    C_bar = np.zeros((N, q, nb))
    C_bar[:, :, :n] = -C
    C_bar[:, :, n:n + l] = reference.C_r
    F_bar = reference.F_r[None] - F

    names = state_names + reference.state_names + integrator_names
    if len(set(names)) != len(names):
        raise ValueError(f"augmented state names must be distinct, got {names!r}")
    return AugmentedTS(
        A_bar=_frozen(A_bar), B_bar=_frozen(B_bar), E_bar=_frozen(E_bar),
        C_bar=_frozen(C_bar), F_bar=_frozen(F_bar),
        A=_frozen(A), B=_frozen(B), C=_frozen(C),
        reference=reference, rules=_frozen(rules),
        state_names=names, input_names=input_names, output_names=output_names,
    )


def stack_gain(K_x, K_xr, K_I) -> np.ndarray:
    """``K_bar = [K_x, K_xr, -K_I]`` (the paper's sign of the integral gain).

    Works on single gains (m, .) and on stacks (N, m, .).
    """
    K_x, K_xr, K_I = (np.asarray(a, dtype=float) for a in (K_x, K_xr, K_I))
    return np.concatenate([K_x, K_xr, -K_I], axis=-1)


def split_gain(aug: AugmentedTS, K_bar) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Inverse of :func:`stack_gain`: ``(K_x, K_xr, K_I)`` with ``K_bar = [K_x, K_xr, -K_I]``."""
    K_bar = np.asarray(K_bar, dtype=float)
    if K_bar.shape[-1] != aug.n_states:
        raise ValueError(f"K_bar must have {aug.n_states} columns, got shape {K_bar.shape}")
    return (
        K_bar[..., aug.plant_index],
        K_bar[..., aug.reference_index],
        -K_bar[..., aug.integrator_index],
    )


# =============================================================================
# Regulator (Francis) equations and the tracking-error system
# =============================================================================
@dataclass(frozen=True, eq=False)
class RegulatorSolution:
    """Solution of the regulator equations of an augmented TS model.

    The exosystem is the reference model driven by a piecewise-constant
    reference signal: its state is ``[x_r, w]`` with ``dx_r/dt = A_r x_r + E_r w``,
    ``dw/dt = 0``, and the tracked output is ``y_r = C_r x_r + F_r w``. For
    every rule ``i`` the regulator equations of Francis (1977)

    .. math::

        A_i \\Pi + B_i \\Gamma_i = \\Pi S, \\qquad C_i \\Pi = [C_r,\\ F_r] - [0,\\ F_i],
        \\qquad S = \\begin{bmatrix} A_r & E_r \\\\ 0 & 0 \\end{bmatrix}

    give the manifold ``x = Pi_x x_r + Pi_w w`` on which the plant output equals
    the reference model's output exactly, and the input ``u = Gamma_x,i x_r +
    Gamma_w,i w`` that keeps the plant on it.

    The map ``Pi`` is **common** to all rules (the synthesis coordinates
    ``e = x - Pi_x x_r - Pi_w w`` must not depend on the premise, or the error
    dynamics would gain a term ``dPi/dz z' x_r`` that no LMI sees). It is the
    exact solution when every rule has the same one (the case of the turbine
    models here: the premise enters only the rotor-speed row, where the pitch
    acts), else the mean of the per-rule solutions with ``Gamma_i`` fitted by
    least squares; ``residual[i] = A_i Pi + B_i Gamma_i - Pi S`` is then the
    part that acts on the error dynamics as a disturbance, and
    ``max_residual`` reports its size.

    Attributes
    ----------
    Pi_x : (n, l) ndarray
    Pi_w : (n, p) ndarray
    Gamma_x : (N, m, l) ndarray
    Gamma_w : (N, m, p) ndarray
    residual : (N, n, l + p) ndarray
    common : bool
        Whether the per-rule solutions agreed (to ``rtol``): ``Pi`` is then exact.
    spread : float
        Largest relative difference between a rule's own ``Pi`` and the common one.
    """

    Pi_x: np.ndarray
    Pi_w: np.ndarray
    Gamma_x: np.ndarray
    Gamma_w: np.ndarray
    residual: np.ndarray
    common: bool
    spread: float

    @property
    def max_residual(self) -> float:
        """Largest entry of ``|A_i Pi + B_i Gamma_i - Pi S|`` over the rules."""
        return float(np.max(np.abs(self.residual))) if self.residual.size else 0.0


def regulator_equations(A, B, C, reference: ReferenceModel, *, E=None, F=None, rule=None):
    """Solve the regulator equations of one linear plant for a reference model.

    Parameters
    ----------
    A, B, C : array_like
        Plant ``(n, n)``, ``(n, m)``, ``(q, n)``, with ``m = q`` (as many inputs
        as tracked outputs, the square case with a unique solution).
    reference : ReferenceModel
    E, F : array_like, optional
        Direct effect of ``w`` on the plant state and output (zero by default).
    rule : optional
        Label used in error messages (e.g. the rule's wind speed).

    Returns
    -------
    (Pi, Gamma) : ndarray
        ``Pi`` ``(n, l + p)`` and ``Gamma`` ``(m, l + p)`` with
        ``A Pi + B Gamma + [0, E] = Pi S`` and ``C Pi + [0, F] = [C_r, F_r]``.

    Raises
    ------
    ValueError
        If ``m != q``, or if an eigenvalue of the exosystem (an eigenvalue of
        ``A_r``, or 0 for the constant ``w``) is a transmission zero of
        ``(A, B, C)``: then no input keeps the output on the reference. The
        message names the rule and the eigenvalue.
    """
    A = as_matrix("A", A)
    n = A.shape[0]
    B = as_matrix("B", B, shape=(n, None))
    C = as_matrix("C", C, shape=(None, n))
    m, q = B.shape[1], C.shape[0]
    if m != q:
        raise ValueError(f"the regulator equations need as many inputs as tracked outputs, got m = {m}, q = {q}")
    if reference.n_outputs != q:
        raise ValueError(f"reference has {reference.n_outputs} outputs, the plant {q}")
    l, p = reference.n_states, reference.n_inputs
    E = np.zeros((n, p)) if E is None else as_matrix("E", E, shape=(n, p))
    F = np.zeros((q, p)) if F is None else as_matrix("F", F, shape=(q, p))
    S = np.zeros((l + p, l + p))
    S[:l, :l] = reference.A_r
    S[:l, l:] = reference.E_r
    label = "" if rule is None else f"rule {rule}: "
    rosen = np.block([[A, B], [C, np.zeros((q, m))]])
    scale = max(np.linalg.norm(rosen, 2), 1e-300)
    for lam in np.unique(np.round(np.concatenate([reference.poles, [0.0]]), 12)):
        R = rosen - lam * np.block([[np.eye(n), np.zeros((n, m))], [np.zeros((q, n + m))]])
        smin = np.linalg.svd(R, compute_uv=False)[-1]
        if smin <= 1e-10 * scale:
            raise ValueError(
                f"{label}the regulator equations have no solution: the exosystem eigenvalue {lam:.6g} "
                f"is a transmission zero of the plant (smallest singular value of the Rosenbrock "
                f"matrix {smin:.3g}); choose another reference model"
            )
    k = l + p
    # vec (column-major) of A Pi + B Gamma - Pi S = -[0, E] and C Pi = [C_r, F_r] - [0, F]
    In, Ik = np.eye(n), np.eye(k)
    top = np.hstack([np.kron(Ik, A) - np.kron(S.T, In), np.kron(Ik, B)])
    bottom = np.hstack([np.kron(Ik, C), np.zeros((q * k, m * k))])
    rhs_top = -np.hstack([np.zeros((n, l)), E]).reshape(-1, order="F")
    Y = np.hstack([reference.C_r, reference.F_r - F])
    sol = np.linalg.solve(np.vstack([top, bottom]), np.concatenate([rhs_top, Y.reshape(-1, order="F")]))
    Pi = sol[: n * k].reshape((n, k), order="F")
    Gamma = sol[n * k:].reshape((m, k), order="F")
    return Pi, Gamma


def tracking_solution(aug: "AugmentedTS", *, rtol: float = 1e-9) -> RegulatorSolution:
    """Regulator equations for every rule of ``aug`` and the common map ``Pi``.

    See :class:`RegulatorSolution` for what "common" means and how a
    premise-dependent solution is handled.
    """
    if not isinstance(aug, AugmentedTS):
        raise TypeError(f"aug must be an AugmentedTS, got {type(aug).__name__}")
    ref = aug.reference
    l, p = ref.n_states, ref.n_inputs
    E = aug.E_bar[:, :aug.n_plant, :]
    F = ref.F_r[None] - aug.F_bar
    sols = [regulator_equations(aug.A[i], aug.B[i], aug.C[i], ref, E=E[i], F=F[i], rule=f"{aug.rules[i]:g}")
            for i in range(aug.n_rules)]
    Pis = np.stack([s[0] for s in sols])
    Pi = Pis.mean(axis=0)
    norm = max(np.max(np.abs(Pi)), 1e-300)
    spread = float(np.max(np.abs(Pis - Pi[None]))) / norm
    common = spread <= rtol
    S = np.zeros((l + p, l + p))
    S[:l, :l] = ref.A_r
    S[:l, l:] = ref.E_r
    if common:
        Gammas = np.stack([s[1] for s in sols])
    else:
        # Gamma_i by least squares for the common Pi: B_i Gamma_i ~ Pi S - A_i Pi - [0, E_i]
        Gammas = np.stack([
            np.linalg.lstsq(aug.B[i], Pi @ S - aug.A[i] @ Pi - np.hstack([np.zeros((aug.n_plant, l)), E[i]]),
                            rcond=None)[0]
            for i in range(aug.n_rules)])
    E_full = np.concatenate([np.zeros((aug.n_rules, aug.n_plant, l)), E], axis=2)
    residual = aug.A @ Pi[None] + aug.B @ Gammas + E_full - Pi[None] @ S[None]
    return RegulatorSolution(
        Pi_x=_frozen(Pi[:, :l]), Pi_w=_frozen(Pi[:, l:]),
        Gamma_x=_frozen(Gammas[:, :, :l]), Gamma_w=_frozen(Gammas[:, :, l:]),
        residual=_frozen(residual), common=bool(common), spread=spread,
    )


def error_system(aug: "AugmentedTS", solution: RegulatorSolution) -> dict[str, np.ndarray]:
    """The tracking-error system of the one-degree-of-freedom law.

    With ``e = x - Pi_x x_r`` and ``u = Gamma_x,j x_r + nu`` the augmented
    closed loop is block triangular; its controllable part, state
    ``xi = [e, x_I]``, is

    .. math::

        \\dot\\xi = A_{c,i} \\xi + B_{c,i} \\nu + E_{\\xi,i} w, \\qquad
        \\epsilon = C_{\\xi,i} \\xi + F_{\\xi,i} w,

    with ``A_c,i = [[A_i, 0], [-C_i, 0]]``, ``B_c,i = [[B_i], [0]]`` (the same
    as :meth:`AugmentedTS.controllable_part`), ``E_xi,i = [[E_i - Pi_x E_r],
    [F_r - F_i]]``, ``C_xi,i = [-C_i, 0]`` and ``F_xi,i = F_r - F_i``
    (``C_i Pi_x = C_r`` removes ``x_r`` from the error). The reference
    signal ``w`` drives the tracking error through ``-Pi_x E_r``: the
    H-infinity bound from ``w`` to ``epsilon`` of this system measures how well
    the feedback tracks, without the floor of 1 that a block-diagonal Lyapunov
    matrix puts on it.

    Returns
    -------
    dict
        ``A``, ``B``, ``E``, ``C``, ``F`` stacks, indexed by rule.
    """
    A_c, B_c = aug.controllable_part()
    n, q, N = aug.n_plant, aug.n_outputs, aug.n_rules
    E_plant = aug.E_bar[:, :n, :] - solution.Pi_x[None] @ aug.reference.E_r[None]
    E = np.concatenate([E_plant, aug.E_bar[:, n + aug.n_reference:, :]], axis=1)
    C = np.concatenate([-aug.C, np.zeros((N, q, q))], axis=2)
    return {"A": A_c, "B": B_c, "E": E, "C": C, "F": np.array(aug.F_bar)}


def tracking_gains(aug: "AugmentedTS", solution: RegulatorSolution, K_c) -> tuple[np.ndarray, np.ndarray]:
    """Paper-form gains from feedback gains on ``xi = [e, x_I]``.

    ``u = Gamma_x,j x_r - K_c,j xi`` with ``e = x - Pi_x x_r`` is the paper's
    law ``u = -K_bar_j x_bar`` with ``K_bar_j = [K_e,j, -(Gamma_x,j + K_e,j Pi_x),
    K_xI,j]`` (``K_c,j = [K_e,j, K_xI,j]``). The second degree of freedom, the
    model-matching feedforward of the reference signal, adds
    ``K_w,j w`` with ``K_w,j = Gamma_w,j + K_e,j Pi_w`` (so that the
    feedback acts on ``e = x - Pi_x x_r - Pi_w w``).

    Returns
    -------
    (K_bar, K_w) : ndarray
        ``(N, m, n + l + q)`` and ``(N, m, p)``.
    """
    K_c = np.asarray(K_c, dtype=float)
    n, l = aug.n_plant, aug.n_reference
    N, m = aug.n_rules, aug.n_inputs
    if K_c.shape != (N, m, n + aug.n_outputs):
        raise ValueError(f"K_c must have shape {(N, m, n + aug.n_outputs)}, got {K_c.shape}")
    K_e = K_c[:, :, :n]
    K_bar = np.zeros((N, m, aug.n_states))
    K_bar[:, :, :n] = K_e
    K_bar[:, :, n:n + l] = -(solution.Gamma_x + K_e @ solution.Pi_x[None])
    K_bar[:, :, n + l:] = K_c[:, :, n:]
    K_w = solution.Gamma_w + K_e @ solution.Pi_w[None]
    return K_bar, K_w
