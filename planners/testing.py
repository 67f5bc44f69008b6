"""Conformance checks: the contract of `antbench.planners.api`, tested the same way for every
planner.

After scikit-learn's `check_estimator`. Each check is a small function that takes a planner (an
instance, a Planner class, a registry name or a "module:Class" target), runs it on small maps
built here, and raises AssertionError with a message naming the planner, the map, the seed and what
was wrong. A check that does not apply (the optimum check for a planner that does not claim
`optimal`) raises `NotApplicable`, which pytest reports as a skip.

How a plugin author uses it, in the plugin's own tests::

    from antbench.planners.testing import parametrize_with_checks
    from my_plugin import MyPlanner

    @parametrize_with_checks([MyPlanner(), MyPlanner(some_field=2)])
    def test_antbench_conformance(planner, check):
        check(planner)

or, outside pytest, `check_planner(MyPlanner())` returns {check name: failure message} (empty when
the planner conforms). `all_checks()` lists the checks by name.

Budgets are small, so a whole run per planner takes seconds: an iteration is whatever the planner
counts (a node expansion for A*, a colony iteration for ACO, a tree iteration for OMPL), so each
check gives an iteration budget and a time cap. Statistical properties of stochastic planners
(Capabilities.stochastic) are checked over several seeds, and all of them must pass. Time-budget
checks allow `TIME_TOLERANCE_S` on top of the budget, after an untimed warm-up run (numba compiles,
graph caches), and time a solve as its wall time less the time the calling thread waited for a
core (Linux's /proc/thread-self/schedstat), because the machines that run them are shared and
noisy: a planner that ignores its budget, or sleeps through it, still fails.
"""

from __future__ import annotations

import dataclasses
import math
import pickle
import time
from collections.abc import Callable, Iterable, Sequence
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np

from antbench.maps.grid import GridMap, MotionModel
from antbench.planners.api import (
    STANDINGS,
    Budget,
    Capabilities,
    MetricSpec,
    Planner,
    Problem,
    Result,
    Status,
    Trace,
)

Check = Callable[[Any], None]

STOCHASTIC_SEEDS = (0, 1, 2, 3, 4)  # every one must pass for properties judged over seeds
TIME_TOLERANCE_S = 1.0  # allowed overrun of a time budget (shared 2-core machines are noisy)

SOLVE_BUDGET = Budget(iterations=500, seconds=2.0)  # easy maps: plenty for every planner kind
REPEAT_BUDGET = Budget(iterations=300, seconds=30.0)  # iterations bind, so reruns are comparable
UNREACHABLE_BUDGET = Budget(iterations=1000, seconds=1.0)
TIME_BUDGET = Budget(seconds=0.3)  # on the big map, where no planner finishes its own way early
ITERATION_BUDGET = Budget(iterations=5, seconds=10.0)
OPTIMUM_BUDGET = Budget(iterations=100_000, seconds=10.0)
WARMUP_BUDGET = Budget(iterations=20, seconds=30.0)


class NotApplicable(Exception):
    """The check does not apply to this planner (it makes no such promise)."""


# -- the maps the checks use (built here, so the checks need no files) ----------------------------
def _from_rows(rows: Sequence[str], name: str, motion: MotionModel | None = None) -> GridMap:
    """'#' blocked, '.' free."""
    return GridMap(np.array([[ch == "#" for ch in row] for row in rows]), name=name, motion=motion)


def _motion_suffix(motion: MotionModel | None) -> str:
    if motion is None:
        return ""
    return f"-{motion.connectivity}" + ("-cut" if motion.corner_cutting else "")


@cache
def open_map() -> GridMap:
    """12x12, no obstacles."""
    return _from_rows(["." * 12] * 12, "conformance-open-12")


@cache
def wall_gap_map(motion: MotionModel | None = None) -> GridMap:
    """12x12 with a wall down column 6 and a two-cell gap in rows 9-10."""
    rows = ["......#....."] * 9 + ["............"] * 2 + ["......#....."]
    return _from_rows(rows, "conformance-wall-gap" + _motion_suffix(motion), motion)


