"""The public face of a subpackage: its curated names, each module imported when one of its names is first asked for.

A subpackage's ``__init__`` lists which names of which of its modules it
exports and hands the table to :func:`public_face`; ``import wtmrc.study``
then imports nothing more, and ``wtmrc.study.monte_carlo`` imports
:mod:`wtmrc.study.montecarlo` on first use (PEP 562). Inside the package no
module imports through a subpackage ``__init__`` (the layers contract,
``tests/test_layers.py``): the faces are for readers and users, so importing
one module of a stage never imports the whole stage.
"""

from __future__ import annotations

import importlib


def public_face(package: str, exports: dict[str, tuple[str, ...]]):
    """``(__all__, __getattr__, __dir__)`` of the subpackage ``package`` that exports ``exports``.

    Parameters
    ----------
    package : str
        The subpackage's ``__name__``.
    exports : dict
        Module name (relative to ``package``, or absolute for a module outside it, such
        as ``"wtmrc.exceptions"``) -> the names it exports, in the order ``__all__`` lists them.

    Raises
    ------
    ValueError
        If one name is exported by two modules.
    """
    owner: dict[str, str] = {}
    for module, names in exports.items():
        for name in names:
            if name in owner:
                raise ValueError(f"{package} exports {name!r} from both {owner[name]} and {module}")
            owner[name] = module

    def __getattr__(name: str):
        if name not in owner:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        module = owner[name]
        return getattr(importlib.import_module(module if module.startswith("wtmrc.") else f"{package}.{module}"), name)

    def __dir__() -> list[str]:
        return sorted(owner)

    return list(owner), __getattr__, __dir__
