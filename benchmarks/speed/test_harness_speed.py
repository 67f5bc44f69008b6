"""Speed of the harness itself (pytest-benchmark; plain `pytest` does not collect this folder).

    pytest benchmarks/speed/test_harness_speed.py                       # measure
    pytest benchmarks/speed/test_harness_speed.py --benchmark-disable   # smoke test, small sizes

What it measures: the harness's own cost per trial beside the planner's time (in process and
through an isolated worker), the store's cost per committed row, trials per second on the default
suite with 1 and 2 workers, and a synthetic suite of trivial trials (10,000 when measuring) with
its run time and file size. Figures and conditions: docs/harness.md.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import pytest

PLUGINS = Path(__file__).resolve().parents[2] / "tests" / "plugins"
sys.path.insert(0, str(PLUGINS))
from harness_support import load_trusted, parse_trusted, use_plugins  # noqa: E402

from antbench.benchmarks import run_suite  # noqa: E402
from antbench.benchmarks.execute import run_trial  # noqa: E402
from antbench.benchmarks.pool import IsolatedRunner  # noqa: E402
from antbench.benchmarks.suite import packaged_suites  # noqa: E402
from antbench.results.store import ResultStore  # noqa: E402

use_plugins()

OPEN = """
[[maps]]
grid = ["........", "........", "........", "........"]
name = "open"
start = [0, 0]
goal = [3, 7]
[[planners]]
planner = "misbehaving:SeededStraight"
"""
ENV = {"antbench_version": "speed", "host": "h", "cpu": "c"}


def synthetic(seeds: int):
    """`seeds` trivial trials: a stochastic planner runs once per seed (a deterministic one would
    run once in all, its row standing for every seed)."""
    suite = parse_trusted(f'name = "synthetic"\nseeds = {seeds}\n' + OPEN)
    assert len(suite.trials()) == seeds
    return suite


def test_in_process_cost_per_trial(benchmark):
    """run_trial on a trivial planner: nearly all of it is the harness (build, time, measure)."""
    (trial,) = synthetic(1).trials()
    run_trial(trial)  # warm: imports, compiled code
    row = benchmark(run_trial, trial)
    benchmark.extra_info["planner_solve_s"] = row["metrics"]["runtime_s"]
    assert row["success"] == 1


def test_isolated_round_trip_per_trial(benchmark):
    """The same trial through a worker process: pickling, the pipe, the timeout watch."""
    (trial,) = synthetic(1).trials()
    runner = IsolatedRunner()
    try:
        runner.run(trial)  # start the worker
        row = benchmark(runner.run, trial)
    finally:
        runner.close()
    benchmark.extra_info["planner_solve_s"] = row["metrics"]["runtime_s"]
    assert row["success"] == 1


def test_store_commit_per_row(benchmark, tmp_path):
    suite = synthetic(1)
    (trial,) = suite.trials()
    row = run_trial(trial)
    counter = iter(range(10**9))
    with ResultStore(tmp_path / "r.db") as store:
        run_id = store.begin_run(suite, ENV, backend="local", workers=1, planned=1, skipped=0)

        def commit() -> None:
            store.add_trial(run_id, {**row, "trial_key": f"k{next(counter)}"})

        benchmark(commit)


def _run_into_store(suite, trials, path: Path, workers: int) -> float:
    """What `antbench run` does with a read suite (`run_suite`): the store's checks, the run's
    row, workers -> one writer -> the file."""
    started = time.perf_counter()
    summary = run_suite(suite, path, trials=trials, workers=workers, progress=False, log=None)
    assert summary.trials_run == len(trials)
    return time.perf_counter() - started


@pytest.mark.parametrize("workers", [1, 2])
def test_synthetic_suite(benchmark, tmp_path, workers):
    """10,000 trivial trials (300 in smoke mode) through workers into a results file."""
    count = 300 if benchmark.disabled else 10_000
    suite = synthetic(count)
    trials = suite.trials()
    paths = iter(tmp_path / f"r{i}.db" for i in range(1000))
    last: dict[str, Path] = {}

    def once() -> float:
        last["path"] = next(paths)
        return _run_into_store(suite, trials, last["path"], workers)

    seconds = benchmark.pedantic(once, rounds=1, iterations=1)
    size = last["path"].stat().st_size
    benchmark.extra_info.update(
        trials=count, seconds=seconds, trials_per_s=count / seconds, file_mb=size / 1e6
    )
    assert size > 0


@pytest.mark.parametrize("workers", [1, 2])
def test_default_suite_throughput(benchmark, tmp_path, workers):
    """The default suite's trials per second (its first 8 trials in smoke mode)."""
    suite = load_trusted(packaged_suites()["default"])
    trials = suite.trials()
    if benchmark.disabled:
        trials = trials[:8]
    paths = iter(tmp_path / f"d{i}.db" for i in range(1000))
    seconds = benchmark.pedantic(
        lambda: _run_into_store(suite, trials, next(paths), workers), rounds=1, iterations=1
    )
    benchmark.extra_info.update(
        trials=len(trials), seconds=seconds, trials_per_s=len(trials) / seconds
    )


