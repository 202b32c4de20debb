"""The layers contract: which part of wtmrc may import which (ARCHITECTURE.md, "Layers").

Read from the source with :mod:`ast`, so a new upward import, a circle or a hidden
import fails here on the next run, before anyone has to find it in a traceback.

The rules:

* the layers, lowest first: the base modules (``_version``, ``exceptions``, ``_validation``, ``_io``,
  ``_exports``, ``_reproducible``),
  then ``plant``, ``design``, ``control``, ``measure``, ``export``, ``sim``, ``study``, ``report`` and the
  command line (``cli``, ``commands``, ``__main__``). A module imports wtmrc modules of its own
  layer or of lower ones only;
* inside a layer the modules form no circle;
* imports of wtmrc modules stand at the top of a module. At most
  :data:`MAX_FUNCTION_LEVEL` sit inside a function, each with a ``# layers:`` comment on its
  line or the line above saying why (third-party imports such as cvxpy, matplotlib, dask or
  numba may sit in functions freely: they keep start-up short);
* inside the package a name is imported from the module that defines it, never through a
  subpackage's ``__init__`` (the ``__init__`` files are the public face, for chapters and users);
* the longest chain of top-level imports between wtmrc's modules is at most
  :data:`MAX_CHAIN` modules long (a module stands one floor above everything it imports);
* no function is longer than :data:`MAX_FUNCTION_LINES` lines of code (its signature and body;
  docstrings, comments and blank lines left out; a nested function counts in its parent too).
"""

from __future__ import annotations

import ast
import io
import tokenize
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "wtmrc"

#: The layers, lowest first: a module may import from its own layer and those before it.
LAYERS = (
    ("base", ("wtmrc._version", "wtmrc.exceptions", "wtmrc._validation", "wtmrc._io", "wtmrc._exports",
              "wtmrc._reproducible")),
    ("plant", ("wtmrc.plant",)),
    ("design", ("wtmrc.design",)),
    ("control", ("wtmrc.control",)),
    ("measure", ("wtmrc.measure",)),
    ("export", ("wtmrc.export",)),
    ("sim", ("wtmrc.sim",)),
    ("study", ("wtmrc.study",)),
    ("report", ("wtmrc.report",)),
    ("cli", ("wtmrc.cli", "wtmrc.commands", "wtmrc.__main__")),
)
MAX_FUNCTION_LEVEL = 10
#: At most 10 modules: a module stands one floor above everything it imports, and the floors are
#: the figure command, the chapters' studies or the OpenFAST runs, the Monte Carlo or the DISCON
#: library, the scenarios or the measured runs or the parameter export, the controller registry or
#: the simulator or the measured controllers, a controller class (PI or MRC) or the design cache,
#: the control laws or the PI tuning or the verification, the operating strategy or the models or the
#: PDC law, the turbine or the memberships, and the validation (which imports no wtmrc module:
#: a wrong type is Python's own TypeError).
MAX_CHAIN = 10
#: Lines of code a function may have (signature and body, without docstring, comments and blank lines).
MAX_FUNCTION_LINES = 80


def _modules() -> dict[str, Path]:
    out = {}
    for path in PACKAGE.rglob("*.py"):
        parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


MODULES = _modules()


def layer_of(module: str) -> int:
    """Index in :data:`LAYERS` of a wtmrc module (the top-level ``wtmrc`` package: above all)."""
    for k, (_, prefixes) in enumerate(LAYERS):
        if any(module == p or module.startswith(p + ".") for p in prefixes):
            return k
    if module == "wtmrc":
        return len(LAYERS)
    raise AssertionError(f"{module} is in no layer of the contract: add it to LAYERS")


def _targets(module: str, node) -> list[str]:
    if isinstance(node, ast.ImportFrom):
        if node.level:
            base = module.split(".") if MODULES[module].name == "__init__.py" else module.split(".")[:-1]
            base = base[:len(base) - node.level + 1]
            name = ".".join(base + ([node.module] if node.module else []))
        else:
            name = node.module or ""
        return [f"{name}.{a.name}" if f"{name}.{a.name}" in MODULES else name for a in node.names]
    return [a.name for a in node.names]


