"""Anytime and budget figures: what a planner reaches by a given time, and within a given budget.

Anytime (`anytime_figure`): from the stored traces, the best path length so far against wall time
(left) beside the share of trials that have a path by then (right). The left curves are over the
trials that have a path at that moment (the median line and the interquartile band), so each
label's curve starts at its first solution instead of once half of the trials have one; the right
panel shows how many trials the left one stands for. A trial's curve holds its last value after it
ends. In a budget sweep only each label's largest budget on a problem enters (a shorter budget's
run is a prefix of the same kind of run, and would count as unsolved after it stopped).

Budget (`budget_figure`), Planner Arena style: solved fraction (95% Wilson intervals) and median
length of the solved trials (interquartile bars) against the trials' stored budget. Drawn only when
a label was run under more than one budget (the `budget-sweep` suite).

Lengths are divided by the problem's exact optimum when every problem drawn has one.
"""

from __future__ import annotations

import math
import textwrap
from collections.abc import Sequence
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from antbench.report.figures.convergence import step_values
from antbench.report.figures.style import Styles, fixed_figure, log_ticks, new_figure
from antbench.report.stats import wilson_interval
from antbench.results.reader import LengthCurve, Results, TrialRecord

TIME_POINTS = 200
# inches: a family's figure spans the page; a problem's is shown two to a row (and costs less)
LARGE, SMALL = (11.0, 4.0), (7.5, 2.9)


def _budget_key(trial: TrialRecord) -> tuple[float, float]:
    """A trial's budget as a sortable pair (seconds, iterations); no limit sorts as infinite."""

    def limit(value: float) -> float:
        return math.inf if math.isnan(value) else value

    return limit(trial.budget_seconds), limit(trial.budget_iterations)


def largest_budget(trials: Sequence[TrialRecord]) -> list[TrialRecord]:
    """The trials of each (label, problem) run under its largest budget (all of them when there is
    one budget, as in every suite but a sweep)."""
    top: dict[tuple[str, str], tuple[float, float]] = {}
    for t in trials:
        key = (t.planner_label, t.problem_key)
        top[key] = max(top.get(key, (-math.inf, -math.inf)), _budget_key(t))
    return [t for t in trials if _budget_key(t) == top[(t.planner_label, t.problem_key)]]


def _optimum_scale(results: Results, trials: Sequence[TrialRecord]) -> dict[str, float] | None:
    """problem key -> its optimum when every problem drawn has one (lengths relative), else None."""
    optima = {}
    for t in trials:
        problem = results.problems.get(t.problem_key)
        if problem is None or not problem.optimal_cost:
            return None
        optima[t.problem_key] = problem.optimal_cost
    return optima


def _curves(results: Results, trials: Sequence[TrialRecord]) -> tuple[dict, dict | None]:
    traces = results.length_curves(t.trial_key for t in trials)
    optima = _optimum_scale(results, trials)
    by_label: dict[str, list[LengthCurve]] = {}
    for t in trials:
        trace = traces.get(t.trial_key)
        if trace is None:  # no trace stored: a trial with no progress record counts as unsolved
            trace = LengthCurve(np.zeros(0), np.zeros(0), np.zeros(0))
        if optima is not None:
            trace = LengthCurve(
                trace.iteration, trace.seconds, trace.best_length / optima[t.problem_key]
            )
        by_label.setdefault(t.planner_label, []).append(trace)
    return by_label, optima


QUARTILES = (0.25, 0.5, 0.75)


