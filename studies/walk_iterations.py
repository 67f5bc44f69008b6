"""Each colony's ant-step rate at 512x512 by its iterations, beside its 20x20 rate: how much of the
bench's ratio (benchmarks/speed/test_colony_scaling.py, 4 iterations at 512x512 against 200 at
20x20) is the first visits' setup (a cell's eta^beta and tau are set up when an ant first looks at
it, so a short run pays it over fewer steps).

    python -m studies.walk_iterations aco-modified aco-classic   # from the checkout's root

The bench's maps and dead-end handling; thread time, the best of 5 solves at 20x20 and of 2 at
each iteration count at 512x512, after a warm-up solve (docs/aco.md, "What a step costs").
"""

from __future__ import annotations

import sys

from antbench.planners.api import Budget
from antbench.planners.registry import make
from benchmarks.speed.test_colony_scaling import (
    STEPPING_BACK,
    _paper_20x20,
    _random_512,
    _timed_solve,
)

ITERATIONS = (4, 16, 48)


def _best_rate(planner, problem, rounds: int) -> tuple[float, int]:
    best, steps = 0.0, 0
    for _ in range(rounds):
        seconds, result = _timed_solve(planner, problem)
        steps = int(result.stats["ant_steps"])
        best = max(best, steps / seconds)
    return best, steps


def main(names: list[str]) -> int:
    small, large = _paper_20x20(), _random_512()
    for name in names:
        planner = make(name, **STEPPING_BACK)
        planner.solve(small, Budget(), 0)  # the kernel loaded, the tables cached
        small_rate, _ = _best_rate(planner, small, 5)
        parts = [f"{name}: 20x20 {small_rate / 1e6:.1f} M steps/s"]
        for iterations in ITERATIONS:
            large_planner = make(name, iterations=iterations, **STEPPING_BACK)
            if iterations == ITERATIONS[0]:
                large_planner.solve(large, Budget(), 0)
            rate, steps = _best_rate(large_planner, large, 2)
            parts.append(
                f"512x512 at {iterations} iterations {rate / 1e6:.1f} "
                f"(ratio {small_rate / rate:.2f}, {steps} steps)"
            )
        print("; ".join(parts), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:] or ["aco-modified", "aco-classic"]))
