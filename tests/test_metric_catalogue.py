"""The metric catalogue: each metric declared once and read by every part that shows a number.

The end-to-end test adds a metric the way a package would (a module and an `antbench.metrics`
entry point, on PYTHONPATH) and follows it into the store, `plan --json`, the report's tables
and `compare --metric`, through real `antbench` processes and their workers.
"""

from __future__ import annotations

import csv
import json
import os
import re
import sqlite3
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from antbench.benchmarks.judge import judge
from antbench.maps.grid import GridMap
from antbench.results.catalogue import (
    HARNESS,
    Catalogue,
    Metric,
    MetricComputeError,
    Observation,
    UnknownMetricError,
    catalogue,
    evaluate,
)

REPO = Path(__file__).resolve().parents[1]
ANTBENCH = str(Path(sys.executable).with_name("antbench"))


def _builtin_planner_metrics() -> list[Metric]:
    """The metrics antbench's own planners declare (pyproject's entry points)."""
    from antbench.planners import registry
    from antbench.results.catalogue import planner_metrics

    builtin = [i for i in registry.available().values() if i.distribution == "antbench"]
    return planner_metrics(registry.load_info(i) for i in builtin)


def test_builtin_names_and_aliases_are_unique_and_computable():
    every = [*HARNESS, *_builtin_planner_metrics()]
    names = [m.name for m in every]
    assert len(names) == len(set(names))
    known = Catalogue(every)
    for metric in every:
        assert metric.compute is not None and metric.label and metric.description
        for alias in metric.aliases:
            assert known.resolve(alias) == metric.name
    with pytest.raises(UnknownMetricError, match="did you mean 'length'"):
        known.resolve("lenght")


def test_docs_list_every_builtin_metric():
    text = (REPO / "docs" / "metrics.md").read_text()
    table = set(re.findall(r"^\| `(\w+)` \|", text, flags=re.M))
    assert table == {m.name for m in [*HARNESS, *_builtin_planner_metrics()]}


def test_judge_measures_a_valid_and_an_invalid_path():
    blocked = np.zeros((3, 5), dtype=bool)
    blocked[1, 1:4] = True
    grid = GridMap(blocked)
    around = [(0, 0), (0, 1), (0, 2), (0, 3), (0, 4)]
    good = judge(grid, (0, 0), (0, 4), optimal_cost=4.0, path=around, solved=True,
                 continuous=False, runtime_s=0.5)  # fmt: skip
    assert good.valid and good.success
    assert good.metrics["length"] == 4.0 and good.metrics["gap"] == 0.0
    assert good.metrics["turns"] == 0 and isinstance(good.metrics["turns"], int)
    assert good.metrics["runtime_s"] == 0.5
    through = judge(grid, (0, 0), (2, 4), optimal_cost=6.0, path=[(0, 0), (2, 4)], solved=True,
                    continuous=True)  # fmt: skip
    assert through.valid is False and not through.success and "blocked" in through.invalid_reason
    assert "length" not in through.metrics and "gap" not in through.metrics
    assert through.metrics["measured_length"] == pytest.approx(np.hypot(2, 4))
    nothing = judge(grid, (0, 0), (0, 4), optimal_cost=4.0, path=[], solved=False,
                    continuous=False, runtime_s=0.1)  # fmt: skip
    assert nothing.valid is None and set(nothing.metrics) == {"runtime_s"}


