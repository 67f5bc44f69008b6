"""Replaying a colony's first k iterations gives the stored run's state after k iterations."""

from __future__ import annotations

import numpy as np
import pytest

from antbench.maps.grid import GridMap
from antbench.planners.aco.configs import ClassicACO, ModifiedACO
from antbench.planners.aco.replay import prefix_planner, replay
from antbench.planners.api import Budget, Problem


@pytest.mark.parametrize("planner", [ModifiedACO(ants=10, iterations=30), ClassicACO(ants=10)])
@pytest.mark.parametrize("seed", [0, 7])
def test_replay_is_the_prefix_of_the_full_run(planner, seed):
    blocked = np.zeros((16, 16), dtype=bool)
    blocked[2:13, 8] = True  # a wall to go round: the best path improves over the iterations
    blocked[12, 3:8] = True
    problem = Problem(GridMap(blocked), (8, 2), (8, 14))
    full = planner.solve(problem, Budget(iterations=30), seed)
    frames = replay(planner, problem, seed, (1, 5, 10, 25, 30, 99), budget_iterations=30)
    assert sorted(frames) == [1, 5, 10, 25]  # the full count and beyond are the run itself
    for k, result in frames.items():
        assert np.array_equal(result.trace.best_cost, full.trace.best_cost[:k])
        assert np.array_equal(
            result.trace.extra["iteration_best"], full.trace.extra["iteration_best"][:k]
        )


def test_prefix_planner_keeps_the_stage_bounds_on_the_same_iterations():
    planner = ModifiedACO(iterations=200)  # stages end at 40 and start at 160
    assert prefix_planner(planner, 200, 50).stage_bounds == (40 / 50, 1.0)
    assert prefix_planner(planner, 200, 25).stage_bounds == (1.0, 1.0)
    assert round(prefix_planner(planner, 200, 170).stage_bounds[1] * 170) == 160
