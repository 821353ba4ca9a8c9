"""critera-joint-limits: passive joint limits of a hexapod, as a certified critera constraint.

Each leg ``i`` runs from its base joint ``A_i`` to its platform joint ``B_i``;
its direction is the unit vector ``u_i = AB_i / ρ_i``.  The constraint
``joint_limits`` requires, for the six legs,

* base joint: ``angle(u_i, a_i) ≤ base_max_deg``, ``a_i`` fixed in the base frame;
* platform joint: ``angle(u_i, R·p_i) ≤ platform_max_deg``, ``p_i`` fixed in the
  platform (mobile) frame, ``R = Rz(ψ)·Rx(θ)·Rz(φ)``.

Both read ``cos(angle) ≥ cos(max)``:

* base: ``cos = (AB_i·a_i) / (ρ_i |a_i|)``.  ``AB_i·a_i`` is a linear
  combination of the three AB rows of the kinematic forms
  ``α cos φ + β sin φ + γ``, hence again such a form (coefficients
  ``Σ_k a_k α_k`` …, combined in interval arithmetic);
* platform: ``AB_i·(R p_i) = (C − A_i)·(R p_i) + b_i·p_i`` (R is orthogonal, so
  ``(R b_i)·(R p_i) = b_i·p_i``), and with ``Q = Rz(ψ)Rx(θ)`` of columns
  ``q1, q2, q3``: ``R p = cos φ (p_x q1 + p_y q2) + sin φ (p_x q2 − p_y q1) + p_z q3``,
  so it is a form in φ too, with coefficients from ψ, θ and C (intervals).

Each form is enclosed over the φ-range of a box through the backend's
``prepare_trig_forms`` (the ``r cos(φ + s)`` rewriting, near-exact in φ) or,
when the backend has none, its ``acos_bsin``; ``ρ_i`` is the context's enclosure
and ``cos(max)`` is enclosed with the backend's ``cos`` and ``π``.  Every
operation is the backend's outward-rounded interval arithmetic, so:

* ``classify`` returns ``1`` only if all twelve joint angles are proved within
  their limits at every pose of the box, ``-1`` only if one joint is proved beyond
  its limit at every pose of the box, ``0`` otherwise.

With ``[tolerance]`` on the joints (robot file) or ``[tracking]`` (problem file), the
cosines are widened by the most an actual robot's at an actual pose can differ from the
nominal one's (:func:`_tolerance_shift`), so ``1`` then holds for every robot within the
tolerances at every pose within the tracking box, and ``-1`` only where every one of them
is beyond a limit.

The robot TOML declares the joints in a ``[joints]`` table (the constraint is
enabled only when it is present)::

    [joints]
    base_axis = [0, 0, 1]            # one vector for all legs, or a list of 6
    platform_axis = [0, 0, 1]        # in the platform frame; idem
    base_max_deg = 40                # one number, or a list of 6 (one per leg)
    platform_max_deg = 40

The axes need not be unit vectors (they are normalised) and default to
``[0, 0, 1]``; a joint kind is checked only when its ``*_max_deg`` is given
(at least one of the two is required); a limit of 180 degrees is no limit.
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from critera.errors import InputError, did_you_mean
from critera.intervals import compare
from critera.kinematics.platform_axes import over_phi
from critera.plugin.hookspecs import hookimpl
from critera.plugin.specs import Constraint

__version__ = "0.1.0"
__all__ = ["JointLimits", "parse_joints", "joint_config", "point_cosines", "interval_cosines",
           "point", "classify", "explain", "enabled", "register_constraints", "NAME", "TABLE"]

NAME = "joint_limits"
TABLE = "joints"
KINDS = ("base", "platform")
KEYS = ("base_axis", "platform_axis", "base_max_deg", "platform_max_deg")
DEFAULT_AXIS = (0.0, 0.0, 1.0)


# ---------------------------------------------------------------------------- the [joints] table
@dataclass(frozen=True, eq=False)
class JointLimits:
    """The parsed ``[joints]`` table.

    ``axis[kind]``: the axes as given, float ``(6, 3)`` (nonzero);
    ``max_deg[kind]``: the limits in degrees, float ``(6,)``, or None when that
    joint kind is not checked.  ``kind`` is ``"base"`` or ``"platform"``.
    """

    axis: dict
    max_deg: dict

    @property
    def kinds(self) -> tuple[str, ...]:
        """The joint kinds that are checked (a limit below 180 degrees on some leg)."""
        return tuple(k for k in KINDS
                     if self.max_deg[k] is not None and np.any(self.max_deg[k] < 180.0))

    def unit_axis(self, kind: str) -> np.ndarray:
        a = self.axis[kind]
        return a / np.linalg.norm(a, axis=1, keepdims=True)

    def cos_max(self, kind: str) -> np.ndarray:
        """``cos(max)`` per leg in floating point (the point check)."""
        return np.cos(np.radians(self.max_deg[kind]))


class _Where:
    """Positions of the [joints] entries in the robot file, for error messages."""

    def __init__(self, robot=None):
        path = getattr(robot, "path", None)
        self.filename = str(path) if path else "<robot>"
        self.src = None
        if path:
            try:
                from critera.model.tomlsource import TomlSource

                self.src = TomlSource(Path(path).read_text(encoding="utf-8"))
            except Exception:  # positions are a convenience: the message stands without them
                self.src = None

    def error(self, message: str, key: str | None = None, index=(), at_key: bool = False) -> InputError:
        message = f"[{TABLE}] {message}"
        if self.src is not None:
            try:
                path = (TABLE,) if key is None else (TABLE, key)
                if key is None:
                    pos = self.src.table(path)
                elif at_key:
                    pos = self.src.key(path)
                else:
                    pos = self.src.value(path, tuple(index))
                return self.src.error(message, self.filename, pos)
            except Exception:
                pass
        return InputError(message, self.filename)


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(float(v))


def _vector(v, key, where, index=()) -> np.ndarray | None:
    if isinstance(v, list) and len(v) == 3 and all(_is_number(c) for c in v):
        a = np.array([float(c) for c in v])
        if not np.any(a != 0.0):
            raise where.error(f"'{key}' must not be the zero vector", key, index)
        if not np.isfinite(np.dot(a, a)) or np.dot(a, a) == 0.0:
            raise where.error(f"'{key}' is too large or too small to normalise", key, index)
        return a
    return None


def _axes(table, key, where) -> np.ndarray:
    if key not in table:
        return np.tile(np.array(DEFAULT_AXIS), (6, 1))
    v = table[key]
    one = _vector(v, key, where)
    if one is not None:
        return np.tile(one, (6, 1))
    if isinstance(v, list) and len(v) == 6:
        out = np.empty((6, 3))
        for i, item in enumerate(v):
            a = _vector(item, key, where, (i,))
            if a is None:
                raise where.error(f"'{key}' of leg {i + 1} must be a vector [x, y, z] of 3 numbers",
                                  key, (i,))
            out[i] = a
        return out
    raise where.error(f"'{key}' must be a vector [x, y, z] (all legs) or a list of 6 vectors "
                      "(one per leg)", key)


def _limits(table, key, where) -> np.ndarray | None:
    if key not in table:
        return None
    v = table[key]
    if _is_number(v):
        vals, is_list = np.full(6, float(v)), False
    elif isinstance(v, list) and len(v) == 6 and all(_is_number(c) for c in v):
        vals, is_list = np.array([float(c) for c in v]), True
    else:
        raise where.error(f"'{key}' must be a number of degrees or a list of 6 (one per leg)", key)
    for i in range(6):
        if not 0.0 <= vals[i] <= 180.0:
            what = f"'{key}' of leg {i + 1}" if is_list else f"'{key}'"
            raise where.error(f"{what} must be between 0 and 180 degrees, got {vals[i]:g}", key,
                              (i,) if is_list else ())
    return vals


def parse_joints(table: dict, robot=None) -> JointLimits:
    """Validate a ``[joints]`` table (a dict); raise :class:`InputError` naming the robot file."""
    where = _Where(robot)
    if not isinstance(table, dict):
        raise where.error("must be a table")
    for key in table:
        if key not in KEYS:
            raise where.error(f"unknown key '{key}'{did_you_mean(key, KEYS)}", key, at_key=True)
    max_deg = {k: _limits(table, f"{k}_max_deg", where) for k in KINDS}
    if all(m is None for m in max_deg.values()):
        raise where.error("needs 'base_max_deg' and/or 'platform_max_deg' (degrees)")
    for k in KINDS:
        if max_deg[k] is None and f"{k}_axis" in table:
            raise where.error(f"'{k}_axis' is given without '{k}_max_deg'", f"{k}_axis")
    axis = {k: _axes(table, f"{k}_axis", where) for k in KINDS}
    for a in axis.values():
        a.setflags(write=False)
    return JointLimits(axis=axis, max_deg=max_deg)


_CONFIGS: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def joint_config(robot) -> JointLimits | None:
    """The robot's parsed ``[joints]`` table (cached per robot), or None without one."""
    table = getattr(robot, "tables", {}).get(TABLE)
    if table is None:
        return None
    try:
        cfg = _CONFIGS.get(robot)
    except TypeError:  # not weak-referenceable / hashable: parse every time
        return parse_joints(table, robot)
    if cfg is None:
        cfg = parse_joints(table, robot)
        try:
            _CONFIGS[robot] = cfg
        except TypeError:
            pass
    return cfg


