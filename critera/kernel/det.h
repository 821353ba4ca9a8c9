/* The determinant enclosures of critera.intervals.determinant in C, per matrix of a batch:
 * interval Gaussian elimination (_ige_det), Hadamard's bound (hadamard_bound) and the
 * interval part of det_enclosure after its point preconditioners and its two rigorous
 * products (ckd_enclosure_tail) and the preconditioners (ckd_preconditioners);
 * det_products.h adds the products and the whole enclosure in one pass.  The numpy code
 * stays the reference; these functions repeat its floating-point operations one by one,
 * in its order, so they give its bounds bit for bit (tests/intervals/
 * test_determinant_kernel.py):
 *
 * - every bound is moved outward by rounding.h's ck_nudge_down_normal / ck_nudge_up_normal
 *   (determinant.py's _rdown / _rup), and by no code of this file;
 * - the minima and maxima are numpy's (ck_min / ck_max: a nan is kept, and a zero compared
 *   with a zero of the other sign gives the second operand, as numpy's minimum does);
 * - a bound that comes out nan becomes the whole line (matrix_products._sanitize);
 * - a batch's matrices are independent in the numpy code (its masks only pick, per
 *   matrix, which results are kept): here each matrix is run alone, and the steps whose
 *   results the numpy code throws away (the elimination after a stop) are not run.
 *
 * The guarantee is the numpy code's (determinant.py): for every real matrix in the box its
 * exact determinant lies in the bounds returned.  The preconditioners' accuracy plays no
 * part in it, nor the order of the products' sums; the kernel's are numpy's and BLAS's
 * values nevertheless (critera.kernel.det checks it once), so that the bounds are the
 * numpy path's bit for bit.
 */
#ifndef CRITERA_KERNEL_DET_H
#define CRITERA_KERNEL_DET_H

#include "rounding.h"

#define CKD_MAXM 8 /* the largest matrices taken (critera's are 6 x 6) */

/* determinant.py's _imul: the min / max of the four endpoint products, moved outward,
 * the whole line where a bound is nan */
static inline void ckd_mul(double al, double ah, double bl, double bh, double *lo, double *hi) {
    double p1 = al * bl, p2 = al * bh, p3 = ah * bl, p4 = ah * bh;
    double l = ck_nudge_down_normal(ck_min(ck_min(p1, p2), ck_min(p3, p4)));
    double h = ck_nudge_up_normal(ck_max(ck_max(p1, p2), ck_max(p3, p4)));
    int bad = (l != l) | (h != h);
    *lo = bad ? -INFINITY : l;
    *hi = bad ? INFINITY : h;
}

/* determinant.py's _idiv (the caller makes sure that 0 is not in [bl, bh]) */
static inline void ckd_div(double al, double ah, double bl, double bh, double *lo, double *hi) {
    double q1 = al / bl, q2 = al / bh, q3 = ah / bl, q4 = ah / bh;
    double l = ck_nudge_down_normal(ck_min(ck_min(q1, q2), ck_min(q3, q4)));
    double h = ck_nudge_up_normal(ck_max(ck_max(q1, q2), ck_max(q3, q4)));
    int bad = (l != l) | (h != h);
    *lo = bad ? -INFINITY : l;
    *hi = bad ? INFINITY : h;
}

/* determinant.py's _isub */
static inline void ckd_sub(double al, double ah, double bl, double bh, double *lo, double *hi) {
    double l = ck_nudge_down_normal(al - bh), h = ck_nudge_up_normal(ah - bl);
    int bad = (l != l) | (h != h);
    *lo = bad ? -INFINITY : l;
    *hi = bad ? INFINITY : h;
}

/* hadamard_bound of the r x r block at lo, hi (rows ld apart): the magnitudes squared
 * (rounded up), the rows' and then the columns' sums in order (sum_up: each partial sum
 * rounded up), their square roots and products rounded up, the smaller of the two
 * products; +inf where that is nan. */
static double ckd_hadamard(int r, int ld, const double *lo, const double *hi) {
    double sq[CKD_MAXM * CKD_MAXM], best = 0.0;
    for (int i = 0; i < r; i++)
        for (int j = 0; j < r; j++) {
            double mag = ck_max(fabs(lo[i * ld + j]), fabs(hi[i * ld + j]));
            sq[i * r + j] = ck_nudge_up_normal(mag * mag);
        }
    for (int axis = 0; axis < 2; axis++) { /* 0: the rows (axis -1), 1: the columns */
        double h = 0.0;
        for (int i = 0; i < r; i++) {
            double acc = axis == 0 ? sq[i * r] : sq[i];
            for (int j = 1; j < r; j++)
                acc = ck_nudge_up_normal(acc + (axis == 0 ? sq[i * r + j] : sq[j * r + i]));
            double rn = ck_nudge_up_normal(sqrt(acc));
            h = i == 0 ? rn : ck_nudge_up_normal(h * rn);
        }
        best = axis == 0 ? h : ck_min(best, h);
    }
    return best != best ? INFINITY : best;
}

