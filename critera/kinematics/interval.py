"""Interval kinematics: :class:`IntervalContext` over boxes, and :class:`TimeData`.

``IntervalContext`` encloses the legs, ``M``, det M, det J_n, σ and τ over ``n`` boxes of
poses (φ-intervals, with partial poses fixed or over T-cells of a trajectory), through
the 42 forms of :mod:`critera.kinematics.forms`; det M and the mean-value form of τ are
computed by :mod:`critera.kinematics.determinant` and :mod:`critera.kinematics.leg_forces`.
Guarantee: every cached quantity *contains* the value of the same quantity of
:class:`~critera.kinematics.point.PointContext` at every pose of each box (outward
rounding throughout, through the backend and :mod:`critera.intervals`).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Any, Mapping

import numpy as np

from critera.intervals.backend import complete_backend
from critera.intervals.fpstate import quiet
from critera.kernel.hooks import install as _install_kernel
from critera.intervals.linear_system import PreconditionedSystem
from critera.kinematics.determinant import (
    det_mean_value,
    det_over_boxes,
    det_polynomial,
)
from critera.kinematics.forms import interval_rows, trig_forms
from critera.kinematics.leg_forces import box_smear, tau_mean_value
from critera.kinematics.point import context_rel_min

_install_kernel()  # the compiled kernel's passes into critera.intervals' hooks, where built


@dataclass
class TimeData:
    """First-order data in T of trajectory boxes φ × [T_lo, T_hi] (arrays of shape (n,)).

    ``dpose``: enclosures of dx/dT … dθ/dT over each T-cell; ``centre_pose``:
    enclosures of x … θ at the centre time ``T_c`` of each cell; ``T_rad`` ≥
    the distance from ``T_c`` to either end of its cell; ``centre_wrench`` and
    ``dwrench``: the wrench at (T_c, pose(T_c)) and its total derivative in T
    over the cell (six intervals each).  The mean-value form of τ in (T, φ)
    uses them.
    """

    dpose: dict
    centre_pose: dict
    T_rad: np.ndarray
    centre_wrench: list
    dwrench: list


class IntervalContext:
    """Interval enclosures of the kinematics over ``n`` boxes.

    ``pose`` maps x, y, z, psi, theta to intervals of shape ``(n,)`` or ``(1,)``
    (a fixed partial pose is given once and broadcast) and phi to intervals of
    shape ``(n,)``; ``wrench`` is a list of six intervals ``(n,)``; ``T`` an
    interval ``(n,)``.  Every cached property *contains* the value of the same
    quantity of :class:`PointContext` at every pose of each box.  Arrays over
    legs have shape ``(n, 6)`` (row = box, column = leg): the six legs are
    evaluated together, one array operation per formula.

    What depends on the partial pose only may be given, computed elsewhere (the
    evaluation's cache of thin times): ``forms`` (the 42 forms ``(α, β, γ)`` as
    :func:`trig_forms` returns them), ``prepared_forms`` / ``prepared_derivatives``
    (one row per box, as the properties of those names) and ``det_polynomials``
    (det M as one :class:`~critera.intervals.trigforms.TrigPolynomial` in φ per
    box).  Each must enclose what the context would compute itself; the bounds then
    hold as they would.  ``backend`` is completed by
    :func:`~critera.intervals.backend.complete_backend`.
    """

    def __init__(self, robot, pose: Mapping[str, Any], wrench, T, backend, det_min: float = 0.0,
                 problem=None, shared: dict | None = None, mean_value: bool = True,
                 time: TimeData | None = None, cells=None, cell_pose=None,
                 det_rel_min: float | None = None, forms=None, prepared_forms=None,
                 prepared_derivatives=None, det_polynomials=None, tolerance_box=None):
        self.robot = robot
        #: the box of robots and poses of the tolerances and tracking error (a
        #: :class:`~critera.model.tolerance.GeometryBox`; None: none), read by :attr:`actual`
        self.tolerance_box = tolerance_box
        # what depends on the partial pose only (forms, prepared forms, det M(φ)),
        # shared between the contexts of a fixed pose
        self.shared = {} if shared is None else shared
        self.mean_value = mean_value
        self.time = time
        # boxes that share a T-cell share its partial pose: ``cell_pose`` holds the
        # partial pose intervals once per cell and ``cells`` (n,) the cell of each
        # box; what depends on the partial pose only is computed per cell
        self.cells = None if cells is None else np.asarray(cells)
        self.cell_pose = cell_pose
        self.B = complete_backend(backend)  # B.wrap, B.prepare_trig_forms … always present
        self.pose = dict(pose)
        self.T = T
        self.wrench = list(wrench)
        self.det_min = float(det_min)
        self.det_rel_min = context_rel_min(det_rel_min, problem)
        self.problem = problem
        self.n = self.pose["phi"].shape[0]
        self._tau_smear = None  # (s_φ, s_T) of the mean-value form of τ, once computed
        # what depends on the partial pose only, computed elsewhere (a cache of thin times):
        # each given item must enclose what this context would compute itself
        if forms is not None:  # (α, β, γ), as trig_forms
            self.shared["forms"] = forms
        if prepared_forms is not None:  # one row per box, as the cached properties
            self.__dict__["prepared_forms"] = prepared_forms
        if prepared_derivatives is not None:
            self.__dict__["prepared_derivatives"] = prepared_derivatives
        #: det M as a trigonometric polynomial in φ, one per box (or None)
        self.det_poly_boxes = det_polynomials

    @cached_property
    def actual(self):
        """The enclosures that hold for the actual robot and pose: this context where no
        tolerance moves a joint or the pose, otherwise a
        :class:`~critera.kinematics.tolerance_box.ActualView` over every robot within the
        tolerances and every pose within the tracking box (the quantities of the
        criterion's constraints and the singularity constraint read it; the constraints
        that carry margins read this context's nominal values)."""
        if self.tolerance_box is None:
            return self
        from critera.kinematics.tolerance_box import ActualView

        return ActualView(self, self.tolerance_box)

    @cached_property
    def forms(self):
        """Coefficients ``(α, β, γ)`` of the 42 trigonometric forms ``α cos φ + β sin φ + γ``:
        intervals of shape (m, 7, 6) (see :func:`trig_forms`).

        They depend only on the partial pose: a fixed pose computes them once and
        shares them between contexts (``shared``).
        """
        if "forms" in self.shared:
            return self.shared["forms"]
        forms, _ = trig_forms(self.B, self.robot, self._form_pose)
        if interval_rows(forms[0]) == 1:
            self.shared["forms"] = forms
        return forms

    @property
    def _form_pose(self):
        return self.pose if self.cells is None else self.cell_pose

    def _per_box(self, prepared):
        """Prepared forms of the cells, one row per box."""
        return prepared if self.cells is None or prepared is None else prepared.take(self.cells)

    def box_forms(self):
        """The forms with one row per box (or one for a fixed pose)."""
        f = self.forms
        return f if self.cells is None else tuple(x[self.cells] for x in f)

    def _prepared(self, key: str, derivative: bool):
        if key in self.shared:
            return self.shared[key]
        prep = self.B.prepare_trig_forms
        if prep is None:
            return None
        alpha, beta, gamma = self.forms
        if derivative:  # d/dφ (α cos φ + β sin φ + γ) = β cos φ + (−α) sin φ
            out = prep(beta, -alpha, gamma * 0.0)
        else:
            out = prep(alpha, beta, gamma)
        if interval_rows(alpha) == 1 and self.cells is None:
            self.shared[key] = out
        return self._per_box(out)

    @cached_property
    def prepared_forms(self):
        """The forms rewritten once as ``r cos(φ + s) + γ'`` (backends that offer
        ``prepare_trig_forms``), or None."""
        return self._prepared("prepared", derivative=False)

    @cached_property
    def prepared_derivatives(self):
        """Their derivatives in φ, prepared the same way (or None)."""
        return self._prepared("prepared_d", derivative=True)

    @cached_property
    def _trig_all(self):
        """All 42 forms over the φ boxes, (n, 7, 6), through the ``r·cos(φ − β)`` form."""
        phi = self.pose["phi"].reshape((-1, 1, 1))
        prepared = self.prepared_forms
        if prepared is not None:
            return self.B.wrap(*prepared.over(phi.lo, phi.hi))
        alpha, beta, gamma = self.box_forms()
        return self.B.acos_bsin(alpha, beta, phi) + gamma

    @cached_property
    def rho2(self):
        """``ρ_i²`` as an interval (n, 6)."""
        return self._trig_all[:, 6, :]

    @cached_property
    def rho(self):
        """Leg lengths, (n, 6)."""
        return self.B.sqrt(self.rho2)

    def leg_along_platform(self, axes):
        """Enclosure (n, 6) of ``u_i·(R a_i) = AB_i·(R a_i) / ρ_i`` over each box: the
        component of leg i's direction along ``a_i`` (float (6, 3), fixed in the platform
        frame, not normalised), ``|a_i|`` times the cosine of their angle
        (:mod:`critera.kinematics.platform_axes`)."""
        from critera.kinematics.platform_axes import platform_axis_dot

        with quiet():
            return self.B.div(platform_axis_dot(self, axes), self.rho)

    @cached_property
    def M_arrays(self):
        """``(lo, hi)`` arrays of M, shape ``(n, 6, 6)`` (row = leg)."""
        t = self._trig_all
        lo = np.broadcast_to(t.lo, (self.n, 7, 6))[:, :6, :].transpose(0, 2, 1)
        hi = np.broadcast_to(t.hi, (self.n, 7, 6))[:, :6, :].transpose(0, 2, 1)
        return np.ascontiguousarray(lo), np.ascontiguousarray(hi)

    @cached_property
    def det(self):
        """Rigorous enclosure of det M over each box, shape (n,).

        With a fixed partial pose det M is a trigonometric polynomial of degree
        ≤ 6 in φ; when its coefficients are known (:meth:`det_polynomial`) the
        bound is one evaluation of that polynomial; otherwise interval
        elimination on the box's matrix (``det_enclosure``).
        """
        return det_over_boxes(self)

    @cached_property
    def _rel_threshold(self):
        """An enclosure of ``det_rel_min · L³ · Π ρ_i`` over each box, (n,)."""
        return self._rho_product * (self._scale_cube * float(self.det_rel_min))

    @cached_property
    def _rho_product(self):
        """An enclosure of ``Π ρ_i`` over each box, (n,)."""
        rho = self.rho
        prod = rho[:, 0]
        for i in range(1, 6):  # the six legs (each product is one array operation)
            prod = prod * rho[:, i]
        return prod

    @cached_property
    def _scale_cube(self):
        """An enclosure of L³ (L the robot's length scale, a float), shape (1,)."""
        B = self.B
        L = B.interval(np.array([float(self.robot.length_scale)]),
                       np.array([float(self.robot.length_scale)]))
        return L * L * L

    @cached_property
    def det_n(self):
        """Rigorous enclosure of the scale-free measure ``det J_n = det M / (Π ρ_i · L³)``
        over each box, (n,): the quotient of the enclosures of det M and of ``Π ρ_i · L³``
        (outward-rounded interval division; entire where ρ is not bounded away from 0)."""
        return self.det / (self._rho_product * self._scale_cube)

    def _subset(self, idx) -> "IntervalContext":
        """The context of the boxes ``idx`` only (nothing cached is shared)."""
        def take(iv):
            return iv if interval_rows(iv) == 1 else iv[idx]

        t = self.time
        per_cell = self.cells is not None  # per-cell data stays; the cell index is taken

        def take_cell(iv):
            return iv if per_cell else take(iv)

        time = None if t is None else TimeData(
            {k: take_cell(v) for k, v in t.dpose.items()},
            {k: take_cell(v) for k, v in t.centre_pose.items()},
            t.T_rad[idx], [take(w) for w in t.centre_wrench], [take(w) for w in t.dwrench])
        return IntervalContext(self.robot, {k: take(v) for k, v in self.pose.items()},
                               [take(w) for w in self.wrench], take(self.T), self.B, self.det_min,
                               self.problem, None, self.mean_value, time,
                               None if self.cells is None else self.cells[idx], self.cell_pose,
                               det_rel_min=self.det_rel_min, tolerance_box=self.tolerance_box)

    def _det_mean_value(self):
        """The mean-value form of det M over each box, ``(lo, hi)`` arrays (see
        :func:`critera.kinematics.determinant.det_mean_value`)."""
        return det_mean_value(self)

    def det_polynomial(self):
        """det M as a :class:`~critera.intervals.trigforms.TrigPolynomial` in φ, for a fixed
        partial pose (None when the backend has no prepared forms or the pose varies)."""
        return det_polynomial(self)

    @cached_property
    def _wrench_arrays(self):
        if not all(getattr(a, "dtype", None) == np.float64 for w in self.wrench for a in (w.lo, w.hi)):
            Wlo = np.stack([np.broadcast_to(w.lo, (self.n,)) for w in self.wrench], axis=-1)
            Whi = np.stack([np.broadcast_to(w.hi, (self.n,)) for w in self.wrench], axis=-1)
            return Wlo, Whi
        m = len(self.wrench)  # float64 columns filled by broadcasting assignment: np.stack's
        Wlo, Whi = np.empty((self.n, m)), np.empty((self.n, m))
        for j, w in enumerate(self.wrench):
            Wlo[:, j], Whi[:, j] = w.lo, w.hi
        return Wlo, Whi

    @cached_property
    def _system(self):
        """``Mᵀ`` over the boxes, preconditioned once for every solve with it."""
        # rows 0..5 of the stacked forms are the columns of M: [column, leg] is Mᵀ
        t = self._trig_all
        lo = np.broadcast_to(t.lo, (self.n, 7, 6))[:, :6, :]
        hi = np.broadcast_to(t.hi, (self.n, 7, 6))[:, :6, :]
        return PreconditionedSystem(lo, hi)

    @property
    def system(self):
        """``Mᵀ`` over the boxes as a :class:`critera.intervals.linear_system.PreconditionedSystem`,
        preconditioned once and shared with σ and τ.

        ``system.solve(b_lo, b_hi)`` → ``(x_lo, x_hi, ok)`` encloses every solution of
        ``Mᵀx = b`` for every matrix of the box and every ``b`` in ``[b_lo, b_hi]``
        (arrays (n, 6)); where ``ok`` is True the enclosure is verified, and then every
        matrix of the box is nonsingular.  With ``A_lo, A_hi`` (matrices inside the
        box's enclosure, e.g. at the box's centre) it solves for those matrices with the
        box's preconditioner.  Row k of ``M⁻¹`` is the solution for ``b = e_k``.
        """
        return self._system

    @property
    def prepared_time_derivatives(self):
        """The T-derivatives of the 42 forms over each box's T-cell, prepared like
        :attr:`prepared_forms` (one row per box); None for a fixed pose or a backend
        without ``prepare_trig_forms``."""
        return self._prepared_dT

    @property
    def prepared_centre_forms(self):
        """The 42 forms at the centre time of each box's T-cell, prepared (one row per
        box): the point of a mean-value form in T.  Only for trajectory boxes
        (``time`` not None) on a backend with ``prepare_trig_forms``."""
        return self._prepared_centre

    @cached_property
    def _sigma(self):
        return self._system.solve(*self._wrench_arrays)

    @cached_property
    def sigma(self):
        """Enclosure of the solution of ``Mᵀσ = W``, (n, 6) (entire where not verified)."""
        s_lo, s_hi, _ = self._sigma
        return self.B.wrap(s_lo, s_hi)

    @property
    def sigma_ok(self) -> np.ndarray:
        """Boxes where the linear-system enclosure was verified (bool (n,))."""
        return self._sigma[2]

    @cached_property
    def tau(self):
        """Enclosures of the leg forces ``τ_i = ρ_i σ_i``, (n, 6).

        The direct product ``[ρ]·[σ]`` is intersected with the mean-value form
        ``τ(φ_c) + [τ'](φ − φ_c)`` (when available), which is asymptotically
        exact for narrow boxes where the direct enclosure overestimates the
        range by an order of magnitude.  Where the mean-value form is not finite
        (an infinite derivative, e.g. of ``sqrt(0.5 − T)`` at T = 0.5, makes
        ``0·∞`` terms) the direct enclosure alone is kept.
        """
        naive = self.rho * self.sigma
        mv = self._tau_mean_value()
        return naive if mv is None else self.B.intersect(naive, _entire_where_nan(self.B, mv))

    def _tau_mean_value(self):
        """``τ(c) + [∂τ/∂φ](φ − φ_c) + [∂τ/∂T](T − T_c)`` over each box, or None (see
        :func:`critera.kinematics.leg_forces.tau_mean_value`); keeps the box's smear."""
        out = tau_mean_value(self)
        if out is None:
            return None
        mv, self._tau_smear = out
        return mv

    def smear(self):
        """``(s_φ, s_T)`` per box: how much of the width of the bounds comes from the
        box's φ-width and from its T-width (a heuristic for choosing which one
        to split, not a bound).  From ``|∂τ/∂φ|·r_φ`` and ``|∂τ/∂T|·r_T`` where the
        mean-value form of τ was computed, otherwise from the width of the box's
        matrix M: the part its φ-width explains (``Σ|∂M/∂φ|·w_φ``, the φ-forms being
        near-exact) against the rest (its T-width)."""
        return box_smear(self)

    @cached_property
    def _prepared_dT(self):
        """The T-derivatives of the 42 forms over the cells, prepared (or None)."""
        prep = self.B.prepare_trig_forms
        if prep is None or self.time is None:
            return None
        _, d = trig_forms(self.B, self.robot, self._form_pose, self.time.dpose)
        return self._per_box(prep(*d))

    @cached_property
    def _prepared_centre(self):
        """The 42 forms at the cells' centre times, prepared, one row per box."""
        (a, b, g), _ = trig_forms(self.B, self.robot, self.time.centre_pose)
        return self._per_box(self.B.prepare_trig_forms(a, b, g))


def _entire_where_nan(B, iv):
    """``iv`` with every bound that is NaN (an undefined form, such as ``0·∞``)
    replaced by the entire line: a valid enclosure of anything, to intersect with."""
    lo, hi = np.asarray(iv.lo, float), np.asarray(iv.hi, float)
    bad = np.isnan(lo) | np.isnan(hi)
    if not bad.any():
        return iv
    return B.wrap(np.where(bad, -np.inf, lo), np.where(bad, np.inf, hi))
