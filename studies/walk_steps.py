"""Where a walk's step goes at 20x20 and at 512x512, inside the walk (issue 23): the figures of
docs/aco.md, "What a step costs" (the modified colony's step, session 5).

    git apply studies/walk_steps.patch      # studies/walk_phases.patch plus clocks in the walk
    python -m studies.walk_steps [--rounds 3] [COLONY ...]     # default aco-modified
    git checkout planners/aco/kernel.py planners/aco/engine.py

The bench's two problems and parameters (benchmarks/speed/test_colony_scaling.py, real walks).
The patch reads the CPU's cycle counter around the candidates' loop of every step, the rest of a
forward step (the choice, `_init_cell` on a first visit, the stamp), a dead end with its step
back, and the mark rule inside it, and counts the mark rule's calls and the pocket rule's
judgements (`_pocket_mark_ok` calls its cache did not answer). Per colony and map, of `--rounds`
solves after a warm-up the one with the least thread time: cycles per ant step in each part (the
counter reads cost a few cycles each and are in the figures: compare the two maps, not the
absolute numbers), and the calls per step. Without the patch it prints nothing but an error.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Sequence

from antbench.planners.api import Budget
from benchmarks.speed.test_colony_scaling import (
    LARGE_ITERATIONS,
    _paper_20x20,
    _random_512,
    real_planner,
)

CYCLES = ("walk_ns", "cand_ns", "choice_ns", "dead_ns", "mark_ns", "path_ns", "update_ns")
PER_STEP = ("mark_calls", "pocket_judged")


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("colonies", nargs="*", default=["aco-modified"])
    args = parser.parse_args(argv)
    print(f"| colony | map | ant steps | steps back | cycles per step: {' | '.join(CYCLES)} "
          f"| per step: {' | '.join(PER_STEP)} |")  # fmt: skip
    print("| --- " * (4 + len(CYCLES) + len(PER_STEP)) + "|")
    for name in args.colonies:
        for problem in (_paper_20x20(), _random_512()):
            planner = real_planner(name)
            budget = (
                Budget(iterations=LARGE_ITERATIONS[name]) if problem.name == "512" else Budget()
            )
            if "cand_ns" not in planner.solve(problem, budget, 0).stats:
                raise SystemExit("no walk clocks: git apply studies/walk_steps.patch first")
            best, stats = None, {}
            for _ in range(args.rounds):
                began = time.thread_time()
                result = planner.solve(problem, budget, 0)
                spent = time.thread_time() - began
                if best is None or spent < best:
                    best, stats = spent, dict(result.stats)
            steps = int(stats["ant_steps"])
            cycles = " | ".join(f"{stats[key] / steps:.1f}" for key in CYCLES)
            calls = " | ".join(f"{stats[key] / steps:.4f}" for key in PER_STEP)
            print(
                f"| {name} | {problem.name} | {steps:,} | {stats['backtracks'] / steps:.1%} "
                f"| {cycles} | {calls} |",
                flush=True,
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
