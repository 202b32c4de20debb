"""One DISCON call as flat functions on a run's row: what both the Python loop and the kernel do.

A :class:`wtmrc.control.discon.DisconController` keeps everything of a run that is not the
library's own state in one float row (the layout ``D_*`` below): the addresses of the
library's entry point and of the five buffers it is called with, the call counter, the
communication interval in steps, the held demands, the azimuth, the constants of the records,
and what the library answered (a failure, the first warning). The functions here fill the
records before a call (:func:`discon_records`), decide whether a step calls the library
(:func:`discon_due`) and take the answer back (:func:`discon_answer`). They are written once
and run two ways: as plain Python on numpy views of the ``ctypes`` buffers (the class's own
:meth:`~wtmrc.control.discon.DisconController.command`), and compiled by the simulator's kernel
(:mod:`wtmrc.sim.kernel`), which calls the library's entry point itself from compiled code.

The buffers are the library's: ``sw`` the swap array (float32, :data:`wtmrc.control.avrswap.SWAP_SIZE`
records), ``fail`` ``aviFAIL`` (one int32), ``message`` ``avcMSG`` and ``warning`` a copy of the
message of the first warning (bytes, :data:`wtmrc.control.avrswap.MESSAGE_SIZE`). The row stores
the buffers' addresses as floats: a float64 holds every integer below 2**53 exactly, and user-space
addresses on 64-bit Linux, macOS and Windows lie below 2**48 (:func:`check_address`).
"""

from __future__ import annotations

import math

from wtmrc.control import avrswap as R

__all__ = ["D_SIZE", "DISCON_FUNCTIONS", "check_address", "discon_answer", "discon_due", "discon_records"]

#: Offsets in a DISCON run's row: the addresses of ``DISCON``, ``avrSWAP``, ``aviFAIL``, ``accINFILE``,
#: ``avcOUTNAME``, ``avcMSG`` and the warning copy; the number of commands so far; the communication
#: interval in simulator steps (0 while unknown); whether the first command calls the library; the
#: azimuth, rad; the interval, s; the applied pitch, rad, and the hub wind speed, m/s, of the step;
#: the held demands (pitch, rad; torque, N m); the shaft constants ``n_G^2 k_S``, ``n_G^2 d_S``,
#: ``1 / n_G`` and ``eta_el``; a failure's ``aviFAIL``, time and STATUS (0: none); warned (0: no, 1:
#: not yet shown, 2: shown) and the time of the first warning; on measured signals (the sensor
#: wrapper's compiled form): whether a rotor-speed sensor exists (else the rotor speed reads as the
#: measured generator speed over ``n_G``), ``n_G``, and the sensors' sample period in steps.
(D_FN, D_SWAP, D_FAIL_BUF, D_INFILE, D_OUTNAME, D_MESSAGE, D_WARNING, D_STEP, D_EVERY, D_SAMPLE_AT_START,
 D_AZIMUTH, D_INTERVAL, D_BETA, D_V, D_PITCH_DEMAND, D_TORQUE_DEMAND, D_SHAFT_K, D_SHAFT_D, D_INV_N, D_ETA,
 D_FAIL, D_FAIL_T, D_FAIL_STATUS, D_WARNED, D_WARN_T, D_ROTOR_MEASURED, D_N_G, D_SAMPLE_EVERY) = range(28)
#: Length of a DISCON run's row.
D_SIZE = 28
#: The largest address a row holds exactly (a float64's integers).
MAX_ADDRESS = 2**53

