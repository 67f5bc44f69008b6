"""One colony engine for every ACO planner: from a GridMap and a colony's settings to a Result.

It takes a `ColonySettings` (the kernel's parameter fields, built by the planner from its declared
parameters when it was made) and knows no planner class. The map's own `move_mask` and
`motion.offsets` give the moves (4/8-connected, corner cutting or not); nothing here re-derives
the motion rules. The loop itself is `antbench.planners.aco.kernel.run_colony`.
"""

from __future__ import annotations

import math
import time

import numpy as np

from antbench.maps.grid import GridMap
from antbench.maps.turning import PAPER_TURNING_OPERATOR
from antbench.planners.aco import arena, fields, hooks, kernel, scaling, setup_cache
from antbench.planners.aco.counters import COUNTERS
from antbench.planners.aco.settings import ColonySettings
from antbench.planners.api import Budget, Deadline, Problem, Result, Status, Trace

# Trace extra series: name -> row of the kernel's series array.
EXTRA_SERIES = {
    "best_length": kernel.S_BEST_LENGTH,
    "iteration_best": kernel.S_ITERATION_BEST,
    "mean_ant_cost": kernel.S_MEAN_ANT_COST,
    "goal_share": kernel.S_GOAL_SHARE,
    "dead_ends": kernel.S_DEAD_ENDS,
    "ants_died": kernel.S_ANTS_DIED,
    "backtracks": kernel.S_BACKTRACKS,
    "marks_placed": kernel.S_MARKS_PLACED,
    "stagnation": kernel.S_STAGNATION,
    "random_moves": kernel.S_RANDOM_MOVES,
    "roulette_moves": kernel.S_ROULETTE_MOVES,
    "greedy_moves": kernel.S_GREEDY_MOVES,
    "branching": kernel.S_BRANCHING,
}

# The decimals two diagnostic series are reported to (np.round, after the run: nothing the colony
# decided reads them). Their last bits are noise of the summation order, not information: a
# stagnation (a mean normalised entropy in [0, 1]) to 1e-4 is below a line's width on the
# report's figures, a mean ant cost to 1e-3 cells is below a hundredth of a diagonal step; so
# rounded, the store keeps them in a few bits a row ("decimal", antbench.results.arrays) where
# their full float64 took about half a long run's trace. The best cost, the lengths, the counts
# and every metric stay exact.
RESOLUTIONS = {"stagnation": 4, "mean_ant_cost": 3}

# Stats reported from the kernel's counters: name -> index in its `stats` array (counters.py).
STAT_NAMES = {
    c.name: getattr(kernel, c.kernel_index_name) for c in COUNTERS if not c.absent_when_zero
}
ZERO_IS_ABSENT = {
    c.name: getattr(kernel, c.kernel_index_name) for c in COUNTERS if c.absent_when_zero
}


def _stage_bounds(settings: ColonySettings, iterations: int) -> tuple[int, int]:
    early, late = settings.stage_bounds
    return round(early * iterations), round(late * iterations)


def _stage_times(settings: ColonySettings, budget: Budget, stop_at: float) -> tuple[float, float]:
    """The clock readings (perf_counter) at which the early stage ends and the late one begins
    under `stage_clock="budget"`: the same fractions of the time budget as `stage_bounds` are of
    the iterations, so that a run a time budget ends still passes through every stage (at
    512x512 the scaled rule plans thousands of iterations a 5 s budget never reaches); inf when
    the stages follow the iterations alone."""
    if not settings.stage_by_time or budget.seconds is None or not math.isfinite(stop_at):
        return math.inf, math.inf
    early, late = settings.stage_bounds
    began = stop_at - budget.seconds  # the budget's origin, on the same clock
    return began + early * budget.seconds, began + late * budget.seconds


def _seed_state(seed: int) -> np.ndarray:
    return np.random.SeedSequence(int(seed) & ((1 << 128) - 1)).generate_state(1, np.uint64)


def solve_colony(
    settings: ColonySettings,
    problem: Problem,
    budget: Budget,
    seed: int,
    variant: hooks.TablesFn | None = None,
    name: str = "aco",
) -> Result:
    """Run one colony on one query within the budget; the common body of every colony planner.
    `variant(problem, iterations)`: the planner's per-problem tables (`hooks.ColonyTables`), or
    None; `name` names the planner in a table's error."""
    return _run(settings, problem, budget, seed, variant, name, want_tau=False)[0]


