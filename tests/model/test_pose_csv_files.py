"""CSV pose tables (critera.model.pose_csv_files): columns in any order and case,
delimiters, a t column, and the errors of malformed tables."""

from __future__ import annotations

import math

import numpy as np
import pytest

from critera.errors import InputError
from critera.model.pose_csv_files import parse_pose_csv


def test_csv_with_angles_any_order_and_case():
    text = ("# a comment\n\nTheta_Deg, T, X, PSI_DEG, y, z\n"
            "5, 2, 0, 170, 0, 56\n5, 2.5, 1, -170, 0, 56\n6, 4, 2, -160, 0, 56,\n")
    tab = parse_pose_csv(text, "a.csv")
    np.testing.assert_allclose(np.degrees(tab.psi), [170, 190, 200])
    np.testing.assert_allclose(np.degrees(tab.theta), [5, 5, 6])
    np.testing.assert_allclose(tab.T, [2, 2.5, 4])
    np.testing.assert_allclose(tab.x, [0, 1, 2])
    assert list(tab.lines) == [4, 5, 6]


def test_csv_without_t_and_other_delimiters():
    tab = parse_pose_csv("x;y;z;i;j;k\n0;0;0;0;0;1\n3;4;0;0;0;1\n3;4;0;0;0;1\n3;4;5;0;0;1\n", "b.csv")
    np.testing.assert_allclose(tab.T, [0, 0.5, 1])
    assert tab.ignored == {"duplicate point": 1}
    tab = parse_pose_csv('"x"\t"y"\t"z"\t"i"\t"j"\t"k"\n0\t0\t0\t0\t-1\t1\n1\t0\t0\t0\t-1\t1\n', "c.csv")
    np.testing.assert_allclose(tab.theta, math.pi / 4)
    np.testing.assert_allclose(tab.psi, 0)


def test_csv_with_t_keeps_a_dwell():
    tab = parse_pose_csv("x,y,z,i,j,k,t\n0,0,0,0,0,1,0\n0,0,0,0,0,1,1\n1,0,0,0,0,1,3\n", "d.csv")
    assert tab.n == 3 and tab.ignored == {}


@pytest.mark.parametrize("text, fragment", [
    ("", "the CSV file is empty"),
    ("x,y,z,i,j,k\n", "the file has no point"),
    ("x,y,z,i,j,k,x\n", "column 'x' appears twice"),
    ("x,y,z,,i,j,k\n", "column 4 of the header has no name"),
    ("x,y,z,i,j,k\n1,2,3,0,0,1,9\n", "this row has 7 values"),
    ("x,y,z,i,j,k\n1,2,nan,0,0,1\n", "expected a number (z), got 'nan'"),
])
def test_more_csv_errors(text, fragment):
    with pytest.raises(InputError) as info:
        parse_pose_csv(text, "x.csv")
    assert fragment in info.value.message, info.value.message

