"""The table the report opens with: planner by map family, success, the median gap to each
planner's own optimum, turns and runtime, the best cell of each column marked within its family.

The gap is measured against each planner's own optimum (grid or any-angle, docs/metrics.md), so
"shortest" compares like with like; a store without optima shows the length instead. The
runtime's best is chosen among the planners that found a path at least once: a planner that
fails at once is not the fastest. Ties (within TIE, relative) mark every tied planner; a family
with one planner marks nothing; a planner without a value (no successful trial) is not ranked.
The numbers are the rows of `by_family.csv`, rounded as the tables round them.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from antbench.report import rounding
from antbench.report.content import Cell, TableItem
from antbench.report.views import anchor
from antbench.results.catalogue import Catalogue, Metric

TIE = 1e-9  # relative: values this close count as a tie
TITLE = "Verdict"
ANCHOR = anchor(TITLE)
# the columns after success: the gap (its own optimum), else the length; turns; runtime
GAP, LENGTH = "gap", "length"
OTHERS = ("turns", "runtime_s")


def verdict_metrics(rows: Sequence[dict[str, Any]], metrics: Catalogue) -> list[Metric]:
    """The columns' metrics: the gap to the own optimum where the store knows one (else the
    length), turns and runtime, those the store declares."""
    has_gap = GAP in metrics and any(_finite(r.get(f"{GAP}_median")) for r in rows)
    first = GAP if has_gap else LENGTH
    return [metrics[name] for name in (first, *OTHERS) if name in metrics]


def _finite(value: Any) -> bool:
    return isinstance(value, int | float) and math.isfinite(value)


def _best(values: Sequence[float | None], higher: bool) -> set[int]:
    """Indices of the best finite values (ties within TIE); none in a family of one planner,
    where there is nothing to compare."""
    finite = [(i, v) for i, v in enumerate(values) if v is not None and _finite(v)]
    if len(values) < 2 or not finite:
        return set()
    top = (max if higher else min)(v for _, v in finite)
    return {i for i, v in finite if abs(v - top) <= TIE * max(1.0, abs(top))}


def _header(metric: Metric) -> str:
    unit = rounding.unit_label(metric).removeprefix(metric.label)
    name = "gap to own optimum" if metric.name == GAP else metric.label.lower()
    return f"Median {name}{unit}" + ("" if metric.successful_only else " (all trials)")


def verdict_table(
    rows: Sequence[dict[str, Any]], metrics: Catalogue, csv: Path | None
) -> TableItem | None:
    """One row per (family, label) of the family table's rows, the best of each column marked."""
    if not rows:
        return None
    shown = verdict_metrics(rows, metrics)
    out: list[tuple[Cell, ...]] = []
    starts: list[str] = []
    for family in dict.fromkeys(r["family"] for r in rows):
        group = [r for r in rows if r["family"] == family]
        marks = [_best([r["success_rate"] for r in group], higher=True)]
        for metric in shown:
            ranked = [
                r.get(f"{metric.name}_median")
                if metric.successful_only or (r.get("success_rate") or 0) > 0
                else None
                for r in group
            ]
            marks.append(_best(ranked, metric.higher_is_better))
        for i, row in enumerate(group):
            rate, interval = rounding.percent(
                row["success_rate"], row["success_ci_low"], row["success_ci_high"]
            )
            cells = [
                Cell(family if i == 0 else "", sort=family, numeric=False),
                Cell(str(row["planner_label"]), sort=row["planner_label"], numeric=False),
                Cell(str(row["trials"]), sort=row["trials"]),
                Cell(rate, interval, sort=row["success_rate"], best=i in marks[0]),
            ]
            for metric, best in zip(shown, marks[1:], strict=True):
                median = row.get(f"{metric.name}_median", math.nan)
                text, _ = rounding.median_cell(
                    median, row.get(f"{metric.name}_q1", math.nan),
                    row.get(f"{metric.name}_q3", math.nan), metric,
                )  # fmt: skip
                cells.append(Cell(text, sort=median if _finite(median) else None, best=i in best))
            out.append(tuple(cells))
            starts.append("group-start" if i == 0 else "")
    columns = ("Family", "Planner", "Trials", "Success [95% CI]", *map(_header, shown))
    return TableItem(
        title=TITLE,
        anchor=ANCHOR,
        caption=(
            "Medians over each planner's successful trials (runtime: over all its trials); "
            "success with its 95% Wilson interval. Bold: the best of its family's column (ties: "
            "each; the fastest among the planners that found a path). The gap is measured "
            "against each planner's own optimum (grid or any-angle), so the shortest paths are "
            "compared like with like. Quartiles: the tables below"
        ),
        columns=columns,
        rows=out,
        csv=csv,
        row_classes=tuple(starts),
        interactive=False,
    )
