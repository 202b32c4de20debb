"""Constrained LMI synthesis of the MRC PDC controller, and its verification.

Formulation (see the chapter *Constraint LMI optimisation* for the equations)
------------------------------------------------------------------------------
The paper imposes, for every active pair ``(i, j)`` of TS submodels, a decay
LMI (``alpha_min``), a maximum-decay LMI (``alpha_max``), a cone LMI
(``theta``) and an H-infinity LMI from ``w`` to ``epsilon`` on the *whole*
augmented state ``x_bar = [x, x_r, x_I]``, with one Lyapunov matrix ``X`` and
``K_bar_j = M_j X^-1``. The reference states are not controllable from ``u``:
the closed loop keeps the reference poles ``eig(A_r)`` whatever ``K`` is, and
with the paper's Table I they sit on (``-0.1`` vs ``alpha_min = 0.1``) or
outside (``-1/0.3`` vs ``alpha_max = 2``) the D-region, so those LMIs cannot
hold on the whole state.

Here the D-region LMIs are imposed on the *controllable part*
``x_c = [x, x_I]`` (plant plus integrator) and the H-infinity LMI on the whole
augmented system, with a block-diagonal Lyapunov matrix
``X = blkdiag(X_c, X_r)`` (``X_c`` on ``[x, x_I]``, ``X_r`` on ``x_r``) and
``M_j = [M_c,j, M_r,j]``, so that one gain ``K_bar_j = M_j X^-1``
(``K_c,j = M_c,j X_c^-1``, ``K_xr,j = M_r,j X_r^-1``) serves all LMIs.

A block-diagonal ``X`` implies ``gamma > ||C_r (sI - A_r)^-1 E_r||_inf``
(the reference model's own gain, 1 for a unit-gain first-order reference):
the reference block of the H-infinity LMI is the bounded-real LMI of the
reference model alone. ``reference_map`` lifts this by making ``X``
block diagonal in the coordinates ``[x - Pi x_r, x_r, x_I]`` instead; the
D-region LMIs are the same in both coordinates.

Every LMI is written in the region form of Chilali and Gahinet:
a region ``{z : L + z M + conj(z) M^T < 0}`` holds for all eigenvalues of
``A_cl`` iff ``kron(L, X) + kron(M, Z) + kron(M^T, Z^T) < 0`` with
``Z = A_cl X``, and is linear in ``(X, M_j)`` through ``Z = A_i X - B_i M_j``.
Strict inequalities are imposed with an explicit margin, ``F <= -margin * I``.

Guarantees
----------
* The decay LMI with one common ``X_c`` for all active pairs is a quadratic
  Lyapunov function with ``V' <= -2 alpha_min V`` for *time-varying*
  memberships: the controllable part decays at least like ``exp(-alpha_min t)``.
* The strip and the cone LMIs, being linear in ``Z``, hold for every convex
  combination of the active pairs: they place the eigenvalues of every
  *frozen* closed loop ``sum h_i h_j (A_i - B_i K_j)`` (constant premise) in
  the D-region. For time-varying memberships they say nothing about poles.
* The H-infinity LMI with common ``X`` bounds the L2 gain from ``w`` to
  ``epsilon`` by ``gamma`` for time-varying memberships (in the units of the
  scaling used, see :class:`Scaling`).

:func:`analyse` checks gains fixed in advance (one LMI per pair, or Tanaka
and Wang's relaxation ``G_ii``, ``(G_ij + G_ji)/2``).

Nothing here trusts the solver: :func:`verify` recomputes every LMI and every
closed-loop eigenvalue in numpy from the returned gains.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from wtmrc._validation import as_matrix, as_vector, check_in_range, check_positive
from wtmrc.exceptions import SynthesisError
from wtmrc.mrc import AugmentedTS
from wtmrc.ts import neighbour_pairs

__all__ = [
    "FAMILIES",
    "FORMULATIONS",
    "INPUT_BOUND_BACKOFF",
    "AnalysisResult",
    "DRegion",
    "EigenRow",
    "LMIRow",
    "PDCGains",
    "Scaling",
    "Verification",
    "analyse",
    "check_controllable",
    "hinf_norm",
    "minimal_gamma",
    "synthesize",
    "verify",
]

#: Constraint families of the synthesis, in the order they are reported.
FAMILIES = ("alpha_min", "alpha_max", "cone", "hinf")


# =============================================================================
# D-region
# =============================================================================
@dataclass(frozen=True)
class DRegion:
    """LMI region ``{alpha_min < -Re z < alpha_max} ∩ cone(theta)``.

    Parameters
    ----------
    alpha_min : float
        Minimum decay rate, 1/s (``>= 0``): all poles have ``Re z < -alpha_min``.
    alpha_max : float
        Maximum decay rate, 1/s (``> alpha_min``; ``inf`` for no bound):
        ``Re z > -alpha_max``.
    theta : float
        Half angle of the cone, rad, in ``(0, pi/2]``, measured from the
        negative real axis: poles satisfy ``|Im z| <= tan(theta) |Re z|``,
        i.e. damping ratio ``>= cos(theta)``. This is exactly the cone LMI of
        the paper (``sin(theta)`` on the diagonal blocks, ``cos(theta)`` off the
        diagonal), which is Chilali and Gahinet's sector form. The paper's
        ``theta = 1.51 rad`` therefore asks for damping ``>= cos(1.51) = 0.0608``.
    """

    alpha_min: float
    alpha_max: float = math.inf
    theta: float = math.pi / 2

    def __post_init__(self):
        a_min = check_positive("alpha_min", self.alpha_min, allow_zero=True)
        if self.alpha_max is None:
            raise ValueError("alpha_max is missing; use math.inf for no upper bound")
        try:
            a_max = float(self.alpha_max)
        except (TypeError, ValueError):
            raise ValueError(f"alpha_max must be a number, got {self.alpha_max!r}") from None
        if math.isnan(a_max) or a_max <= 0:
            raise ValueError(f"alpha_max must be > 0, got {self.alpha_max!r}")
        if a_min >= a_max:
            raise ValueError(
                f"alpha_min must be smaller than alpha_max, got alpha_min = {a_min:g} "
                f">= alpha_max = {a_max:g}"
            )
        theta = check_in_range("theta", self.theta, 0.0, math.pi / 2, low_open=True, unit="rad")
        object.__setattr__(self, "alpha_min", a_min)
        object.__setattr__(self, "alpha_max", a_max)
        object.__setattr__(self, "theta", theta)

    # ---------------------------------------------------------------- facts
    @property
    def min_damping(self) -> float:
        """Smallest damping ratio inside the cone, ``cos(theta)``."""
        return math.cos(self.theta)

    @property
    def families(self) -> tuple[str, ...]:
        """Region constraint families that actually constrain something."""
        fam = ["alpha_min"]
        if math.isfinite(self.alpha_max):
            fam.append("alpha_max")
        if self.theta < math.pi / 2:
            fam.append("cone")
        return tuple(fam)

    def strip(self) -> tuple[np.ndarray, np.ndarray]:
        """``(L, M)`` of the vertical strip: ``L = diag(2 a_min, -2 a_max)``, ``M = diag(1, -1)``."""
        return np.diag([2 * self.alpha_min, -2 * self.alpha_max]), np.diag([1.0, -1.0])

    def cone(self) -> tuple[np.ndarray, np.ndarray]:
        """``(L, M)`` of the cone: ``L = 0``, ``M = [[sin t, cos t], [-cos t, sin t]]``."""
        s, c = math.sin(self.theta), math.cos(self.theta)
        return np.zeros((2, 2)), np.array([[s, c], [-c, s]])

    def lmi_matrices(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Chilali-Gahinet ``(L, M)`` per family (the solver and the figure use these)."""
        out = {"alpha_min": (np.array([[2 * self.alpha_min]]), np.array([[1.0]]))}
        if math.isfinite(self.alpha_max):
            out["alpha_max"] = (np.array([[-2 * self.alpha_max]]), np.array([[-1.0]]))
        if self.theta < math.pi / 2:
            out["cone"] = self.cone()
        return out

    def characteristic(self, z) -> dict[str, np.ndarray]:
        """Largest eigenvalue of ``L + z M + conj(z) M^T`` per family (negative: inside).

        ``z`` may be an array; the result has its shape. This is the region's
        characteristic function in Chilali and Gahinet's sense, evaluated from
        the same ``(L, M)`` the LMIs use.
        """
        z = np.asarray(z, dtype=complex)
        out = {}
        for name, (L, M) in self.lmi_matrices().items():
            F = L[None] + z.reshape(-1, 1, 1) * M[None] + np.conj(z).reshape(-1, 1, 1) * M.T[None]
            out[name] = np.linalg.eigvalsh(F)[:, -1].reshape(z.shape)
        return out

    def slack(self, eigenvalues) -> dict[str, np.ndarray]:
        """Signed distance-like slack per family (positive strictly inside).

        ``alpha_min``: ``-Re z - alpha_min``; ``alpha_max``: ``alpha_max + Re z``;
        ``cone``: ``sin(theta) (-Re z) - cos(theta) |Im z|`` (the distance to
        the cone's edge).
        """
        z = np.asarray(eigenvalues, dtype=complex)
        out = {"alpha_min": -z.real - self.alpha_min}
        if math.isfinite(self.alpha_max):
            out["alpha_max"] = self.alpha_max + z.real
        if self.theta < math.pi / 2:
            out["cone"] = math.sin(self.theta) * (-z.real) - math.cos(self.theta) * np.abs(z.imag)
        return out

    def contains(self, eigenvalues, tol: float = 0.0) -> np.ndarray:
        """Boolean array: every slack of the eigenvalue ``> tol`` (strictly inside for ``tol = 0``).

        A point on the boundary (e.g. the reference pole ``-0.1`` against
        ``alpha_min = 0.1``) is *not* inside, as the strict LMIs demand.
        """
        slacks = self.slack(eigenvalues)
        inside = np.ones(np.shape(eigenvalues), dtype=bool)
        for s in slacks.values():
            inside &= s > tol
        return inside


