"""MovingAI `.map` and `.scen` files (Sturtevant 2012), read strictly and written canonically.

`.map`: the header lines `type octile`, `height H`, `width W` (either order), `map`, then exactly H
rows of exactly W terrain letters. `.` `G` `S` are passable; `@` `O` `T` `W` are blocked. Trailing
spaces and `\\r` are ignored; anything else that is not a letter of the table is an error, as is a
row of the wrong width or a wrong number of rows.

`.scen`: `version 1` (or `1.0`), then one problem per line, tab separated (or, when a line has no
tab, space separated): bucket, map file, map width, map height, start x, start y, goal x, goal y,
optimal length. x is the column and y the row.

Numbers follow one rule in both (`INTEGER`, `DECIMAL`): ASCII digits, and for the optimal length
an optional decimal point and exponent; `+2`, `-0`, `1_0` and `2.8_28` are refused alike, with the
line and column named. A UTF-8 byte-order mark at the start of a file is ignored.
"""

from __future__ import annotations

import codecs
import math
import os
import re
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from antbench.maps.errors import MapFormatError
from antbench.maps.grid import GridMap, MotionModel
from antbench.maps.scenario import Scenario

PASSABLE = ".GS"
BLOCKED = "@OTW"

_FREE, _WALL, _UNKNOWN = 0, 1, 2
_LETTERS = np.full(256, _UNKNOWN, dtype=np.uint8)
_LETTERS[[ord(ch) for ch in PASSABLE]] = _FREE
_LETTERS[[ord(ch) for ch in BLOCKED]] = _WALL


# The one number rule of `.map` headers and `.scen` columns: whole numbers in ASCII digits, and an
# optimal length in digits with an optional decimal point and exponent. No sign, no `_` digit
# separators, no other scripts' digits (Python's int() and float() accept all three).
INTEGER = re.compile(r"[0-9]+")
DECIMAL = re.compile(r"(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")


def _lines(path: Path) -> list[bytes]:
    """The file's lines, trailing blanks cut; a UTF-8 byte-order mark at its start is dropped."""
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise MapFormatError(path, None, "no such file") from None
    except IsADirectoryError:
        raise MapFormatError(path, None, "is a directory, not a file") from None
    data = data.removeprefix(codecs.BOM_UTF8)
    return [line.rstrip(b" \t\r") for line in data.split(b"\n")]


def _text(line: bytes) -> str:
    return line.decode("ascii", errors="replace")


def _header_number(path: Path, number: int, line: bytes, key: str) -> int:
    words = _text(line).split()
    if (
        len(words) != 2
        or words[0].lower() != key
        or not INTEGER.fullmatch(words[1])
        or int(words[1]) < 1
    ):
        raise MapFormatError(path, number, f"expected '{key} N' with N >= 1, got {_text(line)!r}")
    return int(words[1])


