"""Tabulated tool paths: a partial pose at knots of T, linear in T between knots.

CAM systems export cutter-location data (positions and tool-axis vectors at
points of the path); critera turns them into a :class:`ToolPathTable` and
follows the piecewise-linear partial pose between the points.  Angles in
radians; ψ is unwrapped along the path (continuous), so linear interpolation
never takes the long way round.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

COORDS = ("x", "y", "z", "psi", "theta")


@dataclass(frozen=True, eq=False)
class ToolPathTable:
    """Knots ``T`` (strictly increasing, float array (n,), n ≥ 2) and the partial pose
    at each knot (``x y z psi theta``, arrays (n,)); between knots every
    coordinate is linear in T.  ``ignored`` counts the records of the source
    file that were read but not used (by record name); ``source`` names it;
    ``lines`` gives, per knot, the line of the source file it came from;
    ``info`` describes the source for reports (``format``, ``units``, and ``T``:
    how the knots were chosen)."""

    T: np.ndarray
    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    psi: np.ndarray
    theta: np.ndarray
    source: str = ""
    ignored: dict = field(default_factory=dict)
    lines: np.ndarray | None = None
    info: dict = field(default_factory=dict)

    def coord(self, name: str) -> np.ndarray:
        return getattr(self, name)

    @property
    def n(self) -> int:
        return int(self.T.size)
