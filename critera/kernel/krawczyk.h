/* The preconditioned Krawczyk solve of critera.intervals.linear_system.PreconditionedSystem
 * (its solve, _residual, _radius and _centre_w, the numpy reference) over a batch of
 * systems in one call, by the same binary64 operations in the same order: the same floats,
 * so the same enclosures bit for bit, and the guarantee of PreconditionedSystem.solve (where
 * ok, every matrix of interest is nonsingular and its solution lies in [x_lo, x_hi]; else
 * the entire line).
 *
 * The orders, as numpy 2's einsum computes the batch-last products "ijn,jn->in",
 * "kijn,kjn->kin" and "kijn,jn->kin" (the batch axis n innermost and contiguous, the
 * contraction over j outside it): every output starts at 0.0 and adds the products in the
 * order j = 0, 1, ..., m - 1, one multiplication and one addition each (no FMA on a baseline
 * build).  critera.kernel.systems checks the whole solve against the numpy code once, on
 * systems with signed zeros, infinities, NaNs and singular matrices among them, before it
 * uses it: another build's einsum may sum otherwise, and the numpy code then runs.  The
 * reductions over a column (max over i, the sum whose finiteness gives ok) go in the order
 * i = 0, 1, ... as numpy's reduce over a non-contiguous axis does (the max propagates NaN,
 * as numpy's).
 *
 * The rigour is linear_system's argument (a-priori bounds of non-negative expressions, each
 * rounded once with ck_bound, rounding.h's): nothing here rounds on its own.
 * Included by _bounds.c (after its buffer helpers).
 */
#ifndef CRITERA_KERNEL_KRAWCZYK_H
#define CRITERA_KERNEL_KRAWCZYK_H

#define CK_PS_MAX 8 /* the largest m the compiled solve takes (the wrapper checks) */

/* the data of one solve: K = [Ac, W, M0] (3, m, m, n) and YY = [Y, |Y|] (2, m, m, n)
 * batch-last, s (m, n), D (n), ok (n) of [A]; the right-hand sides b (n, m) and the
 * optional [A'] (n, m, m) batch-first */
typedef struct {
    Py_ssize_t m, n;
    const double *K, *YY, *s, *D;
    const unsigned char *ok;
    double g0, g0u;
    const double *b_lo, *b_hi, *a_lo, *a_hi; /* b_hi NULL: a point b; a_lo NULL: own [A] */
    int a_point, iterations;
} PsSolve;

/* sum_j M[i, j] x[j] of the batch-last M (m, m, n) at column c, numpy's einsum order */
static inline double ps_dot(const double *M, Py_ssize_t m, Py_ssize_t n, Py_ssize_t c,
                            Py_ssize_t i, const double *x) {
    double acc = 0.0;
    for (Py_ssize_t j = 0; j < m; j++) acc = acc + M[(i * m + j) * n + c] * x[j];
    return acc;
}

/* [A'] of column c as PreconditionedSystem._centre_w1 computes it: Ac' and W' (m * m each) */
static void ps_centre_w(const PsSolve *P, Py_ssize_t c, double *Ac, double *W) {
    Py_ssize_t mm = P->m * P->m;
    const double *l = P->a_lo + c * mm, *h = P->a_hi + c * mm;
    for (Py_ssize_t e = 0; e < mm; e++) {
        double ac, w;
        if (P->a_point) {
            ac = l[e];
            w = fabs(l[e]);
        } else {
            ac = l[e] + h[e];
            ac = ac * 0.5;
            w = fabs(ac);
        }
        w = w * P->g0;
        w = w + CK_ATOL;
        if (!P->a_point) w = w + ck_max(h[e] - ac, ac - l[e]);
        Ac[e] = ac;
        W[e] = w;
    }
}

