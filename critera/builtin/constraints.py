"""Built-in constraints: the workspace (leg-length limits), the singularity distance,
the criterion's domain and the hard limit on the criterion (``criterion_max``).

Classification is rigorous: ``1`` only if the interval enclosure proves the
constraint on the whole box, ``-1`` only if it proves the violation on the whole
box, ``0`` otherwise.
"""

import numpy as np

from critera.intervals import compare
from critera.model.problem import problem_registry
from critera.plugin.hookspecs import hookimpl
from critera.plugin.specs import Constraint


def _ws_point(ctx):
    r = ctx.rho
    return np.all((r >= ctx.robot.cert_leg_min) & (r <= ctx.robot.cert_leg_max), axis=1)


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
    """Enclosures of the squares of the certified leg limits (leg_min and leg_max narrowed by
    the tolerance margins, :mod:`critera.model.tolerance`; cached per limits and backend)."""
    lo, hi = ictx.robot.cert_leg_min, ictx.robot.cert_leg_max
    key = (lo.tobytes(), hi.tobytes(), ictx.B.name)
    if key not in _SQUARES:
        B = ictx.B
        _SQUARES[key] = (B.pown(B.interval(lo, lo), 2), B.pown(B.interval(hi, hi), 2))
    return _SQUARES[key]


_SQUARES: dict = {}


def _ws_explain(ctx, k):
    r = ctx.rho[k]
    rb = ctx.robot
    lo, hi = rb.cert_leg_min, rb.cert_leg_max
    bad = []
    for i in range(6):
        if r[i] < lo[i]:
            bad.append(f"leg {i + 1} is {r[i]:.4g} < {rb.limit_words(i, 'min')}")
        elif r[i] > hi[i]:
            bad.append(f"leg {i + 1} is {r[i]:.4g} > {rb.limit_words(i, 'max')}")
    return "workspace: " + ("; ".join(bad) if bad else "all legs within limits")


def _sing_point(ctx):
    ok = np.ones(ctx.n, bool)
    if ctx.det_min > 0:
        ok &= np.abs(ctx.det) >= ctx.det_min
    if ctx.det_rel_min > 0:
        ok &= np.abs(ctx.det_n) >= ctx.det_rel_min
    return ok


def _abs_at_least(iv, m):
    """Classify ``|x| ≥ m`` (m ≥ 0) over the enclosures ``iv`` (n,)."""
    lo, hi = np.asarray(iv.lo), np.asarray(iv.hi)
    ok = (lo >= m) | (hi <= -m)  # |x| ≥ m on the whole box
    bad = (lo > -m) & (hi < m)  # |x| < m on the whole box
    out = np.where(ok, compare.TRUE, compare.UNDECIDED).astype(np.int8)
    out[bad] = compare.FALSE
    return out


def _sing_classify(ictx):
    """Over the boxes, for every robot within the tolerances and every pose within the
    tracking box (``ictx.actual``: the nominal robot at the commanded poses when none)."""
    out = np.full(ictx.n, compare.TRUE, np.int8)
    if ictx.det_min > 0:  # |det M| ≥ det_min
        out = np.minimum(out, _abs_at_least(ictx.det, ictx.det_min))
    if ictx.det_rel_min > 0:  # |det J_n| ≥ det_rel_min
        out = np.minimum(out, _abs_at_least(ictx.det_n, ictx.det_rel_min))
    act = ictx.actual
    if act is ictx:
        return out
    # violated for the nominal robot: violated for the machine (it must hold for every
    # robot of the box); proved only where it holds for every one of them
    # (over every box: a subset context would lose the nominal det M's cached polynomial)
    ok = out == compare.TRUE
    if ok.any():
        robust = np.full(ictx.n, compare.TRUE, np.int8)
        if ictx.det_min > 0:
            robust = np.minimum(robust, _abs_at_least(act.det, ictx.det_min))
        if ictx.det_rel_min > 0:
            robust = np.minimum(robust, _abs_at_least(act.det_n, ictx.det_rel_min))
        out[ok] = robust[ok]
    return out


