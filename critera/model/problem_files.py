"""Problem files (docs/formats.md, problem files): :func:`load_problem`.

``load_problem(path, registry)`` reads a problem TOML file, resolves the robot,
criteria, trajectory and wrench files relative to it, reads them with the loaders
and plugins of ``registry`` and returns a validated
:class:`~critera.model.problem.Problem` that holds that registry.  Every bad input
is an :class:`~critera.errors.InputError` naming the file, line and column:
problems of the TOML file point into it, problems inside a referenced file come
from the DSL with that file's own position.  The keys and checks are those of
:mod:`critera.model.problem_schema`; the ``[trajectory]`` table is read by
:mod:`critera.model.problem_trajectory`.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import critera.model.problem as pm
from critera.errors import InputError, suggest
from critera.model.criteria_files import function_table, load_criterion, symbol_table
from critera.model.file_kinds import CL_EXTENSIONS, content_kind, first_statement
from critera.model.guards import check_load
from critera.model.maple_files import load_trajectory_file, load_wrench_file
from critera.model.problem import (
    WRENCH_NAMES,
    CompareLaw,
    Criterion,
    PartialPose,
    Problem,
    Trajectory,
    Wrench,
)
from critera.model.angle_floats import pose_angle
from critera.model.problem_schema import (
    COMPARE_KEYS,
    MAX_COMPARE,
    POSE_KEYS,
    POSE_REQUIRED,
    ROOT_KEYS,
    ROOT_REQUIRED,
    TABLES,
    WRENCH_KEYS,
    ProblemContext,
    check_keys,
    check_table_type,
    existing_file,
    number_at,
    placement_table,
    tracking_table,
    read_with_loader,
    setting_at,
    string_at,
    table_label,
)
from critera.model.problem_trajectory import trajectory_table
from critera.model.robot import Robot, check_number, read_robot, type_name
from critera.model.tomlsource import TomlSource, read_text, read_toml
from critera.model.tool import apply_tool, tool_table
from critera.plugin.tables import check_table

def _pose(ctx: ProblemContext) -> PartialPose:
    table = ("pose",)
    d = ctx.data["pose"]
    check_keys(ctx, d, table, POSE_KEYS, POSE_REQUIRED)
    vals = {k: number_at(ctx, d, table, k) for k in POSE_REQUIRED}
    psi = number_at(ctx, d, table, "psi_deg", 0.0)
    theta = number_at(ctx, d, table, "theta_deg", 0.0)
    pose = PartialPose(
        vals["x"],
        vals["y"],
        vals["z"],
        pose_angle(psi),
        pose_angle(theta),
    )
    placement = placement_table(ctx)
    return placement.apply_pose(pose) if placement is not None else pose


def _wrench(ctx: ProblemContext) -> Wrench:
    if "wrench" not in ctx.data:
        return Wrench.zero()
    table = ("wrench",)
    d = ctx.data["wrench"]
    check_keys(ctx, d, table, WRENCH_KEYS)
    if "zero" in d:  # the user says the load is zero (critera.model.guards.check_load)
        if not isinstance(d["zero"], bool):
            raise ctx.err(f"'zero' must be true or false, got {type_name(d['zero'])}",
                          ctx.at_value(*table, "zero"))
        given = [k for k in WRENCH_NAMES + ("file",) if k in d]
        if d["zero"] and given:
            raise ctx.err(f"[wrench] sets both 'zero = true' and '{given[0]}'; use one or the other",
                          ctx.at_key(*table, given[0]))
    if "file" in d:
        consts = [k for k in WRENCH_NAMES if k in d]
        if consts:
            raise ctx.err(
                f"[wrench] sets both 'file' and constant components ({', '.join(consts)}); use one or the other",
                ctx.at_key(*table, consts[0]),
            )
        path = existing_file(ctx, table, "file", "wrench file")
        return load_wrench_file(path, ctx.registry)
    values = {k: check_number(d[k], f"'{k}'", ctx.src, ctx.filename, table + (k,)) for k in WRENCH_NAMES if k in d}
    return Wrench.constant(values)


def _compare(ctx: ProblemContext) -> list[CompareLaw]:
    laws = []
    tables = ctx.data.get("compare", [])
    if len(tables) > MAX_COMPARE:
        raise ctx.err(f"too many [[compare]] tables ({len(tables)}; at most {MAX_COMPARE})",
                      ctx.src.table(("compare", MAX_COMPARE)))
    for i, d in enumerate(tables):
        table = ("compare", i)
        check_keys(ctx, d, table, COMPARE_KEYS)
        has_deg, has_expr = "phi_deg" in d, "phi" in d
        if has_deg == has_expr:
            msg = (
                f"{table_label(table)} sets both 'phi_deg' and 'phi'; use one"
                if has_deg
                else f"{table_label(table)} needs 'phi_deg = NUMBER' or 'phi = \"EXPRESSION in T, p, t\"'"
            )
            raise ctx.err(msg, ctx.at_key(*table, "phi") if has_deg else ctx.src.table(table))
        label = string_at(ctx, d, table, "label") if "label" in d else None
        line, _ = ctx.at_key(*table, "phi_deg" if has_deg else "phi")
        source = f"{ctx.filename}:{line}"
        if has_deg:
            value = d["phi_deg"]
            check_number(value, "'phi_deg'", ctx.src, ctx.filename, table + ("phi_deg",))
            laws.append(CompareLaw.from_degrees(value, source, label))
        else:
            text = string_at(ctx, d, table, "phi")
            expr = _compare_expression(ctx, table, text)
            laws.append(CompareLaw(label or f"φ = {text.strip()}", expr, source))
    return laws


def _compare_expression(ctx: ProblemContext, table: tuple, text: str):
    """Parse ``phi = "..."`` so that errors point into the TOML file (a sympy expression)."""
    import sympy

    from critera.dsl import parse_expression

    line, col = ctx.at_value(*table, "phi")
    entry = ctx.src.entries.get(table + ("phi",))
    quote = 1
    if entry is not None and ctx.text.startswith(('"""', "'''"), entry.value_offset):
        quote = 3
    col = (col or 1) + quote
    if not text.strip():
        raise ctx.err("'phi' is empty: write an expression in T, p, t (radians)", (line, col))
    expr = parse_expression(
        text,
        ctx.filename,
        symbol_table(ctx.registry, ("T", "psi", "theta")),
        function_table(ctx.registry),
        line=line,
        column=col,
        file_text=ctx.text,
    )
    return sympy.sympify(expr)


