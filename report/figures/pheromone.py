"""The colony's final pheromone drawn over its map, with the path that run returned.

The field is the one the planner stored (`Result.extras["pheromone"]`; for the ACO planners the sum
of the pheromone on the legal moves into each cell, `antbench.planners.aco.fields`). Its colours
are a perceptual scale (viridis, reversed: more pheromone is darker) fitted to the field's own
range, the smallest to the largest positive value on a free cell: logarithmic when that range
spans more than LOG_RATIO (evaporation leaves old trails orders of magnitude below the new),
linear otherwise; a field of one value (the colony's trail, every other cell 0) is one colour,
its value said on the colour bar. Cells without pheromone, and blocked cells, show the map. The
path is drawn white with a black outline, so that it shows on every colour of the scale and on
the map.
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib.axes import Axes
from matplotlib.colors import LogNorm, Normalize
from matplotlib.figure import Figure
from matplotlib.image import AxesImage
from matplotlib.patheffects import withStroke

from antbench.maps.grid import GridMap
from antbench.report.figures.paths import largest_per_family, representative_trials
from antbench.report.figures.style import log_ticks
from antbench.report.mapplot import draw_map
from antbench.results.fields import PHEROMONE
from antbench.results.reader import MapRecord, Results, TrialRecord

FIELD = PHEROMONE
# A path cell is on the trail when its field value is at least this share of the field's range
# above the field's lowest value over free cells (docs/report.md, "Pheromone").
ON_TRAIL = 0.01
# Below this share of the path's cells on the trail, the caption says the trail is elsewhere.
OFF_TRAIL = 0.5
COLUMNS = 3
CMAP = "viridis_r"  # perceptual; more pheromone darker, so the trail stands out on the light map
LOG_RATIO = 100.0  # a field whose largest value is more than this times its smallest: log scale
PATH_COLOUR, PATH_OUTLINE = "white", "black"


def field_scale(values: np.ndarray) -> Normalize | None:
    """The colour scale of a field's positive values: fitted to their own range, logarithmic
    when it spans more than LOG_RATIO, linear otherwise, [0, value] for a field of one value;
    None when nothing is positive."""
    positive = values[np.isfinite(values) & (values > 0)]
    if positive.size == 0:
        return None
    low, high = float(positive.min()), float(positive.max())
    if high > LOG_RATIO * low:
        return LogNorm(vmin=low, vmax=high)
    if high > low:
        return Normalize(vmin=low, vmax=high)
    return Normalize(vmin=0.0, vmax=high)


def draw_path(ax: Axes, path: np.ndarray, *, linewidth: float = 1.4) -> None:
    """The path white with a black outline: it shows on every colour of the scale."""
    ax.plot(
        path[:, 1], path[:, 0], color=PATH_COLOUR, linewidth=linewidth, zorder=4, label="path",
        path_effects=[withStroke(linewidth=linewidth + 1.8, foreground=PATH_OUTLINE)],
    )  # fmt: skip


def draw_pheromone(
    ax: Axes,
    grid: GridMap,
    field: np.ndarray,
    *,
    path: np.ndarray | None = None,
    start: tuple[int, int] | None = None,
    goal: tuple[int, int] | None = None,
    title: str | None = None,
) -> AxesImage | None:
    """The map, the field over its free cells (`field_scale`), the path outlined, start and goal
    on top. Returns the field's image (for a colour bar), None for a field with no pheromone."""
    draw_map(ax, grid, start=start, goal=goal, title=title)
    values = np.asarray(field, dtype=np.float64)
    blocked = np.asarray(grid.blocked)
    scale = field_scale(np.where(blocked, 0.0, values)) if values.shape == blocked.shape else None
    image = None
    if scale is not None:
        shown = np.ma.masked_where(blocked | ~(values > 0), values)
        h, w = values.shape
        image = ax.imshow(
            shown,
            cmap=CMAP,
            norm=scale,
            origin="upper",
            extent=(-0.5, w - 0.5, h - 0.5, -0.5),
            interpolation="nearest",
            zorder=1,
        )
    if path is not None and len(path):
        draw_path(ax, path)
    return image


def trail_share(field: np.ndarray, path: np.ndarray | None, blocked: np.ndarray) -> float:
    """The share of the returned path's cells (start and goal included) that lie on the final
    trail: whose field value is at least ON_TRAIL of the field's range (max - min over the free
    cells) above its minimum; nan without a path or a field."""
    values = np.asarray(field, dtype=np.float64)
    if path is None or not len(path) or values.shape != blocked.shape:
        return math.nan
    free = values[~np.asarray(blocked, dtype=bool)]
    if not free.size or not np.isfinite(free).all():
        return math.nan
    low, high = float(free.min()), float(free.max())
    if high <= low:
        return math.nan
    cells = np.rint(np.asarray(path, dtype=np.float64)).astype(int)
    on_path = values[cells[:, 0], cells[:, 1]]
    return float(np.mean(on_path >= low + ON_TRAIL * (high - low)))


