"""The harness prepares each planner for its query before the timed solve (docs/contract.md,
"Preparation"): what a planner builds per map is outside `runtime_s` in every trial, not only in
the trials after a worker's first, and a prepare that fails, hangs or crashes is that trial's
recorded failure."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent / "plugins"))
from harness_support import OPEN_MAP, WALL_MAP, flat, parse_trusted, use_plugins

from antbench.benchmarks.pool import IsolatedRunner, run_local
from antbench.benchmarks.sequence import PREPARE, Query, run_sequence
from antbench.maps.generators import generate
from antbench.planners.api import Budget, Problem
from antbench.planners.registry import make

use_plugins()


def _suite(planners: str, seeds: str = "2", extra: str = "") -> str:
    return (
        f'name = "prepare"\nseeds = {seeds}\ntimeout = 3\n{extra}' + WALL_MAP + OPEN_MAP + planners
    )


def _planner(cls: str, label: str, extra: str = "") -> str:
    return f'[[planners]]\nplanner = "misbehaving:{cls}"\nlabel = "{label}"\n{extra}'


def test_prepare_runs_before_every_solve_and_its_seconds_are_setup_not_runtime():
    (trial, *_rest) = parse_trusted(_suite(_planner("Preparing", "preparing"))).trials()
    runner = IsolatedRunner()
    try:
        rows = [flat(runner.run(trial)) for _ in range(3)]
    finally:
        runner.close()
    # one worker: the planner saw a prepare of this map before each of its three solves
    assert len({r["worker"] for r in rows}) == 1
    assert [r["status"] for r in rows] == ["solved"] * 3
    prepared = [r["stats_json"] for r in rows]
    assert [f'{{"prepared": {n}}}' for n in (1, 2, 3)] == prepared
    # each prepare sleeps 0.2 s: its time is in setup_s (warm-up included in the first), and
    # none of it in runtime_s
    assert all(r["setup_s"] >= 0.2 for r in rows)
    assert all(r["runtime_s"] < r["setup_s"] for r in rows)


def test_a_planner_without_prepare_records_no_setup_once_warm():
    good = parse_trusted(_suite(_planner("SeededGood", "good"))).trials()[:2]
    runner = IsolatedRunner()
    try:
        rows = [flat(runner.run(t)) for t in good]
    finally:
        runner.close()
    assert rows[0]["setup_s"] > 0 and rows[1]["setup_s"] == 0.0


@pytest.fixture(scope="module")
def failing_rows():
    text = _suite(
        _planner("PrepareRaiser", "raiser")
        + _planner("PrepareHanger", "hanger")
        + _planner("PrepareSuicide", "suicide")
        + _planner("Good", "good")
    )
    suite = parse_trusted(text)
    rows: list[dict] = []
    run_local(suite.trials(), lambda row: rows.append(flat(row)), workers=2)
    return suite, rows


def _labelled(rows: list[dict], label: str) -> list[dict]:
    found = [r for r in rows if r["planner_label"] == label]
    assert len(found) == 2  # two maps; each planner is deterministic, one run per map
    return found


def test_a_failing_prepare_is_its_trials_failure_and_nobody_elses(failing_rows):
    suite, rows = failing_rows
    assert sorted(r["trial_key"] for r in rows) == sorted(t.key for t in suite.trials())
    for row in _labelled(rows, "raiser"):
        assert row["status"] == "error" and "runtime_s" not in row
        assert "prepare() (before the timed solve) raised" in row["error"]
        assert "deliberate failure inside prepare" in row["error"]
    for row in _labelled(rows, "hanger"):
        assert row["status"] == "timeout" and "prepare()" in row["error"] and "3 s" in row["error"]
        assert row["setup_s"] >= 3.0 and "runtime_s" not in row
    for row in _labelled(rows, "suicide"):
        assert row["status"] == "crashed" and "during the planner's prepare()" in row["error"]
    assert all(r["status"] == "solved" for r in _labelled(rows, "good"))


def test_the_sequence_names_the_prepare_step_when_it_fails():
    from misbehaving import PrepareRaiser

    grid = generate("random", height=8, width=8, seed=3, density=0.0).map
    outcome = run_sequence(PrepareRaiser(), Query(grid, (0, 0), (7, 7), 7.0 * 2**0.5), Budget(), 0)
    assert outcome.failed_at == PREPARE and outcome.timing is None
    assert "deliberate failure inside prepare" in outcome.error_text


def test_astar_searches_a_graph_the_harness_had_it_build_first():
    """A* on a map no process has seen: its first trial's graph comes from the cache (built in
    prepare, inside setup_s), so its runtime is the search alone, as in every later trial."""
    extra = (
        '[[maps]]\ngenerator = "random"\nheight = 61\nwidth = 67\nseeds = [4242]\n'
        "params = { density = 0.2 }\n"
    )
    text = 'name = "a"\nseeds = 1\ntimeout = 30\n' + extra + '[[planners]]\nplanner = "astar"\n'
    (trial,) = parse_trusted(text).trials()
    runner = IsolatedRunner()
    try:
        first = flat(runner.run(trial))
    finally:
        runner.close()
    assert first["status"] in ("solved", "infeasible")
    assert (
        '"graph_cached": 1' in first["stats_json"] and '"graph_build_s": 0.0' in first["stats_json"]
    )


def test_a_colony_solve_after_prepare_builds_no_table():
    from antbench.planners.aco import setup_cache

    loaded = generate("random", height=37, width=41, seed=77, density=0.2)
    problem = Problem(loaded.map, loaded.default_start, loaded.default_goal)
    tiny = generate("random", height=5, width=5, seed=1, density=0.0)
    for name in ("aco-classic", "aco-modified", "aco-mmas", "aco-acs"):
        planner = make(name)
        # the warm-up the harness runs first (it loads the kernel on a map of its own)
        planner.solve(Problem(tiny.map, (0, 0), (4, 4)), Budget(iterations=1), 0)
        planner.prepare(problem)
        misses = setup_cache.info().misses
        planner.solve(problem, Budget(iterations=2), 0)
        assert setup_cache.info().misses == misses, name