# -- an 80-trial suite of A* and the classic colony (issue 14) ------------------------------------
MIXED = """
name = "mixed"
seeds = 19
timeout = 60
[[maps]]
preset = "paper-style-20a"
[[maps]]
preset = "paper-style-20b"
[[maps]]
preset = "trap-20"
[[maps]]
preset = "random-50"
[[planners]]
planner = "aco-classic"
[[planners]]
planner = "astar"
"""


def mixed_trials() -> list:
    """76 ACO trials (4 maps x 19 seeds) and 4 A* trials (deterministic: once per problem)."""
    trials = parse_trusted(MIXED).trials()
    assert len(trials) == 80
    return trials


def test_mixed_suite_cost_per_trial_beyond_runtime(benchmark):
    """Each trial through one warm worker: the call's wall time minus the trial's `runtime_s`
    and `setup_s` (the warm-up: 0 for A*, warmed by the fork server; 1-2 ms for the colony's first
    trial). Target: under 2 ms."""
    import statistics

    trials = mixed_trials()
    if benchmark.disabled:
        trials = trials[::8]
    runner = IsolatedRunner()
    costs: list[float] = []
    try:
        for first in {t.planner_label: t for t in trials}.values():
            runner.run(first)  # the workers' start (one per label) is not a trial's cost

        def all_trials() -> None:
            costs.clear()
            for trial in trials:
                started = time.perf_counter()
                row = runner.run(trial)
                wall = time.perf_counter() - started
                metrics = row["metrics"]
                costs.append(wall - metrics["runtime_s"] - (metrics.get("setup_s") or 0.0))

        benchmark.pedantic(all_trials, rounds=1 if benchmark.disabled else 3, iterations=1)
    finally:
        runner.close()
    benchmark.extra_info.update(
        trials=len(trials),
        median_cost_ms=1e3 * statistics.median(costs),
        mean_cost_ms=1e3 * statistics.mean(costs),
    )


@pytest.mark.parametrize("workers", [1, 2])
def test_mixed_suite_through_workers(benchmark, tmp_path, workers):
    """The 80 trials into a results file, worker start-up included (1 against 2 workers; the
    target is 1.7x on a quiet machine)."""
    suite = parse_trusted(MIXED)
    trials = mixed_trials()
    if benchmark.disabled:
        trials = trials[::8]
    paths = iter(tmp_path / f"m{i}.db" for i in range(1000))
    seconds = benchmark.pedantic(
        lambda: _run_into_store(suite, trials, next(paths), workers),
        rounds=1 if benchmark.disabled else 3,
        iterations=1,
    )
    benchmark.extra_info.update(trials=len(trials), seconds=seconds)
