"""The one list of the book's figures, used by the chapters and by ``wtmrc figures``.

Every figure file of the book is a :class:`FigureSpec` in :data:`FIGURES`: its
file name, its group (the ``wtmrc figures --only`` name), the chapter that shows
it and, where it regenerates one, the paper's figure number. The chapters save
their figures with :func:`save` (which refuses a name that is not registered)
and show them with a MyST ``{figure}`` directive; ``wtmrc figures`` (its
producers, ``wtmrc/commands/figures.py``) recomputes a group as the chapters do
and writes exactly the group's files. A test checks that the registered files are
exactly those the chapters show. This list imports no study: a chapter that
saves a figure through it, or the command line that checks a group name, does
not import the computations of every other chapter.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from wtmrc.design.mrc import augment, first_order_reference
from wtmrc.exceptions import UnknownGroupError
from wtmrc.plant.models import DriveTrainActuatorModel
from wtmrc.plant.ts import TSModel
from wtmrc.plant.turbine import Aerodynamics, nrel5mw
from wtmrc.report.plots._style import save_figure

__all__ = ["FigureSpec", "FIGURES", "GROUPS", "check_groups", "files", "spec", "save", "mrc_diagram_model"]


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
    FigureSpec("whole_region_strategy.png", "whole_region", "whole_region"),
    FigureSpec("whole_region_cp_surface.png", "whole_region", "whole_region"),
    FigureSpec("whole_region_ts_error.png", "whole_region", "whole_region"),
    FigureSpec("whole_region_power_curve.png", "whole_region", "whole_region"),
    FigureSpec("whole_region_synthesis.png", "whole_region", "whole_region"),
    FigureSpec("whole_region_frozen_poles.png", "whole_region", "whole_region"),
    FigureSpec("whole_region_ramp.png", "whole_region", "whole_region"),
    FigureSpec("openfast_16.png", "openfast", "openfast"),
    FigureSpec("openfast_loads.png", "openfast", "openfast"),
    FigureSpec("openfast_gust_16.png", "openfast", "openfast"),
    FigureSpec("openfast_frt_16.png", "openfast", "openfast"),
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
def mrc_diagram_model():
    """The augmented TS model that ``book/mrc.md`` draws in Fig. 1: the torque design's.

    The 3-DOF drive train with the 0.3 s torque actuator and the reference model
    with time constants 4 s and 0.3 s, as in the MRC chapter.
    """

    turbine = nrel5mw()
    ts4 = TSModel.from_model(DriveTrainActuatorModel(turbine, Aerodynamics(turbine)))
    return augment(ts4, first_order_reference(4.0, 0.3), integrator_names=("x_I_omega", "x_I_T"))
