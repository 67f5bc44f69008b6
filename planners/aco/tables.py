"""The whole-map tables a colony reads: eta^beta per (cell, move) and h(theta) per turn.

Pure functions of the map, the goal and the parameters; `antbench.planners.aco.setup_cache` keeps
them per map so that every solve in a worker reuses them.
"""

from __future__ import annotations

import math

import numpy as np

from antbench.maps.grid import GridMap, step_cost

# h(theta) table angles (degrees) that a turning-operator tuple gives values for.
OPERATOR_ANGLES = (0.0, 45.0, 90.0, 135.0, 180.0)


def heading_change_deg(a: tuple[int, int], b: tuple[int, int]) -> float:
    """Angle in degrees between two move offsets (0 straight on, 180 straight back)."""
    cos = (a[0] * b[0] + a[1] * b[1]) / (math.hypot(*a) * math.hypot(*b))
    return math.degrees(math.acos(max(-1.0, min(1.0, cos))))


def operator_table(offsets: tuple[tuple[int, int], ...], operator: tuple[float, ...]) -> np.ndarray:
    """h(theta) for every (incoming move, next move); row len(offsets) is "no heading yet" (h=1)."""
    n = len(offsets)
    table = np.ones((n + 1, n), dtype=np.float64)
    for i, a in enumerate(offsets):
        for j, b in enumerate(offsets):
            table[i, j] = np.interp(heading_change_deg(a, b), OPERATOR_ANGLES, operator)
    return table


def heuristic_weight(
    grid: GridMap, goal: tuple[int, int], kind: str, beta: float, goal_distance: float = 0.5
) -> np.ndarray:
    """eta^beta = (1 / d)^beta for every (cell, move), flat like the pheromone array; 0 if illegal.

    "step": d = d_ij, the length of the move (the paper's text). "goal": d = the straight-line
    distance from the move's target cell to the goal (this project's choice, not eq. 1; docs/aco.md
    measures both); the goal cell itself counts as `goal_distance` away (0.5 by default, half
    the shortest move, so an ant next to the goal strongly prefers it; the classic MATLAB colony's
    eta_goal = 100 is 0.01).
    The power is taken once per cell, not per move: this runs once per solve, over the whole map.
    """
    h, w = grid.shape
    offsets = grid.motion.offsets
    legal = np.moveaxis(grid.move_mask, 0, -1)  # (h, w, moves)
    per_cell, per_move = heuristic_factors(grid, goal, kind, beta, goal_distance)
    if kind == "step":
        return np.where(legal, per_move, 0.0).reshape(-1)
    padded = np.pad(per_cell.reshape(h, w), 1, constant_values=0.0)
    shifted = [padded[1 + dr : 1 + dr + h, 1 + dc : 1 + dc + w] for dr, dc in offsets]
    return np.where(legal, np.stack(shifted, axis=-1), 0.0).reshape(-1)


def heuristic_factors(
    grid: GridMap, goal: tuple[int, int], kind: str, beta: float, goal_distance: float = 0.5
) -> tuple[np.ndarray, np.ndarray]:
    """eta^beta as (per target cell, per move), one of them all ones: on every legal move k from
    cell c, `heuristic_weight`[c * moves + k] == per_cell[c + delta_k] * per_move[k] exactly
    (a product with 1.0 is exact). MAX-MIN's floor reads these, 2 MB at 512x512, instead of the
    16 MB per-edge table beside the weights on every step (docs/aco.md, "What a step costs")."""
    h, w = grid.shape
    offsets = grid.motion.offsets
    if kind == "step":
        per_move = np.array([step_cost(dr, dc) ** -beta for dr, dc in offsets])
        return np.ones(h * w, dtype=np.float64), per_move
    rows, cols = np.indices((h, w))
    dist = np.hypot(rows - goal[0], cols - goal[1])
    dist[goal] = goal_distance
    return (dist**-beta).reshape(-1), np.ones(len(offsets), dtype=np.float64)
