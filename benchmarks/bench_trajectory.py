"""Time the certified trajectory solver (the reference circle and cone) beside an uncertified dense grid.

    python benchmarks/bench_trajectory.py [--repeat 3] [--only circle50|circle10|cone50]
                                          [--grid-only] [--no-memory]
                                          [--kernel both|numpy|compiled]

Problems: the circle at ε = 50 (examples/paper/circle_eps50.toml) and ε = 10
(circle.toml), the cone at ε = 50 (cone.toml).  Solver: the median wall time of
``solve(load_problem(path))`` after one warm-up run, the garbage collector paused
while timing (as bench_pose.py and timeit do); its peak memory is the peak
resident set size of a fresh subprocess that loads the problem and solves it once
(Linux: VmHWM, reset just before ``solve``; the number printed is that peak, and its
rise over the process's size just before ``solve``).

Dense grid, in the same run, timed the same way (load and compile included, as in
``solve``): per nominal step of ``dt``, 3,601 φ values over [−π, π] × 9 T values
evenly spaced over the step (ends included), evaluated with the point kinematics
(ProblemFunctions.point_context / criterion_point / feasible_point, vectorised, a
few steps per call); per step the φ feasible at all 9 samples with the smallest
worst (largest) sampled criterion.  It certifies nothing (feasibility and the
criterion between samples are not known).  Its memory is the tracemalloc peak of one
run.

The last columns compare the grid's per-step value with the certified bracket
[LB, UB] of the solver's ``ok`` steps (informative only: the grid value is a sampled
max over T at a sampled φ, so it may fall below LB or above UB without anything being
wrong): ``grid−UB`` is the largest ``grid_worst − UB``, ``in [LB,UB]`` the fraction of
ok steps whose grid value lies in the bracket.  Halved steps are compared with a grid
run on the halves themselves.

``--kernel both`` times the solver on the numpy bounding path and on the compiled kernel,
interleaved (bench_pose.py's ``interleaved_medians``), and prints both; the table shows the
compiled path's.  ``numpy`` / ``compiled`` run one path throughout.
"""

from __future__ import annotations

import argparse
import gc
import json
import math
import subprocess
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np

from critera.api import load_problem, solve
from critera.evaluation import ProblemFunctions

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_pose import interleaved_medians, median_time, use_kernel  # noqa: E402

PAPER = Path(__file__).resolve().parents[1] / "examples" / "paper"
PROBLEMS = {  # name -> problem file
    "circle50": PAPER / "circle_eps50.toml",
    "circle10": PAPER / "circle.toml",
    "cone50": PAPER / "cone.toml",
}
N_PHI = 3601  # 0.1° spacing, both ends of [−π, π]
N_T = 9
STEPS_PER_CALL = 2  # 2 × 3,601 × 9 ≈ 65,000 poses per point_context call (~80 MB)


def nominal_steps(problem) -> np.ndarray:
    """The step grid of the problem: rows (t0, t1), steps of dt, the last one clipped."""
    tr = problem.trajectory
    edges = tr.T0 + tr.dt * np.arange(tr.n_steps + 1)
    edges[-1] = tr.T1
    return np.stack([edges[:-1], edges[1:]], axis=1)


def dense_grid(funcs, steps, n_phi=N_PHI, n_T=N_T, steps_per_call=STEPS_PER_CALL):
    """Uncertified best constant φ per step, by a dense grid with the point kinematics.

    ``steps``: array of rows (t0, t1).  Returns ``(phi, worst)`` per step: the grid φ
    feasible at all ``n_T`` T samples with the smallest largest sampled criterion, and
    that criterion (nan and inf where no grid φ is feasible at all samples).
    """
    steps = np.asarray(steps, float)
    phi = np.linspace(-math.pi, math.pi, n_phi)
    u = np.linspace(0.0, 1.0, n_T)
    best_phi = np.full(len(steps), np.nan)
    best = np.full(len(steps), np.inf)
    for s in range(0, len(steps), steps_per_call):
        blk = steps[s:s + steps_per_call]
        T = blk[:, :1] + (blk[:, 1:] - blk[:, :1]) * u[None, :]
        T[:, -1] = blk[:, 1]
        shape = (len(blk), n_phi, n_T)
        P = np.broadcast_to(phi[None, :, None], shape).ravel()
        TT = np.broadcast_to(T[:, None, :], shape).ravel()
        ctx = funcs.point_context(P, TT)
        crit = funcs.criterion_point(ctx).reshape(shape)
        feas = funcs.feasible_point(ctx).reshape(shape)
        del ctx
        worst = np.where(feas.all(axis=2), crit.max(axis=2), np.inf)
        worst[np.isnan(worst)] = np.inf
        j = np.argmin(worst, axis=1)
        rows = np.arange(len(blk))
        best[s:s + len(blk)] = worst[rows, j]
        best_phi[s:s + len(blk)] = np.where(np.isfinite(worst[rows, j]), phi[j], np.nan)
    return best_phi, best


