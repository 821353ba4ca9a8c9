"""The kinematics and statics over the tolerance and tracking boxes: :class:`ActualView`.

A robot with ``[tolerance]`` on its joints, or a problem with ``[tracking]``, is certified
for every *actual* robot ``r`` of the tolerance box (each joint coordinate within its ±)
at every *actual* pose ``p'`` of the tracking box of the commanded pose ``p`` (each of x,
y, z within ``± position``, each of ψ, θ, φ within ``± angle``).  The nominal context
``ctx`` encloses the quantities of the nominal robot ``r0`` at the commanded poses of its
boxes; its twin ``rctx`` (same boxes, the joints as intervals, the pose widened by the
tracking box: :func:`critera.kinematics.forms.trig_forms` with ``box``,
:func:`~critera.kinematics.forms.widen_pose`) encloses ``A_r = M(r, p')ᵀ`` for every such
``r`` and ``p'``.  The actual quantities are enclosed as the nominal ones plus a
perturbation, which keeps them nearly as tight as the nominal ones:

- ρ: ``|ρ_i(r, p') − ρ_i(r0, p)| ≤ m_i`` (:mod:`critera.model.tolerance`, the leg
  margin without the leg-length tolerance), so ``ρ_act = ρ_nom + [−m_i, m_i]``;
- σ: with ``E = A_r − A_0`` (``A_0 = M(r0, p)ᵀ``; ``E ∈ [A_rob] − [A_nom]``) and the same
  wrench ``W`` (the load as the problem states it, at the commanded pose),
  ``A_r (σ_r − σ_0) = W − A_r σ_0 = −E σ_0``, so ``σ_r − σ_0`` lies in the verified
  solution set ``Δσ`` of ``[A_rob] x = −[E][σ_nom]`` and ``σ_act = σ_nom + Δσ``;
- τ: ``τ_r − τ_0 = (ρ_r − ρ_0) σ_r + ρ_0 (σ_r − σ_0)``, so
  ``τ_act = τ_nom + [−m, m]·σ_act + ρ_nom·Δσ`` (intersected with ``ρ_act·σ_act``);
- det M: along ``A_t = A_0 + t E`` (t ∈ [0, 1]; each ``A_t`` lies in the interval
  matrix ``[A_rob]``, which holds ``A_0`` and ``A_r`` and is convex), Jacobi's formula
  gives ``det A_r = det A_0 · exp(∫ tr(A_t⁻¹ E) dt)``, so ``det_act = det_nom ·
  exp(tr([A_rob⁻¹][E]))`` where the inverse of every matrix of ``[A_rob]`` is verified
  (entire elsewhere); det J_n from it and ``ρ_act``.

Guarantee: each enclosure contains the quantity of every robot of the tolerance box at
every pose of the tracking box of every commanded pose of the context's boxes (outward
rounding throughout).  Where a solve is not verified the enclosure is the entire line.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np

from critera.intervals.fpstate import quiet
from critera.intervals.matrix_products import matvec_interval_interval
from critera.intervals.rounding import sub_down, sub_up, sum_bounds
from critera.kinematics.forms import widen_pose


def _entire_where_nan(B, iv):
    lo, hi = np.asarray(iv.lo, float), np.asarray(iv.hi, float)
    bad = np.isnan(lo) | np.isnan(hi)
    if not bad.any():
        return iv
    return B.wrap(np.where(bad, -np.inf, lo), np.where(bad, np.inf, hi))


class ActualView:
    """The actual robot's and pose's enclosures over the boxes of ``ctx`` (see the module
    docstring): ``pose``, ``rho``, ``sigma``, ``tau``, ``det``, ``det_n`` — what the
    built-in quantities read — and everything else read from ``ctx`` itself (n, B,
    robot, wrench, T, thresholds, and the nominal matrix, forms … for a plugin's own
    quantities: those are the nominal robot's)."""

    actual = property(lambda self: self)

    def __init__(self, ctx, rctx):
        self._ctx, self._r = ctx, rctx
        self.box = rctx.box

    def __getattr__(self, name):
        return getattr(self._ctx, name)

    @cached_property
    def pose(self):
        """The pose widened by the tracking box (every actual pose of each box)."""
        return widen_pose(self._ctx.B, self._ctx.pose, self.box)

    @cached_property
    def _shift(self):
        m = np.asarray(self.box.leg_shift, float)[None, :]
        return self._ctx.B.wrap(-m, m.copy())

    @cached_property
    def rho(self):
        """``ρ_nom + [−m_i, m_i]``, (n, 6)."""
        return self._ctx.rho + self._shift

    @cached_property
    def _E(self):
        """``[A_rob] − [A_nom]`` as ``(lo, hi)`` arrays (n, 6, 6) (the layout of the
        systems: [column of M, leg])."""
        n = self._ctx.n
        a, r = self._ctx._trig_all, self._r._trig_all
        a_lo = np.broadcast_to(a.lo, (n, 7, 6))[:, :6, :]
        a_hi = np.broadcast_to(a.hi, (n, 7, 6))[:, :6, :]
        r_lo = np.broadcast_to(r.lo, (n, 7, 6))[:, :6, :]
        r_hi = np.broadcast_to(r.hi, (n, 7, 6))[:, :6, :]
        return (np.ascontiguousarray(sub_down(r_lo, a_hi)),
                np.ascontiguousarray(sub_up(r_hi, a_lo)))

    @cached_property
    def delta_sigma(self):
        """An enclosure of ``σ_r − σ_0`` over the boxes, (n, 6) (entire where not verified)."""
        ctx, B = self._ctx, self._ctx.B
        s = ctx.sigma
        e_lo, e_hi = self._E
        s_lo = np.broadcast_to(np.asarray(s.lo, float), (ctx.n, 6))
        s_hi = np.broadcast_to(np.asarray(s.hi, float), (ctx.n, 6))
        with quiet():
            q_lo, q_hi = matvec_interval_interval(e_lo, e_hi, np.ascontiguousarray(s_lo),
                                                  np.ascontiguousarray(s_hi))
            d_lo, d_hi, ok = self._r.system.solve(-q_hi, -q_lo)
        d_lo, d_hi = np.asarray(d_lo, float).copy(), np.asarray(d_hi, float).copy()
        bad = ~np.asarray(ok, bool)[:, None] | np.isnan(d_lo) | np.isnan(d_hi)
        d_lo[bad], d_hi[bad] = -np.inf, np.inf
        return B.wrap(d_lo, d_hi)

    @cached_property
    def sigma(self):
        """``σ_nom + Δσ``, (n, 6)."""
        with quiet():
            return _entire_where_nan(self._ctx.B, self._ctx.sigma + self.delta_sigma)

    @cached_property
    def tau(self):
        """``τ_nom + [−m, m]·σ_act + ρ_nom·Δσ``, intersected with ``ρ_act·σ_act``, (n, 6)."""
        ctx, B = self._ctx, self._ctx.B
        with quiet():
            pert = _entire_where_nan(B, ctx.tau + self._shift * self.sigma
                                     + ctx.rho * self.delta_sigma)
            direct = _entire_where_nan(B, self.rho * self.sigma)
        return B.intersect(pert, direct)

    @cached_property
    def det(self):
        """``det_nom · exp(tr([A_rob⁻¹][E]))``, (n,) (entire where ``[A_rob]`` is not
        proved nonsingular)."""
        ctx, B, n = self._ctx, self._ctx.B, self._ctx.n
        X_lo, X_hi, ok = self._r.system.inverse_rows(iterations=2)
        e_lo, e_hi = self._E
        with quiet():
            p = B.wrap(X_lo, X_hi) * B.wrap(e_lo, e_hi)
            tr = B.wrap(*sum_bounds(np.asarray(p.lo).reshape(n, 36),
                                    np.asarray(p.hi).reshape(n, 36)))
            out = ctx.det * B.exp(tr)
        lo = np.broadcast_to(np.asarray(out.lo, float), (n,)).copy()
        hi = np.broadcast_to(np.asarray(out.hi, float), (n,)).copy()
        bad = ~np.asarray(ok, bool) | np.isnan(lo) | np.isnan(hi)
        lo[bad], hi[bad] = -np.inf, np.inf
        return B.wrap(lo, hi)

    @cached_property
    def det_n(self):
        """``det_act / (Π ρ_act · L³)``, (n,)."""
        rho = self.rho
        prod = rho[:, 0]
        for i in range(1, 6):
            prod = prod * rho[:, i]
        with quiet():
            return self.det / (prod * self._ctx._scale_cube)
