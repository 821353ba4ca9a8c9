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