def _robot(ctx: ProblemContext) -> Robot:
    path = existing_file(ctx, (), "robot", "robot file")
    robot = read_with_loader("robot", path, ctx.registry, read_robot)
    if not isinstance(robot, Robot):
        raise ctx.err(f"the robot loader returned {type(robot).__name__}, not a Robot", ctx.at_value("robot"))
    return robot


def _backend(ctx: ProblemContext) -> str:
    if "backend" not in ctx.data:
        return pm.DEFAULT_BACKEND
    name = string_at(ctx, ctx.data, (), "backend")
    known = list(ctx.registry.backends)
    if name not in known:
        raise ctx.err(
            f"unknown interval backend '{name}'{suggest(name, known)} (known: {', '.join(sorted(known))})",
            ctx.at_value("backend"),
        )
    return name


def _extra_tables(ctx: ProblemContext) -> dict:
    """The problem file's tables beyond the core's (for plugins), after refusing an
    unknown key, a misspelt core table and a table no loaded plugin reads."""
    extra = {}
    for key, value in ctx.data.items():
        if key in ROOT_KEYS or key in TABLES:
            continue
        is_table = isinstance(value, dict) or (
            isinstance(value, list) and value and all(isinstance(v, dict) for v in value)
        )
        hint = suggest(key, TABLES if is_table else ROOT_KEYS + TABLES)
        if is_table and not hint:  # a table no plugin reads: an error
            check_table("problem", key, ctx.src, ctx.filename, ctx.registry)
            extra[key] = value  # a plugin's table
            continue
        what = f"table [{key}]" if is_table else f"key '{key}'"
        raise ctx.err(f"unknown {what} in the problem file{hint}",
                      ctx.src.table((key,)) if is_table else ctx.at_key(key))
    return extra


