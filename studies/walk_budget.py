"""How many iterations the scaled rule's time budget runs at 512x512: the source of the bench's
`LARGE_ITERATIONS` (benchmarks/speed/test_colony_scaling.py; docs/aco.md, "What a step costs").

    python -m studies.walk_budget                  # every colony; from the checkout's root
    python -m studies.walk_budget aco-modified     # one

Per colony at the bench's scaled defaults (`real_planner`), seed 0 on the bench's random 512x512
map under `scaling.time_budget` of its free cells (5 s), after a warm-up: the iterations run, the
wall and thread seconds, and the iterations that 5 s of thread time would run at that pace (on a
loaded machine a wall-clock budget gives the solve only its share of a core).
"""

from __future__ import annotations

import sys
import time

from antbench.planners.aco import scaling
from antbench.planners.api import Budget
from benchmarks.speed.test_colony_scaling import COLONIES, _random_512, real_planner


def main(names: list[str]) -> int:
    large = _random_512()
    seconds = scaling.time_budget(int((~large.map.blocked).sum()))
    for name in names:
        planner = real_planner(name)
        planner.solve(large, Budget(iterations=1), 0)  # the kernel loaded, the tables cached
        wall, thread = time.perf_counter(), time.thread_time()
        result = planner.solve(large, Budget(seconds=seconds), 0)
        wall, thread = time.perf_counter() - wall, time.thread_time() - thread
        done = int(result.stats["iterations_run"])
        print(
            f"{name}: {done} iterations in {seconds:g} s ({wall:.2f} s wall, {thread:.2f} s "
            f"thread, {int(result.stats['ant_steps'])} steps): {done * seconds / thread:.0f} "
            f"iterations in {seconds:g} s of thread time",
            flush=True,
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:] or list(COLONIES)))
