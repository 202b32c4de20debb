"""Rules of thumb that turn a turbine into the two design specifications of Table I.

The paper gives Table I for the NREL 5 MW without saying where the numbers come
from. The rules below reproduce Table I from three properties of the NREL 5 MW
(and give the specifications of any other turbine from the same properties):

``omega_pc``
    ROSCO's pitch-loop natural frequency for the turbine (the turbine file's
    ``[baseline] omega_n``: 0.6 rad/s for the NREL 5 MW, 0.2 rad/s for the
    IEA 15 MW). It is the turbine's own statement of how fast its pitch loop
    may be (pitch-rate limit, rotor inertia, aerodynamic sensitivity).
``tau_T_g_act``
    The generator-torque actuator time constant.
``lambda_dt``
    The open-loop drive-train torsion mode of the 3-DOF + actuator TS
    submodels (NREL 5 MW: -0.70 +/- 13.95j rad/s, 5.0 % damping; IEA 15 MW:
    -13.5 +/- 195j rad/s, 6.9 %).

Rotor-speed design (1-DOF, pitch):

* ``alpha_max = omega_pc / 0.6``: the fast edge of the D-region is 5/3 of
  ROSCO's pitch-loop frequency (NREL 5 MW: 1.0 1/s);
* ``alpha_min = alpha_max / 10``: one decade between the slow and the fast edge;
* ``tau_omega_r = 1 / alpha_min``: the reference pole sits on the slow edge
  (Table I: 10 s and 0.1 1/s);
* ``gamma = 3``.

Torque design (3-DOF + actuator, pitch and torque):

* ``tau_T_g = tau_T_g_act`` (the paper: exact tracking of the torque reference);
* ``alpha_max = max(0.6 / tau_T_g_act, 1.5 |Re lambda_dt|)``: the torque loop
  stays below the actuator's bandwidth, but the strip must hold the open-loop
  drive-train mode with room to spare (NREL 5 MW: 2.0 1/s from the actuator;
  IEA 15 MW: 20.3 1/s from the 31 Hz mode);
* ``alpha_min = 2 alpha_min`` of the rotor-speed design;
* ``tau_omega_r = 0.4 tau_omega_r`` of the rotor-speed design (this channel is
  not used by ``K_MT``);
* ``gamma = 1.5``.

Both designs share one cone (``K_MT`` is checked against it). If the torque
actuator can reach the drive-train mode (``|lambda_dt| tau_T_g_act < 10``;
NREL 5 MW: 4.2) the cone asks for 20 % more damping than the open-loop mode
has, ``cos theta = 1.2 zeta_dt`` (NREL 5 MW: 1.51 rad). If it cannot (IEA 15 MW:
59, the 31 Hz mode lies two decades above the 0.5 Hz actuator bandwidth), the
cone only keeps the mode where it is, ``cos theta = 0.5 zeta_dt`` (1.54 rad):
asking for more damping there (``theta`` = 1.49 or 1.51 rad) still solved both
designs, but the cone LMI of the combined ``K_MT`` was then infeasible
(measured; see the IEA 15 MW chapter).

Every value is rounded to three significant digits (``theta`` to 0.01 rad), as
Table I is.
"""

from __future__ import annotations

import math

import numpy as np

from wtmrc.plant.models import DriveTrainActuatorModel
from wtmrc.plant.ts import TSModel
from wtmrc.plant.turbines import load_turbine

__all__ = ["ROTOR_GAMMA", "TORQUE_GAMMA", "derive_design", "drive_train_mode", "rule_inputs", "rules_table"]

#: The H-infinity bounds of Table I (per unit), kept for every turbine.
ROTOR_GAMMA = 3.0
TORQUE_GAMMA = 1.5


def _round(x: float, digits: int = 3) -> float:
    return float(f"{x:.{digits}g}")


