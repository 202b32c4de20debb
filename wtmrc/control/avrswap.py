"""The records of the Bladed-style DISCON interface that wtmrc writes and reads.

A DISCON controller is a shared library with one C entry point,
``DISCON(float *avrSWAP, int *aviFAIL, char *accINFILE, char *avcOUTNAME,
char *avcMSG)``, which OpenFAST's ServoDyn, Bladed and QBlade call once per
communication interval (HAWC2 through DTU's wrapper). ``avrSWAP`` is an array
of 32-bit floats; its records are numbered from 1 in Bladed's documentation
(Bladed User Manual, Appendix A, "External controller interface"), and this
module keeps those numbers: the C index of record ``n`` is ``n - 1``.

:data:`RECORDS` lists every record that wtmrc's simulator fills before a call
(``direction="in"``) and every record it reads back (``direction="out"``), with
its unit. The numbers are the ones NREL's ROSCO reads and writes
(``ReadSetParameters.f90``, ``Controllers.f90`` of ROSCO 2.10), so a library
that runs in OpenFAST runs here with the same meaning of every record. Records
that the 3-DOF plant has no value for (tower-top accelerations, blade root
moments, yaw) are written as 0, as a rigid, aligned turbine would measure.

Status
------
Record 1 (``STATUS``) is 0 at the first call (the library reads its parameter
file and initialises), 1 while running and -1 at the last call. ``aviFAIL``
returned negative stops the simulation with the library's ``avcMSG``;
positive is a warning.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = [
    "RECORDS",
    "Record",
    "SWAP_SIZE",
    "MESSAGE_SIZE",
    "by_name",
    "STATUS",
    "TIME",
    "COMMUNICATION_INTERVAL",
    "BLADE1_PITCH",
    "MIN_PITCH",
    "MAX_PITCH",
    "MIN_PITCH_RATE",
    "MAX_PITCH_RATE",
    "PITCH_ACTUATOR_TYPE",
    "DEMANDED_PITCH_CURRENT",
    "SHAFT_POWER",
    "ELECTRICAL_POWER",
    "GENERATOR_SPEED",
    "ROTOR_SPEED",
    "GENERATOR_TORQUE",
    "YAW_ERROR",
    "HUB_WIND_SPEED",
    "PITCH_CONTROL_TYPE",
    "BLADE2_PITCH",
    "BLADE3_PITCH",
    "GENERATOR_CONTACTOR",
    "SHAFT_BRAKE",
    "DEMANDED_BLADE1_PITCH",
    "DEMANDED_BLADE2_PITCH",
    "DEMANDED_BLADE3_PITCH",
    "DEMANDED_PITCH",
    "DEMANDED_PITCH_RATE",
    "DEMANDED_GENERATOR_TORQUE",
    "DEMANDED_YAW_RATE",
    "MESSAGE_LENGTH",
    "INFILE_LENGTH",
    "OUTNAME_LENGTH",
    "PITCH_OVERRIDE",
    "TORQUE_OVERRIDE",
    "AZIMUTH",
    "NUMBER_OF_BLADES",
    "LOG_COUNT",
]

#: Length of the swap array wtmrc allocates (float32 records). ROSCO reads
#: records up to 1018 when a floating platform's motions are passed; 3000 leaves
#: room for any library that logs channels after record 63's offset.
SWAP_SIZE = 3000

#: Characters of ``avcMSG`` offered to the library (record 49), including the
#: terminating NUL.
MESSAGE_SIZE = 1024


@dataclass(frozen=True)
class Record:
    """One avrSWAP record.

    Attributes
    ----------
    number : int
        Bladed's record number, from 1 (the C index is ``number - 1``).
    name : str
        This module's constant for it.
    unit : str
        SI unit, or ``"-"``.
    direction : {"in", "out"}
        ``"in"``: the simulator writes it before the call; ``"out"``: the
        library writes it and the simulator reads it after.
    description : str
        What it holds.
    """

    number: int
    name: str
    unit: str
    direction: str
    description: str

    @property
    def index(self) -> int:
        """Zero-based index into the swap array."""
        return self.number - 1


# Bladed record numbers (from 1), one constant per record of RECORDS.
STATUS = 1
TIME = 2
COMMUNICATION_INTERVAL = 3
BLADE1_PITCH = 4
MIN_PITCH = 6
MAX_PITCH = 7
MIN_PITCH_RATE = 8
MAX_PITCH_RATE = 9
PITCH_ACTUATOR_TYPE = 10
DEMANDED_PITCH_CURRENT = 11
SHAFT_POWER = 14
ELECTRICAL_POWER = 15
GENERATOR_SPEED = 20
ROTOR_SPEED = 21
GENERATOR_TORQUE = 23
YAW_ERROR = 24
HUB_WIND_SPEED = 27
PITCH_CONTROL_TYPE = 28
BLADE2_PITCH = 33
BLADE3_PITCH = 34
GENERATOR_CONTACTOR = 35
SHAFT_BRAKE = 36
DEMANDED_BLADE1_PITCH = 42
DEMANDED_BLADE2_PITCH = 43
DEMANDED_BLADE3_PITCH = 44
DEMANDED_PITCH = 45
DEMANDED_PITCH_RATE = 46
DEMANDED_GENERATOR_TORQUE = 47
DEMANDED_YAW_RATE = 48
MESSAGE_LENGTH = 49
INFILE_LENGTH = 50
OUTNAME_LENGTH = 51
PITCH_OVERRIDE = 55
TORQUE_OVERRIDE = 56
AZIMUTH = 60
NUMBER_OF_BLADES = 61
LOG_COUNT = 65


#: Every record wtmrc writes (``"in"``) or reads (``"out"``), by number.
RECORDS = (
    Record(STATUS, "STATUS", "-", "in", "0 first call, 1 running, -1 last call"),
    Record(TIME, "TIME", "s", "in", "current simulation time"),
    Record(COMMUNICATION_INTERVAL, "COMMUNICATION_INTERVAL", "s", "in", "time between two calls"),
    Record(BLADE1_PITCH, "BLADE1_PITCH", "rad", "in", "measured pitch angle of blade 1"),
    Record(MIN_PITCH, "MIN_PITCH", "rad", "in", "minimum pitch angle"),
    Record(MAX_PITCH, "MAX_PITCH", "rad", "in", "maximum pitch angle"),
    Record(MIN_PITCH_RATE, "MIN_PITCH_RATE", "rad/s", "in", "minimum pitch rate (most negative)"),
    Record(MAX_PITCH_RATE, "MAX_PITCH_RATE", "rad/s", "in", "maximum pitch rate"),
    Record(PITCH_ACTUATOR_TYPE, "PITCH_ACTUATOR_TYPE", "-", "in", "0: the library demands a pitch angle"),
    Record(DEMANDED_PITCH_CURRENT, "DEMANDED_PITCH_CURRENT", "rad", "in", "the pitch demand the plant is applying"),
    Record(SHAFT_POWER, "SHAFT_POWER", "W", "in", "measured shaft power, low-speed shaft torque times rotor speed"),
    Record(ELECTRICAL_POWER, "ELECTRICAL_POWER", "W", "in", "measured electrical power output"),
    Record(GENERATOR_SPEED, "GENERATOR_SPEED", "rad/s", "in", "measured generator speed"),
    Record(ROTOR_SPEED, "ROTOR_SPEED", "rad/s", "in", "measured rotor speed"),
    Record(GENERATOR_TORQUE, "GENERATOR_TORQUE", "N m", "in", "measured generator torque"),
    Record(YAW_ERROR, "YAW_ERROR", "rad", "in", "measured yaw error (0: the rotor faces the wind)"),
    Record(HUB_WIND_SPEED, "HUB_WIND_SPEED", "m/s", "in", "hub-height wind speed"),
    Record(PITCH_CONTROL_TYPE, "PITCH_CONTROL_TYPE", "-", "in", "0: collective pitch"),
    Record(BLADE2_PITCH, "BLADE2_PITCH", "rad", "in", "measured pitch angle of blade 2"),
    Record(BLADE3_PITCH, "BLADE3_PITCH", "rad", "in", "measured pitch angle of blade 3"),
    Record(MESSAGE_LENGTH, "MESSAGE_LENGTH", "-", "in", "characters available in avcMSG, with the NUL"),
    Record(INFILE_LENGTH, "INFILE_LENGTH", "-", "in", "characters of accINFILE, with the NUL"),
    Record(OUTNAME_LENGTH, "OUTNAME_LENGTH", "-", "in", "characters of avcOUTNAME, with the NUL"),
    Record(AZIMUTH, "AZIMUTH", "rad", "in", "rotor azimuth angle"),
    Record(NUMBER_OF_BLADES, "NUMBER_OF_BLADES", "-", "in", "number of blades"),
    Record(GENERATOR_CONTACTOR, "GENERATOR_CONTACTOR", "-", "out", "1: the variable-speed generator is connected"),
    Record(SHAFT_BRAKE, "SHAFT_BRAKE", "-", "out", "0: shaft brake off"),
    Record(DEMANDED_BLADE1_PITCH, "DEMANDED_BLADE1_PITCH", "rad", "out", "demanded pitch of blade 1 (individual pitch)"),
    Record(DEMANDED_BLADE2_PITCH, "DEMANDED_BLADE2_PITCH", "rad", "out", "demanded pitch of blade 2 (individual pitch)"),
    Record(DEMANDED_BLADE3_PITCH, "DEMANDED_BLADE3_PITCH", "rad", "out", "demanded pitch of blade 3 (individual pitch)"),
    Record(DEMANDED_PITCH, "DEMANDED_PITCH", "rad", "out", "demanded collective pitch angle"),
    Record(DEMANDED_PITCH_RATE, "DEMANDED_PITCH_RATE", "rad/s", "out", "demanded collective pitch rate (unused: position actuator)"),
    Record(DEMANDED_GENERATOR_TORQUE, "DEMANDED_GENERATOR_TORQUE", "N m", "out", "demanded generator torque"),
    Record(DEMANDED_YAW_RATE, "DEMANDED_YAW_RATE", "rad/s", "out", "demanded nacelle yaw rate (unused: no yaw)"),
    Record(PITCH_OVERRIDE, "PITCH_OVERRIDE", "-", "out", "0: the library's pitch demand is used"),
    Record(TORQUE_OVERRIDE, "TORQUE_OVERRIDE", "-", "out", "0: the library's torque demand is used"),
    Record(LOG_COUNT, "LOG_COUNT", "-", "out", "number of logging channels the library returns"),
)


def by_name(name: str) -> Record:
    """The record called ``name`` (one of :data:`RECORDS`' names)."""
    for record in RECORDS:
        if record.name == name:
            return record
    allowed = ", ".join(r.name for r in RECORDS)
    raise ValueError(f"avrSWAP record name={name!r} is unknown; allowed: {allowed}")
