"""The paper's claims judged from stored results on maps chosen before the results: constructed
cases give the expected verdicts, and the report's claims section prints the numbers of its own
tables."""

from __future__ import annotations

import dataclasses
import re

import pytest
from report_fixtures import open_map, paired_trials, wall_map, write_store

from antbench.report.build import build_report
from antbench.report.compare import ALL_MAPS, compare_labels, parse_metrics
from antbench.report.paper_claims import (
    MIXED,
    NOT_SUPPORTED,
    NOT_TESTED,
    PARTLY,
    SUPPORTED,
    evaluate_claims,
)
from antbench.report.roles import report_roles
from antbench.report.views import claim_numbers
from antbench.results.reader import load_results

MAPS = [wall_map(f"wall-{s}", size=s) for s in range(8, 14)] + [
    open_map(f"open-{s}", size=s) for s in range(8, 14)
]
SEEDS = range(8)
MANY = range(20)  # enough pairs per map for a per-map test to survive Holm over 13 tests


def _store(tmp_path, trials):
    return load_results(write_store(tmp_path / "r.db", trials))


def _baseline_fails(trials, seeds, family="trap"):
    """The classic planner fails on `seeds` of every map of `family`."""
    return [
        dataclasses.replace(t, success=False)
        if t.label == "aco-classic" and t.map.family == family and t.seed in seeds
        else t
        for t in trials
    ]


def _claims(results):
    """The claims on the pair the store's declarations give (the report's own choice), on the
    families the suite's `[report] claims` names (else the defaults)."""
    roles = report_roles(results)
    pair = roles.claims_pair()
    assert pair in (None, ("aco-classic", "aco-modified"))
    return evaluate_claims(results, pair, settings=roles.settings)


def _verdicts(results) -> dict[str, str]:
    return {r.claim.name: r.verdict for r in _claims(results)}


def test_a_clearly_better_candidate_supports_every_claim(tmp_path):
    trials = paired_trials(MAPS, MANY, length_shift=-1.0, turns_shift=-2, work_ratio=0.5)
    results = _store(tmp_path, _baseline_fails(trials, seeds=set(range(15))))
    claims = {r.claim.name: r for r in _claims(results)}
    assert {name: r.verdict for name, r in claims.items()} == {
        "shorter paths": SUPPORTED,
        "fewer turns": SUPPORTED,
        "escape from concave traps": SUPPORTED,
        "faster convergence": SUPPORTED,
    }
    escape = claims["escape from concave traps"]
    assert sorted(escape.maps) == sorted(m.name for m in MAPS if m.family == "trap")
    assert escape.pooled.map == ALL_MAPS and escape.pooled.baseline == pytest.approx(0.25)
    assert sorted(escape.better) == sorted(escape.maps) and not escape.worse
    assert escape.pooled.candidate == pytest.approx(1.0)
    assert claims["shorter paths"].pooled.difference == pytest.approx(-1.0)


def test_a_clearly_worse_candidate_supports_none(tmp_path):
    trials = paired_trials(
        MAPS, SEEDS, length_shift=1.0, turns_shift=2, work_ratio=2.0,
        candidate_fails=[1, 2, 3, 4, 5, 6],
    )  # fmt: skip
    results = _store(tmp_path, _baseline_fails(trials, seeds={0}))
    assert set(_verdicts(results).values()) == {NOT_SUPPORTED}


def test_the_escape_claim_is_tested_on_every_trap_map_whatever_failed_where(tmp_path):
    """The trap maps test the escape claim because they are trap maps, chosen before any result:
    traps the classic colony always escapes count as no difference, not as no test."""
    results = _store(tmp_path, paired_trials(MAPS, SEEDS, length_shift=-1.0))
    (escape,) = [r for r in _claims(results) if r.claim.name == "escape from concave traps"]
    assert sorted(escape.maps) == sorted(m.name for m in MAPS if m.family == "trap")
    assert escape.verdict == NOT_SUPPORTED and escape.pooled.n_problems == 6
    assert escape.reason == "no significant difference on any of 6 trap maps"
    (tmp_path / "no-traps").mkdir()
    no_traps = _store(tmp_path / "no-traps", paired_trials(MAPS[6:], SEEDS))
    (escape,) = [r for r in _claims(no_traps) if r.claim.name == "escape from concave traps"]
    assert (
        escape.verdict == NOT_TESTED and escape.reason == "the store has no trap maps that both ran"
    )


def test_a_claim_resting_on_one_map_says_so(tmp_path):
    """The classic colony fails on one trap map only: one map's test is better, the pooled test
    over the six trap problems is not, and fewer than half the maps are: not "supported"."""
    trials = [
        dataclasses.replace(t, success=False)
        if t.label == "aco-classic" and t.map.name == "wall-10"
        else t
        for t in paired_trials(MAPS, MANY)
    ]
    (escape,) = [r for r in _claims(_store(tmp_path, trials)) if r.claim.metric == "success"]
    assert escape.kind == PARTLY and escape.verdict == "supported on 1 of 6 trap maps"
    assert escape.better == ("wall-10",) and escape.judgement.testable
    assert escape.reason.startswith("better on 1 (wall-10) of 6 trap maps (Holm p ")


