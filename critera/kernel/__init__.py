"""The compiled bounding kernel, and the choice between it and the numpy path.

``critera.kernel._bounds`` is a C extension built at install (``pip install .``, by the
setuptools backend, from ``_bounds.c`` and ``rounding.h``; optional: an install without a
C compiler still works, on the numpy path).  It bounds the prepared trigonometric forms
``r·cos(φ + s) + γ'`` over a batch of φ-boxes in one call, the hot pass of
:meth:`critera.intervals.trigforms.PreparedForms.over` (the 42 forms of M and ρ², their
derivatives in φ, the harmonics of det M), and the preconditioned Krawczyk solve and τ's
derivative magnitudes (``krawczyk.h``, ``tau.h``: :mod:`.systems`, :mod:`.tau`) and the
determinant enclosure of interval matrices (``det.h``, ``det_products.h``: :mod:`.det`),
the numpy code's floats bit for bit.  The numpy code stays the reference: both give
enclosures by the same argument, and the kernel's are inside the numpy path's (they agree
bit for bit except where the kernel intersects the cos bounds the numpy path chooses
between per batch, and where libm's cos differs from numpy's by an ulp, inside the margin).

Its rounding is stated in ``rounding.h``, the kernel's one rounding place (the same
argument as :mod:`critera.intervals.rounding`).

``CRITERA_KERNEL`` chooses the path: ``numpy`` (the reference, always there), ``compiled``
(the kernel; an error if it is not built) or unset / ``auto`` (the kernel where it is built,
numpy otherwise).  :func:`path` names the path in use; ``critera --version`` prints it.

Neither this module nor the extension imports numpy (``critera --version`` stays light).
"""

from __future__ import annotations

import importlib.util
import os

from critera.errors import CriteraError

__all__ = ["ENV", "path", "kernel", "built", "KernelError"]


class KernelError(CriteraError, RuntimeError):
    """A ``CRITERA_KERNEL`` that cannot be followed (an unknown value, or ``compiled`` where
    the kernel is not built or not usable): the command line reports it and exits with 2."""

    exit_code = 2

ENV = "CRITERA_KERNEL"
#: the version of the extension's functions this code calls (``_bounds.API``)
API = 4
_CHOICES = ("auto", "numpy", "compiled")
_loaded = None  # the extension module, False once known missing or off


def built() -> bool:
    """True when the extension is built (found on the path; nothing is imported)."""
    try:
        return importlib.util.find_spec("critera.kernel._bounds") is not None
    except (ImportError, ValueError):
        return False


def _choice() -> str:
    v = os.environ.get(ENV, "auto").strip().lower() or "auto"
    if v not in _CHOICES:
        raise KernelError(f"{ENV}={v!r}: expected one of {', '.join(_CHOICES)}")
    return v


def kernel():
    """The extension module when the compiled path is in use, else None (read once)."""
    global _loaded
    if _loaded is None:
        _loaded = _load()
    return _loaded or None


def _load():
    choice = _choice()
    if choice == "numpy":
        return False
    try:
        from critera.kernel import _bounds
    except ImportError as exc:
        if choice == "compiled":
            raise KernelError(f"{ENV}=compiled but the compiled kernel is not built "
                               f"({exc}); build it with `pip install .` or "
                               "`python setup.py build_ext --inplace`") from exc
        return False
    if getattr(_bounds, "API", None) != API:  # an old build (in place, from another commit)
        if choice == "compiled":
            raise KernelError(f"{ENV}=compiled but the compiled kernel is of another version "
                               f"(API {getattr(_bounds, 'API', None)}, expected {API}); "
                               "rebuild it (`pip install .` or "
                               "`python setup.py build_ext --inplace`)")
        return False
    if not _bounds.environment_ok():
        if choice == "compiled":
            raise KernelError("the compiled kernel needs round-to-nearest and gradual "
                               "underflow; the floating-point environment has neither")
        return False
    return _bounds


def path() -> str:
    """``"compiled kernel"`` or ``"numpy"``: the bounding path this process uses (loading the
    extension, which imports no numpy, where it has not been loaded yet)."""
    return "compiled kernel" if kernel() is not None else "numpy"


def reset() -> None:
    """Read ``CRITERA_KERNEL`` again at the next use (tests switch paths in one process)."""
    global _loaded
    _loaded = None
