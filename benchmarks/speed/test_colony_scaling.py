"""Each colony's ant-step rate on a 20x20 map and on a 512x512 one, in one run (issue 23).

    pytest benchmarks/speed/test_colony_scaling.py                       # measure, assert the ratio
    pytest benchmarks/speed/test_colony_scaling.py --benchmark-disable   # smoke test (CI)

Two measurements, each the ratio (20x20 rate / 512x512 rate) that must be at most 1.5 when timed:

- `test_real_walk_rate_512_within_1_5x_of_20`, the done-when's: a colony's rate in a real run at
  each size, at its scaled defaults (`budget_rule="scaled"`, planners/aco/scaling.py, the scale
  suite's parameters): paper-style-20a at the rule's 200 iterations, against a generated random
  512x512 map (density 0.2, corner to corner) at the iterations that the 5 s a comparison gives
  it there (`scaling.time_budget`) runs on the development VM (`LARGE_ITERATIONS`, measured by
  `python -m studies.walk_budget`), not a run of a few iterations that is almost all first visits.
  A fixed count, not the 5 s clock, so that a loaded machine does not shorten the large run (and
  raise its share of first visits) and two checkouts run the same walks. Every colony steps back
  at a dead end (`dead_end="backtrack"`, the modified colony's default), so that its walks are
  real walks and not deaths a few steps from the start; the modified colony's stages follow the
  budget (`stage_clock="budget"`, as in the scale suite; with no time budget the same as its
  iterations).
- `test_embedded_map_rate_512_within_1_5x_of_20`: the 512x512 map is paper-style-20a in its
  top-left corner with every other cell blocked, so the ants walk exactly the walks of the 20x20
  map (asserted) and the two rates differ only by what the map's size costs a solve besides its
  walks (setup, passes over the map, the field for the report). It isolates setup, not memory.

The rate is ant steps per second of thread time of a whole `solve` after a warm-up solve on each
map (no import, cache load or compile). The real walks are judged on the median of the ratios of
`REAL_ROUNDS` rounds, each a 512x512 solve between two halves of `SMALL_SECONDS` of repeated
20x20 solves (one of those takes a few milliseconds, and the VM's pace drifts: `real_rounds`),
every round in extra_info; the embedded map on the best of its interleaved rounds.

An ant step is the kernel's `ant_steps`: every move of an ant from one cell to a neighbour, a step
back at a dead end included (it is work the colony does: the walk re-reads the cell it returns
to); a dead end that ends the walk, and the choice that finds no open move before a step back,
are not steps of their own. The two maps' mixes of steps differ (steps back 0-19% of the steps
at 512x512, 0-14% on paper-style-20a); `python -m studies.walk_phases` gives each mix and splits
a step's time into its phases (docs/aco.md, "What a step costs", with the ratios measured:
`measured.walk_rate_ratio_*`). With `--benchmark-disable` one short round of each checks that
the runs work (a few seconds in all). Figures: docs/aco.md, "Scale".
"""

from __future__ import annotations

import time

import numpy as np
import pytest

from antbench.maps.generators import generate
from antbench.maps.grid import GridMap
from antbench.maps.presets import load
from antbench.planners.api import Budget, Problem
from antbench.planners.registry import make

COLONIES = ("aco-classic", "aco-modified", "aco-mmas", "aco-acs")
MAX_RATIO = 1.5  # issue 23: the rate at 512x512 within 1.5x of the 20x20 rate
ROUNDS = 7  # interleaved rounds when timing the embedded map (the best of each size counts)
REAL_ROUNDS = 5  # the same for the real walks, judged on the median of the rounds' ratios
SMALL_SECONDS = 1.0  # a round's 20x20 rate: repeated solves of this thread time, around its 512
LARGE = 512
# the real 512x512 map: generate("random", ...) with these, corner to corner
RANDOM_512 = {"height": LARGE, "width": LARGE, "seed": 1001, "density": 0.2}
# the scaled defaults the bench runs each colony at (the scale suite's parameters, every colony
# stepping back)
SCALED = {"budget_rule": "scaled", "dead_end": "backtrack"}
OWN = {"aco-modified": {"stage_clock": "budget"}}
# iterations at 512x512: what the scaled rule's 5 s budget runs there with seed 0 on the
# development VM, rounded (`python -m studies.walk_budget`: docs/aco.md, "What a step costs")
LARGE_ITERATIONS = {"aco-classic": 900, "aco-modified": 400, "aco-mmas": 160, "aco-acs": 3500}


