"""det M, det J_n, σ, τ and the criterion over the tolerance box of the joints and the
tracking box of the pose (critera.kinematics.tolerance_box): their enclosures contain the
values of every robot drawn in the tolerance box (corners included) at every pose drawn in
the tracking box, computed by point kinematics and statics written for the tests
(tests/tolerance_kin.py: R = Rz(ψ)·Rx(θ)·Rz(φ), AB_i = C + R·b_i − A_i, M's row i =
[AB_i, CB_i × AB_i], Mᵀσ = W, τ_i = ρ_i σ_i), independently of critera's kinematics; the
singularity constraint is refused where the tolerances break it; zero tolerances change
nothing.
"""

import dataclasses
import math
import warnings
from pathlib import Path

import numpy as np
import pytest

from critera import api
from critera.evaluation import ProblemFunctions
from critera.model.tolerance import Tolerance, Tracking, geometry_box
from helpers import nategh_pose as _problem
from tolerance_kin import draws as _draws
from tolerance_kin import statics

EX = Path(__file__).resolve().parent.parent / "examples"


TOL = Tolerance((0.05,) * 6, (0.03,) * 6, 0.02)
TRK = Tracking(0.02, 0.01)


def _inside(iv, v, k):
    lo, hi = np.asarray(iv.lo, float)[k], np.asarray(iv.hi, float)[k]
    return bool(np.all((lo <= v) & (v <= hi)))


def test_actual_enclosures_contain_every_robot_and_pose_of_the_boxes():
    rng = np.random.default_rng(2026)
    p = _problem(TOL, TRK)
    funcs = ProblemFunctions(p)
    B = funcs.backend
    phi_lo = np.radians(np.array([-40.0, -23.8, -5.0, 10.0, 35.0]))
    phi_hi = phi_lo + np.radians(np.array([1.0, 0.01, 0.5, 2.0, 0.001]))
    ictx = funcs.interval_context(B.wrap(phi_lo, phi_hi), B.wrap(np.zeros(5), np.zeros(5)))
    act = ictx.actual
    assert act is not ictx
    crit = funcs.criterion_interval(ictx, actual=True)
    W = np.array([w.point({}) for w in funcs.wrench], float).ravel()
    pp = p.pose
    C0 = np.array([pp.x, pp.y, pp.z])
    A0, b0 = np.asarray(p.robot.base, float), np.asarray(p.robot.platform, float)
    L = float(p.robot.length_scale)
    d = math.radians(TRK.orientation_deg)
    n_draws = 0
    for dA, db in zip(_draws(rng, 24, np.full((6, 3), 0.05)), _draws(rng, 24, np.full((6, 3), 0.03))):
        for dC, da in zip(_draws(rng, 3, np.full(3, TRK.position)), _draws(rng, 3, np.full(3, d))):
            for k in range(5):
                for t in (0.0, 1.0, rng.uniform()):
                    phi = phi_lo[k] + t * (phi_hi[k] - phi_lo[k])
                    rho, det, sigma, tau = statics(A0 + dA, b0 + db, C0 + dC, pp.psi + da[0],
                                                   pp.theta + da[1], phi + da[2], W)
                    # a few ulps of slack for the point formulas' own rounding
                    tol_d = 1e-9 * abs(det)
                    assert _inside(act.rho, rho, k)
                    assert np.asarray(act.det.lo)[k] - tol_d <= det <= np.asarray(act.det.hi)[k] + tol_d
                    det_n = det / (np.prod(rho) * L ** 3)
                    dn = 1e-9 * abs(det_n)
                    assert np.asarray(act.det_n.lo)[k] - dn <= det_n <= np.asarray(act.det_n.hi)[k] + dn
                    s = 1e-9 * np.abs(tau)
                    assert np.all(np.asarray(act.tau.lo)[k] - s <= tau)
                    assert np.all(tau <= np.asarray(act.tau.hi)[k] + s)
                    c = float(np.max(np.abs(tau)))  # the criterion: max |τ_i|
                    assert np.asarray(crit.lo)[k] - 1e-9 * c <= c <= np.asarray(crit.hi)[k] + 1e-9 * c
                    n_draws += 1
    assert n_draws == 24 * 3 * 5 * 3
    # the enclosures are those of the box, not the nominal ones: wider, and still tight
    nom = funcs.criterion_interval(ictx)
    k = 1
    assert np.asarray(crit.lo)[k] < np.asarray(nom.lo)[k] and np.asarray(crit.hi)[k] > np.asarray(nom.hi)[k]
    assert np.asarray(crit.hi)[k] - np.asarray(crit.lo)[k] < 0.05 * np.asarray(nom.hi)[k]