# =============================================================================
# Scaling
# =============================================================================
@dataclass(frozen=True, eq=False)
class Scaling:
    """Diagonal units of the augmented model: ``value_SI = unit * value_scaled``.

    Attributes
    ----------
    state : (nb,) ndarray
        Unit of each augmented state ``[x, x_r, x_I]``.
    input : (m,) ndarray
        Unit of each control input.
    disturbance : (p,) ndarray
        Unit of the reference signal ``w``.
    error : (q,) ndarray
        Unit of the tracking error ``epsilon`` (and of ``x_I`` per second).

    Notes
    -----
    The scaled model is ``A_s = T_x^-1 A T_x``, ``B_s = T_x^-1 B T_u``,
    ``E_s = T_x^-1 E T_w``, ``C_s = T_e^-1 C T_x``, ``F_s = T_e^-1 F T_w``; a gain
    ``u_s = -K_s x_s`` is ``K = T_u K_s T_x^-1`` in SI. Eigenvalues, the
    D-region and feasibility of the D-region LMIs do not depend on the scaling
    (in exact arithmetic); ``gamma`` does: it is the L2 gain from ``w`` to
    ``epsilon`` *in these units*.
    """

    state: np.ndarray
    input: np.ndarray
    disturbance: np.ndarray
    error: np.ndarray

    def __post_init__(self):
        for name in ("state", "input", "disturbance", "error"):
            vec = as_vector(f"scaling.{name}", getattr(self, name))
            if np.any(vec <= 0):
                raise ValueError(f"scaling.{name} must be > 0 everywhere, got {vec}")
            vec = vec.copy()
            vec.flags.writeable = False
            object.__setattr__(self, name, vec)

    @classmethod
    def identity(cls, aug: AugmentedTS) -> "Scaling":
        """No scaling (SI units)."""
        return cls(np.ones(aug.n_states), np.ones(aug.n_inputs),
                   np.ones(aug.n_disturbances), np.ones(aug.n_outputs))

    @classmethod
    def per_unit(cls, aug: AugmentedTS, *, state, input, output, reference=None,
                 disturbance=None) -> "Scaling":
        """Per-unit scaling from plant-state, input and output units.

        Parameters
        ----------
        state : (n,) array_like
            Unit of each plant state (e.g. its rated value).
        input : (m,) array_like
            Unit of each input.
        output : (q,) array_like
            Unit of each tracked output; used for the tracking error, the
            integrator states (``x_I`` in unit times s) and, by default, the
            reference states and the reference signal.
        reference, disturbance : array_like, optional
            Units of ``x_r`` (default ``output``, valid when ``C_r`` is
            diagonal) and of ``w`` (default the reference-state units, valid
            when ``E_r`` is diagonal).
        """
        state = as_vector("state", state, length=aug.n_plant)
        input = as_vector("input", input, length=aug.n_inputs)
        output = as_vector("output", output, length=aug.n_outputs)
        if reference is None:
            if aug.n_reference != aug.n_outputs:
                raise ValueError("reference units are required when l != q")
            reference = output
        reference = as_vector("reference", reference, length=aug.n_reference)
        if disturbance is None:
            if aug.n_disturbances != aug.n_reference:
                raise ValueError("disturbance units are required when p != l")
            disturbance = reference
        disturbance = as_vector("disturbance", disturbance, length=aug.n_disturbances)
        return cls(np.concatenate([state, reference, output]), input, disturbance, output)

    def check(self, aug: AugmentedTS) -> None:
        """Raise ``ValueError`` unless the sizes fit ``aug``."""
        want = {"state": aug.n_states, "input": aug.n_inputs,
                "disturbance": aug.n_disturbances, "error": aug.n_outputs}
        for name, size in want.items():
            if getattr(self, name).shape[0] != size:
                raise ValueError(
                    f"scaling.{name} has length {getattr(self, name).shape[0]}, "
                    f"the augmented model needs {size}"
                )

    def scale(self, aug: AugmentedTS) -> dict[str, np.ndarray]:
        """The scaled stacks ``A, B, E, C, F`` of ``aug``."""
        tx, tu, tw, te = self.state, self.input, self.disturbance, self.error
        return {
            "A": aug.A_bar * tx[None, None, :] / tx[None, :, None],
            "B": aug.B_bar * tu[None, None, :] / tx[None, :, None],
            "E": aug.E_bar * tw[None, None, :] / tx[None, :, None],
            "C": aug.C_bar * tx[None, None, :] / te[None, :, None],
            "F": aug.F_bar * tw[None, None, :] / te[None, :, None],
        }

    def scaled_model(self, aug: AugmentedTS) -> AugmentedTS:
        """``aug`` in these units: plant, reference model and integrators scaled."""
        from wtmrc.mrc import ReferenceModel, augment

        n, l = aug.n_plant, aug.n_reference
        tx, tu, tw, te = self.state, self.input, self.disturbance, self.error
        tp, tr = tx[:n], tx[n:n + l]
        ref = aug.reference
        sref = ReferenceModel(
            A_r=ref.A_r * tr[None, :] / tr[:, None], E_r=ref.E_r * tw[None, :] / tr[:, None],
            C_r=ref.C_r * tr[None, :] / te[:, None], F_r=ref.F_r * tw[None, :] / te[:, None],
            state_names=ref.state_names)
        A = aug.A * tp[None, None, :] / tp[None, :, None]
        B = aug.B * tu[None, None, :] / tp[None, :, None]
        C = aug.C * tp[None, None, :] / te[None, :, None]
        E = aug.E_bar[:, :n, :] * tw[None, None, :] / tp[None, :, None]
        F = (ref.F_r[None] - aug.F_bar) * tw[None, None, :] / te[None, :, None]
        return augment((A, B, C), sref, E=E, F=F, rules=aug.rules,
                       integrator_names=aug.state_names[n + l:])

    def gain_to_si(self, K_scaled) -> np.ndarray:
        """``K = T_u K_s T_x^-1`` (works on stacks)."""
        K_scaled = np.asarray(K_scaled, dtype=float)
        return K_scaled * self.input[:, None] / self.state[None, :]

    def gain_to_scaled(self, K) -> np.ndarray:
        """``K_s = T_u^-1 K T_x`` (works on stacks)."""
        K = np.asarray(K, dtype=float)
        return K * self.state[None, :] / self.input[:, None]


# =============================================================================
# Helpers
# =============================================================================
def _check_pairs(active_pairs, n_rules: int) -> tuple[tuple[int, int], ...]:
    if active_pairs is None:
        return neighbour_pairs(n_rules)
    if isinstance(active_pairs, str):
        if active_pairs != "all":
            raise ValueError(f"active_pairs must be a list of (i, j) or 'all', got {active_pairs!r}")
        return tuple((i, j) for i in range(n_rules) for j in range(n_rules))
    pairs = []
    for pair in active_pairs:
        try:
            i, j = (int(v) for v in pair)
        except (TypeError, ValueError):
            raise ValueError(f"active_pairs entries must be (i, j) integer pairs, got {pair!r}") from None
        if not (0 <= i < n_rules and 0 <= j < n_rules):
            raise ValueError(f"active pair {(i, j)} is out of range for {n_rules} rules")
        pairs.append((i, j))
    if not pairs:
        raise ValueError("active_pairs is empty")
    for i in range(n_rules):
        if (i, i) not in pairs:
            raise ValueError(f"active_pairs must contain every (i, i); ({i}, {i}) is missing")
    return tuple(sorted(set(pairs)))


def check_controllable(A, B, *, names=None, rtol: float = 1e-9) -> None:
    """Raise ``ValueError`` unless every ``(A_i, B_i)`` of the stacks is controllable.

    PBH test: ``rank [A_i - lambda I, B_i] = n`` for every eigenvalue ``lambda``
    of ``A_i``, judged by the smallest singular value relative to the norm of
    ``[A_i, B_i]``.
    """
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    n = A.shape[1]
    for i in range(A.shape[0]):
        scale = max(np.linalg.norm(A[i], 2), np.linalg.norm(B[i], 2), 1e-300)
        for lam in np.linalg.eigvals(A[i]):
            pbh = np.hstack([A[i] - lam * np.eye(n), B[i]])
            sv = np.linalg.svd(pbh, compute_uv=False)
            if sv[n - 1] <= rtol * scale:
                label = f"submodel {i}" if names is None else f"submodel {i} ({names[i]})"
                raise ValueError(
                    f"{label}: (A_c, B_c) of plant plus integrator is not controllable, "
                    f"mode {lam:.6g} cannot be moved by the inputs "
                    f"(smallest PBH singular value {sv[n - 1]:.3g})"
                )


def hinf_norm(A, B, C, D=None, *, rtol: float = 1e-7) -> float:
    """H-infinity norm of a stable ``(A, B, C, D)`` by Hamiltonian bisection.

    ``gamma > ||G||_inf`` iff the Hamiltonian of the bounded-real lemma has no
    eigenvalue on the imaginary axis. Returns ``inf`` if ``A`` is not Hurwitz.
    """
    A, B, C = (np.atleast_2d(np.asarray(a, dtype=float)) for a in (A, B, C))
    n, p, q = A.shape[0], B.shape[1], C.shape[0]
    D = np.zeros((q, p)) if D is None else np.atleast_2d(np.asarray(D, dtype=float))
    if np.any(np.linalg.eigvals(A).real >= 0):
        return math.inf
    poles = np.linalg.eigvals(A)
    freqs = np.unique(np.concatenate([[0.0], np.abs(poles.imag), np.abs(poles),
                                      np.logspace(-4, 4, 200)]))
    def sigma(w):
        G = C @ np.linalg.solve(1j * w * np.eye(n) - A, B) + D
        return np.linalg.svd(G, compute_uv=False)[0]
    lo = max(max(sigma(w) for w in freqs), np.linalg.svd(D, compute_uv=False)[0])
    if lo == 0:
        return 0.0

    def has_imag_eig(gamma):
        R = gamma**2 * np.eye(p) - D.T @ D
        Ri = np.linalg.inv(R)
        Ah = A + B @ Ri @ D.T @ C
        H = np.block([[Ah, B @ Ri @ B.T],
                      [-C.T @ (np.eye(q) + D @ Ri @ D.T) @ C, -Ah.T]])
        ev = np.linalg.eigvals(H)
        return np.any(np.abs(ev.real) < 1e-9 * (1.0 + np.abs(ev)))

    hi = 2.0 * lo
    while has_imag_eig(hi):
        lo, hi = hi, 2.0 * hi
    while hi - lo > rtol * hi:
        mid = 0.5 * (lo + hi)
        if has_imag_eig(mid):
            lo = mid
        else:
            hi = mid
    return hi


