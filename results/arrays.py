"""A trial's path and trace as compressed binary arrays (`trials.path`, `trials.trace`, schema 3).

A 200-iteration colony trace is about 3,000 numbers: as JSON text it took 34 KB of a 40 KB trial;
as bytes, each column's bytes shuffled (the first byte of every value, then the second, ...: the
high bytes of similar numbers then sit together) and the whole compressed with zlib, it takes a
small fraction of that, and every value is kept exactly (inf and NaN too, which JSON could not
hold). Light on purpose: numpy and the standard library, read by the report without the harness.

The layout (docs/results-schema.md): zlib of `MAGIC`, a 4-byte little-endian header length, the
header (JSON: one `[name, dtype, shape]` per column), then each column's shuffled bytes in order.
"""

from __future__ import annotations

import json
import struct
import zlib
from collections.abc import Collection, Mapping
from typing import Any

import numpy as np

MAGIC = b"ABA1"  # antbench arrays, layout 1
LEVEL = 9  # zlib's best: 2-3% smaller than its default here, at a cost of microseconds per trial
PATH = "path"  # the one column of a stored path: (points, 2) float64, rows then columns

# How a column's values are turned into bytes before they are shuffled; each is undone exactly.
# "delta": integers as the differences from the value before (an iteration column is all ones);
# "whole": floats that are all whole numbers (counts: deaths, moves) as int64 deltas, given back
# as the same floats; "xor": other floats, each value's 64-bit pattern XOR the one before (close
# values share their sign, exponent and high mantissa bits, which XOR to zero bytes); "plain":
# anything else as it is.
CODES = ("plain", "delta", "whole", "xor")


def _code_of(array: np.ndarray) -> str:
    if array.ndim != 1 or array.size < 2:
        return "plain"
    if array.dtype.kind in "iu" and array.dtype.itemsize == 8:
        return "delta"
    if array.dtype == np.float64:
        whole = np.isfinite(array).all() and np.all(array == np.round(array))
        whole = whole and np.all(np.abs(array) < 2.0**52)
        # -0.0 would come back as 0.0
        return "whole" if whole and not np.any(np.signbit(array) & (array == 0)) else "xor"
    return "plain"


def _coded(array: np.ndarray, code: str) -> np.ndarray:
    if code == "delta":
        return np.diff(array.view(np.uint64), prepend=np.uint64(0)).view(array.dtype)
    if code == "whole":
        return np.diff(array.astype(np.int64), prepend=np.int64(0))
    if code == "xor":
        bits = array.view(np.uint64)
        out = bits.copy()
        out[1:] ^= bits[:-1]
        return out
    return array


def _decoded(values: np.ndarray, code: str, dtype: np.dtype) -> np.ndarray:
    if code == "delta":
        return np.cumsum(values.view(np.uint64), dtype=np.uint64).view(dtype)
    if code == "whole":
        return np.cumsum(values.view(np.int64)).astype(dtype)
    if code == "xor":
        return np.bitwise_xor.accumulate(values.view(np.uint64)).view(dtype)
    return values


def _shuffled(data: np.ndarray) -> bytes:
    """The array's bytes, byte-plane by byte-plane (what compresses best for numbers)."""
    raw = np.ascontiguousarray(data).view(np.uint8).reshape(-1, data.dtype.itemsize)
    return raw.T.tobytes()


def _unshuffled(raw: bytes, dtype: np.dtype, shape: tuple[int, ...]) -> np.ndarray:
    planes = np.frombuffer(raw, dtype=np.uint8).reshape(dtype.itemsize, -1)
    return np.ascontiguousarray(planes.T).view(dtype).reshape(shape)


