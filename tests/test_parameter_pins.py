"""A run with the same parameters and seed gives what it gave before the parameters were declared.

Figures computed on main at commit 6941054 (the hand-written checks and the engine's own mapping
of each parameter to the kernel) and again at 47c2ba8 (the digests), on paper-style-20a's default
query: the four colonies on seeds 0-4 with their defaults, then settings that reach every field
the declarations hand the kernel (each choice's code, each None's code, the derived keep and turn
weights); for the OMPL planners and A*, settings that go through the declared setters. Length,
work (ant steps; OMPL iterations; A* expansions) and the colony's iteration of its best path (the
trace's last iteration else).
"""

from __future__ import annotations

import hashlib
import json
import math

import numpy as np
import pytest

from antbench.maps.loading import load
from antbench.maps.metrics import path_length
from antbench.planners import registry
from antbench.planners.aco.counters import COUNTERS
from antbench.planners.api import Budget, Problem

SETTINGS = {
    "defaults": {},
    # aco-modified before issue 21 (its defaults then), and the settings below on top of them
    "modified-i20": {"mark_rule": "dead_end", "turn_cost_in": "both"},
    "marks": {"mark_rule": "stuck", "mark_lifetime": 2, "max_backtrack": 3, "turn_cost_in": "both"},
    "moves": {
        "stage_draw": "move",
        "pheromone": "symmetric",
        "turn_cost_in": "best",
        "mark_rule": "dead_end",
    },
    "costs": {
        "turn_cost_in": "deposit",
        "heuristic": "step",
        "max_steps": 60,
        "mark_rule": "dead_end",
    },
    "evaporation": {"rho_form": "evaporation", "alpha": 2.0, "beta": 3.0, "q": 100.0, "tau0": 0.5},
    "iteration-best": {"deposit": "iteration_best", "global_best_every": 3},
    "acs-rules": {
        "evaporation_on": "deposited",
        "deposit": "global_best",
        "q0": 0.5,
        "local_update": 0.2,
        "tau0_rule": "nearest_neighbour",
    },
    # aco-mmas before issue 21 (its defaults then), and other bounds on top of them
    "mmas-i20": {
        "rho": 0.02,
        "global_best_schedule": "fixed",
        "global_best_every": 5,
        "reinit_after": 50,
        "reinit_branching": None,
    },
    "bounds": {
        "rho": 0.02,
        "global_best_schedule": "fixed",
        "global_best_every": 5,
        "reinit_branching": None,
        "p_best": 0.2,
        "reinit_after": 10,
    },
    "stages": {
        "staged": True,
        "stage_bounds": (0.1, 0.5),
        "early_random": 0.3,
        "late_greedy": 0.9,
        "ants": 10,
        "iterations": 60,
        "mark_rule": "dead_end",
        "turn_cost_in": "both",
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

# (planner, settings, seed, path length, ant steps, iteration of the best path counted from 1,
# digest of the run's counters and of its trace's counting series, `run_digest`). Every row but
# those marked below was computed on main at 47c2ba8 (before run_colony was split into named steps
# and before issue 21's mechanisms), with the same settings: that code's defaults of aco-modified
# and aco-mmas are "modified-i20" and "mmas-i20". The digests were recomputed without the
# iteration of the best path when it began counting from 1, after the old ones were checked.
COLONY_RUNS = [
    ("aco-classic", "defaults", 0, 35.899494937, 186638, 3, "8f31f00b5fc6"),
    ("aco-classic", "defaults", 1, 39.556349186, 196524, 3, "8b598a4ddbf4"),
    ("aco-classic", "defaults", 2, 34.727922061, 171761, 4, "5694686cfd81"),
    ("aco-classic", "defaults", 3, 36.970562748, 186501, 8, "c3b87e5ea14b"),
    ("aco-classic", "defaults", 4, 34.485281374, 180561, 5, "87a079618257"),
    ("aco-acs", "defaults", 0, 32.727922061, 149349, 3, "21621885dbb2"),
    ("aco-acs", "defaults", 1, 32.727922061, 149443, 14, "cc3fd353d7d0"),
    ("aco-acs", "defaults", 2, 32.727922061, 149371, 6, "f066599201f7"),
    ("aco-acs", "defaults", 3, 32.727922061, 150018, 25, "74b7ec0d454e"),
    ("aco-acs", "defaults", 4, 32.727922061, 149565, 2, "1a74d0bd0f09"),
    ("aco-modified", "modified-i20", 0, 33.313708499, 355710, 44, "55c7181ca93e"),
    ("aco-modified", "modified-i20", 1, 33.313708499, 362497, 7, "e187f40957d8"),
    ("aco-modified", "modified-i20", 2, 33.313708499, 338330, 5, "5178642b85d4"),
    ("aco-modified", "modified-i20", 3, 33.313708499, 353342, 34, "1a51f5c863d1"),
    ("aco-modified", "modified-i20", 4, 33.313708499, 331033, 23, "0490d9a043e8"),
    # the tau_min fold (kernel._update_trails): same paths, other counts than 47c2ba8 on seeds
    # 0, 1, 3, 4 (a better path with more moves lowered tau_min, and the edges resting on the
    # old floor now keep it)
    ("aco-mmas", "mmas-i20", 0, 32.727922061, 208474, 150, "faa651de9740"),
    ("aco-mmas", "mmas-i20", 1, 32.727922061, 210345, 134, "eec409f701e8"),
    ("aco-mmas", "mmas-i20", 2, 33.313708499, 212803, 127, "a10170b14185"),
    ("aco-mmas", "mmas-i20", 3, 33.313708499, 212116, 156, "d70393c6b0ff"),
    ("aco-mmas", "mmas-i20", 4, 33.313708499, 212250, 116, "156fb771890a"),
    ("aco-modified", "marks", 0, 35.899494937, 188552, 43, "ec273d0f2de8"),
    ("aco-modified", "marks", 1, 34.142135624, 267634, 18, "bc13ba671ad7"),
    ("aco-modified", "moves", 0, 33.313708499, 414260, 43, "bfe3fc56c6f2"),
    ("aco-modified", "moves", 1, 32.727922061, 412030, 42, "84ca8d6c478d"),
    ("aco-modified", "costs", 0, 36.828427125, 214183, 2, "cd3ebdb6bfe3"),
    ("aco-modified", "costs", 1, 45.414213562, 235644, 2, "3579e982c5dc"),
    ("aco-classic", "evaporation", 0, 47.213203436, 241364, 3, "88e89c0ef4f7"),
    ("aco-classic", "evaporation", 1, 44.142135624, 224873, 2, "04a486867da8"),
    ("aco-classic", "iteration-best", 0, 48.142135624, 220107, 3, "08c4bd7e27ed"),
    ("aco-classic", "iteration-best", 1, 49.556349186, 225228, 4, "77964fd03981"),
    ("aco-classic", "acs-rules", 0, 34.727922061, 156285, 20, "7bbb71077e48"),
    ("aco-classic", "acs-rules", 1, 33.899494937, 155419, 1, "341c7d7c02d0"),
    ("aco-mmas", "bounds", 0, 35.313708499, 220955, 34, "1378ecbc8dd7"),
    ("aco-mmas", "bounds", 1, 37.313708499, 219627, 23, "8091cb1cd3f3"),
    ("aco-modified", "stages", 0, 34.485281374, 27341, 4, "336e9c71ee23"),
    ("aco-modified", "stages", 1, 33.313708499, 26953, 1, "497b06f107e4"),
    # issue 21's defaults: aco-modified with pocket marks and the turn cost in the best-path
    # choice only; aco-mmas with rho 0.1, the branching reset and Stutzle and Hoos's schedule
    ("aco-modified", "defaults", 0, 33.313708499, 304881, 10, "17707697e45a"),
    ("aco-modified", "defaults", 1, 33.313708499, 303517, 10, "3ddd43b6e9fa"),
    ("aco-modified", "defaults", 2, 33.313708499, 302924, 45, "bb84c7f0f329"),
    ("aco-modified", "defaults", 3, 32.727922061, 302348, 42, "a86b73a7c325"),
    ("aco-modified", "defaults", 4, 33.313708499, 299276, 16, "969506292636"),
    ("aco-mmas", "defaults", 0, 32.727922061, 199864, 98, "a9bdc5b3235f"),
    ("aco-mmas", "defaults", 1, 33.313708499, 193603, 27, "d6bf74ada855"),
    ("aco-mmas", "defaults", 2, 32.727922061, 198605, 100, "24676dc50e87"),
    ("aco-mmas", "defaults", 3, 32.727922061, 201051, 37, "e8c0b97f8a38"),
    ("aco-mmas", "defaults", 4, 33.313708499, 194558, 35, "2e626bc1673e"),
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


# The trace series a digest covers: the best length and every count (no clock, no logarithm).
DIGEST_SERIES = (
    "best_length", "goal_share", "dead_ends", "ants_died", "backtracks", "marks_placed",
    "random_moves", "roulette_moves", "greedy_moves",
)  # fmt: skip


# The stats a digest covers: the kernel's counters and the stage bounds (whole numbers), but the
# iteration of the best path, which each row pins on its own (it counts from 1 since issue 22).
DIGEST_STATS = tuple(
    name
    for name in (*(c.name for c in COUNTERS), "early_stage_end", "late_stage_start")
    if name != "iteration_of_best"
)


def run_digest(result) -> str:
    """12 hex digits of the run's counters and the trace's counting series: a change of any
    count, of any iteration's best length or of the order of the random draws changes it."""
    ints = {k: int(result.stats[k]) for k in DIGEST_STATS if k in result.stats}
    series = {name: np.asarray(result.trace.extra[name]).tolist() for name in DIGEST_SERIES}
    text = json.dumps([ints, series], sort_keys=True)
    return hashlib.sha1(text.encode()).hexdigest()[:12]


@pytest.fixture(scope="module")
def problem() -> Problem:
    loaded = load("paper-style-20a")
    return Problem(loaded.map, loaded.default_start, loaded.default_goal, name="paper-style-20a")


@pytest.mark.parametrize(
    ("name", "settings", "seed", "length", "steps", "best_at", "digest"), COLONY_RUNS
)
def test_colony_runs_are_unchanged(problem, name, settings, seed, length, steps, best_at, digest):
    result = registry.make(name, **SETTINGS[settings]).solve(problem, Budget(), seed)
    assert result.solved
    assert math.isclose(path_length(result.path), length, abs_tol=1e-9)
    assert (result.stats["ant_steps"], result.stats["iteration_of_best"]) == (steps, best_at)
    assert run_digest(result) == digest


@pytest.mark.parametrize(("name", "settings", "seed", "length", "work", "last"), OTHER_RUNS)
def test_ompl_and_astar_runs_are_unchanged(problem, name, settings, seed, length, work, last):
    result = registry.make(name, **SETTINGS[settings]).solve(problem, Budget(iterations=2000), seed)
    assert result.solved
    assert math.isclose(path_length(result.path), length, abs_tol=1e-6)
    done = result.stats.get("iterations", result.stats.get("expansions"))
    assert (done, int(result.trace.iteration[-1])) == (work, last)


def test_the_pinned_ompl_settings_reach_ompl(problem):
    """The settings above change the run: their setters are called (else the pin proves little)."""
    for name, _, seed, length, _, _ in OTHER_RUNS:
        if name != "astar":
            default = registry.make(name).solve(problem, Budget(iterations=2000), seed)
            assert not math.isclose(path_length(default.path), length, abs_tol=1e-6), (name, seed)
