"""The occupancy grid and its motion model: the one place that says which moves exist and cost what.

Coordinates are (row, col) with (0, 0) the top-left cell. Cell (r, c) is the closed unit square
[r - 0.5, r + 0.5] x [c - 0.5, c + 0.5], so its centre is the integer point (r, c). MovingAI's
(x, y) is (col, row).
"""

from __future__ import annotations

import hashlib
import itertools
import math
from dataclasses import dataclass
from functools import cached_property
from typing import Literal

import numpy as np

from antbench.maps.checks import Checker
from antbench.maps.errors import MapError

SQRT2 = math.sqrt(2.0)

Cell = tuple[int, int]

_ORTHOGONAL = ((-1, 0), (0, 1), (1, 0), (0, -1))
_DIAGONAL = ((-1, 1), (1, 1), (1, -1), (-1, -1))


@dataclass(frozen=True)
class MotionModel:
    """Which grid moves exist: 4- or 8-connected, and whether a diagonal may cut a blocked corner.

    Without corner cutting (the default, as in the MovingAI benchmarks) a diagonal move needs both
    side cells free. With it (as in the MATLAB code of many ACO papers) only the target must be
    free.
    """

    connectivity: Literal[4, 8] = 8
    corner_cutting: bool = False

    def __post_init__(self) -> None:
        check = Checker("motion", MapError)
        check.choice("connectivity", self.connectivity, (4, 8))
        check.flag("corner_cutting", self.corner_cutting)

    @property
    def offsets(self) -> tuple[tuple[int, int], ...]:
        """Move offsets (drow, dcol): orthogonal first, then diagonal (clockwise from north)."""
        return _ORTHOGONAL + (_DIAGONAL if self.connectivity == 8 else ())

    def describe(self) -> str:
        cut = "corner cutting" if self.corner_cutting else "no corner cutting"
        return f"{self.connectivity}-connected, {cut}" if self.connectivity == 8 else "4-connected"


def sealed(array: np.ndarray) -> np.ndarray:
    """A read-only copy that cannot be made writable again (`setflags(write=True)` raises).

    The copy is a view of an immutable `bytes` buffer that no caller owns, so a planner handed a
    map cannot switch its cells back to writable and edit them in place.
    """
    contiguous = np.ascontiguousarray(array)
    return np.frombuffer(contiguous.tobytes(), dtype=contiguous.dtype).reshape(contiguous.shape)


def step_cost(dr: int, dc: int) -> float:
    """Cost of one grid move: 1 for orthogonal, sqrt(2) for diagonal."""
    return SQRT2 if dr != 0 and dc != 0 else 1.0


