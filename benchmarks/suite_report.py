"""A suite's `[report]` table: what its report compares (docs/suites.md, "[report]").

Read when the suite is read, so that a label the suite does not have, or a metric no planner of
it reports, stops the suite before any trial; stored with the run (`suite_runs.report_json`,
docs/results-schema.md), so the report reads it without parsing the suite text again.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from antbench.benchmarks.suite_attribution import read_attribution
from antbench.benchmarks.suite_values import SuiteChecker
from antbench.maps.checks import unknown_name
from antbench.results.catalogue import (
    Catalogue,
    MetricDeclarationError,
    UnknownMetricError,
    catalogue_for,
)
from antbench.results.claims import CLAIM_KEYS, EVERY_FAMILY
from antbench.results.fields import DEFAULT_POLICY, POLICIES

REPORT_KEYS = ("pheromone", "baseline", "compare", "metrics", "claims", "attribution", "published")
# `[[report.published]]`: a source's own figures, shown beside the suite's (`report.literature`)
PUBLISHED_KEYS = ("label", "map", "length", "source", "iteration_of_best", "runs")
SUCCESS = "success"  # the trial's outcome, paired by McNemar's test beside the metrics


@dataclass(frozen=True)
class ReportPlan:
    """The `[report]` table as read: every key optional (the report's defaults stand in)."""

    pheromone: str = DEFAULT_POLICY
    baseline: str | None = None
    compare: tuple[tuple[str, str], ...] = ()
    metrics: tuple[str, ...] = ()
    # claim key -> the map families that test it (`antbench.results.claims`); the others keep
    # their defaults
    claims: tuple[tuple[str, tuple[str, ...]], ...] = ()
    # which label adds or removes which mechanism (`antbench.benchmarks.suite_attribution`)
    attribution: dict[str, Any] | None = None
    # the figures a label's source publishes per map, as declared (PUBLISHED_KEYS)
    published: tuple[dict[str, Any], ...] = ()

    def stored(self) -> dict[str, Any]:
        """What the store keeps: the keys the suite set (pheromone always)."""
        out: dict[str, Any] = {"pheromone": self.pheromone}
        if self.baseline is not None:
            out["baseline"] = self.baseline
        if self.compare:
            out["compare"] = [list(pair) for pair in self.compare]
        if self.metrics:
            out["metrics"] = list(self.metrics)
        if self.claims:
            out["claims"] = {key: list(families) for key, families in self.claims}
        if self.attribution:
            out["attribution"] = self.attribution
        if self.published:
            out["published"] = [dict(entry) for entry in self.published]
        return out


def read_report(
    check: SuiteChecker, table: dict[str, Any], labels: Sequence[str], planners: Sequence[type]
) -> ReportPlan:
    """Check `[report]` against the suite's labels and the metrics its planners report (whose
    declarations are checked here too: the store keeps one declaration per metric)."""
    try:
        known = catalogue_for(planners)
    except MetricDeclarationError as error:
        raise check.fail("planners", sorted({p.name for p in planners}), str(error)) from None
    check.known_keys(table, REPORT_KEYS, "report.")
    pheromone = check.choice("report.pheromone", table.get("pheromone", DEFAULT_POLICY), POLICIES)
    baseline = None
    if "baseline" in table:
        baseline = _label(check, "report.baseline", table["baseline"], labels)
    pairs: list[tuple[str, str]] = []
    raw = table.get("compare", [])
    if not isinstance(raw, list):
        raise check.fail("report.compare", raw, "must be a list of [baseline, candidate] pairs")
    for i, pair in enumerate(raw):
        key = f"report.compare[{i}]"
        if not isinstance(pair, list) or len(pair) != 2:
            raise check.fail(key, pair, "must be a [baseline, candidate] pair of labels")
        base, candidate = (_label(check, f"{key}[{j}]", v, labels) for j, v in enumerate(pair))
        if base == candidate:
            raise check.fail(key, pair, "pairs a label with itself")
        if (base, candidate) in pairs:
            raise check.fail(key, pair, "names this pair twice")
        pairs.append((base, candidate))
    return ReportPlan(
        pheromone=pheromone,
        baseline=baseline,
        compare=tuple(pairs),
        metrics=_metrics(check, table.get("metrics", []), known),
        claims=_claims(check, table.get("claims", {})),
        attribution=read_attribution(check, table["attribution"], labels)
        if "attribution" in table
        else None,
        published=_published(check, table.get("published", []), labels),
    )


def _published(check: SuiteChecker, raw: Any, labels: Sequence[str]) -> tuple[dict[str, Any], ...]:
    """`[[report.published]]` entries: a suite label, a map name (checked against the suite's maps
    by `check_published_maps`), a length > 0 and where it is published; optionally the iteration
    of the best path (as the source gives it, e.g. "~13 of 50") and how many runs it is."""
    if not isinstance(raw, list):
        raise check.fail(
            "report.published", raw, "must be an array of tables ([[report.published]])"
        )
    out = []
    for i, entry in enumerate(raw):
        where = f"report.published[{i}]"
        table = check.table(where, entry)
        check.known_keys(table, PUBLISHED_KEYS, f"{where}.")
        for key in ("label", "map", "length", "source"):
            if key not in table:
                raise check.fail(f"{where}.{key}", None, "is required")
        row: dict[str, Any] = {
            "label": _label(check, f"{where}.label", table["label"], labels),
            "map": check.text(f"{where}.map", table["map"]),
            "length": check.number(f"{where}.length", table["length"], above=0),
            "source": check.text(f"{where}.source", table["source"]),
        }
        if "iteration_of_best" in table:
            row["iteration_of_best"] = check.text(
                f"{where}.iteration_of_best", table["iteration_of_best"]
            )
        if "runs" in table:
            row["runs"] = check.integer(f"{where}.runs", table["runs"], minimum=1)
        out.append(row)
    return tuple(out)


def check_published_maps(check: SuiteChecker, plan: ReportPlan, maps: Sequence[str]) -> None:
    """Every `[[report.published]]` map is one of the suite's maps."""
    for i, entry in enumerate(plan.published):
        if entry["map"] not in maps:
            problem = unknown_name("map", entry["map"], sorted(set(maps)), "maps")
            raise check.fail(f"report.published[{i}].map", entry["map"], problem)


def _claims(check: SuiteChecker, raw: Any) -> tuple[tuple[str, tuple[str, ...]], ...]:
    """`claims = { trap-escape = ["trap", "maze"] }`: known claim keys, each a non-empty list
    of map family names (or ["*"]: every map); the families are checked against the suite's
    maps by `check_claim_families` once the maps are read."""
    table = check.table("report.claims", raw)
    out = []
    for key, families in table.items():
        where = f"report.claims.{key}"
        if key not in CLAIM_KEYS:
            raise check.fail(where, families, unknown_name("claim", key, list(CLAIM_KEYS)))
        if (
            not isinstance(families, list)
            or not families
            or not all(isinstance(f, str) and f for f in families)
        ):
            raise check.fail(where, families, 'must be a non-empty list of map families ("*": all)')
        if len(set(families)) != len(families):
            raise check.fail(where, families, "names a family twice")
        out.append((key, tuple(families)))
    return tuple(out)


def check_claim_families(check: SuiteChecker, plan: ReportPlan, families: Sequence[str]) -> None:
    """Every family a `[report] claims` entry names is a family of the suite's maps."""
    for key, named in plan.claims:
        for i, family in enumerate(named):
            if family != EVERY_FAMILY and family not in families:
                problem = unknown_name("map family", family, sorted(set(families)), "map families")
                raise check.fail(f"report.claims.{key}[{i}]", family, problem)


def _label(check: SuiteChecker, key: str, value: Any, labels: Sequence[str]) -> str:
    text = check.text(key, value)
    if text not in labels:
        raise check.fail(key, value, unknown_name("planner label", text, list(labels)))
    return text


def _metrics(check: SuiteChecker, raw: Any, known: Catalogue) -> tuple[str, ...]:
    """Paired metric names (aliases resolved), `success` included; each once."""
    if not isinstance(raw, list) or not all(isinstance(name, str) for name in raw):
        raise check.fail("report.metrics", raw, "must be a list of metric names")
    offered = [SUCCESS, *(m.name for m in known.where(paired=True))]
    chosen: list[str] = []
    for i, name in enumerate(raw):
        try:
            resolved = known.resolve(name, extra=(SUCCESS,))
        except UnknownMetricError as error:
            raise check.fail(f"report.metrics[{i}]", name, str(error)) from None
        if resolved not in offered:
            problem = f"is not a paired metric (paired: {', '.join(offered)})"
            raise check.fail(f"report.metrics[{i}]", name, problem)
        if resolved in chosen:
            raise check.fail("report.metrics", raw, f"names {resolved!r} twice")
        chosen.append(resolved)
    return tuple(chosen)