def _timed_solve(planner, problem: Problem, budget: Budget | None = None) -> tuple[float, object]:
    began = time.thread_time()
    result = planner.solve(problem, budget or Budget(), 0)
    return time.thread_time() - began, result


def _paper_20x20() -> Problem:
    small = load("paper-style-20a")
    return Problem(small.map, small.default_start, small.default_goal, name="20x20")


def _random_512() -> Problem:
    loaded = generate("random", **RANDOM_512)
    return Problem(loaded.map, loaded.default_start, loaded.default_goal, name="512")


def _best_rates(pairs, rounds: int) -> tuple[dict[str, float], dict[str, object]]:
    """The best rate (ant steps per thread second) of each (planner, problem), interleaved."""
    for planner, problem in pairs:  # warm-up: the kernel loaded, the per-map tables cached
        planner.solve(problem, Budget(), 0)
    best = {problem.name: 0.0 for _planner, problem in pairs}
    results = {}
    for _ in range(rounds):
        for planner, problem in pairs:
            seconds, results[problem.name] = _timed_solve(planner, problem)
            rate = results[problem.name].stats["ant_steps"] / seconds
            best[problem.name] = max(best[problem.name], rate)
    return best, results


def real_planner(name: str):
    """The colony at its scaled defaults, as the bench runs it at both sizes."""
    return make(name, **SCALED, **OWN.get(name, {}))


def _small_rate(planner, small: Problem, seconds: float) -> tuple[float, float, object]:
    """Solves of `small` repeated until they took `seconds` of thread time (at least one): their
    ant steps, thread seconds and last result."""
    steps = spent = 0.0
    result = None
    while result is None or spent < seconds:
        took, result = _timed_solve(planner, small)
        steps, spent = steps + result.stats["ant_steps"], spent + took
    return steps, spent, result


def real_rounds(
    name: str, rounds: int, large_iterations: int, small_seconds: float
) -> tuple[list[dict[str, float]], dict[str, object]]:
    """Each round's rate (ant steps per thread second) at 20x20 and at 512x512 and their ratio,
    and each size's last result. A round is 20x20 solves of `small_seconds` / 2, the 512x512
    solve, and 20x20 solves of `small_seconds` / 2 again: its 20x20 rate is that of both halves,
    so that the machine's pace drifting during the large solve (this VM's rate moves up to 2x
    from minute to minute) weighs on both sizes alike."""
    planner = real_planner(name)
    small, large = _paper_20x20(), _random_512()
    large_budget = Budget(iterations=large_iterations)
    planner.solve(small, Budget(), 0)  # warm-up: the kernel loaded, the per-map tables cached
    planner.solve(large, Budget(iterations=1), 0)
    out, results = [], {}
    for _ in range(rounds):
        steps, spent, _result = _small_rate(planner, small, small_seconds / 2)
        took, results["512"] = _timed_solve(planner, large, large_budget)
        more_steps, more_spent, results["20x20"] = _small_rate(planner, small, small_seconds / 2)
        rates = {
            "20x20": (steps + more_steps) / (spent + more_spent),
            "512": results["512"].stats["ant_steps"] / took,
        }
        out.append(dict(rates, ratio=rates["20x20"] / rates["512"]))
    return out, results


def median_rates(rounds: list[dict[str, float]]) -> dict[str, float]:
    """The median over the rounds of each size's rate and of the rounds' ratios (the ratio is
    what the bench judges)."""
    return {key: float(np.median([r[key] for r in rounds])) for key in ("20x20", "512", "ratio")}


