"""The controllers by name: one registry for the command line, the scenarios, the Monte Carlo and the book.

Each entry (:class:`ControllerEntry`) says what a name is and how it is built
for a turbine:

* an MRC entry (``kind="mrc"``): the synthesis formulation of its two Table I
  designs (:func:`wtmrc.design.formulation_designs`) and the options of the
  :class:`~wtmrc.design.MRCController` assembled from them
  (:func:`wtmrc.design.mrc_controller`: the feedforward, anti-windup,
  partial-load fallback and derating defaults). The controllers of one
  formulation share its designs; they differ only in how the law runs;
* a PI entry (``kind="pi"``): the keywords of :func:`wtmrc.control.tune_pitch_pi`
  and of :class:`wtmrc.control.PIBaseline`;
* a DISCON entry (``kind="discon"``): a compiled Bladed-style controller library
  run by :class:`wtmrc.control.discon.DisconController`. ``rosco`` is NREL's
  ROSCO (the PyPI wheel ``rosco``, :func:`wtmrc.control.discon.rosco_library`)
  with the turbine's ``DISCON.IN`` (its turbine file's ``discon`` key) and the
  turbine's own Cp/Ct/Cq table. Besides the names, a spec
  ``discon:LIB[:INFILE]`` runs any user library ``LIB`` with the parameter
  file ``INFILE`` (paths relative to the working directory; ``LIB`` without
  ``:``), wherever a controller name is accepted.

ROSCO as shipped has no torque-reference input: it runs its own torque law
(constant power above rated for the NREL 5 MW) and ignores the scenarios'
torque-reference steps.

Building
--------
:func:`mrc` designs (or loads from the disk cache, :mod:`wtmrc.design.cache`)
one MRC controller; :func:`gains` does the same once per process, turbine and
name (the designs of a formulation solved at most once per process for the
NREL 5 MW). :func:`pi` tunes a PI baseline. :func:`build` gives the simulation
controller of a name (an :class:`~wtmrc.control.MRCPDCController` or a
:class:`~wtmrc.control.PIBaseline`), :func:`resolve` that of anything a
scenario accepts (a name, ``None``, MRC gains or a controller object) and
:func:`campaign_controller` the picklable recipe a Monte Carlo sends its workers.
"""

from __future__ import annotations

import functools
import logging
import threading
from dataclasses import dataclass, field
from pathlib import Path

from wtmrc.control.discon import DEFAULT_INTERVAL, DisconController, rosco_library
from wtmrc.control.mrc_controller import MRCPDCController
from wtmrc.control.pi import PIBaseline
from wtmrc.control.pi_tuning import tune_pitch_pi
from wtmrc.control.speed_filter import ROSCO_NREL5MW_CORNER
from wtmrc.design import cache
from wtmrc.design.controller import envelope_controller, mrc_controller
from wtmrc.design.specs import FORMULATIONS
from wtmrc.plant.turbine import nrel5mw
from wtmrc.plant.turbines import load_turbine, to_toml

__all__ = [
    "CONTROLLERS",
    "DEFAULT_CONTROLLER",
    "KINDS",
    "ControllerEntry",
    "build",
    "campaign_controller",
    "check_controller_name",
    "discon",
    "DISCON_SPEC",
    "designs",
    "gains",
    "is_discon",
    "is_envelope",
    "mrc",
    "names",
    "pi",
    "resolve",
]

#: Says when a controller is being designed (INFO; the command line shows it on stderr).
_LOG = logging.getLogger(__name__)

#: The kinds of controller: model-reference control, a PI baseline, or a DISCON library.
KINDS = ("mrc", "pi", "discon")

#: Prefix of a user's DISCON library spec, ``discon:LIB[:INFILE]``.
DISCON_SPEC = "discon:"


