"""The ACO planners as planners: contract, motion models, budgets, traces, determinism."""

from __future__ import annotations

import dataclasses
import math
import pickle

import numpy as np
import pytest

from antbench.maps.grid import GridMap, MotionModel
from antbench.maps.metrics import heading_changes, path_length, weighted_turn_cost
from antbench.maps.validation import invalid_reason
from antbench.planners.aco import AntColonySystem, ClassicACO, MaxMinACO, ModifiedACO
from antbench.planners.aco.configs import ColonyPlanner
from antbench.planners.aco.engine import RESOLUTIONS
from antbench.planners.api import Budget, Problem, Status
from antbench.planners.errors import InvalidParameterError

PLANNERS = [ClassicACO(), ModifiedACO(), MaxMinACO(), AntColonySystem()]
MOTIONS = [
    MotionModel(4),
    MotionModel(8, corner_cutting=False),
    MotionModel(8, corner_cutting=True),
]


def _ids(value):
    if isinstance(value, ColonyPlanner):
        return value.name
    if isinstance(value, MotionModel):
        return value.describe().replace(" ", "-").replace(",", "")
    return None


def diagonal_wall(motion: MotionModel) -> GridMap:
    """12x12 with a line of corner-touching blocked cells: only corner cutting may slip through."""
    blocked = np.zeros((12, 12), dtype=bool)
    for i in range(9):
        blocked[i, 10 - i] = True
    return GridMap(blocked, name="diagonal-wall", motion=motion)


@pytest.mark.parametrize("motion", MOTIONS, ids=_ids)
@pytest.mark.parametrize("planner", PLANNERS, ids=_ids)
def test_paths_are_legal_moves_of_the_maps_motion_model(planner, motion):
    grid = diagonal_wall(motion)
    problem = Problem(grid, (0, 0), (11, 11))
    for seed in range(3):
        result = planner.solve(problem, Budget(iterations=40), seed)
        assert result.status is Status.SOLVED, result.message
        assert invalid_reason(grid, result.path, (0, 0), (11, 11), grid_moves=True) is None


def test_corner_cutting_is_used_only_when_the_map_allows_it():
    start, goal = (0, 0), (0, 11)  # across the diagonal wall, the short way needs a cut
    cut = Problem(diagonal_wall(MotionModel(8, corner_cutting=True)), start, goal)
    strict = Problem(diagonal_wall(MotionModel(8, corner_cutting=False)), start, goal)
    planner = ClassicACO(iterations=60)
    cut_lengths = [path_length(planner.solve(cut, Budget(), s).path) for s in range(5)]
    strict_lengths = [path_length(planner.solve(strict, Budget(), s).path) for s in range(5)]
    assert max(cut_lengths) < min(strict_lengths)


@pytest.mark.parametrize("planner", PLANNERS, ids=_ids)
def test_same_seed_same_path_trace_and_stats(planner):
    grid = diagonal_wall(MotionModel(8))
    problem = Problem(grid, (0, 0), (11, 11))
    runs = [planner.solve(problem, Budget(iterations=30), 7) for _ in range(2)]
    # a run in between with another seed must not leak into the next one
    planner.solve(problem, Budget(iterations=30), 8)
    runs.append(planner.solve(problem, Budget(iterations=30), 7))
    for other in runs[1:]:
        np.testing.assert_array_equal(runs[0].path, other.path)
        assert runs[0].trace == other.trace
        assert dict(runs[0].stats) == dict(other.stats)
    different = {planner.solve(problem, Budget(iterations=30), s).path.tobytes() for s in range(6)}
    assert len(different) > 1, "six seeds gave one path: the seed is not used"


def test_same_seed_in_a_pickled_copy():
    planner = ModifiedACO(ants=10)
    problem = Problem(diagonal_wall(MotionModel(8)), (0, 0), (11, 11))
    copy = pickle.loads(pickle.dumps(planner))
    a, b = (
        planner.solve(problem, Budget(iterations=10), 1),
        copy.solve(problem, Budget(iterations=10), 1),
    )
    np.testing.assert_array_equal(a.path, b.path)
    assert a.trace == b.trace


@pytest.mark.parametrize("planner", PLANNERS, ids=_ids)
def test_unreachable_goal_ends_exhausted(planner):
    blocked = np.zeros((10, 10), dtype=bool)
    blocked[4:7, 4:7] = True
    blocked[5, 5] = False
    problem = Problem(GridMap(blocked, name="walled"), (0, 0), (5, 5))
    result = planner.solve(problem, Budget(iterations=50), 0)
    assert result.status is Status.EXHAUSTED
    assert len(result.path) == 0
    assert result.stats["iterations_run"] == 50
    assert result.stats["dead_ends"] >= 50 * planner.ants
    assert np.all(np.isinf(result.trace.best_cost))
    assert np.all(result.trace.extra["goal_share"] == 0)


