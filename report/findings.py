"""The summary's sentences: one per requested comparison, then one per claim of the paper.

Each question is one function `(Evidence) -> list[Finding]` in QUESTIONS; a function returns no
finding when the store cannot answer its question. Every sentence reads a comparison through
`antbench.report.judgement` and says, per metric, its unit and n: "over 18 problems" when the
pooled test (the problem as the unit) can decide, else "too few problems to test" with the maps'
own tests instead ("worse on 2 of 2 maps, Holm p 0.016 and 0.0059"). The numbers are those of
the comparison tables, rounded as they round them. Which planner is best on each map family is
the verdict table's (`antbench.report.verdict`), not a sentence.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from antbench.report import rounding
from antbench.report.compare import SUCCESS, Comparison, Row
from antbench.report.content import Finding, counted
from antbench.report.judgement import NOT_TESTED, SHIFT_NOTE, TOO_FEW, Judgement, judge
from antbench.report.paper_claims import ClaimResult
from antbench.report.views import claim_numbers, difference_text, difference_unit
from antbench.results.catalogue import Metric
from antbench.results.reader import Results

MOST_P_VALUES = 3  # a tally names the maps' Holm p-values up to this many maps


@dataclass(frozen=True)
class Evidence:
    """What the questions read: the store, the summary rows per family, the paired tests."""

    results: Results
    family_rows: Sequence[dict[str, Any]]
    comparisons: Sequence[Comparison]
    baseline: str
    family_anchor: str
    comparisons_anchor: str
    claims: Sequence[ClaimResult] = ()
    claims_anchor: str = ""
    # the comparisons the summary speaks of, (baseline, candidate); () means every comparison
    requested: Sequence[tuple[str, str]] = ()
    # label -> its planner's family: a length across families is an absolute length
    family: Mapping[str, str] = field(default_factory=dict)


Question = Callable[[Evidence], list[Finding]]


def metric_name(metric: Metric, comparison: Comparison, family: Mapping[str, str]) -> str:
    """The metric as a sentence names it: 'success', 'turns', and a length of two planner
    families 'absolute length' (each family's paths are measured against its own optimum: grid
    or any-angle; the gap compares like with like)."""
    if metric.name == SUCCESS.name:
        return "success"
    name = metric.label.lower()
    base, cand = family.get(comparison.baseline), family.get(comparison.candidate)
    if metric.unit == "cells" and base and cand and base != cand:
        return f"absolute {name}"
    return name


def _p_values(rows: Sequence[Row]) -> str:
    shown = [rounding.pvalue(r.p_holm) for r in rows]
    return shown[0] if len(shown) == 1 else ", ".join(shown[:-1]) + " and " + shown[-1]


def tally(judgement: Judgement) -> str:
    """'worse on 2 of 2 maps (Holm p 0.016 and 0.0059)', with 'better on ...' after it; '' when
    no map's own test found a difference."""
    total = len(judgement.tested_maps)
    parts = []
    for word, rows in (("worse", judgement.worse_maps), ("better", judgement.better_maps)):
        if rows:
            ps = f" (Holm p {_p_values(rows)})" if len(rows) <= MOST_P_VALUES else ""
            parts.append(f"{word} on {len(rows)} of {counted(total, 'map')}{ps}")
    return " and ".join(parts)


def _numbers(row: Row, metric: Metric, pooled: bool, iterations: str) -> str:
    """'+3.9 cells [1.8, 6.4], Holm p 0.5'; success: '+14 points, b=0 c=10, Holm p 0.037' (a
    pooled row's detail is its problem count, which the clause says already)."""
    diff, interval = difference_text(row, metric)
    unit = difference_unit(metric, iterations)
    if metric.name == SUCCESS.name:
        detail = f"{diff}{unit}" + (f", {interval}" if interval and not pooled else "")
    else:
        detail = f"{diff}{unit} {interval}".strip()
    return f"{detail}, Holm p {rounding.pvalue(row.p_holm)}"


def _where(judgement: Judgement) -> str:
    if judgement.pooled:
        return f"over {counted(judgement.units, 'problem')}"
    return f"on its one map over {counted(judgement.units, 'pair')}"


def too_few_lead(judgement: Judgement) -> str:
    """'too few problems to test over 2 problems (its p cannot fall below 0.5)'."""
    few = "too few problems to test" if judgement.pooled else "too few pairs to test"
    return f"{few} {_where(judgement)} (its p cannot fall below {judgement.floor:.2g})"


