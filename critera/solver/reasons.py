"""Why a pose or a trajectory step could not be certified, in words.

This module decides nothing: it puts into words an outcome's status and its verdict,
both decided by the closing rule (:mod:`critera.solver.bnb.closing`), and changes no
answer.  A reason claims only what was proved: "for every constant φ" only when every
φ-range of the step was ruled out by a constraint proved violated on it (status
``infeasible``) or at a dead time; otherwise it says what was ruled out, what stayed
undecided, and what point sampling saw (named as sampled).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from critera.intervals.fpstate import quiet
from critera.intervals.rounding import ulp_float
from critera.solver.bnb.closing import RESOLUTION_ULPS, Status, Verdict, verdict
from critera.solver.bnb.loop import MAX_CELLS_PER_STEP
from critera.solver.definedness import unbounded_reason


def span_words(problem, a: float, b: float) -> str:
    """``T in [a, b]``, with the CL lines it follows when the path is CL data."""
    where = f"T in [{a:.6g}, {b:.6g}]"
    tr = problem.trajectory
    table = tr.table if tr is not None else None
    lines = table.source_lines(a, b) if table is not None else None
    if lines is None:
        return where
    name = Path(table.source).name if table.source else "the CL file"
    at = f"line {lines[0]}" if lines[0] == lines[1] else f"lines {lines[0]}-{lines[1]}"
    return f"{name} {at}, {where}"


def _stop_words(o) -> str:
    """Why the search of a problem stopped with ranges open (empty if it did not)."""
    if o.stopped == "cells":
        return f"; the search stopped at the cap of {MAX_CELLS_PER_STEP} cells per step"
    if o.stopped == "iterations":
        return f"; the search stopped at its cap of {o.iterations} iterations"
    return ""


def _bracket_advice(solver, o) -> str:
    """What would let the step close: the accuracy the proved bracket closes to, and
    the constraints left undecided on dropped slivers (those that bind)."""
    width = o.best - o.lower
    advice = ""
    if math.isfinite(width) and width > 0:
        e = 10.0 ** (math.floor(math.log10(width)) - 2)
        need = math.ceil(width / e * (1 + 1e-9)) * e  # 3 digits, rounded up
        advice = (f"; the proved bracket is {width:.6g} wide: --accuracy {need:.6g} closes it "
                  "(or a smaller dt_min lets halving try shorter steps)")
    names = [c.name for c in solver.bounder.constraints]
    by = o.dropped_by if o.dropped_by is not None else ()
    binding = [n for n, w in zip(names, by) if w > 0]
    if binding:
        advice += (f"; {', '.join(binding)} stayed undecided near its limit on slivers "
                   f"({o.dropped:.3g} rad): that constraint binds")
    return advice


def failure_reason(solver, o, a: float, b: float, dead=()) -> str:
    """A sentence saying why no constant φ could be certified on ``[a, b]`` (the CL
    lines of the span named), with what to change where a bracket stayed open (the
    outcome's :func:`~critera.solver.bnb.closing.verdict` at the solve's accuracy)."""
    names = [c.name for c in solver.bounder.constraints]
    where = span_words(solver.problem, a, b)
    if dead:
        by = [t for t in dead if t in solver.dead_reason]
        if len(by) == len(dead):  # every φ violates one of these constraints there
            t = by[0]
            names_t = solver.dead_reason[t]
            if names_t == "criterion_max":
                return f"{where}: " + criterion_max_words(solver.problem, f"φ at T = {t:.6g}")
            what = ("every φ violates one of them" if " and " in names_t
                    else "violated for every φ")
            extra = sampled_example(solver.funcs, names_t, [t]) if " and " not in names_t else ""
            if "singularity" in names_t:
                from critera.builtin.constraints import singularity_hint, singularity_words

                extra = f" ({singularity_words(solver.problem)})" + singularity_hint(solver.funcs, [t])
            return (f"{where}: {names_t}: {what} at T = {t:.6g}"
                    f" (every φ with the legs within limits){extra}")
        legs = _workspace_legs(solver.funcs, a, b)
        t = next(t for t in dead if t not in solver.dead_reason)
        return (f"{where}: workspace: no φ keeps every leg within its limits at T = "
                f"{t:.6g}" + (f": {legs}" if legs else ""))
    if o.status == Status.NOT_CLOSED and o.best_range is not None:
        v = verdict(o, solver.eps)
        if v.below_resolution:
            return f"{where}: " + resolution_words(o.best, solver.eps)
        if v.closes_outside_slivers:
            how = ("not proved bounded below: it may be unbounded"
                   if not math.isfinite(o.lower) else f"only proved ≥ {o.lower:.6g} there")
            return (f"{where}: bounded except on slivers of total width {o.dropped:.3g} rad "
                    f"(narrower than width_min {solver.width_min:g} rad, undecided), where the "
                    f"criterion is {how}; outside them the bracket [{o.lower_outside:.6g}, "
                    f"{o.best:.6g}] closes to accuracy {solver.eps:g}, but better constant φ "
                    f"may hide on the slivers (dt_min reached)")
        return (f"{where}: the bracket [{o.lower:.6g}, {o.best:.6g}] did not close to accuracy "
                f"{solver.eps:g} (width_min {solver.width_min:g} rad, dt_min reached"
                f"{_stop_words(o)}){_bracket_advice(solver, o)}")
    return f"{where}: " + _infeasible_words(solver, o, a, b, names)


def criterion_max_words(problem, what: str, parts: str = "") -> str:
    """The reason of a step (or pose) where the hard limit on the criterion rules out
    every ``what`` the other constraints leave (``parts``: the share each constraint
    ruled out, when several did)."""
    share = f" (share of the φ-range ruled out by each constraint: {parts})" if parts else ""
    return (f"criterion above criterion_max {problem.criterion_max:g} for every feasible "
            f"{what}{share}: raise criterion_max, or change what sets the criterion (the "
            "load, the placement, the path)")


def _infeasible_words(solver, o, a: float, b: float, names) -> str:
    """Why no constant φ was certified on ``[a, b]``.  "For every constant φ" is said
    only when it was proved (status ``infeasible``: every φ-range was ruled out by a
    constraint proved violated on it, or the certified workspace arcs were empty);
    otherwise the words say what was ruled out and what stayed undecided."""
    total = float(o.violated.sum())
    shares = sorted(((w / total, n) for w, n in zip(o.violated, names) if w > 0), reverse=True)
    parts = ", ".join(f"{n} {100 * f:.3g}%" for f, n in shares)
    legs = _workspace_legs(solver.funcs, a, b)  # sampled: names the legs, proves nothing
    if o.status == Status.INFEASIBLE:
        if not shares or (len(shares) == 1 and shares[0][1] == "workspace"):
            return ("workspace: no constant φ keeps every leg within its limits"
                    + (f": {legs}" if legs else ""))
        if len(shares) == 1 and shares[0][1] == "singularity":
            from critera.builtin.constraints import singularity_hint, singularity_words

            return (f"singularity: {singularity_words(solver.problem)} for every "
                    f"constant φ with the legs within limits"
                    + singularity_hint(solver.funcs, np.linspace(a, b, 5)))
        if any(n == "criterion_max" for _, n in shares):
            return criterion_max_words(solver.problem, "constant φ", parts if len(shares) > 1 else "")
        if len(shares) == 1:
            return (f"{shares[0][1]}: violated for every constant φ with the legs within limits"
                    + sampled_example(solver.funcs, shares[0][1], np.linspace(a, b, 5)))
        return ("no constant φ is feasible on the whole span; share of the φ-range ruled out "
                f"by each constraint: {parts}")
    if o.dropped > 0:
        why = (f"the constraints stayed undecided on slivers narrower than width_min "
               f"{solver.width_min:g} rad ({o.dropped:.3g} rad in all)")
    else:
        why = "the search stopped before every φ-range was decided"
    if parts:
        why += f"; ruled out (proved) by each constraint: {parts} of the φ-range"
    if legs:
        why += f"; sampled: {legs}"
    if "singularity" in parts:
        from critera.builtin.constraints import singularity_hint

        why += singularity_hint(solver.funcs, np.linspace(a, b, 5))
    return f"no constant φ could be proved feasible: {why}"


def sampled_example(funcs, name: str, Ts, n_phi: int = 720) -> str:
    """``"; sampled at T = …, φ ≈ …°: <the constraint's explanation>"`` at a sampled pose
    where the legs are within limits and the constraint ``name`` fails (the pair of legs,
    the leg and the volume…); "" where none is found or the constraint is not a
    registered one.  Point samples: it names, it proves nothing."""
    (c,) = [c for c in funcs.constraints if c.name == name] or [None]
    if c is None or name in ("workspace", "singularity", "criterion_max"):
        return ""
    r = funcs.problem.robot
    phi = np.linspace(-np.pi, np.pi, n_phi, endpoint=False)
    P, T = np.meshgrid(phi, np.asarray(Ts, float))
    ctx = funcs.point_context(P.ravel(), T.ravel())
    with quiet():
        inside = np.all((ctx.rho >= r.cert_leg_min) & (ctx.rho <= r.cert_leg_max), axis=1)
        bad = np.flatnonzero(inside & ~np.asarray(c.point(ctx), bool))
    if bad.size == 0:
        return ""
    k = int(bad[bad.size // 2])
    at = f"φ ≈ {np.degrees(P.ravel()[k]):.4g}°"
    if funcs.path is not None:
        at = f"T = {T.ravel()[k]:.6g}, " + at
    words = c.explain(ctx, k)
    words = words[len(name) + 2:] if words.startswith(f"{name}: ") else words
    return f"; sampled at {at}: {words}"


def _workspace_legs(funcs, a: float, b: float, n_phi: int = 720, n_T: int = 5) -> str:
    """Which legs leave which limit (point samples, for the message): per T sample of
    the step the legs out of limits for every φ, or else the legs most often out."""
    r = funcs.problem.robot
    phi = np.linspace(-np.pi, np.pi, n_phi, endpoint=False)
    Ts = np.linspace(a, b, n_T)
    P, T = np.meshgrid(phi, Ts)
    rho = funcs.point_context(P.ravel(), T.ravel()).rho.reshape(n_T, n_phi, 6)
    low = rho < r.cert_leg_min
    high = rho > r.cert_leg_max
    parts = []
    for i in range(6):
        if high[:, :, i].all(axis=1).any():
            parts.append(f"leg {i + 1} > {r.limit_words(i, 'max')} for every φ")
        elif low[:, :, i].all(axis=1).any():
            parts.append(f"leg {i + 1} < {r.limit_words(i, 'min')} for every φ")
    if parts:
        return "; ".join(parts)
    out = (low | high).any(axis=0)  # (n_phi, 6): out of limits at some sampled T
    if not out.any():
        return ""
    counts = out.sum(axis=0)
    worst = np.argsort(-counts)[:2]
    bits = []
    for i in worst:
        if counts[i] == 0:
            continue
        lim = (r.limit_words(i, "max") if high[:, :, i].sum() >= low[:, :, i].sum()
               else r.limit_words(i, "min"))
        bits.append(f"leg {i + 1} crosses {lim} for {100 * counts[i] / n_phi:.0f}% of φ")
    return "the ranges where the legs are within limits move with T; " + ", ".join(bits)


# -- poses ------------------------------------------------------------------------------

def pose_reason(out, v: Verdict, names, funcs, eps: float, width_min: float) -> str | None:
    """Why a pose's outcome ``out`` is not ``ok``, in words (None when it is), from its
    verdict ``v`` (:func:`~critera.solver.bnb.closing.verdict` at accuracy ``eps``)."""
    if out.best_range is None:
        return no_feasible_reason(out, names, funcs.problem, width_min, funcs)
    if out.status != Status.NOT_CLOSED:
        return None
    lo_out = out.lower_outside
    if v.closes_outside_slivers:
        return _sliver_reason(out, names, eps, width_min)
    if v.slivers_unbounded:
        # the slivers alone leave the criterion unbounded below: say so, with the
        # bracket proved on the rest
        return (f"outside the dropped slivers the bracket [{lo_out:.6g}, {out.best:.6g}] did "
                f"not close to accuracy {eps:g} above width_min {width_min:g} rad; on slivers "
                f"narrower than width_min ({_sliver_places(out, names)}; {out.dropped:.3g} rad "
                "in all) the criterion is not proved bounded below: it may be unbounded or "
                "undefined there")
    if v.below_resolution:
        return resolution_words(out.best, eps)
    reason = (f"the bracket [{out.lower:.6g}, {out.best:.6g}] did not close to accuracy "
              f"{eps:g} above width_min {width_min:g} rad")
    if not math.isfinite(out.lower):
        reason = ("no lower bound was proved: the search stopped (iteration or box limit) "
                  "or every box that was not discarded was an undecided sliver")
        if out.unbounded_range is not None:
            a, b = out.unbounded_range
            with quiet():
                c = float(np.asarray(funcs.criterion_point(
                    funcs.point_context(0.5 * (a + b))), float).ravel()[0])
            reason = unbounded_reason(a, b, c)
    if "criterion_domain" in names and (out.slivers or {}).get(names.index("criterion_domain")):
        a, b = out.slivers[names.index("criterion_domain")]
        reason += (f"; where the criterion is defined was undecided on slivers narrower than "
                   f"width_min near φ ≈ {math.degrees(0.5 * (a + b)):.6g}° (dropped, "
                   f"{out.dropped:.3g} rad in all): the criterion may be unbounded or "
                   "undefined there")
    return reason


def no_feasible_reason(out, names: list[str], problem, width_min: float, funcs=None) -> str:
    """Why no φ was proved feasible at a pose: the share of the φ-range each
    constraint ruled out (with ``funcs``, a singularity threshold suggested from a
    point sampling)."""
    from critera.builtin.constraints import singularity_hint, singularity_words

    hint = singularity_hint(funcs) if funcs is not None and "singularity" in names else ""
    total = float(out.violated.sum())
    if out.status == Status.INFEASIBLE and total > 0:
        shares = [(w / total, n) for w, n in zip(out.violated, names) if w > 0]
        if any(n == "criterion_max" for _, n in shares):
            parts = ", ".join(f"{n} {100 * f:.3g}%" for f, n in sorted(shares, reverse=True))
            return criterion_max_words(problem, "φ", parts if len(shares) > 1 else "")
        if len(shares) == 1:
            name = shares[0][1]
            if name == "singularity":
                return (f"singularity: {singularity_words(problem)} for every φ "
                        f"with the legs within limits" + hint)
            return (f"{name}: violated for every φ with the legs within limits"
                    + (sampled_example(funcs, name, [0.0]) if funcs is not None else ""))
        parts = ", ".join(f"{n} {100 * f:.3g}%" for f, n in sorted(shares, reverse=True))
        return (f"no φ is feasible; share of the workspace φ-range ruled out by each constraint: "
                f"{parts}" + (hint if "singularity" in parts else ""))
    dropped_by = out.dropped_by if out.dropped_by is not None else np.zeros(len(names))
    stuck = [n for n, w in zip(names, dropped_by) if w > 0]
    why = (f"{', '.join(stuck)} stayed undecided on slivers narrower than width_min "
           f"{width_min:g} rad (total {out.dropped:.3g} rad)") if stuck else \
        "the search stopped before every box was decided"
    return f"no φ could be proved feasible: {why}" + (hint if "singularity" in stuck else "")


def resolution_words(value: float, eps: float) -> str:
    """Why a bracket at ``value`` cannot close to ``eps``, in words."""
    return (f"accuracy {eps:g} is below the floating-point resolution of the criterion's "
            f"values (one ulp of {abs(value):.3g} is {ulp_float(abs(value)):.3g}): it cannot be "
            f"certified in double precision; use an accuracy of at least "
            f"{RESOLUTION_ULPS * ulp_float(abs(value)):.3g}, or scale the criterion")


def _sliver_places(out, names: list[str]) -> str:
    """Where the slivers were dropped, per constraint left undecided on them (the
    criterion's domain first: that is where a criterion may be unbounded)."""
    items = sorted((out.slivers or {}).items(), key=lambda kv: names[kv[0]] != "criterion_domain")
    return ", ".join(f"{names[i]} undecided near φ ≈ {math.degrees(0.5 * (a + b)):.6g}°"
                     for i, (a, b) in items)


def _sliver_reason(out, names: list[str], eps: float, width_min: float) -> str:
    """Why a bracket that closes outside the slivers is not a certificate, in words."""
    near = _sliver_places(out, names)
    if math.isfinite(out.sliver_lower):
        how = (f"the criterion is only proved ≥ {out.sliver_lower:.6g} there, below the "
               f"lower bound {out.lower_outside:.6g} of the rest")
    else:
        how = "the criterion is not proved bounded below there: it may be unbounded"
    return (f"bounded except on slivers of total width {out.dropped:.3g} rad (narrower "
            f"than width_min {width_min:g} rad: {near}): {how}; outside them the "
            f"bracket [{out.lower_outside:.6g}, {out.best:.6g}] closes to "
            f"accuracy {eps:g}, but values below it may hide on the slivers")