def _solve(problem, solver: str, **options) -> str:
    """Solve a cvxpy problem and return its status (never raises on solver trouble).

    cvxpy's "Solution may be inaccurate" warning is silenced here because the
    status it warns about (``*_inaccurate``) is returned and treated as "no
    result" by every caller.
    """
    import warnings

    import cvxpy as cp

    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Solution may be inaccurate", category=UserWarning)
        try:
            problem.solve(solver=solver, **options)
        except cp.error.SolverError:
            return "solver_error"
    return str(problem.status)


def _sym(F: np.ndarray) -> np.ndarray:
    return 0.5 * (F + F.T)


# =============================================================================
# Results
# =============================================================================
@dataclass(frozen=True, eq=False)
class PDCGains:
    """Result of :func:`synthesize`: PDC gains ``K_bar_j`` and their certificate.

    Attributes
    ----------
    K : (N, m, nb) ndarray
        ``K_bar_j = [K_x,j, K_xr,j, -K_I,j]`` in SI units, for ``u = -sum h_j K_bar_j x_bar``.
    X_c : (n + q, n + q) ndarray
        Certificate of the D-region LMIs: Lyapunov matrix of the controllable
        part ``[x, x_I]`` in scaled coordinates.
    X : (nb, nb) ndarray
        Certificate of the H-infinity LMI on the whole augmented state, scaled
        coordinates, order ``[x, x_r, x_I]``. The synthesis variable is
        ``blkdiag(X_c, X_r)`` in the coordinates ``[x - Pi x_r, x_r, x_I]``;
        ``X = T^-1 blkdiag(X_c, X_r) T^-T`` with ``T`` that change of
        coordinates (block diagonal itself when ``Pi = 0``). Without the
        H-infinity LMI, ``X`` is ``blkdiag(X_c, I)``.
    M : (N, m, nb) ndarray
        ``M_j = K_j X`` in the synthesis coordinates (scaled, transformed).
    scaling : Scaling
    reference_map : (n, l) ndarray
        ``Pi`` of the synthesis coordinates ``x - Pi x_r``, SI (zero: the
        plain block-diagonal formulation).
    region : DRegion
    gamma : float or None
        The H-infinity bound that holds (imposed, or the minimised one), in
        the scaled units; ``None`` if no H-infinity LMI was imposed.
    minimised : bool
        Whether ``gamma`` came from minimising ``gamma**2``.
    families : tuple of str
        Constraint families imposed.
    active_pairs : tuple of (int, int)
    margin : float
        Strictness margin used (``F <= -margin I``).
    status, solver : str
    solve_seconds, compile_seconds : float
        Solver time reported by the solver; cvxpy set-up/compile time (total
        wall time of ``problem.solve`` minus the solver's time).
    rules : (N,) ndarray
    formulation : str
        See :func:`synthesize`.
    K_w : (N, m, p) ndarray
        Tracking-error formulation: the model-matching feedforward
        ``u += sum_j h_j K_w,j w`` of the two-degree-of-freedom law
        (:func:`wtmrc.mrc.tracking_gains`), SI; zeros otherwise.
    regulator : wtmrc.mrc.RegulatorSolution or None
        Tracking-error formulation: the regulator equations' solution (SI).
    """

    K: np.ndarray
    X_c: np.ndarray
    X: np.ndarray
    M: np.ndarray
    scaling: Scaling
    reference_map: np.ndarray
    region: DRegion
    gamma: float | None
    minimised: bool
    families: tuple[str, ...]
    active_pairs: tuple[tuple[int, int], ...]
    margin: float
    status: str
    solver: str
    solve_seconds: float
    compile_seconds: float
    rules: np.ndarray
    formulation: str = "block-diagonal"
    K_w: np.ndarray | None = None
    regulator: object = None

    def gain(self, weights) -> np.ndarray:
        """``sum_j h_j K_bar_j`` for membership weights ``h`` (N,) (:meth:`wtmrc.pdc.PDCLaw.gain`)."""
        from .pdc import PDCLaw

        return PDCLaw(self.rules, self.K).gain(weights)


@dataclass(frozen=True)
class LMIRow:
    """One LMI checked in numpy: ``F <= 0`` must hold strictly.

    ``extreme`` is the largest eigenvalue of ``F`` written as ``F < 0``
    (for ``X > 0`` that is ``-lambda_min(X)``); ``margin = -extreme``.
    """

    family: str
    i: int | None
    j: int | None
    extreme: float
    margin: float
    passed: bool


@dataclass(frozen=True)
class EigenRow:
    """Closed-loop eigenvalues of the controllable part for pair ``(i, j)``."""

    i: int
    j: int
    eigenvalues: np.ndarray
    worst_slack: dict
    passed: bool


@dataclass(frozen=True, eq=False)
class Verification:
    """Outcome of :func:`verify`.

    ``passed`` is true iff every LMI row and every eigenvalue row passed. The
    reference poles cannot be moved by the controller; they are listed in
    ``reference_poles`` with ``reference_in_region`` and do not count.
    """

    passed: bool
    lmi_rows: tuple[LMIRow, ...]
    eigen_rows: tuple[EigenRow, ...]
    reference_poles: np.ndarray
    reference_in_region: np.ndarray
    region: DRegion
    gamma: float | None
    seconds: float

    def failures(self) -> list:
        """Rows that failed."""
        return [r for r in self.lmi_rows if not r.passed] + [r for r in self.eigen_rows if not r.passed]

    def worst_margins(self) -> dict[str, float]:
        """Smallest LMI margin per family (positive: strictly satisfied)."""
        out: dict[str, float] = {}
        for r in self.lmi_rows:
            out[r.family] = min(out.get(r.family, math.inf), r.margin)
        return out

    def worst_eigen_slack(self) -> dict[str, float]:
        """Smallest region slack per family over all pairs' eigenvalues."""
        out: dict[str, float] = {}
        for r in self.eigen_rows:
            for k, v in r.worst_slack.items():
                out[k] = min(out.get(k, math.inf), v)
        return out

    def table(self) -> list[dict]:
        """Per-constraint table: one dict per LMI family (worst over pairs) and
        one per eigenvalue family, with the sign convention spelled out."""
        rows = []
        fams = []
        for r in self.lmi_rows:
            if r.family not in fams:
                fams.append(r.family)
        for fam in fams:
            sel = [r for r in self.lmi_rows if r.family == fam]
            worst = min(sel, key=lambda r: r.margin)
            rows.append({
                "check": f"LMI {fam}",
                "count": len(sel),
                "worst pair": None if worst.i is None else (worst.i, worst.j),
                "largest eigenvalue of F (F<0 required)": worst.extreme,
                "margin": worst.margin,
                "passed": all(r.passed for r in sel),
            })
        for fam, slack in self.worst_eigen_slack().items():
            rows.append({
                "check": f"eigenvalues {fam}",
                "count": len(self.eigen_rows),
                "worst pair": None,
                "largest eigenvalue of F (F<0 required)": None,
                "margin": slack,
                "passed": slack > 0,
            })
        return rows

    def summary(self) -> str:
        lines = [f"verification {'PASSED' if self.passed else 'FAILED'} "
                 f"({len(self.lmi_rows)} LMIs, {len(self.eigen_rows)} pairs, {self.seconds * 1e3:.1f} ms)"]
        for row in self.table():
            lines.append(f"  {row['check']:<24s} n={row['count']:<3d} margin={row['margin']:+.3e} "
                         f"{'ok' if row['passed'] else 'FAIL'}")
        lines.append(f"  reference poles {np.round(self.reference_poles, 6).tolist()} "
                     f"(in region: {self.reference_in_region.tolist()}, not counted)")
        return "\n".join(lines)


# =============================================================================
# Synthesis
# =============================================================================
def _svec_basis(n: int) -> np.ndarray:
    """``D`` with ``X.reshape(-1) = D @ x`` for a symmetric ``X`` parameterised by
    its upper-triangular entries ``x`` (row by row)."""
    rows, cols = np.triu_indices(n)
    D = np.zeros((n * n, rows.size))
    for k, (r, c) in enumerate(zip(rows, cols)):
        D[r * n + c, k] = 1.0
        D[c * n + r, k] = 1.0
    return D