def test_point_statics_written_here_agree_with_critera():
    p = _problem(None, None)
    funcs = ProblemFunctions(p)
    phi = math.radians(-23.8)
    ctx = funcs.point_context(np.array([phi]))
    pp = p.pose
    rho, det, sigma, tau = statics(np.asarray(p.robot.base, float),
                                   np.asarray(p.robot.platform, float),
                                   [pp.x, pp.y, pp.z], pp.psi, pp.theta, phi, ctx.wrench[0])
    assert np.allclose(rho, ctx.rho[0], rtol=1e-12)
    assert math.isclose(det, float(ctx.det[0]), rel_tol=1e-9)
    assert np.allclose(tau, ctx.tau[0], rtol=1e-9)


def test_zero_tolerances_build_no_box_and_give_identical_answers():
    zero = _problem(Tolerance(), Tracking())
    assert geometry_box(zero.robot) is None
    leg_only = _problem(Tolerance(leg_length=0.02), None)
    assert geometry_box(leg_only.robot) is None  # a leg offset moves no joint
    none = _problem(None, None)
    a, b = api.solve(zero), api.solve(none)
    assert (a.status, a.pose.phi, a.pose.phi_range, a.pose.lower_bound, a.pose.upper_bound,
            a.pose.boxes) == (b.status, b.pose.phi, b.pose.phi_range, b.pose.lower_bound,
                              b.pose.upper_bound, b.pose.boxes)


def _best_det_n(p):
    """The largest |det J_n| over a fine sampling of φ with the legs within limits (and the
    φ where it is reached), for the nominal robot."""
    funcs = ProblemFunctions(p)
    phi = np.linspace(-math.pi, math.pi, 7201)
    ctx = funcs.point_context(phi)
    legs = np.all((ctx.rho >= p.robot.cert_leg_min) & (ctx.rho <= p.robot.cert_leg_max), axis=1)
    m = np.where(legs, np.abs(ctx.det_n), 0.0)
    k = int(np.argmax(m))
    return float(m[k]), float(phi[k])


@pytest.mark.parametrize("kernel", ["numpy", "compiled"])
def test_singularity_certified_nominally_refused_under_tolerances(monkeypatch, kernel):
    monkeypatch.setenv("CRITERA_KERNEL", kernel)
    base = _problem(None, None)
    best, _ = _best_det_n(base)
    # a threshold only a little below the best |det J_n|: the nominal robot keeps a few φ,
    # the robots within the tolerances do not all keep any
    q = dataclasses.replace(base, det_min=0.0, det_rel_min=best * (1 - 2e-4), accuracy=1e6,
                            width_min=1e-4)
    nominal = api.solve(q)
    assert nominal.status == "ok"
    tol = dataclasses.replace(q, robot=dataclasses.replace(q.robot, tolerance=TOL, tracking=TRK))
    refused = api.solve(tol)
    assert refused.status != "ok"
    assert "singularity stayed undecided" in (refused.reason or "")


def circle_pose(T):
    """examples/paper/circle.mpl, written out: a circle of radius 3 at z = 56, θ = 5°."""
    return (np.array([3 * math.sin(2 * math.pi * T), 3 * math.cos(2 * math.pi * T), 56.0]),
            0.0, math.radians(5.0))


