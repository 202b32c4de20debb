"""Issue 12 measurement: wind-estimate errors and cost of estimated against ideal measurements.

Turbulent 12/14/16/18 m/s, seeds 1-5, the default MRC controller
(``wtmrc.scenarios.default_controller()``). Run with
``.venv/bin/python benchmarks/bench_measured.py`` (about 3 minutes); monitors (EKF, TS) run on the same measurements as the default observer.
"""

import time

import numpy as np

from wtmrc import scenarios
from wtmrc.measured import EstimatedMeasurements, wind_estimate_errors


def main():
    inner = scenarios.default_controller()
    scenarios.turbulent(16.0, seed=1, duration=1.0)  # warm-up (design cache)
    rows = []
    for V in (12.0, 14.0, 16.0, 18.0):
        for seed in range(1, 6):
            monitors = ("ekf", "ts")
            w = EstimatedMeasurements(inner, seed=seed, monitors=monitors)
            r = scenarios.turbulent(V, seed=seed, controller=w)
            t_ideal, t_est = [], []
            for _ in range(2):  # interleaved, best of two (shared machine)
                t0 = time.perf_counter()
                scenarios.turbulent(V, seed=seed)
                t_ideal.append(time.perf_counter() - t0)
                w1 = EstimatedMeasurements(inner, seed=seed)
                t0 = time.perf_counter()
                r1 = scenarios.turbulent(V, seed=seed, controller=w1)
                t_est.append(time.perf_counter() - t0)
            e = wind_estimate_errors(r, w) if not r.diverged or (r.diverged_at or 0) > 10 else {}
            nan = float("nan")
            rows.append((V, seed, r.diverged, r1.diverged, e.get("wind_speed", nan), e.get("wind_speed_ekf", nan),
                         e.get("wind_speed_ts", nan), e.get("premise", nan), min(t_est) / min(t_ideal),
                         str(list(w.monitor_lost))))
            print("V=%4.1f seed=%d diverged(with monitors/default)=%s/%s observer=%.3f ekf=%.3f ts=%.3f "
                  "premise=%.3f cost=%.2fx monitors_lost=%s" % rows[-1], flush=True)
    a = np.array([r[4:9] for r in rows], dtype=float)
    print("max over runs:  observer %.3f ekf %.3f ts %.3f premise %.3f cost %.2fx" % tuple(np.nanmax(a, axis=0)))
    print("mean over runs: observer %.3f ekf %.3f ts %.3f premise %.3f cost %.2fx" % tuple(np.nanmean(a, axis=0)))
    print("diverged runs:", [(r[0], r[1]) for r in rows if r[2] or r[3]])


if __name__ == "__main__":
    main()
