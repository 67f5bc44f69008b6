"""A colony's setup is inside its time budget (issue 23): a budget spent before the setup, or
during one of its stages, stops the solve before the next stage, with no ant step and the result
"stopped by time". Event-driven: the clock is moved, never waited for (docs/aco.md, "The time
budget and the setup")."""

from __future__ import annotations

import dataclasses
import time

import numpy as np
import pytest

from antbench.maps.grid import GridMap
from antbench.planners import api, registry
from antbench.planners.aco import arena, setup_cache
from antbench.planners.aco.configs import ColonyPlanner
from antbench.planners.api import Budget, Problem, Status


def _colonies() -> list[str]:
    """Every installed colony planner, built-in or plugin (they all solve through the engine)."""
    names = []
    for name in sorted(registry.available()):
        if issubclass(registry.load(name), ColonyPlanner):
            names.append(name)
    return names


COLONIES = _colonies()


def _problem() -> Problem:
    grid = GridMap(np.zeros((12, 12), dtype=bool), name="open-12")
    return Problem(grid, (0, 0), (11, 11))


def _forbid(monkeypatch: pytest.MonkeyPatch, module: object, attribute: str) -> None:
    def refused(*_args, **_kwargs):
        raise AssertionError(f"{attribute} ran after the time budget was spent")

    monkeypatch.setattr(module, attribute, refused)


def _assert_stopped_in_setup(result, before: str) -> None:
    assert result.status is Status.EXHAUSTED
    assert result.stats["stopped_by_time"] == 1
    assert result.stats["ant_steps"] == 0
    assert result.stats["iterations_run"] == 0
    assert f"spent in setup, before {before}" in result.message


@pytest.mark.parametrize("name", COLONIES)
def test_a_budget_spent_before_the_solve_builds_no_table(monkeypatch, name):
    planner = registry.make(name)
    problem = _problem()
    planner.solve(problem, Budget(iterations=1), 0)  # the kernel loaded outside the budget
    setup_cache.clear()
    _forbid(monkeypatch, setup_cache, "move_tables")
    _forbid(monkeypatch, arena, "take")
    spent = dataclasses.replace(Budget(seconds=1.0), origin=time.perf_counter() - 10.0)
    result = planner.solve(problem, spent, 0)
    _assert_stopped_in_setup(result, "the map's move tables")


@pytest.mark.parametrize("name", COLONIES)
def test_a_clock_that_jumps_during_the_heuristic_stops_before_the_runs_arrays(monkeypatch, name):
    planner = registry.make(name)
    problem = _problem()
    planner.solve(problem, Budget(iterations=1), 0)
    jump = [0.0]
    real_clock = time.perf_counter

    class JumpingClock:
        """The budget's clock (planners.api's `time`), `jump[0]` seconds ahead of the real one."""

        @staticmethod
        def perf_counter() -> float:
            return real_clock() + jump[0]

    def stage_then_jump(real):
        def stage(*args, **kwargs):
            out = real(*args, **kwargs)
            jump[0] = 100.0  # the setup took the whole budget (a starved process, a slow map)
            return out

        return stage

    monkeypatch.setattr(api, "time", JumpingClock)
    for stage in ("heuristic_weight", "turn_tables"):
        monkeypatch.setattr(setup_cache, stage, stage_then_jump(getattr(setup_cache, stage)))
    _forbid(monkeypatch, arena, "take")
    result = planner.solve(problem, Budget(seconds=1.0).started(), 0)
    _assert_stopped_in_setup(result, "the run's arrays")


@pytest.mark.parametrize("name", COLONIES)
def test_the_same_solve_with_time_left_runs(name):
    """The checks stop nothing while time is left: the budget ends the run in the kernel."""
    planner = registry.make(name, iterations=3)
    result = planner.solve(_problem(), Budget(seconds=60.0).started(), 0)
    assert result.stats["iterations_run"] == 3
    assert result.stats["stopped_by_time"] == 0
    assert result.stats["ant_steps"] > 0
