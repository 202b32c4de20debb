"""Turbines as data: TOML turbine files, the shipped ones, and their loader.

A turbine file holds everything the models, scenarios and designs need for one
turbine, each quantity with its unit and source:

* ``[parameters]``: the fields of :class:`wtmrc.plant.TurbineParameters`
  (SI units, checked against :data:`PARAMETER_UNITS`);
* ``table``: the path of a ROSCO-format ``Cp_Ct_Cq`` file, relative to the
  turbine file's folder, or absolute, or ``"wtmrc:NAME"`` for a table shipped with
  the package (:data:`PACKAGE_DATA`, e.g. ``"wtmrc:Cp_Ct_Cq.NREL5MW.txt"``);
* ``discon`` (optional): the turbine's DISCON parameter file (ROSCO's ``DISCON.IN``), named as
  ``table`` is (``"wtmrc:rosco/NREL5MW_DISCON.IN"`` for a shipped one); the ``rosco`` controller of
  :mod:`wtmrc.study.registry` runs NREL's ROSCO library with it;
* ``hub_height`` (m), ``tau_T_g_act`` (the generator-torque actuator time
  constant, s), ``dt`` (the simulation step, s);
* ``[rules]``: the premise wind speeds of the Takagi-Sugeno rules (m/s);
* ``[iec]``: the IEC 61400-1 class and turbulence category of the scenarios;
* ``wind_field`` (optional, default ``"point"``) and ``wind_field_source``: what the rotor of a
  turbulent run sees unless a run says otherwise (:data:`wtmrc.plant.WIND_FIELDS`,
  :func:`wtmrc.plant.plant_wind`), and why;
* ``[baseline]``: ROSCO's pitch-loop tuning inputs ``omega_n`` (rad/s), ``zeta``, and
  ``constant_power`` (optional, default ``false``): ROSCO's ``VS_ConstPower`` for this
  turbine, whether its ROSCO controller holds the power constant above rated (ROSCO's
  tuning then adds the torque law's term to the plant, see
  :func:`wtmrc.control.tune_pitch_pi` with ``schedule="rosco"``);
* ``[design.omega_r]`` and ``[design.torque]``: the two columns of the paper's
  Table I (``tau_omega_r``, ``tau_T_g``, ``alpha_min``, ``alpha_max``,
  ``theta``, ``gamma``).

Files are read with the standard library's :mod:`tomllib`. Every error names
the file, the key, the value and what is allowed (:class:`TurbineFileError`, a
:class:`ValueError`). :func:`to_toml` writes a file that :func:`load_turbine`
reads back to an equal :class:`Turbine` (a shipped table by its package
reference, any other table by its absolute path, so the text can be saved anywhere and,
for the shipped turbines, read on any machine). Shipped: ``nrel5mw`` (the paper's turbine) and
``iea15mw`` (IEA-15-240-RWT); see ``wtmrc/data/NOTICE.md`` for provenance.
"""

from __future__ import annotations

import hashlib
import json
import math
import tomllib
from dataclasses import dataclass, field, fields
from importlib import resources
from pathlib import Path

from wtmrc._validation import check_finite, check_in_range, check_positive
from wtmrc.exceptions import TurbineFileError
from wtmrc.plant.turbine import Aerodynamics, RotorPerformance, TurbineParameters
from wtmrc.plant.wind import IECClass, check_wind_field

__all__ = [
    "PACKAGE_DATA",
    "PARAMETER_UNITS",
    "SHIPPED",
    "Turbine",
    "list_turbines",
    "load_turbine",
    "resolve_table",
    "table_reference",
    "to_toml",
    "turbine_digest",
    "turbine_identity",
]

#: Names of the shipped turbine files (``wtmrc/data/<name>.toml``).
SHIPPED = ("nrel5mw", "iea15mw", "nrel5mw-ccblade")

