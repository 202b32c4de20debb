"""Monte Carlo comparison: seeds x mean wind speeds x controllers on the turbulent scenario (or ``production``).

Every run is the paper's turbulent scenario (:func:`wtmrc.study.turbulent`:
IEC class I B Kaimal turbulence, torque-reference steps 1.0 -> 0.5 -> 0.6 -> 0.5
-> 0.4 -> 0.5 -> 1.0 p.u.) for one turbulence seed, one mean wind speed and
one controller; both controllers see the **same** wind series for a given
seed and wind speed (a paired comparison). The metrics of each run are those of
:func:`wtmrc.study.compute_metrics` over the whole record (or the window
``[t_start, duration]``).

``scenario="production"`` runs :func:`wtmrc.study.production_run` instead: the same wind at rated
references, the plant starting in the operating strategy's steady state, any mean wind speed a
controller runs (:func:`wtmrc.study.production_range`: cut-in to cut-out for the PI baselines with a
partial-load law and ``rosco``). The metrics are the same; below rated the rotor-speed "error" is the
distance from rated speed, not a tracking error, and there is no torque step to settle.

Statistics
----------
For every controller, mean wind speed and metric, over the seeds:

* ``mean``: the sample mean;
* ``ci_low``, ``ci_high``: the **95 % confidence interval of the mean**,
  t-based, ``mean +/- t_{0.975, n-1} s / sqrt(n)`` with ``s`` the sample
  standard deviation (``ddof=1``); NaN for ``n < 2``;
* ``p2_5``, ``p97_5``: the 2.5 and 97.5 percentiles of the runs (linear
  interpolation, ``numpy.percentile``): the spread of single runs, not an
  uncertainty of the mean;
* ``n``: the number of finite values (a settling time is NaN when a torque
  step did not settle before the next one; such runs drop out of that
  metric's statistics and ``n`` says so);
* ``n_diverged``: runs of the group that diverged (:func:`wtmrc.sim.simulate`
  stopped them: overspeed above 1.3 p.u., or the operating point left the
  table). A diverged run has no metrics; the statistics are over the other
  runs, and a divergence is itself a result, reported, never hidden. With
  ``strict=True`` any divergence is an error instead.

:meth:`MonteCarloResult.paired_differences` gives the same statistics for the
per-seed difference of two controllers (``a - b``); all metrics here are
"lower is better", so an interval entirely below 0 means ``a`` is better.

Parallel runs and determinism
-----------------------------
The runs go in chunks (``CHUNK`` runs, ``run_chunk``) to ``workers`` workers
(:func:`campaign_executor` says which):

* ``"threads"``: threads of this process, when numba is installed: every built-in
  controller and every DISCON library (``rosco``, ``discon:LIB``) runs in the compiled
  kernel (:mod:`wtmrc.sim`), which releases the GIL while it integrates: no process to
  start, nothing to import again, so the campaign costs about its runs;
* ``"processes"``: a local Dask cluster of single-threaded processes, without numba or when
  asked for (``executor="processes"``: a DISCON library that is not safe on threads);
* ``"cluster"``: an existing Dask cluster (``scheduler="tcp://HOST:PORT"``,
  ``wtmrc montecarlo --scheduler``), whatever the controllers;
* ``"serial"``: this thread alone (``workers=1``).

A run is a pure function of its controller, wind speed and seed (the turbulence
comes from ``numpy.random.default_rng(seed)``, nothing is shared between runs;
the kernel computes each run of a chunk by itself), and each result is stored
under its task index, so the table does not depend on the executor, the number
of workers or the order in which the chunks finish (tested: threads, one thread
and a separately started cluster give byte-identical CSV files).

Interruption and resumption
---------------------------
Ctrl-C stops the campaign within a second or two and raises
:class:`wtmrc.exceptions.CampaignInterrupted`: threads take no new chunk, and
the chunks they are running (at most ``workers`` chunks of :data:`CHUNK` runs)
finish unlogged; local worker processes ignore SIGINT and the parent kills them; on an
existing cluster the chunks are cancelled. With a run log
(``log_path``, :mod:`wtmrc.study`) every finished run is on disk, and
``resume=True`` continues the campaign without redoing them; the result equals
that of an uninterrupted campaign (tested).
"""

from __future__ import annotations

import csv
import io
import itertools
import math
import os
import queue
import sys
import time
from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait
from dataclasses import dataclass, field, replace

import numpy as np

from wtmrc._validation import (
    MAX_RUNS,
    MAX_SIM_STEPS,
    check_in_range,
    check_positive,
    check_scheduler_address,
    check_size,
)
from wtmrc.exceptions import CampaignInterrupted, WorkerDied
from wtmrc.measure.measured import check_measurements, divergence_message
from wtmrc.plant.ts import DEFAULT_RULES
from wtmrc.plant.turbine import default_aerodynamics, full_load_range, nrel5mw
from wtmrc.plant.turbines import load_turbine, turbine_digest
from wtmrc.plant.wind import check_wind_field
from wtmrc.sim.kernel import HAVE_NUMBA
from wtmrc.sim.simulator import simulate_batch
from wtmrc.study.cluster import open_cluster
from wtmrc.study.measured_runs import campaign_measurements
from wtmrc.study.metrics import METRIC_UNITS, NOT_APPLICABLE, compute_metrics
from wtmrc.study.runlog import (
    METRIC_DISPLAY,
    SUMMARY_METRICS,
    RunLog,
    RunRecord,
    campaign_settings,
    settings_difference,
)
from wtmrc.study.registry import CONTROLLERS, campaign_controller, check_controller_name
from wtmrc.study.scenarios import (
    PRODUCTION_SPEEDS,
    STRATEGY_WIND_FIELD,
    TURBULENT_SPEEDS,
    check_production_speed,
    production_run,
    turbulent_run,
    turbulent_torque_steps,
)


DEFAULT_CONTROLLERS = ("mrc-2dof", "pi")

#: The scenarios a campaign runs (:func:`wtmrc.study.turbulent_run`, :func:`wtmrc.study.production_run`).
CAMPAIGN_SCENARIOS = ("turbulent", "production")


#: Default number of seeds (seeds 1 .. 20).
DEFAULT_SEEDS = 20




#: Columns of :meth:`MonteCarloResult.summary` and of the summary CSV, in order.
SUMMARY_COLUMNS = (
    "controller", "wind_speed", "metric", "unit", "n", "n_diverged", "mean", "ci_low", "ci_high", "p2_5", "p97_5",
)


