"""Leg interference and keep-outs under the tolerances ([tolerance] in the robot file,
[tracking] in the problem file): the clearances are certified with margins that cover
every robot within the tolerances at every pose within the tracking box
(critera.model.body_margins).

The checks draw robots in the tolerance box (its corners included) and poses in the
tracking box, and compute the legs (R = Rz(ψ)·Rx(θ)·Rz(φ), A_i and B_i = C + R·b_i) and
their distances by methods of this file: two segments by the least of their candidate
pieces (the interior critical point when it lies in the unit square, and the four
end-point-to-segment distances); a segment to a convex volume (a solid cylinder, a box) by
golden-section search of the point distance along the segment (convex in the fraction).
"""

import dataclasses
import math
import re
from pathlib import Path

import numpy as np
import pytest

from critera import api
from critera.model.body_margins import body_needs
from critera.model.leg_bodies import Keepout
from critera.model.tolerance import Tolerance, Tracking
from tolerance_kin import rx, ry, rz

DATA = Path(__file__).parent / "data" / "interference"
PAIRS = [(i, j) for i in range(6) for j in range(i + 1, 6)]
TOL = Tolerance((0.004,) * 6, (0.003,) * 6, 0.01)
TRK = Tracking(0.005, 0.01)


# -- independent geometry -----------------------------------------------------------------

def joints(base, platform, C, psi, theta, phi):
    """(A, B, C, R): the base and platform joints (6, 3), C and R."""
    R = rz(psi) @ rx(theta) @ rz(phi)
    C = np.asarray(C, float)
    return np.asarray(base, float), C + platform @ R.T, C, R


def _point_segment(x, q0, q1):
    d = q1 - q0
    t = min(max(float(np.dot(x - q0, d) / np.dot(d, d)), 0.0), 1.0)
    return float(np.linalg.norm(x - q0 - t * d))


def segment_distance(p0, p1, q0, q1):
    cands = [_point_segment(p0, q0, q1), _point_segment(p1, q0, q1),
             _point_segment(q0, p0, p1), _point_segment(q1, p0, p1)]
    d1, d2, r = p1 - p0, q1 - q0, p0 - q0
    a, b, e, c, f = d1 @ d1, d1 @ d2, d2 @ d2, d1 @ r, d2 @ r
    den = a * e - b * b
    if den > 1e-12 * a * e:
        s, t = (b * f - c * e) / den, (a * f - b * c) / den
        if 0 <= s <= 1 and 0 <= t <= 1:
            cands.append(float(np.linalg.norm(p0 + s * d1 - q0 - t * d2)))
    return min(cands)


def convex_distance(p0, p1, dist):
    """min over f in [0, 1] of dist(p0 + f (p1 − p0)), ``dist`` convex (golden section)."""
    g = (math.sqrt(5) - 1) / 2
    a, b = 0.0, 1.0
    for _ in range(90):
        x1, x2 = b - g * (b - a), a + g * (b - a)
        if dist(p0 + x1 * (p1 - p0)) <= dist(p0 + x2 * (p1 - p0)):
            b = x2
        else:
            a = x1
    return min(dist(p0), dist(p1), dist(p0 + 0.5 * (a + b) * (p1 - p0)))


def cylinder_distance(C, w, ko):
    """The distance from a point to the solid cylinder of axis w through C."""
    def dist(x):
        v = x - C
        h = float(v @ w)
        rad = math.sqrt(max(float(v @ v) - h * h, 0.0))
        return math.hypot(max(rad - ko.radius, 0.0), max(ko.start - h, h - ko.stop, 0.0))
    return dist


def box_distance(lo, hi):
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    return lambda x: float(np.linalg.norm(np.maximum(np.maximum(lo - x, x - hi), 0.0)))


