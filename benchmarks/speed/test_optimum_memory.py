"""Memory and time of the exact optima per cell (issue 25, case 10), each in a fresh process.

    pytest benchmarks/speed/test_optimum_memory.py                       # 2000 x 2000 maps
    pytest benchmarks/speed/test_optimum_memory.py --benchmark-disable   # smoke test (1000 x 1000)

The peak resident memory a search adds (the process's high-water mark before and after it, the
compiled code loaded first) per cell of the map, for the grid optimum (`maps.shortest`) and the
any-angle optimum (`maps.anyangle`), on a random map (20% blocked) and on a map of isolated blocked
cells (every lattice point a corner: the any-angle search's worst case). Each must stay within
the bytes per cell its module declares, which the refusal before a search relies on
(`antbench.maps.memory`). Figures: docs/metrics.md, "What the optima cost".
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from antbench.maps import anyangle, shortest

PROBE = """
import json, resource, sys, time
import numpy as np
from antbench.maps.anyangle import anyangle_optimum
from antbench.maps.grid import GridMap
from antbench.maps.shortest import optimal_cost

which, layout, size = sys.argv[1], sys.argv[2], int(sys.argv[3])
if layout == "random":
    blocked = np.random.default_rng(0).random((size, size)) < 0.2
else:
    blocked = np.zeros((size, size), dtype=bool)
    blocked[1::2, 1::2] = True
blocked[0, 0] = blocked[-1, -2] = False
grid, goal = GridMap(blocked), (size - 1, size - 2)
small = GridMap(np.zeros((4, 4), dtype=bool))
optimal_cost(small, (0, 0), (3, 3))
anyangle_optimum(small, (0, 0), (3, 3), grid_optimum=3 * 2**0.5)
grid_cost = optimal_cost(grid, (0, 0), goal) if which == "anyangle" else None
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
start = time.perf_counter()
if which == "grid":
    optimal_cost(grid, (0, 0), goal)
else:
    anyangle_optimum(grid, (0, 0), goal, grid_optimum=grid_cost)
seconds = time.perf_counter() - start
after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print(json.dumps({"bytes_per_cell": (after - before) * 1024 / size**2, "seconds": seconds}))
"""


@pytest.mark.parametrize("layout", ["random", "isolated"])
@pytest.mark.parametrize("which", ["grid", "anyangle"])
def test_bytes_per_cell_of_the_optima(benchmark, which, layout):
    size = 1000 if benchmark.disabled else 2000  # smaller maps: fixed costs dominate
    done = subprocess.run(
        [sys.executable, "-c", PROBE, which, layout, str(size)],
        capture_output=True,
        text=True,
        timeout=1200,
    )
    assert done.returncode == 0, done.stderr
    found = json.loads(done.stdout.strip().splitlines()[-1])
    benchmark.extra_info.update(size=size, **found)
    declared = {"grid": shortest.SEARCH_BYTES_PER_CELL, "anyangle": anyangle.SEARCH_BYTES_PER_CELL}
    assert found["bytes_per_cell"] <= declared[which], found
    benchmark.pedantic(lambda: None, rounds=1, iterations=1)
