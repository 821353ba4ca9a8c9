"""Geometric tolerances ([tolerance] in the robot file) and tracking error ([tracking] in the
problem file): the leg-length limits certified with a margin that covers every robot within
the tolerances at every pose within the tracking box.

The checks draw robots in the tolerance box (its corners included) and poses in the tracking
box, and compute the legs by point kinematics written here (R = Rz(ψ)·Rx(θ)·Rz(φ),
AB_i = C + R·b_i − A_i), independently of critera's kinematics.
"""

import dataclasses
import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from critera import api
from critera.errors import InputError
from critera.model.tolerance import NOMINAL_ONLY, Tolerance, Tracking
from tolerance_kin import rx, ry, rz

REPO = Path(__file__).resolve().parent.parent
EX = REPO / "examples"


# -- independent point kinematics ---------------------------------------------------------

def legs(base, platform, C, psi, theta, phi):
    R = rz(psi) @ rx(theta) @ rz(phi)
    return np.linalg.norm(np.asarray(C) + platform @ R.T - base, axis=1)


def circle_pose(T):
    """examples/paper/circle.mpl, written out: a circle of radius 3 at z = 56, θ = 5°."""
    return (np.array([3 * math.sin(2 * math.pi * T), 3 * math.cos(2 * math.pi * T), 56.0]),
            0.0, math.radians(5.0))


def _draws(rng, n, half):
    """n draws in [−half, half] (broadcast shape of half): the first few at random
    corners, the rest uniform."""
    half = np.asarray(half, float)
    out = []
    for k in range(n):
        if k < n // 2:
            out.append(half * rng.choice([-1.0, 1.0], size=half.shape))
        else:
            out.append(half * rng.uniform(-1.0, 1.0, size=half.shape))
    return out


def worst_violation(robot, tol, trk, poses, rng, n=60):
    """The largest amount (> 0: a violation) by which a real leg leaves [leg_min, leg_max]
    over ``n`` robots drawn in the tolerance box, each at ``poses`` moved within the
    tracking box, with the leg-length offset at ±leg_length."""
    A0, b0 = np.asarray(robot.base, float), np.asarray(robot.platform, float)
    ta = np.asarray(tol.base_joint, float)[:, None] * np.ones((6, 3))
    tb = np.asarray(tol.platform_joint, float)[:, None] * np.ones((6, 3))
    d = math.radians(trk.orientation_deg)
    worst = -math.inf
    for dA, db in zip(_draws(rng, n, ta), _draws(rng, n, tb)):
        A, b = A0 + dA, b0 + db
        for C, psi, theta, phi in poses:
            for dC, da in zip(_draws(rng, 4, np.full(3, trk.position)),
                              _draws(rng, 4, np.full(3, d))):
                rho = legs(A, b, C + dC, psi + da[0], theta + da[1], phi + da[2])
                for s in (-1.0, 1.0):
                    real = rho + s * tol.leg_length
                    worst = max(worst, float(np.max(real - robot.leg_max)),
                                float(np.max(robot.leg_min - real)))
    return worst


# -- files --------------------------------------------------------------------------------

def _copy_examples(tmp_path):
    """The examples and criteria in ``tmp_path``, the genhexkins robot and problems without
    their shipped ``[tolerance]`` and ``[tracking]``: the nominal files that the tests here
    add their own tables to."""
    shutil.copytree(EX, tmp_path / "examples")
    shutil.copytree(REPO / "criteria_files", tmp_path / "criteria_files")
    ex = tmp_path / "examples"
    _drop_table(ex / "robots" / "genhexkins.toml", "tolerance")
    for name in ("pose", "pocket"):
        _drop_table(ex / "genhexkins" / f"{name}.toml", "tracking")
    return ex


def _drop_table(path, name):
    """``path`` without its table ``[name]``: the header and the key lines after it, up to the
    first blank line, comment or table header."""
    lines, out, inside = path.read_text().splitlines(keepends=True), [], False
    for line in lines:
        s = line.strip()
        if s == f"[{name}]":
            inside = True
            continue
        if inside and (not s or s.startswith(("#", "["))):
            inside = False
        if not inside:
            out.append(line)
    text = "".join(out)
    assert f"[{name}]" not in text and text != path.read_text(), (path, name)
    path.write_text(text)


