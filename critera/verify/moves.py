"""The data the program reader yields (:mod:`critera.verify.reader`): one :class:`Move`
per motion block, the :class:`PathMode` it is issued in, and the :class:`ReadNotes` the
reading fills in.  Plain data, no parsing.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class PathMode:
    """The path control mode a motion is issued in, as LinuxCNC's interpreter sets it
    (``convert_control_mode``): ``code`` ``"G61"`` (exact path: the segments
    themselves), ``"G61.1"`` (exact stop at every block) or ``"G64"`` (blending), with
    ``p`` / ``q`` the tolerances of ``G64 P… Q…`` as written (None: not given, the
    INI's ``G64_DEFAULT_TOLERANCE``, 0 unless set: no tolerance); ``line``,
    ``column`` and ``text`` where it was set (``line`` None: never set, LinuxCNC's
    default ``G64``)."""

    code: str
    line: int | None = None
    column: int | None = None
    text: str = ""
    p: float | None = None
    q: float | None = None

    @property
    def exact(self) -> bool:
        """Whether the controller follows the programmed segments (no blending)."""
        return self.code in ("G61", "G61.1")

    @property
    def words(self) -> str:
        """The mode as G-code words (``G64 P0.01``)."""
        return " ".join([self.code] + [f"{k}{v:g}" for k, v in (("P", self.p), ("Q", self.q))
                                       if v is not None])


#: the mode of a program that sets none: LinuxCNC starts in G64, no tolerance
DEFAULT_PATH_MODE = PathMode("G64")


@dataclass(frozen=True)
class Move:
    """One motion block: ``line`` (1-based) and ``text`` (the source line), ``motion``
    (``"G0"`` … ``"G3"``), ``start`` (the six coordinates before it; None for the first
    move, whose start is the machine's position before the program) and ``end`` (after
    it), ``feed`` (the modal F, as written; None: none yet), ``number`` its rank, ``arc``
    (G2/G3: ``(cx, cy, r0, r1, θ0, Δ)`` of :mod:`critera.verify.arcs`; None: a line),
    ``path_mode`` the :class:`PathMode` it is issued in."""

    line: int
    text: str
    motion: str
    start: tuple | None
    end: tuple
    feed: float | None
    number: int
    arc: tuple | None = None
    path_mode: PathMode = DEFAULT_PATH_MODE

    @classmethod
    def line_move(cls, line, text, motion, start, end, feed, number, path_mode) -> "Move":
        """``Move(line, text, motion, start, end, feed, number, path_mode=path_mode)``
        (a straight move, no arc), equal to it in every field and as frozen, made
        without the frozen dataclass's one ``object.__setattr__`` a field (the reader's
        fast path makes one a block)."""
        move = object.__new__(cls)
        move.__dict__.update(line=line, text=text, motion=motion, start=start, end=end,
                             feed=feed, number=number, arc=None, path_mode=path_mode)
        return move


@dataclass
class ReadNotes:
    """What the reading found out about the program, for the report: the unit words
    seen, the lines read, whether it ended with M2/M30, notes (sentences), and the path
    modes: ``first_mode`` the :class:`PathMode` of the first motion, ``blended`` the
    first motion issued in a blending mode (``(line, PathMode)``; None: every motion in
    G61 / G61.1) and ``blended_moves`` how many were."""

    lines: int = 0
    units: set = field(default_factory=set)
    ended: bool = False
    notes: list = field(default_factory=list)
    first_mode: PathMode | None = None
    blended: tuple | None = None
    blended_moves: int = 0
