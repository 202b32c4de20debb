"""The parameter file of the exported DISCON library: every number of one design, as keyed text.

The library (``wtmrc_discon.c``, :mod:`wtmrc.export.library`) is generic: it
reads, at its first call, the file that ``accINFILE`` names. This module writes
that file from a controller on estimated measurements
(:class:`wtmrc.measure.measured.EstimatedMeasurements` around the MRC PDC
controller :class:`wtmrc.control.mrc_controller.MRCPDCController`) and reads it
back (:func:`read_parameters`).

Format (version :data:`PARAMETER_FORMAT_VERSION`)
-------------------------------------------------
Plain text, whitespace separated; ``#`` starts a comment to the end of the line.
The first line is ``wtmrc-discon-parameters VERSION``. Then sections in a fixed
order, each a ``[name]`` line, each holding entries in a fixed order, each entry
``KEY COUNT VALUE_1 ... VALUE_COUNT`` (values may run over several lines; every
number in SI, written so that it reads back to the same double). The library
refuses (``aviFAIL = -1`` and a message naming the entry) a file of another
version, a key out of place, a count other than the one the earlier entries
imply, a file that ends early and data after the last entry.

``[interface]``
    ``sample_period``: the sensors' sampling period and the communication
    interval, s (record 3 must agree).
``[plant]``
    ``gear_ratio`` ``n_G``; ``shaft_stiffness`` ``k_S`` (N m/rad; the initial
    torsion ``T_g / (k_S n_G)``); ``rotor_radius`` ``R`` (m);
    ``aero_torque_factor`` ``rho pi R^3 / 2`` (the rotor torque is this times
    ``v^2 c_Q(lambda, beta)``).
``[limits]``
    What the simulator applies to the demands, so that the library knows the
    demands the actuators receive: ``beta_min``, ``beta_max`` (rad),
    ``beta_rate_max`` (rad/s), ``T_g_max`` (N m), ``T_g_rate_max`` (N m/s).
``[cq_table]``
    ``tsr_knots``, ``pitch_knots`` (rad) and ``cells``: 16 coefficients per cell
    (:class:`wtmrc.plant.cq_table.PiecewiseBicubic`), one cell a line.
``[observer]``
    The drive-train Kalman filter with the wind as fifth state
    (:class:`wtmrc.measure.estimation.DriveTrainObserver`): ``coefficients``
    (its nine prediction coefficients), ``tau_T_g_act`` (s), ``tau_premise``
    (the premise filter, s), ``lost_after`` (s), ``readings_used`` ``m``,
    ``corrected_states`` (the state each reading corrects), ``readings`` (which
    reading: 0 generator speed, 1 rotor speed, 2 pitch, 3 generator torque),
    ``rules`` (m/s) and ``gains`` (rule, state, reading; one state a line).
``[mrc]``
    The head of the MRC row (:mod:`wtmrc.control.laws`): ``reference_states``
    ``l``, ``anti_windup``, ``partial_load``, ``anti_windup_integrators``,
    ``fallback_gear_ratio``, ``fine_pitch``, ``optimal_mode_c2``, ``derate``,
    ``derating_band``; the reference model ``A_r``, ``E_r``, ``C_r``, ``F_r``
    (row-major).
``[pdc_law]``
    :meth:`wtmrc.design.pdc.PDCLaw.flat`: ``rules`` (m/s), ``feedforward_on``,
    ``K`` (rule, input, state of ``x_bar = [x, x_r, x_I]``; one row a line),
    ``K_w``, ``x_bar0``, ``u0``, ``w0``.
``[references]``
    ``rows`` and ``schedule``: ``(time, omega_r_ref, T_g_ref)`` per row, the
    first in force from the start, each next one from its time on (a DISCON has
    no reference input).
``[fault]`` (optional, last; written only for a :class:`FaultInterval`)
    ``lift_torque_limits``: ``start end`` (s), the interval ``start <= t < end``
    inside which the library lifts the torque demand's rate limit and range, as
    the simulator does for a :class:`wtmrc.sim.GridFault` ``"lift-limits"``;
    ``clip_demand``: 1 keeps the demand in ``[0, T_g_max]`` there (only the rate
    limit lifted), 0 lifts both. A file without the section is the same file as
    before the section existed, so the library's behaviour and the bytes of every
    earlier export are unchanged.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from wtmrc._io import write_text
from wtmrc._validation import check_positive
from wtmrc._version import __version__
from wtmrc.control import laws
from wtmrc.control.mrc_controller import MRCPDCController
from wtmrc.design.pdc import FLAT_HEADER
from wtmrc.exceptions import ExportError
from wtmrc.measure.measured import EstimatedMeasurements
from wtmrc.measure.sensors import NREL5MW_SENSORS, SIGNALS
from wtmrc.plant.cq_table import cq_table_of

__all__ = ["PARAMETER_FORMAT_VERSION", "PARAMETER_MAGIC", "FaultInterval", "exported_controller", "parameter_text",
           "write_parameters", "read_parameters", "schedule_rows"]

#: Version of the parameter file's format; the C library reads this version only.
PARAMETER_FORMAT_VERSION = 1
#: The first word of a parameter file.
PARAMETER_MAGIC = "wtmrc-discon-parameters"
#: The simulator's default upper pitch limit (:func:`wtmrc.sim.simulate`'s ``beta_max``), rad.
DEFAULT_BETA_MAX = math.radians(90.0)


@dataclass(frozen=True)
class FaultInterval:
    """A grid fault's interval as the library emulates it: its torque-demand limits lifted inside.

    Parameters
    ----------
    start, end : float
        ``0 <= start < end``, s: the library lifts the limits for ``start <= t < end``, ``t``
        on its sample grid (the simulator's :meth:`wtmrc.sim.GridFault.active` at its steps).
    clip_demand : bool
        False (default): the demand's rate limit and range are lifted, as the simulator lifts them
        for a ``"lift-limits"`` fault (the simulator keeps its generator torque, the state behind
        the actuator lag, in ``[0, T_g_max]``: the demand itself may go negative). True: only the
        rate limit is lifted, the demand stays in ``[0, T_g_max]``: for a plant that applies the
        demand as its generator torque (OpenFAST's ServoDyn), where the demand is what the
        simulator's torque state is.

    Raises
    ------
    ValueError
        For a start below 0 or an end not after the start.
    TypeError
        For a ``clip_demand`` that is not a bool.
    """

    start: float
    end: float
    clip_demand: bool = False

    def __post_init__(self):
        start = check_positive("FaultInterval start", self.start, allow_zero=True)
        end = float(self.end)
        if not (math.isfinite(end) and end > start):
            raise ValueError(f"FaultInterval end must be finite and after start = {start!r} s, got {self.end!r}")
        if not isinstance(self.clip_demand, bool):
            raise TypeError(f"FaultInterval clip_demand must be True or False, got {self.clip_demand!r}")
        object.__setattr__(self, "start", start)
        object.__setattr__(self, "end", end)


def exported_controller(controller, *, sensors=None, params=None, aero=None) -> EstimatedMeasurements:
    """``controller`` as the library runs it: :class:`EstimatedMeasurements` around :class:`MRCPDCController`.

    An :class:`MRCPDCController` is wrapped with the default estimators
    (``sensors``, default :data:`wtmrc.measure.sensors.NREL5MW_SENSORS`,
    ``params`` and ``aero`` of the estimators' turbine); an
    :class:`EstimatedMeasurements` is taken as it is.

    Raises
    ------
    wtmrc.exceptions.ExportError
        For anything the C port does not run: another controller (a PI
        baseline, a subclass that may change the law, a law with a rule schedule), another wind estimator
        than the drive-train observer's own wind state, monitors, or a speed filter.
    """
    if isinstance(controller, EstimatedMeasurements):
        wrapper = controller
    elif type(controller) is MRCPDCController:
        wrapper = EstimatedMeasurements(controller, NREL5MW_SENSORS if sensors is None else sensors, seed=0,
                                        params=params, aero=aero, record=False)
    else:
        raise ExportError(f"the DISCON export runs the MRC PDC controller (MRCPDCController) only; got "
                          f"{type(controller).__name__}")
    inner = wrapper.controller
    if type(inner) is not MRCPDCController:
        raise ExportError(f"the DISCON export runs the MRC PDC controller (MRCPDCController) only; the estimated "
                          f"measurements wrap {type(inner).__name__}")
    if inner.schedule is not None:
        raise ExportError("the DISCON export runs full-load MRC laws only; this controller has a rule schedule "
                          "(the whole region's references and integrators per rule), which the C port does not read")
    if not wrapper.joint or wrapper.observer is None:
        raise ExportError("the DISCON export runs the drive-train observer with its own wind state "
                          "(wind_estimator='observer') only")
    if wrapper.monitors:
        raise ExportError(f"the DISCON export runs no monitor wind estimators; got {sorted(wrapper.monitors)}")
    if wrapper.speed_filter is not None:
        raise ExportError("the DISCON export has no generator-speed filter; got speed_filter="
                          f"{wrapper.speed_filter!r}")
    return wrapper


def schedule_rows(references, params) -> list[tuple[float, float, float]]:
    """``(time, omega_r_ref, T_g_ref)`` rows of ``references`` (rated values of ``params`` if None).

    ``references`` is a :class:`wtmrc.sim.inputs.References` (anything with
    ``at(t)`` and ``step_times``) or a sequence of such rows.
    """
    if references is None:
        return [(0.0, float(params.omega_r_rated), float(params.T_g_rated))]
    if hasattr(references, "at") and hasattr(references, "step_times"):
        times = [0.0] + [float(t) for t in references.step_times if t > 0.0]
        return [(t, *map(float, references.at(t))) for t in times]
    rows = [tuple(float(a) for a in row) for row in references]
    if not rows or any(len(r) != 3 for r in rows):
        raise ValueError(f"references must be References or rows (time, omega_r_ref, T_g_ref), got {references!r}")
    for k, (t, w0, _) in enumerate(rows):
        if not all(math.isfinite(a) for a in rows[k]) or w0 <= 0 or (k and t <= rows[k - 1][0]):
            raise ValueError(f"reference row {k} = {rows[k]}: times must increase, values be finite, omega_r_ref > 0")
    return rows


def _num(x) -> str:
    return repr(float(x))


def _entry(key: str, values, per_line: int | None = None, note: str = "") -> list[str]:
    """``KEY COUNT values`` as lines (``per_line`` values a line after the head; all on one line if None)."""
    vals = [_num(v) for v in np.ravel(values)]
    head = f"{key} {len(vals)}"
    tail = f"  # {note}" if note else ""
    if per_line is None or len(vals) <= per_line:
        return [f"{head} {' '.join(vals)}{tail}"]
    lines = [head + tail]
    lines += ["  " + " ".join(vals[i:i + per_line]) for i in range(0, len(vals), per_line)]
    return lines


def _mrc_sections(cp: np.ndarray) -> list[str]:
    """The ``[mrc]`` and ``[pdc_law]`` sections from the MRC row ``cp`` (:mod:`wtmrc.control.laws`' layout)."""
    l = int(cp[laws.MRC_L])
    o = laws.MRC_HEAD
    A_r, E_r = cp[o:o + l * l], cp[o + l * l:o + l * l + 2 * l]
    C_r, F_r = cp[o + l * l + 2 * l:o + l * l + 4 * l], cp[o + l * l + 4 * l:o + l * l + 4 * l + 4]
    lo = laws.mrc_law_offset(cp)
    n, nb = int(cp[lo + laws.LAW_N]), int(cp[lo + laws.LAW_NB])
    q = lo + FLAT_HEADER
    parts = {}
    for name, size in (("rules", n), ("K", n * 2 * nb), ("K_w", n * 4), ("x_bar0", n * nb), ("u0", n * 2),
                       ("w0", 2)):
        parts[name] = cp[q:q + size]
        q += size
    lines = ["", "[mrc]"]
    lines += _entry("reference_states", [l])
    lines += _entry("anti_windup", [cp[laws.MRC_ANTI_WINDUP]], note="conditional integration of the integrators")
    lines += _entry("partial_load", [cp[laws.MRC_PARTIAL_LOAD]], note="the NREL region 2 / 2.5 torque fallback")
    lines += _entry("anti_windup_integrators", cp[laws.MRC_AW_INDEX:laws.MRC_AW_INDEX + 2],
                    note="the integrator driving pitch, torque")
    lines += _entry("fallback_gear_ratio", [cp[laws.MRC_N_G]])
    lines += _entry("fine_pitch", [cp[laws.MRC_FINE_PITCH]], note="rad")
    lines += _entry("optimal_mode_c2", [cp[laws.MRC_C2]], note="optimal-mode torque in p.u. at rated speed")
    lines += _entry("derate", [cp[laws.MRC_DERATE]], note="torque reference derated in partial load")
    lines += _entry("derating_band", cp[laws.MRC_BAND:laws.MRC_BAND + 2], note="p.u. of the speed reference")
    lines += _entry("A_r", A_r, l) + _entry("E_r", E_r, 2) + _entry("C_r", C_r, l) + _entry("F_r", F_r, 2)
    lines += ["", "[pdc_law]", f"# {n} rules; x_bar = [omega_r, omega_g, delta_theta, T_g, x_r ({l}), x_I (2)]"]
    lines += _entry("rules", parts["rules"], note="m/s")
    lines += _entry("feedforward_on", [cp[lo + 3]])
    lines += _entry("K", parts["K"], nb, note="rule, input (pitch, torque), state")
    lines += _entry("K_w", parts["K_w"], 4, note="rule, input, reference")
    lines += _entry("x_bar0", parts["x_bar0"], nb, note="operating point of each rule")
    lines += _entry("u0", parts["u0"], 2, note="pitch (rad), torque (N m) of each rule")
    lines += _entry("w0", parts["w0"], note="rotor speed (rad/s), torque (N m) the feedforward acts from")
    return lines


def _observer_section(wrapper: EstimatedMeasurements) -> list[str]:
    obs = wrapper.observer
    rows = obs.corrected_states
    reading = {0: SIGNALS.index("rotor_speed"), 1: SIGNALS.index("generator_speed"),
               3: SIGNALS.index("generator_torque")}
    lines = ["", "[observer]"]
    lines += _entry("coefficients", obs.coefficients, note="a11 a12 a13 a21 a22 a23 1/J_g 1/J_r 1/n_G")
    lines += _entry("tau_T_g_act", [obs.tau], note="torque actuator of the model, s")
    lines += _entry("tau_premise", [wrapper.tau_premise], note="premise filter on the wind estimate, s")
    lines += _entry("lost_after", [obs.lost_after], note="s outside the table before the loss of track")
    lines += _entry("readings_used", [len(rows)])
    lines += _entry("corrected_states", rows, note="0 omega_r, 1 omega_g, 3 T_g")
    lines += _entry("readings", [reading[r] for r in rows], note="0 generator speed, 1 rotor speed, 3 torque")
    lines += _entry("rules", obs.rules, note="m/s")
    lines += _entry("gains", obs.K.ravel(), len(rows), note="rule, state (omega_r omega_g delta_theta T_g v), reading")
    return lines


def parameter_text(controller, *, references=None, beta_max: float = DEFAULT_BETA_MAX, title: str = "",
                   tau_T_g: float | None = None, fault: FaultInterval | None = None) -> str:
    """The parameter file (module docstring) of ``controller`` (see :func:`exported_controller`).

    Parameters
    ----------
    controller : EstimatedMeasurements or MRCPDCController
    references : References or rows, optional
        The reference schedule (:func:`schedule_rows`); default constant rated values.
    beta_max : float
        The simulator's upper pitch limit, rad (its default 90 deg).
    title : str
        A comment line naming the design.
    tau_T_g : float, optional
        The reference model's torque time constant, s, in place of the design's (the gains unchanged:
        ``with_reference_time_constants``, as :func:`wtmrc.study.frt` sets 25 ms); default the design's.
    fault : FaultInterval, optional
        The interval inside which the library lifts its torque-demand limits (the ``[fault]``
        section); default none: the turbine's limits throughout, and no section is written.

    Raises
    ------
    ValueError
        For a ``tau_T_g`` that is not > 0, a bad ``beta_max`` or bad references.
    TypeError
        For a ``fault`` that is not a :class:`FaultInterval`.
    """
    if fault is not None and not isinstance(fault, FaultInterval):
        raise TypeError(f"fault must be a FaultInterval or None, got {type(fault).__name__}")
    w = exported_controller(controller)
    if tau_T_g is not None:
        w = w.with_reference_time_constants(tau_T_g=check_positive("tau_T_g", tau_T_g))
    p = w.params
    cq = cq_table_of(w.aero)
    bx, by, cells = cq.arrays
    rows = schedule_rows(references, p)
    if not (math.isfinite(beta_max) and beta_max > p.beta_min):
        raise ValueError(f"beta_max must be finite and above beta_min = {p.beta_min!r} rad, got {beta_max!r}")
    lines = [f"{PARAMETER_MAGIC} {PARAMETER_FORMAT_VERSION}",
             f"# written by wtmrc {__version__}" + (f": {title}" if title else ""),
             "# every number in SI (rad, rad/s, N m, m/s, s); the format: wtmrc.export.parameters", "",
             "[interface]"]
    lines += _entry("sample_period", [w.period], note="s, the communication interval")
    lines += ["", "[plant]"]
    lines += _entry("gear_ratio", [p.n_G]) + _entry("shaft_stiffness", [p.k_S], note="N m/rad")
    lines += _entry("rotor_radius", [p.R], note="m")
    lines += _entry("aero_torque_factor", [0.5 * p.rho * math.pi * p.R**3], note="rho pi R^3 / 2")
    lines += ["", "[limits]"]
    lines += _entry("beta_min", [p.beta_min]) + _entry("beta_max", [beta_max])
    lines += _entry("beta_rate_max", [p.beta_rate_max]) + _entry("T_g_max", [p.T_g_max])
    lines += _entry("T_g_rate_max", [p.T_g_rate_max])
    lines += ["", "[cq_table]"]
    lines += _entry("tsr_knots", bx, 8) + _entry("pitch_knots", by, 8) + _entry("cells", cells, 16)
    lines += _observer_section(w)
    lines += _mrc_sections(np.asarray(w.controller.kernel_parameters, dtype=float))
    lines += ["", "[references]"]
    lines += _entry("rows", [len(rows)])
    lines += _entry("schedule", [a for r in rows for a in r], 3, note="time (s), omega_r_ref (rad/s), T_g_ref (N m)")
    if fault is not None:
        lines += ["", "[fault]"]
        lines += _entry("lift_torque_limits", [fault.start, fault.end],
                        note="s: start <= t < end, the torque demand's rate limit lifted")
        lines += _entry("clip_demand", [int(fault.clip_demand)], note="1: the demand kept in [0, T_g_max] there")
    return "\n".join(lines) + "\n"


def write_parameters(path, controller, **options) -> Path:
    """Write :func:`parameter_text` of ``controller`` (``options`` its keywords) to ``path`` atomically."""
    return write_text(path, parameter_text(controller, **options))


def read_parameters(source) -> dict:
    """A parameter file (path or text) as ``{section: {key: numpy array}}``.

    Checks the first line (:data:`PARAMETER_MAGIC` and :data:`PARAMETER_FORMAT_VERSION`) and that
    every entry holds the number of values its count says; which keys and
    counts a design needs is checked by the library itself.

    Raises
    ------
    wtmrc.exceptions.ExportError
        Naming what is wrong.
    """
    text = source if isinstance(source, str) and "\n" in source else Path(source).read_text(encoding="utf-8")
    tokens = [t for line in text.splitlines() for t in line.split("#", 1)[0].split()]
    if len(tokens) < 2 or tokens[0] != PARAMETER_MAGIC:
        raise ExportError(f"not a wtmrc DISCON parameter file: it does not start with {PARAMETER_MAGIC!r}")
    if tokens[1] != str(PARAMETER_FORMAT_VERSION):
        raise ExportError(f"the parameter file is version {tokens[1]}; this wtmrc reads version "
                          f"{PARAMETER_FORMAT_VERSION}")
    out: dict = {}
    section = None
    k = 2
    while k < len(tokens):
        tok = tokens[k]
        if tok.startswith("["):
            section = out.setdefault(tok.strip("[]"), {})
            k += 1
            continue
        if section is None or k + 1 >= len(tokens):
            raise ExportError(f"entry {tok!r} stands outside a section or has no count")
        n = int(tokens[k + 1])
        values = tokens[k + 2:k + 2 + n]
        if len(values) != n or any(v.startswith("[") for v in values):
            raise ExportError(f"entry {tok!r} has count {n} but {len(values)} values follow")
        try:
            section[tok] = np.array([float(v) for v in values])
        except ValueError:
            raise ExportError(f"entry {tok!r} holds a value that is not a number: {values}") from None
        k += 2 + n
    return out
