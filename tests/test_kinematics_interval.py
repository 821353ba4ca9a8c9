"""Interval kinematics contain the point kinematics at every sampled pose of each box."""

import math

import numpy as np
import pytest

from critera.intervals.backend import NUMPY_BACKEND as B
from critera.kinematics import IntervalContext, PointContext
from critera.model.robot import Robot

from helpers import BASE, PLATFORM

ROBOT = Robot(name="spec", base=BASE, platform=PLATFORM, leg_min=np.full(6, 55.0),
              leg_max=np.full(6, 59.0), tables={}, path=None)
WRENCH = np.array([100.0, -60.0, 900.0, 350.0, -200.0, 120.0])


def _iv(lo, hi):
    return B.interval(np.asarray(lo, float), np.asarray(hi, float))


def _contexts(pose_lo, pose_hi, phi_lo, phi_hi, shared=None):
    n = phi_lo.size
    pose = {k: _iv(np.broadcast_to(pose_lo[k], (np.size(pose_lo[k]),)),
                   np.broadcast_to(pose_hi[k], (np.size(pose_hi[k]),))) for k in pose_lo}
    pose["phi"] = _iv(phi_lo, phi_hi)
    W = [_iv(np.full(n, w), np.full(n, w)) for w in WRENCH]
    T = _iv(np.zeros(n), np.zeros(n))
    return IntervalContext(ROBOT, pose, W, T, B, det_min=1e9, shared=shared)


def _inside(values, iv):
    lo, hi = np.asarray(iv.lo), np.asarray(iv.hi)
    return np.all(values >= lo) and np.all(values <= hi)


POSES = [
    dict(x=0.0, y=0.0, z=56.0, psi=0.0, theta=0.0),
    dict(x=1.0, y=-2.0, z=56.5, psi=math.radians(30), theta=math.radians(10)),
    dict(x=-2.5, y=1.5, z=55.8, psi=math.radians(-60), theta=math.radians(15)),
]


@pytest.mark.parametrize("pose", POSES)
@pytest.mark.parametrize("width", [0.3, 1e-2, 1e-4, 0.0])
def test_fixed_pose_boxes_contain_samples(pose, width):
    rng = np.random.default_rng(7)
    n = 40
    phi_lo = rng.uniform(-math.pi, math.pi, n)
    phi_hi = phi_lo + width
    lo = {k: np.array([v]) for k, v in pose.items()}
    ic = _contexts(lo, lo, phi_lo, phi_hi, shared={})
    t = np.linspace(0.0, 1.0, 33)
    phis = (phi_lo[:, None] + (phi_hi - phi_lo)[:, None] * t[None, :])
    pc = PointContext(ROBOT, dict(pose, phi=phis.ravel()), WRENCH)
    k = t.size
    rho = pc.rho.reshape(n, k, 6)
    M = pc.M.reshape(n, k, 6, 6)
    det = pc.det.reshape(n, k)
    tau = pc.tau.reshape(n, k, 6)
    assert _inside(rho, _bcast(ic.rho, (n, k, 6)))
    Mlo, Mhi = ic.M_arrays
    assert np.all(M >= Mlo[:, None]) and np.all(M <= Mhi[:, None])
    assert np.all(det >= ic.det.lo[:, None]) and np.all(det <= ic.det.hi[:, None])
    tl, th = np.asarray(ic.tau.lo), np.asarray(ic.tau.hi)
    assert np.all(tau >= tl[:, None, :]) and np.all(tau <= th[:, None, :])
    if 0 < width <= 1e-4:  # narrow boxes: τ is enclosed almost exactly (mean-value form)
        spread = tau.max(axis=1) - tau.min(axis=1)
        assert np.all(th - tl <= 1.2 * spread + 1e-6 * np.abs(tau).max())


def _bcast(iv, shape):
    lo = np.asarray(iv.lo)[:, None, :]
    hi = np.asarray(iv.hi)[:, None, :]
    return B.interval(np.broadcast_to(lo, shape), np.broadcast_to(hi, shape))


