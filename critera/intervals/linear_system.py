"""Rigorous enclosures of the solution sets of batched interval linear systems.

This module holds :func:`solve_interval_system` and :class:`PreconditionedSystem`
(one preconditioner ``Y ≈ inv(mid A)`` for several right-hand sides and nearby
matrices: the hot path of the pose solver), with the rounding of non-negative bound
expressions, ``_bound``; the approximate inverses ``Y``, the bound ``M0`` of
``|I - Y Ac|`` and the batch-last products come from :mod:`.approx_inverse`.
Inputs and outputs are pairs of numpy arrays ``(lo, hi)`` with arbitrary leading
batch dimensions, vectorised over the batch.

Guarantee (*rigorous*, as in :mod:`.matrix_products`): where ``ok`` is True, every
matrix in the interval matrix is nonsingular and the exact real solution of every
system with entries in the input intervals lies in the returned intervals, whatever
the rounding of the floating-point computation; where ``ok`` is False nothing is
claimed and the enclosure is ``(-inf, +inf)`` (NaN and overflow end there).  This
relies only on IEEE-754 binary64 arithmetic with round-to-nearest (no switching of
the rounding mode) and on the a-priori error bound of a floating-point dot product
of length ``m`` in *any* summation order, with or without FMA (as BLAS does)::

    |fl(x . y) - x . y|  <=  gamma_m |x| . |y|  +  m * eta,
    gamma_m = m u / (1 - m u),   u = 2**-53,   eta = 2**-1074,

(Higham, *Accuracy and Stability of Numerical Algorithms*, 2nd ed., §3.1 and §2.4;
Rump, *Verification methods*, Acta Numerica 2010, §3).  :class:`PreconditionedSystem`
bounds whole non-negative expressions with one rounding each (see the lemma above
its definition) instead of rounding every partial result.
"""

from __future__ import annotations

import math

import numpy as np

from .approx_inverse import _gamma_float, _inv_gj_t, _lapack_inv, _m0, _m0_t, _mv, _mv2
from .fpstate import quiet
from .matrix_products import _as_pair
from .rounding import ULP, U
from .rounding import nudge_up_normal as _rup

__all__ = ["solve_interval_system"]

_INF = np.inf
_U = U                   # unit roundoff of binary64
_ULP_FACTOR = ULP        # 2**-52


# ---------------------------------------------------------------------------
# Verified linear systems
# ---------------------------------------------------------------------------

def solve_interval_system(A_lo, A_hi, b_lo, b_hi, iterations=3):
    """Rigorous enclosure of the solution set of interval linear systems.

    Parameters: ``A_lo, A_hi`` of shape (..., m, m), ``b_lo, b_hi`` of shape
    (..., m).  Returns ``(x_lo, x_hi, ok)`` with ``x`` of shape (..., m) and
    ``ok`` of shape (...).

    Guarantee: where ``ok`` is True, every ``A`` in ``[A]`` is nonsingular and
    for every ``A in [A]``, ``b in [b]`` the exact solution of ``A x = b`` lies
    in ``[x_lo, x_hi]``.  Where ``ok`` is False nothing is claimed and the
    enclosure is ``(-inf, +inf)``.

    Method (Krawczyk / Rump ``verifylss`` with an a-priori start, see
    :class:`PreconditionedSystem` and its ``solve`` for the details and the
    rounding analysis): ``Y ~ inv(mid A)`` (an exactly singular or non-finite
    midpoint gives ``ok = False``), ``x~ = fl(Y mid b)``.  With a rigorous
    enclosure ``<rc, rr>`` of ``r = Y(b - A x~)`` and a rigorous bound
    ``|I - YA| <= Gm`` over ``[A]``, every error ``e = x - x~`` satisfies
    ``e = r + (I - Y A) e``.  If ``g >= ‖Gm‖∞`` is ``< 1``, ``Y A`` and hence
    every ``A`` is nonsingular and ``‖e‖∞ <= ‖|rc| + rr‖∞ / (1 - g)``;
    starting from that box, ``iterations`` Krawczyk steps
    ``|e - rc| <= rr + Gm |e|`` tighten it (each step keeps every true
    ``e``).  For thin boxes the width is the first-order width of the hull,
    ``|Y| (rad b + rad A |x~|)``, plus rounding.
    """
    A_lo, A_hi = _as_pair(A_lo, A_hi)
    b_lo, b_hi = _as_pair(b_lo, b_hi)
    batch = np.broadcast_shapes(A_lo.shape[:-2], b_lo.shape[:-1])
    shape = batch + A_lo.shape[-2:]
    point = A_lo is A_hi
    if A_lo.shape != shape:
        A_lo = np.broadcast_to(A_lo, shape)
        A_hi = A_lo if point else np.broadcast_to(A_hi, shape)
    solver = PreconditionedSystem(A_lo, A_hi)
    return solver.solve(b_lo, b_hi, iterations=iterations)


