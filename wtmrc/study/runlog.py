"""The run log of a Monte Carlo campaign: finished runs written as they finish, and resumed.

A campaign (:func:`wtmrc.study.monte_carlo`) appends every finished run
to a :class:`RunLog`, one CSV line per run, flushed and ``fsync``-ed, so that
an interrupted campaign (Ctrl-C, a killed worker, a power cut) keeps every
run it finished. Started again with ``resume=True`` it reads the log back and
runs only what is missing; the result is the same as that of an uninterrupted
campaign (a run is a pure function of its controller, wind speed and seed).
This module knows nothing about how the runs are executed (processes, a
cluster): the executor only calls :meth:`RunLog.append`.

File format
-----------
Line 1 is ``# wtmrc montecarlo run log <json>`` with the campaign settings
that change a run's result (``duration``, ``t_start``, ``dt``, a hash of the
turbine parameters and, for a campaign given a turbine, of its file and table):
resuming with other settings is refused. Line 2 is the
header :data:`LOG_COLUMNS`, then one row per finished run in the order they
finished; numbers in Python's shortest round-trip form (``repr``), so the
metrics read back are bit-identical. A last line cut short by a crash is
ignored (that run is simply run again).

The command line (``wtmrc montecarlo``) keeps the log next to its output,
``<--runs-csv or --csv>.partial``, and removes it once the summary (and the
runs CSV) are written.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

__all__ = [
    "LOG_COLUMNS",
    "RunLog",
    "campaign_settings",
    "settings_difference",
    "log_path_for",
    "RunRecord",
    "SUMMARY_METRICS",
    "METRIC_DISPLAY",
]

_MAGIC = "# wtmrc montecarlo run log "


def _metrics():

    return SUMMARY_METRICS


#: Columns of the log, after the settings line.
LOG_COLUMNS = ("controller", "wind_speed", "seed", "diverged", "message", "wall_time")


def log_path_for(csv_path, runs_csv_path=None) -> Path:
    """Where the command line keeps the run log: ``<runs CSV or summary CSV>.partial``."""
    target = Path(runs_csv_path if runs_csv_path else csv_path)
    return target.with_name(target.name + ".partial")


def campaign_settings(*, duration: float, t_start, dt: float, params) -> dict:
    """The settings a logged run must share with the campaign to be reused."""
    digest = hashlib.sha256(repr(params).encode("utf-8")).hexdigest()[:16]
    return {"duration": float(duration), "t_start": None if t_start is None else float(t_start),
            "dt": float(dt), "params": digest}


def settings_difference(theirs: dict, ours: dict) -> dict:
    """``{key: (theirs, ours)}`` for every key whose value differs between two campaigns' settings (``None``
    where one has no such key), in the order of the keys: what a refusal to resume or to reuse names."""
    return {k: (theirs.get(k), ours.get(k)) for k in sorted(set(theirs) | set(ours)) if theirs.get(k) != ours.get(k)}


def _num(x) -> str:
    return repr(float(x))


class RunLog:
    """Append-only log of finished runs (see the module docstring).

    Parameters
    ----------
    path : str or os.PathLike
        The log file.
    settings : dict
        :func:`campaign_settings` of this campaign.
    resume : bool
        ``True``: read the runs already in ``path`` (if it exists) and append
        to it. ``False``: start a new log; an existing one is refused (it holds
        the runs of an interrupted campaign: resume it, or delete it).

    Attributes
    ----------
    done : dict
        ``{(controller, wind_speed, seed): RunRecord}`` read from the log.

    Raises
    ------
    ValueError
        For an existing log without ``resume``, a log of a campaign with other
        settings, or a file that is not a run log.
    """

    def __init__(self, path, settings: dict, *, resume: bool):
        self.path = Path(path)
        self.settings = dict(settings)
        self.done: dict = {}
        self._fh = None
        exists = self.path.exists()
        if exists and not resume:
            raise ValueError(
                f"{str(self.path)!r} holds the finished runs of an interrupted campaign: add --resume to "
                "continue it, or delete the file to start again"
            )
        if exists:
            self.done = self._read()
            self._fh = open(self.path, "a", encoding="utf-8", newline="")
        else:
            self._fh = open(self.path, "w", encoding="utf-8", newline="")
            self._fh.write(_MAGIC + json.dumps(self.settings, sort_keys=True) + "\n")
            self._fh.write(",".join(LOG_COLUMNS + _metrics()) + "\n")
            self._sync()

    # -- reading ------------------------------------------------------------------------
    def _read(self) -> dict:

        text = self.path.read_text(encoding="utf-8", errors="replace")
        lines = text.splitlines(keepends=True)
        name = str(self.path)
        if not lines or not lines[0].startswith(_MAGIC):
            raise ValueError(f"{name!r} is not a wtmrc Monte Carlo run log (its first line is not {_MAGIC.strip()!r})")
        try:
            settings = json.loads(lines[0][len(_MAGIC):])
        except json.JSONDecodeError:
            raise ValueError(f"{name!r}: the settings line of the run log is damaged") from None
        if settings != self.settings:
            diff = settings_difference(settings, self.settings)
            raise ValueError(
                f"{name!r} was written by a campaign with other settings (logged, now): {diff}; "
                "resume with the same settings, or delete the file"
            )
        cols = LOG_COLUMNS + _metrics()
        if len(lines) < 2 or lines[1].strip() != ",".join(cols):
            raise ValueError(f"{name!r}: the header of the run log does not match this version of wtmrc")
        body = lines[2:]
        if body and not body[-1].endswith("\n"):
            body = body[:-1]  # the line being written when the campaign stopped
        done = {}
        for row in csv.reader(io.StringIO("".join(body))):
            if len(row) != len(cols):
                continue  # a damaged line: that run is run again
            try:
                rec = dict(zip(cols, row))
                metrics = {m: float(rec[m]) for m in _metrics()}
                record = RunRecord(rec["controller"], float(rec["wind_speed"]), int(rec["seed"]),
                                   rec["diverged"] == "1", rec["message"], metrics, float(rec["wall_time"]))
            except ValueError:
                continue
            done[(record.controller, record.wind_speed, record.seed)] = record
        return done

    # -- writing ------------------------------------------------------------------------
    def _sync(self) -> None:
        self._fh.flush()
        os.fsync(self._fh.fileno())

    def append(self, record) -> None:
        """Write one finished run and force it to disk."""
        buf = io.StringIO()
        wall = record.wall_time if math.isfinite(record.wall_time) else math.nan
        csv.writer(buf, lineterminator="\n").writerow(
            [record.controller, _num(record.wind_speed), str(int(record.seed)), "1" if record.diverged else "0",
             record.message, _num(wall)] + [_num(record.metrics.get(m, math.nan)) for m in _metrics()]
        )
        self._fh.write(buf.getvalue())
        self._sync()
        self.done[(record.controller, record.wind_speed, record.seed)] = record

    def close(self) -> None:
        """Close the file (the log stays on disk)."""
        if self._fh is not None and not self._fh.closed:
            self._fh.close()

    def remove(self) -> None:
        """Close and delete the log (the campaign's outputs are written)."""
        self.close()
        try:
            self.path.unlink()
        except FileNotFoundError:
            pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False




#: Metrics summarised (keys of :meth:`wtmrc.study.RunMetrics.to_dict`), in table order.
SUMMARY_METRICS = (
    "rotor_speed_rms_error",
    "max_overspeed",
    "max_overspeed_relative",
    "generator_torque_rms_error",
    "torque_settling_time_mean",
    "electrical_power_std",
    "pitch_travel_deg",
    "peak_pitch_rate_deg_s",
    "shaft_torque_std",
    "shaft_torque_del",
)


@dataclass(frozen=True)
class RunRecord:
    """One run: its task, whether it diverged, and its metrics (NaN when it diverged).

    ``wall_time`` (s) is measured and not part of any table (it varies).
    """

    controller: str
    wind_speed: float
    seed: int
    diverged: bool
    message: str
    metrics: dict = field(default_factory=dict)
    wall_time: float = math.nan


#: How the book and the printed tables show each metric, as (label, factor from SI, unit).
METRIC_DISPLAY = {
    "rotor_speed_rms_error": ("rotor-speed RMS error", 60.0 / (2.0 * math.pi), "rpm"),
    "max_overspeed": ("max. overspeed", 60.0 / (2.0 * math.pi), "rpm"),
    "max_overspeed_relative": ("max. overspeed", 100.0, "%"),
    "generator_torque_rms_error": ("torque-tracking RMS error", 1e-3, "kN m"),
    "torque_settling_time_mean": ("torque settling time (2 %)", 1.0, "s"),
    "electrical_power_std": ("electrical power std", 1e-3, "kW"),
    "pitch_travel_deg": ("pitch travel", 1.0, "deg"),
    "peak_pitch_rate_deg_s": ("peak pitch rate", 1.0, "deg/s"),
    "shaft_torque_std": ("shaft-torque std", 1e-3, "kN m"),
    "shaft_torque_del": ("shaft-torque DEL (m = 4, 1 Hz)", 1e-3, "kN m"),
}
