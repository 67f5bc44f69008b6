"""Importing this module loads what every trial needs, compiled code included: the exact segment
test the judge uses and the colony kernel of both ACO planners (numba caches: about a second to
load; on a fresh install, a first compile of about 20 s, announced on stderr).

The worker pool's fork server imports it once (`antbench.benchmarks.pool.PRELOAD`), so each new
worker process is forked with the kernels in memory instead of loading them itself. Planner classes
are still warmed in each worker before their first timed trial
(`antbench.benchmarks.warmup.ensure_warm`), which then costs milliseconds.
"""

from __future__ import annotations

import numpy as np

import antbench.benchmarks.execute
import antbench.planners.api  # noqa: F401
from antbench.benchmarks.warmup import announcing_compiles, warm_problem
from antbench.maps.grid import GridMap
from antbench.maps.metrics import measure


def preload() -> None:
    """Load (or compile, announced) the built-in kernels in this process."""
    with announcing_compiles():
        measure(
            GridMap(np.zeros((2, 2), dtype=bool)),
            np.array([[0.0, 0.0], [1.0, 1.0]]),
            (0, 0),
            (1, 1),
            grid_moves=True,
        )
        try:
            from antbench.planners.aco.configs import ClassicACO
            from antbench.planners.aco.engine import solve_colony
            from antbench.planners.api import Budget

            solve_colony(ClassicACO(), warm_problem(), Budget(iterations=1), 0)
        except Exception:  # a broken kernel shows in the trials that use it
            pass


preload()
