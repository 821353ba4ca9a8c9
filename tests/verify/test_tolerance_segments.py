"""``critera verify`` under tolerances and a tracking error: the segment kinematics' det M,
det J_n, τ and criterion enclosures over the tolerance and tracking boxes
(``segment_context(…).actual``) contain the values of robots drawn in the tolerance box
(corners included) at poses drawn in the tracking box of poses along the segments (point
statics of tests/tolerance_kin.py, R = Rz(C)·Ry(B)·Rx(A)); the criterion's certified bound
of every verified segment is above them; a singularity margin that the nominal robot keeps
and the tolerances break is not certified; zero tolerances change nothing."""

from __future__ import annotations

import dataclasses
import warnings
from pathlib import Path

import numpy as np
import pytest
from tolerance_kin import draws, statics_xyzabc

from critera import api
from critera.evaluation import ProblemFunctions
from critera.model.tolerance import Tolerance, Tracking
from critera.verify.program import verify_problem, verify_program
from critera.verify.segments import segment_context

EX = Path(__file__).resolve().parents[2] / "examples"
TOL = Tolerance((0.05,) * 6, (0.03,) * 6, 0.02)
TRK = Tracking(0.02, 0.01)
# blocks of the pocket program (critera solve examples/nategh2009/pocket.toml --gcode):
# straight moves at z = 820 mm, the yaw C turning along them
_AB = (-9.1507530935, 4.0501201089)
Q = np.array([[100.0, 0.0, 820.0, *_AB, -66.3242473009],
              [100.0, 35.0, 820.0, *_AB, -66.3242473009],
              [98.096988313, 44.567085809, 820.0, *_AB, -43.8242471680],
              [88.767323844, 55.803836374, 820.0, *_AB, -9.8199457479]])
W = np.array([1500.0, -500.0, -800.0, 0.0, 0.0, 30000.0])  # pocket.toml's [wrench]


def _pocket():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return api.load_problem(EX / "nategh2009" / "pocket.toml")


def _problem(tol, trk, **kw):
    """The verify problem of pocket.toml's robot (with ``tol``, ``trk``), criterion
    (max |τ_i|) and load."""
    p = _pocket()
    robot = dataclasses.replace(p.robot, tolerance=tol, tracking=trk)
    return verify_problem(robot, api.default_registry(), criterion=p.criterion, wrench=p.wrench,
                          **kw)


def _program(tmp_path):
    path = tmp_path / "p.ngc"
    path.write_text("(test)\nG90 G61\n" + "".join(
        "G1 " + " ".join(f"{k}{v:.10f}" for k, v in zip("XYZABC", q)) + "\n" for q in Q)
        + "M2\n")
    return path


def _samples(robot, q0, q1, s_values, rng, n_robots=12, n_poses=2):
    """``(s, det, det_n, τ)`` of robots drawn in the tolerance box at poses drawn in the
    tracking box of ``q0 + s(q1 − q0)``, for each s of ``s_values``."""
    A0, b0 = np.asarray(robot.base, float), np.asarray(robot.platform, float)
    L = float(robot.length_scale)
    half = np.array([TRK.position] * 3 + [TRK.orientation_deg] * 3)
    for dA, db in zip(draws(rng, n_robots, np.full((6, 3), TOL.base_joint[0])),
                      draws(rng, n_robots, np.full((6, 3), TOL.platform_joint[0]))):
        for s in s_values:
            for dq in draws(rng, n_poses, half):
                q = q0 + s * (q1 - q0) + dq
                rho, det, _, tau = statics_xyzabc(A0 + dA, b0 + db, q, W)
                yield s, det, det / (np.prod(rho) * L ** 3), tau


