"""The exact grid optimum in bounded memory (issue 25, case 10): a compiled search over the grid
itself, equal to an independent Dijkstra over the motion model's moves; a map whose search, any-
angle search or generation would not fit in the memory available is refused before anything is
allocated, naming its size. (Its bytes per cell are measured in benchmarks/speed.)"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import networkx as nx
import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent / "plugins"))
from harness_support import load_trusted, write_suite

from antbench.benchmarks.errors import SuiteError
from antbench.maps import generators, memory, shortest
from antbench.maps.anyangle import anyangle_optimum
from antbench.maps.errors import MapError
from antbench.maps.grid import GridMap, MotionModel

MOTIONS = [MotionModel(8, False), MotionModel(8, True), MotionModel(4, False)]


def reference(grid: GridMap, start, goal) -> float | None:
    """networkx's Dijkstra over `GridMap.neighbours`: shares no code with the search."""
    graph = nx.Graph()
    for r in range(grid.height):
        for c in range(grid.width):
            if grid.is_free((r, c)):
                graph.add_node((r, c))
                for cell, cost in grid.neighbours((r, c)):
                    graph.add_edge((r, c), cell, weight=cost)
    if start == goal:
        return 0.0
    try:
        return nx.dijkstra_path_length(graph, start, goal)
    except (nx.NetworkXNoPath, nx.NodeNotFound):
        return None


@pytest.mark.parametrize("motion", MOTIONS, ids=lambda m: m.describe())
def test_the_compact_search_is_the_exact_optimum(motion):
    rng = np.random.default_rng(3)
    for _ in range(40):
        h, w = (int(v) for v in rng.integers(2, 25, size=2))
        grid = GridMap(rng.random((h, w)) < rng.uniform(0.0, 0.45), motion=motion)
        queries = [
            (
                (int(rng.integers(h)), int(rng.integers(w))),
                (int(rng.integers(h)), int(rng.integers(w))),
            )
            for _ in range(4)
        ]
        found = shortest.optimal_costs(grid, queries)
        for (start, goal), cost in zip(queries, found, strict=True):
            expected = reference(grid, start, goal)
            assert (cost is None) == (expected is None), (start, goal, cost, expected)
            if cost is not None:
                assert math.isclose(cost, expected, rel_tol=1e-12), (cost, expected)
                assert cost == shortest.optimal_cost(grid, start, goal)
        start = queries[0][0]
        every = shortest.distances_from(grid, start)
        for goal in ((0, 0), (h - 1, w - 1), queries[1][1]):
            expected = reference(grid, start, goal)
            assert (expected is None) == math.isinf(every[goal])


def test_a_cost_is_its_moves_rounded_once():
    """On an open map the optimum is a orthogonal and b diagonal moves: a + b*sqrt(2), computed
    once, not summed move by move (which rounds at each of thousands of steps)."""
    grid = GridMap(np.zeros((3, 4000), dtype=bool))
    assert shortest.optimal_cost(grid, (0, 0), (2, 3999)) == 3997.0 + 2.0 * math.sqrt(2.0)


def test_a_search_too_large_for_the_memory_available_is_refused_before_it_starts(monkeypatch):
    monkeypatch.setattr(memory, "available_bytes", lambda: 1_000_000)
    monkeypatch.setattr(shortest, "_search", lambda *a: pytest.fail("the search was started"))
    grid = GridMap(np.zeros((400, 500), dtype=bool), name="big")
    with pytest.raises(MapError) as refused:
        shortest.optimal_cost(grid, (0, 0), (399, 499))
    message = str(refused.value)
    assert "the exact optimum of map 'big' (400 x 500, 200,000 cells at 17 bytes each)" in message
    assert (
        "needs about 3.4 MB of memory, more than this machine has available now (1 MB)" in message
    )


def test_a_suite_with_such_a_map_is_one_error_naming_its_entry(tmp_path, monkeypatch):
    monkeypatch.setattr(memory, "available_bytes", lambda: 1_000_000)
    monkeypatch.setattr(shortest, "_search", lambda *a: pytest.fail("the search was started"))
    (tmp_path / "big.txt").write_text(("0" * 500 + "\n") * 400)
    text = (
        'seeds = 1\n[[maps]]\nfile = "big.txt"\nstart = [0, 0]\ngoal = [399, 499]\n'
        '[[planners]]\nplanner = "misbehaving:Good"\n'
    )
    with pytest.raises(SuiteError) as refused:
        load_trusted(write_suite(tmp_path, text))
    message = str(refused.value)
    assert "maps[0]" in message and "needs about 3.4 MB of memory" in message
    assert "\n" not in message


def test_the_generators_cap_is_what_the_machine_can_do(monkeypatch):
    """Above 2**26 cells a map is a typo; below, what the memory available allows: a map that
    would not fit is refused before any of it is made, naming its size."""
    with pytest.raises(MapError, match="more than a generator makes"):
        generators.generate("random", seed=0, height=8193, width=8192)
    monkeypatch.setattr(memory, "available_bytes", lambda: 50_000_000)
    with pytest.raises(MapError) as refused:
        generators.generate("random", seed=0, height=1000, width=1000)
    message = str(refused.value)
    assert "height x width = '1000 x 1000'" in message
    assert (
        "generating a 1000 x 1000 map (1,000,000 cells at 80 bytes each) needs about 80 MB"
        in message
    )
    assert generators.generate("random", seed=0, height=100, width=100).map.shape == (100, 100)


def test_an_anyangle_search_that_would_not_fit_is_left_out_with_a_note(monkeypatch):
    grid = GridMap(np.zeros((400, 500), dtype=bool))
    grid_cost = shortest.optimal_cost(grid, (0, 0), (399, 498))
    monkeypatch.setattr(memory, "available_bytes", lambda: 1_000_000)
    found = anyangle_optimum(grid, (0, 0), (399, 498), grid_optimum=grid_cost)
    assert found.cost is None and found.note.startswith("not computed: the any-angle optimum")
    assert "needs about 20 MB of memory" in found.note
