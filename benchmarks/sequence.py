"""One trial's sequence, the same in a worker of `antbench run` and in `antbench plan`:

    hand over -> warm up -> prepare -> timed solve -> take back -> judge

`run_sequence` runs these steps in this order and returns an `Outcome`: the answer read once, the
harness's verdict and the costs, or the step that failed with its error. The steps:

- **hand over** (`antbench.benchmarks.handover`): the planner gets a Problem on a map of its own;
  the harness keeps its copy (`Query`) and fingerprints both.
- **warm up** (`antbench.benchmarks.warmup`): the planner's class solves a tiny map once per
  process, so that imports and compiles are not timed (`setup_s`).
- **prepare**: the planner's `prepare(problem)` builds what its solves of this map share (A*'s
  graph, the colonies' tables) into its process's cache, untimed and added to `setup_s`, so
  `runtime_s` is the same search whichever trials the worker ran before (docs/contract.md,
  "Preparation"). Skipped for a planner that does not override `Planner.prepare`.
- **timed solve**: `solve` with the budget's clock started as it begins, its wall and CPU seconds
  measured here.
- **take back**: the answer read once into a plain `Result` (what is judged is what is stored).
- **judge** (`antbench.benchmarks.judge`): validity, success and every metric, from the harness's
  own copy; a path longer than `MAX_PATH_POINTS` is judged invalid unmeasured, and a planner that
  changed what it was handed gets an invalid trial.

What only a worker does (telling its parent which phase began, its peak memory, memory limits,
the results row) stays in `antbench.benchmarks.execute`, which watches the steps through an
`Observer`; `antbench plan` turns the outcome into its report.
"""

from __future__ import annotations

import time
import traceback
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from antbench.benchmarks.handover import Handover
    from antbench.benchmarks.judge import Verdict
    from antbench.maps.grid import Cell, GridMap
    from antbench.planners.api import Budget, Result

# The steps, as an Outcome names the one that failed.
HAND_OVER, WARM_UP, PREPARE, SOLVE, TAKE_BACK, JUDGE = (
    "hand over",
    "warm up",
    "prepare",
    "solve",
    "take back",
    "judge",
)
# Paths longer than this are not measured (nor stored): a planner that returns ten million points
# gets an invalid trial that says so, not a harness that spends minutes on it.
MAX_PATH_POINTS = 10_000_000


@dataclass(frozen=True)
class Query:
    """The harness's own copy of what it asks: the planner is handed a copy of this, and its
    answer is judged against this one."""

    map: GridMap
    start: Cell
    goal: Cell
    optimal_cost: float | None  # the grid optimum (None: unreachable)
    anyangle_cost: float | None = None  # the any-angle optimum (None: unknown)
    name: str = ""
    postprocess: str | None = (
        None  # the post-processing step judged too (`antbench.maps.smoothing`)
    )
    # the query's content key as the suite computed it (`antbench.benchmarks.trials.problem_key`:
    # the map's cells and motion model, start, goal); None: taken here before the planner runs
    problem_key: str | None = None


@dataclass(frozen=True)
class Timing:
    """Wall and CPU seconds of `solve`, measured by the harness."""

    wall_s: float
    cpu_s: float


class Observer:
    """What a caller is told as the steps run; each method does nothing here. The worker
    (`antbench.benchmarks.execute`) reports the phases to its parent and reads its peak memory."""

    def warming(self, planner: Any) -> None:
        """The warm-up begins (only for a planner class this process has not run)."""

    def preparing(self, planner: Any) -> None:
        """The planner's `prepare` begins (only for a planner that overrides it)."""

    def solving(self) -> None:
        """`solve` is about to be called (a worker starts the trial's timeout here)."""

    def solved(self, timing: Timing, answer: Any = None) -> float | None:
        """`solve` returned or raised (after `timing`; `answer`: what it returned, not yet taken
        back); returns the peak memory to record (MB), if any. The planner's clock and limits
        stop here (a worker lifts its memory limit)."""
        return None

    def measuring(self, result: Result | None, timing: Timing, peak_rss_mb: float | None) -> None:
        """The answer was taken back (None when it could not be); the judge is next."""


@dataclass(frozen=True)
class Outcome:
    """How the sequence went. `failed_at` names the step that raised (None: every step ran);
    `error` is what it raised and `error_text` its traceback. `verdict` is the judge's, or for a
    failed trial its costs only (`antbench.benchmarks.judge.unmeasured`)."""

    verdict: Verdict
    setup_s: float = 0.0
    timing: Timing | None = None
    peak_rss_mb: float | None = None
    result: Result | None = None
    measured: bool = True  # False: the path was too long to measure and is not stored
    failed_at: str | None = None
    error: BaseException | None = None
    error_text: str = ""


# -- the steps ----------------------------------------------------------------------------------
def hand_over(query: Query) -> Handover:
    """The planner's own Problem on a fresh copy of the map, and fingerprints of both."""
    from antbench.benchmarks.handover import Handover

    return Handover.of(
        query.map, query.start, query.goal, optimal_cost=query.optimal_cost, name=query.name
    )


def warm_up(planner: Any, query: Query, observer: Observer) -> float:
    """Warm the planner's class in this process (once); the seconds it took now (`setup_s`)."""
    from antbench.benchmarks.warmup import ensure_warm

    return ensure_warm(planner, query.map.motion, on_start=lambda: observer.warming(planner))


def prepare(planner: Any, problem: Any, observer: Observer) -> float:
    """The planner's `prepare(problem)` on its own copy of the query; the seconds it took (0.0,
    and nothing called, for a planner that keeps `Planner.prepare`, which does nothing)."""
    from antbench.planners.api import Planner

    method = getattr(type(planner), "prepare", Planner.prepare)
    if method is Planner.prepare:
        return 0.0
    observer.preparing(planner)
    started = time.perf_counter()
    planner.prepare(problem)
    return time.perf_counter() - started


