/* critera's compiled bounding kernel: the prepared trigonometric forms
 * r cos(phi + s) + g' over a batch of phi-boxes in one call (critera.intervals.trigforms,
 * PreparedForms.over, is the numpy reference), and interval addition, multiplication and
 * division over arrays (critera.intervals.arithmetic's add, mul and div, bit for bit), and
 * the cheap tests of the legs' point checks (leg_checks.h), the segments' gaps (segment_gaps.h).  Every bound is moved outward by the
 * functions of rounding.h, the kernel's one rounding place; this file holds no rounding
 * of its own.  Arrays come through the buffer protocol (C-contiguous float64), so the
 * build needs Python's headers only, not numpy's.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include "rounding.h"

/* One form over one box: the sequence of PreparedForms.over, element by element. */
static inline void form_over(double rl, double rh, double sl, double sh, double gl, double gh,
                             double pl, double ph, double *lo, double *hi) {
    double cl, ch;
    ck_cos_enclosure(ck_add_down(pl, sl), ck_add_up(ph, sh), &cl, &ch);
    /* r >= 0: r c over r in [rl, rh], c in [cl, ch] */
    double p_lo = cl >= 0 ? rl * cl : rh * cl;
    double p_hi = ch >= 0 ? rh * ch : rl * ch;
    *lo = ck_add_down(ck_nudge_down(p_lo), gl);
    *hi = ck_add_up(ck_nudge_up(p_hi), gh);
}

/* forms (R, F) with R = 1 (shared by every box) or n; phi (n, P) with P = 1 or F;
 * out (n, F). */
static void forms_over_batch(Py_ssize_t n, Py_ssize_t F, int per_box_forms, int per_form_phi,
                             const double *rl, const double *rh, const double *sl,
                             const double *sh, const double *gl, const double *gh,
                             const double *pl, const double *ph, double *lo, double *hi) {
    for (Py_ssize_t i = 0; i < n; i++) {
        Py_ssize_t fo = per_box_forms ? i * F : 0;
        for (Py_ssize_t f = 0; f < F; f++) {
            Py_ssize_t p = per_form_phi ? i * F + f : i;
            form_over(rl[fo + f], rh[fo + f], sl[fo + f], sh[fo + f], gl[fo + f], gh[fo + f],
                      pl[p], ph[p], &lo[i * F + f], &hi[i * F + f]);
        }
    }
}

/* forms_over_batch with the forms of box i at row rows[i] of forms (M, F): the same
 * floats as forms_over_batch on the gathered copy forms[rows], without the copy. */
static void forms_over_rows_batch(Py_ssize_t n, Py_ssize_t F, int per_form_phi,
                                  const long long *rows, const double *rl, const double *rh,
                                  const double *sl, const double *sh, const double *gl,
                                  const double *gh, const double *pl, const double *ph,
                                  double *lo, double *hi) {
    for (Py_ssize_t i = 0; i < n; i++) {
        Py_ssize_t fo = (Py_ssize_t)rows[i] * F;
        for (Py_ssize_t f = 0; f < F; f++) {
            Py_ssize_t p = per_form_phi ? i * F + f : i;
            form_over(rl[fo + f], rh[fo + f], sl[fo + f], sh[fo + f], gl[fo + f], gh[fo + f],
                      pl[p], ph[p], &lo[i * F + f], &hi[i * F + f]);
        }
    }
}

/* ---------------------------------------------------------------- Python glue */
typedef struct { Py_buffer b[10]; int got; } Buffers;

static void release(Buffers *B) {
    for (int j = 0; j < B->got; j++) PyBuffer_Release(&B->b[j]);
    B->got = 0;
}

static int get_doubles(PyObject *o, Py_buffer *b, int writable) {
    int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(o, b, flags) < 0) return -1;
    if (b->itemsize != 8 || b->format == NULL || strcmp(b->format, "d") != 0) {
        PyBuffer_Release(b);
        PyErr_SetString(PyExc_TypeError, "critera kernel: arrays must be C-contiguous float64");
        return -1;
    }
    return 0;
}

/* get_all(o, k, w, B): the buffers of o[0..k-1] into B, o[w..k-1] writable; on failure
 * every buffer taken is released, the Python error is set and -1 returned. */
