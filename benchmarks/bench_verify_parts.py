"""Where a block of ``critera verify`` spends its CPU: one chunk of segments of a program
(the first 4,096 moves after the first), its boxes ``s ∈ [0, 1]`` classified as
``certify_segments`` classifies them first (the direct enclosures), part by part in the
constraints' order, each the least CPU time of ``--repeat`` runs (the machine is shared:
the least is the figure least disturbed), in µs a segment; and the reading of the whole
program (``read_moves``), in µs a block.

    python benchmarks/bench_verify_parts.py c100k.ngc [--robot examples/robots/example.toml]
        [--det-min 1e9] [--repeat 9]

The parts share what the context caches (the forms, M): each part is charged what it
computes first.  Every constraint is handed no earlier states (``states_so_far`` None), so
the leg interference and the keep-outs may classify more than in a run.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
CHUNK = 4096


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("program", type=Path)
    ap.add_argument("--robot", type=Path, default=ROOT / "examples" / "robots" / "example.toml")
    ap.add_argument("--det-min", type=float, default=1e9)
    ap.add_argument("--repeat", type=int, default=9)
    args = ap.parse_args()

    from critera.api import default_registry, load_robot
    from critera.evaluation import ProblemFunctions
    from critera.verify.program import post_reader, verify_problem
    from critera.verify.reader import read_moves
    from critera.verify.segments import segment_context

    reg = default_registry()
    funcs = ProblemFunctions(verify_problem(load_robot(args.robot, reg), reg,
                                            det_min=args.det_min), reg)
    reader = post_reader(reg, "linuxcnc-genhexkins")
    best_read, count = np.inf, 0
    for _ in range(max(1, args.repeat // 3)):
        t = time.process_time()
        count = sum(1 for _ in read_moves(args.program, reader, None))
        best_read = min(best_read, time.process_time() - t)
    moves = []
    for m in read_moves(args.program, reader, None):
        moves.append(m)
        if len(moves) > CHUNK:
            break
    moves = moves[1:]
    q1 = np.array([m.end for m in moves], float)
    q0 = np.array([m.start for m in moves], float)
    lo, hi = np.zeros(len(moves)), np.ones(len(moves))
    times: dict = {}
    for _ in range(args.repeat):
        t = time.process_time()
        ctx = segment_context(funcs, q0, q1, lo, hi, centred=False)
        parts = [("segment forms", time.process_time() - t)]
        for c in funcs.constraints:
            ctx.states_so_far = None
            t = time.process_time()
            c.classify(ctx)
            parts.append((c.name, time.process_time() - t))
        for name, v in parts:
            times[name] = min(times.get(name, np.inf), v)
    n = len(moves)
    print(f"{'reading':18s} {best_read / count * 1e6:6.2f} µs a block ({count} blocks)")
    for name, v in times.items():
        print(f"{name:18s} {v / n * 1e6:6.2f} µs a segment")
    print(f"{'classified, total':18s} {sum(times.values()) / n * 1e6:6.2f} µs a segment "
          f"({n} segments, least of {args.repeat})")


if __name__ == "__main__":
    main()
