"""Many partial poses: one solve at a time beside the batch API ``critera.api.solve_poses``.

    python benchmarks/bench_batch.py [--n 1000] [--subset 100] [--accuracy 0.1] [--seed 20261217]
                                     [--check] [--no-single] [--no-grid] [--clock cpu]

Poses: ``--n`` random partial poses of the example robot (examples/robots/example.toml,
through examples/paper/pose.toml, with that file's load, criterion and det_min):
x, y uniform in [−4, 4], z in [55, 58], ψ in [−180°, 180°], θ in [0°, 15°]
(numpy ``default_rng(--seed)``; columns x, y, z, psi, theta, radians), at ε = ``--accuracy``.

(a) one at a time: for each of the first ``--subset`` poses, the problem with that
``[pose]`` (``dataclasses.replace(problem, pose=PartialPose(...))``; Problem has no
pose override) solved by ``critera.api.solve(problem, accuracy=ε)``; after one untimed
warm-up solve, each solve timed, the garbage collector paused (an untimed collection
every 25 solves).  Printed: the
subset's total, the mean and median per pose, and the total scaled to ``--n`` poses
(mean × n), poses per second.

(b) the batch: ``critera.api.solve_poses(problem, poses, accuracy=ε)`` with ``poses``
the (n, 5) array; it returns n results with ``.status`` ("ok" / "infeasible" /
"partial"), ``.lower_bound``, ``.upper_bound``, ``.phi_range``, ``.reason``.  After a
warm-up call on the first 10 poses, one timed call on all n (gc paused).  Printed: its
time, poses per second, and the speed-up over (a) scaled.  While ``solve_poses`` does
not exist, (b) says so and the script exits 0 after (a).

(c) the uncertified grid of the same poses: per pose, the least point criterion over
3,601 φ in [−π, π] feasible at the point kinematics (no certificate; the functions of the
batch's problem, poses at ``T = 0, 1, …``, 50 poses a call, gc paused), after an untimed
call on the first 50; printed: its time and the batch's time over it (the ratio of the
issue's targets; ``--no-grid`` leaves it out).

``--clock cpu`` times (a), (b) and (c) by the process's CPU time (user + system) instead
of the wall clock: the figure to compare on a shared machine (forked workers not counted).

``--check`` verifies every batch answer by dense point sampling (3,601 φ over
[−π, π], ``ProblemFunctions.point_context`` / ``criterion_point`` / ``feasible_point``
of the problem of that pose; never the interval code): "infeasible" has no sampled
feasible φ; "ok" has UB − LB ≤ ε, LB ≤ the least sampled feasible criterion, and the
midpoint of ``phi_range`` feasible with criterion ≤ UB; "partial" with a lower bound,
LB ≤ the sampled min.  It also compares the statuses (and brackets' overlap) with the
one-at-a-time answers of the subset.  Exit status 1 if a check fails.
"""

from __future__ import annotations

import argparse
import gc
import math
import statistics
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from critera.api import load_problem, solve
from critera.evaluation import ProblemFunctions
from critera.model.problem import PartialPose

POSE = Path(__file__).resolve().parents[1] / "examples" / "paper" / "pose.toml"
N_CHECK_PHI = 3601
TOL_REL = 1e-9  # floating point noise of the point evaluation (upper-bound side)


def random_poses(n: int, seed: int) -> np.ndarray:
    """(n, 5): x, y, z, psi, theta (radians)."""
    rng = np.random.default_rng(seed)
    return np.column_stack([
        rng.uniform(-4.0, 4.0, n),
        rng.uniform(-4.0, 4.0, n),
        rng.uniform(55.0, 58.0, n),
        rng.uniform(-math.pi, math.pi, n),
        rng.uniform(0.0, math.radians(15.0), n),
    ])


def pose_problem(problem, row):
    x, y, z, psi, theta = (float(v) for v in row)
    return replace(problem, pose=PartialPose(x=x, y=y, z=z, psi=psi, theta=theta))


CLOCKS = {"wall": time.perf_counter, "cpu": time.process_time}
clock = time.perf_counter  # --clock


