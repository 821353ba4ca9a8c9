"""A criteria file's compiled form, kept in the cache on disk so that a warm start reads no
sympy.

:class:`CriterionForm` is what the pose path reads of a parsed criterion: its compiler form
(:func:`critera.compiler.form_of`), the canonical names of the symbols it uses, its label
(sympy's printing of it), its DSL printing and its domain conditions
(:func:`critera.domain_conditions.condition_forms`).  It is plain data (tuples of strings
and integers), written with ``marshal`` into :mod:`critera.diskcache` under a key that hashes
everything the parse and the form depend on (:func:`entry_name`): the file's bytes,
critera's version, the sources of the DSL, the compiler, the domain conditions and this
module, the grammars, sympy's and Python's versions, and the loaded plugins (names,
versions, quantities and aliases, function tables).  A changed file or plugin set therefore
never meets a stale entry.

Guarantees: an entry carries a SHA-256 digest of its payload and a format tag; one that
does not check out or does not have the expected shape (corrupt bytes, another format
version, another program's file) reads as no entry, and the caller parses the file again
(and rewrites the entry).  A criterion built from an entry (:class:`DeferredCriterion`)
compiles to the same closures as the parsed one (:func:`critera.compiler.compile_form`), so
every float it computes is the same bit for bit; its sympy expression and definitions are
parsed from its text only when something asks for them.
"""

from __future__ import annotations

import hashlib
import marshal
import sys
from dataclasses import dataclass
from pathlib import Path

from critera import diskcache
from critera.model.problem import Criterion

__all__ = ["CriterionForm", "DeferredCriterion", "entry_name", "read_entry", "write_entry",
           "form_of_criterion"]

#: the entries' format: another value is not read
FORMAT = 1
_MAGIC = "critera-criterion"
_ROOT = Path(__file__).resolve().parents[1]  # critera/
#: the modules a parsed criterion and its form depend on (their sources are hashed)
_SOURCES = ("compiler.py", "domain_conditions.py", "model/criterion_cache.py",
            "model/criteria_files.py", "builtin/functions.py")


@dataclass(frozen=True)
class CriterionForm:
    """What the pose path reads of a parsed criterion, as plain data.

    ``form``: the compiler form of the expression; ``symbols_used``: the sorted canonical
    names of its symbols; ``label``: ``str(expr)``; ``dsl``: the expression in the DSL
    (:func:`critera.dsl.printer.dsl_str`); ``conditions``: its domain conditions,
    ``(kind, operation, words, form)`` each (:func:`critera.domain_conditions.from_forms`).
    """

    form: tuple
    symbols_used: tuple
    label: str
    dsl: str
    conditions: tuple


def form_of_criterion(expr, symbols_used, functions) -> CriterionForm | None:
    """The :class:`CriterionForm` of a parsed criterion (sympy), or None where the compiler
    cannot compile it (the error then comes where it always came: when it is compiled)."""
    from critera.compiler import CompileError, form_of
    from critera.domain_conditions import condition_forms
    from critera.dsl.printer import dsl_str

    try:
        return CriterionForm(form_of(expr, functions), tuple(str(s) for s in symbols_used),
                             str(expr), dsl_str(expr), condition_forms(expr, functions))
    except CompileError:
        return None


def _sources() -> list[bytes]:
    """The sources the parse and the form depend on: the DSL package, the modules of
    :data:`_SOURCES` and the grammars (by name)."""
    files = sorted((_ROOT / "dsl").glob("*.py")) + [_ROOT / s for s in _SOURCES]
    out = [b"%s\0%s" % (str(f.relative_to(_ROOT)).encode(), f.read_bytes()) for f in files]
    grammars = _ROOT / "grammars"
    if not grammars.is_dir():  # a source checkout: the top-level grammars/ folder
        grammars = _ROOT.parent / "grammars"
    out += [b"%s\0%s" % (f.name.encode(), f.read_bytes()) for f in sorted(grammars.glob("*.lark"))]
    return out


def _sympy_version() -> str:
    """sympy's version, read from its ``release.py`` without importing it."""
    import importlib.util

    spec = importlib.util.find_spec("sympy")
    if spec is None or not spec.origin:
        return "none"
    try:
        return (Path(spec.origin).parent / "release.py").read_text("utf-8")
    except OSError:
        return spec.origin