#: The SI unit each TurbineParameters field must be given in ("-" = dimensionless).
PARAMETER_UNITS = {
    "P_el_rated": "W", "eta_el": "-", "T_g_rated": "N m", "omega_g_rated": "rad/s",
    "P_mech_rated": "W", "v_cut_in": "m/s", "v_rated": "m/s", "v_cut_out": "m/s",
    "omega_r_cut_in": "rad/s", "omega_r_rated": "rad/s", "n_G": "-", "R": "m",
    "J_r": "kg m^2", "J_g": "kg m^2", "k_S": "N m/rad", "d_S": "N m s/rad",
    "T_g_max": "N m", "T_g_rate_max": "N m/s", "beta_rate_max": "rad/s",
    "c_P_opt": "-", "lambda_opt": "-", "rho": "kg/m^3", "beta_min": "rad",
}

#: Top-level quantities (``{value, unit, source}``) and their units.
_QUANTITIES = {"hub_height": "m", "tau_T_g_act": "s", "dt": "s"}

#: Keys of the two design tables and which of them may be absent.
_DESIGN_KEYS = {
    "omega_r": ("tau_omega_r", "alpha_min", "alpha_max", "theta", "gamma"),
    "torque": ("tau_omega_r", "tau_T_g", "alpha_min", "alpha_max", "theta", "gamma"),
}

_TOP_KEYS = ("format", "name", "title", "description", "table", "table_source", "discon", "hub_height",
             "tau_T_g_act", "dt", "rules", "iec", "wind_field", "wind_field_source", "baseline", "design",
             "parameters")


@dataclass(frozen=True, eq=False)
class Turbine:
    """One turbine description (see the module docstring); SI units.

    Attributes
    ----------
    name, title, description : str
    params : TurbineParameters
    table : pathlib.Path
        Absolute path of the ROSCO-format rotor-performance file.
    table_source : str
        Where the table comes from.
    hub_height, tau_T_g_act, dt : float
        m, s, s.
    rules : tuple of float
        Premise wind speeds of the TS rules, m/s.
    iec_class, iec_category : str
    wind_field : {"point", "rotor-effective"}
        What the rotor of a turbulent run sees when the run does not say (``"point"``, the
        hub-height series, unless the file sets ``wind_field``); its reason is
        ``sources["wind_field"]``.
    baseline : dict
        ``omega_n`` (rad/s) and ``zeta`` of ROSCO's pitch-loop tuning.
    constant_power : bool
        ROSCO's ``VS_ConstPower`` for this turbine (``[baseline] constant_power``): ``True`` when
        its ROSCO controller runs constant power above rated, as ROSCO's NREL 5 MW one does.
    design : dict
        ``{"omega_r": {...}, "torque": {...}}``: the Table I columns as the file gives them
        (numbers only; :func:`wtmrc.design.design_specs_for` makes the design specifications
        and D-regions of them, :mod:`wtmrc.study.registry` the controllers).
    sources : dict
        ``key -> source`` for every quantity (parameters by field name).
    discon : pathlib.Path or None
        Absolute path of the turbine's DISCON parameter file (ROSCO's ``DISCON.IN``), if it names one.
    """

    name: str
    title: str
    params: TurbineParameters
    table: Path
    hub_height: float
    tau_T_g_act: float
    dt: float
    rules: tuple
    iec_class: str
    iec_category: str
    baseline: dict
    design: dict
    description: str = ""
    table_source: str = ""
    sources: dict = field(default_factory=dict)
    constant_power: bool = False
    discon: Path | None = None
    wind_field: str = "point"

    @property
    def rotor_diameter(self) -> float:
        """``2 R`` in m."""
        return 2.0 * self.params.R

    def performance(self, outside: str = "refuse") -> RotorPerformance:
        """The rotor-performance table (read from :attr:`table`)."""
        return RotorPerformance.from_file(self.table, outside=outside)

    def aero(self) -> Aerodynamics:
        """:class:`~wtmrc.plant.Aerodynamics` of this turbine and its table.

        Built once per :class:`Turbine` object and then returned again (it is immutable), so
        that what the simulator caches per table (the rules' operating points) is found again.
        """
        aero = self.__dict__.get("_aero")
        if aero is None:
            aero = self.__dict__["_aero"] = Aerodynamics(self.params, self.performance())
        return aero

    def simulation_options(self) -> dict:
        """Keyword arguments of :func:`wtmrc.sim.simulate` for this turbine:
        ``params``, ``aero``, ``dt``, ``tau_T_g_act``."""
        return {"params": self.params, "aero": self.aero(), "dt": self.dt, "tau_T_g_act": self.tau_T_g_act}

    def wind_options(self) -> dict:
        """Keyword arguments of :func:`wtmrc.plant.extreme_operating_gust` for this turbine:
        ``wind_class``, ``category``, ``hub_height``, ``rotor_diameter``."""
        return {"wind_class": self.iec_class, "category": self.iec_category, "hub_height": self.hub_height,
                "rotor_diameter": self.rotor_diameter}

    def __eq__(self, other) -> bool:
        if not isinstance(other, Turbine):
            return NotImplemented
        return all(getattr(self, f.name) == getattr(other, f.name) for f in fields(self))

    __hash__ = object.__hash__

    def __repr__(self) -> str:
        return f"Turbine(name={self.name!r}, title={self.title!r}, table={str(self.table)!r})"


