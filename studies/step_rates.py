"""Time per ant step of each built-in colony against Ant System, in one process: the figures of
docs/aco.md, "The diagnostics' cost, and MAX-MIN and ACS per ant step".

    python -m studies.step_rates [--rounds 6] [--solves 25]

Per round and planner: a warm-up solve, then `--solves` solves of paper-style-20a (25 ants x 200
iterations, seed 0) timed by CPU time (`time.thread_time`), the fastest kept; the planners take
turns within a round, so each ratio compares adjacent timings. Prints per planner its ant steps,
the median rate over the rounds (M steps/s) and the median over the rounds of its per-round time
per ant step over aco-classic's. Compiles and imports happen in the warm-up, never in a timing.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Sequence

from antbench.maps.loading import load
from antbench.planners import registry
from antbench.planners.api import Budget, Problem

BASELINE = "aco-classic"
COLONIES = (BASELINE, "aco-modified", "aco-mmas", "aco-acs")


def fastest_step_time(planner, problem: Problem, solves: int) -> tuple[float, int]:
    """(seconds per ant step of the fastest of `solves` solves, ant steps of one solve)."""
    best = float("inf")
    steps = 0
    for _ in range(solves):
        began = time.thread_time()
        result = planner.solve(problem, Budget(), 0)
        best = min(best, time.thread_time() - began)
        steps = int(result.stats["ant_steps"])
    return best / steps, steps


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=6)
    parser.add_argument("--solves", type=int, default=25)
    args = parser.parse_args(argv)
    loaded = load("paper-style-20a")
    problem = Problem(loaded.map, loaded.default_start, loaded.default_goal, name="paper-style-20a")
    planners = {name: registry.make(name) for name in COLONIES}
    for planner in planners.values():
        planner.solve(problem, Budget(), 0)  # compile and warm the caches
    per_step: dict[str, list[float]] = {name: [] for name in COLONIES}
    steps: dict[str, int] = {}
    for _ in range(args.rounds):
        for name, planner in planners.items():
            seconds, steps[name] = fastest_step_time(planner, problem, args.solves)
            per_step[name].append(seconds)
    print("| planner (paper-style-20a) | ant steps | M steps/s | time per step / aco-classic's |")
    print("| --- | --- | --- | --- |")
    for name in COLONIES:
        rate = statistics.median(1e-6 / s for s in per_step[name])
        ratios = [s / b for s, b in zip(per_step[name], per_step[BASELINE], strict=True)]
        print(f"| {name} | {steps[name]:,} | {rate:.1f} | {statistics.median(ratios):.2f}x |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
