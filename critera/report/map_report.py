"""What ``critera map`` prints and writes: the progress bar, the summary, the CSV rows.

The map's rows are plain dicts (``MapResult.rows()``): this module does not import the
map solver.
"""

from __future__ import annotations

import math
from contextlib import contextmanager

#: the CSV columns after the varied coordinates, in order
CSV_COLUMNS = ("x", "y", "z", "psi_deg", "theta_deg", "status", "feasible", "limiting",
               "lower_bound", "upper_bound", "phi_deg", "phi_lo_deg", "phi_hi_deg",
               "feasible_inner_deg", "feasible_outer_deg", "cell", "cell_phi_deg", "reason")


@contextmanager
def map_progress(console, enabled: bool = True):
    """Yield ``progress(done, total)`` for the map solver: a transient bar of the points
    certified, on a terminal only (nothing is drawn to a pipe or with ``enabled`` off)."""
    if not enabled or not console.is_terminal:
        yield lambda done, total: None
        return
    from rich.progress import (BarColumn, MofNCompleteColumn, Progress, SpinnerColumn,
                               TextColumn, TimeElapsedColumn, TimeRemainingColumn)

    bar = Progress(SpinnerColumn(), TextColumn("[bold]points certified"), BarColumn(bar_width=24),
                   MofNCompleteColumn(), TimeElapsedColumn(), TextColumn("eta"),
                   TimeRemainingColumn(), console=console, transient=True)
    task = None

    def update(done: int, total: int) -> None:
        nonlocal task
        if task is None:
            task = bar.add_task("map", total=total)
        bar.update(task, completed=done, total=total)

    bar.start()
    try:
        yield update
    finally:
        bar.stop()


def map_csv_rows(axes: list[str], rows: list[dict]):
    """The CSV of a map: a header, then one row per point (empty cells for no value;
    floats written with 17 significant digits, so they read back exactly);
    ``upper_bound_tolerances`` after ``upper_bound`` where the rows have it (tolerances)."""
    cols = list(CSV_COLUMNS)
    if rows and "upper_bound_tolerances" in rows[0]:
        cols.insert(cols.index("upper_bound") + 1, "upper_bound_tolerances")
    head = list(axes) + [c for c in cols if c not in axes]
    yield head
    for r in rows:
        yield [_cell(r.get(c)) for c in head]


def _cell(v) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return "" if math.isnan(v) else repr(float(v))
    return str(v)


def _print_tolerance_bounds(console, pts, axes, cells_note=None) -> None:
    """With tolerances: the smallest and the largest ``upper_bound_tolerances`` over the
    points (each over its whole cell), and how many points have none (``cells_note``: why
    no box of poses could be bounded, where none could)."""
    if not pts or "upper_bound_tolerances" not in pts[0]:
        return
    has = [p for p in pts if p["upper_bound_tolerances"] is not None]
    ranged = sum(1 for p in pts if p["phi_lo_deg"] is not None)
    if not has:
        why = (cells_note.split(": ", 1)[-1] if cells_note
               else f"no finite bound at the {ranged} points with a φ-range")
        console.print(f"UB over the tolerance box and the cell: none ({why})", markup=False)
        return
    lo = min(has, key=lambda p: p["upper_bound_tolerances"])
    hi = max(has, key=lambda p: p["upper_bound_tolerances"])

    def at(p):
        return ", ".join(f"{a} {p[a]:g}" for a in axes)

    missing = ranged - len(has)
    console.print(f"UB over the tolerance box and the cell: from {lo['upper_bound_tolerances']:.10g} "
                  f"({at(lo)}) to {hi['upper_bound_tolerances']:.10g} ({at(hi)})"
                  + (f"; none found at {missing} points with a φ-range" if missing > 0 else ""),
                  markup=False)


def print_map_summary(console, doc: dict, unit: str | None = None) -> None:
    """The map's summary (``doc``: the map's JSON document): counts, the best point by
    upper bound, the widest certified feasible set, and what is certified."""
    from rich.table import Table

    s = doc["summary"]
    pts = doc["points"]
    axes = [a["name"] for a in doc["axes"]]
    at = f" at T = {doc['T']:g}" if doc.get("T") is not None else ""
    t = Table(title=f"map over {' × '.join(axes)}{at}: {s['points']} points, "
                    f"ε {doc['accuracy']:g}",
              show_header=True, header_style="bold")
    for col in ("", "points"):
        t.add_column(col)
    t.add_row("feasible (a φ-range proved)", str(s["feasible"]))
    t.add_row("infeasible (proved)", str(s["infeasible"]))
    t.add_row("undecided", str(s["undecided"]))
    t.add_row("bracket closed (ok)", str(s["ok"]))
    if s.get("cells_certified") is not None:
        t.add_row("certified cells (one φ for the whole cell)", str(s["cells_certified"]))
    console.print(t)
    ub = [p for p in pts if p["upper_bound"] is not None]
    if ub:
        best = min(ub, key=lambda p: p["upper_bound"])
        where = ", ".join(f"{a} {best[a]:g}" for a in axes)
        tb = best.get("upper_bound_tolerances")
        console.print(f"best point: {where}: criterion in [{best['lower_bound']:.6g}, "
                      f"{best['upper_bound']:.6g}] at φ = {best['phi_deg']:.4f}°"
                      + ("" if tb is None else f" (UB over the tolerance box and the cell "
                                               f"{tb:.10g})"), markup=False)
    _print_tolerance_bounds(console, pts, axes,
                            doc.get("cells") if s.get("cells_certified") is None else None)
    wide = [p for p in pts if p["feasible_inner_deg"] is not None]
    if wide:
        w = max(wide, key=lambda p: p["feasible_inner_deg"])
        where = ", ".join(f"{a} {w[a]:g}" for a in axes)
        console.print(f"widest feasible φ set: {where}: between {w['feasible_inner_deg']:.2f}° "
                      f"and {w['feasible_outer_deg']:.2f}°", markup=False)
    bad = {}
    for p in pts:
        if p["feasible"] == "no":
            bad[p["limiting"] or "?"] = bad.get(p["limiting"] or "?", 0) + 1
    if bad:
        console.print("infeasible points by limiting constraint: "
                      + ", ".join(f"{k} {v}" for k, v in sorted(bad.items())), markup=False)
    if s.get("cells_certified") is None and doc.get("cells"):
        console.print(doc["cells"], markup=False)
    if doc.get("stopped"):
        console.print(f"stopped: {doc['stopped']}", markup=False)
    console.print(f"{doc['certificate']} ({s['elapsed_s']:.2f} s, {s['workers']} "
                  f"worker{'s' if s['workers'] != 1 else ''})", markup=False)
