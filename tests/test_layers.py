"""The import structure of critera/: no import circles, and no import from a higher layer.

Every module of ``critera/`` is parsed with :mod:`ast` (nothing is imported) and every
``import`` / ``from … import`` statement counts, at module level and inside functions
(a function-level import is still a dependency: it only hides a circle).  Imports by
name through :mod:`importlib` (the plugin manager's built-ins) are not seen.

1. The import graph has no strongly connected component of more than one module, except
   those listed in :data:`KNOWN_CIRCLES` (each with the reason it is still there).
2. The graph of critera's subpackages (each module counted in its subpackage:
   ``critera.postsolve.gcode`` in ``critera.postsolve``; a module directly under
   ``critera/`` is its own node) has no circle either, except those listed in
   :data:`KNOWN_PACKAGE_CIRCLES`: two packages of one layer must not import each other,
   even through modules that form no circle themselves.
3. A module imports only from its own layer or lower ones (:data:`LAYERS`, lowest first),
   except the edges listed in :data:`KNOWN_UPWARD`.

The two checkers are run on small synthetic graphs too, so that they are known to fail.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "critera"

#: The layers, lowest first.  A module belongs to the layer of the longest prefix listed
#: (``critera.intervals.linear_system`` -> ``critera.intervals``); the root package ``critera``
#: (its version) and ``critera.errors`` sit at the bottom with the interval arithmetic.
LAYERS: list[tuple[str, ...]] = [
    # critera.output_files: where an output goes and writing it never half-written (stdlib only)
    # critera.diskcache: the cache on disk of what a cold start would rebuild (stdlib only)
    # critera.kernel: the compiled bounding kernel (the prepared forms' hot pass) and the
    # choice of path; critera.intervals imports nothing of it (the kernel installs itself)
    ("critera", "critera.errors", "critera.intervals", "critera.output_files",
     "critera.kernel", "critera.diskcache"),
    # rigorous kinematics, and the compiler from sympy to point / interval evaluators
    ("critera.kinematics", "critera.compiler"),
    # the plugin registry and its record types: the DSL's functions and the robot's
    # tables are looked up there, so it sits below dsl and model
    ("critera.plugin",),
    ("critera.dsl", "critera.model", "critera.domain_conditions"),
    ("critera.evaluation", "critera.builtin"),
    ("critera.solver",),
    ("critera.report", "critera.postsolve", "critera.verify"),
    ("critera.init", "critera.placement_search", "critera.mapping", "critera.linuxcnc"),
    # what each command does (load, solve, post-solve, write), and the API, their façade
    ("critera.tasks",),
    ("critera.api",),
    ("critera.cli", "critera.__main__"),
]

#: Import circles still there, each a set of modules (a circle made of some of them is
#: accepted too).  Keep this list short: every entry is a debt.
KNOWN_CIRCLES: list[frozenset[str]] = []

#: Circles of subpackages still there, each a set of packages (``critera.report``, …).
KNOWN_PACKAGE_CIRCLES: list[frozenset[str]] = []

#: Imports from a higher layer still there: (importer, imported).
KNOWN_UPWARD: set[tuple[str, str]] = set()


# ---------------------------------------------------------------------- the graph
def module_name(path: Path, root: Path) -> str:
    parts = list(path.relative_to(root.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _resolve(name: str, modules) -> str | None:
    """The module a dotted name refers to: the longest prefix that is a module."""
    parts = name.split(".")
    for k in range(len(parts), 0, -1):
        candidate = ".".join(parts[:k])
        if candidate in modules:
            return candidate
    return None


def imports_of(module: str, source: str, is_package: bool, modules) -> set[str]:
    """The modules of ``modules`` that ``source`` imports, anywhere in the file."""
    package = module if is_package else module.rpartition(".")[0]
    out: set[str] = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            out.update(r for a in node.names if (r := _resolve(a.name, modules)))
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parts = package.split(".")
                parts = parts[: len(parts) - node.level + 1]
                base = ".".join(parts + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            for a in node.names:  # "from pkg import mod" imports the module pkg.mod
                full = f"{base}.{a.name}"
                r = full if full in modules else _resolve(base, modules)
                if r:
                    out.add(r)
    out.discard(module)
    return out


def import_graph(root: Path = PACKAGE) -> dict[str, set[str]]:
    files = {module_name(p, root): p for p in root.rglob("*.py") if "__pycache__" not in p.parts}
    return {m: imports_of(m, p.read_text(encoding="utf-8"), p.name == "__init__.py", files)
            for m, p in files.items()}


def package_of(module: str) -> str:
    """The subpackage of critera that ``module`` is in: ``critera.postsolve.gcode`` ->
    ``critera.postsolve``; ``critera.api`` and ``critera`` are their own."""
    return ".".join(module.split(".")[:2])


def package_graph(graph: dict[str, set[str]]) -> dict[str, set[str]]:
    """``graph`` with each module replaced by its package (:func:`package_of`); an import
    inside a package is no edge."""
    out: dict[str, set[str]] = {}
    for m, targets in graph.items():
        p = package_of(m)
        out.setdefault(p, set()).update(q for t in targets if (q := package_of(t)) != p)
    return out


def strongly_connected(graph: dict[str, set[str]]) -> list[set[str]]:
    """Tarjan's algorithm, iterative: the strongly connected components of ``graph``."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[set[str]] = []
    for start in graph:
        if start in index:
            continue
        work = [(start, iter(sorted(graph[start])))]
        index[start] = low[start] = len(index)
        stack.append(start)
        on_stack.add(start)
        while work:
            v, it = work[-1]
            w = next(it, None)
            if w is not None:
                if w not in graph:
                    continue
                if w not in index:
                    index[w] = low[w] = len(index)
                    stack.append(w)
                    on_stack.add(w)
                    work.append((w, iter(sorted(graph[w]))))
                elif w in on_stack:
                    low[v] = min(low[v], index[w])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[v])
            if low[v] == index[v]:
                comp = set()
                while True:
                    w = stack.pop()
                    on_stack.discard(w)
                    comp.add(w)
                    if w == v:
                        break
                out.append(comp)
    return out


