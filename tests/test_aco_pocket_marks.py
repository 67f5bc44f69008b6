"""The "pocket" mark rule never lengthens a route (so never cuts the start from the goal, nor
lengthens the optimum), and it fills the pockets where ants get stuck.

`kernel._pocket_mark_ok` is the rule's whole test. It is driven here adversarially: on random maps
under every motion model, cells are offered for marking in random orders, as often as the rule
accepts them, far beyond anything a colony does, and no accepted mark may lengthen the shortest
path between any two unmarked cells (the start-goal guarantee and the optimum's are special
cases; the proof is the rule's docstring: each accepted mark has a detour as short round it, and
the marks are judged one by one on the marks standing). The checker is shown to catch a mark
that does lengthen a route. Then whole colonies: the marks left at the end keep the start-goal
optimum under the colony's own moves (a mark closes a cell; the map's walls alone decide where a
diagonal move may cut a corner, as for every ant), and they fire in comb, U, bug and spiral traps.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import shortest_path

from antbench.maps.generators import generate
from antbench.maps.grid import GridMap, MotionModel
from antbench.maps.shortest import optimal_cost
from antbench.planners.aco import ModifiedACO, kernel
from antbench.planners.aco.fields import MARKS
from antbench.planners.aco.setup_cache import move_tables, turn_tables
from antbench.planners.api import Budget, Problem

MOTIONS = (
    MotionModel(connectivity=4),
    MotionModel(connectivity=8, corner_cutting=False),
    MotionModel(connectivity=8, corner_cutting=True),
)


def _rule(grid: GridMap):
    """(tables, work) of the kernel for `grid`: what `_pocket_mark_ok` reads."""
    moves = move_tables(grid)
    turn_beta, turn_cost = turn_tables(grid.motion.offsets, None, 6.0, (1.0,) * 5)
    tables = kernel.MapTables(
        legal=moves.legal,
        move_bits=moves.move_bits,
        move_delta=moves.move_delta,
        reverse_move=moves.reverse_move,
        step_len=moves.step_len,
        eta_beta=np.ones(moves.legal.size),
        eta_cell=np.ones(1),
        eta_move=np.ones(1),
        turn_beta=turn_beta,
        turn_cost=turn_cost,
        move_rc=moves.move_rc,
        width=grid.width,
    )
    settings = kernel.KernelSettings(**ModifiedACO().settings.kernel)
    work = kernel._work(tables, settings, np.ones(moves.legal.size))
    return tables, work


def _distances(grid: GridMap, open_cells: np.ndarray) -> np.ndarray:
    """All-pairs shortest path lengths between open cells under the map's moves (inf: apart)."""
    moves = move_tables(grid)
    n_moves = len(grid.motion.offsets)
    rows, cols, costs = [], [], []
    for c in np.flatnonzero(open_cells):
        for k in range(n_moves):
            if moves.legal[c * n_moves + k] and open_cells[c + moves.move_delta[k]]:
                rows.append(c)
                cols.append(c + moves.move_delta[k])
                costs.append(moves.step_len[k])
    n = open_cells.size
    return shortest_path(csr_matrix((costs, (rows, cols)), shape=(n, n)), method="D")


class DistanceGuard:
    """After each accepted mark: no pair of open cells may be farther apart than before it."""

    def __init__(self, grid: GridMap) -> None:
        self.grid = grid
        self.dist = _distances(grid, ~grid.blocked.reshape(-1))

    def check(self, open_cells: np.ndarray, cell: int) -> None:
        now = _distances(self.grid, open_cells)
        keep = np.flatnonzero(open_cells)
        before = self.dist[np.ix_(keep, keep)]
        assert np.all(now[np.ix_(keep, keep)] <= before + 1e-9), f"marking {cell} lengthened"
        self.dist = now


def _offer_marks(grid: GridMap, seed: int, guard: DistanceGuard) -> int:
    """Offer every free cell for marking in random orders, four rounds, with some cells on an
    ant's own trail (which the rule counts as open); the guard checks each accepted mark."""
    rng = np.random.default_rng(seed)
    tables, work = _rule(grid)
    h, w = grid.shape
    free = ~grid.blocked.reshape(-1)
    walk = 5
    work.closed[:] = np.where(rng.random(h * w) < 0.3, walk, 0)
    marked = np.zeros(h * w, dtype=bool)
    accepted = 0
    for _round in range(4):
        for cell in rng.permutation(np.flatnonzero(free)):
            if not marked[cell] and kernel._pocket_mark_ok(int(cell), walk, tables, work):
                work.closed[cell] = walk + 1_000_000
                marked[cell] = True
                accepted += 1
                guard.check(free & ~marked, int(cell))
    return accepted