def slacks(robot, A, B, C, R):
    """Each pair's and each (leg, keep-out)'s distance less r_i + r_j + clearance (less
    r_i + clearance): ``(pairs (15,), keepouts (6, K))`` for the legs A_i B_i."""
    legs = robot.legs
    r, c = legs.radius, legs.clearance
    pair = np.array([segment_distance(A[i], B[i], A[j], B[j]) - (r[i] + r[j] + c)
                     for i, j in PAIRS])
    ko_out = np.zeros((6, len(robot.keepouts)))
    for k, ko in enumerate(robot.keepouts):
        ck = c if ko.clearance is None else ko.clearance
        if ko.kind == "box":
            dist = box_distance(ko.lo, ko.hi)
        elif ko.frame == "platform":
            dist = cylinder_distance(C, R[:, 2], ko)
        else:
            dist = cylinder_distance(np.array([ko.center[0], ko.center[1], 0.0]),
                                     np.array([0.0, 0.0, 1.0]), ko)
        for i in range(6):
            ko_out[i, k] = convex_distance(A[i], B[i], dist) - (r[i] + ck)
    return pair, ko_out


def _draws(rng, n, half):
    """n draws in [−half, half]: the first half at random corners, the rest uniform."""
    half = np.asarray(half, float)
    return [half * (rng.choice([-1.0, 1.0], size=half.shape) if k < n // 2
                    else rng.uniform(-1.0, 1.0, size=half.shape)) for k in range(n)]


def worst_slack(robot, tol, trk, poses, rng, n=24, m=3):
    """The least slack (< 0: two legs too close, or a leg too close to a keep-out) over
    ``n`` robots drawn in the tolerance box, each at ``poses`` (C, ψ, θ, φ) moved ``m``
    times within the tracking box."""
    ta = np.asarray(tol.base_joint, float)[:, None] * np.ones((6, 3))
    tb = np.asarray(tol.platform_joint, float)[:, None] * np.ones((6, 3))
    d = math.radians(trk.orientation_deg)
    worst = math.inf
    for dA, db in zip(_draws(rng, n, ta), _draws(rng, n, tb)):
        for C, psi, theta, phi in poses:
            for dC, da in zip(_draws(rng, m, np.full(3, trk.position)), _draws(rng, m, np.full(3, d))):
                g = joints(robot.base + dA, robot.platform + db, np.asarray(C) + dC,
                           psi + da[0], theta + da[1], phi + da[2])
                pair, ko = slacks(robot, *g)
                worst = min(worst, float(pair.min()), float(ko.min()) if ko.size else math.inf)
    return worst


def _pose(p):
    return np.array([p.pose.x, p.pose.y, p.pose.z]), p.pose.psi, p.pose.theta


def _answers(result):
    a = result.pose
    return (result.status, a.phi, a.phi_range, a.lower_bound, a.upper_bound, a.boxes)


# -- the margins ----------------------------------------------------------------------------

def test_the_margins_computed_here():
    """s_i = max(√3·ta_i, √3·(tb_i + tp) + 3δ|b_i|) for each leg; a pair needs s_i + s_j
    more, a leg s_i more from a base volume and s_i + √3·tp + 3δ·√(r² + max(from², to²))
    more from a platform cylinder."""
    p = api.load_problem(DATA / "pose_max_phi.toml")
    tol = Tolerance(tuple(0.004 * (k + 1) for k in range(6)), (0.003,) * 6, 0.01)
    base_box = Keepout("table", "base", "box", lo=(-30.0, -30.0, -9.0), hi=(30.0, 30.0, -3.0),
                       clearance=0.25)
    robot = dataclasses.replace(p.robot, tolerance=tol, tracking=TRK,
                                keepouts=p.robot.keepouts + (base_box,))
    needs = body_needs(robot)
    delta = math.radians(TRK.orientation_deg)
    b = np.linalg.norm(robot.platform, axis=1)
    s = np.maximum(math.sqrt(3) * np.array(tol.base_joint),
                   math.sqrt(3) * (0.003 + TRK.position) + 3 * delta * b)
    # the base joint's term can be the larger
    assert s[5] == pytest.approx(math.sqrt(3) * 0.024) and s[0] > math.sqrt(3) * 0.004
    r, c = robot.legs.radius, robot.legs.clearance
    pm = np.array([s[i] + s[j] for i, j in PAIRS])
    close = lambda got, want: np.all(got >= want) and np.all(got <= want * (1 + 1e-12))  # noqa: E731
    assert close(needs.pair[2], pm)
    assert close(needs.pair[1], np.array([r[i] + r[j] + c for i, j in PAIRS]) + pm)
    assert np.all(needs.pair[0] <= needs.pair[1])
    housing = robot.keepouts[0]
    k = math.sqrt(3) * TRK.position + 3 * delta * math.hypot(housing.radius, max(abs(housing.start),
                                                                               abs(housing.stop)))
    assert close(needs.keepout[0][2], s + k)
    assert close(needs.keepout[0][1], r + c + s + k)
    assert close(needs.keepout[1][2], s) and close(needs.keepout[1][1], r + 0.25 + s)
    # the leg-length offset moves no joint; no tolerance at all: the constraints are as today
    assert body_needs(dataclasses.replace(robot, tolerance=Tolerance(leg_length=0.01),
                                          tracking=None)) is None
    assert body_needs(dataclasses.replace(robot, tolerance=Tolerance(), tracking=Tracking())) is None


