"""A run with the same parameters and seed gives what it gave before the parameters were declared.

Figures computed on main at commit 6941054 (the hand-written checks and the engine's own mapping
of each parameter to the kernel), on paper-style-20a's default query: the four colonies on seeds
0-4 with their defaults, then settings that reach every field the declarations hand the kernel
(each choice's code, each None's code, the derived keep and turn weights); for the OMPL planners
and A*, settings that go through the declared setters. Length, work (ant steps; OMPL iterations;
A* expansions) and the colony's iteration of its best path (the trace's last iteration else).
"""

from __future__ import annotations

import math

import pytest

from antbench.maps.loading import load
from antbench.maps.metrics import path_length
from antbench.planners import registry
from antbench.planners.api import Budget, Problem

SETTINGS = {
    "defaults": {},
    "marks": {"mark_rule": "stuck", "mark_lifetime": 2, "max_backtrack": 3},
    "moves": {"stage_draw": "move", "pheromone": "symmetric", "turn_cost_in": "best"},
    "costs": {"turn_cost_in": "deposit", "heuristic": "step", "max_steps": 60},
    "evaporation": {"rho_form": "evaporation", "alpha": 2.0, "beta": 3.0, "q": 100.0, "tau0": 0.5},
    "iteration-best": {"deposit": "iteration_best", "global_best_every": 3},
    "acs-rules": {
        "evaporation_on": "deposited",
        "deposit": "global_best",
        "q0": 0.5,
        "local_update": 0.2,
        "tau0_rule": "nearest_neighbour",
    },
    "bounds": {"p_best": 0.2, "reinit_after": 10},
    "stages": {
        "staged": True,
        "stage_bounds": (0.1, 0.5),
        "early_random": 0.3,
        "late_greedy": 0.9,
        "ants": 10,
        "iterations": 60,
    },
    "rrtstar": {
        "goal_bias": 0.2,
        "k_nearest": False,
        "rewire_factor": 1.5,
        "delay_collision_checking": False,
    },
    "bitstar": {"samples_per_batch": 50, "pruning": False, "k_nearest": False},
    "rrtconnect": {"range": 3.0},
    "astar": {"weight": 1.5},
}

# (planner, settings, seed, path length, ant steps, iteration of the best path, counted from 1)
COLONY_RUNS = [
    ("aco-classic", "defaults", 0, 35.899494937, 186638, 3),
    ("aco-classic", "defaults", 1, 39.556349186, 196524, 3),
    ("aco-classic", "defaults", 2, 34.727922061, 171761, 4),
    ("aco-classic", "defaults", 3, 36.970562748, 186501, 8),
    ("aco-classic", "defaults", 4, 34.485281374, 180561, 5),
    ("aco-modified", "defaults", 0, 33.313708499, 355710, 44),
    ("aco-modified", "defaults", 1, 33.313708499, 362497, 7),
    ("aco-modified", "defaults", 2, 33.313708499, 338330, 5),
    ("aco-modified", "defaults", 3, 33.313708499, 353342, 34),
    ("aco-modified", "defaults", 4, 33.313708499, 331033, 23),
    ("aco-mmas", "defaults", 0, 32.727922061, 208474, 150),
    ("aco-mmas", "defaults", 1, 32.727922061, 210345, 134),
    ("aco-mmas", "defaults", 2, 33.313708499, 212803, 127),
    ("aco-mmas", "defaults", 3, 33.313708499, 212116, 156),
    ("aco-mmas", "defaults", 4, 33.313708499, 212250, 116),
    ("aco-acs", "defaults", 0, 32.727922061, 149349, 3),
    ("aco-acs", "defaults", 1, 32.727922061, 149443, 14),
    ("aco-acs", "defaults", 2, 32.727922061, 149371, 6),
    ("aco-acs", "defaults", 3, 32.727922061, 150018, 25),
    ("aco-acs", "defaults", 4, 32.727922061, 149565, 2),
    ("aco-modified", "marks", 0, 35.899494937, 188552, 43),
    ("aco-modified", "marks", 1, 34.142135624, 267634, 18),
    ("aco-modified", "moves", 0, 33.313708499, 414260, 43),
    ("aco-modified", "moves", 1, 32.727922061, 412030, 42),
    ("aco-modified", "costs", 0, 36.828427125, 214183, 2),
    ("aco-modified", "costs", 1, 45.414213562, 235644, 2),
    ("aco-classic", "evaporation", 0, 47.213203436, 241364, 3),
    ("aco-classic", "evaporation", 1, 44.142135624, 224873, 2),
    ("aco-classic", "iteration-best", 0, 48.142135624, 220107, 3),
    ("aco-classic", "iteration-best", 1, 49.556349186, 225228, 4),
    ("aco-classic", "acs-rules", 0, 34.727922061, 156285, 20),
    ("aco-classic", "acs-rules", 1, 33.899494937, 155419, 1),
    ("aco-mmas", "bounds", 0, 35.313708499, 220955, 34),
    ("aco-mmas", "bounds", 1, 37.313708499, 219627, 23),
    ("aco-modified", "stages", 0, 34.485281374, 27341, 4),
    ("aco-modified", "stages", 1, 33.313708499, 26953, 1),
]