# ---------------------------------------------------------------------------- point kinematics
def point_cosines(ctx) -> dict:
    """``kind -> cos(angle)``, float ``(n, 6)``, for each checked joint kind at each pose."""
    cfg = joint_config(ctx.robot)
    if cfg is None:
        return {}
    u = ctx.AB / ctx.rho[..., None]  # (n, 6, 3)
    out = {}
    for kind in cfg.kinds:
        ax = cfg.unit_axis(kind)
        if kind == "base":
            out[kind] = np.einsum("nik,ik->ni", u, ax)
        else:  # R·p_i in the base frame
            Rp = np.einsum("njk,ik->nij", ctx.R, ax)
            out[kind] = np.einsum("nik,nik->ni", u, Rp)
    return out


def point(ctx) -> np.ndarray:
    """Every checked joint within its limit, at each pose (bool ``(n,)``)."""
    cfg = joint_config(ctx.robot)
    ok = np.ones(ctx.n, dtype=bool)
    if cfg is None:
        return ok
    for kind, c in point_cosines(ctx).items():
        ok &= np.all(c >= cfg.cos_max(kind)[None, :], axis=1)
    return ok


def explain(ctx, k: int) -> str:
    cfg = joint_config(ctx.robot)
    if cfg is None:
        return "joint limits: no [joints] table"
    bad = []
    for kind, c in point_cosines(ctx).items():
        lim = cfg.max_deg[kind]
        ang = np.degrees(np.arccos(np.clip(c[k], -1.0, 1.0)))
        for i in range(6):
            if not c[k, i] >= cfg.cos_max(kind)[i]:
                bad.append(f"leg {i + 1} {kind} joint at {ang[i]:.4g}° > {kind}_max_deg {lim[i]:g}°")
    return "joint limits: " + ("; ".join(bad) if bad else "all joints within limits")


