"""Wall time per ant step of three built-in colonies on three 100x100 presets (60 iterations, seeds
0-11, compiled and warmed first). Run it from two checkouts, one after the other and again, to
compare a kernel change with its base: the ant steps must be equal (the same walks), the times
are the figure. `python -m studies.colony_step_cost LABEL` from the checkout's root.

`python -m studies.colony_step_cost --footprint LABEL`: the cost of an ant step as a function of
the memory its arrays span (issue 23): every built-in colony stepping back at dead ends, on
random maps (density 0.2, corner to corner) of side 32 to 512, with about the same ant steps per
solve at every size; thread time of one solve after a warm-up, the best of 3. Prints ns per step
and the bytes of the arrays a step reads (the cells' weights, stamps and legal-move bits; MAX-MIN
also eta^beta).
"""

from __future__ import annotations

import sys
import time

from antbench.maps import presets
from antbench.maps.generators import generate
from antbench.planners import registry
from antbench.planners.api import Budget, Problem

MAPS = ("maze-100", "random-100", "trap-100")
COLONIES = ("aco-modified", "aco-acs", "aco-mmas")

SIDES = (32, 64, 128, 256, 512)
SWEEP_COLONIES = ("aco-classic", "aco-modified", "aco-mmas", "aco-acs")
# iterations at 512x512; at side s, times (512 / s)^2 (walks that sweep the map: steps ~ cells),
# ACS times 512 / s (its walks run nearly straight: steps ~ side)
ITERATIONS_AT_512 = {"aco-classic": 2, "aco-modified": 2, "aco-mmas": 2, "aco-acs": 50}
WEIGHT_BYTES, STAMP_BYTES, BITS_BYTES = 8 * 8, 4, 1  # per cell, 8-connected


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


def footprint(label: str) -> None:
    for side in SIDES:
        loaded = generate("random", height=side, width=side, seed=1001, density=0.2)
        problem = Problem(loaded.map, loaded.default_start, loaded.default_goal)
        for name in SWEEP_COLONIES:
            grow = 512 // side if name == "aco-acs" else (512 // side) ** 2
            iterations = ITERATIONS_AT_512[name] * grow
            planner = registry.make(name, iterations=iterations, dead_end="backtrack")
            planner.solve(problem, Budget(), 0)  # compiled and warmed: not timed
            best = float("inf")
            for _ in range(3):
                began = time.thread_time()
                steps = planner.solve(problem, Budget(), 0).stats["ant_steps"]
                best = min(best, time.thread_time() - began)
            per_cell = WEIGHT_BYTES * (2 if name == "aco-mmas" else 1) + STAMP_BYTES + BITS_BYTES
            mb = side * side * per_cell / 2**20
            print(
                f"{label} side {side} {name} {steps} steps {best / steps * 1e9:.1f} ns/step "
                f"arrays {mb:.2f} MB"
            )


if __name__ == "__main__":
    args = sys.argv[1:]
    if args and args[0] == "--footprint":
        footprint(args[1] if len(args) > 1 else "")
    else:
        main(args[0] if args else "")
