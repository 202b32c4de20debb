"""Tests of wtmrc.study and of resuming a Monte Carlo campaign (issue 10, item 2).

The interrupt is emulated in-process: ``run_batch`` raises ``KeyboardInterrupt`` at
its third call (``workers=1``), as Ctrl-C would between two runs. The real Ctrl-C
on a process group is tested in ``tests/test_montecarlo.py``.
"""

from __future__ import annotations

import math

import pytest

from wtmrc.study import montecarlo as mc
from wtmrc.exceptions import CampaignInterrupted
from wtmrc.study.runlog import RunRecord
from wtmrc.study.montecarlo import monte_carlo
from wtmrc.study.runlog import LOG_COLUMNS, RunLog, campaign_settings, log_path_for
from wtmrc.plant.turbine import nrel5mw

KW = {"duration": 6.0, "wind_speeds": (14.0,), "controllers": ("pi",), "progress": False, "workers": 1}
SETTINGS = campaign_settings(duration=6.0, t_start=None, dt=0.01, params=nrel5mw())


def _record(seed, diverged=False):
    metrics = {m: (math.nan if diverged else seed + 0.1 + k / 3) for k, m in enumerate(mc.SUMMARY_METRICS)}
    return RunRecord("pi", 14.0, seed, diverged, "simulation diverged: a, b" if diverged else "ok", metrics, 0.5)


def test_log_round_trips_records_bit_for_bit(tmp_path):
    path = tmp_path / "runs.partial"
    with RunLog(path, SETTINGS, resume=False) as log:
        log.append(_record(1))
        log.append(_record(2, diverged=True))
    back = RunLog(path, SETTINGS, resume=True)
    back.close()
    assert back.done[("pi", 14.0, 1)] == _record(1)
    assert back.done[("pi", 14.0, 2)].message == "simulation diverged: a, b"
    assert back.done[("pi", 14.0, 2)].diverged


def test_log_refuses_to_overwrite_or_mix_campaigns(tmp_path):
    path = tmp_path / "runs.partial"
    RunLog(path, SETTINGS, resume=False).close()
    with pytest.raises(ValueError, match="holds the finished runs of an interrupted campaign: add --resume"):
        RunLog(path, SETTINGS, resume=False)
    other = dict(SETTINGS, duration=100.0)
    with pytest.raises(ValueError, match=r"other settings .*'duration': \(6.0, 100.0\)"):
        RunLog(path, other, resume=True)
    (tmp_path / "x.csv").write_text("controller,wind_speed\n")
    with pytest.raises(ValueError, match="is not a wtmrc Monte Carlo run log"):
        RunLog(tmp_path / "x.csv", SETTINGS, resume=True)


def test_a_line_cut_by_a_crash_is_run_again(tmp_path):
    path = tmp_path / "runs.partial"
    with RunLog(path, SETTINGS, resume=False) as log:
        log.append(_record(1))
        log.append(_record(2))
    text = path.read_text()
    path.write_text(text[: len(text) - 7])  # the last line lost its end
    back = RunLog(path, SETTINGS, resume=True)
    back.close()
    assert set(back.done) == {("pi", 14.0, 1)}


def test_log_path_next_to_the_output():
    assert str(log_path_for("out/mc.csv")) == "out/mc.csv.partial"
    assert str(log_path_for("mc.csv", "runs.csv")) == "runs.csv.partial"
    assert LOG_COLUMNS[:3] == ("controller", "wind_speed", "seed")


def test_interrupted_campaign_keeps_its_runs_and_resumes_without_redoing_them(tmp_path, monkeypatch):
    full = monte_carlo(4, **KW)
    path = tmp_path / "mc.csv.partial"
    real = mc.run_batch
    calls = []

    def interrupting(runs, **kwargs):
        calls.extend(r[2:4] for r in runs)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(runs, **kwargs)

    monkeypatch.setattr(mc, "run_batch", interrupting)
    with pytest.raises(CampaignInterrupted, match=r"interrupted: 2 of 4 runs finished, kept in .*mc.csv.partial") as info:
        monte_carlo(4, log_path=path, **KW)
    assert (info.value.finished, info.value.total) == (2, 4)
    assert len(path.read_text().splitlines()) == 2 + 2  # settings, header, two runs
    calls.clear()
    monkeypatch.setattr(mc, "run_batch", lambda runs, **k: (calls.extend(r[2:4] for r in runs), real(runs, **k))[1])
    resumed = monte_carlo(4, log_path=path, resume=True, **KW)
    assert calls == [(14.0, 3), (14.0, 4)]  # only the missing runs
    assert resumed.summary_csv() == full.summary_csv()
    assert resumed.runs_csv() == full.runs_csv()
