"""Geometric tolerances of the robot and the tracking error of its controller, and the
leg-length margin they cost.

A robot file may say how well its geometry is known (``[tolerance]``) and a problem file
how closely the controller follows the commanded pose (``[tracking]``)::

    [tolerance]                # robot file
    joint = 0.05               # each coordinate of every base and platform joint, ±
    leg_length = 0.02          # each leg's length as the controller measures it, ± (offset)
    # or, per joint: base_joint = [6 values], platform_joint = [6 values]

    [tracking]                 # problem file
    position = 0.01            # each coordinate of C, ± (robot units)
    orientation_deg = 0.005    # each of ψ, θ, φ, ± (degrees)

What is proved with them (docs/conventions.md, "Tolerances and tracking error"): leg i's
vector is ``AB_i = C + R·b_i − A_i``.  With ``A_i`` off by ``dA`` (each coordinate within
``±ta_i``), ``b_i`` by ``db`` (``±tb_i``), C by ``dC`` (``±tp``) and each Euler angle by at
most ``δ`` (radians), the real vector is ``C + dC + R'(b_i + db) − A_i − dA`` and

    |AB'_i − AB_i| ≤ |dC| + |dA| + |R'·db| + |(R' − R)·b_i|
                  ≤ √3·tp + √3·ta_i + √3·tb_i + 3δ·|b_i|

since ``|R'·db| = |db|`` (R' is a rotation) and ``R = Rz(ψ)·Rx(θ)·Rz(φ)`` is a product of
three rotations about fixed axes: telescoping ``R' − R`` into three terms, each is a
rotation (norm 1) times ``(Rk(α') − Rk(α))`` times a rotation, and
``|(Rk(α') − Rk(α))·v| = 2|sin((α' − α)/2)|·|v_⊥| ≤ |α' − α|·|v|``.  So the real leg
length is within ``m_i = √3·(ta_i + tb_i + tp) + 3δ·|b_i|`` of the nominal one (triangle
inequality), and within ``m_i + leg_length`` of what the controller takes it to be.  The
legs of every robot in the tolerance box, at every pose in the tracking box of a commanded
pose, are within ``[leg_min, leg_max]`` when the nominal legs at the commanded pose are
within ``[leg_min + m_i + e, leg_max − m_i − e]``: the *certified leg limits*
(:func:`certified_limits`, computed in exact rational arithmetic and rounded outward).

The leg interference and the keep-outs are certified over the tolerances too, with their
clearances increased by margins of the same kind (:mod:`critera.model.body_margins`).  The
singularity measure, the criterion's domain and ``criterion_max`` are certified over them by
enclosing det M, det J_n, σ and τ over the box of joints and the tracking box
(:mod:`critera.kinematics.tolerance_box`, from the bounds of :func:`geometry_box`), and
``solve`` bounds the criterion over them on each certified range
(:mod:`critera.postsolve.tolerance_bounds`); the criterion's bracket and the plugins'
constraints are the nominal robot's at the commanded poses (:data:`COVERS`).
``verify`` certifies the same over the tolerances along its segments (the tracking box on
the controller's x y z and A B C, whose rotation is a product of three rotations about
fixed axes as well), and bounds the criterion over them from above; its lower bounds, the
criterion's accuracy and the constraints of plugins that do not read ``ictx.actual`` are
the nominal robot's (:data:`COVERS_VERIFY`).
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from critera.intervals.rounding import PI_UP, fraction_bounds, sqrt_fraction_up

TOLERANCE_KEYS = ("joint", "base_joint", "platform_joint", "leg_length")
TRACKING_KEYS = ("position", "orientation_deg")

#: What a certificate covers when tolerances or a tracking error are given (the reports
#: print it; never more than is proved).
COVERS = ("the leg-length limits, the leg interference, the keep-outs, the singularity "
          "measure, the criterion's domain and criterion_max hold for every robot within the "
          "tolerances and every pose within the tracking box of the commanded pose (the load "
          "as stated), and so does the bound 'UB over the tolerance box' "
          "(upper_bound_tolerances) of solve, of a batch of poses and of map (over each "
          "cell), and so do the constraints of the plugins that read the enclosures over "
          "the boxes (ictx.actual; the shipped ones do); the criterion's bracket [LB, UB] "
          "and the other plugins' constraints are certified for the nominal robot at the "
          "commanded pose only")
#: What a ``verify`` certificate covers under tolerances (its segments' kinematics is
#: enclosed over the boxes, :mod:`critera.kinematics.tolerance_box`).
COVERS_VERIFY = ("the leg-length limits, the leg interference, the keep-outs, the singularity "
                 "measure, the criterion's domain and the criterion's certified upper bounds "
                 "hold for every robot within the tolerances and every pose within the "
                 "tracking box (x y z and the controller's A B C) of every commanded pose "
                 "along the segments (the load as stated), and so do the constraints of the "
                 "plugins that read the enclosures over the boxes (ictx.actual; the shipped "
                 "ones do); the criterion's lower bounds and accuracy, and the other plugins' "
                 "constraints, are the nominal robot's at the commanded poses")
#: What the reports say when none is given.
NOMINAL_ONLY = "certified for the nominal robot only (no [tolerance], no [tracking])"

_PI_UP = Fraction(PI_UP)  # > π (math.pi < π)


def decimal(value: float) -> Fraction:
    """The decimal number the user wrote (``0.01`` -> 1/100), exactly."""
    if isinstance(value, int) and not isinstance(value, bool):
        return Fraction(value)
    return Fraction(repr(float(value)))


@dataclass(frozen=True)
class Tolerance:
    """A robot file's ``[tolerance]``: ``base_joint[i]`` / ``platform_joint[i]`` bound each
    coordinate of A_i / b_i (±, robot units), ``leg_length`` each leg's length offset (±)."""

    base_joint: tuple = (0.0,) * 6
    platform_joint: tuple = (0.0,) * 6
    leg_length: float = 0.0

    @property
    def is_zero(self) -> bool:
        return not (any(self.base_joint) or any(self.platform_joint) or self.leg_length)

    def as_dict(self) -> dict:
        return {"base_joint": [float(v) for v in self.base_joint],
                "platform_joint": [float(v) for v in self.platform_joint],
                "leg_length": float(self.leg_length)}


