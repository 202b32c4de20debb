"""The design specifications: Table I of the paper, the synthesis formulations, a turbine file's own.

:class:`DesignSpec` holds one column of Table I (the D-region, ``gamma``, the
reference time constants, the plant of the design); :data:`ROTOR_SPEED_SPEC`
and :data:`TORQUE_SPEC` are the paper's two; :func:`design_specs` adapts them to
a synthesis formulation (``wtmrc.design.FORMULATIONS``) and :func:`design_specs_for` to a
turbine file's ``[design]`` tables. Data only: nothing here solves an LMI.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from wtmrc._validation import check_positive
from wtmrc.design._lmi_tools import FORMULATIONS  # the synthesis formulations a spec is adapted to
from wtmrc.design.mrc import ReferenceModel, first_order_reference
from wtmrc.design.region import DRegion
from wtmrc.plant.ts import DEFAULT_RULES

__all__ = [
    "DesignSpec",
    "OPERATING_REGIONS",
    "ROTOR_SPEED_SPEC",
    "TORQUE_SPEC",
    "TRACKING_ERROR_TORQUE_GAMMA",
    "design_specs",
    "table_one",
    "design_specs_for",
    "design_regions_for",
]

_DEFAULT_RULES = DEFAULT_RULES

#: Where a design's rules may be linearised (:attr:`DesignSpec.operating_region`).
OPERATING_REGIONS = ("full-load", "partial-load")


@dataclass(frozen=True)
class DesignSpec:
    """One column of the paper's Table I, plus what the table leaves implicit.

    Attributes
    ----------
    name : str
        ``"omega_r"`` or ``"torque"`` (also the JSON key of the CLI).
    label : str
        Human-readable name.
    model : str
        ``"one_mass"`` (1-DOF) or ``"drive_train_actuator"`` (3-DOF + actuator).
    inputs : tuple of str
        Inputs of the TS model used (``("beta",)`` for the rotor-speed design).
    tau_omega_r, tau_T_g : float
        Reference time constants, s (``tau_T_g`` ``None`` for the 1-DOF design).
    tau_T_g_act : float or None
        Generator-torque actuator time constant of the design model, s (the
        paper: ``tau_T_g_act = tau_T_g``).
    alpha_min, alpha_max, theta, gamma : float
        D-region (1/s, 1/s, rad) and H-infinity bound (per unit).
    rules : tuple of float
        Wind speeds of the TS rules, m/s (the paper does not state them; the
        default is :data:`wtmrc.plant.DEFAULT_RULES`, 12 to 25 m/s).
    margin : float
        Strictness margin of the LMIs.
    outputs : tuple of str or None
        Outputs of the TS model used (``None``: all of the model's, ``omega_r`` and ``T_g`` for the
        3-DOF model).
    operating_region : str
        Where the rules are linearised (:data:`OPERATING_REGIONS`): ``"full-load"``, the paper's
        steady states at rated speed (:meth:`wtmrc.plant.TSModel.from_model`), or
        ``"partial-load"``, steady states of the operating strategy below rated
        (:func:`wtmrc.plant.operating_strategy.strategy_operating_points`, pitch at fine).
    """

    name: str
    label: str
    model: str
    inputs: tuple[str, ...]
    tau_omega_r: float
    tau_T_g: float | None
    tau_T_g_act: float | None
    alpha_min: float
    alpha_max: float
    theta: float
    gamma: float
    rules: tuple[float, ...] = _DEFAULT_RULES
    margin: float = 1e-6
    outputs: tuple[str, ...] | None = None
    operating_region: str = "full-load"

    def __post_init__(self):
        if self.model not in ("one_mass", "drive_train_actuator"):
            raise ValueError(f"model must be 'one_mass' or 'drive_train_actuator', got {self.model!r}")
        if self.operating_region not in OPERATING_REGIONS:
            raise ValueError(f"operating_region must be one of {OPERATING_REGIONS}, got {self.operating_region!r}")
        if self.outputs is not None:
            object.__setattr__(self, "outputs", tuple(self.outputs))
        check_positive("tau_omega_r", self.tau_omega_r)
        if self.tau_T_g is not None:
            check_positive("tau_T_g", self.tau_T_g)
        if self.tau_T_g_act is not None:
            check_positive("tau_T_g_act", self.tau_T_g_act)
        check_positive("gamma", self.gamma)
        DRegion(self.alpha_min, self.alpha_max, self.theta)     # validates
        object.__setattr__(self, "rules", tuple(float(r) for r in self.rules))
        object.__setattr__(self, "inputs", tuple(self.inputs))

    @property
    def region(self) -> DRegion:
        return DRegion(self.alpha_min, self.alpha_max, self.theta)

    def reference(self) -> ReferenceModel:
        return first_order_reference(self.tau_omega_r, self.tau_T_g)

    @property
    def integrator_names(self) -> tuple[str, ...]:
        return ("x_I_omega",) if self.tau_T_g is None else ("x_I_omega", "x_I_T")


#: Rotor-speed design of Table I (column ``K_bar_omega_r``).
ROTOR_SPEED_SPEC = DesignSpec(
    name="omega_r", label="rotor-speed design", model="one_mass", inputs=("beta",),
    tau_omega_r=10.0, tau_T_g=None, tau_T_g_act=None,
    alpha_min=0.1, alpha_max=1.0, theta=1.51, gamma=3.0,
)

#: Torque design of Table I (column ``K_bar_T_g``).
TORQUE_SPEC = DesignSpec(
    name="torque", label="torque design", model="drive_train_actuator", inputs=("beta", "T_g_d"),
    tau_omega_r=4.0, tau_T_g=0.3, tau_T_g_act=0.3,
    alpha_min=0.2, alpha_max=2.0, theta=1.51, gamma=1.5,
)


#: The torque design's ``gamma`` in the tracking-error formulation. The paper's 1.5 lies below the
#: smallest ``gamma`` for which the tracking-error LMIs hold with Table I's D-region (about 1.67,
#: found by bisection in the chapter *Constraint LMI optimisation*): ``alpha_max = 2`` keeps the
#: torque feedback slower than the 0.3 s reference, so the one-degree-of-freedom law cannot follow
#: a torque-reference step closely. 2.0 is the next round value with a margin; the rotor-speed
#: design keeps the paper's 3.
TRACKING_ERROR_TORQUE_GAMMA = 2.0


def design_specs(formulation: str = "tracking-error", specs=None) -> tuple[DesignSpec, DesignSpec]:
    """The two design specs used with ``formulation`` (``(rotor_speed, torque)``).

    ``specs`` (default: Table I) as given, except that the tracking-error
    formulation imposes at least :data:`TRACKING_ERROR_TORQUE_GAMMA` on the
    torque design (the paper's 1.5 does not hold there, see that constant).
    """

    if formulation not in FORMULATIONS:
        raise ValueError(f"formulation must be one of {', '.join(FORMULATIONS)}; got {formulation!r}")
    rotor, torque = (ROTOR_SPEED_SPEC, TORQUE_SPEC) if specs is None else specs
    if formulation == "tracking-error":
        return rotor, replace(torque, gamma=max(torque.gamma, TRACKING_ERROR_TORQUE_GAMMA))
    return rotor, torque


def table_one(specs=(ROTOR_SPEED_SPEC, TORQUE_SPEC)) -> list[dict]:
    """The paper's Table I generated from the design specs: one dict per row."""
    rows = [
        ("alpha_min", "alpha_min", "1/s"), ("alpha_max", "alpha_max", "1/s"),
        ("theta", "theta", "rad"), ("gamma", "gamma", "p.u."),
        ("tau_T_g", "tau_T_g", "s"), ("tau_omega_r", "tau_omega_r", "s"),
    ]
    out = []
    for label, attr, unit in rows:
        row = {"parameter": label, "unit": unit}
        for spec in specs:
            row[spec.name] = getattr(spec, attr)
        out.append(row)
    return out


def design_specs_for(turbine) -> tuple[DesignSpec, DesignSpec]:
    """``(rotor_speed_spec, torque_spec)`` of a :class:`wtmrc.plant.Turbine` from its ``design`` tables.

    The rules are the turbine's ``rules``, the torque design's actuator time
    constant its ``tau_T_g_act``; the other values are Table I's unless the
    turbine file gives them.
    """
    w, t = turbine.design["omega_r"], turbine.design["torque"]
    rotor = replace(ROTOR_SPEED_SPEC, rules=turbine.rules, **w)
    torque = replace(TORQUE_SPEC, rules=turbine.rules, tau_T_g_act=turbine.tau_T_g_act, **t)
    return rotor, torque


def design_regions_for(turbine) -> dict:
    """``{"omega_r": DRegion, "torque": DRegion}`` of a turbine's two design tables.

    Raises
    ------
    ValueError
        If a table's ``alpha_min``, ``alpha_max``, ``theta`` do not make a D-region.
    """
    return {name: DRegion(d["alpha_min"], d["alpha_max"], d["theta"]) for name, d in turbine.design.items()}
