"""The chapter "On measured signals" (``book/measured.md``): its computations and figures.

:func:`compute` runs the book's controller and the ROSCO-tuned PI on ideal and
on estimated measurements (:mod:`wtmrc.measured`) in the turbulent, gust and
FRT scenarios, short runs so that the chapter executes in seconds;
:func:`noise_sweep` scales the sensor noise; :func:`monte_carlo` is a small
campaign over seeds on estimated measurements. The ``plot_*`` functions take
those results and return matplotlib figures; nothing is simulated in them.
Signals are in per unit of the rated values, pitch in degrees.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ._style import paper_style

__all__ = [
    "FIGURES",
    "ESTIMATORS",
    "PI_NAMES",
    "NOISE_FACTORS",
    "compute",
    "scenario_rows",
    "estimator_rows",
    "pi_rows",
    "noise_sweep",
    "noise_sources",
    "estimate_lag",
    "monte_carlo",
    "plot_scenarios",
    "plot_estimators",
    "plot_pi",
    "plot_noise_sweep",
    "plot_figures",
    "make_figures",
]

#: File names of the chapter's figures, in chapter order.
FIGURES = ("measured_scenarios.png", "measured_estimators.png", "measured_pi.png", "measured_montecarlo.png",
           "measured_noise_sweep.png")
#: The wind estimators compared (name of :data:`wtmrc.measured.WIND_ESTIMATORS` -> label); the first feeds the premise.
ESTIMATORS = {"observer": "drive-train Kalman filter (wind as a state)", "ekf": "ROSCO's EKF (ROSCO's R_m)",
              "ekf-sensors": "EKF, R_m from the sensors", "ts": "TS observer (LMI)"}
#: The PI baselines run on sensors: ROSCO's linear-fit schedule and the exact per-point one, both filtered.
PI_NAMES = ("pi-rosco", "pi-rosco-exact")
#: Factors on every sensor noise level in :func:`noise_sweep`.
NOISE_FACTORS = (0.0, 1.0, 3.0, 10.0, 30.0, 60.0, 100.0)
_MONITORS = tuple(k for k in ESTIMATORS if k != "observer")


def _errors(result, wrapper, after):
    from ..measured import wind_estimate_errors

    e = wind_estimate_errors(result, wrapper, after=after)
    return {"observer": e["wind_speed"], **{k: e[f"wind_speed_{k}"] for k in _MONITORS}}


def compute(*, wind_speed: float = 16.0, seed: int = 1, duration: float = 40.0, after: float = 10.0) -> dict:
    """The chapter's runs (about 15 s here).

    Returns
    -------
    dict
        ``wind_speed``, ``seed``, ``after``; ``mrc``: ``{"turbulent" | "gust" | "frt": {"ideal": result,
        "estimated": result}}`` of the book's controller (turbulence ``duration`` s; the gust and FRT
        scenarios at their own lengths); ``wrapper``: the :class:`wtmrc.measured.EstimatedMeasurements`
        of the estimated turbulent run (with every estimator of :data:`ESTIMATORS` as a monitor);
        ``errors``: ``{"point" | "rotor-effective": {estimator: RMS error after ``after`` s, m/s}}``,
        the second from the same run with the rotor-effective wind as the plant's input; ``effective``:
        that run and its wrapper; ``pi``: ``{name: {"ideal": result, "estimated": result}}`` for
        :data:`PI_NAMES` in the same turbulence; ``told``: ``wind_noise`` ((m/s)^2/s) and ``wind_rms``
        (m/s) of the drive-train filter on the rotor-effective wind with its random walk from that wind's
        spectrum (:func:`wtmrc.estimation.wind_noise_intensity` at 1 s).
    """
    from .. import scenarios
    from ..estimation import wind_noise_intensity
    from ..measured import EstimatedMeasurements, wind_estimate_errors, with_measurements
    from ..turbine import nrel5mw
    from ..wind import rotor_effective_filter, turbulent_wind

    inner = scenarios.resolve_controller("mrc-2dof")
    out = {"wind_speed": float(wind_speed), "seed": int(seed), "after": float(after), "duration": float(duration)}
    w = EstimatedMeasurements(inner, seed=seed, monitors=_MONITORS)
    mrc = {"turbulent": {"ideal": scenarios.turbulent(wind_speed, seed=seed, duration=duration, controller=inner),
                         "estimated": scenarios.turbulent(wind_speed, seed=seed, duration=duration, controller=w)}}
    out["wrapper"] = w
    for name, func in (("gust", scenarios.gust), ("frt", scenarios.frt)):
        mrc[name] = {"ideal": func(wind_speed, controller=inner),
                     "estimated": func(wind_speed, controller=EstimatedMeasurements(inner, seed=seed))}
    out["mrc"] = mrc
    wind = rotor_effective_filter(turbulent_wind(wind_speed, duration, 0.05, seed=seed), nrel5mw().R)
    w_eff = EstimatedMeasurements(inner, seed=seed, monitors=_MONITORS)
    r_eff = scenarios.turbulent(wind_speed, seed=seed, duration=duration, controller=w_eff, wind=wind)
    out["effective"] = {"result": r_eff, "wrapper": w_eff}
    out["errors"] = {"point": _errors(mrc["turbulent"]["estimated"], w, after),
                     "rotor-effective": _errors(r_eff, w_eff, after)}
    # the drive-train filter told the wind it faces: its random walk from the rotor-effective spectrum
    q = wind_noise_intensity(wind_speed, 1.0, rotor_effective=True)
    w_told = EstimatedMeasurements(inner, seed=seed, observer_options={"wind_noise": q})
    r_told = scenarios.turbulent(wind_speed, seed=seed, duration=duration, controller=w_told, wind=wind)
    out["told"] = {"wind_noise": q, "wind_rms": wind_estimate_errors(r_told, w_told, after=after)["wind_speed"]}
    out["pi"] = {name: {"ideal": scenarios.turbulent(wind_speed, seed=seed, duration=duration, controller=name),
                        "estimated": scenarios.turbulent(wind_speed, seed=seed, duration=duration,
                                                         controller=with_measurements(name, "estimated", seed=seed))}
                 for name in PI_NAMES}
    return out


def scenario_rows(data: dict) -> list[dict]:
    """Rows ``what``, ``ideal``, ``estimated`` comparing the book's controller on the two kinds of measurement."""
    from ..scenarios import frt_summary, gust_summary, turbulent_summary

    v = data["wind_speed"]
    m = data["mrc"]
    turb = {k: turbulent_summary({v: r})[0] for k, r in m["turbulent"].items()}
    gust = {k: gust_summary({v: r})[0] for k, r in m["gust"].items()}
    frt = {k: frt_summary(r) for k, r in m["frt"].items()}
    spec = (
        ("turbulence: torque RMS error against the reference model, settled (p.u.)", turb, "torque_rms_error_settled"),
        ("turbulence: rotor-speed RMS error (p.u.)", turb, "speed_rms_error"),
        ("gust: max rotor speed (p.u.)", gust, "speed_max"),
        ("gust: torque range (p.u.)", gust, None),
        ("FRT: generator torque at the end of the fault (p.u.)", frt, "torque_at_fault_end"),
        ("FRT: max rotor speed (p.u.)", frt, "speed_max"),
    )
    rows = []
    for label, table, key in spec:
        if key is None:
            rows.append({"what": label, **{k: f"{t['torque_min']:.3f} .. {t['torque_max']:.3f}" for k, t in table.items()}})
        else:
            rows.append({"what": label, **{k: float(t[key]) for k, t in table.items()}})
    return rows


