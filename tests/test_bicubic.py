"""Tests of wtmrc.plant.bicubic: the interpolating bicubic spline, against scipy's FITPACK and its definition."""

import math
from importlib import resources

import numpy as np
import pytest
from scipy.interpolate import RectBivariateSpline

from wtmrc.plant.bicubic import BicubicSpline, not_a_knot_knots
from wtmrc.plant.cq_table import PiecewiseBicubic
from wtmrc.plant.turbine import RotorPerformance

TABLES = ("Cp_Ct_Cq.NREL5MW.txt", "Cp_Ct_Cq.IEA15MW.txt")

#: Largest difference to FITPACK, relative to the largest magnitude of FITPACK's value over the
#: points, by total order of the derivative. Measured: 2e-15 (values), 1.3e-14 (first), 5e-13
#: (second), 6e-12 (d^4 / dx^2 dy^2): the rounding of two different solvers, amplified by the
#: derivatives' 1 / h^k.
FITPACK_RTOL = {0: 1e-14, 1: 1e-13, 2: 3e-12, 3: 3e-11, 4: 3e-11}


def _table(name: str) -> RotorPerformance:
    path = resources.files("wtmrc").joinpath("data", name)
    return RotorPerformance.from_file(path)


@pytest.fixture(scope="module", params=TABLES)
def table(request):
    return _table(request.param)


def _points(perf: RotorPerformance, n: int = 4000):
    """Random points inside the table, its grid lines and its four corners."""
    rng = np.random.default_rng(0)
    x = rng.uniform(*perf.tsr_range, n)
    y = rng.uniform(*perf.pitch_range, n)
    gx, gy = np.meshgrid(perf.tsr, perf.pitch, indexing="ij")
    lo_x, hi_x = perf.tsr_range
    lo_y, hi_y = perf.pitch_range
    x = np.concatenate([x, gx.ravel(), [lo_x, lo_x, hi_x, hi_x]])
    y = np.concatenate([y, gy.ravel(), [lo_y, hi_y, lo_y, hi_y]])
    return x, y


def test_knots_are_fitpacks():
    perf = _table(TABLES[0])
    ref = RectBivariateSpline(perf.tsr, perf.pitch, perf.cq, kx=3, ky=3, s=0)
    ours = BicubicSpline(perf.tsr, perf.pitch, perf.cq)
    tx, ty = ref.get_knots()
    np.testing.assert_array_equal(ours.tx, tx)
    np.testing.assert_array_equal(ours.ty, ty)
    assert ours.tx.size == perf.tsr.size + 4  # as many B-splines as grid values


@pytest.mark.parametrize("name", ["cp", "ct", "cq"])
def test_values_and_derivatives_agree_with_fitpack(table, name):
    z = getattr(table, name)
    ours = BicubicSpline(table.tsr, table.pitch, z)
    ref = RectBivariateSpline(table.tsr, table.pitch, z, kx=3, ky=3, s=0)
    x, y = _points(table)
    np.testing.assert_allclose(ours.coefficients.ravel(), ref.get_coeffs(), rtol=0,
                               atol=1e-14 * np.max(np.abs(ref.get_coeffs())))
    report = []
    for dx in range(3):  # FITPACK's derivatives stop below the degree
        for dy in range(3):
            a = ours(x, y, dx=dx, dy=dy)
            b = ref.ev(x, y, dx=dx, dy=dy)
            scale = np.max(np.abs(b))
            rel = np.max(np.abs(a - b)) / scale
            report.append(f"d{dx}{dy}: {rel:.1e}")
            assert rel <= FITPACK_RTOL[dx + dy], f"{name} d^{dx + dy}/dx^{dx} dy^{dy}: {rel:.2e} " + ", ".join(report)


def test_interpolates_the_table_at_the_grid_points(table):
    for name in ("cp", "ct", "cq"):
        z = getattr(table, name)
        s = BicubicSpline(table.tsr, table.pitch, z)
        on_grid = s(table.tsr[:, None], table.pitch[None, :])
        assert on_grid.shape == z.shape
        assert np.max(np.abs(on_grid - z)) <= 1e-13 * np.max(np.abs(z)), name


