"""The compiled colony loop: every ant walk, choice and pheromone update of both ACO planners.

Everything here is numba `@njit(cache=True)` over flat arrays; `antbench.planners.aco.engine`
builds the arrays from a GridMap and a parameter set and turns the outputs into a Result. Cost per
iteration is proportional to the ants' walks, never to the map's area:

- pheromone is stored as `tau_stored`, the true value being `tau_stored * scale`; evaporation
  multiplies `scale` only, deposits add `delta / scale` to the edges that were walked, and a full
  pass (`renormalise`) happens only when `scale` nears underflow (every ~140 iterations with the
  paper's residue 0.2). The transition rule needs no rescaling: a common factor cancels in eq. 1.
- tabu lists are visit stamps: `closed[cell] == walk` means "this ant has been here"; a new walk
  takes a new stamp instead of clearing an array. Dead-end marks live in the same array as a
  stamp beyond the current walk (until the mark expires), so decaying marks need no pass either.
- move weights tau^alpha * eta^beta are cached per edge and refreshed only where pheromone was
  deposited (a common scale factor does not change a choice).
- nothing is filled per run either: the edge-sized arrays come from the engine's worker
  (`Scratch`, reused run after run), and a cell's edges get their pheromone and weights when the
  run first reaches it (`_init_cell`); the untouched rest is two numbers (`bases`), so the passes
  that were over every edge (the scale's fold, MAX-MIN's fills, the field) follow the cells the
  run reached.

A run is a sequence of named steps (`run_colony`): `_iteration` walks every ant (`_walk`, which
calls `_choose_move` at every move and `_mark_dead_end` at a dead end), takes each path that
reached the goal (`_take_path`), deposits the one path of MAX-MIN and ACS (`_deposit_one_path`),
updates the trails (`_update_trails`) and writes the iteration's records (`_record_iteration`);
`_finish` writes the run's last stats. What a run reads is one record, `ColonyRun`, grouped into
the map's tables, the colony's settings, the query and the outputs.

Randomness is a splitmix64 stream whose state is one uint64 passed in by the caller: nothing
global, nothing kept between runs, the same seed gives the same walk in any process.
"""

from __future__ import annotations

import math
import time
from typing import NamedTuple

import numpy as np
from numba import njit, objmode

from antbench.planners.aco.hooks import Hooks
from antbench.planners.aco.prefetch import prefetch

# Indices of the int64 `stats` output.
ANT_STEPS = 0
ITERATIONS_RUN = 1
ITERATION_OF_BEST = 2
DEAD_ENDS = 3
BACKTRACKS = 4
MARKS_PLACED = 5
RANDOM_MOVES = 6
ROULETTE_MOVES = 7
GREEDY_MOVES = 8
ANTS_AT_GOAL = 9
WALKS_CUT = 10
RENORMALISATIONS = 11
STOPPED_BY_TIME = 12
CELLS_MARKED = 13  # cells marked at the end of the run
ANTS_DIED = 14  # walks that ended with no move and no step back left
STAGNATION_ITERATION = 15  # 1-based; 0 = the colony never stagnated
REINITIALISATIONS = 16  # pheromone resets (MAX-MIN reinitialisation)
N_STATS = 17

# Rows of the float64 `series` output, one column per iteration.
S_SECONDS = 0
S_BEST_COST = 1
S_BEST_LENGTH = 2
S_ITERATION_BEST = 3
S_MEAN_ANT_COST = 4
S_GOAL_SHARE = 5
S_DEAD_ENDS = 6
S_BACKTRACKS = 7
S_MARKS_PLACED = 8
S_STAGNATION = 9
S_RANDOM_MOVES = 10
S_ROULETTE_MOVES = 11
S_GREEDY_MOVES = 12
S_ANTS_DIED = 13
# The lambda-branching factor (lambda = BRANCHING_LAMBDA) averaged over the cells of the best path
# so far, the goal excluded, on the trails the iteration's update left (before a MAX-MIN reset:
# the state its convergence test reads); `_branching`; docs/aco.md, "The lambda-branching factor".
S_BRANCHING = 14
N_SERIES = 15

# Stutzle and Hoos's lambda for the lambda-branching factor.
BRANCHING_LAMBDA = 0.05

# Which stuck cells are marked "not to go" (KernelSettings.mark_rule).
MARK_STUCK = 0  # every one (the paper's words)
MARK_DEAD_END = 1  # a cell with at most one open neighbour
MARK_POCKET = 2  # a cell whose marking can lengthen no route (`_pocket_mark_ok`)

# Choice modes of the staged rule.
MODE_ROULETTE = 0
MODE_RANDOM = 1
MODE_GREEDY = 2

# Which ants deposit (KernelSettings.deposit).
DEPOSIT_ALL = 0  # every ant that reached the goal (Ant System)
DEPOSIT_ITERATION_BEST = 1  # the iteration's best ant, or the best so far every k-th (MAX-MIN)
DEPOSIT_GLOBAL_BEST = 2  # the best ant so far (Ant Colony System)

# A mark's stamp when it lasts the rest of the run: the largest int32, the stamps' type
# (`layout.STAMP_DTYPE`); the arena keeps every walk number below it (`arena.take`).
FOREVER = (1 << 31) - 1

# Pheromone kept at or above this after a renormalisation, so that weights never underflow to 0.
TAU_FLOOR = 1e-250
# How many ant steps between clock reads inside an iteration (when a time limit is set).
STEPS_PER_CLOCK_READ = 16384
# Loops over edges spread over the map (deposits along a path, the update of the touched edges)
# ask for the lines of the edge this many ahead (`prefetch`): at 512x512 those arrays are 16 MB.
AHEAD = 16

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_MIX1 = np.uint64(0xBF58476D1CE4E5B9)
_MIX2 = np.uint64(0x94D049BB133111EB)
_TO_UNIT = 1.0 / 9007199254740992.0  # 2**-53


@njit(cache=True)
def next_uniform(state: np.uint64) -> tuple[np.uint64, float]:
    """splitmix64: the advanced state and a uniform float in [0, 1).

    Scalars in and out, so that the hot loop keeps the state in a register (an array argument
    would cost a reference-count round trip per call).
    """
    state = state + _GOLDEN
    z = state
    z = (z ^ (z >> np.uint64(30))) * _MIX1
    z = (z ^ (z >> np.uint64(27))) * _MIX2
    z = z ^ (z >> np.uint64(31))
    return state, float(z >> np.uint64(11)) * _TO_UNIT


@njit(cache=True)
def _clock() -> float:
    with objmode(now="float64"):
        now = time.perf_counter()
    return now


@njit(cache=True)
def pheromone_update(
    tau_stored: np.ndarray,
    scale: float,
    delta: np.ndarray,
    touched: np.ndarray,
    n_touched: int,
    keep: float,
    scale_floor: float,
) -> tuple[float, bool]:
    """Eq. 2 on every edge at once: tau <- keep * tau + sum of deposits.

    `keep` is the paper's residue rho, or 1 - rho in the evaporation form. Only the scale and the
    walked edges are touched. Returns the new scale and whether a full renormalisation ran.
    """
    scale = _evaporate_and_deposit(tau_stored, scale, delta, touched, n_touched, keep)
    if scale < scale_floor:
        renormalise(tau_stored, scale)
        return 1.0, True
    return scale, False


@njit(cache=True)
def _evaporate_and_deposit(
    tau_stored: np.ndarray,
    scale: float,
    delta: np.ndarray,
    touched: np.ndarray,
    n_touched: int,
    keep: float,
) -> float:
    """Eq. 2's evaporation (the scale) and the deposits on the walked edges; the new scale. The
    fold of a scale near underflow is the caller's (`pheromone_update`, or the run's lazy
    `_fold_scale`)."""
    scale *= keep
    for i in range(n_touched):
        if i + AHEAD < n_touched:  # the lines of an edge a few ahead (they are spread wide)
            prefetch(tau_stored, touched[i + AHEAD])
            prefetch(delta, touched[i + AHEAD])
        edge = touched[i]
        tau_stored[edge] += delta[edge] / scale
        delta[edge] = 0.0
    return scale


@njit(cache=True)
def renormalise(tau_stored: np.ndarray, scale: float) -> None:
    """Fold the scale into the stored values (the only pass over every edge; rare)."""
    for edge in range(tau_stored.size):
        value = tau_stored[edge] * scale
        tau_stored[edge] = value if value > TAU_FLOOR else TAU_FLOOR


@njit(cache=True)
def refresh_weights(
    weight: np.ndarray,
    tau_stored: np.ndarray,
    eta_beta: np.ndarray,
    alpha: float,
    edges: np.ndarray,
    n_edges: int,
) -> None:
    """weight = tau^alpha * eta^beta (eq. 1's numerator up to the common scale) on `edges`."""
    for i in range(n_edges):
        if i + AHEAD < n_edges:
            ahead = edges[i + AHEAD]
            prefetch(weight, ahead)
            prefetch(tau_stored, ahead)
            prefetch(eta_beta, ahead)
        edge = edges[i]
        tau = tau_stored[edge]
        weight[edge] = (tau if alpha == 1.0 else tau**alpha) * eta_beta[edge]


@njit(cache=True)
def refresh_all_weights(
    weight: np.ndarray, tau_stored: np.ndarray, eta_beta: np.ndarray, alpha: float
) -> None:
    for edge in range(weight.size):
        tau = tau_stored[edge]
        weight[edge] = (tau if alpha == 1.0 else tau**alpha) * eta_beta[edge]


@njit(cache=True)
def _path_cost(
    path_dir: np.ndarray, length: int, step_len: np.ndarray, turn_cost: np.ndarray
) -> tuple[float, float]:
    """(length, weighted turn cost) of a walked path given the move index into each cell."""
    total = 0.0
    turns = 0.0
    for i in range(1, length):
        total += step_len[path_dir[i]]
        if i >= 2:
            turns += turn_cost[path_dir[i - 1], path_dir[i]]
    return total, turns


