"""Exact numbers of the input files: TOML numbers as the rationals written, angles as exact
rational multiples of π, and their short printing.

The rationals are fractions (``Fraction``) where the pose path reads them (:func:`exact_fraction`,
:func:`reduce_degrees_fraction`: no sympy) and sympy numbers where a sympy expression is
built (:func:`exact_rational`, :func:`angle_to_radians`); both are the same values.
"""

from __future__ import annotations

import math
from fractions import Fraction
from typing import Any


def _number(v: Any):
    """A TOML number as an exact rational (a ``Fraction``): ints as they are, floats as the
    decimal the user wrote (``100.5`` -> 201/2, ``0.1`` -> 1/10); a sympy number stays one
    (a ``sympy.Float`` becomes the rational of its decimal).

    Never a float: the compiler encloses exact rationals rigorously and refuses floats,
    whose value it could not certify.
    """
    if hasattr(v, "is_Float"):  # a sympy number (every sympy object has the flag)
        if v.is_Float:
            return exact_rational(float(v))
        return v
    return exact_fraction(v)


def exact_fraction(value: float) -> Fraction:
    """The decimal number the user wrote (``0.1`` -> 1/10), exactly, as a ``Fraction``
    (the value of :func:`exact_rational`, without sympy)."""
    if isinstance(value, int) and not isinstance(value, bool):
        return Fraction(value)
    return Fraction(repr(float(value)))


def exact_rational(value: float):
    """The decimal number the user wrote (``0.1`` -> 1/10), exactly (a sympy Rational)."""
    import sympy

    if isinstance(value, int) and not isinstance(value, bool):
        return sympy.Integer(value)
    return sympy.Rational(repr(float(value)))


def degrees_to_radians(value: float):
    """``value`` degrees as the exact sympy expression ``value·π/180`` (no reduction:
    for rates and other quantities that are not angles of a pose)."""
    import sympy

    return exact_rational(value) * sympy.pi / 180


def reduce_degrees_fraction(value: float) -> Fraction:
    """:func:`reduce_degrees` as a ``Fraction`` (the same rational, without sympy)."""
    r = exact_fraction(value) % 360
    return r - 360 if r > 180 else r


def reduce_degrees(value: float):
    """The angle ``value`` degrees reduced exactly into (−180, 180]: a rational ≡ value (mod 360).

    ``value`` is read as the decimal the user wrote (like :func:`exact_rational`) and
    reduced in exact arithmetic, so ``1e15`` gives 280 − 360 = −80 exactly.  Reducing
    after a conversion to floating-point radians would certify another pose: the
    float nearest 1e15·π/180 is off by about 1e-3 rad.
    """
    r = exact_rational(value) % 360
    return r - 360 if r > 180 else r


def angle_to_radians(value: float):
    """A pose angle of ``value`` degrees as the exact expression ``r·π/180``, with
    ``r = reduce_degrees(value)``: the same rotation, reduced without rounding."""
    import sympy

    return reduce_degrees(value) * sympy.pi / 180


def angle_to_radians_float(value: float) -> float:
    """:func:`angle_to_radians` as the nearest float (error ≤ 1 ulp of a number ≤ π).

    Fast for the angles of large pose tables: ``math.radians`` directly when
    ``|value| ≤ 180`` (one rounding of a product of two floats, each within half an ulp).
    """
    if abs(value) <= 180:
        return math.radians(value)
    return float(angle_to_radians(value))


def format_number(value: float) -> str:
    """Short human form of a number: 10.0 -> '10', 0.5 -> '0.5'."""
    f = float(value)
    if f.is_integer() and abs(f) < 1e15:
        return str(int(f))
    return repr(f)