@dataclass(frozen=True)
class ControllerEntry:
    """One controller of :data:`CONTROLLERS`.

    Attributes
    ----------
    name : str
        As on the command line.
    kind : {"mrc", "pi", "discon"}
    description : str
        What it is (one sentence, shown by the book and the command line).
    formulation : str or None
        MRC: the synthesis formulation of its designs (``wtmrc.design.FORMULATIONS``);
        None for a PI baseline.
    options : dict
        MRC: keywords of :func:`wtmrc.design.mrc_controller` (``two_dof``,
        ``anti_windup``, ``partial_load``, ``derate``), or ``envelope=True`` for the whole region's
        controller (:func:`wtmrc.design.envelope_controller`); PI: keywords of
        :class:`wtmrc.control.PIBaseline`; DISCON: keywords of
        :class:`wtmrc.control.discon.DisconController` (``settings``).
    tuning : dict
        PI: keywords of :func:`wtmrc.control.tune_pitch_pi` (``fit``); empty for MRC.

    Raises
    ------
    ValueError
        For an unknown kind, an MRC entry without a known formulation or a PI entry with one.
    TypeError
        If ``options`` or ``tuning`` is not a dict.
    """

    name: str
    kind: str
    description: str
    formulation: str | None = None
    options: dict = field(default_factory=dict)
    tuning: dict = field(default_factory=dict)

    def __post_init__(self):
        for key in ("options", "tuning"):
            if not isinstance(getattr(self, key), dict):
                raise TypeError(f"{key} must be a dict, got {type(getattr(self, key)).__name__}")
        if self.kind not in KINDS:
            raise ValueError(f"kind must be one of {', '.join(KINDS)}, got {self.kind!r}")
        if self.kind == "mrc" and self.formulation not in FORMULATIONS:
            raise ValueError(f"an MRC entry needs a formulation of {', '.join(FORMULATIONS)}, "
                             f"got {self.formulation!r}")
        if self.kind in ("pi", "discon") and (self.formulation is not None):
            raise ValueError(f"a {self.kind} entry has no formulation, got {self.formulation!r}")


_TWO_DOF = {"two_dof": True, "anti_windup": True}
#: ROSCO's NREL 5 MW generator-speed filter as the PI's own continuous first-order filter. On
#: sampled sensors :func:`wtmrc.study.with_measurements` replaces it by ROSCO's discrete filter.
_ROSCO_FILTER = {"speed_filter_tau": 1.0 / ROSCO_NREL5MW_CORNER}

#: Every controller by name, in the order the command line lists them. ``pi``, ``pi-cp`` and ``pi-fl``
#: are unchanged since the comparison chapter (per-point schedule, no speed filter: they act on the
#: exact generator speed like the MRC); ``pi-rosco`` has ROSCO's pitch-loop tuning (the linear fit)
#: and ROSCO's NREL 5 MW speed filter on this package's constant-torque PI: it is not ROSCO's
#: controller (which runs constant power above rated, set-point smoothing, peak shaving and a torque
#: law on the estimated wind below rated), nor ROSCO's shipped gains (tuned on the constant-power
#: plant: ``tune_pitch_pi(..., schedule="rosco", constant_power=True)``). ``pi-rosco-exact`` is
#: ``pi-rosco`` with the per-point schedule.
CONTROLLERS = {e.name: e for e in (
    ControllerEntry(
        "mrc-2dof", "mrc",
        "tracking-error synthesis (one Lyapunov matrix on [e, x_I], e = x - Pi x_r) plus the "
        "model-matching feedforward of w (two degrees of freedom), anti-windup on, and the torque "
        "reference derated in partial load (optimal-mode torque below 0.90 p.u. generator speed): "
        "the book's default",
        "tracking-error", {**_TWO_DOF, "derate": True}),
    ControllerEntry(
        "mrc-2dof-no-derating", "mrc",
        "mrc-2dof with the operator's torque reference passed to the reference model as it "
        "is, also in partial load (a lull below rated wind can stall the rotor)",
        "tracking-error", dict(_TWO_DOF)),
    ControllerEntry(
        "mrc-2dof-pl", "mrc",
        "mrc-2dof-no-derating with the PI baseline's partial-load torque fallback (NREL region "
        "2 / 2.5 law at fine pitch and low speed) limiting the torque demand instead",
        "tracking-error", {**_TWO_DOF, "partial_load": True}),
    ControllerEntry(
        "mrc-tracking-error", "mrc",
        "tracking-error synthesis, the paper's one-degree-of-freedom law "
        "u = -sum h_j K_bar_j x_bar, no anti-windup",
        "tracking-error"),
    ControllerEntry(
        "mrc-block-diagonal", "mrc",
        "the first reproduction: X = blkdiag(X_c, X_r), Table I as printed, the paper's law, "
        "no anti-windup",
        "block-diagonal"),
    ControllerEntry(
        "mrc-envelope", "mrc",
        "one TS model-reference controller from cut-in to cut-out: below rated the partial-load family "
        "(torque input, pitch at fine, the optimal-tip-speed-ratio speed of the premise as reference), "
        "above rated mrc-2dof's gains, blended at rated; no derating",
        "tracking-error", {**_TWO_DOF, "envelope": True}),
    ControllerEntry(
        "pi", "pi",
        "gain-scheduled PI (ROSCO's pole placement per point on the constant-torque plant, 0.6 rad/s, "
        "0.7), constant torque, partial-load torque fallback"),
    ControllerEntry(
        "pi-cp", "pi",
        "gain-scheduled PI (ROSCO's pole placement per point on the constant-torque plant, 0.6 rad/s, "
        "0.7), constant power, partial-load torque fallback",
        options={"torque_mode": "constant_power"}),
    ControllerEntry(
        "pi-fl", "pi",
        "gain-scheduled PI (ROSCO's pole placement per point on the constant-torque plant, 0.6 rad/s, "
        "0.7), constant torque, no partial-load fallback",
        options={"partial_load": False}),
    ControllerEntry(
        "pi-rosco", "pi",
        "gain-scheduled PI with ROSCO's pitch-loop tuning for a constant-torque turbine (A, B fitted "
        "linearly in wind speed) and ROSCO's generator-speed low-pass filter (0.25 Hz), constant torque, "
        "partial-load torque fallback; not ROSCO's controller",
        options=dict(_ROSCO_FILTER), tuning={"fit": "linear"}),
    ControllerEntry(
        "pi-rosco-exact", "pi",
        "pi-rosco with the exact per-point schedule instead of ROSCO's linear fit (not ROSCO's controller)",
        options=dict(_ROSCO_FILTER), tuning={"fit": "exact"}),
    ControllerEntry(
        "rosco", "discon",
        "NREL's compiled ROSCO 2.10.6 (libdiscon.so of the PyPI wheel rosco) with the turbine's DISCON.IN "
        "and Cp/Ct/Cq table, called every 10 ms; it has no torque-reference input and ignores the "
        "scenarios' torque-reference steps",
        options={"settings": {"LoggingLevel": 0}}),
)}