def trail_note(results: Results, label: str, with_field: set[str]) -> str:
    """The caption's sentence per drawn panel: the share of its path's cells on the trail, and
    where the trail is not on the returned path, that it is not."""
    parts = []
    for record, trial in pheromone_runs(results, label, with_field):
        field = results.fields(trial.trial_key).get(FIELD)
        path = results.paths([trial.trial_key]).get(trial.trial_key)
        share = trail_share(field, path, record.blocked) if field is not None else math.nan
        if math.isnan(share):
            continue
        text = f"{record.name}: {100 * share:.0f}%"
        if share < OFF_TRAIL:
            text += " (the final trail does not follow the returned path)"
        parts.append(text)
    if not parts:
        return ""
    return (
        " Share of the returned path's cells on the final trail (field at least "
        f"{100 * ON_TRAIL:.0f}% of its range above its lowest): " + "; ".join(parts) + "."
    )


def colour_bar(
    figure: Figure, image: AxesImage, ax: Axes | list[Axes], cax: Axes | None = None
) -> None:
    """The field's colour bar, its scale named (log or linear; one value: that value); in `cax`
    when given (a figure laid out by hand), else beside `ax`."""
    scale = image.norm
    kind = "log" if isinstance(scale, LogNorm) else "linear"
    label = f"pheromone into the cell ({kind})"
    if cax is not None:
        bar = figure.colorbar(image, cax=cax, label=label)
    else:
        bar = figure.colorbar(image, ax=ax, label=label, shrink=0.9)
    if isinstance(scale, LogNorm):
        log_ticks(bar.ax.yaxis)
    elif scale.vmin == 0.0:  # one value: the trail
        bar.set_ticks([0.0, float(scale.vmax)])
        bar.set_label("pheromone into the cell (one value)")


def shown_trial(
    results: Results, label: str, problem_key: str, with_field: set[str]
) -> TrialRecord | None:
    """The trial whose field is drawn: the label's representative (median-length) trial on the
    problem when its field is stored, else the stored one with the lowest seed."""
    chosen = representative_trials(results, problem_key).get(label)
    if chosen is not None and chosen.trial_key in with_field:
        return chosen
    stored = [
        t
        for t in results.trials
        if t.planner_label == label and t.problem_key == problem_key and t.trial_key in with_field
    ]
    return min(stored, key=lambda t: t.seed) if stored else None


def field_labels(results: Results, with_field: set[str]) -> list[str]:
    """The labels (in report order) with at least one trial in `with_field` (the trials that
    store a field: the pheromone or the frames)."""
    labels = {t.planner_label for t in results.trials if t.trial_key in with_field}
    return [label for label in results.labels if label in labels]


def pheromone_runs(
    results: Results, label: str, with_field: set[str]
) -> list[tuple[MapRecord, TrialRecord]]:
    """Per map family (sorted): its largest map on whose main problem `label` has a stored field,
    and the trial drawn there (`shown_trial`)."""
    return largest_per_family(
        results, lambda problem_key: shown_trial(results, label, problem_key, with_field)
    )


def pheromone_figure(results: Results, label: str, with_field: set[str]) -> Figure | None:
    """One panel per map family: the field of `label`'s run on the family's largest map."""
    panels = pheromone_runs(results, label, with_field)
    if not panels:
        return None
    columns = min(COLUMNS, len(panels))
    rows = math.ceil(len(panels) / columns)
    cell_w, cell_h = MAP_LEFT + MAP + BAR_GAP + BAR + BAR_ROOM, MAP_TOP + MAP + MAP_BOTTOM
    width, height = columns * cell_w, rows * cell_h
    figure = Figure(figsize=(width, height))  # laid out by hand: see below

    def box(x: float, y: float, w: float, h: float) -> tuple[float, float, float, float]:
        return (x / width, y / height, w / width, h / height)

    for index, (record, trial) in enumerate(panels):
        row, column = divmod(index, columns)
        x0, y0 = column * cell_w + MAP_LEFT, height - (row + 1) * cell_h + MAP_BOTTOM
        ax = figure.add_axes(box(x0, y0, MAP, MAP))
        image = _panel(ax, results, record, trial)
        if image is not None:  # each field on its own range: a colour bar per panel
            bar = figure.add_axes(box(x0 + MAP + BAR_GAP, y0 + 0.05 * MAP, BAR, 0.9 * MAP))
            colour_bar(figure, image, ax, cax=bar)
    return figure


# inches: a panel's map box and the room around it for its ticks, labels and title, its colour
# bar and the bar's tick labels and name: a layout fixed by hand, where the layout engine
# measured every tick label of the three maps and bars at each save
MAP, MAP_LEFT, MAP_BOTTOM, MAP_TOP = 3.0, 0.6, 0.5, 0.5  # the title: two lines
BAR, BAR_GAP, BAR_ROOM = 0.15, 0.12, 0.95


def _panel(ax: Axes, results: Results, record: MapRecord, trial: TrialRecord) -> AxesImage | None:
    field = results.fields(trial.trial_key).get(FIELD)
    problem = results.problems[trial.problem_key]
    path = results.paths([trial.trial_key]).get(trial.trial_key)
    length = trial.value("length")
    outcome = f"length {length:.1f}" if math.isfinite(length) else "no path"
    title = f"{record.name} ({record.family}), seed {trial.seed}: {outcome}"
    if field is None or field.shape != record.blocked.shape:
        draw_map(ax, record.grid(), start=problem.start, goal=problem.goal, title=title)
        return None
    image = draw_pheromone(
        ax, record.grid(), field, path=path, start=problem.start, goal=problem.goal, title=title
    )
    ax.title.set_fontsize(9)
    return image
