"""Evaluation of finished runs: the numbers the chapters show and check.

Everything here takes results (:class:`wtmrc.sim.SimulationResult`, or the rows
of other functions here) and computes; nothing simulates. The scenarios that
produce the runs are in :mod:`wtmrc.study`, which re-exports these names.

==================================  =================================================================
function                            what
==================================  =================================================================
:func:`turbulent_summary`           RMS and maximum errors, speed and pitch range per mean wind speed
                                    (the settle window after each reference step left out)
:func:`gust_summary`                wind, pitch, speed and torque extremes per gust
:func:`frt_summary`                 torque at the end of the fault, time to zero, drive-train mode
:func:`simultaneous_summary`        power drop and 90 % times after a simultaneous reference change
:func:`speed_increase_summary`      where and why the speed increase stops (the c_Q ridge)
:func:`drive_train_oscillation`     frequency and damping of the torsion mode after an event
:func:`linear_drive_train_mode`     the same mode of the linear closed loop at one rule
:func:`model_following_scores`      the model-following targets (:data:`MODEL_FOLLOWING_TARGETS`)
                                    scored from the summaries
==================================  =================================================================

The Monte Carlo's paired-run comparison (``wtmrc.study.evaluation.compare_runs``) stays
with the Monte Carlo, whose metric tables it uses.
"""

from __future__ import annotations

import math

import numpy as np

from wtmrc._validation import check_positive
from wtmrc.design.mrc import augment
from wtmrc.plant.models import DriveTrainActuatorModel
from wtmrc.plant.ts import TSModel
from wtmrc.plant.operating_strategy import REPORT_CUT_IN_GENERATOR_SPEED, strategy_curve
from wtmrc.plant.turbine import RPM, default_aerodynamics, nrel5mw
from wtmrc.study.metrics import compute_metrics, oscillation_decay, rms_error
from wtmrc.study.runlog import METRIC_DISPLAY, SUMMARY_METRICS

__all__ = [
    "MODEL_FOLLOWING_TARGETS",
    "drive_train_oscillation",
    "frt_summary",
    "gust_summary",
    "RAMP_TORQUE_WINDOW",
    "RAMP_FINE_PITCH_MARGIN",
    "ramp_summary",
    "SETPOINT_SETTLE",
    "setpoint_summary",
    "linear_drive_train_mode",
    "model_following_scores",
    "simultaneous_summary",
    "speed_increase_summary",
    "turbulent_summary",
    "compare_runs",
    "torsion_rate_decay",
]


def _params(params):
    """``params``, or the NREL 5 MW's parameters."""

    return nrel5mw() if params is None else params


def _window_mask(t, skip):
    """Mask of samples not within ``skip`` seconds after any (t_step, dur) in ``skip``."""
    mask = np.ones(t.shape, dtype=bool)
    for t0, length in skip:
        mask &= ~((t >= t0) & (t < t0 + length))
    return mask


