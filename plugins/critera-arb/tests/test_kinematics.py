"""critera's interval kinematics on the arb backend: the generic path (no prepared
trigonometric forms, no unchecked constructor: acos_bsin and interval elimination)
contains the point kinematics at sampled poses of each box, like the core's
test_generic_backend_path_without_fast_kernels."""

from __future__ import annotations

from types import SimpleNamespace

import mpmath
import numpy as np
import pytest

import critera_arb as A
from critera.intervals.backend import NUMPY_BACKEND, REQUIRED_OPS
from critera.kinematics import IntervalContext, PointContext
from critera.model.loaders import load_problem

B = A.ARB_BACKEND
WRENCH = np.array([100.0, -60.0, 900.0, 350.0, -200.0, 120.0])
POSES = [
    dict(x=0.0, y=0.0, z=56.0, psi=0.0, theta=0.0),
    dict(x=1.5, y=-2.0, z=56.5, psi=0.3, theta=0.25),
]


@pytest.fixture(scope="module")
def robot(pose_toml):
    return load_problem(pose_toml).robot


def _contexts(robot, backend, pose, phi_lo, phi_hi):
    n = phi_lo.size
    P = {k: backend.interval(np.array([v]), np.array([v])) for k, v in pose.items()}
    P["phi"] = backend.interval(phi_lo, phi_hi)
    W = [backend.interval(np.full(n, w), np.full(n, w)) for w in WRENCH]
    return IntervalContext(robot, P, W, backend.interval(np.zeros(n), np.zeros(n)), backend,
                           det_min=1e9)


def _exact_kinematics(robot, pose, phi, wrench):
    """ρ², M, det M and τ at one pose, by mpmath at 200 bits (the inputs are exact floats)."""
    f = mpmath.mpf
    cp, sp = mpmath.cos(f(pose["psi"])), mpmath.sin(f(pose["psi"]))
    ct, st = mpmath.cos(f(pose["theta"])), mpmath.sin(f(pose["theta"]))
    cf, sf = mpmath.cos(f(phi)), mpmath.sin(f(phi))
    Rz = lambda c, s: mpmath.matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])  # noqa: E731
    Rx = mpmath.matrix([[1, 0, 0], [0, ct, -st], [0, st, ct]])
    R = Rz(cp, sp) * Rx * Rz(cf, sf)
    C = mpmath.matrix([f(pose["x"]), f(pose["y"]), f(pose["z"])])
    M = mpmath.matrix(6, 6)
    rho = []
    for i in range(6):
        CB = R * mpmath.matrix([f(v) for v in robot.platform[i]])
        AB = C + CB - mpmath.matrix([f(v) for v in robot.base[i]])
        cross = [CB[1] * AB[2] - CB[2] * AB[1], CB[2] * AB[0] - CB[0] * AB[2],
                 CB[0] * AB[1] - CB[1] * AB[0]]
        for j in range(3):
            M[i, j], M[i, 3 + j] = AB[j], cross[j]
        rho.append(mpmath.sqrt(AB[0] ** 2 + AB[1] ** 2 + AB[2] ** 2))
    sigma = mpmath.lu_solve(M.T, mpmath.matrix([f(w) for w in wrench]))
    return [r * r for r in rho], M, mpmath.det(M), [rho[i] * sigma[i] for i in range(6)]


def _inside(lo, hi, v) -> bool:
    return mpmath.mpf(float(lo)) <= v <= mpmath.mpf(float(hi))


@pytest.mark.parametrize("pose", POSES)
def test_generic_path_contains_the_exact_kinematics(robot, pose):
    mpmath.mp.prec = 200
    n, k = 8, 4
    phi_lo = np.linspace(-2.0, 2.0, n)
    phi_hi = phi_lo + np.where(np.arange(n) % 3 == 0, 0.0, 1e-3)  # a few point boxes
    ic = _contexts(robot, B, pose, phi_lo, phi_hi)
    assert ic.prepared_forms is None  # the generic path
    for name, iv in (("rho2", ic.rho2), ("rho", ic.rho), ("tau", ic.tau)):
        assert isinstance(iv, A.ArbInterval), name
    M_lo, M_hi = ic.M_arrays
    for b in range(n):
        for t in np.linspace(0.0, 1.0, k):
            phi = min(phi_lo[b] + t * (phi_hi[b] - phi_lo[b]), phi_hi[b])
            rho2, M, det, tau = _exact_kinematics(robot, pose, phi, WRENCH)
            for i in range(6):
                assert _inside(ic.rho2.lo[b, i], ic.rho2.hi[b, i], rho2[i]), (b, i, phi)
                assert _inside(ic.rho.lo[b, i], ic.rho.hi[b, i], mpmath.sqrt(rho2[i]))
                assert _inside(ic.tau.lo[b, i], ic.tau.hi[b, i], tau[i]), (b, i, phi)
                for j in range(6):
                    assert _inside(M_lo[b, i, j], M_hi[b, i, j], M[i, j])
            assert _inside(ic.det.lo[b], ic.det.hi[b], det)
    # the float point kinematics agree to rounding
    pc = PointContext(robot, dict(pose, phi=phi_lo), WRENCH)
    assert np.all(pc.rho >= ic.rho.lo * (1 - 1e-12)) and np.all(pc.rho <= ic.rho.hi * (1 + 1e-12))


def test_arb_and_numpy_generic_enclosures_agree(robot):
    """Same formulas on both backends: the enclosures overlap and have about the same
    width (the arb one is not looser by more than rounding)."""
    plain = SimpleNamespace(name="plain", **{op: getattr(NUMPY_BACKEND, op) for op in REQUIRED_OPS})
    pose = POSES[1]
    phi_lo = np.linspace(-1.0, 1.0, 8)
    phi_hi = phi_lo + 2e-3
    a = _contexts(robot, B, pose, phi_lo, phi_hi)
    b = _contexts(robot, plain, pose, phi_lo, phi_hi)
    for name in ("rho2", "rho", "tau"):
        x, y = getattr(a, name), getattr(b, name)
        assert np.all(np.maximum(x.lo, y.lo) <= np.minimum(x.hi, y.hi)), name
        wa, wb = x.hi - x.lo, y.hi - y.lo
        assert np.all(wa <= wb * (1 + 1e-6) + 1e-9 * np.abs(y.hi)), name
