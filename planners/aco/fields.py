"""What a colony run returns beside its path, for the report (`Result.extras`): the final
pheromone as a per-cell field, and the best path so far after a few early iterations.

The colony keeps pheromone on directed edges (a cell and one of its legal moves). A picture wants
one number per cell: here the sum of the pheromone on every legal edge *into* the cell, which is
what ants arriving at that cell followed. Edges that no map move allows (into a wall, off the
map) are left out: they hold only the untouched initial value. float32, because it is drawn, not
computed with.
"""

from __future__ import annotations

import numpy as np

from antbench.maps.grid import GridMap

# The names of the extras, read by the store's fields (`antbench.results.fields`) and the report.
PHEROMONE = "pheromone"  # (height, width) float32: the final pheromone into each cell
FRAMES = "best_path_frames"  # (frames, cells) int32: flat cell indices, -1 after the path's end
FRAME_ITERATIONS = "best_path_frame_iterations"  # (frames,) int32: the 1-based iterations
MARKS = "marks"  # (height, width) uint8: 1 where a "not to go" mark holds at the end
# The iterations after which the colony keeps its best path so far (the report's frame strip);
# those at or past the run's last iteration are left out (the path itself is the last frame).
FRAME_AT = (1, 5, 10, 25, 50)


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


def frame_paths(frames: np.ndarray, frame_len: np.ndarray, frame_at: np.ndarray, done: int):
    """(FRAMES, FRAME_ITERATIONS) as stored: the frames before the run's last iteration, each
    row a best path's flat cell indices padded with -1 to the longest (0 columns when no frame
    has a path)."""
    keep = [f for f in range(len(frame_at)) if frame_at[f] < done]
    width = max((int(frame_len[f]) for f in keep), default=0)
    cells = np.full((len(keep), width), -1, dtype=np.int32)
    for row, f in enumerate(keep):
        cells[row, : frame_len[f]] = frames[f, : frame_len[f]]
    return cells, np.asarray([frame_at[f] for f in keep], dtype=np.int32)