@dataclass(frozen=True)
class Tracking:
    """A problem file's ``[tracking]``: the platform's position within ± ``position`` per
    coordinate of the commanded one, each Euler angle within ± ``orientation_deg``."""

    position: float = 0.0
    orientation_deg: float = 0.0

    @property
    def is_zero(self) -> bool:
        return not (self.position or self.orientation_deg)

    def as_dict(self) -> dict:
        return {"position": float(self.position), "orientation_deg": float(self.orientation_deg)}


def _sqrt_up(q: Fraction) -> Fraction:
    """A float ≥ √q, as a Fraction."""
    return Fraction(sqrt_fraction_up(q))



def float_up(q) -> float:
    """The least float ≥ ``q`` (``+inf`` above the floats: a tolerance too large for them)."""
    return fraction_bounds(q)[1]


def float_down(q) -> float:
    """The greatest float ≤ ``q`` (``−inf`` below the floats)."""
    return fraction_bounds(q)[0]


@dataclass(frozen=True)
class GeometryBox:
    """The bounds the enclosures over the tolerance and tracking boxes are built from
    (:mod:`critera.kinematics.tolerance_box`), each rounded up: the actual position within
    ``± position`` of the commanded one per coordinate and each Euler angle within
    ``± angle`` radians; per leg (arrays (6,)), ``leg_shift`` ``m_i = √3·(ta_i + tb_i + tp)
    + 3δ·|b_i|``, the most the actual leg vector ``AB'_i`` differs from the nominal one at
    the commanded pose (in norm: the leg margin without the leg-length tolerance),
    ``platform_shift`` ``c_i = √3·tb_i + 3δ·|b_i|``, the most ``CB'_i = R'·(b_i + db)``
    differs from ``CB_i = R·b_i``, ``norm_b`` ``|b_i|``, ``ab_shift`` ``tp + ta_i + √3·tb_i +
    3δ·|b_i|``, the most each coordinate of ``AB'_i`` differs from that of ``AB_i``, and
    ``d_shift`` ``√2·(tp + ta_i)``, the most any two coordinates of ``D'_i = C' − A'_i``
    differ from those of ``D_i = C − A_i`` (in norm)."""

    position: float
    angle: float
    leg_shift: np.ndarray
    platform_shift: np.ndarray
    norm_b: np.ndarray
    ab_shift: np.ndarray
    d_shift: np.ndarray


