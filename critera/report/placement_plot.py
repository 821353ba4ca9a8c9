"""The ``critera place --plot`` figure (matplotlib, Agg; imported on use): the
objective of the candidates tried over dx × dy at the best rotation and dz, each a square
coloured by its certified objective, infeasible ones as red crosses, the chosen
placement starred and the original circled.  Only the placements tried are drawn
(nothing is interpolated between them): the title says the search is sampled."""

from __future__ import annotations

import math

from critera.report.plots import plot_format


def _same(a: float, b: float) -> bool:
    return math.isclose(a, b, abs_tol=1e-9)


def _slice(search):
    """``(rotation, dz, candidates)``: the rotation and dz shown (the best candidate's,
    else the least failing one's) and the candidates tried at both, the dx × dy slice
    the figure draws."""
    top = search.ranked()[0]
    rot, dz = top.rotation_deg, top.dz
    return rot, dz, [c for c in search.candidates
                     if _same(c.rotation_deg, rot) and _same(c.dz, dz)]


def _figure(search):
    """The figure of ``search``: the dx × dy slice at the best rotation and dz, only the
    placements tried in it; its title names that rotation and dz."""
    from matplotlib.figure import Figure

    rot, dz, cands = _slice(search)
    fig = Figure(figsize=(7.2, 6.2), layout="constrained")
    ax = fig.add_subplot(1, 1, 1)
    ok = [c for c in cands if c.feasible]
    bad = [c for c in cands if not c.feasible]
    if ok:
        sc = ax.scatter([c.dx for c in ok], [c.dy for c in ok],
                        c=[c.objective for c in ok], cmap="viridis_r", marker="s", s=90,
                        edgecolors="black", linewidths=0.4, zorder=2)
        fig.colorbar(sc, ax=ax, label=f"{search.objective} of the step upper bounds (certified)")
    if bad:
        ax.scatter([c.dx for c in bad], [c.dy for c in bad], marker="x",
                   color="tab:red", s=60, zorder=2, label="infeasible (some step failed)")
    best, orig = search.best, search.original
    if best is not None:
        ax.scatter([best.dx], [best.dy], marker="*", s=340, color="gold",
                   edgecolors="black", linewidths=1.0, zorder=3,
                   label=f"chosen: dx={best.dx:g}, dy={best.dy:g}")
    if _same(orig.rotation_deg, rot) and _same(orig.dz, dz):
        ax.scatter([0.0], [0.0], marker="o", s=200, facecolors="none", edgecolors="tab:blue",
                   linewidths=1.6, zorder=3, label="original placement")
    else:  # an empty handle: the legend says where the original is
        ax.scatter([], [], marker="o", facecolors="none", edgecolors="tab:blue",
                   label=f"original placement: dz {orig.dz:g}, rotation {orig.rotation_deg:g}°, "
                         "not drawn")
    unit = search.units or "the robot's length unit"
    ax.set_xlabel(f"dx ({unit})")
    ax.set_ylabel(f"dy ({unit})")
    ax.set_aspect("equal", adjustable="datalim")
    ax.margins(0.08)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2, frameon=False)
    found = "best placement" if best is not None else "no feasible placement; least failing"
    at_dz = f"dz {dz:g}" + (f" {search.units}" if search.units else "")
    ax.set_title(f"critera place: objective over dx × dy at rotation {rot:g}° and {at_dz} "
                 f"({found})\nplacements sampled ({len(search.candidates)} tried), "
                 "each law certified", fontsize=10)
    return fig


def plot_search(path, search) -> None:
    """Draw the figure of ``search`` into ``path`` (format from the suffix, never
    half-written)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig = _figure(search)
    FigureCanvasAgg(fig)
    from critera.report.writers import open_output

    with open_output(path, binary=True) as f:
        fig.savefig(f, format=plot_format(path) or "png", dpi=120)
