"""One entry point from a map name or file to a map with its queries: `load(spec)`.

`spec` is a preset name (`antbench.maps.presets.names()`) or a file, read by its extension: `.map`
(MovingAI), `.txt`/`.grid` (0/1 text), `.png`/`.pgm` (occupancy image, dark = blocked at threshold
0.5). The result is a `antbench.maps.loaded.LoadedMap`.

Any map file may have a `.scen` beside it (`X.map.scen`, `X.png.scen`, ... or else `X.scen`), as
every preset and every map `antbench maps generate` writes do. The default query is the file's own
(a text grid's `# start:`/`# goal:` comments), else scenario 0 of that `.scen`: the presets' rule,
so a written map reads back with the query it was written with, whatever its format.

A caller that must keep to some folders (a suite reads files from its own folder only) passes
`allowed`: it is called with every file before that file is opened, the `.scen` beside the map
included, and raises to refuse it. `scenarios=False` reads no `.scen` at all (a query given on the
command line needs none, so a broken one beside the map does not block it).
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from antbench.maps.checks import did_you_mean, listing
from antbench.maps.errors import MapError, MapFormatError
from antbench.maps.grid import Cell, GridMap, MotionModel
from antbench.maps.loaded import LoadedMap

if TYPE_CHECKING:
    from antbench.maps.scenario import Scenario

EXTENSIONS = {
    ".map": "MovingAI map",
    ".txt": "0/1 text grid",
    ".grid": "0/1 text grid",
    ".png": "occupancy image",
    ".pgm": "occupancy image",
}


def scen_path(map_path: Path) -> Path:
    """Where a map's `.scen` is written: `X.map.scen`, `X.png.scen`, ... (MovingAI's naming)."""
    return map_path.with_name(map_path.name + ".scen")


def scen_beside(map_path: Path) -> Path | None:
    """The `.scen` file of a map: `X.map.scen` (MovingAI's naming) or else `X.scen`."""
    for candidate in (scen_path(map_path), map_path.with_suffix(".scen")):
        if candidate.is_file():
            return candidate
    return None


def _preset_names() -> list[str]:
    from antbench.maps import presets

    return presets.names()


def _unknown(spec: str, reason: str) -> MapError:
    names = _preset_names()
    return MapError(f"{reason}{did_you_mean(spec, names)}{listing('presets', names)}")


def load(
    spec: str | os.PathLike[str],
    *,
    motion: MotionModel | None = None,
    allowed: Callable[[Path], object] | None = None,
    scenarios: bool = True,
) -> LoadedMap:
    """Load a preset by name or a map file by extension; `motion` overrides the motion model.
    `allowed(path)` is called before each file is opened (it raises to refuse one);
    `scenarios=False` skips the `.scen` beside the file."""
    from antbench.maps import presets

    if isinstance(spec, str) and (spec in _preset_names() or spec in presets.ALIASES):
        return presets.load(spec).with_motion(motion)
    path = Path(spec)
    suffix = path.suffix.lower()
    if not path.exists():
        if isinstance(spec, str) and not suffix and os.sep not in spec and "/" not in spec:
            raise _unknown(spec, f"no preset or map file named {spec!r}")
        raise _unknown(spec, f"no such map file: {path}")
    if path.is_dir():
        raise MapError(f"{path} is a directory; give a map file or a preset name")
    if suffix == ".scen":
        raise MapError(f"{path} is a scenario file; load the .map file beside it instead")
    if suffix not in EXTENSIONS:
        kinds = ", ".join(f"{ext} ({kind})" for ext, kind in EXTENSIONS.items())
        raise MapError(f"{path}: unknown map file type {path.suffix!r}; supported: {kinds}")
    check = allowed if allowed is not None else (lambda path: None)
    return _load_file(path, suffix, check, scenarios).with_motion(motion)


def _load_file(
    path: Path, suffix: str, allowed: Callable[[Path], object], with_scenarios: bool
) -> LoadedMap:
    allowed(path)
    grid, start, goal, family = _read_grid(path, suffix)
    scenarios: tuple[Scenario, ...] = ()
    scen = scen_beside(path) if with_scenarios else None
    if scen is not None:
        from antbench.maps.formats.movingai import read_scen

        allowed(scen)
        scenarios = read_scen(scen, grid=grid)
    if start is None and scenarios:
        start, goal = scenarios[0].start, scenarios[0].goal
    return LoadedMap(grid, scenarios, start, goal, source=str(path), family=family)


def _read_grid(path: Path, suffix: str) -> tuple[GridMap, Cell | None, Cell | None, str]:
    """The grid, the query the file itself holds (text grids only) and the family."""
    if suffix == ".map":
        from antbench.maps.formats.movingai import read_map

        return read_map(path), None, None, "movingai"
    if suffix in (".png", ".pgm"):
        from antbench.maps.formats.image import read_image

        return read_image(path), None, None, "file"
    from antbench.maps.formats.textgrid import read_text_grid

    text = read_text_grid(path)
    grid = GridMap(text.blocked, name=path.stem)
    for which, cell in (("start", text.start), ("goal", text.goal)):
        if cell is not None and not grid.is_free(cell):
            raise MapFormatError(path, None, f"'# {which}: {cell[0]}, {cell[1]}' is a blocked cell")
    if (text.start is None) != (text.goal is None):
        raise MapFormatError(path, None, "give both '# start:' and '# goal:' comments, or neither")
    return grid, text.start, text.goal, "file"
