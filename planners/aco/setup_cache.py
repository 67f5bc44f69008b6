"""The colony's per-map setup, built once per map and reused by every solve in a worker.

Every solve used to rebuild whole-map arrays that depend only on the map (the legal-move table) or
on the map, the goal and the heuristic's parameters (eta^beta), plus two small turning tables that
depend only on the motion model and the operator: 73-76 ms of each solve on maze512-1-0
(docs/aco.md, "Per-map setup"). They are
kept here in one LRU bounded by count and bytes (`antbench.planners.bounded_cache`), keyed by the
map's content hash `GridMap.key` (the harness hands each trial a fresh copy of the map, so object
identity would never hit). Every array is read-only: the kernel only reads them, and a write by
anyone raises instead of corrupting the next solve.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from antbench.maps.grid import step_cost
from antbench.planners.aco import layout, tables
from antbench.planners.bounded_cache import BoundedCache, CacheInfo

if TYPE_CHECKING:
    from antbench.maps.grid import GridMap

SETUP_CACHE_SIZE = 32  # entries: a map's move table and one heuristic per (goal, kind, beta)
# a 512x512 8-connected map: 2 MB of moves, 16 MB per heuristic (and 2 MB of its per-cell factor
# for a bounded colony's floor)
SETUP_CACHE_BYTES = 256 * 2**20


@dataclass(frozen=True)
class MoveTables:
    """What the kernel needs of a map's moves, flat over (cell, move) like the pheromone."""

    legal: np.ndarray  # uint8 (cells * moves): move k legal from cell c (cache-line aligned)
    move_bits: np.ndarray  # uint8 (cells): bit k set when move k is legal (what the walk reads)
    move_delta: np.ndarray  # int64 (moves,): flat index offset of move k
    step_len: np.ndarray  # float64 (moves,): length of move k
    reverse_move: np.ndarray  # int64 (moves,): the move that undoes move k
    move_rc: np.ndarray  # int64 (moves, 2): the (row, column) step of move k
    incoming: np.ndarray  # uint8 (cells): legal moves into each cell (the pheromone field's)
    free_cells: int  # cells with a legal move (ACS's n)

    @property
    def nbytes(self) -> int:
        arrays = (self.legal, self.move_delta, self.step_len, self.reverse_move, self.move_rc)
        return sum(a.nbytes for a in arrays) + self.incoming.nbytes + self.move_bits.nbytes


_cache: BoundedCache[object] = BoundedCache(SETUP_CACHE_SIZE, SETUP_CACHE_BYTES)


def _read_only(array: np.ndarray) -> np.ndarray:
    array.setflags(write=False)
    return array


def _nbytes(value: object) -> int:
    return int(getattr(value, "nbytes", 0))


def move_tables(grid: GridMap) -> MoveTables:
    """The legal-move table and the moves' offsets, lengths and reverses of this map (cached)."""

    def build() -> MoveTables:
        width = grid.width
        offsets = grid.motion.offsets
        mask = grid.move_mask  # (moves, height, width)
        legal = layout.aligned_copy(np.moveaxis(mask, 0, -1).astype(np.uint8))
        return MoveTables(
            legal=_read_only(legal),
            move_bits=_read_only(layout.move_bits(legal, len(offsets))),
            move_delta=_read_only(np.array([dr * width + dc for dr, dc in offsets], np.int64)),
            step_len=_read_only(np.array([step_cost(dr, dc) for dr, dc in offsets], np.float64)),
            reverse_move=_read_only(
                np.array([offsets.index((-dr, -dc)) for dr, dc in offsets], np.int64)
            ),
            move_rc=_read_only(np.array(offsets, np.int64).reshape(len(offsets), 2)),
            incoming=_read_only(_incoming_counts(mask, offsets)),
            free_cells=int(mask.any(axis=0).sum()),
        )

    found, _cached = _cache.get_or_build(("moves", grid.key), build, _nbytes)
    return found  # type: ignore[return-value]


def _incoming_counts(mask: np.ndarray, offsets: tuple[tuple[int, int], ...]) -> np.ndarray:
    """Per cell, the legal moves that end in it (flat uint8): with the untouched pheromone value
    it gives the field of every cell no initialised edge leads into (`kernel.incoming_field`)."""
    _moves, h, w = mask.shape
    padded = np.zeros((h + 2, w + 2), dtype=np.uint8)
    for k, (dr, dc) in enumerate(offsets):
        padded[1 + dr : 1 + dr + h, 1 + dc : 1 + dc + w] += mask[k]
    return padded[1:-1, 1:-1].reshape(-1).copy()


