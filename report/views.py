"""The tables as a reader sees them: human headers with units from the metric catalogue, one
planner column, "median [q1, q3]" cells rounded by their spread, comparisons one table per metric
with the rows that differ shown first. The CSV files keep every raw column."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from antbench.report import rounding
from antbench.report.compare import SUCCESS, Comparison, verdict
from antbench.report.content import Cell, TableItem
from antbench.report.paper_claims import ClaimResult
from antbench.results.catalogue import Catalogue, Metric


def anchor(title: str) -> str:
    """The id a Markdown viewer (GitHub's rule) gives a heading; the HTML page uses the same."""
    kept = "".join(ch for ch in title.lower() if ch.isalnum() or ch in " -_")
    return kept.strip().replace(" ", "-")


COMPARISONS_TITLE = "Paired comparisons"
COMPARISONS_ANCHOR = anchor(COMPARISONS_TITLE)


def _text(value: str) -> Cell:
    return Cell(value, sort=value, numeric=False)


def _median(row: dict[str, Any], metric: Metric) -> Cell:
    median = row.get(f"{metric.name}_median", math.nan)
    text, detail = rounding.median_cell(
        median, row.get(f"{metric.name}_q1", math.nan), row.get(f"{metric.name}_q3", math.nan),
        metric,
    )  # fmt: skip
    return Cell(text, detail, sort=None if math.isnan(median) else median)


def summary_table(
    rows: Sequence[dict[str, Any]],
    metrics: Sequence[Metric],
    *,
    group_column: str,
    group_header: str,
    title: str,
    caption: str,
    csv: Path | None,
    collapsed: bool = False,
) -> TableItem:
    """Per (group, planner label): trials, success with its Wilson interval, each metric's
    median [q1, q3]."""
    columns = (
        group_header,
        "Planner",
        "Trials",
        "Success [95% CI]",
        *(rounding.unit_label(m) + ("" if m.successful_only else " (all trials)") for m in metrics),
    )
    shown_rows = []
    for row in rows:
        rate, interval = rounding.percent(
            row["success_rate"], row["success_ci_low"], row["success_ci_high"]
        )
        shown_rows.append(
            (
                _text(str(row[group_column])),
                _text(str(row["planner_label"])),
                Cell(str(row["trials"]), sort=row["trials"]),
                Cell(rate, interval, sort=row["success_rate"]),
                *(_median(row, m) for m in metrics),
            )
        )
    return TableItem(
        title=title,
        anchor=anchor(title),
        caption=caption,
        columns=columns,
        rows=shown_rows,
        csv=csv,
        collapsed=collapsed,
    )


def difference_unit(metric: Metric) -> str:
    if metric.name == SUCCESS.name or metric.unit == rounding.FRACTION:
        return " points"
    return f" {metric.unit}" if metric.unit else ""


def difference_text(row: Any, metric: Metric) -> tuple[str, str]:
    """The difference of a comparison row and its interval (success: the discordant counts)."""
    if metric.name == SUCCESS.name:
        if not math.isfinite(row.difference):
            return "–", row.detail
        points = round(row.difference * 100)
        return (f"{points:+d}".replace("-", "−") if points else "0"), row.detail
    text, interval = rounding.interval_cell(
        row.difference, row.ci_low, row.ci_high, metric, signed=True
    )
    return text.removesuffix("%"), interval


def _value(value: float, metric: Metric, spread: float) -> Cell:
    """A median (success: a rate) of one side, rounded like the difference's interval."""
    if metric.name == SUCCESS.name:
        return Cell(rounding.percent(value, math.nan, math.nan)[0], sort=value)
    if not math.isfinite(value):
        return Cell("–")
    factor, suffix = rounding.scale(metric)
    shown = value * factor
    width = spread * factor if math.isfinite(spread) and spread > 0 else None
    places = 0 if metric.integer and shown.is_integer() else rounding.decimals(shown, width)
    return Cell(rounding.number(shown, places) + suffix, sort=value)


def comparison_tables(
    comparisons: Sequence[Comparison], metrics: Catalogue, baseline: str, csv: Path | None
) -> list[TableItem]:
    """One table per metric: every (candidate, map) row; the rows with a verdict shown first."""
    order = list(dict.fromkeys(r.metric for c in comparisons for r in c.rows))
    # more than one baseline (a candidate against every standard planner of its family, or the
    # suite's own pairs): each row names its pair
    bases = list(dict.fromkeys(c.baseline for c in comparisons))
    several = len(bases) > 1
    baseline = bases[0] if len(bases) == 1 else baseline
    tables = []
    for name in order:
        metric = SUCCESS if name == SUCCESS.name else metrics[name]
        rows, classes, shown = [], [], []
        for comparison in comparisons:
            for row in (r for r in comparison.rows if r.metric == name):
                diff, interval = difference_text(row, metric)
                mark = verdict(row)
                spread = row.ci_high - row.ci_low
                rows.append(
                    (
                        _text(
                            f"{comparison.candidate} vs {comparison.baseline}"
                            if several
                            else comparison.candidate
                        ),
                        _text(row.map),
                        Cell(str(row.n_pairs), sort=row.n_pairs),
                        _value(row.baseline, metric, spread),
                        _value(row.candidate, metric, spread),
                        Cell(f"{diff} {interval}".strip(),
                             sort=row.difference if math.isfinite(row.difference) else None),
                        Cell(rounding.pvalue(row.p_holm), sort=row.p_holm),
                        Cell(rounding.number(row.effect, 2), sort=row.effect),
                        _text({"WORSE": "worse", "better": "better"}.get(mark, "–")),
                    )
                )  # fmt: skip
                classes.append({"WORSE": "worse", "better": "better"}.get(mark, ""))
                if mark != "-":
                    shown.append(len(rows) - 1)
        unit = rounding.unit_label(metric) if metric.name != SUCCESS.name else "Success rate"
        title = f"{unit} (paired)"
        pairs = "all pairs" if not metric.successful_only else "pairs where both succeeded"
        tables.append(
            TableItem(
                title=title,
                anchor=anchor(title),
                caption=f"{metric.description}; {pairs}",
                columns=(
                    "Planner",
                    "Map",
                    "Pairs",
                    "Baseline" if several else f"Baseline {baseline}",
                    "This planner",
                    "Difference, points [b, c]"
                    if metric.name == SUCCESS.name
                    else "Difference [95% CI]",
                    "Holm p",
                    "Effect r",
                    "Verdict",
                ),
                rows=rows,
                csv=csv,
                row_classes=tuple(classes),
                shown=tuple(shown),
                group="comparisons",
            )
        )
    return tables


CLAIMS_TITLE = "The paper's claims"
CLAIMS_ANCHOR = anchor(CLAIMS_TITLE)


def claim_numbers(result: ClaimResult, metrics: Catalogue) -> dict[str, str]:
    """The shown numbers of a claim's pooled test, rounded as the comparison tables round them
    (the claims table and the summary sentence both print these)."""
    row = result.pooled
    if row is None:
        return {}
    metric = SUCCESS if row.metric == SUCCESS.name else metrics[row.metric]
    spread = row.ci_high - row.ci_low
    diff, interval = difference_text(row, metric)
    return {
        "label": "success" if metric.name == SUCCESS.name else metric.label.lower(),
        "where": row.map,
        "pairs": str(row.n_pairs),
        "baseline": _value(row.baseline, metric, spread).text,
        "candidate": _value(row.candidate, metric, spread).text,
        "difference": f"{diff}{difference_unit(metric)}",
        "interval": f"({interval})" if metric.name == SUCCESS.name and interval else interval,
        "p": rounding.pvalue(row.p_holm),
    }


def _maps_cell(result: ClaimResult, most: int = 3) -> Cell:
    """The maps that test a claim: named when few, counted when many (the CSV names them all)."""
    if not result.maps:
        return _text("none")
    if len(result.maps) <= most:
        names = ", ".join(result.maps)
        return Cell(names, sort=names, numeric=False, wrap=True)
    return Cell(f"{len(result.maps)} maps", sort=len(result.maps))


def claims_table(
    claims: Sequence[ClaimResult], metrics: Catalogue, csv: Path | None = None
) -> TableItem:
    """One row per claim: the maps that test it, the pooled test, the verdict; the two labels
    the claims were tested on head the median columns."""
    baseline, candidate = (claims[0].baseline, claims[0].candidate) if claims else ("", "")
    rows, classes = [], []
    for result in claims:
        shown = claim_numbers(result, metrics)
        rows.append(
            (
                _text(f"{result.claim.name} ({result.claim.metric})"),
                _maps_cell(result),
                Cell(
                    shown.get("pairs", "–"), sort=result.pooled.n_pairs if result.pooled else None
                ),
                _text(shown.get("baseline", "–")),
                _text(shown.get("candidate", "–")),
                _text(f"{shown.get('difference', '–')} {shown.get('interval', '')}".strip()),
                _text(shown.get("p", "–")),
                _text(result.verdict),
                Cell(result.reason, sort=result.reason, numeric=False, wrap=True),
            )
        )
        classes.append({"supported": "better", "not supported": "worse"}.get(result.verdict, ""))
    return TableItem(
        title=CLAIMS_TITLE,
        anchor=CLAIMS_ANCHOR,
        caption=(
            f"each claim of Zhang, Chen and Liu tested as {candidate} against {baseline} on the "
            "maps that test it (report/paper_claims.py; the CSV names every map); the pooled test "
            "over those maps (the one map's test when there is one); supported: better in some "
            "test and worse in none"
        ),
        columns=(
            "Claim (metric)", "Maps that test it", "Pairs", baseline, candidate,
            "Difference [95% CI]", "Holm p", "Verdict", "Why",
        ),
        rows=rows,
        csv=csv,
        row_classes=tuple(classes),
    )  # fmt: skip
