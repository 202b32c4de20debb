"""The operating strategy from cut-in to cut-out: the steady state at every wind speed.

The NREL 5 MW baseline's variable-speed torque law (Jonkman et al. 2009, NREL/TP-500-38060,
section 7.4), with the pitch at fine below rated, and the package's full-load steady state
above rated:

* **region 1.5** (start-up): from the generator cut-in speed, 670 rpm, to 871 rpm (30 % above
  it), the generator torque rises linearly from 0 to the optimal-mode torque;
* **region 2** (optimal tip-speed ratio): ``T_g = K omega_g**2`` with ``K`` from the
  rotor-performance table's peak power coefficient at fine pitch
  (:func:`optimal_mode_constant`), so the rotor runs at the table's optimal tip-speed ratio;
* **region 2.5** (transition): a straight line in ``(omega_g, T_g)`` through zero torque at the
  synchronous speed of a 10 % slip, ``omega_g,rated / 1.1``, and through rated speed and rated
  torque; it takes over from region 2 where it crosses the parabola (the lower crossing);
* **region 3** (full load): rated rotor speed, rated generator torque, the pitch from the table
  (:func:`wtmrc.plant.turbine.steady_state`), from the table's rated wind speed
  (:func:`wtmrc.plant.turbine.rated_wind_speed`, 11.45 m/s) to cut-out.

Below rated wind the steady state is where the aerodynamic torque at fine pitch balances the
torque law, ``T_r(v, omega_r, beta_min) = n_G T_g(n_G omega_r)``, one root in ``omega_r``.

Two differences from the report's law, both so that the regions join the package's full load
(constant torque at rated speed, the paper's) without a jump: region 2.5's line ends at rated
speed and rated torque (the report ends it at 99 % of rated speed, 1161.963 rpm, and runs
constant power above), and ``K`` comes from the table (0.466 peak) rather than the report's
0.0255764 N m/rpm**2 (0.482 peak), so that region 2 sits at the table's optimal tip-speed ratio.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wtmrc._validation import check_in_range, check_positive
from wtmrc.plant.roots import brent
from wtmrc.plant.turbine import (
    RPM,
    Aerodynamics,
    OperatingPoint,
    PowerCurve,
    TurbineParameters,
    default_aerodynamics,
    fine_pitch_peak,
    operating_point,
    rated_wind_speed,
    steady_state,
)

__all__ = [
    "SLIP_SPEED_RATIO",
    "REPORT_CUT_IN_GENERATOR_SPEED",
    "REPORT_REGION2_GENERATOR_SPEED",
    "REPORT_OPTIMAL_MODE_CONSTANT",
    "REGIONS",
    "optimal_mode_constant",
    "torque_law",
    "OperatingStrategy",
    "operating_strategy",
    "strategy_range",
    "region_boundaries",
    "strategy_operating_point",
    "strategy_operating_points",
    "derated_operating_points",
    "strategy_curve",
]

#: Synchronous speed of region 2.5 over rated generator speed: a 10 % slip, ``1 / (1 + 0.10)``
#: (Jonkman et al. 2009, section 7.4, ``VS_SlPc = 10 %``).
SLIP_SPEED_RATIO = 1.0 / 1.1

#: Generator speed at which the baseline torque law starts (region 1 to 1.5), rad/s: 670 rpm
#: (Jonkman et al. 2009, section 7.4, ``VS_CtInSp``). The paper's cut-in rotor speed 6.9 rpm is
#: this divided by the gear ratio, rounded (670 / 97 = 6.907 rpm).
REPORT_CUT_IN_GENERATOR_SPEED = 670.0 * RPM

#: Generator speed at which region 2 starts, rad/s: 871 rpm, 30 % above the cut-in speed
#: (Jonkman et al. 2009, section 7.4, ``VS_Rgn2Sp``).
REPORT_REGION2_GENERATOR_SPEED = 871.0 * RPM

#: The report's optimal-mode constant, N m / (rad/s)**2 on the high-speed shaft: 0.0255764
#: N m/rpm**2 (Jonkman et al. 2009, section 7.4, ``VS_Rgn2K``), for c_P,max = 0.482 at TSR 7.55.
#: For comparison only: the strategy's ``K`` comes from the table (:func:`optimal_mode_constant`).
REPORT_OPTIMAL_MODE_CONSTANT = 0.0255764 / RPM**2

#: The regions of the strategy, in order of wind speed.
REGIONS = (1.5, 2.0, 2.5, 3.0)


def optimal_mode_constant(params: TurbineParameters, aero: Aerodynamics | None = None) -> float:
    """``K = rho pi R**5 c_P,max / (2 lambda*^3 n_G**3)`` in N m / (rad/s)^2 (generator side).

    The optimal-mode torque law ``T_g = K omega_g**2`` of the NREL 5 MW baseline
    (Jonkman et al. 2009, section 7.4), with ``c_P,max`` and ``lambda*`` the
    peak of the table along fine pitch (:func:`wtmrc.plant.turbine.fine_pitch_peak`):
    2.18 N m s^2 for the shipped table (its peak, 0.466 at TSR 7.64, lies between the grid's
    points), against the report's 0.0255764 N m/rpm^2 = 2.332 N m s^2
    (:data:`REPORT_OPTIMAL_MODE_CONSTANT`, with its c_P,max = 0.482 at 7.55).
    """
    aero = aero if aero is not None else default_aerodynamics(params)
    cp, tsr, _ = fine_pitch_peak(aero.performance, params.beta_min)
    return float(params.rho * math.pi * params.R**5 * cp / (2.0 * tsr**3 * params.n_G**3))


def torque_law(omega_g, K, cut_in_speed, region2_speed, transition_speed, sync_speed, omega_g_rated, T_g_rated):
    """The NREL 5 MW baseline's variable-speed torque law at generator speed ``omega_g`` (rad/s), N m.

    ``0`` below ``cut_in_speed``; region 1.5, the line from ``(cut_in_speed, 0)`` to
    ``(region2_speed, K region2_speed**2)``; region 2, ``K omega_g**2``; from ``transition_speed`` on,
    region 2.5, the line through ``(sync_speed, 0)`` and ``(omega_g_rated, T_g_rated)``; from
    ``omega_g_rated`` on, ``T_g_rated`` (Jonkman et al. 2009, NREL/TP-500-38060, section 7.4, with this
    module's two changes). Scalars only, so that the simulator's kernel compiles it: the one
    definition of the law, called by :meth:`OperatingStrategy.generator_torque` (the steady states)
    and by the PI baseline's ``partial_load="nrel"`` (:func:`wtmrc.control.laws.pi_command`); its
    arguments after ``omega_g`` are :meth:`OperatingStrategy.law_parameters`.
    """
    if omega_g < cut_in_speed:
        return 0.0
    if omega_g < region2_speed:
        return K * region2_speed**2 / (region2_speed - cut_in_speed) * (omega_g - cut_in_speed)
    if omega_g < transition_speed:
        return K * omega_g * omega_g
    if omega_g < omega_g_rated:
        return T_g_rated / (omega_g_rated - sync_speed) * (omega_g - sync_speed)
    return T_g_rated


@dataclass(frozen=True)
class OperatingStrategy:
    """The parameters of the torque law below rated (generator side, SI).

    Region 3 needs none: rated speed and torque are the turbine's
    (:class:`wtmrc.plant.TurbineParameters`), the pitch is solved from the table.
    Build one for a table with :func:`operating_strategy`.

    Attributes
    ----------
    optimal_mode_constant : float
        ``K`` of region 2, N m / (rad/s)**2; :func:`optimal_mode_constant` of the table.
    cut_in_speed : float
        Generator speed where region 1.5 starts (zero torque), rad/s; the report's 670 rpm.
    region2_speed : float
        Generator speed where region 2 starts, rad/s; the report's 871 rpm.
    slip_speed_ratio : float
        Synchronous speed of region 2.5's line over rated generator speed, in (0, 1); the
        report's 10 % slip, :data:`SLIP_SPEED_RATIO`.

    Raises
    ------
    ValueError
        If a value is not positive, ``slip_speed_ratio`` is not in (0, 1), or
        ``cut_in_speed >= region2_speed``.
    """

    optimal_mode_constant: float
    cut_in_speed: float = REPORT_CUT_IN_GENERATOR_SPEED
    region2_speed: float = REPORT_REGION2_GENERATOR_SPEED
    slip_speed_ratio: float = SLIP_SPEED_RATIO

    def __post_init__(self):
        for name in ("optimal_mode_constant", "cut_in_speed", "region2_speed"):
            object.__setattr__(self, name, check_positive(name, getattr(self, name)))
        object.__setattr__(self, "slip_speed_ratio", check_in_range(
            "slip_speed_ratio", self.slip_speed_ratio, 0.0, 1.0, low_open=True, high_open=True))
        if not self.cut_in_speed < self.region2_speed:
            raise ValueError(f"cut_in_speed must be below region2_speed = {self.region2_speed!r} rad/s, "
                             f"got {self.cut_in_speed!r} rad/s")

    def transition_speed(self, params: TurbineParameters) -> float:
        """Generator speed where region 2.5 takes over from region 2, rad/s.

        The lower crossing of ``K omega_g**2`` with region 2.5's line (the report's
        ``VS_TrGnSp`` formula): 1145 rpm for the shipped table.

        Raises
        ------
        ValueError
            If the line does not cross the parabola, or crosses it below ``region2_speed`` or
            above rated speed.
        """
        K, w_sync = self.optimal_mode_constant, self.slip_speed_ratio * params.omega_g_rated
        slope = params.T_g_rated / (params.omega_g_rated - w_sync)
        disc = slope * (slope - 4.0 * K * w_sync)
        if disc < 0:
            raise ValueError(f"region 2.5's line (slope {slope:.6g} N m s/rad) never meets the optimal-mode "
                             f"parabola of K = {K:.6g}: raise slip_speed_ratio or lower K")
        w_t = (slope - math.sqrt(disc)) / (2.0 * K)
        if not self.region2_speed <= w_t <= params.omega_g_rated:
            raise ValueError(f"region 2.5 would start at {w_t / RPM:.6g} rpm, outside [region2_speed, rated] = "
                             f"[{self.region2_speed / RPM:.6g}, {params.omega_g_rated / RPM:.6g}] rpm")
        return float(w_t)

    def law_parameters(self, params: TurbineParameters) -> tuple[float, ...]:
        """The arguments of :func:`torque_law` after ``omega_g`` for ``params``: ``(K, cut-in speed,
        region-2 speed, transition speed, synchronous speed, rated generator speed, rated torque)``.

        Raises
        ------
        ValueError
            As :meth:`transition_speed`.
        """
        return (float(self.optimal_mode_constant), float(self.cut_in_speed), float(self.region2_speed),
                self.transition_speed(params), float(self.slip_speed_ratio * params.omega_g_rated),
                float(params.omega_g_rated), float(params.T_g_rated))

    def generator_torque(self, params: TurbineParameters, omega_g):
        """The torque law below rated, ``T_g(omega_g)`` in N m (0 below cut-in), vectorised.

        Region 1.5 is the line from ``(cut_in_speed, 0)`` to ``(region2_speed, K region2_speed**2)``,
        region 2 the parabola, region 2.5 the line through ``(slip_speed_ratio omega_g,rated, 0)``
        and ``(omega_g,rated, T_g,rated)``; above rated speed rated torque. Each value is
        :func:`torque_law` (the one definition, which the PI baseline's ``partial_load="nrel"`` and
        the simulator's compiled kernel run too).
        """
        law = self.law_parameters(params)
        w = np.asarray(omega_g, dtype=float)
        if not w.ndim:
            return torque_law(float(w), *law)
        return np.array([torque_law(float(a), *law) for a in w.ravel()]).reshape(w.shape)

    def region_of(self, params: TurbineParameters, omega_g: float) -> float:
        """Region (1.5, 2, 2.5) of a partial-load generator speed, rad/s (1.0 below cut-in)."""
        for bound, region in ((self.cut_in_speed, 1.0), (self.region2_speed, 1.5),
                              (self.transition_speed(params), 2.0)):
            if omega_g < bound:
                return region
        return 2.5


def operating_strategy(aero: Aerodynamics, **changes) -> OperatingStrategy:
    """The strategy of this section for ``aero``'s table, ``K`` from :func:`optimal_mode_constant`.

    ``changes`` override fields of :class:`OperatingStrategy` (e.g. ``cut_in_speed``).
    """
    changes.setdefault("optimal_mode_constant", optimal_mode_constant(aero.params, aero))
    return OperatingStrategy(**changes)


def _strategy(aero, strategy):
    return operating_strategy(aero) if strategy is None else strategy


def _balance(aero: Aerodynamics, strategy: OperatingStrategy, v: float):
    """``omega_r -> T_r(v, omega_r, beta_min) - n_G T_g(n_G omega_r)``, the partial-load residual."""
    p = aero.params

    def residual(omega_r):
        return aero.rotor_torque(v, omega_r, p.beta_min) - p.n_G * strategy.generator_torque(p, p.n_G * omega_r)

    return residual


def _speed_at_tsr(p: TurbineParameters, tsr: float, v: float, *, above: bool) -> float:
    """``tsr v / R`` nudged so that ``omega R / v`` does not fall below (``above``) or exceed ``tsr``."""
    omega = tsr * v / p.R
    while (omega * p.R / v < tsr) if above else (omega * p.R / v > tsr):
        omega = float(np.nextafter(omega, math.inf if above else -math.inf))
    return omega


def strategy_range(aero: Aerodynamics, strategy: OperatingStrategy | None = None) -> tuple[float, float]:
    """Wind speeds at which the strategy has a steady state inside the table, m/s.

    ``(v_lo, v_cut_out)`` with ``v_lo`` the turbine's cut-in wind speed, or, when the steady
    state there needs a tip-speed ratio above the table's largest, the lowest wind speed
    where it does not. For the shipped NREL 5 MW table: 3.19 m/s, not 3 m/s (at 3 m/s the
    generator cut-in speed alone makes the tip-speed ratio 15.2; the table ends at 14.5).
    """
    strategy = _strategy(aero, strategy)
    p, perf = aero.params, aero.performance
    tsr_max = perf.tsr_range[1]

    def surplus_at_table_edge(v):  # > 0: the steady state lies beyond the table's largest TSR
        return _balance(aero, strategy, v)(_speed_at_tsr(p, tsr_max, v, above=False))

    lo = p.v_cut_in
    if p.omega_r_rated * p.R / lo <= tsr_max or surplus_at_table_edge(lo) <= 0:
        return float(lo), float(p.v_cut_out)
    hi = rated_wind_speed(aero)
    v_lo = brent(surplus_at_table_edge, lo, hi, xtol=1e-10)
    # the root itself may sit a rounding step on the wrong side
    while surplus_at_table_edge(v_lo) > 0:
        v_lo = float(np.nextafter(v_lo, math.inf))
    return float(v_lo), float(p.v_cut_out)


def region_boundaries(aero: Aerodynamics, strategy: OperatingStrategy | None = None) -> dict[str, float]:
    """Wind speeds (m/s) where the regions meet: keys ``"1.5/2"``, ``"2/2.5"``, ``"2.5/3"``.

    At ``"1.5/2"`` the steady generator speed is ``region2_speed``, at ``"2/2.5"`` it is the
    transition speed, at ``"2.5/3"`` rated (the table's rated wind speed).
    """
    strategy = _strategy(aero, strategy)
    p, perf = aero.params, aero.performance
    v_lo, _ = strategy_range(aero, strategy)
    v_rated = rated_wind_speed(aero)
    out = {}
    for key, w_g in (("1.5/2", strategy.region2_speed), ("2/2.5", strategy.transition_speed(p))):
        omega_r = w_g / p.n_G
        target = p.n_G * strategy.generator_torque(p, w_g)
        lo = max(v_lo, omega_r * p.R / perf.tsr_range[1] * (1.0 + 1e-12))
        out[key] = brent(lambda v, w=omega_r, t=target: aero.rotor_torque(v, w, p.beta_min) - t, lo, v_rated,
                         xtol=1e-12)
    out["2.5/3"] = v_rated
    return out


def strategy_operating_point(aero: Aerodynamics, wind_speed: float,
                             strategy: OperatingStrategy | None = None) -> OperatingPoint:
    """The steady operating point of the strategy at ``wind_speed``.

    Full load (from the table's rated wind speed): :func:`wtmrc.plant.turbine.steady_state`.
    Below: fine pitch, and the rotor speed where the aerodynamic torque balances the torque
    law (:class:`OperatingStrategy`), found by Brent's method between the cut-in and the
    rated rotor speed.

    Parameters
    ----------
    aero : Aerodynamics
    wind_speed : float
        m/s, inside :func:`strategy_range`.
    strategy : OperatingStrategy, optional
        :func:`operating_strategy` of ``aero`` by default.

    Returns
    -------
    wtmrc.plant.OperatingPoint

    Raises
    ------
    ValueError
        If ``wind_speed`` lies outside :func:`strategy_range` (cut-in to cut-out, less what the
        table does not cover), naming the range.
    """
    strategy = _strategy(aero, strategy)
    lo, hi = strategy_range(aero, strategy)
    v = check_in_range("wind_speed", wind_speed, lo, hi,
                       unit="m/s (cut-in to cut-out, where the rotor-performance table holds the steady state)")
    return _solve(aero, strategy, v)


def _solve(aero: Aerodynamics, strategy: OperatingStrategy, v: float) -> OperatingPoint:
    """The steady state at ``v``, already checked to lie inside :func:`strategy_range`."""
    p = aero.params
    if v >= rated_wind_speed(aero):
        return steady_state(aero, v)
    residual = _balance(aero, strategy, v)
    w_lo = strategy.cut_in_speed / p.n_G
    tsr_lo, tsr_hi = aero.performance.tsr_range
    w_hi = min(p.omega_r_rated, _speed_at_tsr(p, tsr_hi, v, above=False))
    w_lo = max(w_lo, _speed_at_tsr(p, tsr_lo, v, above=True))
    omega = brent(residual, w_lo, w_hi, xtol=1e-13, rtol=1e-14)
    return OperatingPoint.at(aero, v, omega, p.beta_min, strategy.generator_torque(p, p.n_G * omega))


def strategy_operating_points(aero: Aerodynamics, wind_speeds,
                              strategy: OperatingStrategy | None = None) -> list[OperatingPoint]:
    """:func:`strategy_operating_point` at each wind speed (all checked before any is solved)."""
    strategy = _strategy(aero, strategy)
    speeds = np.atleast_1d(np.asarray(wind_speeds, dtype=float))
    lo, hi = strategy_range(aero, strategy)
    for v in speeds:
        check_in_range("wind_speed", v, lo, hi,
                       unit="m/s (cut-in to cut-out, where the rotor-performance table holds the steady state)")
    return [_solve(aero, strategy, float(v)) for v in speeds]


def derated_operating_points(aero: Aerodynamics, wind_speeds, fraction: float,
                             strategy: OperatingStrategy | None = None) -> list[OperatingPoint]:
    """Steady states that deliver ``fraction`` of the strategy's power at its rotor speed: pitch off fine.

    At each wind speed the rotor turns at the strategy's speed :func:`strategy_operating_point`,
    the generator torque is ``fraction`` of the strategy's, and the pitch balances the two on the
    feathering side (:func:`wtmrc.plant.turbine.operating_point`). These are the operating points of a
    power setpoint below what the wind allows.

    Raises
    ------
    ValueError
        If ``fraction`` is not in (0, 1), or a wind speed lies outside :func:`strategy_range`
        (all checked before any point is solved), or the table cannot hold a point.
    """
    f = check_in_range("fraction", fraction, 0.0, 1.0, low_open=True, high_open=True, unit="(share of the power the wind allows)")
    points = strategy_operating_points(aero, wind_speeds, strategy)
    return [operating_point(aero, op.wind_speed, op.rotor_speed, f * op.generator_torque) for op in points]


def strategy_curve(aero: Aerodynamics, wind_speeds=None, strategy: OperatingStrategy | None = None) -> PowerCurve:
    """The strategy's steady state as curves over wind speed (default: 0.05 m/s steps over its range).

    Returns
    -------
    wtmrc.plant.PowerCurve
        With ``region`` one of :data:`REGIONS` at each wind speed (a boundary belongs to the
        region above it).
    """
    strategy = _strategy(aero, strategy)
    p = aero.params
    if wind_speeds is None:
        lo, hi = strategy_range(aero, strategy)
        wind_speeds = np.append(np.arange(math.ceil(lo * 20) / 20, hi, 0.05), hi)
    ops = strategy_operating_points(aero, wind_speeds, strategy)
    v_rated = rated_wind_speed(aero)
    region = [3.0 if op.wind_speed >= v_rated else strategy.region_of(p, op.generator_speed) for op in ops]

    def col(name):
        return np.array([getattr(op, name) for op in ops])

    return PowerCurve(col("wind_speed"), col("rotor_speed"), col("pitch"), col("generator_torque"),
                      col("electrical_power"), col("tsr"), np.array(region))
