"""Test planners that declare metrics of their own, well and badly (tests/test_declared_metrics.py).

Loaded as `declaring:ClassName` with this folder on sys.path (tests/plugins/harness_support.py).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from misbehaving import Good

from antbench.planners.api import MetricSpec, Planner, Problem, Result

MOVES = MetricSpec(
    "moves", "Moves", "", "cells of the path, counted by the planner", better="lower",
    integer=True, summarised=True, paired=True, role="work",
)  # fmt: skip


@dataclass(frozen=True)
class Counting(Good):
    """Good's BFS, reporting the moves of its path as its own metric."""

    name: ClassVar[str] = "test-counting"
    family: ClassVar[str] = "test search"
    metrics: ClassVar[tuple[MetricSpec, ...]] = (MOVES,)

    def solve(self, problem: Problem, budget, seed: int) -> Result:
        result = super().solve(problem, budget, seed)
        stats = dict(result.stats) | {"moves": max(0, len(result.path) - 1)}
        return Result(result.status, result.path, result.trace, stats)


@dataclass(frozen=True)
class ClaimsLength(Good):
    """Declares a metric under a name the harness measures itself."""

    metrics: ClassVar[tuple[MetricSpec, ...]] = (MetricSpec("length", "My length"),)


@dataclass(frozen=True)
class OtherMoves(Good):
    """Declares `moves` another way than Counting."""

    metrics: ClassVar[tuple[MetricSpec, ...]] = (MetricSpec("moves", "Moves", better="higher"),)


@dataclass(frozen=True)
class NotASpec(Good):
    metrics: ClassVar[tuple] = ({"name": "moves"},)


def planner_classes() -> tuple[type[Planner], ...]:
    return Counting, ClaimsLength, OtherMoves, NotASpec
