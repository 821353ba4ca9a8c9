"""The largest scale of the tolerance box that still certifies every step of a trajectory
refused under the tolerances (bisection on a scale factor, the refused T-ranges solved
again alone).

The end of the circle of examples/paper (T in [0.06, 0.1], steps halved at most twice, a
loose accuracy: quick solves) with leg 1's leg_max cut to 0.01 above the least length that
leg must take somewhere on the path: certified nominally, refused near that T under
tolerances whose leg margin is about 0.05.  The checks draw robots in the tolerance box and
poses in the tracking box (tests/test_tolerance.py's point kinematics).
"""

import dataclasses
import json
import math
import subprocess
import sys

import numpy as np
import pytest

from critera import api
from critera.model.tolerance import (
    largest_trajectory_scale,
    refused_ranges,
    scaled,
    tolerance_record,
)
from test_tolerance import (
    EX,
    TOL,
    TRK,
    _copy_examples,
    _short_circle,
    circle_pose,
    worst_violation,
)
from tolerance_kin import rx, rz


def _tight_circle(slack):
    """The end of the short circle (T in [0.06, 0.1]) with leg 1's leg_max ``slack`` above the largest,
    over T, of the least length leg 1 takes over the φ that keep the other legs inside."""
    p = _short_circle(api.load_problem(EX / "paper" / "circle.toml"))
    # halved at most twice: a refused step is refused quickly
    p = dataclasses.replace(p, accuracy=100.0, trajectory=dataclasses.replace(
        p.trajectory, T0=0.06, dt_min=0.0025))
    r = p.robot
    phis = np.radians(np.arange(-180.0, 180.0, 0.02))
    c, s = np.cos(phis), np.sin(phis)
    worst = -math.inf
    for T in np.linspace(p.trajectory.T0, p.trajectory.T1, 21):
        C, psi, theta = circle_pose(T)
        R0 = rz(psi) @ rx(theta)
        # R·b = R0·Rz(φ)·b for every φ at once, (n, 6, 3)
        bx, by, bz = (np.asarray(r.platform, float)[:, k] for k in range(3))
        Rb = np.stack([c[:, None] * bx - s[:, None] * by, s[:, None] * bx + c[:, None] * by,
                       np.broadcast_to(bz, (len(phis), 6))], axis=-1) @ R0.T
        rho = np.linalg.norm(C + Rb - np.asarray(r.base, float), axis=-1)
        inside = np.all((rho[:, 1:] >= r.leg_min[1:] + 0.2) & (rho[:, 1:] <= r.leg_max[1:] - 0.2),
                        axis=1)
        worst = max(worst, float(rho[inside, 0].min()))
    hi = np.array(r.leg_max, float)
    hi[0] = worst + slack
    return p, dataclasses.replace(r, leg_max=hi)


def _certified(q):
    return api.solve(q).status == "ok"


def test_refused_ranges_merge_consecutive_steps():
    S = lambda t0, t1, status: type("S", (), dict(t0=t0, t1=t1, status=status))  # noqa: E731
    steps = [S(0, 1, "ok"), S(1, 2, "failed"), S(2, 2.5, "failed"), S(2.5, 3, "ok"), S(3, 4, "failed")]
    assert refused_ranges(steps) == [(1, 2.5), (3, 4)]
    assert refused_ranges(steps[:1]) == []


def test_the_bisection_solves_only_the_refused_ranges_at_each_scale():
    """With a stand-in for the solve: the refused T-ranges alone are solved, each at the
    scales of the bisection, with the tolerances scaled (rounded up), no comparison law."""
    p, r = _tight_circle(0.01)
    q = dataclasses.replace(p, robot=dataclasses.replace(r, tolerance=TOL, tracking=TRK))
    S = lambda t0, t1, status: type("S", (), dict(t0=t0, t1=t1, status=status))  # noqa: E731
    steps = [S(0.06, 0.07, "ok"), S(0.07, 0.075, "failed"), S(0.075, 0.08, "failed"),
             S(0.08, 0.09, "ok"), S(0.09, 0.1, "failed")]
    seen = []

    def certified(sub):  # certified up to a leg_length of 0.0031 (a scale of 0.31)
        seen.append((sub.trajectory.T0, sub.trajectory.T1, sub.robot.tolerance.leg_length))
        assert sub.compare == [] and sub.robot.tracking.position >= TRK.position * seen[-1][2] / 0.01
        return sub.robot.tolerance.leg_length <= 0.0031

    lo, hi = largest_trajectory_scale(q, steps, certified)
    assert (lo, hi) == (0.296875, 0.3125)
    assert {(a, b) for a, b, _ in seen} == {(0.07, 0.08), (0.09, 0.1)}
    assert seen[0][2] == 0.0 and seen[1][2] == 0.0  # the nominal robot first, on each range
    assert largest_trajectory_scale(q, [S(0.06, 0.1, "ok")], certified) is None
    assert largest_trajectory_scale(q, steps, lambda sub: False) is None