# zero-based indices of the records written on every call and read after it
I_STATUS, I_TIME = R.STATUS - 1, R.TIME - 1
I_PITCH1, I_PITCH2, I_PITCH3 = R.BLADE1_PITCH - 1, R.BLADE2_PITCH - 1, R.BLADE3_PITCH - 1
I_PITCH_NOW, I_P_SHAFT, I_P_EL = R.DEMANDED_PITCH_CURRENT - 1, R.SHAFT_POWER - 1, R.ELECTRICAL_POWER - 1
I_W_G, I_W_R, I_T_G, I_V = R.GENERATOR_SPEED - 1, R.ROTOR_SPEED - 1, R.GENERATOR_TORQUE - 1, R.HUB_WIND_SPEED - 1
I_AZIMUTH = R.AZIMUTH - 1
I_OUT_PITCH, I_OUT_TORQUE = R.DEMANDED_PITCH - 1, R.DEMANDED_GENERATOR_TORQUE - 1
TWO_PI = 2.0 * math.pi


def check_address(name: str, address: int) -> float:
    """``address`` as the float the row stores, if a float64 holds it exactly (else ``OverflowError``)."""
    if not 0 < address < MAX_ADDRESS:
        raise OverflowError(f"the address of {name}, {address:#x}, does not fit a DISCON row's float64 exactly")
    return float(address)


def discon_due(row) -> bool:
    """Count this command; whether it calls the library (else the held demands stand).

    The first command (at ``t = 0``) calls only if ``row[D_SAMPLE_AT_START]`` (the sensor wrapper's
    sample 0); later ones every ``row[D_EVERY]`` commands (which must be known then).
    """
    step = row[D_STEP]
    row[D_STEP] = step + 1.0
    if step == 0.0:
        return row[D_SAMPLE_AT_START] != 0.0
    return step % row[D_EVERY] == 0.0


def discon_records(row, sw, fail, status, t, w_r, w_g, dth, w_g_read, w_r_read, beta_read, T_g_read):
    """Fill the records of one call (:class:`~wtmrc.control.discon.DisconController`'s table) and clear ``aviFAIL``.

    ``w_r, w_g, dth``: the true rotor and generator speed and torsion (for the shaft power);
    ``*_read``: what the sensors read (the true values on ideal measurements). The applied pitch,
    the wind and the azimuth come from the row.
    """
    sw[I_STATUS] = status
    sw[I_TIME] = t
    sw[I_PITCH1] = beta_read
    sw[I_PITCH2] = beta_read
    sw[I_PITCH3] = beta_read
    sw[I_PITCH_NOW] = row[D_BETA]
    sw[I_P_SHAFT] = (row[D_SHAFT_K] * dth + row[D_SHAFT_D] * (w_r - w_g * row[D_INV_N])) * w_r
    sw[I_P_EL] = row[D_ETA] * T_g_read * w_g_read
    sw[I_W_G] = w_g_read
    sw[I_W_R] = w_r_read
    sw[I_T_G] = T_g_read
    sw[I_V] = row[D_V]
    sw[I_AZIMUTH] = row[D_AZIMUTH]
    fail[0] = 0


def discon_answer(row, sw, fail, message, warning, status, t, w_r) -> bool:
    """Take a call's answer into the row; False if the library failed (``aviFAIL < 0``).

    A failure keeps its ``aviFAIL``, time and STATUS in the row (the caller raises with the
    library's message, still in ``message``). The first warning (``aviFAIL > 0``) copies the
    message into ``warning`` and keeps its time. Otherwise the azimuth advances by the true rotor
    speed ``w_r`` over one interval and the demands (records 45, 47) become the held ones.
    """
    f = fail[0]
    if f < 0:
        row[D_FAIL] = f
        row[D_FAIL_T] = t
        row[D_FAIL_STATUS] = status
        return False
    if f > 0 and row[D_WARNED] == 0.0:
        row[D_WARNED] = 1.0
        row[D_WARN_T] = t
        for i in range(len(warning)):
            warning[i] = message[i]
    row[D_AZIMUTH] = (row[D_AZIMUTH] + w_r * row[D_INTERVAL]) % TWO_PI
    row[D_PITCH_DEMAND] = sw[I_OUT_PITCH]
    row[D_TORQUE_DEMAND] = sw[I_OUT_TORQUE]
    return True


#: The functions the kernel compiles (in this order).
DISCON_FUNCTIONS = ("discon_due", "discon_records", "discon_answer")