@pytest.mark.parametrize("planner", PLANNERS, ids=_ids)
def test_iteration_budget_caps_the_planners_own_count(planner):
    problem = Problem(diagonal_wall(MotionModel(8)), (0, 0), (11, 11))
    result = planner.solve(problem, Budget(iterations=7), 0)
    assert result.stats["iterations_run"] == 7
    np.testing.assert_array_equal(result.trace.iteration, np.arange(1, 8))
    # without a budget the planner's own NCmax applies
    short = dataclasses.replace(planner, iterations=4)
    assert short.solve(problem, Budget(iterations=100), 0).stats["iterations_run"] == 4


@pytest.mark.parametrize("planner", PLANNERS, ids=_ids)
def test_trace_series_agree_with_the_path_and_each_other(planner):
    grid = diagonal_wall(MotionModel(8))
    problem = Problem(grid, (0, 0), (11, 11))
    result = planner.solve(problem, Budget(iterations=40), 3)
    trace, extra = result.trace, result.trace.extra
    assert set(extra) >= {
        "iteration_best", "mean_ant_cost", "goal_share", "dead_ends", "ants_died", "backtracks",
        "marks_placed", "stagnation", "best_length",
    }  # fmt: skip
    assert np.all(np.diff(trace.best_cost) <= 0)
    assert trace.best_cost[-1] == pytest.approx(np.nanmin(extra["iteration_best"]))
    reached = extra["goal_share"] > 0
    # the mean is reported to its declared resolution (engine.RESOLUTIONS): half a step of it
    half_step = 0.5 * 10.0 ** -RESOLUTIONS["mean_ant_cost"] + 1e-9
    assert np.all(extra["iteration_best"][reached] <= extra["mean_ant_cost"][reached] + half_step)
    assert np.all((extra["goal_share"] >= 0) & (extra["goal_share"] <= 1))
    assert np.all(np.diff(extra["marks_placed"]) >= 0)
    assert extra["ants_died"].sum() == result.stats["ants_died"]
    assert np.all(extra["ants_died"] <= extra["dead_ends"])
    stagnation = extra["stagnation"][np.isfinite(extra["stagnation"])]
    assert np.all((stagnation >= 0) & (stagnation <= 1 + 1e-12))
    assert extra["backtracks"].sum() == result.stats["backtracks"]
    assert extra["dead_ends"].sum() == result.stats["dead_ends"]
    # counted from 1, as the trace's iterations are: the iteration whose row first holds the best
    assert result.stats["iteration_of_best"] == int(
        trace.iteration[np.argmax(trace.best_cost == trace.best_cost[-1])]
    )
    # the planner's cost of its path, recomputed from the path by the harness's own metrics
    length = path_length(result.path)
    turns = weighted_turn_cost(heading_changes(result.path))
    assert extra["best_length"][-1] == pytest.approx(length)
    assert trace.best_cost[-1] == pytest.approx(length + planner.turn_weight * turns)


def test_stagnation_falls_as_the_colony_converges():
    problem = Problem(diagonal_wall(MotionModel(8)), (0, 0), (11, 11))
    falls = []
    for seed in range(5):
        stagnation = (
            ClassicACO(iterations=60).solve(problem, Budget(), seed).trace.extra["stagnation"]
        )
        falls.append(np.nanmean(stagnation[-10:]) < np.nanmean(stagnation[:10]))
    assert all(falls)


@pytest.mark.parametrize("planner", PLANNERS, ids=_ids)
def test_ant_steps_count_every_move_and_step_back(planner):
    """One ant, one iteration: its steps are its path's moves plus two per step back (the move
    into the popped cell and the step back out of it)."""
    blocked = np.zeros((12, 12), dtype=bool)
    blocked[3:9, 6] = True
    problem = Problem(GridMap(blocked, name="short-wall"), (0, 0), (11, 11))
    # stage_bounds (1, 1): the whole run is the random early stage (used by the modified planner)
    one_ant = dataclasses.replace(planner, ants=1, iterations=1, stage_bounds=(1.0, 1.0))
    solved = backtracks = 0
    for seed in range(20):
        result = one_ant.solve(problem, Budget(), seed)
        backtracks += result.stats["backtracks"]
        if result.solved:
            solved += 1
            moves = len(result.path) - 1
            assert result.stats["ant_steps"] == moves + 2 * result.stats["backtracks"]
    assert solved >= 10
    assert (backtracks > 0) == (planner.dead_end == "backtrack")


