/* The derivative magnitudes of tau's mean-value form over a batch of boxes in one call
 * (critera.kinematics.leg_forces.dtau_magnitude, the numpy reference, with its interval
 * matrix-vector product critera.intervals.matrix_products.matvec_interval_interval and the
 * solve of krawczyk.h): per box and leg max|tau'|, max|sigma'| and max|rho'|, from the
 * enclosures of the derivatives of the 42 forms, of the wrench (or a zero derivative), of
 * sigma, rho and 1/(2 rho), by the same binary64 operations as the numpy code: the same
 * floats (the signs of zero bounds of the interval sums and products aside, as the kernel's
 * interval_add / interval_mul, which the magnitudes do not see), so the same magnitudes,
 * and the guarantee of that function (each magnitude bounds the derivative over the box).
 *
 * The product [dM] [s] is matmul_interval_interval's midpoint-radius form: the centre, the
 * radius bound of _radius_bound and the outward rounding of _center_interval (rounding.h's
 * ck_nudge_*_normal), NaN bounds replaced by the entire line.  Its four float products
 * (n, 6, 6) @ (n, 6, 1) are numpy's matmul, which calls BLAS: the order below,
 * ((p0 + p2) + (p1 + p3)) + fma(a4, x4, p5) with p_j = fl(a_j x_j), is the one of the
 * OpenBLAS kernel numpy 2.4's wheels use on x86-64 (AVX2); critera.kernel.tau checks the
 * whole function against the numpy code once per process, on boxes of several batch sizes
 * with special values, before it uses it: another BLAS, or this one on
 * another processor, may sum otherwise, and the numpy code then runs.  Nothing here rounds
 * outward on its own: every outward step is rounding.h's.  Included by _bounds.c after
 * krawczyk.h.
 */
#ifndef CRITERA_KERNEL_TAU_H
#define CRITERA_KERNEL_TAU_H

/* a . x of length 6 in the BLAS order above */
static inline double tau_blas_dot6(const double *a, const double *x) {
    double p0 = a[0] * x[0], p1 = a[1] * x[1], p2 = a[2] * x[2], p3 = a[3] * x[3];
    double p5 = a[5] * x[5];
    return ((p0 + p2) + (p1 + p3)) + fma(a[4], x[4], p5);
}

/* matrix_products._mid_rad of one interval */
static inline void tau_mid_rad(double lo, double hi, double *c, double *r) {
    double cc = 0.5 * lo + 0.5 * hi;
    double d = ck_max(hi - cc, cc - lo);
    *c = cc;
    *r = d == 0.0 ? 0.0 : ck_nudge_up_normal(d);
}

/* matvec_interval_interval of the 6x6 [A] (row-major lo/hi) and [x] (6): [y] (6) */
static void tau_matvec(const double *Al, const double *Ah, const double *xl, const double *xh,
                       double g, double f2, double tiny_term, double *yl, double *yh) {
    double Ac[36], Ar[36], aAc[36], xc[6], xr[6], axc[6], t[6];
    for (int e = 0; e < 36; e++) {
        tau_mid_rad(Al[e], Ah[e], &Ac[e], &Ar[e]);
        aAc[e] = fabs(Ac[e]);
    }
    for (int j = 0; j < 6; j++) {
        tau_mid_rad(xl[j], xh[j], &xc[j], &xr[j]);
        axc[j] = fabs(xc[j]);
        t[j] = ck_nudge_up_normal(axc[j] + xr[j]);
    }
    for (int i = 0; i < 6; i++) {
        double C = tau_blas_dot6(Ac + 6 * i, xc);
        double F0 = tau_blas_dot6(aAc + 6 * i, axc);
        double F1 = tau_blas_dot6(aAc + 6 * i, xr);
        double F2 = tau_blas_dot6(Ar + 6 * i, t);
        double acc = g * F0;
        acc = acc + F1;
        acc = acc + F2;
        double rad = ck_nudge_up_normal(acc * f2 + tiny_term);
        double lo = ck_nudge_down_normal(C - rad), hi = ck_nudge_up_normal(C + rad);
        if (lo != lo || hi != hi) {
            lo = -INFINITY;
            hi = INFINITY;
        }
        yl[i] = lo;
        yh[i] = hi;
    }
}

static inline double tau_mag(double lo, double hi) { return ck_max(fabs(lo), fabs(hi)); }

/* the inputs of dtau_magnitude for n boxes: d (n, 7, 6), dW (n, 6) or NULL, s, rho, hinv
 * (the enclosure of 1/(2 rho)) (n, 6); the system P (its own [A], no A') */
typedef struct {
    const double *d_lo, *d_hi, *w_lo, *w_hi, *s_lo, *s_hi, *r_lo, *r_hi, *h_lo, *h_hi;
    double g, f2, tiny_term;
} TauIn;

