"""Planners declare their own metrics (`Planner.metrics`), and what the store keeps of them.

A planner's counters and diagnostics are declared once, on its class: the harness measures them
from `stats`, the store records their declarations and each label's declared facts
(`run_labels`), and the suite's `[report]` table is checked against its labels and its planners'
metrics when it is read.
"""

from __future__ import annotations

import json
import sqlite3
import subprocess
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent / "plugins"))
from harness_support import OPEN_MAP, WALL_MAP, parse_trusted, plugin_env, use_plugins

from antbench.benchmarks.errors import SuiteError
from antbench.benchmarks.suite import parse_suite
from antbench.maps.checks import BadValue
from antbench.planners import registry
from antbench.planners.aco import kernel
from antbench.planners.aco.counters import COUNTERS, METRICS
from antbench.planners.api import MetricSpec
from antbench.results.catalogue import (
    HARNESS,
    MetricDeclarationError,
    catalogue_for,
    planner_metrics,
)
from antbench.results.store import ResultStore

use_plugins()
import declaring  # noqa: E402  (on sys.path once use_plugins has run)

COUNTING = '\n[[planners]]\nplanner = "declaring:Counting"\nlabel = "counting"\n'
ASTAR = '\n[[planners]]\nplanner = "astar"\n'


def test_a_bad_declaration_fails_where_the_class_is_defined():
    for values, words in [
        (dict(name="two words", label="x"), "must be a Python identifier"),
        (dict(name="x", label=""), "label = '': must be a non-empty string"),
        (dict(name="x", label="X", role="counter"), "role = 'counter': must be 'work' or"),
        (dict(name="x", label="X", better="up"), "better = 'up': must be one of"),
        (dict(name="x", label="X", integer=1), "integer = 1: must be true or false"),
    ]:
        with pytest.raises(BadValue, match=words):
            MetricSpec(**values)


def test_every_kernel_counter_is_listed_once_with_its_index():
    """counters.py pairs each kernel stat with its name: all of them, each index once."""
    indices = [getattr(kernel, c.kernel_index_name) for c in COUNTERS]
    assert sorted(indices) == list(range(kernel.N_STATS))
    metrics = {c.metric for c in COUNTERS if c.metric is not None}
    # the colonies' metrics: the counters that are metrics and the two rates worked out of them
    assert metrics <= set(METRICS)
    assert {m.name for m in set(METRICS) - metrics} == {
        "death_rate", "first_death_rate", "branching_min", "branching_final"
    }  # fmt: skip


def test_every_builtin_planner_declares_its_family_and_its_work_counters():
    found = {}
    for info in registry.available().values():
        if info.distribution != "antbench":
            continue
        cls = registry.load_info(info)
        work = {m.name for m in cls.metrics if m.role == "work"}
        found[info.name] = (cls.family, work)
    assert found["astar"] == ("graph search", {"expansions"})
    assert found["aco-modified"] == ("ant colony", {"ant_steps"})
    assert found["rrtstar"] == ("sampling", {"samples", "motion_checks"})
    assert {family for family, _ in found.values()} == {"graph search", "ant colony", "sampling"}
    standing = {name: registry.load(name).standing for name in found}
    assert standing["aco-modified"] == "candidate" and standing["aco-classic"] == "reference"
    assert standing["aco-mmas"] == standing["aco-acs"] == "standard"
    assert {standing[n] for n in found if not n.startswith("aco-")} == {""}


def test_a_planners_metric_becomes_a_catalogue_metric_read_from_its_stats():
    known = catalogue_for([declaring.Counting])
    moves = known["moves"]
    assert (moves.source, moves.role, moves.summarised, moves.paired) == ("planner", "work", 1, 1)
    assert moves.ompl_property == "moves" and known.resolve("moves") == "moves"
    assert list(known)[: len(HARNESS)] == [m.name for m in HARNESS]
    assert "moves" not in catalogue_for([registry.load("astar")])


@pytest.mark.parametrize(
    ("classes", "words"),
    [
        ([declaring.ClaimsLength], "declares metric 'length', a name of the harness's metric"),
        ([declaring.Counting, declaring.OtherMoves], "'moves' is declared one way by planner"),
        ([declaring.NotASpec], "must hold MetricSpec declarations"),
    ],
)
def test_declarations_a_store_cannot_keep_are_errors_naming_the_planner(classes, words):
    with pytest.raises(MetricDeclarationError, match=words):
        planner_metrics(classes)


