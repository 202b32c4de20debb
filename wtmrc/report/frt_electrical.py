"""The fault ride through on the converter model against the paper's emulation: the runs and their numbers.

:func:`electrical_frt_summary` scores one run of ``frt(grid="electrical")``;
:func:`frt_electrical_study` runs the grid of cases (controllers x wind speeds x voltage
profiles x converters) and the paper's emulation beside them, and returns the rows.
"""

from __future__ import annotations

import math

import numpy as np

from wtmrc.plant.converter import ConverterParameters
from wtmrc.plant.turbine import nrel5mw
from wtmrc.sim.inputs import VoltageProfile
from wtmrc.study import scenarios
from wtmrc.study.evaluation import drive_train_oscillation

__all__ = ["FRT_START", "FRT_DURATION", "VOLTAGE_PROFILES", "CHOPPERS", "electrical_frt_summary",
           "emulation_summary", "PROFILE_LABELS", "CHOPPER_LABELS", "CONTROLLERS", "frt_electrical_study",
           "frt_electrical_runs", "case_rows", "damping_by_controller", "damping_rows", "SENSITIVITY",
           "SENSITIVITY_DURATION", "frt_sensitivity_study", "sensitivity_by"]

#: The fault's start and length in s (the paper's case).
FRT_START, FRT_DURATION = 2.0, 0.15

#: The two voltage profiles: the paper's 0 p.u. for 150 ms, and a grid-code profile (0.2 p.u. for 150 ms,
#: then a linear recovery to 0.9 p.u. 1.5 s after the fault's start).
VOLTAGE_PROFILES = {
    "zero": VoltageProfile.dip(FRT_START, FRT_DURATION),
    "grid-code": VoltageProfile.dip(FRT_START, FRT_DURATION, residual=0.2, recovery=1.35, recovered=0.9),
}

#: The chopper's rating in p.u. of rated power: full (the default converter) and none (the generator
#: power follows the grid power, the case the paper's emulation stands for).
CHOPPERS = {"full": 1.1, "none": 0.0}
#: How the chapter's tables name the voltage profiles.
PROFILE_LABELS = {"zero": "0 p.u. dip", "grid-code": "grid-code profile"}
#: How the chapter's tables name the choppers.
CHOPPER_LABELS = {"full": "full chopper", "none": "no chopper"}


#: The controllers of the chapter: the MRC laws (the two-degree-of-freedom one and the paper's law as first
#: reproduced) and both PI baselines (the package's tuning and ROSCO's pitch-loop tuning).
CONTROLLERS = ("mrc-2dof", "mrc-block-diagonal", "pi", "pi-rosco")

#: The converter values the sensitivity study varies, each with the values it runs besides the default
#: (:class:`~wtmrc.plant.converter.ConverterParameters`): the assumptions without an NREL 5 MW source that
#: reach the drive train or the DC link: DC-link capacitance (F), generator-side current loop (s), grid-side
#: current limit (p.u.), K factor, the active current's rate of rise (p.u./s).
SENSITIVITY = {
    "C_dc": (0.05, 0.2),
    "tau_gen": (0.005, 0.02),
    "I_max": (1.0, 1.3),
    "K": (1.0, 4.0),
    "rr_ip": (1.0, 100.0),
}

#: Length in s of a sensitivity run: the fault at 2 s and the 4 s of oscillation the damping is measured on.
SENSITIVITY_DURATION = 6.5


def _voltage_return(result) -> float:
    """The time in s at which the grid voltage is back above 0.9 p.u. after the dip."""
    t, V = result.time, result.grid_voltage
    low = np.flatnonzero(V < 0.9)
    if not low.size:
        return math.nan
    back = np.flatnonzero((t > t[low[-1]]) & (V >= 0.9))
    return float(t[back[0]]) if back.size else math.nan


def _oscillation(result, t_from, params) -> dict:
    """The drive-train oscillation for 4 s from ``t_from``; NaN frequency and damping where its first peak
    stays below 1e-4 of rated torque (no oscillation to speak of: a ratio of rounding errors)."""
    t_end = min(t_from + 4.0, float(result.time[-1]))
    none = {"frequency_hz": math.nan, "damping_ratio": math.nan}
    try:
        d = drive_train_oscillation(result, t_from, t_end, params)
    except ValueError:  # too few peaks
        return {**none, "first_peak": 0.0}
    return {**d, **none} if not d["first_peak"] >= 1e-4 * params.T_g_rated else d


