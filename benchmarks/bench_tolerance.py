"""What a tolerance costs: each problem solved nominally and with a [tolerance] / [tracking].

    python benchmarks/bench_tolerance.py [--repeat 3] [--only circle50 ...] [--clock cpu]
        [--joint 0.05] [--leg-length 0.02] [--position 0.01] [--orientation-deg 0.005]
        [--shipped]

The tolerances (robot units and degrees, the sizes of issue 26's example by default) are set
on the problem's robot in code (``Robot.tolerance`` / ``Robot.tracking``: what the robot
file's ``[tolerance]`` and the problem file's ``[tracking]`` give), replacing any the files
have (``--shipped``: the files' own, as shipped; genhexkins and nategh2009 state theirs);
"nominal" clears them.  Per problem and variant: the median wall time (``--clock cpu``:
the process's CPU time) of ``critera.api.solve`` over ``--repeat`` runs after one warm-up run, the two variants
interleaved (the machine is shared: both see the same load), the garbage collector paused
while timing; the steps certified / failed, the boxes evaluated (the sum over the steps, or
the pose's), the largest leg margin, and whether every certified answer (φ, φ-ranges,
bounds) is the nominal one.
"""

from __future__ import annotations

import argparse
import dataclasses
import gc
import statistics
import sys
import time
import warnings
from pathlib import Path

from critera.api import load_problem, solve
from critera.model.tolerance import Tolerance, Tracking

EX = Path(__file__).resolve().parents[1] / "examples"
PROBLEMS = {
    "circle50": EX / "paper" / "circle_eps50.toml",
    "cone50": EX / "paper" / "cone.toml",
    "genhexkins_pocket": EX / "genhexkins" / "pocket.toml",
    "genhexkins_pose": EX / "genhexkins" / "pose.toml",
    "nategh2009_pocket": EX / "nategh2009" / "pocket.toml",
    "mm_hexapod_pocket": EX / "mm_hexapod" / "pocket.toml",
}
CLOCKS = {"wall": time.perf_counter, "cpu": time.process_time}


def answers(r):
    if r.kind == "pose":
        a = r.pose
        return [(r.status, a.phi, a.phi_range, a.lower_bound, a.upper_bound)]
    return [(s.status, s.t0, s.t1, s.phi, s.phi_range, s.lower_bound, s.upper_bound,
             s.feasible_range, s.optimal_range) for s in r.steps]


def summary(r):
    if r.kind == "pose":
        return ("ok" if r.status == "ok" else r.status), r.pose.boxes if r.pose else 0
    ok = sum(s.status == "ok" for s in r.steps)
    return f"{ok}/{len(r.steps) - ok}", sum(s.boxes for s in r.steps)


def timed(problem, clock=time.perf_counter):
    gc.collect()
    gc.disable()
    try:
        t = clock()
        r = solve(problem)
        return clock() - t, r
    finally:
        gc.enable()


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--only", action="append", choices=list(PROBLEMS))
    ap.add_argument("--joint", type=float, default=0.05)
    ap.add_argument("--leg-length", type=float, default=0.02)
    ap.add_argument("--position", type=float, default=0.01)
    ap.add_argument("--orientation-deg", type=float, default=0.005)
    ap.add_argument("--clock", choices=list(CLOCKS), default="wall")
    ap.add_argument("--shipped", action="store_true",
                    help="the tolerance variant with the files' own [tolerance] / [tracking]")
    a = ap.parse_args(argv)
    clock = CLOCKS[a.clock]
    tol = Tolerance((a.joint,) * 6, (a.joint,) * 6, a.leg_length)
    trk = Tracking(a.position, a.orientation_deg)
    if a.shipped:
        print("tolerance: the files' own [tolerance] and [tracking] (robot units)")
    else:
        print(f"tolerance: joint ±{a.joint:g}, leg_length ±{a.leg_length:g}; tracking: position "
              f"±{a.position:g}, orientation ±{a.orientation_deg:g}° (robot units)")
    print(f"| problem | variant | steps ok/failed | boxes | leg margin | median {a.clock} time "
          "| answers |")
    print("|---|---|---|---|---|---|---|")
    for name in a.only or list(PROBLEMS):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            p = load_problem(PROBLEMS[name])
        p = dataclasses.replace(p, compare=[])
        variants = {"nominal": dataclasses.replace(
                        p, robot=dataclasses.replace(p.robot, tolerance=None, tracking=None)),
                    "tolerance": p if a.shipped else dataclasses.replace(
                        p, robot=dataclasses.replace(p.robot, tolerance=tol, tracking=trk))}
        times = {k: [] for k in variants}
        results = {}
        for k, q in variants.items():  # warm-up
            results[k] = timed(q)[1]
        for _ in range(a.repeat):
            for k, q in variants.items():
                t, results[k] = timed(q, clock)
                times[k].append(t)
        same = answers(results["nominal"]) == answers(results["tolerance"])
        for k, q in variants.items():
            steps, boxes = summary(results[k])
            note = "—" if k == "nominal" else ("identical" if same else "differ")
            print(f"| {name} | {k} | {steps} | {boxes} | {float(max(q.robot.leg_margin)):.4g} | "
                  f"{statistics.median(times[k]):.2f} s | {note} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