/* _ige_det of one m x m matrix, eliminated in place in lo, hi: the enclosure [*dlo, *dhi]
 * of its determinant and *early (the elimination stopped at a divisor holding 0, the rest
 * bounded by Hadamard's inequality).  pivot: rows swapped to the largest midpoint
 * magnitude of the column (numpy's argmax: the first of the largest, nan counted as -1). */
static void ckd_ige(int m, double *lo, double *hi, int pivot, double *out_lo, double *out_hi,
                    int *early) {
    double dlo = 1.0, dhi = 1.0, sign = 1.0;
    int active = 1;
    for (int k = 0; k < m; k++) {
        if (pivot && k < m - 1) {
            int piv = k;
            double best = 0.0;
            for (int i = k; i < m; i++) {
                double v = fabs(0.5 * lo[i * m + k] + 0.5 * hi[i * m + k]);
                v = v != v ? -1.0 : v;
                if (i == k || v > best) {
                    piv = i;
                    best = v;
                }
            }
            if (piv != k) {
                sign = -sign;
                for (int j = 0; j < m; j++) {
                    double t = lo[k * m + j];
                    lo[k * m + j] = lo[piv * m + j];
                    lo[piv * m + j] = t;
                    t = hi[k * m + j];
                    hi[k * m + j] = hi[piv * m + j];
                    hi[piv * m + j] = t;
                }
            }
        }
        double pl = lo[k * m + k], ph = hi[k * m + k];
        if (k == m - 1) {
            ckd_mul(dlo, dhi, pl, ph, &dlo, &dhi);
            break;
        }
        if (!(pl > 0.0 || ph < 0.0)) { /* a divisor holding 0 (or nan): stop here */
            double h = ckd_hadamard(m - k, m, lo + k * m + k, hi + k * m + k);
            ckd_mul(dlo, dhi, -h, h, &dlo, &dhi);
            active = 0;
            break;
        }
        ckd_mul(dlo, dhi, pl, ph, &dlo, &dhi);
        for (int i = k + 1; i < m; i++) {
            double ll, lh;
            ckd_div(lo[i * m + k], hi[i * m + k], pl, ph, &ll, &lh);
            for (int j = k + 1; j < m; j++) {
                double ql, qh;
                ckd_mul(ll, lh, lo[k * m + j], hi[k * m + j], &ql, &qh);
                ckd_sub(lo[i * m + j], hi[i * m + j], ql, qh, &lo[i * m + j], &hi[i * m + j]);
            }
        }
    }
    if (sign < 0) {
        double t = dlo;
        dlo = -dhi;
        dhi = -t;
    }
    int bad = (dlo != dlo) | (dhi != dhi);
    *out_lo = bad ? -INFINITY : dlo;
    *out_hi = bad ? INFINITY : dhi;
    *early = !active;
}

/* det_enclosure of one m x m box [A] after its preconditioners and products: [B] (the
 * enclosure of XL (P A) XU), the parity sign of P, the diagonal dg of XU and xu_ok.
 * det B by elimination without pivoting, divided by prod(dg) (enclosed, in order) and
 * signed; where that elimination stopped early or the preconditioner is not usable, the
 * intersection with the elimination of [A] with pivoting; clipped to Hadamard's bound. */
