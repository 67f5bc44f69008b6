"""Plain 0/1 occupancy grids as ACO papers print them: `0` free, `1` blocked, row 0 first.

Cells are separated by spaces, tabs or commas, or not at all (`0110`); every row must have the
width of the first. Blank lines may come before and after the grid, not inside it. Lines starting
with `#` are comments; three of them carry metadata that `antbench.maps.loading` uses:
`# start: R, C`, `# goal: R, C` ((row, col) cells) and `# description: free text`. A UTF-8
byte-order mark at the start of the file is ignored.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from antbench.maps.errors import MapFormatError
from antbench.maps.grid import Cell, GridMap

_SEPARATORS = re.compile(r"[\s,]+")
_METADATA = re.compile(r"#\s*(start|goal|description)\s*:\s*(.*)$", re.IGNORECASE)
_CELL = re.compile(r"\(?\s*([0-9]+)\s*[,\s]\s*([0-9]+)\s*\)?$")


@dataclass(frozen=True)
class TextGrid:
    """What a text grid file holds: the blocked cells and the optional metadata comments."""

    blocked: np.ndarray
    start: Cell | None = None
    goal: Cell | None = None
    description: str = ""


def _cell(path: Path, number: int, key: str, text: str) -> Cell:
    match = _CELL.match(text.strip())
    if not match:
        raise MapFormatError(path, number, f"'# {key}:' expects a cell 'ROW, COL', got {text!r}")
    return int(match.group(1)), int(match.group(2))


def _row(path: Path, number: int, line: str) -> list[bool]:
    stripped = line.strip().strip(",")
    tokens = _SEPARATORS.split(stripped) if _SEPARATORS.search(stripped) else list(stripped)
    for position, token in enumerate(tokens, start=1):
        if token not in ("0", "1"):
            raise MapFormatError(
                path, number, f"cell {position} is {token!r}; expected 0 (free) or 1 (blocked)"
            )
    return [token == "1" for token in tokens]


def read_text_grid(path: str | os.PathLike[str]) -> TextGrid:
    """Read a 0/1 text grid and its metadata comments."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig", errors="replace")  # a BOM is no cell
    except FileNotFoundError:
        raise MapFormatError(path, None, "no such file") from None
    except IsADirectoryError:
        raise MapFormatError(path, None, "is a directory, not a file") from None
    cells: dict[str, tuple[Cell, int]] = {}  # "start"/"goal" -> (cell, line number)
    description = ""
    rows: list[list[bool]] = []
    blank_after_rows: int | None = None
    for number, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if stripped.startswith("#"):
            match = _METADATA.match(stripped)
            if match:
                key, value = match.group(1).lower(), match.group(2).strip()
                if key == "description":
                    description = value
                else:
                    cells[key] = (_cell(path, number, key, value), number)
            continue
        if not stripped:
            if rows and blank_after_rows is None:
                blank_after_rows = number
            continue
        if blank_after_rows is not None:
            raise MapFormatError(
                path, blank_after_rows, "blank line inside the grid (rows continue after it)"
            )
        row = _row(path, number, line)
        if rows and len(row) != len(rows[0]):
            raise MapFormatError(
                path, number, f"row has {len(row)} cells, expected width {len(rows[0])}"
            )
        rows.append(row)
    if not rows:
        raise MapFormatError(path, None, "no grid rows found (expected lines of 0 and 1)")
    blocked = np.array(rows, dtype=bool)
    height, width = blocked.shape
    for key, ((row, col), number) in cells.items():
        if not (0 <= row < height and 0 <= col < width):
            raise MapFormatError(
                path, number, f"{key} {(row, col)} is outside the {height}x{width} grid"
            )
    start, goal = (cells[key][0] if key in cells else None for key in ("start", "goal"))
    return TextGrid(blocked, start=start, goal=goal, description=description)


def write_text_grid(
    path: str | os.PathLike[str],
    grid: GridMap | np.ndarray,
    *,
    start: Cell | None = None,
    goal: Cell | None = None,
    description: str = "",
    spaced: bool = True,
) -> Path:
    """Write a 0/1 grid (space separated unless `spaced=False`) with metadata comments first."""
    path = Path(path)
    blocked = grid.blocked if isinstance(grid, GridMap) else np.asarray(grid, dtype=bool)
    lines = []
    if description:
        lines.append(f"# description: {' '.join(description.split())}")
    for key, cell in (("start", start), ("goal", goal)):
        if cell is not None:
            lines.append(f"# {key}: {cell[0]}, {cell[1]}")
    sep = " " if spaced else ""
    lines += [sep.join("1" if b else "0" for b in row) for row in blocked]
    path.write_text("\n".join(lines) + "\n")
    return path