class _Problem:
    """cvxpy model of the synthesis LMIs, parameterised in alpha, theta, gamma^2.

    Works on the scaled, transformed stacks ``A, B, E, C, F`` in the original
    state order; the Lyapunov matrix is ``blkdiag(X_c, X_r)`` on the
    controllable / reference index sets.

    Each LMI is an explicitly symmetric matrix-valued affine function of the
    decision variables (``Z + Z^T`` on the diagonal blocks, a block and its
    transpose off the diagonal). To keep cvxpy's compile time low (the
    problem has a few hundred small LMIs), each LMI is first evaluated in
    numpy on the unit vectors of its own decision variables, which gives its
    exact coefficient matrices; cvxpy then sees ``reshape(G @ v + f)`` with
    constant ``G`` and ``f`` (and the parameters as scalar factors).
    """

    def __init__(self, stacks: dict, idx_c, idx_r, pairs, families, margin: float,
                 minimise_gamma: bool, input_ball: float | None = None, input_weights=None,
                 fixed_rows=None, input_set=None):
        import cvxpy as cp
        import scipy.sparse as sp

        self.cp = cp
        idx_c, idx_r = np.asarray(idx_c, dtype=int), np.asarray(idx_r, dtype=int)
        N, m = stacks["B"].shape[0], stacks["B"].shape[2]
        nc, nr = idx_c.size, idx_r.size
        p, q = stacks["E"].shape[2], stacks["C"].shape[1]
        self.nc, self.nr, self.m = nc, nr, m
        A, B, E, C, F = (stacks[k] for k in "ABECF")
        Ac = A[:, idx_c][:, :, idx_c]
        Acr = A[:, idx_c][:, :, idx_r]          # coupling x_r -> x_c (C_r into x_I, ...)
        Ar = A[:, idx_r][:, :, idx_r]
        Bc = B[:, idx_c, :]
        Ec, Er = E[:, idx_c, :], E[:, idx_r, :]
        Cc, Cr = C[:, :, idx_c], C[:, :, idx_r]

        self.families = tuple(families)
        hinf = "hinf" in self.families
        # a separate Lyapunov block X_r on idx_r (block-diagonal formulation) or none
        hinf_r = hinf and nr > 0
        self.a_min = cp.Parameter(nonneg=True, name="alpha_min")
        self.a_max = cp.Parameter(nonneg=True, name="alpha_max")
        self.sin_t = cp.Parameter(nonneg=True, name="sin_theta")
        self.cos_t = cp.Parameter(nonneg=True, name="cos_theta")
        self.gsq = cp.Parameter(pos=True, name="gamma_sq")

        Dc, Dr = _svec_basis(nc), _svec_basis(nr)
        self.Dc, self.Dr = Dc, Dr
        # one decision vector v = [x_c, m_c,0..N-1, (x_r, m_r,0..N-1, (gamma^2))]
        # (x: upper-triangular entries of X, m: M row by row)
        sizes = {"xc": Dc.shape[1], **{f"mc{j}": m * nc for j in range(N)}}
        if hinf_r:
            sizes["xr"] = Dr.shape[1]
            sizes.update({f"mr{j}": m * nr for j in range(N)})
        if hinf and minimise_gamma:
            sizes["gsq"] = 1
        if input_ball is not None:
            sizes["mu2"] = 1
        self.slices = {}
        start = 0
        for key, size in sizes.items():
            self.slices[key] = slice(start, start + size)
            start += size
        nv = start
        self.v = cp.Variable(nv, name="v")
        self.hinf = hinf
        self.hinf_r = hinf_r
        self.gsq_var = True if (hinf and minimise_gamma) else None
        self.N = N

        # local decision vector of a pair: [x_c, m_c,j, (x_r, m_r,j, (gamma^2))]
        def local_keys(j):
            keys = ["xc", f"mc{j}"]
            if hinf_r:
                keys += ["xr", f"mr{j}"]
            if hinf and minimise_gamma:
                keys.append("gsq")
            return keys

        keys0 = local_keys(0)
        offsets = np.concatenate([[0], np.cumsum([sizes[k] for k in keys0])])
        K = int(offsets[-1])
        basis = np.vstack([np.zeros((1, K)), np.eye(K)])          # row 0: the origin

        def selection(j):
            cols = np.concatenate([np.arange(self.slices[k].start, self.slices[k].stop) for k in local_keys(j)])
            return sp.csr_matrix((np.ones(K), (np.arange(K), cols)), shape=(K, nv))

        selections = {j: selection(j) for j in range(N)}

        def part(k):
            return basis[:, offsets[k]:offsets[k + 1]]

        Xc = (part(0) @ Dc.T).reshape(-1, nc, nc)
        Mc = part(1).reshape(-1, m, nc)
        g2var = None
        if hinf_r:
            Xr = (part(2) @ Dr.T).reshape(-1, nr, nr)
            Mr = part(3).reshape(-1, m, nr)
        if hinf and minimise_gamma:
            g2var = part(4 if hinf_r else 2)[:, 0]

        def T(Y):
            return np.swapaxes(Y, 1, 2)

        def bmat(blocks):
            return np.concatenate([np.concatenate(row, axis=2) for row in blocks], axis=1)

        def zeros(r, c):
            return np.zeros((basis.shape[0], r, c))

        def const(Mat):
            return np.broadcast_to(Mat, (basis.shape[0],) + Mat.shape)

        def split(values):
            """(G, f) of an affine function evaluated on [origin, unit vectors]."""
            flat = values.reshape(values.shape[0], -1)
            f = flat[0].copy()
            G = (flat[1:] - f).T
            return sp.csr_matrix(G), f

        def affine(G, f, j):
            """cvxpy expression ``G @ v_local + f`` on the global decision vector."""
            expr = (G @ selections[j]) @ self.v
            return expr + f if np.any(f != 0) else expr

        lmis: dict[str, list] = {f: [] for f in self.families}
        base = []
        eye_c = np.eye(nc)
        Xc_expr = cp.reshape(Dc @ self.v[self.slices["xc"]], (nc, nc), order="C")
        def M_expr(j):
            """``M_j`` as a cvxpy expression (row by row, as :meth:`values` reads it)."""
            return cp.reshape(self.v[self.slices[f"mc{j}"]], (m, nc), order="C")

        # rows of the feedback fixed in advance: M_j[k] = K_j[k] X_c (linear in X_c)
        for k, rows in (fixed_rows or {}).items():
            for j in range(N):
                base.append(M_expr(j)[k, :] == rows[j] @ Xc_expr)
        self.mu2 = None
        self.mu2_cap = cp.Parameter(nonneg=True, name="mu_sq_cap", value=1e6)
        self.mu2_weight = cp.Parameter(nonneg=True, name="mu_sq_weight", value=1.0)
        if input_ball is not None:
            # Tanaka and Wang's constraint on the control input: on the ellipsoid
            # {xi' X^-1 xi <= 1}, which contains the ball |xi| <= input_ball, the feedback
            # satisfies |K_j xi| <= mu; minimising mu**2 picks the feasible gains of least size
            self.mu2 = self.v[self.slices["mu2"]][0]
            floor = input_ball**2 * eye_c
            for d in (input_set or ()):
                floor = floor + np.outer(d, d)
            base.append(Xc_expr >> floor)
            W = np.diag(np.ones(m) if input_weights is None else np.asarray(input_weights, dtype=float))
            for j in range(N):
                Mj = W @ M_expr(j)
                base.append(cp.bmat([[Xc_expr, Mj.T], [Mj, self.mu2 * np.eye(m)]]) >> 0)
        if hinf:
            base.append(Xc_expr >> margin * eye_c)
            if hinf_r:
                Xr_expr = cp.reshape(Dr @ self.v[self.slices["xr"]], (nr, nr), order="C")
                base.append(Xr_expr >> margin * np.eye(nr))
        else:
            # the region LMIs are homogeneous in (X, M): normalise X_c >= I
            base.append(Xc_expr >> eye_c)
        Z0 = np.zeros((basis.shape[0], nc, nc))
        def lmi(expr, k):
            return cp.reshape(expr, (k, k), order="C")

        for (i, j) in pairs:
            Zc = Ac[i][None] @ Xc - Bc[i][None] @ Mc
            S = Zc + T(Zc)
            W = Zc - T(Zc)
            if "alpha_min" in lmis:
                G0, f0 = split(S)
                G1, _ = split(2 * Xc)
                e = affine(G0, f0, j) + self.a_min * affine(G1, 0 * f0, j)
                lmis["alpha_min"].append((i, j, lmi(e, nc), nc))
            if "alpha_max" in lmis:
                G0, f0 = split(-S)
                G1, _ = split(-2 * Xc)
                e = affine(G0, f0, j) + self.a_max * affine(G1, 0 * f0, j)
                lmis["alpha_max"].append((i, j, lmi(e, nc), nc))
            if "cone" in lmis:
                Gs, fs = split(bmat([[S, Z0], [Z0, S]]))
                Gc, _ = split(bmat([[Z0, W], [T(W), Z0]]))
                e = self.sin_t * affine(Gs, 0 * fs, j) + self.cos_t * affine(Gc, 0 * fs, j)
                lmis["cone"].append((i, j, lmi(e, 2 * nc), 2 * nc))
            if hinf:
                XCt_c = Xc @ Cc[i].T[None]
                g2_block = (-g2var[:, None, None] * np.eye(p)[None]) if g2var is not None else zeros(p, p)
                if hinf_r:
                    # whole augmented system, Lyapunov matrix blkdiag(X_c, X_r),
                    # blocks in the order [x_c | x_r | w | epsilon]
                    Zcr = Acr[i][None] @ Xr - Bc[i][None] @ Mr
                    Zr = Ar[i][None] @ Xr
                    XCt_r = Xr @ Cr[i].T[None]
                    Fh = bmat([
                        [S, Zcr, const(Ec[i]), XCt_c],
                        [T(Zcr), Zr + T(Zr), const(Er[i]), XCt_r],
                        [const(Ec[i].T), const(Er[i].T), g2_block, const(F[i].T)],
                        [T(XCt_c), T(XCt_r), const(F[i]), const(-np.eye(q))],
                    ])
                else:
                    # one Lyapunov matrix X_c on the whole state of the stacks: [x_c | w | epsilon]
                    Fh = bmat([
                        [S, const(Ec[i]), XCt_c],
                        [const(Ec[i].T), g2_block, const(F[i].T)],
                        [T(XCt_c), const(F[i]), const(-np.eye(q))],
                    ])
                k = nc + nr + p + q
                G0, f0 = split(Fh)
                e = affine(G0, f0, j)
                if g2var is None:
                    sel = np.zeros((k, k))
                    sel[nc + nr:nc + nr + p, nc + nr:nc + nr + p] = -np.eye(p)
                    e = e + self.gsq * sel.reshape(-1)
                lmis["hinf"].append((i, j, lmi(e, k), k))
        self.lmis = lmis
        self.base = base
        self.family_constraints = {
            f: [expr << -margin * np.eye(k) for (_, _, expr, k) in rows] for f, rows in lmis.items()
        }
        self.problem = self.make(self.families)

    # ------------------------------------------------------------ values
    def values(self) -> dict:
        nc, nr, m = self.nc, self.nr, self.m
        v = self.v.value
        out = {
            "Xc": _sym((self.Dc @ v[self.slices["xc"]]).reshape(nc, nc)),
            "Mc": [v[self.slices[f"mc{j}"]].reshape(m, nc) for j in range(self.N)],
            "Xr": None, "Mr": None, "gsq": None,
        }
        if self.hinf_r:
            out["Xr"] = _sym((self.Dr @ v[self.slices["xr"]]).reshape(nr, nr))
            out["Mr"] = [v[self.slices[f"mr{j}"]].reshape(m, nr) for j in range(self.N)]
        if self.gsq_var is not None:
            out["gsq"] = float(v[self.slices["gsq"]][0])
        return out

    def make(self, families):
        cons = list(self.base)
        for f in families:
            cons += self.family_constraints[f]
        if self.gsq_var is not None and "hinf" in families:
            return self.cp.Problem(self.cp.Minimize(self.v[self.slices["gsq"]][0]), cons)
        if self.mu2 is not None:
            # one compiled problem for both stages of the input bound (see synthesize):
            # weight 1 and a loose cap: least bound; weight 0 and a tight cap: feasibility
            cons.append(self.mu2 <= self.mu2_cap)
            return self.cp.Problem(self.cp.Minimize(self.mu2_weight * self.mu2), cons)
        return self.cp.Problem(self.cp.Minimize(0), cons)

    def set(self, region: DRegion, gamma: float | None):
        self.a_min.value = region.alpha_min
        self.a_max.value = region.alpha_max if math.isfinite(region.alpha_max) else 0.0
        self.sin_t.value = math.sin(region.theta)
        self.cos_t.value = math.cos(region.theta)
        self.gsq.value = 1.0 if gamma is None else gamma**2

    def solve(self, problem, solver: str, **options):
        t0 = time.perf_counter()
        status = _solve(problem, solver, **options)
        wall = time.perf_counter() - t0
        stats = problem.solver_stats
        solve_s = float(stats.solve_time) if (stats is not None and stats.solve_time is not None) else math.nan
        compile_s = wall - solve_s if math.isfinite(solve_s) else wall
        return status, solve_s, compile_s

    def check_symmetric(self):
        """Self-check: every LMI expression evaluates to a symmetric matrix."""
        for fam, rows in self.lmis.items():
            for (i, j, expr, _) in rows:
                val = expr.value
                if val is None:
                    continue
                asym = np.max(np.abs(val - val.T))
                if asym > 1e-9 * max(1.0, np.max(np.abs(val))):  # pragma: no cover - construction bug
                    raise AssertionError(f"LMI {fam} ({i},{j}) is not symmetric (max asymmetry {asym:.3g})")


