"""Built-in constraints: the legs do not collide with each other (``leg_interference``)
nor with the keep-out volumes (``keepout``) of the robot file (docs/formats.md, "Leg
interference").

Leg ``i`` is the capsule of radius ``r_i`` around the segment from its base joint
``A_i`` to its platform joint ``B_i = A_i + AB_i``.

* ``leg_interference``: for every pair ``i < j``, ``dist(A_iB_i, A_jB_j) ≥ r_i + r_j +
  clearance``.  A pair whose base (platform) joints are closer than that is checked
  from ``joint_zone`` off those joints: the part of each leg within
  ``u_i = joint_zone / leg_min_i`` of its length from the shared end is left out (at
  least ``joint_zone``, and ``joint_zone · ρ_i / leg_min_i`` at a leg length ρ_i).
* ``keepout``: for every leg and volume, ``dist(A_iB_i, volume) ≥ r_i + clearance``
  (the volume's clearance when it states one).

With tolerances or a tracking error, each need is increased by the margin that covers
every robot within the tolerances at every pose within the tracking box
(:mod:`critera.model.body_margins`: the needs of :mod:`critera.builtin.leg_points` and
:mod:`critera.builtin.leg_gaps` include it, summed exactly and rounded outward; the reasons
name it).

``classify`` decides from the enclosures of :mod:`critera.builtin.leg_gaps`: ``1`` only
where every pair (leg and volume) is proved clear on the whole box, ``-1`` only where one
is proved too close on the whole box.  The point checks and the explanations at a pose
use the floating-point distances of :mod:`critera.builtin.leg_points`: they sample, they
prove nothing.
"""

from __future__ import annotations

import weakref

import numpy as np

from critera.builtin.constraints import _sing_classify, _ws_classify
from critera.builtin.leg_gaps import (
    BoxRows,
    keepout_gaps,
    keepout_need_interval,
    pair_gaps,
    pair_need_interval,
)
from critera.builtin.leg_points import (
    PAIR_I,
    PAIR_J,
    keepout_closest,
    keepout_need,
    keepouts_clear,
    margin_words,
    pair_closest,
    pair_need,
    pairs_clear,
)
from critera.intervals import compare
from critera.plugin.hookspecs import hookimpl
from critera.plugin.specs import Constraint


def _pair_point(ctx):
    if ctx.robot.legs is None:
        return np.ones(ctx.n, bool)
    return pairs_clear(ctx)


def _keepout_point(ctx):
    robot = ctx.robot
    if robot.legs is None or not robot.keepouts:
        return np.ones(ctx.n, bool)
    return keepouts_clear(ctx)



def _pair_explain(ctx, k):
    if ctx.robot.legs is None:
        return "leg_interference: no [legs] table"
    d, fi, fj = (v[k] for v in pair_closest(ctx))
    need = pair_need(ctx.robot)
    bad = [p for p in np.argsort(d - need) if d[p] < need[p]]
    if not bad:
        return "leg_interference: every pair of legs is clear"
    words = [f"legs {PAIR_I[p] + 1} and {PAIR_J[p] + 1} are {d[p]:.4g} apart (axis to axis), "
             f"less than {need[p]:.4g} (radii plus clearance"
             f"{margin_words(ctx.robot, None, p)}), at {100 * fi[p]:.0f}% and "
             f"{100 * fj[p]:.0f}% of their lengths from the base" for p in bad[:3]]
    more = f"; {len(bad) - 3} more pairs" if len(bad) > 3 else ""
    return "leg_interference: " + "; ".join(words) + more


def _keepout_explain(ctx, k):
    robot = ctx.robot
    if robot.legs is None or not robot.keepouts:
        return "keepout: no [[keepout]] volume"
    d, f = (v[k] for v in keepout_closest(ctx))  # (6, K)
    words = []
    for v, ko in enumerate(robot.keepouts):
        need = keepout_need(robot, v)
        for i in range(6):
            if d[i, v] < need[i]:
                words.append(f"leg {i + 1} is {d[i, v]:.4g} from {ko.describe()}, less than "
                             f"{need[i]:.4g} (radius plus clearance{margin_words(robot, v, i)}), "
                             f"at {100 * f[i, v]:.0f}% "
                             "of its length from the base")
    return "keepout: " + ("; ".join(words[:4]) if words else "every leg is clear of every volume")


