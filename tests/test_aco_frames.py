"""The colony keeps its best path after the frame iterations (the report's frame strip): each
frame is the best path a run of that many iterations with the same seed returns."""

from __future__ import annotations

import numpy as np
import pytest

from antbench.maps.grid import GridMap
from antbench.planners.aco.configs import AntColonySystem, ClassicACO, MaxMinACO
from antbench.planners.aco.fields import FRAME_AT, FRAME_ITERATIONS, FRAMES
from antbench.planners.api import Budget, Problem


def _wall_problem() -> Problem:
    blocked = np.zeros((16, 16), dtype=bool)
    blocked[2:13, 8] = True  # a wall to go round: the best path improves over the iterations
    blocked[12, 3:8] = True
    return Problem(GridMap(blocked), (8, 2), (8, 14))


# Unstaged colonies: a run of k iterations is the first k of a longer one (staged colonies place
# their stage bounds by the run's length, so a shorter run is another run).
@pytest.mark.parametrize("planner", [ClassicACO(ants=10), MaxMinACO(ants=10), AntColonySystem()])
@pytest.mark.parametrize("seed", [0, 7])
def test_each_frame_is_the_best_path_of_the_shorter_run(planner, seed):
    problem = _wall_problem()
    full = planner.solve(problem, Budget(iterations=30), seed)
    cells, iterations = full.extras[FRAMES], full.extras[FRAME_ITERATIONS]
    assert iterations.tolist() == [k for k in FRAME_AT if k < 30]  # 25 and below
    assert cells.dtype == np.int32 and iterations.dtype == np.int32
    width = problem.map.shape[1]
    for row, k in zip(cells, iterations, strict=True):
        short = planner.solve(problem, Budget(iterations=int(k)), seed)
        flat = row[row >= 0]
        assert np.all(row[len(flat) :] == -1)  # padding only after the path
        if short.path is None:
            assert len(flat) == 0
            continue
        expected = (np.asarray(short.path)[:, 0] * width + np.asarray(short.path)[:, 1]).astype(int)
        assert flat.tolist() == expected.tolist(), k


def test_a_run_shorter_than_every_frame_keeps_none():
    result = ClassicACO(ants=5).solve(_wall_problem(), Budget(iterations=1), 0)
    assert result.extras[FRAMES].shape == (0, 0) and result.extras[FRAME_ITERATIONS].size == 0
