"""The warm-up: each planner class runs once on a tiny map before it is timed, and a numba compile
says on stderr what it is doing."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import ClassVar

import numba
import numpy as np

from antbench.benchmarks import warmup
from antbench.planners.api import Budget, Planner, Problem, Result, Status


@dataclass(frozen=True)
class Counting(Planner):
    name: ClassVar[str] = "test-counting"
    seen: ClassVar[list] = []

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        Counting.seen.append((problem.name, problem.map.shape, budget.iterations, seed))
        return Result(Status.EXHAUSTED)


@dataclass(frozen=True)
class Broken(Planner):
    name: ClassVar[str] = "test-broken"

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        raise SystemExit(9)


def test_each_class_is_warmed_once_per_process_on_a_tiny_open_map():
    Counting.seen.clear()
    first = warmup.ensure_warm(Counting())
    assert first > 0 and warmup.is_warm(Counting())
    assert warmup.ensure_warm(Counting()) == 0.0  # another instance of a warm class
    assert Counting.seen == [("warm-up", (4, 4), 2, 0)]
    assert not warmup.warm_problem().map.blocked.any()


def test_a_planner_that_fails_its_warm_up_is_left_to_fail_its_trial():
    assert warmup.ensure_warm(Broken()) >= 0.0  # SystemExit swallowed: the trial will say
    assert warmup.is_warm(Broken())  # and it is not tried again


def test_a_numba_compile_is_announced_while_it_runs():
    notes: list[str] = []

    @numba.njit(cache=False)
    def fresh(x):  # compiled on its first call, in this process
        return np.sum(x * 2.0)

    with warmup.announcing_compiles(notes.append, after_s=0.0):
        fresh(np.arange(3.0))
    assert len(notes) == 1
    assert "compiling" in notes[0] and "fresh" in notes[0] and "with numba" in notes[0]
    with warmup.announcing_compiles(notes.append, after_s=0.0):
        fresh(np.arange(3.0))  # compiled already: silent
    assert len(notes) == 1


def test_a_short_compile_stays_silent():
    notes: list[str] = []

    @numba.njit(cache=False)
    def tiny(x):
        return x + 1

    with warmup.announcing_compiles(notes.append, after_s=60.0):
        tiny(1)
    time.sleep(0.01)
    assert notes == []