def geometry_box(robot) -> GeometryBox | None:
    """The :class:`GeometryBox` of ``robot``'s ``[tolerance]`` and ``[tracking]``, or None
    when neither moves a joint or the pose (no joint tolerance, no tracking error: a
    leg-length tolerance alone changes no kinematics, only the leg margins).  The bounds
    are computed in exact rational arithmetic (√3, |b_i| and π from above) and rounded up."""
    tol = robot.tolerance or Tolerance()
    trk = robot.tracking or Tracking()
    if not (any(tol.base_joint) or any(tol.platform_joint) or trk.position
            or trk.orientation_deg):
        return None
    sqrt3, ta, tb, tp, delta, _, _ = margin_terms(robot.platform, tol, trk)
    P = np.asarray(robot.platform, float)
    norm_b = [_sqrt_up(sum(Fraction(float(c)) ** 2 for c in P[i])) for i in range(6)]
    up = lambda qs: np.array([float_up(q) for q in qs])  # noqa: E731
    sqrt2 = _sqrt_up(Fraction(2))
    return GeometryBox(float_up(tp), float_up(delta),
                       up(sqrt3 * (ta[i] + tb[i] + tp) + 3 * delta * norm_b[i] for i in range(6)),
                       up(sqrt3 * tb[i] + 3 * delta * norm_b[i] for i in range(6)), up(norm_b),
                       up(tp + ta[i] + sqrt3 * tb[i] + 3 * delta * norm_b[i] for i in range(6)),
                       up(sqrt2 * (tp + ta[i]) for i in range(6)))


def margin_terms(platform, tolerance: Tolerance | None, tracking: Tracking | None):
    """The exact terms of the margins: ``(sqrt3, ta, tb, tp, delta, norm_b, e)``, √3 and
    each ``|b_i|`` from above, ``delta`` the angle tolerance in radians from above (π
    taken from above), the rest the decimals as written."""
    tol = tolerance or Tolerance()
    trk = tracking or Tracking()
    sqrt3 = _sqrt_up(Fraction(3))
    tp = decimal(trk.position)
    delta = decimal(trk.orientation_deg) * _PI_UP / 180
    P = np.asarray(platform, float)
    norm_b = [_sqrt_up(sum(Fraction(float(c)) ** 2 for c in P[i])) if delta else Fraction(0)
              for i in range(6)]
    return (sqrt3, [decimal(v) for v in tol.base_joint], [decimal(v) for v in tol.platform_joint],
            tp, delta, norm_b, decimal(tol.leg_length))


def exact_margins(platform, tolerance: Tolerance | None, tracking: Tracking | None) -> list:
    """``m_i + leg_length`` for each leg, as exact Fractions that bound the true margin from
    above (√3, |b_i| and π taken from above)."""
    tol = tolerance or Tolerance()
    trk = tracking or Tracking()
    if tol.is_zero and trk.is_zero:
        return [Fraction(0)] * 6
    sqrt3, ta, tb, tp, delta, norm_b, e = margin_terms(platform, tol, trk)
    return [sqrt3 * (ta[i] + tb[i] + tp) + 3 * delta * norm_b[i] + e for i in range(6)]


