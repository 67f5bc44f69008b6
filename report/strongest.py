"""The strongest standard colony on each map family, named, and the candidate tested against it
(docs/report.md, "The strongest standard colony per family").

A benchmark is only as good as its weakest baseline, so beside its declared pairs the report
finds, on each map family, the standard colony a reader would pick if they knew the results, and
tests the candidate against that one. Nothing here knows a planner or a parameter by name:

- the **candidate** is the first "candidate" label of the store (those with their planner's
  defaults first, `antbench.report.roles`);
- the **standard colonies** are the labels whose planner declares the standing "reference" or
  "standard" and the candidate's planner family, run with any parameters the suite sets (ants that
  die, stepping back, ...), except a label the suite's `[report.attribution]` declares as one of
  the candidate's mechanisms added to a colony: that is a probe of a mechanism, not a standard
  colony, unless the suite also names it as a baseline the claims are judged against
  (`[report.attribution] against`);
- the **strongest** (RULE) is chosen over the family's problems, each problem one unit: the highest
  success rate (the mean over problems of each problem's rate over its seeds), ties broken by the
  lower median gap to the own optimum (the median over problems of each problem's median over its
  successful seeds; the length where the store has no optimum), then by the lower median runtime
  (likewise over all seeds), then by suite order.

The test is the report's paired comparison (`antbench.report.compare.compare_labels`) on the
family's maps alone: per metric each map's test and the pooled test over the family's problems
(the problem as the unit), Holm over each metric's tests (its maps and the pooled one), read
through `antbench.report.judgement` ("too few problems to test" when the pooled test cannot decide).
The strongest is selected on the same trials it is then tested on, which favours it (the winner's
curse): a "better" verdict for the candidate is conservative, a "worse" one may overstate the
gap. Every sentence says so.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from statistics import mean, median
from typing import Any

from antbench.report import rounding, tables
from antbench.report.attribution import declared_entries
from antbench.report.compare import COLUMNS as COMPARISON_COLUMNS
from antbench.report.compare import SUCCESS, Comparison, as_dicts, compare_labels
from antbench.report.content import Cell, Finding, ReportContent, TableItem, counted
from antbench.report.errors import ReportError
from antbench.report.findings import comparison_sentence, tally
from antbench.report.judgement import NOT_TESTED, SHIFT_NOTE, TOO_FEW, judge
from antbench.report.roles import STANDARD, Roles
from antbench.report.views import anchor, difference_text, difference_unit
from antbench.results.catalogue import ITERATIONS, Catalogue, Metric
from antbench.results.reader import Results, TrialRecord

TITLE = "The strongest standard colony per family"
ANCHOR = anchor(TITLE)
QUESTION = "Against the strongest standard colony on "  # + "{family} maps, {label}"
AGAINST_IT = ". Against it: "  # between a sentence's selection and its tests
NO_PAIRS = "no paired trials."  # the tests' part when the two labels share no problem and seed
RULE = (
    "the highest success rate (the mean over the family's problems of each problem's rate over "
    "its seeds), ties broken by the lower median gap to the optimum (the median over problems of "
    "each problem's median over its successful seeds; the length where the store knows no "
    "optimum), then by the lower median runtime (likewise, over all seeds)"
)
SHORT_RULE = "highest success, then lowest median gap, then lowest runtime, per problem over seeds"
CURSE = (
    "chosen on the same trials it is tested on, which favours it (the winner's curse): a better "
    "verdict for {candidate} is conservative, a worse one may overstate"
)
GAP, LENGTH, RUNTIME = "gap", "length", "runtime_s"
STANDING_COLUMNS = (
    "family", "label", "settings", "strongest", "rank", "problems", "success", "median_gap",
    "median_length", "median_runtime_s", "candidate_label",
)  # fmt: skip
TEST_COLUMNS = ("map_family", "baseline_label", "candidate_label", *COMPARISON_COLUMNS)


@dataclass(frozen=True)
class Standing:
    """One standard colony on one family: per-problem medians over seeds, summarised over the
    family's problems."""

    label: str
    settings: str  # the parameters the suite sets, as said ("its planner's defaults")
    problems: int
    success: float  # mean over problems of each problem's success rate
    gap: float  # median over problems of each problem's median (nan: never successful)
    length: float
    runtime: float  # median over problems of each problem's median runtime, all seeds

    def key(self, by_gap: bool) -> tuple[float, float, float]:
        """What the rule ranks by, the smaller the stronger."""
        path = self.gap if by_gap else self.length
        return (-self.success, _or_inf(path), _or_inf(self.runtime))


