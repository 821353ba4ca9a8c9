"""Tests of the rigorous batched interval determinant enclosures
(critera.intervals.determinant).

Containment is checked against exact references (rational Gaussian
elimination of sampled matrices); numpy determinants are used as many cheap
samples, with an allowance for numpy's own rounding error (stated where used);
helpers in tests/interval_matrices.py.
"""

from __future__ import annotations

import numpy as np
import pytest
from interval_matrices import (
    U,
    boxes,
    inside,
    mp_det,
    random_matrices,
    sample_in_box,
    semi_jacobian,
)

from critera.intervals.determinant import det_enclosure, hadamard_bound

# ----------------------------------------------------------------------------
# determinants
# ----------------------------------------------------------------------------

@pytest.mark.parametrize("cond,rel", [(10.0, 0.0), (10.0, 1e-10), (10.0, 1e-4), (10.0, 0.05),
                                      (1e6, 1e-12), (1e6, 1e-7), (1e12, 0.0)])
def test_det_contains_exact_determinants(cond, rel):
    rng = np.random.default_rng(int(np.log10(cond)) * 100 + int(-np.log10(rel + 1e-300)) % 97)
    n = 60
    A = random_matrices(rng, n, cond=cond, scale=7.0)
    A_lo, A_hi = boxes(A, rel)
    lo, hi = det_enclosure(A_lo, A_hi)
    assert lo.shape == (n,) and np.all(lo <= hi)
    As = sample_in_box(rng, A_lo, A_hi, 3)
    for s in range(3):
        for j in range(0, n, 6):
            d = mp_det(As[s, j])
            assert inside(lo[j], d, hi[j])
    # numpy determinants of many samples (allowance: numpy's error)
    As = sample_in_box(rng, A_lo, A_hi, 20)
    d = np.linalg.det(As)
    tol = 64 * U * cond * np.abs(d) + 1e-300
    assert np.all((d >= lo - tol) & (d <= hi + tol))


def test_det_point_matrix_is_nearly_exact_and_signed():
    rng = np.random.default_rng(11)
    A = random_matrices(rng, 200, cond=100.0, scale=30.0)
    lo, hi = det_enclosure(A, A)
    d = np.linalg.det(A)
    assert np.all(hi - lo <= 1e-11 * np.abs(d))
    assert np.all(np.sign(lo) == np.sign(d)) and np.all(np.sign(hi) == np.sign(d))


def test_det_shrinks_with_box_and_certifies_sign():
    rng = np.random.default_rng(12)
    A = random_matrices(rng, 100, cond=20.0, scale=10.0)
    d = np.linalg.det(A)
    widths = []
    for rel in (1e-2, 1e-4, 1e-6, 1e-8, 1e-10):
        lo, hi = det_enclosure(*boxes(A, rel))
        assert np.all((lo <= d) & (d <= hi))
        widths.append(hi - lo)
        if rel <= 1e-4:                   # |det| far from 0 relative to the box
            assert np.all((lo > 0) == (d > 0)) and np.all((hi < 0) == (d < 0))
            assert np.all((lo > 0) | (hi < 0))
    widths = np.array(widths)
    assert np.all(widths[1:] < widths[:-1])
    # linear shrinking: width / rel roughly constant once the box is thin
    ratio = widths[2:] / np.array([1e-6, 1e-8, 1e-10])[:, None]
    assert np.all(ratio.max(axis=0) <= 1.5 * ratio.min(axis=0))
    # and close to the first-order width 2 sum |adj A| rad A
    Ar = 0.5 * np.subtract(*boxes(A, 1e-8)[::-1])
    first = 2 * np.abs(d) * np.sum(np.abs(np.swapaxes(np.linalg.inv(A), -1, -2)) * Ar, axis=(-2, -1))
    assert np.all(widths[3] <= 8.0 * first)


def test_det_singular_and_near_singular_never_claims_sign():
    rng = np.random.default_rng(13)
    A = random_matrices(rng, 30, cond=10.0)
    A[:10, 5] = A[:10, 4] * 0.5 + A[:10, 3]      # rank 5, exactly? (float) nearly
    A[10:20] = np.ones((6, 6))                    # rank one, exactly
    A[20:30, :, 0] = 0.0                          # zero column, exactly singular
    for rel in (0.0, 1e-12, 1e-6, 1e-2):
        A_lo, A_hi = boxes(A, rel)
        lo, hi = det_enclosure(A_lo, A_hi)
        assert np.all(lo <= hi)
        for j in range(0, 30, 3):
            for s in range(2):
                As = sample_in_box(rng, A_lo[j], A_hi[j], 1)[0]
                assert inside(lo[j], mp_det(As), hi[j])
        assert np.all((lo[10:] <= 0.0) & (hi[10:] >= 0.0))   # exactly singular centres
    # boxes around singular matrices give enclosures that shrink with the box
    w = [np.max(np.subtract(*det_enclosure(*boxes(A[10:], rel))[::-1])) for rel in (1e-4, 1e-8)]
    assert w[1] < 1e-3 * w[0]


def test_det_wide_boxes_stay_rigorous():
    rng = np.random.default_rng(14)
    A = rng.standard_normal((40, 6, 6))
    A_lo, A_hi = A - 0.5, A + 0.5
    lo, hi = det_enclosure(A_lo, A_hi)
    H = hadamard_bound(A_lo, A_hi)
    assert np.all((-H <= lo) & (hi <= H))
    As = sample_in_box(rng, A_lo, A_hi, 50)
    d = np.linalg.det(As)
    assert np.all((d >= lo - 1e-12 * np.abs(d)) & (d <= hi + 1e-12 * np.abs(d)))
    for j in range(0, 40, 8):
        assert inside(lo[j], mp_det(As[0, j]), hi[j])
    # infinite / NaN entries: the whole line, no NaN
    B_lo = A_lo[:2].copy()
    B_lo[0, 1, 1] = -np.inf
    B_hi = A_hi[:2].copy()
    B_hi[1, 0, 0] = np.nan
    lo, hi = det_enclosure(B_lo, B_hi)
    assert not np.any(np.isnan(lo)) and not np.any(np.isnan(hi))
    assert np.all(lo == -np.inf) and np.all(hi == np.inf)


def test_det_spec_robot_matches_mpmath():
    C = np.array([0.0, 0.0, 56.0])
    for phi in (0.0, 0.3, -0.7):
        M, _ = semi_jacobian(C, 0.0, np.radians(5.0), phi)
        lo, hi = det_enclosure(M, M)
        d = mp_det(M)
        assert inside(lo, d, hi)
        assert float(hi - lo) <= 1e-12 * abs(float(d))
