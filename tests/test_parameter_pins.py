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

# (planner, settings, seed, path length, ant steps, iteration of the best path, digest of the
# run's counters and of its trace's counting series, `run_digest`). Every row but those marked
# below was computed on main at 47c2ba8 (before run_colony was split into named steps and before
# issue 21's mechanisms), with the same settings: that code's defaults of aco-modified and
# aco-mmas are "modified-i20" and "mmas-i20".
COLONY_RUNS = [
    ("aco-classic", "defaults", 0, 35.899494937, 186638, 2, "50865c0e6cfd"),
    ("aco-classic", "defaults", 1, 39.556349186, 196524, 2, "f466fc5ec62f"),
    ("aco-classic", "defaults", 2, 34.727922061, 171761, 3, "6b1bdcdadfea"),
    ("aco-classic", "defaults", 3, 36.970562748, 186501, 7, "d3fa07b8588c"),
    ("aco-classic", "defaults", 4, 34.485281374, 180561, 4, "7fa61b3e2e13"),
    ("aco-acs", "defaults", 0, 32.727922061, 149349, 2, "d0a58536d106"),
    ("aco-acs", "defaults", 1, 32.727922061, 149443, 13, "a547e6b5e085"),
    ("aco-acs", "defaults", 2, 32.727922061, 149371, 5, "c8fe4150062a"),
    ("aco-acs", "defaults", 3, 32.727922061, 150018, 24, "8086f6e0b7bc"),
    ("aco-acs", "defaults", 4, 32.727922061, 149565, 1, "fc29e5bc95f3"),
    ("aco-modified", "modified-i20", 0, 33.313708499, 355710, 43, "5a3b91922ddb"),
    ("aco-modified", "modified-i20", 1, 33.313708499, 362497, 6, "ffbfe292fdfe"),
    ("aco-modified", "modified-i20", 2, 33.313708499, 338330, 4, "59a61fe4ea15"),
    ("aco-modified", "modified-i20", 3, 33.313708499, 353342, 33, "889c1cc832a4"),
    ("aco-modified", "modified-i20", 4, 33.313708499, 331033, 22, "eb7464c82042"),
    # the tau_min fold (kernel._update_trails): same paths, other counts than 47c2ba8 on seeds
    # 0, 1, 3, 4 (a better path with more moves lowered tau_min, and the edges resting on the
    # old floor now keep it)
    ("aco-mmas", "mmas-i20", 0, 32.727922061, 208474, 149, "a28a8d8d6f21"),
    ("aco-mmas", "mmas-i20", 1, 32.727922061, 210345, 133, "5ebda18cb8d0"),
    ("aco-mmas", "mmas-i20", 2, 33.313708499, 212803, 126, "b8261aedeb11"),
    ("aco-mmas", "mmas-i20", 3, 33.313708499, 212116, 155, "985736919c56"),
    ("aco-mmas", "mmas-i20", 4, 33.313708499, 212250, 115, "f170c2f1d2a5"),
    ("aco-modified", "marks", 0, 35.899494937, 188552, 42, "bca4f6d100b8"),
    ("aco-modified", "marks", 1, 34.142135624, 267634, 17, "6b0405803277"),
    ("aco-modified", "moves", 0, 33.313708499, 414260, 42, "4913eda98465"),
    ("aco-modified", "moves", 1, 32.727922061, 412030, 41, "550b8fd4eb65"),
    ("aco-modified", "costs", 0, 36.828427125, 214183, 1, "75d8c4a8e497"),
    ("aco-modified", "costs", 1, 45.414213562, 235644, 1, "e480924198cf"),
    ("aco-classic", "evaporation", 0, 47.213203436, 241364, 2, "93dd3707d2ef"),
    ("aco-classic", "evaporation", 1, 44.142135624, 224873, 1, "5354771be26b"),
    ("aco-classic", "iteration-best", 0, 48.142135624, 220107, 2, "9550f7685463"),
    ("aco-classic", "iteration-best", 1, 49.556349186, 225228, 3, "9c921391dcb0"),
    ("aco-classic", "acs-rules", 0, 34.727922061, 156285, 19, "565aec3f5349"),
    ("aco-classic", "acs-rules", 1, 33.899494937, 155419, 0, "188c3274f290"),
    ("aco-mmas", "bounds", 0, 35.313708499, 220955, 33, "0c28522bbf61"),
    ("aco-mmas", "bounds", 1, 37.313708499, 219627, 22, "c7bf896d6e13"),
    ("aco-modified", "stages", 0, 34.485281374, 27341, 3, "bc47acd83a90"),
    ("aco-modified", "stages", 1, 33.313708499, 26953, 0, "20c7e1b3e592"),
    # issue 21's defaults: aco-modified with pocket marks and the turn cost in the best-path
    # choice only; aco-mmas with rho 0.1, the branching reset and Stutzle and Hoos's schedule
    ("aco-modified", "defaults", 0, 33.313708499, 304881, 9, "cff452b87546"),
    ("aco-modified", "defaults", 1, 33.313708499, 303517, 9, "ca2b6737ebdc"),
    ("aco-modified", "defaults", 2, 33.313708499, 302924, 44, "ec4065bf6fcf"),
    ("aco-modified", "defaults", 3, 32.727922061, 302348, 41, "90aa97714175"),
    ("aco-modified", "defaults", 4, 33.313708499, 299276, 15, "b48143292747"),
    ("aco-mmas", "defaults", 0, 32.727922061, 199864, 97, "d90afea6e460"),
    ("aco-mmas", "defaults", 1, 33.313708499, 193603, 26, "569921770928"),
    ("aco-mmas", "defaults", 2, 32.727922061, 198605, 99, "8fd9cf356844"),
    ("aco-mmas", "defaults", 3, 32.727922061, 201051, 36, "1b205a49d1c6"),
    ("aco-mmas", "defaults", 4, 33.313708499, 194558, 34, "5c0c2b878f2a"),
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


# The stats a digest covers: the kernel's counters and the stage bounds (whole numbers).
DIGEST_STATS = (*(c.name for c in COUNTERS), "early_stage_end", "late_stage_start")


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
