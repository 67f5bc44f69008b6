"""The "Literature" table: per map and planner, success, gap to the optimum, turns and time, with
the figures a planner's source publishes for that map beside ours.

Shown for a store with maps of the `literature` family (published maps, as the `literature` suite
runs them) or with published figures declared by its suite (`[[report.published]]`, stored with
the run). It names no planner: the published figures are the suite's data, keyed by label and
map name.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from antbench.report import tables
from antbench.report.content import Cell, TableItem
from antbench.report.rounding import percent
from antbench.report.views import anchor
from antbench.results.reader import Results, TrialRecord

LITERATURE_FAMILY = "literature"
TITLE = "Literature: per map"
CSV_NAME = "literature.csv"
COLUMNS = (
    "map", "motion", "optimum", "planner_label", "runs", "success_rate",
    "gap_median", "gap_q1", "gap_q3", "turns_median", "runtime_s_median",
    "published_length", "published_gap", "published_iteration_of_best", "published_runs",
    "published_source",
)  # fmt: skip


def published_figures(results: Results) -> dict[tuple[str, str], dict[str, Any]]:
    """(label, map name) -> the published figure the latest run's suite declares for it."""
    for run in reversed(results.runs):
        entries = run.report.get("published") if isinstance(run.report, dict) else None
        if entries:
            return {(e["label"], e["map"]): e for e in entries if isinstance(e, dict)}
    return {}


def _runs(trials: Sequence[TrialRecord]) -> tuple[int, int]:
    """(runs, successful runs), a deterministic planner's one trial counting for every seed it
    stands for."""
    runs = sum(len(t.seeds) for t in trials)
    return runs, sum(len(t.seeds) for t in trials if t.success)


def _snapped(value: float) -> float:
    return 0.0 if abs(value) < 1e-9 else value


def _median(values: Sequence[float]) -> float:
    finite = [v for v in values if math.isfinite(v)]
    return float(np.median(finite)) if finite else math.nan


def literature_rows(results: Results) -> list[dict[str, Any]]:
    """One row per (map, planner label), maps by name, labels in the store's order."""
    published = published_figures(results)
    buckets: dict[tuple[str, str], list[TrialRecord]] = {}
    for trial in results.trials:
        buckets.setdefault((trial.problem_key, trial.planner_label), []).append(trial)
    order = {label: i for i, label in enumerate(results.labels)}
    rows = []
    for (problem_key, label), trials in buckets.items():
        problem = results.problems[problem_key]
        record = results.maps[problem.map_key]
        runs, solved = _runs(trials)
        won = [t for t in trials if t.success]
        # a path at the optimum can come out 1e-15 below it: no negative zero on the page
        gaps = [_snapped(100 * t.value("gap_grid")) for t in won for _ in t.seeds]
        q1, q3 = np.percentile(gaps, [25, 75]) if gaps else (math.nan, math.nan)
        figure = published.get((label, problem.name), {})
        optimum = problem.optimal_cost
        length = figure.get("length", math.nan)
        rows.append(
            {
                "map": problem.name,
                "motion": f"{record.connectivity}-connected"
                + (", corner cutting" if record.corner_cutting else ""),
                "optimum": optimum if optimum is not None else math.nan,
                "planner_label": label,
                "runs": runs,
                "success_rate": solved / runs if runs else math.nan,
                "gap_median": _median(gaps),
                "gap_q1": float(q1),
                "gap_q3": float(q3),
                "turns_median": _median([t.value("turns") for t in won for _ in t.seeds]),
                "runtime_s_median": _median([t.value("runtime_s") for t in trials]),
                "published_length": length,
                "published_gap": _snapped(100 * (length / optimum - 1)) if optimum else math.nan,
                "published_iteration_of_best": figure.get("iteration_of_best", ""),
                "published_runs": figure.get("runs", ""),
                "published_source": figure.get("source", ""),
            }
        )
    rows.sort(key=lambda row: (row["map"], order.get(row["planner_label"], len(order))))
    return rows


def _number(value: float, places: int, suffix: str = "") -> Cell:
    if not math.isfinite(value):
        return Cell("–", sort=None)
    shown = round(value, places) + 0.0  # -0.0 + 0.0 is 0.0: no "-0.0" for a value rounded to 0
    return Cell(f"{shown:.{places}f}{suffix}", sort=value)


def _published_cell(row: dict[str, Any]) -> Cell:
    length = row["published_length"]
    if not math.isfinite(length):
        return Cell("–", numeric=False)
    parts = [f"{length:.4f} ({round(row['published_gap'], 1) + 0.0:+.1f}%)"]
    if row["published_iteration_of_best"]:
        parts.append(f"best at iteration {row['published_iteration_of_best']}")
    if row["published_runs"]:
        runs = row["published_runs"]
        parts.append(f"{runs} run" + ("s" if runs != 1 else ""))
    return Cell(", ".join(parts), detail=row["published_source"], sort=length, wrap=True)


def literature_tables(results: Results, folder: Path) -> list[TableItem]:
    """The table and its CSV (folder/literature.csv), or nothing for a store it does not fit."""
    families = {record.family for record in results.maps.values()}
    if LITERATURE_FAMILY not in families and not published_figures(results):
        return []
    rows = literature_rows(results)
    csv = tables.write_csv(rows, folder / CSV_NAME, COLUMNS)
    shown = []
    for row in rows:
        rate, gap = row["success_rate"], row["gap_median"]
        success = percent(rate, math.nan, math.nan)[0]
        gap_cell = _number(gap, 1, "%")
        if math.isfinite(gap):
            gap_cell = Cell(gap_cell.text, f"[{row['gap_q1']:.1f}, {row['gap_q3']:.1f}]", gap)
        shown.append(
            (
                Cell(row["map"], sort=row["map"], numeric=False),
                Cell(row["motion"], sort=row["motion"], numeric=False),
                _number(row["optimum"], 4),
                Cell(row["planner_label"], sort=row["planner_label"], numeric=False),
                Cell(f"{success} of {row['runs']}", sort=rate),
                gap_cell,
                _number(row["turns_median"], 1),
                _number(row["runtime_s_median"], 3),
                _published_cell(row),
            )
        )
    return [
        TableItem(
            title=TITLE,
            anchor=anchor(TITLE),
            caption=(
                "per map (each under its own motion model) and planner: the share of runs that "
                "reached the goal (a deterministic planner's one run stands for every seed), and "
                "over those the median gap of the path length to the exact grid optimum under the "
                "map's motion model (quartiles beside), the median number of turns, and the "
                "median runtime over all runs. Published: the figure the planner's source "
                "publishes for the map, as the suite declares it (its gap to the same optimum, "
                "where it is published); – where the source publishes none"
            ),
            columns=(
                "Map",
                "Motion",
                "Optimum",
                "Planner",
                "Success",
                "Gap to optimum, median",
                "Turns, median",
                "Time, median (s)",
                "Published",
            ),
            rows=shown,
            csv=csv,
        )
    ]