@cache
def diagonal_map(motion: MotionModel | None = None) -> GridMap:
    """10x10 with a diagonal line of corner-touching blocked cells from (0, 9) to (7, 2).

    Without corner cutting nothing may squeeze between its cells: a path must go round its end.
    """
    blocked = np.zeros((10, 10), dtype=bool)
    for i in range(8):
        blocked[i, 9 - i] = True
    return GridMap(blocked, name="conformance-diagonal" + _motion_suffix(motion), motion=motion)


@cache
def walled_goal_map() -> GridMap:
    """12x12 where the goal cell (6, 6) is ringed by blocked cells: unreachable under any motion."""
    blocked = np.zeros((12, 12), dtype=bool)
    blocked[5:8, 5:8] = True
    blocked[6, 6] = False
    return GridMap(blocked, name="conformance-walled-goal")


@cache
def big_map() -> GridMap:
    """128x128 serpentine: walls every 8 columns with two-cell gaps alternating top and bottom."""
    blocked = np.zeros((128, 128), dtype=bool)
    for k, col in enumerate(range(8, 128, 8)):
        blocked[:, col] = True
        gap = slice(0, 2) if k % 2 == 0 else slice(126, 128)
        blocked[gap, col] = False
    return GridMap(blocked, name="conformance-serpentine-128")


@cache
def random_map(motion: MotionModel, density: float = 0.25, size: int = 16) -> GridMap:
    """Seeded random obstacles with the corners free; the first seed whose corners connect."""
    from antbench.maps.shortest import optimal_cost

    for seed in range(100):
        blocked = np.random.default_rng(seed).random((size, size)) < density
        blocked[0, 0] = blocked[-1, -1] = False
        grid = GridMap(
            blocked,
            name=f"conformance-random-{size}-s{seed}{_motion_suffix(motion)}",
            motion=motion,
        )
        if optimal_cost(grid, (0, 0), (size - 1, size - 1)) is not None:
            return grid
    raise RuntimeError("no connected random map found")  # pragma: no cover - deterministic


def _problem(grid: GridMap, start: tuple[int, int], goal: tuple[int, int]) -> Problem:
    return Problem(grid, start, goal, name=grid.name)


def open_problem() -> Problem:
    return _problem(open_map(), (0, 0), (11, 11))


def wall_gap_problem(motion: MotionModel | None = None) -> Problem:
    return _problem(wall_gap_map(motion), (1, 1), (1, 10))


def diagonal_problem(motion: MotionModel | None = None) -> Problem:
    return _problem(diagonal_map(motion), (0, 0), (9, 9))


# -- helpers --------------------------------------------------------------------------------------
def _instance(planner: Any) -> Planner:
    """A planner instance from an instance, a class (built with defaults) or a registry name."""
    if isinstance(planner, str):
        from antbench.planners import registry

        return registry.make(planner)
    if isinstance(planner, type):
        return planner()
    return planner


def _planner_class(planner: Any) -> type:
    if isinstance(planner, str):
        from antbench.planners import registry

        return registry.load(planner)
    return planner if isinstance(planner, type) else type(planner)


def label(planner: Any) -> str:
    """A short readable name: the registry name, the class's `name`, or the class name."""
    if isinstance(planner, str):
        return planner
    cls = planner if isinstance(planner, type) else type(planner)
    own_name = cls.__dict__.get("name")  # an inherited name would hide a subclass
    base = own_name if isinstance(own_name, str) and own_name else cls.__name__
    if isinstance(planner, type) or not dataclasses.is_dataclass(planner):
        return base
    changed = []
    for f in dataclasses.fields(planner):
        if not (f.init and f.repr):
            continue
        value = getattr(planner, f.name)
        if f.default is not dataclasses.MISSING:
            default = f.default
        elif f.default_factory is not dataclasses.MISSING:
            default = f.default_factory()
        else:
            default = dataclasses.MISSING
        try:
            same = bool(value == default)
        except Exception:
            same = False
        if not same:
            changed.append(f"{f.name}={value!r}")
    return f"{base}({', '.join(changed)})" if changed else base