def test_reproduces_a_bicubic_polynomial_exactly():
    # a cubic in each variable is its own not-a-knot spline: values and all derivatives
    x = np.array([0.0, 0.3, 1.1, 1.5, 2.6, 3.0, 4.2])
    y = np.array([-1.0, -0.2, 0.5, 0.9, 2.0])
    c = np.random.default_rng(3).normal(size=(4, 4))

    def poly(u, v, du=0, dv=0):
        out = np.zeros(np.broadcast(u, v).shape)
        for p in range(du, 4):
            for q in range(dv, 4):
                out += c[p, q] * math.perm(p, du) * math.perm(q, dv) * u ** (p - du) * v ** (q - dv)
        return out

    s = BicubicSpline(x, y, poly(x[:, None], y[None, :]))
    rng = np.random.default_rng(4)
    u, v = rng.uniform(0.0, 4.2, 500), rng.uniform(-1.0, 2.0, 500)
    for du in range(4):
        for dv in range(4):
            np.testing.assert_allclose(s(u, v, dx=du, dy=dv), poly(u, v, du, dv), rtol=1e-11, atol=1e-11)


def test_third_derivative_is_the_slope_of_the_second_inside_a_cell():
    perf = _table(TABLES[0])
    s = BicubicSpline(perf.tsr, perf.pitch, perf.cq)
    bx, by, _ = s.pieces()
    x0 = 0.5 * (bx[3] + bx[4])
    h = 0.25 * (bx[4] - bx[3])
    y0 = 0.5 * (by[5] + by[6])
    slope = (s(x0 + h, y0, dx=2) - s(x0 - h, y0, dx=2)) / (2 * h)  # exact for the cell's linear d2
    assert s(x0, y0, dx=3) == pytest.approx(slope, rel=1e-9)


def test_pieces_are_the_cells_polynomials():
    perf = _table(TABLES[1])
    s = BicubicSpline(perf.tsr, perf.pitch, perf.ct)
    ref = RectBivariateSpline(perf.tsr, perf.pitch, perf.ct, kx=3, ky=3, s=0)
    bx, by, cells = s.pieces()
    np.testing.assert_array_equal(bx, np.unique(s.tx))
    assert cells.shape == (bx.size - 1, by.size - 1, 4, 4)
    rng = np.random.default_rng(5)
    i = rng.integers(0, bx.size - 1, 300)
    j = rng.integers(0, by.size - 1, 300)
    hx = rng.uniform(0, 1, 300) * (bx[i + 1] - bx[i])
    hy = rng.uniform(0, 1, 300) * (by[j + 1] - by[j])
    poly = np.einsum("mpq,mp,mq->m", cells[i, j], hx[:, None] ** np.arange(4), hy[:, None] ** np.arange(4))
    b = ref.ev(bx[i] + hx, by[j] + hy)
    assert np.max(np.abs(poly - b)) <= 1e-14 * np.max(np.abs(b))


def test_one_point_on_floats_gives_the_numbers_of_the_arrays():
    perf = _table(TABLES[0])
    s = BicubicSpline(perf.tsr, perf.pitch, perf.cq)
    x, y = _points(perf, 300)
    for dx in range(4):
        for dy in range(4):
            vector = s(x, y, dx=dx, dy=dy)
            scalar = np.array([s(a, b, dx=dx, dy=dy) for a, b in zip(x.tolist(), y.tolist())])
            np.testing.assert_array_equal(scalar, vector)
    one = s(7.0, 0.05)
    assert isinstance(one, np.float64)
    assert isinstance(s(np.float32(7.0), 0.05), np.float64)  # a 0-d array goes the array way, same type
    assert s(np.array([[7.0, 8.0]]), 0.05).shape == (1, 2)  # broadcast against a scalar


def test_the_kernels_cells_give_the_splines_values_exactly():
    perf = _table(TABLES[0])
    pb = PiecewiseBicubic(perf.tsr, perf.pitch, perf.cq)
    x, y = _points(perf, 500)
    ours = np.array([pb(a, b) for a, b in zip(x.tolist(), y.tolist())])
    np.testing.assert_array_equal(ours, pb.spline(x, y))
    np.testing.assert_array_equal(ours, perf.torque_coefficient(x, y))


