"""Every operation of the arb backend contains the exact result: mpmath at 300 bits at
sampled points of random boxes (ends, interior points, point boxes), the special cases
of IEEE 1788 (empty, unbounded, zero divisors) against critera's numpy backend, and the
outward float conversion of balls."""

from __future__ import annotations

import math
import sys
import zlib
from fractions import Fraction

import mpmath
import numpy as np
import pytest
from flint import arb, ctx, fmpq

import critera_arb as A
from critera.intervals import compare
from critera.intervals.backend import NUMPY_BACKEND, REQUIRED_OPS, check_backend
from critera.intervals.interval import Interval

mp = mpmath.mp
mp.prec = 300
B = A.ARB_BACKEND
INF = math.inf


def mpf(x):
    return mpmath.mpf(float(x))


def contains(iv, i, v) -> bool:
    lo, hi = float(iv.lo.flat[i]), float(iv.hi.flat[i])
    return (lo == -INF or mpf(lo) <= v) and (hi == INF or v <= mpf(hi))


def boxes(rng, n, scale=1.0, wide=False):
    """``n`` random boxes around ``±scale``: widths from 1e-12 to ~3 (or 10 if ``wide``),
    a fifth of them points."""
    c = rng.standard_normal(n) * scale
    w = 10.0 ** rng.uniform(-12, 1.0 if wide else 0.5, n) * max(scale, 1.0)
    w[rng.random(n) < 0.2] = 0.0
    lo = c - w * rng.random(n)
    return lo, lo + w


def samples(lo, hi, rng, k=4):
    """Ends and ``k`` interior floats of each box, shape (n, k + 2)."""
    t = rng.random((lo.size, k))
    pts = lo[:, None] + t * (hi - lo)[:, None]
    pts = np.clip(pts, lo[:, None], hi[:, None])
    return np.concatenate([lo[:, None], hi[:, None], pts], axis=1)


def test_the_backend_offers_every_required_operation():
    assert check_backend(B) == []
    assert B.name == "arb" and A.PREC >= 64


UNARY = [
    ("sqr", lambda x: x * x, lambda x: True, 1.0),
    ("sqrt", mpmath.sqrt, lambda x: x >= 0, 10.0),
    ("exp", mpmath.exp, lambda x: True, 5.0),
    ("log", mpmath.log, lambda x: x > 0, 10.0),
    ("sin", mpmath.sin, lambda x: True, 3.0),
    ("cos", mpmath.cos, lambda x: True, 3.0),
    ("sin", mpmath.sin, lambda x: True, 1e6),
    ("cos", mpmath.cos, lambda x: True, 1e6),
    ("tan", mpmath.tan, lambda x: True, 2.0),
    ("atan", mpmath.atan, lambda x: True, 10.0),
    ("abs", abs, lambda x: True, 10.0),
    ("neg", lambda x: -x, lambda x: True, 10.0),
]


@pytest.mark.parametrize("name,f,domain,scale", UNARY, ids=[f"{u[0]}-{u[3]:g}" for u in UNARY])
def test_unary_contains_exact_values(name, f, domain, scale):
    rng = np.random.default_rng(zlib.crc32(f"{name}-{scale}".encode()))
    lo, hi = boxes(rng, 150, scale, wide=name in ("sin", "cos"))
    r = getattr(B, name)(B.interval(lo, hi))
    assert isinstance(r, A.ArbInterval) and r.shape == lo.shape
    pts = samples(lo, hi, rng)
    checked = 0
    for i in range(lo.size):
        for x in pts[i]:
            if domain(x):
                assert contains(r, i, f(mpf(x))), (name, lo[i], hi[i], x, r[i])
                checked += 1
    assert checked > 300


