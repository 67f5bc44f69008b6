"""U and bug traps graded by depth and mouth: a pocket on the start-goal line, open to the start.

A walker led toward the goal enters the mouth and meets the back wall: the pocket is a local
minimum of the distance to the goal. Deeper pockets hold an ant longer and leave it fewer ways
out before its tabu list closes them; a mouth narrower than the pocket (a bug trap, with lips on
both sides of the mouth) lets ants in as easily but out less often.
"""

from __future__ import annotations

import numpy as np

from antbench.maps.generators._common import Params
from antbench.maps.generators.trap_layout import ORIENTATIONS, lay_out, orient
from antbench.maps.loaded import LoadedMap


def u_mask(depth: int, breadth: int, mouth: int, wall: int) -> np.ndarray:
    """One U (or bug) trap open to the west: `depth` free columns deep, `breadth` free rows wide.

    With `mouth < breadth` a lip column `wall` thick closes the open side but for `mouth` rows in
    the middle, in front of the `depth` free columns.
    """
    lip = wall if mouth < breadth else 0
    mask = np.zeros((breadth + 2 * wall, lip + depth + wall), dtype=bool)
    mask[:wall, :] = mask[-wall:, :] = mask[:, -wall:] = True
    if lip:
        gap = wall + (breadth - mouth) // 2
        mask[:, :lip] = True
        mask[gap : gap + mouth, :lip] = False
    return mask


def u_trap(
    *,
    height: int,
    width: int,
    seed: int,
    depth: int | None = None,
    breadth: int | None = None,
    mouth: int | None = None,
    wall: int = 1,
    count: int = 1,
    orientation: str = "start",
    jitter: int | None = None,
    max_draws: int = 200,
) -> LoadedMap:
    """U or bug traps (`mouth` < `breadth`) on the start-goal line, graded by `depth`.

    `count` pockets, each `depth` free columns deep (default width // 5) and `breadth` free rows
    across the line (default height // 3), walls `wall` thick; the opening is `mouth` rows wide
    (default: all of `breadth`, a plain U) and faces `orientation` (`start`, `goal`, `north`,
    `south`). Each pocket is shifted at random within its slot along the line and up to `jitter`
    rows across it (default: the line still enters the mouth). Start and goal: the middle row, a
    tenth of the width in from each side.
    """
    p = Params("u-trap", height, width, seed)
    depth = p.integer("depth", max(1, p.width // 5) if depth is None else depth, minimum=1)
    breadth = p.integer("breadth", max(1, p.height // 3) if breadth is None else breadth, minimum=1)
    mouth = p.integer("mouth", breadth if mouth is None else mouth, minimum=1)
    if mouth > breadth:
        raise p.fail("mouth", mouth, f"must be at most the pocket's breadth ({breadth})")
    wall = p.integer("wall", wall, minimum=1)
    count = p.integer("count", count, minimum=1)
    orientation = p.choice("orientation", orientation, ORIENTATIONS)
    jitter = p.integer("jitter", (mouth - 1) // 2 if jitter is None else jitter, minimum=0)
    max_draws = p.integer("max_draws", max_draws, minimum=1)
    trap = orient(u_mask(depth, breadth, mouth, wall), orientation)
    settings = {
        "depth": depth,
        "breadth": breadth,
        "mouth": mouth,
        "wall": wall,
        "count": count,
        "orientation": orientation,
        "jitter": jitter,
    }
    return lay_out(
        "u-trap", p, trap, count=count, jitter=jitter, settings=settings, max_draws=max_draws
    )
