"""A frame strip of a colony's best path over its iterations (after 1, 5, 10, 25, 50 and all).

One row per map family: the label's representative run (median-length success) on the main problem
of the family's largest map. The frames are what the run itself recorded: the colony keeps its best
path so far after those iterations (`Result.extras`, stored beside the pheromone field for the
trials the suite's `[report] pheromone` keeps); the last frame is the stored path. A trial without
stored frames (a store written before the colonies recorded them, or `pheromone = "none"`) draws no
strip. Nothing here runs a planner.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from antbench.report.figures.pheromone import field_labels, pheromone_runs
from antbench.report.figures.style import Styles
from antbench.report.mapplot import draw_map
from antbench.results.fields import FRAME_ITERATIONS, FRAMES
from antbench.results.reader import MapRecord, Results, TrialRecord

# the labels with stored frames: the rule of any stored field
frame_labels = field_labels


def strip_runs(
    results: Results, label: str, with_frames: set[str]
) -> list[tuple[MapRecord, TrialRecord]]:
    """Per family (sorted): the family's largest map on whose main problem `label` has a trial
    with stored frames, and that trial (the representative one when its frames are stored):
    chosen as the pheromone figure chooses its runs."""
    return pheromone_runs(results, label, with_frames)


def frames_of(results: Results, trial: TrialRecord, width: int) -> list[tuple[int, np.ndarray]]:
    """(iteration, best path as (N, 2) rows and columns) per stored frame, then the stored end."""
    stored = results.fields(trial.trial_key)
    cells, iterations = stored.get(FRAMES), stored.get(FRAME_ITERATIONS)
    out: list[tuple[int, np.ndarray]] = []
    if cells is not None and iterations is not None and len(cells) == len(iterations):
        for row, k in zip(cells, iterations, strict=True):
            flat = row[row >= 0].astype(np.int64)
            out.append((int(k), np.stack([flat // width, flat % width], axis=1).astype(float)))
    curve = results.length_curves([trial.trial_key]).get(trial.trial_key)
    done = int(curve.iteration[-1]) if curve is not None and len(curve.iteration) else 0
    final = results.paths([trial.trial_key]).get(trial.trial_key, np.zeros((0, 2)))
    out.append((done, np.asarray(final, dtype=float).reshape(-1, 2)))
    return out


def _best_lengths(results: Results, trial: TrialRecord) -> Callable[[int], float]:
    """k -> the stored trace's best length after iteration k (inf before a first path; nan for
    an iteration outside the trace's first and last rows), the trace read once. A trace the
    harness thinned (antbench.benchmarks.trace_rows) keeps every row where the best changes, so
    the last row at or before k holds the best after k exactly."""
    curve = results.length_curves([trial.trial_key]).get(trial.trial_key)
    if curve is None or not len(curve.iteration):
        return lambda k: math.nan
    iterations, lengths = curve.iteration, curve.best_length

    def best(k: int) -> float:
        if not iterations[0] <= k <= iterations[-1]:
            return math.nan
        return float(lengths[np.searchsorted(iterations, k, side="right") - 1])

    return best


# inches: a frame's map, the room above it for its two-line title, the gaps, the room left of a
# row for its map's name and right of the strip, and above it for the figure's title
PANEL, TITLE, GAP, LEFT, TOP = 2.1, 0.42, 0.15, 0.5, 0.4


def _strip_figure(columns: int, rows: int) -> tuple[Figure, list[list[Axes]]]:
    """A figure of frames laid out by hand, and its rows of axes: its maps have no ticks, so the
    room each needs is known, where a layout engine measured every one at each save."""
    width = LEFT + columns * (PANEL + GAP)
    height = TOP + rows * (PANEL + TITLE + GAP)
    figure = Figure(figsize=(width, height))
    axes = []
    for row in range(rows):
        y0 = (height - TOP - (row + 1) * (PANEL + TITLE + GAP) + GAP) / height
        axes.append(
            [
                figure.add_axes(
                    ((LEFT + c * (PANEL + GAP)) / width, y0, PANEL / width, PANEL / height)
                )
                for c in range(columns)
            ]
        )
    return figure, axes


def frame_strip_figure(
    results: Results, label: str, styles: Styles, with_frames: set[str]
) -> Figure | None:
    drawn = []
    for record, trial in strip_runs(results, label, with_frames):
        frames = frames_of(results, trial, record.blocked.shape[1])
        if len(frames) > 1:
            drawn.append((record, trial, frames))
    if not drawn:
        return None
    columns = max(len(d[2]) for d in drawn)
    figure, axes = _strip_figure(columns, len(drawn))
    for row, (record, trial, frames) in zip(axes, drawn, strict=True):
        problem = results.problems[trial.problem_key]
        best = _best_lengths(results, trial)
        for ax in row[len(frames) :]:
            ax.set_axis_off()
        for index, (ax, (k, path)) in enumerate(zip(row, frames, strict=False)):
            last = index == len(frames) - 1
            length = best(k)
            draw_map(ax, record.grid(), start=problem.start, goal=problem.goal)
            if len(path):
                ax.plot(path[:, 1], path[:, 0], linewidth=1.6, zorder=3, **styles.line(label))
            shown = f"length {length:.1f}" if math.isfinite(length) else "no path yet"
            ax.set_title(f"{'final: ' if last else ''}iteration {k}\n{shown}", fontsize=8)
            ax.set_xticks([])
            ax.set_yticks([])
            ax.set_xlabel("")
            ax.set_ylabel("")
            for line in ax.get_lines():
                if line.get_marker() in ("o", "*"):
                    line.set_markersize(line.get_markersize() * 0.6)
        row[0].set_ylabel(f"{record.name}\nseed {trial.seed}", fontsize=8)
    figure.suptitle(
        f"{label}: best path so far over the iterations", fontsize=10,
        y=1 - 0.1 / figure.get_figheight(), va="top",
    )  # fmt: skip
    return figure
