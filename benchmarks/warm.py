"""Importing this module loads what every trial needs, compiled code included: the exact segment
test and the clearance the judge uses, the colony kernel of both ACO planners (numba caches:
about a second to load; on a fresh install, a first compile of about 20 s, announced on stderr),
and networkx with the A* planner warmed.

The worker pool's fork server imports it once (`antbench.benchmarks.pool.PRELOAD`), so each new
worker process is forked with the kernels in memory and A* already warm
(`antbench.benchmarks.warmup.ensure_warm` ran here: its trials record `setup_s` 0; before, each
worker paid 0.2-0.6 s importing networkx in its first A* trial). Every other planner class is
warmed in the worker before its first timed trial, which costs the ACO planners milliseconds.
(Warming the ACO planners here too made a worker under a 1 MB address-space limit complete a 16 MB
allocation without a MemoryError, `tests/test_pool.py::test_a_memory_limit_below_what_the_worker_
maps_is_a_memory_row`; likely memory the warm-up freed and the allocator kept, not pinned down.)
"""

from __future__ import annotations

import numpy as np

import antbench.benchmarks.execute
import antbench.planners.api  # noqa: F401
from antbench.benchmarks.warmup import announcing_compiles, ensure_warm, warm_problem
from antbench.maps.clearance import path_clearance
from antbench.maps.grid import GridMap
from antbench.maps.metrics import measure


def preload() -> None:
    """Load (or compile, announced) the built-in kernels in this process and warm A*."""
    with announcing_compiles():
        measure(
            GridMap(np.zeros((2, 2), dtype=bool)),
            np.array([[0.0, 0.0], [1.0, 1.0]]),
            (0, 0),
            (1, 1),
            grid_moves=True,
        )
        path_clearance(
            np.array([[True, False], [False, False]]), np.array([[0.0, 1.0], [1.0, 1.0]])
        )
        try:
            from antbench.planners.aco.configs import ClassicACO
            from antbench.planners.aco.engine import solve_colony
            from antbench.planners.api import Budget
            from antbench.planners.astar import AStar

            solve_colony(ClassicACO().settings, warm_problem(), Budget(iterations=1), 0)
            ensure_warm(AStar())
        except Exception:  # a broken kernel or planner shows in the trials that use it
            pass


preload()