def timed(fn):
    gc.collect()
    gc.disable()
    try:
        t0 = clock()
        out = fn()
        return out, clock() - t0
    finally:
        gc.enable()


def one_at_a_time(problem, poses, accuracy, collect_every=25):
    """[(status, lower_bound, upper_bound)], per-pose times (gc paused; an untimed
    ``gc.collect()`` every ``collect_every`` solves)."""
    solve(pose_problem(problem, poses[0]), accuracy=accuracy)  # warm-up
    answers, times = [], []
    gc.collect()
    gc.disable()
    try:
        for k, row in enumerate(poses):
            if k and k % collect_every == 0:
                gc.collect()
            p = pose_problem(problem, row)
            t0 = clock()
            r = solve(p, accuracy=accuracy)
            times.append(clock() - t0)
            a = r.pose
            answers.append((r.status, getattr(a, "lower_bound", None),
                            getattr(a, "upper_bound", None)))
    finally:
        gc.enable()
    return answers, times


def point_grid(problem, poses, n_phi=N_CHECK_PHI, chunk=50) -> np.ndarray:
    """(c): per pose, the least criterion over ``n_phi`` φ feasible at the point
    kinematics (inf where none is), ``chunk`` poses a vectorised call; no certificate."""
    from critera.solver.batch import batch_problem

    funcs = ProblemFunctions(batch_problem(problem, poses))
    phi = np.linspace(-math.pi, math.pi, n_phi)
    best = np.full(poses.shape[0], np.inf)
    with np.errstate(all="ignore"):
        for a in range(0, poses.shape[0], chunk):
            T = np.arange(a, min(a + chunk, poses.shape[0]), dtype=float)
            P, TT = np.meshgrid(phi, T)
            ctx = funcs.point_context(P.ravel(), TT.ravel())
            ok = np.broadcast_to(funcs.feasible_point(ctx), (P.size,))
            c = np.broadcast_to(np.asarray(funcs.criterion_point(ctx), float), (P.size,))
            best[a:a + T.size] = np.where(ok, c, np.inf).reshape(T.size, n_phi).min(axis=1)
    return best


