"""Importing this module loads what every trial needs, compiled code included: the exact segment
test the judge uses, networkx and the built-in grid planners (the colony kernel of both ACO
planners: numba caches, about a second to load; on a fresh install, a first compile of about 20 s,
announced on stderr).

The worker pool's fork server imports it once (`antbench.benchmarks.pool.PRELOAD`), so each new
worker process is forked with the kernels in memory and A* and both ACO planners already warm
(`antbench.benchmarks.warmup.ensure_warm` ran here: their trials record `setup_s` 0). Any other
planner class is warmed in the worker before its first timed trial.
"""

from __future__ import annotations

import numpy as np

import antbench.benchmarks.execute
import antbench.planners.api  # noqa: F401
from antbench.benchmarks.warmup import announcing_compiles, ensure_warm
from antbench.maps.grid import GridMap
from antbench.maps.metrics import measure


def builtin_grid_planners() -> list:
    """One instance of each built-in grid planner (OMPL's are left to the worker: its import is
    optional and its own setup is per query)."""
    from antbench.planners.aco.configs import ClassicACO, ModifiedACO
    from antbench.planners.astar import AStar

    return [AStar(), ClassicACO(), ModifiedACO()]


def preload() -> None:
    """Load (or compile, announced) the built-in kernels in this process and warm the built-in
    grid planners."""
    with announcing_compiles():
        measure(
            GridMap(np.zeros((2, 2), dtype=bool)),
            np.array([[0.0, 0.0], [1.0, 1.0]]),
            (0, 0),
            (1, 1),
            grid_moves=True,
        )
        try:
            for planner in builtin_grid_planners():
                ensure_warm(planner)
        except Exception:  # a broken planner shows in the trials that use it
            pass


preload()
