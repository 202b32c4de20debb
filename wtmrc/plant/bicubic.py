"""The interpolating bicubic spline of a table on a rectangular grid, in numpy.

The spline is the tensor product of cubic B-splines (de Boor, *A Practical
Guide to Splines*, 2001, chapters IX, X and XVII)

.. math:: S(x, y) = \\sum_{i=0}^{n_x - 1} \\sum_{j=0}^{n_y - 1} c_{ij}\\, B_{i}(x)\\, B_{j}(y),

with the knots of the *not-a-knot* end condition: the first and the last grid
value four times each, and between them every grid value except the second and
the last but one,

.. math:: t = (x_0, x_0, x_0, x_0, x_2, x_3, \\dots, x_{n-3}, x_{n-1}, x_{n-1}, x_{n-1}, x_{n-1}),

so there are as many B-splines as grid values in each direction. The
coefficients make :math:`S` take the table's values at every grid point:
with the collocation matrices :math:`(A_x)_{ki} = B_i(x_k)` and
:math:`(A_y)_{lj} = B_j(y_l)` the table is :math:`Z = A_x C A_y^T`, solved for
:math:`C` by two dense solves (the matrices are small and well conditioned).
These are the knots FITPACK chooses for an interpolating spline of degree 3
(``scipy.interpolate.RectBivariateSpline(x, y, z, kx=3, ky=3, s=0)``), so
this is the same spline, to rounding.

The B-splines and their derivatives come from the recurrence of Cox and de
Boor (de Boor's ``BSPLVB``), for many points at once. They give the
collocation matrices and, at the lower corner of every cell between
neighbouring knots, the Taylor coefficients of the spline's polynomial on the
cell (its piecewise-polynomial form, de Boor chapter X and XVII), on which the
spline is evaluated.
"""

from __future__ import annotations

import bisect
import math

import numpy as np

from wtmrc._validation import as_matrix, check_increasing, check_int_in_range

__all__ = ["DEGREE", "BicubicSpline", "not_a_knot_knots"]

#: Polynomial degree in each variable.
DEGREE = 3
_ORDER = DEGREE + 1


def not_a_knot_knots(grid: np.ndarray) -> np.ndarray:
    """Knots of the cubic not-a-knot interpolating spline on a strictly increasing ``grid`` (>= 4 values)."""
    return np.concatenate([np.full(_ORDER, grid[0]), grid[2:-2], np.full(_ORDER, grid[-1])])


def _distinct(knots: np.ndarray) -> np.ndarray:
    """The distinct values of the nondecreasing ``knots``: ``np.unique``'s result, without its import of numpy.ma."""
    return knots[np.concatenate(([True], knots[1:] != knots[:-1]))]


def _intervals(knots: np.ndarray, n: int, u: np.ndarray) -> np.ndarray:
    """Index ``l`` with ``knots[l] <= u < knots[l + 1]`` (``DEGREE <= l < n``; the last one includes the end)."""
    return np.clip(np.searchsorted(knots, u, side="right") - 1, DEGREE, n - 1)


def _basis(knots: np.ndarray, l: np.ndarray, u: np.ndarray, nu: int) -> np.ndarray:
    """The ``nu``-th derivative of the cubic B-splines ``l - 3, ..., l`` at ``u``, shape ``(u.size, 4)``.

    Cox-de Boor: from the one B-spline of degree 0 that is 1 on the interval,
    degree ``j`` from degree ``j - 1``,

    ``B_{i,j}(u) = (u - t_i) / (t_{i+j} - t_i) B_{i,j-1}(u) + (t_{i+j+1} - u) / (t_{i+j+1} - t_{i+1}) B_{i+1,j-1}(u)``;

    for the last ``nu`` degrees the derivative rule takes the place of the
    recurrence (same denominators):

    ``d/du B_{i,j} = j / (t_{i+j} - t_i) B_{i,j-1} - j / (t_{i+j+1} - t_{i+1}) B_{i+1,j-1}``.

    The denominators that occur are lengths of knot spans containing the
    interval ``[t_l, t_{l+1}]``, never zero.
    """
    u = u[:, None]
    b = np.ones((u.shape[0], 1))
    for j in range(1, _ORDER):
        r = np.arange(j)
        left = knots[l[:, None] - j + 1 + r]  # t_{l-j+1+r}, r = 0 .. j-1
        right = knots[l[:, None] + 1 + r]  # t_{l+1+r}
        span = right - left
        if j <= DEGREE - nu:
            up, down = (u - left) / span, (right - u) / span
        else:
            up, down = j / span, -j / span
        new = np.zeros((u.shape[0], j + 1))
        new[:, 1:] += up * b
        new[:, :-1] += down * b
        b = new
    return b


