"""What every generator shares: checked parameters, the connectivity test and the finished map."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from antbench.maps.checks import Checker
from antbench.maps.errors import MapError
from antbench.maps.grid import Cell, GridMap
from antbench.maps.loaded import LoadedMap
from antbench.maps.memory import require
from antbench.maps.scenario import Scenario

# The largest map a generator makes (8192 x 8192): far larger maps are typos rather than
# benchmarks. Below it, the machine's memory is the cap: generating and the map's exact optimum
# take at most GENERATE_BYTES_PER_CELL bytes per cell (67 measured for `random`, the largest, and
# 15-20 for the others, 2026-12-24), and a map that would not fit in the memory available is
# refused before it is made, naming its size (antbench.maps.memory).
MAX_CELLS = 2**26
GENERATE_BYTES_PER_CELL = 80


class Params(Checker):
    """Checks one generator's parameters; every error names the generator, parameter and value."""

    def __init__(self, generator: str, height: Any, width: Any, seed: Any) -> None:
        super().__init__(f"generator {generator!r}", MapError)
        self.generator = generator
        self.height = self.integer("height", height, minimum=2)
        self.width = self.integer("width", width, minimum=2)
        if self.height * self.width > MAX_CELLS:
            raise self.fail(
                "height x width",
                f"{self.height} x {self.width}",
                f"is {self.height * self.width} cells, more than a generator makes ({MAX_CELLS}, "
                "e.g. 8192 x 8192)",
            )
        try:
            require(
                f"generating a {self.height} x {self.width} map ({self.height * self.width:,} "
                f"cells at {GENERATE_BYTES_PER_CELL} bytes each)",
                self.height * self.width * GENERATE_BYTES_PER_CELL,
            )
        except MapError as error:
            raise self.fail("height x width", f"{self.height} x {self.width}", str(error)) from None
        self.seed = self.integer("seed", seed, minimum=0)

    def cell(self, name: str, value: Any, default: Cell) -> Cell:
        """A (row, col) cell inside the map; accepts a pair or the text 'R,C' (from the CLI)."""
        if value is None:
            return default
        parts = (
            value.replace("(", "").replace(")", "").split(",") if isinstance(value, str) else value
        )
        try:
            row, col = (int(str(v).strip()) for v in parts)
        except (TypeError, ValueError):
            raise self.fail(name, value, "must be a cell [row, col] (or 'ROW,COL')") from None
        if not (0 <= row < self.height and 0 <= col < self.width):
            raise self.fail(
                name, value, f"must be a cell inside the {self.height}x{self.width} map"
            )
        return row, col

    def rng(self) -> np.random.Generator:
        return np.random.default_rng(self.seed)


def components(blocked: np.ndarray) -> np.ndarray:
    """Labels of the free regions under 4-connectivity.

    Without corner cutting a legal diagonal move needs both side cells free, so its two cells are
    already 4-connected: 4-connected regions are exactly the regions of the default motion model,
    and regions connected this way are connected under every motion model.
    """
    from scipy import ndimage  # 0.3-0.8 s to import: only when a map is generated

    labels, _count = ndimage.label(~blocked)
    return labels


def connected(blocked: np.ndarray, a: Cell, b: Cell) -> bool:
    """Whether free cells a and b are in one 4-connected free region."""
    if blocked[a] or blocked[b]:
        return False
    labels = components(blocked)
    return bool(labels[a] == labels[b])


def finish(
    generator: str,
    params: Params,
    blocked: np.ndarray,
    start: Cell,
    goal: Cell,
    family: str,
    settings: Mapping[str, Any],
) -> LoadedMap:
    """The LoadedMap of a generated grid: named, with its source recipe and the default query.

    The default query is also scenario 0, with its exact optimum (8-connected, no corner cutting).
    """
    from antbench.maps.shortest import optimal_cost

    name = f"{generator}-{params.height}x{params.width}-s{params.seed}"
    grid = GridMap(blocked, name=name)
    optimum = optimal_cost(grid, start, goal)
    scenarios = (Scenario(0, 0, start, goal, optimum),) if optimum is not None else ()
    recipe = " ".join(f"{key}={value}" for key, value in settings.items())
    source = f"generator:{generator} height={params.height} width={params.width} seed={params.seed}"
    return LoadedMap(
        grid,
        scenarios,
        default_start=start,
        default_goal=goal,
        source=f"{source} {recipe}".rstrip(),
        family=family,
    )
