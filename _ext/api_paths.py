"""Sphinx extension of the wtmrc book: a name exported by a subpackage resolves to its module.

The API pages document wtmrc module by module (``wtmrc.sim.simulator.simulate``), while the
docstrings and chapters name the public face (``wtmrc.sim.simulate``: every subpackage
re-exports its modules' public names). At ``missing-reference`` this extension retries a Python
reference ``wtmrc.SUB.NAME[.ATTR]`` as ``wtmrc.SUB.MODULE.NAME[.ATTR]``, with ``MODULE`` the one
of the subpackage's modules that defines ``NAME``; anything still unresolved stays a warning
(the book builds with ``-n -W``).
"""

from __future__ import annotations

import ast
import importlib
from functools import lru_cache
from pathlib import Path


@lru_cache(maxsize=None)
def _defined_in(subpackage: str) -> dict[str, list[str]]:
    """``{name: [module, ...]}``: the subpackage's modules that define a top-level name, then those that import it."""
    package = importlib.import_module(subpackage)
    defines: dict[str, list[str]] = {}
    imports: dict[str, list[str]] = {}
    for path in sorted(Path(package.__file__).parent.rglob("*.py")):
        if path.name == "__init__.py":
            continue
        module = subpackage + "." + ".".join(path.relative_to(Path(package.__file__).parent).with_suffix("").parts)
        for node in ast.parse(path.read_text()).body:
            names = []
            if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
                names = [node.name]
            elif isinstance(node, ast.Assign):
                names = [t.id for t in node.targets if isinstance(t, ast.Name)]
            elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
                names = [node.target.id]
            elif isinstance(node, ast.ImportFrom):
                for alias in node.names:
                    imports.setdefault(alias.asname or alias.name, []).append(module)
            for name in names:
                defines.setdefault(name, []).append(module)
    return {name: defines.get(name, []) + imports.get(name, []) for name in set(defines) | set(imports)}


SUBPACKAGES = ("plant", "design", "control", "measure", "sim", "study", "report")


def _candidates(target: str, here: str):
    """Fully qualified names ``target`` may mean, most likely first."""
    parts = target.split(".")
    if parts[0] == "wtmrc" and len(parts) >= 3 and parts[1] in SUBPACKAGES:
        subs, name, rest = [parts[1]], parts[2], parts[3:]
    elif parts[0] != "wtmrc":  # a short name written in a module that was split: look in its subpackage first
        own = here.split(".")[1] if here.startswith("wtmrc.") and len(here.split(".")) > 1 else None
        subs = ([own] if own in SUBPACKAGES else []) + [s for s in SUBPACKAGES if s != own]
        name, rest = parts[0], parts[1:]
    else:
        return
    for sub in subs:
        for module in _defined_in(f"wtmrc.{sub}").get(name, []):
            yield ".".join([module, name] + rest)


def _retry(app, env, node, contnode):
    if node.get("refdomain") != "py":
        return None
    domain = env.get_domain("py")
    for alternative in _candidates(node.get("reftarget", ""), node.get("py:module") or ""):
        found = domain.resolve_xref(env, node["refdoc"], app.builder, node["reftype"], alternative, node, contnode)
        if found is not None:
            return found
    return None


def setup(app):
    app.connect("missing-reference", _retry)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