def _record(benchmark, name: str, rates: dict[str, float], steps: dict[str, int]) -> None:
    """extra_info and the assertion: the ratio given in `rates`, else that of its two rates."""
    ratio = rates.get("ratio", rates["20x20"] / rates["512"])
    benchmark.extra_info.update(
        ant_steps_20x20=steps["20x20"],
        ant_steps_512=steps["512"],
        rate_20x20_M_per_s=rates["20x20"] / 1e6,
        rate_512_M_per_s=rates["512"] / 1e6,
        ratio=ratio,
    )
    if not benchmark.disabled:
        assert ratio <= MAX_RATIO, (
            f"{name}: {rates['20x20'] / 1e6:.1f} M steps/s at 20x20, {rates['512'] / 1e6:.1f} at "
            f"512x512 (medians): ratio {ratio:.2f} > {MAX_RATIO}"
        )


@pytest.mark.benchmark(group="colony-scaling")
@pytest.mark.parametrize("name", COLONIES)
def test_real_walk_rate_512_within_1_5x_of_20(benchmark, name):
    timed = not benchmark.disabled
    iterations = LARGE_ITERATIONS[name] if timed else 1
    rounds, results = real_rounds(
        name, REAL_ROUNDS if timed else 1, iterations, SMALL_SECONDS if timed else 0.0
    )
    steps = {key: int(result.stats["ant_steps"]) for key, result in results.items()}
    assert int(results["512"].stats["iterations_run"]) == iterations
    walks = iterations * 25
    # real walks: on average at least the 511 moves from corner to corner, not deaths near the start
    assert steps["512"] >= (LARGE - 1) * walks, f"{name}: {steps['512']} steps in {walks} walks"
    benchmark.extra_info.update(
        iterations_512=iterations,
        rounds=[
            {"20x20_M_per_s": r["20x20"] / 1e6, "512_M_per_s": r["512"] / 1e6, "ratio": r["ratio"]}
            for r in rounds
        ],
    )
    # the benchmark's own time: one 20x20 solve (a 512x512 one would add seconds; the rates are
    # the rounds')
    small = _paper_20x20()
    benchmark.pedantic(real_planner(name).solve, args=(small, Budget(), 0), rounds=1, iterations=1)
    _record(benchmark, name, median_rates(rounds), steps)


def _embedded_512() -> Problem:
    """paper-style-20a in the top-left corner of a 512x512 map, every other cell blocked."""
    small = load("paper-style-20a")
    blocked = np.ones((LARGE, LARGE), dtype=bool)
    h, w = small.map.shape
    blocked[:h, :w] = small.map.blocked
    grid = GridMap(blocked, motion=small.map.motion, name="paper-style-20a-in-512")
    return Problem(grid, small.default_start, small.default_goal, name="512")


@pytest.mark.benchmark(group="colony-scaling-embedded")
@pytest.mark.parametrize("name", COLONIES)
def test_embedded_map_rate_512_within_1_5x_of_20(benchmark, name):
    planner = make(name)
    small, large = _paper_20x20(), _embedded_512()
    pairs = ((planner, small), (planner, large))
    rates, results = _best_rates(pairs, 1 if benchmark.disabled else ROUNDS)
    steps = {key: int(result.stats["ant_steps"]) for key, result in results.items()}
    assert steps["512"] == steps["20x20"], "the embedded map must give the same walks"
    np.testing.assert_array_equal(results["512"].path, results["20x20"].path)
    benchmark.pedantic(planner.solve, args=(large, Budget(), 0), rounds=1, iterations=1)
    _record(benchmark, name, rates, steps)


@pytest.mark.benchmark(group="colony-setup")
@pytest.mark.parametrize("name", COLONIES)
def test_setup_of_a_one_ant_solve(benchmark, name):
    """A 1-ant, 1-iteration solve on the 20x20 map and on the embedded 512x512 one (the same
    walk): what a solve costs besides its walks (docs/aco.md, "Scale"). No target; extra_info
    has both."""
    planner = make(name, ants=1, iterations=1)
    small, large = _paper_20x20(), _embedded_512()
    best = {}
    for problem in (small, large):
        planner.solve(problem, Budget(), 0)
        best[problem.name] = min(_timed_solve(planner, problem)[0] for _ in range(3))
    benchmark.pedantic(planner.solve, args=(large, Budget(), 0), rounds=1, iterations=1)
    benchmark.extra_info.update(ms_20x20=1e3 * best["20x20"], ms_512=1e3 * best["512"])
