"""The IEA 15 MW chapter's computations and figures (``book/iea15mw.md``).

:func:`compute` designs the turbine's controller from its turbine file and runs
the MRC and the ROSCO-tuned PI baseline on the three scenarios;
:func:`make_figures` writes the chapter's figures from it (``wtmrc figures
--only iea15mw``).
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["FIGURES", "compute", "controller_runs", "make_figures", "plot_figures", "scenario_rows", "scenario_summaries"]

#: File names of the chapter's figures.
FIGURES = ("iea15mw_eigenvalues.png", "iea15mw_turbulent.png", "iea15mw_gust.png", "iea15mw_frt.png")


def compute(turbine="iea15mw", *, wind_speed: float = 16.0, seed: int = 1, frt_output_dt: float = 0.002) -> dict:
    """Designs and scenario runs of the chapter (about 25 s for the IEA 15 MW).

    Returns
    -------
    dict
        ``turbine``, ``wind_speed``; ``rotor``, ``torque`` (:class:`wtmrc.design.Design`),
        ``combined`` (:class:`wtmrc.design.CombinedDesign`), ``gains``
        (:class:`wtmrc.design.MRCController` built from them: ``"mrc-block-diagonal"``, the
        first reproduction's controller), ``pi``
        (:class:`wtmrc.baseline.PIBaseline`); ``turbulent``, ``gust``,
        ``frt``: ``{"mrc": SimulationResult, "pi": SimulationResult}`` at
        ``wind_speed`` (turbulence seed ``seed``; the FRT recorded every
        ``frt_output_dt`` s so that the 31 Hz mode shows).
    """
    from wtmrc import scenarios
    from wtmrc.design import controller, controller_designs
    from wtmrc.turbines import load_turbine

    t = load_turbine(turbine)
    aero = t.aero()
    # the first reproduction's controller (Table I's rules of thumb, block-diagonal formulation)
    name = "mrc-block-diagonal"
    rotor, torque, combined = controller_designs(name, turbine=t.params, aero=aero, specs=t.design_specs())
    gains = controller(name, turbine=t.params, aero=aero, specs=t.design_specs())
    pi = t.baseline_controller()
    out = {"turbine": t, "wind_speed": float(wind_speed), "seed": int(seed), "frt_output_dt": float(frt_output_dt),
           "rotor": rotor, "torque": torque, "combined": combined, "gains": gains, "pi": pi}
    ctrls = {"mrc": gains, "pi": pi}
    out["turbulent"] = {k: scenarios.turbulent(wind_speed, seed=seed, turbine=t, controller=c) for k, c in ctrls.items()}
    out["gust"] = {k: scenarios.gust(wind_speed, turbine=t, controller=c) for k, c in ctrls.items()}
    out["frt"] = {k: scenarios.frt(wind_speed, turbine=t, controller=c, output_dt=frt_output_dt)
                  for k, c in ctrls.items()}
    return out


def controller_runs(data: dict, name: str = "mrc-2dof") -> dict:
    """The chapter's three scenarios under the MRC controller ``name`` of :data:`wtmrc.design.CONTROLLERS`,
    on the same turbine, wind speed, seed and recording step as :func:`compute`'s runs.

    Returns ``{"turbulent" | "gust" | "frt": SimulationResult}``.
    """
    from wtmrc import scenarios

    t, v = data["turbine"], data["wind_speed"]
    gains = scenarios.turbine_gains(t, name)
    return {
        "turbulent": scenarios.turbulent(v, seed=data["seed"], turbine=t, controller=gains),
        "gust": scenarios.gust(v, turbine=t, controller=gains),
        "frt": scenarios.frt(v, turbine=t, controller=gains, output_dt=data["frt_output_dt"]),
    }


def scenario_summaries(data: dict) -> dict:
    """``{"turbulent" | "gust" | "frt": {"mrc": row, "pi": row}}`` of :func:`compute`'s runs
    (:func:`wtmrc.evaluation.turbulent_summary`, ``gust_summary``, ``frt_summary``)."""
    from wtmrc.evaluation import frt_summary, gust_summary, turbulent_summary

    p, v = data["turbine"].params, data["wind_speed"]
    return {
        "turbulent": {k: turbulent_summary({v: r}, p)[0] for k, r in data["turbulent"].items()},
        "gust": {k: gust_summary({v: r}, p)[0] for k, r in data["gust"].items()},
        "frt": {k: frt_summary(r, p) for k, r in data["frt"].items()},
    }


#: The rows of the chapter's scenario table: (label, scenario, key of the summary row).
_SCENARIO_ROWS = (
    ("turbulence: rotor-speed RMS error (p.u.)", "turbulent", "speed_rms_error"),
    ("turbulence: torque RMS error, settled (p.u.)", "turbulent", "torque_rms_error_settled"),
    ("gust: max rotor speed (p.u.)", "gust", "speed_max"),
    ("gust: min pitch (deg)", "gust", "pitch_min_deg"),
    ("FRT: lowest generator torque (p.u.)", "frt", "torque_min"),
    ("FRT: max rotor speed (p.u.)", "frt", "speed_max"),
)


def scenario_rows(summaries: dict) -> list[dict]:
    """Rows ``what``, ``mrc``, ``pi`` of the chapter's table from :func:`scenario_summaries`."""
    return [{"what": label, **{c: summaries[s][c][key] for c in ("mrc", "pi")}} for label, s, key in _SCENARIO_ROWS]


def plot_figures(data: dict) -> dict:
    """The chapter's four figures (file name -> matplotlib figure) from :func:`compute`'s ``data``."""
    from wtmrc.plots.comparison import plot_frt_pair, plot_paired_runs
    from wtmrc.plots.design import plot_eigenvalues

    d = data
    p = d["turbine"].params
    figs = [
        plot_eigenvalues(d["rotor"], d["torque"], d["combined"]),
        plot_paired_runs(d["turbulent"], p, title=f"{d['turbine'].title}: turbulence, 16 m/s mean"),
        plot_paired_runs(d["gust"], p, title=f"{d['turbine'].title}: extreme operating gust from 16 m/s"),
        plot_frt_pair(d["frt"], p, window=(1.0, 8.0)),
    ]
    return dict(zip(FIGURES, figs))


def make_figures(out_dir, data: dict | None = None) -> list[Path]:
    """Write :data:`FIGURES` into ``out_dir`` through :func:`wtmrc.plots.registry.save`; returns the paths."""
    from wtmrc.plots.registry import save

    figs = plot_figures(compute() if data is None else data)
    return [save(fig, name, out_dir) for name, fig in figs.items()]
