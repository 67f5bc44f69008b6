"""The colony's diagnostics, its readings of the paper and the standard ACO variants.

Diagnostics: on a map with dead-end pockets the modified colony steps back and marks, the classic
one dies and never does either; a one-path corridor stagnates at once. Readings: symmetric
pheromone is equal both ways, turn_cost_in separates the deposit from the best-path choice, a
per-ant stage draw gives whole walks one mode. MAX-MIN keeps its pheromone between its bounds;
ACS keeps every unwalked edge at tau0 and takes the greedy move with probability q0.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import binomtest

from antbench.maps.grid import GridMap, MotionModel
from antbench.planners.aco import AntColonySystem, ClassicACO, MaxMinACO, ModifiedACO
from antbench.planners.aco.engine import pheromone_after
from antbench.planners.api import Budget, Problem

SEEDS = range(10)


@pytest.fixture(scope="module")
def pockets() -> Problem:
    """8-connected 12x20: a top corridor with four 1-wide dead-end pockets hanging down."""
    blocked = np.ones((12, 20), dtype=bool)
    blocked[0:2, :] = False
    for col in (3, 7, 11, 15):
        blocked[2:11, col] = False
    grid = GridMap(blocked, name="pockets", motion=MotionModel(8, corner_cutting=False))
    return Problem(grid, (0, 0), (0, 19))


def test_modified_colony_steps_back_and_marks_where_classic_dies(pockets):
    for seed in SEEDS:
        modified = ModifiedACO(iterations=30).solve(pockets, Budget(), seed)
        classic = ClassicACO(iterations=30).solve(pockets, Budget(), seed)
        assert modified.stats["backtracks"] > 0 and modified.stats["marks_placed"] > 0, seed
        assert modified.stats["cells_marked"] == modified.stats["marks_placed"]  # permanent
        assert modified.stats["ants_died"] == 0
        assert classic.stats["backtracks"] == 0 and classic.stats["marks_placed"] == 0
        assert classic.stats["cells_marked"] == 0
        for result in (modified, classic):
            stats, extra = result.stats, result.trace.extra
            assert 0.0 <= stats["death_rate"] <= 1.0 and 0.0 <= stats["first_death_rate"] <= 1.0
            assert extra["ants_died"].sum() == stats["ants_died"]
            assert stats["first_death_rate"] == extra["ants_died"][0] / 25
            walks = 25 * stats["iterations_run"]
            assert stats["death_rate"] == pytest.approx(stats["ants_died"] / walks)
    deaths = [ClassicACO(iterations=30).solve(pockets, Budget(), s).stats for s in SEEDS]
    assert min(d["first_death_rate"] for d in deaths) > 0  # the pockets catch the first ants


def test_marks_that_expire_leave_fewer_cells_marked_than_placed(pockets):
    planner = ModifiedACO(iterations=30, mark_lifetime=1, rho=0.99, q=0.01, staged=False)
    stats = [planner.solve(pockets, Budget(), s).stats for s in SEEDS]
    assert all(s["cells_marked"] <= s["marks_placed"] for s in stats)
    assert sum(s["marks_placed"] for s in stats) > sum(s["cells_marked"] for s in stats)


def test_a_one_path_corridor_stagnates_in_the_first_iteration():
    grid = GridMap(np.zeros((1, 8), dtype=bool), name="corridor", motion=MotionModel(4))
    result = ClassicACO(iterations=5).solve(Problem(grid, (0, 0), (0, 7)), Budget(), 0)
    assert result.stats["stagnation_iteration"] == 1


def test_an_open_map_keeps_ants_apart_in_the_early_random_stage():
    grid = GridMap(np.zeros((16, 16), dtype=bool), name="open-16")
    problem = Problem(grid, (0, 0), (15, 15))
    for seed in range(3):
        result = ModifiedACO(iterations=10, stage_bounds=(1.0, 1.0)).solve(problem, Budget(), seed)
        assert "stagnation_iteration" not in result.stats  # absent: never one path


def test_symmetric_pheromone_is_equal_both_ways_and_directed_is_not(pockets):
    grid = pockets.map
    offsets = grid.motion.offsets
    for reading, equal in (("symmetric", True), ("directed", False)):
        planner = ClassicACO(iterations=20, pheromone=reading)
        tau = pheromone_after(planner.settings, pockets, Budget(), 1)
        same = []
        for k, (dr, dc) in enumerate(offsets):
            back = offsets.index((-dr, -dc))
            for r, c in np.argwhere(grid.move_mask[k]):
                same.append(np.isclose(tau[r, c, k], tau[r + dr, c + dc, back], rtol=1e-9))
        assert all(same) if equal else not all(same), reading


def _ell() -> Problem:
    # an L-shaped corridor forces one 90-degree turn: turn cost 1 - 0.7 = 0.3
    blocked = np.ones((3, 3), dtype=bool)
    blocked[0, :] = False
    blocked[:, 2] = False
    return Problem(GridMap(blocked, name="ell", motion=MotionModel(4)), (0, 0), (2, 2))


@pytest.mark.parametrize(
    ("where", "best_cost", "deposit_cost"),
    [("both", 4.6, 4.6), ("best", 4.6, 4.0), ("deposit", 4.0, 4.6)],
)
def test_turn_cost_in_separates_the_deposit_from_the_best_path(where, best_cost, deposit_cost):
    problem = _ell()
    planner = ModifiedACO(ants=1, staged=False, turn_weight=2.0, turn_cost_in=where)
    result = planner.solve(problem, Budget(iterations=1), seed=0)
    assert result.trace.best_cost[-1] == pytest.approx(best_cost)
    tau = pheromone_after(planner.settings, problem, Budget(iterations=1), seed=0)
    east = problem.map.motion.offsets.index((0, 1))
    assert tau[0, 0, east] == pytest.approx(0.2 + 800.0 / deposit_cost)


def test_a_per_ant_stage_draw_gives_whole_walks_one_mode():
    """With early_random 0.5, per move about half of each walk's moves are random; per ant a
    walk is all random or all roulette, so the per-iteration share spreads far wider."""
    grid = GridMap(np.zeros((16, 16), dtype=bool), name="open-16")
    problem = Problem(grid, (0, 0), (15, 15))
    spread = {}
    for draw in ("move", "ant"):
        planner = ModifiedACO(
            iterations=20, stage_bounds=(1.0, 1.0), early_random=0.5, stage_draw=draw
        )
        shares = []
        for seed in range(5):
            extra = planner.solve(problem, Budget(), seed).trace.extra
            shares += list(
                extra["random_moves"] / (extra["random_moves"] + extra["roulette_moves"])
            )
        spread[draw] = float(np.var(shares))
    assert spread["ant"] > 5 * spread["move"], spread


def test_max_min_pheromone_stays_between_its_bounds(pockets):
    planner = MaxMinACO(iterations=60)
    n_moves = len(pockets.map.motion.offsets)
    legal = np.moveaxis(pockets.map.move_mask, 0, -1)
    for seed in range(3):
        result = planner.solve(pockets, Budget(), seed)
        assert result.solved
        tau = pheromone_after(planner.settings, pockets, Budget(), seed)[legal]
        cost = result.trace.best_cost[-1]
        tau_max = 1.0 / (planner.rho * cost)  # Q / ((1 - keep) L_best), Q = 1, keep = 1 - rho
        root = 0.05 ** (1.0 / (len(result.path) - 1))
        tau_min = tau_max * (1 - root) / ((n_moves / 2 - 1) * root)
        assert tau.max() <= tau_max * (1 + 1e-9)
        assert tau.min() >= tau_min * (1 - 1e-9)
        assert tau.max() > 0.5 * tau_max  # the best path is held near the top


def test_acs_leaves_unwalked_edges_at_tau0_and_is_greedy_with_probability_q0(pockets):
    planner = AntColonySystem(iterations=40)
    legal = np.moveaxis(pockets.map.move_mask, 0, -1)
    for seed in range(3):
        result = planner.solve(pockets, Budget(), seed)
        assert result.solved
        tau = pheromone_after(planner.settings, pockets, Budget(), seed)[legal]
        tau0 = tau.min()
        assert np.count_nonzero(np.isclose(tau, tau0, rtol=1e-12)) > tau.size / 2
        assert tau0 < 1.0  # not the fixed tau0: 1 / (free cells * L_nn)
        greedy, roulette = result.stats["greedy_moves"], result.stats["roulette_moves"]
        assert binomtest(greedy, greedy + roulette, 0.9).pvalue > 1e-3
