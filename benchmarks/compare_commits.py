"""Time the solver of an older commit beside the working tree's, in one run.

    python benchmarks/compare_commits.py [--old REV] [--new REV] [--repeat N]
                                         [--only pose|grid|circle10|cone50 ...] [--threshold 1.10]

``--old REV`` (default ``HEAD``: the last commit against the uncommitted working
tree) is exported with ``git archive REV`` into a temporary directory, deleted
afterwards; ``--new`` is the working tree itself unless a REV is given (exported the
same way).  For the solver-core merge, ``--old caa459f`` (the commit before it).

Cases (the working tree's example files for both trees, so both solve the same
problem): the pose at ε = 0.001 (examples/paper/pose.toml), the circle at ε = 10
(examples/paper/circle.toml), the cone at ε = 50 (examples/paper/cone.toml).

The case ``grid`` is not a solve: bench_pose.py's uncertified grid of the pose (36,000 φ
evaluated with the point kinematics in one vectorised call), timed the same way; when
``pose`` and ``grid`` both run, the ratio of their medians (the pose's ratio to the
grid, as bench_pose.py prints it) is printed per tree below the table.

Per case, one fresh interpreter per tree (``PYTHONPATH`` = the tree; it checks that
``critera`` is imported from there; built-ins only, ``CRITERA_PLUGINS=""``) loads the
problem and solves it once (warm-up), then solves on request: the driver asks old
and new in turn, swapping who goes first every round (old new, new old, old new…),
so that both see the same machine noise.  Each timed solve is
``critera.api.solve(problem, accuracy=ε)`` with the garbage collector paused (as
bench_pose.py's ``median_time`` and timeit do; a ``gc.collect()`` runs, untimed,
before each).  ``--repeat N`` timed solves per tree and case (the pose, ~20-60 ms a
solve, gets 10 × N).  The table gives the medians old / new and new / old.

Exit status 1 when a new median exceeds ``--threshold`` (default 1.10) × the old
one, 2 on an error; the statuses of old and new are printed beside (a differing
status is reported, not judged: tests/solver/test_baselines.py does that).
"""

from __future__ import annotations

import argparse
import gc
import json
import os
import shutil
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

#: name -> (problem file relative to the repository root, accuracy, repeat factor)
CASES = {
    "pose": ("examples/paper/pose.toml", 0.001, 10),
    "grid": ("examples/paper/pose.toml", None, 10),  # bench_pose.py's 36,000-φ point grid
    "circle10": ("examples/paper/circle.toml", 10.0, 1),
    "cone50": ("examples/paper/cone.toml", 50.0, 1),
}


# -- the worker: runs with PYTHONPATH = one tree ---------------------------------------------


def worker(problem_path: str, accuracy: float, tree: str) -> int:
    """Load and warm up, then answer each 'solve' line on stdin with one JSON line."""
    import critera
    from critera.api import load_problem, solve

    where = Path(critera.__file__).resolve()
    if not where.is_relative_to(Path(tree).resolve()):
        print(json.dumps({"error": f"critera imported from {where}, not from {tree}"}), flush=True)
        return 2
    problem = load_problem(problem_path)
    if accuracy is None:  # the uncertified grid: its status is what it finds, "grid"
        run = _grid(problem)
    else:
        def run():
            return solve(problem, accuracy=accuracy).status
    status = run()  # warm-up
    print(json.dumps({"ready": str(where), "status": status}), flush=True)
    for line in sys.stdin:
        if line.strip() != "solve":
            break
        gc.collect()
        gc.disable()
        try:
            t0 = time.perf_counter()
            status = run()
            dt = time.perf_counter() - t0
        finally:
            gc.enable()
        print(json.dumps({"time": dt, "status": status}), flush=True)
    return 0


def _grid(problem):
    """bench_pose.py's grid: the least point criterion over 36,000 φ feasible at the point
    kinematics, one vectorised call (no certificate)."""
    import numpy as np

    from critera.evaluation import ProblemFunctions

    funcs = ProblemFunctions(problem)
    phi = np.linspace(-np.pi, np.pi, 36_000, endpoint=False)

    def run():
        ctx = funcs.point_context(phi)
        c = funcs.criterion_point(ctx)
        ok = funcs.feasible_point(ctx)
        return "grid" if ok.any() else "grid (none feasible)"

    return run


# -- the driver --------------------------------------------------------------------------------


def export(rev: str, dest: Path) -> str:
    """``git archive rev`` into ``dest``; the commit's full hash."""
    commit = subprocess.run(["git", "rev-parse", "--verify", rev + "^{commit}"], cwd=REPO,
                            capture_output=True, text=True, check=True).stdout.strip()
    with tempfile.TemporaryFile() as fh:
        subprocess.run(["git", "archive", "--format=tar", commit], cwd=REPO, stdout=fh, check=True)
        fh.seek(0)
        with tarfile.open(fileobj=fh) as tar:
            tar.extractall(dest, filter="data")
    prepare_tree(dest)
    return commit


def prepare_tree(tree: Path) -> None:
    """An editable install maps ``critera.grammars`` / ``critera.robots`` to the working
    tree's folders: copy the exported tree's own where its ``critera`` finds them first."""
    for src, dst, pattern in ((tree / "grammars", tree / "critera" / "grammars", "*"),
                              (tree / "examples" / "robots", tree / "critera" / "robots", "*.toml")):
        if src.is_dir() and not dst.exists():
            dst.mkdir(parents=True)
            for f in src.glob(pattern):
                if f.is_file():
                    shutil.copy2(f, dst / f.name)


