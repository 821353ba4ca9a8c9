"""The compiled bounding kernel (critera.kernel): its rounding primitives against mpmath,
its bounds against the numpy path (the reference) and against the point kinematics, and
the choice of path (CRITERA_KERNEL).  Skipped where the kernel is not built."""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest

from critera import kernel
from critera.intervals import rounding
from critera.intervals.backend import NUMPY_BACKEND as B
from critera.intervals.trigforms import IndexedForms, prepare
from critera.kernel.forms import forms_over, forms_over_rows
from critera.kinematics import IntervalContext, PointContext
from critera.model.robot import Robot

from helpers import BASE, PLATFORM

_bounds = pytest.importorskip("critera.kernel._bounds", reason="the compiled kernel is not built")

MAX = rounding.MAX
SUB = 5e-324
SPECIAL = [0.0, -0.0, SUB, -SUB, 3 * SUB, 2.0**-1022, -(2.0**-1022), 2.0**-1030, 1.0, -1.0,
           1.0 + 2.0**-52, 0.1, -0.3, math.pi, 1e300, -1e300, MAX, -MAX, math.inf, -math.inf,
           math.nan, 2.0**53 + 2, 1e-310]


@pytest.fixture
def compiled(monkeypatch):
    monkeypatch.setenv(kernel.ENV, "compiled")
    kernel.reset()
    yield
    kernel.reset()


def _exact(a, b, op):
    """The exact a op b (mpmath, enough bits for any two floats), or None when undefined."""
    if math.isnan(a) or math.isnan(b):
        return None
    if math.isinf(a) or math.isinf(b):
        with np.errstate(all="ignore"):
            r = float(np.add(a, b) if op == "+" else np.multiply(a, b))
        return None if math.isnan(r) else r
    with mpmath.workprec(2200):
        x, y = mpmath.mpf(a), mpmath.mpf(b)
        return x + y if op == "+" else x * y


def _pairs():
    rng = np.random.default_rng(3)
    rand = list(rng.normal(size=40) * 10.0 ** rng.integers(-300, 300, 40))
    vals = SPECIAL + rand
    return [(a, b) for a in vals for b in vals[::3]]


@pytest.mark.parametrize("op, down, up", [("+", _bounds.add_down, _bounds.add_up),
                                          ("*", _bounds.mul_down, _bounds.mul_up)])
def test_one_operation_is_enclosed(op, down, up):
    for a, b in _pairs():
        lo, hi = down(a, b), up(a, b)
        v = _exact(a, b, op)
        if v is None:
            assert math.isnan(lo) and math.isnan(hi), (a, b, lo, hi)
            continue
        assert lo <= v <= hi, (a, op, b, lo, hi)
        assert lo < hi or (math.isinf(lo) and lo == hi), (a, b)


def test_the_nudges_are_rounding_pys_bit_for_bit():
    rng = np.random.default_rng(5)
    xs = np.array(SPECIAL + list(rng.normal(size=200) * 10.0 ** rng.integers(-320, 308, 200)))
    want_lo, want_hi = rounding.nudge_down(xs), rounding.nudge_up(xs)
    got_lo = np.array([_bounds.nudge_down(float(x)) for x in xs])
    got_hi = np.array([_bounds.nudge_up(float(x)) for x in xs])
    np.testing.assert_array_equal(got_lo, want_lo)
    np.testing.assert_array_equal(got_hi, want_hi)
    assert math.copysign(1.0, _bounds.nudge_down(-0.0)) == -1.0 and _bounds.nudge_up(-0.0) == SUB


def test_the_float_steps_are_nextafter_bit_for_bit():
    rng = np.random.default_rng(9)
    xs = SPECIAL + list(rng.normal(size=300) * 10.0 ** rng.integers(-320, 308, 300)) + [
        -2.0**-1022, 2.0**-1022 - SUB, -(2.0**-1022 - SUB), 1.0 - 2.0**-53]
    for x in xs:
        for up, target in ((True, math.inf), (False, -math.inf)):
            got, want = _bounds.step(x, up), math.nextafter(x, target)
            assert (math.isnan(got) and math.isnan(want)) or (
                got == want and math.copysign(1, got) == math.copysign(1, want)), (x, up, got)


