"""APT/CLDATA files (docs/formats.md, *CL data (APT and CSV)*): :func:`read_apt` and
:func:`parse_apt`.

The subset read (``.apt``, ``.cl``, ``.cls``, ``.cldata``): ``GOTO/x,y,z[,i,j,k]``,
``MULTAX``, ``UNITS/MM|INCHES``, ``FEDRAT/f[,MMPM|IPM]``, ``RAPID``, ``$$`` comments and
``$`` continuations; any other record is ignored and counted.  The table is built by
:mod:`critera.model.cl_tables`.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

from critera.errors import InputError
from critera.model.cl_tables import _NUMBER, _build_table, _number, _Points
from critera.model.toolpath import ToolPathTable

INCH = 25.4  # mm

_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]*")

#: APT records that are understood (all others are ignored and counted)
APT_RECORDS = ("GOTO", "MULTAX", "UNITS", "FEDRAT", "RAPID")
_UNITS = {"MM": 1.0, "INCHES": INCH, "INCH": INCH}


def _strip_apt_comment(line: str) -> str:
    k = line.find("$$")
    return line if k < 0 else line[:k]


def _apt_records(text: str, filename: str):
    """Logical records: ``(chars, positions)`` with each character's (line, column).

    ``$$`` starts a comment; a ``$`` ending a line (after the comment is cut)
    continues the record on the next line that is not blank or a comment.
    """
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        chars: list[str] = []
        where: list[tuple[int, int]] = []
        while True:
            body = _strip_apt_comment(lines[i]).rstrip()
            if body.endswith("$"):
                content = body[:-1]
                chars.extend(content)
                where.extend((i + 1, c) for c in range(1, len(content) + 1))
                j = i + 1
                while j < len(lines) and not _strip_apt_comment(lines[j]).strip():
                    j += 1
                if j >= len(lines):
                    raise InputError(
                        "the file ends after a continuation '$': expected the rest of the record on a next line",
                        filename, i + 1, len(body), text=text,
                    )
                i = j
                continue
            chars.extend(body)
            where.extend((i + 1, c) for c in range(1, len(body) + 1))
            end = (i + 1, len(body) + 1)
            i += 1
            break
        yield "".join(chars), where, end


def parse_apt(text: str, filename: str = "<string>") -> ToolPathTable:
    """Read APT/CLDATA text (see the module docstring and docs/formats.md)."""
    points = _Points()
    ignored: dict[str, int] = {}
    scale, units_seen = 1.0, []
    last_axis = (0.0, 0.0, 1.0)  # before any axis is given: vertical
    feed, rapid_next = math.nan, False  # mm/min of the FEDRAT in effect; RAPID pending
    per_rev = []  # lines of FEDRAT per revolution (no feed per minute)

    for rec, where, end in _apt_records(text, filename):

        def at(k: int) -> tuple[int, int]:
            return where[k] if k < len(where) else end

        def err(message: str, k: int) -> InputError:
            line, col = at(k)
            return InputError(message, filename, line, col, text=text)

        start = len(rec) - len(rec.lstrip())
        if start == len(rec):
            continue
        m = _NAME.match(rec, start)
        if not m:
            raise err(f"expected a record name (such as {', '.join(APT_RECORDS)}), got '{rec[start]}'", start)
        name = m.group(0).upper()
        k = m.end()
        while k < len(rec) and rec[k] in " \t":
            k += 1
        slash = k < len(rec) and rec[k] == "/"
        if name not in APT_RECORDS:
            ignored[name] = ignored.get(name, 0) + 1
            continue
        if name == "RAPID":
            # the next motion only (APT): then the FEDRAT in effect again
            rapid_next = points.has_feed = True
            continue
        if not slash:
            if name == "MULTAX" and k == len(rec):
                continue  # MULTAX alone: ON
            raise err(f"expected '/' after {name}", k)
        params = _split_params(rec, k + 1)
        line0 = at(start)[0]
        if name == "FEDRAT":
            value, per_minute = _fedrat(params, scale, err, at, filename, text)
            feed = value if per_minute else math.nan
            if not per_minute:
                per_rev.append(line0)
            points.has_feed = True
            continue
        if name == "MULTAX":
            word = params[0][1].strip().upper() if len(params) == 1 else ""
            if word not in ("ON", "OFF"):
                raise err("expected MULTAX/ON or MULTAX/OFF", params[0][0])
            continue  # accepted; the number of values of each GOTO decides whether it sets the axis
        if name == "UNITS":
            word = params[0][1].strip().upper()
            if len(params) != 1 or word not in _UNITS:
                got = ",".join(p for _, p in params).strip()
                raise err(f"unknown units '{got}': expected UNITS/MM or UNITS/INCHES", params[0][0])
            scale = _UNITS[word]
            units_seen.append("inches" if scale != 1.0 else "mm")
            continue
        # GOTO
        last_axis = _goto(points, params, len(rec), err, at, scale, last_axis, filename, text)
        points.lines.append(line0)
        points.feed.append(feed)
        points.rapid.append(rapid_next)
        rapid_next = False
    info = _apt_info(units_seen, points.has_feed, per_rev)
    return _build_table(points, filename, text, ignored, info)


def _goto(points, params, rec_len: int, err, at, scale: float, last_axis, filename: str,
          text: str):
    """A GOTO record's 3 (x, y, z) or 6 (x, y, z, i, j, k) values into ``points`` (its
    position in mm, and the axis: the one given, normalised, or ``last_axis``); returns
    the axis now in effect."""
    if len(params) == 1 and not params[0][1].strip():
        params = []
    if len(params) not in (3, 6):
        k_err = params[3][0] if len(params) in (4, 5) else (params[6][0] if len(params) > 6 else rec_len)
        raise err(
            f"GOTO has {len(params)} value{'s' if len(params) != 1 else ''}: "
            "expected 3 (x, y, z) or 6 (x, y, z, i, j, k)",
            k_err,
        )
    names = ("x", "y", "z", "i", "j", "k")
    vals = []
    for (kp, raw), nm in zip(params, names):
        line, col = at(kp)
        vals.append(_number(raw, nm, filename, line, col, text))
    if len(vals) == 6:
        norm = math.hypot(vals[3], vals[4], vals[5])
        if norm == 0.0:
            raise err("the tool axis (i, j, k) is the zero vector: expected a direction", params[3][0])
        last_axis = (vals[3] / norm, vals[4] / norm, vals[5] / norm)
    points.pos.append((vals[0] * scale, vals[1] * scale, vals[2] * scale))
    points.axis.append(last_axis)
    return last_axis


def _apt_info(units_seen: list, has_feed: bool, per_rev: list) -> dict:
    """The table's ``info``: its format, the units read (and converted), the feeds."""
    if not units_seen:
        units = "mm (no UNITS record)"
    elif all(u == "mm" for u in units_seen):
        units = "mm"
    elif all(u == "inches" for u in units_seen):
        units = "inches, converted to mm (× 25.4)"
    else:
        units = "mm and inches (inches converted to mm, × 25.4)"
    info = {"format": "APT/CLDATA", "units": units}
    if has_feed:
        info["feed"] = "FEDRAT in mm/min" + (
            f" (per revolution at line{'s' if len(per_rev) > 1 else ''} "
            f"{', '.join(map(str, per_rev[:5]))}: no time there)" if per_rev else "")
    return info


