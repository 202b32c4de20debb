"""Start-up: what importing the command line and building a turbine pull in (each in a fresh interpreter).

The heavy packages are imported inside the functions that need them, so that
``wtmrc --help`` and a simulation start in well under a second of imports.
"""

import json
import subprocess
import sys

import pytest

#: Never imported by ``import wtmrc.cli``.
HEAVY = ("cvxpy", "matplotlib", "dask", "scipy.interpolate", "scipy.optimize")


def _imported(code: str, prefixes) -> list[str]:
    """The modules among ``prefixes`` (or below them) that ``code`` leaves in ``sys.modules``."""
    probe = (f"{code}\nimport json, sys\nprefixes = {tuple(prefixes)!r}\n"
             "loaded = [m for m in sys.modules if any(m == p or m.startswith(p + '.') for p in prefixes)]\n"
             "print(json.dumps(sorted(loaded)))")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def test_importing_the_command_line_pulls_in_no_heavy_package():
    assert _imported("import wtmrc.cli", HEAVY) == []


@pytest.mark.parametrize("build", [
    "from wtmrc.plant.turbine import Aerodynamics, nrel5mw\naero = Aerodynamics(nrel5mw())",
    "from wtmrc.plant.turbines import load_turbine\naero = load_turbine('nrel5mw').aero()",
], ids=["Aerodynamics(nrel5mw())", "the turbine file"])
def test_the_turbines_aerodynamics_need_no_scipy_interpolate_or_optimize(build):
    code = (f"{build}\n"
            "from wtmrc.plant.turbine import operating_point, steady_state, power_curve\n"
            "from wtmrc.plant.cq_table import cq_table_of\n"
            "aero.rotor_torque_partials(16.0, 1.2671, 0.2)\n"
            "steady_state(aero, 16.0)\n"
            "operating_point(aero, 20.0)\n"
            "power_curve(aero, [5.0, 10.0, 15.0])\n"
            "cq_table_of(aero)(7.0, 0.05)")
    assert _imported(code, ("scipy.interpolate", "scipy.optimize")) == []