# ---------------------------------------------------------------------------- interval enclosures
def _exact(B, arr):
    arr = np.asarray(arr, dtype=float)
    return B.interval(arr.copy(), arr.copy())


_LIMITS: dict = {}


def _cos_limit(B, cfg: JointLimits, kind: str):
    """An enclosure of ``cos(max_deg · π / 180)`` per leg, shape (6,) (cached per backend)."""
    deg = cfg.max_deg[kind]
    key = (getattr(B, "name", id(B)), deg.tobytes())
    if key not in _LIMITS:
        rad = B.div(B.mul(_exact(B, deg), B.pi()), B.constant(180))
        _LIMITS[key] = B.cos(rad)
    return _LIMITS[key]


def _axis_norm(B, a):
    """An enclosure of ``|a_i|`` per leg, shape (6,)."""
    sq = [B.sqr(_exact(B, a[:, k])) for k in range(3)]
    return B.sqrt(B.add(B.add(sq[0], sq[1]), sq[2]))


def _base_dot(ictx, cfg):
    """Enclosure of ``AB_i·a_i`` over each box, (n, 6), from the AB rows of the forms."""
    a = cfg.axis["base"]  # (6, 3), exact floats
    coeffs = []
    for f in ictx.forms:  # α, β, γ: (m, 7, 6); rows 0..2 are the components of AB_i
        s = f[:, 0, :] * a[:, 0]
        s = s + f[:, 1, :] * a[:, 1]
        s = s + f[:, 2, :] * a[:, 2]
        coeffs.append(s)
    return over_phi(ictx, *coeffs)