def _append(path, text):
    path.write_text(path.read_text() + "\n" + text)


def test_tolerance_and_tracking_read_and_margin(tmp_path):
    ex = _copy_examples(tmp_path)
    _append(ex / "robots" / "genhexkins.toml", "[tolerance]\njoint = 0.002\nleg_length = 0.001\n")
    _append(ex / "genhexkins" / "pose.toml", "[tracking]\nposition = 0.001\norientation_deg = 0.005\n")
    p = api.load_problem(ex / "genhexkins" / "pose.toml")
    r = p.robot
    assert r.tolerance == Tolerance((0.002,) * 6, (0.002,) * 6, 0.001)
    assert r.tracking == Tracking(0.001, 0.005)
    # the margin, computed here: √3·(ta + tb + tp) + 3δ|b_i| + e
    b = np.linalg.norm(np.asarray(r.platform, float), axis=1)
    m = math.sqrt(3) * 0.005 + 3 * math.radians(0.005) * b + 0.001
    assert np.all(r.leg_margin >= m) and np.all(r.leg_margin <= m * (1 + 1e-12))
    assert np.all(r.cert_leg_min >= r.leg_min + m * (1 - 1e-12))
    assert np.all(r.cert_leg_max <= r.leg_max - m * (1 - 1e-12))
    # per-joint lists
    _append(ex / "robots" / "example.toml",
            "[tolerance]\nbase_joint = [0, 0.1, 0, 0, 0, 0]\nplatform_joint = 0.01\n")
    rb = api.load_problem(ex / "paper" / "pose.toml").robot
    assert rb.tolerance.base_joint == (0, 0.1, 0, 0, 0, 0)
    assert rb.tolerance.platform_joint == (0.01,) * 6
    assert rb.leg_margin[1] > rb.leg_margin[0] > 0 and rb.tracking is None


@pytest.mark.parametrize("table, message, at", [
    ("[tolerance]\njoint = -1\n", "'joint' must be >= 0", "joint = -1"),
    ("[tolerance]\njont = 0.1\n", "unknown key 'jont' in [tolerance] (did you mean 'joint'?)", "jont"),
    ("[tolerance]\njoint = 0.1\nbase_joint = 0.1\n", "sets both 'joint' and 'base_joint'", "base_joint"),
    ("[tolerance]\nbase_joint = [1, 2, 3]\n", "one number or a list of 6", "base_joint"),
    ("[tolerance]\nplatform_joint = [0, 0, 0, 0, 0, \"a\"]\n", "'platform_joint' of joint 6 must be a number", "platform_joint"),
    ("[tolerance]\njoint = [0.1, 0.1, 0.1, 0.1, 0.1, 0.1]\n", "'joint' must be one number", "joint"),
    ("[tolerance]\nleg_length = 3.0\n", "the tolerances leave leg 1 no stroke", "[tolerance]"),
])
def test_tolerance_errors(tmp_path, table, message, at):
    ex = _copy_examples(tmp_path)
    robot = ex / "robots" / "example.toml"  # leg_min 55, leg_max 59: a margin of 3 is too much
    _append(robot, table)
    with pytest.raises(InputError) as e:
        api.load_problem(ex / "paper" / "pose.toml")
    assert message in str(e.value)
    lines = robot.read_text().splitlines()
    assert at in lines[e.value.line - 1], (e.value.line, lines[e.value.line - 1])


@pytest.mark.parametrize("table, message, at", [
    ("[tracking]\nposition = -0.1\n", "'position' (a ± tracking error) must be >= 0", "position"),
    ("[tracking]\norientation = 0.1\n", "unknown key 'orientation' in [tracking]", "orientation"),
    ("[tracking]\nposition = \"x\"\n", "'position' must be a number", "position"),
    ("[tracking]\nposition = 2.5\n", "the tolerances leave leg 1 no stroke", "[tracking]"),
    ("tracking = 1\n", "must be a table", "tracking"),
])
def test_tracking_errors(tmp_path, table, message, at):
    ex = _copy_examples(tmp_path)
    problem = ex / "paper" / "pose.toml"
    text = problem.read_text()
    if not table.startswith("["):
        text = table + text
    else:
        text = text + "\n" + table
    problem.write_text(text)
    with pytest.raises(InputError) as e:
        api.load_problem(problem)
    assert message in str(e.value)
    lines = problem.read_text().splitlines()
    assert at in lines[e.value.line - 1], (e.value.line, lines[e.value.line - 1])


