"""Tests of wtmrc.study.registry: every name builds, unknown names are refused, the CLI lists the registry."""

from __future__ import annotations

import threading
import time

import pytest

from wtmrc.control.discon import DisconController
from wtmrc.control.mrc_controller import MRCPDCController
from wtmrc.control.pi import PIBaseline
from wtmrc.plant.turbines import load_turbine
from wtmrc.study import registry


@pytest.mark.parametrize("name", registry.names())
def test_every_name_builds(name):
    entry = registry.CONTROLLERS[name]
    assert entry.name == name and entry.description
    ctrl = registry.build(name)
    if entry.kind == "mrc":
        assert isinstance(ctrl, MRCPDCController)
        gains = registry.gains(name)
        assert gains.name == name and gains.verified and gains.formulation == entry.formulation
        assert registry.gains(name) is gains  # once per process
    elif entry.kind == "discon":
        assert isinstance(ctrl, DisconController) and ctrl.infile == load_turbine("nrel5mw").discon
    else:
        assert isinstance(ctrl, PIBaseline)


def test_names_order_and_kinds():
    assert registry.DEFAULT_CONTROLLER == "mrc-2dof"
    assert registry.names() == registry.names("mrc") + registry.names("pi") + registry.names("discon")
    assert registry.names("discon") == ("rosco",)
    assert registry.names("mrc") == ("mrc-2dof", "mrc-2dof-no-derating", "mrc-2dof-pl", "mrc-tracking-error",
                                     "mrc-block-diagonal", "mrc-envelope")
    assert [n for n in registry.names() if registry.is_envelope(n)] == ["mrc-envelope"]
    assert registry.names("pi") == ("pi", "pi-cp", "pi-fl", "pi-rosco", "pi-rosco-exact")


def test_unknown_names_are_refused():
    with pytest.raises(ValueError, match=r"unknown controller 'lqr'; known controllers: mrc-2dof, "):
        registry.check_controller_name("lqr")
    with pytest.raises(ValueError, match=r"unknown controller 'pi'; known controllers: mrc-2dof, .*mrc-block-diagonal, mrc-envelope$"):
        registry.check_controller_name("pi", "mrc")
    with pytest.raises(ValueError, match=r"unknown baseline 'mrc-2dof'; known baselines: pi, pi-cp"):
        registry.pi("mrc-2dof")
    with pytest.raises(ValueError, match="unknown controller 'lqr'"):
        registry.build("lqr")
    with pytest.raises(ValueError, match="controller must be None, a controller name.*int has no method"):
        registry.resolve(3)
    with pytest.raises(ValueError, match="kind must be one of mrc, pi, discon, got 'lqr'"):
        registry.ControllerEntry("x", "lqr", "")
    with pytest.raises(ValueError, match="an MRC entry needs a formulation"):
        registry.ControllerEntry("x", "mrc", "")


def _option_help(command: str, option: str) -> str:
    import argparse
    import importlib

    parser = argparse.ArgumentParser()
    importlib.import_module(f"wtmrc.commands.{command}").add_arguments(parser)
    [action] = [a for a in parser._actions if option in a.option_strings]
    return action.help


def test_the_cli_lists_the_registrys_names(capsys, tmp_path):
    from wtmrc.cli import main

    for command, option, listed in (("simulate", "--controller", registry.names()),
                                    ("montecarlo", "--controllers", registry.names()),
                                    ("design", "--controller", registry.names("mrc"))):
        assert ", ".join(listed) in _option_help(command, option)
    assert main(["simulate", "turbulent", "--controller", "lqr", "--out", str(tmp_path / "s.csv")]) == 2
    err = capsys.readouterr().err
    assert "unknown controller 'lqr'; known controllers: " + ", ".join(registry.names()) in err
    assert main(["design", "--controller", "pi"]) == 2
    assert "unknown controller 'pi'; known controllers: " + ", ".join(registry.names("mrc")) in capsys.readouterr().err


def test_entries_and_scenario_options_check_their_types():
    from wtmrc.study.scenarios import ScenarioOptions

    with pytest.raises(TypeError, match="options must be a dict, got tuple"):
        registry.ControllerEntry("x", "pi", "", options=())
    with pytest.raises(TypeError, match="options must be a dict of keyword arguments, got list"):
        ScenarioOptions("frt", options=[])
    with pytest.raises(ValueError, match="unknown scenario 'storm'; choose one of turbulent, gust"):
        ScenarioOptions("storm")


def test_two_threads_asking_for_a_turbines_controller_design_it_once(monkeypatch):
    """The second thread waits for the first's design instead of solving the same one beside it."""
    calls = []

    def slow_mrc(name, *, turbine=None):
        calls.append(name)
        time.sleep(0.2)   # long enough for the other thread to ask meanwhile
        return object()

    monkeypatch.setattr(registry, "mrc", slow_mrc)
    monkeypatch.setattr(registry, "_TURBINE_GAINS", {})
    got = []
    threads = [threading.Thread(target=lambda: got.append(registry.gains("mrc-2dof", "nrel5mw"))) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert calls == ["mrc-2dof"] and len(got) == 2 and got[0] is got[1]