def _seeds(planner: Planner) -> tuple[int, ...]:
    return STOCHASTIC_SEEDS if _capabilities(planner).stochastic else (0,)


def _capabilities(planner: Planner) -> Capabilities:
    caps = getattr(planner, "capabilities", None)
    assert isinstance(caps, Capabilities), (
        f"{label(planner)}: `capabilities` must be an antbench.planners.api.Capabilities, "
        f"got {caps!r}"
    )
    return caps


def _budget_text(budget: Budget) -> str:
    parts = []
    if budget.iterations is not None:
        parts.append(f"{budget.iterations} iterations")
    if budget.seconds is not None:
        parts.append(f"{budget.seconds:g} s")
    return " / ".join(parts) or "no limit"


def _where(planner: Planner, problem: Problem, seed: int) -> str:
    return (
        f"{label(planner)} on {problem.name or problem.map.name!r} "
        f"{problem.start}->{problem.goal}, seed {seed}"
    )


def _solve(planner: Planner, problem: Problem, budget: Budget, seed: int) -> Result:
    result = planner.solve(problem, budget, seed)
    assert isinstance(result, Result), (
        f"{_where(planner, problem, seed)}: solve must return a antbench.planners.api.Result, "
        f"got {type(result).__name__}"
    )
    return result


def _seconds_waiting_for_a_core() -> float:
    """Time this thread has been ready to run but not running (Linux's schedstat), else 0.

    A loaded machine stretches a solve's wall time by this much; a planner's own sleeps and
    waits are not in it, so one that ignores its budget still takes as long as it did."""
    try:
        return int(Path("/proc/thread-self/schedstat").read_text().split()[1]) / 1e9
    except (OSError, ValueError, IndexError):
        return 0.0


def _timed_solve(
    planner: Planner, problem: Problem, budget: Budget, seed: int
) -> tuple[Result, float]:
    """The solve and its wall time less the time the calling thread waited for a core."""
    started, waited = time.perf_counter(), _seconds_waiting_for_a_core()
    result = _solve(planner, problem, budget, seed)
    return result, time.perf_counter() - started - (_seconds_waiting_for_a_core() - waited)


def _warm_up(planner: Planner) -> None:
    """One untimed run, so that compilation and first-use caches do not count against budgets."""
    _solve(planner, open_problem(), WARMUP_BUDGET, 0)


def _invalid_reason(planner: Planner, problem: Problem, result: Result) -> str | None:
    from antbench.maps.validation import invalid_reason

    return invalid_reason(
        problem.map,
        result.path,
        problem.start,
        problem.goal,
        grid_moves=not _capabilities(planner).continuous,
    )


def _difference(first: Result, second: Result) -> str | None:
    """What differs between two results that should be equal (seconds aside), or None."""
    if first.status is not second.status:
        return f"status {first.status.value} then {second.status.value}"
    if first.path.shape != second.path.shape or not np.array_equal(first.path, second.path):
        return f"paths differ ({len(first.path)} then {len(second.path)} points)"
    if first.trace != second.trace:
        return (
            f"traces differ (iterations {first.trace.iteration.tolist()[-3:]} vs "
            f"{second.trace.iteration.tolist()[-3:]} at the end, best cost "
            f"{first.trace.best_cost.tolist()[-3:]} vs {second.trace.best_cost.tolist()[-3:]})"
        )
    return None


def _fail(failures: list[str], heading: str) -> None:
    if failures:
        shown = "; ".join(failures[:4])
        more = f" (and {len(failures) - 4} more)" if len(failures) > 4 else ""
        raise AssertionError(f"{heading}: {shown}{more}")


# -- the checks ------------------------------------------------------------------------------------
def check_constructible_with_defaults(planner: Any) -> None:
    """Every hyperparameter has a default, so `Class()` is a planner (what `registry.make` does)."""
    cls = _planner_class(planner)
    try:
        made = cls()
    except Exception as error:
        raise AssertionError(
            f"{label(planner)}: {cls.__name__}() with default parameters raised "
            f"{type(error).__name__}: {error}"
        ) from error
    assert isinstance(made, Planner), f"{label(planner)}: {cls.__name__} is not a Planner subclass"
    _capabilities(made)


