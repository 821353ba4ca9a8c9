/* The certified distances between two segments whose end points lie in boxes, and between
 * such a segment and a solid cylinder whose point and axis lie in boxes
 * (critera.kinematics.segment_gaps.segment_segment_gap and segment_cylinder_gap over the
 * numpy backend, whose code is the reference): the same floating-point operations in the
 * same order, element by element, so the same floats.  The floating-point choice of the
 * separating plane's normal (the boxes' midpoints, the closest parameters, the cross
 * product's fallback, the alternating projections onto the cylinder) is a heuristic: any
 * normal gives a valid bound.  The bounds themselves are
 * interval operations whose outward rounding is rounding.h's (ck_nudge_*, ck_down, ck_up
 * and the interval add / mul / div built on them): this file steps no float itself.
 * Sums of three terms follow numpy's order where the reference uses numpy's reductions:
 * np.linalg.norm adds (x0^2 + x1^2) + x2^2, np.einsum over the last axis
 * (x0 y0 + x2 y2) + x1 y1 (tests/test_segment_gaps_compiled.py checks the
 * floats against the numpy code).  Included by _bounds.c after leg_checks.h.
 */
#ifndef CRITERA_KERNEL_SEGMENT_GAPS_H
#define CRITERA_KERNEL_SEGMENT_GAPS_H

typedef struct { double lo, hi; } sg_iv;

#define SG_PROJECTION_STEPS 8 /* segment_gaps._PROJECTION_STEPS */

/* np.clip(x, 0.0, 1.0): NaN stays, -0 stays */
static inline double sg_clip01(double x) {
    if (x != x) return x;
    return x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x);
}
static inline double sg_finite_or0(double x) { return isfinite(x) ? x : 0.0; }
static inline double sg_norm3(const double *v) {
    return sqrt((v[0] * v[0] + v[1] * v[1]) + v[2] * v[2]);
}
static inline int sg_ok(const double *v) {
    double m = sg_norm3(v);
    return isfinite(m) && m > 1e-200;
}

static inline sg_iv sg_make(double lo, double hi) { sg_iv r = {lo, hi}; return r; }
static inline sg_iv sg_add(sg_iv x, sg_iv y) {
    sg_iv r;
    ck_interval_add(x.lo, x.hi, y.lo, y.hi, &r.lo, &r.hi);
    return r;
}
static inline sg_iv sg_neg(sg_iv x) { return sg_make(-x.hi + 0.0, -x.lo + 0.0); }
static inline sg_iv sg_sub(sg_iv x, sg_iv y) { return sg_add(x, sg_neg(y)); }
static inline sg_iv sg_mul(sg_iv x, sg_iv y) {
    sg_iv r;
    ck_interval_mul(x.lo, x.hi, y.lo, y.hi, &r.lo, &r.hi);
    return r;
}
/* arithmetic.scale: X * c, c an exact finite float */
static inline sg_iv sg_scale(sg_iv x, double c) {
    if (x.lo != x.lo) return sg_make(NAN, NAN);
    double a = x.lo * c, b = x.hi * c;
    int pos = c >= 0;
    double l = pos ? a : b, h = pos ? b : a;
    l = l != l ? 0.0 : ck_nudge_down(l);
    h = h != h ? 0.0 : ck_nudge_up(h);
    return sg_make(l, h);
}
/* functions.imax of two */
static inline sg_iv sg_max(sg_iv x, sg_iv y) {
    if (x.lo != x.lo || y.lo != y.lo) return sg_make(NAN, NAN);
    return sg_make(ck_max(x.lo, y.lo), ck_max(x.hi, y.hi));
}
/* functions.sqr: [mig^2, mag^2] outward, the lower bound not below 0 */
static inline sg_iv sg_sqr(sg_iv x) {
    double m = x.lo > 0 ? x.lo : (x.hi < 0 ? -x.hi : (x.lo != x.lo ? NAN : 0.0));
    double M = ck_max(fabs(x.lo), fabs(x.hi));
    double lo = m == 0 ? 0.0 : ck_max(ck_down(m * m), 0.0);
    double hi = M == 0 ? 0.0 : ck_up(M * M);
    return sg_make(lo, hi);
}
/* functions.sqrt: sqrt(X ∩ [0, inf]), empty for an empty or negative X */
static inline sg_iv sg_sqrt(sg_iv x) {
    if (x.lo != x.lo || x.hi < 0) return sg_make(NAN, NAN);
    double lo = ck_max(x.lo, 0.0), hi = ck_max(x.hi, 0.0);
    double sl = sqrt(lo), sh = sqrt(hi);
    sl = (lo == 0 || lo == INFINITY) ? sl : ck_max(ck_down(sl), 0.0);
    sh = (hi == 0 || hi == INFINITY) ? sh : ck_up(sh);
    return sg_make(sl, sh);
}