@pytest.mark.parametrize("name,f", [
    ("add", lambda x, y: x + y), ("sub", lambda x, y: x - y), ("mul", lambda x, y: x * y),
    ("div", lambda x, y: x / y), ("pow", lambda x, y: x ** y),
    ("min", min), ("max", max),
])
def test_binary_contains_exact_values(name, f):
    rng = np.random.default_rng(len(name) * 7 + ord(name[0]))
    xl, xh = boxes(rng, 120, 10.0)
    yl, yh = boxes(rng, 120, 3.0)
    if name == "pow":  # the base's meaningful part is x >= 0
        xl, xh = np.abs(xl), np.abs(xl) + (xh - xl)
    r = getattr(B, name)(B.interval(xl, xh), B.interval(yl, yh))
    px, py = samples(xl, xh, rng, 2), samples(yl, yh, rng, 2)
    for i in range(xl.size):
        for x in px[i]:
            for y in py[i]:
                if name == "div" and y == 0:
                    continue
                if name == "pow" and (x < 0 or (x == 0 and y <= 0)):
                    continue
                assert contains(r, i, f(mpf(x), mpf(y))), (name, xl[i], xh[i], yl[i], yh[i], x, y)


def test_binary_ops_take_floats_arrays_ints_and_fractions():
    x = B.interval(np.array([1.0, -2.0]), np.array([2.0, 3.0]))
    third = Fraction(1, 3)
    for r, f in [(x + 0.1, lambda v: v + mpf(0.1)), (0.1 - x, lambda v: mpf(0.1) - v),
                 (x * third, lambda v: v * mpmath.mpf(1) / 3), (3 / x, None),
                 (np.array([2.0, 0.5]) * x, None), (x * 10**30, lambda v: v * mpmath.mpf(10)**30),
                 (2**x, lambda v: mpmath.mpf(2) ** v)]:
        assert isinstance(r, A.ArbInterval)
        if f is not None:
            for i in range(2):
                for v in (x.lo[i], x.hi[i], 0.5 * (x.lo[i] + x.hi[i])):
                    assert contains(r, i, f(mpf(v)))
    assert np.isinf((3 / x).lo[1]) and (3 / x).lo[0] == 1.5


@pytest.mark.parametrize("n", [-7, -4, -3, -2, -1, 0, 1, 2, 3, 4, 5, 12, 31])
def test_pown_contains_exact_values(n):
    rng = np.random.default_rng(100 + n)
    lo, hi = boxes(rng, 100, 2.0)
    r = B.pown(B.interval(lo, hi), n)
    pts = samples(lo, hi, rng)
    for i in range(lo.size):
        for x in pts[i]:
            if n < 0 and x == 0:
                continue
            assert contains(r, i, mpf(x) ** n), (n, lo[i], hi[i], x)


def _exact_form_range(a, b, pl, ph):
    """The exact range of a cos phi + b sin phi over [pl, ph] (a, b points), by mpmath."""
    a, b, pl, ph = mpf(a), mpf(b), mpf(pl), mpf(ph)
    r, beta = mpmath.hypot(a, b), mpmath.atan2(b, a)
    vals = [a * mpmath.cos(pl) + b * mpmath.sin(pl), a * mpmath.cos(ph) + b * mpmath.sin(ph)]
    t1, t2 = (pl - beta) / (2 * mp.pi), (ph - beta) / (2 * mp.pi)
    if mpmath.floor(t2) >= mpmath.ceil(t1):
        vals.append(r)
    if mpmath.floor(t2 - 0.5) >= mpmath.ceil(t1 - 0.5):
        vals.append(-r)
    return min(vals), max(vals)


