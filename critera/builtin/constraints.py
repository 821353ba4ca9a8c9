"""Built-in constraints: the workspace (leg-length limits), the singularity distance
and the criterion's domain.

Classification is rigorous: ``1`` only if the interval enclosure proves the
constraint on the whole box, ``-1`` only if it proves the violation on the whole
box, ``0`` otherwise.
"""

import numpy as np

from critera.intervals import compare
from critera.plugin.hookspecs import hookimpl
from critera.plugin.specs import Constraint


def _ws_point(ctx):
    r = ctx.rho
    return np.all((r >= ctx.robot.leg_min) & (r <= ctx.robot.leg_max), axis=1)


def _ws_classify(ictx):
    r2 = ictx.rho2  # (n, 6)
    lo2, hi2 = _squared_limits(ictx)
    r_lo, r_hi = np.asarray(r2.lo), np.asarray(r2.hi)
    # per leg: proved inside [min², max²], or proved outside (nan bounds: neither)
    inside = (r_lo >= lo2.hi) & (r_hi <= hi2.lo)
    outside = (r_hi < lo2.lo) | (r_lo > hi2.hi)
    out = np.where(inside.all(axis=1), compare.TRUE, compare.UNDECIDED).astype(np.int8)
    out[outside.any(axis=1)] = compare.FALSE
    return out


def _squared_limits(ictx):
    """Enclosures of leg_min² and leg_max² (cached per robot and backend)."""
    key = (ictx.robot.leg_min.tobytes(), ictx.robot.leg_max.tobytes(), ictx.B.name)
    if key not in _SQUARES:
        B = ictx.B
        _SQUARES[key] = (B.pown(B.interval(ictx.robot.leg_min, ictx.robot.leg_min), 2),
                         B.pown(B.interval(ictx.robot.leg_max, ictx.robot.leg_max), 2))
    return _SQUARES[key]


_SQUARES: dict = {}


def _ws_explain(ctx, k):
    r = ctx.rho[k]
    lo, hi = ctx.robot.leg_min, ctx.robot.leg_max
    bad = []
    for i in range(6):
        if r[i] < lo[i]:
            bad.append(f"leg {i + 1} is {r[i]:.4g} < leg_min {lo[i]:g}")
        elif r[i] > hi[i]:
            bad.append(f"leg {i + 1} is {r[i]:.4g} > leg_max {hi[i]:g}")
    return "workspace: " + ("; ".join(bad) if bad else "all legs within limits")


def _sing_point(ctx):
    return np.abs(ctx.det) >= ctx.det_min


def _sing_classify(ictx):
    d, m = ictx.det, ictx.det_min
    lo, hi = np.asarray(d.lo), np.asarray(d.hi)
    ok = (lo >= m) | (hi <= -m)  # |det M| ≥ det_min on the whole box
    bad = (lo > -m) & (hi < m)  # |det M| < det_min on the whole box
    out = np.where(ok, compare.TRUE, compare.UNDECIDED).astype(np.int8)
    out[bad] = compare.FALSE
    return out


def _sing_explain(ctx, k):
    return f"singularity: |det M| = {abs(ctx.det[k]):.4g} < det_min {ctx.det_min:g}"


# -- the criterion's domain ---------------------------------------------------------

_CONDITIONS: dict = {}


def _conditions(problem):
    """The domain conditions of the problem's criterion (cached per expression)."""
    from critera.intervals.domain import conditions
    from critera.plugin.manager import get_registry

    expr = problem.criterion.expr
    if expr not in _CONDITIONS:
        if len(_CONDITIONS) > 64:
            _CONDITIONS.clear()
        _CONDITIONS[expr] = conditions(expr, get_registry().function_table())
    return _CONDITIONS[expr]


def _env(ctx, mode):
    from critera.evaluation import _QuantityEnv
    from critera.plugin.manager import get_registry

    return _QuantityEnv(get_registry(), ctx, mode)


def _values(ctx, cond, mode):
    """The condition's argument ``g`` at the poses (floats) or over the boxes (intervals), (n,)."""
    from critera.evaluation import _bcast

    if mode == "point":
        return np.broadcast_to(np.asarray(cond.compiled.point(_env(ctx, "point")), float), (ctx.n,))
    return _bcast(ctx.B, cond.compiled.interval(_env(ctx, "interval"), ctx.B), ctx.n)


def _dom_point(ctx):
    from critera.intervals.domain import holds

    ok = np.ones(ctx.n, bool)
    for cond in _conditions(ctx.problem):
        ok &= holds(cond, _values(ctx, cond, "point"))
    return ok


def _dom_classify(ictx):
    from critera.intervals.domain import classify

    out = np.full(ictx.n, compare.TRUE, np.int8)
    for cond in _conditions(ictx.problem):
        out = np.minimum(out, classify(cond, _values(ictx, cond, "interval")))
    return out


def _dom_explain(ctx, k):
    from critera.intervals.domain import describe, holds

    for cond in _conditions(ctx.problem):
        v = _values(ctx, cond, "point")
        if not holds(cond, v)[k]:
            return "criterion_domain: " + describe(cond, float(v[k]))
    return "criterion_domain: the criterion is defined here"


def _dom_enabled(problem) -> bool:
    return bool(_conditions(problem))


@hookimpl
def register_constraints(register):
    register(Constraint("workspace", _ws_point, _ws_classify, _ws_explain,
                        "every leg length within [leg_min, leg_max]"))
    register(Constraint("singularity", _sing_point, _sing_classify, _sing_explain,
                        "|det M| ≥ det_min"))
    register(Constraint("criterion_domain", _dom_point, _dom_classify, _dom_explain,
                        "the criterion is defined (log, sqrt, division, tan: their "
                        "arguments in their domains); enabled when it has such operations",
                        enabled=_dom_enabled))