def estimator_rows(data: dict) -> list[dict]:
    """Rows ``estimator``, ``point``, ``rotor-effective``: RMS error of each wind estimate (m/s) after ``after`` s."""
    e = data["errors"]
    return [{"estimator": label, "point": e["point"][k], "rotor-effective": e["rotor-effective"][k]}
            for k, label in ESTIMATORS.items()]


def _speed_rms(result) -> float:
    from ..turbine import nrel5mw

    return float(np.sqrt(np.mean((result.rotor_speed / nrel5mw().omega_r_rated - 1.0) ** 2)))


def _pitch_travel(result) -> float:
    return float(np.sum(np.abs(np.diff(result.pitch_deg))))


def pi_rows(data: dict) -> list[dict]:
    """Rows ``controller``, ``measurements``, ``speed_rms`` (p.u.), ``speed_max`` (p.u.), ``pitch_travel`` (deg)."""
    from ..turbine import nrel5mw

    rated = nrel5mw().omega_r_rated
    runs = {"mrc-2dof": data["mrc"]["turbulent"], **data["pi"]}
    return [{"controller": name, "measurements": kind, "speed_rms": _speed_rms(r),
             "speed_max": float(r.rotor_speed.max() / rated), "pitch_travel": _pitch_travel(r)}
            for name, pair in runs.items() for kind, r in pair.items()]