def test_acos_bsin_contains_exact_values_and_is_tight():
    rng = np.random.default_rng(7)
    n = 200
    al, ah = boxes(rng, n, 50.0)
    bl, bh = boxes(rng, n, 50.0)
    point = rng.random(n) < 0.5  # half of the coefficient pairs are points
    ah[point], bh[point] = al[point], bl[point]
    pl, ph = boxes(rng, n, 3.0, wide=True)
    r = B.acos_bsin(B.interval(al, ah), B.interval(bl, bh), B.interval(pl, ph))
    pa, pb, pp = samples(al, ah, rng, 1), samples(bl, bh, rng, 1), samples(pl, ph, rng, 3)
    for i in range(n):
        for a in pa[i]:
            for b in pb[i]:
                for p in pp[i]:
                    v = mpf(a) * mpmath.cos(mpf(p)) + mpf(b) * mpmath.sin(mpf(p))
                    assert contains(r, i, v), (al[i], ah[i], bl[i], bh[i], pl[i], ph[i], p)
        if point[i]:  # the dependency on phi cancels: within a few 1e-15 of the exact range
            lo, hi = _exact_form_range(al[i], bl[i], pl[i], ph[i])
            scale = 1e-14 * (abs(al[i]) + abs(bl[i]) + 1.0)
            assert mpf(r.lo[i]) <= lo and mpf(r.hi[i]) >= hi
            assert mpf(r.lo[i]) >= lo - scale and mpf(r.hi[i]) <= hi + scale


def test_acos_bsin_broadcasts_coefficients_against_phi():
    a = B.interval(np.array([[1.0, 0.0, -3.0]]), np.array([[1.0, 0.0, -2.0]]))  # (1, 3)
    b = B.interval(np.array([[0.5, 0.0, 4.0]]), np.array([[0.5, 0.0, 4.0]]))
    phi = B.interval(np.array([[0.0], [1.0]]), np.array([[0.1], [2.0]]))  # (2, 1)
    r = B.acos_bsin(a, b, phi)
    assert r.shape == (2, 3)
    assert r.lo[0, 1] == 0.0 and r.hi[0, 1] == 0.0  # a = b = 0
    for i in range(2):
        for j in range(3):
            for p in np.linspace(phi.lo[i, 0], phi.hi[i, 0], 7):
                for av in (a.lo[0, j], a.hi[0, j]):
                    v = mpf(av) * mpmath.cos(mpf(p)) + mpf(b.lo[0, j]) * mpmath.sin(mpf(p))
                    assert contains(r, 3 * i + j, v)


def test_point_operations_are_at_most_two_ulps_wide():
    rng = np.random.default_rng(3)
    x = rng.uniform(0.1, 10.0, 200)
    y = rng.uniform(0.1, 10.0, 200)
    X, Y = B.point(x), B.point(y)
    for r in (X + Y, X - Y, X * Y, X / Y, B.sqrt(X), B.exp(X), B.log(X), B.sin(X), B.cos(X),
              B.atan(X), B.pown(X, 7), B.pow(X, Y), B.acos_bsin(X, Y, X)):
        two = np.nextafter(np.nextafter(r.lo, INF), INF)
        assert np.all(r.hi <= two)


SPECIAL = [(np.nan, np.nan), (-INF, INF), (0.0, 0.0), (0.0, INF), (-INF, 0.0), (-1.0, 1.0),
           (1.0, 2.0), (-2.0, -1.0), (0.0, 1.0), (-1.0, 0.0), (5.0, INF), (-INF, -3.0),
           (1.0, 1.0), (0.5, 0.5), (-0.5, 0.25)]


def _special():
    lo = np.array([s[0] for s in SPECIAL])
    hi = np.array([s[1] for s in SPECIAL])
    return lo, hi


def _pattern(iv):
    lo, hi = np.asarray(iv.lo), np.asarray(iv.hi)
    return np.isnan(lo), lo == -INF, hi == INF


@pytest.mark.parametrize("name", ["sqr", "sqrt", "exp", "log", "sin", "cos", "tan", "atan",
                                  "abs", "neg", "pown3", "pown-2", "pown-3", "pown4"])
