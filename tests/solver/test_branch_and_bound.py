"""The branch-and-bound loop on stub bounders: what it may and may not claim."""

import math
from dataclasses import replace

import numpy as np
import pytest

from critera.intervals import compare
from critera.solver.bounding import BoxBounds
from critera.solver.frontier import Frontier
from critera.solver.pose import branch_and_bound
from critera.solver.upper import UpperBoundFinder


class StubBounder:
    """Boxes of positive width are undecided; degenerate boxes are feasible with C = 10."""

    constraints = [object()]

    def __init__(self):
        self.evaluated = 0

    def __call__(self, lo, hi, T_lo, T_hi, known=None):
        n = lo.size
        self.evaluated += n
        point = lo == hi
        status = np.where(point, compare.TRUE, compare.UNDECIDED).astype(np.int8)
        L = np.where(point, 10.0, 0.0)
        U = np.where(point, 10.0, np.inf)
        return BoxBounds(status, L, U, np.full(n, -1), status[:, None].copy())


def test_all_slivers_is_not_claimed_closed():
    lo, hi = np.array([0.3]), np.array([0.3 + 5e-8])
    out = branch_and_bound(Frontier(lo, hi, 1), StubBounder(), UpperBoundFinder(None, 0),
                           eps=1.0, width_min=1e-7, T_lo=0.0, T_hi=0.0)
    assert out.best_range is not None and out.upper_bound == 10.0
    assert out.status == "not_closed"
    assert not math.isfinite(out.lower_bound) or out.lower_bound <= out.upper_bound
    assert out.dropped_width > 0


class InfeasibleStub(StubBounder):
    """Every box certainly violates constraint 0 (a: left half) or 1 (b: right half)."""

    constraints = [object(), object()]

    def __call__(self, lo, hi, T_lo, T_hi, known=None):
        n = lo.size
        self.evaluated += n
        left = hi <= 0.5
        cls = np.ones((n, 2), np.int8)
        cls[left, 0] = compare.FALSE
        cls[~left, 1] = compare.FALSE
        status = cls.min(axis=1)
        return BoxBounds(status, np.zeros(n), np.ones(n), np.argmin(cls, axis=1), cls)


def test_infeasible_reason_shares_between_constraints():
    from types import SimpleNamespace

    from critera.solver.pose import _no_feasible_reason

    lo, hi = np.array([0.0, 0.5]), np.array([0.5, 1.0])
    out = branch_and_bound(Frontier(lo, hi, 2), InfeasibleStub(), UpperBoundFinder(None, 0),
                           eps=1.0, width_min=1e-7, T_lo=0.0, T_hi=0.0)
    assert out.status == "infeasible" and out.best_range is None
    reason = _no_feasible_reason(out, ["workspace", "singularity"], SimpleNamespace(det_min=1e9), 1e-7)
    assert "workspace 50%" in reason and "singularity 50%" in reason


def test_architecturally_singular_robot_does_not_crash(repo):
    """Similar base and platform hexagons: singular for every pose; a clear answer, no crash."""
    from critera.api import load_problem, solve

    p = load_problem(repo / "examples" / "paper" / "pose.toml")
    robot = replace(p.robot, base=p.robot.platform.copy())
    prob = replace(p, robot=robot, pose=replace(p.pose, z=57.0), compare=[])
    result = solve(prob, accuracy=1.0)
    assert result.status in ("infeasible", "partial")
    assert result.reason