def turbulent_summary(runs: dict, params=None, *, settle: float = 3.0) -> list[dict]:
    """One row per mean wind speed of :func:`wtmrc.study.turbulent_family`.

    Keys: ``wind_speed`` (m/s), ``diverged``, ``torque_rms_error`` (p.u., actual
    against the reference model's output ``y_r``), ``torque_rms_error_settled``
    (the same without the ``settle`` seconds after each reference step),
    ``torque_max_error`` (p.u.), ``speed_rms_error`` (p.u., against the
    reference), ``speed_max`` and ``speed_min`` (p.u.), ``pitch_min_deg``,
    ``fine_pitch_share`` (fraction of the time at the pitch's lower bound) and
    ``power_from_speed`` (share of the power's deviation from ``eta T_g,ref
    omega_g,rated`` that the speed deviation explains, by the variance of the two
    factors in ``P = eta T_g omega_g``; the rest is the torque deviation; NaN when
    neither factor deviates).
    """

    p = _params(params)
    rows = []
    for v, r in runs.items():
        pu = r.per_unit(p)
        t = r.time
        steps = [(ts, settle) for ts in sorted(set(np.asarray(r.time)[1:][np.diff(r.generator_torque_ref) != 0]))]
        keep = _window_mask(t, steps)
        err = pu["generator_torque"] - pu["generator_torque_ref_model"]
        torque_ratio = np.log(np.maximum(r.generator_torque, 1.0) / r.generator_torque_ref)
        speed_ratio = np.log(r.generator_speed / p.omega_g_rated)
        var_t, var_s = float(np.var(torque_ratio[keep])), float(np.var(speed_ratio[keep]))
        rows.append({
            "wind_speed": float(v),
            "diverged": bool(r.diverged),
            "torque_rms_error": rms_error(t, pu["generator_torque"], pu["generator_torque_ref_model"]),
            "torque_rms_error_settled": float(np.sqrt(np.mean(err[keep] ** 2))),
            "torque_max_error": float(np.max(np.abs(err))),
            "speed_rms_error": rms_error(t, pu["rotor_speed"], pu["rotor_speed_ref"]),
            "speed_max": float(pu["rotor_speed"].max()),
            "speed_min": float(pu["rotor_speed"].min()),
            "pitch_min_deg": float(r.pitch_deg.min()),
            "fine_pitch_share": float(np.mean(r.pitch_deg <= math.degrees(p.beta_min) + 1e-9)),
            "power_from_speed": var_s / (var_s + var_t) if var_s + var_t > 0 else math.nan,
        })
    return rows


def gust_summary(runs: dict, params=None) -> list[dict]:
    """One row per gust of :func:`wtmrc.study.gust_family`.

    Keys: ``wind_speed`` (initial, m/s), ``wind_min``, ``wind_max`` (m/s),
    ``t_wind_min`` (time of the first dip), ``t_wind_max`` (time of the peak),
    ``pitch_min_deg``, ``t_fine_pitch`` (first time the pitch sits at its lower
    bound, s, or None), ``speed_max``, ``speed_min``, ``torque_min``, ``torque_max``
    (p.u.), ``diverged``.
    """
    p = _params(params)
    rows = []
    for v, r in runs.items():
        pu = r.per_unit(p)
        t = r.time
        k_peak = int(np.argmax(r.wind_speed))
        k_dip = int(np.argmin(r.wind_speed[: k_peak + 1]))
        at_min = np.flatnonzero(r.pitch_deg <= math.degrees(p.beta_min) + 1e-9)
        rows.append({
            "wind_speed": float(v),
            "wind_min": float(r.wind_speed.min()),
            "wind_max": float(r.wind_speed.max()),
            "t_wind_min": float(t[k_dip]),
            "t_wind_max": float(t[k_peak]),
            "pitch_min_deg": float(r.pitch_deg.min()),
            "t_fine_pitch": float(t[at_min[0]]) if at_min.size else None,
            "speed_max": float(pu["rotor_speed"].max()),
            "speed_min": float(pu["rotor_speed"].min()),
            "torque_min": float(pu["generator_torque"].min()),
            "torque_max": float(pu["generator_torque"].max()),
            "diverged": bool(r.diverged),
        })
    return rows


#: The window of the ramp's torque-jump measure, s: the largest change of generator torque within it.
RAMP_TORQUE_WINDOW = 0.1
#: Pitch above fine by more than this (deg) counts as having left fine pitch in :func:`ramp_summary`.
RAMP_FINE_PITCH_MARGIN = 0.1


