/* The compiled kernel's one rounding place: every bound the kernel computes is moved
 * outward by the functions of this header, and by no other code (tests/intervals/
 * test_rounding_owner.py checks the kernel's C sources for float-stepping primitives
 * outside this file, as it checks the Python modules outside critera/intervals/rounding.py).
 *
 * The argument is the one of critera/intervals/rounding.py, and the functions below give
 * bit for bit the results of its numpy functions of the same names:
 *
 * - The kernel runs in IEEE-754 binary64 round-to-nearest with gradual underflow (no
 *   flush-to-zero), evaluating each C operation as one binary64 operation: it is compiled
 *   with -fno-fast-math -ffp-contract=off (no FMA contraction, no reassociation) and
 *   refuses to compile where FLT_EVAL_METHOD is not 0 (x87 excess precision).
 *   critera.kernel checks the rounding mode at load (kernel_environment_ok).
 * - nudge_down / nudge_up: if r is the round-to-nearest result of one correctly rounded
 *   operation (+ - * / sqrt) with exact value v, then
 *   nudge_down(r) = r - (|r| 2^-52 + 2^-1074) <= v <= nudge_up(r) = r + (|r| 2^-52 + 2^-1074):
 *   the increment is at least one ulp of r (more than the half ulp of round-to-nearest)
 *   and the subtraction / addition of it is itself rounded to a float at least one ulp
 *   away.  +inf - inf (nan) gives MAX below +inf, -inf stays; nan stays nan.
 * - libm's cos is used only in cos_enclosure, inside the enclosure of cos over an
 *   interval (the argument of critera/intervals/cosrange.py): end values widened by
 *   COS_ABS = 2e-15, which exceeds a 4-ulp error of a value in [-1, 1] (4 * 2^-53
 *   = 4.4e-16; glibc documents at most 1 ulp for cos on x86_64) plus the rounding of
 *   the subtraction, and the extrema +-1 included wherever a multiple of pi may lie in
 *   the interval.  Arguments beyond 2^40 in magnitude, non-finite arguments and widths
 *   of 6 or more give [-1, 1].
 */
#ifndef CRITERA_KERNEL_ROUNDING_H
#define CRITERA_KERNEL_ROUNDING_H

#include <fenv.h>
#include <float.h>
#include <math.h>
#include <stdint.h>

#if !defined(FLT_EVAL_METHOD) || FLT_EVAL_METHOD != 0
#error "critera's kernel needs binary64 evaluation of double expressions (FLT_EVAL_METHOD 0)"
#endif

#define CK_NUDGE 0x1p-52        /* 2^-52 */
#define CK_TINY 0x1p-1074       /* the smallest subnormal */
#define CK_NORMAL_TINY 0x1p-1022
#define CK_MAX DBL_MAX
#define CK_COS_ABS 2e-15
#define CK_PI 3.141592653589793  /* the float nearest pi (below it) */
#define CK_THIN 1e-7             /* cosrange.THIN */
#define CK_NARROW 1.0            /* cosrange.NARROW */
#define CK_HUGE 0x1p40

static inline double ck_nudge_down(double x) {
    double y = x - (fabs(x) * CK_NUDGE + CK_TINY);
    if (y != y) /* inf - inf: +inf becomes MAX; -inf and nan stay */
        y = (x == INFINITY) ? CK_MAX : x;
    return y;
}

static inline double ck_nudge_up(double x) {
    double y = x + (fabs(x) * CK_NUDGE + CK_TINY);
    if (y != y) /* -inf + inf: -inf becomes -MAX; +inf and nan stay */
        y = (x == -INFINITY) ? -CK_MAX : x;
    return y;
}

/* rounding.py's nudge_down_normal / nudge_up_normal (the linear-algebra kernels' margin:
 * |x| 2^-52 + 2^-1022, a zero moved to a normal number), with numpy's minimum / maximum
 * against -+MAX (a nan stays nan: +inf - inf below, -inf + inf above) */
