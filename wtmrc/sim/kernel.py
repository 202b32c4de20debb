"""The simulator's integration loop and the built-in controllers as one kernel source.

:func:`run_batch` integrates ``N`` runs, one after another (each its own time
loop and divergence flag), with the fixed-step RK4 scheme,
the sampled-and-held input, the actuator limits and the grid-fault treatments
that :func:`wtmrc.sim.simulate` documents. Everything is fed with arrays
(:mod:`wtmrc.sim` prepares them); the kernel allocates nothing.

The same source runs three ways:

* compiled with numba (:func:`compiled`, built at its first call, so that importing this
  module imports no numba; ``njit(cache=True)``), for the built-in controller kinds
  (``KIND_MRC``: :class:`wtmrc.control.mrc_controller.MRCPDCController`,
  ``KIND_PI``: :class:`wtmrc.control.pi.PIBaseline`). The control laws are
  :mod:`wtmrc.control.laws`' (compiled copies of its functions, built here
  from their code objects); the leaf functions they and the loop call are the
  package's own (:func:`wtmrc.plant.models.plant_rhs`,
  :func:`wtmrc.plant.memberships.segment`, :func:`wtmrc.design.pdc.law_command`,
  :func:`wtmrc.control.partial_load.partial_load_torque`,
  :func:`wtmrc.control.partial_load.derated_torque_reference`,
  :func:`wtmrc.plant.operating_strategy.torque_law`), compiled here;
  A DISCON library (``KIND_DISCON``: :class:`wtmrc.control.discon.DisconController`,
  ``KIND_DISCON_MEASURED``: :class:`wtmrc.measure.discon_sensors.MeasuredDiscon` around it)
  runs compiled too: its row holds the addresses of the library's entry point and buffers,
  and the kernel fills the records, calls the entry point through its address and reads
  the demands (:func:`discon_command`, with :mod:`wtmrc.control.discon_step`'s steps);
* the same compiled :func:`run_batch` ahead of time, as an extension module
  (:func:`library_run_batch`, :mod:`wtmrc.sim.aot`): every compiled batch runs it (on one
  thread, or on Python threads over blocks of its runs), and a process that loads it imports
  no numba;
* as plain Python (:data:`PY`, a twin of every function of this module built
  from the same code objects, the leaf functions and the laws uncompiled), for
  any other :class:`wtmrc.control.protocol.Controller` (``KIND_PYTHON``):
  the loop then calls the controller's methods. The Python protocol methods of
  :class:`~wtmrc.control.mrc_controller.MRCPDCController` and
  :class:`~wtmrc.control.pi.PIBaseline` call :mod:`wtmrc.control.laws` directly.

Without numba installed (or with ``WTMRC_NO_JIT=1``) every run takes the
Python path; results are the same to rounding. So does, if asked
(``simulate(..., while_building="python")``, as ``wtmrc simulate`` asks), a short batch of the
built-in laws while the library is being built in another process (:func:`library_pending`,
:data:`PYTHON_WHILE_BUILDING_STEPS`): the first ``wtmrc simulate`` after an install then
answers in seconds instead of waiting for the build.
"""

from __future__ import annotations

import ctypes
import functools
import hashlib
import importlib.util
import logging
import math
import os
import sys
import types

import numpy as np

from wtmrc.control import avrswap as _avrswap
from wtmrc.control import discon_step as _discon_step
from wtmrc.control import laws as _laws
from wtmrc.control import speed_filter as _speed_filter
from wtmrc.control.discon_step import (
    D_BETA, D_FAIL_BUF, D_FN, D_INFILE, D_MESSAGE, D_N_G, D_OUTNAME, D_PITCH_DEMAND, D_ROTOR_MEASURED, D_SAMPLE_EVERY,
    D_STEP, D_SWAP, D_TORQUE_DEMAND, D_V, D_WARNING,
)
from wtmrc.control.laws import (  # noqa: F401
    ESTIMATED, KIND_DISCON, KIND_DISCON_MEASURED, KIND_MRC, KIND_MRC_EST, KIND_PI, KIND_PI_EST, KIND_PYTHON,
)
from wtmrc.control.partial_load import derated_torque_reference as _derate_py
from wtmrc.control.partial_load import partial_load_torque as _plt_py
from wtmrc.design.pdc import law_command as _law_command_py
from wtmrc.measure import steps as _steps
from wtmrc.measure.steps import (
    E_ACT, E_C, E_DEL, E_DT, E_HAVE_IN, E_INN, E_LOST, E_LOST_AFTER, E_LOST_B, E_LOST_SINCE, E_LOST_T, E_LOST_V,
    E_LOST_W, E_M, E_NR, E_NS, E_O_CEN, E_O_HIST, E_O_K, E_O_NOISE, E_O_RAW, E_PIN, E_Q, E_ROW, E_SF, E_SF_A,
    E_SF_B, E_SF_U, E_SF_Y, E_SIG, E_SINCE, E_TIN, E_X, E_XH, E_Y, E_YROW, E_Z, E_ZG, N_HISTORY,
)
from wtmrc.plant import converter as _converter
from wtmrc.plant import cq_table as _cq_table
from wtmrc.plant.models import plant_rhs as _plant_rhs_py
from wtmrc.plant.operating_strategy import torque_law as _torque_law_py
from wtmrc.plant.memberships import segment as _segment_py
from wtmrc.sim import aot as _aot

#: Whether the kernel runs compiled: numba is installed and ``WTMRC_NO_JIT`` is not set. Found without
#: importing numba (its import is most of a command's start-up); :func:`compiled` imports it.
HAVE_NUMBA = (os.environ.get("WTMRC_NO_JIT", "") in ("", "0")
              and importlib.util.find_spec("numba") is not None)

#: The compile options of a small leaf function: inlined where it is called (no call overhead).
_INLINE = {"inline": "always"}


def _jit(f):
    """Mark ``f`` for compilation by :func:`compiled` (``njit(cache=True)``); ``f`` itself stays Python."""
    f.numba_options = {}
    return f


