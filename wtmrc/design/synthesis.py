"""Constrained LMI synthesis of the MRC PDC controller: :func:`~wtmrc.design.synthesize`, :func:`~wtmrc.design.minimal_gamma`.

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
  scaling used, see :class:`~wtmrc.design.Scaling`).

:func:`wtmrc.design.analyse` checks gains fixed in advance (one LMI per pair, or Tanaka
and Wang's relaxation ``G_ii``, ``(G_ij + G_ji)/2``).

Nothing here trusts the solver: every result passes :func:`wtmrc.design.verify`,
which recomputes every LMI and every closed-loop eigenvalue in numpy from the returned gains.

How the problem is built
------------------------
``_prepare`` checks the input and builds a ``_Setup`` (formulation, scaling,
pairs, families and the ``_LMIModel``: the scaled, transformed stacks the LMIs are
written on, with the index sets of the Lyapunov blocks). ``_Problem`` turns a set-up into
one compiled cvxpy problem (its constructor calls one method per part: parameters,
decision vector, unit points, constraints not tied to a pair, then the LMIs of each pair);
``_gains_from_solution`` turns its ``_Solution`` back into SI gains.

The public names are documented with :mod:`wtmrc.design`, which re-exports them.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, fields, replace
from functools import cached_property
from typing import Mapping

import numpy as np

from wtmrc._validation import as_matrix, as_vector, check_in_range, check_positive
from wtmrc.design._lmi_tools import (
    FORMULATIONS,
    check_pairs,
    solve,
    solver_seconds,
    svec_basis,
    sym,
)
from wtmrc.design.limits import TIME_LIMIT, SolveBudget, check_lmi_solver
from wtmrc.design.mrc import (
    AugmentedTS,
    error_system,
    tracking_gains,
    tracking_solution,
)
from wtmrc.design.pdc import PDCLaw
from wtmrc.design.region import DRegion
from wtmrc.design.scaling import Scaling
from wtmrc.design.verification import check_controllable, verify
from wtmrc.exceptions import SynthesisError

__all__ = ["FAMILIES", "FORMULATIONS", "INPUT_BOUND_BACKOFF", "PDCGains", "SynthesisOptions", "minimal_gamma",
           "synthesize"]

#: Constraint families of the synthesis, in the order they are reported.
FAMILIES = ("alpha_min", "alpha_max", "cone", "hinf")

#: With ``input_ball``: the least input bound ``mu**2`` found is relaxed by this factor and the
#: synthesis re-solved as a feasibility problem strictly inside (see :func:`synthesize`).
INPUT_BOUND_BACKOFF = 1.2
#: Clarabel settings of that first stage (an estimate of the least bound is all it gives).
INPUT_BOUND_STAGE1_OPTIONS = {"tol_gap_abs": 1e-5, "tol_gap_rel": 1e-5, "tol_feas": 1e-6, "max_iter": 60}


# =============================================================================
# Result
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
        (:func:`wtmrc.design.tracking_gains`), SI; zeros otherwise.
    regulator : wtmrc.design.RegulatorSolution or None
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
        """``sum_j h_j K_bar_j`` for membership weights ``h`` (N,) (:meth:`wtmrc.design.PDCLaw.gain`)."""

        return PDCLaw(self.rules, self.K).gain(weights)


# =============================================================================
# The LMI model and the set-up of a synthesis
# =============================================================================
@dataclass(frozen=True, eq=False)
class _LMIModel:
    """The stacks the LMIs are written on, and where the Lyapunov blocks sit.

    ``A, B, E, C, F`` are the scaled (and, for the block-diagonal formulation,
    transformed) stacks, one matrix per rule; ``X_c`` acts on the states
    ``idx_c``, the separate block ``X_r`` (block-diagonal formulation only) on
    ``idx_r``.
    """

    A: np.ndarray
    B: np.ndarray
    E: np.ndarray
    C: np.ndarray
    F: np.ndarray
    idx_c: np.ndarray
    idx_r: np.ndarray

    @classmethod
    def from_stacks(cls, stacks: Mapping[str, np.ndarray], idx_c, idx_r) -> "_LMIModel":
        """From the ``{"A", "B", "E", "C", "F"}`` stacks of :meth:`Scaling.scale` or
        :func:`wtmrc.design.error_system`."""
        return cls(*(stacks[k] for k in "ABECF"), idx_c=np.asarray(idx_c, dtype=int),
                   idx_r=np.asarray(idx_r, dtype=int))

    @cached_property
    def Ac(self) -> np.ndarray:
        return self.A[:, self.idx_c][:, :, self.idx_c]

    @cached_property
    def Acr(self) -> np.ndarray:
        """Coupling ``x_r -> x_c`` (``C_r`` into ``x_I``, ...)."""
        return self.A[:, self.idx_c][:, :, self.idx_r]

    @cached_property
    def Ar(self) -> np.ndarray:
        return self.A[:, self.idx_r][:, :, self.idx_r]

    @cached_property
    def Bc(self) -> np.ndarray:
        return self.B[:, self.idx_c, :]

    @cached_property
    def Ec(self) -> np.ndarray:
        return self.E[:, self.idx_c, :]

    @cached_property
    def Er(self) -> np.ndarray:
        return self.E[:, self.idx_r, :]

    @cached_property
    def Cc(self) -> np.ndarray:
        return self.C[:, :, self.idx_c]

    @cached_property
    def Cr(self) -> np.ndarray:
        return self.C[:, :, self.idx_r]


@dataclass(frozen=True, eq=False)
class _Setup:
    """Everything a synthesis needs, checked and scaled (built by :func:`_prepare`)."""

    formulation: str
    gamma: float | None
    margin: float
    scaling: Scaling
    pairs: tuple
    families: tuple
    model: _LMIModel        # the stacks the LMIs are written on (scaled, transformed)
    T: np.ndarray | None    # block-diagonal: [x - Pi x_r, x_r, x_I] = T x_bar (scaled)
    Ti: np.ndarray | None
    Pi: np.ndarray          # block-diagonal reference map (SI)
    regulator: object       # tracking-error: RegulatorSolution in scaled units
    regulator_si: object    # tracking-error: RegulatorSolution in SI
    scaled_aug: object      # tracking-error: the AugmentedTS in the scaled units
    solver: str


@dataclass(frozen=True, eq=False)
class _InputBound:
    """Tanaka and Wang's constraint on the control input, in the scaled units of the LMI model.

    ``X_c >= ball**2 I + sum_d d d^T`` (``directions``: deviations the ellipsoid must
    contain besides the ball) and ``[[X_c, (W M_j)^T], [W M_j, mu**2 I]] >= 0`` with
    ``W = diag(weights)``.
    """

    ball: float
    weights: np.ndarray | None = None
    directions: tuple[np.ndarray, ...] = ()


@dataclass(frozen=True, eq=False)
class _Solution:
    """The decision variables of a solved :class:`_Problem` (scaled, synthesis coordinates)."""

    Xc: np.ndarray
    Mc: tuple[np.ndarray, ...]
    Xr: np.ndarray | None = None
    Mr: tuple[np.ndarray, ...] | None = None
    gsq: float | None = None


@dataclass(frozen=True, eq=False)
class _Points:
    """The variables of one pair's LMIs, evaluated at the origin (row 0) and at the
    unit vectors of the pair's local decision vector (rows 1..): each LMI evaluated
    on them gives its exact coefficient matrices (see :func:`_split`)."""

    Xc: np.ndarray
    Mc: np.ndarray
    Xr: np.ndarray | None
    Mr: np.ndarray | None
    g2: np.ndarray | None

    @property
    def count(self) -> int:
        return self.Xc.shape[0]


# =============================================================================
# The cvxpy problem
# =============================================================================
def _transpose(Y: np.ndarray) -> np.ndarray:
    """Transpose of each matrix of a stack."""
    return np.swapaxes(Y, 1, 2)


def _bmat(blocks) -> np.ndarray:
    """Block matrix of stacks (``np.block`` on the last two axes)."""
    return np.concatenate([np.concatenate(row, axis=2) for row in blocks], axis=1)


def _split(values: np.ndarray):
    """``(G, f)`` of an affine function evaluated on ``[origin, unit vectors]``."""
    import scipy.sparse as sp

    flat = values.reshape(values.shape[0], -1)
    f = flat[0].copy()
    G = (flat[1:] - f).T
    return sp.csr_matrix(G), f


class _Problem:
    """cvxpy model of the synthesis LMIs, parameterised in alpha, theta, gamma^2.

    Works on the scaled, transformed stacks of an :class:`_LMIModel` in the
    original state order; the Lyapunov matrix is ``blkdiag(X_c, X_r)`` on the
    controllable / reference index sets.

    Each LMI is an explicitly symmetric matrix-valued affine function of the
    decision variables (``Z + Z^T`` on the diagonal blocks, a block and its
    transpose off the diagonal). To keep cvxpy's compile time low (the
    problem has a few hundred small LMIs), each LMI is first evaluated in
    numpy on the unit vectors of its own decision variables, which gives its
    exact coefficient matrices; cvxpy then sees ``reshape(G @ v + f)`` with
    constant ``G`` and ``f`` (and the parameters as scalar factors).

    The decision vector is ``v = [x_c, m_c,0..N-1, (x_r, m_r,0..N-1), (gamma^2), (mu^2)]``
    (``x``: upper-triangular entries of ``X``, ``m``: ``M`` row by row); the LMIs of a
    pair ``(i, j)`` depend on its local part ``[x_c, m_c,j, (x_r, m_r,j), (gamma^2)]``.
    """

    def __init__(self, model: _LMIModel, pairs, families, margin: float, *, minimise_gamma: bool = False,
                 input_bound: _InputBound | None = None, fixed_rows: Mapping[int, np.ndarray] | None = None):
        import cvxpy as cp

        self.cp = cp
        self.model = model
        self.N, self.m = model.B.shape[0], model.B.shape[2]
        self.nc, self.nr = model.idx_c.size, model.idx_r.size
        self.families = tuple(families)
        self.hinf = "hinf" in self.families
        # a separate Lyapunov block X_r on idx_r (block-diagonal formulation) or none
        self.hinf_r = self.hinf and self.nr > 0
        self.gsq_var = True if (self.hinf and minimise_gamma) else None
        self.Dc, self.Dr = svec_basis(self.nc), svec_basis(self.nr)
        self._make_parameters()
        self._make_variables(input_bound is not None)
        self._points = self._unit_points()
        self.base = self._base_constraints(margin, input_bound, fixed_rows)
        self.lmis: dict[str, list] = {f: [] for f in self.families}
        for (i, j) in pairs:
            self._add_pair(i, j)
        self.family_constraints = {
            f: [expr << -margin * np.eye(k) for (_, _, expr, k) in rows] for f, rows in self.lmis.items()
        }
        self.problem = self.make(self.families)

    # ------------------------------------------------------------ construction
    def _make_parameters(self) -> None:
        cp = self.cp
        self.a_min = cp.Parameter(nonneg=True, name="alpha_min")
        self.a_max = cp.Parameter(nonneg=True, name="alpha_max")
        self.sin_t = cp.Parameter(nonneg=True, name="sin_theta")
        self.cos_t = cp.Parameter(nonneg=True, name="cos_theta")
        self.gsq = cp.Parameter(pos=True, name="gamma_sq")

    def _make_variables(self, input_bound: bool) -> None:
        """The decision vector ``v`` and the slice of each of its parts."""
        m, nc, nr = self.m, self.nc, self.nr
        sizes = {"xc": self.Dc.shape[1], **{f"mc{j}": m * nc for j in range(self.N)}}
        if self.hinf_r:
            sizes["xr"] = self.Dr.shape[1]
            sizes.update({f"mr{j}": m * nr for j in range(self.N)})
        if self.gsq_var is not None:
            sizes["gsq"] = 1
        if input_bound:
            sizes["mu2"] = 1
        self.slices = {}
        start = 0
        for key, size in sizes.items():
            self.slices[key] = slice(start, start + size)
            start += size
        self.sizes = sizes
        self.v = self.cp.Variable(start, name="v")

    def _local_keys(self, j: int) -> list[str]:
        """Parts of ``v`` that the LMIs of a pair ``(i, j)`` depend on, in order."""
        keys = ["xc", f"mc{j}"]
        if self.hinf_r:
            keys += ["xr", f"mr{j}"]
        if self.gsq_var is not None:
            keys.append("gsq")
        return keys

    def _unit_points(self) -> _Points:
        """The local variables at the origin and the unit vectors, and each rule's
        selection of its local vector from ``v``."""
        import scipy.sparse as sp

        m, nc, nr = self.m, self.nc, self.nr
        offsets = np.concatenate([[0], np.cumsum([self.sizes[k] for k in self._local_keys(0)])])
        K = int(offsets[-1])
        basis = np.vstack([np.zeros((1, K)), np.eye(K)])          # row 0: the origin
        nv = self.v.shape[0]
        self._selections = {}
        for j in range(self.N):
            cols = np.concatenate([np.arange(self.slices[k].start, self.slices[k].stop)
                                   for k in self._local_keys(j)])
            self._selections[j] = sp.csr_matrix((np.ones(K), (np.arange(K), cols)), shape=(K, nv))

        def part(k):
            return basis[:, offsets[k]:offsets[k + 1]]

        Xr = Mr = g2 = None
        if self.hinf_r:
            Xr = (part(2) @ self.Dr.T).reshape(-1, nr, nr)
            Mr = part(3).reshape(-1, m, nr)
        if self.gsq_var is not None:
            g2 = part(4 if self.hinf_r else 2)[:, 0]
        return _Points(Xc=(part(0) @ self.Dc.T).reshape(-1, nc, nc), Mc=part(1).reshape(-1, m, nc),
                       Xr=Xr, Mr=Mr, g2=g2)

    def _X_expr(self, key: str, D: np.ndarray, n: int):
        return self.cp.reshape(D @ self.v[self.slices[key]], (n, n), order="C")

    def _M_expr(self, j: int):
        """``M_j`` as a cvxpy expression (row by row, as :meth:`solution` reads it)."""
        return self.cp.reshape(self.v[self.slices[f"mc{j}"]], (self.m, self.nc), order="C")

    def _base_constraints(self, margin: float, input_bound: _InputBound | None,
                          fixed_rows: Mapping[int, np.ndarray] | None) -> list:
        """Constraints not tied to a pair: fixed feedback rows, the input bound, ``X > 0``."""
        cp = self.cp
        base = []
        eye_c = np.eye(self.nc)
        Xc_expr = self._X_expr("xc", self.Dc, self.nc)
        # rows of the feedback fixed in advance: M_j[k] = K_j[k] X_c (linear in X_c)
        for k, rows in (fixed_rows or {}).items():
            for j in range(self.N):
                base.append(self._M_expr(j)[k, :] == rows[j] @ Xc_expr)
        self.mu2 = None
        self.mu2_cap = cp.Parameter(nonneg=True, name="mu_sq_cap", value=1e6)
        self.mu2_weight = cp.Parameter(nonneg=True, name="mu_sq_weight", value=1.0)
        if input_bound is not None:
            base += self._input_bound_constraints(Xc_expr, input_bound)
        if self.hinf:
            base.append(Xc_expr >> margin * eye_c)
            if self.hinf_r:
                base.append(self._X_expr("xr", self.Dr, self.nr) >> margin * np.eye(self.nr))
        else:
            # the region LMIs are homogeneous in (X, M): normalise X_c >= I
            base.append(Xc_expr >> eye_c)
        return base

    def _input_bound_constraints(self, Xc_expr, bound: _InputBound) -> list:
        """Tanaka and Wang's constraint on the control input: on the ellipsoid
        ``{xi' X^-1 xi <= 1}``, which contains the ball ``|xi| <= ball``, the feedback
        satisfies ``|K_j xi| <= mu``; minimising ``mu**2`` picks the feasible gains of least size."""
        cp, m = self.cp, self.m
        self.mu2 = self.v[self.slices["mu2"]][0]
        floor = bound.ball**2 * np.eye(self.nc)
        for d in bound.directions:
            floor = floor + np.outer(d, d)
        out = [Xc_expr >> floor]
        W = np.diag(np.ones(m) if bound.weights is None else np.asarray(bound.weights, dtype=float))
        for j in range(self.N):
            Mj = W @ self._M_expr(j)
            out.append(cp.bmat([[Xc_expr, Mj.T], [Mj, self.mu2 * np.eye(m)]]) >> 0)
        return out

    def _const(self, Mat: np.ndarray) -> np.ndarray:
        return np.broadcast_to(Mat, (self._points.count,) + Mat.shape)

    def _zeros(self, r: int, c: int) -> np.ndarray:
        return np.zeros((self._points.count, r, c))

    def _affine(self, G, f, j: int):
        """cvxpy expression ``G @ v_local + f`` on the global decision vector."""
        expr = (G @ self._selections[j]) @ self.v
        return expr + f if np.any(f != 0) else expr

    def _square(self, expr, k: int):
        return self.cp.reshape(expr, (k, k), order="C")

    def _add_pair(self, i: int, j: int) -> None:
        """The LMIs of the pair ``(i, j)``, appended to their families in :attr:`lmis`."""
        P, md = self._points, self.model
        nc = self.nc
        Zc = md.Ac[i][None] @ P.Xc - md.Bc[i][None] @ P.Mc
        S = Zc + _transpose(Zc)
        W = Zc - _transpose(Zc)
        if "alpha_min" in self.lmis:
            G0, f0 = _split(S)
            G1, _ = _split(2 * P.Xc)
            e = self._affine(G0, f0, j) + self.a_min * self._affine(G1, 0 * f0, j)
            self.lmis["alpha_min"].append((i, j, self._square(e, nc), nc))
        if "alpha_max" in self.lmis:
            G0, f0 = _split(-S)
            G1, _ = _split(-2 * P.Xc)
            e = self._affine(G0, f0, j) + self.a_max * self._affine(G1, 0 * f0, j)
            self.lmis["alpha_max"].append((i, j, self._square(e, nc), nc))
        if "cone" in self.lmis:
            Z0 = self._zeros(nc, nc)
            Gs, fs = _split(_bmat([[S, Z0], [Z0, S]]))
            Gc, _ = _split(_bmat([[Z0, W], [_transpose(W), Z0]]))
            e = self.sin_t * self._affine(Gs, 0 * fs, j) + self.cos_t * self._affine(Gc, 0 * fs, j)
            self.lmis["cone"].append((i, j, self._square(e, 2 * nc), 2 * nc))
        if self.hinf:
            self.lmis["hinf"].append(self._hinf_lmi(i, j, S))

    def _hinf_lmi(self, i: int, j: int, S: np.ndarray) -> tuple:
        """The H-infinity LMI of the pair ``(i, j)`` as ``(i, j, expression, size)``."""
        P, md = self._points, self.model
        nc, nr = self.nc, self.nr
        p, q = md.E.shape[2], md.C.shape[1]
        const = self._const
        XCt_c = P.Xc @ md.Cc[i].T[None]
        g2_block = (-P.g2[:, None, None] * np.eye(p)[None]) if P.g2 is not None else self._zeros(p, p)
        if self.hinf_r:
            # whole augmented system, Lyapunov matrix blkdiag(X_c, X_r),
            # blocks in the order [x_c | x_r | w | epsilon]
            Zcr = md.Acr[i][None] @ P.Xr - md.Bc[i][None] @ P.Mr
            Zr = md.Ar[i][None] @ P.Xr
            XCt_r = P.Xr @ md.Cr[i].T[None]
            Fh = _bmat([
                [S, Zcr, const(md.Ec[i]), XCt_c],
                [_transpose(Zcr), Zr + _transpose(Zr), const(md.Er[i]), XCt_r],
                [const(md.Ec[i].T), const(md.Er[i].T), g2_block, const(md.F[i].T)],
                [_transpose(XCt_c), _transpose(XCt_r), const(md.F[i]), const(-np.eye(q))],
            ])
        else:
            # one Lyapunov matrix X_c on the whole state of the stacks: [x_c | w | epsilon]
            Fh = _bmat([
                [S, const(md.Ec[i]), XCt_c],
                [const(md.Ec[i].T), g2_block, const(md.F[i].T)],
                [_transpose(XCt_c), const(md.F[i]), const(-np.eye(q))],
            ])
        k = nc + nr + p + q
        G0, f0 = _split(Fh)
        e = self._affine(G0, f0, j)
        if P.g2 is None:
            sel = np.zeros((k, k))
            sel[nc + nr:nc + nr + p, nc + nr:nc + nr + p] = -np.eye(p)
            e = e + self.gsq * sel.reshape(-1)
        return (i, j, self._square(e, k), k)

    # ------------------------------------------------------------ values
    def solution(self) -> _Solution:
        """The decision variables of the last solve."""
        nc, nr, m = self.nc, self.nr, self.m
        v = self.v.value
        Xr = Mr = gsq = None
        if self.hinf_r:
            Xr = sym((self.Dr @ v[self.slices["xr"]]).reshape(nr, nr))
            Mr = tuple(v[self.slices[f"mr{j}"]].reshape(m, nr) for j in range(self.N))
        if self.gsq_var is not None:
            gsq = float(v[self.slices["gsq"]][0])
        return _Solution(Xc=sym((self.Dc @ v[self.slices["xc"]]).reshape(nc, nc)),
                         Mc=tuple(v[self.slices[f"mc{j}"]].reshape(m, nc) for j in range(self.N)),
                         Xr=Xr, Mr=Mr, gsq=gsq)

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

    def solve(self, problem, solver: str, budget: SolveBudget | None, stage: str, **options):
        """``(outcome, solve_s, compile_s)`` of one bounded solve (:func:`wtmrc.design._lmi_tools.solve`)."""
        t0 = time.perf_counter()
        out = solve(problem, solver, budget, stage, **options)
        wall = time.perf_counter() - t0
        solve_s = solver_seconds(problem) if out.seconds > 0 else 0.0
        compile_s = wall - solve_s if math.isfinite(solve_s) else wall
        return out, solve_s, compile_s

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


# =============================================================================
# Options of a synthesis
# =============================================================================
_REFERENCE_MAPS = ("output", "steady_state")


@dataclass(frozen=True, eq=False)
class SynthesisOptions:
    """How a synthesis is set up and solved: everything of :func:`synthesize` but the problem.

    The problem is the augmented model, the region, ``gamma`` and the
    scaling; these options say in which formulation and with which solver it
    is solved, and which extra constraints and objectives it gets.
    :func:`synthesize`, :func:`minimal_gamma` and :func:`wtmrc.design.design`
    take one (``options=``) or its fields as keywords.

    Attributes
    ----------
    formulation : {"tracking-error", "block-diagonal", "as-printed"}
        Where the Lyapunov matrix lives (see :func:`synthesize`).
    solver : str
        cvxpy solver name, one of :data:`wtmrc.design.LMI_SOLVERS` (that it is one and is installed is
        checked before the problem is built).
    margin : float
        Strictness margin of the LMIs, ``> 0``.
    reference_map : None, "output", "steady_state" or (n, l) array
        Block-diagonal formulation only (the array's shape is checked against the model).
    input_ball : float, optional
        Radius of the ball the least input bound covers, ``> 0``.
    input_weights : (m,) array_like, optional
        Weights of the inputs in the input bound, ``>= 0``, not all zero.
    fixed_feedback : mapping of int to (N, n + q) array, optional
        Feedback rows fixed beforehand (tracking-error formulation).
    input_set : sequence of (n + q,) array_like, optional
        Deviations the input bound must cover besides the ball.
    hinf, check, find_culprit : bool
        Impose the H-infinity LMI; verify the result; name the culprit family on failure.
    solver_options : mapping, optional
        Passed to ``problem.solve``, over the solver's fixed settings
        (:data:`wtmrc.design.SOLVER_SETTINGS`).
    budget : SolveBudget, optional
        Time limit per solve, deadline and progress lines of every solve
        (default ``SolveBudget()``: :data:`wtmrc.design.DEFAULT_TIME_LIMIT` per solve, no deadline).

    Raises
    ------
    ValueError
        For a value outside what is allowed (the message names the field, the value and what is allowed).
    TypeError
        For a value of the wrong type.
    """

    formulation: str = "tracking-error"
    solver: str = "CLARABEL"
    margin: float = 1e-6
    reference_map: object = None
    input_ball: float | None = None
    input_weights: object = None
    fixed_feedback: object = None
    input_set: object = None
    hinf: bool = True
    check: bool = True
    find_culprit: bool = True
    solver_options: object = None
    budget: SolveBudget | None = None

    def __post_init__(self):
        if not isinstance(self.formulation, str):
            raise TypeError(f"formulation must be a str, got {type(self.formulation).__name__}")
        if self.formulation not in FORMULATIONS:
            raise ValueError(f"formulation must be one of {', '.join(FORMULATIONS)}; got {self.formulation!r}")
        if not isinstance(self.solver, str):
            raise TypeError(f"solver must be a solver name (str), got {self.solver!r}")
        object.__setattr__(self, "margin", check_positive("margin", self.margin))
        if self.reference_map is not None:
            if self.formulation != "block-diagonal":
                raise ValueError(f"reference_map applies to the block-diagonal formulation only, "
                                 f"not {self.formulation!r}")
            if isinstance(self.reference_map, str) and self.reference_map not in _REFERENCE_MAPS:
                raise ValueError(f"reference_map must be None, 'output', 'steady_state' or an (n, l) array, "
                                 f"got {self.reference_map!r}")
        if self.input_ball is not None:
            object.__setattr__(self, "input_ball", check_positive("input_ball", self.input_ball))
        if self.input_weights is not None:
            w = as_vector("input_weights", self.input_weights)
            if np.any(w < 0) or not np.any(w > 0):
                raise ValueError(f"input_weights must be >= 0 and not all 0, got {w}")
        if self.fixed_feedback is not None and not isinstance(self.fixed_feedback, Mapping):
            raise TypeError(f"fixed_feedback must be a mapping of input index to rows, "
                            f"got {type(self.fixed_feedback).__name__}")
        for name in ("hinf", "check", "find_culprit"):
            if not isinstance(getattr(self, name), bool):
                raise TypeError(f"{name} must be a bool, got {getattr(self, name)!r}")
        if self.solver_options is not None and not isinstance(self.solver_options, Mapping):
            raise TypeError(f"solver_options must be a mapping, got {type(self.solver_options).__name__}")
        if self.budget is not None and not isinstance(self.budget, SolveBudget):
            raise TypeError(f"budget must be a SolveBudget, got {type(self.budget).__name__}")

    @classmethod
    def of(cls, options: "SynthesisOptions | None" = None, settings: Mapping | None = None) -> "SynthesisOptions":
        """``options`` (default: the defaults) with the fields named in ``settings`` replaced.

        Raises
        ------
        TypeError
            If ``options`` is not a :class:`SynthesisOptions` or ``settings`` names no field of it.
        """
        options = cls() if options is None else options
        if not isinstance(options, cls):
            raise TypeError(f"options must be a SynthesisOptions, got {type(options).__name__}")
        if not settings:
            return options
        unknown = sorted(set(settings) - {f.name for f in fields(cls)})
        if unknown:
            raise TypeError(f"unknown synthesis option(s) {', '.join(unknown)}; "
                            f"known: {', '.join(f.name for f in fields(cls))}")
        return replace(options, **settings)


# =============================================================================
# Set-up
# =============================================================================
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


def _transform(aug: AugmentedTS, scaled: Mapping[str, np.ndarray], Pi_s: np.ndarray):
    """Stacks in the coordinates ``[x - Pi_s x_r, x_r, x_I]`` and the matrices ``T``, ``T^-1``."""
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


def _check_inputs(aug, region, formulation, reference_map, gamma, margin, solver, scaling):
    """``(gamma, margin, scaling)`` checked; ``TypeError`` for an argument of the wrong type, ``ValueError`` for
    a value a synthesis cannot take."""
    if not isinstance(aug, AugmentedTS):
        raise TypeError(f"aug must be an AugmentedTS (see wtmrc.design.augment), got {type(aug).__name__}")
    if not isinstance(region, DRegion):
        raise TypeError(f"region must be a DRegion, got {type(region).__name__}")
    if formulation not in FORMULATIONS:
        raise ValueError(f"formulation must be one of {', '.join(FORMULATIONS)}; got {formulation!r}")
    if reference_map is not None and formulation != "block-diagonal":
        raise ValueError(f"reference_map applies to the block-diagonal formulation only, not {formulation!r}")
    if gamma is not None:
        gamma = check_positive("gamma", gamma)
    margin = check_positive("margin", margin)
    check_lmi_solver(solver)
    scaling = Scaling.identity(aug) if scaling is None else scaling
    if not isinstance(scaling, Scaling):
        raise TypeError(f"scaling must be a Scaling, got {type(scaling).__name__}")
    scaling.check(aug)
    return gamma, margin, scaling


def _prepare(aug, region, *, gamma, minimise_gamma, margin, scaling, active_pairs, solver, hinf,
             reference_map, formulation="block-diagonal") -> _Setup:
    """The :class:`_Setup` of a synthesis: inputs checked, the LMI model of the formulation built."""
    gamma, margin, scaling = _check_inputs(aug, region, formulation, reference_map, gamma, margin, solver,
                                           scaling)
    pairs = check_pairs(active_pairs, aug.n_rules)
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
        model = _LMIModel.from_stacks(stacks, idx_c, aug.reference_index)
    elif formulation == "as-printed":
        model = _LMIModel.from_stacks(scaled, np.arange(aug.n_states), np.arange(0))
    else:
        reg_si = tracking_solution(aug)
        saug = scaling.scaled_model(aug)
        reg = tracking_solution(saug)
        model = _LMIModel.from_stacks(error_system(saug, reg), np.arange(aug.n_plant + aug.n_outputs),
                                      np.arange(0))
    return _Setup(formulation=formulation, gamma=gamma, margin=margin, scaling=scaling, pairs=pairs,
                  families=tuple(families), model=model, T=T, Ti=Ti, Pi=Pi,
                  regulator=reg, regulator_si=reg_si, scaled_aug=saug, solver=solver.upper())


def _input_bound(aug: AugmentedTS, setup: _Setup, input_ball, input_weights, input_set) -> _InputBound | None:
    """The input bound of :func:`synthesize` in the scaled units (``None`` without ``input_ball``).

    ``input_set``: deviations (SI, on ``[x, x_I]``) the bound must cover besides the ball
    (checked even without ``input_ball``).
    """
    directions = ()
    if input_set is not None:
        nc = aug.n_plant + aug.n_outputs
        tx = setup.scaling.state[aug.controllable_index]
        directions = tuple(as_vector("input_set vector", d, length=nc) / tx for d in input_set)
    if input_ball is None:
        return None
    return _InputBound(ball=input_ball, weights=input_weights, directions=directions)


def _problem(setup: _Setup, *, minimise_gamma: bool = False, input_bound: _InputBound | None = None,
             fixed_rows=None) -> _Problem:
    """The compiled problem of a set-up."""
    return _Problem(setup.model, setup.pairs, setup.families, setup.margin, minimise_gamma=minimise_gamma,
                    input_bound=input_bound, fixed_rows=fixed_rows)


def _fixed_rows(aug: AugmentedTS, setup: _Setup, fixed_feedback) -> dict[int, np.ndarray] | None:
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


# =============================================================================
# From the solution to the gains
# =============================================================================
def _gains_from_solution(aug, sol: _Solution, setup: _Setup):
    """``(K_bar in SI, K_w in SI, X_c, X, M)`` from the solved problem.

    ``X`` is the certificate of the H-infinity LMI in the scaled coordinates of
    the formulation's LMI model: the original ``[x, x_r, x_I]`` for the
    block-diagonal and as-printed formulations, ``[e, x_I]`` (``= X_c``) for the
    tracking-error formulation.
    """
    Xc = sol.Xc
    N, m = aug.n_rules, aug.n_inputs
    sc = setup.scaling
    if setup.formulation == "tracking-error":
        M = np.stack(sol.Mc)
        K_c = np.stack([np.linalg.solve(Xc, sol.Mc[j].T).T for j in range(N)])
        K_bar_s, K_w_s = tracking_gains(setup.scaled_aug, setup.regulator, K_c)
        K_w = K_w_s * sc.input[:, None] / sc.disturbance[None, :]
        return sc.gain_to_si(K_bar_s), K_w, Xc, Xc, M
    idx_c, idx_r = setup.model.idx_c, setup.model.idx_r
    nb = aug.n_states
    Xt = np.zeros((nb, nb))
    Xt[np.ix_(idx_c, idx_c)] = Xc
    M = np.zeros((N, m, nb))
    Kt = np.zeros((N, m, nb))
    Xr = sol.Xr if sol.Xr is not None else np.eye(idx_r.size)
    Xt[np.ix_(idx_r, idx_r)] = Xr
    for j in range(N):
        M[j][:, idx_c] = sol.Mc[j]
        Kt[j][:, idx_c] = np.linalg.solve(Xc, sol.Mc[j].T).T
        if sol.Mr is not None:
            M[j][:, idx_r] = sol.Mr[j]
            Kt[j][:, idx_r] = np.linalg.solve(Xr, sol.Mr[j].T).T
    if setup.T is not None:
        Ks = Kt @ setup.T[None]                     # u = -K~ x~ = -K~ T x
        X = setup.Ti @ Xt @ setup.Ti.T              # certificate in the original (scaled) coordinates
    else:
        Ks, X = Kt, Xt
    if setup.formulation == "as-printed":
        Xc = Xt[np.ix_(aug.controllable_index, aug.controllable_index)]
    K_w = np.zeros((N, m, aug.n_disturbances))
    return sc.gain_to_si(Ks), K_w, Xc, sym(X), M


def _make_gains(aug, prob: _Problem, setup: _Setup, region, gamma_out, status, solve_s, compile_s) -> PDCGains:
    K, K_w, Xc, X, M = _gains_from_solution(aug, prob.solution(), setup)
    return PDCGains(
        K=K, X_c=Xc, X=X, M=M, scaling=setup.scaling, reference_map=setup.Pi,
        region=region, gamma=gamma_out, minimised=prob.gsq_var is not None,
        families=setup.families, active_pairs=setup.pairs, margin=setup.margin,
        status=status, solver=setup.solver, solve_seconds=solve_s, compile_seconds=compile_s,
        rules=np.array(aug.rules), formulation=setup.formulation, K_w=K_w, regulator=setup.regulator_si,
    )


# =============================================================================
# Solving
# =============================================================================
def _culprit(prob: _Problem, solver: str, budget: SolveBudget, options) -> tuple[str | None, bool]:
    """``(families, cut short)``: the constraint families whose removal alone makes the problem
    solvable (``optimal``), and whether a time limit stopped the search.

    The families come comma-separated, or ``None`` if no single family is to blame
    (none of the re-solves succeeds, or every one does, as happens when a
    minimisation ends "inaccurate" at the edge of feasibility), or if a re-solve was
    stopped by its time limit or the deadline (the search ends there).
    """
    if len(prob.families) < 2:
        return (prob.families[0] if prob.families else None), False
    found = []
    for fam in prob.families:
        rest = [f for f in prob.families if f != fam]
        if prob.mu2 is not None:
            prob.mu2_cap.value, prob.mu2_weight.value = 1e6, 0.0     # feasibility only
        out, _, _ = prob.solve(prob.make(rest), solver, budget, f"culprit search, without {fam}", **options)
        if out.status == TIME_LIMIT:
            return None, True
        if out.status == "optimal":
            found.append(fam)
    if not found or len(found) == len(prob.families):
        return None, False
    return ",".join(found), False


def _solve_input_bound(prob: _Problem, setup: _Setup, budget: SolveBudget, options: dict):
    """The two stages of ``input_ball``: ``(outcome, solve_s, compile_s)`` of the second.

    Stage 1: the least input bound (to a loose tolerance: it lies on the edge of the
    feasible set, where the solver's status is often "inaccurate"). Stage 2: back off by
    :data:`INPUT_BOUND_BACKOFF` and solve the feasibility problem strictly inside; only
    its status counts. A first stage stopped by a time limit is no estimate (where it
    stopped depends on the machine): it ends the synthesis with its outcome. The times
    are those of both stages.
    """
    stage1 = dict(INPUT_BOUND_STAGE1_OPTIONS) if setup.solver == "CLARABEL" else {}
    stage1.update(options)
    out, solve_s, compile_s = prob.solve(prob.problem, setup.solver, budget,
                                         "stage 1 of 2, the least input bound", **stage1)
    if out.status in ("optimal", "optimal_inaccurate") and prob.mu2.value is not None:
        prob.mu2_cap.value = float(prob.mu2.value) * INPUT_BOUND_BACKOFF
        prob.mu2_weight.value = 0.0
        out, s2, c2 = prob.solve(prob.problem, setup.solver, budget,
                                 "stage 2 of 2, feasibility inside the input bound", **options)
        solve_s, compile_s = solve_s + s2, compile_s + c2
    return out, solve_s, compile_s


def _failure(prob: _Problem, setup: _Setup, budget: SolveBudget, options, out, find_culprit: bool) -> SynthesisError:
    """The :class:`SynthesisError` of a synthesis whose solve ended with ``out`` (not ``optimal``).

    The culprit search runs after a verdict, and after a verdict of infeasibility
    to lower accuracy (``infeasible_inaccurate``, even at the iteration limit:
    Clarabel ends the paper's as-printed LMIs so, the same on every run, and the
    re-solves without each family, each within its own limits, still name the
    family to blame). It does not run when the solver stopped at a limit on its
    way to a solution (``optimal_inaccurate``) or at a time limit: it has not
    said that the problem is infeasible, and the re-solves would cost as much again.
    """
    culprit, note = None, ""
    refused = out.stopped_at is None or (out.status == "infeasible_inaccurate" and out.stopped_at == "iterations")
    if find_culprit and refused:
        culprit, cut = _culprit(prob, setup.solver, budget, options)
        note = "; culprit search stopped at the time limit" if cut else ""
    elif find_culprit:
        note = "; no culprit search (the solver stopped at a limit, not at a verdict)"
    return SynthesisError(
        f"LMI synthesis did not succeed: {out.explain()}" + (f"; feasible without: {culprit}" if culprit else "")
        + note,
        status=out.status, culprit=culprit,
    )


def _check_verified(aug, gains: PDCGains, status: str) -> None:
    """``SynthesisError`` (status ``"unverified"``) unless ``gains`` pass :func:`verify`."""
    ver = verify(aug, gains)
    if not ver.passed:
        bad = ver.failures()
        fam = getattr(bad[0], "family", "eigenvalues")
        raise SynthesisError(
            f"solver reported {status!r} but the numpy verification failed "
            f"({len(bad)} failing rows, first: {bad[0]})",
            status="unverified", culprit=fam,
        )


def synthesize(
    aug: AugmentedTS,
    region: DRegion,
    gamma: float | None = None,
    *,
    minimise_gamma: bool = False,
    scaling: Scaling | None = None,
    active_pairs=None,
    options: SynthesisOptions | None = None,
    **settings,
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
    scaling : Scaling, optional
        Units of the synthesis (default SI). Gains are returned in SI.
    active_pairs : sequence of (i, j) or "all", optional
        Default: neighbouring rules (triangular memberships on one premise).
    options : SynthesisOptions, optional
        Formulation, solver, margin and the extra constraints and objectives
        (default :class:`SynthesisOptions`); what each field does:

        margin : float
            Strictness margin: every LMI ``F < 0`` is imposed as ``F <= -margin I``
            (``X > 0`` as ``X >= margin I``; without the H-infinity LMI ``X_c >= I``).
        formulation : {"tracking-error", "block-diagonal", "as-printed"}
            Where the Lyapunov matrix lives (see the module docstring):
            ``"tracking-error"`` (default): one ``X`` on ``[e, x_I]``,
            ``e = x - Pi x_r`` from the regulator equations
            (:func:`wtmrc.design.tracking_solution`), shared by the D-region and the
            H-infinity LMI of the tracking-error system
            (:func:`wtmrc.design.error_system`); ``"block-diagonal"``: the first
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
            cvxpy solver name, one of :data:`wtmrc.design.LMI_SOLVERS` (default Clarabel;
            SCS is a fallback whose result must pass :func:`verify`); each is called with
            fixed settings and limits (:mod:`wtmrc.design.limits`).
        hinf : bool
            ``False`` drops the H-infinity LMI even if ``gamma`` is given.
        check : bool
            Run :func:`verify` on the result and raise if it fails.
        find_culprit : bool
            On failure, re-solve without each constraint family to name the
            culprit (costs one solve per family).
        solver_options : dict, optional
            Passed to ``problem.solve``, over the solver's fixed settings.
        budget : SolveBudget, optional
            How long each solve may take and by when all must end (a deadline); what
            is solved is told to its ``progress``. A solve stopped by a time limit is
            the status :data:`wtmrc.design.TIME_LIMIT`.

    **settings
        Fields of :class:`SynthesisOptions` given as keywords: they replace
        those of ``options`` (``synthesize(aug, region, 2.0, formulation="block-diagonal")``).

    Returns
    -------
    PDCGains

    Raises
    ------
    TypeError
        An argument of the wrong type (``aug``, ``region``, ``scaling``, ``options``, an unknown setting).
    ValueError
        Bad input, or a submodel of plant plus integrator is not controllable
        (checked before solving).
    SynthesisError
        The solver did not return ``optimal`` (infeasible, inaccurate, solver
        error, stopped at its iteration or time limit: all treated as "no result";
        the message says which limit), or the solution failed the numpy
        verification; ``status`` and ``culprit`` say which. The culprit search
        (``find_culprit``) runs when the solver reached a verdict (``infeasible``,
        or ``infeasible_inaccurate`` at its iteration limit), not when it stopped
        at a limit on its way to a solution or at a time limit.
    """
    opts = SynthesisOptions.of(options, settings)
    setup = _prepare(aug, region, gamma=gamma, minimise_gamma=minimise_gamma, margin=opts.margin, scaling=scaling,
                     active_pairs=active_pairs, solver=opts.solver, hinf=opts.hinf,
                     reference_map=opts.reference_map, formulation=opts.formulation)
    families = setup.families
    options = dict(opts.solver_options or {})
    if opts.input_ball is not None and minimise_gamma:
        raise ValueError("minimise_gamma and input_ball are two objectives; choose one")
    input_weights = opts.input_weights
    if input_weights is not None:
        input_weights = as_vector("input_weights", input_weights, length=aug.n_inputs)
    fixed_rows = _fixed_rows(aug, setup, opts.fixed_feedback)
    bound = _input_bound(aug, setup, opts.input_ball, input_weights, opts.input_set)
    prob = _problem(setup, minimise_gamma=minimise_gamma and "hinf" in families, input_bound=bound,
                    fixed_rows=fixed_rows)
    prob.set(region, setup.gamma)
    budget = opts.budget if opts.budget is not None else SolveBudget()
    if bound is not None:
        out, solve_s, compile_s = _solve_input_bound(prob, setup, budget, options)
    else:
        out, solve_s, compile_s = prob.solve(prob.problem, setup.solver, budget, "LMI synthesis", **options)
    status = out.status
    if status != "optimal":
        raise _failure(prob, setup, budget, options, out, opts.find_culprit)
    prob.check_symmetric()
    if "hinf" in families:
        gamma_out = math.sqrt(prob.solution().gsq) if prob.gsq_var is not None else setup.gamma
    else:
        gamma_out = None
    gains = _make_gains(aug, prob, setup, region, gamma_out, status, solve_s, compile_s)
    if opts.check:
        _check_verified(aug, gains, status)
    return gains


def minimal_gamma(
    aug: AugmentedTS,
    region: DRegion,
    *,
    rtol: float = 1e-3,
    gamma_max: float = 1e3,
    scaling: Scaling | None = None,
    active_pairs=None,
    options: SynthesisOptions | None = None,
    **settings,
) -> tuple[float, PDCGains]:
    """Smallest ``gamma`` that holds *and passes verification*, by bisection.

    The problem is compiled once; ``gamma**2`` is a ``cp.Parameter``. A
    bisection step counts as feasible only if the status is ``optimal`` and
    :func:`verify` passes; anything else (infeasible, inaccurate, solver
    error) counts as "does not hold". Returns ``(gamma, gains at gamma)``
    with ``gamma`` within ``rtol`` (relative) of the smallest that holds.
    ``options`` and ``**settings`` as for :func:`synthesize`; the bisection
    uses their formulation, solver, margin, reference map, solver options and
    budget. A step stopped by a time limit (or the budget's deadline) ends the
    bisection with a :class:`~wtmrc.exceptions.SynthesisError` (status
    :data:`wtmrc.design.TIME_LIMIT`): counting it as "does not hold" would make
    the result depend on the machine's speed.
    """
    opts = SynthesisOptions.of(options, settings)
    rtol = check_in_range("rtol", rtol, 0.0, 1.0, low_open=True, high_open=True)
    gamma_max = check_positive("gamma_max", gamma_max)
    setup = _prepare(aug, region, gamma=gamma_max, minimise_gamma=False, margin=opts.margin, scaling=scaling,
                     active_pairs=active_pairs, solver=opts.solver, hinf=True, reference_map=opts.reference_map,
                     formulation=opts.formulation)
    prob = _problem(setup)
    budget = opts.budget if opts.budget is not None else SolveBudget()
    options = dict(opts.solver_options or {})

    def attempt(g):
        prob.set(region, g)
        out, s, c = prob.solve(prob.problem, setup.solver, budget, f"gamma bisection, gamma = {g:.6g}", **options)
        if out.status == TIME_LIMIT:
            # "does not hold" would be a guess: where a time limit stops depends on the machine
            raise SynthesisError(f"the gamma bisection was cut short at gamma = {g:g}: {out.explain()}",
                                 status=out.status, culprit=None)
        if out.status != "optimal":
            return None
        gains = _make_gains(aug, prob, setup, region, g, out.status, s, c)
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
