"""The ``--plot`` figure of a trajectory result (matplotlib, Agg; imported on use).

Two stacked axes sharing T: the criterion along the path for the optimal law
(and the smooth law, when computed) and every comparison law (the sampled curves
of :class:`TrajectorySamples`), and φ: the laws' steps, each certified φ-range as
a band (and the feasible ranges, lighter), the comparison laws, and the failed
steps shaded in red.  The law exported (``--law``) is drawn first, in black; the
other in purple.  The title names the problem and the law exported; the criterion axis is
set by the exported law (a curve beyond it is marked at the edge, "off scale"); the full
criterion, the units and what is certified are in the caption.  The pose figure is in
:mod:`critera.report.pose_plot`.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from critera.report.plot_thinning import band_envelope, caption_note, envelope, failed_spans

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


_OTHER = dict(color="tab:purple", lw=1.3, zorder=2.5)
_MAIN = dict(color="black", lw=1.8, zorder=3)


def _laws(result, law):
    """``[(name, style, per-step φ, per-step bound, sampled criterion or None)]``: the
    exported law first."""
    steps = result.steps or []
    samples = result.samples
    ok = [s.status == "ok" and s.phi is not None for s in steps]
    opt = ("optimal law", [s.phi if good else None for s, good in zip(steps, ok)],
           [s.upper_bound if good else None for s, good in zip(steps, ok)],
           None if samples is None else samples.crit_opt)
    laws = [opt]
    sm = result.smooth
    if sm is not None:
        smooth = ("smooth law", [m.phi for m in sm.steps], [m.bound for m in sm.steps],
                  None if samples is None or samples.smooth is None else samples.smooth.crit)
        laws = [smooth, opt] if law == "smooth" else [opt, smooth]
    return [(name, _MAIN if i == 0 else _OTHER, phi, bound, crit)
            for i, (name, phi, bound, crit) in enumerate(laws)]


#: at most this many markers per curve for off-scale and infeasible samples
_MARKS = 60
_INFEASIBLE = dict(ls="none", marker="o", ms=4, mfc="none", mec="crimson", mew=1.0, zorder=4)


def _thin(idx: np.ndarray, limit: int = _MARKS) -> np.ndarray:
    """At most ``limit`` of the indices ``idx``, evenly spread."""
    if idx.size <= limit:
        return idx
    return idx[np.linspace(0, idx.size - 1, limit).round().astype(int)]


def _criterion_range(laws, samples, staircase):
    """``(lo, hi)``: the criterion axis, set by the exported law (its sampled curve and its
    certified staircase) with room above for the other curves; None, None without data."""
    parts = []
    if samples is not None and samples.T.size and laws[0][4] is not None:
        parts.append(np.asarray(laws[0][4], float))
    if staircase is not None:
        parts.append(staircase[1])
    values = np.concatenate(parts) if parts else np.empty(0)
    values = values[np.isfinite(values)]
    if not values.size:
        return None, None
    lo, hi = float(values.min()), float(values.max())
    span = hi - lo or abs(hi) * 0.1 or 1.0
    return lo - 0.08 * span, hi + 0.6 * span


def _off_scale(ax, T, values, lo, hi, colour, label) -> None:
    """Mark the samples of a curve above ``hi`` (or below ``lo``) at the axis' edge."""
    values = np.asarray(values, float)
    for side, edge, marker in (("above", hi, "^"), ("below", lo, "v")):
        out = np.flatnonzero(values > hi) if side == "above" else np.flatnonzero(values < lo)
        if not out.size:
            continue
        extreme = values[out].max() if side == "above" else values[out].min()
        sel = _thin(out)
        ax.plot(np.asarray(T)[sel], np.full(sel.size, edge), ls="none", marker=marker, ms=5,
                color=colour, clip_on=False, zorder=5,
                label=f"{label}: off scale ({side}, to {extreme:.4g})")