def _jit_inline(f):
    """:func:`_jit`, inlined where it is called: the leaf functions, and the functions of one step
    (:func:`stage`, :func:`record`, the command, the estimators' sample), whose calls cost a sixth of a
    run (the energy campaign, ``benchmarks/bench_campaign.py``, side by side: 29.0 ms an ideal 600 s run
    with them called, 24.6 ms inlined; 41.7 and 35.9 ms on estimated measurements). The numbers are
    the same to the bit: inlining changes no arithmetic. :func:`stage` is called from one place
    (:func:`_rk4` loops over its four stages), so that the library's build time stays that of the calls
    (15 s; 27 s with four copies of :func:`stage`)."""
    f.numba_options = _INLINE
    return f


def _jit_released(f):
    """:func:`_jit`, and the compiled function releases the GIL while it runs.

    Python threads that each call it then integrate at once (a Monte Carlo on
    threads, :mod:`wtmrc.study`); numba code holds no Python object, so this
    changes no number.
    """
    f.numba_options = {"nogil": True}
    return f


#: Run status codes (``status`` of :func:`run_batch`).
RUNNING, OK, BAD_COMMAND, OUTSIDE_TABLE, BAD_STATE, BAD_SPEED = -1, 0, 1, 2, 3, 4

#: Layout of a run's plant row ``P[r]``.
(P_COEF, P_K_AERO, P_R, P_T_MAX, P_BETA_LO, P_BETA_HI, P_D_BETA, P_D_T, P_OMEGA_MAX, P_TAU_Z, P_ETA,
 P_N, P_KS, P_DS, P_SIZE) = (0, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23)

#: Number of recorded columns (:data:`wtmrc.sim.COLUMNS`, same order).
N_COLUMNS = 18

#: The leaf functions of other modules that the kernel calls, with their compile options.
_LEAVES = {"segment": (_segment_py, _INLINE), "plant_rhs": (_plant_rhs_py, _INLINE),
           "law_command": (_law_command_py, {}), "partial_load_torque": (_plt_py, _INLINE),
           "derated_torque_reference": (_derate_py, _INLINE), "torque_law": (_torque_law_py, _INLINE)}


def _compiled_copies(module, names, jit, **callees) -> dict:
    """Compiled copies of ``module``'s functions ``names``, built from their code objects.

    The copies share one namespace: ``module``'s globals with ``callees`` (the
    compiled leaf functions) and the copies themselves in place of the Python
    functions, so a compiled law calls compiled code (the reverse of
    :func:`_python_twin`). numba caches each copy next to ``module``'s source.
    """
    ns = dict(vars(module))
    ns.update(callees)
    out = {}
    for name in names:
        f = getattr(module, name)
        ns[name] = out[name] = jit(types.FunctionType(f.__code__, ns, name, f.__defaults__, f.__closure__))
    return out


#: The control laws' small helpers, inlined where they are called. The laws themselves compile as functions
#: of their own: inlining them too saved another 2 % of a run but made the library's build ten times longer
#: (5 minutes instead of 30 s on the 2-core machine).
_LAW_INLINE = frozenset(("is_estimated", "mrc_law_offset", "mrc_schedule_offset", "mrc_segment", "_schedule_blend",
                         "mrc_output", "pi_gains"))


def _law_options(name: str) -> dict:
    """The compile options of the control law ``name`` (:data:`_LAW_INLINE`)."""
    return _INLINE if name in _LAW_INLINE else {}


#: The functions of other modules compiled into the kernel (:func:`compiled`): their module, their
#: names, their compile options (one dict for all, or a function of the name) and the leaf functions
#: (``_LEAVES``) they call. The control laws of
#: :mod:`wtmrc.control.laws`, the c_Q lookup (:class:`wtmrc.plant.cq_table.PiecewiseBicubic`'s cells),
#: the converter of the electrical grid treatment, the estimators' steps, the speed filter and the DISCON
#: call's steps.
_MODULE_FUNCTIONS = (
    (_laws, _laws.LAW_FUNCTIONS, _law_options, ("segment", "law_command", "partial_load_torque",
                                                "derated_torque_reference", "torque_law")),
    (_cq_table, ("bicubic",), _INLINE, ("segment",)),
    (_converter, _converter.CONVERTER_FUNCTIONS, _INLINE, ()),
    (_steps, _steps.STEP_FUNCTIONS, _INLINE, ("segment",)),
    (_speed_filter, ("lowpass_step",), _INLINE, ()),
    (_discon_step, _discon_step.DISCON_FUNCTIONS, _INLINE, ()),
)


# --------------------------------------------------------------------------------------
# The electrical grid treatment: the converter model of wtmrc.plant.converter, run per step
# --------------------------------------------------------------------------------------

#: Number of recorded converter values per sample (:data:`wtmrc.plant.converter.OUTPUT_NAMES`, then
#: the grid voltage, the torque set point and the energies ``e_gen``, ``e_ch``, ``e_grid``).
N_EL_COLUMNS = 11


# --------------------------------------------------------------------------------------
# A controller on estimated measurements (wtmrc.measure.EstimatedMeasurements, compiled case:
# the default drive-train observer with the wind as its fifth state, no monitors)
# --------------------------------------------------------------------------------------
# The row's layout: wtmrc.measure.steps (EstimatedMeasurements.kernel_estimator writes it).


@_jit_inline
def _est_read(e, s, u, j):
    """Sample ``j``'s readings into ``e[E_Y:E_Y + 4]``: the sensors (:func:`~wtmrc.measure.steps.sensor_reading`), then their delay lines."""
    o_n = int(e[E_O_NOISE]) + 4 * j
    o_r = int(e[E_O_RAW])
    for i in range(4):
        if i == 0:
            tr = s[1]
        elif i == 1:
            tr = s[0]
        elif i == 2:
            tr = u[0]
        else:
            tr = s[3]
        e[o_r + 4 * j + i] = sensor_reading(tr, e[E_SIG + i], e[o_n + i], e[E_Q + i])
    for i in range(4):  # the delay lines: the reading of d samples ago (the first one before that)
        d = int(e[E_DEL + i])
        e[E_Y + i] = e[o_r + 4 * (j - d if j >= d else 0) + i]