def _heuristic_key(
    table: str, grid: GridMap, goal: tuple[int, int], kind: str, beta: float, goal_distance: float
) -> tuple:
    """A heuristic table's cache key: the "step" kind does not depend on the goal, nor on
    `goal_distance`, so all goals share its entry."""
    key = (table, grid.key, None if kind == "step" else tuple(goal), kind, float(beta))
    return key + ((float(goal_distance),) if kind == "goal" else ())


def heuristic_weight(
    grid: GridMap, goal: tuple[int, int], kind: str, beta: float, goal_distance: float = 0.5
) -> np.ndarray:
    """`tables.heuristic_weight(grid, goal, kind, beta, goal_distance)`, read-only and cached.
    The "step" kind does not depend on the goal, so all goals share one entry."""
    key = _heuristic_key("eta", grid, goal, kind, beta, goal_distance)

    def build() -> np.ndarray:
        eta = tables.heuristic_weight(grid, goal, kind, float(beta), goal_distance)
        return _read_only(layout.aligned_copy(eta))  # a cell's 8 weights on one cache line

    eta, _cached = _cache.get_or_build(key, build, _nbytes)
    return eta  # type: ignore[return-value]


def heuristic_factors(
    grid: GridMap, goal: tuple[int, int], kind: str, beta: float, goal_distance: float = 0.5
) -> tuple[np.ndarray, np.ndarray]:
    """`tables.heuristic_factors(...)`, read-only and cached: eta^beta per target cell and per
    move, what MAX-MIN's floor reads (2 MB at 512x512 beside the 16 MB per-edge table)."""
    key = _heuristic_key("eta-factors", grid, goal, kind, beta, goal_distance)

    def build() -> tuple[np.ndarray, np.ndarray]:
        per_cell, per_move = tables.heuristic_factors(grid, goal, kind, float(beta), goal_distance)
        return _read_only(layout.aligned_copy(per_cell)), _read_only(per_move)

    found, _cached = _cache.get_or_build(key, build, lambda pair: sum(a.nbytes for a in pair))
    return found  # type: ignore[return-value]


def heuristic_positive(
    grid: GridMap, goal: tuple[int, int], kind: str, beta: float, goal_distance: float = 0.5
) -> bool:
    """Whether eta^beta is above 0 on every legal move (it underflows to 0 only for a huge beta):
    then MAX-MIN's final floor holds on every untouched legal edge (`kernel.incoming_field`).
    Of the same table the solve reads (its `goal_distance` too, not a second table's)."""
    key = _heuristic_key("eta>0", grid, goal, kind, beta, goal_distance)

    def build() -> bool:
        eta = heuristic_weight(grid, goal, kind, beta, goal_distance)
        return bool((eta[move_tables(grid).legal != 0] > 0.0).all())

    found, _cached = _cache.get_or_build(key, build, lambda _flag: 0)
    return bool(found)


def turn_tables(
    offsets: tuple[tuple[int, int], ...],
    operator: tuple[float, ...] | None,
    beta: float,
    cost_operator: tuple[float, ...],
) -> tuple[np.ndarray, np.ndarray]:
    """(h(theta)^beta, or ones without a turning operator; the turn cost 1 - h(theta) of
    `cost_operator`, 0 before the first move), read-only and cached per motion and operator."""

    def build() -> tuple[np.ndarray, np.ndarray]:
        n_moves = len(offsets)
        if operator is None:
            turn_beta = np.ones((n_moves + 1, n_moves))
        else:
            turn_beta = tables.operator_table(offsets, operator) ** beta
        turn_cost = 1.0 - tables.operator_table(offsets, cost_operator)
        turn_cost[n_moves, :] = 0.0
        return _read_only(turn_beta), _read_only(turn_cost)

    key = ("turn", offsets, None if operator is None else tuple(operator), float(beta))
    key += (tuple(cost_operator),)
    found, _cached = _cache.get_or_build(key, build, lambda pair: pair[0].nbytes + pair[1].nbytes)
    return found  # type: ignore[return-value]


def clear() -> None:
    """Forget every cached table (tests, the speed suite)."""
    _cache.clear()


def info() -> CacheInfo:
    return _cache.info()
