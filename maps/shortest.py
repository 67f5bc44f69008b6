"""Exact optima on the map's motion model (scipy's Dijkstra), for optimality gaps and tests."""

from __future__ import annotations

import math

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from antbench.maps.grid import Cell, GridMap


def _graph(grid: GridMap) -> csr_matrix:
    sources, targets, costs = grid.edges()
    n = grid.height * grid.width
    return csr_matrix((costs, (sources, targets)), shape=(n, n))


def distances_from(grid: GridMap, source: Cell) -> np.ndarray:
    """Exact shortest-path cost from `source` to every cell, shape (H, W); inf where unreachable."""
    dist = dijkstra(_graph(grid), indices=source[0] * grid.width + source[1])
    return dist.reshape(grid.shape)


def optimal_cost(grid: GridMap, start: Cell, goal: Cell) -> float | None:
    """Exact minimum path cost from start to goal, or None when the goal is unreachable."""
    if start == goal:
        return 0.0
    cost = float(distances_from(grid, start)[goal])
    return cost if math.isfinite(cost) else None


def optimal_costs(grid: GridMap, queries: list[tuple[Cell, Cell]]) -> list[float | None]:
    """`optimal_cost` of many queries on one map: the graph is built once, and one Dijkstra
    runs per distinct start (in chunks, so memory stays at a few rows of the map)."""
    if not queries:
        return []
    graph = _graph(grid)
    starts = sorted({start for start, _ in queries})
    rows: dict[Cell, np.ndarray] = {}
    for first in range(0, len(starts), _CHUNK):
        chunk = starts[first : first + _CHUNK]
        dist = dijkstra(graph, indices=[r * grid.width + c for r, c in chunk])
        rows.update(zip(chunk, np.atleast_2d(dist), strict=True))
    out: list[float | None] = []
    for start, goal in queries:
        cost = 0.0 if start == goal else float(rows[start][goal[0] * grid.width + goal[1]])
        out.append(cost if math.isfinite(cost) else None)
    return out


_CHUNK = 16


def disagrees(stated: float | None, exact: float | None) -> bool:
    """Whether a stored optimum (a `.scen` value) is not the exact one (to print precision)."""
    if stated is None or exact is None:
        return stated is not exact
    return not math.isclose(stated, exact, rel_tol=1e-6, abs_tol=1e-6)