@njit(cache=True)
def _stagnation(
    best_path: np.ndarray,
    best_dir: np.ndarray,
    best_len: int,
    legal: np.ndarray,
    move_delta: np.ndarray,
    closed: np.ndarray,
    open_below: int,
    weight: np.ndarray,
    turn_beta: np.ndarray,
    use_turn: bool,
    floor_w: float,
    eta_beta: np.ndarray,
    hooks: Hooks,
) -> float:
    """Mean normalised entropy of the choice at each cell of the best path (1 uniform, 0 settled).

    A move counts when it is legal and its target is not marked (closed[target] < open_below).
    floor_w > 0: the MAX-MIN lower bound on tau^alpha (read lazily, see `bounded_update`).
    """
    n_moves = move_delta.size
    total = 0.0
    counted = 0
    for i in range(best_len - 1):
        cell = best_path[i]
        heading = best_dir[i]
        s = 0.0
        count = 0
        for k in range(n_moves):
            edge = cell * n_moves + k
            if legal[edge] and closed[cell + move_delta[k]] < open_below:
                w = max(weight[edge], floor_w * eta_beta[edge])
                if hooks.additive:
                    w *= (hooks.distance[edge] + hooks.turn_add[heading, k]) ** hooks.neg_beta
                s += w * (turn_beta[heading, k] if use_turn else 1.0)
                count += 1
        if count < 2 or s <= 0.0:
            continue
        h = 0.0
        for k in range(n_moves):
            edge = cell * n_moves + k
            if legal[edge] and closed[cell + move_delta[k]] < open_below:
                w = max(weight[edge], floor_w * eta_beta[edge])
                if hooks.additive:
                    w *= (hooks.distance[edge] + hooks.turn_add[heading, k]) ** hooks.neg_beta
                p = w * (turn_beta[heading, k] if use_turn else 1.0) / s
                if p > 0.0:
                    h -= p * math.log(p)
        total += h / math.log(count)
        counted += 1
    return total / counted if counted > 0 else math.nan


@njit(cache=True)
def _branching(
    best_path: np.ndarray,
    best_len: int,
    legal: np.ndarray,
    tau_stored: np.ndarray,
    scale: float,
    tau_floor: float,
    n_moves: int,
) -> float:
    """The lambda-branching factor (lambda = BRANCHING_LAMBDA) averaged over the cells of a path,
    the goal excluded; nan for no path.

    At cell i the branches are i's legal moves (the map's: marks and tabu lists do not count)
    with their true pheromone tau_ij = max(stored * scale, tau_floor);
    b(i) = #{j : tau_ij >= tau_floor + lambda (max_j tau_ij - tau_floor)}. tau_floor is the
    colony's lower trail limit: MAX-MIN's tau_min, ACS's tau0 (its local update pulls every
    walked edge back to it), 0 for Ant System and the modified colony. Where an edge of i rests
    on the floor this is Stutzle and Hoos's tau_min_i + lambda (tau_max_i - tau_min_i). 1 = one
    branch stands out at every cell (converged); the number of legal moves = uniform. Costs the
    path's cells times the moves.
    """
    total = 0.0
    counted = 0
    for i in range(best_len - 1):
        base = best_path[i] * n_moves
        hi = -math.inf
        for k in range(n_moves):
            if legal[base + k]:
                hi = max(hi, tau_stored[base + k] * scale, tau_floor)
        if hi == -math.inf:
            continue
        cutoff = tau_floor + BRANCHING_LAMBDA * (hi - tau_floor)
        b = 0
        for k in range(n_moves):
            if legal[base + k] and max(tau_stored[base + k] * scale, tau_floor) >= cutoff:
                b += 1
        total += b
        counted += 1
    return total / counted if counted > 0 else math.nan


@njit(cache=True)
def _deposit_path(
    path: np.ndarray,
    path_dir: np.ndarray,
    plen: int,
    amount: float,
    n_moves: int,
    reverse_move: np.ndarray,
    symmetric: bool,
    delta: np.ndarray,
    touched: np.ndarray,
    n_touched: int,
) -> int:
    """Eq. 3: `amount` on every move of a path (and on its reverse when symmetric); returns the
    new count of touched edges."""
    for i in range(1, plen):
        if i + AHEAD < plen:
            prefetch(delta, path[i + AHEAD - 1] * n_moves)
            if symmetric:
                prefetch(delta, path[i + AHEAD] * n_moves)
        edge = path[i - 1] * n_moves + path_dir[i]
        if delta[edge] == 0.0:
            touched[n_touched] = edge
            n_touched += 1
        delta[edge] += amount
        if symmetric:
            back = path[i] * n_moves + reverse_move[path_dir[i]]
            if delta[back] == 0.0:
                touched[n_touched] = back
                n_touched += 1
            delta[back] += amount
    return n_touched


@njit(cache=True)
def _deposit_cells(
    path: np.ndarray,
    plen: int,
    amount: float,
    legal: np.ndarray,
    move_delta: np.ndarray,
    reverse_move: np.ndarray,
    delta: np.ndarray,
    touched: np.ndarray,
    n_touched: int,
) -> int:
    """Pheromone on cells (`pheromone="cell"`): `amount` on every legal edge into every cell of
    a path, the start included, so that all edges into a cell hold one value; returns the new
    count of touched edges. Legal moves are symmetric, so the edge into `cell` by move k exists
    when the move back, reverse_move[k], is legal from `cell`."""
    n_moves = move_delta.size
    for i in range(plen):
        cell = path[i]
        for k in range(n_moves):
            back = reverse_move[k]
            if legal[cell * n_moves + back]:
                edge = (cell + move_delta[back]) * n_moves + k
                if delta[edge] == 0.0:
                    touched[n_touched] = edge
                    n_touched += 1
                delta[edge] += amount
    return n_touched


@njit(cache=True, inline="always", _nrt=False)
def _turn_count(path_dir: np.ndarray, length: int) -> int:
    """Heading changes along a walked path (`best_ties="fewer_turns"`)."""
    n = 0
    for i in range(2, length):
        n += path_dir[i] != path_dir[i - 1]
    return n


@njit(cache=True)
def bounded_update(
    tau_stored: np.ndarray,
    scale: float,
    delta: np.ndarray,
    touched: np.ndarray,
    n_touched: int,
    keep: float,
    tau_min_old: float,
    tau_min: float,
    tau_max: float,
) -> float:
    """Eq. 2 with MAX-MIN bounds: tau <- min(max(keep * tau + deposit, tau_min), tau_max).

    The lower bound is kept lazily: the true value of an edge is max(stored * scale, tau_min),
    which stays exact for the edges nobody touched while tau_min does not fall and
    keep * tau_min_old < tau_min. tau_min does fall when a better path has more moves (it follows
    the best path's cost and its number of decisions): `_update_trails` then writes the old bound
    into every edge first. Only the walked edges are written here; the walk reads
    max(weight, floor) instead of a pass over every edge. Returns the new scale (its fold near
    underflow is the caller's).
    """
    old_scale = scale
    scale *= keep
    for i in range(n_touched):
        edge = touched[i]
        old = max(tau_stored[edge] * old_scale, tau_min_old)
        value = min(max(keep * old + delta[edge], tau_min), tau_max)
        tau_stored[edge] = value / scale
        delta[edge] = 0.0
    return scale


@njit(cache=True)
def deposited_only_update(
    tau_stored: np.ndarray,
    scale: float,
    delta: np.ndarray,
    touched: np.ndarray,
    n_touched: int,
    keep: float,
) -> None:
    """ACS's global update: tau <- keep * tau + deposit on the deposited edges only; every other
    edge keeps its value (the scale does not change)."""
    for i in range(n_touched):
        edge = touched[i]
        tau_stored[edge] = keep * tau_stored[edge] + delta[edge] / scale
        delta[edge] = 0.0


@njit(cache=True)
def nearest_neighbour_length(
    legal: np.ndarray,
    move_delta: np.ndarray,
    step_len: np.ndarray,
    eta_beta: np.ndarray,
    start: int,
    goal: int,
) -> float:
    """Length of one greedy walk by the heuristic alone (ACS's nearest-neighbour tour L_nn on a
    grid): the most attractive unvisited cell each step, stepping back when stuck; 0 when the
    walk never reaches the goal."""
    n_moves = move_delta.size
    n_cells = legal.size // n_moves
    seen = np.zeros(n_cells, dtype=np.uint8)
    path = np.empty(n_cells, dtype=np.int64)
    path_dir = np.empty(n_cells, dtype=np.int64)
    path[0] = start
    plen = 1
    seen[start] = 1
    while plen > 0:
        cur = path[plen - 1]
        if cur == goal:
            length = 0.0
            for i in range(1, plen):
                length += step_len[path_dir[i]]
            return length
        best = -1
        best_w = -1.0
        for k in range(n_moves):
            edge = cur * n_moves + k
            if legal[edge] and not seen[cur + move_delta[k]] and eta_beta[edge] > best_w:
                best = k
                best_w = eta_beta[edge]
        if best < 0:
            plen -= 1
            continue
        nxt = cur + move_delta[best]
        seen[nxt] = 1
        path[plen] = nxt
        path_dir[plen] = best
        plen += 1
    return 0.0


class MapTables(NamedTuple):
    """The map's moves and the colony's static weights, flat: move k from cell c is entry
    c * moves + k. Read-only (cached per map by `setup_cache`)."""

    legal: np.ndarray  # uint8 (cells * moves): move k legal from cell c
    move_bits: np.ndarray  # uint8 (cells): bit k set when move k is legal (`layout.move_bits`)
    move_delta: np.ndarray  # int64 (moves): index offset of each move
    reverse_move: np.ndarray  # int64 (moves): the move that undoes move k
    step_len: np.ndarray  # float64 (moves)
    eta_beta: np.ndarray  # float64 (cells * moves): static heuristic ** beta, 0 where illegal
    # eta_beta as a product on a legal move k from cell c: eta_cell[c + delta_k] * eta_move[k],
    # one factor all ones (`tables.heuristic_factors`); what MAX-MIN's floor reads on each step,
    # 2 MB at 512x512 instead of eta_beta's 16 MB. Read only when settings.bounded (ones(1) else).
    eta_cell: np.ndarray  # float64 (cells)
    eta_move: np.ndarray  # float64 (moves)
    turn_beta: np.ndarray  # float64 (moves + 1, moves): turning operator ** beta by heading
    turn_cost: np.ndarray  # float64 (moves + 1, moves): 1 - h(theta) for the path cost
    move_rc: np.ndarray  # int64 (moves, 2): (row, column) step of each move
    width: int  # the map's columns (a cell is row * width + column)


class KernelSettings(NamedTuple):
    """The colony's parameters as the compiled loop reads them (`ColonySettings.kernel`, built
    from the planner's declarations; each field in the Python type the loop is compiled for)."""

    ants: int
    alpha: float
    keep: float  # the residue rho, or 1 - rho in the evaporation form
    q: float
    tau0: float
    tau0_nearest_neighbour: bool  # tau0 = 1 / (free cells * L_nn), ACS
    turn_weight_deposit: float  # turn weight in the cost that sets the deposit
    turn_weight_best: float  # turn weight in the cost that picks the best path
    use_turn: bool
    backtrack: bool
    max_backtrack: int
    mark: bool
    mark_rule: int  # MARK_STUCK, MARK_DEAD_END or MARK_POCKET
    mark_lifetime: int  # iterations a mark lasts; <= 0: the rest of the run
    staged: bool
    stage_per_ant: bool  # one stage draw per walk instead of per move
    early_random: float
    late_greedy: float
    symmetric: bool  # deposits (and local updates) also go on the reverse edge
    deposit: int  # DEPOSIT_ALL, DEPOSIT_ITERATION_BEST or DEPOSIT_GLOBAL_BEST
    global_best_every: int  # with DEPOSIT_ITERATION_BEST: every k-th iteration the best so far
    evaporate_all: bool  # False: only the deposited edges evaporate (ACS)
    bounded: bool  # MAX-MIN pheromone bounds
    p_best: float
    reinit_after: int  # MAX-MIN: reset after this many iterations without a better path; 0 none
    # MAX-MIN as Stutzle and Hoos: reset only once the lambda-branching factor on the best path is
    # at most this (and reinit_after iterations passed without a better path; the "all ants on
    # one path" trigger is then off); 0 = the clock of reinit_after alone
    reinit_branching: float
    trail_smoothing: float  # a reset moves tau by this share towards tau_max; 1 = to tau_max
    gb_schedule: bool  # Stutzle and Hoos's schedule of restart-best deposits (25/5/3/2/1)
    q0: float  # ACS: probability of taking the most attractive move
    xi: float  # ACS local update tau <- (1 - xi) tau + xi tau0 after each move; 0 off
    max_steps: int


