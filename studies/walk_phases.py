"""What an ant step costs at 20x20 and at 512x512, and where (issue 23): the figures of docs/aco.md,
"What a step costs".

    git apply studies/walk_phases.patch     # a kernel with thread clocks around each phase
    python -m studies.walk_phases [--rounds 5]
    git checkout planners/aco/kernel.py planners/aco/engine.py

The bench's two problems (benchmarks/speed/test_colony_scaling.py, real walks: every colony
stepping back) and its parameters. The patch adds reads of the CPU's cycle counter (LLVM's
readcyclecounter, a few ns each) around every walk, around taking each path that reached the goal
(Ant System's deposit is there) and around the rest of each iteration (the one-path deposit, the
pheromone update, the trace's records), kept as three stats. Per colony and map, of `--rounds`
solves after a warm-up the one that took the fewest cycles (the least disturbed by other
processes: the counter runs while the thread waits for a core): ant steps, the share of them that
are steps back, cells set up per step, and ns per ant step in the whole solve (its thread time)
and in each phase (the phase's share of the solve's cycles times that thread time); the rest of
the solve is its setup and its result. Without the patch only the whole solve.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Sequence

from antbench.planners.aco import arena, kernel
from antbench.planners.api import Budget
from benchmarks.speed.test_colony_scaling import (
    COLONIES,
    LARGE_ITERATIONS,
    _paper_20x20,
    _random_512,
    real_planner,
)

PHASES = ("walk_ns", "path_ns", "update_ns")


def _cycles() -> int:
    """The cycle counter (the patch's `kernel.cycles_now`), 0 without the patch."""
    read = getattr(kernel, "cycles_now", None)
    return int(read()) if read is not None else 0


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args(argv)
    problems = (_paper_20x20(), _random_512())
    print("| colony | map | ant steps | steps back | cells set up / step | ns per step: walks "
          "| paths | update | whole solve |")  # fmt: skip
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for name in COLONIES:
        for problem in problems:
            planner = real_planner(name)
            budget = (
                Budget(iterations=LARGE_ITERATIONS[name]) if problem.name == "512" else Budget()
            )
            planner.solve(problem, budget, 0)  # compiled, the map's tables cached
            fewest, best, stats = None, 0.0, {}
            for _ in range(args.rounds):
                began, cycles = time.thread_time(), _cycles()
                result = planner.solve(problem, budget, 0)
                spent = _cycles() - cycles
                if fewest is None or spent < fewest:
                    fewest, best, stats = spent, time.thread_time() - began, dict(result.stats)
                    stats["cycles"] = spent
            cells = problem.map.shape[0] * problem.map.shape[1]
            kept = arena._kept[(cells, len(problem.map.motion.offsets))]  # the run's arena
            steps = int(stats["ant_steps"])
            per_cycle = 1e9 * best / stats["cycles"] / steps if stats["cycles"] else 0.0
            phases = " | ".join(
                f"{per_cycle * stats[key]:.1f}" if key in stats else "-" for key in PHASES
            )
            set_up = int(kept.scratch.walks[2]) / steps
            print(
                f"| {name} | {problem.name} | {steps:,} | {stats['backtracks'] / steps:.1%} "
                f"| {set_up:.3f} | {phases} | {1e9 * best / steps:.1f} |"
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
