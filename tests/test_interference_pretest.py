"""The cheap first tests of the leg interference enclosures: the distance between the
axis-aligned boxes that hold two legs' pieces (or a leg and the platform cylinder) over a
box of φ is a lower bound of the legs' distance at every φ of the box; the classification
and the interval bounds keep their meaning (checked against distances computed here)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from critera.api import load_problem
from critera.builtin.leg_gaps import (
    axis_from_pose,
    cylinder_box,
    keepout_gaps,
    pair_box_gaps,
    pair_gaps,
)
from critera.evaluation import ProblemFunctions
from critera.intervals import Interval

import pytest

DATA = Path(__file__).parent / "data" / "interference"
PAIRS = [(i, j) for i in range(6) for j in range(i + 1, 6)]


def _segment_distance(p0, p1, q0, q1, steps=401):
    """Distance between segments (n, 3): the least over a fine grid of one segment of the
    exact point-to-segment distance (an upper estimate, within the grid's spacing)."""
    s = np.linspace(0.0, 1.0, steps)[None, :, None]
    x = p0[:, None, :] + s * (p1 - p0)[:, None, :]
    d = q1 - q0
    t = np.clip(np.einsum("nsk,nk->ns", x - q0[:, None, :], d) / np.einsum("nk,nk->n", d, d)[:, None],
                0.0, 1.0)
    y = q0[:, None, :] + t[..., None] * d[:, None, :]
    return np.linalg.norm(x - y, axis=-1).min(axis=1)


def _legs(robot, ctx):
    A = np.broadcast_to(robot.base, (ctx.n, 6, 3))
    Bp = ctx.C[:, None, :] + np.einsum("njk,ik->nij", ctx.R, robot.platform)
    return A, Bp


def _boxes(funcs, widths):
    lo = np.concatenate([np.arange(-np.pi, np.pi - w, w) for w in widths])
    w = np.concatenate([np.full(len(np.arange(-np.pi, np.pi - w, w)), w) for w in widths])
    return lo, lo + w, funcs.interval_context(Interval(lo, lo + w), Interval(np.zeros_like(lo)))


def _with_zones(problem, u):
    """The problem with every pair checked from ``u`` of the legs' length off both ends."""
    robot = problem.robot
    legs = dataclasses.replace(robot.legs, joint_zone=u * float(np.min(robot.leg_min)),
                               zones={p: (True, True) for p in PAIRS})
    return dataclasses.replace(problem, robot=dataclasses.replace(robot, legs=legs))


def _check_pairs(problem, u):
    funcs = ProblemFunctions(problem)
    robot = funcs.problem.robot
    lo_phi, hi_phi, ictx = _boxes(funcs, (0.4, 0.05, 0.003))
    first = pair_box_gaps(ictx)
    need = robot.legs.radius[[i for i, _ in PAIRS]] + robot.legs.radius[[j for _, j in PAIRS]] \
        + robot.legs.clearance
    glo, ghi = pair_gaps(ictx, skip_upper=need)
    full_lo, full_hi = pair_gaps(ictx)
    assert np.all(glo <= full_hi + 1e-9) and np.all(full_lo <= ghi + 1e-9)
    for a in np.linspace(0.0, 1.0, 9):
        ctx = funcs.point_context(lo_phi + a * (hi_phi - lo_phi))
        A, Bp = _legs(robot, ctx)
        for p, (i, j) in enumerate(PAIRS):
            ui = u * np.min(robot.leg_min) / robot.leg_min[i] if u else 0.0
            uj = u * np.min(robot.leg_min) / robot.leg_min[j] if u else 0.0
            P0, P1 = A[:, i] + ui * (Bp[:, i] - A[:, i]), A[:, i] + (1 - ui) * (Bp[:, i] - A[:, i])
            Q0, Q1 = A[:, j] + uj * (Bp[:, j] - A[:, j]), A[:, j] + (1 - uj) * (Bp[:, j] - A[:, j])
            d = _segment_distance(P0, P1, Q0, Q1)
            # the grid's estimate is at most the true distance plus half a grid step of
            # the longer piece; a lower bound above the estimate by more is wrong
            slack = 0.5 * np.linalg.norm(P1 - P0, axis=1) / 400 + 1e-9
            assert np.all(first[:, p] <= d + slack), (i, j)
            assert np.all(glo[:, p] <= d + slack), (i, j)
    return first, need


@pytest.mark.slow
def test_pair_box_gaps_bound_the_pairs_distances_from_below():
    first, need = _check_pairs(load_problem(DATA / "pose.toml"), 0.0)
    # the test proves something: many (box, pair) entries clear by the boxes alone, on
    # narrow boxes and on wide ones
    assert (first >= need).mean() > 0.3
    assert np.any(first > 0) and np.all(first >= 0)


@pytest.mark.slow
def test_pair_box_gaps_of_pieces_off_the_joints():
    first, need = _check_pairs(_with_zones(load_problem(DATA / "pose.toml"), 0.15), 0.15)
    assert (first >= need).mean() > 0.3


def test_cylinder_box_holds_the_housing():
    funcs = ProblemFunctions(load_problem(DATA / "pose.toml"))
    robot = funcs.problem.robot
    (ko,) = robot.keepouts
    lo_phi, hi_phi, ictx = _boxes(funcs, (0.5, 0.02))
    clo, chi = cylinder_box(ictx.B, *axis_from_pose(ictx), ko)  # (n, 1, 3)
    h = np.linspace(ko.start, ko.stop, 7)
    ang = np.linspace(0.0, 2 * np.pi, 25)
    disc = np.stack([np.cos(ang), np.sin(ang), np.zeros_like(ang)], axis=-1) * ko.radius
    for a in np.linspace(0.0, 1.0, 7):
        ctx = funcs.point_context(lo_phi + a * (hi_phi - lo_phi))
        for z in h:
            pts = ctx.C[:, None, :] + np.einsum("njk,mk->nmj", ctx.R, disc + [0.0, 0.0, z])
            assert np.all(pts >= clo - 1e-9) and np.all(pts <= chi + 1e-9)


@pytest.mark.slow
def test_housing_lower_bounds_with_the_first_test():
    """The housing's lower bounds (the boxes' test, then the full bound where it does not
    prove the leg clear) stay below each leg's distance to the housing, sampled here."""
    funcs = ProblemFunctions(load_problem(DATA / "pose.toml"))
    robot = funcs.problem.robot
    (ko,) = robot.keepouts
    lo_phi, hi_phi, ictx = _boxes(funcs, (0.5, 0.05, 0.004))
    ((lo, hi),) = keepout_gaps(ictx, skip_upper=True)
    ((flo, fhi),) = keepout_gaps(ictx)
    assert np.all(lo <= fhi + 1e-9) and np.all(flo <= hi + 1e-9)
    need = robot.legs.radius + robot.legs.clearance
    assert 0.05 < (lo >= need).mean() < 1.0
    s = np.linspace(0, 1, 801)
    for a in np.linspace(0.0, 1.0, 7):
        ctx = funcs.point_context(lo_phi + a * (hi_phi - lo_phi))
        A, Bp = _legs(robot, ctx)
        w = ctx.R[:, :, 2]
        P = A[:, :, None, :] + s[None, None, :, None] * (Bp - A)[:, :, None, :]
        D = P - ctx.C[:, None, None, :]
        hh = np.einsum("nisk,nk->nis", D, w)
        rad = np.sqrt(np.maximum(np.einsum("nisk,nisk->nis", D, D) - hh * hh, 0.0))
        d = np.hypot(np.maximum(rad - ko.radius, 0),
                     np.maximum.reduce([ko.start - hh, hh - ko.stop, np.zeros_like(hh)])).min(axis=2)
        slack = 0.5 * np.linalg.norm(Bp - A, axis=-1) / 800 + 1e-9
        assert np.all(lo <= d + slack)


@pytest.mark.parametrize("name", ["examples/paper/circle.toml", "examples/mm_hexapod/pocket.toml",
                                  "tests/data/interference/pose.toml"])
def test_the_point_check_of_the_pairs_is_the_comparison_of_the_distances(name):
    """The point check (two cheap lower bounds first, the distances only for the pairs they
    leave close) says what comparing every pair's distance with its need says, at random
    poses and with needs set around the distances found (the close calls)."""
    from critera.builtin.leg_points import pair_distances, pair_need, pairs_clear

    problem = load_problem(Path(__file__).parents[1] / name)
    rng = np.random.default_rng(7)
    phi = rng.uniform(-np.pi, np.pi, 6000)
    T = rng.uniform(0.0, 1.0, phi.size) if problem.trajectory is not None else None
    ctx = ProblemFunctions(problem).point_context(phi, T)
    d = pair_distances(ctx)
    for q in (None, 0.05, 0.3, 0.6):
        robot = problem.robot
        if q is not None:  # legs as thick as the q-quantile of the distances: close calls
            r = 0.5 * float(np.quantile(d, q)) - 0.5 * robot.legs.clearance
            robot = dataclasses.replace(robot, legs=dataclasses.replace(
                robot.legs, radius=np.full(6, max(r, 1e-3))))
        ctx_r = ProblemFunctions(dataclasses.replace(problem, robot=robot)).point_context(phi, T)
        expect = np.all(pair_distances(ctx_r) >= pair_need(robot), axis=1)
        got = pairs_clear(ctx_r)
        assert np.array_equal(got, expect)
        assert 0 < expect.sum() or q is not None


def test_the_compiled_leg_boxes_and_their_gaps_are_the_numpy_floats():
    """The compiled kernel's leg boxes and pairs' box distances (leg_checks.h) are the
    floats of the numpy code (_piece_boxes over whole legs, box_distance), NaN, infinite,
    signed-zero, point and touching boxes included."""
    from critera.builtin import leg_gaps as lg
    from critera.builtin.leg_points import _PAIRS
    from critera.kernel import kernel
    from critera.kernel.legs import box_pair_gaps, leg_boxes

    if kernel() is None or not hasattr(kernel(), "leg_boxes"):
        pytest.skip("the compiled kernel is not in use")
    rng = np.random.default_rng(1)
    n = 3000
    A = rng.normal(size=(6, 3)) * 10
    c = rng.normal(size=(n, 6, 6)) * 20
    w = rng.uniform(0, 2, size=(n, 6, 6))
    w[::7] = 0.0
    lo, hi = c - w, c + w
    lo[5, 2, 1], hi[9, 3, 0], lo[11, 0, 2] = np.nan, np.inf, -np.inf
    lo[10], hi[10] = -0.0, 0.0
    got = leg_boxes(lo, hi, A)
    ref = lg._piece_boxes(A, lo[:, :, :3], hi[:, :, :3], np.zeros(6), np.ones(6))
    assert all(np.array_equal(g, r, equal_nan=True) for g, r in zip(got, ref))
    Plo, Phi = (v.copy() for v in ref)
    Plo[20:40], Phi[20:40] = Plo[20:40, :1], Phi[20:40, :1]  # every leg in one box
    Phi[40:60, :, 0] = Plo[40:60, :, 0].max(axis=1, keepdims=True)  # touching along x
    gaps = box_pair_gaps(Plo, Phi, _PAIRS)
    expect = lg.box_distance(Plo[:, PAIR_I], Phi[:, PAIR_I], Plo[:, PAIR_J], Phi[:, PAIR_J])
    assert np.array_equal(gaps, expect)
    assert 0.3 < (gaps > 0).mean() < 1.0 and not gaps[20:40].any()


PAIR_I = np.array([i for i, _ in PAIRS])
PAIR_J = np.array([j for _, j in PAIRS])
