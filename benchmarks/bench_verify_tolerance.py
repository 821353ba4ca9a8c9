"""``critera verify`` under tolerances: the cost and the tightening of the refinement of
each segment's criterion bound over the tolerance and tracking boxes.

The program: ``critera solve examples/nategh2009/pocket.toml --gcode`` (written once into a
temporary folder, or ``--program``); verified with the problem (its robot's
``[tolerance]``, its ``[tracking]``, criterion and load) with the refinement's rounds
``critera.verify.certify.REFINE_ROUNDS`` set to each of ``--rounds`` in turn (0: the bound
as before the refinement), the variants interleaved, ``--repeat`` times each; CPU time
(``time.process_time``) of the in-process command, medians.  Printed per variant: the
median CPU time, the worst certified bound, the median and mean gap of the segments'
bounds above the nominal robot's lower bound of their maximum, and the boxes."""

from __future__ import annotations

import argparse
import json
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
PROBLEM = ROOT / "examples" / "nategh2009" / "pocket.toml"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--program", type=Path, help="the .ngc (default: solve the pocket)")
    ap.add_argument("--problem", type=Path, default=PROBLEM)
    ap.add_argument("--rounds", type=int, nargs="+", default=[0, 4, 8])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    from click.testing import CliRunner

    from critera.cli import main as cli
    from critera.verify import certify

    run = CliRunner()
    tmp = Path(tempfile.mkdtemp(prefix="bench-verify-tol-"))
    ngc = args.program or tmp / "p.ngc"
    if args.program is None:
        res = run.invoke(cli, ["solve", str(args.problem), "--gcode", str(ngc), "-q"])
        assert res.exit_code == 0, res.output
    out = tmp / "v.json"
    times = {n: [] for n in args.rounds}
    docs = {}
    run.invoke(cli, ["verify", str(ngc), "--problem", str(args.problem), "--json", str(out)])
    for _ in range(args.repeat):
        for n in args.rounds:
            certify.REFINE_ROUNDS = n
            t = time.process_time()
            res = run.invoke(cli, ["verify", str(ngc), "--problem", str(args.problem),
                                   "--json", str(out)])
            times[n].append(time.process_time() - t)
            docs[n] = json.loads(out.read_text())
    print("rounds | median cpu s | worst bound | gap median | gap mean | boxes | status")
    for n in args.rounds:
        d = docs[n]
        up = np.array([r[2] for r in d["per_move"]], float)
        lo = np.array([r[3] for r in d["per_move"]], float)
        print(f"{n} | {statistics.median(times[n]):.3f} | "
              f"{d['criterion']['worst_upper_bound']:.4f} | {np.median(up - lo):.3f} | "
              f"{np.mean(up - lo):.3f} | {d['boxes']} | {d['status']}")


if __name__ == "__main__":
    main()
