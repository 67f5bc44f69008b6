"""Spiral traps: a square spiral wall whose one corridor winds from a mouth facing the start inward
to a dead end at the centre.

An ant that enters follows the corridor round and round, each turn taking it away from the goal
and back; at the centre the corridor ends and its tabu list has closed the way back. The number of
turns grades the trap: each adds one coil to walk in and (for the few that turn round) out.
"""

from __future__ import annotations

import itertools

import numpy as np

from antbench.maps.generators._common import Params, components
from antbench.maps.generators.trap_layout import ORIENTATIONS, lay_out, orient
from antbench.maps.loaded import LoadedMap

# The spiral's segments, in lattice steps from the centre: east 1, south 1, west 2, north 2, ...
_HEADINGS = ((0, 1), (1, 0), (0, -1), (-1, 0))


def spiral_mask(turns: int, corridor: int, wall: int) -> tuple[np.ndarray, int]:
    """A spiral of `turns` coils open to the west, and the row of its mouth's middle.

    The wall runs along a square spiral on a lattice of pitch `corridor + wall`, so neighbouring
    coils leave a corridor `corridor` cells wide between them. Its last segment (north, on the
    west side) stops one lattice step short of the coil above it: that gap is the mouth, `corridor`
    rows on the west side.
    """
    pitch = corridor + wall
    points = [(0, 0)]
    row, col = 0, 0
    for k in range(4 * turns):
        length = k // 2 + 1
        if k == 4 * turns - 1:
            length -= 2  # the mouth: stop a step below the top coil
        dr, dc = _HEADINGS[k % 4]
        row, col = row + dr * length, col + dc * length
        points.append((row, col))
    lowest = min(r for r, _ in points)
    leftmost = min(c for _, c in points)
    span_r = max(r for r, _ in points) - lowest
    span_c = max(c for _, c in points) - leftmost
    mask = np.zeros((span_r * pitch + wall, span_c * pitch + wall), dtype=bool)
    for (r0, c0), (r1, c1) in itertools.pairwise(points):
        top, bottom = sorted(((r0 - lowest) * pitch, (r1 - lowest) * pitch))
        left, right = sorted(((c0 - leftmost) * pitch, (c1 - leftmost) * pitch))
        mask[top : bottom + wall, left : right + wall] = True
    mask[:wall, :pitch] = True  # the top coil reaches the west side: the mouth faces west only
    labels = components(mask)
    centre = labels[(0 - lowest) * pitch + wall, (0 - leftmost) * pitch + wall]
    mouth_rows = np.flatnonzero(labels[:, 0] == centre)
    return mask, int(mouth_rows.mean())


def spiral_trap(
    *,
    height: int,
    width: int,
    seed: int,
    turns: int = 2,
    corridor: int = 1,
    wall: int = 1,
    count: int = 1,
    orientation: str = "start",
    jitter: int = 0,
    max_draws: int = 200,
) -> LoadedMap:
    """Square spirals on the start-goal line with a dead-end centre, graded by `turns`.

    `count` spirals of `turns` coils, the corridor `corridor` cells wide between walls `wall`
    thick; the mouth faces `orientation` (`start`, `goal`, `north`, `south`) and, facing the
    start, sits on the line. Each spiral is shifted at random within its slot along the line and
    up to `jitter` rows across it. Start and goal: the middle row, a tenth of the width in from
    each side.
    """
    p = Params("spiral-trap", height, width, seed)
    turns = p.integer("turns", turns, minimum=1)
    corridor = p.integer("corridor", corridor, minimum=1)
    wall = p.integer("wall", wall, minimum=1)
    count = p.integer("count", count, minimum=1)
    orientation = p.choice("orientation", orientation, ORIENTATIONS)
    jitter = p.integer("jitter", jitter, minimum=0)
    max_draws = p.integer("max_draws", max_draws, minimum=1)
    spiral, mouth_row = spiral_mask(turns, corridor, wall)
    aim = {"start": mouth_row, "goal": spiral.shape[0] - 1 - mouth_row}.get(orientation)
    settings = {
        "turns": turns,
        "corridor": corridor,
        "wall": wall,
        "count": count,
        "orientation": orientation,
        "jitter": jitter,
    }
    return lay_out(
        "spiral-trap",
        p,
        orient(spiral, orientation),
        count=count,
        jitter=jitter,
        settings=settings,
        max_draws=max_draws,
        aim=aim,
    )
