"""The one list of the book's figures, used by the chapters and by ``wtmrc figures``.

Every figure file of the book is a :class:`FigureSpec` in :data:`FIGURES`: its
file name, its group (the ``wtmrc figures --only`` name), the chapter that shows
it and, where it regenerates one, the paper's figure number. The chapters save
their figures with :func:`save` (which refuses a name that is not registered)
and show them with a MyST ``{figure}`` directive; :func:`make` recomputes a
group as the chapters do and writes exactly the group's files. A test checks
that the registered files are exactly those the chapters show.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from wtmrc.design.mrc import augment, first_order_reference
from wtmrc.design.specs import ROTOR_SPEED_SPEC, TORQUE_SPEC
from wtmrc.exceptions import UnknownGroupError
from wtmrc.plant.models import DriveTrainActuatorModel
from wtmrc.plant.ts import DEFAULT_RULES, TSModel
from wtmrc.plant.turbine import Aerodynamics, nrel5mw
from wtmrc.report.frt_electrical import frt_electrical_runs
from wtmrc.report.plots._style import save_figure
from wtmrc.report.plots.comparison import plot_figures as plot_comparison_figures
from wtmrc.report.plots.comparison import plot_rosco_figures
from wtmrc.report.plots.design import plot_d_region, plot_eigenvalues
from wtmrc.report.plots.diagram import plot_mrc_structure
from wtmrc.report.plots.frt_electrical import ELECTRICAL_FRT_TITLES, plot_electrical_frt
from wtmrc.report.plots.iea15mw import plot_figures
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

__all__ = ["COMPARISON_SEEDS", "FigureSpec", "FIGURES", "GROUPS", "check_groups", "files", "spec", "save", "make",
           "mrc_diagram_model", "comparison_figures"]


@dataclass(frozen=True)
class FigureSpec:
    """One figure of the book.

    Attributes
    ----------
    file : str
        File name in ``figures/`` (PNG).
    group : str
        Group name of ``wtmrc figures --only``.
    chapter : str
        Chapter (``book/<chapter>.md``) that shows it.
    paper_figure : int or None
        Number of the paper's figure it regenerates, ``None`` if it is not in the paper.
    """

    file: str
    group: str
    chapter: str
    paper_figure: int | None = None


#: Every figure of the book, in book order.
FIGURES: tuple[FigureSpec, ...] = (
    FigureSpec("operating_points.png", "turbine", "turbine", 2),
    FigureSpec("pitch_curve.png", "turbine", "turbine", 3),
    FigureSpec("ts_approximation_error.png", "turbine", "turbine"),
    FigureSpec("mrc_structure.png", "mrc", "mrc", 1),
    FigureSpec("d_region.png", "design", "lmi", 4),
    FigureSpec("closed_loop_eigenvalues.png", "design", "design", 6),
    FigureSpec("results_coordinates.png", "results", "results"),
    FigureSpec("results_turbulent.png", "results", "results_turbulent", 5),
    FigureSpec("results_gust.png", "results", "results_gust", 7),
    FigureSpec("results_gust_windup.png", "results", "results_gust"),
    FigureSpec("results_frt.png", "results", "results_frt", 8),
    FigureSpec("results_frt_modes.png", "results", "results_frt"),
    FigureSpec("results_frt_removed.png", "results", "results_frt"),
    FigureSpec("results_simultaneous.png", "results", "results_simultaneous", 9),
    FigureSpec("discussion_speed_increase.png", "results", "discussion"),
    FigureSpec("comparison_gain_schedule.png", "comparison", "comparison"),
    FigureSpec("comparison_turbulent_16.png", "comparison", "comparison"),
    FigureSpec("comparison_turbulent_12_seed6.png", "comparison", "comparison"),
    FigureSpec("comparison_frt.png", "comparison", "comparison"),
    FigureSpec("comparison_montecarlo.png", "comparison", "comparison"),
    FigureSpec("iea15mw_eigenvalues.png", "iea15mw", "iea15mw"),
    FigureSpec("iea15mw_turbulent.png", "iea15mw", "iea15mw"),
    FigureSpec("iea15mw_gust.png", "iea15mw", "iea15mw"),
    FigureSpec("iea15mw_frt.png", "iea15mw", "iea15mw"),
    FigureSpec("measured_scenarios.png", "measured", "measured"),
    FigureSpec("measured_estimators.png", "measured", "measured"),
    FigureSpec("measured_pi.png", "measured", "measured"),
    FigureSpec("measured_montecarlo.png", "measured", "measured"),
    FigureSpec("measured_noise_sweep.png", "measured", "measured"),
    FigureSpec("frt_electrical_zero.png", "frt_electrical", "frt_electrical"),
    FigureSpec("frt_electrical_grid_code.png", "frt_electrical", "frt_electrical"),
    FigureSpec("rosco_turbulent_16.png", "rosco", "rosco"),
    FigureSpec("rosco_montecarlo.png", "rosco", "rosco"),
    FigureSpec("rosco_montecarlo_estimated.png", "rosco", "rosco"),
)

#: Group names in book order.
GROUPS: tuple[str, ...] = tuple(dict.fromkeys(f.group for f in FIGURES))


def check_groups(groups) -> tuple[str, ...]:
    """Return ``groups`` as a tuple; :class:`UnknownGroupError` names any group not in :data:`GROUPS`."""
    groups = tuple(groups)
    unknown = [g for g in groups if g not in GROUPS]
    if unknown:
        raise UnknownGroupError(f"unknown figure group(s) {', '.join(map(repr, unknown))}; "
                                f"the groups are {', '.join(GROUPS)}")
    return groups


def files(group: str | None = None) -> tuple[str, ...]:
    """File names of all figures, or of one group's."""
    if group is not None:
        check_groups([group])
    return tuple(f.file for f in FIGURES if group is None or f.group == group)