/* _dot: n . V for a float n and a vector of intervals V */
static inline sg_iv sg_dot(const double *n, const sg_iv *V) {
    return sg_add(sg_add(sg_scale(V[0], n[0]), sg_scale(V[1], n[1])), sg_scale(V[2], n[2]));
}
static inline sg_iv sg_support(const double *n, const sg_iv *V0, const sg_iv *V1) {
    return sg_max(sg_dot(n, V0), sg_dot(n, V1));
}
/* _on_segment: (1 - s) v0 + s v1 over the boxes, component k */
static inline sg_iv sg_on_segment(const sg_iv *V0, const sg_iv *V1, double s, int k) {
    sg_iv S = sg_make(s, s), one_minus = sg_sub(sg_make(1.0, 1.0), S);
    return sg_add(sg_mul(V0[k], one_minus), sg_mul(V1[k], S));
}

/* closest_parameters_c of one pair of segments */
static void sg_closest(const double *p0, const double *p1, const double *q0, const double *q1,
                       double *s_out, double *t_out) {
    double d1[3], d2[3], r[3];
    for (int k = 0; k < 3; k++) { d1[k] = p1[k] - p0[k]; d2[k] = q1[k] - q0[k]; r[k] = p0[k] - q0[k]; }
#define SG_DOTC(u, v) ((u[0] * v[0] + u[1] * v[1]) + u[2] * v[2])
    double a = SG_DOTC(d1, d1), e = SG_DOTC(d2, d2), b = SG_DOTC(d1, d2);
    double c = SG_DOTC(d1, r), f = SG_DOTC(d2, r);
#undef SG_DOTC
    const double tiny = 1e-300;
    double denom = a * e - b * b;
    double s = denom > 1e-14 * a * e ? sg_clip01((b * f - c * e) / denom) : 0.0;
    double t = e > tiny ? (b * s + f) / e : 0.0;
    s = t < 0 ? sg_clip01(-c / a) : (t > 1 ? sg_clip01((b - c) / a) : s);
    s = a > tiny ? s : 0.0;
    t = e > tiny ? sg_clip01((b * s + f) / e) : 0.0;
    *s_out = sg_finite_or0(s);
    *t_out = sg_finite_or0(t);
}

/* segment_segment_gap of one element: V holds P0, P1, Q0, Q1 (three intervals each);
 * skip: the caller's skip_upper (NaN: none) */