def _sing_explain(ctx, k):
    if ctx.det_rel_min > 0 and not ctx.det_min > 0:
        return (f"singularity: |det J_n| = {abs(ctx.det_n[k]):.4g} < det_rel_min "
                f"{ctx.det_rel_min:g}")
    return f"singularity: |det M| = {abs(ctx.det[k]):.4g} < det_min {ctx.det_min:g}"


def singularity_words(problem) -> str:
    """The singularity constraint in force, in words: ``|det M| < det_min 1e+09`` or
    ``|det J_n| < det_rel_min 0.0001`` (for the reasons that name it)."""
    name, value = problem.singularity_threshold
    return f"|det J_n| < det_rel_min {value:g}" if name == "det_rel_min" else \
        f"|det M| < det_min {value:g}"


def singularity_hint(funcs, T_values=None, phi_ranges=None) -> str:
    """A sentence suggesting a threshold, from a point sampling (proves nothing): the
    largest value of the measure in force (|det J_n| or |det M|) over the φ sampled with
    every leg within its limits, at the times ``T_values`` (the worst of them: a constant
    φ must pass at every time), or '' when no sampled φ keeps the legs within limits.
    With tolerances or a tracking error, the measure at each φ is the worst over the
    nominal robot and :data:`HINT_CORNERS` robots at corners of the tolerance box, each at
    a corner of the tracking box (the sentence says so)."""
    problem = funcs.problem
    name, value = problem.singularity_threshold
    phi = np.linspace(-np.pi, np.pi, 1441)
    Ts = [None] if T_values is None else list(T_values)
    corners = _hint_corners(problem.robot)
    worst = other = None
    for j, T in enumerate(Ts):
        ctx = funcs.point_context(phi, None if T is None else np.full(phi.shape, float(T)))
        legs = np.all((ctx.rho >= ctx.robot.cert_leg_min) & (ctx.rho <= ctx.robot.cert_leg_max),
                      axis=1)
        for c in [ctx] + [_moved_context(ctx, *k) for k in corners]:
            m = np.abs(c.det_n if name == "det_rel_min" else c.det)
            m = np.where(legs & np.isfinite(m), m, np.nan)
            worst = m if worst is None else np.minimum(worst, m)  # nan anywhere stays nan
            if name == "det_min" and j == 0:  # |det J_n| at the first time, for the text
                o = np.abs(c.det_n)
                other = o if other is None else np.minimum(other, o)
    if worst is None or not np.any(np.isfinite(worst)):
        return ""
    k = int(np.nanargmax(worst))
    best = float(worst[k])
    measure = "|det J_n|" if name == "det_rel_min" else "|det M|"
    extra = (f" (the worst of the nominal robot and {len(corners)} robots at corners of the "
             "tolerance and tracking boxes)") if corners else ""
    tail = f" (|det J_n| {float(other[k]):.3g} there)" if name == "det_min" else ""
    return (f"; sampled{extra}: the largest {measure} with the legs within limits is "
            f"{best:.3g} at φ ≈ {np.degrees(phi[k]):.4g}°{tail}: {name} = {_below(best)} or "
            f"less would let that φ through (it is {value:g}; a threshold is a safety "
            f"margin: lower it only as far as the loads allow, docs/conventions.md)")


#: robots of the tolerance box the singularity hint samples besides the nominal one
HINT_CORNERS = 16


