"""The colony's pheromone as a per-cell field, for drawing over the map.

The colony keeps pheromone on directed edges (a cell and one of its legal moves). A picture wants
one number per cell: here the sum of the pheromone on every legal edge *into* the cell, which is
what ants arriving at that cell followed. Edges that no map move allows (into a wall, off the
map) are left out: they hold only the untouched initial value. float32, because it is drawn, not
computed with.
"""

from __future__ import annotations

import numpy as np

from antbench.maps.grid import GridMap


def incoming_pheromone(tau: np.ndarray, grid: GridMap) -> np.ndarray:
    """(height, width) float32: per cell, the sum of tau over the legal moves that end there.

    `tau` is the true pheromone, flat as the colony keeps it: index (row * width + col) * moves + k
    for move k of `grid.motion.offsets`.
    """
    h, w = grid.shape
    offsets = grid.motion.offsets
    moves = len(offsets)
    # one contiguous (height, width) plane per move: the shifted sums below read whole planes
    per_move = np.asarray(tau, dtype=np.float64).reshape(h * w, moves).T.reshape(moves, h, w)
    walked = np.where(grid.move_mask, per_move, 0.0)
    padded = np.zeros((h + 2, w + 2), dtype=np.float64)
    for k, (dr, dc) in enumerate(offsets):
        padded[1 + dr : 1 + dr + h, 1 + dc : 1 + dc + w] += walked[k]
    return padded[1:-1, 1:-1].astype(np.float32)