def ramp_summary(runs: dict, params=None, *, cut_in_speed: float | None = None) -> list[dict]:
    """One row per controller's run of :func:`wtmrc.study.ramp`: the speed band, torque jumps, where the pitch moves.

    Keys: ``controller``, ``speed_min``, ``speed_max`` (rotor speed, rpm), ``speed_low_limit``
    (0.9 of the minimum rotor speed, the generator's ``cut_in_speed`` (rad/s, default the NREL
    torque law's) over the gear ratio, rpm), ``speed_high_limit`` (1.1 of rated, rpm),
    ``torque_jump`` (the largest change of generator torque within :data:`RAMP_TORQUE_WINDOW`, p.u.),
    ``pitch_rate_max`` (deg/s), ``pitch_leaves_fine_at`` (the wind speed on the rise where the pitch
    first exceeds fine by :data:`RAMP_FINE_PITCH_MARGIN`, m/s), ``pitch_at_fine_below`` (the wind speed on
    the fall below which it stays within that margin, m/s), ``diverged``.
    """
    p = _params(params)
    omega_cut_in = (REPORT_CUT_IN_GENERATOR_SPEED if cut_in_speed is None else cut_in_speed) / p.n_G
    rows = []
    for name, r in runs.items():
        t = r.time
        k = max(1, int(round(RAMP_TORQUE_WINDOW / (t[1] - t[0]))))
        moved = np.flatnonzero(r.pitch_deg > math.degrees(p.beta_min) + RAMP_FINE_PITCH_MARGIN)
        peak = int(np.argmax(r.wind_speed))
        rows.append({
            "controller": name,
            "speed_min": float(r.rotor_speed.min() / RPM),
            "speed_max": float(r.rotor_speed.max() / RPM),
            "speed_low_limit": 0.9 * omega_cut_in / RPM,
            "speed_high_limit": 1.1 * p.omega_r_rated / RPM,
            "torque_jump": float(np.abs(r.generator_torque[k:] - r.generator_torque[:-k]).max() / p.T_g_rated),
            "pitch_rate_max": float(np.abs(np.diff(r.pitch_deg)).max() / (t[1] - t[0])),
            "pitch_leaves_fine_at": float(r.wind_speed[moved[0]]) if moved.size and moved[0] <= peak else None,
            "pitch_at_fine_below": float(r.wind_speed[moved[-1]]) if moved.size and moved[-1] >= peak else None,
            "diverged": bool(r.diverged),
        })
    return rows


#: The transient left out after the start and after each setpoint step, s.
SETPOINT_SETTLE = 10.0


def setpoint_summary(runs: dict, aero, *, settle: float = SETPOINT_SETTLE) -> list[dict]:
    """One row per run of :func:`wtmrc.study.setpoint`: how closely the power follows the setpoint.

    ``runs`` is ``{(controller, wind_speed): SimulationResult}``. The setpoint is the power of the two
    references (:func:`wtmrc.study.setpoint_references`), ``P_ref = eta_el n_G omega_r,ref T_g,ref``. Counted are the samples
    ``settle`` s or more after the start and after each step where the wind allows ``P_ref``: the
    operating strategy's power at the rotor's wind (:func:`wtmrc.plant.strategy_curve`) at least ``P_ref``.
    Keys: ``controller``, ``wind_speed``, ``error`` (mean ``|P - P_ref|`` over them, p.u. of rated power),
    ``counted`` (their share of the run), ``error_low``, ``error_high`` (the same over the samples at the
    lower and at the higher setpoint), ``diverged``.
    """
    p = aero.params
    rated = p.eta_el * p.omega_g_rated * p.T_g_rated
    curve = strategy_curve(aero)
    rows = []
    for (name, v), r in runs.items():
        t = r.time
        p_ref = p.eta_el * p.n_G * r.rotor_speed_ref * r.generator_torque_ref
        steps = np.flatnonzero(np.diff(r.generator_torque_ref) != 0.0) + 1
        fresh = t < t[0] + settle
        for k in steps:
            fresh |= (t >= t[k]) & (t < t[k] + settle)
        allows = np.interp(r.wind_speed, curve.wind_speed, curve.electrical_power) >= p_ref
        mask = ~fresh & allows
        err = np.abs(r.electrical_power - p_ref) / rated
        low = p_ref < p_ref.max() - 1e-9 * rated

        def mean(m):
            return float(err[m].mean()) if np.any(m) else math.nan

        rows.append({"controller": name, "wind_speed": float(v), "error": mean(mask), "counted": float(mask.mean()),
                     "error_low": mean(mask & low), "error_high": mean(mask & ~low), "diverged": bool(r.diverged)})
    return rows