class RunQuery(NamedTuple):
    """This run: the query, its iteration count and stage bounds, the clock and the random state,
    the pheromone it starts from."""

    start: int
    goal: int
    iterations: int
    early_end: int
    late_start: int
    early_at: float  # perf_counter() value that also ends the early stage (stage_clock); inf
    late_at: float  # and that also begins the late stage; inf
    stage_began: np.ndarray  # int64 (2): the iterations the roulette and late stages began,
    # early_end and late_start unless the clock began them first (written here)
    scale_floor: float
    rng: np.ndarray  # uint64 (1): splitmix64 state, updated in place
    t0: float
    deadline: float  # perf_counter() value to stop at; inf for none
    tau_stored: np.ndarray  # float64 (cells * moves): pheromone, updated in place; only the
    # edges of the cells the run initialises (`Scratch.init_cells`) hold it, the rest read
    # Scratch.bases
    frame_at: np.ndarray  # int64 (frames): 1-based iterations after which the best path is kept
    free_cells: int  # cells with a legal move (ACS's n in tau0 = 1 / (n L_nn))
    scratch: Scratch  # the per-run arrays, reused from run to run by the engine's worker


class Scratch(NamedTuple):
    """The arrays a run works in, reused by the next run in the same worker (`arena`), so that a
    run's setup is in proportion to what it touches, not to the map's edges: nothing here is
    cleared or filled per run. A cell's edges hold this run's pheromone and weights from the
    first time the run reaches the cell (`_init_cell`); until then they read `bases`.
    `closed` keeps the tabu stamps of earlier runs (all <= walks[0]), `delta` is all zero
    between runs."""

    closed: np.ndarray  # int32 (cells): tabu stamps and marks (`run_colony`), <= walks[0] before
    weight: np.ndarray  # float64 (edges): tau^alpha * eta^beta in stored units
    delta: np.ndarray  # float64 (edges): the iteration's deposits; all zero between runs
    touched: np.ndarray  # int32 (edges): the edges with a deposit
    init_cells: np.ndarray  # int64 (cells): the cells initialised in this run, in order
    # int64 (3): the last walk number before the run (in), after it and the cells the run
    # initialised (out)
    walks: np.ndarray
    # float64 (3): out: an uninitialised cell's legal and illegal edges' true pheromone, and
    # MAX-MIN's tau_min written into the legal edges with eta > 0 at the end (0: none)
    bases: np.ndarray


class RunOutputs(NamedTuple):
    """What the run writes, in place."""

    best_path: np.ndarray  # int64 (cells)
    best_dir: np.ndarray  # int64 (cells)
    series: np.ndarray  # float64 (N_SERIES, iterations)
    stats: np.ndarray  # int64 (N_STATS)
    frames: np.ndarray  # int64 (frames, cells): the best path after each frame_at iteration
    frame_len: np.ndarray  # int64 (frames): its cells (0: no path yet, or never reached)
    marked: np.ndarray  # uint8 (cells): 1 where a mark holds at the end (written if any was placed)


class ColonyRun(NamedTuple):
    """Everything one colony run reads and writes, grouped by what it is (numba takes named
    tuples, nested ones too). The engine builds it from a GridMap, a ColonySettings and a query."""

    tables: MapTables
    settings: KernelSettings
    query: RunQuery
    outputs: RunOutputs
    hooks: Hooks  # the variants' hooks (antbench.planners.aco.hooks), all off for the built-ins


class Work(NamedTuple):
    """The run's scratch arrays, allocated once per run (`_work`)."""

    closed: np.ndarray  # int32 (cells): tabu stamps and marks, see `run_colony`
    init_cells: np.ndarray  # int64 (cells): the cells whose edges this run initialised
    path: np.ndarray  # int64 (cells): the walking ant's cells
    path_dir: np.ndarray  # int64 (cells): the move into each of them (no_heading first)
    first_path: np.ndarray  # int64 (cells): the iteration's first path to the goal
    ib_path: np.ndarray  # int64: the iteration's best path (iteration-best deposits only)
    ib_dir: np.ndarray
    delta: np.ndarray  # float64 (edges): the iteration's deposits
    touched: np.ndarray  # int32 (edges): the edges with a deposit, n_touched of them
    weight: np.ndarray  # float64 (edges): tau^alpha * eta^beta in stored units
    cum: np.ndarray  # float64 (moves): running sum of the candidates' weights
    cand_w: np.ndarray  # float64 (moves): each candidate's weight (0 if closed)
    counts: np.ndarray  # int64 (N_COUNTS): this iteration's counters
    floats: np.ndarray  # float64 (N_FLOATS): the run's changing numbers
    rb_path: np.ndarray  # int64: the best path since the last reset (Stutzle and Hoos's schedule)
    rb_dir: np.ndarray
    pocket_no: np.ndarray  # uint8 (cells): the pocket rule's cached "no" verdicts
    ring_cell: np.ndarray  # int64 (9): the pocket rule's scratch over a cell's 3x3 ring
    ring_via: np.ndarray  # float64 (9)
    ring_dist: np.ndarray  # float64 (9, 9)
    ring_nodes: np.ndarray  # int64 (9): the ring slots that hold a cell


# Slots of Work.counts: the iteration's counters (reset each iteration) and the run's ints.
C_DEAD = 0  # times an ant found no feasible move
C_DIED = 1  # walks that ended in a dead end
C_BACK = 2  # steps back
C_MARKS = 3  # marks placed
C_RANDOM = 4  # moves by each choice mode
C_ROULETTE = 5
C_GREEDY = 6
C_REACHED = 7  # ants that reached the goal
C_TOUCHED = 8  # edges with a deposit (Work.touched[:n])
C_IB_LEN = 9  # cells of the iteration's best path (iteration-best deposits)
C_FIRST_LEN = 10  # cells of the iteration's first path to the goal
C_ONE_PATH = 11  # 1 while every path this iteration equals the first (tracked only if needed)
C_BEST_LEN = 12  # cells of the best path so far (0 = none yet)
C_LAST_CHANGE = 13  # iteration of the last better path or reset (MAX-MIN reinitialisation)
C_RB_LEN = 14  # cells of the best path since the last reset (0 = none)
C_LAST_RESET = 15  # iteration of the last reset (0 before any)
C_N_INIT = 16  # cells initialised so far in this run (Work.init_cells[:n])
# the stamp of a cell initialised in this run (walks[0] + 1); the run's walks are numbered from
# it + 1, so a stamp below it is an earlier run's and the cell is open and uninitialised
C_WALK_BASE = 17
C_ITERATION_COUNTS = 8  # slots 0..7 are reset at the start of every iteration
N_COUNTS = 18

# Slots of Work.floats.
F_BEST_COST = 0  # planner cost of the best path so far
F_BEST_LENGTH = 1
F_BEST_DEPOSIT_COST = 2  # its cost as the deposit reads it
F_IT_BEST = 3  # the iteration's best cost
F_IT_BEST_DEPOSIT = 4  # the iteration's best deposit cost (iteration-best deposits)
F_COST_SUM = 5  # sum of the costs of the iteration's paths
F_SCALE = 6  # true pheromone = stored * scale
F_TAU_MIN = 7  # MAX-MIN bounds (0 and inf without)
F_TAU_MAX = 8
F_FLOOR_W = 9  # tau_min ** alpha in stored units (the walk's lower bound on a weight); 0 none
F_TAU0 = 10  # the initial pheromone (ACS's nearest-neighbour rule may set it)
F_RB_COST = 11  # deposit cost of the best path since the last reset
F_BRANCHING = 12  # the iteration's lambda-branching factor (before a reset; nan before a path)
F_BASE = 13  # stored pheromone of every legal edge of a cell not yet initialised in this run
F_BASE_ILLEGAL = 14  # the same for its illegal edges (they differ after MAX-MIN's smoothing)
N_FLOATS = 15


@njit(cache=True)
def _mmas_bounds(q: float, keep: float, cost: float, decisions: int, n_moves: int, p_best: float):
    """MAX-MIN's tau_max = Q / ((1 - keep) L_best) and tau_min from p_best (Stutzle and Hoos 2000,
    eq. 11), with n = the best path's decisions and avg = half the moves per cell."""
    tau_max = q / ((1.0 - keep) * cost)
    root = p_best ** (1.0 / max(1, decisions))
    avg = max(2.0, n_moves / 2.0)
    tau_min = tau_max * (1.0 - root) / ((avg - 1.0) * root)
    return tau_max, min(tau_min, tau_max)


@njit(cache=True, inline="always", _nrt=False)
def _init_cell(run: ColonyRun, work: Work, cell: int) -> None:
    """The first time this run reaches `cell`: its edges take the pheromone every untouched edge
    holds (the bases) and their weights; the cell is stamped as initialised."""
    tables, tau_stored = run.tables, run.query.tau_stored
    eta_beta, weight = tables.eta_beta, work.weight
    bits = tables.move_bits[cell]  # the legal moves (a byte per cell: fewer lines than `legal`)
    alpha = run.settings.alpha
    n_moves = tables.move_delta.size
    base_legal, base_illegal = work.floats[F_BASE], work.floats[F_BASE_ILLEGAL]
    first = cell * n_moves
    # a variant's initial pheromone per edge (hooks.tau_init), until the first fill of every edge
    own_init = run.hooks.tau_init.size > 1 and run.hooks.scratch[2] > 0.0
    for edge in range(first, first + n_moves):
        is_legal = (bits >> (edge - first)) & 1
        tau = base_legal if is_legal else base_illegal
        if own_init and is_legal:
            tau = base_legal * run.hooks.tau_init[edge] / work.floats[F_TAU0]
        tau_stored[edge] = tau
        weight[edge] = (tau if alpha == 1.0 else tau**alpha) * eta_beta[edge]
    work.closed[cell] = work.counts[C_WALK_BASE]
    work.init_cells[work.counts[C_N_INIT]] = cell
    work.counts[C_N_INIT] += 1


