"""The segment rule is exact on float edges (issue 25, case 3): for endpoints one float step off a
cell boundary, the compiled rule agrees with a brute-force reference in rational arithmetic that
shares no code with it (every cell clipped against the segment, Liang-Barsky style), under both
motion models (corner cutting on and off, 4- and 8-connected), and so does the judge."""

from __future__ import annotations

import itertools
from fractions import Fraction

import numpy as np
import pytest

from antbench.maps.geometry import (
    UNDECIDED,
    blocked_u8,
    exact_segment_clear,
    first_blocked_segment,
    segment_clear,
    segment_surely_clear,
    segment_verdict,
)
from antbench.maps.grid import GridMap, MotionModel
from antbench.maps.shortest import optimal_cost
from antbench.maps.validation import invalid_reason

HALF = Fraction(1, 2)


def _t_range(p: Fraction, d: Fraction, lo: Fraction, hi: Fraction, strict: bool):
    """The parameters t (an interval, None for every t, or 'empty') at which p + t d lies in
    [lo, hi] (or (lo, hi) when strict)."""
    if d == 0:
        inside = lo < p < hi if strict else lo <= p <= hi
        return None if inside else "empty"
    a, b = (lo - p) / d, (hi - p) / d
    return (min(a, b), max(a, b))


def _meets(p, q, r: int, c: int, strict: bool) -> bool:
    """Whether the segment p-q meets cell (r, c): its closed square, or its interior (strict)."""
    lows, highs = [], []
    for axis, centre in ((0, r), (1, c)):
        found = _t_range(p[axis], q[axis] - p[axis], centre - HALF, centre + HALF, strict)
        if found == "empty":
            return False
        if found is not None:
            lows.append(found[0])
            highs.append(found[1])
    if not lows:
        return True
    low, high = max(lows), min(highs)
    if strict:  # [0, 1] meets the open interval (low, high)
        return low < high and low < 1 and high > 0
    return max(low, 0) <= min(high, 1)


def reference_clear(blocked: np.ndarray, a, b, closed: bool) -> bool:
    """The rule as docs/harness.md states it, checked cell by cell in exact arithmetic."""
    height, width = blocked.shape
    p = (Fraction(float(a[0])), Fraction(float(a[1])))
    q = (Fraction(float(b[0])), Fraction(float(b[1])))
    for y, x in (p, q):
        if not (-HALF <= y <= height - HALF and -HALF <= x <= width - HALF):
            return False
    for r, c in itertools.product(range(height), range(width)):
        if blocked[r, c] and _meets(p, q, r, c, strict=not closed):
            return False
    if closed:
        return True

    def shut(r: int, c: int) -> bool:
        return not (0 <= r < height and 0 <= c < width) or bool(blocked[r, c])

    # a crack: a stretch of positive length along an edge whose two cells are blocked (or outside)
    for axis in (0, 1):
        other = 1 - axis
        line = p[axis]
        if q[axis] != line or (line - HALF).denominator != 1:
            continue
        k = int(line - HALF)
        lo, hi = sorted((p[other], q[other]))
        size = width if axis == 0 else height
        for m in range(-1, size + 1):
            if min(hi, m + HALF) - max(lo, m - HALF) > 0:
                sides = ((k, m), (k + 1, m)) if axis == 0 else ((m, k), (m, k + 1))
                if all(shut(*cell) for cell in sides):
                    return False
    return True


def near(values) -> list[float]:
    """Each value and its two float neighbours."""
    out = []
    for v in values:
        out += [np.nextafter(v, -np.inf), v, np.nextafter(v, np.inf)]
    return out


def boundary_points(height: int, width: int) -> list[tuple[float, float]]:
    """Points on and one float step off every cell boundary and centre of the map (and off the
    map's border by one step), in both coordinates."""
    rows = near([k / 2 for k in range(-1, 2 * height)])
    cols = near([k / 2 for k in range(-1, 2 * width)])
    return [(r, c) for r in rows for c in cols]


MAPS = [
    np.random.default_rng(seed).random((4, 5)) < density
    for seed, density in ((0, 0.35), (1, 0.5), (2, 0.25), (3, 0.45))
]


@pytest.mark.parametrize("closed", [True, False], ids=["no-corner-cutting", "corner-cutting"])
@pytest.mark.parametrize("index", range(len(MAPS)))
def test_the_compiled_rule_is_exact_one_float_step_off_every_boundary(index, closed):
    blocked = MAPS[index]
    u8 = blocked_u8(blocked)
    points = boundary_points(*blocked.shape)
    rng = np.random.default_rng(100 + index)
    picks = rng.integers(len(points), size=(3000, 2))
    # every segment from a few lattice corners and centres too (lines through many corners)
    anchors = [points[i] for i in rng.choice(len(points), size=40, replace=False)]
    pairs = [(points[i], points[j]) for i, j in picks] + list(itertools.combinations(anchors, 2))
    wrong, undecided = [], 0
    for a, b in pairs:
        expected = reference_clear(blocked, a, b, closed)
        compiled = segment_verdict(u8, a[0], a[1], b[0], b[1], closed)
        got = bool(segment_clear(u8, a[0], a[1], b[0], b[1], closed))
        rational = exact_segment_clear(u8, a[0], a[1], b[0], b[1], closed)
        # floats decide every segment but those with a coordinate within 1e-120 of zero
        tiny = any(0 < abs(v) < 1e-120 for v in (*a, *b))
        undecided += compiled == UNDECIDED
        if (compiled != int(expected) and not (tiny and compiled == UNDECIDED)) or (
            got != expected or rational != expected
        ):
            wrong.append((a, b, expected, compiled, got, rational))
    assert not wrong, f"{len(wrong)} of {len(pairs)} disagree, e.g. {wrong[:3]}"
    assert undecided < len(pairs) // 10