def sample_check(problem, row, answer, accuracy) -> str | None:
    """None if the batch answer survives dense sampling, else what is wrong."""
    funcs = ProblemFunctions(pose_problem(problem, row))
    phi = np.linspace(-math.pi, math.pi, N_CHECK_PHI)
    ctx = funcs.point_context(phi)
    feas = funcs.feasible_point(ctx)
    crit = funcs.criterion_point(ctx)
    smin = float(crit[feas].min()) if feas.any() else math.inf
    status, lb, ub = answer.status, answer.lower_bound, answer.upper_bound
    if status == "infeasible":
        if feas.any():
            return f"infeasible, but {int(feas.sum())} sampled φ are feasible (e.g. {float(phi[feas][0])!r})"
        return None
    if status == "ok":
        if lb is None or ub is None or answer.phi_range is None:
            return "ok without bounds or phi_range"
        if not ub - lb <= accuracy:
            return f"UB - LB = {ub - lb!r} > ε = {accuracy!r}"
        lo, hi = answer.phi_range
        mid = 0.5 * (lo + hi)
        c = funcs.point_context(np.array([mid]))
        if not bool(funcs.feasible_point(c)[0]):
            return f"the midpoint {mid!r} of phi_range is infeasible"
        cm = float(funcs.criterion_point(c)[0])
        if not cm <= ub + TOL_REL * max(1.0, abs(ub)):
            return f"criterion {cm!r} at the midpoint of phi_range > UB {ub!r}"
    if lb is not None and not lb <= smin:
        return f"LB {lb!r} > sampled min {smin!r}"
    return None


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=1000, help="number of poses (default 1000)")
    ap.add_argument("--subset", type=int, default=100,
                    help="poses solved one at a time (default 100; scaled to --n)")
    ap.add_argument("--accuracy", type=float, default=0.1)
    ap.add_argument("--seed", type=int, default=20261217)
    ap.add_argument("--check", action="store_true",
                    help="check every batch answer by dense sampling, and against (a)")
    ap.add_argument("--no-single", action="store_true", help="skip (a)")
    ap.add_argument("--no-grid", action="store_true", help="skip (c), the uncertified grid")
    ap.add_argument("--workers", type=int, default=1,
                    help="(b) on this many forked processes (default 1: in process)")
    ap.add_argument("--clock", choices=sorted(CLOCKS), default="wall",
                    help="time (a), (b) and (c) by wall-clock time (default) or by this "
                         "process's CPU time (user + system; a shared machine)")
    args = ap.parse_args(argv)
    global clock
    clock = CLOCKS[args.clock]

    problem = load_problem(POSE)
    poses = random_poses(args.n, args.seed)
    eps = args.accuracy
    m = min(args.subset, args.n)
    import critera

    print(f"{args.n} random poses of {problem.robot.name} (seed {args.seed}), ε = {eps:g}; "
          f"critera from {Path(critera.__file__).parent}; {args.clock} time")

    single = None
    if not args.no_single:
        answers, times = one_at_a_time(problem, poses[:m], eps)
        total, mean = sum(times), statistics.fmean(times)
        counts = {s: sum(a[0] == s for a in answers) for s in sorted({a[0] for a in answers})}
        print(f"(a) one at a time, {m} poses: {total:.3f} s (mean {mean * 1e3:.1f} ms, "
              f"median {statistics.median(times) * 1e3:.1f} ms per pose); "
              f"statuses {counts}")
        print(f"    scaled to {args.n} poses: {mean * args.n:.2f} s, {1 / mean:.1f} poses/s")
        single = (answers, mean)

    try:
        from critera.api import solve_poses
    except ImportError:
        print("(b) critera.api.solve_poses does not exist yet: the batch is not measured")
        return 0

    solve_poses(problem, poses[:10], accuracy=eps)  # warm-up
    results, dt = timed(lambda: solve_poses(problem, poses, accuracy=eps, workers=args.workers))
    if len(results) != args.n:
        print(f"(b) solve_poses returned {len(results)} results for {args.n} poses")
        return 1
    counts = {}
    for r in results:
        counts[r.status] = counts.get(r.status, 0) + 1
    line = (f"(b) batch, {args.n} poses: {dt:.3f} s, {args.n / dt:.1f} poses/s; "
            f"statuses {dict(sorted(counts.items()))}")
    if single is not None:
        line += f"; speed-up over (a) scaled: {single[1] * args.n / dt:.1f}×"
    print(line)
    if not args.no_grid:
        point_grid(problem, poses[:50])  # warm-up
        _, t_grid = timed(lambda: point_grid(problem, poses))
        print(f"(c) uncertified grid, {args.n} poses × {N_CHECK_PHI} φ: {t_grid:.3f} s; "
              f"batch / grid {dt / t_grid:.2f}")

    if not args.check:
        return 0
    bad = []
    t0 = time.perf_counter()
    for k, (row, r) in enumerate(zip(poses, results)):
        why = sample_check(problem, row, r, eps)
        if why:
            bad.append(f"  pose {k} {np.round(row, 6).tolist()}: {why}")
    mism = []
    if single is not None:
        for k, ((status, lb, ub), r) in enumerate(zip(single[0], results)):
            if status != r.status:
                mism.append(f"  pose {k}: one at a time {status!r}, batch {r.status!r} ({r.reason})")
            elif status == "ok" and not (r.lower_bound <= ub and lb <= r.upper_bound):
                mism.append(f"  pose {k}: brackets [{lb!r}, {ub!r}] and "
                            f"[{r.lower_bound!r}, {r.upper_bound!r}] do not overlap")
    print(f"--check: {args.n} answers sampled at {N_CHECK_PHI} φ in "
          f"{time.perf_counter() - t0:.1f} s: {len(bad)} wrong"
          + ("" if single is None else f"; {len(mism)} differ from (a) on its {m} poses"))
    for line in (bad + mism)[:20]:
        print(line)
    return 1 if bad or mism else 0


if __name__ == "__main__":
    sys.exit(main())
