"""How closely each planner keeps to a time budget, measured from the start of solve.

Run: `pytest benchmarks/speed/test_budget_speed.py` (plain `pytest` does not collect it; with
`--benchmark-disable` each body runs once). Each planner is warmed first, as the harness warms it
(`antbench.benchmarks.warmup.ensure_warm`), and its budget's clock is started as `solve` begins
(`Budget.started()`), so the wall time of `solve` minus the budget is the overshoot the harness
records. The bound: one slice of the planner's own loop (the longest gap between two of its trace
rows: one colony iteration, one OMPL slice) plus 20 ms for returning. `extra_info` has the
overshoot and the slice. A* is left out: its graph build is not bounded by the budget yet
(issue 14). Figures: docs/harness.md, "Time budgets".
"""

from __future__ import annotations

import time

import numpy as np
import pytest

from antbench.benchmarks.warmup import ensure_warm
from antbench.maps.presets import load
from antbench.planners import registry
from antbench.planners.api import Budget, Problem

BUDGET_S = 0.5
RETURN_S = 0.02
CASES = {
    # planner name -> parameters that make it use the whole budget (never stop on its own first)
    "aco-classic": {"iterations": 1_000_000},
    "aco-modified": {"iterations": 1_000_000},
    "rrtstar": {},
    "informed-rrtstar": {},
    "prmstar": {},
    "bitstar": {},
}


@pytest.fixture(scope="module")
def problem() -> Problem:
    loaded = load("paper-style-20a")
    return Problem(loaded.map, loaded.default_start, loaded.default_goal, name="paper-style-20a")


@pytest.mark.parametrize("name", CASES)
def test_time_budget_is_kept_to_one_slice(benchmark, problem, name):
    planner = registry.make(name, **CASES[name])
    ensure_warm(planner, problem.map.motion)
    overshoots: list[float] = []
    slices: list[float] = []

    def timed() -> None:
        budget = Budget(seconds=BUDGET_S).started()
        started = time.perf_counter()
        result = planner.solve(problem, budget, len(overshoots))
        overshoots.append(time.perf_counter() - started - BUDGET_S)
        seconds = np.asarray(result.trace.seconds)
        slices.append(float(np.max(np.diff(seconds))) if len(seconds) > 1 else 0.0)

    benchmark.group = f"budget-{BUDGET_S:g}s"
    benchmark.pedantic(timed, rounds=3, iterations=1)
    worst = max(overshoots)
    benchmark.extra_info.update(
        overshoot_s=[round(x, 4) for x in overshoots], slice_s=[round(x, 4) for x in slices]
    )
    assert worst <= max(slices) + RETURN_S, (name, overshoots, slices)
