"""A* on the map's grid graph with networkx: the complete, optimal baseline for every other planner.

The graph is an undirected `nx.Graph` (every motion model of a `GridMap` is symmetric: a legal
move's reverse is legal at the same cost) with the step cost as the plain edge attribute
"weight", built once per map (vectorised, from `GridMap.edges()`, the garbage collector paused)
and kept in a per-process LRU bounded by count and bytes, keyed by `GridMap.key`. The heuristic
looks each node up in a table made once per query. One iteration is one node expansion, counted
(and both budgets checked) where networkx reads the expanded node's adjacency. Weighted A*
(`weight` > 1) multiplies the heuristic: cost <= weight x optimum. See docs/astar.md.
"""

from __future__ import annotations

import array
import gc
import math
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

from antbench.planners.api import (
    Budget,
    Capabilities,
    Deadline,
    MetricSpec,
    Planner,
    Problem,
    Result,
    Status,
    Trace,
)
from antbench.planners.bounded_cache import BoundedCache
from antbench.planners.errors import InvalidProblemError
from antbench.planners.parameters import param

if TYPE_CHECKING:  # networkx and numpy load on the first solve, not when the class is listed
    import networkx as nx

    from antbench.maps.grid import GridMap

GRAPH_CACHE_SIZE = 4  # maps
GRAPH_CACHE_BYTES = 512 * 2**20  # about three 512x512 mazes' graphs
# Measured (tracemalloc, networkx 3.6) 250-280 bytes per node plus edge of an undirected graph on
# MovingAI and random 512x512 maps; 300 leaves room for the allocator's own overhead.
GRAPH_BYTES_PER_ITEM = 300

_graphs: BoundedCache[nx.Graph] = BoundedCache(GRAPH_CACHE_SIZE, GRAPH_CACHE_BYTES)


def graph_bytes(graph: nx.Graph) -> int:
    """Estimated memory of a graph, for the cache's byte bound."""
    return GRAPH_BYTES_PER_ITEM * (graph.number_of_nodes() + graph.number_of_edges())


def build_graph(grid: GridMap) -> nx.Graph:
    """The undirected graph of legal moves: node r * width + c per free cell, "weight" = step cost.

    Each move appears once (source < target) and is handed to networkx in one
    `add_weighted_edges_from` call with the garbage collector paused: networkx allocates a dict
    per node and edge, and without the pause the collector's full passes over those dicts are up
    to half of the build. Free cells without moves are still nodes. The graph is frozen.
    """
    import networkx as nx
    import numpy as np

    sources, targets, costs = grid.edges()
    once = sources < targets
    nodes = np.flatnonzero(~grid.blocked.ravel()).tolist()
    edges = zip(sources[once].tolist(), targets[once].tolist(), costs[once].tolist(), strict=True)
    collecting = gc.isenabled()
    gc.disable()
    try:
        graph = nx.Graph()
        graph.add_nodes_from(nodes)
        graph.add_weighted_edges_from(edges)
    finally:
        if collecting:
            gc.enable()
    return nx.freeze(graph)


def cached_graph(grid: GridMap) -> tuple[nx.Graph, bool, float]:
    """(graph, came from the cache, seconds spent building it now) for this map."""
    started = time.perf_counter()
    graph, cached = _graphs.get_or_build(grid.key, lambda: build_graph(grid), graph_bytes)
    return graph, cached, 0.0 if cached else time.perf_counter() - started


def clear_graph_cache() -> None:
    """Forget every cached graph (tests, or to free memory between map families)."""
    _graphs.clear()


def graph_cache_keys() -> list[str]:
    """Map keys held in the cache, least recently used first."""
    return [str(key) for key in _graphs.held()]


def heuristic_table(grid: GridMap, goal: int, weight: float = 1.0) -> array.array:
    """weight x octile distance to `goal` (8-connected) or Manhattan (4-connected), per node index.

    Both distances are the exact cost on the empty grid of the same connectivity, hence consistent
    on any map, with or without corner cutting (blocked cells and forbidden corners only remove
    edges). Computed for every cell at once into an `array.array` of doubles (a copy of numpy's
    buffer, 0.3 ms for 512x512 where `tolist` takes 7 ms), so networkx's calls are look-ups.
    """
    import numpy as np

    goal_row, goal_col = divmod(goal, grid.width)
    dr = np.abs(np.arange(grid.height, dtype=np.float64) - goal_row)[:, None]
    dc = np.abs(np.arange(grid.width, dtype=np.float64) - goal_col)[None, :]
    if grid.motion.connectivity == 4:
        distance = dr + dc
    else:
        distance = dr + dc - (2.0 - math.sqrt(2.0)) * np.minimum(dr, dc)
    if weight != 1.0:
        distance = distance * weight
    table = array.array("d")
    table.frombytes(np.ascontiguousarray(distance, dtype=np.float64).tobytes())
    return table


def grid_heuristic(grid: GridMap, goal: int, weight: float = 1.0) -> Callable[[int, int], float]:
    """The heuristic as networkx calls it, h(node, target), from `heuristic_table`."""
    table = heuristic_table(grid, goal, weight)

    def look_up(node: int, _target: int) -> float:
        return table[node]

    return look_up


class _BudgetSpent(Exception):
    """Raised where networkx reads an adjacency, to leave its search once the budget is spent."""