def test_varying_partial_pose_boxes_contain_samples():
    """Boxes over x, y, z, ψ, θ too (as for a time cell of a trajectory)."""
    rng = np.random.default_rng(3)
    n = 30
    centre = dict(x=0.5, y=-1.0, z=56.2, psi=0.4, theta=math.radians(8))
    half = dict(x=0.05, y=0.05, z=0.02, psi=0.01, theta=0.002)
    lo = {k: np.full(n, v - half[k]) for k, v in centre.items()}
    hi = {k: np.full(n, v + half[k]) for k, v in centre.items()}
    phi_lo = rng.uniform(-1.0, 1.0, n)
    phi_hi = phi_lo + 0.01
    ic = _contexts(lo, hi, phi_lo, phi_hi)
    m = 200
    u = rng.random((n, m, 6))
    pose = {k: lo[k][:, None] + (hi[k] - lo[k])[:, None] * u[..., j]
            for j, k in enumerate(("x", "y", "z", "psi", "theta"))}
    pose["phi"] = phi_lo[:, None] + (phi_hi - phi_lo)[:, None] * u[..., 5]
    pc = PointContext(ROBOT, {k: v.ravel() for k, v in pose.items()}, WRENCH)
    rho = pc.rho.reshape(n, m, 6)
    tau = pc.tau.reshape(n, m, 6)
    det = pc.det.reshape(n, m)
    assert np.all(rho >= np.asarray(ic.rho.lo)[:, None]) and np.all(rho <= np.asarray(ic.rho.hi)[:, None])
    assert np.all(det >= ic.det.lo[:, None]) and np.all(det <= ic.det.hi[:, None])
    ok = ic.sigma_ok
    assert ok.any()
    tl, th = np.asarray(ic.tau.lo), np.asarray(ic.tau.hi)
    assert np.all(tau >= tl[:, None]) and np.all(tau <= th[:, None])


def test_platform_and_base_points_off_their_planes():
    """Joint centres with non-zero z (the c-vector path of the forms)."""
    global ROBOT
    saved = ROBOT
    plat = PLATFORM.copy()
    plat[:, 2] = [0.5, -0.3, 0.2, 0.0, -0.4, 0.1]
    base = BASE.copy()
    base[:, 2] = [0.0, 0.3, -0.2, 0.1, 0.0, -0.1]
    ROBOT = Robot(name="offplane", base=base, platform=plat, leg_min=np.full(6, 55.0),
                  leg_max=np.full(6, 59.0), tables={}, path=None)
    try:
        pose = dict(x=0.7, y=-0.4, z=56.1, psi=0.3, theta=math.radians(9))
        lo = {k: np.array([v]) for k, v in pose.items()}
        phi_lo = np.linspace(-3.0, 3.0, 25)
        phi_hi = phi_lo + 1e-3
        ic = _contexts(lo, lo, phi_lo, phi_hi, shared={})
        t = np.linspace(0, 1, 17)
        phis = phi_lo[:, None] + (phi_hi - phi_lo)[:, None] * t[None, :]
        pc = PointContext(ROBOT, dict(pose, phi=phis.ravel()), WRENCH)
        n, k = phi_lo.size, t.size
        rho, tau, det = pc.rho.reshape(n, k, 6), pc.tau.reshape(n, k, 6), pc.det.reshape(n, k)
        assert np.all(rho >= np.asarray(ic.rho.lo)[:, None]) and np.all(rho <= np.asarray(ic.rho.hi)[:, None])
        assert np.all(det >= ic.det.lo[:, None]) and np.all(det <= ic.det.hi[:, None])
        assert np.all(tau >= np.asarray(ic.tau.lo)[:, None]) and np.all(tau <= np.asarray(ic.tau.hi)[:, None])
    finally:
        ROBOT = saved


def test_generic_backend_path_without_fast_kernels():
    """A backend with only the required operations (no prepared forms, no unchecked wrap,
    no det polynomial): the kinematics falls back to acos_bsin and interval elimination."""
    from types import SimpleNamespace

    from critera.intervals.backend import NUMPY_BACKEND, REQUIRED_OPS

    plain = SimpleNamespace(name="plain", **{op: getattr(NUMPY_BACKEND, op) for op in REQUIRED_OPS})
    pose = POSES[1]
    n = 20
    phi_lo = np.linspace(-2.0, 2.0, n)
    phi_hi = phi_lo + 1e-3
    lo = {k: np.array([v]) for k, v in pose.items()}
    P = {k: plain.interval(np.asarray(v, float), np.asarray(v, float)) for k, v in lo.items()}
    P["phi"] = plain.interval(phi_lo, phi_hi)
    W = [plain.interval(np.full(n, w), np.full(n, w)) for w in WRENCH]
    ic = IntervalContext(ROBOT, P, W, plain.interval(np.zeros(n), np.zeros(n)), plain, det_min=1e9)
    assert ic.prepared_forms is None
    t = np.linspace(0, 1, 9)
    phis = phi_lo[:, None] + (phi_hi - phi_lo)[:, None] * t[None, :]
    pc = PointContext(ROBOT, dict(pose, phi=phis.ravel()), WRENCH)
    k = t.size
    rho, tau, det = pc.rho.reshape(n, k, 6), pc.tau.reshape(n, k, 6), pc.det.reshape(n, k)
    assert np.all(rho >= np.asarray(ic.rho.lo)[:, None]) and np.all(rho <= np.asarray(ic.rho.hi)[:, None])
    assert np.all(det >= ic.det.lo[:, None]) and np.all(det <= ic.det.hi[:, None])
    assert np.all(tau >= np.asarray(ic.tau.lo)[:, None]) and np.all(tau <= np.asarray(ic.tau.hi)[:, None])
