"""The fast trigonometric-form kernels against mpmath."""

import mpmath
import numpy as np

from critera.intervals.trigforms import cos_range, prepare, trig_polynomial_from_samples


def test_cos_range_contains_sampled_values_and_extrema():
    rng = np.random.default_rng(5)
    mpmath.mp.prec = 100
    n = 3000
    k = rng.integers(-30, 30, n)
    centre = k * np.pi + rng.choice([0, 1e-15, -1e-15, 1e-9, -1e-9, 0.3, -0.3], n)
    width = rng.choice([0.0, 1e-12, 1e-8, 1e-6, 1e-3, 0.5, 3.0, 5.9, 7.0], n)
    lo = centre - width * rng.random(n)
    hi = lo + width
    L, H = cos_range(lo, hi)
    for a, b, l, h in zip(lo, hi, L, H):
        A, B = mpmath.mpf(float(a)), mpmath.mpf(float(b))
        pts = [A + (B - A) * t for t in (0, 0.3, 0.5, 1)]
        for j in range(int(mpmath.floor(A / mpmath.pi)) - 1, int(mpmath.ceil(B / mpmath.pi)) + 2):
            if A <= j * mpmath.pi <= B:
                pts.append(j * mpmath.pi)
        for x in pts:
            assert l <= mpmath.cos(x) <= h, (a, b, l, h)


def test_cos_range_of_narrow_intervals_contains_mpmath():
    """Batches of widths ≤ 1 only (the narrow path): intervals around and near jπ, up
    to the widest allowed, at small and large arguments."""
    from critera.intervals.cosrange import NARROW

    rng = np.random.default_rng(17)
    mpmath.mp.prec = 120
    n = 3000
    k = rng.integers(-10**6, 10**6, n) * rng.choice([1, 0], n, p=[0.3, 0.7]) + rng.integers(-20, 20, n)
    width = rng.choice([0.0, 1e-9, 1e-3, 0.1, 0.5, NARROW], n)
    # the extremum inside, at an end, or just outside (by a few ulps or by w)
    offset = rng.choice([-1.0, -0.5, 0.0, 0.5, 1.0, 1.0 + 1e-12], n) * width
    lo = k * np.pi + offset - width * rng.choice([0.0, 0.5, 1.0], n)
    hi = lo + width
    assert np.all(hi - lo <= NARROW)
    L, H = cos_range(lo, hi)
    for a, b, l, h in zip(lo, hi, L, H):
        A, B = mpmath.mpf(float(a)), mpmath.mpf(float(b))
        pts = [A + (B - A) * t for t in (0, 0.25, 0.5, 0.75, 1)]
        j = int(mpmath.nint((A + B) / 2 / mpmath.pi))
        pts += [i * mpmath.pi for i in (j - 1, j, j + 1) if A <= i * mpmath.pi <= B]
        for x in pts:
            assert l <= mpmath.cos(x) <= h, (a, b, l, h)
        assert h - l <= float(B - A) ** 2 / 2 + float(B - A) + 1e-12  # tight, not [-1, 1]


def test_prepared_forms_contain_and_are_tight():
    rng = np.random.default_rng(2)
    a, b, g = rng.normal(size=30) * 50, rng.normal(size=30) * 50, rng.normal(size=30)
    rad = np.abs(rng.normal(size=30)) * 1e-9
    pf = prepare(a - rad, a + rad, b - rad, b + rad, g - rad, g + rad)
    lo = rng.uniform(-7, 7, (50, 1))
    hi = lo + rng.choice([0.0, 1e-6, 1e-2, 1.0], (50, 1))
    L, H = pf.over(lo, hi)
    t = np.linspace(0, 1, 201)[None, None, :]
    phi = lo[..., None] + (hi - lo)[..., None] * t
    v = (a[None, :, None] * np.cos(phi) + b[None, :, None] * np.sin(phi) + g[None, :, None])
    assert np.all(v.min(-1) >= L - 1e-9) and np.all(v.max(-1) <= H + 1e-9)  # sampled, float
    # tight: no wider than the sampled range plus the rounding and coefficient margins
    slack = 4 * rad + 1e-12 * (np.abs(a) + np.abs(b) + 1)
    assert np.all((H - L) <= (v.max(-1) - v.min(-1)) + 2 * slack + 1e-3 * (hi - lo) ** 2 * 100)


def test_trig_polynomial_from_samples_recovers_a_known_polynomial():
    mpmath.mp.prec = 100
    coeffs = [(3.0, 0.0), (1.5, -2.0), (0.25, 0.5), (0.0, 1.0), (-0.75, 0.1), (0.3, 0.0), (0.0, -0.2)]

    def exact(phi):
        return sum(c * mpmath.cos(k * phi) + s * mpmath.sin(k * phi) for k, (c, s) in enumerate(coeffs))

    def sample(phi_lo, phi_hi):  # enclosures of the exact values at the (thin) nodes
        vals = [exact(mpmath.mpf(float(a))) for a in phi_lo]
        vals_hi = [exact(mpmath.mpf(float(b))) for b in phi_hi]
        lo = np.array([float(min(u, w)) for u, w in zip(vals, vals_hi)]) - 1e-12
        hi = np.array([float(max(u, w)) for u, w in zip(vals, vals_hi)]) + 1e-12
        return lo, hi

    poly = trig_polynomial_from_samples(sample, 6)
    phi_lo = np.linspace(-3, 3, 40)
    phi_hi = phi_lo + 1e-3
    L, H = poly.over(phi_lo, phi_hi)
    for a, b, l, h in zip(phi_lo, phi_hi, L, H):
        for t in (0, 0.5, 1):
            x = mpmath.mpf(float(a)) + (mpmath.mpf(float(b)) - mpmath.mpf(float(a))) * t
            assert l <= exact(x) <= h
        assert h - l < 0.05


def test_rows_taken_without_a_copy_bound_as_the_copied_rows():
    """``PreparedForms.take`` gives a view (IndexedForms) whose bounds are the copied rows'
    floats, whatever the path; views of views, masks and negative rows as numpy indexes."""
    import pytest

    from critera.intervals.trigforms import IndexedForms

    rng = np.random.default_rng(11)
    a, b, g = (rng.normal(size=(30, 7, 6)) * s for s in (50, 50, 3000))
    base = prepare(a - 1e-6, a + 1e-6, b - 1e-6, b + 1e-6, g - 1e-6, g + 1e-6)
    rows = rng.integers(0, 30, 200)
    view = base.take(rows)
    assert isinstance(view, IndexedForms) and view.shape == (200, 7, 6)
    lo = rng.uniform(-4, 4, (200, 1, 1))
    hi = lo + rng.choice([0.0, 1e-9, 0.02, 0.7, 3.0], (200, 1, 1))
    for got, want in zip(view.over(lo, hi), base.take_copy(rows).over(lo, hi)):
        assert np.array_equal(got, want)
    for got, want in zip(view.over_numpy(lo, hi), base.take_copy(rows).over_numpy(lo, hi)):
        assert np.array_equal(got, want)
    sub = np.arange(200) % 7 == 0
    for got, want in zip(view.take(sub).over(lo[sub], hi[sub]),
                         base.take_copy(rows[sub]).over(lo[sub], hi[sub])):
        assert np.array_equal(got, want)
    assert np.array_equal(view.r_lo, base.r_lo[rows]) and np.array_equal(view.g_hi, base.g_hi[rows])
    assert np.array_equal(base.take([-1, 0]).s_lo, base.s_lo[[-1, 0]])
    with pytest.raises(IndexError):
        base.take([30])
