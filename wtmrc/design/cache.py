"""The design cache: controllers and ``wtmrc design`` results kept on disk, verified again when loaded.

Synthesising a controller takes seconds (``wtmrc simulate turbulent`` spent
2.6 of its 3.4 s on it); the result is a pure function of what went in. This
module keeps it in the user's cache folder and gives it back, verified.

What is cached
--------------
* :func:`controller`: a named :class:`~wtmrc.design.MRCController`, for the
  NREL 5 MW with the package's defaults or for a :class:`wtmrc.plant.Turbine`
  with its own designs; the registry (:func:`wtmrc.study.registry.mrc`, so
  ``wtmrc simulate`` and ``wtmrc montecarlo``) goes through it.
* :func:`controller_designs`: :func:`wtmrc.design.formulation_designs` (the
  rotor-speed design, the torque design and their combination) of one
  formulation: what ``wtmrc design`` prints and writes.

Only results that passed their own verification are stored.

The key
-------
An entry's file name is a sha256 of its key, a JSON object with: the kind of
entry, the controller name (the formulation for designs), the solver, the formulation and the values of the
two :class:`~wtmrc.design.DesignSpec` (Table I, or the turbine's), the turbine
data (the text of its TOML file and the sha256 of its rotor-performance table;
or the NREL 5 MW parameters of :func:`wtmrc.plant.nrel5mw`), the package
version and a sha256 of the package's own files (its ``.py`` sources and
``data/``), so that a changed synthesis code never returns an old result, even
under an unchanged version number. The key is also stored in the entry and
compared when it is read.

Verification when loaded
------------------------
An entry is trusted only after it passed again, in numpy
(:func:`wtmrc.design.verify`):

* a :func:`controller_designs` entry: both designs' LMIs (with their stored
  ``X_c``, ``X`` and ``gamma``) and closed-loop eigenvalues, and the combined
  controller's analysis LMI with its ``X_c``, exactly as the design checked
  them;
* a :func:`controller` entry: the closed-loop eigenvalues of every active pair
  ``(i, j)`` of its TS plant with its gains ``K`` against the D-region of its
  two specifications (the :class:`~wtmrc.design.MRCController` carries no
  Lyapunov matrix, so its LMI certificate is that of the design, which only
  verified controllers pass to the cache), its shapes and finite values.

An entry that cannot be read, is cut short, has a wrong checksum, another key
(a stale version), fails to unpickle or fails its verification is recomputed
and rewritten; reading the cache never raises. Entries are pickles written
atomically (:func:`wtmrc._io.atomic_write`) by this user into this user's cache
folder, which is trusted like the installed package itself.

Where, and how to turn it off
-----------------------------
The folder is ``platformdirs.user_cache_dir("wtmrc")`` (Linux:
``~/.cache/wtmrc``), or ``$WTMRC_CACHE_DIR`` when that is set. The
environment variable ``WTMRC_NO_CACHE=1`` turns the cache off, as does
``--no-cache`` on the commands that design (``design``, ``simulate``,
``montecarlo``) and the :func:`disabled` context. Deleting the folder is always
safe. ``python3 dev.py book``, ``test`` and ``chapter`` point ``WTMRC_CACHE_DIR``
at a folder of their own, ``_build/design_cache``, which they empty when they
start: every controller of the build is synthesised afresh, once.
"""

from __future__ import annotations

import contextlib
import contextvars
import hashlib
import json
import os
import pickle
from pathlib import Path

from wtmrc import _version
from wtmrc._io import atomic_write
from wtmrc.design.controller import MRCController
from wtmrc.design.mrc import augment
from wtmrc.design.region import DRegion
from wtmrc.design.scaling import Scaling
from wtmrc.design.specs import design_specs, design_specs_for
from wtmrc.design.verification import verify
from wtmrc.plant.memberships import neighbour_pairs
from wtmrc.plant.turbine import nrel5mw
from wtmrc.plant.turbines import turbine_identity

__all__ = ["cache_dir", "enabled", "disabled", "controller", "controller_designs", "ENV_DIR", "ENV_OFF"]

#: Environment variable naming another cache folder (the tests use a temporary one).
ENV_DIR = "WTMRC_CACHE_DIR"
#: Environment variable that turns the cache off when set to 1 (or true, yes, on).
ENV_OFF = "WTMRC_NO_CACHE"

_MAGIC = b"wtmrc design cache 1\n"
_OFF: contextvars.ContextVar[bool] = contextvars.ContextVar("wtmrc_cache_off", default=False)


def cache_dir() -> Path:
    """The cache folder: ``$WTMRC_CACHE_DIR`` or ``platformdirs.user_cache_dir("wtmrc")``."""
    folder = os.environ.get(ENV_DIR, "").strip()
    if folder:
        return Path(folder)
    import platformdirs

    return Path(platformdirs.user_cache_dir("wtmrc", appauthor=False))


def enabled() -> bool:
    """Whether the cache is used: not inside :func:`disabled` and ``WTMRC_NO_CACHE`` not set to 1."""
    return not _OFF.get() and os.environ.get(ENV_OFF, "").strip().lower() not in ("1", "true", "yes", "on")


