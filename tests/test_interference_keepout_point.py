"""The keep-outs' point check: the cheap lower bound of a leg's distance to a cylinder
(leg_points._cylinder_clear) never says a leg is clear of a cylinder it is nearer than
claimed (against the distance computed in mpmath, here and in test_segment_gaps), and
the point check with it (keepouts_clear) gives the verdicts of comparing every leg's
computed distance with its need, close calls included."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import mpmath as mp
import numpy as np
import pytest

from critera.api import load_problem
from critera.builtin.leg_points import (
    _cylinder_clear,
    keepout_distances,
    keepout_need,
    keepouts_clear,
)
from critera.evaluation import ProblemFunctions
from critera.model.leg_bodies import Keepout
from test_segment_gaps import _cyl_point, _m, ref_body

ROOT = Path(__file__).parents[1]


def _cases(rng, m):
    """Segments and cylinders (a point ``C``, a unit axis ``w``, ``start < stop``, a radius):
    random ones, legs that reach in beside the cylinder, along its axis, past its ends,
    across it, and through it."""
    C = rng.normal(size=(m, 3)) * 3
    w = rng.normal(size=(m, 3))
    w /= np.linalg.norm(w, axis=1, keepdims=True)
    R = rng.uniform(0.5, 4, size=m)
    a = rng.uniform(-12, 0, size=m)
    b = a + rng.uniform(0.5, 14, size=m)
    u = np.cross(w, rng.normal(size=(m, 3)))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    h = a + rng.uniform(-0.5, 1.5, size=m) * (b - a)
    foot = C + h[:, None] * w + (R + rng.uniform(0, 6, size=m))[:, None] * u
    kind = np.arange(m) % 5
    away = foot + rng.normal(size=(m, 3)) * 20  # a long leg from the foot outward
    p0 = np.where((kind == 0)[:, None], C + rng.normal(size=(m, 3)) * 15, foot)
    p1 = np.where((kind == 0)[:, None], C + rng.normal(size=(m, 3)) * 15, away)
    par = kind == 1  # along the axis
    p1[par] = foot[par] + w[par] * rng.uniform(-20, 20, size=(par.sum(), 1))
    cross_ = kind == 2  # across it, at some height
    p1[cross_] = foot[cross_] - 2 * (R[cross_] + 8)[:, None] * u[cross_]
    tilt = kind == 3  # beside it, at the side of the platform joint, then away from the axis
    p1[tilt] = foot[tilt] + (u[tilt] * 0.3 - w[tilt]) * 30
    return p0, p1, C, w, R, a, b


def _reference(p0, p1, C, w, R, a, b):
    """The distance of each segment to its cylinder, in mpmath (30 digits)."""
    out = []
    for i in range(len(p0)):
        wi = _m(w[i])
        norm = mp.sqrt(sum(v * v for v in wi))
        wi = [v / norm for v in wi]
        out.append(ref_body(p0[i], p1[i], lambda x: _cyl_point(
            x, _m(C[i]), wi, mp.mpf(R[i]), mp.mpf(a[i]), mp.mpf(b[i]))))
    return out


def _clear(p0, p1, C, w, R, a, b, need):
    out = np.empty(len(p0), bool)
    for i in range(len(p0)):
        ko = Keepout("v", "platform", "cylinder", radius=float(R[i]), start=float(a[i]),
                     stop=float(b[i]))
        out[i] = _cylinder_clear(p0[i][None], p1[i][None], C[i][None], w[i][None], ko,
                                 np.array([need[i]]))[0]
    return out


def test_the_cylinders_cheap_bound_is_a_lower_bound():
    """Asked whether each segment is at least ``g`` from its cylinder, for ``g`` a hair
    (1e-12 relative) above the mpmath distance, 1 % above it and 1 % below: never clear
    above the distance; clear below it for most of the legs that stay beside the
    cylinder (the bound is the distance where the nearest point is on the cylinder's side)."""
    rng = np.random.default_rng(5)
    case = _cases(rng, 200)
    ref = np.array([float(d) for d in _reference(*case)])
    pos = ref > 1e-6
    for f in (1.0 + 1e-12, 1.01):
        assert not _clear(*case, ref * f + 1e-300)[pos].any()
    below = _clear(*case, ref * 0.99)
    assert below[pos].mean() > 0.3
    # a leg far out (every cylinder entry farther than the need along the axis) is clear
    p0, p1, C, w, R, a, b = case
    far = C + (b[:, None] + 5.0) * w
    got = _clear(far, far + 3 * w, C, w, R, a, b, np.full(len(a), 4.9))
    assert got.all()


def test_close_calls_of_the_cheap_bound_against_mpmath():
    """A leg a hair's breadth (1e-12 relative) from the need, beside the cylinder's side
    or past its end: clear only when the mpmath distance is at least the need."""
    rng = np.random.default_rng(17)
    for _ in range(40):
        C = rng.normal(size=3)
        w = rng.normal(size=3)
        w /= np.linalg.norm(w)
        u = np.cross(w, rng.normal(size=3))
        u /= np.linalg.norm(u)
        R, a, b, g = 2.5, -10.0, 2.0, 1.75
        if rng.random() < 0.5:  # beside the side, parallel to a tangent plane
            foot = C + rng.uniform(a + 1, b - 1) * w + (R + g) * u
            d = np.cross(u, w) * rng.uniform(1, 5) + w * rng.normal() * 0.1
        else:  # past the end, across the axis
            foot = C + (b + g) * w
            d = u * rng.uniform(1, 5)
        p0, p1 = foot - d, foot + d
        case = (p0[None], p1[None], C[None], w[None], np.array([R]), np.array([a]),
                np.array([b]))
        ref = float(_reference(*case)[0])
        for need in (ref * (1 + 1e-12), ref * (1 - 1e-12), ref * (1 - 1e-6)):
            got = _clear(*case, np.array([need]))[0]
            assert not got or ref >= need, (ref, need)
        assert _clear(*case, np.array([ref * (1 - 1e-6)]))[0]


def _with_table(problem):
    """The problem's robot with a vertical base cylinder among the legs too."""
    robot = problem.robot
    C = np.asarray(robot.base, float).mean(axis=0)
    r = 0.3 * float(np.linalg.norm(np.asarray(robot.base, float)[0] - C))
    table = Keepout("pillar", "base", "cylinder", radius=r, start=-1.0, stop=r,
                    center=(float(C[0]), float(C[1])))
    return dataclasses.replace(problem, robot=dataclasses.replace(
        robot, keepouts=robot.keepouts + (table,)))


@pytest.mark.parametrize("name", ["examples/paper/circle.toml", "examples/mm_hexapod/pocket.toml",
                                  "examples/nategh2009/legs.toml",
                                  "tests/data/interference/pose.toml"])
def test_the_point_check_of_the_keepouts_is_the_comparison_of_the_distances(name):
    """The point check (the cheap bound first, the distances only for the legs it leaves
    close) says what comparing every leg's distance to every volume with its need says, at
    random poses, with a base cylinder added, and with the legs as thick as the quantiles
    of the distances found (the close calls)."""
    problem = _with_table(load_problem(ROOT / name))
    rng = np.random.default_rng(3)
    phi = rng.uniform(-np.pi, np.pi, 3000)
    T = rng.uniform(0.0, 1.0, phi.size) if problem.trajectory is not None else None
    d = keepout_distances(ProblemFunctions(problem).point_context(phi, T))
    seen = set()
    for q in (None, 0.02, 0.1, 0.3):
        robot = problem.robot
        if q is not None:
            r = float(np.quantile(d[:, :, 0], q)) - robot.legs.clearance
            robot = dataclasses.replace(robot, legs=dataclasses.replace(
                robot.legs, radius=np.full(6, max(r, 1e-3))))
        ctx = ProblemFunctions(dataclasses.replace(problem, robot=robot)).point_context(phi, T)
        need = np.stack([keepout_need(robot, k) for k in range(len(robot.keepouts))], axis=-1)
        expect = np.all(keepout_distances(ctx) >= need[None], axis=(1, 2))
        assert np.array_equal(keepouts_clear(ctx), expect)
        seen |= set(expect.tolist())
    assert seen == {True, False}


@pytest.mark.parametrize("name", ["examples/paper/circle.toml", "examples/nategh2009/legs.toml"])
def test_the_compiled_tests_are_the_numpy_tests(name):
    """The compiled kernel's pair and cylinder tests (leg_checks.h) prove the same pairs
    and legs clear as the numpy tests, at random poses, with needs around the distances
    (close calls), NaN leg vectors included (proving nothing)."""
    from critera.builtin import leg_points as lp
    from critera.kernel import kernel
    from critera.kernel.legs import cylinder_tests, pair_tests

    if kernel() is None or not hasattr(kernel(), "pair_tests"):
        pytest.skip("the compiled kernel is not in use")
    problem = _with_table(load_problem(ROOT / name))
    robot = problem.robot
    rng = np.random.default_rng(11)
    phi = rng.uniform(-np.pi, np.pi, 2000)
    T = rng.uniform(0.0, 1.0, phi.size) if problem.trajectory is not None else None
    ctx = ProblemFunctions(problem).point_context(phi, T)
    ctx.AB[:3] = np.nan
    A = np.asarray(robot.base, float)
    u, uA_i, uA_j = lp._slab_directions(robot)
    d = lp.pair_distances(ctx)
    for q in (0.01, 0.2, 0.5, 0.9):
        need_m = np.full(15, float(np.nanquantile(d, q)))
        got = pair_tests(ctx.AB, ctx.rho, A, lp._PAIRS, u, uA_i, uA_j, need_m, lp.LINE_SLACK)
        expect = lp._pair_pretests(ctx, A, need_m, u, uA_i, uA_j)
        assert np.array_equal(got, expect)
        assert not got[:3].any()
    dk = keepout_distances(ctx)
    seen = set()
    for k, ko in enumerate(robot.keepouts):
        C, w = lp._volume_axis(ctx, ko)
        for q in (0.01, 0.2, 0.5, 0.9):
            need_m = np.full(6, float(np.nanquantile(dk[:, :, k], q)))
            got = lp._cylinder_clear_chunks(ctx, C, w, ko, need_m)
            Ak = tuple(A[:, c] for c in range(3))
            Bk = tuple(A[:, c] + ctx.AB[:, :, c] for c in range(3))
            expect = lp._cylinder_clear(Ak, Bk, tuple(C[:, :1, c] for c in range(3)),
                                        tuple(w[:, :1, c] for c in range(3)), ko, need_m)
            assert np.array_equal(got, expect)
            assert not got[:3].any()
            seen |= set(got.ravel().tolist())
    assert seen == {True, False}
