"""aco-maaco: antbench's conformance checks, its registration, its q0 schedule, and its runs on
maps that ship with antbench against MAACO.py run unchanged there (Python, 20 seeds each; its own
maps do not ship: README.md). The code's reading reproduces the source; the formulas' does not."""

from statistics import median

import numpy as np
import pytest

pytest.importorskip(
    "antbench_aco_maaco",
    reason="antbench-aco-maaco is not installed: pip install -e plugins/antbench-aco-maaco",
)
from antbench_aco_maaco import MaacoColony, q0_schedule
from scipy.stats import mannwhitneyu

from antbench.maps import presets
from antbench.maps.metrics import path_length
from antbench.planners import registry
from antbench.planners.api import Budget, Problem
from antbench.planners.testing import parametrize_with_checks

# MAACO.py (dvnam1605/MAACO-path-planing 06961b0) unchanged, main.py's parameters, seeds 0-19
# (random.seed and np.random.seed), on literature-winsleo-20, 8-connected without corner cutting:
# best length and turns per run (README.md, "Measured").
SOURCE = {
    "literature-winsleo-20": (
        [33.3137, 33.3137, 33.3137, 33.3137, 33.3137, 33.3137, 33.8995, 33.3137, 33.3137, 33.3137,
         33.3137, 33.8995, 33.3137, 33.3137, 33.3137, 33.3137, 33.8995, 33.8995, 33.3137, 33.3137],
        [12, 14, 14, 13, 13, 12, 7, 12, 13, 15, 12, 8, 10, 13, 13, 13, 10, 8, 13, 16],
    ),
    "literature-winsleo-20b": (
        [30.9706, 30.9706, 31.5563, 31.5563, 30.9706, 30.3848, 31.5563, 30.9706, 32.1421, 30.3848,
         31.5563, 31.5563, 30.3848, 30.9706, 30.9706, 30.9706, 31.5563, 31.5563, 30.9706, 31.5563],
        [13, 8, 7, 10, 12, 5, 9, 13, 8, 8, 10, 9, 9, 11, 11, 8, 9, 11, 13, 11],
    ),
}  # fmt: skip
FORMULAS = {"uniform_below": 0.0, "greedy_tolerance": 0.0}


@parametrize_with_checks([MaacoColony(), MaacoColony(ants=5, iterations=20, **FORMULAS)])
def test_antbench_conformance(planner, check):
    check(planner)


def test_registered_under_its_entry_point_name():
    assert registry.load("aco-maaco") is MaacoColony
    assert registry.provenance("aco-maaco")["distribution"] == "antbench-aco-maaco"


def test_q0_schedule_by_hand():
    """K = 100, q0 = 0.5, k0 = 70: 0.495 at k = 1, 0.155 at k = 69, 0.15 at k = 70, 0.325 at 100."""
    q0 = q0_schedule(100, 0.5, 0.7)
    assert q0[[0, 68, 69, 99]] == pytest.approx([0.495, 0.155, 0.15, 0.325], abs=1e-9)


def _runs(name: str, **params):
    loaded = presets.load(name)
    problem = Problem(loaded.map, loaded.default_start, loaded.default_goal)
    planner = MaacoColony(**params)
    results = [planner.solve(problem, Budget(), seed) for seed in range(20)]
    lengths = [round(path_length(r.path), 4) for r in results]
    turns = []
    for r in results:
        steps = np.diff(np.asarray(r.path), axis=0)
        turns.append(int((np.abs(np.diff(steps, axis=0)).sum(axis=1) > 0).sum()))
    return lengths, turns


@pytest.mark.parametrize("name", sorted(SOURCE))
def test_the_codes_reading_matches_the_source(name):
    """Lengths and turns over 20 seeds: no difference a two-sided Mann-Whitney test sees (runs as
    units; the same test tells the formulas' reading from the source, below)."""
    lengths, turns = _runs(name)
    source_lengths, source_turns = SOURCE[name]
    assert mannwhitneyu(lengths, source_lengths).pvalue > 0.05
    assert mannwhitneyu(turns, source_turns).pvalue > 0.05


def test_the_formulas_reading_is_not_the_source():
    """Without the code's absolute thresholds the same formulas give other runs: on map 1 longer
    paths with fewer turns than the source's (README.md, "The code and the formulas")."""
    lengths, turns = _runs("literature-winsleo-20", **FORMULAS)
    source_lengths, source_turns = SOURCE["literature-winsleo-20"]
    assert mannwhitneyu(lengths, source_lengths).pvalue < 0.05 and median(lengths) > median(
        source_lengths
    )
    assert mannwhitneyu(turns, source_turns).pvalue < 0.05 and median(turns) < median(source_turns)
