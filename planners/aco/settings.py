"""What the colony engine needs of a planner's parameters, as plain values: the record between
`configs` (the planners, which build it once when a planner is made) and `engine` (which runs it).

The engine knows this record, never the planner classes, so neither module imports the other's
types (`configs` imports `engine` only to call it, inside `solve`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

# What "no limit" is to the kernel for a count (a walk's steps back, its length).
UNLIMITED = 1 << 62


@dataclass(frozen=True)
class ColonySettings:
    """The kernel's parameter fields and what the per-map setup needs.

    `kernel` holds every field of `kernel.ColonyRun` that depends on the parameters alone (ants,
    alpha, keep, the mechanisms' switches and codes, ...), in the Python type the compiled loop
    was compiled for; the engine adds the map's tables, the query, the budget's iteration count
    and the outputs.
    """

    kernel: Mapping[str, Any]
    iterations: int  # the planner's own count; a Budget's iterations can lower it
    heuristic: str  # tables.heuristic_weight's kind: "goal" or "step"
    beta: float
    turning_operator: tuple[float, ...] | None
    stage_bounds: tuple[float, float]  # fractions of the run's iterations
    stage_by_time: bool = False  # stage_clock "budget": also fractions of a time budget
    goal_distance: float = 0.5  # how far the goal counts from itself in the "goal" heuristic
    # the variants' hooks set by parameters (`hooks.PARAMETER_HOOKS`: name -> value), off if absent
    hooks: Mapping[str, Any] = field(default_factory=dict)
    scaled: bool = False  # budget_rule "scaled": iterations and the walk cap from the query
    max_steps_set: bool = False  # max_steps given: the scaled rule keeps it
