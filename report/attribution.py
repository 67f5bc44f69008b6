"""Which of the paper's mechanisms carry each of its claims, and by how much (docs/report.md,
"Which mechanisms carry each claim").

The suite declares, in `[report.attribution]` (`antbench.benchmarks.suite_attribution`, stored
with the run), which label adds one mechanism to which label or removes one from it, which
mechanisms are readings of ours, and the labels the paper's claims are judged against besides
the reference (Ant System with the candidate's own dead-end handling). Nothing here knows a
planner or a parameter. Each declared label is judged on each claim as a pair (the side without
the mechanism as baseline, the side with it as candidate) by the claims' own rule
(`antbench.report.paper_claims.evaluate_pair`: the claim's maps, the problem as the unit, the
pooled hierarchical bootstrap interval, Holm over the pair's tests; docs/statistics.md). A
mechanism **carries** a claim when one of its pairs supports it and none goes against it; it
**works against** a claim when a pair is worse in the claim's deciding test or on more than half
of its maps, and better in none.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from antbench.report import rounding, tables
from antbench.report.compare import SUCCESS, compare_labels
from antbench.report.content import Cell, Finding, ReportContent, TableItem, counted
from antbench.report.errors import ReportError
from antbench.report.paper_claims import (
    PARTLY,
    SUPPORTED,
    ClaimResult,
    evaluate_claims,
    family_words,
)
from antbench.report.views import anchor, difference_unit
from antbench.results.catalogue import Catalogue
from antbench.results.claims import CLAIMS, EVERY_FAMILY, ClaimSpec
from antbench.results.reader import Results

ADDS, REMOVES = "adds", "removes"
# a mechanism's standing on one claim, over all its declared pairs
CARRIES = "carries"
SOME_MAPS = "carries on some maps"
AGAINST = "works against"
DEPENDS = "helps one colony and hurts the other"
NO_EFFECT = "no effect shown"
STANDINGS = (CARRIES, SOME_MAPS, AGAINST, DEPENDS, NO_EFFECT)
# how a claim's sentence opens each group of mechanisms
LEADS = {
    CARRIES: "Carried by",
    SOME_MAPS: "Carried on some maps by",
    AGAINST: "Works against it",
    DEPENDS: "Helps one colony and hurts the other",
    NO_EFFECT: "No effect shown",
}
TITLE = "Which mechanisms carry each claim"
ANCHOR = anchor(TITLE)
QUESTION = "Which mechanisms carry it"
CSV_COLUMNS = (
    "claim", "metric", "mechanism", "way", "base", "label", "baseline_label", "candidate_label",
    "reading", "verdict", "kind", "effect", "standing", "maps", "n_problems", "n_pairs",
    "difference", "ci_low", "ci_high", "p_holm",
)  # fmt: skip


@dataclass(frozen=True)
class Entry:
    """One declared label: the label it is measured against and the mechanism it adds or
    removes."""

    label: str
    base: str
    mechanism: str
    way: str  # ADDS or REMOVES
    reading: str = ""  # the suite's sentence when the mechanism is a reading of ours

    @property
    def pair(self) -> tuple[str, str]:
        """(baseline, candidate): the side with the mechanism is always the candidate."""
        return (self.base, self.label) if self.way == ADDS else (self.label, self.base)

    @property
    def how(self) -> str:
        return f"{'added to' if self.way == ADDS else 'removed from'} {self.base}"


@dataclass(frozen=True)
class Credit:
    """One declared pair judged on one claim."""

    claim: ClaimSpec
    entry: Entry
    result: ClaimResult

    @property
    def effect(self) -> str:
        """CARRIES (the pair supports the claim), SOME_MAPS (supports it on some of its maps
        only), AGAINST, or NO_EFFECT."""
        if self.result.kind == SUPPORTED:
            return CARRIES
        if self.result.kind == PARTLY:
            return SOME_MAPS
        return AGAINST if _goes_against(self.result) else NO_EFFECT


@dataclass
class Attribution:
    """The attribution of one store: every declared pair on every claim, and the claims judged
    again against the suite's `against` labels."""

    credits: list[Credit]
    claims: list[ClaimResult]  # the claims pair's results with credits, then the against rows

    def standing(self, claim: ClaimSpec, mechanism: str) -> str:
        effects = {
            c.effect for c in self.credits if c.claim == claim and c.entry.mechanism == mechanism
        }
        helps = CARRIES if CARRIES in effects else SOME_MAPS if SOME_MAPS in effects else ""
        if helps:
            return DEPENDS if AGAINST in effects else helps
        return AGAINST if AGAINST in effects else NO_EFFECT

    def mechanisms(self) -> list[str]:
        return list(dict.fromkeys(c.entry.mechanism for c in self.credits))

    def carriers(self, claim: ClaimSpec, standing: str = CARRIES) -> list[str]:
        return [m for m in self.mechanisms() if self.standing(claim, m) == standing]


