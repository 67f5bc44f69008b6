"""Each colony's ant-step rate on a 20x20 map and on a 512x512 one, in one run (issue 23).

    pytest benchmarks/speed/test_colony_scaling.py                       # measure, assert the ratio
    pytest benchmarks/speed/test_colony_scaling.py --benchmark-disable   # smoke test (CI)

The 512x512 map is paper-style-20a in its top-left corner with every other cell blocked: the
ants walk exactly the walks of the 20x20 map (the same seed gives the same steps, asserted), so
the two rates differ only by what the map's size costs a solve: its setup, the passes over the
map, the field for the report, the memory its arrays span. Each colony at its defaults (25 ants
x 200 iterations); the rate is ant steps per second of thread time of a whole `solve` after a
warm-up solve on each map (no import, cache load or compile), the best of interleaved rounds.
With timing enabled the ratio (20x20 rate / 512x512 rate) must be at most 1.5; with
`--benchmark-disable` one round of each checks that the walks agree (a few seconds in all).
Rates on a random 512x512 map, where the walks themselves differ: docs/aco.md, "Scale".
"""

from __future__ import annotations

import time

import numpy as np
import pytest

from antbench.maps.grid import GridMap
from antbench.maps.presets import load
from antbench.planners.api import Budget, Problem
from antbench.planners.registry import make

COLONIES = ("aco-classic", "aco-modified", "aco-mmas", "aco-acs")
MAX_RATIO = 1.5  # issue 23: the rate at 512x512 within 1.5x of the 20x20 rate
ROUNDS = 7  # interleaved rounds when timing (the best of each size counts)
LARGE = 512


def _problems() -> tuple[Problem, Problem]:
    small = load("paper-style-20a")
    blocked = np.ones((LARGE, LARGE), dtype=bool)
    h, w = small.map.shape
    blocked[:h, :w] = small.map.blocked
    grid = GridMap(blocked, motion=small.map.motion, name="paper-style-20a-in-512")
    start, goal = small.default_start, small.default_goal
    return Problem(small.map, start, goal, name="20x20"), Problem(grid, start, goal, name="512")


def _timed_solve(planner, problem: Problem) -> tuple[float, object]:
    began = time.thread_time()
    result = planner.solve(problem, Budget(), 0)
    return time.thread_time() - began, result


@pytest.mark.benchmark(group="colony-scaling")
@pytest.mark.parametrize("name", COLONIES)
def test_ant_step_rate_512_within_1_5x_of_20(benchmark, name):
    planner = make(name)
    small, large = _problems()
    for problem in (small, large):  # warm-up: the kernel loaded, the per-map tables cached
        planner.solve(problem, Budget(), 0)
    rounds = 1 if benchmark.disabled else ROUNDS
    best = {"20x20": np.inf, "512": np.inf}
    results = {}
    for _ in range(rounds):
        for problem in (small, large):
            seconds, results[problem.name] = _timed_solve(planner, problem)
            best[problem.name] = min(best[problem.name], seconds)
    steps = results["20x20"].stats["ant_steps"]
    assert results["512"].stats["ant_steps"] == steps, "the embedded map must give the same walks"
    np.testing.assert_array_equal(results["512"].path, results["20x20"].path)
    benchmark.pedantic(planner.solve, args=(large, Budget(), 0), rounds=1, iterations=1)
    rate_small, rate_large = steps / best["20x20"], steps / best["512"]
    ratio = rate_small / rate_large
    benchmark.extra_info.update(
        ant_steps=steps,
        rate_20x20_M_per_s=rate_small / 1e6,
        rate_512_M_per_s=rate_large / 1e6,
        ratio=ratio,
    )
    if not benchmark.disabled:
        assert ratio <= MAX_RATIO, (
            f"{name}: {rate_small / 1e6:.1f} M steps/s at 20x20, {rate_large / 1e6:.1f} at "
            f"512x512: ratio {ratio:.2f} > {MAX_RATIO}"
        )


@pytest.mark.benchmark(group="colony-setup")
@pytest.mark.parametrize("name", COLONIES)
def test_setup_of_a_one_ant_solve(benchmark, name):
    """A 1-ant, 1-iteration solve on the 20x20 map and on the 512x512 one (the same walk): what a
    solve costs besides its walks (docs/aco.md, "Scale"). No target; extra_info has both."""
    planner = make(name, ants=1, iterations=1)
    small, large = _problems()
    best = {}
    for problem in (small, large):
        planner.solve(problem, Budget(), 0)
        best[problem.name] = min(_timed_solve(planner, problem)[0] for _ in range(3))
    benchmark.pedantic(planner.solve, args=(large, Budget(), 0), rounds=1, iterations=1)
    benchmark.extra_info.update(ms_20x20=1e3 * best["20x20"], ms_512=1e3 * best["512"])
