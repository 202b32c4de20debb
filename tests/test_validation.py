"""Tests of wtmrc._validation: numbers that are not numbers, integers, size limits (issue 10)."""

from __future__ import annotations

import numpy as np
import pytest

from wtmrc._validation import MAX_RUNS, MAX_SIM_STEPS, as_vector, check_finite, check_positive, check_size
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