class Worker:
    def __init__(self, tree: Path, case: str):
        problem, eps, _ = CASES[case]
        env = dict(os.environ, PYTHONPATH=str(tree), CRITERA_PLUGINS="")
        self.proc = subprocess.Popen(
            [sys.executable, str(Path(__file__).resolve()), "--_worker", str(REPO / problem),
             repr(eps), str(tree)],
            cwd=tree, env=env, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
        self.ready = self._read()
        self.times: list[float] = []
        self.status = self.ready["status"]

    def _read(self) -> dict:
        line = self.proc.stdout.readline()
        if not line:
            raise RuntimeError(f"the worker ended (exit {self.proc.wait()})")
        msg = json.loads(line)
        if "error" in msg:
            raise RuntimeError(msg["error"])
        return msg

    def solve(self) -> None:
        self.proc.stdin.write("solve\n")
        self.proc.stdin.flush()
        msg = self._read()
        self.times.append(msg["time"])
        self.status = msg["status"]

    def close(self) -> None:
        try:
            self.proc.stdin.write("quit\n")
            self.proc.stdin.close()
        except (BrokenPipeError, ValueError):
            pass
        self.proc.wait(timeout=60)


def measure(trees: dict, case: str, repeat: int) -> dict:
    """Alternating timed solves of ``case`` by the trees ``{"old": path, "new": path}``."""
    workers = {}
    try:
        for who in ("old", "new"):
            workers[who] = Worker(trees[who], case)
        n = repeat * CASES[case][2]
        for r in range(n):
            for who in (("old", "new") if r % 2 == 0 else ("new", "old")):
                workers[who].solve()
    finally:
        for w in workers.values():
            w.close()
    return {who: {"median": statistics.median(w.times), "times": w.times, "status": w.status,
                  "warmup_status": w.ready["status"]} for who, w in workers.items()}


def _ms(t: float) -> str:
    return f"{t * 1e3:9.1f} ms" if t < 1 else f"{t:9.3f} s "


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--old", default="HEAD", help="the old revision (default: HEAD)")
    ap.add_argument("--new", default=None, help="the new revision (default: the working tree)")
    ap.add_argument("--repeat", type=int, default=5, help="timed solves per tree and case")
    ap.add_argument("--only", action="append", choices=list(CASES), help="a case (repeatable)")
    ap.add_argument("--threshold", type=float, default=1.10,
                    help="largest accepted new/old ratio of the medians (default 1.10)")
    ap.add_argument("--json", type=Path, help="also write the figures as JSON here")
    ap.add_argument("--_worker", nargs=3, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args._worker:
        problem, eps, tree = args._worker
        return worker(problem, None if eps == "None" else float(eps), tree)

    cases = args.only or list(CASES)
    with tempfile.TemporaryDirectory(prefix="critera_compare_") as tmp:
        trees, labels = {}, {}
        trees["old"] = Path(tmp) / "old"
        labels["old"] = export(args.old, trees["old"])[:12] + f" ({args.old})"
        if args.new is None:
            trees["new"] = REPO
            labels["new"] = "working tree " + str(REPO)
        else:
            trees["new"] = Path(tmp) / "new"
            labels["new"] = export(args.new, trees["new"])[:12] + f" ({args.new})"
        print(f"old: {labels['old']}\nnew: {labels['new']}\n"
              f"repeat {args.repeat} (pose ×{CASES['pose'][2]}), alternating, gc paused; "
              f"threshold {args.threshold:.2f}\n", flush=True)
        rows, out = [], {"old": labels["old"], "new": labels["new"], "repeat": args.repeat,
                         "cases": {}}
        for case in cases:
            t0 = time.perf_counter()
            try:
                res = measure(trees, case, args.repeat)
            except (RuntimeError, OSError, json.JSONDecodeError) as exc:
                print(f"{case}: {exc}", file=sys.stderr)
                return 2
            ratio = res["new"]["median"] / res["old"]["median"]
            rows.append((case, res, ratio))
            out["cases"][case] = dict(res, ratio=ratio)
            print(f"  {case}: done in {time.perf_counter() - t0:.0f} s", flush=True)

    print(f"\n{'case':10s} {'ε':>6s} {'n':>4s} {'old median':>12s} {'new median':>12s} "
          f"{'new/old':>8s}  status old/new")
    worse = []
    for case, res, ratio in rows:
        eps = CASES[case][1]
        eps = "—" if eps is None else f"{eps:g}"
        n = len(res["new"]["times"])
        flag = ""
        if ratio > args.threshold:
            flag = f"  > {args.threshold:.2f}"
            worse.append(case)
        same = "" if res["old"]["status"] == res["new"]["status"] else "  (status differs)"
        print(f"{case:10s} {eps:>6s} {n:4d} {_ms(res['old']['median']):>12s} "
              f"{_ms(res['new']['median']):>12s} {ratio:8.3f}  "
              f"{res['old']['status']}/{res['new']['status']}{same}{flag}")
    medians = {case: res for case, res, _ in rows}
    if "pose" in medians and "grid" in medians:
        print("\npose / grid (bench_pose.py's ratio at ε = 0.001): " + ", ".join(
            f"{who} {medians['pose'][who]['median'] / medians['grid'][who]['median']:.3f}"
            for who in ("old", "new")))
    if args.json:
        args.json.write_text(json.dumps(out, indent=1) + "\n")
    if worse:
        print(f"\nslower than {args.threshold:.2f} × old: {', '.join(worse)}")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