def test_two_planners_declaring_one_metric_alike_share_it():
    aco = [registry.load("aco-classic"), registry.load("aco-modified")]
    assert [m.name for m in planner_metrics(aco)] == [m.name for m in METRICS]


def test_the_suite_reader_stops_at_a_conflicting_declaration():
    text = 'name = "t"\nseeds = 1\n' + WALL_MAP + COUNTING
    text += '\n[[planners]]\nplanner = "declaring:OtherMoves"\nlabel = "other"\n'
    with pytest.raises(SuiteError, match=r"planners = .*'moves' is declared one way"):
        parse_trusted(text)


# -- the suite's [report] table --------------------------------------------------------------------
REPORTED = 'name = "t"\nseeds = 2\n' + WALL_MAP + OPEN_MAP + COUNTING + ASTAR


def test_the_report_table_is_read_with_aliases_resolved():
    text = (
        REPORTED + '\n[report]\nbaseline = "astar"\ncompare = [["astar", "counting"]]\n'
        'metrics = ["success", "moves", "runtime"]\n'
    )
    plan = parse_trusted(text).report
    assert plan.baseline == "astar" and plan.compare == (("astar", "counting"),)
    assert plan.metrics == ("success", "moves", "runtime_s")
    assert plan.stored() == {
        "pheromone": "median",
        "baseline": "astar",
        "compare": [["astar", "counting"]],
        "metrics": ["success", "moves", "runtime_s"],
    }
    assert parse_trusted(REPORTED).report.stored() == {"pheromone": "median"}


def test_a_suite_names_the_map_families_that_test_a_claim():
    """Stored with the run, read by the report's claims (antbench.report.paper_claims)."""
    families = sorted({m.family for m in parse_trusted(REPORTED).maps})
    text = (
        REPORTED + f"\n[report]\nclaims = {{ trap-escape = {families!r}, fewer-turns = ['*'] }}\n"
    )
    plan = parse_trusted(text.replace("'", '"')).report
    assert plan.claims == (("trap-escape", tuple(families)), ("fewer-turns", ("*",)))
    assert plan.stored()["claims"] == {"trap-escape": families, "fewer-turns": ["*"]}


@pytest.mark.parametrize(
    ("table", "words"),
    [
        ('baseline = "astra"', "report.baseline = 'astra': unknown planner label 'astra'; did "
                               "you mean 'astar'? (planner labels: counting, astar)"),
        ('compare = [["astar"]]', "report.compare[0] = ['astar']: must be a [baseline, candidate]"),
        ('compare = [["astar", "astar"]]', "pairs a label with itself"),
        ('compare = [["astar", "counting"], ["astar", "counting"]]', "names this pair twice"),
        ('compare = [["astar", "countin"]]', "report.compare[0][1] = 'countin': unknown planner"),
        ('metrics = ["lenght"]', "report.metrics[0] = 'lenght': unknown metric 'lenght'; did you"),
        ('metrics = ["peak_rss_mb"]', "is not a paired metric (paired: success, length"),
        ('metrics = "length"', "report.metrics = 'length': must be a list of metric names"),
        ('metric = ["length"]', "report.metric = ['length']: unknown key; did you mean 'metrics'"),
        ('claims = { trap-escap = ["trap"] }', "report.claims.trap-escap = ['trap']: unknown "
                                               "claim 'trap-escap'; did you mean 'trap-escape'?"),
        ('claims = { trap-escape = "trap" }', "report.claims.trap-escape = 'trap': must be a "
                                              "non-empty list of map families"),
        ('claims = { trap-escape = [] }', "must be a non-empty list of map families"),
        ('claims = { trap-escape = ["trap", "trap"] }', "names a family twice"),
        ('claims = { trap-escape = ["inlined"] }', "report.claims.trap-escape[0] = 'inlined': "
                                                   "unknown map family 'inlined'; did you mean "
                                                   "'inline'? (map families: inline)"),
        ('claims = "trap"', "report.claims = 'trap': must be a table"),
    ],
)  # fmt: skip
def test_a_bad_report_table_is_one_error_naming_the_key(table, words):
    with pytest.raises(SuiteError) as caught:
        parse_trusted(REPORTED + f"\n[report]\n{table}\n")
    assert words in str(caught.value)


