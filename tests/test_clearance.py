"""Clearance against hand-computed values and a brute force over every blocked square, and the
smoothness and cusp metrics as the harness's judge records them."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from clearance_oracles import along, brute_force, segment_square_distance

from antbench.benchmarks.judge import judge
from antbench.maps.clearance import BORDER_IS_OBSTACLE, path_clearance
from antbench.maps.grid import GridMap, MotionModel
from antbench.maps.metrics import path_metrics

NEW = ("clearance_min", "clearance_mean", "turning_per_length_mean", "turning_per_length_max",
       "cusps")  # fmt: skip


def blocked_of(rows: list[str]) -> np.ndarray:
    return np.array([[ch == "#" for ch in row] for row in rows])


# -- hand-computed values --------------------------------------------------------------------------
def test_a_straight_path_along_a_one_cell_corridor_keeps_half_a_cell():
    blocked = blocked_of(["###", "...", "###"])
    got = path_clearance(blocked, [(1, 0), (1, 1), (1, 2)])
    assert got.minimum == 0.5 and got.mean == pytest.approx(0.5, abs=1e-15)


def test_parallel_to_a_wall_and_past_one_blocked_cell():
    wall = path_clearance(blocked_of(["###", "...", "..."]), [(2, 0), (2, 1), (2, 2)])
    assert wall.minimum == 1.5 and wall.mean == pytest.approx(1.5, abs=1e-15)
    # one blocked cell (0, 0): d = 3/2 for c <= 1/2, sqrt(9/4 + (c - 1/2)^2) beyond
    one = path_clearance(blocked_of(["#..", "...", "..."]), [(2, 0), (2, 1), (2, 2)])
    assert one.minimum == 1.5
    assert one.mean == pytest.approx((0.75 + along(1.5, 1.5)) / 2, abs=1e-12)
    assert one.mean == pytest.approx(1.666267771533, abs=1e-12)


def test_an_l_turn_is_the_sum_of_its_legs():
    got = path_clearance(blocked_of(["...", "...", "#.."]), [(0, 0), (0, 2), (2, 2)])
    assert got.minimum == 1.5
    assert got.mean == pytest.approx((0.75 + along(1.5, 1.5)) / 2, abs=1e-12)


def test_corner_cutting_touches_the_corner_and_without_it_the_path_goes_round():
    blocked = blocked_of(["...", "#..", "..."])
    diagonal = [(0, 0), (1, 1), (2, 2)]
    cut = GridMap(blocked, motion=MotionModel(8, corner_cutting=True))
    verdict = judge(cut, (0, 0), (2, 2), optimal_cost=None, path=diagonal, solved=True,
                    continuous=False)  # fmt: skip
    assert verdict.valid
    assert verdict.metrics["clearance_min"] == 0.0  # the corner (0.5, 0.5) of cell (1, 0)
    # along the diagonal, d = the distance to that corner until the point passes it; the second
    # leg, (1,1)->(2,2), is the first's mirror image about the corner's row
    assert verdict.metrics["clearance_mean"] == pytest.approx(0.6324821067610686, abs=1e-12)
    assert verdict.metrics["clearance_mean"] == pytest.approx(
        brute_force(blocked, np.array(diagonal, float))[1], abs=1e-11
    )
    no_cut = GridMap(blocked, motion=MotionModel(8, corner_cutting=False))
    refused = judge(no_cut, (0, 0), (2, 2), optimal_cost=None, path=diagonal, solved=True,
                    continuous=False)  # fmt: skip
    assert refused.valid is False and not set(NEW) & set(refused.metrics)
    around = judge(no_cut, (0, 0), (2, 2), optimal_cost=None,
                   path=[(0, 0), (0, 1), (1, 1), (2, 2)], solved=True,
                   continuous=False)  # fmt: skip
    assert around.valid and around.metrics["clearance_min"] == 0.5


def test_a_four_connected_path_by_hand():
    blocked = blocked_of(["...", "#..", "..."])  # the square [0.5, 1.5] x [-0.5, 0.5]
    grid = GridMap(blocked, motion=MotionModel(4))
    path = [(0, 0), (0, 1), (1, 1), (2, 1), (2, 2)]
    verdict = judge(grid, (0, 0), (2, 2), optimal_cost=4.0, path=path, solved=True,
                    continuous=False)  # fmt: skip
    # each of the first three legs: half a cell at 0.5 and half along sqrt(1/4 + u^2), u to 1/2;
    # the last: sqrt(1/4 + u^2) for u from 1/2 to 3/2
    leg = 0.25 + along(0.5, 0.5)
    last = along(0.5, 1.5) - along(0.5, 0.5)
    assert verdict.metrics["clearance_min"] == 0.5
    assert verdict.metrics["clearance_mean"] == pytest.approx((3 * leg + last) / 4, abs=1e-12)


def test_a_one_point_path_has_its_points_distance_and_an_open_map_none():
    got = path_clearance(blocked_of(["#..", "...", "..."]), [(2, 2)])
    assert got.minimum == got.mean == pytest.approx(math.hypot(1.5, 1.5))
    assert path_clearance(np.zeros((3, 3), bool), [(0, 0), (2, 2)]) is None
    grid = GridMap(np.zeros((3, 3), bool))
    verdict = judge(grid, (0, 0), (0, 2), optimal_cost=2.0, path=[(0, 0), (0, 1), (0, 2)],
                    solved=True, continuous=False)  # fmt: skip
    assert "clearance_min" not in verdict.metrics and "clearance_mean" not in verdict.metrics
    assert verdict.metrics["cusps"] == 0 and verdict.metrics["turning_per_length_max"] == 0.0


def test_far_from_the_one_blocked_cell_of_a_large_map():
    blocked = np.zeros((512, 512), bool)
    blocked[0, 0] = True
    got = path_clearance(blocked, [(511, 0), (511, 511)])
    h = 510.5
    assert got.minimum == h
    assert got.mean == pytest.approx((0.5 * h + along(h, 510.5)) / 511, rel=1e-13)


def test_the_border_is_no_obstacle_unless_asked_and_then_a_wall_of_blocked_cells():
    assert BORDER_IS_OBSTACLE is False
    rng = np.random.default_rng(5)
    for _ in range(20):
        rows, cols = rng.integers(2, 9, size=2)
        blocked = rng.random((rows, cols)) < 0.2
        path = np.column_stack([rng.uniform(-0.5, rows - 0.5, 3), rng.uniform(-0.5, cols - 0.5, 3)])
        walled = np.pad(blocked, 1, constant_values=True)
        got = path_clearance(blocked, path, border_is_obstacle=True)
        want = path_clearance(walled, path + 1.0)
        assert got.minimum == pytest.approx(want.minimum, abs=1e-12)
        assert got.mean == pytest.approx(want.mean, abs=1e-12)
    corridor = path_clearance(np.zeros((3, 5), bool), [(1, 0), (1, 4)], border_is_obstacle=True)
    # d(c) = min(3/2, c + 1/2, 9/2 - c) along row 1: (1 + 3 + 1) / 4
    assert corridor.minimum == 0.5 and corridor.mean == pytest.approx(1.25, abs=1e-12)


# -- properties ------------------------------------------------------------------------------------
def dense_case(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """A small map of any density and a grid or any-angle path of 1-4 points, through blocked
    cells too (a point inside one has distance 0)."""
    rows, cols = rng.integers(2, 12, size=2)
    blocked = rng.random((rows, cols)) < rng.uniform(0.05, 0.5)
    blocked[rng.integers(rows), rng.integers(cols)] = True
    k = int(rng.integers(1, 5))
    if rng.random() < 0.5:
        return blocked, np.column_stack([rng.uniform(-0.5, rows - 0.5, k),
                                         rng.uniform(-0.5, cols - 0.5, k)])  # fmt: skip
    return blocked, np.column_stack([rng.integers(0, rows, k), rng.integers(0, cols, k)]) * 1.0


def sparse_case(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Few blocked cells on a map up to 40 a side: the candidate bound and pruning reach far."""
    rows, cols = rng.integers(10, 40, size=2)
    blocked = rng.random((rows, cols)) < rng.choice([0.003, 0.01, 0.03])
    blocked[rng.integers(rows), rng.integers(cols)] = True
    return blocked, np.column_stack([rng.uniform(-0.5, rows - 0.5, 3),
                                     rng.uniform(-0.5, cols - 0.5, 3)])  # fmt: skip


