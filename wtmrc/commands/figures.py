"""Regenerate every figure of the book into a folder, without building the book.

The figures are those of :data:`wtmrc.report.FIGURES`, the list the
chapters save through; each group is recomputed as its chapters compute it
(:func:`make`, one producer a group, calling the chapters' own studies) and
written byte-stably with the chapters' file names. Prints one line per file written.
The folder is checked first (not a file, writable; exit 2); each figure is
written to a temporary file and renamed into place.

The producers live here, above the studies, rather than beside the list of
figures: the list is what every chapter imports to save a figure, and it
imports no study.
"""

from __future__ import annotations

from pathlib import Path

from wtmrc._io import check_output_dir
from wtmrc.design.specs import ROTOR_SPEED_SPEC, TORQUE_SPEC
from wtmrc.plant.models import DriveTrainActuatorModel
from wtmrc.plant.operating_strategy import strategy_curve
from wtmrc.plant.region_ts import SWEEP_RULE_COUNTS, region_error_sweep, region_ts
from wtmrc.plant.ts import DEFAULT_RULES, TSModel
from wtmrc.plant.turbine import Aerodynamics, default_aerodynamics, nrel5mw
from wtmrc.report.figures import GROUPS, check_groups, files, mrc_diagram_model, save
from wtmrc.report.frt_electrical import frt_electrical_runs
from wtmrc.report.plots import comparison as comparison_plots
from wtmrc.report.plots import iea15mw as iea15mw_plots
from wtmrc.report.plots import measured as measured_plots
from wtmrc.report.plots.design import plot_d_region, plot_eigenvalues
from wtmrc.report.plots.diagram import plot_mrc_structure
from wtmrc.report.plots.frt_electrical import ELECTRICAL_FRT_TITLES, plot_electrical_frt
from wtmrc.report.plots.results import (
    FRT_WINDOW,
    plot_coordinates,
    plot_frt,
    plot_frt_limits,
    plot_gust,
    plot_simultaneous,
    plot_speed_increase,
    plot_turbulent,
    plot_windup,
)
from wtmrc.report.plots.turbine import (
    plot_operating_points,
    plot_pitch_curve,
    plot_ts_error,
)
from wtmrc.report.plots.whole_region import plot_operating_strategy, plot_region_ts_error
from wtmrc.report.production import production_figure, production_study
from wtmrc.report.whole_region import cp_surface_figure, frozen_poles_figure, ramp_figure, synthesis_figure
from wtmrc.report.rosco_comparison import ESTIMATED_CONTROLLERS, rosco_monte_carlo, rosco_paired_runs
from wtmrc.report.studies import (
    COMPARISON_SEEDS,
    comparison_monte_carlo,
    comparison_study,
    iea15mw_study,
    measured_monte_carlo,
    measured_noise_sweep,
    measured_study,
)
from wtmrc.study import scenarios as sc
from wtmrc.study.registry import designs, gains

NAME = "figures"


def add_arguments(parser):

    parser.add_argument("--out", required=True, metavar="DIR", help="folder to write the figures into")
    parser.add_argument("--only", nargs="+", metavar="GROUP",
                        help=f"only these groups ({', '.join(GROUPS)})")


def run(args) -> int:

    groups = GROUPS if not args.only else check_groups(args.only)
    out = check_output_dir("--out", args.out)
    import matplotlib

    matplotlib.use("Agg")
    written = make(out, groups)
    for path in written:
        print(path)
    print(f"{len(written)} figures written to {out}")
    return 0


# Producers: one per group, computing as the chapters do (the chapters call the same functions).

def _turbine(out):

    turbine = nrel5mw()
    aero = Aerodynamics(turbine)
    ts = TSModel.from_model(DriveTrainActuatorModel(turbine, aero), DEFAULT_RULES)
    return [save(plot_operating_points(aero, ts), "operating_points.png", out),
            save(plot_pitch_curve(aero, ts), "pitch_curve.png", out),
            save(plot_ts_error(ts), "ts_approximation_error.png", out)]


def _mrc(out):

    return [save(plot_mrc_structure(mrc_diagram_model(), feedforward=True), "mrc_structure.png", out)]


def _design(out):

    written = [save(plot_d_region([ROTOR_SPEED_SPEC.region, TORQUE_SPEC.region],
                                  titles=["rotor-speed design", "torque design"]), "d_region.png", out)]
    written.append(save(plot_eigenvalues(*designs("mrc-2dof")), "closed_loop_eigenvalues.png", out))
    return written


