"""The summary at the top of the report: one sentence per question the stored suite answers.

Each question is one function `(Evidence) -> list[Finding]` in QUESTIONS; a function returns no
finding when the store cannot answer its question. Adding a question (the paper's claims, an
equal-budget result) is one more function appended to QUESTIONS. Every sentence carries its number
and interval and names the table or figure that holds the evidence.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from antbench.report import rounding
from antbench.report.compare import ALL_MAPS, SUCCESS, Comparison, Row
from antbench.report.content import Finding, counted
from antbench.report.paper_claims import ClaimResult
from antbench.report.views import claim_numbers, difference_text, difference_unit
from antbench.results.catalogue import Metric
from antbench.results.reader import Results

TIE = 1e-9  # relative: medians this close count as a tie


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


Question = Callable[[Evidence], list[Finding]]


def _names(labels: Sequence[str], everyone: int) -> str:
    if len(labels) == everyone and everyone > 1:
        return "every planner"
    if len(labels) <= 2:
        return " and ".join(labels)
    return ", ".join(labels[:-1]) + " and " + labels[-1]


def _best(rows: Sequence[dict[str, Any]], key: str, higher: bool) -> list[dict[str, Any]]:
    """The rows with the best finite value of `key` (ties within TIE)."""
    finite = [r for r in rows if isinstance(r.get(key), float | int) and math.isfinite(r[key])]
    if not finite:
        return []
    top = (max if higher else min)(r[key] for r in finite)
    return [r for r in finite if abs(r[key] - top) <= TIE * max(1.0, abs(top))]


def _median_clause(rows: Sequence[dict[str, Any]], metric: Metric, criterion: str) -> str | None:
    # a cost over all trials (runtime) ranks only planners that found a path at all: a planner
    # that fails at once is not the fastest
    ranked = [r for r in rows if metric.over != "all" or (r.get("success_rate") or 0) > 0]
    best = _best(ranked, f"{metric.name}_median", metric.higher_is_better)
    if not best:
        return None
    unit = "" if metric.unit in ("", rounding.FRACTION) else f" {metric.unit}"

    def detail(row: dict[str, Any], shared: bool) -> str:
        text, quartiles = rounding.median_cell(
            row[f"{metric.name}_median"], row[f"{metric.name}_q1"], row[f"{metric.name}_q3"], metric
        )
        return f"{text}{unit} (quartiles {quartiles})"

    noun = metric.label.lower()
    return f"{criterion}: {_tied(best, len(rows), detail, f'median {noun} ')}"


def _tied(
    best: Sequence[dict[str, Any]],
    everyone: int,
    detail: Callable[[dict[str, Any], bool], str],
    lead: str,
) -> str:
    """'who, lead DETAIL' for the planners tied on the headline number, grouped by their detail:
    tied planners can still differ in trials, interval or quartiles, and each group says its own.
    `detail(row, shared)` is told whether several planners share it (for "each")."""
    groups: dict[str, list[dict[str, Any]]] = {}
    for row in best:
        groups.setdefault(detail(row, False), []).append(row)
    whole = everyone if len(groups) == 1 else 0
    clauses = []
    for rows in groups.values():
        who = _names([r["planner_label"] for r in rows], whole)
        clauses.append(f"{who}, {lead}{detail(rows[0], len(rows) > 1)}")
    return "; ".join(clauses)


def _success_detail(row: dict[str, Any], shared: bool) -> str:
    rate, interval = rounding.percent(
        row["success_rate"], row["success_ci_low"], row["success_ci_high"]
    )
    each = " each" if shared else ""
    return f"{rate} of {counted(row['trials'], 'trial')}{each} (95% CI {interval})"


def best_per_family(evidence: Evidence) -> list[Finding]:
    """Which planner is best on each map family for success, length, turns and runtime."""
    metrics = evidence.results.metrics
    findings = []
    for family in dict.fromkeys(r["family"] for r in evidence.family_rows):
        rows = [r for r in evidence.family_rows if r["family"] == family]
        maps = {m.name for m in evidence.results.maps.values() if m.family == family}
        clauses = []
        top = _best(rows, "success_rate", higher=True)
        if top:
            lead = "most successes" if top[0]["success_rate"] > 0 else "no planner found a path"
            clauses.append(f"{lead}: {_tied(top, len(rows), _success_detail, '')}")
        # relative to the optimum when the store knows it, so that map sizes do not mix
        length = "gap" if "gap" in metrics and _best(rows, "gap_median", False) else "length"
        for name, criterion in (
            (length, "shortest paths"),
            ("turns", "fewest turns"),
            ("runtime_s", "fastest"),
        ):
            if name in metrics:
                clause = _median_clause(rows, metrics[name], criterion)
                if clause:
                    clauses.append(clause)
        if clauses:
            findings.append(
                Finding(
                    question=f"Best on {family} maps ({len(maps)} map{'s' * (len(maps) != 1)})",
                    text="; ".join(clauses) + ".",
                    evidence=evidence.family_anchor,
                )
            )
    return findings


def _headline(comparison: Comparison, metric: str) -> Row | None:
    """The pooled row of a metric, or the only map's row when the store has one map."""
    rows = [r for r in comparison.rows if r.metric == metric]
    pooled = [r for r in rows if r.map == ALL_MAPS]
    return pooled[0] if pooled else (rows[0] if len(rows) == 1 else None)


