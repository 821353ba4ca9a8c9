"""What ``--plot`` draws of a path too long to show point by point.

A figure :data:`~critera.report.plots` draws is about 1,400 pixels wide: a path of a
million steps (twenty million samples per curve) cannot show each one, and drawing them
all costs gigabytes.  Past :data:`MAX_POINTS` points, a curve is drawn as its **min–max
envelope** over :data:`BINS` bins of consecutive points: in each bin its least and its
largest value, in the order they occur (a gap where a bin holds no finite value).  Every
value drawn is one of the curve's, and every value of the curve lies between the two
drawn for its bin, so what the figure shows of the extremes (the largest certified bound,
the largest sampled criterion) is kept.  A band (the certified φ-ranges) is drawn as the
least lower end and the largest upper end per bin; consecutive failed steps are shaded as
one span.  The caption then says so.  Below the limit nothing changes.
"""

from __future__ import annotations

import numpy as np

#: a curve of more points than this is drawn as its envelope
MAX_POINTS = 40_000
#: bins of the envelope (each gives two points)
BINS = 4_000


def thinned(n_points: int) -> bool:
    """Whether a curve of ``n_points`` points is drawn as its envelope."""
    return n_points > MAX_POINTS


def _bins(n: int, bins: int) -> np.ndarray:
    """The start index of each bin of ``n`` consecutive points (about equal bins)."""
    return np.unique(np.linspace(0, n, bins + 1).astype(np.int64)[:-1])


def envelope(x, y, bins: int = BINS):
    """``(x, y)`` of the min–max envelope of the curve (see the module docstring); the
    curve itself when it has at most :data:`MAX_POINTS` points."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    if not thinned(y.size):
        return x, y
    starts = _bins(y.size, bins)
    ends = np.append(starts[1:], y.size)
    finite = np.isfinite(y)
    lo_v = np.where(finite, y, np.inf)
    hi_v = np.where(finite, y, -np.inf)
    i_lo = np.array([a + int(np.argmin(lo_v[a:b])) for a, b in zip(starts, ends)], np.int64)
    i_hi = np.array([a + int(np.argmax(hi_v[a:b])) for a, b in zip(starts, ends)], np.int64)
    first = np.minimum(i_lo, i_hi)
    second = np.maximum(i_lo, i_hi)
    idx = np.stack([first, second], axis=1).ravel()
    out = y[idx].copy()
    empty = ~np.add.reduceat(finite, starts).astype(bool)  # a bin with no finite value: a gap
    out[np.repeat(empty, 2)] = np.nan
    return x[idx], out


def band_envelope(x, lo, hi, bins: int = BINS):
    """``(x, lo, hi)`` of a band thinned like :func:`envelope`: per bin its first and
    last ``x``, the least ``lo`` and the largest ``hi`` (nan where the bin has none)."""
    x = np.asarray(x, float)
    lo = np.asarray(lo, float)
    hi = np.asarray(hi, float)
    if not thinned(x.size):
        return x, lo, hi
    starts = _bins(x.size, bins)
    ends = np.append(starts[1:], x.size)
    with np.errstate(invalid="ignore"):
        b_lo = np.fmin.reduceat(lo, starts)
        b_hi = np.fmax.reduceat(hi, starts)
    xs = np.stack([x[starts], x[ends - 1]], axis=1).ravel()
    return xs, np.repeat(b_lo, 2), np.repeat(b_hi, 2)


def failed_spans(steps, ok):
    """``[(t0, t1)]``: the failed steps (``ok`` False), consecutive ones merged when the
    path is thinned (one span each otherwise, as before)."""
    spans = [(s.t0, s.t1) for s, good in zip(steps, ok) if not good]
    if not thinned(2 * len(steps)) or not spans:
        return spans
    merged = [list(spans[0])]
    for a, b in spans[1:]:
        if a == merged[-1][1]:
            merged[-1][1] = b
        else:
            merged.append([a, b])
    return [tuple(s) for s in merged]


def caption_note(n_steps: int, n_samples: int) -> str:
    """The caption's words when the figure is thinned ('' otherwise)."""
    if not (thinned(2 * n_steps) or thinned(n_samples)):
        return ""
    return (f"\n{n_steps:,} steps, {n_samples:,} samples: each curve drawn as its min–max "
            f"envelope over {BINS:,} bins (every extreme kept, not every point).")