#: FEDRAT unit words: per minute (factor to mm/min for lengths in mm) or per revolution
_FEED_WORDS = {"MMPM": 1.0, "IPM": INCH, "MMPR": None, "IPR": None}


def _fedrat(params, scale, err, at, filename, text) -> tuple[float, bool]:
    """``(feed in mm/min, True)`` of ``FEDRAT/f[,MMPM|IPM]`` (``MMPM,f`` too; without a
    unit word, per minute in the current ``UNITS``), or ``(nan, False)`` for a feed per
    revolution (``MMPR``, ``IPR``: no time without the spindle speed)."""
    number = word = None
    for kp, raw in params:
        s = raw.strip()
        if _NUMBER.fullmatch(s):
            if number is not None:
                raise err("FEDRAT has two feeds: expected FEDRAT/f or FEDRAT/f,MMPM|IPM", kp)
            line, col = at(kp)
            number = (_number(s, "the feed", filename, line, col, text), kp)
        elif s.upper() in _FEED_WORDS:
            if word is not None:
                raise err("FEDRAT has two unit words: expected one of MMPM, IPM (or MMPR, IPR)", kp)
            word = s.upper()
        else:
            got = f"'{s}'" if s else "nothing"
            raise err(f"expected a feed or a unit word (MMPM, IPM, MMPR, IPR) in FEDRAT, got {got}", kp)
    if number is None:
        raise err("FEDRAT has no feed: expected FEDRAT/f or FEDRAT/f,MMPM|IPM", params[0][0])
    value, kp = number
    if not value > 0:
        raise err(f"a feed must be > 0, got {_g(value)}", kp)
    if word is not None and _FEED_WORDS[word] is None:
        return math.nan, False
    factor = scale if word is None else _FEED_WORDS[word]
    mm_per_min = value * factor
    if not math.isfinite(mm_per_min):
        raise err(f"number out of range (the feed): {_g(value)}", kp)
    return mm_per_min, True


def _g(value: float) -> str:
    return f"{value:g}"


def _split_params(rec: str, k: int) -> list[tuple[int, str]]:
    """The comma-separated values of ``rec`` from offset ``k``: (offset of the value's text, raw text)."""
    out = []
    while True:
        c = rec.find(",", k)
        raw = rec[k:] if c < 0 else rec[k:c]
        lead = len(raw) - len(raw.lstrip())
        out.append((k + lead, raw))
        if c < 0:
            return out
        k = c + 1


def read_apt(path: str | Path) -> ToolPathTable:
    """Read an APT/CLDATA file (UTF-8 text)."""
    from critera.model.tomlsource import read_text

    return parse_apt(read_text(Path(path), "CL data file"), str(path))
