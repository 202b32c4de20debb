"""The Dask cluster a Monte Carlo campaign runs on: a local one on this machine's cores, or an existing one.

A campaign runs on threads and needs no cluster when numba is installed
(:func:`wtmrc.study.montecarlo.campaign_executor`); without numba, or with
``--executor processes``, it gets a local cluster, and with ``--scheduler`` an existing one.
:func:`open_cluster` gives a :class:`Cluster` (a ``distributed.Client`` and
what the campaign needs to know about its workers) and closes it afterwards.
This module knows nothing about runs; :mod:`wtmrc.study` submits its
chunks of runs to :attr:`Cluster.client`.

Local cluster
-------------
``distributed.LocalCluster(n_workers, processes=True, threads_per_worker=1)``:
one single-threaded worker process per core asked for (each started with the
``spawn`` method, as ``distributed`` does by default), no dashboard, its logs
silenced (a campaign's stderr is its progress bar and one line of result).
Start-up takes about 1.5 s on the project's 2-core machine (measured with
``benchmarks/bench_montecarlo.py``). The workers ignore SIGINT (a terminal's
Ctrl-C reaches the whole process group): only the parent handles it, and it
stops the workers at once (:meth:`Cluster.stop_now`). A worker process that
dies is not restarted; its exit code is recorded in :attr:`Cluster.deaths`,
and the campaign reports it (:class:`wtmrc.exceptions.WorkerDied`).

Existing cluster
----------------
``address`` (``tcp://HOST:PORT``, as printed by ``dask scheduler``) connects
to a running scheduler; its workers must have the same version of wtmrc
installed (checked) so that a run gives the same numbers as on a local
cluster. Start one with::

    dask scheduler                       # prints "Scheduler at: tcp://HOST:8786"
    dask worker tcp://HOST:8786 --nworkers 2 --nthreads 1   # on each machine

A scheduler that does not answer within ``timeout`` seconds, or has no
worker, is a :class:`wtmrc.exceptions.ClusterUnavailable`.
"""

from __future__ import annotations

import contextlib
import logging
import os
from dataclasses import dataclass, field

from wtmrc import _version
from wtmrc.exceptions import ClusterUnavailable, WorkerDied

__all__ = ["Cluster", "open_cluster", "CONNECT_TIMEOUT"]

#: Seconds to wait for an existing scheduler (and one of its workers) before giving up.
CONNECT_TIMEOUT = 5.0

#: Loggers of dask that would otherwise print to the campaign's stderr.
_LOGGERS = ("distributed", "dask", "tornado")
#: Above CRITICAL: dask logs a stopped campaign's closed connections as CRITICAL.
_SILENT = logging.CRITICAL + 10


def _worker_version() -> str:  # runs on the workers (which import this module to run it)
    return _version.__version__


@dataclass
class Cluster:
    """A connected ``distributed.Client`` and its workers.

    Attributes
    ----------
    client : distributed.Client
    n_workers : int
        Workers when the campaign started.
    local : bool
        ``True`` for the cluster :func:`open_cluster` started itself.
    address : str
        The scheduler's address.
    deaths : list of int
        Exit codes of local worker processes that died (negative: killed by
        that signal), in the order they died; filled from dask's event loop.
    """

    client: object
    n_workers: int
    local: bool
    address: str
    deaths: list = field(default_factory=list)
    _cluster: object = None

    def stop_now(self) -> None:
        """Stop the work at once (Ctrl-C, an error): kill the local worker processes, drop the rest."""
        if self.local and self._cluster is not None:
            for nanny in list(self._cluster.workers.values()):
                proc = getattr(getattr(nanny, "process", None), "process", None)
                if proc is not None and proc.is_alive():
                    with contextlib.suppress(OSError, ValueError):
                        proc.kill()  # the worker processes this cluster started (SIGKILL)
        else:
            with contextlib.suppress(Exception):
                self.client.cancel(list(self.client.futures.values()), force=True)


def _nanny_class(deaths: list):
    """A ``distributed.Nanny`` that records its worker's exit code and does not restart it."""
    from distributed import Nanny

    class _RecordingNanny(Nanny):
        def _on_worker_exit_sync(self, exitcode):
            if exitcode is not None:
                deaths.append(int(exitcode))
            # no restart: a campaign whose worker died stops and says so (WorkerDied); the
            # scheduler notices the closed connection and forgets the worker by itself

    return _RecordingNanny


