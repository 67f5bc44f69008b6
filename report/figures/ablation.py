"""Ablation: labels of one planner that differ in their parameters, each against a reference.

One figure per planner name that appears under several labels with different parameters. The
reference is the label that runs with the planner's defaults when the suite has one
(`antbench.report.suite_labels`), else the planner's first label in suite order. Each other label
of the planner is paired with the reference on the same problem and seed; the figure shows the
median difference (label minus reference) with its 95% bootstrap interval for each headline
metric measured on the path (the catalogue's `headline` flag: length and turns; pairs where both
succeeded), and the success-rate difference over all pairs (the mean of the paired success
differences) with its 95% percentile bootstrap interval. Every resampling is seeded.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from matplotlib.figure import Figure

from antbench.report.comparable import SUCCESS
from antbench.report.figures.style import TICK_WIDTH, Styles, new_figure, tick_text
from antbench.report.roles import Roles, headline_path_metrics
from antbench.report.stats import median_difference_ci
from antbench.report.suite_labels import params_key
from antbench.results.reader import Results, TrialRecord


@dataclass(frozen=True)
class AblationGroup:
    """The labels of one planner name: the reference and the labels compared with it."""

    planner_name: str
    reference: str
    others: tuple[str, ...]
    reference_has_defaults: bool

    @property
    def why_reference(self) -> str:
        """Why the reference was chosen, for the caption."""
        if self.reference_has_defaults:
            return f"{self.reference}, the label with {self.planner_name}'s default parameters"
        return (
            f"{self.reference}, the first {self.planner_name} label of the suite (none runs "
            "with the planner's defaults)"
        )


def ablation_groups(results: Results, suite: Roles) -> list[AblationGroup]:
    """One group per planner name whose labels hold at least two different parameter sets."""
    names = results.planner_names()
    params: dict[str, str] = {}
    for trial in results.trials:
        params.setdefault(trial.planner_label, params_key(trial.params))
    groups = []
    for name in dict.fromkeys(names[label] for label in suite.order):
        labels = [label for label in suite.order if names[label] == name]
        if len({params[label] for label in labels}) < 2:
            continue
        with_defaults = [label for label in labels if label in suite.defaults]
        reference = with_defaults[0] if with_defaults else labels[0]
        others = tuple(label for label in labels if label != reference)
        groups.append(AblationGroup(name, reference, others, bool(with_defaults)))
    return groups


def changed_params(reference: TrialRecord, other: TrialRecord) -> str:
    """The parameters in which a label differs from the reference, as 'k=v' text."""
    a, b = reference.params, other.params
    keys = sorted(k for k in set(a) | set(b) if a.get(k) != b.get(k))
    return ", ".join(f"{k}={b.get(k)}" for k in keys)


def ablation_figure(
    results: Results, group: AblationGroup, styles: Styles, seed: int = 0
) -> Figure:
    reference, others = group.reference, group.others
    ref = {
        (t.suite_name, t.problem_key, t.seed): t
        for t in results.trials
        if t.planner_label == reference
    }
    metrics = [*headline_path_metrics(results.metrics), SUCCESS]
    figure = new_figure(11.0 / 3 * len(metrics), 1.6 + 0.55 * len(others))
    axes = figure.subplots(1, len(metrics), sharey=True, squeeze=False)[0]
    ticks = []
    for y, label in enumerate(others):
        pairs = [
            (ref[k], t)
            for t in results.trials
            if t.planner_label == label
            for k in [(t.suite_name, t.problem_key, t.seed)]
            if k in ref
        ]
        changed = changed_params(pairs[0][0], pairs[0][1]) if pairs else ""
        shown = tick_text(label, width=2 * TICK_WIDTH)  # beside the axis: wider than under it
        ticks.append(f"{shown}\n({changed})" if changed else shown)
        for ax, metric in zip(axes, metrics, strict=True):
            if metric is SUCCESS:
                diffs = np.array([float(c.success) - float(b.success) for b, c in pairs])
            else:
                diffs = np.array(
                    [
                        c.value(metric.name) - b.value(metric.name)
                        for b, c in pairs
                        if b.success and c.success
                    ]
                )
            if diffs.size == 0:
                continue
            if metric is SUCCESS:
                centre = float(diffs.mean())
                boot = np.random.default_rng(seed).choice(diffs, (2000, diffs.size)).mean(axis=1)
                low, high = np.percentile(boot, [2.5, 97.5])
            else:
                centre, low, high = median_difference_ci(diffs, seed=seed)
            ax.errorbar(
                centre,
                y,
                xerr=[[centre - low], [high - centre]],
                linestyle="none",
                capsize=4,
                **styles.points(label),
                label=label,
            )
    for ax, metric in zip(axes, metrics, strict=True):
        ax.axvline(0.0, color="black", linewidth=0.8)
        title = f"median {metric.label.lower()} difference"
        ax.set_title("success-rate difference" if metric is SUCCESS else title)
        ax.grid(True, axis="x", alpha=0.3)
    # one axis label for the three panels: a long reference label fits once, not three times
    figure.supxlabel(f"label minus {reference} (95% CI)", fontsize="medium")
    axes[0].set_yticks(range(len(others)), ticks)
    axes[0].set_ylim(-0.6, len(others) - 0.4)
    axes[0].invert_yaxis()
    figure.suptitle(f"Ablation of {group.planner_name}: each label against {reference}")
    return figure
