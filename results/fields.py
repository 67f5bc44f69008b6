"""Arrays stored beside a trial (a planner's `Result.extras`, such as the ACO pheromone field).

One row of `trial_fields` per (trial, name): the array's dtype and shape and its bytes compressed
with zlib. Light on purpose (numpy, the standard library and the colony's names of its extras):
the worker encodes, the store writes the bytes as they come, and the report decodes without
importing the harness or a planner.
"""

from __future__ import annotations

import json
import zlib
from collections.abc import Mapping
from typing import Any

import numpy as np

# The names the ACO planners give their extras (`Result.extras`, declared where they are made):
# the final pheromone per cell, the best path after a few early iterations (the report's frame
# strip) and the marks that hold at the end.
from antbench.planners.aco.fields import FRAME_ITERATIONS, FRAMES, MARKS, PHEROMONE

# The suite's `[report] pheromone` choices: which trials keep their fields (docs/suites.md).
POLICIES = ("median", "all", "none")
DEFAULT_POLICY = "median"
# An array with more elements is not stored (a 2,000 x 2,000 map's field is 4 million).
MAX_ELEMENTS = 4_000_000


__all__ = [
    "DEFAULT_POLICY", "FRAMES", "FRAME_ITERATIONS", "MARKS", "MAX_ELEMENTS", "PHEROMONE",
    "POLICIES", "decode", "encode", "encoded_extras",
]  # fmt: skip


def encode(array: Any) -> tuple[str, str, bytes]:
    """(dtype, shape as JSON, zlib-compressed C-order bytes) of a numeric array."""
    data = np.ascontiguousarray(array)
    if data.dtype.kind not in "biuf":
        raise TypeError(f"a stored field must be numeric, not {data.dtype}")
    return data.dtype.str, json.dumps(list(data.shape)), zlib.compress(data.tobytes(), 6)


def decode(dtype: str, shape: str, blob: bytes) -> np.ndarray:
    """The array `encode` was given (same dtype, shape and values)."""
    dims = tuple(int(n) for n in json.loads(shape))
    return np.frombuffer(zlib.decompress(blob), dtype=np.dtype(dtype)).reshape(dims)


def encoded_extras(extras: Mapping[str, Any]) -> dict[str, tuple[str, str, bytes]]:
    """name -> encoded array for every numeric extra small enough to keep (others are left out:
    a picture, never a result)."""
    out = {}
    for name, value in extras.items():
        array = np.asarray(value)
        if array.dtype.kind in "biuf" and 0 < array.size <= MAX_ELEMENTS:
            out[str(name)] = encode(array)
    return out