@contextlib.contextmanager
def disabled(off: bool = True):
    """Within the block, compute every design afresh and store nothing (``--no-cache``); no-op for ``off=False``."""
    token = _OFF.set(bool(off) or _OFF.get())
    try:
        yield
    finally:
        _OFF.reset(token)


# --------------------------------------------------------------------------------------
# The key
# --------------------------------------------------------------------------------------

def _package_files() -> tuple[Path, list[Path]]:
    """The package's folder and its own files (``*.py`` of every subpackage and ``data/``), in path order."""
    root = Path(__file__).resolve().parents[1]
    files = sorted(p for p in root.rglob("*") if p.is_file() and "__pycache__" not in p.parts
                   and (p.suffix == ".py" or "data" in p.relative_to(root).parts))
    return root, files


def _package_digest() -> str:
    """sha256 of the package's own files (:func:`_package_files`): a change anywhere in wtmrc is a new key."""
    root, files = _package_files()
    h = hashlib.sha256()
    for p in files:
        h.update(str(p.relative_to(root)).encode("utf-8") + b"\0")
        h.update(hashlib.sha256(p.read_bytes()).digest())
    return h.hexdigest()


def _turbine_key(turbine) -> dict:
    if turbine is None:

        return {"turbine": "default", "params": repr(nrel5mw())}

    return turbine_identity(turbine)


def _key(kind: str, name: str, formulation: str, turbine, solver: str) -> dict:
    specs = None if turbine is None else design_specs_for(turbine)
    return {
        "kind": kind, "name": name, "solver": solver, "formulation": formulation,
        "specs": repr(design_specs(formulation, specs)),
        **_turbine_key(turbine), "version": _version.__version__, "package_sha256": _package_digest(),
    }


def _path(key: dict) -> Path:
    digest = hashlib.sha256(json.dumps(key, sort_keys=True).encode("utf-8")).hexdigest()
    return cache_dir() / f"{key['kind']}-{key['name']}-{digest[:24]}.pickle"


# --------------------------------------------------------------------------------------
# Reading and writing entries
# --------------------------------------------------------------------------------------

def _read(path: Path, key: dict):
    """The object stored in ``path`` under ``key``, or ``None`` if it is missing, damaged or stale."""
    try:
        data = path.read_bytes()
        if not data.startswith(_MAGIC):
            return None
        header, _, payload = data[len(_MAGIC):].partition(b"\n")
        meta = json.loads(header)
        if meta.get("key") != key or meta.get("sha256") != hashlib.sha256(payload).hexdigest():
            return None  # another key (a stale version) or a damaged payload
        return pickle.loads(payload)
    except Exception:  # noqa: BLE001 - any unreadable entry is recomputed, never trusted
        return None


def _write(path: Path, key: dict, value) -> None:
    """Store ``value`` atomically; a cache that cannot be written is simply not used."""

    try:
        payload = pickle.dumps(value, protocol=pickle.HIGHEST_PROTOCOL)
        header = json.dumps({"key": key, "sha256": hashlib.sha256(payload).hexdigest()}, sort_keys=True)
        path.parent.mkdir(parents=True, exist_ok=True)
        with atomic_write(path, "wb") as fh:
            fh.write(_MAGIC + header.encode("utf-8") + b"\n" + payload)
    except Exception:  # noqa: BLE001 - an optimisation only: a full disk or a read-only folder
        pass


def _cached(kind: str, name: str, formulation: str, turbine, solver: str, compute, check):
    """``compute()``, or the entry of this key if it passes ``check`` (then returned as ``check`` gives it)."""
    if not enabled():
        return compute()
    key = _key(kind, name, formulation, turbine, solver)
    path = _path(key)
    stored = _read(path, key)
    if stored is not None:
        try:
            value = check(stored)
        except Exception:  # noqa: BLE001 - an entry that cannot be checked is not trusted
            value = None
        if value is not None:
            return value
    value = compute()
    try:
        ok = check(value) is not None
    except Exception:  # noqa: BLE001
        ok = False
    if ok:  # only verified results are stored
        _write(path, key, value)
    return value


# --------------------------------------------------------------------------------------
# Verification
# --------------------------------------------------------------------------------------

def _holder(K, X_c, n_states, scaling, region, families, pairs):
    """The gains-and-certificate object :func:`wtmrc.design.verify` reads (gains fixed, no H-infinity)."""
    import types

    import numpy as np

    return types.SimpleNamespace(K=K, X_c=X_c, X=np.eye(n_states), scaling=scaling, region=region, gamma=None,
                                 families=tuple(families), active_pairs=tuple(pairs),
                                 formulation="block-diagonal")


def _check_designs(value, types):
    """``value`` if it is a ``(rotor, torque, combined)`` whose every check passes again in numpy, else ``None``.

    ``types``: the module of the design classes (:mod:`wtmrc.design.designs`).
    """

    rotor, torque, comb = value
    if not (isinstance(rotor, types.Design) and isinstance(torque, types.Design)
            and isinstance(comb, types.CombinedDesign)):
        return None
    for d in (rotor, torque):
        if not (d.verification.passed and verify(d.aug, d.gains).passed):
            return None
    a = comb.analysis
    if not (a.feasible and comb.verified):
        return None
    holder = _holder(comb.K, a.X_c, comb.aug.n_states, comb.scaling, a.region, a.families, comb.active_pairs)
    if not verify(comb.aug, holder, a.region, families=a.families, relaxation=a.relaxation).passed:
        return None
    return value


