"""Summary tables per map family (or per map) and planner label, and a plain CSV writer.

The summarised metrics are those the catalogue marks `summarised` (as the store declares them);
a path metric summarises the successful trials (a failed trial has no path worth measuring), a
cost such as runtime every trial that paid it.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from antbench.report.stats import wilson_interval
from antbench.results.atomic import replacing
from antbench.results.catalogue import Metric
from antbench.results.reader import Results, TrialRecord

# A summary row's iteration unit (a column of by_family.csv and by_map.csv): the unit of its
# iteration counts (iter_best), what the row's planner counts its iterations in.
ITERATION_UNIT = "iteration_unit"


def quartiles(values: Iterable[float]) -> tuple[float, float, float]:
    """(25th percentile, median, 75th percentile) of the non-nan values; nan when none."""
    array = np.asarray([v for v in values if not math.isnan(v)], dtype=float)
    if array.size == 0:
        return math.nan, math.nan, math.nan
    q1, q2, q3 = np.percentile(array, [25, 50, 75])
    return float(q1), float(q2), float(q3)


def summary_row(trials: Sequence[TrialRecord], metrics: Sequence[Metric]) -> dict[str, Any]:
    """Success rate with its Wilson interval, and median and quartiles of each metric given."""
    n = len(trials)
    wins = sum(t.success for t in trials)
    low, high = wilson_interval(wins, n)
    row: dict[str, Any] = {
        "trials": n,
        "successes": wins,
        "success_rate": wins / n if n else math.nan,
        "success_ci_low": low,
        "success_ci_high": high,
    }
    for metric in metrics:
        chosen = [t for t in trials if t.success] if metric.successful_only else trials
        q1, median, q3 = quartiles(t.value(metric.name) for t in chosen)
        row[f"{metric.name}_median"] = median
        row[f"{metric.name}_q1"] = q1
        row[f"{metric.name}_q3"] = q3
    return row


def _grouped(
    results: Results, group: Callable[[TrialRecord], str], group_name: str
) -> list[dict[str, Any]]:
    names = results.planner_names()
    buckets: dict[tuple[str, str], list[TrialRecord]] = {}
    for trial in results.trials:
        buckets.setdefault((group(trial), trial.planner_label), []).append(trial)
    order = {label: i for i, label in enumerate(results.labels)}
    summarised = results.metrics.where(summarised=True)
    units = results.iteration_units()
    rows = []
    for (key, label), trials in sorted(buckets.items(), key=lambda kv: (kv[0][0], order[kv[0][1]])):
        head = {
            group_name: key,
            "planner_label": label,
            "planner_name": names[label],
            ITERATION_UNIT: units[label],
        }
        rows.append(head | summary_row(trials, summarised))
    return rows


def family_table(results: Results) -> list[dict[str, Any]]:
    """One row per (map family, planner label)."""
    return _grouped(results, results.family_of, "family")


def map_table(results: Results) -> list[dict[str, Any]]:
    """One row per (map, planner label); the map column is the map's name."""

    def map_name(trial: TrialRecord) -> str:
        record = results.maps.get(trial.map_key)
        return record.name if record is not None else trial.map_key

    return _grouped(results, map_name, "map")


def mechanism_tables(
    results: Results, family_of: Mapping[str, str], declared: Mapping[str, Sequence[str]]
) -> list[tuple[str, list[Metric], list[dict[str, Any]]]]:
    """(planner family, metrics, rows) of the "Mechanisms" tables: one per planner family whose
    planners declare mechanism diagnostics (`declared`: label -> the metric names its planner
    declares; role "diagnostic"), with one row per (map family, label) of those labels. The
    columns are the family's diagnostics in the store's declaration order, then the harness's
    numbers of that role (the iteration of the best path). Empty for a store without them."""
    diagnostics = results.metrics.where(role="diagnostic")
    own = {m.name for m in diagnostics if m.source == "planner"}
    harness = [m for m in diagnostics if m.source == "harness"]
    families: dict[str, list[str]] = {}
    for label in results.labels:
        if own & set(declared.get(label, ())):
            families.setdefault(family_of.get(label, label), []).append(label)
    out = []
    for family, labels in sorted(families.items()):
        names = {name for label in labels for name in declared[label]}
        metrics = [m for m in diagnostics if m.source == "planner" and m.name in names] + harness
        out.append((family, metrics, _mechanism_rows(results, set(labels), metrics)))
    return out


def _mechanism_rows(
    results: Results, labels: set[str], metrics: Sequence[Metric]
) -> list[dict[str, Any]]:
    names = results.planner_names()
    units = results.iteration_units()
    order = {label: i for i, label in enumerate(results.labels)}
    buckets: dict[tuple[str, str], list[TrialRecord]] = {}
    for trial in results.trials:
        if trial.planner_label in labels:
            buckets.setdefault((results.family_of(trial), trial.planner_label), []).append(trial)
    return [
        {
            "family": family,
            "planner_label": label,
            "planner_name": names[label],
            ITERATION_UNIT: units[label],
        }
        | summary_row(trials, metrics)
        for (family, label), trials in sorted(
            buckets.items(), key=lambda kv: (kv[0][0], order[kv[0][1]])
        )
    ]


# Below this magnitude a length, gap or difference is rounding noise (a gap of -2e-16 is 0).
# Never applied to p-values (columns named in P_COLUMNS), which are legitimately tiny.
NOISE = 1e-12
P_COLUMNS = ("pvalue", "p_holm")


def _cell(value: Any, snap: bool = True) -> Any:
    if isinstance(value, float):
        if math.isnan(value):
            return ""
        return "0" if snap and abs(value) < NOISE else f"{value:.6g}"
    return value


def write_csv(
    rows: Sequence[dict[str, Any]], path: Path, columns: Sequence[str] | None = None
) -> Path:
    """Write dict rows as CSV (nan as an empty field); columns default to the first row's keys."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fields = list(columns if columns is not None else (rows[0].keys() if rows else []))
    with replacing(path, "w", newline="", encoding="utf-8") as handle:
        writer = csv.DictWriter(handle, fieldnames=fields, extrasaction="ignore")
        writer.writeheader()
        for row in rows:
            writer.writerow({k: _cell(row.get(k), k not in P_COLUMNS) for k in fields})
    return path


def format_number(value: Any, digits: int = 4, snap: bool = True) -> str:
    """Short text for tables in HTML and Markdown (nan as an en dash)."""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "–"
        return "0" if snap and abs(value) < NOISE else f"{value:.{digits}g}"
    return str(value)
