"""The JSON document of a verification (``critera verify … --json OUT``; docs/verify.md)."""

from __future__ import annotations

import math

import numpy as np

from critera.model.tolerance import COVERS_VERIFY, tolerance_record
from critera.report.writers import LazyList
from critera.verify.program import RELATIVE_ACCURACY


def _finite(v):
    return float(v) if v is not None and math.isfinite(v) else None


def _json_float(v: float) -> str:
    """``json.dumps(_finite(v))`` for a float ``v``."""
    return repr(v) if math.isfinite(v) else "null"


def verify_document(result, problem=None, per_move: bool = True) -> dict:
    """The result as plain JSON data: the verdict, the counts, the first and every
    described violating or undecided segment (file:line, constraint, s-box, why), the
    criterion's worst certified bound and, with ``per_move``, one row per move
    ``[line, status, upper, lower]`` (status 1 ok, −1 violated, 0 undecided; bounds
    null where not certified)."""
    doc = {
        "program": result.program,
        "post": result.post,
        "status": result.status,
        "certified": result.status == "ok",
        "moves": result.moves,
        "counts": result.counts,
        "constraints": result.constraints,
        "first": _detail(result, result.first),
        "segments_not_ok": [_detail(result, d) for d in result.details],
        "segments_not_ok_listed": len(result.details),
        "criterion": None,
        "path_mode": dict(result.path_mode),
        "first_move": dict(result.first_move),
        "notes": list(result.notes),
        "boxes": result.boxes,
        "seconds": round(result.seconds, 6),
        "meaning": ("status ok: every constraint proved at every pose of every segment as "
                    "interpolated by the controller, every motion in an exact path mode "
                    "(G61/G61.1); the first move from first_move.from when given, else only "
                    "its end pose (first_move.certified false); violated: a constraint proved broken on the s-box given; "
                    "undecided: neither proved; blending: every segment proved but a motion "
                    "may be blended (G64, or no path mode: path_mode.why)"),
    }
    if problem is not None:
        robot = problem.robot
        name, value = problem.singularity_threshold
        doc["robot"] = str(robot.path) if robot.path else robot.name
        doc["units"] = robot.units
        doc["leg_min"] = [float(v) for v in robot.leg_min]
        doc["leg_max"] = [float(v) for v in robot.leg_max]
        doc["tolerance"] = tolerance_record(robot, covers=COVERS_VERIFY)
        doc[name] = value
    if result.criterion is not None or result.worst is not None:
        w = result.worst
        doc["criterion"] = {
            "file": result.criterion,
            "accuracy": result.accuracy,
            "relative_accuracy": None if result.accuracy is not None else RELATIVE_ACCURACY,
            "worst_upper_bound": None if w is None else _finite(w["upper_bound"]),
            "worst_line": None if w is None else w["line"],
            "lower_bound_of_max": None if w is None else _finite(w["lower_bound"]),
            "meaning": _criterion_meaning(problem),
        }
    if per_move:
        doc["per_move"] = _PerMove(result)
        doc["per_move_columns"] = ["line", "status", "criterion_upper", "criterion_lower"]
    return doc


def _criterion_meaning(problem) -> str:
    """What the criterion's bounds say: under tolerances, the upper ones hold for every robot
    and pose of the boxes (the lower ones are the nominal robot's, so bound the maximum
    over the boxes too)."""
    if problem is None or not problem.robot.has_tolerances:
        return ("certified: the criterion <= worst_upper_bound at every pose of the program; "
                "its maximum >= lower_bound_of_max")
    return ("certified: the criterion <= worst_upper_bound at every pose of the program for "
            "every robot within the tolerances and every pose within the tracking box; the "
            "nominal robot's maximum >= lower_bound_of_max (the accuracy is that robot's "
            "bracket: the spread over the boxes comes on top)")


class _PerMove(LazyList):
    """The rows ``[line, status, upper, lower]`` of a result's moves, made while they
    are written (:func:`~critera.report.writers.write_json`), a chunk of arrays at a
    time: a program of a million blocks never holds a million rows as Python lists.
    Indexing and ``len`` work as on the list."""

    CHUNK = 65536

    def __init__(self, result):  # noqa: D107 (no items nor fn: __iter__ makes the rows)
        self.result = result

    def __len__(self) -> int:
        return len(self.result.line)

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self[j] for j in range(*i.indices(len(self)))]
        r = self.result
        return [int(r.line[i]), int(r.seg_status[i]), _finite(float(r.upper[i])),
                _finite(float(r.lower[i]))]

    def _chunks(self):
        r = self.result
        for a in range(0, len(r.line), self.CHUNK):
            b = a + self.CHUNK
            yield zip(r.line[a:b].tolist(), r.seg_status[a:b].tolist(), r.upper[a:b].tolist(),
                      r.lower[a:b].tolist())

    def __iter__(self):
        for rows in self._chunks():
            for line, st, u, lo in rows:
                yield [line, st, _finite(u), _finite(lo)]

    def json_items(self):
        """Each row as ``json.dumps`` writes it (the same text: ``repr`` of the floats,
        ``null`` where not finite), without a ``json.dumps`` call a row."""
        for rows in self._chunks():
            for line, st, u, lo in rows:
                yield (f"[{line}, {st}, {_json_float(u)}, {_json_float(lo)}]")


def _detail(result, d):
    if d is None:
        return None
    out = dict(d)
    out["where"] = f"{result.program}:{d['line']}"
    out["s"] = [float(v) if np.isfinite(v) else None for v in d["s"]]
    return out