def seed_list(seeds) -> tuple[int, ...]:
    """Seeds from a count (``N`` -> ``1 .. N``) or an explicit sequence of non-negative integers.

    Raises
    ------
    ValueError
        For a count below 1, a negative or non-integer seed, or repeated seeds.
    """
    if isinstance(seeds, bool):
        raise TypeError(f"seeds must be a count >= 1 or a sequence of seeds, got {seeds!r}")
    if isinstance(seeds, (int, np.integer)):
        if seeds < 1:
            raise ValueError(f"the number of seeds must be at least 1, got {int(seeds)}")
        return tuple(range(1, int(seeds) + 1))
    try:
        out = tuple(seeds)
    except TypeError:
        raise ValueError(f"seeds must be a count >= 1 or a sequence of seeds, got {seeds!r}") from None
    if not out:
        raise ValueError("seeds must not be empty: at least 1 seed is needed")
    for s in out:
        if isinstance(s, bool) or not isinstance(s, (int, np.integer)) or s < 0:
            raise ValueError(f"seeds must be non-negative integers, got {s!r}")
    if len(set(out)) != len(out):
        raise ValueError(f"seeds must not repeat, got {list(out)}")
    return tuple(int(s) for s in out)


def _check_controllers(controllers) -> tuple[str, ...]:
    if isinstance(controllers, str):
        controllers = (controllers,)
    names = tuple(controllers)
    if not names:
        raise ValueError("controllers must name at least one controller")
    for name in names:
        check_controller_name(name)
    if len(set(names)) != len(names):
        raise ValueError(f"controllers must not repeat, got {list(names)}")
    return names


def _check_speeds(wind_speeds) -> tuple[float, ...]:
    speeds = tuple(float(check_positive("wind_speeds", v)) for v in np.atleast_1d(wind_speeds))
    if not speeds:
        raise ValueError("wind_speeds must not be empty")
    if len(set(speeds)) != len(speeds):
        raise ValueError(f"wind_speeds must not repeat, got {list(speeds)}")
    return speeds


def run_one(controller, name: str, wind_speed: float, seed: int, *, duration: float = 100.0,
            t_start: float | None = None, params=None, dt: float = 0.01, measurements: str = "ideal",
            turbine=None, wind_field: str | None = None, torque_reference: str = "steps",
            scenario: str = "turbulent", **controller_options) -> RunRecord:
    """Simulate the turbulent scenario once and compute its metrics.

    ``controller`` and ``controller_options`` (``anti_windup``,
    ``coordinates``) go to :func:`wtmrc.study.turbulent`;
    ``measurements="estimated"`` runs it on the sensors and estimators of
    :func:`wtmrc.study.with_measurements`, the noise seeded from ``seed``; ``wind_field``
    chooses what the rotor sees (:func:`wtmrc.plant.plant_wind`; default the turbine's), ``torque_reference`` the torque
    reference (:data:`wtmrc.study.scenarios.TORQUE_REFERENCES`: the paper's steps or rated), ``scenario`` the
    scenario (:data:`CAMPAIGN_SCENARIOS`; ``"production"`` has no torque reference of its own). A diverged run
    is returned with ``diverged=True`` and NaN metrics (the metrics of a
    diverged run are refused by :func:`wtmrc.study.compute_metrics`).
    """
    return run_batch([(controller, name, wind_speed, seed, controller_options)], duration=duration,
                     t_start=t_start, params=params, dt=dt, measurements=measurements, turbine=turbine,
                     wind_field=wind_field, torque_reference=torque_reference, scenario=scenario)[0]


def run_batch(runs, *, duration: float = 100.0, t_start: float | None = None, params=None, dt: float = 0.01,
              measurements: str = "ideal", turbine=None, wind_field: str | None = None,
              torque_reference: str = "steps", scenario: str = "turbulent") -> list[RunRecord]:
    """:func:`run_one` for several runs, integrated in one :func:`wtmrc.sim.simulate_batch` call.

    ``runs`` holds ``(controller, name, wind_speed, seed, controller_options)``; the records
    come back in that order, each as :func:`run_one` gives it (``wall_time`` is the batch's
    share per run). ``turbine``: another turbine's scenario (:func:`wtmrc.study.turbulent`).
    """

    p = nrel5mw() if params is None else params
    torque_steps = turbulent_torque_steps(torque_reference)
    t0 = time.perf_counter()
    entries, controllers = [], []
    for controller, name, wind_speed, seed, controller_options in runs:
        if measurements != "ideal":  # the controller on estimates (wtmrc.measure)
            controller, controller_options = campaign_measurements(controller, controller_options, measurements,
                                                                   seed=seed, params=p, turbine=turbine)
        where = {} if turbine is None else {"turbine": turbine}
        if scenario == "production":
            entries.append(production_run(wind_speed, seed=seed, duration=duration, controller=controller, params=p,
                                          dt=dt, wind_field=wind_field, **where, **controller_options))
        else:
            entries.append(turbulent_run(wind_speed, seed=seed, duration=duration, controller=controller, params=p,
                                         dt=dt, wind_field=wind_field, torque_steps=torque_steps, **where,
                                         **controller_options))
        controllers.append(entries[-1][0])
    results = simulate_batch(entries)
    records = []
    for (_, name, wind_speed, seed, _), controller, result in zip(runs, controllers, results):
        if measurements != "ideal" and result.diverged:

            message = divergence_message(result, controller)
        else:
            message = result.message
        if result.diverged:
            metrics = {k: math.nan for k in SUMMARY_METRICS}
        else:
            metrics = compute_metrics(result, p.omega_r_rated, t_start=t_start).to_dict()
            metrics = {k: float(metrics[k]) for k in SUMMARY_METRICS}
        records.append(RunRecord(name, float(wind_speed), int(seed), bool(result.diverged), message, metrics))
    share = (time.perf_counter() - t0) / max(1, len(records))
    return [replace(r, wall_time=share) for r in records]


#: Runs per chunk, the unit of work sent to a worker: small, so that an interrupt or a
#: dead worker loses at most this many runs per worker, and the progress bar moves.
CHUNK = 2


