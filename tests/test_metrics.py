"""Path metrics against hand-computed values, and the harness's verdict on invalid paths."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from antbench.maps.grid import SQRT2, GridMap, MotionModel
from antbench.maps.metrics import (
    TURN_OPERATORS,
    PathMetrics,
    heading_changes,
    measure,
    optimality_gap,
    turn_histogram,
    turn_operator,
)

NO_TURNS = {45: 0, 90: 0, 135: 0, 180: 0}


def open_map(rows: int = 6, cols: int = 6, **motion) -> GridMap:
    return GridMap(np.zeros((rows, cols), dtype=bool), name="open", motion=MotionModel(**motion))


def grid_measure(grid: GridMap, path, optimal_cost=None, grid_moves=True) -> PathMetrics:
    pts = np.asarray(path, dtype=float)
    start = tuple(int(v) for v in np.round(pts[0]))
    goal = tuple(int(v) for v in np.round(pts[-1]))
    return measure(grid, pts, start, goal, grid_moves=grid_moves, optimal_cost=optimal_cost)


# -- the operator table ----------------------------------------------------------------------------
def test_turn_operator_table_is_the_papers():
    assert TURN_OPERATORS == {0: 1.0, 45: 0.9, 90: 0.7, 135: 0.5, 180: 0.1}
    for angle, value in TURN_OPERATORS.items():
        assert turn_operator(angle) == value
        assert turn_operator(-angle) == value


def test_turn_operator_interpolates_linearly_between_entries():
    assert turn_operator(22.5) == pytest.approx(0.95)
    assert turn_operator(67.5) == pytest.approx(0.8)
    assert turn_operator(157.5) == pytest.approx(0.3)
    assert turn_operator(30.0) == pytest.approx(1.0 - 0.1 * 30 / 45)
    np.testing.assert_allclose(turn_operator(np.array([0.0, 90.0, -135.0])), [1.0, 0.7, 0.5])


def test_turn_operator_rejects_angles_beyond_a_reversal():
    with pytest.raises(ValueError, match="-180, 180"):
        turn_operator(200.0)


# -- heading changes -------------------------------------------------------------------------------
def test_heading_changes_are_signed_clockwise_positive():
    # east then south is a right (clockwise) turn with row 0 at the top
    np.testing.assert_allclose(heading_changes([(0, 0), (0, 1), (1, 1)]), [90.0])
    np.testing.assert_allclose(heading_changes([(1, 0), (1, 1), (0, 1)]), [-90.0])


def test_heading_change_of_a_reversal_is_plus_180_either_way():
    np.testing.assert_array_equal(heading_changes([(0, 0), (0, 1), (0, 0)]), [180.0])
    np.testing.assert_array_equal(heading_changes([(0, 1), (0, 0), (0, 1)]), [180.0])
    np.testing.assert_array_equal(heading_changes([(0, 0), (1, 0), (0, 0)]), [180.0])


def test_zero_length_segments_are_dropped_and_collinear_points_give_zero():
    path = [(0, 0), (0, 0), (0, 1), (0, 1), (0, 2), (1, 2), (2, 2), (2, 2)]
    np.testing.assert_allclose(heading_changes(path), [0.0, 90.0, 0.0])
    assert len(heading_changes([(3, 3)])) == 0
    assert len(heading_changes([(3, 3), (3, 3), (3, 3)])) == 0
    assert len(heading_changes([(0, 0), (2, 2)])) == 0


def test_float_noise_on_a_straight_line_is_no_turn():
    """docs/metrics.md promises that heading changes below 1e-6 degrees are snapped to 0: a
    collinear continuous path whose points carry rounding (here atan2 gives about 1e-14 degrees
    at four of its vertices) scores no turn; a real turn of 1e-4 degrees still counts (issue 25,
    case 17: removing the snap passed every test)."""
    t = np.array([0.0, 0.1, 0.35, 0.6, 1.0, 1.3, 1.7])
    path = np.column_stack([t * 7.3, t * 11.9])
    steps = np.diff(path, axis=0)
    a, b = steps[:-1], steps[1:]
    raw = np.degrees(np.arctan2(a[:, 1] * b[:, 0] - a[:, 0] * b[:, 1], np.sum(a * b, axis=1)))
    assert np.count_nonzero(raw) >= 3 and np.all(np.abs(raw) < 1e-9)  # the noise is there
    assert heading_changes(path).tolist() == [0.0] * 5
    m = measure(open_map(15, 25), path, (0, 0), (round(1.7 * 7.3), round(1.7 * 11.9)),
                grid_moves=False)  # fmt: skip
    assert (m.turns, m.total_turning_deg, m.weighted_turn_cost) == (0, 0.0, 0.0)
    bent = np.array([(0.0, 0.0), (0.0, 5.0), (math.sin(math.radians(1e-4)) * 5, 10.0)])
    assert np.count_nonzero(heading_changes(bent)) == 1


def test_histogram_rounds_to_the_nearest_45_ties_up():
    changes = np.array([10.0, -22.5, 44.0, 67.5, -100.0, 112.5, 135.0, 170.0, 180.0])
    assert turn_histogram(changes) == {45: 2, 90: 2, 135: 2, 180: 2}
    assert turn_histogram(np.zeros(0)) == NO_TURNS


# -- measured grid paths, by hand ------------------------------------------------------------------
def test_straight_path():
    m = grid_measure(open_map(), [(2, 0), (2, 1), (2, 2), (2, 3)], optimal_cost=3.0)
    assert m.valid and m.invalid_reason is None
    assert m.length == 3.0
    assert (m.turns, m.turn_histogram, m.total_turning_deg, m.weighted_turn_cost) == (
        0,
        NO_TURNS,
        0.0,
        0.0,
    )
    assert m.gap == 0.0


def test_l_shaped_path_has_one_right_angle():
    m = grid_measure(open_map(), [(0, 0), (0, 1), (0, 2), (1, 2), (2, 2)], optimal_cost=2 * SQRT2)
    assert m.valid
    assert m.length == 4.0
    assert m.turns == 1
    assert m.turn_histogram == {45: 0, 90: 1, 135: 0, 180: 0}
    assert m.total_turning_deg == pytest.approx(90.0)
    assert m.weighted_turn_cost == pytest.approx(0.3)
    assert m.gap == pytest.approx(4.0 / (2 * SQRT2) - 1.0)


def test_mixed_turns_add_up():
    # SE then east (-45), east then SW (135), SW then north (135), north then east (90)
    path = [(0, 0), (1, 1), (1, 2), (2, 1), (1, 1), (1, 2)]
    m = grid_measure(open_map(), path, grid_moves=True)
    changes = heading_changes(path)
    np.testing.assert_allclose(changes, [-45.0, 135.0, 135.0, 90.0])
    assert m.length == pytest.approx(3 * 1.0 + 2 * SQRT2)
    assert m.turns == 4
    assert m.turn_histogram == {45: 1, 90: 1, 135: 2, 180: 0}
    assert m.total_turning_deg == pytest.approx(405.0)
    assert m.weighted_turn_cost == pytest.approx(0.1 + 0.3 + 0.5 + 0.5)


def test_reversal_counts_as_180_and_a_detour_back_to_the_start_has_infinite_gap():
    m = grid_measure(open_map(), [(0, 0), (0, 1), (0, 0)], optimal_cost=0.0)
    assert m.valid
    assert m.turn_histogram == {45: 0, 90: 0, 135: 0, 180: 1}
    assert m.weighted_turn_cost == pytest.approx(0.9)
    assert m.gap == math.inf
    assert m.to_dict()["gap"] is None


def test_one_point_path_for_start_equal_goal():
    m = measure(open_map(), np.array([[3.0, 4.0]]), (3, 4), (3, 4), grid_moves=True, optimal_cost=0)
    assert m.valid
    assert (m.length, m.turns, m.gap) == (0.0, 0, 0.0)


def test_repeated_points_do_not_change_length_or_turns():
    plain = grid_measure(open_map(), [(0, 0), (0, 1), (1, 1)])
    stutter = grid_measure(open_map(), [(0, 0), (0, 0), (0, 1), (0, 1), (1, 1)], grid_moves=False)
    assert stutter.valid
    assert (stutter.length, stutter.turns, stutter.weighted_turn_cost) == (
        plain.length,
        plain.turns,
        plain.weighted_turn_cost,
    )


def test_length_equals_gridmap_path_cost_on_random_walks():
    rng = np.random.default_rng(7)
    grid = GridMap(rng.random((30, 30)) < 0.25, motion=MotionModel(8, False))
    checked = 0
    for _ in range(40):
        free = np.argwhere(~grid.blocked)
        cell = tuple(int(v) for v in free[rng.integers(len(free))])
        walk = [cell]
        for _ in range(60):
            moves = grid.neighbours(walk[-1])
            if not moves:
                break
            walk.append(moves[rng.integers(len(moves))][0])
        m = grid_measure(grid, walk)
        assert m.valid, m.invalid_reason
        assert m.length == pytest.approx(grid.path_cost(walk), rel=1e-12, abs=1e-12)
        checked += len(walk) > 1
    assert checked > 30


# -- continuous paths ------------------------------------------------------------------------------
def test_continuous_segments_use_exact_angles():
    grid = open_map(20, 30)
    path = [(0.0, 0.0), (0.0, 10.0), (1.0, 20.0)]
    m = measure(grid, path, (0, 0), (1, 20), grid_moves=False, optimal_cost=None)
    angle = math.degrees(math.atan2(1.0, 10.0))
    assert m.valid
    assert m.length == pytest.approx(10.0 + math.hypot(1.0, 10.0))
    assert m.turns == 1  # the heading changes ...
    assert m.turn_histogram == NO_TURNS  # ... by less than 22.5 degrees
    assert m.total_turning_deg == pytest.approx(angle)
    assert m.weighted_turn_cost == pytest.approx(0.1 * angle / 45.0)
    assert m.gap is None


def test_continuous_thirty_degree_turn_rounds_into_the_45_bin():
    grid = open_map(20, 30)
    end = (5 * math.sin(math.radians(30)), 2 + 5 * math.cos(math.radians(30)))
    path = np.array([(0.0, 0.0), (0.0, 2.0), end])
    m = measure(grid, path, (0, 0), (0, 0), grid_moves=False)
    assert not m.valid and "ends at" in m.invalid_reason  # the end is no cell centre ...
    assert m.turns == 1  # ... yet the path is still measured
    assert m.turn_histogram == {45: 1, 90: 0, 135: 0, 180: 0}
    assert m.weighted_turn_cost == pytest.approx(0.1 * 30 / 45)
    assert m.length == pytest.approx(7.0)


def test_any_angle_segment_is_valid_for_a_continuous_planner_but_not_for_a_grid_one():
    grid = open_map(10, 10)
    path = [(0, 0), (3, 7), (9, 9)]
    assert measure(grid, path, (0, 0), (9, 9), grid_moves=False).valid
    m = measure(grid, path, (0, 0), (9, 9), grid_moves=True)
    assert not m.valid and "legal move" in m.invalid_reason
    assert m.length == pytest.approx(math.hypot(3, 7) + math.hypot(6, 2))


# -- invalid paths ---------------------------------------------------------------------------------
def walled_map(**motion) -> GridMap:
    blocked = np.zeros((5, 5), dtype=bool)
    blocked[:4, 2] = True  # a wall in column 2 with a gap at the bottom row
    return GridMap(blocked, name="walled", motion=MotionModel(**motion))


def test_path_through_a_wall_is_invalid_but_measured():
    grid = walled_map()
    m = grid_measure(grid, [(1, 0), (1, 1), (1, 2), (1, 3), (1, 4)], optimal_cost=8.0)
    assert not m.valid
    assert "blocked" in m.invalid_reason
    assert m.length == 4.0 and m.turns == 0
    assert m.gap is None
    detour = [(1, 1), (2, 1), (3, 1), (4, 1), (4, 2), (4, 3), (3, 3), (2, 3), (1, 3)]
    around = grid_measure(grid, detour)
    assert around.valid, around.invalid_reason


def test_straight_continuous_segment_through_a_wall_is_invalid():
    m = measure(walled_map(), [(1, 0), (1, 4)], (1, 0), (1, 4), grid_moves=False)
    assert not m.valid and "blocked" in m.invalid_reason
    assert m.length == 4.0


def squeeze_map(corner_cutting: bool) -> GridMap:
    blocked = np.zeros((3, 3), dtype=bool)
    blocked[0, 1] = blocked[1, 0] = True  # (0,0) -> (1,1) must squeeze between two blocked cells
    return GridMap(blocked, name="squeeze", motion=MotionModel(8, corner_cutting))


@pytest.mark.parametrize("grid_moves", [True, False])
def test_diagonal_squeeze_is_invalid_without_corner_cutting(grid_moves):
    path = [(0, 0), (1, 1), (2, 2)]
    strict = measure(squeeze_map(False), path, (0, 0), (2, 2), grid_moves=grid_moves)
    assert not strict.valid
    assert "blocked" in strict.invalid_reason or "legal move" in strict.invalid_reason
    cutting = measure(squeeze_map(True), path, (0, 0), (2, 2), grid_moves=grid_moves)
    assert cutting.valid, cutting.invalid_reason
    assert strict.length == cutting.length == pytest.approx(2 * SQRT2)


def test_diagonal_past_one_blocked_corner_needs_corner_cutting():
    blocked = np.zeros((3, 3), dtype=bool)
    blocked[0, 1] = True
    path = [(0, 0), (1, 1)]
    for cut, expected in ((False, False), (True, True)):
        grid = GridMap(blocked, motion=MotionModel(8, cut))
        assert measure(grid, path, (0, 0), (1, 1), grid_moves=True).valid is expected


def test_wrong_start_or_goal_is_invalid():
    grid = open_map()
    path = [(0, 1), (0, 2), (0, 3)]
    wrong_start = measure(grid, path, (0, 0), (0, 3), grid_moves=True, optimal_cost=3.0)
    assert not wrong_start.valid and "start" in wrong_start.invalid_reason
    assert wrong_start.gap is None and wrong_start.length == 2.0
    wrong_goal = measure(grid, path, (0, 1), (0, 4), grid_moves=True, optimal_cost=3.0)
    assert not wrong_goal.valid and "goal" in wrong_goal.invalid_reason


def test_a_grid_path_may_not_skip_cells_or_use_diagonals_on_a_4_connected_map():
    skip = grid_measure(open_map(), [(0, 0), (0, 2)])
    assert not skip.valid and "legal move" in skip.invalid_reason
    four = grid_measure(open_map(connectivity=4), [(0, 0), (1, 1)])
    assert not four.valid and "legal move" in four.invalid_reason


def test_empty_and_malformed_paths_are_invalid_without_raising():
    grid = open_map()
    empty = measure(grid, np.zeros((0, 2)), (0, 0), (1, 1), grid_moves=True)
    assert not empty.valid and empty.length == 0.0 and empty.turns == 0
    flat = measure(grid, np.array([0.0, 1.0, 2.0]), (0, 0), (1, 1), grid_moves=True)
    assert not flat.valid and math.isnan(flat.length)
    assert flat.to_dict()["length"] is None
    nan = measure(grid, [(0.0, 0.0), (np.nan, 1.0)], (0, 0), (1, 1), grid_moves=False)
    assert not nan.valid and "non-finite" in nan.invalid_reason


# -- gap and serialisation -------------------------------------------------------------------------
def test_gap_rules():
    assert optimality_gap(5.0, 4.0) == pytest.approx(0.25)
    assert optimality_gap(4.0, 4.0) == 0.0
    assert optimality_gap(0.0, 0.0) == 0.0
    assert optimality_gap(1.0, 0.0) == math.inf
    assert optimality_gap(3.0, None) is None
    # a continuous path may beat the grid optimum: the gap is then negative
    assert optimality_gap(9.0, 10.0) == pytest.approx(-0.1)


def test_to_dict_is_strict_json_with_string_histogram_keys():
    m = grid_measure(open_map(), [(0, 0), (0, 1), (1, 2)], optimal_cost=1 + SQRT2)
    data = m.to_dict()
    text = json.dumps(data, allow_nan=False)
    assert json.loads(text) == data
    assert set(data) == {
        "valid",
        "invalid_reason",
        "length",
        "turns",
        "turn_histogram",
        "total_turning_deg",
        "weighted_turn_cost",
        "gap",
        "turning_per_length_mean",
        "turning_per_length_max",
        "cusps",
    }
    assert data["turn_histogram"] == {"45": 1, "90": 0, "135": 0, "180": 0}
    assert data["gap"] == pytest.approx(0.0, abs=1e-12)


def test_metrics_are_frozen():
    m = grid_measure(open_map(), [(0, 0), (0, 1)])
    with pytest.raises(AttributeError):
        m.length = 0.0  # type: ignore[misc]