def check_frozen_dataclass(planner: Any) -> None:
    """Hyperparameters are a frozen dataclass: recorded with each run, and unchangeable by solve."""
    instance = _instance(planner)
    cls = type(instance)
    params = getattr(cls, "__dataclass_params__", None)
    assert dataclasses.is_dataclass(cls) and params is not None, (
        f"{label(planner)}: {cls.__name__} must be a @dataclass(frozen=True)"
    )
    assert params.frozen, f"{label(planner)}: {cls.__name__} is a dataclass but not frozen=True"
    for f in dataclasses.fields(instance):
        try:
            setattr(instance, f.name, getattr(instance, f.name))
        except dataclasses.FrozenInstanceError:
            continue
        raise AssertionError(f"{label(planner)}: field {f.name!r} could be assigned")
    names = {f.name for f in dataclasses.fields(instance)}
    got = instance.params()
    assert set(got) == names, (
        f"{label(planner)}: params() must give every dataclass field, got {sorted(got)} "
        f"for fields {sorted(names)}"
    )


def check_picklable(planner: Any) -> None:
    """Planner and result survive pickling: the harness ships both between worker processes."""
    instance = _instance(planner)
    try:
        copy = pickle.loads(pickle.dumps(instance))
    except Exception as error:
        raise AssertionError(
            f"{label(planner)}: the planner does not pickle: {type(error).__name__}: {error}"
        ) from error
    assert type(copy) is type(instance), f"{label(planner)}: unpickled as {type(copy).__name__}"
    assert copy == instance, f"{label(planner)}: unpickled planner {copy!r} != {instance!r}"
    result = _solve(instance, open_problem(), SOLVE_BUDGET, 0)
    try:
        back = pickle.loads(pickle.dumps(result))
    except Exception as error:
        raise AssertionError(
            f"{label(planner)}: its Result does not pickle: {type(error).__name__}: {error}"
        ) from error
    difference = _difference(result, back)
    assert difference is None, f"{label(planner)}: Result changed by pickling: {difference}"
    assert dict(back.stats) == dict(result.stats), f"{label(planner)}: stats changed by pickling"


def check_solves_open_maps(planner: Any) -> None:
    """An open 12x12 map and one with a wall and a gap are solved, on every seed tried."""
    instance = _instance(planner)
    failures = []
    for problem in (open_problem(), wall_gap_problem()):
        for seed in _seeds(instance):
            result = _solve(instance, problem, SOLVE_BUDGET, seed)
            if not result.solved:
                failures.append(
                    f"{_where(instance, problem, seed)}: {result.status.value}"
                    + (f" ({result.message})" if result.message else "")
                )
    _fail(failures, f"not solved within {_budget_text(SOLVE_BUDGET)}")


def check_valid_paths(planner: Any) -> None:
    """Every SOLVED path starts at the start, ends at the goal and is valid for the map's motion
    model (grid planners: legal grid moves; continuous ones: segments clear of blocked cells and of
    diagonal squeezes), judged by antbench.maps.validation, not by the planner."""
    instance = _instance(planner)
    problems = [
        open_problem(),
        wall_gap_problem(),
        diagonal_problem(),
        wall_gap_problem(MotionModel(connectivity=4)),
        diagonal_problem(MotionModel(connectivity=8, corner_cutting=True)),
    ]
    failures, judged = [], 0
    for problem in problems:
        for seed in _seeds(instance):
            result = _solve(instance, problem, SOLVE_BUDGET, seed)
            if not result.solved:
                continue
            judged += 1
            reason = _invalid_reason(instance, problem, result)
            if reason is not None:
                failures.append(f"{_where(instance, problem, seed)}: {reason}")
    _fail(failures, "invalid path returned as SOLVED")
    assert judged, f"{label(planner)}: solved none of the maps, so no path could be judged"


