"""Rich tables for the terminal: check summaries, point evaluations, plugins."""

from __future__ import annotations

import math

from rich.table import Table


def print_check(con, path, summary: dict) -> None:
    table = Table(title=f"{path}: OK", show_header=False, title_justify="left")
    table.add_column("field", style="bold")
    table.add_column("value")
    for k, v in summary.items():
        table.add_row(k, str(v))
    con.print(table)


def print_evaluation(con, problem, ev) -> None:
    phi_deg = math.degrees(ev.pose["phi"])
    head = Table(title=f"Pose at T = {ev.T:g}, φ = {phi_deg:g}°", show_header=False,
                 title_justify="left")
    head.add_column("quantity", style="bold")
    head.add_column("value", justify="right")
    p = ev.pose
    head.add_row("x, y, z", f"{p['x']:g}, {p['y']:g}, {p['z']:g}")
    head.add_row("ψ, θ, φ (deg)", ", ".join(f"{math.degrees(p[k]):g}" for k in ("psi", "theta", "phi")))
    head.add_row("wrench", ", ".join(f"{w:g}" for w in ev.wrench))
    head.add_row("det M", f"{ev.det:.6g}")
    head.add_row("criterion", f"{ev.criterion:.2f}")
    con.print(head)

    legs = Table(title="Legs", title_justify="left")
    for col in ("leg", "ρ", "limits", "τ"):
        legs.add_column(col, justify="right")
    r = problem.robot
    for i in range(6):
        inside = r.leg_min[i] <= ev.rho[i] <= r.leg_max[i]
        style = "" if inside else "red"
        legs.add_row(str(i + 1), f"{ev.rho[i]:.4f}", f"[{r.leg_min[i]:g}, {r.leg_max[i]:g}]",
                     f"{ev.tau[i]:.2f}", style=style)
    con.print(legs)

    cons = Table(title="Constraints", title_justify="left")
    cons.add_column("constraint")
    cons.add_column("holds")
    cons.add_column("why not")
    for name, (ok, why) in ev.constraints.items():
        cons.add_row(name, "[green]yes[/]" if ok else "[red]no[/]", why)
    con.print(cons)


def print_plugins(con, registry) -> None:
    table = Table(title="critera plugins", title_justify="left")
    table.add_column("plugin")
    table.add_column("version")
    table.add_column("kind")
    table.add_column("hooks")
    for p in registry.plugins:
        table.add_row(p.name, p.version, "built-in" if p.builtin else "installed",
                      ", ".join(h.removeprefix("register_") for h in p.hooks))
    con.print(table)