# -- zero tolerances: today's answers -------------------------------------------------------

def _answers(result):
    if result.kind == "pose":
        a = result.pose
        return (result.status, a.phi, a.phi_range, a.lower_bound, a.upper_bound, a.boxes)
    return [(s.status, s.t0, s.t1, s.phi, s.phi_range, s.lower_bound, s.upper_bound,
             s.feasible_range, s.optimal_range, s.boxes) for s in result.steps]


def _short_circle(p):
    return dataclasses.replace(p, trajectory=dataclasses.replace(p.trajectory, T1=0.1),
                               compare=[])


def test_zero_tolerances_give_todays_answers(tmp_path):
    ex = _copy_examples(tmp_path)
    nominal = [api.load_problem(ex / "genhexkins" / "pose.toml"),
               _short_circle(api.load_problem(ex / "paper" / "circle.toml"))]
    for robot in ("genhexkins", "example"):
        _append(ex / "robots" / f"{robot}.toml", "[tolerance]\njoint = 0\nleg_length = 0.0\n")
    _append(ex / "genhexkins" / "pose.toml", "[tracking]\nposition = 0\norientation_deg = 0\n")
    _append(ex / "paper" / "circle.toml", "[tracking]\nposition = 0.0\n")
    zero = [api.load_problem(ex / "genhexkins" / "pose.toml"),
            _short_circle(api.load_problem(ex / "paper" / "circle.toml"))]
    for a, b in zip(nominal, zero):
        assert b.robot.tolerance is not None and not b.robot.has_tolerances
        assert np.array_equal(b.robot.cert_leg_min, a.robot.leg_min)
        assert np.array_equal(b.robot.cert_leg_max, a.robot.leg_max)
        assert _answers(api.solve(a)) == _answers(api.solve(b))


# -- refused under tolerances, the leg named ------------------------------------------------

def _tight_pose_problem(slack):
    """The genhexkins pose with leg k's leg_max ``slack`` above the least length leg k takes
    over φ (sampled finely, then refined): certified nominally only near that φ."""
    p = api.load_problem(EX / "genhexkins" / "pose.toml")
    # the nominal robot (without the shipped file's [tolerance] and [tracking])
    r = dataclasses.replace(p.robot, tolerance=None, tracking=None)
    p = dataclasses.replace(p, compare=[], robot=r)
    C = np.array([p.pose.x, p.pose.y, p.pose.z])
    phis = np.linspace(-math.pi, math.pi, 20001)
    rho = np.array([legs(r.base, r.platform, C, p.pose.psi, p.pose.theta, f) for f in phis])
    k = 2  # leg 3
    j = int(np.argmin(rho[:, k]))
    hi = np.array(r.leg_max, float)
    hi[k] = float(rho[j, k]) + slack
    pose = (C, p.pose.psi, p.pose.theta)
    return p, dataclasses.replace(r, leg_max=hi), k, pose


def test_certified_nominally_refused_under_tolerances_leg_named():
    p, r, k, _ = _tight_pose_problem(0.01)
    nominal = api.solve(dataclasses.replace(p, robot=r))
    assert nominal.status == "ok"
    tol = dataclasses.replace(r, tolerance=Tolerance(leg_length=0.02))
    refused = api.solve(dataclasses.replace(p, robot=tol))
    assert refused.status == "infeasible"
    assert f"leg {k + 1}" in refused.reason and "tolerance margin 0.02" in refused.reason


# -- every ok certificate holds for every robot and pose in the boxes -----------------------

TOL = Tolerance((0.004,) * 6, (0.003,) * 6, 0.01)
TRK = Tracking(0.005, 0.01)