def noise_sweep(factors=NOISE_FACTORS, *, wind_speed: float = 16.0, seed: int = 1, duration: float = 20.0,
                after: float = 5.0) -> list[dict]:
    """The book's controller on estimated measurements with every sensor noise level times each factor.

    Returns
    -------
    list of dict
        ``factor``, ``diverged``, ``diverged_at`` (s or None), ``message`` (the loss of track or the
        divergence, with its time), ``wind_rms`` (m/s, after ``after`` s), ``torque_rms_error_settled``
        (p.u.), ``speed_rms`` (p.u.); NaN for the numbers of a run that ended early.
    """
    from .. import scenarios
    from ..measured import EstimatedMeasurements, divergence_message, sensors_scaled, wind_estimate_errors

    inner = scenarios.resolve_controller("mrc-2dof")
    rows = []
    for f in factors:
        w = EstimatedMeasurements(inner, sensors_scaled(f), seed=seed)
        r = scenarios.turbulent(wind_speed, seed=seed, duration=duration, controller=w)
        row = {"factor": float(f), "diverged": bool(r.diverged), "diverged_at": r.diverged_at if r.diverged else None,
               "message": divergence_message(r, w) if r.diverged else r.message,
               "wind_rms": math.nan, "torque_rms_error_settled": math.nan, "speed_rms": math.nan}
        if not r.diverged:
            row["wind_rms"] = wind_estimate_errors(r, w, after=after)["wind_speed"]
            row["torque_rms_error_settled"] = scenarios.turbulent_summary({wind_speed: r})[0]["torque_rms_error_settled"]
            row["speed_rms"] = _speed_rms(r)
        rows.append(row)
    return rows


def noise_sources(*, wind_speed: float = 16.0, seed: int = 1, duration: float = 20.0, after: float = 5.0) -> dict:
    """RMS error of the premise's wind estimate (m/s) with only the generator-speed noise, and with every noise but it.

    Quantisation and delays stay as in :data:`wtmrc.sensors.NREL5MW_SENSORS`. Returns
    ``{"generator speed only": rms, "all but generator speed": rms}``.
    """
    from dataclasses import replace

    from .. import scenarios
    from ..measured import EstimatedMeasurements, wind_estimate_errors
    from ..sensors import NREL5MW_SENSORS as S

    inner = scenarios.resolve_controller("mrc-2dof")
    cases = {"generator speed only": replace(S.scaled(0.0), generator_speed_noise=S.generator_speed_noise),
             "all but generator speed": replace(S, generator_speed_noise=0.0)}
    out = {}
    for name, sensors in cases.items():
        w = EstimatedMeasurements(inner, sensors, seed=seed)
        r = scenarios.turbulent(wind_speed, seed=seed, duration=duration, controller=w)
        out[name] = wind_estimate_errors(r, w, after=after)["wind_speed"]
    return out


def estimate_lag(result, wrapper, *, after: float = 10.0, max_lag: float = 1.0) -> dict:
    """How far the premise's wind estimate lags the wind, and what that lag alone costs.

    Returns ``lag`` (s, the shift of the wind that brings it closest to the estimate, on the result's
    output grid), ``rms_shifted`` (m/s, the estimate's RMS error against the shifted wind) and
    ``rms_of_lag`` (m/s, the wind's RMS difference from itself shifted by ``lag``).
    """
    from ..measured import estimate_columns

    t, v = result.time, result.wind_speed
    est = estimate_columns(result, wrapper)["wind_speed_estimate"]
    step = float(t[1] - t[0])
    best = None
    for k in range(int(round(max_lag / step)) + 1):
        keep = t[k:] >= after
        e = float(np.sqrt(np.mean((est[k:][keep] - v[:v.size - k][keep]) ** 2)))
        if best is None or e < best[1]:
            best = (k, e)
    k, e = best
    keep = t[k:] >= after
    own = float(np.sqrt(np.mean((v[k:][keep] - v[:v.size - k][keep]) ** 2)))
    return {"lag": k * step, "rms_shifted": e, "rms_of_lag": own}