# --------------------------------------------------------------------------------------
# Reading
# --------------------------------------------------------------------------------------


#: Prefix of a table shipped with the package, in a turbine file's ``table`` (``"wtmrc:NAME"``).
PACKAGE_DATA = "wtmrc:"


def _data_dir() -> Path:
    return Path(str(resources.files("wtmrc").joinpath("data")))


def _shipped_path(name: str) -> Path:
    return _data_dir() / f"{name}.toml"


def table_reference(table: Path) -> str:
    """How a turbine file names ``table`` (or its ``discon`` file): ``"wtmrc:NAME"`` for a file shipped
    in the package's data (``"wtmrc:rosco/NAME"`` in a subfolder), else its absolute path."""
    table = Path(table).resolve()
    try:
        return PACKAGE_DATA + table.relative_to(_data_dir().resolve()).as_posix()
    except ValueError:
        return str(table)


def resolve_table(reference: str, folder: Path) -> Path:
    """The file a turbine file's ``table`` names: a shipped table, or a path relative to ``folder``."""
    if reference.startswith(PACKAGE_DATA):
        return _data_dir() / reference[len(PACKAGE_DATA):]
    table = Path(reference)
    return table if table.is_absolute() else (folder / table).resolve()


def list_turbines() -> list[dict]:
    """The shipped turbines: ``[{"name", "title", "path"}, ...]``."""
    out = []
    for name in SHIPPED:
        t = load_turbine(name)
        out.append({"name": name, "title": t.title, "path": str(_shipped_path(name))})
    return out


def load_turbine(name_or_path) -> Turbine:
    """Load a shipped turbine by name (``"nrel5mw"``, ``"iea15mw"``) or a turbine file by path.

    Raises
    ------
    TurbineFileError
        If the file is not valid TOML or a key is missing, unknown, of the wrong
        type or unit, or its value is not allowed (the message names the key).
    ValueError
        If ``name_or_path`` is neither a shipped name nor an existing file.
    """
    if isinstance(name_or_path, Turbine):
        return name_or_path
    text_name = str(name_or_path)
    if text_name in SHIPPED:
        path = _shipped_path(text_name)
    else:
        path = Path(text_name)
        if not path.is_file():
            raise ValueError(
                f"turbine {text_name!r} is neither a shipped turbine ({', '.join(SHIPPED)}) nor a file"
            )
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise TurbineFileError(f"{path}: not a valid TOML file: {exc}") from None
    except UnicodeDecodeError:
        raise TurbineFileError(f"{path}: not a UTF-8 text file") from None
    return _from_dict(data, path)


