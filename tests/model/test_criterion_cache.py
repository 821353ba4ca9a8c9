"""The criterion's cache on disk (critera.model.criterion_cache) and the pose path without
sympy: a criterion read back from the cache computes the same floats, bit for bit, as the
one parsed with sympy (point values and enclosures, its domain conditions too); an entry
that does not load is ignored and written again; a changed file or plugin set never meets
a stale entry; errors are never cached; the degree laws and pose angles are the ones sympy
gives."""

from __future__ import annotations

import dataclasses
import pickle
from pathlib import Path

import numpy as np
import pytest
import sympy

import critera.model.angle_floats as angle_floats
import critera.model.criterion_cache as cc
from critera import diskcache
from critera.compiler import compile_expression, compile_form, form_of
from critera.domain_conditions import conditions, from_forms
from critera.errors import InputError
from critera.model.criteria_files import load_criterion
from critera.model.problem import AngleLaw, CompareLaw, Criterion, angle_to_radians
from critera.plugin.manager import load_plugins
from critera.plugin.specs import DSLFunction

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = sorted((ROOT / "criteria_files").glob("*.crit"))
#: every DSL function and alias, the constants, divisions, roots and powers
EVERY_FUNCTION = """# every function of the DSL
a := Max(abs(tau1), max(tau2, -tau3, 2), sqr(tau4)) - Min(tau5, min(tau6, 1/3));
b := sqrt(abs(rho1)) + exp(-abs(tau1)/1000) + log(rho2) + ln(rho3 + 1);
c := sin(phi) * cos(psi + Pi/7) + tan(theta/3) + atan(tau2) + pow(rho4, 3) + rho5^(-2);
d := (abs(rho6) + 1)^(2/3) + abs(tau3)^(-1/2) + E^(det/1e12) + 2^(tau4/1000) + 0.1*x - y/7;
a + b + c + d + z^2 + rho1^tau1
"""


@pytest.fixture
def cache_dir(tmp_path, monkeypatch):
    d = tmp_path / "cache"
    monkeypatch.setenv(diskcache.ENV, str(d))
    monkeypatch.setattr(angle_floats, "_table", None)
    return d


@pytest.fixture(scope="module")
def registry():
    return load_plugins()


def _files(tmp_path):
    every = tmp_path / "every.crit"
    every.write_text(EVERY_FUNCTION)
    return [*SHIPPED, every]


def _bits(a) -> np.ndarray:
    return np.ascontiguousarray(np.asarray(a, float)).view(np.int64)


def _same_floats(f, g, names, B, rng, n=400):
    """``f`` and ``g`` (compiled expressions) give the same floats, bit for bit, at random
    points and over random boxes (special values among them)."""
    special = np.array([0.0, -0.0, 1.0, -1.0, 1e-300, 1e300, np.inf, -np.inf, np.nan])
    env, ienv = {}, {}
    for k in names:
        x = rng.normal(0, 10.0 ** rng.integers(-3, 4), n)
        x[:special.size] = rng.permutation(special)
        env[k] = x
        w = np.abs(rng.normal(0, 1, n)) * 10.0 ** rng.integers(-6, 2, n)
        w[:3] = 0.0
        lo, hi = np.minimum(x, x + w), np.maximum(x, x + w)
        lo[np.isnan(lo)], hi[np.isnan(hi)] = -1.0, 1.0
        ienv[k] = B.interval(lo, hi)
    with np.errstate(all="ignore"):
        assert np.array_equal(_bits(f.point(env)), _bits(g.point(env)))
        a, b = f.interval(ienv, B), g.interval(ienv, B)
    assert np.array_equal(_bits(a.lo), _bits(b.lo)) and np.array_equal(_bits(a.hi), _bits(b.hi))


def test_a_cached_criterion_computes_the_same_floats(cache_dir, tmp_path, registry):
    rng = np.random.default_rng(7)
    B = registry.backend("numpy")
    funcs = registry.function_table()
    for path in _files(tmp_path):
        parsed = load_criterion(path, registry)
        assert type(parsed) is Criterion and parsed.compiled is not None, path
        cached = load_criterion(path, registry)
        assert isinstance(cached, cc.DeferredCriterion) and "_expr" not in cached.__dict__
        assert cached.compiled == parsed.compiled and cached.symbols_used == parsed.symbols_used
        from_sympy = compile_expression(parsed.expr, funcs)
        from_cache = compile_form(cached.compiled.form, funcs)
        assert from_cache.symbols == from_sympy.symbols
        _same_floats(from_sympy, from_cache, from_sympy.symbols, B, rng)
        old, new = conditions(parsed.expr, funcs), from_forms(cached.compiled.conditions, funcs)
        assert [(c.kind, c.operation, c.words) for c in old] == \
            [(c.kind, c.operation, c.words) for c in new]
        for c_old, c_new in zip(old, new):
            _same_floats(c_old.compiled, c_new.compiled, c_old.compiled.symbols, B, rng)
        assert str(cached) == str(parsed.expr)
        # the sympy objects, parsed when asked, are the parsed ones
        assert cached.expr == parsed.expr and cached.definitions == parsed.definitions
        assert cached == parsed
    assert len(list(cache_dir.glob("criterion-*"))) == len(_files(tmp_path))
    assert len(conditions(load_criterion(tmp_path / "every.crit", registry).expr, funcs)) >= 6


def test_a_deferred_criterion_copies_and_pickles_as_a_criterion(cache_dir, registry):
    load_criterion(SHIPPED[0], registry)
    cached = load_criterion(SHIPPED[0], registry)
    assert isinstance(cached, cc.DeferredCriterion)
    back = pickle.loads(pickle.dumps(cached))
    assert type(back) is Criterion and back == cached and back.compiled == cached.compiled
    x = sympy.Symbol("x", real=True)
    moved = dataclasses.replace(cached, expr=x)  # a changed expression drops the form
    assert moved.expr == x and moved.compiled is None


