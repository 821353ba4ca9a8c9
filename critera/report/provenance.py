"""What produced a result: the ``"provenance"`` object of ``critera solve --json``.

It names the critera version, the problem file and every input file with the SHA-256 of
the bytes the run read (the problem, robot, criteria, MAPLE, CL and wrench files, as
recorded by :func:`critera.model.tomlsource.recording_reads`), the robot (name, geometry,
limits, length unit), the criterion's text, the load, ε, det_min, the units and the angle
conventions (docs/conventions.md) — so that a JSON file read later, or on another machine,
says exactly what it certifies.
"""

from __future__ import annotations

import hashlib
import math
import os
from pathlib import Path

from critera.model.tolerance import tolerance_record

#: The angle conventions every output follows (docs/conventions.md).
CONVENTIONS = {
    "euler": "z-x-z",
    "rotation": "R = Rz(psi) * Rx(theta) * Rz(phi)",
    "tool_axis": "R * e_z = (sin psi sin theta, -cos psi sin theta, cos theta)",
    "angles_json": "radians",
    "angles_csv": "degrees (columns ending in _deg)",
    "phi_branch": ("continuous: each step's phi is its certified representative in [-pi, pi] "
                   "plus 2 pi * turns, the one nearest the previous step's (the first step's "
                   "nearest 0)"),
    "wrench": "base frame, moments about C (the platform origin)",
    "tau_sign": "tau_i > 0: leg i pushes, away from the base (compression)",
    "doc": "docs/conventions.md",
}


def _sha256_file(path) -> tuple[str | None, int | None]:
    try:
        data = Path(path).read_bytes()
    except (OSError, TypeError):
        return None, None
    return hashlib.sha256(data).hexdigest(), len(data)


def _inputs(problem, reads) -> list:
    """One entry per input file: ``{"role", "path", "sha256", "bytes"}``.  From ``reads``
    (a :class:`~critera.model.tomlsource.ReadLog`: the bytes the run read), else from the
    files the problem names, read now."""
    out: list = []
    if reads is not None:
        seen: dict = {}
        for ident, path, what in reads:
            if ident in seen:
                entry = seen[ident]
                if entry["role"] == "file" and what != "file":
                    entry["role"] = what  # a file read twice: its precise role
                continue
            entry = {"role": what, "path": path,
                     "sha256": getattr(reads, "sha256", {}).get(ident),
                     "bytes": getattr(reads, "size", {}).get(ident)}
            if entry["sha256"] is None:
                entry["sha256"], entry["bytes"] = _sha256_file(path)
            seen[ident] = entry
            out.append(entry)
        return out
    tr = problem.trajectory
    named = [("problem file", problem.path),
             ("robot file", problem.robot.path),
             ("criteria file", problem.criterion.filename),
             ("tool path file", tr.filename if tr is not None else None),
             ("wrench file", problem.wrench.filename)]
    done = set()
    for role, path in named:
        if not path or str(path) in done:
            continue
        done.add(str(path))
        digest, size = _sha256_file(path)
        out.append({"role": role, "path": str(path), "sha256": digest, "bytes": size})
    return out


def _floats(a) -> list:
    return [float(v) for v in a]


def _load(problem) -> dict:
    w = problem.wrench
    out = {"file": None if w.filename is None else str(w.filename),
           "constant": bool(w.is_constant), "frame": "base, moments about C"}
    comps = {}
    for name, expr in w.exprs.items():
        if w.is_constant:
            v = float(expr)
            comps[name] = v if math.isfinite(v) else str(expr)
        else:
            from critera.dsl.printer import dsl_str

            comps[name] = dsl_str(expr)
    out["components"] = comps
    return out


def _criterion(problem) -> dict:
    c = problem.criterion
    if c.compiled is not None:
        expression = c.compiled.dsl
    else:
        from critera.dsl.printer import dsl_str

        expression = dsl_str(c.expr)
    return {"file": None if c.filename is None else str(c.filename),
            "text": c.text, "expression": expression}


def _robot(robot) -> dict:
    return {"name": robot.name, "description": robot.description or "",
            "file": None if robot.path is None else str(robot.path),
            "units": robot.units,
            "base": [_floats(p) for p in robot.base],
            "platform": [_floats(p) for p in robot.platform],
            "leg_min": _floats(robot.leg_min), "leg_max": _floats(robot.leg_max)}


def units(problem) -> dict:
    """The units of every number of the outputs."""
    length = problem.robot.units
    return {
        "length": length,
        "length_note": ("the robot file's units" if length else
                        "not stated: the robot file has no 'units' key; lengths are in the "
                        "unit of its points and leg limits"),
        "angle": "radian in JSON, degree in CSV columns ending in _deg and in G-code",
        "time": "T, the path parameter of the trajectory (dimensionless)",
        "criterion": ("not known to critera: the unit of the criterion's expression "
                      "(for forces, the unit of the load)"),
        "force": "the unit of the load ([wrench]); moments in force x length",
        "det_M": f"{length or 'length'}^9",
    }


def _bounding() -> str:
    """The bounding path of this process: ``"compiled kernel"`` or ``"numpy"``."""
    from critera import kernel

    return kernel.path()


def provenance(problem, reads=None, result=None, backend: str | None = None,
               argv=None, registry=None) -> dict:
    """The ``"provenance"`` object of the JSON of ``problem``'s ``result``.  ``reads``:
    the :class:`~critera.model.tomlsource.ReadLog` of loading the problem (without it the
    files the problem names are hashed now); ``argv``: the command line; ``registry``:
    the plugins listed (default: those the problem was read against)."""
    from critera import __version__

    path = problem.path
    inputs = _inputs(problem, reads)
    problem_sha = next((i["sha256"] for i in inputs if i["role"] == "problem file"), None)
    if problem_sha is None and path is not None:
        problem_sha = _sha256_file(path)[0]
    tr = problem.trajectory
    out = {
        "critera_version": __version__,
        "command": None if argv is None else list(argv),
        "cwd": os.getcwd(),
        "problem": {"path": None if path is None else str(path),
                    "sha256": problem_sha, "kind": problem.kind},
        "inputs": inputs,
        "robot": _robot(problem.robot),
        "tolerance": tolerance_record(problem.robot,
                                      result.tolerance_scale if result is not None else None,
                                      problem.kind),
        "criterion": _criterion(problem),
        "load": _load(problem),
        "accuracy": float(problem.accuracy),
        "det_min": float(problem.det_min if result is None or result.det_min is None
                         else result.det_min),
        "det_rel_min": float(problem.det_rel_min),
        "seed": problem.seed,
        "backend": backend or (result.backend if result is not None else None)
        or problem.backend,
        "bounding": _bounding(),
        "units": units(problem),
        "conventions": dict(CONVENTIONS),
        # [tool]: the CL data's tool tip moved to the platform origin C (tip = C - L*axis)
        "tool": (problem.tool.as_json() if problem.tool is not None else
                 {"length": None, "lengths": {}, "tip": "none: the path's points are C"}),
    }
    if tr is not None:
        out["trajectory"] = {"T0": float(tr.T0), "T1": float(tr.T1), "dt": float(tr.dt),
                             "dt_min": float(tr.dt_min),
                             "file": None if tr.filename is None else str(tr.filename)}
    registry = registry if registry is not None else problem.registry
    if registry is not None:  # a problem built by hand, without a registry: no plugin list
        out["plugins"] = [{"name": p.name, "version": str(p.version), "builtin": bool(p.builtin)}
                          for p in registry.plugins]
    return out
