"""The task of ``critera check`` (:func:`critera.api.check_file`): one user file parsed and
validated, a summary of what it holds.

The kind of file is told by :func:`critera.model.file_kinds.detect_kind` (extension, then
content) and, for MAPLE files, by :func:`critera.model.file_kinds.maple_kind` (a file that
assigns any of ``Fx Fy Fz Mx My Mz`` is a wrench file, any other a trajectory file).  The
summary maps a field name to its text, in display order; ``"kind"`` comes first.  Bad
input raises :class:`critera.errors.InputError`.
"""

from __future__ import annotations

from pathlib import Path

from critera.dsl.printer import dsl_str
from critera.model import criteria_files, problem_files
from critera.model.file_kinds import detect_kind
from critera.model.robot import read_robot
from critera.postsolve.pipeline import check_smooth_method, phi_limits

__all__ = ["check_file"]


def check_file(path, registry) -> dict:
    """The summary of the file at ``path``, read against ``registry`` (see the module)."""
    path = Path(path)
    kind = detect_kind(path)
    if kind == "maple":
        from critera.model.file_kinds import maple_kind

        kind = maple_kind(path)
    return _CHECKS[kind](path, registry)


def _check_criteria(path, registry) -> dict:
    """The summary of a criteria file."""
    c = criteria_files.load_criterion(path, registry)
    out = {"kind": "criteria file", "criterion": dsl_str(c.expr),
           "symbols used": _names(c.symbols_used)}
    out["definitions"] = _definitions(c.definitions)
    return out


def _check_wrench(path, registry) -> dict:
    """The summary of a MAPLE wrench file."""
    from critera.model.maple_files import read_wrench_file

    w, parsed = read_wrench_file(path, registry)
    out = {"kind": "wrench file"}
    out.update({k: dsl_str(v) for k, v in w.exprs.items()})
    return _maple_rest(out, parsed, set(w.exprs))


def _check_trajectory(path, registry) -> dict:
    """The summary of a MAPLE trajectory file (its angles over the default T range)."""
    from critera.model.guards import check_maple_angles, describe_angles
    from critera.model.maple_files import read_trajectory_file

    t, parsed = read_trajectory_file(path, registry)
    out = {"kind": "trajectory file"}
    out.update({k: dsl_str(v) for k, v in t.exprs.items()})
    out.update(describe_angles(t, registry))  # over the default T range [0, 1]
    check_maple_angles(t, registry)
    return _maple_rest(out, parsed, {"x", "y", "z", "p", "t", "psi", "theta"})


def _maple_rest(out: dict, parsed, names: set) -> dict:
    """The symbols a MAPLE file uses and its assignments beyond ``names``."""
    out["symbols used"] = _names(parsed.symbols_used)
    helpers = {k: v for k, v in parsed.assignments.items() if k not in names}
    out["other assignments"] = _definitions(helpers)
    return out


def _check_toolpath(path, registry) -> dict:
    """The summary of CL data (a tool path table), or of a plugin's trajectory file."""
    from critera.model.cldata import describe_table

    t = problem_files.load_toolpath_file(path, registry)
    if t.table is None:  # a plugin's loader that gives formulas
        out = {"kind": "trajectory file"}
        out.update({k: str(v) for k, v in t.exprs.items()})
        return out
    # a plugin's loader may give its own table type: ``info`` is optional there
    info = getattr(t.table, "info", None) or {}
    out = {"kind": f"tool path, {info.get('format', 'table')}"}
    out.update(describe_table(t.table))
    return out