def _infeasible_marks(ax, samples, lo, hi) -> None:
    """Infeasible samples of the comparison laws: hollow crimson circles (thinned), at
    their criterion clipped to the axis."""
    shown = False
    for cl in samples.laws:
        bad = np.flatnonzero(~cl.feasible)
        if not bad.size:
            continue
        sel = _thin(bad)
        y = np.asarray(cl.crit, float)[sel]
        if lo is not None:
            y = np.clip(np.where(np.isfinite(y), y, hi), lo, hi)
        ax.plot(samples.T[sel], y, label=None if shown else "infeasible sample (comparison law)",
                clip_on=False, **_INFEASIBLE)
        shown = True


def problem_label(problem) -> str:
    """``circle.toml (robot example)``."""
    name = Path(problem.path).name if problem.path else "problem"
    return f"{name} (robot {problem.robot.name})"


def _criterion_name(problem) -> str:
    """The criterion, short, and its unit (:func:`critera.report.criterion_label.criterion_label`)."""
    from critera.report.criterion_label import criterion_label

    return criterion_label(problem)


def _time_label(problem) -> str:
    tr = problem.trajectory if problem is not None else None
    if tr is not None and tr.in_seconds:
        return "T (s)"
    return "T (path parameter, dimensionless)"


def _caption(result, problem) -> str:
    """The full criterion, the units and what is certified, under the plots."""
    units = problem.robot.units if problem is not None else None
    length = f"lengths in {units}" if units else "lengths in the robot file's unit (not stated)"
    text = " ".join(str(result.criterion).split())
    samples = result.samples
    note = caption_note(len(result.steps or []), 0 if samples is None else samples.T.size)
    return (f"criterion = {text}  (its unit: that of the expression; forces in the unit of "
            f"the load)\n{length}; φ in degrees.  Certified: each step's φ-range and upper "
            "bound; the curves are point samples." + note)


def _figure(result, law="optimal", problem=None):
    return trajectory_figure(result, law, problem)


def trajectory_figure(result, law: str = "optimal", problem=None):
    """The figure of :func:`plot_trajectory` (a matplotlib Figure, not drawn): the title
    names the law exported (``law``) and, with ``problem``, the problem; the criterion
    axis is clipped to the range of the exported law (curves beyond it are marked at the
    edge, "off scale"), and the full criterion text, the units and what is certified are
    in the caption under the plots."""
    from matplotlib.figure import Figure

    steps = result.steps or []
    samples = result.samples
    fig = Figure(figsize=(12, 7.4), layout="constrained")
    ax_c, ax_p = fig.subplots(2, 1, sharex=True)

    ok = [s.status == "ok" and s.phi is not None for s in steps]
    failed = failed_spans(steps, ok)  # consecutive ones merged on a path too long to show
    for ax in (ax_c, ax_p):
        for j, (t0, t1) in enumerate(failed):
            ax.axvspan(t0, t1, label="failed step" if j == 0 else None, **_FAILED)
    laws = _laws(result, law)
    exported = " (exported)" if len(laws) > 1 else ""

    # -- top: the criterion --------------------------------------------------
    curves = []  # (T, values, style, label): clipped together below
    if samples is not None and samples.T.size:
        for i, (name, style, _, _, crit) in enumerate(laws):
            if crit is not None:
                curves.append((samples.T, crit, style, name + (exported if i == 0 else "")))
        for k, cl in enumerate(samples.laws):
            infeasible = "" if (cl.feasible.all() and np.isfinite(cl.crit).all()) else " (infeasible)"
            curves.append((samples.T, cl.crit, dict(lw=1.1, color=f"C{k % 10}"),
                           cl.label + infeasible))
    staircase = None
    if steps:
        staircase = _stairs(steps, laws[0][3])
    lo, hi = _criterion_range(laws, samples, staircase)
    for T, values, style, label in curves:  # a long path: the min–max envelope
        ax_c.plot(*envelope(T, values), label=label, **style)
    if staircase is not None:
        ax_c.plot(*envelope(*staircase), color="gray", lw=0.8, ls="--",
                  label=f"certified upper bound (per step{', ' + laws[0][0] if exported else ''})")
    if lo is not None:
        ax_c.set_ylim(lo, hi)
        for T, values, style, label in curves[1:] if curves else ():
            _off_scale(ax_c, T, values, lo, hi, style["color"], label)
    if samples is not None and samples.T.size:
        _infeasible_marks(ax_c, samples, lo, hi)
    name = _criterion_name(problem)
    ax_c.set_ylabel(name, fontsize=9)
    where = f"{problem_label(problem)}: " if problem is not None else ""
    fig.suptitle(f"{where}{laws[0][0]} exported", fontsize=11)
    ax_c.set_title("Criterion along the path. Dashed: the certified upper bound of the "
                   f"{laws[0][0]}, per step; the curves are sampled (not certified)", fontsize=9)
    ax_c.grid(True, alpha=0.3)
    ax_c.legend(**_LEGEND)
    fig.supxlabel(_caption(result, problem), fontsize=7.5, x=0.01, ha="left")

    _phi_panel(ax_p, result, laws, ok, exported)
    ax_p.set_xlabel(_time_label(problem))
    return fig