@pytest.mark.parametrize("damage", ["flip", "truncate", "format", "garbage", "empty"])
def test_an_entry_that_does_not_load_is_ignored_and_rewritten(cache_dir, registry, damage):
    first = load_criterion(SHIPPED[0], registry)
    (entry,) = cache_dir.glob("criterion-*")
    data = entry.read_bytes()
    if damage == "flip":
        data = data[:40] + bytes([data[40] ^ 1]) + data[41:]
    elif damage == "truncate":
        data = data[: len(data) // 2]
    elif damage == "format":  # a well-formed entry of another format version
        import hashlib
        import marshal

        payload = marshal.dumps(("critera-criterion", cc.FORMAT + 1, ("const", (1, 1)), (),
                                 "1", "1", ()))
        data = hashlib.sha256(payload).digest() + payload
    elif damage == "garbage":
        data = b"\x00" * 32 + b"not an entry"
    else:
        data = b""
    entry.write_bytes(data)
    again = load_criterion(SHIPPED[0], registry)
    assert type(again) is Criterion and again.compiled == first.compiled  # parsed again
    assert entry.read_bytes() != data  # and written again
    assert isinstance(load_criterion(SHIPPED[0], registry), cc.DeferredCriterion)


def test_a_changed_file_is_parsed_again(cache_dir, tmp_path, registry):
    path = tmp_path / "c.crit"
    path.write_text("Max(abs(tau1), abs(tau2))\n")
    load_criterion(path, registry)
    before = load_criterion(path, registry)
    path.write_text("Max(abs(tau1), 2*abs(tau2))\n")
    after = load_criterion(path, registry)
    assert type(after) is Criterion and after.compiled.form != before.compiled.form
    funcs = registry.function_table()
    env = {"tau1": np.array([1.0]), "tau2": np.array([3.0])}
    assert compile_form(before.compiled.form, funcs).point(env)[0] == 3.0
    assert compile_form(load_criterion(path, registry).compiled.form, funcs).point(env)[0] == 6.0


def test_another_plugin_set_makes_another_entry(registry):
    text = SHIPPED[0].read_text()
    name = cc.entry_name(text, registry)
    assert cc.entry_name(text, registry) == name
    assert cc.entry_name(text + " ", registry) != name
    more = dataclasses.replace(registry, functions=dict(registry.functions))
    more.functions["twice"] = DSLFunction("twice", 1, 1, lambda x: 2 * x, "2x")
    assert cc.entry_name(text, more) != name
    other = dataclasses.replace(registry, plugins=[dataclasses.replace(p, version="9.9")
                                                   for p in registry.plugins])
    assert cc.entry_name(text, other) != name
    fewer = dataclasses.replace(registry, quantities=dict(list(registry.quantities.items())[1:]))
    assert cc.entry_name(text, fewer) != name


def test_errors_are_not_cached(cache_dir, tmp_path, registry):
    path = tmp_path / "bad.crit"
    path.write_text("Max(abs(tau1),\n  abs(tau9))\n")
    seen = []
    for _ in range(2):
        with pytest.raises(InputError) as e:
            load_criterion(path, registry)
        seen.append(str(e.value))
    assert seen[0] == seen[1] and f"{path}:2:" in seen[0] and "^" in seen[0]
    assert not list(cache_dir.glob("criterion-*"))


def test_without_a_cache_the_form_is_still_used(monkeypatch, registry):
    monkeypatch.setenv(diskcache.ENV, "off")
    c = load_criterion(SHIPPED[0], registry)
    assert type(c) is Criterion and c.compiled is not None
    assert c.compiled.form == form_of(c.expr, registry.function_table())


@pytest.mark.parametrize("value", [0, 0.0, 30.0, -30, 180, -180, 1, -1, 360, 540, 20.467, 1e15,
                                   0.1, -0.1, 12345.678, 179.99999999, -359.5])
def test_a_degree_law_is_the_sympy_law(value, registry):
    law = CompareLaw.from_degrees(value)
    assert isinstance(law, AngleLaw) and law.is_constant
    funcs = registry.function_table()
    assert law.form(funcs) == form_of(angle_to_radians(value), funcs)
    assert law.expr == angle_to_radians(value)
    back = pickle.loads(pickle.dumps(law))
    assert back == law and back.form(funcs) == law.form(funcs)


def test_pose_angles_are_sympys_floats(cache_dir, monkeypatch):
    rng = np.random.default_rng(3)
    values = [0, 30.0, 10.0, -382.14231, -33.78, 1e15, 7] + \
        [round(float(v), int(k)) for v, k in zip(rng.uniform(-400, 400, 40), rng.integers(0, 7, 40))]
    fresh = [angle_floats.pose_angle(v) for v in values]
    assert fresh == [float(angle_to_radians(v)) for v in values]
    monkeypatch.setattr(angle_floats, "_table", None)  # another process: read from the entry
    assert [angle_floats.pose_angle(v) for v in values] == fresh
    assert set(angle_floats._table) >= {"f30.0", "i7"}
    (entry,) = cache_dir.glob("angles-*")
    entry.write_bytes(b"\x01" * 40)  # a corrupt entry: ignored
    monkeypatch.setattr(angle_floats, "_table", None)
    assert angle_floats.pose_angle(-33.78) == float(angle_to_radians(-33.78))
    assert entry.read_bytes() != b"\x01" * 40  # and written again
