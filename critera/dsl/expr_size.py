"""Size limits of an expression: :data:`MAX_EXPR_NODES`, :func:`expression_size` (the
size of an expression as a tree, once the definitions are substituted) and
:func:`check_size`, which refuses a larger one with a message.
"""

from __future__ import annotations

from typing import Any

from critera.dsl.namespace import Namespace

#: Largest expression accepted, counted as a tree once definitions are substituted.
MAX_EXPR_NODES = 100_000


def expression_size(expr, limit: int = MAX_EXPR_NODES) -> int:
    """Size of ``expr`` as a tree (shared subexpressions counted every time).

    Computed over the DAG with a memo, so it is cheap even when the tree is
    huge; stops early once above ``limit``.
    """
    memo: dict[Any, int] = {}
    stack = [(expr, False)]
    while stack:
        e, done = stack.pop()
        if e in memo:
            continue
        args = e.args
        if not args:
            memo[e] = 1
            continue
        if done:
            size = 1 + sum(memo[a] for a in args)
            memo[e] = size
            if size > limit:
                return size
        else:
            stack.append((e, True))
            stack.extend((a, False) for a in args if a not in memo)
    return memo[expr]


def check_size(ns: Namespace, expr, line: int | None, column: int | None) -> None:
    size = expression_size(expr)
    if size > MAX_EXPR_NODES:
        raise ns.error(
            f"the expression is too large (more than {MAX_EXPR_NODES} operations once "
            "the definitions are substituted)",
            line, column,
        )

