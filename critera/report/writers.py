"""The result's output files: streamed JSON, CSV and the actuator tables.

Where an output goes and how it is written (standard output, a device written in place, a
regular file never half-written) is :mod:`critera.output_files`; its names are imported
here too (``open_output``, ``write_atomic``, ``resolve_output``, ``Target``, ``STDOUT``).
"""

from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path

from critera.output_files import (  # noqa: F401  (re-exported: where outputs go)
    STDOUT,
    Target,
    current_umask,
    open_output,
    resolve_output,
    write_atomic,
)


# -- JSON ------------------------------------------------------------------------------

#: Lists longer than this are written one compact item per line.
_LONG_LIST = 16


def write_json(path, data: dict) -> None:
    """Write ``data`` as JSON to ``path`` (see :func:`open_output`), streamed: long lists
    (the steps) one item per line, the rest indented by two spaces.  A list may be a
    :class:`LazyList`: its items are then made one at a time, as they are written."""
    with open_output(path) as f:
        _dump(f, data, 0)
        f.write("\n")


class LazyList:
    """A JSON array of ``fn(item)`` for each of ``items``, made while it is written."""

    def __init__(self, items, fn):
        self.items, self.fn = items, fn

    def __len__(self) -> int:
        return len(self.items)

    def __iter__(self):
        return map(self.fn, self.items)

    def json_items(self):
        """The items as JSON text, one string each (what :func:`write_json` writes)."""
        return map(json.dumps, self)


def result_document(result) -> dict:
    """``result.to_json()`` (the document of docs/formats.md, "Outputs of solve") with
    its steps as a :class:`LazyList`: each step's JSON object is made when it is
    written, not all at once."""
    from dataclasses import replace

    if not result.steps:
        return result.to_json()
    doc = replace(result, steps=[]).to_json()
    doc["steps"] = LazyList(result.steps, lambda s: s.to_json())
    return doc


def _dump(f, obj, level: int) -> None:
    pad = "  " * (level + 1)
    if isinstance(obj, dict) and obj:
        f.write("{")
        for k, (key, value) in enumerate(obj.items()):
            f.write(("," if k else "") + "\n" + pad + json.dumps(str(key)) + ": ")
            _dump(f, value, level + 1)
        f.write("\n" + "  " * level + "}")
    elif isinstance(obj, LazyList) or (isinstance(obj, (list, tuple)) and len(obj) > _LONG_LIST):
        f.write("[")
        items = obj.json_items() if isinstance(obj, LazyList) else map(json.dumps, obj)
        for k, text in enumerate(items):
            f.write(("," if k else "") + "\n" + pad + text)
        f.write(("\n" + "  " * level if len(obj) else "") + "]")
    else:
        f.write(json.dumps(obj, indent=2).replace("\n", "\n" + "  " * level))


# -- CSV -------------------------------------------------------------------------------

#: The columns of ``--csv`` (docs/formats.md), one row per step; angles in degrees.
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


def csv_rows(result, law: str = "optimal"):
    """The rows of the CSV of a trajectory result, made one at a time: a header, then one
    row per step in order.

    Failed steps have empty φ and bound cells and their reason in the last column.
    ``law="smooth"``: the φ of the smooth law (``result.smooth``), the certified range
    it lies in (``phi_lo_deg``, ``phi_hi_deg``: the optimal or the feasible range) and
    the bound that holds for it (``upper_bound``); ``lower_bound`` is the step's.
    Raises :class:`ValueError` at once (not when the first row is asked for) for a pose
    result, an unknown law or a missing smooth law.
    """
    if result.steps is None:
        raise ValueError("CSV output is for trajectory results (one row per step)")
    if law not in ("optimal", "smooth"):
        raise ValueError(f"unknown law {law!r} (optimal or smooth)")
    if law == "smooth" and result.smooth is None:
        raise ValueError("this result has no smooth law")
    return _csv_rows(result, law)


def _csv_rows(result, law):
    yield CSV_COLUMNS
    for k, s in enumerate(result.steps):
        ok = s.status == "ok"
        lo, hi = s.phi_range if ok and s.phi_range is not None else (None, None)
        cells = [s.phi, lo, hi, s.lower_bound, s.upper_bound] if ok else [None] * 5
        if ok and law == "smooth":
            m = result.smooth.steps[k]
            cells = [m.phi, m.lo, m.hi, s.lower_bound, m.bound]
        yield [_cell(s.t0), _cell(s.t1), _cell(cells[0], True), _cell(cells[1], True),
               _cell(cells[2], True), _cell(cells[3]), _cell(cells[4]), s.status, s.reason or ""]