def _cos_cases():
    rng = np.random.default_rng(11)
    out = [(0.0, 0.0), (-0.0, 0.0), (SUB, SUB), (-SUB, SUB), (math.pi, math.pi),
           (-math.pi, math.pi), (3.0, 3.3), (1.5, 1.6), (-1e-8, 1e-8), (1e22, 1e22),
           (-1e300, 1e300), (2.0**40, 2.0**40 + 1), (2.0**39, 2.0**39 + 1e-6),
           (MAX, MAX), (0.0, math.inf), (-math.inf, 0.0), (math.nan, 1.0), (0.0, 6.5)]
    for w in (0.0, 1e-12, 1e-8, 1e-7, 2e-7, 1e-3, 0.5, 1.0, 1.5, 3.0, 5.9):
        for c in rng.uniform(-50, 50, 12):
            out.append((float(c), float(c + w)))
        for j in rng.integers(-30, 30, 6):  # an extremum just inside, at or just outside
            p = float(j) * math.pi
            out += [(p - w, p), (p, p + w), (p - w / 2, p + w / 2), (p + 1e-15, p + w)]
    return out


def _exact_cos_range(a, b):
    """Exact cos at the ends and its extrema inside [a, b] (mpmath)."""
    with mpmath.workprec(300):
        A, Bm = mpmath.mpf(a), mpmath.mpf(b)
        vals = [mpmath.cos(A), mpmath.cos(Bm)]
        j = mpmath.ceil(A / mpmath.pi)
        while j * mpmath.pi <= Bm and len(vals) < 8:
            vals.append(mpmath.cos(j * mpmath.pi))
            j += 1
        return min(vals), max(vals)


@pytest.mark.parametrize("a, b", _cos_cases())
def test_cos_enclosure_against_mpmath(a, b):
    lo, hi = _bounds.cos_enclosure(a, b)
    assert -1.0 <= lo <= hi <= 1.0
    if not (math.isfinite(a) and math.isfinite(b)) or abs(a) >= 2.0**40 or abs(b) >= 2.0**40 \
            or b - a >= 6.0:
        assert (lo, hi) == (-1.0, 1.0)  # beyond the kernel's argument: everything
        return
    mn, mx = _exact_cos_range(a, b)
    assert lo <= mn and mx <= hi, (a, b, lo, hi, mn, mx)
    if b - a <= 1e-3:  # tight: the margins only
        assert hi - lo <= float(mx - mn) + 1e-14


def _random_forms(rng, shape, coef_width):
    a = rng.normal(size=shape) * 50
    b = rng.normal(size=shape) * 50
    g = rng.normal(size=shape) * 3000
    w = coef_width * rng.uniform(0, 1, size=shape)
    return prepare(a - w, a + w, b - w, b + w, g - w, g + w), (a, b, g)


@pytest.mark.parametrize("fshape, pshape", [((1, 7, 6), (64, 1, 1)), ((64, 7, 6), (64, 1, 1)),
                                            ((7, 6), (64, 1, 1)), ((6,), (64, 6)),
                                            ((1, 6), (64, 6))])