def test_zero_tolerances_give_todays_answers():
    p = api.load_problem(DATA / "pose_max_phi.toml")
    zero = dataclasses.replace(p.robot, tolerance=Tolerance(), tracking=Tracking())
    assert _answers(api.solve(p)) == _answers(api.solve(dataclasses.replace(p, robot=zero)))


# -- certified under the tolerances ---------------------------------------------------------

def test_interference_certificate_holds_in_the_tolerance_box():
    """Criterion −φ: the largest φ at which the legs are clear (two legs limit it).  Under
    the tolerances the certified φ is smaller, and at it every robot and pose drawn in the
    boxes keeps every pair of legs and every leg from the housing clear; at the nominal
    certified φ some do not (the check can fail)."""
    rng = np.random.default_rng(2612)
    p = api.load_problem(DATA / "pose_max_phi.toml")
    C, psi, theta = _pose(p)
    nominal = api.solve(p)
    robot = dataclasses.replace(p.robot, tolerance=TOL, tracking=TRK)
    res = api.solve(dataclasses.replace(p, robot=robot))
    assert nominal.status == "ok" and res.status == "ok"
    assert res.pose.phi < nominal.pose.phi - math.radians(0.1)
    poses = [(C, psi, theta, f) for f in (*res.pose.phi_range, res.pose.phi)]
    assert worst_slack(p.robot, TOL, TRK, poses, rng) >= 0.0
    edge = [(C, psi, theta, nominal.pose.phi)]
    assert worst_slack(p.robot, TOL, TRK, edge, rng) < 0.0


def _tight_clearance(p, slack):
    """The robot of ``p`` with its legs' clearance raised so that, over the φ where the legs
    are within their limits (with room for the tolerances' leg margin), the best φ leaves
    the closest pair ``slack`` beyond what it needs."""
    r = p.robot
    C, psi, theta = _pose(p)
    bare = dataclasses.replace(r, keepouts=())

    def best_of(phis):
        best, at = -math.inf, None
        for phi in phis:
            A, B, _, _ = joints(r.base, r.platform, C, psi, theta, phi)
            rho = np.linalg.norm(B - A, axis=1)
            if np.all(rho >= r.leg_min + 0.1) and np.all(rho <= r.leg_max - 0.1):
                pair, _ = slacks(bare, A, B, C, None)
                if pair.min() > best:
                    best, at = float(pair.min()), phi
        return best, at

    _, at = best_of(np.radians(np.arange(-180.0, 180.0, 0.5)))
    best, at = best_of(at + np.radians(np.arange(-0.5, 0.5, 0.002)))
    legs = dataclasses.replace(r.legs, clearance=r.legs.clearance + best - slack)
    return dataclasses.replace(r, legs=legs, keepouts=()), at