@dataclass(frozen=True)
class Strongest:
    """One family: its standard colonies ranked by the rule, and the candidate's comparison with
    the first of them."""

    family: str
    candidate: str
    ranked: tuple[Standing, ...]  # strongest first
    by_gap: bool  # ranked on the gap (else on the length: the store knows no optimum)
    comparison: Comparison | None

    @property
    def strongest(self) -> Standing:
        return self.ranked[0]


def _or_inf(value: float) -> float:
    return value if math.isfinite(value) else math.inf


def candidate_label(roles: Roles) -> str | None:
    """The store's candidate: its first "candidate" label, those with their planner's defaults
    first."""
    found = roles.preferred("candidate")
    return found[0] if found else None


def standard_colonies(roles: Roles, candidate: str) -> list[str]:
    """The candidate family's "reference" and "standard" labels in suite order, without the
    labels the suite declares as a mechanism added to a colony (unless it names them as a
    baseline of the claims too)."""
    attribution = roles.settings.get("attribution") or {}
    probes = {e.label for e in declared_entries(roles.settings, roles.order)}
    probes -= set(attribution.get("against") or {})
    return [
        label
        for label in roles.order
        if roles.standing.get(label) in STANDARD
        and roles.family.get(label) == roles.family.get(candidate)
        and label not in probes
    ]


def settings_text(results: Results, label: str) -> str:
    """'dead_end = backtrack', or "its planner's defaults": what the suite set for the label."""
    params: dict[str, Any] = {}
    for record in results.label_records:  # runs in order: the latest declaration stands
        if record.label == label:
            params = record.params
    if not params:
        return "its planner's defaults"
    return ", ".join(f"{name} = {value}" for name, value in params.items())


def _finite(values: Sequence[float]) -> list[float]:
    return [v for v in values if math.isfinite(v)]


def _median(values: Sequence[float]) -> float:
    finite = _finite(values)
    return median(finite) if finite else math.nan


def standing_of(
    results: Results, label: str, trials: Sequence[TrialRecord], problems: Sequence[str]
) -> Standing:
    """The rule's numbers of one label over `problems` (its trials on the family's maps)."""
    by_problem: dict[str, list[TrialRecord]] = {key: [] for key in problems}
    for trial in trials:
        by_problem[trial.problem_key].append(trial)
    ran = [group for group in by_problem.values() if group]
    rates, gaps, lengths, runtimes = [], [], [], []
    for group in ran:
        solved = [t for t in group if t.success]
        rates.append(len(solved) / len(group))
        gaps.append(_median([t.value(GAP) for t in solved]))
        lengths.append(_median([t.value(LENGTH) for t in solved]))
        runtimes.append(_median([t.value(RUNTIME) for t in group]))
    return Standing(
        label=label,
        settings=settings_text(results, label),
        problems=len(ran),
        success=mean(rates) if rates else math.nan,
        gap=_median(gaps),
        length=_median(lengths),
        runtime=_median(runtimes),
    )


def _paired_metrics(
    results: Results, metrics: Sequence[Metric], baseline: str, candidate: str
) -> list[Metric]:
    """`metrics` without the iteration counts when the two labels count in different units."""
    units = results.iteration_units()
    if units.get(baseline) == units.get(candidate):
        return list(metrics)
    return [m for m in metrics if m.unit != ITERATIONS]