@pytest.mark.parametrize(
    ("planner", "counters"),
    [
        ("aco-classic", {"ant_steps"}),
        ("aco-modified", {"ant_steps"}),
        ("astar", {"expansions"}),
        ("rrtstar", {"samples", "motion_checks"}),
        ("rrtconnect", {"samples", "motion_checks"}),
        ("prmstar", {"samples", "motion_checks"}),
        ("bitstar", {"samples", "motion_checks"}),
    ],
)
def test_every_planner_reports_its_work_counters_under_the_catalogue_names(planner, counters):
    """Ant steps, samples, motion checks and expansions are metrics their planners declare, read
    from the planner's stats under one name each; they are fixed by the seed under an iteration
    budget."""
    from antbench.maps import presets
    from antbench.planners import registry
    from antbench.planners.api import Budget, Problem

    loaded = presets.load("trap-20")
    problem = Problem(loaded.map, loaded.default_start, loaded.default_goal)
    work = {"ant_steps", "samples", "motion_checks", "expansions"}
    seen = []
    for _ in range(2):
        result = registry.make(planner).solve(problem, Budget(iterations=60), 3)
        continuous = registry.load(planner).capabilities.continuous
        verdict = judge(problem.map, problem.start, problem.goal, optimal_cost=None,
                        path=result.path, solved=result.solved, trace=result.trace,
                        stats=result.stats, continuous=continuous,
                        planner_class=registry.load(planner))  # fmt: skip
        assert set(verdict.metrics) & work == counters
        for name in counters:
            assert verdict.metrics[name] == result.stats[name] > 0
            assert isinstance(verdict.metrics[name], int)
        seen.append({name: verdict.metrics[name] for name in counters})
    assert seen[0] == seen[1]


def test_a_metric_that_raises_is_named():
    broken = Metric("broken", "Broken", "", "raises", compute=lambda obs: 1 / 0)
    obs = Observation(grid=None, start=(0, 0), goal=(0, 0), optimal_cost=None, path=None,
                      valid=None)  # fmt: skip
    with pytest.raises(MetricComputeError, match="metric 'broken' failed: ZeroDivisionError"):
        evaluate(obs, [broken])
    assert evaluate(obs, [broken], strict=False) == {}


def test_the_installed_catalogue_starts_with_the_builtins():
    assert list(catalogue())[: len(HARNESS)] == [m.name for m in HARNESS]


# -- adding a metric, end to end -----------------------------------------------------------------
EXTRA_MODULE = '''
"""A metric added by a package: straight-line distance over path length (1 = straight)."""
import math

from antbench.results.catalogue import Metric


def straightness(obs):
    if obs.path_metrics is None or not obs.path_metrics.valid or obs.path_metrics.length == 0:
        return None
    return math.dist(obs.start, obs.goal) / obs.path_metrics.length


STRAIGHTNESS = Metric(
    "straightness", "Straightness", "", "straight-line distance / path length",
    better="higher", summarised=True, paired=True, ompl_property="straightness",
    compute=straightness,
)
'''

SUITE = """
name = "extra-metric"
seeds = 3

[[maps]]
grid = ["........", ".######.", "........", "........"]
name = "bar"
start = [0, 0]
goal = [3, 7]

[[planners]]
planner = "astar"

[[planners]]
planner = "aco-classic"
params = { iterations = 5, ants = 5 }
"""


@pytest.fixture(scope="module")
def extra_metric(tmp_path_factory) -> tuple[Path, dict[str, str]]:
    """A folder holding the metric's module and an installed-distribution record declaring it."""
    root = tmp_path_factory.mktemp("extra-metric")
    (root / "extra_metric.py").write_text(EXTRA_MODULE)
    info = root / "extra_metric-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: extra-metric\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(
        "[antbench.metrics]\nstraightness = extra_metric:STRAIGHTNESS\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "PYTHONHOME"}
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(root), env.get("PYTHONPATH", "")) if p)
    return root, env


def _antbench(env: dict[str, str], cwd: Path, *args: str, ok=(0,)) -> str:
    done = subprocess.run(
        [ANTBENCH, *args], env=env, cwd=cwd, capture_output=True, text=True, timeout=300
    )
    assert done.returncode in ok, f"antbench {args}: {done.returncode}\n{done.stderr[-3000:]}"
    assert "failed to load" not in done.stderr
    return done.stdout