@njit(cache=True, _nrt=False)
def _fold_scale(run: ColonyRun, work: Work, scale: float) -> None:
    """`renormalise` on the edges this run initialised, and on the bases (which stand for every
    other edge): the same arithmetic per edge as a pass over all of them."""
    tau_stored, cells = run.query.tau_stored, work.init_cells
    n_moves = run.tables.move_delta.size
    for i in range(work.counts[C_N_INIT]):
        first = cells[i] * n_moves
        for edge in range(first, first + n_moves):
            value = tau_stored[edge] * scale
            tau_stored[edge] = value if value > TAU_FLOOR else TAU_FLOOR
    for slot in (F_BASE, F_BASE_ILLEGAL):
        value = work.floats[slot] * scale
        work.floats[slot] = value if value > TAU_FLOOR else TAU_FLOOR


@njit(cache=True, _nrt=False)
def _fill_all(run: ColonyRun, work: Work, value: float) -> None:
    """Every edge to `value` (MAX-MIN's start at tau_max and its reset): the initialised edges
    and the bases."""
    tau_stored, cells = run.query.tau_stored, work.init_cells
    n_moves = run.tables.move_delta.size
    for i in range(work.counts[C_N_INIT]):
        first = cells[i] * n_moves
        for edge in range(first, first + n_moves):
            tau_stored[edge] = value
    work.floats[F_BASE] = value
    work.floats[F_BASE_ILLEGAL] = value
    run.hooks.scratch[2] = 0.0  # hooks.tau_init no longer holds for untouched edges


@njit(cache=True, _nrt=False)
def _smooth_all(
    run: ColonyRun, work: Work, scale: float, tau_floor: float, tau_max: float, share: float
) -> None:
    """MAX-MIN's trail smoothing, tau <- tau + share (tau_max - tau) on every legal edge, with
    the lazy lower bound folded in (share 0 folds it in alone); stores true values (the caller
    sets the scale to 1). On the initialised edges and on the bases."""
    tau_stored, cells, legal = run.query.tau_stored, work.init_cells, run.tables.legal
    n_moves = run.tables.move_delta.size
    for i in range(work.counts[C_N_INIT]):
        first = cells[i] * n_moves
        for edge in range(first, first + n_moves):
            t = max(tau_stored[edge] * scale, tau_floor)
            tau_stored[edge] = t + share * (tau_max - t) if legal[edge] else t
    t = max(work.floats[F_BASE] * scale, tau_floor)
    work.floats[F_BASE] = t + share * (tau_max - t)
    work.floats[F_BASE_ILLEGAL] = max(work.floats[F_BASE_ILLEGAL] * scale, tau_floor)


@njit(cache=True, _nrt=False)
def _refresh_initialised_weights(run: ColonyRun, work: Work) -> None:
    """`refresh_all_weights` on the initialised cells (the others get theirs when initialised)."""
    tau_stored, cells, weight = run.query.tau_stored, work.init_cells, work.weight
    eta_beta, alpha = run.tables.eta_beta, run.settings.alpha
    n_moves = run.tables.move_delta.size
    for i in range(work.counts[C_N_INIT]):
        first = cells[i] * n_moves
        for edge in range(first, first + n_moves):
            tau = tau_stored[edge]
            weight[edge] = (tau if alpha == 1.0 else tau**alpha) * eta_beta[edge]


@njit(cache=True)
def _work(tables: MapTables, settings: KernelSettings, tau_stored: np.ndarray) -> Work:
    """Scratch arrays allocated afresh, with the weights of the starting pheromone on every
    edge (for tests that drive a step alone; a run takes its arrays from `RunQuery.scratch`)."""
    n_cells = tables.legal.size // tables.move_delta.size
    work = _work_in(
        tables,
        settings,
        np.zeros(n_cells, dtype=np.int32),
        np.empty(n_cells, dtype=np.int64),
        np.zeros(tau_stored.size, dtype=np.float64),
        np.empty(tau_stored.size, dtype=np.int32),
        np.empty(tau_stored.size, dtype=np.float64),
    )
    refresh_all_weights(work.weight, tau_stored, tables.eta_beta, settings.alpha)
    return work


@njit(cache=True)
def _work_in(
    tables: MapTables,
    settings: KernelSettings,
    closed: np.ndarray,
    init_cells: np.ndarray,
    delta: np.ndarray,
    touched: np.ndarray,
    weight: np.ndarray,
) -> Work:
    """The run's scratch: the edge-sized arrays given (reused between runs), the rest allocated
    without being written (np.empty; the pocket rule's per-cell cache is zeroed)."""
    n_moves = tables.move_delta.size
    n_cells = tables.legal.size // n_moves
    ib_cells = n_cells if settings.deposit == DEPOSIT_ITERATION_BEST else 1
    rb_cells = n_cells if settings.gb_schedule else 1
    pocket_cells = n_cells if settings.mark_rule == MARK_POCKET else 1
    return Work(
        closed=closed,
        init_cells=init_cells,
        path=np.empty(n_cells, dtype=np.int64),
        path_dir=np.empty(n_cells, dtype=np.int64),
        first_path=np.empty(n_cells, dtype=np.int64),
        ib_path=np.empty(ib_cells, dtype=np.int64),
        ib_dir=np.empty(ib_cells, dtype=np.int64),
        delta=delta,
        touched=touched,
        weight=weight,
        cum=np.empty(n_moves, dtype=np.float64),
        cand_w=np.empty(n_moves, dtype=np.float64),
        counts=np.zeros(N_COUNTS, dtype=np.int64),
        floats=np.zeros(N_FLOATS, dtype=np.float64),
        rb_path=np.empty(rb_cells, dtype=np.int64),
        rb_dir=np.empty(rb_cells, dtype=np.int64),
        pocket_no=np.zeros(pocket_cells, dtype=np.uint8),
        ring_cell=np.empty(9, dtype=np.int64),
        ring_via=np.empty(9, dtype=np.float64),
        ring_dist=np.empty((9, 9), dtype=np.float64),
        ring_nodes=np.empty(9, dtype=np.int64),
    )


@njit(cache=True)
def _initial_tau0(tables: MapTables, settings: KernelSettings, query: RunQuery) -> float:
    """tau0: as given, or by ACS's rule (tau0 = 1 / (free cells * L_nn)); every edge starts at
    it (`run_colony` sets the bases)."""
    tau0 = settings.tau0
    if settings.tau0_nearest_neighbour:
        legal, move_delta = tables.legal, tables.move_delta
        l_nn = nearest_neighbour_length(
            legal, move_delta, tables.step_len, tables.eta_beta, query.start, query.goal
        )
        n_free = max(1, query.free_cells)
        if l_nn > 0.0:
            tau0 = 1.0 / (n_free * l_nn)
    return tau0


@njit(cache=True, inline="always", _nrt=False)
def _choose_move(
    state: np.uint64,
    mode: int,
    total: float,
    count: int,
    cum: np.ndarray,
    cand_w: np.ndarray,
    cand_ok: np.ndarray,
    order: np.ndarray,
    tolerance: float,
    true_factor: float,
) -> tuple[np.uint64, int]:
    """The choice of one move among the candidates (count open, cand_ok[k] for each, total
    weight), by `mode`: the paper's roulette, a uniform draw among the open moves, or the most
    attractive move (candidates met in `order`; with `tolerance` > 0 a candidate within it of the
    running maximum, in true weights cand_w * true_factor, ties with it: MAACO's code)."""
    n_moves = cand_w.size
    state, u = next_uniform(state)
    if mode == MODE_ROULETTE:
        # The paper's roulette: subtract each probability from R until R <= 0, i.e. the first
        # move whose running sum of weights exceeds R * total.
        target = u * total
        k = 0
        while k < n_moves - 1 and cum[k] <= target:
            k += 1
    elif mode == MODE_RANDOM:
        nth = min(int(u * count), count - 1)
        k = 0
        while True:
            if cand_ok[k]:
                if nth == 0:
                    break
                nth -= 1
            k += 1
    else:
        # The most probable move; ties broken uniformly by a second draw.
        k = -1
        ties = 0
        top = 0.0
        for i in range(n_moves):
            j = order[i]
            if not cand_ok[j]:
                continue
            value = cand_w[j] * true_factor if tolerance > 0.0 else cand_w[j]
            if k < 0 or value > top:
                k = j
                top = value
                ties = 1
            elif value == top or abs(value - top) < tolerance:
                ties += 1
                state, u = next_uniform(state)
                if u * ties < 1.0:
                    k = j
    return state, k


@njit(cache=True, _nrt=False)
def _pocket_mark_ok(cur: int, walk: int, tables: MapTables, work: Work) -> bool:
    """May `cur` become "not to go" for every ant (mark_rule "pocket")? Yes when every two open
    cells one legal move from `cur` are joined inside its 3x3 ring (through open cells, by the
    map's own legal moves) by a detour no longer than the two moves through `cur`.

    Open = a free cell not marked: marks by any ant count as blocked, any ant's trail (stamps
    <= walk) as open. Then every route through `cur` has a detour as short, so marking it never
    lengthens the shortest path between two open cells; by induction over the marks (each judged
    on the marks standing), no sequence of such marks cuts the start from the goal or lengthens
    the optimum. A pocket's end and its corners pass, so a pocket of any width fills from its end
    to its mouth as ants keep getting stuck in it; a cell on a straight wall or in open space does
    not. Local (the ring only), so it costs a constant, paid only when an ant is stuck; it needs
    no optimum and no start-goal bookkeeping. Tests: tests/test_aco_pocket_marks.py; docs/aco.md,
    "Marks".
    """
    move_bits, move_delta, move_rc = tables.move_bits, tables.move_delta, tables.move_rc
    step_len, reverse_move, closed = tables.step_len, tables.reverse_move, work.closed
    ring_cell, via, dist, nodes = work.ring_cell, work.ring_via, work.ring_dist, work.ring_nodes
    n_moves = move_delta.size
    bits = move_bits[cur]  # the legal moves, a bit each (fewer cache lines than `legal`)
    # quick reject: two open neighbours on opposite sides have no detour as short inside the
    # ring (2 against 2.83 orthogonally, 2.83 against 3.41 diagonally), under every motion
    # model; most cells of open space and of straight walls stop here
    for k in range(n_moves):
        if (bits >> k) & 1 and closed[cur + move_delta[k]] <= walk:
            back = reverse_move[k]
            if (bits >> back) & 1 and closed[cur + move_delta[back]] <= walk:
                return False
    # ring slots (dr + 1) * 3 + (dc + 1); slot 4 is cur itself
    for slot in range(9):
        ring_cell[slot] = -1
        via[slot] = math.inf  # length of the move cur -> slot, for open neighbours
    n_need = 0
    for k in range(n_moves):
        if (bits >> k) & 1:
            nxt = cur + move_delta[k]
            if closed[nxt] <= walk:
                slot = (move_rc[k, 0] + 1) * 3 + (move_rc[k, 1] + 1)
                ring_cell[slot] = nxt
                via[slot] = step_len[k]
                n_need += 1
    if n_need <= 1:
        return True
    # ring cells that are no move of cur (4-connected diagonals, blocked corners) can still carry
    # a detour: found from the open ring cells' own legal moves, then all-pairs shortest paths
    for i in range(9):
        for j in range(9):
            dist[i, j] = math.inf
    grown = True
    while grown:
        grown = False
        for slot in range(9):
            cell = ring_cell[slot]
            if cell < 0:
                continue
            sr = slot // 3 - 1
            sc = slot % 3 - 1
            cell_bits = move_bits[cell]
            for k in range(n_moves):
                if not (cell_bits >> k) & 1:
                    continue
                tr = sr + move_rc[k, 0]
                tc = sc + move_rc[k, 1]
                if tr < -1 or tr > 1 or tc < -1 or tc > 1 or (tr == 0 and tc == 0):
                    continue
                target = cell + move_delta[k]
                if closed[target] > walk:
                    continue
                t = (tr + 1) * 3 + (tc + 1)
                if ring_cell[t] < 0:
                    ring_cell[t] = target
                    grown = True
                dist[slot, t] = min(dist[slot, t], step_len[k])
    # Floyd-Warshall over the ring slots that hold a cell, in slot order: an empty slot has no
    # edge, its row and column stay inf, so the others come out bit for bit as over all 9 slots
    # (n^3 steps for n cells against 729); a path's lengths are positive, so dist[i, m] holds
    # through the inner loop
    n_nodes = 0
    for slot in range(9):
        if ring_cell[slot] >= 0:
            nodes[n_nodes] = slot
            n_nodes += 1
    for a in range(n_nodes):
        m = nodes[a]
        for b in range(n_nodes):
            i = nodes[b]
            through = dist[i, m]
            if through == math.inf:
                continue
            for c in range(n_nodes):
                j = nodes[c]
                if through + dist[m, j] < dist[i, j]:
                    dist[i, j] = through + dist[m, j]
    for i in range(9):
        if via[i] == math.inf:
            continue
        for j in range(i + 1, 9):
            if via[j] != math.inf and dist[i, j] > via[i] + via[j] + 1e-9:
                return False
    return True