static int get_all(PyObject **o, int k, int w, Buffers *B) {
    for (int j = 0; j < k; j++) {
        if (get_doubles(o[j], &B->b[j], j >= w) < 0) { release(B); return -1; }
        B->got++;
    }
    return 0;
}

/* sizes_fit(B, want, k, n, msg): 0 when n >= 0 and buffer j of B holds want[j] float64
 * (j < k); otherwise every buffer of B is released, ValueError(msg) set and -1 returned. */
static int sizes_fit(Buffers *B, const Py_ssize_t *want, int k, Py_ssize_t n, const char *msg) {
    for (int j = 0; j < k; j++)
        if (n < 0 || B->b[j].len / 8 != want[j]) {
            release(B);
            PyErr_SetString(PyExc_ValueError, msg);
            return -1;
        }
    return 0;
}

static PyObject *py_forms_over(PyObject *self, PyObject *args) {
    PyObject *o[10];
    Py_ssize_t n, F;
    if (!PyArg_ParseTuple(args, "nnOOOOOOOOOO", &n, &F, &o[0], &o[1], &o[2], &o[3], &o[4],
                          &o[5], &o[6], &o[7], &o[8], &o[9]))
        return NULL;
    Buffers B = {.got = 0};
    if (get_all(o, 10, 8, &B) < 0) return NULL;
    Py_ssize_t nf = B.b[0].len / 8, np_ = B.b[6].len / 8;
    int ok = n >= 0 && F >= 0 && B.b[8].len / 8 == n * F && B.b[9].len / 8 == n * F
             && (nf == F || nf == n * F) && (np_ == n || np_ == n * F)
             && B.b[7].len == B.b[6].len;
    for (int j = 1; j < 6; j++) ok = ok && B.b[j].len == B.b[0].len;
    if (!ok) {
        release(&B);
        PyErr_SetString(PyExc_ValueError, "critera kernel: forms_over: array sizes do not fit");
        return NULL;
    }
    const double *d[8];
    for (int j = 0; j < 8; j++) d[j] = (const double *)B.b[j].buf;
    int per_box = nf == n * F, per_form = np_ == n * F;
    Py_BEGIN_ALLOW_THREADS
    forms_over_batch(n, F, per_box, per_form, d[0], d[1], d[2], d[3], d[4], d[5], d[6], d[7],
                     (double *)B.b[8].buf, (double *)B.b[9].buf);
    Py_END_ALLOW_THREADS
    release(&B);
    Py_RETURN_NONE;
}

/* forms_over_rows(n, F, rows, r_lo, ..., g_hi, phi_lo, phi_hi, out_lo, out_hi): rows int64
 * (n,), each in [0, M) for forms (M, F); phi (n, 1 or F); out (n, F). */
static PyObject *py_forms_over_rows(PyObject *self, PyObject *args) {
    PyObject *o[10], *ro;
    Py_ssize_t n, F;
    if (!PyArg_ParseTuple(args, "nnOOOOOOOOOOO", &n, &F, &ro, &o[0], &o[1], &o[2], &o[3],
                          &o[4], &o[5], &o[6], &o[7], &o[8], &o[9]))
        return NULL;
    Py_buffer rb;
    if (PyObject_GetBuffer(ro, &rb, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) < 0) return NULL;
    if (rb.itemsize != 8 || rb.format == NULL
        || (strcmp(rb.format, "l") != 0 && strcmp(rb.format, "q") != 0)) {
        PyBuffer_Release(&rb);
        PyErr_SetString(PyExc_TypeError, "critera kernel: forms_over_rows: rows must be "
                        "C-contiguous int64");
        return NULL;
    }
    Buffers B = {.got = 0};
    if (get_all(o, 10, 8, &B) < 0) {
        PyBuffer_Release(&rb);
        return NULL;
    }
    Py_ssize_t nf = B.b[0].len / 8, np_ = B.b[6].len / 8;
    int ok = n >= 0 && F > 0 && rb.len / 8 == n && nf % F == 0 && B.b[8].len / 8 == n * F
             && B.b[9].len / 8 == n * F && (np_ == n || np_ == n * F)
             && B.b[7].len == B.b[6].len;
    for (int j = 1; j < 6; j++) ok = ok && B.b[j].len == B.b[0].len;
    const long long *rows = (const long long *)rb.buf;
    Py_ssize_t M = F > 0 ? nf / F : 0;
    for (Py_ssize_t i = 0; ok && i < n; i++) ok = rows[i] >= 0 && rows[i] < M;
    if (!ok) {
        release(&B);
        PyBuffer_Release(&rb);
        PyErr_SetString(PyExc_ValueError, "critera kernel: forms_over_rows: array sizes or "
                        "rows do not fit");
        return NULL;
    }
    const double *d[8];
    for (int j = 0; j < 8; j++) d[j] = (const double *)B.b[j].buf;
    int per_form = np_ == n * F;
    Py_BEGIN_ALLOW_THREADS
    forms_over_rows_batch(n, F, per_form, rows, d[0], d[1], d[2], d[3], d[4], d[5], d[6], d[7],
                          (double *)B.b[8].buf, (double *)B.b[9].buf);
    Py_END_ALLOW_THREADS
    release(&B);
    PyBuffer_Release(&rb);
    Py_RETURN_NONE;
}