def _reference_map(aug: AugmentedTS, reference_map) -> np.ndarray:
    """``Pi`` (n, l) in SI from the user's choice."""
    n, l = aug.n_plant, aug.n_reference
    if reference_map is None:
        return np.zeros((n, l))
    if isinstance(reference_map, str):
        if reference_map == "output":
            # x_r -> the plant state whose output equals y_r: C Pi = C_r (least norm)
            C = aug.C.mean(axis=0)
            return np.linalg.pinv(C) @ aug.reference.C_r
        if reference_map == "steady_state":
            # constant-reference regulator equations of the mean submodel:
            # 0 = A Pi + B Gamma, C Pi = C_r
            A, B, C = aug.A.mean(axis=0), aug.B.mean(axis=0), aug.C.mean(axis=0)
            m, q = B.shape[1], C.shape[0]
            lhs = np.block([[A, B], [C, np.zeros((q, m))]])
            rhs = np.vstack([np.zeros((n, l)), aug.reference.C_r])
            sol = np.linalg.lstsq(lhs, rhs, rcond=None)[0]
            return sol[:n]
        raise ValueError(
            f"reference_map must be None, 'output', 'steady_state' or an (n, l) array, got {reference_map!r}")
    return as_matrix("reference_map", reference_map, shape=(n, l))


def _transform(aug: AugmentedTS, scaled: dict, Pi_s: np.ndarray):
    """Stacks in the coordinates ``[x - Pi_s x_r, x_r, x_I]`` and the matrix ``T``."""
    T = np.eye(aug.n_states)
    T[np.ix_(aug.plant_index, aug.reference_index)] = -Pi_s
    Ti = np.eye(aug.n_states)
    Ti[np.ix_(aug.plant_index, aug.reference_index)] = Pi_s
    out = {
        "A": T[None] @ scaled["A"] @ Ti[None],
        "B": T[None] @ scaled["B"],
        "E": T[None] @ scaled["E"],
        "C": scaled["C"] @ Ti[None],
        "F": scaled["F"],
    }
    return out, T, Ti


#: With ``input_ball``: the least input bound ``mu**2`` found is relaxed by this factor and the
#: synthesis re-solved as a feasibility problem strictly inside (see :func:`synthesize`).
INPUT_BOUND_BACKOFF = 1.2
#: Clarabel settings of that first stage (an estimate of the least bound is all it gives).
INPUT_BOUND_STAGE1_OPTIONS = {"tol_gap_abs": 1e-5, "tol_gap_rel": 1e-5, "tol_feas": 1e-6, "max_iter": 60}

#: Synthesis formulations (see the module docstring and the chapter *Constraint LMI optimisation*).
FORMULATIONS = ("tracking-error", "block-diagonal", "as-printed")


@dataclass(frozen=True, eq=False)
class _Setup:
    """Everything a synthesis needs, checked and scaled (built by :func:`_prepare`)."""

    formulation: str
    gamma: float | None
    margin: float
    scaling: Scaling
    pairs: tuple
    families: tuple
    stacks: dict            # scaled (and transformed) A, B, E, C, F of the LMI model
    idx_c: np.ndarray       # states under X_c in ``stacks``
    idx_r: np.ndarray       # states under the separate block X_r (block-diagonal only)
    T: np.ndarray | None    # block-diagonal: [x - Pi x_r, x_r, x_I] = T x_bar (scaled)
    Ti: np.ndarray | None
    Pi: np.ndarray          # block-diagonal reference map (SI)
    regulator: object       # tracking-error: RegulatorSolution in scaled units
    regulator_si: object    # tracking-error: RegulatorSolution in SI
    scaled_aug: object      # tracking-error: the AugmentedTS in the scaled units
    solver: str


def _prepare(aug, region, gamma, minimise_gamma, margin, scaling, active_pairs, solver, hinf,
             reference_map, formulation="block-diagonal") -> _Setup:
    if not isinstance(aug, AugmentedTS):
        raise ValueError(f"aug must be an AugmentedTS (see wtmrc.mrc.augment), got {type(aug).__name__}")
    if not isinstance(region, DRegion):
        raise ValueError(f"region must be a DRegion, got {type(region).__name__}")
    if formulation not in FORMULATIONS:
        raise ValueError(f"formulation must be one of {', '.join(FORMULATIONS)}; got {formulation!r}")
    if reference_map is not None and formulation != "block-diagonal":
        raise ValueError(f"reference_map applies to the block-diagonal formulation only, not {formulation!r}")
    if gamma is not None:
        gamma = check_positive("gamma", gamma)
    margin = check_positive("margin", margin)
    if not isinstance(solver, str):
        raise ValueError(f"solver must be a solver name, got {solver!r}")
    import cvxpy as cp

    if solver.upper() not in cp.installed_solvers():
        raise ValueError(f"solver {solver!r} is not installed; installed: {cp.installed_solvers()}")
    scaling = Scaling.identity(aug) if scaling is None else scaling
    if not isinstance(scaling, Scaling):
        raise ValueError(f"scaling must be a Scaling, got {type(scaling).__name__}")
    scaling.check(aug)
    pairs = _check_pairs(active_pairs, aug.n_rules)
    families = list(region.families)
    if hinf and (gamma is not None or minimise_gamma):
        families.append("hinf")
    Pi = _reference_map(aug, reference_map)
    scaled = scaling.scale(aug)
    idx_c = aug.controllable_index
    names = [f"rule {r:g}" for r in aug.rules]
    T = Ti = reg = reg_si = saug = None
    if formulation != "as-printed":
        # (as printed, the LMIs act on the reference states too, which u cannot move: the
        # solver's verdict is the point, so nothing is refused before it)
        check_controllable(scaled["A"][:, idx_c][:, :, idx_c], scaled["B"][:, idx_c, :], names=names)
    if formulation == "block-diagonal":
        tx = scaling.state
        Pi_s = Pi * tx[aug.reference_index][None, :] / tx[aug.plant_index][:, None]
        stacks, T, Ti = _transform(aug, scaled, Pi_s)
        idx_r = aug.reference_index
    elif formulation == "as-printed":
        stacks, idx_c, idx_r = scaled, np.arange(aug.n_states), np.arange(0)
    else:
        from wtmrc.mrc import error_system, tracking_solution

        reg_si = tracking_solution(aug)
        saug = scaling.scaled_model(aug)
        reg = tracking_solution(saug)
        stacks = error_system(saug, reg)
        idx_c, idx_r = np.arange(aug.n_plant + aug.n_outputs), np.arange(0)
    return _Setup(formulation=formulation, gamma=gamma, margin=margin, scaling=scaling, pairs=pairs,
                  families=tuple(families), stacks=stacks, idx_c=idx_c, idx_r=idx_r, T=T, Ti=Ti, Pi=Pi,
                  regulator=reg, regulator_si=reg_si, scaled_aug=saug, solver=solver.upper())