@njit(cache=True, inline="always", _nrt=False)
def _mark_dead_end(
    cur: int, walk: int, mark_until: int, settings: KernelSettings, tables: MapTables, work: Work
) -> bool:
    """At a cell where an ant found no feasible move: mark it "not to go" for every ant by the
    mark rule (never the start, which the caller excludes). Returns whether it was marked."""
    closed = work.closed
    rule = settings.mark_rule
    if rule == MARK_DEAD_END:
        # a dead end for every ant: at most one legal unmarked neighbour, the ant's own trail
        # counting as open (visits are stamps <= walk)
        move_delta = tables.move_delta
        n_moves = move_delta.size
        bits = tables.move_bits[cur]
        exits = 0
        for k in range(n_moves):
            is_legal = (bits >> k) & 1
            nxt = cur + move_delta[k] * is_legal
            exits += is_legal != 0 and closed[nxt] <= walk
        if exits > 1:
            return False
    elif rule == MARK_POCKET:
        # the verdict depends on the map and the marks only (any trail counts as open), so a
        # "no" holds until a mark lands in cur's ring, while marks are permanent
        cache = settings.mark_lifetime <= 0
        if cache and work.pocket_no[cur]:
            return False
        if not _pocket_mark_ok(cur, walk, tables, work):
            if cache:
                work.pocket_no[cur] = 1
            return False
        if cache:
            width, n_cells = tables.width, closed.size
            for dr in range(-1, 2):
                for dc in range(-1, 2):
                    near = cur + dr * width + dc
                    if 0 <= near < n_cells:
                        work.pocket_no[near] = 0
    closed[cur] = mark_until
    return True


@njit(cache=True, inline="always", _nrt=False)
def _local_update(run: ColonyRun, work: Work, edge: int, tau0: float, scale: float) -> None:
    """ACS: tau <- (1 - xi) tau + xi tau0 on the edge just walked, at once."""
    tau_stored, alpha = run.query.tau_stored, run.settings.alpha
    tau = (1.0 - run.settings.xi) * tau_stored[edge] + run.settings.xi * tau0 / scale
    tau_stored[edge] = tau
    work.weight[edge] = (tau if alpha == 1.0 else tau**alpha) * run.tables.eta_beta[edge]


@njit(cache=True, inline="always", _nrt=False)
def _variant_candidates(
    run: ColonyRun, work: Work, cur: int, heading: int, walk: int, floor_w: float
) -> tuple[int, float]:
    """The candidates at `cur` with the variants' hooks (a loop of its own, so that the built-in
    colonies' loop in `_walk` stays as it was): only the open moves of the lowest tier present
    (`tier`), each weighed tau^alpha (distance + turn_add[heading, k]) ** -beta when `additive`.
    Fills work.cand_w, work.cum and hooks.cand_ok; returns (open candidates, total weight)."""
    tables, hooks, settings = run.tables, run.hooks, run.settings
    legal, move_delta, eta_cell, eta_move, turn_beta = (
        tables.legal, tables.move_delta, tables.eta_cell, tables.eta_move, tables.turn_beta,
    )  # fmt: skip
    closed, weight, cum, cand_w, cand_ok = (
        work.closed,
        work.weight,
        work.cum,
        work.cand_w,
        hooks.cand_ok,
    )
    tier, distance, turn_add, neg_beta = hooks.tier, hooks.distance, hooks.turn_add, hooks.neg_beta
    n_moves = move_delta.size
    base = cur * n_moves
    lowest = 0
    if hooks.tiers:
        lowest = 255
        for k in range(n_moves):
            edge = base + k
            if closed[cur + move_delta[k] * legal[edge]] < walk and tier[edge] < lowest:
                lowest = tier[edge]
    count = 0
    total = 0.0
    for k in range(n_moves):
        edge = base + k
        ok = closed[cur + move_delta[k] * legal[edge]] < walk
        if hooks.tiers:
            ok = ok and tier[edge] == lowest
        w = 0.0
        if ok:
            count += 1
            w = weight[edge]
            if settings.bounded:
                w = max(w, floor_w * (eta_cell[cur + move_delta[k]] * eta_move[k]))
            if hooks.additive:
                w = w * (distance[edge] + turn_add[heading, k]) ** neg_beta
            if settings.use_turn:
                w = w * turn_beta[heading, k]
        cand_ok[k] = ok
        cand_w[k] = w
        total += w
        cum[k] = total
    return count, total


@njit(cache=True, inline="always", _nrt=False)
def _prefetch_cell(tables: MapTables, work: Work, cell: int, bounded: bool) -> None:
    """Ask for the lines a step at `cell` reads: its legal-move bits, the three rows of its
    ring's tabu stamps and its weights (and its ring's eta^beta factor for MAX-MIN's bound). A
    step back's cell is known a step ahead, unlike a forward step's random choice."""
    width, n_moves = tables.width, tables.move_delta.size
    prefetch(tables.move_bits, cell)
    prefetch(work.closed, cell - width)
    prefetch(work.closed, cell)
    prefetch(work.closed, cell + width)
    prefetch(work.weight, cell * n_moves)
    if bounded:
        prefetch(tables.eta_cell, cell - width)
        prefetch(tables.eta_cell, cell)
        prefetch(tables.eta_cell, cell + width)


# How a walk ended (`_walk`).
WALK_REACHED = 0
WALK_DIED = 1  # no feasible move and no step back left
WALK_CUT = 2  # max_steps
WALK_ABORTED = 3  # the time budget, mid-walk