def solved_quartiles(curves: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per column (a moment): the solved share, and the 25th, 50th and 75th percentiles of the
    finite values (the trials that have a path then); nan where none has.

    The percentiles are numpy's "inverted_cdf" ones (of k values sorted, the ceil(k q)-th), taken
    from one sort of every column at once: np.nanquantile along an axis with gaps runs a Python
    call per column, which was a third of drawing an anytime figure."""
    curves = np.asarray(curves, dtype=float)
    finite = np.isfinite(curves)
    count = finite.sum(axis=0)
    share = count / curves.shape[0] if curves.shape[0] else np.zeros(curves.shape[1])
    ordered = np.sort(np.where(finite, curves, np.inf), axis=0)  # the unsolved sort last
    out = np.full((3, curves.shape[1]), np.nan)
    some = count > 0
    columns = np.flatnonzero(some)
    for row, q in enumerate(QUARTILES):
        # k q is exact (k an integer, q a binary fraction): ceil(k q) - 1 is numpy's index
        index = np.clip(np.ceil(count[some] * q).astype(int) - 1, 0, None)
        out[row, some] = ordered[index, columns]
    return share, out[0], out[1], out[2]


def solved_set_growth(share: np.ndarray, trials: int) -> tuple[int, int] | None:
    """(solved at the first solution, solved at the end) when more trials join after a label's
    first solution: its median then runs over a set that grows (a slow trial that joins late
    can move it up); None when the set is the same throughout."""
    solved = np.rint(np.asarray(share) * trials).astype(int)
    some = solved[solved > 0]
    if some.size == 0 or some[-1] == some[0]:
        return None
    return int(some[0]), int(some[-1])


NOTE_WIDTH = 150  # characters per line of the family figure's note (11 inches at 9 points)


def growth_note(growing: Sequence[str]) -> str:
    """The family figure's note when its solved sets grow, in lines that fit the figure."""
    text = (
        "Left: each curve is over the trials solved by then, and that set grows: "
        + "; ".join(growing)
        + ". A rise can be a slower trial joining, not a path getting longer."
    )
    return "\n".join(textwrap.wrap(text, NOTE_WIDTH))


def _small_figure() -> Figure:
    """A problem's anytime figure: one of many alike, laid out by hand (style.fixed_figure)."""
    return fixed_figure(*SMALL, left=0.62, right=0.1, bottom=0.48, top=0.5, gap=0.78, columns=2)


def _draw_anytime(
    cost_ax: Any,
    share_ax: Any,
    labels: Sequence[str],
    by_label: dict[str, list[LengthCurve]],
    styles: Styles,
    grid: np.ndarray,
) -> list[str]:
    """One set of trials' best length (median line, interquartile band) on `cost_ax` and solved
    share on `share_ax` over the time `grid`, in `labels` order; returns the labels whose solved
    set grows ("label (a to b of n)")."""
    growing: list[str] = []
    for label in [lb for lb in labels if lb in by_label]:
        curves = np.array([step_values(c.seconds, c.best_length, grid) for c in by_label[label]])
        share, low, mid, high = solved_quartiles(curves)
        n = len(curves)
        cost_ax.plot(grid, mid, linewidth=1.8, label=f"{label} (n={n})", **styles.line(label))
        cost_ax.fill_between(grid, low, high, color=styles.colour(label), alpha=0.18, linewidth=0)
        share_ax.plot(grid, share, linewidth=1.8, label=label, **styles.line(label))
        joined = solved_set_growth(share, n)
        if joined is not None:
            growing.append(f"{label} ({joined[0]} to {joined[1]} of {n})")
    return growing


def _time_grid(curves: Sequence[LengthCurve]) -> np.ndarray | None:
    """TIME_POINTS moments, log-spaced over the curves' positive times (None: none has one)."""
    seconds = np.concatenate([c.seconds for c in curves] or [np.zeros(0)])
    positive = seconds[np.isfinite(seconds) & (seconds > 0)]
    if positive.size == 0:
        return None
    return np.geomspace(positive.min(), positive.max() * 1.0001, TIME_POINTS)


def anytime_figure(
    results: Results,
    trials: Sequence[TrialRecord],
    styles: Styles,
    where: str,
    *,
    small: bool = False,
) -> Figure | None:
    """Best length against time beside the solved share against time, for `trials` (one problem or
    one family); None when no trace has a positive time."""
    trials = largest_budget(trials)
    by_label, optima = _curves(results, trials)
    grid = _time_grid([c for cs in by_label.values() for c in cs])
    if grid is None:
        return None
    figure = _small_figure() if small else new_figure(*LARGE)
    cost_ax, share_ax = figure.subplots(1, 2, sharex=True)
    growing = _draw_anytime(cost_ax, share_ax, results.labels, by_label, styles, grid)
    cost_ax.set_ylabel("best path length / grid optimum" if optima else "best path length")
    figure.suptitle(where, fontsize=10 if small else 12)
    title = "best length of the solved trials"
    if growing and small:  # no room for the note: the title says it
        title += " (more join later)"
    cost_ax.set_title(title, fontsize=9 if small else 11)
    if growing and not small:
        figure.supxlabel(growth_note(growing), fontsize=9, color="#333333")
    share_ax.set_ylabel("share of trials with a path")
    share_ax.set_ylim(-0.02, 1.05)
    share_ax.set_title("solved fraction", fontsize=9 if small else 11)
    for ax in (cost_ax, share_ax):
        ax.set_xscale("log")
        log_ticks(ax.xaxis)
        ax.set_xlabel("time, s (log scale)")
        ax.grid(True, alpha=0.3)
    if cost_ax.get_lines():
        cost_ax.legend(fontsize="small", title="median, IQR band")
    return figure


def budget_axis(trials: Sequence[TrialRecord]) -> str | None:
    """ "seconds" or "iterations" when some label has trials under more than one budget of that
    kind (a sweep), else None."""
    for axis in ("seconds", "iterations"):
        seen: dict[str, set[float]] = {}
        for t in trials:
            value = getattr(t, f"budget_{axis}")
            if not math.isnan(value):
                seen.setdefault(t.planner_label, set()).add(value)
        if any(len(values) > 1 for values in seen.values()):
            return axis
    return None


def budget_figure(
    results: Results,
    trials: Sequence[TrialRecord],
    styles: Styles,
    where: str,
    *,
    small: bool = False,
) -> Figure | None:
    """Solved fraction and median length against budget; None unless the trials hold a sweep.
    Iteration budgets count each planner's own iterations: one row of panels per unit, so that
    two units never share an axis."""
    axis = budget_axis(trials)
    if axis is None:
        return None
    optima = _optimum_scale(results, trials)
    labels = [lb for lb in results.labels if any(t.planner_label == lb for t in trials)]
    rows: dict[str, list[str]] = {"s": labels}
    if axis == "iterations":
        units = results.iteration_units()
        rows = {}
        for label in labels:
            rows.setdefault(units.get(label, "iterations"), []).append(label)
    width, height = SMALL if small else LARGE
    figure = new_figure(width, height * len(rows))
    grid = figure.subplots(len(rows), 2, squeeze=False)
    for (share_ax, cost_ax), (unit, members) in zip(grid, rows.items(), strict=True):
        for label in members:
            _budget_curves(share_ax, cost_ax, label, trials, axis, optima, styles)
        for ax in (share_ax, cost_ax):
            ax.set_xscale("log")
            log_ticks(ax.xaxis)
            ax.set_xlabel(f"budget, {unit} (log scale)")
            ax.grid(True, alpha=0.3)
        share_ax.set_ylim(-0.02, 1.05)
        share_ax.set_ylabel("solved fraction (95% Wilson CI)")
        share_ax.set_title("solved fraction by budget", fontsize=9 if small else 11)
        cost_ax.set_ylabel(
            "median length / optimum (IQR bars)" if optima else "median length (IQR bars)"
        )
        cost_ax.set_title("length of the solved trials by budget", fontsize=9 if small else 11)
    figure.suptitle(where, fontsize=10 if small else 12)
    handles = [h for row in grid for h in zip(*row[0].get_legend_handles_labels(), strict=True)]
    figure.legend(
        [h for h, _ in handles],
        [text for _, text in handles],
        loc="outside lower center",
        fontsize="small",
        ncols=min(4, max(1, len(labels))),
    )
    return figure


def _budget_curves(
    share_ax: Any,
    cost_ax: Any,
    label: str,
    trials: Sequence[TrialRecord],
    axis: str,
    optima: dict[str, float] | None,
    styles: Styles,
) -> None:
    """One label's solved fraction and median length against its budgets."""
    by_budget: dict[float, list[TrialRecord]] = {}
    for t in trials:
        value = getattr(t, f"budget_{axis}")
        if t.planner_label == label and not math.isnan(value):
            by_budget.setdefault(value, []).append(t)
    budgets = sorted(by_budget)
    share, share_err, mid, err = [], [[], []], [], [[], []]
    for budget in budgets:
        chosen = by_budget[budget]
        wins = sum(t.success for t in chosen)
        rate = wins / len(chosen)
        lo, hi = wilson_interval(wins, len(chosen))
        share.append(rate)
        share_err[0].append(rate - lo)
        share_err[1].append(hi - rate)
        lengths = np.array(
            [
                t.value("length") / (optima[t.problem_key] if optima else 1.0)
                for t in chosen
                if t.success and not math.isnan(t.value("length"))
            ]
        )
        if lengths.size:
            q1, q2, q3 = np.quantile(lengths, [0.25, 0.5, 0.75], method="inverted_cdf")
            mid.append(q2)
            err[0].append(q2 - q1)
            err[1].append(q3 - q2)
        else:
            mid.append(np.nan)
            err[0].append(0.0)
            err[1].append(0.0)
    common = dict(capsize=3, markersize=5, linewidth=1.4, **styles.points(label))
    line = styles.line(label)["linestyle"]
    share_ax.errorbar(budgets, share, yerr=share_err, label=label, linestyle=line, **common)
    cost_ax.errorbar(budgets, mid, yerr=err, label=label, linestyle=line, **common)


# inches: one problem's pair of panels in a family's small multiples, and the room around them
CELL_WIDTH, CELL_HEIGHT, PANEL_GAP, CELL_GAP = 7.5, 2.25, 0.72, 0.55
MARGIN_LEFT, MARGIN_RIGHT, MARGIN_BOTTOM, TITLE_ROOM = 0.62, 0.12, 0.2, 0.4
PROBLEMS_PER_ROW, LEGEND_COLUMNS = 2, 4
LEGEND_LINE = 0.22  # inches per line of the legend (its title's and each row of labels)


def _problem_n(curves: dict[str, list[LengthCurve]]) -> str:
    """ "n=10 per label", or the range when the labels ran different numbers of trials."""
    counts = sorted({len(c) for c in curves.values()})
    return f"n={counts[0]}" if len(counts) == 1 else f"n={counts[0]}-{counts[-1]}"


def anytime_problems_figure(
    results: Results,
    problems: Sequence[tuple[str, Sequence[TrialRecord]]],
    styles: Styles,
    family: str,
) -> Figure | None:
    """Small multiples: one pair of panels (best length, solved share) per problem of a family,
    PROBLEMS_PER_ROW problems to a row, every panel on the same time axis and every right one on
    the same share axis, with one legend; in place of a figure per problem, which drew the same
    axes, ticks and legend once per problem. None when no trace has a positive time."""
    drawn = []
    for where, trials in problems:
        by_label, optima = _curves(results, largest_budget(trials))
        drawn.append((where, by_label, optima))
    grid = _time_grid([c for _, by_label, _ in drawn for cs in by_label.values() for c in cs])
    if grid is None:
        return None
    labels = [lb for lb in results.labels if any(lb in by_label for _, by_label, _ in drawn)]
    legend_rows = math.ceil(len(labels) / LEGEND_COLUMNS)
    top = TITLE_ROOM + LEGEND_LINE * (legend_rows + 1) + 0.15
    per_row = min(PROBLEMS_PER_ROW, len(drawn))
    rows = math.ceil(len(drawn) / per_row)
    width = MARGIN_LEFT + per_row * CELL_WIDTH + (per_row - 1) * CELL_GAP + MARGIN_RIGHT
    height = top + rows * CELL_HEIGHT + MARGIN_BOTTOM
    figure = Figure(figsize=(width, height))
    panel_w = (CELL_WIDTH - MARGIN_LEFT - PANEL_GAP) / 2
    panel_h = CELL_HEIGHT - 0.85  # below: ticks' room; above: the panels' and problem's titles
    for index, (where, by_label, optima) in enumerate(drawn):
        row, column = divmod(index, per_row)
        x0 = MARGIN_LEFT + column * (CELL_WIDTH + CELL_GAP)
        y0 = height - top - (row + 1) * CELL_HEIGHT + 0.3
        cost_ax = figure.add_axes((x0 / width, y0 / height, panel_w / width, panel_h / height))
        share_ax = figure.add_axes(
            ((x0 + panel_w + PANEL_GAP) / width, y0 / height, panel_w / width, panel_h / height)
        )
        growing = _draw_anytime(cost_ax, share_ax, results.labels, by_label, styles, grid)
        figure.text(
            (x0 + panel_w + PANEL_GAP / 2) / width, (y0 + panel_h + 0.3) / height,
            f"{where} ({_problem_n(by_label)} per label)", ha="center", va="bottom", fontsize=9,
        )  # fmt: skip
        title = "best length" + (" (more join later)" if growing else "")
        # a title at a given height: matplotlib places a free one by measuring the axes' ticks
        cost_ax.set_title(title, fontsize=8.5, y=1.0, pad=3)
        share_ax.set_title("solved fraction", fontsize=8.5, y=1.0, pad=3)
        cost_ax.set_ylabel("length / optimum" if optima else "length", fontsize=8.5)
        last_row = index + per_row >= len(drawn)
        # one time range on every panel and one share range on every right panel, set on each:
        # axes shared through matplotlib pass every change of limits to all their siblings
        share_ax.set_ylim(-0.02, 1.05)
        for ax in (cost_ax, share_ax):
            ax.set_xscale("log")
            ax.set_xlim(grid[0], grid[-1])
            log_ticks(ax.xaxis)
            ax.grid(True, alpha=0.3)
            ax.tick_params(labelsize=8, labelbottom=last_row)
            if last_row:
                ax.set_xlabel("time, s (log scale)", fontsize=8.5)
    handles = {}
    for ax in figure.axes:
        for handle, text in zip(*ax.get_legend_handles_labels(), strict=True):
            handles.setdefault(text.split(" (n=")[0], handle)
    figure.suptitle(
        f"Anytime per problem: {family} maps", fontsize=11, y=1 - 0.08 / height, va="top"
    )
    figure.legend(
        list(handles.values()), list(handles), loc="upper center", fontsize="small",
        ncols=min(LEGEND_COLUMNS, len(handles)), bbox_to_anchor=(0.5, 1 - TITLE_ROOM / height),
        title="median (line) and interquartile band", title_fontsize="small",
    )  # fmt: skip
    return figure