def run_chunk(tasks, specs, options) -> list:
    """Run a chunk of runs and return their records: the unit of work of a campaign.

    Parameters
    ----------
    tasks : list of (int, (str, float, int))
        ``(index, (controller name, wind speed, seed))`` of each run.
    specs : dict
        ``{controller name: (controller, options)}`` of
        :func:`wtmrc.study.registry.campaign_controller` (picklable recipes).
    options : dict
        Keyword arguments of :func:`run_one` (``duration``, ``t_start``,
        ``params``, ``dt``, and ``turbine`` for another turbine).

    Returns
    -------
    list of (int, RunRecord)
        In the order of ``tasks``.
    """
    runs = [(*specs[name], name, v, seed) for _, (name, v, seed) in tasks]
    records = run_batch([(c, name, v, seed, c_options) for c, c_options, name, v, seed in runs], **options)
    return [(index, rec) for (index, _), rec in zip(tasks, records)]


#: The executors a campaign on this machine may be asked for (``monte_carlo(executor=...)``).
LOCAL_EXECUTORS = ("threads", "processes")
#: The executors of :func:`campaign_executor`.
EXECUTORS = ("serial", "threads", "processes", "cluster")


def campaign_executor(controllers, workers: int | None = None, scheduler: str | None = None,
                      executor: str | None = None) -> str:
    """Where :func:`monte_carlo` runs a campaign of ``controllers`` (names), one of :data:`EXECUTORS`.

    ``"cluster"`` with a ``scheduler``; else ``"serial"`` (this thread) for ``workers=1``;
    else ``executor`` if given (``"threads"`` or ``"processes"``: :data:`LOCAL_EXECUTORS`); else
    ``"threads"`` (``workers`` threads of this process) when numba is installed: every
    built-in controller and every DISCON library then runs in the compiled kernel, which releases
    the GIL (a DISCON library on measured signals whose sample period is not the step runs in the
    Python loop, correct on threads but holding the GIL); else ``"processes"`` (a local Dask
    cluster of ``workers`` processes). The results are the same.

    On threads, each run of a DISCON library has its own loaded copy of it (its own static state),
    the libraries' standard output shares one redirection of the process
    (:data:`wtmrc.control.discon.STANDARD_OUTPUT`), and their first and last calls, where a
    library opens and closes its files, take turns (:data:`wtmrc.control.discon.LIFECYCLE_LOCK`).
    A library that keeps state outside its own copy (a file of a fixed name, a global of another
    library it loads) needs ``executor="processes"`` (``--executor processes``).
    """
    for name in (controllers,) if isinstance(controllers, str) else controllers:
        check_controller_name(name)  # a campaign of unknown names goes nowhere
    if scheduler is not None:
        return "cluster"
    if workers == 1:
        return "serial"
    if executor is not None:
        return check_executor(executor)
    return "threads" if HAVE_NUMBA else "processes"


def check_executor(executor) -> str:
    """``executor`` if it is one of :data:`LOCAL_EXECUTORS`, else ``ValueError`` naming them."""
    if executor not in LOCAL_EXECUTORS:
        raise ValueError(f"executor must be one of {', '.join(LOCAL_EXECUTORS)} (or None: chosen by the controllers), "
                         f"got {executor!r}")
    return executor


def _execute(pending, specs, options, workers: int, on_result, scheduler: str | None = None,
             executor: str | None = None) -> int:
    """Run ``pending`` (a list of ``(index, task)``), calling ``on_result(index, record)`` as runs finish.

    The chunks (:data:`CHUNK` runs each, :func:`run_chunk`) go where
    :func:`campaign_executor` says: this thread, ``workers`` threads, or a Dask cluster
    (:func:`wtmrc.study.open_cluster`: a local one with ``workers`` processes, or the
    one at ``scheduler``). ``on_result`` is called in this thread. A
    :class:`KeyboardInterrupt` (or any error) stops the workers and propagates; a
    worker process that dies raises :class:`wtmrc.exceptions.WorkerDied`. Returns
    the number of workers.
    """
    executor = campaign_executor(list(specs), workers, scheduler, executor)
    if executor == "serial":
        for item in pending:
            for i, rec in run_chunk([item], specs, options):
                on_result(i, rec)
        return 1
    chunks = [pending[k:k + CHUNK] for k in range(0, len(pending), CHUNK)]
    if executor == "threads":
        return _run_on_threads(chunks, specs, options, workers, on_result)
    return _run_on_cluster(chunks, specs, options, workers, on_result, scheduler)


def _run_on_threads(chunks, specs, options, threads: int, on_result) -> int:
    """The chunks on ``threads`` threads of this process; ``on_result`` in this thread.

    On an error or a :class:`KeyboardInterrupt` the chunks not started are dropped and the
    running ones finish (their records are dropped too), then it propagates.
    """
    pool = ThreadPoolExecutor(threads, thread_name_prefix="wtmrc-montecarlo")
    todo = iter(chunks)
    running: list = []  # submitted, in the order of the chunks: a few ahead per thread, so none waits
    try:
        while True:
            running += [pool.submit(run_chunk, chunk, specs, options)
                        for chunk in itertools.islice(todo, 2 * threads - len(running))]
            if not running:
                return threads
            done, _ = wait(running, return_when=FIRST_COMPLETED)
            for fut in running:
                if fut in done:
                    for i, rec in fut.result():
                        on_result(i, rec)
            running = [fut for fut in running if fut not in done]
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _run_on_cluster(chunks, specs, options, workers: int, on_result, scheduler: str | None) -> int:
    """The chunks on a Dask cluster (:func:`wtmrc.study.open_cluster`); ``on_result`` in this thread."""
    with open_cluster(workers, scheduler) as cluster:
        from distributed import KilledWorker

        client = cluster.client
        [shared] = client.scatter([(specs, options)], broadcast=True, hash=False)
        done: queue.SimpleQueue = queue.SimpleQueue()
        todo = iter(chunks)
        in_flight = max(2, 2 * cluster.n_workers)  # a few chunks ahead per worker: cheap to cancel on Ctrl-C

        running = set()  # the futures held here: dask forgets a task whose future is dropped

        def submit(n):
            for chunk in itertools.islice(todo, n):
                fut = client.submit(_run_shared, chunk, shared, pure=False)
                running.add(fut)
                fut.add_done_callback(done.put)

        submit(in_flight)
        left = len(chunks)
        while left:
            if cluster.deaths:
                code = cluster.deaths[0]
                how = f"was killed by signal {-code}" if code < 0 else f"ended with exit status {code}"
                raise WorkerDied(f"a Monte Carlo worker process {how} (out of memory, or killed from outside)")
            try:
                fut = done.get(timeout=0.1)
            except queue.Empty:
                continue
            left -= 1
            running.discard(fut)
            try:
                chunk = fut.result()
            except KilledWorker as exc:
                where = "" if cluster.local else f" of the Dask cluster at {cluster.address}"
                raise WorkerDied(f"a Monte Carlo worker{where} died ({' '.join(str(exc).split())})") from None
            submit(1)
            for i, rec in chunk:
                on_result(i, rec)
        return cluster.n_workers


