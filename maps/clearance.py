"""Clearance of a path: its least and its mean distance to the nearest blocked cell, exactly.

Cell (r, c) is the closed square [r - 1/2, r + 1/2] x [c - 1/2, c + 1/2] (docs/metrics.md) and a
path a polyline of (row, col) points. For a point p, d(p) is the Euclidean distance from p to the
nearest blocked square (0 on or inside one), squares, not centres. `clearance_min` is the least
d over the whole polyline; `clearance_mean` is (1 / L) * the integral of d along the arc length.

Both are computed in closed form, nothing is sampled. Each segment is cut where it crosses a
half-integer row or column, so that every piece lies in one closed cell. Seen from inside one
free cell, every blocked square's nearest point is either on a line (a square in the same row or
column: its facing edge) or one point (a square in another row and column: its facing corner),
the same for the whole cell. So along a piece, d is the lower envelope of a few functions, each
the distance to a line (linear in the arc length s) or to a point (sqrt((s - s0)^2 + h^2)). The
envelope's breakpoints are where two of them are equal (a root of a quadratic in s); between
them one function is least and its integral is closed form (linear, or u sqrt(u^2 + h^2) / 2 +
h^2 asinh(u / h) / 2). The least value is each function's own minimum on the piece.

Which squares can be nearest anywhere in a cell is bounded by the nearest blocked cell centre
(distance e from the cell's centre, searched row by row outward): no point of the cell is farther
than e - 1/2 + sqrt(2)/2 from a blocked square, and no square whose centre lies farther than that
plus sqrt(2) from the cell's centre comes that close. In each row only the nearest blocked cell on
either side of the cell's column can matter; of those, a square is dropped when another is at
least as near in both coordinates (its corner) or an edge line is at least as near (a square
beyond a nearer one in the same row or column). Near obstacles the map's own blocked array is
scanned; a cell farther than `_SCAN_ROWS` from every blocked cell looks rows up in an index of the
ends of the blocked runs instead (built once per path, when first needed), so the work per path
cell grows with its clearance, not its square. Besides that index, memory is a few arrays as long
as the map's side (not its area).

Cells outside the map are not obstacles (`BORDER_IS_OBSTACLE`): "the nearest blocked cell", and
Bench-MR's default. A map with nothing blocked has no clearance at all (absent), and a path along
the map's edge is not marked down for an edge the map does not draw as blocked.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit

from antbench.maps.metrics import ZERO_LENGTH

# Whether the map's border counts as an obstacle for clearance (docs/metrics.md, "Clearance").
BORDER_IS_OBSTACLE = False

_HALF_DIAGONAL = math.sqrt(2.0) / 2.0
_KIND_LINE, _KIND_POINT = 0, 1


@dataclass(frozen=True)
class Clearance:
    """The least and the mean distance (cells) from a path to the nearest blocked square."""

    minimum: float
    mean: float


# -- the nearest blocked cells of one row, by scanning or from an index of the blocked runs -----
# Up to this many rows out from a cell the blocked cells are found by scanning the map; a cell
# whose nearest blocked centre lies farther looks rows up in the index of blocked runs instead
# (built once per path, when first needed): scanning would cost the square of the distance.
_SCAN_ROWS = 24


@njit(cache=True, nogil=True)
def _run_index(blocked: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per row, the sorted columns of the blocked cells with a free cell left or right of them
    (the ends of the row's blocked runs): `cols[ptr[r]:ptr[r + 1]]`. The nearest blocked cell on
    either side of a free cell of the row is always one of them."""
    height, width = blocked.shape
    ptr = np.zeros(height + 1, dtype=np.int64)
    for step in range(2):  # count, then fill
        cols = np.empty(ptr[height] if step else 0, dtype=np.int32)
        for r in range(height):
            at = ptr[r]
            for c in range(width):
                if blocked[r, c] and (
                    (c > 0 and not blocked[r, c - 1]) or (c < width - 1 and not blocked[r, c + 1])
                ):
                    if step:
                        cols[at] = c
                    at += 1
            if not step:
                ptr[r + 1] = at
    return ptr, cols