@_jit_inline
def _est_observe(e, u, p, cq, ny, v, pitch):
    """The drive-train observer's prediction (wind ``v``, ``pitch``) and correction with the readings in ``e[E_Y:]``."""
    bx, by, cells = cq
    w = e[E_X]
    T_r = p[P_K_AERO] * v * v * bicubic(bx, by, cells, ny, w * p[P_R] / v, pitch)
    w_r1, w_g1, dth1, T_g1 = observer_predict(e[E_C:E_C + 9], e[E_ACT], e[E_DT], T_r, w, e[E_X + 1], e[E_X + 2],
                                              e[E_X + 3], u[1])
    e[E_X] = w_r1
    e[E_X + 1] = w_g1
    e[E_X + 2] = dth1
    e[E_X + 3] = T_g1
    e[E_X + 4] = v
    # correction with the blended steady-state gains
    m = int(e[E_M])
    nr = int(e[E_NR])
    k, f = segment(e[int(e[E_O_CEN]):int(e[E_O_CEN]) + nr], v)
    for r in range(m):
        e[E_INN + r] = e[E_Y + int(e[E_YROW + r])] - e[E_X + int(e[E_ROW + r])]
    observer_correct(e, E_X, e, int(e[E_O_K]), 5, m, k, 1.0 - f, f, e, E_INN)


@_jit_inline
def _est_finish(e, t, j):
    """After the observer: the premise filter, the controller's estimates (speed filter), the inputs, the history."""
    v = e[E_X + 4]
    e[E_Z] = e[E_Z] + e[E_ZG] * (v - e[E_Z])
    for i in range(4):
        e[E_XH + i] = e[E_X + i]
    if e[E_SF] != 0.0:  # the controller's generator speed: the measured one through the speed filter
        e[E_XH + 1] = lowpass_step(e[E_SF_B:E_SF_B + 3], e[E_SF_A:E_SF_A + 2], e[E_SF_U:E_SF_U + 2],
                                   e[E_SF_Y:E_SF_Y + 2], e[E_Y])
    e[E_HAVE_IN] = 1.0
    e[E_PIN] = e[E_Y + 2]
    e[E_TIN] = e[E_Y + 3]
    o_h = int(e[E_O_HIST]) + N_HISTORY * j
    e[o_h] = t
    e[o_h + 1] = v
    e[o_h + 2] = e[E_Z]
    for i in range(4):
        e[o_h + 3 + i] = e[E_XH + i]
    e[E_NS] = j + 1


@_jit_inline
def est_sample(e, t, s, u, p, cq, ny):
    """One sample: sensors, then the drive-train Kalman filter with its wind state, then the premise filter.

    The compiled ``wtmrc.measure.measured.EstimatedMeasurements._sample``:
    the same steps (:mod:`wtmrc.measure.steps`: the sensor readings, the table
    guard, the observer's prediction and correction;
    :func:`wtmrc.control.speed_filter.lowpass_step`) on the row ``e``. Returns
    False if the observer lost track (the reason in ``e[E_LOST:]``).
    """
    bx, by, _ = cq
    j = int(e[E_NS])
    _est_read(e, s, u, j)
    pitch = e[E_PIN] if e[E_HAVE_IN] != 0.0 else e[E_Y + 2]
    w = e[E_X]
    code, v, since = table_guard(t, e[E_X + 4], w, pitch, bx[0], bx[len(bx) - 1], by[0], by[len(by) - 1], p[P_R],
                                 e[E_SINCE], e[E_LOST_AFTER])
    e[E_SINCE] = since
    if code != 0:
        e[E_LOST] = code
        e[E_LOST_T] = t
        e[E_LOST_V] = v
        e[E_LOST_W] = w
        e[E_LOST_B] = pitch
        e[E_LOST_SINCE] = since
        return False
    _est_observe(e, u, p, cq, ny, v, pitch)
    _est_finish(e, t, j)
    return True


@_jit_inline
def est_state(e, s, out):
    """The state the inner controller sees: the held plant estimates, its own states of ``s``, the estimated premise."""
    n = len(s)
    for i in range(4):
        out[i] = e[E_XH + i]
    for i in range(4, n - 1):
        out[i] = s[i]
    out[n - 1] = e[E_Z]


# --------------------------------------------------------------------------------------
# A DISCON library (wtmrc.control.discon.DisconController): the kernel calls its entry point
# ------------------------------------------------------------------------------------------
# The run's row holds the addresses of DISCON and of its buffers (wtmrc.control.discon_step).
# Compiled, two intrinsics turn an address into a pointer and call the entry point through it
# (the C signature void(float*, int*, char*, char*, char*)); the Python twin does the same with ctypes.

SWAP_SIZE = _avrswap.SWAP_SIZE
MESSAGE_SIZE = _avrswap.MESSAGE_SIZE
_DISCON_PY_SIGNATURE = ctypes.CFUNCTYPE(None, *(ctypes.c_void_p,) * 5)


def _discon_call_py(fn, sw, fail, infile, outname, message):
    _DISCON_PY_SIGNATURE(fn)(sw, fail, infile, outname, message)


def _view_py(address, n, ctype):
    return np.ctypeslib.as_array((ctype * n).from_address(address))


def _f32_view_py(address, n):
    return _view_py(address, n, ctypes.c_float)


def _i32_view_py(address, n):
    return _view_py(address, n, ctypes.c_int32)


def _u8_view_py(address, n):
    return _view_py(address, n, ctypes.c_uint8)


