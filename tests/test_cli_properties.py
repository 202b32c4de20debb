"""Property-based tests (hypothesis) of the command line's argument handling and of the wind-file reader.

Issue 10: with random malformed inputs the command line never shows a traceback
(every outcome is an exit status 0, 1, 2 or argparse's 2, with at most a one-line
message), and valid inputs are never refused.

To keep the malformed-input search cheap, the expensive leaves are replaced by
fakes *after* all checking: a Monte Carlo "run" returns fixed metrics at once
(``wtmrc.study.montecarlo._execute``), and a simulation is cut to 0.2 s
(``wtmrc.study.scenarios.simulate`` called with a shorter duration). The valid-input
properties run the real code on short runs.
"""

from __future__ import annotations

import contextlib
import functools
import io
import math
import os
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from wtmrc.study import montecarlo as mc
from wtmrc.study import scenarios as sc
from wtmrc.cli import main
from wtmrc.plant.wind import WindSeries

# the fixture only installs fakes that hold for every example: not resetting it between examples is intended.
# derandomize, no database: every run tries the same examples (a CI run does not depend on an earlier one's luck)
SETTINGS = settings(max_examples=60, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])


def _call(argv) -> tuple[int, str]:
    """Run the command line; return (exit status, stderr). Any exception other than SystemExit fails the test."""
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            status = main(argv)
        except SystemExit as exc:  # argparse usage errors
            status = exc.code if isinstance(exc.code, int) else 2
    return status, err.getvalue()


def _assert_clean(status, err):
    assert status in (0, 1, 2), (status, err)
    assert "Traceback" not in err and "internal error" not in err, err
    lines = [line for line in err.splitlines() if line.strip() and not line.startswith("usage:")
             and not line.startswith(" ")]
    assert len(lines) <= 1, err  # one message line (argparse adds its usage lines)


# ------------------------------------------------------------------ token strategies
NUMBERS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=64).map(repr),
    st.integers(min_value=-10**12, max_value=10**12).map(str),
    st.sampled_from(["0", "-0", "1e9", "1e-9", "nan", "inf", "-inf", "1e400", "0x10", "1_000", "", " ", "12,5"]),
)
TEXT = st.text(alphabet=st.characters(blacklist_categories=("Cs",), blacklist_characters="\x00"), max_size=12)
VALUE = st.one_of(NUMBERS, TEXT)

SIMULATE_OPTIONS = ["--wind", "--seed", "--duration", "--dt", "--output-dt", "--coordinates", "--wind-file"]
MC_OPTIONS = ["--seeds", "--wind", "--controllers", "--duration", "--t-start", "--workers", "--scheduler"]


@pytest.fixture
def fast_leaves(monkeypatch):
    real_simulate = sc.simulate

    @functools.wraps(real_simulate)
    def short_simulate(controller, wind, *, duration=None, **kwargs):
        return real_simulate(controller, wind, duration=min(duration, 0.2) if duration else 0.2, **kwargs)

    def fake_execute(pending, specs, options, workers, on_result, scheduler=None, executor=None):
        for i, (name, v, seed) in pending:
            metrics = {m: float(seed) for m in mc.SUMMARY_METRICS}
            on_result(i, mc.RunRecord(name, v, seed, False, "ok", metrics, 0.0))
        return workers

    monkeypatch.setattr(sc, "simulate", short_simulate)
    monkeypatch.setattr(mc, "_execute", fake_execute)


# ------------------------------------------------------------------ malformed input: never a traceback
@SETTINGS
@given(scenario=st.one_of(st.sampled_from(list(sc.SCENARIOS)), TEXT),
       options=st.lists(st.tuples(st.sampled_from(SIMULATE_OPTIONS), VALUE), max_size=4),
       out=st.sampled_from(["o.csv", "", "nodir/o.csv", ".", "o.csv/x"]))
def test_simulate_never_shows_a_traceback(fast_leaves, scenario, options, out):
    with tempfile.TemporaryDirectory() as d:
        argv = ["simulate", scenario]
        for name, value in options:
            argv += [name, value]
        _assert_clean(*_call(argv + ["--out", os.path.join(d, out) if out else ""]))


@SETTINGS
@given(options=st.lists(st.tuples(st.sampled_from(MC_OPTIONS), VALUE), max_size=4),
       flags=st.lists(st.sampled_from(["--resume", "--strict"]), max_size=2, unique=True))
def test_montecarlo_never_shows_a_traceback(fast_leaves, options, flags):
    with tempfile.TemporaryDirectory() as d:
        argv = ["montecarlo", "--no-progress", "--csv", os.path.join(d, "mc.csv"), *flags]
        for name, value in options:
            argv += [name, value]
        _assert_clean(*_call(argv))


@SETTINGS
@given(command=st.sampled_from(["operating-points", "baseline"]),
       options=st.lists(st.tuples(st.sampled_from(["--wind", "--table", "--zeta", "--omega-n"]), VALUE),
                        max_size=3))