static inline double ck_nudge_down_normal(double x) {
    double y = x - (fabs(x) * CK_NUDGE + CK_NORMAL_TINY);
    return y != y ? y : (y < CK_MAX ? y : CK_MAX);
}

static inline double ck_nudge_up_normal(double x) {
    double y = x + (fabs(x) * CK_NUDGE + CK_NORMAL_TINY);
    return y != y ? y : (y > -CK_MAX ? y : -CK_MAX);
}

static inline double ck_add_down(double a, double b) { return ck_nudge_down(a + b); }
static inline double ck_add_up(double a, double b) { return ck_nudge_up(a + b); }
static inline double ck_mul_down(double a, double b) { return ck_nudge_down(a * b); }
static inline double ck_mul_up(double a, double b) { return ck_nudge_up(a * b); }

/* One float toward -inf / +inf (IEEE nextDown / nextUp, nextafter(x, -+inf) bit for bit,
 * by a step of the binary64 encoding, which is ordered like the floats of each sign:
 * -inf stays, +inf becomes MAX and its mirror; nan stays): a bound of the exact result of
 * one correctly rounded operation that gave x, as rounding.py's down / up. */
static inline double ck_up(double x) {
    if (x != x || x == INFINITY) return x;
    if (x == 0.0) return CK_TINY; /* both zeros */
    union { double d; int64_t i; } u = {x};
    u.i += x > 0.0 ? 1 : -1; /* the next encoding away from / toward zero: -inf gives -MAX */
    return u.d;
}
static inline double ck_down(double x) {
    if (x != x || x == -INFINITY) return x;
    if (x == 0.0) return -CK_TINY;
    union { double d; int64_t i; } u = {x};
    u.i += x > 0.0 ? -1 : 1; /* +inf gives MAX */
    return u.d;
}

/* [xl, xh] + [yl, yh], tightest (rounding.py's argument for arithmetic.add): the
 * round-to-nearest sums, each moved one float outward only where Knuth's TwoSum residual
 * (exact for finite operands without overflow, in binary64 evaluation with no FMA
 * contraction) shows the rounding went inward or is unknown (nan: an infinity, an
 * overflow).  An operand with a nan lower bound (empty) gives nan. */
static inline void ck_interval_add(double xl, double xh, double yl, double yh,
                                   double *lo, double *hi) {
    if (xl != xl || yl != yl) { *lo = NAN; *hi = NAN; return; }
    double s = xl + yl, bb = s - xl, e = (xl - (s - bb)) + (yl - bb);
    *lo = e >= 0 ? s : ck_down(s);
    s = xh + yh; bb = s - xh; e = (xh - (s - bb)) + (yh - bb);
    *hi = e <= 0 ? s : ck_up(s);
}

/* C99 fmin / fmax (a nan operand is skipped; nan only when both are), written out so that
 * the compiler inlines them (without -ffast-math it calls libm's) */
static inline double ck_fmin(double a, double b) { return b != b ? a : (a < b ? a : b); }
static inline double ck_fmax(double a, double b) { return b != b ? a : (a > b ? a : b); }

/* [xl, xh] * [yl, yh] (arithmetic.mul's argument, IEEE 1788: 0 * entire = 0): the min / max
 * of the four endpoint products (fmin / fmax skip the nan of 0 * inf, whose interval value
 * 0 is then still in the hull; all four nan only for [0, 0] * entire, exactly [0, 0]) moved
 * outward by ck_nudge_down / ck_nudge_up, then clipped at 0 where the operands' signs fix
 * the product's sign.  An empty operand (nan lower bound) gives nan. */