def _tolerance_shift(ictx, kind: str):
    """The most ``cos(angle)`` of an actual robot at an actual pose differs from the nominal
    one at the commanded pose, per leg ((n, 6), rounded up), or None without a tolerance box.

    With ``x = AB'_i`` (actual) and ``y = AB_i`` (nominal), ``|x/|x| − y/|y|| ≤ 2|x − y|/|y|``
    (``x/|x| − y/|y| = (x − y)/|y| + x(1/|x| − 1/|y|)`` and ``||y| − |x|| ≤ |x − y|``), and
    ``|x − y| ≤ m_i``, the box's ``leg_shift``; so the unit leg vector moves by at most
    ``2·m_i / ρ_i`` (``ρ_i`` from below over the box).  The base axis is fixed; the platform
    axis ``R'·p̂`` moves by at most ``3δ`` (each of the three Euler angles within ``± δ``),
    so the cosine of the platform joint moves by at most ``2·m_i/ρ_i + 3δ``."""
    box = getattr(ictx, "tolerance_box", None)
    if box is None:
        return None
    from critera.intervals.rounding import add_up, div_up, mul_up

    rho_lo = np.broadcast_to(np.asarray(ictx.rho.lo, float), (ictx.n, 6))
    with np.errstate(all="ignore"):
        shift = div_up(mul_up(2.0, np.asarray(box.leg_shift, float)[None, :]), rho_lo)
        if kind == "platform":
            shift = add_up(shift, mul_up(3.0, float(box.angle)))
    return np.where(rho_lo > 0.0, shift, np.inf)


def _widened(B, iv, shift):
    if shift is None:
        return iv
    from critera.intervals.rounding import add_up, sub_down

    with np.errstate(all="ignore"):
        return B.wrap(sub_down(np.asarray(iv.lo, float), shift), add_up(np.asarray(iv.hi, float), shift))


def interval_cosines(ictx) -> dict:
    """``kind -> enclosure of cos(angle)`` (interval (n, 6)) over each box, per checked kind:
    of the nominal robot at the box's poses, or, where the context carries a tolerance box
    (``[tolerance]`` on the joints, ``[tracking]``), of every robot within the tolerances at
    every pose within the tracking box (:func:`_tolerance_shift`)."""
    cfg = joint_config(ictx.robot)
    if cfg is None:
        return {}
    B = ictx.B
    out = {}
    for kind in cfg.kinds:
        norm = _axis_norm(B, cfg.axis[kind])
        with np.errstate(all="ignore"):
            if kind == "base":
                c = B.div(_base_dot(ictx, cfg), B.mul(ictx.rho, norm))
            else:  # u_i·(R p_i), enclosed by the context (z-x-z forms, or a program's segment)
                c = B.div(ictx.leg_along_platform(cfg.axis["platform"]), norm)
        out[kind] = _widened(B, c, _tolerance_shift(ictx, kind))
    return out


def classify(ictx) -> np.ndarray:
    """``1`` where all joints are proved within their limits on the whole box, ``-1`` where
    one joint is proved beyond its limit on the whole box, ``0`` otherwise (int8 (n,))."""
    n = ictx.n
    cfg = joint_config(ictx.robot)
    if cfg is None:
        return np.full(n, compare.TRUE, np.int8)
    ok = np.ones(n, dtype=bool)
    bad = np.zeros(n, dtype=bool)
    for kind, c in interval_cosines(ictx).items():
        lim = _cos_limit(ictx.B, cfg, kind)
        c_lo = np.broadcast_to(np.asarray(c.lo, float), (n, 6))
        c_hi = np.broadcast_to(np.asarray(c.hi, float), (n, 6))
        l_lo = np.asarray(lim.lo, float)[None, :]
        l_hi = np.asarray(lim.hi, float)[None, :]
        free = (cfg.max_deg[kind] >= 180.0)[None, :]  # no limit on that leg
        # nan bounds (undefined enclosure) compare False both ways: undecided
        ok &= np.all(free | (c_lo >= l_hi), axis=1)
        bad |= np.any(~free & (c_hi < l_lo), axis=1)
    out = np.where(ok, compare.TRUE, compare.UNDECIDED).astype(np.int8)
    out[bad] = compare.FALSE
    return out


def enabled(problem) -> bool:
    """Only for robots with a ``[joints]`` table (validated here, so a bad table is reported
    before solving)."""
    robot = getattr(problem, "robot", None)
    if robot is None or TABLE not in getattr(robot, "tables", {}):
        return False
    joint_config(robot)
    return True


@hookimpl
def register_constraints(register):
    register(Constraint(
        NAME, point, classify, explain,
        "passive joint limits: angle(leg, base axis) ≤ base_max_deg and "
        "angle(leg, R·platform axis) ≤ platform_max_deg ([joints] table of the robot)",
        enabled, robot_tables=(TABLE,)))
