"""The colony's memory layout (planners/aco/layout.py, prefetch.py, arena.py): aligned arrays,
the per-cell legal-move bits, the prefetch hint and the int32 tabu stamps' renumbering; none of
them may change a result."""

from __future__ import annotations

import numpy as np
import pytest
from numba import njit

from antbench.maps.generators import generate
from antbench.maps.grid import GridMap, MotionModel
from antbench.maps.presets import load
from antbench.planners.aco import arena, kernel, layout, setup_cache
from antbench.planners.aco.prefetch import prefetch
from antbench.planners.api import Budget, Problem
from antbench.planners.errors import PlannerError
from antbench.planners.registry import make


@pytest.mark.parametrize("dtype", [np.float64, np.int32, np.uint8])
@pytest.mark.parametrize("size", [1, 7, 4096, 2**21 + 3])
def test_aligned_arrays_start_a_cache_line(size, dtype):
    for made in (layout.aligned_empty(size, dtype), layout.aligned_zeros(size, dtype)):
        assert made.ctypes.data % layout.CACHE_LINE == 0
        assert made.shape == (size,) and made.dtype == dtype
    assert not layout.aligned_zeros(size, dtype).any()
    source = np.arange(size, dtype=dtype)
    copied = layout.aligned_copy(source)
    assert copied.ctypes.data % layout.CACHE_LINE == 0
    np.testing.assert_array_equal(copied, source)


@pytest.mark.parametrize("connectivity", [4, 8])
def test_move_bits_are_the_legal_moves(connectivity):
    loaded = generate("random", height=30, width=40, seed=3, density=0.3)
    grid = GridMap(loaded.map.blocked, motion=MotionModel(connectivity=connectivity))
    moves = setup_cache.move_tables(grid)
    n_moves = connectivity
    legal = moves.legal.reshape(-1, n_moves)
    for k in range(n_moves):
        np.testing.assert_array_equal((moves.move_bits >> k) & 1, legal[:, k])
    with pytest.raises(ValueError, match="at most 8 moves"):
        layout.move_bits(np.ones(9 * 4, dtype=np.uint8), 9)


def test_per_edge_tables_and_arena_arrays_are_aligned():
    loaded = load("paper-style-20a")
    grid = loaded.map
    moves = setup_cache.move_tables(grid)
    eta = setup_cache.heuristic_weight(grid, loaded.default_goal, "goal", 6.0)
    work = arena.take(grid.height * grid.width, 8, 100)
    try:
        for array in (moves.legal, eta, work.tau, work.scratch.weight, work.scratch.delta):
            assert array.ctypes.data % layout.CACHE_LINE == 0
        assert work.scratch.closed.dtype == layout.STAMP_DTYPE
    finally:
        arena.give_back(work)


@pytest.mark.parametrize("kind", ["goal", "step"])
@pytest.mark.parametrize("connectivity, corner_cutting", [(4, False), (8, False), (8, True)])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_floor_factors_give_eta_beta_exactly(kind, connectivity, corner_cutting, seed):
    """MAX-MIN's floor reads eta^beta as eta_cell[target] * eta_move[k]: on every legal move it
    must be the per-edge table's value to the bit (one factor is 1.0), or the floor changes."""
    loaded = generate("random", height=23, width=31, seed=seed, density=0.3)
    motion = MotionModel(connectivity=connectivity, corner_cutting=corner_cutting)
    grid = GridMap(loaded.map.blocked, motion=motion)
    goal = loaded.default_goal
    eta = setup_cache.heuristic_weight(grid, goal, kind, 6.0).reshape(grid.height * grid.width, -1)
    per_cell, per_move = setup_cache.heuristic_factors(grid, goal, kind, 6.0)
    moves = setup_cache.move_tables(grid)
    legal = moves.legal.reshape(eta.shape).astype(bool)
    cells, ks = np.nonzero(legal)
    product = per_cell[cells + moves.move_delta[ks]] * per_move[ks]
    assert np.array_equal(product, eta[cells, ks])  # exact, not close
    assert (eta[~legal] == 0.0).all() and legal.any()
    assert (per_cell == 1.0).all() or (per_move == 1.0).all()
    assert per_cell.ctypes.data % layout.CACHE_LINE == 0
    assert not per_cell.flags.writeable and not per_move.flags.writeable


@njit(cache=True)
def _sum_with_prefetch(values, at):
    total = 0.0
    for i in range(at.size):
        prefetch(values, at[i] + 1_000_000)  # far past the end: a hint never faults
        prefetch(values, at[i])
        total += values[at[i]]
    return total


def test_prefetch_changes_no_value():
    values = np.random.default_rng(5).random(1000)
    at = np.random.default_rng(6).integers(0, 1000, 500)
    expected = 0.0
    for i in at:  # the same order of additions
        expected += values[i]
    assert _sum_with_prefetch(values, at) == expected


def _problem() -> Problem:
    loaded = load("trap-20")
    return Problem(loaded.map, loaded.default_start, loaded.default_goal)


def _same(a, b) -> None:
    np.testing.assert_array_equal(a.path, b.path)
    assert a.stats == b.stats


def test_stamps_near_their_limit_are_renumbered_with_the_same_result():
    """A worker's walk numbers grow run after run; before a run would pass kernel.FOREVER (int32)
    the arena clears its stamps and numbers from 0 again, and the run is the one a fresh arena
    gives (earlier runs' stamps are all below the next run's walks either way)."""
    arena.clear()
    problem = _problem()
    planner = make("aco-modified", iterations=20)
    fresh = planner.solve(problem, Budget(), 4)
    shape = (problem.map.height * problem.map.width, len(problem.map.motion.offsets))
    kept = arena._kept[shape]
    kept.scratch.walks[0] = kernel.FOREVER - 100  # 20 x 25 walks would pass the limit
    kept.scratch.closed[:] = kernel.FOREVER - 200
    renumbered = planner.solve(problem, Budget(), 4)
    _same(fresh, renumbered)
    # numbered from 0 again: the base stamp 1, the 500 walks 2..501
    assert arena._kept[shape].scratch.walks[0] == 20 * 25 + 1


def test_a_run_of_more_walks_than_the_stamps_number_is_refused():
    with pytest.raises(PlannerError, match="ants x iterations"):
        arena.take(400, 8, kernel.FOREVER)


def test_a_mark_lifetime_past_the_stamps_limit_lasts_the_run():
    """mark_until is capped at FOREVER (a longer mark would not fit an int32 stamp): a lifetime
    past every walk of the run marks as a mark for the rest of the run does."""
    problem = _problem()
    forever = make("aco-modified", iterations=30, mark_lifetime=None).solve(problem, Budget(), 2)
    long = make("aco-modified", iterations=30, mark_lifetime=10**12).solve(problem, Budget(), 2)
    assert forever.stats["marks_placed"] > 0
    _same(forever, long)