def _problem(setup: _Setup, families=None, minimise_gamma: bool = False, input_ball=None,
             input_weights=None, fixed_rows=None, input_set=None) -> "_Problem":
    fam = setup.families if families is None else families
    return _Problem(setup.stacks, setup.idx_c, setup.idx_r, setup.pairs, fam, setup.margin, minimise_gamma,
                    input_ball, input_weights, fixed_rows, input_set)


def _input_set(aug: AugmentedTS, setup: _Setup, input_set) -> list | None:
    """Deviations (SI, on ``[x, x_I]``) the input bound must cover, in scaled coordinates."""
    if input_set is None:
        return None
    nc = aug.n_plant + aug.n_outputs
    tx = setup.scaling.state[aug.controllable_index]
    return [as_vector("input_set vector", d, length=nc) / tx for d in input_set]


def _fixed_rows(aug: AugmentedTS, setup: _Setup, fixed_feedback) -> dict | None:
    """Fixed feedback rows (SI, on ``[x, x_I]``) in the scaled coordinates of the LMI model."""
    if not fixed_feedback:
        return None
    if setup.formulation != "tracking-error":
        raise ValueError("fixed_feedback needs the tracking-error formulation (one X on [e, x_I])")
    nc = aug.n_plant + aug.n_outputs
    idx = aug.controllable_index
    tu, tx = setup.scaling.input, setup.scaling.state[idx]
    out = {}
    for k, rows in dict(fixed_feedback).items():
        if not (isinstance(k, (int, np.integer)) and 0 <= k < aug.n_inputs):
            raise ValueError(f"fixed_feedback keys must be input indices in [0, {aug.n_inputs}), got {k!r}")
        rows = np.asarray(rows, dtype=float)
        if rows.shape != (aug.n_rules, nc) or not np.all(np.isfinite(rows)):
            raise ValueError(f"fixed_feedback[{k}] must be a finite ({aug.n_rules}, {nc}) array, got shape {rows.shape}")
        out[int(k)] = rows * tx[None, :] / tu[k]          # K_s = T_u^-1 K T_x
    return out


def _gains_from_solution(aug, prob: _Problem, setup: _Setup):
    """``(K_bar in SI, K_w in SI, X_c, X, M)`` from the solved problem.

    ``X`` is the certificate of the H-infinity LMI in the scaled coordinates of
    the formulation's LMI model: the original ``[x, x_r, x_I]`` for the
    block-diagonal and as-printed formulations, ``[e, x_I]`` (``= X_c``) for the
    tracking-error formulation.
    """
    val = prob.values()
    Xc = val["Xc"]
    N, m = aug.n_rules, aug.n_inputs
    sc = setup.scaling
    if setup.formulation == "tracking-error":
        from wtmrc.mrc import tracking_gains

        M = np.stack(val["Mc"])
        K_c = np.stack([np.linalg.solve(Xc, val["Mc"][j].T).T for j in range(N)])
        K_bar_s, K_w_s = tracking_gains(setup.scaled_aug, setup.regulator, K_c)
        K_w = K_w_s * sc.input[:, None] / sc.disturbance[None, :]
        return sc.gain_to_si(K_bar_s), K_w, Xc, Xc, M
    idx_c, idx_r = setup.idx_c, setup.idx_r
    nb = aug.n_states
    Xt = np.zeros((nb, nb))
    Xt[np.ix_(idx_c, idx_c)] = Xc
    M = np.zeros((N, m, nb))
    Kt = np.zeros((N, m, nb))
    Xr = val["Xr"] if val["Xr"] is not None else np.eye(idx_r.size)
    Xt[np.ix_(idx_r, idx_r)] = Xr
    for j in range(N):
        M[j][:, idx_c] = val["Mc"][j]
        Kt[j][:, idx_c] = np.linalg.solve(Xc, val["Mc"][j].T).T
        if val["Mr"] is not None:
            M[j][:, idx_r] = val["Mr"][j]
            Kt[j][:, idx_r] = np.linalg.solve(Xr, val["Mr"][j].T).T
    if setup.T is not None:
        Ks = Kt @ setup.T[None]                     # u = -K~ x~ = -K~ T x
        X = setup.Ti @ Xt @ setup.Ti.T              # certificate in the original (scaled) coordinates
    else:
        Ks, X = Kt, Xt
    if setup.formulation == "as-printed":
        Xc = Xt[np.ix_(aug.controllable_index, aug.controllable_index)]
    K_w = np.zeros((N, m, aug.n_disturbances))
    return sc.gain_to_si(Ks), K_w, Xc, _sym(X), M


def _culprit(prob: _Problem, solver: str, options) -> str | None:
    """Constraint families whose removal alone makes the problem solvable (``optimal``).

    Returns them comma-separated, or ``None`` if no single family is to blame
    (none of the re-solves succeeds, or every one does, as happens when a
    minimisation ends "inaccurate" at the edge of feasibility).
    """
    if len(prob.families) < 2:
        return prob.families[0] if prob.families else None
    found = []
    for fam in prob.families:
        rest = [f for f in prob.families if f != fam]
        if prob.mu2 is not None:
            prob.mu2_cap.value, prob.mu2_weight.value = 1e6, 0.0     # feasibility only
        status, _, _ = prob.solve(prob.make(rest), solver, **options)
        if status == "optimal":
            found.append(fam)
    if not found or len(found) == len(prob.families):
        return None
    return ",".join(found)


def _make_gains(aug, prob, setup: _Setup, region, gamma_out, status, solve_s, compile_s):
    K, K_w, Xc, X, M = _gains_from_solution(aug, prob, setup)
    return PDCGains(
        K=K, X_c=Xc, X=X, M=M, scaling=setup.scaling, reference_map=setup.Pi,
        region=region, gamma=gamma_out, minimised=prob.gsq_var is not None,
        families=setup.families, active_pairs=setup.pairs, margin=setup.margin,
        status=status, solver=setup.solver, solve_seconds=solve_s, compile_seconds=compile_s,
        rules=np.array(aug.rules), formulation=setup.formulation, K_w=K_w, regulator=setup.regulator_si,
    )


