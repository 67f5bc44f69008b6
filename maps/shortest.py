"""Exact optima on the map's motion model, for optimality gaps and tests.

A compiled Dijkstra over the grid itself: no graph is built. A path of a orthogonal and b diagonal
moves costs a + b*sqrt(2); the search keeps (a, b) per cell and compares two costs exactly
(sqrt(2) is irrational, so the sign of (a1 - a2) + (b1 - b2)*sqrt(2) follows from integers), so
the optimum's (a, b) is unique and its cost is a + b*sqrt(2) rounded once. It takes
`SEARCH_BYTES_PER_CELL` bytes per cell (the two counts, a binary heap and its index); a map whose
search does not fit in the memory available is refused before anything is allocated, naming its
size (`antbench.maps.memory`). (scipy's Dijkstra over an edge list took about 240 bytes per cell:
6.7 GB for a 4000 x 4000 map.)
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from antbench.maps.grid import SQRT2, Cell, GridMap
from antbench.maps.memory import require

# a, b (int32 each), the heap (int32), each cell's place in it (int32) and the goals' flags
SEARCH_BYTES_PER_CELL = 17
_UNSEEN, _DONE = -1, -2


@njit(cache=True, nogil=True)
def _cheaper(a1: int, b1: int, a2: int, b2: int) -> bool:
    """Whether a1 + b1*sqrt(2) < a2 + b2*sqrt(2), exactly."""
    da, db = np.int64(a1) - np.int64(a2), np.int64(b1) - np.int64(b2)
    if da <= 0 and db <= 0:
        return da < 0 or db < 0
    if da >= 0 and db >= 0:
        return False
    if da < 0:  # db > 0: da + db*sqrt(2) < 0 when da^2 > 2 db^2
        return da * da > 2 * db * db
    return da * da < 2 * db * db  # da > 0, db < 0


@njit(cache=True, nogil=True)
def _sift_up(heap, place, ortho, diag, i: int) -> None:
    cell = heap[i]
    while i > 0:
        up = (i - 1) // 2
        other = heap[up]
        if not _cheaper(ortho[cell], diag[cell], ortho[other], diag[other]):
            break
        heap[i] = other
        place[other] = i
        i = up
    heap[i] = cell
    place[cell] = i


@njit(cache=True, nogil=True)
def _pop(heap, place, ortho, diag, size: int) -> int:
    """Remove and return the cheapest cell; the heap then has size - 1 cells."""
    top = heap[0]
    size -= 1
    if size > 0:
        cell = heap[size]
        i = 0
        while True:
            child = 2 * i + 1
            if child >= size:
                break
            if child + 1 < size and _cheaper(
                ortho[heap[child + 1]], diag[heap[child + 1]], ortho[heap[child]], diag[heap[child]]
            ):
                child += 1
            low = heap[child]
            if not _cheaper(ortho[low], diag[low], ortho[cell], diag[cell]):
                break
            heap[i] = low
            place[low] = i
            i = child
        heap[i] = cell
        place[cell] = i
    place[top] = _DONE
    return top


@njit(cache=True, nogil=True)
def _search(
    blocked: np.ndarray, source: int, targets: np.ndarray, connectivity: int, cutting: bool
) -> tuple[np.ndarray, np.ndarray]:
    """(a, b) of every cell's optimum from `source` (-1 where not reached), stopping once every
    cell of `targets` is settled (all of them when `targets` is empty)."""
    height, width = blocked.shape
    n = height * width
    ortho = np.full(n, -1, dtype=np.int32)
    diag = np.full(n, -1, dtype=np.int32)
    place = np.full(n, _UNSEEN, dtype=np.int32)
    heap = np.empty(n, dtype=np.int32)
    wanted = np.zeros(n, dtype=np.bool_) if targets.size else np.zeros(0, dtype=np.bool_)
    left = 0
    for t in targets:
        if not wanted[t]:
            wanted[t] = True
            left += 1
    ortho[source], diag[source] = 0, 0
    heap[0], place[source], size = source, 0, 1
    moves = 8 if connectivity == 8 else 4
    step_r = (-1, 0, 1, 0, -1, 1, 1, -1)
    step_c = (0, 1, 0, -1, 1, 1, -1, -1)
    while size > 0:
        u = _pop(heap, place, ortho, diag, size)
        size -= 1
        if targets.size and wanted[u]:
            left -= 1
            if left == 0:
                break
        r, c = u // width, u % width
        if blocked[r, c]:
            continue  # a blocked start has no moves
        for k in range(moves):
            dr, dc = step_r[k], step_c[k]
            nr, nc = r + dr, c + dc
            if nr < 0 or nc < 0 or nr >= height or nc >= width or blocked[nr, nc]:
                continue
            diagonal = k >= 4
            if diagonal and not cutting and (blocked[nr, c] or blocked[r, nc]):
                continue
            v = nr * width + nc
            if place[v] == _DONE:
                continue
            a, b = ortho[u] + (0 if diagonal else 1), diag[u] + (1 if diagonal else 0)
            if place[v] == _UNSEEN:
                ortho[v], diag[v] = a, b
                heap[size], place[v] = v, size
                size += 1
                _sift_up(heap, place, ortho, diag, size - 1)
            elif _cheaper(a, b, ortho[v], diag[v]):
                ortho[v], diag[v] = a, b
                _sift_up(heap, place, ortho, diag, place[v])
    return ortho, diag


def _run(grid: GridMap, source: Cell, targets: list[Cell]) -> tuple[np.ndarray, np.ndarray]:
    require(
        f"the exact optimum of map {grid.name!r} ({grid.height} x {grid.width}, "
        f"{grid.height * grid.width:,} cells at {SEARCH_BYTES_PER_CELL} bytes each)",
        grid.height * grid.width * SEARCH_BYTES_PER_CELL,
    )
    blocked = np.ascontiguousarray(grid.blocked).view(np.uint8)
    wanted = np.array([r * grid.width + c for r, c in targets], dtype=np.int64)
    return _search(
        blocked,
        source[0] * grid.width + source[1],
        wanted,
        grid.motion.connectivity,
        grid.motion.corner_cutting,
    )


def _cost(a: int, b: int) -> float | None:
    return None if a < 0 else float(a) + float(b) * SQRT2


def distances_from(grid: GridMap, source: Cell) -> np.ndarray:
    """Exact shortest-path cost from `source` to every cell, shape (H, W); inf where unreachable."""
    ortho, diag = _run(grid, source, [])
    costs = ortho.astype(np.float64) + diag.astype(np.float64) * SQRT2
    costs[ortho < 0] = math.inf
    return costs.reshape(grid.shape)


def optimal_cost(grid: GridMap, start: Cell, goal: Cell) -> float | None:
    """Exact minimum path cost from start to goal, or None when the goal is unreachable."""
    if start == goal:
        return 0.0
    ortho, diag = _run(grid, start, [goal])
    index = goal[0] * grid.width + goal[1]
    return _cost(int(ortho[index]), int(diag[index]))


def optimal_costs(grid: GridMap, queries: list[tuple[Cell, Cell]]) -> list[float | None]:
    """`optimal_cost` of many queries on one map: one search per distinct start, each stopping
    once its goals are settled."""
    goals: dict[Cell, list[Cell]] = {}
    for start, goal in queries:
        goals.setdefault(start, []).append(goal)
    found: dict[tuple[Cell, Cell], float | None] = {}
    for start, ends in goals.items():
        ortho, diag = _run(grid, start, ends)
        for goal in ends:
            index = goal[0] * grid.width + goal[1]
            found[(start, goal)] = _cost(int(ortho[index]), int(diag[index]))
    return [0.0 if start == goal else found[(start, goal)] for start, goal in queries]


def disagrees(stated: float | None, exact: float | None) -> bool:
    """Whether a stored optimum (a `.scen` value) is not the exact one (to print precision)."""
    if stated is None or exact is None:
        return stated is not exact
    return not math.isclose(stated, exact, rel_tol=1e-6, abs_tol=1e-6)
