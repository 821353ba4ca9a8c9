"""Point kinematics written for the tests, apart from critera's own: the rotation
R = Rz(ψ)·Rx(θ)·Rz(φ), the legs, M and the leg forces of Mᵀ σ = W, τ_i = ρ_i σ_i, and the
partial pose of the shipped paths (their formulas, or their CL table read as data)."""

from __future__ import annotations

import math

import numpy as np


def rotation(psi, theta, phi):
    """(n, 3, 3): Rz(ψ)·Rx(θ)·Rz(φ)."""
    def rz(a):
        c, s = np.cos(a), np.sin(a)
        z, o = np.zeros_like(a), np.ones_like(a)
        return np.stack([np.stack([c, -s, z], -1), np.stack([s, c, z], -1),
                         np.stack([z, z, o], -1)], -2)

    c, s = np.cos(theta), np.sin(theta)
    z, o = np.zeros_like(theta), np.ones_like(theta)
    rx = np.stack([np.stack([o, z, z], -1), np.stack([z, c, -s], -1),
                   np.stack([z, s, c], -1)], -2)
    return rz(psi) @ rx @ rz(phi)


def legs_and_forces(base, platform, pose, phi, W):
    """``(rho (n, 6), tau (n, 6))`` at the poses ``pose`` (dict of arrays x y z psi theta)
    and ``phi``, under the wrench ``W`` (n, 6) about C in the base frame."""
    R = rotation(pose["psi"], pose["theta"], phi)
    C = np.stack([pose["x"], pose["y"], pose["z"]], -1)
    CB = np.einsum("nij,kj->nki", R, platform)
    AB = C[:, None, :] + CB - base[None, :, :]
    rho = np.linalg.norm(AB, axis=-1)
    M = np.concatenate([AB, np.cross(CB, AB)], -1)  # (n, 6, 6): row i = (AB_i, CB_i × AB_i)
    sigma = np.linalg.solve(np.swapaxes(M, 1, 2), W[..., None])[..., 0]
    return rho, rho * sigma


def path_pose(problem, T):
    """The partial pose of a shipped path at the times ``T``: its formulas for the MAPLE
    paths of examples/paper, its CL table (as data, linear between knots) otherwise."""
    tr = problem.trajectory
    T = np.asarray(T, float)
    name = (tr.filename or "").replace("\\", "/").rsplit("/", 1)[-1]
    th = np.full(T.shape, math.radians(5.0))
    if name == "circle.mpl":
        return {"x": 3 * np.sin(2 * np.pi * T), "y": 3 * np.cos(2 * np.pi * T),
                "z": np.full(T.shape, 56.0), "psi": np.zeros(T.shape), "theta": th}
    if name == "cone.mpl":
        return {"x": 3 * np.sin(2 * np.pi * T), "y": -3 * np.cos(2 * np.pi * T),
                "z": np.full(T.shape, 56.0), "psi": 2 * np.pi * T, "theta": th}
    assert tr.table is not None, name
    return {k: np.interp(T, tr.table.T, tr.table.coord(k)) for k in ("x", "y", "z", "psi", "theta")}


def wrench(problem, T, pose):
    """(n, 6): the load of a shipped problem: constant, or the cone's (its formulas)."""
    w = problem.wrench
    name = (w.filename or "").replace("\\", "/").rsplit("/", 1)[-1]
    n = np.asarray(T).size
    if name == "cone_wrench.mpl":
        T, p, t = np.asarray(T, float), pose["psi"], pose["theta"]
        fz = -900 - 100 * np.sin(t)
        return np.stack([100 * np.sin(2 * np.pi * T) * np.cos(t),
                         -100 * np.cos(2 * np.pi * T) * np.cos(t), fz,
                         -5 * np.cos(p) * np.sin(t) * fz + 500 * np.cos(t) ** 2 * np.cos(2 * np.pi * T),
                         500 * np.cos(t) ** 2 * np.sin(2 * np.pi * T) - 5 * np.sin(p) * np.sin(t) * fz,
                         np.zeros(n)], -1)
    assert w.is_constant, name
    vals = [float(w.exprs[k]) for k in ("Fx", "Fy", "Fz", "Mx", "My", "Mz")]
    return np.tile(np.array(vals, float), (n, 1))


def max_abs_tau(problem, T, phi):
    """``(criterion, legs_ok)``: max |τ_i| and whether every leg is within its limits, at
    the times ``T`` and angles ``phi`` of a shipped problem."""
    T = np.asarray(T, float)
    pose = path_pose(problem, T)
    r = problem.robot
    rho, tau = legs_and_forces(np.asarray(r.base, float), np.asarray(r.platform, float), pose,
                               np.asarray(phi, float), wrench(problem, T, pose))
    ok = np.all((rho >= r.leg_min) & (rho <= r.leg_max), axis=1)
    return np.abs(tau).max(axis=1), ok


def box_draws(rng, n, half):
    """``n`` offsets in the box ``± half`` (any shape): the first half corners (each
    coordinate at ``± half``), the others uniform inside."""
    half = np.asarray(half, float)
    return [half * (rng.choice([-1.0, 1.0], size=half.shape) if k < n // 2
                    else rng.uniform(-1.0, 1.0, size=half.shape)) for k in range(n)]


def max_abs_tau_moved(robot, dA, db, pose, phi, W):
    """max |τ_i| (n,) of ``robot`` with its joints moved by ``dA``, ``db`` ((6, 3)) at the
    poses ``pose`` (dict of arrays x y z psi theta) and ``phi``, under the constant wrench
    ``W`` (6,)."""
    n = np.asarray(phi).size
    _, tau = legs_and_forces(np.asarray(robot.base, float) + dA,
                             np.asarray(robot.platform, float) + db, pose,
                             np.asarray(phi, float), np.tile(np.asarray(W, float), (n, 1)))
    return np.abs(tau).max(axis=1)