@pytest.mark.parametrize("width", [0.0, 1e-9, 1e-5, 0.01, 0.7, 2.5, 7.0])
def test_forms_inside_the_numpy_path_and_as_wide(compiled, fshape, pshape, width):
    rng = np.random.default_rng(int(width * 1e9) % 2**31 + len(fshape))
    prep, (a, b, g) = _random_forms(rng, fshape, 1e-6)
    plo = rng.uniform(-4, 4, size=pshape)
    phi = plo + width
    lo, hi = forms_over(prep, plo, phi)
    nlo, nhi = prep.over_numpy(plo, phi)
    assert lo.shape == nlo.shape
    assert np.all(lo >= nlo) and np.all(hi <= nhi)  # inside the reference's bounds ...
    assert np.all(hi - lo >= 0.99 * (nhi - nlo))  # ... and within a percent of them
    # every point value inside (the midpoint coefficients, sampled φ)
    for t in np.linspace(0, 1, 9):
        p = plo + t * (phi - plo)
        v = a * np.cos(p) + b * np.sin(p) + g
        assert np.all(v >= lo) and np.all(v <= hi)


def test_forms_with_special_values(compiled):
    prep, _ = _random_forms(np.random.default_rng(1), (1, 6), 1e-3)
    plo = np.array([[math.nan], [math.inf], [-math.inf], [1e300], [0.0], [-0.0]])
    phi = np.array([[1.0], [math.inf], [0.0], [1e300], [SUB], [0.0]])
    lo, hi = forms_over(prep, plo, phi)
    nlo, nhi = prep.over_numpy(plo, phi)
    for x, y in ((lo, nlo), (hi, nhi)):
        assert np.array_equal(np.isnan(x), np.isnan(y))
    ok = ~np.isnan(lo) & ~np.isnan(nlo)
    assert np.all(lo[ok] >= nlo[ok]) and np.all(hi[ok] <= nhi[ok])


def _special_forms(rng, m, tail):
    """Prepared forms (m, *tail) with zeros of both signs, subnormals, huge values,
    infinities and NaNs among their coefficients."""
    prep, _ = _random_forms(rng, (m, *tail), 1e-3)
    special = np.array(SPECIAL)
    for j, name in enumerate(("r_lo", "r_hi", "s_lo", "s_hi", "g_lo", "g_hi")):
        a = getattr(prep, name).reshape(-1)
        a[j::5] = special[(np.arange(a.size)[j::5] + j) % special.size]
    return prep


def _same_floats(x, y):
    return (x.shape == y.shape and np.array_equal(x, y, equal_nan=True)
            and np.array_equal(np.signbit(x), np.signbit(y)))


@pytest.fixture
def with_rows(compiled):
    if not hasattr(_bounds, "forms_over_rows"):  # an older build: the copies run instead
        pytest.skip("this build of the kernel has no forms_over_rows")


@pytest.mark.parametrize("tail, per_form", [((7, 6), False), ((6,), True), ((6,), False),
                                            ((), True), ((3, 2), True)])
def test_forms_over_rows_are_the_copied_rows_bit_for_bit(with_rows, tail, per_form):
    """The forms of each box read at its row of the shared forms give the floats of the
    copied rows' bounds (forms_over on ``take_copy(rows)``, and the numpy reference's where
    that one is the numpy path), special values among the coefficients and the φ-boxes."""
    rng = np.random.default_rng(7 + len(tail))
    base = _special_forms(rng, 40, tail)
    rows = rng.integers(0, 40, 300)
    pshape = (300, *tail) if per_form else (300,) + (1,) * len(tail)
    plo = rng.uniform(-4, 4, size=pshape)
    phi = plo + rng.choice([0.0, 1e-9, 1e-3, 0.5, 7.0], size=pshape)
    flat_lo, flat_hi = plo.reshape(-1), phi.reshape(-1)  # thin boxes at special values,
    flat_lo[::11] = flat_hi[::11] = np.array(SPECIAL)[np.arange(flat_lo[::11].size) % len(SPECIAL)]
    flat_hi[1::13] = math.inf  # and boxes without an upper end
    got = forms_over_rows(base, rows, plo, phi)
    assert got is not None
    want = forms_over(base.take_copy(rows), plo, phi)
    view = base.take(rows)
    assert isinstance(view, IndexedForms) and view.shape == (300, *tail)
    for g, w, v in zip(got, want, view.over(plo, phi)):
        assert _same_floats(g, w) and _same_floats(v, w)
    # composed views, and the numpy path's view: the copied rows' numpy floats
    sub = rng.integers(0, 300, 50)
    for g, w in zip(view.take(sub).over(plo[sub], phi[sub]),
                    forms_over(base.take_copy(rows[sub]), plo[sub], phi[sub])):
        assert _same_floats(g, w)
    ref = base.take_copy(rows).over_numpy(plo, phi)  # the numpy reference
    for g, w in zip(view.over_numpy(plo, phi), ref):
        assert _same_floats(g, w)
    # prepared forms as prepare() gives them (no special coefficients), special φ among the
    # boxes: inside the numpy reference's bounds, NaN where it is NaN
    valid, _ = _random_forms(rng, (40, *tail), 1e-3)
    lo, hi = forms_over_rows(valid, rows, plo, phi)
    ref = valid.take_copy(rows).over_numpy(plo, phi)
    assert np.array_equal(np.isnan(lo), np.isnan(ref[0]))
    assert np.array_equal(np.isnan(hi), np.isnan(ref[1]))
    ok = ~np.isnan(lo) & ~np.isnan(hi)
    assert np.all(lo[ok] >= ref[0][ok]) and np.all(hi[ok] <= ref[1][ok])


