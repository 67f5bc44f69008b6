"""Independent computations of the any-angle optimum, for tests/test_anyangle.py.

- `brute_force`: Dijkstra over *every* pair of lattice corner points (all corners of blocked
  cells, not only the convex ones), each edge tested with the harness's own
  `antbench.maps.geometry.segment_clear`. Without corner cutting the points are first pushed
  `eps` off the blocked cells around them (a point where two blocked cells touch diagonally gets
  one copy on each free side), so the edges obey the real no-touching rule and the result is the
  length of a valid path: the infimum plus O(eps). No taut pruning, no cones, no shadow casting,
  no pinch test: nothing of the search under test.
- `plain_search`: A* over the same corners as the search under test, but every corner a candidate
  of every expansion (no cones, no shadow casting): cheap enough for 256x256 maps.
- `pushed_off`: a path of the search under test, with the corners it touches pushed `eps` away from
  their blocked cells: without corner cutting it must then be valid by the harness's rule.
"""

from __future__ import annotations

import heapq
import itertools
import math

import numpy as np
from numba import njit
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from antbench.maps.anyangle import _sees, corners
from antbench.maps.geometry import (
    BLOCKED,
    UNDECIDED,
    blocked_u8,
    exact_segment_clear,
    segment_verdict,
)
from antbench.maps.grid import Cell, GridMap

_QUADRANTS = ((-1, -1), (-1, 1), (1, -1), (1, 1))  # the cells NW, NE, SW, SE of a corner


def _around(blocked: np.ndarray, y: float, x: float) -> list[tuple[int, int]]:
    """The quadrants (dr, dc) of the blocked cells (or outside) around the corner point (y, x)."""
    height, width = blocked.shape
    out = []
    for dr, dc in _QUADRANTS:
        r, c = int(y + 0.5 * dr), int(x + 0.5 * dc)
        if not (0 <= r < height and 0 <= c < width) or blocked[r, c]:
            out.append((dr, dc))
    return out


def _lattice_points(blocked: np.ndarray, closed: bool) -> np.ndarray:
    """Every corner point of a blocked cell that is not inside the blocked region; without corner
    cutting pushed off its blocked cells (two copies at a diagonal pinch)."""
    points = []
    for i in range(blocked.shape[0] + 1):
        for j in range(blocked.shape[1] + 1):
            y, x = i - 0.5, j - 0.5
            shut = _around(blocked, y, x)
            if not 1 <= len(shut) <= 3:
                continue
            if not closed:
                points.append((y, x, 0, 0))
            elif len(shut) == 2 and shut[0][0] != shut[1][0] and shut[0][1] != shut[1][1]:
                for dr, dc in _QUADRANTS:  # a pinch: one copy into each free cell
                    if (dr, dc) not in shut:
                        points.append((y, x, dr, dc))
            else:
                away = -np.sum(shut, axis=0)
                points.append((y, x, int(np.sign(away[0])), int(np.sign(away[1]))))
    return np.array(points, dtype=np.float64).reshape(-1, 4)


@njit(cache=True)
def _edge_verdicts(blocked: np.ndarray, points: np.ndarray, closed: bool):
    """Every pair of points that is not surely blocked, and whether the compiled verdict left it
    undecided (what floats cannot decide is decided after, in rational arithmetic)."""
    n = points.shape[0]
    source, target, length = [], [], []
    undecided = [False for _ in range(0)]
    for i in range(n):
        for j in range(i + 1, n):
            a, b = points[i], points[j]
            found = segment_verdict(blocked, a[0], a[1], b[0], b[1], closed)
            if found != BLOCKED:
                source.append(i)
                target.append(j)
                length.append(math.hypot(a[0] - b[0], a[1] - b[1]))
                undecided.append(found == UNDECIDED)
    return (
        np.array(source, np.int64),
        np.array(target, np.int64),
        np.array(length),
        np.array(undecided, np.bool_),
    )


def _clear_edges(blocked: np.ndarray, points: np.ndarray, closed: bool):
    """(source, target, length) of every clear pair, by the harness's own exact segment rule
    (`segment_clear`: the compiled verdict, and exact arithmetic where it is undecided)."""
    source, target, length, undecided = _edge_verdicts(blocked, points, closed)
    keep = ~undecided
    for k in np.flatnonzero(undecided):
        a, b = points[source[k]], points[target[k]]
        keep[k] = exact_segment_clear(blocked, a[0], a[1], b[0], b[1], closed)
    return source[keep], target[keep], length[keep]


