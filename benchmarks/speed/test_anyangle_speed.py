"""Speed of the any-angle optimum (antbench.maps.anyangle) beside its baseline, the grid optimum.

    pytest benchmarks/speed/test_anyangle_speed.py                       # measure
    pytest benchmarks/speed/test_anyangle_speed.py --benchmark-disable   # smoke test

Both are computed once per problem when a suite is read. Maps: the presets at 20, 50, 100 and 256
cells a side (their default queries), under both corner rules, and the MovingAI maze512-1-0's
longest scenario (from ../shared). The baseline is `antbench.maps.shortest.optimal_cost` (scipy
Dijkstra over the grid, graph build included) on the same query in the same run. Compiled code is
loaded before timing. Figures: docs/metrics.md, "Any-angle optimum".
"""

from __future__ import annotations

from pathlib import Path

import pytest

from antbench.maps import presets
from antbench.maps.anyangle import anyangle_optimum
from antbench.maps.grid import GridMap, MotionModel
from antbench.maps.shortest import optimal_cost

PRESETS = [
    "paper-style-20a",
    "random-50",
    "trap-50",
    "random-100",
    "maze-100",
    "random-256",
    "maze-256",
]
RULES = {"no-cut": MotionModel(8, False), "cut": MotionModel(8, True)}


def _query(name: str, rule: str) -> tuple[GridMap, tuple[int, int], tuple[int, int]]:
    loaded = presets.load(name)
    return loaded.map.with_motion(RULES[rule]), loaded.default_start, loaded.default_goal


def _measure(benchmark, grid: GridMap, start, goal, which: str) -> None:
    grid_cost = optimal_cost(grid, start, goal)
    anyangle_optimum(grid, start, goal, grid_optimum=grid_cost)  # load the compiled code
    if which == "grid":
        cost = benchmark.pedantic(
            optimal_cost, args=(grid, start, goal), rounds=5, iterations=1, warmup_rounds=1
        )
        assert cost == grid_cost
        return
    result = benchmark.pedantic(
        anyangle_optimum,
        args=(grid, start, goal),
        kwargs={"grid_optimum": grid_cost},
        rounds=5,
        iterations=1,
        warmup_rounds=1,
    )
    assert result.cost is not None and result.cost <= grid_cost * (1 + 1e-12)
    benchmark.extra_info.update(corners=result.corners, steps=result.work, cost=result.cost)


@pytest.mark.parametrize("which", ["anyangle", "grid"])
@pytest.mark.parametrize("rule", list(RULES))
@pytest.mark.parametrize("name", PRESETS)
def test_presets(benchmark, name: str, rule: str, which: str) -> None:
    benchmark.group = f"{name} {rule}"
    _measure(benchmark, *_query(name, rule), which)


@pytest.mark.parametrize("which", ["anyangle", "grid"])
@pytest.mark.parametrize("rule", list(RULES))
def test_maze512_longest(benchmark, shared: Path, rule: str, which: str) -> None:
    from antbench.maps.formats.movingai import read_map, read_scen

    folder = shared / "maps" / "movingai"
    grid = read_map(folder / "maze512-1-0.map").with_motion(RULES[rule])
    scenarios = read_scen(folder / "maze512-1-0.map.scen", grid=grid)
    last = max(s.bucket for s in scenarios)
    scen = next(s for s in scenarios if s.bucket == last)
    benchmark.group = f"maze512-1-0 longest {rule}"
    _measure(benchmark, grid, tuple(scen.start), tuple(scen.goal), which)
