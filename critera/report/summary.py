"""Rich summaries of solver results, and the progress display of the pose solver."""

from __future__ import annotations

import math

from rich.table import Table


def _deg(x):
    return "—" if x is None else f"{math.degrees(x):.6f}°"


def _f(x, digits=6):
    return "—" if x is None or not math.isfinite(x) else f"{x:.{digits}g}"


def print_pose_result(con, result) -> None:
    a = result.pose
    colour = {"ok": "green", "partial": "yellow", "infeasible": "red"}[result.status]
    table = Table(title=f"Pose solve: [{colour}]{result.status}[/]", show_header=False,
                  title_justify="left")
    table.add_column("field", style="bold")
    table.add_column("value", justify="right")
    table.add_row("criterion", result.criterion)
    table.add_row("accuracy ε", _f(result.accuracy))
    if a is not None and a.phi is not None:
        table.add_row("optimal φ", _deg(a.phi))
        table.add_row("certified φ-range", f"[{_deg(a.phi_range[0])}, {_deg(a.phi_range[1])}]")
        table.add_row("[LB, UB]", f"[{_f(a.lower_bound, 10)}, {_f(a.upper_bound, 10)}]")
        if a.lower_bound is not None and a.upper_bound is not None:
            table.add_row("UB − LB", _f(a.upper_bound - a.lower_bound, 4))
        table.add_row("value at φ (point)", _f(a.value, 10))
    if a is not None:
        table.add_row("boxes evaluated", str(a.boxes))
        table.add_row("width dropped as undecided", f"{a.dropped_width:.3g} rad")
    table.add_row("time", f"{result.elapsed_s * 1000:.1f} ms")
    if result.reason:
        table.add_row("reason", result.reason)
    con.print(table)
    if result.comparisons:
        print_comparisons(con, result)


def print_comparisons(con, result) -> None:
    t = Table(title="Comparison laws (sampled, not certified)", title_justify="left")
    for col in ("law", "feasible", "min diff", "max diff", "A_o", "A_f", "gain %"):
        t.add_column(col, justify="right")
    for c in result.comparisons:
        t.add_row(c.law, "yes" if c.feasible else "[red]no[/]", _f(c.min_diff), _f(c.max_diff),
                  _f(c.A_o), _f(c.A_f), _f(c.gain_percent, 4))
    con.print(t)