def test_a_metric_of_a_planner_the_suite_does_not_run_is_unknown():
    text = 'name = "t"\nseeds = 1\n' + WALL_MAP + ASTAR + '\n[report]\nmetrics = ["ant_steps"]\n'
    with pytest.raises(SuiteError, match="unknown metric 'ant_steps'"):
        parse_suite(text)


# -- what the store keeps --------------------------------------------------------------------------
def test_begin_run_stores_the_labels_their_declared_facts_and_the_report_table(tmp_path):
    text = (
        'name = "t"\nseeds = 2\n' + WALL_MAP + ASTAR
        + '\n[[planners]]\nplanner = "aco-modified"\nlabel = "mod"\ngrid = { beta = [2.0, 4.0] }\n'
        + COUNTING + '\n[report]\ncompare = [["astar", "counting"]]\n'
    )  # fmt: skip
    suite = parse_trusted(text)
    db = tmp_path / "r.db"
    with ResultStore(db) as store:
        store.begin_run(suite, {}, backend="local", workers=1, planned=0, skipped=0)
    with sqlite3.connect(db) as conn:
        rows = conn.execute(
            "SELECT position, planner_label, planner_name, family, standing, params_json, "
            "defaults, metrics_json FROM run_labels ORDER BY position"
        ).fetchall()
        report = json.loads(conn.execute("SELECT report_json FROM suite_runs").fetchone()[0])
        declared = {n: json.loads(d) for n, d in conn.execute("SELECT * FROM metrics")}
        order = [r[0] for r in conn.execute("SELECT name FROM metrics ORDER BY rowid")]
        wide = [r[1] for r in conn.execute("PRAGMA table_info(trials_wide)")]
    colony = json.dumps([m.name for m in METRICS])
    assert rows == [
        (0, "astar", "astar", "graph search", "", "{}", 1, '["expansions"]'),
        (1, "mod[beta=2]", "aco-modified", "ant colony", "candidate", '{"beta":2.0}', 0, colony),
        (2, "mod[beta=4]", "aco-modified", "ant colony", "candidate", '{"beta":4.0}', 0, colony),
        (3, "counting", "declaring:Counting", "test search", "", "{}", 1, '["moves"]'),
    ]
    assert report == {"pheromone": "median", "compare": [["astar", "counting"]]}
    assert declared["moves"]["source"] == "planner" and declared["length"]["source"] == "harness"
    assert declared["ants_died"]["role"] == "diagnostic" and declared["length"]["headline"]
    # the harness's metrics first, then the planners' in suite order; each a wide-view column
    planners = ["expansions", *(m.name for m in METRICS), "moves"]
    assert order == [*(m.name for m in HARNESS), *planners]
    assert set(order) <= set(wide)
    with ResultStore(db):  # reopened: the declarations keep their places
        pass
    with sqlite3.connect(db) as conn:
        again = [r[0] for r in conn.execute("SELECT name FROM metrics ORDER BY rowid")]
    assert again == order


@pytest.mark.timeout(180)
def test_a_run_measures_the_planners_own_metric_into_its_trials(tmp_path):
    suite = tmp_path / "t.toml"
    suite.write_text('name = "t"\nseeds = 1\n' + WALL_MAP + OPEN_MAP + COUNTING + ASTAR)
    db = tmp_path / "r.db"
    done = subprocess.run(
        [sys.executable, "-m", "antbench.benchmarks.cli", "run", "--allow-module-targets",
         str(suite), "-o", str(db), "--workers", "1"],
        env=plugin_env(), capture_output=True, text=True, timeout=170,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr[-3000:]
    with sqlite3.connect(db) as conn:
        rows = conn.execute(
            "SELECT planner_label, moves, expansions, length, stats_json FROM trials_wide"
        ).fetchall()
    assert len(rows) == 4
    for label, moves, expansions, length, stats in rows:
        if label == "counting":  # its own count, as it reported it; the harness measured length
            assert moves == json.loads(stats)["moves"] and length >= moves
            assert expansions is None
        else:
            assert moves is None and expansions == json.loads(stats)["expansions"]
