"""Output files: written atomically (temporary file + rename), never half-written."""

from __future__ import annotations

import csv
import io
import json
import math
import os
import tempfile
from pathlib import Path


def write_atomic(path, text: str) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_json(path, data: dict) -> None:
    write_atomic(path, json.dumps(data, indent=2) + "\n")


#: The columns of ``--csv`` (SPEC §5), one row per step; angles in degrees.
CSV_COLUMNS = ("t0", "t1", "phi_deg", "phi_lo_deg", "phi_hi_deg", "lower_bound", "upper_bound",
               "status", "reason")


def _cell(x, degrees: bool = False) -> str:
    """A number at full precision (``repr``); empty for None or a non-finite value."""
    if x is None:
        return ""
    x = float(x)
    if not math.isfinite(x):
        return ""
    return repr(math.degrees(x) if degrees else x)


def csv_text(result, law: str = "optimal") -> str:
    """The CSV of a trajectory result: a header, then one row per step in order.

    Failed steps have empty φ and bound cells and their reason in the last column.
    ``law="smooth"``: the φ of the smooth law (``result.smooth``), the certified range
    it lies in (``phi_lo_deg``, ``phi_hi_deg``: the optimal or the feasible range) and
    the bound that holds for it (``upper_bound``); ``lower_bound`` is the step's.
    """
    if result.steps is None:
        raise ValueError("CSV output is for trajectory results (one row per step)")
    if law not in ("optimal", "smooth"):
        raise ValueError(f"unknown law {law!r} (optimal or smooth)")
    if law == "smooth" and result.smooth is None:
        raise ValueError("this result has no smooth law")
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(CSV_COLUMNS)
    for k, s in enumerate(result.steps):
        ok = s.status == "ok"
        lo, hi = s.phi_range if ok and s.phi_range is not None else (None, None)
        cells = [s.phi, lo, hi, s.lower_bound, s.upper_bound] if ok else [None] * 5
        if ok and law == "smooth":
            m = result.smooth.steps[k]
            cells = [m.phi, m.lo, m.hi, s.lower_bound, m.bound]
        w.writerow([_cell(s.t0), _cell(s.t1), _cell(cells[0], True), _cell(cells[1], True),
                    _cell(cells[2], True), _cell(cells[3]), _cell(cells[4]), s.status,
                    s.reason or ""])
    return buf.getvalue()


def write_csv(path, result, law: str = "optimal") -> None:
    """Write :func:`csv_text` of ``result`` (its law ``law``) to ``path`` atomically."""
    write_atomic(path, csv_text(result, law))


#: ``--actuators OUT.csv``: one row per step boundary (angles in degrees)
ACTUATOR_COLUMNS = ("step", "T", "x", "y", "z", "psi_deg", "theta_deg", "phi_deg",
                    "rho1", "rho2", "rho3", "rho4", "rho5", "rho6")
#: ``OUT_ranges.csv``, next to it: one row per step, the certified leg-length brackets
ACTUATOR_RANGE_COLUMNS = ("step", "t0", "t1", "phi_deg", "status") + tuple(
    f"rho{i}_{m}" for i in range(1, 7) for m in ("min", "max"))


def actuator_ranges_path(path) -> Path:
    """Where ``--actuators OUT.csv`` writes its per-step brackets: ``OUT_ranges.csv``."""
    path = Path(path)
    return path.with_name(f"{path.stem}_ranges{path.suffix}")


def actuator_texts(table) -> tuple[str, str]:
    """The two CSV texts of an :class:`critera.solver.actuators.ActuatorTable`: the
    boundaries and the per-step brackets (empty cells where there is no φ)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(ACTUATOR_COLUMNS)
    p = table.pose
    for j in range(table.T.size):
        w.writerow([str(int(table.step[j])), _cell(table.T[j]), _cell(p["x"][j]), _cell(p["y"][j]),
                    _cell(p["z"][j]), _cell(p["psi"][j], True), _cell(p["theta"][j], True),
                    _cell(table.phi[j], True), *(_cell(v) for v in table.rho[j])])
    boundaries = buf.getvalue()
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(ACTUATOR_RANGE_COLUMNS)
    for k in range(table.t0.size):
        ok = bool(table.ok[k])
        pairs = [c for i in range(6) for c in (table.rho_min[k, i], table.rho_max[k, i])]
        w.writerow([str(k), _cell(table.t0[k]), _cell(table.t1[k]), _cell(table.step_phi[k], True),
                    "ok" if ok else "failed", *(_cell(v) if ok else "" for v in pairs)])
    return boundaries, buf.getvalue()


def write_actuators(path, result, funcs, law: str = "optimal") -> None:
    """``--actuators``: the boundary table to ``path`` and the certified per-step
    brackets to :func:`actuator_ranges_path` (each written atomically)."""
    from critera.solver.actuators import actuator_table

    boundaries, ranges = actuator_texts(actuator_table(funcs, result, law))
    write_atomic(path, boundaries)
    write_atomic(actuator_ranges_path(path), ranges)
