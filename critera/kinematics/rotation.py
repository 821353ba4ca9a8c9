"""The platform's orientation ``R = Rz(ψ)·Rx(θ)·Rz(φ)`` (docs/conventions.md).

:func:`rotation_matrices` gives point values in floats (numpy's own rounding, no
enclosure): the point kinematics (:class:`~critera.kinematics.point.PointContext`) and
the post-processors use it.  The interval kinematics never forms R; it works through the
forms of :mod:`critera.kinematics.forms`.
"""

from __future__ import annotations

import numpy as np


def rotation_matrices(psi, theta, phi) -> np.ndarray:
    """``Rz(ψ)·Rx(θ)·Rz(φ)`` for arrays of angles, shape ``(n, 3, 3)``."""
    psi, theta, phi = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (psi, theta, phi)))
    cp, sp = np.cos(psi), np.sin(psi)
    ct, st = np.cos(theta), np.sin(theta)
    cf, sf = np.cos(phi), np.sin(phi)
    R = np.empty(psi.shape + (3, 3))
    R[..., 0, 0] = cp * cf - sp * ct * sf
    R[..., 0, 1] = -cp * sf - sp * ct * cf
    R[..., 0, 2] = sp * st
    R[..., 1, 0] = sp * cf + cp * ct * sf
    R[..., 1, 1] = -sp * sf + cp * ct * cf
    R[..., 1, 2] = -cp * st
    R[..., 2, 0] = st * sf
    R[..., 2, 1] = st * cf
    R[..., 2, 2] = ct
    return R