def test_pose_certificate_holds_in_the_tolerance_box():
    rng = np.random.default_rng(26)
    p, r, k, (C, psi, theta) = _tight_pose_problem(0.2)  # room for the margin (~0.05)
    robot = dataclasses.replace(r, tolerance=TOL, tracking=TRK)
    res = api.solve(dataclasses.replace(p, robot=robot))
    assert res.status == "ok"
    lo, hi = res.pose.phi_range
    poses = [(C, psi, theta, f) for f in (lo, hi, res.pose.phi)]
    assert worst_violation(r, TOL, TRK, poses, rng) <= 0.0
    # the check can fail: at the edge of where the nominal robot is certified, the
    # tolerance box holds robots whose leg leaves its stroke
    nominal = api.solve(dataclasses.replace(p, robot=r, accuracy=1e-3))
    edge = [(C, psi, theta, f) for f in _edge_phis(r, C, psi, theta, k)]
    assert nominal.status == "ok"
    assert worst_violation(r, TOL, TRK, edge, rng) > 0.0


def _edge_phis(r, C, psi, theta, k):
    """φ where leg k is at its leg_max (nominally), by bisection on the sampled crossing."""
    phis = np.linspace(-math.pi, math.pi, 20001)
    g = np.array([legs(r.base, r.platform, C, psi, theta, f)[k] for f in phis]) - r.leg_max[k]
    out = []
    for j in np.flatnonzero(np.sign(g[:-1]) != np.sign(g[1:])):
        a, b = phis[j], phis[j + 1]
        for _ in range(60):
            m = 0.5 * (a + b)
            gm = legs(r.base, r.platform, C, psi, theta, m)[k] - r.leg_max[k]
            if np.sign(gm) == np.sign(g[j]):
                a = m
            else:
                b = m
        out.append(a if g[j] <= 0 else b)  # the side where the leg is within its limit
    return out


def test_trajectory_certificates_hold_in_the_tolerance_box():
    """The circle with leg 1's stroke cut so that it bounds the certified φ-ranges: every φ
    of each ok step's feasible range (ends and middle) at the step's ends and middle, for
    robots and poses drawn in the boxes, keeps every leg within its limits."""
    rng = np.random.default_rng(2026)
    p = _short_circle(api.load_problem(EX / "paper" / "circle.toml"))
    r = p.robot
    # leg 1's largest length over T at each φ; cut leg_max to 0.4 above its least value
    Ts = np.linspace(p.trajectory.T0, p.trajectory.T1, 11)
    phis = np.linspace(-math.pi, math.pi, 721)
    worst = []
    for f in phis:
        worst.append(max(legs(r.base, r.platform, *circle_pose(T), f)[0] for T in Ts))
    hi = np.array(r.leg_max, float)
    hi[0] = min(hi[0], float(np.min(worst)) + 0.4)
    cut = dataclasses.replace(r, leg_max=hi)
    robot = dataclasses.replace(cut, tolerance=TOL, tracking=TRK)
    res = api.solve(dataclasses.replace(p, robot=robot))
    ok = [s for s in res.steps if s.status == "ok"]
    assert len(ok) >= len(res.steps) // 2
    poses = []
    for s in ok:
        a, b = s.feasible_range
        for T in (s.t0, 0.5 * (s.t0 + s.t1), s.t1):
            C, psi, theta = circle_pose(T)
            poses += [(C, psi, theta, f - 2 * math.pi * s.turns) for f in (a, 0.5 * (a + b), b)]
    assert worst_violation(cut, TOL, TRK, poses, rng, n=12) <= 0.0
    # and without the margin the same check fails (the ranges reach leg 1's limit)
    res0 = api.solve(dataclasses.replace(p, robot=cut))
    poses0 = []
    for s in res0.steps:
        if s.status == "ok":
            a, b = s.feasible_range
            C, psi, theta = circle_pose(s.t0)
            poses0 += [(C, psi, theta, f - 2 * math.pi * s.turns) for f in (a, b)]
    assert worst_violation(cut, TOL, TRK, poses0, rng, n=12) > 0.0