static inline void ck_interval_mul(double xl, double xh, double yl, double yh,
                                   double *lo, double *hi) {
    if (xl != xl || yl != yl) { *lo = NAN; *hi = NAN; return; }
    double p1 = xl * yl, p2 = xl * yh, p3 = xh * yl, p4 = xh * yh;
    double l = ck_fmin(ck_fmin(p1, p2), ck_fmin(p3, p4));
    double h = ck_fmax(ck_fmax(p1, p2), ck_fmax(p3, p4));
    l = l != l ? 0.0 : ck_nudge_down(l);
    h = h != h ? 0.0 : ck_nudge_up(h);
    int xp = xl >= 0, xn = xh <= 0, yp = yl >= 0, yn = yh <= 0;
    if ((xp && yp) || (xn && yn)) l = l > 0.0 ? l : 0.0;
    if ((xp && yn) || (xn && yp)) h = h < 0.0 ? h : 0.0;
    *lo = l;
    *hi = h;
}

/* One quotient a / b rounded down / up (arithmetic._qdown / _qup): exact where a is 0 or
 * either is infinite (then a signed zero becomes +0); otherwise one float outward, and a
 * lower bound of a positive quotient not below 0, an upper bound of a negative one not
 * above 0. */
static inline double ck_qdown(double a, double b) {
    double q = a / b;
    if (a == 0 || isinf(a) || isinf(b)) return q == 0 ? 0.0 : q;
    double d = ck_down(q);
    if ((a > 0) == (b > 0)) d = (d != d) ? d : (d > 0.0 ? d : 0.0);
    return d;
}
static inline double ck_qup(double a, double b) {
    double q = a / b;
    if (a == 0 || isinf(a) || isinf(b)) return q == 0 ? 0.0 : q;
    double u = ck_up(q);
    if ((a > 0) != (b > 0)) u = (u != u) ? u : (u < 0.0 ? u : 0.0);
    return u;
}

/* [xl, xh] / [yl, yh], IEEE 1788 (arithmetic.div's cases): {x / y : y != 0}; a divisor
 * [0, 0] or an empty operand gives nan (empty), a divisor with 0 inside gives the entire
 * line, a divisor [0, d] or [c, 0] the half-unbounded result, 0 / Y = 0. */
static inline void ck_interval_div(double xl, double xh, double yl, double yh,
                                   double *lo, double *hi) {
    if (xl != xl || yl != yl || (yl == 0 && yh == 0)) { *lo = NAN; *hi = NAN; return; }
    int pos0 = yl == 0 && yh > 0, neg0 = yl < 0 && yh == 0, inner = yl < 0 && yh > 0;
    double l = -INFINITY, h = INFINITY;
    if (!(pos0 || neg0 || inner)) {
        l = ck_fmin(ck_fmin(ck_qdown(xl, yl), ck_qdown(xl, yh)),
                    ck_fmin(ck_qdown(xh, yl), ck_qdown(xh, yh)));
        h = ck_fmax(ck_fmax(ck_qup(xl, yl), ck_qup(xl, yh)), ck_fmax(ck_qup(xh, yl), ck_qup(xh, yh)));
    }
    if (pos0 && xh <= 0) h = ck_qup(xh, yh);
    if (pos0 && xl >= 0) l = ck_qdown(xl, yh);
    if (neg0 && xh <= 0) l = ck_qdown(xh, yl);
    if (neg0 && xl >= 0) h = ck_qup(xl, yl);
    if (xl == 0 && xh == 0) { l = 0.0; h = 0.0; }
    *lo = l;
    *hi = h;
}

/* numpy's minimum / maximum: nan if either is nan */
static inline double ck_min(double a, double b) { return (a != a || b != b) ? NAN : (a < b ? a : b); }
static inline double ck_max(double a, double b) { return (a != a || b != b) ? NAN : (a > b ? a : b); }

/* An enclosure [*lo, *hi] of cos over [xl, xh] (cosrange.cos_range's argument, per element):
 * the general bound (end values widened by COS_ABS, +-1 wherever a multiple of pi may lie
 * inside: every multiple of pi in the interval is >= k pi, k = ceil((xl - m)/pi), the margin
 * m = 1e-15 (|xl| + |xh| + 8) covering the rounding of x/pi and of k pi, and a width below 6
 * leaves room for k and k + 1 only), intersected, for widths <= NARROW, with the narrow
 * bound (an end within 1 of j pi has |cos| > 0.54 with the sign of cos(j pi)) and, for
 * widths <= THIN, with the thin bound (an extremum inside moves the range by at most w^2/2).
 * Each is an enclosure; so is their intersection, and it is inside whichever of them the
 * numpy path picks for a batch. */
