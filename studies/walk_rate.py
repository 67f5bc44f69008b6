"""The bench's real-walk ratios without its assertion, to run in two checkouts in turn: the
figures `measured.walk_rate_ratio_*` (docs/aco.md, "What a step costs").

    python -m studies.walk_rate LABEL     # from each checkout's root, the checkouts in turn

Per colony, exactly `test_real_walk_rate_512_within_1_5x_of_20`'s measurement
(benchmarks/speed/test_colony_scaling.py: its problems, parameters and interleaved rounds):
the best rate of each size in M ant steps per thread second, their ratio and the ant steps at
512x512 (equal in two checkouts when their walks are the same).
"""

from __future__ import annotations

import sys

from antbench.planners.registry import make
from benchmarks.speed.test_colony_scaling import (
    COLONIES,
    LARGE_ITERATIONS,
    REAL_ROUNDS,
    STEPPING_BACK,
    _best_rates,
    _paper_20x20,
    _random_512,
)


def main(argv: list[str]) -> int:
    label = argv[0] if argv else "this checkout"
    small, large = _paper_20x20(), _random_512()
    for name in COLONIES:
        large_planner = make(name, iterations=LARGE_ITERATIONS[name], **STEPPING_BACK)
        pairs = ((make(name, **STEPPING_BACK), small), (large_planner, large))
        rates, results = _best_rates(pairs, REAL_ROUNDS)
        steps = int(results["512"].stats["ant_steps"])
        print(
            f"{label} {name}: 20x20 {rates['20x20'] / 1e6:.2f}, 512x512 {rates['512'] / 1e6:.2f} "
            f"M steps/s, ratio {rates['20x20'] / rates['512']:.2f}, {steps} steps at 512x512",
            flush=True,
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
