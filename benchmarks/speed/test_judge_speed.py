"""What the judge costs per trial, with and without the path-quality metrics (issue 24).

    pytest benchmarks/speed/test_judge_speed.py                       # measure
    pytest benchmarks/speed/test_judge_speed.py --benchmark-disable   # smoke test

One A* path per map, judged the way the worker judges every answer (`antbench.benchmarks.judge`:
validity by the exact segment rule, then every metric of the catalogue). `without` is the
catalogue minus clearance, turning per length and cusps, the judge as it was before them: the
baseline of the same run. Maps: the 20x20 paper-style-20a, a random 512x512 map (20% blocked,
generated, seed 1), and MovingAI's maze512-1-0 (its longest scenario; skipped without ../shared).
Figures and conditions: docs/metrics.md, "Clearance".
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from antbench.benchmarks.judge import judge
from antbench.maps.generators.random_obstacles import random_obstacles
from antbench.maps.grid import GridMap
from antbench.maps.loading import load
from antbench.planners.api import Budget, Problem
from antbench.planners.astar import AStar
from antbench.results import catalogue as catalogue_module

PATH_QUALITY = {"clearance_min", "clearance_mean", "turning_per_length_mean",
                "turning_per_length_max", "cusps"}  # fmt: skip


def _query(name: str, shared: Path | None) -> tuple[GridMap, tuple[int, int], tuple[int, int]]:
    if name == "paper-style-20a":
        loaded = load(name)
        return loaded.map, loaded.default_start, loaded.default_goal
    if name == "random-512":
        loaded = random_obstacles(height=512, width=512, seed=1, density=0.2)
        return loaded.map, loaded.default_start, loaded.default_goal
    loaded = load(shared / "maps" / "movingai" / "maze512-1-0.map")
    longest = max(loaded.scenarios, key=lambda s: s.optimal_cost or 0.0)
    return loaded.map, longest.start, longest.goal


@pytest.fixture(scope="module", params=["paper-style-20a", "random-512", "maze512-1-0"])
def answered(request) -> tuple[GridMap, tuple[int, int], tuple[int, int], np.ndarray]:
    shared = request.getfixturevalue("shared") if request.param == "maze512-1-0" else None
    grid, start, goal = _query(request.param, shared)
    result = AStar().solve(Problem(grid, start, goal), Budget(), 0)
    assert result.solved
    return grid, start, goal, result.path


@pytest.mark.parametrize("metrics", ["with", "without"])
def test_judge_per_trial(benchmark, answered, metrics, monkeypatch):
    grid, start, goal, path = answered
    if metrics == "without":
        full = catalogue_module.catalogue()
        kept = catalogue_module.Catalogue([m for m in full.values() if m.name not in PATH_QUALITY])
        monkeypatch.setattr(catalogue_module, "catalogue", lambda: kept)

    def run():
        return judge(grid, start, goal, optimal_cost=None, path=path, solved=True,
                     continuous=False)  # fmt: skip

    verdict = run()  # compiled code loaded before the clock starts
    assert verdict.valid
    assert (set(verdict.metrics) >= PATH_QUALITY) == (metrics == "with")
    benchmark.extra_info.update(cells=grid.blocked.size, points=len(path))
    benchmark.pedantic(run, rounds=20 if grid.blocked.size > 1000 else 200, iterations=1)