@pytest.mark.parametrize("kernel", ["numpy", "compiled"])
def test_trajectory_cells_contain_every_robot_and_pose_of_the_boxes(monkeypatch, kernel):
    """Boxes φ × [T_lo, T_hi] of the circle (T-cells, thin times among them): τ, det M and
    det J_n of the actual robots and poses lie in the actual enclosures."""
    monkeypatch.setenv("CRITERA_KERNEL", kernel)
    rng = np.random.default_rng(7)
    tol, trk = Tolerance((0.05,) * 6, (0.05,) * 6, 0.02), Tracking(0.01, 0.005)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        p = api.load_problem(EX / "paper" / "circle_eps50.toml")
    p = dataclasses.replace(p, compare=[], robot=dataclasses.replace(
        p.robot, tolerance=tol, tracking=trk))
    funcs = ProblemFunctions(p)
    B = funcs.backend
    phi_lo = np.radians(np.array([-10.0, 0.0, 5.0, 12.0]))
    phi_hi = phi_lo + np.radians(np.array([0.5, 0.0, 0.01, 1.0]))
    T_lo = np.array([0.0, 0.25, 0.5, 0.7])
    T_hi = T_lo + np.array([0.01, 0.0, 0.001, 0.02])
    ictx = funcs.interval_context(B.wrap(phi_lo, phi_hi), B.wrap(T_lo, T_hi))
    act = ictx.actual
    crit = funcs.criterion_interval(ictx, actual=True)
    W = np.array([100.0, 0.0, 900.0, 0.0, 0.0, 0.0])
    A0, b0 = np.asarray(p.robot.base, float), np.asarray(p.robot.platform, float)
    L = float(p.robot.length_scale)
    d = math.radians(trk.orientation_deg)
    for dA, db in zip(_draws(rng, 16, np.full((6, 3), 0.05)), _draws(rng, 16, np.full((6, 3), 0.05))):
        for dC, da in zip(_draws(rng, 2, np.full(3, trk.position)), _draws(rng, 2, np.full(3, d))):
            for k in range(4):
                for t in (0.0, 1.0, rng.uniform()):
                    phi = phi_lo[k] + t * (phi_hi[k] - phi_lo[k])
                    C, psi, theta = circle_pose(T_lo[k] + rng.uniform() * (T_hi[k] - T_lo[k]))
                    rho, det, sigma, tau = statics(A0 + dA, b0 + db, C + dC, psi + da[0],
                                                   theta + da[1], phi + da[2], W)
                    e = 1e-9 * abs(det)
                    assert np.asarray(act.det.lo)[k] - e <= det <= np.asarray(act.det.hi)[k] + e
                    det_n = det / (np.prod(rho) * L ** 3)
                    e = 1e-9 * abs(det_n)
                    assert np.asarray(act.det_n.lo)[k] - e <= det_n <= np.asarray(act.det_n.hi)[k] + e
                    s = 1e-9 * np.abs(tau)
                    assert np.all(np.asarray(act.tau.lo)[k] - s <= tau)
                    assert np.all(tau <= np.asarray(act.tau.hi)[k] + s)
                    c = float(np.max(np.abs(tau)))
                    assert np.asarray(crit.lo)[k] - 1e-9 * c <= c <= np.asarray(crit.hi)[k] + 1e-9 * c


def test_pose_bound_over_the_tolerance_box_holds_for_every_robot_and_pose():
    """The certified answer's ``upper_bound_tolerances``: every robot drawn in the tolerance
    box, at every pose drawn in the tracking box of the commanded pose and at every φ of
    the certified range moved within the tracking box, has its criterion below it; the
    nominal run has none (and its JSON no such key)."""
    rng = np.random.default_rng(11)
    p = _problem(TOL, TRK)
    res = api.solve(p)
    a = res.pose
    assert res.status == "ok" and a.upper_bound_tolerances is not None
    assert a.upper_bound_tolerances >= a.upper_bound
    assert a.to_json()["upper_bound_tolerances"] == a.upper_bound_tolerances
    funcs = ProblemFunctions(p)
    W = np.array([w.point({}) for w in funcs.wrench], float).ravel()
    pp = p.pose
    C0 = np.array([pp.x, pp.y, pp.z])
    A0, b0 = np.asarray(p.robot.base, float), np.asarray(p.robot.platform, float)
    d = math.radians(TRK.orientation_deg)
    worst = -math.inf
    for dA, db, dC, da in zip(_draws(rng, 200, np.full((6, 3), 0.05)),
                              _draws(rng, 200, np.full((6, 3), 0.03)),
                              _draws(rng, 200, np.full(3, TRK.position)),
                              _draws(rng, 200, np.full(3, d))):
        phi = rng.uniform(*a.phi_range) + da[2]
        tau = statics(A0 + dA, b0 + db, C0 + dC, pp.psi + da[0], pp.theta + da[1], phi, W)[3]
        worst = max(worst, float(np.max(np.abs(tau))))
    assert worst <= a.upper_bound_tolerances
    assert worst > a.upper_bound  # the box's robots do reach above the nominal bound
    nominal = api.solve(_problem(None, None)).pose
    assert nominal.upper_bound_tolerances is None
    assert "upper_bound_tolerances" not in nominal.to_json()


