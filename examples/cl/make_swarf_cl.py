"""Write a 5-axis swarf (flank-milling) pass as APT CL data, for the shipped mm robot
examples/robots/nategh2009.toml: examples/nategh2009/swarf.apt.

The wall is a ruled surface over an S-shaped floor curve y = A sin(2 pi x / L),
x from -L/2 to L/2 (the part frame: floor at z = 0). The cutter's flank lies along the
wall's rulings: the tool axis leans away from the wall, along the floor curve's normal,
by a draft angle that grows linearly from DRAFT0 to DRAFT1 degrees over the pass -- so
both the tilt theta and its direction psi change all along the pass, unlike the pocket
passes of make_pocket_cl.py (constant tilt). The tool centre point follows the floor
curve, offset by the cutter radius R along the normal, at constant feed.

Run from anywhere::

    python examples/cl/make_swarf_cl.py [--out DIR]
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

EXAMPLES = Path(__file__).resolve().parents[1]
DIGITS = 9
L, A, R = 240.0, 30.0, 10.0  # mm: length of the pass, amplitude of the S, cutter radius
DRAFT0, DRAFT1 = 3.0, 15.0  # degrees: the wall's draft at the start and at the end
N = 60  # segments


def swarf_points():
    """(x, y, z, i, j, k) along the pass, from x = -L/2 to x = L/2."""
    pts = []
    for m in range(N + 1):
        u = m / N
        x = -L / 2 + L * u
        dy = A * 2 * math.pi / L * math.cos(2 * math.pi * x / L)  # dy/dx of the floor curve
        t = math.hypot(1.0, dy)
        nx, ny = -dy / t, 1.0 / t  # the normal on the cutter's side (+y)
        y = A * math.sin(2 * math.pi * x / L)
        d = math.radians(DRAFT0 + (DRAFT1 - DRAFT0) * u)
        pts.append((x + R * nx, y + R * ny, 0.0, math.sin(d) * nx, math.sin(d) * ny, math.cos(d)))
    return pts


def _f(v: float) -> str:
    s = f"{v:.{DIGITS}f}"
    return "0." + "0" * DIGITS if float(s) == 0 else s


def write_apt(path: Path) -> None:
    lines = [
        f"$$ critera example for nategh2009: a 5-axis swarf pass along an S-shaped wall, {L:g} mm"
        f" long, amplitude {A:g} mm, draft {DRAFT0:g} to {DRAFT1:g} deg, cutter radius {R:g} mm",
        "$$ written by examples/cl/make_swarf_cl.py; part frame: floor at z = 0",
        "PARTNO SWARF NATEGH2009",
        "UNITS/MM",
        "MULTAX/ON",
        "FEDRAT/MMPM,800.0",
    ]
    for p in swarf_points():
        lines.append("GOTO/" + ",".join(_f(v) for v in p))
    lines.append("FINI")
    path.write_text("\n".join(lines) + "\n")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=None,
                    help="write DIR/nategh2009/swarf.apt instead of examples/nategh2009/swarf.apt")
    args = ap.parse_args(argv)
    d = (args.out if args.out is not None else EXAMPLES) / "nategh2009"
    d.mkdir(parents=True, exist_ok=True)
    write_apt(d / "swarf.apt")
    print(f"wrote {d / 'swarf.apt'}")


if __name__ == "__main__":
    main()