@njit(cache=True, inline="always", _nrt=False)
def _walk(
    run: ColonyRun,
    work: Work,
    walk: int,
    state: np.uint64,
    clock_countdown: int,
    mode_early: bool,
    mode_late: bool,
    mark_until: int,
) -> tuple[np.uint64, int, int, int]:
    """One ant's walk from the start: a move at a time by the transition rule (eq. 1 / eq. 4),
    stepping back or dying at a dead end, until the goal, its step cap or the clock.

    Returns (random state, clock countdown, cells on its path, how it ended: WALK_*); the path
    is work.path[:cells] with the moves into them in work.path_dir. Adds its steps to
    stats[ANT_STEPS] and its dead ends, deaths, steps back, marks and choice modes to
    work.counts.
    """
    tables, settings, query = run.tables, run.settings, run.query
    move_bits, move_delta, eta_beta = tables.move_bits, tables.move_delta, tables.eta_beta
    eta_cell, eta_move = tables.eta_cell, tables.eta_move
    turn_beta, reverse_move = tables.turn_beta, tables.reverse_move
    closed, path, path_dir = work.closed, work.path, work.path_dir
    weight, cum, cand_w = work.weight, work.cum, work.cand_w
    tau_stored = query.tau_stored
    use_turn, bounded, backtrack = settings.use_turn, settings.bounded, settings.backtrack
    mark, stage_per_ant = settings.mark, settings.stage_per_ant
    early_random, late_greedy, q0 = settings.early_random, settings.late_greedy, settings.q0
    start, goal, deadline = query.start, query.goal, query.deadline
    floor_w = work.floats[F_FLOOR_W]
    scale = work.floats[F_SCALE]
    tau0 = work.floats[F_TAU0]
    n_moves = move_delta.size
    timed = deadline < math.inf
    use_q0 = q0 > 0.0
    local_update = settings.xi > 0.0
    symmetric = settings.symmetric
    max_steps = settings.max_steps
    stats = run.outputs.stats
    hooks = run.hooks
    variant = hooks.additive or hooks.tiers  # the candidates of `_variant_candidates`
    cand_ok = hooks.cand_ok
    if hooks.q0_at.size > 0:
        q0 = hooks.scratch[0]  # this iteration's, set by `_iteration`
        use_q0 = q0 > 0.0
    uniform_below, tolerance = hooks.uniform_below, hooks.greedy_tolerance
    # true weight = stored weight * scale^alpha (the thresholds of MAACO's code read true ones)
    true_factor = scale**settings.alpha if uniform_below > 0.0 or tolerance > 0.0 else 1.0

    walk_base = work.counts[C_WALK_BASE]
    cur = start
    if closed[start] < walk_base:
        _init_cell(run, work, start)
    path[0] = start
    path_dir[0] = n_moves  # no heading yet
    plen = 1
    closed[start] = walk
    backs_left = settings.max_backtrack
    steps = 0
    outcome = WALK_REACHED
    dead = died = back = marks = n_random = n_roulette = n_greedy = 0
    ant_mode = MODE_ROULETTE
    if stage_per_ant and (mode_early or mode_late):
        state, u = next_uniform(state)
        if mode_early and u < early_random:
            ant_mode = MODE_RANDOM
        elif mode_late and u < late_greedy:
            ant_mode = MODE_GREEDY
    # a walk drawn uniform for all its moves (the staged choice per ant) never reads a weight:
    # its candidates' loop reads only the stamps (at 512x512 the early stage's random walks are
    # about 40% of the modified colony's steps, each weight line a miss; the same moves and draws)
    weighs = not (stage_per_ant and ant_mode == MODE_RANDOM)
    while True:
        if cur == goal:
            break
        if steps >= max_steps:
            stats[WALKS_CUT] += 1
            outcome = WALK_CUT
            break
        if timed:
            clock_countdown -= 1
            if clock_countdown <= 0:
                clock_countdown = STEPS_PER_CLOCK_READ
                if _clock() >= deadline:
                    outcome = WALK_ABORTED
                    break
        # the candidates: every legal move to a cell not in the tabu list and not marked
        heading = path_dir[plen - 1]
        count = 0
        total = 0.0
        base = cur * n_moves
        if variant:
            count, total = _variant_candidates(run, work, cur, heading, walk, floor_w)
        elif not weighs:
            bits = move_bits[cur]
            for k in range(n_moves):
                nxt = cur + move_delta[k] * ((bits >> k) & 1)
                ok = closed[nxt] < walk
                if ok:  # the lines of the next step's stamps and `_init_cell`, as below
                    prefetch(closed, nxt + move_delta[k])
                    if closed[nxt] < walk_base:
                        prefetch(eta_beta, nxt * n_moves)
                        prefetch(tau_stored, nxt * n_moves)
                count += ok
                cand_ok[k] = ok
        else:
            bits = move_bits[cur]  # the legal moves: one byte per cell, not one per move
            for k in range(n_moves):
                edge = base + k
                nxt = cur + move_delta[k] * ((bits >> k) & 1)
                ok = closed[nxt] < walk
                w = 0.0
                if ok:  # only an open move's weight is read: a dead end reads none of its line
                    # the lines the next step reads if it goes there: asked for now
                    prefetch(weight, nxt * n_moves)
                    prefetch(closed, nxt + move_delta[k])
                    if bounded:  # MAX-MIN's bound there: its ring's factors, as the stamps
                        prefetch(eta_cell, nxt + move_delta[k])
                        prefetch(weight, (nxt + move_delta[k]) * n_moves)
                    if closed[nxt] < walk_base:  # not yet set up: `_init_cell` writes its tau
                        prefetch(eta_beta, nxt * n_moves)
                        prefetch(tau_stored, nxt * n_moves)
                    w = weight[edge]
                    if bounded:  # == floor_w * eta_beta[edge] exactly (one factor is 1.0)
                        w = max(w, floor_w * (eta_cell[nxt] * eta_move[k]))
                    w = w * turn_beta[heading, k] if use_turn else w
                count += ok
                cand_ok[k] = ok
                cand_w[k] = w
                total += w
                cum[k] = total
        if count == 0:
            dead += 1
            if backtrack and plen > 1:  # the cell a step back goes to
                _prefetch_cell(tables, work, path[plen - 2], bounded)
            if (
                mark
                and cur != start
                and _mark_dead_end(cur, walk, mark_until, settings, tables, work)
            ):
                marks += 1
            if backtrack and plen > 1 and backs_left > 0:
                plen -= 1
                cur = path[plen - 1]
                if plen > 1:  # where the next step back goes, if this cell is a dead end too
                    _prefetch_cell(tables, work, path[plen - 2], bounded)
                backs_left -= 1
                back += 1
                steps += 1
                continue
            died += 1
            outcome = WALK_DIED
            break
        # the choice mode: the stage (per ant or per move), then ACS's q0
        mode = MODE_ROULETTE
        if stage_per_ant:
            mode = ant_mode
        elif mode_early:
            state, u = next_uniform(state)
            if u < early_random:
                mode = MODE_RANDOM
        elif mode_late:
            state, u = next_uniform(state)
            if u < late_greedy:
                mode = MODE_GREEDY
        if use_q0 and mode == MODE_ROULETTE:
            state, u = next_uniform(state)
            if u < q0:
                mode = MODE_GREEDY
        if mode == MODE_RANDOM:
            n_random += 1
        elif mode == MODE_GREEDY:
            n_greedy += 1
        else:
            n_roulette += 1
            if not (total > 0.0 and total < math.inf):
                mode = MODE_RANDOM  # weights unusable: fall back to a uniform choice
            elif total * true_factor < uniform_below:
                mode = MODE_RANDOM  # MAACO's code: uniform below an absolute threshold
        state, k = _choose_move(
            state, mode, total, count, cum, cand_w, cand_ok, hooks.order, tolerance, true_factor
        )
        nxt = cur + move_delta[k]
        if closed[nxt] < walk_base:  # the first visit of this run: its edges are set up now
            _init_cell(run, work, nxt)
        if local_update:
            _local_update(run, work, base + k, tau0, scale)
            if symmetric:
                reverse_edge = nxt * n_moves + reverse_move[k]
                _local_update(run, work, reverse_edge, tau0, scale)
        cur = nxt
        path[plen] = cur
        path_dir[plen] = k
        plen += 1
        closed[cur] = walk
        steps += 1
    stats[ANT_STEPS] += steps
    counts = work.counts
    counts[C_DEAD] += dead
    counts[C_DIED] += died
    counts[C_BACK] += back
    counts[C_MARKS] += marks
    counts[C_RANDOM] += n_random
    counts[C_ROULETTE] += n_roulette
    counts[C_GREEDY] += n_greedy
    return state, clock_countdown, plen, outcome


@njit(cache=True, inline="always", _nrt=False)
def _same_as_first(work: Work, plen: int) -> bool:
    """Whether the walking ant's path (work.path[:plen]) is the iteration's first path."""
    if plen != work.counts[C_FIRST_LEN]:
        return False
    for i in range(plen):  # noqa: SIM110 (a loop numba compiles, not a generator)
        if work.path[i] != work.first_path[i]:
            return False
    return True


@njit(cache=True, inline="always", _nrt=False)
def _copy(source: np.ndarray, target: np.ndarray, n: int) -> None:
    """target[:n] = source[:n], without the array views a slice makes."""
    for i in range(n):
        target[i] = source[i]


@njit(cache=True, inline="always", _nrt=False)
def _amount(q: float, cost: float, turn_q: float, turns: float) -> float:
    """Eq. 3's deposit Q / cost, plus turn_q / turns with `deposit_turn_q` (Winsleo's bend term;
    a path without turns deposits +inf, which the bounds the option needs make tau_max)."""
    amount = q / cost if cost > 0.0 else q
    if turn_q > 0.0:
        amount += turn_q / turns if turns > 0.0 else math.inf
    return amount


@njit(cache=True, inline="always", _nrt=False)
def _deposit(
    run: ColonyRun, work: Work, path: np.ndarray, path_dir: np.ndarray, plen: int, amount: float
) -> int:
    """`amount` on a path's edges (eq. 3), or on its cells with `pheromone="cell"`; returns the
    new count of touched edges."""
    tables, counts = run.tables, work.counts
    if run.hooks.cell_deposit:
        # the edges into a path cell start in its neighbours: each initialised before it is written
        n_moves, walk_base = tables.move_delta.size, work.counts[C_WALK_BASE]
        for i in range(plen):
            for k in range(n_moves):
                if tables.legal[path[i] * n_moves + k]:
                    source = path[i] + tables.move_delta[k]
                    if work.closed[source] < walk_base:
                        _init_cell(run, work, source)
        return _deposit_cells(
            path, plen, amount, tables.legal, tables.move_delta, tables.reverse_move,
            work.delta, work.touched, counts[C_TOUCHED],
        )  # fmt: skip
    return _deposit_path(
        path, path_dir, plen, amount, tables.move_delta.size, tables.reverse_move,
        run.settings.symmetric, work.delta, work.touched, counts[C_TOUCHED],
    )  # fmt: skip


@njit(cache=True, inline="always", _nrt=False)
def _take_path(run: ColonyRun, work: Work, plen: int, it: int) -> None:
    """An ant reached the goal with work.path[:plen]: its costs (length plus the weighted turn
    cost, as the best-path choice and as the deposit read it), the iteration's and the run's
    best, whether every path of the iteration is one, and its deposit (eq. 3) when every ant
    deposits; with iteration-best deposits, the iteration's best path is kept."""
    tables, settings, outputs = run.tables, run.settings, run.outputs
    counts, floats = work.counts, work.floats
    path, path_dir = work.path, work.path_dir
    length, turns = _path_cost(path_dir, plen, tables.step_len, tables.turn_cost)
    cost = length + settings.turn_weight_best * turns
    deposit_cost = length + settings.turn_weight_deposit * turns
    counts[C_REACHED] += 1
    floats[F_COST_SUM] += cost
    if cost < floats[F_IT_BEST]:
        floats[F_IT_BEST] = cost
    if counts[C_ONE_PATH]:
        if counts[C_REACHED] == 1:
            counts[C_FIRST_LEN] = plen
            _copy(path, work.first_path, plen)
        elif not _same_as_first(work, plen):
            counts[C_ONE_PATH] = 0
    hooks = run.hooks
    better = cost < floats[F_BEST_COST]
    n_turns = 0
    if hooks.fewer_turns:  # equal cost within 1e-9: fewer heading changes wins (MAACO)
        n_turns = _turn_count(path_dir, plen)
        if abs(cost - floats[F_BEST_COST]) < 1e-9:
            better = n_turns < hooks.scratch[1]
    if better:
        hooks.scratch[1] = n_turns
        floats[F_BEST_COST] = cost
        floats[F_BEST_LENGTH] = length
        floats[F_BEST_DEPOSIT_COST] = deposit_cost
        counts[C_BEST_LEN] = plen
        _copy(path, outputs.best_path, plen)
        _copy(path_dir, outputs.best_dir, plen)
        outputs.stats[ITERATION_OF_BEST] = it + 1  # counted from 1, as the trace is
        counts[C_LAST_CHANGE] = it
    if settings.deposit == DEPOSIT_ALL:
        amount = _amount(settings.q, deposit_cost, hooks.deposit_turn_q, turns)
        counts[C_TOUCHED] = _deposit(run, work, path, path_dir, plen, amount)
    elif settings.deposit == DEPOSIT_ITERATION_BEST and deposit_cost < floats[F_IT_BEST_DEPOSIT]:
        floats[F_IT_BEST_DEPOSIT] = deposit_cost
        counts[C_IB_LEN] = plen
        _copy(path, work.ib_path, plen)
        _copy(path_dir, work.ib_dir, plen)
    if settings.gb_schedule and deposit_cost < floats[F_RB_COST]:
        # the best path since the last reset (Stutzle and Hoos's restart-best)
        floats[F_RB_COST] = deposit_cost
        counts[C_RB_LEN] = plen
        _copy(path, work.rb_path, plen)
        _copy(path_dir, work.rb_dir, plen)


