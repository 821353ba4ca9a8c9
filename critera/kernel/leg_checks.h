/* The cheap lower bounds of the legs' point checks (critera.builtin.leg_points, whose numpy
 * code is the reference): for each pose and pair of legs, the slab and line tests of
 * _pairs_clear_chunk, and for each pose and leg, the cylinder test of _cylinder_clear.  Each
 * writes 1.0 where its test proves the pair (leg) clear of its need and 0.0 elsewhere, by the
 * same floating-point operations in the same order as the numpy code (one binary64
 * operation each, no contraction: the same floats; NaN propagates through min and max as
 * in numpy, and a comparison with NaN proves nothing).  These are point checks, not
 * bounds: nothing here is rounded outward; the needs come with their margin (PRE_MARGIN,
 * applied by the caller), which covers the tests' own rounding.  Then the legs' boxes over
 * boxes of poses and the distances between them: bounds, rounded by rounding.h.  Included
 * by _bounds.c after its buffer helpers.
 */
#ifndef CRITERA_KERNEL_LEG_CHECKS_H
#define CRITERA_KERNEL_LEG_CHECKS_H

/* numpy's minimum / maximum: NaN if either is NaN */
static inline double lc_min(double a, double b) {
    return (a != a || b != b) ? a + b : (a < b ? a : b);
}
static inline double lc_max(double a, double b) {
    return (a != a || b != b) ? a + b : (a > b ? a : b);
}
static inline double lc_clip(double x, double lo, double hi) { return lc_min(lc_max(x, lo), hi); }

/* AB (n, 6, 3), rho (n, 6), A (6, 3); per pair p (15): legs pi[p] < pj[p] (as doubles),
 * the slab's direction u (15, 3), u.A_i, u.A_j (15,), need_m (15,); slack: the cross
 * product's allowance per unit of rho_i rho_j; out (n, 15). */
static void pair_tests(Py_ssize_t n, const double *AB, const double *rho, const double *A,
                       const double *pij, const double *u, const double *uAi, const double *uAj,
                       const double *need_m, double slack_rel, double *out) {
    for (Py_ssize_t k = 0; k < n; k++) {
        const double *ab = AB + 18 * k, *rh = rho + 6 * k;
        for (int p = 0; p < 15; p++) {
            int i = (int)pij[2 * p], j = (int)pij[2 * p + 1];
            double u0 = u[3 * p], u1 = u[3 * p + 1];
            double pb_i = ab[3 * i] * u0 + ab[3 * i + 1] * u1 + uAi[p];
            double pb_j = ab[3 * j] * u0 + ab[3 * j + 1] * u1 + uAj[p];
            double gap = lc_max(lc_min(uAj[p], pb_j) - lc_max(uAi[p], pb_i),
                                lc_min(uAi[p], pb_i) - lc_max(uAj[p], pb_j));
            double m = need_m[p];
            if (gap >= m) { out[15 * k + p] = 1.0; continue; }
            const double *d1 = ab + 3 * i, *d2 = ab + 3 * j;
            double r0 = A[3 * i] - A[3 * j], r1 = A[3 * i + 1] - A[3 * j + 1],
                   r2 = A[3 * i + 2] - A[3 * j + 2];
            double c0 = d1[1] * d2[2] - d1[2] * d2[1], c1 = d1[2] * d2[0] - d1[0] * d2[2],
                   c2 = d1[0] * d2[1] - d1[1] * d2[0];
            double dot = fabs(c0 * r0 + c1 * r1 + c2 * r2);
            double norm = sqrt(c0 * c0 + c1 * c1 + c2 * c2);
            double slack = slack_rel * rh[i] * rh[j];
            double r_len = sqrt(r0 * r0 + r1 * r1 + r2 * r2);
            out[15 * k + p] = (dot - slack * r_len) >= m * (norm + slack) ? 1.0 : 0.0;
        }
    }
}

/* AB (n, 6, 3), A (6, 3), C and w (nc, 3), nc = 1 or n; need_m (6,); the cylinder's
 * radius and axial extent [start, stop]; out (n, 6). */
