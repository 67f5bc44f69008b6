"""Comb traps: a wall across the start-goal line with dead-end corridors opening toward the start.

Each tooth gap of the comb is a corridor `corridor` cells wide (one by default) and `depth` long
that ends at the comb's back wall: an ant that goes in has only the way it came to leave by, and
its tabu list has closed that, so it dies. The number of corridors and their depth grade how
many ants a comb catches; the way round is past either end of the comb.
"""

from __future__ import annotations

import numpy as np

from antbench.maps.generators._common import Params
from antbench.maps.generators.trap_layout import ORIENTATIONS, lay_out, orient
from antbench.maps.loaded import LoadedMap


def comb_mask(teeth: int, depth: int, corridor: int, wall: int) -> np.ndarray:
    """A comb open to the west: `teeth` corridors `corridor` rows wide and `depth` columns deep.

    The corridors are separated by (and bounded on the outside by) walls `wall` rows thick, and
    closed on the east by a back wall `wall` columns thick.
    """
    rows = teeth * corridor + (teeth + 1) * wall
    mask = np.ones((rows, depth + wall), dtype=bool)
    for i in range(teeth):
        top = wall + i * (corridor + wall)
        mask[top : top + corridor, :depth] = False
    return mask


def comb_trap(
    *,
    height: int,
    width: int,
    seed: int,
    teeth: int | None = None,
    depth: int | None = None,
    corridor: int = 1,
    wall: int = 1,
    count: int = 1,
    orientation: str = "start",
    jitter: int | None = None,
    max_draws: int = 200,
) -> LoadedMap:
    """Combs of one-cell-wide dead-end corridors across the start-goal line, graded by `teeth`.

    `count` combs, each with `teeth` corridors (default: as many as fill about half the height)
    `corridor` cells wide and `depth` cells deep (default width // 5), separated by walls `wall`
    thick; the corridors open toward `orientation` (`start`, `goal`, `north`, `south`). Each comb
    is shifted at random within its slot along the line and up to `jitter` rows across it
    (default: a quarter of its height). Start and goal: the middle row, a tenth of the width in
    from each side.
    """
    p = Params("comb-trap", height, width, seed)
    corridor = p.integer("corridor", corridor, minimum=1)
    wall = p.integer("wall", wall, minimum=1)
    fill = max(1, (p.height // 2 - wall) // (corridor + wall))
    teeth = p.integer("teeth", fill if teeth is None else teeth, minimum=1)
    depth = p.integer("depth", max(1, p.width // 5) if depth is None else depth, minimum=1)
    count = p.integer("count", count, minimum=1)
    orientation = p.choice("orientation", orientation, ORIENTATIONS)
    comb = comb_mask(teeth, depth, corridor, wall)
    jitter = p.integer("jitter", comb.shape[0] // 4 if jitter is None else jitter, minimum=0)
    max_draws = p.integer("max_draws", max_draws, minimum=1)
    settings = {
        "teeth": teeth,
        "depth": depth,
        "corridor": corridor,
        "wall": wall,
        "count": count,
        "orientation": orientation,
        "jitter": jitter,
    }
    return lay_out(
        "comb-trap",
        p,
        orient(comb, orientation),
        count=count,
        jitter=jitter,
        settings=settings,
        max_draws=max_draws,
    )
