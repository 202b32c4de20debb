"""The TS model over the whole operating region: rules along the operating strategy.

The rules are steady operating points of :mod:`wtmrc.plant.operating_strategy` from the lowest
wind speed the table covers to cut-out; :meth:`wtmrc.plant.ts.TSModel.from_operating_points`
linearises the model there. Which premise can blend them:

* along region 2 the tip-speed ratio and the pitch stay at the optimum, so every region-2 rule
  sits on **one point** of the c_Q surface; their Jacobians differ only through the wind
  (``dT_r/domega_r`` grows with ``v``, ``dT_r/dbeta`` and ``dT_r/dv`` too). The tip-speed ratio
  is therefore no premise for the whole region (constant over region 2), nor the rotor speed
  (constant over region 3): :meth:`~wtmrc.plant.ts.TSModel.from_operating_points` refuses both;
* the wind speed (the paper's premise, given by an estimator) grows along the whole trajectory;
* so does ``speed_and_pitch`` (:data:`wtmrc.plant.ts.PREMISES`), made of two measurements: the
  rotor speed below rated, the pitch above.

The region boundaries (where the torque law changes its form) are always rules, so that no
membership function blends across a kink of the trajectory.
"""

from __future__ import annotations

import math

import numpy as np

from wtmrc._validation import check_int_in_range
from wtmrc.plant.operating_strategy import (
    OperatingStrategy,
    operating_strategy,
    region_boundaries,
    strategy_operating_points,
    strategy_range,
)
from wtmrc.plant.roots import brent
from wtmrc.plant.ts import TSModel, approximation_error, perturbed_approximation_error
from wtmrc.plant.turbine import steady_state

__all__ = ["MIN_REGION_RULES", "SWEEP_RULE_COUNTS", "FULL_LOAD_SPACINGS", "region_rules", "region_ts", "region_error_sweep"]

#: Fewest rules over the whole region: the two ends and the three region boundaries.
MIN_REGION_RULES = 5

#: Rule counts of the book's error sweep over the region (:func:`region_error_sweep`).
SWEEP_RULE_COUNTS = (8, 12, 16, 24, 32, 48)

#: How :func:`region_rules` spreads the full-load rules: in steady-state pitch or in wind speed.
FULL_LOAD_SPACINGS = ("pitch", "wind")


def region_rules(aero, n_rules: int, strategy: OperatingStrategy | None = None, *,
                 full_load_spacing: str = "pitch") -> np.ndarray:
    """Wind speeds (m/s) of ``n_rules`` rules from the strategy's lowest wind speed to cut-out.

    The ends and the region boundaries (:func:`wtmrc.plant.operating_strategy.region_boundaries`)
    are rules; the others are shared out among the four regions in proportion to their width in
    wind speed (largest remainders first) and spread evenly inside each: in wind speed below
    rated; above rated in steady-state pitch (``full_load_spacing="pitch"``, the default: equal
    steps along the c_Q surface, so denser just above rated, where the pitch rises fastest) or
    in wind speed (``"wind"``).

    Raises
    ------
    ValueError
        If ``n_rules`` is below :data:`MIN_REGION_RULES` or above 500, or ``full_load_spacing``
        is neither ``"pitch"`` nor ``"wind"``.
    """
    n = check_int_in_range("n_rules", n_rules, MIN_REGION_RULES, 500)
    if full_load_spacing not in FULL_LOAD_SPACINGS:
        raise ValueError(f"full_load_spacing must be one of {FULL_LOAD_SPACINGS}, got {full_load_spacing!r}")
    strategy = operating_strategy(aero) if strategy is None else strategy
    lo, hi = strategy_range(aero, strategy)
    edges = np.array([lo, *region_boundaries(aero, strategy).values(), hi])
    widths = np.diff(edges)
    share = (n - edges.size) * widths / widths.sum()
    extra = np.floor(share).astype(int)
    for k in np.argsort(-(share - extra), kind="stable")[: (n - edges.size) - int(extra.sum())]:
        extra[k] += 1
    rules = [edges[:1]]
    for a, b, m in zip(edges[:-1], edges[1:], extra):
        if b == hi and full_load_spacing == "pitch":
            pitches = np.linspace(steady_state(aero, a).pitch, steady_state(aero, b).pitch, m + 2)[1:-1]
            inner = [brent(lambda v, target=t: steady_state(aero, v).pitch - target, a, b, xtol=1e-12)
                     for t in pitches]
            rules.append(np.array([*inner, b]))
        else:
            rules.append(np.linspace(a, b, m + 2)[1:])
    return np.concatenate(rules)