def evaluate_strongest(
    results: Results,
    roles: Roles,
    metrics: Sequence[Metric],
    *,
    alpha: float = 0.05,
    seed: int = 0,
) -> list[Strongest]:
    """Each map family (in the store's order) on which the candidate and at least one standard
    colony ran: the colonies ranked by RULE and the candidate tested against the strongest."""
    candidate = candidate_label(roles)
    if candidate is None:
        return []
    colonies = standard_colonies(roles, candidate)
    if not colonies:
        return []
    by_label: dict[str, list[TrialRecord]] = {}
    for trial in results.trials:
        by_label.setdefault(trial.planner_label, []).append(trial)
    by_gap = GAP in results.metrics and any(
        math.isfinite(t.value(GAP)) for t in by_label.get(candidate, ()) if t.success
    )
    out = []
    for family in results.families:
        maps = {key for key, record in results.maps.items() if record.family == family}
        problems = [key for key, p in results.problems.items() if p.map_key in maps]
        mine = {
            label: [t for t in by_label.get(label, ()) if t.map_key in maps]
            for label in (candidate, *colonies)
        }
        ran = [label for label in colonies if mine[label]]
        if not mine[candidate] or not ran:
            continue
        ranked = sorted(
            (standing_of(results, label, mine[label], problems) for label in ran),
            key=lambda s: s.key(by_gap),
        )  # a stable sort: suite order breaks the last ties
        strongest = ranked[0].label
        subset = dataclasses.replace(results, trials=[*mine[strongest], *mine[candidate]])
        chosen = _paired_metrics(results, metrics, strongest, candidate)
        try:
            comparison = compare_labels(
                subset, strongest, candidate, chosen, alpha=alpha, seed=seed
            )
        except ReportError:
            comparison = None
        out.append(Strongest(family, candidate, tuple(ranked), by_gap, comparison))
    return out


def _rate(value: float) -> str:
    return f"{100 * value:.0f}%" if math.isfinite(value) else "–"


def _path_text(standing: Standing, by_gap: bool, metrics: Catalogue) -> str:
    """The rule's path number: the gap in % with one decimal, else the length as tables show it."""
    if by_gap:
        return f"{rounding.number(100 * standing.gap, 1)}%" if math.isfinite(standing.gap) else "–"
    return rounding.median_cell(standing.length, math.nan, math.nan, metrics.get(LENGTH))[0]


def _runtime_text(standing: Standing, metrics: Catalogue) -> str:
    metric = metrics.get(RUNTIME)
    text = rounding.median_cell(standing.runtime, math.nan, math.nan, metric)[0]
    unit = f" {metric.unit}" if metric is not None and metric.unit and text != "–" else ""
    return text + unit


def selection_text(found: Strongest, metrics: Catalogue) -> str:
    """'LABEL (dead_end = backtrack) is the strongest of 6 standard colonies: success 100%,
    median gap 2.1%, runtime 0.0061 s over 5 problems (the rule); chosen on the same trials ...'."""
    top = found.strongest
    of = (
        f"the strongest of {len(found.ranked)} standard colonies"
        if len(found.ranked) > 1
        else "the only standard colony"
    )
    path = "median gap" if found.by_gap else "median length"
    return (
        f"{top.label} ({top.settings}) is {of}: success {_rate(top.success)}, {path} "
        f"{_path_text(top, found.by_gap, metrics)}, runtime {_runtime_text(top, metrics)} over "
        f"{counted(top.problems, 'problem')} ({SHORT_RULE.replace('gap', path.split()[1])}); "
        + CURSE.format(candidate=found.candidate)
    )


def sentence(found: Strongest, family: Mapping[str, str], metrics: Catalogue) -> str:
    """The selection, then the candidate's tests against the strongest (the comparison's own
    sentence, as the summary says every comparison)."""
    tests = (
        comparison_sentence(found.comparison, family)
        if found.comparison is not None and found.comparison.rows
        else NO_PAIRS
    )
    return selection_text(found, metrics) + AGAINST_IT + tests


def findings(
    found: Sequence[Strongest], family: Mapping[str, str], metrics: Catalogue
) -> list[Finding]:
    """One sentence per family: the colony named, then the candidate's tests against it."""
    return [
        Finding(
            question=f"{QUESTION}{f.family} maps, {f.strongest.label}",
            text=sentence(f, family, metrics),
            evidence=ANCHOR,
        )
        for f in found
    ]


