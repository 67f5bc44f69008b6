"""A trial's path and trace as compressed binary arrays (`trials.path`, `trials.trace`).

A 200-iteration colony trace is about 3,000 numbers: as JSON text it took 34 KB of a 40 KB trial;
as coded, byte-shuffled and compressed arrays it takes about 2.5 KB, every value the report,
compare or an export computes from kept exactly (inf, NaN and -0.0 too, which JSON could not
hold). Light on purpose: numpy and the standard library, read by the report without the harness.

Layout 2 (`MAGIC`, written since schema 4; docs/results-schema.md): `MAGIC`, a byte saying how
the rest is compressed (`L`: raw LZMA2; `Z`: zlib level 9, for a body above `LARGE`), then, so
compressed, a 4-byte little-endian header length, the header (JSON: one `[name, dtype, shape,
code, stored]` per column) and each column's stored bytes, shuffled, in order. Layout 1 (schema
3: zlib of `MAGIC_1`, a 4-byte length, `[name, dtype, shape, code]` per column, the bytes) is
still read.
"""

from __future__ import annotations

import json
import lzma
import struct
import zlib
from collections.abc import Collection, Mapping
from typing import Any

import numpy as np

MAGIC = b"ABA2"  # antbench arrays, layout 2 (schema 4); never the start of a zlib stream
MAGIC_1 = b"ABA1"  # layout 1 (schema 3), inside its zlib stream
LEVEL_1 = 9  # the zlib level layout 1 was written with
# LZMA2 at preset 0 with a 64 KB window (a trace is about 13 KB before compression): measured on
# the regression suite's colony traces, 5% smaller than zlib level 9 for about 1 ms more per
# trial in the worker; higher presets won under 2% more at 2-5x the time (docs/results-schema.md)
FILTERS = [{"id": lzma.FILTER_LZMA2, "preset": 0, "dict_size": 1 << 16}]
# Above this many bytes before compression (a trace of some 40,000 iterations) zlib at level 9
# (layout 1's) instead: on millions of values LZMA2 took 4x zlib's time (5.5 against 1.3 s of CPU
# for a 2,000,000-row trace), and the codings are chosen without a trial compression
LARGE = 1 << 20
LZMA, ZLIB = b"L", b"Z"  # the byte after MAGIC: how the rest is compressed
PATH = "path"  # the one column of a stored path: (points, 2) float64, rows then columns
# Measured timings are the one lossy column: a trace's `seconds` (Trace.seconds, wall time since
# the solve began) is kept to the nearest TICK_S, as whole ticks; every other value is exact.
TIMED = ("seconds",)
TICK_S = 1e-7

# How a column's values are stored (`code`), each undone exactly but "ticks":
# "plain": the values as they are; "int": whole numbers (an integer dtype, or floats that are all
# whole: counts) as the narrowest signed integer type, the values themselves or their differences
# from the value before ("int-delta"), whichever compresses smaller; "xor": other float64, each
# value's 64 bits XOR the value before's (close values share their sign, exponent and high
# mantissa bits); "same:NAME": bit for bit the column NAME before it, stored once; "cummin:NAME":
# the running minimum of NAME (a best-so-far series); "ticks": a timing as whole TICK_S deltas.
CODES_1 = ("plain", "delta", "whole", "xor")
_WIDTHS = (np.dtype("<i1"), np.dtype("<i2"), np.dtype("<i4"), np.dtype("<i8"))
_EXACT_INT = 2.0**53  # floats below this are whole numbers exactly


def _shuffled(data: np.ndarray) -> bytes:
    """The array's bytes, byte-plane by byte-plane (what compresses best for numbers)."""
    raw = np.ascontiguousarray(data).view(np.uint8).reshape(-1, data.dtype.itemsize)
    return raw.T.tobytes()


def _unshuffled(raw: bytes, dtype: np.dtype, shape: tuple[int, ...]) -> np.ndarray:
    planes = np.frombuffer(raw, dtype=np.uint8).reshape(dtype.itemsize, -1)
    return np.ascontiguousarray(planes.T).view(dtype).reshape(shape)


def _narrowest(values: np.ndarray) -> np.ndarray:
    """Integers (int64) as the narrowest signed type that holds every one of them."""
    low, high = (int(values.min()), int(values.max())) if values.size else (0, 0)
    for width in _WIDTHS:
        bounds = np.iinfo(width)
        if bounds.min <= low and high <= bounds.max:
            return values.astype(width)
    return values


