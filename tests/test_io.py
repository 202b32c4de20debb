"""Tests of wtmrc._io: output paths checked before work, atomic writes (issue 10, items 3 and 4).

How read-only and full targets are tested: the tests run as root here, for whom
``chmod`` does not make a folder read-only and ``os.access`` says yes to almost
everything. So a read-only folder is emulated by a monkeypatched
``os.access`` (the check a normal user meets) and by a folder under ``/proc``
(where even root cannot create a file: the probe-file check); a full disk by a
monkeypatched ``os.fsync`` / file ``write`` raising ``OSError(ENOSPC)``.
"""

from __future__ import annotations

import errno
import os
from pathlib import Path

import pytest

from wtmrc._io import (
    atomic_write,
    check_input_file,
    check_output_dir,
    check_output_paths,
    write_text,
)
from wtmrc.exceptions import OutputError
from wtmrc.cli import main


# ------------------------------------------------------------------ checks before work
def test_output_paths_accepted_and_returned(tmp_path):
    out = check_output_paths(**{"--csv": tmp_path / "a.csv", "--runs-csv": None, "--json": str(tmp_path / "b.json")})
    assert out == {"--csv": tmp_path / "a.csv", "--json": tmp_path / "b.json"}
    assert sorted(p.name for p in tmp_path.iterdir()) == []  # the probe file is gone


@pytest.mark.parametrize(
    "make, match",
    [
        (lambda d: "", "--csv must not be empty"),
        (lambda d: str(d), "--csv must be a file, .* is a folder"),
        (lambda d: str(d / "nodir" / "x.csv"), "--csv: the folder .*nodir' of .* does not exist"),
        (lambda d: str(d / "file.txt" / "x.csv"), "is not a folder"),
        (lambda d: "/dev/null", "--csv must be a regular file, '/dev/null' is a special file"),
    ],
)
def test_bad_output_paths_are_refused(tmp_path, make, match):
    (tmp_path / "file.txt").write_text("x")
    with pytest.raises(ValueError, match=match):
        check_output_paths(**{"--csv": make(tmp_path)})


def test_two_outputs_naming_one_file_are_refused(tmp_path):
    with pytest.raises(ValueError, match="--runs-csv and --csv name the same file"):
        check_output_paths(**{"--csv": tmp_path / "x.csv", "--runs-csv": str(tmp_path / "." / "x.csv")})


def test_read_only_folder_via_os_access(tmp_path, monkeypatch):
    real = os.access
    monkeypatch.setattr(os, "access", lambda p, mode: False if Path(p) == tmp_path else real(p, mode))
    with pytest.raises(ValueError, match="--csv: the folder .* is not writable"):
        check_output_paths(**{"--csv": tmp_path / "x.csv"})
    with pytest.raises(ValueError, match="--out: the folder .* is not writable"):
        check_output_dir("--out", tmp_path)


@pytest.mark.skipif(not Path("/proc/self").is_dir(), reason="needs /proc")
def test_read_only_folder_even_for_root_via_proc():
    # os.access says yes to root; the probe file does not
    with pytest.raises(ValueError, match="cannot write into the folder '/proc'"):
        check_output_paths(**{"--csv": "/proc/x.csv"})
    with pytest.raises(ValueError, match="cannot create the folder '/proc/wtmrc-figures'"):
        check_output_dir("--out", "/proc/wtmrc-figures")


def test_input_file_checks(tmp_path):
    with pytest.raises(ValueError, match="--table: cannot read the table .* it does not exist"):
        check_input_file("--table", tmp_path / "none.txt", what="the table")
    with pytest.raises(ValueError, match="--table: cannot read the table .* it is a folder"):
        check_input_file("--table", tmp_path, what="the table")


# ------------------------------------------------------------------ atomic writes
def test_atomic_write_replaces_only_when_complete(tmp_path, monkeypatch):
    target = tmp_path / "out.csv"
    target.write_text("old complete file\n")

    def full_disk(fd):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(os, "fsync", full_disk)
    with pytest.raises(OutputError, match="cannot write .*out.csv.*No space left on device"):
        write_text(target, "new " * 1000)
    assert target.read_text() == "old complete file\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.csv"]  # no temporary file left


def test_atomic_write_keeps_old_file_when_the_writer_fails(tmp_path):
    target = tmp_path / "fig.png"
    target.write_bytes(b"old")
    with pytest.raises(RuntimeError):
        with atomic_write(target, "wb") as fh:
            fh.write(b"half")
            raise RuntimeError("drawing failed")
    assert target.read_bytes() == b"old" and len(list(tmp_path.iterdir())) == 1
    with atomic_write(target, "wb") as fh:
        fh.write(b"new")
    assert target.read_bytes() == b"new"
    assert oct(target.stat().st_mode & 0o777) != oct(0o600)  # not mkstemp's private mode


def test_cli_disk_full_is_one_line_and_keeps_the_old_csv(tmp_path, monkeypatch, capsys):
    out = tmp_path / "o.csv"
    out.write_text("previous run\n")
    real = os.fsync

    def fsync(fd):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(os, "fsync", fsync)
    status = main(["simulate", "frt", "--duration", "3", "--out", str(out)])
    monkeypatch.setattr(os, "fsync", real)
    err = capsys.readouterr().err
    # besides the error, stderr may hold the cold-start lines the command documents (designing the
    # controller when this process has not yet; compiling the kernel on a fresh install)
    progress = ("designing the controller", "compiling the simulation kernel")
    errors = [line for line in err.splitlines() if not any(p in line for p in progress)]
    assert status == 1 and len(errors) == 1 and "No space left on device" in errors[0] and "o.csv" in errors[0]
    assert err.endswith("\n") and err.count("\n") == len(err.splitlines())
    assert out.read_text() == "previous run\n"


@pytest.mark.parametrize(
    "argv, match",
    [
        (["simulate", "frt", "--out", "nodir/x.csv"], "--out: the folder 'nodir'"),
        (["design", "--json", "nodir/d.json"], "--json: the folder 'nodir'"),
        (["figures", "--out", ""], "--out must not be empty"),
        (["montecarlo", "--seeds", "20", "--csv", "nodir/x.csv"], "--csv: the folder 'nodir'"),
        (["montecarlo", "--seeds", "2", "--csv", "a.csv", "--runs-csv", "nodir/r.csv"], "--runs-csv: the folder"),
        (["montecarlo", "--seeds", "2", "--csv", "same.csv", "--runs-csv", "same.csv"], "name the same file"),
        (["operating-points", "--table", "missing.txt"], "--table: cannot read the table"),
        (["baseline", "--table", "."], "--table: cannot read the table '.': it is a folder"),
    ],
)
def test_cli_checks_outputs_before_any_work(argv, match, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    import time

    t0 = time.perf_counter()
    assert main(argv) == 2
    assert time.perf_counter() - t0 < 3.0  # before the synthesis / simulations
    err = capsys.readouterr().err
    assert err.startswith("wtmrc: error: ") and match in err and err.count("\n") == 1
    assert list(tmp_path.iterdir()) == []  # nothing written, not even the summary


def test_figures_into_proc_is_refused_before_drawing(capsys):
    if not Path("/proc/self").is_dir():
        pytest.skip("needs /proc")
    assert main(["figures", "--out", "/proc/wtmrc-figs", "--only", "turbine"]) == 2
    assert "cannot create the folder '/proc/wtmrc-figs'" in capsys.readouterr().err