static void ckd_enclosure_tail(int m, const double *B_lo, const double *B_hi, const double *A_lo,
                               const double *A_hi, double sign, const double *dg, int xu_ok,
                               double *out_lo, double *out_hi) {
    double wl[CKD_MAXM * CKD_MAXM], wh[CKD_MAXM * CKD_MAXM];
    double bl, bh, pl = dg[0], ph = dg[0], ql, qh, lo, hi;
    int early, e2;
    for (int j = 0; j < m * m; j++) {
        wl[j] = B_lo[j];
        wh[j] = B_hi[j];
    }
    ckd_ige(m, wl, wh, 0, &bl, &bh, &early);
    for (int i = 1; i < m; i++) ckd_mul(pl, ph, dg[i], dg[i], &pl, &ph);
    int ok = xu_ok && (pl > 0.0 || ph < 0.0);
    if (!ok) pl = ph = 1.0;
    ckd_div(bl, bh, pl, ph, &ql, &qh);
    lo = sign < 0 ? -qh : ql;
    hi = sign < 0 ? -ql : qh;
    if (!ok) {
        lo = -INFINITY;
        hi = INFINITY;
    }
    if (early || !ok) {
        double fl, fh;
        for (int j = 0; j < m * m; j++) {
            wl[j] = A_lo[j];
            wh[j] = A_hi[j];
        }
        ckd_ige(m, wl, wh, 1, &fl, &fh, &e2);
        lo = ck_max(lo, fl);
        hi = ck_min(hi, fh);
    }
    double H = ckd_hadamard(m, m, A_lo, A_hi);
    *out_lo = ck_max(lo, -H);
    *out_hi = ck_min(hi, H);
}

/* The approximate inverse X of the upper triangular m x m matrix U (determinant.py's
 * _inv_upper): back substitution, each entry (-1/U_ii) times the sum over k of U_ik X_kj
 * taken in the order of k from 0 (as numpy's einsum sums it: critera.kernel.det checks
 * that it does before using this), the zeros below X's diagonal included. */
static void ckd_inv_upper(int m, const double *U, double *X) {
    for (int j = 0; j < m * m; j++) X[j] = 0.0;
    for (int i = m - 1; i >= 0; i--) {
        double xi = 1.0 / U[i * m + i];
        X[i * m + i] = xi;
        for (int j = i + 1; j < m; j++) {
            double acc = 0.0;
            for (int k = i + 1; k < m; k++) acc = acc + U[i * m + k] * X[k * m + j];
            X[i * m + j] = (-xi) * acc;
        }
    }
}

/* The LU factorisation with partial pivoting of the m x m matrix A, in place (determinant.py's
 * _lu_batched): perm, the parity *sign, L below the diagonal and U on and above it.  The
 * pivot is numpy's argmax of the magnitudes (the first of the largest; the first nan if
 * there is one); a zero or non-finite pivot divides by 1; the update subtracts 0 + l u, as
 * numpy's matmul of a column by a row computes it. */
static void ckd_lu(int m, double *A, int *perm, double *sign) {
    *sign = 1.0;
    for (int i = 0; i < m; i++) perm[i] = i;
    for (int k = 0; k < m; k++) {
        int piv = k;
        double best = 0.0;
        for (int i = k; i < m; i++) {
            double v = fabs(A[i * m + k]);
            if (v != v) {
                piv = i;
                break;
            }
            if (i == k || v > best) {
                piv = i;
                best = v;
            }
        }
        if (piv != k) {
            *sign = -*sign;
            for (int j = 0; j < m; j++) {
                double t = A[k * m + j];
                A[k * m + j] = A[piv * m + j];
                A[piv * m + j] = t;
            }
            int t = perm[k];
            perm[k] = perm[piv];
            perm[piv] = t;
        }
        if (k == m - 1) break;
        double pk = A[k * m + k];
        if (pk == 0.0 || !isfinite(pk)) pk = 1.0;
        for (int i = k + 1; i < m; i++) A[i * m + k] /= pk;
        for (int i = k + 1; i < m; i++)
            for (int j = k + 1; j < m; j++)
                A[i * m + j] = A[i * m + j] - (0.0 + A[i * m + k] * A[k * m + j]);
    }
}

/* determinant.py's _triangular_preconditioners of one box, with [A]'s rows permuted
 * (PA = A[perm]): the parity *sign, XL (exactly unit lower), XU (exactly upper), its
 * diagonal dg and *xu_ok (the identity and 1 where it is 0).  Approximations only: the
 * enclosure's guarantee does not depend on them; they are the numpy code's values (the
 * signs of zero entries aside, which reach no bound: see critera.kernel.det). */