def _whole(array: np.ndarray) -> np.ndarray | None:
    """The array as int64 when every value is a whole number it gives back exactly, else None."""
    if array.dtype.kind in "biu":
        if array.dtype.kind == "u" and array.size and int(array.max()) >= 2**62:
            return None
        wide = array.astype(np.int64)
        return wide if wide.size == 0 or -(2**62) < wide.min() <= wide.max() < 2**62 else None
    if array.dtype.kind != "f" or not np.isfinite(array).all():
        return None
    if np.any(np.abs(array) >= _EXACT_INT) or np.any(array != np.round(array)):
        return None
    if np.any(np.signbit(array) & (array == 0)):  # -0.0 would come back as 0.0
        return None
    wide = array.astype(np.int64)
    return wide if np.array_equal(wide.astype(array.dtype), array) else None


def _packed_size(data: bytes) -> int:
    """A cheap estimate of what `data` compresses to, to choose between two codings."""
    return len(zlib.compress(data, 1))


def _smaller(*candidates: tuple[str, np.ndarray]) -> tuple[str, np.ndarray, bytes]:
    """The candidate that compresses smaller; for a large array the last, untried."""
    if candidates[-1][1].nbytes > LARGE // 4:
        code, values = candidates[-1]
        return code, values, _shuffled(values)
    coded = [(code, values, _shuffled(values)) for code, values in candidates]
    return min(coded, key=lambda c: _packed_size(c[2]))


def _encoded(
    name: str, array: np.ndarray, before: Mapping[str, np.ndarray], timed: bool
) -> tuple[str, np.ndarray | None, bytes]:
    """(code, stored values, their shuffled bytes) of one column."""
    if array.ndim == 1 and array.size:
        for other, values in before.items():
            if values.dtype == array.dtype and values.shape == array.shape:
                if values.tobytes() == array.tobytes():
                    return f"same:{other}", None, b""
                if array.dtype.kind == "f" and np.minimum.accumulate(values).tobytes() == (
                    array.tobytes()
                ):
                    return f"cummin:{other}", None, b""
    if (
        timed
        and array.ndim == 1
        and array.size
        and array.dtype.kind == "f"
        and np.isfinite(array).all()
    ):
        ticks = np.round(array.astype(np.float64) / TICK_S)
        if np.all(np.abs(ticks) < _EXACT_INT):
            delta = np.diff(ticks.astype(np.int64), prepend=np.int64(0))
            stored = _narrowest(delta)
            return "ticks", stored, _shuffled(stored)
    rows = array.ndim >= 1 and array.shape[0] >= 2  # differences are taken along the rows
    whole = _whole(array)
    if whole is not None:
        if not rows:
            stored = _narrowest(whole)
            return "int", stored, _shuffled(stored)
        delta = np.diff(whole, axis=0, prepend=np.zeros((1, *whole.shape[1:]), np.int64))
        return _smaller(("int", _narrowest(whole)), ("int-delta", _narrowest(delta)))
    if array.dtype == np.float64 and rows:
        bits = array.view(np.uint64)
        xored = bits.copy()
        xored[1:] ^= bits[:-1]
        return _smaller(("plain", array), ("xor", xored))
    return "plain", array, _shuffled(array)


def _decoded(
    code: str, stored: np.ndarray | None, dtype: np.dtype, shape: tuple, out: Mapping
) -> np.ndarray:
    if code.startswith("same:"):
        return out[code[5:]].copy()
    if code.startswith("cummin:"):
        return np.minimum.accumulate(out[code[7:]])
    assert stored is not None
    if code == "ticks":
        return (np.cumsum(stored.astype(np.int64)) * TICK_S).astype(dtype).reshape(shape)
    if code == "int":
        return stored.astype(dtype).reshape(shape)
    if code == "int-delta":
        return np.cumsum(stored.astype(np.int64), axis=0).astype(dtype).reshape(shape)
    if code == "xor":
        bits = np.bitwise_xor.accumulate(stored.view(np.uint64), axis=0)
        return bits.view(dtype).reshape(shape)
    return stored.reshape(shape)


def _stored_dtype(code: str, stored: str | None, dtype: np.dtype) -> np.dtype | None:
    if code.startswith(("same:", "cummin:")):
        return None
    if code == "xor":
        return np.dtype("<u8")
    return np.dtype(stored) if stored else dtype


def encode_arrays(columns: Mapping[str, Any], timed: Collection[str] = ()) -> bytes:
    """One blob holding every named numeric array, dtype, shape and values kept exactly (but
    the columns named in `timed`: measured timings, kept to TICK_S)."""
    header = []
    parts = []
    before: dict[str, np.ndarray] = {}
    for name, values in columns.items():
        array = np.asarray(values)
        if array.dtype.kind not in "biuf":
            raise TypeError(f"stored array {name!r} must be numeric, not {array.dtype}")
        array = np.ascontiguousarray(array, dtype=array.dtype.newbyteorder("<"))
        code, stored, data = _encoded(name, array, before, name in timed)
        kept = None if stored is None or stored.dtype == array.dtype else stored.dtype.str
        header.append([str(name), array.dtype.str, list(array.shape), code, kept])
        parts.append(data)
        if not code.startswith("ticks"):  # a lossy column is never the source of another
            before[str(name)] = array
    head = json.dumps(header, separators=(",", ":")).encode()
    body = struct.pack("<I", len(head)) + head + b"".join(parts)
    if len(body) > LARGE:
        return MAGIC + ZLIB + zlib.compress(body, LEVEL_1)
    return MAGIC + LZMA + lzma.compress(body, format=lzma.FORMAT_RAW, filters=FILTERS)


