"""The colony's hooks for published variants (issue 24), each against a case worked out by hand:
the goal's distance, ratio bounds, the turn term of the deposit, pheromone on cells, the tables of
`ColonyPlanner.colony_tables` (additive heuristic, tiers, q0 schedule, candidate order), ties by
turns, MAACO's absolute thresholds; and a wrong table is an error naming the planner and table.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial
from typing import ClassVar

import numpy as np
import pytest

from antbench.maps.grid import GridMap, MotionModel
from antbench.planners import InvalidParameterError
from antbench.planners.aco import kernel, tables
from antbench.planners.aco.configs import ColonyPlanner
from antbench.planners.aco.engine import pheromone_after
from antbench.planners.aco.hooks import ColonyTables, cached_tables
from antbench.planners.api import Budget, Problem, Status

SEEDS = range(8)


def _open(h: int, w: int, start, goal, connectivity: int = 8) -> Problem:
    grid = GridMap(
        np.zeros((h, w), dtype=bool), name=f"open-{h}x{w}", motion=MotionModel(connectivity)
    )
    return Problem(grid, start, goal)


def _ell() -> Problem:
    """An L-shaped corridor, 4-connected: east twice, then south twice (one 90-degree turn)."""
    blocked = np.ones((3, 3), dtype=bool)
    blocked[0, :] = False
    blocked[:, 2] = False
    return Problem(GridMap(blocked, name="ell", motion=MotionModel(4)), (0, 0), (2, 2))


def _turns(path: np.ndarray) -> int:
    steps = np.diff(np.asarray(path), axis=0)
    return int(sum(1 for i in range(1, len(steps)) if tuple(steps[i]) != tuple(steps[i - 1])))


@dataclass(frozen=True)
class Tabled(ColonyPlanner):
    """A colony whose tables come from a class attribute (set per test)."""

    name: ClassVar[str] = "aco-tabled"
    make: ClassVar = staticmethod(lambda problem, iterations: None)

    def colony_tables(self, problem, iterations):
        return type(self).make(problem, iterations)


def _tabled(make, **fields) -> ColonyPlanner:
    cls = type("TabledCase", (Tabled,), {"make": staticmethod(make)})
    return dataclass(frozen=True)(cls)(**fields)


def _goal_distances(problem: Problem) -> np.ndarray:
    """d(target of move, goal) per (cell, move), the goal 0.5 away: the built-in 'goal' base."""
    grid, goal = problem.map, problem.goal
    h, w = grid.shape
    rows, cols = np.indices((h, w))
    dist = np.hypot(rows - goal[0], cols - goal[1])
    dist[goal] = 0.5
    padded = np.pad(dist, 1, constant_values=1.0)
    per_move = [padded[1 + dr : 1 + dr + h, 1 + dc : 1 + dc + w] for dr, dc in grid.motion.offsets]
    return np.stack(per_move, axis=-1).reshape(-1)


def test_goal_distance_sets_the_goal_cells_heuristic():
    problem = _open(3, 3, (0, 0), (2, 2))
    offsets = problem.map.motion.offsets
    into_goal = (1 * 3 + 1) * len(offsets) + offsets.index((1, 1))  # from (1, 1) to (2, 2)
    for distance in (0.5, 0.01):
        eta = tables.heuristic_weight(problem.map, problem.goal, "goal", 7.0, distance)
        assert eta[into_goal] == pytest.approx(distance**-7.0)
    planner = ColonyPlanner(goal_distance=0.01)
    assert planner.settings.goal_distance == 0.01
    with pytest.raises(InvalidParameterError, match="goal_distance = 0: must be"):
        ColonyPlanner(goal_distance=0)


def test_an_additive_table_without_a_turn_term_is_the_goal_heuristic():
    """distance = the goal heuristic's own d and no turn term: the same weights, the same runs."""
    problem = _open(6, 7, (0, 0), (5, 6))
    plain = ColonyPlanner(ants=6, iterations=15, beta=3.0)
    tabled = _tabled(
        lambda p, _it: ColonyTables(distance=_goal_distances(p)), ants=6, iterations=15, beta=3.0
    )
    for seed in SEEDS:
        a = plain.solve(problem, Budget(), seed)
        b = tabled.solve(problem, Budget(), seed)
        np.testing.assert_array_equal(a.path, b.path)
        assert a.stats["ant_steps"] == b.stats["ant_steps"]


