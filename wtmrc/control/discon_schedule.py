"""The pitch gain schedule of a ROSCO ``DISCON.IN`` file, and how close a tuned schedule comes to it.

ROSCO's controller reads its parameters from a ``DISCON.IN`` text file, one entry a line:
the value (or values) first, then ``!`` and the entry's name. The pitch loop's gain schedule
is ``PC_GS_n`` (the number of points), ``PC_GS_angles`` (pitch, rad), ``PC_GS_KP`` (s) and
``PC_GS_KI`` (-), for the error ``omega_g,ref - omega_g`` in rad/s (both gains negative: the
sign convention of :mod:`wtmrc.control.pi`); ``VS_ConstPower`` says whether the torque loop
holds the power constant above rated. :func:`read_discon_gain_schedule` reads these entries
and nothing else.

The package ships the two files ROSCO 2.10.6 writes with its own tuning
(``Examples/Test_Cases/NREL-5MW/DISCON.IN`` and
``Examples/Test_Cases/IEA-15-240-RWT/IEA-15-240-RWT-UMaineSemi/IEA-15-240-RWT-UMaineSemi_DISCON.IN``
of the ``rosco`` wheel, unchanged, Apache-2.0: ``wtmrc/data/NOTICE.md``) as
``wtmrc/data/rosco/NREL5MW_DISCON.IN`` and ``wtmrc/data/rosco/IEA15MW_DISCON.IN``
(:func:`shipped_discon`). :func:`schedule_agreement` compares a schedule of
:func:`wtmrc.control.tune_pitch_pi` with one of them, interpolating on pitch.
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from wtmrc._io import check_input_file
from wtmrc.exceptions import DisconFileError

__all__ = ["SHIPPED_DISCON", "DisconGainSchedule", "read_discon_gain_schedule", "read_discon_settings",
           "schedule_agreement", "shipped_discon"]

#: The shipped ``DISCON.IN`` files that ROSCO's own tuning cases write (``Examples/Tune_Cases/NREL5MW.yaml``
#: and ``IEA15MW.yaml`` of the wheel), by turbine name (in ``wtmrc/data/rosco/``): the reference of
#: ``tune_pitch_pi(..., schedule="rosco")``. For the IEA 15 MW that is the floating UMaineSemi file; the
#: file a simulation runs is the turbine file's ``discon`` (the monopile one, no platform feedback), whose
#: gains differ from it by about 1 %.
SHIPPED_DISCON = {"nrel5mw": "NREL5MW_DISCON.IN", "iea15mw": "IEA15MW_UMaineSemi_DISCON.IN"}

#: The entries :func:`read_discon_gain_schedule` needs.
_SCHEDULE_KEYS = ("PC_GS_n", "PC_GS_angles", "PC_GS_KP", "PC_GS_KI")


@dataclass(frozen=True)
class DisconGainSchedule:
    """The pitch gain schedule of a ``DISCON.IN`` file (module docstring).

    Attributes
    ----------
    pitch : ndarray
        ``PC_GS_angles``, rad (strictly increasing).
    kp : ndarray
        ``PC_GS_KP``, s.
    ki : ndarray
        ``PC_GS_KI``, dimensionless.
    constant_power : bool or None
        ``VS_ConstPower`` (``None`` if the file has no such entry).
    source : str
        The file the schedule was read from.
    """

    pitch: np.ndarray
    kp: np.ndarray
    ki: np.ndarray
    constant_power: bool | None
    source: str

    def __len__(self) -> int:
        return int(self.pitch.size)


def shipped_discon(name: str) -> Path:
    """The path of a shipped ``DISCON.IN`` (:data:`SHIPPED_DISCON`), for ``"nrel5mw"`` or ``"iea15mw"``."""
    if name not in SHIPPED_DISCON:
        raise ValueError(f"name must be one of {tuple(SHIPPED_DISCON)}, got {name!r}")
    return Path(str(resources.files("wtmrc").joinpath("data", "rosco", SHIPPED_DISCON[name])))


def _entries(text: str) -> dict[str, list[str]]:
    """``name -> value tokens`` of every ``values ! NAME ...`` line."""
    entries = {}
    for line in text.splitlines():
        values, bang, comment = line.partition("!")
        words = comment.split()
        if bang and words and values.strip():
            entries.setdefault(words[0], values.split())
    return entries


def read_discon_settings(path, names) -> list[dict]:
    """The entries ``names`` of a ``DISCON.IN`` file with what the file says they mean.

    Parameters
    ----------
    path : str or pathlib.Path
    names : sequence of str
        Entry names (``"SS_Mode"``, ``"VS_ConstPower"``, ...).

    Returns
    -------
    list of dict
        Per name, in order: ``name``, ``value`` (the entry's text) and ``meaning`` (the file's own
        comment after the name, without its leading dash).

    Raises
    ------
    DisconFileError
        For a file without one of ``names``.
    """
    source = check_input_file("path", path, what="the DISCON.IN file")
    rows = {}
    for line in source.read_text(encoding="utf-8", errors="replace").splitlines():
        values, bang, comment = line.partition("!")
        words = comment.split(None, 1)
        if bang and words and values.strip() and words[0] not in rows:
            rows[words[0]] = {"name": words[0], "value": " ".join(values.split()),
                              "meaning": words[1].strip().lstrip("-").strip() if len(words) > 1 else ""}
    missing = [n for n in names if n not in rows]
    if missing:
        raise DisconFileError(f"{source}: no entry {', '.join(missing)}")
    return [rows[n] for n in names]


def _numbers(entries, key, source) -> np.ndarray:
    try:
        return np.array([float(x) for x in entries[key]])
    except ValueError:
        raise DisconFileError(f"{source}: {key}: must be numbers, got {' '.join(entries[key])!r}") from None


def read_discon_gain_schedule(path) -> DisconGainSchedule:
    """Read the pitch gain schedule (``PC_GS_*``) and ``VS_ConstPower`` of a ``DISCON.IN`` file.

    Parameters
    ----------
    path : str or pathlib.Path
        A ``DISCON.IN`` file (:func:`shipped_discon` gives the shipped ones).

    Returns
    -------
    DisconGainSchedule

    Raises
    ------
    ValueError
        If the file cannot be read.
    DisconFileError
        (a :class:`ValueError`) naming the file and the entry: an entry of the schedule
        missing or not numeric, a table whose length is not ``PC_GS_n``, angles not strictly
        increasing.
    """
    p = check_input_file("path", path, what="the DISCON.IN file")
    source = str(p)
    entries = _entries(p.read_text(encoding="utf-8", errors="replace"))
    missing = [k for k in _SCHEDULE_KEYS if k not in entries]
    if missing:
        raise DisconFileError(f"{source}: no {', '.join(missing)} entry: not a DISCON.IN with a pitch gain "
                              f"schedule (it needs {', '.join(_SCHEDULE_KEYS)})")
    n = _numbers(entries, "PC_GS_n", source)
    if n.size != 1 or n[0] != int(n[0]) or n[0] < 1:
        raise DisconFileError(f"{source}: PC_GS_n: must be one positive integer, got {' '.join(entries['PC_GS_n'])!r}")
    tables = {k: _numbers(entries, k, source) for k in _SCHEDULE_KEYS[1:]}
    for key, values in tables.items():
        if values.size != int(n[0]):
            raise DisconFileError(f"{source}: {key}: has {values.size} values, PC_GS_n says {int(n[0])}")
    if np.any(np.diff(tables["PC_GS_angles"]) <= 0):
        raise DisconFileError(f"{source}: PC_GS_angles: must be strictly increasing")
    constant_power = None
    if "VS_ConstPower" in entries:
        constant_power = bool(_numbers(entries, "VS_ConstPower", source)[0])
    return DisconGainSchedule(pitch=tables["PC_GS_angles"], kp=tables["PC_GS_KP"], ki=tables["PC_GS_KI"],
                              constant_power=constant_power, source=source)


def schedule_agreement(schedule, reference: DisconGainSchedule, *, floor: float = 0.1) -> dict:
    """How close ``schedule`` (a :class:`wtmrc.control.PIGainSchedule`) comes to ``reference``.

    ``schedule``'s gains are interpolated on pitch at the reference's angles
    (:meth:`~wtmrc.control.PIGainSchedule.gains`; end values held). Returns

    * ``kp_max_rel``, ``ki_max_rel``: the largest ``|gain / reference - 1|`` over the points
      whose reference ``|K_P|`` (for ``K_P``) is at least ``floor`` times its largest (a
      schedule whose ``K_P`` changes sign, as ROSCO's IEA 15 MW does near 22 m/s, has a
      relative difference without meaning at the crossing); ``K_I`` over all points;
    * ``kp_max_of_peak``: the largest ``|K_P - K_P,ref|`` over all points, divided by the
      largest ``|K_P,ref|``;
    * ``pitch_max_abs``: the largest pitch difference (rad) when both have as many points,
      else ``None``.
    """
    kp, ki = schedule.gains(reference.pitch)
    peak = float(np.max(np.abs(reference.kp)))
    big = np.abs(reference.kp) >= floor * peak
    same = len(schedule.pitch) == len(reference)
    return {
        "kp_max_rel": float(np.max(np.abs(kp[big] / reference.kp[big] - 1.0))),
        "ki_max_rel": float(np.max(np.abs(ki / reference.ki - 1.0))),
        "kp_max_of_peak": float(np.max(np.abs(kp - reference.kp)) / peak),
        "pitch_max_abs": float(np.max(np.abs(np.asarray(schedule.pitch) - reference.pitch))) if same else None,
    }