@pytest.mark.parametrize("kernel", ["numpy", "compiled"])
@pytest.mark.parametrize("centred", [True, False])
def test_segment_enclosures_contain_every_robot_and_pose_of_the_boxes(monkeypatch, kernel,
                                                                      centred):
    """Boxes of s on three segments (thin ones among them): det M, det J_n, τ and the
    criterion of the drawn robots and poses lie in the enclosures over the boxes; some lie
    outside the nominal ones (the check can fail)."""
    monkeypatch.setenv("CRITERA_KERNEL", kernel)
    rng = np.random.default_rng(26)
    p = _problem(TOL, TRK)
    funcs = ProblemFunctions(p)
    seg = np.array([0, 1, 2, 1, 2])
    s_lo = np.array([0.0, 0.25, 0.5, 0.9, 0.3])
    s_hi = np.array([1.0, 0.375, 0.5, 0.9, 0.3125])
    q0, q1 = Q[seg], Q[seg + 1]
    ctx = segment_context(funcs, q0, q1, s_lo, s_hi, centred=centred)
    act = ctx.actual
    assert act is not ctx
    crit = funcs.criterion_interval(ctx, actual=True)
    nominal = funcs.criterion_interval(ctx)
    outside = 0

    def inside(iv, k, v, rel=1e-9):
        e = rel * np.abs(v)  # the point formulas' own rounding
        lo, hi = np.asarray(iv.lo, float)[k], np.asarray(iv.hi, float)[k]
        return bool(np.all((lo - e <= v) & (v <= hi + e)))

    for k in range(seg.size):
        s_values = np.unique([s_lo[k], s_hi[k], rng.uniform(s_lo[k], s_hi[k])])
        for s, det, det_n, tau in _samples(p.robot, q0[k], q1[k], s_values, rng):
            c = float(np.max(np.abs(tau)))
            assert inside(act.det, k, det) and inside(act.det_n, k, det_n)
            assert inside(act.tau, k, tau) and inside(crit, k, c)
            outside += not (inside(ctx.det, k, det) and inside(nominal, k, c))
    assert outside > 0


@pytest.mark.parametrize("kernel", ["numpy", "compiled"])
def test_arc_segment_enclosures_contain_every_robot_and_pose_of_the_boxes(monkeypatch, kernel):
    """A G3 arc of radius 25 mm about (75, 35) through 36° (the pocket's corner), the yaw
    turning along it, in boxes of s: det M, det J_n and the criterion of the drawn robots at
    poses drawn in the tracking box of the arc's poses lie in the enclosures."""
    import math

    monkeypatch.setenv("CRITERA_KERNEL", kernel)
    rng = np.random.default_rng(29)
    p = _problem(TOL, TRK)
    funcs = ProblemFunctions(p)
    cx, cy, r, delta = 75.0, 35.0, 25.0, math.radians(36.0)
    q0 = np.array([100.0, 35.0, 820.0, *_AB, -66.3242473009])
    q1 = np.array([cx + r * math.cos(delta), cy + r * math.sin(delta), 820.0, *_AB, -43.824])
    s_lo, s_hi = np.array([0.0, 0.5, 0.7]), np.array([1.0, 0.5625, 0.7])
    arcs = np.tile([cx, cy, r, r, 0.0, delta], (3, 1))
    ctx = segment_context(funcs, np.tile(q0, (3, 1)), np.tile(q1, (3, 1)), s_lo, s_hi,
                          arcs=arcs)
    act, crit = ctx.actual, funcs.criterion_interval(ctx, actual=True)
    A0, b0 = np.asarray(p.robot.base, float), np.asarray(p.robot.platform, float)
    L = float(p.robot.length_scale)
    half = np.array([TRK.position] * 3 + [TRK.orientation_deg] * 3)
    for k in range(3):
        for dA, db in zip(draws(rng, 8, np.full((6, 3), TOL.base_joint[0])),
                          draws(rng, 8, np.full((6, 3), TOL.platform_joint[0]))):
            for s in np.unique([s_lo[k], s_hi[k], rng.uniform(s_lo[k], s_hi[k])]):
                q = q0 + s * (q1 - q0)  # z and the rotary axes linear in s
                q[:2] = cx + r * math.cos(s * delta), cy + r * math.sin(s * delta)
                for dq in draws(rng, 2, half):
                    rho, det, _, tau = statics_xyzabc(A0 + dA, b0 + db, q + dq, W)
                    det_n, c = det / (np.prod(rho) * L ** 3), float(np.max(np.abs(tau)))
                    for iv, v in ((act.det, det), (act.det_n, det_n), (crit, c)):
                        e = 1e-9 * abs(v)
                        assert np.asarray(iv.lo)[k] - e <= v <= np.asarray(iv.hi)[k] + e


