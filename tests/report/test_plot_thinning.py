"""--plot of a long path: curves drawn as their min–max envelope (critera.report.plot_thinning)."""

from types import SimpleNamespace

import numpy as np
import pytest

from critera.report.plot_thinning import (BINS, MAX_POINTS, band_envelope, caption_note,
                                          envelope, failed_spans)


def test_a_short_curve_is_drawn_as_it_is():
    x = np.linspace(0.0, 1.0, 100)
    y = np.sin(x)
    ex, ey = envelope(x, y)
    assert np.array_equal(ex, x) and np.array_equal(ey, y)
    assert caption_note(50, 1000) == ""


def test_the_envelope_keeps_every_extreme_and_draws_only_values_of_the_curve():
    rng = np.random.default_rng(1)
    n = 3 * MAX_POINTS
    x = np.arange(n, dtype=float)
    y = rng.normal(size=n)
    y[12_345] = 50.0  # one spike: it must be drawn
    y[50_000:50_100] = np.nan  # a gap inside a bin: the bin's other values are drawn
    ex, ey = envelope(x, y)
    assert ex.size == 2 * BINS and np.all(np.diff(ex) >= 0)
    assert np.nanmax(ey) == 50.0 and np.nanmin(ey) == np.nanmin(y)
    drawn = np.isfinite(ey)
    assert np.array_equal(ey[drawn], y[ex[drawn].astype(int)])  # points of the curve


def test_a_bin_without_a_finite_value_is_a_gap():
    n = 2 * MAX_POINTS
    y = np.ones(n)
    y[:n // 2] = np.nan
    _, ey = envelope(np.arange(n, dtype=float), y)
    assert np.isnan(ey[: ey.size // 2 - 2]).all() and np.isfinite(ey[-10:]).all()


def test_a_band_keeps_its_least_lower_and_largest_upper_end():
    n = 2 * MAX_POINTS
    x = np.arange(n, dtype=float)
    lo, hi = np.zeros(n), np.ones(n)
    lo[777], hi[888] = -3.0, 9.0
    xb, blo, bhi = band_envelope(x, lo, hi)
    assert xb.size == blo.size == bhi.size == 2 * BINS
    assert blo.min() == -3.0 and bhi.max() == 9.0 and xb[0] == 0.0 and xb[-1] == n - 1


def test_failed_steps_are_merged_only_on_a_long_path():
    def steps(n):
        return [SimpleNamespace(t0=float(k), t1=float(k + 1)) for k in range(n)]

    short = steps(10)
    ok = [True, False, False, True, False, True, True, True, True, True]
    assert failed_spans(short, ok) == [(1.0, 2.0), (2.0, 3.0), (4.0, 5.0)]
    n = MAX_POINTS
    ok = np.ones(n, bool)
    ok[100:200] = False
    ok[500] = False
    assert failed_spans(steps(n), ok) == [(100.0, 200.0), (500.0, 501.0)]
    assert "min–max envelope" in caption_note(n, 20 * n)


@pytest.mark.slow
def test_a_long_path_is_plotted_thinned(tmp_path):
    pytest.importorskip("matplotlib")
    from critera.report.plots import trajectory_figure
    from critera.solver.result import Result, TrajectoryStep, TrajectorySamples

    n = MAX_POINTS
    steps = [TrajectoryStep(k / n, (k + 1) / n, 0.1, (0.0, 0.2), 1.0, 1.5, "ok")
             for k in range(n)]
    T = np.linspace(0.0, 1.0, 2 * n)
    samples = TrajectorySamples(T=T, step=np.repeat(np.arange(n), 2), ok=np.ones(2 * n, bool),
                                phi_opt=np.full(2 * n, 0.1), crit_opt=np.cos(T),
                                feasible_opt=np.ones(2 * n, bool))
    result = Result("trajectory", "ok", "C", 1.0, 0.0, steps=steps, samples=samples)
    fig = trajectory_figure(result)
    lines = [ln for ax in fig.axes for ln in ax.get_lines()]
    assert lines and max(ln.get_xdata().size for ln in lines) <= 2 * BINS
    assert "min–max envelope" in fig.get_supxlabel()