def _run_shared(tasks, shared):
    """:func:`run_chunk` with ``(specs, options)`` sent to the workers once (``client.scatter``)."""
    specs, options = shared
    return run_chunk(tasks, specs, options)


def sample_statistics(values) -> dict:
    """``n``, ``mean``, the 95 % Student-t interval of the mean (``ci_low``, ``ci_high``; NaN below two
    values) and the 2.5 and 97.5 percentiles (``p2_5``, ``p97_5``) of the finite ``values``."""
    from scipy.special import stdtrit  # the t quantile scipy.stats.t.ppf computes, without importing scipy.stats

    x = np.asarray([v for v in values if math.isfinite(v)], dtype=float)
    n = int(x.size)
    if n == 0:
        return {"n": 0, "mean": math.nan, "ci_low": math.nan, "ci_high": math.nan, "p2_5": math.nan, "p97_5": math.nan}
    mean = float(np.mean(x))
    if n >= 2:
        half = float(stdtrit(n - 1, 0.975) * np.std(x, ddof=1) / math.sqrt(n))
        lo, hi = mean - half, mean + half
    else:
        lo = hi = math.nan
    p_lo, p_hi = (float(a) for a in np.percentile(x, [2.5, 97.5]))
    return {"n": n, "mean": mean, "ci_low": lo, "ci_high": hi, "p2_5": p_lo, "p97_5": p_hi}


def _fmt(x) -> str:
    if isinstance(x, str):
        return x
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    return repr(float(x))


