"""An independent computation of a path's clearance, for tests/test_clearance.py: the distance to
*every* blocked square (no pruning, no envelope), the least by exact segment-square distances,
the mean by scipy's adaptive quadrature on pieces of at most 0.01 cell, cut at cell boundaries."""

from __future__ import annotations

import itertools
import math

import numpy as np
from scipy.integrate import quad


def along(h: float, a: float) -> float:
    """The integral of sqrt(h^2 + u^2) for u from 0 to a (by hand: an antiderivative)."""
    return 0.5 * (a * math.hypot(a, h) + h * h * math.asinh(a / h))


def square_distance(point: np.ndarray, cells: np.ndarray) -> float:
    rows = np.maximum(np.abs(point[0] - cells[:, 0]) - 0.5, 0.0)
    cols = np.maximum(np.abs(point[1] - cells[:, 1]) - 0.5, 0.0)
    return float(np.hypot(rows, cols).min())


def segment_square_distance(a: np.ndarray, b: np.ndarray, cell: np.ndarray) -> float:
    """Exact distance between segment ab and the closed square of `cell` (clip, then the ends
    against the square and the square's corners against the segment)."""
    lo, hi, step = cell - 0.5, cell + 0.5, b - a
    t0, t1 = 0.0, 1.0
    for k in range(2):
        if step[k] == 0:
            if not lo[k] <= a[k] <= hi[k]:
                t0, t1 = 1.0, 0.0
        else:
            u0, u1 = sorted(((lo[k] - a[k]) / step[k], (hi[k] - a[k]) / step[k]))
            t0, t1 = max(t0, u0), min(t1, u1)
    if t0 <= t1:
        return 0.0
    corners = np.array([(lo[0], lo[1]), (lo[0], hi[1]), (hi[0], lo[1]), (hi[0], hi[1])])
    ends = [square_distance(p, cell[None, :]) for p in (a, b)]
    length2 = float(step @ step)
    for corner in corners:
        t = min(max(float((corner - a) @ step) / length2, 0.0), 1.0)
        ends.append(float(np.linalg.norm(corner - (a + t * step))))
    return min(ends)


def brute_force(blocked: np.ndarray, path: np.ndarray) -> tuple[float, float]:
    cells = np.argwhere(blocked).astype(float)
    if len(path) == 1:
        d = square_distance(path[0], cells)
        return d, d
    least = min(
        segment_square_distance(a, b, cell) for a, b in itertools.pairwise(path) for cell in cells
    )
    total = length = 0.0
    for a, b in itertools.pairwise(path):
        seg = float(np.linalg.norm(b - a))
        if seg == 0:
            continue
        # pieces of at most 0.01 cell, cut where the segment crosses a cell boundary too (where
        # the distance has kinks quad's error estimate can miss)
        crossings = [
            (k + 0.5 - a[axis]) / (b[axis] - a[axis])
            for axis in (0, 1)
            if b[axis] != a[axis]
            for k in range(
                math.floor(min(a[axis], b[axis]) - 0.5), math.ceil(max(a[axis], b[axis]))
            )
        ]
        marks = np.unique(np.clip([*np.linspace(0.0, 1.0, math.ceil(seg / 0.01) + 1), *crossings],
                                  0.0, 1.0))  # fmt: skip
        total += seg * sum(
            quad(lambda t, a=a, b=b: square_distance(a + t * (b - a), cells), t0, t1, epsabs=1e-14,
                 epsrel=1e-13, limit=200)[0]
            for t0, t1 in itertools.pairwise(marks)
        )  # fmt: skip
        length += seg
    return least, total / length if length else least
