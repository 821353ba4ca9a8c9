"""The leg_interference and keepout constraints: robot tables, certified classification
against dense sampling, a pose solve where interference limits φ, failure reasons.

The reference distances are computed here by methods of this file: two segments by the
least of their candidate pieces (the interior critical point when it lies in the unit
square, and the four end-point-to-segment distances); a segment to the housing cylinder
by dense sampling along the segment (an upper estimate of the distance).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from critera.api import load_problem, solve
from critera.errors import InputError
from critera.evaluation import ProblemFunctions
from critera.intervals import Interval
from critera.intervals import compare
from critera.model.robot import load_robot

DATA = Path(__file__).parent / "data" / "interference"
PAIRS = [(i, j) for i in range(6) for j in range(i + 1, 6)]


# ---------------------------------------------------------------------- references
def _point_segment(x, q0, q1):
    d = q1 - q0
    e = np.einsum("...k,...k", d, d)
    t = np.clip(np.einsum("...k,...k", x - q0, d) / e, 0.0, 1.0)
    return np.linalg.norm(x - q0 - t[..., None] * d, axis=-1)


def segment_distance(p0, p1, q0, q1):
    """Distance between segments (floats (..., 3)): the least over the candidate pieces."""
    cands = [_point_segment(p0, q0, q1), _point_segment(p1, q0, q1),
             _point_segment(q0, p0, p1), _point_segment(q1, p0, p1)]
    d1, d2, r = p1 - p0, q1 - q0, p0 - q0
    dot = lambda a, b: np.einsum("...k,...k", a, b)  # noqa: E731
    a, b, e, c, f = dot(d1, d1), dot(d1, d2), dot(d2, d2), dot(d1, r), dot(d2, r)
    den = a * e - b * b
    with np.errstate(all="ignore"):
        s, t = (b * f - c * e) / den, (a * f - b * c) / den
    inside = (den > 1e-12 * a * e) & (s >= 0) & (s <= 1) & (t >= 0) & (t <= 1)
    x = p0 + np.nan_to_num(s)[..., None] * d1 - q0 - np.nan_to_num(t)[..., None] * d2
    cands.append(np.where(inside, np.linalg.norm(x, axis=-1), np.inf))
    return np.min(cands, axis=0)


def legs_of(robot, ctx):
    """Base and platform joints of every leg at each pose, (n, 6, 3) each, from R and C."""
    A = np.broadcast_to(robot.base, (ctx.n, 6, 3))
    Bp = ctx.C[:, None, :] + np.einsum("njk,ik->nij", ctx.R, robot.platform)
    return A, Bp


def pair_clear(robot, ctx):
    """(n, 15) bool: each pair at least r_i + r_j + clearance apart."""
    A, Bp = legs_of(robot, ctx)
    r, c = robot.legs.radius, robot.legs.clearance
    out = []
    for i, j in PAIRS:
        d = segment_distance(A[:, i], Bp[:, i], A[:, j], Bp[:, j])
        out.append(d >= r[i] + r[j] + c)
    return np.stack(out, axis=1)


def housing_distance(robot, ctx, ko):
    """(n, 6): an upper estimate of each leg's distance to the housing (dense sampling)."""
    A, Bp = legs_of(robot, ctx)
    w = ctx.R[:, :, 2]  # the tool axis
    s = np.linspace(0, 1, 801)
    P = A[:, :, None, :] + s[None, None, :, None] * (Bp - A)[:, :, None, :]
    D = P - ctx.C[:, None, None, :]
    h = np.einsum("nisk,nk->nis", D, w)
    rad = np.sqrt(np.maximum(np.einsum("nisk,nisk->nis", D, D) - h * h, 0.0))
    out = np.hypot(np.maximum(rad - ko.radius, 0), np.maximum.reduce([ko.start - h, h - ko.stop,
                                                                       np.zeros_like(h)]))
    return out.min(axis=2)