def per_map_clause(judgement: Judgement, name: str) -> str:
    """'length worse on 2 of 2 maps (Holm p 0.016 and 0.0059)', or no difference on any."""
    found = tally(judgement)
    if not found:
        found = f"no detectable difference on any of {counted(len(judgement.tested_maps), 'map')}"
    return f"{name} {found}"


def metric_clause(judgement: Judgement, metric: Metric, name: str, iterations: str = "") -> str:
    """One metric's part of a comparison's sentence (docs/report.md, "Summary")."""
    direction = judgement.direction
    if direction == NOT_TESTED:
        return f"{name} not tested (no pairs with a value on both sides)"
    if direction == TOO_FEW:
        return f"{name} {too_few_lead(judgement)}; per map, {per_map_clause(judgement, name)}"
    test = judgement.test
    assert test is not None
    numbers = _numbers(test, metric, judgement.pooled, iterations)
    if judgement.shift_only:
        numbers += f": {SHIFT_NOTE}"
    clause = f"{name} {judgement.direction_text} {_where(judgement)} ({numbers})"
    per_map = tally(judgement)
    if per_map and judgement.pooled:
        clause += f", {per_map}"
    return clause


def comparison_sentence(comparison: Comparison, family: Mapping[str, str]) -> str:
    """Every metric of one comparison, each with its unit and n. When no metric's pooled test
    can decide and all have the same problems, that is said once, then each metric per map."""
    judged = []
    for name in dict.fromkeys(r.metric for r in comparison.rows):
        metric = comparison.metrics.get(name, SUCCESS)
        shown = metric_name(metric, comparison, family)
        judged.append((judge(comparison.rows, name, comparison.alpha), metric, shown))
    few = [j for j, _, _ in judged if j.direction == TOO_FEW]
    if judged and len(few) == len(judged) and len({(j.units, j.unit) for j in few}) == 1:
        maps = "; ".join(per_map_clause(j, shown) for j, _, shown in judged)
        return f"{too_few_lead(few[0])}; per map: {maps}."
    clauses = [metric_clause(j, m, shown, comparison.iteration_unit) for j, m, shown in judged]
    return "; ".join(clauses) + "."


def requested_comparisons(evidence: Evidence) -> list[Finding]:
    """One sentence per requested comparison: better, worse, no detectable difference or too
    few problems to test, per metric."""
    wanted = list(evidence.requested)
    chosen = [c for c in evidence.comparisons if not wanted or (c.baseline, c.candidate) in wanted]
    chosen.sort(key=lambda c: wanted.index((c.baseline, c.candidate)) if wanted else 0)
    return [
        Finding(
            question=f"{comparison.candidate} against {comparison.baseline}",
            text=comparison_sentence(comparison, evidence.family),
            evidence=evidence.comparisons_anchor,
        )
        for comparison in chosen
        if comparison.rows
    ]


def paper_claims(evidence: Evidence) -> list[Finding]:
    """Each claim of the paper with its verdict, why, and the test behind it."""
    findings = []
    for result in evidence.claims:
        shown = claim_numbers(result, evidence.results.metrics)
        judgement = result.judgement
        numbers = ""
        if shown and judgement is not None and judgement.testable:
            where = (
                f"over {counted(judgement.units, 'problem')}"
                if judgement.pooled
                else f"on its one map over {counted(judgement.units, 'pair')}"
            )
            interval = f" {shown['interval']}" if shown["interval"] else ""
            numbers = (
                f"; {shown['label']} {shown['baseline']} ({result.baseline}) against "
                f"{shown['candidate']} ({result.candidate}) {where}, difference "
                f"{shown['difference']}{interval}, Holm p {shown['p']}"
            )
        tested = f" ({result.tested_as})" if result.tested_as else ""
        findings.append(
            Finding(
                question=f"The paper's claim: {result.claim.name}{tested}",
                text=f"{result.verdict}: {result.reason}{numbers}"
                f"{'; ' + result.credit if result.credit else ''}.",
                evidence=evidence.claims_anchor,
            )
        )
    return findings


QUESTIONS: tuple[Question, ...] = (requested_comparisons, paper_claims)


def findings(evidence: Evidence, questions: Sequence[Question] = QUESTIONS) -> list[Finding]:
    """Every question's findings, in the order of `questions`."""
    return [finding for question in questions for finding in question(evidence)]
