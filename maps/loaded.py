"""A map with its queries, where it came from and its family: what every map source returns.

Generators, presets and the loader (`antbench.maps.loading`) all make `LoadedMap`s; keeping it
here, apart from the loader, means the generators and presets never import the loader that
imports them.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from antbench.maps.checks import Checker
from antbench.maps.errors import MapError
from antbench.maps.grid import Cell, GridMap, MotionModel
from antbench.maps.scenario import Scenario

# Families group maps in reports.
FAMILIES = ("paper", "literature", "random", "trap", "maze", "rooms", "movingai", "file")
# The motion model under which MovingAI `.scen` optima (and the presets' stored ones) hold.
SCEN_MOTION = MotionModel(connectivity=8, corner_cutting=False)


@dataclass(frozen=True)
class LoadedMap:
    """A map with its stored queries, its default query (if any), where it came from and its family.

    `family` is a short tag for grouping in reports: one of `FAMILIES`.
    """

    map: GridMap
    scenarios: tuple[Scenario, ...] = ()
    default_start: Cell | None = None
    default_goal: Cell | None = None
    source: str = ""
    family: str = "file"

    def __post_init__(self) -> None:
        Checker(f"map {self.name!r}", MapError).choice("family", self.family, FAMILIES)
        if (self.default_start is None) != (self.default_goal is None):
            raise MapError(f"map {self.name!r}: give both a default start and goal, or neither")
        for which in ("default_start", "default_goal"):
            cell = getattr(self, which)
            if cell is not None and not self.map.is_free(cell):
                raise MapError(f"map {self.name!r}: {which} {cell} is not a free cell of the map")

    @property
    def name(self) -> str:
        return self.map.name

    def scenario(self, index: int) -> Scenario:
        """Scenario `index` (from 0), or an error saying how many there are."""
        if not self.scenarios:
            raise MapError(f"map {self.name!r} ({self.source}) has no scenarios (.scen file)")
        if not 0 <= index < len(self.scenarios):
            raise MapError(
                f"map {self.name!r} has scenarios 0..{len(self.scenarios) - 1}; got {index}"
            )
        return self.scenarios[index]

    def with_motion(self, motion: MotionModel | None) -> LoadedMap:
        """The same map and queries under another motion model.

        Stored optima hold for 8-connected moves without corner cutting only; under any other
        model they are dropped (set to None) rather than reported wrongly.
        """
        if motion is None or motion == self.map.motion:
            return self
        scenarios = self.scenarios
        if motion != SCEN_MOTION:
            scenarios = tuple(replace(s, optimal_cost=None) for s in scenarios)
        return replace(self, map=self.map.with_motion(motion), scenarios=scenarios)