def _plugins(registry) -> str:
    """The plugin set a criterion is parsed against: every plugin's name and version, the
    quantities with their aliases, the DSL functions with theirs, their arities and the
    functions that build and name them (a plugin's code changed without a new version
    changes their bytecode, hence the key)."""
    def name(obj) -> str:  # its name and, for a function, a hash of its bytecode
        code = getattr(obj, "__code__", None)
        digest = hashlib.sha256(code.co_code).hexdigest()[:16] if code is not None else ""
        return f"{getattr(obj, '__qualname__', type(obj).__qualname__)}:{digest}"

    parts = [f"plugin {p.name} {p.version} {p.builtin}" for p in registry.plugins]
    parts += [f"quantity {q.name} {tuple(q.aliases)}" for q in registry.quantities.values()]
    for key, f in registry.function_table().items():
        parts.append(f"function {key} {f.name} {tuple(f.aliases)} {f.min_args} {f.max_args} "
                     f"{name(f.build)} {name(f.head) if f.head is not None else None}")
    return "\n".join(parts)


def entry_name(text: str, registry) -> str:
    """The name of the cache entry of a criteria file of ``text`` read against
    ``registry``: a hash of every input of the parse (the module's docstring)."""
    from critera import __version__

    parts = [f"format {FORMAT}", f"critera {__version__}", f"python {sys.version}",
             _sympy_version(), _plugins(registry), *_sources(), text]
    return f"criterion-{diskcache.key(*parts)}.marshal"


def write_entry(name: str, cf: CriterionForm) -> bool:
    """Store ``cf`` as entry ``name`` (False where it cannot be written or marshalled)."""
    try:
        payload = marshal.dumps((_MAGIC, FORMAT, cf.form, cf.symbols_used, cf.label, cf.dsl,
                                 cf.conditions))
    except (ValueError, TypeError):  # too deep, or a value marshal does not write
        return False
    return diskcache.write(name, hashlib.sha256(payload).digest() + payload)


def read_entry(name: str) -> CriterionForm | None:
    """The :class:`CriterionForm` of entry ``name``, or None where there is none or it does
    not check out (digest, format tag, shape)."""
    data = diskcache.read(name)
    if data is None or len(data) < 33:
        return None
    digest, payload = data[:32], data[32:]
    if hashlib.sha256(payload).digest() != digest:
        return None
    try:
        v = marshal.loads(payload)
    except (ValueError, EOFError, TypeError):
        return None
    if not (isinstance(v, tuple) and len(v) == 7 and v[0] == _MAGIC and v[1] == FORMAT):
        return None
    _, _, form, used, label, dsl, conds = v
    if not (isinstance(form, tuple) and isinstance(used, tuple) and isinstance(label, str)
            and isinstance(dsl, str) and isinstance(conds, tuple)
            and all(isinstance(c, tuple) and len(c) == 4 for c in conds)):
        return None
    return CriterionForm(form, used, label, dsl, conds)


class _Parsed:
    """A criteria file's text parsed again with ``registry``, once, when asked."""

    def __init__(self, text: str, filename: str, registry):
        self.text, self.filename, self.registry, self.value = text, filename, registry, None

    def get(self):
        if self.value is None:
            from critera.dsl import parse_criterion

            # the tables critera.model.criteria_files.load_criterion parses with
            self.value = parse_criterion(self.text, self.filename, self.registry.symbols(),
                                         self.registry.function_table())
        return self.value


class _FromParse:
    """A :class:`DeferredCriterion` attribute given to ``__init__`` or parsed when read."""

    def __set_name__(self, owner, name):
        self.name, self.slot = name, "_" + name

    def __get__(self, obj, objtype=None):
        if obj is None:
            return self
        d = obj.__dict__
        if self.slot not in d:
            parsed = d["_parsed"].get()
            value = parsed.expr if self.name == "expr" else dict(parsed.definitions or {})
            d[self.slot] = value
        return d[self.slot]

    def __set__(self, obj, value):
        if value is not _LATER:
            obj.__dict__[self.slot] = value


_LATER = object()


def _criterion(text, expr, symbols_used, filename, definitions, compiled):
    c = Criterion(text, expr, symbols_used, filename, definitions)
    object.__setattr__(c, "compiled", compiled)
    return c


class DeferredCriterion(Criterion):
    """A :class:`Criterion` read from the cache: ``compiled`` is its entry's form, and
    ``expr`` and ``definitions`` are parsed from ``text`` (with the registry it was read
    against) the first time they are read.  It compares, copies (``dataclasses.replace``:
    the copy has no ``compiled``) and pickles (as a plain :class:`Criterion`) like one."""

    expr = _FromParse()
    definitions = _FromParse()

    def __init__(self, text, expr=_LATER, symbols_used=(), filename=None, definitions=_LATER,
                 *, compiled=None, registry=None):
        object.__setattr__(self, "_parsed", _Parsed(text, str(filename), registry))
        super().__init__(text, expr, symbols_used, filename, definitions)
        object.__setattr__(self, "compiled", compiled)

    def __reduce__(self):
        return (_criterion, (self.text, self.expr, self.symbols_used, self.filename,
                             self.definitions, self.compiled))