def test_certified_nominally_refused_under_tolerances_pair_named():
    """With the clearance raised until the best φ leaves 0.01: certified nominally, refused
    under tolerances whose pair margins are 0.035; the reason names a pair that is clear
    nominally at the φ it gives but not by its clearance plus the margin it names."""
    p = dataclasses.replace(api.load_problem(DATA / "pose_max_phi.toml"), det_min=1.0)  # legs only
    tight, phi = _tight_clearance(p, 0.01)
    nominal = api.solve(dataclasses.replace(p, robot=tight))
    assert nominal.status == "ok", nominal.reason
    robot = dataclasses.replace(tight, tolerance=TOL, tracking=TRK)
    refused = api.solve(dataclasses.replace(p, robot=robot))
    assert refused.status == "infeasible"
    reason = refused.reason
    assert reason.startswith("leg_interference"), reason
    m = re.search(r"φ ≈ (-?[\d.]+)°: legs (\d) and (\d) are ([\d.]+) apart \(axis to axis\), less "
                  r"than ([\d.]+) \(radii plus clearance plus tolerance margin ([\d.]+)\)", reason)
    assert m, reason
    i, j = int(m.group(2)) - 1, int(m.group(3)) - 1
    margin = float(m.group(6))
    assert margin == pytest.approx(float(body_needs(robot).pair[2][PAIRS.index((i, j))]), rel=1e-3)
    C, psi, theta = _pose(p)
    A, B, _, _ = joints(tight.base, tight.platform, C, psi, theta, math.radians(float(m.group(1))))
    d = segment_distance(A[i], B[i], A[j], B[j])
    need = tight.legs.radius[i] + tight.legs.radius[j] + tight.legs.clearance
    assert need - 0.05 < d < need + margin


def test_base_keepout_refused_under_tolerances_leg_named():
    """A table (a base box) just under the base joints: 0.003 beyond what the legs need, so
    certified nominally; the base joints' tolerance 0.004 moves them closer than that, and
    the solve under the tolerances refuses the pose naming the leg and the table."""
    rng = np.random.default_rng(3)
    p = dataclasses.replace(api.load_problem(DATA / "pose_max_phi.toml"), det_min=1.0)
    p = dataclasses.replace(p, robot=dataclasses.replace(
        p.robot, legs=dataclasses.replace(p.robot.legs, radius=np.full(6, 1.0))))  # legs only
    r = p.robot
    top = -float(r.legs.radius[0] + 0.25) - 0.003
    table = Keepout("table", "base", "box", lo=(-40.0, -40.0, top - 5), hi=(40.0, 40.0, top),
                    clearance=0.25)
    robot = dataclasses.replace(r, keepouts=(table,))
    nominal = api.solve(dataclasses.replace(p, robot=robot))
    assert nominal.status == "ok", nominal.reason
    tol = Tolerance((0.004,) * 6)
    refused = api.solve(dataclasses.replace(p, robot=dataclasses.replace(robot, tolerance=tol)))
    assert refused.status == "infeasible"
    assert re.search(r"keepout: .*leg \d is [\d.]+ from 'table' \(base box\), less than [\d.]+ "
                     r"\(radius plus clearance plus tolerance margin 0\.006928\)", refused.reason), \
        refused.reason
    # the refusal is not for nothing: a robot in the box has its base joints that much lower
    C, psi, theta = _pose(p)
    assert worst_slack(robot, tol, Tracking(), [(C, psi, theta, nominal.pose.phi)], rng, n=8) < 0.0


def test_largest_scale_covers_the_interference():
    """The bisection on the tolerance scale (pose problems) finds a scale at which the
    interference is certified, and the margins scale with the tolerances."""
    from critera.model.tolerance import largest_scale, scaled

    p = dataclasses.replace(api.load_problem(DATA / "pose_max_phi.toml"), det_min=1.0)
    tight, _ = _tight_clearance(p, 0.01)
    q = dataclasses.replace(p, robot=dataclasses.replace(tight, tolerance=TOL, tracking=TRK))
    lo, hi = largest_scale(q, api.solve)
    assert 0.0 < lo < hi <= 0.5
    m = body_needs(scaled(q.robot, lo)).pair[2]
    assert np.all(m >= lo * body_needs(q.robot).pair[2] * (1 - 1e-12))
    assert api.solve(dataclasses.replace(q, robot=scaled(q.robot, lo))).status == "ok"


