"""The harness's verdict on one planner answer: validity, success and every catalogue metric.

The last step of the one trial sequence (`antbench.benchmarks.sequence`) that `antbench run` runs
in the worker and `antbench plan` in its process, so that a path is judged and measured the same
way wherever it ran. The planner's own word (its cost, its counters) decides
nothing here: validity comes from `antbench.maps.validation.invalid_reason` on the harness's copy of
the map and query, the numbers from `antbench.results.catalogue`: the harness's own, and the
counters and diagnostics the planner's class declares (`Planner.metrics`), read from its `stats`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from antbench.maps.grid import Cell, GridMap
from antbench.results.catalogue import Observation, catalogue_for, evaluate


@dataclass(frozen=True)
class Verdict:
    """`valid` is None when there is no path to judge; `metrics` holds only numbers that exist."""

    valid: bool | None
    invalid_reason: str | None
    success: bool
    metrics: dict[str, float]


def judge(
    grid: GridMap,
    start: Cell,
    goal: Cell,
    *,
    optimal_cost: float | None,
    path: Any,
    solved: bool,
    continuous: bool,
    anyangle_cost: float | None = None,
    postprocess: str | None = None,
    trace: Any = None,
    stats: Mapping[str, float] | None = None,
    runtime_s: float | None = None,
    cpu_s: float | None = None,
    peak_rss_mb: float | None = None,
    setup_s: float | None = None,
    invalid_because: str | None = None,
    planner_class: type | None = None,
) -> Verdict:
    """Judge `path` as the answer to start -> goal on `grid` and measure it.

    Success needs both: the planner said SOLVED and the harness found the path valid. A grid
    planner (`continuous=False`) must also move cell to cell by legal moves. `optimal_cost` is the
    grid optimum, `anyangle_cost` the any-angle one (None: unknown); `postprocess` names the
    suite's post-processing step (`antbench.maps.smoothing`), applied to a valid path and checked
    by the same rule. `invalid_because` is a reason found before the path is looked at (the
    planner changed what it was handed, the path was too long to measure): the trial is invalid
    with that reason whatever the path. `planner_class` is the planner's class: the metrics it
    declares (`Planner.metrics`) are measured too, from `stats`.
    """
    from antbench.maps.validation import invalid_reason

    points = np.asarray(path, dtype=np.float64) if path is not None else np.zeros((0, 2))
    smoothed = None
    if points.size == 0:
        valid, reason = None, None
        points = None
    else:
        reason = invalid_reason(grid, points, start, goal, grid_moves=not continuous)
        valid = reason is None
    if invalid_because is not None:
        valid, reason = False, invalid_because
    if valid and postprocess is not None:
        smoothed = _postprocessed(grid, start, goal, points, postprocess)
    success = bool(solved and valid)
    observation = Observation(
        grid=grid,
        start=start,
        goal=goal,
        optimal_cost=optimal_cost,
        anyangle_cost=anyangle_cost,
        path=points,
        smoothed_path=smoothed,
        valid=valid,
        invalid_reason=reason,
        success=success,
        continuous=continuous,
        trace=trace,
        stats=stats,
        runtime_s=runtime_s,
        cpu_s=cpu_s,
        peak_rss_mb=peak_rss_mb,
        setup_s=setup_s,
    )
    metrics = list(catalogue_for([planner_class]).values()) if planner_class is not None else None
    return Verdict(valid, reason, success, evaluate(observation, metrics))


def _postprocessed(grid: GridMap, start: Cell, goal: Cell, path: np.ndarray, step: str) -> Any:
    """The valid `path` after post-processing, judged by the same exact segment rule."""
    from antbench.maps.smoothing import postprocess
    from antbench.maps.validation import invalid_reason

    smoothed = postprocess(step, grid, path)
    reason = invalid_reason(grid, smoothed, start, goal, grid_moves=False)
    if reason is not None:  # a shortcut only keeps clear segments: this is a harness bug
        raise RuntimeError(f"the {step!r} post-processing made the path invalid: {reason}")
    return smoothed


def unmeasured(
    *,
    runtime_s: float | None = None,
    cpu_s: float | None = None,
    peak_rss_mb: float | None = None,
    setup_s: float | None = None,
) -> dict[str, float]:
    """The metrics of a trial that produced no answer (error, timeout, crash): its costs only."""
    observation = Observation(
        grid=None,
        start=(0, 0),
        goal=(0, 0),
        optimal_cost=None,
        path=None,
        valid=None,
        runtime_s=runtime_s,
        cpu_s=cpu_s,
        peak_rss_mb=peak_rss_mb,
        setup_s=setup_s,
    )
    return evaluate(observation, strict=False)