def _opened(blob: bytes) -> tuple[bytes, int]:
    """The blob's uncompressed bytes and its layout (1 or 2)."""
    try:
        if bytes(blob[: len(MAGIC)]) == MAGIC:
            codec, rest = bytes(blob[len(MAGIC) : len(MAGIC) + 1]), blob[len(MAGIC) + 1 :]
            if codec == LZMA:
                return lzma.decompress(rest, format=lzma.FORMAT_RAW, filters=FILTERS), 2
            if codec == ZLIB:
                return zlib.decompress(rest), 2
            raise ValueError(f"not a stored array blob (unknown compression {codec!r})")
        data = zlib.decompress(blob)
    except (lzma.LZMAError, zlib.error, TypeError) as error:
        raise ValueError(f"not a stored array blob ({error})") from None
    if not data.startswith(MAGIC_1) or len(data) < len(MAGIC_1) + 4:
        raise ValueError("not a stored array blob (no antbench array header)")
    return data[len(MAGIC_1) :], 1


def decode_arrays(blob: bytes, names: Collection[str] | None = None) -> dict[str, np.ndarray]:
    """The arrays `encode_arrays` was given (only those in `names`, when given: the others are
    skipped, not decoded, unless another column is derived from them); ValueError for bytes it
    did not write."""
    data, layout = _opened(blob)
    if len(data) < 4:
        raise ValueError("not a stored array blob (cut short)")
    (size,) = struct.unpack_from("<I", data, 0)
    try:
        header = json.loads(data[4 : 4 + size])
    except ValueError:
        raise ValueError("not a stored array blob (its header is no JSON)") from None
    offset = 4 + size
    decoded: dict[str, np.ndarray] = {}
    out = {}
    try:
        for entry in header:
            name, dtype_text, shape_list = entry[0], entry[1], entry[2]
            code = entry[3]
            dtype = np.dtype(dtype_text)
            shape = tuple(int(n) for n in shape_list)
            if layout == 1:
                if code not in CODES_1:
                    raise ValueError
                stored_dtype = np.dtype("<i8") if code == "whole" else dtype
            else:
                stored_dtype = _stored_dtype(code, entry[4], dtype)
            count = int(np.prod(shape, dtype=np.int64))
            nbytes = 0 if stored_dtype is None else stored_dtype.itemsize * count
            if offset + nbytes > len(data):
                raise ValueError
            raw = data[offset : offset + nbytes]
            offset += nbytes
            stored = None if stored_dtype is None else _unshuffled(raw, stored_dtype, shape)
            if layout == 1:
                values = _decoded_1(stored, code, dtype)
            else:
                values = _decoded(code, stored, dtype, shape, decoded)
            decoded[str(name)] = values
            if names is None or name in names:
                out[str(name)] = values
    except (ValueError, KeyError, IndexError, TypeError, AssertionError):
        raise ValueError(f"stored array blob cut short or unknown in column {name!r}") from None
    return out


def _decoded_1(values: np.ndarray | None, code: str, dtype: np.dtype) -> np.ndarray:
    """Layout 1's codes undone (schema 3)."""
    assert values is not None
    if code == "delta":
        return np.cumsum(values.view(np.uint64), dtype=np.uint64).view(dtype)
    if code == "whole":
        return np.cumsum(values.view(np.int64)).astype(dtype)
    if code == "xor":
        return np.bitwise_xor.accumulate(values.view(np.uint64)).view(dtype)
    return values


def encode_path(path: Any) -> bytes:
    """A path, (N, 2) points as float64 (non-finite coordinates kept as they are)."""
    return encode_arrays({PATH: np.asarray(path, dtype=np.float64).reshape(-1, 2)})


def decode_path(blob: bytes | None) -> np.ndarray:
    """The (N, 2) float64 path `encode_path` stored; (0, 2) for none."""
    if not blob:
        return np.zeros((0, 2))
    return decode_arrays(blob)[PATH].reshape(-1, 2)


def encode_trace(columns: Mapping[str, Any]) -> bytes:
    """A trace (`Trace.columns()`: iteration, seconds, best_cost and the extra series); its
    timings (`TIMED`) kept to TICK_S, the rest exactly."""
    return encode_arrays(columns, timed=TIMED)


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
