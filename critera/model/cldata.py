"""Cutter-location (CL) data: APT/CLDATA files and CSV pose tables.

CAM systems export 5-axis tool paths as points: a tool position and a
tool-axis vector ``(i, j, k)`` per point.  The readers here turn such files
into a :class:`~critera.model.toolpath.ToolPathTable` (the partial pose at
knots of ``T``, linear in ``T`` between them).  This module chooses the reader by
extension, times a table from its feeds and summarises it; the readers live in
:mod:`critera.model.apt_files` and :mod:`critera.model.pose_csv_files`, and what they
share (the axis conversion, the table builder) in :mod:`critera.model.cl_tables`:

* :func:`~critera.model.apt_files.read_apt` / :func:`~critera.model.apt_files.parse_apt`
  — an APT/CLDATA subset (``.apt``, ``.cl``, ``.cls``, ``.cldata``):
  ``GOTO/x,y,z[,i,j,k]``, ``MULTAX``, ``UNITS/MM|INCHES``, ``FEDRAT/f[,MMPM|IPM]``,
  ``RAPID``, ``$$`` comments and ``$`` continuations; any other record is ignored and
  counted;
* :func:`~critera.model.pose_csv_files.read_pose_csv` /
  :func:`~critera.model.pose_csv_files.parse_pose_csv` — CSV tables with a header
  ``x,y,z,i,j,k`` or ``x,y,z,psi_deg,theta_deg`` and optional ``t`` (seconds when
  the problem's time base is seconds) and ``feed``;
* :func:`table_seconds` — the time in seconds at the knots, from the feeds
  (``[trajectory] time = "feed"``);
* :func:`load_cl_trajectory` — either of them by extension, as a
  :class:`~critera.model.problem.Trajectory` (what the built-in loaders
  ``apt-cldata`` and ``csv-poses`` return);
* :func:`~critera.model.cl_tables.axis_to_angles` — tool axes to (ψ, θ) of
  docs/conventions.md, ψ unwrapped;
* :func:`describe_table` — the summary ``critera check`` prints.

Every problem of the file is an :class:`~critera.errors.InputError` with the
file, line and column (see docs/formats.md, *CL data (APT and CSV)*).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from critera.errors import InputError
from critera.model.apt_files import read_apt
from critera.model.cl_tables import angles_to_axis, axis_angles
from critera.model.pose_csv_files import read_pose_csv
from critera.model.file_kinds import APT_EXTENSIONS, CL_EXTENSIONS, CSV_EXTENSIONS  # noqa: F401
from critera.model.toolpath import ToolPathTable


# -- time from the feeds -------------------------------------------------------------


def table_seconds(table: ToolPathTable, rapid_feed: float | None = None) -> np.ndarray:
    """The time in seconds at each knot of ``table`` (0 at the first), from its feeds.

    A segment with a length ``L`` (the positions differ) takes ``60 · L / F`` s, ``F`` the
    feed of the move (length units per minute; a ``RAPID`` move's is ``rapid_feed``).  A
    segment where only the tool axis turns, by ``Δα`` degrees, takes ``60 · Δα / F`` s:
    ``F`` read as degrees per minute, as a controller reads the feed of a rotary-only
    move.  An :class:`InputError` at the point whose move has no feed (no ``FEDRAT``
    before it, a feed per revolution, a ``RAPID`` without ``rapid_feed``, a rotary-only
    ``RAPID``), or whose time does not increase (rounding).
    """
    feeds = table.segment_feeds(rapid_feed)
    n = table.n
    if feeds is None:
        raise _knot_error(table, 0, "the tool path has no feed (no FEDRAT, RAPID or feed column): "
                                    "its time cannot be computed")
    pos = np.stack([table.x, table.y, table.z], axis=1)
    axis = angles_to_axis(table.psi, table.theta)
    with np.errstate(over="ignore", invalid="ignore"):
        seg = np.linalg.norm(np.diff(pos, axis=0), axis=1)
    turn = np.degrees(axis_angles(axis[1:], axis[:-1]))
    rapid = np.zeros(n - 1, bool) if table.rapid is None else np.asarray(table.rapid[1:], bool)
    for k in range(n - 1):
        if math.isfinite(feeds[k]):
            if rapid[k] and seg[k] == 0:
                raise _knot_error(table, k + 1, "this RAPID move only turns the tool axis: its time "
                                                "cannot be told from a feed in length units per "
                                                "minute (give it a FEDRAT, or a t column)")
            continue
        if rapid[k]:
            why = ("this move is a RAPID and the problem sets no rapid feed: set [trajectory] "
                   "rapid_feed (length units per minute, the machine's rapid) to time it")
        else:
            why = ("this move has no feed per minute (no FEDRAT/f[,MMPM|IPM] before it, "
                   "or a feed per revolution)")
        raise _knot_error(table, k + 1, why + "; [trajectory] time = \"feed\" needs one for "
                                              "every move")
    with np.errstate(over="ignore", invalid="ignore"):
        dur = 60.0 * np.where(seg > 0, seg, turn) / feeds
        t = np.concatenate([[0.0], np.cumsum(dur)])
    bad = np.flatnonzero(~(np.diff(t) > 0) | ~np.isfinite(t[1:]))
    if bad.size:
        raise _knot_error(table, int(bad[0]) + 1,
                          "the time of this point does not increase from the previous one's "
                          "(a move too short for its feed, or a time beyond the float range)")
    return t


def _knot_error(table: ToolPathTable, k: int, message: str) -> InputError:
    """An :class:`InputError` at the source line of knot ``k`` of ``table``."""
    from critera.model.tomlsource import read_text

    line = int(table.lines[k]) if table.lines is not None and len(table.lines) > k else None
    text = None
    if table.source and line is not None:
        try:
            text = read_text(Path(table.source), "CL data file")
        except InputError:
            text = None
    return InputError(message, table.source or None, line, 1 if line else None, text=text)


# -- the loader and the summary ------------------------------------------------------


def read_cl_file(path: str | Path) -> ToolPathTable:
    """A :class:`ToolPathTable` from an APT/CLDATA or CSV file, chosen by extension (CSV for ``.csv``)."""
    if Path(path).suffix.lower() in CSV_EXTENSIONS:
        return read_pose_csv(path)
    return read_apt(path)


def load_cl_trajectory(path: str | Path):
    """The :class:`~critera.model.problem.Trajectory` of a CL file (``table`` set, ``exprs`` empty).

    Its time range is the default one; :func:`critera.model.load_problem`
    sets it from the table's knots (or the problem file's ``T``).
    """
    from critera.model.problem import Trajectory

    table = read_cl_file(path)
    return Trajectory(exprs={}, filename=str(path), table=table, T0=float(table.T[0]), T1=float(table.T[-1]))


def describe_table(table: ToolPathTable) -> dict[str, str]:
    """What ``critera check`` prints for a tool path table (field -> text, in order)."""
    info = getattr(table, "info", None) or {}

    def rng(a, deg=False) -> str:
        a = np.degrees(a) if deg else a
        lo, hi = float(np.min(a)), float(np.max(a))
        return f"{lo:.6g}" if lo == hi else f"[{lo:.6g}, {hi:.6g}]"

    out = {}
    lines = table.lines
    where = f" (lines {int(lines[0])}-{int(lines[-1])})" if lines is not None and len(lines) else ""
    out["points"] = f"{table.n}{where}"
    out["T"] = f"[{float(table.T[0]):g}, {float(table.T[-1]):g}]" + (f", {info['T']}" if info.get("T") else "")
    if info.get("units"):
        out["units"] = info["units"]
    for name in ("x", "y", "z"):
        out[name] = rng(table.coord(name))
    out["psi (deg)"] = rng(table.psi, True)
    out["theta (deg)"] = rng(table.theta, True)
    if info.get("feed") and table.feed is not None:
        f = np.asarray(table.feed[1:], float)
        f = f[np.isfinite(f)]
        spread = f" [{float(f.min()):.6g}, {float(f.max()):.6g}]" if f.size else ""
        n_rapid = int(np.count_nonzero(table.rapid[1:])) if table.rapid is not None else 0
        out["feed"] = info["feed"] + spread + (f", {n_rapid} RAPID move{'s' if n_rapid != 1 else ''}"
                                               if n_rapid else "")
    if info.get("arcs"):
        out["arcs"] = info["arcs"]
    if table.records:
        out["CAM records"] = describe_records(table.records)
    ignored = table.ignored or {}
    out["ignored"] = ", ".join(f"{k} ×{v}" for k, v in ignored.items()) or "none"
    return out


def describe_records(records) -> str:
    """The CAM records of a table as ``check`` lists them: ``SPINDL/3000,CLW (line 4),
    COOLNT/ON (line 5)`` — the first 6, then their count by name."""
    shown = [f"{r.text} (line {r.line})" for r in records[:6]]
    if len(records) > 6:
        counts: dict[str, int] = {}
        for r in records:
            counts[r.name] = counts.get(r.name, 0) + 1
        shown.append("… " + ", ".join(f"{k} ×{v}" for k, v in counts.items()) + " in all")
    return ", ".join(shown)