def _module_level(tree):
    """``id`` of every node that runs when the module is imported: not inside a function or class body."""
    stack = list(tree.body)
    while stack:
        node = stack.pop()
        yield id(node)
        if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef, ast.Lambda)):
            stack.extend(ast.iter_child_nodes(node))


def _imports():
    """``(module, target, line, at_top, why)`` for every import of a wtmrc module by a wtmrc module."""
    rows = []
    for module, path in MODULES.items():
        source = path.read_text()
        lines = source.splitlines()
        tree = ast.parse(source)
        top = set(_module_level(tree))
        for node in ast.walk(tree):
            if not isinstance(node, (ast.Import, ast.ImportFrom)):
                continue
            for target in _targets(module, node):
                if target in MODULES and target != module:
                    context = lines[node.lineno - 1] + (lines[node.lineno - 2] if node.lineno > 1 else "")
                    rows.append((module, target, node.lineno, id(node) in top, "# layers:" in context))
    return rows


IMPORTS = _imports()


def _graph() -> dict[str, set[str]]:
    graph: dict[str, set[str]] = {m: set() for m in MODULES}
    for module, target, _, at_top, _ in IMPORTS:
        if at_top:
            graph[module].add(target)
    return graph


def test_every_module_is_in_a_layer():
    for module in MODULES:
        layer_of(module)


def test_no_upward_import():
    def name(module):
        k = layer_of(module)
        return LAYERS[k][0] if k < len(LAYERS) else "the package's public face"

    upward = [f"{m} (layer {name(m)}) imports {t} (layer {name(t)}), line {line}"
              for m, t, line, _, _ in IMPORTS if m != "wtmrc" and layer_of(t) > layer_of(m)]
    assert not upward, "upward imports:\n" + "\n".join(upward)


def test_no_import_circle():
    graph = _graph()
    state: dict[str, int] = {}
    circles = []

    def visit(m, path):
        state[m] = 1
        for t in sorted(graph[m]):
            if state.get(t) == 1:
                circles.append(" -> ".join(path[path.index(t):] + [t]))
            elif t not in state:
                visit(t, path + [t])
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m, [m])
    assert not circles, "import circles:\n" + "\n".join(circles)


def test_function_level_imports_are_few_and_explained():
    inner = [(m, t, line, why) for m, t, line, at_top, why in IMPORTS if not at_top]
    unexplained = [f"{m}:{line} imports {t}" for m, t, line, why in inner if not why]
    assert not unexplained, "function-level imports of wtmrc modules without a '# layers:' comment:\n" + \
        "\n".join(unexplained)
    assert len(inner) <= MAX_FUNCTION_LEVEL, f"{len(inner)} function-level imports of wtmrc modules"


def test_no_import_through_a_subpackage_init():
    inits = {m for m, p in MODULES.items() if p.name == "__init__.py"}
    through = [f"{m}:{line} imports {t}" for m, t, line, _, _ in IMPORTS
               if t in inits and MODULES[m].name != "__init__.py" and m != "wtmrc"
               and not t.startswith(m.rsplit(".", 1)[0] + ".")]
    assert not through, "imports through a subpackage __init__ inside the package:\n" + "\n".join(through)


def longest_chain() -> list[str]:
    """The longest chain of top-level imports between wtmrc's modules (a module above what it imports)."""
    graph = _graph()
    memo: dict[str, list[str]] = {}

    def chain(m, seen=()):
        if m in memo:
            return memo[m]
        best = max((chain(t, seen + (m,)) for t in graph[m] if t not in seen), key=len, default=[])
        memo[m] = [m] + best
        return memo[m]

    return max((chain(m) for m in graph), key=len)


def test_longest_chain_of_imports():
    chain = longest_chain()
    assert len(chain) <= MAX_CHAIN, f"{len(chain)} modules: " + " <- ".join(chain)