def synthesize(
    aug: AugmentedTS,
    region: DRegion,
    gamma: float | None = None,
    *,
    minimise_gamma: bool = False,
    margin: float = 1e-6,
    scaling: Scaling | None = None,
    active_pairs=None,
    reference_map=None,
    formulation: str = "tracking-error",
    input_ball: float | None = None,
    input_weights=None,
    fixed_feedback=None,
    input_set=None,
    solver: str = "CLARABEL",
    hinf: bool = True,
    check: bool = True,
    find_culprit: bool = True,
    solver_options: dict | None = None,
) -> PDCGains:
    """Synthesise PDC gains ``K_bar_j`` for the augmented TS model.

    Parameters
    ----------
    aug : AugmentedTS
    region : DRegion
        Imposed on the controllable part (plant plus integrator) of every
        active pair ``A_bar_i - B_bar_i K_bar_j``.
    gamma : float, optional
        H-infinity bound from ``w`` to ``epsilon`` (scaled units) to impose.
        ``None`` (and ``minimise_gamma=False``) imposes the D-region only; the
        reference gains ``K_xr`` are then zero (nothing determines them).
    minimise_gamma : bool
        Minimise ``gamma**2`` instead of imposing ``gamma``.
    margin : float
        Strictness margin: every LMI ``F < 0`` is imposed as ``F <= -margin I``
        (``X > 0`` as ``X >= margin I``; without the H-infinity LMI ``X_c >= I``).
    scaling : Scaling, optional
        Units of the synthesis (default SI). Gains are returned in SI.
    active_pairs : sequence of (i, j) or "all", optional
        Default: neighbouring rules (triangular memberships on one premise).
    formulation : {"tracking-error", "block-diagonal", "as-printed"}
        Where the Lyapunov matrix lives (see the module docstring):
        ``"tracking-error"`` (default): one ``X`` on ``[e, x_I]``,
        ``e = x - Pi x_r`` from the regulator equations
        (:func:`wtmrc.mrc.tracking_solution`), shared by the D-region and the
        H-infinity LMI of the tracking-error system
        (:func:`wtmrc.mrc.error_system`); ``"block-diagonal"``: the first
        reproduction's ``X = blkdiag(X_c, X_r)`` on ``[x, x_I | x_r]``;
        ``"as-printed"``: the paper's LMIs literally, one ``X`` on the whole
        augmented state (infeasible whenever a reference pole lies outside the
        region, since ``u`` cannot move it: the solver's verdict is reported
        as a :class:`~wtmrc.exceptions.SynthesisError`).
    input_ball : float, optional
        Pick the feasible gains of least size: minimise ``mu`` subject to
        ``[[X_c, M_j^T], [M_j, mu^2 I]] >= 0`` for every rule and ``X_c >= input_ball^2 I``
        (the constraint on the control input of Tanaka and Wang, 2001, ch. 3:
        ``|K_j xi| <= mu`` on the ellipsoid ``xi^T X_c^-1 xi <= 1``, which contains the
        ball of radius ``input_ball`` in the scaled units). Without it, a fixed
        ``gamma`` leaves the gains wherever the solver's interior point lands.
    reference_map : None, "output", "steady_state" or (n, l) array
        Block-diagonal formulation only.
        ``Pi`` of the synthesis coordinates ``[x - Pi x_r, x_r, x_I]`` in
        which the Lyapunov matrix is ``blkdiag(X_c, X_r)``. ``None`` (``Pi = 0``)
        is the plain block-diagonal formulation; it implies
        ``gamma > ||C_r (sI - A_r)^-1 E_r||_inf`` (1 for a unit-gain
        reference). ``"output"`` uses ``C Pi = C_r`` (least norm),
        ``"steady_state"`` the constant-reference regulator equations of the
        mean submodel. The D-region LMIs are not affected (the change of
        coordinates keeps the diagonal blocks of the closed loop).
    solver : str
        cvxpy solver name (default Clarabel; SCS is a fallback whose result
        must pass :func:`verify`).
    hinf : bool
        ``False`` drops the H-infinity LMI even if ``gamma`` is given.
    check : bool
        Run :func:`verify` on the result and raise if it fails.
    find_culprit : bool
        On failure, re-solve without each constraint family to name the
        culprit (costs one solve per family).
    solver_options : dict, optional
        Passed to ``problem.solve``.

    Returns
    -------
    PDCGains

    Raises
    ------
    ValueError
        Bad input, or a submodel of plant plus integrator is not controllable
        (checked before solving).
    SynthesisError
        The solver did not return ``optimal`` (infeasible, inaccurate, solver
        error: all treated as "no result"), or the solution failed the numpy
        verification; ``status`` and ``culprit`` say which.
    """
    setup = _prepare(aug, region, gamma, minimise_gamma, margin, scaling, active_pairs, solver, hinf,
                     reference_map, formulation)
    families = setup.families
    options = dict(solver_options or {})
    if input_ball is not None:
        input_ball = check_positive("input_ball", input_ball)
        if minimise_gamma:
            raise ValueError("minimise_gamma and input_ball are two objectives; choose one")
    if input_weights is not None:
        input_weights = as_vector("input_weights", input_weights, length=aug.n_inputs)
        if np.any(input_weights < 0) or not np.any(input_weights > 0):
            raise ValueError(f"input_weights must be >= 0 and not all 0, got {input_weights}")
    prob = _problem(setup, families, minimise_gamma and "hinf" in families, input_ball, input_weights,
                    _fixed_rows(aug, setup, fixed_feedback), _input_set(aug, setup, input_set))
    prob.set(region, setup.gamma)
    if input_ball is not None:
        # stage 1: the least input bound (to a loose tolerance: it lies on the edge of the
        # feasible set, where the solver's status is often "inaccurate")
        stage1 = dict(INPUT_BOUND_STAGE1_OPTIONS) if setup.solver == "CLARABEL" else {}
        stage1.update(options)
        status, solve_s, compile_s = prob.solve(prob.problem, setup.solver, **stage1)
        if status in ("optimal", "optimal_inaccurate") and prob.mu2.value is not None:
            # stage 2: back off by INPUT_BOUND_BACKOFF and solve the feasibility problem strictly
            # inside; only its status counts
            prob.mu2_cap.value = float(prob.mu2.value) * INPUT_BOUND_BACKOFF
            prob.mu2_weight.value = 0.0
            status, s2, c2 = prob.solve(prob.problem, setup.solver, **options)
            solve_s, compile_s = solve_s + s2, compile_s + c2
    else:
        status, solve_s, compile_s = prob.solve(prob.problem, setup.solver, **options)
    if status != "optimal":
        culprit = _culprit(prob, setup.solver, options) if find_culprit else None
        raise SynthesisError(
            f"LMI synthesis did not succeed: solver status {status!r}"
            + (f"; feasible without: {culprit}" if culprit else ""),
            status=status, culprit=culprit,
        )
    prob.check_symmetric()
    if "hinf" in families:
        gamma_out = math.sqrt(prob.values()["gsq"]) if prob.gsq_var is not None else setup.gamma
    else:
        gamma_out = None
    gains = _make_gains(aug, prob, setup, region, gamma_out, status, solve_s, compile_s)
    if check:
        ver = verify(aug, gains)
        if not ver.passed:
            bad = ver.failures()
            fam = getattr(bad[0], "family", "eigenvalues")
            raise SynthesisError(
                f"solver reported {status!r} but the numpy verification failed "
                f"({len(bad)} failing rows, first: {bad[0]})",
                status="unverified", culprit=fam,
            )
    return gains


def minimal_gamma(
    aug: AugmentedTS,
    region: DRegion,
    *,
    rtol: float = 1e-3,
    gamma_max: float = 1e3,
    margin: float = 1e-6,
    scaling: Scaling | None = None,
    active_pairs=None,
    reference_map=None,
    formulation: str = "tracking-error",
    solver: str = "CLARABEL",
) -> tuple[float, PDCGains]:
    """Smallest ``gamma`` that holds *and passes verification*, by bisection.

    The problem is compiled once; ``gamma**2`` is a ``cp.Parameter``. A
    bisection step counts as feasible only if the status is ``optimal`` and
    :func:`verify` passes; anything else (infeasible, inaccurate, solver
    error) counts as "does not hold". Returns ``(gamma, gains at gamma)``
    with ``gamma`` within ``rtol`` (relative) of the smallest that holds.
    """
    rtol = check_in_range("rtol", rtol, 0.0, 1.0, low_open=True, high_open=True)
    gamma_max = check_positive("gamma_max", gamma_max)
    setup = _prepare(aug, region, gamma_max, False, margin, scaling, active_pairs, solver, True,
                     reference_map, formulation)
    prob = _problem(setup)

    def attempt(g):
        prob.set(region, g)
        status, s, c = prob.solve(prob.problem, setup.solver)
        if status != "optimal":
            return None
        gains = _make_gains(aug, prob, setup, region, g, status, s, c)
        return gains if verify(aug, gains).passed else None

    best = attempt(gamma_max)
    if best is None:
        raise SynthesisError(f"no verified solution even at gamma = {gamma_max:g}",
                             status="infeasible", culprit=None)
    lo, hi = 0.0, gamma_max
    while hi > 1e-6:
        res = attempt(hi / 4.0)
        if res is None:
            lo = hi / 4.0
            break
        best, hi = res, hi / 4.0
    while hi - lo > rtol * hi:
        mid = 0.5 * (lo + hi)
        res = attempt(mid)
        if res is None:
            lo = mid
        else:
            best, hi = res, mid
    return hi, best


# =============================================================================
# Verification
# =============================================================================
def verify(
    aug: AugmentedTS,
    gains,
    region: DRegion | None = None,
    gamma: float | None = None,
    *,
    X_c=None,
    X=None,
    families: Sequence[str] | None = None,
    active_pairs=None,
    scaling: Scaling | None = None,
    relaxation: str = "pairs",
    tol: float = 0.0,
) -> Verification:
    """Check gains and certificates in numpy, independently of the solver.

    For every active pair ``(i, j)``, in the scaled coordinates of
    ``gains.scaling``:

    * ``X_c > 0`` (and ``X > 0`` with the H-infinity LMI);
    * each D-region LMI with ``Z_c = (A_c,i - B_c,i K_c,j) X_c`` on the
      controllable part ``[x, x_I]``;
    * the paper's H-infinity LMI on the whole augmented model with ``X``
      and ``gamma`` (when ``gamma`` is given or ``gains.gamma`` is set);
    * the eigenvalues of the controllable part of ``A_bar_i - B_bar_i K_bar_j``
      against the region (reference poles listed separately, not counted).

    An LMI ``F < 0`` passes iff its largest eigenvalue is ``< -tol`` (default:
    strictly negative); an eigenvalue passes iff every region slack is
    ``> tol`` (strictly inside for ``tol = 0``).

    Parameters
    ----------
    aug : AugmentedTS
    gains : PDCGains
        Or any object with ``K``, ``X_c``, ``X``, ``scaling``, ``region``,
        ``gamma``, ``families``, ``active_pairs``.
    region, gamma, X_c, X, families, active_pairs, scaling : optional overrides.
    relaxation : {"pairs", "symmetric"}
        How the region LMIs are grouped (see :func:`analyse`); the H-infinity
        LMI and the eigenvalues are always checked per pair.
    tol : float
        Required margin (``>= 0``).
    """
    t0 = time.perf_counter()
    region = gains.region if region is None else region
    if not isinstance(region, DRegion):
        raise ValueError(f"region must be a DRegion, got {type(region).__name__}")
    fam_given = tuple(gains.families) if families is None else tuple(families)
    if gamma is None and "hinf" in fam_given:
        gamma = gains.gamma
    if gamma is not None:
        gamma = check_positive("gamma", gamma)
    tol = check_positive("tol", tol, allow_zero=True)
    scaling = gains.scaling if scaling is None else scaling
    scaling.check(aug)
    formulation = getattr(gains, "formulation", "block-diagonal")
    if formulation not in FORMULATIONS:
        raise ValueError(f"gains.formulation must be one of {', '.join(FORMULATIONS)}; got {formulation!r}")
    idx_c, idx_r = aug.controllable_index, aug.reference_index
    if formulation == "as-printed":
        # the paper's LMIs literally: the region on the whole augmented state, one X
        idx_c, idx_r = np.arange(aug.n_states), np.arange(0)
    nc = idx_c.size
    Xc = np.asarray((gains.X if formulation == "as-printed" else gains.X_c) if X_c is None else X_c,
                    dtype=float)
    if Xc.shape != (nc, nc):
        raise ValueError(f"X_c must have shape {(nc, nc)}, got {Xc.shape}")
    K = np.asarray(gains.K, dtype=float)
    if K.shape != (aug.n_rules, aug.n_inputs, aug.n_states):
        raise ValueError(
            f"K must have shape {(aug.n_rules, aug.n_inputs, aug.n_states)}, got {K.shape}")
    pairs = _check_pairs(gains.active_pairs if active_pairs is None else active_pairs, aug.n_rules)
    families = [f for f in fam_given if f in region.families or f == "hinf"]
    if gamma is None:
        families = [f for f in families if f != "hinf"]
    hinf_model = None
    if "hinf" in families:
        X = np.asarray(gains.X if X is None else X, dtype=float)
        if formulation == "tracking-error":
            from wtmrc.mrc import error_system, tracking_solution

            saug = scaling.scaled_model(aug)
            hinf_model = error_system(saug, tracking_solution(saug))
            want = (nc, nc)
        else:
            want = (aug.n_states, aug.n_states)
        if X.shape != want:
            raise ValueError(f"X must have shape {want}, got {X.shape}")

    sc = scaling.scale(aug)
    Ks = scaling.gain_to_scaled(K)
    rows: list[LMIRow] = []

    def add(fam, i, j, F):
        ext = float(np.linalg.eigvalsh(_sym(F))[-1])
        rows.append(LMIRow(fam, i, j, ext, -ext, ext < -tol))

    add("X_c > 0", None, None, -Xc)
    if "hinf" in families:
        add("X > 0", None, None, -X)
    s, c = math.sin(region.theta), math.cos(region.theta)
    eig_rows: list[EigenRow] = []
    p, q = aug.n_disturbances, aug.n_outputs
    for block in _analysis_blocks(pairs, relaxation):
        Acl_c = sum((sc["A"][i] - sc["B"][i] @ Ks[j])[np.ix_(idx_c, idx_c)] for (i, j) in block) / len(block)
        i, j = block[0]
        Zc = Acl_c @ Xc
        S = Zc + Zc.T
        if "alpha_min" in families:
            add("alpha_min", i, j, S + 2 * region.alpha_min * Xc)
        if "alpha_max" in families:
            add("alpha_max", i, j, -S - 2 * region.alpha_max * Xc)
        if "cone" in families:
            U = c * (Zc - Zc.T)
            add("cone", i, j, np.block([[s * S, U], [U.T, s * S]]))
    for (i, j) in pairs:
        Acl = sc["A"][i] - sc["B"][i] @ Ks[j]
        Acl_c = Acl[np.ix_(idx_c, idx_c)]
        if "hinf" in families:
            if hinf_model is not None:
                # tracking-error system xi = [e, x_I]: same closed-loop block, its own E and C
                hm = hinf_model
                A_h, E_h, C_h, F_h = Acl_c, hm["E"][i], hm["C"][i], hm["F"][i]
            else:
                A_h, E_h, C_h, F_h = Acl, sc["E"][i], sc["C"][i], sc["F"][i]
            Z = A_h @ X
            XCt = X @ C_h.T
            add("hinf", i, j, np.block([
                [Z + Z.T, E_h, XCt],
                [E_h.T, -gamma**2 * np.eye(p), F_h.T],
                [XCt.T, F_h, -np.eye(q)],
            ]))
        ev = np.linalg.eigvals(Acl_c)
        slack = {k: float(np.min(v)) for k, v in region.slack(ev).items()}
        eig_rows.append(EigenRow(i, j, np.sort_complex(ev), slack, all(v > tol for v in slack.values())))
    ref = aug.reference.poles
    passed = all(r.passed for r in rows) and all(r.passed for r in eig_rows)
    return Verification(
        passed=passed, lmi_rows=tuple(rows), eigen_rows=tuple(eig_rows),
        reference_poles=ref, reference_in_region=region.contains(ref), region=region,
        gamma=gamma if "hinf" in families else None, seconds=time.perf_counter() - t0,
    )


