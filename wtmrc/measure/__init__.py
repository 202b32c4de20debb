"""What a controller sees: sensors, estimators, and a controller on estimated measurements."""

from __future__ import annotations

from wtmrc._exports import public_face

#: Module -> the public names it gives this subpackage (and ``wtmrc``), in ``__all__``'s order.
_EXPORTS = {
    "discon_sensors": ("MeasuredDiscon",),
    "sensors": (
        "SENSOR_STREAM", "SIGNALS", "SensorSettings", "NREL5MW_SENSORS", "Measurement", "Sensors", "sample_due",
        "turbine_sensors",
    ),
    "wtmrc.exceptions": ("EstimatorLostTrack",),
    "estimation": (
        "TorqueCoefficient", "WindSpeedEKF", "DEFAULT_OBSERVER_RULES", "DEFAULT_OBSERVER_REGION",
        "DEFAULT_PITCH_OFFSETS", "WindObserverModel", "wind_observer_model", "TSWindObserverDesign",
        "ObserverVerification", "design_ts_wind_observer", "default_wind_observer_design",
        "verify_ts_wind_observer", "TSWindObserver", "DriveTrainObserver", "wind_noise_intensity",
    ),
    "measured": (
        "WIND_ESTIMATORS", "MEASUREMENTS", "ESTIMATE_COLUMNS", "WIND_ESTIMATE_TARGET", "TORQUE_TARGET",
        "LOST_TRACK_MODES", "EstimatedMeasurements", "wind_estimate_errors", "check_measurements",
        "sensors_scaled", "estimate_columns", "write_csv", "divergence_message",
    ),
}

__all__, __getattr__, __dir__ = public_face(__name__, _EXPORTS)