def classify_phi_boxes(funcs, name, lo, hi):
    ictx = funcs.interval_context(Interval(lo, hi), Interval(np.zeros_like(lo)))
    (c,) = [c for c in funcs.constraints if c.name == name]
    return np.asarray(c.classify(ictx))


# ---------------------------------------------------------------------- robot tables
def test_legs_table_is_read():
    robot = load_robot(DATA / "legs_robot.toml")
    assert np.allclose(robot.legs.radius, 2.25) and robot.legs.clearance == 0.5
    (ko,) = robot.keepouts
    assert (ko.frame, ko.kind, ko.radius, ko.start, ko.stop) == ("platform", "cylinder", 3, -12, 6)


BAD = [
    ("[legs]\ndiameter = [1, 2]\n", "list of 6", 2),
    ("[legs]\ndiameter = -1\n", "'diameter' must be > 0", 2),
    ("[legs]\ndiameter = 2\nclerance = 1\n", "did you mean 'clearance'", 3),
    ("[[keepout]]\nframe = \"base\"\nbox = { min = [0, 0, 0], max = [1, 1, 1] }\n",
     "need the legs' diameters", 1),
    ("[legs]\ndiameter = 2\n[[keepout]]\nframe = \"platform\"\nbox = { min = [0, 0, 0], max = [1, 1, 1] }\n",
     "a box is fixed to the base", 5),
    ("[legs]\ndiameter = 2\n[[keepout]]\nframe = \"platform\"\ncylinder = { radius = 1, from = 2, to = 1 }\n",
     "smaller than 'to'", 5),
    ("[legs]\ndiameter = 2\n[[keepout]]\nframe = \"tool\"\ncylinder = { radius = 1, from = 0, to = 1 }\n",
     "frame = \"platform\" or \"base\"", 4),
]


@pytest.mark.parametrize("extra, message, line", BAD)
def test_bad_tables_are_positioned_errors(tmp_path, extra, message, line):
    head = (DATA / "legs_robot.toml").read_text().split("[legs]")[0]
    path = tmp_path / "robot.toml"
    path.write_text(head + extra)
    with pytest.raises(InputError) as e:
        load_robot(path)
    assert message in str(e.value)
    assert e.value.line == head.count("\n") + line


def test_shared_joints_need_a_joint_zone(tmp_path):
    text = (Path(__file__).parents[1] / "examples" / "robots" / "genhexkins.toml").read_text()
    text = text.split("\n# The legs as bodies")[0] + "\nlegs = { diameter = 2 }\n"
    path = tmp_path / "robot.toml"
    path.write_text(text)
    with pytest.raises(InputError, match="joint_zone"):
        load_robot(path)


# ---------------------------------------------------------------------- certified vs sampled
def test_pair_classification_agrees_with_dense_sampling():
    """Over φ-boxes tiling the circle at a pose where legs cross for some φ: every box
    proved clear has every sampled φ clear, every box proved colliding has every sampled φ
    colliding, and both verdicts occur."""
    funcs = ProblemFunctions(load_problem(DATA / "pose.toml"))
    robot = funcs.problem.robot
    edges = np.linspace(-np.pi, np.pi, 361)
    state = classify_phi_boxes(funcs, "leg_interference", edges[:-1], edges[1:])
    u = np.linspace(0, 1, 17)
    phi = (edges[:-1, None] + u[None, :] * np.diff(edges)[:, None]).ravel()
    clear = pair_clear(robot, funcs.point_context(phi)).all(axis=1).reshape(-1, 17)
    assert np.all(clear[state == compare.TRUE])
    assert not np.any(clear[state == compare.FALSE])
    assert (state == compare.TRUE).sum() > 100 and (state == compare.FALSE).sum() > 20
    # the legs cross (distance 0) somewhere on the circle
    A, Bp = legs_of(robot, funcs.point_context(phi))
    assert segment_distance(A[:, 0], Bp[:, 0], A[:, 1], Bp[:, 1]).min() < 1e-2


