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

Randomness is a splitmix64 stream whose state is one uint64 passed in by the caller: nothing
global, nothing kept between runs, the same seed gives the same walk in any process.
"""

from __future__ import annotations

import math
import time
from typing import NamedTuple

import numpy as np
from numba import njit, objmode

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
N_SERIES = 14

# Choice modes of the staged rule.
MODE_ROULETTE = 0
MODE_RANDOM = 1
MODE_GREEDY = 2

# Which ants deposit (ColonyRun.deposit).
DEPOSIT_ALL = 0  # every ant that reached the goal (Ant System)
DEPOSIT_ITERATION_BEST = 1  # the iteration's best ant, or the best so far every k-th (MAX-MIN)
DEPOSIT_GLOBAL_BEST = 2  # the best ant so far (Ant Colony System)

# Pheromone kept at or above this after a renormalisation, so that weights never underflow to 0.
TAU_FLOOR = 1e-250
# How many ant steps between clock reads inside an iteration (when a time limit is set).
STEPS_PER_CLOCK_READ = 16384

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
    scale *= keep
    for i in range(n_touched):
        edge = touched[i]
        tau_stored[edge] += delta[edge] / scale
        delta[edge] = 0.0
    if scale < scale_floor:
        renormalise(tau_stored, scale)
        return 1.0, True
    return scale, False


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
                s += w * (turn_beta[heading, k] if use_turn else 1.0)
                count += 1
        if count < 2 or s <= 0.0:
            continue
        h = 0.0
        for k in range(n_moves):
            edge = cell * n_moves + k
            if legal[edge] and closed[cell + move_delta[k]] < open_below:
                w = max(weight[edge], floor_w * eta_beta[edge])
                p = w * (turn_beta[heading, k] if use_turn else 1.0) / s
                if p > 0.0:
                    h -= p * math.log(p)
        total += h / math.log(count)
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
def bounded_update(
    tau_stored: np.ndarray,
    scale: float,
    delta: np.ndarray,
    touched: np.ndarray,
    n_touched: int,
    keep: float,
    scale_floor: float,
    tau_min_old: float,
    tau_min: float,
    tau_max: float,
) -> tuple[float, bool]:
    """Eq. 2 with MAX-MIN bounds: tau <- min(max(keep * tau + deposit, tau_min), tau_max).

    The lower bound is kept lazily: the true value of an edge is max(stored * scale, tau_min),
    which stays exact for the edges nobody touched because tau_min never falls (it follows the
    best cost, which never rises) and keep * tau_min_old < tau_min. Only the walked edges are
    written here; the walk reads max(weight, floor) instead of a pass over every edge.
    """
    old_scale = scale
    scale *= keep
    for i in range(n_touched):
        edge = touched[i]
        old = max(tau_stored[edge] * old_scale, tau_min_old)
        value = min(max(keep * old + delta[edge], tau_min), tau_max)
        tau_stored[edge] = value / scale
        delta[edge] = 0.0
    if scale < scale_floor:
        renormalise(tau_stored, scale)
        return 1.0, True
    return scale, False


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


@njit(cache=True)
def count_free(legal: np.ndarray, n_moves: int) -> int:
    """Cells with at least one legal move (the graph's nodes, for ACS's tau0 = 1 / (n L_nn))."""
    n = 0
    for cell in range(legal.size // n_moves):
        for k in range(n_moves):
            if legal[cell * n_moves + k]:
                n += 1
                break
    return n


class ColonyRun(NamedTuple):
    """Everything one colony run reads and writes, as one record (numba takes a named tuple).

    The engine builds it from a GridMap and a parameter set; the arrays marked "out" are written
    in place, `tau_stored` and `rng` are updated in place.
    """

    # the map's moves, flat: move k from cell c is entry c * moves + k
    legal: np.ndarray  # uint8 (cells * moves): move k legal from cell c
    move_delta: np.ndarray  # int64 (moves): index offset of each move
    reverse_move: np.ndarray  # int64 (moves): the move that undoes move k
    step_len: np.ndarray  # float64 (moves)
    eta_beta: np.ndarray  # float64 (cells * moves): static heuristic ** beta, 0 where illegal
    turn_beta: np.ndarray  # float64 (moves + 1, moves): turning operator ** beta by heading
    turn_cost: np.ndarray  # float64 (moves + 1, moves): 1 - h(theta) for the path cost
    tau_stored: np.ndarray  # float64 (cells * moves): pheromone, updated in place
    start: int
    goal: int
    # the colony's parameters
    ants: int
    iterations: int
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
    mark_only_dead_ends: bool  # False: mark every cell an ant got stuck in (the paper's words)
    mark_lifetime: int  # iterations a mark lasts; <= 0: the rest of the run
    staged: bool
    stage_per_ant: bool  # one stage draw per walk instead of per move
    early_end: int
    late_start: int
    early_random: float
    late_greedy: float
    symmetric: bool  # deposits (and local updates) also go on the reverse edge
    deposit: int  # DEPOSIT_ALL, DEPOSIT_ITERATION_BEST or DEPOSIT_GLOBAL_BEST
    global_best_every: int  # with DEPOSIT_ITERATION_BEST: every k-th iteration the best so far
    evaporate_all: bool  # False: only the deposited edges evaporate (ACS)
    bounded: bool  # MAX-MIN pheromone bounds
    p_best: float
    reinit_after: int  # MAX-MIN: reset after this many iterations without a better path; 0 none
    q0: float  # ACS: probability of taking the most attractive move
    xi: float  # ACS local update tau <- (1 - xi) tau + xi tau0 after each move; 0 off
    max_steps: int
    scale_floor: float
    rng: np.ndarray  # uint64 (1): splitmix64 state, updated in place
    t0: float
    deadline: float  # perf_counter() value to stop at; inf for none
    # outputs
    best_path: np.ndarray  # int64 (cells) out
    best_dir: np.ndarray  # int64 (cells) out
    series: np.ndarray  # float64 (N_SERIES, iterations) out
    stats: np.ndarray  # int64 (N_STATS) out


@njit(cache=True)
def _mmas_bounds(q: float, keep: float, cost: float, decisions: int, n_moves: int, p_best: float):
    """MAX-MIN's tau_max = Q / ((1 - keep) L_best) and tau_min from p_best (Stutzle and Hoos 2000,
    eq. 11), with n = the best path's decisions and avg = half the moves per cell."""
    tau_max = q / ((1.0 - keep) * cost)
    root = p_best ** (1.0 / max(1, decisions))
    avg = max(2.0, n_moves / 2.0)
    tau_min = tau_max * (1.0 - root) / ((avg - 1.0) * root)
    return tau_max, min(tau_min, tau_max)


