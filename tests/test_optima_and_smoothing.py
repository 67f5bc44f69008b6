"""The any-angle optimum and the smoothing step in the harness: suite reading, judging, the store.

`gap` is against the any-angle optimum for a continuous planner and against the grid optimum for a
grid planner, both gaps are kept for every trial, an unknown optimum leaves its gaps out (never a
number against the other one), and a suite's `postprocess` adds smoothed metrics beside the raw
ones without changing the keys of suites that do not use it.
"""

from __future__ import annotations

import json
import sqlite3
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent / "plugins"))
from harness_support import WALL_MAP, flat, rows, use_plugins, write_suite

from antbench.benchmarks.errors import SuiteError
from antbench.benchmarks.execute import run_trial
from antbench.benchmarks.judge import judge
from antbench.benchmarks.suite import parse_suite
from antbench.maps import presets
from antbench.maps.anyangle import anyangle_optimum
from antbench.maps.grid import MotionModel
from antbench.maps.metrics import heading_changes, path_length
from antbench.maps.shortest import optimal_cost
from antbench.maps.smoothing import shortcut
from antbench.maps.validation import invalid_reason
from antbench.planners.api import Budget, Problem, Status
from antbench.planners.astar import AStar
from antbench.results.store import ResultStore

use_plugins()

ANTBENCH = str(Path(sys.executable).with_name("antbench"))
PLANNERS = """
[[planners]]
planner = "astar"

[[planners]]
planner = "rrtstar"
budget = { iterations = 600 }
"""


def trap_query():
    """trap-20 with its grid and any-angle optima, A*'s grid path and that path shortcut (a valid
    continuous path between the two optima)."""
    loaded = presets.load("trap-20")
    grid, start, goal = loaded.map, loaded.default_start, loaded.default_goal
    grid_cost = optimal_cost(grid, start, goal)
    anyangle = anyangle_optimum(grid, start, goal, grid_optimum=grid_cost).cost
    grid_path = AStar().solve(Problem(grid, start, goal), Budget(), 0).path
    return grid, start, goal, grid_cost, anyangle, grid_path, shortcut(grid, grid_path)


def test_suite_problems_carry_both_optima() -> None:
    suite = parse_suite('seeds = 1\n[[maps]]\npreset = "paper-style-20a"\n' + PLANNERS)
    (problem,) = suite.maps[0].problems
    loaded = presets.load("paper-style-20a")
    grid_cost = optimal_cost(loaded.map, loaded.default_start, loaded.default_goal)
    expected = anyangle_optimum(
        loaded.map, loaded.default_start, loaded.default_goal, grid_optimum=grid_cost
    )
    assert problem.optimal_cost == grid_cost
    assert problem.anyangle_cost == expected.cost < grid_cost
    assert problem.anyangle_note is None
    assert {t.anyangle_cost for t in suite.trials()} == {expected.cost}


def test_postprocess_is_read_at_suite_and_planner_level_and_keys_only_change_with_it() -> None:
    body = 'seeds = 1\n[[maps]]\npreset = "trap-20"\n' + PLANNERS
    plain = parse_suite(body)
    off = parse_suite("postprocess = false\n" + body)
    on = parse_suite('postprocess = "shortcut"\n' + body)
    assert [t.key for t in plain.trials()] == [t.key for t in off.trials()]
    assert {t.postprocess for t in plain.trials()} == {None}
    assert {t.postprocess for t in on.trials()} == {"shortcut"}
    assert not {t.key for t in on.trials()} & {t.key for t in plain.trials()}
    mixed = parse_suite(
        body.replace('planner = "astar"', 'planner = "astar"\npostprocess = "shortcut"')
    )
    assert [e.postprocess for e in mixed.planners] == ["shortcut", None]
    opted_out = parse_suite(
        'postprocess = "shortcut"\n'
        + body.replace('planner = "astar"', 'planner = "astar"\npostprocess = false')
    )
    assert [e.postprocess for e in opted_out.planners] == [None, "shortcut"]


@pytest.mark.parametrize(
    ("line", "message"),
    [
        (
            'postprocess = "shortcu"',
            "postprocess = 'shortcu': must be False or 'shortcut'; did you",
        ),
        ("postprocess = true", "postprocess = True: must be False or 'shortcut'"),
    ],
)
def test_a_bad_postprocess_is_named(line: str, message: str) -> None:
    with pytest.raises(SuiteError, match=message):
        parse_suite(line + '\n[[maps]]\npreset = "trap-20"\n' + PLANNERS)
    with pytest.raises(SuiteError, match="planners\\[0\\]." + message):
        parse_suite(
            '[[maps]]\npreset = "trap-20"\n' + PLANNERS.replace('"astar"', f'"astar"\n{line}', 1)
        )


