"""aco-matlab: antbench's conformance checks, its registration, and its length distribution on
the script's own map against the script run unchanged (GNU Octave 7.3, 8 seeds; README.md)."""

import os
from pathlib import Path
from statistics import median

import numpy as np
import pytest

pytest.importorskip(
    "antbench_aco_matlab",
    reason="antbench-aco-matlab is not installed: pip install -e plugins/antbench-aco-matlab",
)
from antbench_aco_matlab import MatlabColony
from scipy.stats import mannwhitneyu

from antbench.maps.grid import GridMap, MotionModel
from antbench.maps.loading import load
from antbench.maps.metrics import path_length
from antbench.planners import registry
from antbench.planners.api import Budget, Problem
from antbench.planners.testing import parametrize_with_checks

# yiqun2.m under Octave 7.3, seeds 0-7, minkl (i24 study, section 8.2: runs/octave_xuedidi.jsonl)
SOURCE_LENGTHS = [35.7990, 35.7990, 36.3848, 36.3848, 36.3848, 36.3848, 36.3848, 36.9706]
OPTIMUM_CUTTING = 34.3848  # 16 + 13 sqrt 2


@parametrize_with_checks([MatlabColony(), MatlabColony(ants=5, iterations=20)])
def test_antbench_conformance(planner, check):
    check(planner)


def test_registered_under_its_entry_point_name():
    assert registry.load("aco-matlab") is MatlabColony
    assert registry.provenance("aco-matlab")["distribution"] == "antbench-aco-matlab"


def _classic_map() -> Path:
    root = Path(
        os.environ.get("ANTBENCH_SHARED", Path(__file__).resolve().parents[3].parent / "shared")
    )
    found = root / "maps" / "literature" / "classic_matlab_20.txt"
    if not found.is_file():
        pytest.skip(f"{found} (the script's map, not shipped: no licence) is not on this machine")
    return found


def test_lengths_match_the_script_on_its_map_with_its_moves():
    """20 seeds on the classic map with corner cutting (G2D.m): the same median as the script's
    8 runs, and no difference a two-sided Mann-Whitney test sees (runs as units)."""
    blocked = np.asarray(load(str(_classic_map())).map.blocked)
    grid = GridMap(blocked, name="classic-matlab-20", motion=MotionModel(8, corner_cutting=True))
    problem = Problem(grid, (0, 0), (19, 19))
    planner = MatlabColony()
    lengths = [
        round(path_length(planner.solve(problem, Budget(), seed).path), 4) for seed in range(20)
    ]
    assert min(lengths) >= OPTIMUM_CUTTING - 1e-9
    assert median(lengths) == median(SOURCE_LENGTHS)
    assert mannwhitneyu(lengths, SOURCE_LENGTHS).pvalue > 0.05