def timed_solve(
    planner: Any, problem: Any, budget: Budget, seed: int
) -> tuple[Any, BaseException | None, str, Timing]:
    """`solve`, timed: (its answer, what it raised or None, the traceback text, its Timing).
    Whatever it raises (SystemExit included) is the planner's failure, caught here."""
    wall0, cpu0 = time.perf_counter(), time.process_time()
    try:
        answer = planner.solve(problem, budget.started(), seed)
    except BaseException as error:
        timing = Timing(time.perf_counter() - wall0, time.process_time() - cpu0)
        return None, error, traceback.format_exc(), timing
    return answer, None, "", Timing(time.perf_counter() - wall0, time.process_time() - cpu0)


def take_back(answer: Any) -> Result:
    """The answer as a plain Result of copies, each field read once (`handover.taken_back`)."""
    from antbench.benchmarks.handover import taken_back

    return taken_back(answer)


def content_key(grid: GridMap, start: Cell, goal: Cell) -> str:
    """The query's content key from the map's cells read afresh (`handover.cells_digest`), as
    `antbench.benchmarks.trials.problem_key` makes it from the map's key."""
    from antbench.benchmarks.handover import cells_digest
    from antbench.benchmarks.trials import problem_key

    return problem_key(cells_digest(grid), start, goal)


def judge_answer(
    planner: Any,
    query: Query,
    result: Result,
    timing: Timing,
    *,
    setup_s: float,
    peak_rss_mb: float | None,
    tampering: str | None,
) -> tuple[Verdict, bool]:
    """The harness's verdict on the answer, and whether its path was measured (a path longer than
    MAX_PATH_POINTS is not: the trial is invalid with that reason). `query` is the harness's own
    (`run_sequence` passes the copy it took before the planner ran)."""
    from antbench.benchmarks.judge import judge

    measured = len(result.path) <= MAX_PATH_POINTS
    if not measured:
        tampering = (
            f"the path has {len(result.path)} points, more than the harness measures "
            f"({MAX_PATH_POINTS}); not stored"
        )
    verdict = judge(
        query.map,
        query.start,
        query.goal,
        optimal_cost=query.optimal_cost,
        anyangle_cost=query.anyangle_cost,
        postprocess=query.postprocess,
        path=result.path if measured else None,
        solved=result.status.value == "solved",
        continuous=type(planner).capabilities.continuous,
        trace=result.trace,
        stats=result.stats,
        runtime_s=timing.wall_s,
        cpu_s=timing.cpu_s,
        peak_rss_mb=peak_rss_mb,
        setup_s=setup_s,
        invalid_because=tampering,
        planner_class=type(planner),
    )
    return verdict, measured


# -- the sequence -------------------------------------------------------------------------------
def run_sequence(
    planner: Any, query: Query, budget: Budget, seed: int, observer: Observer | None = None
) -> Outcome:
    """Run the steps in order; the first that raises ends the sequence with an Outcome naming it
    (the hand-over, warm-up, take-back and judge steps catch `Exception`, `solve` anything)."""
    watch = observer if observer is not None else Observer()
    try:
        # the judge's own copy of the query and its content key, taken before the planner's code
        # runs and kept here: a planner that swaps what `query` refers to (object.__setattr__)
        # changes neither; one that changes the map in place changes the key
        own = replace(query)
        expected = query.problem_key or content_key(own.map, own.start, own.goal)
        handover = hand_over(own)
    except Exception as error:
        return Outcome(_costs_only(), failed_at=HAND_OVER, **_caught(error))
    try:
        setup_s = warm_up(planner, query, watch)
    except Exception as error:
        return Outcome(_costs_only(), failed_at=WARM_UP, **_caught(error))
    try:
        setup_s += prepare(planner, handover.problem, watch)
    except (Exception, SystemExit) as error:
        return Outcome(_costs_only(setup_s=setup_s), setup_s, failed_at=PREPARE, **_caught(error))

    watch.solving()
    answer, raised, text, timing = timed_solve(planner, handover.problem, budget, seed)
    peak = watch.solved(timing, answer)  # the planner's clock and limits stop here

    def failed(step: str, error: BaseException, error_text: str) -> Outcome:
        costs = _costs_only(runtime_s=timing.wall_s, setup_s=setup_s)
        return Outcome(
            costs, setup_s, timing, peak, failed_at=step, error=error, error_text=error_text
        )

    if raised is not None:
        return failed(SOLVE, raised, text)
    try:
        result = take_back(answer)
    except Exception as error:
        watch.measuring(None, timing, peak)
        return failed(TAKE_BACK, error, traceback.format_exc())
    watch.measuring(result, timing, peak)
    try:
        tampering = handover.changes()
        if tampering is None and content_key(own.map, own.start, own.goal) != expected:
            tampering = (
                "the harness's copy of the query is not the suite's: its content key changed "
                "while the planner ran"
            )
        verdict, measured = judge_answer(
            planner,
            own,
            result,
            timing,
            setup_s=setup_s,
            peak_rss_mb=peak,
            tampering=tampering,
        )
    except Exception as error:
        return replace(failed(JUDGE, error, traceback.format_exc()), result=result)
    return Outcome(verdict, setup_s, timing, peak, result, measured)


def _costs_only(**costs: float) -> Verdict:
    """The verdict of a trial that produced no answer to judge: no path, its costs only."""
    from antbench.benchmarks.judge import Verdict, unmeasured

    return Verdict(valid=None, invalid_reason=None, success=False, metrics=unmeasured(**costs))


def _caught(error: BaseException) -> dict[str, Any]:
    return {"error": error, "error_text": traceback.format_exc()}
