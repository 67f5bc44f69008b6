"""Grid maps, the motion model, map formats, generators and presets.

Importing this package is cheap: the grid (and numpy with it) loads on first use of a name below,
so `antbench --help` and `antbench planners` start without numpy.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from antbench.maps.errors import MapError, MapFormatError

if TYPE_CHECKING:
    from antbench.maps.grid import SQRT2, Cell, GridMap, MotionModel, step_cost

_FROM_GRID = ("SQRT2", "Cell", "GridMap", "MotionModel", "step_cost")


def __getattr__(name: str) -> Any:
    if name in _FROM_GRID:
        return getattr(importlib.import_module("antbench.maps.grid"), name)
    raise AttributeError(f"module 'antbench.maps' has no attribute {name!r}")


__all__ = ["SQRT2", "Cell", "GridMap", "MapError", "MapFormatError", "MotionModel", "step_cost"]