def test_forms_over_rows_refuses_what_it_does_not_take(with_rows):
    base = _special_forms(np.random.default_rng(3), 10, (7, 6))
    rows = np.arange(10)
    p = np.zeros((10, 1, 1))
    assert forms_over_rows(base, rows, np.zeros((1, 1, 1)), np.zeros((1, 1, 1))) is None
    assert forms_over_rows(base, rows[:, None], p, p) is None
    assert forms_over_rows(base, rows.astype(float), p, p) is None
    assert forms_over_rows(base, rows, np.zeros((10, 7, 1)), np.zeros((10, 7, 1))) is None
    with pytest.raises(ValueError):  # a row beyond the forms: the kernel checks
        _bounds.forms_over_rows(10, 42, np.full(10, 10, np.int64),
                                *(np.asarray(getattr(base, a)) for a in
                                  ("r_lo", "r_hi", "s_lo", "s_hi", "g_lo", "g_hi")),
                                p, p, np.empty((10, 42)), np.empty((10, 42)))
    # numpy's indexing rules for the view: masks and negative rows, IndexError beyond
    mask = np.arange(10) % 3 == 0
    for r in (mask, np.array([-1, 0, -10]), [2, 2, 5]):
        k = base.take_copy(r).shape[0]
        for g, w in zip(base.take(r).over(p[:k], p[:k]), base.take_copy(r).over(p[:k], p[:k])):
            assert _same_floats(g, w)
    with pytest.raises(IndexError):
        base.take(np.array([10]))


ROBOT = Robot(name="spec", base=BASE, platform=PLATFORM, leg_min=np.full(6, 55.0),
              leg_max=np.full(6, 59.0), tables={}, path=None)
WRENCH = np.array([100.0, -60.0, 900.0, 350.0, -200.0, 120.0])


def _context(pose, phi_lo, phi_hi):
    n = phi_lo.size
    iv = {k: B.interval(np.array([v]), np.array([v])) for k, v in pose.items()}
    iv["phi"] = B.interval(phi_lo, phi_hi)
    W = [B.interval(np.full(n, w), np.full(n, w)) for w in WRENCH]
    T = B.interval(np.zeros(n), np.zeros(n))
    return IntervalContext(ROBOT, iv, W, T, B, det_min=1e9, shared={})