class _CountingAdjacency:
    """The graph's adjacency as networkx's A* reads it, counting expansions.

    `astar_path` reads `G._adj[node]` exactly once per expansion (to scan the node's edges), so
    this lookup is where an expansion is counted and the budget asked; everything else is the
    graph's own dicts, untouched.
    """

    __slots__ = ("_adj", "_max_expansions", "_stop_at", "expanded", "expansions")

    def __init__(self, adjacency: Any, deadline: Deadline) -> None:
        self._adj = adjacency
        left = deadline.remaining_iterations(0)
        self._max_expansions = math.inf if left is None else left
        self._stop_at = time.perf_counter() + deadline.remaining_seconds()
        self.expansions = 0
        self.expanded: set[int] = set()

    def __getitem__(self, node: int) -> Any:
        if self.expansions >= self._max_expansions or time.perf_counter() >= self._stop_at:
            raise _BudgetSpent
        self.expansions += 1
        self.expanded.add(node)
        return self._adj[node]

    def __contains__(self, node: object) -> bool:
        return node in self._adj

    def __iter__(self) -> Iterator[int]:
        return iter(self._adj)

    def __len__(self) -> int:
        return len(self._adj)

    @property
    def reexpansions(self) -> int:
        return self.expansions - len(self.expanded)


def _counting_view(graph: nx.Graph, deadline: Deadline) -> tuple[nx.Graph, _CountingAdjacency]:
    """A graph sharing `graph`'s nodes and edges whose adjacency counts expansions (the way
    networkx's own graph views wrap `_adj`); the cached graph itself is never changed."""
    import networkx as nx

    counting = _CountingAdjacency(graph._adj, deadline)
    view = nx.Graph()
    view._node = graph._node
    view._adj = counting  # type: ignore[assignment]
    return view, counting


EXPANSIONS = MetricSpec(
    "expansions",
    "Expansions",
    description="node expansions, re-expansions included (A*)",
    better="lower",
    integer=True,
    paired=True,
    role="work",
)


@dataclass(frozen=True)
class AStar(Planner):
    """networkx A* with the octile (Manhattan when 4-connected) heuristic.

    `weight` >= 1 multiplies the heuristic (weighted A*): at 1 (the default) the path is optimal;
    above 1 it costs at most `weight` times the optimum and the search usually expands fewer nodes.
    The `optimal` capability holds at weight 1 only.
    """

    name: ClassVar[str] = "astar"
    capabilities: ClassVar[Capabilities] = Capabilities(
        complete=True, optimal=True, continuous=False, stochastic=False
    )
    family: ClassVar[str] = "graph search"
    iteration: ClassVar[str] = "one node expansion"
    metrics: ClassVar[tuple[MetricSpec, ...]] = (EXPANSIONS,)

    weight: float = param(
        1.0,
        "heuristic multiplier (weighted A*): the path costs at most weight x the optimum; "
        "1 is plain, optimal A*",
        minimum=1.0,
    )

    def prepare(self, problem: Problem) -> None:
        """Build (or find) the map's graph in this process's cache, so that the timed `solve`
        is the search alone (none for start == goal, which needs no graph)."""
        _check_problem(problem)
        if problem.start != problem.goal:
            cached_graph(problem.map)

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        """Shortest (or, weighted, bounded) cell-centre path; `seed` is unused (deterministic)."""
        _check_problem(problem)
        import networkx as nx

        deadline = budget.start()
        grid = problem.map
        if problem.start == problem.goal:
            cached = grid.key in _graphs
            return _result(Status.SOLVED, [problem.start], 0, 0, deadline, cached, 0.0)
        graph, cached, build_s = cached_graph(grid)
        if deadline(0):
            message = "time budget spent building the graph"
            return _result(Status.EXHAUSTED, [], 0, 0, deadline, cached, build_s, message)
        width = grid.width
        source = problem.start[0] * width + problem.start[1]
        target = problem.goal[0] * width + problem.goal[1]
        heuristic = grid_heuristic(grid, target, self.weight)
        view, counter = _counting_view(graph, deadline)
        counted = (deadline, cached, build_s)
        try:
            nodes = nx.astar_path(view, source, target, heuristic=heuristic, weight="weight")
        except _BudgetSpent:
            message = f"budget spent after {counter.expansions} expansions"
            return _result(Status.EXHAUSTED, [], *_counts(counter), *counted, message)
        except nx.NetworkXNoPath:
            message = f"goal unreachable: search closed after {counter.expansions} expansions"
            return _result(Status.INFEASIBLE, [], *_counts(counter), *counted, message)
        cells = [divmod(node, width) for node in nodes]
        return _result(Status.SOLVED, cells, *_counts(counter), *counted)


def _check_problem(problem: object) -> None:
    if not isinstance(problem, Problem):
        raise InvalidProblemError(f"problem must be a Problem, got {type(problem).__name__}")


def _counts(counter: _CountingAdjacency) -> tuple[int, int]:
    return counter.expansions, counter.reexpansions


def _result(
    status: Status,
    cells: list,
    expansions: int,
    reexpansions: int,
    deadline: Deadline,
    cached: bool,
    build_s: float,
    message: str = "",
) -> Result:
    """The Result with its one trace row (at the end) and the counters."""
    import numpy as np

    from antbench.maps.metrics import path_length

    path = np.asarray(cells, dtype=np.float64).reshape(-1, 2)
    cost = path_length(path) if len(path) else math.inf
    if status is Status.SOLVED:
        message = f"cost {cost:.6f} after {expansions} expansions"
    trace = Trace(iteration=[expansions], seconds=[deadline.elapsed()], best_cost=[cost])
    stats = {
        "expansions": expansions,
        "reexpansions": reexpansions,
        "graph_cached": int(cached),
        "graph_build_s": build_s,
    }
    return Result(status, path=path, trace=trace, stats=stats, message=message)
