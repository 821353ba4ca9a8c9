"""The determinant enclosures through the compiled kernel (critera.kernel.det, det.h)
against the numpy code of critera.intervals.determinant (the reference): the same floats
on random, thin, wide, singular, zero-width boxes and boxes with infinities, nan,
subnormals and huge entries; the determinants of sampled matrices inside; the shapes the
kernel does not take left to numpy.  Skipped where the kernel is not built."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import agrees_or_skip
from interval_matrices import boxes, inside, mp_det, random_matrices, sample_in_box

from critera import kernel
from critera.intervals import determinant

_bounds = pytest.importorskip("critera.kernel._bounds", reason="the compiled kernel is not built")

MAX = np.finfo(float).max
SPECIAL = np.array([0.0, -0.0, 5e-324, -5e-324, 2.0**-1022, 1e-310, 1.0, -1.0, 1e300, -1e300,
                    MAX, -MAX, np.inf, -np.inf, np.nan, 1e154, 3.0])


@pytest.fixture
def compiled(monkeypatch):
    import critera.kinematics  # noqa: F401  (installs the hooks)

    if not all(hasattr(_bounds, f) for f in ("det_tail", "det_preconditioners",
                                              "det_products", "det_enclosure")):
        pytest.skip("this build of the kernel has not the determinant's functions")
    monkeypatch.setenv(kernel.ENV, "compiled")
    kernel.reset()
    yield monkeypatch
    kernel.reset()


def _numpy(monkeypatch, fn, *args):
    """``fn(*args)`` on the numpy path (every hook of critera.intervals off)."""
    with monkeypatch.context() as m:
        m.setenv(kernel.ENV, "numpy")
        kernel.reset()
        with np.errstate(all="ignore"):
            out = fn(*args)
    kernel.reset()
    return out


def _same_floats(x, y):
    x, y = np.asarray(x), np.asarray(y)
    return (x.shape == y.shape and np.array_equal(x, y, equal_nan=True)
            and np.array_equal(np.signbit(x), np.signbit(y)))


def _boxes(rng, n, m=6):
    """Interval matrices (n, m, m) of every kind: thin and wide boxes around regular and
    ill-conditioned matrices, singular centres, point matrices, zero rows, and entries
    among SPECIAL (infinities, nan, subnormals, huge)."""
    A = random_matrices(rng, n, m, cond=10.0 ** rng.integers(0, 13), scale=10.0)
    rel = 10.0 ** rng.integers(-16, 0, (n, 1, 1)) * (rng.random((n, 1, 1)) < 0.9)
    lo, hi = boxes(A, rel)
    k = n // 8
    if m > 1:
        lo[:k, :, -1] = lo[:k, :, -2]  # singular centres (two equal columns)
        hi[:k, :, -1] = hi[:k, :, -2]
    lo[k:2 * k, m // 2], hi[k:2 * k, m // 2] = 0.0, 0.0  # a zero row
    lo[2 * k:3 * k], hi[2 * k:3 * k] = A[2 * k:3 * k], A[2 * k:3 * k]  # point matrices
    pick = rng.random((n, m, m)) < np.where(np.arange(n) >= n - k, 0.15, 0.0)[:, None, None]
    a = np.where(pick, rng.choice(SPECIAL, (n, m, m)), lo)
    b = np.where(pick, rng.choice(SPECIAL, (n, m, m)), hi)
    with np.errstate(invalid="ignore"):
        lo, hi = np.fmin(a, b), np.fmax(a, b)
    lo[-1, 0, 0] = np.nan  # nan in one bound only
    return lo, hi


@pytest.mark.parametrize("seed, m", [(1, 6), (2, 6), (3, 6), (4, 3), (5, 1), (6, 8)])
def test_det_enclosure_is_the_numpy_codes(compiled, seed, m):
    rng = np.random.default_rng(seed)
    lo, hi = _boxes(rng, 400, m)
    got = determinant.det_enclosure(lo, hi)
    want = _numpy(compiled, determinant.det_enclosure, lo, hi)
    assert _same_floats(got[0], want[0]) and _same_floats(got[1], want[1])
    assert not np.any(np.isnan(got[0]) | np.isnan(got[1]))


@pytest.mark.parametrize("pivot", [False, True])
def test_elimination_and_hadamard_are_the_numpy_codes(compiled, pivot):
    from critera.kernel.det import hadamard, ige_det

    rng = np.random.default_rng(7 + pivot)
    lo, hi = _boxes(rng, 300)
    got = ige_det(lo, hi, pivot)
    want = _numpy(compiled, determinant._ige_det, lo, hi, pivot)
    assert all(_same_floats(g, w) for g, w in zip(got, want))
    assert 0 < np.count_nonzero(want[2]) < 300  # both kinds of stop met
    assert _same_floats(hadamard(lo, hi), _numpy(compiled, determinant.hadamard_bound, lo, hi))


def test_the_hook_is_installed_and_follows_the_path(compiled):
    from critera.kernel.det import enclosure_tail

    assert determinant.compiled_tail is enclosure_tail
    A = np.eye(6)[None]
    assert enclosure_tail(A, A, A, A, np.ones(1), np.ones((1, 6)), np.ones(1, bool)) is not None
    compiled.setenv(kernel.ENV, "numpy")
    kernel.reset()
    assert enclosure_tail(A, A, A, A, np.ones(1), np.ones((1, 6)), np.ones(1, bool)) is None


def test_what_the_kernel_does_not_take_runs_on_numpy(compiled):
    from critera.kernel.det import MAXM, hadamard, ige_det

    rng = np.random.default_rng(9)
    A = random_matrices(rng, 5, MAXM + 1)
    lo, hi = A - 1e-9, A + 1e-9
    assert ige_det(lo, hi, True) is None and hadamard(lo, hi) is None
    assert hadamard(lo[:, :, :MAXM], hi[:, :, :MAXM]) is None  # not square
    got = determinant.det_enclosure(lo, hi)
    d = np.linalg.det(A)
    assert np.all((got[0] <= d) & (d <= got[1]))
    # batches of any leading shape, and an empty one
    lo4, hi4 = _boxes(rng, 24)
    got = determinant.det_enclosure(lo4.reshape(2, 3, 4, 6, 6), hi4.reshape(2, 3, 4, 6, 6))
    want = _numpy(compiled, determinant.det_enclosure, lo4, hi4)
    assert got[0].shape == (2, 3, 4)
    assert _same_floats(got[0].reshape(-1), want[0]) and _same_floats(got[1].reshape(-1), want[1])
    empty = determinant.det_enclosure(np.zeros((0, 6, 6)), np.zeros((0, 6, 6)))
    assert empty[0].shape == (0,)


@pytest.mark.parametrize("cond, rel", [(10.0, 1e-10), (1e6, 1e-6), (10.0, 0.05), (1e12, 0.0)])
def test_sampled_determinants_are_inside(compiled, cond, rel):
    rng = np.random.default_rng(int(np.log10(cond)) + 31)
    A = random_matrices(rng, 60, cond=cond, scale=7.0)
    A[:6, :, 5] = A[:6, :, 4]  # exactly singular centres
    A_lo, A_hi = boxes(A, rel)
    lo, hi = determinant.det_enclosure(A_lo, A_hi)
    As = sample_in_box(rng, A_lo, A_hi, 2)
    for j in range(0, 60, 5):
        assert inside(lo[j], mp_det(As[0, j]), hi[j])
    As = sample_in_box(rng, A_lo, A_hi, 20)
    d = np.linalg.det(As)
    tol = 64 * 2.0**-53 * cond * np.abs(d) + 1e-300
    assert np.all((d >= lo - tol) & (d <= hi + tol))


def test_special_boxes(compiled):
    """Non-finite and nan entries give the whole line (no nan), zero-width singular
    matrices an enclosure of 0, the identity a thin one of 1."""
    A = np.tile(np.eye(6), (5, 1, 1))
    lo, hi = A.copy(), A.copy()
    lo[0, 1, 1] = -np.inf
    hi[1, 0, 0] = np.nan
    lo[2], hi[2] = 1.0, 1.0  # rank one
    lo[3, 4], hi[3, 4] = 0.0, 0.0  # a zero row
    got = determinant.det_enclosure(lo, hi)
    want = _numpy(compiled, determinant.det_enclosure, lo, hi)
    assert _same_floats(got[0], want[0]) and _same_floats(got[1], want[1])
    assert np.all(got[0][:2] == -np.inf) and np.all(got[1][:2] == np.inf)
    assert np.all((got[0][2:4] <= 0.0) & (got[1][2:4] >= 0.0))
    assert got[0][4] <= 1.0 <= got[1][4] and got[1][4] - got[0][4] < 1e-13


def _reference_preconditioners(lo, hi):
    perm, *rest = determinant._triangular_preconditioners(lo, hi)
    rows = np.arange(lo.shape[0])[:, None]
    return [lo[rows, perm], hi[rows, perm]] + rest


@pytest.mark.parametrize("seed", [11, 12])
def test_the_preconditioners_are_the_numpy_codes(compiled, seed):
    """The point preconditioners and the permuted boxes: the numpy code's values (the
    signs of zero entries aside, which reach no bound), also on overflowing, singular and
    special-valued boxes; the check the kernel makes once agrees here."""
    from critera.kernel import det

    rng = np.random.default_rng(seed)
    lo, hi = _boxes(rng, 400)
    lo[:20] *= 1e300  # elimination overflowing
    hi[:20] *= 1e300
    lo[20:40] *= 1e-310  # subnormal pivots: XU not finite
    hi[20:40] *= 1e-310
    got = det.preconditioners(lo, hi)
    agrees_or_skip(det._agrees[6], "det's point preconditioners")
    assert got is not None
    want = _numpy(compiled, _reference_preconditioners, lo, hi)
    for g, w in zip(got, want):
        assert g.shape == np.shape(w) and np.array_equal(g, w, equal_nan=True)
    assert 0 < np.count_nonzero(~got[-1]) < 400  # both kinds of preconditioner met


def test_without_the_agreement_numpy_preconditions(compiled):
    """Where the check finds this numpy computing otherwise, the numpy code runs (the
    same enclosures: the check decides nothing else)."""
    from critera.kernel import det

    rng = np.random.default_rng(13)
    lo, hi = _boxes(rng, 50)
    with_kernel = determinant.det_enclosure(lo, hi)
    compiled.setattr(det, "_agrees", {6: False})
    assert det.preconditioners(lo, hi) is None
    got = determinant.det_enclosure(lo, hi)
    assert all(_same_floats(g, w) for g, w in zip(got, with_kernel))


@pytest.mark.parametrize("hw", [1, 0])
def test_the_products_are_the_numpy_codes(compiled, hw):
    """det_enclosure's two rigorous products through the kernel (the processor's fma, and
    libm's): numpy's floats (BLAS's sums), on boxes with special values and on the
    preconditioners of boxes of every kind."""
    from critera.intervals.matrix_products import matmul_interval_point, matmul_point_interval
    from critera.kernel import det

    agrees_or_skip(det._check_products(_bounds.det_products, 6), "det's products")
    rng = np.random.default_rng(14 + hw)
    lo, hi = _boxes(rng, 300)
    PA_lo, PA_hi, _, XL, XU, _, _ = det.preconditioners(lo, hi)
    XL = np.where(rng.random(XL.shape) < 0.02, rng.choice(SPECIAL, XL.shape), XL)
    got = np.empty(lo.shape), np.empty(lo.shape)
    _bounds.det_products(300, 6, XL, XU, PA_lo, PA_hi, det._constants(6), *got, hw)
    want = _numpy(compiled, lambda: matmul_interval_point(
        *matmul_point_interval(XL, PA_lo, PA_hi), XU))
    assert all(np.array_equal(g, w, equal_nan=True) for g, w in zip(got, want))


def test_the_pieces_without_the_one_pass(compiled):
    """Where the products are left to numpy (the check failed), the kernel's
    preconditioners and elimination still give the numpy path's floats."""
    from critera.kernel import det

    rng = np.random.default_rng(16)
    lo, hi = _boxes(rng, 300)
    one_pass = determinant.det_enclosure(lo, hi)
    agrees_or_skip(det._check(_bounds.det_preconditioners, 6), "det's point preconditioners")
    compiled.setattr(det, "_products_agree", {6: False})
    assert det.enclosure(lo, hi) is None and det.preconditioners(lo, hi) is not None
    pieces = determinant.det_enclosure(lo, hi)
    want = _numpy(compiled, determinant.det_enclosure, lo, hi)
    assert all(_same_floats(g, w) for g, w in zip(one_pass, want))
    assert all(_same_floats(g, w) for g, w in zip(pieces, want))


@pytest.mark.parametrize("m", [1, 2, 3, 5, 7, 8])
def test_each_size_is_checked_on_its_own(compiled, m):
    """The one-time checks are made per size of matrix (BLAS and einsum may sum each size
    otherwise): a size checked gives the numpy path's floats, in one pass or in pieces."""
    from critera.kernel import det

    rng = np.random.default_rng(40 + m)
    lo, hi = _boxes(rng, 120, m)
    got = determinant.det_enclosure(lo, hi)
    assert det._agrees.get(m) is not None and det._products_agree.get(m) is not None
    want = _numpy(compiled, determinant.det_enclosure, lo, hi)
    assert all(_same_floats(g, w) for g, w in zip(got, want))
    agrees_or_skip(det._check(_bounds.det_preconditioners, m), f"det's {m}x{m} preconditioners")
    agrees_or_skip(det._check_products(_bounds.det_products, m), f"det's {m}x{m} products")