def _hint_corners(robot) -> list:
    """``(dA (6, 3), db (6, 3), dpose (6,))``: corners of the tolerance box of the joints,
    each with a corner of the tracking box (x, y, z, ψ, θ, φ), the first two all + and all
    −, the others signs drawn with a fixed seed; [] when no tolerance moves a joint or the
    pose."""
    from critera.model.tolerance import geometry_box

    if geometry_box(robot) is None:
        return []
    tol, trk = robot.tolerance, robot.tracking
    ta = np.zeros(6) if tol is None else np.asarray(tol.base_joint, float)
    tb = np.zeros(6) if tol is None else np.asarray(tol.platform_joint, float)
    tp = 0.0 if trk is None else float(trk.position)
    d = 0.0 if trk is None else float(np.radians(trk.orientation_deg))
    half = np.array([tp] * 3 + [d] * 3)
    rng = np.random.default_rng(0)
    out = []
    for k in range(HINT_CORNERS):
        if k < 2:
            sa = sb = np.full((6, 3), 1.0 - 2 * k)
            sp = np.full(6, 1.0 - 2 * k)
        else:
            sa, sb = rng.choice([-1.0, 1.0], (6, 3)), rng.choice([-1.0, 1.0], (6, 3))
            sp = rng.choice([-1.0, 1.0], 6)
        out.append((sa * ta[:, None], sb * tb[:, None], sp * half))
    return out


class _MovedRobot:
    """``robot`` with its joints moved (for a sampled point context only)."""

    def __init__(self, robot, base, platform):
        self._robot, self.base, self.platform = robot, base, platform

    def __getattr__(self, name):
        return getattr(self._robot, name)


def _moved_context(ctx, dA, db, dpose):
    """The point context of ``ctx``'s poses moved by ``dpose`` (x, y, z, ψ, θ, φ) for its
    robot with the joints moved by ``dA``, ``db``."""
    from critera.kinematics.point import POSE_NAMES, PointContext

    r = ctx.robot
    moved = _MovedRobot(r, np.asarray(r.base, float) + dA, np.asarray(r.platform, float) + db)
    pose = {k: ctx.pose[k] + dpose[i] for i, k in enumerate(POSE_NAMES)}
    return PointContext(moved, pose, ctx.wrench, ctx.T, ctx.det_min, ctx.problem,
                        ctx.det_rel_min)


def _below(x: float) -> str:
    """A round number a little below x (one significant digit)."""
    import math

    if not (x > 0 and math.isfinite(x)):
        return f"{x:g}"
    e = math.floor(math.log10(x))
    d = math.floor(x / 10**e)
    v = d * 10**e
    if v >= x:
        v = (d - 1) * 10**e if d > 1 else 10**(e - 1) * 9
    return f"{v:.1g}"


# -- the criterion's domain ---------------------------------------------------------

_CONDITIONS: dict = {}


def _conditions(problem):
    """The domain conditions of the problem's criterion, with the functions of the
    registry it was read against (cached per expression, or per form of a criterion read
    from the cache, and registry)."""
    from critera.domain_conditions import conditions, from_forms

    registry = problem_registry(problem)
    compiled = problem.criterion.compiled
    key = (compiled.form if compiled is not None else problem.criterion.expr, id(registry))
    if key not in _CONDITIONS:
        if len(_CONDITIONS) > 64:
            _CONDITIONS.clear()
        funcs = registry.function_table()
        _CONDITIONS[key] = (from_forms(compiled.conditions, funcs) if compiled is not None
                            else conditions(key[0], funcs))
    return _CONDITIONS[key]


def _env(ctx, mode):
    """The quantities of the registry the context's problem was read against; over boxes,
    those of the actual robot and pose (``ctx.actual``: over the tolerance and tracking
    boxes where they are given)."""
    from critera.evaluation import QuantityEnv

    return QuantityEnv(problem_registry(ctx.problem), ctx if mode == "point" else ctx.actual,
                       mode)


def _values(ctx, cond, mode):
    """The condition's argument ``g`` at the poses (floats) or over the boxes (intervals), (n,)."""
    from critera.evaluation import broadcast_interval

    if mode == "point":
        return np.broadcast_to(np.asarray(cond.compiled.point(_env(ctx, "point")), float), (ctx.n,))
    return broadcast_interval(ctx.B, cond.compiled.interval(_env(ctx, "interval"), ctx.B), ctx.n)