def prepare_colony(settings: ColonySettings, problem: Problem, variant: bool = False) -> None:
    """Build the whole-map tables a solve of this query reads into the process's setup cache
    (the map's moves, the turning tables, and unless a variant's hook supplies its own
    heuristic, eta^beta towards the goal), so that they are not built inside a timed solve.
    A variant's own tables depend on the run's iterations and stay in its solve."""
    grid = problem.map
    setup_cache.move_tables(grid)
    _turn_tables(settings, grid.motion.offsets)
    if not variant and problem.start != problem.goal:
        _eta_beta(settings, grid, problem.goal)
        _eta_positive(settings, grid, problem.goal)
        _floor_factors(settings, grid, problem.goal)


# The setup cache's tables as a solve reads them, one call each, so that `prepare_colony` builds
# exactly the entries `_run` looks up (a mismatch would build them again inside the timed solve).
def _eta_beta(settings: ColonySettings, grid: GridMap, goal: tuple[int, int]) -> np.ndarray:
    return setup_cache.heuristic_weight(
        grid, goal, settings.heuristic, settings.beta, settings.goal_distance
    )


def _floor_factors(
    settings: ColonySettings, grid: GridMap, goal: tuple[int, int]
) -> tuple[np.ndarray, np.ndarray]:
    """eta^beta's factors for MAX-MIN's floor (`kernel.MapTables.eta_cell`); unbounded
    colonies never read them and get no table built."""
    if not settings.kernel["bounded"]:
        return _UNREAD, _UNREAD
    return setup_cache.heuristic_factors(
        grid, goal, settings.heuristic, settings.beta, settings.goal_distance
    )


_UNREAD = np.ones(1)
_UNREAD.flags.writeable = False  # read-only as the cached tables, so that one compiled loop serves


def _unit_factors(
    settings: ColonySettings, cells: int, moves: int
) -> tuple[np.ndarray, np.ndarray]:
    """The floor's factors when a variant's hook weighs eta itself (eta_beta is 1 on legal
    moves): ones, built only for a bounded colony."""
    if not settings.kernel["bounded"]:
        return _UNREAD, _UNREAD
    ones = np.ones(cells + moves)
    ones.flags.writeable = False
    return ones[:cells], ones[cells:]


def _eta_positive(settings: ColonySettings, grid: GridMap, goal: tuple[int, int]) -> bool:
    return setup_cache.heuristic_positive(
        grid, goal, settings.heuristic, settings.beta, settings.goal_distance
    )


def _turn_tables(
    settings: ColonySettings, offsets: tuple[tuple[int, int], ...]
) -> tuple[np.ndarray, np.ndarray]:
    return setup_cache.turn_tables(
        offsets, settings.turning_operator, settings.beta, PAPER_TURNING_OPERATOR
    )


def pheromone_after(
    settings: ColonySettings,
    problem: Problem,
    budget: Budget,
    seed: int,
    variant: hooks.TablesFn | None = None,
) -> np.ndarray:
    """The true pheromone tau[r, c, k] on move k of `motion.offsets` after a run (for tests)."""
    tau = _run(settings, problem, budget, seed, variant, want_tau=True)[1]
    assert tau is not None
    return tau.reshape(*problem.map.shape, len(problem.map.motion.offsets))


_kernel_loaded = False


def _load_kernel(settings: ColonySettings) -> None:
    """Run the compiled colony once on a two-cell map, the first time in a process: loading its
    compiled code takes about a second, which belongs to no run's clock or budget (OMPL's
    planners do the same; docs/contract.md, "Time")."""
    global _kernel_loaded
    if not _kernel_loaded:
        _kernel_loaded = True
        tiny = Problem(GridMap(np.zeros((1, 2), dtype=bool), name="warm-up"), (0, 0), (0, 1))
        _run(settings, tiny, Budget(iterations=1), 0, want_tau=False)


def _death_rates(stats: np.ndarray, series: np.ndarray, ants: int) -> dict[str, float]:
    """Share of all walks, and of the first iteration's walks, that ended in a dead end."""
    done = int(stats[kernel.ITERATIONS_RUN])
    if done == 0:
        return {}
    return {
        "death_rate": float(stats[kernel.ANTS_DIED]) / (done * ants),
        "first_death_rate": float(series[kernel.S_ANTS_DIED, 0]) / ants,
    }


def _branching_stats(branching: np.ndarray) -> dict[str, float]:
    """branching_min and branching_final from the trace's row (nan before a first path): absent
    when the run never had a path."""
    if not np.isfinite(branching).any():
        return {}
    return {
        "branching_min": float(np.nanmin(branching)),
        "branching_final": float(branching[-1]),
    }