@pytest.mark.parametrize("kernel", ["numpy", "compiled"])
def test_verify_criterion_bound_holds_over_the_boxes(tmp_path, monkeypatch, kernel):
    """The per-move certified bound of the criterion (to 0.5 N) under the tolerances is above
    max |τ_i| of every robot and pose drawn along each segment; the nominal run's bound is
    not (the tolerances reach above it), and its lower bounds are the same."""
    monkeypatch.setenv("CRITERA_KERNEL", kernel)
    rng = np.random.default_rng(27)
    path = _program(tmp_path)
    res = verify_program(path, _problem(TOL, TRK), with_criterion=True, accuracy=0.5)
    nom = verify_program(path, _problem(None, None), with_criterion=True, accuracy=0.5)
    assert res.status == "ok" and nom.status == "ok", (res.first, nom.first)
    robot = _problem(None, None).robot
    above_nominal = 0
    for i in range(len(Q)):
        q0 = Q[i - 1] if i else Q[0]
        s_values = np.linspace(0.0, 1.0, 9) if i else [1.0]
        worst = max(float(np.max(np.abs(tau)))
                    for _, _, _, tau in _samples(robot, q0, Q[i], s_values, rng))
        assert worst <= res.upper[i], (i, worst, res.upper[i])
        above_nominal += worst > nom.upper[i]
    assert above_nominal > 0
    assert np.array_equal(res.lower, nom.lower)
    assert res.worst["upper_bound"] == float(np.max(res.upper)) > nom.worst["upper_bound"]


def _det_n_min(robot):
    A0, b0 = np.asarray(robot.base, float), np.asarray(robot.platform, float)
    L = float(robot.length_scale)
    out = []
    for i in range(1, len(Q)):
        for s in np.linspace(0.0, 1.0, 401):
            rho, det, _, _ = statics_xyzabc(A0, b0, Q[i - 1] + s * (Q[i] - Q[i - 1]), W)
            out.append(abs(det) / (np.prod(rho) * L ** 3))
    return min(out)


@pytest.mark.parametrize("kernel", ["numpy", "compiled"])
def test_singularity_margin_kept_nominally_broken_by_the_tolerances(tmp_path, monkeypatch,
                                                                   kernel):
    """det_rel_min 0.1 % below the least |det J_n| of the nominal robot along the program:
    verify certifies it for the nominal robot; under the tolerances a drawn robot goes
    below it, and verify does not certify the program: its first segment not ok names the
    singularity, with det J_n's range over the tolerance box."""
    monkeypatch.setenv("CRITERA_KERNEL", kernel)
    rng = np.random.default_rng(28)
    path = _program(tmp_path)
    robot = _problem(None, None).robot
    threshold = _det_n_min(robot) * (1 - 1e-3)
    nominal = verify_program(path, _problem(None, None, det_min=0.0, det_rel_min=threshold))
    assert nominal.status == "ok", nominal.first
    broken = min(abs(det_n) for i in range(1, len(Q))
                 for _, _, det_n, _ in _samples(robot, Q[i - 1], Q[i], [0.0, 1.0], rng, 8, 2))
    assert broken < threshold  # some robot of the box does break it
    res = verify_program(path, _problem(TOL, TRK, det_min=0.0, det_rel_min=threshold))
    assert res.status in ("violated", "undecided")
    assert res.first["constraint"] == "singularity"
    assert "over the tolerance box" in res.first["why"], res.first["why"]
    assert "over the tolerance box" not in " ".join(d["why"] for d in nominal.details)