def _check_robot(path, registry) -> dict:
    """The summary of a robot file."""
    r = read_robot(path, registry)
    out = {"kind": "robot file", "name": r.name}
    if r.description:
        out["description"] = r.description
    out["units"] = r.units or "not stated"
    out["leg_min"] = _limits(r.leg_min)
    out["leg_max"] = _limits(r.leg_max)
    out["base (A1..A6)"] = _points(r.base)
    out["platform (B1..B6)"] = _points(r.platform)
    if r.tolerance is not None:
        from critera.model.tolerance import tolerance_words

        words = tolerance_words(r).split("; tracking:")[0]
        out["tolerance"] = (f"{words}; leg margin up to {float(max(r.leg_margin)):.4g} before a "
                            "problem's [tracking] adds to it" if r.has_tolerances else
                            "all zero: the nominal robot")
    out.update(leg_body_rows(r))
    out["extra tables"] = ", ".join(f"[{t}]" for t in r.tables) or "none"
    return out


def leg_body_rows(robot) -> dict:
    """The rows of the robot's ``[legs]`` and ``[[keepout]]`` tables, each naming the
    constraint it enables (``leg_interference``, ``keepout``); none without ``[legs]``
    (the keep-outs are checked only with it)."""
    legs = robot.legs
    if legs is None:
        return {}
    d = 2.0 * legs.radius
    diam = f"{d[0]:g} (all legs)" if bool((d == d[0]).all()) else ", ".join(f"{v:g}" for v in d)
    pieces = ("over the whole legs" if not legs.zones else
              f"({len(legs.zones)} of them from joint_zone {legs.joint_zone:g} off the joints "
              "they share)")
    out = {"legs": f"diameter {diam}, clearance {legs.clearance:g}: leg_interference, the "
                   f"15 pairs {pieces}"}
    if robot.keepouts:
        words = []
        for ko in robot.keepouts:
            if ko.kind == "box":
                where = f" {_points([ko.lo])} to {_points([ko.hi])}"
            elif ko.frame == "platform":
                where = f", from {ko.start:g} to {ko.stop:g} along the tool axis"
            else:
                where = f", axis through {_points([ko.center])}, z from {ko.start:g} to {ko.stop:g}"
            gap = "" if ko.clearance is None else f", clearance {ko.clearance:g}"
            words.append(ko.describe() + where + gap)
        out["keep-out volumes"] = "; ".join(words) + ": keepout, every leg clear of each"
    return out