def read_map(path: str | os.PathLike[str], *, motion: MotionModel | None = None) -> GridMap:
    """Read a MovingAI `.map` file into a GridMap named after the file's stem."""
    path = Path(path)
    lines = _lines(path)
    header = [*lines[:4], *([b""] * (4 - len(lines[:4])))]
    if _text(header[0]).split() != ["type", "octile"]:
        raise MapFormatError(path, 1, f"expected 'type octile', got {_text(header[0])!r}")
    sizes: dict[str, int] = {}
    for number, line in ((2, header[1]), (3, header[2])):
        key = _text(line).split()[0].lower() if line.split() else ""
        if key not in ("height", "width") or key in sizes:
            missing = "height" if "height" not in sizes else "width"
            raise MapFormatError(path, number, f"expected '{missing} N', got {_text(line)!r}")
        sizes[key] = _header_number(path, number, line, key)
    if _text(header[3]).strip().lower() != "map":
        raise MapFormatError(path, 4, f"expected 'map', got {_text(header[3])!r}")
    height, width = sizes["height"], sizes["width"]
    while len(lines) > 4 and not lines[-1]:
        lines.pop()  # blank lines at the end of the file are not rows
    rows = lines[4 : 4 + height]
    for i, row in enumerate(rows):
        if len(row) != width:
            raise MapFormatError(
                path, 5 + i, f"map row {i} has {len(row)} cells, expected width {width}"
            )
    if len(rows) < height:
        raise MapFormatError(
            path, 5 + len(rows), f"too few rows: expected {height} map rows, found {len(rows)}"
        )
    for i, extra in enumerate(lines[4 + height :]):
        if extra:
            raise MapFormatError(
                path, 5 + height + i, f"too many rows: the header says height {height}"
            )

    codes = _LETTERS[np.frombuffer(b"".join(rows), dtype=np.uint8)].reshape(height, width)
    unknown = np.argwhere(codes == _UNKNOWN)
    if len(unknown):
        r, c = (int(v) for v in unknown[0])
        letter = chr(rows[r][c])
        raise MapFormatError(
            path,
            5 + r,
            f"unknown terrain letter {letter!r} at column {c + 1}; expected one of "
            f"{PASSABLE} (passable) or {BLOCKED} (blocked)",
        )
    return GridMap(codes == _WALL, name=path.stem, motion=motion)


def write_map(path: str | os.PathLike[str], grid: GridMap) -> Path:
    """Write `grid` as a MovingAI `.map` (`.` free, `@` blocked); returns the path."""
    path = Path(path)
    letters = np.where(grid.blocked, ord("@"), ord(".")).astype(np.uint8)
    body = b"\n".join(row.tobytes() for row in letters)
    header = f"type octile\nheight {grid.height}\nwidth {grid.width}\nmap\n".encode()
    path.write_bytes(header + body + b"\n")
    return path


def _scen_line_fields(path: Path, number: int, line: str) -> list[str]:
    fields = [f.strip() for f in line.split("\t")] if "\t" in line else line.split()
    if len(fields) != 9:
        raise MapFormatError(
            path,
            number,
            f"expected 9 columns (bucket, map, width, height, start x, start y, goal x, goal y, "
            f"optimal length), found {len(fields)}",
        )
    return fields


_INT_COLUMNS = {
    0: "bucket",
    2: "map width",
    3: "map height",
    4: "start x",
    5: "start y",
    6: "goal x",
    7: "goal y",
}


def _check_scen_line(path: Path, number: int, fields: list[str], grid: GridMap | None) -> None:
    """Raise the error for one line; the slow path that names what is wrong."""
    values = {}
    for column, name in _INT_COLUMNS.items():
        text = fields[column]
        if not INTEGER.fullmatch(text):
            raise MapFormatError(
                path, number, f"column {column + 1} ({name}) must be an integer >= 0, got {text!r}"
            )
        values[column] = int(text)
    optimum = float(fields[8]) if DECIMAL.fullmatch(fields[8]) else math.nan
    if not (math.isfinite(optimum) and optimum >= 0):
        raise MapFormatError(
            path, number, f"column 9 (optimal length) must be a number >= 0, got {fields[8]!r}"
        )
    width, height = values[2], values[3]
    for which, x, y in (("start", values[4], values[5]), ("goal", values[6], values[7])):
        if x >= width or y >= height:
            raise MapFormatError(
                path, number, f"{which} (x={x}, y={y}) is outside the {width}x{height} map"
            )
    if grid is None:
        return
    if (height, width) != grid.shape:
        raise MapFormatError(
            path,
            number,
            f"map size {width}x{height} (width x height) does not match map {grid.name!r} "
            f"({grid.width}x{grid.height})",
        )
    for which, x, y in (("start", values[4], values[5]), ("goal", values[6], values[7])):
        if grid.blocked[y, x]:
            raise MapFormatError(
                path, number, f"{which} (x={x}, y={y}) is a blocked cell of map {grid.name!r}"
            )