@dataclass(frozen=True)
class MonteCarloResult:
    """All runs of :func:`monte_carlo` and their statistics.

    Attributes
    ----------
    runs : tuple of RunRecord
        In task order (controller, wind speed, seed).
    controllers, wind_speeds, seeds : tuple
        The grid.
    duration : float
        Simulated time per run, s.
    t_start : float or None
        Start of the evaluation window, s (None: the whole record).
    workers : int
        Threads or processes used (1: this thread; see :func:`campaign_executor`).
    elapsed : float
        Wall time of the whole computation, s (not part of any table).
    settings : dict or None
        What a run's result depends on besides its controller, wind speed and seed (the settings of
        its run log: duration, evaluation start, step, the turbine's parameters and, for a campaign
        given a turbine, its file (:func:`wtmrc.plant.turbines.turbine_digest`), measurements, wind
        field, torque reference, scenario); another campaign of the same settings may reuse its runs
        (:func:`monte_carlo`'s ``reuse``). ``None`` for a result built by hand.
    """

    runs: tuple
    controllers: tuple
    wind_speeds: tuple
    seeds: tuple
    duration: float
    t_start: float | None
    workers: int
    elapsed: float
    settings: dict | None = field(default=None, compare=False)

    # -- access -------------------------------------------------------------------------
    @property
    def diverged_runs(self) -> tuple:
        """The runs that diverged."""
        return tuple(r for r in self.runs if r.diverged)

    def run(self, controller: str, wind_speed: float, seed: int) -> RunRecord:
        """The record of one run (``ValueError`` if it is not in the grid)."""
        for r in self.runs:
            if r.controller == controller and r.wind_speed == float(wind_speed) and r.seed == seed:
                return r
        raise ValueError(f"no run for controller {controller!r}, wind speed {wind_speed!r}, seed {seed!r}")

    def metrics(self, controller: str, wind_speed: float, seed: int) -> dict:
        """Metrics of one run; ``ValueError`` if that run diverged."""
        r = self.run(controller, wind_speed, seed)
        if r.diverged:
            raise ValueError(
                f"metrics requested on a run that diverged: controller {controller!r}, "
                f"{wind_speed:g} m/s, seed {seed}: {r.message}"
            )
        return dict(r.metrics)

    def values(self, controller: str, wind_speed: float, metric: str, *, skip_diverged: bool = False) -> np.ndarray:
        """One metric over the seeds (in seed order), shape ``(len(seeds),)``.

        Raises
        ------
        ValueError
            For an unknown controller, wind speed or metric, or if a run in the
            group diverged (unless ``skip_diverged``, which leaves it out).
        """
        if controller not in self.controllers:
            raise ValueError(f"controller {controller!r} is not in this result ({', '.join(self.controllers)})")
        if float(wind_speed) not in self.wind_speeds:
            raise ValueError(f"wind speed {wind_speed!r} is not in this result {list(self.wind_speeds)}")
        if metric not in SUMMARY_METRICS:
            raise ValueError(f"unknown metric {metric!r}; choose from {', '.join(SUMMARY_METRICS)}")
        group = [r for r in self.runs if r.controller == controller and r.wind_speed == float(wind_speed)]
        bad = [r for r in group if r.diverged]
        if bad and not skip_diverged:
            r = bad[0]
            raise ValueError(
                f"metrics requested on {len(bad)} run(s) that diverged, e.g. controller {controller!r}, "
                f"{r.wind_speed:g} m/s, seed {r.seed}: {r.message}"
            )
        return np.array([r.metrics[metric] for r in group if not r.diverged], dtype=float)

    # -- statistics ---------------------------------------------------------------------
    def summary(self, *, strict: bool = False) -> list[dict]:
        """One row per controller, wind speed and metric (columns ``SUMMARY_COLUMNS``).

        Statistics are over the runs that did not diverge; ``n_diverged``
        counts the others.

        Raises
        ------
        ValueError
            With ``strict=True``, if any run diverged (naming the runs).
        """

        if strict:
            self._check_diverged()
        rows = []
        for c in self.controllers:
            for v in self.wind_speeds:
                n_div = sum(1 for r in self.runs if r.controller == c and r.wind_speed == v and r.diverged)
                for m in SUMMARY_METRICS:
                    row = {"controller": c, "wind_speed": v, "metric": m, "unit": METRIC_UNITS[m]}
                    row.update(sample_statistics(self.values(c, v, m, skip_diverged=True)))
                    row["n_diverged"] = n_div
                    rows.append(row)
        return rows

    def ended_early_rows(self) -> list[dict]:
        """The runs that ended early, and why (:func:`ended_early_rows`)."""
        return ended_early_rows(self.runs, self.controllers, self.wind_speeds)

    def divergence_counts(self) -> dict:
        """``{(controller, wind_speed): number of diverged runs}`` over the whole grid."""
        return {(c, v): sum(1 for r in self.runs if r.controller == c and r.wind_speed == v and r.diverged)
                for c in self.controllers for v in self.wind_speeds}

    def paired_differences(self, a: str, b: str, *, strict: bool = False) -> list[dict]:
        """Statistics of the per-seed difference ``metric(a) - metric(b)`` (same wind for both).

        Rows have the columns of :meth:`summary` with ``controller = "a-b"``;
        a seed for which either run diverged (``n_diverged`` counts them) or a
        metric is NaN drops out of that metric.
        """

        for name in (a, b):
            if name not in self.controllers:
                raise ValueError(f"controller {name!r} is not in this result ({', '.join(self.controllers)})")
        if strict:
            self._check_diverged()
        rows = []
        for v in self.wind_speeds:
            ra = {r.seed: r for r in self.runs if r.controller == a and r.wind_speed == v}
            rb = {r.seed: r for r in self.runs if r.controller == b and r.wind_speed == v}
            both = [s for s in self.seeds if not (ra[s].diverged or rb[s].diverged)]
            for m in SUMMARY_METRICS:
                d = [ra[s].metrics[m] - rb[s].metrics[m] for s in both]
                row = {"controller": f"{a}-{b}", "wind_speed": v, "metric": m, "unit": METRIC_UNITS[m]}
                row.update(sample_statistics(d))
                row["n_diverged"] = len(self.seeds) - len(both)
                rows.append(row)
        return rows

    def _check_diverged(self) -> None:
        bad = self.diverged_runs
        if bad:
            r = bad[0]
            raise ValueError(
                f"metrics requested on {len(bad)} run(s) that diverged, e.g. controller {r.controller!r}, "
                f"{r.wind_speed:g} m/s, seed {r.seed}: {r.message}"
            )

    def comparison(self, a: str = "mrc-2dof", b: str = "pi") -> list[dict]:
        """Side-by-side rows for a table: one per metric and wind speed, in display units.

        Keys: ``metric`` (label), ``unit``, ``wind_speed``, ``a`` and ``b``
        (``"mean [ci_low, ci_high]"`` over the runs that did not diverge),
        ``difference`` (the paired ``a - b``, same form) and ``better``:
        ``a`` or ``b`` when the 95 % t-interval of the paired difference lies
        entirely below or above 0 (every metric is lower-is-better; differences within 1e-9 of
        the means count as 0), ``"-"``
        when it contains 0, :data:`wtmrc.study.NOT_APPLICABLE` when it cannot be
        computed (fewer than 2 paired values). Also the raw numbers: ``mean_a``, ``mean_b``,
        ``diff_mean``, ``diff_low``, ``diff_high`` (SI) and ``n_diverged_a``,
        ``n_diverged_b``, ``n``.
        """
        rows = {(r["controller"], r["wind_speed"], r["metric"]): r for r in self.summary()}
        diff = {(r["wind_speed"], r["metric"]): r for r in self.paired_differences(a, b)}
        out = []
        for m in SUMMARY_METRICS:
            label, scale, unit = METRIC_DISPLAY[m]
            for v in self.wind_speeds:
                ra, rb, d = rows[(a, v, m)], rows[(b, v, m)], diff[(v, m)]
                # differences below 1e-9 of the means are rounding (e.g. both at the pitch-rate limit)
                tol = 1e-9 * max(abs(ra["mean"]), abs(rb["mean"])) if d["n"] >= 2 else 0.0
                if d["n"] < 2 or not math.isfinite(d["ci_low"]):
                    better = NOT_APPLICABLE
                elif d["ci_high"] < -tol:
                    better = a
                elif d["ci_low"] > tol:
                    better = b
                else:
                    better = "-"
                out.append({
                    "metric": label, "key": m, "unit": unit, "wind_speed": v,
                    "a": _interval_text(ra, scale), "b": _interval_text(rb, scale),
                    "difference": _interval_text(d, scale), "better": better,
                    "mean_a": ra["mean"], "mean_b": rb["mean"], "diff_mean": d["mean"],
                    "diff_low": d["ci_low"], "diff_high": d["ci_high"], "n": d["n"],
                    "n_diverged_a": ra["n_diverged"], "n_diverged_b": rb["n_diverged"],
                })
        return out

    # -- output -------------------------------------------------------------------------
    def summary_csv(self, path=None, *, strict: bool = False) -> str:
        """The summary as CSV text (numbers in Python's shortest round-trip form); written to ``path`` if given."""
        return _csv(self.summary(strict=strict), SUMMARY_COLUMNS, path)

    def runs_csv(self, path=None) -> str:
        """One row per run (controller, wind speed, seed, diverged, metrics) as CSV text."""
        cols = ("controller", "wind_speed", "seed", "diverged") + SUMMARY_METRICS
        rows = [{"controller": r.controller, "wind_speed": r.wind_speed, "seed": r.seed,
                 "diverged": int(r.diverged), **r.metrics} for r in self.runs]
        return _csv(rows, cols, path)

    def summary_text(self, metrics=None, *, strict: bool = False) -> str:
        """A printable table: one line per metric and wind speed, ``mean [ci_low, ci_high]`` per controller."""

        metrics = SUMMARY_METRICS if metrics is None else tuple(metrics)
        rows = {(r["controller"], r["wind_speed"], r["metric"]): r for r in self.summary(strict=strict)}
        n_seeds = len(self.seeds)
        lines = [
            f"{len(self.runs)} runs: {n_seeds} seeds x {len(self.wind_speeds)} wind speeds x "
            f"{len(self.controllers)} controllers, {self.duration:g} s each; "
            "mean [95 % t-interval of the mean]",
        ]
        head = f"{'metric':<28} {'unit':>6} {'v':>5}" + "".join(f" {c:>32}" for c in self.controllers)
        lines.append(head)
        for m in metrics:
            scale, unit = _display_scale(m, METRIC_UNITS[m])
            for v in self.wind_speeds:
                cells = []
                for c in self.controllers:
                    r = rows[(c, v, m)]
                    cell = f"{r['mean'] * scale:.4g} [{r['ci_low'] * scale:.4g}, {r['ci_high'] * scale:.4g}]"
                    if r["n"] != n_seeds:
                        cell += f" n={r['n']}"
                    cells.append(f" {cell:>32}")
                lines.append(f"{m:<28} {unit:>6} {v:5.1f}" + "".join(cells))
        counts = self.divergence_counts()
        if any(counts.values()):
            lines.append("diverged runs (left out of the statistics): " + "; ".join(
                f"{c} {v:g} m/s: {k} of {n_seeds} (seeds "
                + ", ".join(str(r.seed) for r in self.runs if r.controller == c and r.wind_speed == v and r.diverged)
                + ")"
                for (c, v), k in counts.items() if k))
        else:
            lines.append("no run diverged")
        return "\n".join(lines)


