"""The rich summary of ``critera verify`` (and of ``solve --gcode --verify``), and the plot of
the criterion along the program."""

from __future__ import annotations

import math

from rich.markup import escape
from rich.table import Table

#: violating / undecided segments listed in the table
MAX_ROWS = 20


def _f(x, digits=8):
    return "—" if x is None or not math.isfinite(x) else f"{x:.{digits}g}"


def print_verify(con, result) -> None:
    """The verdict, the counts, the criterion's worst certified bound and the first
    violating or undecided segments (file:line, constraint, s, why)."""
    colour = {"ok": "green", "violated": "red", "undecided": "yellow",
              "blending": "red"}[result.status]
    words = {"ok": "certified: every segment as executed", "violated": "VIOLATED",
             "undecided": "not certified (undecided segments)",
             "blending": "NOT PROVED: the path mode lets the controller blend"}[result.status]
    t = Table(title=f"Program {result.program}: [{colour}]{words}[/]", show_header=False,
              title_justify="left")
    t.add_column("field", style="bold")
    t.add_column("value", overflow="fold")
    t.add_row("post", result.post)
    t.add_row("moves", str(result.moves))
    c = result.counts
    t.add_row("segments", f"{c['ok']} proved, {c['violated']} violated, "
                          f"{c['undecided']} undecided")
    t.add_row("constraints", ", ".join(result.constraints))
    mode = result.path_mode
    if mode:
        said = (f"{mode['mode']} (line {mode['line']})" if mode["line"] is not None else
                "none set (LinuxCNC's default: G64)")
        t.add_row("path mode", said + ("" if mode["exact"] else
                                       f": NOT PROVED, {escape(mode['why'])}"))
    first = result.first_move
    if first:
        t.add_row("first move", ("certified from the start pose " if first["certified"] else
                                 "NOT proved from the start pose " if first["from"] else
                                 "not certified (start pose unknown): ")
                  + (" ".join(f"{k}{v:g}" for k, v in zip("XYZABC", first["from"]))
                     if first["from"] else "only its end pose"))
    if result.worst is not None:
        w = result.worst
        over, whose = ((", every robot within the tolerances at every pose within the "
                        "tracking box", "the nominal robot's maximum")
                       if result.tolerances else ("", "its maximum"))
        t.add_row("criterion (certified)", f"<= {_f(w['upper_bound'])} on the whole program"
                                           f"{over} (worst segment: line {w['line']}); "
                                           f"{whose} >= {_f(w['lower_bound'])}")
    elif result.criterion is not None:
        t.add_row("criterion", "no bound: not every segment is proved")
    t.add_row("time", f"{result.seconds:.3g} s, {result.boxes} boxes")
    con.print(t)
    if result.details:
        rows = Table(title="Segments not proved (first "
                     f"{min(len(result.details), MAX_ROWS)} of "
                     f"{c['violated'] + c['undecided']})", title_justify="left")
        for col in ("where", "status", "constraint", "s", "why"):
            rows.add_column(col, overflow="fold")
        for d in result.details[:MAX_ROWS]:
            s = d["s"]
            rows.add_row(f"{result.program}:{d['line']}", d["status"], d["constraint"],
                         f"[{_f(s[0], 6)}, {_f(s[1], 6)}]", d["why"])
        con.print(rows)
    for note in result.notes:
        con.print(f"note: {escape(note)}")


def plot_verify(path, result) -> None:
    """The criterion's certified upper bound (and lower bound of its maximum) on every
    segment along the program, the segments not proved marked; written to ``path``
    (the format by its suffix, :func:`critera.report.plots.plot_format`)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from critera.output_files import open_output
    from critera.report.plots import plot_format

    fig, ax = plt.subplots(figsize=(9, 4))
    k = np.arange(result.moves)
    over = " (every robot and pose of the tolerance box)" if result.tolerances else ""
    ax.step(k, result.upper, where="mid", color="C0", label="certified upper bound" + over)
    ax.step(k, result.lower, where="mid", color="C2", lw=0.8,
            label="certified lower bound of the maximum")
    bad = np.flatnonzero(result.seg_status != 1)
    if bad.size:
        ymin = np.nanmin(result.upper) if np.isfinite(np.nanmin(result.upper)) else 0.0
        ax.plot(bad, np.full(bad.size, ymin), "rx", label="segment not proved")
    ax.set_xlabel("move (block) of the program")
    ax.set_ylabel("criterion on the segment")
    ax.set_title(f"{result.program}: criterion along the program ({result.status})")
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    fmt = plot_format(path)
    with open_output(path, binary=True) as f:
        fig.savefig(f, format=fmt)
    plt.close(fig)
