"""The live progress display of ``critera solve``, driven by the solvers' events.

The solvers only call a callback with the events of :mod:`critera.solver.events`
(they never import rich); :func:`progress_callback` turns them into a rich
progress bar.  It draws on a terminal only: when the console is not a terminal
(a pipe, a log file, CI) or the display is disabled (``--quiet``), the callback
does nothing, so logs stay clean — except for warnings (a checkpoint line that
``--resume`` does not trust), always printed as a line ``warning: …``.  The bar is
transient: it disappears when the solve ends, leaving the final summary alone on
the screen.
"""

from __future__ import annotations

from contextlib import contextmanager

from critera.solver.events import CheckpointRejected, PoseProgress, TrajectoryProgress


def _warning(console, event) -> bool:
    """Print a warning event (a checkpoint line not trusted) as ``warning: …``; True if
    ``event`` was one.  Warnings are printed whatever the terminal and ``--quiet``."""
    if isinstance(event, CheckpointRejected):
        console.print(f"warning: {event.message}", markup=False, highlight=False, soft_wrap=True)
        return True
    return False


class _Display:
    """One rich Progress with one task, started on the first event (a bar with
    steps done / total and time remaining for a trajectory, a spinner for a pose)."""

    def __init__(self, console):
        self.console = console
        self.progress = None
        self.task = None

    def _start(self, trajectory: bool) -> None:
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            SpinnerColumn,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        columns = [SpinnerColumn(), TextColumn("[bold]{task.description}")]
        if trajectory:
            columns += [BarColumn(bar_width=16), MofNCompleteColumn()]
        columns += [TextColumn("{task.fields[info]}"), TimeElapsedColumn()]
        if trajectory:
            columns += [TextColumn("eta"), TimeRemainingColumn()]
        self.progress = Progress(*columns, console=self.console, transient=True)
        self.progress.start()

    def stop(self) -> None:
        if self.progress is not None:
            self.progress.stop()

    def __call__(self, event) -> None:
        if _warning(self.console, event):
            return
        if isinstance(event, TrajectoryProgress):
            failed = f", [red]{event.steps_failed} failed[/]" if event.steps_failed else ""
            live = event.live_ranges + event.live_cells
            info = f"boxes {_k(live)} live, {_k(event.boxes_evaluated)} done{failed}"
            if self.progress is None:
                self._start(trajectory=True)
                self.task = self.progress.add_task("steps certified", total=event.steps_total, info=info)
            self.progress.update(self.task, total=event.steps_total, completed=event.steps_done,
                                 info=info)
        elif isinstance(event, PoseProgress):
            info = (f"LB {event.lower_bound:.8g}, UB {event.upper_bound:.8g}, "
                    f"{event.live_boxes} live boxes, {event.boxes_evaluated} evaluated")
            if self.progress is None:
                self._start(trajectory=False)
                self.task = self.progress.add_task("pose", total=None, info=info)
            self.progress.update(self.task, info=info)


def _k(n: int) -> str:
    """A count, short: 950, 12.3k, 4.56M."""
    n = int(n)
    if n < 10_000:
        return str(n)
    if n < 1_000_000:
        return f"{n / 1000:.1f}k"
    return f"{n / 1e6:.2f}M"


@contextmanager
def quiet_callback(make_console):
    """Yield a function to give the solver as ``progress`` under ``--quiet``: it draws
    nothing and prints the warning events (:class:`CheckpointRejected`) as a line
    ``warning: …`` on the console ``make_console()`` makes, the first time one comes (a
    run with no warning never makes a console, nor imports rich)."""
    made = []

    def warnings_only(event) -> None:
        if isinstance(event, CheckpointRejected):
            if not made:
                made.append(make_console())
            _warning(made[0], event)

    yield warnings_only


@contextmanager
def progress_callback(console, enabled: bool = True):
    """Yield a function to give the solver as ``progress``.

    It draws the events (:class:`PoseProgress`, :class:`TrajectoryProgress`) as a
    transient progress bar on ``console`` — only when ``enabled`` and
    ``console.is_terminal``; otherwise it ignores them and nothing is written.
    Warning events (:class:`CheckpointRejected`) are printed in every case, as a line
    ``warning: …``.
    """
    if not enabled or not console.is_terminal:
        def warnings_only(event) -> None:
            _warning(console, event)

        yield warnings_only
        return
    display = _Display(console)
    try:
        yield display
    finally:
        display.stop()
