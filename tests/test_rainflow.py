"""Tests of wtmrc.study.rainflow: the compiled rainflow count against the ASTM example and the PyPI package.

The reference implementation is the PyPI package ``rainflow`` (3.2.0, pinned in environment.txt),
which implements ASTM E1049-85 (2011), section 5.4.4; the damage sum must equal the one built
from its cycles bit for bit, so that the damage-equivalent loads of every campaign stay the same.
"""

from __future__ import annotations

import numpy as np
import pytest
import rainflow

from wtmrc.study.rainflow import _damage, rainflow_damage


def _package_damage(load, m):
    damage = 0.0
    for rng, _mean, count, _i0, _i1 in rainflow.extract_cycles(load):
        if rng > 0.0:
            damage += count * rng**m
    return damage


def test_the_astm_e1049_example():
    # ASTM E1049-85 (2011), 5.4.4: ranges 3 (0.5), 4 (1.5), 6 (0.5), 8 (1.0), 9 (0.5)
    y = [-2, 1, -3, 5, -1, 3, -4, 4, -2]
    assert rainflow_damage(y, 4.0) == 0.5 * 3**4 + 1.5 * 4**4 + 0.5 * 6**4 + 1.0 * 8**4 + 0.5 * 9**4
    assert rainflow_damage(y, 1.0) == 0.5 * 3 + 1.5 * 4 + 0.5 * 6 + 1.0 * 8 + 0.5 * 9


@pytest.mark.parametrize("load", [[], [1.0], [1.0, 2.0], [3.0, 3.0, 3.0], [0, 1, 1, 0, 0, 2, 2], [1, 1, 2, 2, 1, 1]])
def test_short_and_flat_signals_count_as_the_package_does(load):
    load = np.array(load, dtype=float)
    assert rainflow_damage(load, 4.0) == _package_damage(load, 4.0)


@pytest.mark.parametrize("m", [1.0, 3.0, 4.0, 10.0])
def test_random_signals_give_the_packages_damage_bit_for_bit(m):
    rng = np.random.default_rng(7)
    for n in (3, 4, 7, 50, 2000):
        for k in range(30):
            x = rng.normal(size=n)
            x = np.round(x, 1) if k % 3 == 0 else x   # plateaus: equal neighbours
            x = np.cumsum(x) if k % 2 == 0 else x     # long cycles holding short ones
            expected = _package_damage(x, m)
            assert rainflow_damage(x, m) == expected
            assert _damage(x, m) == expected          # the uncompiled code: the same numbers
