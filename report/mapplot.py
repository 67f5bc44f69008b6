"""Drawing a grid map with paths, start and goal on a matplotlib Axes (object-oriented, no pyplot).

Axes are (col, row): x is the column, y the row, row 0 at the top, so a path's (row, col) points
are drawn as `plot(col, row)`. Cell (r, c) covers [c - 0.5, c + 0.5] x [r - 0.5, r + 0.5].
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from antbench.maps.errors import MapError
from antbench.maps.grid import Cell, GridMap

FIGURE_TYPES = (".png", ".svg", ".pdf")
_CELLS = ListedColormap(["#f7f7f4", "#2b2b2b"])  # free, blocked


def draw_map(
    ax: Axes,
    grid: GridMap,
    *,
    paths: Mapping[str, np.ndarray] | None = None,
    start: Cell | None = None,
    goal: Cell | None = None,
    title: str | None = None,
) -> Axes:
    """Obstacles dark, each path a labelled line, start and goal markers (the legend: the
    caller's, `side_legend`)."""
    paths = paths or {}
    h, w = grid.shape
    ax.imshow(
        grid.blocked.astype(np.uint8),
        cmap=_CELLS,
        vmin=0,
        vmax=1,
        origin="upper",
        extent=(-0.5, w - 0.5, h - 0.5, -0.5),
        interpolation="nearest",
    )
    for label, path in paths.items():
        points = np.asarray(path, dtype=np.float64).reshape(-1, 2)
        ax.plot(points[:, 1], points[:, 0], linewidth=1.8, label=str(label), zorder=3)
    # the same size on every map (points, not cells), with a white rim, above the paths
    ends = {"markersize": 9, "markeredgecolor": "white", "markeredgewidth": 1.2, "zorder": 5}
    if start is not None:
        ax.plot(start[1], start[0], "o", color="#1a9850", label="start", **ends)
    if goal is not None:
        ax.plot(goal[1], goal[0], "*", color="#d73027", label="goal", **(ends | {"markersize": 14}))
    ax.set_xlim(-0.5, w - 0.5)
    ax.set_ylim(h - 0.5, -0.5)
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))  # cells: no fractional ticks
    ax.yaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_aspect("equal")
    ax.set_xlabel("column")
    ax.set_ylabel("row")
    if title:
        ax.set_title(wrapped_title(title))
    return ax


TITLE_WIDTH = 48  # characters per line of a map figure's title at its font size
LEGEND_WIDTH = 28  # characters per legend line: a longer label wraps instead of being cut


def wrapped_title(text: str, width: int = TITLE_WIDTH) -> str:
    """A title or legend label in lines of at most `width` characters where it can break: at
    spaces, after a comma and before a bracket (never inside a name, nor at its hyphens), so that
    a generated map's or a sweep label's long name ('comb-trap-50x50[count=4,depth=3,teeth=23]')
    wraps instead of running past the figure (or into its neighbour)."""
    pieces = [p for p in re.split(r"(?<=[ ,])|(?=\[)", text) if p]
    lines: list[str] = []
    line = ""
    for piece in pieces:
        if line and len(line.rstrip()) + len(piece.rstrip()) > width:
            lines.append(line.rstrip())
            line = piece.lstrip()
        else:
            line += piece
    lines.append(line.rstrip())
    return "\n".join(lines)


def legend_label(text: str) -> str:
    """A legend label wrapped to LEGEND_WIDTH, its bracketed part ('(length 41.87, 13 turns)')
    on a line of its own when the label is too long for one."""
    head, sep, tail = text.partition(" (")
    if len(text) <= LEGEND_WIDTH or not sep:
        return wrapped_title(text, LEGEND_WIDTH)
    return wrapped_title(head, LEGEND_WIDTH) + "\n" + wrapped_title("(" + tail, LEGEND_WIDTH)


def side_legend(figure: Figure, ax: Axes, pad: float | None = None) -> None:
    """The axes' legend beside them, outside, in the figure's own layout: the constrained layout
    makes room for it and a long label wraps, so no label is cut at the figure's edge. A figure
    laid out by hand (no layout engine) gives `pad`, the inches between the map (as its equal
    aspect shrinks it) and the legend's upper left corner, level with the map's top."""
    handles, labels = ax.get_legend_handles_labels()
    if not handles:
        return
    texts = [legend_label(text) for text in labels]
    if pad is None:
        figure.legend(handles, texts, loc="outside right upper", fontsize="small")
        return
    ax.apply_aspect()  # the box the map takes in its slot (no drawing needed)
    box = ax.get_position()
    figure.legend(
        handles, texts, loc="upper left", fontsize="small", borderaxespad=0.0,
        bbox_to_anchor=(box.x1 + pad / figure.get_figwidth(), box.y1),
    )  # fmt: skip


def map_figure(grid: GridMap, **drawing: Any) -> Figure:
    """The map (see `draw_map`) on a Figure of its own, the legend beside it (`side_legend`)."""
    h, w = grid.shape
    side = 6.0
    legend = 2.3 if drawing.get("paths") else 0.0
    size = (side * min(1.0, w / h) + 1.0 + legend, side * min(1.0, h / w) + 0.8)
    figure = Figure(figsize=size, layout="constrained")
    ax = draw_map(figure.add_subplot(), grid, **drawing)
    if drawing.get("paths"):
        side_legend(figure, ax)
    return figure


def save_map_figure(path: str | Path, grid: GridMap, **drawing: Any) -> Path:
    """`map_figure` saved as PNG, SVG or PDF by the suffix of `path`."""
    path = Path(path)
    if path.suffix.lower() not in FIGURE_TYPES:
        raise MapError(f"{path}: cannot save a figure as {path.suffix!r}; use .png, .svg or .pdf")
    figure = map_figure(grid, **drawing)
    path.parent.mkdir(parents=True, exist_ok=True)  # `--plot examples/path.png` from a fresh clone
    figure.savefig(path, dpi=120)
    return path