def drive_train_oscillation(result, t_start: float, t_end: float, params=None) -> dict:
    """Frequency and damping of the drive-train torsion mode after an event.

    Uses the generator's acceleration torque ``n_G^-1 T_shaft - T_g = J_g
    domega_g/dt``, which oscillates about 0 with the torsion mode and has no
    slow trend, and :func:`wtmrc.study.oscillation_decay` on up to 5 peaks.

    Returns
    -------
    dict
        ``frequency_hz``, ``damping_ratio``, ``first_peak`` (N m).
    """

    p = _params(params)
    osc = result.shaft_torque / p.n_G - result.generator_torque
    d = oscillation_decay(result.time, osc, t_start, t_end, y_final=0.0, n_peaks=5)
    return {
        "frequency_hz": 1.0 / d.damped_period if d.damped_period > 0 else math.nan,
        "damping_ratio": d.damping_ratio,
        "first_peak": abs(d.peak_deviations[0]) if d.peak_deviations else math.nan,
    }


def frt_summary(result, params=None) -> dict:
    """Numbers of one :func:`wtmrc.study.frt` run.

    Keys: ``fault_start``, ``fault_end`` (s), ``mode``,
    ``reference_model_at_fault_end`` (p.u., ``y_r``), ``torque_at_fault_end``,
    ``torque_min``, ``demand_min`` (p.u.), ``t_torque_zero`` (first time the
    generator torque is below 0.01 p.u., s after the fault start, or None),
    ``speed_max`` (p.u.), ``pitch_max_deg`` and the drive-train oscillation
    (``frequency_hz``, ``damping_ratio``) from the fault's end to 4 s later.
    """
    p = _params(params)
    (t0, t1, mode), = result.info["grid_faults"]
    pu = result.per_unit(p)
    t = result.time
    k_end = int(np.searchsorted(t, t1)) - 1
    low = np.flatnonzero((t >= t0) & (pu["generator_torque"] < 0.01))
    out = {
        "fault_start": t0, "fault_end": t1, "mode": mode,
        "reference_model_at_fault_end": float(pu["generator_torque_ref_model"][k_end]),
        "torque_at_fault_end": float(pu["generator_torque"][k_end]),
        "torque_min": float(pu["generator_torque"].min()),
        "demand_min": float(pu["generator_torque_demand"].min()),
        "t_torque_zero": float(t[low[0]] - t0) if low.size else None,
        "speed_max": float(pu["rotor_speed"].max()),
        "pitch_max_deg": float(result.pitch_deg.max()),
    }
    out.update(drive_train_oscillation(result, t1, min(t1 + 4.0, float(t[-1])), p))
    return out


def simultaneous_summary(result, params=None, *, t_down: float = 10.0, t_up: float = 50.0) -> dict:
    """Numbers of one :func:`wtmrc.study.simultaneous` run.

    Keys: ``power_before``, ``power_changed`` (p.u., just before ``t_up``),
    ``power_drop`` (p.u.), ``t90_torque`` and ``t90_speed`` (s after
    ``t_down`` until the generator torque / generator speed first covers 90 %
    of its change), ``t90_power``, ``torque_min`` (p.u.), ``pitch_change_deg``.
    """
    p = _params(params)
    pu = result.per_unit(p)
    t = result.time
    k0 = int(np.searchsorted(t, t_down)) - 1
    k1 = int(np.searchsorted(t, t_up)) - 1
    after = (t > t_down) & (t < t_up)

    def t90(x):
        x0, x1 = x[k0], x[k1]
        hit = np.flatnonzero(after & ((x - x0) / (x1 - x0) >= 0.9))
        return float(t[hit[0]] - t_down) if hit.size else None

    return {
        "power_before": float(pu["electrical_power"][k0]),
        "power_changed": float(pu["electrical_power"][k1]),
        "power_drop": float(pu["electrical_power"][k0] - pu["electrical_power"][k1]),
        "t90_torque": t90(pu["generator_torque"]),
        "t90_speed": t90(pu["generator_speed"]),
        "t90_power": t90(pu["electrical_power"]),
        "torque_min": float(pu["generator_torque"][after].min()),
        "pitch_change_deg": float(result.pitch_deg[k1] - result.pitch_deg[k0]),
    }


