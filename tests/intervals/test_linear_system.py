"""Tests of the rigorous batched interval linear systems (critera.intervals.linear_system).

Containment is checked against exact references (``fractions.Fraction`` for
small solutions, mpmath at 50 digits for 6x6 solutions); numpy solutions are
used as many cheap samples, with an allowance for numpy's own rounding error
(stated where used); helpers in tests/interval_matrices.py.
"""

from __future__ import annotations

import mpmath
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from interval_matrices import (
    U,
    boxes,
    frac_solve,
    inside,
    mp_solve,
    random_matrices,
    sample_in_box,
    semi_jacobian,
    vec_boxes,
)

from critera.intervals import linear_system as linear_system_module
from critera.intervals.determinant import det_enclosure
from critera.intervals.linear_system import PreconditionedSystem, solve_interval_system

# ----------------------------------------------------------------------------
# linear systems
# ----------------------------------------------------------------------------

def _check_numpy_samples(rng, A_lo, A_hi, b_lo, b_hi, x_lo, x_hi, ok, cond, k=20):
    """Sampled systems solved by numpy must lie in the enclosure, up to
    numpy's own error (allowance 64 u cond |x|, a generous multiple of the
    backward-stable LU error bound for 6x6)."""
    As = sample_in_box(rng, A_lo, A_hi, k)
    bs = sample_in_box(rng, b_lo, b_hi, k)
    xs = np.linalg.solve(As, bs[..., None])[..., 0]
    tol = 64 * U * cond * np.max(np.abs(xs), axis=-1, keepdims=True)
    good = ok[None, :, None]
    assert np.all(~good | ((xs >= x_lo - tol) & (xs <= x_hi + tol)))


@pytest.mark.parametrize("rel", [0.0, 1e-14, 1e-10, 1e-6, 1e-3, 3e-2])
def test_solve_well_conditioned_contains_samples(rel):
    rng = np.random.default_rng(int(rel * 1e15) % 1000 + 7)
    n = 150
    A = random_matrices(rng, n, cond=10.0, scale=50.0)
    b = rng.standard_normal((n, 6)) * 100.0
    A_lo, A_hi = boxes(A, rel)
    b_lo, b_hi = vec_boxes(b, rel)
    x_lo, x_hi, ok = solve_interval_system(A_lo, A_hi, b_lo, b_hi)
    assert ok.shape == (n,) and x_lo.shape == (n, 6)
    if rel <= 1e-3:
        assert ok.all()
    assert ok.any()
    _check_numpy_samples(rng, A_lo, A_hi, b_lo, b_hi, x_lo, x_hi, ok, cond=10.0)
    # exact references (mpmath, 50 digits) for a few systems: no tolerance
    As = sample_in_box(rng, A_lo, A_hi, 2)
    bs = sample_in_box(rng, b_lo, b_hi, 2)
    for s in range(2):
        for j in range(0, n, 15):
            if not ok[j]:
                continue
            x = mp_solve(As[s, j], bs[s, j])
            assert all(inside(x_lo[j, i], x[i], x_hi[j, i]) for i in range(6))


@pytest.mark.parametrize("cond,rel", [(1e4, 1e-9), (1e6, 1e-12), (1e9, 1e-15), (1e11, 0.0)])
def test_solve_ill_conditioned_contains_exact(cond, rel):
    rng = np.random.default_rng(int(np.log10(cond)))
    n = 60
    A = random_matrices(rng, n, cond=cond, scale=10.0)
    b = rng.standard_normal((n, 6))
    A_lo, A_hi = boxes(A, rel)
    b_lo, b_hi = vec_boxes(b, rel)
    x_lo, x_hi, ok = solve_interval_system(A_lo, A_hi, b_lo, b_hi)
    assert ok.mean() > 0.9          # cond * (rel + u) well below 1
    As = sample_in_box(rng, A_lo, A_hi, 2)
    bs = sample_in_box(rng, b_lo, b_hi, 2)
    for s in range(2):
        for j in range(0, n, 6):
            if ok[j]:
                x = mp_solve(As[s, j], bs[s, j])
                assert all(inside(x_lo[j, i], x[i], x_hi[j, i]) for i in range(6))


