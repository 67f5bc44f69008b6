"""The networkx A* planner: optimal on every motion model, complete, within budget, cached graph."""

from __future__ import annotations

import math
import os
import pickle
from pathlib import Path

import networkx as nx
import numpy as np
import pytest

from antbench.maps.grid import SQRT2, GridMap, MotionModel
from antbench.maps.metrics import measure
from antbench.maps.shortest import distances_from, optimal_cost
from antbench.planners.api import Budget, Problem, Status
from antbench.planners.astar import (
    GRAPH_CACHE_SIZE,
    AStar,
    build_graph,
    cached_graph,
    clear_graph_cache,
    graph_cache_keys,
    grid_heuristic,
)
from antbench.planners.errors import InvalidParameterError

MOTIONS = [MotionModel(4, False), MotionModel(8, False), MotionModel(8, True)]
MOTION_IDS = ["4-conn", "8-conn", "8-conn-cutting"]


def random_map(seed: int, shape=(24, 31), density=0.3, motion=None) -> GridMap:
    rng = np.random.default_rng(seed)
    return GridMap(rng.random(shape) < density, name=f"random-{seed}", motion=motion)


def free_pair(grid: GridMap, rng: np.random.Generator) -> tuple[tuple[int, int], tuple[int, int]]:
    free = np.argwhere(~grid.blocked)
    a, b = free[rng.choice(len(free), 2, replace=False)]
    return (int(a[0]), int(a[1])), (int(b[0]), int(b[1]))


@pytest.fixture(autouse=True)
def fresh_cache():
    clear_graph_cache()
    yield
    clear_graph_cache()


# -- optimality and completeness ----------------------------------------------------------------
@pytest.mark.parametrize("motion", MOTIONS, ids=MOTION_IDS)
def test_cost_equals_the_exact_optimum_on_random_maps(motion):
    rng = np.random.default_rng(11)
    solved = infeasible = 0
    for seed in range(12):
        grid = random_map(seed, density=0.25 + 0.01 * seed, motion=motion)
        for _ in range(4):
            start, goal = free_pair(grid, rng)
            result = AStar().solve(Problem(grid, start, goal), Budget(), seed=0)
            best = optimal_cost(grid, start, goal)
            if best is None:
                assert result.status is Status.INFEASIBLE, result.message
                assert len(result.path) == 0
                infeasible += 1
                continue
            assert result.status is Status.SOLVED, result.message
            metrics = measure(grid, result.path, start, goal, grid_moves=True, optimal_cost=best)
            assert metrics.valid, metrics.invalid_reason
            assert metrics.length == pytest.approx(best, abs=1e-9)
            assert result.trace.best_cost[-1] == pytest.approx(best, abs=1e-9)
            solved += 1
    assert solved >= 30


def test_walled_goal_is_infeasible_after_closing_the_start_component():
    blocked = np.zeros((12, 12), dtype=bool)
    blocked[6:9, 6:9] = True
    blocked[7, 7] = False  # the goal, walled in on all eight sides
    grid = GridMap(blocked, name="walled")
    result = AStar().solve(Problem(grid, (0, 0), (7, 7)), Budget(), seed=0)
    assert result.status is Status.INFEASIBLE
    assert len(result.path) == 0
    reachable = int(np.isfinite(distances_from(grid, (0, 0))).sum())
    # every reachable cell was expanded; float ties (1 + r2 + r2 vs r2 + r2 + 1) re-expand a few
    expanded = result.stats["expansions"] - result.stats["reexpansions"]
    assert expanded == reachable
    assert 0 <= result.stats["reexpansions"] < reachable // 4
    assert result.trace.best_cost.tolist() == [math.inf]


def test_goal_behind_a_diagonal_gap_needs_corner_cutting():
    blocked = np.ones((5, 5), dtype=bool)
    blocked[:2, :2] = False  # top-left room
    blocked[2:, 2:] = False  # bottom-right room, touching the first only at a corner
    strict = GridMap(blocked, motion=MotionModel(8, False))
    result = AStar().solve(Problem(strict, (0, 0), (4, 4)), Budget(), seed=0)
    assert result.status is Status.INFEASIBLE
    cutting = strict.with_motion(MotionModel(8, True))
    result = AStar().solve(Problem(cutting, (0, 0), (4, 4)), Budget(), seed=0)
    assert result.status is Status.SOLVED
    assert result.trace.best_cost[-1] == pytest.approx(4 * SQRT2)