# =============================================================================
# Analysis with fixed gains
# =============================================================================
@dataclass(frozen=True, eq=False)
class AnalysisResult:
    """Outcome of :func:`analyse`: is there one ``X_c`` for all active pairs?

    ``feasible`` is true only if the solver returned ``optimal`` *and* the
    numpy check of every analysis LMI passed.
    """

    feasible: bool
    status: str
    X_c: np.ndarray | None
    families: tuple[str, ...]
    relaxation: str
    region: DRegion
    verification: Verification | None
    solve_seconds: float

    def worst_margins(self) -> dict[str, float]:
        return {} if self.verification is None else self.verification.worst_margins()


@dataclass(frozen=True, eq=False)
class _FixedGains:
    K: np.ndarray
    X_c: np.ndarray
    X: np.ndarray
    scaling: Scaling
    region: DRegion
    gamma: float | None
    families: tuple[str, ...]
    active_pairs: tuple


def _analysis_blocks(pairs, relaxation: str):
    """Groups of pairs whose closed-loop matrices are averaged in one LMI."""
    if relaxation == "pairs":
        return [((i, j),) for (i, j) in pairs]
    if relaxation == "symmetric":
        blocks, seen = [], set()
        for (i, j) in pairs:
            if (i, j) in seen:
                continue
            if i == j:
                blocks.append(((i, i),))
                seen.add((i, i))
            else:
                if (j, i) not in pairs:
                    raise ValueError(f"relaxation='symmetric' needs ({j}, {i}) with ({i}, {j})")
                blocks.append(((i, j), (j, i)))
                seen.update({(i, j), (j, i)})
        return blocks
    raise ValueError(f"relaxation must be 'pairs' or 'symmetric', got {relaxation!r}")


def analyse(
    aug: AugmentedTS,
    K,
    region: DRegion,
    *,
    families: Sequence[str] = ("alpha_min", "cone"),
    relaxation: str = "pairs",
    active_pairs=None,
    scaling: Scaling | None = None,
    margin: float = 1e-6,
    solver: str = "CLARABEL",
) -> AnalysisResult:
    """Analysis LMI with the gains fixed: find one ``X_c >= I`` such that the
    chosen region LMIs hold for the controllable part of the closed loop.

    This is the certificate for gains that did not come out of one LMI
    problem (the combined controller ``K_MT``).

    Parameters
    ----------
    relaxation : {"pairs", "symmetric"}
        ``"pairs"``: one LMI per active pair ``G_ij = A_c,i - B_c,i K_c,j``
        (the paper's "for all i, j with h_i h_j != 0"). ``"symmetric"``: one
        LMI for each ``G_ii`` and one for each ``(G_ij + G_ji)/2``, i < j
        (Tanaka and Wang's relaxation). Both are sufficient for the blended
        closed loop ``sum h_i h_j G_ij = sum h_i^2 G_ii + sum_{i<j} h_i h_j (G_ij + G_ji)``;
        the second is less conservative.

    With ``"alpha_min"`` the result proves the decay rate ``alpha_min`` of the
    controllable part for time-varying memberships; with ``"cone"`` that every
    frozen blended closed loop has damping ``>= cos(theta)``. An infeasible
    (or inaccurate) result is reported, not raised.
    """
    if not isinstance(region, DRegion):
        raise ValueError(f"region must be a DRegion, got {type(region).__name__}")
    margin = check_positive("margin", margin)
    families = tuple(families)
    for f in families:
        if f not in ("alpha_min", "alpha_max", "cone"):
            raise ValueError(f"families must be among alpha_min, alpha_max, cone; got {f!r}")
    families = tuple(f for f in families if f in region.families)
    K = np.asarray(K, dtype=float)
    if K.shape != (aug.n_rules, aug.n_inputs, aug.n_states):
        raise ValueError(f"K must have shape {(aug.n_rules, aug.n_inputs, aug.n_states)}, got {K.shape}")
    scaling = Scaling.identity(aug) if scaling is None else scaling
    scaling.check(aug)
    pairs = _check_pairs(active_pairs, aug.n_rules)
    blocks = _analysis_blocks(pairs, relaxation)
    import cvxpy as cp
    import scipy.sparse as sp

    sc = scaling.scale(aug)
    Ks = scaling.gain_to_scaled(K)
    idx_c = aug.controllable_index
    nc = idx_c.size
    D = _svec_basis(nc)
    x = cp.Variable(D.shape[1], name="X_c")
    Xb = (np.eye(D.shape[1]) @ D.T).reshape(-1, nc, nc)        # basis matrices of X_c
    cons = [cp.reshape(D @ x, (nc, nc), order="C") >> np.eye(nc)]
    s, c = math.sin(region.theta), math.cos(region.theta)

    def lmi(values, k):
        # values: (nbasis, k, k), linear in x -> exact coefficient matrix
        G = sp.csr_matrix(values.reshape(values.shape[0], -1).T)
        return cp.reshape(G @ x, (k, k), order="C") << -margin * np.eye(k)

    for block in blocks:
        Acl = sum((sc["A"][i] - sc["B"][i] @ Ks[j])[np.ix_(idx_c, idx_c)] for (i, j) in block) / len(block)
        Z = Acl[None] @ Xb
        S = Z + np.swapaxes(Z, 1, 2)
        if "alpha_min" in families:
            cons.append(lmi(S + 2 * region.alpha_min * Xb, nc))
        if "alpha_max" in families:
            cons.append(lmi(-S - 2 * region.alpha_max * Xb, nc))
        if "cone" in families:
            W = c * (Z - np.swapaxes(Z, 1, 2))
            F = np.concatenate([np.concatenate([s * S, W], axis=2),
                                np.concatenate([np.swapaxes(W, 1, 2), s * S], axis=2)], axis=1)
            cons.append(lmi(F, 2 * nc))
    prob = cp.Problem(cp.Minimize(0), cons)
    status = _solve(prob, solver)
    stats = prob.solver_stats
    solve_s = float(stats.solve_time) if (stats is not None and stats.solve_time is not None) else math.nan
    if status != "optimal":
        return AnalysisResult(False, status, None, families, relaxation, region, None, solve_s)
    Xc_val = _sym((D @ x.value).reshape(nc, nc))
    holder = _FixedGains(K=K, X_c=Xc_val, X=np.eye(aug.n_states), scaling=scaling, region=region,
                         gamma=None, families=families, active_pairs=pairs)
    ver = verify(aug, holder, region, families=families, relaxation=relaxation)
    lmi_ok = all(r.passed for r in ver.lmi_rows)
    return AnalysisResult(lmi_ok, status, Xc_val, families, relaxation, region, ver, solve_s)
