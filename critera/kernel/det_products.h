/* det_enclosure's two rigorous products in C and the whole enclosure in one pass (the
 * numpy code's floats, checked once at run time by critera.kernel.det before use), with the
 * Python entry points of det.h's functions (critera.kernel.det).  Included by det.h, after
 * _bounds.c's buffer helpers; every bound is moved outward by rounding.h's primitives. */
#ifndef CRITERA_KERNEL_DET_PRODUCTS_H
#define CRITERA_KERNEL_DET_PRODUCTS_H

#include "det.h"

/* The products of det_enclosure (matrix_products.matmul_point_interval): [out] holds Y [A]
 * for the point m x m matrix Y (entry (i, k) at Y[i yi + k yk]) and every A in [A]
 * ((k, j) at [k ak + j aj]), out's (i, j) at [i oi + j oj].  The midpoint-radius form of
 * [A] (_mid_rad), the centre product fl(Y Ac) and the radius terms |Y| Ar and |Y| |Ac| as
 * BLAS's dgemm sums them here: fused multiply-adds in the order of k from 0 (critera.kernel.
 * det checks once that numpy's products are these floats before using them; the error bound
 * of the product holds for any order, with or without FMA), the radius bounded as
 * _radius_bound does with its constants cst = (g, f2, the absolute term), computed in
 * Python, and the centre moved out by it (_center_interval).  fma is exact then rounded
 * once (C99), so ckd_products_hw (the processor's instruction) and ckd_products_sw (libm's)
 * give the same floats. */
#define CKD_PRODUCT_BODY(FMA)                                                                 \
    double Ac[CKD_MAXM * CKD_MAXM], Ar[CKD_MAXM * CKD_MAXM];                                  \
    for (int k = 0; k < m; k++)                                                               \
        for (int j = 0; j < m; j++) {                                                         \
            double l = Al[k * ak + j * aj], h = Ah[k * ak + j * aj];                          \
            double c = 0.5 * l + 0.5 * h, d = ck_max(h - c, c - l);                           \
            Ac[k * m + j] = c;                                                                \
            Ar[k * m + j] = d == 0.0 ? 0.0 : ck_nudge_up_normal(d);                           \
        }                                                                                     \
    for (int i = 0; i < m; i++)                                                               \
        for (int j = 0; j < m; j++) {                                                         \
            double C = 0.0, F = 0.0, F0 = 0.0;                                                \
            for (int k = 0; k < m; k++) {                                                     \
                double y = Y[i * yi + k * yk], ay = fabs(y);                                  \
                C = FMA(y, Ac[k * m + j], C);                                                 \
                F = FMA(ay, Ar[k * m + j], F);                                                \
                F0 = FMA(ay, fabs(Ac[k * m + j]), F0);                                        \
            }                                                                                 \
            double acc = cst[0] * F0;                                                         \
            acc = acc + F;                                                                    \
            double rad = ck_nudge_up_normal(acc * cst[1] + cst[2]);                           \
            double l = ck_nudge_down_normal(C - rad), h = ck_nudge_up_normal(C + rad);        \
            int bad = (l != l) | (h != h);                                                    \
            lo[i * oi + j * oj] = bad ? -INFINITY : l;                                        \
            hi[i * oi + j * oj] = bad ? INFINITY : h;                                         \
        }

#define CKD_PRODUCT_ARGS                                                                      \
    int m, const double *Y, int yi, int yk, const double *Al, const double *Ah, int ak, int aj, \
        const double *cst, double *lo, double *hi, int oi, int oj

static void ckd_product_sw(CKD_PRODUCT_ARGS) { CKD_PRODUCT_BODY(fma) }

#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
__attribute__((target("fma"))) static void ckd_product_hw(CKD_PRODUCT_ARGS) {
    CKD_PRODUCT_BODY(__builtin_fma)
}
static int ckd_have_fma(void) {
    static int have = -1;
    if (have < 0) {
        __builtin_cpu_init();
        have = __builtin_cpu_supports("fma") ? 1 : 0;
    }
    return have;
}
#else
#define ckd_product_hw ckd_product_sw
static int ckd_have_fma(void) { return 0; }
#endif

/* [B] of det_enclosure: XL [PA] (rows of XL and PA by m), then [T] XU as (XU^T [T]^T)^T,
 * as matmul_interval_point computes it. */
static void ckd_products(int m, const double *XL, const double *XU, const double *PAl,
                         const double *PAh, const double *cst, int hw, double *Bl, double *Bh) {
    double Tl[CKD_MAXM * CKD_MAXM], Th[CKD_MAXM * CKD_MAXM];
    if (hw) {
        ckd_product_hw(m, XL, m, 1, PAl, PAh, m, 1, cst, Tl, Th, m, 1);
        ckd_product_hw(m, XU, 1, m, Tl, Th, 1, m, cst, Bl, Bh, 1, m);
    } else {
        ckd_product_sw(m, XL, m, 1, PAl, PAh, m, 1, cst, Tl, Th, m, 1);
        ckd_product_sw(m, XU, 1, m, Tl, Th, 1, m, cst, Bl, Bh, 1, m);
    }
}

