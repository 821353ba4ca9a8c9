"""``critera place``: where to put the part.  A sampled search over the ``[placement]``
of a trajectory problem (dx × dy × dz × rotation), each candidate's φ law solved and
certified as ``critera solve`` would (docs/placement.md)."""

from critera.placement_search.candidates import OBJECTIVES, Candidate, solve_candidate
from critera.placement_search.grid import Axis, parse_axis
from critera.placement_search.search import (
    PlacementSearch,
    search_placements,
    unplaced_path,
)

__all__ = ["OBJECTIVES", "Axis", "Candidate", "PlacementSearch", "parse_axis",
           "search_placements", "solve_candidate", "unplaced_path"]
