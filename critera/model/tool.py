"""The tool: ``[tool]`` of the problem file (docs/formats.md, *The tool*).

CL data give the tool **tip** and the tool axis; the robot file places the platform's
origin ``C``.  With a tool of length ``L`` (the robot's length unit) the tip is at
``C − L·a``, ``a = R·e_z`` the tool axis (docs/conventions.md): APT's ``(i, j, k)``
points from the tip towards the spindle, and the spindle is the platform.  So the pose
critera solves for is ``C = P + L·a`` at every tip position ``P``:

* ``length = L``: one tool for the whole path;
* ``lengths = { 1 = 120.0, 2 = 95.5 }``: the length of each tool number of APT
  ``LOADTL/n`` records, each point taking the tool loaded last before it; ``length``
  (if given) is the tool before the first ``LOADTL``.

:func:`tool_table` reads the table; :func:`apply_tool` moves a trajectory or a pose.  A
point whose tool has no length is an :class:`~critera.errors.InputError` at its
``LOADTL`` record (or at the first point, when no tool is loaded yet).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from critera.errors import InputError
from critera.intervals.rounding import grow
from critera.model.cl_tables import angles_to_axis
from critera.model.problem import PartialPose, Trajectory, format_number
from critera.model.robot import check_number

TOOL_KEYS = ("length", "lengths")


@dataclass(frozen=True)
class Tool:
    """``length`` (the robot's unit; None: not given) and ``lengths`` (tool number →
    length) of ``[tool]``."""

    length: float | None = None
    lengths: dict = field(default_factory=dict)

    def describe(self, unit: str | None = None) -> str:
        """``"length 120 mm (tip at C - L*axis)"`` or the per-tool lengths."""
        u = f" {unit}" if unit else ""
        parts = []
        if self.length is not None:
            parts.append(f"length {format_number(self.length)}{u}"
                         + (" before the first LOADTL" if self.lengths else ""))
        parts += [f"T{n} {format_number(v)}{u}" for n, v in sorted(self.lengths.items())]
        return "; ".join(parts) + " (tool tip at C - L*axis)"

    def as_json(self) -> dict:
        return {"length": self.length, "lengths": {str(k): v for k, v in sorted(self.lengths.items())},
                "tip": "C - L*axis"}


def tool_table(ctx) -> Tool | None:
    """The ``[tool]`` table of the problem file (a ``ProblemContext``), or None."""
    from critera.model.problem_schema import check_keys

    if "tool" not in ctx.data:
        return None
    d = ctx.data["tool"]
    table = ("tool",)
    check_keys(ctx, d, table, TOOL_KEYS)
    if not d:
        raise ctx.err("[tool] is empty: give its length = … (the robot's length unit) or "
                      "lengths = { 1 = …, 2 = … } per LOADTL tool number", ctx.src.table(table))
    length = None
    if "length" in d:
        length = _length(ctx, d["length"], table + ("length",), "'length'")
    lengths = {}
    if "lengths" in d:
        if not isinstance(d["lengths"], dict) or not d["lengths"]:
            raise ctx.err("'lengths' must be a table of tool numbers and lengths, such as "
                          "lengths = { 1 = 120.0, 2 = 95.5 }", ctx.at_value(*table, "lengths"))
        for key, value in d["lengths"].items():
            if not key.isdigit():
                raise ctx.err(f"'{key}' is not a tool number (a whole number >= 0, as in "
                              "LOADTL/n)", ctx.at_key(*table, "lengths", key))
            lengths[int(key)] = _length(ctx, value, table + ("lengths", key), f"tool {key}'s length")
    return Tool(length, lengths)


def _length(ctx, value, path: tuple, what: str) -> float:
    v = check_number(value, what, ctx.src, ctx.filename, path)
    if not v >= 0:
        raise ctx.err(f"{what} (the tool's length from the platform's origin C to its tip, in "
                      f"the robot's length unit) must be >= 0, got {format_number(v)}",
                      ctx.src.value(path, ()))
    return float(v)


def apply_tool(tool: Tool | None, trajectory: Trajectory | None = None,
               pose: PartialPose | None = None):
    """``(trajectory, pose)`` moved from the tool tip to the platform's origin:
    ``C = P + L·a`` (see the module).  A table moves knot by knot (between knots C is
    then linear in T, the tip within ``L·(1 − cos(Δα/2))`` of the CAM's straight line,
    ``Δα`` the axis turn of the segment); formulas are rewritten exactly."""
    if tool is None:
        return trajectory, pose
    if pose is not None:
        L = _single(tool, "a pose")
        a = angles_to_axis(pose.psi, pose.theta)
        pose = dataclasses.replace(pose, x=pose.x + L * float(a[0]), y=pose.y + L * float(a[1]),
                                   z=pose.z + L * float(a[2]))
    if trajectory is not None and trajectory.table is not None:
        trajectory = dataclasses.replace(trajectory, table=_moved_table(
            trajectory.table, tool, trajectory.path_tolerance))
    elif trajectory is not None:
        import sympy  # here: formulas only

        L = sympy.Rational(repr(_single(tool, "a path given by formulas")))
        e = trajectory.exprs
        s = sympy.sin(e["theta"])
        exprs = dict(e, x=e["x"] + L * sympy.sin(e["psi"]) * s,
                     y=e["y"] - L * sympy.cos(e["psi"]) * s, z=e["z"] + L * sympy.cos(e["theta"]))
        trajectory = dataclasses.replace(trajectory, exprs=exprs)
    return trajectory, pose


def _single(tool: Tool, what: str) -> float:
    """The one length of ``tool`` for a path without ``LOADTL`` records."""
    if tool.length is None:
        raise InputError(f"[tool] gives lengths per LOADTL tool number only, and {what} has "
                         "no LOADTL records: give [tool] length = …")
    return tool.length


def knot_lengths(table, tool: Tool) -> np.ndarray:
    """The tool length at each knot of ``table`` (its ``tools``, from ``LOADTL``; the
    single ``length`` without them)."""
    n = table.n
    if table.tools is None or not tool.lengths:
        return np.full(n, _single(tool, f"'{table.source or 'the CL data'}'"))
    out = np.empty(n)
    for number in np.unique(table.tools):
        at = table.tools == number
        if number in tool.lengths:
            out[at] = tool.lengths[int(number)]
        elif number < 0 and tool.length is not None:
            out[at] = tool.length
        else:
            raise _missing(table, tool, int(number), int(np.flatnonzero(at)[0]))
    return out


def _missing(table, tool: Tool, number: int, knot: int) -> InputError:
    """The error of a point whose tool has no length: at its LOADTL (or at the point)."""
    from critera.model.tomlsource import read_text

    text = None
    if table.source:
        try:
            text = read_text(Path(table.source), "CL data file")
        except InputError:
            text = None
    if number < 0:
        line = int(table.lines[knot]) if table.lines is not None else None
        return InputError("no tool is loaded before this point (no LOADTL yet), and [tool] "
                          "gives no length for it: add [tool] length = … (the tool before "
                          "the first LOADTL)", table.source or None, line, 1 if line else None,
                          text=text)
    rec = next((r for r in table.records if r.name == "LOADTL" and r.value == number), None)
    line = rec.line if rec is not None else None
    return InputError(f"tool {number} has no length in [tool] lengths (known: "
                      f"{', '.join(map(str, sorted(tool.lengths)))}); add "
                      f"{number} = … to lengths", table.source or None, line,
                      1 if line else None, text=text)


#: the share of the path tolerance left to the tool's sagitta (see :func:`_moved_table`)
SAGITTA_SHARE = 0.25


def axis_sagitta(L, dpsi, dtheta, theta_a, theta_b) -> np.ndarray:
    """Upper bounds, per segment, of ``L·|lerp(u_a, u_b)(s) − u(s)|`` over ``s ∈ [0, 1]``,
    ``u(s)`` the tool axis at ψ, θ linear in s (increments ``dpsi``, ``dtheta``; θ from
    ``theta_a`` to ``theta_b``): the interpolation error of a C² curve is at most
    ``max|u''|/8``, and with ψ' = p, θ' = q constant
    ``u'' = −(p² + q²) sin θ e + 2pq cos θ f − q² cos θ e_z`` (e, f unit, orthogonal), so
    ``|u''| ≤ (p² + q²)·S + 2|pq| + q²``, S ≥ |sin θ| on the segment."""
    p, q = np.abs(np.asarray(dpsi, float)), np.abs(np.asarray(dtheta, float))
    S = np.minimum(1.0, np.minimum(np.abs(np.sin(theta_a)), np.abs(np.sin(theta_b))) + q)
    bound = np.abs(L) * ((p * p + q * q) * S + 2 * p * q + q * q) / 8
    return grow(bound, 1e-9, 1e-12 * (1 + np.abs(L)))  # the rounding of the floats


def _densify(table, L: np.ndarray, budget: float):
    """``(table, L)`` with knots added inside the segments whose axis sagitta
    (:func:`axis_sagitta`) exceeds ``budget``: ``m`` equal parts in T, every coordinate
    linear (the tip's straight line, ψ and θ linear in T), so the sagitta falls by m²."""
    dpsi, dth = np.diff(table.psi), np.diff(table.theta)
    E = axis_sagitta(L[1:], dpsi, dth, table.theta[:-1], table.theta[1:])
    m = np.where(E > budget, np.ceil(np.sqrt(E / budget)), 1).astype(int)
    if np.all(m == 1):
        return table, L
    f = np.concatenate([[0.0]] + [np.arange(1, mk + 1) / mk for mk in m])
    seg = np.concatenate([[0]] + [np.full(mk, k) for k, mk in enumerate(m)])
    end = np.concatenate([[0]] + [np.full(mk, k + 1) for k, mk in enumerate(m)])
    last = np.concatenate([[True]] + [np.arange(1, mk + 1) == mk for mk in m])

    def lin(v):
        v = np.asarray(v, float)
        out = v[seg] + f * (v[np.minimum(seg + 1, len(v) - 1)] - v[seg])
        return np.where(last, v[end], out)  # the CL points exactly as they were

    def at_end(v):
        return None if v is None else np.asarray(v)[end]

    moved = dataclasses.replace(
        table, T=lin(table.T), x=lin(table.x), y=lin(table.y), z=lin(table.z),
        psi=lin(table.psi), theta=lin(table.theta), lines=at_end(table.lines),
        feed=at_end(table.feed), rapid=at_end(table.rapid), tools=at_end(table.tools))
    return moved, L[end]


def moved_table(table, tool: Tool, tolerance: float | None):
    """``table`` (CL data: the tool tip) moved to the platform origins of ``tool``, as
    a problem file's ``[tool]`` moves its trajectory (:func:`apply_tool`); a table moved
    already (its ``info`` names the tool) is returned as it is."""
    if "tool" in (table.info or {}):
        return table
    return _moved_table(table, tool, tolerance)


def _moved_table(table, tool: Tool, tolerance: float | None):
    """The table of platform origins ``C = P + L·a`` at the knots, knots added where the
    axis turns enough that the tip of the straight C line strays from the CL tip line by
    more than ``SAGITTA_SHARE`` of ``tolerance`` (:func:`_densify`); ``info`` keeps the
    tool and the largest sagitta left (``tool_sagitta``, the robot's length unit)."""
    L = knot_lengths(table, tool)
    added = 0
    if tolerance is not None and tolerance > 0:
        n0 = table.n
        table, L = _densify(table, L, SAGITTA_SHARE * tolerance)
        added = table.n - n0
    a = angles_to_axis(table.psi, table.theta)
    E = axis_sagitta(L[1:], np.diff(table.psi), np.diff(table.theta), table.theta[:-1],
                     table.theta[1:])
    info = dict(table.info or {}, tool=tool.describe(), tool_sagitta=float(E.max(initial=0.0)),
                tool_knots_added=int(added))
    return dataclasses.replace(table, x=table.x + L * a[:, 0], y=table.y + L * a[:, 1],
                               z=table.z + L * a[:, 2], info=info)
