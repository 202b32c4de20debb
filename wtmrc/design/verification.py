"""Checks of LMI results in numpy, independent of the solver, and analysis with gains fixed.

* :func:`~wtmrc.design.verify` recomputes every LMI of a synthesis (or of any gains with
  certificates) and every closed-loop eigenvalue of every active pair, with its
  sign and margin: :class:`~wtmrc.design.Verification` (:class:`~wtmrc.design.LMIRow`,
  :class:`~wtmrc.design.EigenRow`). Nothing the solver says is trusted.
* :func:`~wtmrc.design.analyse` searches one Lyapunov matrix ``X_c`` for gains fixed in
  advance (one LMI per pair, or Tanaka and Wang's relaxation ``G_ii``,
  ``(G_ij + G_ji)/2``): :class:`~wtmrc.design.AnalysisResult`, the certificate of gains that
  did not come out of one LMI problem (the combined controller ``K_MT``).
* :func:`~wtmrc.design.hinf_norm` (Hamiltonian bisection) and :func:`~wtmrc.design.check_controllable`
  (PBH test) are the plain linear-systems checks around them.

The public names are documented with :mod:`wtmrc.design`, which re-exports them.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from wtmrc._validation import check_positive
from wtmrc.design._lmi_tools import (
    FORMULATIONS,
    check_pairs,
    solve,
    solver_seconds,
    svec_basis,
    sym,
)
from wtmrc.design.limits import SolveBudget
from wtmrc.design.mrc import AugmentedTS, error_system, tracking_solution
from wtmrc.design.region import DRegion
from wtmrc.design.scaling import Scaling

__all__ = [
    "AnalysisResult",
    "EigenRow",
    "FixedGains",
    "LMIRow",
    "Verification",
    "analyse",
    "check_controllable",
    "hinf_norm",
    "verify",
]


# =============================================================================
# Linear-systems checks
# =============================================================================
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


# =============================================================================
# Results of a verification
# =============================================================================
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
# Verification
# =============================================================================
def _region_lmis(add, sc, Ks, Xc, idx_c, region: DRegion, families, blocks) -> None:
    """``add`` the D-region LMIs of every block of pairs (closed loops of a block averaged)."""
    s, c = math.sin(region.theta), math.cos(region.theta)
    for block in blocks:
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


def _hinf_lmi(Acl, Acl_c, X, gamma: float, sc, hinf_model, i: int) -> np.ndarray:
    """The H-infinity LMI of pair ``(i, j)`` with closed loop ``Acl`` (controllable block ``Acl_c``)."""
    if hinf_model is not None:
        # tracking-error system xi = [e, x_I]: same closed-loop block, its own E and C
        A_h, E_h, C_h, F_h = Acl_c, hinf_model["E"][i], hinf_model["C"][i], hinf_model["F"][i]
    else:
        A_h, E_h, C_h, F_h = Acl, sc["E"][i], sc["C"][i], sc["F"][i]
    p, q = E_h.shape[1], C_h.shape[0]
    Z = A_h @ X
    XCt = X @ C_h.T
    return np.block([
        [Z + Z.T, E_h, XCt],
        [E_h.T, -gamma**2 * np.eye(p), F_h.T],
        [XCt.T, F_h, -np.eye(q)],
    ])


def _checked_gains(aug: AugmentedTS, gains, X_c):
    """``(formulation, idx_c, X_c, K)`` of ``gains`` for :func:`verify`, their shapes checked against ``aug``.

    ``idx_c`` are the states the region LMIs constrain: the controllable part, or for the paper's
    LMIs as printed the whole augmented state (one ``X``)."""
    formulation = getattr(gains, "formulation", "block-diagonal")
    if formulation not in FORMULATIONS:
        raise ValueError(f"gains.formulation must be one of {', '.join(FORMULATIONS)}; got {formulation!r}")
    idx_c = np.arange(aug.n_states) if formulation == "as-printed" else aug.controllable_index
    nc = idx_c.size
    Xc = np.asarray((gains.X if formulation == "as-printed" else gains.X_c) if X_c is None else X_c,
                    dtype=float)
    if Xc.shape != (nc, nc):
        raise ValueError(f"X_c must have shape {(nc, nc)}, got {Xc.shape}")
    K = np.asarray(gains.K, dtype=float)
    if K.shape != (aug.n_rules, aug.n_inputs, aug.n_states):
        raise ValueError(
            f"K must have shape {(aug.n_rules, aug.n_inputs, aug.n_states)}, got {K.shape}")
    return formulation, idx_c, Xc, K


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
        raise TypeError(f"region must be a DRegion, got {type(region).__name__}")
    fam_given = tuple(gains.families) if families is None else tuple(families)
    if gamma is None and "hinf" in fam_given:
        gamma = gains.gamma
    if gamma is not None:
        gamma = check_positive("gamma", gamma)
    tol = check_positive("tol", tol, allow_zero=True)
    scaling = gains.scaling if scaling is None else scaling
    scaling.check(aug)
    formulation, idx_c, Xc, K = _checked_gains(aug, gains, X_c)
    nc = idx_c.size
    pairs = check_pairs(gains.active_pairs if active_pairs is None else active_pairs, aug.n_rules)
    families = [f for f in fam_given if f in region.families or f == "hinf"]
    if gamma is None:
        families = [f for f in families if f != "hinf"]
    hinf_model = None
    if "hinf" in families:
        X = np.asarray(gains.X if X is None else X, dtype=float)
        if formulation == "tracking-error":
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
        ext = float(np.linalg.eigvalsh(sym(F))[-1])
        rows.append(LMIRow(fam, i, j, ext, -ext, ext < -tol))

    add("X_c > 0", None, None, -Xc)
    if "hinf" in families:
        add("X > 0", None, None, -X)
    _region_lmis(add, sc, Ks, Xc, idx_c, region, families, _analysis_blocks(pairs, relaxation))
    eig_rows: list[EigenRow] = []
    for (i, j) in pairs:
        Acl = sc["A"][i] - sc["B"][i] @ Ks[j]
        Acl_c = Acl[np.ix_(idx_c, idx_c)]
        if "hinf" in families:
            add("hinf", i, j, _hinf_lmi(Acl, Acl_c, X, gamma, sc, hinf_model, i))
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
class FixedGains:
    """Gains fixed before a check, in the form :func:`verify` reads a synthesis result.

    What :func:`analyse` and :func:`wtmrc.design.combine` hand to :func:`verify` for a
    feedback ``K`` that no synthesis of this package produced (``K_MT``): the gains, the
    Lyapunov matrices found or assumed, the scaling, the region, the bound and the
    constraint families to check.
    """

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
    budget: SolveBudget | None = None,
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
    (or inaccurate) result is reported, not raised; so is a solve stopped by
    ``budget``'s time limit or deadline (status :data:`wtmrc.design.TIME_LIMIT`),
    which says nothing about feasibility. ``budget`` (default ``SolveBudget()``)
    bounds the solve as for :func:`wtmrc.design.synthesize`.
    """
    if not isinstance(region, DRegion):
        raise TypeError(f"region must be a DRegion, got {type(region).__name__}")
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
    pairs = check_pairs(active_pairs, aug.n_rules)
    blocks = _analysis_blocks(pairs, relaxation)
    import cvxpy as cp
    import scipy.sparse as sp

    sc = scaling.scale(aug)
    Ks = scaling.gain_to_scaled(K)
    idx_c = aug.controllable_index
    nc = idx_c.size
    D = svec_basis(nc)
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
    out = solve(prob, solver, budget, "analysis LMI")
    status = out.status
    solve_s = solver_seconds(prob) if out.seconds > 0 else 0.0
    if status != "optimal":
        return AnalysisResult(False, status, None, families, relaxation, region, None, solve_s)
    Xc_val = sym((D @ x.value).reshape(nc, nc))
    holder = FixedGains(K=K, X_c=Xc_val, X=np.eye(aug.n_states), scaling=scaling, region=region,
                         gamma=None, families=families, active_pairs=pairs)
    ver = verify(aug, holder, region, families=families, relaxation=relaxation)
    lmi_ok = all(r.passed for r in ver.lmi_rows)
    return AnalysisResult(lmi_ok, status, Xc_val, families, relaxation, region, ver, solve_s)
