"""Convergence: best path length against iteration and against time.

Every planner is drawn against wall time. A planner is drawn against iteration when its traces
have an iteration axis (`has_iteration_axis`): more than one row, iterations strictly increasing.
That is a property of what a planner records, not of its name: a colony records one row per
iteration and an OMPL planner one per slice, while A* records a single row at the end of its search
(its expansions), which says nothing about progress. Iterations are counted in each planner's own
unit (colony iterations, RRT* samples: `Results.iteration_units`), so each unit has an axis of its
own, left of the time axis: two units are never put on one axis.

The curve is the length of the best path so far (`antbench.results.reader.LengthCurve`: the
trace's `best_length` series where the planner records one, else its `best_cost`), so the
modified ACO, whose own cost also counts turns, is on the same scale as the others.

Lengths are divided by the problem's exact optimum when every problem of the family has one, so that
several maps share one axis; the line is the median over trials and the band the interquartile
range. Before a trial's first solution its best cost is infinite: the median line starts once more
than half of the trials have a path, the band's upper edge once more than a quarter do.
"""

from __future__ import annotations

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from antbench.report.figures.style import Styles, log_ticks, new_figure
from antbench.results.reader import LengthCurve, Results, TrialRecord

TIME_POINTS = 200
ITERATION_POINTS = 400  # at most this many recorded iterations on the iteration grid
LOG_ITERATION_RATIO = 5.0  # log iteration axis when the labels' last iterations differ this much


def has_iteration_axis(trace: LengthCurve) -> bool:
    """More than one trace row, with strictly increasing iterations (a record of progress)."""
    return len(trace.iteration) > 1 and bool(np.all(np.diff(trace.iteration) > 0))


def iteration_grid(traces: list[LengthCurve]) -> np.ndarray:
    """The recorded iterations of the traces (where the step curves change), thinned to at most
    ITERATION_POINTS evenly spaced by rank, so that dense and sparse recorders both keep shape."""
    recorded = np.unique(np.concatenate([t.iteration for t in traces] or [np.zeros(0)]))
    recorded = recorded[np.isfinite(recorded)]
    if recorded.size > ITERATION_POINTS:
        ranks = np.unique(np.round(np.linspace(0, recorded.size - 1, ITERATION_POINTS)))
        recorded = recorded[ranks.astype(np.int64)]
    return recorded


