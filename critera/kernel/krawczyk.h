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

/* The columns are taken PS_BL at a time, each operation done for the block's columns in
 * turn (so that the compiler interleaves them): every column sees the same operations in
 * the same order as alone.  Block arrays hold entry i of column c0 + k at [i * PS_BL + k]. */
#define PS_BL 8

/* out[i][k] = sum_j M[i, j] x[j][k] of the batch-last M (m, m, n), columns c0 + k < c0 + nb,
 * in numpy's einsum order (from 0.0, j = 0, 1, ...) */
static inline void ps_dots(const double *M, Py_ssize_t m, Py_ssize_t n, Py_ssize_t c0, int nb,
                           const double *x, double *out) {
    if (nb == PS_BL) { /* a full block: a fixed trip count, which the compiler unrolls */
        for (Py_ssize_t i = 0; i < m; i++) {
            double acc[PS_BL] = {0.0};
            for (Py_ssize_t j = 0; j < m; j++) {
                const double *row = M + (i * m + j) * n + c0, *xj = x + j * PS_BL;
                for (int k = 0; k < PS_BL; k++) acc[k] = acc[k] + row[k] * xj[k];
            }
            for (int k = 0; k < PS_BL; k++) out[i * PS_BL + k] = acc[k];
        }
        return;
    }
    for (Py_ssize_t i = 0; i < m; i++) {
        double acc[PS_BL] = {0.0};
        for (Py_ssize_t j = 0; j < m; j++) {
            const double *row = M + (i * m + j) * n + c0, *xj = x + j * PS_BL;
            for (int k = 0; k < nb; k++) acc[k] = acc[k] + row[k] * xj[k];
        }
        for (int k = 0; k < PS_BL; k++) out[i * PS_BL + k] = acc[k];
    }
}

/* the same with a block matrix M[(i * m + j) * PS_BL + k] (the [A'] of the block) */
static inline void ps_dots_local(const double *M, Py_ssize_t m, int nb, const double *x,
                                 double *out) {
    for (Py_ssize_t i = 0; i < m; i++) {
        double acc[PS_BL] = {0.0};
        for (Py_ssize_t j = 0; j < m; j++) {
            const double *row = M + (i * m + j) * PS_BL, *xj = x + j * PS_BL;
            for (int k = 0; k < nb; k++) acc[k] = acc[k] + row[k] * xj[k];
        }
        for (int k = 0; k < PS_BL; k++) out[i * PS_BL + k] = acc[k];
    }
}

/* [A'] of the block's columns as PreconditionedSystem._centre_w1 computes it: Ac' and W' */
static void ps_centre_w(const PsSolve *P, Py_ssize_t c0, int nb, double *Ac, double *W) {
    Py_ssize_t mm = P->m * P->m;
    for (int k = 0; k < nb; k++) {
        const double *l = P->a_lo + (c0 + k) * mm, *h = P->a_hi + (c0 + k) * mm;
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
            Ac[e * PS_BL + k] = ac;
            W[e * PS_BL + k] = w;
        }
    }
}

#define PS_FOR(i, k) \
    for (Py_ssize_t i = 0; i < m; i++) \
        for (int k = 0; k < nb; k++)
#define PS_AT(a, i, k) a[(i) * PS_BL + (k)]

