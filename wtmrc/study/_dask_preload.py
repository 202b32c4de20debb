"""Preload of the local Dask workers (:mod:`wtmrc.study`): they ignore SIGINT.

A terminal's Ctrl-C reaches the whole process group; only the campaign's
parent process handles it (it stops the workers), so that a worker never
prints a ``KeyboardInterrupt`` traceback. ``distributed`` calls
:func:`dask_setup` in each worker process when the worker starts.
"""

from __future__ import annotations

import signal
import threading


def dask_setup(worker=None) -> None:  # pragma: no cover - runs in the worker processes
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)