def _goes_against(result: ClaimResult) -> bool:
    """Worse in the deciding test or on more than half of the claim's maps, better in none."""
    judgement = result.judgement
    if judgement is None or judgement.better_maps:
        return False
    test = judgement.test
    if judgement.testable and test is not None and test.better:
        return False
    pooled_worse = judgement.testable and test is not None and test.worse
    return pooled_worse or 2 * len(judgement.worse_maps) > len(result.maps)


def declared_entries(settings: Mapping[str, Any], labels: Sequence[str]) -> list[Entry]:
    """The suite's `[report.attribution] labels` whose two labels the store holds."""
    table = settings.get("attribution") or {}
    readings = table.get("readings") or {}
    out = []
    for row in table.get("labels") or ():
        way = ADDS if ADDS in row else REMOVES
        mechanism = str(row.get(way, ""))
        entry = Entry(
            str(row["label"]), str(row["base"]), mechanism, way, readings.get(mechanism, "")
        )
        if entry.label in labels and entry.base in labels and mechanism:
            out.append(entry)
    return out


def evaluate_attribution(
    results: Results,
    claims: Sequence[ClaimResult],
    settings: Mapping[str, Any],
    *,
    alpha: float = 0.05,
    seed: int = 0,
) -> Attribution | None:
    """Every declared pair on every claim, and `claims` (the claims pair's results) given their
    credits and followed by the claims judged against each `against` label; None when the suite
    declares no attribution the store can test."""
    entries = declared_entries(settings, results.labels)
    if not entries or not claims:
        return None
    metrics = _claim_metrics(results)
    credits = []
    for entry in entries:
        baseline, candidate = entry.pair
        try:
            every = compare_labels(results, baseline, candidate, metrics, alpha=alpha, seed=seed)
        except ReportError:
            continue
        judged = evaluate_claims(
            results, entry.pair, settings=settings, comparison=every, alpha=alpha, seed=seed
        )
        credits += [Credit(result.claim, entry, result) for result in judged]
    attribution = Attribution(credits, [])
    candidate = claims[0].candidate
    out = [dataclasses.replace(r, credit=_credit(attribution, r)) for r in claims]
    against = (settings.get("attribution") or {}).get("against") or {}
    for label, says in against.items():
        if label not in results.labels or label == candidate:
            continue
        judged = evaluate_claims(
            results, (label, candidate), settings=settings, alpha=alpha, seed=seed,
            tested_as=f"against {label}",
        )  # fmt: skip
        out += [dataclasses.replace(r, credit=f"the baseline is {says}") for r in judged]
    attribution.claims = out
    return attribution


def _claim_metrics(results: Results) -> list:
    return [
        SUCCESS if claim.metric == SUCCESS.name else results.metrics[claim.metric]
        for claim in CLAIMS
        if claim.metric == SUCCESS.name or claim.metric in results.metrics
    ]