def csv_text(result, law: str = "optimal") -> str:
    """:func:`csv_rows` as one string."""
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerows(csv_rows(result, law))
    return buf.getvalue()


def write_rows(path, rows) -> None:
    with open_output(path) as f:
        csv.writer(f, lineterminator="\n").writerows(rows)


def write_csv(path, result, law: str = "optimal") -> None:
    """Write :func:`csv_rows` of ``result`` (its law ``law``) to ``path``, streamed."""
    write_rows(path, csv_rows(result, law))


# -- actuators -------------------------------------------------------------------------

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


#: The columns of the actuator tables that are lengths (the robot's length unit).
LENGTH_COLUMNS = frozenset(("x", "y", "z") + tuple(f"rho{i}" for i in range(1, 7))
                           + tuple(f"rho{i}_{m}" for i in range(1, 7) for m in ("min", "max")))


def with_units(columns, length_unit: str | None = None):
    """``columns`` with the length unit appended to the names of the lengths
    (:data:`LENGTH_COLUMNS`: ``x`` -> ``x_mm``, ``rho1_min`` -> ``rho1_min_mm``) when the
    robot file states one (``units``); unchanged without (angles already end in ``_deg``)."""
    if not length_unit:
        return tuple(columns)
    return tuple(f"{c}_{length_unit}" if c in LENGTH_COLUMNS else c for c in columns)


def actuator_rows(table, length_unit: str | None = None):
    """The rows of the two CSVs of an :class:`critera.postsolve.actuator_tables.ActuatorTable`
    (each made as it is written): the boundaries and the per-step brackets (empty cells
    where there is no φ).  ``length_unit`` (the robot's ``units``) suffixes the length
    columns' names (:func:`with_units`)."""
    return table.with_speeds(_boundary_rows(table, length_unit), _bracket_rows(table, length_unit),
                             length_unit, _cell)  # leg speeds when T is in seconds


def _boundary_rows(table, length_unit=None):
    yield with_units(ACTUATOR_COLUMNS, length_unit)
    p = table.pose
    for j in range(table.T.size):
        yield [str(int(table.step[j])), _cell(table.T[j]), _cell(p["x"][j]), _cell(p["y"][j]),
               _cell(p["z"][j]), _cell(p["psi"][j], True), _cell(p["theta"][j], True),
               _cell(table.phi[j], True), *(_cell(v) for v in table.rho[j])]


def _bracket_rows(table, length_unit=None):
    yield with_units(ACTUATOR_RANGE_COLUMNS, length_unit)
    for k in range(table.t0.size):
        ok = bool(table.ok[k])
        pairs = [c for i in range(6) for c in (table.rho_min[k, i], table.rho_max[k, i])]
        yield [str(k), _cell(table.t0[k]), _cell(table.t1[k]), _cell(table.step_phi[k], True),
               "ok" if ok else "failed", *(_cell(v) if ok else "" for v in pairs)]


def actuator_texts(table, length_unit: str | None = None) -> tuple[str, str]:
    """The two CSV texts of :func:`actuator_rows`."""
    texts = []
    for rows in actuator_rows(table, length_unit):
        buf = io.StringIO()
        csv.writer(buf, lineterminator="\n").writerows(rows)
        texts.append(buf.getvalue())
    return texts[0], texts[1]


def write_actuators(path, result, funcs, law: str = "optimal") -> None:
    """``--actuators``: the boundary table to ``path`` and the certified per-step
    brackets to :func:`actuator_ranges_path` (each streamed, see :func:`open_output`)."""
    from critera.postsolve.actuator_tables import actuator_table

    from critera.solver.chunks import trim_malloc

    unit = funcs.problem.robot.units
    table = actuator_table(funcs, result, law)
    trim_malloc()  # the brackets' temporaries handed back before the rows are written
    boundaries, brackets = actuator_rows(table, unit)
    write_rows(path, boundaries)
    write_rows(actuator_ranges_path(path), brackets)