def _discon_pointers(numba) -> dict:
    """The compiled ``_discon_call``, ``_f32_view``, ``_i32_view`` and ``_u8_view`` (numba is the module)."""
    from llvmlite import ir
    from numba.core import cgutils

    @numba.extending.intrinsic
    def voidptr(typingctx, address):
        """The address (an int64) as a ``void *``."""
        def codegen(context, builder, signature, args):
            return builder.inttoptr(args[0], cgutils.voidptr_t)
        return numba.types.voidptr(numba.types.int64), codegen

    @numba.extending.intrinsic
    def discon_call(typingctx, fn, sw, fail, infile, outname, message):
        """``DISCON(avrSWAP, aviFAIL, accINFILE, avcOUTNAME, avcMSG)``, every argument an address (int64)."""
        def codegen(context, builder, signature, args):
            pointer = cgutils.voidptr_t
            entry = builder.inttoptr(args[0], ir.FunctionType(ir.VoidType(), [pointer] * 5).as_pointer())
            builder.call(entry, [builder.inttoptr(a, pointer) for a in args[1:]])
            return context.get_dummy_value()
        return numba.types.void(*(numba.types.int64,) * 6), codegen

    ns = dict(globals(), _carray=numba.carray, _voidptr=voidptr)
    out = {"_discon_call": discon_call}
    for name, f in (("_f32_view", _f32_view_nb), ("_i32_view", _i32_view_nb), ("_u8_view", _u8_view_nb)):
        out[name] = numba.njit(cache=True, **_INLINE)(types.FunctionType(f.__code__, ns, name))
    return out


def _f32_view_nb(address, n):
    return _carray(_voidptr(address), (n,), np.float32)  # noqa: F821 - names of _discon_pointers' namespace


def _i32_view_nb(address, n):
    return _carray(_voidptr(address), (n,), np.int32)  # noqa: F821


def _u8_view_nb(address, n):
    return _carray(_voidptr(address), (n,), np.uint8)  # noqa: F821


@_jit_inline
def discon_command(cp, t, s, u, v, measured, e):
    """A DISCON library's ``(beta_cmd, T_g_d)`` at ``t``: the held demands, or a call's new ones.

    :meth:`wtmrc.control.discon.DisconController.command` compiled: the plant's inputs into the row
    (the pitch applied over the previous step, the hub wind ``v``), the records
    (:func:`~wtmrc.control.discon_step.discon_records`), the call, the answer
    (:func:`~wtmrc.control.discon_step.discon_answer`). A failure of the library gives a non-finite
    command (the run stops; its reason stays in the row). ``measured``: first the sensors' sample of
    this step into ``e`` (:class:`wtmrc.measure.discon_sensors.MeasuredDiscon`),
    whose readings the records get instead of the true values (a sample every ``D_SAMPLE_EVERY`` steps,
    held in between).
    """
    cp[D_BETA] = u[0]
    cp[D_V] = v
    if measured and cp[D_STEP] % cp[D_SAMPLE_EVERY] == 0.0:  # the sensors' sample of this step
        j = int(e[E_NS])
        _est_read(e, s, u, j)
        e[E_NS] = j + 1
    if not discon_due(cp):
        return cp[D_PITCH_DEMAND], cp[D_TORQUE_DEMAND]
    a_sw = int(cp[D_SWAP])
    a_fail = int(cp[D_FAIL_BUF])
    a_message = int(cp[D_MESSAGE])
    sw = _f32_view(a_sw, SWAP_SIZE)
    fail = _i32_view(a_fail, 1)
    if measured:
        w_g = e[E_Y]
        w_r = e[E_Y + 1] if cp[D_ROTOR_MEASURED] != 0.0 else w_g / cp[D_N_G]
        discon_records(cp, sw, fail, 1, t, s[0], s[1], s[2], w_g, w_r, e[E_Y + 2], e[E_Y + 3])
    else:
        discon_records(cp, sw, fail, 1, t, s[0], s[1], s[2], s[1], s[0], u[0], s[3])
    _discon_call(int(cp[D_FN]), a_sw, a_fail, int(cp[D_INFILE]), int(cp[D_OUTNAME]), a_message)
    if not discon_answer(cp, sw, fail, _u8_view(a_message, MESSAGE_SIZE), _u8_view(int(cp[D_WARNING]), MESSAGE_SIZE),
                         1, t, s[0]):
        return math.nan, math.nan
    return cp[D_PITCH_DEMAND], cp[D_TORQUE_DEMAND]


# --------------------------------------------------------------------------------------
# Any other controller (Python twin only; the compiled versions are never called)
# --------------------------------------------------------------------------------------


@_jit
def py_command(objs, r, t, s, w0, w1):
    return math.nan, math.nan


@_jit
def py_derivatives(objs, r, t, s, w0, w1, uc0, uc1, ua0, ua1, out):
    pass


@_jit
def py_output(objs, r, t, s, w0, w1):
    return math.nan, math.nan


def _py_command(objs, r, t, s, w0, w1):
    u = objs[r].command(t, s[4:-1], (s[0], s[1], s[2], s[3]), s[-1], (w0, w1))
    return float(u[0]), float(u[1])


def _py_derivatives(objs, r, t, s, w0, w1, uc0, uc1, ua0, ua1, out):
    d = objs[r].derivatives(t, s[4:-1], (s[0], s[1], s[2], s[3]), s[-1], (w0, w1), (uc0, uc1), (ua0, ua1))
    for i in range(len(out) - 5):
        out[4 + i] = float(d[i])


def _py_output(objs, r, t, s, w0, w1):
    y = objs[r].reference_output(t, s[4:-1], (w0, w1))
    return y[0], y[1]


# --------------------------------------------------------------------------------------
# One stage, one record, the loop
# --------------------------------------------------------------------------------------


@_jit_inline
def command(kind, cp, objs, r, t, s, w0, w1):
    if kind == KIND_MRC:
        return mrc_command(cp, s, s[len(s) - 1], w0, w1)
    if kind == KIND_PI:
        return pi_command(cp, s, s[len(s) - 1], w0, w1)
    return py_command(objs, r, t, s, w0, w1)