def test_ratio_bounds_hold_tau_between_tau_max_over_r_and_tau_max():
    # tau_max = 1 / (keep L_best); keep = 0.7; r = 10: every legal edge in [tau_max / 10, tau_max]
    problem = _open(5, 5, (0, 0), (4, 4))
    planner = ColonyPlanner(
        ants=5, iterations=30, rho=0.3, rho_form="evaporation", q=0.5,
        pheromone_bounds="ratio", tau_min_ratio=10.0,
    )  # fmt: skip
    result = planner.solve(problem, Budget(), 1)
    tau = pheromone_after(planner.settings, problem, Budget(), 1)
    tau_max = 1.0 / (0.7 * result.trace.extra["best_length"][-1])
    legal = np.moveaxis(problem.map.move_mask, 0, -1)
    assert tau[legal].max() == pytest.approx(tau_max)
    assert tau[legal].min() == pytest.approx(tau_max / 10.0)
    with pytest.raises(InvalidParameterError, match='needs evaporation_on="all"'):
        ColonyPlanner(pheromone_bounds="ratio", evaporation_on="deposited")


def test_the_deposits_turn_term_by_hand():
    """One ant on the L corridor (one 90-degree turn, turn cost 0.3 by a table): iteration 1 puts
    every edge at tau_max = 1 / (0.7 * 4); iteration 2 adds q / 4 + q_turn / 0.3 to the best path's
    edges after evaporation, both directions."""
    problem = _ell()
    n = len(problem.map.motion.offsets)
    cost = np.full((n + 1, n), 0.3)
    np.fill_diagonal(cost, 0.0)
    cost[n] = 0.0
    fields = dict(
        ants=1, rho=0.3, rho_form="evaporation", q=0.001, deposit_turn_q=0.002,
        deposit="global_best", pheromone="symmetric", pheromone_bounds="ratio",
    )  # fmt: skip
    planner = _tabled(lambda _p, _it: ColonyTables(turn_cost=cost), **fields)
    variant = partial(cached_tables, planner)  # what the planner's solve hands the engine
    tau = pheromone_after(planner.settings, problem, Budget(iterations=2), 0, variant)
    tau_max = 1.0 / (0.7 * 4.0)
    east, south = problem.map.motion.offsets.index((0, 1)), problem.map.motion.offsets.index((1, 0))
    west = problem.map.motion.offsets.index((0, -1))
    walked = 0.7 * tau_max + 0.001 / 4.0 + 0.002 / 0.3
    assert tau[0, 0, east] == pytest.approx(walked)
    assert tau[0, 1, west] == pytest.approx(walked)  # the reverse edge too
    assert tau[1, 2, south] == pytest.approx(walked)
    with pytest.raises(
        InvalidParameterError, match=r"deposit_turn_q = 0\.1: needs pheromone bounds"
    ):
        ColonyPlanner(deposit_turn_q=0.1)


def test_cell_pheromone_goes_on_every_legal_edge_into_each_path_cell():
    """One ant, one iteration, Ant System: tau = keep tau0 + Q / L on every legal edge into a cell
    of its path (the start included), keep tau0 on every other legal edge."""
    problem = _open(3, 4, (1, 0), (1, 3))
    planner = ColonyPlanner(
        ants=1, rho=0.5, rho_form="evaporation", q=3.0, tau0=1.0, pheromone="cell"
    )
    result = planner.solve(problem, Budget(iterations=1), 2)
    tau = pheromone_after(planner.settings, problem, Budget(iterations=1), 2)
    path = {tuple(map(int, cell)) for cell in result.path}
    length = result.trace.extra["best_length"][-1]
    grid = problem.map
    for k, (dr, dc) in enumerate(grid.motion.offsets):
        for r, c in zip(*np.nonzero(grid.move_mask[k]), strict=True):
            expected = 0.5 + (3.0 / length if (r + dr, c + dc) in path else 0.0)
            assert tau[r, c, k] == pytest.approx(expected), ((r, c), (dr, dc))


