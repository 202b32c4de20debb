"""The computations behind the book's chapters that a cell would otherwise spell out.

The chapters call these functions, and the command ``wtmrc figures`` calls
the same ones to redraw their figures; the drawing is in
``wtmrc.report.plots``, which only takes what is computed here.

- Design (``book/design.md``): :func:`design_study` solves the two controllers'
  designs; :func:`design_summary_rows`, :func:`design_torque_rows`,
  :func:`design_certificate_rows` and :func:`design_tracking_spread` tabulate them.
- MRC (``book/mrc.md``): :func:`controllability_rows` checks augmented models.
- Results (``book/results.md``): :func:`steady_drift`, :func:`coordinates_rows`.
- Comparison (``book/comparison.md``): :func:`comparison_study` builds the PI
  baseline and the paper's controller and runs the paired scenarios of the
  chapter's figures; :func:`comparison_monte_carlo` is its campaign;
  :func:`comparison_elastic_poles` linearises both on the elastic model;
  :func:`comparison_pole_rows`, :func:`comparison_frt_rows` and :func:`comparison_verdicts` tabulate them.
- IEA 15 MW (``book/iea15mw.md``): :func:`iea15mw_study` designs the turbine's controller from its
  turbine file and runs the MRC and the ROSCO-tuned PI baseline on the three
  scenarios; :func:`iea15mw_controller_runs` runs another MRC controller on the
  same scenarios; :func:`iea15mw_summaries` and :func:`iea15mw_rows` score them,
  :func:`iea15mw_controller_rows` sets another controller's rows beside them;
  :func:`iea15mw_parameter_rows` and :func:`iea15mw_rule_inputs` compare the turbines.
- Measured signals (``book/measured.md``): :func:`measured_study` runs the book's controller and the
  ROSCO-tuned PI on ideal and on estimated measurements (:mod:`wtmrc.measure`)
  in the turbulent, gust and FRT scenarios, short runs so that the chapter
  executes in seconds; :func:`measured_noise_sweep` scales the sensor noise;
  :func:`measured_monte_carlo` is a small campaign over seeds on estimated
  measurements; :func:`measured_estimate_diagnostics` measures what limits the
  wind estimate; the ``measured_*_rows`` functions tabulate them.

Signals are in per unit of the rated values, pitch in degrees.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from wtmrc.control.pi import PIBaseline
from wtmrc.control.pi_tuning import tune_pitch_pi
from wtmrc.design.design_rules import rule_inputs
from wtmrc.design.designs import summary_rows, tracking_eigenvalue_spread
from wtmrc.design.verification import check_controllable
from wtmrc.measure.estimation import wind_noise_intensity
from wtmrc.measure.measured import (
    EstimatedMeasurements,
    divergence_message,
    estimate_columns,
    sensors_scaled,
    wind_estimate_errors,
)
from wtmrc.measure.sensors import NREL5MW_SENSORS as S
from wtmrc.plant.memberships import rule_index
from wtmrc.plant.turbine import nrel5mw
from wtmrc.plant.turbines import load_turbine
from wtmrc.plant.wind import check_wind_field
from wtmrc.sim.simulator import operating_point
from wtmrc.study import scenarios
from wtmrc.study.evaluation import (
    compare_runs,
    frt_summary,
    gust_summary,
    turbulent_summary,
)
from wtmrc.study.measured_runs import with_measurements
from wtmrc.study.metrics import compute_metrics
from wtmrc.study.montecarlo import monte_carlo as campaign
from wtmrc.study.pole_analysis import (
    drive_train_damping,
    elastic_closed_loop_poles,
    mrc_closed_loop_poles,
    open_loop_drive_train_mode,
)
from wtmrc.study.registry import build, designs, gains, mrc, pi

__all__ = [
    "DESIGN_CONTROLLERS",
    "design_study",
    "design_summary_rows",
    "torque_row_pu",
    "design_torque_rows",
    "regulator_input_map",
    "torsion_gain_range",
    "step_halving_difference",
    "design_certificate_rows",
    "drive_train_mode_rows",
    "frt_summary_rows",
    "design_tracking_spread",
    "controllability_rows",
    "coordinates_rows",
    "steady_drift",
    "COMPARISON_SEEDS",
    "COMPARISON_TURBULENT",
    "COMPARISON_FAULT_END",
    "COMPARISON_FRT_METRICS",
    "comparison_study",
    "comparison_monte_carlo",
    "comparison_frt_rows",
    "comparison_verdicts",
    "comparison_elastic_poles",
    "comparison_pole_rows",
    "IEA15MW_PARAMETERS",
    "iea15mw_parameter_rows",
    "iea15mw_rule_inputs",
    "iea15mw_controller_summaries",
    "iea15mw_controller_rows",
    "measured_estimate_diagnostics",
    "measured_diagnostic_rows",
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
    """The chapter's three scenarios under the MRC controller ``name`` of :data:`wtmrc.study.CONTROLLERS`,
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
        ``wind_speed``, ``seed``, ``after``; ``estimator_labels`` (:data:`MEASURED_ESTIMATORS`, for the
        plots' legends); ``mrc``: ``{"turbulent" | "gust" | "frt": {"ideal": result,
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
    out = {"wind_speed": float(wind_speed), "seed": int(seed), "after": float(after), "duration": float(duration),
           "estimator_labels": dict(MEASURED_ESTIMATORS)}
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


# --------------------------------------------------------------------------------------
# The design chapter (book/design.md)
# --------------------------------------------------------------------------------------

#: The controllers whose designs the design chapter compares: the first reproduction and the book's.
DESIGN_CONTROLLERS = ("mrc-block-diagonal", "mrc-2dof")


def design_study(names=DESIGN_CONTROLLERS) -> dict:
    """The designs of the controllers ``names``, each solved once.

    Parameters
    ----------
    names : sequence of str, optional
        Controller names of :data:`wtmrc.study.CONTROLLERS`.

    Returns
    -------
    dict
        ``{name: (rotor, torque, combined)}`` as :func:`wtmrc.design.controller_designs` returns them.
    """
    return {name: designs(name) for name in names}


def design_summary_rows(designs: dict) -> list[dict]:
    """:func:`wtmrc.design.summary_rows` of every design of :func:`design_study`, with a ``controller`` key.

    Parameters
    ----------
    designs : dict
        ``{name: (rotor, torque, combined)}``.

    Returns
    -------
    list of dict
        Three rows per controller (rotor-speed design, torque design, combined ``K_MT``), in order.
    """
    return [{"controller": name, **row} for name, ds in designs.items() for row in summary_rows(*ds)]


def torque_row_pu(combined, params=None, *, wind_speed: float = 16.0) -> dict:
    """The torque row of ``K_MT`` on the plant states at the rule ``wind_speed``, in per unit.

    Parameters
    ----------
    combined : wtmrc.design.CombinedDesign
    params : TurbineParams, optional
        For the rated torque; the NREL 5 MW by default.
    wind_speed : float, optional
        The rule (m/s).

    Returns
    -------
    dict
        ``omega_r``, ``omega_g``, ``delta_theta``, ``T_g`` (torque demand per unit of each scaled
        state) and ``rigid-body speed`` (the sum of the two speed gains: what the row does with a
        common change of both speeds).
    """
    p = nrel5mw() if params is None else params
    k = combined.K[rule_index(combined.rules, wind_speed), 1, :4] * combined.scaling.state[:4] / p.T_g_rated
    return {"omega_r": float(k[0]), "omega_g": float(k[1]), "delta_theta": float(k[2]), "T_g": float(k[3]),
            "rigid-body speed": float(k[0] + k[1])}


def design_torque_rows(designs: dict, params=None, *, wind_speed: float = 16.0) -> list[dict]:
    """One :func:`torque_row_pu` per controller of :func:`design_study`, with a ``controller`` key."""
    return [{"controller": name, **torque_row_pu(ds[2], params, wind_speed=wind_speed)}
            for name, ds in designs.items()]


def regulator_input_map(solution, rules, *, wind_speed: float = 16.0) -> np.ndarray:
    """``[Gamma_x, Gamma_w]`` of the regulator equations at the rule ``wind_speed``.

    Parameters
    ----------
    solution : wtmrc.design.RegulatorSolution
        What :func:`wtmrc.design.tracking_solution` returns.
    rules : array_like
        The rules the solution was computed on (m/s).
    wind_speed : float, optional
        The rule (m/s).

    Returns
    -------
    (m, l + p) ndarray
        Rows: the inputs; columns: the reference states, then the reference signals.
    """
    k = rule_index(rules, wind_speed)
    return np.hstack([solution.Gamma_x[k], solution.Gamma_w[k]])


def torsion_gain_range(combined, params) -> tuple[float, float]:
    """The torque demand per torsion angle of ``K_MT`` over the rules, in units of ``k_S n_G``.

    Parameters
    ----------
    combined : wtmrc.design.CombinedDesign
    params : TurbineParameters
        The turbine the design is for (its shaft stiffness ``k_S`` and gear ratio ``n_G``).

    Returns
    -------
    tuple of float
        The smallest and the largest over the rules of ``-K[:, T_g_d, delta_theta] / (k_S n_G)``
        (``u = -K x``: a positive value asks for more torque as the shaft twists).
    """
    column = combined.state_names.index("delta_theta")
    k = -combined.K[:, 1, column] / (params.k_S * params.n_G)
    return float(k.min()), float(k.max())


def step_halving_difference(turbine, controller, *, dt: float, wind_speed: float = 16.0, seed: int = 1,
                            duration: float = 30.0, output_dt: float = 0.01) -> float:
    """How much halving the simulation step changes a turbulent run's shaft torque.

    Runs :func:`wtmrc.study.turbulent` at ``dt`` and at ``dt / 2`` on the same wind, both
    recorded every ``output_dt``.

    Parameters
    ----------
    turbine : wtmrc.plant.Turbine
    controller : object
        A controller the scenario accepts (e.g. an :class:`wtmrc.design.MRCController`).
    dt : float
        The step to check, s.
    wind_speed, seed, duration, output_dt : optional
        The turbulent run (m/s, seed, s, s).

    Returns
    -------
    float
        The largest ``|shaft torque(dt) - shaft torque(dt / 2)|`` over the run, per unit of the
        rated generator torque.
    """
    runs = [scenarios.turbulent(wind_speed, seed=seed, duration=duration, turbine=turbine, controller=controller,
                                dt=step, output_dt=output_dt) for step in (dt, dt / 2)]
    return float(np.abs(runs[0].shaft_torque - runs[1].shaft_torque).max() / turbine.params.T_g_rated)


def frt_summary_rows(runs_by_controller: dict) -> list[dict]:
    """:func:`wtmrc.study.frt_summary` of every run, with its ``controller``.

    ``runs_by_controller``: ``{controller name: {fault treatment: SimulationResult}}``.
    """
    return [{"controller": name, **frt_summary(r)} for name, runs in runs_by_controller.items() for r in runs.values()]


def drive_train_mode_rows(torque_design) -> list[dict]:
    """The drive-train mode of the torque design, open and closed loop, over its rules.

    Parameters
    ----------
    torque_design : wtmrc.design.Design
        A torque design (3-DOF drive train with the actuator).

    Returns
    -------
    list of dict
        ``loop`` (``"open"``, ``"closed"``), the drive-train mode's real parts ``re_min``,
        ``re_max`` and frequencies ``im_min``, ``im_max`` (rad/s) over the rules (the upper pole of
        each), its damping ratios ``zeta_min``, ``zeta_max``, and ``fastest`` (the most negative real
        part of all poles: the actuator pole open loop, every closed-loop eigenvalue of the active pairs).
    """
    ol = torque_design.ts.open_loop_poles()
    cl = np.concatenate([ev for (_, _, ev) in torque_design.eigenvalues()])
    rows = []
    for loop, poles, everything in (("open", ol[ol.imag > 5], ol[:, 0]), ("closed", cl[cl.imag > 5], cl)):
        zeta = -poles.real / np.abs(poles)
        rows.append({"loop": loop, "re_min": float(poles.real.min()), "re_max": float(poles.real.max()),
                     "im_min": float(poles.imag.min()), "im_max": float(poles.imag.max()),
                     "zeta_min": float(zeta.min()), "zeta_max": float(zeta.max()),
                     "fastest": float(everything.real.min())})
    return rows


def design_certificate_rows(designs: dict) -> list[dict]:
    """What certifies each controller's ``K_MT``: one row per controller of :func:`design_study`.

    Returns
    -------
    list of dict
        ``controller``; ``eigenvalues`` (every active pair's eigenvalues in the D-region),
        ``tanaka_wang`` and ``per_pair`` (the analysis LMIs, decay 0.1 with the cone, feasible),
        ``decay_pairs`` and ``decay_sym`` (the largest certified decay rates, 1/s, per pair and
        Tanaka-Wang with the cone).
    """
    rows = []
    for name, (_, _, comb) in designs.items():
        rows.append({"controller": name, "eigenvalues": comb.eigen_check.passed,
                     "tanaka_wang": comb.analysis.feasible, "per_pair": comb.analysis_per_pair().feasible,
                     "decay_pairs": comb.largest_certified_decay("pairs"),
                     "decay_sym": comb.largest_certified_decay("symmetric", with_cone=True)})
    return rows


def design_tracking_spread(designs: dict) -> dict:
    """``{name: wtmrc.design.tracking_eigenvalue_spread(K_MT)}`` for every controller of :func:`design_study`."""
    return {name: tracking_eigenvalue_spread(ds[2]) for name, ds in designs.items()}


# --------------------------------------------------------------------------------------
# The MRC chapter (book/mrc.md) and the results chapter (book/results.md)
# --------------------------------------------------------------------------------------


def controllability_rows(*augmented) -> list[dict]:
    """Check that the controllable part of each augmented model is controllable at every rule.

    Parameters
    ----------
    *augmented : wtmrc.design.AugmentedTS
        The models (from :func:`wtmrc.design.augment`).

    Returns
    -------
    list of dict
        One row per model: ``rules``, ``states`` (of the controllable part), ``inputs`` and
        ``controllable`` (always True: :func:`wtmrc.design.check_controllable` raises
        ``ValueError``, naming the rule, otherwise).
    """
    rows = []
    for a in augmented:
        A_c, B_c = a.controllable_part()
        check_controllable(A_c, B_c, names=[f"{r:g} m/s" for r in a.rules])
        rows.append({"rules": a.n_rules, "states": A_c.shape[1], "inputs": B_c.shape[2], "controllable": True})
    return rows


def coordinates_rows(families: dict) -> list[dict]:
    """:func:`wtmrc.study.turbulent_summary` of each family of turbulent runs, with a ``coordinates`` key.

    Parameters
    ----------
    families : dict
        ``{coordinates: {wind speed: SimulationResult}}`` (``"deviation"``, ``"absolute"``).

    Returns
    -------
    list of dict
        The summary rows of every family, in order.
    """
    return [{"coordinates": c, **row} for c, runs in families.items() for row in turbulent_summary(runs)]


# --------------------------------------------------------------------------------------
# The comparison chapter (book/comparison.md)
# --------------------------------------------------------------------------------------

#: Turbulence seeds per mean wind speed of the comparison chapter's Monte Carlo (and of its figure).
COMPARISON_SEEDS = 50
#: The comparison chapter's paired turbulent runs: key of :func:`comparison_study` -> (mean wind speed m/s, seed).
COMPARISON_TURBULENT = {"turbulent_16": (16.0, 1), "turbulent_12": (12.0, 6)}
#: End of the paper's grid fault (s): the event after which the comparison measures the torsion decay.
COMPARISON_FAULT_END = 2.15
#: The metrics of the comparison chapter's FRT table.
COMPARISON_FRT_METRICS = ("max_overspeed_relative", "shaft_torque_std", "shaft_torque_del", "pitch_travel_deg",
                          "torsion_decay_ratio", "torsion_damping_ratio")


def comparison_study(*, duration: float = 100.0) -> dict:
    """The PI baseline, the paper's controller as printed, and their paired runs of the comparison chapter.

    ``book/comparison.md`` and ``wtmrc figures --only comparison`` both build on this.

    Parameters
    ----------
    duration : float, optional
        Length of the turbulent runs (s); the chapter's are the paper's 100 s.

    Returns
    -------
    dict
        ``turbine`` (NREL 5 MW parameters); ``schedule`` (the PI's exact per-point gain schedule,
        :func:`wtmrc.control.tune_pitch_pi`) and ``linear`` (ROSCO's straight-line fit); ``pi``
        (:class:`wtmrc.control.PIBaseline` on ``schedule``); ``mrc`` (``"mrc-block-diagonal"``);
        ``turbulent_cases`` (:data:`COMPARISON_TURBULENT`, for the plots' titles);
        for each key of :data:`COMPARISON_TURBULENT` ``{"mrc": result, "pi": result}`` of the
        turbulent scenario at that wind speed and seed; ``settling_16``: ``{"mrc" | "pi": [torque
        settling time after each reference step, s (NaN: never within 2 %)]}`` of the 16 m/s runs;
        ``frt_removed`` and ``frt_emulated``: the FRT at 16 m/s with the torque removed by the grid
        and in the paper's emulation (limits lifted); ``frt_emulated_torque_min``: ``{"mrc" | "pi":
        lowest generator torque of the emulated FRT, p.u.}``.
    """
    turbine = nrel5mw()
    schedule = tune_pitch_pi(turbine)
    pi = PIBaseline(schedule, turbine)
    mrc = gains("mrc-block-diagonal")
    ctrls = {"mrc": mrc, "pi": pi}
    out = {"turbine": turbine, "schedule": schedule, "linear": tune_pitch_pi(turbine, fit="linear"), "pi": pi,
           "mrc": mrc, "duration": float(duration), "turbulent_cases": dict(COMPARISON_TURBULENT)}
    for key, (v, seed) in COMPARISON_TURBULENT.items():
        out[key] = {k: scenarios.turbulent(v, seed=seed, duration=duration, controller=c) for k, c in ctrls.items()}
    out["settling_16"] = {k: [s for _, s in compute_metrics(r, turbine.omega_r_rated).torque_settling_times]
                          for k, r in out["turbulent_16"].items()}
    for key, mode in (("frt_removed", "remove-torque"), ("frt_emulated", "lift-limits")):
        out[key] = {k: scenarios.frt(controller=c, fault_mode=mode) for k, c in ctrls.items()}
    out["frt_emulated_torque_min"] = {k: float(r.per_unit(turbine)["generator_torque"].min())
                                      for k, r in out["frt_emulated"].items()}
    return out


def comparison_monte_carlo(seeds=COMPARISON_SEEDS, controllers=("mrc-block-diagonal", "pi"), **options):
    """The comparison chapter's paired campaign: :func:`wtmrc.study.monte_carlo` without a progress bar.

    Parameters
    ----------
    seeds : int or sequence of int, optional
        :data:`COMPARISON_SEEDS` turbulence seeds per mean wind speed by default.
    controllers : sequence of str, optional
        The two controllers compared.
    **options
        Passed on (``wind_speeds``, ``duration``, ``workers``, ...).

    Returns
    -------
    wtmrc.study.MonteCarloResult
    """
    return campaign(seeds, controllers=controllers, progress=False, **options)


def comparison_frt_rows(data: dict, metrics=COMPARISON_FRT_METRICS) -> list[dict]:
    """The FRT metrics of both treatments side by side, one row per metric of ``metrics``.

    Parameters
    ----------
    data : dict
        The result of :func:`comparison_study`.
    metrics : sequence of str, optional
        Keys of ``wtmrc.study.evaluation.compare_runs`` rows to keep, in its order.

    Returns
    -------
    list of dict
        ``key``, ``metric``, ``unit``, ``mrc``, ``pi`` (torque removed by the grid) and
        ``mrc_emulated``, ``pi_emulated`` (the paper's emulation), in display units; the torsion
        decay is measured after :data:`COMPARISON_FAULT_END`.
    """
    p = data["turbine"]
    removed = compare_runs(data["frt_removed"], p, t_event=COMPARISON_FAULT_END)
    emulated = {r["key"]: r for r in compare_runs(data["frt_emulated"], p, t_event=COMPARISON_FAULT_END)}
    return [{**{k: r[k] for k in ("key", "metric", "unit", "mrc", "pi")},
             "mrc_emulated": emulated[r["key"]]["mrc"], "pi_emulated": emulated[r["key"]]["pi"]}
            for r in removed if r["key"] in metrics]


def comparison_verdicts(rows) -> dict:
    """``{metric key: [the "better" column per wind speed, in the rows' order]}`` of a campaign's comparison rows.

    Parameters
    ----------
    rows : sequence of dict
        :meth:`wtmrc.study.MonteCarloResult.comparison` rows (keys ``key``, ``wind_speed``, ``better``).

    Returns
    -------
    dict
    """
    out: dict = {}
    for r in rows:
        out.setdefault(r["key"], []).append(r["better"])
    return out


# --------------------------------------------------------------------------------------
# More of the IEA 15 MW chapter
# --------------------------------------------------------------------------------------

#: The turbine parameters the IEA 15 MW chapter compares (attributes of TurbineParams, SI).
IEA15MW_PARAMETERS = ("P_el_rated", "omega_r_rated", "T_g_rated", "n_G", "R", "J_r", "J_g", "k_S", "d_S",
                      "T_g_rate_max", "beta_rate_max")


def iea15mw_parameter_rows(reference, turbine, keys=IEA15MW_PARAMETERS) -> list[dict]:
    """The two turbines' parameters side by side, with the source of the second's.

    Parameters
    ----------
    reference, turbine : wtmrc.plant.Turbine
        Loaded turbine files (:func:`wtmrc.plant.load_turbine`), e.g. the NREL 5 MW and the IEA 15 MW.
    keys : sequence of str, optional
        Parameter names.

    Returns
    -------
    list of dict
        ``parameter``, ``reference``, ``turbine`` (SI) and ``source`` (where ``turbine``'s file has it from).
    """
    return [{"parameter": k, "reference": getattr(reference.params, k), "turbine": getattr(turbine.params, k),
             "source": turbine.sources[f"parameters.{k}"]} for k in keys]


def iea15mw_rule_inputs(*turbines) -> list[dict]:
    """:func:`wtmrc.design.rule_inputs` of each loaded turbine, with its name as ``turbine``."""
    return [{"turbine": t.name, **rule_inputs(t)} for t in turbines]


def iea15mw_controller_summaries(data: dict, runs: dict) -> dict:
    """:func:`iea15mw_summaries` with ``runs`` (from :func:`iea15mw_controller_runs`) as the MRC's runs,
    the PI's from ``data`` (:func:`iea15mw_study`)."""
    return iea15mw_summaries({**data, **{s: {"mrc": r, "pi": data[s]["pi"]} for s, r in runs.items()}})


def iea15mw_controller_rows(summaries: dict, other: dict, name: str = "mrc-2dof") -> list[dict]:
    """The chapter's scenario rows with another MRC controller beside the first.

    Parameters
    ----------
    summaries : dict
        :func:`iea15mw_summaries` of the study (its ``mrc`` is the first reproduction's controller).
    other : dict
        :func:`iea15mw_controller_summaries` of the controller ``name``.
    name : str, optional

    Returns
    -------
    list of dict
        ``what``, ``name`` (the other controller), ``mrc-block-diagonal`` and ``pi``.
    """
    return [{"what": a["what"], name: b["mrc"], "mrc-block-diagonal": a["mrc"], "pi": a["pi"]}
            for a, b in zip(iea15mw_rows(summaries), iea15mw_rows(other))]


# --------------------------------------------------------------------------------------
# More of the chapter "On measured signals"
# --------------------------------------------------------------------------------------


def measured_estimate_diagnostics(data: dict, *, duration: float = 20.0) -> dict:
    """What limits the premise's wind estimate in :func:`measured_study`'s turbulent run (about 5 s).

    Parameters
    ----------
    data : dict
        The result of :func:`measured_study`.
    duration : float, optional
        Length (s) of the runs of :func:`measured_noise_sources` and of the one-factor
        :func:`measured_noise_sweep` they are held against.

    Returns
    -------
    dict
        ``point_wind_noise`` ((m/s)^2/s, :func:`wtmrc.measure.wind_noise_intensity` of the point
        series over 0.15 s); ``effective_torque_rms`` (p.u., the settled torque RMS error of the
        run on the rotor-effective wind); ``premise_rms`` (m/s, the premise the controller gets
        against the true premise); ``lag`` (:func:`measured_estimate_lag`); ``sources``
        (:func:`measured_noise_sources`) and ``all_noise_rms`` (m/s, the wind estimate's RMS error with
        every noise, same runs' length).
    """
    v, seed, after = data["wind_speed"], data["seed"], data["after"]
    estimated, wrapper = data["mrc"]["turbulent"]["estimated"], data["wrapper"]
    return {
        "point_wind_noise": wind_noise_intensity(v, 0.15),
        "effective_torque_rms": turbulent_summary({v: data["effective"]["result"]})[0]["torque_rms_error_settled"],
        "premise_rms": wind_estimate_errors(estimated, wrapper, after=after)["premise"],
        "lag": measured_estimate_lag(estimated, wrapper, after=after),
        "sources": measured_noise_sources(wind_speed=v, seed=seed, duration=duration),
        "all_noise_rms": measured_noise_sweep((1.0,), wind_speed=v, seed=seed, duration=duration,
                                              wind_fields=("point",))[0]["wind_rms"],
    }


def measured_diagnostic_rows(diagnostics: dict) -> list[dict]:
    """Rows ``quantity``, ``value``, ``unit`` of :func:`measured_estimate_diagnostics`, for a table."""
    d = diagnostics
    return [
        {"quantity": "lag of the wind estimate behind the wind", "value": d["lag"]["lag"], "unit": "s"},
        {"quantity": "wind estimate against the wind delayed by that lag, RMS", "value": d["lag"]["rms_shifted"],
         "unit": "m/s"},
        {"quantity": "the wind against itself delayed by that lag, RMS", "value": d["lag"]["rms_of_lag"],
         "unit": "m/s"},
        {"quantity": "wind estimate with every sensor noise, RMS (20 s)", "value": d["all_noise_rms"], "unit": "m/s"},
        {"quantity": "wind estimate with the generator-speed noise only, RMS (20 s)",
         "value": d["sources"]["generator speed only"], "unit": "m/s"},
        {"quantity": "wind estimate with every noise but the generator speed's, RMS (20 s)",
         "value": d["sources"]["all but generator speed"], "unit": "m/s"},
        {"quantity": "premise the controller gets against the true premise, RMS", "value": d["premise_rms"],
         "unit": "m/s"},
    ]


def steady_drift(result, aero, wind_speed: float) -> dict:
    """How far a run at constant wind leaves the steady state it started in (the bumpless start).

    Parameters
    ----------
    result : wtmrc.sim.SimulationResult
        A run at the constant wind ``wind_speed``.
    aero : wtmrc.plant.Aerodynamics
        For the steady state (``wtmrc.sim.simulator.operating_point``).
    wind_speed : float
        m/s.

    Returns
    -------
    dict
        ``"rotor speed (rad/s)"``, ``"pitch (deg)"``, ``"generator torque (N m)"``: the largest
        absolute difference from the steady state over the run.
    """
    op = operating_point(aero, wind_speed)
    return {"rotor speed (rad/s)": float(abs(result.rotor_speed - op.rotor_speed).max()),
            "pitch (deg)": float(abs(result.pitch_deg - op.pitch_deg).max()),
            "generator torque (N m)": float(abs(result.generator_torque - op.generator_torque).max())}


def comparison_elastic_poles(data: dict, *, wind_speed: float = 16.0) -> dict:
    """Both controllers' frozen closed loops on the elastic model (``wtmrc.study.pole_analysis``).

    Parameters
    ----------
    data : dict
        The result of :func:`comparison_study` (its ``schedule``, ``mrc`` and ``turbine``).
    wind_speed : float, optional
        Where the open-loop drive-train mode is shown (m/s).

    Returns
    -------
    dict
        ``pi`` and ``mrc``: the closed-loop poles, one row per schedule point or rule (slowest pair
        first); ``open_loop``: the open-loop drive-train eigenvalue at ``wind_speed`` and
        ``open_loop_damping`` its damping ratio; ``pi_damping``, ``mrc_damping``: the drive-train
        damping ratio per row; ``pi_pitch_speed``, ``pi_pitch_damping``: ``abs(s)`` (rad/s) and damping ratio
        of the PI's pitch-loop pair; ``mrc_slow_speed``, ``mrc_slow_damping``: the same of the MRC's
        slowest pair; ``wind_speed``.
    """
    p = data["turbine"]
    pi, mrc = elastic_closed_loop_poles(data["schedule"], p), mrc_closed_loop_poles(data["mrc"], p)
    ol = open_loop_drive_train_mode(p, wind_speed)

    def speed_and_damping(poles):
        w = np.abs(poles[:, 0])
        return w, -poles[:, 0].real / w

    (pi_w, pi_z), (mrc_w, mrc_z) = speed_and_damping(pi), speed_and_damping(mrc)
    return {"pi": pi, "mrc": mrc, "open_loop": ol, "open_loop_damping": float(-ol.real / abs(ol)),
            "pi_damping": drive_train_damping(pi), "mrc_damping": drive_train_damping(mrc),
            "pi_pitch_speed": pi_w, "pi_pitch_damping": pi_z, "mrc_slow_speed": mrc_w, "mrc_slow_damping": mrc_z,
            "wind_speed": float(wind_speed)}


def comparison_pole_rows(poles: dict) -> list[dict]:
    """Rows ``quantity``, ``low``, ``high``, ``unit`` (ranges over the rules) of :func:`comparison_elastic_poles`."""
    def rng(x):
        return float(np.min(x)), float(np.max(x))

    ol = poles["open_loop_damping"]
    rows = [("drive-train damping, open loop (fixed pitch and torque demand), "
             f"{poles['wind_speed']:g} m/s", (ol, ol), "%"),
            ("drive-train damping, PI on the elastic model", rng(poles["pi_damping"]), "%"),
            ("drive-train damping, MRC on the elastic model", rng(poles["mrc_damping"]), "%"),
            ("PI pitch-loop pair, pole modulus", rng(poles["pi_pitch_speed"]), "rad/s"),
            ("MRC slowest pair, pole modulus", rng(poles["mrc_slow_speed"]), "rad/s"),
            ("MRC slowest pair, damping ratio", rng(poles["mrc_slow_damping"]), "-")]
    return [{"quantity": q, "low": lo, "high": hi, "unit": u} for q, (lo, hi), u in rows]
