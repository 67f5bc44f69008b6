"""The any-angle optimum: the shortest path in the continuous plane under the harness's rule.

A continuous planner (RRT*) is not bound to grid moves, so its gap is measured against the shortest
path among *all* valid polylines, not against the grid optimum. Definition (docs/metrics.md,
"Any-angle optimum"):

- with corner cutting, the shortest polyline from the start cell's centre to the goal's whose every
  segment is clear by `antbench.maps.geometry.segment_clear` (open rule). Such a path exists when
  the goal is reachable, and it bends only at convex cell corners (one blocked cell of four) and at
  the points where two blocked cells touch diagonally;
- without corner cutting, a valid segment may not even touch a blocked cell, so no shortest path
  exists: the optimum is the infimum of the lengths of valid paths. It is the length of the
  shortest polyline that keeps out of the interior of the blocked region (it may touch blocked
  cells, run along their edges and turn at their convex corners) and never passes through a point
  where two blocked cells touch diagonally. Valid paths come arbitrarily close to it, none is
  shorter.

Computed exactly by A* (Euclidean heuristic) over those corners, the visibility graph searched
lazily. A path that bends at a corner must wrap around one of its blocked cells, so a corner's
successors lie in a cone of at most 90 degrees; the corners in that cone that no blocked cell
hides are found by shadow casting, strip by strip away from the corner, and only those inside the
ellipse the grid optimum bounds (the grid path is valid, so the any-angle optimum is never
longer) get the exact edge test, the harness's own segment rule. Coordinates stay on the
half-cell lattice in integers (doubled), so every geometric test is exact.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from antbench.maps.errors import MapError
from antbench.maps.geometry import blocked_or_outside as _shut
from antbench.maps.geometry import blocked_u8, segment_surely_clear
from antbench.maps.grid import Cell, GridMap
from antbench.maps.memory import require

# Bytes per cell the search may take at most (the corners, their search arrays, the shadow spans
# per blocked cell): 72 measured on a map of isolated blocked cells, where every lattice point is a
# corner, 38 on a random map (2026-12-24). A map whose search would not fit in the memory available
# gets no any-angle optimum, with a note saying why (antbench.maps.memory).
SEARCH_BYTES_PER_CELL = 100
# Search steps (edge tests and cells scanned) before a search gives up: deterministic, unlike a
# time limit. A step took 100-500 ns here, so this is 5-25 s; random 1024x1024 maps need at most
# 13 M (docs/metrics.md, "Any-angle optimum").
WORK_LIMIT = 50_000_000

FOUND, UNREACHABLE, OVER_LIMIT = 0, 1, 2


@dataclass(frozen=True)
class AnyAngleOptimum:
    """The any-angle optimum of one query.

    `cost` is None when the goal is unreachable or the search gave up (`note` says which); `path`
    is the optimal polyline in (row, col) cell units (touching blocked corners without corner
    cutting, as the infimum does). `work` counts the search's steps (edge tests, cells scanned);
    `corners` the corners it could bend at.
    """

    cost: float | None
    path: np.ndarray | None
    note: str | None
    work: int
    corners: int


# -- exact predicates on the half-cell lattice (doubled integer coordinates) ---------------------
@njit(cache=True, nogil=True)
def _is_pinch(blocked: np.ndarray, rr: int, cc: int) -> bool:
    """Whether the corner at doubled (rr, cc) (both odd) is where two blocked cells touch
    diagonally and the other two cells are free."""
    top, left = (rr - 1) // 2, (cc - 1) // 2
    nw, ne = _shut(blocked, top, left), _shut(blocked, top, left + 1)
    sw, se = _shut(blocked, top + 1, left), _shut(blocked, top + 1, left + 1)
    return (nw and se and not ne and not sw) or (ne and sw and not nw and not se)


@njit(cache=True, nogil=True)
def _gcd(a: int, b: int) -> int:
    while b:
        a, b = b, a % b
    return a


@njit(cache=True, nogil=True)
def _passes_pinch(blocked: np.ndarray, r0: int, c0: int, r1: int, c1: int) -> bool:
    """Whether a lattice corner strictly inside the segment (doubled coordinates) is a pinch."""
    dr, dc = r1 - r0, c1 - c0
    steps = _gcd(abs(dr), abs(dc))
    if steps <= 1:
        return False
    sr, sc = dr // steps, dc // steps
    for k in range(1, steps):
        rr, cc = r0 + k * sr, c0 + k * sc
        if rr % 2 != 0 and cc % 2 != 0 and _is_pinch(blocked, rr, cc):
            return True
    return False


@njit(cache=True, nogil=True)
def _sees(blocked: np.ndarray, r0: int, c0: int, r1: int, c1: int, closed: bool) -> bool:
    """The edge test: the open segment rule (no blocked interior, no crack), and without corner
    cutting no pass through a diagonal pinch either (the limit of paths that touch nothing)."""
    if not segment_surely_clear(blocked, r0 / 2.0, c0 / 2.0, r1 / 2.0, c1 / 2.0, False):
        return False
    return not (closed and _passes_pinch(blocked, r0, c0, r1, c1))


@njit(cache=True, nogil=True)
def _points_into(bits: int, dr: int, dc: int) -> bool:
    """Whether direction (dr, dc) from a corner points into the open interior of one of its
    blocked cells (bit 2 * (dr > 0) + (dc > 0) of `bits`)."""
    if dr == 0 or dc == 0:
        return False
    k = (2 if dr > 0 else 0) + (1 if dc > 0 else 0)
    return (bits >> k) & 1 == 1


@njit(cache=True, nogil=True)
def _taut(bits: int, br: int, bc: int, dr: int, dc: int) -> bool:
    """Whether a path that came from direction (br, bc) (pointing back to its parent) and leaves
    along (dr, dc) wraps around one of the corner's blocked cells: only then can it not be
    shortened at this corner. Straight on counts as taut; turning back never does."""
    cross = br * dc - bc * dr
    if cross == 0:
        return br * dr + bc * dc < 0
    sign = 1 if cross > 0 else -1
    for k in range(4):
        if (bits >> k) & 1 == 0:
            continue
        qr = 1 if k >= 2 else -1
        qc = 1 if k % 2 == 1 else -1
        # the quadrant's two edge rays (qr, 0) and (0, qc) must both lie in the turn's wedge
        if (
            sign * (br * 0 - bc * qr) >= 0
            and sign * (qr * dc - 0 * dr) >= 0
            and sign * (br * qc - bc * 0) >= 0
            and sign * (0 * dc - qc * dr) >= 0
        ):
            return True
    return False


# -- the search ------------------------------------------------------------------------------------
@njit(cache=True, nogil=True)
def _push(
    keys: np.ndarray, nodes: np.ndarray, size: int, key: float, node: int
) -> tuple[np.ndarray, np.ndarray, int]:
    if size == keys.shape[0]:
        grown_keys = np.empty(2 * size, dtype=np.float64)
        grown_nodes = np.empty(2 * size, dtype=np.int64)
        grown_keys[:size] = keys
        grown_nodes[:size] = nodes
        keys, nodes = grown_keys, grown_nodes
    i = size
    keys[i], nodes[i] = key, node
    while i > 0:
        up = (i - 1) // 2
        if keys[up] <= keys[i]:
            break
        keys[up], keys[i] = keys[i], keys[up]
        nodes[up], nodes[i] = nodes[i], nodes[up]
        i = up
    return keys, nodes, size + 1


@njit(cache=True, nogil=True)
def _pop(keys: np.ndarray, nodes: np.ndarray, size: int) -> tuple[float, int, int]:
    key, node = keys[0], nodes[0]
    size -= 1
    keys[0], nodes[0] = keys[size], nodes[size]
    i = 0
    while True:
        left = 2 * i + 1
        if left >= size:
            break
        child = left
        if left + 1 < size and keys[left + 1] < keys[left]:
            child = left + 1
        if keys[i] <= keys[child]:
            break
        keys[child], keys[i] = keys[i], keys[child]
        nodes[child], nodes[i] = nodes[i], nodes[child]
        i = child
    return key, node, size


@njit(cache=True, nogil=True)
def _relax(
    blocked: np.ndarray,
    closed: bool,
    rows: np.ndarray,
    cols: np.ndarray,
    bits: np.ndarray,
    g: np.ndarray,
    h: np.ndarray,
    done: np.ndarray,
    parent: np.ndarray,
    bound: float,
    u: int,
    w: int,
    back_r: int,
    back_c: int,
    from_start: bool,
    keys: np.ndarray,
    nodes: np.ndarray,
    size: int,
    work: int,
) -> tuple[np.ndarray, np.ndarray, int, int, int]:
    """Offer the edge u -> w. Returns the heap, its size, the work count and what the edge test
    said: 1 clear, 0 blocked, -1 not tested (w cannot be on a shorter optimal path via u)."""
    if done[w]:
        return keys, nodes, size, work, -1
    ur, uc = rows[u], cols[u]
    dr, dc = rows[w] - ur, cols[w] - uc
    if dr == 0 and dc == 0:
        return keys, nodes, size, work, -1
    if not from_start and (
        _points_into(bits[u], dr, dc) or not _taut(bits[u], back_r, back_c, dr, dc)
    ):
        return keys, nodes, size, work, -1
    # the path must be able to go on from w: arriving along (dr, dc) it may neither come out of
    # nor head straight into one of w's blocked cells
    if _points_into(bits[w], dr, dc) or _points_into(bits[w], -dr, -dc):
        return keys, nodes, size, work, -1
    cost = g[u] + math.hypot(dr, dc) / 2.0
    if cost >= g[w] or cost + h[w] > bound:
        return keys, nodes, size, work, -1
    work += 1
    if not _sees(blocked, ur, uc, rows[w], cols[w], closed):
        return keys, nodes, size, work, 0
    g[w] = cost
    parent[w] = u
    keys, nodes, size = _push(keys, nodes, size, cost + h[w], w)
    return keys, nodes, size, work, 1


@njit(cache=True, nogil=True)
def _before(a1: int, b1: int, a2: int, b2: int) -> bool:
    """Local direction (a1, b1) comes strictly before (a2, b2) (a = away, b = across, both >= 0;
    ordered from straight away (1, 0) to straight across (0, 1))."""
    return b1 * a2 < b2 * a1


@njit(cache=True, nogil=True)
def _cone(bits: int, k: int, back_r: int, back_c: int) -> tuple[int, int, int, int, int, int]:
    """The directions a taut path may leave in after wrapping blocked quadrant k of a corner it
    reached from direction (back_r, back_c): from the quadrant's far edge to straight on.

    They lie in one closed quadrant (pr, pc) beside the blocked one. Returns pr, pc and the cone
    as local directions lo <= hi (a = |row offset|, b = |col offset|); pr = 0 when there are none.
    """
    qr = 1 if k >= 2 else -1
    qc = 1 if k % 2 == 1 else -1
    on_r, on_c = -back_r, -back_c  # straight on
    if on_r * qr >= 0 and on_c * qc <= 0:  # beyond the vertical edge, in quadrant (qr, -qc)
        pr, pc, edge_a, edge_b = qr, -qc, 1, 0
    elif on_r * qr <= 0 and on_c * qc >= 0:  # beyond the horizontal edge, in (-qr, qc)
        pr, pc, edge_a, edge_b = -qr, qc, 0, 1
    else:
        return 0, 0, 0, 0, 0, 0
    on_a, on_b = pr * on_r, pc * on_c
    if _before(on_a, on_b, edge_a, edge_b):
        return pr, pc, on_a, on_b, edge_a, edge_b
    return pr, pc, edge_a, edge_b, on_a, on_b


@njit(cache=True, nogil=True)
def _cut_interval(
    spans: np.ndarray, spare: np.ndarray, count: int, xa: int, xb: int, ya: int, yb: int
) -> tuple[np.ndarray, np.ndarray, int]:
    """Remove the open direction interval (x, y) from the closed intervals spans[:count]
    (rows: lo_a, lo_b, hi_a, hi_b), keeping what touches its ends. Writes into `spare` and
    returns it as the new spans (and the old as the new spare)."""
    kept = 0
    for s in range(count):
        la, lb, ha, hb = spans[s, 0], spans[s, 1], spans[s, 2], spans[s, 3]
        if (lb == 0 and hb == 0) or (la == 0 and ha == 0):
            continue  # only straight away or straight across is left: the walks cover those
        if not _before(xa, xb, ha, hb) or not _before(la, lb, ya, yb):  # hi <= x or lo >= y
            spare[kept, 0], spare[kept, 1], spare[kept, 2], spare[kept, 3] = la, lb, ha, hb
            kept += 1
            continue
        if not _before(xa, xb, la, lb):  # lo <= x: [lo, x] remains
            spare[kept, 0], spare[kept, 1], spare[kept, 2], spare[kept, 3] = la, lb, xa, xb
            kept += 1
        if not _before(ha, hb, ya, yb):  # y <= hi: [y, hi] remains
            spare[kept, 0], spare[kept, 1], spare[kept, 2], spare[kept, 3] = ya, yb, ha, hb
            kept += 1
    return spare, spans, kept


@njit(cache=True, nogil=True)
def _strip_cells(spans: np.ndarray, count: int, i: int, columns: int) -> tuple[int, int]:
    """First and last cell of strip i (local columns, clamped) that the rays of the intervals
    cross; a ray straight across (a = 0) crosses no strip."""
    j_lo, j_hi = columns, -1
    for s in range(count):
        la, lb, ha, hb = spans[s, 0], spans[s, 1], spans[s, 2], spans[s, 3]
        if la == 0:
            continue
        j_lo = min(j_lo, (i * lb) // la)
        j_hi = max(j_hi, columns - 1 if ha == 0 else ((i + 1) * hb) // ha)
    return j_lo, min(j_hi, columns - 1)


@njit(cache=True, nogil=True)
def _expand_cone(
    blocked: np.ndarray,
    closed: bool,
    rows: np.ndarray,
    cols: np.ndarray,
    bits: np.ndarray,
    row_start: np.ndarray,
    g: np.ndarray,
    h: np.ndarray,
    done: np.ndarray,
    parent: np.ndarray,
    bound: float,
    u: int,
    back_r: int,
    back_c: int,
    pr: int,
    pc: int,
    cone: np.ndarray,
    spans: np.ndarray,
    spare: np.ndarray,
    keys: np.ndarray,
    nodes: np.ndarray,
    size: int,
    work: int,
) -> tuple[np.ndarray, np.ndarray, int, int]:
    """Offer u every corner in the cone (local directions cone[0] .. cone[1] of quadrant (pr, pc))
    that no blocked cell's interior hides: shadow casting, strip by strip away from u.

    Local strip i holds the cells at row offset i .. i + 1 from u; a blocked cell (i, j) hides the
    open direction interval ((i + 1, j), (i, j + 1)). What stays visible is a list of closed
    intervals, so a ray that only touches corners is kept; the exact edge test decides. `spans`
    and `spare` are scratch space for the intervals (one row more than there are blocked cells).
    """
    height, width = blocked.shape
    ur, uc = rows[u], cols[u]
    slack = bound - g[u]
    strips = (height - (ur + 1) // 2) if pr > 0 else (ur + 1) // 2
    columns = (width - (uc + 1) // 2) if pc > 0 else (uc + 1) // 2
    spans[0, 0], spans[0, 1], spans[0, 2], spans[0, 3] = cone[0], cone[1], cone[2], cone[3]
    count = 1
    if cone[2] == 0:  # straight across is in the cone: walk u's own lattice row
        k = (ur + 1) // 2
        lo, hi = row_start[k], row_start[k + 1]
        at = lo + np.searchsorted(cols[lo:hi], uc)
        step = 1 if pc > 0 else -1
        w = at + step
        while lo <= w < hi and abs(cols[w] - uc) / 2.0 <= slack:
            keys, nodes, size, work, seen = _relax(
                blocked, closed, rows, cols, bits, g, h, done, parent, bound,
                u, w, back_r, back_c, False, keys, nodes, size, work,
            )  # fmt: skip
            if seen == 0:  # a ray that is blocked stays blocked
                break
            w += step
    if cone[1] == 0:  # straight away is in the cone: walk u's own lattice column
        for i in range(1, strips + 1):
            if i > slack:
                break
            k = (ur + pr * 2 * i + 1) // 2
            lo, hi = row_start[k], row_start[k + 1]
            at = lo + np.searchsorted(cols[lo:hi], uc)
            if at == hi or cols[at] != uc:
                continue
            keys, nodes, size, work, seen = _relax(
                blocked, closed, rows, cols, bits, g, h, done, parent, bound,
                u, at, back_r, back_c, False, keys, nodes, size, work,
            )  # fmt: skip
            if seen == 0:
                break
    for i in range(strips):
        if count == 0 or i > slack:
            break
        # the cells of strip i that visible rays cross, and the shadows of the blocked ones
        j_lo, j_hi = _strip_cells(spans, count, i, columns)
        r = (ur + pr * (2 * i + 1)) // 2
        j = j_lo
        work += 1
        while j <= j_hi:
            work += 1
            c = (uc + pc * (2 * j + 1)) // 2
            if blocked[r, c]:
                spans, spare, count = _cut_interval(spans, spare, count, i + 1, j, i, j + 1)
                j_hi = _strip_cells(spans, count, i, columns)[1]  # a shadow may end the strip
            j += 1
        # the corners on the lattice row at offset i + 1 in the directions still visible
        lattice_r = ur + pr * 2 * (i + 1)
        k = (lattice_r + 1) // 2
        lo, hi = row_start[k], row_start[k + 1]
        if lo == hi:
            continue
        for s in range(count):
            la, lb, ha, hb = spans[s, 0], spans[s, 1], spans[s, 2], spans[s, 3]
            if la == 0:
                continue
            first = ((i + 1) * lb + la - 1) // la
            last = columns if ha == 0 else ((i + 1) * hb) // ha
            if first > last:
                continue
            c_a, c_b = uc + pc * 2 * first, uc + pc * 2 * last
            a = lo + np.searchsorted(cols[lo:hi], min(c_a, c_b), side="left")
            b = lo + np.searchsorted(cols[lo:hi], max(c_a, c_b), side="right")
            for w in range(a, b):
                keys, nodes, size, work, _seen = _relax(
                    blocked, closed, rows, cols, bits, g, h, done, parent, bound,
                    u, w, back_r, back_c, False, keys, nodes, size, work,
                )  # fmt: skip
    return keys, nodes, size, work


@njit(cache=True, nogil=True)
def _search(
    blocked: np.ndarray,
    closed: bool,
    rows: np.ndarray,
    cols: np.ndarray,
    bits: np.ndarray,
    row_start: np.ndarray,
    bound: float,
    work_limit: int,
) -> tuple[int, np.ndarray, int]:
    """A* from node n-2 (the start) to node n-1 (the goal) over corners 0..n-3.

    `rows`, `cols` are doubled coordinates; corners are sorted by row then column and
    `row_start[i]` is the first corner of doubled row 2i - 1. `bound` is an upper bound on the
    optimum (inf if none). Returns (status, parent of each node, candidate edges examined).
    """
    n = rows.shape[0]
    corner_count = n - 2
    start, goal = n - 2, n - 1
    gr, gc = rows[goal], cols[goal]
    g = np.full(n, np.inf)
    parent = np.full(n, -1, dtype=np.int64)
    done = np.zeros(n, dtype=np.bool_)
    h = np.empty(n)
    for i in range(n):
        h[i] = math.hypot(rows[i] - gr, cols[i] - gc) / 2.0
    keys = np.empty(1024, dtype=np.float64)
    nodes = np.empty(1024, dtype=np.int64)
    size = 0
    g[start] = 0.0
    keys, nodes, size = _push(keys, nodes, size, h[start], start)
    work = 0
    cone = np.empty(4, np.int64)
    blocked_count = 0
    for r in range(blocked.shape[0]):
        for c in range(blocked.shape[1]):
            blocked_count += blocked[r, c] != 0
    spans = np.empty((blocked_count + 2, 4), np.int64)
    spare = np.empty((blocked_count + 2, 4), np.int64)
    while size > 0:
        _key, u, size = _pop(keys, nodes, size)
        if done[u]:
            continue
        if u == goal:
            return FOUND, parent, work
        if work > work_limit:
            return OVER_LIMIT, parent, work
        done[u] = True
        ur, uc = rows[u], cols[u]
        if g[u] + h[u] < g[goal]:
            work += 1
            if _sees(blocked, ur, uc, gr, gc, closed):
                g[goal] = g[u] + h[u]
                parent[goal] = u
                keys, nodes, size = _push(keys, nodes, size, g[goal], goal)
        if u == start:  # a cell centre: every corner is a candidate (a taut path may go anywhere)
            work += corner_count
            for w in range(corner_count):
                keys, nodes, size, work, _seen = _relax(
                    blocked, closed, rows, cols, bits, g, h, done, parent, bound,
                    u, w, 0, 0, True, keys, nodes, size, work,
                )  # fmt: skip
            continue
        p = parent[u]
        back_r, back_c = rows[p] - ur, cols[p] - uc
        for k in range(4):
            if (bits[u] >> k) & 1 == 0:
                continue
            pr, pc, cone[0], cone[1], cone[2], cone[3] = _cone(bits[u], k, back_r, back_c)
            if pr == 0:
                continue
            keys, nodes, size, work = _expand_cone(
                blocked, closed, rows, cols, bits, row_start, g, h, done, parent, bound,
                u, back_r, back_c, pr, pc, cone, spans, spare, keys, nodes, size, work,
            )  # fmt: skip
    return UNREACHABLE, parent, work


# -- the corners and the query -----------------------------------------------------------------
def corners(blocked: np.ndarray, corner_cutting: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The corners a shortest path may bend at, as doubled (row, col) coordinates and a bitmask of
    their blocked cells (bit 2 * (below) + (right)), sorted by row then column.

    A convex corner has one blocked cell of the four around it; with corner cutting a path may also
    bend where two blocked cells touch diagonally. Cells outside the map count as blocked, so no
    corner on the border qualifies.
    """
    padded = np.pad(np.asarray(blocked, dtype=bool), 1, constant_values=True)
    nw, ne = padded[:-1, :-1], padded[:-1, 1:]
    sw, se = padded[1:, :-1], padded[1:, 1:]
    count = nw.astype(np.int8) + ne + sw + se
    useful = count == 1
    if corner_cutting:
        useful |= (count == 2) & (nw == se)
    i, j = np.nonzero(useful)
    mask = (nw * 1 + ne * 2 + sw * 4 + se * 8).astype(np.int64)[i, j]
    return 2 * i.astype(np.int64) - 1, 2 * j.astype(np.int64) - 1, mask


