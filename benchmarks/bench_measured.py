"""Issue 12 measurement: wind-estimate errors and cost of estimated against ideal measurements.

Turbulent 12/14/16/18 m/s, seeds 1-5, the default MRC controller
(``wtmrc.scenarios.default_controller()``). Run with
``.venv/bin/python benchmarks/bench_measured.py`` (about 2 minutes).
"""

import time

import numpy as np

from wtmrc import scenarios
from wtmrc.estimation import TSWindObserver
from wtmrc.measured import EstimatedMeasurements, wind_estimate_errors
from wtmrc.wind import rotor_effective_filter, turbulent_wind


def main():
    inner = scenarios.default_controller()
    scenarios.turbulent(16.0, seed=1, duration=1.0)  # warm-up (design cache)
    rows = []
    for V in (12.0, 14.0, 16.0, 18.0):
        for seed in range(1, 6):
            monitors = {"ekf": "ekf", "ts": "ts", "ts_nl": TSWindObserver(prediction="nonlinear")}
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
            # against a rotor-effective wind (first-order, gamma R / V) as well
            wind = turbulent_wind(V, 100.0, 0.05, seed=seed, category="B", hub_height=90.0)
            eff = rotor_effective_filter(wind, mean_speed=V).at(r.time)
            h = w.history()
            idx = np.clip(np.searchsorted(h["time"], r.time + 1e-9, side="right") - 1, 0, h["time"].size - 1)
            m = r.time >= 10.0
            rms_eff = float(np.sqrt(np.mean((h["wind_speed_estimate"][idx][m] - eff[m]) ** 2)))
            rows.append((V, seed, r.diverged, r1.diverged, e.get("wind_speed"), e.get("wind_speed_ekf"),
                         e.get("wind_speed_ts"), e.get("wind_speed_ts_nl"), e.get("premise"), rms_eff,
                         min(t_est) / min(t_ideal), str(list(w.monitor_lost))))
            print("V=%4.1f seed=%d div=%s/%s obs=%.3f ekf=%.3f ts=%.3f ts_nl=%.3f premise=%.3f obs_vs_eff=%.3f "
                  "cost=%.2fx lost=%s" % rows[-1], flush=True)
    a = np.array([r[4:11] for r in rows], dtype=float)
    print("max over runs: obs %.3f ekf %.3f ts %.3f ts_nl %.3f premise %.3f obs_vs_eff %.3f cost %.2fx"
          % tuple(np.nanmax(a, axis=0)))
    print("mean over runs: obs %.3f ekf %.3f ts %.3f ts_nl %.3f premise %.3f obs_vs_eff %.3f cost %.2fx"
          % tuple(np.nanmean(a, axis=0)))


if __name__ == "__main__":
    main()