def _decide(lo, hi, need):
    """Tri-state per box from gap bounds (n, m) against exact ``need`` (m,) floats,
    summed outward."""
    lo_need, hi_need = need
    clear = np.all(lo >= hi_need, axis=1)
    hit = np.any(hi < lo_need, axis=1)
    out = np.where(clear, compare.TRUE, compare.UNDECIDED).astype(np.int8)
    out[hit] = compare.FALSE
    return out



def _pair_classify(ictx):
    n = ictx.n
    if ictx.robot.legs is None:
        return np.full(n, compare.TRUE, np.int8)
    out = np.full(n, compare.UNDECIDED, np.int8)
    rows = ~_ruled_out_before(ictx, "leg_interference") & _kept(ictx)
    if rows.any():
        need = pair_need_interval(ictx.B, ictx.robot)
        # a pair proved clear needs no upper bound
        lo, hi = pair_gaps(ictx if rows.all() else BoxRows(ictx, rows), skip_upper=need[1])
        out[rows] = _decide(lo, hi, need)
    _remember(ictx, "leg_interference", out)
    return out


def _ruled_out_before(ictx, name):
    """Boolean (n,): the boxes that a constraint evaluated before ``name`` on this context
    proves violated on the whole box: the leg limits (``workspace``), the singularity
    distance where its enclosures are already computed, and ``leg_interference`` (for
    ``keepout``) where it was classified on this context.  There the constraint is left
    undecided (``0``, always a valid answer) instead of being enclosed: the box's status
    is that constraint's ``-1`` either way, and the constraint named as violated is the
    first one proved violated, that one (the bounder and ``verify`` take the first).
    Their states are read from ``ictx.states_so_far`` where the caller handed them on
    (the bounder, ``verify``), else computed again on the context."""
    n = ictx.n
    problem = getattr(ictx, "problem", None)
    registry = None if problem is None else problem.registry
    order = list(getattr(registry, "constraints", None) or ())
    if name not in order or "workspace" not in order or \
            order.index("workspace") > order.index(name) or \
            registry.constraints["workspace"].classify is not _ws_classify:
        return np.zeros(n, bool)
    so_far = getattr(ictx, "states_so_far", None)
    out = _violated_before(ictx, so_far, "workspace", _ws_classify).copy()
    sing = "singularity" in order and order.index("singularity") < order.index(name) and \
        registry.constraints["singularity"].classify is _sing_classify
    needs = [k for k, on in (("det", getattr(ictx, "det_min", 0) > 0),
                                       ("det_n", (getattr(ictx, "det_rel_min", 0) or 0) > 0)) if on]
    if sing and all(k in vars(ictx) for k in needs):  # already enclosed: no new work
        out |= _violated_before(ictx, so_far, "singularity", _sing_classify)
    if name == "keepout" and "leg_interference" in order and \
            order.index("leg_interference") < order.index(name):
        pairs = None if so_far is None else so_far.get("leg_interference")
        if pairs is None:
            got = _REMEMBERED.get(id(ictx))
            if got is not None and got[0]() is ictx and got[1] == "leg_interference":
                pairs = got[2]
        if pairs is not None:
            out |= pairs == compare.FALSE
    return out


def _kept(ictx):
    """Boolean (n,): the boxes whose answer the caller keeps (``states_so_far.todo``; every
    box where none is given): elsewhere the constraint is proved on a parent box, and
    ``0`` is answered without enclosing anything."""
    so_far = getattr(ictx, "states_so_far", None)
    todo = None if so_far is None else getattr(so_far, "todo", None)
    return np.ones(ictx.n, bool) if todo is None else np.asarray(todo, bool)


def _violated_before(ictx, so_far, name, classify):
    """Boolean (n,): the boxes where constraint ``name`` is proved violated, from the
    states handed on (``so_far``) where it is among them, else by ``classify``."""
    states = None if so_far is None else so_far.get(name)
    if states is None:
        states = classify(ictx)
    return np.broadcast_to(np.asarray(states) == compare.FALSE, (ictx.n,))


