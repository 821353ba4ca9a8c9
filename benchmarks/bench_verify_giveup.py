"""``critera verify`` under tolerances: a singularity margin that the tolerances break, with
and without the early give-up of the segments halving cannot decide.

The program: the four blocks of the nategh2009 pocket of tests/verify/test_tolerance_segments.py
(its robot, with joint ±0.05 / ±0.03, leg length ±0.02, tracking ±0.02 / ±0.01°);
``det_rel_min`` set to (1 − f) times the nominal robot's least |det J_n| along the program
for each ``--f``.  ``critera.verify.certify.HOPELESS_FROM`` is 32 (the give-up) or 10⁹ (off:
full halving up to the crowding of 512 boxes), interleaved, ``--repeat`` times each; printed:
the verdicts per segment (the same both ways), the boxes and the median CPU time
(``time.process_time``) of ``verify_program``."""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT / "tests"), str(ROOT / "tests" / "verify")]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--f", type=float, nargs="+", default=[1e-3, 1e-2, 2e-2, 3e-2])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    import test_tolerance_segments as t

    from critera.verify import certify
    from critera.verify.program import verify_program

    path = t._program(Path(tempfile.mkdtemp(prefix="bench-giveup-")))
    base = t._det_n_min(t._problem(None, None).robot)
    print("f | verdicts | boxes off -> on | median cpu s off -> on")
    for f in args.f:
        p = t._problem(t.TOL, t.TRK, det_min=0.0, det_rel_min=base * (1 - f))
        times, res = {10 ** 9: [], 32: []}, {}
        for _ in range(args.repeat):
            for h in times:
                certify.HOPELESS_FROM = h
                c = time.process_time()
                res[h] = verify_program(path, p)
                times[h].append(time.process_time() - c)
        off, on = res[10 ** 9], res[32]
        assert list(off.seg_status) == list(on.seg_status)
        print(f"{f:g} | {[int(s) for s in on.seg_status]} | {off.boxes} -> {on.boxes} | "
              f"{statistics.median(times[10 ** 9]):.3f} -> {statistics.median(times[32]):.3f}")


if __name__ == "__main__":
    main()