def certified_limits(leg_min, leg_max, platform, tolerance, tracking):
    """``(margin, lo, hi)``: each leg's margin (float, rounded up) and the certified leg
    limits ``leg_min + margin`` (rounded up) and ``leg_max − margin`` (rounded down), three
    ``(6,)`` arrays.  With no tolerance and no tracking error: zeros and ``leg_min``,
    ``leg_max`` themselves."""
    ms = exact_margins(platform, tolerance, tracking)
    lo_n, hi_n = np.asarray(leg_min, float), np.asarray(leg_max, float)
    if not any(ms):
        return np.zeros(6), lo_n, hi_n
    margin = np.array([float_up(m) for m in ms])
    lo = np.array([float_up(Fraction(float(lo_n[i])) + ms[i]) for i in range(6)])
    hi = np.array([float_down(Fraction(float(hi_n[i])) - ms[i]) for i in range(6)])
    return margin, lo, hi


def tolerance_record(robot, scale=None, kind: str = "pose", covers: str = COVERS) -> dict:
    """What is certified under tolerances, for the JSON (``provenance.tolerance``, verify's
    ``tolerance``): the tolerances and tracking error given, each leg's margin and its
    certified limits, and what they cover (``covers``: :data:`COVERS`, or
    :data:`COVERS_VERIFY` for verify); ``scale``: the largest scale found of a pose or a
    trajectory (``kind``) refused under them."""
    tol, trk = robot.tolerance, robot.tracking
    if not robot.has_tolerances:
        return {"given": False, "covers": NOMINAL_ONLY,
                "tolerance": None if tol is None else tol.as_dict(),
                "tracking": None if trk is None else trk.as_dict()}
    out = {"given": True, "covers": covers,
            "tolerance": (tol or Tolerance()).as_dict(),
            "tracking": (trk or Tracking()).as_dict(),
            "leg_margin": [float(v) for v in robot.leg_margin],
            "certified_leg_min": [float(v) for v in robot.cert_leg_min],
            "certified_leg_max": [float(v) for v in robot.cert_leg_max],
            "margin": "m_i = sqrt(3)*(base_joint_i + platform_joint_i + position) + "
                      "3*orientation*|b_i| + leg_length, rounded up; the nominal legs are "
                      "certified within [leg_min + m_i, leg_max - m_i]"}
    if scale is not None:
        out["largest_scale"] = {"certified": scale[0], "refused": scale[1],
                                "meaning": scale_words(scale, kind)}
    return out


def scale_words(scale, kind: str = "pose") -> str:
    """The sentence for a pose (``kind`` "pose") or a trajectory (``"trajectory"``) refused
    under the tolerances (:func:`largest_scale`, :func:`largest_trajectory_scale`)."""
    lo, hi = scale
    what = "every step " if kind == "trajectory" else ""
    if lo == 0.0:
        return (f"refused even with every tolerance and tracking error scaled by {hi:g} "
                "(bisection): certified for the nominal robot only")
    return (f"{what}certified with every tolerance and tracking error scaled by {lo:g}, not "
            f"with those given (bisection: refused at {hi:g})")


def tolerance_words(robot, ascii: bool = False, covers: str = COVERS) -> str:
    """One line for the summaries and the program header (``ascii``: ``+-`` and ``deg`` for
    ``±`` and ``°``): the tolerances certified and what they cover, or that the certificate
    is for the nominal robot only (``covers``: :data:`COVERS`, or :data:`COVERS_VERIFY`)."""
    text = _tolerance_words(robot, covers)
    return text.replace("±", "+-").replace("°", " deg") if ascii else text


def _tolerance_words(robot, covers: str) -> str:
    if not robot.has_tolerances:
        return NOMINAL_ONLY
    tol = robot.tolerance or Tolerance()
    trk = robot.tracking or Tracking()

    def one(values):
        vs = sorted(set(float(v) for v in values))
        return f"{vs[0]:g}" if len(vs) == 1 else f"{vs[0]:g}..{vs[-1]:g}"

    return (f"tolerances: base joints ±{one(tol.base_joint)}, platform joints "
            f"±{one(tol.platform_joint)}, leg length ±{tol.leg_length:g}; tracking: position "
            f"±{trk.position:g}, angles ±{trk.orientation_deg:g}°; leg margin up to "
            f"{float(np.max(robot.leg_margin)):.4g}. Covered: {covers}")


