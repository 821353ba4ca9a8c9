"""What the kernel's Python wrappers share: a function of the extension by name, and arrays
handed to it as C-contiguous float64 buffers (the extension reads them through the buffer
protocol and refuses any other layout)."""

from __future__ import annotations

import numpy as np

from . import kernel

F64 = np.float64


def function(name: str):
    """The extension's function ``name``, or None where the compiled path is off, the
    extension is not built, or this build has no such function."""
    k = kernel()
    return None if k is None else getattr(k, name, None)


def c_float64(a) -> np.ndarray:
    """``a`` as a C-contiguous float64 array: ``a`` itself where it is one, else a copy."""
    a = np.asarray(a)
    if a.dtype != F64 or not a.flags.c_contiguous:
        a = np.ascontiguousarray(a, dtype=F64)
    return a