def layer_of(module: str, layers=LAYERS) -> int | None:
    best, level = -1, None
    for i, names in enumerate(layers):
        for name in names:
            if (module == name or module.startswith(name + ".")) and len(name) > best:
                best, level = len(name), i
    return level


def circles(graph, known=()) -> list[set[str]]:
    """The import circles of ``graph`` that no entry of ``known`` covers."""
    return [c for c in strongly_connected(graph)
            if len(c) > 1 and not any(c <= k for k in known)]


def upward(graph, layers=LAYERS, known=frozenset()) -> list[tuple[str, str, int, int]]:
    """``(importer, imported, its layer, their layer)`` for each import from a higher layer."""
    out = []
    for m, targets in sorted(graph.items()):
        lm = layer_of(m, layers)
        for t in sorted(targets):
            lt = layer_of(t, layers)
            if lm is not None and lt is not None and lt > lm and (m, t) not in known:
                out.append((m, t, lm, lt))
    return out


# ---------------------------------------------------------------------- the checks
@pytest.fixture(scope="module")
def graph():
    return import_graph()


def test_the_graph_is_read(graph):
    # a sample of edges known to exist, module-level and function-level
    assert "critera.intervals.rounding" in graph["critera.intervals.matrix_products"]
    assert "critera.kinematics" in graph["critera.evaluation"]
    assert len(graph) > 50


def test_every_module_has_a_layer(graph):
    assert [m for m in graph if layer_of(m) is None] == []


def test_no_import_circles(graph):
    found = circles(graph, KNOWN_CIRCLES)
    assert found == [], "import circles: " + "; ".join(" <-> ".join(sorted(c)) for c in found)


