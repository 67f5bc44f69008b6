"""The contract types: invalid problems cannot be built, budgets stop, results are frozen."""

from __future__ import annotations

import dataclasses
import time

import numpy as np
import pytest

from antbench.maps.grid import GridMap
from antbench.planners.api import Budget, Problem, Result, Status, Trace
from antbench.planners.errors import InvalidProblemError


@pytest.fixture
def grid() -> GridMap:
    blocked = np.zeros((4, 5), dtype=bool)
    blocked[1, 1] = True
    return GridMap(blocked, name="small")


@pytest.mark.parametrize(
    ("start", "goal", "message"),
    [
        ((1, 1), (0, 0), "start .* blocked"),
        ((0, 0), (4, 0), "goal .* outside"),
        ((0, 0), (0, -1), "goal .* outside"),
        (("a", 0), (0, 0), "start must be"),
        ((0.5, 0), (0, 0), "start must be integer"),
    ],
)
def test_invalid_problems_cannot_be_built(grid: GridMap, start, goal, message: str) -> None:
    with pytest.raises(InvalidProblemError, match=message):
        Problem(grid, start, goal)


def test_problem_is_frozen_and_normalised(grid: GridMap) -> None:
    problem = Problem(grid, (np.int64(0), 0), (3, 4), optimal_cost=5)
    assert problem.start == (0, 0) and isinstance(problem.start[0], int)
    assert problem.optimal_cost == 5.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        problem.start = (1, 0)  # type: ignore[misc]
    with pytest.raises(InvalidProblemError, match="optimal_cost"):
        Problem(grid, (0, 0), (3, 4), optimal_cost=float("nan"))


def test_budget_limits() -> None:
    with pytest.raises(InvalidProblemError):
        Budget(iterations=0)
    with pytest.raises(InvalidProblemError):
        Budget(seconds=-1)
    stop = Budget(iterations=3).start()
    assert not stop(2) and stop(3)
    assert stop.remaining_iterations(1) == 2
    timed = Budget(seconds=0.01).start()
    assert not timed(10**9)
    time.sleep(0.02)
    assert timed(0) and timed.remaining_seconds() == 0.0
    assert not Budget().start()(10**9)


def test_a_started_budget_counts_from_the_start_of_solve() -> None:
    """The harness starts the clock as solve begins: a planner's later `start()` is on it."""
    budget = Budget(seconds=0.1)
    started = budget.started()
    assert started == budget and started.origin is not None and budget.origin is None
    time.sleep(0.15)  # the planner's own setup
    assert started.start()(0) and started.start().elapsed() >= 0.15
    assert not budget.start()(0)  # an unstarted budget starts when asked


def test_result_and_trace_are_read_only() -> None:
    trace = Trace(
        iteration=[1, 2], seconds=[0.1, 0.2], best_cost=[np.inf, 3.0], extra={"x": [1, 2]}
    )
    result = Result(Status.SOLVED, path=[[0, 0], [0, 1]], trace=trace, stats={"n": 1})
    with pytest.raises(ValueError):
        result.path[0, 0] = 5
    with pytest.raises(TypeError):
        result.stats["n"] = 2  # type: ignore[index]
    assert result.solved and len(trace) == 2
    assert trace.to_dict()["x"] == [1.0, 2.0]
    same_but_slower = Trace(
        iteration=[1, 2], seconds=[5, 6], best_cost=[np.inf, 3.0], extra={"x": [1, 2]}
    )
    assert trace == same_but_slower
    assert Result(Status.EXHAUSTED).path.shape == (0, 2)
    with pytest.raises(ValueError, match="path"):
        Result(Status.SOLVED, path=[1, 2, 3])