def test_start_equal_to_goal_gives_a_one_point_path():
    grid = random_map(3)
    free = tuple(int(v) for v in np.argwhere(~grid.blocked)[5])
    result = AStar().solve(Problem(grid, free, free), Budget(iterations=1), seed=0)
    assert result.status is Status.SOLVED
    assert result.path.tolist() == [list(map(float, free))]
    assert result.stats["expansions"] == 0
    assert result.trace.best_cost.tolist() == [0.0]


def test_path_is_cell_centres_from_start_to_goal():
    grid = random_map(5, density=0.2)
    start, goal = free_pair(grid, np.random.default_rng(2))
    result = AStar().solve(Problem(grid, start, goal), Budget(), seed=0)
    if result.status is Status.INFEASIBLE:
        pytest.skip("this pair happens to be disconnected")
    assert result.path.dtype == np.float64 and result.path.shape[1] == 2
    assert np.array_equal(result.path, np.round(result.path))
    assert tuple(result.path[0]) == start and tuple(result.path[-1]) == goal


def test_expansions_on_an_open_straight_line_equal_its_length():
    grid = GridMap(np.zeros((9, 40), dtype=bool), name="open")
    result = AStar().solve(Problem(grid, (4, 0), (4, 37)), Budget(), seed=0)
    assert result.status is Status.SOLVED
    assert result.stats["expansions"] == 37  # the octile heuristic is exact here
    assert result.trace.iteration.tolist() == [37]


# -- the heuristic -------------------------------------------------------------------------------
@pytest.mark.parametrize("motion", MOTIONS, ids=MOTION_IDS)
def test_heuristic_is_consistent_and_admissible(motion):
    grid = random_map(8, density=0.2, motion=motion)
    goal = tuple(int(v) for v in np.argwhere(~grid.blocked)[-1])
    target = goal[0] * grid.width + goal[1]
    h = grid_heuristic(grid, target)
    sources, targets, costs = grid.edges()
    hu = np.array([h(int(u), target) for u in sources])
    hv = np.array([h(int(v), target) for v in targets])
    assert np.all(hu <= costs + hv + 1e-12)  # consistent on every edge
    assert h(target, target) == 0.0
    true = distances_from(grid, goal).ravel()  # moves are symmetric: distance to goal
    nodes = np.flatnonzero(np.isfinite(true))
    assert all(h(int(n), target) <= true[n] + 1e-12 for n in nodes)


# -- budgets --------------------------------------------------------------------------------------
def test_iteration_budget_counts_node_expansions():
    blocked = np.zeros((40, 40), dtype=bool)
    blocked[5:, 20] = True  # a wall the search must go around, through the gap at the top
    start, goal = (39, 0), (39, 39)
    grid = GridMap(blocked, name="wall")
    full = AStar().solve(Problem(grid, start, goal), Budget(), seed=0)
    needed = full.stats["expansions"]
    assert full.status is Status.SOLVED and needed > 50
    short = AStar().solve(Problem(grid, start, goal), Budget(iterations=needed - 1), seed=0)
    assert short.status is Status.EXHAUSTED
    assert short.stats["expansions"] == needed - 1
    assert len(short.path) == 0 and short.trace.best_cost.tolist() == [math.inf]
    exact = AStar().solve(Problem(grid, start, goal), Budget(iterations=needed), seed=0)
    assert exact.status is Status.SOLVED
    assert np.array_equal(exact.path, full.path)
    tiny = AStar().solve(Problem(grid, start, goal), Budget(iterations=1), seed=0)
    assert tiny.status is Status.EXHAUSTED and tiny.stats["expansions"] == 1


def test_time_budget_stops_the_search_and_the_build():
    grid = GridMap(np.zeros((60, 60), dtype=bool), name="open60")
    problem = Problem(grid, (0, 0), (59, 45))
    building = AStar().solve(problem, Budget(seconds=1e-6), seed=0)
    assert building.status is Status.EXHAUSTED
    assert "building the graph" in building.message
    assert building.stats["graph_cached"] == 0
    # the graph is cached now; a search of 59 expansions cannot finish in a microsecond
    searching = AStar().solve(problem, Budget(seconds=1e-6), seed=0)
    assert searching.status is Status.EXHAUSTED
    assert searching.stats["graph_cached"] == 1
    full = AStar().solve(problem, Budget(), seed=0)
    assert searching.stats["expansions"] < full.stats["expansions"]


