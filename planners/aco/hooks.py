"""The colony's extension hooks for published variants: per-problem tables a subclass supplies, and
the record the compiled loop reads them from.

A variant of `ColonyPlanner` that needs more than other defaults (a heuristic with an additive
turn term, orientation tiers, a q0 schedule, ...) overrides `ColonyPlanner.colony_tables(problem,
iterations)` and returns a `ColonyTables`: numpy arrays computed for one query. Every table is
optional; the default (no tables) is today's colony, bit for bit. The engine checks each table's
shape and values (`checked`), so a wrong table is an `InvalidParameterError` naming the planner and
the table, raised before the kernel runs. docs/plugins.md ("Adding an ACO variant") walks through
them; the three plugins under `plugins/` use them.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, fields
from typing import Any, NamedTuple

import numpy as np

from antbench.planners.bounded_cache import BoundedCache
from antbench.planners.errors import InvalidParameterError

# A variant's tables per (planner, map, query, iterations): the numpy build is paid once per map
# in a worker, as the heuristic's is (setup_cache).
_cache: BoundedCache[object] = BoundedCache(32, 128 * 2**20)


@dataclass(frozen=True)
class ColonyTables:
    """Per-problem tables of a colony variant, flat over (cell, move) like the pheromone: entry
    `cell * moves + k` for move k of `grid.motion.offsets`, cell = row * width + column.

    - `distance` (float64, cells * moves): the heuristic's base per move; with it the move weight
      is tau^alpha * (distance + turn_add[heading, k]) ^ -beta (an additive turn term, read per
      candidate), replacing the `heuristic` field's eta. Must be > 0 (with turn_add) where legal.
    - `turn_add` (float64, (moves + 1) x moves): added to `distance` for a move k after a move
      `heading` (row `moves` = the first move); zeros when only `distance` is given.
    - `turn_cost` (float64, (moves + 1) x moves, >= 0): the path's turn cost per vertex (what
      `turn_weight` and `deposit_turn_q` count), replacing 1 - h_paper(theta); row `moves` is 0.
    - `tau_init` (float64, cells * moves, > 0): the initial pheromone per edge, replacing tau0.
    - `tier` (uint8, cells * moves): an ant considers only its open moves of the lowest tier
      present at its cell (orientation filters); a dead end only when no move of any tier is open.
    - `q0` (float64, iterations, in [0, 1)): q0 per iteration, replacing the constant field.
    - `order` (int64, moves): a permutation of the moves, the order in which the greedy choice
      meets its candidates (it matters with `greedy_tolerance`).
    - `tau_min_ratio` (float > 1): replaces the field for `pheromone_bounds="ratio"`.
    """

    distance: np.ndarray | None = None
    turn_add: np.ndarray | None = None
    turn_cost: np.ndarray | None = None
    tau_init: np.ndarray | None = None
    tier: np.ndarray | None = None
    q0: np.ndarray | None = None
    order: np.ndarray | None = None
    tau_min_ratio: float | None = None


class Hooks(NamedTuple):
    """What the compiled loop reads of the hooks (`kernel.ColonyRun.hooks`); every one off in
    `plain(...)`, which is today's colony."""

    additive: bool  # eta = (distance + turn_add[heading, k]) ** -beta per candidate
    distance: np.ndarray  # float64 (cells * moves), or (1,) unused
    turn_add: np.ndarray  # float64 (moves + 1, moves)
    neg_beta: float  # -beta
    tiers: bool
    tier: np.ndarray  # uint8 (cells * moves), or (1,) unused
    q0_at: np.ndarray  # float64 (iterations), or (0,): the constant q0
    order: np.ndarray  # int64 (moves): the greedy choice's candidate order
    greedy_tolerance: float  # candidates within this (true weights) of the maximum tie; 0 exact
    uniform_below: float  # the roulette is uniform when the true summed weight is below this
    ratio_bounds: bool  # tau_max = 1 / (keep L_best), tau_min = tau_max / tau_min_ratio
    tau_min_ratio: float
    deposit_turn_q: float  # the deposit adds deposit_turn_q / (the path's turn cost)
    cell_deposit: bool  # a deposit on a path cell goes on every legal edge into it
    fewer_turns: bool  # equal costs (within 1e-9): the path with fewer heading changes is best
    scratch: np.ndarray  # float64 (3): [0] this iteration's q0, [1] the best path's turn count,
    # [2] 1 while tau_init still holds for untouched edges
    cand_ok: np.ndarray  # uint8 (moves): the walk's open candidates at its current cell
    tau_init: np.ndarray  # float64 (cells * moves) or (1,): a variant's initial pheromone


# The hook fields that come from declared parameters (`ColonySettings.hooks`), with their "off".
PARAMETER_HOOKS = {
    "greedy_tolerance": 0.0,
    "uniform_below": 0.0,
    "ratio_bounds": False,
    "tau_min_ratio": 100.0,
    "deposit_turn_q": 0.0,
    "cell_deposit": False,
    "fewer_turns": False,
}


