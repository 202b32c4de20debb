"""Tests of wtmrc.study.pole_analysis that need no design (the frozen loops of a designed law: test_envelope.py)."""

from types import SimpleNamespace

import pytest

from wtmrc.plant.turbine import Aerodynamics, nrel5mw
from wtmrc.study.pole_analysis import frozen_trajectory_poles


@pytest.mark.parametrize("speeds, match", [
    ([2.0, 8.0], r"wind_speeds must lie in the strategy's range \[3\.187, 25\] m/s, got 2 to 8 m/s"),
    ([12.0, 26.0], r"range \[3\.187, 25\] m/s, got 12 to 26 m/s"),
    ([], r"wind_speeds must hold at least one wind speed"),
])
def test_frozen_trajectory_refuses_wind_speeds_outside_the_strategy_before_any_work(speeds, match):
    law = SimpleNamespace(aero=Aerodynamics(nrel5mw()))  # nothing else is read before the check
    with pytest.raises(ValueError, match=match):
        frozen_trajectory_poles(law, speeds)