def test_solve_thin_boxes_are_tight():
    """Width <= 1.3 x the width of the solution hull (first-order extreme
    vertices, computed per component) + rounding allowance."""
    rng = np.random.default_rng(3)
    n = 100
    for cond in (10.0, 1e3):
        A = random_matrices(rng, n, cond=cond, scale=20.0)
        b = rng.standard_normal((n, 6)) * 10.0
        A_lo, A_hi = boxes(A, 1e-8)
        b_lo, b_hi = vec_boxes(b, 1e-8)
        x_lo, x_hi, ok = solve_interval_system(A_lo, A_hi, b_lo, b_hi)
        assert ok.all()
        Ac = 0.5 * (A_lo + A_hi)
        Ar = 0.5 * (A_hi - A_lo)
        bc = 0.5 * (b_lo + b_hi)
        br = 0.5 * (b_hi - b_lo)
        Y = np.linalg.inv(Ac)
        xc = np.linalg.solve(Ac, bc[..., None])[..., 0]
        hull_w = np.zeros((n, 6))
        for i in range(6):
            sY = np.sign(Y[:, i, :])                          # (n, m)
            sA = -sY[:, :, None] * np.sign(xc)[:, None, :]    # dA_jk sign
            vals = []
            for sgn in (1.0, -1.0):
                Av = Ac + sgn * sA * Ar
                bv = bc + sgn * sY * br
                vals.append(np.linalg.solve(Av, bv[..., None])[..., 0][:, i])
            hull_w[:, i] = np.abs(vals[0] - vals[1])
        width = x_hi - x_lo
        allowance = 200 * U * cond * np.max(np.abs(xc), axis=-1, keepdims=True)
        assert np.all(width <= 1.3 * hull_w + allowance)
        # and the enclosure contains the extreme vertices' solutions
        assert np.all(width >= hull_w * (1 - 1e-6))


def test_solve_point_system_is_nearly_exact():
    rng = np.random.default_rng(4)
    A = random_matrices(rng, 50, cond=100.0)
    b = rng.standard_normal((50, 6))
    x_lo, x_hi, ok = solve_interval_system(A, A, b, b)
    assert ok.all()
    x = np.linalg.solve(A, b[..., None])[..., 0]
    assert np.all(x_hi - x_lo <= 1e-12 * np.max(np.abs(x), axis=-1, keepdims=True))
    for j in range(0, 50, 10):
        xm = mp_solve(A[j], b[j])
        assert all(inside(x_lo[j, i], xm[i], x_hi[j, i]) for i in range(6))


def test_solve_singular_midpoints_not_ok_no_crash():
    rng = np.random.default_rng(5)
    A = random_matrices(rng, 6, cond=10.0)
    A[1, 5] = A[1, 4]                    # exactly singular midpoint (two equal rows)
    A[3] = np.ones((6, 6))               # rank one
    A[4, :, 2] = 0.0                     # zero column
    b = rng.standard_normal((6, 6))
    with np.errstate(all="raise"):
        x_lo, x_hi, ok = solve_interval_system(A, A, b, b)
    assert ok.tolist() == [True, False, True, False, False, True]
    assert np.all(x_lo[~ok] == -np.inf) and np.all(x_hi[~ok] == np.inf)
    # wide box around a regular midpoint that contains singular matrices
    A_lo, A_hi = boxes(A[:1], 2.0)
    _, _, ok2 = solve_interval_system(A_lo, A_hi, b[:1], b[:1])
    assert not ok2[0]
    # nearly singular midpoint (cond ~ 1e17): not contractive
    Q = random_matrices(rng, 1, cond=1e17)
    _, _, ok3 = solve_interval_system(Q, Q, b[:1], b[:1])
    assert not ok3[0]
    # non-finite input
    B_lo = A[:2].copy()
    B_lo[0, 0, 0] = -np.inf
    B_hi = A[:2].copy()
    B_hi[1, 2, 3] = np.nan
    _, _, ok4 = solve_interval_system(B_lo, B_hi, b[:2], b[:2])
    assert not ok4.any()


@settings(max_examples=40, deadline=None)
@given(A=hnp.arrays(np.float64, (3, 3), elements=st.floats(-1e3, 1e3, allow_subnormal=False)),
       b=hnp.arrays(np.float64, (3,), elements=st.floats(-1e6, 1e6, allow_subnormal=False)),
       shift=st.floats(0.0, 3e3))
def test_solve_exact_rational_reference(A, b, shift):
    A = A + shift * np.eye(3)
    x_lo, x_hi, ok = solve_interval_system(A[None], A[None], b[None], b[None])
    if ok[0]:
        x = frac_solve(A, b)
        assert all(inside(x_lo[0, i], x[i], x_hi[0, i]) for i in range(3))