def speed_increase_summary(result, aero=None) -> dict:
    """Numbers of one :func:`wtmrc.study.speed_increase` run: where and why it stops.

    Keys: ``diverged``, ``message``, ``end`` (s), ``speed_start``,
    ``speed_max``, ``speed_end`` (p.u.), ``t_speed_max`` (s),
    ``rotor_torque_max`` (p.u. of rated aerodynamic torque), ``t_ridge`` (first
    time the operating point is on the stall side of the c_Q ridge, pitch below
    the ridge pitch of its TSR, s, or None), ``t_fine_pitch`` (first time at
    the lower pitch bound, s, or None), ``pitch_command_min_deg``.
    """

    aero = default_aerodynamics(nrel5mw()) if aero is None else aero
    p = aero.params
    pu = result.per_unit(p)
    t = result.time
    perf = aero.performance
    lo, hi = perf.tsr_range
    ridge = np.array([math.degrees(perf.ridge_pitch(min(max(x, lo), hi))) for x in result.tip_speed_ratio])
    stall = np.flatnonzero(result.pitch_deg < ridge - 1e-6)
    fine = np.flatnonzero(result.pitch_deg <= math.degrees(p.beta_min) + 1e-9)
    k = int(np.argmax(pu["rotor_speed"]))
    return {
        "diverged": bool(result.diverged),
        "message": result.message,
        "end": float(t[-1]),
        "speed_start": float(pu["rotor_speed"][0]),
        "speed_max": float(pu["rotor_speed"][k]),
        "t_speed_max": float(t[k]),
        "speed_end": float(pu["rotor_speed"][-1]),
        "rotor_torque_max": float(np.nanmax(result.rotor_torque) / p.rotor_torque_rated),
        "t_ridge": float(t[stall[0]]) if stall.size else None,
        "t_fine_pitch": float(t[fine[0]]) if fine.size else None,
        "pitch_command_min_deg": float(result.pitch_command_deg.min()),
    }


def linear_drive_train_mode(gains, wind_speed: float = 16.0, params=None) -> dict:
    """Drive-train mode of the linear closed loop at the rule nearest ``wind_speed``.

    The eigenvalue with the largest imaginary part of ``A_bar_i - B_bar_i K_bar_i``
    (the augmented TS model of the 3-DOF + actuator plant with the controller's
    reference model), for comparison with what the nonlinear simulation shows.

    Parameters
    ----------
    gains : MRC gain object
        ``rules``, ``K`` and ``reference`` (e.g. :func:`wtmrc.study.registry.gains`).
    wind_speed : float
        m/s; the rule nearest to it is used.
    params : TurbineParameters, optional
        Default: the NREL 5 MW.

    Returns
    -------
    dict
        ``rule`` (m/s), ``frequency_hz`` (damped), ``damping_ratio``.
    """

    p = _params(params)
    rules = np.asarray(gains.rules, dtype=float)
    i = int(np.argmin(np.abs(rules - wind_speed)))
    ts = TSModel.from_model(DriveTrainActuatorModel(p), rules[i:i + 1])
    aug = augment(ts, gains.reference)
    ev = np.linalg.eigvals(aug.closed_loop(np.asarray(gains.K)[i:i + 1], 0, 0))
    mode = ev[int(np.argmax(ev.imag))]
    return {"rule": float(rules[i]), "frequency_hz": float(mode.imag / (2 * math.pi)),
            "damping_ratio": float(-mode.real / abs(mode))}


