"""What kind of critera file a path holds, from its extension and a glance at its text.

One set of patterns serves both questions:

* :func:`detect_kind` — which reader ``critera check`` uses (``"criteria"``,
  ``"maple"``, ``"toolpath"``, ``"robot"`` or ``"problem"``), for any file;
* :func:`content_kind` — what a file referenced by a problem file clearly is
  (``"robot file"``, ``"wrench file"`` …), to report a file of the wrong kind where
  it is named, not deep inside it.

:func:`maple_kind` tells a wrench file from a trajectory file.
"""

from __future__ import annotations

import re
from pathlib import Path

from critera.errors import InputError
from critera.model.problem import WRENCH_NAMES
from critera.model.tomlsource import read_text

#: ``name :=`` at the start of a MAPLE statement
MAPLE_ASSIGN = re.compile(r"^\s*([A-Za-z_][A-Za-z_0-9]*)\s*:=", re.M)
#: a key only robot files set
TOML_ROBOT_KEY = re.compile(r"^\s*(base|platform|leg_min|leg_max)\s*=", re.M)
#: a key only problem files set
TOML_PROBLEM_KEY = re.compile(r"^\s*(robot|criterion)\s*=", re.M)
#: the names a trajectory file assigns (``x y z p t`` and the long spellings)
TRAJECTORY_ASSIGNED = frozenset({"x", "y", "z", "p", "t", "psi", "theta"})
MAPLE_EXTENSIONS = (".mpl", ".maple")
#: CL data: APT/CLDATA and CSV tables of poses (read by :mod:`critera.model.cldata`,
#: imported only when such a file is read)
APT_EXTENSIONS = (".apt", ".cl", ".cls", ".cldata")
CSV_EXTENSIONS = (".csv",)
CL_EXTENSIONS = APT_EXTENSIONS + CSV_EXTENSIONS
CRITERIA_EXTENSIONS = (".crit",)


def strip_comments(text: str) -> str:
    """``text`` with its ``#`` comments (to the end of each line) blanked out: spaces of
    the same length, so that an offset in the result is the same place in ``text``."""
    return re.sub(r"#[^\n]*", lambda m: " " * len(m.group()), text)


def _toml_kind(body: str) -> str | None:
    """``"robot"``, ``"problem"`` or None for TOML text without comments."""
    if TOML_ROBOT_KEY.search(body):
        return "robot"
    return "problem" if TOML_PROBLEM_KEY.search(body) else None


def _maple_assigns(body: str) -> str | None:
    """``"wrench"`` (a component of the load is assigned), ``"trajectory"`` (a pose
    coordinate is) or None, for MAPLE text without comments."""
    names = set(MAPLE_ASSIGN.findall(body))
    if names & set(WRENCH_NAMES):
        return "wrench"
    return "trajectory" if names & TRAJECTORY_ASSIGNED else None


def _looks_maple(body: str) -> bool:
    """Every statement is ``name := …`` and the text ends with ``:`` or ``;``."""
    statements = [s.strip() for s in re.split(r"[:;](?!=)", body) if s.strip()]
    return bool(statements) and all(":=" in s for s in statements) and body.rstrip()[-1:] in (":", ";")


def detect_kind(path: str | Path) -> str:
    """``"criteria"``, ``"maple"``, ``"toolpath"``, ``"robot"`` or ``"problem"``, by extension then content.

    ``.crit`` is a criteria file, ``.mpl``/``.maple`` a MAPLE file,
    ``.apt``/``.cl``/``.cls``/``.cldata``/``.csv`` CL data (a tool path table), ``.toml``
    a robot file when it sets ``base``, ``platform``, ``leg_min`` or ``leg_max``
    and a problem file otherwise.  Other files: TOML-looking content is classified as above; text
    whose statements all end in ``:`` or ``;`` after ``name :=`` is MAPLE;
    anything else is a criteria file.
    """
    p = Path(path)
    ext = p.suffix.lower()
    if ext in CRITERIA_EXTENSIONS:
        return "criteria"
    if ext in CL_EXTENSIONS:
        return "toolpath"
    if ext in MAPLE_EXTENSIONS:
        return "maple"
    text = read_text(p)
    if ext == ".toml":
        return "robot" if TOML_ROBOT_KEY.search(text) else "problem"
    body = strip_comments(text)
    toml = _toml_kind(body)
    if toml is not None:
        return toml
    return "maple" if _looks_maple(body) else "criteria"


def content_kind(path: str | Path) -> str | None:
    """What a file clearly is, from its extension and a glance at its text.

    ``"criteria file"`` (``.crit``); ``"wrench file"``, ``"trajectory file"`` or
    ``"MAPLE file"`` (``.mpl``/``.maple``: it assigns a wrench component, a pose
    coordinate, or neither); ``"robot file"``, ``"problem file"`` or ``"TOML file"``
    (``.toml``: it sets ``base``/``platform``/``leg_min``/``leg_max``,
    ``robot``/``criterion``, or neither); ``"CL data file"`` (``.apt``, ``.cl``, ``.cls``,
    ``.cldata``, ``.csv``).  ``None`` for other extensions or an unreadable file.
    """
    p = Path(path)
    ext = p.suffix.lower()
    if ext in CRITERIA_EXTENSIONS:
        return "criteria file"
    if ext in CL_EXTENSIONS:
        return "CL data file"
    if ext not in MAPLE_EXTENSIONS + (".toml",):
        return None
    try:
        body = strip_comments(read_text(p))
    except InputError:
        return None
    if ext == ".toml":
        return f"{_toml_kind(body) or 'TOML'} file"
    return f"{_maple_assigns(body) or 'MAPLE'} file"


def maple_kind(path: str | Path) -> str:
    """``"wrench"`` if a MAPLE file assigns any of Fx..Mz, else ``"trajectory"``."""
    text = read_text(Path(path), "MAPLE file")
    return "wrench" if _maple_assigns(strip_comments(text)) == "wrench" else "trajectory"


def first_statement(text: str) -> tuple[int | None, int | None]:
    """(line, col) of the first character that is neither blank nor in a comment."""
    for i, line in enumerate(text.splitlines(), 1):
        stripped = line.split("#", 1)[0]
        if stripped.strip():
            return i, len(stripped) - len(stripped.lstrip()) + 1
    return (1, 1) if text.strip() else (None, None)