#: The book's default controller.
DEFAULT_CONTROLLER = "mrc-2dof"


def names(kind: str | None = None) -> tuple[str, ...]:
    """The names of :data:`CONTROLLERS` (of one ``kind`` of :data:`KINDS`, if given), in order."""
    return tuple(n for n, e in CONTROLLERS.items() if kind is None or e.kind == kind)


def check_controller_name(name, kind: str | None = None) -> str:
    """``name`` if it is in :data:`CONTROLLERS` (and of ``kind``, if given), or a DISCON spec
    ``discon:LIB[:INFILE]`` whose files exist (where ``kind`` is None or ``"discon"``).

    Raises
    ------
    ValueError
        Naming the value and listing the allowed names; for a spec, naming the missing file.
    """
    if isinstance(name, str) and name.startswith(DISCON_SPEC) and kind in (None, "discon"):
        _discon_files(name)
        return name
    allowed = names(kind)
    if not isinstance(name, str) or name not in allowed:
        what = "baseline" if kind == "pi" else "controller"
        spec = f", or {DISCON_SPEC}LIB[:INFILE]" if kind in (None, "discon") else ""
        raise ValueError(f"unknown {what} {name!r}; known {what}s: {', '.join(allowed)}{spec}")
    return name


def _discon_files(spec: str) -> tuple:
    """``(library, infile or None)`` of a spec ``discon:LIB[:INFILE]``, as absolute paths of existing files."""
    library, _, infile = spec[len(DISCON_SPEC):].partition(":")
    if not library:
        raise ValueError(f"controller {spec!r}: a DISCON spec is {DISCON_SPEC}LIB[:INFILE], LIB the library's path")
    paths = []
    for what, text in (("library", library), ("parameter file", infile)):
        if what == "parameter file" and not text:
            paths.append(None)
            continue
        path = Path(text).expanduser().resolve()
        if not path.is_file():
            raise ValueError(f"controller {spec!r}: the DISCON {what} {text!r} is not a file")
        paths.append(path)
    return tuple(paths)


# --------------------------------------------------------------------------------------
# MRC controllers
# --------------------------------------------------------------------------------------


