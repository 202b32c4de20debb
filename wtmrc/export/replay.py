"""Replay a simulation's sensor readings through an exported DISCON library, call by call (ctypes).

The check of the C port: a run of the Python controller on estimated
measurements (:class:`wtmrc.measure.measured.EstimatedMeasurements`, recorded
at every sample) gives the true states and applied inputs; :func:`replay`
rebuilds what the sensors read at each sample (a fresh
:class:`wtmrc.measure.sensors.Sensors` with the run's seed, called as the
wrapper calls it: ``measure(t, omega_g, omega_r, beta, T_g)`` with the pitch
applied over the previous step), feeds those readings to the library as the
records of its call contract (:mod:`wtmrc.export.library`) and collects its
demands. Open loop: the library's demands do not act on the run.
"""

from __future__ import annotations

import ctypes
import math

import numpy as np

from wtmrc.control import avrswap
from wtmrc.measure.sensors import Sensors

__all__ = ["DisconLibrary", "replay", "replay_differences"]


class DisconLibrary:
    """A loaded DISCON library and its call arrays (float32 swap array, message buffers), allocated once.

    Parameters
    ----------
    path : str or os.PathLike
        The shared library. A library keeps its state per loaded file: one
        :class:`DisconLibrary` per file at a time.
    infile : str or os.PathLike
        Its parameter file (``accINFILE``).
    """

    def __init__(self, path, infile):
        self.lib = ctypes.CDLL(str(path))
        f = self.lib.DISCON
        f.argtypes = [ctypes.POINTER(ctypes.c_float), ctypes.POINTER(ctypes.c_int), ctypes.c_char_p,
                      ctypes.c_char_p, ctypes.c_char_p]
        f.restype = None
        self.function = f
        self.swap = (ctypes.c_float * avrswap.SWAP_SIZE)()
        self.fail = ctypes.c_int(0)
        self.infile = str(infile).encode() + b"\0"
        self.outname = ctypes.create_string_buffer(b"wtmrc", 256)
        self.message = ctypes.create_string_buffer(avrswap.MESSAGE_SIZE)
        self[avrswap.MESSAGE_LENGTH] = avrswap.MESSAGE_SIZE
        self[avrswap.INFILE_LENGTH] = len(self.infile)
        self[avrswap.OUTNAME_LENGTH] = 256

    def __setitem__(self, number: int, value: float) -> None:
        """Set record ``number`` (Bladed numbering, from 1)."""
        self.swap[number - 1] = value

    def __getitem__(self, number: int) -> float:
        return self.swap[number - 1]

    def call(self, status: int, **records) -> tuple[int, str]:
        """One call with ``STATUS = status`` and ``records`` (record name of :mod:`wtmrc.control.avrswap`: value).

        Returns ``(aviFAIL, avcMSG)``.
        """
        self[avrswap.STATUS] = status
        for name, value in records.items():
            self[getattr(avrswap, name)] = value
        self.function(self.swap, ctypes.byref(self.fail), self.infile, self.outname, self.message)
        return self.fail.value, self.message.value.decode(errors="replace")


def _pitch_records(beta: float) -> dict:
    return {"BLADE1_PITCH": beta, "BLADE2_PITCH": beta, "BLADE3_PITCH": beta}


def replay(library: DisconLibrary, result, wrapper, params) -> dict:
    """The library's demands at every sample of ``result`` (a run of ``wrapper``, recorded every sample).

    Parameters
    ----------
    library : DisconLibrary
        The exported library with its parameter file, not yet called.
    result : SimulationResult
        Recorded with ``output_dt`` equal to the sensors' sampling period, not diverged.
    wrapper : EstimatedMeasurements
        The controller of the run (its sensor settings and seed).
    params : TurbineParameters
        The run's turbine (``n_G``).

    Returns
    -------
    dict
        ``pitch`` (rad) and ``generator_torque`` (N m), the demands per sample.

    Raises
    ------
    ValueError
        For a result not recorded at every sample; RuntimeError if the library fails (its message).
    """
    dt = wrapper.period
    t = np.asarray(result.time)
    if t.size < 2 or np.max(np.abs(np.diff(t) - dt)) > 1e-9:
        raise ValueError(f"result must be recorded at every sample (output_dt = {dt:g} s)")
    op = result.info["initial_operating_point"]
    fail, msg = library.call(0, TIME=0.0, COMMUNICATION_INTERVAL=dt, GENERATOR_SPEED=op.rotor_speed * params.n_G,
                             ROTOR_SPEED=op.rotor_speed, GENERATOR_TORQUE=op.generator_torque,
                             HUB_WIND_SPEED=float(result.premise[0]), **_pitch_records(op.pitch))
    if fail < 0:
        raise RuntimeError(msg)
    sensors = Sensors(wrapper.sensor_settings, seed=wrapper.seed)
    beta_prev = op.pitch
    pitch = np.empty(t.size)
    torque = np.empty(t.size)
    for k in range(t.size):
        m = sensors.measure(float(t[k]), float(result.generator_speed[k]), float(result.rotor_speed[k]), beta_prev,
                            float(result.generator_torque[k]))
        rotor = m.rotor_speed if m.rotor_speed is not None else m.generator_speed / params.n_G
        fail, msg = library.call(1, TIME=float(t[k]), GENERATOR_SPEED=m.generator_speed, ROTOR_SPEED=rotor,
                                 GENERATOR_TORQUE=m.generator_torque, HUB_WIND_SPEED=math.nan,
                                 **_pitch_records(m.pitch))
        if fail < 0:
            raise RuntimeError(msg)
        pitch[k] = library[avrswap.DEMANDED_PITCH]
        torque[k] = library[avrswap.DEMANDED_GENERATOR_TORQUE]
        beta_prev = math.radians(float(result.pitch_deg[k]))
    library.call(-1)
    return {"pitch": pitch, "generator_torque": torque}


def replay_differences(result, replayed: dict, params) -> dict:
    """Largest differences of the library's demands from the run's applied ones: ``pitch_deg``, ``torque_pu``."""
    d_pitch = np.degrees(replayed["pitch"]) - np.asarray(result.pitch_deg)
    d_torque = (replayed["generator_torque"] - np.asarray(result.generator_torque_demand)) / params.T_g_rated
    return {"pitch_deg": float(np.max(np.abs(d_pitch))), "torque_pu": float(np.max(np.abs(d_torque)))}