@_jit_inline
def reference_output(kind, cp, objs, r, t, s, w0, w1):
    if is_estimated(kind):  # the reference model does not see the measurements
        kind -= ESTIMATED
    if kind == KIND_MRC:
        return mrc_output(cp, s, w0, w1)
    if kind == KIND_PI:
        return w0, w1
    return py_output(objs, r, t, s, w0, w1)


@_jit_inline
def stage(kind, cp, objs, r, p, cq, ny, v, ts, s, beta, T_d, w0, w1, uc0, uc1, hold_T, out, e, sh, el, T_e):
    """``ds/dt`` into ``out``; returns ``lam`` and whether ``(lam, beta)`` lies inside the table.

    For an estimated kind the controller's derivatives see :func:`est_state` (built in ``sh``).
    ``el``: the electrical grid treatment, the drive train feels the converter's torque ``T_e``
    (held over the step) and ``s[3]`` is the torque set point."""
    bx, by, cells = cq
    w_r = s[0]
    T_g = s[3]
    lam = w_r * p[P_R] / v
    if not (bx[0] <= lam <= bx[len(bx) - 1] and by[0] <= beta <= by[len(by) - 1]):
        return lam, False
    T_r = p[P_K_AERO] * v * v * bicubic(bx, by, cells, ny, lam, beta)
    dw_r, dw_g, ddth, dT = plant_rhs(
        (p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], p[8], p[9]), w_r, s[1], s[2], T_e if el else T_g, T_r,
        T_d)
    if el:
        dT = (T_d - T_g) / p[P_COEF + 9]
    if hold_T or (T_g <= 0.0 and dT < 0.0) or (T_g >= p[P_T_MAX] and dT > 0.0):
        dT = 0.0
    out[0] = dw_r
    out[1] = dw_g
    out[2] = ddth
    out[3] = dT
    z = s[len(s) - 1]
    out[len(s) - 1] = (v - z) / p[P_TAU_Z]
    if kind == KIND_MRC:
        mrc_derivatives(cp, s, z, w0, w1, uc0, uc1, beta, T_d, out)
    elif kind == KIND_PI:
        pi_derivatives(cp, s, z, w0, w1, uc0, uc1, beta, T_d, out)
    elif kind == KIND_MRC_EST:
        est_state(e, s, sh)
        mrc_derivatives(cp, sh, sh[len(sh) - 1], w0, w1, uc0, uc1, beta, T_d, out)
    elif kind == KIND_PI_EST:
        est_state(e, s, sh)
        pi_derivatives(cp, sh, sh[len(sh) - 1], w0, w1, uc0, uc1, beta, T_d, out)
    else:
        py_derivatives(objs, r, ts, s, w0, w1, uc0, uc1, beta, T_d, out)
    return lam, True


@_jit_inline
def record(kind, cp, objs, r, p, cq, ny, rec, j, t, v, s, beta, T_d, w0, w1, uc0):
    bx, by, cells = cq
    w_r = s[0]
    w_g = s[1]
    dth = s[2]
    T_g = s[3]
    lam = w_r * p[P_R] / v
    y0, y1 = reference_output(kind, cp, objs, r, t, s, w0, w1)
    o = j * N_COLUMNS
    rec[o] = t
    rec[o + 1] = v
    rec[o + 2] = s[len(s) - 1]
    rec[o + 3] = w_r
    rec[o + 4] = w_g
    rec[o + 5] = dth
    rec[o + 6] = T_g
    rec[o + 7] = w1
    rec[o + 8] = y1
    rec[o + 9] = T_d
    rec[o + 10] = w0
    rec[o + 11] = y0
    rec[o + 12] = math.degrees(beta)
    rec[o + 13] = math.degrees(uc0)
    if bx[0] <= lam <= bx[len(bx) - 1] and by[0] <= beta <= by[len(by) - 1]:
        rec[o + 14] = p[P_K_AERO] * v * v * bicubic(bx, by, cells, ny, lam, beta)
    else:  # outside: the run diverges here
        rec[o + 14] = math.nan
    rec[o + 15] = lam
    n = p[P_N]
    rec[o + 16] = n * n * (p[P_KS] * dth + p[P_DS] * (w_r - w_g * p[6]))
    rec[o + 17] = p[P_ETA] * T_g * w_g


@_jit_inline
def _controller_command(kind, cp, objs, r, t, s, u, v, p, cq, ny, w0, w1, e, sh):
    """The controller's ``(beta_cmd, T_g_d)`` at ``t`` (hub wind ``v``); an estimated kind first samples its
    sensors and estimators."""
    if kind == KIND_DISCON or kind == KIND_DISCON_MEASURED:
        return discon_command(cp, t, s, u, v, kind == KIND_DISCON_MEASURED, e)
    if is_estimated(kind):  # sample the sensors, update the estimates, command on them
        if est_sample(e, t, s, u, p, cq, ny):
            est_state(e, s, sh)
            return command(kind - ESTIMATED, cp, objs, r, t, sh, w0, w1)
        return math.nan, math.nan  # lost track: a non-finite command ends the run (the reason is in e)
    return command(kind, cp, objs, r, t, s, w0, w1)


@_jit_inline
def _actuate(p, u, uc0, uc1, fault):
    """The applied ``(beta, T_g_d)`` (also into ``u``) from the command and the last applied ``u``.

    Pitch: rate limit, then saturation; torque demand: rate limit (not in a fault), then saturation.
    """
    beta = u[0]
    T_d = u[1]
    b_new = min(max(uc0, beta - p[P_D_BETA]), beta + p[P_D_BETA])
    beta = min(max(b_new, p[P_BETA_LO]), p[P_BETA_HI])
    if fault != 0:
        T_d = uc1
    else:
        T_new = min(max(uc1, T_d - p[P_D_T]), T_d + p[P_D_T])
        T_d = min(max(T_new, 0.0), p[P_T_MAX])
    u[0] = beta
    u[1] = T_d
    return beta, T_d