def brute_force(
    grid: GridMap, start: Cell, goal: Cell, eps: float = 1e-7
) -> tuple[float | None, np.ndarray | None]:
    """(length, path) of the shortest path over all lattice corner points; (None, None) when the
    goal is unreachable."""
    closed = not grid.motion.corner_cutting
    lattice = _lattice_points(grid.blocked, closed)
    points = lattice[:, :2] + eps * lattice[:, 2:]
    points = np.vstack([points, [start, goal]]).astype(np.float64)
    source, target, length = _clear_edges(blocked_u8(grid.blocked), points, closed)
    n = len(points)
    graph = csr_matrix((length, (source, target)), shape=(n, n))
    dist, pred = dijkstra(graph, directed=False, indices=n - 2, return_predecessors=True)
    if not math.isfinite(dist[n - 1]):
        return None, None
    chain = [n - 1]
    while chain[-1] != n - 2:
        chain.append(int(pred[chain[-1]]))
    return float(dist[n - 1]), points[chain[::-1]]


@njit(cache=True)
def _plain_astar(blocked, closed, rows, cols, bound):
    n = rows.shape[0]
    start, goal = n - 2, n - 1
    g = np.full(n, np.inf)
    h = np.empty(n)
    for i in range(n):
        h[i] = math.hypot(rows[i] - rows[goal], cols[i] - cols[goal]) / 2.0
    done = np.zeros(n, np.bool_)
    g[start] = 0.0
    heap = [(h[start], start)]
    while heap:
        _, u = heapq.heappop(heap)
        if done[u]:
            continue
        if u == goal:
            return g[goal]
        done[u] = True
        for w in range(n):
            if done[w]:
                continue
            cost = g[u] + math.hypot(rows[w] - rows[u], cols[w] - cols[u]) / 2.0
            if cost >= g[w] or cost + h[w] > bound:
                continue
            if _sees(blocked, rows[u], cols[u], rows[w], cols[w], closed):
                g[w] = cost
                heapq.heappush(heap, (cost + h[w], w))
    return np.inf


def plain_search(grid: GridMap, start: Cell, goal: Cell, bound: float) -> float | None:
    """A* over every convex corner (and pinch) with every corner a candidate; `bound` is a valid
    path length (the grid optimum)."""
    rows, cols, _ = corners(grid.blocked, grid.motion.corner_cutting)
    rows = np.concatenate([rows, [2 * start[0], 2 * goal[0]]]).astype(np.int64)
    cols = np.concatenate([cols, [2 * start[1], 2 * goal[1]]]).astype(np.int64)
    closed = not grid.motion.corner_cutting
    cost = _plain_astar(blocked_u8(grid.blocked), closed, rows, cols, bound * (1 + 1e-9) + 1e-9)
    return float(cost) if math.isfinite(cost) else None


def pushed_off(grid: GridMap, path: np.ndarray, eps: float = 1e-7) -> np.ndarray:
    """`path` with every lattice corner it passes (vertex or not) made a vertex and pushed `eps`
    away from the blocked cells around it."""
    blocked = grid.blocked
    doubled = np.rint(2 * np.asarray(path)).astype(np.int64)
    points = [doubled[0]]
    for a, b in itertools.pairwise(doubled):
        steps = math.gcd(*map(int, np.abs(b - a)))
        for k in range(1, steps + 1):
            point = a + (b - a) // steps * k
            if k == steps or (point[0] % 2 and point[1] % 2):  # the segment's end, or a corner
                points.append(point)
    out = []
    for i, (rr, cc) in enumerate(points):
        y, x = rr / 2.0, cc / 2.0
        if 0 < i < len(points) - 1 and rr % 2 and cc % 2:
            shut = _around(blocked, y, x)
            if shut:
                away = np.sign(-np.sum(shut, axis=0))
                y, x = y + eps * away[0], x + eps * away[1]
        out.append((y, x))
    return np.array(out)