/* dtau_magnitude for the boxes c0 + k, k < nb <= PS_BL: mt, ms, mr (rows of 6) */
static void tau_dmag_block(const PsSolve *P, const TauIn *T, Py_ssize_t c0, int nb,
                           double *mt, double *ms, double *mr) {
    double bl[6 * PS_BL], bh[6 * PS_BL], xl[6 * PS_BL], xh[6 * PS_BL];
    unsigned char ok[PS_BL];
    for (int k = 0; k < nb; k++) {
        Py_ssize_t c = c0 + k;
        double yl[6], yh[6];
        tau_matvec(T->d_lo + 42 * c, T->d_hi + 42 * c, T->s_lo + 6 * c, T->s_hi + 6 * c, T->g,
                   T->f2, T->tiny_term, yl, yh);
        for (int i = 0; i < 6; i++) {
            if (T->w_lo == NULL) { /* b = -[y] */
                bl[6 * k + i] = -yh[i];
                bh[6 * k + i] = -yl[i];
            } else { /* b = [dW] - [y] = [dW] + (-[y]) */
                ck_interval_add(T->w_lo[6 * c + i], T->w_hi[6 * c + i], -yh[i] + 0.0,
                                -yl[i] + 0.0, &bl[6 * k + i], &bh[6 * k + i]);
            }
        }
    }
    ps_solve_block(P, c0, nb, bl, bh, xl, xh, ok);
    for (int k = 0; k < nb; k++) {
        Py_ssize_t c = c0 + k;
        const double *dl = T->d_lo + 42 * c, *dh = T->d_hi + 42 * c;
        for (int i = 0; i < 6; i++) {
            double drl, drh, al, ah, bl2, bh2, tl, th;
            Py_ssize_t e = 6 * c + i;
            ck_interval_mul(dl[36 + i], dh[36 + i], T->h_lo[e], T->h_hi[e], &drl, &drh);
            ck_interval_mul(drl, drh, T->s_lo[e], T->s_hi[e], &al, &ah);
            ck_interval_mul(T->r_lo[e], T->r_hi[e], xl[6 * k + i], xh[6 * k + i], &bl2, &bh2);
            ck_interval_add(al, ah, bl2, bh2, &tl, &th);
            mt[e] = tau_mag(tl, th);
            ms[e] = tau_mag(xl[6 * k + i], xh[6 * k + i]);
            mr[e] = tau_mag(drl, drh);
        }
    }
}

/* tau_dmag(n, g, f2, tiny_term, K, YY, s, D, ok, g0, g0u, d_lo, d_hi, w_lo, w_hi, s_lo,
 * s_hi, r_lo, r_hi, h_lo, h_hi, mt, ms, mr): w_lo, w_hi None for a zero derivative of the
 * wrench; the system's data as for ps_solve (m = 6, n columns, own [A], one iteration). */
static PyObject *py_tau_dmag(PyObject *self, PyObject *args) {
    PyObject *o[20];
    PsSolve P;
    TauIn T;
    Py_ssize_t n, ncol;
    if (!PyArg_ParseTuple(args, "nnddddd" "OOOOO" "OOOOOOOOOO" "OOO", &n, &ncol, &T.g, &T.f2,
                          &T.tiny_term, &P.g0, &P.g0u, &o[0], &o[1], &o[2], &o[3], &o[4],
                          &o[5], &o[6], &o[7], &o[8], &o[9], &o[10], &o[11], &o[12], &o[13],
                          &o[14], &o[15], &o[16], &o[17]))
        return NULL;
    Py_buffer b[18];
    int got[18] = {0};
    /* K YY s D ok | d_lo d_hi w_lo w_hi s_lo s_hi r_lo r_hi h_lo h_hi | mt ms mr */
    const Py_ssize_t want[18] = {108 * ncol, 72 * ncol, 6 * ncol, ncol, ncol, 42 * n, 42 * n,
                                 6 * n, 6 * n, 6 * n, 6 * n, 6 * n, 6 * n, 6 * n, 6 * n,
                                 6 * n, 6 * n, 6 * n};
    int fail = !(n >= 0 && n <= ncol);
    for (int j = 0; j < 18 && !fail; j++) {
        if (o[j] == Py_None && (j == 7 || j == 8)) continue;
        int isbool = j == 4;
        if (ps_get(o[j], &b[j], j >= 15, isbool ? 1 : 8, isbool ? "?" : "d") < 0) {
            fail = 2;
            break;
        }
        got[j] = 1;
        if (b[j].len / b[j].itemsize != want[j]) fail = 1;
    }
    if (!fail && got[7] != got[8]) fail = 1;
    if (fail) {
        for (int j = 0; j < 18; j++)
            if (got[j]) PyBuffer_Release(&b[j]);
        if (fail != 2)
            PyErr_SetString(PyExc_ValueError, "critera kernel: tau_dmag: sizes do not fit");
        return NULL;
    }
    P.m = 6;
    P.n = ncol;
    P.K = b[0].buf;
    P.YY = b[1].buf;
    P.s = b[2].buf;
    P.D = b[3].buf;
    P.ok = b[4].buf;
    P.b_lo = P.b_hi = P.a_lo = P.a_hi = NULL;
    P.a_point = 0;
    P.iterations = 1;
    T.d_lo = b[5].buf;
    T.d_hi = b[6].buf;
    T.w_lo = got[7] ? b[7].buf : NULL;
    T.w_hi = got[8] ? b[8].buf : NULL;
    T.s_lo = b[9].buf;
    T.s_hi = b[10].buf;
    T.r_lo = b[11].buf;
    T.r_hi = b[12].buf;
    T.h_lo = b[13].buf;
    T.h_hi = b[14].buf;
    double *mt = b[15].buf, *ms = b[16].buf, *mr = b[17].buf;
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t c0 = 0; c0 < n; c0 += PS_BL)
        tau_dmag_block(&P, &T, c0, (int)(n - c0 < PS_BL ? n - c0 : PS_BL), mt, ms, mr);
    Py_END_ALLOW_THREADS
    for (int j = 0; j < 18; j++)
        if (got[j]) PyBuffer_Release(&b[j]);
    Py_RETURN_NONE;
}

#endif
