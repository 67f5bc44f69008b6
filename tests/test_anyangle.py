"""The any-angle optimum (antbench.maps.anyangle) against independent computations.

Exact where the start sees the goal, never longer than the grid optimum, equal to a brute-force
shortest path over every lattice corner point (tests/anyangle_oracles.py) on random maps and the
small and mid-size presets, equal to a plain visibility-graph search on the 256x256 presets and
the MovingAI maps, and, without corner cutting, an infimum that valid paths come within 1e-5 of.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from anyangle_oracles import brute_force, plain_search, pushed_off

from antbench.maps import presets
from antbench.maps.anyangle import anyangle_optimum
from antbench.maps.geometry import blocked_u8, segment_clear
from antbench.maps.grid import GridMap, MotionModel
from antbench.maps.metrics import path_length
from antbench.maps.shortest import optimal_cost
from antbench.maps.validation import invalid_reason

RULES = [MotionModel(8, False), MotionModel(8, True)]
RULE_IDS = ["no-cut", "cut"]


def optimum(grid: GridMap, start, goal, **kwargs):
    return anyangle_optimum(
        grid, start, goal, grid_optimum=optimal_cost(grid, start, goal), **kwargs
    )


def assert_optimal_path(grid: GridMap, start, goal, result) -> None:
    """The returned path has the returned length and is valid (with corner cutting), or is valid
    once pushed 1e-7 off the corners it touches, and then longer by about that much (without)."""
    assert math.isclose(path_length(result.path), result.cost, rel_tol=0, abs_tol=1e-9)
    if grid.motion.corner_cutting:
        assert invalid_reason(grid, result.path, start, goal, grid_moves=False) is None
    else:
        near = pushed_off(grid, result.path, eps=1e-7)
        assert invalid_reason(grid, near, start, goal, grid_moves=False) is None
        assert -1e-9 < path_length(near) - result.cost < 3e-7 * len(near)


def random_queries(count: int, seed: int):
    """Random maps of 6-25 cells a side at densities 0.05-0.5, with a random free start and goal,
    under every motion model (4- and 8-connected, with and without corner cutting)."""
    rng = np.random.default_rng(seed)
    for k in range(count):
        height, width = rng.integers(6, 26, 2)
        blocked = rng.random((height, width)) < rng.uniform(0.05, 0.5)
        free = np.argwhere(~blocked)
        if len(free) < 2:
            continue
        start, goal = (tuple(int(v) for v in free[i]) for i in rng.choice(len(free), 2, False))
        motion = MotionModel(4 if k % 5 == 0 else 8, bool(k % 2))
        yield GridMap(blocked, name=f"random{k}", motion=motion), start, goal


def test_random_maps_match_the_brute_force() -> None:
    mismatches, solved = [], 0
    for grid, start, goal in random_queries(160, seed=1):
        result = optimum(grid, start, goal)
        expected, path = brute_force(grid, start, goal)
        if expected is None or result.cost is None:
            if (expected is None) != (result.cost is None) or result.note != "unreachable":
                mismatches.append((grid.name, result.cost, result.note, expected))
            continue
        solved += 1
        assert invalid_reason(grid, path, start, goal, grid_moves=False) is None  # the oracle's
        if grid.motion.corner_cutting:
            ok = abs(result.cost - expected) < 1e-9
        else:  # the oracle's path is valid, so it is a little longer than the infimum
            ok = -1e-9 < expected - result.cost < 1e-4
        if not ok:
            mismatches.append((grid.name, result.cost, expected))
        assert_optimal_path(grid, start, goal, result)
    assert mismatches == []
    assert solved > 100


SMALL_PRESETS = [
    "paper-style-20a",
    "paper-style-20b",
    "trap-20",
    "random-50",
    "trap-50",
    "maze-100",
]


@pytest.mark.parametrize("motion", RULES, ids=RULE_IDS)
@pytest.mark.parametrize("name", SMALL_PRESETS)
def test_presets_match_the_brute_force(name: str, motion: MotionModel) -> None:
    loaded = presets.load(name)
    grid, start, goal = loaded.map.with_motion(motion), loaded.default_start, loaded.default_goal
    result = optimum(grid, start, goal)
    expected, _ = brute_force(grid, start, goal)
    if motion.corner_cutting:
        assert result.cost == pytest.approx(expected, rel=0, abs=1e-9)
    else:
        assert -1e-9 < expected - result.cost < 1e-4
    assert_optimal_path(grid, start, goal, result)


LARGE_PRESETS = ["random-100", "rooms-100", "trap-100", "random-256", "maze-256"]


@pytest.mark.parametrize("motion", RULES, ids=RULE_IDS)
@pytest.mark.parametrize("name", LARGE_PRESETS)
def test_large_presets_match_a_plain_visibility_search(name: str, motion: MotionModel) -> None:
    loaded = presets.load(name)
    grid, start, goal = loaded.map.with_motion(motion), loaded.default_start, loaded.default_goal
    grid_cost = optimal_cost(grid, start, goal)
    result = anyangle_optimum(grid, start, goal, grid_optimum=grid_cost)
    assert result.cost == pytest.approx(plain_search(grid, start, goal, grid_cost), abs=1e-9)
    assert result.cost <= grid_cost * (1 + 1e-12)
    assert_optimal_path(grid, start, goal, result)


def test_movingai_maps_match_a_plain_visibility_search(shared) -> None:
    from antbench.maps.loading import load

    for name, picks in (("arena2.map", (100, 400, 800, 909)), ("maze512-1-0.map", (10, 200, 400))):
        loaded = load(shared / "maps" / "movingai" / name)
        scenarios = list(loaded.scenarios)
        for motion in RULES:
            grid = loaded.map.with_motion(motion)
            for index in picks:
                scen = scenarios[index]
                start, goal = tuple(scen.start), tuple(scen.goal)
                grid_cost = optimal_cost(grid, start, goal)
                result = anyangle_optimum(grid, start, goal, grid_optimum=grid_cost)
                plain = plain_search(grid, start, goal, grid_cost)
                assert result.cost == pytest.approx(plain, abs=1e-9), (name, index, motion)
                assert result.cost <= scen.optimal_cost + 1e-6  # the .scen's grid optimum
                assert_optimal_path(grid, start, goal, result)


@pytest.mark.parametrize("motion", [*RULES, MotionModel(4, False), MotionModel(4, True)])
def test_never_longer_than_the_grid_optimum_nor_shorter_than_the_straight_line(motion) -> None:
    for name in presets.names():
        loaded = presets.load(name)
        grid, start, goal = (
            loaded.map.with_motion(motion),
            loaded.default_start,
            loaded.default_goal,
        )
        grid_cost = optimal_cost(grid, start, goal)
        result = anyangle_optimum(grid, start, goal, grid_optimum=grid_cost)
        assert result.cost <= grid_cost * (1 + 1e-12), name
        assert result.cost >= math.dist(start, goal), name


def test_the_straight_line_where_start_and_goal_see_each_other() -> None:
    """Exactly the straight line's length wherever the segment is valid; longer where it is not
    clear even in the limit (it passes through a blocked cell)."""
    rng = np.random.default_rng(5)
    seen = hidden = 0
    for k in range(300):
        blocked = rng.random((12, 15)) < 0.2
        free = np.argwhere(~blocked)
        start, goal = (tuple(int(v) for v in free[i]) for i in rng.choice(len(free), 2, False))
        motion = RULES[k % 2]
        grid = GridMap(blocked, motion=motion)
        result = optimum(grid, start, goal)
        u8 = blocked_u8(blocked)
        straight = math.hypot(goal[0] - start[0], goal[1] - start[1])
        if segment_clear(u8, *map(float, start), *map(float, goal), not motion.corner_cutting):
            assert result.cost == straight
            seen += 1
        elif not segment_clear(u8, *map(float, start), *map(float, goal), False):
            assert result.cost is None or result.cost > straight
            hidden += 1
    assert seen > 30 and hidden > 30


def test_without_corner_cutting_a_single_corner_costs_nothing_a_pinch_everything() -> None:
    """Past one blocked corner valid paths get as close to the straight line as one likes, so the
    infimum is the straight line (the grid, which needs both side cells free, goes around); two
    blocked cells touching diagonally close the way, unless corners may be cut."""
    one = GridMap(np.array([[0, 1], [0, 0]], dtype=bool), motion=MotionModel(8, False))
    result = optimum(one, (0, 0), (1, 1))
    assert result.cost == math.sqrt(2)
    assert optimal_cost(one, (0, 0), (1, 1)) == 2.0
    pinch = np.array([[0, 1], [1, 0]], dtype=bool)
    closed = optimum(GridMap(pinch, motion=MotionModel(8, False)), (0, 0), (1, 1))
    assert closed.cost is None and closed.note == "unreachable"
    assert optimum(GridMap(pinch, motion=MotionModel(8, True)), (0, 0), (1, 1)).cost == math.sqrt(2)


def test_a_pinch_connects_the_plane_where_a_4_connected_grid_does_not() -> None:
    blocked = np.array([[0, 0, 1], [0, 1, 0], [1, 0, 0]], dtype=bool)
    grid = GridMap(blocked, motion=MotionModel(4, True))
    assert optimal_cost(grid, (0, 0), (2, 2)) is None
    result = optimum(grid, (0, 0), (2, 2))
    assert result.cost == pytest.approx(brute_force(grid, (0, 0), (2, 2))[0], abs=1e-12)
    assert optimum(grid.with_motion(MotionModel(4, False)), (0, 0), (2, 2)).cost is None


def test_a_search_past_its_limit_gives_no_number_and_says_why() -> None:
    loaded = presets.load("random-100")
    result = optimum(loaded.map, loaded.default_start, loaded.default_goal, work_limit=1000)
    assert result.cost is None and result.path is None
    assert "limit of 1,000 steps" in result.note
