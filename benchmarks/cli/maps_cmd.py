"""`antbench maps list|show|generate`: the shipped maps, a drawing of any map, new maps."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from antbench.benchmarks.cli.options import SEED, describe_exit_status, whole_number
from antbench.benchmarks.errors import SettingError
from antbench.benchmarks.settings import parse_settings
from antbench.maps.errors import MapError

ACTIONS = {
    "list": "list the presets (size, family, blocked share) and the generators with their "
    "parameters and defaults",
    "show": "draw a map (preset or file) with its default start and goal, or a scenario's",
    "generate": "generate a seeded map and write it to a file, with OUT.scen holding its default "
    "query and exact optimum",
}
MAP_OUTPUTS = (".map", ".txt", ".grid", ".png", ".pgm")
# Outputs that hold the default query themselves (comments), reachable or not.
TEXT_OUTPUTS = (".txt", ".grid")


EXIT_STATUS = {
    0: "listed, drawn or written",
    2: "bad input: unknown map, generator or parameter, a value out of range, an output type that "
    "cannot be written (one line on stderr; nothing written)",
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    describe_exit_status(parser, EXIT_STATUS)
    actions = parser.add_subparsers(dest="maps_action", metavar="ACTION", required=True)
    for name, text in ACTIONS.items():
        describe_exit_status(actions.add_parser(name, help=text, description=text), EXIT_STATUS)
    show, generate = actions.choices["show"], actions.choices["generate"]

    show.add_argument(
        "map", metavar="MAP", help="preset name or map file: .map, .txt/.grid, .png/.pgm"
    )
    show.add_argument(
        "-o", "--output", required=True, metavar="OUT", help="figure file: .png, .svg or .pdf"
    )
    show.add_argument(
        "--scenario",
        type=whole_number(minimum=0),
        metavar="N",
        help="draw scenario N (from 0) of the map's .scen instead of its default query",
    )
    show.add_argument("--title", help="figure title (default: the map's name and size)")

    generate.add_argument("generator", metavar="GENERATOR", help="generator name (see 'maps list')")
    generate.add_argument("--height", type=int, required=True, help="rows of the map (>= 2)")
    generate.add_argument("--width", type=int, required=True, help="columns of the map (>= 2)")
    generate.add_argument(
        "--seed", type=SEED, required=True, help="seed of the generator's random choices (>= 0)"
    )
    generate.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="generator parameter (repeatable), e.g. --set density=0.25; VALUE is a TOML value "
        '(true, 0.25, [5, 3], "text"); a bare word is text',
    )
    generate.add_argument(
        "-o",
        "--output",
        required=True,
        metavar="OUT",
        help="map file, by extension: .map (MovingAI), .txt/.grid (0/1 text) or .png/.pgm "
        "(image); OUT.scen beside it holds the default query and its optimum",
    )


def run(args: argparse.Namespace) -> int:
    return {"list": _list, "show": _show, "generate": _generate}[args.maps_action](args)


def _list(args: argparse.Namespace) -> int:
    from antbench.maps import generators, presets

    rows = []
    for name in presets.names():
        loaded = presets.load(name)
        grid = loaded.map
        blocked = 100.0 * (1 - grid.free_count / (grid.height * grid.width))
        rows.append((name, f"{grid.height}x{grid.width}", loaded.family, f"{blocked:.0f}%"))
    widths = [max(len(row[k]) for row in rows) for k in range(4)]
    print("presets (rows x cols, family, blocked share, description):")
    for row, name in zip(rows, presets.names(), strict=True):
        cells = "  ".join(value.ljust(width) for value, width in zip(row, widths, strict=True))
        print(f"  {cells}  {presets.describe(name)}")
    old = ", ".join(f"{alias} -> {name}" for alias, name in presets.ALIASES.items())
    print(f"old names that still load (renamed: paper-style, not the paper's own maps): {old}")
    print("\ngenerators (antbench maps generate NAME --height H --width W --seed S --set k=v):")
    for name in generators.GENERATORS:
        print(f"  {name}: {generators.describe(name)}")
    return 0


def _show(args: argparse.Namespace) -> int:
    from antbench.maps.loading import load
    from antbench.report.mapplot import FIGURE_TYPES, save_map_figure

    output = Path(args.output)
    if output.suffix.lower() not in FIGURE_TYPES:
        raise MapError(f"{output}: the figure must be .png, .svg or .pdf")
    loaded = load(args.map)
    start, goal = loaded.default_start, loaded.default_goal
    if args.scenario is not None:
        scenario = loaded.scenario(args.scenario)
        start, goal = scenario.start, scenario.goal
    grid = loaded.map
    title = args.title or f"{grid.name} ({grid.height}x{grid.width})"
    save_map_figure(output, grid, start=start, goal=goal, title=title)
    query = f", start {start}, goal {goal}" if start is not None else ""
    print(f"wrote {output} ({grid.name}, {grid.height}x{grid.width}{query})")
    return 0


def _generate(args: argparse.Namespace) -> int:
    from antbench.maps.generators import generate
    from antbench.maps.loading import scen_path

    output = Path(args.output)
    suffix = output.suffix.lower()
    if suffix not in MAP_OUTPUTS:
        raise MapError(
            f"{output}: cannot write maps as {output.suffix!r}; use {', '.join(MAP_OUTPUTS)}"
        )
    settings = parse_settings(args.set)
    for key in ("height", "width", "seed"):
        if key in settings:
            raise MapError(f"give {key} as --{key}, not --set {key}=...")
    try:
        loaded = generate(
            args.generator, height=args.height, width=args.width, seed=args.seed, **settings
        )
    except MapError as error:  # a bad value is named by the option that gave it
        if error.key in settings:
            option = f"--set {error.key}"
        elif error.key in ("height", "width", "seed"):
            option = f"--{error.key}"
        else:
            raise
        raise SettingError.of(error.origin, option, error.value, error.problem) from None
    grid = loaded.map
    blocked = 100.0 * (1 - grid.free_count / (grid.height * grid.width))
    start, goal = loaded.default_start, loaded.default_goal
    if not loaded.scenarios and suffix not in TEXT_OUTPUTS:
        raise MapError(
            f"{output}: the goal {goal} is unreachable from the start {start}, and a .scen line "
            "needs the optimal length; write .txt or .grid, whose comments keep the query"
        )
    written = [str(_write(output, suffix, loaded))]
    scen = scen_path(output)
    if loaded.scenarios:
        from antbench.maps.formats.movingai import write_scen

        write_scen(
            scen, loaded.scenarios[:1], map_file=output.name, width=grid.width, height=grid.height
        )
        written.append(str(scen))
    else:  # an older .scen of this file would give the rewritten map a query it does not have
        scen.unlink(missing_ok=True)
    optimum = loaded.scenarios[0].optimal_cost if loaded.scenarios else None
    shown = f"optimal cost {optimum:.4f}" if optimum is not None else "goal unreachable from start"
    print(
        f"wrote {' and '.join(written)}: {grid.height}x{grid.width}, {blocked:.1f}% blocked, "
        f"default start {start}, goal {goal}, {shown}"
    )
    return 0


def _write(output: Path, suffix: str, loaded: Any) -> Path:
    if suffix == ".map":
        from antbench.maps.formats.movingai import write_map

        return write_map(output, loaded.map)
    if suffix in (".png", ".pgm"):
        from antbench.maps.formats.image import write_image

        return write_image(output, loaded.map)
    from antbench.maps.formats.textgrid import write_text_grid

    return write_text_grid(
        output,
        loaded.map,
        start=loaded.default_start,
        goal=loaded.default_goal,
        description=loaded.source,
    )