def _phi_panel(ax_p, result, laws, ok, exported) -> None:
    """The lower axes: the laws' φ per step, the certified ranges as bands, the
    comparison laws."""
    steps = result.steps or []
    samples = result.samples
    if steps:
        for i, (name, style, phi, _, _) in enumerate(laws):
            x, y = _stairs(steps, [None if p is None else math.degrees(p) for p in phi])
            note = ""
            if i == 0:
                note = " (exported, constant per step)" if exported else " (constant per step)"
            ax_p.plot(*envelope(x, y), label=name + note, **style)
        bands = [("phi_range", "tab:blue", 0.3, "certified φ-range")]
        for attr, alpha, label in (("optimal_range", 0.16, "certified ε-optimal range"),
                                   ("feasible_range", 0.08, "certified feasible range")):
            if any(getattr(s, attr) is not None for s, good in zip(steps, ok) if good):
                bands.append((attr, "tab:blue", alpha, label))
        for attr, colour, alpha, label in bands:
            lo = [math.degrees(getattr(s, attr)[0]) if good and getattr(s, attr) else None
                  for s, good in zip(steps, ok)]
            hi = [math.degrees(getattr(s, attr)[1]) if good and getattr(s, attr) else None
                  for s, good in zip(steps, ok)]
            _, ylo = _stairs(steps, lo)
            _, yhi = _stairs(steps, hi)
            xb, ylo, yhi = band_envelope(x, ylo, yhi)
            band = np.isfinite(ylo) & np.isfinite(yhi)
            if band.any():
                ax_p.fill_between(xb, np.where(band, ylo, 0), np.where(band, yhi, 0), where=band,
                                  color=colour, alpha=alpha, lw=0, label=label)
    if samples is not None and samples.T.size:
        for k, law in enumerate(samples.laws):
            ax_p.plot(*envelope(samples.T, np.degrees(law.phi)), lw=1.1, color=f"C{k % 10}", label=law.label)
    ax_p.set_ylabel("φ (deg)")
    ax_p.grid(True, alpha=0.3)
    ax_p.legend(**_LEGEND)
    if steps:
        ax_p.set_xlim(steps[0].t0, steps[-1].t1)


def plot_trajectory(path, result, law: str = "optimal", problem=None) -> None:
    """Draw the figure of a trajectory ``result`` into ``path`` (written as
    :func:`critera.output_files.open_output` says: never half-written).

    The format follows the suffix (:data:`PLOT_FORMATS`; PNG otherwise).  ``law``
    (``"optimal"`` or ``"smooth"``) is the law drawn first, in black; ``problem`` (the
    problem solved) gives the title its name and the caption its units.
    """
    if result.kind != "trajectory":
        raise ValueError("plot_trajectory needs a trajectory result")
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig = trajectory_figure(result, law, problem)
    FigureCanvasAgg(fig)  # Agg, whatever backend pyplot may have chosen (pyplot is not used)
    from critera.output_files import open_output

    with open_output(path, binary=True) as f:
        fig.savefig(f, format=plot_format(path) or "png", dpi=120)