#: the last ``leg_interference`` classification, by context: (a weak reference to the
#: context, the constraint's name, its states)
_REMEMBERED: dict = {}


def _remember(ictx, name, states):
    _REMEMBERED.clear()
    try:
        _REMEMBERED[id(ictx)] = (weakref.ref(ictx), name, states)
    except TypeError:  # a context that takes no weak reference: nothing remembered
        pass


def _range(lo, hi) -> str:
    return f"[{lo:.10g}, {hi:.10g}]"


def _pair_explain_box(ictx, k):
    """Box ``k`` in words: the pairs proved too close, else those not proved clear."""
    if ictx.robot.legs is None:
        return "leg_interference: no [legs] table"
    lo, hi = (v[k] for v in pair_gaps(ictx))
    need_lo, need_hi = (v for v in pair_need_interval(ictx.B, ictx.robot))
    bad = [p for p in np.argsort(hi - need_hi) if hi[p] < need_lo[p]]
    verdict = "too close on the whole box"
    if not bad:
        bad = [p for p in np.argsort(lo - need_hi) if lo[p] < need_hi[p]]
        verdict = "not proved clear"
    words = [f"legs {PAIR_I[p] + 1} and {PAIR_J[p] + 1} {_range(lo[p], hi[p])} apart (axis to axis), "
             f"need {need_hi[p]:.10g}{margin_words(ictx.robot, None, p, box=True)}"
             for p in bad[:3]]
    return f"leg_interference ({verdict}): " + ("; ".join(words) or "every pair proved clear")



def _keepout_classify(ictx):
    robot, n = ictx.robot, ictx.n
    if robot.legs is None or not robot.keepouts:
        return np.full(n, compare.TRUE, np.int8)
    out = np.full(n, compare.UNDECIDED, np.int8)
    rows = ~_ruled_out_before(ictx, "keepout") & _kept(ictx)
    if rows.any():
        sub = ictx if rows.all() else BoxRows(ictx, rows)
        states = np.full(sub.n, compare.TRUE, np.int8)
        for ko, (lo, hi) in zip(robot.keepouts, keepout_gaps(sub, skip_upper=True)):
            states = np.minimum(states, _decide(lo, hi, keepout_need_interval(ictx.B, robot, ko)))
        out[rows] = states
    return out


def _keepout_explain_box(ictx, k):
    """Box ``k`` in words: the legs proved too close to a volume, else those not proved
    clear of one."""
    robot = ictx.robot
    if robot.legs is None or not robot.keepouts:
        return "keepout: no [[keepout]] volume"
    proved, open_ = [], []
    for v, (ko, (lo, hi)) in enumerate(zip(robot.keepouts, keepout_gaps(ictx))):
        need_lo, need_hi = keepout_need_interval(ictx.B, robot, ko)
        for i in range(6):
            words = (f"leg {i + 1} {_range(lo[k, i], hi[k, i])} from {ko.describe()}, "
                     f"need {need_hi[i]:.10g}{margin_words(robot, v, i, box=True)}")
            if hi[k, i] < need_lo[i]:
                proved.append(words)
            elif lo[k, i] < need_hi[i]:
                open_.append(words)
    if proved:
        return "keepout (too close on the whole box): " + "; ".join(proved[:4])
    return "keepout (not proved clear): " + ("; ".join(open_[:4]) or "every leg proved clear")


def _has_legs(problem) -> bool:
    return problem.robot.legs is not None


def _has_keepouts(problem) -> bool:
    return problem.robot.legs is not None and bool(problem.robot.keepouts)


@hookimpl
def register_constraints(register):
    register(Constraint("leg_interference", _pair_point, _pair_classify, _pair_explain,
                        "every two legs (capsules of the [legs] diameters) at least the "
                        "clearance apart; enabled by a [legs] table", enabled=_has_legs,
                        explain_box=_pair_explain_box, costly=True))
    register(Constraint("keepout", _keepout_point, _keepout_classify, _keepout_explain,
                        "every leg at least the clearance from every [[keepout]] volume "
                        "(spindle housing, table, fixture)", enabled=_has_keepouts,
                        explain_box=_keepout_explain_box, costly=True))
