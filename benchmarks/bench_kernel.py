"""Time the prepared forms' hot pass (the 42 forms of M and ρ² over a batch of φ-boxes)
on its implementations: the numpy path, the compiled C kernel, and numba.

    python benchmarks/bench_kernel.py            # numpy and the C kernel (as built)
    python benchmarks/bench_kernel.py --numba    # numba too (where numba is installed)

numba is no dependency of critera: to compare it, install it in a separate environment
(``python3 -m venv /tmp/numba-venv && /tmp/numba-venv/bin/pip install numba numpy``) and
run this script with that interpreter and ``PYTHONPATH`` set to the repository (only
:mod:`critera.intervals` and :mod:`critera.kernel` are imported, which need numpy only).

Per-box times are medians of repeated runs (``--repeat``) at batches of 8, 72, 320 and
1,000 boxes of width 1e-3, forms shared by every box (a fixed partial pose).  numba's
first-call time (compilation, in this process, without a cache) is printed too.  The
numba kernel below follows ``critera/kernel/rounding.h`` line by line; it is a comparison,
not a path of critera.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time

import numpy as np

from critera.intervals.trigforms import prepare

BATCHES = (8, 72, 320, 1000)


def _forms(rng):
    a = rng.normal(size=(1, 7, 6)) * 50
    b = rng.normal(size=(1, 7, 6)) * 50
    g = rng.normal(size=(1, 7, 6)) * 3000
    return prepare(a, a, b, b, g, g)


def per_box(fn, n, repeat):
    """Median seconds per box of ``fn()`` (each run repeated until it takes ~2 ms)."""
    fn()
    t0 = time.perf_counter()
    fn()
    one = max(time.perf_counter() - t0, 1e-7)
    inner = max(1, int(2e-3 / one))
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(inner):
            fn()
        times.append((time.perf_counter() - t0) / inner)
    return statistics.median(times) / n


def numba_kernel():
    """The forms over the boxes in numba (``njit``, no fast-math), the rounding of
    rounding.h written again in Python; returns ``(function, first-call seconds)``."""
    import numba

    NUDGE, TINY, MAX, ABS, PI = 2.0**-52, 5e-324, sys.float_info.max, 2e-15, np.pi

    @numba.njit(inline="always")
    def ndown(x):
        y = x - (abs(x) * NUDGE + TINY)
        if y != y:
            y = MAX if x == np.inf else x
        return y

    @numba.njit(inline="always")
    def nup(x):
        y = x + (abs(x) * NUDGE + TINY)
        if y != y:
            y = -MAX if x == -np.inf else x
        return y

    @numba.njit(inline="always")
    def cos_enc(xl, xh):
        w = xh - xl
        if not (w < 6.0) or not (abs(xl) < 2.0**40) or not (abs(xh) < 2.0**40):
            return -1.0, 1.0
        ca, cb = np.cos(xl), np.cos(xh)
        mn, mx = min(ca, cb), max(ca, cb)
        glo, ghi = mn - ABS, mx + ABS
        m = 1e-15 * (abs(xl) + abs(xh) + 8.0)
        k = np.ceil((xl - m) / PI)
        top = xh + m
        in0 = k * PI <= top
        in1 = (k + 1.0) * PI <= top
        even = np.fmod(k, 2.0) == 0.0
        has_max = in0 if even else in1
        has_min = in1 if even else in0
        h = 1.0 if has_max else min(ghi, 1.0)
        lo = -1.0 if has_min else max(glo, -1.0)
        if w <= 1.0:
            up = ca + cb > 0.0
            h = min(h, 1.0 if (in0 and up) else min(ghi, 1.0))
            lo = max(lo, -1.0 if (in0 and not up) else max(glo, -1.0))
        if w <= 1e-7:
            slack = nup(w * w)
            lt = ndown(glo - slack) if mn <= -0.5 else glo
            ht = nup(ghi + slack) if mx >= 0.5 else ghi
            h = min(h, min(ht, 1.0))
            lo = max(lo, max(lt, -1.0))
        return lo, h

    @numba.njit
    def over(rl, rh, sl, sh, gl, gh, pl, ph, lo, hi):
        n, F = lo.shape
        for i in range(n):
            for f in range(F):
                cl, ch = cos_enc(ndown(pl[i] + sl[f]), nup(ph[i] + sh[f]))
                p_lo = rl[f] * cl if cl >= 0 else rh[f] * cl
                p_hi = rh[f] * ch if ch >= 0 else rl[f] * ch
                lo[i, f] = ndown(ndown(p_lo) + gl[f])
                hi[i, f] = nup(nup(p_hi) + gh[f])

    z = np.zeros(1)
    t0 = time.perf_counter()
    over(z, z, z, z, z, z, z, z, np.zeros((1, 1)), np.zeros((1, 1)))
    return over, time.perf_counter() - t0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=15)
    ap.add_argument("--numba", action="store_true")
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    P = _forms(rng)
    from critera.kernel import forms as kforms
    from critera.kernel import kernel

    compiled = kernel() is not None
    nb = None
    if args.numba:
        nb, first = numba_kernel()
        print(f"numba first call (compilation): {first:.2f} s")
    flat = [np.ascontiguousarray(np.asarray(getattr(P, a)).reshape(42))
            for a in ("r_lo", "r_hi", "s_lo", "s_hi", "g_lo", "g_hi")]
    print(f"{'boxes':>6} {'numpy µs/box':>13} {'C µs/box':>9} {'numba µs/box':>13}")
    for n in BATCHES:
        lo = rng.uniform(-np.pi, np.pi, size=(n, 1, 1))
        hi = lo + 1e-3
        t_np = per_box(lambda: P.over_numpy(lo, hi), n, args.repeat)
        t_c = per_box(lambda: kforms.forms_over(P, lo, hi), n, args.repeat) if compiled else None
        t_nb = None
        if nb is not None:
            pl, ph = lo.reshape(n), hi.reshape(n)
            out_lo, out_hi = np.empty((n, 42)), np.empty((n, 42))
            t_nb = per_box(lambda: nb(*flat, pl, ph, out_lo, out_hi), n, args.repeat)
            ref = P.over_numpy(lo, hi)
            assert np.all(out_lo >= ref[0].reshape(n, 42)) and np.all(out_hi <= ref[1].reshape(n, 42))

        def fmt(t):
            return f"{t * 1e6:9.3f}" if t is not None else "        —"
        print(f"{n:6d} {fmt(t_np):>13} {fmt(t_c):>9} {fmt(t_nb):>13}")


if __name__ == "__main__":
    main()
