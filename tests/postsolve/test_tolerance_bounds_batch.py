"""``upper_bound_tolerances`` of a batch of poses (``critera.api.solve_poses``) and of a map's
points (each over its whole cell), and the singularity hint under tolerances.

Robots are drawn in the tolerance box (half of them at its corners), poses in the tracking
box of each commanded pose (and, for a map, across the point's cell, its corners among
them), φ in the certified φ-range moved within the tracking box; the criterion max |τ_i| is
computed by the point kinematics written for the tests (tests/pointkin.py), not by
critera's.  Each value must be at most the bound; zero tolerances change nothing.
"""

import csv
import dataclasses
import json
import math
import warnings
from pathlib import Path

import numpy as np
import pytest
from helpers import nategh_pose as _problem
from pointkin import box_draws, max_abs_tau_moved

from critera import api
from critera.mapping import make_grid, solve_map
from critera.mapping.run import cell_boxes
from critera.model.tolerance import Tolerance, Tracking

EX = Path(__file__).resolve().parents[2] / "examples"
TOL = Tolerance((0.05,) * 6, (0.03,) * 6, 0.02)
TRK = Tracking(0.02, 0.01)
W = np.array([1500.0, -500.0, -800.0, 0.0, 0.0, 30000.0])  # examples/nategh2009/pose.toml
COORDS = ("x", "y", "z", "psi", "theta")