def ended_early_rows(runs, controllers, wind_speeds) -> list[dict]:
    """The runs that ended early, and why: one row per controller and mean wind speed.

    ``runs``: records with ``controller``, ``wind_speed``, ``seed``, ``diverged`` and ``message``
    (:class:`RunRecord`, :class:`wtmrc.report.production.ProductionRun`). Keys: ``controller``,
    ``wind_speed`` (m/s), ``runs``, ``ended_early``, and the reasons: ``left_table`` (the operating
    point left the rotor-performance table), ``overspeed`` (the rotor speed passed the simulator's
    limit), ``other`` (e.g. an estimator that lost track); ``seeds_ended``, the seeds of the runs that ended.
    """
    rows = []
    for c in controllers:
        for v in wind_speeds:
            group = [r for r in runs if r.controller == c and r.wind_speed == v]
            ended = [r for r in group if r.diverged]
            table = sum("rotor-performance table" in r.message for r in ended)
            speed = sum("rotor speed" in r.message for r in ended)
            rows.append({"controller": c, "wind_speed": float(v), "runs": len(group), "ended_early": len(ended),
                         "left_table": table, "overspeed": speed, "other": len(ended) - table - speed,
                         "seeds_ended": [r.seed for r in ended]})
    return rows


def _interval_text(row: dict, scale: float) -> str:
    """``mean [ci_low, ci_high]`` in 4 significant digits; rounding noise below 1e-9 prints as 0."""
    def num(x):
        x *= scale
        return f"{0.0 if abs(x) < 1e-9 else x:.4g}"

    if row["n"] == 0:
        return NOT_APPLICABLE
    text = num(row["mean"])
    if math.isfinite(row["ci_low"]):
        text += f" [{num(row['ci_low'])}, {num(row['ci_high'])}]"
    return text


def _display_scale(metric: str, unit: str) -> tuple[float, str]:
    """Scale factors for the printed table (the CSV stays SI)."""
    if unit == "W":
        return 1e-3, "kW"
    if unit == "N m" and metric.startswith("shaft"):
        return 1e-3, "kN m"
    return 1.0, unit


def _csv(rows, cols, path) -> str:
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(cols)
    for row in rows:
        writer.writerow([_fmt(row[c]) for c in cols])
    text = buf.getvalue()
    if path is not None:
        with open(path, "w", encoding="utf-8", newline="") as fh:
            fh.write(text)
    return text


@dataclass(frozen=True)
class CampaignOptions:
    """The grid and the settings of a :func:`monte_carlo` campaign, checked in ``__post_init__``.

    The fields are the parameters of :func:`monte_carlo` of the same names; after the
    checks they hold the values the campaign uses: ``seeds``, ``wind_speeds`` and
    ``controllers`` as tuples, ``dt`` and ``params`` the turbine's when a ``turbine`` is given
    (loaded, a :class:`wtmrc.plant.Turbine`), ``params`` the NREL 5 MW's without either,
    ``wind_field`` when not given the turbine's (``"point"`` without a turbine), for the production
    scenario :data:`wtmrc.study.scenarios.STRATEGY_WIND_FIELD` (the rotor-effective wind),
    ``workers`` an int (default ``min(2, os.cpu_count())``).

    Raises
    ------
    ValueError
        For a bad value, naming the parameter, the value and what is allowed; all
        checked before any run starts (see :func:`monte_carlo`).
    """

    seeds: object = DEFAULT_SEEDS
    wind_speeds: object = None
    controllers: object = DEFAULT_CONTROLLERS
    duration: float = 100.0
    t_start: float | None = None
    workers: int | None = None
    params: object = None
    dt: float | None = None
    turbine: object = None
    measurements: str = "ideal"
    scheduler: str | None = None
    wind_field: str | None = None
    torque_reference: str = "steps"
    executor: str | None = None
    scenario: str = "turbulent"

    def __post_init__(self):
        check_measurements(self.measurements)
        if self.scenario not in CAMPAIGN_SCENARIOS:
            raise ValueError(f"scenario must be one of {', '.join(CAMPAIGN_SCENARIOS)}, got {self.scenario!r}")
        if self.scenario == "production" and self.torque_reference != "steps":
            raise ValueError(f"torque_reference applies to the turbulent scenario only: production runs at rated "
                             f"references, got torque_reference={self.torque_reference!r}")
        if self.wind_field is not None:
            check_wind_field(self.wind_field)
        turbulent_torque_steps(self.torque_reference)
        names = _check_controllers(self.controllers)
        default = PRODUCTION_SPEEDS if self.scenario == "production" else TURBULENT_SPEEDS
        speeds = _check_speeds(default if self.wind_speeds is None else self.wind_speeds)
        seeds = self.seeds
        if isinstance(seeds, (int, np.integer)) and not isinstance(seeds, bool):
            n_seeds = int(seeds)
        else:
            try:
                n_seeds = len(seeds)
            except TypeError:
                n_seeds = 0  # seed_list() says what is wrong
        check_size("Monte Carlo runs", n_seeds * len(speeds) * len(names), MAX_RUNS,
                   f"seeds x wind speeds x controllers = {n_seeds} x {len(speeds)} x {len(names)}")
        self._set(controllers=names, wind_speeds=speeds, seeds=seed_list(seeds),
                  duration=check_positive("duration", self.duration))
        self._check_turbine_and_times()
        if self.wind_field is None:
            own = "point" if self.turbine is None else self.turbine.wind_field
            self._set(wind_field=STRATEGY_WIND_FIELD if self.scenario == "production" else own)
        workers = min(2, os.cpu_count() or 1) if self.workers is None else self.workers
        if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 1:
            raise ValueError(f"workers must be an integer >= 1, got {workers!r}")
        self._set(workers=int(workers))
        if self.scheduler is not None:
            self._set(scheduler=check_scheduler_address("scheduler", self.scheduler))
        if self.executor is not None:
            check_executor(self.executor)
        self._check_speeds_in_range()

    def _set(self, **values):
        for k, v in values.items():
            object.__setattr__(self, k, v)

    def _check_turbine_and_times(self):
        dt, duration = self.dt, self.duration
        if self.turbine is not None:
            if self.params is not None:
                raise ValueError("give params or turbine, not both")
            turbine = load_turbine(self.turbine)
            self._set(turbine=turbine, params=turbine.params)
            dt = turbine.dt if dt is None else dt
        dt = check_positive("dt", 0.01 if dt is None else dt)
        if dt > 0.05:
            raise ValueError(f"dt must be <= 0.05 s to resolve the 2.2 Hz drive-train mode, got {dt!r}")
        if duration < 0.05:
            raise ValueError(f"duration must be at least 0.05 s (the sample step of the turbulent wind), "
                             f"got {duration!r}")
        check_size("simulation steps", math.ceil(duration / dt - 1e-9), MAX_SIM_STEPS,
                   f"duration / dt = {duration:g} s / {dt:g} s")
        t_start = self.t_start
        if t_start is not None:
            t_start = check_positive("t_start", t_start, allow_zero=True)
            if t_start >= duration:
                raise ValueError(f"t_start must be below duration = {duration:g} s, got {t_start!r}")
        self._set(dt=dt, t_start=t_start, params=nrel5mw() if self.params is None else self.params)

    def _check_speeds_in_range(self):
        """Every wind speed within the full-load region of the table (and the MRC rules, if an MRC runs);
        for ``production`` within each controller's :func:`wtmrc.study.production_range`."""
        aero = default_aerodynamics(self.params) if self.turbine is None else self.turbine.aero()
        if self.scenario == "production":
            for name in self.controllers:
                for v in self.wind_speeds:
                    check_production_speed(name, v, self.turbine, aero)
            return
        lo, hi = full_load_range(aero)
        where = "m/s (the full-load region of this table)"
        if any(n in CONTROLLERS and CONTROLLERS[n].kind == "mrc" for n in self.controllers):
            rules = DEFAULT_RULES if self.turbine is None else self.turbine.rules
            lo, hi = max(lo, min(rules)), min(hi, max(rules))
            where = "m/s (the full-load region of this table and the MRC controller's rules)"
        for v in self.wind_speeds:
            check_in_range("wind_speeds", v, lo, hi, unit=where)