/* det_enclosure of one m x m box, the whole of it: preconditioners, products, tail. */
static void ckd_enclosure(int m, const double *A_lo, const double *A_hi, const double *cst,
                          int hw, double *lo, double *hi) {
    double PAl[CKD_MAXM * CKD_MAXM], PAh[CKD_MAXM * CKD_MAXM], XL[CKD_MAXM * CKD_MAXM];
    double XU[CKD_MAXM * CKD_MAXM], Bl[CKD_MAXM * CKD_MAXM], Bh[CKD_MAXM * CKD_MAXM];
    double dg[CKD_MAXM], sign, ok;
    ckd_preconditioners(m, A_lo, A_hi, PAl, PAh, &sign, XL, XU, dg, &ok);
    ckd_products(m, XL, XU, PAl, PAh, cst, hw, Bl, Bh);
    ckd_enclosure_tail(m, Bl, Bh, A_lo, A_hi, sign, dg, ok != 0.0, lo, hi);
}

/* det_products(n, m, XL, XU, PA_lo, PA_hi, cst, B_lo, B_hi[, hw]): ckd_products of each of
 * n boxes (n, m, m); cst the three constants of the radius; hw 0: libm's fma (the tests
 * compare the two), otherwise the processor's where it has one. */
static PyObject *py_det_products(PyObject *s, PyObject *args) {
    PyObject *o[7];
    Py_ssize_t n, m;
    int hw = -1;
    if (!PyArg_ParseTuple(args, "nnOOOOOOO|i", &n, &m, &o[0], &o[1], &o[2], &o[3], &o[4], &o[5],
                          &o[6], &hw))
        return NULL;
    Buffers B = {.got = 0};
    if (get_all(o, 7, 5, &B) < 0) return NULL;
    Py_ssize_t q = n * m * m;
    const Py_ssize_t want[7] = {q, q, q, q, 3, q, q};
    if (sizes_fit(&B, want, 7, (m >= 1 && m <= CKD_MAXM) ? n : -1,
                  "critera kernel: det_products: sizes do not fit") < 0)
        return NULL;
    double *d[7];
    for (int j = 0; j < 7; j++) d[j] = B.b[j].buf;
    hw = hw < 0 ? ckd_have_fma() : (hw && ckd_have_fma());
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t i = 0; i < n; i++) {
        Py_ssize_t o2 = i * m * m;
        ckd_products((int)m, d[0] + o2, d[1] + o2, d[2] + o2, d[3] + o2, d[4], hw, d[5] + o2,
                     d[6] + o2);
    }
    Py_END_ALLOW_THREADS
    release(&B);
    Py_RETURN_NONE;
}

/* det_enclosure(n, m, A_lo, A_hi, cst, out_lo, out_hi): ckd_enclosure of each of n boxes. */
static PyObject *py_det_enclosure(PyObject *s, PyObject *args) {
    PyObject *o[5];
    Py_ssize_t n, m;
    if (!PyArg_ParseTuple(args, "nnOOOOO", &n, &m, &o[0], &o[1], &o[2], &o[3], &o[4]))
        return NULL;
    Buffers B = {.got = 0};
    if (get_all(o, 5, 3, &B) < 0) return NULL;
    const Py_ssize_t want[5] = {n * m * m, n * m * m, 3, n, n};
    if (sizes_fit(&B, want, 5, (m >= 1 && m <= CKD_MAXM) ? n : -1,
                  "critera kernel: det_enclosure: sizes do not fit") < 0)
        return NULL;
    const double *Al = B.b[0].buf, *Ah = B.b[1].buf, *cst = B.b[2].buf;
    double *lo = B.b[3].buf, *hi = B.b[4].buf;
    int hw = ckd_have_fma();
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t i = 0; i < n; i++)
        ckd_enclosure((int)m, Al + i * m * m, Ah + i * m * m, cst, hw, &lo[i], &hi[i]);
    Py_END_ALLOW_THREADS
    release(&B);
    Py_RETURN_NONE;
}

#define CKD_METHODS                                                                          \
    {"det_tail", py_det_tail, METH_VARARGS,                                                  \
     "det_tail(n, m, B_lo, B_hi, A_lo, A_hi, sign, dg, xu_ok, out_lo, out_hi): the interval\n" \
     "part of det_enclosure after its preconditioners and products, for n boxes (det.h)."},  \
    {"det_ige", py_det_ige, METH_VARARGS,                                                    \
     "det_ige(n, m, lo, hi, pivot, out_lo, out_hi, early): interval Gaussian elimination's\n" \
     "determinant (determinant._ige_det) of n interval matrices (det.h)."},                  \
    {"det_hadamard", py_det_hadamard, METH_VARARGS,                                          \
     "det_hadamard(n, m, lo, hi, out): Hadamard's bound (determinant.hadamard_bound) of n\n"  \
     "interval matrices (det.h)."},                                                      \
    {"det_preconditioners", py_det_preconditioners, METH_VARARGS,                            \
     "det_preconditioners(n, m, A_lo, A_hi, PA_lo, PA_hi, sign, XL, XU, dg, xu_ok): the point\n"\
     "preconditioners of det_enclosure and the permuted boxes, for n boxes (det.h)."},       \
    {"det_products", py_det_products, METH_VARARGS,                                          \
     "det_products(n, m, XL, XU, PA_lo, PA_hi, cst, B_lo, B_hi[, hw]): det_enclosure's\n"  \
     "rigorous products [B] of XL [PA] XU, for n boxes (det.h)."},                                     \
    {"det_enclosure", py_det_enclosure, METH_VARARGS,                                        \
     "det_enclosure(n, m, A_lo, A_hi, cst, out_lo, out_hi): det_enclosure of n boxes in one\n"\
     "pass (det.h)."},

#endif
