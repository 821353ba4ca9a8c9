"""The cache on disk (critera.diskcache) and its one user, the grammars' parsers: a parser
read from the cache parses (and fails) exactly as one built from the grammar; a changed
grammar never meets a stale entry; a corrupt entry is ignored and rewritten; a cache folder
that cannot be written never fails a run; and a pose solve gives the same JSON with the
cache off, cold and warm."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from critera import diskcache
from critera.dsl import parser as dsl_parser

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def cache_dir(tmp_path, monkeypatch):
    d = tmp_path / "cache"
    monkeypatch.setenv(diskcache.ENV, str(d))
    dsl_parser.get_parser.cache_clear()
    yield d
    dsl_parser.get_parser.cache_clear()


def test_directory_follows_the_environment(monkeypatch, tmp_path):
    monkeypatch.delenv(diskcache.ENV, raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert diskcache.directory() == tmp_path / "critera"
    monkeypatch.setenv("XDG_CACHE_HOME", "relative/not/used")
    assert diskcache.directory() == Path(os.path.expanduser("~")) / ".cache" / "critera"
    for off in ("off", "0", "no", "FALSE"):
        monkeypatch.setenv(diskcache.ENV, off)
        assert diskcache.directory() is None
        assert diskcache.read("x") is None and diskcache.write("x", b"1") is False
    monkeypatch.setenv(diskcache.ENV, str(tmp_path / "here"))
    assert diskcache.directory() == tmp_path / "here"


def test_write_is_atomic_and_never_raises(cache_dir, tmp_path, monkeypatch):
    assert diskcache.read("entry") is None  # no folder yet
    assert diskcache.write("entry", b"abc")
    assert diskcache.read("entry") == b"abc"
    assert sorted(p.name for p in cache_dir.iterdir()) == ["entry"]  # no temporary left
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    monkeypatch.setenv(diskcache.ENV, str(blocker / "cache"))  # cannot be created
    assert diskcache.write("entry", b"abc") is False
    assert diskcache.read("entry") is None


def test_key_names_its_parts():
    assert diskcache.key("a", "b") != diskcache.key("ab")
    assert diskcache.key("a", b"b") == diskcache.key("a", "b")
    assert diskcache.key("a") != diskcache.key("b")


def _inputs():
    texts = [p.read_text() for p in sorted((ROOT / "criteria_files").glob("*.crit"))]
    texts += [p.read_text() for p in sorted((ROOT / "examples").rglob("*.crit"))]
    return texts


def _every_function_text():
    """A criterion that calls every DSL function of the default registry (each with its
    least number of arguments, all positive)."""
    from critera.api import default_registry

    table = default_registry().function_table()
    calls = []
    for name in sorted(table):
        n = max(table[name].min_args, 1)
        calls.append(f"{name}({', '.join(['abs(tau1) + 2'] * n)})")
    return "# every function\nm := " + " + ".join(calls) + ";\nm + abs(tau2)\n"


def _outcome(kind, text):
    try:
        tree = dsl_parser.get_parser(kind).parse(text)
        where = [(t.data, None if t.meta.empty else (t.meta.line, t.meta.column, t.meta.end_pos))
                 for t in tree.iter_subtrees_topdown()]
        return ("tree", tree.pretty(), where)
    except Exception as exc:  # noqa: BLE001 - the failure is compared too
        return ("error", type(exc).__name__, str(exc))


BAD = ["max(tau1, ", "tau1 +* 2", "x := ; tau1", "tau1 tau2", "(((", "tau1 # ok\n)"]


def test_a_cached_parser_parses_and_fails_as_a_built_one(cache_dir, monkeypatch):
    texts = _inputs() + [_every_function_text()] + BAD
    assert len(texts) > len(BAD) + 1
    kinds = ("criteria", "maple", "expression")
    built = {k: [_outcome(k, t) for t in texts] for k in kinds}
    assert sorted(p.name.split("-")[1] for p in cache_dir.iterdir()) == sorted(kinds)
    dsl_parser.get_parser.cache_clear()
    loaded = []
    real = dsl_parser._open_grammar
    monkeypatch.setattr(dsl_parser, "_open_grammar",
                        lambda *a: loaded.append(a) or real(*a))
    for k in kinds:
        assert [_outcome(k, t) for t in texts] == built[k], k
    assert loaded == []  # every parser came from the cache
    assert any(o[0] == "error" for o in built["criteria"])
    assert any(o[0] == "tree" for o in built["criteria"])


def test_the_criteria_are_the_same_from_a_cached_parser(cache_dir, monkeypatch):
    from critera.api import default_registry
    from critera.model.criteria_files import load_criterion

    reg = default_registry()
    files = sorted((ROOT / "criteria_files").glob("*.crit"))
    every = cache_dir.parent / "every.crit"
    every.write_text(_every_function_text())
    files.append(every)

    def exprs():
        return [(str(c.expr), c.symbols_used) for c in
                (load_criterion(f, reg) for f in files)]

    monkeypatch.setenv(diskcache.ENV, "off")
    dsl_parser.get_parser.cache_clear()
    off = exprs()
    monkeypatch.setenv(diskcache.ENV, str(cache_dir))
    for _ in range(2):  # cold (writes the entry), then warm (reads it)
        dsl_parser.get_parser.cache_clear()
        assert exprs() == off


def test_a_changed_grammar_makes_another_entry(cache_dir, monkeypatch):
    name = dsl_parser._cache_name("criteria")
    texts = dsl_parser._grammar_texts()
    monkeypatch.setattr(dsl_parser, "_grammar_texts", lambda: texts[:-1] + [texts[-1] + b" "])
    assert dsl_parser._cache_name("criteria") != name
    monkeypatch.undo()
    import lark

    monkeypatch.setattr(lark, "__version__", "0.0.0-other")
    assert dsl_parser._cache_name("criteria") != name


@pytest.mark.parametrize("junk", [b"", b"not a pickle", b"\x80\x05K\x01.", None])
def test_a_corrupt_entry_is_ignored_and_rewritten(cache_dir, junk):
    good = _outcome("criteria", "max(abs(tau1), 2*tau2)")
    name = dsl_parser._cache_name("criteria")
    entry = cache_dir / name
    if junk is None:  # a whole entry of another parser under this name
        dsl_parser.get_parser("maple")
        junk = (cache_dir / dsl_parser._cache_name("maple")).read_bytes()
    entry.write_bytes(junk)
    dsl_parser.get_parser.cache_clear()
    assert _outcome("criteria", "max(abs(tau1), 2*tau2)") == good
    assert entry.read_bytes() != junk  # rebuilt and stored again


def test_an_unwritable_cache_never_fails_a_parse(tmp_path, monkeypatch):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    monkeypatch.setenv(diskcache.ENV, str(blocker / "sub"))
    dsl_parser.get_parser.cache_clear()
    try:
        assert _outcome("criteria", "tau1")[0] == "tree"
    finally:
        dsl_parser.get_parser.cache_clear()


POSES = ["examples/paper/pose.toml", "examples/genhexkins/pose.toml",
         "examples/mm_hexapod/pose.toml", "examples/nategh2009/pose.toml"]


def _solve_json(problem, out, cache):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    env[diskcache.ENV] = cache
    r = subprocess.run([sys.executable, "-m", "critera", "solve", problem, "--quiet",
                        "--json", str(out)], cwd=ROOT, env=env, capture_output=True,
                       text=True, timeout=300)
    assert r.returncode in (0, 1), r.stderr
    data = json.loads(out.read_text())
    data.pop("elapsed_s", None)
    return r.returncode, data


@pytest.mark.parametrize("problem", [pytest.param(p, marks=() if i == 0 else pytest.mark.slow)
                                     for i, p in enumerate(POSES)])
def test_a_pose_solve_is_the_same_with_the_cache_off_cold_and_warm(problem, tmp_path):
    cache = tmp_path / "cache"
    out = tmp_path / "out.json"  # one name: the command line is in the provenance
    off = _solve_json(problem, out, "off")
    cold = _solve_json(problem, out, str(cache))
    assert any(p.name.startswith("lark-criteria-") for p in cache.iterdir())
    warm = _solve_json(problem, out, str(cache))
    assert cold == off
    assert warm == off


def test_the_plugins_functions_are_read_after_the_cached_parser(cache_dir):
    """The parse tables do not depend on the plugins (functions and quantities are looked up
    when the tree is built): with a warm cache, a function the registry lacks is refused
    and a quantity it lacks is unknown, as without the cache."""
    from critera.api import default_registry
    from critera.dsl import parse_criterion
    from critera.errors import InputError
    from critera.model.criteria_files import function_table, symbol_table

    reg = default_registry()
    table, symbols = dict(function_table(reg)), symbol_table(reg)
    text = "max(abs(tau1), sqrt(abs(tau2)))"

    def outcome(functions, syms):
        try:
            return str(parse_criterion(text, "<t>", syms, functions).expr)
        except InputError as exc:
            return str(exc)

    cases = [(table, symbols), ({k: v for k, v in table.items() if k != "sqrt"}, symbols),
             (table, {k: v for k, v in symbols.items() if k != "tau2"})]
    for warm in (False, True):
        dsl_parser.get_parser.cache_clear()
        got = [outcome(f, s) for f, s in cases]
        assert "unknown function 'sqrt'" in got[1] and "tau2" in got[2], got
        if warm:
            assert got == first
        first = got