@njit(cache=True, nogil=True)
def _row_sides(
    blocked: np.ndarray, ptr: np.ndarray, cols: np.ndarray, r: int, c0: int, reach: int
) -> tuple[int, int]:
    """The nearest blocked columns left (< c0) and right (> c0) of c0 in row r, at most `reach`
    columns away (-1 and the width when there is none), from the run index when it is built."""
    width = blocked.shape[1]
    left, right = -1, width
    if ptr.shape[0] > 0:
        lo, hi = ptr[r], ptr[r + 1]
        if lo == hi:  # no blocked run ends in this row (most rows far from every obstacle)
            return left, right
        i = lo + np.searchsorted(cols[lo:hi], c0)
        if i > lo and c0 - cols[i - 1] <= reach:
            left = cols[i - 1]
        if i < hi and cols[i] == c0:
            i += 1
        if i < hi and cols[i] - c0 <= reach:
            right = cols[i]
        return left, right
    for j in range(1, min(reach, c0) + 1):
        if blocked[r, c0 - j]:
            left = c0 - j
            break
    for j in range(1, min(reach, width - 1 - c0) + 1):
        if blocked[r, c0 + j]:
            right = c0 + j
            break
    return left, right


@njit(cache=True, nogil=True)
def _nearest_centre_sq(
    blocked: np.ndarray, ptr: np.ndarray, cols: np.ndarray, r0: int, c0: int, limit: int
) -> int:
    """The squared distance from (r0, c0) to the nearest blocked cell's centre, looking at most
    `limit` rows and columns away; -1 when there is none that near. Without the run index only
    the cells at most `_SCAN_ROWS` rows and columns away are scanned: -2 when that cannot tell
    (the nearest is farther; then build the index and ask again)."""
    height, width = blocked.shape
    scanning = ptr.shape[0] == 0
    window = min(limit, _SCAN_ROWS) if scanning else limit
    best = -1
    for k in range(window + 1):
        if best >= 0 and k * k >= best:
            break
        for r in (r0 - k, r0 + k):
            if r < 0 or r >= height or (k == 0 and r != r0 - k):  # row r0 once
                continue
            if blocked[r, c0]:
                dc = 0
            else:
                reach = window if best < 0 else min(window, math.floor(math.sqrt(best - k * k)) + 1)
                left, right = _row_sides(blocked, ptr, cols, r, c0, reach)
                if left < 0 and right >= width:
                    continue
                dc = min(c0 - left if left >= 0 else width, right - c0 if right < width else width)
            d2 = k * k + dc * dc
            if best < 0 or d2 < best:
                best = d2
    if scanning and window < limit and (best < 0 or best > window * window):
        return -2  # a cell outside the window scanned may be nearer
    return best