/* x op y over arrays of n intervals; each operand has n elements or 1 (broadcast). */
static PyObject *py_interval_op(PyObject *args, int op) {
    PyObject *o[6];
    Py_ssize_t n;
    if (!PyArg_ParseTuple(args, "nOOOOOO", &n, &o[0], &o[1], &o[2], &o[3], &o[4], &o[5]))
        return NULL;
    Buffers B = {.got = 0};
    if (get_all(o, 6, 4, &B) < 0) return NULL;
    Py_ssize_t nx = B.b[0].len / 8, ny = B.b[2].len / 8;
    if (n < 0 || B.b[1].len != B.b[0].len || B.b[3].len != B.b[2].len || (nx != n && nx != 1)
        || (ny != n && ny != 1) || B.b[4].len / 8 != n || B.b[5].len / 8 != n) {
        release(&B);
        PyErr_SetString(PyExc_ValueError, "critera kernel: interval operation: sizes do not fit");
        return NULL;
    }
    const double *xl = B.b[0].buf, *xh = B.b[1].buf, *yl = B.b[2].buf, *yh = B.b[3].buf;
    double *lo = B.b[4].buf, *hi = B.b[5].buf;
    Py_ssize_t sx = nx == n ? 1 : 0, sy = ny == n ? 1 : 0;
    Py_BEGIN_ALLOW_THREADS
    if (op == 0)
        for (Py_ssize_t i = 0; i < n; i++)
            ck_interval_add(xl[i * sx], xh[i * sx], yl[i * sy], yh[i * sy], &lo[i], &hi[i]);
    else if (op == 1)
        for (Py_ssize_t i = 0; i < n; i++)
            ck_interval_mul(xl[i * sx], xh[i * sx], yl[i * sy], yh[i * sy], &lo[i], &hi[i]);
    else
        for (Py_ssize_t i = 0; i < n; i++)
            ck_interval_div(xl[i * sx], xh[i * sx], yl[i * sy], yh[i * sy], &lo[i], &hi[i]);
    Py_END_ALLOW_THREADS
    release(&B);
    Py_RETURN_NONE;
}
/* steps(x, out, up): out[i] = the next float above (up) or below x[i], for arrays of the
 * same number of float64 (rounding.py's down / up, np.nextafter bit for bit). */
static PyObject *py_steps(PyObject *s, PyObject *args) {
    PyObject *o[2];
    int upward;
    if (!PyArg_ParseTuple(args, "OOp", &o[0], &o[1], &upward)) return NULL;
    Buffers B = {.got = 0};
    if (get_all(o, 2, 1, &B) < 0) return NULL;
    if (B.b[0].len != B.b[1].len) {
        release(&B);
        PyErr_SetString(PyExc_ValueError, "critera kernel: steps: sizes do not fit");
        return NULL;
    }
    Py_ssize_t n = B.b[0].len / 8;
    const double *x = B.b[0].buf;
    double *out = B.b[1].buf;
    Py_BEGIN_ALLOW_THREADS
    if (upward)
        for (Py_ssize_t i = 0; i < n; i++) out[i] = ck_up(x[i]);
    else
        for (Py_ssize_t i = 0; i < n; i++) out[i] = ck_down(x[i]);
    Py_END_ALLOW_THREADS
    release(&B);
    Py_RETURN_NONE;
}
/* nudges(x, out, mode): rounding.py's nudge_down (mode 0), nudge_up (1),
 * nudge_down_normal (2) or nudge_up_normal (3) of each element of x, written into out. */
