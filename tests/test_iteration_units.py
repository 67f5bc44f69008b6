"""Iteration counts carry each planner's unit and count from 1: in `plan`, `show`, the store, the
export and the report's tables; two units never share a column, a test or a pair."""

from __future__ import annotations

import csv
import json
import re
import sqlite3

import pytest
from report_fixtures import default_like_trials, open_map, paired_trials, wall_map, write_store

from antbench.benchmarks.cli import main
from antbench.planners import registry
from antbench.report import tables, views
from antbench.report.compare import compare_labels, parse_metrics
from antbench.report.errors import ReportError
from antbench.results.catalogue import ITERATIONS
from antbench.results.labels import iteration_count, iteration_unit
from antbench.results.reader import load_results


@pytest.mark.parametrize(
    ("declared", "unit"),
    [
        ("one colony iteration: all ants walk, then the pheromone update", "colony iterations"),
        ("one node expansion", "node expansions"),
        ("one RRT* sample (OMPL's numIterations())", "RRT* samples"),
        ("one BIT* iteration (one edge taken from its queue)", "BIT* iterations"),
        ("a tree extension; about one sample", "tree extensions"),
        ("one box", "boxes"),
        ("", "iterations"),
    ],
)
def test_the_unit_is_the_declarations_head_made_plural(declared, unit):
    assert iteration_unit(declared) == unit


def test_every_builtin_planner_counts_in_a_unit_of_its_own_words():
    units = {name: iteration_unit(registry.load(name).iteration) for name in registry.available()}
    assert units["astar"] == "node expansions" and units["rrtstar"] == "RRT* samples"
    assert units["aco-classic"] == units["aco-modified"] == "colony iterations"
    assert all(unit and unit != "iterations" and len(unit) < 25 for unit in units.values()), units


def test_a_count_of_one_is_singular():
    assert iteration_count(1, "colony iterations") == "1 colony iteration"
    assert iteration_count(13110, "RRT* samples") == "13,110 RRT* samples"
    assert iteration_count(1, "boxes") == "1 box"


def _plan(capsys, planner: str, *extra: str) -> dict:
    assert main(["plan", "paper-style-20a", "--planner", planner, "--json", *extra]) == 0
    return json.loads(capsys.readouterr().out)


def test_plan_counts_the_best_iteration_from_1_in_the_planners_unit(capsys):
    """The colony's own counter and the harness's iteration of the best path are one number (the
    trace's iterations count from 1); the text names the unit."""
    for seed in ("0", "3"):
        report = _plan(capsys, "aco-modified", "--seed", seed, "--set", "iterations=30")
        assert report["iteration_unit"] == "colony iterations"
        assert report["metrics"]["iter_best"] == report["stats"]["iteration_of_best"] >= 1
    argv = ["plan", "paper-style-20a", "--planner", "aco-classic", "--set", "iterations=30"]
    assert main(argv) == 0
    text = capsys.readouterr().out
    best = next(line for line in text.splitlines() if "Iterations to best" in line)
    stats = next(line for line in text.splitlines() if line.startswith("stats"))
    count = int(best.split()[-3])
    assert best.endswith("colony iterations") or best.endswith("colony iteration")
    assert f"iteration_of_best={count}," in stats
    astar = _plan(capsys, "astar")
    assert astar["iteration_unit"] == "node expansions"


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    return write_store(tmp_path_factory.mktemp("units") / "r.db", default_like_trials(seeds=4))


def test_the_store_keeps_each_labels_declared_iteration_and_the_reader_its_unit(store):
    with sqlite3.connect(store) as conn:
        stored = dict(conn.execute("SELECT planner_label, iteration FROM run_labels"))
    assert stored["astar"] == registry.load("astar").iteration
    assert load_results(store).iteration_units() == {
        "astar": "node expansions",
        "aco-classic": "colony iterations",
        "aco-modified": "colony iterations",
        "rrtstar": "RRT* samples",
    }


def test_an_older_store_takes_the_units_from_the_installed_planners(tmp_path):
    """Written before `run_labels.iteration` and before iter_best declared its unit."""
    db = write_store(tmp_path / "old.db", default_like_trials(seeds=2), old=True)
    results = load_results(db)
    assert results.metrics["iter_best"].unit == ITERATIONS
    assert results.iteration_units()["aco-modified"] == "colony iterations"


def test_show_prints_an_iteration_count_with_its_unit(store, capsys):
    results = load_results(store)
    trial = next(
        t for t in results.trials if t.planner_label == "aco-modified" and "iter_best" in t.metrics
    )
    assert main(["show", str(store), trial.trial_key]) == 0
    out = capsys.readouterr().out
    count = int(trial.metrics["iter_best"])
    assert re.search(rf"^  Iterations to best +{count} colony iterations?$", out, re.MULTILINE), out


def test_the_export_has_each_rows_unit_and_explains_it(store, tmp_path):
    out = tmp_path / "t.csv"
    assert main(["export", str(store), "-o", str(out)]) == 0
    with out.open(newline="") as handle:
        rows = list(csv.DictReader(handle))
    units = {r["planner_label"]: r["iteration_unit"] for r in rows}
    assert units["astar"] == "node expansions" and units["rrtstar"] == "RRT* samples"
    with out.with_name("t.columns.csv").open(newline="") as handle:
        dictionary = {r["column"]: r for r in csv.DictReader(handle)}
    assert "iteration_unit" in dictionary["iter_best"]["unit"]
    assert "colony iterations" in dictionary["iteration_unit"]["meaning"]


def test_the_summary_tables_give_each_unit_its_own_column(store):
    """A* expansions, colony iterations and RRT* samples never share a column."""
    results = load_results(store)
    rows = tables.family_table(results)
    shown = views.summary_table(
        rows, results.metrics.where(summarised=True), group_column="family",
        group_header="Family", title="t", caption="", csv=None,
    )  # fmt: skip
    headers = [c for c in shown.columns if c.startswith("Iterations to best")]
    assert headers == [
        "Iterations to best, colony iterations",
        "Iterations to best, node expansions",
        "Iterations to best, RRT* samples",
    ]
    for row, cells in zip(rows, shown.rows, strict=True):
        for header, cell in zip(shown.columns, cells, strict=True):
            if header in headers and not header.endswith(row["iteration_unit"]):
                assert cell.text == "" and cell.sort is None  # another unit's column: empty


def test_an_iteration_count_pairs_only_within_one_unit(store):
    results = load_results(store)
    metrics = parse_metrics(["iter_best"], results.metrics)
    with pytest.raises(ReportError, match=r"node expansions.*colony iterations"):
        compare_labels(results, "astar", "aco-modified", metrics)
    same = compare_labels(results, "aco-classic", "aco-modified", metrics)
    assert same.iteration_unit == "colony iterations"


def test_the_report_leaves_a_cross_unit_count_out_of_that_pair_and_says_so(tmp_path):
    """A suite asking for iter_best pairs A* with a colony: that pair tests the other metrics,
    and a note names both units."""
    from antbench.report.build import build_report

    trials = paired_trials([wall_map(), open_map()], range(4), baseline="astar")
    db = write_store(
        tmp_path / "r.db", trials, report={"metrics": ["success", "length", "iter_best"]}
    )
    build_report(db, tmp_path / "out", workers=1)
    text = (tmp_path / "out" / "report.md").read_text()
    assert "iterations to best not compared (aco-modified counts colony iterations" in text
    with (tmp_path / "out" / "tables" / "comparisons.csv").open(newline="") as handle:
        metrics = {r["metric"] for r in csv.DictReader(handle)}
    assert metrics == {"success", "length"}
