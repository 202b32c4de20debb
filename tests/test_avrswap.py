"""The DISCON record table: Bladed's numbers, once each, and ROSCO's meaning of them."""

import pytest

from wtmrc.control import avrswap


def test_every_record_is_its_constant():
    for record in avrswap.RECORDS:
        assert getattr(avrswap, record.name) == record.number
        assert record.index == record.number - 1


def test_numbers_and_names_are_unique_and_directions_known():
    numbers = [r.number for r in avrswap.RECORDS]
    names = [r.name for r in avrswap.RECORDS]
    assert len(set(numbers)) == len(numbers)
    assert len(set(names)) == len(names)
    assert {r.direction for r in avrswap.RECORDS} == {"in", "out"}
    assert max(numbers) < avrswap.SWAP_SIZE


def test_rosco_numbers():
    # NREL ROSCO 2.10 ReadSetParameters.f90 (ReadAvrSWAP) and Controllers.f90: the records it reads and writes
    assert (avrswap.GENERATOR_SPEED, avrswap.ROTOR_SPEED, avrswap.HUB_WIND_SPEED) == (20, 21, 27)
    assert (avrswap.BLADE1_PITCH, avrswap.BLADE2_PITCH, avrswap.BLADE3_PITCH) == (4, 33, 34)
    assert (avrswap.DEMANDED_PITCH, avrswap.DEMANDED_GENERATOR_TORQUE) == (45, 47)
    assert (avrswap.PITCH_OVERRIDE, avrswap.TORQUE_OVERRIDE) == (55, 56)


def test_unknown_name_is_a_clear_error():
    assert avrswap.by_name("TIME").number == 2
    with pytest.raises(ValueError, match="name='SPEED' is unknown; allowed: STATUS"):
        avrswap.by_name("SPEED")
