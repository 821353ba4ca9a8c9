"""Point kinematics against the SPEC check values and an independent formulation."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from critera.kinematics import PointContext, rotation_matrices

from helpers import BASE, PLATFORM

ROBOT = SimpleNamespace(base=BASE, platform=PLATFORM, leg_min=np.full(6, 55.0), leg_max=np.full(6, 59.0))
W = np.array([100.0, 0, 900, 0, 0, 0])


def ctx_at(phi, x=0.0, y=0.0, z=56.0, psi=0.0, theta=0.0, wrench=W):
    return PointContext(ROBOT, dict(x=x, y=y, z=z, psi=psi, theta=theta, phi=phi), wrench)


def test_check_values_of_the_spec():
    c = ctx_at(np.radians([0.0, 30.0]))
    crit = np.abs(c.tau).max(axis=1)
    assert crit[0] == pytest.approx(908.07, abs=0.005)
    assert crit[1] == pytest.approx(1131.69, abs=0.005)


def _rz(a):
    return np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])


def _rx(a):
    return np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])


def test_rotation_is_zxz():
    psi, theta, phi = 0.3, -0.2, 1.1
    expected = _rz(psi) @ _rx(theta) @ _rz(phi)
    assert np.allclose(rotation_matrices([psi], [theta], [phi])[0], expected, atol=1e-15)
    axis = expected @ np.array([0, 0, 1.0])
    assert np.allclose(axis, [math.sin(psi) * math.sin(theta), -math.cos(psi) * math.sin(theta),
                              math.cos(theta)])


def _legs(C, R):
    return np.linalg.norm(C + PLATFORM @ R.T - BASE, axis=1)


def _ry(a):
    return np.array([[math.cos(a), 0, math.sin(a)], [0, 1, 0], [-math.sin(a), 0, math.cos(a)]])


def _axis_rotation(k, h):
    """Rotation by ``h`` about base axis k (x, y, z)."""
    return (_rx, _ry, _rz)[k](h)


@pytest.mark.parametrize("pose", [
    (0.0, 0.0, 56.0, 0.0, 0.0, 0.0),
    (1.5, -2.0, 56.5, 0.4, math.radians(12), math.radians(25)),
    (-3.0, 1.0, 55.5, -1.2, math.radians(8), math.radians(-40)),
])
def test_tau_by_virtual_work(pose):
    """τ from the 6×6 solve equals τ from finite differences of the leg lengths.

    Virtual work: τ·δρ = W·(δC, δω) for every small displacement, so
    J⁻ᵀ τ = W with J⁻¹ = ∂ρ/∂(C, ω) computed here by central differences of
    leg lengths from the geometry alone (rotations about base axes through C).
    """
    x, y, z, psi, theta, phi = pose
    wrench = np.array([120.0, -40.0, 900.0, 15.0, -30.0, 60.0])
    C = np.array([x, y, z])
    R = _rz(psi) @ _rx(theta) @ _rz(phi)
    h = 1e-6
    J = np.empty((6, 6))
    for k in range(3):
        e = np.zeros(3)
        e[k] = h
        J[:, k] = (_legs(C + e, R) - _legs(C - e, R)) / (2 * h)
        J[:, 3 + k] = (_legs(C, _axis_rotation(k, h) @ R) - _legs(C, _axis_rotation(k, -h) @ R)) / (2 * h)
    tau_vw = np.linalg.solve(J.T, wrench)
    c = ctx_at(phi, x, y, z, psi, theta, wrench)
    assert np.allclose(c.tau[0], tau_vw, rtol=1e-6, atol=1e-6 * np.abs(tau_vw).max())
    assert np.allclose(c.rho[0], _legs(C, R), rtol=1e-14)
    # det J^-1 = det M / prod(rho)
    assert np.linalg.det(J) == pytest.approx(c.det[0] / np.prod(c.rho[0]), rel=1e-6)


def test_vectorised_over_poses():
    phis = np.linspace(-1, 1, 7)
    c = ctx_at(phis)
    for i, phi in enumerate(phis):
        one = ctx_at(phi)
        assert np.allclose(c.tau[i], one.tau[0]) and np.allclose(c.rho[i], one.rho[0])
