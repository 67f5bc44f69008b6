"""One trial sequence (`antbench.benchmarks.sequence`): the steps in their order, a failed step
named, and `antbench plan` and a worker of `antbench run` judging one answer the same way."""

from __future__ import annotations

import json
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

import pytest

sys.path.insert(0, str(Path(__file__).parent / "plugins"))
from harness_support import parse_trusted
from test_layers import import_graph

from antbench.benchmarks import sequence
from antbench.benchmarks.cli import main
from antbench.benchmarks.execute import run_trial
from antbench.benchmarks.sequence import SOLVE, TAKE_BACK, Observer, Query, run_sequence
from antbench.maps.grid import GridMap
from antbench.planners.api import Budget, Capabilities, Planner, Problem, Result, Status
from antbench.results.arrays import decode_path

EVENTS: list[str] = []


@dataclass(frozen=True)
class Recording(Planner):
    """Notes each solve (the warm-up's and the timed one) in EVENTS; answers a straight line."""

    name: ClassVar[str] = "test-recording"
    capabilities: ClassVar[Capabilities] = Capabilities(continuous=True, stochastic=False)

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        EVENTS.append(f"solve {problem.name}")
        return Result(Status.SOLVED, path=[problem.start, problem.goal], stats={"calls": 1})


@dataclass(frozen=True)
class NotAResult(Planner):
    name: ClassVar[str] = "test-not-a-result"
    capabilities: ClassVar[Capabilities] = Capabilities(stochastic=False)

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        return {"path": []}  # type: ignore[return-value]


@dataclass(frozen=True)
class Exits(Planner):
    name: ClassVar[str] = "test-exits"
    capabilities: ClassVar[Capabilities] = Capabilities(stochastic=False)

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        raise SystemExit(5)


class Noting(Observer):
    def warming(self, planner) -> None:
        EVENTS.append("warming")

    def solving(self) -> None:
        EVENTS.append("solving")

    def solved(self, timing, answer=None) -> float | None:
        EVENTS.append("solved")
        return 12.5

    def measuring(self, result, timing, peak_rss_mb) -> None:
        EVENTS.append(f"measuring {peak_rss_mb}")


def open_query() -> Query:
    import numpy as np

    grid = GridMap(np.zeros((3, 6), dtype=bool), name="open")
    return Query(grid, (0, 0), (2, 5), optimal_cost=5.828, anyangle_cost=5.385, name="open")


def test_the_steps_run_in_order_and_the_judge_has_the_last_word():
    EVENTS.clear()
    outcome = run_sequence(Recording(), open_query(), Budget(iterations=1), 0, Noting())
    assert EVENTS == [
        "warming",
        "solve warm-up",  # the warm-up: before the clock, on its own tiny map
        "solving",
        "solve open",  # the timed solve, on the planner's own copy of the query
        "solved",
        "measuring 12.5",
    ]
    assert outcome.failed_at is None and outcome.measured
    verdict = outcome.verdict
    assert verdict.valid and verdict.success
    assert verdict.metrics["length"] == pytest.approx(5.385, abs=1e-3)
    assert verdict.metrics["peak_rss_mb"] == 12.5 and verdict.metrics["setup_s"] > 0
    assert verdict.metrics["runtime_s"] == outcome.timing.wall_s
    assert verdict.metrics["cpu_s"] == outcome.timing.cpu_s
    EVENTS.clear()
    again = run_sequence(Recording(), open_query(), Budget(iterations=1), 0, Noting())
    assert "warming" not in EVENTS and again.setup_s == 0.0  # warm once per process


@pytest.mark.parametrize(
    ("planner", "step", "error"),
    [(Exits(), SOLVE, SystemExit), (NotAResult(), TAKE_BACK, TypeError)],
    ids=["exits-in-solve", "answers-a-dict"],
)
def test_a_failed_step_is_named_with_its_costs_only(planner, step, error):
    outcome = run_sequence(planner, open_query(), Budget(iterations=1), 0)
    assert outcome.failed_at == step and isinstance(outcome.error, error)
    assert outcome.verdict.valid is None and not outcome.verdict.success
    assert set(outcome.verdict.metrics) == {"runtime_s", "setup_s"}


def test_a_path_too_long_to_measure_is_invalid_in_plan_as_in_a_worker(capsys, monkeypatch):
    """The bound on path points is a step of the sequence, so `plan` has it too."""
    monkeypatch.setattr(sequence, "MAX_PATH_POINTS", 1)
    code = main(["plan", "paper-style-20a", "--planner", "astar", "--json"])
    report = json.loads(capsys.readouterr().out)
    assert code == 1 and report["valid"] is False
    assert "more than the harness measures (1)" in report["invalid_reason"]


def test_plan_and_a_worker_give_one_answer_the_same_verdict(capsys):
    """The colony on one query and seed, through `antbench plan` and through `run_trial`: the
    same path, status, validity and every metric but the clocks."""
    suite = parse_trusted(
        'name = "same"\nseeds = [7]\n[[maps]]\npreset = "trap-20"\n'
        '[[planners]]\nplanner = "aco-modified"\nbudget = { iterations = 15 }\n'
    )
    (trial,) = suite.trials()
    row = run_trial(trial)
    argv = ["plan", "trap-20", "--planner", "aco-modified", "--seed", "7"]
    assert main([*argv, "--budget-iterations", "15", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    clocks = {"runtime_s", "cpu_s", "setup_s", "peak_rss_mb", "time_first_s", "time_best_s"}
    assert row["status"] == report["status"] == "solved"
    assert bool(row["valid"]) == report["valid"] and bool(row["success"]) == report["success"]
    assert decode_path(row["path"]).tolist() == report["path"]
    assert {k: v for k, v in row["metrics"].items() if k not in clocks} == {
        k: v for k, v in report["metrics"].items() if k not in clocks
    }
    assert set(report["metrics"]) | {"peak_rss_mb"} == set(row["metrics"])  # plan has no worker


def test_plan_and_the_worker_run_the_steps_through_the_sequence_only():
    """Neither `plan` nor the worker calls the hand-over, warm-up or judge itself."""
    graph = import_graph()
    steps = {
        "antbench.benchmarks.handover",
        "antbench.benchmarks.warmup",
        "antbench.benchmarks.judge",
    }
    plan = "antbench.benchmarks.cli.plan_cmd"
    assert graph.has_edge(plan, "antbench.benchmarks.sequence")
    assert steps.isdisjoint(graph.successors(plan))
    worker = set(graph.successors("antbench.benchmarks.execute"))
    assert "antbench.benchmarks.sequence" in worker
    assert worker.isdisjoint(steps - {"antbench.benchmarks.judge"})  # judge: failure rows' costs