def monte_carlo(seeds=3, *, wind_speeds=(12.0, 18.0), controllers=("mrc-2dof", "pi-rosco"), duration: float = 30.0):
    """:func:`wtmrc.montecarlo.monte_carlo` on estimated measurements, in this process (``workers=1``)."""
    from ..montecarlo import monte_carlo as campaign

    return campaign(seeds, wind_speeds=wind_speeds, controllers=controllers, duration=duration, workers=1,
                    progress=False, measurements="estimated")


# --------------------------------------------------------------------------------------
# Figures
# --------------------------------------------------------------------------------------

_KIND = {"ideal": ("0.45", "ideal (exact state)"), "estimated": ("tab:blue", "estimated")}


def plot_scenarios(data: dict):
    """The book's controller on ideal and estimated measurements: turbulence, gust, FRT (columns);
    rotor speed, generator torque with its reference model, pitch (rows)."""
    import matplotlib.pyplot as plt

    from ..turbine import nrel5mw

    p = nrel5mw()
    titles = {"turbulent": f"turbulence, {data['wind_speed']:g} m/s, seed {data['seed']}",
              "gust": f"gust from {data['wind_speed']:g} m/s", "frt": "fault ride through"}
    windows = {"turbulent": None, "gust": None, "frt": (1.0, 6.0)}
    with paper_style():
        fig, axes = plt.subplots(3, 3, figsize=(11.0, 7.2), sharex="col")
        for j, (scen, pair) in enumerate(data["mrc"].items()):
            for kind, r in pair.items():
                colour, label = _KIND[kind]
                t = r.time
                keep = slice(None) if windows[scen] is None else (t >= windows[scen][0]) & (t <= windows[scen][1])
                axes[0, j].plot(t[keep], r.rotor_speed[keep] / p.omega_r_rated, color=colour, lw=1.0, label=label)
                axes[1, j].plot(t[keep], r.generator_torque[keep] / p.T_g_rated, color=colour, lw=1.0, label=label)
                axes[2, j].plot(t[keep], r.pitch_deg[keep], color=colour, lw=1.0)
                if kind == "ideal":
                    axes[1, j].plot(t[keep], r.generator_torque_ref_model[keep] / p.T_g_rated, "k--", lw=0.8,
                                    label="reference model")
            axes[0, j].set_title(titles[scen], fontsize=10)
            axes[2, j].set_xlabel("time (s)")
        axes[0, 0].set_ylabel("rotor speed (p.u.)")
        axes[1, 0].set_ylabel("generator torque (p.u.)")
        axes[2, 0].set_ylabel("pitch (deg)")
        axes[1, 0].legend(fontsize=7, loc="lower left")
        fig.tight_layout()
    return fig


def plot_estimators(data: dict, window=(20.0, 35.0)):
    """Each wind estimate against the wind the rotor sees (top: the hub-height point series; bottom: the
    rotor-effective wind as the plant's input), in a window of the turbulent run."""
    import matplotlib.pyplot as plt

    runs = (("hub-height point wind", data["mrc"]["turbulent"]["estimated"], data["wrapper"]),
            ("rotor-effective wind", data["effective"]["result"], data["effective"]["wrapper"]))
    colours = {"observer": "tab:blue", "ekf": "tab:red", "ekf-sensors": "tab:orange", "ts": "tab:green"}
    with paper_style():
        fig, axes = plt.subplots(2, 1, figsize=(8.0, 5.6), sharex=True)
        for a, (title, r, w) in zip(axes, runs):
            h = w.history()
            keep = (r.time >= window[0]) & (r.time <= window[1])
            a.plot(r.time[keep], r.wind_speed[keep], color="k", lw=1.6, label="wind the rotor sees")
            hk = (h["time"] >= window[0]) & (h["time"] <= window[1])
            for k, label in ESTIMATORS.items():
                key = "wind_speed_estimate" if k == "observer" else f"wind_speed_estimate_{k}"
                a.plot(h["time"][hk], h[key][hk], color=colours[k], lw=0.9, label=label)
            a.set_ylabel("wind speed (m/s)")
            a.set_title(title, fontsize=10)
        axes[1].legend(fontsize=7, ncol=2, loc="lower left")
        axes[1].set_xlabel("time (s)")
        fig.tight_layout()
    return fig