def test_solve_leading_batch_dims_and_unbatched():
    rng = np.random.default_rng(6)
    A = random_matrices(rng, 12, cond=5.0).reshape(3, 4, 6, 6)
    b = rng.standard_normal((3, 4, 6))
    x_lo, x_hi, ok = solve_interval_system(A, A, b, b)
    assert x_lo.shape == (3, 4, 6) and ok.shape == (3, 4)
    x1_lo, x1_hi, ok1 = solve_interval_system(A[1, 2], A[1, 2], b[1, 2], b[1, 2])
    assert ok1.shape == () and bool(ok1)
    np.testing.assert_array_equal(x1_lo, x_lo[1, 2])


# ----------------------------------------------------------------------------
# PreconditionedSystem: several right-hand sides, thin sub-matrices
# ----------------------------------------------------------------------------

def _check_exact(x_lo, x_hi, ok, As, bs, rows):
    """Exact (rational) solutions of the sampled systems lie in the enclosure."""
    for j in rows:
        if ok[j]:
            x = frac_solve(As[j], bs[j])
            assert all(inside(x_lo[j, i], x[i], x_hi[j, i]) for i in range(len(x)))


@pytest.mark.parametrize("cond,rel", [(10.0, 1e-10), (10.0, 1e-4), (1e4, 1e-9), (1e3, 0.0)])
def test_preconditioned_thin_submatrix_contains_exact(cond, rel):
    """Thin sub-matrices [A'] inside [A] (a point, and a box of relative
    radius 1e-15 around it), solved with the preconditioner and the
    contraction bound of [A]: exact solutions for sampled A* in [A'] and b in
    [b] lie in the enclosure, which is much tighter than the one over [A]."""
    rng = np.random.default_rng(int(np.log10(cond)) * 10 + int(-np.log10(rel + 1e-300)) % 7)
    n = 40
    A = random_matrices(rng, n, cond=cond, scale=30.0)
    A_lo, A_hi = boxes(A, rel)
    b = rng.standard_normal((n, 6)) * 50.0
    b_lo, b_hi = vec_boxes(b, 1e-12)
    system = PreconditionedSystem(A_lo, A_hi)
    full_lo, full_hi, full_ok = system.solve(b_lo, b_hi)
    assert full_ok.all()
    Ap = sample_in_box(rng, A_lo, A_hi, 1, vertex_fraction=0.0)[0]
    Ap = np.clip(Ap, A_lo, A_hi)
    thin_lo = np.maximum(Ap - 1e-15 * np.abs(Ap), A_lo)
    thin_hi = np.minimum(Ap + 1e-15 * np.abs(Ap), A_hi)
    for sub_lo, sub_hi in ((Ap, Ap), (thin_lo, thin_hi)):
        for iterations in (1, 3):
            x_lo, x_hi, ok = system.solve(b_lo, b_hi, iterations=iterations,
                                          A_lo=sub_lo, A_hi=sub_hi)
            assert ok.all() and np.all(x_lo <= x_hi)
            for s in range(2):
                As = np.clip(sample_in_box(rng, sub_lo, sub_hi, 1)[0], sub_lo, sub_hi)
                bs = np.clip(sample_in_box(rng, b_lo, b_hi, 1)[0], b_lo, b_hi)
                _check_exact(x_lo, x_hi, ok, As, bs, range(0, n, 5))
            if rel >= 1e-10:
                # the width is set by [A'] (and b), not by [A]
                assert np.all(x_hi - x_lo <= 1e-2 * (full_hi - full_lo))