def electrical_frt_summary(result, conv: ConverterParameters, params=None) -> dict:
    """Numbers of one run on the electrical grid.

    Keys: ``v_dc_min``, ``v_dc_max`` (V) and ``v_dc_within`` (inside the converter's
    limits); ``chopper_energy`` (J); ``torque_min`` (p.u., the delivered torque);
    ``torque_fall_time`` (s from the dip to 0.1 p.u., NaN if it never gets there);
    ``speed_max`` (p.u.); ``pitch_max_deg``; ``power_recovery`` (s from the voltage's
    return above 0.9 p.u. to the grid power's return above 90 % of its pre-fault value,
    NaN if it does not within the run); ``iq_max`` (p.u.); and the drive-train
    oscillation from the voltage's return (``frequency_hz``, ``damping_ratio``,
    ``first_peak`` in N m).
    """
    p = nrel5mw() if params is None else params
    t = result.time
    pre = float(result.grid_active_power[0])
    t_back = _voltage_return(result)
    dip = float(t[np.flatnonzero(result.grid_voltage < 0.9)[0]])
    low = np.flatnonzero((t >= dip) & (result.generator_torque < 0.1 * p.T_g_rated))
    ok = np.flatnonzero((t >= t_back) & (result.grid_active_power >= 0.9 * pre))
    out = {
        "v_dc_min": float(result.dc_link_voltage.min()), "v_dc_max": float(result.dc_link_voltage.max()),
        "chopper_energy": float(result.chopper_energy[-1]),
        "torque_min": float(result.generator_torque.min() / p.T_g_rated),
        "torque_fall_time": float(t[low[0]] - dip) if low.size else math.nan,
        "speed_max": float(result.rotor_speed.max() / p.omega_r_rated),
        "pitch_max_deg": float(result.pitch_deg.max()),
        "power_recovery": float(t[ok[0]] - t_back) if ok.size else math.nan,
        "iq_max": float(result.grid_reactive_current.max()),
    }
    out["v_dc_within"] = conv.v_dc_min <= out["v_dc_min"] and out["v_dc_max"] <= conv.v_dc_max
    out.update(_oscillation(result, t_back, p))
    return out


def emulation_summary(result, params=None) -> dict:
    """The same numbers, where they exist, for a run of the paper's emulation (``frt()``)."""
    p = nrel5mw() if params is None else params
    t = result.time
    t0, t1 = FRT_START, FRT_START + FRT_DURATION
    low = np.flatnonzero((t >= t0) & (result.generator_torque < 0.1 * p.T_g_rated))
    out = {
        "torque_min": float(result.generator_torque.min() / p.T_g_rated),
        "torque_fall_time": float(t[low[0]] - t0) if low.size else math.nan,
        "speed_max": float(result.rotor_speed.max() / p.omega_r_rated),
        "pitch_max_deg": float(result.pitch_deg.max()),
    }
    out.update(_oscillation(result, t1, p))
    return out


def frt_electrical_study(controllers=CONTROLLERS, winds=(16.0, 12.0),
                         profiles=tuple(VOLTAGE_PROFILES), choppers=tuple(CHOPPERS), *, duration: float = 10.0,
                         params=None) -> list[dict]:
    """Rows of every case: ``controller``, ``wind``, ``grid`` (``"emulation"`` or the profile's name),
    ``chopper`` (its name, or ``None`` for the emulation) and the summary's numbers."""
    p = nrel5mw() if params is None else params
    rows = []
    for ctrl in controllers:
        for v in winds:
            emu = scenarios.frt(v, controller=ctrl, duration=duration)
            rows.append({"controller": ctrl, "wind": v, "grid": "emulation", "chopper": None,
                         "diverged": emu.diverged, **emulation_summary(emu, p)})
            for prof in profiles:
                for ch in choppers:
                    conv = ConverterParameters.for_turbine(p, P_ch_max=CHOPPERS[ch] * p.P_el_rated)
                    r = scenarios.frt(v, controller=ctrl, duration=duration, grid="electrical",
                                      voltage=VOLTAGE_PROFILES[prof], converter=conv)
                    rows.append({"controller": ctrl, "wind": v, "grid": prof, "chopper": ch, "diverged": r.diverged,
                                 **electrical_frt_summary(r, conv, p)})
    return rows


def frt_electrical_runs(controller: str = "mrc-2dof", wind: float = 16.0, profile: str = "zero", *,
                        duration: float = 10.0, params=None) -> dict:
    """One case three ways, for the figures: ``{"emulation" | "no chopper" | "chopper": SimulationResult}``.

    ``"emulation"`` is the paper's (``frt()``, the torque reference to 0 for 150 ms); the two others run
    the voltage profile ``profile`` of :data:`VOLTAGE_PROFILES` on the converter model without a chopper
    and with the full one (:data:`CHOPPERS`).
    """
    p = nrel5mw() if params is None else params
    runs = {"emulation": scenarios.frt(wind, controller=controller, duration=duration)}
    for label, ch in (("no chopper", "none"), ("chopper", "full")):
        conv = ConverterParameters.for_turbine(p, P_ch_max=CHOPPERS[ch] * p.P_el_rated)
        runs[label] = scenarios.frt(wind, controller=controller, duration=duration, grid="electrical",
                                    voltage=VOLTAGE_PROFILES[profile], converter=conv)
    return runs


