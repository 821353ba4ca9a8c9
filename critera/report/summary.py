"""Rich summaries of solver results (pose and trajectory) and of the comparison laws."""

from __future__ import annotations

import math

from rich import box
from rich.table import Table
from rich.text import Text

#: more steps than this: the steps table shows the first and last HEAD (and every failed step)
MAX_ROWS = 30
HEAD = 10
#: written to a file or a pipe, every step is listed up to this many (then cut as above,
#: with this many rows at each end): a file is read later, a terminal is read now
FILE_MAX_ROWS = 10_000
#: at most this many failed steps are listed one by one (in the table and with their reason)
MAX_FAILED_ROWS = 100


def _deg(x):
    return "—" if x is None else f"{math.degrees(x):.6f}°"


def _f(x, digits=6):
    return "—" if x is None or not math.isfinite(x) else f"{x:.{digits}g}"


def print_pose_result(con, result, ruled_out: dict | None = None) -> None:
    """The pose table; ``ruled_out`` (``name -> rad``, optional): the φ each constraint is
    proved to rule out (:attr:`critera.solver.batch.BatchPose.ruled_out`), a row of its own."""
    a = result.pose
    colour = {"ok": "green", "partial": "yellow", "infeasible": "red"}[result.status]
    table = Table(title=f"Pose solve: [{colour}]{result.status}[/]", show_header=False,
                  title_justify="left")
    table.add_column("field", style="bold")
    table.add_column("value", justify="right", overflow="fold")
    table.add_row("criterion", result.criterion)
    table.add_row("accuracy ε", _f(result.accuracy))
    if a is not None and a.phi is not None:
        table.add_row("optimal φ", _deg(a.phi))
        table.add_row("certified φ-range", f"[{_deg(a.phi_range[0])}, {_deg(a.phi_range[1])}]")
        table.add_row("[LB, UB]", f"[{_f(a.lower_bound, 10)}, {_f(a.upper_bound, 10)}]")
        if a.lower_bound is not None and a.upper_bound is not None:
            table.add_row("UB − LB", _f(a.upper_bound - a.lower_bound, 4))
        if a.lower_bound_outside_slivers is not None:
            table.add_row("LB outside the slivers", _f(a.lower_bound_outside_slivers, 10))
        table.add_row("value at φ (point)", _f(a.value, 10))
        if a.upper_bound_tolerances is not None:
            table.add_row("UB over the tolerance box", _f(a.upper_bound_tolerances, 10))
    if ruled_out is not None:
        table.add_row("φ ruled out by (proved)", ", ".join(
            f"{n} {math.degrees(w):.1f}°" for n, w in ruled_out.items()) or "nothing")
    if a is not None:
        table.add_row("boxes evaluated", str(a.boxes))
        by = ", ".join(f"{n} {w:.3g}" for n, w in (a.dropped_by or {}).items())
        table.add_row("width dropped as undecided",
                      f"{a.dropped_width:.3g} rad" + (f" ({by})" if by else ""))
    table.add_row("time", f"{result.elapsed_s * 1000:.1f} ms")
    near = (a.dropped_near or {}).get("criterion_domain") if a is not None else None
    if result.status == "ok" and near is not None:
        table.add_row("note", f"where the criterion is defined was undecided on slivers near "
                              f"φ ≈ {_deg(near)} (dropped); the criterion is proved bounded "
                              "below by LB on them too")
    if result.reason:
        table.add_row("reason", result.reason)
    con.print(table)
    if result.comparisons:
        print_comparisons(con, result)


#: What the comparison table's columns mean (its caption, and docs/formats.md).
COMPARISON_CAPTION = ("min diff, max diff: min and max over the samples of C_law − C_opt; "
                      "A_o, A_f: mean criterion of the optimal law and of the law; "
                      "gain % = 100·mean(C_law − C_opt)/A_o")