def test_unary_special_cases_agree_with_numpy(name):
    lo, hi = _special()
    args = []
    if name.startswith("pown"):
        name, args = "pown", [int(name[4:])]
    a = getattr(B, name)(B.interval(lo, hi), *args)
    b = getattr(NUMPY_BACKEND, name)(Interval(lo, hi), *args)
    for pa, pb in zip(_pattern(a), _pattern(b)):
        assert np.array_equal(pa, pb), (name, args, a, b)
    # and both contain the sampled finite points
    f = {"sqr": lambda x: x * x, "sqrt": mpmath.sqrt, "exp": mpmath.exp, "log": mpmath.log,
         "sin": mpmath.sin, "cos": mpmath.cos, "tan": mpmath.tan, "atan": mpmath.atan,
         "abs": abs, "neg": lambda x: -x, "pown": lambda x: x ** args[0] if args else x}[name]
    for i, (l, h) in enumerate(SPECIAL):
        if l != l:
            continue
        for x in (l, h, 0.5 * (l + h), 1e300 if h == INF else h, -1e300 if l == -INF else l):
            if not math.isfinite(x) or not (l <= x <= h):
                continue
            if (name in ("sqrt",) and x < 0) or (name == "log" and x <= 0):
                continue
            if name == "pown" and args[0] < 0 and x == 0:
                continue
            v = f(mpf(x))
            assert contains(a, i, v), (name, args, l, h, x)


@pytest.mark.parametrize("name", ["add", "sub", "mul", "div", "pow", "min", "max", "hull",
                                  "intersect"])
def test_binary_special_cases_agree_with_numpy(name):
    lo, hi = _special()
    m = len(SPECIAL)
    xl, yl = np.repeat(lo, m), np.tile(lo, m)
    xh, yh = np.repeat(hi, m), np.tile(hi, m)
    a = getattr(B, name)(B.interval(xl, xh), B.interval(yl, yh))
    b = getattr(NUMPY_BACKEND, name)(Interval(xl, xh), Interval(yl, yh))
    for pa, pb in zip(_pattern(a), _pattern(b)):
        bad = np.flatnonzero(pa != pb)
        assert bad.size == 0, [(xl[k], xh[k], yl[k], yh[k], a[k], b[k]) for k in bad[:5]]


def test_variadic_min_max_hull_intersect_are_exact():
    x = B.interval(np.array([1.0, -5.0, np.nan]), np.array([2.0, 0.0, np.nan]))
    y = B.interval(np.array([0.0, -1.0, 0.0]), np.array([3.0, 4.0, 1.0]))
    z = 0.5
    mn, mx = B.min(x, y, z), B.max(x, y, z)
    np.testing.assert_array_equal(mn.lo[:2], [0.0, -5.0])
    np.testing.assert_array_equal(mn.hi[:2], [0.5, 0.0])
    np.testing.assert_array_equal(mx.lo[:2], [1.0, 0.5])
    np.testing.assert_array_equal(mx.hi[:2], [3.0, 4.0])
    assert np.isnan(mn.lo[2]) and np.isnan(mx.hi[2])
    h, s = B.hull(x, y), B.intersect(x, y)
    np.testing.assert_array_equal(h.lo, [0.0, -5.0, 0.0])
    np.testing.assert_array_equal(h.hi, [3.0, 4.0, 1.0])
    np.testing.assert_array_equal(s.lo[:2], [1.0, -1.0])
    assert np.isnan(s.lo[2])
    assert np.isnan(B.intersect(B.point(np.array(1.0)), B.point(np.array(2.0))).lo)


@pytest.mark.parametrize("value", [Fraction(1, 3), "0.1", "-2.5e-7", 2**60 + 1, -(2**70 + 3),
                                   10**400, -(10**400), "1e-400", 0.1, 7, Fraction(-22, 7), 0])
def test_constant_encloses_exact_numbers_within_an_ulp(value):
    c = B.constant(value)
    q = Fraction(value)
    lo, hi = float(c.lo), float(c.hi)
    assert (lo == -INF or Fraction(lo) <= q) and (hi == INF or q <= Fraction(hi))
    if lo == hi:
        assert Fraction(lo) == q
    else:
        assert hi == math.nextafter(lo, INF)


