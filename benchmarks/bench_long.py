"""Long tool paths: time per step and peak memory, serially and on a local Dask cluster.

    python benchmarks/bench_long.py                  # the 10,000-step cone, serial and --workers 2
    python benchmarks/bench_long.py --steps 2000     # a shorter prefix of it (T in [0, 0.2])
    python benchmarks/bench_long.py --workers 0      # serial only

Each run is a fresh subprocess (peak memory = its VmHWM, or ru_maxrss); the 100-step cone
(examples/paper/cone.toml) is measured the same way for comparison.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
LONG = HERE / "long" / "cone10.toml"
CONE = HERE.parent / "examples" / "paper" / "cone.toml"

CHILD = r"""
import dataclasses, json, resource, sys, time
from critera.api import load_problem, solve


def peak_mb():
    try:
        for line in open("/proc/self/status"):
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


if __name__ == "__main__":
    path, T1, workers = sys.argv[1], float(sys.argv[2]), int(sys.argv[3])
    p = load_problem(path)
    p = dataclasses.replace(p, trajectory=dataclasses.replace(p.trajectory, T1=T1))
    workers_mb = None
    if workers:  # the same local cluster as --workers N, started here to read its workers
        from distributed import Client, LocalCluster

        t = time.perf_counter()  # the cluster's start counts, as with --workers
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
        r = solve(p, scheduler=cluster.scheduler_address)
        dt = time.perf_counter() - t
        workers_mb = max(client.run(peak_mb).values())
        client.close()
        cluster.close()
    else:
        t = time.perf_counter()
        r = solve(p)
        dt = time.perf_counter() - t
    print(json.dumps({"time": dt, "steps": len(r.steps), "ok": sum(s.status == "ok" for s in r.steps),
                      "status": r.status, "peak_mb": peak_mb(), "worker_mb": workers_mb}))
"""


def run(path, T1, workers):
    out = subprocess.run([sys.executable, "-c", CHILD, str(path), str(T1), str(workers)],
                         capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=10_000, help="steps of the long path to solve")
    ap.add_argument("--workers", type=int, default=2, help="Dask workers (0: serial only)")
    a = ap.parse_args()
    rows = [("cone, 100 steps", run(CONE, 1.0, 0))]
    T1 = a.steps / 10_000
    rows.append((f"cone × 10 revolutions, {a.steps} steps, serial", run(LONG, T1, 0)))
    if a.workers:
        rows.append((f"cone × 10 revolutions, {a.steps} steps, --workers {a.workers}",
                     run(LONG, T1, a.workers)))
    print(f"{'run':<52} {'status':<8} {'steps ok':>9} {'time s':>8} {'ms/step':>8} {'peak MB':>8}"
          f" {'worker MB':>9}")
    for name, d in rows:
        w = "" if d.get("worker_mb") is None else f"{d['worker_mb']:.0f}"
        print(f"{name:<52} {d['status']:<8} {d['ok']:>9} {d['time']:>8.1f} "
              f"{1000 * d['time'] / d['steps']:>8.1f} {d['peak_mb']:>8.0f} {w:>9}")
    if a.workers:
        print(f"speed-up with {a.workers} workers: {rows[1][1]['time'] / rows[2][1]['time']:.2f}x "
              f"(peak MB: the client process; worker MB: the largest worker's peak)")


if __name__ == "__main__":
    main()
