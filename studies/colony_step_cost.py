"""Wall time per ant step of three built-in colonies on three 100x100 presets (60 iterations, seeds
0-11, compiled and warmed first). Run it from two checkouts, one after the other and again, to
compare a kernel change with its base: the ant steps must be equal (the same walks), the times
are the figure. `python -m studies.colony_step_cost LABEL` from the checkout's root."""

from __future__ import annotations

import sys
import time

from antbench.maps import presets
from antbench.planners import registry
from antbench.planners.api import Budget, Problem

MAPS = ("maze-100", "random-100", "trap-100")
COLONIES = ("aco-modified", "aco-acs", "aco-mmas")


def main(label: str) -> None:
    for preset in MAPS:
        loaded = presets.load(preset)
        problem = Problem(loaded.map, loaded.default_start, loaded.default_goal)
        for name in COLONIES:
            planner = registry.load(name)(iterations=60)
            planner.solve(problem, Budget(iterations=2), 0)  # compiled and warmed: not timed
            start = time.perf_counter()
            steps = sum(planner.solve(problem, Budget(), s).stats["ant_steps"] for s in range(12))
            seconds = time.perf_counter() - start
            print(f"{label} {preset} {name} {steps} steps {seconds / steps * 1e9:.1f} ns/step")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "")
