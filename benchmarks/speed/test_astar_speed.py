"""Speed of the networkx A* baseline against raw networkx, scipy and compiled code.

    pytest benchmarks/speed/test_astar_speed.py                       # measure
    pytest benchmarks/speed/test_astar_speed.py --benchmark-disable   # smoke test

Maps: MovingAI maze512-1-0 and arena2 (from ../shared) with their longest scenario, and a generated
100x100 map with 30% random obstacles, corner to corner. Each group holds the planner and its
reference lines on the same query:

- first query (graph build included) against a plain undirected `nx.Graph` built from the same
  edge arrays (`add_weighted_edges_from`, the collector left on) plus one `nx.astar_path`;
- warm query (graph cached) against raw `nx.astar_path` on that plain graph with an octile
  heuristic computed per call;
- scipy (`scipy.sparse.csgraph.dijkstra` from the start on a CSR matrix of the same edges; build
  included) and a compiled A* (`reference_astar.py`, numba) as reference lines, not planners.

Every round starts after `gc.collect()`, so the collector's debts from one round are not paid in
the next. Targets (issue 14): first query within 1.2x of the plain graph's, warm query within 10%
of raw networkx. Figures: docs/astar.md, "Speed".
"""

from __future__ import annotations

import gc
import itertools
import math
from pathlib import Path

import networkx as nx
import numpy as np
import pytest
from reference_astar import compiled_astar_cost
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from antbench.maps.grid import GridMap
from antbench.planners.api import Budget, Problem, Status
from antbench.planners.astar import AStar, build_graph, cached_graph, clear_graph_cache


def _longest(shared: Path, name: str) -> Problem:
    """A MovingAI map and the first query of its longest bucket."""
    from antbench.maps.formats.movingai import read_map, read_scen

    folder = shared / "maps" / "movingai"
    grid = read_map(folder / f"{name}.map")
    scenarios = read_scen(folder / f"{name}.map.scen", grid=grid)
    last = max(s.bucket for s in scenarios)
    scen = next(s for s in scenarios if s.bucket == last)
    return Problem(grid, scen.start, scen.goal, optimal_cost=scen.optimal_cost, name=name)


@pytest.fixture(scope="module")
def maze512(shared: Path) -> Problem:
    return _longest(shared, "maze512-1-0")


@pytest.fixture(scope="module")
def arena2(shared: Path) -> Problem:
    return _longest(shared, "arena2")


@pytest.fixture(scope="module")
def random100() -> Problem:
    from antbench.maps.generators import generate

    loaded = generate("random", height=100, width=100, seed=1, density=0.3)
    return Problem(loaded.map, loaded.default_start, loaded.default_goal, name="random100")


@pytest.fixture(params=["maze512", "arena2", "random100"])
def problem(request) -> Problem:
    return request.getfixturevalue(request.param)


ROUNDS = {"maze512-1-0": 3, "arena2": 5, "random100": 20}


def _settle() -> None:
    """Before each round: the collector's debts paid (`gc.collect` returns a count, which
    pytest-benchmark would take for the round's arguments)."""
    gc.collect()


def _rounds(problem: Problem) -> int:
    return ROUNDS.get(problem.name, 5)


def _nodes(problem: Problem) -> tuple[int, int]:
    width = problem.map.width
    return problem.start[0] * width + problem.start[1], problem.goal[0] * width + problem.goal[1]


def octile(width: int, goal: int):
    """The heuristic as a user would write it for raw networkx: computed on every call."""
    goal_row, goal_col = divmod(goal, width)
    saving = 2.0 - math.sqrt(2.0)

    def h(node: int, _target: int) -> float:
        row, col = divmod(node, width)
        dr, dc = abs(row - goal_row), abs(col - goal_col)
        return dr + dc - saving * min(dr, dc)

    return h


def plain_graph(grid: GridMap) -> nx.Graph:
    """An undirected nx.Graph from the same edge arrays, built the plain way."""
    sources, targets, costs = grid.edges()
    once = sources < targets
    graph = nx.Graph()
    graph.add_nodes_from(np.flatnonzero(~grid.blocked.ravel()).tolist())
    graph.add_weighted_edges_from(
        zip(sources[once].tolist(), targets[once].tolist(), costs[once].tolist(), strict=True)
    )
    return graph