def check_start_equals_goal(planner: Any) -> None:
    """start == goal is SOLVED with a valid path of length 0 (ideally the single point)."""
    from antbench.maps.metrics import path_length

    instance = _instance(planner)
    failures = []
    for cell in ((5, 5), (0, 0)):
        problem = _problem(open_map(), cell, cell)
        for seed in _seeds(instance):
            result = _solve(instance, problem, SOLVE_BUDGET, seed)
            where = _where(instance, problem, seed)
            if not result.solved:
                failures.append(f"{where}: {result.status.value}, expected solved")
                continue
            reason = _invalid_reason(instance, problem, result)
            if reason is not None:
                failures.append(f"{where}: {reason}")
            elif path_length(result.path) != 0.0:
                failures.append(f"{where}: path of length {path_length(result.path):g}, not 0")
    _fail(failures, "start equals goal")


def check_unreachable_goal(planner: Any) -> None:
    """A walled-in goal: returns within the budget and not SOLVED; INFEASIBLE if `complete`."""
    instance = _instance(planner)
    _warm_up(instance)
    caps = _capabilities(instance)
    problem = _problem(walled_goal_map(), (0, 0), (6, 6))
    limit = UNREACHABLE_BUDGET.seconds + TIME_TOLERANCE_S
    failures = []
    for seed in _seeds(instance):
        result, took = _timed_solve(instance, problem, UNREACHABLE_BUDGET, seed)
        where = _where(instance, problem, seed)
        if result.status not in (Status.EXHAUSTED, Status.INFEASIBLE):
            failures.append(f"{where}: {result.status.value}, expected exhausted or infeasible")
        elif caps.complete and result.status is not Status.INFEASIBLE:
            failures.append(f"{where}: claims complete but returned {result.status.value}")
        if took > limit:
            failures.append(
                f"{where}: took {took:.2f} s under a budget of {_budget_text(UNREACHABLE_BUDGET)}"
            )
    _fail(failures, "unreachable goal")


def check_time_budget(planner: Any) -> None:
    """A small time budget on a big map: solve returns within the budget plus a tolerance."""
    instance = _instance(planner)
    _warm_up(instance)
    problem = _problem(big_map(), (64, 2), (64, 125))
    limit = TIME_BUDGET.seconds + TIME_TOLERANCE_S
    seed = _seeds(instance)[0]
    result, took = _timed_solve(instance, problem, TIME_BUDGET, seed)
    assert took <= limit, (
        f"{_where(instance, problem, seed)}: took {took:.2f} s under a budget of "
        f"{_budget_text(TIME_BUDGET)} (allowed {limit:.2f} s); status {result.status.value}"
    )


def check_iteration_budget(planner: Any) -> None:
    """An iteration budget caps the iterations: the trace's last iteration is <= the budget."""
    instance = _instance(planner)
    problem = _problem(big_map(), (64, 2), (64, 125))
    cap = ITERATION_BUDGET.iterations
    assert cap is not None
    failures = []
    for seed in _seeds(instance)[:2]:
        result = _solve(instance, problem, ITERATION_BUDGET, seed)
        where = _where(instance, problem, seed)
        if len(result.trace) == 0:
            failures.append(f"{where}: empty trace, so the iterations run cannot be seen")
        elif int(result.trace.iteration[-1]) > cap:
            failures.append(
                f"{where}: trace ends at iteration {int(result.trace.iteration[-1])} "
                f"under a budget of {cap}"
            )
    _fail(failures, "iteration budget")


def check_same_seed_same_result(planner: Any) -> None:
    """Two runs with one seed give the same status, path and trace (wall-clock seconds aside)."""
    instance = _instance(planner)
    failures = []
    for problem, seed in ((wall_gap_problem(), 3), (diagonal_problem(), 11)):
        first = _solve(instance, problem, REPEAT_BUDGET, seed)
        second = _solve(instance, problem, REPEAT_BUDGET, seed)
        difference = _difference(first, second)
        if difference is not None:
            failures.append(f"{_where(instance, problem, seed)}: {difference}")
    _fail(failures, f"same seed, different result (budget {_budget_text(REPEAT_BUDGET)})")


