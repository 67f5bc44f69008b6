"""A plugin module that imports in the process that reads the suite but calls sys.exit when a
worker process imports it (to unpickle a trial's planner)."""

from __future__ import annotations

import multiprocessing
import sys
from dataclasses import dataclass
from typing import ClassVar

from antbench.planners.api import Budget, Planner, Problem, Result, Status

if multiprocessing.parent_process() is not None:
    sys.exit(5)


@dataclass(frozen=True)
class ExitsInWorker(Planner):
    name: ClassVar[str] = "hostile-exits-in-worker"

    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        return Result(Status.EXHAUSTED)