def plot_pi(data: dict):
    """Left: the two PI schedules (``K_P`` over wind speed: exact per point and ROSCO's linear fit);
    right: rotor speed of the PIs and the MRC on estimated measurements in the same turbulence."""
    import matplotlib.pyplot as plt

    from ..baseline import tune_pitch_pi
    from ..turbine import nrel5mw

    p = nrel5mw()
    exact, linear = tune_pitch_pi(p), tune_pitch_pi(p, fit="linear")
    colours = {"mrc-2dof": "tab:blue", "pi-rosco": "tab:red", "pi-rosco-exact": "tab:purple"}
    with paper_style():
        fig, axes = plt.subplots(1, 2, figsize=(10.0, 3.6), gridspec_kw={"width_ratios": [1, 1.6]})
        axes[0].plot(exact.wind_speed, -exact.kp, "o-", ms=3, color="tab:purple", label="exact per point")
        axes[0].plot(linear.wind_speed, -linear.kp, "s-", ms=3, color="tab:red", label="ROSCO: A, B linear in v")
        axes[0].set_xlabel("wind speed (m/s)")
        axes[0].set_ylabel("$-K_P$ (s)")
        axes[0].legend(fontsize=8)
        runs = {"mrc-2dof": data["mrc"]["turbulent"]["estimated"],
                **{n: pair["estimated"] for n, pair in data["pi"].items()}}
        for name, r in runs.items():
            axes[1].plot(r.time, r.rotor_speed / p.omega_r_rated, color=colours.get(name), lw=1.0, label=name)
        axes[1].set_xlabel("time (s)")
        axes[1].set_ylabel("rotor speed (p.u.)")
        axes[1].set_title("on estimated measurements", fontsize=10)
        axes[1].legend(fontsize=8)
        fig.tight_layout()
    return fig


def plot_noise_sweep(rows: list[dict]):
    """Wind-estimate and torque errors over the factor on the sensor noise; the runs that ended early marked."""
    import matplotlib.pyplot as plt

    from ..measured import TORQUE_TARGET, WIND_ESTIMATE_TARGET

    f = np.array([max(r["factor"], 0.3) for r in rows])  # 0 drawn at 0.3 on the log axis
    with paper_style():
        fig, axes = plt.subplots(1, 2, figsize=(9.0, 3.4))
        for a, key, target, label in ((axes[0], "wind_rms", WIND_ESTIMATE_TARGET, "wind-estimate RMS error (m/s)"),
                                      (axes[1], "torque_rms_error_settled", TORQUE_TARGET,
                                       "torque RMS error, settled (p.u.)")):
            y = np.array([r[key] for r in rows])
            a.plot(f, y, "o-", ms=4, color="tab:blue")
            a.axhline(target, color="tab:red", ls="--", lw=0.9, label="target of issue 12")
            for r, x in zip(rows, f):
                if r["diverged"]:
                    a.axvline(x, color="0.4", ls=":", lw=1.0)
                    a.text(x, a.get_ylim()[1], f" lost at {r['diverged_at']:.2g} s", rotation=90, va="top",
                           fontsize=7, color="0.3")
            a.set_xscale("log")
            a.set_xlabel("factor on every sensor noise level (0 drawn at 0.3)")
            a.set_ylabel(label)
            a.legend(fontsize=7, loc="center left")
        fig.tight_layout()
    return fig


def plot_figures(data: dict, sweep: list[dict], campaign) -> dict:
    """The chapter's figures (file name -> matplotlib figure)."""
    from .comparison import plot_intervals

    figs = [plot_scenarios(data), plot_estimators(data), plot_pi(data),
            plot_intervals(campaign, ["rotor_speed_rms_error", "max_overspeed_relative", "pitch_travel_deg"]),
            plot_noise_sweep(sweep)]
    return dict(zip(FIGURES, figs))


def make_figures(out_dir) -> list[Path]:
    """Compute as the chapter does and write :data:`FIGURES` into ``out_dir``; returns the paths."""
    from .registry import save

    figs = plot_figures(compute(), noise_sweep(), monte_carlo())
    return [save(fig, name, out_dir) for name, fig in figs.items()]
