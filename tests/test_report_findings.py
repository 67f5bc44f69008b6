"""The report's summary and its readable tables: rounding by spread, human headers, findings
written from the data, comparisons grouped by metric with the differing rows first."""

from __future__ import annotations

import math

import pytest
from report_fixtures import open_map, paired_trials, wall_map, write_store

from antbench.report import rounding, tables, views
from antbench.report.comparable import headline_metrics
from antbench.report.compare import compare_labels, parse_metrics
from antbench.report.content import Finding
from antbench.report.findings import QUESTIONS, Evidence, findings
from antbench.results.catalogue import HARNESS, Catalogue
from antbench.results.reader import load_results

CATALOGUE = Catalogue(HARNESS)


@pytest.mark.parametrize(
    "median, q1, q3, metric, expected",
    [
        (35.3137, 33.9411, 37.2132, "length", ("35.3", "[33.9, 37.2]")),  # IQR 3.3: 1 decimal
        (0.012345, 0.010123, 0.014111, "runtime_s", ("0.0123", "[0.0101, 0.0141]")),
        (33.3137, 33.3137, 33.4558, "length", ("33.31", "[33.31, 33.46]")),
        (27.8, 27.8, 27.8, "length", ("27.8", "[27.8, 27.8]")),  # no spread: 3 digits
        (12.0, 10.0, 14.0, "turns", ("12", "[10, 14]")),  # an integer metric, whole quartiles
        (10.5, 9.75, 11.0, "turns", ("10.5", "[9.8, 11.0]")),
        (0.0433, 0.02, 0.09, "gap", ("4.3%", "[2.0, 9.0]")),  # a fraction in percent
        (-0.114, -0.125, -0.108, "gap", ("−11.4%", "[−12.5, −10.8]")),
        (math.nan, math.nan, math.nan, "length", ("–", "")),
    ],
)
def test_medians_are_rounded_to_what_their_spread_supports(median, q1, q3, metric, expected):
    assert rounding.median_cell(median, q1, q3, CATALOGUE[metric]) == expected


def test_headers_come_from_the_catalogue_with_units():
    assert rounding.unit_label(CATALOGUE["length"]) == "Length, cells"
    assert rounding.unit_label(CATALOGUE["gap"]) == "Gap to optimum, %"
    assert rounding.unit_label(CATALOGUE["turns"]) == "Turns"
    assert rounding.pvalue(3e-20) == "< 0.001" and rounding.pvalue(0.0273) == "0.027"


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    trials = paired_trials([wall_map(), open_map()], range(8), length_shift=1.0, turns_shift=0,
                           candidate_fails=[1])  # fmt: skip
    return load_results(write_store(tmp_path_factory.mktemp("findings") / "r.db", trials))


def _evidence(results) -> Evidence:
    """The report's evidence for aco-modified against aco-classic."""
    comparison = compare_labels(
        results,
        "aco-classic",
        "aco-modified",
        parse_metrics(headline_metrics(results.metrics), results.metrics),
    )
    return Evidence(
        results=results,
        family_rows=tables.family_table(results),
        comparisons=[comparison],
        baseline="aco-classic",
        family_anchor="per-map-family-and-planner",
        comparisons_anchor=views.COMPARISONS_ANCHOR,
    )


@pytest.fixture(scope="module")
def evidence(results):
    return _evidence(results)


def test_best_per_family_names_the_winner_with_its_number_and_interval(evidence):
    found = {f.question: f for f in findings(evidence)}
    trap = found["Best on trap maps (1 map)"]
    assert trap.evidence == "per-map-family-and-planner"
    # the candidate failed once in 8 and is 1 cell longer: the baseline wins success and length
    assert "most successes: aco-classic, 100% of 8 trials (95% CI [68, 100])" in trap.text
    assert "shortest paths: aco-classic, median gap to optimum" in trap.text
    # equal median turns over different successful trials: a tie names both, each with its own
    # quartiles (one set of quartiles would be the first planner's, said of both)
    assert (
        "fewest turns: aco-classic, median turns 6.0 (quartiles [3.8, 7.0]); aco-modified, "
        "median turns 6.0 (quartiles [3.5, 6.5])" in trap.text
    )
    rows = [r for r in evidence.family_rows if r["family"] == "trap"]
    baseline = next(r for r in rows if r["planner_label"] == "aco-classic")
    gap, quartiles = rounding.median_cell(
        baseline["gap_median"], baseline["gap_q1"], baseline["gap_q3"], CATALOGUE["gap"]
    )
    assert f"median gap to optimum {gap} (quartiles {quartiles})" in trap.text