# (planner, settings, seed, path length, iterations or expansions, last trace iteration)
OTHER_RUNS = [
    ("rrtstar", "rrtstar", 0, 29.217896353, 2000, 2000),
    ("rrtstar", "rrtstar", 1, 29.271378827, 2000, 2000),
    ("bitstar", "bitstar", 0, 30.152213296, 2000, 2000),
    ("bitstar", "bitstar", 1, 30.393680488, 2000, 2000),
    ("rrtconnect", "rrtconnect", 0, 39.482876692, 252, 252),
    ("rrtconnect", "rrtconnect", 1, 39.180775668, 90, 90),
    ("astar", "astar", 0, 33.899494937, 39, 39),
    ("astar", "astar", 1, 33.899494937, 39, 39),
]


@pytest.fixture(scope="module")
def problem() -> Problem:
    loaded = load("paper-style-20a")
    return Problem(loaded.map, loaded.default_start, loaded.default_goal, name="paper-style-20a")


@pytest.mark.parametrize(("name", "settings", "seed", "length", "steps", "best_at"), COLONY_RUNS)
def test_colony_runs_are_unchanged(problem, name, settings, seed, length, steps, best_at):
    result = registry.make(name, **SETTINGS[settings]).solve(problem, Budget(), seed)
    assert result.solved
    assert math.isclose(path_length(result.path), length, abs_tol=1e-9)
    assert (result.stats["ant_steps"], result.stats["iteration_of_best"]) == (steps, best_at)


@pytest.mark.parametrize(("name", "settings", "seed", "length", "work", "last"), OTHER_RUNS)
def test_ompl_and_astar_runs_are_unchanged(problem, name, settings, seed, length, work, last):
    if name != "astar":
        pytest.importorskip("ompl")
    result = registry.make(name, **SETTINGS[settings]).solve(problem, Budget(iterations=2000), seed)
    assert result.solved
    assert math.isclose(path_length(result.path), length, abs_tol=1e-6)
    done = result.stats.get("iterations", result.stats.get("expansions"))
    assert (done, int(result.trace.iteration[-1])) == (work, last)


def test_the_pinned_ompl_settings_reach_ompl(problem):
    """The settings above change the run: their setters are called (else the pin proves little)."""
    pytest.importorskip("ompl")
    for name, _, seed, length, _, _ in OTHER_RUNS:
        if name != "astar":
            default = registry.make(name).solve(problem, Budget(iterations=2000), seed)
            assert not math.isclose(path_length(default.path), length, abs_tol=1e-6), (name, seed)