def _settings(c: "CampaignOptions") -> dict:
    """What the campaign's runs are besides their controller, wind speed and seed: the settings of its run log
    and of its result, so that a log of other runs is not resumed, nor a result of other runs reused."""
    settings = campaign_settings(duration=c.duration, t_start=c.t_start, dt=c.dt, params=c.params)
    if c.turbine is not None:  # nor the runs of another table of the same parameters (nrel5mw-ccblade)
        settings["turbine"] = turbine_digest(c.turbine)
    if c.measurements != "ideal":  # a log of estimated runs is not resumed as an ideal campaign, nor the reverse
        settings["measurements"] = c.measurements
    if c.wind_field != "point":  # nor a rotor-effective campaign as a point-wind one
        settings["wind_field"] = c.wind_field
    if c.torque_reference != "steps":  # nor one at rated torque as one with the paper's steps
        settings["torque_reference"] = c.torque_reference
    if c.scenario != "turbulent":  # nor a production campaign as a turbulent one
        settings["scenario"] = c.scenario
    return settings


def reusable_runs(reuse, settings: dict, kind=None) -> dict:
    """``{(controller, wind_speed, seed): run}`` of the campaigns ``reuse``, each of ``settings``.

    ``reuse``: one ``kind`` or a sequence of them (default :class:`MonteCarloResult`; any class with
    ``settings`` and ``runs`` whose runs have ``controller``, ``wind_speed`` and ``seed``, as
    :class:`wtmrc.report.production.ProductionStudy`).

    Raises
    ------
    TypeError
        For something that is not a ``kind``.
    ValueError
        For a campaign of other settings (naming them).
    """
    kind = MonteCarloResult if kind is None else kind
    done = {}
    for i, result in enumerate((reuse,) if isinstance(reuse, kind) else tuple(reuse)):
        if not isinstance(result, kind):
            raise TypeError(f"reuse[{i}] must be a {kind.__name__}, got {type(result).__name__}")
        if result.settings != settings:
            diff = settings_difference(result.settings or {}, settings)
            raise ValueError(f"reuse[{i}] has other settings (theirs, this one's): {diff}")
        done.update({(r.controller, float(r.wind_speed), int(r.seed)): r for r in result.runs})
    return done


def _run_log(c: "CampaignOptions", log_path, resume: bool) -> RunLog:
    """The campaign's run log, its settings naming what its runs are (:func:`_settings`)."""
    return RunLog(log_path, _settings(c), resume=resume)