def _fast_scenarios(lines: list[str], grid: GridMap | None) -> tuple[Scenario, ...] | None:
    """All problems at once, checked column by column; None when any line or value is not right.

    The caller then reads the file line by line to name the first bad line.
    """
    rows = [words for words in (line.split() for line in lines[1:]) if words]
    if any(len(words) != 9 for words in rows):
        return None
    # every number by the one rule, in two matches over the whole file
    whole = " ".join(w[i] for w in rows for i in (0, 2, 3, 4, 5, 6, 7))
    lengths = " ".join(w[8] for w in rows)
    if rows and not (
        re.fullmatch(rf"{INTEGER.pattern}(?: {INTEGER.pattern})*", whole)
        and re.fullmatch(rf"{DECIMAL.pattern}(?: {DECIMAL.pattern})*", lengths)
    ):
        return None
    try:
        values = np.array(
            [
                [int(w[0]), int(w[2]), int(w[3]), int(w[4]), int(w[5]), int(w[6]), int(w[7])]
                for w in rows
            ],
            dtype=np.int64,
        ).reshape(-1, 7)
        optimum = np.array([float(w[8]) for w in rows], dtype=np.float64)
    except (ValueError, OverflowError):
        return None
    bucket, width, height, sx, sy, gx, gy = values.T
    ok = bool((values >= 0).all() and np.isfinite(optimum).all() and (optimum >= 0).all())
    ok = ok and bool(((sx < width) & (gx < width) & (sy < height) & (gy < height)).all())
    if ok and grid is not None and len(rows):
        ok = bool((width == grid.width).all() and (height == grid.height).all())
        ok = ok and not grid.blocked[sy, sx].any() and not grid.blocked[gy, gx].any()
    if not ok:
        return None
    columns = (bucket, sy, sx, gy, gx, optimum)
    table = zip(*(column.tolist() for column in columns), strict=True)
    return tuple(
        Scenario(i, b, (r0, c0), (r1, c1), cost)
        for i, (b, r0, c0, r1, c1, cost) in enumerate(table)
    )


def read_scen(path: str | os.PathLike[str], *, grid: GridMap | None = None) -> tuple[Scenario, ...]:
    """Read a `.scen` file. With `grid`, also check its size and that every end is a free cell.

    The whole file is checked column by column first; only when that finds a problem is it read
    again line by line to name the first bad line.
    """
    path = Path(path)
    lines = [_text(line) for line in _lines(path)]
    version = lines[0].split() if lines else []
    if version not in (["version", "1"], ["version", "1.0"]):
        got = lines[0] if lines else ""
        raise MapFormatError(path, 1, f"expected 'version 1' or 'version 1.0', got {got!r}")
    found = _fast_scenarios(lines, grid)
    if found is not None:
        return found
    numbers = [n for n, line in enumerate(lines[1:], start=2) if line.strip()]
    fields = [_scen_line_fields(path, n, lines[n - 1]) for n in numbers]
    for number, row in zip(numbers, fields, strict=True):
        _check_scen_line(path, number, row, grid)
    return tuple(
        Scenario(i, int(f[0]), (int(f[5]), int(f[4])), (int(f[7]), int(f[6])), float(f[8]))
        for i, f in enumerate(fields)
    )


def write_scen(
    path: str | os.PathLike[str],
    scenarios: Iterable[Scenario],
    *,
    map_file: str,
    width: int,
    height: int,
) -> Path:
    """Write `version 1` and one tab-separated line per scenario; each needs a known optimum."""
    path = Path(path)
    out = ["version 1"]
    for s in scenarios:
        if s.optimal_cost is None:
            raise MapFormatError(path, None, f"scenario {s.index} has no optimal cost to write")
        (sr, sc), (gr, gc) = s.start, s.goal
        fields = (s.bucket, map_file, width, height, sc, sr, gc, gr, f"{s.optimal_cost:.8f}")
        out.append("\t".join(str(f) for f in fields))
    path.write_text("\n".join(out) + "\n")
    return path