@pytest.mark.slow
def test_keepout_classification_agrees_with_dense_sampling(tmp_path):
    text = (DATA / "legs_robot.toml").read_text().replace(
        "radius = 3, from = -12, to = 6", "radius = 3, from = -30, to = -20")
    (tmp_path / "robot.toml").write_text(text)
    pose = (DATA / "pose.toml").read_text().replace('"legs_robot.toml"', '"robot.toml"').replace(
        '"../../../criteria_files', f'"{Path(__file__).parents[1]}/criteria_files')
    (tmp_path / "pose.toml").write_text(pose)
    funcs = ProblemFunctions(load_problem(tmp_path / "pose.toml"))
    robot = funcs.problem.robot
    edges = np.linspace(-np.pi, np.pi, 181)
    state = classify_phi_boxes(funcs, "keepout", edges[:-1], edges[1:])
    u = np.linspace(0, 1, 9)
    phi = (edges[:-1, None] + u[None, :] * np.diff(edges)[:, None]).ravel()
    need = robot.legs.radius + robot.legs.clearance
    d = housing_distance(robot, funcs.point_context(phi), robot.keepouts[0])
    clear = np.all(d >= need, axis=1).reshape(-1, 9)
    assert np.all(clear[state == compare.TRUE])
    assert not np.any(clear[state == compare.FALSE])
    assert (state == compare.TRUE).sum() > 10 and (state == compare.FALSE).sum() > 10


def test_pose_where_interference_limits_phi():
    """Criterion -φ: the largest φ that is feasible.  The certified φ is clear by dense
    sampling, and it is at the sampled edge of the clear set, inside the workspace."""
    problem = load_problem(DATA / "pose_max_phi.toml")
    result = solve(problem)
    lo, hi = result.pose.phi_range
    funcs = ProblemFunctions(problem)
    robot = problem.robot
    phi = np.linspace(lo, hi, 5)
    assert pair_clear(robot, funcs.point_context(phi)).all()
    dense = np.radians(np.arange(0.0, 120.0, 0.01))
    ctx = funcs.point_context(dense)
    workspace = np.all((ctx.rho >= robot.leg_min) & (ctx.rho <= robot.leg_max), axis=1)
    clear = pair_clear(robot, ctx).all(axis=1)
    edge = dense[np.argmax(~clear)]  # the first sampled φ > 0 with two legs too close
    assert workspace[np.searchsorted(dense, edge) + 100]  # the workspace goes on beyond it
    assert hi < edge and edge - hi < np.radians(0.02)


def test_failure_reason_names_the_pair():
    funcs = ProblemFunctions(load_problem(DATA / "pose.toml"))
    ctx = funcs.point_context(np.radians([95.0]))
    (c,) = [c for c in funcs.constraints if c.name == "leg_interference"]
    assert not c.point(ctx)[0]
    text = c.explain(ctx, 0)
    clear = pair_clear(funcs.problem.robot, ctx)[0]
    worst = [f"legs {i + 1} and {j + 1}" for (i, j), ok in zip(PAIRS, clear) if not ok]
    assert worst and worst[0] in text


def test_tool_axis_from_the_legs_encloses_the_true_axis():
    """The enclosure of C and of the tool axis from the leg vectors alone (what bounds the
    housing on a controller's segment) holds the values from R and C, over φ-boxes."""
    from critera.builtin.leg_gaps import axis_from_legs, leg_vectors

    funcs = ProblemFunctions(load_problem(DATA / "pose.toml"))
    edges = np.linspace(-1.5, 1.5, 601)
    ictx = funcs.interval_context(Interval(edges[:-1], edges[1:]), Interval(np.zeros(600)))
    C, W = axis_from_legs(ictx, leg_vectors(ictx))
    u = np.linspace(0, 1, 7)
    for k, a in enumerate(u):
        phi = edges[:-1] + a * np.diff(edges)
        ctx = funcs.point_context(phi)
        for c in range(3):
            for iv, true in ((W[c], ctx.R[:, c, 2]), (C[c], ctx.C[:, c])):
                lo, hi = np.asarray(iv.lo).ravel(), np.asarray(iv.hi).ravel()
                assert np.all((lo <= true) & (true <= hi))
                assert np.all(hi - lo < 0.1)  # and it is narrow on narrow boxes