def test_a_checkpoint_is_not_resumed_with_other_bodies_or_margins():
    """The run's hash of the robot (what a checkpoint is trusted by) changes with the legs'
    clearance, a keep-out's size and the clearance margins, even where the leg-length
    margins are the same (the same ta + tb, split otherwise between base and platform)."""
    from critera.solver.checkpoint import input_hashes

    p = api.load_problem(Path(__file__).parent.parent / "examples" / "paper" / "circle.toml")
    r = p.robot  # the example robot: [legs] and the spindle housing

    def h(robot):
        return input_hashes(dataclasses.replace(p, robot=robot), 1.0, 0, None, 5, "numpy")["robot"]

    base = h(r)
    assert h(dataclasses.replace(r)) == base
    assert h(dataclasses.replace(r, legs=dataclasses.replace(r.legs, clearance=0.6))) != base
    ko = dataclasses.replace(r.keepouts[0], radius=3.5)
    assert h(dataclasses.replace(r, keepouts=(ko,))) != base
    a = dataclasses.replace(r, tolerance=Tolerance((0.01,) * 6), tracking=TRK)
    b = dataclasses.replace(r, tolerance=Tolerance(platform_joint=(0.01,) * 6), tracking=TRK)
    assert np.array_equal(a.cert_leg_min, b.cert_leg_min)
    assert h(a) != h(b)



# -- verify: a program between the nominal clearance and the clearance with its margin ------

def _rpy_pose(q):
    """(C, R) of a program pose ``q`` = X Y Z A B C: R = Rz(C)·Ry(B)·Rx(A) (degrees)."""
    a, b, c = np.radians(q[3:])
    return np.asarray(q[:3], float), rz(c) @ ry(b) @ rx(a)


def _housing_distances(robot, q):
    """Each leg's distance (axis segment to the solid cylinder) from the housing at ``q``."""
    C, R = _rpy_pose(q)
    B = C + robot.platform @ R.T
    dist = cylinder_distance(C, R[:, 2], robot.keepouts[0])
    return np.array([convex_distance(robot.base[i], B[i], dist) for i in range(6)])


def _verify_nominal_ok_then_toleranced(tmp_path, robot, q1, q2):
    """verify's result on the two-block program ``q1 → q2`` (X Y Z A B C) for ``robot`` with
    every joint within ±0.05, after asserting that the nominal ``robot`` certifies it."""
    from critera.plugin.manager import get_registry
    from critera.verify.program import verify_problem, verify_program

    path = tmp_path / "p.ngc"
    path.write_text("G21 G90 G61\n" + "".join(
        "G1 " + " ".join(f"{k}{v:.6f}" for k, v in zip("XYZABC", q)) + "\n" for q in (q1, q2)))
    registry = get_registry()
    res = verify_program(path, verify_problem(robot, registry))
    assert res.status == "ok", res.details
    tol = Tolerance((0.05,) * 6, (0.05,) * 6)
    return verify_program(path, verify_problem(dataclasses.replace(robot, tolerance=tol), registry))


