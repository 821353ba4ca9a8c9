"""Progress events the solvers yield; the terminal layer draws them (no rich here)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class PoseProgress:
    iteration: int
    live_boxes: int
    boxes_evaluated: int
    upper_bound: float
    lower_bound: float
    elapsed_s: float


@dataclass(frozen=True)
class TrajectoryProgress:
    """One iteration of the trajectory solver (all live steps together).

    ``steps_done`` of ``steps_total`` steps are finished (certified or failed at
    dt_min); ``steps_total`` grows when steps are halved.  ``live_ranges`` φ-ranges
    with ``live_cells`` T-cells between them are still open.
    """

    steps_done: int
    steps_total: int
    steps_failed: int
    live_ranges: int
    live_cells: int
    boxes_evaluated: int
    round: int
    elapsed_s: float
