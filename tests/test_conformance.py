"""The conformance checks: run over every installed planner, and shown to catch broken planners.

The installed planners come from the registry's entry points, so a planner whose module fails to
import is collected by name and fails each of its tests (it does not vanish). The broken planners
below are the example plugin's correct BFS with one rule broken each; each must fail its check.
"""

from __future__ import annotations

import re
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
import pytest

from antbench.maps.grid import MotionModel
from antbench.planners import registry, testing
from antbench.planners.api import Budget, Capabilities, Planner, Problem, Result, Status, Trace
from antbench.planners.errors import PluginImportError

PLUGIN_SOURCE = Path(__file__).parent / "plugins" / "antbench_example_plugin"
if str(PLUGIN_SOURCE) not in sys.path:  # the example plugin, importable without installing it
    sys.path.insert(0, str(PLUGIN_SOURCE))

from antbench_example_plugin import BreadthFirst  # noqa: E402

INSTALLED = sorted({info.name for info in registry.discover()})


@testing.parametrize_with_checks(INSTALLED)
def test_installed_planner_conforms(planner, check):
    check(planner)


# -- the reference: a correct planner passes every check -------------------------------------------
def test_example_bfs_passes_every_check():
    assert testing.check_planner(BreadthFirst()) == {}
    assert testing.check_planner(BreadthFirst(prefer_diagonals=True)) == {}


# -- broken planners, one broken rule each ---------------------------------------------------------
@dataclass(frozen=True)
class ThroughWalls(BreadthFirst):
    """Walks the straight line of cells from start to goal, walls or not."""

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        steps = max(
            abs(problem.goal[0] - problem.start[0]), abs(problem.goal[1] - problem.start[1])
        )
        line = np.round(np.linspace(problem.start, problem.goal, steps + 1))
        return Result(Status.SOLVED, line, Trace([steps], [0.0], [1.0]))


@dataclass(frozen=True)
class CornerCutter(BreadthFirst):
    """Searches as if diagonals could always cut corners, whatever the map says."""

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        loose = problem.map.with_motion(MotionModel(connectivity=8, corner_cutting=True))
        return super().solve(Problem(loose, problem.start, problem.goal), budget, seed)


@dataclass(frozen=True)
class IgnoresConnectivity(BreadthFirst):
    """Always searches 8-connected, even on a 4-connected map."""

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        eight = problem.map.with_motion(MotionModel(connectivity=8))
        return super().solve(Problem(eight, problem.start, problem.goal), budget, seed)


@dataclass(frozen=True)
class WrongStart(BreadthFirst):
    """Drops the first point of its path."""

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        result = super().solve(problem, budget, seed)
        if len(result.path) < 2:
            return result
        return Result(result.status, result.path[1:], result.trace, result.stats)


@dataclass(frozen=True)
class NeverSolves(BreadthFirst):
    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        return Result(Status.EXHAUSTED, trace=Trace([1], [0.0], [np.inf]))


@dataclass(frozen=True)
class Remembers(BreadthFirst):
    """Keeps a run counter in a mutable field, and lets it change the answer."""

    runs: list = field(default_factory=list, repr=False, compare=False)

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        self.runs.append(seed)
        return BreadthFirst(prefer_diagonals=len(self.runs) > 1).solve(problem, budget, seed)


@dataclass(frozen=True)
class GlobalRandom(BreadthFirst):
    """Breaks ties with numpy's global RNG instead of the seed."""

    capabilities: ClassVar[Capabilities] = Capabilities(complete=True, stochastic=True)

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        result = super().solve(problem, budget, seed)
        noise = int(np.random.randint(1, 10**6))  # the bug under test: not drawn from `seed`
        trace = Trace([noise], [0.0], [result.trace.best_cost[-1]])
        return Result(result.status, result.path, trace, result.stats)


@dataclass(frozen=True)
class SeedDependent(BreadthFirst):
    """Uses the seed but claims stochastic=False (BreadthFirst's capabilities)."""

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        return BreadthFirst(prefer_diagonals=seed % 2 == 1).solve(problem, budget, seed)


@dataclass(frozen=True)
class IgnoresBudgets(BreadthFirst):
    """Runs to the end whatever the budget, and slowly."""

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        if problem.map.height > 100:
            time.sleep(testing.TIME_BUDGET.seconds + testing.TIME_TOLERANCE_S + 0.3)
        return super().solve(problem, Budget(), seed)


@dataclass(frozen=True)
class FalselyComplete(BreadthFirst):
    """Claims complete but gives up without proving anything."""

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        result = super().solve(problem, budget, seed)
        if result.status is Status.INFEASIBLE:
            return Result(Status.EXHAUSTED, trace=result.trace)
        return result