def test_tiers_restrict_the_choice_to_the_lowest_tier_present():
    """Tier 1 = east only, tier 2 = the rest: on an open strip every walk goes straight east; on a
    wall the ant falls back to tier 2 and still reaches the goal."""

    def east_first(p, _it):
        east = p.map.motion.offsets.index((0, 1))
        tier = np.full((p.map.height * p.map.width, len(p.map.motion.offsets)), 2, dtype=np.uint8)
        tier[:, east] = 1
        return ColonyTables(tier=tier.reshape(-1))

    planner = _tabled(east_first, ants=4, iterations=3)
    problem = _open(3, 6, (1, 0), (1, 5))
    for seed in SEEDS:
        result = planner.solve(problem, Budget(), seed)
        assert result.status is Status.SOLVED and len(result.path) == 6 and _turns(result.path) == 0
        assert result.stats["ant_steps"] == 4 * 3 * 5  # no ant ever left the row
    blocked = np.zeros((3, 6), dtype=bool)
    blocked[0:2, 3] = True  # a wall in the way: east is closed at (1, 2)
    walled = Problem(GridMap(blocked, name="wall", motion=MotionModel(8)), (1, 0), (1, 5))
    assert all(planner.solve(walled, Budget(), s).status is Status.SOLVED for s in SEEDS)


def test_a_q0_schedule_is_read_per_iteration():
    """q0 = 0 for the first 5 iterations, 0.95 after: no greedy move before, many after."""
    schedule = np.r_[np.zeros(5), np.full(5, 0.95)]
    planner = _tabled(lambda _p, it: ColonyTables(q0=schedule[:it]), ants=5, iterations=10)
    problem = _open(6, 6, (0, 0), (5, 5))
    result = planner.solve(problem, Budget(), 0)
    greedy = result.trace.extra["greedy_moves"]
    assert greedy[:5].sum() == 0 and greedy[5:].min() > 0
    too_long = _tabled(lambda _p, _it: ColonyTables(q0=schedule), iterations=4)
    with pytest.raises(InvalidParameterError, match=r"colony_tables\(\).q0 has shape \(10,\)"):
        too_long.solve(problem, Budget(), 0)


def _greedy(weights, order, tolerance, draws=4000):
    """How often `_choose_move`'s greedy branch picks each candidate."""
    w = np.asarray(weights, dtype=np.float64)
    ok = np.ones(w.size, dtype=np.uint8)
    counts = np.zeros(w.size, dtype=np.int64)
    state = 12345
    for _ in range(draws):
        # the state back from compiled code is a Python int: as uint64 again, as the kernel keeps it
        state, k = kernel._choose_move(
            np.uint64(state % 2**64), kernel.MODE_GREEDY, w.sum(), w.size, np.cumsum(w), w, ok,
            np.asarray(order, dtype=np.int64), tolerance, 1.0,
        )  # fmt: skip
        counts[k] += 1
    return counts / draws


def test_greedy_ties_by_tolerance_follow_the_candidate_order():
    """MAACO's code: the last candidate that beat the running maximum ties with every later one
    within the tolerance. Exact ties (tolerance 0) keep the built-ins' rule."""
    weights = [1.0, 1.0 + 1e-12, 0.5, 1.0]
    exact = _greedy(weights, [0, 1, 2, 3], 0.0)
    assert exact[1] == 1.0
    forward = _greedy(weights, [0, 1, 2, 3], 1e-9)  # {1, 3}: 0 came before the maximum
    assert forward[0] == 0 and forward[2] == 0 and 0.45 < forward[1] < 0.55
    backward = _greedy(weights, [3, 2, 1, 0], 1e-9)  # {1, 0}: 3 came before it
    assert backward[3] == 0 and backward[2] == 0 and 0.45 < backward[0] < 0.55