# -- outputs --------------------------------------------------------------------------------

def test_outputs_state_the_tolerances(tmp_path):
    ex = _copy_examples(tmp_path)
    out = tmp_path / "nominal.json"
    cmd = [sys.executable, "-m", "critera", "solve", str(ex / "genhexkins" / "pose.toml")]
    run = subprocess.run(cmd + ["--json", str(out)], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert "certified for the nominal robot only" in " ".join(run.stdout.split())
    doc = json.loads(out.read_text())
    assert doc["provenance"]["tolerance"]["given"] is False
    assert doc["provenance"]["tolerance"]["covers"] == NOMINAL_ONLY
    _append(ex / "robots" / "genhexkins.toml", "[tolerance]\njoint = 0.002\nleg_length = 0.001\n")
    _append(ex / "genhexkins" / "pose.toml", "[tracking]\nposition = 0.001\n")
    run = subprocess.run(cmd + ["--json", str(out)], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    words = " ".join(run.stdout.split())
    assert "nominal robot only" not in words.split("Covered:")[0]
    assert "leg length ±0.001" in words and "singularity measure, the criterion" in words
    t = json.loads(out.read_text())["provenance"]["tolerance"]
    assert t["given"] is True and t["tolerance"]["leg_length"] == 0.001
    assert t["tracking"] == {"position": 0.001, "orientation_deg": 0.0}
    assert all(m > 0.001 for m in t["leg_margin"])


@pytest.mark.slow
def test_gcode_header_states_the_tolerances():
    from critera.plugin.manager import get_registry
    from critera.postsolve.gcode import build_program, program_lines

    problem = api.load_problem(EX / "cl" / "cone_apt.toml").with_overrides(dt=0.1)
    tol = dataclasses.replace(problem.robot, tolerance=Tolerance((0.01,) * 6, (0.01,) * 6, 0.02),
                              tracking=Tracking(0.005, 0.01))
    for robot, want in ((problem.robot, "certified for the nominal robot only"),
                        (tol, "tolerances: base joints +-0.01, platform joints +-0.01, leg "
                              "length +-0.02; tracking: position +-0.005, angles +-0.01 deg")):
        p = dataclasses.replace(problem, robot=robot)
        result = api.solve(p)
        assert result.status == "ok"
        program = build_program(p, result, post_name="legs")
        lines = list(program_lines(program, get_registry().post("legs")))
        head = [ln for ln in lines if ln.startswith("(")]
        mine = [ln for ln in head if want in ln]
        assert len(mine) == 1, head[:8]
        assert mine[0].isascii()  # +- and deg, not ± and °
        if robot is tol:  # what is covered, in the comment lines (wrapped between words)
            words = " ".join(" ".join(head).replace("(", " ").replace(")", " ").split())
            assert ("the leg-length limits, the leg interference, the keep-outs, the "
                    "singularity measure, the criterion's domain and criterion_max hold for "
                    "every robot within the tolerances") in words, head
            assert "UB over the tolerance box" in words, head
            assert ("the constraints of the plugins that read the enclosures over the boxes "
                    "[ictx.actual; the shipped ones do]; the criterion's bracket [LB, UB] and "
                    "the other plugins' constraints are certified for the nominal robot") in words, head


def test_shipped_nategh2009_states_its_tolerances():
    """examples/robots/nategh2009.toml's [tolerance] and its problems' [tracking]: every one
    of the problems carries them, and the pose solves as it did nominally."""
    for name in ("pose", "pocket", "boss", "swarf", "zigzag"):
        p = api.load_problem(EX / "nategh2009" / f"{name}.toml")
        assert p.robot.tolerance == Tolerance((0.02,) * 6, (0.02,) * 6, 0.01), name
        assert p.robot.tracking == Tracking(0.01, 0.001), name
    b = np.linalg.norm(np.asarray(p.robot.platform, float), axis=1)
    m = math.sqrt(3) * 0.05 + 3 * math.radians(0.001) * b + 0.01
    assert np.allclose(p.robot.leg_margin, m, rtol=1e-12, atol=0)
    assert 0.103 <= float(np.max(p.robot.leg_margin)) < 0.1035
    p = api.load_problem(EX / "nategh2009" / "pose.toml")
    nominal = dataclasses.replace(p.robot, tolerance=None, tracking=None)
    a, b = api.solve(p), api.solve(dataclasses.replace(p, robot=nominal))
    assert a.status == "ok" and _answers(a)[:5] == _answers(b)[:5]


def test_eval_prints_the_legs_range_over_the_tolerance_box():
    run = subprocess.run([sys.executable, "-m", "critera", "eval",
                          str(EX / "nategh2009" / "pose.toml"), "--phi-deg", "-20"],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    p = api.load_problem(EX / "nategh2009" / "pose.toml")
    r = p.robot
    rho = legs(r.base, r.platform, np.array([p.pose.x, p.pose.y, p.pose.z]), p.pose.psi,
               p.pose.theta, math.radians(-20))
    out = run.stdout
    assert "ρ ± margin" in out and "det M, det J_n, τ and the criterion are the nominal" in " ".join(out.split())
    for i in range(6):
        m = r.leg_margin[i]
        lo, hi = math.floor((rho[i] - m) * 1e4) / 1e4, math.ceil((rho[i] + m) * 1e4) / 1e4
        assert f"[{lo:.4f}, {hi:.4f}]" in out, (i, lo, hi)
    assert f"[{math.ceil((r.leg_min[0] + r.leg_margin[0]) * 1e4) / 1e4:.4f}," in out


def test_map_points_hold_in_the_tolerance_box():
    """critera map's certified φ-ranges, on a grid that crosses the workspace's edge (where
    the legs bound the ranges), hold for robots and poses drawn in the boxes; without the
    margin the same check fails."""
    from critera.mapping import make_grid, solve_map

    rng = np.random.default_rng(7)
    p = api.load_problem(EX / "paper" / "pose.toml")
    grid = make_grid(p.pose, {"x": "-12:12:5", "y": "-12:0:3"})

    def poses_of(problem):
        rows = solve_map(problem, grid, 1.0).rows()
        out = []
        for r in rows:
            if r["feasible"] != "yes":
                continue
            C = np.array([r["x"], r["y"], r["z"]])
            psi, theta = math.radians(r["psi_deg"]), math.radians(r["theta_deg"])
            lo, hi = math.radians(r["phi_lo_deg"]), math.radians(r["phi_hi_deg"])
            out += [(C, psi, theta, f) for f in (lo, 0.5 * (lo + hi), hi)]
        return rows, out

    robot = dataclasses.replace(p.robot, tolerance=TOL, tracking=TRK)
    rows, poses = poses_of(dataclasses.replace(p, robot=robot))
    assert {r["feasible"] for r in rows} == {"yes", "no"} and poses
    assert worst_violation(p.robot, TOL, TRK, poses, rng, n=16) <= 0.0
    _, poses0 = poses_of(p)
    assert worst_violation(p.robot, TOL, TRK, poses0, rng, n=16) > 0.0


def legs_xyzabc(base, platform, q):
    """The legs at a program's pose x y z A B C (degrees): R = Rz(C)·Ry(B)·Rx(A)."""
    R = rz(math.radians(q[5])) @ ry(math.radians(q[4])) @ rx(math.radians(q[3]))
    return np.linalg.norm(np.asarray(q[:3]) + platform @ R.T - base, axis=1)


def worst_violation_segment(robot, tol, trk, q0, q1, rng, n=40, n_s=41):
    """As :func:`worst_violation`, at poses along the straight x y z A B C segment q0 → q1
    (as the controller interpolates it), each moved within the tracking box."""
    A0, b0 = np.asarray(robot.base, float), np.asarray(robot.platform, float)
    ta = np.asarray(tol.base_joint, float)[:, None] * np.ones((6, 3))
    tb = np.asarray(tol.platform_joint, float)[:, None] * np.ones((6, 3))
    half = np.array([trk.position] * 3 + [trk.orientation_deg] * 3)
    worst = -math.inf
    for dA, db in zip(_draws(rng, n, ta), _draws(rng, n, tb)):
        for s in np.linspace(0.0, 1.0, n_s):
            q = (1 - s) * q0 + s * q1
            for dq in _draws(rng, 2, half):
                rho = legs_xyzabc(A0 + dA, b0 + db, q + dq)
                for e in (-tol.leg_length, tol.leg_length):
                    worst = max(worst, float(np.max(rho + e - robot.leg_max)),
                                float(np.max(robot.leg_min - rho - e)))
    return worst


def test_verify_segments_hold_in_the_tolerance_box(tmp_path):
    """A segment on which a leg is longer in the middle than at both ends (from
    tests/verify/test_certify.py): with that leg's leg_max a little above its largest length,
    verify proves it nominally, refuses it under the tolerances naming the leg; with room for
    the margin it proves it, and robots and poses drawn in the boxes keep every leg within
    its limits all along it."""
    from critera.api import default_registry
    from critera.verify.program import verify_problem, verify_program

    reg = default_registry()
    q0 = np.array([0.0, 3.0, 56.0, 4.97, -0.51, 55.046])
    q1 = np.array([0.19, 2.99, 56.0, 6.094, 13.536, 86.559])
    # the legs as lines: this test is about the leg lengths (no keep-out in the way)
    base = dataclasses.replace(api.load_robot(EX / "robots" / "example.toml"), legs=None,
                               keepouts=())
    rho = np.array([legs_xyzabc(base.base, base.platform, (1 - s) * q0 + s * q1)
                    for s in np.linspace(0, 1, 4001)])
    leg = int(np.argmax(rho.max(axis=0) - np.maximum(rho[0], rho[-1])))
    path = tmp_path / "p.ngc"
    path.write_text("(test)\nG90 G61\n" + "".join(
        "G1 " + " ".join(f"{k}{v:.10f}" for k, v in zip("XYZABC", q)) + "\n" for q in (q0, q1))
        + "M2\n")
    rng = np.random.default_rng(11)

    def run(slack, tolerant):
        hi = np.array(base.leg_max, float)
        hi[leg] = float(rho[:, leg].max()) + slack
        r = dataclasses.replace(base, leg_max=hi)
        if tolerant:
            r = dataclasses.replace(r, tolerance=TOL, tracking=TRK)
        return dataclasses.replace(r, tolerance=None, tracking=None), \
            verify_program(path, verify_problem(r, reg))

    _, nominal = run(0.01, False)
    assert nominal.status == "ok", nominal.first
    _, refused = run(0.01, True)
    assert refused.status != "ok" and refused.first["constraint"] == "workspace"
    assert f"leg {leg + 1} in" in refused.first["why"] and "tolerance margin" in refused.first["why"]
    r, proved = run(0.2, True)
    assert proved.status == "ok", proved.first
    assert worst_violation_segment(r, TOL, TRK, q0, q1, rng) <= 0.0
    r0, _ = run(0.01, False)  # the check can fail: the nominal certificate has no room
    assert worst_violation_segment(r0, TOL, TRK, q0, q1, rng) > 0.0


def test_largest_scale_of_the_tolerances_that_still_certifies_a_pose():
    from critera.model.tolerance import largest_scale, scaled, tolerance_record

    rng = np.random.default_rng(5)
    p, r, k, (C, psi, theta) = _tight_pose_problem(0.01)
    q = dataclasses.replace(p, robot=dataclasses.replace(r, tolerance=Tolerance(leg_length=0.02)))
    assert api.solve(q).status == "infeasible"
    lo, hi = largest_scale(q, api.solve)
    assert hi - lo == 1 / 64 and 0.25 < lo <= 0.5  # a leg_length of 0.02·lo <= 0.01 fits
    at = dataclasses.replace(q, robot=scaled(q.robot, lo))
    assert at.robot.tolerance.leg_length >= 0.02 * lo
    res = api.solve(at)
    assert res.status == "ok"
    poses = [(C, psi, theta, f) for f in res.pose.phi_range]
    assert worst_violation(r, at.robot.tolerance, Tracking(), poses, rng, n=4) <= 0.0
    assert api.solve(dataclasses.replace(q, robot=scaled(q.robot, hi))).status != "ok"
    rec = tolerance_record(q.robot, (lo, hi))
    assert rec["largest_scale"]["certified"] == lo
    assert f"scaled by {lo:g}, not with those given" in rec["largest_scale"]["meaning"]


def test_solve_says_the_largest_scale_that_certifies_a_refused_pose(tmp_path):
    ex = _copy_examples(tmp_path)
    p, r, k, _ = _tight_pose_problem(0.01)
    robot = ex / "robots" / "genhexkins.toml"
    text = robot.read_text().replace("leg_max = 45.0", f"leg_max = {[float(v) for v in r.leg_max]}")
    robot.write_text(text + "\n[tolerance]\nleg_length = 0.02\n")
    out = tmp_path / "p.json"
    run = subprocess.run([sys.executable, "-m", "critera", "solve",
                          str(ex / "genhexkins" / "pose.toml"), "--json", str(out)],
                         capture_output=True, text=True)
    assert run.returncode == 1, run.stderr
    words = " ".join(run.stdout.split())
    assert f"leg {k + 1}" in words and "tolerance margin 0.02" in words
    t = json.loads(out.read_text())["provenance"]["tolerance"]
    lo = t["largest_scale"]["certified"]
    assert 0.25 < lo <= 0.5 and f"scaled by {lo:g}, not with those given" in words


def test_map_and_verify_summaries_state_the_tolerances(tmp_path):
    from click.testing import CliRunner

    from critera.cli import main

    ex = _copy_examples(tmp_path)
    args = ["map", str(ex / "paper" / "pose.toml"), "--x", "-1:1:2", "--accuracy", "5"]
    r = CliRunner().invoke(main, args)
    assert r.exit_code in (0, 1), r.output
    assert "certified for the nominal robot only" in " ".join(r.output.split())
    _append(ex / "robots" / "example.toml", "[tolerance]\njoint = 0.01\n")
    r = CliRunner().invoke(main, args)
    words = " ".join(r.output.split())
    assert "base joints ±0.01" in words and "nominal robot only" not in words.split("Covered:")[0]
    program = tmp_path / "p.ngc"
    program.write_text("(t)\nG90 G61\nG1 X0 Y3 Z56 A4.97 B-0.51 C55.046\nM2\n")
    r = CliRunner().invoke(main, ["verify", str(program), "--robot", str(ex / "robots" / "example.toml")])
    words = " ".join(r.output.split())
    assert "base joints ±0.01" in words and "tracking: position ±0" in words, r.output


def test_shipped_genhexkins_states_its_tolerances():
    """examples/robots/genhexkins.toml's [tolerance] (inches) and its problems' [tracking]:
    both problems carry them, and the pose solves as it did nominally (φ* and the bracket to
    within 1e-3 of the accuracy: the legs are nowhere near their limits there)."""
    for name in ("pose", "pocket"):
        p = api.load_problem(EX / "genhexkins" / f"{name}.toml")
        assert p.robot.tolerance == Tolerance((0.001,) * 6, (0.001,) * 6, 0.002), name
        assert p.robot.tracking == Tracking(0.0005, 0.0025), name
    b = np.linalg.norm(np.asarray(p.robot.platform, float), axis=1)
    m = math.sqrt(3) * 0.0025 + 3 * math.radians(0.0025) * b + 0.002
    assert np.allclose(p.robot.leg_margin, m, rtol=1e-12, atol=0)
    assert 0.00784 <= float(np.max(p.robot.leg_margin)) < 0.00785
    p = api.load_problem(EX / "genhexkins" / "pose.toml")
    nominal = dataclasses.replace(p.robot, tolerance=None, tracking=None)
    a, b = api.solve(p), api.solve(dataclasses.replace(p, robot=nominal))
    assert a.status == b.status == "ok"
    assert abs(math.degrees(a.pose.phi - b.pose.phi)) < 1e-3
    for x, y in ((a.pose.lower_bound, b.pose.lower_bound), (a.pose.upper_bound, b.pose.upper_bound)):
        assert abs(x - y) < 1e-3 * p.accuracy
    assert a.pose.upper_bound_tolerances >= a.pose.upper_bound
