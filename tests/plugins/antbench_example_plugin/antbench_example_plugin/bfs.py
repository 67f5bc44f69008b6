"""Breadth-first search over the map's grid moves: fewest moves, not shortest length.

A deliberately small planner that follows the whole contract: a frozen dataclass of
hyperparameters, each declared with `param` (its default, allowed values and meaning, which
`antbench planners example-bfs` shows and the planner's check enforces), everything else local to
`solve`, both budgets honoured (one iteration is one node expansion), INFEASIBLE only after the
search has run out of cells. It declares two numbers of its own (`metrics`): antbench stores them
with every trial and shows them in its report and exports, with no change to antbench
(docs/plugins.md, "Adding a metric").
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from antbench.maps.metrics import path_length
from antbench.planners import (
    Budget,
    Capabilities,
    MetricSpec,
    Planner,
    Problem,
    Result,
    Status,
    Trace,
    param,
)

# What the search did (every run reports it): a column of the summary tables, a paired metric.
FRONTIER_PEAK = MetricSpec(
    "frontier_peak",
    "Peak frontier",
    "cells",
    "the most cells waiting in the search's queue at once",
    better="lower",
    integer=True,
    summarised=True,
    paired=True,
    role="work",
)
# What its one mechanism did: a column of the report's "Mechanisms" table.
SEEN_AGAIN = MetricSpec(
    "cells_seen_again",
    "Cells seen again",
    description="moves to a cell the search had reached already (turned away)",
    integer=True,
)


@dataclass(frozen=True)
class BreadthFirst(Planner):
    """Breadth-first search over grid moves: fewest moves, not shortest length."""

    name: ClassVar[str] = "example-bfs"
    # Complete (it searches every reachable cell), but fewest moves is not minimum length on an
    # 8-connected grid, and it draws nothing at random.
    capabilities: ClassVar[Capabilities] = Capabilities(
        complete=True, optimal=False, continuous=False, stochastic=False
    )
    family: ClassVar[str] = "graph search"
    iteration: ClassVar[str] = "one node expansion"
    metrics: ClassVar[tuple[MetricSpec, ...]] = (FRONTIER_PEAK, SEEN_AGAIN)

    prefer_diagonals: bool = param(False, "try diagonal moves before orthogonal ones")

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        deadline = budget.start()
        grid = problem.map
        width = grid.width
        moves = list(enumerate(grid.motion.offsets))
        if self.prefer_diagonals:
            moves.reverse()
        mask = grid.move_mask
        start = problem.start[0] * width + problem.start[1]
        goal = problem.goal[0] * width + problem.goal[1]
        parent = np.full(grid.height * width, -1, dtype=np.int64)
        parent[start] = start
        frontier = deque([start])
        counts = {"expansions": 0, FRONTIER_PEAK.name: 1, SEEN_AGAIN.name: 0}
        while frontier:
            if deadline(counts["expansions"]):
                return self._result(Status.EXHAUSTED, [], counts, deadline.elapsed())
            cell = frontier.popleft()
            counts["expansions"] += 1
            if cell == goal:
                cells = _walk_back(parent, goal)
                return self._result(Status.SOLVED, cells, counts, deadline.elapsed(), width)
            row, col = divmod(cell, width)
            for k, (dr, dc) in moves:
                if mask[k, row, col]:
                    nxt = cell + dr * width + dc
                    if parent[nxt] < 0:
                        parent[nxt] = cell
                        frontier.append(nxt)
                    else:
                        counts[SEEN_AGAIN.name] += 1
            counts[FRONTIER_PEAK.name] = max(counts[FRONTIER_PEAK.name], len(frontier))
        return self._result(Status.INFEASIBLE, [], counts, deadline.elapsed())

    @staticmethod
    def _result(
        status: Status, cells: list[int], counts: dict[str, int], seconds: float, width: int = 1
    ) -> Result:
        path = np.array([divmod(c, width) for c in cells], dtype=np.float64).reshape(-1, 2)
        cost = path_length(path) if len(path) else np.inf  # the harness's own length
        trace = Trace(iteration=[counts["expansions"]], seconds=[seconds], best_cost=[cost])
        return Result(status, path, trace, stats=dict(counts))


def _walk_back(parent: np.ndarray, goal: int) -> list[int]:
    cells = [goal]
    while parent[cells[-1]] != cells[-1]:
        cells.append(int(parent[cells[-1]]))
    return cells[::-1]