@pytest.mark.parametrize("planner", PLANNERS, ids=_ids)
def test_start_equal_goal(planner):
    problem = Problem(diagonal_wall(MotionModel(8)), (3, 3), (3, 3))
    result = planner.solve(problem, Budget(iterations=5), 0)
    assert result.solved
    np.testing.assert_array_equal(result.path, [[3.0, 3.0]])


def test_step_heuristic_runs_and_is_the_papers_literal_eta(monkeypatch):
    """heuristic="step" is the paper's eta = 1/d_ij: each legal move weighs (1/its length)^beta
    (1 orthogonal, 2^(-beta/2) diagonal), wherever the goal is, 0 where illegal; and the colony
    uses exactly those weights (issue 25, case 17: the test never checked the formula)."""
    from antbench.maps.grid import step_cost
    from antbench.planners.aco import setup_cache, tables

    grid = diagonal_wall(MotionModel(8))
    for beta in (6.0, 2.5):
        weights = tables.heuristic_weight(grid, (11, 11), "step", beta)
        per_move = weights.reshape(grid.height, grid.width, len(grid.motion.offsets))
        legal = np.moveaxis(grid.move_mask, 0, -1)
        expected = np.array([step_cost(dr, dc) ** -beta for dr, dc in grid.motion.offsets])
        np.testing.assert_array_equal(per_move, np.where(legal, expected, 0.0))
        assert expected[4] == pytest.approx(2 ** (-beta / 2))  # the first diagonal move
        moved = tables.heuristic_weight(grid, (0, 11), "step", beta)
        np.testing.assert_array_equal(moved, weights)  # the goal does not enter eta_ij
    asked = []
    real = setup_cache.heuristic_weight

    def recording(grid, goal, kind, beta, *goal_distance):
        asked.append((kind, beta))
        return real(grid, goal, kind, beta, *goal_distance)

    monkeypatch.setattr(setup_cache, "heuristic_weight", recording)
    problem = Problem(grid, (0, 0), (11, 11))
    result = ClassicACO(heuristic="step", iterations=20).solve(problem, Budget(), 0)
    assert result.status in (Status.SOLVED, Status.EXHAUSTED)
    assert result.stats["iterations_run"] == 20
    assert asked and set(asked) == {("step", 6.0)}


# the medians over 20 seeds, measured 2026-12-24: aco-classic 0.10 and 0.23, aco-modified 0.018
# and 0.047; with beta = 0 (the heuristic ignored) 1.16 and 1.11, 0.15 and 0.24
GAP_BOUNDS = {
    "paper-style-20a": {"aco-classic": 0.45, "aco-modified": 0.08},
    "trap-20": {"aco-classic": 0.6, "aco-modified": 0.15},
}


@pytest.mark.parametrize("preset", sorted(GAP_BOUNDS))
@pytest.mark.parametrize("planner", ["aco-classic", "aco-modified"])
def test_the_colonies_come_near_the_optimum_on_small_maps(preset, planner):
    """Over 20 seeds of the default colony (25 ants x 200 iterations) every run solves and the
    median gap to the exact grid optimum stays below a bound that a colony ignoring its
    heuristic (beta) misses by far (issue 25, case 17: ignoring beta entirely failed only a
    `solved >= 10` check, by accident). Ignoring the pheromone (alpha = 0) stays within these
    bounds on maps this small (medians 0.14 and 0.34 for the classic colony): the bound is the
    heuristic's, not the pheromone's."""
    from antbench.maps import presets
    from antbench.maps.shortest import optimal_cost
    from antbench.planners import registry

    loaded = presets.load(preset)
    start, goal = loaded.default_start, loaded.default_goal
    optimum = optimal_cost(loaded.map, start, goal)
    problem = Problem(loaded.map, start, goal, optimal_cost=optimum)
    colony = registry.make(planner)
    gaps = []
    for seed in range(20):
        result = colony.solve(problem, Budget(), seed)
        assert result.solved and invalid_reason(loaded.map, result.path, start, goal,
                                                grid_moves=True) is None  # fmt: skip
        gaps.append(path_length(result.path) / optimum - 1)
    assert min(gaps) >= -1e-9  # never shorter than the optimum
    assert float(np.median(gaps)) <= GAP_BOUNDS[preset][planner], sorted(gaps)


def test_max_steps_cuts_walks():
    problem = Problem(diagonal_wall(MotionModel(8)), (0, 0), (11, 11))
    result = ClassicACO(max_steps=3, iterations=5).solve(problem, Budget(), 0)
    assert result.status is Status.EXHAUSTED  # the goal is 11 moves away
    assert result.stats["walks_cut"] == 5 * 25
    assert result.stats["ant_steps"] <= 5 * 25 * 3


