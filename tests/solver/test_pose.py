"""The certified pose solver, checked by dense sampling with the point kinematics."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from critera.api import load_problem, solve
from critera.evaluation import ProblemFunctions

N_SAMPLES = 100_000


def sample_check(problem, result, n=N_SAMPLES):
    """Independent check of a certificate by sampling φ over the whole circle."""
    a = result.pose
    assert result.status == "ok", result.reason
    eps = result.accuracy
    assert a.upper_bound - a.lower_bound <= eps
    assert a.lower_bound <= a.value <= a.upper_bound
    funcs = ProblemFunctions(problem)
    phi = np.linspace(-math.pi, math.pi, n, endpoint=False)
    ctx = funcs.point_context(phi)
    feas = funcs.feasible_point(ctx)
    crit = funcs.criterion_point(ctx)
    tol = 1e-9 * max(1.0, abs(a.lower_bound))
    assert feas.any()
    assert np.all(crit[feas] >= a.lower_bound - tol), "a sampled feasible φ beats the lower bound"
    # the certified range: every sampled φ feasible, criterion ≤ UB
    lo, hi = a.phi_range
    inside = np.concatenate([[lo, hi, a.phi], np.linspace(lo, hi, 1001)])
    ctx = funcs.point_context(inside)
    assert funcs.feasible_point(ctx).all()
    assert np.all(funcs.criterion_point(ctx) <= a.upper_bound + tol)
    assert a.dropped_width < 1e-5
    return feas, crit


@pytest.fixture(scope="module")
def pose_problem(request):
    from pathlib import Path

    return load_problem(Path(__file__).resolve().parents[2] / "examples" / "paper" / "pose.toml")


@pytest.mark.parametrize("eps", [50.0, 10.0, 0.1, 0.001])
def test_spec_pose(pose_problem, eps):
    result = solve(pose_problem, accuracy=eps)
    feas, crit = sample_check(pose_problem.with_overrides(accuracy=eps), result)
    # the sampled optimum lies inside the bracket's reach: LB ≤ min ≤ UB + sampling gap
    assert result.pose.lower_bound <= crit[feas].min()
    assert crit[feas].min() <= result.pose.upper_bound + 1.0


def _problem_with_pose(base, **pose):
    from dataclasses import replace

    return replace(base, pose=replace(base.pose, **pose))


# Tilted tool axes, non-zero ψ, loads with moments; det_min chosen so that the
# singularity constraint cuts the φ-range as well as the leg limits.
OTHER_POSES = [  # (partial pose, det_min)
    (dict(x=1.0, y=-2.0, z=56.5, psi=math.radians(30), theta=math.radians(10)), 4.0e10),
    (dict(x=-2.5, y=1.5, z=55.8, psi=math.radians(-60), theta=math.radians(15)), 2.5e10),
    (dict(x=0.5, y=2.0, z=56.2, psi=math.radians(120), theta=math.radians(7)), 1.0e9),
]


@pytest.mark.parametrize("pose,det_min", OTHER_POSES)
@pytest.mark.parametrize("eps", [10.0, 0.01])
def test_tilted_poses_with_moments(pose_problem, pose, det_min, eps):
    from dataclasses import replace
    import sympy

    wrench = {"Fx": 60, "Fy": -80, "Fz": 900, "Mx": 400, "My": -250, "Mz": 150}
    prob = _problem_with_pose(pose_problem, **pose)
    prob = replace(prob, wrench=replace(prob.wrench, exprs={k: sympy.Integer(v) for k, v in wrench.items()}),
                   det_min=det_min, compare=[])
    result = solve(prob, accuracy=eps)
    feas, _ = sample_check(prob.with_overrides(accuracy=eps), result)
    # both constraints really cut the circle
    funcs = ProblemFunctions(prob)
    phi = np.linspace(-math.pi, math.pi, 20_000, endpoint=False)
    ctx = funcs.point_context(phi)
    legs_ok = np.all((ctx.rho >= 55) & (ctx.rho <= 59), axis=1)
    sing_ok = np.abs(ctx.det) >= prob.det_min
    assert (~legs_ok).any() and (legs_ok & ~sing_ok).any()


def test_infeasible_pose_reports_the_constraint(pose_problem):
    prob = _problem_with_pose(pose_problem, z=70.0)
    result = solve(prob, accuracy=1.0)
    assert result.status == "infeasible" and result.exit_code == 1
    assert "workspace" in result.reason and "leg" in result.reason


def test_cli_solve_json_and_exit_codes(tmp_path, repo):
    out = tmp_path / "r.json"
    cmd = [sys.executable, "-m", "critera", "solve", str(repo / "examples/paper/pose.toml"),
           "--accuracy", "0.1", "--json", str(out), "--quiet"]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(out.read_text())
    assert data["kind"] == "pose" and data["status"] == "ok" and data["steps"] is None
    assert set(data["pose"]) >= {"phi", "phi_range", "value", "lower_bound", "upper_bound", "boxes"}
    assert data["pose"]["upper_bound"] - data["pose"]["lower_bound"] <= 0.1
    assert isinstance(data["elapsed_s"], float) and data["accuracy"] == 0.1
    assert [c["law"] for c in data["comparisons"]] and all(c["sampled"] for c in data["comparisons"])
    bad = subprocess.run([sys.executable, "-m", "critera", "solve", str(repo / "examples/paper/pose.toml"),
                          "--accuracy", "-1"], capture_output=True, text=True)
    assert bad.returncode == 2 and "Traceback" not in bad.stderr


def test_deterministic(pose_problem):
    a = solve(pose_problem, accuracy=0.1, seed=3).to_json()
    b = solve(pose_problem, accuracy=0.1, seed=3).to_json()
    a.pop("elapsed_s"), b.pop("elapsed_s")
    assert a == b
