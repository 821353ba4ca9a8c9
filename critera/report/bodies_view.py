"""``critera show``: the legs as bodies and the keep-out volumes, with the closest pair
marked (robots with a ``[legs]`` table; docs/formats.md, "Leg interference").

A sampled drawing, not a certificate: each leg's capsule is drawn as a tube of its radius
around the leg (24 facets round, its round ends not drawn), each platform or base
cylinder as a tube of 24 facets with its two end discs' rims, each box by its 12 edges.
The closest pair is the pair of legs, or the leg and the volume, whose gap beyond what
is needed (radii plus clearance) is the least at the pose drawn, computed in floating
point (:func:`critera.builtin.leg_points.pair_closest` and
:func:`~critera.builtin.leg_points.keepout_closest`); the two nearest points are joined
by a red line (gid ``"closest"``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

_FACETS = 24


@dataclass
class Closest:
    """The closest pair at the pose drawn: ``what`` (``"legs 4 and 5"``, ``"leg 2 and
    'spindle housing'"``), the nearest points ``p``, ``q`` (3,), their ``distance`` (axis
    to axis, or leg axis to volume) and the ``need`` (radii plus clearance)."""

    what: str
    p: np.ndarray
    q: np.ndarray
    distance: float
    need: float

    def line(self) -> str:
        side = "clear" if self.distance >= self.need else "TOO CLOSE"
        return (f"closest: {self.what}, {self.distance:.4g} apart (need {self.need:.4g}: "
                f"{side}; sampled at this pose)")


def _frame(w):
    """Two unit vectors orthogonal to the unit vector ``w`` and to each other."""
    a = np.array([1.0, 0.0, 0.0]) if abs(w[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(w, a)
    u /= np.linalg.norm(u)
    return u, np.cross(w, u)


def _tube(ax, p0, p1, radius, gid, colour, alpha):
    d = p1 - p0
    length = float(np.linalg.norm(d))
    if length == 0.0:
        return None
    u, v = _frame(d / length)
    t = np.linspace(0.0, 2.0 * np.pi, _FACETS + 1)
    ring = radius * (np.cos(t)[:, None] * u + np.sin(t)[:, None] * v)  # (F+1, 3)
    pts = np.stack([p0 + ring, p1 + ring])  # (2, F+1, 3)
    surf = ax.plot_surface(pts[..., 0], pts[..., 1], pts[..., 2], color=colour, alpha=alpha,
                           linewidth=0, shade=False)
    surf.set_gid(gid)
    for end in pts:
        ax.plot(end[:, 0], end[:, 1], end[:, 2], color=colour, lw=0.6, alpha=0.8,
                gid=f"{gid} rim")
    return surf


def _box_edges(ax, lo, hi, gid, colour):
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    corners = np.array([[hi[k] if (c >> k) & 1 else lo[k] for k in range(3)] for c in range(8)])
    for a in range(8):
        for k in range(3):
            b = a | (1 << k)
            if b != a:
                seg = corners[[a, b]]
                ax.plot(seg[:, 0], seg[:, 1], seg[:, 2], color=colour, lw=0.8, gid=gid)


def _nearest_on(ko, x, C, w):
    """The point of keep-out ``ko`` nearest to ``x`` (the platform cylinder at ``C``, ``w``)."""
    if ko.kind == "box":
        return np.clip(x, ko.lo, ko.hi)
    if ko.frame == "base":
        C, w = np.array([ko.center[0], ko.center[1], 0.0]), np.array([0.0, 0.0, 1.0])
    d = x - C
    h = float(d @ w)
    radial = d - h * w
    r = float(np.linalg.norm(radial))
    radial = radial * (min(r, ko.radius) / r) if r > 0 else radial
    return C + min(max(h, ko.start), ko.stop) * w + radial


def closest(funcs, ctx) -> Closest | None:
    """The closest pair at pose 0 of the point context ``ctx`` (None: no ``[legs]``)."""
    from critera.builtin.leg_points import (
        PAIR_I,
        PAIR_J,
        keepout_need,
        pair_need,
        tool_axis,
        keepout_closest,
        pair_closest,
    )

    robot = funcs.problem.robot
    if robot.legs is None:
        return None
    A, AB = np.asarray(robot.base, float), ctx.AB[0]
    d, fi, fj = (v[0] for v in pair_closest(ctx))
    need = pair_need(robot)
    p = int(np.argmin(d - need))
    i, j = int(PAIR_I[p]), int(PAIR_J[p])
    best = Closest(f"legs {i + 1} and {j + 1}", A[i] + fi[p] * AB[i], A[j] + fj[p] * AB[j],
                   float(d[p]), float(need[p]))
    if robot.keepouts:
        dk, fk = (v[0] for v in keepout_closest(ctx))  # (6, K)
        C, w = ctx.C[0], tool_axis({k: v[:1] for k, v in ctx.pose.items()})[0]
        for k, ko in enumerate(robot.keepouts):
            nk = keepout_need(robot, k)
            leg = int(np.argmin(dk[:, k] - nk))
            if dk[leg, k] - nk[leg] < best.distance - best.need:
                x = A[leg] + fk[leg, k] * AB[leg]
                q = _nearest_on(ko, x, C, w)  # the distance drawn: |x − q|
                best = Closest(f"leg {leg + 1} and '{ko.name}'", x, q,
                               float(np.linalg.norm(x - q)), float(nk[leg]))
    return best


def draw_bodies(ax, funcs, phi: float, T: float | None) -> Closest | None:
    """Draw the capsules, the keep-outs and the closest pair of ``funcs``' problem at
    (T, φ) on the 3-D axes ``ax``; return the closest pair (None: no ``[legs]``)."""
    robot = funcs.problem.robot
    if robot.legs is None:
        return None
    with np.errstate(all="ignore"):
        ctx = funcs.point_context([phi], None if T is None else [T])
    A = np.asarray(robot.base, float)
    B = A + ctx.AB[0]
    for k in range(6):
        _tube(ax, A[k], B[k], float(robot.legs.radius[k]), f"capsule{k + 1}", "tab:gray", 0.15)
    C = ctx.C[0]
    from critera.builtin.leg_points import tool_axis

    w = tool_axis({k: v[:1] for k, v in ctx.pose.items()})[0]
    for k, ko in enumerate(robot.keepouts):
        gid = f"keepout{k + 1}"
        if ko.kind == "box":
            _box_edges(ax, ko.lo, ko.hi, gid, "tab:purple")
            continue
        if ko.frame == "platform":
            c0, c1 = C + ko.start * w, C + ko.stop * w
        else:
            base = np.array([ko.center[0], ko.center[1], 0.0])
            c0, c1 = base + [0.0, 0.0, ko.start], base + [0.0, 0.0, ko.stop]
        _tube(ax, c0, c1, ko.radius, gid, "tab:purple", 0.22)
    near = closest(funcs, ctx)
    if near is not None:
        seg = np.stack([near.p, near.q])
        colour = "red" if near.distance < near.need else "darkorange"
        ax.plot(seg[:, 0], seg[:, 1], seg[:, 2], color=colour, lw=2.0, marker="o", ms=3,
                gid="closest", label=near.line())
    return near
