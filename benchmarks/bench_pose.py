"""Time the certified pose solver (the reference pose, docs/examples.md) beside an uncertified dense grid.

    python benchmarks/bench_pose.py [--repeat 21] [--kernel both|numpy|compiled]

In-process, after a warm-up run; medians of repeated runs, with the garbage
collector paused while timing (as timeit does).  The dense grid is
36,000 φ values evaluated with the point kinematics (no certificate) in one
vectorised call.

``--kernel both`` times every solve on the numpy bounding path and on the compiled kernel
(``CRITERA_KERNEL``, docs/solver.md), the runs interleaved (numpy, kernel, numpy, …) so
that both see the same load on the machine; ``numpy`` / ``compiled`` time one path.
"""

from __future__ import annotations

import argparse
import gc
import os
import statistics
import time
from pathlib import Path

import numpy as np

from critera.api import load_problem, solve
from critera.evaluation import ProblemFunctions

POSE = Path(__file__).resolve().parents[1] / "examples" / "paper" / "pose.toml"


def median_time(fn, repeat):
    """Median wall time of ``fn()`` after one warm-up call; the garbage collector is
    paused while timing, as :mod:`timeit` does."""
    fn()  # warm-up
    times = []
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        for _ in range(repeat):
            t0 = time.perf_counter()
            fn()
            times.append(time.perf_counter() - t0)
    finally:
        if was_enabled:
            gc.enable()
    return statistics.median(times)


def use_kernel(path: str) -> None:
    """Switch this process's bounding path (``CRITERA_KERNEL``: numpy, compiled or auto)."""
    from critera import kernel

    os.environ[kernel.ENV] = path
    kernel.reset()


def interleaved_medians(fns: dict, repeat: int) -> dict:
    """Median wall time of each ``fns[path]()`` on its bounding path, after one warm-up
    call each; the timed runs alternate between the paths (garbage collector paused)."""
    times = {k: [] for k in fns}
    for k, fn in fns.items():
        use_kernel(k)
        fn()  # warm-up
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        for _ in range(repeat):
            for k, fn in fns.items():
                use_kernel(k)
                t0 = time.perf_counter()
                fn()
                times[k].append(time.perf_counter() - t0)
    finally:
        if was_enabled:
            gc.enable()
        use_kernel("auto")
    return {k: statistics.median(v) for k, v in times.items()}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=21)
    ap.add_argument("--kernel", choices=("auto", "numpy", "compiled", "both"), default="auto",
                    help="the bounding path(s) to time (both: interleaved, numpy and compiled)")
    args = ap.parse_args()
    if args.kernel not in ("auto", "both"):
        use_kernel(args.kernel)
    problem = load_problem(POSE)
    funcs = ProblemFunctions(problem)
    phi = np.linspace(-np.pi, np.pi, 36_000, endpoint=False)

    def grid():
        ctx = funcs.point_context(phi)
        c = funcs.criterion_point(ctx)
        ok = funcs.feasible_point(ctx)
        return phi[ok][np.argmin(c[ok])]

    t_grid = median_time(grid, args.repeat)
    print(f"uncertified grid, 36,000 φ: {t_grid * 1e3:8.2f} ms (median of {args.repeat})")
    for eps in (50.0, 10.0, 0.1, 0.001):
        if args.kernel == "both":
            ts = interleaved_medians({p: (lambda: solve(problem, accuracy=eps))
                                      for p in ("numpy", "compiled")}, args.repeat)
            for path, t in ts.items():
                use_kernel(path)
                a = solve(problem, accuracy=eps).pose
                print(f"certified  eps = {eps:<6g} {path:>8}: {t * 1e3:8.2f} ms  boxes {a.boxes:5d}  "
                      f"[LB, UB] = [{a.lower_bound:.10f}, {a.upper_bound:.10f}]  "
                      f"ratio to grid {t / t_grid:5.2f}")
            use_kernel("auto")
            print(f"                 kernel / numpy: {ts['compiled'] / ts['numpy']:.2f}")
            continue
        result = solve(problem, accuracy=eps)
        t = median_time(lambda: solve(problem, accuracy=eps), args.repeat)
        a = result.pose
        print(f"certified  eps = {eps:<6g}: {t * 1e3:8.2f} ms  boxes {a.boxes:5d}  "
              f"[LB, UB] = [{a.lower_bound:.6f}, {a.upper_bound:.6f}]  "
              f"φ = {np.degrees(a.phi):.5f}°  ratio to grid {t / t_grid:5.2f}")


if __name__ == "__main__":
    main()