def _check_kind_of_problem(ctx: ProblemContext) -> None:
    """Exactly one of ``[pose]`` and ``[trajectory]``; every core table a table."""
    for name in TABLES:
        check_table_type(ctx, ctx.data, name)
    has_pose, has_traj = "pose" in ctx.data, "trajectory" in ctx.data
    if has_pose and has_traj:
        raise ctx.err(
            "the problem has both [pose] and [trajectory]; keep one (a pose problem or a trajectory problem)",
            ctx.src.table(("trajectory",)),
        )
    if not has_pose and not has_traj:
        raise ctx.err(
            "the problem needs a [pose] table (one partial pose) or a [trajectory] table (a tool path)",
            ctx.src.table(()),
        )


def _thresholds(ctx: ProblemContext) -> tuple[float | None, float | None]:
    """``(det_min, det_rel_min)`` of the problem file (at most one of them set)."""
    det_min = setting_at(ctx, ctx.data, "det_min")
    det_rel_min = setting_at(ctx, ctx.data, "det_rel_min")
    if det_min is not None and det_rel_min is not None:
        second = [k for k in ctx.data if k in ("det_min", "det_rel_min")][1]
        raise ctx.err("the problem file sets both 'det_min' and 'det_rel_min': keep one (det_min: "
                      "an absolute threshold on |det M|, in length^9; det_rel_min: the scale-free "
                      "threshold on |det J_n|, docs/conventions.md)", ctx.at_key(second))
    return det_min, det_rel_min


def _criterion(ctx: ProblemContext) -> Criterion:
    """The criteria file, refused (:func:`critera.model.guards.check_load`) when it uses τ
    and the problem has no load."""
    criterion = load_criterion(existing_file(ctx, (), "criterion", "criteria file"), ctx.registry)
    w = ctx.data.get("wrench", {})
    check_load(criterion, any(k in w for k in WRENCH_NAMES + ("file",)) or w.get("zero") is True,
               ctx.filename)
    return criterion


def parse_problem(data: dict, text: str, src: TomlSource, path: Path, registry) -> Problem:
    """Validate the parsed TOML of a problem file and load what it references, against
    the plugins of ``registry`` (the returned problem holds it)."""
    ctx = ProblemContext(path, text, src, registry, data)
    if not data:
        raise InputError(
            "the problem file is empty: it needs robot, criterion, accuracy "
            "and a [pose] or a [trajectory] table",
            str(path), 1, 1, text=text,
        )
    extra = _extra_tables(ctx)
    _check_kind_of_problem(ctx)
    check_keys(ctx, data, (), ROOT_KEYS + TABLES + tuple(extra), ROOT_REQUIRED)
    accuracy = setting_at(ctx, data, "accuracy")
    det_min, det_rel_min = _thresholds(ctx)
    seed = setting_at(ctx, data, "seed", pm.DEFAULT_SEED)
    width_min = setting_at(ctx, data, "width_min", pm.DEFAULT_WIDTH_MIN)
    criterion_max = setting_at(ctx, data, "criterion_max")
    law_slack = setting_at(ctx, data, "law_slack", pm.DEFAULT_LAW_SLACK)
    backend = _backend(ctx)
    pose = _pose(ctx) if "pose" in data else None
    robot = _robot(ctx)
    tracking = tracking_table(ctx)
    if tracking is not None:
        robot = dataclasses.replace(robot, tracking=tracking)
        err = robot.stroke_error()
        if err:
            raise ctx.err(err, ctx.src.table(("tracking",)))
    ctx.robot_units = robot.units  # CL data with UNITS/… are converted to it
    trajectory = trajectory_table(ctx) if "trajectory" in data else None
    tool = tool_table(ctx)
    if tool is not None:
        _check_tool_fits(ctx, tool, trajectory)
        trajectory, pose = apply_tool(tool, trajectory, pose)
    wrench = _wrench(ctx)
    compare = _compare(ctx)
    criterion = _criterion(ctx)
    if trajectory is not None and trajectory.smooth_law in ("minimax", "slack") \
            and not pm.periodic_in_phi(criterion, wrench):
        raise ctx.err(f'smooth_law = "{trajectory.smooth_law}" needs a problem 2π-periodic in '
                      "φ: the criterion or the load uses phi itself",
                      ctx.at_value("trajectory", "smooth_law"))
    if det_min is None and det_rel_min is None:  # the robot's own threshold, else the default
        det_min = robot.det_min
        det_rel_min = robot.det_rel_min
        if det_min is None and det_rel_min is None:
            det_rel_min = pm.DEFAULT_DET_REL_MIN
    return Problem(
        path=path,
        robot=robot,
        criterion=criterion,
        accuracy=accuracy,
        det_min=0.0 if det_min is None else det_min,
        det_rel_min=0.0 if det_rel_min is None else det_rel_min,
        seed=seed,
        width_min=width_min,
        pose=pose,
        trajectory=trajectory,
        wrench=wrench,
        compare=compare,
        backend=backend,
        extra=extra,
        placement=placement_table(ctx),
        registry=registry,
        criterion_max=criterion_max,
        tool=tool,
        law_slack=law_slack,
    )