class GridMap:
    """A read-only blocked-cell array, a name and a motion model.

    The array is `sealed`: it cannot be made writable, so no holder of a GridMap can change its
    cells in place.

    Neighbour enumeration, edge lists and path cost live here once; planners and the harness use
    them rather than re-deriving the motion rules.
    """

    __slots__ = ("__dict__", "_blocked", "motion", "name")

    def __init__(
        self, blocked: np.ndarray, name: str = "map", motion: MotionModel | None = None
    ) -> None:
        array = np.asarray(blocked, dtype=bool)
        if array.ndim != 2 or array.shape[0] == 0 or array.shape[1] == 0:
            raise MapError(
                f"map {name!r}: blocked array must be 2-D and non-empty, got {array.shape}"
            )
        self._blocked = sealed(array)
        self.name = name
        self.motion = motion if motion is not None else MotionModel()

    # -- basic facts -------------------------------------------------------------------------
    @property
    def blocked(self) -> np.ndarray:
        """Boolean array (rows, cols), True where blocked. Read-only for good (`sealed`)."""
        return self._blocked

    @property
    def shape(self) -> tuple[int, int]:
        return self._blocked.shape  # type: ignore[return-value]

    @property
    def height(self) -> int:
        return self._blocked.shape[0]

    @property
    def width(self) -> int:
        return self._blocked.shape[1]

    @property
    def free_count(self) -> int:
        return int(self._blocked.size - np.count_nonzero(self._blocked))

    @cached_property
    def key(self) -> str:
        """Content hash of cells and motion model, for caches keyed by map (graphs, optima)."""
        digest = hashlib.sha1(self._blocked.tobytes())
        digest.update(
            f"{self.shape}|{self.motion.connectivity}|{self.motion.corner_cutting}".encode()
        )
        return digest.hexdigest()

    def with_motion(self, motion: MotionModel) -> GridMap:
        """The same cells under another motion model."""
        return GridMap(self._blocked, name=self.name, motion=motion)

    def in_bounds(self, cell: Cell) -> bool:
        r, c = cell
        return 0 <= r < self.height and 0 <= c < self.width

    def is_free(self, cell: Cell) -> bool:
        """True when the cell is inside the map and not blocked."""
        return self.in_bounds(cell) and not self._blocked[cell[0], cell[1]]

    # -- moves -----------------------------------------------------------------------------------
    def move_allowed(self, cell: Cell, dr: int, dc: int) -> bool:
        """Whether the single move from `cell` by (dr, dc) is legal under the motion model."""
        if (dr, dc) not in self.motion.offsets:
            return False
        r, c = cell
        if not (self.is_free(cell) and self.is_free((r + dr, c + dc))):
            return False
        if dr != 0 and dc != 0 and not self.motion.corner_cutting:
            return not (self._blocked[r + dr, c] or self._blocked[r, c + dc])
        return True

    def neighbours(self, cell: Cell) -> list[tuple[Cell, float]]:
        """Legal successor cells of a free cell with their step costs, in `motion.offsets` order."""
        r, c = cell
        return [
            ((r + dr, c + dc), step_cost(dr, dc))
            for dr, dc in self.motion.offsets
            if self.move_allowed(cell, dr, dc)
        ]

    @cached_property
    def move_mask(self) -> np.ndarray:
        """mask[k, r, c] is True when move k of `motion.offsets` is legal from (r, c). Read-only.

        Computed with whole-array operations; the basis of every vectorised graph build.
        """
        free = ~self._blocked
        padded = np.pad(free, 1, constant_values=False)
        h, w = self.shape

        def shifted(dr: int, dc: int) -> np.ndarray:
            return padded[1 + dr : 1 + dr + h, 1 + dc : 1 + dc + w]

        masks = []
        for dr, dc in self.motion.offsets:
            ok = free & shifted(dr, dc)
            if dr != 0 and dc != 0 and not self.motion.corner_cutting:
                ok &= shifted(dr, 0) & shifted(0, dc)
            masks.append(ok)
        return sealed(np.stack(masks))

    def edges(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """All directed legal moves as (source index, target index, cost) arrays.

        A cell's index is r * width + c. Every move appears in both directions.
        """
        h, w = self.shape
        sources, targets, costs = [], [], []
        index = np.arange(h * w).reshape(h, w)
        for k, (dr, dc) in enumerate(self.motion.offsets):
            rows, cols = np.nonzero(self.move_mask[k])
            src = index[rows, cols]
            sources.append(src)
            targets.append(src + dr * w + dc)
            costs.append(np.full(src.shape, step_cost(dr, dc)))
        return np.concatenate(sources), np.concatenate(targets), np.concatenate(costs)

    # -- paths -----------------------------------------------------------------------------------
    def path_cost(self, cells: np.ndarray | list[Cell]) -> float:
        """Cost of a cell path of consecutive legal moves; raises MapError otherwise."""
        arr = np.asarray(cells, dtype=np.int64).reshape(-1, 2)
        total = 0.0
        for (r0, c0), (r1, c1) in itertools.pairwise(arr):
            dr, dc = int(r1 - r0), int(c1 - c0)
            if not self.move_allowed((int(r0), int(c0)), dr, dc):
                raise MapError(
                    f"map {self.name!r}: ({r0}, {c0}) -> ({r1}, {c1}) is not a legal move "
                    f"({self.motion.describe()})"
                )
            total += step_cost(dr, dc)
        return total

    # -- identity ----------------------------------------------------------------------------------
    def __eq__(self, other: object) -> bool:
        if not isinstance(other, GridMap):
            return NotImplemented
        return self.key == other.key

    def __hash__(self) -> int:
        return hash(self.key)

    def __getstate__(self) -> dict:
        return {"blocked": self._blocked, "name": self.name, "motion": self.motion}

    def __setstate__(self, state: dict) -> None:
        self.__init__(state["blocked"], name=state["name"], motion=state["motion"])  # type: ignore[misc]

    def __repr__(self) -> str:
        return f"GridMap({self.name!r}, {self.height}x{self.width}, {self.motion.describe()})"
