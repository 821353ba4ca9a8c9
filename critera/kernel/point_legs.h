/* The point kinematics' leg vectors in floats (critera.kinematics.point.PointContext, whose
 * numpy code is the reference): R b_i, the leg vectors C + R b_i - A_i, their lengths and
 * the rows of M, by the same binary64 operations in the same order as the numpy calls they
 * replace (no contraction: the same floats, signed zeros, infinities and NaNs included).
 * Point values, not bounds: nothing here is rounded outward, and nothing calls rounding.h.
 *
 * The orders, as numpy 2's loops on a baseline SIMD build compute them:
 * - einsum("njk,ik->nij", R, b) (both C-contiguous): the contraction over k is a two-lane
 *   multiply-add, lane 0 = (0 + p0) + p2, lane 1 = (0 + p1) + 0, summed lane 0 + lane 1
 *   and added to the zeroed output: 0 + ((p0 + p2) + p1) up to the zeros' signs, which the
 *   code below follows exactly; critera.kernel.points checks it against numpy's einsum
 *   before it uses it (another build's einsum may sum otherwise: the numpy code then runs);
 * - norm(x, axis=-1) = sqrt(add.reduce(x * x)): (x0 x0 + x1 x1) + x2 x2;
 * - cross(a, b): a1 b2 - a2 b1, a2 b0 - a0 b2, a0 b1 - a1 b0.
 * Included by _bounds.c.
 */
#ifndef CRITERA_KERNEL_POINT_LEGS_H
#define CRITERA_KERNEL_POINT_LEGS_H

/* R (n, 3, 3), C (n, 3), b and A (6, 3): CB (n, 6, 3) = R b_i, AB (n, 6, 3) = (C + CB) - A */
static void point_legs(Py_ssize_t n, const double *R, const double *C, const double *b,
                       const double *A, double *CB, double *AB) {
    for (Py_ssize_t k = 0; k < n; k++) {
        const double *r = R + 9 * k, *c = C + 3 * k;
        double *cb = CB + 18 * k, *ab = AB + 18 * k;
        for (int i = 0; i < 6; i++) {
            const double *bi = b + 3 * i;
            for (int j = 0; j < 3; j++) {
                const double *rj = r + 3 * j;
                double lane0 = (0.0 + rj[0] * bi[0]) + rj[2] * bi[2];
                double lane1 = (0.0 + rj[1] * bi[1]) + 0.0;
                double v = 0.0 + (lane0 + lane1);
                cb[3 * i + j] = v;
                ab[3 * i + j] = (c[j] + v) - A[3 * i + j];
            }
        }
    }
}

/* AB (n, 6, 3): rho (n, 6), the legs' lengths */
static void point_rho(Py_ssize_t n, const double *AB, double *rho) {
    for (Py_ssize_t k = 0; k < 6 * n; k++) {
        const double *x = AB + 3 * k;
        rho[k] = sqrt((x[0] * x[0] + x[1] * x[1]) + x[2] * x[2]);
    }
}

/* CB, AB (n, 6, 3): M (n, 6, 6), rows (AB_i, CB_i x AB_i) */
static void point_m(Py_ssize_t n, const double *CB, const double *AB, double *M) {
    for (Py_ssize_t k = 0; k < 6 * n; k++) {
        const double *a = CB + 3 * k, *d = AB + 3 * k;
        double *m = M + 6 * k;
        m[0] = d[0];
        m[1] = d[1];
        m[2] = d[2];
        m[3] = a[1] * d[2] - a[2] * d[1];
        m[4] = a[2] * d[0] - a[0] * d[2];
        m[5] = a[0] * d[1] - a[1] * d[0];
    }
}

#endif