def spec(name: str) -> FigureSpec:
    """The :class:`FigureSpec` of the file ``name``; ``ValueError`` if it is not registered."""
    for f in FIGURES:
        if f.file == name:
            return f
    raise ValueError(f"figure {name!r} is not in wtmrc.report.FIGURES; add it there first")


def save(fig, name: str, folder="../figures") -> Path:
    """Save a registered figure byte-stably into ``folder`` and close it.

    The chapters run in ``book/``, so the default ``folder`` is the repository's
    ``figures/``; the page shows the file through a ``{figure}`` directive.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    name : str
        File name; must be in :data:`FIGURES`.
    folder : str or os.PathLike, optional

    Returns
    -------
    pathlib.Path
    """
    import matplotlib.pyplot as plt


    spec(name)
    path = save_figure(fig, Path(folder) / name)
    plt.close(fig)
    return path


# ---------------------------------------------------------------------------------------------
# Producers: one per group, computing as the chapters do (the chapters call the same functions).

def _turbine(out):

    turbine = nrel5mw()
    aero = Aerodynamics(turbine)
    ts = TSModel.from_model(DriveTrainActuatorModel(turbine, aero), DEFAULT_RULES)
    return [save(plot_operating_points(aero, ts), "operating_points.png", out),
            save(plot_pitch_curve(aero, ts), "pitch_curve.png", out),
            save(plot_ts_error(ts), "ts_approximation_error.png", out)]


def mrc_diagram_model():
    """The augmented TS model that ``book/mrc.md`` draws in Fig. 1: the torque design's.

    The 3-DOF drive train with the 0.3 s torque actuator and the reference model
    with time constants 4 s and 0.3 s, as in the MRC chapter.
    """

    turbine = nrel5mw()
    ts4 = TSModel.from_model(DriveTrainActuatorModel(turbine, Aerodynamics(turbine)))
    return augment(ts4, first_order_reference(4.0, 0.3), integrator_names=("x_I_omega", "x_I_T"))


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
    written.append(save(plot_speed_increase(sc.speed_increase(controller=first), Aerodynamics(nrel5mw())),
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
    figs = plot_comparison_figures(comparison_study(duration=duration), campaign, names)
    return [save(fig, name, out) for name, fig in figs.items()]


def _iea15mw(out):

    return [save(fig, name, out) for name, fig in plot_figures(iea15mw_study()).items()]


def _measured(out):
    # layers: each plots module has its own plot_figures; the measured group's is taken here by that name
    from wtmrc.report.plots.measured import plot_figures

    figs = plot_figures(measured_study(), measured_noise_sweep(), measured_monte_carlo())
    return [save(fig, name, out) for name, fig in figs.items()]


def _frt_electrical(out):

    return [save(plot_electrical_frt(frt_electrical_runs(profile=k), title=ELECTRICAL_FRT_TITLES[k]), name, out)
            for k, name in (("zero", "frt_electrical_zero.png"), ("grid-code", "frt_electrical_grid_code.png"))]


def _rosco(out):

    figs = plot_rosco_figures(rosco_paired_runs(), rosco_monte_carlo(),
                              rosco_monte_carlo(controllers=ESTIMATED_CONTROLLERS, measurements="estimated"))
    return [save(fig, name, out) for name, fig in figs.items()]


_PRODUCERS = {"turbine": _turbine, "mrc": _mrc, "design": _design, "results": _results, "comparison": comparison_figures,
              "iea15mw": _iea15mw, "measured": _measured, "frt_electrical": _frt_electrical, "rosco": _rosco}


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
