"""The tables as a reader sees them: human headers with units from the metric catalogue, one
planner column, "median [q1, q3]" cells rounded by their spread, comparisons one table per metric
with the rows that differ shown first. The CSV files keep every raw column."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from antbench.report import rounding
from antbench.report.compare import ALL_MAPS, SUCCESS, Comparison, verdict
from antbench.report.content import Cell, TableItem, counted
from antbench.report.paper_claims import ClaimResult, family_words
from antbench.report.tables import ITERATION_UNIT
from antbench.results.catalogue import ITERATIONS, Catalogue, Metric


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


def summary_columns(
    metrics: Sequence[Metric], units: Sequence[str]
) -> list[tuple[Metric, str | None]]:
    """(metric, iteration unit) per shown column: a count of the planners' own iterations gets
    one column per unit among `units` (the rows' units, in order), never one column of counts in
    several units; every other metric one column (unit None)."""
    out: list[tuple[Metric, str | None]] = []
    for metric in metrics:
        if metric.unit == ITERATIONS:
            out += [(metric, unit) for unit in dict.fromkeys(units)]
        else:
            out.append((metric, None))
    return out


def column_header(metric: Metric, unit: str | None = None) -> str:
    """'Length, cells', 'Runtime, s (all trials)', 'Iterations to best, colony iterations'."""
    label = f"{metric.label}, {unit}" if unit is not None else rounding.unit_label(metric)
    return label + ("" if metric.successful_only else " (all trials)")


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
    median [q1, q3]; an iteration count in its row's unit's column (`ITERATION_UNIT` key)."""
    shown = summary_columns(metrics, [str(r.get(ITERATION_UNIT, "")) for r in rows])
    columns = (
        group_header,
        "Planner",
        "Trials",
        "Success [95% CI]",
        *(column_header(metric, unit) for metric, unit in shown),
    )
    shown_rows = []
    for row in rows:
        rate, interval = rounding.percent(
            row["success_rate"], row["success_ci_low"], row["success_ci_high"]
        )
        own = row.get(ITERATION_UNIT, "")
        shown_rows.append(
            (
                _text(str(row[group_column])),
                _text(str(row["planner_label"])),
                Cell(str(row["trials"]), sort=row["trials"]),
                Cell(rate, interval, sort=row["success_rate"]),
                *(
                    _median(row, metric) if unit is None or unit == own else Cell("")
                    for metric, unit in shown
                ),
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


def difference_unit(metric: Metric, iterations: str = "") -> str:
    """The unit a difference of `metric` is shown in (`iterations`: the pair's iteration unit)."""
    if metric.name == SUCCESS.name or metric.unit == rounding.FRACTION:
        return " points"
    if metric.unit == ITERATIONS:
        return f" {iterations}" if iterations else " iterations"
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


def map_cell(row: Any) -> str:
    """A comparison row's map; the pooled row with its unit count, '(all maps, 18 problems)'."""
    if row.map == ALL_MAPS and row.n_problems:
        return f"{ALL_MAPS[:-1]}, {counted(row.n_problems, 'problem')})"
    return row.map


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
                        _text(map_cell(row)),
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
        if metric.name == SUCCESS.name:
            unit = "Success rate"
        elif metric.unit == ITERATIONS:
            counted = list(
                dict.fromkeys(c.iteration_unit for c in comparisons if name in c.metrics)
            )
            unit = column_header(metric, ", ".join(counted) or "iterations")
        else:
            unit = rounding.unit_label(metric)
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
        "difference": f"{diff}{difference_unit(metric, result.iteration_unit)}",
        # success: a map's discordant counts; a pooled row's detail is its problem count, which
        # the test column and the sentence say already
        "interval": (f"({interval})" if row.map != ALL_MAPS and interval else "")
        if metric.name == SUCCESS.name
        else interval,
        "p": rounding.pvalue(row.p_holm),
    }


def _maps_cell(result: ClaimResult, most: int = 3) -> Cell:
    """The maps that test a claim: their families and count, named when few (the CSV names them
    all)."""
    if not result.maps:
        return _text(f"none ({family_words(result.families)})")
    if len(result.maps) <= most:
        names = ", ".join(result.maps)
        return Cell(names, sort=names, numeric=False, wrap=True)
    text = f"{len(result.maps)} {family_words(result.families, len(result.maps))}"
    return Cell(text, sort=len(result.maps), numeric=False)


def _claim_test(result: ClaimResult) -> str:
    """The deciding test's unit count: 'pooled, 18 problems', 'one map, 10 pairs'."""
    judgement = result.judgement
    if judgement is None or judgement.test is None:
        return "–"
    where = "pooled" if judgement.pooled else "one map"
    return f"{where}, {counted(judgement.units, judgement.unit[:-1])}"


CLAIM_SHADES = {
    "supported": "better",
    "partly supported": "",
    "mixed": "",
    "not supported": "worse",
}


def claims_table(
    claims: Sequence[ClaimResult], metrics: Catalogue, csv: Path | None = None
) -> TableItem:
    """One row per claim (and pair): the maps that test it, the deciding test, the verdict; the
    two labels the claims were tested on head the median columns."""
    baseline, candidate = (claims[0].baseline, claims[0].candidate) if claims else ("", "")
    # claims judged against more than one baseline (Ant System as published and stepping back):
    # the median columns are the row's own pair's, each named in its claim cell
    several = len({(r.baseline, r.candidate) for r in claims}) > 1
    rows, classes = [], []
    for result in claims:
        shown = claim_numbers(result, metrics)
        tested = f", {result.tested_as}" if result.tested_as else ""
        rows.append(
            (
                _text(f"{result.claim.name} ({result.claim.metric}{tested})"),
                _maps_cell(result),
                _text(_claim_test(result)),
                _text(shown.get("baseline", "–")),
                _text(shown.get("candidate", "–")),
                _text(f"{shown.get('difference', '–')} {shown.get('interval', '')}".strip()),
                _text(shown.get("p", "–")),
                _text(result.verdict),
                Cell(result.reason, sort=result.reason, numeric=False, wrap=True),
            )
        )
        classes.append(CLAIM_SHADES.get(result.kind, ""))
    return TableItem(
        title=CLAIMS_TITLE,
        anchor=CLAIMS_ANCHOR,
        caption=(
            f"each claim of Zhang, Chen and Liu tested as {candidate} against {baseline}"
            + (" (and against the baseline its row names)" if several else "")
            + " on the "
            "maps of the families chosen for it before the results (every map; the trap family "
            "for the escape from traps; a suite's [report] claims may name others; the CSV names "
            "every map); the test over those maps pooled (problems as units; the one map's test "
            "when there is one). Supported: better in the pooled test or on more than half of "
            "the maps, and worse in none (docs/statistics.md)"
        ),
        columns=(
            "Claim (metric)", "Maps that test it", "Test",
            "Baseline" if several else baseline, "Candidate" if several else candidate,
            "Difference [95% CI]", "Holm p", "Verdict", "Why",
        ),
        rows=rows,
        csv=csv,
        row_classes=tuple(classes),
    )  # fmt: skip