def print_comparisons(con, result, title: str = "Comparison laws (sampled, not certified)") -> None:
    t = Table(title=title, title_justify="left", caption=COMPARISON_CAPTION,
              caption_justify="left")
    for col in ("law", "feasible", "min diff", "max diff", "A_o", "A_f", "gain %"):
        t.add_column(col, justify="right", overflow="fold")
    trajectory = result.kind == "trajectory"
    notes = []
    for c in result.comparisons:
        if trajectory and not c.samples:  # no certified step to compare with (a limit stopped it)
            feasible = "[yellow]not sampled[/]"
        elif c.feasible:
            feasible = "yes"
        else:
            at = "" if c.infeasible_T is None else f" at T = {c.infeasible_T:.6g}"
            feasible = f"[red]no[/]{at}" + (f" ({c.infeasible_by})" if c.infeasible_by else "")
            if c.infeasible_why:
                notes.append(f"{c.law}: infeasible{at}: {c.infeasible_why}")
        t.add_row(Text(c.law), Text.from_markup(feasible), _f(c.min_diff), _f(c.max_diff),
                  _f(c.A_o), _f(c.A_f), _f(c.gain_percent, 4))
    con.print(t)
    if trajectory and result.comparisons and not any(c.samples for c in result.comparisons):
        con.print(Text("nothing was sampled: no step of the path was certified"
                       + (f" (stopped: {result.stopped})" if result.stopped else "")
                       + ", so the laws are not compared", style="yellow"))
    for line in notes:
        con.print(Text(line, style="red"))


def _step_row(k, s):
    T = f"{_f(s.t0)}–{_f(s.t1)}"
    if s.status == "ok" and s.phi is not None:
        lo, hi = s.phi_range if s.phi_range is not None else (s.phi, s.phi)
        return [str(k), T, f"{math.degrees(s.phi):.4f}",
                f"[{math.degrees(lo):.4f}, {math.degrees(hi):.4f}]", _f(s.lower_bound, 7),
                _f(s.upper_bound, 7), Text("ok", style="green")], None
    if not s.solved:  # a span the run stopped before: nothing was tried there
        return [str(k), T, "—", "—", "—", "—", "not solved"], "yellow"
    return [str(k), T, "—", "—", "—", "—", "failed"], "red"