@pytest.mark.parametrize("width", [1e-4, 0.05])
def test_kinematics_on_both_paths(monkeypatch, width):
    """ρ, M, det M, σ and τ of a fixed pose: the compiled path's enclosures hold the point
    kinematics' samples and lie within a few percent of the numpy path's."""
    pose = dict(x=1.0, y=-2.0, z=56.5, psi=math.radians(30), theta=math.radians(10))
    rng = np.random.default_rng(2)
    phi_lo = rng.uniform(-math.pi, math.pi, 30)
    phi_hi = phi_lo + width
    out = {}
    for path in ("numpy", "compiled"):
        monkeypatch.setenv(kernel.ENV, path)
        kernel.reset()
        ic = _context(pose, phi_lo, phi_hi)
        out[path] = {q: getattr(ic, q) for q in ("rho", "det", "sigma", "tau")}
        out[path]["M"] = B.wrap(*ic.M_arrays)
    kernel.reset()
    t = np.linspace(0, 1, 17)
    phis = phi_lo[:, None] + (phi_hi - phi_lo)[:, None] * t
    pc = PointContext(ROBOT, dict(pose, phi=phis.ravel()), WRENCH)
    samples = {"rho": pc.rho.reshape(30, 17, 6), "M": pc.M.reshape(30, 17, 6, 6),
               "det": pc.det.reshape(30, 17), "tau": pc.tau.reshape(30, 17, 6)}
    for q, v in samples.items():
        c = out["compiled"][q]
        lo = np.expand_dims(np.asarray(c.lo), 1)
        hi = np.expand_dims(np.asarray(c.hi), 1)
        assert np.all(v >= lo) and np.all(v <= hi), q
    for q in out["numpy"]:
        n_, c = out["numpy"][q], out["compiled"][q]
        wn = np.asarray(n_.hi) - np.asarray(n_.lo)
        wc = np.asarray(c.hi) - np.asarray(c.lo)
        fin = np.isfinite(wn)
        assert np.all(wc[fin] <= wn[fin] * 1.03 + 1e-9), q
        assert np.all(wc[fin] >= wn[fin] * 0.97 - 1e-9), q


def test_the_path_is_chosen_by_the_environment(monkeypatch):
    monkeypatch.setenv(kernel.ENV, "numpy")
    kernel.reset()
    assert kernel.path() == "numpy" and kernel.kernel() is None
    monkeypatch.setenv(kernel.ENV, "compiled")
    kernel.reset()
    assert kernel.kernel() is _bounds and kernel.path() == "compiled kernel"
    monkeypatch.setenv(kernel.ENV, "no such path")
    kernel.reset()
    with pytest.raises(RuntimeError, match="CRITERA_KERNEL"):
        kernel.kernel()
    kernel.reset()
    assert _bounds.environment_ok()


def _operands(rng, shape):
    """Intervals of random magnitudes with signed zeros, subnormals, infinities, empties."""
    special = np.array([0.0, -0.0, SUB, -SUB, 1.0, -1.0, MAX, -MAX, math.inf, -math.inf,
                        2.0**-1022, 1e-310, 3.0])
    a = rng.normal(size=shape) * 10.0 ** rng.integers(-20, 20, shape)
    b = rng.normal(size=shape) * 10.0 ** rng.integers(-20, 20, shape)
    pick = rng.uniform(size=shape) < 0.3
    a = np.where(pick, rng.choice(special, size=shape), a)
    pick = rng.uniform(size=shape) < 0.3
    b = np.where(pick, rng.choice(special, size=shape), b)
    from critera.intervals import Interval

    iv = Interval(np.minimum(a, b), np.maximum(a, b))
    empty = rng.uniform(size=shape) < 0.05
    return Interval(np.where(empty, np.nan, iv.lo), np.where(empty, np.nan, iv.hi))


@pytest.mark.parametrize("op", ["add", "mul", "div"])
@pytest.mark.parametrize("sx, sy", [((500,), (500,)), ((20, 6), (20, 6)), ((1,), (300,)),
                                    ((40, 6), (1,)), ((), (7,)), ((3,), ()),
                                    ((30, 1), (1, 6)), ((6,), (25, 6)), ((5, 1, 3), (4, 1)),
                                    ((1, 1), (9,))])