def monte_carlo(
    seeds=DEFAULT_SEEDS,
    *,
    wind_speeds=None,
    controllers=DEFAULT_CONTROLLERS,
    duration: float = 100.0,
    t_start: float | None = None,
    workers: int | None = None,
    progress: bool = True,
    params=None,
    dt: float | None = None,
    turbine=None,
    log_path=None,
    resume: bool = False,
    measurements: str = "ideal",
    scheduler: str | None = None,
    wind_field: str | None = None,
    torque_reference: str = "steps",
    executor: str | None = None,
    scenario: str = "turbulent",
    reuse=(),
) -> MonteCarloResult:
    """Run the turbulent scenario (or ``production``) for every seed, mean wind speed and controller.

    Parameters
    ----------
    seeds : int or sequence of int
        A count ``N >= 1`` (seeds ``1 .. N``; default 20) or explicit seeds.
    wind_speeds : sequence of float, optional
        Mean wind speeds in m/s; default the paper's 12, 14, 16, 18.
    controllers : sequence of str
        Names from :data:`wtmrc.study.registry.CONTROLLERS`; default ``("mrc-2dof", "pi")``.
    duration : float
        Simulated time per run, s (default 100, the paper's scenario).
    t_start : float, optional
        Start of the metrics window, s; default the whole record.
    workers : int, optional
        Threads of this process, or worker processes of a local Dask cluster
        (:func:`campaign_executor`); default ``min(2, os.cpu_count())``. ``1`` runs in this thread. The result does
        not depend on it. Worker processes are started with the ``spawn`` method
        (safe in a notebook or a threaded program); in a script, call this
        function under ``if __name__ == "__main__":``.
    scheduler : str, optional
        An existing Dask scheduler, ``tcp://HOST:PORT`` (``dask scheduler``
        prints it; see :mod:`wtmrc.study`): the runs go to its workers
        instead of a local cluster, ``workers`` is then ignored. The result is
        the same.
    executor : {None, "threads", "processes"}
        Where the runs go on this machine: ``None`` (default) lets
        :func:`campaign_executor` choose (threads when numba is installed);
        ``"processes"`` for a DISCON library that is not safe on threads. The
        result is the same.
    progress : bool
        Show a tqdm progress bar on stderr.
    params : TurbineParameters, optional
        NREL 5 MW by default.
    dt : float, optional
        Integration step of :func:`wtmrc.sim.simulate`, s (the turbine's, else 0.01).
    turbine : wtmrc.plant.Turbine, name or path, optional
        Another turbine: its parameters, table, step, IEC site, its own MRC
        design and its ROSCO baseline inputs (``params`` must then be ``None``).
    log_path : str or os.PathLike, optional
        A :class:`wtmrc.study.RunLog`: every run is written to it as it
        finishes, so that an interrupted campaign keeps what it finished. The
        log stays on disk; remove it once the results are saved (the command
        line does).
    resume : bool
        With ``log_path``: reuse the runs already in the log (same settings)
        and run only the missing ones. Without it an existing log is refused.
    measurements : {"ideal", "estimated"}
        What the controllers get (:data:`wtmrc.measure.MEASUREMENTS`; passed to :func:`run_one`).
    wind_field : {"point", "rotor-effective"}, optional
        What the rotor sees (:func:`wtmrc.plant.plant_wind`; passed to :func:`run_one`); default the
        turbine's (:attr:`wtmrc.plant.Turbine.wind_field`) for the turbulent scenario, the rotor-effective
        wind for the production scenario (:data:`wtmrc.study.scenarios.STRATEGY_WIND_FIELD`).
    torque_reference : {"steps", "rated"}
        The torque reference of every run: the paper's steps (default) or rated torque throughout
        (:data:`wtmrc.study.scenarios.TORQUE_REFERENCES`), for comparing with a controller that has no
        torque-reference input (``rosco``).
    scenario : {"turbulent", "production"}
        The scenario of every run (:data:`CAMPAIGN_SCENARIOS`; module docstring): ``production`` runs at
        rated references from cut-in to cut-out (default wind speeds
        :data:`wtmrc.study.scenarios.PRODUCTION_SPEEDS`), on either kind of measurements.
    reuse : MonteCarloResult or sequence of them
        Earlier campaigns of the same settings (:attr:`MonteCarloResult.settings`): a run of this
        campaign that one of them holds (same controller, wind speed and seed) is taken from it
        instead of run again. A run is a pure function of those and the settings, so the result is
        the same as without.

    Returns
    -------
    MonteCarloResult

    Raises
    ------
    ValueError
        For fewer than 1 seed, more than :data:`wtmrc._validation.MAX_RUNS`
        runs or :data:`wtmrc._validation.MAX_SIM_STEPS` steps per run, an
        unknown controller name, wind speeds outside the full-load region (and
        the MRC rules), bad durations or worker counts, an unusable log, or a
        campaign in ``reuse`` of other settings; all checked before any run starts.
    TypeError
        For an entry of ``reuse`` that is not a :class:`MonteCarloResult`.
    wtmrc.exceptions.CampaignInterrupted
        On Ctrl-C (a :class:`KeyboardInterrupt`): the workers are stopped at
        once; the finished runs are in the log, if there is one.
    wtmrc.exceptions.WorkerDied
        If a worker process died (killed, out of memory).
    wtmrc.exceptions.ClusterUnavailable
        If the ``scheduler`` does not answer within a few seconds
        (:data:`wtmrc.study.CONNECT_TIMEOUT`) or has no worker with this wtmrc.
    """
    c = CampaignOptions(seeds, wind_speeds, controllers, duration, t_start, workers, params, dt, turbine,
                        measurements, scheduler, wind_field, torque_reference, executor, scenario)
    names, speeds, seed_tuple, duration, t_start, dt = (c.controllers, c.wind_speeds, c.seeds, c.duration,
                                                        c.t_start, c.dt)
    measurements, wind_field, turbine, p = c.measurements, c.wind_field, c.turbine, c.params
    tasks = [(name, v, s) for name in names for v in speeds for s in seed_tuple]
    results: list = [None] * len(tasks)
    settings = _settings(c)
    lent = reusable_runs(reuse, settings)
    log = None if log_path is None else _run_log(c, log_path, resume)
    done = {**lent, **log.done} if log is not None else lent
    for i, task in enumerate(tasks):
        results[i] = done.get((task[0], float(task[1]), int(task[2])))
    pending = [(i, task) for i, task in enumerate(tasks) if results[i] is None]
    options = {"duration": duration, "t_start": t_start, "params": p, "dt": dt, "measurements": measurements,
               "wind_field": wind_field, "torque_reference": c.torque_reference, "scenario": c.scenario}
    if turbine is not None:
        options["turbine"] = turbine
    t0 = time.perf_counter()
    workers = max(1, min(c.workers, len(pending)))
    bar = None  # tqdm is imported only for a bar that shows (0.01 s of the command's start-up)
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(tasks), initial=len(tasks) - len(pending), file=sys.stderr, desc="monte carlo",
                   unit="run")

    def on_result(i, rec):
        results[i] = rec
        if log is not None:
            log.append(rec)
        if bar is not None:
            bar.update(1)

    try:
        if pending:
            specs = {n: campaign_controller(n, p, turbine) for n in names}
            workers = _execute(pending, specs, options, workers, on_result, c.scheduler, c.executor)
    except KeyboardInterrupt:

        finished = sum(r is not None for r in results)
        kept = (f"kept in {str(log.path)!r}: rerun with --resume (resume=True) to continue" if log is not None
                else "not kept (no run log)")
        raise CampaignInterrupted(f"interrupted: {finished} of {len(tasks)} runs finished, {kept}",
                                  finished=finished, total=len(tasks)) from None
    except Exception as exc:

        if isinstance(exc, WorkerDied) and log is not None:
            finished = sum(r is not None for r in results)
            raise WorkerDied(f"{exc}; the {finished} of {len(tasks)} runs finished are kept in "
                             f"{str(log.path)!r}: rerun with --resume (resume=True)") from None
        raise
    finally:
        if bar is not None:
            bar.close()
        if log is not None:
            log.close()
    return MonteCarloResult(
        runs=tuple(results), controllers=names, wind_speeds=speeds, seeds=seed_tuple, duration=duration,
        t_start=t_start, workers=workers, elapsed=time.perf_counter() - t0, settings=settings,
    )