def step_values(xs: np.ndarray, ys: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """The step function (the last y recorded at or before each grid x); inf before the first."""
    if xs.size == 0:
        return np.full(grid.shape, np.inf)
    idx = np.searchsorted(xs, grid, side="right") - 1
    out = np.where(idx >= 0, ys[np.clip(idx, 0, None)], np.inf)
    return out


def band(curves: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """25th, 50th and 75th percentiles per column, no interpolation (inf stays inf), inf -> nan."""
    q = np.quantile(curves, [0.25, 0.5, 0.75], axis=0, method="inverted_cdf")
    q[~np.isfinite(q)] = np.nan
    return q[0], q[1], q[2]


def _plot(
    ax: Axes,
    grid: np.ndarray,
    curves: np.ndarray,
    label: str,
    styles: Styles,
    steps: bool = False,
) -> None:
    """Median line and IQR band; `steps` draws them as the step functions they are."""
    low, mid, high = band(curves)
    drawstyle = {"drawstyle": "steps-post"} if steps else {}
    ax.plot(
        grid,
        mid,
        label=f"{label} (n={len(curves)})",
        linewidth=1.8,
        **styles.line(label),
        **drawstyle,
    )
    step = {"step": "post"} if steps else {}
    ax.fill_between(grid, low, high, color=styles.colour(label), alpha=0.18, linewidth=0, **step)


def _iteration_panel(
    ax: Axes,
    labels: list[str],
    by_label: dict[str, list[LengthCurve]],
    unit: str,
    styles: Styles,
) -> None:
    """The median curves of `labels` (one iteration unit) against their iterations."""
    grid = iteration_grid([t for lb in labels for t in by_label[lb]])
    last_iterations = []
    for label in labels:
        last = max(float(t.iteration[-1]) for t in by_label[label] if len(t.iteration))
        own_grid = grid[grid <= last]  # a label's curve ends where its longest run ended
        curves = np.array(
            [step_values(t.iteration, t.best_length, own_grid) for t in by_label[label]]
        )
        _plot(ax, own_grid, curves, label, styles, steps=True)
        last_iterations.append(last)
    if min(last_iterations) > 0 and max(last_iterations) >= LOG_ITERATION_RATIO * min(
        last_iterations
    ):
        ax.set_xscale("log")
        ax.set_xlim(max(1.0, float(grid[0])), float(grid[-1]))  # all-failed curves: no data
        log_ticks(ax.xaxis)
    ax.set_xlabel(f"{unit} (log scale)" if ax.get_xscale() == "log" else unit)


def convergence_figure(results: Results, family: str, styles: Styles) -> Figure | None:
    trials = [t for t in results.trials if results.family_of(t) == family]
    if not trials:
        return None
    traces = results.length_curves(t.trial_key for t in trials)
    optima = {t.problem_key: results.problems.get(t.problem_key) for t in trials}
    relative = all(p is not None and p.optimal_cost for p in optima.values())

    def scaled(trial: TrialRecord) -> LengthCurve | None:
        trace = traces.get(trial.trial_key)
        if trace is None or len(trace.best_length) == 0:
            return None
        if not relative:
            return trace
        return LengthCurve(
            trace.iteration,
            trace.seconds,
            trace.best_length / optima[trial.problem_key].optimal_cost,
        )

    by_label: dict[str, list[LengthCurve]] = {}
    for trial in trials:
        trace = scaled(trial)
        if trace is not None:
            by_label.setdefault(trial.planner_label, []).append(trace)
    labels = [label for label in results.labels if label in by_label]
    # a label is drawn by iteration when any of its traces has an iteration axis: its one-row
    # traces (a run that ended in its first slice) are then short runs on the same axis
    iter_labels = [lb for lb in labels if any(has_iteration_axis(t) for t in by_label[lb])]
    # one iteration axis per unit: colony iterations, RRT* samples and node expansions are never
    # put on one axis
    units = results.iteration_units()
    by_unit: dict[str, list[str]] = {}
    for label in iter_labels:
        by_unit.setdefault(units.get(label, "iterations"), []).append(label)
    panels = max(1, len(by_unit))
    figure = new_figure(4.8 * (panels + 1), 4.2)
    *iteration_axes, by_time = figure.subplots(1, panels + 1)
    ylabel = "best path length / grid optimum" if relative else "best path length"
    for by_iter, (unit, members) in zip(iteration_axes, by_unit.items(), strict=False):
        _iteration_panel(by_iter, members, by_label, unit, styles)
        by_iter.set_ylabel(ylabel)
        by_iter.set_title(f"{family}: best cost by {unit}")
    if not by_unit:
        (by_iter,) = iteration_axes
        by_iter.text(
            0.5,
            0.5,
            "no planner in this family records progress by iteration",
            ha="center",
            va="center",
            transform=by_iter.transAxes,
        )
        by_iter.set_xlabel("iteration")
        by_iter.set_ylabel(ylabel)
        by_iter.set_title(f"{family}: best cost by iteration")

    seconds = np.concatenate([t.seconds for lb in labels for t in by_label[lb]] or [np.zeros(0)])
    positive = seconds[seconds > 0]
    if positive.size:
        time_grid = np.geomspace(positive.min(), positive.max() * 1.0001, TIME_POINTS)
        for label in labels:
            curves = np.array(
                [step_values(t.seconds, t.best_length, time_grid) for t in by_label[label]]
            )
            _plot(by_time, time_grid, curves, label, styles)
        by_time.set_xscale("log")
        by_time.set_xlim(float(time_grid[0]), float(time_grid[-1]))
        log_ticks(by_time.xaxis)
    by_time.set_xlabel("time, s (log scale)")
    by_time.set_ylabel(ylabel)
    by_time.set_title(f"{family}: best cost by time")
    solved = any(np.isfinite(t.best_length).any() for lb in labels for t in by_label[lb])
    for ax in (*iteration_axes, by_time):
        ax.grid(True, alpha=0.3)
        if not solved:
            ax.text(0.5, 0.5, "no run in this family found a path", ha="center", va="center",
                    transform=ax.transAxes)  # fmt: skip
            ax.set_yticks([])
        if ax.get_lines():
            ax.legend(fontsize="small", title="median, IQR band")
    return figure
