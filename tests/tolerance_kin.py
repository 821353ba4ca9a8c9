"""Point kinematics and statics written for the tolerance tests, apart from critera's own:
the elementary rotations, the legs, det M and the leg forces of ``Mᵀσ = W``, ``τ_i = ρ_i σ_i``
(M's row i = ``[AB_i, CB_i × AB_i]``, ``AB_i = C + R·b_i − A_i``) for the z-x-z angles of a
problem (``R = Rz(ψ)·Rx(θ)·Rz(φ)``) or a program's x y z A B C (``R = Rz(C)·Ry(B)·Rx(A)``),
and (from tests/pointkin.py) the draws of robots and poses in the tolerance and tracking
boxes."""

from __future__ import annotations

import math

import numpy as np
from pointkin import box_draws as draws  # noqa: F401  (the draws in the boxes, shared)


def rz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rx(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def ry(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def statics_R(A, b, C, R, W):
    """``(ρ, det M, σ, τ)`` of the robot with base joints ``A`` and platform joints ``b``
    ((6, 3)) with the platform at ``C`` turned by ``R``, under the wrench ``W`` (6,)."""
    CB = b @ R.T
    AB = np.asarray(C, float) + CB - A
    M = np.hstack([AB, np.cross(CB, AB)])
    sigma = np.linalg.solve(M.T, W)
    rho = np.linalg.norm(AB, axis=1)
    return rho, np.linalg.det(M), sigma, rho * sigma


def statics(A, b, C, psi, theta, phi, W):
    """:func:`statics_R` at the z-x-z angles ψ, θ, φ (radians)."""
    return statics_R(A, b, C, rz(psi) @ rx(theta) @ rz(phi), W)


def statics_xyzabc(A, b, q, W):
    """:func:`statics_R` at a program's pose ``q`` = x y z A B C (degrees)."""
    R = rz(math.radians(q[5])) @ ry(math.radians(q[4])) @ rx(math.radians(q[3]))
    return statics_R(A, b, q[:3], R, W)
