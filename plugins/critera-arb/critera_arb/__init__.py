"""critera-arb: a second interval backend for critera, on python-flint's arb balls.

This module is the plugin critera loads (entry point ``arb`` of the group ``critera``) on
every run: it registers the backend ``arb`` by its builder (:func:`build_backend`), and
imports neither python-flint nor the backend, which critera builds only when a problem
or ``--backend arb`` asks for it.  The backend itself is :mod:`critera_arb.balls` (its
guarantee and how it rests on arb are told there); its names (:data:`ARB_BACKEND`,
``BALLS``, ``ArbInterval``, ``lower_float``, ``upper_float``) are read here as
attributes of this module, which imports :mod:`critera_arb.balls` on the first such read.
"""

from __future__ import annotations

import importlib

from critera.plugin.hookspecs import hookimpl
from critera.plugin.specs import IntervalBackend

__version__ = "0.1.0"

__all__ = ["PREC", "ArbInterval", "ARB_BACKEND", "BALLS", "lower_float", "upper_float",
           "build_backend", "register_backends"]

#: Working precision of the arb balls, in bits (float64 has 53).
PREC = 80

DESCRIPTION = f"python-flint arb balls ({PREC}-bit), elementwise, bounds rounded outward to float64"

#: the names of :mod:`critera_arb.balls` read as this module's attributes
_BALLS_NAMES = frozenset({"ARB_BACKEND", "BALLS", "ArbInterval", "lower_float", "upper_float"})


def __getattr__(name: str):
    """``critera_arb.ARB_BACKEND`` (and the other names of :data:`_BALLS_NAMES`): the
    backend module's, imported on the first read (python-flint with it)."""
    if name in _BALLS_NAMES:
        return getattr(importlib.import_module("critera_arb.balls"), name)
    raise AttributeError(f"module 'critera_arb' has no attribute {name!r}")


def build_backend():
    """The arb backend (:data:`critera_arb.balls.ARB_BACKEND`), importing python-flint:
    the builder critera calls the first time the backend ``arb`` is asked for.  An
    ``ImportError`` (python-flint missing) reaches critera, which reports it naming this
    plugin (exit code 2)."""
    return importlib.import_module("critera_arb.balls").ARB_BACKEND


def _lazy_backends_supported() -> bool:
    """Whether this critera builds a backend registered by its ``build`` (older ones
    take only a built ``module``)."""
    return "build" in getattr(IntervalBackend, "__dataclass_fields__", {})


@hookimpl
def register_backends(register):
    if _lazy_backends_supported():
        register(IntervalBackend("arb", description=DESCRIPTION, build=build_backend))
    else:  # an older critera: the backend built now, as it needs
        register(IntervalBackend("arb", build_backend(), DESCRIPTION))