static void sg_segment_gap(const sg_iv *V, double skip, double *lo_out, double *hi_out) {
    const sg_iv *P0 = V, *P1 = V + 3, *Q0 = V + 6, *Q1 = V + 9;
    double m[4][3];
    for (int j = 0; j < 4; j++)
        for (int k = 0; k < 3; k++)
            m[j][k] = sg_finite_or0(0.5 * V[3 * j + k].lo + 0.5 * V[3 * j + k].hi);
    const double *p0 = m[0], *p1 = m[1], *q0 = m[2], *q1 = m[3];
    double s, t;
    sg_closest(p0, p1, q0, q1, &s, &t);
    double gap[3], a[3], b[3], w[3], cross[3], n[3], neg_n[3];
    for (int k = 0; k < 3; k++) {
        a[k] = p1[k] - p0[k];
        b[k] = q1[k] - q0[k];
        gap[k] = (q0[k] + t * b[k]) - (p0[k] + s * a[k]);
        w[k] = ((q0[k] + q1[k]) - p0[k]) - p1[k];
    }
    cross[0] = a[1] * b[2] - a[2] * b[1];
    cross[1] = a[2] * b[0] - a[0] * b[2];
    cross[2] = a[0] * b[1] - a[1] * b[0];
    double side = (cross[0] * w[0] + cross[2] * w[2]) + cross[1] * w[1];
    if (sg_ok(gap)) {
        for (int k = 0; k < 3; k++) n[k] = gap[k];
    } else {
        for (int k = 0; k < 3; k++) n[k] = side < 0 ? -cross[k] : cross[k];
    }
    if (!sg_ok(n)) { n[0] = 0.0; n[1] = 0.0; n[2] = 1.0; }
    double len = sg_norm3(n);
    for (int k = 0; k < 3; k++) { n[k] = n[k] / len; neg_n[k] = -n[k]; }
    sg_iv low = sg_sub(sg_neg(sg_support(neg_n, Q0, Q1)), sg_support(n, P0, P1));
    sg_iv nn = sg_sqrt(sg_add(sg_add(sg_sqr(sg_make(n[0], n[0])), sg_sqr(sg_make(n[1], n[1]))),
                              sg_sqr(sg_make(n[2], n[2]))));
    double q, q_hi;
    ck_interval_div(low.lo, low.hi, nn.lo, nn.hi, &q, &q_hi);
    double lo = q != q ? 0.0 : ck_max(q, 0.0);
    *lo_out = lo;
    *hi_out = INFINITY;
    if (lo >= skip) return;
    sg_iv D[3];
    for (int k = 0; k < 3; k++) D[k] = sg_sub(sg_on_segment(P0, P1, s, k), sg_on_segment(Q0, Q1, t, k));
    sg_iv len2 = sg_add(sg_add(sg_sqr(D[0]), sg_sqr(D[1])), sg_sqr(D[2]));
    double upper = sg_sqrt(len2).hi;
    *hi_out = upper != upper ? INFINITY : upper;
}

/* X (24, n): the bounds of P0, P1, Q0, Q1, row 6 j + 2 k + 0 / 1 the lower / upper bound of
 * component k of vector j; skip (n,); out (2, n): lo then hi */
static void segment_gaps(Py_ssize_t n, const double *X, const double *skip, double *out) {
    for (Py_ssize_t i = 0; i < n; i++) {
        sg_iv V[12];
        for (int j = 0; j < 12; j++) V[j] = sg_make(X[(2 * j) * n + i], X[(2 * j + 1) * n + i]);
        sg_segment_gap(V, skip[i], &out[i], &out[n + i]);
    }
}

/* segment_gaps(n, X, skip, out) */
static PyObject *py_segment_gaps(PyObject *self, PyObject *args) {
    PyObject *o[3];
    Py_ssize_t n;
    if (!PyArg_ParseTuple(args, "nOOO", &n, &o[0], &o[1], &o[2])) return NULL;
    Buffers B = {.got = 0};
    if (get_all(o, 3, 2, &B) < 0) return NULL;
    const Py_ssize_t want[3] = {24 * n, n, 2 * n};
    if (sizes_fit(&B, want, 3, n, "critera kernel: segment_gaps: sizes do not fit") < 0) return NULL;
    Py_BEGIN_ALLOW_THREADS
    segment_gaps(n, B.b[0].buf, B.b[1].buf, B.b[2].buf);
    Py_END_ALLOW_THREADS
    release(&B);
    Py_RETURN_NONE;
}

