"""Expressions printed in the DSL's spelling (``Pi``, ``E``, ``abs``, ``58.5``).

What is printed parses back to the same expression (``parse(dsl_str(e)) == e``, tested on
random expressions); sympy's own ``str`` writes ``Abs``, ``pi`` and ``117/2``.
"""

from __future__ import annotations

from decimal import Decimal, localcontext

from sympy.printing.str import StrPrinter


class DSLPrinter(StrPrinter):
    """sympy's printer with the DSL's names; a rational with a finite decimal form (and
    at most 20 decimals) is written as a decimal: 117/2 as 58.5."""

    def _print_Pi(self, expr):
        return "Pi"

    def _print_Exp1(self, expr):
        return "E"

    def _print_Abs(self, expr):
        return f"abs({self._print(expr.args[0])})"

    def _print_Rational(self, expr):
        q = int(expr.q)
        k = 0
        while q % 2 == 0 or q % 5 == 0:
            q //= 2 if q % 2 == 0 else 5
            k += 1
        if q != 1 or k > 20:
            return super()._print_Rational(expr)
        with localcontext() as ctx:  # exact: p / (2^a 5^b) has at most len(p) + 3k digits
            ctx.prec = len(str(abs(int(expr.p)))) + 3 * k + 5
            text = f"{Decimal(int(expr.p)) / Decimal(int(expr.q)):f}"
        return text.rstrip("0").rstrip(".") if "." in text else text


def dsl_str(expr) -> str:
    """``expr`` written in the DSL."""
    return DSLPrinter().doprint(expr)
