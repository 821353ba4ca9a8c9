"""The terminal side of a trajectory: the summary tables and the progress display."""

import io
import re
from dataclasses import replace

import pytest
from handmade_trajectory import REASON, circle_functions, scan_steps, trajectory_result
from rich.console import Console

from critera.report.progress import progress_callback, quiet_callback
from critera.report.summary import print_trajectory_result
from critera.solver.events import CheckpointRejected, PoseProgress, TrajectoryProgress
from critera.solver.result import TrajectoryStep


@pytest.fixture(scope="module")
def result():
    funcs = circle_functions()
    return trajectory_result(funcs, scan_steps(funcs, failed=(4,)), samples_per_step=3)


def render(result, width=200, terminal=True) -> str:
    buf = io.StringIO()
    con = Console(file=buf, width=width, color_system=None, force_terminal=terminal)
    print_trajectory_result(con, result)
    return buf.getvalue()


def test_summary_with_a_failed_step(result):
    out = render(result)
    assert "Steps of the φ law" in out
    assert "failed: " + REASON in out
    assert "Trajectory solve: partial" in out
    assert "9 / 1 (of 10)" in out
    assert "worst UB − LB" in out and "boxes evaluated" in out
    assert "sampled" in out and "not certified" in out
    for c in result.comparisons:
        assert c.law in out
    assert "… " not in out  # 10 steps: all listed


def long_result(result, n=200, failed=(57, 58, 150)):
    ok = result.steps[0]
    steps = []
    for k in range(n):
        t0, t1 = k / n, (k + 1) / n
        if k in failed:
            steps.append(TrajectoryStep(t0, t1, None, None, None, None, "failed", f"{REASON} #{k}"))
        else:
            steps.append(replace(ok, t0=t0, t1=t1))
    return replace(result, steps=steps)


def test_long_lists_are_cut_but_failed_steps_shown(result):
    out = render(long_result(result))
    lines = out.splitlines()
    for k in (57, 58, 150):
        assert f"{REASON} #{k}" in out
    assert any("47 more" in line for line in lines)  # steps 10..56
    assert any("91 more" in line for line in lines)  # steps 59..149
    assert any("39 more" in line for line in lines)  # steps 151..189
    assert "197 / 3 (of 200)" in out
    # the first and last ten steps are listed
    assert sum(1 for line in lines if re.search(r" ok\s*$", line)) == 20
    assert sum(1 for line in lines if re.search(r" failed\s*$", line)) == 3


def test_written_to_a_file_every_step_is_listed(result):
    """`critera solve … > out.txt` used to cut the table as on a terminal (80 of 100 rows
    hidden): a file lists every step."""
    out = render(long_result(result), terminal=False)
    lines = out.splitlines()
    assert not any(" more" in line and "…" in line for line in lines)
    assert sum(1 for line in lines if re.search(r" ok\s*$", line)) == 197
    assert sum(1 for line in lines if re.search(r" failed\s*$", line)) == 3
    assert "197 / 3 (of 200)" in out


def test_many_failed_steps_are_capped(result):
    out = render(long_result(result, n=400, failed=range(0, 400, 2)))
    # 100 failed steps listed with their reasons, the other 100 counted
    assert "… and 100 more failed steps (see --json or --csv)" in out
    assert f"{REASON} #198" in out and f"{REASON} #200" not in out


def test_a_run_stopped_before_anything_is_not_a_failed_step(result):
    """--time-limit with nothing certified: one span not solved.  The counts used to read
    "0 / 1 (of 1)", as if the solver had tried the whole path and failed."""
    gap = TrajectoryStep(0.0, 1.0, None, None, None, None, "failed",
                         "T in [0, 1]: not solved: stopped: the run reached --time-limit 30 s",
                         solved=False)
    out = render(replace(result, status="partial", steps=[gap], comparisons=[]))
    assert "(of 1)" not in out
    assert "0 / 0 (of 0); 100% of the T range not solved (the run stopped before it)" in out
    assert "step 0 [0, 1] not solved: " in out and re.search(r"not solved\s*$", out, re.M)
    # certified steps, then a span left: the share is of the whole range
    steps = result.steps[:6] + [replace(gap, t0=result.steps[6].t0)]
    out = render(replace(result, status="partial", steps=steps))
    assert "5 / 1 (of 6); 40% of the T range not solved" in out


def test_all_failed_and_no_comparisons(result):
    steps = [TrajectoryStep(0.0, 1.0, None, None, None, None, "failed", None)]
    out = render(replace(result, status="infeasible", steps=steps, comparisons=[],
                         reason="no step could be certified"))
    assert "infeasible" in out and "no reason given" in out and "no step could be certified" in out


EVENTS = [
    TrajectoryProgress(steps_done=0, steps_total=100, steps_failed=0, live_ranges=300,
                       live_cells=900, boxes_evaluated=1000, round=1, elapsed_s=0.1),
    TrajectoryProgress(steps_done=40.5, steps_total=100, steps_failed=1, live_ranges=120,
                       live_cells=300, boxes_evaluated=9000, round=2, elapsed_s=0.5),
]


def test_progress_draws_nothing_off_a_terminal():
    buf = io.StringIO()
    con = Console(file=buf, width=120)
    assert not con.is_terminal
    with progress_callback(con) as cb:
        for e in EVENTS:
            cb(e)
        cb(PoseProgress(1, 10, 100, 5.0, 1.0, 0.1))
    assert buf.getvalue() == ""


def test_progress_disabled_on_a_terminal():
    buf = io.StringIO()
    con = Console(file=buf, width=120, force_terminal=True)
    with progress_callback(con, enabled=False) as cb:
        for e in EVENTS:
            cb(e)
    assert buf.getvalue() == ""


def test_quiet_progress_makes_a_console_only_for_a_warning():
    """--quiet: nothing drawn, no console made for the progress events; a warning event
    (a checkpoint line not trusted) is still printed, on the console made then."""
    buf = io.StringIO()
    made = []

    def make():
        made.append(Console(file=buf, width=120, force_terminal=True, color_system=None))
        return made[-1]

    with quiet_callback(make) as cb:
        for e in EVENTS:
            cb(e)
        cb(PoseProgress(1, 10, 100, 5.0, 1.0, 0.1))
        assert made == [] and buf.getvalue() == ""
        first, second = (CheckpointRejected("ck.jsonl", n, None, "bad", False) for n in (3, 4))
        cb(first)
        cb(second)
    assert len(made) == 1
    assert buf.getvalue().splitlines() == [f"warning: {first.message}", f"warning: {second.message}"]


def test_progress_on_a_terminal():
    buf = io.StringIO()
    con = Console(file=buf, width=160, force_terminal=True, color_system=None)
    with progress_callback(con) as cb:
        for e in EVENTS:
            cb(e)
        task = cb.progress.tasks[0]
        assert (task.completed, task.total) == (40.5, 100)
        cb.progress.refresh()
        assert "steps certified" in buf.getvalue() and "40/100" in buf.getvalue()
        assert "1 failed" in buf.getvalue()


def test_pose_progress_on_a_terminal():
    buf = io.StringIO()
    con = Console(file=buf, width=160, force_terminal=True, color_system=None)
    with progress_callback(con) as cb:
        cb(PoseProgress(1, 10, 100, 5.0, 1.0, 0.1))
        cb.progress.refresh()
        assert "LB 1, UB 5" in buf.getvalue()
