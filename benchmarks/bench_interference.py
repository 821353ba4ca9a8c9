"""Time the certified solver with and without the legs' interference (issue: 15 pairs and
the spindle housing must not make the circle or the pocket more than 1.5× slower).

    python benchmarks/bench_interference.py [--repeat 3] [--only pose|circle|pocket|mm_pocket]
                                            [--clock wall|cpu]

Problems: the reference pose and circle (examples/paper/pose.toml, circle.toml, robot
example.toml) and the
pocket passes of examples/nategh2009/pocket.toml and examples/mm_hexapod/pocket.toml.
Each shipped robot has a ``[legs]`` table (no joint region: all 15 pairs are checked
over the whole legs) and a spindle housing.  Three variants of each problem, the same
file otherwise:

- ``lines``: the robot without ``[legs]`` and ``[[keepout]]`` (the legs as lines: the
  constraints are off);
- ``pairs``: ``[legs]`` only (``leg_interference``, 15 pairs);
- ``pairs+housing``: as shipped (``leg_interference`` and ``keepout``).

Each variant is solved once to warm up, then ``--repeat`` times, the variants taking turns
(so that a shared machine's load falls on all of them alike), the garbage collector
paused while timing; the median time of ``solve(problem)`` is printed with its ratio to
``lines``, and whether the certified steps are the same (status and φ) as ``lines``'.
``--clock cpu``: the process's CPU time (:func:`time.process_time`) instead of the wall
time, steadier on a machine whose cores other jobs share (the solve runs on one core).
"""

from __future__ import annotations

import argparse
import dataclasses
import gc
import statistics
import time
from pathlib import Path

from critera.api import load_problem, solve

ROOT = Path(__file__).resolve().parents[1]
PROBLEMS = {
    "pose": ROOT / "examples" / "paper" / "pose.toml",
    "circle": ROOT / "examples" / "paper" / "circle.toml",
    "pocket": ROOT / "examples" / "nategh2009" / "pocket.toml",
    "mm_pocket": ROOT / "examples" / "mm_hexapod" / "pocket.toml",
}


def variants(problem):
    robot = problem.robot
    return {
        "lines": dataclasses.replace(problem, robot=dataclasses.replace(robot, legs=None,
                                                                        keepouts=())),
        "pairs": dataclasses.replace(problem, robot=dataclasses.replace(robot, keepouts=())),
        "pairs+housing": problem,
    }


def _steps(result):
    if result.steps is None:  # a fixed pose: its status and certified answer
        return [(result.status, repr(result.pose))]
    return [(s.status, None if s.phi is None else round(s.phi, 9)) for s in result.steps]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--only", action="append", choices=sorted(PROBLEMS))
    ap.add_argument("--clock", choices=("wall", "cpu"), default="wall")
    args = ap.parse_args()
    clock = time.process_time if args.clock == "cpu" else time.perf_counter
    print(f"{'problem':<10} {'variant':<14} {'median s':>9} {'ratio':>6}  steps ok/failed  same as lines")
    for name in args.only or [k for k in PROBLEMS if k != "pose"]:
        problem = load_problem(PROBLEMS[name])
        assert problem.robot.legs is not None and not problem.robot.legs.zones
        vs = variants(problem)
        results = {k: solve(p) for k, p in vs.items()}  # warm-up, and the answers compared
        times = {k: [] for k in vs}
        was = gc.isenabled()
        gc.disable()
        try:
            for _ in range(args.repeat):
                for k, p in vs.items():
                    t0 = clock()
                    solve(p)
                    times[k].append(clock() - t0)
        finally:
            if was:
                gc.enable()
        base = statistics.median(times["lines"])
        for k in vs:
            med = statistics.median(times[k])
            st = [s[0] for s in _steps(results[k])]
            same = _steps(results[k]) == _steps(results["lines"])
            print(f"{name:<10} {k:<14} {med:9.4f} {med / base:6.2f}  "
                  f"{st.count('ok'):>4}/{st.count('failed'):<4}       {'yes' if same else 'NO'}",
                  flush=True)


if __name__ == "__main__":
    main()