def _dom_point(ctx):
    from critera.domain_conditions import holds

    ok = np.ones(ctx.n, bool)
    for cond in _conditions(ctx.problem):
        ok &= holds(cond, _values(ctx, cond, "point"))
    return ok


def _dom_classify(ictx):
    from critera.domain_conditions import classify

    out = np.full(ictx.n, compare.TRUE, np.int8)
    for cond in _conditions(ictx.problem):
        out = np.minimum(out, classify(cond, _values(ictx, cond, "interval")))
    return out


def _dom_explain(ctx, k):
    from critera.domain_conditions import describe, holds

    for cond in _conditions(ctx.problem):
        v = _values(ctx, cond, "point")
        if not holds(cond, v)[k]:
            return "criterion_domain: " + describe(cond, float(v[k]))
    return "criterion_domain: the criterion is defined here"


def _dom_enabled(problem) -> bool:
    return bool(_conditions(problem))


# -- the hard limit on the criterion --------------------------------------------------

_CRITERIA: dict = {}


def _compiled_criterion(problem):
    """The problem's criterion compiled with the functions of its registry (cached per
    expression, or form, and registry)."""
    from critera.compiler import compile_form

    registry = problem_registry(problem)
    funcs = registry.function_table()
    key = (problem.criterion.form(funcs), id(registry))
    if key not in _CRITERIA:
        if len(_CRITERIA) > 64:
            _CRITERIA.clear()
        _CRITERIA[key] = compile_form(key[0], funcs)
    return _CRITERIA[key]


def _cmax_values(ctx, mode):
    from critera.evaluation import broadcast_interval

    compiled = _compiled_criterion(ctx.problem)
    if mode == "point":
        return np.broadcast_to(np.asarray(compiled.point(_env(ctx, "point")), float), (ctx.n,))
    return broadcast_interval(ctx.B, compiled.interval(_env(ctx, "interval"), ctx.B), ctx.n)


def _cmax_point(ctx):
    with np.errstate(invalid="ignore"):
        return _cmax_values(ctx, "point") <= ctx.problem.criterion_max


def _cmax_classify(ictx):
    """``1`` where the criterion's enclosure is at most ``criterion_max`` on the whole
    box, ``-1`` where it is above it on the whole box (an undefined bound: undecided)."""
    c = _cmax_values(ictx, "interval")
    lo, hi, m = np.asarray(c.lo, float), np.asarray(c.hi, float), ictx.problem.criterion_max
    out = np.where(hi <= m, compare.TRUE, compare.UNDECIDED).astype(np.int8)
    out[lo > m] = compare.FALSE
    return out


def _cmax_explain(ctx, k):
    v = float(_cmax_values(ctx, "point")[k])
    m = ctx.problem.criterion_max
    return (f"criterion_max: the criterion is {v:.6g} > criterion_max {m:g}" if not v <= m
            else f"criterion_max: the criterion is {v:.6g} <= criterion_max {m:g}")


def _cmax_enabled(problem) -> bool:
    return problem.criterion_max is not None


@hookimpl
def register_constraints(register):
    register(Constraint("workspace", _ws_point, _ws_classify, _ws_explain,
                        "every leg length within [leg_min, leg_max]"))
    register(Constraint("singularity", _sing_point, _sing_classify, _sing_explain,
                        "|det M| ≥ det_min, or |det J_n| ≥ det_rel_min (the scale-free "
                        "measure, the default; docs/conventions.md)"))
    register(Constraint("criterion_domain", _dom_point, _dom_classify, _dom_explain,
                        "the criterion is defined (log, sqrt, division, tan: their "
                        "arguments in their domains); enabled when it has such operations",
                        enabled=_dom_enabled))
    register(Constraint("criterion_max", _cmax_point, _cmax_classify, _cmax_explain,
                        "the criterion at most criterion_max (a hard limit: every certified "
                        "φ, law and turn keeps it); enabled when the problem sets it",
                        enabled=_cmax_enabled))