def _shown_steps(steps, terminal: bool = True):
    """Indices of the steps to list, with None where a run of steps is left out (on a
    terminal more than :data:`MAX_ROWS`; in a file more than :data:`FILE_MAX_ROWS`)."""
    n = len(steps)
    most, head = (MAX_ROWS, HEAD) if terminal else (FILE_MAX_ROWS, FILE_MAX_ROWS // 2)
    if n <= most:
        return list(range(n))
    failed = [k for k, s in enumerate(steps) if s.status != "ok"][:MAX_FAILED_ROWS]
    keep = sorted(set(range(head)) | set(range(n - head, n)) | set(failed))
    out, prev = [], -1
    for k in keep:
        if k > prev + 1:
            out.append(None)
        out.append(k)
        prev = k
    return out


def _smooth_rows(summ, result, law: str) -> None:
    """The smooth law's lines of the summary: both total variations, the rate limit."""
    sm = result.smooth
    if sm is None:
        return
    per = "s" if sm.time_unit == "s" else "T"
    bounds = [s.bound for s in sm.steps if s.bound is not None]
    method = sm.method
    summ.add_row("smooth law (--smooth-law)",
                 {"slack": "slack: least motion within law_slack of the optimal law, "
                           "every turn proved",
                  "taut": "taut: least variation, held through turns",
                  "minimax": "minimax: every turn proved, least largest bound"}.get(method, method)
                 + (f"; largest bound {_f(max(bounds), 7)}" if bounds else "")
                 + (f" (at most {_f(sm.budget, 7)})" if sm.budget is not None else ""))
    summ.add_row("total variation of φ (optimal law)", f"{math.degrees(sm.optimal_total_variation):.4f}°")
    summ.add_row("total variation of φ (smooth law)", f"{math.degrees(sm.total_variation):.4f}°")
    if sm.rate_max is None:
        summ.add_row("rate limit of the smooth law", "none")
    else:
        n = len(sm.rate_not_met)
        where = "met" if sm.rate_met else (f"[red]not met[/] at {n} boundar{'y' if n == 1 else 'ies'}"
                                           + _unrunnable(law))
        summ.add_row("rate limit of the smooth law", f"{math.degrees(sm.rate_max):.6g}°/{per}: {where}")
    if sm.max_rate is not None:
        summ.add_row("largest rate (smooth law)", f"{math.degrees(sm.max_rate):.6g}°/{per}")
    if sm.accel_max is not None:  # checked on the law, not enforced
        n = len(sm.accel_not_met)
        spans = ", ".join(f"T in [{sm.steps[a].t0:.6g}, {sm.steps[b].t1:.6g}] ({math.degrees(m):.4g}°/{per}²)"
                          for (a, b), m in zip(sm.accel_not_met[:3], sm.accel_not_met_max[:3]))
        where = "met" if not n else (f"[red]not met[/] on {n} span{'s' if n != 1 else ''}: "
                                     + spans + (", …" if n > 3 else "") + _unrunnable(law))
        summ.add_row("acceleration limit (checked)", f"{math.degrees(sm.accel_max):.6g}°/{per}²: {where}")
    if sm.n_feasible:
        worst = max(s.bound for s in sm.steps if s.range in ("feasible", "held"))
        summ.add_row("smooth law: steps away from the ε-optimal φ",
                     f"{sm.n_feasible} (not an error: there the law takes another φ, "
                     f"certified with its own bound, at most {_f(worst, 7)}, to move less)")
    failures = result.law_failures
    summ.add_row("smooth law can be run",
                 "yes: every step certified within its budget, every turn proved feasible, "
                 "the limits met" if not failures else
                 f"[red]no[/]: {len(failures)} failure{'s' if len(failures) != 1 else ''} "
                 "(listed below)" + _unrunnable(law))
    summ.add_row("law exported (--law)", law)


def _unrunnable(law: str) -> str:
    """What a failure of the smooth law means for the run, by the law exported."""
    return ("" if law == "smooth" else
            "; the smooth law is not exported (--law smooth or --gcode would exit 1)")


MAX_TURN_ROWS = 5


def _print_law_failures(con, result) -> None:
    """Each place where the smooth law breaks a limit (the first ``MAX_TURN_ROWS``)."""
    failures = result.law_failures
    for f in failures[:MAX_TURN_ROWS]:
        con.print(Text(f"the smooth law cannot be run: {f.describe()}", style="red"))
    if len(failures) > MAX_TURN_ROWS:
        con.print(f"[red]… and {len(failures) - MAX_TURN_ROWS} more (see --json: "
                  "smooth_law_failures)[/]")


def _print_turns(con, result, law: str) -> None:
    """A warning for each turn of the exported law at a step boundary that is not proved
    feasible (the platform turning there at that pose passes through φ that break a
    constraint, or may)."""
    turns = (result.turns or {}).get(law or "optimal") or []
    bad = [t for t in turns if t.verdict != "feasible"]
    for t in bad[:MAX_TURN_ROWS]:
        con.print(Text(f"warning: {t.describe()}: the machine cannot turn there while it "
                       "cuts (stop and retract, or solve a law without this turn)",
                       style="bold yellow"))
    if len(bad) > MAX_TURN_ROWS:
        con.print(f"[yellow]… and {len(bad) - MAX_TURN_ROWS} more such turns (see --json: turns)[/]")
    smooth_bad = [t for t in (result.turns or {}).get("smooth") or []
                  if t.verdict != "feasible"]
    if bad and (law or "optimal") == "optimal" and not smooth_bad:
        if result.smooth is not None and result.smooth.method == "minimax":
            how = "each of its turns is proved feasible"
        else:
            how = ("it holds φ where that is certified (--smooth-law minimax: the law whose "
                   "turns are all proved, of the least certified largest bound)")
        con.print(Text(f"the smooth law (--law smooth) makes no such turn: {how}", style="yellow"))


def _step_counts(steps, n_failed: int) -> tuple[str, str]:
    """The summary's row of step counts.  A span that a limit (or an interrupt) left
    unsolved is not a failed step: it is counted apart, as the share of the T range the
    run stopped before."""
    unsolved = [s for s in steps if not s.solved]
    n_failed -= len(unsolved)
    failed = f"[red]{n_failed}[/]" if n_failed else "0"
    tried = len(steps) - len(unsolved)
    counts = f"{tried - n_failed} / {failed} (of {tried})"
    if not unsolved:
        return "steps ok / failed", counts
    span = steps[-1].t1 - steps[0].t0
    width = sum(s.t1 - s.t0 for s in unsolved)
    share = f"{100 * width / span:.3g}%" if span > 0 else "all"
    return ("steps ok / failed", f"{counts}; [yellow]{share} of the T range not solved[/] "
            "(the run stopped before it)")


def print_trajectory_result(con, result, law: str = "optimal") -> None:
    """The steps (long lists cut; failed steps always listed, in red, and their reasons
    under the table), a summary (with the smooth law's total variation and rate) and
    the comparison table.  ``law``: the law exported (``--law``)."""
    steps = result.steps or []
    colour = {"ok": "green", "partial": "yellow", "infeasible": "red"}.get(result.status, "red")

    table = Table(title="Steps of the φ law (constant on each step; φ-range certified)",
                  title_justify="left", box=box.SIMPLE_HEAD, padding=(0, 1), pad_edge=False)
    # too narrow a terminal folds a number onto the next line, it never cuts it ("1.13…")
    for col in ("#", "T", "φ (deg)", "φ-range (deg)", "LB", "UB", "status"):
        table.add_column(col, justify="right", overflow="fold")
    shown = _shown_steps(steps, con.is_terminal)
    for j, k in enumerate(shown):
        if k is None:
            nxt = next(i for i in shown[j + 1:] if i is not None)
            table.add_row("…", f"{nxt - shown[j - 1] - 1} more", "(all in --csv or --json)",
                          *[""] * 4, style="dim")
            continue
        cells, style = _step_row(k, steps[k])
        table.add_row(*cells, style=style)
    if steps:
        con.print(table)
    _print_turns(con, result, law)
    failed = [(k, s) for k, s in enumerate(steps) if s.status != "ok"]
    for k, s in failed[:MAX_FAILED_ROWS]:
        what = "failed" if s.solved else "not solved"
        line = Text(f"step {k} [{_f(s.t0)}, {_f(s.t1)}] {what}: ",
                    style="bold red" if s.solved else "bold yellow")
        line.append(s.reason or "no reason given", style="red" if s.solved else "yellow")
        con.print(line)
    if len(failed) > MAX_FAILED_ROWS:
        con.print(f"[red]… and {len(failed) - MAX_FAILED_ROWS} more failed steps (see --json or --csv)[/]")
    n_failed = len(failed)

    ok = [s for s in steps if s.status == "ok" and s.upper_bound is not None]
    summ = Table(title=f"Trajectory solve: [{colour}]{result.status}[/]", show_header=False,
                 title_justify="left")
    summ.add_column("field", style="bold")
    summ.add_column("value", justify="right", overflow="fold")
    summ.add_row("criterion", result.criterion)
    summ.add_row("accuracy ε", _f(result.accuracy))
    if steps:
        summ.add_row("T range", f"[{_f(steps[0].t0)}, {_f(steps[-1].t1)}]")
    summ.add_row(*_step_counts(steps, n_failed))
    if ok:
        gaps = [s.upper_bound - s.lower_bound for s in ok if s.lower_bound is not None]
        if gaps:
            summ.add_row("worst UB − LB", _f(max(gaps), 4))
        summ.add_row("largest UB (ok steps)", _f(max(s.upper_bound for s in ok), 10))
        tb = [s.upper_bound_tolerances for s in ok]
        if any(u is not None for u in tb):  # None: no finite bound over the box there
            summ.add_row("largest UB over the tolerance box",
                         "none finite" if None in tb else _f(max(tb), 10))
    summ.add_row("boxes evaluated", str(sum(s.boxes for s in steps)))
    dropped = sum(s.dropped_width for s in steps)
    if dropped:
        by: dict[str, float] = {}
        for s in steps:
            for k, v in (s.dropped_by or {}).items():
                by[k] = by.get(k, 0.0) + v
        names = ", ".join(f"{k} {v:.3g}" for k, v in by.items())
        summ.add_row("width dropped as undecided",
                     f"{dropped:.3g} rad" + (f" ({names})" if names else ""))
    _smooth_rows(summ, result, law)
    summ.add_row("time", f"{result.elapsed_s:.2f} s")
    if result.reason:
        summ.add_row("reason", Text(result.reason))
    con.print(summ)
    _print_law_failures(con, result)
    if result.comparisons:
        m = max(c.samples for c in result.comparisons)
        print_comparisons(con, result, title=f"Comparison laws — sampled, not certified ({m} samples)")
