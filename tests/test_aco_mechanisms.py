"""Each modified mechanism does what it exists for, judged over many seeds (never one lucky run).

Turning operator: fewer turns on a map that allows straight paths. Dead-end marks: once a pocket
is marked, later ants stay out of it; marks that decay let them back in. Staged rule: the shares
of random, roulette and greedy moves follow the schedule.
"""

from __future__ import annotations

import time

import numpy as np
import pytest
from scipy.stats import binomtest, mannwhitneyu

from antbench.maps.grid import GridMap, MotionModel
from antbench.maps.metrics import heading_changes
from antbench.planners.aco import PAPER_TURNING_OPERATOR, ClassicACO, ModifiedACO
from antbench.planners.api import Budget, Problem

SEEDS = range(20)


def _turns(planner, problem: Problem) -> list[int]:
    out = []
    for seed in SEEDS:
        result = planner.solve(problem, Budget(), seed)
        assert result.solved, f"{planner.name} seed {seed}: {result.message}"
        out.append(int(np.count_nonzero(heading_changes(result.path))))
    return out


@pytest.fixture(scope="module")
def open_diagonal() -> Problem:
    """16x16 without obstacles, corner to corner: the one shortest path is a straight diagonal."""
    return Problem(GridMap(np.zeros((16, 16), dtype=bool), name="open-16"), (0, 0), (15, 15))


def test_turning_operator_lowers_turns_on_open_map(open_diagonal):
    plain = _turns(ClassicACO(iterations=50), open_diagonal)
    turning = _turns(
        ClassicACO(iterations=50, turning_operator=PAPER_TURNING_OPERATOR), open_diagonal
    )
    assert mannwhitneyu(turning, plain, alternative="less").pvalue < 0.01, (plain, turning)
    assert np.mean(turning) <= np.mean(plain) - 1.0, (plain, turning)


def test_modified_planner_turns_less_than_classic_on_open_map(open_diagonal):
    classic = _turns(ClassicACO(iterations=50), open_diagonal)
    modified = _turns(ModifiedACO(iterations=50), open_diagonal)
    assert mannwhitneyu(modified, classic, alternative="less").pvalue < 0.01, (classic, modified)


# -- dead-end marks -----------------------------------------------------------------------------
BRANCHES = (3, 7, 11)  # columns where a dead-end branch of depth 4 leaves the corridor
DEPTH = 4


@pytest.fixture(scope="module")
def branch_map() -> Problem:
    """A 1-wide corridor (row 0) from start to goal with three dead-end branches hanging off it.

    4-connected, so the only places where an ant can be stuck are the branches: an ant that goes
    down a branch is stuck at its bottom and, backing up, again at each branch cell (its tabu list
    forbids the way it came), so it meets DEPTH dead ends per visit.
    """
    blocked = np.ones((DEPTH + 1, 15), dtype=bool)
    blocked[0, :] = False
    for col in BRANCHES:
        blocked[1:, col] = False
    grid = GridMap(blocked, name="branches", motion=MotionModel(connectivity=4))
    return Problem(grid, (0, 0), (0, 14))


def _dead_ends_and_marks(planner, problem: Problem) -> tuple[list[int], list[int]]:
    dead, marks = [], []
    for seed in SEEDS:
        result = planner.solve(problem, Budget(iterations=5), seed)
        assert result.solved
        dead.append(int(result.stats["dead_ends"]))
        marks.append(int(result.stats["marks_placed"]))
        if planner.mark_lifetime is None:  # permanent marks: every mark still stands at the end
            assert result.stats["cells_marked"] == result.stats["marks_placed"]
    return dead, marks


def test_dead_end_marks_keep_later_ants_out_of_a_marked_pocket(branch_map):
    base = dict(staged=False, turning_operator=None)
    dead, marks = _dead_ends_and_marks(ModifiedACO(**base), branch_map)
    # every branch cell is marked by the first ant that backs out of it ...
    assert set(marks) == {DEPTH * len(BRANCHES)}, marks
    # ... and no ant ever meets a marked branch again: one dead end per branch cell, in all runs
    assert dead == marks
    dead_unmarked, marks_unmarked = _dead_ends_and_marks(
        ModifiedACO(mark_dead_ends=False, **base), branch_map
    )
    assert set(marks_unmarked) == {0}
    # without marks, ants keep walking into the branches (about a third of them at each junction)
    assert min(dead_unmarked) > 3 * DEPTH * len(BRANCHES), dead_unmarked


def test_marks_that_decay_let_ants_back_in(branch_map):
    # pheromone kept nearly flat (keep 99%, tiny deposits), so that the heuristic alone keeps
    # sending ants down the branches in every iteration: only the marks can keep them out
    base = dict(staged=False, turning_operator=None, rho=0.99, q=0.01)
    forever, _ = _dead_ends_and_marks(ModifiedACO(**base), branch_map)
    decaying, _ = _dead_ends_and_marks(ModifiedACO(mark_lifetime=1, **base), branch_map)
    assert all(d >= f for d, f in zip(decaying, forever, strict=True))
    assert mannwhitneyu(forever, decaying, alternative="less").pvalue < 0.01, (forever, decaying)