@pytest.mark.parametrize("sub", ["plant", "design", "control", "measure", "export", "sim", "study", "report"])
def test_subpackage_exports_its_public_names(sub):
    import importlib

    module = importlib.import_module(f"wtmrc.{sub}")
    assert module.__all__, f"wtmrc.{sub} exports nothing"
    missing = [n for n in module.__all__ if not hasattr(module, n)]
    assert not missing, f"wtmrc.{sub}.__all__ names what it does not have: {missing}"


def test_top_level_names_are_unique_and_resolve():
    import importlib

    import wtmrc

    seen: dict[str, str] = {}
    for sub in wtmrc.SUBPACKAGES:
        for name in importlib.import_module(f"wtmrc.{sub}").__all__:
            assert name not in seen, f"{name} is exported by both wtmrc.{seen[name]} and wtmrc.{sub}"
            seen[name] = sub
    assert sorted(wtmrc.__all__) == sorted(seen)
    assert wtmrc.simulate is importlib.import_module("wtmrc.sim").simulate
    with pytest.raises(AttributeError, match="no attribute 'not_a_name'"):
        wtmrc.not_a_name  # noqa: B018


def _function_lengths():
    """``(lines of code, "module:line name")`` of every function of wtmrc (see :data:`MAX_FUNCTION_LINES`)."""
    rows = []
    for module, path in MODULES.items():
        source = path.read_text()
        code = set()
        for tok in tokenize.generate_tokens(io.StringIO(source).readline):
            if tok.type not in (tokenize.COMMENT, tokenize.NL, tokenize.NEWLINE, tokenize.INDENT, tokenize.DEDENT,
                                tokenize.ENDMARKER):
                code.update(range(tok.start[0], tok.end[0] + 1))
        for node in ast.walk(ast.parse(source)):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                lines = {n for n in code if node.lineno <= n <= node.end_lineno}
                first = node.body[0]
                if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant) and isinstance(
                        first.value.value, str):
                    lines -= set(range(first.lineno, first.end_lineno + 1))
                rows.append((len(lines), f"{module}:{node.lineno} {node.name}"))
    return rows


def test_no_function_over_80_lines_of_code():
    lengths = _function_lengths()
    long = sorted((n, where) for n, where in lengths if n > MAX_FUNCTION_LINES)
    assert not long, f"functions over {MAX_FUNCTION_LINES} lines of code: {long}"
    # the measure sees code: the longest function is long, not empty
    assert max(n for n, _ in lengths) > MAX_FUNCTION_LINES // 2


def _negated_type_check(test) -> bool:
    """``test`` is ``not isinstance(...)``, alone or joined by ``and``/``or`` with other isinstance checks."""
    if isinstance(test, ast.BoolOp):
        return all(_type_check(v) for v in test.values) and any(_negated_type_check(v) for v in test.values)
    return (isinstance(test, ast.UnaryOp) and isinstance(test.op, ast.Not) and _type_check(test.operand))


def _type_check(test) -> bool:
    if isinstance(test, ast.UnaryOp) and isinstance(test.op, ast.Not):
        return _type_check(test.operand)
    if isinstance(test, ast.BoolOp):
        return all(_type_check(v) for v in test.values)
    return isinstance(test, ast.Call) and getattr(test.func, "id", None) == "isinstance"


def _type_checks_raising(name: str) -> list[str]:
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.If) and _negated_type_check(node.test):
                for stmt in node.body:
                    exc = stmt.exc.func if isinstance(stmt, ast.Raise) and isinstance(stmt.exc, ast.Call) else None
                    if exc is not None and getattr(exc, "id", None) == name:
                        found.append(f"{path.relative_to(PACKAGE.parent)}:{node.lineno}")
    return found


def test_a_wrong_type_raises_type_error():
    # a check of an argument's type alone (`if not isinstance(x, T): raise ...`) raises TypeError, as Python's own
    # do; a turbine file's wrong value raises TurbineFileError, naming the file (not matched: it raises through _err)
    assert _type_checks_raising("ValueError") == []
    assert len(_type_checks_raising("TypeError")) > 30  # the measure sees the checks
