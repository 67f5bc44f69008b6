"""The arrays a colony run works in, kept per worker process and reused by its next run.

A run's edge-sized arrays (pheromone, weights, deposits, the touched list) and its per-cell tabu
stamps cost, allocated and filled afresh, about 25 ms per solve on a 512x512 map before the
first ant moves (docs/aco.md, "Per-solve setup"). The kernel needs none of them cleared: a cell's
edges are set up the first time a run reaches it (`kernel._init_cell`), the tabu stamps of an
earlier run are below every walk number of the next (`kernel.Scratch`), and the deposits are
zero after every run. So one set per map shape is kept here and handed to one run at a time: a
run takes it (`take`) and gives it back (`give_back`) only when it finished, so two runs never
share one (a second concurrent run gets a fresh set) and a run that raised leaves none behind.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass

import numpy as np

from antbench.planners.aco.kernel import FOREVER, Scratch
from antbench.planners.aco.layout import STAMP_DTYPE, aligned_empty, aligned_zeros
from antbench.planners.errors import PlannerError

KEPT_SHAPES = 2  # map shapes (cells, moves) whose arrays a worker keeps between runs


@dataclass
class Arena:
    """One map shape's reusable arrays; `tau` is the kernel's tau_stored."""

    tau: np.ndarray
    scratch: Scratch

    @property
    def nbytes(self) -> int:
        return self.tau.nbytes + sum(a.nbytes for a in self.scratch)


_kept: dict[tuple[int, int], Arena] = {}
_lock = threading.Lock()


def _fresh(n_cells: int, n_moves: int) -> Arena:
    edges = n_cells * n_moves
    scratch = Scratch(
        closed=np.zeros(n_cells, dtype=STAMP_DTYPE),
        weight=aligned_empty(edges, np.float64),  # a cell's records on one cache line each
        delta=aligned_zeros(edges, np.float64),
        touched=np.empty(edges, dtype=np.int32),
        init_cells=np.empty(n_cells, dtype=np.int64),
        walks=np.zeros(3, dtype=np.int64),
        bases=np.zeros(3, dtype=np.float64),
    )
    return Arena(tau=aligned_empty(edges, np.float64), scratch=scratch)


def take(n_cells: int, n_moves: int, walks: int) -> Arena:
    """The kept arrays of this shape, or new ones, with room for `walks` more walk numbers
    below `kernel.FOREVER` (int32 stamps); no other run holds them until `give_back`."""
    if walks + 2 >= FOREVER:
        raise PlannerError(
            f"a colony run of {walks} walks (ants x iterations) is more than its int32 tabu "
            f"stamps can number: at most {FOREVER - 3}"
        )
    with _lock:
        arena = _kept.pop((n_cells, n_moves), None)
    if arena is None:
        return _fresh(n_cells, n_moves)
    if arena.scratch.walks[0] + walks + 2 >= FOREVER:
        # numbering from 0 again: every stamp of the earlier runs cleared (once in ~10^4 runs)
        arena.scratch.closed.fill(0)
        arena.scratch.walks[0] = 0
    return arena


def give_back(arena: Arena) -> None:
    """Keep a finished run's arrays for the next run of its shape (the last walk number it
    reached becomes the next run's start), dropping the oldest shape beyond KEPT_SHAPES."""
    walks = arena.scratch.walks
    walks[0] = walks[1]
    key = (arena.scratch.closed.size, arena.tau.size // arena.scratch.closed.size)
    with _lock:
        _kept[key] = arena
        while len(_kept) > KEPT_SHAPES:
            del _kept[next(iter(_kept))]


def clear() -> None:
    """Forget every kept set (tests)."""
    with _lock:
        _kept.clear()
