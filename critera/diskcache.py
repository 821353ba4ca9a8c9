"""critera's cache on disk: what a cold start would otherwise rebuild every run (the
grammars' parse tables, :mod:`critera.dsl.parser`; the criteria files' compiled forms,
:mod:`critera.model.criterion_cache`; the pose angles' floats,
:mod:`critera.model.angle_floats`).

The entries live in ``$XDG_CACHE_HOME/critera`` (``~/.cache/critera`` where
``XDG_CACHE_HOME`` is unset or not absolute); ``CRITERA_CACHE=off`` (or ``0``, ``no``,
``false``) turns the cache off, ``CRITERA_CACHE=DIR`` (an absolute path) puts it in ``DIR``.

Guarantees: an entry's name carries the hash of everything its content is built from (the
callers' :func:`key`), so a changed input never meets a stale entry; an entry is written
to a temporary file in the same folder and renamed into place (a reader sees a whole entry
or none); reading or writing never raises — a missing, read-only or unwritable folder, or
an unreadable entry, reads as no entry (the caller rebuilds, and tries to write again).
What the caller does with a corrupt entry (one that does not load) is the caller's: it
must ignore it and rebuild (:func:`critera.dsl.parser.get_parser` does).
"""

from __future__ import annotations

import _thread
import hashlib
import os
import sys
from pathlib import Path

__all__ = ["ENV", "directory", "key", "read", "write"]

ENV = "CRITERA_CACHE"
_OFF = ("off", "0", "no", "false")


def directory() -> Path | None:
    """The cache folder (not created here), or None when ``CRITERA_CACHE`` turns it off."""
    v = os.environ.get(ENV, "").strip()
    if v.lower() in _OFF:
        return None
    if v and os.path.isabs(v):
        return Path(v)
    base = os.environ.get("XDG_CACHE_HOME", "")
    if not os.path.isabs(base):
        base = os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "critera"


def key(*parts: str | bytes) -> str:
    """A hex digest of ``parts`` (each length-prefixed, so no two lists of parts share one),
    with the Python version: the part of an entry's name that names its inputs."""
    h = hashlib.sha256()
    for p in (f"python {sys.version_info[:2]}", *parts):
        b = p.encode("utf-8") if isinstance(p, str) else bytes(p)
        h.update(len(b).to_bytes(8, "little"))
        h.update(b)
    return h.hexdigest()[:32]


def read(name: str) -> bytes | None:
    """The bytes of entry ``name``, or None (no cache, no entry, or it cannot be read)."""
    d = directory()
    if d is None:
        return None
    try:
        return (d / name).read_bytes()
    except (OSError, ValueError):
        return None


def write(name: str, data: bytes) -> bool:
    """Store ``data`` as entry ``name`` atomically (a temporary file, then a rename); False,
    never an exception, where that cannot be done."""
    d = directory()
    if d is None:
        return False
    tmp = None
    try:
        d.mkdir(parents=True, exist_ok=True)
        tmp = d / f".{name}.{os.getpid()}.{_thread.get_ident()}.tmp"  # one per writer
        with open(tmp, "wb") as f:
            f.write(data)
        os.replace(tmp, d / name)
        return True
    except (OSError, ValueError):
        if tmp is not None:
            try:
                tmp.unlink()
            except OSError:
                pass
        return False