def region_ts(model, n_rules: int = 24, premise: str = "wind_speed",
              strategy: OperatingStrategy | None = None, *, full_load_spacing: str = "pitch") -> TSModel:
    """The TS model of ``model`` over the whole region, rules from :func:`region_rules`.

    Parameters
    ----------
    model : OneMassModel, DriveTrainModel or DriveTrainActuatorModel
    n_rules : int
    premise : str
        A key of :data:`wtmrc.plant.ts.PREMISES` that grows along the trajectory
        (``"wind_speed"`` or ``"speed_and_pitch"``).
    strategy : OperatingStrategy, optional
        :func:`wtmrc.plant.operating_strategy.operating_strategy` of the model's table by default.
    full_load_spacing : str
        See :func:`region_rules`.
    """
    strategy = operating_strategy(model.aero) if strategy is None else strategy
    rules = region_rules(model.aero, n_rules, strategy, full_load_spacing=full_load_spacing)
    return TSModel.from_operating_points(model, strategy_operating_points(model.aero, rules, strategy), premise)


def region_error_sweep(model, rule_counts, premises=("wind_speed", "speed_and_pitch"), *, step: float = 0.05,
                       strategy: OperatingStrategy | None = None, spacings=("pitch",)) -> list[dict]:
    """The TS model's approximation error over the whole region, by premise and number of rules.

    For each premise and rule count, :func:`region_ts`, then on a wind-speed grid of ``step``
    over the strategy's range: :func:`wtmrc.plant.ts.approximation_error` at the steady states
    and :func:`wtmrc.plant.ts.perturbed_approximation_error` next to them (the same grid, the
    same steady states for every TS model). ``spacings``: the ``full_load_spacing`` values of
    :func:`region_rules` to compare.

    Returns
    -------
    list of dict
        One row per (spacing, premise, rule count): ``spacing``, ``premise``, ``n_rules``, ``torque_error_pct`` (largest
        torque residual along the trajectory, % of rated aerodynamic torque), ``partial_load_pct``
        and ``full_load_pct`` (the same below and from the table's rated wind speed),
        ``pitch_gain_error_pct`` (largest error of the blended ``dT_r/dbeta``, %),
        ``perturbed_pct`` (largest error next to the steady states, % of rated torque) and
        ``floor_pct`` (what the exact local linearisation leaves there); ``torque_error_at``,
        ``pitch_gain_error_at`` and ``perturbed_at``: the wind speeds (m/s) of those largest errors.
    """
    strategy = operating_strategy(model.aero) if strategy is None else strategy
    lo, hi = strategy_range(model.aero, strategy)
    speeds = np.append(np.arange(math.ceil(lo / step) * step, hi, step), hi)
    ops = strategy_operating_points(model.aero, speeds, strategy)
    v_rated = region_boundaries(model.aero, strategy)["2.5/3"]
    full = speeds >= v_rated
    rows = []
    for spacing, premise, n in ((s, p, n) for s in spacings for p in premises for n in rule_counts):
        ts = region_ts(model, n, premise, strategy, full_load_spacing=spacing)
        err = approximation_error(ts, speeds, operating_points=ops)
        near = perturbed_approximation_error(ts, speeds, operating_points=ops)
        torque = np.abs(err["torque_error_rel"])
        gain = np.abs(err["pitch_gain_error_rel"])
        rows.append({
            "spacing": spacing, "premise": premise, "n_rules": int(n),
            "torque_error_pct": 100 * float(torque.max()),
            "partial_load_pct": 100 * float(torque[~full].max()),
            "full_load_pct": 100 * float(torque[full].max()),
            "pitch_gain_error_pct": 100 * float(gain.max()),
            "perturbed_pct": 100 * float(np.nanmax(near["torque_error_rel"])),
            "floor_pct": 100 * float(np.nanmax(near["floor_rel"])),
            "torque_error_at": float(speeds[np.argmax(torque)]),
            "pitch_gain_error_at": float(speeds[np.argmax(gain)]),
            "perturbed_at": float(speeds[np.nanargmax(near["torque_error_rel"])]),
        })
    return rows
