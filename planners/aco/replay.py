"""The colony's best path at chosen iterations, by running the same colony again for fewer.

A colony run is a deterministic function of its parameters, map, query and seed (docs/aco.md,
"Budget, randomness, memory"), and iteration k of a run does not depend on how many iterations
follow it, except through the stage bounds (a fraction of the run's iteration count). Running the
same colony for k iterations, with the stage bounds re-expressed so that they fall on the same
iterations, therefore replays the first k iterations of the stored run exactly: its best path is
the run's best path after k iterations. A caller checks that by comparing the replay's best length
with the stored trace's at k (`antbench.report.figures.frames`), so a changed kernel or another
machine's arithmetic shows as a mismatch, never as a wrong picture.

This costs the sum of the frame iterations once per drawn run, at report time, instead of storing
paths in every trial.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable

from antbench.planners.aco.configs import ColonyPlanner
from antbench.planners.api import Budget, Problem, Result


def run_iterations(planner: ColonyPlanner, budget_iterations: int | None) -> int:
    """The iteration count a run of `planner` under that budget was given."""
    total = int(planner.iterations)
    return total if budget_iterations is None else min(total, int(budget_iterations))


def prefix_planner(planner: ColonyPlanner, total: int, k: int) -> ColonyPlanner:
    """`planner` for k iterations with its stage bounds on the same iterations as in a run of
    `total` (a bound beyond k is put at k: never reached, as in the first k of the long run)."""
    early, late = planner.stage_bounds
    early_end, late_start = round(early * total), round(late * total)
    bounds = (min(1.0, early_end / k), min(1.0, late_start / k))
    return dataclasses.replace(planner, iterations=k, stage_bounds=bounds)


def replay(
    planner: ColonyPlanner,
    problem: Problem,
    seed: int,
    iterations: Iterable[int],
    budget_iterations: int | None = None,
) -> dict[int, Result]:
    """k -> the result of the run's first k iterations, for every k below the run's count."""
    total = run_iterations(planner, budget_iterations)
    out = {}
    for k in sorted(set(iterations)):
        if 1 <= k < total:
            out[k] = prefix_planner(planner, total, k).solve(problem, Budget(iterations=k), seed)
    return out
