"""Per-map figure: each planner's representative path over the map (as the paper's figures 3, 4).

The representative path of a planner is its median-length successful trial on the map's main
problem, the one with the most trials (lower median; ties broken by the lower seed), so that one
lucky or unlucky seed does not speak for the planner.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from antbench.report.figures.style import Styles, fixed_figure
from antbench.report.mapplot import draw_map, legend_label, side_legend, wrapped_title
from antbench.results.reader import MapRecord, ProblemRecord, Results, TrialRecord


def representative_trials(results: Results, problem_key: str) -> dict[str, TrialRecord]:
    """Label -> the median-length successful trial of that label on the problem."""
    by_label: dict[str, list[TrialRecord]] = {}
    for trial in results.trials_by_problem.get(problem_key, ()):
        if trial.success:
            by_label.setdefault(trial.planner_label, []).append(trial)
    out = {}
    for label in results.labels:
        trials = sorted(by_label.get(label, []), key=lambda t: (t.value("length"), t.seed))
        if trials:
            out[label] = trials[(len(trials) - 1) // 2]
    return out


def main_problem(results: Results, map_key: str) -> ProblemRecord | None:
    """The map's problem with the most trials (the first in the store when tied)."""
    counts: dict[str, int] = {}
    for trial in results.trials_by_map.get(map_key, ()):
        if trial.problem_key in results.problems:
            counts[trial.problem_key] = counts.get(trial.problem_key, 0) + 1
    if not counts:
        return None
    best = max(counts.values())
    key = next(k for k, n in counts.items() if n == best)
    return results.problems[key]


def largest_per_family(
    results: Results, pick: Callable[[str], TrialRecord | None]
) -> list[tuple[MapRecord, TrialRecord]]:
    """Per map family (sorted): its largest map (by cells, then name) whose main problem gives a
    trial through `pick(problem_key)`, with that trial: one panel per family, the hardest map."""
    out = []
    for family in results.families:
        candidates = []
        for key, record in results.maps.items():
            if record.family != family:
                continue
            problem = main_problem(results, key)
            trial = pick(problem.problem_key) if problem else None
            if trial is not None:
                candidates.append((record.height * record.width, record.name, record, trial))
        if candidates:
            _, _, record, trial = max(candidates, key=lambda c: (c[0], c[1]))
            out.append((record, trial))
    return out


def _draw(
    ax: Axes,
    record: MapRecord,
    paths: Mapping[str, np.ndarray],
    problem: ProblemRecord,
    title: str,
    styles: Styles,
) -> None:
    draw_map(
        ax, record.grid(), paths=dict(paths), start=problem.start, goal=problem.goal, title=title
    )
    for line in ax.get_lines():  # the report's planner styles, the same in every figure
        if line.get_label() in paths:
            line.set(**styles.line(str(line.get_label()).split(" (")[0]))


def path_overlay_figure(results: Results, map_key: str, styles: Styles) -> Figure | None:
    """The map with one representative path per planner, start and goal, and a legend."""
    record = results.maps[map_key]
    problem = main_problem(results, map_key)
    if problem is None:
        return None
    chosen = representative_trials(results, problem.problem_key)
    loaded = results.paths(t.trial_key for t in chosen.values())
    paths = {
        f"{label} (length {t.value('length'):.2f}, {int(t.value('turns'))} turns)": loaded[
            t.trial_key
        ]
        for label, t in chosen.items()
        if t.trial_key in loaded and len(loaded[t.trial_key])
    }
    optimum = "" if problem.optimal_cost is None else f", optimum {problem.optimal_cost:.2f}"
    query = "" if problem.name == record.name else f": {problem.name}"
    title = f"{record.name} ({record.family}){query}{optimum}"
    figure = _fixed_map_figure(record, title)
    ax = figure.add_subplot()
    _draw(ax, record, paths, problem, title, styles)
    if paths:
        side_legend(figure, ax, pad=LEGEND_PAD)
    _draw_every_seed(ax, results, problem, chosen, styles)
    return figure


# inches: the room right of the map held for its legend (labels wrap at mapplot.LEGEND_WIDTH
# characters, under 2 in at the legend's size) and the legend's gap to the map
LEGEND_ROOM, LEGEND_PAD = 2.35, 0.15
TITLE_LINE = 0.23  # inches per line of the title at its font size


def _fixed_map_figure(record: MapRecord, title: str) -> Figure:
    """The figure of one map's paths, laid out by hand (style.fixed_figure): one of many alike
    (a figure per map), where a layout engine made savefig lay each out by drawing it once more
    (about a fifth of its cost). The margins hold the tick labels of a map up to 999 cells a
    side, the title's wrapped lines and the legend's room; the figure's size is as before."""
    aspect = max(0.6, min(1.6, record.width / max(record.height, 1)))
    lines = wrapped_title(title).count("\n") + 1
    return fixed_figure(
        5.2 * aspect + 2.8, 5.2, left=0.55, right=LEGEND_ROOM, bottom=0.5,
        top=0.1 + TITLE_LINE * lines, gap=0.0, columns=1,
    )  # fmt: skip