/* _residual for the block: x~ (xt), rc and rr */
static void ps_residual(const PsSolve *P, Py_ssize_t c0, int nb, const double *bc,
                        const double *br, double *xt, double *rc, double *rr) {
    Py_ssize_t m = P->m, n = P->n, N3 = m * m * n;
    const double *Y = P->YY, *aY = P->YY + N3;
    double axt[CK_PS_MAX * PS_BL], dc[CK_PS_MAX * PS_BL], w[CK_PS_MAX * PS_BL];
    double p[CK_PS_MAX * PS_BL], q[CK_PS_MAX * PS_BL];
    ps_dots(Y, m, n, c0, nb, bc, xt);
    if (P->a_lo == NULL) {
        PS_FOR(i, k) PS_AT(axt, i, k) = fabs(PS_AT(xt, i, k));
        ps_dots(P->K, m, n, c0, nb, xt, p);
        ps_dots(P->K + N3, m, n, c0, nb, axt, q);
    } else { /* one refinement step with mid A', then the products with [A'] */
        double Ac[CK_PS_MAX * CK_PS_MAX * PS_BL], W[CK_PS_MAX * CK_PS_MAX * PS_BL];
        double res[CK_PS_MAX * PS_BL];
        ps_centre_w(P, c0, nb, Ac, W);
        ps_dots_local(Ac, m, nb, xt, p);
        PS_FOR(i, k) PS_AT(res, i, k) = PS_AT(bc, i, k) - PS_AT(p, i, k);
        ps_dots(Y, m, n, c0, nb, res, q);
        PS_FOR(i, k) PS_AT(xt, i, k) = PS_AT(xt, i, k) + PS_AT(q, i, k);
        PS_FOR(i, k) PS_AT(axt, i, k) = fabs(PS_AT(xt, i, k));
        ps_dots_local(Ac, m, nb, xt, p);
        ps_dots_local(W, m, nb, axt, q);
    }
    PS_FOR(i, k) {
        double d = PS_AT(bc, i, k) - PS_AT(p, i, k);
        double wi = fabs(d) * P->g0u;
        wi = wi + PS_AT(q, i, k);
        if (br != NULL) wi = wi + PS_AT(br, i, k);
        PS_AT(dc, i, k) = d;
        PS_AT(w, i, k) = wi + CK_ATOL;
    }
    ps_dots(Y, m, n, c0, nb, dc, rc);
    ps_dots(aY, m, n, c0, nb, w, rr);
    PS_FOR(i, k) PS_AT(rr, i, k) = ck_bound(PS_AT(rr, i, k), (int)(4 * m + 6));
}

/* _radius for the block: the centre xc and the radius R */
static void ps_radius(const PsSolve *P, Py_ssize_t c0, int nb, const double *xt,
                      const double *rc, const double *rr, double *xc, double *R) {
    Py_ssize_t m = P->m, n = P->n, N3 = m * m * n;
    double arc[CK_PS_MAX * PS_BL], rho[CK_PS_MAX * PS_BL], delta[PS_BL] = {0.0};
    PS_FOR(i, k) {
        PS_AT(arc, i, k) = fabs(PS_AT(rc, i, k));
        double v = PS_AT(arc, i, k) + PS_AT(rr, i, k);
        delta[k] = i == 0 ? v : ck_max(delta[k], v);
    }
    for (int k = 0; k < nb; k++) delta[k] = delta[k] * P->D[c0 + k];
    if (P->iterations < 1) {
        PS_FOR(i, k) {
            PS_AT(xc, i, k) = PS_AT(xt, i, k);
            PS_AT(R, i, k) = ck_bound(fabs(PS_AT(xc, i, k)) * CK_TWO_U + delta[k], 3);
        }
        return;
    }
    PS_FOR(i, k) {
        PS_AT(xc, i, k) = PS_AT(xt, i, k) + PS_AT(rc, i, k);
        PS_AT(R, i, k) = fabs(PS_AT(xc, i, k)) * CK_TWO_U;
        PS_AT(rho, i, k) = P->s[i * n + c0 + k] * delta[k] + PS_AT(rr, i, k);
    }
    if (P->iterations == 1) {
        PS_FOR(i, k) PS_AT(R, i, k) = ck_bound(PS_AT(R, i, k) + PS_AT(rho, i, k), 5);
        return;
    }
    PS_FOR(i, k) PS_AT(rho, i, k) = ck_bound(PS_AT(rho, i, k), 3);
    const double *W = P->K + N3, *M0 = P->K + 2 * N3, *aY = P->YY + N3;
    for (int it = 0; it < P->iterations - 1; it++) {
        double v[CK_PS_MAX * PS_BL], T0[CK_PS_MAX * PS_BL], T1[CK_PS_MAX * PS_BL];
        double t[CK_PS_MAX * PS_BL];
        PS_FOR(i, k) PS_AT(v, i, k) = PS_AT(arc, i, k) + PS_AT(rho, i, k);
        ps_dots(W, m, n, c0, nb, v, T0);
        ps_dots(M0, m, n, c0, nb, v, T1);
        PS_FOR(i, k) PS_AT(T0, i, k) = PS_AT(T0, i, k) + CK_ATOL;
        ps_dots(aY, m, n, c0, nb, T0, t);
        PS_FOR(i, k) {
            double u = PS_AT(t, i, k) + PS_AT(T1, i, k);
            u = u + PS_AT(rr, i, k);
            PS_AT(rho, i, k) = ck_min(PS_AT(rho, i, k), ck_bound(u, (int)(4 * m + 7)));
        }
    }
    PS_FOR(i, k) PS_AT(R, i, k) = ck_bound(PS_AT(R, i, k) + PS_AT(rho, i, k), 2);
}

