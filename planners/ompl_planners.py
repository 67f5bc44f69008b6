"""OMPL's geometric planners (RRT* and its family) behind the antbench contract, on the same grids.

Each planner is a frozen dataclass of its OMPL parameters, each declared with the OMPL setter it
goes to (`target`) and applied through those typed setters, on one shared adapter
(`OMPLPlanner`). `ompl` is imported inside `solve`, never at import time: without
the wheel every other planner still works, and an OMPL planner returns `Status.FAILED` with a
message that says `pip install ompl`. See docs/ompl.md for what an iteration is, the default caps,
how faithful the trace is and what is reproducible.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

from antbench.maps.checks import SEED_MAX, is_whole
from antbench.planners._ompl_runtime import OMPLUnavailableError, load_ompl, seed_ompl
from antbench.planners.api import (
    Budget,
    Capabilities,
    MetricSpec,
    Planner,
    Problem,
    Result,
    Status,
    Trace,
)
from antbench.planners.parameters import param, parameters

if TYPE_CHECKING:  # `antbench planners` reads the classes without numpy
    import numpy as np

OMPL_CAPABILITIES = Capabilities(complete=False, optimal=False, continuous=True, stochastic=True)


SAMPLES = MetricSpec(
    "samples",
    "Samples",
    description="states sampled (RRT*-family iterations, PRM* milestones, BIT* batches x batch "
    "size)",
    better="lower",
    integer=True,
    paired=True,
    role="work",
)
MOTION_CHECKS = MetricSpec(
    "motion_checks",
    "Motion checks",
    description="segments checked by the exact motion validator",
    better="lower",
    integer=True,
    paired=True,
    role="work",
)


@dataclass(frozen=True)
class OMPLPlanner(Planner):
    """The shared adapter: builds the OMPL problem, runs it in slices, turns it into a Result.

    A field declared with a `target` is handed to that OMPL setter (`_configure`).
    """

    simplify: bool = param(False, "run OMPL's path simplifier on the returned path")
    trace_points: int = param(40, "slices of the budget, one trace row each", minimum=1)
    default_iterations: int = param(
        10_000, "iterations of a run whose Budget has neither limit", minimum=1
    )

    capabilities: ClassVar[Capabilities] = OMPL_CAPABILITIES
    family: ClassVar[str] = "sampling"
    metrics: ClassVar[tuple[MetricSpec, ...]] = (SAMPLES, MOTION_CHECKS)
    ompl_class: ClassVar[str] = ""
    counts_iterations: ClassVar[bool] = True  # the planner has numIterations()
    optimizing: ClassVar[bool] = True  # keeps improving after the first solution (has bestCost())
    roadmap: ClassVar[bool] = False  # PRM family: grown on this thread, queried per slice

    # -- what each planner writes -----------------------------------------------------------------
    def _configure(self, planner: Any, problem: Problem) -> None:
        """Apply every field declared with a setter (`target`) through OMPL's typed setter; a
        planner with a setting that depends on the map adds it."""
        for spec in parameters(type(self)):
            if spec.target is not None:
                getattr(planner, spec.target)(spec.code(getattr(self, spec.name)))

    def _planner_stats(self, planner: Any) -> dict[str, float]:
        """Planner-specific counters read after the run (`samples` among them)."""
        return {}

    def _settled_stats(self, planner: Any) -> dict[str, float]:
        """Parameters as OMPL settled them in `setup()`, recorded with the run."""
        return {}

    # -- the contract ------------------------------------------------------------------------------
    def solve(self, problem: Problem, budget: Budget, seed: int) -> Result:
        try:
            _, og, ou = load_ompl()
        except OMPLUnavailableError as error:
            return Result(Status.FAILED, message=str(error))
        from antbench.planners import _ompl_run, _ompl_space

        # The harness warms every planner before timing it and starts the budget's clock as
        # `solve` begins (Budget.origin); for a caller that does neither, the one-off loads of a
        # process (OMPL, the compiled segment test: about 0.3 s) come before this planner's clock.
        _ompl_space.warm_up()
        deadline = budget.start()
        if not (is_whole(seed) and 0 <= seed <= SEED_MAX):
            # OMPL's seed is 32 bits: seeds beyond the rule would wrap onto other seeds
            return Result(
                Status.FAILED,
                message=f"seed must be a whole number in [0, {SEED_MAX}], got {seed!r}",
            )
        if problem.start == problem.goal:
            return Result(
                Status.SOLVED,
                path=[problem.start],
                trace=Trace(iteration=[0], seconds=[deadline.elapsed()], best_cost=[0.0]),
                stats={"iterations": 0.0, "samples": 0.0, "motion_checks": 0.0, "raw_length": 0.0},
            )
        seed_ompl(ou, seed)  # before anything that draws random numbers is built
        setup = _ompl_space.build_setup(problem)
        planner = getattr(og, self.ompl_class)(setup.info)
        self._configure(planner, problem)
        setup.simple.setPlanner(planner)
        setup.simple.setup()
        settled = self._settled_stats(planner)  # values OMPL fixed in setup (e.g. its range)
        iterations = budget.iterations
        if iterations is None and budget.seconds is None:
            iterations = self.default_iterations
        schedule = _ompl_run.make_schedule(iterations, budget.seconds, self.trace_points)
        try:
            if self.roadmap:
                outcome = _ompl_run.run_roadmap(setup, planner, deadline, schedule, problem.goal)
            else:
                outcome = _ompl_run.run_tree(
                    setup,
                    planner,
                    deadline,
                    schedule,
                    counts_iterations=self.counts_iterations,
                    optimizing=self.optimizing,
                )
        except RuntimeError as error:  # OMPL's C++ exceptions arrive as RuntimeError
            return Result(Status.FAILED, message=f"{self.name}: OMPL raised: {error}")
        stats: dict[str, float] = {
            "iterations": float(outcome.iterations),
            "samples": float(outcome.iterations),  # one per iteration, unless the planner says
            "slices": float(outcome.slices),
            "motion_checks": float(setup.motion.checks),
            **outcome.extra,
            **settled,
            **self._planner_stats(planner),
        }
        trace = outcome.trace()
        if not outcome.exact or outcome.points is None:
            return Result(
                Status.EXHAUSTED,
                trace=trace,
                stats=stats,
                message=f"no exact solution after {outcome.iterations} iterations "
                f"in {deadline.elapsed():.3g} s",
            )
        return self._solved(problem, setup, outcome.points, trace, stats)

    def _solved(
        self, problem: Problem, setup: Any, points: np.ndarray, trace: Trace, stats: dict
    ) -> Result:
        from antbench.maps.metrics import path_length  # loaded with _ompl_run, before the clock
        from antbench.maps.validation import invalid_reason
        from antbench.planners import _ompl_run

        stats["raw_length"] = path_length(points)
        if self.simplify:
            points = _ompl_run.simplify(setup, points)
            stats["simplified_length"] = path_length(points)
        # Valid by construction; re-checked so that a binding bug can never pass as a solution.
        reason = invalid_reason(problem.map, points, problem.start, problem.goal, grid_moves=False)
        if reason is not None:
            return Result(
                Status.FAILED,
                trace=trace,
                stats=stats,
                message=f"{self.name}: OMPL returned a path that fails the exact check: {reason}",
            )
        return Result(Status.SOLVED, path=points, trace=trace, stats=stats)


def _range() -> Any:
    return param(0.0, "extension length in cells; 0: from range_source", minimum=0)


def _range_source() -> Any:
    return param(
        "grid",
        "the range when range is 0: the map's mean free path ('grid', docs/ompl.md \"Range\") "
        "or OMPL's own default, a fifth of the map's diagonal ('ompl')",
        choices=("grid", "ompl"),
    )


def _rewire_factor() -> Any:
    # >= 1 keeps asymptotic optimality
    return param(
        1.1, "scale factor of the rewiring radius (or of k)", above=0, target="setRewireFactor"
    )


def _k_nearest(setter: str) -> Any:
    return param(True, "use the k nearest neighbours, not those within a radius", target=setter)


def _apply_range(planner: Any, ompl_planner: Any, problem: Problem) -> None:
    """A fixed `range` > 0; else the grid's rule (`_ompl_range.grid_range`) or OMPL's own (a
    fifth of the space's diagonal, set by OMPL in `setup()`)."""
    if planner.range > 0:
        ompl_planner.setRange(float(planner.range))
    elif planner.range_source == "grid":
        from antbench.planners._ompl_range import grid_range

        ompl_planner.setRange(grid_range(problem.map))


@dataclass(frozen=True)
class RRTStar(OMPLPlanner):
    """OMPL RRT*: one tree, rewired towards the optimum as it grows."""

    range: float = _range()
    range_source: str = _range_source()
    goal_bias: float = param(
        0.05, "share of samples drawn at the goal", minimum=0, maximum=1, target="setGoalBias"
    )
    rewire_factor: float = _rewire_factor()
    k_nearest: bool = _k_nearest("setKNearest")
    delay_collision_checking: bool = param(
        True,
        "collision-check the neighbours in order of cost, stopping at the first free parent",
        target="setDelayCC",
    )

    name: ClassVar[str] = "rrtstar"
    ompl_class: ClassVar[str] = "RRTstar"
    iteration: ClassVar[str] = "one RRT* sample (OMPL's numIterations())"

    def _configure(self, planner: Any, problem: Problem) -> None:
        _apply_range(self, planner, problem)
        super()._configure(planner, problem)

    def _settled_stats(self, planner: Any) -> dict[str, float]:
        return {"range": float(planner.getRange())}


@dataclass(frozen=True)
class InformedRRTStar(RRTStar):
    """OMPL Informed RRT*: RRT* sampling only the ellipse that can still improve the best path."""

    name: ClassVar[str] = "informed-rrtstar"
    ompl_class: ClassVar[str] = "InformedRRTstar"


@dataclass(frozen=True)
class RRTConnect(OMPLPlanner):
    """OMPL RRTConnect: two trees, stops at its first solution (not optimizing).

    It keeps no iteration count: an iteration here is one evaluation of the termination
    condition, which it makes once per sample (about one extension of both trees).
    """

    range: float = _range()
    range_source: str = _range_source()

    name: ClassVar[str] = "rrtconnect"
    ompl_class: ClassVar[str] = "RRTConnect"
    iteration: ClassVar[str] = (
        "one termination check: its termination condition, evaluated once per sample (it keeps no "
        "count of its own)"
    )
    counts_iterations: ClassVar[bool] = False
    optimizing: ClassVar[bool] = False

    def _configure(self, planner: Any, problem: Problem) -> None:
        _apply_range(self, planner, problem)
        super()._configure(planner, problem)

    def _settled_stats(self, planner: Any) -> dict[str, float]:
        return {"range": float(planner.getRange())}


@dataclass(frozen=True)
class PRMStar(OMPLPlanner):
    """OMPL PRM*: a roadmap with k* = e(1 + 1/d) log n neighbours."""

    default_iterations: int = 2_000

    name: ClassVar[str] = "prmstar"
    ompl_class: ClassVar[str] = "PRMstar"
    iteration: ClassVar[str] = "one roadmap milestone"
    roadmap: ClassVar[bool] = True

    def _planner_stats(self, planner: Any) -> dict[str, float]:
        milestones = float(planner.milestoneCount())
        return {
            "milestones": milestones,
            "edges": float(planner.edgeCount()),
            "samples": milestones,
        }


@dataclass(frozen=True)
class BITStar(OMPLPlanner):
    """OMPL BIT*: batches of samples searched in order of the best possible solution; an
    iteration is far cheaper than an RRT* sample, hence the larger default cap."""

    samples_per_batch: int = param(
        100, "samples added per batch", minimum=1, target="setSamplesPerBatch"
    )
    rewire_factor: float = _rewire_factor()
    k_nearest: bool = _k_nearest("setUseKNearest")
    pruning: bool = param(
        True, "prune the samples and vertices that cannot improve the solution", target="setPruning"
    )
    prune_threshold_fraction: float = param(
        0.05,
        "the fractional improvement of the solution that triggers a prune",
        minimum=0,
        maximum=1,
        target="setPruneThresholdFraction",
    )
    just_in_time_sampling: bool = param(
        False,
        "generate samples only when the search needs them (r-disc only)",
        target="setJustInTimeSampling",
    )
    drop_samples_on_prune: bool = param(
        False, "drop every unconnected sample when pruning", target="setDropSamplesOnPrune"
    )
    strict_queue_ordering: bool = param(
        True,
        "keep the edge queue strictly ordered (re-sorted when a vertex's cost changes)",
        target="setStrictQueueOrdering",
    )
    delay_rewiring_until_initial_solution: bool = param(
        False,
        "delay rewiring the tree until a first solution is found",
        target="setDelayRewiringUntilInitialSolution",
    )
    default_iterations: int = 100_000

    name: ClassVar[str] = "bitstar"
    ompl_class: ClassVar[str] = "BITstar"
    iteration: ClassVar[str] = "one BIT* iteration (one edge taken from its queue)"

    def _planner_stats(self, planner: Any) -> dict[str, float]:
        batches = float(planner.numBatches())
        return {"batches": batches, "samples": batches * self.samples_per_batch}


__all__ = [
    "BITStar",
    "InformedRRTStar",
    "OMPLPlanner",
    "PRMStar",
    "RRTConnect",
    "RRTStar",
]
