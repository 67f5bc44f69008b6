"""A compiled (numba) A* on the grid's move table: a reference line for the speed suite, not a
planner. It shows what networkx's interpreted search costs against compiled code on the same
moves and the same octile heuristic; the `astar` planner stays on networkx by design."""

from __future__ import annotations

import heapq
import math

import numpy as np
from numba import njit

from antbench.maps.grid import GridMap, step_cost


@njit(cache=True)
def _search(legal, move_delta, step_len, width, start, goal, connectivity):  # pragma: no cover
    n_moves = move_delta.size
    n = legal.size // n_moves
    g = np.full(n, np.inf)
    closed = np.zeros(n, dtype=np.bool_)
    goal_row, goal_col = goal // width, goal % width
    saving = 2.0 - math.sqrt(2.0)
    g[start] = 0.0
    heap = [(0.0, start)]
    while heap:
        _f, node = heapq.heappop(heap)
        if node == goal:
            return g[goal]
        if closed[node]:
            continue
        closed[node] = True
        for k in range(n_moves):
            if legal[node * n_moves + k]:
                nxt = node + move_delta[k]
                cost = g[node] + step_len[k]
                if cost < g[nxt]:
                    g[nxt] = cost
                    dr = abs(nxt // width - goal_row)
                    dc = abs(nxt % width - goal_col)
                    h = dr + dc if connectivity == 4 else dr + dc - saving * min(dr, dc)
                    heapq.heappush(heap, (cost + h, nxt))
    return np.inf


def compiled_astar_cost(grid: GridMap, start: tuple[int, int], goal: tuple[int, int]) -> float:
    """The optimal cost from start to goal (inf when unreachable), by compiled A*."""
    width = grid.width
    offsets = grid.motion.offsets
    legal = np.ascontiguousarray(np.moveaxis(grid.move_mask, 0, -1)).reshape(-1).astype(np.uint8)
    move_delta = np.array([dr * width + dc for dr, dc in offsets], dtype=np.int64)
    step_len = np.array([step_cost(dr, dc) for dr, dc in offsets], dtype=np.float64)
    return float(
        _search(
            legal,
            move_delta,
            step_len,
            width,
            start[0] * width + start[1],
            goal[0] * width + goal[1],
            grid.motion.connectivity,
        )
    )