def _check(problem: Problem, cost: float) -> None:
    if problem.optimal_cost is not None:
        assert abs(cost - problem.optimal_cost) < 1e-6


def _path_cost(graph: nx.Graph, nodes: list[int]) -> float:
    return sum(graph[u][v]["weight"] for u, v in itertools.pairwise(nodes))


@pytest.mark.benchmark(group="astar-first-query")
def test_first_query(benchmark, problem):
    """Ours, the graph cache cleared before each round: build + one query."""

    def cold() -> None:
        clear_graph_cache()
        gc.collect()

    result = benchmark.pedantic(
        AStar().solve, args=(problem, Budget(), 0), setup=cold, rounds=_rounds(problem)
    )
    assert result.status is Status.SOLVED and result.stats["graph_cached"] == 0
    _check(problem, result.trace.best_cost[-1])
    benchmark.extra_info["expansions"] = result.stats["expansions"]


@pytest.mark.benchmark(group="astar-first-query")
def test_first_query_plain_networkx_baseline(benchmark, problem):
    source, target = _nodes(problem)

    def build_and_query() -> float:
        graph = plain_graph(problem.map)
        nodes = nx.astar_path(
            graph, source, target, heuristic=octile(problem.map.width, target), weight="weight"
        )
        return _path_cost(graph, nodes)

    cost = benchmark.pedantic(build_and_query, setup=_settle, rounds=_rounds(problem))
    _check(problem, cost)


@pytest.mark.benchmark(group="astar-first-query")
def test_first_query_scipy_csgraph_reference(benchmark, problem):
    source, target = _nodes(problem)
    grid = problem.map
    n = grid.height * grid.width

    def build_and_query() -> float:
        sources, targets, costs = grid.edges()
        matrix = csr_matrix((costs, (sources, targets)), shape=(n, n))
        return float(dijkstra(matrix, indices=source)[target])

    cost = benchmark.pedantic(build_and_query, setup=_settle, rounds=_rounds(problem))
    _check(problem, cost)


@pytest.mark.benchmark(group="astar-first-query")
def test_first_query_compiled_astar_reference(benchmark, problem):
    compiled_astar_cost(problem.map, problem.start, problem.goal)  # compile / load outside
    cost = benchmark.pedantic(
        compiled_astar_cost,
        args=(problem.map, problem.start, problem.goal),
        setup=_settle,
        rounds=_rounds(problem),
    )
    _check(problem, cost)


@pytest.mark.benchmark(group="astar-warm-query")
def test_warm_query(benchmark, problem):
    clear_graph_cache()
    cached_graph(problem.map)  # built once, outside the timing
    result = benchmark.pedantic(
        AStar().solve, args=(problem, Budget(), 0), setup=_settle, rounds=_rounds(problem)
    )
    assert result.status is Status.SOLVED and result.stats["graph_cached"] == 1
    _check(problem, result.trace.best_cost[-1])
    benchmark.extra_info["expansions"] = result.stats["expansions"]


@pytest.mark.benchmark(group="astar-warm-query")
def test_warm_query_raw_networkx_baseline(benchmark, problem):
    graph = plain_graph(problem.map)
    source, target = _nodes(problem)
    heuristic = octile(problem.map.width, target)
    nodes = benchmark.pedantic(
        nx.astar_path,
        args=(graph, source, target),
        kwargs={"heuristic": heuristic, "weight": "weight"},
        setup=_settle,
        rounds=_rounds(problem),
    )
    _check(problem, _path_cost(graph, nodes))


@pytest.mark.benchmark(group="astar-graph-build")
def test_graph_build(benchmark, problem):
    graph = benchmark.pedantic(
        build_graph, args=(problem.map,), setup=_settle, rounds=_rounds(problem)
    )
    assert graph.number_of_nodes() == problem.map.free_count
    benchmark.extra_info["edges"] = graph.number_of_edges()