@dataclass(frozen=True)
class FalselyOptimal(BreadthFirst):
    """Claims optimal, but fewest moves is not the shortest length on 8-connected grids."""

    capabilities: ClassVar[Capabilities] = Capabilities(
        complete=True, optimal=True, stochastic=False
    )

    prefer_diagonals: bool = True


@dataclass(frozen=True)
class EmptyAtGoal(BreadthFirst):
    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        if problem.start == problem.goal:
            return Result(Status.EXHAUSTED, trace=Trace([0], [0.0], [np.inf]))
        return super().solve(problem, budget, seed)


@dataclass(frozen=True)
class RisingCost(BreadthFirst):
    """Reports a best cost that gets worse."""

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        result = super().solve(problem, budget, seed)
        cost = float(result.trace.best_cost[-1])
        trace = Trace([1, 2], [0.0, 0.0], [cost - 1.0, cost])
        return Result(result.status, result.path, trace, result.stats)


@dataclass(frozen=True)
class RaggedTrace(BreadthFirst):
    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        result = super().solve(problem, budget, seed)
        trace = Trace([1, 2], [0.0], [1.0, 1.0])
        return Result(result.status, result.path, trace, result.stats)


@dataclass(frozen=True)
class EmptyTrace(BreadthFirst):
    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        result = super().solve(problem, budget, seed)
        return Result(result.status, result.path, Trace(), result.stats)


@dataclass(frozen=True)
class OverCounts(BreadthFirst):
    """Honours the iteration budget but reports ten times as many iterations."""

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        result = super().solve(problem, budget, seed)
        trace = Trace(result.trace.iteration * 10, result.trace.seconds, result.trace.best_cost)
        return Result(result.status, result.path, trace, result.stats)


@dataclass(frozen=True)
class ListStats(BreadthFirst):
    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        result = super().solve(problem, budget, seed)
        return Result(result.status, result.path, result.trace, {"visited": [1, 2, 3]})


@dataclass(frozen=True)
class DropsItsCounter(BreadthFirst):
    """Declares the work counter `frontier_peak` and leaves it out of its stats."""

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        result = super().solve(problem, budget, seed)
        stats = {k: v for k, v in result.stats.items() if k != "frontier_peak"}
        return Result(result.status, result.path, result.trace, stats)


@dataclass(frozen=True)
class HalfCounts(BreadthFirst):
    """Reports its integer `cells_seen_again` as a fraction."""

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        result = super().solve(problem, budget, seed)
        stats = dict(result.stats) | {"cells_seen_again": result.stats["cells_seen_again"] + 0.5}
        return Result(result.status, result.path, result.trace, stats)


@dataclass(frozen=True)
class DeclaresTwice(BreadthFirst):
    metrics: ClassVar[tuple] = (*BreadthFirst.metrics, BreadthFirst.metrics[0])


@dataclass(frozen=True)
class UnknownStanding(BreadthFirst):
    standing: ClassVar[Any] = "champion"


@dataclass(frozen=True)
class MutatesMap(BreadthFirst):
    """Blocks a free cell: the map's array cannot be made writable, so it swaps in its own."""

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        blocked = problem.map.blocked.copy()  # writable
        blocked[problem.map.height - 1, 0] = True
        problem.map._blocked = blocked
        return super().solve(problem, budget, seed)


@dataclass(frozen=True)
class MovesGoal(BreadthFirst):
    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        result = super().solve(problem, budget, seed)
        object.__setattr__(problem, "goal", problem.start)
        return result


@dataclass(frozen=True)
class NeedsArgument(BreadthFirst):
    depth: int = field(kw_only=True)


@dataclass(frozen=True)
class Unpicklable(BreadthFirst):
    key: Callable = field(default=lambda cell: cell)


class NotADataclass(Planner):
    capabilities: ClassVar[Capabilities] = BreadthFirst.capabilities

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        return BreadthFirst().solve(problem, budget, seed)


@dataclass
class NotFrozen(Planner):
    capabilities: ClassVar[Capabilities] = BreadthFirst.capabilities
    prefer_diagonals: bool = False

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        return BreadthFirst(self.prefer_diagonals).solve(problem, budget, seed)


@dataclass(frozen=True)
class NoCapabilities(BreadthFirst):
    capabilities: ClassVar[Any] = {"complete": True}


@dataclass(frozen=True)
class ReturnsTuple(BreadthFirst):
    def solve(self, problem: Problem, budget: Budget, seed: int) -> Any:
        return ("solved", [problem.start, problem.goal])