def _solve(formulation: str, turbine=None, solver: str = "CLARABEL"):
    """``(rotor, torque, combined)`` of ``formulation``, solved (:func:`wtmrc.design.formulation_designs`)."""
    # layers: the synthesis only when a design must be solved; a controller the cache holds needs none (start-up)
    from wtmrc.design.assembly import formulation_designs

    return formulation_designs(formulation, turbine=turbine, solver=solver)


@functools.lru_cache(maxsize=None)
def _formulation_designs(formulation: str):
    """``(rotor, torque, combined)`` of the NREL 5 MW controllers of ``formulation``, once per process."""
    return _solve(formulation)


def mrc(name: str | None = None, *, turbine=None, solver: str = "CLARABEL", designs=None):
    """The :class:`~wtmrc.design.MRCController` ``name`` (default the book's), through the disk cache.

    Parameters
    ----------
    name : str, optional
        An MRC name of :data:`CONTROLLERS`.
    turbine : wtmrc.plant.Turbine, name or path, optional
        Its own designs (:func:`wtmrc.design.design_specs_for`); default the NREL 5 MW and Table I.
    solver : str
        The cvxpy solver.
    designs : callable, optional
        Returns the ``(rotor, torque, combined)`` of the name's formulation for this turbine,
        called only when the controller must be computed; default: solved here. The whole
        region's controller (``mrc-envelope``) takes both its families from the design cache
        (``wtmrc.design.cache.envelope_designs``) instead.

    Raises
    ------
    ValueError
        For a name that is not an MRC controller's, or ``designs`` of another formulation.
    wtmrc.exceptions.SynthesisError
        If a synthesis is infeasible or not certified.
    """
    entry = CONTROLLERS[DEFAULT_CONTROLLER if name is None else check_controller_name(name, "mrc")]
    t = None if turbine is None else load_turbine(turbine)

    def announce():
        where = f"cached afterwards in {cache.cache_dir()}" if cache.enabled() else "the design cache is off"
        _LOG.info("designing the controller %s%s (LMI synthesis, a few seconds; %s)", entry.name,
                  "" if t is None else f" for {t.name}", where)

    options = dict(entry.options)
    if options.pop("envelope", False):  # both families of the whole region, through their own cache entry
        return envelope_controller(cache.envelope_designs(turbine=t, solver=solver, announce=announce), name=entry.name)

    def compute():
        announce()
        solved = _solve(entry.formulation, t, solver) if designs is None else designs()
        if solved[2].formulation != entry.formulation:
            raise ValueError(f"designs are of the {solved[2].formulation!r} formulation; {entry.name!r} needs "
                             f"{entry.formulation!r}")
        return mrc_controller(solved, name=entry.name, **options)

    return cache.controller(entry.name, entry.formulation, compute, turbine=t, solver=solver)


def designs(name: str | None = None, *, turbine=None, solver: str = "CLARABEL", budget=None):
    """The ``(rotor, torque, combined)`` behind the MRC controller ``name``, through the disk cache.

    What ``wtmrc design`` prints: the designs of the name's formulation
    (:func:`wtmrc.design.formulation_designs`) for ``turbine`` (default the NREL 5 MW).
    ``budget`` (a :class:`wtmrc.design.SolveBudget`) bounds their solves, if they must be solved.
    """
    entry = CONTROLLERS[DEFAULT_CONTROLLER if name is None else check_controller_name(name, "mrc")]
    return cache.controller_designs(entry.formulation, turbine=None if turbine is None else load_turbine(turbine),
                                    solver=solver, budget=budget)


@functools.lru_cache(maxsize=None)
def _nrel_gains(name: str):
    """:func:`mrc` of a checked name for the NREL 5 MW: once per process, the designs shared per formulation."""
    return mrc(name, designs=lambda: _formulation_designs(CONTROLLERS[name].formulation))


_TURBINE_GAINS: dict = {}
#: Held while a turbine's controller is looked up or designed: a second thread asking for the same one
#: waits for the first's instead of solving it again beside it (the OpenFAST cases export it from two).
_TURBINE_GAINS_LOCK = threading.Lock()