def check_seed_ignored_when_deterministic(planner: Any) -> None:
    """A planner that claims `stochastic=False` gives the same result whatever the seed."""
    instance = _instance(planner)
    if _capabilities(instance).stochastic:
        raise NotApplicable(f"{label(planner)} is stochastic")
    problem = wall_gap_problem()
    first = _solve(instance, problem, REPEAT_BUDGET, 0)
    for seed in (1, 987_654):
        difference = _difference(first, _solve(instance, problem, REPEAT_BUDGET, seed))
        assert difference is None, (
            f"{label(planner)} claims stochastic=False, but seeds 0 and {seed} differ on "
            f"{problem.name!r}: {difference}"
        )


def check_no_state_between_runs(planner: Any) -> None:
    """Solve A, solve B, solve A again: the second A equals the first (nothing carried over)."""
    instance = _instance(planner)
    a, b = wall_gap_problem(), diagonal_problem()
    first = _solve(instance, a, REPEAT_BUDGET, 1)
    _solve(instance, b, REPEAT_BUDGET, 2)
    again = _solve(instance, a, REPEAT_BUDGET, 1)
    difference = _difference(first, again)
    assert difference is None, (
        f"{_where(instance, a, 1)}: a run on {b.name!r} in between changed the result: {difference}"
    )


def check_prepare_changes_nothing(planner: Any) -> None:
    """`prepare` (which the harness calls before every timed solve) changes no answer: a solve
    after it equals one before it, and it accepts a query whose start is its goal."""
    instance = _instance(planner)
    failures = []
    for problem, seed in ((wall_gap_problem(), 5), (diagonal_problem(), 7)):
        before = _solve(instance, problem, REPEAT_BUDGET, seed)
        instance.prepare(_problem(problem.map, problem.start, problem.goal))
        difference = _difference(before, _solve(instance, problem, REPEAT_BUDGET, seed))
        if difference is not None:
            failures.append(f"{_where(instance, problem, seed)}: {difference}")
    same = open_problem()
    instance.prepare(_problem(same.map, same.start, same.start))
    _fail(failures, f"prepare() changed the result (budget {_budget_text(REPEAT_BUDGET)})")


def _trace_problems(trace: Trace, solved: bool) -> list[str]:
    out = []
    columns = {"iteration": trace.iteration, "seconds": trace.seconds, "best_cost": trace.best_cost}
    columns.update({f"extra[{k!r}]": v for k, v in trace.extra.items()})
    lengths = {name: len(values) for name, values in columns.items()}
    if len(set(lengths.values())) > 1:
        return [f"columns of unequal length {lengths}"]
    if len(trace) and np.any(trace.iteration < 0):
        out.append("negative iteration")
    if np.any(trace.iteration[1:] < trace.iteration[:-1]):
        out.append(f"iteration decreases: {trace.iteration.tolist()[:10]}")
    if not np.all(np.isfinite(trace.seconds)) or np.any(trace.seconds < 0):
        out.append("seconds not finite and >= 0")
    elif np.any(trace.seconds[1:] < trace.seconds[:-1]):
        out.append("seconds decrease")
    if np.any(np.isnan(trace.best_cost)):
        out.append("best_cost has NaN (use inf before a first solution)")
    elif np.any(trace.best_cost[1:] > trace.best_cost[:-1]):
        out.append(f"best_cost increases: {trace.best_cost.tolist()[:10]}")
    if solved and (len(trace) == 0 or not math.isfinite(float(trace.best_cost[-1]))):
        out.append("SOLVED but the trace does not end with a finite best_cost")
    return out


def check_trace_well_formed(planner: Any) -> None:
    """Columns of equal length; iteration and seconds non-decreasing; best_cost non-increasing
    and finite at the end when SOLVED."""
    instance = _instance(planner)
    failures = []
    runs = [(wall_gap_problem(), SOLVE_BUDGET, seed) for seed in _seeds(instance)]
    runs.append((_problem(big_map(), (64, 2), (64, 125)), ITERATION_BUDGET, 0))
    for problem, budget, seed in runs:
        result = _solve(instance, problem, budget, seed)
        where = _where(instance, problem, seed)
        failures += [f"{where}: {p}" for p in _trace_problems(result.trace, result.solved)]
    _fail(failures, "malformed trace")


