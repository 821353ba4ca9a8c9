"""Where the part sits in the machine: the ``[placement]`` table of a problem file.

A placement is a rotation by γ about the base frame's z-axis followed by a
translation ``t = (x, y, z)``.  It moves the tool path: a position ``p``
becomes ``Rz(γ)·p + t`` and the tool axis turns with it, which in the angles
of docs/conventions.md is ``ψ → ψ + γ`` with θ (and φ) unchanged, because
``Rz(γ)·Rz(ψ)·Rx(θ)·Rz(φ) = Rz(ψ + γ)·Rx(θ)·Rz(φ)``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from critera.model.problem import PartialPose, Trajectory, angle_to_radians, exact_rational

PLACEMENT_KEYS = ("x", "y", "z", "rotation_deg")


@dataclass(frozen=True)
class Placement:
    """Translation ``(x, y, z)`` and rotation ``rotation_deg`` (degrees, about z) of the path."""

    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    rotation_deg: float = 0.0

    @property
    def is_identity(self) -> bool:
        return self.x == 0 and self.y == 0 and self.z == 0 and self.rotation_deg == 0

    def _exact(self):
        """(cos γ, sin γ, γ, tx, ty, tz) as sympy numbers (exact where sympy can be)."""
        import sympy  # here: a pose problem without [placement] reads no sympy

        g = angle_to_radians(self.rotation_deg)
        return (sympy.cos(g), sympy.sin(g), g,
                exact_rational(self.x), exact_rational(self.y), exact_rational(self.z))

    def _floats(self):
        return tuple(float(v) for v in self._exact())

    def apply_exprs(self, exprs: dict) -> dict:
        """A MAPLE path's ``x y z psi theta`` (sympy, in T) placed."""
        if self.is_identity:
            return dict(exprs)
        c, s, g, tx, ty, tz = self._exact()
        x, y = exprs["x"], exprs["y"]
        out = dict(exprs)
        out["x"] = c * x - s * y + tx
        out["y"] = s * x + c * y + ty
        out["z"] = exprs["z"] + tz
        out["psi"] = exprs["psi"] + g
        return out

    def apply_table(self, table):
        """A :class:`~critera.model.toolpath.ToolPathTable` placed (a new table)."""
        if self.is_identity:
            return table
        c, s, g, tx, ty, tz = self._floats()
        x, y = np.asarray(table.x, float), np.asarray(table.y, float)
        return dataclasses.replace(
            table,
            x=c * x - s * y + tx,
            y=s * x + c * y + ty,
            z=np.asarray(table.z, float) + tz,
            psi=np.asarray(table.psi, float) + g,
        )

    def apply_pose(self, pose: PartialPose) -> PartialPose:
        if self.is_identity:
            return pose
        c, s, g, tx, ty, tz = self._floats()
        return PartialPose(c * pose.x - s * pose.y + tx, s * pose.x + c * pose.y + ty, pose.z + tz,
                           pose.psi + g, pose.theta)

    def apply_trajectory(self, traj: Trajectory) -> Trajectory:
        """The trajectory placed: its table or its expressions, whichever it has."""
        if self.is_identity:
            return traj
        changes = {}
        if traj.table is not None:
            changes["table"] = self.apply_table(traj.table)
        if traj.exprs:
            changes["exprs"] = self.apply_exprs(traj.exprs)
        return dataclasses.replace(traj, **changes)