def _err(path, key, message) -> TurbineFileError:
    return TurbineFileError(f"{path}: {key}: {message}")


def _table(data, key, path) -> dict:
    value = data.get(key)
    if not isinstance(value, dict):
        raise _err(path, key, f"must be a table, got {value!r}")
    return value


def _number(value, key, path, *, positive=False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise _err(path, key, f"must be a number, got {value!r}")
    try:
        return check_positive(key, value) if positive else check_finite(key, value)
    except (TypeError, ValueError) as exc:  # a wrong type in the file too
        raise TurbineFileError(f"{path}: {exc}") from None


def _string(value, key, path) -> str:
    if not isinstance(value, str):
        raise _err(path, key, f"must be a string, got {value!r}")
    return value


def _check_keys(table, allowed, key, path, required=()):
    unknown = sorted(set(table) - set(allowed))
    if unknown:
        raise _err(path, f"{key}.{unknown[0]}" if key else unknown[0],
                   f"unknown key; allowed are {', '.join(allowed)}")
    for k in required:
        if k not in table:
            raise _err(path, f"{key}.{k}" if key else k, "is missing")


def _quantity(table, key, unit, path, sources, *, positive=True) -> float:
    """A ``{value, unit, source}`` inline table; checks the unit."""
    q = table[key.split(".")[-1]]
    if not isinstance(q, dict):
        raise _err(path, key, f"must be a table {{value = ..., unit = {unit!r}, source = ...}}, got {q!r}")
    _check_keys(q, ("value", "unit", "source"), key, path, required=("value", "unit"))
    got_unit = _string(q["unit"], f"{key}.unit", path)
    if got_unit != unit:
        raise _err(path, f"{key}.unit", f"must be {unit!r} (SI), got {got_unit!r}")
    if "source" in q:
        sources[key] = _string(q["source"], f"{key}.source", path)
    return _number(q["value"], f"{key}.value", path, positive=positive)


def _design_table(data: dict, path: Path, sources: dict) -> dict:
    """The file's ``[design]`` tables, checked: ``{design name: {key: number}}``; their sources go into ``sources``."""
    des = _table(data, "design", path)
    _check_keys(des, tuple(_DESIGN_KEYS), "design", path, required=tuple(_DESIGN_KEYS))
    design = {}
    for dname, keys in _DESIGN_KEYS.items():
        d = _table(des, dname, path)
        _check_keys(d, keys + ("source",), f"design.{dname}", path, required=keys)
        design[dname] = {k: _number(d[k], f"design.{dname}.{k}", path, positive=True) for k in keys}
        if "source" in d:
            sources[f"design.{dname}"] = _string(d["source"], f"design.{dname}.source", path)
    for dname, d in design.items():  # the numbers of a D-region (wtmrc.design builds it)
        if d["alpha_min"] >= d["alpha_max"]:
            raise _err(path, f"design.{dname}", f"alpha_min must be smaller than alpha_max, got alpha_min = "
                                                f"{d['alpha_min']:g} >= alpha_max = {d['alpha_max']:g}")
        try:
            check_in_range("theta", d["theta"], 0.0, math.pi / 2, low_open=True, unit="rad")
        except (TypeError, ValueError) as exc:  # a wrong type in the file too
            raise _err(path, f"design.{dname}", str(exc)) from None
    return design


def _from_dict(data: dict, path: Path) -> Turbine:
    required = ("format", "name", "title", "table", "hub_height", "tau_T_g_act", "dt", "rules", "iec",
                "baseline", "design", "parameters")
    _check_keys(data, _TOP_KEYS, "", path, required=required)
    if data["format"] != 1 or isinstance(data["format"], bool):
        raise _err(path, "format", f"must be 1 (the only turbine-file format), got {data['format']!r}")
    sources: dict = {}
    name = _string(data["name"], "name", path)
    title = _string(data["title"], "title", path)
    description = _string(data.get("description", ""), "description", path)
    table_source = _string(data.get("table_source", ""), "table_source", path)
    table = resolve_table(_string(data["table"], "table", path), path.parent)
    if not table.is_file():
        raise _err(path, "table", f"no file {str(table)!r} (a relative path is relative to the turbine file's "
                                  f"folder; {PACKAGE_DATA}NAME names a table shipped with wtmrc)")
    discon = None
    if "discon" in data:
        discon = resolve_table(_string(data["discon"], "discon", path), path.parent)
        if not discon.is_file():
            raise _err(path, "discon", f"no file {str(discon)!r} (a relative path is relative to the turbine "
                                       f"file's folder; {PACKAGE_DATA}rosco/NAME names a file shipped with wtmrc)")
    scalars = {k: _quantity(data, k, unit, path, sources) for k, unit in _QUANTITIES.items()}
    if scalars["dt"] > 0.05:
        raise _err(path, "dt.value", f"must be <= 0.05 s, got {scalars['dt']!r}")

    rules_t = _table(data, "rules", path)
    _check_keys(rules_t, ("wind_speeds", "source"), "rules", path, required=("wind_speeds",))
    speeds = rules_t["wind_speeds"]
    if not isinstance(speeds, list) or not speeds:
        raise _err(path, "rules.wind_speeds", f"must be a non-empty list of wind speeds in m/s, got {speeds!r}")
    rules = tuple(_number(v, f"rules.wind_speeds[{k}]", path, positive=True) for k, v in enumerate(speeds))
    if any(b <= a for a, b in zip(rules, rules[1:])):
        raise _err(path, "rules.wind_speeds", f"must be strictly increasing, got {list(rules)!r}")
    if "source" in rules_t:
        sources["rules"] = _string(rules_t["source"], "rules.source", path)

    iec = _table(data, "iec", path)
    _check_keys(iec, ("class", "category", "source"), "iec", path, required=("class", "category"))
    iec_class = _string(iec["class"], "iec.class", path)
    iec_category = _string(iec["category"], "iec.category", path)

    try:
        IECClass(iec_class, iec_category)
    except (TypeError, ValueError) as exc:  # a wrong type in the file too
        raise _err(path, "iec", str(exc)) from None
    if "source" in iec:
        sources["iec"] = _string(iec["source"], "iec.source", path)

    try:
        wind_field = check_wind_field(data.get("wind_field", "point"))
    except (TypeError, ValueError) as exc:  # a wrong type in the file too
        raise _err(path, "wind_field", str(exc)) from None
    if "wind_field_source" in data:
        sources["wind_field"] = _string(data["wind_field_source"], "wind_field_source", path)

    base = _table(data, "baseline", path)
    _check_keys(base, ("omega_n", "zeta", "constant_power", "source"), "baseline", path,
                required=("omega_n", "zeta"))
    baseline = {k: _number(base[k], f"baseline.{k}", path, positive=True) for k in ("omega_n", "zeta")}
    constant_power = base.get("constant_power", False)
    if not isinstance(constant_power, bool):
        raise _err(path, "baseline.constant_power", f"must be true or false, got {constant_power!r}")
    if "source" in base:
        sources["baseline"] = _string(base["source"], "baseline.source", path)

    design = _design_table(data, path, sources)

    par = _table(data, "parameters", path)
    _check_keys(par, tuple(PARAMETER_UNITS), "parameters", path, required=tuple(PARAMETER_UNITS))
    values = {k: _quantity(par, f"parameters.{k}", unit, path, sources, positive=False)
              for k, unit in PARAMETER_UNITS.items()}
    try:
        params = TurbineParameters(**values, tau_T_g_act=scalars["tau_T_g_act"])  # top-level key of the file
    except (TypeError, ValueError) as exc:  # a wrong type in the file too
        raise _err(path, "parameters", str(exc)) from None
    return Turbine(name=name, title=title, description=description, params=params, table=table,
                   table_source=table_source, rules=rules, iec_class=iec_class, iec_category=iec_category,
                   baseline=baseline, constant_power=constant_power, design=design, sources=sources,
                   discon=discon, wind_field=wind_field, **scalars)


# --------------------------------------------------------------------------------------
# Writing
# --------------------------------------------------------------------------------------


def _s(text: str) -> str:
    return json.dumps(text, ensure_ascii=False)


def _f(x: float) -> str:
    return repr(float(x))


def _q(value, unit, source) -> str:
    items = [f"value = {_f(value)}", f"unit = {_s(unit)}"]
    if source:
        items.append(f"source = {_s(source)}")
    return "{ " + ", ".join(items) + " }"


def turbine_identity(turbine) -> dict:
    """What a result on ``turbine`` depends on: its file (:func:`to_toml`) and the sha256 of its
    rotor-performance table's bytes, so that two turbines of the same parameters but other tables
    (``nrel5mw`` and ``nrel5mw-ccblade``) differ. The design cache's key holds it."""
    t = load_turbine(turbine)
    return {"turbine": to_toml(t), "table_sha256": hashlib.sha256(Path(t.table).read_bytes()).hexdigest()}


def turbine_digest(turbine) -> str:
    """:func:`turbine_identity` as a short hash (16 hex digits), for the settings of a campaign."""
    text = json.dumps(turbine_identity(turbine), sort_keys=True)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def to_toml(turbine: Turbine) -> str:
    """A turbine file (TOML text) that :func:`load_turbine` reads back to an equal turbine.

    A table shipped with the package is written as its package reference (``"wtmrc:NAME"``),
    any other table as its absolute path, so the text may be saved in any folder.
    """
    t = load_turbine(turbine)
    src = t.sources
    out = [
        f"# wtmrc turbine file: {t.title}. SI units; every quantity is {{ value, unit, source }}.",
        "format = 1",
        f"name = {_s(t.name)}",
        f"title = {_s(t.title)}",
    ]
    if t.description:
        out.append(f"description = {_s(t.description)}")
    out.append(f"table = {_s(table_reference(t.table))}")
    if t.table_source:
        out.append(f"table_source = {_s(t.table_source)}")
    if t.discon is not None:
        out.append(f"discon = {_s(table_reference(t.discon))}")
    for k, unit in _QUANTITIES.items():
        out.append(f"{k} = {_q(getattr(t, k), unit, src.get(k))}")
    if t.wind_field != "point":  # written only when set, so that the text of a turbine without it stays as it was
        out.append(f"wind_field = {_s(t.wind_field)}")
        if "wind_field" in src:
            out.append(f"wind_field_source = {_s(src['wind_field'])}")
    out += ["", "[rules]", "wind_speeds = [" + ", ".join(_f(v) for v in t.rules) + "]"]
    if "rules" in src:
        out.append(f"source = {_s(src['rules'])}")
    out += ["", "[iec]", f"class = {_s(t.iec_class)}", f"category = {_s(t.iec_category)}"]
    if "iec" in src:
        out.append(f"source = {_s(src['iec'])}")
    out += ["", "[baseline]"] + [f"{k} = {_f(v)}" for k, v in t.baseline.items()]
    if t.constant_power:  # written only when set, so that the text of a turbine without it stays as it was
        out.append("constant_power = true")
    if "baseline" in src:
        out.append(f"source = {_s(src['baseline'])}")
    for dname, keys in _DESIGN_KEYS.items():
        out += ["", f"[design.{dname}]"] + [f"{k} = {_f(t.design[dname][k])}" for k in keys]
        if f"design.{dname}" in src:
            out.append(f"source = {_s(src[f'design.{dname}'])}")
    out += ["", "[parameters]"]
    for k, unit in PARAMETER_UNITS.items():
        out.append(f"{k} = {_q(getattr(t.params, k), unit, src.get(f'parameters.{k}'))}")
    return "\n".join(out) + "\n"