def test_step_bounds_over_the_tolerance_box_hold_for_every_robot_and_pose():
    """Each certified step's ``upper_bound_tolerances`` (the circle, ten steps): robots in
    the tolerance box at poses in the tracking box, at T in the step and φ in its range,
    have their criterion below it."""
    rng = np.random.default_rng(12)
    tol, trk = Tolerance((0.05,) * 6, (0.05,) * 6, 0.02), Tracking(0.01, 0.005)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        p = api.load_problem(EX / "paper" / "circle_eps50.toml")
    p = dataclasses.replace(p, compare=[], robot=dataclasses.replace(
        p.robot, tolerance=tol, tracking=trk),
        trajectory=dataclasses.replace(p.trajectory, T1=0.1))
    res = api.solve(p)
    W = np.array([100.0, 0.0, 900.0, 0.0, 0.0, 0.0])
    A0, b0 = np.asarray(p.robot.base, float), np.asarray(p.robot.platform, float)
    d = math.radians(trk.orientation_deg)
    checked = 0
    for s in res.steps:
        if s.status != "ok":
            continue
        assert s.upper_bound_tolerances is not None and s.upper_bound_tolerances >= s.upper_bound
        rep = np.asarray(s.phi_range) - 2 * math.pi * s.turns
        for dA, db, dC, da in zip(_draws(rng, 20, np.full((6, 3), 0.05)),
                                  _draws(rng, 20, np.full((6, 3), 0.05)),
                                  _draws(rng, 20, np.full(3, trk.position)),
                                  _draws(rng, 20, np.full(3, d))):
            C, psi, theta = circle_pose(rng.uniform(s.t0, s.t1))
            phi = rng.uniform(*rep) + da[2]
            tau = statics(A0 + dA, b0 + db, C + dC, psi + da[0], theta + da[1], phi, W)[3]
            assert float(np.max(np.abs(tau))) <= s.upper_bound_tolerances
        checked += 1
    assert checked >= 5


def test_eval_prints_the_ranges_over_the_tolerance_box():
    """``critera eval`` with tolerances: the criterion's, det M's, det J_n's and τ's
    certified ranges hold the values of robots and poses drawn in the boxes (the shipped
    nategh2009 pose: joints ±0.02, tracking ±0.01, ±0.001°), and the table prints them
    rounded outward."""
    import re
    import subprocess
    import sys

    rng = np.random.default_rng(13)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        p = api.load_problem(EX / "nategh2009" / "pose.toml")
    phi0 = math.radians(-20.0)
    ev = api.evaluate(p, phi0)
    R = ev.ranges
    assert R is not None
    assert R["criterion"][0] <= ev.criterion <= R["criterion"][1]
    tol, trk = p.robot.tolerance, p.robot.tracking
    A0, b0 = np.asarray(p.robot.base, float), np.asarray(p.robot.platform, float)
    pp = p.pose
    C0 = np.array([pp.x, pp.y, pp.z])
    L = float(p.robot.length_scale)
    d = math.radians(trk.orientation_deg)
    for dA, db, dC, da in zip(_draws(rng, 60, np.full((6, 3), tol.base_joint[0])),
                              _draws(rng, 60, np.full((6, 3), tol.platform_joint[0])),
                              _draws(rng, 60, np.full(3, trk.position)),
                              _draws(rng, 60, np.full(3, d))):
        rho, det, sigma, tau = statics(A0 + dA, b0 + db, C0 + dC, pp.psi + da[0],
                                       pp.theta + da[1], phi0 + da[2], ev.wrench)
        e = 1e-9
        assert R["criterion"][0] - e * 4e3 <= np.max(np.abs(tau)) <= R["criterion"][1] + e * 4e3
        assert R["det"][0] * (1 - e) <= det <= R["det"][1] * (1 + e)
        det_n = det / (np.prod(rho) * L ** 3)
        assert R["det_n"][0] * (1 - e) <= det_n <= R["det_n"][1] * (1 + e)
        assert np.all(R["tau"][0] - e * 4e3 <= tau) and np.all(tau <= R["tau"][1] + e * 4e3)
    run = subprocess.run([sys.executable, "-m", "critera", "eval",
                          str(EX / "nategh2009" / "pose.toml"), "--phi-deg", "-20"],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    m = re.search(r"│ criterion\s+│\s+\[([-\d.e+]+), ([-\d.e+]+)\] │", run.stdout)
    assert m, run.stdout
    lo, hi = float(m.group(1)), float(m.group(2))
    assert lo <= R["criterion"][0] and R["criterion"][1] <= hi  # rounded outward
    assert hi - lo < 1.001 * (R["criterion"][1] - R["criterion"][0]) + 0.02