@pytest.mark.slow
def test_largest_scale_that_certifies_every_step_of_a_trajectory():
    rng = np.random.default_rng(2627)
    p, r = _tight_circle(0.01)
    nominal = api.solve(dataclasses.replace(p, robot=r))
    assert nominal.status == "ok"
    q = dataclasses.replace(p, robot=dataclasses.replace(r, tolerance=TOL, tracking=TRK))
    res = api.solve(q)
    refused = [s for s in res.steps if s.status != "ok"]
    assert refused and len(refused) < len(res.steps)
    found = largest_trajectory_scale(q, res.steps, _certified)
    assert found is not None
    lo, hi = found
    assert 0.0 < lo < hi <= 1.0 and hi - lo == 1 / 64
    # at lo the whole trajectory is certified (the steps certified under the given
    # tolerances are certified at any smaller scale), at hi it is not
    at_lo = dataclasses.replace(q, robot=scaled(q.robot, lo))
    res_lo = api.solve(at_lo)
    assert res_lo.status == "ok"
    assert api.solve(dataclasses.replace(q, robot=scaled(q.robot, hi))).status != "ok"
    # and its certificates hold for robots and poses drawn in the scaled boxes, on the
    # T-ranges that the given tolerances refused
    tol, trk = at_lo.robot.tolerance, at_lo.robot.tracking
    poses = []
    for a, b in refused_ranges(res.steps):
        for s in res_lo.steps:
            if s.t1 <= a or s.t0 >= b:
                continue
            f0, f1 = s.feasible_range
            for T in (s.t0, 0.5 * (s.t0 + s.t1), s.t1):
                C, psi, theta = circle_pose(T)
                poses += [(C, psi, theta, f - 2 * math.pi * s.turns) for f in (f0, 0.5 * (f0 + f1), f1)]
    assert poses and worst_violation(r, tol, trk, poses, rng, n=12) <= 0.0
    rec = tolerance_record(q.robot, found, "trajectory")
    assert rec["largest_scale"]["certified"] == lo
    assert rec["largest_scale"]["meaning"].startswith(f"every step certified with every "
                                                      f"tolerance and tracking error scaled by {lo:g}")


@pytest.mark.slow
def test_a_trajectory_refused_nominally_gets_no_scale():
    p, r = _tight_circle(-0.05)  # leg 1 cannot reach its length near some T at all
    q = dataclasses.replace(p, robot=dataclasses.replace(r, tolerance=TOL, tracking=TRK))
    res = api.solve(q)
    assert res.status != "ok"
    assert largest_trajectory_scale(q, res.steps, _certified) is None


@pytest.mark.slow
def test_solve_says_the_largest_scale_of_a_refused_trajectory(tmp_path):
    ex = _copy_examples(tmp_path)
    p, r = _tight_circle(0.01)
    robot = ex / "robots" / "example.toml"
    text = robot.read_text().replace("leg_max = 59.0", f"leg_max = {[float(v) for v in r.leg_max]}")
    assert text != robot.read_text()
    robot.write_text(text + "\n[tolerance]\nbase_joint = 0.004\nplatform_joint = 0.003\n"
                            "leg_length = 0.01\n")
    problem = ex / "paper" / "circle.toml"
    text = problem.read_text().replace("T = [0.0, 1.0]", "T = [0.06, 0.1]").replace(
        "dt_min = 1e-4", "dt_min = 0.0025").replace("accuracy = 10.0", "accuracy = 100.0")
    text = text[:text.index("[[compare]]")]  # no comparison laws: only the steps matter here
    problem.write_text(text + "\n[tracking]\nposition = 0.005\norientation_deg = 0.01\n")
    out = tmp_path / "c.json"
    run = subprocess.run([sys.executable, "-m", "critera", "solve", str(problem),
                          "--json", str(out)], capture_output=True, text=True)
    words = " ".join(run.stdout.split())
    t = json.loads(out.read_text())["provenance"]["tolerance"]
    lo = t["largest_scale"]["certified"]
    assert 0.0 < lo < 1.0, (run.stdout, run.stderr)
    assert f"every step certified with every tolerance and tracking error scaled by {lo:g}" in words