def test_classic_and_modified_differ_only_in_defaults():
    classic, modified = dataclasses.asdict(ClassicACO()), dataclasses.asdict(ModifiedACO())
    assert classic.keys() == modified.keys()
    differ = {k for k in classic if classic[k] != modified[k]}
    assert differ == {
        "turning_operator", "dead_end", "mark_dead_ends", "mark_rule", "staged", "stage_draw",
        "turn_weight", "turn_cost_in",
    }  # fmt: skip
    assert (ClassicACO.name, ModifiedACO.name) == ("aco-classic", "aco-modified")
    assert type(ModifiedACO(**classic).solve) is type(ClassicACO().solve)


def test_the_papers_defaults():
    p = ClassicACO()
    assert (p.ants, p.iterations, p.alpha, p.beta, p.rho, p.q) == (25, 200, 1.0, 6.0, 0.2, 800.0)
    assert p.rho_form == "residue"
    assert ModifiedACO().turning_operator == (1.0, 0.9, 0.7, 0.5, 0.1)
    # the end stage's "most of the artificial ants" read as a draw per ant (docs/aco.md)
    assert ModifiedACO().stage_draw == "ant"


def test_the_standard_variants_papers_parameters():
    mmas, acs = MaxMinACO(), AntColonySystem()
    # MAX-MIN adapted to 200 iterations: rho by the N/8 rule, the branching reset, the schedule
    assert (mmas.rho, mmas.rho_form, mmas.p_best, mmas.deposit) == (
        0.1, "evaporation", 0.05, "iteration_best",
    )  # fmt: skip
    assert mmas.pheromone_bounds == "mmas" and mmas.reinit_after == 10
    assert (mmas.reinit_branching, mmas.global_best_schedule) == (1.05, "stutzle")
    assert mmas.global_best_every is None and mmas.trail_smoothing == 1.0
    assert (acs.q0, acs.local_update, acs.rho, acs.deposit) == (0.9, 0.1, 0.1, "global_best")
    assert acs.evaporation_on == "deposited" and acs.tau0_rule == "nearest_neighbour"
    # the shared budget, heuristic and motion handling: only the pheromone rules differ
    for variant in (mmas, acs):
        assert (variant.ants, variant.iterations, variant.beta, variant.heuristic) == (
            25, 200, 6.0, "goal",
        )  # fmt: skip


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("ants", 0), ("ants", 2.5), ("iterations", True), ("alpha", -1.0), ("beta", math.nan),
        ("rho", 1.0), ("rho", 0.0), ("rho_form", "decay"), ("q", 0.0), ("tau0", -1.0),
        ("heuristic", "manhattan"), ("turning_operator", (1.0, 0.9)),
        ("turning_operator", (1.0, 0.9, 0.7, 0.5, 0.0)), ("dead_end", "retry"),
        ("mark_dead_ends", 1), ("mark_rule", "always"), ("mark_lifetime", 0),
        ("max_backtrack", -2), ("stage_bounds", (0.8, 0.2)), ("early_random", 1.5),
        ("late_greedy", -0.1), ("turn_weight", -1.0), ("max_steps", 0), ("staged", "yes"),
        ("stage_draw", "walk"), ("pheromone", "both"), ("turn_cost_in", "neither"),
        ("deposit", "best"), ("evaporation_on", "none"), ("pheromone_bounds", "acs"),
        ("p_best", 1.0), ("q0", 1.0), ("q0", -0.1), ("local_update", 1.0), ("tau0_rule", "nn"),
        ("global_best_every", 0), ("global_best_every", 5), ("reinit_after", 10),
    ],
)  # fmt: skip
def test_bad_parameters_name_the_field(field, value):
    with pytest.raises(InvalidParameterError, match=field):
        ModifiedACO(**{field: value})


def test_bounds_need_evaporation_on_every_edge():
    with pytest.raises(InvalidParameterError, match="pheromone_bounds"):
        MaxMinACO(evaporation_on="deposited")


def test_sequences_from_config_files_become_tuples():
    planner = ModifiedACO(turning_operator=[1, 0.8, 0.6, 0.4, 0.2], stage_bounds=[0.1, 0.9])
    assert planner.turning_operator == (1.0, 0.8, 0.6, 0.4, 0.2)
    assert planner.stage_bounds == (0.1, 0.9)
    hash(planner)


def test_entry_points_resolve_to_these_classes():
    from antbench.planners import registry

    assert registry.load("aco-classic") is ClassicACO
    assert registry.load("aco-modified") is ModifiedACO
