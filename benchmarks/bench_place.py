"""``critera place`` on the shipped CL cone (examples/cl/cone_apt.toml): a 5 × 5 × 4 grid
of placements (dx, dy in -4:4, rotation 0:360 in four), no refinement, solved serially
and on 2 forked workers in the same run; the two searches must give the same candidates.

    python benchmarks/bench_place.py                 # serial, then --workers 2
    python benchmarks/bench_place.py --workers 1     # serial only
    python benchmarks/bench_place.py --dx=-2:2:3 --dy 0 --rotation-deg 0   # a smaller grid
    python benchmarks/bench_place.py --dx 0 --dy 0 --dz=-3:1:5 --rotation-deg 0   # the height only

Each candidate is a full certified solve of the cone (100 steps at ε = 50).  Wall times
include everything the search does (the first candidate's set-up included); a warm-up solve
of the original placement runs first.
"""

from __future__ import annotations

import argparse
import gc
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PROBLEM = ROOT / "examples" / "cl" / "cone_apt.toml"


def _search(problem, axes, workers):
    from critera.placement_search import search_placements

    gc.collect()
    t0 = time.perf_counter()
    s = search_placements(problem, axes, refine=0, workers=workers)
    return s, time.perf_counter() - t0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dx", default="-4:4:5")
    ap.add_argument("--dy", default="-4:4:5")
    ap.add_argument("--dz", default="0", help="offsets of [placement] z (default 0: not searched)")
    ap.add_argument("--rotation-deg", default="0:360:4")
    ap.add_argument("--workers", type=int, default=2, help="the parallel run (1: serial only)")
    args = ap.parse_args(argv)
    import warnings

    import numpy as np

    from critera.api import load_problem, solve
    from critera.placement_search import parse_axis

    warnings.simplefilter("ignore", RuntimeWarning)
    np.seterr(all="ignore")
    problem = load_problem(PROBLEM)
    axes = (parse_axis("dx", args.dx), parse_axis("dy", args.dy), parse_axis("dz", args.dz),
            parse_axis("rotation_deg", args.rotation_deg))
    t0 = time.perf_counter()
    solve(problem)
    print(f"warm-up: one solve of {PROBLEM.relative_to(ROOT)} in {time.perf_counter() - t0:.2f} s")
    runs = [1] + ([args.workers] if args.workers > 1 else [])
    found = {}
    for w in runs:
        s, wall = _search(problem, axes, w)
        found[w] = s
        best = s.best
        times = sorted(c.elapsed_s for c in s.candidates)
        print(f"workers={w}: {len(s.candidates)} candidates ({s.n_feasible} feasible) in "
              f"{wall:.1f} s wall; per candidate median {times[len(times) // 2]:.2f} s, "
              f"max {times[-1]:.2f} s; best "
              + (f"dx={best.dx:g} dy={best.dy:g} dz={best.dz:g} rot={best.rotation_deg:g} "
                 f"max UB {best.objective:.6g}" if best else "none"))
        found[w].wall = wall
    if len(runs) == 2:
        a, b = found[1], found[args.workers]
        same = [(c.offset, c.status, c.objective) for c in a.candidates] == \
               [(c.offset, c.status, c.objective) for c in b.candidates]
        print(f"speed-up with {args.workers} workers: {a.wall / b.wall:.2f}x; "
              f"same candidates and objectives: {same}")
        return 0 if same else 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