@njit(cache=True, _nrt=False)
def _deposit_one_path(run: ColonyRun, work: Work, it: int) -> None:
    """MAX-MIN and ACS: the one path that deposits this iteration (eq. 3 on it): the best so far
    (ACS; MAX-MIN every global_best_every-th iteration, or when no ant reached the goal), else
    the iteration's best. With Stutzle and Hoos's schedule (gb_schedule; their ACOTSP's
    mmas_update) the best path since the last reset deposits every u-th iteration, u = 25, 5,
    3, 2, 1 from 0, 25, 75, 125 and 250 iterations after the reset, else the iteration's best."""
    settings, outputs, counts, floats = run.settings, run.outputs, work.counts, work.floats
    use_best = settings.deposit == DEPOSIT_GLOBAL_BEST or counts[C_IB_LEN] == 0
    if settings.global_best_every > 0 and (it + 1) % settings.global_best_every == 0:
        use_best = True
    if settings.gb_schedule:
        since = it - counts[C_LAST_RESET]
        period = 25 if since < 25 else 5 if since < 75 else 3 if since < 125 else 2
        period = 1 if since >= 250 else period
        use_best = counts[C_IB_LEN] == 0 or since % period == 0
    if use_best and settings.gb_schedule and counts[C_RB_LEN] > 0:
        cost, src, src_dir = floats[F_RB_COST], work.rb_path, work.rb_dir
        src_len = counts[C_RB_LEN]
    elif use_best:
        cost, src, src_dir = floats[F_BEST_DEPOSIT_COST], outputs.best_path, outputs.best_dir
        src_len = counts[C_BEST_LEN]
    else:
        cost, src, src_dir = floats[F_IT_BEST_DEPOSIT], work.ib_path, work.ib_dir
        src_len = counts[C_IB_LEN]
    turns = 0.0
    if run.hooks.deposit_turn_q > 0.0:
        _length, turns = _path_cost(src_dir, src_len, run.tables.step_len, run.tables.turn_cost)
    amount = _amount(settings.q, cost, run.hooks.deposit_turn_q, turns)
    counts[C_TOUCHED] = _deposit(run, work, src, src_dir, src_len, amount)


@njit(cache=True, _nrt=False)
def _update_trails(run: ColonyRun, work: Work, it: int, had_best: bool) -> None:
    """The iteration's pheromone update (eq. 2) and the move weights it changes: ACS's update
    of the deposited edges, MAX-MIN's bounded update (with its start at tau_max and its
    reinitialisation), or every edge evaporating and the deposits added."""
    settings, tables, query = run.settings, run.tables, run.query
    counts, floats, stats = work.counts, work.floats, run.outputs.stats
    tau_stored, delta, touched = query.tau_stored, work.delta, work.touched
    n_touched = counts[C_TOUCHED]
    keep, scale = settings.keep, floats[F_SCALE]
    best_len = counts[C_BEST_LEN]
    renormalised = False
    if not settings.evaporate_all:
        deposited_only_update(tau_stored, scale, delta, touched, n_touched, keep)
    elif settings.bounded and best_len > 0:
        tau_min_old = floats[F_TAU_MIN]
        if run.hooks.ratio_bounds:
            # pheromone_bounds="ratio" (Winsleo, MAACO): tau_max = 1 / (keep L_best), a fixed ratio
            tau_max = 1.0 / (keep * floats[F_BEST_LENGTH])
            tau_min = tau_max / run.hooks.tau_min_ratio
        else:
            tau_max, tau_min = _mmas_bounds(
                settings.q, keep, floats[F_BEST_DEPOSIT_COST], best_len - 1,
                tables.move_delta.size, settings.p_best,
            )  # fmt: skip
        if not had_best:
            # MAX-MIN starts every edge at tau_max; here from the first path on
            for i in range(n_touched):
                delta[touched[i]] = 0.0
            _fill_all(run, work, tau_max)
            scale = 1.0
            renormalised = True
        else:
            if tau_min < tau_min_old:
                # tau_min falls when a better path has more moves (it follows the best path's
                # cost and its number of decisions): the lazy lower bound would then under-read
                # every edge resting on the old one, so the old bound is written in first
                _smooth_all(run, work, scale, tau_min_old, 0.0, 0.0)
                scale = 1.0
                renormalised = True
            scale = bounded_update(
                tau_stored, scale, delta, touched, n_touched, keep, tau_min_old, tau_min, tau_max
            )
            if scale < query.scale_floor:
                _fold_scale(run, work, scale)
                scale = 1.0
                renormalised = True
        # the trails this update left, before any reset (what the convergence test reads)
        floats[F_BRANCHING] = _branching(
            run.outputs.best_path, best_len, tables.legal, tau_stored, scale, tau_min,
            tables.move_delta.size,
        )  # fmt: skip
        if settings.reinit_branching > 0.0:
            # Stutzle and Hoos: reset once the trails have converged (the lambda-branching factor
            # on the best path at most reinit_branching) and no better path came for a while
            reset = (
                floats[F_BRANCHING] <= settings.reinit_branching
                and it - counts[C_LAST_CHANGE] >= settings.reinit_after
            )
        else:
            reset = settings.reinit_after > 0 and (
                it - counts[C_LAST_CHANGE] >= settings.reinit_after
                or (counts[C_ONE_PATH] and counts[C_REACHED] >= 2)
            )
        if reset:
            if settings.trail_smoothing >= 1.0:
                _fill_all(run, work, tau_max)
            else:
                _smooth_all(run, work, scale, tau_min, tau_max, settings.trail_smoothing)
            scale = 1.0
            renormalised = True
            stats[REINITIALISATIONS] += 1
            counts[C_LAST_CHANGE] = it
            counts[C_LAST_RESET] = it
            counts[C_RB_LEN] = 0
            floats[F_RB_COST] = math.inf
        floats[F_TAU_MIN] = tau_min
        floats[F_TAU_MAX] = tau_max
        floats[F_FLOOR_W] = (tau_min / scale) ** settings.alpha
    else:
        scale = _evaporate_and_deposit(tau_stored, scale, delta, touched, n_touched, keep)
        if scale < query.scale_floor:
            _fold_scale(run, work, scale)
            scale = 1.0
            renormalised = True
    floats[F_SCALE] = scale
    if not settings.bounded:
        # the colony's lower trail limit: ACS's tau0 (its local update pulls every walked edge
        # back to it), 0 for Ant System (MAX-MIN's tau_min: above, before a reset)
        floor = floats[F_TAU0] if settings.xi > 0 else 0.0
        floats[F_BRANCHING] = _branching(
            run.outputs.best_path, best_len, tables.legal, tau_stored, scale, floor,
            tables.move_delta.size,
        )  # fmt: skip
    if renormalised:
        stats[RENORMALISATIONS] += 1
        _refresh_initialised_weights(run, work)
    else:
        refresh_weights(
            work.weight, tau_stored, tables.eta_beta, settings.alpha, touched, n_touched
        )


@njit(cache=True, _nrt=False)
def _record_iteration(run: ColonyRun, work: Work, it: int, walk: int) -> None:
    """The iteration's counters into the run's stats, and its column of the trace's series."""
    settings, tables, outputs = run.settings, run.tables, run.outputs
    counts, floats, stats, series = work.counts, work.floats, outputs.stats, outputs.series
    reached = counts[C_REACHED]
    if stats[STAGNATION_ITERATION] == 0 and counts[C_ONE_PATH] and reached >= 2:
        stats[STAGNATION_ITERATION] = it + 1
    stats[MARKS_PLACED] += counts[C_MARKS]
    stats[ANTS_DIED] += counts[C_DIED]
    stats[DEAD_ENDS] += counts[C_DEAD]
    stats[BACKTRACKS] += counts[C_BACK]
    stats[RANDOM_MOVES] += counts[C_RANDOM]
    stats[ROULETTE_MOVES] += counts[C_ROULETTE]
    stats[GREEDY_MOVES] += counts[C_GREEDY]
    stats[ANTS_AT_GOAL] += reached

    best_len = counts[C_BEST_LEN]
    series[S_SECONDS, it] = _clock() - run.query.t0
    series[S_BEST_COST, it] = floats[F_BEST_COST]
    series[S_BEST_LENGTH, it] = floats[F_BEST_LENGTH]
    series[S_ITERATION_BEST, it] = floats[F_IT_BEST]
    series[S_MEAN_ANT_COST, it] = floats[F_COST_SUM] / reached if reached > 0 else math.nan
    series[S_GOAL_SHARE, it] = reached / settings.ants
    series[S_DEAD_ENDS, it] = counts[C_DEAD]
    series[S_ANTS_DIED, it] = counts[C_DIED]
    series[S_BACKTRACKS, it] = counts[C_BACK]
    series[S_MARKS_PLACED, it] = stats[MARKS_PLACED]
    series[S_STAGNATION, it] = (
        _stagnation(
            outputs.best_path, outputs.best_dir, best_len, tables.legal, tables.move_delta,
            work.closed, walk + 1, work.weight, tables.turn_beta, settings.use_turn,
            floats[F_FLOOR_W], tables.eta_beta, run.hooks,
        )
        if best_len > 0
        else math.nan
    )  # fmt: skip
    series[S_RANDOM_MOVES, it] = counts[C_RANDOM]
    series[S_ROULETTE_MOVES, it] = counts[C_ROULETTE]
    series[S_GREEDY_MOVES, it] = counts[C_GREEDY]
    series[S_BRANCHING, it] = floats[F_BRANCHING]
    frame_at = run.query.frame_at
    for f in range(frame_at.size):  # the frames of the report's strip: a copy of the best path
        if frame_at[f] == it + 1:
            for i in range(best_len):
                outputs.frames[f, i] = outputs.best_path[i]
            outputs.frame_len[f] = best_len


