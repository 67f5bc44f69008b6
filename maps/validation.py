"""Whether a path answers a query validly: the harness's judgement, never the planner's word."""

from __future__ import annotations

import numpy as np

from antbench.maps.geometry import blocked_u8, first_blocked_segment
from antbench.maps.grid import Cell, GridMap

# How far (in cells, along each axis) a path's first and last points may be from the start and
# goal cells' centres: an absolute tolerance, the same on a 1x4000 map as on a 20x20 one.
END_TOLERANCE = 1e-9


def invalid_reason(
    grid: GridMap, path: np.ndarray, start: Cell, goal: Cell, *, grid_moves: bool
) -> str | None:
    """None when `path` is valid for the query, else a one-line reason.

    Valid means: at least one point, first point at the start cell's centre, last at the goal's,
    every segment clear by the exact rule of `antbench.maps.geometry` for the map's motion model,
    and, when
    `grid_moves` (grid planners), every segment one legal move of the motion model.
    """
    pts = np.asarray(path, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) == 0:
        return f"path must be a non-empty (N, 2) array, got shape {pts.shape}"
    if not np.all(np.isfinite(pts)):
        return "path has a non-finite coordinate"
    if not _at(pts[0], start):
        return f"path starts at {pts[0].tolist()}, not at the start {start}"
    if not _at(pts[-1], goal):
        return f"path ends at {pts[-1].tolist()}, not at the goal {goal}"
    closed = not grid.motion.corner_cutting
    bad = first_blocked_segment(blocked_u8(grid.blocked), np.ascontiguousarray(pts), closed)
    if bad >= 0:
        a, b = pts[bad].tolist(), pts[min(bad + 1, len(pts) - 1)].tolist()
        return f"segment {bad} {a} -> {b} meets a blocked cell"
    if grid_moves:
        return _illegal_move_reason(grid, pts)
    return None


def _at(point: np.ndarray, cell: Cell) -> bool:
    """Whether `point` is the cell's centre, within END_TOLERANCE cells on each axis."""
    return bool(np.all(np.abs(point - np.asarray(cell, dtype=np.float64)) <= END_TOLERANCE))


def _illegal_move_reason(grid: GridMap, pts: np.ndarray) -> str | None:
    """The first step that is not one legal move, in whole-array operations (a path may have
    millions of points)."""
    if not np.array_equal(pts, np.round(pts)):
        return "a grid planner's path must visit cell centres (integer points)"
    cells = pts.astype(np.int64)
    steps = np.diff(cells, axis=0)
    if len(steps) == 0:
        return None
    # move index k of each step (dr, dc in -1..1), -1 for a step that is no move at all
    code = np.full(9, -1, dtype=np.int64)
    for k, (dr, dc) in enumerate(grid.motion.offsets):
        code[(dr + 1) * 3 + (dc + 1)] = k
    small = np.all(np.abs(steps) <= 1, axis=1)
    moves = np.where(small, code[np.where(small, (steps[:, 0] + 1) * 3 + (steps[:, 1] + 1), 4)], -1)
    rows, cols = cells[:-1, 0], cells[:-1, 1]
    inside = (rows >= 0) & (rows < grid.height) & (cols >= 0) & (cols < grid.width)
    ok = (moves >= 0) & inside
    ok[ok] = grid.move_mask[moves[ok], rows[ok], cols[ok]]
    bad = np.flatnonzero(~ok)
    if len(bad) == 0:
        return None
    i = int(bad[0])
    (r, c), (dr, dc) = cells[i].tolist(), steps[i].tolist()
    return (
        f"step {i} ({r}, {c}) -> ({r + dr}, {c + dc}) is not a legal move "
        f"({grid.motion.describe()})"
    )