@pytest.fixture(scope="module")
def pooled_evidence(tmp_path_factory):
    """12 problems: the pooled tests take the problem as their unit (docs/statistics.md), so a
    pooled verdict needs enough problems to be significant."""
    maps = [wall_map(f"wall-{size}", size=size) for size in range(8, 14)]
    maps += [open_map(f"open-{size}", size=size) for size in range(8, 14)]
    trials = paired_trials(maps, range(8), length_shift=1.0, turns_shift=0, candidate_fails=[1])
    return _evidence(load_results(write_store(tmp_path_factory.mktemp("pooled") / "r.db", trials)))


def test_candidate_against_baseline_reads_the_pooled_tests(pooled_evidence):
    (comparison,) = pooled_evidence.comparisons
    found = next(
        f for f in findings(pooled_evidence) if f.question == "aco-modified against aco-classic"
    )
    pooled = next(r for r in comparison.rows if r.metric == "length" and r.map == "(all maps)")
    assert pooled.worse and pooled.difference == pytest.approx(1.0)
    assert found.text.startswith(f"all maps pooled, {comparison.n_pairs} pairs: ")
    text, interval = rounding.interval_cell(
        pooled.difference, pooled.ci_low, pooled.ci_high, CATALOGUE["length"], signed=True
    )
    assert f"length worse ({text} cells {interval}, Holm p " in found.text
    assert "success worse (−12 points, 12 problems, Holm p " in found.text
    assert "turns no clear difference (0 [0, 0], Holm p 1)" in found.text
    assert found.evidence == views.COMPARISONS_ANCHOR


def test_a_question_is_one_function(evidence):
    def claims(e: Evidence) -> list[Finding]:
        return [Finding("The paper's claim", f"{len(e.results.trials)} trials read.", "claims")]

    extended = findings(evidence, (*QUESTIONS, claims))
    assert extended[-1] == Finding("The paper's claim", "32 trials read.", "claims")
    assert extended[:-1] == findings(evidence)


def test_comparison_tables_are_one_per_metric_with_the_differing_rows_first(evidence):
    (comparison,) = evidence.comparisons
    shown = views.comparison_tables([comparison], evidence.results.metrics, "aco-classic", None)
    assert [t.title for t in shown] == [
        "Success rate (paired)", "Length, cells (paired)", "Turns (paired)",
        "Runtime, s (paired)",
    ]  # fmt: skip
    length = shown[1]
    assert length.columns[3] == "Baseline aco-classic"
    verdicts = [row[-1].text for row in length.rows]
    assert list(length.shown) == [i for i, v in enumerate(verdicts) if v != "–"]
    assert [length.row_classes[i] for i in length.shown] == ["worse"] * len(length.shown)
    turns = shown[2]
    assert turns.shown == ()  # equal turns: no row differs


def test_tied_planners_with_their_own_trials_and_intervals_each_say_theirs(tmp_path):
    """A* runs once per problem while a colony runs every seed: tied on 100% success, the two
    differ in trials and interval, and the sentence must not give one's figures for both."""
    trials = paired_trials([wall_map()], range(8), length_shift=1.0)
    for trial in paired_trials([wall_map()], [0], baseline="astar", candidate="astar-again"):
        if trial.label == "astar":
            trials.append(trial)
    results = load_results(write_store(tmp_path / "r.db", trials))
    text = next(f.text for f in findings(_evidence(results)) if f.question.startswith("Best on"))
    assert "most successes: aco-classic and aco-modified, 100% of 8 trials each" in text
    assert "astar, 100% of 1 trial (95% CI [21, 100])" in text
    assert "every planner" not in text.split(";")[0]


def test_a_planner_that_never_finds_a_path_is_not_the_fastest(tmp_path):
    """Runtime is a cost over all trials: a planner that fails every run (here as fast as the
    other) is left out of "fastest", which ranks the planners that found a path."""
    trials = paired_trials([wall_map()], range(6), candidate_fails=range(6))
    results = load_results(write_store(tmp_path / "r.db", trials))
    text = next(f.text for f in findings(_evidence(results)) if f.question.startswith("Best on"))
    assert "fastest: aco-classic, median runtime" in text
    assert "most successes: aco-classic, 100% of 6 trials" in text
