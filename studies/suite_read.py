"""CPU and wall time of reading a suite of 2,000 generated 20x20 maps (cells, and each problem's
grid and any-angle optimum) in this process, after a small read that imports and compiles what
reading needs (not timed).

    ANTBENCH_CACHE_DIR=off  python -m studies.suite_read off     # no cache (what main did)
    ANTBENCH_CACHE_DIR=DIR  python -m studies.suite_read cold    # DIR empty: made and written
    ANTBENCH_CACHE_DIR=DIR  python -m studies.suite_read warm    # DIR filled by the cold read

Prints one JSON line: the label, CPU seconds (`time.process_time`) and wall seconds. It imports
only `antbench.benchmarks.suite.parse_suite`, so another checkout's interpreter runs it as it is
from this checkout's root (`/path/to/main/.venv/bin/python -m studies.suite_read main`): the
figures of docs/suites.md, "The map cache", alternate the two checkouts in one session. The
pytest-benchmark form of the same reads is benchmarks/speed/test_suite_read_speed.py.
"""

from __future__ import annotations

import json
import sys
import time

from antbench.benchmarks.suite import parse_suite

MAPS = 2000


def suite(seeds: list[int]) -> str:
    return f"""
name = "read"
seeds = 1
[[maps]]
generator = "random"
height = 20
width = 20
seeds = [{", ".join(str(s) for s in seeds)}]
params = {{ density = 0.2 }}
[[planners]]
planner = "astar"
"""


def main(argv: list[str]) -> int:
    parse_suite(suite([9001, 9002, 9003]))  # imports and first compiles, not timed
    text = suite(list(range(1, MAPS + 1)))
    cpu, wall = time.process_time(), time.perf_counter()
    read = parse_suite(text)
    cpu, wall = time.process_time() - cpu, time.perf_counter() - wall
    assert len(read.maps) == MAPS
    label = argv[0] if argv else "read"
    print(
        json.dumps({"label": label, "maps": MAPS, "cpu_s": round(cpu, 3), "wall_s": round(wall, 3)})
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
