"""Path post-processing the harness applies to every planner's path (a suite's `postprocess`).

Many ACO and sampling-based papers compare paths after a shortcut pass; doing it in the harness
makes it one named, deterministic step, the same for every planner, checked by the same exact
segment rule as the raw path (docs/metrics.md, "Smoothed paths"). The raw path is what the
planner returned and stays what is judged; the smoothed one is measured beside it.

- `shortcut`: greedy shortcutting. From the first point go straight to the farthest later point
  of the path that the segment rule lets it reach (`antbench.maps.geometry.segment_clear` under
  the map's corner rule), and repeat from there. Points are only dropped, never moved, so a
  valid path stays valid and never gets longer.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from antbench.maps.geometry import blocked_u8, segment_surely_clear
from antbench.maps.grid import GridMap

POSTPROCESSORS = ("shortcut",)


@njit(cache=True, nogil=True)
def _shortcut(blocked: np.ndarray, path: np.ndarray, closed: bool) -> np.ndarray:
    """Indices of the points the greedy shortcut keeps (the first and the last among them)."""
    n = path.shape[0]
    keep = np.empty(n, dtype=np.int64)
    keep[0] = 0
    count = 1
    i = 0
    while i < n - 1:
        j = n - 1
        while j > i + 1 and not segment_surely_clear(
            blocked, path[i, 0], path[i, 1], path[j, 0], path[j, 1], closed
        ):
            j -= 1
        keep[count] = j
        count += 1
        i = j
    return keep[:count]


def shortcut(grid: GridMap, path: np.ndarray) -> np.ndarray:
    """The greedy shortcut of a valid `path` on `grid` (module docstring); a copy."""
    points = np.ascontiguousarray(path, dtype=np.float64)
    if len(points) <= 2:
        return points.copy()
    closed = not grid.motion.corner_cutting
    return points[_shortcut(blocked_u8(grid.blocked), points, closed)]


def postprocess(name: str, grid: GridMap, path: np.ndarray) -> np.ndarray:
    """Apply the post-processing step `name` (one of POSTPROCESSORS) to a valid path."""
    if name == "shortcut":
        return shortcut(grid, path)
    raise ValueError(f"unknown post-processing step {name!r} (known: {', '.join(POSTPROCESSORS)})")