static void cylinder_tests(Py_ssize_t n, const double *AB, const double *A, const double *C,
                           const double *w, int per_pose, const double *need_m, double radius,
                           double start, double stop, double *out) {
    for (Py_ssize_t k = 0; k < n; k++) {
        const double *c = C + (per_pose ? 3 * k : 0), *ww = w + (per_pose ? 3 * k : 0);
        for (int i = 0; i < 6; i++) {
            double xB[3], xA[3], vB[3], e[3];
            for (int q = 0; q < 3; q++) {
                xB[q] = (A[3 * i + q] + AB[18 * k + 3 * i + q]) - c[q];
                xA[q] = A[3 * i + q] - c[q];
            }
            double h0 = xB[0] * ww[0] + xB[1] * ww[1] + xB[2] * ww[2];
            double h1 = xA[0] * ww[0] + xA[1] * ww[1] + xA[2] * ww[2];
            double m = need_m[i];
            double lo_h = start - m, hi_h = stop + m;
            int apart = (lc_max(h0, h1) < lo_h) || (lc_min(h0, h1) > hi_h);
            double dh = h1 - h0;
            double sa = (lo_h - h0) / dh, sb = (hi_h - h0) / dh;
            double s_lo = lc_clip(lc_min(sa, sb), 0.0, 1.0);
            double s_hi = lc_clip(lc_max(sa, sb), 0.0, 1.0);
            for (int q = 0; q < 3; q++) vB[q] = xB[q] - h0 * ww[q];
            for (int q = 0; q < 3; q++) e[q] = (xA[q] - h1 * ww[q]) - vB[q];
            double ee = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
            double ve = vB[0] * e[0] + vB[1] * e[1] + vB[2] * e[2];
            double s = lc_clip(ee > 0 ? -ve / ee : 0.0, s_lo, s_hi);
            double r0 = vB[0] + s * e[0], r1 = vB[1] + s * e[1], r2 = vB[2] + s * e[2];
            double rad = sqrt(r0 * r0 + r1 * r1 + r2 * r2);
            out[6 * k + i] = (apart || rad >= radius + m) ? 1.0 : 0.0;
        }
    }
}

/* pair_tests(n, AB, rho, A, pij, u, uAi, uAj, need_m, slack_rel, out) */
static PyObject *py_pair_tests(PyObject *self, PyObject *args) {
    PyObject *o[9];
    Py_ssize_t n;
    double slack_rel;
    if (!PyArg_ParseTuple(args, "nOOOOOOOOdO", &n, &o[0], &o[1], &o[2], &o[3], &o[4], &o[5],
                          &o[6], &o[7], &slack_rel, &o[8]))
        return NULL;
    Buffers B = {.got = 0};
    if (get_all(o, 9, 8, &B) < 0) return NULL;
    const Py_ssize_t want[9] = {18 * n, 6 * n, 18, 30, 45, 15, 15, 15, 15 * n};
    if (sizes_fit(&B, want, 9, n, "critera kernel: pair_tests: sizes do not fit") < 0) return NULL;
    Py_BEGIN_ALLOW_THREADS
    pair_tests(n, B.b[0].buf, B.b[1].buf, B.b[2].buf, B.b[3].buf, B.b[4].buf, B.b[5].buf,
               B.b[6].buf, B.b[7].buf, slack_rel, B.b[8].buf);
    Py_END_ALLOW_THREADS
    release(&B);
    Py_RETURN_NONE;
}

/* cylinder_tests(n, AB, A, C, w, need_m, radius, start, stop, out) */
static PyObject *py_cylinder_tests(PyObject *self, PyObject *args) {
    PyObject *o[6];
    Py_ssize_t n;
    double radius, start, stop;
    if (!PyArg_ParseTuple(args, "nOOOOOdddO", &n, &o[0], &o[1], &o[2], &o[3], &o[4], &radius,
                          &start, &stop, &o[5]))
        return NULL;
    Buffers B = {.got = 0};
    if (get_all(o, 6, 5, &B) < 0) return NULL;
    Py_ssize_t nc = B.b[2].len / 24;
    if (n < 0 || B.b[0].len / 8 != 18 * n || B.b[1].len / 8 != 18 || B.b[2].len != 24 * nc
        || B.b[3].len != B.b[2].len || (nc != 1 && nc != n) || B.b[4].len / 8 != 6
        || B.b[5].len / 8 != 6 * n) {
        release(&B);
        PyErr_SetString(PyExc_ValueError, "critera kernel: cylinder_tests: sizes do not fit");
        return NULL;
    }
    int per_pose = nc == n && n != 1;
    Py_BEGIN_ALLOW_THREADS
    cylinder_tests(n, B.b[0].buf, B.b[1].buf, B.b[2].buf, B.b[3].buf, per_pose, B.b[4].buf,
                   radius, start, stop, B.b[5].buf);
    Py_END_ALLOW_THREADS
    release(&B);
    Py_RETURN_NONE;
}