def test_interval_add_mul_div_are_the_numpy_codes(compiled, monkeypatch, op, sx, sy):
    from critera.intervals import arithmetic
    from critera.kernel.arith import interval_op

    rng = np.random.default_rng(hash((op, sx, sy)) % 2**32)
    x, y = _operands(rng, sx), _operands(rng, sy)
    lo, hi = interval_op(op, x, y)  # every shape that broadcasts is taken
    monkeypatch.setattr(arithmetic, "compiled", None)
    want = getattr(arithmetic, op)(x, y)
    assert lo.shape == want.lo.shape
    np.testing.assert_array_equal(lo, want.lo)  # nan where nan; -0.0 == 0.0
    np.testing.assert_array_equal(hi, want.hi)


def test_interval_operations_are_installed(compiled):
    import critera.kinematics  # noqa: F401  (installs the hooks)
    from critera.intervals import Interval, arithmetic, trigforms

    assert arithmetic.compiled is not None and trigforms.compiled_over is not None
    x = Interval(np.array([1.0, -2.0]), np.array([2.0, 3.0]))
    assert np.array_equal((x * x).lo, [arithmetic.nudge_down(1.0), -6.0 - 6.0 * 2.0**-52 - SUB])


@pytest.mark.parametrize("op", ["add", "mul", "div"])
def test_interval_operations_on_every_kind_of_operand(compiled, monkeypatch, op):
    """Every pair of [0, 0], [0, d], [c, 0], [c, d] around 0, signed zeros, half-lines, the
    entire line, subnormal and huge bounds, empty: the numpy code's bounds, bit for bit."""
    from critera.intervals import Interval, arithmetic
    from critera.kernel.arith import interval_op

    kinds = [(0.0, 0.0), (-0.0, 0.0), (0.0, 2.0), (-3.0, 0.0), (-3.0, 2.0), (1.0, 4.0),
             (-4.0, -1.0), (-math.inf, 0.0), (0.0, math.inf), (-math.inf, math.inf),
             (SUB, 2 * SUB), (-MAX, MAX), (MAX, math.inf), (1e-300, 1e300), (0.1, 0.3),
             (math.nan, math.nan)]
    lo = np.array([k[0] for k in kinds])
    hi = np.array([k[1] for k in kinds])
    x = Interval(np.repeat(lo, len(kinds)), np.repeat(hi, len(kinds)))
    y = Interval(np.tile(lo, len(kinds)), np.tile(hi, len(kinds)))
    got = interval_op(op, x, y)
    monkeypatch.setattr(arithmetic, "compiled", None)
    want = getattr(arithmetic, op)(x, y)
    np.testing.assert_array_equal(got[0], want.lo)
    np.testing.assert_array_equal(got[1], want.hi)


def _imported_critera_path(env) -> str:
    """PYTHONPATH for a subprocess that imports the critera this process imported (the
    checkout's, or an installed one, whose extension is built)."""
    import os
    from pathlib import Path

    import critera

    first = str(Path(critera.__file__).resolve().parents[1])
    return os.pathsep.join([first, env.get("PYTHONPATH", "")]).rstrip(os.pathsep)


@pytest.mark.parametrize("path, says", [("numpy", "bounding: numpy"),
                                        ("compiled", "bounding: compiled kernel")])
def test_version_names_the_bounding_path(path, says, tmp_path):
    import os
    import subprocess
    import sys

    from critera.kernel import kernel

    if path == "compiled" and kernel() is None:
        pytest.skip("the compiled kernel is not built here (an install without a C compiler)")
    env = dict(os.environ, CRITERA_KERNEL=path)
    env["PYTHONPATH"] = _imported_critera_path(env)
    # run outside the checkout: ``-m`` puts the working directory first on the path
    r = subprocess.run([sys.executable, "-m", "critera", "--version"], capture_output=True,
                       text=True, env=env, cwd=tmp_path, timeout=120)
    assert r.returncode == 0 and says in r.stdout, r.stdout + r.stderr


