"""Exact, compiled segment-against-grid tests: the one rule the harness and OMPL checks share.

Cell (r, c) is the closed square [r - 0.5, r + 0.5] x [c - 0.5, c + 0.5]. A segment is clear when

- without corner cutting: it meets no blocked cell at all, not even at a corner point, so a diagonal
  grid move needs both side cells free and no segment squeezes between two blocked cells that touch
  diagonally (the MovingAI rule, applied to any segment);
- with corner cutting: it meets the interior of no blocked cell and does not run along an edge
  shared by two blocked cells (a cell outside the map counts as blocked here): touching a blocked
  cell's edge or corner is allowed and so is passing through the point where two blocked cells
  touch diagonally, as in the MATLAB-style ACO papers, but a wall has no zero-width crack to slip
  through, not even along the map's border. In other words: the segment keeps out of the interior
  of the blocked region (the union of the closed blocked cells).

The test walks the columns the segment spans and, in each, the rows its clipped part spans: every
cell it touches is looked at once, nothing is sampled. Both endpoints must lie inside the map's
rectangle [-0.5, H - 0.5] x [-0.5, W - 0.5]. A crossing point is computed as
`y0 + (x - x0) * (y1 - y0) / dx`, one rounding after exact products, so for endpoints on the
half-cell lattice (cell centres and cell corners, as grid paths and the any-angle optimum have)
a segment that passes exactly through a cell corner is judged exactly.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def _row_range(ya: float, yb: float, closed: bool, height: int) -> tuple[int, int]:
    """Rows whose (closed or open) extent meets the y-interval [ya, yb], clamped to the map."""
    if closed:
        lo = math.ceil(ya - 0.5)
        hi = math.floor(yb + 0.5)
    elif ya == yb:
        if (ya - 0.5) == math.floor(ya - 0.5):  # exactly on a row boundary: no interior met
            return 0, -1
        lo = hi = math.floor(ya + 0.5)
    else:
        lo = math.floor(ya - 0.5) + 1
        hi = math.ceil(yb + 0.5) - 1
    return max(lo, 0), min(hi, height - 1)


@njit(cache=True, nogil=True)
def blocked_or_outside(blocked: np.ndarray, r: int, c: int) -> bool:
    """A cell off the map counts as blocked: the map's border is a wall for every segment rule."""
    height, width = blocked.shape
    if r < 0 or c < 0 or r >= height or c >= width:
        return True
    return blocked[r, c] != 0


@njit(cache=True, nogil=True)
def _crack_across_rows(blocked: np.ndarray, k: int, c_lo: int, c_hi: int) -> bool:
    """True when, for a column in c_lo..c_hi, the cells above and below row boundary k + 0.5
    are both blocked (or outside): a segment along that boundary runs inside a wall."""
    for c in range(c_lo, c_hi + 1):
        if blocked_or_outside(blocked, k, c) and blocked_or_outside(blocked, k + 1, c):
            return True
    return False


@njit(cache=True, nogil=True)
def segment_clear(
    blocked: np.ndarray, y0: float, x0: float, y1: float, x1: float, closed: bool
) -> bool:
    """True when the segment (y0, x0)-(y1, x1) in (row, col) units keeps clear of blocked cells.

    `closed=True` is the no-corner-cutting rule, `closed=False` allows corner cutting.
    """
    height, width = blocked.shape
    if not (-0.5 <= y0 <= height - 0.5 and -0.5 <= y1 <= height - 0.5):
        return False
    if not (-0.5 <= x0 <= width - 0.5 and -0.5 <= x1 <= width - 0.5):
        return False
    if x0 > x1:
        x0, x1, y0, y1 = x1, x0, y1, y0
    dx = x1 - x0
    if closed:
        c_lo = math.ceil(x0 - 0.5)
        c_hi = math.floor(x1 + 0.5)
    elif dx == 0.0:
        if (x0 - 0.5) == math.floor(x0 - 0.5):
            # along a column boundary: no cell interior is met; a crack if both sides are blocked
            k = math.floor(x0 - 0.5)
            ya, yb = min(y0, y1), max(y0, y1)
            if ya == yb:
                return True
            r_lo, r_hi = _row_range(ya, yb, False, height)
            for r in range(r_lo, r_hi + 1):
                if blocked_or_outside(blocked, r, k) and blocked_or_outside(blocked, r, k + 1):
                    return False
            return True
        c_lo = c_hi = math.floor(x0 + 0.5)
    else:
        c_lo = math.floor(x0 - 0.5) + 1
        c_hi = math.ceil(x1 + 0.5) - 1
    c_lo = max(c_lo, 0)
    c_hi = min(c_hi, width - 1)
    if not closed and dx != 0.0 and y0 == y1 and (y0 - 0.5) == math.floor(y0 - 0.5):
        # along a row boundary: no cell interior is met; a crack if both sides are blocked
        return not _crack_across_rows(blocked, math.floor(y0 - 0.5), c_lo, c_hi)
    dy = y1 - y0
    for c in range(c_lo, c_hi + 1):
        if dx == 0.0:
            ya, yb = min(y0, y1), max(y0, y1)
        else:
            xa = max(x0, c - 0.5)
            xb = min(x1, c + 0.5)
            # exact products first, one rounding in the division: exact on the half-cell lattice
            ya = y0 + (xa - x0) * dy / dx if xa != x0 else y0
            yb = y0 + (xb - x0) * dy / dx if xb != x1 else y1
            if ya > yb:
                ya, yb = yb, ya
        r_lo, r_hi = _row_range(ya, yb, closed, height)
        for r in range(r_lo, r_hi + 1):
            if blocked[r, c]:
                return False
    return True


@njit(cache=True, nogil=True)
def first_blocked_segment(blocked: np.ndarray, path: np.ndarray, closed: bool) -> int:
    """Index i of the first segment path[i]-path[i+1] that is not clear, or -1 when all are."""
    for i in range(path.shape[0] - 1):
        if not segment_clear(
            blocked, path[i, 0], path[i, 1], path[i + 1, 0], path[i + 1, 1], closed
        ):
            return i
    single = path.shape[0] == 1
    if single and not segment_clear(
        blocked, path[0, 0], path[0, 1], path[0, 0], path[0, 1], closed
    ):
        return 0
    return -1


def blocked_u8(blocked: np.ndarray) -> np.ndarray:
    """The blocked array as contiguous uint8, the form the compiled tests take fastest."""
    return np.ascontiguousarray(blocked, dtype=np.uint8)
