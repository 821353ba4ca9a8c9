"""Rich tables for the terminal: check summaries, point evaluations, plugins."""

from __future__ import annotations

import math

from rich.table import Table
from rich.text import Text


def print_check(con, path, summary: dict) -> None:
    """``PATH: OK (kind)`` and a table of what the file holds."""
    summary = dict(summary)
    kind = summary.pop("kind", None)
    head = Text()
    head.append(str(path), style="bold")
    head.append(": ")
    head.append("OK", style="green")
    if kind:
        head.append(f" ({kind})")
    con.print(head)
    table = Table(show_header=False, box=None, padding=(0, 1), pad_edge=True)
    table.add_column("field", style="bold", no_wrap=True)
    table.add_column("value", overflow="fold")
    for k, v in summary.items():
        table.add_row(Text(str(k)), Text(str(v)))
    con.print(table)


def _num(v: float) -> str:
    """Two decimals for ordinary magnitudes (908.07), six significant digits otherwise."""
    v = float(v)
    if not math.isfinite(v) or v == 0 or 1e-2 <= abs(v) < 1e9:
        return f"{v:.2f}" if math.isfinite(v) else str(v)
    return f"{v:.6g}"


def print_evaluation(con, problem, ev) -> None:
    phi_deg = math.degrees(ev.pose["phi"])
    where = f"T = {ev.T:g}, " if problem.trajectory is not None else ""
    head = Table(title=Text(f"Point evaluation at {where}φ = {phi_deg:g}°"), show_header=False,
                 title_justify="left")
    head.add_column("quantity", style="bold")
    head.add_column("value", justify="right", overflow="fold")
    p = ev.pose
    head.add_row("x, y, z", f"{p['x']:g}, {p['y']:g}, {p['z']:g}")
    head.add_row("ψ, θ, φ (deg)", ", ".join(f"{math.degrees(p[k]):g}" for k in ("psi", "theta", "phi")))
    head.add_row("wrench Fx..Mz", ", ".join(f"{w:g}" for w in ev.wrench))
    head.add_row("det M", f"{ev.det:.6g}")
    head.add_row("det J_n (scale-free)", f"{ev.det_n:.6g}")
    head.add_row("criterion", _num(ev.criterion))
    feasible = all(ok for ok, _ in ev.constraints.values())
    head.add_row("feasible", Text("yes", style="green") if feasible else Text("no", style="red"))
    con.print(head)

    unit = problem.robot.units
    legs = Table(title="Legs" + (f" (lengths in {unit})" if unit else ""), title_justify="left")
    r = problem.robot
    tol = r.has_tolerances
    cols = ["leg", f"ρ ({unit})" if unit else "ρ", "limits"]
    if tol:  # the real machine's leg: within ρ ± margin; certified within the narrowed limits
        cols += ["ρ ± margin (tolerance box)", "certified limits"]
    for col in cols + ["τ"]:
        legs.add_column(col, justify="right", overflow="fold")
    lo, hi = (r.cert_leg_min, r.cert_leg_max) if tol else (r.leg_min, r.leg_max)
    for i in range(6):
        inside = lo[i] <= ev.rho[i] <= hi[i]
        style = "" if inside else "red"
        row = [str(i + 1), f"{ev.rho[i]:.4f}", f"[{r.leg_min[i]:g}, {r.leg_max[i]:g}]"]
        if tol:
            m = float(r.leg_margin[i])
            row += [f"[{math.floor((ev.rho[i] - m) * 1e4) / 1e4:.4f}, "
                    f"{math.ceil((ev.rho[i] + m) * 1e4) / 1e4:.4f}]",
                    f"[{math.ceil(r.cert_leg_min[i] * 1e4) / 1e4:.4f}, "
                    f"{math.floor(r.cert_leg_max[i] * 1e4) / 1e4:.4f}]"]  # rounded inward
        legs.add_row(*row, _num(ev.tau[i]), style=style)
    con.print(legs)
    if tol:
        from critera.model.tolerance import tolerance_words

        if ev.ranges is None:  # a leg-length tolerance only: nothing else moves
            con.print(Text(tolerance_words(r) + ". Only ρ has a range over the tolerance box "
                           "here: det M, det J_n, τ and the criterion are the nominal robot's "
                           "at the commanded pose."))
        else:
            con.print(Text(tolerance_words(r) + ". det M, det J_n, τ and the criterion are the "
                           "nominal robot's at the commanded pose; their ranges over the "
                           "tolerance and tracking boxes (certified enclosures, rounded "
                           "outward) follow."))
            con.print(_ranges_table(ev.ranges))

    cons = Table(title="Constraints", title_justify="left")
    cons.add_column("constraint")
    cons.add_column("holds")
    cons.add_column("why not")
    for name, (ok, why) in ev.constraints.items():
        cons.add_row(Text(str(name)), Text("yes", style="green") if ok else Text("no", style="red"),
                     Text(str(why)))
    con.print(cons)


def _outward(lo: float, hi: float) -> str:
    """``[lo, hi]`` with six significant digits, rounded outward exactly (decimal
    arithmetic on the floats' exact values: the printed range holds the enclosure)."""
    from decimal import ROUND_CEILING, ROUND_FLOOR, Decimal

    if not (math.isfinite(lo) and math.isfinite(hi)):
        return f"[{lo:g}, {hi:g}]"
    big = max(abs(lo), abs(hi))
    if big == 0:
        return "[0, 0]"
    e = math.floor(math.log10(big))
    q = Decimal(1).scaleb(e - 5)
    a = Decimal(lo).quantize(q, rounding=ROUND_FLOOR)
    b = Decimal(hi).quantize(q, rounding=ROUND_CEILING)
    if 1e-2 <= big < 1e9:
        return f"[{a:f}, {b:f}]"
    return f"[{a:.5e}, {b:.5e}]"


def _ranges_table(ranges) -> Table:
    """The certified ranges of :attr:`PointEvaluation.ranges` as a table."""
    t = Table(title="Over the tolerance and tracking boxes (certified)", show_header=False,
              title_justify="left")
    t.add_column("quantity", style="bold")
    t.add_column("range", justify="right", overflow="fold")
    t.add_row("criterion", _outward(*ranges["criterion"]))
    t.add_row("det M", _outward(*ranges["det"]))
    t.add_row("det J_n (scale-free)", _outward(*ranges["det_n"]))
    lo, hi = ranges["tau"]
    for i in range(6):
        t.add_row(f"τ{i + 1}", _outward(float(lo[i]), float(hi[i])))
    return t


def print_plugins(con, registry) -> None:
    table = Table(title="critera plugins", title_justify="left")
    table.add_column("plugin")
    table.add_column("version")
    table.add_column("kind")
    table.add_column("hooks")
    for p in registry.plugins:
        table.add_row(Text(str(p.name)), Text(str(p.version)), "built-in" if p.builtin else "installed",
                      Text(", ".join(h.removeprefix("register_") for h in p.hooks)))
    con.print(table)