# -- the candidate features of one cell ------------------------------------------------------------
@njit(cache=True, nogil=True)
def _cell_features(
    blocked: np.ndarray, ptr: np.ndarray, cols: np.ndarray, r0: int, c0: int, border: bool,
    out: np.ndarray,
) -> int:  # fmt: skip
    """The features of free cell (r0, c0): rows of `out` are (kind, y, x), a line (kind 0: y is
    the direction 0 up, 1 down, 2 left, 3 right; x the line's coordinate) or a point (kind 1:
    the corner (y, x)). Returns how many; -1 when no blocked square exists at all (and the
    border is no obstacle); -2 when the run index is needed (`_nearest_centre_sq`). `out` must
    hold 4 + 4 * (2 * radius + 1) rows for the radius used."""
    height, width = blocked.shape
    span = max(r0, height - 1 - r0, c0, width - 1 - c0)
    # no point of the cell is farther than this from the nearest border line
    border_far = min(r0, height - 1 - r0, c0, width - 1 - c0) + 0.5 + _HALF_DIAGONAL
    limit = span
    if border:  # no blocked square beyond this can be nearer than the border anywhere in the cell
        limit = min(span, math.ceil(border_far + 2 * _HALF_DIAGONAL) + 1)
    best = _nearest_centre_sq(blocked, ptr, cols, r0, c0, limit)
    if best == -2:
        return -2
    if best < 0 and not border:
        return -1
    far = 1e300  # no point of the cell is farther than this from a blocked square (or the border)
    if best >= 0:
        far = math.sqrt(best) - 0.5 + _HALF_DIAGONAL
    if border:
        far = min(far, border_far)
    reach = far + 2 * _HALF_DIAGONAL + 1e-9
    radius = min(math.floor(reach), span)
    reach2 = reach * reach
    # the four lines: nearest blocked cell in the same column above/below, same row left/right
    up, down, left, right = -np.inf, np.inf, -np.inf, np.inf
    for k in range(1, radius + 1):
        if r0 - k >= 0 and blocked[r0 - k, c0]:
            up = r0 - k + 0.5
            break
    for k in range(1, radius + 1):
        if r0 + k < height and blocked[r0 + k, c0]:
            down = r0 + k - 0.5
            break
    row_left, row_right = _row_sides(blocked, ptr, cols, r0, c0, radius)
    if row_left >= 0:
        left = row_left + 0.5
    if row_right < width:
        right = row_right - 0.5
    if border:
        up, down = max(up, -0.5), min(down, height - 0.5)
        left, right = max(left, -0.5), min(right, width - 0.5)
    n = 0
    for direction, value in ((0, up), (1, down), (2, left), (3, right)):
        if math.isfinite(value):
            out[n, 0], out[n, 1], out[n, 2] = _KIND_LINE, direction, value
            n += 1
    # corners, rows from the nearest outward: in each row only the nearest blocked cell on each
    # side matters, and only when it is nearer in columns than every corner of a nearer row on
    # that side (otherwise that corner is at least as near in both coordinates); rows beyond the
    # same-column line, and columns beyond the same-row lines, are dominated by those lines
    for vertical in (-1, 1):
        line_row = up if vertical < 0 else down
        staircase_left, staircase_right = -np.inf, np.inf
        for k in range(1, radius + 1):
            r = r0 + vertical * k
            if r < 0 or r >= height:
                break
            corner_r = r - vertical * 0.5
            if (vertical < 0 and corner_r <= line_row) or (vertical > 0 and corner_r >= line_row):
                break
            if reach2 < k * k + 1:
                break
            sides = _row_sides(blocked, ptr, cols, r, c0, math.floor(math.sqrt(reach2 - k * k)) + 1)
            for c in sides:
                if c < 0 or c >= width:
                    continue
                if c < c0:
                    corner_c = c + 0.5
                    if corner_c <= staircase_left or corner_c <= left:
                        continue
                    staircase_left = corner_c
                else:
                    corner_c = c - 0.5
                    if corner_c >= staircase_right or corner_c >= right:
                        continue
                    staircase_right = corner_c
                out[n, 0], out[n, 1], out[n, 2] = _KIND_POINT, corner_r, corner_c
                n += 1
    return n


# -- one piece: the envelope of the features along it ---------------------------------------------
@njit(cache=True, nogil=True)
def _line_form(
    feature: np.ndarray, ay: float, ax: float, uy: float, ux: float
) -> tuple[float, float]:
    """(a, b) with distance a + b s to the feature's line along the piece A + s u."""
    direction, value = int(feature[1]), feature[2]
    if direction == 0:
        return ay - value, uy
    if direction == 1:
        return value - ay, -uy
    if direction == 2:
        return ax - value, ux
    return value - ax, -ux


@njit(cache=True, nogil=True)
def _distance(kind: int, p: float, q: float, s: float) -> float:
    """The feature's distance at arc length s: a line (a = p, b = q) or a point (s0 = p, h = q)."""
    if kind == _KIND_LINE:
        return max(p + q * s, 0.0)
    return math.sqrt((s - p) * (s - p) + q * q)


