"""Cold start of the command line: medians of fresh ``python -m critera ARGS`` processes.

    python benchmarks/bench_cold.py OLD_TREE NEW_TREE [--repeat 9] -- --version
    python benchmarks/bench_cold.py OLD_TREE NEW_TREE -- solve examples/paper/pose.toml --quiet

Each tree (a checkout; ``PYTHONPATH=TREE``, run in it) is run once first (the warm-up, which
writes the bytecode caches and critera's cache on disk), then ``--repeat`` times, the trees
taking turns; it prints each tree's median wall time and median CPU time (user + system of
the process).  ``PYTHONDONTWRITEBYTECODE`` is removed from the processes' environment (with
it set, a checkout's modules would be compiled again in every run: about 0.1 s of a pose
solve), unless ``--keep-env`` is given.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import time


def one(tree: str, args: list[str], keep_env: bool) -> tuple[float, float]:
    env = dict(os.environ, PYTHONPATH=tree)
    if not keep_env:
        env.pop("PYTHONDONTWRITEBYTECODE", None)
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    subprocess.run([sys.executable, "-m", "critera", *args], cwd=tree, env=env,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=False)
    wall = time.perf_counter() - t
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)


def main() -> None:
    argv = sys.argv[1:]
    cut = argv.index("--") if "--" in argv else len(argv)
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("trees", nargs="+")
    ap.add_argument("--repeat", type=int, default=9)
    ap.add_argument("--keep-env", action="store_true")
    opts = ap.parse_args(argv[:cut])
    args = argv[cut + 1:] or ["--version"]
    runs: dict[str, list[tuple[float, float]]] = {t: [] for t in opts.trees}
    for t in opts.trees:
        one(t, args, opts.keep_env)
    for _ in range(opts.repeat):
        for t in opts.trees:
            runs[t].append(one(t, args, opts.keep_env))
    print(f"python -m critera {' '.join(args)}  (median of {opts.repeat})")
    for t, r in runs.items():
        print(f"  {t}: wall {statistics.median(w for w, _ in r):.3f} s, "
              f"CPU {statistics.median(c for _, c in r):.3f} s")


if __name__ == "__main__":
    main()