/* _residual for column c: x~ (xt), rc and rr (m each) */
static void ps_residual(const PsSolve *P, Py_ssize_t c, const double *bc, const double *br,
                        double *xt, double *rc, double *rr) {
    Py_ssize_t m = P->m, n = P->n, mm = m * m, N3 = mm * n;
    const double *Y = P->YY, *aY = P->YY + N3;
    double axt[CK_PS_MAX], dc[CK_PS_MAX], w[CK_PS_MAX], p[CK_PS_MAX], q[CK_PS_MAX];
    for (Py_ssize_t i = 0; i < m; i++) xt[i] = ps_dot(Y, m, n, c, i, bc);
    if (P->a_lo == NULL) {
        for (Py_ssize_t i = 0; i < m; i++) axt[i] = fabs(xt[i]);
        for (Py_ssize_t i = 0; i < m; i++) {
            p[i] = ps_dot(P->K, m, n, c, i, xt);
            q[i] = ps_dot(P->K + N3, m, n, c, i, axt);
        }
    } else { /* one refinement step with mid A', then the products with [A'] (column c) */
        double Ac[CK_PS_MAX * CK_PS_MAX], W[CK_PS_MAX * CK_PS_MAX], res[CK_PS_MAX];
        ps_centre_w(P, c, Ac, W);
        for (Py_ssize_t i = 0; i < m; i++) {
            double acc = 0.0;
            for (Py_ssize_t j = 0; j < m; j++) acc = acc + Ac[i * m + j] * xt[j];
            res[i] = bc[i] - acc;
        }
        for (Py_ssize_t i = 0; i < m; i++) xt[i] = xt[i] + ps_dot(Y, m, n, c, i, res);
        for (Py_ssize_t i = 0; i < m; i++) axt[i] = fabs(xt[i]);
        for (Py_ssize_t i = 0; i < m; i++) {
            double a1 = 0.0, a2 = 0.0;
            for (Py_ssize_t j = 0; j < m; j++) {
                a1 = a1 + Ac[i * m + j] * xt[j];
                a2 = a2 + W[i * m + j] * axt[j];
            }
            p[i] = a1;
            q[i] = a2;
        }
    }
    for (Py_ssize_t i = 0; i < m; i++) {
        dc[i] = bc[i] - p[i];
        double wi = fabs(dc[i]) * P->g0u;
        wi = wi + q[i];
        if (br != NULL) wi = wi + br[i];
        w[i] = wi + CK_ATOL;
    }
    for (Py_ssize_t i = 0; i < m; i++) {
        rc[i] = ps_dot(Y, m, n, c, i, dc);
        rr[i] = ck_bound(ps_dot(aY, m, n, c, i, w), (int)(4 * m + 6));
    }
}

/* _radius for column c: the centre xc and the radius R (m each) */
static void ps_radius(const PsSolve *P, Py_ssize_t c, const double *xt, const double *rc,
                      const double *rr, double *xc, double *R) {
    Py_ssize_t m = P->m, n = P->n, N3 = m * m * n;
    double arc[CK_PS_MAX], rho[CK_PS_MAX];
    double delta = 0.0;
    for (Py_ssize_t i = 0; i < m; i++) {
        arc[i] = fabs(rc[i]);
        double v = arc[i] + rr[i];
        delta = i == 0 ? v : ck_max(delta, v);
    }
    delta = delta * P->D[c];
    if (P->iterations < 1) {
        for (Py_ssize_t i = 0; i < m; i++) {
            xc[i] = xt[i];
            R[i] = ck_bound(fabs(xc[i]) * CK_TWO_U + delta, 3);
        }
        return;
    }
    for (Py_ssize_t i = 0; i < m; i++) {
        xc[i] = xt[i] + rc[i];
        R[i] = fabs(xc[i]) * CK_TWO_U;
        rho[i] = P->s[i * n + c] * delta + rr[i];
    }
    if (P->iterations == 1) {
        for (Py_ssize_t i = 0; i < m; i++) R[i] = ck_bound(R[i] + rho[i], 5);
        return;
    }
    for (Py_ssize_t i = 0; i < m; i++) rho[i] = ck_bound(rho[i], 3);
    const double *W = P->K + N3, *M0 = P->K + 2 * N3, *aY = P->YY + N3;
    for (int it = 0; it < P->iterations - 1; it++) {
        double v[CK_PS_MAX], T0[CK_PS_MAX], T1[CK_PS_MAX];
        for (Py_ssize_t i = 0; i < m; i++) v[i] = arc[i] + rho[i];
        for (Py_ssize_t i = 0; i < m; i++) {
            T0[i] = ps_dot(W, m, n, c, i, v) + CK_ATOL;
            T1[i] = ps_dot(M0, m, n, c, i, v);
        }
        for (Py_ssize_t i = 0; i < m; i++) {
            double t = ps_dot(aY, m, n, c, i, T0);
            t = t + T1[i];
            t = t + rr[i];
            rho[i] = ck_min(rho[i], ck_bound(t, (int)(4 * m + 7)));
        }
    }
    for (Py_ssize_t i = 0; i < m; i++) R[i] = ck_bound(R[i] + rho[i], 2);
}

/* PreconditionedSystem.solve for column c with the right-hand side bl (bh NULL: a point
 * b) of m entries: x_lo, x_hi (m each), the entire line where not ok; returns ok */