@njit(cache=True, nogil=True)
def _point_primitive(u: float, h: float) -> float:
    """An antiderivative of sqrt(u^2 + h^2) in u."""
    if h <= 0.0:
        return 0.5 * u * abs(u)
    return 0.5 * (u * math.sqrt(u * u + h * h) + h * h * math.asinh(u / h))


@njit(cache=True, nogil=True)
def _integral(kind: int, p: float, q: float, s0: float, s1: float) -> float:
    """The integral of the feature's distance over [s0, s1]."""
    if kind == _KIND_LINE:
        return 0.5 * (s1 - s0) * (_distance(kind, p, q, s0) + _distance(kind, p, q, s1))
    return _point_primitive(s1 - p, q) - _point_primitive(s0 - p, q)


@njit(cache=True, nogil=True)
def _add_root(roots: np.ndarray, n: int, s: float, length: float) -> int:
    if 0.0 < s < length:
        roots[n] = s
        return n + 1
    return n


@njit(cache=True, nogil=True)
def _quadratic_roots(a: float, b: float, c: float, roots: np.ndarray, n: int, length: float) -> int:
    """Append the real roots of a s^2 + b s + c in (0, length) (stable formulas)."""
    scale = max(abs(a), abs(b), abs(c))
    if scale == 0.0:
        return n
    if abs(a) <= 1e-14 * scale:
        if b != 0.0:
            n = _add_root(roots, n, -c / b, length)
        return n
    disc = b * b - 4.0 * a * c
    if disc < 0.0:
        return n
    root = math.sqrt(disc)
    qq = -0.5 * (b + root) if b >= 0.0 else -0.5 * (b - root)
    if qq != 0.0:
        n = _add_root(roots, n, qq / a, length)
        n = _add_root(roots, n, c / qq, length)
    else:
        n = _add_root(roots, n, 0.0, length)
    return n


@njit(cache=True, nogil=True)
def _crossings(kind_i: int, p_i: float, q_i: float, kind_j: int, p_j: float, q_j: float,
               roots: np.ndarray, n: int, length: float) -> int:  # fmt: skip
    """Append where the two features' squared distances are equal, in (0, length)."""
    if kind_i == _KIND_LINE and kind_j == _KIND_LINE:  # a_i + b_i s = a_j + b_j s
        if q_i != q_j:
            n = _add_root(roots, n, (p_j - p_i) / (q_i - q_j), length)
        return n
    if kind_i == _KIND_POINT and kind_j == _KIND_POINT:  # (s-si)^2+hi^2 = (s-sj)^2+hj^2
        if p_i != p_j:
            s = (p_i * p_i + q_i * q_i - p_j * p_j - q_j * q_j) / (2.0 * (p_i - p_j))
            n = _add_root(roots, n, s, length)
        return n
    if kind_i == _KIND_POINT:
        kind_i, p_i, q_i, kind_j, p_j, q_j = kind_j, p_j, q_j, kind_i, p_i, q_i
    # (a + b s)^2 = (s - s0)^2 + h^2
    a, b, s0, h = p_i, q_i, p_j, q_j
    return _quadratic_roots(b * b - 1.0, 2.0 * (a * b + s0), a * a - s0 * s0 - h * h, roots, n,
                            length)  # fmt: skip


@njit(cache=True, nogil=True)
def _feature_minimum(kind: int, p: float, q: float, length: float) -> float:
    """The feature's least distance over [0, length]."""
    if kind == _KIND_LINE:
        return min(_distance(kind, p, q, 0.0), _distance(kind, p, q, length))
    if 0.0 <= p <= length:
        return q
    return min(_distance(kind, p, q, 0.0), _distance(kind, p, q, length))


