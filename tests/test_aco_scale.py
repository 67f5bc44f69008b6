"""The colonies at scale (issue 23): the scaled budget rule, and two colonies that solve a
512x512 random map at it.

On a generated 512x512 random map (density 0.2, generator seed 1: the `scale` suite's), ACS
stepping back and the modified colony at `budget_rule="scaled"` reach the goal in at least 4 of
5 seeds. Both step back, so a walk reaches a reachable goal unless the rule's step cap (64 x 511
moves) ends it first: what the test checks is that the cap leaves them their paths. It runs the
first 2 of the rule's 5,110 iterations (an iteration budget: the same paths on any machine;
about 10 s on a loaded 2-core machine), where success is decided; the gaps at the suite's equal
time budget are the scale figure's (docs/aco.md, "Scale").
"""

from __future__ import annotations

import numpy as np
import pytest

from antbench.maps.generators import generate
from antbench.maps.metrics import path_length
from antbench.maps.shortest import optimal_cost
from antbench.planners.aco import scaling
from antbench.planners.api import Budget, Problem
from antbench.planners.registry import make

SEEDS = range(5)


@pytest.fixture(scope="module")
def random512() -> tuple[Problem, float]:
    loaded = generate("random", height=512, width=512, seed=1, density=0.2)
    problem = Problem(loaded.map, loaded.default_start, loaded.default_goal, name="random-512")
    return problem, optimal_cost(loaded.map, problem.start, problem.goal)


@pytest.mark.parametrize(
    ("name", "params"),
    [("aco-acs", {"dead_end": "backtrack"}), ("aco-modified", {})],
    ids=["aco-acs stepping back", "aco-modified"],
)
def test_solves_random_512_at_the_scaled_rule_in_4_of_5_seeds(random512, name, params):
    problem, optimum = random512
    planner = make(name, budget_rule="scaled", **params)
    results = [planner.solve(problem, Budget(iterations=2), seed) for seed in SEEDS]
    solved = [r for r in results if r.solved]
    assert len(solved) >= 4, [r.message for r in results]
    gaps = [path_length(r.path) / optimum - 1 for r in solved]
    assert all(g >= -1e-9 for g in gaps)  # no path shorter than the grid optimum
    assert np.isfinite(np.median(gaps))


def test_the_rule_keeps_the_paper_budget_on_20x20_and_scales_with_the_route():
    assert scaling.route_moves((0, 0), (19, 19), 8) == 19
    assert scaling.iterations(200, 19) == 200  # the 20x20 presets keep the paper's 200
    assert scaling.iterations(200, 511) == 5110
    assert scaling.route_moves((0, 0), (19, 19), 4) == 38
    assert scaling.max_steps(511) == 64 * 511
    assert scaling.time_budget(300) == scaling.MIN_SECONDS
    assert scaling.time_budget(209_716) == 5.0  # 512x512 at density 0.2: the scale suite's


def test_scaled_rule_changes_nothing_on_the_20x20_presets():
    """On paper-style-20a the scaled rule gives the paper's budget: the same run, step for step
    (its walk cap, 64 x 19 moves, is above anything a walk there takes)."""
    from antbench.maps.presets import load

    loaded = load("paper-style-20a")
    problem = Problem(loaded.map, loaded.default_start, loaded.default_goal)
    for name in ("aco-classic", "aco-modified"):
        plain = make(name).solve(problem, Budget(), 3)
        scaled = make(name, budget_rule="scaled").solve(problem, Budget(), 3)
        assert scaled.stats == plain.stats
        np.testing.assert_array_equal(scaled.path, plain.path)


def test_an_explicit_max_steps_wins_over_the_rule(random512):
    problem, _optimum = random512
    planner = make("aco-modified", budget_rule="scaled", max_steps=50)
    result = planner.solve(problem, Budget(iterations=1), 0)
    assert result.stats["ant_steps"] <= 50 * planner.ants
    assert result.stats["walks_cut"] == planner.ants