def _credit(attribution: Attribution, result: ClaimResult) -> str:
    """What the claim's own sentence says of the mechanisms that carry it (a reading of ours
    named as one) and of those that work against it."""
    claim = result.claim
    readings = {c.entry.mechanism: c.entry.reading for c in attribution.credits}

    def named(mechanism: str) -> str:
        reading = readings.get(mechanism, "")
        return f"{mechanism} ({reading.split(':')[0]})" if reading else mechanism

    carriers = attribution.carriers(claim)
    some = attribution.carriers(claim, SOME_MAPS)
    against = attribution.carriers(claim, AGAINST)
    text = (
        f"the mechanisms that carry it: {_joined([named(m) for m in carriers])}"
        if carriers
        else "no single mechanism carries it in the attribution pairs"
    )
    if some:
        text += f"; on some of its maps: {_joined([named(m) for m in some])}"
    if against:
        text += f"; works against it: {_joined([named(m) for m in against])}"
    return text


def _joined(items: Sequence[str]) -> str:
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


def effect_text(result: ClaimResult, metrics: Catalogue) -> tuple[str, str]:
    """('−3.2 cells', '[−5.1, −1.0]') of the claim's deciding test; success in points, with the
    pooled bootstrap interval."""
    row = result.pooled
    if row is None or not math.isfinite(row.difference):
        return "–", ""
    metric = SUCCESS if row.metric == SUCCESS.name else metrics[row.metric]
    if metric.name == SUCCESS.name:
        text, interval = rounding.interval_cell(
            100 * row.difference, 100 * row.ci_low, 100 * row.ci_high, None, signed=True
        )
    else:
        text, interval = rounding.interval_cell(
            row.difference, row.ci_low, row.ci_high, metric, signed=True
        )
        text = text.removesuffix("%")
    return text + difference_unit(metric, result.iteration_unit), interval


def _over(result: ClaimResult) -> str:
    judgement = result.judgement
    if judgement is None or judgement.test is None:
        return ""
    return f"over {counted(judgement.units, judgement.unit[:-1])}"


def _clause(credit: Credit, metrics: Catalogue) -> str:
    """'added to X: length −3.2 cells [−5.1, −1.0] over 22 problems, Holm p 0.001, supported'."""
    result = credit.result
    row = result.pooled
    if row is None:
        return f"{credit.entry.how}: {result.verdict}"
    label = "success" if row.metric == SUCCESS.name else metrics[row.metric].label.lower()
    text, interval = effect_text(result, metrics)
    shown = f"{text} {interval}".strip()
    return (
        f"{credit.entry.how}: {label} {shown} {_over(result)}, Holm p "
        f"{rounding.pvalue(row.p_holm)}, {result.verdict}"
    )


def claim_sentence(attribution: Attribution, claim: ClaimSpec, metrics: Catalogue) -> str:
    """The groups of mechanisms for one claim, each named with every pair's numbers."""
    groups: dict[str, list[str]] = {standing: [] for standing in STANDINGS}
    for mechanism in attribution.mechanisms():
        standing = attribution.standing(claim, mechanism)
        mine = [
            c for c in attribution.credits if c.claim == claim and c.entry.mechanism == mechanism
        ]
        if standing == NO_EFFECT:
            groups[standing].append(mechanism)
            continue
        parts = ([mine[0].entry.reading] if mine[0].entry.reading else []) + [
            _clause(c, metrics) for c in mine
        ]
        groups[standing].append(f"{mechanism} ({'; '.join(parts)})")
    return " ".join(
        f"{LEADS[standing]}: {_joined(items)}." for standing, items in groups.items() if items
    )


def findings(attribution: Attribution, metrics: Catalogue) -> list[Finding]:
    claims = list(dict.fromkeys(c.claim for c in attribution.credits))
    return [
        Finding(
            question=f"{QUESTION}: {claim.name}",
            text=claim_sentence(attribution, claim, metrics),
            evidence=ANCHOR,
        )
        for claim in claims
    ]


