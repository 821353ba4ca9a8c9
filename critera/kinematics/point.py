"""Point kinematics in floats: :class:`PointContext`, and the names of the pose and wrench.

``PointContext`` computes the legs, ``M``, det M, the scale-free measure det J_n, σ and
τ at ``n`` poses in float64: values as exact as numpy's arithmetic, not enclosures
(those are :class:`~critera.kinematics.interval.IntervalContext`'s).  Each intermediate
is computed once, on first use.  :func:`context_rel_min` (the scale-free threshold of a
context) is shared with
:class:`~critera.kinematics.interval.IntervalContext`.
"""

from __future__ import annotations

from functools import cached_property
from typing import Any, Mapping

import numpy as np

from critera.kernel import points
from critera.kinematics.rotation import rotation_matrices

POSE_NAMES = ("x", "y", "z", "psi", "theta", "phi")
WRENCH_NAMES = ("Fx", "Fy", "Fz", "Mx", "My", "Mz")


class PointContext:
    """Point kinematics of ``n`` poses of one robot (float arrays).

    ``pose`` maps x, y, z, psi, theta, phi to arrays broadcastable to ``(n,)``
    (angles in radians); ``wrench`` is ``(n, 6)`` or ``(6,)`` in the order
    Fx Fy Fz Mx My Mz; ``T`` the times (for time-dependent criteria).
    """

    def __init__(self, robot, pose: Mapping[str, Any], wrench, T=0.0, det_min: float = 0.0,
                 problem=None, det_rel_min: float | None = None):
        arrays = [np.asarray(pose[k], dtype=float) for k in POSE_NAMES]
        arrays.append(np.asarray(T, dtype=float))
        *pose_arrays, T_arr = np.broadcast_arrays(*[np.atleast_1d(a) for a in arrays])
        self.robot = robot
        self.pose = dict(zip(POSE_NAMES, pose_arrays))
        self.T = T_arr
        self.n = T_arr.shape[0]
        self.wrench = np.broadcast_to(np.asarray(wrench, dtype=float), (self.n, 6))
        self.det_min = float(det_min)
        self.det_rel_min = context_rel_min(det_rel_min, problem)
        self.problem = problem
        self._cache: dict[str, np.ndarray] = {}

    def rows(self, idx) -> "PointContext":
        """The poses ``idx`` (integer array) of this context, as a context of their own
        (what is already computed here is sliced, not computed again)."""
        idx = np.asarray(idx)
        sub = PointContext(self.robot, {k: v[idx] for k, v in self.pose.items()},
                           self.wrench[idx], self.T[idx], self.det_min, self.problem,
                           self.det_rel_min)
        for name in _PER_POSE:
            if name in self.__dict__:
                sub.__dict__[name] = self.__dict__[name][idx]
        return sub

    @cached_property
    def R(self) -> np.ndarray:
        return rotation_matrices(self.pose["psi"], self.pose["theta"], self.pose["phi"])

    @cached_property
    def C(self) -> np.ndarray:
        return np.stack([self.pose["x"], self.pose["y"], self.pose["z"]], axis=-1)  # (n,3)

    @cached_property
    def CB(self) -> np.ndarray:
        """``R·b_i``, shape ``(n, 6, 3)`` (through the compiled kernel, the same floats,
        where it runs: :mod:`critera.kernel.points`; it gives :attr:`AB` at once)."""
        both = points.legs(self.R, self.C, self.robot.platform, self.robot.base)
        if both is not None:
            self.__dict__.setdefault("AB", both[1])
            return both[0]
        return np.einsum("njk,ik->nij", self.R, self.robot.platform)

    @cached_property
    def AB(self) -> np.ndarray:
        """Leg vectors ``C + R·b_i − A_i``, shape ``(n, 6, 3)``."""
        CB = self.CB
        if "AB" in self.__dict__:  # computed with CB by the kernel
            return self.__dict__["AB"]
        return self.C[:, None, :] + CB - self.robot.base[None, :, :]

    @cached_property
    def rho(self) -> np.ndarray:
        """Leg lengths, shape ``(n, 6)``."""
        out = points.lengths(self.AB)
        return np.linalg.norm(self.AB, axis=-1) if out is None else out

    @cached_property
    def M(self) -> np.ndarray:
        """Semi-inverse Jacobian, rows ``(AB_i, CB_i × AB_i)``, shape ``(n, 6, 6)``."""
        out = points.m_rows(self.CB, self.AB)
        if out is not None:
            return out
        return np.concatenate([self.AB, np.cross(self.CB, self.AB)], axis=-1)

    @cached_property
    def det(self) -> np.ndarray:
        return np.linalg.det(self.M)

    @cached_property
    def det_n(self) -> np.ndarray:
        """The scale-free singularity measure ``det J_n = det M / (Π ρ_i · L³)`` (n,), L the
        robot's :attr:`~critera.model.robot.Robot.length_scale` (docs/conventions.md)."""
        L = float(self.robot.length_scale)
        return self.det / np.prod(self.rho, axis=1) / L**3

    @cached_property
    def sigma(self) -> np.ndarray:
        """Solution of ``Mᵀσ = W`` (nan where M is singular)."""
        Mt = np.swapaxes(self.M, -1, -2)
        out = np.full((self.n, 6), np.nan)
        ok = np.abs(self.det) > 0
        if ok.any():
            try:
                if ok.all():  # the same matrices: LAPACK sees each one as with the copy
                    out = np.linalg.solve(Mt, self.wrench[..., None])[..., 0]
                else:
                    out[ok] = np.linalg.solve(Mt[ok], self.wrench[ok][..., None])[..., 0]
            except np.linalg.LinAlgError:  # a (numerically) singular matrix in the batch
                for i in np.flatnonzero(ok):
                    try:
                        out[i] = np.linalg.solve(Mt[i], self.wrench[i])
                    except np.linalg.LinAlgError:
                        pass  # stays nan: no finite τ at a singular pose
        return out

    @cached_property
    def tau(self) -> np.ndarray:
        """Leg forces ``τ_i = ρ_i σ_i`` balancing the wrench, shape ``(n, 6)``."""
        return self.rho * self.sigma


#: the cached arrays of a context, per pose (the first axis): :meth:`PointContext.rows`
#: slices those already computed (each pose's values are computed from its own pose
#: alone, so a slice holds the floats a context of those poses computes)
_PER_POSE = ("R", "C", "CB", "AB", "rho")


def context_rel_min(det_rel_min, problem) -> float:
    """The scale-free singularity threshold of a context: the one given, else the
    problem's, else 0 (not used)."""
    if det_rel_min is None:
        det_rel_min = problem.det_rel_min if problem is not None else 0.0
    return float(det_rel_min or 0.0)