def test_an_unknown_path_is_bad_input(tmp_path):
    import os
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    env = dict(os.environ, CRITERA_KERNEL="fast")
    env["PYTHONPATH"] = _imported_critera_path(env)
    r = subprocess.run([sys.executable, "-m", "critera", "solve",
                        str(root / "examples/paper/pose.toml"), "--quiet"], capture_output=True,
                       text=True, env=env, cwd=tmp_path, timeout=300)
    assert r.returncode == 2 and "error: CRITERA_KERNEL='fast'" in r.stderr, r.stderr
    assert "Traceback" not in r.stderr


@pytest.mark.parametrize("shape", [(400,), (20, 6, 3), (70, 1)])
def test_the_float_steps_on_arrays_are_nextafter_bit_for_bit(compiled, shape):
    """rounding's down / up / step_down / step_up through the kernel (``steps``): numpy's
    nextafter, bit for bit, signed zeros and subnormals included; small, 0-d and
    non-contiguous arrays are left to numpy (the same floats)."""
    import critera.kinematics  # noqa: F401  (installs the hooks)
    from critera.kernel.arith import steps

    assert rounding.compiled_steps is steps
    rng = np.random.default_rng(13)
    n = int(np.prod(shape))
    vals = np.array(SPECIAL + [-SUB, 2.0**-1022 - SUB, -(2.0**-1022 - SUB), 1.0 - 2.0**-53])
    x = np.concatenate([vals, rng.normal(size=n) * 10.0 ** rng.integers(-320, 308, n)])[:n]
    x = x.reshape(shape)
    for fn, target in ((rounding.down, -np.inf), (rounding.up, np.inf),
                       (rounding.step_down, -np.inf), (rounding.step_up, np.inf)):
        for arr in (x, x.T, x[..., :1], x[::2], np.float64(x.flat[3]), x.reshape(-1)[:5],
                    np.swapaxes(x, 0, -1)[::-1]):
            with np.errstate(all="ignore"):  # step_down / step_up: no errstate of their own
                want = np.nextafter(arr, target)
                got = fn(arr)
            assert np.shape(got) == np.shape(want) and type(got) is type(want)
            assert np.ndim(got) == 0 or got.strides == want.strides  # numpy's layout
            np.testing.assert_array_equal(got, want)
            assert np.array_equal(np.signbit(got), np.signbit(want))
    assert steps(x.reshape(-1), True) is not None  # the kernel took the arrays
    assert steps(x.T, True) is not None and (x.size < 128 or steps(x[::2], False) is not None)


@pytest.mark.parametrize("shape", [(400,), (20, 6, 3), (70, 1)])
def test_the_nudges_on_arrays_are_the_numpy_codes(compiled, monkeypatch, shape):
    """rounding's nudge_down / nudge_up / nudge_down_normal / nudge_up_normal through the
    kernel (``nudges``): the numpy code's floats, bit for bit (signs of zeros included),
    on special values and every layout; small and 0-d arrays are left to numpy."""
    import critera.kinematics  # noqa: F401  (installs the hooks)
    from critera.kernel.arith import nudges

    assert rounding.compiled_nudges is nudges
    rng = np.random.default_rng(17)
    n = int(np.prod(shape))
    vals = np.array(SPECIAL + [-SUB, 2.0**-1022 - SUB, -(2.0**-1022), 1.0 - 2.0**-53])
    x = np.concatenate([vals, rng.normal(size=n) * 10.0 ** rng.integers(-320, 308, n)])[:n]
    x = x.reshape(shape)
    fns = (rounding.nudge_down, rounding.nudge_up, rounding.nudge_down_normal,
           rounding.nudge_up_normal)
    for arr in (x, x.T, x[..., :1], x[::2], np.float64(x.flat[3]), x.reshape(-1)[:5],
                np.swapaxes(x, 0, -1)[::-1]):
        with np.errstate(all="ignore"):  # the _normal nudges: no errstate of their own
            got = [fn(arr) for fn in fns]
        with monkeypatch.context() as m:
            m.setattr(rounding, "compiled_nudges", None)
            with np.errstate(all="ignore"):
                want = [fn(arr) for fn in fns]
        for g, w in zip(got, want):
            assert np.shape(g) == np.shape(w) and type(g) is type(w)
            assert np.ndim(g) == 0 or g.strides == w.strides
            np.testing.assert_array_equal(g, w)
            assert np.array_equal(np.signbit(g), np.signbit(w))
    assert nudges(x.reshape(-1), 3) is not None  # the kernel took the array