def _check_tool_fits(ctx: ProblemContext, tool, trajectory) -> None:
    """Per-tool ``lengths`` need CL data with ``LOADTL`` records, or a ``length`` too."""
    if tool.length is not None:
        return
    table = trajectory.table if trajectory is not None else None
    if table is None or table.tools is None:
        what = "the pose" if trajectory is None else f"'{trajectory.filename}' (no LOADTL record)"
        raise ctx.err(f"[tool] gives lengths per LOADTL tool number only, and {what} loads "
                      "no tool: give [tool] length = …", ctx.at_key("tool", "lengths"))


def load_problem(path: str | Path, registry) -> Problem:
    """Read a problem TOML file (docs/formats.md, problem files) and everything it
    references, against the plugins of ``registry`` (a
    :class:`~critera.plugin.manager.Registry`; the returned problem holds it).

    A criteria, MAPLE or robot file given in place of a problem file is
    reported as such (not as the TOML syntax errors or unknown keys it would
    otherwise produce).
    """
    path = Path(path)
    if path.suffix.lower() in CL_EXTENSIONS:
        read_text(path, "problem file")
        raise InputError(
            "this is a CL data file (a tool path), not a problem file: give a problem TOML file "
            "(docs/formats.md) that names it with [trajectory] file = \"...\"",
            str(path),
        )
    if path.suffix.lower() in (".crit", ".mpl", ".maple"):
        text = read_text(path, "problem file")
        found = content_kind(path) or "criteria file"
        line, col = first_statement(text)
        names = "criterion" if found == "criteria file" else "[trajectory] file or [wrench] file"
        raise InputError(
            f"this is a {found}, not a problem file: give a problem TOML file (docs/formats.md) "
            f"that names it with {names} = \"...\"",
            str(path), line, col, text=text,
        )
    data, text, src = read_toml(path, "problem file")
    robot_keys = [k for k in ("base", "platform", "leg_min", "leg_max") if k in data]
    if robot_keys and "robot" not in data and "criterion" not in data:
        key = robot_keys[0]
        raise src.error(
            f"this is a robot file (it sets '{key}'), not a problem file: give a problem TOML file "
            "(docs/formats.md) that names it with robot = \"...\"",
            str(path), src.key((key,)),
        )
    return parse_problem(data, text, src, path, registry)


def load_toolpath_file(path: str | Path, registry) -> Trajectory:
    """A trajectory file read by the loader of ``registry`` registered for its extension
    (CL data: ``.apt``, ``.csv``, …); without a matching loader, a MAPLE trajectory file.
    """
    return read_with_loader("trajectory", Path(path), registry, load_trajectory_file)
