"""What the harness hands a planner and takes back, and the check that it left the problem be.

The planner gets a `Problem` on a map of its own: a separate `GridMap` whose cells are `sealed`
(they cannot be made writable). The harness keeps its own copy of the map, start, goal and optimum,
judges the returned path against that copy only, and computes every key before `solve`. After
`solve`, `Handover.changes()` compares what the planner was handed (and the harness's own copy)
with fingerprints taken before: a planner that changed anything, by whatever trick, gets an
invalid trial with the reason. `taken_back(result)` reads the answer once into a plain `Result`,
so what is judged is what is stored. Steps of the one trial sequence
(`antbench.benchmarks.sequence`), which the worker and `antbench plan` both run.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from typing import Any

import numpy as np

from antbench.maps.grid import Cell, GridMap
from antbench.planners.api import Problem, Result, Trace
from antbench.results.values import capped


def cells_digest(grid: Any) -> str:
    """sha1 of a map's cells, shape and motion model, read afresh (never a cached key)."""
    blocked = grid._blocked  # the array itself: a planner may have replaced the attribute
    motion = grid.motion
    digest = hashlib.sha1(np.ascontiguousarray(blocked, dtype=bool).data)
    digest.update(f"{blocked.shape}|{motion.connectivity}|{motion.corner_cutting}".encode())
    return digest.hexdigest()


def _fingerprint(problem: Any) -> tuple[Any, ...]:
    """Everything about a Problem a planner could change, as comparable plain values."""
    grid = problem.map
    if not isinstance(grid, GridMap):
        return (type(grid).__name__,)
    return (
        cells_digest(grid),
        grid.name,
        problem.start,
        problem.goal,
        problem.optimal_cost,
        problem.name,
    )


_FIELDS = ("the map's cells or motion model", "the map's name", "start", "goal", "optimum", "name")


@dataclass(frozen=True)
class Handover:
    """The planner's own Problem, and fingerprints of it and of the harness's copy."""

    problem: Problem
    harness_map: GridMap
    before: tuple[Any, ...]
    harness_before: str

    @classmethod
    def of(
        cls,
        grid: GridMap,
        start: Cell,
        goal: Cell,
        *,
        optimal_cost: float | None,
        name: str = "",
    ) -> Handover:
        """A Problem on a fresh copy of `grid` (the harness keeps `grid`)."""
        own = GridMap(grid.blocked, name=grid.name, motion=grid.motion)
        problem = Problem(own, start, goal, optimal_cost=optimal_cost, name=name)
        return cls(problem, grid, _fingerprint(problem), cells_digest(grid))

    def changes(self) -> str | None:
        """None when the planner left everything as handed over, else a one-line reason."""
        try:
            after = _fingerprint(self.problem)
            harness_after = cells_digest(self.harness_map)
        except Exception as error:  # attributes deleted or replaced by something unreadable
            return f"the planner changed the problem it was handed ({type(error).__name__})"
        if harness_after != self.harness_before:
            return "the planner changed the harness's own copy of the map"
        if len(after) != len(self.before):
            return "the planner replaced the map it was handed"
        changed = [f for f, a, b in zip(_FIELDS, self.before, after, strict=True) if a != b]
        if not changed:
            return None
        return f"the planner changed what it was handed: {', '.join(changed)}"


def taken_back(result: Any) -> Result:
    """The planner's answer as a plain `Result` of copies, each field read once.

    A `Result` subclass (or a trace) whose properties answer differently each time they are read
    could otherwise show the judge one path and the store another. Raises TypeError or ValueError
    for an answer that is not a readable Result.
    """
    if not isinstance(result, Result):
        raise TypeError(
            f"solve returned {type(result).__name__}, not an antbench.planners.api.Result"
        )
    trace = result.trace
    if not isinstance(trace, Trace):
        raise TypeError(f"the Result's trace is a {type(trace).__name__}, not a Trace")
    plain_trace = Trace(
        iteration=np.array(trace.iteration),
        seconds=np.array(trace.seconds),
        best_cost=np.array(trace.best_cost),
        extra={str(k): np.array(v) for k, v in dict(trace.extra).items()},
    )
    return Result(
        result.status,
        path=np.array(result.path, dtype=np.float64),
        trace=plain_trace,
        stats=dict(result.stats),
        message=_message(result.message),
        extras={str(k): np.array(v) for k, v in dict(getattr(result, "extras", {})).items()},
    )


def _message(message: Any) -> str:
    """The planner's message as a plain str, capped (a str is not copied whole to be cut)."""
    return capped(str.__str__(message) if isinstance(message, str) else str(message))
