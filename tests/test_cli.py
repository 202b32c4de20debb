"""Tests of the wtmrc command line (wtmrc.cli): version, usage errors, error reporting."""

from __future__ import annotations

import argparse
import importlib
import subprocess
import sys
import types

import pytest

import wtmrc
from wtmrc import cli

FAKE = "wtmrc.commands._fake_for_tests"


@pytest.fixture
def fake_command(monkeypatch):
    """Register a fake command module ``fake`` as the only sub-command."""
    module = types.ModuleType(FAKE, "Fake command used by the tests.\n\nLonger text.")
    module.NAME = "fake"

    def add_arguments(parser: argparse.ArgumentParser) -> None:
        parser.add_argument("--value", type=float, default=1.0)

    def run(args: argparse.Namespace) -> int:
        if args.value < 0:
            raise ValueError(f"value must be >= 0, got {args.value}")
        print(f"value={args.value}")
        return 0

    module.add_arguments = add_arguments
    module.run = run
    monkeypatch.setitem(sys.modules, FAKE, module)
    monkeypatch.setattr(cli, "COMMAND_MODULES", (FAKE.rsplit(".", 1)[1],))
    return module


def test_version(fake_command, capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["--version"])
    assert exc.value.code == 0
    assert capsys.readouterr().out.strip() == f"wtmrc {wtmrc.__version__}"


def test_unknown_command_exits_2(fake_command, capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["no-such-command"])
    assert exc.value.code == 2
    assert "invalid choice" in capsys.readouterr().err


def test_missing_command_exits_2(fake_command, capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main([])
    assert exc.value.code == 2


def test_command_runs_and_returns_status(fake_command, capsys):
    assert cli.main(["fake", "--value", "3"]) == 0
    assert capsys.readouterr().out == "value=3.0\n"


def test_value_error_becomes_message_and_exit_2(fake_command, capsys):
    status = cli.main(["fake", "--value", "-1"])
    captured = capsys.readouterr()
    assert status == 2
    assert captured.err == "wtmrc: error: value must be >= 0, got -1.0\n"
    assert "Traceback" not in captured.err
    assert captured.out == ""


def test_other_exceptions_are_one_line_unless_asked(fake_command, monkeypatch, capsys):
    def boom(args):
        raise RuntimeError("a bug")

    monkeypatch.setattr(fake_command, "run", boom)
    monkeypatch.delenv("WTMRC_TRACEBACK", raising=False)
    assert cli.main(["fake"]) == 1
    err = capsys.readouterr().err
    assert err == "wtmrc: internal error: RuntimeError: a bug (a bug; WTMRC_TRACEBACK=1 shows the traceback)\n"
    monkeypatch.setenv("WTMRC_TRACEBACK", "1")
    with pytest.raises(RuntimeError, match="a bug"):
        cli.main(["fake"])


@pytest.mark.parametrize(
    "exc, status, text",
    [
        (KeyboardInterrupt(), 130, "wtmrc: interrupted\n"),
        (MemoryError(), 1, "wtmrc: error: out of memory; ask for a smaller run\n"),
        (OSError(28, "No space left on device"), 1, "wtmrc: error: No space left on device\n"),
    ],
)
def test_interrupt_memory_and_os_errors_are_one_line(fake_command, monkeypatch, capsys, exc, status, text):
    def boom(args):
        raise exc

    monkeypatch.setattr(fake_command, "run", boom)
    assert cli.main(["fake"]) == status
    assert capsys.readouterr().err == text


def test_command_help_is_module_docstring(fake_command, capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["--help"])
    assert exc.value.code == 0
    assert "Fake command used by the tests." in capsys.readouterr().out


def test_registered_command_modules_fulfil_the_contract():
    names = set()
    for name in cli.COMMAND_MODULES:
        module = importlib.import_module(f"wtmrc.commands.{name}")
        assert isinstance(module.NAME, str) and module.NAME
        assert callable(module.add_arguments)
        assert callable(module.run)
        names.add(module.NAME)
    assert len(names) == len(cli.COMMAND_MODULES)


def test_python_dash_m_version():
    out = subprocess.run(
        [sys.executable, "-m", "wtmrc", "--version"], capture_output=True, text=True, check=False
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == f"wtmrc {wtmrc.__version__}"


def test_import_wtmrc_is_light():
    code = "import sys, wtmrc, wtmrc.cli; print('cvxpy' in sys.modules, 'matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]


def test_unknown_controller_exits_2_and_lists_the_known_ones(tmp_path, capsys):
    from wtmrc.cli import main

    assert main(["simulate", "frt", "--controller", "lqr", "--out", str(tmp_path / "x.csv")]) == 2
    err = capsys.readouterr().err
    assert "unknown controller 'lqr'" in err and "mrc-2dof" in err and "pi" in err
    assert main(["design", "--controller", "pi"]) == 2
    assert "unknown controller 'pi'" in capsys.readouterr().err
    assert main(["montecarlo", "--seeds", "1", "--controllers", "lqr", "--csv", str(tmp_path / "m.csv")]) == 2


def test_help_and_usage_errors_import_no_command_and_no_numerics():
    """``wtmrc --help`` lists the commands from their source: no command module, no numpy, is imported."""
    code = ("import sys\nfrom wtmrc.cli import main\n"
            "for argv in (['--help'], ['no-such-command'], []):\n"
            "    try:\n        main(argv)\n    except SystemExit:\n        pass\n"
            "print(sorted(m for m in sys.modules if m.startswith('wtmrc.commands.') or m.split('.')[0] in "
            "('numpy', 'scipy', 'numba', 'cvxpy', 'matplotlib', 'dask')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip().splitlines()[-1] == "[]"


def test_a_command_imports_only_its_own_module(capsys):
    parser = cli.build_parser(argv=["turbine", "list"])
    commands = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    assert set(commands.choices) == {"operating-points", "simulate", "figures", "design", "baseline", "montecarlo",
                                     "export-discon", "openfast",
                                     "turbine"}
    assert parser.parse_args(["turbine", "list"])._run is importlib.import_module("wtmrc.commands.turbine").run
