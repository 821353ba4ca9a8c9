"""``cond`` and ``cond_max`` over the tolerance box of the joints and the tracking box of the
pose: the bounds over the boxes contain the condition number of every robot drawn in the
tolerance box (corners included) at every pose drawn in the tracking box, computed here by
point kinematics written in the test (R = Rz(ψ)·Rx(θ)·Rz(φ), AB_i = C + R·b_i − A_i,
row i of J⁻¹ = [AB_i, CB_i × AB_i] / ρ_i, ``numpy.linalg.cond(·, "fro")``), independently
of critera's kinematics; the constraint is refused where the tolerances can break it."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

import critera_dexterity as D
from critera.api import load_problem
from critera.evaluation import ProblemFunctions
from critera.intervals import compare
from critera.model.tolerance import Tolerance, Tracking

SLACK = 1e-9
TOL = Tolerance((0.05,) * 6, (0.03,) * 6, 0.02)
TRK = Tracking(0.02, 0.01)


def _rz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _rx(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def cond(A, b, C, psi, theta, phi):
    R = _rz(psi) @ _rx(theta) @ _rz(phi)
    CB = b @ R.T
    AB = np.asarray(C) + CB - A
    rho = np.linalg.norm(AB, axis=1)
    Jinv = np.hstack([AB, np.cross(CB, AB)]) / rho[:, None]
    return float(np.linalg.cond(Jinv, "fro"))


def _draws(rng, n, half):
    half = np.asarray(half, float)
    return [half * (rng.choice([-1.0, 1.0], size=half.shape) if k < n // 2
                    else rng.uniform(-1.0, 1.0, size=half.shape)) for k in range(n)]


def _problem(examples, tol, trk, cond_max=None):
    p = load_problem(examples / "paper" / "pose.toml")
    if cond_max is not None:
        p = dataclasses.replace(p, extra={"dexterity": {"cond_max": cond_max}})
    return dataclasses.replace(p, robot=dataclasses.replace(p.robot, tolerance=tol, tracking=trk))


def _context(funcs, lo, hi):
    B = funcs.backend
    return funcs.interval_context(B.wrap(lo, hi), B.wrap(np.zeros(lo.size), np.zeros(lo.size)))


PHI_LO = np.radians(np.array([-60.0, -20.0, 5.0, 30.0, 120.0]))
PHI_HI = PHI_LO + np.radians(np.array([1.0, 0.01, 0.5, 2.0, 0.001]))


def test_bounds_over_the_boxes_contain_every_robot_and_pose(examples):
    p = _problem(examples, TOL, TRK)
    ictx = _context(ProblemFunctions(p), PHI_LO, PHI_HI)
    lo, hi = D.cond_bounds(ictx.actual)
    n_lo, n_hi = D.cond_bounds(ictx)
    assert np.all(np.isfinite(hi)) and np.all(lo < n_lo) and np.all(hi > n_hi)
    q = D.cond_interval(ictx.actual)  # the quantity in the criterion over the boxes
    assert np.array_equal(np.asarray(q.lo), lo) and np.array_equal(np.asarray(q.hi), hi)
    rng = np.random.default_rng(11)
    pp = p.pose
    C0 = np.array([pp.x, pp.y, pp.z])
    A0, b0 = np.asarray(p.robot.base, float), np.asarray(p.robot.platform, float)
    d = math.radians(TRK.orientation_deg)
    seen_above_nominal = False
    for dA, db in zip(_draws(rng, 20, np.full((6, 3), 0.05)), _draws(rng, 20, np.full((6, 3), 0.03))):
        for dC, da in zip(_draws(rng, 3, np.full(3, TRK.position)), _draws(rng, 3, np.full(3, d))):
            for k in range(PHI_LO.size):
                for t in (0.0, 1.0, rng.uniform()):
                    phi = PHI_LO[k] + t * (PHI_HI[k] - PHI_LO[k])
                    c = cond(A0 + dA, b0 + db, C0 + dC, pp.psi + da[0], pp.theta + da[1], phi + da[2])
                    assert lo[k] * (1 - SLACK) <= c <= hi[k] * (1 + SLACK), (k, c, lo[k], hi[k])
                    seen_above_nominal |= c > n_hi[k]
    assert seen_above_nominal  # the nominal bounds would not have held


def test_cond_max_refused_where_the_tolerances_can_break_it(examples):
    nominal = ProblemFunctions(_problem(examples, None, None))
    ictx = _context(nominal, PHI_LO, PHI_HI)
    n_lo, n_hi = D.cond_bounds(ictx)
    toleranced = _problem(examples, TOL, TRK)
    a_lo, a_hi = D.cond_bounds(_context(ProblemFunctions(toleranced), PHI_LO, PHI_HI).actual)
    k = 1
    cmax = float(n_hi[k] + 0.5 * (a_hi[k] - n_hi[k]))  # above the nominal, below the actual bound
    for tol, trk, want in ((None, None, compare.TRUE), (TOL, TRK, compare.UNDECIDED)):
        funcs = ProblemFunctions(_problem(examples, tol, trk, cond_max=cmax))
        constraint = funcs.registry.constraints["cond_max"]
        got = constraint.classify(_context(funcs, PHI_LO[k:k + 1], PHI_HI[k:k + 1]))
        assert got.tolist() == [want]


def test_zero_tolerances_change_nothing(examples):
    a = D.cond_bounds(_context(ProblemFunctions(_problem(examples, None, None)), PHI_LO, PHI_HI))
    z = _context(ProblemFunctions(_problem(examples, Tolerance(), Tracking())), PHI_LO, PHI_HI)
    assert z.actual is z
    b = D.cond_bounds(z.actual)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