def _reported(name: str, values: np.ndarray) -> np.ndarray:
    """A trace series as the colony reports it: to its declared resolution (`RESOLUTIONS`)."""
    return np.round(values, RESOLUTIONS[name]) if name in RESOLUTIONS else values


def _spent_in_setup(deadline: Deadline, before: str) -> Result | None:
    """The run's result when its time budget is spent before `before` (a setup stage): no ant
    stepped, stopped by time. None while time is left. `_run` asks between its setup stages, so
    a solve overruns its budget by at most one stage's work (docs/aco.md, "The time budget and
    the setup")."""
    if deadline.remaining_seconds() > 0.0:
        return None
    stats: dict[str, float] = dict.fromkeys(STAT_NAMES, 0)
    stats["stopped_by_time"] = 1
    message = f"the time budget was spent in setup, before {before}: no ant stepped"
    return Result(Status.EXHAUSTED, stats=stats, message=message)


def _run(
    settings: ColonySettings,
    problem: Problem,
    budget: Budget,
    seed: int,
    variant: hooks.TablesFn | None = None,
    name: str = "aco",
    *,
    want_tau: bool,
) -> tuple[Result, np.ndarray | None]:
    """The result, and with `want_tau` the true pheromone on every edge (a pass over them all,
    for tests only). `variant(problem, iterations)`: a variant's tables (hooks), or None."""
    _load_kernel(settings)
    own = settings.kernel
    t0 = time.perf_counter()
    deadline = budget.start()
    grid = problem.map
    h, w = grid.shape
    start = problem.start[0] * w + problem.start[1]
    goal = problem.goal[0] * w + problem.goal[1]
    if start == goal:
        stats = dict.fromkeys(STAT_NAMES, 0)
        result = Result(Status.SOLVED, path=[problem.start], stats=stats, message="start is goal")
        edges = h * w * len(grid.motion.offsets)
        return result, np.full(edges, own["tau0"]) if want_tau else None

    iterations = settings.iterations
    kernel_settings = dict(own)
    if settings.scaled:  # the budget rule for maps of every size (scaling.py)
        route = scaling.route_moves(problem.start, problem.goal, grid.motion.connectivity)
        iterations = scaling.iterations(iterations, route)
        if not settings.max_steps_set:
            kernel_settings["max_steps"] = scaling.max_steps(route)
    if budget.iterations is not None:
        iterations = min(iterations, int(budget.iterations))
    offsets = grid.motion.offsets
    n_moves = len(offsets)

    spent = _spent_in_setup(deadline, "the map's move tables")
    if spent is not None:
        return spent, None
    # whole-map tables: built once per map (and goal) in this process, read-only (setup_cache)
    moves = setup_cache.move_tables(grid)
    spent = _spent_in_setup(deadline, "the heuristic's table")
    if spent is not None:
        return spent, None
    legal, move_delta, step_len = moves.legal, moves.move_delta, moves.step_len
    tables = None if variant is None else variant(problem, iterations)
    tables = hooks.checked(name, tables, legal, n_moves, iterations)
    if tables is not None and tables.distance is not None:
        eta_beta = legal.astype(np.float64)  # the walk computes eta per candidate (hooks)
        eta_cell, eta_move = _unit_factors(settings, h * w, n_moves)
    else:
        eta_beta = _eta_beta(settings, grid, problem.goal)
        eta_cell, eta_move = _floor_factors(settings, grid, problem.goal)
    turn_beta, turn_cost = _turn_tables(settings, offsets)
    if tables is not None and tables.turn_cost is not None:
        turn_cost = tables.turn_cost
    early_end, late_start = _stage_bounds(settings, iterations)
    spent = _spent_in_setup(deadline, "the run's arrays")
    if spent is not None:
        return spent, None

    # every row is written for each iteration run, and only those are read: np.empty touches no
    # page for the iterations a time budget never reaches (np.full of a million iterations is
    # 100 MB written before the first ant moves, half a second of a 0.5 s budget)
    series = np.empty((kernel.N_SERIES, iterations), dtype=np.float64)
    stats = np.zeros(kernel.N_STATS, dtype=np.int64)
    best_path = np.empty(h * w, dtype=np.int64)  # only [:best length] is written or read
    best_dir = np.empty(h * w, dtype=np.int64)
    frame_at = np.asarray([k for k in fields.FRAME_AT if k <= iterations], dtype=np.int64)
    frames = np.empty((frame_at.size, h * w), dtype=np.int64)  # only the paths' cells are touched
    frame_len = np.zeros(frame_at.size, dtype=np.int64)
    marked = np.zeros(h * w, dtype=np.uint8)  # the marked cells set at the end of the run
    # the edge-sized arrays, reused from this worker's last run on a map of this shape (arena)
    work = arena.take(h * w, n_moves, int(own["ants"]) * int(iterations))
    remaining = deadline.remaining_seconds()
    stop_at = time.perf_counter() + remaining if math.isfinite(remaining) else math.inf
    early_at, late_at = _stage_times(settings, budget, stop_at)
    stage_began = np.array([early_end, late_start], dtype=np.int64)

    run = kernel.ColonyRun(
        tables=kernel.MapTables(
            legal=legal,
            move_bits=moves.move_bits,
            move_delta=move_delta,
            reverse_move=moves.reverse_move,
            step_len=step_len,
            eta_beta=eta_beta,
            eta_cell=eta_cell,
            eta_move=eta_move,
            turn_beta=turn_beta,
            turn_cost=turn_cost,
            move_rc=moves.move_rc,
            width=w,
        ),
        settings=kernel.KernelSettings(**kernel_settings),
        query=kernel.RunQuery(
            start=start,
            goal=goal,
            iterations=int(iterations),
            early_end=early_end,
            late_start=late_start,
            early_at=early_at,
            late_at=late_at,
            stage_began=stage_began,
            scale_floor=10.0 ** (-100.0 / max(1.0, own["alpha"])),
            rng=_seed_state(seed),
            t0=t0,
            deadline=stop_at,
            tau_stored=work.tau,
            frame_at=frame_at,
            free_cells=moves.free_cells,
            scratch=work.scratch,
        ),
        outputs=kernel.RunOutputs(
            best_path=best_path,
            best_dir=best_dir,
            series=series,
            stats=stats,
            frames=frames,
            frame_len=frame_len,
            marked=marked,
        ),
        hooks=hooks.build(settings.hooks, tables, h * w, n_moves, settings.beta),
    )
    best_len = kernel.run_colony(run)
    scratch = work.scratch
    walk_base = int(scratch.walks[0]) + 1
    field = kernel.incoming_field(
        work.tau, scratch.closed, walk_base, scratch.init_cells, int(scratch.walks[2]), run.tables,
        moves.incoming, scratch.bases,
        _eta_positive(settings, grid, problem.goal),
    )  # fmt: skip
    tau = None
    if want_tau:
        tau = kernel.materialise(
            work.tau, scratch.closed, walk_base, legal, eta_beta, scratch.bases
        )
    arena.give_back(work)

    done = int(stats[kernel.ITERATIONS_RUN])
    trace = Trace(
        iteration=np.arange(1, done + 1),
        seconds=series[kernel.S_SECONDS, :done],
        best_cost=series[kernel.S_BEST_COST, :done],
        extra={name: _reported(name, series[row, :done]) for name, row in EXTRA_SERIES.items()},
    )
    out_stats: dict[str, float] = {name: int(stats[i]) for name, i in STAT_NAMES.items()}
    out_stats["early_stage_end"] = int(stage_began[0]) if own["staged"] else 0
    out_stats["late_stage_start"] = int(stage_began[1]) if own["staged"] else 0
    out_stats.update(_death_rates(stats, series, own["ants"]))
    for name, i in ZERO_IS_ABSENT.items():  # absent when it never happened (no stagnation)
        if stats[i] > 0:
            out_stats[name] = int(stats[i])
    out_stats.update(_branching_stats(series[kernel.S_BRANCHING, :done]))
    frame_cells, frame_iterations = fields.frame_paths(frames, frame_len, frame_at, done)
    extras = {
        fields.PHEROMONE: field.reshape(h, w),
        fields.FRAMES: frame_cells,
        fields.FRAME_ITERATIONS: frame_iterations,
    }
    if stats[kernel.MARKS_PLACED] > 0:
        extras[fields.MARKS] = marked.reshape(h, w)
    if best_len == 0:
        why = "time budget" if stats[kernel.STOPPED_BY_TIME] else f"{done} iterations"
        message = f"no ant reached the goal in {why}"
        return Result(
            Status.EXHAUSTED, trace=trace, stats=out_stats, message=message, extras=extras
        ), tau
    cells = best_path[:best_len]
    path = np.stack([cells // w, cells % w], axis=1).astype(np.float64)
    return Result(Status.SOLVED, path=path, trace=trace, stats=out_stats, extras=extras), tau
