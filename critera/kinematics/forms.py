"""The 42 trigonometric forms the interval kinematics is built from.

With ``Q = Rz(ψ)·Rx(θ)`` and the columns ``q1, q2, q3`` of ``Q``, ``CB_i = cos φ·a_i +
sin φ·b_i + c_i`` where ``a_i = bx q1 + by q2``, ``b_i = bx q2 − by q1``, ``c_i = bz q3``;
every entry of ``M`` and every ``ρ_i²`` is then ``α cos φ + β sin φ + γ``.
:func:`trig_forms` encloses the coefficients ``(α, β, γ)`` (and, given the derivatives
of the partial pose in T, their T-derivatives) over intervals of the partial pose, with
the backend's interval operations only: for every partial pose in the given intervals,
its coefficients lie in the returned intervals.  :func:`widen_pose` widens a pose by the
tracking box of the tolerances.
"""

from __future__ import annotations

import numpy as np


def trig_forms(B, robot, pose, dpose=None):
    """The 42 forms ``α cos φ + β sin φ + γ`` of M and ρ² over partial-pose intervals.

    Returns ``((α, β, γ), d)``: intervals of shape (m, 7, 6).  Index 0..5 of
    axis 1 are the six columns of M (``AB_i = cos φ a + sin φ b + (c + D)``, then
    ``CB_i × AB_i = CB_i × D_i = cos φ (a×D) + sin φ (b×D) + c×D``); index 6 is
    ``ρ_i²`` (``U = 2 D·a``, ``V = 2 D·b``, ``W = |D|² + |b_i|² + 2 D·c``); axis 2
    is the leg.  Computed with the three vector components stacked on one axis.

    With ``dpose`` (enclosures of dx/dT … dθ/dT over the same cells) ``d`` holds
    the coefficients' derivatives in T, by the chain and product rules on the
    same formulas (so ``α_T cos φ + β_T sin φ + γ_T`` encloses ∂/∂T of each form
    at fixed φ over the cells); otherwise ``d`` is None.
    """
    cat = B.concatenate
    col = lambda iv: iv.reshape((-1, 1, 1))  # noqa: E731  (m,) -> (m, 1, 1)
    psi, theta = col(pose["psi"]), col(pose["theta"])
    cp, sp, ct, st = B.cos(psi), B.sin(psi), B.cos(theta), B.sin(theta)
    zero = cp * 0.0
    # columns of Q = Rz(ψ) Rx(θ), components on axis 1: shape (m, 3, 1)
    q1 = cat([cp, sp, zero], axis=1)
    q2 = cat([-(sp * ct), cp * ct, st], axis=1)
    q3 = cat([sp * st, -(cp * st), ct], axis=1)
    P = robot.platform.astype(float).T[None]  # (1, 3, 6): component, leg
    bx, by, bz = P[:, 0:1, :], P[:, 1:2, :], P[:, 2:3, :]
    a = q1 * bx + q2 * by
    b = q2 * bx - q1 * by
    c = q3 * bz
    C = cat([col(pose[k]) for k in ("x", "y", "z")], axis=1)
    D = C - robot.base.astype(float).T[None]  # (m, 3, 6)
    i1, i2 = [1, 2, 0], [2, 0, 1]

    def cross(u, v):  # u × v, componentwise on axis 1
        return u[:, i1] * v[:, i2] - u[:, i2] * v[:, i1]

    def dot(u, v):  # Σ_k u_k v_k, shape (m, 1, 6)
        w = u * v
        return w[:, 0:1] + w[:, 1:2] + w[:, 2:3]

    Pi = B.interval(P, P)
    norm_b = dot(Pi, Pi)  # |b_i|², enclosed
    U = dot(D, a) * 2.0
    V = dot(D, b) * 2.0
    W = dot(D, D) + norm_b + dot(D, c) * 2.0
    forms = (cat([a, cross(a, D), U], axis=1), cat([b, cross(b, D), V], axis=1),
             cat([c + D, cross(c, D), W], axis=1))
    if dpose is None:
        return forms, None
    # derivatives in T: ψ' and θ' scale the derivatives of Q's columns
    dpsi, dtheta = col(dpose["psi"]), col(dpose["theta"])
    dq1 = cat([-(sp * dpsi), cp * dpsi, zero], axis=1)
    dq2 = cat([-(cp * ct * dpsi) + sp * st * dtheta, -(sp * ct * dpsi) - cp * st * dtheta,
               ct * dtheta], axis=1)
    dq3 = cat([cp * st * dpsi + sp * ct * dtheta, sp * st * dpsi - cp * ct * dtheta,
               -(st * dtheta)], axis=1)
    da = dq1 * bx + dq2 * by
    db = dq2 * bx - dq1 * by
    dc = dq3 * bz
    dD = cat([col(dpose[k]) for k in ("x", "y", "z")], axis=1) + D * 0.0  # (m, 3, 6)
    dU = (dot(dD, a) + dot(D, da)) * 2.0
    dV = (dot(dD, b) + dot(D, db)) * 2.0
    dW = dot(D, dD) * 2.0 + (dot(dD, c) + dot(D, dc)) * 2.0
    d = (cat([da, cross(da, D) + cross(a, dD), dU], axis=1),
         cat([db, cross(db, D) + cross(b, dD), dV], axis=1),
         cat([dc + dD, cross(dc, D) + cross(c, dD), dW], axis=1))
    return forms, d


def widen_pose(B, pose, box):
    """The partial pose (and φ, where ``pose`` has it) of ``pose`` (a dict of intervals)
    widened by the tracking box of ``box`` (a :class:`~critera.model.tolerance.GeometryBox`):
    ``± box.position`` on x, y, z and ``± box.angle`` on ψ, θ, φ, by the backend's
    (outward-rounded) addition, so that every actual pose within the tracking box of a
    pose of the intervals lies in the result.  Other entries are kept."""
    out = dict(pose)
    for keys, w in ((("x", "y", "z"), box.position), (("psi", "theta", "phi"), box.angle)):
        if not w > 0:
            continue
        e = B.wrap(np.full(1, -w), np.full(1, w))
        for k in keys:
            if k in out:
                out[k] = out[k] + e
    return out


def interval_rows(iv) -> int:
    """The rows of an interval (its first axis; 1 for a 0-d interval)."""
    return int(np.shape(iv.lo)[0]) if np.ndim(iv.lo) else 1
