"""The built-in functions of criteria and MAPLE files (docs/formats.md, criteria files).

``BUILTIN_FUNCTIONS`` is a list of :class:`critera.plugin.specs.DSLFunction`;
:mod:`critera.builtin.functions` registers it through the plugin hook.  Every
``build`` returns an expression whose head the compiler knows (Max, Min, Abs,
Pow, exp, log, sin, cos, tan, atan), so none needs ``point``/``interval``.

``build`` may raise :class:`DSLValueError`; the parser reports its message at
the function's name.  Powers go through :func:`checked_pow`, which refuses
exponents that would make sympy compute astronomically large exact numbers
(``9^9^9`` would otherwise hang).
"""

from __future__ import annotations

from typing import Iterable, Mapping

from critera.plugin.specs import DSLFunction

#: Largest |exponent| accepted when the exponent is a rational number.
MAX_EXPONENT = 10_000
#: Largest size (bits of numerator plus denominator) of an exact number; this
#: keeps every integer printable (Python refuses str() of ints over 4300 digits).
MAX_NUMBER_BITS = 14_000
#: Largest (bits of a number) × (denominator of a fractional exponent): sympy
#: factors the number (raised to the numerator) to simplify a root, which can take
#: minutes for a few hundred digits (``(10^80+7)^(-20/149)``).
MAX_ROOT_BITS = 2048


class DSLValueError(ValueError):
    """A user-facing problem found while building an expression."""


def number_bits(expr) -> int:
    """A cheap estimate of the bits of the exact numbers at the top of ``expr``."""
    if expr.is_Rational:
        return int(expr.p).bit_length() + int(expr.q).bit_length()
    if expr.is_Pow:
        base, exp = expr.args
        if base.is_Rational and exp.is_Rational:
            bits = number_bits(base) * abs(exp)
            return max(1, int(bits)) if bits else 0
        return 0
    if expr.is_Mul:
        return sum(number_bits(a) for a in expr.args)
    return 0


def checked_pow(base, exponent):
    """``base ** exponent``, refusing powers sympy could not evaluate in reasonable time."""
    import sympy

    check_pow(base, exponent)
    return sympy.Pow(base, exponent)


def check_pow(base, exponent) -> None:
    """Raise :class:`DSLValueError` where ``base ** exponent`` would take sympy too long."""
    import sympy

    if exponent.is_Rational:
        if abs(exponent) > MAX_EXPONENT:
            raise DSLValueError(
                f"the exponent {exponent} is too large (at most {MAX_EXPONENT} in absolute value)"
            )
        bits = number_bits(base)
        if bits and bits * abs(exponent) > MAX_NUMBER_BITS:
            raise DSLValueError(
                "this power is too large to compute exactly "
                f"(more than {MAX_NUMBER_BITS} bits)"
            )
        if exponent.q > MAX_EXPONENT and bits:
            raise DSLValueError(
                f"the exponent {exponent} has too large a denominator for a numeric base"
            )
        if exponent.q > 1 and bits * exponent.q > MAX_ROOT_BITS:
            raise DSLValueError(
                f"this root of a number is too costly to compute exactly (the number's bits "
                f"times the exponent's denominator {exponent.q} exceed {MAX_ROOT_BITS})"
            )
    elif base.is_number and base not in (sympy.S.Zero, sympy.S.One, sympy.S.NegativeOne):
        # sympy may split the number out of the exponent (2^(10^300 + p) squared
        # becomes 2^(2*10^300) * 2^(2p)) and compute that power exactly
        for part in (exponent.as_coeff_Add()[0], exponent.as_coeff_Mul()[0]):
            if part.is_Rational and abs(part) > MAX_EXPONENT:
                raise DSLValueError(
                    f"the number {part} in the exponent is too large (at most "
                    f"{MAX_EXPONENT} in absolute value)"
                )


def _sqr(x):
    import sympy

    return checked_pow(x, sympy.Integer(2))


def _pow(x, n):
    return checked_pow(x, n)


def _sqrt(x):
    import sympy

    return checked_pow(x, sympy.Rational(1, 2))


def _head(name: str):
    """A ``build`` calling sympy's ``name`` (sympy is imported when it is first called:
    registering the built-in functions needs none)."""
    def build(*args):
        import sympy

        return getattr(sympy, name)(*args)

    build.__name__ = build.__qualname__ = f"sympy.{name}"
    return build


def _minmax(clsname: str, pick):
    """Max/Min without sympy's pairwise argument pruning.

    sympy's evaluating ``Max`` compares every pair of arguments through the
    assumptions system, which takes seconds for a few dozen symbolic
    arguments.  Here nested calls are flattened, duplicates dropped and the
    rational arguments folded into one; the result is an unevaluated
    ``Max``/``Min`` (or the single remaining argument).
    """

    def build(*args):
        import sympy

        cls = getattr(sympy, clsname)
        flat = []
        for a in args:
            flat.extend(a.args if isinstance(a, cls) else (a,))
        rationals = [a for a in flat if a.is_Rational]
        others = [a for a in flat if not a.is_Rational]
        if rationals:
            others.append(pick(rationals))
        return cls(*others, evaluate=False)

    build.__name__ = build.__qualname__ = f"{clsname}_flat"
    return build


BUILTIN_FUNCTIONS: list[DSLFunction] = [
    DSLFunction("Max", 1, None, _minmax("Max", max),
                "the largest of its arguments", aliases=("max",)),
    DSLFunction("Min", 1, None, _minmax("Min", min),
                "the smallest of its arguments", aliases=("min",)),
    DSLFunction("abs", 1, 1, _head("Abs"), "absolute value"),
    DSLFunction("sqrt", 1, 1, _sqrt, "square root"),
    DSLFunction("sqr", 1, 1, _sqr, "square, sqr(x) = x^2"),
    DSLFunction("exp", 1, 1, _head("exp"), "exponential"),
    DSLFunction("log", 1, 1, _head("log"), "natural logarithm", aliases=("ln",)),
    DSLFunction("sin", 1, 1, _head("sin"), "sine (radians)"),
    DSLFunction("cos", 1, 1, _head("cos"), "cosine (radians)"),
    DSLFunction("tan", 1, 1, _head("tan"), "tangent (radians)"),
    DSLFunction("atan", 1, 1, _head("atan"), "arc tangent (radians)"),
    DSLFunction("pow", 2, 2, _pow, "power, pow(x, n) = x^n"),
]


def function_table(functions: Iterable[DSLFunction] | Mapping[str, DSLFunction] | None = None
                   ) -> dict[str, DSLFunction]:
    """name or alias -> DSLFunction, from a list of records or a mapping.

    ``None`` gives the built-in functions.  A mapping's own keys are kept and
    the records' aliases added where free.
    """
    if functions is None:
        functions = BUILTIN_FUNCTIONS
    out: dict[str, DSLFunction] = {}
    if isinstance(functions, Mapping):
        out.update(functions)
        records = list(functions.values())
    else:
        records = list(functions)
        for f in records:
            out.setdefault(f.name, f)
    for f in records:
        for a in f.aliases:
            out.setdefault(a, f)
    return out
