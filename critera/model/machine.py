"""The ``[machine]`` table of a robot file: what the controller's machine is, beyond the
hexapod's geometry.

``start`` is the machine's start (home) pose, where it stands before a program runs::

    [machine]
    start = { x = 0.0, y = 0.0, z = 20.0, a_deg = 0.0, b_deg = 0.0, c_deg = 0.0 }

``x y z`` the platform origin in the base frame (the robot's length unit), ``a_deg
b_deg c_deg`` LinuxCNC's roll, pitch and yaw of the G-code ``A B C`` words
(``R = Rz(C)·Ry(B)·Rx(A)``, docs/conventions.md).  A program written from a start
pose begins with a certified approach from it; ``critera verify`` certifies the first
move from it.  ``--from "X Y Z A B C"`` on ``solve`` and ``verify`` overrides it
(:func:`parse_from`).  Every error is an :class:`~critera.errors.InputError` at its
position (exit code 2).
"""

from __future__ import annotations

import math

import numpy as np

from critera.errors import InputError, suggest

MACHINE_KEYS = ("start",)
START_KEYS = ("x", "y", "z", "a_deg", "b_deg", "c_deg")


def parse_machine(data, src, filename: str, check_number) -> tuple | None:
    """The start pose of the ``[machine]`` table ``data`` (None: the table has no
    ``start``) as ``(x, y, z, A, B, C)`` floats, angles in degrees; ``check_number``
    the robot file's check of a number (:func:`critera.model.robot.check_number`)."""
    if not isinstance(data, dict):
        raise src.error("'machine' must be a table ([machine])", filename, src.value(("machine",)))
    for key in data:
        if key not in MACHINE_KEYS:
            raise src.error(f"unknown key '{key}' in [machine]{suggest(key, MACHINE_KEYS)} "
                            f"(known: {', '.join(MACHINE_KEYS)})", filename,
                            src.key(("machine", key)))
    if "start" not in data:
        return None
    start = data["start"]
    where = ("machine", "start")
    if not isinstance(start, dict):
        raise src.error("'start' must be a table { x = …, y = …, z = …, a_deg = …, b_deg = …, "
                        "c_deg = … }", filename, src.value(where))
    for key in start:
        if key not in START_KEYS:
            raise src.error(f"unknown key '{key}' in the start pose{suggest(key, START_KEYS)} "
                            f"(it has {', '.join(START_KEYS)})", filename,
                            src.key(where + (key,)))
    missing = [k for k in START_KEYS if k not in start]
    if missing:
        raise src.error(f"the start pose needs {', '.join(START_KEYS)}: missing "
                        f"{', '.join(missing)}", filename, src.value(where))
    return tuple(check_number(start[k], f"'{k}' of the start pose", src, filename, where + (k,))
                 for k in START_KEYS)


def parse_from(text: str, option: str = "--from") -> tuple:
    """``--from "X Y Z A B C"``: six finite numbers (spaces or commas between them; the
    letters X Y Z A B C before them are allowed), or an :class:`InputError` at
    ``<command line>: --from``."""
    words = text.replace(",", " ").split()
    values = []
    for k, w in enumerate(words):
        if len(words) == 6 and w[:1].upper() == "XYZABC"[k]:
            w = w[1:]
        try:
            v = float(w)
        except ValueError:
            raise InputError(f"{option}: '{w}' is not a number (give six numbers: "
                             "\"X Y Z A B C\", lengths in the robot's unit, A B C in degrees)",
                             "<command line>") from None
        if not math.isfinite(v):
            raise InputError(f"{option}: {w} is not a finite number", "<command line>")
        values.append(v)
    if len(values) != 6:
        raise InputError(f"{option}: needs six numbers \"X Y Z A B C\" (the machine's start "
                         f"pose), got {len(values)}", "<command line>")
    return tuple(values)


def start_legs(robot, start) -> np.ndarray:
    """The six leg lengths at the start pose (point kinematics: ``|p + R b_i − A_i|``
    with ``R = Rz(C)·Ry(B)·Rx(A)``); ``inf`` for a leg too long for floats."""
    with np.errstate(over="ignore", invalid="ignore"):
        return np.linalg.norm(np.asarray(start[:3], float) + platform_rotated(robot, start[3:])
                              - np.asarray(robot.base, float), axis=1)


def rpy_matrix(a_deg: float, b_deg: float, c_deg: float) -> np.ndarray:
    """``Rz(C)·Ry(B)·Rx(A)`` (degrees): LinuxCNC's ``pmRpyMatConvert``."""
    a, b, c = (math.radians(v) for v in (a_deg, b_deg, c_deg))
    ca, sa, cb, sb, cc, sc = math.cos(a), math.sin(a), math.cos(b), math.sin(b), \
        math.cos(c), math.sin(c)
    return np.array([[cc * cb, cc * sb * sa - sc * ca, cc * sb * ca + sc * sa],
                     [sc * cb, sc * sb * sa + cc * ca, sc * sb * ca - cc * sa],
                     [-sb, cb * sa, cb * ca]])


def platform_rotated(robot, abc) -> np.ndarray:
    """``R·b_i`` (6, 3) for the roll, pitch, yaw ``abc`` (degrees)."""
    return np.asarray(robot.platform, float) @ rpy_matrix(*abc).T


def check_start_legs(robot, start) -> str | None:
    """Why the start pose is not a pose of the machine (a leg outside its limits, by the
    point kinematics; None: every leg within).  An input check, not a certificate."""
    rho = start_legs(robot, start)
    for i in range(6):
        if rho[i] < robot.leg_min[i] or rho[i] > robot.leg_max[i]:
            side = (f"< leg_min {robot.leg_min[i]:g}" if rho[i] < robot.leg_min[i] else
                    f"> leg_max {robot.leg_max[i]:g}")
            return (f"the start pose puts leg {i + 1} at {rho[i]:.6g} {side}: it is not a pose "
                    "of this machine")
    return None


def start_pose(robot, from_pose: str | None) -> tuple | None:
    """The machine's start pose of a run: ``--from`` (:func:`parse_from`, and a pose whose
    legs are within their limits, else an :class:`InputError` at ``<command line>:
    --from``), else the robot file's ``[machine] start``, else None."""
    if from_pose is None:
        return robot.start
    start = parse_from(from_pose)
    why = check_start_legs(robot, start)
    if why is not None:
        raise InputError(f"--from: {why}", "<command line>")
    return start