def grid_run(path):
    """What the grid is timed on: load, compile, grid over the nominal steps."""
    problem = load_problem(path)
    return dense_grid(ProblemFunctions(problem), nominal_steps(problem))


def solver_peak(name) -> dict:
    """Peak RSS of a fresh interpreter that loads the problem and solves it once."""
    out = subprocess.run([sys.executable, __file__, "--_peak", name], capture_output=True,
                         text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def _proc_status_mb(key):
    """A memory line of /proc/self/status (Linux), in MB; None elsewhere."""
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith(key + ":"):
                    return int(line.split()[1]) / 2**10  # kB
    except OSError:
        pass
    return None


def _maxrss_mb() -> float:
    """Peak resident set size of this process, in MB.

    On Linux, VmHWM (ru_maxrss would carry the parent's peak over fork and exec);
    elsewhere ru_maxrss."""
    hwm = _proc_status_mb("VmHWM")
    if hwm is not None:
        return hwm
    import resource

    r = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return r / 2**20 if sys.platform == "darwin" else r / 2**10  # bytes on macOS, KiB on Linux


def _reset_peak():
    """Reset the peak RSS to the current RSS (Linux: /proc/self/clear_refs), if allowed."""
    try:
        with open("/proc/self/clear_refs", "w") as fh:
            fh.write("5")
    except OSError:
        pass


def _peak_child(name):
    problem = load_problem(PROBLEMS[name])
    gc.collect()
    _reset_peak()
    before = _proc_status_mb("VmRSS") or _maxrss_mb()
    t0 = time.perf_counter()
    solve(problem)
    print(json.dumps({"before_mb": before, "peak_mb": _maxrss_mb(),
                      "elapsed_s": time.perf_counter() - t0}))


def grid_peak_mb(path) -> float:
    """tracemalloc peak of one grid run (numpy's buffers included), in MB."""
    gc.collect()
    tracemalloc.start()
    try:
        grid_run(path)
        return tracemalloc.get_traced_memory()[1] / 2**20
    finally:
        tracemalloc.stop()


def compare_with_grid(funcs, result, nominal, grid_worst):
    """grid − UB (max) and the fraction of ok steps whose grid value lies in [LB, UB]."""
    ok = [s for s in result.steps if s.status == "ok"]
    if not ok:
        return None, None
    iv = np.array([(s.t0, s.t1) for s in ok], float)
    k = np.clip(np.searchsorted(nominal[:, 0], iv[:, 0] - 1e-12), 0, len(nominal) - 1)
    same = (np.abs(nominal[k] - iv) <= 1e-12).all(axis=1)
    worst = np.where(same, grid_worst[k], np.nan)
    missing = np.isnan(worst)  # halves of nominal steps: run the grid on them too
    if missing.any():
        worst[missing] = dense_grid(funcs, iv[missing])[1]
    lb = np.array([s.lower_bound for s in ok], float)
    ub = np.array([s.upper_bound for s in ok], float)
    return float(np.max(worst - ub)), float(np.mean((worst >= lb) & (worst <= ub)))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=3, help="timed runs per measurement (median)")
    ap.add_argument("--only", choices=sorted(PROBLEMS), action="append",
                    help="run only this problem (may be repeated)")
    ap.add_argument("--grid-only", action="store_true", help="time the dense grid only")
    ap.add_argument("--no-memory", action="store_true",
                    help="skip the peak-memory measurements (subprocess per problem)")
    ap.add_argument("--kernel", choices=("auto", "numpy", "compiled", "both"), default="auto",
                    help="the bounding path(s) to time (both: interleaved)")
    ap.add_argument("--_peak", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.kernel not in ("auto", "both"):
        use_kernel(args.kernel)
    if args._peak:
        _peak_child(args._peak)
        return
    names = args.only or list(PROBLEMS)

    rows = []
    for name in names:
        path = PROBLEMS[name]
        problem = load_problem(path)
        funcs = ProblemFunctions(problem)
        nominal = nominal_steps(problem)
        last = {}  # the values of the grid (from the warm-up run of median_time)
        t_grid = median_time(lambda: last.__setitem__("grid", grid_run(path)), args.repeat)
        grid_worst = last["grid"][1]
        row = {"name": name, "eps": problem.accuracy, "t_grid": t_grid,
               "grid_steps": len(nominal),
               "grid_infeasible": int(np.sum(~np.isfinite(grid_worst))),
               "grid_mean": float(np.mean(grid_worst[np.isfinite(grid_worst)]))}
        if not args.no_memory:
            row["grid_mb"] = grid_peak_mb(path)
        if not args.grid_only:
            result = solve(load_problem(path))
            if args.kernel == "both":
                ts = interleaved_medians({p: (lambda: solve(load_problem(path)))
                                          for p in ("numpy", "compiled")}, args.repeat)
                row["t_solve"] = ts["compiled"]
                print(f"{name}: solver, numpy path {ts['numpy']:.3f} s (ratio "
                      f"{ts['numpy'] / t_grid:.3f}), compiled kernel {ts['compiled']:.3f} s "
                      f"(ratio {ts['compiled'] / t_grid:.3f}); kernel / numpy "
                      f"{ts['compiled'] / ts['numpy']:.2f} (medians of {args.repeat}, "
                      "interleaved)", flush=True)
                use_kernel("compiled")
                result = solve(load_problem(path))
                use_kernel("auto")
            else:
                row["t_solve"] = median_time(lambda: solve(load_problem(path)), args.repeat)
            row["ok"] = sum(s.status == "ok" for s in result.steps)
            row["failed"] = sum(s.status != "ok" for s in result.steps)
            row["status"] = result.status
            row["grid_minus_ub"], row["grid_in"] = compare_with_grid(funcs, result, nominal,
                                                                     grid_worst)
            if not args.no_memory:
                row["peak"] = solver_peak(name)
        rows.append(row)
        _print_row_progress(row, args.repeat)
    _print_table(rows, args)


def _print_row_progress(row, repeat):
    txt = (f"{row['name']}: dense grid {row['t_grid']:.3f} s (median of {repeat}), "
           f"{row['grid_steps']} steps, {row['grid_infeasible']} with no feasible grid φ, "
           f"mean grid value {row['grid_mean']:.2f}")
    if "grid_mb" in row:
        txt += f", grid peak {row['grid_mb']:.0f} MB (tracemalloc)"
    if "t_solve" in row:
        txt += f"; solver {row['t_solve']:.3f} s, status {row['status']}"
    print(txt, flush=True)


def _fmt(v, spec, none="—"):
    return none if v is None else format(v, spec)


def _print_table(rows, args):
    head = ["problem", "ε", "steps ok/failed", "solver s", "grid s", "ratio",
            "solver peak MB (rise)", "grid−UB max", "grid in [LB,UB]"]
    lines = []
    for r in rows:
        solved = "t_solve" in r
        peak = r.get("peak")
        lines.append([
            r["name"], f"{r['eps']:g}",
            f"{r['ok']}/{r['failed']}" if solved else "—",
            _fmt(r.get("t_solve"), ".3f"), f"{r['t_grid']:.3f}",
            f"{r['t_solve'] / r['t_grid']:.2f}" if solved else "—",
            f"{peak['peak_mb']:.0f} ({peak['peak_mb'] - peak['before_mb']:+.0f})" if peak else "—",
            _fmt(r.get("grid_minus_ub"), "+.2f"),
            _fmt(r.get("grid_in"), ".0%"),
        ])
    w = [max(len(h), *(len(line[i]) for line in lines)) for i, h in enumerate(head)]
    print()
    print("  ".join(h.ljust(w[i]) for i, h in enumerate(head)))
    print("  ".join("-" * x for x in w))
    for line in lines:
        print("  ".join(c.ljust(w[i]) for i, c in enumerate(line)))
    print(f"\ntimes: medians of {args.repeat} runs after a warm-up, garbage collector paused; "
          f"grid: {N_PHI:,} φ × {N_T} T per step, uncertified; ratio = solver / grid; "
          "peak: peak RSS of a fresh process solving once (rise over its size before solve)")


if __name__ == "__main__":
    main()