def check_stats_are_numbers(planner: Any) -> None:
    """`stats` maps names to finite-or-inf real numbers (they go into the results store as JSON)."""
    instance = _instance(planner)
    result = _solve(instance, wall_gap_problem(), SOLVE_BUDGET, 0)
    bad = {
        k: v
        for k, v in result.stats.items()
        if not isinstance(k, str)
        or isinstance(v, bool | np.bool_)
        or not isinstance(v, int | float | np.integer | np.floating)
        or math.isnan(float(v))
    }
    assert not bad, f"{label(planner)}: stats must be str -> number, got {bad!r}"
    assert isinstance(result.message, str), f"{label(planner)}: message must be a str"


def check_declared_metrics(planner: Any) -> None:
    """`family` is text, `standing` one of STANDINGS, `metrics` a tuple of MetricSpec with one
    declaration per name; a solved run reports every "work" metric it declares (a work counter
    is what every run did), and each declared number it reports is finite, and whole where it is
    declared `integer` (the harness stores them as metrics of the trial)."""
    instance = _instance(planner)
    cls = type(instance)
    where = label(planner)
    assert isinstance(cls.family, str), f"{where}: family must be a str, got {cls.family!r}"
    assert cls.standing in STANDINGS, (
        f"{where}: standing must be one of {STANDINGS}, got {cls.standing!r}"
    )
    declared = cls.metrics
    assert isinstance(declared, tuple) and all(isinstance(m, MetricSpec) for m in declared), (
        f"{where}: metrics must be a tuple of MetricSpec, got {declared!r}"
    )
    names = [m.name for m in declared]
    assert len(names) == len(set(names)), f"{where}: a metric is declared twice: {names}"
    result = _solve(instance, wall_gap_problem(), SOLVE_BUDGET, _seeds(instance)[0])
    failures = []
    if result.solved:
        missing = [m.name for m in declared if m.role == "work" and m.name not in result.stats]
        if missing:
            failures.append(f"declares the work metrics {missing} but its stats lack them")
    for spec in declared:
        if spec.name not in result.stats:
            continue
        value = result.stats[spec.name]
        if isinstance(value, bool) or not math.isfinite(float(value)):
            failures.append(f"{spec.name} = {value!r}: not a finite number")
        elif spec.integer and float(value) != round(float(value)):
            failures.append(f"{spec.name} = {value!r}: declared integer, not a whole number")
    _fail([f"{where} on {wall_gap_problem().name!r}: {f}" for f in failures], "declared metrics")


def check_problem_not_mutated(planner: Any) -> None:
    """solve leaves the map's cells, its motion model and the problem's fields as they were, and
    the map read-only; the planner's own fields do not change either."""
    instance = _instance(planner)
    shared = wall_gap_map()  # a fresh copy: a mutating planner must not spoil the cached map
    grid = GridMap(shared.blocked, name="conformance-not-mutated", motion=shared.motion)
    problem = Problem(grid, (1, 1), (1, 10), optimal_cost=12.5, name="conformance-not-mutated")
    cells = grid.blocked.copy()

    def facts() -> tuple:
        return (problem.start, problem.goal, problem.optimal_cost, problem.name, grid.motion)

    before, params = facts(), repr(instance)
    _solve(instance, problem, SOLVE_BUDGET, 0)
    where = f"{label(planner)} on {problem.name!r}"
    assert not grid.blocked.flags.writeable, f"{where}: the map's blocked array was made writeable"
    assert np.array_equal(grid.blocked, cells), f"{where}: the map's blocked cells changed"
    after = facts()
    assert after == before, f"{where}: problem or map fields changed from {before} to {after}"
    assert repr(instance) == params, f"{where}: the planner changed from {params} to {instance!r}"