static PyObject *py_nudges(PyObject *s, PyObject *args) {
    PyObject *o[2];
    int mode;
    if (!PyArg_ParseTuple(args, "OOi", &o[0], &o[1], &mode)) return NULL;
    Buffers B = {.got = 0};
    if (get_all(o, 2, 1, &B) < 0) return NULL;
    if (B.b[0].len != B.b[1].len || mode < 0 || mode > 3) {
        release(&B);
        PyErr_SetString(PyExc_ValueError, "critera kernel: nudges: sizes or mode do not fit");
        return NULL;
    }
    Py_ssize_t n = B.b[0].len / 8;
    const double *x = B.b[0].buf;
    double *out = B.b[1].buf;
    Py_BEGIN_ALLOW_THREADS
    if (mode == 0) for (Py_ssize_t i = 0; i < n; i++) out[i] = ck_nudge_down(x[i]);
    else if (mode == 1) for (Py_ssize_t i = 0; i < n; i++) out[i] = ck_nudge_up(x[i]);
    else if (mode == 2) for (Py_ssize_t i = 0; i < n; i++) out[i] = ck_nudge_down_normal(x[i]);
    else for (Py_ssize_t i = 0; i < n; i++) out[i] = ck_nudge_up_normal(x[i]);
    Py_END_ALLOW_THREADS
    release(&B);
    Py_RETURN_NONE;
}
/* det_mul(n, a_lo, a_hi, b_lo, b_hi, lo, hi): critera.intervals.determinant's _imul over n
 * intervals of each operand: the min / max of the four endpoint products (numpy's minimum
 * / maximum: a nan is kept), moved out by ck_nudge_down_normal / ck_nudge_up_normal, and
 * the whole line where a bound is nan (_sanitize). */
static PyObject *py_det_mul(PyObject *s, PyObject *args) {
    PyObject *o[6];
    Py_ssize_t n;
    if (!PyArg_ParseTuple(args, "nOOOOOO", &n, &o[0], &o[1], &o[2], &o[3], &o[4], &o[5]))
        return NULL;
    Buffers B = {.got = 0};
    if (get_all(o, 6, 4, &B) < 0) return NULL;
    int ok = n >= 0;
    for (int j = 0; j < 6; j++) ok = ok && B.b[j].len / 8 == n;
    if (!ok) {
        release(&B);
        PyErr_SetString(PyExc_ValueError, "critera kernel: det_mul: sizes do not fit");
        return NULL;
    }
    const double *al = B.b[0].buf, *ah = B.b[1].buf, *bl = B.b[2].buf, *bh = B.b[3].buf;
    double *lo = B.b[4].buf, *hi = B.b[5].buf;
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t i = 0; i < n; i++) {
        double p1 = al[i] * bl[i], p2 = al[i] * bh[i], p3 = ah[i] * bl[i], p4 = ah[i] * bh[i];
        double l = ck_nudge_down_normal(ck_min(ck_min(p1, p2), ck_min(p3, p4)));
        double h = ck_nudge_up_normal(ck_max(ck_max(p1, p2), ck_max(p3, p4)));
        int bad = (l != l) | (h != h);
        lo[i] = bad ? -INFINITY : l;
        hi[i] = bad ? INFINITY : h;
    }
    Py_END_ALLOW_THREADS
    release(&B);
    Py_RETURN_NONE;
}

/* mid_rad(lo, hi, c, r): critera.intervals.matrix_products._mid_rad of each element: the
 * centre c = 0.5 lo + 0.5 hi and r = max(hi - c, c - lo) (numpy's maximum: nan kept), moved
 * up by ck_nudge_up_normal where it is not an exact 0. */
static PyObject *py_mid_rad(PyObject *s, PyObject *args) {
    PyObject *o[4];
    if (!PyArg_ParseTuple(args, "OOOO", &o[0], &o[1], &o[2], &o[3])) return NULL;
    Buffers B = {.got = 0};
    if (get_all(o, 4, 2, &B) < 0) return NULL;
    int ok = 1;
    for (int j = 1; j < 4; j++) ok = ok && B.b[j].len == B.b[0].len;
    if (!ok) {
        release(&B);
        PyErr_SetString(PyExc_ValueError, "critera kernel: mid_rad: sizes do not fit");
        return NULL;
    }
    Py_ssize_t n = B.b[0].len / 8;
    const double *lo = B.b[0].buf, *hi = B.b[1].buf;
    double *c = B.b[2].buf, *r = B.b[3].buf;
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t i = 0; i < n; i++) {
        double m = 0.5 * lo[i] + 0.5 * hi[i];
        double d = ck_max(hi[i] - m, m - lo[i]);
        c[i] = m;
        r[i] = d == 0.0 ? 0.0 : ck_nudge_up_normal(d);
    }
    Py_END_ALLOW_THREADS
    release(&B);
    Py_RETURN_NONE;
}