def gains(name: str | None = None, turbine=None):
    """:func:`mrc` ``name`` (default the book's), solved once per process, turbine description and name.

    The design is deterministic (fixed solver settings), so keeping it only saves
    the seconds of synthesis that every scenario would otherwise repeat; across
    processes the disk cache keeps it (verified again when loaded; ``WTMRC_NO_CACHE=1``
    turns that off).
    """
    name = DEFAULT_CONTROLLER if name is None else check_controller_name(name, "mrc")
    if turbine is None:
        return _nrel_gains(name)
    t = load_turbine(turbine)
    key = (to_toml(t), name)
    with _TURBINE_GAINS_LOCK:
        if key not in _TURBINE_GAINS:
            _TURBINE_GAINS[key] = mrc(name, turbine=t)
        return _TURBINE_GAINS[key]


# --------------------------------------------------------------------------------------
# PI baselines
# --------------------------------------------------------------------------------------


def discon(name: str, *, turbine=None, params=None) -> DisconController:
    """The DISCON controller ``name`` (``"rosco"``, or a spec ``discon:LIB[:INFILE]``) for ``turbine``.

    ``rosco``: :func:`wtmrc.control.discon.rosco_library` with the turbine's ``discon`` file
    (default the NREL 5 MW's), the turbine's own Cp/Ct/Cq table as ROSCO's performance file and ROSCO's
    debug file off (``LoggingLevel 0``: it would be written into the scratch directory and removed,
    and it costs 20 us a call). A spec: the user's library and parameter file as they are. Both get
    the turbine's parameters (``params`` without a turbine) and a 10 ms interval (the turbine's step
    where 10 ms is no multiple of it).

    Raises
    ------
    ValueError
        For another name, a turbine without a ``discon`` file (rosco), a missing file, or a library
        that cannot be loaded (:class:`wtmrc.exceptions.DisconInputError`, with the install command
        if the rosco wheel is missing).
    """
    t = None if turbine is None else load_turbine(turbine)
    p = t.params if t is not None else (nrel5mw() if params is None else params)
    step = t.dt if t is not None else DEFAULT_INTERVAL
    k = round(DEFAULT_INTERVAL / step)
    interval = DEFAULT_INTERVAL if k >= 1 and abs(k * step - DEFAULT_INTERVAL) < 1e-9 else step
    if name.startswith(DISCON_SPEC):
        library, infile = _discon_files(name)
        return DisconController(library, infile, params=p, interval=interval, name=name)
    entry = CONTROLLERS[check_controller_name(name, "discon")]
    t = load_turbine("nrel5mw") if t is None else t
    if t.discon is None:
        raise ValueError(f"turbine {t.name!r} names no DISCON parameter file (its turbine file's key 'discon'), "
                         f"which {name!r} needs")
    return DisconController(rosco_library(), t.discon, params=p, interval=interval, performance_table=t.table,
                            name=name, **entry.options)


def is_envelope(name: str) -> bool:
    """Whether the controller name ``name`` (checked) is an MRC controller over the whole operating region."""
    name = check_controller_name(name)
    return not name.startswith(DISCON_SPEC) and bool(CONTROLLERS[name].options.get("envelope", False))


def is_discon(name: str) -> bool:
    """Whether the controller name ``name`` (checked, :func:`check_controller_name`) runs a DISCON library."""
    name = check_controller_name(name)
    return name.startswith(DISCON_SPEC) or CONTROLLERS[name].kind == "discon"


def pi(name: str = "pi", params=None, aero=None, *, turbine=None) -> PIBaseline:
    """The PI baseline ``name`` tuned for ``params`` (NREL 5 MW by default) and ``aero``, or for
    ``turbine`` with that turbine's own ROSCO inputs (its ``baseline`` ``omega_n``, ``zeta``, taken
    as ROSCO takes them, see :func:`wtmrc.control.pi_gains`) and table.

    Raises
    ------
    ValueError
        For a name that is not a PI baseline's.
    """
    entry = CONTROLLERS[check_controller_name(name, "pi")]
    if turbine is not None:
        t = load_turbine(turbine)
        aero = t.aero()
        schedule = tune_pitch_pi(t.params, aero, allow_positive_kp=True, fit=entry.tuning.get("fit", "exact"),
                                 **t.baseline)
        return PIBaseline(schedule, t.params, aero=aero, **entry.options)
    params = nrel5mw() if params is None else params
    return PIBaseline(tune_pitch_pi(params, aero, **entry.tuning), params, aero=aero, **entry.options)


# --------------------------------------------------------------------------------------
# Simulation controllers
# --------------------------------------------------------------------------------------