static inline void ck_cos_enclosure(double xl, double xh, double *lo, double *hi) {
    double w = xh - xl;
    if (!(w < 6.0) || !(fabs(xl) < CK_HUGE) || !(fabs(xh) < CK_HUGE)) {
        *lo = -1.0;
        *hi = 1.0;
        return;
    }
    double ca = cos(xl), cb = cos(xh);
    double mn = ca < cb ? ca : cb, mx = ca < cb ? cb : ca;
    double glo = mn - CK_COS_ABS, ghi = mx + CK_COS_ABS;
    double m = 1e-15 * (fabs(xl) + fabs(xh) + 8.0);
    double k = ceil((xl - m) / CK_PI);
    double top = xh + m;
    int in0 = k * CK_PI <= top;
    int in1 = (k + 1.0) * CK_PI <= top;
    int even = (((long long)k) & 1) == 0; /* |k| < 2^39: the cast is exact */
    int has_max = even ? in0 : in1, has_min = even ? in1 : in0;
    double h = has_max ? 1.0 : (ghi < 1.0 ? ghi : 1.0);
    double l = has_min ? -1.0 : (glo > -1.0 ? glo : -1.0);
    if (w <= CK_NARROW) {
        int upward = ca + cb > 0.0;
        double hn = (in0 && upward) ? 1.0 : (ghi < 1.0 ? ghi : 1.0);
        double ln = (in0 && !upward) ? -1.0 : (glo > -1.0 ? glo : -1.0);
        if (hn < h) h = hn;
        if (ln > l) l = ln;
    }
    if (w <= CK_THIN) {
        double slack = ck_nudge_up(w * w); /* >= w^2/2 with room for the rounding of w */
        double lt = mn <= -0.5 ? ck_add_down(glo, -slack) : glo;
        double ht = mx >= 0.5 ? ck_add_up(ghi, slack) : ghi;
        if (lt < -1.0) lt = -1.0;
        if (ht > 1.0) ht = 1.0;
        if (ht < h) h = ht;
        if (lt > l) l = lt;
    }
    *lo = l;
    *hi = h;
}

/* linear_system._bound, bit for bit: an upper bound of the exact value of a non-negative
 * expression whose float value v was computed in round-to-nearest with at most k units
 * (the lemma above critera.intervals.linear_system._bound: every +, * and dot product of
 * non-negative floats counted along each path, any summation order), fl(fl(v F_k) + ATOL)
 * with F_k = 1 + (k + 2) 2^-52 (exact for k < 2^50) >= (1 - u)^-(k + 2), which also covers
 * the two roundings of the bound itself, and ATOL = 2^-900 far above every underflow
 * allowance of the expressions bounded.  nan stays nan, overflow gives +inf.  CK_TWO_U
 * (2u = 2^-52) is the relative allowance 2u|c| of a rounded centre c in those bounds. */
#define CK_ATOL 0x1p-900
#define CK_TWO_U CK_NUDGE
static inline double ck_bound(double v, int k) {
    double f = 1.0 + (k + 2) * CK_NUDGE;
    v = v * f;
    return v + CK_ATOL;
}

/* fegetround() == FE_TONEAREST and gradual underflow, as the argument above assumes */
static inline int kernel_environment_ok(void) {
    volatile double sub = 0x1p-1022, four = 4.0, one = 1.0, half_ulp = 0x1p-53;
    volatile double q = sub / four;
    return fegetround() == FE_TONEAREST && q != 0.0 && q * four == sub
           && one + half_ulp == one && one + 1.5 * half_ulp != one;
}

#endif
