"""Memory and time of a trajectory result of many steps — the solve itself left out.

    python benchmarks/bench_many_steps.py                      # 100k, 200k, 400k steps
    python benchmarks/bench_many_steps.py --steps 1000000 --plot

Each size runs ``critera solve examples/paper/circle.toml --dt 1/N --json --csv
--actuators [--plot]`` in a fresh subprocess, with the chunk solver replaced by one that
certifies every step at once (φ = 0, plausible ranges and bounds; it replaces the
name that :mod:`critera.solver.chunks` calls): what is measured is
everything after the solve — the comparison sampling, the smooth law, the outputs — which
grows with the number of steps.  Peak memory is the process's VmHWM; ``cpu_s`` its user
and system time (the machine may be shared: compare CPU times).  The figures set
``critera.model.problem.MAX_STEPS`` (docs/formats.md).
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
CIRCLE = HERE.parent / "examples" / "paper" / "circle.toml"

CHILD = r"""
import sys
import critera.solver.chunks as chunks
import critera.solver.trajectory as trajectory
from critera.solver.result import TrajectoryStep


def certified(funcs, accuracy, seed, width_min, t0, t1, progress=None, limits=None):
    return [TrajectoryStep(float(a), float(b), 0.0, (-1e-3, 1e-3), 1000.0, 1005.0, "ok", None,
                           40, 0.0, 1002.0, (-2e-3, 2e-3), (-0.1, 0.1), 1500.0)
            for a, b in zip(t0, t1)]


trajectory.solve_chunk = chunks.solve_chunk = certified  # chunks calls its own import
from critera.cli import main
main(sys.argv[1:])
"""


def peak_mb(pid_status: str) -> float:
    for line in pid_status.splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024
    return float("nan")


def measure(n: int, plot: bool, out: Path) -> dict:
    problem = out / "many.toml"
    text = CIRCLE.read_text().replace('"../', f'"{CIRCLE.parent.parent.as_posix()}/')
    text = text.replace('file = "circle.mpl"', f'file = "{(CIRCLE.parent / "circle.mpl").as_posix()}"')
    problem.write_text(text.replace("dt_min = 1e-4", "dt_min = 1e-9"))
    args = ["solve", str(problem), "--dt", repr(1.0 / n), "--quiet", "--json", str(out / "r.json"),
            "--csv", str(out / "r.csv"), "--actuators", str(out / "legs.csv")]
    if plot:
        args += ["--plot", str(out / "r.png")]
    wrapper = ("import runpy, sys, atexit\n"
               "atexit.register(lambda: sys.stderr.write('VMHWM ' + open('/proc/self/status').read()"
               ".split('VmHWM:')[1].split()[0] + '\\n'))\n")
    t = time.perf_counter()
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    proc = subprocess.run([sys.executable, "-c", wrapper + CHILD, *args], capture_output=True,
                          text=True)
    wall = time.perf_counter() - t
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    hwm = [line.split()[1] for line in proc.stderr.splitlines() if line.startswith("VMHWM ")]
    sizes = {p.name: p.stat().st_size for p in out.iterdir() if p.suffix in (".json", ".csv", ".png")}
    return {"steps": n, "rc": proc.returncode, "wall_s": round(wall, 2), "cpu_s": round(cpu, 2),
            "peak_mb": round(int(hwm[0]) / 1024) if hwm else None,
            "output_mb": {k: round(v / 2**20, 1) for k, v in sizes.items()},
            "stderr": proc.stderr.splitlines()[-3:] if proc.returncode not in (0, 1) else []}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, nargs="*", default=[100_000, 200_000, 400_000])
    ap.add_argument("--plot", action="store_true", help="also --plot (matplotlib)")
    args = ap.parse_args()
    rows = []
    for n in args.steps:
        with tempfile.TemporaryDirectory() as d:
            rows.append(measure(n, args.plot, Path(d)))
        print(json.dumps(rows[-1]), flush=True)
    if len(rows) >= 2:
        a, b = rows[0], rows[-1]
        per_step = (b["peak_mb"] - a["peak_mb"]) * 2**20 / (b["steps"] - a["steps"])
        print(f"peak memory per step: {per_step / 1024:.1f} KiB; "
              f"24 GiB hold about {24 * 2**30 / per_step:,.0f} steps")


if __name__ == "__main__":
    main()