@_jit_inline
def _rk4(kind, cp, objs, r, p, cq, ny, v, vm, ve, t, dt, s, beta, T_d, w0, w1, uc0, uc1, hold_T, work, e, sh,
         el, T_e):
    """One RK4 step of ``s`` from ``t`` (wind ``v``, ``vm``, ``ve`` at ``t``, ``t + dt/2``, ``t + dt``).

    Returns ``(ok, ts, lam)``: ``ok`` False if a stage at ``ts`` left the table
    (tip-speed ratio ``lam``; ``s`` then unchanged). ``work[:5]`` is scratch.
    """
    ns = len(s)
    h2 = dt / 2.0
    h6 = dt / 6.0
    s2 = work[4]
    ts = t
    lam = 0.0
    for m in range(4):  # one call of stage (inlined once): k_m = work[m] at (ts, x, wind)
        x = s
        wind = v
        if m > 0:
            c = dt if m == 3 else h2
            k = work[m - 1]
            for i in range(ns):
                s2[i] = s[i] + c * k[i]
            x = s2
            ts = t + c
            wind = ve if m == 3 else vm
        lam, ok = stage(kind, cp, objs, r, p, cq, ny, wind, ts, x, beta, T_d, w0, w1, uc0, uc1, hold_T, work[m], e,
                        sh, el, T_e)
        if not ok:
            return False, ts, lam
    k1 = work[0]
    k2 = work[1]
    k3 = work[2]
    k4 = work[3]
    for i in range(ns):
        s[i] = s[i] + h6 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i])
    return True, ts, lam


@_jit_inline
def _record_converter(ce, xe, V, s, rec, j):
    """One sample of the converter: its outputs, the grid voltage ``V``, the torque set point ``s[3]``, its energies."""
    o = j * N_EL_COLUMNS
    out = converter_outputs(ce, xe, V, s[1])
    for i in range(6):
        rec[o + i] = out[i]
    rec[o + 6] = V
    rec[o + 7] = s[3]
    rec[o + 8] = xe[_converter.X_E_GEN]
    rec[o + 9] = xe[_converter.X_E_CH]
    rec[o + 10] = xe[_converter.X_E_GRID]


@_jit_inline
def _state_status(s, p):
    """After a step: the torque held in its range (in ``s``), then :data:`RUNNING`, :data:`BAD_STATE` or :data:`BAD_SPEED`."""
    if s[3] < 0.0:
        s[3] = 0.0
    elif s[3] > p[P_T_MAX]:
        s[3] = p[P_T_MAX]
    finite = True
    for i in range(len(s)):
        if not math.isfinite(s[i]):
            finite = False
    if not finite:
        return BAD_STATE
    if s[0] > p[P_OMEGA_MAX] or s[0] <= 0.0:
        return BAD_SPEED
    return RUNNING


@_jit_released
def run_batch(kind, CP, objs, P, cq, ny, WIND, REFS, FAULT, S, U, n_steps, dt, every,
              REC, NREC, STATUS, STOP, INFO, work, EST, CE, XE, VOLT, REC_EL):
    """Integrate every run of the batch from ``k = 0`` to ``n_steps`` (see :func:`wtmrc.sim.simulate_batch`).

    Per run ``r``: ``CP[r]`` controller parameters, ``P[r]`` plant row,
    ``WIND[r]`` the wind at ``k dt``, ``k dt + dt/2`` and ``k dt + dt``
    (three blocks of ``n_steps + 1``), ``REFS[r]`` the references at ``k dt``
    (``2 (n_steps + 1)``, interleaved), ``FAULT[r]`` 0 / 1 (limits lifted) /
    2 (torque removed) at ``k dt``, ``S[r]`` the state (in: initial, out:
    final), ``U[r]`` the applied ``(beta, T_g_d)`` (in: ``u_0``, out: last),
    ``REC[r]`` the records (``N_COLUMNS`` per sample), ``NREC[r]`` their
    number, ``STATUS[r]``, ``STOP[r]`` the time of a stop, ``INFO[r]`` the
    values a message names. ``work`` holds 6 rows of scratch (state length).
    ``EST[r]`` the estimator of an estimated kind (:func:`est_sample`; unused otherwise).
    ``CE[r]`` the converter row of the electrical grid treatment (``CE[r][0] = 0``: none),
    ``XE[r]`` its state, ``VOLT[r]`` the grid voltage at the converter's sub-steps,
    ``REC_EL[r]`` its records (:data:`N_EL_COLUMNS` per sample, with ``REC[r]``'s).
    The state of a run is ``[omega_r, omega_g, delta_theta, T_g, x_c..., z]``
    (``x_c`` the controller's state, ``z`` the premise).

    The runs share nothing but the read-only table ``cq`` and the scratch rows ``work``, which
    every step writes before it reads them: a run's numbers do not depend on the other runs of
    the batch, nor on their order. They go one after another, each through its whole time loop,
    its rows taken once (``S[r]``, ``P[r]``, ...): stepping all of them in lockstep took a view of
    each row at every step (``benchmarks/bench_campaign.py``, a 600 s run: 24.9 -> 23.9 ms ideal,
    35.9 -> 31.7 ms on estimated measurements; the same bits). Compiled, it releases the GIL while
    it runs.
    """
    n_runs = len(S)
    n1 = n_steps + 1
    sh = work[5]
    bx, by, _ = cq
    for r in range(n_runs):
        STATUS[r] = RUNNING
        NREC[r] = 0
        s = S[r]
        p = P[r]
        cp = CP[r]
        wr = WIND[r]
        u = U[r]
        refs = REFS[r]
        faults = FAULT[r]
        e = EST[r]
        ce = CE[r]
        xe = XE[r]
        volt = VOLT[r]
        rec = REC[r]
        rec_el = REC_EL[r]
        info = INFO[r]
        el = ce[0] != 0.0
        for k in range(n1):
            t = k * dt
            w0 = refs[2 * k]
            w1 = refs[2 * k + 1]
            v = wr[k]
            uc0, uc1 = _controller_command(kind, cp, objs, r, t, s, u, v, p, cq, ny, w0, w1, e, sh)
            fault = faults[k]
            hold_T = fault == 2
            if hold_T:
                s[3] = 0.0
            beta, T_d = _actuate(p, u, uc0, uc1, fault)
            if not (math.isfinite(beta) and math.isfinite(T_d)):
                STATUS[r] = BAD_COMMAND
                STOP[r] = t
                info[0] = uc0
                info[1] = uc1
                break
            lam_t = s[0] * p[P_R] / v
            outside = not (bx[0] <= lam_t <= bx[len(bx) - 1] and by[0] <= beta <= by[len(by) - 1])
            if k % every == 0 or outside:
                record(kind, cp, objs, r, p, cq, ny, rec, NREC[r], t, v, s, beta, T_d, w0, w1, uc0)
                if el:
                    _record_converter(ce, xe, volt[k * int(ce[_converter.C_N_SUB])], s, rec_el, NREC[r])
                NREC[r] += 1
            if outside:
                STATUS[r] = OUTSIDE_TABLE
                STOP[r] = t
                info[0] = lam_t
                info[1] = beta
                break
            if k == n_steps:
                STATUS[r] = OK
                break
            T_e = s[3]
            if el:
                T_e = converter_step(ce, xe, volt, k * int(ce[_converter.C_N_SUB]), s[1], s[3])
            ok, ts, lam = _rk4(kind, cp, objs, r, p, cq, ny, v, wr[n1 + k], wr[2 * n1 + k], t, dt, s, beta, T_d,
                               w0, w1, uc0, uc1, hold_T, work, e, sh, el, T_e)
            if not ok:
                STATUS[r] = OUTSIDE_TABLE
                STOP[r] = ts
                info[0] = lam
                info[1] = beta
                break
            status = _state_status(s, p)
            if status != RUNNING:
                STATUS[r] = status
                STOP[r] = t + dt
                if status == BAD_SPEED:
                    info[0] = s[0]
                break