def test_zero_tolerances_give_the_nominal_verdicts_and_bounds(tmp_path):
    """Tolerances and a tracking error of 0 build no box: every verdict, bound and box
    count is that of the robot without them."""
    path = _program(tmp_path)
    a = verify_program(path, _problem(Tolerance(), Tracking()), with_criterion=True,
                       accuracy=0.5)
    b = verify_program(path, _problem(None, None), with_criterion=True, accuracy=0.5)
    assert (a.status, a.boxes, a.counts, a.worst) == (b.status, b.boxes, b.counts, b.worst)
    assert np.array_equal(a.upper, b.upper) and np.array_equal(a.lower, b.lower)


def _summary(result) -> str:
    import io

    from rich.console import Console

    from critera.report.verify_summary import print_verify

    con = Console(width=400, record=True, file=io.StringIO())
    print_verify(con, result)
    return " ".join(con.export_text().split())


def test_verify_json_and_summary_say_what_the_tolerances_cover(tmp_path):
    """verify's JSON: ``tolerance.covers`` says that the singularity measure and the
    criterion's bound hold over the boxes, and the criterion's meaning says so too; so does
    the summary's criterion row; neither says it without tolerances."""
    from critera.verify.document import verify_document

    path = _program(tmp_path)
    p = _problem(TOL, TRK)
    res = verify_program(path, p, with_criterion=True)
    doc = verify_document(res, p, per_move=False)
    covers = doc["tolerance"]["covers"]
    held = covers.split(" hold for every robot")[0]
    assert "singularity measure" in held and "criterion" in held
    assert "every robot within the tolerances" in doc["criterion"]["meaning"]
    assert "on the whole program, every robot within the tolerances" in _summary(res)
    p0 = _problem(None, None)
    res0 = verify_program(path, p0, with_criterion=True)
    doc0 = verify_document(res0, p0, per_move=False)
    assert "every robot" not in doc0["criterion"]["meaning"]
    assert "every robot" not in _summary(res0)


@pytest.mark.parametrize("kernel", ["numpy", "compiled"])
def test_refined_bound_over_the_boxes_is_tighter_and_still_certified(tmp_path, monkeypatch,
                                                                    kernel):
    """Under the tolerances each segment's bound over the boxes is refined (the boxes that
    carry it cut, a few rounds): it is at most the unrefined bound (no rounds), below it on
    some segment, and still above max |τ_i| of every robot and pose drawn along the segment
    (corners of the tolerance box among them); verdicts, lower bounds and boxes are those of
    the unrefined run."""
    from critera.verify import certify

    monkeypatch.setenv("CRITERA_KERNEL", kernel)
    rng = np.random.default_rng(30)
    path = _program(tmp_path)
    res = verify_program(path, _problem(TOL, TRK), with_criterion=True, accuracy=0.5)
    monkeypatch.setattr(certify, "REFINE_ROUNDS", 0)
    raw = verify_program(path, _problem(TOL, TRK), with_criterion=True, accuracy=0.5)
    assert res.status == raw.status == "ok"
    assert np.all(res.upper <= raw.upper) and np.any(res.upper < raw.upper)
    assert np.array_equal(res.lower, raw.lower) and res.boxes == raw.boxes
    robot = _problem(None, None).robot
    for i in range(len(Q)):
        q0 = Q[i - 1] if i else Q[0]
        s_values = np.linspace(0.0, 1.0, 17) if i else [1.0]
        worst = max(float(np.max(np.abs(tau)))
                    for _, _, _, tau in _samples(robot, q0, Q[i], s_values, rng, 16, 3))
        assert worst <= res.upper[i], (i, worst, res.upper[i])


def test_no_invalid_value_warning_with_the_default_relative_accuracy(tmp_path):
    """The default relative accuracy on a segment with no finite lower bound yet computes
    no nan (no RuntimeWarning); the verdicts and bounds are those of the same run with the
    warnings silenced."""
    path = _program(tmp_path)
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        res = verify_program(path, _problem(TOL, TRK), with_criterion=True)
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        again = verify_program(path, _problem(TOL, TRK), with_criterion=True)
    assert res.status == again.status == "ok"
    assert np.array_equal(res.upper, again.upper) and np.array_equal(res.lower, again.lower)