def case_rows(rows, controller: str = "mrc-2dof", wind: float = 16.0, params=None) -> list[dict]:
    """The rows of one controller and wind speed of :func:`frt_electrical_study`, for the chapter's tables.

    Each row gains ``case`` (``"emulation"``, or the profile's and the chopper's labels,
    :data:`PROFILE_LABELS`, :data:`CHOPPER_LABELS`, e.g. ``"0 p.u. dip, no chopper"``), ``first_peak_pu`` (the
    first peak of the generator's acceleration torque per rated torque), ``torque_fall_ms`` and
    ``chopper_energy_mj``; the electrical keys are ``None`` for the emulation.
    """
    p = nrel5mw() if params is None else params
    out = []
    for r in rows:
        if r["controller"] != controller or r["wind"] != wind:
            continue
        case = "emulation" if r["grid"] == "emulation" else f"{PROFILE_LABELS[r['grid']]}, {CHOPPER_LABELS[r['chopper']]}"
        energy = r.get("chopper_energy")
        out.append({**r, "case": case, "first_peak_pu": r["first_peak"] / p.T_g_rated,
                    "torque_fall_ms": 1e3 * r["torque_fall_time"],
                    "chopper_energy_mj": None if energy is None else energy / 1e6})
    return out


def damping_by_controller(rows, grid: str = "zero", chopper: str = "none") -> dict:
    """``{(controller, wind): damping ratio}`` of the drive-train oscillation after the fault of one case."""
    return {(r["controller"], r["wind"]): r["damping_ratio"] for r in rows
            if r["grid"] == grid and r["chopper"] == chopper}


def damping_rows(rows, chopper: str = "none") -> list[dict]:
    """``controller``, ``wind`` and the damping ratio after each voltage profile (keys of
    :data:`VOLTAGE_PROFILES`) for ``chopper``, one row per controller and wind speed."""
    by = {g: damping_by_controller(rows, grid=g, chopper=chopper) for g in VOLTAGE_PROFILES}
    first = by[next(iter(VOLTAGE_PROFILES))]
    return [{"controller": c, "wind": v, **{g: by[g][(c, v)] for g in VOLTAGE_PROFILES}} for (c, v) in first]


def frt_sensitivity_study(controller: str = "mrc-2dof", wind: float = 16.0, profile: str = "zero",
                          choppers=tuple(CHOPPERS), sweep=None, *, duration: float = SENSITIVITY_DURATION,
                          params=None) -> list[dict]:
    """The fault on the converter model with one assumed converter value changed at a time.

    Parameters
    ----------
    controller, wind, profile : str, float, str
        The case (a registry name, m/s, a key of :data:`VOLTAGE_PROFILES`); by default the
        paper's 0 p.u. dip of 150 ms at 16 m/s under ``mrc-2dof``.
    choppers : tuple of str
        Keys of :data:`CHOPPERS`, each run in full.
    sweep : dict, optional
        ``{ConverterParameters field: values}``; :data:`SENSITIVITY` by default.
    duration : float
        Length of each run in s.

    Returns
    -------
    list of dict
        One row per chopper and value, the default converter first (``parameter`` =
        ``"default"``): ``chopper``, ``parameter``, ``value`` (``None`` for the default),
        ``diverged``, the numbers of :func:`electrical_frt_summary`, and
        ``first_peak_pu``, ``torque_fall_ms``.
    """
    p = nrel5mw() if params is None else params
    sweep = SENSITIVITY if sweep is None else sweep
    if profile not in VOLTAGE_PROFILES:
        raise ValueError(f"profile must be one of {sorted(VOLTAGE_PROFILES)}, got {profile!r}")
    cases = [("default", None)] + [(name, v) for name, values in sweep.items() for v in values]
    rows = []
    for ch in choppers:
        if ch not in CHOPPERS:
            raise ValueError(f"choppers must be keys of {sorted(CHOPPERS)}, got {ch!r}")
        for name, value in cases:
            changes = {} if value is None else {name: value}
            conv = ConverterParameters.for_turbine(p, P_ch_max=CHOPPERS[ch] * p.P_el_rated, **changes)
            r = scenarios.frt(wind, controller=controller, duration=duration, grid="electrical",
                              voltage=VOLTAGE_PROFILES[profile], converter=conv)
            s = electrical_frt_summary(r, conv, p)
            rows.append({"chopper": ch, "parameter": name, "value": value, "diverged": r.diverged, **s,
                         "first_peak_pu": s["first_peak"] / p.T_g_rated, "torque_fall_ms": 1e3 * s["torque_fall_time"]})
    return rows


def sensitivity_by(rows, chopper: str = "none") -> dict:
    """``{(parameter, value): row}`` of :func:`frt_sensitivity_study` for one chopper (the default: ``("default", None)``)."""
    return {(r["parameter"], r["value"]): r for r in rows if r["chopper"] == chopper}
