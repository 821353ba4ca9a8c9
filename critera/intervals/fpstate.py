"""numpy's floating-point warnings, silenced once for a whole solve instead of at every call.

Interval arithmetic meets inf and nan as a matter of course (an overflow rounds to inf,
0·inf is handled where it arises), so every function of critera's interval layer runs its
numpy code under ``np.errstate(all="ignore")``: none ever warns, called from anywhere.
Entering and leaving an ``errstate`` costs about a microsecond, and a pose solve calls
these functions some thousands of times; so:

* :func:`quiet` is the context manager those functions use: ``np.errstate(all="ignore")``,
  or nothing (a shared :func:`contextlib.nullcontext`) where that very state is already
  in effect because the caller is inside a :func:`quiet_region`;
* :func:`quiet_region` is entered once, at the entry of a solve: it enters
  ``np.errstate(all="ignore")`` and records numpy's state object of that moment.

"Already in effect" is checked exactly, on numpy's state object of this thread and
context (numpy keeps it in a context variable, so threads and asyncio tasks each have
their own): it is the one the innermost region recorded, or the one last found (by
``np.geterr()``) to ignore every floating-point error — an ``np.errstate(all="ignore")``
entered by other code, the command line's.  A caller that enters another ``errstate``
inside a region (``np.errstate(divide="raise")``, say) changes that object, so the
functions it calls enter ``np.errstate(all="ignore")`` again, as they always did.  Where
numpy does not keep its state that way (a numpy before 2.0), :func:`quiet` always enters
the ``errstate``: slower, the same behaviour.
"""

from __future__ import annotations

import contextlib
import contextvars
import functools

import numpy as np

try:  # numpy >= 2: the floating-point state is a context variable (private name)
    from numpy._core._ufunc_config import _extobj_contextvar as _NUMPY_STATE
except ImportError:  # pragma: no cover - older numpy: quiet() always enters errstate
    _NUMPY_STATE = None

__all__ = ["quiet", "quiet_region", "quietly"]

#: shared by every call: a ``nullcontext`` holds no state, it may be entered any number
#: of times, nested and from threads
_NOTHING = contextlib.nullcontext()

#: numpy's state object as the innermost :func:`quiet_region` of this context set it
#: (None outside any region)
_REGION_STATE: contextvars.ContextVar = contextvars.ContextVar("critera_quiet_region", default=None)


#: what ``np.geterr()`` says under ``np.errstate(all="ignore")``
_ALL_IGNORED = {"divide": "ignore", "over": "ignore", "under": "ignore", "invalid": "ignore"}

#: (numpy's state object last looked at outside a region, whether it ignores every
#: floating-point error); the reference held keeps the object, and so its identity, alive
_LAST: tuple = (None, False)


def quiet(xp=np):
    """A context manager under which numpy emits no floating-point warning:
    ``np.errstate(all="ignore")``, or nothing where that state is in effect already
    (inside a :func:`quiet_region` whose state no inner ``errstate`` changed, or under
    any ``np.errstate(all="ignore")``) or where ``xp`` is another array namespace (the
    array API has no such warnings)."""
    global _LAST
    if xp is not np:
        return _NOTHING
    if _NUMPY_STATE is not None:
        state = _NUMPY_STATE.get()
        if state is _REGION_STATE.get():
            return _NOTHING
        last = _LAST
        if last[0] is not state:
            last = _LAST = (state, np.geterr() == _ALL_IGNORED)
        if last[1]:
            return _NOTHING
    return np.errstate(all="ignore")


@contextlib.contextmanager
def quiet_region():
    """Run the body under ``np.errstate(all="ignore")`` and let :func:`quiet` inside it
    enter nothing (the same results: an ``errstate`` changes warnings, never values).
    Regions nest; each restores the state it found."""
    with np.errstate(all="ignore"):
        token = _REGION_STATE.set(_NUMPY_STATE.get() if _NUMPY_STATE is not None else None)
        try:
            yield
        finally:
            _REGION_STATE.reset(token)


def quietly(fn):
    """``fn`` run inside a :func:`quiet_region` (a decorator for the entries of the
    solvers: what ``fn`` calls, plugins' functions and callbacks included, runs under
    ``np.errstate(all="ignore")``, as critera's interval functions always did)."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        with quiet_region():
            return fn(*args, **kwargs)

    return wrapper