def check_optimal_cost(planner: Any) -> None:
    """A planner that claims `optimal` returns paths whose length is the exact optimum (1e-6),
    under 8-connected motion with and without corner cutting and under 4-connected motion."""
    from antbench.maps.metrics import path_length
    from antbench.maps.shortest import optimal_cost

    instance = _instance(planner)
    if not _capabilities(instance).optimal:
        raise NotApplicable(f"{label(planner)} does not claim optimal")
    problems = [wall_gap_problem(), diagonal_problem()]
    for motion in (
        MotionModel(connectivity=8, corner_cutting=False),
        MotionModel(connectivity=8, corner_cutting=True),
        MotionModel(connectivity=4),
    ):
        grid = random_map(motion)
        problems.append(_problem(grid, (0, 0), (grid.height - 1, grid.width - 1)))
    failures = []
    for problem in problems:
        best = optimal_cost(problem.map, problem.start, problem.goal)
        assert best is not None
        seed = _seeds(instance)[0]
        result = _solve(instance, problem, OPTIMUM_BUDGET, seed)
        where = _where(instance, problem, seed)
        if not result.solved:
            failures.append(f"{where}: {result.status.value}, expected solved")
            continue
        reason = _invalid_reason(instance, problem, result)
        length = path_length(result.path)
        if reason is not None:
            failures.append(f"{where}: {reason}")
        elif abs(length - best) > 1e-6:
            failures.append(f"{where}: length {length:.9f}, optimum {best:.9f}")
    _fail(failures, "claims optimal")


_CHECKS: dict[str, Check] = {
    "constructible_with_defaults": check_constructible_with_defaults,
    "frozen_dataclass": check_frozen_dataclass,
    "picklable": check_picklable,
    "solves_open_maps": check_solves_open_maps,
    "valid_paths": check_valid_paths,
    "start_equals_goal": check_start_equals_goal,
    "unreachable_goal": check_unreachable_goal,
    "time_budget": check_time_budget,
    "iteration_budget": check_iteration_budget,
    "same_seed_same_result": check_same_seed_same_result,
    "seed_ignored_when_deterministic": check_seed_ignored_when_deterministic,
    "no_state_between_runs": check_no_state_between_runs,
    "prepare_changes_nothing": check_prepare_changes_nothing,
    "trace_well_formed": check_trace_well_formed,
    "stats_are_numbers": check_stats_are_numbers,
    "declared_metrics": check_declared_metrics,
    "problem_not_mutated": check_problem_not_mutated,
    "optimal_cost": check_optimal_cost,
}


def all_checks() -> dict[str, Check]:
    """Every conformance check by name, in the order they run."""
    return dict(_CHECKS)


def check_planner(planner: Any, checks: Iterable[str] | None = None) -> dict[str, str]:
    """Run the checks (all by default) and return {name: failure message}; empty means conformant.

    A check that does not apply is left out; an unexpected exception counts as a failure.
    """
    selected = all_checks() if checks is None else {n: _CHECKS[n] for n in checks}
    failures: dict[str, str] = {}
    for name, check in selected.items():
        try:
            check(planner)
        except NotApplicable:
            continue
        except AssertionError as error:
            failures[name] = str(error)
        except Exception as error:
            failures[name] = f"{type(error).__name__}: {error}"
    return failures


@dataclasses.dataclass(frozen=True)
class _PytestCheck:
    """A check as pytest sees it: NotApplicable becomes a skip with the reason."""

    name: str
    function: Check

    def __call__(self, planner: Any) -> None:
        import pytest

        try:
            self.function(planner)
        except NotApplicable as why:
            pytest.skip(str(why))

    def __repr__(self) -> str:
        return self.name


def parametrize_with_checks(planners: Sequence[Any]) -> Any:
    """A `pytest.mark.parametrize("planner, check", ...)` over every (planner, check) pair.

    `planners` may hold instances, classes or registry names; a name is loaded inside the test,
    so a plugin that fails to import shows as failing tests rather than vanishing. Test ids read
    `<planner>-<check>`.
    """
    import pytest

    pairs, ids = [], []
    for planner in planners:
        for name, function in _CHECKS.items():
            pairs.append((planner, _PytestCheck(name, function)))
            ids.append(f"{label(planner)}-{name}")
    return pytest.mark.parametrize("planner, check", pairs, ids=ids)
