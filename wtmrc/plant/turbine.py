"""The NREL 5 MW turbine: parameters, rotor performance and steady state.

Everything here is SI: rad, rad/s, N m, m/s, W. The paper's turbine table uses
rpm and degrees; :func:`turbine_table` converts back for display only.

The aerodynamic (rotor) torque is the paper's eq. ``TorqueRotor``

.. math:: T_r(v, \\omega_r, \\beta) = \\tfrac{\\rho}{2} \\pi R^3 v^2 c_Q(\\lambda, \\beta),
          \\qquad \\lambda = \\omega_r R / v ,

with :math:`c_Q` interpolated from a ROSCO-format rotor-performance table by a
bicubic spline, so that the partial derivatives used for the Takagi-Sugeno
submodels exist and are continuous.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field, fields
from importlib import resources
from pathlib import Path

import numpy as np

from wtmrc._validation import (
    as_matrix,
    check_finite,
    check_in_range,
    check_increasing,
    check_int_in_range,
    check_positive,
)
from wtmrc.plant.roots import brent

__all__ = [
    "TurbineParameters",
    "nrel5mw",
    "turbine_table",
    "RotorPerformance",
    "Aerodynamics",
    "OperatingPoint",
    "steady_state",
    "operating_point",
    "full_load_operating_points",
    "full_load_range",
    "rated_wind_speed",
    "fine_pitch_peak",
    "PowerCurve",
    "power_curve",
    "report_steady_state",
    "steady_state_comparison",
    "pitch_comparison",
    "RPM",
    "BETA_MIN_LIMIT",
]

#: One revolution per minute in rad/s.
RPM = 2.0 * math.pi / 60.0

#: Largest allowed magnitude of ``TurbineParameters.beta_min`` (rad): a fine pitch
#: within +/-10 deg (pitch-to-feather turbines run near 0 deg; anything beyond is
#: a unit mistake, e.g. degrees given as rad).
BETA_MIN_LIMIT = math.radians(10.0)


def _param(description: str, symbol: str, unit: str, scale: float = 1.0, *, table: bool = True):
    """Field metadata: how the paper's turbine table shows this parameter.

    ``scale`` converts the SI value to the paper's display unit.
    """
    return {"description": description, "symbol": symbol, "unit": unit, "scale": scale, "table": table}


@dataclass(frozen=True)
class TurbineParameters:
    """Parameters of the paper's turbine table (NREL 5 MW), in SI units.

    The defaults are the values of the paper's Table "NREL 5MW Turbine
    Specifications", which quotes Jonkman et al. (2009). Rotational speeds are
    stored in rad/s, the pitch rate in rad/s. ``k_S`` and ``d_S`` are the
    drive-train stiffness and damping referred to the high-speed (generator)
    shaft: the low-speed-shaft values of the NREL report (8.67637e8 N m/rad,
    6.215e6 N m s/rad) divided by ``n_G**2``.

    Parameters that the paper's table does not list but the models need
    (``rho``, ``beta_min``) carry ``table=False`` in their metadata and state
    their source in the docstring of the field below.

    Raises
    ------
    ValueError
        If a parameter is missing, a boolean, not finite, or not positive;
        if ``beta_min`` lies outside ``[-10, 10]`` deg (:data:`BETA_MIN_LIMIT`);
        if ``T_g_max < T_g_rated``, ``omega_r_cut_in >= omega_r_rated`` or the
        wind speeds are not ``v_cut_in < v_rated < v_cut_out``.
    """

    P_el_rated: float = field(default=5.0e6, metadata=_param("Electrical power rating", "P_{\\mathrm{el,rated}}", "MW", 1e-6))
    eta_el: float = field(default=0.944, metadata=_param("Electrical generator efficiency", "\\eta_{\\mathrm{el}}", ""))
    T_g_rated: float = field(default=43093.55, metadata=_param("Rated generator torque", "T_{\\mathrm{g,rated}}", "Nm"))
    omega_g_rated: float = field(
        default=1173.7 * RPM, metadata=_param("Rated generator speed", "\\omega_{\\mathrm{g,rated}}", "rpm", 1 / RPM)
    )
    P_mech_rated: float = field(default=5.297e6, metadata=_param("Rated mechanical power", "P_{\\mathrm{mech,rated}}", "MW", 1e-6))
    v_cut_in: float = field(default=3.0, metadata=_param("Cut in wind speed", "v_{\\mathrm{cut\\ in}}", "m/s"))
    v_rated: float = field(default=11.4, metadata=_param("Rated wind speed", "v_{\\mathrm{rated}}", "m/s"))
    v_cut_out: float = field(default=25.0, metadata=_param("Cut out wind speed", "v_{\\mathrm{cut\\ out}}", "m/s"))
    omega_r_cut_in: float = field(
        default=6.9 * RPM, metadata=_param("Cut in rotor speed", "\\omega_{\\mathrm{r,cut\\ in}}", "rpm", 1 / RPM)
    )
    omega_r_rated: float = field(
        default=12.1 * RPM, metadata=_param("Rated rotor speed", "\\omega_{\\mathrm{r,rated}}", "rpm", 1 / RPM)
    )
    n_G: float = field(default=97.0, metadata=_param("Gear ratio", "n_G", ""))
    R: float = field(default=63.0, metadata=_param("Rotor radius", "R", "m"))
    J_r: float = field(default=38759227.0, metadata=_param("Inertia rotor", "J_r", "kg m^2"))
    J_g: float = field(default=534.116, metadata=_param("Inertia generator", "J_g", "kg m^2"))
    k_S: float = field(default=92214.0, metadata=_param("Torsional stiffness shaft", "k_S", "Nm/rad"))
    d_S: float = field(default=660.54, metadata=_param("Torsional damping", "d_S", "Nms/rad"))
    T_g_max: float = field(default=47402.91, metadata=_param("Max generator torque", "T_{\\mathrm{g,max}}", "Nm"))
    T_g_rate_max: float = field(default=15000.0, metadata=_param("Max generator torque rate", "T_{\\mathrm{g,rate,max}}", "Nm/s"))
    beta_rate_max: float = field(
        default=math.radians(8.0),
        metadata=_param("Max blade-pitch rate", "\\beta_{\\mathrm{r,rate,max}}", "deg/s", 180 / math.pi),
    )
    c_P_opt: float = field(default=0.482, metadata=_param("Peak power coefficient", "c_{\\mathrm{P,opt}}", ""))
    lambda_opt: float = field(default=7.55, metadata=_param("Tip-speed ratio at peak power coefficient", "\\lambda_{\\mathrm{opt}}", ""))
    #: Air density; NREL report (Jonkman et al. 2009, section 2), not in the paper's table.
    rho: float = field(default=1.225, metadata=_param("Air density", "\\rho", "kg/m^3", table=False))
    #: Lowest blade pitch the actuator goes to (fine pitch), 0 deg as in the paper.
    beta_min: float = field(default=0.0, metadata=_param("Minimum blade pitch", "\\beta_{\\mathrm{min}}", "deg", 180 / math.pi, table=False))
    #: Time constant of the generator-torque actuator (first-order lag, the converter's closed torque
    #: loop), the paper's Table I: tau_T_g,act = 0.3 s. Used by the models and the simulator.
    tau_T_g_act: float = field(default=0.3, metadata=_param("Generator-torque actuator time constant",
                                                              "\\tau_{T_g,\\mathrm{act}}", "s", table=False))

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool):
                raise TypeError(f"{f.name} must be a number, got {value!r} (a boolean)")
            if f.name == "beta_min":
                check_in_range(f.name, value, -BETA_MIN_LIMIT, BETA_MIN_LIMIT,
                               unit="rad (fine pitch within +/-10 deg)")
            else:
                check_positive(f.name, value)
            object.__setattr__(self, f.name, float(value))
        if not self.v_cut_in < self.v_rated < self.v_cut_out:
            raise ValueError(
                "wind speeds must satisfy v_cut_in < v_rated < v_cut_out, got "
                f"{self.v_cut_in:g}, {self.v_rated:g}, {self.v_cut_out:g} m/s"
            )
        if not self.omega_r_cut_in < self.omega_r_rated:
            raise ValueError(
                f"omega_r_cut_in must be below omega_r_rated = {self.omega_r_rated!r} rad/s, "
                f"got {self.omega_r_cut_in!r} rad/s"
            )
        if self.T_g_max < self.T_g_rated:
            raise ValueError(
                f"T_g_max must be at least T_g_rated = {self.T_g_rated!r} N m, got {self.T_g_max!r} N m"
            )
        if self.eta_el > 1:
            raise ValueError(f"eta_el must lie in (0, 1], got {self.eta_el!r}")

    @property
    def J_1DOF(self) -> float:
        """Inertia of the stiff drive train referred to the rotor, ``J_r + n_G**2 J_g`` (kg m^2)."""
        return self.J_r + self.n_G**2 * self.J_g

    @property
    def rotor_torque_rated(self) -> float:
        """Aerodynamic torque in rated operation, ``n_G T_g,rated`` (N m, low-speed shaft)."""
        return self.n_G * self.T_g_rated

    @property
    def k_S_low_speed(self) -> float:
        """Drive-train stiffness referred to the low-speed shaft, ``k_S n_G**2`` (N m/rad)."""
        return self.k_S * self.n_G**2

    @property
    def d_S_low_speed(self) -> float:
        """Drive-train damping referred to the low-speed shaft, ``d_S n_G**2`` (N m s/rad)."""
        return self.d_S * self.n_G**2


def nrel5mw(**changes) -> TurbineParameters:
    """The paper's NREL 5 MW parameters, optionally with some of them changed.

    Examples
    --------
    >>> nrel5mw().n_G
    97.0
    >>> nrel5mw(J_r=38677040.6).J_r   # ROSCO's rotor inertia instead of the paper's
    38677040.6
    """
    return TurbineParameters(**changes)


def turbine_table(params: TurbineParameters) -> list[dict]:
    """Rows of the paper's turbine table, generated from a parameter object.

    Each row has ``description``, ``symbol`` (LaTeX), ``value`` (in the paper's
    display unit) and ``unit``; parameters the paper's table does not list are
    left out.
    """
    rows = []
    for f in fields(params):
        meta = f.metadata
        if not meta.get("table", True):
            continue
        rows.append(
            {
                "description": meta["description"],
                "symbol": meta["symbol"],
                "value": getattr(params, f.name) * meta["scale"],
                "unit": meta["unit"],
                "name": f.name,
            }
        )
    return rows


# --------------------------------------------------------------------------------------
# Rotor performance table
# --------------------------------------------------------------------------------------

_OUTSIDE_POLICIES = ("refuse", "clamp")


class RotorPerformance:
    """Power, thrust and torque coefficients from a ROSCO-format table.

    Parameters
    ----------
    pitch : array_like
        Blade pitch grid in rad, strictly increasing.
    tsr : array_like
        Tip-speed-ratio grid, strictly increasing.
    cp, ct, cq : array_like
        Coefficient tables of shape ``(len(tsr), len(pitch))``.
    outside : {"refuse", "clamp"}
        What happens for a tip-speed ratio or pitch outside the table:
        ``"refuse"`` (default) raises :class:`ValueError` naming the value and
        the table's range; ``"clamp"`` evaluates at the nearest edge of the
        table (values and derivatives of the edge; documented, never silent in
        the sense that :attr:`outside` says so).
    source : str, optional
        Where the table came from (a path), for messages.

    Notes
    -----
    The coefficients are interpolated by bicubic interpolating splines
    (:class:`wtmrc.plant.bicubic.BicubicSpline`: not-a-knot, the spline of
    :class:`scipy.interpolate.RectBivariateSpline` with ``s=0``) in
    ``(tsr, pitch)``, so values at the grid points are the table's, and first
    and second derivatives are continuous. Each spline is built when its
    coefficient is first evaluated; a pickle holds the tables only.
    """

    def __init__(self, pitch, tsr, cp, ct, cq, *, outside: str = "refuse", source: str = "<arrays>"):
        self.pitch = check_increasing("pitch", pitch, min_length=4)
        self.tsr = check_increasing("tsr", tsr, min_length=4)
        shape = (self.tsr.size, self.pitch.size)
        self.cp = as_matrix("cp", cp, shape=shape)
        self.ct = as_matrix("ct", ct, shape=shape)
        self.cq = as_matrix("cq", cq, shape=shape)
        if outside not in _OUTSIDE_POLICIES:
            raise ValueError(f"outside must be one of {_OUTSIDE_POLICIES}, got {outside!r}")
        self.outside = outside
        self.source = str(source)
        self._splines: dict = {}  # "cp", "ct", "cq" -> its spline, built when first evaluated
        self._peaks: dict = {}  # beta_min -> fine_pitch_peak's result, kept: a campaign asks in every run

    def _spline(self, name: str):
        spline = self._splines.get(name)
        if spline is None:
            # layers: the spline here, so that its import of the validation adds no floor under this module
            from wtmrc.plant.bicubic import BicubicSpline

            spline = self._splines[name] = BicubicSpline(self.tsr, self.pitch, getattr(self, name))
        return spline

    def __getstate__(self) -> dict:
        """What a pickle holds: the tables and the policy, not the splines (rebuilt from the tables)."""
        state = self.__dict__.copy()
        state.pop("_splines", None)
        state.pop("_peaks", None)
        return state

    def __setstate__(self, state: dict) -> None:
        state = dict(state)
        state.pop("_splines", None)  # pickles of earlier versions held splines of another implementation
        self.__dict__.update(state)
        self._splines = {}
        self._peaks = {}

    # -- construction -------------------------------------------------------------------
    @classmethod
    def from_file(cls, path, *, outside: str = "refuse") -> "RotorPerformance":
        """Read a ROSCO-format ``Cp_Ct_Cq`` text file.

        The file has ``#`` comment lines naming the blocks: the pitch vector
        (deg), the TSR vector, the wind speed, then the power, thrust and
        torque coefficient tables (rows: TSR, columns: pitch).

        Raises
        ------
        ValueError
            Naming the file and the line when the file is malformed.
        FileNotFoundError
            If the file does not exist.
        """
        path = Path(path)
        text = path.read_text(encoding="utf-8", errors="replace")
        return cls._parse(text, str(path), outside=outside)

    @classmethod
    def nrel5mw(cls, *, outside: str = "refuse") -> "RotorPerformance":
        """The NREL 5 MW table shipped with the package (see ``wtmrc/data/NOTICE.md``)."""
        ref = resources.files("wtmrc").joinpath("data", "Cp_Ct_Cq.NREL5MW.txt")
        return cls._parse(ref.read_text(encoding="utf-8"), "wtmrc/data/Cp_Ct_Cq.NREL5MW.txt", outside=outside)

    @classmethod
    def _parse(cls, text: str, source: str, *, outside: str) -> "RotorPerformance":
        lines = text.splitlines()

        def numbers(lineno: int) -> np.ndarray:
            raw = lines[lineno].split()
            try:
                return np.array([float(tok) for tok in raw])
            except ValueError:
                bad = next(tok for tok in raw if not _is_float(tok))
                raise ValueError(f"{source}, line {lineno + 1}: {bad!r} is not a number") from None

        def find(keyword: str, start: int = 0) -> int:
            for k in range(start, len(lines)):
                if lines[k].lstrip().startswith("#") and keyword in lines[k].lower():
                    return k
            raise ValueError(f"{source}: no comment line containing {keyword!r} (is this a ROSCO Cp_Ct_Cq file?)")

        def next_data(k: int) -> int:
            k += 1
            while k < len(lines) and (not lines[k].strip()):
                k += 1
            if k >= len(lines) or lines[k].lstrip().startswith("#"):
                raise ValueError(f"{source}, line {k + 1}: expected a line of numbers")
            return k

        k_pitch = next_data(find("pitch angle vector"))
        pitch_deg = numbers(k_pitch)
        k_tsr = next_data(find("tsr vector", k_pitch))
        tsr = numbers(k_tsr)
        tables = {}
        start = k_tsr
        for name, keyword in (("cp", "power coefficient"), ("ct", "thrust coefficient"), ("cq", "torque coefficient")):
            k = next_data(find(keyword, start))
            rows = []
            for r in range(tsr.size):
                if k + r >= len(lines) or not lines[k + r].strip() or lines[k + r].lstrip().startswith("#"):
                    raise ValueError(
                        f"{source}, line {k + r + 1}: the {keyword} table ends after {r} rows, "
                        f"expected {tsr.size} (one per TSR value)"
                    )
                row = numbers(k + r)
                if row.size != pitch_deg.size:
                    raise ValueError(
                        f"{source}, line {k + r + 1}: {row.size} values, expected {pitch_deg.size} "
                        "(one per pitch angle)"
                    )
                rows.append(row)
            tables[name] = np.array(rows)
            start = k + tsr.size
        try:
            return cls(np.radians(pitch_deg), tsr, tables["cp"], tables["ct"], tables["cq"], outside=outside, source=source)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{source}: {exc}") from None

    def with_outside(self, outside: str) -> "RotorPerformance":
        """A copy of this table with another policy for points outside it."""
        return RotorPerformance(self.pitch, self.tsr, self.cp, self.ct, self.cq, outside=outside, source=self.source)

    # -- evaluation ---------------------------------------------------------------------
    @property
    def tsr_range(self) -> tuple[float, float]:
        return float(self.tsr[0]), float(self.tsr[-1])

    @property
    def pitch_range(self) -> tuple[float, float]:
        """Pitch range of the table in rad."""
        return float(self.pitch[0]), float(self.pitch[-1])

    def _prepare(self, tsr, pitch):
        tsr = np.asarray(tsr, dtype=float)
        pitch = np.asarray(pitch, dtype=float)
        lo_t, hi_t = self.tsr_range
        lo_p, hi_p = self.pitch_range
        if self.outside == "refuse":
            if np.any(~np.isfinite(tsr)) or np.any(tsr < lo_t) or np.any(tsr > hi_t):
                bad = tsr[~((tsr >= lo_t) & (tsr <= hi_t))].ravel()[0]
                raise ValueError(
                    f"tsr = {bad:g} lies outside the rotor-performance table [{lo_t:g}, {hi_t:g}] "
                    f"of {self.source} (outside='refuse')"
                )
            if np.any(~np.isfinite(pitch)) or np.any(pitch < lo_p) or np.any(pitch > hi_p):
                bad = pitch[~((pitch >= lo_p) & (pitch <= hi_p))].ravel()[0]
                raise ValueError(
                    f"pitch = {math.degrees(bad):g} deg lies outside the rotor-performance table "
                    f"[{math.degrees(lo_p):g}, {math.degrees(hi_p):g}] deg of {self.source} (outside='refuse')"
                )
            return tsr, pitch
        return np.clip(tsr, lo_t, hi_t), np.clip(pitch, lo_p, hi_p)

    def _eval(self, name, tsr, pitch, dtsr, dpitch):
        check_int_in_range("dtsr", dtsr, 0, 3)
        check_int_in_range("dpitch", dpitch, 0, 3)
        if isinstance(tsr, float) and isinstance(pitch, float):
            # one point (the root finders' case), inside the table: no arrays to check or clip (either
            # policy leaves it as it is); the spline's fast path, as below (a tenth of the time)
            (lo_t, hi_t), (lo_p, hi_p) = self.tsr_range, self.pitch_range
            if lo_t <= tsr <= hi_t and lo_p <= pitch <= hi_p:
                return float(self._spline(name)(float(tsr), float(pitch), dx=dtsr, dy=dpitch))
        tsr_c, pitch_c = self._prepare(tsr, pitch)
        if not (tsr_c.ndim or pitch_c.ndim):  # one point: the spline's fast path on floats
            return float(self._spline(name)(float(tsr_c), float(pitch_c), dx=dtsr, dy=dpitch))
        return self._spline(name)(tsr_c, pitch_c, dx=dtsr, dy=dpitch)

    def power_coefficient(self, tsr, pitch, *, dtsr: int = 0, dpitch: int = 0):
        """c_P (or its partial derivative of the given orders) at ``tsr``, ``pitch`` (rad)."""
        return self._eval("cp", tsr, pitch, dtsr, dpitch)

    def thrust_coefficient(self, tsr, pitch, *, dtsr: int = 0, dpitch: int = 0):
        """c_T (or its partial derivative) at ``tsr``, ``pitch`` (rad)."""
        return self._eval("ct", tsr, pitch, dtsr, dpitch)

    def torque_coefficient(self, tsr, pitch, *, dtsr: int = 0, dpitch: int = 0):
        """c_Q (or its partial derivative) at ``tsr``, ``pitch`` (rad)."""
        return self._eval("cq", tsr, pitch, dtsr, dpitch)

    def peak_power_coefficient(self) -> tuple[float, float, float]:
        """Largest c_P of the table: ``(c_P_max, tsr, pitch_rad)`` at a grid point."""
        k = np.unravel_index(np.argmax(self.cp), self.cp.shape)
        return float(self.cp[k]), float(self.tsr[k[0]]), float(self.pitch[k[1]])

    def ridge_pitch(self, tsr: float) -> float:
        """Pitch (rad) at which c_Q is largest for a given TSR (the ridge of the surface)."""
        grid = np.linspace(*self.pitch_range, 701)
        values = self.torque_coefficient(np.full_like(grid, tsr), grid)
        k = int(np.argmax(values))
        lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, grid.size - 1)]
        if lo == hi:
            return float(grid[k])
        dq = lambda b: self.torque_coefficient(tsr, b, dpitch=1)  # noqa: E731
        if dq(lo) * dq(hi) < 0:
            return brent(dq, lo, hi, xtol=1e-12)
        return float(grid[k])


def _is_float(tok: str) -> bool:
    try:
        float(tok)
    except ValueError:
        return False
    return True


# --------------------------------------------------------------------------------------
# Aerodynamic torque
# --------------------------------------------------------------------------------------


class Aerodynamics:
    """Aerodynamic rotor torque of eq. ``TorqueRotor`` and its partial derivatives.

    Parameters
    ----------
    params : TurbineParameters
        The turbine (uses ``rho`` and ``R``).
    performance : RotorPerformance, optional
        The rotor-performance table; the shipped NREL 5 MW table by default.
    """

    def __init__(self, params: TurbineParameters, performance: RotorPerformance | None = None):
        self.params = params
        self.performance = performance if performance is not None else RotorPerformance.nrel5mw()
        self._k = 0.5 * params.rho * math.pi * params.R**3
        self._rated = None  # (params, performance, rated wind speed): rated_wind_speed's result, kept

    def tip_speed_ratio(self, v, omega_r):
        """``lambda = omega_r R / v``."""
        return np.asarray(omega_r) * self.params.R / np.asarray(v)

    def rotor_torque(self, v, omega_r, beta):
        """``T_r(v, omega_r, beta)`` in N m (low-speed shaft); ``beta`` in rad."""
        v = np.asarray(v, dtype=float)
        lam = np.asarray(omega_r) * self.params.R / v
        out = self._k * v**2 * self.performance.torque_coefficient(lam, beta)
        return out if np.ndim(out) else float(out)

    def rotor_power(self, v, omega_r, beta):
        """Aerodynamic power ``T_r omega_r`` in W."""
        return self.rotor_torque(v, omega_r, beta) * np.asarray(omega_r)

    def rotor_torque_partials(self, v, omega_r, beta):
        """``(T_r, dT_r/dv, dT_r/domega_r, dT_r/dbeta)`` at one or many points.

        Units: N m, N m s/m, N m s/rad, N m/rad.
        """
        v = np.asarray(v, dtype=float)
        omega_r = np.asarray(omega_r, dtype=float)
        R = self.params.R
        lam = omega_r * R / v
        perf = self.performance
        cq = perf.torque_coefficient(lam, beta)
        dcq_dlam = perf.torque_coefficient(lam, beta, dtsr=1)
        dcq_dbeta = perf.torque_coefficient(lam, beta, dpitch=1)
        k = self._k
        torque = k * v**2 * cq
        d_v = k * (2.0 * v * cq - omega_r * R * dcq_dlam)
        d_omega = k * v * R * dcq_dlam
        d_beta = k * v**2 * dcq_dbeta
        return tuple(x if np.ndim(x) else float(x) for x in (torque, d_v, d_omega, d_beta))


# --------------------------------------------------------------------------------------
# Steady state
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class OperatingPoint:
    """A steady operating point of the stiff drive train (SI units, pitch in rad).

    ``generator_torque`` is the high-speed-shaft torque, ``rotor_torque`` the
    aerodynamic torque on the low-speed shaft; in steady state
    ``rotor_torque = n_G generator_torque``.
    """

    wind_speed: float
    rotor_speed: float
    pitch: float
    generator_torque: float
    rotor_torque: float
    generator_speed: float
    tsr: float
    dTr_dwind: float
    dTr_drotor_speed: float
    dTr_dpitch: float
    electrical_power: float

    @property
    def pitch_deg(self) -> float:
        return math.degrees(self.pitch)

    @classmethod
    def at(cls, aero: Aerodynamics, wind_speed: float, rotor_speed: float, pitch: float,
           generator_torque: float) -> "OperatingPoint":
        """The operating point of given wind, rotor speed, pitch (rad) and generator torque.

        The aerodynamic torque and its partial derivatives come from ``aero``; whether the
        point is a steady state (``rotor_torque = n_G generator_torque``) is the caller's
        business (:func:`operating_point` and
        :func:`wtmrc.plant.operating_strategy.strategy_operating_point` solve for one).
        """
        p = aero.params
        v, omega_r, beta, T_g = wind_speed, rotor_speed, pitch, generator_torque
        T_r, d_v, d_w, d_b = aero.rotor_torque_partials(v, omega_r, beta)
        return cls(
            wind_speed=float(v),
            rotor_speed=float(omega_r),
            pitch=float(beta),
            generator_torque=float(T_g),
            rotor_torque=float(T_r),
            generator_speed=float(omega_r * p.n_G),
            tsr=float(omega_r * p.R / v),
            dTr_dwind=float(d_v),
            dTr_drotor_speed=float(d_w),
            dTr_dpitch=float(d_b),
            electrical_power=float(p.eta_el * T_g * omega_r * p.n_G),
        )

    def as_json(self) -> dict:
        """The keys of ``wtmrc operating-points --json``."""
        return {
            "wind_speed": self.wind_speed,
            "pitch_deg": self.pitch_deg,
            "rotor_speed": self.rotor_speed,
            "generator_torque": self.generator_torque,
            "dTr_dpitch": self.dTr_dpitch,
            "dTr_drotor_speed": self.dTr_drotor_speed,
            "dTr_dwind": self.dTr_dwind,
        }


def _operating_point(aero: Aerodynamics, v: float, omega_r: float, beta: float, T_g: float) -> OperatingPoint:
    return OperatingPoint.at(aero, v, omega_r, beta, T_g)


def rated_wind_speed(aero: Aerodynamics) -> float:
    """Lowest wind speed at which the table delivers rated torque at rated rotor speed (m/s).

    The pitch may go down to the ridge of the c_Q surface, but not below ``beta_min``.

    This is where the full-load region of the model begins. It follows from the
    rotor-performance table, not from ``params.v_rated``: for the shipped NREL
    5 MW table it is about 11.45 m/s (the report's 11.4 m/s assumes c_P,max =
    0.482; the table's c_P,max is 0.466).

    The root is solved once per ``aero`` (for its ``params`` and ``performance``) and kept: a
    campaign asks for it thousands of times (every steady state, every estimator built).
    """
    p = aero.params
    perf = aero.performance
    kept = getattr(aero, "_rated", None)
    if kept is not None and kept[0] is p and kept[1] is perf:
        return kept[2]
    v = _rated_wind_speed(aero, p, perf)
    if isinstance(aero, Aerodynamics):
        aero._rated = (p, perf, v)
    return v


def _rated_wind_speed(aero, p, perf) -> float:
    omega = p.omega_r_rated

    def surplus(v):
        tsr = omega * p.R / v
        return aero.rotor_torque(v, omega, max(perf.ridge_pitch(tsr), p.beta_min)) - p.rotor_torque_rated

    lo = max(p.v_cut_in, omega * p.R / perf.tsr_range[1])
    # omega R / lo must not exceed the table's largest TSR by rounding (it did for
    # the IEA 15 MW table: 14.500000000000002 > 14.5 was refused)
    while omega * p.R / lo > perf.tsr_range[1]:
        lo = float(np.nextafter(lo, math.inf))
    hi = p.v_cut_out
    if surplus(hi) < 0:
        raise ValueError("the rotor-performance table never delivers rated torque below v_cut_out")
    return brent(surplus, lo, hi, xtol=1e-10)


def full_load_range(aero: Aerodynamics) -> tuple[float, float]:
    """The wind-speed range of the full-load region, ``[rated_wind_speed(aero), v_cut_out]`` (m/s)."""
    return rated_wind_speed(aero), aero.params.v_cut_out


def operating_point(aero, wind_speed: float, rotor_speed: float | None = None, generator_torque: float | None = None):
    """Steady state at ``wind_speed`` for a given rotor speed and generator torque.

    The pitch solves ``T_r(v, omega_r, beta) = n_G T_g`` on the feathering
    side of the c_Q ridge, and not below ``beta_min``. :func:`steady_state` is
    this function at rated speed and torque, restricted to the full-load region.

    Parameters
    ----------
    aero : wtmrc.plant.Aerodynamics
    wind_speed : float
        m/s, > 0.
    rotor_speed : float, optional
        rad/s; rated by default.
    generator_torque : float, optional
        N m (high-speed shaft); rated by default.

    Returns
    -------
    wtmrc.plant.OperatingPoint

    Raises
    ------
    ValueError
        If the table cannot deliver the torque at this speed and wind (too
        little wind, e.g. below rated for rated torque), or only with a pitch
        beyond the table, or the tip-speed ratio lies outside the table.
    """
    p = aero.params
    v = check_positive("wind_speed", wind_speed)
    omega = p.omega_r_rated if rotor_speed is None else check_positive("rotor_speed", rotor_speed)
    T_g = p.T_g_rated if generator_torque is None else check_positive("generator_torque", generator_torque, allow_zero=True)
    perf = aero.performance
    tsr = omega * p.R / v
    lo_t, hi_t = perf.tsr_range
    if not lo_t <= tsr <= hi_t:
        raise ValueError(
            f"tip-speed ratio {tsr:.4g} (wind_speed = {v:g} m/s, rotor_speed = {omega:.4g} rad/s) lies outside "
            f"the rotor-performance table [{lo_t:g}, {hi_t:g}]"
        )
    target = p.n_G * T_g
    beta_ridge = max(perf.ridge_pitch(tsr), p.beta_min)
    beta_hi = perf.pitch_range[1]

    def residual(beta):
        return aero.rotor_torque(v, omega, beta) - target

    if -1e-9 * target <= residual(beta_ridge) < 0:
        # at the rated wind speed itself (full_load_range's lower end) the torque
        # balance holds on the ridge up to the root finder's tolerance
        return _operating_point(aero, v, omega, beta_ridge, T_g)
    if residual(beta_ridge) < 0:
        raise ValueError(
            f"wind_speed = {v:g} m/s is too low: at rotor speed {omega:.4g} rad/s the rotor delivers at most "
            f"{aero.rotor_torque(v, omega, beta_ridge) / p.n_G:.6g} N m of generator torque, "
            f"{T_g:.6g} N m are asked (a full-load steady state needs more wind)"
        )
    if residual(beta_hi) > 0:
        raise ValueError(
            f"wind_speed = {v:g} m/s: the torque needs a pitch above the table's largest "
            f"{math.degrees(beta_hi):g} deg"
        )
    beta = brent(residual, beta_ridge, beta_hi, xtol=1e-14, rtol=1e-14)
    return _operating_point(aero, v, omega, beta, T_g)



def steady_state(aero: Aerodynamics, wind_speed: float) -> OperatingPoint:
    """Full-load steady state at ``wind_speed``: rated speed, rated torque, pitch from the table.

    The pitch solves ``T_r(v, omega_r,rated, beta) = n_G T_g,rated`` on the
    feathering side of the c_Q ridge (the branch a pitch-to-feather controller
    operates on), so the solution is unique; see :func:`operating_point`.

    Raises
    ------
    ValueError
        If ``wind_speed`` lies outside the full-load region
        :func:`full_load_range` (from the table's rated wind speed to
        ``v_cut_out``), or rated torque needs a pitch beyond the table.
    """
    lo, hi = full_load_range(aero)
    v = check_in_range("wind_speed", wind_speed, lo, hi, unit="m/s (the full-load region of this table)")
    return operating_point(aero, v)


def full_load_operating_points(aero: Aerodynamics, wind_speeds) -> list[OperatingPoint]:
    """:func:`steady_state` for each wind speed (all checked before any is solved)."""
    speeds = np.atleast_1d(np.asarray(wind_speeds, dtype=float))
    lo, hi = full_load_range(aero)
    for v in speeds:
        check_in_range("wind_speed", v, lo, hi, unit="m/s (the full-load region of this table)")
    return [steady_state(aero, float(v)) for v in speeds]


@dataclass(frozen=True)
class PowerCurve:
    """Steady-state curves from cut-in to cut-out (arrays over ``wind_speed``)."""

    wind_speed: np.ndarray
    rotor_speed: np.ndarray
    pitch: np.ndarray
    generator_torque: np.ndarray
    electrical_power: np.ndarray
    tsr: np.ndarray
    region: np.ndarray  # 2 below rated torque (partial load), 3 full load


def power_curve(aero: Aerodynamics, wind_speeds=None) -> PowerCurve:
    """Steady-state power curve from cut-in to cut-out.

    Full load (``v >= rated_wind_speed(aero)``): :func:`steady_state`.
    Partial load: the pitch is ``beta_min`` and the generator follows the
    optimal-TSR torque law, so the rotor runs at the table's optimal TSR along
    ``beta_min``, ``omega_r = lambda* v / R``, limited to ``[omega_r,cut_in,
    omega_r,rated]``; the generator torque balances the aerodynamic torque
    (``T_g = T_r / n_G``). This simple law has no separate region 1.5 / 2.5.
    Near cut-in, the cut-in rotor speed gives a TSR slightly beyond the
    table's largest (15.2 against 14.5 at 3 m/s); there the coefficients of
    the table's edge are used (``outside="clamp"``), for this curve only.
    """
    p = aero.params
    if wind_speeds is None:
        wind_speeds = np.linspace(p.v_cut_in, p.v_cut_out, 221)
    speeds = np.atleast_1d(np.asarray(wind_speeds, dtype=float))
    for v in speeds:
        check_in_range("wind_speed", v, p.v_cut_in, p.v_cut_out, unit="m/s (cut-in..cut-out)")
    v_full = rated_wind_speed(aero)
    partial = Aerodynamics(p, aero.performance.with_outside("clamp"))
    _, tsr_opt, _ = fine_pitch_peak(aero.performance, p.beta_min)
    out = {k: np.empty(speeds.size) for k in ("omega", "beta", "tg", "pel", "tsr", "region")}
    for n, v in enumerate(speeds):
        if v >= v_full:
            op = steady_state(aero, v)
            omega, beta, T_g, region = op.rotor_speed, op.pitch, op.generator_torque, 3
        else:
            omega = min(max(tsr_opt * v / p.R, p.omega_r_cut_in), p.omega_r_rated)
            beta = p.beta_min
            T_g = min(partial.rotor_torque(v, omega, beta) / p.n_G, p.T_g_rated)
            region = 2
        out["omega"][n], out["beta"][n], out["tg"][n] = omega, beta, T_g
        out["pel"][n] = p.eta_el * T_g * omega * p.n_G
        out["tsr"][n] = omega * p.R / v
        out["region"][n] = region
    return PowerCurve(speeds, out["omega"], out["beta"], out["tg"], out["pel"], out["tsr"], out["region"].astype(int))


def fine_pitch_peak(perf: RotorPerformance, beta_min: float) -> tuple[float, float, float]:
    """Largest c_P along ``pitch = beta_min``: ``(c_P,max, lambda*, beta_min)``.

    Searched on 2001 tip-speed ratios spanning the table (finer than its 0.5 grid). The
    partial-load laws (:func:`power_curve`, the optimal-mode constant of
    :func:`wtmrc.plant.operating_strategy.optimal_mode_constant`) run at this peak.
    """
    key = float(beta_min)
    peak = perf._peaks.get(key)
    if peak is None:
        grid = np.linspace(*perf.tsr_range, 2001)
        cp = perf.power_coefficient(grid, np.full_like(grid, beta_min))
        k = int(np.argmax(cp))
        peak = perf._peaks[key] = (float(cp[k]), float(grid[k]), float(beta_min))
    return peak


def report_steady_state() -> list[dict]:
    """The NREL report's region-3 steady-state table (Jonkman et al. 2009, Table 7-2).

    Returns rows with ``wind_speed`` (m/s), ``rotor_speed_rpm``, ``pitch_deg`` and
    ``dP_dpitch`` (W/rad; the report tabulates it in units of 1e6 W/rad). Reference values
    for comparison only; see ``wtmrc/data/NOTICE.md``.
    """
    ref = resources.files("wtmrc").joinpath("data", "nrel5mw_report_steady_state.csv")
    rows = []
    lines = [ln for ln in ref.read_text(encoding="utf-8").splitlines() if ln and not ln.startswith("#")]
    for rec in csv.DictReader(lines):
        rows.append(
            {
                "wind_speed": float(rec["wind_speed_m_s"]),
                "rotor_speed_rpm": float(rec["rotor_speed_rpm"]),
                "pitch_deg": float(rec["pitch_deg"]),
                "dP_dpitch": float(rec["dP_dpitch_MW_per_rad"]) * 1e6,
            }
        )
    return rows


def steady_state_comparison(aero: Aerodynamics, wind_speeds=None) -> list[dict]:
    """Steady-state pitch and pitch sensitivity from the table against the NREL report.

    For each wind speed of the report's Table 7-2 inside the full-load region
    of ``aero`` (or the given subset): ``wind_speed``, ``pitch_report_deg``,
    ``pitch_deg`` (this model), ``pitch_difference_deg`` (model - report),
    ``dP_dpitch_report`` and ``dP_dpitch`` (W/rad, ``dT_r/dbeta * omega_r``)
    and their ratio ``dP_dpitch_ratio`` (model / report).
    """
    lo, hi = full_load_range(aero)
    rows = []
    for ref in report_steady_state():
        v = ref["wind_speed"]
        if not lo <= v <= hi or (wind_speeds is not None and v not in wind_speeds):
            continue
        op = steady_state(aero, v)
        dP = op.dTr_dpitch * op.rotor_speed
        rows.append(
            {
                "wind_speed": v,
                "pitch_report_deg": ref["pitch_deg"],
                "pitch_deg": op.pitch_deg,
                "pitch_difference_deg": op.pitch_deg - ref["pitch_deg"],
                "dP_dpitch_report": ref["dP_dpitch"],
                "dP_dpitch": dP,
                "dP_dpitch_ratio": dP / ref["dP_dpitch"],
            }
        )
    return rows


def pitch_comparison(aero: Aerodynamics, reference_deg) -> list[dict]:
    """Steady-state pitch from the table against reference values (any turbine).

    Parameters
    ----------
    aero : Aerodynamics
    reference_deg : mapping
        Wind speed (m/s, inside the full-load region) -> reference pitch (deg).

    Returns
    -------
    list of dict
        ``wind_speed``, ``pitch_deg`` (this model), ``pitch_reference_deg`` and
        ``pitch_difference_deg`` (model - reference), in the order given.
    """
    rows = []
    for v, ref in dict(reference_deg).items():
        pitch = steady_state(aero, v).pitch_deg
        ref = check_finite("reference pitch", ref)
        rows.append({"wind_speed": float(v), "pitch_deg": pitch, "pitch_reference_deg": ref,
                     "pitch_difference_deg": pitch - ref})
    return rows


_AERO_CACHE: dict = {}  # TurbineParameters -> Aerodynamics with the shipped table


def default_aerodynamics(params):
    """``Aerodynamics(params)`` (the shipped table), read once per parameter set."""
    aero = _AERO_CACHE.get(params)
    if aero is None:
        if len(_AERO_CACHE) >= 16:
            _AERO_CACHE.clear()
        aero = _AERO_CACHE[params] = Aerodynamics(params)
    return aero
