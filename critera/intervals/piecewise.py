"""Rigorous enclosures of piecewise-linear functions of one variable (tabulated tool paths).

``PiecewiseLinear(knots, values)`` is the function that interpolates ``values`` linearly
between the strictly increasing ``knots`` (exact real interpolation of the float data)
and is constant beyond the first and last knot.  :meth:`~PiecewiseLinear.enclose`
bounds it over many intervals at once and :meth:`~PiecewiseLinear.slope_enclose` its
derivative (where it exists: the slopes of the segments meeting the interval), both
with outward rounding.

Over ``[a, b]`` the range is the hull of the values at ``a``, at ``b`` and at the knots
inside; the extreme knot values come from sparse tables (range-minimum queries in
O(1) per interval, vectorised), so no Python loop runs over intervals or knots.
"""

from __future__ import annotations

import numpy as np

from critera.intervals.fpstate import quiet
from critera.intervals.rounding import U as _U, nudge_down, nudge_up


class _SparseTable:
    """Range minimum and maximum over an array in O(1) per query (vectorised)."""

    def __init__(self, lo: np.ndarray, hi: np.ndarray):
        self.mins = [np.asarray(lo, float)]
        self.maxs = [np.asarray(hi, float)]
        n = lo.size
        k = 1
        while 2 * k <= n:
            m, M = self.mins[-1], self.maxs[-1]
            self.mins.append(np.minimum(m[:-k], m[k:]))
            self.maxs.append(np.maximum(M[:-k], M[k:]))
            k *= 2

    def query(self, i: np.ndarray, j: np.ndarray):
        """``(min, max)`` over indices ``i..j`` inclusive (``i <= j`` required)."""
        length = j - i + 1
        level = np.floor(np.log2(np.maximum(length, 1))).astype(int)
        level = np.minimum(level, len(self.mins) - 1)
        out_lo = np.empty(i.shape)
        out_hi = np.empty(i.shape)
        for lv in np.unique(level):
            sel = level == lv
            span = 1 << int(lv)
            a, b = i[sel], j[sel] - span + 1
            m, M = self.mins[lv], self.maxs[lv]
            out_lo[sel] = np.minimum(m[a], m[b])
            out_hi[sel] = np.maximum(M[a], M[b])
        return out_lo, out_hi


