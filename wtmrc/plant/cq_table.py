"""Cq table: from the former ``sim`` module."""

from __future__ import annotations

import bisect
import hashlib

import numpy as np

from wtmrc.plant.bicubic import BicubicSpline
from wtmrc.plant.memberships import segment


def bicubic(bx, by, cells, ny, x, y):
    """Value of the piecewise bicubic at ``(x, y)`` inside the grid (cells flat, 16 per cell).

    ``bx``, ``by`` are the knots, ``cells`` the coefficients of
    :attr:`PiecewiseBicubic.arrays` and ``ny`` the number of y cells. Plain
    arithmetic on indexables: ``PiecewiseBicubic.__call__`` runs it as
    Python, the simulator's kernel compiles the same function.
    """
    i, _ = segment(bx, x)
    j, _ = segment(by, y)
    o = (i * ny + j) * 16
    dx = x - bx[i]
    dy = y - by[j]
    r0 = cells[o] + dy * (cells[o + 1] + dy * (cells[o + 2] + dy * cells[o + 3]))
    r1 = cells[o + 4] + dy * (cells[o + 5] + dy * (cells[o + 6] + dy * cells[o + 7]))
    r2 = cells[o + 8] + dy * (cells[o + 9] + dy * (cells[o + 10] + dy * cells[o + 11]))
    r3 = cells[o + 12] + dy * (cells[o + 13] + dy * (cells[o + 14] + dy * cells[o + 15]))
    return r0 + dx * (r1 + dx * (r2 + dx * r3))


class PiecewiseBicubic:
    """Scalar evaluation of a bicubic interpolating spline, cell by cell.

    The interpolating bicubic spline of the table
    (:class:`wtmrc.plant.bicubic.BicubicSpline`, the one
    :class:`wtmrc.plant.RotorPerformance` uses) is a polynomial of degree 3
    in each variable on every cell between neighbouring knots. This class
    takes, once, the 16 polynomial coefficients of every cell
    (:meth:`BicubicSpline.pieces <wtmrc.plant.bicubic.BicubicSpline.pieces>`)
    and then evaluates one point with a bisection and a two-dimensional
    Horner scheme on Python floats, about 1 us per call: :func:`bicubic`, the
    function the simulator's kernel compiles. It gives the spline's values
    exactly (the same arithmetic, in the same order, as the spline's own
    evaluation).

    Parameters
    ----------
    x, y : array_like
        Grid of the table (strictly increasing, at least 4 values each), e.g. TSR and pitch (rad).
    values : array_like, shape (len(x), len(y))
        Table values.

    Notes
    -----
    Points outside ``[x[0], x[-1]] x [y[0], y[-1]]`` raise
    :class:`ValueError` (the simulation turns that into a divergence
    report).
    """

    def __init__(self, x, y, values):
        spline = BicubicSpline(x, y, values)
        self.spline = spline
        bx, by, C = spline.pieces()
        nx, ny = bx.size - 1, by.size - 1
        self._bx = bx.tolist()
        self._by = by.tolist()
        self._cells = [[tuple(C[i, j].ravel().tolist()) for j in range(ny)] for i in range(nx)]
        self._nx1, self._ny1 = nx - 1, ny - 1
        self.x_range = (float(bx[0]), float(bx[-1]))
        self.y_range = (float(by[0]), float(by[-1]))
        #: ``(x knots, y knots, cells (nx ny 16,))`` and the number of y cells: what the kernel's
        #: :func:`bicubic` evaluates (the simulator passes these arrays).
        self.arrays = (np.ascontiguousarray(bx), np.ascontiguousarray(by), np.ascontiguousarray(C.reshape(-1)))
        self.ny = int(ny)
        self._flat = self.arrays[2].tolist()

    def __call__(self, x: float, y: float) -> float:
        bx, by = self._bx, self._by
        if not (bx[0] <= x <= bx[-1] and by[0] <= y <= by[-1]):
            raise ValueError(
                f"tip-speed ratio {x:.6g}, pitch {y:.6g} rad lies outside the rotor-performance table "
                f"(tip-speed ratio {bx[0]:g} .. {bx[-1]:g}, pitch {by[0]:.6g} .. {by[-1]:.6g} rad)"
            )
        return bicubic(bx, by, self._flat, self.ny, x, y)

    def partials(self, x: float, y: float) -> tuple[float, float, float]:
        """``(value, d/dx, d/dy)`` of the spline at ``(x, y)``, on Python floats.

        The cell's polynomial and its two first derivatives by a Horner scheme (a few
        microseconds per call); the value is the spline's to rounding.

        Raises
        ------
        ValueError
            When ``(x, y)`` lies outside the grid.
        """
        bx, by = self._bx, self._by
        if not (bx[0] <= x <= bx[-1] and by[0] <= y <= by[-1]):
            raise ValueError(f"({x!r}, {y!r}) lies outside the table [{bx[0]:g}, {bx[-1]:g}] x [{by[0]:g}, {by[-1]:g}]")
        i = min(bisect.bisect_right(bx, x) - 1, self._nx1)
        j = min(bisect.bisect_right(by, y) - 1, self._ny1)
        c = self._cells[i][j]
        dx = x - bx[i]
        dy = y - by[j]
        r = []
        dr = []
        for p in range(4):
            c0, c1, c2, c3 = c[4 * p], c[4 * p + 1], c[4 * p + 2], c[4 * p + 3]
            r.append(c0 + dy * (c1 + dy * (c2 + dy * c3)))
            dr.append(c1 + dy * (2.0 * c2 + 3.0 * dy * c3))
        val = r[0] + dx * (r[1] + dx * (r[2] + dx * r[3]))
        d_x = r[1] + dx * (2.0 * r[2] + 3.0 * dx * r[3])
        d_y = dr[0] + dx * (dr[1] + dx * (dr[2] + dx * dr[3]))
        return val, d_x, d_y


_CQ_CACHE: dict = {}  # content hash of a c_Q table -> its PiecewiseBicubic (a few tables per process)


def table_digest(aero) -> str:
    """A digest of ``aero``'s rotor-performance table: its grids and its three coefficients.

    Equal tables give equal digests, whichever objects hold them: the key of what is derived
    from a table and kept per process (:func:`cq_table_of`, the estimators' gains).
    """
    perf = aero.performance
    h = hashlib.sha1()
    for arr in (perf.tsr, perf.pitch, perf.cq, perf.cp, perf.ct):
        h.update(np.ascontiguousarray(arr, dtype=float).tobytes())
    h.update(str(perf.outside).encode())
    return h.hexdigest()


def cq_table_of(aero) -> PiecewiseBicubic:
    """The :class:`PiecewiseBicubic` of ``aero``'s c_Q table, built once per table content."""
    perf = aero.performance
    key = table_digest(aero)
    cq = _CQ_CACHE.get(key)
    if cq is None:
        if len(_CQ_CACHE) >= 16:
            _CQ_CACHE.clear()
        cq = _CQ_CACHE[key] = PiecewiseBicubic(perf.tsr, perf.pitch, perf.cq)
    return cq
