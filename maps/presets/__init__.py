"""Maps shipped with antbench, by name: `names()`, `load(name)`, `describe(name)`.

The 20x20 maps are drawn by hand in the style of the paper's simulations (`*.txt`, 0/1 text with
start, goal and description comments). The larger ones were made by `antbench.maps.generators` with
the fixed recipes below and are stored as MovingAI `.map` files, so that a change to a generator
never changes a preset silently. Every preset has a `.scen` file whose scenario 0 is its default
query with the exact optimum (8-connected, no corner cutting). `rebuild()` rewrites the stored
files.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any

from antbench.maps.checks import unknown_name
from antbench.maps.errors import MapError
from antbench.maps.grid import GridMap
from antbench.maps.loaded import LoadedMap


@dataclass(frozen=True)
class Preset:
    """A shipped map: its data file, family, and for generated maps the recipe that made it."""

    name: str
    family: str
    generator: str | None = None
    params: dict[str, Any] = field(default_factory=dict)
    description: str = ""

    @property
    def filename(self) -> str:
        return f"{self.name}.txt" if self.generator is None else f"{self.name}.map"

    @property
    def scen_filename(self) -> str:
        return f"{self.name}.scen" if self.generator is None else f"{self.name}.map.scen"


def _made(generator: str, size: int, seed: int, description: str, family: str, **params: Any):
    name = description.split(":")[0]
    return Preset(
        name,
        family,
        generator,
        {"height": size, "width": size, "seed": seed, **params},
        description.split(": ", 1)[1],
    )


PRESETS: dict[str, Preset] = {
    preset.name: preset
    for preset in (
        Preset("paper-style-20a", "paper"),
        Preset("paper-style-20b", "paper"),
        Preset("trap-20", "trap"),
        # published maps (issue 24): their source, licence and optima in their description lines
        Preset("literature-winsleo-20", "literature"),
        Preset("literature-winsleo-20b", "literature"),
        _made(
            "random",
            50,
            50,
            "random-50: 30% random obstacles, corner to corner",
            "random",
            density=0.3,
        ),
        _made(
            "concave-traps",
            50,
            51,
            "trap-50: two concave pockets, one U and one C, opening toward the start",
            "trap",
            count=2,
            shape="mixed",
        ),
        _made(
            "random",
            100,
            100,
            "random-100: 30% random obstacles, corner to corner",
            "random",
            density=0.3,
        ),
        _made(
            "nested-traps",
            100,
            101,
            "trap-100: three nested U pockets opening toward the start",
            "trap",
            nesting=3,
            trap_size=44,
        ),
        _made(
            "dead-end-maze",
            100,
            102,
            "maze-100: perfect maze of dead ends, corridors 2 wide, corner to corner",
            "maze",
            corridor=2,
            wall=1,
        ),
        _made(
            "rooms",
            100,
            103,
            "rooms-100: 9x9 rooms of about 10 cells with doors",
            "rooms",
            room_size=10,
            door_width=2,
            extra_doors=0.25,
        ),
        _made(
            "random",
            256,
            256,
            "random-256: 30% random obstacles, corner to corner",
            "random",
            density=0.3,
        ),
        _made(
            "dead-end-maze",
            256,
            257,
            "maze-256: perfect maze of dead ends, corridors 2 wide, walls 2, corner to corner",
            "maze",
            corridor=2,
            wall=2,
        ),
    )
}


# Old names that still load, kept for one release: the 20x20 hand-made maps are in the style of the
# paper's simulations, not its figures' maps, and were renamed to say so.
ALIASES: dict[str, str] = {"paper-20a": "paper-style-20a", "paper-20b": "paper-style-20b"}


def names() -> list[str]:
    """Preset names, smallest maps first (aliases not included: see `ALIASES`)."""
    return list(PRESETS)


def canonical(name: str) -> str:
    """The preset's current name: `name` itself, or what an old alias now stands for."""
    return ALIASES.get(name, name)


def _preset(name: str) -> Preset:
    try:
        return PRESETS[canonical(name)]
    except KeyError:
        raise MapError(unknown_name("preset", name, list(PRESETS))) from None


def _data(filename: str) -> Path:
    return Path(str(resources.files(__name__).joinpath(filename)))


@cache
def _text_description(filename: str) -> str:
    from antbench.maps.formats.textgrid import read_text_grid

    return read_text_grid(_data(filename)).description


def describe(name: str) -> str:
    """One line about the preset: what is on it and how it was made."""
    preset = _preset(name)
    if preset.generator is None:
        return _text_description(preset.filename)
    recipe = " ".join(f"{key}={value}" for key, value in preset.params.items())
    return f"{preset.description} (generator {preset.generator}: {recipe})"


def load(name: str) -> LoadedMap:
    """The preset as a LoadedMap: map named after the preset, default query, scenarios.

    An alias loads its preset under the preset's current name.
    """
    from antbench.maps.formats.movingai import read_map, read_scen
    from antbench.maps.formats.textgrid import read_text_grid

    preset = _preset(name)
    path = _data(preset.filename)
    if preset.generator is None:
        text = read_text_grid(path)
        grid = GridMap(text.blocked, name=preset.name)
        start, goal = text.start, text.goal
    else:
        grid = read_map(path)
        grid = GridMap(grid.blocked, name=preset.name)
        start = goal = None
    scenarios = read_scen(_data(preset.scen_filename), grid=grid)
    if start is None and scenarios:
        start, goal = scenarios[0].start, scenarios[0].goal
    return LoadedMap(
        grid, scenarios, start, goal, source=f"preset:{preset.name}", family=preset.family
    )


def rebuild(directory: str | Path | None = None) -> list[Path]:
    """Write the generated presets' `.map` files and every preset's `.scen` (query, optimum).

    Run after an intended change to a recipe: `python -c "import antbench.maps.presets as p;
    p.rebuild()"`.
    """
    from antbench.maps.formats.movingai import write_map, write_scen
    from antbench.maps.formats.textgrid import read_text_grid
    from antbench.maps.generators import generate
    from antbench.maps.scenario import Scenario
    from antbench.maps.shortest import optimal_cost

    folder = Path(directory) if directory is not None else _data("")
    written = []
    for preset in PRESETS.values():
        if preset.generator is None:
            text = read_text_grid(folder / preset.filename)
            grid, start, goal = GridMap(text.blocked, name=preset.name), text.start, text.goal
        else:
            made = generate(preset.generator, **preset.params)
            grid, start, goal = made.map, made.default_start, made.default_goal
            written.append(write_map(folder / preset.filename, grid))
        if start is None or goal is None:
            raise MapError(f"preset {preset.name!r} has no default start and goal")
        optimum = optimal_cost(grid, start, goal)
        if optimum is None:
            raise MapError(f"preset {preset.name!r}: goal {goal} unreachable from start {start}")
        scenario = Scenario(0, 0, start, goal, optimum)
        written.append(
            write_scen(
                folder / preset.scen_filename,
                [scenario],
                map_file=preset.filename,
                width=grid.width,
                height=grid.height,
            )
        )
    return written
