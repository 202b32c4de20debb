"""Tests of wtmrc._validation: numbers that are not numbers, integers, size limits (issue 10)."""

from __future__ import annotations

import numpy as np
import pytest

from wtmrc._validation import MAX_RUNS, MAX_SIM_STEPS, as_stack, as_vector, check_finite, check_positive, check_size
from wtmrc.plant.turbine import TurbineParameters


@pytest.mark.parametrize("value, match", [("16", "got the string '16'"), (True, "got the bool True"),
                                          (np.bool_(False), "got the bool"), (b"1", "got the string b'1'")])
def test_strings_and_bools_are_not_numbers(value, match):
    with pytest.raises(TypeError, match=f"x must be a finite number, {match}"):
        check_finite("x", value)
    with pytest.raises(TypeError, match="x must be a finite number"):
        check_positive("x", value)


def test_turbine_parameters_refuse_a_bool_inertia():
    # issue 10, item 9: TurbineParameters(J_r=True) was taken as 1 kg m^2
    with pytest.raises(TypeError, match=r"J_r must be a number, got True \(a boolean\)"):
        TurbineParameters(J_r=True)


def test_check_size_names_the_limit():
    assert check_size("runs", 10, MAX_RUNS, "a x b") == 10
    with pytest.raises(ValueError, match=r"too many runs: a x b = 1e\+11, the limit is 100,000"):
        check_size("runs", 1e11, MAX_RUNS, "a x b")
    with pytest.raises(ValueError, match="too many steps"):
        check_size("steps", float("inf"), MAX_SIM_STEPS, "duration / dt")


@pytest.mark.parametrize("value, what", [("16", "the string '16'"), (True, "the bool True"), (object, "<class")])
def test_a_wrong_type_is_a_type_error(value, what):
    # TypeError by Python's convention; a value of the right type outside what is allowed is a ValueError
    with pytest.raises(TypeError, match=f"x must be a finite number, got {what}") as info:
        check_finite("x", value)
    assert not isinstance(info.value, ValueError)
    with pytest.raises(TypeError, match="v must be a vector of numbers"):
        as_vector("v", ["a", "b"])


def test_a_stack_of_matrices():
    one = as_stack("A", [[1.0, 2.0], [3.0, 4.0]], n_rules=None, shape=(2, 2))
    assert one.shape == (1, 2, 2) and one.dtype == float
    assert as_stack("B", np.zeros((3, 2, 1)), n_rules=3, shape=(2, None)).shape == (3, 2, 1)
    with pytest.raises(TypeError, match="A must be an array of numbers, got 'x'"):
        as_stack("A", "x", n_rules=None, shape=(2, 2))
    with pytest.raises(ValueError, match=r"A must be a stack of matrices with shape \(N, 2, 2\), got shape \(2,\)"):
        as_stack("A", [1.0, 2.0], n_rules=None, shape=(2, 2))
    with pytest.raises(ValueError, match=r"B must have shape \('N', 2, 'any'\), got shape \(3, 1, 1\)"):
        as_stack("B", np.zeros((3, 1, 1)), n_rules=3, shape=(2, None))
    with pytest.raises(ValueError, match="B must hold 3 submodels, got 2"):
        as_stack("B", np.zeros((2, 2, 1)), n_rules=3, shape=(2, None))
    with pytest.raises(ValueError, match="C must contain only finite numbers"):
        as_stack("C", [[np.nan]], n_rules=1, shape=(1, 1))