/* ---------------------------------------------------------------- boxes (bounds)
 * The legs' boxes and the distances between them over boxes of poses
 * (critera.builtin.leg_gaps: _leg_boxes and box_distance for whole legs, the reference):
 * bounds, moved outward by rounding.h's ck_down / ck_up (np.nextafter bit for bit) where
 * the numpy code steps, so the same floats. */

/* Mlo, Mhi (n, 6, 6): row i's columns 0..2 bound AB_i; A (6, 3); out (n, 6, 3) each:
 * min(A, down(A + down(lo))), max(A, up(A + up(hi))). */
static void leg_boxes(Py_ssize_t n, const double *Mlo, const double *Mhi, const double *A,
                      double *lo, double *hi) {
    for (Py_ssize_t k = 0; k < n; k++)
        for (int i = 0; i < 6; i++)
            for (int q = 0; q < 3; q++) {
                double a = A[3 * i + q];
                Py_ssize_t m = 36 * k + 6 * i + q, o = 18 * k + 3 * i + q;
                lo[o] = lc_min(a, ck_down(a + ck_down(Mlo[m])));
                hi[o] = lc_max(a, ck_up(a + ck_up(Mhi[m])));
            }
}

/* lo, hi (n, 6, 3) the legs' boxes; pij (15, 2); out (n, 15): box_distance of the
 * boxes of each pair's legs. */
static void box_pair_gaps(Py_ssize_t n, const double *lo, const double *hi, const double *pij,
                          double *out) {
    for (Py_ssize_t k = 0; k < n; k++)
        for (int p = 0; p < 15; p++) {
            const double *Plo = lo + 18 * k + 3 * (int)pij[2 * p], *Phi = hi + 18 * k + 3 * (int)pij[2 * p];
            const double *Qlo = lo + 18 * k + 3 * (int)pij[2 * p + 1],
                         *Qhi = hi + 18 * k + 3 * (int)pij[2 * p + 1];
            double sq[3];
            for (int q = 0; q < 3; q++) {
                double g = lc_max(lc_max(ck_down(Qlo[q] - Phi[q]), ck_down(Plo[q] - Qhi[q])), 0.0);
                sq[q] = lc_max(ck_down(g * g), 0.0);
            }
            double total = ck_down(ck_down(sq[0] + sq[1]) + sq[2]);
            double d = lc_max(ck_down(sqrt(total)), 0.0);
            out[15 * k + p] = d != d ? 0.0 : d;
        }
}

/* leg_boxes(n, Mlo, Mhi, A, out_lo, out_hi) */
static PyObject *py_leg_boxes(PyObject *self, PyObject *args) {
    PyObject *o[5];
    Py_ssize_t n;
    if (!PyArg_ParseTuple(args, "nOOOOO", &n, &o[0], &o[1], &o[2], &o[3], &o[4])) return NULL;
    Buffers B = {.got = 0};
    if (get_all(o, 5, 3, &B) < 0) return NULL;
    const Py_ssize_t want[5] = {36 * n, 36 * n, 18, 18 * n, 18 * n};
    if (sizes_fit(&B, want, 5, n, "critera kernel: leg_boxes: sizes do not fit") < 0) return NULL;
    Py_BEGIN_ALLOW_THREADS
    leg_boxes(n, B.b[0].buf, B.b[1].buf, B.b[2].buf, B.b[3].buf, B.b[4].buf);
    Py_END_ALLOW_THREADS
    release(&B);
    Py_RETURN_NONE;
}

/* box_pair_gaps(n, lo, hi, pij, out) */
static PyObject *py_box_pair_gaps(PyObject *self, PyObject *args) {
    PyObject *o[4];
    Py_ssize_t n;
    if (!PyArg_ParseTuple(args, "nOOOO", &n, &o[0], &o[1], &o[2], &o[3])) return NULL;
    Buffers B = {.got = 0};
    if (get_all(o, 4, 3, &B) < 0) return NULL;
    const Py_ssize_t want[4] = {18 * n, 18 * n, 30, 15 * n};
    if (sizes_fit(&B, want, 4, n, "critera kernel: box_pair_gaps: sizes do not fit") < 0) return NULL;
    Py_BEGIN_ALLOW_THREADS
    box_pair_gaps(n, B.b[0].buf, B.b[1].buf, B.b[2].buf, B.b[3].buf);
    Py_END_ALLOW_THREADS
    release(&B);
    Py_RETURN_NONE;
}

#endif