def encode_arrays(columns: Mapping[str, Any]) -> bytes:
    """One blob holding every named numeric array (dtype, shape and values kept exactly)."""
    header = []
    parts = []
    for name, values in columns.items():
        array = np.asarray(values)
        if array.dtype.kind not in "biuf":
            raise TypeError(f"stored array {name!r} must be numeric, not {array.dtype}")
        array = np.ascontiguousarray(array, dtype=array.dtype.newbyteorder("<"))
        code = _code_of(array)
        header.append([str(name), array.dtype.str, list(array.shape), code])
        parts.append(_shuffled(_coded(array, code)))
    head = json.dumps(header, separators=(",", ":")).encode()
    return zlib.compress(MAGIC + struct.pack("<I", len(head)) + head + b"".join(parts), LEVEL)


def decode_arrays(blob: bytes, names: Collection[str] | None = None) -> dict[str, np.ndarray]:
    """The arrays `encode_arrays` was given (only those in `names`, when given: the others are
    skipped, not decoded); ValueError for bytes it did not write."""
    try:
        data = zlib.decompress(blob)
    except (zlib.error, TypeError) as error:
        raise ValueError(f"not a stored array blob ({error})") from None
    if not data.startswith(MAGIC) or len(data) < len(MAGIC) + 4:
        raise ValueError("not a stored array blob (no antbench array header)")
    (size,) = struct.unpack_from("<I", data, len(MAGIC))
    start = len(MAGIC) + 4
    try:
        header = json.loads(data[start : start + size])
    except ValueError:
        raise ValueError("not a stored array blob (its header is no JSON)") from None
    offset = start + size
    out = {}
    for name, dtype_text, shape, code in header:
        dtype = np.dtype(dtype_text)
        shape = tuple(int(n) for n in shape)
        stored = np.dtype("<i8") if code == "whole" else dtype
        nbytes = stored.itemsize * int(np.prod(shape, dtype=np.int64))
        if code not in CODES or offset + nbytes > len(data):
            raise ValueError(f"stored array blob cut short or unknown in column {name!r}")
        if names is None or name in names:
            values = _unshuffled(data[offset : offset + nbytes], stored, shape)
            out[str(name)] = _decoded(values, code, dtype)
        offset += nbytes
    return out


def encode_path(path: Any) -> bytes:
    """A path, (N, 2) points as float64 (non-finite coordinates kept as they are)."""
    return encode_arrays({PATH: np.asarray(path, dtype=np.float64).reshape(-1, 2)})


def decode_path(blob: bytes | None) -> np.ndarray:
    """The (N, 2) float64 path `encode_path` stored; (0, 2) for none."""
    if not blob:
        return np.zeros((0, 2))
    return decode_arrays(blob)[PATH].reshape(-1, 2)


def encode_trace(columns: Mapping[str, Any]) -> bytes:
    """A trace (`Trace.columns()`: iteration, seconds, best_cost and the extra series)."""
    return encode_arrays(columns)


def decode_trace(blob: bytes | None, names: Collection[str] | None = None) -> dict[str, np.ndarray]:
    """The trace's columns by name (only `names`, when given); {} for none."""
    return decode_arrays(blob, names) if blob else {}


def trace_from_json(text: str | None) -> dict[str, np.ndarray]:
    """A trace as a schema-2 store held it (`trace_json`: lists, null for inf) as the columns
    `decode_trace` gives: integers as int64, the rest float64 with null read as inf."""
    try:
        data = json.loads(text) if text else {}
    except ValueError:
        return {}
    if not isinstance(data, dict):
        return {}
    out = {}
    for name, values in data.items():
        try:
            array = np.array([np.inf if v is None else v for v in values or []])
        except (TypeError, ValueError):
            continue
        if array.dtype.kind not in "biuf":
            continue
        out[str(name)] = array.astype(np.int64 if name == "iteration" else np.float64)
    return out


def path_from_json(text: str | None) -> np.ndarray:
    """A path as a schema-2 store held it (`path_json`: [[row, col], ...], null for NaN)."""
    try:
        data = json.loads(text) if text else []
        array = np.array(
            [[np.nan if v is None else v for v in point] for point in data], dtype=float
        )
    except (TypeError, ValueError):
        return np.zeros((0, 2))
    return array.reshape(-1, 2) if array.size and array.ndim == 2 else np.zeros((0, 2))
