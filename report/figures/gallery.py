"""The suite's maps at a glance: one thumbnail per map with the start and goal of its main
problem (the problem with the most trials), in family order, several to a row."""

from __future__ import annotations

import math
from collections.abc import Collection

from matplotlib.figure import Figure

from antbench.report.figures.paths import main_problem
from antbench.report.figures.style import new_figure
from antbench.report.mapplot import draw_map, wrapped_title
from antbench.results.reader import Results

COLUMNS = 5
THUMBNAIL_TITLE_WIDTH = 30  # characters of a map's name per title line at 8 points


def gallery_figure(results: Results, keys: Collection[str] | None = None) -> Figure | None:
    """Thumbnails of the maps `keys` (default: every map of the store)."""
    maps = sorted(
        ((k, m) for k, m in results.maps.items() if keys is None or k in keys),
        key=lambda kv: (kv[1].family, kv[1].name),
    )
    if not maps:
        return None
    columns = min(COLUMNS, len(maps))
    rows = math.ceil(len(maps) / columns)
    figure = new_figure(2.3 * columns, 2.5 * rows)
    axes = figure.subplots(rows, columns, squeeze=False)
    for ax in axes.flat[len(maps) :]:
        ax.set_axis_off()
    for ax, (key, record) in zip(axes.flat, maps, strict=False):
        problem = main_problem(results, key)
        draw_map(
            ax,
            record.grid(),
            start=None if problem is None else problem.start,
            goal=None if problem is None else problem.goal,
        )
        name = wrapped_title(record.name, THUMBNAIL_TITLE_WIDTH)
        ax.set_title(f"{name}\n{record.family}, {record.height}x{record.width}", fontsize=8)
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_xlabel("")
        ax.set_ylabel("")
        for line in ax.get_lines():  # smaller start and goal on a thumbnail
            line.set_markersize(line.get_markersize() * 0.6)
    return figure
