"""Bounds are moved outward in one place only: :mod:`critera.intervals.rounding`.

Every module of ``critera/`` and of the plugins (``plugins/*/``, their tests left out) is
parsed with :mod:`ast` (nothing is imported), and the primitives that step or widen a
float are looked for outside ``critera/intervals/rounding.py``:

- ``nextafter``, ``nexttoward``, ``spacing``, ``ulp`` of :mod:`math` or numpy (an
  attribute of the module, or a name imported from it), and ``nextafter`` /
  ``nexttoward`` of any namespace (``xp.nextafter``);
- ``finfo(…).eps`` / ``.epsneg``, ``sys.float_info.epsilon``;
- a factor ``1 ± c`` with a literal ``0 < c ≤ 1e-3`` (``x * (1 + 1e-12)``), except the
  tolerances of :data:`TOLERANCES`: comparisons, step counts and targets that are no
  bound.

The arb plugin keeps arb's own rounding (its balls, the exact comparison of a float with
a ball's end) and takes the float step from critera.intervals.rounding like every other
module.  The checker is run on small synthetic sources too, so that it is known to fail.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
OWNER = Path("critera/intervals/rounding.py")

#: the float-stepping primitives of math and numpy
PRIMITIVES = frozenset({"nextafter", "nexttoward", "spacing", "ulp"})
#: the ones no other name shares: looked for on any namespace (``xp.nextafter``)
UNAMBIGUOUS = frozenset({"nextafter", "nexttoward"})
#: the modules they come from (and the names a module is imported as)
MODULES = frozenset({"math", "numpy"})

#: ``1 ± c`` factors that are tolerances, not outward rounding: the expression that holds
#: the factor (as :func:`ast.unparse` writes it) -> why it is no bound.
TOLERANCES: dict[str, str] = {
    "accel_max * (1 - 1e-06)": "the acceleration law aims a hair inside the limit; the "
                               "law is checked against the limit itself afterwards",
    "np.asarray(delta) * (1 - 1e-09)": "a tolerance of the rate check of the acceleration law",
    "math.pi * (1 + 1e-09)": "np.unwrap's discontinuity threshold, a sampled law",
    "law.rate_max * d / h * (1 + 1e-12)": "the number of grid steps within the rate (floor)",
    "math.radians(DEFAULT_TURN_DEG) / h * (1 + 1e-12)": "the number of grid steps of a turn",
    "dt_min * (1 - 1e-09)": "the step length compared with dt_min (halving stops there)",
    "width / e * (1 + 1e-09)": "a width in a message, rounded up to 3 digits",
    "half * (1 - 1e-09)": "an arc radius compared with half the chord (a tolerance)",
}


def _small(node) -> bool:
    try:
        v = eval(compile(ast.Expression(node), "<factor>", "eval"), {"__builtins__": {}})
    except Exception:
        return False
    return isinstance(v, (int, float)) and not isinstance(v, bool) and 0 < abs(v) <= 1e-3


def outward_moves(source: str, tolerances=TOLERANCES) -> list[tuple[int, str]]:
    """``(line, what)`` for each float-stepping primitive in ``source`` (see the module)."""
    tree = ast.parse(source)
    aliases = set(MODULES)  # the names math and numpy are bound to in this file
    sys_names = {"sys"}
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name in MODULES:
                    aliases.add(a.asname or a.name)
                if a.name == "sys":
                    sys_names.add(a.asname or a.name)
    parents = {child: node for node in ast.walk(tree) for child in ast.iter_child_nodes(node)}
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and (node.module or "").split(".")[0] in MODULES:
            out += [(node.lineno, f"from {node.module} import {a.name}")
                    for a in node.names if a.name in PRIMITIVES]
        elif isinstance(node, ast.Attribute):
            v = node.value
            if node.attr in UNAMBIGUOUS or (node.attr in PRIMITIVES and isinstance(v, ast.Name)
                                            and v.id in aliases):
                out.append((node.lineno, f"{ast.unparse(v)}.{node.attr}"))
            elif node.attr in ("eps", "epsneg") and isinstance(v, ast.Call) and (
                    getattr(v.func, "attr", None) == "finfo" or getattr(v.func, "id", None) == "finfo"):
                out.append((node.lineno, f"finfo(…).{node.attr}"))
            elif node.attr == "epsilon" and isinstance(v, ast.Attribute) and v.attr == "float_info" \
                    and isinstance(v.value, ast.Name) and v.value.id in sys_names:
                out.append((node.lineno, "sys.float_info.epsilon"))
        elif isinstance(node, ast.BinOp) and isinstance(node.op, (ast.Add, ast.Sub)) \
                and isinstance(node.left, ast.Constant) and node.left.value == 1 \
                and _small(node.right):
            holder = parents.get(node, node)
            text = ast.unparse(holder) if isinstance(holder, ast.expr) else ast.unparse(node)
            if text not in tolerances:
                out.append((node.lineno, f"factor {ast.unparse(node)} in {text}"))
    return out


def shipped_sources() -> list[Path]:
    files = sorted((REPO / "critera").rglob("*.py"))
    for plugin in sorted((REPO / "plugins").glob("*/")):
        files += sorted(p for p in plugin.rglob("*.py")
                        if "tests" not in p.relative_to(plugin).parts
                        and not p.name.startswith(("test_", "conftest")))
    return [p for p in files if "__pycache__" not in p.parts]


@pytest.mark.slow
def test_no_module_but_rounding_moves_a_bound_outward():
    found = [f"{p.relative_to(REPO)}:{line}: {what}" for p in shipped_sources()
             if p.relative_to(REPO) != OWNER
             for line, what in outward_moves(p.read_text(encoding="utf-8"))]
    assert found == [], ("bounds moved outward outside critera/intervals/rounding.py "
                         "(call its helpers instead):\n  " + "\n  ".join(found))


def test_the_sources_are_read():
    names = {p.relative_to(REPO).as_posix() for p in shipped_sources()}
    assert {"critera/solver/arcs.py", "plugins/critera-arb/critera_arb/balls.py"} <= names
    assert not any("/tests/" in n for n in names)
    # the owner itself holds every primitive the others call
    owner = {what for _, what in outward_moves((REPO / OWNER).read_text(encoding="utf-8"))}
    assert {"xp.nextafter", "np.spacing", "math.nextafter", "math.ulp"} <= owner


# ---------------------------------------------------------------------- the checker fails
@pytest.mark.parametrize("source, what", [
    ("import math\ny = math.nextafter(x, math.inf)\n", "math.nextafter"),
    ("import numpy as np\ny = x + 8 * np.spacing(x)\n", "np.spacing"),
    ("import numpy\ny = numpy.nextafter(x, -numpy.inf)\n", "numpy.nextafter"),
    ("def f(x, xp):\n    return xp.nextafter(x, xp.inf)\n", "xp.nextafter"),
    ("y = self.backend.nextafter(x, 0.0)\n", "self.backend.nextafter"),
    ("import math as m\ny = x - m.ulp(x)\n", "m.ulp"),
    ("from math import nextafter\n", "from math import nextafter"),
    ("from numpy import spacing as sp\n", "from numpy import spacing"),
    ("import numpy as np\ne = np.finfo(float).eps\n", "finfo(…).eps"),
    ("import sys\ne = sys.float_info.epsilon\n", "sys.float_info.epsilon"),
    ("y = bound * (1 + 1e-12)\n", "factor 1 + 1e-12 in bound * (1 + 1e-12)"),
    ("y = lo * (1 - 2 ** -50)\n", "factor 1 - 2 ** (-50) in lo * (1 - 2 ** (-50))"),
    ("def f(x):\n    import math\n    return math.nextafter(x, 0.0)\n", "math.nextafter"),
])
def test_the_checker_finds_each_primitive(source, what):
    assert [w for _, w in outward_moves(source)] == [what]


def test_the_checker_leaves_the_rest_alone():
    source = ("import numpy as np\nimport math\nspacing = grid.spacing\nulp = 8\n"
              "y = math.acos(1 - t / r)\nz = np.sin((1 - f) * w)\nn = x * (1 + 0.5)\n"
              "from critera.intervals.rounding import ulps_around\n")
    assert outward_moves(source) == []
    assert outward_moves("y = dt_min * (1 - 1e-9)\n") == []  # a listed tolerance
    assert outward_moves("y = dt_min * (1 - 1e-9)\n", tolerances={}) != []


# ------------------------------------------------------------- the compiled kernel's C
#: the compiled kernel's one rounding place (critera/kernel/rounding.h states its argument)
C_OWNER = Path("critera/kernel/rounding.h")

#: what moves a float outward in C: the stepping functions, the rounding modes, the
#: machine epsilon and the literals of a relative step (2^-52, 2^-53, 2^-1074, 1 ± 1e-k)
C_PRIMITIVES = re.compile(
    r"\b(nextafter[fl]?|nexttoward[fl]?|fesetround|DBL_EPSILON|DBL_TRUE_MIN|DBL_MIN)\b"
    r"|0x1p-(5[0-9]|10[0-9][0-9])\b"
    r"|\b1(\.0*)?\s*[-+]\s*(1e-\d+|0\.0*1)\b")


def c_outward_moves(source: str) -> list[tuple[int, str]]:
    """``(line, what)`` for each float-stepping primitive of a C source, comments left out."""
    no_comments = re.sub(r"/\*.*?\*/", lambda m: "\n" * m.group(0).count("\n"), source,
                         flags=re.S)
    no_comments = re.sub(r"//[^\n]*", "", no_comments)
    return [(i, m.group(0)) for i, line in enumerate(no_comments.splitlines(), 1)
            for m in C_PRIMITIVES.finditer(line)]


def c_sources() -> list[Path]:
    return sorted(p for ext in ("*.c", "*.h") for p in (REPO / "critera").rglob(ext))


def test_no_c_source_but_the_kernels_rounding_moves_a_bound_outward():
    sources = c_sources()
    assert REPO / C_OWNER in sources and REPO / "critera/kernel/_bounds.c" in sources
    found = [f"{p.relative_to(REPO)}:{line}: {what}" for p in sources
             if p.relative_to(REPO) != C_OWNER
             for line, what in c_outward_moves(p.read_text(encoding="utf-8"))]
    assert found == [], ("bounds moved outward outside critera/kernel/rounding.h:\n  "
                         + "\n  ".join(found))
    # the owner holds the kernel's primitives, and rounding.py points to it
    owner = {w for _, w in c_outward_moves((REPO / C_OWNER).read_text(encoding="utf-8"))}
    assert {"0x1p-52", "0x1p-1074"} <= owner
    assert "critera/kernel/rounding.h" in (REPO / OWNER).read_text(encoding="utf-8")


@pytest.mark.parametrize("source, what", [
    ("double y = nextafter(x, INFINITY);", "nextafter"),
    ("fesetround(FE_UPWARD);", "fesetround"),
    ("double y = x + fabs(x) * DBL_EPSILON;", "DBL_EPSILON"),
    ("double y = x - fabs(x) * 0x1p-52;", "0x1p-52"),
    ("double y = x * (1 + 1e-12);", "1 + 1e-12"),
])
def test_the_c_checker_finds_each_primitive(source, what):
    assert [w for _, w in c_outward_moves(source)] == [what]
    assert c_outward_moves("/* " + source + " */\n// " + source) == []
