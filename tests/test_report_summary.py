"""Every sentence of the summary agrees with the report's own tables (tests/summary_check.py reads
the written report.md and CSV files): on a store shaped like the default suite, on a sweep whose
per-map tests are significant where the pooled one cannot be, and on a real sweep run; and the
check itself catches a sentence that does not agree."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest
from report_fixtures import (
    DEFAULT_LIKE_SUITE,
    default_like_trials,
    paired_trials,
    wall_map,
    write_store,
)
from summary_check import check_summary

from antbench.benchmarks import run_suite
from antbench.benchmarks.suite import parse_suite
from antbench.report.build import build_report


def _report(db: Path, out: Path) -> Path:
    build_report(db, out, workers=1)
    return out


@pytest.fixture(scope="module")
def default_like(tmp_path_factory) -> tuple[Path, Path]:
    folder = tmp_path_factory.mktemp("default-like")
    db = write_store(folder / "r.db", default_like_trials(), suite_text=DEFAULT_LIKE_SUITE)
    return db, _report(db, folder / "out")


def test_the_default_like_summary_agrees_with_its_tables(default_like):
    db, out = default_like
    checked = check_summary(out, db)
    # the modified colony against the classic one (declared standings), every headline metric
    pairs = {(pair, metric) for pair, metric, _, _ in checked.clauses}
    assert pairs == {
        ("aco-modified against aco-classic", metric)
        for metric in ("success", "length", "turns", "runtime_s")
    }
    assert checked.verdict_rows == 12 and len(checked.claims) == 4


def _sweep_trials() -> list:
    """`aco-modified` under three `alpha` labels on two trap maps, 10 seeds: alpha=2 is 4 cells
    longer on every seed of both maps (each map's test: p = 2 / 2^10, significant after Holm),
    while the pooled test over the two problems cannot fall below p = 0.5."""
    maps = [wall_map("trap-a", size=12), wall_map("trap-b", size=14)]
    trials = paired_trials(
        maps, range(10), baseline="aco-modified[alpha=0.5]", candidate="aco-modified[alpha=1]",
        length_shift=0.0,
        extra_labels={"aco-modified[alpha=2]": {"params": {"alpha": 2.0}, "length": 4.0}},
    )  # fmt: skip
    for trial in trials:
        trial.planner_name = "aco-modified"
        trial.params = {"alpha": float(trial.label.split("=")[1].rstrip("]"))}
    return trials


def test_per_map_tests_that_are_significant_where_the_pooled_one_cannot_be(tmp_path):
    db = write_store(tmp_path / "r.db", _sweep_trials())
    out = _report(db, tmp_path / "out")
    checked = check_summary(out, db)
    with (out / "tables" / "comparisons.csv").open(newline="") as handle:
        rows = [
            r
            for r in csv.DictReader(handle)
            if r["candidate_label"] == "aco-modified[alpha=2]" and r["metric"] == "length"
        ]
    maps = [r for r in rows if r["map"] != "(all maps)"]
    pooled = next(r for r in rows if r["map"] == "(all maps)")
    assert [r["verdict"] for r in maps] == ["WORSE", "WORSE"]  # each map's own test
    assert pooled["detail"] == "2 problems" and float(pooled["pvalue"]) >= 0.5
    said = [c for c in checked.clauses if c[0].startswith("aco-modified[alpha=2]")]
    assert {direction for _, _, direction, _ in said} == {"too few problems to test"}
    text = (out / "report.md").read_text()
    line = next(line for line in text.splitlines() if "alpha=2\\] against" in line)
    assert "too few problems to test over 2 problems (its p cannot fall below 0.5)" in line
    assert "length worse on 2 of 2 maps (Holm p " in line
    assert "no clear difference" not in text and "20 pairs" not in line


SWEEP_SUITE = """
name = "alpha-sweep"
seeds = 10

[[maps]]
generator = "concave-traps"
height = 30
width = 30
seeds = [1, 2]

[[planners]]
planner = "aco-modified"
grid = { alpha = [0.5, 1.0, 2.0] }
"""


@pytest.fixture(scope="module")
def real_sweep(tmp_path_factory) -> tuple[Path, Path]:
    """The issue's sweep, run for real: three `alpha` labels of `aco-modified` on two generated
    trap maps, 10 seeds (60 trials, a few seconds)."""
    folder = tmp_path_factory.mktemp("real-sweep")
    db = folder / "sweep.db"
    run_suite(parse_suite(SWEEP_SUITE), db, workers=2, progress=False, log=None)
    return db, _report(db, folder / "out")


def test_a_real_sweeps_summary_agrees_with_its_tables(real_sweep):
    db, out = real_sweep
    checked = check_summary(out, db)
    assert {pair for pair, _, _, _ in checked.clauses} == {
        "aco-modified[alpha=1] against aco-modified[alpha=0.5]",
        "aco-modified[alpha=2] against aco-modified[alpha=0.5]",
    }
    # two problems: no pooled test can decide, every clause says so and gives the maps' tests
    assert {direction for _, _, direction, _ in checked.clauses} == {"too few problems to test"}
    assert checked.verdict_rows == 3


@pytest.mark.parametrize(
    ("before", "after"),
    [
        ("worse on 2 of 2 maps", "better on 2 of 2 maps"),  # a direction
        ("over 2 problems", "over 20 problems"),  # an n
        ("length worse on 2 of 2 maps", "length no detectable difference on any of 2 maps"),
    ],
)
def test_the_check_catches_a_sentence_that_disagrees(tmp_path, before, after):
    db = write_store(tmp_path / "r.db", _sweep_trials())
    out = _report(db, tmp_path / "out")
    report = out / "report.md"
    text = report.read_text()
    assert before in text
    report.write_text(text.replace(before, after, 1))
    with pytest.raises(AssertionError):
        check_summary(out, db)


def test_the_check_catches_a_wrong_mark_in_the_verdict_table(default_like, tmp_path):
    db, out = default_like
    copy = tmp_path / "out"
    (copy / "tables").mkdir(parents=True)
    for path in (out / "tables").glob("*.csv"):
        (copy / "tables" / path.name).write_bytes(path.read_bytes())
    text = (out / "report.md").read_text()
    bold = text.index("| **")
    (copy / "report.md").write_text(text[:bold] + "| " + text[bold + 4 :].replace("**", "", 1))
    with pytest.raises(AssertionError):
        check_summary(copy, db)
