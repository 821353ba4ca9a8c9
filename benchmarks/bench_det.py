"""Time det_enclosure (critera.intervals.determinant) over batches of boxes, numpy path and
compiled kernel in turn.

    python benchmarks/bench_det.py [--sizes 13,200,2800] [--repeat 15] [--clock cpu|wall]
    python benchmarks/bench_det.py --solve examples/paper/cone.toml [--repeat 4]

The boxes are 6 x 6 interval matrices of relative radius 1e-6 around random matrices (the
batch sizes of the cone's singularity constraint run from 2 to 2,800 boxes). For each
size the two paths (``CRITERA_KERNEL=numpy`` and ``compiled``) take turns, one call each,
``--repeat`` times after a warm-up; the medians per call are printed, and whether the two
paths gave the same floats.

``--solve PROBLEM`` times ``critera.api.solve`` instead, in one process, with the kernel's
determinant hooks (``compiled_enclosure``, ``compiled_preconditioners``, ``compiled_tail``
of critera.intervals.determinant) off and on in turn (who goes first swapping every
round), ``--repeat`` rounds after a warm-up of each: the medians of the solve's CPU and of
the CPU inside ``det_enclosure``.
"""

from __future__ import annotations

import argparse
import gc
import os
import statistics
import time

import numpy as np

import critera.kinematics  # noqa: F401  (installs the kernel's hooks)
from critera import kernel
from critera.intervals.determinant import det_enclosure


def _use(path: str) -> None:
    os.environ[kernel.ENV] = path
    kernel.reset()


def solve_rounds(problem: str, repeat: int, clock) -> None:
    """The ``--solve`` mode (see the module)."""
    from critera import evaluation
    from critera.api import load_problem, solve
    from critera.intervals import determinant
    from critera.kinematics import determinant as kdet

    names = ("compiled_enclosure", "compiled_preconditioners", "compiled_tail")
    hooks = [getattr(determinant, n) for n in names]
    inside = [0.0]

    def timed(lo, hi):
        t0 = clock()
        try:
            return det_enclosure(lo, hi)
        finally:
            inside[0] += clock() - t0

    kdet.det_enclosure = evaluation.det_enclosure = timed
    times = {False: [], True: []}
    dets = {False: [], True: []}
    for r in range(-1, repeat):
        for on in ((False, True) if r % 2 else (True, False)):
            for n, h in zip(names, hooks):
                setattr(determinant, n, h if on else None)
            p = load_problem(problem)
            gc.collect()
            inside[0] = 0.0
            t0 = clock()
            solve(p)
            if r >= 0:
                times[on].append(clock() - t0)
                dets[on].append(inside[0])
    for on in (False, True):
        print(f"det hooks {'on ' if on else 'off'}: solve {statistics.median(times[on]):.3f} s "
              f"(min {min(times[on]):.3f}), det_enclosure {statistics.median(dets[on]):.3f} s")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="13,200,2800")
    ap.add_argument("--repeat", type=int, default=15)
    ap.add_argument("--clock", choices=("cpu", "wall"), default="cpu")
    ap.add_argument("--solve", metavar="PROBLEM")
    args = ap.parse_args()
    clock = time.process_time if args.clock == "cpu" else time.perf_counter
    if args.solve:
        _use("compiled")
        return solve_rounds(args.solve, args.repeat, clock)
    rng = np.random.default_rng(28)
    print(f"clock: {args.clock}; median ms per call (numpy path / compiled kernel)")
    for n in (int(s) for s in args.sizes.split(",")):
        A = rng.standard_normal((n, 6, 6))
        r = 1e-6 * np.abs(A) + 1e-9
        lo, hi = A - r, A + r
        times = {"numpy": [], "compiled": []}
        out = {}
        for path in times:  # warm-up (and the kernel's one-time checks)
            _use(path)
            out[path] = det_enclosure(lo, hi)
        gc.disable()
        try:
            for _ in range(args.repeat):
                for path in times:
                    _use(path)
                    t0 = clock()
                    det_enclosure(lo, hi)
                    times[path].append(clock() - t0)
        finally:
            gc.enable()
        same = all(np.array_equal(a, b) for a, b in zip(out["numpy"], out["compiled"]))
        a, b = (statistics.median(times[p]) * 1e3 for p in ("numpy", "compiled"))
        print(f"{n:6d} boxes: {a:8.3f} / {b:8.3f} ms  ({b / a:.3f}); same floats: {same}")


if __name__ == "__main__":
    main()