#: The model-following targets the book checks (the results chapter), as (scenario, quantity, unit, test, text).
MODEL_FOLLOWING_TARGETS = (
    ("turbulent", "torque RMS error against the reference model, 3 s after each step left out", "p.u.",
     lambda v: v <= 0.01, "<= 0.01 at every mean wind speed"),
    ("turbulent", "rotor-speed RMS error against the reference, relative to the first reproduction's", "-",
     lambda v: v <= 1.1, "<= 1.1 at every mean wind speed"),
    ("gust", "generator torque range (14, 16, 18 m/s)", "p.u.",
     lambda v: 0.97 <= v[0] and v[1] <= 1.03, "within 0.97 .. 1.03"),
    ("simultaneous", "torque t90", "s", lambda v: v <= 1.0, "<= 1.0"),
    ("simultaneous", "power drop", "p.u.", lambda v: abs(v - 0.2) <= 0.02, "0.2 +- 0.02"),
    ("frt", "generator torque at the end of the 150 ms fault (lift-limits)", "p.u.",
     lambda v: v <= 0.05, "<= 0.05"),
)


def model_following_scores(turbulent_rows, gust_rows, simultaneous, frt, speed_baseline_rows=None) -> list[dict]:
    """The summaries of the paper's scenarios scored against :data:`MODEL_FOLLOWING_TARGETS`.

    Parameters
    ----------
    turbulent_rows : list of dict
        :func:`turbulent_summary` rows (one target row each, labelled by wind speed).
    gust_rows : list of dict
        :func:`gust_summary` rows of the scored gusts (14, 16, 18 m/s): their torque range.
    simultaneous : dict
        :func:`simultaneous_summary` of one run.
    frt : dict
        :func:`frt_summary` of one ``lift-limits`` run.
    speed_baseline_rows : list of dict, optional
        :func:`turbulent_summary` rows of the first reproduction (``mrc-block-diagonal``) on the same
        winds: each turbulent run's rotor-speed RMS error is scored relative to it. Without it the
        speed rows are left out.

    Returns
    -------
    list of dict
        One row per quantity: ``scenario``, ``quantity``, ``unit``, ``value`` (a number,
        or ``(min, max)`` for the gust torque range), ``target`` (text) and ``met`` (bool).
        A torque t90 that is never reached counts as ``inf``.
    """
    targets = {(s, q): (u, test, text) for s, q, u, test, text in MODEL_FOLLOWING_TARGETS}
    rows = []

    def add(scenario, quantity, value, label=None):
        unit, test, text = targets[(scenario, quantity)]
        rows.append({"scenario": scenario if label is None else f"{scenario} {label}", "quantity": quantity,
                     "unit": unit, "value": value, "target": text, "met": bool(test(value))})

    for row in turbulent_rows:
        add("turbulent", MODEL_FOLLOWING_TARGETS[0][1], row["torque_rms_error_settled"], f"{row['wind_speed']:g} m/s")
    if speed_baseline_rows is not None:
        base = {r["wind_speed"]: r["speed_rms_error"] for r in speed_baseline_rows}
        for row in turbulent_rows:
            v = row["wind_speed"]
            if v not in base:
                raise ValueError(f"speed_baseline_rows has no run at {v:g} m/s; it has {sorted(base)}")
            add("turbulent", MODEL_FOLLOWING_TARGETS[1][1], row["speed_rms_error"] / base[v], f"{v:g} m/s")
    add("gust", MODEL_FOLLOWING_TARGETS[2][1],
        (min(r["torque_min"] for r in gust_rows), max(r["torque_max"] for r in gust_rows)))
    add("simultaneous", "torque t90", math.inf if simultaneous["t90_torque"] is None else simultaneous["t90_torque"])
    add("simultaneous", "power drop", simultaneous["power_drop"])
    add("frt", MODEL_FOLLOWING_TARGETS[5][1], frt["torque_at_fault_end"])
    return rows




