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


def csv_text(result) -> str:
    """The CSV of a trajectory result: a header, then one row per step in order.

    Failed steps have empty φ and bound cells and their reason in the last column.
    """
    if result.steps is None:
        raise ValueError("CSV output is for trajectory results (one row per step)")
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(CSV_COLUMNS)
    for s in result.steps:
        ok = s.status == "ok"
        lo, hi = s.phi_range if ok and s.phi_range is not None else (None, None)
        cells = [s.phi, lo, hi, s.lower_bound, s.upper_bound] if ok else [None] * 5
        w.writerow([_cell(s.t0), _cell(s.t1), _cell(cells[0], True), _cell(cells[1], True),
                    _cell(cells[2], True), _cell(cells[3]), _cell(cells[4]), s.status,
                    s.reason or ""])
    return buf.getvalue()


def write_csv(path, result) -> None:
    """Write :func:`csv_text` of ``result`` to ``path`` atomically."""
    write_atomic(path, csv_text(result))
