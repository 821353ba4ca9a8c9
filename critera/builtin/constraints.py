"""Built-in constraints: the workspace (leg-length limits) and the singularity distance.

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
    per_leg = compare.tri_and(compare.ge(r2, lo2), compare.le(r2, hi2))  # (n, 6)
    return per_leg.min(axis=1)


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
    ok = compare.tri_or(compare.ge(d, m), compare.le(d, -m))
    bad = compare.tri_and(compare.gt(d, -m), compare.lt(d, m))
    out = np.zeros(np.shape(ok), dtype=np.int8)
    out[ok == compare.TRUE] = compare.TRUE
    out[bad == compare.TRUE] = compare.FALSE
    return out


def _sing_explain(ctx, k):
    return f"singularity: |det M| = {abs(ctx.det[k]):.4g} < det_min {ctx.det_min:g}"


@hookimpl
def register_constraints(register):
    register(Constraint("workspace", _ws_point, _ws_classify, _ws_explain,
                        "every leg length within [leg_min, leg_max]"))
    register(Constraint("singularity", _sing_point, _sing_classify, _sing_explain,
                        "|det M| ≥ det_min"))
