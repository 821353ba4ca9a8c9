"""The compiler: a sympy expression into vectorised point and interval functions.

It sits above the interval layer (it calls a backend's operations by name, and
:mod:`critera.domain_conditions` lists an expression's domain conditions) and
beside the DSL (whose printer words the conditions).

``compile_expression(expr, functions)`` walks the sympy tree once into a *form*
(:func:`form_of`: nested tuples of strings and integers, which ``marshal`` writes and the
cache on disk keeps) and builds a tree of closures from it (:func:`compile_form`, which
needs no sympy: a criterion read from the cache is compiled without importing it).  Calling the result evaluates the whole expression for every
pose (point mode, float arrays) or every box (interval mode) in one pass: one
array operation per node, never a Python loop over poses or boxes.

The interval function is rigorous whenever the backend is: constants are
enclosed exactly (rationals, π, e), and every node maps to a rigorous backend
operation, so the result contains the value of the expression at every point
of every box.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Any, Callable, Mapping

import numpy as np

from critera.errors import CriteraError
from critera.intervals.fpstate import quiet

Env = Mapping[str, Any]


class CompileError(CriteraError):
    """An expression uses a construct the compiler has no implementation for."""


@dataclass
class CompiledExpression:
    """A sympy expression compiled for point and interval evaluation.

    ``point(env)``: ``env`` maps each name of ``symbols`` to a float array; the
    result is a float array (broadcast of the inputs).
    ``interval(env, backend)``: ``env`` maps names to intervals of ``backend``;
    the result encloses the expression over every box.
    """

    expr: Any  # None when compiled from a form alone
    symbols: tuple[str, ...]
    _point: Callable[[Env], Any]
    _interval: Callable[[Env, Any], Any]
    #: the form it was compiled from (:func:`form_of`)
    form: Any = None

    def point(self, env: Env):
        with quiet():
            return self._point(env)

    def interval(self, env: Env, backend):
        with quiet():
            return self._interval(env, backend)


def compile_expression(expr, functions: Mapping[str, Any] | None = None) -> CompiledExpression:
    """Compile ``expr`` (a sympy expression, or an exact number: ``int``, ``Fraction``);
    ``functions`` (name -> DSLFunction) supplies plugin heads.  The same closures as
    :func:`compile_form` of :func:`form_of` ``expr``: it is that."""
    return compile_form(form_of(expr, functions), functions, expr)


def compile_form(form, functions: Mapping[str, Any] | None = None, expr=None) -> CompiledExpression:
    """Compile a form (:func:`form_of`: nested tuples of str and int, what the cache on disk
    keeps of a criterion) into its point and interval closures, without sympy.

    Guarantee: the closures of a form are those ``form_of``'s walk of the sympy tree
    describes, node for node and argument for argument, so a form read back from the
    cache computes the same floats, bit for bit, as the expression it was written from.
    ``functions``: name (or alias) -> DSLFunction, for the ``call`` nodes (plugin heads).
    """
    plugins = dict(functions or {})
    point = _build(form, _POINT, plugins, "point")
    interval = _build(form, _INTERVAL, plugins, "interval")
    return CompiledExpression(expr, form_symbols(form), point, interval, form)


# Each op table maps a node kind to a function building a closure from the
# closures of the children.  Point closures take env; interval closures take
# (env, backend).


def _p_const(value: Fraction | str):
    if value == "pi":
        v = np.pi
    elif value == "E":
        v = np.e
    else:
        try:
            v = float(value)
        except OverflowError:  # a rational beyond the float range (1e400)
            v = np.inf if value > 0 else -np.inf
    return lambda env: v


def _i_const(value: Fraction | str):
    def f(env, B):
        if value == "pi":
            return B.pi()
        if value == "E":
            return B.e()
        return B.constant(value)

    return f


def _p_symbol(name):
    return lambda env: env[name]


def _i_symbol(name):
    return lambda env, B: env[name]


def _p_nary(op):
    def build(children):
        def f(env):
            acc = children[0](env)
            for c in children[1:]:
                acc = op(acc, c(env))
            return acc

        return f

    return build


def _i_nary(opname):
    def build(children):
        def f(env, B):
            acc = children[0](env, B)
            for c in children[1:]:
                acc = getattr(B, opname)(acc, c(env, B))
            return acc

        return f

    return build


def _p_unary(fn):
    return lambda children: (lambda env, c=children[0]: fn(c(env)))


def _i_unary(opname):
    return lambda children: (lambda env, B, c=children[0]: getattr(B, opname)(c(env, B)))


def _p_variadic(fn):
    return lambda children: (lambda env: fn([c(env) for c in children]))


def _i_variadic(opname):
    return lambda children: (lambda env, B: getattr(B, opname)(*[c(env, B) for c in children]))


_POINT = {
    "const": _p_const,
    "symbol": _p_symbol,
    "add": _p_nary(np.add),
    "mul": _p_nary(np.multiply),
    "neg": _p_unary(np.negative),
    "pown": lambda child, n: (lambda env: np.power(child(env), float(n))),
    "sqrt": _p_unary(np.sqrt),
    "pow": lambda base, exp: (lambda env: np.power(base(env), exp(env))),
    "abs": _p_unary(np.abs),
    "exp": _p_unary(np.exp),
    "log": _p_unary(np.log),
    "sin": _p_unary(np.sin),
    "cos": _p_unary(np.cos),
    "tan": _p_unary(np.tan),
    "atan": _p_unary(np.arctan),
    "max": _p_variadic(lambda xs: np.maximum.reduce(np.broadcast_arrays(*xs))),
    "min": _p_variadic(lambda xs: np.minimum.reduce(np.broadcast_arrays(*xs))),
}

_INTERVAL = {
    "const": _i_const,
    "symbol": _i_symbol,
    "add": _i_nary("add"),
    "mul": _i_nary("mul"),
    "neg": _i_unary("neg"),
    "pown": lambda child, n: (lambda env, B: B.pown(child(env, B), int(n))),
    "sqrt": _i_unary("sqrt"),
    "pow": lambda base, exp: (lambda env, B: B.pow(base(env, B), exp(env, B))),
    "abs": _i_unary("abs"),
    "exp": _i_unary("exp"),
    "log": _i_unary("log"),
    "sin": _i_unary("sin"),
    "cos": _i_unary("cos"),
    "tan": _i_unary("tan"),
    "atan": _i_unary("atan"),
    "max": _i_variadic("max"),
    "min": _i_variadic("min"),
}

# The derivatives sympy writes for abs, Max and Min: sign(g) and Heaviside(g).  Over
# an interval of g that contains 0 they enclose every one-sided derivative ([-1, 1],
# [0, 1]), so a mean-value form built on them holds for these Lipschitz functions
# (f(b) - f(a) is the integral of the derivative, which exists almost everywhere).
# The values are exact: no rounding is involved.
#              (below 0, at 0 (hull of one-sided values), above 0)
_STEPS = {"sign": ((-1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)),
          "Heaviside": ((0.0, 0.0), (0.0, 1.0), (1.0, 1.0))}


def _p_step(table, child):
    below, _, above = table

    def f(env):
        x = np.asarray(child(env), float)
        out = np.where(x > 0, above[0], np.where(x < 0, below[0], 0.5 * (below[0] + above[0])))
        return np.where(np.isnan(x), np.nan, out)

    return f


def _i_step(table, child):
    (b_lo, b_hi), (z_lo, z_hi), (a_lo, a_hi) = table

    def f(env, B):
        iv = child(env, B)
        lo, hi = np.asarray(iv.lo, float), np.asarray(iv.hi, float)
        pos, neg = lo > 0, hi < 0  # nan bounds: neither (the hull of every value)
        out_lo = np.where(pos, a_lo, np.where(neg, b_lo, z_lo))
        out_hi = np.where(pos, a_hi, np.where(neg, b_hi, z_hi))
        return B.interval(out_lo, out_hi)

    return f


_POINT["step"] = _p_step
_INTERVAL["step"] = _i_step

_UNARY_HEADS = {
    "Abs": "abs",
    "exp": "exp",
    "log": "log",
    "sin": "sin",
    "cos": "cos",
    "tan": "tan",
    "atan": "atan",
}


def form_of(expr, functions: Mapping[str, Any] | None = None):
    """The form of the sympy expression ``expr`` (or an exact number: ``int``, ``Fraction``):
    one walk of its tree, each node as :func:`compile_form` reads it.  Raises
    :class:`CompileError` for a construct the compiler has no implementation for."""
    if isinstance(expr, (int, Fraction)) and not isinstance(expr, bool):
        q = Fraction(expr)
        return ("const", (q.numerator, q.denominator))
    import sympy  # here: compiling a form needs no sympy

    plugin_heads: dict = {}
    for name, f in (functions or {}).items():
        if f.head is not None:
            plugin_heads[f.head] = name  # the last record of a head, as the compiler took
    steps = {sympy.sign: "sign", sympy.Heaviside: "Heaviside"}
    unary = {getattr(sympy, k): v for k, v in _UNARY_HEADS.items()}
    half = sympy.Rational(1, 2)

    def rec(e):
        if e.is_Rational:
            return ("const", (int(e.p), int(e.q)))
        if e is sympy.pi:
            return ("const", "pi")
        if e is sympy.E:
            return ("const", "E")
        if e.is_Symbol:
            return ("symbol", e.name)
        if e.is_Add:
            return ("add", tuple(rec(a) for a in e.args))
        if e.is_Mul:
            args = list(e.args)
            if args[0] == -1:
                rest = args[1:]
                inner = rec(rest[0]) if len(rest) == 1 else ("mul", tuple(rec(a) for a in rest))
                return ("neg", (inner,))
            return ("mul", tuple(rec(a) for a in args))
        if e.is_Pow:
            base, ex = e.args
            if ex.is_Integer:
                return ("pown", rec(base), int(ex))
            if ex == half:
                return ("sqrt", (rec(base),))
            return ("pow", rec(base), rec(ex))
        if e.func in unary:
            return (unary[e.func], (rec(e.args[0]),))
        if e.func in steps:  # only from sympy.diff of abs, Max, Min
            return ("step", steps[e.func], rec(e.args[0]))
        if e.func is sympy.Max:
            return ("max", tuple(rec(a) for a in e.args))
        if e.func is sympy.Min:
            return ("min", tuple(rec(a) for a in e.args))
        if e.func in plugin_heads:
            return ("call", plugin_heads[e.func], tuple(rec(a) for a in e.args))
        raise CompileError(f"cannot compile {type(e).__name__} in expression {e}")

    return rec(expr)


def form_symbols(form) -> tuple[str, ...]:
    """The sorted names of the symbols ``form`` reads (its expression's free symbols)."""
    names: set[str] = set()
    stack = [form]
    while stack:
        node = stack.pop()
        op = node[0]
        if op == "symbol":
            names.add(node[1])
        elif op in ("pown", "step"):
            stack.append(node[1] if op == "pown" else node[2])
        elif op == "pow":
            stack.extend(node[1:])
        elif op == "call":
            stack.extend(node[2])
        elif op != "const":
            stack.extend(node[1])
    return tuple(sorted(names))


def _build(form, ops, plugins, mode):
    """Closure evaluating ``form`` in ``mode`` ('point' or 'interval'); ``plugins``: name ->
    DSLFunction of the ``call`` nodes."""

    def rec(node):
        op = node[0]
        if op == "const":
            v = node[1]
            return ops["const"](v if isinstance(v, str) else Fraction(v[0], v[1]))
        if op == "symbol":
            return ops["symbol"](node[1])
        if op == "pown":
            return ops["pown"](rec(node[1]), node[2])
        if op == "pow":
            return ops["pow"](rec(node[1]), rec(node[2]))
        if op == "step":
            return ops["step"](_STEPS[node[1]], rec(node[2]))
        if op == "call":
            f = plugins.get(node[1])
            if f is None:
                raise CompileError(f"cannot compile the function '{node[1]}': no loaded plugin "
                                   "registers it")
            children = [rec(a) for a in node[2]]
            if mode == "point":
                return lambda env: f.point(*[c(env) for c in children])
            return lambda env, B: f.interval(B, *[c(env, B) for c in children])
        if op in ops:
            return ops[op]([rec(a) for a in node[1]])
        raise CompileError(f"cannot compile the node '{op}'")

    return rec(form)