@njit(cache=True, nogil=True)
def _piece(
    features: np.ndarray, count: int, ay: float, ax: float, by: float, bx: float,
    kinds: np.ndarray, ps: np.ndarray, qs: np.ndarray, spare: np.ndarray,
) -> tuple[float, float]:  # fmt: skip
    """(least distance, integral of the distance) along the piece A -> B inside one free cell."""
    length = math.hypot(by - ay, bx - ax)
    uy, ux = (by - ay) / length, (bx - ax) / length
    # every feature in arc-length form; the envelope is never above `bound` on the piece (the
    # least of the features' maxima, at an end since each distance is convex)
    bound = np.inf
    for i in range(count):
        if int(features[i, 0]) == _KIND_LINE:
            p, q = _line_form(features[i], ay, ax, uy, ux)
        else:
            dy, dx = features[i, 1] - ay, features[i, 2] - ax
            p, q = dy * uy + dx * ux, abs(uy * dx - ux * dy)
        kinds[i], ps[i], qs[i] = int(features[i, 0]), p, q
        top = max(_distance(kinds[i], p, q, 0.0), _distance(kinds[i], p, q, length))
        bound = min(bound, top)
    kept = 0
    least = np.inf
    for i in range(count):  # a feature whose own least is above `bound` is never the nearest
        low = _feature_minimum(kinds[i], ps[i], qs[i], length)
        if low <= bound + 1e-12:
            kinds[kept], ps[kept], qs[kept] = kinds[i], ps[i], qs[i]
            kept += 1
            least = min(least, low)
    # at most two roots per pair: `spare` unless the piece has an unusual number of features
    roots = spare if kept * kept + 1 <= spare.shape[0] else np.empty(kept * kept + 1)
    n = 0
    for i in range(kept):
        for j in range(i + 1, kept):
            n = _crossings(kinds[i], ps[i], qs[i], kinds[j], ps[j], qs[j], roots, n, length)
    marks = roots[:n]
    marks.sort()
    total = 0.0
    s0 = 0.0
    for m in range(n + 1):
        s1 = marks[m] if m < n else length
        if s1 <= s0:
            continue
        middle = 0.5 * (s0 + s1)
        chosen, chosen_value = 0, np.inf
        for i in range(kept):
            value = _distance(kinds[i], ps[i], qs[i], middle)
            if value < chosen_value:
                chosen, chosen_value = i, value
        total += _integral(kinds[chosen], ps[chosen], qs[chosen], s0, s1)
        s0 = s1
    return least, total


@njit(cache=True, nogil=True)
def _point_distance(features: np.ndarray, count: int, y: float, x: float) -> float:
    """The distance from the point (y, x) of the cell to the nearest of its features."""
    best = np.inf
    for i in range(count):
        if int(features[i, 0]) == _KIND_LINE:
            direction, value = int(features[i, 1]), features[i, 2]
            if direction == 0:
                d = y - value
            elif direction == 1:
                d = value - y
            elif direction == 2:
                d = x - value
            else:
                d = value - x
            best = min(best, max(d, 0.0))
        else:
            best = min(best, math.hypot(y - features[i, 1], x - features[i, 2]))
    return best


@njit(cache=True, nogil=True)
def _cuts(a: float, b: float, out: np.ndarray, n: int) -> int:
    """Append the t in (0, 1) where a + t (b - a) crosses a half-integer."""
    if a == b:
        return n
    lo, hi = min(a, b), max(a, b)
    k = math.floor(lo - 0.5) + 0.5
    while k <= hi:
        if lo < k < hi:
            out[n] = (k - a) / (b - a)
            n += 1
        k += 1.0
    return n


@njit(cache=True, nogil=True)
def _index(value: float, size: int) -> int:
    """The cell whose closed extent holds `value` (the upper one on a boundary), in 0..size-1."""
    return min(max(math.floor(value + 0.5), 0), size - 1)


@njit(cache=True, nogil=True)
def _features_of(
    blocked: np.ndarray, index: tuple[np.ndarray, np.ndarray], r0: int, c0: int, border: bool,
    out: np.ndarray,
) -> tuple[int, tuple[np.ndarray, np.ndarray]]:  # fmt: skip
    """`_cell_features` of (r0, c0), and the run index, built now if this cell needs it."""
    count = _cell_features(blocked, index[0], index[1], r0, c0, border, out)
    if count == -2:
        index = _run_index(blocked)
        count = _cell_features(blocked, index[0], index[1], r0, c0, border, out)
    return count, index