@njit(cache=True, inline="always", _nrt=False)
def _iteration(
    run: ColonyRun, work: Work, it: int, walk: int, state: np.uint64, clock_countdown: int
) -> tuple[int, np.uint64, int, bool]:
    """One colony iteration: every ant walks, then the deposits and the pheromone update, then
    the iteration's records. Returns (last walk number, random state, clock countdown, whether
    the clock stopped it mid-walk: then it leaves no pheromone and no record)."""
    settings, query = run.settings, run.query
    counts, floats = work.counts, work.floats
    staged = settings.staged
    mode_early = staged and it < query.early_end
    mode_late = staged and it >= query.late_start
    if staged and query.late_at < math.inf:  # stage_clock "budget" under a time budget
        now = _clock()
        if mode_early and now >= query.early_at:
            mode_early = False
            query.stage_began[0] = min(query.stage_began[0], it)
        if not mode_late and now >= query.late_at:
            mode_late = True
            query.stage_began[1] = min(query.stage_began[1], it)
    lifetime = settings.mark_lifetime
    walk_base = counts[C_WALK_BASE]
    mark_until = walk_base + (it + lifetime) * settings.ants if lifetime > 0 else FOREVER
    mark_until = min(mark_until, FOREVER)  # past the run's last walk: the same as forever
    for slot in range(C_ITERATION_COUNTS):
        counts[slot] = 0
    counts[C_TOUCHED] = 0
    counts[C_IB_LEN] = 0
    counts[C_FIRST_LEN] = 0
    # all successful ants on one path: needed until the first stagnation, and every iteration
    # for MAX-MIN's reinitialisation by the clock
    clock_reset = settings.reinit_after > 0 and settings.reinit_branching <= 0.0
    track_one_path = run.outputs.stats[STAGNATION_ITERATION] == 0 or clock_reset
    counts[C_ONE_PATH] = 1 if track_one_path else 0
    floats[F_IT_BEST] = math.inf
    floats[F_IT_BEST_DEPOSIT] = math.inf
    floats[F_COST_SUM] = 0.0
    q0_at = run.hooks.q0_at
    if q0_at.size > 0:  # a q0 per iteration (MAACO's schedule)
        run.hooks.scratch[0] = q0_at[min(it, q0_at.size - 1)]
    had_best = counts[C_BEST_LEN] > 0

    for _ant in range(settings.ants):
        walk += 1
        state, clock_countdown, plen, outcome = _walk(
            run, work, walk, state, clock_countdown, mode_early, mode_late, mark_until
        )
        if outcome == WALK_ABORTED:
            for i in range(counts[C_TOUCHED]):  # an unfinished iteration leaves no pheromone
                work.delta[work.touched[i]] = 0.0
            return walk, state, clock_countdown, True
        if outcome == WALK_REACHED:
            _take_path(run, work, plen, it)

    if settings.deposit != DEPOSIT_ALL and counts[C_BEST_LEN] > 0:
        _deposit_one_path(run, work, it)
    _update_trails(run, work, it, had_best)
    _record_iteration(run, work, it, walk)
    return walk, state, clock_countdown, False


@njit(cache=True, _nrt=False)
def _iterations(run: ColonyRun, work: Work) -> tuple[int, int, bool]:
    """The run's iterations, until its count or the clock; returns (the last walk number, the
    iterations done, whether the clock stopped the run). The random state lives in a register
    here and goes back to query.rng at the end."""
    query = run.query
    state = query.rng[0]
    timed = query.deadline < math.inf
    walk = work.counts[C_WALK_BASE]  # the run's walks are numbered from the base + 1
    clock_countdown = STEPS_PER_CLOCK_READ
    stopped = False
    done = 0
    for it in range(query.iterations):
        if timed and _clock() >= query.deadline:
            stopped = True
            break
        walk, state, clock_countdown, stopped = _iteration(
            run, work, it, walk, state, clock_countdown
        )
        if stopped:
            break
        done = it + 1
    query.rng[0] = state
    return walk, done, stopped


@njit(cache=True)
def _finish(run: ColonyRun, work: Work, walk: int, done: int, stopped: bool) -> None:
    """The run's last stats; the initialised edges left holding true values (MAX-MIN's lower
    bound written in) and the bases the true values of every other edge (`Scratch.bases`), so
    that `materialise` and `incoming_field` can read them; the scratch left for the next run
    (marks cleared, the last walk number in walks[1])."""
    stats, tau_stored, floats = run.outputs.stats, run.query.tau_stored, work.floats
    scratch = run.query.scratch
    stats[ITERATIONS_RUN] = done
    still_marked = 0
    if stats[MARKS_PLACED] > 0:
        # a mark is on a cell an ant stood on, so on an initialised one; marked is all zeros
        marked, closed = run.outputs.marked, work.closed
        for i in range(work.counts[C_N_INIT]):
            cell = work.init_cells[i]
            if closed[cell] > walk:
                marked[cell] = 1
                still_marked += 1
                closed[cell] = 0  # every stamp the next run meets is below its walks
    stats[CELLS_MARKED] = still_marked
    stats[STOPPED_BY_TIME] = 1 if stopped else 0
    scale, tau_min = floats[F_SCALE], floats[F_TAU_MIN]
    if scale != 1.0:
        _fold_scale(run, work, scale)
    end_floor = 0.0
    if run.settings.bounded and tau_min > 0.0:
        end_floor = tau_min
        eta_beta, n_moves = run.tables.eta_beta, run.tables.move_delta.size
        for i in range(work.counts[C_N_INIT]):
            first = work.init_cells[i] * n_moves
            for edge in range(first, first + n_moves):
                if eta_beta[edge] > 0.0 and tau_stored[edge] < tau_min:
                    tau_stored[edge] = tau_min
    scratch.bases[0] = floats[F_BASE]
    scratch.bases[1] = floats[F_BASE_ILLEGAL]
    scratch.bases[2] = end_floor
    scratch.walks[1] = walk
    scratch.walks[2] = work.counts[C_N_INIT]


@njit(cache=True)
def _untouched_value(legal: bool, eta_beta: float, bases: np.ndarray) -> float:
    """The true pheromone of an edge of a cell the run never initialised (after `_finish`)."""
    if not legal:
        return bases[1]
    if bases[2] > 0.0 and eta_beta > 0.0 and bases[0] < bases[2]:
        return bases[2]
    return bases[0]


@njit(cache=True)
def materialise(
    tau_stored: np.ndarray,
    closed: np.ndarray,
    walk_base: int,
    legal: np.ndarray,
    eta_beta: np.ndarray,
    bases: np.ndarray,
) -> np.ndarray:
    """The true pheromone on every edge after a run, as a new array (a pass over every edge:
    for tests and `engine.pheromone_after`, never in a solve)."""
    n_moves = tau_stored.size // closed.size
    out = np.empty(tau_stored.size, dtype=np.float64)
    for cell in range(closed.size):
        first = cell * n_moves
        initialised = closed[cell] >= walk_base
        for edge in range(first, first + n_moves):
            if initialised:
                out[edge] = tau_stored[edge]
            else:
                out[edge] = _untouched_value(legal[edge] != 0, eta_beta[edge], bases)
    return out


@njit(cache=True)
def _incoming_at(
    target: int,
    height: int,
    width: int,
    tau_stored: np.ndarray,
    closed: np.ndarray,
    walk_base: int,
    legal: np.ndarray,
    eta_beta: np.ndarray,
    move_rc: np.ndarray,
    bases: np.ndarray,
) -> float:
    """The sum of the true pheromone on the legal moves into `target`, in the order of the
    moves (the order `fields.incoming_pheromone` adds them in, so the same float64 sum)."""
    n_moves = move_rc.shape[0]
    row, col = target // width, target % width
    total = 0.0
    for k in range(n_moves):
        src_row, src_col = row - move_rc[k, 0], col - move_rc[k, 1]
        if src_row < 0 or src_row >= height or src_col < 0 or src_col >= width:
            continue
        source = src_row * width + src_col
        edge = source * n_moves + k
        if not legal[edge]:
            continue
        if closed[source] >= walk_base:
            total += tau_stored[edge]
        else:
            total += _untouched_value(True, eta_beta[edge], bases)
    return total


@njit(cache=True)
def incoming_field(
    tau_stored: np.ndarray,
    closed: np.ndarray,
    walk_base: int,
    init_cells: np.ndarray,
    n_init: int,
    tables: MapTables,
    incoming: np.ndarray,
    bases: np.ndarray,
    eta_positive: bool,
) -> np.ndarray:
    """`fields.incoming_pheromone` of the run's true pheromone, float32 (height * width), equal
    to it bit for bit, at a cost in proportion to the cells the run initialised: a cell whose
    sources are all untouched holds its count of legal incoming moves (`incoming`, per map)
    times the untouched value, summed as often, looked up; only the cells next to an initialised
    one are summed. MAX-MIN's final floor lifts an untouched edge only where its eta is above 0:
    with `eta_positive` (eta > 0 on every legal edge, as the heuristics give unless beta
    underflows) that is every legal one, else every cell is summed."""
    legal, eta_beta, move_rc, width = tables.legal, tables.eta_beta, tables.move_rc, tables.width
    n_cells = closed.size
    height = n_cells // width
    out = np.empty(n_cells, dtype=np.float32)

    def summed_at(target: int) -> np.float32:
        return np.float32(
            _incoming_at(
                target, height, width, tau_stored, closed, walk_base, legal, eta_beta, move_rc,
                bases,
            )
        )  # fmt: skip

    untouched = bases[0]
    if bases[2] > 0.0 and bases[0] < bases[2]:
        untouched = bases[2]  # every untouched legal edge with eta > 0 holds the floor
    if untouched != bases[0] and not eta_positive:
        for cell in range(n_cells):
            out[cell] = summed_at(cell)
        return out
    n_moves = move_rc.shape[0]
    lookup = np.empty(n_moves + 1, dtype=np.float32)
    total = 0.0
    for n in range(n_moves + 1):
        lookup[n] = np.float32(total)
        total += untouched
    summed = np.zeros(n_cells, dtype=np.uint8)  # the targets of an initialised cell's moves
    for i in range(n_init):
        source = init_cells[i]
        bits = tables.move_bits[source]
        for k in range(n_moves):
            if (bits >> k) & 1:
                summed[source + tables.move_delta[k]] = 1
    # in the cells' order, not the walks': the rows each sum reads stream through the caches
    # (at 512x512 a tenth of a solve's time was this sum in the walks' order)
    for cell in range(n_cells):
        out[cell] = summed_at(cell) if summed[cell] else lookup[incoming[cell]]
    return out


@njit(cache=True)
def run_colony(run: ColonyRun) -> int:
    """Run the colony; returns the best path's length in cells (0 when no ant reached the goal).

    `closed[cell]` merges the tabu list and the dead-end marks into one stamp compared with the
    walk number: a cell is open to walk w when closed[cell] < w. Visiting stamps it with w; a mark
    stamps it with the last walk number of the mark's last iteration (or FOREVER). Illegal
    moves point back at the ant's own cell, which is always closed, so the candidate loop has no
    branch on legality.
    """
    query, scratch = run.query, run.query.scratch
    tau0 = _initial_tau0(run.tables, run.settings, query)
    work = _work_in(
        run.tables, run.settings, scratch.closed, scratch.init_cells, scratch.delta,
        scratch.touched, scratch.weight,
    )  # fmt: skip
    floats = work.floats
    # every edge starts at tau0: the bases, until a cell is initialised (`_init_cell`)
    floats[F_BASE] = tau0
    floats[F_BASE_ILLEGAL] = tau0
    work.counts[C_WALK_BASE] = scratch.walks[0] + 1
    floats[F_BEST_COST] = math.inf
    floats[F_BEST_LENGTH] = math.inf
    floats[F_BEST_DEPOSIT_COST] = math.inf
    floats[F_SCALE] = 1.0
    floats[F_TAU_MAX] = math.inf
    floats[F_TAU0] = tau0
    floats[F_RB_COST] = math.inf
    floats[F_BRANCHING] = math.nan
    walk, done, stopped = _iterations(run, work)
    _finish(run, work, walk, done, stopped)
    return int(work.counts[C_BEST_LEN])
