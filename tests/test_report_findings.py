"""The report's summary and its readable tables: rounding by spread, human headers, findings
written from the data, comparisons grouped by metric with the differing rows first."""

from __future__ import annotations

import math

import pytest
from report_fixtures import open_map, paired_trials, wall_map, write_store

from antbench.report import rounding, tables, views
from antbench.report.comparable import headline_metrics
from antbench.report.compare import ALL_MAPS, Row, compare_labels, parse_metrics
from antbench.report.content import Finding
from antbench.report.findings import QUESTIONS, Evidence, findings, metric_clause
from antbench.report.judgement import MEDIAN_ONLY, NO_DIFFERENCE, judge
from antbench.report.verdict import verdict_table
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


def test_the_verdict_table_marks_the_best_of_each_column_within_its_family(evidence):
    table = verdict_table(evidence.family_rows, evidence.results.metrics, None)
    assert table.columns == (
        "Family", "Planner", "Trials", "Success [95% CI]", "Median gap to own optimum, %",
        "Median turns", "Median runtime, s (all trials)",
    )  # fmt: skip
    rows = {(r[0].sort, r[1].text): r for r in table.rows}
    # the candidate failed once in 8 and is 1 cell longer: the baseline has the success and gap
    classic, modified = rows[("trap", "aco-classic")], rows[("trap", "aco-modified")]
    assert classic[3].best and not modified[3].best
    assert classic[3].text == "100%" and classic[3].detail == "[68, 100]"
    assert classic[4].best and not modified[4].best
    baseline = next(
        r for r in evidence.family_rows
        if r["family"] == "trap" and r["planner_label"] == "aco-classic"
    )  # fmt: skip
    gap, _ = rounding.median_cell(
        baseline["gap_median"], baseline["gap_q1"], baseline["gap_q3"], CATALOGUE["gap"]
    )
    assert classic[4].text == gap
    # equal median turns: a tie marks both
    assert classic[5].best and modified[5].best
    # the family is named on its first row only
    assert [r[0].text for r in table.rows] == ["random", "", "trap", ""]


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
    text, interval = rounding.interval_cell(
        pooled.difference, pooled.ci_low, pooled.ci_high, CATALOGUE["length"], signed=True
    )
    # each metric says its unit and n: the problems the pooled test counts
    assert f"length worse over 12 problems ({text} cells {interval}, Holm p " in found.text
    assert "success worse over 12 problems (−12 points, Holm p " in found.text
    assert "turns no detectable difference over 12 problems (0 [0, 0], Holm p 1)" in found.text
    assert found.evidence == views.COMPARISONS_ANCHOR


def test_too_few_problems_is_said_and_the_maps_tests_reported_instead(evidence):
    """Two problems: the pooled test cannot fall below p 0.5, so the sentence says so once and
    gives each metric's per-map tests (the map's rows of the comparison table)."""
    (comparison,) = evidence.comparisons
    found = next(f for f in findings(evidence) if f.question == "aco-modified against aco-classic")
    assert found.text.startswith(
        "too few problems to test over 2 problems (its p cannot fall below 0.5); per map: "
    )
    worse = [r for r in comparison.rows if r.metric == "length" and r.worse]
    assert len(worse) == 2  # +1 cell on every seed of both maps
    shown = " and ".join(rounding.pvalue(r.p_holm) for r in worse)
    assert f"length worse on 2 of 2 maps (Holm p {shown})" in found.text
    assert "turns no detectable difference on any of 2 maps" in found.text