@njit(cache=True, nogil=True)
def _clearance(blocked: np.ndarray, points: np.ndarray, border: bool) -> tuple[float, float, float]:
    """(least distance, integral of the distance, length) over the polyline; the least is -1 when
    the map has no blocked square (nor border); a one-point path has length 0 and its point's
    distance as the least."""
    height, width = blocked.shape
    radius = max(height, width)
    features = np.empty((4 + 4 * (2 * radius + 1), 3))
    kinds = np.empty(features.shape[0], dtype=np.int64)
    ps = np.empty(features.shape[0])
    qs = np.empty(features.shape[0])
    cuts = np.empty(2 * (height + width) + 4)
    spare = np.empty(1025)
    cell_r, cell_c, count = -1, -1, 0
    least, total, length = np.inf, 0.0, 0.0
    index = (np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int32))  # built when first needed
    if points.shape[0] == 1:
        r0 = _index(points[0, 0], height)
        c0 = _index(points[0, 1], width)
        if blocked[r0, c0]:
            return 0.0, 0.0, 0.0
        count, index = _features_of(blocked, index, r0, c0, border, features)
        if count < 0:
            return -1.0, 0.0, 0.0
        return _point_distance(features, count, points[0, 0], points[0, 1]), 0.0, 0.0
    for i in range(points.shape[0] - 1):
        ay, ax, by, bx = points[i, 0], points[i, 1], points[i + 1, 0], points[i + 1, 1]
        if math.hypot(by - ay, bx - ax) <= 1e-12:
            continue
        n = _cuts(ay, by, cuts, 0)
        n = _cuts(ax, bx, cuts, n)
        ts = cuts[:n]
        ts.sort()
        t0 = 0.0
        for m in range(n + 1):
            t1 = ts[m] if m < n else 1.0
            if t1 <= t0:
                continue
            py0, px0 = ay + t0 * (by - ay), ax + t0 * (bx - ax)
            py1, px1 = ay + t1 * (by - ay), ax + t1 * (bx - ax)
            t0 = t1
            piece = math.hypot(py1 - py0, px1 - px0)
            if piece <= 0.0:
                continue
            length += piece
            r0 = _index(0.5 * (py0 + py1), height)
            c0 = _index(0.5 * (px0 + px1), width)
            if blocked[r0, c0]:  # on a blocked cell's edge (corner cutting): distance 0
                least = 0.0
                continue
            if r0 != cell_r or c0 != cell_c:
                cell_r, cell_c = r0, c0
                count, index = _features_of(blocked, index, r0, c0, border, features)
                if count < 0:
                    return -1.0, 0.0, 0.0
            low, integral = _piece(features, count, py0, px0, py1, px1, kinds, ps, qs, spare)
            least = min(least, low)
            total += integral
    return least, total, length


def path_clearance(
    blocked: np.ndarray, path: Any, *, border_is_obstacle: bool = BORDER_IS_OBSTACLE
) -> Clearance | None:
    """The clearance of `path` (an (N, 2) array of (row, col) points inside the map) on the map
    whose blocked cells are `blocked`; None when there is no blocked square to be near (and the
    border is no obstacle) or the path is empty. Meant for valid paths (the harness measures
    nothing else); a point inside a blocked cell has distance 0."""
    points = np.ascontiguousarray(path, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 2 or not np.all(np.isfinite(points)):
        raise ValueError("path must be a finite (N, 2) array of (row, col) points")
    if len(points) == 0:
        return None
    steps = np.hypot(*np.diff(points, axis=0).T)
    kept = np.concatenate(([True], steps > ZERO_LENGTH))
    least, total, length = _clearance(np.ascontiguousarray(blocked, dtype=np.bool_),
                                      points[kept], bool(border_is_obstacle))  # fmt: skip
    if least < 0:
        return None
    return Clearance(
        minimum=float(least), mean=float(total / length) if length > 0 else float(least)
    )