def test_gap_is_against_the_planners_own_optimum_and_both_gaps_are_kept() -> None:
    grid, start, goal, grid_cost, anyangle, grid_path, continuous_path = trap_query()
    length = path_length(continuous_path)
    assert anyangle < length < grid_cost
    common = {"optimal_cost": grid_cost, "anyangle_cost": anyangle, "solved": True}
    as_grid = judge(grid, start, goal, path=grid_path, continuous=False, **common).metrics
    as_cont = judge(grid, start, goal, path=continuous_path, continuous=True, **common).metrics
    assert as_grid["gap"] == as_grid["gap_grid"] == pytest.approx(0.0, abs=1e-12)
    assert as_grid["gap_anyangle"] == pytest.approx(grid_cost / anyangle - 1)
    assert as_cont["gap"] == as_cont["gap_anyangle"] == pytest.approx(length / anyangle - 1)
    assert as_cont["gap_grid"] == pytest.approx(length / grid_cost - 1) and as_cont["gap_grid"] < 0
    assert as_cont["gap"] > 0


def test_an_unknown_anyangle_optimum_leaves_the_continuous_gap_out() -> None:
    grid, start, goal, grid_cost, _, _, path = trap_query()
    args = {"optimal_cost": grid_cost, "path": path, "solved": True}
    metrics = judge(grid, start, goal, continuous=True, anyangle_cost=None, **args).metrics
    assert "gap" not in metrics and "gap_anyangle" not in metrics
    assert metrics["gap_grid"] < 0 and "length" in metrics


def test_rrtstar_is_never_shorter_than_the_anyangle_optimum() -> None:
    """Over 10 seeds on three maps under both corner rules: every valid RRT* path's gap against the
    any-angle optimum is >= 0, while many beat the grid optimum (the old, negative gap)."""
    from antbench.planners.ompl_planners import RRTStar

    gaps, grid_gaps = [], []
    for name in ("paper-style-20a", "trap-20", "random-50"):
        loaded = presets.load(name)
        for motion in (MotionModel(8, False), MotionModel(8, True)):
            grid = loaded.map.with_motion(motion)
            start, goal = loaded.default_start, loaded.default_goal
            grid_cost = optimal_cost(grid, start, goal)
            anyangle = anyangle_optimum(grid, start, goal, grid_optimum=grid_cost).cost
            for seed in range(10):
                result = RRTStar().solve(Problem(grid, start, goal), Budget(iterations=1500), seed)
                if result.status is not Status.SOLVED:
                    continue
                metrics = judge(
                    grid, start, goal, optimal_cost=grid_cost, anyangle_cost=anyangle,
                    path=result.path, solved=True, continuous=True,
                ).metrics  # fmt: skip
                gaps.append(metrics["gap"])
                grid_gaps.append(metrics["gap_grid"])
    assert len(gaps) >= 40
    assert min(gaps) >= -1e-12
    assert sum(g < 0 for g in grid_gaps) >= len(grid_gaps) // 2


@pytest.mark.parametrize("motion", [MotionModel(8, False), MotionModel(8, True)])
def test_shortcut_keeps_the_ends_stays_valid_and_never_grows(motion: MotionModel) -> None:
    for name in presets.names():
        loaded = presets.load(name)
        grid = loaded.map.with_motion(motion)
        start, goal = loaded.default_start, loaded.default_goal
        path = AStar().solve(Problem(grid, start, goal), Budget(), 0).path
        smooth = shortcut(grid, path)
        assert invalid_reason(grid, smooth, start, goal, grid_moves=False) is None, name
        assert path_length(smooth) <= path_length(path) + 1e-12
        assert np.count_nonzero(heading_changes(smooth)) <= np.count_nonzero(heading_changes(path))
        # only points of the path, in their order
        index = [int(np.flatnonzero((path == p).all(axis=1))[0]) for p in smooth]
        assert index == sorted(index) and index[0] == 0 and index[-1] == len(path) - 1
        assert np.array_equal(shortcut(grid, path), smooth)  # deterministic
        anyangle = anyangle_optimum(
            grid, start, goal, grid_optimum=optimal_cost(grid, start, goal)
        ).cost
        assert path_length(smooth) >= anyangle - 1e-9


def test_smoothed_metrics_sit_beside_the_raw_ones() -> None:
    grid, start, goal, grid_cost, anyangle, path, _ = trap_query()
    common = {"optimal_cost": grid_cost, "anyangle_cost": anyangle, "path": path, "solved": True}
    raw = judge(grid, start, goal, continuous=False, **common).metrics
    smooth = judge(grid, start, goal, continuous=False, postprocess="shortcut", **common).metrics
    assert not {k for k in raw if k.endswith("_smoothed")}
    assert {k: v for k, v in smooth.items() if not k.endswith("_smoothed")} == raw
    expected = shortcut(grid, path)
    assert smooth["length_smoothed"] == pytest.approx(path_length(expected))
    assert smooth["length_smoothed"] < raw["length"]
    assert smooth["turns_smoothed"] == np.count_nonzero(heading_changes(expected)) < raw["turns"]
    assert smooth["gap_smoothed"] == pytest.approx(smooth["length_smoothed"] / anyangle - 1)
    invalid = judge(
        grid, start, goal, continuous=False, postprocess="shortcut",
        **{**common, "path": np.array([start, goal], dtype=float)},
    ).metrics  # fmt: skip
    assert "length_smoothed" not in invalid


