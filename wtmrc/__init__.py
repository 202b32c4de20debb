"""wtmrc: model reference control of wind turbines with Takagi-Sugeno fuzzy systems.

An executable reproduction of Brunner, Fortmann and Schulte, "Model Reference
Control for Wind Turbine Systems in Full Load Region based on Takagi-Sugeno Fuzzy
Systems", on the NREL 5 MW reference turbine, and a library to design the same
kind of controller for other turbines.

The package is the pipeline, one subpackage a stage, each importing only from
the stages before it:

============  ===========================================================================
``plant``     turbine data and aerodynamics, turbine files, the nonlinear models, TS model, wind
``design``    model-reference augmentation, PDC laws, D-regions, LMI synthesis, verification,
              the designed controllers and their cache
``control``   the Controller protocol, the control laws, the MRC and PI controllers
``measure``   sensors, estimators, a controller on estimated measurements
``export``    the MRC controller and its estimators as a DISCON shared library (C)
``sim``       the simulator (compiled kernel, ``simulate``, ``simulate_batch``, inputs)
``study``     scenarios, the controller registry, metrics, evaluation, Monte Carlo
``report``    tables, the book's figures, the chapters' studies, plots
============  ===========================================================================

Every public name of a subpackage is also a name of ``wtmrc`` (``from wtmrc import
simulate, nrel5mw``); the subpackage is imported on first use, so that
``import wtmrc`` itself costs nothing.
"""

from __future__ import annotations

import importlib

from wtmrc._version import __version__  # noqa: F401

#: The subpackages, in pipeline order (each imports only from those before it).
SUBPACKAGES = ("plant", "design", "control", "measure", "export", "sim", "study", "report")


def _public_names() -> list[str]:
    names: list[str] = []
    for sub in SUBPACKAGES:
        names.extend(importlib.import_module(f"{__name__}.{sub}").__all__)
    return names


def __getattr__(name: str):
    """A public name of a subpackage, importing that subpackage on first use (PEP 562)."""
    if name == "__all__":
        return _public_names()
    if name.startswith("__"):
        raise AttributeError(name)
    for sub in SUBPACKAGES:
        module = importlib.import_module(f"{__name__}.{sub}")
        if name in module.__all__:
            return getattr(module, name)
    raise AttributeError(f"module 'wtmrc' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_public_names()))