@njit(cache=True)
def _fill(tau_stored: np.ndarray, value: float) -> None:
    for edge in range(tau_stored.size):
        tau_stored[edge] = value


@njit(cache=True)
def run_colony(run: ColonyRun) -> int:
    """Run the colony; returns the best path's length in cells (0 when no ant reached the goal).

    `closed[cell]` merges the tabu list and the dead-end marks into one stamp compared with the
    walk number: a cell is open to walk w when closed[cell] < w. Visiting stamps it with w; a mark
    stamps it with the last walk number of the mark's last iteration (or "forever"). Illegal
    moves point back at the ant's own cell, which is always closed, so the candidate loop has no
    branch on legality.
    """
    legal, move_delta, step_len, eta_beta = run.legal, run.move_delta, run.step_len, run.eta_beta
    reverse_move, symmetric = run.reverse_move, run.symmetric
    turn_beta, turn_cost, tau_stored = run.turn_beta, run.turn_cost, run.tau_stored
    start, goal, ants, iterations = run.start, run.goal, run.ants, run.iterations
    alpha, keep, q, tau0 = run.alpha, run.keep, run.q, run.tau0
    tw_deposit, tw_best = run.turn_weight_deposit, run.turn_weight_best
    use_turn, backtrack, max_backtrack = run.use_turn, run.backtrack, run.max_backtrack
    mark, mark_only_dead_ends, mark_lifetime = run.mark, run.mark_only_dead_ends, run.mark_lifetime
    staged, early_end, late_start = run.staged, run.early_end, run.late_start
    stage_per_ant = run.stage_per_ant
    early_random, late_greedy, max_steps = run.early_random, run.late_greedy, run.max_steps
    deposit_mode, global_best_every, evaporate_all = (
        run.deposit,
        run.global_best_every,
        run.evaporate_all,
    )
    bounded, p_best, reinit_after = run.bounded, run.p_best, run.reinit_after
    q0, xi = run.q0, run.xi
    scale_floor, rng, t0, deadline = run.scale_floor, run.rng, run.t0, run.deadline
    best_path, best_dir, series, stats = run.best_path, run.best_dir, run.series, run.stats
    n_moves = move_delta.size
    n_cells = legal.size // n_moves
    no_heading = n_moves
    timed = deadline < math.inf
    forever = 1 << 62
    use_q0 = q0 > 0.0
    local_update = xi > 0.0

    if run.tau0_nearest_neighbour:
        l_nn = nearest_neighbour_length(legal, move_delta, step_len, eta_beta, start, goal)
        n_free = max(1, count_free(legal, n_moves))
        if l_nn > 0.0:
            tau0 = 1.0 / (n_free * l_nn)
            _fill(tau_stored, tau0)

    closed = np.zeros(n_cells, dtype=np.int64)
    path = np.empty(n_cells, dtype=np.int64)
    path_dir = np.empty(n_cells, dtype=np.int64)
    first_path = np.empty(n_cells, dtype=np.int64)  # the iteration's first path to the goal
    ib_path = np.empty(n_cells if deposit_mode == DEPOSIT_ITERATION_BEST else 1, dtype=np.int64)
    ib_dir = np.empty(ib_path.size, dtype=np.int64)
    delta = np.zeros(tau_stored.size, dtype=np.float64)
    touched = np.empty(tau_stored.size, dtype=np.int32)
    weight = np.empty(tau_stored.size, dtype=np.float64)
    refresh_all_weights(weight, tau_stored, eta_beta, alpha)
    cum = np.empty(n_moves, dtype=np.float64)
    cand_w = np.empty(n_moves, dtype=np.float64)
    state = rng[0]

    scale = 1.0
    walk = 0
    best_cost = math.inf
    best_length = math.inf
    best_deposit_cost = math.inf
    best_len = 0
    marks_total = 0
    died_total = 0
    stagnation_it = 0
    reinits = 0
    last_change = 0  # iteration of the last better path or reset (MAX-MIN reinitialisation)
    tau_min = 0.0
    tau_max = math.inf
    floor_w = 0.0  # tau_min ** alpha in stored units; 0 without bounds
    clock_countdown = STEPS_PER_CLOCK_READ
    stopped = False
    done = 0

    for it in range(iterations):
        if timed and _clock() >= deadline:
            stopped = True
            break
        mode_early = staged and it < early_end
        mode_late = staged and it >= late_start
        mark_until = (it + mark_lifetime) * ants if mark_lifetime > 0 else forever
        n_touched = 0
        it_best = math.inf
        it_best_deposit = math.inf
        ib_len = 0
        cost_sum = 0.0
        reached_count = 0
        first_len = 0
        # all successful ants on one path: needed until the first stagnation, and every
        # iteration for MAX-MIN's reinitialisation
        one_path = stagnation_it == 0 or reinit_after > 0
        had_best = best_len > 0
        it_dead = 0
        it_died = 0
        it_back = 0
        it_marks = 0
        it_random = 0
        it_roulette = 0
        it_greedy = 0
        aborted = False

        for _ant in range(ants):
            walk += 1
            cur = start
            path[0] = start
            path_dir[0] = no_heading
            plen = 1
            closed[start] = walk
            backs_left = max_backtrack
            steps = 0
            reached = False
            ant_mode = MODE_ROULETTE
            if stage_per_ant and (mode_early or mode_late):
                state, u = next_uniform(state)
                if mode_early and u < early_random:
                    ant_mode = MODE_RANDOM
                elif mode_late and u < late_greedy:
                    ant_mode = MODE_GREEDY
            while True:
                if cur == goal:
                    reached = True
                    break
                if steps >= max_steps:
                    stats[WALKS_CUT] += 1
                    break
                if timed:
                    clock_countdown -= 1
                    if clock_countdown <= 0:
                        clock_countdown = STEPS_PER_CLOCK_READ
                        if _clock() >= deadline:
                            aborted = True
                            break
                heading = path_dir[plen - 1]
                count = 0
                total = 0.0
                base = cur * n_moves
                for k in range(n_moves):
                    edge = base + k
                    ok = closed[cur + move_delta[k] * legal[edge]] < walk
                    count += ok
                    w = weight[edge]
                    if bounded:
                        w = max(w, floor_w * eta_beta[edge])
                    w = w * turn_beta[heading, k] if use_turn else w
                    w = w if ok else 0.0
                    cand_w[k] = w
                    total += w
                    cum[k] = total
                if count == 0:
                    it_dead += 1
                    if mark and cur != start:
                        if mark_only_dead_ends:
                            # a dead end for every ant: at most one legal unmarked neighbour,
                            # the ant's own trail counting as open (visits are stamps <= walk)
                            exits = 0
                            for k in range(n_moves):
                                nxt = cur + move_delta[k] * legal[base + k]
                                exits += legal[base + k] != 0 and closed[nxt] <= walk
                            do_mark = exits <= 1
                        else:
                            do_mark = True
                        if do_mark:
                            closed[cur] = mark_until
                            it_marks += 1
                    if backtrack and plen > 1 and backs_left > 0:
                        plen -= 1
                        cur = path[plen - 1]
                        backs_left -= 1
                        it_back += 1
                        steps += 1
                        continue
                    it_died += 1
                    break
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
                    it_random += 1
                elif mode == MODE_GREEDY:
                    it_greedy += 1
                else:
                    it_roulette += 1
                    if not (total > 0.0 and total < math.inf):
                        mode = MODE_RANDOM  # weights unusable: fall back to a uniform choice
                # The choice, written out here: the hot path (a call with array arguments costs
                # more than the choice itself).
                state, u = next_uniform(state)
                if mode == MODE_ROULETTE:
                    # The paper's roulette: subtract each probability from R until R <= 0, i.e.
                    # the first move whose running sum of weights exceeds R * total.
                    target = u * total
                    k = 0
                    while k < n_moves - 1 and cum[k] <= target:
                        k += 1
                elif mode == MODE_RANDOM:
                    nth = min(int(u * count), count - 1)
                    k = 0
                    while True:
                        if closed[cur + move_delta[k] * legal[base + k]] < walk:
                            if nth == 0:
                                break
                            nth -= 1
                        k += 1
                else:
                    # The most probable move; ties broken uniformly by a second draw.
                    k = -1
                    ties = 0
                    for j in range(n_moves):
                        if closed[cur + move_delta[j] * legal[base + j]] >= walk:
                            continue
                        if k < 0 or cand_w[j] > cand_w[k]:
                            k = j
                            ties = 1
                        elif cand_w[j] == cand_w[k]:
                            ties += 1
                            state, u = next_uniform(state)
                            if u * ties < 1.0:
                                k = j
                if local_update:
                    # ACS: tau <- (1 - xi) tau + xi tau0 on the edge just walked, at once
                    edge = base + k
                    tau = (1.0 - xi) * tau_stored[edge] + xi * tau0 / scale
                    tau_stored[edge] = tau
                    weight[edge] = (tau if alpha == 1.0 else tau**alpha) * eta_beta[edge]
                    if symmetric:
                        back = (cur + move_delta[k]) * n_moves + reverse_move[k]
                        tau = (1.0 - xi) * tau_stored[back] + xi * tau0 / scale
                        tau_stored[back] = tau
                        weight[back] = (tau if alpha == 1.0 else tau**alpha) * eta_beta[back]
                cur = cur + move_delta[k]
                path[plen] = cur
                path_dir[plen] = k
                plen += 1
                closed[cur] = walk
                steps += 1
            stats[ANT_STEPS] += steps
            if aborted:
                break
            if not reached:
                continue
            length, turns = _path_cost(path_dir, plen, step_len, turn_cost)
            cost = length + tw_best * turns
            deposit_cost = length + tw_deposit * turns
            reached_count += 1
            cost_sum += cost
            if cost < it_best:
                it_best = cost
            if not one_path:
                pass
            elif reached_count == 1:
                first_len = plen
                first_path[:plen] = path[:plen]
            else:
                if plen != first_len:
                    one_path = False
                else:
                    for i in range(plen):
                        if path[i] != first_path[i]:
                            one_path = False
                            break
            if cost < best_cost:
                best_cost = cost
                best_length = length
                best_deposit_cost = deposit_cost
                best_len = plen
                best_path[:plen] = path[:plen]
                best_dir[:plen] = path_dir[:plen]
                stats[ITERATION_OF_BEST] = it + 1  # counted from 1, as the trace is
                last_change = it
            if deposit_mode == DEPOSIT_ALL:
                amount = q / deposit_cost if deposit_cost > 0.0 else q
                n_touched = _deposit_path(
                    path, path_dir, plen, amount, n_moves, reverse_move, symmetric, delta,
                    touched, n_touched,
                )  # fmt: skip
            elif deposit_mode == DEPOSIT_ITERATION_BEST and deposit_cost < it_best_deposit:
                it_best_deposit = deposit_cost
                ib_len = plen
                ib_path[:plen] = path[:plen]
                ib_dir[:plen] = path_dir[:plen]

        if aborted:
            for i in range(n_touched):  # an unfinished iteration leaves no pheromone
                delta[touched[i]] = 0.0
            stopped = True
            break

        if deposit_mode != DEPOSIT_ALL and best_len > 0:
            use_best = deposit_mode == DEPOSIT_GLOBAL_BEST or ib_len == 0
            if global_best_every > 0 and (it + 1) % global_best_every == 0:
                use_best = True
            if use_best:
                cost, src, src_dir, src_len = best_deposit_cost, best_path, best_dir, best_len
            else:
                cost, src, src_dir, src_len = it_best_deposit, ib_path, ib_dir, ib_len
            amount = q / cost if cost > 0.0 else q
            n_touched = _deposit_path(
                src, src_dir, src_len, amount, n_moves, reverse_move, symmetric, delta,
                touched, n_touched,
            )  # fmt: skip

        renormalised = False
        if not evaporate_all:
            deposited_only_update(tau_stored, scale, delta, touched, n_touched, keep)
        elif bounded and best_len > 0:
            tau_min_old = tau_min
            tau_max, tau_min = _mmas_bounds(
                q, keep, best_deposit_cost, best_len - 1, n_moves, p_best
            )
            if not had_best:
                # MAX-MIN starts every edge at tau_max; here from the first path on
                for i in range(n_touched):
                    delta[touched[i]] = 0.0
                _fill(tau_stored, tau_max)
                scale = 1.0
                renormalised = True
            else:
                scale, renormalised = bounded_update(
                    tau_stored, scale, delta, touched, n_touched, keep, scale_floor,
                    tau_min_old, tau_min, tau_max,
                )  # fmt: skip
            if reinit_after > 0 and (
                it - last_change >= reinit_after or (one_path and reached_count >= 2)
            ):
                _fill(tau_stored, tau_max)
                scale = 1.0
                renormalised = True
                reinits += 1
                last_change = it
            floor_w = (tau_min / scale) ** alpha
        else:
            scale, renormalised = pheromone_update(
                tau_stored, scale, delta, touched, n_touched, keep, scale_floor
            )
        if renormalised:
            stats[RENORMALISATIONS] += 1
            refresh_all_weights(weight, tau_stored, eta_beta, alpha)
        else:
            refresh_weights(weight, tau_stored, eta_beta, alpha, touched, n_touched)
        if stagnation_it == 0 and one_path and reached_count >= 2:
            stagnation_it = it + 1
        marks_total += it_marks
        died_total += it_died
        stats[DEAD_ENDS] += it_dead
        stats[BACKTRACKS] += it_back
        stats[RANDOM_MOVES] += it_random
        stats[ROULETTE_MOVES] += it_roulette
        stats[GREEDY_MOVES] += it_greedy
        stats[ANTS_AT_GOAL] += reached_count

        series[S_SECONDS, it] = _clock() - t0
        series[S_BEST_COST, it] = best_cost
        series[S_BEST_LENGTH, it] = best_length
        series[S_ITERATION_BEST, it] = it_best
        series[S_MEAN_ANT_COST, it] = cost_sum / reached_count if reached_count > 0 else math.nan
        series[S_GOAL_SHARE, it] = reached_count / ants
        series[S_DEAD_ENDS, it] = it_dead
        series[S_ANTS_DIED, it] = it_died
        series[S_BACKTRACKS, it] = it_back
        series[S_MARKS_PLACED, it] = marks_total
        series[S_STAGNATION, it] = (
            _stagnation(
                best_path, best_dir, best_len, legal, move_delta, closed, walk + 1, weight,
                turn_beta, use_turn, floor_w, eta_beta,
            )
            if best_len > 0
            else math.nan
        )  # fmt: skip
        series[S_RANDOM_MOVES, it] = it_random
        series[S_ROULETTE_MOVES, it] = it_roulette
        series[S_GREEDY_MOVES, it] = it_greedy
        done = it + 1

    rng[0] = state
    stats[ITERATIONS_RUN] = done
    stats[MARKS_PLACED] = marks_total
    still_marked = 0
    if marks_total > 0:
        for cell in range(n_cells):
            if closed[cell] > walk:
                still_marked += 1
    stats[CELLS_MARKED] = still_marked
    stats[ANTS_DIED] = died_total
    stats[STAGNATION_ITERATION] = stagnation_it
    stats[REINITIALISATIONS] = reinits
    stats[STOPPED_BY_TIME] = 1 if stopped else 0
    # leave tau_stored holding true values, so a caller (or a test) can read them directly
    if scale != 1.0:
        renormalise(tau_stored, scale)
    if bounded and tau_min > 0.0:
        for edge in range(tau_stored.size):
            if eta_beta[edge] > 0.0 and tau_stored[edge] < tau_min:
                tau_stored[edge] = tau_min
    return best_len