def test_table_commands_never_show_a_traceback(command, options):
    argv = [command, "--json"]
    for name, value in options:
        if command == "operating-points" and name in ("--zeta", "--omega-n"):
            continue
        argv += [name, value]
    _assert_clean(*_call(argv))


# ------------------------------------------------------------------ valid input: never refused
@settings(max_examples=12, deadline=None, derandomize=True, database=None)
@given(scenario=st.sampled_from(["turbulent", "frt"]),
       wind=st.floats(12.0, 25.0),
       duration=st.floats(2.3, 4.0),
       dt=st.sampled_from([0.005, 0.01, 0.02]),
       every=st.integers(1, 4),
       seed=st.integers(0, 2**31))
def test_valid_simulate_arguments_are_accepted(scenario, wind, duration, dt, every, seed):
    with tempfile.TemporaryDirectory() as d:
        argv = ["simulate", scenario, "--wind", repr(wind), "--duration", repr(duration), "--dt", repr(dt),
                "--output-dt", repr(dt * every), "--out", os.path.join(d, "o.csv")]
        if scenario == "turbulent":
            argv += ["--seed", str(seed)]
        status, err = _call(argv)
        assert status in (0, 1), err  # 1: the run diverged, reported, CSV written
        assert Path(d, "o.csv").exists()


@settings(max_examples=10, deadline=None, derandomize=True, database=None)
@given(seeds=st.integers(1, 2),
       winds=st.lists(st.floats(12.0, 25.0), min_size=1, max_size=2, unique=True),
       controllers=st.lists(st.sampled_from(["pi", "pi-cp", "pi-fl"]), min_size=1, max_size=2, unique=True),
       duration=st.floats(1.0, 3.0))
def test_valid_montecarlo_arguments_are_accepted(seeds, winds, controllers, duration):
    with tempfile.TemporaryDirectory() as d:
        argv = ["montecarlo", "--seeds", str(seeds), "--wind", *map(repr, winds), "--controllers", *controllers,
                "--duration", repr(duration), "--workers", "1", "--no-progress",
                "--csv", os.path.join(d, "mc.csv"), "--runs-csv", os.path.join(d, "runs.csv")]
        status, err = _call(argv)
        assert status == 0, err
        assert Path(d, "mc.csv").exists() and Path(d, "runs.csv").exists()


# ------------------------------------------------------------------ the wind-file reader
@SETTINGS
@given(data=st.one_of(st.binary(max_size=300),
                      st.lists(st.lists(st.one_of(NUMBERS, TEXT, st.sampled_from(["time", "wind_speed", "#"])),
                                        max_size=4), max_size=6)
                      .map(lambda rows: "\n".join(",".join(r) for r in rows).encode("utf-8"))))
def test_wind_reader_refuses_malformed_files_with_a_value_error_only(data):
    with tempfile.TemporaryDirectory() as d:
        path = Path(d, "w.csv")
        path.write_bytes(data)
        try:
            series = WindSeries.from_csv(path)
        except ValueError as exc:
            assert "w.csv" in str(exc)  # every message names the file
        else:
            assert len(series) >= 2 and np.all(series.wind_speed > 0) and np.all(np.diff(series.time) > 0)


@SETTINGS
@given(steps=st.lists(st.floats(1e-3, 100.0), min_size=1, max_size=30),
       start=st.floats(-1e3, 1e3),
       speeds=st.lists(st.floats(1e-3, 80.0), min_size=31, max_size=31),
       swap=st.booleans(), extra=st.booleans(), bom=st.booleans(), crlf=st.booleans(),
       comment=st.booleans(), pad=st.sampled_from(["", " ", "  "]))
def test_wind_reader_accepts_every_valid_file(steps, start, speeds, swap, extra, bom, crlf, comment, pad):
    t = start + np.concatenate([[0.0], np.cumsum(steps)])
    assume(np.all(np.diff(t) > 0))
    v = np.array(speeds[: t.size])
    cols = ["wind_speed", "time"] if swap else ["time", "wind_speed"]
    if extra:
        cols.append("direction")
    lines = (["# name: mast 1", "# logged"] if comment else []) + [",".join(pad + c + pad for c in cols)]
    for ti, vi in zip(t.tolist(), v.tolist()):
        row = {"time": repr(ti), "wind_speed": repr(vi), "direction": "270"}
        lines.append(",".join(pad + row[c] + pad for c in cols))
        if comment:
            lines.append("")
    text = ("\r\n" if crlf else "\n").join(lines) + "\n"
    with tempfile.TemporaryDirectory() as d:
        path = Path(d, "w.csv")
        path.write_bytes(("\ufeff" if bom else "").encode("utf-8") + text.encode("utf-8"))
        series = WindSeries.from_csv(path)
    np.testing.assert_array_equal(series.time, t)
    np.testing.assert_array_equal(series.wind_speed, v)
    assert series.name == ("mast 1" if comment else None)
    assert all(math.isfinite(x) for x in series.time)