def far_case(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Two or three blocked cells on a 50x50 map: most path cells are farther from them than the
    scan reaches, so their rows come from the index of blocked runs."""
    blocked = np.zeros((50, 50), dtype=bool)
    blocked[tuple(rng.integers(0, 50, size=(2, int(rng.integers(2, 4)))))] = True
    return blocked, rng.uniform(-0.5, 49.5, size=(2, 2))


@pytest.mark.parametrize(("case", "seed", "count"),
                         [(dense_case, 0, 8), (dense_case, 1, 8), (dense_case, 2, 8),
                          (sparse_case, 9, 6), (far_case, 4, 3)])  # fmt: skip
def test_equals_a_brute_force_over_every_blocked_square(case, seed, count):
    """Least and mean as the brute force, which prunes nothing and integrates numerically."""
    rng = np.random.default_rng(seed)
    for _ in range(count):
        blocked, path = case(rng)
        got = path_clearance(blocked, path)
        least, mean = brute_force(blocked, path)
        assert got.minimum == pytest.approx(least, abs=1e-12)
        assert got.mean == pytest.approx(mean, abs=1e-11)


def test_the_least_clearance_never_exceeds_the_distance_to_any_blocked_cell():
    rng = np.random.default_rng(11)
    for _ in range(30):
        rows, cols = rng.integers(3, 15, size=2)
        blocked = rng.random((rows, cols)) < 0.3
        if not blocked.any():
            continue
        path = np.column_stack([rng.uniform(-0.5, rows - 0.5, 4), rng.uniform(-0.5, cols - 0.5, 4)])
        got = path_clearance(blocked, path)
        distances = [
            segment_square_distance(a, b, cell)
            for a, b in itertools.pairwise(path)
            for cell in np.argwhere(blocked).astype(float)
        ]
        assert all(got.minimum <= d + 1e-12 for d in distances)
        assert got.minimum == pytest.approx(min(distances), abs=1e-12)
        assert got.minimum <= got.mean + 1e-12


def test_a_path_through_a_blocked_cell_is_not_valid_so_not_measured():
    blocked = blocked_of(["...", ".#.", "..."])
    grid = GridMap(blocked)
    verdict = judge(grid, (1, 0), (1, 2), optimal_cost=None, path=[(1, 0), (1, 1), (1, 2)],
                    solved=True, continuous=False)  # fmt: skip
    assert verdict.valid is False and not set(NEW) & set(verdict.metrics)


# -- smoothness and cusps as the judge records them ------------------------------------------------
def test_zig_zag_and_u_turn_by_hand():
    grid = GridMap(np.zeros((3, 3), bool))
    zig = judge(grid, (0, 0), (2, 2), optimal_cost=None,
                path=[(0, 0), (0, 1), (1, 1), (1, 2), (2, 2)], solved=True,
                continuous=False)  # fmt: skip
    assert zig.metrics["turning_per_length_mean"] == pytest.approx(3 * math.pi / 2 / 4)
    assert zig.metrics["turning_per_length_max"] == pytest.approx(math.pi / 2)
    assert zig.metrics["cusps"] == 0
    sharp = judge(grid, (0, 0), (1, 0), optimal_cost=None, path=[(0, 0), (0, 1), (1, 0)],
                  solved=True, continuous=False)  # fmt: skip
    assert sharp.metrics["turning_per_length_mean"] == pytest.approx(0.75 * math.pi / (1 + 2**0.5))
    assert sharp.metrics["turning_per_length_max"] == pytest.approx(1.5 * math.pi / (1 + 2**0.5))
    assert sharp.metrics["cusps"] == 1
    u_turn = judge(grid, (0, 0), (0, 0), optimal_cost=None, path=[(0, 0), (0, 1), (0, 0)],
                   solved=True, continuous=False)  # fmt: skip
    assert u_turn.metrics["turning_per_length_mean"] == pytest.approx(math.pi / 2)
    assert u_turn.metrics["turning_per_length_max"] == pytest.approx(math.pi)
    assert u_turn.metrics["cusps"] == 1


def test_runs_are_merged_and_a_one_point_path_has_no_turning_rate():
    # the L of four unit steps: one 90 degree turn joining runs of 2 and 2
    corner = path_metrics([(0, 0), (0, 1), (0, 2), (1, 2), (2, 2)], valid=True)
    assert corner.turning_per_length_mean == pytest.approx(math.pi / 8)
    assert corner.turning_per_length_max == pytest.approx(math.pi / 4)
    repeated = path_metrics([(0, 0), (0, 0), (0, 1), (0, 2), (0, 2), (1, 2), (2, 2)], valid=True)
    assert repeated.turning_per_length_max == pytest.approx(math.pi / 4)
    alone = path_metrics([(1, 1)], valid=True)
    assert alone.turning_per_length_mean is None and alone.turning_per_length_max is None


def test_on_grid_paths_cusps_are_the_135_and_180_degree_turns():
    rng = np.random.default_rng(2)
    moves = np.array([(0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1), (-1, 0), (-1, 1)])
    for _ in range(50):
        path = np.cumsum(np.vstack([(0, 0), moves[rng.integers(0, 8, 12)]]), axis=0)
        m = path_metrics(path, valid=True)
        assert m.cusps == m.turn_histogram[135] + m.turn_histogram[180]
        assert m.turning_per_length_mean == pytest.approx(
            math.radians(m.total_turning_deg) / m.length
        )
