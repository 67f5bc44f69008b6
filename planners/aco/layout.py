"""How the colony's per-cell and per-edge arrays sit in memory, so that an ant step touches few
cache lines (docs/aco.md, "Memory layout of a step").

An ant step reads, at its cell, the 8 move weights (one float64 record of 64 bytes per cell),
which moves are legal and the tabu stamps of the 3x3 ring. On a 512x512 map these arrays span
tens of MB, far beyond the L2 cache, so what a step costs is the lines it misses:

- `aligned_empty`: NumPy places a large array 16 bytes past a page boundary, so every cell's
  64-byte record of weights (and of pheromone, deposits and eta^beta) straddled two cache lines;
  aligned to 64 bytes it is one.
- `move_bits`: the legal moves of a cell as the bits of one byte (256 KB at 512x512, against
  2 MB for a byte per move), which is what the walk reads.
- the tabu stamps are int32 (`STAMP_DTYPE`; half the bytes of the 3x3 ring's rows), with the
  walk numbers kept below `kernel.FOREVER` by the arena.
"""

from __future__ import annotations

import numpy as np

CACHE_LINE = 64  # bytes
STAMP_DTYPE = np.int32  # the tabu stamps and marks (kernel `closed`)
MAX_BIT_MOVES = 8  # move_bits holds up to 8 moves per cell (4- and 8-connected motion)


def aligned_empty(size: int, dtype: type | np.dtype) -> np.ndarray:
    """A 1-D uninitialised array of `size` items whose first byte starts a cache line."""
    itemsize = np.dtype(dtype).itemsize
    raw = np.empty(size * itemsize + CACHE_LINE, dtype=np.uint8)
    skip = -raw.ctypes.data % CACHE_LINE
    return raw[skip : skip + size * itemsize].view(dtype)


def aligned_zeros(size: int, dtype: type | np.dtype) -> np.ndarray:
    """`aligned_empty`, zero-filled."""
    array = aligned_empty(size, dtype)
    array.fill(0)
    return array


def aligned_copy(array: np.ndarray) -> np.ndarray:
    """A flat copy of `array` whose first byte starts a cache line."""
    out = aligned_empty(array.size, array.dtype)
    out[:] = array.reshape(-1)
    return out


def move_bits(legal: np.ndarray, n_moves: int) -> np.ndarray:
    """uint8 (cells): bit k set when move k is legal from the cell (`legal` flat per edge)."""
    if n_moves > MAX_BIT_MOVES:
        raise ValueError(f"move_bits holds at most {MAX_BIT_MOVES} moves per cell, not {n_moves}")
    per_cell = legal.reshape(-1, n_moves).astype(np.uint8)
    weights = (1 << np.arange(n_moves)).astype(np.uint8)
    return (per_cell * weights).sum(axis=1, dtype=np.uint8)
