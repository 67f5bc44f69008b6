"""Path metrics measured by the harness from the path alone, the same way for every planner.

A planner's own claims (its cost, its status) are never used here: validity comes from
`antbench.maps.validation.invalid_reason`, length and turns from the points. Definitions:
docs/metrics.md.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from antbench.maps.grid import Cell, GridMap
from antbench.maps.turning import CUSP_THRESHOLD_DEG, TURN_OPERATORS

_OPERATOR_ANGLES = np.array(sorted(TURN_OPERATORS), dtype=np.float64)
_OPERATOR_VALUES = np.array([TURN_OPERATORS[a] for a in sorted(TURN_OPERATORS)], dtype=np.float64)

HISTOGRAM_BINS: tuple[int, ...] = (45, 90, 135, 180)

# A segment shorter than this (cell units) has no heading and is dropped.
ZERO_LENGTH = 1e-12
# A heading change smaller than this (degrees) is float noise on a straight line, not a turn.
STRAIGHT_TOLERANCE_DEG = 1e-6


def turn_operator(angle_deg: float | np.ndarray) -> float | np.ndarray:
    """The paper's h(theta) for a heading change in degrees (sign ignored), linear between entries.

    Grid angles (0, 45, ..., 180) give the table's values exactly; others are interpolated so that
    continuous paths can be scored on the same scale.
    """
    angle = np.abs(np.asarray(angle_deg, dtype=np.float64))
    if np.any(angle > 180.0 + 1e-9):
        raise ValueError(f"a heading change lies in [-180, 180] degrees, got {angle_deg!r}")
    values = np.interp(np.minimum(angle, 180.0), _OPERATOR_ANGLES, _OPERATOR_VALUES)
    return float(values) if values.ndim == 0 else values


def _as_points(path: Any) -> np.ndarray | None:
    """The path as a finite (N, 2) float array, or None when it cannot be measured at all."""
    try:
        pts = np.asarray(path, dtype=np.float64)
    except (TypeError, ValueError):
        return None
    if pts.size == 0:
        return np.zeros((0, 2))
    if pts.ndim != 2 or pts.shape[1] != 2 or not np.all(np.isfinite(pts)):
        return None
    return pts


def heading_changes(path: Any) -> np.ndarray:
    """Signed heading change in degrees at each vertex, in (-180, 180]; positive turns clockwise.

    Zero-length segments are dropped first, so a repeated point neither hides nor adds a turn.
    There is one entry per vertex joining two consecutive remaining segments; a collinear vertex
    gives 0 (within `STRAIGHT_TOLERANCE_DEG`, snapped to exactly 0) and a reversal gives +180.
    "Clockwise" is in the (row, col) picture with row 0 at the top: a step east (+col) followed by a
    step south (+row) is +90.
    """
    pts = _as_points(path)
    if pts is None:
        raise ValueError("path must be a finite (N, 2) array of (row, col) points")
    steps = np.diff(pts, axis=0)
    steps = steps[np.hypot(steps[:, 0], steps[:, 1]) > ZERO_LENGTH]
    if len(steps) < 2:
        return np.zeros(0)
    a, b = steps[:-1], steps[1:]
    # In (row, col) = (y down, x right), cross > 0 is a clockwise turn on screen.
    cross = a[:, 1] * b[:, 0] - a[:, 0] * b[:, 1]
    dot = a[:, 0] * b[:, 0] + a[:, 1] * b[:, 1]
    angles = np.degrees(np.arctan2(cross, dot))
    angles[angles <= -180.0] = 180.0  # atan2(-0.0, -1) is -180: a reversal is +180
    angles[np.abs(angles) < STRAIGHT_TOLERANCE_DEG] = 0.0
    return angles


def turn_histogram(changes: np.ndarray) -> dict[int, int]:
    """Counts of heading changes rounded to the nearest multiple of 45 degrees (ties round up).

    A change below 22.5 degrees rounds to 0 and is not counted; every key of `HISTOGRAM_BINS`
    is present.
    """
    bins = np.floor(np.abs(changes) / 45.0 + 0.5).astype(np.int64) * 45
    return {b: int(np.count_nonzero(bins == b)) for b in HISTOGRAM_BINS}


def weighted_turn_cost(changes: np.ndarray) -> float:
    """The paper's turn cost: sum over vertices of 1 - h(theta); a straight vertex adds 0."""
    if len(changes) == 0:
        return 0.0
    return float(np.sum(1.0 - turn_operator(changes)))


def cusp_count(changes: np.ndarray) -> int:
    """Heading changes of more than `CUSP_THRESHOLD_DEG` (beyond the straight-line tolerance, so
    that a 90 degree turn that floats put a hair over 90 is not one)."""
    return int(np.count_nonzero(np.abs(changes) > CUSP_THRESHOLD_DEG + STRAIGHT_TOLERANCE_DEG))