#: ``_FALLING[d, p] = p! / (p - d)!`` (0 for ``p < d``): ``d^d/dh^d h^p = _FALLING[d, p] h^(p - d)``.
_FALLING = np.array([[math.perm(p, d) for p in range(_ORDER)] for d in range(_ORDER)], dtype=float)
_FALLING_LIST = _FALLING.tolist()


def _horner(c: np.ndarray, h: np.ndarray, d: int) -> np.ndarray:
    """The ``d``-th derivative of ``sum_p c[..., p] h^p`` (a cubic along the last axis) by Horner's rule."""
    f = _FALLING[d]
    out = c[..., DEGREE] * f[DEGREE]
    for p in range(DEGREE - 1, d - 1, -1):
        out = out * h + c[..., p] * f[p]
    return out


def _check_inside(name: str, u: np.ndarray, bounds: tuple[float, float]) -> None:
    """Refuse a coordinate beyond ``bounds`` (NaN passes, and gives NaN)."""
    lo, hi = bounds
    beyond = (u < lo) | (u > hi)
    if beyond.any():
        bad = float(u[beyond][0])
        raise ValueError(f"{name} = {bad!r} lies outside the spline's table [{lo!r}, {hi!r}]")


class BicubicSpline:
    """The interpolating bicubic spline of a table ``z`` on the grid ``x`` by ``y``.

    Parameters
    ----------
    x, y : array_like
        The grid, each strictly increasing with at least 4 values.
    z : array_like, shape (len(x), len(y))
        The table, finite.

    Attributes
    ----------
    tx, ty : numpy.ndarray
        The knots (see :func:`~wtmrc.plant.bicubic.not_a_knot_knots`).
    coefficients : numpy.ndarray, shape (len(x), len(y))
        The B-spline coefficients ``c_ij``.
    x_range, y_range : tuple of float
        The table's extent; the spline is evaluated inside it only.

    Raises
    ------
    ValueError
        If a grid is not strictly increasing, has fewer than 4 values or holds
        a non-finite value, or ``z`` has another shape or a non-finite value.

    Notes
    -----
    The spline takes the table's values at the grid points (to rounding), is
    twice continuously differentiable, and is a polynomial of degree 3 in
    each variable between neighbouring knots
    (:meth:`~wtmrc.plant.bicubic.BicubicSpline.pieces`). It agrees with
    :class:`scipy.interpolate.RectBivariateSpline` with ``kx = ky = 3`` and
    ``s = 0`` on the shipped rotor tables to about 1e-15 of the largest value,
    1e-14 of the largest first derivative and 5e-13 of the largest second
    derivative (the rounding of two solvers, amplified by the derivatives).
    """

    def __init__(self, x, y, z):
        self.x = check_increasing("x", x, min_length=_ORDER)
        self.y = check_increasing("y", y, min_length=_ORDER)
        z = as_matrix("z", z, shape=(self.x.size, self.y.size))
        self.tx = not_a_knot_knots(self.x)
        self.ty = not_a_knot_knots(self.y)
        ax = self._collocation(self.tx, self.x)
        ay = self._collocation(self.ty, self.y)
        # Z = A_x C A_y^T  ->  C = A_x^{-1} Z A_y^{-T}
        self.coefficients = np.linalg.solve(ay, np.linalg.solve(ax, z).T).T
        self.x_range = (float(self.x[0]), float(self.x[-1]))
        self.y_range = (float(self.y[0]), float(self.y[-1]))
        self._pieces = self._taylor()
        bx, by, cells = self._pieces
        self._inner_x, self._inner_y = bx[1:-1], by[1:-1]
        # the same on Python floats, for one point at a time
        self._bx_list, self._by_list = bx.tolist(), by.tolist()
        self._inner_x_list, self._inner_y_list = self._bx_list[1:-1], self._by_list[1:-1]
        self._ny = by.size - 1
        self._cells_flat = cells.ravel().tolist()  # cell (i, j), power (p, q) at ((i ny + j) 4 + p) 4 + q

    @staticmethod
    def _collocation(knots: np.ndarray, grid: np.ndarray) -> np.ndarray:
        n = grid.size
        l = _intervals(knots, n, grid)
        a = np.zeros((n, n))
        a[np.arange(n)[:, None], l[:, None] - DEGREE + np.arange(_ORDER)] = _basis(knots, l, grid, 0)
        return a

    def __call__(self, x, y, *, dx: int = 0, dy: int = 0):
        """The spline, or its partial derivative ``d^(dx+dy) S / dx^dx dy^dy``, at the points ``(x, y)``.

        Parameters
        ----------
        x, y : array_like
            Coordinates of the points, broadcast against each other, inside
            :attr:`x_range` by :attr:`y_range`.
        dx, dy : int
            Orders of the derivative in ``x`` and in ``y``, each 0 to 3 (the
            third derivative is constant between knots; on a knot it is the
            one of the cell above it, at the table's upper end the last
            cell's).

        Returns
        -------
        numpy.ndarray or numpy.float64
            Of the broadcast shape of ``x`` and ``y``; a ``numpy.float64`` for two scalars.

        Raises
        ------
        ValueError
            If ``dx`` or ``dy`` is not 0 to 3, or a point lies outside the table
            (NaN is not refused: it gives NaN).

        Notes
        -----
        Evaluated on the polynomial of the point's cell
        (:meth:`~wtmrc.plant.bicubic.BicubicSpline.pieces`) by Horner's rule,
        first in ``y``, then in ``x``: for arrays in a few numpy operations
        whatever their size, for two scalars on Python floats (the same
        operations in the same order, so the same numbers, in a few
        microseconds instead of some tens).
        """
        dx = check_int_in_range("dx", dx, 0, DEGREE)
        dy = check_int_in_range("dy", dy, 0, DEGREE)
        if isinstance(x, (float, int)) and isinstance(y, (float, int)):
            return np.float64(self._at(float(x), float(y), dx, dy))
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        if x.shape != y.shape:
            x, y = np.broadcast_arrays(x, y)
        shape = x.shape
        x, y = x.ravel(), y.ravel()
        _check_inside("x", x, self.x_range)
        _check_inside("y", y, self.y_range)
        bx, by, cells = self._pieces
        # the cell: below the first inner knot 0, ..., from the last inner knot to the end the last
        i = np.searchsorted(self._inner_x, x, side="right")
        j = np.searchsorted(self._inner_y, y, side="right")
        rows = _horner(cells[i, j], (y - by[j])[:, None], dy)  # (m, 4): one polynomial in x
        out = _horner(rows, x - bx[i], dx).reshape(shape)
        return out if shape else out[()]

    def _at(self, x: float, y: float, dx: int, dy: int) -> float:
        """``__call__`` for one point, on Python floats."""
        (x_lo, x_hi), (y_lo, y_hi) = self.x_range, self.y_range
        if x < x_lo or x > x_hi:
            raise ValueError(f"x = {x!r} lies outside the spline's table [{x_lo!r}, {x_hi!r}]")
        if y < y_lo or y > y_hi:
            raise ValueError(f"y = {y!r} lies outside the spline's table [{y_lo!r}, {y_hi!r}]")
        i = bisect.bisect_right(self._inner_x_list, x)
        j = bisect.bisect_right(self._inner_y_list, y)
        c = self._cells_flat
        o = (i * self._ny + j) * _ORDER * _ORDER
        hx, hy = x - self._bx_list[i], y - self._by_list[j]
        fx, fy = _FALLING_LIST[dx], _FALLING_LIST[dy]
        rows = []
        for p in range(o, o + _ORDER * _ORDER, _ORDER):
            r = c[p + DEGREE] * fy[DEGREE]
            for q in range(DEGREE - 1, dy - 1, -1):
                r = r * hy + c[p + q] * fy[q]
            rows.append(r)
        out = rows[DEGREE] * fx[DEGREE]
        for p in range(DEGREE - 1, dx - 1, -1):
            out = out * hx + rows[p] * fx[p]
        return out

    def pieces(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The spline as one polynomial per cell between neighbouring knots.

        Returns
        -------
        bx, by : numpy.ndarray
            The distinct knots (the cells' corners), ``nx + 1`` and ``ny + 1`` of them.
        cells : numpy.ndarray, shape (nx, ny, 4, 4)
            ``S(x, y) = sum_pq cells[i, j, p, q] (x - bx[i])^p (y - by[j])^q`` on cell ``(i, j)``:
            the Taylor coefficients ``d^(p+q) S / dx^p dy^q / (p! q!)`` at the cell's lower corner,
            from the cell's own polynomial (copies: the caller may keep them).
        """
        bx, by, cells = self._pieces
        return bx.copy(), by.copy(), cells.copy()

    def _taylor(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        bx, by = _distinct(self.tx), _distinct(self.ty)
        x0, y0 = bx[:-1], by[:-1]
        ix = _intervals(self.tx, self.x.size, x0)
        iy = _intervals(self.ty, self.y.size, y0)
        # basis derivatives at the corners: (cell, order p, function a), divided by p!
        fact = np.array([math.factorial(p) for p in range(_ORDER)], dtype=float)[None, :, None]
        dbx = np.stack([_basis(self.tx, ix, x0, p) for p in range(_ORDER)], axis=1) / fact
        dby = np.stack([_basis(self.ty, iy, y0, q) for q in range(_ORDER)], axis=1) / fact
        # c[i, a, j, b]: the coefficient of B_{ix-3+a}(x) B_{iy-3+b}(y) on cell (i, j)
        offsets = np.arange(_ORDER) - DEGREE
        c = self.coefficients[(ix[:, None] + offsets)[:, :, None, None], (iy[:, None] + offsets)[None, None, :, :]]
        return bx, by, np.einsum("ipa,iajq->ijpq", dbx, np.einsum("iajb,jqb->iajq", c, dby))
