"""The compiled segments' gaps (critera/kernel/segment_gaps.h) give the floats of
:func:`critera.kinematics.segment_gaps.segment_segment_gap` and
:func:`~critera.kinematics.segment_gaps.segment_cylinder_gap` over the numpy backend, bit
for bit: random segments and cylinders in boxes, parallel, crossing, touching, point and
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


def _check_cylinder(lo, hi, radius, start, stop, skip=None):
    """lo, hi (4, ..., 3): the boxes of P0, P1, C and W."""
    from critera.kernel.legs import cylinder_gaps
    from critera.kinematics.segment_gaps import segment_cylinder_gap

    V = [_vec(lo[j], hi[j]) for j in range(4)]
    got = cylinder_gaps(*V, radius, start, stop, skip_upper=skip)
    with np.errstate(all="ignore"):
        ref = segment_cylinder_gap(B, *V, radius, start, stop, skip_upper=skip)
    assert _same(got[0], ref[0]) and _same(got[1], ref[1])
    return ref


def _cylinder_boxes(rng, n, width, axis_width):
    lo, hi = _boxes(rng, n, width)
    w = rng.normal(size=(n, 3))
    w /= np.linalg.norm(w, axis=-1, keepdims=True)
    e = rng.uniform(0, axis_width, size=(n, 3))
    lo[3], hi[3] = w - e, w + e
    return lo, hi


def test_random_cylinders_give_the_numpy_floats():
    rng = np.random.default_rng(12)
    for width, axis_width in ((0.0, 0.0), (1e-9, 1e-12), (0.01, 1e-4), (1.0, 0.05), (10.0, 0.5)):
        for radius, start, stop in ((3.0, -5.0, 5.0), (0.0, 0.0, 0.0), (8.0, 0.0, 30.0)):
            lo, hi = _cylinder_boxes(rng, 800, width, axis_width)
            lo_, hi_ = _check_cylinder(lo, hi, radius, start, stop)
            assert (lo_ <= hi_).all()
            _check_cylinder(lo, hi, radius, start, stop, rng.uniform(0, 10, 800))


def test_degenerate_cylinders_give_the_numpy_floats():
    rng = np.random.default_rng(13)
    n = 500
    lo, hi = _cylinder_boxes(rng, n, 0.05, 1e-3)
    m = 0.5 * lo + 0.5 * hi
    # the segment along the axis, through it, touching the side, a point segment
    lo[1, :100], hi[1, :100] = lo[0, :100] + 4 * m[3, :100], hi[0, :100] + 4 * m[3, :100]
    lo[2, :50], hi[2, :50] = lo[0, :50], hi[0, :50]
    lo[1, 100:200], hi[1, 100:200] = lo[0, 100:200], hi[0, 100:200]
    lo[2, 200:300], hi[2, 200:300] = m[0, 200:300], m[0, 200:300]  # an end on the axis
    # the axis's box holding zero, NaN, infinite and signed-zero bounds
    lo[3, 300:350], hi[3, 300:350] = -1.0, 1.0
    lo[:, 350:400], hi[:, 350:400] = -0.0, 0.0
    lo[3, 350:400, 2], hi[3, 350:400, 2] = 1.0, 1.0
    lo[0, 400:420, 1], hi[0, 400:420, 1] = np.nan, np.nan
    hi[1, 420:440, 0] = np.inf
    lo[2, 440:460, 2] = -np.inf
    lo[3, 460:480, 0], hi[3, 460:480, 0] = np.nan, np.nan
    lo[:, 480:500], hi[:, 480:500] = -np.inf, np.inf
    for radius, start, stop in ((3.0, -5.0, 5.0), (0.5, 0.0, 0.0)):
        _check_cylinder(lo, hi, radius, start, stop)
        _check_cylinder(lo, hi, radius, start, stop, np.full(n, 1.0))
    # broadcast: one cylinder for every row, as keepout_gaps passes a fixed one
    V = [_vec(lo[j], hi[j]) for j in range(2)]
    lo2, hi2 = lo[:2].reshape(2, 50, 10, 3), hi[:2].reshape(2, 50, 10, 3)
    V = [_vec(lo2[j], hi2[j]) for j in range(2)]
    V += [_vec(lo[j, :1][None], hi[j, :1][None]) for j in (2, 3)]
    from critera.kernel.legs import cylinder_gaps
    from critera.kinematics.segment_gaps import segment_cylinder_gap
    got = cylinder_gaps(*V, 3.0, -5.0, 5.0, skip_upper=np.full(10, 2.0))
    with np.errstate(all="ignore"):
        ref = segment_cylinder_gap(B, *V, 3.0, -5.0, 5.0, skip_upper=np.full(10, 2.0))
    assert got[0].shape == (50, 10) and _same(got[0], ref[0]) and _same(got[1], ref[1])


def test_the_cylinders_gaps_take_the_numpy_code_where_the_build_has_none(monkeypatch):
    from types import SimpleNamespace

    from critera.builtin import leg_gaps

    rng = np.random.default_rng(14)
    lo, hi = _cylinder_boxes(rng, 300, 0.5, 0.01)
    V = [_vec(lo[j], hi[j]) for j in range(4)]
    ko = SimpleNamespace(radius=3.0, start=-5.0, stop=5.0)
    skip = np.full(300, 2.0)
    with_kernel = leg_gaps._cylinder_gaps(B, *V, ko, skip)
    monkeypatch.setattr(leg_gaps, "compiled_cylinder_gaps", lambda *a: None)
    without = leg_gaps._cylinder_gaps(B, *V, ko, skip)
    assert all(_same(a, b) for a, b in zip(with_kernel, without))


def test_the_wrappers_refuse_arrays_that_do_not_fit():
    """Wrong sizes, a negative count or a dtype other than float64 raise (and leave the
    buffers released: the arrays can be resized afterwards), never read out of bounds."""
    k = kernel()
    X, skip, out = np.zeros(24 * 2), np.zeros(2), np.zeros(4)
    k.segment_gaps(2, X, skip, out)  # the sizes that fit
    for args in [(3, X, skip, out), (-1, X, skip, out), (2, X, skip, np.zeros(3)),
                 (2, X[:-1].copy(), skip, out)]:
        with pytest.raises(ValueError, match="sizes do not fit"):
            k.segment_gaps(*args)
    with pytest.raises(TypeError, match="float64"):
        k.segment_gaps(2, X.astype(np.float32), skip, out)
    with pytest.raises(ValueError, match="sizes do not fit"):
        k.cylinder_gaps(3, X, 1.0, 0.0, 1.0, skip, out)
    for a in (X, skip, out):
        a.resize(a.size + 1, refcheck=False)  # fails while a buffer is still held
