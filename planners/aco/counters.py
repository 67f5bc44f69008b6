"""What a colony run reports in `Result.stats`, declared once: each kernel counter and the metrics.

The compiled loop (`antbench.planners.aco.kernel`) counts into an int64 array; the counter named
`x` here is `stats[kernel.X]` (its index constant, the name in capitals), and
`antbench.planners.aco.engine` builds the stats dict from this list. The counters that are also
metrics of a trial carry their `MetricSpec`: the harness stores them, the report's tables and the
exports show them (docs/metrics.md, "Work counters" and "Mechanism diagnostics"). Light on
purpose (no numpy, no numba): the planner classes declare `METRICS` at import.
"""

from __future__ import annotations

from dataclasses import dataclass

from antbench.planners.api import MetricSpec

ANT_STEPS = MetricSpec(
    "ant_steps",
    "Ant steps",
    description="ant moves and steps back over the whole run (ACO)",
    better="lower",
    integer=True,
    paired=True,
    role="work",
)
ANTS_DIED = MetricSpec(
    "ants_died",
    "Ants died",
    description="walks that ended with no move left and no step back (ACO)",
    integer=True,
)
DEATH_RATE = MetricSpec(
    "death_rate", "Death rate", "fraction", "ants that died / ants walked, whole run (ACO)"
)
FIRST_DEATH_RATE = MetricSpec(
    "first_death_rate",
    "First-iteration death rate",
    "fraction",
    "ants that died / ants walked in the first iteration (ACO)",
)
BACKTRACKS = MetricSpec(
    "backtracks",
    "Steps back",
    description="steps back out of dead ends over the whole run (ACO)",
    integer=True,
)
MARKS_PLACED = MetricSpec(
    "marks_placed",
    "Marks placed",
    description='"not to go" marks placed over the run (ACO)',
    integer=True,
)
CELLS_MARKED = MetricSpec(
    "cells_marked",
    "Cells marked at end",
    description='cells still marked "not to go" at the end of the run (ACO)',
    integer=True,
)
STAGNATION_ITERATION = MetricSpec(
    "stagnation_iteration",
    "Stagnation iteration",
    description="first iteration in which every ant that reached the goal (two or more) took "
    "one path; absent if never (ACO)",
    integer=True,
)
WALKS_CUT = MetricSpec(
    "walks_cut",
    "Walks cut",
    description="walks ended by the step cap `max_steps` (ACO; the scaled rule's cap: 64 x the "
    "start-goal moves)",
    integer=True,
)
STOPPED_BY_TIME = MetricSpec(
    "stopped_by_time",
    "Stopped by the clock",
    description="1 when the time budget ended the run before its iterations did (ACO)",
    integer=True,
)


BRANCHING_MIN = MetricSpec(
    "branching_min",
    "Lowest branching",
    "branches",
    "the lowest lambda-branching factor (lambda 0.05) on the best path over the run's iterations; "
    "1 = one branch stands out at every cell, converged (ACO)",
)
BRANCHING_FINAL = MetricSpec(
    "branching_final",
    "Final branching",
    "branches",
    "the lambda-branching factor (lambda 0.05) on the returned path after the last iteration (ACO)",
)


@dataclass(frozen=True)
class Counter:
    """One entry of the kernel's `stats` array, reported under `name`."""

    name: str
    metric: MetricSpec | None = None  # also a metric of the trial
    absent_when_zero: bool = False  # 0 means "never happened": the stat is left out

    @property
    def kernel_index_name(self) -> str:
        """The kernel's constant holding this counter's index in `stats`."""
        return self.name.upper()


COUNTERS: tuple[Counter, ...] = (
    Counter("ant_steps", ANT_STEPS),
    Counter("iterations_run"),
    Counter("iteration_of_best"),
    Counter("dead_ends"),
    Counter("ants_died", ANTS_DIED),
    Counter("backtracks", BACKTRACKS),
    Counter("marks_placed", MARKS_PLACED),
    Counter("cells_marked", CELLS_MARKED),
    Counter("random_moves"),
    Counter("roulette_moves"),
    Counter("greedy_moves"),
    Counter("ants_at_goal"),
    Counter("walks_cut", WALKS_CUT),
    Counter("renormalisations"),
    Counter("stopped_by_time", STOPPED_BY_TIME),
    Counter("reinitialisations"),
    Counter("stagnation_iteration", STAGNATION_ITERATION, absent_when_zero=True),
)

# The metrics of a colony's trials, in the order the report shows them: the work counter, the
# mechanism diagnostics (the two death rates and the two branching factors are worked out by the
# engine from the counters and the trace; docs/aco.md, "The lambda-branching factor"), then what
# ended a run's walks or the run itself (the step cap, the clock; docs/aco.md, "Scale").
METRICS: tuple[MetricSpec, ...] = (
    ANT_STEPS,
    FIRST_DEATH_RATE,
    DEATH_RATE,
    ANTS_DIED,
    BACKTRACKS,
    MARKS_PLACED,
    CELLS_MARKED,
    STAGNATION_ITERATION,
    BRANCHING_MIN,
    BRANCHING_FINAL,
    WALKS_CUT,
    STOPPED_BY_TIME,
)