def test_the_summary_speaks_of_the_requested_comparisons_only(tmp_path):
    """Without `[report] compare`, the reference against its candidate (declared standings),
    not the baseline against every label; with it, exactly the suite's pairs."""
    from antbench.report.build import build_report

    trials = paired_trials([wall_map(), open_map()], range(4), length_shift=1.0)
    trials += [
        t for t in paired_trials([wall_map(), open_map()], range(4), baseline="astar")
        if t.label == "astar"
    ]  # fmt: skip
    db = write_store(tmp_path / "r.db", trials)
    build_report(db, tmp_path / "out", workers=1)
    questions = [
        line.split(":**")[0] for line in (tmp_path / "out" / "report.md").read_text().splitlines()
        if line.startswith("- **")
    ]  # fmt: skip
    assert [q for q in questions if " against " in q] == ["- **aco-modified against aco-classic"]
    asked = write_store(
        tmp_path / "asked.db", trials, report={"compare": [["astar", "aco-classic"]]}
    )
    build_report(asked, tmp_path / "asked", workers=1)
    text = (tmp_path / "asked" / "report.md").read_text()
    assert "- **aco-classic against astar:**" in text
    assert "- **aco-modified against" not in text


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


def test_tied_planners_are_each_marked_with_their_own_trials_and_intervals(tmp_path):
    """A* runs once per problem while a colony runs every seed: tied on 100% success, all three
    are marked, each with its own trial count and interval."""
    trials = paired_trials([wall_map()], range(8), length_shift=1.0)
    for trial in paired_trials([wall_map()], [0], baseline="astar", candidate="astar-again"):
        if trial.label == "astar":
            trials.append(trial)
    results = load_results(write_store(tmp_path / "r.db", trials))
    table = verdict_table(tables.family_table(results), results.metrics, None)
    success = {r[1].text: (r[2].text, r[3].text, r[3].detail, r[3].best) for r in table.rows}
    assert success["astar"] == ("1", "100%", "[21, 100]", True)
    assert success["aco-classic"] == success["aco-modified"] == ("8", "100%", "[68, 100]", True)


def test_a_planner_that_never_finds_a_path_is_not_the_fastest(tmp_path):
    """Runtime is a cost over all trials: a planner that fails every run (here as fast as the
    other) is left out of the fastest, which ranks the planners that found a path."""
    trials = paired_trials([wall_map()], range(6), candidate_fails=range(6))
    results = load_results(write_store(tmp_path / "r.db", trials))
    table = verdict_table(tables.family_table(results), results.metrics, None)
    runtime = {r[1].text: r[6].best for r in table.rows}
    assert runtime == {"aco-classic": True, "aco-modified": False}
    success = {r[1].text: r[3].best for r in table.rows}
    assert success == {"aco-classic": True, "aco-modified": False}


def test_a_significant_test_within_the_threshold_is_not_called_undetectable():
    """Most problems tie (median difference 0) while the signed-rank test over the rest is
    significant: the sentence says "no difference at the median" with the test's p and why,
    not "no detectable difference" beside "Holm p < 0.001" (the MovingAI-scale store's
    length of aco-modified against ACS read so)."""

    def row(map_name: str, p_holm: float, difference: float, worse: bool, problems: int) -> Row:
        return Row(
            metric="length", map=map_name, family="random", n_pairs=1676, baseline=43.0,
            candidate=43.0, difference=difference, ci_low=0.0, ci_high=0.00052, pvalue=p_holm,
            p_holm=p_holm, effect=0.4, worse=worse, better=False, n_problems=problems,
        )  # fmt: skip

    rows = [row(ALL_MAPS, 1e-9, 0.0, False, 1676), row("m1", 1e-5, 0.5, True, 0)]
    judgement = judge(rows, "length", 0.05)
    assert judgement.direction == NO_DIFFERENCE and judgement.shift_only
    text = metric_clause(judgement, CATALOGUE["length"], "length")
    assert text.startswith(f"length {MEDIAN_ONLY} over 1676 problems (")
    assert "Holm p < 0.001: the test finds a shift" in text and "detectable" not in text
    # not significant: the usual words
    quiet = judge([row(ALL_MAPS, 0.5, 0.0, False, 1676)], "length", 0.05)
    assert not quiet.shift_only
    assert "length no detectable difference over 1676 problems" in metric_clause(
        quiet, CATALOGUE["length"], "length"
    )
