"""Installing the compiled kernel's passes into the numpy code that has a hook for them.

critera.intervals imports nothing above numpy, so its modules hold a hook (a module
attribute, None by default) that :func:`install` fills: the prepared forms' passes
(:data:`critera.intervals.trigforms.compiled_over`, ``compiled_over_rows``), interval addition and
multiplication (:data:`critera.intervals.arithmetic.compiled`) and the float steps on
arrays (:data:`critera.intervals.rounding.compiled_steps`, ``compiled_nudges``) and the
determinant kernels' interval product (:data:`critera.intervals.determinant.compiled_imul`)
and the midpoint-radius form (:data:`critera.intervals.matrix_products.compiled_mid_rad`),
the determinant enclosure, whole or its preconditioners and interval part
(:data:`critera.intervals.determinant.compiled_enclosure`, ``compiled_preconditioners``,
``compiled_tail``) and the
preconditioned Krawczyk solve (:data:`critera.intervals.linear_system.compiled_solve`).  Each installed function
follows ``CRITERA_KERNEL`` at every call (None on the numpy path: the numpy code runs).
:mod:`critera.kinematics.interval` calls :func:`install` when it is imported.
"""

from __future__ import annotations


def install() -> None:
    """Fill the hooks of critera.intervals with the kernel's passes (idempotent)."""
    from critera.intervals import (arithmetic, determinant, linear_system, matrix_products,
                                   rounding, trigforms)

    from .arith import det_mul, interval_op, mid_rad, nudges, steps
    from .det import enclosure, enclosure_tail, preconditioners
    from .forms import forms_over, forms_over_rows
    from .systems import solve

    trigforms.compiled_over = forms_over
    trigforms.compiled_over_rows = forms_over_rows
    arithmetic.compiled = interval_op
    rounding.compiled_steps = steps
    rounding.compiled_nudges = nudges
    determinant.compiled_imul = det_mul
    matrix_products.compiled_mid_rad = mid_rad
    determinant.compiled_tail = enclosure_tail
    linear_system.compiled_solve = solve
    determinant.compiled_preconditioners = preconditioners
    determinant.compiled_enclosure = enclosure
