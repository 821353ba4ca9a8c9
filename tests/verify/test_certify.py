"""``critera verify``'s verdicts against dense sampling of the interpolation (its own
kinematics here: R = Rz(C)·Ry(B)·Rx(A) in numpy, legs as norms, det M from the rows
(AB_i, CB_i × AB_i)): a leg leaving its limits mid-segment is caught at its line and
parameter, programs of the solver are certified, rule-based C programs get the verdicts
sampling agrees with, and the criterion's bound is above every sampled value."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from verify_sampling import S, feasible, rpy, sample

from critera.verify.program import verify_problem, verify_program

ROOT = Path(__file__).resolve().parents[2]
ROBOT = ROOT / "examples" / "robots" / "example.toml"
CIRCLE = ROOT / "examples" / "paper" / "circle.toml"


def block(q):
    return "G1 " + " ".join(f"{k}{v:.10f}" for k, v in zip("XYZABC", q))


def program(tmp_path, poses, name="p.ngc", head="(test)\nG90 G61\n"):
    path = tmp_path / name
    path.write_text(head + "".join(block(q) + "\n" for q in poses) + "M2\n")
    return path


def robot_file(tmp_path, leg_max):
    text = ROBOT.read_text().replace("leg_max = 59.0", f"leg_max = {list(leg_max)}")
    path = tmp_path / "robot.toml"
    path.write_text(text)
    return path


def load(path):
    from critera.api import default_registry, load_robot

    reg = default_registry()
    return verify_problem(load_robot(path, reg), reg)


# a segment whose ends are inside the workspace and whose middle is not: leg 2 < leg_min
Q_A = np.array([0.968, 2.236, 56.004, -0.079, 9.138, -25.574])
Q_B = np.array([-2.908, 4.603, 55.826, -2.269, 17.293, 24.899])
Q_C = np.array([-2.0, 3.0, 56.2, -1.0, 10.0, 0.0])


def check_against_sampling(result, problem, poses, lines):
    """Every segment's verdict agrees with dense sampling: proved ok → no sample breaks a
    constraint; violated → the samples inside the proved s-box all break one."""
    robot = problem.robot
    rel = problem.det_rel_min
    by_line = {d["line"]: d for d in result.details}
    for k in range(1, len(poses)):
        rho, det_n = sample(robot, poses[k - 1], poses[k])
        ok = feasible(robot, rho, det_n, rel)
        st = result.seg_status[k]
        if st == 1:
            assert ok.all(), f"line {lines[k]} proved but a sample breaks a constraint"
        elif st == -1:
            lo, hi = by_line[lines[k]]["s"]
            inside = (S >= lo) & (S <= hi)
            assert not ok[inside].any(), f"line {lines[k]}: a sample in the proved box is ok"
            assert not ok.all()
        else:  # undecided: sampling must be near a limit
            assert not ok.all() or np.min(np.abs(rho - robot.leg_min)) < 1e-3 \
                or np.min(np.abs(rho - robot.leg_max)) < 1e-3


def test_a_leg_below_leg_min_mid_segment_is_caught_at_its_line(tmp_path):
    problem = load(ROBOT)
    robot = problem.robot
    poses = [Q_C, Q_A, Q_B, Q_C]
    for q in poses:  # every block is feasible
        rho, det_n = sample(robot, q, q, np.zeros(1))
        assert feasible(robot, rho, det_n, problem.det_rel_min).all()
    rho, _ = sample(robot, Q_A, Q_B)
    assert rho.min() < robot.leg_min[0]  # …and the straight segment from A to B is not
    path = program(tmp_path, poses)
    result = verify_program(path, problem)
    assert result.status == "violated" and result.exit_code == 1
    assert result.counts == {"ok": 3, "violated": 1, "undecided": 0}
    first = result.first
    assert first["line"] == 5 and first["constraint"] == "workspace"
    leg = int(np.argmin(rho.min(axis=0))) + 1
    assert f"leg {leg} in" in first["why"] and "< leg_min 55" in first["why"]
    s_first = S[np.flatnonzero(rho[:, leg - 1] < robot.leg_min[0])[0]]
    assert s_first - 1e-3 <= first["s"][0] <= s_first
    check_against_sampling(result, problem, poses, [3, 4, 5, 6])


def test_a_leg_above_leg_max_mid_segment_is_caught(tmp_path):
    """Rotation makes a leg longer in the middle than at both ends: with that leg's
    leg_max between the two, the blocks are feasible and the segment is not."""
    q0 = np.array([0.0, 3.0, 56.0, 4.97, -0.51, 55.046])
    q1 = np.array([0.19, 2.99, 56.0, 6.094, 13.536, 86.559])
    base = load(ROBOT).robot
    rho, _ = sample(base, q0, q1)
    ends = np.maximum(rho[0], rho[-1])
    bump = rho.max(axis=0) - ends
    leg = int(np.argmax(bump))
    assert bump[leg] > 5e-3
    leg_max = [59.0] * 6
    leg_max[leg] = float(ends[leg] + bump[leg] / 2)
    problem = load(robot_file(tmp_path, leg_max))
    path = program(tmp_path, [q0, q1])
    result = verify_program(path, problem)
    assert result.status == "violated"
    d = result.first
    assert d["line"] == 4 and f"leg {leg + 1} in" in d["why"] and "> leg_max" in d["why"]
    # the box reported is where the violation starts (the first proved box)
    s_first = S[np.flatnonzero(rho[:, leg] > leg_max[leg])[0]]
    assert s_first - 1e-3 <= d["s"][0] <= s_first
    check_against_sampling(result, problem, [q0, q1], [3, 4])


@pytest.fixture(scope="module")
def circle_program(tmp_path_factory):
    from critera.api import load_problem, solve
    from critera.postsolve.gcode import build_program, write_program

    problem = load_problem(CIRCLE).with_overrides(dt=0.02)
    result = solve(problem)
    assert result.status == "ok"
    prog = build_program(problem, result, post_name="linuxcnc-genhexkins")
    path = tmp_path_factory.mktemp("circle") / "circle.ngc"
    write_program(path, prog, problem.registry.post("linuxcnc-genhexkins"))
    return problem, prog, path


def test_the_solvers_circle_program_is_certified_with_a_criterion_bound(circle_program):
    """The program of the certified circle law, verified as executed; the criterion's
    certified bound is above the point criterion at every sampled pose of the program
    (critera's point kinematics, the pose converted back to z-x-z angles)."""
    from critera.evaluation import ProblemFunctions
    from critera.kinematics import PointContext

    problem, prog, path = circle_program
    result = verify_program(path, problem, with_criterion=True, accuracy=1.0)
    assert result.status == "ok", result.details[:3]
    assert result.counts["ok"] == len(prog.blocks)
    funcs = ProblemFunctions(problem)
    ends = np.array([[b.x, b.y, b.z, *b.rpy_deg] for b in prog.blocks])
    worst = -np.inf
    for k in range(1, len(ends)):
        s = np.linspace(0, 1, 41)
        q = ends[k - 1][None] + s[:, None] * (ends[k] - ends[k - 1])[None]
        R = rpy(q)
        theta = np.arccos(np.clip(R[:, 2, 2], -1, 1))
        psi = np.arctan2(R[:, 0, 2], -R[:, 1, 2])
        phi = np.arctan2(R[:, 2, 0], R[:, 2, 1])
        pose = dict(x=q[:, 0], y=q[:, 1], z=q[:, 2], psi=psi, theta=theta, phi=phi)
        ctx = PointContext(problem.robot, pose, [100.0, 0, 900.0, 0, 0, 0], 0.0,
                           problem.det_min, problem)
        assert np.allclose(ctx.R, R, atol=1e-12)
        crit = funcs.criterion_point(ctx)
        assert np.all(crit <= result.upper[k] + 1e-9), k
        assert result.lower[k] <= crit.max() + 1e-9 + 1.0
        worst = max(worst, crit.max())
    assert worst <= result.worst["upper_bound"] <= worst + 2.0
    assert result.worst["lower_bound"] <= worst + 1e-9


def _phi_for_yaw(psi, theta, yaw):
    """The φ that makes the yaw C of ``R = Rz(ψ)·Rx(θ)·Rz(φ)`` equal ``yaw`` (radians):
    R00 = q00 cos φ + q01 sin φ, R10 = q10 cos φ + q11 sin φ with Q = Rz(ψ)·Rx(θ); the
    direction (R00, R10) must be (cos C, sin C)."""
    from critera.postsolve.gcode import rotation

    Q = rotation(psi, theta, 0.0)
    c, s = math.cos(yaw), math.sin(yaw)
    a, b = c * Q[1, 0] - s * Q[0, 0], c * Q[1, 1] - s * Q[0, 1]  # a cos φ + b sin φ = 0
    phi = math.atan2(-a, b)
    R = rotation(psi, theta, phi)
    return phi if R[0, 0] * c + R[1, 0] * s > 0 else phi + math.pi


@pytest.mark.parametrize("path, rule, value", [
    ("circle", "phi", 0.0), ("circle", "phi", 52.0), ("circle", "phi", 70.0),
    ("cone", "yaw", 0.0), ("cone", "yaw", 80.0),
])
def test_a_rule_based_C_program_against_sampling(tmp_path, path, rule, value):
    """A CAM post's rule for the sixth axis, the program written from the path alone: a
    constant φ along the circle (C follows the tool axis), or a constant yaw C along the
    cone (whose ψ turns a full revolution). The verdicts and the lines reported agree with
    dense sampling."""
    from critera.api import load_problem
    from critera.evaluation import ProblemFunctions
    from critera.postsolve.gcode import rotation, rpy_from_matrix

    problem = load_problem(CIRCLE if path == "circle" else CIRCLE.with_name("cone.toml"))
    funcs = ProblemFunctions(problem)
    T = np.linspace(0, 1, 41)
    pp = funcs.partial_pose_point(T)
    poses, prev = [], None
    for j in range(T.size):
        psi, theta = pp["psi"][j], pp["theta"][j]
        phi = math.radians(value) if rule == "phi" else \
            _phi_for_yaw(psi, theta, math.radians(value))
        prev, _ = rpy_from_matrix(rotation(psi, theta, phi), prev)
        if rule == "yaw":
            assert abs(prev[2] - value) < 1e-9
        poses.append(np.array([pp["x"][j], pp["y"][j], pp["z"][j], *prev]))
    path = program(tmp_path, poses)
    vp = verify_problem(problem.robot, problem.registry, det_min=problem.det_min)
    result = verify_program(path, vp)
    lines = list(range(3, 3 + len(poses)))
    check_against_sampling(result, vp, poses, lines)
    bad_lines = {d["line"] for d in result.details if d["status"] == "violated"}
    rho, _ = sample(vp.robot, poses[0], poses[0], np.zeros(1))
    sampled_bad = set() if np.all((rho >= 55) & (rho <= 59)) else {lines[0]}
    for k in range(1, len(poses)):
        rho, det_n = sample(vp.robot, poses[k - 1], poses[k])
        if not np.all((rho >= 55) & (rho <= 59)):
            sampled_bad.add(lines[k])
    undecided = {d["line"] for d in result.details if d["status"] == "undecided"}
    assert bad_lines <= sampled_bad <= bad_lines | undecided
    if (path, value) in (("circle", 0.0), ("cone", 0.0)):
        assert result.status == "ok"
    if (path, value) in (("circle", 70.0), ("cone", 80.0)):
        assert result.status == "violated"


def test_an_arc_that_leaves_the_workspace_and_the_chord_that_does_not(tmp_path):
    """G2 from (−11, 0) to (11, 0) around the origin passes (0, 11), where leg 5 is longer
    than leg_max; the straight G1 back is inside. Dense sampling of the arc (its angle and
    radius linear in s, from the program's I J) agrees with both verdicts, and the first
    proved box is where the sampled violation starts."""
    r = 11.0
    path = tmp_path / "arc.ngc"
    path.write_text(f"G21 G90 G17 G61\nG1 X{-r} Y0 Z56 A0 B5 C10\nG2 X{r} Y0 I{r} J0 C0\n"
                    f"G1 X{-r} C10\nM2\n")
    problem = load(ROBOT)
    robot = problem.robot
    result = verify_program(path, problem)
    assert result.status == "violated"
    assert result.seg_status.tolist() == [1, -1, 1]
    d = result.first
    assert d["line"] == 3 and d["motion"] == "G2" and "leg 5 in" in d["why"]
    # the arc, sampled: centre (0, 0), from angle π clockwise to 0; C from 10 to 0
    theta = np.pi - np.pi * S
    q = np.column_stack([r * np.cos(theta), r * np.sin(theta), np.full(S.size, 56.0),
                         np.zeros(S.size), np.full(S.size, 5.0), 10.0 * (1 - S)])
    rho = np.concatenate([sample(robot, qi, qi, np.zeros(1))[0] for qi in q])
    bad = ~np.all((rho >= robot.leg_min) & (rho <= robot.leg_max), axis=1)
    assert bad.any() and not bad[0] and not bad[-1]
    s_first = S[np.flatnonzero(bad)[0]]
    assert s_first - 1e-3 <= d["s"][0] <= s_first
    inside = (S >= d["s"][0]) & (S <= d["s"][1])
    assert bad[inside].all()
    rho_line, det_line = sample(robot, [r, 0, 56, 0, 5, 0], [-r, 0, 56, 0, 5, 10])
    assert feasible(robot, rho_line, det_line, problem.det_rel_min).all()


def test_the_tiered_classification_gives_the_full_evaluations_states():
    """The boxes are first classified on the direct enclosures alone, then the boxes not
    proved on every constraint on the full (direct ∩ centred) forms: the states are those
    of the full evaluation on every box, on boxes of segments near the singularity
    threshold (ok, violated and undecided boxes among them)."""
    from critera.api import default_registry, load_robot
    from critera.evaluation import ProblemFunctions
    from critera.verify import certify
    from critera.verify.segments import segment_context

    reg = default_registry()
    robot = load_robot(ROBOT, reg)
    funcs = ProblemFunctions(verify_problem(robot, reg, det_min=4.75e10), reg)
    rng = np.random.default_rng(3)
    t = np.linspace(0.0, 1.0, 41)
    q = np.stack([3 * np.sin(2 * np.pi * t), 3 * np.cos(2 * np.pi * t), np.full_like(t, 56.0),
                  np.full_like(t, 5.0), np.full_like(t, -0.3), 4.0 + 10 * t], axis=1)
    seg = np.repeat(np.arange(40), 4)
    lo = rng.uniform(0, 0.9, seg.size)
    hi = np.minimum(1.0, lo + rng.choice([0.5, 0.1, 0.01, 0.0], seg.size))
    known = rng.random((seg.size, len(funcs.constraints))) < 0.2
    full = certify._classify_all(funcs, segment_context(funcs, q[:-1][seg], q[1:][seg], lo, hi),
                                 known)
    tiered = certify._classify_tiered(funcs, q[:-1], q[1:], seg, lo, hi, known, None)
    assert np.array_equal(tiered, full)
    proved = np.all(full == 1, axis=1)
    assert proved.any() and not proved.all()
