"""The report's roles come from declarations and the suite, never from planner names.

Which labels are baselines, candidates and the paper's claims pair, which metrics the tables
test, which numbers are mechanism diagnostics: from the planners' declared standing, family and
metrics (stored with each run) and the suite's `[report]` table. The default report is what the
golden files hold (tests/golden/default_like, first written by the code before the roles were
declared).
"""

from __future__ import annotations

import ast
import csv
import dataclasses
import tomllib
from pathlib import Path

import pytest
from report_fixtures import (
    DEFAULT_LIKE_SUITE,
    default_like_trials,
    open_map,
    paired_trials,
    wall_map,
    write_store,
)

from antbench.benchmarks.cli import main
from antbench.report.build import build_report
from antbench.report.roles import report_roles
from antbench.results.reader import load_results

REPO = Path(__file__).resolve().parents[1]
GOLDEN = Path(__file__).parent / "golden" / "default_like"

# Two sentences the move to declared roles reworded: they named the colonies in report code.
MECHANISMS_CAPTION = (
    "What the mechanisms of the ant colony planners did, per map family: median \\[first "
    "quartile, third quartile\\] of first-iteration death rate, death rate, ants died, steps "
    "back, marks placed, cells marked at end, stagnation iteration, lowest branching, final "
    "branching, walks cut and stopped by the clock over all trials, "
    "iterations to best over successful trials; a trial without the number has none "
    '(docs/metrics.md, "Mechanism diagnostics"). (CSV: `tables/mechanisms.csv`)'
)
EXTRA_BASELINES = (
    "The other standard ant colony planners in the store (aco-classic) are baselines too, for "
    'each candidate label of their family (aco-modified): those rows read "planner vs '
    'baseline".'
)


def _summary_and_tables(out: Path) -> str:
    text = (out / "report.md").read_text()
    return text[text.index("## Summary\n") : text.index("## Figures\n")]


@pytest.mark.parametrize("old", [False, True], ids=["stored-roles", "older-store"])
def test_the_default_report_summary_and_tables_are_unchanged(tmp_path, old):
    """Every finding, table row and column and every CSV byte as the golden files hold them. A
    store written before `run_labels` (older-store) reads the same through the installed
    classes."""
    db = write_store(tmp_path / "r.db", default_like_trials(), suite_text=DEFAULT_LIKE_SUITE,
                     old=old)  # fmt: skip
    out = tmp_path / "out"
    build_report(db, out, workers=1)
    for golden in sorted(GOLDEN.glob("*.csv")):
        assert (out / "tables" / golden.name).read_bytes() == golden.read_bytes(), golden.name
    assert {p.name for p in (out / "tables").glob("*.csv")} == {
        p.name for p in GOLDEN.glob("*.csv")
    }
    before = (GOLDEN / "report-summary-and-tables.md").read_text().splitlines()
    after = _summary_and_tables(out).splitlines()
    assert [(b, a) for b, a in zip(before, after, strict=True) if a != b] == []
    assert MECHANISMS_CAPTION in after and any(EXTRA_BASELINES in line for line in after)


def _builtin_planner_names() -> set[str]:
    """antbench's own planners, as pyproject.toml registers them (declared once, there)."""
    project = tomllib.loads((REPO / "pyproject.toml").read_text())
    return set(project["project"]["entry-points"]["antbench.planners"])


def _code_strings(tree: ast.AST) -> list[tuple[int, str]]:
    """(line, text) of every string constant that is not a docstring (comments are not in the
    tree at all)."""
    docstrings = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                docstrings.add(id(body[0].value))
    return [
        (node.lineno, node.value)
        for node in ast.walk(tree)
        if isinstance(node, ast.Constant) and isinstance(node.value, str)
        if id(node) not in docstrings
    ]


