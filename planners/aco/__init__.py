"""Ant colony planners: one compiled colony loop (`kernel`), configured as Ant System, MAX-MIN,
ACS and the modified planner.

Light on import: the planner classes live in `antbench.planners.aco.configs`, numba loads on first
solve.
"""

from antbench.maps.turning import PAPER_TURNING_OPERATOR
from antbench.planners.aco.configs import (
    AntColonySystem,
    ClassicACO,
    ColonyPlanner,
    MaxMinACO,
    ModifiedACO,
)

__all__ = [
    "PAPER_TURNING_OPERATOR",
    "AntColonySystem",
    "ClassicACO",
    "ColonyPlanner",
    "MaxMinACO",
    "ModifiedACO",
]
