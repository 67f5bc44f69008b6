"""The lambda-branching factor of every colony, and MAX-MIN adapted to a 200-iteration run
(docs/aco.md, "The lambda-branching factor" and "aco-mmas")."""

from __future__ import annotations

import math
import statistics

import numpy as np
import pytest

from antbench.maps.grid import GridMap, MotionModel
from antbench.maps.loading import load
from antbench.maps.metrics import path_length
from antbench.maps.shortest import optimal_cost
from antbench.planners import registry
from antbench.planners.api import Budget, Problem

COLONIES = ("aco-classic", "aco-acs", "aco-mmas", "aco-modified")


@pytest.fixture(scope="module")
def paper20a() -> Problem:
    loaded = load("paper-style-20a")
    return Problem(loaded.map, loaded.default_start, loaded.default_goal)


def _corridor() -> Problem:
    """One route: a 1-wide corridor with a bend (every cell has at most two legal moves)."""
    blocked = np.ones((8, 12), dtype=bool)
    blocked[1, 1:11] = False
    blocked[1:7, 10] = False
    return Problem(GridMap(blocked, motion=MotionModel(8, corner_cutting=False)), (1, 1), (6, 10))


@pytest.mark.parametrize("name", COLONIES)
def test_branching_is_between_one_and_the_legal_moves_from_the_first_path_on(name, paper20a):
    for seed in range(3):
        result = registry.make(name).solve(paper20a, Budget(iterations=40), seed)
        branching = result.trace.extra["branching"]
        first = int(np.argmax(np.isfinite(result.trace.best_cost)))
        assert np.all(np.isnan(branching[:first]))  # no path yet: no value
        assert np.all((branching[first:] >= 1.0) & (branching[first:] <= 8.0))
        assert result.stats["branching_min"] == np.min(branching[first:])
        assert result.stats["branching_final"] == branching[-1]


@pytest.mark.parametrize("name", ["aco-classic", "aco-acs", "aco-modified"])
def test_one_route_is_one_branch_at_every_cell(name):
    result = registry.make(name).solve(_corridor(), Budget(iterations=30), 0)
    assert result.stats["branching_final"] == 1.0


def test_max_min_resets_once_converged_and_never_without_a_reset_rule():
    corridor = _corridor()
    converged = registry.make("aco-mmas").solve(corridor, Budget(iterations=60), 0)
    # on one route the trails converge (branching 1), no better path can come: it resets
    assert converged.stats["branching_min"] == 1.0
    assert converged.stats["reinitialisations"] >= 1
    never = registry.make("aco-mmas", reinit_after=None, reinit_branching=None)
    assert never.solve(corridor, Budget(iterations=60), 0).stats["reinitialisations"] == 0


def test_max_min_converges_on_paper_style_20a_and_is_no_worse_than_ant_system(paper20a):
    """Issue 21's done-when: branching_min <= 1.5 in at least 4 of 5 seeds; median gap no worse
    than aco-classic's (5 seeds each)."""
    optimum = optimal_cost(paper20a.map, paper20a.start, paper20a.goal)
    gaps = {}
    for name in ("aco-mmas", "aco-classic"):
        runs = [registry.make(name).solve(paper20a, Budget(), seed) for seed in range(5)]
        assert all(r.solved for r in runs)
        gaps[name] = statistics.median(path_length(r.path) / optimum - 1 for r in runs)
        if name == "aco-mmas":
            assert sum(r.stats["branching_min"] <= 1.5 for r in runs) >= 4
    assert gaps["aco-mmas"] <= gaps["aco-classic"], gaps


def test_the_schedule_and_the_branching_reset_need_their_settings():
    from antbench.planners.errors import InvalidParameterError

    with pytest.raises(InvalidParameterError, match="global_best_schedule"):
        registry.make("aco-mmas", global_best_every=5)
    with pytest.raises(InvalidParameterError, match="reinit_branching"):
        registry.make("aco-classic", reinit_branching=1.05)
    with pytest.raises(InvalidParameterError, match="trail_smoothing"):
        registry.make("aco-acs", trail_smoothing=0.5)
    with pytest.raises(InvalidParameterError, match="reinit_branching"):
        registry.make("aco-mmas", reinit_after=None)
    assert math.isclose(registry.make("aco-mmas", trail_smoothing=0.5).trail_smoothing, 0.5)
