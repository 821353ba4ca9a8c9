"""``critera verify`` on a 10,000-block program, beside solving the same path and beside a
dense sampling of the program (100 poses per segment).

    python benchmarks/bench_verify.py [--steps 10000] [--samples 100] [--no-solve]
    python benchmarks/bench_verify.py --steps 1000 --blocks 1000000   # a long program

The path: examples/paper/circle.toml (the reference circle, its robot, load, criterion
and det_min) with ``dt = 1/--steps``, so its program has ``--steps + 1`` blocks.

(a) **solve**: ``critera.api.solve(problem)`` of that path, timed (the progress bar off);
    then the program is built and written (``--gcode``'s ``build_program`` /
    ``write_program``, linuxcnc-genhexkins), untimed.  ``--no-solve`` skips the timing
    (the program is still needed: the solve runs, untimed).
(b) **verify**: ``critera.verify.program.verify_program`` of the written program against
    the robot and det_min (constraints), then (b') with the criterion and load as well
    (bounds to the problem's accuracy, 10): reading the file included.
(c) **dense sampling**: the program read with the same reader, then ``--samples`` poses per
    segment (s = 0 … 1) evaluated in numpy (chunks of 200,000 poses): R = Rz(C)·Ry(B)·Rx(A),
    the six legs against [leg_min, leg_max] and |det M| against det_min; (c') also
    τ = ρ·M⁻ᵀW and the criterion max |τ_i| (one ``numpy.linalg.solve`` per pose).
    Sampling proves nothing between its points; it is the cost a sampler pays.

With ``--blocks N``: a program of N motion blocks is made from that program by going
along its blocks, then back, then along again … (:func:`long_program`: every segment
is one of the path's, run one way or the other, so every verdict is the short
program's), and verified in a fresh process (``critera.verify.program.verify_program``
of the legs and the singularity, then the JSON written as ``critera verify --json``
writes it): its time, CPU time, blocks per second and peak memory (VmHWM) are printed,
for N and for N/10 (memory flat: the peak does not grow with N).  (b) … (c') are then
not run.

Printed: the times, blocks per second, the ratios verify / solve and verify / sampling,
and the verdicts (which must agree: a sampled violation where verify proved a segment
would be a bug; exit status 1 then).
"""

from __future__ import annotations

import argparse
import gc
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
CIRCLE = ROOT / "examples" / "paper" / "circle.toml"
CHUNK = 200_000


def rpy_matrices(q):
    a, b, c = (np.radians(q[:, k]) for k in (3, 4, 5))
    ca, sa, cb, sb, cc, sc = np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(c), np.sin(c)
    R = np.empty((len(q), 3, 3))
    R[:, 0, 0], R[:, 0, 1], R[:, 0, 2] = cc * cb, cc * sb * sa - sc * ca, cc * sb * ca + sc * sa
    R[:, 1, 0], R[:, 1, 1], R[:, 1, 2] = sc * cb, sc * sb * sa + cc * ca, sc * sb * ca - cc * sa
    R[:, 2, 0], R[:, 2, 1], R[:, 2, 2] = -sb, cb * sa, cb * ca
    return R


