"""The steps of a chunk of path, certified with halving (the trajectory method).

Every nominal step is one problem of the batch branch-and-bound
(:func:`critera.solver.bnb.solve_problems`); a step that cannot be closed (no
constant φ proved feasible, or the bracket stays open) is halved and solved again in
the next round, down to ``dt_min``.  A piece that contains a *dead time* (every φ
proved to violate a constraint there) fails without a solve.  Failed pieces of one
nominal step are reported together, with the reason of their span.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from typing import NamedTuple

import numpy as np

from critera.intervals.fpstate import quietly
from critera.solver.bnb.closing import (Next, Outcome, Status, dead_outcome, merge_failed,
                                        settle, steps_status)
from critera.solver.bnb.problems import solve_problems
from critera.solver.bounding import CellBounder
from critera.solver.dead_times import constraint_dead_times
from critera.solver.events import TrajectoryProgress
from critera.solver.limits import check_environment_or_raise
from critera.solver.reasons import failure_reason
from critera.solver.result import TrajectoryStep

TIME_SAMPLES = 5  # the time samples of a piece (ends included), as its ranges'


class Piece(NamedTuple):
    """A piece of path in the queue of the halving rounds."""

    t0: float
    t1: float
    seeds: list  # candidate φ (the parent's certified φ)
    #: times at which no φ keeps the legs within limits, known from the parent: a
    #: piece holding one fails without a solve
    dead: tuple

    def holds(self, t: float) -> bool:
        return self.t0 <= t <= self.t1

    @property
    def known_dead(self) -> tuple:
        """The known dead times inside the piece."""
        return tuple(t for t in self.dead if self.holds(t))


@dataclass
class StepSolve:
    """What the rounds of one chunk share (and the failure reasons read)."""

    funcs: object
    eps: float
    width_min: float
    bounder: CellBounder
    progress: object = None
    limits: object = None
    #: dead times found: time -> the constraints (names) that rule every φ out there
    dead_reason: dict = field(default_factory=dict)
    #: the width of T finished (pieces certified, or failed at dt_min), of ``span``
    done_width: float = 0.0
    span: float = 0.0
    steps_failed: int = 0
    steps_total: int = 0  # the chunk's nominal steps (halving does not change it)
    round: int = 0
    t_start: float = field(default_factory=time.perf_counter)
    widths: np.ndarray | None = None  # the widths of the pieces of the current round

    @property
    def problem(self):
        return self.funcs.problem

    def solve_round(self, t0, t1, seeds) -> list[Outcome]:
        """Solve the pieces ``[t0[j], t1[j]]`` together (one batch)."""
        self.widths = np.asarray(t1, float) - np.asarray(t0, float)
        return solve_problems(self.funcs, self.eps, self.width_min, t0, t1, seeds=seeds,
                              bounder=self.bounder, limits=self.limits,
                              on_iteration=self._on_iteration if self.progress else None,
                              check_domain=self.round <= 1)[0]

    def steps_done(self, extra: float = 0.0) -> float:
        """The nominal steps' worth of T finished (``extra``: more width finished)."""
        if self.span <= 0:
            return 0.0
        return self.steps_total * min(1.0, (self.done_width + extra) / self.span)

    def _on_iteration(self, it, F, closing) -> None:
        """A progress event: the pieces of this round already closed count as done
        (their width of T); those that will be halved count once their halves are."""
        live = np.zeros(closing.n, bool)
        if F.n_ranges:
            live[F.r_step[~F.r_point]] = True
        closed = ~live & closing.closes(closing.best, np.minimum(closing.lower,
                                                                  closing.sliver_lower))
        self.progress(TrajectoryProgress(
            self.steps_done(float(self.widths[closed].sum())), self.steps_total,
            self.steps_failed,
            int(np.sum(~F.r_point)) if F.n_ranges else 0, F.n_cells,
            self.bounder.evaluated, self.round, time.perf_counter() - self.t_start))


