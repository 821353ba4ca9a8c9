"""The legs as bodies, and the keep-out volumes: the ``[legs]`` and ``[[keepout]]``
tables of a robot file (docs/formats.md, "Leg interference").

::

    [legs]
    diameter = 60          # one number, or a list of 6 (one per leg), robot units
    clearance = 5          # the least gap between two surfaces (default 0)
    joint_zone = 80        # only where two legs' joints are closer than their radii
                           # plus the clearance: the length from such a joint not checked

    [[keepout]]            # any number of them
    name = "spindle housing"
    frame = "platform"     # fixed to the platform: a cylinder along the tool axis
    cylinder = { radius = 90, from = -50, to = 250 }

    [[keepout]]
    frame = "base"         # fixed to the base: a box, or a vertical cylinder
    box = { min = [-400, -400, -80], max = [400, 400, -20] }

Each leg ``i`` is the capsule of radius ``r_i = diameter_i / 2`` around the segment
``A_i B_i``.  Two legs are clear when their segments are at least ``r_i + r_j +
clearance`` apart; a leg is clear of a keep-out when its segment is at least ``r_i +
clearance`` from the volume (a keep-out's own ``clearance`` replaces the legs' one).
Bad input is an :class:`~critera.errors.InputError` at its file, line and column.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from itertools import combinations

import numpy as np

from critera.errors import suggest

LEGS_KEYS = ("diameter", "clearance", "joint_zone")
KEEPOUT_KEYS = ("name", "frame", "cylinder", "box", "clearance")
FRAMES = ("platform", "base")
CYLINDER_KEYS = ("radius", "from", "to", "center")
BOX_KEYS = ("min", "max")


@dataclass(frozen=True, eq=False)
class Keepout:
    """A keep-out volume.  ``kind`` is ``"cylinder"`` or ``"box"``; ``frame``
    ``"platform"`` (a cylinder of axis the tool axis, through C: ``start`` / ``stop``
    along it, mobile z) or ``"base"`` (a box ``[lo, hi]``, or a cylinder of axis the
    base z through ``center`` (x, y), from z = ``start`` to ``stop``).  ``clearance``:
    the least gap from a leg's surface (None: the legs' clearance)."""

    name: str
    frame: str
    kind: str
    radius: float = 0.0
    start: float = 0.0
    stop: float = 0.0
    center: tuple = (0.0, 0.0)
    lo: tuple = (0.0, 0.0, 0.0)
    hi: tuple = (0.0, 0.0, 0.0)
    clearance: float | None = None

    def describe(self) -> str:
        """The volume in words, for messages: ``'spindle housing' (platform cylinder r 90)``."""
        if self.kind == "box":
            return f"'{self.name}' (base box)"
        return f"'{self.name}' ({self.frame} cylinder, radius {self.radius:g})"


@dataclass(frozen=True, eq=False)
class LegBodies:
    """The ``[legs]`` table: ``radius`` (6,) (half the diameters), ``clearance``,
    ``joint_zone`` (None when no pair needs it) and ``zones``: for each pair ``(i, j)``
    (0-based, i < j) the ends ``(base, platform)`` (booleans) at which the two legs'
    joints are closer than ``r_i + r_j + clearance``, only for such pairs."""

    radius: np.ndarray
    clearance: float
    joint_zone: float | None
    zones: dict

    def need(self, i: int, j: int) -> float:
        """``r_i + r_j + clearance`` in floating point (messages; the constraint encloses it)."""
        return float(self.radius[i] + self.radius[j] + self.clearance)


PAIRS = tuple(combinations(range(6), 2))


def _finite(value, what, src, filename, path, index=()) -> float:
    """``value`` as a finite float, or an error at its position."""
    ok = isinstance(value, (int, float)) and not isinstance(value, bool)
    try:
        v = float(value) if ok else math.nan
    except OverflowError:
        v = math.inf
    if not math.isfinite(v):
        raise src.error(f"{what} must be a finite number, got {str(value)[:40]}", filename,
                        src.value(path, index))
    return v


def _number(value, what, src, filename, path, index=(), minimum=0.0, strict=False):
    v = _finite(value, what, src, filename, path, index)
    if v < minimum or (strict and v == minimum):
        raise src.error(f"{what} must be {'>' if strict else '>='} {minimum:g}, got {v:g}",
                        filename, src.value(path, index))
    return v


def _unknown(table: dict, keys, src, filename, path, where: str):
    for key in table:
        if key not in keys:
            raise src.error(f"unknown key '{key}' in {where}{suggest(key, keys)} (known: "
                            f"{', '.join(keys)})", filename, src.key(path + (key,)))


def parse_legs(value, src, filename: str, base: np.ndarray, platform: np.ndarray) -> LegBodies:
    """The ``[legs]`` table, checked; the joint pairs closer than their radii plus the
    clearance need ``joint_zone`` (an error names the first such pair otherwise)."""
    path = ("legs",)
    if not isinstance(value, dict):
        raise src.error("'legs' must be a table: [legs] diameter = …", filename, src.key(path))
    _unknown(value, LEGS_KEYS, src, filename, path, "[legs]")
    if "diameter" not in value:
        raise src.error("[legs] needs 'diameter' (one number, or a list of 6, in robot units)",
                        filename, src.table(path))
    d = value["diameter"]
    if isinstance(d, list):
        if len(d) != 6:
            raise src.error(f"'diameter' must be one number or a list of 6 (one per leg), got a "
                            f"list of {len(d)}", filename, src.value(path + ("diameter",)))
        diam = np.array([_number(x, f"'diameter' of leg {i + 1}", src, filename,
                                 path + ("diameter",), (i,), strict=True) for i, x in enumerate(d)])
    else:
        diam = np.full(6, _number(d, "'diameter'", src, filename, path + ("diameter",), strict=True))
    clearance = (_number(value["clearance"], "'clearance'", src, filename, path + ("clearance",))
                 if "clearance" in value else 0.0)
    zone = (_number(value["joint_zone"], "'joint_zone'", src, filename, path + ("joint_zone",))
            if "joint_zone" in value else None)
    radius = diam / 2.0
    zones = {}
    for i, j in PAIRS:
        need = radius[i] + radius[j] + clearance
        with np.errstate(over="ignore", invalid="ignore"):  # joints ~1e308 apart: inf, not close
            ends = (bool(np.linalg.norm(base[i] - base[j]) < need),
                    bool(np.linalg.norm(platform[i] - platform[j]) < need))
        if any(ends):
            zones[(i, j)] = ends
    if zones and zone is None:
        (i, j), ends = next(iter(zones.items()))
        end = "base" if ends[0] else "platform"
        pts = base if ends[0] else platform
        raise src.error(
            f"legs {i + 1} and {j + 1} have their {end} joints {np.linalg.norm(pts[i] - pts[j]):g} "
            f"apart, closer than their radii plus the clearance ({need_text(radius, clearance, i, j)}): "
            "set [legs] joint_zone = L, the length from such a joint within which the joint's "
            "own parts keep the two legs apart (not checked there)", filename, src.table(path))
    radius.setflags(write=False)
    return LegBodies(radius=radius, clearance=float(clearance), joint_zone=zone, zones=zones)


def need_text(radius, clearance, i, j) -> str:
    return f"{radius[i] + radius[j] + clearance:g}"


def _inline(value, keys, src, filename, path, what):
    if not isinstance(value, dict):
        raise src.error(f"'{path[-1]}' must be an inline table {what}", filename, src.value(path))
    _unknown(value, keys, src, filename, path, f"'{path[-1]}'")
    return value


def _vec(value, n, what, src, filename, path):
    if not (isinstance(value, list) and len(value) == n):
        raise src.error(f"{what} must be a list of {n} numbers", filename, src.value(path))
    return tuple(_finite(c, f"{what}[{k}]", src, filename, path, (k,))
                 for k, c in enumerate(value))


def _cylinder(value, frame, src, filename, path) -> dict:
    what = "{ radius = R, from = A, to = B }"
    cyl = _inline(value, CYLINDER_KEYS, src, filename, path, what)
    for key in ("radius", "from", "to"):
        if key not in cyl:
            raise src.error(f"the cylinder needs '{key}' ({what})", filename, src.value(path))
    radius = _number(cyl["radius"], "'radius'", src, filename, path + ("radius",), strict=True)
    start = _number(cyl["from"], "'from'", src, filename, path + ("from",), minimum=-np.inf)
    stop = _number(cyl["to"], "'to'", src, filename, path + ("to",), minimum=-np.inf)
    if not start < stop:
        raise src.error(f"the cylinder's 'from' ({start:g}) must be smaller than 'to' ({stop:g})",
                        filename, src.value(path + ("from",)))
    center = (0.0, 0.0)
    if "center" in cyl:
        if frame == "platform":
            raise src.error("a platform cylinder is on the tool axis: it takes no 'center'",
                            filename, src.key(path + ("center",)))
        center = _vec(cyl["center"], 2, "'center'", src, filename, path + ("center",))
    return dict(kind="cylinder", radius=radius, start=start, stop=stop, center=center)


def _box(value, frame, src, filename, path) -> dict:
    if frame == "platform":
        raise src.error("a keep-out fixed to the platform is a cylinder along the tool axis; "
                        "a box is fixed to the base (frame = \"base\")", filename, src.key(path))
    box = _inline(value, BOX_KEYS, src, filename, path, "{ min = [x, y, z], max = [x, y, z] }")
    for key in BOX_KEYS:
        if key not in box:
            raise src.error(f"the box needs '{key}' (a point [x, y, z])", filename, src.value(path))
    lo = _vec(box["min"], 3, "'min'", src, filename, path + ("min",))
    hi = _vec(box["max"], 3, "'max'", src, filename, path + ("max",))
    for k in range(3):
        if not lo[k] < hi[k]:
            raise src.error(f"the box's min[{k}] ({lo[k]:g}) must be smaller than max[{k}] "
                            f"({hi[k]:g})", filename, src.value(path + ("min",), (k,)))
    return dict(kind="box", lo=lo, hi=hi)


def parse_keepouts(value, src, filename: str) -> tuple[Keepout, ...]:
    """The ``[[keepout]]`` tables, checked."""
    if not (isinstance(value, list) and all(isinstance(v, dict) for v in value)):
        raise src.error("'keepout' must be an array of tables: write [[keepout]] for each "
                        "volume", filename, src.key(("keepout",)))
    out = []
    for k, table in enumerate(value):
        path = ("keepout", k)
        _unknown(table, KEEPOUT_KEYS, src, filename, path, f"[[keepout]] #{k + 1}")
        frame = table.get("frame")
        if frame not in FRAMES:
            pos = src.value(path + ("frame",)) if "frame" in table else src.table(path)
            raise src.error(f"[[keepout]] #{k + 1} needs frame = \"platform\" or \"base\"",
                            filename, pos)
        shapes = [s for s in ("cylinder", "box") if s in table]
        if len(shapes) != 1:
            raise src.error(f"[[keepout]] #{k + 1} needs exactly one of 'cylinder' and 'box'",
                            filename, src.table(path))
        shape = shapes[0]
        parse = _cylinder if shape == "cylinder" else _box
        geometry = parse(table[shape], frame, src, filename, path + (shape,))
        name = table.get("name", f"keepout {k + 1}")
        if not isinstance(name, str):
            raise src.error("'name' must be a string", filename, src.value(path + ("name",)))
        clearance = (_number(table["clearance"], "'clearance'", src, filename,
                             path + ("clearance",)) if "clearance" in table else None)
        out.append(Keepout(name=name, frame=frame, clearance=clearance, **geometry))
    return tuple(out)
