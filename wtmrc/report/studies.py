"""The computations behind the book's beyond-the-paper chapters: IEA 15 MW and measured signals.

The chapters ``book/iea15mw.md`` and ``book/measured.md`` call these functions,
and :mod:`wtmrc.report` calls the same ones to redraw their figures; the
drawing is in ``wtmrc.report.plots.iea15mw`` and ``wtmrc.report.plots.measured``, which
only take what is computed here.

- IEA 15 MW: :func:`iea15mw_study` designs the turbine's controller from its
  turbine file and runs the MRC and the ROSCO-tuned PI baseline on the three
  scenarios; :func:`iea15mw_controller_runs` runs another MRC controller on the
  same scenarios; :func:`iea15mw_summaries` and :func:`iea15mw_rows` score them.
- Measured signals: :func:`measured_study` runs the book's controller and the
  ROSCO-tuned PI on ideal and on estimated measurements (:mod:`wtmrc.measure`)
  in the turbulent, gust and FRT scenarios, short runs so that the chapter
  executes in seconds; :func:`measured_noise_sweep` scales the sensor noise;
  :func:`measured_monte_carlo` is a small campaign over seeds on estimated
  measurements; the ``measured_*_rows`` functions tabulate them.

Signals are in per unit of the rated values, pitch in degrees.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from wtmrc.control.pi_tuning import tune_pitch_pi
from wtmrc.measure.estimation import wind_noise_intensity
from wtmrc.measure.measured import (
    EstimatedMeasurements,
    divergence_message,
    estimate_columns,
    sensors_scaled,
    wind_estimate_errors,
)
from wtmrc.measure.sensors import NREL5MW_SENSORS as S
from wtmrc.plant.turbine import nrel5mw
from wtmrc.plant.turbines import load_turbine
from wtmrc.plant.wind import check_wind_field
from wtmrc.study import scenarios
from wtmrc.study.evaluation import frt_summary, gust_summary, turbulent_summary
from wtmrc.study.measured_runs import with_measurements
from wtmrc.study.montecarlo import monte_carlo as campaign
from wtmrc.study.registry import build, designs, gains, mrc, pi

__all__ = [
    "iea15mw_study",
    "iea15mw_controller_runs",
    "iea15mw_summaries",
    "iea15mw_rows",
    "MEASURED_ESTIMATORS",
    "MEASURED_PI_NAMES",
    "MEASURED_NOISE_FACTORS",
    "measured_study",
    "measured_scenario_rows",
    "measured_estimator_rows",
    "measured_pi_rows",
    "measured_noise_sweep",
    "measured_noise_sources",
    "measured_estimate_lag",
    "measured_monte_carlo",
]

# --------------------------------------------------------------------------------------
# The IEA 15 MW chapter (book/iea15mw.md)
# --------------------------------------------------------------------------------------


def iea15mw_study(turbine="iea15mw", *, wind_speed: float = 16.0, seed: int = 1,
                  frt_output_dt: float = 0.002) -> dict:
    """Designs and scenario runs of the chapter (about 25 s for the IEA 15 MW).

    Returns
    -------
    dict
        ``turbine``, ``wind_speed``; ``rotor``, ``torque`` (:class:`wtmrc.design.Design`),
        ``combined`` (:class:`wtmrc.design.CombinedDesign`), ``gains``
        (:class:`wtmrc.design.MRCController` built from them: ``"mrc-block-diagonal"``, the
        first reproduction's controller), ``pi``
        (:class:`wtmrc.control.PIBaseline`); ``turbulent``, ``gust``,
        ``frt``: ``{"mrc": SimulationResult, "pi": SimulationResult}`` at
        ``wind_speed`` (turbulence seed ``seed``; the FRT recorded every
        ``frt_output_dt`` s so that the 31 Hz mode shows).
    """

    t = load_turbine(turbine)
    aero = t.aero()
    # the first reproduction's controller (Table I's rules of thumb, block-diagonal formulation)
    name = "mrc-block-diagonal"
    rotor, torque, combined = designs(name, turbine=t)
    mrc_gains = mrc(name, turbine=t, designs=lambda: (rotor, torque, combined))
    baseline = pi("pi", turbine=t)
    out = {"turbine": t, "wind_speed": float(wind_speed), "seed": int(seed), "frt_output_dt": float(frt_output_dt),
           "rotor": rotor, "torque": torque, "combined": combined, "gains": mrc_gains, "pi": baseline}
    ctrls = {"mrc": mrc_gains, "pi": baseline}
    out["turbulent"] = {k: scenarios.turbulent(wind_speed, seed=seed, turbine=t, controller=c) for k, c in ctrls.items()}
    out["gust"] = {k: scenarios.gust(wind_speed, turbine=t, controller=c) for k, c in ctrls.items()}
    out["frt"] = {k: scenarios.frt(wind_speed, turbine=t, controller=c, output_dt=frt_output_dt)
                  for k, c in ctrls.items()}
    return out


def iea15mw_controller_runs(data: dict, name: str = "mrc-2dof") -> dict:
    """The chapter's three scenarios under the MRC controller ``name`` of :data:`wtmrc.study.registry.CONTROLLERS`,
    on the same turbine, wind speed, seed and recording step as :func:`iea15mw_study`'s runs.

    Returns ``{"turbulent" | "gust" | "frt": SimulationResult}``.
    """

    t, v = data["turbine"], data["wind_speed"]
    mrc_gains = gains(name, t)
    return {
        "turbulent": scenarios.turbulent(v, seed=data["seed"], turbine=t, controller=mrc_gains),
        "gust": scenarios.gust(v, turbine=t, controller=mrc_gains),
        "frt": scenarios.frt(v, turbine=t, controller=mrc_gains, output_dt=data["frt_output_dt"]),
    }


def iea15mw_summaries(data: dict) -> dict:
    """``{"turbulent" | "gust" | "frt": {"mrc": row, "pi": row}}`` of :func:`iea15mw_study`'s runs
    (:func:`wtmrc.study.turbulent_summary`, ``gust_summary``, ``frt_summary``)."""

    p, v = data["turbine"].params, data["wind_speed"]
    return {
        "turbulent": {k: turbulent_summary({v: r}, p)[0] for k, r in data["turbulent"].items()},
        "gust": {k: gust_summary({v: r}, p)[0] for k, r in data["gust"].items()},
        "frt": {k: frt_summary(r, p) for k, r in data["frt"].items()},
    }


#: The rows of the chapter's scenario table: (label, scenario, key of the summary row).
_IEA15MW_ROWS = (
    ("turbulence: rotor-speed RMS error (p.u.)", "turbulent", "speed_rms_error"),
    ("turbulence: torque RMS error, settled (p.u.)", "turbulent", "torque_rms_error_settled"),
    ("gust: max rotor speed (p.u.)", "gust", "speed_max"),
    ("gust: min pitch (deg)", "gust", "pitch_min_deg"),
    ("FRT: lowest generator torque (p.u.)", "frt", "torque_min"),
    ("FRT: max rotor speed (p.u.)", "frt", "speed_max"),
)


def iea15mw_rows(summaries: dict) -> list[dict]:
    """Rows ``what``, ``mrc``, ``pi`` of the chapter's table from :func:`iea15mw_summaries`."""
    return [{"what": label, **{c: summaries[s][c][key] for c in ("mrc", "pi")}} for label, s, key in _IEA15MW_ROWS]


# --------------------------------------------------------------------------------------
# The chapter "On measured signals" (book/measured.md)
# --------------------------------------------------------------------------------------

#: The wind estimators compared (name of :data:`wtmrc.measure.WIND_ESTIMATORS` -> label); the first feeds the premise.
MEASURED_ESTIMATORS = {"observer": "drive-train Kalman filter (wind as a state)", "ekf": "ROSCO's EKF (ROSCO's R_m)",
              "ekf-sensors": "EKF, R_m from the sensors", "ts": "TS observer (LMI)"}
#: The PI baselines run on sensors: ROSCO's linear-fit schedule and the exact per-point one, both filtered.
MEASURED_PI_NAMES = ("pi-rosco", "pi-rosco-exact")
#: Factors on every sensor noise level in :func:`measured_noise_sweep`.
MEASURED_NOISE_FACTORS = (0.0, 1.0, 3.0, 10.0, 30.0, 60.0, 100.0)
_MONITORS = tuple(k for k in MEASURED_ESTIMATORS if k != "observer")



def _measured_errors(result, wrapper, after):

    e = wind_estimate_errors(result, wrapper, after=after)
    return {"observer": e["wind_speed"], **{k: e[f"wind_speed_{k}"] for k in _MONITORS}}


def measured_study(*, wind_speed: float = 16.0, seed: int = 1, duration: float = 40.0, after: float = 10.0) -> dict:
    """The chapter's runs (about 15 s here).

    Returns
    -------
    dict
        ``wind_speed``, ``seed``, ``after``; ``mrc``: ``{"turbulent" | "gust" | "frt": {"ideal": result,
        "estimated": result}}`` of the book's controller (turbulence ``duration`` s; the gust and FRT
        scenarios at their own lengths); ``wrapper``: the :class:`wtmrc.measure.EstimatedMeasurements`
        of the estimated turbulent run (with every estimator of :data:`MEASURED_ESTIMATORS` as a monitor);
        ``errors``: ``{"point" | "rotor-effective": {estimator: RMS error after ``after`` s, m/s}}``,
        the second from the same run with the rotor-effective wind as the plant's input; ``effective``:
        that run and its wrapper; ``pi``: ``{name: {"ideal": result, "estimated": result}}`` for
        :data:`MEASURED_PI_NAMES` in the same turbulence; ``told``: ``wind_noise`` ((m/s)^2/s) and ``wind_rms``
        (m/s) of the drive-train filter on the rotor-effective wind with its random walk from that wind's
        spectrum (:func:`wtmrc.measure.wind_noise_intensity` at 1 s); ``schedules``: the PI's pitch
        schedules, ``"exact"`` per point and ROSCO's ``"linear"`` fit (:func:`wtmrc.control.tune_pitch_pi`).
    """

    inner = build("mrc-2dof")
    out = {"wind_speed": float(wind_speed), "seed": int(seed), "after": float(after), "duration": float(duration)}
    w = EstimatedMeasurements(inner, seed=seed, monitors=_MONITORS)
    mrc = {"turbulent": {"ideal": scenarios.turbulent(wind_speed, seed=seed, duration=duration, controller=inner),
                         "estimated": scenarios.turbulent(wind_speed, seed=seed, duration=duration, controller=w)}}
    out["wrapper"] = w
    for name, func in (("gust", scenarios.gust), ("frt", scenarios.frt)):
        mrc[name] = {"ideal": func(wind_speed, controller=inner),
                     "estimated": func(wind_speed, controller=EstimatedMeasurements(inner, seed=seed))}
    out["mrc"] = mrc
    effective = {"seed": seed, "duration": duration, "wind_field": "rotor-effective"}
    w_eff = EstimatedMeasurements(inner, seed=seed, monitors=_MONITORS)
    r_eff = scenarios.turbulent(wind_speed, controller=w_eff, **effective)
    out["effective"] = {"result": r_eff, "wrapper": w_eff}
    out["errors"] = {"point": _measured_errors(mrc["turbulent"]["estimated"], w, after),
                     "rotor-effective": _measured_errors(r_eff, w_eff, after)}
    # the drive-train filter told the wind it faces: its random walk from the rotor-effective spectrum
    q = wind_noise_intensity(wind_speed, 1.0, rotor_effective=True)
    w_told = EstimatedMeasurements(inner, seed=seed, observer_options={"wind_noise": q})
    r_told = scenarios.turbulent(wind_speed, controller=w_told, **effective)
    out["told"] = {"wind_noise": q, "wind_rms": wind_estimate_errors(r_told, w_told, after=after)["wind_speed"]}
    out["pi"] = {name: {"ideal": scenarios.turbulent(wind_speed, seed=seed, duration=duration, controller=name),
                        "estimated": scenarios.turbulent(wind_speed, seed=seed, duration=duration,
                                                         controller=with_measurements(name, "estimated", seed=seed))}
                 for name in MEASURED_PI_NAMES}
    p = nrel5mw()
    out["schedules"] = {"exact": tune_pitch_pi(p), "linear": tune_pitch_pi(p, fit="linear")}
    return out


def measured_scenario_rows(data: dict) -> list[dict]:
    """Rows ``what``, ``ideal``, ``estimated`` comparing the book's controller on the two kinds of measurement."""
    from wtmrc.study.scenarios import frt_summary, gust_summary, turbulent_summary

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


def measured_estimator_rows(data: dict) -> list[dict]:
    """Rows ``estimator``, ``point``, ``rotor-effective``: RMS error of each wind estimate (m/s) after ``after`` s."""
    e = data["errors"]
    return [{"estimator": label, "point": e["point"][k], "rotor-effective": e["rotor-effective"][k]}
            for k, label in MEASURED_ESTIMATORS.items()]


def _speed_rms(result) -> float:

    return float(np.sqrt(np.mean((result.rotor_speed / nrel5mw().omega_r_rated - 1.0) ** 2)))


def _pitch_travel(result) -> float:
    return float(np.sum(np.abs(np.diff(result.pitch_deg))))


def measured_pi_rows(data: dict) -> list[dict]:
    """Rows ``controller``, ``measurements``, ``speed_rms`` (p.u.), ``speed_max`` (p.u.), ``pitch_travel`` (deg)."""

    rated = nrel5mw().omega_r_rated
    runs = {"mrc-2dof": data["mrc"]["turbulent"], **data["pi"]}
    return [{"controller": name, "measurements": kind, "speed_rms": _speed_rms(r),
             "speed_max": float(r.rotor_speed.max() / rated), "pitch_travel": _pitch_travel(r)}
            for name, pair in runs.items() for kind, r in pair.items()]


def measured_noise_sweep(factors=MEASURED_NOISE_FACTORS, *, wind_speed: float = 16.0, seed: int = 1,
                         duration: float = 20.0, after: float = 5.0,
                         wind_fields=("point", "rotor-effective")) -> list[dict]:
    """The book's controller on estimated measurements with every sensor noise level times each factor.

    One row per wind field (what the rotor sees, :func:`wtmrc.plant.plant_wind`) and factor, in that order.

    Returns
    -------
    list of dict
        ``wind_field``, ``factor``, ``diverged``, ``diverged_at`` (s or None), ``message`` (the loss of
        track or the divergence, with its time), ``wind_rms`` (m/s, after ``after`` s, against the wind
        the plant got), ``torque_rms_error_settled`` (p.u.), ``speed_rms`` (p.u.); NaN for the numbers
        of a run that ended early.
    """

    fields = [check_wind_field(f) for f in wind_fields]
    inner = build("mrc-2dof")
    rows = []
    for field, f in itertools.product(fields, factors):
        w = EstimatedMeasurements(inner, sensors_scaled(f), seed=seed)
        r = scenarios.turbulent(wind_speed, seed=seed, duration=duration, controller=w, wind_field=field)
        row = {"wind_field": field, "factor": float(f), "diverged": bool(r.diverged),
               "diverged_at": r.diverged_at if r.diverged else None,
               "message": divergence_message(r, w) if r.diverged else r.message,
               "wind_rms": math.nan, "torque_rms_error_settled": math.nan, "speed_rms": math.nan}
        if not r.diverged:
            row["wind_rms"] = wind_estimate_errors(r, w, after=after)["wind_speed"]
            row["torque_rms_error_settled"] = scenarios.turbulent_summary({wind_speed: r})[0]["torque_rms_error_settled"]
            row["speed_rms"] = _speed_rms(r)
        rows.append(row)
    return rows


def measured_noise_sources(*, wind_speed: float = 16.0, seed: int = 1, duration: float = 20.0,
                           after: float = 5.0) -> dict:
    """RMS error of the premise's wind estimate (m/s) with only the generator-speed noise, and with every noise but it.

    Quantisation and delays stay as in :data:`wtmrc.measure.NREL5MW_SENSORS`. Returns
    ``{"generator speed only": rms, "all but generator speed": rms}``.
    """
    from dataclasses import replace


    inner = build("mrc-2dof")
    cases = {"generator speed only": replace(S.scaled(0.0), generator_speed_noise=S.generator_speed_noise),
             "all but generator speed": replace(S, generator_speed_noise=0.0)}
    out = {}
    for name, sensors in cases.items():
        w = EstimatedMeasurements(inner, sensors, seed=seed)
        r = scenarios.turbulent(wind_speed, seed=seed, duration=duration, controller=w)
        out[name] = wind_estimate_errors(r, w, after=after)["wind_speed"]
    return out


def measured_estimate_lag(result, wrapper, *, after: float = 10.0, max_lag: float = 1.0) -> dict:
    """How far the premise's wind estimate lags the wind, and what that lag alone costs.

    Returns ``lag`` (s, the shift of the wind that brings it closest to the estimate, on the result's
    output grid), ``rms_shifted`` (m/s, the estimate's RMS error against the shifted wind) and
    ``rms_of_lag`` (m/s, the wind's RMS difference from itself shifted by ``lag``).
    """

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


def measured_monte_carlo(seeds=3, *, wind_speeds=(12.0, 18.0), controllers=("mrc-2dof", "pi-rosco"),
                         duration: float = 30.0):
    """:func:`wtmrc.study.monte_carlo` on estimated measurements, in this process (``workers=1``)."""

    return campaign(seeds, wind_speeds=wind_speeds, controllers=controllers, duration=duration, workers=1,
                    progress=False, measurements="estimated")