@quietly  # one errstate for the chunk, not one per interval operation
def solve_chunk(funcs, accuracy: float, seed: int, width_min, t0, t1, progress=None,
                limits=None) -> list[TrajectoryStep]:
    """Certify the nominal steps ``[t0[j], t1[j]]`` (one chunk) with halving; returns
    their steps (failed pieces of a step merged, reasons written), sorted.  ``limits``
    (:class:`critera.solver.limits.Limits`) may stop the work by raising
    :class:`~critera.solver.limits.LimitReached`."""
    check_environment_or_raise()
    tr = funcs.problem.trajectory
    width_min = funcs.problem.width_min if width_min is None else width_min
    ctx = StepSolve(funcs, float(accuracy), width_min, CellBounder(funcs), progress, limits)
    funcs.clear_time_cache()  # per-time data of the previous chunk: memory stays flat
    ctx.steps_total = len(t0)
    ctx.span = float(np.sum(np.asarray(t1, float) - np.asarray(t0, float)))
    # the steps settled, each with the outcome of a failed one (its reason is written once
    # the failed pieces of a nominal step are merged), None for a certified one
    finished: list[tuple[TrajectoryStep, Outcome | None]] = []
    queue = [Piece(float(a), float(b), [], ()) for a, b in zip(t0, t1)]
    while queue:
        ctx.round += 1
        pairs = _solve_queue(ctx, queue)
        _find_dead_times(ctx, pairs, tr.dt_min)
        queue = []
        for q, o in pairs:
            queue += _settle(ctx, q, o, tr.dt_min, finished)
    finished.sort(key=lambda pair: pair[0].t0)
    steps = _merge_failed(ctx, finished, tr.T0, tr.dt)
    _sampled_values(funcs, steps)
    return steps


def _solve_queue(ctx, queue):
    """``[(piece, outcome)]``: the pieces solved in one batch; those holding a known
    dead time fail at once (:func:`~critera.solver.bnb.closing.dead_outcome`)."""
    k = len(ctx.bounder.constraints)
    todo = [q for q in queue if not q.known_dead]
    known = [q for q in queue if q.known_dead]
    outcomes = ctx.solve_round(np.array([q.t0 for q in todo]), np.array([q.t1 for q in todo]),
                               [q.seeds for q in todo]) if todo else []
    return list(zip(todo, outcomes)) + [(q, dead_outcome(k, q.known_dead)) for q in known]


def _find_dead_times(ctx, pairs, dt_min) -> None:
    """Failed pieces to be halved with no dead time yet: test their time samples; a
    piece dead at all its samples is probably dead throughout, so the middles of the
    pieces its halving would end with are tested too (each of them, and so every piece
    between, then fails without a solve)."""
    probe = [i for i, (q, o) in enumerate(pairs) if o.status != Status.OK and not o.dead_times
             and _can_halve(q, dt_min)]
    if not probe:
        return
    samples = np.stack([_sample_times(pairs[i][0].t0, pairs[i][0].t1) for i in probe])
    found = constraint_dead_times(ctx.funcs, ctx.bounder, samples.ravel())
    dense = [i for i, row in zip(probe, samples) if all(float(t) in found for t in row)]
    if dense:
        found.update(constraint_dead_times(ctx.funcs, ctx.bounder, np.concatenate(
            [_finest_middles(pairs[i][0].t0, pairs[i][0].t1, dt_min) for i in dense])))
    ctx.dead_reason.update(found)
    if found:
        known_t = np.array(sorted(found))
        for i in probe:
            q, o = pairs[i]
            hit = known_t[(known_t >= q.t0) & (known_t <= q.t1)]
            if hit.size:
                pairs[i] = (q, replace(o, dead_times=tuple(float(t) for t in hit)))


def _can_halve(q: Piece, dt_min: float) -> bool:
    """The halves of ``q`` are not narrower than ``dt_min``."""
    return 0.5 * (q.t1 - q.t0) >= dt_min * (1 - 1e-9)


def _settle(ctx, q, o, dt_min, finished) -> list:
    """A piece the closing rule certifies joins ``finished``; one it halves returns its
    halves (to queue); one it fails joins ``finished`` as failed
    (:func:`~critera.solver.bnb.closing.settle`)."""
    a, b = q.t0, q.t1
    verdict = settle(o, ctx.eps, _can_halve(q, dt_min))
    if verdict is Next.CERTIFIED:
        lo, hi = o.best_range
        by = None
        if o.dropped_by is not None and o.dropped > 0:
            by = {c.name: float(w) for c, w in zip(ctx.bounder.constraints, o.dropped_by) if w > 0}
        finished.append((TrajectoryStep(
            t0=a, t1=b, phi=0.5 * (lo + hi), phi_range=(lo, hi), lower_bound=o.lower,
            upper_bound=o.best, status=Status.OK, reason=None, boxes=o.boxes,
            dropped_width=o.dropped, value=None, optimal_range=o.optimal_range,
            feasible_range=o.feasible_range, feasible_upper=o.feasible_upper,
            dropped_by=by), None))
        ctx.done_width += b - a
        return []
    if verdict is Next.HALVED:
        m = a + 0.5 * (b - a)
        seed_phi = [] if o.best_range is None else [0.5 * (o.best_range[0] + o.best_range[1])]
        dead = tuple(sorted(set(q.dead) | set(o.dead_times)))
        return [Piece(a, m, seed_phi, dead), Piece(m, b, seed_phi, dead)]
    step = TrajectoryStep(t0=a, t1=b, phi=None, phi_range=None, lower_bound=None,
                          upper_bound=None, status=Status.FAILED, reason=None, boxes=o.boxes,
                          dropped_width=o.dropped)
    finished.append((step, o))  # the reason is written once failed pieces are merged
    ctx.done_width += b - a
    ctx.steps_failed += 1
    return []