def dense_sampling(path, problem, samples, criterion):
    """``(segments with a sampled violation, sampled max of the criterion)``."""
    from critera.plugin.specs import Reader
    from critera.verify.reader import read_moves

    robot = problem.robot
    moves = list(read_moves(path, Reader("XYZABC"), None))
    q1 = np.array([m.end for m in moves[1:]])
    q0 = np.array([m.start for m in moves[1:]])
    s = np.linspace(0.0, 1.0, samples)
    W = np.array([float(problem.wrench.exprs[k]) for k in ("Fx", "Fy", "Fz", "Mx", "My", "Mz")])
    bad = np.zeros(len(q0), bool)
    worst = -np.inf
    per = max(1, CHUNK // samples)
    for a in range(0, len(q0), per):
        b = min(len(q0), a + per)
        q = (q0[a:b, None, :] + s[None, :, None] * (q1[a:b] - q0[a:b])[:, None, :]).reshape(-1, 6)
        CB = np.einsum("njk,ik->nij", rpy_matrices(q), robot.platform)
        AB = q[:, None, :3] + CB - robot.base[None]
        rho = np.linalg.norm(AB, axis=2)
        M = np.concatenate([AB, np.cross(CB, AB)], axis=2)
        det = np.linalg.det(M)
        ok = np.all((rho >= robot.leg_min) & (rho <= robot.leg_max), axis=1)
        ok &= np.abs(det) >= problem.det_min
        bad[a:b] = ~ok.reshape(b - a, samples).all(axis=1)
        if criterion:
            rhs = np.broadcast_to(W, (len(q), 6))[..., None]
            sigma = np.linalg.solve(np.swapaxes(M, 1, 2), rhs)
            tau = rho * sigma[..., 0]
            worst = max(worst, float(np.abs(tau).max()))
    return bad, worst


def long_program(src: Path, blocks: int, out: Path) -> int:
    """Write to ``out`` the program ``src`` (its header, then its motion blocks) followed
    by its motion blocks back and forth until ``blocks`` motion blocks; the number
    written."""
    lines = src.read_text().splitlines()
    first = next(i for i, line in enumerate(lines) if line.startswith("G1 "))
    body = [line for line in lines[first:] if line.startswith("G1 ")]
    n, i, step = len(body), len(body) - 1, -1
    with open(out, "w") as f:
        f.write("\n".join(lines[:first] + body) + "\n")
        while n < blocks:
            if not 0 <= i + step < len(body):
                step = -step
            i += step
            f.write(body[i] + "\n")
            n += 1
        f.write("M2\n")
    return n


LONG_CHILD = r"""
import json, resource, sys, time
from critera.api import load_problem
from critera.report.writers import write_json
from critera.verify.document import verify_document
from critera.verify.program import verify_problem, verify_program

problem = load_problem(sys.argv[1])
vp = verify_problem(problem.robot, problem.registry, det_min=problem.det_min)
t, c = time.perf_counter(), time.process_time()
res = verify_program(sys.argv[2], vp)
write_json(sys.argv[3], verify_document(res, vp))
wall, cpu = time.perf_counter() - t, time.process_time() - c
peak = next(int(l.split()[1]) / 1024 for l in open("/proc/self/status") if l.startswith("VmHWM"))
print(json.dumps({"wall": wall, "cpu": cpu, "peak_mb": peak, "status": res.status,
                  "counts": res.counts, "moves": res.moves}))
"""


def verify_long(src: Path, blocks: int) -> dict:
    """``critera verify`` of a ``blocks``-block :func:`long_program` of ``src``, in a fresh
    process: its wall and CPU time, peak memory, status and counts."""
    import json
    import subprocess

    out = src.with_name(f"long{blocks}.ngc")
    long_program(src, blocks, out)
    run = subprocess.run([sys.executable, "-c", LONG_CHILD, str(CIRCLE), str(out),
                          str(out.with_suffix(".json"))], capture_output=True, text=True,
                         check=True)
    out.unlink()
    return json.loads(run.stdout.strip().splitlines()[-1])


def timed(fn):
    gc.collect()
    gc.disable()
    t = time.perf_counter()
    try:
        out = fn()
    finally:
        gc.enable()
    return time.perf_counter() - t, out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--steps", type=int, default=10_000)
    ap.add_argument("--samples", type=int, default=100)
    ap.add_argument("--no-solve", action="store_true")
    ap.add_argument("--blocks", type=int, default=0,
                    help="verify a program of this many blocks made from the path's (and of "
                         "a tenth of it)")
    args = ap.parse_args(argv)

    from critera.api import load_problem, solve
    from critera.evaluation import ProblemFunctions
    from critera.postsolve.gcode import build_program, write_program
    from critera.verify.program import verify_problem, verify_program

    problem = load_problem(CIRCLE).with_overrides(dt=1.0 / args.steps)
    print(f"critera verify benchmark: {CIRCLE.name}, {args.steps} steps; "
          f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"python {platform.python_version()}")
    t_solve, result = timed(lambda: solve(problem))
    assert result.status == "ok", result.status
    program = build_program(problem, result, ProblemFunctions(problem), "optimal",
                            "linuxcnc-genhexkins")
    tmp = Path(tempfile.mkdtemp()) / "circle.ngc"
    write_program(tmp, program, problem.registry.post("linuxcnc-genhexkins"))
    blocks = len(program.blocks)
    if args.blocks:
        print(f"{'run':42s} {'blocks':>9s} {'wall (s)':>9s} {'cpu (s)':>8s} {'us/block':>9s} "
              f"{'peak MB':>8s}  verdict")
        for n in (args.blocks // 10, args.blocks):
            d = verify_long(tmp, n)
            print(f"{'verify, legs and singularity':42s} {d['moves']:9d} {d['wall']:9.1f} "
                  f"{d['cpu']:8.1f} {1e6 * d['cpu'] / d['moves']:9.1f} {d['peak_mb']:8.0f}  "
                  f"{d['status']} {d['counts']}")
        return 0
    vp = verify_problem(problem.robot, problem.registry, det_min=problem.det_min)
    vpc = verify_problem(problem.robot, problem.registry, problem.criterion, problem.wrench,
                         det_min=problem.det_min, accuracy=problem.accuracy)
    t_v, res = timed(lambda: verify_program(tmp, vp))
    t_vc, resc = timed(lambda: verify_program(tmp, vpc, with_criterion=True,
                                              accuracy=problem.accuracy))
    t_d, (bad, _) = timed(lambda: dense_sampling(tmp, problem, args.samples, False))
    t_dc, (badc, worst) = timed(lambda: dense_sampling(tmp, problem, args.samples, True))
    rows = [
        ("(a) solve the path", t_solve, "" if not args.no_solve else "(not compared)"),
        ("(b) verify: legs, singularity", t_v, f"{res.status}, {res.boxes} boxes"),
        ("(b') verify with the criterion", t_vc,
         f"{resc.status}, <= {resc.worst['upper_bound']:.6g}" if resc.worst else resc.status),
        (f"(c) dense sampling, {args.samples}/segment", t_d, f"{int(bad.sum())} segments bad"),
        ("(c') dense sampling with the criterion", t_dc, f"sampled max {worst:.6g}"),
    ]
    print(f"{'run':42s} {'time (s)':>10s} {'blocks/s':>12s}  verdict")
    for name, t, what in rows:
        print(f"{name:42s} {t:10.3f} {blocks / t:12.0f}  {what}")
    print(f"verify / solve: {t_v / t_solve:.3f} (with the criterion {t_vc / t_solve:.3f}); "
          f"verify / sampling: {t_v / t_d:.3f} (with the criterion {t_vc / t_dc:.3f})")
    proved = res.seg_status[1:] == 1
    if np.any(bad & proved):
        print("ERROR: a sampled violation on a segment verify proved", file=sys.stderr)
        return 1
    if resc.worst and worst > resc.worst["upper_bound"] * (1 + 1e-12):
        print("ERROR: a sampled criterion above verify's certified bound", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