def _turning_rates(pts: np.ndarray, changes: np.ndarray) -> tuple[float, float] | None:
    """(mean, max) turning per unit length of the points `pts` whose `heading_changes` are
    `changes`, radians per cell; None for a path of length 0.

    The mean is the sum of |heading change| over the path's length (Bench-MR's "angle over
    length"). The max is the largest 2 |theta| / (a + b) over the turning vertices, a and b the
    lengths of the straight runs the vertex joins (collinear segments merged, as `heading_changes`
    snaps them): the discrete curvature OMPL's smoothness squares, independent of how many
    collinear points a straight stretch has. 0 for a straight path.
    """
    steps = np.diff(pts, axis=0)
    lengths = np.hypot(steps[:, 0], steps[:, 1])
    lengths = lengths[lengths > ZERO_LENGTH]
    total = math.fsum(lengths.tolist())
    if total == 0:
        return None
    angles = np.radians(np.abs(changes))
    turning = np.flatnonzero(angles)  # vertex i joins segments i and i + 1
    if len(turning) == 0:
        return 0.0, 0.0
    # run j ends at turning vertex j: its length is the sum of segments up to and including it
    ends = np.concatenate((turning, [len(lengths) - 1]))
    cumulative = np.concatenate(([0.0], np.cumsum(lengths)))
    runs = np.diff(cumulative[np.concatenate(([0], ends + 1))])
    rates = 2.0 * angles[turning] / (runs[:-1] + runs[1:])
    return float(np.sum(angles)) / total, float(np.max(rates))


def path_length(path: Any) -> float:
    """Sum of Euclidean segment lengths (math.fsum, so it does not depend on summation order)."""
    pts = _as_points(path)
    if pts is None:
        raise ValueError("path must be a finite (N, 2) array of (row, col) points")
    steps = np.diff(pts, axis=0)
    return math.fsum(np.hypot(steps[:, 0], steps[:, 1]).tolist())


def optimality_gap(length: float, optimal_cost: float | None) -> float | None:
    """length / optimal - 1; 0 when both are 0; inf when only the optimum is 0; None if unknown."""
    if optimal_cost is None or not math.isfinite(length):
        return None
    if optimal_cost == 0:
        return 0.0 if length == 0 else math.inf
    return length / optimal_cost - 1.0


@dataclass(frozen=True)
class PathMetrics:
    """What the harness records about one path. Field names are the results store's columns."""

    valid: bool
    invalid_reason: str | None
    length: float
    turns: int
    turn_histogram: dict[int, int] = field(default_factory=dict)
    total_turning_deg: float = 0.0
    weighted_turn_cost: float = 0.0
    gap: float | None = None
    turning_per_length_mean: float | None = None
    turning_per_length_max: float | None = None
    cusps: int = 0

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON values: histogram keys as strings, non-finite floats as None."""

        def finite(x: float | None) -> float | None:
            return x if x is not None and math.isfinite(x) else None

        return {
            "valid": self.valid,
            "invalid_reason": self.invalid_reason,
            "length": finite(self.length),
            "turns": self.turns,
            "turn_histogram": {str(k): v for k, v in self.turn_histogram.items()},
            "total_turning_deg": finite(self.total_turning_deg),
            "weighted_turn_cost": finite(self.weighted_turn_cost),
            "gap": finite(self.gap),
            "turning_per_length_mean": finite(self.turning_per_length_mean),
            "turning_per_length_max": finite(self.turning_per_length_max),
            "cusps": self.cusps,
        }

    __hash__ = None  # type: ignore[assignment]


def path_metrics(path: Any, *, valid: bool, optimal_cost: float | None = None) -> PathMetrics:
    """Length, turns and gap of `path` whose validity is already judged (`valid`).

    An invalid path is still measured (length, turns) so that reports can show how it went wrong;
    its gap is None. A path that is not a finite (N, 2) array gets length nan and no turns.
    """
    reason = None if valid else "invalid"
    pts = _as_points(path)
    if pts is None:
        return PathMetrics(
            valid=False,
            invalid_reason="path must be a finite (N, 2) array",
            length=math.nan,
            turns=0,
            turn_histogram=dict.fromkeys(HISTOGRAM_BINS, 0),
        )
    changes = heading_changes(pts)
    length = path_length(pts)
    rates = _turning_rates(pts, changes)
    return PathMetrics(
        valid=valid,
        invalid_reason=reason,
        length=length,
        turns=int(np.count_nonzero(changes)),
        turn_histogram=turn_histogram(changes),
        total_turning_deg=float(np.sum(np.abs(changes))),
        weighted_turn_cost=weighted_turn_cost(changes),
        gap=optimality_gap(length, optimal_cost) if valid else None,
        turning_per_length_mean=None if rates is None else rates[0],
        turning_per_length_max=None if rates is None else rates[1],
        cusps=cusp_count(changes),
    )


def measure(
    grid: GridMap,
    path: Any,
    start: Cell,
    goal: Cell,
    *,
    grid_moves: bool,
    optimal_cost: float | None = None,
) -> PathMetrics:
    """Judge and measure `path` for the query start -> goal on `grid` (see `path_metrics`).

    `grid_moves` is True for grid planners (each segment must be one legal move).
    """
    from antbench.maps.validation import invalid_reason

    reason = invalid_reason(grid, path, start, goal, grid_moves=grid_moves)
    metrics = path_metrics(path, valid=reason is None, optimal_cost=optimal_cost)
    return dataclasses.replace(metrics, invalid_reason=reason)