def test_preconditioned_several_right_hand_sides():
    """One system, several right-hand sides (point, interval, broadcast, the
    previous enclosure as the next right-hand side): each enclosure is the
    one of solve_interval_system and contains the exact solutions."""
    rng = np.random.default_rng(21)
    n = 30
    A = random_matrices(rng, n, cond=100.0, scale=10.0)
    A_lo, A_hi = boxes(A, 1e-7)
    system = PreconditionedSystem(A_lo, A_hi)
    rhs = [(b, b) for b in [rng.standard_normal((n, 6)) for _ in range(2)]]
    rhs.append(vec_boxes(rng.standard_normal((n, 6)) * 1e3, 1e-3))
    w = rng.standard_normal(6)
    rhs.append((w, w))                                  # broadcast over the batch
    for b_lo, b_hi in rhs:
        for iterations in (0, 1, 3):
            x_lo, x_hi, ok = system.solve(b_lo, b_hi, iterations=iterations)
            assert x_lo.shape == (n, 6) and ok.all()
            ref = solve_interval_system(A_lo, A_hi, b_lo, b_hi, iterations=iterations)
            np.testing.assert_array_equal(x_lo, ref[0])
            np.testing.assert_array_equal(x_hi, ref[1])
            bl = np.broadcast_to(b_lo, (n, 6))
            bh = np.broadcast_to(b_hi, (n, 6))
            As = np.clip(sample_in_box(rng, A_lo, A_hi, 1)[0], A_lo, A_hi)
            bs = np.clip(sample_in_box(rng, bl, bh, 1)[0], bl, bh)
            _check_exact(x_lo, x_hi, ok, As, bs, range(0, n, 7))
    # the enclosure of the solution as the next right-hand side (as the
    # mean-value form of the pose solver does), and more iterations tighten
    x_lo, x_hi, _ = system.solve(*rhs[0])
    y_lo, y_hi, ok = system.solve(x_lo, x_hi, iterations=1)
    assert ok.all()
    z_lo, z_hi, _ = system.solve(x_lo, x_hi, iterations=3)
    assert np.all(z_hi - z_lo <= (y_hi - y_lo) * (1 + 1e-12))
    As = np.clip(sample_in_box(rng, A_lo, A_hi, 1)[0], A_lo, A_hi)
    bs = np.clip(sample_in_box(rng, x_lo, x_hi, 1)[0], x_lo, x_hi)
    _check_exact(y_lo, y_hi, ok, As, bs, range(0, n, 7))


@pytest.mark.parametrize("scale", [1e-150, 1e-20, 1e20, 1e150])
def test_preconditioned_extreme_scales_exact(scale):
    """Point systems far from unit scale (rounding terms dominate)."""
    rng = np.random.default_rng(int(np.log10(scale)) % 97)
    n = 12
    A = random_matrices(rng, n, cond=1e3, scale=scale)
    b = rng.standard_normal((n, 6)) * scale
    b[:, 0] = 0.0
    system = PreconditionedSystem(A, A)
    for iterations in (1, 3):
        x_lo, x_hi, ok = system.solve(b, b, iterations=iterations)
        assert ok.all()
        _check_exact(x_lo, x_hi, ok, A, b, range(n))
        x_lo, x_hi, ok = system.solve(b, b, iterations=iterations, A_lo=A, A_hi=A)
        _check_exact(x_lo, x_hi, ok, A, b, range(n))


def test_preconditioned_large_batch_gauss_jordan_path():
    """Large batches use the batched Gauss-Jordan preconditioner (checked,
    with a LAPACK fallback for the poor ones): same guarantees, and the same
    tightness as the LAPACK path on the same systems."""
    rng = np.random.default_rng(22)
    n = max(linear_system_module._GJ_MIN, 300)
    A = random_matrices(rng, n, cond=1e2, scale=10.0)
    A[::50] = random_matrices(rng, len(A[::50]), cond=1e8, scale=10.0)   # poor ones
    A[7] = np.ones((6, 6))                                                # singular
    A_lo, A_hi = boxes(A, 1e-11)
    b = rng.standard_normal((n, 6))
    big = PreconditionedSystem(A_lo, A_hi)
    x_lo, x_hi, ok = big.solve(b, b)
    assert not ok[7] and ok.sum() >= n - 1
    assert np.all(x_lo[7] == -np.inf) and np.all(x_hi[7] == np.inf)
    parts = [PreconditionedSystem(A_lo[i:i + 100], A_hi[i:i + 100]).solve(b[i:i + 100], b[i:i + 100])
             for i in range(0, n, 100)]
    p_lo = np.concatenate([p[0] for p in parts])
    p_hi = np.concatenate([p[1] for p in parts])
    p_ok = np.concatenate([p[2] for p in parts])
    assert np.array_equal(ok, p_ok)
    w, pw = (x_hi - x_lo)[ok], (p_hi - p_lo)[ok]
    assert np.all(w <= 1.01 * pw) and np.all(pw <= 1.01 * w)
    As = np.clip(sample_in_box(rng, A_lo, A_hi, 1)[0], A_lo, A_hi)
    _check_exact(x_lo, x_hi, ok, As, b, range(0, n, 23))
    y_lo, y_hi, oky = big.solve(b, b, iterations=1, A_lo=As, A_hi=As)
    _check_exact(y_lo, y_hi, oky, As, b, range(0, n, 23))


# ----------------------------------------------------------------------------
# the SPEC §6 robot: M^T sigma = W over crude phi-boxes
# ----------------------------------------------------------------------------

