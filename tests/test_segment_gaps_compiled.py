"""The compiled segments' gap (critera/kernel/segment_gaps.h) gives the floats of
:func:`critera.kinematics.segment_gaps.segment_segment_gap` over the numpy backend, bit
for bit: random pairs of segments in boxes, parallel, crossing, touching, point and
zero-width boxes, NaN, infinite and signed-zero bounds, with and without skip_upper."""

from __future__ import annotations

import numpy as np
import pytest

from critera.intervals.backend import NUMPY_BACKEND as B
from critera.kernel import kernel
from critera.kernel.legs import segment_gaps
from critera.kinematics.segment_gaps import segment_segment_gap


@pytest.fixture(autouse=True)
def _compiled():
    if kernel() is None or not hasattr(kernel(), "segment_gaps"):
        pytest.skip("the compiled kernel is not in use")


def _vec(lo, hi):
    return tuple(B.wrap(np.ascontiguousarray(lo[..., k]), np.ascontiguousarray(hi[..., k]))
                 for k in range(3))


def _same(a, b):
    """The same floats, the sign of zero included."""
    a, b = np.asarray(a), np.asarray(b)
    return a.shape == b.shape and np.array_equal(a.view(np.int64), b.view(np.int64))


def _check(lo, hi, skip=None):
    """lo, hi (4, ..., 3): the boxes of P0, P1, Q0, Q1."""
    V = [_vec(lo[j], hi[j]) for j in range(4)]
    got = segment_gaps(*V, skip_upper=skip)
    with np.errstate(all="ignore"):  # the numpy code's own overflow on huge bounds
        ref = segment_segment_gap(B, *V, skip_upper=skip)
    assert _same(got[0], ref[0]) and _same(got[1], ref[1])
    return ref


def _boxes(rng, n, width=1.0):
    c = rng.normal(size=(4, n, 3)) * 10
    w = rng.uniform(0, width, size=(4, n, 3))
    return c - w, c + w


def test_random_segments_give_the_numpy_floats():
    rng = np.random.default_rng(7)
    for width in (0.0, 1e-9, 0.01, 1.0, 30.0):
        lo, hi = _boxes(rng, 2000, width)
        lo_, hi_ = _check(lo, hi)
        assert (lo_ <= hi_).all() and (width > 1 or (lo_ > 0).mean() > 0.5)
        skip = rng.uniform(0, 20, size=2000)
        _, hi_skip = _check(lo, hi, skip)
        assert np.isfinite(hi_skip).any() and (width > 1 or np.isinf(hi_skip).any())
        _check(lo, hi, 5.0)  # a scalar skip broadcast


def test_degenerate_segments_give_the_numpy_floats():
    rng = np.random.default_rng(8)
    n = 600
    lo, hi = _boxes(rng, n, 0.1)
    m = 0.5 * lo + 0.5 * hi
    d = rng.normal(size=(n, 3))
    # parallel: Q = P + offset
    lo[2:, :100], hi[2:, :100] = lo[:2, :100] + 3.0, hi[:2, :100] + 3.0
    # collinear, overlapping
    lo[2, 100:200], hi[2, 100:200] = lo[0, 100:200] + 0.5 * d[100:200], hi[0, 100:200] + 0.5 * d[100:200]
    lo[3, 100:200], hi[3, 100:200] = lo[1, 100:200], hi[1, 100:200]
    # touching at an end point, zero-width boxes
    lo[:, 200:300], hi[:, 200:300] = m[:, 200:300], m[:, 200:300]
    lo[2, 200:300], hi[2, 200:300] = lo[1, 200:300], hi[1, 200:300]
    # a segment reduced to a point, both, the same point
    lo[1, 300:400], hi[1, 300:400] = lo[0, 300:400], hi[0, 300:400]
    lo[3, 350:400], hi[3, 350:400] = lo[2, 350:400], hi[2, 350:400]
    lo[:, 400:450], hi[:, 400:450] = m[0, 400:450], m[0, 400:450]
    # crossing segments (the gap's direction is zero: the cross product's fallback)
    lo[0, 450:500], hi[0, 450:500] = -d[450:500], -d[450:500]
    lo[1, 450:500], hi[1, 450:500] = d[450:500], d[450:500]
    e = np.cross(d[450:500], rng.normal(size=(50, 3)))
    lo[2, 450:500], hi[2, 450:500] = -e, -e
    lo[3, 450:500], hi[3, 450:500] = e, e
    # signed zeros
    lo[:, 500:550], hi[:, 500:550] = -0.0, 0.0
    lo[1, 500:550, 0], hi[1, 500:550, 0] = 1.0, 1.0
    lo[:, 550:600] = np.where(rng.random((4, 50, 3)) < 0.5, -0.0, lo[:, 550:600])
    hi[:, 550:600] = np.where(rng.random((4, 50, 3)) < 0.5, -0.0, hi[:, 550:600])
    lo[:, 550:600] = np.minimum(lo[:, 550:600], hi[:, 550:600])
    ref = _check(lo, hi)
    assert not ref[0][200:300].any() and not ref[0][400:500].any()
    _check(lo, hi, np.full(n, 1.0))


def test_nan_and_infinite_bounds_give_the_numpy_floats():
    rng = np.random.default_rng(9)
    n = 400
    lo, hi = _boxes(rng, n, 1.0)
    for j, (i, k) in enumerate(zip(rng.integers(0, n, 120), rng.integers(0, 3, 120))):
        v = j % 4
        if j % 3 == 0:
            lo[v, i, k], hi[v, i, k] = np.nan, np.nan  # empty
        elif j % 3 == 1:
            hi[v, i, k] = np.inf
        else:
            lo[v, i, k] = -np.inf
    lo[:, 0], hi[:, 0] = -np.inf, np.inf
    lo[0, 1], hi[0, 1] = 1e308, 1.7e308  # overflowing products and sums
    lo[2, 2], hi[2, 2] = 1e-310, 2e-310  # subnormal
    lo_, hi_ = _check(lo, hi)
    _check(lo, hi, rng.uniform(0, 5, n))
    assert (lo_ == 0).any() and np.isinf(hi_).any()


def test_broadcast_shapes_give_the_numpy_floats():
    rng = np.random.default_rng(10)
    lo, hi = _boxes(rng, 90, 0.5)
    lo, hi = lo.reshape(4, 6, 15, 3), hi.reshape(4, 6, 15, 3)
    V = [_vec(lo[j], hi[j]) for j in range(4)]
    V[0] = _vec(lo[0, :1], hi[0, :1])  # one box of P0 for every row
    got = segment_gaps(*V, skip_upper=np.full(15, 3.0))
    ref = segment_segment_gap(B, *V, skip_upper=np.full(15, 3.0))
    assert got[0].shape == (6, 15)
    assert _same(got[0], ref[0]) and _same(got[1], ref[1])


def test_the_pairs_gaps_take_the_numpy_code_where_the_build_has_none(monkeypatch):
    """leg_gaps._segment_gaps: the compiled floats over the numpy backend, the numpy code's
    where the kernel has no such function (the same floats either way)."""
    from critera.builtin import leg_gaps

    rng = np.random.default_rng(11)
    lo, hi = _boxes(rng, 300, 0.5)
    V = [_vec(lo[j], hi[j]) for j in range(4)]
    skip = np.full(300, 4.0)
    with_kernel = leg_gaps._segment_gaps(B, *V, skip)
    monkeypatch.setattr(leg_gaps, "compiled_segment_gaps", lambda *a: None)
    without = leg_gaps._segment_gaps(B, *V, skip)
    assert all(_same(a, b) for a, b in zip(with_kernel, without))