def candidates_against_baseline(evidence: Evidence) -> list[Finding]:
    """Does each other planner beat the baseline: the pooled paired test of every metric."""
    findings = []
    for comparison in evidence.comparisons:
        clauses = []
        pairs = 0
        for name in dict.fromkeys(r.metric for r in comparison.rows):
            row = _headline(comparison, name)
            if row is None or row.n_pairs == 0:
                continue
            metric = comparison.metrics.get(name, SUCCESS)
            pairs = max(pairs, row.n_pairs)
            diff, interval = difference_text(row, metric)
            unit = difference_unit(metric)
            word = "worse" if row.worse else "better" if row.better else "no clear difference"
            label = "success" if metric.name == SUCCESS.name else metric.label.lower()
            gap = ", " if metric.name == SUCCESS.name else " "
            clauses.append(
                f"{label} {word} ({diff}{unit}{gap}{interval}, Holm p "
                f"{rounding.pvalue(row.p_holm)})"
            )
        if clauses:
            where = "all maps pooled" if any(r.map == ALL_MAPS for r in comparison.rows) else (
                "its one map")  # fmt: skip
            findings.append(
                Finding(
                    question=f"{comparison.candidate} against {comparison.baseline}",
                    text=f"{where}, {pairs} pairs: " + "; ".join(clauses) + ".",
                    evidence=evidence.comparisons_anchor,
                )
            )
    return findings


def paper_claims(evidence: Evidence) -> list[Finding]:
    """Each claim of the paper with its verdict and the pooled test behind it."""
    findings = []
    for result in evidence.claims:
        shown = claim_numbers(result, evidence.results.metrics)
        if shown:
            where = "all its maps pooled" if shown["where"] == ALL_MAPS else shown["where"]
            interval = f" {shown['interval']}" if shown["interval"] else ""
            numbers = (
                f"; {shown['label']} {shown['baseline']} ({result.baseline}) against "
                f"{shown['candidate']} ({result.candidate}), difference "
                f"{shown['difference']}{interval}, Holm p {shown['p']}, {where}, "
                f"{shown['pairs']} pairs"
            )
        else:
            numbers = ""
        findings.append(
            Finding(
                question=f"The paper's claim: {result.claim.name}",
                text=f"{result.verdict}: {result.reason}{numbers}.",
                evidence=evidence.claims_anchor,
            )
        )
    return findings


QUESTIONS: tuple[Question, ...] = (best_per_family, candidates_against_baseline, paper_claims)


def findings(evidence: Evidence, questions: Sequence[Question] = QUESTIONS) -> list[Finding]:
    """Every question's findings, in the order of `questions`."""
    return [finding for question in questions for finding in question(evidence)]