def _check_problem(path, registry) -> dict:
    """The summary of a problem file and of what it references."""
    p = problem_files.load_problem(path, registry)
    out = {"kind": f"{p.kind} problem",
           "robot": f"{p.robot.name} ({_rel(p.robot.path)})" if p.robot.path else p.robot.name,
           "criterion": f"{dsl_str(p.criterion.expr)} ({_rel(p.criterion.filename)})",
           "symbols used": _names(p.criterion.symbols_used),
           "accuracy": f"{p.accuracy:g}", p.singularity_threshold[0]: f"{p.singularity_threshold[1]:g}", "seed": str(p.seed),
           "width_min": f"{p.width_min:g} rad", "backend": p.backend}
    if p.criterion_max is not None:
        out["criterion_max"] = f"{p.criterion_max:g} (a hard limit on the criterion)"
    if p.pose is not None:
        import math

        out["pose"] = (f"x={p.pose.x:g} y={p.pose.y:g} z={p.pose.z:g} "
                       f"psi={math.degrees(p.pose.psi):g}° theta={math.degrees(p.pose.theta):g}°")
    if p.trajectory is not None:
        tr = p.trajectory
        out["trajectory"] = (f"{_rel(tr.filename)}: T in [{tr.T0:g}, {tr.T1:g}], dt={tr.dt:g} "
                             f"({tr.n_steps} steps), dt_min={tr.dt_min:g}")
        import math as _math

        if tr.in_seconds:
            out["time"] = (f'time = "{tr.time}": T is time in seconds '
                           f"({tr.T1 - tr.T0:g} s; steps of dt = {tr.dt:g} s)")
        per = "s" if tr.in_seconds else "T"
        method = check_smooth_method(p, None)  # the law a program gets, and why
        limits = [f"{method} (smooth_law)" if tr.smooth_law is not None else
                  f"{method} (the default)"]
        if method == "slack":
            limits[0] += f", within law_slack {100 * p.law_slack:g} % of the optimal law's bound"
        rate, accel = phi_limits(p)
        whose = {True: "", False: " (the robot file's)"}
        if rate is not None:
            limits.append(f"phi rate <= {_math.degrees(rate):g} deg/{per}"
                          + whose[tr.phi_rate_max is not None])
        if accel is not None:
            limits.append(f"phi acceleration <= {_math.degrees(accel):g} deg/s²"
                          + whose[tr.phi_accel_max is not None])
        out["smooth law"] = "; ".join(limits)
        if tr.table is None:  # a MAPLE path: its angles over its T range, in degrees
            from critera.model.guards import describe_angles

            out.update(describe_angles(tr, registry))
        if tr.table is not None:
            ignored = ", ".join(f"{k} ×{v}" for k, v in (tr.table.ignored or {}).items()) or "none"
            out["tool path"] = f"{tr.table.n} points (table, linear in T between them); ignored: {ignored}"
            if tr.table.arcs:
                out["arcs"] = tr.table.info.get("arcs", f"{tr.table.arcs} CIRCLE arcs")
            if tr.table.records:
                from critera.model.cldata import describe_records

                out["CAM records"] = describe_records(tr.table.records)
    out["constraints"] = ", ".join(c.name for c in registry.constraints.values()
                                   if c.enabled(p)) or "none"
    out.update(leg_body_rows(p.robot))
    from critera.model.tolerance import tolerance_words

    out["tolerances"] = tolerance_words(p.robot)
    out["tool"] = (p.tool.describe(p.robot.units) if p.tool is not None else
                   "none ([tool] not given): the path's points are the platform origin C")
    if p.placement is not None:
        pl = p.placement
        out["placement"] = (f"x={pl.x:g} y={pl.y:g} z={pl.z:g} rotation={pl.rotation_deg:g}° "
                            f"about z (applied to the {'pose' if p.pose is not None else 'path'})")
    w = p.wrench
    if w.filename:
        out["wrench"] = _rel(w.filename)
    elif w.is_constant:
        out["wrench"] = ", ".join(f"{n}={float(v):g}" for n, v in w.exprs.items())
    else:
        out["wrench"] = ", ".join(f"{n}={v}" for n, v in w.exprs.items())
    out["comparison laws"] = ", ".join(c.label for c in p.compare) or "none"
    if p.extra:
        out["extra tables"] = ", ".join(f"[{t}]" for t in p.extra)
    return out



#: the summary of each kind of file (:func:`critera.model.file_kinds.detect_kind`, MAPLE
#: files told apart by :func:`critera.model.file_kinds.maple_kind`)
_CHECKS = {"criteria": _check_criteria, "wrench": _check_wrench,
           "trajectory": _check_trajectory, "toolpath": _check_toolpath,
           "robot": _check_robot, "problem": _check_problem}


def _names(names) -> str:
    return ", ".join(str(n) for n in names) or "none"


def _definitions(defs: dict) -> str:
    return "; ".join(f"{k} := {dsl_str(v)}" for k, v in defs.items()) or "none"


def _limits(arr) -> str:
    vals = [float(v) for v in arr]
    if all(v == vals[0] for v in vals):
        return f"{vals[0]:g} (all legs)"
    return "[" + ", ".join(f"{v:g}" for v in vals) + "]"


def _points(arr) -> str:
    return " ".join("(" + ", ".join(f"{float(c):g}" for c in row) + ")" for row in arr)


def _rel(path) -> str:
    """``path`` relative to the working directory when it lies below it."""
    import os

    if path is None:
        return ""
    try:
        rel = os.path.relpath(path)
    except ValueError:  # another drive (Windows)
        return str(path)
    return rel if not rel.startswith("..") else str(path)
