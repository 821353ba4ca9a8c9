"""A candidate's objective and failed share, from its steps, against exact arithmetic."""

from __future__ import annotations

from fractions import Fraction
from types import SimpleNamespace

import numpy as np

from critera.model.placement import Placement
from critera.placement_search.candidates import failed_share, objectives, placed


def _steps(bounds, status=None):
    rng = np.random.default_rng(3)
    cuts = np.concatenate(([0.0], np.sort(rng.uniform(0, 1, len(bounds) - 1)), [1.0]))
    status = status or ["ok"] * len(bounds)
    return [SimpleNamespace(t0=float(a), t1=float(b), upper_bound=u, status=s)
            for a, b, u, s in zip(cuts[:-1], cuts[1:], bounds, status)]


def test_max_and_length_weighted_mean_rounded_up():
    rng = np.random.default_rng(0)
    ubs = list(rng.uniform(100, 5000, 37))
    steps = _steps(ubs)
    mx, mean = objectives(steps, 0.0, 1.0)
    assert mx == max(ubs)
    exact = sum(Fraction(u) * (Fraction(s.t1) - Fraction(s.t0)) for s, u in zip(steps, ubs))
    assert Fraction(mean) >= exact  # an upper bound on the mean over T …
    assert float(exact) <= mean <= np.nextafter(float(exact), np.inf)  # … and the nearest one
    weights = np.array([s.t1 - s.t0 for s in steps])
    assert abs(mean - np.average(ubs, weights=weights)) < 1e-9 * mean
    assert objectives(_steps([1.0, None]), 0.0, 1.0) == (None, None)


def test_failed_share_is_the_length_of_the_failed_steps():
    steps = _steps([1.0, None, None, 2.0], ["ok", "failed", "failed", "ok"])
    assert abs(failed_share(steps, 0.0, 1.0) - (steps[2].t1 - steps[1].t0)) < 1e-15


def test_offsets_add_to_the_problems_placement():
    assert placed(None, (1.5, -2.0, 0.0, 90.0)) == Placement(1.5, -2.0, 0.0, 90.0)
    assert placed(None, (0.0, 0.0, -4.5, 0.0)) == Placement(0.0, 0.0, -4.5, 0.0)
    assert placed(Placement(0.1, 1, 3, 10), (0.2, 0, 0, 5)) == Placement(0.3, 1, 3, 15)
    assert placed(Placement(0.1, 1, 0.2, 10), (0.2, 0, 0.1, 5)) == Placement(0.3, 1, 0.3, 15)


def test_dz_is_a_move_in_the_ranking():
    from critera.placement_search.candidates import Candidate

    def cand(offset, obj):
        return Candidate(offset, placed(None, offset), 0, "ok", obj, obj, obj, 0.0, 1, 0, None, 0.1)

    a, b = cand((0.0, 0.0, 2.0, 0.0), 10.0), cand((0.0, 0.0, -1.0, 0.0), 10.0)
    assert (a.dx, a.dy, a.dz, a.rotation_deg) == (0.0, 0.0, 2.0, 0.0)
    assert sorted([a, b], key=Candidate.rank_key) == [b, a]  # equal objectives: the smaller move
    assert not a.is_original and cand((0.0, 0.0, 0.0, 0.0), 1.0).is_original


def _with_placement(tmp_path, source, table: str):
    """The shipped problem ``source`` written into ``tmp_path``, its relative paths made
    absolute, with ``table`` appended."""
    import re
    from pathlib import Path

    src = Path(source)
    text = re.sub(r'"(\.\./[^"]+|[a-z_]+\.(?:mpl|apt))"',
                  lambda m: '"' + str((src.parent / m.group(1)).resolve()) + '"', src.read_text())
    path = tmp_path / f"{src.stem}_{abs(hash(table))}.toml"
    path.write_text(text + "\n" + table)
    return path


def test_a_candidate_is_the_problem_file_with_that_placement(tmp_path):
    """For a MAPLE path (exact expressions) and CL data (the knots): the candidate built
    from the unplaced path is what the loader makes of the file with that [placement]."""
    from pathlib import Path

    from critera.api import load_problem
    from critera.placement_search.candidates import candidate_problem
    from critera.placement_search.search import unplaced_path

    root = Path(__file__).resolve().parents[2] / "examples"
    want = Placement(x=1.5, y=-2.0, z=0.25, rotation_deg=30.0)
    table = "[placement]\nx = 1.5\ny = -2.0\nz = 0.25\nrotation_deg = 30.0\n"
    for shipped in (root / "paper" / "circle.toml", root / "cl" / "cone_apt.toml"):
        moved = load_problem(_with_placement(tmp_path, shipped, "[placement]\nx = 7\nrotation_deg = 5\n"))
        direct = load_problem(_with_placement(tmp_path, shipped, table)).trajectory
        cand = candidate_problem(moved, unplaced_path(moved), want)
        assert cand.placement == want and cand.compare == []
        got = cand.trajectory
        if direct.table is None:
            assert set(got.exprs) == set(direct.exprs)
            assert all((got.exprs[k] - direct.exprs[k]).equals(0) for k in direct.exprs)
        else:
            for k in ("x", "y", "z", "psi", "theta", "T"):
                assert np.array_equal(getattr(got.table, k), getattr(direct.table, k))
        assert (got.T0, got.T1, got.dt) == (direct.T0, direct.T1, direct.dt)