# -- the graph and its cache ----------------------------------------------------------------------
@pytest.mark.parametrize("motion", MOTIONS, ids=MOTION_IDS)
def test_graph_holds_exactly_the_maps_moves(motion):
    grid = random_map(4, motion=motion)
    graph = build_graph(grid)
    assert graph.number_of_nodes() == grid.free_count
    assert not graph.is_directed()  # every move's reverse is a move at the same cost
    sources, targets, costs = grid.edges()
    assert 2 * graph.number_of_edges() == len(sources)
    for u, v, w in zip(sources[::7], targets[::7], costs[::7], strict=True):
        assert graph[int(u)][int(v)]["weight"] == w
        assert graph[int(v)][int(u)]["weight"] == w


def test_graph_is_cached_per_map_content_and_motion():
    grid = random_map(6)
    problem = Problem(grid, *free_pair(grid, np.random.default_rng(0)))
    first = AStar().solve(problem, Budget(), seed=0)
    assert first.stats["graph_cached"] == 0 and first.stats["graph_build_s"] > 0
    same_cells = GridMap(grid.blocked.copy(), name="another name")
    again = AStar().solve(Problem(same_cells, problem.start, problem.goal), Budget(), seed=0)
    assert again.stats["graph_cached"] == 1 and again.stats["graph_build_s"] == 0.0
    assert np.array_equal(again.path, first.path)
    assert cached_graph(grid)[0] is cached_graph(same_cells)[0]
    cutting = grid.with_motion(MotionModel(8, True))
    other = AStar().solve(Problem(cutting, problem.start, problem.goal), Budget(), seed=0)
    assert other.stats["graph_cached"] == 0
    assert graph_cache_keys() == [grid.key, cutting.key]


def test_cache_keeps_only_the_most_recent_maps():
    grids = [random_map(100 + i, shape=(8, 8), density=0.1) for i in range(GRAPH_CACHE_SIZE + 1)]
    for grid in grids:
        cached_graph(grid)
    assert graph_cache_keys() == [g.key for g in grids[1:]]
    cached_graph(grids[1])  # a hit moves it to the most recent end
    assert graph_cache_keys()[-1] == grids[1].key
    assert cached_graph(grids[0])[1] is False  # evicted, so built again


# -- the planner contract -------------------------------------------------------------------------
def test_planner_promises_and_plain_values():
    planner = AStar()
    assert AStar.name == "astar"
    caps = AStar.capabilities
    assert (caps.complete, caps.optimal, caps.continuous, caps.stochastic) == (
        True,
        True,
        False,
        False,
    )
    assert planner.params() == {"weight": 1.0}
    assert pickle.loads(pickle.dumps(planner)) == planner


def test_seed_does_not_change_the_result():
    grid = random_map(9, density=0.2)
    problem = Problem(grid, *free_pair(grid, np.random.default_rng(9)))
    results = [AStar().solve(problem, Budget(), seed=s) for s in (0, 1, 12345)]
    for other in results[1:]:
        assert other.status is results[0].status
        assert np.array_equal(other.path, results[0].path)
        assert other.trace == results[0].trace


# -- MovingAI scenarios ---------------------------------------------------------------------------
SAMPLE_PER_FILE = 100


def movingai_maps() -> list[str]:
    """Every MovingAI map with a .scen beside it in ../shared (one placeholder when absent).

    Found at collection time by the rule of `conftest.shared_dir` (not imported: another
    conftest module may hold that name when several test folders are collected together).
    """
    root = Path(os.environ.get("ANTBENCH_SHARED", Path(__file__).resolve().parents[2] / "shared"))
    folder = root / "maps" / "movingai"
    if not folder.is_dir():
        return ["(shared absent)"]
    return sorted(p.name for p in folder.glob("*.map") if Path(f"{p}.scen").is_file())


