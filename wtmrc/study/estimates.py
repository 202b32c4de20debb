"""The turbulent scenario on estimated measurements over wind speeds and seeds, against its targets.

:func:`turbulent_estimates` runs the book's controller (or another) on the
sensors and estimators of :mod:`wtmrc.measure` and scores the wind estimate and
the torque tracking per run (the measured chapter's table over seeds,
``benchmarks/bench_measured.py``).
"""

from __future__ import annotations

import numpy as np

from wtmrc.measure.measured import EstimatedMeasurements, divergence_message, wind_estimate_errors
from wtmrc.measure.sensors import NREL5MW_SENSORS, SensorSettings
from wtmrc.plant.wind import check_wind_field
from wtmrc.study.registry import resolve
from wtmrc.study.scenarios import turbulent, turbulent_summary

__all__ = ["turbulent_estimates"]


def turbulent_estimates(controller=None, *, speeds=(12.0, 14.0, 16.0, 18.0), seeds=(1, 2, 3, 4, 5),
                        duration: float = 100.0, sensors: SensorSettings = NREL5MW_SENSORS,
                        wind_estimator="observer", monitors=("ekf", "ts"), wind_field: str = "point",
                        after: float = 10.0, settle: float = 3.0, observer_options=None) -> list[dict]:
    """The turbulent scenario on estimated measurements, one row per wind speed and seed (against its targets).

    Parameters
    ----------
    controller
        Anything :func:`wtmrc.study.registry.resolve` accepts; default the book's.
    speeds, seeds
        Mean wind speeds (m/s) and seeds; the seed draws the turbulence and the sensor noise.
    duration : float
        Seconds per run.
    sensors, wind_estimator, monitors
        As :class:`EstimatedMeasurements`.
    wind_field : {"point", "rotor-effective"}
        What the plant's rotor sees (:func:`wtmrc.plant.plant_wind`): the
        hub-height point series (default) or its rotor-effective wind; the
        errors are against the wind the plant gets.
    after : float
        Start of the estimate-error window, s.
    settle : float
        Seconds left out after each torque-reference step.
    observer_options : dict or callable, optional
        :class:`EstimatedMeasurements`' ``observer_options``, or a function of the mean wind speed
        returning them (e.g. ``lambda v: {"wind_noise": wind_noise_intensity(v, 1.0, rotor_effective=True)}``).

    Returns
    -------
    list of dict
        ``wind_speed``, ``seed``, ``diverged``, ``message``,
        ``torque_rms_error_settled`` (p.u.), ``wind_rms`` (m/s, the premise's
        estimator against the wind the plant gets), ``premise_rms``,
        ``rotor_speed_rms``, ``torsion_angle_rms``, ``wind_rms_<monitor>``,
        ``wind_std`` (standard deviation of that wind after ``after``).
    """

    check_wind_field(wind_field)
    inner = resolve(controller)
    rows = []
    for v in speeds:
        for seed in seeds:
            opts = observer_options(v) if callable(observer_options) else observer_options
            w = EstimatedMeasurements(inner, sensors, seed=seed, wind_estimator=wind_estimator, monitors=monitors,
                                      observer_options=opts)
            r = turbulent(v, seed=seed, duration=duration, controller=w, wind_field=wind_field)
            row = {"wind_speed": float(v), "seed": int(seed), "diverged": bool(r.diverged),
                   "message": divergence_message(r, w) if r.diverged else r.message}
            if r.diverged:
                rows.append(row)
                continue
            row["torque_rms_error_settled"] = turbulent_summary({v: r}, settle=settle)[0]["torque_rms_error_settled"]
            e = wind_estimate_errors(r, w, after=after)
            row.update({"wind_rms": e["wind_speed"], "premise_rms": e["premise"], "rotor_speed_rms": e["rotor_speed"],
                        "torsion_angle_rms": e["torsion_angle"]})
            row.update({f"wind_rms_{name}": e[f"wind_speed_{name}"] for name in w.monitors})
            row["wind_std"] = float(np.std(r.wind_speed[r.time >= after]))
            rows.append(row)
    return rows