def test_more_than_half_of_the_maps_support_a_claim_the_pooled_test_cannot_decide(tmp_path):
    """Three trap maps: the pooled test over three problems cannot fall below p 0.25, so the
    pre-declared rule over maps decides: better on 2 of 3 (more than half), worse on none."""
    maps = MAPS[:3]
    trials = [
        dataclasses.replace(t, success=False)
        if t.label == "aco-classic" and t.map.name in ("wall-8", "wall-9")
        else t
        for t in paired_trials(maps, MANY)
    ]
    (escape,) = [r for r in _claims(_store(tmp_path, trials)) if r.claim.metric == "success"]
    assert not escape.judgement.testable and escape.judgement.floor == pytest.approx(0.25)
    assert escape.verdict == SUPPORTED and sorted(escape.better) == ["wall-8", "wall-9"]
    assert "more than half of the 3" in escape.reason and "cannot decide" in escape.reason


def test_a_suite_declares_which_families_test_a_claim(tmp_path):
    """`[report] claims = { trap-escape = ["random"] }`: the random maps test the escape claim
    (and the trap maps do not); a claim the suite does not name keeps its default."""
    trials = _baseline_fails(paired_trials(MAPS, MANY), seeds=set(range(15)), family="random")
    db = write_store(tmp_path / "r.db", trials, report={"claims": {"trap-escape": ["random"]}})
    claims = {r.claim.key: r for r in _claims(load_results(db))}
    escape = claims["trap-escape"]
    assert escape.families == ("random",) and escape.verdict == SUPPORTED
    assert sorted(escape.maps) == sorted(m.name for m in MAPS if m.family == "random")
    assert len(claims["shorter-paths"].maps) == len(MAPS)


def test_better_on_some_maps_and_worse_on_others_is_mixed(tmp_path):
    trials = paired_trials(MAPS, MANY)
    shifted = [
        dataclasses.replace(t, length=t.length + (3.0 if t.map.family == "trap" else -3.0))
        if t.label == "aco-modified"
        else t
        for t in trials
    ]
    result = next(r for r in _claims(_store(tmp_path, shifted)) if r.claim.metric == "length")
    assert result.verdict == MIXED
    assert sorted(result.better) == sorted(m.name for m in MAPS[6:])
    assert sorted(result.worse) == sorted(m.name for m in MAPS[:6])


def test_equal_planners_support_nothing(tmp_path):
    results = _store(tmp_path, _baseline_fails(paired_trials(MAPS, SEEDS), seeds={0}))
    claims = _claims(results)
    assert {r.verdict for r in claims if r.claim.metric != "iter_best"} == {NOT_SUPPORTED}


def test_a_store_without_both_planners_tests_nothing(tmp_path):
    trials = [t for t in paired_trials(MAPS, SEEDS) if t.label == "aco-classic"]
    assert set(_verdicts(_store(tmp_path, trials)).values()) == {NOT_TESTED}


def _markdown_table(text: str, heading: str) -> list[list[str]]:
    """The rows (cells stripped) of the Markdown table under `heading`."""
    lines = text.split(f"### {heading}\n", 1)[1].splitlines()
    first = next(i for i, line in enumerate(lines) if line.startswith("|"))
    end = next((i for i in range(first, len(lines)) if not lines[i].startswith("|")), len(lines))
    return [[c.strip() for c in line.strip("|").split("|")] for line in lines[first + 2 : end]]


def test_the_report_claims_agree_with_its_own_tables(tmp_path):
    trials = paired_trials(MAPS, MANY, length_shift=-1.0, turns_shift=-2, work_ratio=0.5)
    db = write_store(tmp_path / "r.db", _baseline_fails(trials, seeds=set(range(15))))
    build_report(db, tmp_path / "out")
    text = (tmp_path / "out" / "report.md").read_text()
    results = load_results(db)
    claims = _claims(results)
    table = {row[0].split(" (")[0]: row for row in _markdown_table(text, "The paper's claims")}
    assert set(table) == {c.claim.name for c in claims}
    for claim in claims:
        shown = claim_numbers(claim, results.metrics)
        row = table[claim.claim.name]
        assert row[7] == claim.verdict == SUPPORTED
        assert row[2] == f"pooled, {claim.pooled.n_problems} problems"
        assert (row[3], row[4]) == (shown["baseline"], shown["candidate"])
        sentence = next(
            line for line in text.splitlines() if f"The paper's claim: {claim.claim.name}" in line
        )
        assert f"{claim.verdict}: {claim.reason}" in sentence
        assert f"{shown['baseline']} (aco-classic) against {shown['candidate']}" in sentence
        assert f"Holm p {shown['p']}" in sentence and shown["p"] == row[6]
    # the claims judged on every map are the paired comparison tables' pooled rows
    comparison = compare_labels(
        results, "aco-classic", "aco-modified", parse_metrics("length,turns", results.metrics)
    )
    for heading, metric in (("Length, cells (paired)", "length"), ("Turns (paired)", "turns")):
        pooled_row = next(
            r for r in _markdown_table(text, heading) if r[1].startswith(ALL_MAPS[:-1])
        )
        claim = next(c for c in claims if c.claim.metric == metric)
        assert (pooled_row[3], pooled_row[4]) == (
            table[claim.claim.name][3],
            table[claim.claim.name][4],
        )
        assert pooled_row[6] == table[claim.claim.name][6]
        row = next(r for r in comparison.rows if r.metric == metric and r.map == ALL_MAPS)
        assert claim.pooled == row
    # every map that tests a claim is named in the claims CSV
    import csv

    with open(tmp_path / "out" / "tables" / "claims.csv", newline="") as handle:
        stored = {row["claim"]: row for row in csv.DictReader(handle)}
    escape = next(c for c in claims if c.claim.name == "escape from concave traps")
    assert stored[escape.claim.name]["maps"].split("; ") == list(escape.maps)
    assert stored[escape.claim.name]["verdict"] == SUPPORTED
    assert re.search(r"escape from concave traps \(success\) \| 6 trap maps", text)