@pytest.mark.parametrize("map_name", movingai_maps())
def test_cost_matches_every_sampled_movingai_scenario(shared, map_name):
    from antbench.maps.formats.movingai import read_map, read_scen

    folder = shared / "maps" / "movingai"
    grid = read_map(folder / map_name)
    scenarios = read_scen(folder / f"{map_name}.scen", grid=grid)
    rng = np.random.default_rng(2012)
    picked = set(
        rng.choice(len(scenarios), size=min(SAMPLE_PER_FILE, len(scenarios)), replace=False)
    )
    last_bucket = max(s.bucket for s in scenarios)
    picked |= {s.index for s in scenarios if s.bucket == last_bucket}
    for index in sorted(picked):
        scen = scenarios[index]
        result = AStar().solve(Problem(grid, scen.start, scen.goal), Budget(), seed=0)
        assert result.status is Status.SOLVED, f"scenario {index}: {result.message}"
        metrics = measure(grid, result.path, scen.start, scen.goal, grid_moves=True)
        assert metrics.valid, f"scenario {index}: {metrics.invalid_reason}"
        error = abs(metrics.length - scen.optimal_cost)
        assert error <= 1e-6, f"scenario {index}: {metrics.length} vs {scen.optimal_cost}"
    buckets = {scenarios[i].bucket for i in picked}
    assert len(buckets) >= min(30, last_bucket + 1)  # the sample spans short and long queries


def test_cached_graph_is_frozen_and_survives_a_read_only_handover():
    from antbench.benchmarks.handover import Handover

    grid = random_map(12, density=0.2)
    start, goal = free_pair(grid, np.random.default_rng(12))
    first = AStar().solve(Problem(grid, start, goal), Budget(), seed=0)
    handed = Handover.of(grid, start, goal, optimal_cost=None).problem  # the harness's fresh copy
    assert handed.map is not grid
    again = AStar().solve(handed, Budget(), seed=0)
    assert again.stats["graph_cached"] == 1  # keyed on content, not on the object
    assert np.array_equal(again.path, first.path)
    graph = cached_graph(grid)[0]
    with pytest.raises(nx.NetworkXError):
        graph.add_edge(0, 1)


@pytest.mark.parametrize("weight", [0.5, math.inf, math.nan, "2"])
def test_weight_below_one_or_not_a_number_is_refused(weight):
    with pytest.raises(InvalidParameterError, match="weight"):
        AStar(weight=weight)


def test_weighted_search_stays_within_its_bound_on_random_maps():
    rng = np.random.default_rng(5)
    for seed in range(6):
        grid = random_map(200 + seed, shape=(40, 40), density=0.3)
        start, goal = free_pair(grid, rng)
        best = optimal_cost(grid, start, goal)
        if best is None:
            continue
        for weight in (1.0, 1.5, 3.0):
            result = AStar(weight=weight).solve(Problem(grid, start, goal), Budget(), seed=0)
            assert result.status is Status.SOLVED
            cost = result.trace.best_cost[-1]
            assert best - 1e-9 <= cost <= weight * best + 1e-9
            if weight == 1.0:
                assert cost == pytest.approx(best, abs=1e-9)


@pytest.mark.parametrize("map_name", movingai_maps())
def test_weighted_astar_bound_holds_on_movingai_scenarios(shared, map_name):
    """w = 1 gives the MovingAI optimum; w = 2 at most twice it. (Fewer expansions is not a
    property: on arena2's open rooms the inflated heuristic re-opens nodes, and w = 2 expanded more
    in total than w = 1.)"""
    from antbench.maps.formats.movingai import read_map, read_scen

    folder = shared / "maps" / "movingai"
    grid = read_map(folder / map_name)
    scenarios = read_scen(folder / f"{map_name}.scen", grid=grid)
    rng = np.random.default_rng(7)
    picked = rng.choice(len(scenarios), size=min(15, len(scenarios)), replace=False)
    for index in picked:
        scen = scenarios[int(index)]
        problem = Problem(grid, scen.start, scen.goal)
        for weight in (1.0, 2.0):
            result = AStar(weight=weight).solve(problem, Budget(), seed=0)
            assert result.status is Status.SOLVED, f"scenario {index}: {result.message}"
            metrics = measure(grid, result.path, scen.start, scen.goal, grid_moves=True)
            assert metrics.valid, f"scenario {index}: {metrics.invalid_reason}"
            if weight == 1.0:
                assert abs(metrics.length - scen.optimal_cost) <= 1e-6
            else:
                assert metrics.length <= weight * scen.optimal_cost + 1e-6