def build(
    params: dict[str, Any], tables: ColonyTables | None, n_cells: int, n_moves: int, beta: float
) -> Hooks:
    """The kernel's record from the planner's hook parameters and its (checked) tables."""
    own = {**PARAMETER_HOOKS, **params}
    tables = tables or ColonyTables()
    additive = tables.distance is not None
    turn_add = tables.turn_add if tables.turn_add is not None else np.zeros((n_moves + 1, n_moves))
    ratio = own["tau_min_ratio"] if tables.tau_min_ratio is None else tables.tau_min_ratio
    return Hooks(
        additive=additive,
        distance=tables.distance if additive else np.ones(1),
        turn_add=np.ascontiguousarray(turn_add, dtype=np.float64),
        neg_beta=-float(beta),
        tiers=tables.tier is not None,
        tier=tables.tier if tables.tier is not None else np.zeros(1, dtype=np.uint8),
        q0_at=tables.q0 if tables.q0 is not None else np.zeros(0),
        order=tables.order if tables.order is not None else np.arange(n_moves, dtype=np.int64),
        greedy_tolerance=float(own["greedy_tolerance"]),
        uniform_below=float(own["uniform_below"]),
        ratio_bounds=bool(own["ratio_bounds"]),
        tau_min_ratio=float(ratio),
        deposit_turn_q=float(own["deposit_turn_q"]),
        cell_deposit=bool(own["cell_deposit"]),
        fewer_turns=bool(own["fewer_turns"]),
        scratch=np.array([0.0, np.inf, 1.0]),
        cand_ok=np.zeros(n_moves, dtype=np.uint8),
        tau_init=tables.tau_init if tables.tau_init is not None else np.ones(1),
    )


def checked(
    name: str, tables: Any, legal: np.ndarray, n_moves: int, iterations: int
) -> ColonyTables | None:
    """`tables` (what `colony_tables` returned) with each array in the kernel's dtype, contiguous
    and read-only; an `InvalidParameterError` naming the planner and the table otherwise."""
    if tables is None:
        return None

    def fail(field: str, rule: str) -> InvalidParameterError:
        where = f"colony_tables().{field}" if field else "colony_tables()"
        return InvalidParameterError(f"planner {name!r}: {where} {rule}")

    if not isinstance(tables, ColonyTables):
        raise fail("", f"must return a ColonyTables or None, not {type(tables).__name__}")
    edges = legal.size
    shapes = {
        "distance": ((edges,), np.float64),
        "turn_add": ((n_moves + 1, n_moves), np.float64),
        "turn_cost": ((n_moves + 1, n_moves), np.float64),
        "tau_init": ((edges,), np.float64),
        "tier": ((edges,), np.uint8),
        "q0": ((iterations,), np.float64),
        "order": ((n_moves,), np.int64),
    }
    out: dict[str, Any] = {}
    for f in fields(ColonyTables):
        value = getattr(tables, f.name)
        if value is None or f.name not in shapes:
            out[f.name] = value
            continue
        shape, dtype = shapes[f.name]
        array = np.asarray(value)
        if array.shape != shape:
            raise fail(f.name, f"has shape {array.shape}, must be {shape}")
        if dtype == np.float64 and not np.isfinite(array).all():
            raise fail(f.name, "must be finite (it holds nan or inf)")
        array = np.ascontiguousarray(array, dtype=dtype)
        array.setflags(write=False)
        out[f.name] = array
    on = legal.astype(bool)
    if out["turn_add"] is not None and out["distance"] is None:
        raise fail("turn_add", "needs `distance` (it is added to it)")
    if out["distance"] is not None:
        add = out["turn_add"] if out["turn_add"] is not None else np.zeros((n_moves + 1, n_moves))
        least = out["distance"].reshape(-1, n_moves) + add.min(axis=0)
        if (least.reshape(-1)[on] <= 0).any():
            raise fail("distance", "plus turn_add must be > 0 on every legal move")
    for field_name, rule in (("turn_cost", lambda a: (a >= 0).all()),
                             ("tau_init", lambda a: (a[on] > 0).all()),
                             ("q0", lambda a: ((a >= 0) & (a < 1)).all())):  # fmt: skip
        if out[field_name] is not None and not rule(out[field_name]):
            what = {"turn_cost": ">= 0", "tau_init": "> 0 on legal moves", "q0": "in [0, 1)"}
            raise fail(field_name, f"must be {what[field_name]}")
    if out["order"] is not None and sorted(out["order"].tolist()) != list(range(n_moves)):
        raise fail("order", f"must be a permutation of the {n_moves} moves")
    ratio = out["tau_min_ratio"]
    if ratio is not None and not (isinstance(ratio, int | float) and ratio > 1):
        raise fail("tau_min_ratio", f"= {ratio!r}: must be a number > 1")
    return ColonyTables(**out)


TablesFn = Callable[[Any, int], ColonyTables | None]


def _nbytes(tables: object) -> int:
    if not isinstance(tables, ColonyTables):
        return 0
    arrays = [getattr(tables, f.name) for f in fields(ColonyTables)]
    return sum(a.nbytes for a in arrays if isinstance(a, np.ndarray))


def cached_tables(planner: Any, problem: Any, iterations: int) -> ColonyTables | None:
    """`planner.colony_tables(problem, iterations)`, kept per planner (its fields), map, query and
    iteration count. The planner is a frozen dataclass of plain values, so it is its own key."""
    key = (type(planner), planner, problem.map.key, tuple(problem.start), tuple(problem.goal))
    key += (int(iterations),)
    found, _cached = _cache.get_or_build(
        key, lambda: planner.colony_tables(problem, iterations), _nbytes
    )
    return found  # type: ignore[return-value]
