"""The ``[trajectory]`` table of problem files (docs/formats.md, problem files): the tool
path file, its time range and steps, the time base (``time = "parameter"``, ``"feed"``,
``"seconds"``) and the limits of the smooth φ law; CL data converted to the robot's unit.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import critera.model.problem as pm
from critera.errors import InputError, suggest, warn_input
from critera.model.guards import check_maple_angles
from critera.model.maple_files import load_trajectory_file
from critera.model.problem import Trajectory, degrees_to_radians, format_number, setting_error
from critera.model.problem_schema import (
    SECONDS_KEYS,
    TIME_BASES,
    TRAJECTORY_KEYS,
    ProblemContext,
    check_keys,
    existing_file,
    placement_table,
    read_with_loader,
    string_at,
)
from critera.model.robot import check_number, type_name
from critera.model.toolpath import DEFAULT_PATH_TOLERANCE_MM, MM_PER_UNIT, default_path_tolerance

def trajectory_table(ctx: ProblemContext) -> Trajectory:
    """The ``[trajectory]`` table: the tool path read by its loader, with the table's
    time range, steps, time base and smooth-law limits (and ``[placement]`` applied)."""
    table = ("trajectory",)
    d = ctx.data["trajectory"]
    check_keys(ctx, d, table, TRAJECTORY_KEYS, ("file",))
    T0, T1 = pm.DEFAULT_T
    if "T" in d:
        T = d["T"]
        if not isinstance(T, list) or len(T) != 2:
            raise ctx.err(
                f"'T' must be two increasing numbers [T_start, T_end], got {type_name(T)}"
                + (f" of {len(T)}" if isinstance(T, list) else ""),
                ctx.at_value(*table, "T"),
            )
        T0, T1 = (check_number(v, "'T'", ctx.src, ctx.filename, table + ("T",), (i,)) for i, v in enumerate(T))
        if not T0 < T1:
            raise ctx.err(
                f"'T' must be two increasing numbers [T_start, T_end], got [{format_number(T0)}, {format_number(T1)}]",
                ctx.at_value(*table, "T"),
            )
    time = _time_base(ctx, d)
    dt_key = "dt_s" if "dt_s" in d else "dt"
    dt_min_key = "dt_min_s" if "dt_min_s" in d else "dt_min"
    dt = _tsetting(ctx, d, dt_key, pm.DEFAULT_DT)
    dt_min = _tsetting(ctx, d, dt_min_key, pm.DEFAULT_DT_MIN)
    if dt_min > dt:
        where = dt_min_key if dt_min_key in d else dt_key
        raise ctx.err(
            f"'{dt_min_key}' ({format_number(dt_min)}) must be <= '{dt_key}' ({format_number(dt)})",
            ctx.at_value(*table, where),
        )
    rapid_feed = None
    if "rapid_feed" in d:
        rapid_feed = check_number(d["rapid_feed"], "'rapid_feed'", ctx.src, ctx.filename,
                                  table + ("rapid_feed",))
        if not rapid_feed > 0:
            raise ctx.err(f"'rapid_feed' (the feed of RAPID moves, length units per minute) "
                          f"must be > 0, got {format_number(rapid_feed)}",
                          ctx.at_value(*table, "rapid_feed"))
    rate, accel = _rate_setting(ctx, d), _accel_setting(ctx, d)
    smooth = _smooth_law_setting(ctx, d)
    tolerance = _path_tolerance(ctx, d)
    path = existing_file(ctx, table, "file", "trajectory file")
    traj = read_with_loader("trajectory", path, ctx.registry, load_trajectory_file)
    if not isinstance(traj, Trajectory):
        raise ctx.err(f"the trajectory loader returned {type(traj).__name__}, not a Trajectory",
                      ctx.at_value(*table, "file"))
    if traj.table is not None:
        traj = dataclasses.replace(traj, table=cl_in_robot_units(
            arcs_within(traj.table, path, tolerance, ctx.robot_units), ctx.robot_units))
    traj = _timed(ctx, d, traj, time, rapid_feed)
    if traj.table is not None:  # tabulated (CL data): T within the knots, by default all of them
        lo, hi = float(traj.table.T[0]), float(traj.table.T[-1])
        if "T" not in d:
            T0, T1 = lo, hi
        else:
            for i, v in enumerate((T0, T1)):
                if not lo <= v <= hi:
                    raise ctx.err(
                        f"'T' = [{format_number(T0)}, {format_number(T1)}] is outside the tool path: "
                        f"its knots span [{format_number(lo)}, {format_number(hi)}] ('{d['file']}')",
                        ctx.at_value(*table, "T", index=(i,)),
                    )
    err = pm.steps_error(T0, T1, dt)
    if err:
        raise ctx.err(err, ctx.at_value(*table, "dt" if "dt" in d else "file"))
    traj = dataclasses.replace(traj, T0=T0, T1=T1, dt=dt, dt_min=dt_min,
                               phi_rate_max=rate, phi_accel_max=accel, time=time,
                               rapid_feed=rapid_feed, smooth_law=smooth,
                               path_tolerance=tolerance)
    if traj.table is None:  # angles that look like degrees: a warning (critera.model.guards)
        check_maple_angles(traj, ctx.registry)
    placement = placement_table(ctx)
    return placement.apply_trajectory(traj) if placement is not None else traj


def cl_in_robot_units(table, robot_units: str | None):
    """CL data in the robot's length unit.  APT files whose unit is known (a ``UNITS``
    record, or records that name one: ``FEDRAT/…,IPM``, ``INCHES``) are read in mm (inches
    converted); when the robot file states its ``units`` they are converted to it (lengths
    and feeds: durations do not change).  An APT file with no unit (and a CSV table) is
    taken as written, in the robot's unit; beside a robot that states its unit, the APT
    file gets a warning naming that assumption.  A robot that states no unit takes APT
    lengths in mm (the note in ``info`` says so)."""
    info = dict(table.info or {})
    units = str(info.get("units", ""))
    if info.get("format") != "APT/CLDATA":
        return table
    if info.get("length_unit") is None:
        info["units"] = ("as written (no UNITS record, no unit named by any record), in the "
                         "robot's unit" + (f" ({robot_units})" if robot_units else ""))
        if robot_units:
            line = int(table.lines[0]) if table.lines is not None and len(table.lines) else None
            warn_input(f"no UNITS record, and no record names a unit: the lengths are taken "
                       f"as written, in the robot file's unit ({robot_units}); add UNITS/MM or "
                       "UNITS/INCHES if they are not", table.source or None, line,
                       1 if line else None, _source_text(table))
        return dataclasses.replace(table, info=info)
    if robot_units is None or robot_units == "mm":
        if robot_units is None:
            info["units"] = units + "; the robot file states no units: taken as mm"
        return dataclasses.replace(table, info=info)
    k = 1.0 / MM_PER_UNIT[robot_units]
    info["units"] = f"{units}, converted to the robot's {robot_units} (× {k:.6g})"
    if "feed" in info:
        info["feed"] = str(info["feed"]).replace("mm/min", f"{robot_units}/min")
    feed = None if table.feed is None else table.feed * k
    return dataclasses.replace(table, x=table.x * k, y=table.y * k, z=table.z * k, feed=feed,
                               info=info)


def _source_text(table) -> str | None:
    """The text of the table's source file (None: not readable), for a warning's caret."""
    from critera.model.tomlsource import read_text

    try:
        return read_text(Path(table.source), "CL data file") if table.source else None
    except InputError:
        return None


def _path_tolerance(ctx: ProblemContext, d: dict) -> float:
    """``[trajectory] path_tolerance`` (the robot's length unit, > 0), else the default of
    :func:`critera.model.toolpath.default_path_tolerance` for the robot's unit."""
    if "path_tolerance" not in d:
        return default_path_tolerance(ctx.robot_units)
    value = check_number(d["path_tolerance"], "'path_tolerance'", ctx.src, ctx.filename,
                         ("trajectory", "path_tolerance"))
    if not value > 0:
        raise ctx.err(f"'path_tolerance' (the largest distance of the points critera follows "
                      f"from the path meant, in the robot's length unit) must be > 0, got "
                      f"{format_number(value)}", ctx.at_value("trajectory", "path_tolerance"))
    return float(value)


def arcs_within(table, path, tolerance: float, robot_units: str | None):
    """``table``, read again when its APT ``CIRCLE`` arcs were interpolated at another
    tolerance than ``tolerance`` (the robot's unit; the reader's is in mm)."""
    if not table.arcs or (table.info or {}).get("format") != "APT/CLDATA":
        return table
    mm = tolerance * MM_PER_UNIT.get(robot_units or "mm", 1.0)
    if mm == DEFAULT_PATH_TOLERANCE_MM:
        return table
    from critera.model.apt_files import read_apt  # the APT reader: only for a CL file

    return read_apt(path, mm)


def _smooth_law_setting(ctx: ProblemContext, d: dict) -> str | None:
    """``[trajectory] smooth_law``: ``"slack"``, ``"taut"`` or ``"minimax"`` (None: not
    given, the default)."""
    if "smooth_law" not in d:
        return None
    value = string_at(ctx, d, ("trajectory",), "smooth_law")
    if value not in pm.SMOOTH_LAWS:
        raise ctx.err(f"unknown smooth law '{value}'{suggest(value, pm.SMOOTH_LAWS)}: "
                      "'smooth_law' is \"slack\" (the default: the least φ motion within "
                      "law_slack of the optimal law's largest bound, every turn proved "
                      "feasible), \"taut\" (the least φ variation within the certified ranges) "
                      "or \"minimax\" (every turn proved feasible, the least certified largest "
                      "bound)", ctx.at_value("trajectory", "smooth_law"))
    return value


def _time_base(ctx: ProblemContext, d: dict) -> str:
    """``[trajectory] time`` (default ``"parameter"``), after checking that the keys in
    seconds have a time base in seconds and that no setting is given twice."""
    table = ("trajectory",)
    time = "parameter"
    if "time" in d:
        time = string_at(ctx, d, table, "time")
        if time not in TIME_BASES:
            raise ctx.err(f"unknown time base '{time}'{suggest(time, TIME_BASES)}: 'time' is "
                          '"parameter" (T is the path parameter; the default), "feed" (T is '
                          'time in seconds, from the CL data\'s feeds) or "seconds" (T already '
                          "is time in seconds)", ctx.at_value(*table, "time"))
    for key, twin in SECONDS_KEYS.items():
        if key not in d:
            continue
        if time == "parameter":
            raise ctx.err(f"'{key}' is in seconds, and T is not time: set [trajectory] "
                          'time = "feed" (T in seconds from the CL data\'s feeds) or "seconds" '
                          "(T already is time in seconds)" + (f", or give '{twin}' per unit T"
                                                              if twin else ""),
                          ctx.at_key(*table, key))
        if twin is not None and twin in d:
            first, second = sorted((key, twin), key=lambda k: tuple(v or 0 for v in ctx.at_key(*table, k)))
            raise ctx.err(f"[trajectory] sets both '{twin}' and '{key}' (with time in seconds "
                          "one unit of T is one second: they are the same setting); keep one",
                          ctx.at_key(*table, second))
    return time


def _timed(ctx: ProblemContext, d: dict, traj: Trajectory, time: str, rapid_feed) -> Trajectory:
    """The trajectory with T in seconds when ``time`` says so (CL data timed from its
    feeds), after checking the time base fits the trajectory file."""
    table = ("trajectory",)
    tab = traj.table
    has_t = tab is not None and bool((tab.info or {}).get("t_column"))
    if time == "feed":
        if tab is None:
            raise ctx.err('time = "feed" needs CL data with feeds (APT FEDRAT/RAPID, or a CSV '
                          "t or feed column); a MAPLE path has no feed (if its T is time in "
                          'seconds, write time = "seconds")', ctx.at_value(*table, "time"))
        if has_t:
            return traj  # the t column is the time, in seconds
        if tab.feed is None:
            raise ctx.err(f"time = \"feed\": '{d['file']}' has no feed (no FEDRAT or RAPID "
                          "record, no feed or t column): its time cannot be computed",
                          ctx.at_value(*table, "time"))
        from critera.model.cldata import table_seconds

        seconds = table_seconds(tab, rapid_feed)  # an error points into the CL file
        info = dict(tab.info or {}, T="time in seconds from the feeds (FEDRAT"
                    + (f"; RAPID at rapid_feed = {format_number(rapid_feed)}" if rapid_feed else "")
                    + ")")
        return dataclasses.replace(traj, table=dataclasses.replace(tab, T=seconds, info=info))
    if time == "seconds" and tab is not None and not has_t:
        raise ctx.err(f"time = \"seconds\": '{d['file']}' has no t column, so its T is the "
                      'normalised path length, not time: write time = "feed" (time from its '
                      "feeds) or add a t column in seconds", ctx.at_value(*table, "time"))
    return traj


def _rate_setting(ctx: ProblemContext, d: dict) -> float | None:
    """``phi_rate_max_deg`` (degrees per unit T, >= 0) or ``phi_rate_max_deg_s`` (degrees
    per second, T in seconds) in radians per unit T, or None."""
    key = "phi_rate_max_deg_s" if "phi_rate_max_deg_s" in d else "phi_rate_max_deg"
    if key not in d:
        return None
    per = "degrees per second" if key.endswith("_s") else "degrees per unit T"
    value = check_number(d[key], f"'{key}'", ctx.src, ctx.filename, ("trajectory", key))
    if value < 0:
        raise ctx.err(f"'{key}' (the largest rate of the smooth φ law, {per}) "
                      f"must be >= 0, got {format_number(value)}", ctx.at_value("trajectory", key))
    return float(degrees_to_radians(value))


def _accel_setting(ctx: ProblemContext, d: dict) -> float | None:
    """``phi_accel_max_deg_s2`` (degrees per second², >= 0) in radians per unit T², or None."""
    key = "phi_accel_max_deg_s2"
    if key not in d:
        return None
    value = check_number(d[key], f"'{key}'", ctx.src, ctx.filename, ("trajectory", key))
    if value < 0:
        raise ctx.err(f"'{key}' (the largest acceleration of the smooth φ law, degrees per "
                      f"second²) must be >= 0, got {format_number(value)}",
                      ctx.at_value("trajectory", key))
    return float(degrees_to_radians(value))


def _tsetting(ctx: ProblemContext, d: dict, key: str, default: float) -> float:
    """A step setting of ``[trajectory]`` (``dt``, ``dt_min`` or their ``_s`` twins)."""
    if key not in d:
        return default
    value = check_number(d[key], f"'{key}'", ctx.src, ctx.filename, ("trajectory", key))
    base = SECONDS_KEYS.get(key) or key
    err = setting_error(base, value)
    if err:
        if base != key:
            err = err.replace(f"'{base}'", f"'{key}'", 1).replace("the time step", "the time step, s")
        raise ctx.err(err, ctx.at_value("trajectory", key))
    return value