static void ckd_preconditioners(int m, const double *A_lo, const double *A_hi, double *PA_lo,
                                double *PA_hi, double *sign, double *XL, double *XU, double *dg,
                                double *xu_ok) {
    double A[CKD_MAXM * CKD_MAXM], W[CKD_MAXM * CKD_MAXM] = {0.0}, X[CKD_MAXM * CKD_MAXM];
    double dn[CKD_MAXM], scale = 0.0;
    int perm[CKD_MAXM], finite = 1, ok = 1;
    for (int j = 0; j < m * m; j++) {
        A[j] = 0.5 * A_lo[j] + 0.5 * A_hi[j];
        finite = finite && isfinite(A[j]);
    }
    if (!finite)
        for (int j = 0; j < m * m; j++) A[j] = j / m == j % m ? 1.0 : 0.0;
    ckd_lu(m, A, perm, sign);
    for (int i = 0; i < m; i++)
        for (int j = i; j < m; j++) {
            double v = isfinite(A[i * m + j]) ? fabs(A[i * m + j]) : 0.0;
            scale = v > scale ? v : scale;
        }
    scale = scale > 0.0 ? scale : 1.0;
    for (int i = 0; i < m; i++) { /* tiny, zero or non-finite pivots regularised */
        double d = A[i * m + i];
        int small = !(fabs(d) > scale * 0x1p-40) || !isfinite(d);
        dn[i] = small ? ((d < 0 ? -1.0 : 1.0) * scale) * 0x1p-40 : d;
    }
    for (int i = 0; i < m; i++)
        for (int j = 0; j < m; j++) {
            double u = i < j && isfinite(A[i * m + j]) ? A[i * m + j] : 0.0;
            W[i * m + j] = u + dn[i] * (i == j ? 1.0 : 0.0);
        }
    ckd_inv_upper(m, W, X);
    for (int i = 0; i < m; i++)
        for (int j = 0; j < m; j++) {
            double x = i <= j ? X[i * m + j] : 0.0;
            XU[i * m + j] = x;
            ok = ok && isfinite(x);
        }
    for (int i = 0; i < m; i++) ok = ok && XU[i * m + i] != 0.0;
    for (int i = 0; i < m; i++) /* L transposed: unit upper */
        for (int j = 0; j < m; j++)
            W[i * m + j] = (i < j ? A[j * m + i] : 0.0) + (i == j ? 1.0 : 0.0);
    ckd_inv_upper(m, W, X);
    for (int i = 0; i < m; i++)
        for (int j = 0; j < m; j++) {
            double e = i == j ? 1.0 : 0.0;
            XL[i * m + j] = ok ? (i > j ? X[j * m + i] : 0.0) + e : e;
            if (!ok) XU[i * m + j] = e;
        }
    for (int i = 0; i < m; i++) dg[i] = ok ? XU[i * m + i] : 1.0;
    *xu_ok = ok ? 1.0 : 0.0;
    for (int i = 0; i < m; i++)
        for (int j = 0; j < m; j++) {
            PA_lo[i * m + j] = A_lo[perm[i] * m + j];
            PA_hi[i * m + j] = A_hi[perm[i] * m + j];
        }
}

/* ---- the Python entry points (they use _bounds.c's buffer helpers: included after them) */

/* det_tail(n, m, B_lo, B_hi, A_lo, A_hi, sign, dg, xu_ok, out_lo, out_hi): ckd_enclosure_tail
 * of each of n boxes; B, A (n, m, m), sign (n,), dg (n, m), xu_ok (n,) (non-zero: true),
 * out (n,); 1 <= m <= CKD_MAXM. */
static PyObject *py_det_tail(PyObject *s, PyObject *args) {
    PyObject *o[9];
    Py_ssize_t n, m;
    if (!PyArg_ParseTuple(args, "nnOOOOOOOOO", &n, &m, &o[0], &o[1], &o[2], &o[3], &o[4], &o[5],
                          &o[6], &o[7], &o[8]))
        return NULL;
    Buffers B = {.got = 0};
    if (get_all(o, 9, 7, &B) < 0) return NULL;
    const Py_ssize_t want[9] = {n * m * m, n * m * m, n * m * m, n * m * m, n, n * m, n, n, n};
    if (sizes_fit(&B, want, 9, (m >= 1 && m <= CKD_MAXM) ? n : -1,
                  "critera kernel: det_tail: sizes do not fit") < 0)
        return NULL;
    const double *Bl = B.b[0].buf, *Bh = B.b[1].buf, *Al = B.b[2].buf, *Ah = B.b[3].buf;
    const double *sg = B.b[4].buf, *dg = B.b[5].buf, *ok = B.b[6].buf;
    double *lo = B.b[7].buf, *hi = B.b[8].buf;
    int mm = (int)m;
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t i = 0; i < n; i++)
        ckd_enclosure_tail(mm, Bl + i * m * m, Bh + i * m * m, Al + i * m * m, Ah + i * m * m,
                           sg[i], dg + i * m, ok[i] != 0.0, &lo[i], &hi[i]);
    Py_END_ALLOW_THREADS
    release(&B);
    Py_RETURN_NONE;
}

