"""Rigorous enclosures of piecewise-linear functions (tabulated tool paths), checked
against exact rational interpolation of the same float data."""

from fractions import Fraction

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from critera.intervals.piecewise import PiecewiseLinear


def _exact(t, v, x: Fraction) -> Fraction:
    """The interpolant at x, in exact arithmetic (constant beyond the ends)."""
    T = [Fraction(float(a)) for a in t]
    V = [Fraction(float(a)) for a in v]
    if x <= T[0]:
        return V[0]
    if x >= T[-1]:
        return V[-1]
    i = max(k for k in range(len(T) - 1) if T[k] <= x)
    return V[i] + (x - T[i]) / (T[i + 1] - T[i]) * (V[i + 1] - V[i])


def _data(seed, n=40):
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.001, 0.1, n))
    v = rng.normal(0, 50, n) + 1e3 * np.sin(t)
    return t, v


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 10_000), st.floats(0, 1), st.floats(0, 1))
def test_enclosure_contains_exact_values(seed, u, w):
    t, v = _data(seed)
    f = PiecewiseLinear(t, v)
    a = t[0] + u * (t[-1] - t[0])
    b = min(t[-1], a + w * 0.3)
    lo, hi = f.enclose(np.array([a]), np.array([b]))
    xs = [Fraction(a), Fraction(b)] + [Fraction(float(k)) for k in t if a < k < b]
    xs += [Fraction(a) + (Fraction(b) - Fraction(a)) * Fraction(j, 7) for j in range(8)]
    for x in xs:
        e = _exact(t, v, x)
        assert Fraction(float(lo[0])) <= e <= Fraction(float(hi[0]))


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 10_000), st.floats(0, 1), st.floats(0, 0.2))
def test_slope_enclosure_contains_every_segment_met(seed, u, w):
    t, v = _data(seed)
    f = PiecewiseLinear(t, v)
    a = t[0] + u * (t[-1] - t[0])
    b = min(t[-1], a + w)
    lo, hi = f.slope_enclose(np.array([a]), np.array([b]))
    for i in range(t.size - 1):
        if t[i] < b and t[i + 1] > a:  # the segment meets the interval's interior
            s = (Fraction(float(v[i + 1])) - Fraction(float(v[i]))) / (
                Fraction(float(t[i + 1])) - Fraction(float(t[i])))
            assert Fraction(float(lo[0])) <= s <= Fraction(float(hi[0]))


def test_vectorised_and_tight():
    t, v = _data(3, n=2000)
    f = PiecewiseLinear(t, v)
    rng = np.random.default_rng(0)
    a = rng.uniform(t[0], t[-1], 5000)
    b = np.minimum(a + rng.uniform(0, 0.05, 5000), t[-1])
    lo, hi = f.enclose(a, b)
    # the range from dense sampling lies inside, and the enclosure is nearly exact
    xs = a[:, None] + (b - a)[:, None] * np.linspace(0, 1, 200)[None, :]
    ys = np.interp(xs, t, v)
    inner = (t[None, :] > a[:, None]) & (t[None, :] < b[:, None])
    true_lo = np.minimum(ys.min(axis=1), np.where(inner, v[None, :], np.inf).min(axis=1))
    true_hi = np.maximum(ys.max(axis=1), np.where(inner, v[None, :], -np.inf).max(axis=1))
    assert np.all(lo <= true_lo) and np.all(hi >= true_hi)
    assert np.all(true_lo - lo <= 1e-9 * (1 + np.abs(true_lo)))
    assert np.all(hi - true_hi <= 1e-9 * (1 + np.abs(true_hi)))


def test_degenerate_interval_on_a_knot_meets_both_segments():
    t = np.array([0.0, 1.0, 2.0])
    v = np.array([0.0, 1.0, -1.0])
    f = PiecewiseLinear(t, v)
    lo, hi = f.slope_enclose(np.array([1.0]), np.array([1.0]))
    assert lo[0] <= -2.0 and hi[0] >= 1.0
    lo, hi = f.enclose(np.array([0.5]), np.array([1.5]))
    assert lo[0] <= 0.0 and hi[0] >= 1.0