BROKEN = [
    # (planner or class, the check that must fail, words its message must contain)
    (ThroughWalls(), "valid_paths", "meets a blocked cell"),
    (CornerCutter(), "valid_paths", "[4.0, 4.0] -> [5.0, 5.0] meets a blocked cell"),
    (IgnoresConnectivity(), "valid_paths", "is not a legal move (4-connected)"),
    (WrongStart(), "valid_paths", "not at the start"),
    (NeverSolves(), "solves_open_maps", "exhausted"),
    (NeverSolves(), "valid_paths", "solved none"),
    (Remembers(), "no_state_between_runs", "changed the result"),
    (Remembers(), "same_seed_same_result", "same seed, different result"),
    (GlobalRandom(), "same_seed_same_result", "differ"),
    (SeedDependent(), "seed_ignored_when_deterministic", "claims stochastic=False"),
    (IgnoresBudgets(), "time_budget", "took"),
    (IgnoresBudgets(), "iteration_budget", "under a budget of 5"),
    (FalselyComplete(), "unreachable_goal", "claims complete"),
    (FalselyOptimal(), "optimal_cost", "optimum"),
    (EmptyAtGoal(), "start_equals_goal", "expected solved"),
    (RisingCost(), "trace_well_formed", "best_cost increases"),
    (RaggedTrace(), "trace_well_formed", "unequal length"),
    (EmptyTrace(), "trace_well_formed", "does not end with a finite best_cost"),
    (EmptyTrace(), "iteration_budget", "empty trace"),
    (OverCounts(), "iteration_budget", "trace ends at iteration 50"),
    (ListStats(), "stats_are_numbers", "visited"),
    (DropsItsCounter(), "declared_metrics", "work metrics ['frontier_peak'] but its stats lack"),
    (HalfCounts(), "declared_metrics", "declared integer, not a whole number"),
    (DeclaresTwice(), "declared_metrics", "a metric is declared twice"),
    (UnknownStanding(), "declared_metrics", "standing must be one of"),
    (MutatesMap(), "problem_not_mutated", "writeable"),
    (MovesGoal(), "problem_not_mutated", "fields changed"),
    (NeedsArgument, "constructible_with_defaults", "default parameters raised TypeError"),
    (Unpicklable(), "picklable", "does not pickle"),
    (NotADataclass(), "frozen_dataclass", "must be a @dataclass(frozen=True)"),
    (NotFrozen(), "frozen_dataclass", "not frozen"),
    (NoCapabilities(), "solves_open_maps", "must be an antbench.planners.api.Capabilities"),
    (ReturnsTuple(), "solves_open_maps", "must return a antbench.planners.api.Result"),
]


@pytest.mark.parametrize(
    ("planner", "check", "words"),
    BROKEN,
    ids=[f"{testing.label(p)}-{c}" for p, c, _ in BROKEN],
)
def test_check_catches_broken_planner(planner, check, words):
    with pytest.raises(AssertionError, match=re.escape(words)) as caught:
        testing.all_checks()[check](planner)
    assert testing.label(planner) in str(caught.value)


def test_check_planner_collects_failures_by_name():
    failures = testing.check_planner(
        ThroughWalls(), checks=["valid_paths", "frozen_dataclass", "optimal_cost"]
    )
    assert set(failures) == {"valid_paths"}
    assert "meets a blocked cell" in failures["valid_paths"]


def test_check_planner_reports_unexpected_errors():
    failures = testing.check_planner(ReturnsTuple(), checks=["picklable"])
    assert "picklable" in failures


def test_not_applicable_checks_skip_under_pytest():
    decorator = testing.parametrize_with_checks([BreadthFirst()])
    (argnames, pairs), kwargs = decorator.args, decorator.kwargs
    assert argnames == "planner, check"
    assert len(pairs) == len(testing.all_checks())
    assert kwargs["ids"][0] == "example-bfs-constructible_with_defaults"
    optimal = next(check for _, check in pairs if check.name == "optimal_cost")
    with pytest.raises(pytest.skip.Exception, match="does not claim optimal"):
        optimal(BreadthFirst())


def test_ids_show_changed_parameters():
    changed = BreadthFirst(prefer_diagonals=True)
    assert testing.label(changed) == "example-bfs(prefer_diagonals=True)"
    assert testing.label(ThroughWalls()) == "ThroughWalls"
    assert testing.label("astar") == "astar"
    assert testing.label(BreadthFirst) == "example-bfs"


def test_unimportable_planner_fails_instead_of_vanishing(monkeypatch, tmp_path):
    import importlib.metadata as md

    class Fake(md.Distribution):
        def read_text(self, filename):
            return {
                "METADATA": "Metadata-Version: 2.1\nName: ghost-plugin\nVersion: 9.9\n",
                "entry_points.txt": "[antbench.planners]\nghost = ghost_plugin_missing:Ghost\n",
            }.get(filename)

        def locate_file(self, path):
            return tmp_path / path

    monkeypatch.setattr(registry, "_distributions", lambda: [Fake()])
    registry.refresh()
    try:
        assert [i.name for i in registry.discover()] == ["ghost"]
        with pytest.raises(PluginImportError, match=r"ghost-plugin 9\.9"):
            testing.check_solves_open_maps("ghost")
    finally:
        monkeypatch.undo()
        registry.refresh()