def anyangle_optimum(
    grid: GridMap,
    start: Cell,
    goal: Cell,
    *,
    grid_optimum: float | None,
    work_limit: int = WORK_LIMIT,
) -> AnyAngleOptimum:
    """The any-angle optimum from `start` to `goal` under `grid`'s corner rule (module docstring).

    `grid_optimum` is the exact grid optimum (`antbench.maps.shortest.optimal_cost`; None when the
    goal is unreachable on the grid). The grid path is valid, so it bounds the search and never
    changes its answer; and where grid and plane connect the same cells (always, but for
    4-connected moves with corner cutting, where the plane passes diagonal pinches the grid
    does not) an unreachable grid goal is unreachable in the plane too. Past `work_limit` search
    steps (edge tests and cells scanned) the search gives up: cost None, and the note says so.
    """
    from antbench.maps.metrics import path_length

    cells = grid.height * grid.width
    try:
        require("the any-angle optimum", cells * SEARCH_BYTES_PER_CELL)
    except MapError as error:  # optional: continuous planners then get no gap, never a wrong one
        note = f"not computed: {error}"
        return AnyAngleOptimum(None, None, note, 0, 0)
    blocked = blocked_u8(grid.blocked)
    closed = not grid.motion.corner_cutting
    rows, cols, bits = corners(grid.blocked, grid.motion.corner_cutting)
    sr, sc = 2 * int(start[0]), 2 * int(start[1])
    gr, gc = 2 * int(goal[0]), 2 * int(goal[1])
    count = len(rows)
    if (sr, sc) == (gr, gc):
        return AnyAngleOptimum(0.0, np.array([start], dtype=np.float64), None, 0, count)
    if _sees(blocked, sr, sc, gr, gc, closed):
        path = np.array([start, goal], dtype=np.float64)
        return AnyAngleOptimum(path_length(path), path, None, 1, count)
    if grid_optimum is None and (grid.motion.connectivity == 8 or closed):
        return AnyAngleOptimum(None, None, "unreachable", 0, count)
    row_start = np.searchsorted(rows, 2 * np.arange(grid.height + 2) - 1).astype(np.int64)
    all_rows = np.concatenate([rows, [sr, gr]]).astype(np.int64)
    all_cols = np.concatenate([cols, [sc, gc]]).astype(np.int64)
    all_bits = np.concatenate([bits, [0, 0]]).astype(np.int64)
    bound = math.inf if grid_optimum is None else grid_optimum * (1 + 1e-9) + 1e-9
    status, parent, work = _search(
        blocked, closed, all_rows, all_cols, all_bits, row_start, bound, work_limit
    )
    if status == OVER_LIMIT:
        note = f"not computed: the search passed its limit of {work_limit:,} steps"
        return AnyAngleOptimum(None, None, note, work, count)
    if status == UNREACHABLE:
        return AnyAngleOptimum(None, None, "unreachable", work, count)
    chain = [count + 1]
    while chain[-1] != count:
        chain.append(int(parent[chain[-1]]))
    order = np.array(chain[::-1])
    path = np.column_stack([all_rows[order], all_cols[order]]).astype(np.float64) / 2.0
    return AnyAngleOptimum(path_length(path), path, None, work, count)