def test_the_attack_of_issue_25_is_invalid():
    """The path slipped between cells (1, 2) and (2, 2), one float step into (2, 2), to a goal
    walled in on every side, and was judged valid with corner cutting (the crossing's rounding
    skipped row 2)."""
    cells = np.array(
        [
            [0, 0, 0, 0, 0],
            [0, 0, 1, 1, 1],
            [1, 1, 1, 0, 1],
            [1, 1, 1, 1, 1],
        ],
        dtype=bool,
    )
    path = np.array([[1, 1], [1.5, 1.5], [1.5000000000000002, 2.5], [2, 3]])
    for motion in (MotionModel(8, True), MotionModel(8, False), MotionModel(4, False)):
        grid = GridMap(cells, motion=motion)
        assert optimal_cost(grid, (1, 1), (2, 3)) is None  # the harness's own verdict
        reason = invalid_reason(grid, path, (1, 1), (2, 3), grid_moves=False)
        assert reason is not None and "meets a blocked cell" in reason, reason


@pytest.mark.parametrize(
    "motion",
    [MotionModel(8, True), MotionModel(8, False), MotionModel(4, False), MotionModel(4, True)],
    ids=lambda m: f"{m.connectivity}-{'cut' if m.corner_cutting else 'nocut'}",
)
def test_the_judge_agrees_with_the_reference_on_float_edges(motion):
    """invalid_reason on continuous paths whose points lie one float step off cell boundaries
    says "meets a blocked cell" exactly when a segment is not clear by the reference."""
    blocked = MAPS[1]
    grid = GridMap(blocked, motion=motion)
    points = boundary_points(*blocked.shape)
    rng = np.random.default_rng(7)
    closed = not motion.corner_cutting
    for _ in range(300):
        middle = [points[i] for i in rng.integers(len(points), size=3)]
        path = np.array([(0.0, 0.0), *middle, (3.0, 4.0)])
        expected = all(
            reference_clear(blocked, a, b, closed) for a, b in itertools.pairwise(path.tolist())
        )
        reason = invalid_reason(grid, path, (0, 0), (3, 4), grid_moves=False)
        blocked_here = reason is not None and "meets a blocked cell" in reason
        assert blocked_here == (not expected), (path.tolist(), reason)


def test_what_floats_cannot_decide_the_judge_decides_exactly():
    """Coordinates within 1e-300 of zero: products that may underflow leave the compiled rule
    undecided; segment_clear and the judge then decide with rationals, and the compiled callers'
    test says not clear."""
    blocked = np.zeros((3, 3), dtype=bool)
    blocked[1, 1] = True
    u8 = blocked_u8(blocked)
    cases = [
        ((1e-300, 0.0), (0.0, 1e-300)),
        ((0.0, -1e-300), (2.0, 1e-300)),
        ((1e-300, 0.0), (2.0, 2.0)),  # through the corner (0.5, 0.5) and the blocked cell
        ((1e-300, 0.0), (1.0, 1.0 - 1e-16)),
        ((0.0, 1e-300), (2.0, 0.5)),
    ]
    for a, b in cases:
        for closed in (True, False):
            verdict = segment_verdict(u8, a[0], a[1], b[0], b[1], closed)
            expected = reference_clear(blocked, a, b, closed)
            assert verdict in (UNDECIDED, int(expected))
            assert segment_clear(u8, a[0], a[1], b[0], b[1], closed) == expected
            if verdict == UNDECIDED:
                assert not segment_surely_clear(u8, a[0], a[1], b[0], b[1], closed)
            path = np.array([a, b])
            assert (first_blocked_segment(u8, path, closed) == -1) == expected
    assert segment_verdict(u8, 1e-300, 0.0, 2.0, 2.0, False) == UNDECIDED


def test_the_end_points_tolerance_is_absolute_in_cells():
    """An end point 0.035 cells short of the goal on a 1x4000 map was accepted: the tolerance
    scaled with the coordinates (issue 25, case 9). It is 1e-9 cells on each axis."""
    grid = GridMap(np.zeros((1, 4000), dtype=bool), motion=MotionModel(8, True))
    start, goal = (0, 0), (0, 3999)
    for end in (3999 - 0.035, 3999 - 2e-9, 3999 + 2e-9):
        reason = invalid_reason(grid, np.array([[0.0, 0.0], [0.0, end]]), start, goal,
                                grid_moves=False)  # fmt: skip
        assert reason is not None and "not at the goal" in reason, (end, reason)
    reason = invalid_reason(grid, np.array([[0.0, 0.035], [0.0, 3999.0]]), (0, 0), goal,
                            grid_moves=False)  # fmt: skip
    assert reason is not None and "not at the start" in reason
    for end in (3999.0, 3999 - 5e-10):
        path = np.array([[0.0, 0.0], [0.0, end]])
        assert invalid_reason(grid, path, start, goal, grid_moves=False) is None