def test_uniform_below_makes_the_roulette_uniform():
    """A threshold above every summed weight: the first iteration's ants walk as a random walk
    with a tabu list, far longer than the heuristic's (beta 8) walks."""
    problem = _open(8, 8, (0, 0), (7, 7))
    greedy = ColonyPlanner(ants=20, iterations=1, beta=8.0)
    blind = ColonyPlanner(ants=20, iterations=1, beta=8.0, uniform_below=1e300)
    steered = [greedy.solve(problem, Budget(), s).stats["ant_steps"] for s in SEEDS]
    random_walks = [blind.solve(problem, Budget(), s).stats["ant_steps"] for s in SEEDS]
    assert max(steered) < min(random_walks)


def test_fewer_turns_breaks_ties_of_equal_length():
    """Ant System (every ant deposits, so the best path never steers a walk): the same walks with
    either rule; among equal lengths `fewer_turns` keeps the path with fewer heading changes."""
    problem = _open(3, 6, (0, 0), (2, 5))
    fewer_better = 0
    for seed in SEEDS:
        earliest = ColonyPlanner(ants=10, iterations=10, beta=2.0).solve(problem, Budget(), seed)
        fewer = ColonyPlanner(ants=10, iterations=10, beta=2.0, best_ties="fewer_turns").solve(
            problem, Budget(), seed
        )
        assert fewer.stats["ant_steps"] == earliest.stats["ant_steps"]
        assert fewer.trace.best_cost[-1] == pytest.approx(earliest.trace.best_cost[-1])
        assert _turns(fewer.path) <= _turns(earliest.path)
        fewer_better += _turns(fewer.path) < _turns(earliest.path)
    assert fewer_better >= 1


@pytest.mark.parametrize(
    ("tables_", "message"),
    [
        (ColonyTables(distance=np.ones(5)), r"colony_tables\(\)\.distance has shape \(5,\)"),
        (
            ColonyTables(distance=np.zeros(9 * 8)),
            r"colony_tables\(\)\.distance plus turn_add must be > 0",
        ),
        (
            ColonyTables(tau_init=np.full(9 * 8, np.nan)),
            r"colony_tables\(\)\.tau_init must be finite",
        ),
        (ColonyTables(turn_add=np.zeros((9, 8))), r"colony_tables\(\)\.turn_add needs `distance`"),
        (
            ColonyTables(order=np.zeros(8, dtype=np.int64)),
            r"colony_tables\(\)\.order must be a permutation",
        ),
        (
            ColonyTables(tau_min_ratio=0.5),
            r"colony_tables\(\)\.tau_min_ratio = 0.5: must be a number > 1",
        ),
        ("not tables", r"colony_tables\(\) must return a ColonyTables or None, not str"),
    ],
)
def test_a_wrong_table_is_an_error_naming_the_planner_and_the_table(tables_, message):
    planner = _tabled(lambda _p, _it: tables_, iterations=2)
    with pytest.raises(InvalidParameterError, match="planner 'aco-tabled': " + message):
        planner.solve(_open(3, 3, (0, 0), (2, 2)), Budget(), 0)


def test_tables_are_built_once_per_planner_map_and_query():
    built = []

    def table(problem, iterations):
        built.append(iterations)
        return ColonyTables(q0=np.zeros(iterations))

    planner = _tabled(table, iterations=2)
    problem = _open(3, 3, (0, 0), (2, 2))
    for seed in range(3):
        assert planner.solve(problem, Budget(), seed).status is Status.SOLVED
    assert built == [2]
    planner.solve(problem, Budget(iterations=1), 0)  # another iteration count: other tables
    assert built == [2, 1]
