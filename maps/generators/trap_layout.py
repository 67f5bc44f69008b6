"""Lay trap shapes out on a horizontal start-goal line: the graded trap families' shared placement.

Each graded family (`u-trap`, `comb-trap`, `spiral-trap`) draws one trap as a boolean mask whose
opening faces west, toward the start; this module turns it to the asked orientation, spaces
`count` copies along the middle row between start and goal (each shifted at random within its slot
and up to `jitter` rows across), redraws a layout that cuts the start from the goal, and names a
layout that cannot fit. Keeping the line horizontal makes depth, mouth and corridor exact cell
counts, which is what grading difficulty needs.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from antbench.maps.errors import MapError
from antbench.maps.generators._common import Params, connected, finish
from antbench.maps.loaded import LoadedMap

# Which side the trap's opening faces. np.rot90 turns counter-clockwise: a mask built open to the
# west (the start) ends open to this side.
ORIENTATIONS = ("start", "goal", "north", "south")
_ROTATIONS = {"start": 0, "south": 1, "goal": 2, "north": 3}


def orient(mask: np.ndarray, orientation: str) -> np.ndarray:
    """The west-opening `mask` turned so that its opening faces `orientation`."""
    return np.rot90(mask, _ROTATIONS[orientation]).copy()


def default_query(p: Params) -> tuple[tuple[int, int], tuple[int, int]]:
    """Start and goal on the middle row, a tenth of the width in from each side."""
    margin = max(1, p.width // 10)
    return (p.height // 2, margin), (p.height // 2, p.width - 1 - margin)


def lay_out(
    generator: str,
    p: Params,
    trap: np.ndarray,
    *,
    count: int,
    jitter: int,
    settings: Mapping[str, Any],
    max_draws: int = 200,
    aim: int | None = None,
) -> LoadedMap:
    """`count` copies of `trap` centred on the middle row between the default start and goal.

    The copies sit in equal slots along the line, at least one free column apart and one free
    column clear of start and goal, with a free row above and below (so the map is never cut by
    a trap alone). A draw that still cuts start from goal is redrawn, up to `max_draws` times.
    """
    h, w = p.height, p.width
    start, goal = default_query(p)
    rows, cols = trap.shape
    if rows > h - 2:
        raise MapError(
            f"generator {generator!r}: the trap is {rows} rows tall across the start-goal line; "
            f"a {h}-row map leaves no way around it (at most {h - 2}); lower its size parameters"
        )
    room = goal[1] - start[1] - 1  # free columns strictly between start and goal
    slot = (room - 1) // count  # each slot holds one trap and the free column after it
    if slot < cols + 1:
        need = count * (cols + 1) + 3 + 2 * start[1]
        raise MapError(
            f"generator {generator!r}: {count} trap(s) {cols} columns long do not fit between "
            f"start {start} and goal {goal}; the map needs a width of about {need}, or fewer "
            "or smaller traps"
        )
    centre_top = h // 2 - ((rows - 1) // 2 if aim is None else aim)
    centre_top = min(max(1, centre_top), h - 1 - rows)
    lowest, highest = max(1, centre_top - jitter), min(h - 1 - rows, centre_top + jitter)
    rng = p.rng()
    for _draw in range(max_draws):
        blocked = np.zeros((h, w), dtype=bool)
        for i in range(count):
            first = start[1] + 2 + i * slot
            left = first + int(rng.integers(0, slot - cols))
            top = int(rng.integers(lowest, highest + 1)) if highest > lowest else centre_top
            blocked[top : top + rows, left : left + cols] |= trap
        if connected(blocked, start, goal):
            return finish(generator, p, blocked, start, goal, "trap", settings)
    raise MapError(
        f"generator {generator!r}: start and goal were not connected in {max_draws} draws; "
        "use fewer or smaller traps, or a larger map"
    )
