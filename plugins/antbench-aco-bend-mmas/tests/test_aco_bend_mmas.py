"""aco-bend-mmas: antbench's conformance checks, its registration, its bend table, and its runs
on the script's map 1 against improved_ant.m run unchanged (GNU Octave 7.3, 10 seeds), and
against the script with its goal rule fixed the same way (README.md, "Adapted")."""

import math
from statistics import median

import numpy as np
import pytest

pytest.importorskip(
    "antbench_aco_bend_mmas",
    reason="antbench-aco-bend-mmas is not installed: pip install -e plugins/antbench-aco-bend-mmas",
)
from antbench_aco_bend_mmas import BendMaxMinColony, bend_table
from scipy.stats import mannwhitneyu

from antbench.maps import presets
from antbench.maps.grid import MotionModel
from antbench.maps.metrics import path_length
from antbench.planners import registry
from antbench.planners.api import Budget, Problem
from antbench.planners.testing import parametrize_with_checks

# improved_ant.m under Octave, seeds 0-9 (i24 study, section 8.3): minkl, and the ants at the
# goal in iteration 1, as committed and with the goal taken (one line changed in a copy)
SOURCE_LENGTHS = [
    31.5563,
    31.5563,
    32.3848,
    32.1421,
    31.5563,
    31.5563,
    31.5563,
    31.5563,
    31.5563,
    31.5563,
]
SOURCE_FIRST_ARRIVALS = [2, 4, 6, 5, 4, 6, 3, 2, 7, 4]
TAKE_GOAL_FIRST_ARRIVALS = [4, 7, 10, 9, 12, 7, 6, 7, 8, 12]


@parametrize_with_checks([BendMaxMinColony(), BendMaxMinColony(ants=5, iterations=20)])
def test_antbench_conformance(planner, check):
    check(planner)


def test_registered_under_its_entry_point_name():
    assert registry.load("aco-bend-mmas") is BendMaxMinColony
    assert registry.provenance("aco-bend-mmas")["distribution"] == "antbench-aco-bend-mmas"


def test_bend_table_is_the_scripts_unwrapped_angle():
    """Phi1 theta + Phi2 [theta > 0], theta = |atan2(out) - atan2(in)| in the y-up frame, not
    wrapped: south then west is 270 degrees in the script (17.0), not 90 (7.0)."""
    offsets = MotionModel(8).offsets
    table = bend_table(offsets, 10 / math.pi, 2.0)
    k = {move: i for i, move in enumerate(offsets)}
    assert table[k[(0, 1)], k[(0, 1)]] == 0.0
    assert table[k[(0, 1)], k[(1, 1)]] == pytest.approx(4.5)  # east, then south-east: 45 degrees
    assert table[k[(0, 1)], k[(1, 0)]] == pytest.approx(7.0)
    assert table[k[(1, 0)], k[(0, -1)]] == pytest.approx(17.0)  # unwrapped 270
    assert table[k[(0, -1)], k[(1, -1)]] == pytest.approx(19.5)  # unwrapped 315
    assert not table[len(offsets)].any()  # the first move bends nothing


def _map1() -> Problem:
    loaded = presets.load("literature-winsleo-20")
    return Problem(loaded.map.with_motion(MotionModel(8, corner_cutting=True)), (0, 0), (19, 19))


def test_lengths_match_the_script_on_its_map_with_its_moves():
    """20 seeds on map 1 with corner cutting (G2D.m): the script's median and no difference a
    two-sided Mann-Whitney test sees (runs as units); every ant enters the goal, turning or not,
    so more ants arrive in the first iteration than in the script (its NaN rule), as many as in
    the script with the goal taken."""
    problem, planner = _map1(), BendMaxMinColony()
    results = [planner.solve(problem, Budget(), seed) for seed in range(20)]
    lengths = [round(path_length(r.path), 4) for r in results]
    arrivals = [round(r.trace.extra["goal_share"][0] * planner.ants) for r in results]
    assert median(lengths) == median(SOURCE_LENGTHS)
    assert mannwhitneyu(lengths, SOURCE_LENGTHS).pvalue > 0.05
    assert mannwhitneyu(arrivals, SOURCE_FIRST_ARRIVALS).pvalue < 0.05
    assert median(arrivals) > median(SOURCE_FIRST_ARRIVALS)
    assert mannwhitneyu(arrivals, TAKE_GOAL_FIRST_ARRIVALS).pvalue > 0.05


def test_pheromone_is_held_between_its_bounds():
    """tau in [tau_max / 100, tau_max], tau_max = 1 / (0.7 L_best), on every legal edge."""
    from antbench.planners.aco.engine import pheromone_after
    from antbench.planners.aco.hooks import cached_tables

    problem, planner = _map1(), BendMaxMinColony()
    result = planner.solve(problem, Budget(), 3)
    tau = pheromone_after(
        planner.settings, problem, Budget(), 3, lambda p, it: cached_tables(planner, p, it)
    )
    legal = np.moveaxis(problem.map.move_mask, 0, -1)
    tau_max = 1.0 / (0.7 * path_length(result.path))
    assert tau[legal].max() == pytest.approx(tau_max)
    assert tau[legal].min() == pytest.approx(tau_max / 100.0)
