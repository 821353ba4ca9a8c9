"""Hexapod kinematics and statics: point values and interval enclosures.

Conventions (docs/conventions.md): ``R = Rz(ψ)·Rx(θ)·Rz(φ)``; ``CB_i = R·b_i``;
``AB_i = C + CB_i − A_i``; ``ρ_i = |AB_i|``; row i of the semi-inverse
Jacobian ``M`` is ``(AB_i, CB_i × AB_i)``; statics ``Mᵀσ = W``, ``τ_i = ρ_i σ_i``.

Both contexts are vectorised over ``n`` poses / boxes and compute each
intermediate once, on first use (quantity plugins read them from the context).

The interval context relies on one identity: with ``Q = Rz(ψ)·Rx(θ)`` and the
columns ``q1, q2, q3`` of ``Q``, ``CB_i = cos φ·a_i + sin φ·b_i + c_i`` where
``a_i = bx q1 + by q2``, ``b_i = bx q2 − by q1``, ``c_i = bz q3``.  Every entry
of ``M`` and every ``ρ_i²`` is then of the form ``α cos φ + β sin φ + γ`` and is
enclosed through the ``r·cos(φ − β)`` form (near-exact in φ).

The package's modules, lowest first:

- :mod:`.rotation`: ``R = Rz(ψ)·Rx(θ)·Rz(φ)`` for arrays of angles;
- :mod:`.forms`: the 42 forms ``α cos φ + β sin φ + γ`` over partial-pose intervals;
- :mod:`.point`: :class:`PointContext` (floats) and the names of the pose and wrench;
- :mod:`.determinant` and :mod:`.leg_forces`: the enclosures of det M and of τ that
  :class:`IntervalContext` delegates to (functions of the context);
- :mod:`.interval`: :class:`IntervalContext` and :class:`TimeData`;
- :mod:`.tolerance_box`: the enclosures over the tolerance and tracking boxes
  (``IntervalContext.actual``): the nominal ones plus a perturbation bounded over them.

The names below are the package's API (``from critera.kinematics import PointContext``).
"""

from critera.kinematics.forms import trig_forms
from critera.kinematics.interval import IntervalContext, TimeData
from critera.kinematics.point import POSE_NAMES, WRENCH_NAMES, PointContext
from critera.kinematics.rotation import rotation_matrices

__all__ = ["POSE_NAMES", "WRENCH_NAMES", "IntervalContext", "PointContext", "TimeData",
           "rotation_matrices", "trig_forms"]