def _worst(rng, robot, lo, hi, phi_range, n_robots=30, n=300):
    """The largest max |τ| over robots drawn in the tolerance box, poses drawn in the box
    ``[lo, hi]`` (5,) (a quarter at its corners) each moved within the tracking box, and φ
    drawn in ``phi_range`` (its ends among them) moved within the tracking box."""
    d = math.radians(TRK.orientation_deg)
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    worst = -math.inf
    for dA, db in zip(box_draws(rng, n_robots, np.full((6, 3), TOL.base_joint[0])),
                      box_draws(rng, n_robots, np.full((6, 3), TOL.platform_joint[0]))):
        u = rng.uniform(size=(n, 5))
        u[: n // 4] = rng.integers(0, 2, size=(n // 4, 5))
        P = lo + u * (hi - lo)
        dp = np.array(box_draws(rng, n, np.array([TRK.position] * 3 + [d] * 3)))
        t = rng.uniform(size=n)
        t[:2] = (0.0, 1.0)
        phi = phi_range[0] + t * (phi_range[1] - phi_range[0]) + dp[:, 5]
        pose = {k: P[:, j] + dp[:, j] for j, k in enumerate(COORDS)}
        worst = max(worst, float(max_abs_tau_moved(robot, dA, db, pose, phi, W).max()))
    return worst


def _poses(p):
    pp = p.pose
    return np.array([[pp.x + dx, pp.y + dy, pp.z, pp.psi + da, pp.theta]
                     for dx, dy, da in [(0, 0, 0), (8, -5, 0), (-6, 4, 0.03), (3, 9, -0.04),
                                        (-10, -10, 0.02), (5, 0, 0.05)]])


@pytest.mark.parametrize("kernel", ["numpy", "compiled"])
def test_batch_bounds_hold_for_every_robot_and_pose(monkeypatch, kernel):
    """Each certified pose of a batch: robots in the tolerance box at poses in the tracking
    box and φ in its range have their criterion below its ``upper_bound_tolerances``,
    which the box's robots do reach above the nominal UB; the JSON carries it."""
    monkeypatch.setenv("CRITERA_KERNEL", kernel)
    rng = np.random.default_rng(21)
    p = _problem(TOL, TRK)
    poses = _poses(p)
    answers = api.solve_poses(p, poses)
    above = 0
    for bp, pose in zip(answers, poses):
        assert bp.status == "ok", bp.reason
        u = bp.upper_bound_tolerances
        assert u is not None and u >= bp.upper_bound
        assert bp.to_json()["upper_bound_tolerances"] == u
        worst = _worst(rng, p.robot, pose, pose, bp.phi_range)
        assert worst <= u
        above += worst > bp.upper_bound
    assert above >= 3  # the bound is not the nominal one


def test_batch_bound_of_one_pose_is_solve_s():
    """The batch's bound at the problem's own pose is that of ``solve`` within a little (the
    same enclosures on the same kind of pieces; the ranges may differ within ε)."""
    p = _problem(TOL, TRK)
    (bp,) = api.solve_poses(p, _poses(p)[:1])
    a = api.solve(p).pose
    assert abs(bp.upper_bound_tolerances - a.upper_bound_tolerances) <= 2 * p.accuracy


def test_batch_without_tolerances_unchanged():
    """Zero tolerances give the nominal answers exactly, with no bound and no JSON key."""
    p0, z = _problem(None, None), _problem(Tolerance(), Tracking())
    poses = _poses(p0)[:3]
    a, b = api.solve_poses(p0, poses), api.solve_poses(z, poses)
    for x, y in zip(a, b):
        assert x.to_json() == y.to_json()
        assert x.upper_bound_tolerances is None and "upper_bound_tolerances" not in x.to_json()


#: cells of 20 × 20 mm (the cell matters) and of 1 × 1 mm (the tolerances matter)
GRIDS = {"wide": {"x": "40:80:3", "y": "-60:-20:3"}, "fine": {"x": "59:61:3", "y": "-41:-39:3"}}


@pytest.mark.parametrize("kernel", ["numpy", "compiled"])
@pytest.mark.parametrize("cells", sorted(GRIDS))
def test_map_bounds_hold_across_each_cell(monkeypatch, kernel, cells):
    """Each map point's ``upper_bound_tolerances`` holds for robots in the tolerance box at
    poses drawn across its whole cell (its corners included) moved within the tracking
    box, at φ in the point's range.  Wide cells: somewhere the drawn values pass the bound
    of the grid pose alone (the batch's); fine cells: they pass the nominal UB."""
    monkeypatch.setenv("CRITERA_KERNEL", kernel)
    rng = np.random.default_rng(22)
    p = _problem(TOL, TRK)
    grid = make_grid(p.pose, GRIDS[cells])
    res = solve_map(p, grid)
    at_points = api.solve_poses(p, grid.poses())
    lo, hi = cell_boxes(grid)
    rows = res.rows()
    past_point = past_nominal = 0
    for i, (pt, row) in enumerate(zip(res.points, rows)):
        assert pt.phi_range is not None
        u = row["upper_bound_tolerances"]
        assert u is not None and u == res.upper_bound_tolerances[i] and u >= pt.upper_bound
        worst = _worst(rng, p.robot, lo[i], hi[i], pt.phi_range)
        assert worst <= u
        past_point += worst > at_points[i].upper_bound_tolerances
        past_nominal += worst > pt.upper_bound
    if cells == "wide":
        assert past_point >= 1
    else:
        assert past_nominal == len(rows)
    assert json.loads(json.dumps(res.to_json()))["points"][0]["upper_bound_tolerances"] == rows[0][
        "upper_bound_tolerances"]


def test_map_without_tolerances_has_no_bound(tmp_path):
    """Without tolerances (none, or all zero) the map's rows, JSON and CSV have no
    ``upper_bound_tolerances``, and zero tolerances give the same rows."""
    from critera.report.map_report import map_csv_rows

    grid_spec = {"x": "59:61:2", "y": "-40:-40:1"}
    a = solve_map(_problem(None, None), make_grid(_problem(None, None).pose, grid_spec))
    z = _problem(Tolerance(), Tracking())
    b = solve_map(z, make_grid(z.pose, grid_spec))
    assert a.upper_bound_tolerances is None and b.upper_bound_tolerances is None
    ra, rb = a.rows(), b.rows()
    assert ra == rb and all("upper_bound_tolerances" not in r for r in ra)
    assert "upper_bound_tolerances" not in next(iter(map_csv_rows(["x", "y"], ra)))


def test_map_command_writes_and_prints_the_bound(tmp_path):
    """``critera map`` on the shipped nategh2009 pose (joints ±0.02, tracking ±0.01): the
    CSV has the column after ``upper_bound``, the JSON the key, the summary the range."""
    import subprocess
    import sys

    out_csv, out_json = tmp_path / "m.csv", tmp_path / "m.json"
    run = subprocess.run([sys.executable, "-m", "critera", "map",
                          str(EX / "nategh2009" / "pose.toml"), "--x", "59:61:3",
                          "--csv", str(out_csv), "--json", str(out_json)],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert "UB over the tolerance box and the cell: from " in run.stdout
    head, *rows = list(csv.reader(out_csv.open()))
    assert head[head.index("upper_bound") + 1] == "upper_bound_tolerances"
    doc = json.loads(out_json.read_text())
    for r, p in zip(rows, doc["points"]):
        u = p["upper_bound_tolerances"]
        assert u is not None and u >= p["upper_bound"]
        assert float(r[head.index("upper_bound_tolerances")]) == u


def _best_det_n(p):
    from critera.evaluation import ProblemFunctions

    funcs = ProblemFunctions(p)
    phi = np.linspace(-math.pi, math.pi, 7201)
    ctx = funcs.point_context(phi)
    legs = np.all((ctx.rho >= p.robot.cert_leg_min) & (ctx.rho <= p.robot.cert_leg_max), axis=1)
    return float(np.max(np.where(legs, np.abs(ctx.det_n), 0.0)))


def test_singularity_hint_samples_the_corners_of_the_boxes():
    """A threshold above every sampled |det J_n|: the refusal's hint says it sampled the
    corners of the tolerance and tracking boxes under tolerances (and not without), and
    the largest value it reports is below the nominal robot's (a corner robot is worse)."""
    import re

    base = _problem(None, None)
    q = dataclasses.replace(base, det_min=0.0, det_rel_min=_best_det_n(base) * 1.01,
                            accuracy=1e6, width_min=1e-4)
    nominal = api.solve(q)
    tol = api.solve(dataclasses.replace(q, robot=dataclasses.replace(
        q.robot, tolerance=TOL, tracking=TRK)))
    pat = r"the largest \|det J_n\| with the legs within limits is ([\d.e+-]+) at"
    assert "sampled: the largest" in nominal.reason and "corners" not in nominal.reason
    assert "sampled (the worst of the nominal robot and 16 robots at corners of the " \
           "tolerance and tracking boxes)" in tol.reason
    v0 = float(re.search(pat, nominal.reason).group(1))
    v1 = float(re.search(pat, tol.reason).group(1))
    assert v1 < v0


def test_map_bound_left_empty_where_the_load_depends_on_the_pose():
    """The cone's load depends on ψ and θ: no box of poses is bounded, every point's
    ``upper_bound_tolerances`` is None (not a bound of the grid pose alone) and the
    summary says why."""
    import io

    from rich.console import Console

    from critera.mapping.run import pose_problem_at
    from critera.report.map_report import print_map_summary

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        p = api.load_problem(EX / "paper" / "cone.toml")
    p = dataclasses.replace(p, robot=dataclasses.replace(p.robot, tracking=Tracking(0.01, 0.005)))
    q = pose_problem_at(p, 0.3)
    res = solve_map(q, make_grid(q.pose, {"x": "-1:1:3"}))
    assert any(pt.phi_range is not None for pt in res.points)
    assert res.upper_bound_tolerances == [None] * 3
    assert all(r["upper_bound_tolerances"] is None for r in res.rows())
    out = io.StringIO()
    print_map_summary(Console(file=out, width=200), res.to_json())
    assert ("UB over the tolerance box and the cell: none (boxes of poses need a load that "
            "does not depend on the pose)") in out.getvalue()