def torsion_rate_decay(result, t_event: float, *, window: float = 2.0, params=None, n_peaks: int = 5):
    """Decay of the drive-train oscillation after an event, from the torsion rate.

    :func:`wtmrc.study.oscillation_decay` of ``omega_r - omega_g / n_G``
    (the rate of the torsion angle, rad/s) on ``[t_event, t_event + window]``,
    first ``n_peaks`` half-wave peaks. The torsion *rate* is used rather than
    the angle: after a grid fault the torque recovers at the rate limit for
    seconds, and the angle follows that slow ramp, so half-waves of the angle
    about its final value are not the 2.2 Hz mode; the rate carries the mode
    with the ramp reduced to a small offset (removed as ``y_final``, the mean
    of the last quarter of the window).
    """

    p = nrel5mw() if params is None else params
    rate = np.asarray(result.rotor_speed) - np.asarray(result.generator_speed) / p.n_G
    t_end = min(float(t_event) + check_positive("window", window), float(result.time[-1]))
    return oscillation_decay(result.time, rate, t_event, t_end=t_end, n_peaks=n_peaks)


def compare_runs(runs: dict, params=None, *, t_start=None, t_event=None, decay_window: float = 2.0) -> list[dict]:
    """Metrics of the same scenario under several controllers, one row per metric.

    Parameters
    ----------
    runs : dict
        ``{controller name: SimulationResult}``.
    t_start : float, optional
        Start of the metrics window (s).
    t_event : float, optional
        An event time (s, e.g. the end of a grid fault): adds the rows
        ``torsion_decay_ratio`` (per period) and ``torsion_damping_ratio`` of
        :func:`torsion_rate_decay`.

    Returns
    -------
    list of dict
        Keys ``key`` (metric name), ``metric`` (label), ``unit`` (display
        unit) and, per controller, the value in display units (``None`` for a
        diverged run, whose metrics do not exist) and ``<name>_si``. A first row
        ``diverged`` says which runs diverged.
    """

    p = nrel5mw() if params is None else params
    values = {}
    for name, r in runs.items():
        if r.diverged:
            values[name] = None
            continue
        m = compute_metrics(r, p.omega_r_rated, t_start=t_start).to_dict()
        vals = {k: float(m[k]) for k in SUMMARY_METRICS}
        if t_event is not None:
            d = torsion_rate_decay(r, t_event, window=decay_window, params=p)
            vals["torsion_decay_ratio"] = float(d.decay_ratio)
            vals["torsion_damping_ratio"] = float(d.damping_ratio)
        values[name] = vals
    keys = list(SUMMARY_METRICS) + (["torsion_decay_ratio", "torsion_damping_ratio"] if t_event is not None else [])
    display = dict(METRIC_DISPLAY)
    display["torsion_decay_ratio"] = ("drive-train decay ratio per period", 1.0, "-")
    display["torsion_damping_ratio"] = ("drive-train damping (log. decrement)", 100.0, "%")
    rows = [{"key": "diverged", "metric": "diverged", "unit": "",
             **{n: ("yes, at %.2f s" % r.diverged_at if r.diverged else "no") for n, r in runs.items()},
             **{f"{n}_si": bool(r.diverged) for n, r in runs.items()}}]
    for k in keys:
        label, scale, unit = display[k]
        row = {"key": k, "metric": label, "unit": unit}
        for n in runs:
            v = None if values[n] is None else values[n][k]
            row[n] = None if v is None else v * scale
            row[f"{n}_si"] = v
        rows.append(row)
    return rows