# --------------------------------------------------------------------------------------
# The Python twin: the same code objects, the leaf functions uncompiled
# --------------------------------------------------------------------------------------

_KERNEL_FUNCTIONS = ("discon_command", "_est_read", "_est_observe", "_est_finish", "est_sample", "est_state", "command",
                     "reference_output", "stage", "record", "_controller_command", "_actuate", "_rk4",
                     "_record_converter", "_state_status", "run_batch")


def _python_twin() -> types.SimpleNamespace:
    ns = dict(globals())
    ns.update({name: f for name, (f, _) in _LEAVES.items()})
    ns.update(py_command=_py_command, py_derivatives=_py_derivatives, py_output=_py_output)
    for module, names, _, _ in _MODULE_FUNCTIONS:
        ns.update({name: getattr(module, name) for name in names})
    ns.update(_discon_call=_discon_call_py, _f32_view=_f32_view_py, _i32_view=_i32_view_py, _u8_view=_u8_view_py)
    for name in _KERNEL_FUNCTIONS:
        f = globals()[name]
        ns[name] = types.FunctionType(f.__code__, ns, name, f.__defaults__, f.__closure__)
    return types.SimpleNamespace(**{name: ns[name] for name in _KERNEL_FUNCTIONS + _laws.LAW_FUNCTIONS + ("bicubic", "segment")})


#: The Python twin of the kernel (same source): ``PY.run_batch``, ``PY.mrc_command``, ...
PY = _python_twin()


# --------------------------------------------------------------------------------------
# The compiled twin: the same code objects through numba, built when first asked for
# --------------------------------------------------------------------------------------

#: The kernel's own functions that are compiled (:func:`compiled`): the Python twin's and the stubs of
#: the Python controllers' calls.
COMPILED_FUNCTIONS = _KERNEL_FUNCTIONS + ("py_command", "py_derivatives", "py_output")

#: The logger that says when numba compiles (a cache miss); ``wtmrc.commands._cold_start`` shows it.
LOGGER = "wtmrc.sim.kernel"


def _require_numba() -> None:
    """``RuntimeError`` unless :data:`HAVE_NUMBA`."""
    if not HAVE_NUMBA:
        raise RuntimeError("the compiled kernel needs numba: it is not installed, or WTMRC_NO_JIT is set")


@functools.lru_cache(maxsize=None)
def compiled() -> types.SimpleNamespace:
    """The kernel compiled with numba: every function of :data:`COMPILED_FUNCTIONS`, of
    ``_MODULE_FUNCTIONS`` and of the leaves, by name (``compiled().run_batch``, ``compiled().mrc_command``).

    Built at the first call (numba's import is most of a command's start-up, so nothing imports it
    before); each function compiles at its first call, or loads from numba's cache next to its source
    (``njit(cache=True)``, without ``fastmath``). A compile says so on the logger :data:`LOGGER`.

    Raises
    ------
    RuntimeError
        If numba is not installed or ``WTMRC_NO_JIT`` is set (:data:`HAVE_NUMBA` is False).
    """
    _require_numba()
    import numba
    from numba.core import event

    def jit(f, options):
        return numba.njit(cache=True, **options)(f)

    leaves = {name: jit(f, options) for name, (f, options) in _LEAVES.items()}
    ns = dict(globals(), **leaves)
    for module, names, options, callees in _MODULE_FUNCTIONS:
        options_of = options if callable(options) else (lambda name, o=options: o)
        ns.update(_compiled_copies(module, names, lambda f, of=options_of: jit(f, of(f.__name__)),
                                   **{c: leaves[c] for c in callees}))
    ns.update(_discon_pointers(numba))
    for name in COMPILED_FUNCTIONS:
        f = globals()[name]
        ns[name] = jit(types.FunctionType(f.__code__, ns, name, f.__defaults__, f.__closure__), f.numba_options)
    names = COMPILED_FUNCTIONS + tuple(leaves) + tuple(n for _, names, _, _ in _MODULE_FUNCTIONS for n in names)
    twin = types.SimpleNamespace(**{name: ns[name] for name in names})
    _refresh_cache(twin)

    class CompileNote(event.Listener):
        """Each compile's start as an INFO record on :data:`LOGGER`."""

        def on_start(self, ev):
            logging.getLogger(LOGGER).info(
                "compiling the simulation kernel with numba (once after an install or a change; cached afterwards "
                "next to the package's source)")

        def on_end(self, ev):
            pass

    event.register("numba:compile", CompileNote())
    return twin