# ---------------------------------------------------------------------------
# Preconditioned systems: one Y for several right-hand sides / nearby matrices
# ---------------------------------------------------------------------------
#
# This kernel is the hot path of the pose solver, so it does not go through
# the generic products of :mod:`.matrix_products` (which round every partial
# result outward separately): it works with non-negative *bound expressions*
# and rounds each of them once, at the end, with :func:`_bound`.
#
# Lemma (non-negative expressions).  Let ``V`` be the floating-point value,
# in round-to-nearest, of an expression built from non-negative floats with
# ``+``, ``*`` and dot products (any summation order, with or without FMA,
# as BLAS / einsum do).  Count its *units* along every path from a leaf to
# the root: 1 per ``+`` or ``*``, ``2 l`` per dot product of length ``l``,
# and ``j`` for a leaf that is a float ``v`` known only to satisfy
# ``exact <= v / (1-u)**j`` ("``j``-unit leaf").  If ``k`` is the largest
# count, the exact value ``E`` of the expression (leaves replaced by their
# exact values) satisfies ``E <= (V + a) / (1-u)**k``, where ``a`` is the
# underflow allowance (``eta/2`` per product, ``l eta`` per dot product),
# provided that a value that carries an underflow error is multiplied again
# only by factors ``<= 1`` (or by at most ``2**60`` in all) or after an
# absolute term ``>= _ATOL`` has been added to it.  Proof: the
# standard model ``fl(x op y) = (x op y)(1+d) + e``, ``|d| <= u``,
# ``|e| <= eta/2`` (``e = 0`` for ``+``), and the dot product bound quoted at
# the top, ``fl(s) >= s (1 - gamma_l) - l eta`` for non-negative terms, with
# ``1 - gamma_l >= (1-u)**(2l)`` (true for ``4 l u <= 1``); all terms are
# non-negative, so these lower bounds compose monotonically.
#
# ``_bound(V, k) = fl(fl(V * F_k) + _ATOL)``, ``F_k = 1 + (k+2) 2**-52``
# (exact), is then an upper bound of ``E``: ``F_k >= (1-u)**-(k+2)``
# (Bernoulli: ``(1-u)**-j <= 1/(1-ju) <= 1 + 2ju`` for ``ju <= 1/2``) also
# absorbs the two roundings of the bound itself, and ``_ATOL = 2**-900``
# exceeds every underflow allowance met here (a few dozen ``eta``, times at
# most ``2**60``) by far.
# It is chosen well above ``2**-1022`` so that products with it do not fall
# into the (slow) subnormal range, and far below any magnitude of interest.
# NaN stays NaN and overflow gives +inf; both end as ``ok = False``.
#
# Facts about one rounding used below (floats ``x, y``): ``s = fl(x - y)``
# satisfies ``|s - (x - y)| <= u |s|`` (additions never underflow), and
# ``fl(x - y) >= (x - y)(1 - u)`` when ``x >= y``.  Hence for an interval
# ``[lo, hi]``: ``c = fl(fl(lo + hi) * 0.5)`` lies in ``[lo, hi]`` (rounding
# is monotone, ``2 lo`` and ``2 hi`` are floats) and ``r = max(fl(hi - c),
# fl(c - lo))`` is a 1-unit leaf for the exact radius ``max(hi - c, c - lo)``.