def _results(out):

    default, first = gains("mrc-2dof"), gains("mrc-block-diagonal")
    coords = {c: sc.turbulent_family(controller=first, coordinates=c) for c in ("deviation", "absolute")}
    written = [save(plot_coordinates({c: runs[16.0] for c, runs in coords.items()}), "results_coordinates.png", out),
               save(plot_turbulent(sc.turbulent_family(controller=default)), "results_turbulent.png", out)]
    written.append(save(plot_gust(sc.gust_family(controller=default)), "results_gust.png", out))
    written.append(save(plot_windup(sc.gust(12.0, controller=first), sc.gust(12.0, controller=first, anti_windup=True)),
                        "results_gust_windup.png", out))
    frt = {m: sc.frt(controller=default, fault_mode=m) for m in ("lift-limits", "keep-limits", "remove-torque")}
    written.append(save(plot_frt(frt["lift-limits"]), "results_frt.png", out))
    written.append(save(plot_frt_limits(frt, window=FRT_WINDOW), "results_frt_modes.png", out))
    written.append(save(plot_frt(frt["remove-torque"], window=FRT_WINDOW), "results_frt_removed.png", out))
    written.append(save(plot_simultaneous(sc.simultaneous(controller=default)), "results_simultaneous.png", out))
    written.append(save(plot_speed_increase(sc.speed_increase(controller=first), default_aerodynamics(nrel5mw())),
                        "discussion_speed_increase.png", out))
    return written


def comparison_figures(out, names=None, *, duration: float = 100.0, seeds=COMPARISON_SEEDS) -> list[Path]:
    """Write the comparison group's figures (default: all of them) into ``out``, as the chapter draws them.

    Both this and ``book/comparison.md`` compute with :func:`wtmrc.report.comparison_study` and
    :func:`wtmrc.report.comparison_monte_carlo` and draw with
    ``wtmrc.report.plots.comparison.plot_figures``. The campaign runs only when
    ``comparison_montecarlo.png`` is asked for.

    Parameters
    ----------
    out : str or os.PathLike
        Folder.
    names : sequence of str, optional
        File names of the group.
    duration : float, optional
        Length of the turbulent runs (s); shorter ones only in tests.
    seeds : int, optional
        Seeds per wind speed of the campaign.

    Returns
    -------
    list of pathlib.Path
    """
    names = list(files("comparison") if names is None else names)
    campaign = comparison_monte_carlo(seeds) if "comparison_montecarlo.png" in names else None
    figs = comparison_plots.plot_figures(comparison_study(duration=duration), campaign, names)
    return [save(fig, name, out) for name, fig in figs.items()]


def _iea15mw(out):

    return [save(fig, name, out) for name, fig in iea15mw_plots.plot_figures(iea15mw_study()).items()]


def _measured(out):

    figs = measured_plots.plot_figures(measured_study(), measured_noise_sweep(), measured_monte_carlo())
    return [save(fig, name, out) for name, fig in figs.items()]


def _frt_electrical(out):

    return [save(plot_electrical_frt(frt_electrical_runs(profile=k), title=ELECTRICAL_FRT_TITLES[k]), name, out)
            for k, name in (("zero", "frt_electrical_zero.png"), ("grid-code", "frt_electrical_grid_code.png"))]


def _rosco(out):

    figs = comparison_plots.plot_rosco_figures(rosco_paired_runs(), rosco_monte_carlo(),
                              rosco_monte_carlo(controllers=ESTIMATED_CONTROLLERS, measurements="estimated"))
    return [save(fig, name, out) for name, fig in figs.items()]


def _whole_region(out):

    turbine = nrel5mw()
    model = DriveTrainActuatorModel(turbine, Aerodynamics(turbine))
    ts = region_ts(model, 24)
    rows = region_error_sweep(model, SWEEP_RULE_COUNTS)
    return [save(plot_operating_strategy(strategy_curve(model.aero), ts.operating_points), "whole_region_strategy.png", out),
            save(cp_surface_figure(), "whole_region_cp_surface.png", out),
            save(plot_region_ts_error(rows), "whole_region_ts_error.png", out),
            save(synthesis_figure(), "whole_region_synthesis.png", out),
            save(frozen_poles_figure(), "whole_region_frozen_poles.png", out),
            save(ramp_figure(), "whole_region_ramp.png", out),
            save(production_figure(production_study()), "whole_region_power_curve.png", out)]


def _openfast(out):
    # the OpenFAST study stands on the DISCON exporter's chain, a floor above every other study
    # layers: only this group needs it; at the top it would lengthen the longest import chain
    import wtmrc.report.openfast_comparison as oc

    figs = {**oc.openfast_figures(oc.seed_campaigns(), oc.three_dof_seed_campaigns()), **oc.openfast_event_figures()}
    return [save(fig, name, out) for name, fig in figs.items()]


_PRODUCERS = {"turbine": _turbine, "mrc": _mrc, "design": _design, "results": _results, "comparison": comparison_figures,
              "iea15mw": _iea15mw, "measured": _measured, "frt_electrical": _frt_electrical, "rosco": _rosco,
              "whole_region": _whole_region, "openfast": _openfast}


def make(out_dir, groups=None) -> list[Path]:
    """Recompute the figures of ``groups`` (default: all) and write them into ``out_dir``.

    Raises
    ------
    UnknownGroupError
        If a group is not in :data:`GROUPS` (before anything is computed).
    """
    groups = GROUPS if groups is None else check_groups(groups)
    out = Path(out_dir)
    written = []
    for group in groups:
        paths = _PRODUCERS[group](out)
        names = sorted(p.name for p in paths)
        if names != sorted(files(group)):  # pragma: no cover - a producer out of step with FIGURES
            raise RuntimeError(f"group {group!r} wrote {names}, the registry lists {sorted(files(group))}")
        written.extend(paths)
    return written
