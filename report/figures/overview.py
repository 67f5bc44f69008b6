"""The overview under the summary: success with its 95% Wilson interval, and the median length
relative to the optimum with its quartiles, per planner and map family, side by side.

Length is relative to the optimum (1 + gap) so that maps of different sizes share one axis; a
store without optima shows the plain length.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from antbench.report.figures.style import Styles, new_figure, tick_text
from antbench.report.stats import wilson_interval
from antbench.results.reader import Results, TrialRecord


def _relative_length(trial: TrialRecord) -> float:
    gap = trial.value("gap")
    return 1.0 + gap if np.isfinite(gap) else np.nan


def overview_figure(results: Results, styles: Styles, labels: list[str]) -> Figure | None:
    families = results.families
    if not families or not labels:
        return None
    by_key: dict[tuple[str, str], list[TrialRecord]] = {}
    for trial in results.trials:
        by_key.setdefault((results.family_of(trial), trial.planner_label), []).append(trial)
    relative = any(np.isfinite(t.value("gap")) for t in results.trials)
    figure = new_figure(max(7.5, 2.5 + 0.5 * len(families) * max(1, len(labels)) / 2), 3.3)
    success_ax, length_ax = figure.subplots(1, 2)
    width = 0.8 / len(labels)
    x = np.arange(len(families))
    for i, label in enumerate(labels):
        offset = x + (i - (len(labels) - 1) / 2) * width
        rates, rate_err, medians, median_err = [], [[], []], [], [[], []]
        for family in families:
            trials = by_key.get((family, label), [])
            wins = sum(t.success for t in trials)
            low, high = wilson_interval(wins, len(trials))
            rate = wins / len(trials) if trials else np.nan
            rates.append(rate)
            rate_err[0].append(rate - low if trials else 0.0)
            rate_err[1].append(high - rate if trials else 0.0)
            values = np.array(
                [
                    _relative_length(t) if relative else t.value("length")
                    for t in trials
                    if t.success
                ]
            )
            values = values[np.isfinite(values)]
            if values.size:
                q1, q2, q3 = np.percentile(values, [25, 50, 75])
            else:
                q1 = q2 = q3 = np.nan
            medians.append(q2)
            median_err[0].append(q2 - q1 if values.size else 0.0)
            median_err[1].append(q3 - q2 if values.size else 0.0)
        look = {**styles.points(label), "linestyle": "none"}
        success_ax.errorbar(offset, rates, yerr=rate_err, capsize=3, label=label, **look)
        length_ax.errorbar(offset, medians, yerr=median_err, capsize=3, **look)
    for ax in (success_ax, length_ax):
        ax.set_xticks(x, [tick_text(family) for family in families])
        ax.set_xlabel("map family")
        ax.grid(True, axis="y", alpha=0.3)
    success_ax.set_ylim(-0.03, 1.05)
    success_ax.set_ylabel("success rate")
    success_ax.set_title("Success (95% Wilson CI)")
    length_ax.set_ylabel("length / optimum" if relative else "length, cells")
    length_ax.set_title("Median length, solved (quartiles)")
    figure.legend(loc="outside lower center", fontsize="small", ncols=min(4, len(labels)))
    return figure
