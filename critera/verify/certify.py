"""Certifying segments by bisection of the segment parameter.

:func:`certify_segments` takes ``m`` segments ``q0[i] → q1[i]`` (the controller's
coordinates, :mod:`critera.verify.segments`) and decides, for each, whether every
enabled constraint of the problem (the workspace: every leg within ``[leg_min,
leg_max]``; the singularity threshold; the criterion's domain; a plugin's) holds at
every pose ``q0 + s(q1 − q0)``, ``s ∈ [0, 1]``:

- the boxes of ``s`` start as ``[0, 1]`` (a segment flagged ``point`` is the single
  pose ``s = 1``); each round evaluates every open box of every segment at once
  (:func:`~critera.verify.segments.segment_context` and the constraints' ``classify``),
  a constraint proved on a box is inherited by its halves; without a criterion a box
  is first classified on the direct enclosures alone and only where that proves less
  than every constraint on the full forms (:func:`_classify_tiered`: the same states);
- a box on which a constraint is proved **violated** makes the segment ``violated``
  (the box is where it is proved; boxes further along the segment are dropped, those
  before it go on, so the first proved box is reported); a box on which every
  constraint is proved is ``ok``; any other box is halved, down to a width of
  :data:`MIN_WIDTH` or :data:`MAX_BOXES` open boxes per segment, where the segment is
  ``undecided`` (the box where the violation cannot be excluded is kept);
- with a criterion (``criterion=True``), a box proved feasible is also halved while
  its certified upper bound exceeds the largest certified lower bound found on the
  segment by more than the accuracy (the lower bound of a box's enclosure bounds every
  value on the box from below, hence the maximum): on a segment proved ``ok``,
  ``upper`` is a certified bound of the criterion over the whole segment and ``lower``
  a certified lower bound of its maximum;
- where the robot has tolerances or the problem a tracking error, each constraint reads
  the enclosures over every robot within the tolerances and every pose within the
  tracking box of every pose of the box (``ctx.actual``,
  :mod:`critera.kinematics.tolerance_box`), and ``upper`` bounds the criterion over them
  too; the boxes are halved on the nominal robot's bracket (``lower`` is that robot's),
  then the bound over the boxes of each segment proved ``ok`` is refined for
  :data:`REFINE_ROUNDS` rounds, the box that carries it cut in two each round
  (:func:`_refined_upper`, the machinery of solve's ``upper_bound_tolerances``); a
  segment that halving cannot decide (the nominal robot proved feasible on its undecided
  boxes, the midpoint of one not proved over the boxes as a thin box) is left undecided
  before its boxes crowd (:func:`_hopeless`);

Nothing is claimed from a point value: every verdict and bound comes from the interval
enclosures (outward rounded), so ``ok`` is a proof, ``violated`` is a proof, and
``undecided`` claims nothing.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from critera.intervals import compare
from critera.plugin.specs import classify_in_order
from critera.verify.segments import segment_context

#: the narrowest box of s that is halved again
MIN_WIDTH = 2.0 ** -40
#: open boxes per segment beyond which the segment is left undecided
MAX_BOXES = 512
#: boxes evaluated in one batch
BATCH = 16384
#: under tolerances, rounds of refinement of each segment's bound over the boxes
REFINE_ROUNDS = 4
#: under tolerances, open boxes of a segment from which its undecided boxes are tested for
#: a hopeless midpoint (:func:`_hopeless`)
HOPELESS_FROM = 32

OK, VIOLATED, UNDECIDED = 1, -1, 0
#: the constraint index of a segment left undecided by too many open boxes / by the deadline
CROWDED, TIMED_OUT = -1, -2


@dataclass
class SegmentResults:
    """Per segment (arrays of length m): ``status`` (1 ok, −1 violated, 0 undecided);
    where ``violated`` / ``undecided``: the box ``[s_lo, s_hi]`` and the index of the
    constraint (into ``names``) proved violated / not proved there; with a criterion,
    ``upper`` (certified upper bound over the segment, where ok) and ``lower``
    (certified lower bound of its maximum); ``boxes`` the boxes evaluated."""

    status: np.ndarray
    s_lo: np.ndarray
    s_hi: np.ndarray
    constraint: np.ndarray
    upper: np.ndarray
    lower: np.ndarray
    names: list
    boxes: int


def _classify_all(funcs, ctx, known):
    """(k, nc) int8 states of the enabled constraints on the boxes (``known``: (k, nc)
    bool, proved on a parent: not evaluated again)."""
    out = np.full(known.shape, compare.TRUE, np.int8)
    return classify_in_order(funcs.constraints, ctx, out, ~known)


def _classify_tiered(funcs, q0, q1, seg, lo, hi, known, arcs):
    """The states of :func:`_classify_all` on the boxes (``seg``, ``lo``, ``hi``) with the
    forms of :func:`~critera.verify.segments.segment_context`, the same states: first
    with the direct enclosures alone (``centred=False``: no derivatives, about a third of
    the forms' cost), where every constraint is proved on a box — the centred forms,
    intersected with the direct ones, are inside them and prove it too, so the full
    evaluation would give every constraint proved as well; then the full forms on the
    other boxes, whose states are taken from that evaluation alone."""
    sub = None if arcs is None else arcs[seg]
    ctx = segment_context(funcs, q0[seg], q1[seg], lo, hi, arcs=sub, centred=False)
    st = _classify_all(funcs, ctx, known)
    rest = np.flatnonzero(~np.all(st == compare.TRUE, axis=1))
    if rest.size:
        ctx = segment_context(funcs, q0[seg[rest]], q1[seg[rest]], lo[rest], hi[rest],
                              arcs=None if sub is None else sub[rest])
        st[rest] = _classify_all(funcs, ctx, known[rest])
    return st


def _evaluate(funcs, q0, q1, seg, lo, hi, known, criterion, tol=(0.0, 0.0), arcs=None):
    """States (k, nc), the criterion's certified upper and lower bounds on the boxes for
    the nominal robot at the commanded poses, and its upper bound for every robot within
    the tolerances at every pose within the tracking box (``ctx.actual``; the nominal one
    itself, the same array, where neither is given), (k,) each (−inf without a criterion
    or off the boxes proved feasible).  The lower bound is the nominal robot's: a value
    that robot reaches, so a lower bound of the maximum over the boxes as well."""
    k = seg.size
    states = np.empty((k, known.shape[1]), np.int8)
    upper = np.full(k, -np.inf)
    lower = np.full(k, -np.inf)
    robust = upper if funcs.geometry_box is None else np.full(k, -np.inf)
    for a in range(0, k, BATCH):
        b = min(k, a + BATCH)
        sl = slice(a, b)
        if criterion:
            ctx = segment_context(funcs, q0[seg[sl]], q1[seg[sl]], lo[sl], hi[sl],
                                  arcs=None if arcs is None else arcs[seg[sl]])
            st = _classify_all(funcs, ctx, known[sl])
        else:
            st = _classify_tiered(funcs, q0, q1, seg[sl], lo[sl], hi[sl], known[sl], arcs)
        states[sl] = st
        if criterion:
            feasible = np.all(st == compare.TRUE, axis=1)
            if feasible.any():
                # every pose of a box has C >= the enclosure's lower bound: so does the max
                c = funcs.criterion_interval(ctx)
                c_lo, c_hi = np.asarray(c.lo, float), np.asarray(c.hi, float)
                bad = np.isnan(c_lo) | np.isnan(c_hi)  # an undefined enclosure bounds nothing
                c_lo, c_hi = np.where(bad, -np.inf, c_lo), np.where(bad, np.inf, c_hi)
                upper[sl] = np.where(feasible, c_hi, -np.inf)
                lower[sl] = np.where(feasible, c_lo, -np.inf)
                if robust is not upper:  # over the tolerance and tracking boxes
                    robust[sl] = np.where(feasible, _upper_over_boxes(funcs, ctx), -np.inf)
                # where the box's own bracket is too wide, the midpoint (a pose of the
                # segment) gives a better lower bound of the maximum
                wide = feasible & ~(c_hi - c_lo <= tol[0] + tol[1] * np.abs(c_lo))
                idx = np.flatnonzero(wide) + a
                if idx.size:
                    mid = 0.5 * lo[idx] + 0.5 * hi[idx]
                    cm = funcs.criterion_interval(segment_context(
                        funcs, q0[seg[idx]], q1[seg[idx]], mid, mid,
                        arcs=None if arcs is None else arcs[seg[idx]]))
                    m_lo = np.asarray(cm.lo, float)
                    lower[idx] = np.maximum(lower[idx], np.where(np.isnan(m_lo), -np.inf, m_lo))
    return states, upper, lower, robust


def _upper_over_boxes(funcs, ctx):
    """The criterion's upper bound on each box of ``ctx`` for every robot within the
    tolerances at every pose within the tracking box (+inf where undefined)."""
    hi = np.asarray(funcs.criterion_interval(ctx, actual=True).hi, float)
    return np.where(np.isnan(hi), np.inf, hi)


def _close_enough(criterion: bool, up, low, accuracy: float, relative: float):
    """Per box: True where its criterion bound ``up`` is within ``accuracy +
    relative·|low|`` of its segment's lower bound ``low`` (always, without a criterion).
    A segment without a finite lower bound yet has an infinite relative tolerance: −inf +
    inf is nan, which settles no box."""
    if not criterion:
        return True
    tol = accuracy + (relative * np.abs(low) if relative else 0.0)
    with np.errstate(invalid="ignore"):
        return up <= low + tol


def _keep_bound(mask, upper, refine_boxes, seg, lo, hi, up_box) -> None:
    """The boxes ``mask`` are done: their bounds ``up_box`` raise their segments' ``upper``
    (in place), and they join ``refine_boxes`` (when it is a list)."""
    np.maximum.at(upper, seg[mask], up_box[mask])
    if refine_boxes is not None:
        refine_boxes.append((seg[mask], lo[mask], hi[mask], up_box[mask]))


def certify_segments(funcs, q0, q1, point=None, criterion: bool = False,
                     accuracy: float = 0.0, relative: float = 0.0, arcs=None,
                     deadline: float | None = None, first_box: bool = True) -> SegmentResults:
    """Decide every segment ``q0[i] → q1[i]`` (float arrays (m, 6)); ``point[i]``: only
    the pose ``q1[i]`` (see the module for the procedure and what is proved).  The
    criterion's bound on a segment is refined until it is within ``accuracy +
    relative·|lower|`` of the segment's certified lower bound (a stopping rule only).
    ``arcs`` (float (m, 6), nan rows for lines): the segments that are XY arcs.
    ``deadline`` (a :func:`time.monotonic` time): past it, the segments still open are
    left ``undecided`` with the constraint index :data:`TIMED_OUT`.  ``first_box`` False:
    a segment stops at its first box proved violated (the verdict is the same; the box
    reported is one where it is proved, not the first along s)."""
    q0 = np.asarray(q0, float)
    q1 = np.asarray(q1, float)
    m = q0.shape[0]
    nc = len(funcs.constraints)
    point = np.zeros(m, bool) if point is None else np.asarray(point, bool)
    status = np.full(m, OK, np.int8)
    v_lo = np.full(m, np.inf)
    v_hi = np.full(m, np.inf)
    v_c = np.full(m, -1)
    u_lo = np.full(m, np.nan)
    u_hi = np.full(m, np.nan)
    u_c = np.full(m, -1)
    upper = np.full(m, -np.inf)
    lower = np.full(m, -np.inf)
    seg = np.arange(m)
    lo = np.where(point, 1.0, 0.0)
    hi = np.ones(m)
    known = np.zeros((m, nc), bool)
    evaluated = 0
    # under tolerances, the settled boxes, whose bound over the boxes is refined after
    refine_boxes = [] if criterion and funcs.geometry_box is not None else None
    give_up = funcs.geometry_box is not None
    while seg.size:
        if deadline is not None and time.monotonic() > deadline:
            # every open segment not proved violated: undecided, for lack of time
            open_ = np.unique(seg)
            _leave_undecided(open_[~np.isfinite(v_lo[open_])], seg, lo, hi, u_lo, u_hi, u_c,
                             TIMED_OUT)
            break
        evaluated += seg.size
        states, up, low, up_box = _evaluate(funcs, q0, q1, seg, lo, hi, known, criterion,
                                            (accuracy, relative), arcs)
        np.maximum.at(lower, seg, low)
        bad = _record_violations(states, seg, lo, hi, v_lo, v_hi, v_c)
        proved = np.all(states == compare.TRUE, axis=1)
        known = known | (states == compare.TRUE)
        # a feasible box is done unless its criterion bound is still too far above (the
        # nominal robot's: the spread over the tolerance box does not shrink with the box);
        # the bound kept is the one over the tolerance and tracking boxes
        settle = proved & _close_enough(criterion, up, lower[seg], accuracy, relative)
        _keep_bound(settle, upper, refine_boxes, seg, lo, hi, up_box)
        split = (~bad) & (~settle)
        width = hi - lo
        too_thin = split & ((width <= MIN_WIDTH) | (lo == hi))
        # a feasible box too thin to halve keeps its bound; an undecided one leaves the
        # segment undecided there
        _keep_bound(too_thin & proved, upper, refine_boxes, seg, lo, hi, up_box)
        stuck = too_thin & ~proved
        _mark_undecided(stuck, seg, lo, hi, states, u_lo, u_hi, u_c)
        split &= ~too_thin
        if give_up:
            split &= ~_hopeless(funcs, q0, q1, arcs, split, proved, seg, lo, hi, known,
                                u_lo, u_hi, u_c)
        # boxes after a proved violation are not needed (none, without first_box)
        split &= (lo < v_lo[seg]) if first_box else ~np.isfinite(v_lo[seg])
        seg, lo, hi, known = _halve(seg[split], lo[split], hi[split], known[split])
        crowded = np.bincount(seg, minlength=m) > MAX_BOXES
        if crowded.any():
            drop = crowded[seg]
            _leave_undecided(np.flatnonzero(crowded), seg, lo, hi, u_lo, u_hi, u_c, CROWDED)
            seg, lo, hi, known = seg[~drop], lo[~drop], hi[~drop], known[~drop]
    status[np.isfinite(u_lo)] = UNDECIDED
    status[np.isfinite(v_lo)] = VIOLATED
    if refine_boxes and (deadline is None or time.monotonic() <= deadline):
        upper = _refined_upper(funcs, q0, q1, arcs, refine_boxes, status == OK, upper)
    s_lo = np.where(status == VIOLATED, v_lo, u_lo)
    s_hi = np.where(status == VIOLATED, v_hi, u_hi)
    which = np.where(status == VIOLATED, v_c, u_c)
    upper = np.where(status == OK, upper, np.nan) if criterion else np.full(m, np.nan)
    lower = np.where(status == OK, lower, np.nan) if criterion else np.full(m, np.nan)
    return SegmentResults(status, s_lo, s_hi, which, upper, lower,
                          [c.name for c in funcs.constraints], evaluated)


def _refined_upper(funcs, q0, q1, arcs, boxes, ok, upper):
    """The criterion's bound over the tolerance and tracking boxes on each segment with
    ``ok`` (bool (m,)), refined: its settled boxes of s (``boxes``: ``(seg, lo, hi, bound)``
    arrays per round, covering the segment) are cut for :data:`REFINE_ROUNDS` rounds where
    they carry the segment's largest bound
    (:func:`critera.postsolve.tolerance_bounds._bounds`, one box per segment and round).
    Guarantee: each segment's value is the least of ``upper`` and the largest bound over
    boxes that cover it, each an upper bound of the criterion for every robot within the
    tolerances at every pose within the tracking box of every pose of the segment: so
    certified, and never above ``upper``.  The other segments keep ``upper``."""
    from critera.intervals.fpstate import quiet
    from critera.postsolve.tolerance_bounds import _bounds

    seg, lo, hi, bound = (np.concatenate(a) for a in zip(*boxes))
    keep = ok[seg]
    if not keep.any():
        return upper
    seg, lo, hi, bound = seg[keep], lo[keep], hi[keep], bound[keep]
    first = [bound]  # the bounds of the first boxes are known: not evaluated again

    def over_boxes(funcs, lo, hi, at, _at):
        if first:
            return first.pop()
        idx = at.astype(int)
        out = np.empty(lo.size)
        for a in range(0, lo.size, BATCH):
            sl = slice(a, min(lo.size, a + BATCH))
            with quiet():
                ctx = segment_context(funcs, q0[idx[sl]], q1[idx[sl]], lo[sl], hi[sl],
                                      arcs=None if arcs is None else arcs[idx[sl]])
                out[sl] = _upper_over_boxes(funcs, ctx)
        return out

    # the segment's index rides along as a thin coordinate (never cut); cut while above −inf
    at = seg.astype(float)
    floor = np.full(ok.size, -np.inf)
    best = _bounds(funcs, [lo.copy(), hi.copy(), at, at.copy(), seg], floor, ok.size,
                   over_boxes, rounds=REFINE_ROUNDS)
    refined = np.array([np.inf if b is None else b for b in best], float)
    return np.where(ok, np.minimum(upper, refined), upper)


def _hopeless(funcs, q0, q1, arcs, split, proved, seg, lo, hi, known, u_lo, u_hi, u_c):
    """Under tolerances, the boxes (bool (k,)) of the segments that halving cannot decide,
    among those with more than :data:`HOPELESS_FROM` open boxes (``split``): a segment
    whose every undecided box has the nominal robot proved feasible on the whole box (so
    no part of the segment can be proved violated: the enclosures over the tolerance and
    tracking boxes contain the nominal robot's values; a box ``proved`` for every robot
    cannot be either), and one of them a midpoint that, as a thin box, is not proved for
    every robot within the tolerances (so a box holding it, as every halving keeps one, is
    not expected to be proved either: the rule of solve's turn sweeps) is given up: it is
    recorded undecided at that box with the constraint not proved at its midpoint, and all
    its boxes are dropped.  Giving up never claims anything: the segment could at worst
    have been proved ``ok`` by halving further (the enclosures are not monotone in the box
    for the centred forms), and the tests find no such case."""
    out = np.zeros(seg.size, bool)
    m = u_lo.size
    busy = np.bincount(seg[split], minlength=m) > HOPELESS_FROM
    idx = np.flatnonzero(split & ~proved & busy[seg])
    if not idx.size:
        return out
    sub = None if arcs is None else arcs[seg[idx]]
    ctx = segment_context(funcs, q0[seg[idx]], q1[seg[idx]], lo[idx], hi[idx], arcs=sub,
                          nominal=True)
    nominal_ok = np.all(_classify_all(funcs, ctx, known[idx]) == compare.TRUE, axis=1)
    # a segment with an undecided box the nominal robot does not pass may be violated
    busy[seg[idx[~nominal_ok]]] = False
    idx = idx[busy[seg[idx]]]
    if not idx.size:
        return out
    mid = 0.5 * lo[idx] + 0.5 * hi[idx]
    sub = None if arcs is None else arcs[seg[idx]]
    thin = _classify_all(funcs, segment_context(funcs, q0[seg[idx]], q1[seg[idx]], mid,
                                                mid.copy(), arcs=sub), known[idx])
    fails = ~np.all(thin == compare.TRUE, axis=1)
    _mark_undecided(_put(fails, idx, seg.size), seg, lo, hi,
                    _spread(thin[fails], idx[fails], seg.size), u_lo, u_hi, u_c)
    gone = np.zeros(m, bool)
    gone[seg[idx[fails]]] = True
    return split & gone[seg]


def _put(values, at, k):
    out = np.zeros(k, bool)
    out[at] = values
    return out


def _spread(rows, at, k):
    """(k, nc) states with ``rows`` at the indices ``at`` (TRUE elsewhere)."""
    out = np.full((k, rows.shape[1]), compare.TRUE, np.int8)
    out[at] = rows
    return out


def _record_violations(states, seg, lo, hi, v_lo, v_hi, v_c):
    """The boxes (bool (k,)) on which a constraint is proved violated; for each segment the
    first of them along s (the least ``lo``) is recorded, with the first such constraint."""
    bad = np.any(states == compare.FALSE, axis=1)
    for i in np.flatnonzero(bad):
        s = seg[i]
        if lo[i] < v_lo[s]:
            v_lo[s], v_hi[s] = lo[i], hi[i]
            v_c[s] = int(np.flatnonzero(states[i] == compare.FALSE)[0])
    return bad


def _leave_undecided(segments, seg, lo, hi, u_lo, u_hi, u_c, code):
    """Record each of ``segments`` not yet undecided as undecided with the constraint index
    ``code`` (:data:`TIMED_OUT`, :data:`CROWDED`), at its first box in ``seg``."""
    for s in segments:
        if not np.isfinite(u_lo[s]):
            first = np.flatnonzero(seg == s)[0]
            u_lo[s], u_hi[s], u_c[s] = lo[first], hi[first], code


def _mark_undecided(stuck, seg, lo, hi, states, u_lo, u_hi, u_c):
    """Record, for each segment with a box that cannot be halved, the first such box and
    a constraint not proved on it."""
    for i in np.flatnonzero(stuck):
        s = seg[i]
        if not np.isfinite(u_lo[s]) or lo[i] < u_lo[s]:
            u_lo[s], u_hi[s] = lo[i], hi[i]
            open_ = np.flatnonzero(states[i] != compare.TRUE)
            u_c[s] = int(open_[0]) if open_.size else -1


def _halve(seg, lo, hi, known):
    mid = 0.5 * lo + 0.5 * hi
    return (np.concatenate([seg, seg]), np.concatenate([lo, mid]), np.concatenate([mid, hi]),
            np.concatenate([known, known]))