def _draw_every_seed(
    ax: Axes,
    results: Results,
    problem: ProblemRecord,
    chosen: Mapping[str, TrialRecord],
    styles: Styles,
) -> None:
    """Every other successful trial's path of the drawn labels, thin and faint under the
    representative one, so that the spread over seeds shows and not one run alone."""
    others = [
        t
        for t in results.trials
        if t.problem_key == problem.problem_key
        and t.success
        and t.planner_label in chosen
        and t.trial_key != chosen[t.planner_label].trial_key
    ]
    loaded = results.paths(t.trial_key for t in others)
    for trial in others:
        path = loaded.get(trial.trial_key)
        if path is None or not len(path):
            continue
        ax.plot(
            path[:, 1], path[:, 0], color=styles.colour(trial.planner_label), alpha=0.15,
            linewidth=0.8, zorder=2, label="_every seed",
        )  # fmt: skip


# inches: a map's panel in a family's small multiples, the room for its title above it, the
# gap between panels and the room for the shared legend's rows; panels to a row at most
GRID_PANEL, GRID_TITLE, GRID_GAP, GRID_LEGEND_LINE, GRID_COLUMNS = 2.7, 0.42, 0.18, 0.17, 4
GRID_TITLE_WIDTH = 38  # characters of a panel's title per line at 8 points


def paths_grid_figure(
    results: Results, map_keys: Sequence[str], styles: Styles, family: str
) -> Figure | None:
    """Small multiples: every map of `map_keys` (one family) with each label's representative
    path (bold) and its other successful seeds (thin, faint) on its main problem, start and goal
    marked, GRID_COLUMNS maps to a row, one legend for all; no axis ticks (the cells' numbers
    are in the map's own figure). Lengths and turns are the per-map table's. None when no map
    has a main problem."""
    drawn = []
    for key in map_keys:
        problem = main_problem(results, key)
        if problem is not None:
            drawn.append((results.maps[key], problem))
    if not drawn:
        return None
    columns = min(GRID_COLUMNS, len(drawn))
    # the legend's lines at most (every label, start and goal; a long label wraps), by columns
    lines = sum(legend_label(t).count("\n") + 1 for t in [*results.labels, "start", "goal"])
    top = 0.45 + GRID_LEGEND_LINE * math.ceil(lines / columns) + 0.1
    rows = math.ceil(len(drawn) / columns)
    cell = GRID_PANEL + GRID_TITLE
    width = columns * GRID_PANEL + (columns + 1) * GRID_GAP
    height = top + rows * (cell + GRID_GAP)
    figure = Figure(figsize=(width, height))
    handles: dict[str, object] = {}
    for index, (record, problem) in enumerate(drawn):
        row, column = divmod(index, columns)
        x0 = GRID_GAP + column * (GRID_PANEL + GRID_GAP)
        y0 = height - top - (row + 1) * (cell + GRID_GAP) + GRID_GAP
        ax = figure.add_axes((x0 / width, y0 / height, GRID_PANEL / width, GRID_PANEL / height))
        chosen = representative_trials(results, problem.problem_key)
        loaded = results.paths(t.trial_key for t in chosen.values())
        paths = {
            label: loaded[t.trial_key]
            for label, t in chosen.items()
            if t.trial_key in loaded and len(loaded[t.trial_key])
        }
        _draw(ax, record, paths, problem, "", styles)
        _draw_every_seed(ax, results, problem, chosen, styles)
        optimum = "" if problem.optimal_cost is None else f", optimum {problem.optimal_cost:.2f}"
        query = "" if problem.name == record.name else f": {problem.name}"
        title = wrapped_title(f"{record.name}{query}{optimum}", GRID_TITLE_WIDTH)
        ax.set_title(title, fontsize=8, y=1.0, pad=3)
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_xlabel("")
        ax.set_ylabel("")
        for line in ax.get_lines():
            text = str(line.get_label())
            if text in ("start", "goal"):  # smaller start and goal on a small map
                line.set_markersize(line.get_markersize() * 0.7)
            if not text.startswith("_"):
                handles.setdefault(text, line)
    ordered = [lb for lb in results.labels if lb in handles] + [
        t for t in ("start", "goal") if t in handles
    ]
    figure.suptitle(f"Paths on the {family} maps", fontsize=11, y=1 - 0.08 / height, va="top")
    figure.legend(
        [handles[t] for t in ordered], [legend_label(t) for t in ordered], loc="upper center",
        fontsize="small", ncols=min(columns, len(ordered)),
        bbox_to_anchor=(0.5, 1 - 0.36 / height),
    )  # fmt: skip
    return figure
