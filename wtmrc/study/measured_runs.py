"""A controller on ideal or on estimated measurements, by name: :func:`with_measurements`."""

from __future__ import annotations


from wtmrc.control.discon import DisconController
from wtmrc.control.speed_filter import LowPassFilter
from wtmrc.measure.discon_sensors import MeasuredDiscon
from wtmrc.measure.measured import (
    EstimatedMeasurements,
    check_measurements,
)
from wtmrc.measure.sensors import NREL5MW_SENSORS, SensorSettings, turbine_sensors
from wtmrc.plant.turbine import nrel5mw
from wtmrc.study.registry import resolve

__all__ = ["with_measurements", "campaign_measurements"]


def with_measurements(controller, measurements: str = "ideal", *, seed: int = 1, sensors: SensorSettings | None = None,
                      params=None, aero=None, **options):
    """``controller`` as it is (``"ideal"``) or wrapped in :class:`EstimatedMeasurements` (``"estimated"``).

    ``controller`` is anything :func:`wtmrc.study.registry.resolve`
    accepts (a name, gains, a simulation controller; resolved only for
    ``"estimated"``); ``seed`` the run's seed (the sensors' noise stream);
    ``options`` go to :class:`EstimatedMeasurements`. The estimators and the
    default sensor levels are the NREL 5 MW's (``params`` and ``aero`` change
    the estimators' model, not the sensors). A PI baseline with its own
    (continuous) speed filter, e.g. ``"pi-rosco"``, gets ROSCO's discrete
    filter on the measured generator speed instead (:class:`LowPassFilter`
    at the same corner, ``speed_filter``), so the speed is filtered once. A
    DISCON library (:class:`wtmrc.control.discon.DisconController`, e.g.
    ``"rosco"``) runs its own estimators: it gets the sensor readings,
    :class:`wtmrc.measure.discon_sensors.MeasuredDiscon` (same sensors, same
    seed, same noise stream; ``options`` do not apply).

    Raises
    ------
    ValueError
        For an unknown ``measurements``, before anything is built.
    """

    check_measurements(measurements)
    if measurements == "ideal":
        return controller
    inner = resolve(controller, params=params)
    if isinstance(inner, DisconController):  # the sensors only: on another turbine, scaled to its ratings
        sensors = turbine_sensors(params or nrel5mw()) if sensors is None else sensors
        return MeasuredDiscon(inner, sensors, seed=seed, params=params)
    sensors = NREL5MW_SENSORS if sensors is None else sensors
    tau = getattr(inner, "speed_filter_tau", None)
    if tau is not None and options.get("speed_filter") is None and hasattr(inner, "with_speed_filter_tau"):
        # a PI with ROSCO's filter: on sampled sensors the filter is ROSCO's discrete one, on the measured speed
        inner = inner.with_speed_filter_tau(None)
        options["speed_filter"] = LowPassFilter(1.0 / tau, sensors.sample_period)
    return EstimatedMeasurements(inner, sensors, seed=seed, params=params, aero=aero, **options)


def campaign_measurements(controller, options: dict, measurements: str, *, seed: int, params=None, turbine=None):
    """A campaign's controller spec ``(controller, options)`` (:func:`wtmrc.study.registry.campaign_controller`)
    on ``measurements`` for the run of ``seed``: unchanged for ``"ideal"``, else resolved (with ``options``) and
    wrapped by :func:`with_measurements`, the estimators on ``turbine``'s table (:class:`wtmrc.plant.Turbine`;
    default the shipped NREL 5 MW's), and no options left."""
    check_measurements(measurements)
    if measurements == "ideal":
        return controller, options
    inner = resolve(controller, params=params, turbine=turbine, **options)
    aero = None if turbine is None else turbine.aero()
    return with_measurements(inner, measurements, seed=seed, params=params, aero=aero), {}