static PyObject *py_interval_add(PyObject *s, PyObject *a) { return py_interval_op(a, 0); }
static PyObject *py_interval_mul(PyObject *s, PyObject *a) { return py_interval_op(a, 1); }
static PyObject *py_interval_div(PyObject *s, PyObject *a) { return py_interval_op(a, 2); }

/* the primitives, one float at a time, for the tests against mpmath */
static PyObject *py_nudge_down(PyObject *s, PyObject *a) {
    double x = PyFloat_AsDouble(a);
    if (x == -1.0 && PyErr_Occurred()) return NULL;
    return PyFloat_FromDouble(ck_nudge_down(x));
}
static PyObject *py_nudge_up(PyObject *s, PyObject *a) {
    double x = PyFloat_AsDouble(a);
    if (x == -1.0 && PyErr_Occurred()) return NULL;
    return PyFloat_FromDouble(ck_nudge_up(x));
}
static PyObject *py_step(PyObject *args) {
    double x;
    int upward;
    if (!PyArg_ParseTuple(args, "dp", &x, &upward)) return NULL;
    return PyFloat_FromDouble(upward ? ck_up(x) : ck_down(x));
}
static PyObject *py_step_m(PyObject *s, PyObject *a) { return py_step(a); }
static PyObject *py_binary(PyObject *args, int op) {
    double a, b;
    if (!PyArg_ParseTuple(args, "dd", &a, &b)) return NULL;
    double r = op == 0 ? ck_add_down(a, b) : op == 1 ? ck_add_up(a, b)
             : op == 2 ? ck_mul_down(a, b) : ck_mul_up(a, b);
    return PyFloat_FromDouble(r);
}
static PyObject *py_add_down(PyObject *s, PyObject *a) { return py_binary(a, 0); }
static PyObject *py_add_up(PyObject *s, PyObject *a) { return py_binary(a, 1); }
static PyObject *py_mul_down(PyObject *s, PyObject *a) { return py_binary(a, 2); }
static PyObject *py_mul_up(PyObject *s, PyObject *a) { return py_binary(a, 3); }
static PyObject *py_cos_enclosure(PyObject *s, PyObject *args) {
    double a, b, lo, hi;
    if (!PyArg_ParseTuple(args, "dd", &a, &b)) return NULL;
    ck_cos_enclosure(a, b, &lo, &hi);
    return Py_BuildValue("dd", lo, hi);
}
static PyObject *py_environment_ok(PyObject *s, PyObject *a) {
    return PyBool_FromLong(kernel_environment_ok());
}

#include "leg_checks.h"
#include "segment_gaps.h"
#include "det.h"

#include "point_legs.h"
#include "krawczyk.h"
#include "tau.h"

/* point_legs(n, R, C, b, A, CB, AB), point_rho(n, AB, rho), point_m(n, CB, AB, M): the
 * point kinematics' leg vectors, lengths and rows of M (point_legs.h). */
static PyObject *py_point_legs(PyObject *s, PyObject *args) {
    PyObject *o[6];
    Py_ssize_t n;
    if (!PyArg_ParseTuple(args, "nOOOOOO", &n, &o[0], &o[1], &o[2], &o[3], &o[4], &o[5]))
        return NULL;
    Buffers B = {.got = 0};
    if (get_all(o, 6, 4, &B) < 0) return NULL;
    const Py_ssize_t want[6] = {9 * n, 3 * n, 18, 18, 18 * n, 18 * n};
    if (sizes_fit(&B, want, 6, n, "critera kernel: point_legs: sizes do not fit") < 0)
        return NULL;
    Py_BEGIN_ALLOW_THREADS
    point_legs(n, B.b[0].buf, B.b[1].buf, B.b[2].buf, B.b[3].buf, B.b[4].buf, B.b[5].buf);
    Py_END_ALLOW_THREADS
    release(&B);
    Py_RETURN_NONE;
}