static int ps_solve_col(const PsSolve *P, Py_ssize_t c, const double *bl, const double *bh,
                        double *x_lo, double *x_hi) {
    Py_ssize_t m = P->m;
    double bc[CK_PS_MAX], br[CK_PS_MAX], xt[CK_PS_MAX], rc[CK_PS_MAX], rr[CK_PS_MAX];
    double xc[CK_PS_MAX], R[CK_PS_MAX];
    if (bh == NULL) {
        for (Py_ssize_t i = 0; i < m; i++) bc[i] = bl[i];
    } else { /* bc in [lo, hi], br: numpy's maximum (nan propagates) */
        for (Py_ssize_t i = 0; i < m; i++) {
            bc[i] = (bl[i] + bh[i]) * 0.5;
            br[i] = ck_max(bh[i] - bc[i], bc[i] - bl[i]);
        }
    }
    ps_residual(P, c, bc, bh == NULL ? NULL : br, xt, rc, rr);
    ps_radius(P, c, xt, rc, rr, xc, R);
    double sum = 0.0;
    for (Py_ssize_t i = 0; i < m; i++) {
        x_lo[i] = xc[i] - R[i];
        x_hi[i] = xc[i] + R[i];
        double a = fabs(xc[i]) + R[i];
        sum = i == 0 ? a : sum + a;
    }
    int ok = P->ok[c] && isfinite(sum);
    if (!ok)
        for (Py_ssize_t i = 0; i < m; i++) {
            x_lo[i] = -INFINITY;
            x_hi[i] = INFINITY;
        }
    return ok;
}

/* PreconditionedSystem.solve over the columns c < N: x_lo, x_hi (N, m) and ok_out (N) */
static void ps_solve(const PsSolve *P, Py_ssize_t N, double *x_lo, double *x_hi,
                     unsigned char *ok_out) {
    Py_ssize_t m = P->m;
    for (Py_ssize_t c = 0; c < N; c++)
        ok_out[c] = (unsigned char)ps_solve_col(P, c, P->b_lo + c * m,
                                                P->b_hi == NULL ? NULL : P->b_hi + c * m,
                                                x_lo + c * m, x_hi + c * m);
}

/* ---------------------------------------------------------------- Python glue */
static int ps_get(PyObject *o, Py_buffer *b, int writable, Py_ssize_t itemsize,
                  const char *fmt) {
    int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(o, b, flags) < 0) return -1;
    if (b->itemsize != itemsize || b->format == NULL || strcmp(b->format, fmt) != 0) {
        PyBuffer_Release(b);
        PyErr_SetString(PyExc_TypeError, "critera kernel: ps_solve: wrong array type");
        return -1;
    }
    return 0;
}

/* ps_solve(m, n, N, iterations, a_point, g0, g0u, K, YY, s, D, ok, b_lo, b_hi, a_lo, a_hi,
 * x_lo, x_hi, ok_out): b_hi, a_lo, a_hi may be None (a point b; the system's own [A]); ok
 * and ok_out bool arrays; see PsSolve for the shapes. */
static PyObject *py_ps_solve(PyObject *self, PyObject *args) {
    PyObject *o[15];
    PsSolve P;
    Py_ssize_t N;
    if (!PyArg_ParseTuple(args, "nnniiddOOOOOOOOOOOO", &P.m, &P.n, &N, &P.iterations,
                          &P.a_point, &P.g0, &P.g0u, &o[0], &o[1], &o[2], &o[3], &o[4],
                          &o[5], &o[6], &o[7], &o[8], &o[9], &o[10], &o[11]))
        return NULL;
    Py_ssize_t m = P.m, n = P.n;
    Py_buffer b[12];
    int got[12] = {0};
    /* K YY s D ok b_lo b_hi a_lo a_hi x_lo x_hi ok_out */
    const Py_ssize_t want[12] = {3 * m * m * n, 2 * m * m * n, m * n, n, n, m * n, m * n,
                                 m * m * n, m * m * n, m * N, m * N, N};
    int fail = !(m >= 1 && m <= CK_PS_MAX && N >= 0 && N <= n);
    for (int j = 0; j < 12 && !fail; j++) {
        if (o[j] == Py_None && (j == 6 || j == 7 || j == 8)) continue;
        int isbool = j == 4 || j == 11;
        if (ps_get(o[j], &b[j], j >= 9, isbool ? 1 : 8, isbool ? "?" : "d") < 0) {
            fail = 2;
            break;
        }
        got[j] = 1;
        if (b[j].len / b[j].itemsize != want[j]) fail = 1;
    }
    if (!fail && (got[7] != got[8])) fail = 1;
    if (fail) {
        for (int j = 0; j < 12; j++)
            if (got[j]) PyBuffer_Release(&b[j]);
        if (fail != 2)
            PyErr_SetString(PyExc_ValueError, "critera kernel: ps_solve: sizes do not fit");
        return NULL;
    }
    P.K = b[0].buf;
    P.YY = b[1].buf;
    P.s = b[2].buf;
    P.D = b[3].buf;
    P.ok = b[4].buf;
    P.b_lo = b[5].buf;
    P.b_hi = got[6] ? b[6].buf : NULL;
    P.a_lo = got[7] ? b[7].buf : NULL;
    P.a_hi = got[8] ? b[8].buf : NULL;
    Py_BEGIN_ALLOW_THREADS
    ps_solve(&P, N, b[9].buf, b[10].buf, b[11].buf);
    Py_END_ALLOW_THREADS
    for (int j = 0; j < 12; j++)
        if (got[j]) PyBuffer_Release(&b[j]);
    Py_RETURN_NONE;
}

#endif
