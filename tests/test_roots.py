"""Tests of wtmrc.plant.roots: Brent's method."""

import math

import pytest

from wtmrc.plant.roots import EPS, brent


class Counted:
    """``f`` that counts its evaluations."""

    def __init__(self, f):
        self.f, self.calls = f, 0

    def __call__(self, x):
        self.calls += 1
        return self.f(x)


@pytest.mark.parametrize(
    "f, a, b, root",
    [
        (lambda x: x**3 - 2 * x - 5, 2.0, 3.0, 2.0945514815423265),  # Wallis' cubic
        (lambda x: math.cos(x) - x, 0.0, 1.0, 0.7390851332151607),
        (lambda x: math.exp(x) - 1e-3, -20.0, 5.0, math.log(1e-3)),
        (lambda x: math.tanh(50 * (x - 0.3)), 2.0, -1.0, 0.3),  # bracket given high to low
        (lambda x: (x - 1.0) ** 3, 0.0, 3.3, 1.0),  # a triple root: slow for interpolation
    ],
)
@pytest.mark.parametrize("xtol", [1e-14, 1e-10])
def test_root_within_the_stated_tolerance(f, a, b, root, xtol):
    g = Counted(f)
    x = brent(g, a, b, xtol=xtol)
    assert abs(x - root) <= xtol + 4 * EPS * abs(x)
    assert g.calls <= 130


def test_faster_than_bisection_on_a_smooth_function():
    g = Counted(lambda x: x**3 - 2 * x - 5)
    brent(g, 2.0, 3.0, xtol=1e-14)
    assert g.calls <= 10  # bisection needs 47 halvings for 1e-14


def test_relative_tolerance():
    x = brent(lambda x: x - 1e6 * math.pi, 0.0, 1e7, xtol=0.0, rtol=1e-12)
    assert abs(x - 1e6 * math.pi) <= 1e-12 * 1e6 * math.pi


def test_a_sign_change_that_is_no_root_is_found_as_a_sign_change():
    x = brent(lambda x: 1.0 if x > 0.123 else -1.0, 0.0, 1.0, xtol=1e-12)
    assert abs(x - 0.123) <= 1e-12 + 4 * EPS * 0.123


def test_an_end_that_is_a_root_is_returned():
    g = Counted(lambda x: x - 2.0)
    assert brent(g, 2.0, 5.0) == 2.0 and g.calls == 2
    assert brent(lambda x: x - 5.0, 2.0, 5.0) == 5.0


def test_bad_brackets_and_tolerances_are_refused():
    with pytest.raises(ValueError, match=r"f\(a\) and f\(b\) must differ in sign: f\(0.0\) = 1.0, f\(1.0\) = 2.0"):
        brent(lambda x: x + 1.0, 0.0, 1.0)
    with pytest.raises(ValueError, match=r"must differ in sign.*nan"):
        brent(lambda x: math.nan, 0.0, 1.0)
    with pytest.raises(ValueError, match=r"the bracket \[a, b\] must be finite, got \[0.0, inf\]"):
        brent(lambda x: x, 0.0, math.inf)
    with pytest.raises(ValueError, match=r"xtol must be a finite number >= 0, got -1.0"):
        brent(lambda x: x, -1.0, 1.0, xtol=-1.0)
    with pytest.raises(ValueError, match=r"rtol must be a finite number >= 4 EPS = 8.88e-16, got 1e-20"):
        brent(lambda x: x, -1.0, 1.0, rtol=1e-20)
    with pytest.raises(TypeError, match=r"maxiter must be an integer >= 0, got 2.5"):
        brent(lambda x: x, -1.0, 1.0, maxiter=2.5)
    with pytest.raises(ValueError, match=r"maxiter must be an integer >= 0, got -1"):
        brent(lambda x: x, -1.0, 1.0, maxiter=-1)


def test_nan_during_the_search_is_refused():
    with pytest.raises(ValueError, match=r"f\(.*\) is NaN: no root can be found"):
        brent(lambda x: math.nan if 0.0 < x < 0.9 else x - 0.5, -1.0, 1.0)


def test_too_few_evaluations_raise():
    with pytest.raises(RuntimeError, match=r"no convergence in the bracket .* after the allowed evaluations"):
        brent(lambda x: (x - 1.0) ** 3, 0.0, 3.3, xtol=1e-14, maxiter=5)