class PiecewiseLinear:
    """A piecewise-linear function through ``(knots[i], values[i])`` (see the module)."""

    def __init__(self, knots, values):
        self.t = np.asarray(knots, float)
        self.v = np.asarray(values, float)
        if self.t.ndim != 1 or self.t.size < 2 or self.t.shape != self.v.shape:
            raise ValueError("knots and values must be 1-D arrays of the same length >= 2")
        if not np.all(np.diff(self.t) > 0):
            raise ValueError("knots must be strictly increasing")
        self._values = _SparseTable(self.v, self.v)
        dt = np.diff(self.t)
        dv = np.diff(self.v)
        with quiet():
            s = dv / dt
        # dv and dt are each one rounding off the exact differences; the quotient one more:
        # |fl(s) − s| <= 4u|s| (+ a subnormal margin), so widen by that
        err = 4.0 * _U * np.abs(s) + 1e-300
        self._slope_lo = nudge_down(s - err)
        self._slope_hi = nudge_up(s + err)
        self._slopes = _SparseTable(self._slope_lo, self._slope_hi)

    # -- points ---------------------------------------------------------------
    def point(self, T) -> np.ndarray:
        return np.interp(np.asarray(T, float), self.t, self.v)

    # -- intervals ------------------------------------------------------------
    def _at(self, x: np.ndarray):
        """Rigorous bounds of the function at the points ``x``."""
        x = np.clip(np.asarray(x, float), self.t[0], self.t[-1])
        i = np.clip(np.searchsorted(self.t, x, side="right") - 1, 0, self.t.size - 2)
        t0, t1 = self.t[i], self.t[i + 1]
        v0, v1 = self.v[i], self.v[i + 1]
        with quiet():
            val = v0 + (x - t0) / (t1 - t0) * (v1 - v0)
        # a handful of roundings, each relative to |v0| + |v1| at most; the exact value
        # also lies between the segment's end values
        err = 8.0 * _U * (np.abs(v0) + np.abs(v1)) + 1e-300
        lo = np.maximum(nudge_down(val - err), np.minimum(v0, v1))
        hi = np.minimum(nudge_up(val + err), np.maximum(v0, v1))
        return lo, hi

    def enclose(self, a, b):
        """``(lo, hi)``: bounds of the function over every ``[a[k], b[k]]``."""
        a = np.asarray(a, float)
        b = np.asarray(b, float)
        a_lo, a_hi = self._at(a)
        b_lo, b_hi = self._at(b)
        lo, hi = np.minimum(a_lo, b_lo), np.maximum(a_hi, b_hi)
        # knots strictly inside (a, b)
        i = np.searchsorted(self.t, a, side="right")
        j = np.searchsorted(self.t, b, side="left") - 1
        inner = i <= j
        if inner.any():
            k_lo, k_hi = self._values.query(i[inner], j[inner])
            lo[inner] = np.minimum(lo[inner], k_lo)
            hi[inner] = np.maximum(hi[inner], k_hi)
        return lo, hi

    def slope_enclose(self, a, b):
        """``(lo, hi)``: bounds of the derivative wherever it exists in ``[a, b]`` (the
        slopes of every segment that meets the interval; constant extension beyond the
        ends has slope 0)."""
        a = np.asarray(a, float)
        b = np.asarray(b, float)
        nseg = self.t.size - 1
        first = np.clip(np.searchsorted(self.t, a, side="right") - 1, 0, nseg - 1)
        last = np.clip(np.searchsorted(self.t, b, side="left") - 1, 0, nseg - 1)
        last = np.maximum(last, first)
        # a degenerate interval on a knot meets both neighbouring segments
        on_knot = (a == b) & np.isin(a, self.t)
        last = np.where(on_knot, first, last)
        first = np.where(on_knot, np.clip(first - 1, 0, nseg - 1), first)
        lo, hi = self._slopes.query(first, last)
        outside = (b <= self.t[0]) | (a >= self.t[-1])
        beyond = (a < self.t[0]) | (b > self.t[-1])
        lo = np.where(outside, 0.0, np.where(beyond, np.minimum(lo, 0.0), lo))
        hi = np.where(outside, 0.0, np.where(beyond, np.maximum(hi, 0.0), hi))
        return lo, hi


def table_path(table, names=("x", "y", "z", "psi", "theta")) -> tuple[dict, dict]:
    """The coordinates ``names`` of a CL table (:class:`~critera.model.toolpath.ToolPathTable`)
    and their slopes in T, by name, as compiled-expression look-alikes (``point`` /
    ``interval`` of an environment holding ``T``): linear in T between knots."""
    values = {k: TablePath(PiecewiseLinear(table.T, table.coord(k))) for k in names}
    return values, {k: TableSlope(v.f) for k, v in values.items()}


class TablePath:
    """A tabulated coordinate as a compiled-expression look-alike (``point`` /
    ``interval`` of an environment holding ``T``)."""

    def __init__(self, f: PiecewiseLinear):
        self.f = f

    def point(self, env):
        return self.f.point(env["T"])

    def interval(self, env, B):
        T = env["T"]
        lo, hi = self.f.enclose(np.asarray(T.lo, float), np.asarray(T.hi, float))
        return B.wrap(lo, hi)


class TableSlope(TablePath):
    """The derivative in T of a tabulated coordinate (the segments' slopes)."""

    def point(self, env):
        T = np.asarray(env["T"], float)
        return self.f.slope_enclose(T, T)[0]

    def interval(self, env, B):
        T = env["T"]
        lo, hi = self.f.slope_enclose(np.asarray(T.lo, float), np.asarray(T.hi, float))
        return B.wrap(lo, hi)
