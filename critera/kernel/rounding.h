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

static inline double ck_add_down(double a, double b) { return ck_nudge_down(a + b); }
static inline double ck_add_up(double a, double b) { return ck_nudge_up(a + b); }
static inline double ck_mul_down(double a, double b) { return ck_nudge_down(a * b); }
static inline double ck_mul_up(double a, double b) { return ck_nudge_up(a * b); }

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

/* fegetround() == FE_TONEAREST and gradual underflow, as the argument above assumes */
static inline int kernel_environment_ok(void) {
    volatile double sub = 0x1p-1022, four = 4.0, one = 1.0, half_ulp = 0x1p-53;
    volatile double q = sub / four;
    return fegetround() == FE_TONEAREST && q != 0.0 && q * four == sub
           && one + half_ulp == one && one + 1.5 * half_ulp != one;
}

#endif