_ATOL = 2.0 ** -900   # absolute allowance (data units), see the lemma above
#: The compiled solve: ``f(system, b_lo, b_hi, iterations, A_lo, A_hi)`` returns
#: :meth:`PreconditionedSystem.solve`'s result bit for bit, or None (then the numpy code
#: runs).  None here; the compiled kernel installs it (:func:`critera.kernel.hooks.install`).
compiled_solve = None
_CHUNK = 256          # systems per chunk of batch-first work (arrays <= 74 KB)
_GJ_MIN = 256         # from this batch size on, Gauss-Jordan beats LAPACK's inv
_GJ_TOL = 2.0 ** -30  # ... if it leaves max |I - Y Ac| below this; else LAPACK


def _bound(V, k):
    """Rigorous upper bound of the exact value of a non-negative expression
    whose float value ``V`` was computed with at most ``k`` units (see the
    lemma above); in place for arrays."""
    V *= 1.0 + (k + 2) * _ULP_FACTOR
    V += _ATOL
    return V


class PreconditionedSystem:
    """Interval matrices ``[A]`` (…, m, m) with a preconditioner ``Y ≈ inv(mid A)``,
    for several right-hand sides and for nearby matrices.

    ``solve(b_lo, b_hi)`` is :func:`solve_interval_system` for ``[A]``;
    ``solve(b_lo, b_hi, A_lo=…, A_hi=…)`` solves with an enclosure ``[A']`` of
    matrices that also lie in ``[A]`` (e.g. the exact matrix at the centre of a
    box, which both the box's and the centre's enclosures contain), with the
    same ``Y`` and the same bound of ``|I − YA|`` over ``[A]``: Krawczyk's
    bound holds for any bound of ``|I − YA*|`` for the matrix ``A*`` of
    interest, and its width is set by the residual ``Y([b] − [A']x̃)``, tiny for
    a thin ``[A']``.  The caller guarantees that every matrix of interest lies
    in both.

    Layout: the N = prod(batch) systems are stored batch-*last*, (m, m, N), so
    that every small matrix-vector product is one ``einsum`` and every row
    reduction is vectorised (a single system is padded to two, so that it
    gets the same enclosure alone as inside a batch: einsum sums a lone
    column in another order).

    Constructor (rigorous through the lemma above): ``Ac`` and ``Ar`` (1-unit
    leaf) as midpoint and radius of ``[A]``; ``Y ≈ inv(Ac)`` (LAPACK, or for
    large batches Gauss-Jordan, checked; any ``Y`` is rigorous);
    ``C = fl(Y Ac)``, ``|C − Y Ac| <= gamma_m |Y||Ac| + m eta``;
    ``M0 = fl(|fl(I − C)| + GTOL)``, a 2-unit leaf for ``|I − C| + m eta``
    (``1 − C_ii`` is one rounded subtraction, the rest exact);
    ``W = fl(fl(fl(g0 |Ac|) + ATOL) + Ar)``, ``g0 >= gamma_m``, a 3-unit leaf
    for ``Ar + gamma_m |Ac|`` (its ``ATOL`` covers the underflow of
    ``g0 |Ac|``).  For every ``A ∈ [A]``, exactly::

        |I − YA| <= |I − C| + |C − Y Ac| + |Y||Ac − A|  <=  "M0 + |Y| W",

    so ``|I − YA| v`` (``v >= 0``) is bounded by ``M0 v + |Y|(W v)`` evaluated
    as a non-negative expression; the row sums ``s >= M0 1 + |Y|(W 1)`` and
    ``g = max s >= ‖I − YA‖∞``.
    """

    def __init__(self, A_lo, A_hi):
        A_lo = np.asarray(A_lo, dtype=np.float64)
        A_hi = np.asarray(A_hi, dtype=np.float64)
        point = A_lo is A_hi
        if A_lo.shape != A_hi.shape:
            A_lo, A_hi = np.broadcast_arrays(A_lo, A_hi)
            point = False
        self.A_lo, self.A_hi = A_lo, A_hi
        self.batch, m = A_lo.shape[:-2], A_lo.shape[-1]
        self.m = m
        self.N = N = math.prod(self.batch)
        self._n = n = 2 if N == 1 else N
        # right-hand sides of this shape need no broadcasting / padding
        self._vshape = (N, m) if len(self.batch) == 1 and n == N else None
        self._g0 = g0 = _gamma_float(m)
        # >= gamma_m + u: rounding of rc = fl(Y dc) and of dc = fl(bc - p)
        self._g0u = float(_rup(g0 + _U))
        lo = self._rows(A_lo, (m, m))
        hi = lo if point else self._rows(A_hi, (m, m))
        # batch-last results: K = [Ac, W, M0], YY = [Y, |Y|]; the elementwise
        # and LAPACK work is done batch-first in chunks (small temporaries)
        self._K = K = np.empty((3, m, m, n))
        self._YY = YY = np.empty((2, m, m, n))
        gj = n >= _GJ_MIN
        good = None
        with quiet():
            for i0 in range(0, n, _CHUNK):
                sl = slice(i0, i0 + _CHUNK)
                Ac1, W1 = self._centre_w1(lo[sl], None if point else hi[sl])
                K[0, :, :, sl] = Ac1.transpose(1, 2, 0)
                K[1, :, :, sl] = W1.transpose(1, 2, 0)
                if not gj:
                    Y1, gd = _lapack_inv(Ac1)
                    if gd is not None:
                        good = np.ones(n, dtype=bool) if good is None else good
                        good[sl] = gd
                    YY[0, :, :, sl] = Y1.transpose(1, 2, 0)
                    K[2, :, :, sl] = _m0(Y1, Ac1).transpose(1, 2, 0)
            if gj:
                YY[0] = _inv_gj_t(K[0])
                _m0_t(YY[0], K[0], out=K[2])
                # check the approximation; redo the poor ones with LAPACK
                bad = ~(K[2].reshape((m * m, n)).max(axis=0) <= _GJ_TOL)
                if bad.any():
                    idx = np.nonzero(bad)[0]
                    Ac1 = np.ascontiguousarray(K[0][:, :, idx].transpose(2, 0, 1))
                    Y1, gd = _lapack_inv(Ac1)
                    if gd is not None:
                        good = np.ones(n, dtype=bool)
                        good[idx] = gd
                    YY[0][:, :, idx] = Y1.transpose(1, 2, 0)
                    K[2][:, :, idx] = _m0(Y1, Ac1).transpose(1, 2, 0)
            np.abs(YY[0], out=YY[1])
            # s: M0 leaf 2 + (m-1) + 1 adds;  W leaf 3 + (m-1) + 1 + 2m + 1
            w1 = K[1].sum(axis=1)
            w1 += _ATOL
            s = _mv(YY[1], w1)
            s += K[2].sum(axis=1)
            self._s = s = _bound(s, 3 * m + 4)
            g = s.max(axis=0)
            ok = g < 1.0
            if good is not None:
                ok &= good
            self._ok = ok
            # D >= 1 / ((1-u)(1-g)) where g < 1: the exact 1 - g is at least
            # fl(1 - g)(1-u), and fl(1/fl(1 - g)) is a 1-unit leaf (+eta/2)
            self._D = _bound(1.0 / (1.0 - g), 3)
        # False where a midpoint was exactly singular (then ok is False too)
        self.good = (np.ones(self.batch, dtype=bool) if good is None
                     else good[:N].reshape(self.batch))

    @property
    def proved(self):
        """Where the bound ``g`` of ``‖I − YA‖∞`` over ``[A]`` is below 1 (bool, batch):
        there every matrix of ``[A]`` is proved nonsingular; elsewhere every solve answers
        ``ok = False`` (the entire line)."""
        return self._ok[:self.N].reshape(self.batch)

    def subset(self, idx):
        """The systems ``idx`` (indices into the flattened batch) as a batch of their own
        (1-d), with this system's preconditioner and bounds: a solve gives each of them
        the enclosure and ``ok`` this system's solve gives it (the same floating-point
        operations on the same numbers, column by column; a lone system is padded to two,
        as in the constructor)."""
        idx = np.asarray(idx, np.intp).ravel()
        N = idx.size
        cols = np.concatenate((idx, idx)) if N == 1 else idx
        out = object.__new__(PreconditionedSystem)
        m = out.m = self.m
        out.batch, out.N, out._n = (N,), N, cols.size
        out._vshape = (N, m) if cols.size == N else None
        out._g0, out._g0u = self._g0, self._g0u
        out.A_lo = np.reshape(self.A_lo, (-1, m, m))[idx]
        out.A_hi = np.reshape(self.A_hi, (-1, m, m))[idx]
        out._K = np.ascontiguousarray(self._K[..., cols])
        out._YY = np.ascontiguousarray(self._YY[..., cols])
        out._s = np.ascontiguousarray(self._s[:, cols])
        out._ok, out._D = self._ok[cols], self._D[cols]
        out.good = self.good.reshape(-1)[idx]
        return out

    @property
    def Y(self):
        """The preconditioner ``Y ≈ inv(mid A)``, batch + (m, m)."""
        Y = self._YY[0].transpose(2, 0, 1)[:self.N]
        return Y.reshape(self.batch + (self.m, self.m))

    def _centre_w1(self, l_, h_):
        """Batch-first chunk of ``Ac`` and ``W = fl(fl(fl(g0 |Ac|) + ATOL) + Ar)``
        (``h_`` None: a point matrix, ``Ar = 0``)."""
        if h_ is None:
            Ac1 = l_
            W1 = np.abs(l_)
        else:
            Ac1 = l_ + h_
            Ac1 *= 0.5
            W1 = np.abs(Ac1)
        W1 *= self._g0
        W1 += _ATOL
        if h_ is not None:
            Ar1 = h_ - Ac1
            np.maximum(Ar1, Ac1 - l_, out=Ar1)
            W1 += Ar1
        return Ac1, W1

    def _rows(self, v, tail):
        """``v`` broadcast to batch + tail, as (N, *tail) (padded, see above)."""
        shape = self.batch + tail
        if v.shape != shape:
            v = np.broadcast_to(v, shape)
        v = v.reshape((self.N,) + tail)
        if self._n != self.N:
            v = np.concatenate((v, v))
        return v

    def _vec_t(self, v):
        """A right-hand side (broadcastable to batch + (m,)) as contiguous (m, N)."""
        if not (type(v) is np.ndarray and v.dtype == np.float64
                and v.shape == self._vshape):
            v = self._rows(np.asarray(v, dtype=np.float64), (self.m,))
        return np.ascontiguousarray(v.T)

    def solve(self, b_lo, b_hi, iterations=3, A_lo=None, A_hi=None):
        """Enclosure ``(x_lo, x_hi, ok)`` of the solutions of ``A x = b`` for
        every ``b ∈ [b]`` and every ``A`` in ``[A]`` (or, with ``A_lo, A_hi``,
        in both ``[A]`` and ``[A']``); shapes batch + (m,) and batch.

        Guarantee: where ``ok`` is True every such ``A`` is nonsingular and
        its solution lies in ``[x_lo, x_hi]``; elsewhere the enclosure is
        ``(-inf, inf)``.

        Method: ``x~ = fl(Y mid b)`` (with ``[A']``: plus one step of
        floating-point refinement with ``mid A'``, so that the residual is
        small for a thin ``[A']``).  Every exact error ``e = x − x~`` satisfies
        ``e = r + G e`` with ``r = Y(b − A x~)`` and ``G = I − YA``.  The
        residual is enclosed as ``<rc, rr>`` (centre, radius): ``p =
        fl(Ac x~)`` errs by at most ``gamma_m |Ac||x~| + m eta`` and
        ``dc = fl(mid b − p)`` by at most ``u |dc|``, so ``b − A x~`` lies in
        ``<dc, rad b + Ar |x~| + gamma_m |Ac||x~| + u |dc| + m eta>``;
        ``rc = fl(Y dc)`` errs by at most ``gamma_m |Y||dc| + m eta``, so
        ``rr = bound(|Y| w)``, ``w = fl(W |x~| + (gamma_m + u)|dc| + rad b +
        ATOL)`` (``W`` of ``[A']``; 4m + 6 units).  With ``g < 1`` every such
        ``A`` is nonsingular (``‖G‖∞ <= g``) and ``‖e‖∞ <= delta`` with
        ``delta >= max(|rc| + rr) / (1 − g)`` (``bound(fl(rn / fl(1 − g)), 3)``,
        ``rn = fl(max(|rc| + rr))``); ``|e − rc| <= rr + |G||e|`` then gives
        the radius ``rho = rr + delta s`` and ``iterations − 1`` Krawczyk steps
        ``rho <- min(rho, bound(rr + M0 v + |Y|(W v + ATOL)))``, ``v = fl(|rc| +
        rho)`` (``M0, W`` of ``[A]``; 4m + 7 units), each keeping every true
        ``e``.  Finally ``x ∈ <c, rho + u|c|>`` with ``c = fl(x~ + rc)``, and
        ``x_lo = fl(c − R)``, ``x_hi = fl(c + R)`` with ``R = bound(rho +
        2u|c|) >= (rho + 2u|c|) / (1 − u)``, which covers their own rounding.
        """
        if compiled_solve is not None:
            out = compiled_solve(self, b_lo, b_hi, iterations, A_lo, A_hi)
            if out is not None:
                return out
        m, n = self.m, self._n
        with quiet():
            xt, rc, rr = self._residual(b_lo, b_hi, A_lo, A_hi)
            xc, ac, R = self._radius(xt, rc, rr, iterations)
            # outputs batch-first; fl(|c| + R) finite => c - R, c + R finite
            bounds = np.empty((2, n, m))
            np.subtract(xc.T, R.T, out=bounds[0])
            np.add(xc.T, R.T, out=bounds[1])
            ac += R
            ok = self._ok & np.isfinite(ac.sum(axis=0))
        N = self.N
        x_lo, x_hi, ok = bounds[0, :N], bounds[1, :N], ok[:N]
        if not ok.all():
            x_lo[~ok] = -_INF
            x_hi[~ok] = _INF
        shape = self.batch + (m,)
        return x_lo.reshape(shape), x_hi.reshape(shape), ok.reshape(self.batch)

    def _residual(self, b_lo, b_hi, A_lo, A_hi):
        """``(x~, rc, rr)``, batch-last (m, N): the approximate solution ``x~`` and the
        enclosure ``<rc, rr>`` of the residual ``Y(b − A x~)``, ``rr`` rounded up with
        ``_bound`` (4m + 6 units); see :meth:`solve`, which calls it with all
        floating-point errors ignored."""
        m, n = self.m, self._n
        own = A_lo is None
        K, YY = self._K, self._YY
        bc = self._vec_t(b_lo)
        br = None
        if b_lo is not b_hi:               # bc in [lo, hi], br: 1-unit leaf
            blo, bhi = bc, self._vec_t(b_hi)
            bc = blo + bhi
            bc *= 0.5
            br = bhi - bc
            np.subtract(bc, blo, out=blo)
            np.maximum(br, blo, out=br)
        X = np.empty((2, m, n))            # [x~, |x~|]
        xt = _mv(YY[0], bc, out=X[0])
        if own:
            AW = K[:2]
        else:
            AW = self._centre_w(A_lo, A_hi)
            res = bc - _mv(AW[0], xt)
            xt += _mv(YY[0], res)
        np.abs(xt, out=X[1])
        P = _mv2(AW, X)                     # [p = Ac x~, W |x~|]
        D = np.empty((2, m, n))            # [dc, w]
        dc = np.subtract(bc, P[0], out=D[0])
        w = np.abs(dc, out=D[1])
        w *= self._g0u
        w += P[1]
        if br is not None:
            w += br
        w += _ATOL
        Q = _mv2(YY, D)                     # [rc, |Y| w]
        return xt, Q[0], _bound(Q[1], 4 * m + 6)

    def _radius(self, xt, rc, rr, iterations):
        """``(c, |c|, R)``, batch-last (m, N): the centre ``c`` and the radius ``R``
        of the enclosure ``[fl(c − R), fl(c + R)]`` of :meth:`solve`, from the
        a-priori bound ``delta`` (``iterations < 1``: the box ``<x~, delta>``) and
        ``iterations − 1`` Krawczyk steps; see :meth:`solve`, which calls it with
        all floating-point errors ignored."""
        m = self.m
        K, YY = self._K, self._YY
        arc = np.abs(rc)
        # delta = fl(fl(max(|rc| + rr)) D) >= ‖e‖∞ (1 - u) - eta/2: a
        # 1-unit leaf for the a-priori bound max(|rc| + rr) / (1 - g)
        delta = np.add(arc, rr).max(axis=0)
        delta *= self._D
        if iterations < 1:                 # the a-priori box <0, delta>
            xc = xt
            ac = np.abs(xc)
            R = ac * (2.0 * _U)
            R += delta
            R = _bound(R, 3)
        else:
            xc = xt + rc
            ac = np.abs(xc)
            R = ac * (2.0 * _U)
            rho = self._s * delta           # (s < 1 where g < 1)
            rho += rr
            if iterations == 1:
                # bound(fl(fl(2u|c|) + fl(fl(delta s) + rr)), 5)
                R += rho
                R = _bound(R, 5)
            else:
                rho = _bound(rho, 3)
                WM, aY = K[1:], YY[1]       # [W, M0] of [A]
                for _ in range(iterations - 1):
                    v = arc + rho
                    T = np.einsum("kijn,jn->kin", WM, v)   # [W v, M0 v]
                    T[0] += _ATOL
                    t = _mv(aY, T[0])
                    t += T[1]
                    t += rr
                    np.minimum(rho, _bound(t, 4 * m + 7), out=rho)
                R += rho
                R = _bound(R, 2)
        return xc, ac, R

    def inverse_rows(self, iterations=3, A_lo=None, A_hi=None):
        """``(X_lo, X_hi, ok)``: ``X[..., k, :]`` encloses the solution of ``A x = e_k``,
        i.e. row k of ``(A⁻¹)ᵀ`` (shapes batch + (m, m) and batch), with the guarantee
        of :meth:`solve` for each of the m right-hand sides (``ok``: all verified)."""
        m = self.m
        X_lo, X_hi = np.empty(self.batch + (m, m)), np.empty(self.batch + (m, m))
        ok = np.ones(self.batch, bool)
        for k in range(m):  # m solves, each one batched over every system
            e = np.zeros(self.batch + (m,))
            e[..., k] = 1.0
            x_lo, x_hi, ok_k = self.solve(e, e, iterations=iterations, A_lo=A_lo, A_hi=A_hi)
            X_lo[..., k, :] = np.reshape(x_lo, self.batch + (m,))
            X_hi[..., k, :] = np.reshape(x_hi, self.batch + (m,))
            ok &= np.reshape(ok_k, self.batch)
        return X_lo, X_hi, ok

    def _centre_w(self, A_lo, A_hi):
        """Batch-last ``[Ac', W']`` (2, m, m, N) of ``[A']``, as in the constructor."""
        m, n = self.m, self._n
        point = A_lo is A_hi
        lo = self._rows(np.asarray(A_lo, dtype=np.float64), (m, m))
        hi = None if point else self._rows(np.asarray(A_hi, dtype=np.float64), (m, m))
        AW = np.empty((2, m, m, n))
        for i0 in range(0, n, _CHUNK):
            sl = slice(i0, i0 + _CHUNK)
            Ac1, W1 = self._centre_w1(lo[sl], None if point else hi[sl])
            AW[0, :, :, sl] = Ac1.transpose(1, 2, 0)
            AW[1, :, :, sl] = W1.transpose(1, 2, 0)
        return AW