def test_spec_check_values_via_verified_solve():
    Wr = np.array([100.0, 0, 900.0, 0, 0, 0])
    C = np.array([0.0, 0.0, 56.0])
    for phi, expected in ((0.0, 908.07), (np.radians(30.0), 1131.69)):
        M, rho = semi_jacobian(C, 0.0, 0.0, phi)
        s_lo, s_hi, ok = solve_interval_system(M.T, M.T, Wr, Wr)
        assert ok
        tau_lo, tau_hi = rho * s_lo, rho * s_hi
        crit = np.max(np.maximum(np.abs(tau_lo), np.abs(tau_hi)))
        assert abs(crit - expected) < 0.01
        assert np.max(tau_hi - tau_lo) < 1e-9


def test_spec_robot_phi_boxes_contain_sampled_solutions():
    rng = np.random.default_rng(8)
    Wr = np.array([100.0, 0, 900.0, 0, 0, 0])
    C = np.array([0.5, -0.3, 56.0])
    centers = rng.uniform(-0.6, 0.6, 40)
    w = 1e-4
    mats = []
    for c in centers:
        Ms = np.array([semi_jacobian(C, 0.1, 0.05, p)[0].T for p in np.linspace(c - w, c + w, 9)])
        mats.append(Ms)
    mats = np.array(mats)                      # (40, 9, 6, 6)
    span = mats.max(axis=1) - mats.min(axis=1)
    A_lo = mats.min(axis=1) - 0.1 * span       # crude (not rigorous) phi-box hull
    A_hi = mats.max(axis=1) + 0.1 * span
    x_lo, x_hi, ok = solve_interval_system(A_lo, A_hi, Wr, Wr)
    assert ok.all()
    xs = np.linalg.solve(mats, np.broadcast_to(Wr, (40, 9, 6))[..., None])[..., 0]
    tol = 1e-9 * np.max(np.abs(xs))
    assert np.all((xs >= x_lo[:, None] - tol) & (xs <= x_hi[:, None] + tol))
    dl, dh = det_enclosure(A_lo, A_hi)
    d = np.linalg.det(mats)
    assert np.all((d >= dl[:, None] - 1e-9 * np.abs(d)) & (d <= dh[:, None] + 1e-9 * np.abs(d)))


def test_inverse_rows_contain_the_exact_inverse():
    """X[k] encloses the solution of A x = e_k: row k of inv(A)ᵀ, checked against an exact
    rational inverse of each sampled matrix (mpmath at 60 digits)."""
    rng = np.random.default_rng(7)
    n, m = 20, 6
    mid = rng.normal(size=(n, m, m)) + 4 * np.eye(m)
    rad = 10.0 ** rng.uniform(-9, -4, (n, 1, 1)) * np.abs(mid)
    X_lo, X_hi, ok = PreconditionedSystem(mid - rad, mid + rad).inverse_rows()
    assert ok.all() and X_lo.shape == X_hi.shape == (n, m, m)
    for i in range(n):
        for corner in (mid[i] - rad[i], mid[i] + rad[i], mid[i]):
            with mpmath.workdps(60):
                inv = mpmath.matrix(corner.tolist()) ** -1
            exact = np.array([[float(inv[j, k]) for j in range(m)] for k in range(m)])  # inv.T
            assert np.all(X_lo[i] <= exact) and np.all(exact <= X_hi[i]), i


def test_subset_gives_each_system_its_own_enclosure():
    """A subset of a preconditioned batch (a lone system included, padded) solves and
    inverts each of its systems exactly as the whole batch does, bit for bit; ``proved``
    marks where g < 1."""
    rng = np.random.default_rng(1)
    for n in (1, 3, 255, 300):
        A = rng.normal(size=(n, 6, 6)) + 3 * np.eye(6)
        r = np.abs(rng.normal(size=(n, 6, 6))) * rng.choice([1e-6, 1e-3, 0.3], size=(n, 1, 1))
        S = PreconditionedSystem(A - r, A + r)
        b = rng.normal(size=(n, 6))
        X, Z = S.inverse_rows(iterations=2), S.solve(b - 1e-3, b + 1e-3)
        assert S.proved.shape == (n,)
        for pick in (np.flatnonzero(S.proved), np.array([n - 1]), np.arange(n)[::3]):
            if not pick.size:
                continue
            T = S.subset(pick)
            for whole, part in zip(X + Z, T.inverse_rows(iterations=2)
                                   + T.solve(b[pick] - 1e-3, b[pick] + 1e-3)):
                assert np.array_equal(np.asarray(whole)[pick], np.asarray(part))
        lo, hi, ok = S.solve(b, b)
        assert not ok[~S.proved].any()