def test_without_tolerances_nothing_is_refined(tmp_path, monkeypatch):
    """Without tolerances or a tracking error the bound is not refined: the refinement is
    never called (the nominal verdicts and bounds are unchanged)."""
    from critera.verify import certify

    def boom(*a, **k):
        raise AssertionError("refined without tolerances")

    monkeypatch.setattr(certify, "_refined_upper", boom)
    res = verify_program(_program(tmp_path), _problem(None, None), with_criterion=True,
                         accuracy=0.5)
    assert res.status == "ok"


@pytest.mark.slow
def test_refined_bound_is_tighter_on_the_shipped_pocket(tmp_path, monkeypatch):
    """``critera solve examples/nategh2009/pocket.toml --gcode`` then ``critera verify`` of
    it with the problem: the worst certified bound over the boxes is below the unrefined one
    and at least the nominal robot's lower bound of the maximum; every segment's bound is at
    most its unrefined one; the verdicts are the same."""
    import json
    import sys

    from critera.verify import certify

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from verify_sampling import cli

    problem = EX / "nategh2009" / "pocket.toml"
    ngc = tmp_path / "pocket.ngc"
    assert cli("solve", problem, "--gcode", ngc, "-q").exit_code == 0
    docs = []
    for rounds in (certify.REFINE_ROUNDS, 0):
        monkeypatch.setattr(certify, "REFINE_ROUNDS", rounds)
        out = tmp_path / f"v{rounds}.json"
        assert cli("verify", ngc, "--problem", problem, "--json", out).exit_code == 0
        docs.append(json.loads(out.read_text()))
    new, old = docs
    assert new["status"] == old["status"] == "ok" and new["counts"] == old["counts"]
    a, b = new["criterion"], old["criterion"]
    assert b["lower_bound_of_max"] <= a["worst_upper_bound"] < b["worst_upper_bound"]
    assert all(r[1] == s[1] and r[2] <= s[2] and r[3] == s[3]
               for r, s in zip(new["per_move"], old["per_move"]))


@pytest.mark.parametrize("kernel", ["numpy", "compiled"])
def test_a_margin_the_tolerances_break_gives_up_early_with_the_same_verdicts(
        tmp_path, monkeypatch, kernel):
    """det_rel_min just below the nominal robot's least |det J_n| (0.1 % to 5 %): with the
    give-up (a segment whose undecided boxes the nominal robot passes and one of whose
    midpoints is not proved as a thin box over the tolerance box is left undecided early)
    every segment's verdict is that of full halving (the give-up off), proved segments
    included; where the tolerances break the margin it evaluates fewer boxes, and a
    segment given up names the singularity (not "too many open boxes")."""
    from critera.verify import certify

    monkeypatch.setenv("CRITERA_KERNEL", kernel)
    path = _program(tmp_path)
    base = _det_n_min(_problem(None, None).robot)
    fewer = given_up = 0
    verdicts = set()
    for f in (1e-3, 1e-2, 2e-2, 3e-2, 5e-2):
        p = _problem(TOL, TRK, det_min=0.0, det_rel_min=base * (1 - f))
        monkeypatch.setattr(certify, "HOPELESS_FROM", 32)
        early = verify_program(path, p)
        monkeypatch.setattr(certify, "HOPELESS_FROM", 10 ** 9)
        full = verify_program(path, p)
        assert np.array_equal(early.seg_status, full.seg_status), f
        assert early.status == full.status
        assert early.boxes <= full.boxes
        fewer += early.boxes < full.boxes
        verdicts.add(early.status)
        named = [sum(d["constraint"] == "singularity" for d in r.details) for r in (early, full)]
        assert all(d["constraint"] in ("singularity", "(too many open boxes)")
                   for d in early.details)
        given_up += named[0] > named[1]
    assert fewer >= 2 and given_up >= 2 and verdicts == {"ok", "undecided"}