/* ------------------------------------------------------------ segment to cylinder */
static inline sg_iv sg_min(sg_iv x, sg_iv y) {
    if (x.lo != x.lo || y.lo != y.lo) return sg_make(NAN, NAN);
    return sg_make(ck_min(x.lo, y.lo), ck_min(x.hi, y.hi));
}
/* np.clip(x, lo, hi) with array bounds: NaN stays; maximum, then minimum */
static inline double sg_clip(double x, double lo, double hi) {
    if (x != x) return x;
    double m = x > lo ? x : lo;
    return m < hi ? m : hi;
}
/* np.einsum("...k,...k") of two (n, 3) arrays */
static inline double sg_einsum3(const double *u, const double *v) {
    return (u[0] * v[0] + u[2] * v[2]) + u[1] * v[1];
}
/* _direction: v where usable, fb otherwise, e_z where neither is; normalised */
static inline void sg_direction(const double *v, const double *fb, double *out) {
    for (int k = 0; k < 3; k++) out[k] = sg_ok(v) ? v[k] : fb[k];
    if (!sg_ok(out)) { out[0] = 0.0; out[1] = 0.0; out[2] = 1.0; }
    double len = sg_norm3(out);
    for (int k = 0; k < 3; k++) out[k] = out[k] / len;
}
/* point_cylinder_distance's closest point c of x */
static inline void sg_cylinder_point(const double *x, const double *C, const double *w,
                                     double radius, double start, double stop, double *c) {
    double d[3], r[3];
    for (int k = 0; k < 3; k++) d[k] = x[k] - C[k];
    double h = sg_einsum3(d, w);
    for (int k = 0; k < 3; k++) r[k] = d[k] - h * w[k];
    double rad = sg_norm3(r), hc = sg_clip(h, start, stop);
    double scale = rad > radius ? radius / (rad > 0 ? rad : 1.0) : 1.0;
    for (int k = 0; k < 3; k++) c[k] = (C[k] + hc * w[k]) + scale * r[k];
}
/* segment_cylinder_distance(..., far=radius)'s s and closest point c */
static void sg_cylinder_closest(const double *p0, const double *p1, const double *C,
                                const double *w, double radius, double start, double stop,
                                double *s_out, double *c) {
    double a[3], b[3], ba[3], d[3], x[3];
    for (int k = 0; k < 3; k++) {
        a[k] = C[k] + start * w[k];
        b[k] = C[k] + stop * w[k];
        ba[k] = b[k] - a[k];
        d[k] = p1[k] - p0[k];
    }
    double s0, t0;
    sg_closest(p0, p1, a, b, &s0, &t0);
    for (int k = 0; k < 3; k++) x[k] = ((p0[k] + s0 * d[k]) - a[k]) - t0 * ba[k];
    double dist = sg_norm3(x) - radius;
    if (dist >= radius) {
        *s_out = s0;
        for (int k = 0; k < 3; k++) c[k] = a[k] + t0 * ba[k];
        return;
    }
    /* segment_body_projection from s0 */
    double dd = sg_einsum3(d, d), safe = dd > 0 ? dd : 1.0, s = sg_clip01(s0), cp[3];
    for (int step = 0; step < SG_PROJECTION_STEPS; step++) {
        for (int k = 0; k < 3; k++) x[k] = p0[k] + s * d[k];
        sg_cylinder_point(x, C, w, radius, start, stop, c);
        for (int k = 0; k < 3; k++) cp[k] = c[k] - p0[k];
        s = dd > 0 ? sg_clip01(sg_einsum3(cp, d) / safe) : 0.0;
        s = sg_finite_or0(s);
    }
    for (int k = 0; k < 3; k++) x[k] = p0[k] + s * d[k];
    sg_cylinder_point(x, C, w, radius, start, stop, c);
    *s_out = s;
}