def drive_train_mode(turbine) -> complex:
    """The least-damped open-loop drive-train torsion mode over the turbine's rules (rad/s).

    Eigenvalue with positive imaginary part of the 3-DOF + actuator TS submodels;
    of all rules, the one with the smallest damping ratio.
    """

    t = load_turbine(turbine)
    ts = TSModel.from_model(DriveTrainActuatorModel(t.params, t.aero(), tau_T_g_act=t.tau_T_g_act), t.rules)
    poles = ts.open_loop_poles()
    modes = poles[np.arange(poles.shape[0]), np.argmax(poles.imag, axis=1)]
    damping = -modes.real / np.abs(modes)
    return complex(modes[int(np.argmin(damping))])


def derive_design(turbine) -> dict:
    """The two Table I columns for ``turbine`` by the rules of the module docstring.

    Parameters
    ----------
    turbine : wtmrc.plant.Turbine, name or path
        Uses ``baseline["omega_n"]``, ``tau_T_g_act`` and the drive-train mode.

    Returns
    -------
    dict
        ``{"omega_r": {...}, "torque": {...}}`` with the keys of a turbine
        file's ``[design.*]`` tables (``tau_omega_r``, ``tau_T_g``,
        ``alpha_min``, ``alpha_max``, ``theta``, ``gamma``).
    """
    inputs = rule_inputs(turbine)
    omega_pc, tau_act, mode = inputs["omega_pc"], inputs["tau_T_g_act"], inputs["drive_train_mode"]
    cos_theta = (1.2 if inputs["reach"] < 10.0 else 0.5) * inputs["zeta_dt"]
    theta = round(math.acos(cos_theta), 2)

    a_max_w = omega_pc / 0.6
    a_min_w = a_max_w / 10.0
    tau_w = 1.0 / a_min_w
    rotor = {"tau_omega_r": _round(tau_w), "alpha_min": _round(a_min_w), "alpha_max": _round(a_max_w),
             "theta": theta, "gamma": ROTOR_GAMMA}
    torque = {"tau_omega_r": _round(0.4 * tau_w), "tau_T_g": _round(tau_act), "alpha_min": _round(2.0 * a_min_w),
              "alpha_max": _round(max(0.6 / tau_act, 1.5 * abs(mode.real))), "theta": theta,
              "gamma": TORQUE_GAMMA}
    return {"omega_r": rotor, "torque": torque}


def rule_inputs(turbine) -> dict:
    """What the rules start from: ``omega_pc`` (rad/s), ``tau_T_g_act`` (s), ``drive_train_mode``
    (complex, rad/s), its damping ratio ``zeta_dt``, its frequency ``f_dt`` (Hz) and ``reach``
    (``|lambda_dt| tau_T_g_act``: below 10 the torque actuator can act on the mode)."""

    t = load_turbine(turbine)
    mode = drive_train_mode(t)
    return {"omega_pc": t.baseline["omega_n"], "tau_T_g_act": t.tau_T_g_act, "drive_train_mode": mode,
            "zeta_dt": -mode.real / abs(mode), "f_dt": mode.imag / (2 * math.pi),
            "reach": abs(mode) * t.tau_T_g_act}


def rules_table(*turbines) -> list[dict]:
    """Rows ``parameter``, ``unit`` and one column ``"<name> <design>"`` per turbine and design
    (``omega_r``, ``torque``) of :func:`derive_design`, for the book."""

    derived = [(load_turbine(t).name, derive_design(t)) for t in turbines]
    units = {"alpha_min": "1/s", "alpha_max": "1/s", "theta": "rad", "gamma": "p.u.", "tau_T_g": "s",
             "tau_omega_r": "s"}
    rows = []
    for key, unit in units.items():
        row = {"parameter": key, "unit": unit}
        for name, d in derived:
            for dname in ("omega_r", "torque"):
                row[f"{name} {dname}"] = d[dname].get(key)
        rows.append(row)
    return rows