def as_dicts(attribution: Attribution) -> list[dict[str, Any]]:
    rows = []
    for credit in attribution.credits:
        result, entry = credit.result, credit.entry
        row = result.pooled
        judgement = result.judgement
        rows.append(
            {
                "claim": credit.claim.name,
                "metric": credit.claim.metric,
                "mechanism": entry.mechanism,
                "way": entry.way,
                "base": entry.base,
                "label": entry.label,
                "baseline_label": result.baseline,
                "candidate_label": result.candidate,
                "reading": entry.reading,
                "verdict": result.verdict,
                "kind": result.kind,
                "effect": credit.effect,
                "standing": attribution.standing(credit.claim, entry.mechanism),
                "maps": "; ".join(result.maps),
                "n_problems": judgement.units
                if judgement is not None and judgement.pooled
                else None,
                "n_pairs": row.n_pairs if row is not None else None,
                **{
                    key: getattr(row, key) if row is not None else None
                    for key in ("difference", "ci_low", "ci_high", "p_holm")
                },
            }
        )
    return rows


def table(attribution: Attribution, metrics: Catalogue, csv: Path | None) -> TableItem:
    """One row per declared pair, one column per claim: the effect of the mechanism (the side
    with it minus the side without), its interval, the verdict."""
    claims = list(dict.fromkeys(c.claim for c in attribution.credits))
    by_key = {(c.entry.label, c.claim.key): c for c in attribution.credits}
    entries = list(dict.fromkeys(c.entry for c in attribution.credits))
    rows = []
    for entry in entries:
        cells = [Cell(entry.mechanism, sort=entry.mechanism, numeric=False), _cell(entry.how)]
        for claim in claims:
            credit = by_key.get((entry.label, claim.key))
            if credit is None:
                cells.append(_cell("–"))
                continue
            text, interval = effect_text(credit.result, metrics)
            detail = f"{interval} {credit.result.verdict}, {_over(credit.result)}".strip(", ")
            cells.append(
                Cell(
                    text,
                    detail,
                    sort=credit.result.pooled.difference if credit.result.pooled else None,
                )
            )
        rows.append(tuple(cells))
    headers = tuple(_header(attribution, claim, metrics) for claim in claims)
    return TableItem(
        title=TITLE,
        anchor=ANCHOR,
        caption=(
            "each mechanism the suite declares ([report.attribution]), added alone to a colony "
            "or removed alone from one, judged on each of the paper's claims by the claims' rule "
            "(the claim's maps, the problem as the unit, the pooled 95% hierarchical bootstrap "
            "interval and Holm p; docs/statistics.md): the difference is the side with the "
            "mechanism minus the side without it, so a negative length, turns or iteration "
            "difference and a positive success difference favour the mechanism. A mechanism "
            "carries a claim when one of its pairs supports it and none goes against it"
        ),
        columns=("Mechanism", "Tested as", *headers),
        rows=rows,
        csv=csv,
    )


def _header(attribution: Attribution, claim: ClaimSpec, metrics: Catalogue) -> str:
    metric = (
        "success, points"
        if claim.metric == SUCCESS.name
        else rounding.unit_label(metrics[claim.metric]).lower()
    )
    families = next((c.result.families for c in attribution.credits if c.claim == claim), ())
    where = "every map" if families == (EVERY_FAMILY,) else family_words(families)
    return f"{claim.name} ({metric}; {where})"


def add_to_report(
    content: ReportContent, attribution: Attribution | None, metrics: Catalogue, folder: Path
) -> list[Finding]:
    """Write the attribution's CSV and table into the report; its sentences (none without one)."""
    if attribution is None or not attribution.credits:
        return []
    csv = tables.write_csv(as_dicts(attribution), folder / "attribution.csv", CSV_COLUMNS)
    content.csv_files.append(csv)
    content.tables.append(table(attribution, metrics, csv))
    return findings(attribution, metrics)


def _cell(text: str) -> Cell:
    return Cell(text, sort=text, numeric=False)