def test_stuck_rule_marks_self_made_traps_the_dead_end_rule_leaves_alone(open_diagonal):
    """On an open map there is no dead end; "stuck" still marks where ants boxed themselves in."""
    stuck = ModifiedACO(iterations=30, mark_rule="stuck", staged=True)
    safe = ModifiedACO(iterations=30, mark_rule="dead_end", staged=True)
    stuck_marks = [stuck.solve(open_diagonal, Budget(), s).stats["marks_placed"] for s in SEEDS]
    safe_marks = [safe.solve(open_diagonal, Budget(), s).stats["marks_placed"] for s in SEEDS]
    assert set(safe_marks) == {0}
    assert min(stuck_marks) > 0


# -- staged choice ------------------------------------------------------------------------------
@pytest.mark.parametrize(("early_random", "late_greedy"), [(0.7, 0.7), (0.9, 0.3)])
def test_staged_shares_follow_the_schedule(open_diagonal, early_random, late_greedy):
    planner = ModifiedACO(
        iterations=40, stage_bounds=(0.25, 0.75), early_random=early_random,
        late_greedy=late_greedy, stage_draw="move",
    )  # fmt: skip
    totals = np.zeros((3, 3))  # stage x (random, roulette, greedy)
    for seed in range(5):
        result = planner.solve(open_diagonal, Budget(), seed)
        assert result.stats["early_stage_end"] == 10
        assert result.stats["late_stage_start"] == 30
        moves = np.stack([result.trace.extra[k] for k in ("random_moves", "roulette_moves",
                                                           "greedy_moves")], axis=1)  # fmt: skip
        for stage, rows in enumerate((slice(0, 10), slice(10, 30), slice(30, 40))):
            totals[stage] += moves[rows].sum(axis=0)
    early, middle, late = totals
    assert early[2] == 0 and middle[0] == 0 and middle[2] == 0 and late[0] == 0
    # the draws are independent per move: the counts must fit a binomial with the set share
    n_early, n_late = int(early[0] + early[1]), int(late[1] + late[2])
    assert binomtest(int(early[0]), n_early, early_random).pvalue > 1e-3, early
    assert binomtest(int(late[2]), n_late, late_greedy).pvalue > 1e-3, late
    assert abs(early[0] / n_early - early_random) < 0.03
    assert abs(late[2] / n_late - late_greedy) < 0.03


@pytest.mark.parametrize(("spent", "early_end", "late_start"), [(500, 0, 40), (900, 0, 0)])
def test_stages_follow_the_seconds_of_a_time_budget(open_diagonal, spent, early_end, late_start):
    """stage_clock="budget": a stage also ends when its share of the budget's seconds has
    passed. The budget's clock is started `spent` of its 1,000 s ago (as the harness starts it
    before solve), so the early stage's 200 s and (for 900) the late stage's 800 s are already
    past while the 50 iterations take milliseconds: no outcome depends on the machine's speed.
    "iterations" counts iterations alone."""
    stats = {}
    for clock in ("budget", "iterations"):
        budget = Budget(seconds=1000.0, origin=time.perf_counter() - spent)
        planner = ModifiedACO(iterations=50, stage_clock=clock, stage_draw="move")
        stats[clock] = planner.solve(open_diagonal, budget, 0).stats
    assert stats["budget"]["early_stage_end"] == early_end
    assert stats["budget"]["late_stage_start"] == late_start
    assert stats["budget"]["random_moves"] == 0  # no iteration ran in the early stage
    assert stats["iterations"]["early_stage_end"] == 10
    assert stats["iterations"]["late_stage_start"] == 40
    assert stats["iterations"]["random_moves"] > 0


def test_stage_clock_changes_nothing_without_a_time_budget(open_diagonal):
    runs = [
        ModifiedACO(iterations=30, stage_clock=clock).solve(open_diagonal, Budget(), seed)
        for clock in ("budget", "iterations")
        for seed in (0, 1)
    ]
    assert [np.asarray(r.path).tolist() for r in runs[:2]] == [
        np.asarray(r.path).tolist() for r in runs[2:]
    ]
    assert [r.stats for r in runs[:2]] == [r.stats for r in runs[2:]]


def test_unstaged_planner_only_uses_the_roulette(open_diagonal):
    result = ClassicACO(iterations=20).solve(open_diagonal, Budget(), 0)
    assert result.stats["random_moves"] == 0 and result.stats["greedy_moves"] == 0
    assert result.stats["roulette_moves"] > 0