/* PreconditionedSystem.solve for the columns c0 + k, k < nb <= PS_BL, with the right-hand
 * sides bl (bh NULL: point ones) as rows [k * m + i]: x_lo, x_hi in the same layout, the
 * entire line where not ok, and ok[k] */
static void ps_solve_block(const PsSolve *P, Py_ssize_t c0, int nb, const double *bl,
                           const double *bh, double *x_lo, double *x_hi, unsigned char *ok) {
    Py_ssize_t m = P->m;
    double bc[CK_PS_MAX * PS_BL], br[CK_PS_MAX * PS_BL], xt[CK_PS_MAX * PS_BL];
    double rc[CK_PS_MAX * PS_BL], rr[CK_PS_MAX * PS_BL], xc[CK_PS_MAX * PS_BL];
    double R[CK_PS_MAX * PS_BL];
    PS_FOR(i, k) {
        double l = bl[k * m + i];
        if (bh == NULL) {
            PS_AT(bc, i, k) = l;
        } else { /* bc in [lo, hi], br: numpy's maximum (nan propagates) */
            double h = bh[k * m + i], c = (l + h) * 0.5;
            PS_AT(bc, i, k) = c;
            PS_AT(br, i, k) = ck_max(h - c, c - l);
        }
    }
    ps_residual(P, c0, nb, bc, bh == NULL ? NULL : br, xt, rc, rr);
    ps_radius(P, c0, nb, xt, rc, rr, xc, R);
    for (int k = 0; k < nb; k++) {
        double sum = 0.0;
        for (Py_ssize_t i = 0; i < m; i++) {
            double c = PS_AT(xc, i, k), r = PS_AT(R, i, k);
            x_lo[k * m + i] = c - r;
            x_hi[k * m + i] = c + r;
            double a = fabs(c) + r;
            sum = i == 0 ? a : sum + a;
        }
        int good = P->ok[c0 + k] && isfinite(sum);
        ok[k] = (unsigned char)good;
        if (!good)
            for (Py_ssize_t i = 0; i < m; i++) {
                x_lo[k * m + i] = -INFINITY;
                x_hi[k * m + i] = INFINITY;
            }
    }
}

/* PreconditionedSystem.solve over the columns c < N: x_lo, x_hi (N, m) and ok_out (N) */
static void ps_solve(const PsSolve *P, Py_ssize_t N, double *x_lo, double *x_hi,
                     unsigned char *ok_out) {
    Py_ssize_t m = P->m;
    for (Py_ssize_t c0 = 0; c0 < N; c0 += PS_BL) {
        int nb = (int)(N - c0 < PS_BL ? N - c0 : PS_BL);
        ps_solve_block(P, c0, nb, P->b_lo + c0 * m, P->b_hi == NULL ? NULL : P->b_hi + c0 * m,
                       x_lo + c0 * m, x_hi + c0 * m, ok_out + c0);
    }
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