def verdict_text(comparison: Comparison | None, metrics: Catalogue) -> str:
    """'success no detectable difference; length worse (+1.9 cells [0.8, 3.0]); ...': each
    metric's deciding test, as the sentence says it."""
    if comparison is None or not comparison.rows:
        return "no paired trials"
    parts = []
    for name in dict.fromkeys(r.metric for r in comparison.rows):
        metric = comparison.metrics.get(name, SUCCESS)
        judgement = judge(comparison.rows, name, comparison.alpha)
        shown = "success" if metric.name == SUCCESS.name else metric.label.lower()
        direction = judgement.direction
        if direction in (TOO_FEW, NOT_TESTED) or judgement.test is None:
            per_map = tally(judgement) if direction == TOO_FEW else ""
            parts.append(f"{shown} {direction}" + (f", per map {per_map}" if per_map else ""))
            continue
        diff, interval = difference_text(judgement.test, metric)
        unit = difference_unit(metric, comparison.iteration_unit)
        detail = f"{diff}{unit}" + (f" {interval}" if metric.name != SUCCESS.name else "")
        if judgement.shift_only:
            detail += f", Holm p {rounding.pvalue(judgement.test.p_holm)}: {SHIFT_NOTE}"
        parts.append(f"{shown} {judgement.direction_text} ({detail.strip()})")
    return "; ".join(parts)


def standing_dicts(found: Sequence[Strongest]) -> list[dict[str, Any]]:
    return [
        {
            "family": f.family,
            "label": s.label,
            "settings": s.settings,
            "strongest": rank == 0,
            "rank": rank + 1,
            "problems": s.problems,
            "success": s.success,
            "median_gap": s.gap,
            "median_length": s.length,
            "median_runtime_s": s.runtime,
            "candidate_label": f.candidate,
        }
        for f in found
        for rank, s in enumerate(f.ranked)
    ]


def test_dicts(found: Sequence[Strongest]) -> list[dict[str, Any]]:
    return [
        {"map_family": f.family, **row}
        for f in found
        if f.comparison is not None
        for row in as_dicts(f.comparison)
    ]


def table(found: Sequence[Strongest], metrics: Catalogue, csv: Path | None) -> TableItem:
    """One row per family: the strongest standard colony, its numbers by the rule, and the
    candidate's verdict against it."""
    by_gap = found[0].by_gap
    rows = []
    for f in found:
        top = f.strongest
        rows.append(
            (
                _text(f.family),
                _text(top.label),
                _text(top.settings),
                Cell(f"{len(f.ranked)}", sort=len(f.ranked)),
                Cell(_rate(top.success), sort=top.success),
                Cell(_path_text(top, by_gap, metrics), sort=top.gap if by_gap else top.length),
                Cell(_runtime_text(top, metrics), sort=top.runtime),
                Cell(f"{top.problems}", sort=top.problems),
                Cell(verdict_text(f.comparison, metrics), numeric=False, wrap=True),
            )
        )
    candidate = found[0].candidate
    return TableItem(
        title=TITLE,
        anchor=ANCHOR,
        caption=(
            f"on each map family, the standard colony (a reference or standard planner of "
            f"{candidate}'s family, with any dead-end handling) chosen by {RULE}; and {candidate} "
            "tested against it on the family's maps (each map's test and the pooled test over "
            "the family's problems, the problem as the unit, Holm over the pair's tests; "
            "docs/statistics.md). The strongest is " + CURSE.format(candidate=candidate)
        ),
        columns=(
            "Family",
            "Strongest standard colony",
            "Run as",
            "Colonies ranked",
            "Success (mean over problems)",
            "Median gap" if by_gap else "Median length",
            "Median runtime",
            "Problems",
            f"{candidate} against it",
        ),
        rows=rows,
        csv=csv,
        interactive=False,
    )


def _text(value: str) -> Cell:
    return Cell(value, sort=value, numeric=False)


def add_to_report(
    content: ReportContent, found: Sequence[Strongest], family: Mapping[str, str], folder: Path
) -> list[Finding]:
    """Write the section's CSVs and table (none without a family to show); its sentences."""
    if not found:
        return []
    metrics = content.results.metrics
    standings = tables.write_csv(standing_dicts(found), folder / "strongest.csv", STANDING_COLUMNS)
    tests = tables.write_csv(test_dicts(found), folder / "strongest_tests.csv", TEST_COLUMNS)
    content.csv_files += [standings, tests]
    content.tables.append(table(found, metrics, standings))
    return findings(found, family, metrics)