def scaled(robot, s: float):
    """``robot`` with its tolerance and tracking error scaled by ``s`` (≥ 0), each scaled
    value rounded up: the robot certified is at least as uncertain as ``s`` times the
    given one."""
    import dataclasses

    def up(v):
        return float_up(decimal(v) * Fraction(s)) if v else 0.0

    tol, trk = robot.tolerance, robot.tracking
    tol = None if tol is None else Tolerance(tuple(up(v) for v in tol.base_joint),
                                             tuple(up(v) for v in tol.platform_joint),
                                             up(tol.leg_length))
    trk = None if trk is None else Tracking(up(trk.position), up(trk.orientation_deg))
    return dataclasses.replace(robot, tolerance=tol, tracking=trk)


def largest_scale(problem, solve, halvings: int = 6):
    """For a pose ``problem`` whose robot has tolerances: ``(lo, hi)``, a scale factor ``lo``
    of the tolerance box at which ``solve`` (a function of a problem, returning a result)
    certifies the pose (status ok) and ``hi`` one at which it does not, found by bisection
    on [0, 1] (``halvings`` solves after the nominal one); None when the nominal robot
    itself is not certified (the tolerances are not what fails).  Each ``lo`` is proved by
    the solve run at it; between ``lo`` and ``hi`` nothing is claimed."""
    import dataclasses

    def ok(s):
        return solve(dataclasses.replace(problem, robot=scaled(problem.robot, s))).status == "ok"

    return bisect_scale(ok, halvings)


def bisect_scale(ok, halvings: int):
    """``(lo, hi)`` with ``ok(lo)`` True and ``hi`` the least scale tried at which ``ok`` was
    False (1 if it never was), by bisection on [0, 1] after ``ok(0)``; None when ``ok(0)`` is
    False.  ``ok(s)`` is called once per scale (``halvings`` + 1 calls in all): nothing is
    claimed between ``lo`` and ``hi``."""
    if not ok(0.0):
        return None
    lo, hi = 0.0, 1.0
    for _ in range(halvings):
        mid = 0.5 * (lo + hi)
        if ok(mid):
            lo = mid
        else:
            hi = mid
    return lo, hi


def refused_ranges(steps) -> list:
    """``[(a, b), …]``: the T-ranges of the runs of consecutive steps not certified (status
    other than ok), in order."""
    out = []
    for s in steps:
        if s.status == "ok":
            continue
        if out and out[-1][1] == s.t0:
            out[-1] = (out[-1][0], s.t1)
        else:
            out.append((s.t0, s.t1))
    return out


def largest_trajectory_scale(problem, steps, certified, halvings: int = 6):
    """For a trajectory ``problem`` whose robot has tolerances and whose ``steps`` (solved
    under them) are not all certified: ``(lo, hi)``, a scale factor ``lo`` of the tolerance
    box at which every step is certified and ``hi`` one at which some T is not, by
    bisection on [0, 1] (``halvings`` rounds after the nominal one); None when the nominal
    robot itself is not certified on every refused T-range, or when every step is
    certified.  ``certified(q)``: True when every step of the trajectory problem ``q`` is
    certified.  Only the refused T-ranges (:func:`refused_ranges`) are solved again, each
    alone (the trajectory restricted to it, no comparison laws): a step certified under
    the given tolerances holds for every robot and pose of their box, which holds the box
    of any smaller scale, so it is certified at ``lo`` as well.  Each ``lo`` is proved by the
    solves run at it; between ``lo`` and ``hi`` nothing is claimed; the laws are not rebuilt."""
    import dataclasses

    ranges = refused_ranges(steps)
    if not ranges:
        return None
    parts = [dataclasses.replace(problem, compare=[], trajectory=dataclasses.replace(
        problem.trajectory, T0=a, T1=b)) for a, b in ranges]

    def ok(s):
        return all(certified(dataclasses.replace(q, robot=scaled(q.robot, s))) for q in parts)

    return bisect_scale(ok, halvings)
