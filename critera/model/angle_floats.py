"""The floats of a pose file's angles, remembered in the cache on disk.

A pose angle of ``v`` degrees is the exact rotation ``r·π/180`` (``r ≡ v (mod 360)``,
:func:`critera.model.problem.angle_to_radians`), and the pose holds the float sympy
evaluates it to.  That float is not always the nearest one (sympy's product of π and the
rational, each rounded to a few guard bits, is off by one unit in the last place for about
3 % of angles), so it cannot be recomputed without sympy and stay the same bit for bit:
:func:`pose_angle` keeps each value sympy gave in an entry of :mod:`critera.diskcache`
keyed by the versions of critera, sympy and Python and the source of
:mod:`critera.model.problem`, and asks sympy only for an angle not found there.

Guarantee: :func:`pose_angle` ``(v)`` is ``float(angle_to_radians(v))``, bit for bit; an
entry that does not check out (digest, format, types) is ignored and written again.
"""

from __future__ import annotations

import hashlib
import marshal
from pathlib import Path

from critera import diskcache

_FORMAT = 1
_LIMIT = 4096  # values kept in the entry; past it the entry starts again
_table: dict[str, float] | None = None
_name: str | None = None


def _entry_name() -> str:
    from critera import __version__
    from critera.model.criterion_cache import _sympy_version

    source = (Path(__file__).resolve().parent / "problem.py").read_bytes()
    return f"angles-{diskcache.key(f'format {_FORMAT}', f'critera {__version__}', _sympy_version(), source)}.marshal"


def _load() -> dict[str, float]:
    global _table, _name
    if _table is None:
        _name = _entry_name()
        _table = {}
        data = diskcache.read(_name)
        if data is not None and len(data) > 32 and hashlib.sha256(data[32:]).digest() == data[:32]:
            try:
                v = marshal.loads(data[32:])
            except (ValueError, EOFError, TypeError):
                v = None
            if isinstance(v, tuple) and len(v) == 2 and v[0] == _FORMAT and isinstance(v[1], dict) \
                    and all(isinstance(k, str) and type(x) is float for k, x in v[1].items()):
                _table = v[1]
    return _table


def _key(value) -> str:
    if isinstance(value, int) and not isinstance(value, bool):
        return f"i{value}"
    return f"f{float(value)!r}"


def pose_angle(value: float) -> float:
    """``float(angle_to_radians(value))`` (radians), from the cache where it was seen."""
    table = _load()
    k = _key(value)
    found = table.get(k)
    if found is not None:
        return found
    from critera.model.problem import angle_to_radians

    result = float(angle_to_radians(value))
    if len(table) >= _LIMIT:
        table.clear()
    table[k] = result
    payload = marshal.dumps((_FORMAT, table))
    diskcache.write(_name, hashlib.sha256(payload).digest() + payload)
    return result