@pytest.fixture(scope="module")
def store_with_the_metric(extra_metric) -> Path:
    """The suite run into a store with the metric plugin installed: every test that needs the
    store gets it from here, whichever runs first or alone."""
    root, env = extra_metric
    suite = root / "suite.toml"
    suite.write_text(SUITE)
    db = root / "r.db"
    _antbench(env, root, "run", str(suite), "-o", str(db), "--workers", "1")
    return db


@pytest.mark.timeout(300)
def test_an_added_metric_flows_everywhere(extra_metric, store_with_the_metric):
    root, env = extra_metric
    db = store_with_the_metric

    with sqlite3.connect(db) as conn:
        declared = dict(conn.execute("SELECT name, declaration_json FROM metrics"))
        values = conn.execute(
            "SELECT t.planner_label, m.value FROM trial_metrics m JOIN trials t "
            "USING (trial_key) WHERE m.metric = 'straightness' AND t.success"
        ).fetchall()
        wide = conn.execute("SELECT straightness FROM trials_wide WHERE success").fetchall()
    assert json.loads(declared["straightness"])["better"] == "higher"
    assert {label for label, _ in values} >= {"astar"}
    assert all(0 < v <= 1 for _, v in values) and len(wide) == len(values)

    plan = json.loads(_antbench(env, root, "plan", "trap-20", "--planner", "astar", "--json"))
    assert 0 < plan["metrics"]["straightness"] <= 1

    out = root / "report"
    _antbench(env, root, "report", str(db), "-o", str(out))
    with open(out / "tables" / "by_family.csv", newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert all(r["straightness_median"] for r in rows if r["planner_label"] == "astar")

    text = _antbench(
        env, root, "compare", str(db), "--baseline", "astar", "--candidate", "aco-classic",
        "--metric", "straightness", ok=(0, 1),
    )  # fmt: skip
    assert "straightness: straight-line distance / path length" in text

    logs = root / "logs"
    _antbench(env, root, "export", str(db), "--format", "ompl-log", "-o", str(logs))
    assert "straightness REAL" in next(logs.glob("*.log")).read_text()


@pytest.mark.timeout(300)
def test_without_the_plugin_the_store_still_reads(store_with_the_metric, tmp_path):
    """A store written with a metric plugin reads (and compares) without the plugin installed
    (it skipped unless an earlier test had written its store: issue 25, case 17)."""
    db = store_with_the_metric
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    text = _antbench(
        env, tmp_path, "compare", str(db), "--baseline", "astar", "--candidate", "aco-classic",
        "--metric", "straightness", ok=(0, 1),
    )  # fmt: skip
    assert "straightness" in text


def test_a_store_of_schema_1_gets_one_line_with_what_to_do(tmp_path):
    db = tmp_path / "old.db"
    with sqlite3.connect(db) as conn:
        conn.execute("CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT)")
        conn.execute("INSERT INTO meta VALUES ('schema_version', '1')")
        conn.execute("CREATE TABLE trials (trial_key TEXT PRIMARY KEY)")
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    # an empty numba cache: reading the suite (or the workers' fork server) would compile and say
    # so; `run --resume` checks the store first, so its one line is the only one (issue 25,
    # case 16: a compile line came first on a loaded machine)
    env["NUMBA_CACHE_DIR"] = str(tmp_path / "empty-numba-cache")
    for args in (["report", str(db), "-o", str(tmp_path / "o")], ["compare", str(db)],
                 ["export", str(db), "-o", str(tmp_path / "x.csv")],
                 ["run", "regression", "-o", str(db), "--resume"]):  # fmt: skip
        done = subprocess.run(
            [ANTBENCH, *args], env=env, cwd=tmp_path, capture_output=True, text=True, timeout=120
        )
        assert done.returncode == 2, (args, done.stderr)
        lines = done.stderr.strip().splitlines()
        assert len(lines) == 1 and "schema version 1" in lines[0] and "-o NEW.db" in lines[0]
