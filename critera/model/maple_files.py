"""MAPLE files (docs/formats.md, MAPLE files): trajectory files and wrench files.

A trajectory file assigns ``x y z p t`` (or ``psi``/``theta``) as functions of
``T``; a wrench file any of ``Fx Fy Fz Mx My Mz`` (the others are 0), functions of
``T`` and of the pose.  Both are parsed with the functions (and the symbols ``T``,
the pose) of the :class:`~critera.plugin.manager.Registry` the caller passes.
:func:`assignment_error` points at an assignment for problems found after parsing.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from critera.errors import InputError
from critera.model.criteria_files import function_table, symbol_table
from critera.model.file_kinds import MAPLE_ASSIGN, strip_comments
from critera.model.problem import POSE_NAMES, WRENCH_NAMES, Trajectory, Wrench
from critera.model.tomlsource import read_text

#: names a trajectory file assigns -> pose names
TRAJECTORY_NAMES = {"x": "x", "y": "y", "z": "z", "p": "psi", "t": "theta"}


def _parse_maple(text: str, filename: str, symbols: dict, registry, **kwargs):
    from critera.dsl import parse_maple

    return parse_maple(text, filename, symbols, function_table(registry), **kwargs)


def load_trajectory_file(path: str | Path, registry) -> Trajectory:
    """Parse a MAPLE trajectory file: ``x y z p t`` (or ``psi``/``theta``) as functions of T.

    The returned :class:`Trajectory` has the default time range and steps; a problem
    file's ``[trajectory]`` table replaces them.
    """
    return read_trajectory_file(path, registry)[0]


def read_trajectory_file(path: str | Path, registry):
    """``(Trajectory, ParsedMaple)``: the trajectory and the parsed file (for ``critera check``)."""
    filename = str(path)
    text = read_text(Path(path), "trajectory file")
    parsed = _parse_maple(
        text,
        filename,
        symbol_table(registry, ("T",)),
        registry,
        required=("x", "y", "z", "p", "t"),
        aliases={"psi": "p", "theta": "t"},
        kind="trajectory file",
    )
    exprs: dict[str, Any] = {}
    for name, expr in parsed.assignments.items():
        canon = TRAJECTORY_NAMES.get(name)
        if canon is not None:
            exprs[canon] = expr
    missing = [n for n in POSE_NAMES if n not in exprs]
    if missing:  # the DSL reports these itself; this guards a differing DSL
        raise InputError(f"trajectory file does not define {', '.join(missing)}", filename, text=text)
    return Trajectory(exprs={n: exprs[n] for n in POSE_NAMES}, filename=filename), parsed


def load_wrench_file(path: str | Path, registry) -> Wrench:
    """Parse a MAPLE wrench file: any of Fx Fy Fz Mx My Mz (missing ones are 0).

    Components may depend on ``T`` and on the pose ``x y z p t f``.
    """
    return read_wrench_file(path, registry)[0]


def read_wrench_file(path: str | Path, registry):
    """``(Wrench, ParsedMaple)``: the wrench and the parsed file (for ``critera check``)."""
    filename = str(path)
    text = read_text(Path(path), "wrench file")
    parsed = _parse_maple(
        text,
        filename,
        symbol_table(registry, ("T",) + POSE_NAMES + ("phi",)),
        registry,
        allowed=WRENCH_NAMES,
        kind="wrench file",
    )
    import sympy  # here: a pose problem reads no MAPLE file

    exprs = {n: sympy.Integer(0) for n in WRENCH_NAMES}
    for name, expr in parsed.assignments.items():
        if name in exprs:
            exprs[name] = expr
    if not any(n in parsed.assignments for n in WRENCH_NAMES):
        raise InputError(
            f"wrench file defines none of {' '.join(WRENCH_NAMES)}", filename, 1 if text.strip() else None, 1, text=text
        )
    return Wrench(exprs=exprs, filename=filename), parsed


def assignment_error(path: str | Path, names, message: str) -> InputError:
    """An :class:`InputError` at the first assignment of any of ``names`` in a MAPLE file.

    For problems found after parsing (a coordinate that evaluates to NaN at
    some time); without such an assignment the error names the file alone.
    """
    filename = str(path)
    try:
        text = read_text(Path(path), "MAPLE file")
    except InputError:
        return InputError(message, filename)
    body = strip_comments(text)
    for m in MAPLE_ASSIGN.finditer(body):
        if m.group(1) in names:
            line, col = text.count("\n", 0, m.start(1)) + 1, m.start(1) - (text.rfind("\n", 0, m.start(1)) + 1) + 1
            return InputError(message, filename, line, col, text=text)
    return InputError(message, filename)