def test_constant_of_lists_pi_and_e():
    c = B.constant([1, "0.1", Fraction(1, 3), 2.5])
    assert c.shape == (4,) and isinstance(c, A.ArbInterval)
    for i, v in enumerate([1, "0.1", Fraction(1, 3), 2.5]):
        assert Fraction(float(c.lo[i])) <= Fraction(v) <= Fraction(float(c.hi[i]))
    for iv, exact in ((B.pi(), mp.pi), (B.e(), mp.e)):
        lo, hi = float(iv.lo), float(iv.hi)
        assert mpf(lo) < exact < mpf(hi) and hi == math.nextafter(lo, INF)
    assert np.isnan(B.constant("not a number").lo)


def test_ball_to_float_conversion_is_outward_and_tightest():
    rng = np.random.default_rng(11)
    old = ctx.prec
    ctx.prec = 200
    try:
        balls = [arb(fmpq(int(p), int(q))) for p, q in rng.integers(-10**12, 10**12, (200, 2))
                 if q != 0]
        balls += [arb(2) ** 5000, -(arb(2) ** 5000), arb(2) ** -5000, -(arb(2) ** -5000),
                  arb(2) ** -1074, arb(3) * arb(2) ** -1076, arb(0.1), arb(0), arb(1) / 3,
                  arb("1 +/- 1e-30"), arb.pi() * 10**300]
        for x in balls:
            lo, hi = A.lower_float(x), A.upper_float(x)
            # outward: below / above every point of the ball (exact comparisons)
            assert lo == -INF or arb(lo) <= x.lower()
            assert hi == INF or arb(hi) >= x.upper()
            # tightest: one ulp further in would not be a bound any more
            if math.isfinite(lo) and lo < sys_max():
                assert arb(math.nextafter(lo, INF)) > x.lower()
            if math.isfinite(hi) and hi > -sys_max():
                assert arb(math.nextafter(hi, -INF)) < x.upper()
        exact = arb(0.1)
        assert A.lower_float(exact) == A.upper_float(exact) == 0.1  # exact: no widening
        assert A.lower_float(arb(2) ** 5000) == sys_max() and A.upper_float(arb(2) ** 5000) == INF
        assert A.lower_float(arb(2) ** -5000) == 0.0 and A.upper_float(arb(2) ** -5000) == 5e-324
        assert A.lower_float(arb.nan()) == -INF and A.upper_float(arb.nan()) == INF
    finally:
        ctx.prec = old


def sys_max():
    return sys.float_info.max


def test_operations_restore_flints_precision():
    old = ctx.prec
    B.sin(B.interval(np.array([0.1]), np.array([0.2])))
    assert ctx.prec == old


def test_interval_protocol_keeps_the_arb_type():
    x = B.interval(np.arange(12.0).reshape(3, 4), np.arange(12.0).reshape(3, 4) + 0.5)
    for y in (x[1], x[:, 1:3], x[:, [2, 0]], x.reshape((4, 3)), x.reshape(-1), x.copy(),
              x.broadcast_to((2, 3, 4)), B.concatenate([x, x[:, :1]], axis=1),
              x * 2.0, 2.0 * x, np.ones(4) * x, x + np.ones((3, 1)), x - 1, 1 - x, x / 2,
              x ** 2, x ** 0.5, abs(x), -x, +x, x.hull(x + 1), x.intersect(x + 0.25)):
        assert isinstance(y, A.ArbInterval), type(y)
    assert B.concatenate([x, x[:, :1]], axis=1).shape == (3, 5)
    assert x[:, [2, 0]].shape == (3, 2) and x.broadcast_to((2, 3, 4)).shape == (2, 3, 4)
    # a numpy Interval meeting an ArbInterval: the arb operation runs (reflected first)
    n = Interval(np.zeros(4), np.ones(4))
    assert isinstance(n + x, A.ArbInterval) and isinstance(n * x, A.ArbInterval)
    # critera's tri-state comparisons read lo / hi
    assert compare.le(x, 100.0).tolist() == [[1] * 4] * 3
    z = x.copy()
    z[0] = B.interval(np.full(4, -1.0), np.full(4, 1.0))
    assert z.lo[0, 0] == -1.0 and x.lo[0, 0] == 0.0


def test_required_ops_cover_the_numpy_backend_names():
    assert set(REQUIRED_OPS) <= set(vars(B))
