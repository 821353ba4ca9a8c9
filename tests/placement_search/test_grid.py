"""The placements tried: option parsing, the coarse grid and the refinement stencils."""

from __future__ import annotations

import itertools

import pytest

from critera.placement_search.grid import (
    Axis,
    check_axes,
    coarse_grid,
    key,
    parse_axis,
    stencil,
)


def _axes(dx=None, dy=None, dz=None, rot=None):
    return (parse_axis("dx", dx), parse_axis("dy", dy), parse_axis("dz", dz),
            parse_axis("rotation_deg", rot))


def test_forms_of_an_axis():
    assert parse_axis("dx", None) == Axis("dx", 0.0, 0.0, 1)
    assert parse_axis("dx", "2.5").values() == [2.5]
    assert parse_axis("dx", "-20:20").values() == [-20, -10, 0, 10, 20]
    assert parse_axis("dy", "0:1:3").values() == [0, 0.5, 1]
    assert parse_axis("dx", "0:0.3:4").values() == [0, 0.1, 0.2, 0.3]  # no 0.30000000000000004
    assert parse_axis("dz", "-2:2").values() == [-2, -1, 0, 1, 2]  # 5 points, as dx and dy
    assert parse_axis("dz", None) == Axis("dz", 0.0, 0.0, 1)
    assert not parse_axis("dz", "0:400").periodic  # only a rotation wraps


def test_a_full_turn_wraps():
    rot = parse_axis("rotation_deg", "0:360")
    assert rot.periodic and rot.values() == [0, 90, 180, 270]
    assert rot.clip(-45) == 315 and rot.clip(400) == 40
    assert not parse_axis("rotation_deg", "0:90").periodic


@pytest.mark.parametrize("name", ["dx", "dz"])
@pytest.mark.parametrize("text, words", [("a:b", "numbers"), ("1:2:x", "whole number"),
                                         ("2:1", "below"), ("1:2:1", ">= 2"), ("1:", "A:B"),
                                         ("1:2:3:4", "A:B"), ("nan:1", "finite"),
                                         ("0:1:5000", "<= 1000")])
def test_bad_axes_say_why(name, text, words):
    with pytest.raises(ValueError, match=words):
        parse_axis(name, text)


def test_the_axes_are_dx_dy_dz_rotation_in_that_order():
    assert [a.name for a in check_axes(_axes())] == ["dx", "dy", "dz", "rotation_deg"]
    three = (parse_axis("dx", None), parse_axis("dy", None), parse_axis("rotation_deg", None))
    with pytest.raises(ValueError, match="dx, dy, dz, rotation_deg"):
        check_axes(three)
    with pytest.raises(ValueError, match="in that order"):
        check_axes(_axes()[::-1])


def test_coarse_grid_has_the_original_first_and_once():
    grid = coarse_grid(_axes("-1:1:3", "-1:1:3"))
    assert grid[0] == (0.0, 0.0, 0.0, 0.0)
    assert len(grid) == 9 and len({key(o) for o in grid}) == 9
    assert coarse_grid(_axes("2:4:3")) == [(0.0, 0.0, 0.0, 0.0), (2, 0, 0, 0), (3, 0, 0, 0),
                                           (4, 0, 0, 0)]


def test_coarse_grid_over_dz_is_every_combination():
    axes = _axes("-1:1:2", None, "5:7:3", "0:360:2")
    want = [(0.0, 0.0, 0.0, 0.0)] + list(itertools.product((-1, 1), (0,), (5, 6, 7), (0, 180)))
    assert coarse_grid(axes) == want  # the original (outside the dz range) first, then 12
    assert coarse_grid(_axes(dz="-2:2:3")) == [(0, 0, 0, 0), (0, 0, -2, 0), (0, 0, 2, 0)]


def test_stencil_halves_the_spacing_and_stays_inside():
    axes = _axes("0:4:3", "0:4:3", None, "0:360")
    around = stencil(axes, (0.0, 2.0, 0.0, 0.0), level=1)  # dx spacing 2 -> 1, rotation 90 -> 45
    assert (1.0, 3.0, 0.0, 0.0) in around and (0.0, 1.0, 0.0, 0.0) in around
    assert all(p[0] >= 0 for p in around)  # dx = -1 is outside [0, 4]
    assert (0.0, 2.0, 0.0, 45.0) in around and (0.0, 2.0, 0.0, 315.0) in around
    assert all(p[2] == 0 for p in around)  # dz is not varied
    fixed = _axes("0:4:3")
    assert sorted(stencil(fixed, (2.0, 0.0, 0.0, 0.0), level=2)) == [(1.5, 0.0, 0.0, 0.0),
                                                                     (2.5, 0.0, 0.0, 0.0)]


def test_stencil_moves_dz_alone_like_the_rotation():
    # every axis varied: 8 in dx × dy at the centre's dz and rotation, 2 in dz, 2 in rotation
    axes = _axes("0:4:3", "0:4:3", "-2:2:5", "0:360")
    centre = (2.0, 2.0, 1.0, 90.0)
    around = stencil(axes, centre, level=1)  # dx, dy spacing 2 -> 1; dz 1 -> 0.5; rot 90 -> 45
    want = {(2 + i, 2 + j, 1.0, 90.0) for i in (-1, 0, 1) for j in (-1, 0, 1) if (i, j) != (0, 0)}
    want |= {(2.0, 2.0, 0.5, 90.0), (2.0, 2.0, 1.5, 90.0), (2.0, 2.0, 1.0, 45.0),
             (2.0, 2.0, 1.0, 135.0)}
    assert len(around) == 12 and set(around) == want
    # dz alone, at the top of its range: only the step down is inside
    top = stencil(_axes(dz="-2:2:5"), (0.0, 0.0, 2.0, 0.0), level=2)  # spacing 1 -> 0.25
    assert top == [(0.0, 0.0, 1.75, 0.0)]
