"""Shared helpers of the interval linear algebra tests (tests/intervals/
test_matrix_products.py, test_linear_system.py, test_determinant.py): random matrices
and boxes around them, samples in boxes, exact references (``fractions.Fraction`` for
small products and solutions and for determinants, mpmath at 50 digits for 6x6
solutions) and the SPEC §6 robot's semi-Jacobian."""

from __future__ import annotations

from fractions import Fraction

import mpmath
import numpy as np

mpmath.mp.dps = 50
U = 2.0 ** -53


# ----------------------------------------------------------------------------
# helpers
# ----------------------------------------------------------------------------

def random_matrices(rng, n, m=6, cond=10.0, scale=1.0):
    """Batch of n m×m matrices with 2-norm condition number ``cond``."""
    Q1, _ = np.linalg.qr(rng.standard_normal((n, m, m)))
    Q2, _ = np.linalg.qr(rng.standard_normal((n, m, m)))
    s = np.logspace(0.0, -np.log10(cond), m)
    return scale * (Q1 * s[None, None, :]) @ Q2


def boxes(A, rel):
    """Interval box of relative radius ``rel`` around every entry (plus a
    small absolute part so that zeros get a radius too)."""
    r = rel * (np.abs(A) + 1e-3 * np.max(np.abs(A), axis=(-2, -1), keepdims=True))
    return A - r, A + r


def vec_boxes(b, rel):
    r = rel * (np.abs(b) + 1e-3 * np.max(np.abs(b), axis=-1, keepdims=True))
    return b - r, b + r


def sample_in_box(rng, lo, hi, k, vertex_fraction=0.5):
    """k samples per box (leading axis k): a mix of vertices and uniform
    interior points.  Shape (k,) + lo.shape."""
    shape = (k,) + lo.shape
    t = rng.random(shape)
    nv = int(k * vertex_fraction)
    t[:nv] = rng.integers(0, 2, size=(nv,) + lo.shape)
    return lo + t * (hi - lo)


def mp_solve(A, b):
    x = mpmath.lu_solve(mpmath.matrix(A.tolist()), mpmath.matrix(b.tolist()))
    return [x[i] for i in range(len(b))]


def mp_det(A):
    """Exact determinant of a float matrix (Gaussian elimination over Q)."""
    m = A.shape[0]
    M = [[Fraction(float(A[i, j])) for j in range(m)] for i in range(m)]
    det = Fraction(1)
    for k in range(m):
        p = next((i for i in range(k, m) if M[i][k] != 0), None)
        if p is None:
            return Fraction(0)
        if p != k:
            M[k], M[p] = M[p], M[k]
            det = -det
        det *= M[k][k]
        for i in range(k + 1, m):
            f = M[i][k] / M[k][k]
            if f:
                for j in range(k + 1, m):
                    M[i][j] -= f * M[k][j]
    return det


def frac_matmul(Y, A):
    k, m = Y.shape
    p = A.shape[1]
    return [[sum(Fraction(float(Y[i, j])) * Fraction(float(A[j, q])) for j in range(m))
             for q in range(p)] for i in range(k)]


def frac_solve(A, b):
    """Exact solution of a small point system, Gaussian elimination in Q."""
    m = len(b)
    M = [[Fraction(float(A[i, j])) for j in range(m)] + [Fraction(float(b[i]))]
         for i in range(m)]
    for k in range(m):
        p = next(i for i in range(k, m) if M[i][k] != 0)
        M[k], M[p] = M[p], M[k]
        for i in range(k + 1, m):
            f = M[i][k] / M[k][k]
            for j in range(k, m + 1):
                M[i][j] -= f * M[k][j]
    x = [Fraction(0)] * m
    for i in reversed(range(m)):
        x[i] = (M[i][m] - sum(M[i][j] * x[j] for j in range(i + 1, m))) / M[i][i]
    return x


def inside(lo, x, hi):
    """Exact comparison of a float interval with an exact value (mpf or
    Fraction)."""
    lo, hi = float(lo), float(hi)
    if np.isnan(lo) or np.isnan(hi):
        return False
    if isinstance(x, Fraction):
        return ((lo == -np.inf or Fraction(lo) <= x)
                and (hi == np.inf or x <= Fraction(hi)))
    return mpmath.mpf(float(lo)) <= x <= mpmath.mpf(float(hi))


# ----------------------------------------------------------------------------
# the SPEC §6 robot: M^T sigma = W over crude phi-boxes
# ----------------------------------------------------------------------------

BASE = np.array([[-9, 9, 0], [9, 9, 0], [12, -3, 0], [3, -13, 0], [-3, -13, 0], [-12, -3, 0]], float)
PLAT = np.array([[-3, 7, 0], [3, 7, 0], [7, -1, 0], [4, -6, 0], [-4, -6, 0], [-7, -1, 0]], float)


def rot(psi, theta, phi):
    def rz(a):
        c, s = np.cos(a), np.sin(a)
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    c, s = np.cos(theta), np.sin(theta)
    rx = np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])
    return rz(psi) @ rx @ rz(phi)


def semi_jacobian(C, psi, theta, phi):
    R = rot(psi, theta, phi)
    CB = PLAT @ R.T
    AB = C + CB - BASE
    return np.hstack([AB, np.cross(CB, AB)]), np.linalg.norm(AB, axis=1)