/* segment_cylinder_gap of one element: V holds P0, P1, C, W (three intervals each) */
static void sg_cylinder_gap(const sg_iv *V, double radius, double start, double stop,
                            double skip, double *lo_out, double *hi_out) {
    const sg_iv *P0 = V, *P1 = V + 3, *C = V + 6, *W = V + 9;
    static const double e_z[3] = {0.0, 0.0, 1.0};
    double m[4][3];
    for (int j = 0; j < 4; j++)
        for (int k = 0; k < 3; k++)
            m[j][k] = sg_finite_or0(0.5 * V[3 * j + k].lo + 0.5 * V[3 * j + k].hi);
    const double *p0 = m[0], *p1 = m[1], *c_m = m[2];
    double w_m[3], s, c[3], g[3], fb[3], n[3];
    sg_direction(m[3], e_z, w_m);
    sg_cylinder_closest(p0, p1, c_m, w_m, radius, start, stop, &s, c);
    for (int k = 0; k < 3; k++) {
        g[k] = c[k] - (p0[k] + s * (p1[k] - p0[k]));
        fb[k] = c_m[k] - 0.5 * (p0[k] + p1[k]);
    }
    sg_direction(g, fb, n);
    sg_iv nw = sg_dot(n, W), R = sg_make(radius, radius), a = sg_make(start, start),
          b = sg_make(stop, stop);
    sg_iv nn = sg_sqrt(sg_add(sg_add(sg_sqr(sg_make(n[0], n[0])), sg_sqr(sg_make(n[1], n[1]))),
                              sg_sqr(sg_make(n[2], n[2]))));
    sg_iv perp = sg_sqrt(sg_sub(sg_sqr(nn), sg_sqr(nw)));
    sg_iv cyl_min = sg_sub(sg_add(sg_dot(n, C), sg_min(sg_mul(nw, a), sg_mul(nw, b))),
                           sg_mul(R, perp));
    sg_iv low = sg_sub(cyl_min, sg_support(n, P0, P1));
    double q, q_hi;
    ck_interval_div(low.lo, low.hi, nn.lo, nn.hi, &q, &q_hi);
    double lo = q != q ? 0.0 : ck_max(q, 0.0);
    *lo_out = lo;
    *hi_out = INFINITY;
    if (lo >= skip) return;
    sg_iv D[3], zero = sg_make(0.0, 0.0);
    for (int k = 0; k < 3; k++) D[k] = sg_sub(sg_on_segment(P0, P1, s, k), C[k]);
    sg_iv h = sg_add(sg_add(sg_mul(D[0], W[0]), sg_mul(D[1], W[1])), sg_mul(D[2], W[2]));
    sg_iv len2 = sg_add(sg_add(sg_sqr(D[0]), sg_sqr(D[1])), sg_sqr(D[2]));
    sg_iv rad = sg_sqrt(sg_sub(len2, sg_sqr(h)));
    sg_iv out_r = sg_max(sg_sub(rad, R), zero);
    sg_iv out_h = sg_max(sg_max(sg_sub(a, h), sg_sub(h, b)), zero);
    double upper = sg_sqrt(sg_add(sg_sqr(out_r), sg_sqr(out_h))).hi;
    *hi_out = upper != upper ? INFINITY : upper;
}

/* X (24, n): the bounds of P0, P1, C, W as for segment_gaps; one cylinder's radius,
 * start and stop; skip (n,); out (2, n) */
static void cylinder_gaps(Py_ssize_t n, const double *X, double radius, double start,
                          double stop, const double *skip, double *out) {
    for (Py_ssize_t i = 0; i < n; i++) {
        sg_iv V[12];
        for (int j = 0; j < 12; j++) V[j] = sg_make(X[(2 * j) * n + i], X[(2 * j + 1) * n + i]);
        sg_cylinder_gap(V, radius, start, stop, skip[i], &out[i], &out[n + i]);
    }
}

/* cylinder_gaps(n, X, radius, start, stop, skip, out) */
static PyObject *py_cylinder_gaps(PyObject *self, PyObject *args) {
    PyObject *o[3];
    Py_ssize_t n;
    double radius, start, stop;
    if (!PyArg_ParseTuple(args, "nOdddOO", &n, &o[0], &radius, &start, &stop, &o[1], &o[2]))
        return NULL;
    Buffers B = {.got = 0};
    if (get_all(o, 3, 2, &B) < 0) return NULL;
    const Py_ssize_t want[3] = {24 * n, n, 2 * n};
    if (sizes_fit(&B, want, 3, n, "critera kernel: cylinder_gaps: sizes do not fit") < 0) return NULL;
    Py_BEGIN_ALLOW_THREADS
    cylinder_gaps(n, B.b[0].buf, radius, start, stop, B.b[1].buf, B.b[2].buf);
    Py_END_ALLOW_THREADS
    release(&B);
    Py_RETURN_NONE;
}

#endif