# --------------------------------------------------------------------------------------
# The library: run_batch compiled ahead of time (wtmrc.sim.aot), loaded without numba
# --------------------------------------------------------------------------------------


def _run_batch_signature(types):
    """:func:`run_batch`'s argument types, as :func:`wtmrc.sim.simulator.simulate_batch` passes them."""
    f1, f2 = types.Array(types.float64, 1, "C"), types.Array(types.float64, 2, "C")
    i1, i2 = types.Array(types.int64, 1, "C"), types.Array(types.int64, 2, "C")
    return types.void(types.int64, f2, f1, f2, types.UniTuple(f1, 3), types.int64, f2, f2, i2, f2, f2, types.int64,
                      types.float64, types.int64, f2, i1, i1, f1, f2, f2, f2, f2, f2, f2, f2)


def _library_exports() -> dict:
    from numba import types

    return {"run_batch": (compiled().run_batch.py_func, _run_batch_signature(types))}


def library_folder():
    """Where the library of this kernel's source is kept (:func:`wtmrc.sim.aot.library_folder`; ``None``: nowhere)."""
    return _aot.library_folder(source_stamp(), os.path.dirname(__file__))


def build_library(folder=None):
    """Build the library of :func:`run_batch` into ``folder`` (default :func:`library_folder`); return its file.

    Raises
    ------
    RuntimeError
        If numba is not available, or the build fails (:func:`wtmrc.sim.aot.build`).
    """
    _require_numba()
    folder = folder or library_folder()
    if folder is None:
        raise RuntimeError(f"no folder for the kernel's library: {os.path.dirname(__file__)} is read-only and "
                           "NUMBA_CACHE_DIR is not set")
    return _aot.build(folder, _library_exports, LOGGER)


def start_library_build() -> bool:
    """Start building the library in a process of its own if it is missing (:func:`wtmrc.sim.aot.start_build`)."""
    folder = library_folder() if HAVE_NUMBA else None
    return folder is not None and _aot.start_build(folder, __name__, "build_library", LOGGER)


#: The most simulation steps (summed over a batch's runs) that :func:`wtmrc.sim.simulate_batch` with
#: ``while_building="python"`` integrates as Python while the library is being built in another process,
#: instead of waiting for it. The Python path costs 50 to 130 us a step (the built-in laws on ideal or
#: estimated measurements, 100 s scenario runs with ``WTMRC_NO_JIT=1`` on the 2-core machine), so 60,000
#: steps (one 600 s run at 0.01 s) take about 3 to 8 s, below the 15 to 25 s the build takes.
PYTHON_WHILE_BUILDING_STEPS = 60_000


def library_pending() -> bool:
    """Whether a compiled batch would now wait for the library: numba is available and another process (or
    thread) is building the library (:func:`wtmrc.sim.aot.building`: false once it is there, or has failed)."""
    folder = library_folder() if HAVE_NUMBA else None
    return folder is not None and _aot.building(folder)


@functools.lru_cache(maxsize=None)
def library_run_batch():
    """:func:`run_batch` compiled: the library's (built at the first call after an install or a change),
    or numba's JIT where the library cannot be built. Both give the same bits.

    Raises
    ------
    RuntimeError
        If numba is not available (:data:`HAVE_NUMBA` is False).
    """
    _require_numba()
    folder = library_folder()
    module = _aot.loaded(folder, _library_exports, LOGGER) if folder is not None else None
    return module.run_batch if module is not None else compiled().run_batch


# --------------------------------------------------------------------------------------
# Cache housekeeping: numba checks only a function's own file's time stamp, not its callees'
# --------------------------------------------------------------------------------------


@functools.lru_cache(maxsize=None)
def source_stamp() -> str:
    """A hash of the source compiled into the kernel: this module, every module it compiles from, and the library's
    build (:mod:`wtmrc.sim.aot`). Read once per process (the cold start, the library and numba's cache ask for it)."""
    modules = [sys.modules[__name__], *(m for m, _, _, _ in _MODULE_FUNCTIONS),
               *(sys.modules[f.__module__] for f, _ in _LEAVES.values()), _avrswap, _aot]
    h = hashlib.sha256()
    for path in sorted({m.__file__ for m in modules}):
        with open(path, "rb") as fh:
            h.update(os.path.basename(path).encode() + b"\0" + fh.read())
    return h.hexdigest()


def _refresh_cache(twin) -> None:
    """Drop the kernel's cached machine code when a compiled module changed since it was compiled.

    numba invalidates a cached function when its own source file changes; the
    kernel also compiles functions of other files (``_LEAVES``, ``_MODULE_FUNCTIONS``)
    into its own, so a stamp of their source (:func:`source_stamp`) is kept next to the cache and
    the cache is flushed when it differs. Never fails: housekeeping only.
    """
    try:
        cache = twin.run_batch._cache
        path = os.path.join(cache._cache_path, "wtmrc_kernel.dependencies")
        stamp = source_stamp()
        try:
            with open(path, encoding="ascii") as fh:
                if fh.read() == stamp:
                    return
        except OSError:
            pass
        for d in vars(twin).values():
            if hasattr(d, "_cache"):
                d._cache.flush()
        os.makedirs(cache._cache_path, exist_ok=True)
        with open(path, "w", encoding="ascii") as fh:
            fh.write(stamp)
    except Exception:  # pragma: no cover - a read-only or unusual cache location
        pass