def _check_controller(value, name: str, turbine):
    """A fresh copy of the :class:`~wtmrc.design.MRCController` ``value`` if it passes again, else ``None``.

    The copy (``dataclasses.replace``) runs the class's own checks of shapes
    again and makes the gain arrays read-only as a new object's are.
    """
    import dataclasses

    import numpy as np


    if not isinstance(value, MRCController) or value.name != name or not value.verified:
        return None
    ctrl = dataclasses.replace(value)
    if not all(np.all(np.isfinite(a)) for a in (ctrl.rules, ctrl.K, ctrl.K_w)) or ctrl.plant is None:
        return None
    specs = None if turbine is None else design_specs_for(turbine)
    rotor_spec, torque_spec = design_specs(ctrl.formulation, specs)
    region = DRegion(min(rotor_spec.alpha_min, torque_spec.alpha_min), max(rotor_spec.alpha_max, torque_spec.alpha_max),
                     max(rotor_spec.theta, torque_spec.theta))
    aug = augment(ctrl.plant, ctrl.reference, rules=ctrl.rules, integrator_names=("x_I_omega", "x_I_T"))
    nc = aug.controllable_index.size
    holder = _holder(ctrl.K, np.eye(nc), aug.n_states, Scaling.identity(aug), region, (),
                     neighbour_pairs(ctrl.rules.size))
    if not verify(aug, holder, region, families=()).passed:
        return None
    return ctrl


# --------------------------------------------------------------------------------------
# Entry points
# --------------------------------------------------------------------------------------

def controller(name: str, formulation: str, compute, *, turbine=None, solver: str = "CLARABEL"):
    """The :class:`~wtmrc.design.MRCController` ``name``: from the cache when it holds it verified, else ``compute()``.

    Parameters
    ----------
    name : str
        The controller's name (part of the key; the stored controller must carry it).
    formulation : str
        Its synthesis formulation (part of the key, with the specifications it implies).
    compute : callable
        Returns the controller; called only when the entry must be computed.
    turbine : wtmrc.plant.Turbine, optional
        Its own designs; default the package's NREL 5 MW and Table I.
    solver : str
        The cvxpy solver.
    """
    return _cached("controller", name, formulation, turbine, solver, compute,
                   lambda v: _check_controller(v, name, turbine))


def controller_designs(formulation: str, *, turbine=None, solver: str = "CLARABEL", budget=None):
    """:func:`wtmrc.design.formulation_designs` ``(rotor, torque, combined)``, from the cache when it holds them verified.

    ``turbine`` (a :class:`wtmrc.plant.Turbine`) gives the plant, the table
    and the specifications, as ``wtmrc design --turbine`` passes them; default
    the package's NREL 5 MW and Table I. ``budget`` (a :class:`wtmrc.design.SolveBudget`)
    bounds the solves when they must be computed; it is not part of the key: a
    design either succeeds within its limits, with the result it has without them, or
    is not stored.
    """
    # layers: the synthesis only for designs; a controller read from the cache needs none of it (start-up)
    from wtmrc.design import assembly, designs

    return _cached("designs", formulation, formulation, turbine, solver,
                   lambda: assembly.formulation_designs(formulation, turbine=turbine, solver=solver, budget=budget),
                   lambda v: _check_designs(v, designs))


def _check_envelope(value, designs, envelope):
    """``value`` if it is an :class:`~wtmrc.design.envelope.EnvelopeDesigns` whose every check passes again, else ``None``.

    ``designs``, ``envelope``: the modules of the design classes.
    """
    if not isinstance(value, envelope.EnvelopeDesigns) or not isinstance(value.partial_load, designs.Design):
        return None
    p = value.partial_load
    if not (p.verification.passed and verify(p.aug, p.gains).passed):
        return None
    if _check_designs((value.rotor, value.torque, value.full_load), designs) is None:
        return None
    return value


def envelope_designs(*, turbine=None, solver: str = "CLARABEL", budget=None, announce=None):
    """:func:`wtmrc.design.envelope.envelope_designs` (both families of the whole region), from the cache when it
    holds them verified; the full-load designs through :func:`controller_designs`. ``announce``, if given,
    is called (without arguments) when the designs must be solved."""
    # layers: the synthesis only for designs; a controller read from the cache needs none of it (start-up)
    from wtmrc.design import designs, envelope

    def compute():
        if announce is not None:
            announce()
        full = controller_designs("tracking-error", turbine=turbine, solver=solver, budget=budget)
        return envelope.envelope_designs(turbine=turbine, solver=solver, budget=budget, full_load=full)

    return _cached("envelope", "whole-region", "tracking-error", turbine, solver, compute,
                   lambda v: _check_envelope(v, designs, envelope))