def _sample_times(a: float, b: float) -> np.ndarray:
    """The TIME_SAMPLES times of a piece ``[a, b]`` (ends included, as its time samples)."""
    ts = a + (b - a) * np.arange(TIME_SAMPLES) / (TIME_SAMPLES - 1)
    ts[-1] = b
    return ts


def _finest_middles(a: float, b: float, dt_min: float) -> np.ndarray:
    """The middles of the pieces that halving ``[a, b]`` down to ``dt_min`` ends with."""
    levels = 0
    while (b - a) / 2 ** (levels + 1) >= dt_min * (1 - 1e-9):
        levels += 1
    m = 2 ** levels
    return a + (b - a) * (np.arange(m) + 0.5) / m


def _merge_failed(ctx, pairs, T0, dt) -> list[TrajectoryStep]:
    """The steps of ``pairs`` (``(step, outcome of a failed one or None)``, in order), with
    adjacent failed pieces of one nominal step made one failed step (a step is halved
    only to rescue the parts where a constant φ exists; the parts that fail are reported
    together), each with the reason of its span."""
    out: list[list] = []  # [step, outcome]
    for s, so in pairs:
        prev, po = out[-1] if out else (None, None)
        same = prev is not None and math.floor((prev.t0 - T0) / dt + 1e-9) == \
            math.floor((s.t0 - T0) / dt + 1e-9)
        if same and prev.status == Status.FAILED and s.status == Status.FAILED \
                and prev.t1 == s.t0:
            merged = TrajectoryStep(t0=prev.t0, t1=s.t1, phi=None, phi_range=None,
                                    lower_bound=None, upper_bound=None, status=Status.FAILED,
                                    reason=None, boxes=prev.boxes + s.boxes,
                                    dropped_width=prev.dropped_width + s.dropped_width)
            out[-1] = [merged, merge_failed(po, so)]
        else:
            out.append([s, so])
    for s, o in out:
        if s.status == Status.FAILED:
            s.reason = failure_reason(ctx, o, s.t0, s.t1, o.dead_times)
    return [s for s, _ in out]


def _sampled_values(funcs, steps, n=9):
    """Each ok step's ``value``: the sampled worst criterion at its φ (uncertified)."""
    ok = [s for s in steps if s.status == Status.OK]
    if not ok:
        return
    t0 = np.array([s.t0 for s in ok])
    t1 = np.array([s.t1 for s in ok])
    phi = np.array([s.phi for s in ok])
    T = t0[:, None] + (t1 - t0)[:, None] * np.linspace(0, 1, n)[None, :]
    ctx = funcs.point_context(np.broadcast_to(phi[:, None], T.shape).ravel(), T.ravel())
    c = funcs.criterion_point(ctx).reshape(T.shape).max(axis=1)
    for s, v in zip(ok, c):
        s.value = float(v)


def step_grid(T0: float, T1: float, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """The steps ``[t0, t1]`` of width ``dt`` tiling ``[T0, T1]`` (the last may be
    shorter; a last piece shorter than a millionth of dt is merged)."""
    n = max(1, math.ceil((T1 - T0) / dt - 1e-6))
    edges = T0 + dt * np.arange(n + 1)
    edges[-1] = T1
    return edges[:-1].copy(), edges[1:].copy()


def summarise(steps) -> tuple[str, str | None]:
    """``(status, reason)`` of a list of steps: ``ok`` (every step certified),
    ``partial`` (some failed) or ``infeasible`` (all failed)."""
    n_failed = sum(s.status != Status.OK for s in steps)
    status = steps_status(n_failed, len(steps))
    if status == Status.OK:
        return status, None
    spans = _failed_spans(steps)
    reason = (f"{n_failed} of {len(steps)} steps failed (T in "
              + ", ".join(f"[{a:.6g}, {b:.6g}]" for a, b in spans[:20])
              + (", …" if len(spans) > 20 else "") + ")")
    return status, reason


def _failed_spans(steps):
    spans = []
    for s in steps:
        if s.status == Status.OK:
            continue
        if spans and spans[-1][1] == s.t0:
            spans[-1][1] = s.t1
        else:
            spans.append([s.t0, s.t1])
    return spans