static PyObject *py_point_rho(PyObject *s, PyObject *args) {
    PyObject *o[2];
    Py_ssize_t n;
    if (!PyArg_ParseTuple(args, "nOO", &n, &o[0], &o[1])) return NULL;
    Buffers B = {.got = 0};
    if (get_all(o, 2, 1, &B) < 0) return NULL;
    const Py_ssize_t want[2] = {18 * n, 6 * n};
    if (sizes_fit(&B, want, 2, n, "critera kernel: point_rho: sizes do not fit") < 0) return NULL;
    Py_BEGIN_ALLOW_THREADS
    point_rho(n, B.b[0].buf, B.b[1].buf);
    Py_END_ALLOW_THREADS
    release(&B);
    Py_RETURN_NONE;
}

static PyObject *py_point_m(PyObject *s, PyObject *args) {
    PyObject *o[3];
    Py_ssize_t n;
    if (!PyArg_ParseTuple(args, "nOOO", &n, &o[0], &o[1], &o[2])) return NULL;
    Buffers B = {.got = 0};
    if (get_all(o, 3, 2, &B) < 0) return NULL;
    const Py_ssize_t want[3] = {18 * n, 18 * n, 36 * n};
    if (sizes_fit(&B, want, 3, n, "critera kernel: point_m: sizes do not fit") < 0) return NULL;
    Py_BEGIN_ALLOW_THREADS
    point_m(n, B.b[0].buf, B.b[1].buf, B.b[2].buf);
    Py_END_ALLOW_THREADS
    release(&B);
    Py_RETURN_NONE;
}