@pytest.mark.parametrize("sa, sb", [((300,), (300,)), ((40, 5, 1), (40, 1, 5)), ((80,), ()),
                                    ((20, 6, 6), (20, 6, 6))])
def test_the_determinants_product_is_the_numpy_code(compiled, monkeypatch, sa, sb):
    """critera.intervals.determinant._imul through the kernel (``det_mul``): the numpy
    code's bounds, bit for bit, on operands with signed zeros, subnormals, infinities and
    nan, broadcast; det_enclosure the same on both paths."""
    import critera.kinematics  # noqa: F401  (installs the hooks)
    from critera.intervals import determinant
    from critera.kernel.arith import det_mul

    assert determinant.compiled_imul is det_mul
    rng = np.random.default_rng(hash((sa, sb)) % 2**32)
    a, b = _operands(rng, sa), _operands(rng, sb)
    got = determinant._imul(a.lo, a.hi, b.lo, b.hi)
    with monkeypatch.context() as m:
        m.setattr(determinant, "compiled_imul", None)
        with np.errstate(all="ignore"):
            want = determinant._imul(a.lo, a.hi, b.lo, b.hi)
    assert got[0].shape == np.shape(want[0])
    np.testing.assert_array_equal(got[0], want[0])
    np.testing.assert_array_equal(got[1], want[1])
    M = rng.normal(size=(50, 6, 6))
    lo, hi = M - 1e-6 * rng.random((50, 6, 6)), M + 1e-6 * rng.random((50, 6, 6))
    lo[0, 0, 0], hi[1, :, 0] = -np.inf, 0.0
    got = determinant.det_enclosure(lo, hi)
    with monkeypatch.context() as m:
        m.setattr(determinant, "compiled_imul", None)
        want = determinant.det_enclosure(lo, hi)
    np.testing.assert_array_equal(got[0], want[0])
    np.testing.assert_array_equal(got[1], want[1])


@pytest.mark.parametrize("shape", [(300,), (40, 6, 6), (70, 1)])
def test_the_midpoint_radius_form_is_the_numpy_code(compiled, monkeypatch, shape):
    """matrix_products._mid_rad through the kernel (``mid_rad``): the numpy code's centre
    and radius, bit for bit, on special bounds; transposed operands are left to numpy."""
    import critera.kinematics  # noqa: F401  (installs the hooks)
    from critera.intervals import matrix_products
    from critera.kernel.arith import mid_rad

    assert matrix_products.compiled_mid_rad is mid_rad
    rng = np.random.default_rng(19)
    iv = _operands(rng, shape)
    lo, hi = np.ascontiguousarray(iv.lo), np.ascontiguousarray(iv.hi)
    for a, b in ((lo, hi), (lo.T, hi.T), (lo[:3], hi[:3])):
        with np.errstate(all="ignore"):
            got = matrix_products._mid_rad(a, b)
            with monkeypatch.context() as m:
                m.setattr(matrix_products, "compiled_mid_rad", None)
                want = matrix_products._mid_rad(a, b)
        for g, w in zip(got, want):
            assert g.shape == w.shape and g.strides == w.strides
            np.testing.assert_array_equal(g, w)
    assert mid_rad(lo, hi) is not None