def test_no_report_module_names_a_builtin_planner_in_its_code():
    names = _builtin_planner_names()
    assert {"astar", "aco-classic", "aco-modified", "rrtstar"} <= names
    found = []
    for path in sorted((REPO / "report").rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for line, text in _code_strings(tree):
            words = set(text.replace(",", " ").replace("(", " ").replace(")", " ").split())
            found += [f"{path.relative_to(REPO)}:{line}: {name}" for name in names & words]
            found += [
                f"{path.relative_to(REPO)}:{line}: {name}"
                for name in names
                if name not in words and (f"'{name}'" in text or f'"{name}"' in text)
            ]
    assert found == []


def test_the_walk_sees_planner_names_in_code_strings():
    """The check above is not blind: a name in a string of code is found, in a docstring not."""
    tree = ast.parse('"""Compares aco-classic."""\nBASELINE = "aco-classic"\n')
    assert _code_strings(tree) == [(2, "aco-classic")]


# -- roles from declarations -------------------------------------------------------------------
MAPS = [wall_map(), open_map()]


def _store(tmp_path, trials, **options):
    return write_store(tmp_path / "r.db", trials, **options)


def _pairs(out: Path) -> list[tuple[str, str]]:
    with open(out / "tables" / "comparisons.csv", newline="") as handle:
        rows = list(csv.DictReader(handle))
    return list(dict.fromkeys((r["baseline_label"], r["candidate_label"]) for r in rows))


def test_standings_not_names_pick_the_extra_baselines_and_the_claims_pair(tmp_path):
    """Labels named anything: the reference colony against the candidate, by declaration."""
    renamed = {"aco-classic": "classic", "aco-modified": "modified"}
    trials = [
        dataclasses.replace(t, label=renamed[t.label], planner_name=t.label)
        for t in paired_trials(MAPS, range(6), length_shift=-1.0, turns_shift=-2)
    ]
    trials += [
        dataclasses.replace(t, label="search", planner_name="astar")
        for t in paired_trials(MAPS, range(6))
        if t.label == "aco-classic"
    ]
    db = _store(tmp_path, trials, label_order=["search", "classic", "modified"])
    roles = report_roles(load_results(db))
    assert roles.standing == {"search": "", "classic": "reference", "modified": "candidate"}
    assert roles.family == {"search": "graph search", "classic": "ant colony",
                            "modified": "ant colony"}  # fmt: skip
    assert roles.baseline() == "search"
    assert roles.pairs("search") == [
        ("search", "classic"),
        ("search", "modified"),
        ("classic", "modified"),
    ]
    assert roles.claims_pair() == ("classic", "modified")
    out = tmp_path / "out"
    build_report(db, out, workers=1)
    text = (out / "report.md").read_text()
    assert "| Claim (metric) | Maps that test it | Test | classic | modified |" in text
    assert "tested as modified against classic" in text
    assert "The paper's claim: shorter paths" in text and "(classic) against" in text


def test_the_suites_report_table_names_the_pairs_the_baseline_and_the_metrics(tmp_path):
    trials = paired_trials(MAPS, range(6), length_shift=-1.0, extra_labels={"mod-b": {}})
    report = {"compare": [["aco-modified", "mod-b"]], "metrics": ["success", "ant_steps"]}
    db = _store(tmp_path, trials, report=report)
    out = tmp_path / "out"
    build_report(db, out, workers=1)
    assert _pairs(out) == [("aco-modified", "mod-b")]
    with open(out / "tables" / "comparisons.csv", newline="") as handle:
        metrics = {row["metric"] for row in csv.DictReader(handle)}
    assert metrics == {"success", "ant_steps"}
    text = (out / "report.md").read_text()
    assert "The pairs the suite names (its `[report] compare`), each planner against" in text
    # --baseline sets the suite's pairs aside: that baseline against every other label, then
    # the reference colony against each candidate label (both aco-modified labels)
    again = tmp_path / "again"
    build_report(db, again, workers=1, baseline="mod-b")
    assert _pairs(again) == [
        ("mod-b", "aco-classic"),
        ("mod-b", "aco-modified"),
        ("aco-classic", "aco-modified"),
        ("aco-classic", "mod-b"),
    ]


def test_compare_takes_its_pair_and_metrics_from_the_store(tmp_path, capsys):
    trials = paired_trials(MAPS, range(8), length_shift=-1.0, work_ratio=1.0)
    plain = _store(tmp_path, trials)
    assert main(["compare", str(plain)]) == 0  # the declared reference against the candidate
    out = capsys.readouterr().out
    assert out.startswith("paired comparison: baseline 'aco-classic', candidate 'aco-modified'")
    assert "length:" in out and "ant_steps:" not in out  # success, length, turns by default
    named = tmp_path / "named"
    named.mkdir()
    db = _store(named, trials, report={"compare": [["aco-modified", "aco-classic"]],
                                       "metrics": ["ant_steps"]})  # fmt: skip
    assert main(["compare", str(db)]) == 0
    out = capsys.readouterr().out
    assert out.startswith("paired comparison: baseline 'aco-modified', candidate 'aco-classic'")
    assert "ant_steps:" in out and "length:" not in out


def test_compare_without_a_declared_pair_asks_for_both_labels(tmp_path, capsys):
    trials = [
        dataclasses.replace(t, planner_name=f"mine-{t.label}") for t in paired_trials(MAPS, [0])
    ]
    db = _store(tmp_path, trials)
    assert main(["compare", str(db)]) == 2
    err = capsys.readouterr().err
    assert "give --baseline and --candidate" in err and err.count("\n") == 1