static PyMethodDef methods[] = {
    {"forms_over", py_forms_over, METH_VARARGS,
     "forms_over(n, F, r_lo, r_hi, s_lo, s_hi, g_lo, g_hi, phi_lo, phi_hi, out_lo, out_hi):\n"
     "bounds of the prepared forms r cos(phi + s) + g over each phi-box, written into out\n"
     "(n, F); forms (1 or n, F), phi (n, 1 or F), all C-contiguous float64."},
    {"forms_over_rows", py_forms_over_rows, METH_VARARGS,
     "forms_over_rows(n, F, rows, r_lo, r_hi, s_lo, s_hi, g_lo, g_hi, phi_lo, phi_hi, out_lo,\n"
     "out_hi): forms_over with the forms of box i at row rows[i] (int64) of forms (M, F), the\n"
     "same floats as forms_over on forms[rows] without the copy; phi (n, 1 or F)."},
    {"interval_add", py_interval_add, METH_VARARGS,
     "interval_add(n, x_lo, x_hi, y_lo, y_hi, out_lo, out_hi): [x] + [y], tightest, for n\n"
     "intervals (each operand n or 1 of them), written into out."},
    {"interval_mul", py_interval_mul, METH_VARARGS,
     "interval_mul(n, x_lo, x_hi, y_lo, y_hi, out_lo, out_hi): [x] * [y] (IEEE 1788), for n\n"
     "intervals (each operand n or 1 of them), written into out."},
    {"interval_div", py_interval_div, METH_VARARGS,
     "interval_div(n, x_lo, x_hi, y_lo, y_hi, out_lo, out_hi): [x] / [y] (IEEE 1788), for n\n"
     "intervals (each operand n or 1 of them), written into out."},
    {"pair_tests", py_pair_tests, METH_VARARGS,
     "pair_tests(n, AB, rho, A, pij, u, uA_i, uA_j, need_m, slack, out): 1.0 where the legs'\n"
     "pairs' slab or line test proves a pair clear at a pose (leg_checks.h), out (n, 15)."},
    {"cylinder_tests", py_cylinder_tests, METH_VARARGS,
     "cylinder_tests(n, AB, A, C, w, need_m, radius, start, stop, out): 1.0 where the\n"
     "cylinder test proves a leg clear of a cylinder at a pose (leg_checks.h), out (n, 6)."},
    {"leg_boxes", py_leg_boxes, METH_VARARGS,
     "leg_boxes(n, M_lo, M_hi, A, out_lo, out_hi): boxes (n, 6, 3) holding each whole leg\n"
     "over each box of poses (leg_checks.h; leg_gaps._leg_boxes bit for bit)."},
    {"box_pair_gaps", py_box_pair_gaps, METH_VARARGS,
     "box_pair_gaps(n, lo, hi, pairs, out): lower bounds (n, 15) of the distances between\n"
     "the legs' boxes of each pair (leg_checks.h; leg_gaps.box_distance bit for bit)."},
    {"segment_gaps", py_segment_gaps, METH_VARARGS,
     "segment_gaps(n, X, skip, out): bounds (lo, hi) of the distances between segments whose\n"
     "end points lie in boxes (segment_gaps.h; segment_segment_gap bit for bit), out (2, n)."},
    {"cylinder_gaps", py_cylinder_gaps, METH_VARARGS,
     "cylinder_gaps(n, X, radius, start, stop, skip, out): bounds (lo, hi) of the distances\n"
     "between segments and solid cylinders whose points and axes lie in boxes (segment_gaps.h;\n"
     "segment_cylinder_gap bit for bit), out (2, n)."},
    {"point_legs", py_point_legs, METH_VARARGS,
     "point_legs(n, R, C, b, A, CB, AB): R b_i and the leg vectors (C + R b_i) - A_i of n\n"
     "poses (point_legs.h; PointContext.CB and .AB bit for bit), written into CB, AB."},
    {"point_rho", py_point_rho, METH_VARARGS,
     "point_rho(n, AB, rho): the lengths (n, 6) of the leg vectors AB (n, 6, 3) (point_legs.h)."},
    {"point_m", py_point_m, METH_VARARGS,
     "point_m(n, CB, AB, M): the rows (AB_i, CB_i x AB_i) of M (n, 6, 6) (point_legs.h)."},
    {"nudges", py_nudges, METH_VARARGS,
     "nudges(x, out, mode): rounding.py's nudge_down (0), nudge_up (1), nudge_down_normal (2)\n"
     "or nudge_up_normal (3) of each element of x, written into out (float64, as many)."},
    {"det_mul", py_det_mul, METH_VARARGS,
     "det_mul(n, a_lo, a_hi, b_lo, b_hi, out_lo, out_hi): the determinant kernels' interval\n"
     "product (critera.intervals.determinant._imul) of n intervals, written into out."},
    {"mid_rad", py_mid_rad, METH_VARARGS,
     "mid_rad(lo, hi, c, r): the midpoint-radius form of each interval (critera.intervals.\n"
     "matrix_products._mid_rad), written into c and r (float64, as many elements)."},
    CKD_METHODS
    {"step", py_step_m, METH_VARARGS, "step(x, up): the next float above (up) or below x."},
    {"steps", py_steps, METH_VARARGS,
     "steps(x, out, up): the next float above (up) or below each element of x, written into\n"
     "out (C-contiguous float64, as many elements)."},
    {"nudge_down", py_nudge_down, METH_O, "A lower bound of the exact result of one rounded operation."},
    {"nudge_up", py_nudge_up, METH_O, "An upper bound of the exact result of one rounded operation."},
    {"add_down", py_add_down, METH_VARARGS, "A lower bound of the exact a + b."},
    {"add_up", py_add_up, METH_VARARGS, "An upper bound of the exact a + b."},
    {"mul_down", py_mul_down, METH_VARARGS, "A lower bound of the exact a * b."},
    {"mul_up", py_mul_up, METH_VARARGS, "An upper bound of the exact a * b."},
    {"cos_enclosure", py_cos_enclosure, METH_VARARGS, "(lo, hi) enclosing cos over [a, b]."},
    {"environment_ok", py_environment_ok, METH_NOARGS,
     "True when the floating-point environment is round-to-nearest with gradual underflow."},
    {"ps_solve", py_ps_solve, METH_VARARGS,
     "PreconditionedSystem.solve over a batch, bit for bit (krawczyk.h)."},
    {"tau_dmag", py_tau_dmag, METH_VARARGS,
     "leg_forces.dtau_magnitude over a batch of boxes, bit for bit (tau.h)."},
    {NULL, NULL, 0, NULL}};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_bounds",
                                    "critera's compiled bounding kernel (see critera.kernel).",
                                    -1, methods};

/* bumped with every change of the functions above: critera.kernel loads only its own
 * (a function added since is looked up by name: an older build runs the numpy code for it) */
#define CK_API 4

PyMODINIT_FUNC PyInit__bounds(void) {
    PyObject *m = PyModule_Create(&module);
    if (m != NULL && PyModule_AddIntConstant(m, "API", CK_API) < 0) {
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
