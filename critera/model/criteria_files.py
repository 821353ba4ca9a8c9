"""Criteria files (docs/formats.md, criteria files), and the registry's tables the DSL reads.

A criteria file is parsed with the quantities and functions of a
:class:`~critera.plugin.manager.Registry` that the caller passes:
:func:`symbol_table` and :func:`function_table` are the views of it the DSL takes
(MAPLE files and the ``[[compare]]`` expressions of problem files use them too).
"""

from __future__ import annotations

from pathlib import Path

from critera.model.problem import Criterion
from critera.model.tomlsource import read_text


def symbol_table(registry, names: tuple[str, ...] | None = None) -> dict:
    """``registry``'s symbol table (name or alias -> sympy Symbol), restricted to the
    quantities ``names`` (with their aliases) when given."""
    table = registry.symbols()
    if names is None:
        return table
    return {k: s for k, s in table.items() if s.name in names}


def function_table(registry) -> dict:
    """``registry``'s DSL functions: name or alias -> DSLFunction."""
    return registry.function_table()


def load_criterion(path: str | Path, registry) -> Criterion:
    """Parse a criteria file with every quantity and function of ``registry``.

    The parsed criterion's :class:`~critera.model.criterion_cache.CriterionForm` is kept in
    the cache on disk (:mod:`critera.model.criterion_cache`): a file read again with the
    same plugins is not parsed (no sympy, no grammar) but read back as a
    :class:`~critera.model.criterion_cache.DeferredCriterion`, which computes the same
    floats; an error in the file is never cached (it is parsed, and reported, every time).
    """
    from critera import diskcache
    import critera.model.criterion_cache as cc

    filename = str(path)
    text = read_text(Path(path), "criteria file")
    name = None
    if diskcache.directory() is not None:
        try:
            name = cc.entry_name(text, registry)
        except OSError:  # a source that cannot be read: parse, as without a cache
            name = None
    found = cc.read_entry(name) if name is not None else None
    if found is not None:
        return cc.DeferredCriterion(text, symbols_used=list(found.symbols_used),
                                    filename=filename, compiled=found, registry=registry)
    from critera.dsl import parse_criterion

    functions = function_table(registry)
    parsed = parse_criterion(text, filename, symbol_table(registry), functions)
    criterion = Criterion(
        text=text,
        expr=parsed.expr,
        symbols_used=parsed.symbols_used,
        filename=filename,
        definitions=dict(getattr(parsed, "definitions", {}) or {}),
    )
    compiled = cc.form_of_criterion(parsed.expr, parsed.symbols_used, functions)
    object.__setattr__(criterion, "compiled", compiled)
    if compiled is not None and name is not None:
        cc.write_entry(name, compiled)
    return criterion
