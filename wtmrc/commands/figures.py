"""Regenerate every figure of the book into a folder, without building the book.

Runs, for each chapter group, the same computations and plotting functions as
the chapters and writes the PNG files with the chapters' file names (byte-stable,
see wtmrc.plots._style.save_figure). A group whose plotting module is not
installed is skipped with a note. Prints one line per file written. The folder
is checked first (not empty, not a file, writable; exit 2); each figure is
written to a temporary file and renamed into place.
"""

from __future__ import annotations

from wtmrc.commands._turbine_option import add_turbine_argument

NAME = "figures"

#: Chapter groups in book order (modules of wtmrc.plots); any other public module of
#: wtmrc.plots with a ``make_figures(out_dir)`` function is run after these.
GROUPS = ("turbine", "design", "results", "baseline", "montecarlo")


def _groups() -> tuple[str, ...]:
    import pkgutil

    import wtmrc.plots

    found = sorted(m.name for m in pkgutil.iter_modules(wtmrc.plots.__path__) if not m.name.startswith("_"))
    return GROUPS + tuple(name for name in found if name not in GROUPS)


def add_arguments(parser):
    parser.add_argument("--out", required=True, metavar="DIR", help="folder to write the figures into")
    parser.add_argument("--only", nargs="+", metavar="GROUP",
                        help=f"only these groups ({', '.join(GROUPS)}, or another module of wtmrc.plots)")
    add_turbine_argument(parser)   # the turbine group only; the IEA 15 MW chapter's figures are the group iea15mw


def _turbine_figures(out, turbine=None):
    """The turbine chapter's figures, computed as ``book/turbine.md`` does (for ``turbine``, a
    :class:`wtmrc.turbines.Turbine`, if given: its table, rules and actuator)."""
    import matplotlib.pyplot as plt

    from wtmrc.models import DriveTrainActuatorModel
    from wtmrc.plots._style import save_figure
    from wtmrc.plots.turbine import plot_operating_points, plot_pitch_curve, plot_ts_error
    from wtmrc.ts import DEFAULT_RULES, TSModel
    from wtmrc.turbine import Aerodynamics, nrel5mw

    if turbine is None:
        turbine, aero, rules, tau = nrel5mw(), Aerodynamics(nrel5mw()), DEFAULT_RULES, 0.3
    else:
        turbine, aero, rules, tau = turbine.params, turbine.aero(), turbine.rules, turbine.tau_T_g_act
    ts = TSModel.from_model(DriveTrainActuatorModel(turbine, aero, tau_T_g_act=tau), rules)
    written = []
    for func, name in ((lambda: plot_operating_points(aero, ts), "operating_points.png"),
                       (lambda: plot_pitch_curve(aero, ts), "pitch_curve.png"),
                       (lambda: plot_ts_error(ts), "ts_approximation_error.png")):
        fig = func()
        written.append(save_figure(fig, out / name))
        plt.close(fig)
    return written


def _design_figures(out):
    """The LMI and design chapters' figures, computed as ``book/lmi.md`` and ``book/design.md`` do."""
    import matplotlib.pyplot as plt

    from wtmrc.design import ROTOR_SPEED_SPEC, TORQUE_SPEC, combine, rotor_speed_design, torque_design
    from wtmrc.plots._style import save_figure
    from wtmrc.plots.design import plot_d_region, plot_eigenvalues

    written = []
    fig = plot_d_region([ROTOR_SPEED_SPEC.region, TORQUE_SPEC.region], titles=["rotor-speed design", "torque design"])
    written.append(save_figure(fig, out / "d_region.png"))
    plt.close(fig)
    rotor, torque = rotor_speed_design(), torque_design()
    fig = plot_eigenvalues(rotor, torque, combine(rotor, torque))
    written.append(save_figure(fig, out / "closed_loop_eigenvalues.png"))
    plt.close(fig)
    return written


#: Groups whose plotting module has no ``make_figures``: how to make them here (mirroring the chapters).
_GLUE = {"turbine": _turbine_figures, "design": _design_figures}


def run(args) -> int:
    import importlib

    from wtmrc._io import check_output_dir

    out = check_output_dir("--out", args.out)
    known = _groups()
    groups = known if not args.only else tuple(args.only)
    unknown = [g for g in groups if g not in known]
    if unknown:
        raise ValueError(f"unknown figure group(s) {unknown}; choose from {', '.join(known)}")
    if out.exists() and not out.is_dir():
        raise ValueError(f"--out must be a folder, {str(out)!r} is a file")
    turbine = None
    if args.turbine != "nrel5mw":
        from wtmrc.commands._turbine_option import turbine_of

        if tuple(groups) != ("turbine",):
            raise ValueError("--turbine applies to '--only turbine'; the IEA 15 MW chapter's figures are "
                             f"the group iea15mw; got the groups {', '.join(groups)}")
        turbine = turbine_of(args)
    import matplotlib

    matplotlib.use("Agg")
    total = 0
    for group in groups:
        try:
            module = importlib.import_module(f"wtmrc.plots.{group}")
        except ModuleNotFoundError as exc:
            if exc.name != f"wtmrc.plots.{group}":
                raise
            print(f"{group}: skipped (no module wtmrc.plots.{group})")
            continue
        if hasattr(module, "make_figures"):
            written = module.make_figures(out)
        elif group in _GLUE:
            written = _GLUE[group](out, turbine) if turbine is not None else _GLUE[group](out)
        else:
            print(f"{group}: skipped (wtmrc.plots.{group} has no make_figures)")
            continue
        for path in written:
            print(path)
        total += len(written)
    print(f"{total} figures written to {out}")
    return 0
