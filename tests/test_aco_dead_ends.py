"""Dead-end handling is an option of every colony (die, each reading of stepping back, marks), and
on maps none of issue 21's mechanisms were tuned on (studies/aco_heldout.py's, generator seeds
301-305) every colony that steps back reaches the goal; ACS and MAX-MIN stepping back solve the
one-cell combs and bug traps; the modified colony's default marks fire on them. Distributions
over seeds, never one run (docs/aco.md, "Held-out checks")."""

from __future__ import annotations

import pytest

from antbench.maps.metrics import measure
from antbench.planners import registry
from antbench.planners.api import Budget
from studies.aco_heldout import problem

COLONIES = ("aco-classic", "aco-acs", "aco-mmas", "aco-modified")
SEEDS = range(5)
HANDLINGS = {
    "die": {"dead_end": "die", "mark_dead_ends": False},
    "unlimited": {"dead_end": "backtrack", "mark_dead_ends": False},
    "bounded": {"dead_end": "backtrack", "max_backtrack": 25, "mark_dead_ends": False},
    "literal": {"dead_end": "backtrack", "mark_dead_ends": True, "mark_rule": "stuck"},
    "pocket": {"dead_end": "backtrack", "mark_dead_ends": True, "mark_rule": "pocket"},
    "die, pocket marks": {"dead_end": "die", "mark_dead_ends": True, "mark_rule": "pocket"},
}


def _runs(name: str, settings: dict, map_name: str):
    prob, optimum = problem(map_name)
    planner = registry.make(name, **settings)
    for seed in SEEDS:
        result = planner.solve(prob, Budget(), seed)
        valid = (
            result.solved
            and measure(
                prob.map, result.path, prob.start, prob.goal, grid_moves=True, optimal_cost=optimum
            ).valid
        )
        assert valid or not result.solved  # a returned path is always a legal one
        yield result, valid


@pytest.mark.parametrize("handling", sorted(HANDLINGS))
@pytest.mark.parametrize("name", COLONIES)
def test_every_colony_takes_every_dead_end_handling(name, handling):
    settings = HANDLINGS[handling]
    runs = list(_runs(name, settings, "comb20-s301"))
    stats = [r.stats for r, _ in runs]
    walks = 25 * 200
    if settings["dead_end"] == "die":
        assert all(s["backtracks"] == 0 for s in stats)
    else:
        assert all(s["backtracks"] > 0 for s in stats)  # one-cell teeth: every colony backs out
    if settings.get("max_backtrack") is None and settings["dead_end"] == "backtrack":
        assert all(s["ants_died"] == 0 for s in stats)  # unlimited: no ant dies
        assert all(valid for _, valid in runs)
    if "max_backtrack" in settings:
        assert all(s["backtracks"] <= 25 * walks for s in stats)
    marks = [s["marks_placed"] for s in stats]
    assert all(m > 0 for m in marks) if settings["mark_dead_ends"] else not any(marks)


# the held-out one-cell combs and bug traps (one-cell mouth)
TRAPS = ("comb30-s302", "comb50x2-s303", "bug30-m1-s301", "bug50-m1-s304")


@pytest.mark.parametrize("map_name", TRAPS)
@pytest.mark.parametrize("name", ["aco-acs", "aco-mmas"])
def test_acs_and_mmas_stepping_back_solve_one_cell_combs_and_bug_traps(name, map_name):
    solved = sum(valid for _, valid in _runs(name, {"dead_end": "backtrack"}, map_name))
    assert solved >= 4, f"{name} stepping back: {solved}/5 on {map_name}"


@pytest.mark.parametrize("map_name", TRAPS)
def test_the_default_modified_colony_marks_the_traps(map_name):
    runs = list(_runs("aco-modified", {}, map_name))
    assert all(valid for _, valid in runs)
    assert sum(r.stats["marks_placed"] > 0 for r, _ in runs) >= 4


# a map of each held-out kind (the 50x50 random maps are in the study: seconds per colony)
EVERY_KIND = ("comb30-s302", "bug30-m1-s301", "u30-s303", "spiral30-s304", "rand30-d25-s305")


@pytest.mark.parametrize("map_name", EVERY_KIND)
@pytest.mark.parametrize("name", COLONIES)
def test_every_colony_stepping_back_solves_every_held_out_map(name, map_name):
    runs = list(_runs(name, {"dead_end": "backtrack"}, map_name))
    assert all(valid for _, valid in runs), [r.message for r, v in runs if not v]
