"""Joint limits over the tolerance box of the joints and the tracking box of the pose.

Robots are drawn inside the tolerance box (corners included) and poses inside the tracking
box; their joint cosines are computed here by point kinematics written in the test
(R = Rz(ψ)·Rx(θ)·Rz(φ), AB_i = C + R·b_i − A_i, cos = u_i·â_i at the base, u_i·(R·p̂_i) at
the platform), independently of critera's kinematics and of the plugin's point check.  The
plugin's enclosures must contain every one of them, and a box it classifies as within the
limits must have every drawn robot within them.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import critera_joint_limits as J
from critera.evaluation import ProblemFunctions
from critera.intervals import compare
from critera.model.problem import PartialPose
from critera.model.tolerance import Tolerance, Tracking

TOL = Tolerance((0.05,) * 6, (0.03,) * 6, 0.02)
TRK = Tracking(0.02, 0.01)


def _rz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _rx(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def cosines(A, b, C, psi, theta, phi, base_axis, platform_axis):
    """``(base, platform)`` cosines (6,) each of the robot ``A``, ``b`` at the pose."""
    R = _rz(psi) @ _rx(theta) @ _rz(phi)
    AB = np.asarray(C) + b @ R.T - A
    u = AB / np.linalg.norm(AB, axis=1, keepdims=True)
    a = base_axis / np.linalg.norm(base_axis, axis=1, keepdims=True)
    p = platform_axis / np.linalg.norm(platform_axis, axis=1, keepdims=True)
    return np.sum(u * a, axis=1), np.sum(u * (p @ R.T), axis=1)


def _draws(rng, n, half):
    half = np.asarray(half, float)
    return [half * (rng.choice([-1.0, 1.0], size=half.shape) if k < n // 2
                    else rng.uniform(-1.0, 1.0, size=half.shape)) for k in range(n)]


@pytest.fixture
def tilted(examples, with_robot, data):
    from critera.api import load_problem

    problem = with_robot(load_problem(examples / "paper" / "pose.toml"),
                         data / "example_joints_per_leg.toml")
    return dataclasses.replace(problem, pose=PartialPose(1.0, -2.0, 56.5, psi=0.3, theta=0.15))


def _toleranced(problem, tol, trk):
    return dataclasses.replace(problem, robot=dataclasses.replace(problem.robot, tolerance=tol,
                                                                  tracking=trk))


def test_enclosures_contain_every_robot_and_pose_of_the_boxes(tilted):
    p = _toleranced(tilted, TOL, TRK)
    funcs = ProblemFunctions(p)
    B = funcs.backend
    rng = np.random.default_rng(7)
    n = 60
    w = 10.0 ** rng.uniform(-6, -1, n)
    c = rng.uniform(-math.pi, math.pi, n)
    lo, hi = c - w / 2, c + w / 2
    ictx = funcs.interval_context(B.wrap(lo, hi), B.wrap(np.zeros(n), np.zeros(n)))
    ivs = J.interval_cosines(ictx)
    cls = J.classify(ictx)
    nominal = J.interval_cosines(ProblemFunctions(tilted).interval_context(
        B.wrap(lo, hi), B.wrap(np.zeros(n), np.zeros(n))))
    cfg = J.joint_config(p.robot)
    cos_max = {k: np.cos(np.radians(cfg.max_deg[k])) for k in ("base", "platform")}
    pp = p.pose
    C0 = np.array([pp.x, pp.y, pp.z])
    A0, b0 = np.asarray(p.robot.base, float), np.asarray(p.robot.platform, float)
    d = math.radians(TRK.orientation_deg)
    for kind in ("base", "platform"):  # the tolerances widen the enclosures
        assert np.all(np.asarray(ivs[kind].lo) < np.asarray(nominal[kind].lo))
        assert np.all(np.asarray(ivs[kind].hi) > np.asarray(nominal[kind].hi))
    draws = 0
    for dA, db in zip(_draws(rng, 16, np.full((6, 3), 0.05)), _draws(rng, 16, np.full((6, 3), 0.03))):
        for dC, da in zip(_draws(rng, 3, np.full(3, TRK.position)), _draws(rng, 3, np.full(3, d))):
            for k in range(n):
                phi = lo[k] + rng.choice([0.0, 1.0, rng.uniform()]) * (hi[k] - lo[k])
                got = dict(zip(("base", "platform"), cosines(
                    A0 + dA, b0 + db, C0 + dC, pp.psi + da[0], pp.theta + da[1], phi + da[2],
                    cfg.axis["base"], cfg.axis["platform"])))
                for kind, v in got.items():
                    assert np.all(np.asarray(ivs[kind].lo)[k] - 1e-13 <= v), (kind, k)
                    assert np.all(v <= np.asarray(ivs[kind].hi)[k] + 1e-13), (kind, k)
                within = all(np.all(got[kind] >= cos_max[kind]) for kind in got)
                if cls[k] == compare.TRUE:
                    assert within, k
                if cls[k] == compare.FALSE:
                    assert not within, k
                draws += 1
    assert draws == 16 * 3 * n


def test_a_joint_near_its_limit_is_refused_under_the_tolerances(tilted):
    """A box proved within the limits for the nominal robot, whose margin to a limit is
    smaller than what the tolerances can move the joint, is no longer proved."""
    funcs = ProblemFunctions(tilted)
    B = funcs.backend
    phi = np.linspace(-math.pi, math.pi, 721)
    ctx = funcs.point_context(phi, 0.0)
    cfg = J.joint_config(tilted.robot)
    gap = np.min(np.concatenate([J.point_cosines(ctx)[k] - np.cos(np.radians(cfg.max_deg[k]))[None, :]
                                 for k in ("base", "platform")], axis=1), axis=1)
    # thin φ-boxes within the limits by a margin of the cosine between 1e-5 and 1e-3
    near = np.flatnonzero((gap > 1e-5) & (gap < 1e-3))
    assert near.size, "the test needs poses near a limit"
    box = (B.wrap(phi[near], phi[near]), B.wrap(np.zeros(near.size), np.zeros(near.size)))
    assert np.all(J.classify(funcs.interval_context(*box)) == compare.TRUE)
    tol = _toleranced(tilted, Tolerance((0.05,) * 6, (0.05,) * 6, 0.0), Tracking(0.02, 0.01))
    cls = J.classify(ProblemFunctions(tol).interval_context(*box))
    assert np.all(cls == compare.UNDECIDED)


def test_zero_tolerances_change_nothing(tilted):
    zero = _toleranced(tilted, Tolerance(), Tracking())
    rng = np.random.default_rng(3)
    lo = rng.uniform(-3.0, 3.0, 50)
    hi = lo + 10.0 ** rng.uniform(-6, -1, 50)
    out = []
    for p in (tilted, zero):
        funcs = ProblemFunctions(p)
        B = funcs.backend
        ictx = funcs.interval_context(B.wrap(lo, hi), B.wrap(np.zeros(50), np.zeros(50)))
        out.append((J.interval_cosines(ictx), J.classify(ictx)))
    assert np.array_equal(out[0][1], out[1][1])
    for kind in out[0][0]:
        assert np.array_equal(np.asarray(out[0][0][kind].lo), np.asarray(out[1][0][kind].lo))
        assert np.array_equal(np.asarray(out[0][0][kind].hi), np.asarray(out[1][0][kind].hi))
