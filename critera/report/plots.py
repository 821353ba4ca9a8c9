"""The ``--plot`` figure of a trajectory result (matplotlib, Agg; imported on use).

Two stacked axes sharing T: the criterion along the path for the optimal law
and every comparison law (the sampled curves of :class:`TrajectorySamples`),
and φ: the optimal law's steps, each certified φ-range as a band, the
comparison laws, and the failed steps shaded in red.
"""

from __future__ import annotations

import math
import os
import tempfile
from pathlib import Path

import numpy as np

#: the file formats ``--plot`` writes, by suffix
PLOT_FORMATS = {".png": "png", ".svg": "svg", ".pdf": "pdf"}

_FAILED = dict(color="tab:red", alpha=0.18, lw=0)
_MAX_LABEL = 36
_LEGEND = dict(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)


def plot_format(path) -> str | None:
    """The format of a plot file, from its suffix (None if not one of :data:`PLOT_FORMATS`)."""
    return PLOT_FORMATS.get(Path(path).suffix.lower())


def short(text: str, limit: int = _MAX_LABEL) -> str:
    """``text`` on one line, cut to ``limit`` characters with an ellipsis."""
    text = " ".join(str(text).split())
    return text if len(text) <= limit else text[: limit - 1].rstrip() + "…"


def _stairs(steps, values):
    """x, y of a staircase through the steps (nan where ``values`` is None: a gap)."""
    x = np.empty(2 * len(steps))
    x[0::2] = [s.t0 for s in steps]
    x[1::2] = [s.t1 for s in steps]
    y = np.repeat([np.nan if v is None else float(v) for v in values], 2)
    return x, y


def _figure(result):
    from matplotlib.figure import Figure

    steps = result.steps or []
    samples = result.samples
    fig = Figure(figsize=(12, 7), layout="constrained")
    ax_c, ax_p = fig.subplots(2, 1, sharex=True)

    ok = [s.status == "ok" and s.phi is not None for s in steps]
    failed = [s for s, good in zip(steps, ok) if not good]
    for ax in (ax_c, ax_p):
        for j, s in enumerate(failed):
            ax.axvspan(s.t0, s.t1, label="failed step" if j == 0 else None, **_FAILED)

    # -- top: the criterion --------------------------------------------------
    if samples is not None and samples.T.size:
        ax_c.plot(samples.T, samples.crit_opt, color="black", lw=1.8, label="optimal law", zorder=3)
        bad = np.zeros(samples.T.shape, bool)
        for k, law in enumerate(samples.laws):
            infeasible = "" if (law.feasible.all() and np.isfinite(law.crit).all()) else " (infeasible)"
            ax_c.plot(samples.T, law.crit, lw=1.1, color=f"C{k % 10}", label=law.label + infeasible)
            bad |= ~law.feasible
            ax_c.plot(samples.T[~law.feasible], law.crit[~law.feasible], ls="none", marker="x",
                      ms=4, color="black")
        if bad.any():  # one legend entry for the infeasible samples of every law
            ax_c.plot([], [], ls="none", marker="x", ms=4, color="black", label="infeasible sample")
    if steps:
        x, y = _stairs(steps, [s.upper_bound if good else None for s, good in zip(steps, ok)])
        ax_c.plot(x, y, color="gray", lw=0.8, ls="--", label="certified upper bound (per step)")
    ax_c.set_ylabel(f"criterion\n{short(result.criterion)}", fontsize=9)
    ax_c.set_title("Criterion along the path: optimal law certified per step; "
                   "the curves are sampled (not certified)", fontsize=10)
    ax_c.grid(True, alpha=0.3)
    ax_c.legend(**_LEGEND)

    # -- bottom: φ -----------------------------------------------------------
    if steps:
        x, y = _stairs(steps, [math.degrees(s.phi) if good else None for s, good in zip(steps, ok)])
        ax_p.plot(x, y, color="black", lw=1.8, label="optimal law (constant per step)", zorder=3)
        lo = [math.degrees(s.phi_range[0]) if good and s.phi_range else None for s, good in zip(steps, ok)]
        hi = [math.degrees(s.phi_range[1]) if good and s.phi_range else None for s, good in zip(steps, ok)]
        _, ylo = _stairs(steps, lo)
        _, yhi = _stairs(steps, hi)
        band = np.isfinite(ylo) & np.isfinite(yhi)
        if band.any():
            ax_p.fill_between(x, np.where(band, ylo, 0), np.where(band, yhi, 0), where=band,
                              color="tab:blue", alpha=0.3, lw=0, label="certified φ-range")
    if samples is not None and samples.T.size:
        for k, law in enumerate(samples.laws):
            ax_p.plot(samples.T, np.degrees(law.phi), lw=1.1, color=f"C{k % 10}", label=law.label)
    ax_p.set_xlabel("T (path parameter)")
    ax_p.set_ylabel("φ (deg)")
    ax_p.grid(True, alpha=0.3)
    ax_p.legend(**_LEGEND)
    if steps:
        ax_p.set_xlim(steps[0].t0, steps[-1].t1)
    return fig


def plot_trajectory(path, result) -> None:
    """Draw the figure of a trajectory ``result`` into ``path`` (written atomically).

    The format follows the suffix (:data:`PLOT_FORMATS`; PNG otherwise).
    """
    if result.kind != "trajectory":
        raise ValueError("plot_trajectory needs a trajectory result")
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig = _figure(result)
    FigureCanvasAgg(fig)  # Agg, whatever backend pyplot may have chosen (pyplot is not used)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            fig.savefig(f, format=plot_format(path) or "png", dpi=120)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