@pytest.mark.parametrize("motion", MOTIONS, ids=lambda m: m.describe())
@pytest.mark.parametrize("seed", range(4))
def test_pocket_marks_in_any_order_never_lengthen_a_shortest_path(motion, seed):
    grid = generate("random", height=11, width=11, seed=400 + seed, density=0.25).map
    grid = grid.with_motion(motion)
    accepted = _offer_marks(grid, seed, DistanceGuard(grid))
    assert accepted > 0, "the rule never accepted a mark"


def test_the_guard_catches_a_mark_that_lengthens_a_route():
    """The check above can fail: a mark in the middle of a corridor cuts it."""
    blocked = np.ones((3, 7), dtype=bool)
    blocked[1, :] = False
    grid = GridMap(blocked, motion=MotionModel(connectivity=8, corner_cutting=False))
    guard = DistanceGuard(grid)
    open_cells = ~grid.blocked.reshape(-1)
    middle = 1 * 7 + 3
    open_cells[middle] = False
    with pytest.raises(AssertionError, match="lengthened"):
        guard.check(open_cells, middle)
    tables, work = _rule(grid)
    assert not kernel._pocket_mark_ok(middle, 0, tables, work)  # nor does the rule mark it
    assert kernel._pocket_mark_ok(1 * 7 + 6, 0, tables, work)  # the corridor's end it does


def test_a_pocket_fills_from_its_end_to_its_mouth():
    """A 3-wide pocket off a corridor: offered cell by cell from the end, every one passes."""
    blocked = np.ones((7, 9), dtype=bool)
    blocked[3, :] = False  # the corridor
    blocked[0:3, 3:6] = False  # the pocket above it, 3 wide and 3 deep
    grid = GridMap(blocked, motion=MotionModel(connectivity=8, corner_cutting=False))
    tables, work = _rule(grid)
    pocket = [(r, c) for r in range(3) for c in (3, 5, 4)]  # rows from the end, corners first
    for r, c in pocket:
        cell = r * 9 + c
        assert kernel._pocket_mark_ok(cell, 0, tables, work), (r, c)
        work.closed[cell] = 1_000_000
    assert not kernel._pocket_mark_ok(3 * 9 + 4, 0, tables, work)  # the corridor stays open


TRAPS = {
    "comb": ("comb-trap", {"height": 20, "width": 20, "seed": 201, "teeth": 8}),
    "u": ("u-trap", {"height": 30, "width": 30, "seed": 201, "depth": 12}),
    "bug": (
        "u-trap",
        {"height": 30, "width": 30, "seed": 201, "depth": 10, "breadth": 12, "mouth": 1},
    ),
    "spiral": ("spiral-trap", {"height": 20, "width": 20, "seed": 201, "turns": 2}),
}


@pytest.mark.parametrize("trap", sorted(TRAPS))
def test_colony_marks_fire_in_traps_and_keep_the_optimum(trap):
    gen, params = TRAPS[trap]
    loaded = generate(gen, **params)
    problem = Problem(loaded.map, loaded.default_start, loaded.default_goal)
    optimum = optimal_cost(loaded.map, problem.start, problem.goal)
    fired = 0
    for seed in range(6):
        result = ModifiedACO().solve(problem, Budget(iterations=60), seed)
        assert result.solved
        marks = result.extras.get(MARKS)
        if marks is None:
            continue
        fired += 1
        assert marks.sum() == result.stats["cells_marked"]
        assert not marks[problem.start] and not marks[problem.goal]
        # the colony's own moves (the map's walls decide corner cutting; a mark closes a cell)
        open_cells = ~loaded.map.blocked.reshape(-1) & ~marks.reshape(-1).astype(bool)
        w = loaded.map.width
        start, goal = problem.start[0] * w + problem.start[1], problem.goal[0] * w + problem.goal[1]
        dist = _distances(loaded.map, open_cells)
        assert dist[start, goal] == pytest.approx(optimum)
    assert fired >= 5, fired