def test_verify_refuses_a_segment_inside_the_keepout_margin(tmp_path):
    """A straight move between two tilts swings the housing (radius 0.5, its own clearance
    1.59) past leg 3, which comes within 0.05 of what the nominal robot needs: verify
    certifies the program for the nominal robot; with joints within ±0.05 (margin
    √3·0.05 = 0.0866) it refuses it at the line of the move, naming leg 3, the housing and
    the margin, at an s where the leg (computed here) is clear nominally but not by the
    margin."""
    from critera.model.robot import load_robot

    text = (DATA / "housing_robot.toml").read_text().replace(
        'frame = "platform"\ncylinder = { radius = 2,',
        'frame = "platform"\nclearance = 1.59\ncylinder = { radius = 0.5,')
    assert "clearance = 1.59" in text
    (tmp_path / "robot.toml").write_text(text)
    robot = load_robot(tmp_path / "robot.toml")
    q1, q2 = [0.0, 0.0, 56.5, 2.0, -8.8, 0.0], [0.0, 0.0, 56.5, -5.4, -7.2, 0.0]
    nominal_need = 2.25 + 1.59
    margin = math.sqrt(3) * 0.05
    along = lambda s: np.add(q1, s * np.subtract(q2, q1))  # noqa: E731
    # sampled: leg 3 comes within the margin of the nominal need (and nowhere inside it)
    d = np.array([_housing_distances(robot, along(s)) for s in np.linspace(0.0, 1.0, 41)])
    assert np.argmin(d.min(axis=0)) == 2
    assert nominal_need < d.min() < nominal_need + margin
    assert d[0].min() > nominal_need + margin and d[-1].min() > nominal_need + margin
    res = _verify_nominal_ok_then_toleranced(tmp_path, robot, q1, q2)
    assert res.status == "violated"
    first = res.first
    assert first["line"] == 3 and first["constraint"] == "keepout"
    m = re.search(r"leg (\d) \[([\d.]+), ([\d.]+)\] from 'spindle housing' \(platform cylinder, "
                  r"radius 0\.5\), need ([\d.]+) \(with tolerance margin ([\d.]+)\)", first["why"])
    assert m, first["why"]
    assert m.group(1) == "3"
    assert float(m.group(5)) == pytest.approx(margin, rel=1e-3)
    assert float(m.group(4)) == pytest.approx(nominal_need + margin, rel=1e-6)
    assert float(m.group(3)) < float(m.group(4))
    # at the s it proves too close, leg 3 (computed here) is clear of the nominal need but
    # not by the margin
    lo, hi = first["s"]
    d3 = _housing_distances(robot, along(0.5 * (lo + hi)))[2]
    assert nominal_need < d3 < nominal_need + margin
    assert float(m.group(2)) - 1e-6 <= d3 <= float(m.group(3)) + 1e-6


def test_verify_refuses_a_turn_that_brings_two_legs_inside_their_margin(tmp_path):
    """The thick legs of legs_robot.toml (no housing) turned about the tool axis from yaw 60°
    to 80°: legs 4 and 5 close in and end 0.079 beyond their radii plus the clearance, less
    than the pair margin 2·√3·0.05 of joints within ±0.05. verify certifies the move for the
    nominal robot and refuses it under those tolerances at its line, naming the pair and the
    margin, at an s where the pair (computed here) is clear nominally but not by the margin."""
    from critera.model.robot import load_robot

    (tmp_path / "robot.toml").write_text((DATA / "legs_robot.toml").read_text().split("[[keepout]]")[0])
    robot = load_robot(tmp_path / "robot.toml")
    q1, q2 = [0.0, 0.0, 56.0, 0.0, 0.0, 60.0], [0.0, 0.0, 56.0, 0.0, 0.0, 80.0]
    nominal_need = 4.5 + 0.5
    margin = 2 * math.sqrt(3) * 0.05

    def d45(s):
        C, R = _rpy_pose(np.add(q1, s * np.subtract(q2, q1)))
        B = C + robot.platform @ R.T
        return segment_distance(robot.base[3], B[3], robot.base[4], B[4])

    assert d45(0.0) > nominal_need + margin
    assert nominal_need < d45(1.0) < nominal_need + margin
    res = _verify_nominal_ok_then_toleranced(tmp_path, robot, q1, q2)
    assert res.status == "violated"
    first = res.first
    assert first["line"] == 3 and first["constraint"] == "leg_interference"
    m = re.search(r"legs (\d) and (\d) \[([\d.]+), ([\d.]+)\] apart \(axis to axis\), need ([\d.]+) "
                  r"\(with tolerance margin ([\d.]+)\)", first["why"])
    assert m, first["why"]
    assert (m.group(1), m.group(2)) == ("4", "5")
    assert float(m.group(6)) == pytest.approx(margin, rel=1e-3)
    assert float(m.group(5)) == pytest.approx(nominal_need + margin, rel=1e-6)
    lo, hi = first["s"]
    d = d45(0.5 * (lo + hi))
    assert 0.0 < lo < 1.0 and nominal_need < d < nominal_need + margin
    assert float(m.group(3)) - 1e-6 <= d <= float(m.group(4)) + 1e-6