def test_partials_are_the_splines_value_and_first_derivatives():
    perf = _table(TABLES[0])
    pb = PiecewiseBicubic(perf.tsr, perf.pitch, perf.cq)
    x, y = _points(perf, 300)
    got = np.array([pb.partials(a, b) for a, b in zip(x.tolist(), y.tolist())])
    for k, (dx, dy) in enumerate([(0, 0), (1, 0), (0, 1)]):
        np.testing.assert_allclose(got[:, k], pb.spline(x, y, dx=dx, dy=dy), rtol=1e-12, atol=1e-12)
    with pytest.raises(ValueError, match="lies outside the table"):
        pb.partials(float(perf.tsr[-1]) + 0.1, 0.0)


def test_nan_gives_nan():
    perf = _table(TABLES[0])
    s = BicubicSpline(perf.tsr, perf.pitch, perf.cq)
    out = s(np.array([7.0, np.nan]), np.array([0.0, 0.0]))
    assert np.isfinite(out[0]) and np.isnan(out[1])
    assert np.isnan(s(math.nan, 0.0))


# -- bad input -------------------------------------------------------------------------


GRID = np.arange(5.0)
Z = np.zeros((5, 5))


@pytest.mark.parametrize(
    "x, y, z, match",
    [
        (GRID, GRID, np.zeros((5, 4)), r"z must have shape \(5, 5\), got shape \(5, 4\)"),
        (GRID, GRID, np.zeros(25), r"z must be two-dimensional, got shape \(25,\)"),
        ([0.0, 1.0, 1.0, 2.0, 3.0], GRID, Z, r"x must be strictly increasing.*entry 2 = 1 does not exceed entry 1 = 1"),
        (GRID, GRID[::-1], Z, r"y must be strictly increasing"),
        (GRID[:3], GRID, Z[:3], r"x needs at least 4 values, got 3"),
        (GRID, GRID[:3], Z[:, :3], r"y needs at least 4 values, got 3"),
        ([0.0, 1.0, np.nan, 3.0, 4.0], GRID, Z, r"x must contain only finite numbers"),
        (GRID, GRID, np.where(np.eye(5) > 0, np.inf, 0.0), r"z must contain only finite numbers"),
        (np.zeros((5, 1)), GRID, Z, r"x must be one-dimensional, got shape \(5, 1\)"),
    ],
)
def test_bad_tables_are_refused(x, y, z, match):
    with pytest.raises(ValueError, match=match):
        BicubicSpline(x, y, z)


def test_bad_orders_and_points_outside_are_refused():
    s = BicubicSpline(GRID, GRID, np.add.outer(GRID, GRID))
    with pytest.raises(ValueError, match=r"dx must be an integer in \[0, 3\], got 4"):
        s(1.0, 1.0, dx=4)
    with pytest.raises(ValueError, match=r"dy must be an integer in \[0, 3\], got -1"):
        s(np.array([1.0]), np.array([1.0]), dy=-1)
    with pytest.raises(TypeError, match=r"dx must be an integer in \[0, 3\], got 1.0"):
        s(1.0, 1.0, dx=1.0)
    with pytest.raises(ValueError, match=r"x = 4.5 lies outside the spline's table \[0.0, 4.0\]"):
        s(4.5, 1.0)
    with pytest.raises(ValueError, match=r"y = -0.5 lies outside the spline's table \[0.0, 4.0\]"):
        s(np.array([1.0, 2.0]), np.array([1.0, -0.5]))
    with pytest.raises(ValueError, match=r"x = -1.0 lies outside"):
        s(np.array([np.nan, -1.0]), 1.0)  # a NaN does not hide a point outside
    with pytest.raises(ValueError, match="shape mismatch"):
        s(np.zeros(2), np.zeros(3))


def test_knots_of_a_short_grid():
    np.testing.assert_array_equal(not_a_knot_knots(np.arange(4.0)), [0, 0, 0, 0, 3, 3, 3, 3])
    np.testing.assert_array_equal(not_a_knot_knots(np.arange(6.0)), [0, 0, 0, 0, 2, 3, 5, 5, 5, 5])
