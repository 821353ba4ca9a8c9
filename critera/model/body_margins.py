"""The margins that the tolerances and the tracking error add to the leg interference and
keep-out clearances (docs/conventions.md, "Tolerances and tracking error").

Every point of leg i's segment is a convex combination ``(1 − f)·A_i + f·B_i`` of its two
joints, and the same ``f`` gives a point of the real leg's segment.  With the real base
joint within ``√3·ta_i`` of the nominal one and the real platform joint within
``√3·(tb_i + tp) + 3δ·|b_i|`` (the bounds the leg-length margin is made of), the point
moves by at most the larger of the two: the leg's *shift*

    s_i = max(√3·ta_i, √3·(tb_i + tp) + 3δ·|b_i|).

Hence, for every robot within the tolerances and every pose within the tracking box:

* two legs' distance is at least their nominal distance less ``s_i + s_j`` (each point
  pair of the real segments is at most ``s_i + s_j`` closer than the nominal pair with
  the same fractions);
* a leg's distance to a base-fixed keep-out is at least its nominal one less ``s_i``;
* a leg's distance to a platform-fixed cylinder (axis the mobile z, from ``start`` to
  ``stop``, radius ``r``) is at least its nominal one less ``s_i + k``, where
  ``k = √3·tp + 3δ·√(r² + max(start², stop²))``: each point ``C + R·x`` of the nominal
  cylinder moves to ``C' + R'·x``, by at most ``|dC| + |(R' − R)·x| ≤ √3·tp + 3δ·|x|``.

So the constraints are certified on the nominal robot at the commanded poses with each
clearance increased by those margins, summed in exact rational arithmetic with the radii
and the clearance and rounded outward (:func:`body_needs`).  The leg-length offset
``leg_length`` moves no joint and adds nothing here.
"""

from __future__ import annotations

import weakref
from fractions import Fraction

import numpy as np

from critera.intervals.rounding import sqrt_fraction_up
from critera.model.leg_bodies import PAIRS
from critera.model.tolerance import float_down, float_up, margin_terms

_CACHE: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def leg_shifts(robot) -> list:
    """``s_i`` of each leg (exact Fractions, from above): how far any point of its segment
    is from the nominal one's point at the same fraction of its length, over every robot
    within the tolerances and every pose within the tracking box."""
    sqrt3, ta, tb, tp, delta, norm_b, _ = margin_terms(robot.platform, robot.tolerance,
                                                       robot.tracking)
    return [max(sqrt3 * ta[i], sqrt3 * (tb[i] + tp) + 3 * delta * norm_b[i]) for i in range(6)]


def keepout_shift(robot, keepout) -> Fraction:
    """``k``: how far any point of a keep-out volume moves (exact, from above): 0 for one
    fixed to the base, ``√3·tp + 3δ·√(r² + max(start², stop²))`` for a cylinder fixed to
    the platform."""
    if keepout.frame != "platform":
        return Fraction(0)
    sqrt3, _, _, tp, delta, _, _ = margin_terms(robot.platform, None, robot.tracking)
    far = max(Fraction(float(keepout.start)) ** 2, Fraction(float(keepout.stop)) ** 2)
    reach = Fraction(sqrt_fraction_up(Fraction(float(keepout.radius)) ** 2 + far)) if delta else 0
    return sqrt3 * tp + 3 * delta * reach


class Needs:
    """What each pair of legs and each leg against each keep-out must be apart on the
    nominal robot, tolerance margins included: ``pair`` and ``keepout[k]`` are
    ``(lo, hi, margin)``, floats (15,) and (6,) with ``lo ≤ need ≤ hi`` (one float apart
    at most) and ``margin`` the margin in it, rounded up."""

    def __init__(self, pair, keepout):
        self.pair, self.keepout = pair, keepout


def _bounds(parts_list):
    exact = [sum(parts, Fraction(0)) for parts in parts_list]
    return (np.array([float_down(q) for q in exact]), np.array([float_up(q) for q in exact]))


def body_needs(robot) -> Needs | None:
    """The clearances the interference and keep-out constraints certify on the nominal
    robot (:class:`Needs`), or None where the tolerances and the tracking error move no
    joint (the constraints then need what they need without tolerances, exactly as
    computed there).  Computed once per robot."""
    if robot.legs is None or not robot.has_tolerances:
        return None
    if robot in _CACHE:
        return _CACHE[robot]
    shifts = leg_shifts(robot)
    if not any(shifts) and not any(keepout_shift(robot, ko) for ko in robot.keepouts):
        _CACHE[robot] = None
        return None
    legs = robot.legs
    r = [Fraction(float(v)) for v in np.asarray(legs.radius, float)]
    c = Fraction(float(legs.clearance))
    pm = [shifts[i] + shifts[j] for i, j in PAIRS]
    pair = _bounds([(r[i], r[j], c, m) for (i, j), m in zip(PAIRS, pm)])
    pair += (np.array([float_up(m) for m in pm]),)
    keepout = []
    for ko in robot.keepouts:
        ck = c if ko.clearance is None else Fraction(float(ko.clearance))
        km = [shifts[i] + keepout_shift(robot, ko) for i in range(6)]
        keepout.append(_bounds([(r[i], ck, km[i]) for i in range(6)])
                       + (np.array([float_up(m) for m in km]),))
    out = Needs(pair, keepout)
    _CACHE[robot] = out
    return out
