"""Tests of the rigorous batched interval matrix and vector products
(critera.intervals.matrix_products).

Containment is checked against exact references (``fractions.Fraction``
products of sampled matrices of the boxes); helpers in tests/interval_matrices.py.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from interval_matrices import boxes, frac_matmul, inside, sample_in_box

from critera.intervals.matrix_products import (
    matmul_interval_interval,
    matmul_interval_point,
    matmul_point_interval,
    matvec_interval_point,
    matvec_point_interval,
)

# ----------------------------------------------------------------------------
# products
# ----------------------------------------------------------------------------

def test_matmul_cancellation_needs_rounding_term():
    # fl(Y A) = 0 while the exact product is 1: the gamma term must cover it.
    Y = np.array([[[1e16, 1.0, -1e16]]])
    A = np.ones((1, 3, 1))
    lo, hi = matmul_point_interval(Y, A, A)
    assert lo[0, 0, 0] <= 1.0 <= hi[0, 0, 0]
    lo, hi = matmul_interval_point(Y, Y, A)
    assert lo[0, 0, 0] <= 1.0 <= hi[0, 0, 0]
    lo, hi = matmul_interval_interval(Y, Y, A, A)
    assert lo[0, 0, 0] <= 1.0 <= hi[0, 0, 0]


finite_floats = st.floats(min_value=-1e100, max_value=1e100,
                          allow_nan=False, allow_infinity=False,
                          allow_subnormal=True)


@settings(max_examples=60, deadline=None)
@given(Y=hnp.arrays(np.float64, (2, 3), elements=finite_floats),
       A=hnp.arrays(np.float64, (3, 2), elements=finite_floats),
       R=hnp.arrays(np.float64, (3, 2),
                    elements=st.floats(0, 1e50, allow_nan=False, allow_subnormal=True)),
       t=st.floats(0.0, 1.0))
def test_matmul_point_interval_exact_containment(Y, A, R, t):
    lo_in = A - R
    hi_in = A + R
    # a point of the (rounded) box, exactly
    P = lo_in + t * (hi_in - lo_in)
    P = np.clip(P, lo_in, hi_in)
    lo, hi = matmul_point_interval(Y[None], lo_in[None], hi_in[None])
    exact = frac_matmul(Y, P)
    for i in range(2):
        for j in range(2):
            assert inside(lo[0, i, j], exact[i][j], hi[0, i, j])
    # interval x interval with a point left factor
    lo2, hi2 = matmul_interval_interval(Y[None], Y[None], lo_in[None], hi_in[None])
    for i in range(2):
        for j in range(2):
            assert inside(lo2[0, i, j], exact[i][j], hi2[0, i, j])


def test_products_random_batches_contain_samples():
    rng = np.random.default_rng(1)
    n = 40
    Y = rng.standard_normal((n, 6, 6)) * 10.0 ** rng.integers(-3, 4, (n, 1, 1))
    A = rng.standard_normal((n, 6, 6))
    A_lo, A_hi = boxes(A, 1e-3)
    B = rng.standard_normal((n, 6, 6))
    B_lo, B_hi = boxes(B, 1e-2)
    lo1, hi1 = matmul_point_interval(Y, A_lo, A_hi)
    lo2, hi2 = matmul_interval_point(A_lo, A_hi, Y)
    lo3, hi3 = matmul_interval_interval(A_lo, A_hi, B_lo, B_hi)
    x = rng.standard_normal((n, 6))
    lo4, hi4 = matvec_point_interval(Y, A_lo[:, :, 0], A_hi[:, :, 0])
    lo5, hi5 = matvec_interval_point(A_lo, A_hi, x)
    for s in range(3):
        As = sample_in_box(rng, A_lo, A_hi, 1)[0]
        Bs = sample_in_box(rng, B_lo, B_hi, 1)[0]
        for k in range(0, n, 8):
            e1 = frac_matmul(Y[k], As[k])
            e2 = frac_matmul(As[k], Y[k])
            e3 = frac_matmul(As[k], Bs[k])
            e4 = frac_matmul(Y[k], As[k][:, :1])
            e5 = frac_matmul(As[k], x[k][:, None])
            for i in range(6):
                assert inside(lo4[k, i], e4[i][0], hi4[k, i])
                assert inside(lo5[k, i], e5[i][0], hi5[k, i])
                for j in range(6):
                    assert inside(lo1[k, i, j], e1[i][j], hi1[k, i, j])
                    assert inside(lo2[k, i, j], e2[i][j], hi2[k, i, j])
                    assert inside(lo3[k, i, j], e3[i][j], hi3[k, i, j])


def test_products_nan_free_on_infinite_input():
    A_lo = np.full((2, 3, 3), -np.inf)
    A_hi = np.full((2, 3, 3), np.inf)
    lo, hi = matmul_point_interval(np.ones((2, 3, 3)), A_lo, A_hi)
    assert not np.any(np.isnan(lo)) and not np.any(np.isnan(hi))
    assert np.all(lo == -np.inf) and np.all(hi == np.inf)