def build(name: str | None = None, turbine=None, *, params=None, aero=None, anti_windup: bool | None = None,
          coordinates: str = "deviation", **taus):
    """The simulation controller ``name`` (default the book's) for ``turbine`` (default the NREL 5 MW).

    An MRC name gives :func:`gains` wrapped in :class:`wtmrc.control.MRCPDCController`
    with ``anti_windup`` (None: the controller's own default), ``coordinates`` and
    ``aero`` (the table of the deviation coordinates' operating points); ``taus``
    (``tau_omega_r``, ``tau_T_g``), if given, replace the reference model's time
    constants (feedback gains unchanged). A PI name gives :func:`pi` for ``params``
    or ``turbine`` (the MRC options do not apply to it).

    Raises
    ------
    ValueError
        For a name not in :data:`CONTROLLERS` (the message lists them).
    """
    name = DEFAULT_CONTROLLER if name is None else check_controller_name(name)
    if is_discon(name):
        return discon(name, turbine=turbine, params=params)
    if CONTROLLERS[name].kind == "pi":
        return pi(name, params, turbine=turbine)
    return _wrap(gains(name, turbine), anti_windup, coordinates, aero, taus)


def _wrap(mrc_gains, anti_windup, coordinates, aero, taus):
    taus = {k: v for k, v in taus.items() if v is not None}
    if taus:
        mrc_gains = mrc_gains.with_reference_time_constants(**taus)
    return MRCPDCController(mrc_gains, anti_windup=anti_windup, coordinates=coordinates, aero=aero)


_PROTOCOL = ("initial_state", "command", "derivatives", "reference_output")


def resolve(controller=None, *, anti_windup: bool | None = None, coordinates: str = "deviation",
            params=None, turbine=None, aero=None, **taus):
    """The simulation controller for anything a scenario accepts (see :mod:`wtmrc.study.scenarios`).

    ``controller`` may be ``None`` or a name (:func:`build`), an MRC gain object
    (``rules``, ``K``, ``reference``: wrapped as :func:`build` wraps its gains) or a
    :class:`wtmrc.control.Controller`, used as it is (its own options kept; ``taus``
    applied if it has ``with_reference_time_constants``).

    Raises
    ------
    ValueError
        For an unknown name, or an object that is none of these (the message names
        the first missing method of the controller protocol).
    """
    if controller is None or isinstance(controller, str):
        return build(controller, turbine, params=params, aero=aero, anti_windup=anti_windup,
                     coordinates=coordinates, **taus)
    taus = {k: v for k, v in taus.items() if v is not None}
    if all(callable(getattr(controller, m, None)) for m in _PROTOCOL):
        if taus and hasattr(controller, "with_reference_time_constants"):
            return controller.with_reference_time_constants(**taus)
        return controller
    if hasattr(controller, "K") and hasattr(controller, "rules") and hasattr(controller, "reference"):
        return _wrap(controller, anti_windup, coordinates, aero, taus)
    missing = next(m for m in _PROTOCOL if not callable(getattr(controller, m, None)))
    raise ValueError(
        "controller must be None, a controller name, an MRC gain object (rules, K, reference) or a "
        f"wtmrc.control.Controller; {type(controller).__name__} has no method {missing!r}"
    )


def campaign_controller(name: str, params=None, turbine=None) -> tuple:
    """``(controller, options)`` of ``name`` for :func:`wtmrc.study.turbulent_run`: a picklable recipe.

    For an MRC name the gains (:func:`gains`) with the options the scenario wraps them with
    (``anti_windup=None``: the controller's own default; deviation coordinates), so that the
    scenario builds the :class:`~wtmrc.control.MRCPDCController` where it runs; for a PI name
    the tuned :func:`pi` and no options; for a DISCON name or spec the name itself (a spec with
    absolute paths), which each worker builds into its own :func:`discon` instance (a loaded library
    does not pickle, and every run needs its own copy).
    """
    name = check_controller_name(name)
    if is_discon(name):
        if name.startswith(DISCON_SPEC):
            library, infile = _discon_files(name)
            return DISCON_SPEC + str(library) + ("" if infile is None else f":{infile}"), {}
        return name, {}
    if CONTROLLERS[name].kind == "pi":
        return pi(name, params, turbine=turbine), {}
    return gains(name, turbine), {"anti_windup": None, "coordinates": "deviation"}
