"""Each colony's ant-step rate at 512x512 by its iterations, beside its 20x20 rate: how much of a
short run's ratio (benchmarks/speed/test_colony_scaling.py ran 4 iterations at 512x512 against
200 at 20x20 before it ran what the scaled 5 s budget does) is the first visits' setup (a cell's
eta^beta and tau are set up when an ant first looks at it, so a short run pays it over fewer
steps).

    python -m studies.walk_iterations aco-modified aco-classic   # from the checkout's root

The bench's maps and scaled defaults (`real_planner`); thread time, the best of 5 solves at 20x20
and of 2 at each iteration count at 512x512, after a warm-up solve (docs/aco.md, "What a step
costs").
"""

from __future__ import annotations

import sys

from antbench.planners.api import Budget
from benchmarks.speed.test_colony_scaling import (
    _paper_20x20,
    _random_512,
    _timed_solve,
    real_planner,
)

ITERATIONS = (4, 16, 48)


def _best_rate(planner, problem, rounds: int, budget: Budget | None = None) -> tuple[float, int]:
    best, steps = 0.0, 0
    for _ in range(rounds):
        seconds, result = _timed_solve(planner, problem, budget)
        steps = int(result.stats["ant_steps"])
        best = max(best, steps / seconds)
    return best, steps


def main(names: list[str]) -> int:
    small, large = _paper_20x20(), _random_512()
    for name in names:
        planner = real_planner(name)
        planner.solve(small, Budget(), 0)  # the kernel loaded, the tables cached
        small_rate, _ = _best_rate(planner, small, 5)
        parts = [f"{name}: 20x20 {small_rate / 1e6:.1f} M steps/s"]
        for iterations in ITERATIONS:
            if iterations == ITERATIONS[0]:
                planner.solve(large, Budget(iterations=iterations), 0)
            rate, steps = _best_rate(planner, large, 2, Budget(iterations=iterations))
            parts.append(
                f"512x512 at {iterations} iterations {rate / 1e6:.1f} "
                f"(ratio {small_rate / rate:.2f}, {steps} steps)"
            )
        print("; ".join(parts), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:] or ["aco-modified", "aco-classic"]))
