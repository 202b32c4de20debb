"""Write the NREL 5 MW's rotor-performance table over a wider tip-speed ratio, computed with CCBlade.

The shipped table ``wtmrc/data/Cp_Ct_Cq.NREL5MW.txt`` (ROSCO's) ends at a tip-speed ratio of 14.5. At the
minimum rotor speed (6.9 rpm) that is a wind of 3.14 m/s, above the turbine's cut-in (3 m/s): in the lulls of
a turbulent wind at 6 m/s the rotor leaves the table and a run ends. This script computes the same kind of
table over tip-speed ratios 0.5 to 24.5 (step 0.5) and pitch -5 to 30 deg (step 1) by the route ROSCO's own
tables come from: ROSCO's toolbox reads the NREL 5 MW OpenFAST model that the ``rosco`` wheel ships
(``Examples/Test_Cases/NREL-5MW``: the AeroDyn blade and airfoil polars) and runs WISDEM's CCBlade on it
(``rosco.toolbox.turbine.Turbine.load_from_fast(..., rot_source="cc-blade")``), rigid rotor at 11.4 m/s.

It runs in an environment of its own, not in wtmrc's (WISDEM is large and wtmrc does not need it)::

    python3 -m venv /tmp/ccblade-venv
    /tmp/ccblade-venv/bin/pip install --no-deps -r tools/ccblade-requirements.txt
    /tmp/ccblade-venv/bin/python tools/ccblade_table.py wtmrc/data/Cp_Ct_Cq.NREL5MW.CCBlade.txt

WISDEM's package ``__init__`` imports the whole WISDEM (OpenMDAO and more); this script loads only its
``ccblade`` subpackage, which needs numpy and its compiled BEM solver. The file is written in ROSCO's
text format (``wtmrc.plant.RotorPerformance.from_file`` reads it) with six decimals and a fixed header,
so that a second run writes the same bytes.
"""

from __future__ import annotations

import site
import sys
import types
from pathlib import Path

import numpy as np

#: What the toolbox needs of a turbine besides the OpenFAST model; only ``v_rated`` (the wind of the
#: rotor-performance runs) reaches the table, the rest is read by the toolbox's constructor.
TURBINE_PARAMETERS = {
    "rotor_inertia": 38759227.0, "rated_rotor_speed": 1.2671090369478832, "v_min": 3.0, "v_rated": 11.4,
    "v_max": 25.0, "max_pitch_rate": 0.1745, "max_torque_rate": 1.5e7, "rated_power": 5.0e6,
    "bld_edgewise_freq": 4.0, "bld_flapwise_freq": 0.0, "TSR_operational": None, "reynolds_ref": 0.0,
}

HEADER = ("# ----- Rotor performance tables for the NREL-5MW wind turbine -----\n"
          "# ------------ CCBlade (wisdem 4.2.9) through the ROSCO toolbox (rosco 2.10.6); "
          "wtmrc tools/ccblade_table.py ------------\n\n")


def _ccblade_only():
    """Make ``import wisdem.ccblade`` load that subpackage without WISDEM's package ``__init__``."""
    folder = next(Path(p) / "wisdem" for p in site.getsitepackages() if (Path(p) / "wisdem").is_dir())
    package = types.ModuleType("wisdem")
    package.__path__ = [str(folder)]
    sys.modules["wisdem"] = package


def compute():
    """``(pitch_deg, tsr, cp, ct, cq)`` of the NREL 5 MW from CCBlade."""
    _ccblade_only()
    from rosco.toolbox import turbine as rosco_turbine

    model = Path(rosco_turbine.__file__).resolve().parents[2] / "Examples" / "Test_Cases" / "NREL-5MW"
    turbine = rosco_turbine.Turbine(TURBINE_PARAMETERS)
    turbine.load_from_fast("NREL-5MW.fst", str(model), rot_source="cc-blade")
    return (np.degrees(turbine.pitch_initial_rad), np.asarray(turbine.TSR_initial), turbine.Cp_table,
            turbine.Ct_table, turbine.Cq_table)


def write(path: Path, pitch_deg, tsr, cp, ct, cq) -> None:
    def block(table):
        return "\n".join("   ".join(f"{x:.6f}" for x in row) for row in table)

    text = (HEADER
            + f"# Pitch angle vector, {len(pitch_deg)} entries - x axis (matrix columns) (deg)\n"
            + "   ".join(f"{p:.1f}" for p in pitch_deg) + "\n"
            + f"# TSR vector, {len(tsr)} entries - y axis (matrix rows) (-)\n"
            + "    ".join(f"{t:.1f}" for t in tsr) + "\n"
            + "# Wind speed vector - z axis (m/s)\n"
            + f"{TURBINE_PARAMETERS['v_rated']:.1f}\n\n"
            + "# Power coefficient\n\n" + block(cp) + "\n\n\n"
            + "#  Thrust coefficient\n\n" + block(ct) + "\n\n\n"
            + "# Torque coefficient\n\n" + block(cq) + "\n")
    path.write_text(text, encoding="utf-8")


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1:
        print("usage: python tools/ccblade_table.py OUT.txt", file=sys.stderr)
        return 2
    write(Path(argv[0]), *compute())
    return 0


if __name__ == "__main__":
    sys.exit(main())