/* det_ige(n, m, lo, hi, pivot, out_lo, out_hi, early): _ige_det of each of n matrices
 * (n, m, m) (not changed), early 1.0 where it stopped before the last step. */
static PyObject *py_det_ige(PyObject *s, PyObject *args) {
    PyObject *o[5];
    Py_ssize_t n, m;
    int pivot;
    if (!PyArg_ParseTuple(args, "nnOOpOOO", &n, &m, &o[0], &o[1], &pivot, &o[2], &o[3], &o[4]))
        return NULL;
    Buffers B = {.got = 0};
    if (get_all(o, 5, 2, &B) < 0) return NULL;
    const Py_ssize_t want[5] = {n * m * m, n * m * m, n, n, n};
    if (sizes_fit(&B, want, 5, (m >= 1 && m <= CKD_MAXM) ? n : -1,
                  "critera kernel: det_ige: sizes do not fit") < 0)
        return NULL;
    const double *Al = B.b[0].buf, *Ah = B.b[1].buf;
    double *lo = B.b[2].buf, *hi = B.b[3].buf, *early = B.b[4].buf;
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t i = 0; i < n; i++) {
        double wl[CKD_MAXM * CKD_MAXM], wh[CKD_MAXM * CKD_MAXM];
        int e;
        for (Py_ssize_t j = 0; j < m * m; j++) {
            wl[j] = Al[i * m * m + j];
            wh[j] = Ah[i * m * m + j];
        }
        ckd_ige((int)m, wl, wh, pivot, &lo[i], &hi[i], &e);
        early[i] = e ? 1.0 : 0.0;
    }
    Py_END_ALLOW_THREADS
    release(&B);
    Py_RETURN_NONE;
}

/* det_hadamard(n, m, lo, hi, out): hadamard_bound of each of n matrices (n, m, m). */
static PyObject *py_det_hadamard(PyObject *s, PyObject *args) {
    PyObject *o[3];
    Py_ssize_t n, m;
    if (!PyArg_ParseTuple(args, "nnOOO", &n, &m, &o[0], &o[1], &o[2])) return NULL;
    Buffers B = {.got = 0};
    if (get_all(o, 3, 2, &B) < 0) return NULL;
    const Py_ssize_t want[3] = {n * m * m, n * m * m, n};
    if (sizes_fit(&B, want, 3, (m >= 1 && m <= CKD_MAXM) ? n : -1,
                  "critera kernel: det_hadamard: sizes do not fit") < 0)
        return NULL;
    const double *Al = B.b[0].buf, *Ah = B.b[1].buf;
    double *out = B.b[2].buf;
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t i = 0; i < n; i++)
        out[i] = ckd_hadamard((int)m, (int)m, Al + i * m * m, Ah + i * m * m);
    Py_END_ALLOW_THREADS
    release(&B);
    Py_RETURN_NONE;
}

/* det_preconditioners(n, m, A_lo, A_hi, PA_lo, PA_hi, sign, XL, XU, dg, xu_ok):
 * ckd_preconditioners of each of n boxes (n, m, m); sign, xu_ok (n,), dg (n, m). */
static PyObject *py_det_preconditioners(PyObject *s, PyObject *args) {
    PyObject *o[9];
    Py_ssize_t n, m;
    if (!PyArg_ParseTuple(args, "nnOOOOOOOOO", &n, &m, &o[0], &o[1], &o[2], &o[3], &o[4], &o[5],
                          &o[6], &o[7], &o[8]))
        return NULL;
    Buffers B = {.got = 0};
    if (get_all(o, 9, 2, &B) < 0) return NULL;
    Py_ssize_t q = n * m * m;
    const Py_ssize_t want[9] = {q, q, q, q, n, q, q, n * m, n};
    if (sizes_fit(&B, want, 9, (m >= 1 && m <= CKD_MAXM) ? n : -1,
                  "critera kernel: det_preconditioners: sizes do not fit") < 0)
        return NULL;
    double *d[9];
    for (int j = 0; j < 9; j++) d[j] = B.b[j].buf;
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t i = 0; i < n; i++) {
        Py_ssize_t o2 = i * m * m;
        ckd_preconditioners((int)m, d[0] + o2, d[1] + o2, d[2] + o2, d[3] + o2, d[4] + i,
                            d[5] + o2, d[6] + o2, d[7] + i * m, d[8] + i);
    }
    Py_END_ALLOW_THREADS
    release(&B);
    Py_RETURN_NONE;
}

#include "det_products.h"

#endif