def silence_logs() -> None:
    """dask's loggers silent for the rest of the process: for the command line, whose stderr is the
    campaign's (connections that close after the campaign, e.g. on Ctrl-C, would otherwise be logged)."""
    import distributed  # noqa: F401  (its import configures its loggers: silence them after it)

    for name in _LOGGERS:
        logging.getLogger(name).setLevel(_SILENT)


@contextlib.contextmanager
def _quiet():
    """dask's loggers silent (restored afterwards): the campaign owns stderr."""
    saved = {name: logging.getLogger(name).level for name in _LOGGERS}
    for name in _LOGGERS:
        logging.getLogger(name).setLevel(_SILENT)
    try:
        yield
    finally:
        for name, level in saved.items():
            logging.getLogger(name).setLevel(level)


@contextlib.contextmanager
def open_cluster(workers: int, address: str | None = None, *, timeout: float | None = None):
    """A :class:`Cluster` for the duration of the ``with`` block.

    Parameters
    ----------
    workers : int
        Worker processes of a local cluster (ignored with ``address``).
    address : str, optional
        An existing scheduler, ``tcp://HOST:PORT`` (checked by
        :func:`wtmrc._validation.check_scheduler_address` beforehand).
    timeout : float, optional
        Seconds to wait for an existing scheduler and one of its workers
        (default :data:`CONNECT_TIMEOUT`).

    Raises
    ------
    wtmrc.exceptions.ClusterUnavailable
        If the scheduler does not answer, has no worker, or its workers lack
        this version of wtmrc.
    wtmrc.exceptions.WorkerDied
        If the local cluster's workers failed to start.
    """

    timeout = CONNECT_TIMEOUT if timeout is None else float(timeout)
    with _quiet():
        import dask
        from distributed import Client, LocalCluster

        deaths: list = []
        if address is None:
            os.environ.setdefault("OMP_NUM_THREADS", "1")  # inherited by the workers
            try:
                with dask.config.set({"distributed.worker.daemon": True, "distributed.admin.tick.limit": "1h"}):
                    local = LocalCluster(
                        n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                        # no dashboard; the scheduler's small HTTP server (health routes, always there)
                        # on a free loopback port rather than 8787, which another cluster may hold
                        dashboard_address=None,
                        scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"},
                        silence_logs=_SILENT, worker_class=_nanny_class(deaths),
                        preload=["wtmrc.study._dask_preload"],
                    )
            except Exception as exc:  # noqa: BLE001 - said in one line
                raise WorkerDied(
                    f"the local Dask cluster failed to start ({type(exc).__name__}: {exc}). Its workers are "
                    "started with the 'spawn' method, which re-imports the main module: in a script, call "
                    "monte_carlo() under `if __name__ == \"__main__\":`, or pass workers=1"
                ) from None
            client = Client(local, set_as_default=False)
            cluster = Cluster(client, workers, True, local.scheduler_address, deaths, local)
        else:
            try:
                client = Client(address, timeout=timeout, set_as_default=False)
            except (OSError, TimeoutError) as exc:
                raise ClusterUnavailable(
                    f"no Dask scheduler answered at {address!r} within {timeout:g} s ({type(exc).__name__}); "
                    "start one with `dask scheduler` and its workers with `dask worker ADDRESS`"
                ) from None
            local = None
            try:
                try:
                    client.wait_for_workers(1, timeout=timeout)
                except (OSError, TimeoutError):
                    raise ClusterUnavailable(
                        f"the Dask scheduler at {address!r} has no worker (waited {timeout:g} s); start some "
                        f"with `dask worker {address}`"
                    ) from None
                versions = client.run(_worker_version)
                bad = {w: v for w, v in versions.items() if v != _version.__version__}
                if bad:
                    w, v = next(iter(bad.items()))
                    raise ClusterUnavailable(
                        f"{len(bad)} of {len(versions)} workers of the Dask scheduler at {address!r} do not "
                        f"have wtmrc {_version.__version__} (e.g. {w}: {v}); install the same wtmrc on every worker"
                    )
            except BaseException:
                client.close()
                raise
            cluster = Cluster(client, len(versions), False, address, deaths)
        try:
            yield cluster
        except BaseException:
            cluster.stop_now()
            raise
        finally:
            with contextlib.suppress(Exception):
                client.close(timeout=2)
            if local is not None:
                with contextlib.suppress(Exception):
                    local.close(timeout=2)
