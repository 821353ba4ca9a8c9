"""The placements a search tries: the axes ``dx``, ``dy``, ``dz``, ``rotation_deg`` of
the command line, the coarse grid over them and the finer stencils around the best few.

An offset is the tuple ``(dx, dy, dz, rotation_deg)`` (:data:`OFFSET_AXES`, the order of
the ``[placement]`` keys ``x, y, z, rotation_deg`` it is added to).

Everything here is sampling: which placements are tried decides what the search can
find, never what is claimed about a placement that was tried.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

#: points of an axis given as ``a:b`` without a count
DEFAULT_POINTS = {"dx": 5, "dy": 5, "dz": 5, "rotation_deg": 4}

#: the axes of an offset, in its order
OFFSET_AXES = ("dx", "dy", "dz", "rotation_deg")

#: a rotation range of this width (or more) wraps: its end is its start
FULL_TURN = 360.0


def _clean(v: float) -> float:
    """``v`` at 12 significant digits (0.30000000000000004 -> 0.3): the values written to
    ``[placement]`` are the values tried, so they should read as the user would write them."""
    return 0.0 if v == 0 else float(f"{v:.12g}")


@dataclass(frozen=True)
class Axis:
    """One searched offset: ``n`` values from ``lo`` to ``hi`` (``n == 1``: the value ``lo``).

    ``periodic`` (a rotation range of a full turn or more): the values are ``lo + k·h``,
    ``k < n``, ``h = (hi − lo)/n``, and refinement wraps round instead of stopping at the
    ends."""

    name: str
    lo: float
    hi: float
    n: int
    periodic: bool = False

    @property
    def spacing(self) -> float:
        """The distance between neighbouring coarse values (0 for a fixed axis)."""
        if self.n <= 1:
            return 0.0
        return (self.hi - self.lo) / (self.n if self.periodic else self.n - 1)

    @property
    def varied(self) -> bool:
        return self.n > 1

    def values(self) -> list[float]:
        """The coarse values, in increasing order."""
        if self.n == 1:
            return [_clean(self.lo)]
        h = self.spacing
        return [_clean(self.lo + k * h) for k in range(self.n)]

    def clip(self, v: float) -> float | None:
        """``v`` brought into the axis (wrapped when periodic); None when outside."""
        if self.periodic:
            return _clean(self.lo + math.fmod(v - self.lo, self.hi - self.lo) % (self.hi - self.lo))
        tol = 1e-12 * max(1.0, abs(self.lo), abs(self.hi))
        if v < self.lo - tol or v > self.hi + tol:
            return None
        return _clean(min(max(v, self.lo), self.hi))


def parse_axis(name: str, text: str | None) -> Axis:
    """The axis ``name`` from its option text: ``A`` (a fixed value), ``A:B`` (the
    default number of points, :data:`DEFAULT_POINTS`) or ``A:B:N``.  None: the fixed
    value 0 (the problem's own placement on that axis).  Raises :class:`ValueError`
    with the reason for anything else."""
    if text is None:
        return Axis(name, 0.0, 0.0, 1)
    parts = [p.strip() for p in str(text).split(":")]
    if len(parts) not in (1, 2, 3) or any(p == "" for p in parts):
        raise ValueError(f"expected A, A:B or A:B:N, got '{text}'")
    try:
        lo = float(parts[0])
        hi = float(parts[1]) if len(parts) > 1 else lo
    except ValueError:
        raise ValueError(f"expected numbers in A:B[:N], got '{text}'") from None
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise ValueError(f"the ends must be finite numbers, got '{text}'")
    if len(parts) == 1:
        return Axis(name, lo, lo, 1)
    if not lo < hi:
        raise ValueError(f"A must be below B in A:B, got '{text}'")
    n = DEFAULT_POINTS[name]
    if len(parts) == 3:
        try:
            n = int(parts[2])
        except ValueError:
            raise ValueError(f"N in A:B:N must be a whole number, got '{parts[2]}'") from None
        if n < 2:
            raise ValueError(f"N in A:B:N must be >= 2 (give a single value A for a fixed "
                             f"offset), got {n}")
        if n > 1000:
            raise ValueError(f"N in A:B:N must be <= 1000, got {n}")
    periodic = name == "rotation_deg" and hi - lo >= FULL_TURN
    if periodic:
        hi = lo + FULL_TURN
    return Axis(name, lo, hi, n, periodic)


Offset = tuple  # (dx, dy, dz, rotation_deg)

#: the offset of the problem's own placement
ORIGINAL = (0.0, 0.0, 0.0, 0.0)


def check_axes(axes) -> tuple:
    """``axes`` as a tuple, checked to be the four axes of an offset in their order
    (:data:`OFFSET_AXES`); raises :class:`ValueError` otherwise."""
    axes = tuple(axes)
    names = tuple(getattr(a, "name", None) for a in axes)
    if names != OFFSET_AXES:
        raise ValueError(f"the axes must be {', '.join(OFFSET_AXES)} in that order "
                         f"(parse_axis each), got {names}")
    return axes


def key(offset: Offset) -> tuple:
    """A hashable key of an offset, equal for offsets equal to 1e-9."""
    return tuple(round(v, 9) for v in offset)


def coarse_grid(axes) -> list[Offset]:
    """Every combination of the axes' coarse values, and the problem's own placement
    ``(0, 0, 0, 0)`` first (it is always tried, so the report can say how it fares)."""
    out = [ORIGINAL]
    seen = {key(out[0])}
    for offset in itertools.product(*(a.values() for a in axes)):
        if key(offset) not in seen:
            seen.add(key(offset))
            out.append(tuple(offset))
    return out


def stencil(axes, centre: Offset, level: int) -> list[Offset]:
    """The neighbours of ``centre`` (an offset) at ``spacing / 2**level`` on each varied
    axis: the eight around it in dx × dy (those varied) at its dz and rotation, the two
    at the same dx, dy, rotation with dz one spacing off, and the two at the same dx,
    dy, dz with the rotation one spacing off.  Points outside the axes are left out;
    the list is in a fixed order (sorted moves)."""
    h = [a.spacing / 2**level for a in axes]
    moves = {(i, j, 0, 0) for i, j in itertools.product((-1, 0, 1), repeat=2)}
    moves |= {(0, 0, -1, 0), (0, 0, 1, 0), (0, 0, 0, -1), (0, 0, 0, 1)}
    moves.discard((0, 0, 0, 0))
    out = []
    for move in sorted(moves):
        if any(m and not a.varied for m, a in zip(move, axes)):
            continue
        point = tuple(a.clip(c + m * s) for a, c, m, s in zip(axes, centre, move, h))
        if None not in point:
            out.append(point)
    return out
