"""Issue 12 measurement: wind-estimate errors and cost of estimated against ideal measurements.

Turbulent 12/14/16/18 m/s, seeds 1-5, the default MRC controller
(``wtmrc.study.default_controller()``). Run with
``.venv/bin/python benchmarks/bench_measured.py [--wind-field point|rotor-effective]`` (about a minute per
wind field; both by default); monitors (EKF, TS) run on the same measurements as the default observer.
The errors are against the wind the plant gets: the hub-height point series, or its rotor-effective
wind (``wtmrc.plant.plant_wind``).
"""

import argparse
import time

import numpy as np

from wtmrc.study import registry, scenarios
from wtmrc.measure.measured import EstimatedMeasurements, wind_estimate_errors


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--wind-field", choices=("point", "rotor-effective"), action="append",
                        help="what the rotor sees (repeatable; default both)")
    fields = parser.parse_args().wind_field or ["point", "rotor-effective"]
    inner = registry.build()
    scenarios.turbulent(16.0, seed=1, duration=1.0)  # warm-up (design cache)
    for field in fields:
        print(f"--- wind field: {field}", flush=True)
        measure(inner, field)


def measure(inner, field):
    rows = []
    for V in (12.0, 14.0, 16.0, 18.0):
        for seed in range(1, 6):
            monitors = ("ekf", "ts")
            w = EstimatedMeasurements(inner, seed=seed, monitors=monitors)
            r = scenarios.turbulent(V, seed=seed, controller=w, wind_field=field)
            t_ideal, t_est = [], []
            for _ in range(2):  # interleaved, best of two (shared machine)
                t0 = time.perf_counter()
                scenarios.turbulent(V, seed=seed, wind_field=field)
                t_ideal.append(time.perf_counter() - t0)
                w1 = EstimatedMeasurements(inner, seed=seed)
                t0 = time.perf_counter()
                r1 = scenarios.turbulent(V, seed=seed, controller=w1, wind_field=field)
                t_est.append(time.perf_counter() - t0)
            e = wind_estimate_errors(r, w) if not r.diverged or (r.diverged_at or 0) > 10 else {}
            nan = float("nan")
            torque = nan if r1.diverged else scenarios.turbulent_summary({V: r1})[0]["torque_rms_error_settled"]
            rows.append((V, seed, r.diverged, r1.diverged, e.get("wind_speed", nan), e.get("wind_speed_ekf", nan),
                         e.get("wind_speed_ts", nan), e.get("premise", nan), torque, min(t_est) / min(t_ideal),
                         str(list(w.monitor_lost))))
            print("V=%4.1f seed=%d diverged(with monitors/default)=%s/%s observer=%.3f ekf=%.3f ts=%.3f "
                  "premise=%.3f torque=%.4f p.u. cost=%.2fx monitors_lost=%s" % rows[-1], flush=True)
    a = np.array([r[4:10] for r in rows], dtype=float)
    print("max over runs:  observer %.3f ekf %.3f ts %.3f premise %.3f torque %.4f cost %.2fx"
          % tuple(np.nanmax(a, axis=0)))
    print("mean over runs: observer %.3f ekf %.3f ts %.3f premise %.3f torque %.4f cost %.2fx"
          % tuple(np.nanmean(a, axis=0)))
    print("diverged runs:", [(r[0], r[1]) for r in rows if r[2] or r[3]])


if __name__ == "__main__":
    main()