def test_no_package_circles(graph):
    pg = package_graph(graph)
    found = circles(pg, KNOWN_PACKAGE_CIRCLES)
    edges = {(m, t) for m, ts in graph.items() for t in ts}

    def why(c):  # the module imports that make the circle
        return ", ".join(f"{m} -> {t}" for m, t in sorted(edges) if package_of(m) in c
                         and package_of(t) in c and package_of(m) != package_of(t))
    assert found == [], "package circles:\n" + "\n".join(
        "  " + " <-> ".join(sorted(c)) + ": " + why(c) for c in found)


def test_no_upward_imports(graph):
    found = upward(graph, known=KNOWN_UPWARD)
    names = [", ".join(LAYERS[i]) for i in range(len(LAYERS))]
    assert found == [], "imports from a higher layer:\n" + "\n".join(
        f"  {m} (layer {names[a]}) imports {t} (layer {names[b]})" for m, t, a, b in found)


def test_the_interval_layer_imports_nothing_above_it(graph):
    """critera.intervals depends on numpy only."""
    bad = {(m, t) for m, ts in graph.items() if m.startswith("critera.intervals")
           for t in ts if not t.startswith("critera.intervals")}
    assert bad == set()


# ---------------------------------------------------------------------- the checkers fail
def test_the_checkers_find_a_circle_and_an_upward_import(tmp_path):
    root = tmp_path / "critera"
    (root / "intervals").mkdir(parents=True)
    (root / "__init__.py").write_text("")
    (root / "intervals" / "__init__.py").write_text("from . import a\n")
    (root / "intervals" / "a.py").write_text("def f():\n    from critera.intervals import b\n")
    (root / "intervals" / "b.py").write_text("from .a import f\nimport critera.cli\n")
    (root / "cli.py").write_text("from critera.intervals.b import f\n")
    g = import_graph(root)
    assert g["critera.intervals.a"] == {"critera.intervals.b"}  # function-level, 'from pkg import mod'
    assert g["critera.intervals.b"] == {"critera.intervals.a", "critera.cli"}
    found = circles(g)
    assert {frozenset(c) for c in found} == {frozenset({"critera.intervals.a", "critera.intervals.b",
                                                        "critera.cli"})}
    assert circles(g, [frozenset({"critera.intervals.a", "critera.intervals.b", "critera.cli"})]) == []
    assert [(m, t) for m, t, _, _ in upward(g)] == [("critera.intervals.b", "critera.cli")]
    assert upward(g, known={("critera.intervals.b", "critera.cli")}) == []


def test_the_package_checker_finds_a_circle_the_module_checker_does_not(tmp_path):
    # report.writers -> postsolve.tables and postsolve.gcode -> report.files: no module
    # circle, but the two packages import each other (one import inside a function)
    root = tmp_path / "critera"
    for pkg in ("report", "postsolve"):
        (root / pkg).mkdir(parents=True)
        (root / pkg / "__init__.py").write_text("")
    (root / "__init__.py").write_text("")
    (root / "report" / "writers.py").write_text("from critera.postsolve.tables import t\n")
    (root / "report" / "files.py").write_text("import os\n")
    (root / "postsolve" / "tables.py").write_text("t = 1\n")
    (root / "postsolve" / "gcode.py").write_text("def w():\n    from critera.report import files\n")
    (root / "api.py").write_text("from critera.report import writers\nfrom critera import postsolve\n")
    g = import_graph(root)
    assert circles(g) == []
    pg = package_graph(g)
    assert pg["critera.report"] == {"critera.postsolve"}
    assert pg["critera.postsolve"] == {"critera.report"}
    assert pg["critera.api"] == {"critera.report", "critera.postsolve"}
    assert {frozenset(c) for c in circles(pg)} == {frozenset({"critera.report", "critera.postsolve"})}
    assert circles(pg, [frozenset({"critera.report", "critera.postsolve"})]) == []
    # the circle broken: the file code moved below both packages
    (root / "output_files.py").write_text("import os\n")
    (root / "postsolve" / "gcode.py").write_text("def w():\n    from critera import output_files\n")
    assert circles(package_graph(import_graph(root))) == []