def test_a_smoothed_run_stores_both_optima_and_both_paths_measures(tmp_path: Path) -> None:
    suite = write_suite(tmp_path, 'seeds = 2\npostprocess = "shortcut"\n' + WALL_MAP + PLANNERS)
    db = tmp_path / "r.db"
    done = subprocess.run(
        [ANTBENCH, "run", str(suite), "-o", str(db), "--workers", "1"],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    stored = rows(db)
    # rrtstar for each of 2 seeds, astar once (it is deterministic)
    assert len(stored) == 3 and {r["postprocess"] for r in stored} == {"shortcut"}
    for row in stored:
        assert row["success"] == 1
        assert row["length_smoothed"] <= row["length"] + 1e-12
        assert row["gap_anyangle"] >= -1e-12 and row["gap_smoothed"] >= -1e-12
    conn = sqlite3.connect(db)
    ((grid_cost, anyangle, note),) = conn.execute(
        "SELECT optimal_cost, anyangle_cost, anyangle_note FROM problems"
    ).fetchall()
    conn.close()
    assert anyangle < grid_cost and note is None
    astar = next(r for r in stored if r["planner_label"] == "astar")
    assert astar["gap"] == astar["gap_grid"] == pytest.approx(0, abs=1e-12)


def test_a_worker_row_has_the_smoothed_metrics() -> None:
    body = '[[maps]]\npreset = "trap-20"\n' + PLANNERS
    suite = parse_suite('seeds = 1\npostprocess = "shortcut"\n' + body)
    row = flat(run_trial(suite.trials()[0]))
    assert row["postprocess"] == "shortcut" and row["length_smoothed"] < row["length"]


def test_an_older_store_gets_the_added_columns_when_resumed(tmp_path: Path) -> None:
    db = tmp_path / "old.db"
    with ResultStore(db):
        pass
    conn = sqlite3.connect(db)
    # (schema 5's `trials` is a view that always has `postprocess`: only the problems' can be
    # missing from a store this version writes into)
    for table, column in (("problems", "anyangle_cost"), ("problems", "anyangle_note")):
        conn.execute("DROP VIEW IF EXISTS trials_wide")
        conn.execute(f"ALTER TABLE {table} DROP COLUMN {column}")
    conn.commit()
    conn.close()
    with ResultStore(db) as store:
        assert "postprocess" in store.trial_columns
        suite = parse_suite("seeds = 1\n" + WALL_MAP + PLANNERS)
        store.begin_run(suite, {}, backend="local", workers=1, planned=2, skipped=0)
    conn = sqlite3.connect(db)
    (anyangle,) = conn.execute("SELECT anyangle_cost FROM problems").fetchone()
    conn.close()
    assert anyangle == suite.maps[0].problems[0].anyangle_cost


def test_plan_prints_the_anyangle_optimum_and_smooths_on_request() -> None:
    done = subprocess.run(
        [ANTBENCH, "plan", "trap-20", "--planner", "astar", "--postprocess", "shortcut", "--json"],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    assert report["anyangle_length"] < report["optimal_length"] and report["anyangle_note"] is None
    assert report["postprocess"] == "shortcut"
    assert report["metrics"]["length_smoothed"] <= report["metrics"]["length"]
    bad = subprocess.run(
        [ANTBENCH, "plan", "trap-20", "--planner", "astar", "--postprocess", "spline"],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert bad.returncode == 2 and bad.stdout == ""
    assert bad.stderr.strip().endswith("unknown --postprocess step 'spline' (steps: shortcut)")


def test_run_says_which_problems_have_no_anyangle_optimum(capsys) -> None:
    import dataclasses

    from antbench.benchmarks.running import warn_missing_optima

    suite = parse_suite('seeds = 1\n[[maps]]\npreset = "random-50"\n' + PLANNERS)
    warn_missing_optima(suite)
    assert capsys.readouterr().err == ""
    (problem,) = suite.maps[0].problems
    note = "not computed: the search passed its limit of 10 steps"
    skipped = dataclasses.replace(problem, anyangle_cost=None, anyangle_note=note)
    suite = dataclasses.replace(
        suite, maps=(dataclasses.replace(suite.maps[0], problems=(skipped,)),)
    )
    warn_missing_optima(suite)
    err = capsys.readouterr().err
    assert f"no any-angle optimum for 1 problem(s) (random-50: {note})" in err
    assert all(t.anyangle_cost is None for t in suite.trials())
