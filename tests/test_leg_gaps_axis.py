"""critera.builtin.leg_gaps's batched steps give the intervals of their step-by-step
forms, bit for bit: the tool axis from a fixed pose's angles (axis_from_pose), evaluated
once and broadcast, shared by the contexts of one problem's batches; the points along
the legs (_along), the three components in one operation; the box of a cylinder
(cylinder_box), its three coordinates in one operation each."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from critera.api import load_problem
from critera.builtin import leg_gaps
from critera.evaluation import ProblemFunctions
from critera.intervals import Interval

POSE = Path(__file__).resolve().parents[1] / "examples" / "paper" / "pose.toml"


def _context(funcs, n, offset=0.0):
    lo = np.linspace(-np.pi, np.pi, n, endpoint=False) + offset
    return funcs.interval_context(Interval(lo, lo + 2 * np.pi / n), Interval(np.zeros(n)))


def test_axis_once_is_the_axis_box_by_box():
    funcs = ProblemFunctions(load_problem(POSE))
    ictx = _context(funcs, 37)
    B, n = ictx.B, ictx.n
    C, W = leg_gaps.axis_from_pose(ictx)
    col = lambda iv: leg_gaps._bcast(B, iv, n)  # noqa: E731
    W_boxes = leg_gaps._axis_of(B, col(ictx.pose["psi"]), col(ictx.pose["theta"]))
    for got, want in zip(W, W_boxes):
        assert got.lo.shape == (n, 1)
        assert np.array_equal(got.lo, want.lo) and np.array_equal(got.hi, want.hi)
    for k, name in enumerate(("x", "y", "z")):
        assert np.array_equal(C[k].lo, np.full((n, 1), ictx.pose[name].lo[0]))


def test_axis_shared_between_batches_and_not_aliased():
    funcs = ProblemFunctions(load_problem(POSE))
    a, b = _context(funcs, 5), _context(funcs, 9, 0.1)
    assert a.shared is b.shared
    _, Wa = leg_gaps.axis_from_pose(a)
    keys = [k for k in a.shared if isinstance(k, tuple) and k[0] == "leg_gaps.pose_axis"]
    assert len(keys) == 1
    Wa[0].lo[...] = np.nan  # the caller's arrays are its own: the cache is untouched
    _, Wb = leg_gaps.axis_from_pose(b)
    assert Wb[0].lo.shape == (9, 1) and not np.isnan(Wb[0].lo).any()
    assert len([k for k in b.shared if isinstance(k, tuple) and k[0] == "leg_gaps.pose_axis"]) == 1


def test_along_is_component_by_component():
    B = ProblemFunctions(load_problem(POSE)).backend
    rng = np.random.default_rng(3)
    for shape in ((7, 6), (15,), (1, 15), (40, 15)):
        m = shape[-1]
        A = rng.normal(size=(m, 3)) * 0.3
        f = rng.uniform(0, 1, m)
        AB = []
        for _ in range(3):
            lo = rng.normal(size=shape)
            AB.append(B.wrap(lo, lo + rng.uniform(0, 1e-3, shape)))
        got = leg_gaps._along(B, A, tuple(AB), f)
        for k in range(3):
            want = B.add(leg_gaps._exact(B, A[:, k]), B.mul(AB[k], leg_gaps._exact(B, f)))
            assert got[k].lo.shape == shape
            assert np.array_equal(got[k].lo, want.lo) and np.array_equal(got[k].hi, want.hi)


def test_cylinder_box_is_coordinate_by_coordinate():
    problem = load_problem(POSE)
    funcs = ProblemFunctions(problem)
    ictx = _context(funcs, 23)
    B = ictx.B
    rng = np.random.default_rng(5)
    C = tuple(B.wrap(v, v + 1e-4) for v in rng.normal(size=(3, 23, 1)))
    W = tuple(B.wrap(v, v + 1e-4) for v in rng.normal(size=(3, 23, 1)))
    for ko in problem.robot.keepouts:
        lo, hi = leg_gaps.cylinder_box(B, C, W, ko)
        assert lo.shape == (23, 1, 3) and lo.flags.c_contiguous
        R = leg_gaps._exact(B, np.array([[ko.radius]]))
        for k in range(3):
            e0 = B.add(C[k], B.mul(W[k], leg_gaps._exact(B, np.array([[ko.start]]))))
            e1 = B.add(C[k], B.mul(W[k], leg_gaps._exact(B, np.array([[ko.stop]]))))
            assert np.array_equal(lo[..., k], B.sub(B.min(e0, e1), R).lo)
            assert np.array_equal(hi[..., k], B.add(B.max(e0, e1), R).hi)
