"""Distributions of the headline metrics per planner in one map family (box plots).

The metrics are the catalogue's `headline` ones (length, turns, runtime). A length (unit
"cells") is shown relative to the exact optimum when every problem of the family has one, so maps
of different sizes share the axis; a time (unit "s") on a log scale. A path metric covers the
successful trials, a cost such as runtime every trial.
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib.figure import Figure

from antbench.report.figures.style import Styles, log_ticks, new_figure, tick_text
from antbench.results.catalogue import Catalogue, Metric
from antbench.results.reader import Results


def distributed_metrics(known: Catalogue) -> list[Metric]:
    """The metrics the distribution figures show: the headline ones."""
    return known.where(headline=True)


def distribution_figure(
    results: Results, family: str, styles: Styles, metrics: list[Metric] | None = None
) -> Figure | None:
    metrics = distributed_metrics(results.metrics) if metrics is None else metrics
    trials = [t for t in results.trials if results.family_of(t) == family]
    if not trials or not metrics:
        return None
    labels = [label for label in results.labels if any(t.planner_label == label for t in trials)]
    optimum = {
        t.problem_key: (
            results.problems[t.problem_key].optimal_cost
            if t.problem_key in results.problems
            else None
        )
        for t in trials
    }
    relative = all(optimum.values())

    def scaled(metric: Metric) -> bool:
        return relative and metric.unit == "cells"

    def values(label: str, metric: Metric) -> list[float]:
        chosen = [
            t
            for t in trials
            if t.planner_label == label and (t.success or not metric.successful_only)
        ]
        out = [
            t.value(metric.name) / optimum[t.problem_key]
            if scaled(metric)
            else t.value(metric.name)
            for t in chosen
        ]
        return [v for v in out if not math.isnan(v)]

    def axis_name(metric: Metric) -> str:
        name = metric.label.lower()
        if scaled(metric):
            return f"{name} / optimum"
        return f"{name}, {metric.unit} (log scale)" if metric.unit == "s" else name

    figure = new_figure(max(9.0, min(18.0, 2.4 * len(labels))), 4.2)
    axes = figure.subplots(1, len(metrics), squeeze=False)[0]
    for ax, metric in zip(axes, metrics, strict=True):
        data = [values(label, metric) for label in labels]
        shown = [d if d else [np.nan] for d in data]
        boxes = ax.boxplot(
            shown, patch_artist=True, widths=0.6, medianprops={"color": "black", "linewidth": 1.5}
        )
        ax.set_xticks(range(1, len(labels) + 1), [tick_text(label) for label in labels])
        for box, label in zip(boxes["boxes"], labels, strict=True):
            box.set(facecolor=styles.colour(label), alpha=0.45, hatch=styles.hatch(label))
        ax.set_ylabel(axis_name(metric))
        ax.set_title(f"{family}: {metric.label.lower()}")
        ax.tick_params(axis="x", labelrotation=30)
        ax.grid(True, axis="y", alpha=0.3)
        if metric.unit == "s" and any(v > 0 for d in data for v in d):
            ax.set_yscale("log")
            log_ticks(ax.yaxis)
    return figure