def test_a_pose_infeasible_by_interference_names_the_pair(tmp_path):
    """Low enough (z = 53.5) the legs are within limits only for φ where two legs are too
    close: the pose is infeasible, and the reason names the constraint and a pair that
    the dense sampling of this file finds too close at the φ it gives."""
    text = (DATA / "pose.toml").read_text().replace("z = 56.0", "z = 53.5").replace(
        '"legs_robot.toml"', f'"{DATA / "legs_robot.toml"}"').replace(
        '"../../../criteria_files', f'"{Path(__file__).parents[1]}/criteria_files')
    (tmp_path / "pose.toml").write_text(text)
    problem = load_problem(tmp_path / "pose.toml")
    result = solve(problem)
    assert result.status == "infeasible"
    reason = result.reason
    assert reason.startswith("leg_interference: violated for every φ")
    m = re.search(r"φ ≈ (-?[\d.]+)°: legs (\d) and (\d) are", reason)
    assert m, reason
    phi, i, j = float(m.group(1)), int(m.group(2)) - 1, int(m.group(3)) - 1
    funcs = ProblemFunctions(problem)
    clear = pair_clear(problem.robot, funcs.point_context(np.radians([phi])))[0]
    assert not clear[PAIRS.index((i, j))]


@pytest.mark.slow
def test_map_limiting_names_the_interference():
    """The measuring batch solve behind `critera map` (its `limiting` column): at the tilted
    pose of examples/nategh2009/legs.toml the constraint that rules out the most φ is
    leg_interference, and the width each constraint is proved to rule out is at most the
    measure of the φ where dense sampling (this file's routines) finds it violated."""
    from critera.api import solve_poses

    problem = load_problem(Path(__file__).parents[1] / "examples" / "nategh2009" / "legs.toml")
    p = problem.pose
    (bp,) = solve_poses(problem, [[p.x, p.y, p.z, p.psi, p.theta]], measure=True)
    assert bp.limiting == "leg_interference"
    robot = problem.robot
    phi = np.linspace(-np.pi, np.pi, 14401)[:-1]
    ctx = ProblemFunctions(problem).point_context(phi)
    pairs_bad = ~pair_clear(robot, ctx).all(axis=1)
    need = robot.legs.radius + robot.legs.clearance
    housing_bad = ~np.all(housing_distance(robot, ctx, robot.keepouts[0]) >= need, axis=1)
    step = 2 * np.pi / phi.size
    slack = 4 * step  # a sampled run's two ends
    assert bp.ruled_out["leg_interference"] <= pairs_bad.sum() * step + slack
    assert bp.ruled_out["keepout"] <= housing_bad.sum() * step + slack
    both = bp.ruled_out["leg_interference"] + bp.ruled_out["keepout"]
    assert both <= (pairs_bad | housing_bad).sum() * step + 2 * slack
    assert bp.ruled_out["leg_interference"] > 0.8 * pairs_bad.sum() * step


def test_solve_prints_what_rules_phi_out():
    """`critera solve` of a pose of a robot with legs as bodies prints the φ each
    constraint is proved to rule out; at examples/nategh2009/legs.toml leg_interference
    and keepout cut it (the legs' lengths do not: no 'workspace' there)."""
    from click.testing import CliRunner

    from critera.cli import main

    path = Path(__file__).parents[1] / "examples" / "nategh2009" / "legs.toml"
    out = CliRunner().invoke(main, ["solve", str(path)], catch_exceptions=False).output
    (row,) = [ln for ln in out.splitlines() if "φ ruled out by (proved)" in ln]
    m = re.search(r"leg_interference ([\d.]+)°, keepout ([\d.]+)°", row)
    assert m and float(m.group(1)) > 150 and float(m.group(2)) > 50, row
    assert "workspace" not in row
