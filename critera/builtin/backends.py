"""Built-in interval backend: vectorised numpy intervals with outward rounding."""

from critera.plugin.hookspecs import hookimpl
from critera.plugin.specs import IntervalBackend


@hookimpl
def register_backends(register):
    from critera.intervals.backend import NUMPY_BACKEND

    register(IntervalBackend("numpy", NUMPY_BACKEND, "numpy float64 intervals, outward rounded"))
