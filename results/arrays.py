"""A trial's path and trace as compressed binary arrays (`trials.path`, `trials.trace`).

A 200-iteration colony trace is about 3,000 numbers: as JSON text it took 34 KB of a 40 KB trial;
as coded, byte-shuffled and compressed arrays it takes about 2 KB, every value the report,
compare or an export computes from kept exactly (inf, NaN and -0.0 too, which JSON could not
hold). Light on purpose: numpy and the standard library, read by the report without the harness.

Layout 4 (`MAGIC`, written since schema 7; docs/results-schema.md) is layout 3 with one more
code ("decimal"), whose column also stores its number of decimals after its code byte.
Layout 3 (`MAGIC_3`, schema 6; docs/results-schema.md): `MAGIC_3`, a byte saying how
the rest is compressed (`L`: raw LZMA2; `Z`: zlib level 9, for a body above `LARGE`), then, so
compressed, a varint header length, the binary header (per column: its name, as an index into
`NAMES` or spelt out, dtype, shape, code, the column it derives from, and each stored part's
dtype and length) and each part's bytes, shuffled, in order. Layout 2 (schema 4 and 5:
`MAGIC_2`, the same compression of a 4-byte length, a JSON header of `[name, dtype, shape, code,
stored]` per column and the bytes) and layout 1 (schema 3: zlib of `MAGIC_1`, a 4-byte length,
`[name, dtype, shape, code]` per column, the bytes) are still read.
"""

from __future__ import annotations

import json
import lzma
import math
import struct
import zlib
from collections.abc import Collection, Mapping
from fractions import Fraction
from typing import Any

import numpy as np

MAGIC = b"ABA4"  # antbench arrays, layout 4 (schema 7); never the start of a zlib stream
MAGIC_3 = b"ABA3"  # layout 3 (schema 6): layout 4 without the "decimal" code
MAGIC_2 = b"ABA2"  # layout 2 (schema 4 and 5)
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

# Layout 3's codebooks, append-only (a blob names its column, dtype and code by position in
# them; a name or dtype not here is spelt out): the path's column, a trace's three required
# columns (planners.api.Trace) and the colony's extra series (planners.aco.engine.EXTRA_SERIES,
# checked by tests/test_store_arrays.py).
NAMES = (
    PATH, "iteration", "seconds", "best_cost", "best_length", "iteration_best", "mean_ant_cost",
    "goal_share", "dead_ends", "ants_died", "backtracks", "marks_placed", "stagnation",
    "random_moves", "roulette_moves", "greedy_moves", "branching",
)  # fmt: skip
DTYPES = ("<f8", "<i8", "|b1", "|u1", "|i1", "<i2", "<u2", "<i4", "<u4", "<u8", "<f4", "<f2")
_SPELT = 255  # a dtype byte for a dtype not in DTYPES, spelt out after it

# How a column's values are stored (`code`), each undone exactly but "ticks":
# "plain": the values as they are; "int": whole numbers (an integer dtype, or floats that are all
# whole: counts) as the narrowest signed integer type, the values themselves or their differences
# from the value before ("int-delta"), whichever compresses smaller; "xor": other float64, each
# value's 64 bits XOR the value before's (close values share their sign, exponent and high
# mantissa bits); "same": bit for bit an earlier column, stored once; "cummin": the running
# minimum of an earlier column (a best-so-far series); "ticks": a timing as whole TICK_S deltas;
# "ratio" (layout 3): float64 values that are each an integer over a small integer, exactly as
# float division gives it (a share of ants, a mean branch count: p / q), stored as p and the
# differences of q (q = 0 for NaN, p / 0 for an infinity); "table" (layout 3): float64 whose
# values repeat (a best-so-far cost, the costs of the paths ants found), stored as the distinct
# values' bits in increasing order (each XOR the one before) and each value's index into them;
# "decimal" (layout 4): float64 of at most DECIMALS decimals (a diagnostic a planner rounds to a
# declared resolution: planners.aco.engine.RESOLUTIONS), the smallest k for which np.round(x, k)
# gives back every value bit for bit, stored as k, the differences of the whole numbers x * 10**k
# and the differences of (row * 4 + kind) of the rows that are NaN (kind 1) or an infinity (2: +,
# 3: -). Every code but "ticks" is checked to give back the column bit for bit before it is kept;
# of those, the one whose bytes compress smaller is kept.
CODES_1 = ("plain", "delta", "whole", "xor")
CODES = (
    "plain", "int", "int-delta", "xor", "same", "cummin", "ticks", "ratio", "table", "decimal",
)  # fmt: skip
_DERIVED = ("same", "cummin")  # codes that name an earlier column and store no bytes
_NUMBERED = ("decimal",)  # codes whose header gives a number after the code byte (its decimals)
_PARTS = {"ratio": 2, "table": 2, "decimal": 2, "same": 0, "cummin": 0}  # stored parts (else 1)
DECIMALS = 6  # the most decimals a "decimal" column has
# a "decimal" column's values below this in magnitude (x * 10**DECIMALS is then an exact integer)
_DECIMAL_LIMIT = 2.0**53 / 10**DECIMALS
_SPECIAL_KINDS = 4  # a non-finite row's kind: 1 NaN (math.nan's bits), 2 +inf, 3 -inf
_WIDTHS = (np.dtype("<i1"), np.dtype("<i2"), np.dtype("<i4"), np.dtype("<i8"))
_EXACT_INT = 2.0**53  # floats below this are whole numbers exactly
# a "ratio" column's denominators at most this (a branch count over a path of up to this many
# cells)
RATIO_LIMIT = 1 << 16
_NAN_BITS = np.uint64(0x7FF8000000000000)  # math.nan's bits: the NaN a ratio's q = 0 gives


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
    """A cheap estimate of what `data` compresses to, to choose between codings."""
    return len(zlib.compress(data, 1))


Parts = list[np.ndarray]


def _smaller(*candidates: tuple[str, Parts]) -> tuple[str, Parts]:
    """The candidate whose stored parts compress smaller; for a large array the last, untried."""
    if sum(part.nbytes for part in candidates[-1][1]) > LARGE // 4:
        return candidates[-1]
    return min(candidates, key=lambda c: _packed_size(b"".join(_shuffled(part) for part in c[1])))


def _ratio_values(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """p / q as float64 (the division the planner made), q = 0 read as NaN or an infinity."""
    with np.errstate(divide="ignore", invalid="ignore"):
        out = p.astype(np.float64) / q.astype(np.float64)
    nan = (q == 0) & (p == 0)
    out[nan] = _NAN_BITS.view(np.float64)
    return out


def _fraction(value: float) -> tuple[int, int] | None:
    """(p, q), q at most RATIO_LIMIT, whose float64 quotient is `value` bit for bit, or None.
    The fraction nearest the value with such a q is the one, if any is (two fractions with
    denominators up to the limit lie 1 / RATIO_LIMIT**2 apart at least, far above a float's
    spacing below RATIO_LIMIT)."""
    near = Fraction(value).limit_denominator(RATIO_LIMIT)
    p, q = near.numerator, near.denominator
    return (p, q) if p / q == value else None


def _ratios(array: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """(p, q): int64 numerators and denominators (at most RATIO_LIMIT) whose float64 quotients
    are the array bit for bit, or None. A denominator is kept from the value before wherever it
    also divides back, so a run of one path's branch counts shares one q."""
    values = array.astype(np.float64)
    finite = np.isfinite(values)
    if not finite.any() or np.any(np.abs(values[finite]) >= RATIO_LIMIT):
        return None
    if _fraction(float(values[finite][0])) is None:
        return None  # a column that is no ratio fails on its first value (almost surely)
    distinct, inverse = np.unique(values[finite], return_inverse=True)
    fractions = [_fraction(v) for v in distinct.tolist()]
    if None in fractions:
        return None
    pairs = np.array(fractions, np.int64).reshape(-1, 2)[inverse.reshape(-1)]
    p = np.where(np.isposinf(values), 1, np.where(np.isneginf(values), -1, 0)).astype(np.int64)
    q = np.zeros(values.size, np.int64)
    p[finite], q[finite] = pairs[:, 0], pairs[:, 1]
    kept = q.tolist()  # keep the denominator before wherever it divides back too
    for i, value in enumerate(values.tolist()):
        before = kept[i - 1] if i else 0
        if before and kept[i] and kept[i] != before:
            numerator = round(value * before)
            if numerator / before == value:
                p[i], kept[i] = numerator, before
    q = np.array(kept, np.int64)
    back = _ratio_values(p, q)
    return (p, q) if back.tobytes() == values.tobytes() else None


def _table(array: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """(the distinct values' bits in increasing order, each XOR the one before; each value's
    index into them) when some value repeats, else None."""
    bits = array.view(np.uint64)
    distinct, inverse = np.unique(bits, return_inverse=True)
    if distinct.size == bits.size:
        return None
    xored = distinct.copy()
    xored[1:] ^= distinct[:-1]
    return xored, _narrowest(inverse.reshape(-1).astype(np.int64))


def _decimal_values(k: int, whole: np.ndarray, special: np.ndarray, size: int) -> np.ndarray:
    """A "decimal" column from its parts: whole / 10**k, its NaN and infinities put back."""
    out = np.cumsum(whole.astype(np.int64)).astype(np.float64) / 10.0**k
    marks = np.cumsum(special.astype(np.int64))
    rows, kinds = marks // _SPECIAL_KINDS, marks % _SPECIAL_KINDS
    if rows.size and (rows.min() < 0 or rows.max() >= size or kinds.min() < 1):
        raise ValueError("a decimal column's special row is out of range")
    out[rows] = np.array([0.0, math.nan, math.inf, -math.inf])[kinds]
    return out


def _decimals(array: np.ndarray) -> tuple[int, np.ndarray, np.ndarray] | None:
    """(k, differences of the whole numbers x * 10**k, differences of row * 4 + kind of the
    non-finite rows) for the smallest k <= DECIMALS with which np.round(x, k) gives back every
    finite value bit for bit, checked by decoding; None when no k does (values not rounded)."""
    values = array.astype(np.float64)
    finite = np.isfinite(values)
    found = values[finite]
    if not found.size or np.any(np.abs(found) >= _DECIMAL_LIMIT):
        return None
    if np.any(np.signbit(found) & (found == 0)):  # -0.0 would come back as 0.0
        return None
    k = next(
        (k for k in range(DECIMALS + 1) if np.round(found, k).tobytes() == found.tobytes()), None
    )
    if k is None:
        return None
    rows = np.flatnonzero(~finite)
    odd = values[rows]
    kinds = np.where(np.isnan(odd), 1, np.where(odd > 0, 2, 3)).astype(np.int64)
    if np.any(values[rows[kinds == 1]].view(np.uint64) != _NAN_BITS):
        return None  # a NaN of other bits would come back as math.nan's
    whole = np.zeros(values.size, np.int64)
    whole[finite] = np.rint(found * 10.0**k).astype(np.int64)
    # a non-finite row repeats the whole number before it: a difference of 0
    last = np.maximum.accumulate(np.where(finite, np.arange(values.size), 0))
    whole = whole[last]
    whole_delta = np.diff(whole, prepend=0)
    special = np.diff(rows * _SPECIAL_KINDS + kinds, prepend=0)
    back = _decimal_values(k, whole_delta, special, values.size)
    return (k, whole_delta, special) if back.tobytes() == values.tobytes() else None


def _encoded(
    array: np.ndarray, before: list[np.ndarray | None], timed: bool
) -> tuple[str, int | None, Parts]:
    """(code, a number for the header or None: the earlier column a derived code reads, a
    decimal column's decimals; stored parts) of one column."""
    if array.ndim == 1 and array.size:
        for at, values in enumerate(before):
            if values is None or values.dtype != array.dtype or values.shape != array.shape:
                continue
            if values.tobytes() == array.tobytes():
                return "same", at, []
            if array.dtype.kind == "f" and np.minimum.accumulate(values).tobytes() == (
                array.tobytes()
            ):
                return "cummin", at, []
    if (
        timed
        and array.ndim == 1
        and array.size
        and array.dtype.kind == "f"
        and np.isfinite(array).all()
    ):
        ticks = np.round(array.astype(np.float64) / TICK_S)
        if np.all(np.abs(ticks) < _EXACT_INT):
            return "ticks", None, [_narrowest(np.diff(ticks.astype(np.int64), prepend=0))]
    rows = array.ndim >= 1 and array.shape[0] >= 2  # differences are taken along the rows
    whole = _whole(array)
    if whole is not None:
        if not rows:
            return "int", None, [_narrowest(whole)]
        delta = np.diff(whole, axis=0, prepend=np.zeros((1, *whole.shape[1:]), np.int64))
        code, parts = _smaller(("int", [_narrowest(whole)]), ("int-delta", [_narrowest(delta)]))
        return code, None, parts
    if array.dtype == np.float64 and rows:
        candidates: list[tuple[str, Parts]] = [("plain", [array])]
        numbered: dict[str, int] = {}
        if array.ndim == 1 and array.nbytes <= LARGE // 4:
            decimals = _decimals(array)
            if decimals is not None:
                numbered["decimal"], whole, special = decimals
                candidates.append(("decimal", [_narrowest(whole), _narrowest(special)]))
            # a decimal column is whole numbers already: the search for ratios (a Fraction per
            # distinct value, the dearest code to try) is left out for it
            ratios = _ratios(array) if decimals is None else None
            if ratios is not None:
                p, q = ratios
                candidates.append(("ratio", [_narrowest(p), _narrowest(np.diff(q, prepend=0))]))
            table = _table(array)
            if table is not None:
                candidates.append(("table", list(table)))
        bits = array.view(np.uint64)
        xored = bits.copy()
        xored[1:] ^= bits[:-1]
        candidates.append(("xor", [xored]))
        code, parts = _smaller(*candidates)
        return code, numbered.get(code), parts
    return "plain", None, [array]


def _put(out: bytearray, n: int) -> None:
    """A non-negative integer as a varint (7 bits a byte, low first)."""
    while n >= 0x80:
        out.append(n & 0x7F | 0x80)
        n >>= 7
    out.append(n)


def _put_text(out: bytearray, text: str) -> None:
    raw = text.encode()
    _put(out, len(raw))
    out += raw


def _put_dtype(out: bytearray, dtype: np.dtype) -> None:
    if dtype.str in DTYPES:
        out.append(DTYPES.index(dtype.str))
    else:
        out.append(_SPELT)
        _put_text(out, dtype.str)


def encode_arrays(columns: Mapping[str, Any], timed: Collection[str] = ()) -> bytes:
    """One blob holding every named numeric array, dtype, shape and values kept exactly (but
    the columns named in `timed`: measured timings, kept to TICK_S)."""
    head = bytearray()
    _put(head, len(columns))
    parts: list[bytes] = []
    before: list[np.ndarray | None] = []
    for name, values in columns.items():
        array = np.asarray(values)
        if array.dtype.kind not in "biuf":
            raise TypeError(f"stored array {name!r} must be numeric, not {array.dtype}")
        array = np.ascontiguousarray(array, dtype=array.dtype.newbyteorder("<"))
        code, number, stored = _encoded(array, before, name in timed)
        name = str(name)
        if name in NAMES:
            _put(head, NAMES.index(name) + 1)
        else:
            _put(head, 0)
            _put_text(head, name)
        _put_dtype(head, array.dtype)
        _put(head, array.ndim)
        for size in array.shape:
            _put(head, size)
        head.append(CODES.index(code))
        if number is not None:  # the column it derives from, or its decimals
            _put(head, number)
        for part in stored:
            _put_dtype(head, part.dtype)
            _put(head, part.size)
            parts.append(_shuffled(part))
        before.append(None if code == "ticks" else array)  # a lossy column is never a source
    prefix = bytearray()
    _put(prefix, len(head))
    body = bytes(prefix + head) + b"".join(parts)
    if len(body) > LARGE:
        return MAGIC + ZLIB + zlib.compress(body, LEVEL_1)
    return MAGIC + LZMA + lzma.compress(body, format=lzma.FORMAT_RAW, filters=FILTERS)


_LAYOUTS = {MAGIC: 4, MAGIC_3: 3, MAGIC_2: 2}  # the layouts that start with their magic


def _opened(blob: bytes) -> tuple[bytes, int]:
    """The blob's uncompressed bytes and its layout (1 to 4)."""
    try:
        start = bytes(blob[: len(MAGIC)])
        if start in _LAYOUTS:
            codec, rest = bytes(blob[len(MAGIC) : len(MAGIC) + 1]), blob[len(MAGIC) + 1 :]
            layout = _LAYOUTS[start]
            if codec == LZMA:
                return lzma.decompress(rest, format=lzma.FORMAT_RAW, filters=FILTERS), layout
            if codec == ZLIB:
                return zlib.decompress(rest), layout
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
    if layout >= 3:
        return _read_3(data, names, layout)
    return _read_json(data, layout, names)


class _Reader:
    """Layout 3's and 4's header, read front to back."""

    def __init__(self, data: bytes) -> None:
        self.data, self.at = data, 0

    def byte(self) -> int:
        self.at += 1
        return self.data[self.at - 1]

    def number(self) -> int:
        n, shift = 0, 0
        while True:
            byte = self.byte()
            n |= (byte & 0x7F) << shift
            if byte < 0x80:
                return n
            shift += 7

    def text(self) -> str:
        size = self.number()
        self.at += size
        if self.at > len(self.data):
            raise ValueError
        return self.data[self.at - size : self.at].decode()

    def dtype(self) -> np.dtype:
        index = self.byte()
        return np.dtype(self.text() if index == _SPELT else DTYPES[index])


def _read_3(data: bytes, names: Collection[str] | None, layout: int) -> dict[str, np.ndarray]:
    """Layouts 3 and 4 (4 has the "decimal" code too)."""
    codes = CODES if layout == 4 else CODES[: CODES.index("decimal")]
    name = "?"
    try:
        reader = _Reader(data)
        size = reader.number()
        offset = reader.at + size
        head = _Reader(data[: reader.at + size])
        head.at = reader.at
        decoded: list[np.ndarray] = []
        out = {}
        for _ in range(head.number()):
            index = head.number()
            name = head.text() if index == 0 else NAMES[index - 1]
            dtype = head.dtype()
            shape = tuple(head.number() for _ in range(head.number()))
            code = codes[head.byte()]
            source = decoded[head.number()] if code in _DERIVED else None
            number = head.number() if code in _NUMBERED else 0
            parts = []
            for _ in range(_PARTS.get(code, 1)):
                part_dtype, count = head.dtype(), head.number()
                nbytes = part_dtype.itemsize * count
                if offset + nbytes > len(data):
                    raise ValueError
                parts.append(_unshuffled(data[offset : offset + nbytes], part_dtype, (count,)))
                offset += nbytes
            values = _decoded_3(code, source, parts, dtype, shape, number)
            decoded.append(values)
            if names is None or name in names:
                out[name] = values
    except (ValueError, KeyError, IndexError, TypeError, AssertionError, UnicodeDecodeError):
        raise ValueError(f"stored array blob cut short or unknown in column {name!r}") from None
    return out


def _decoded_3(
    code: str, source: np.ndarray | None, parts: Parts, dtype: np.dtype, shape: tuple, number: int
) -> np.ndarray:
    """Layout 3's and 4's codes undone (`number`: a decimal column's decimals)."""
    if code == "same":
        assert source is not None
        return source.copy()
    if code == "cummin":
        assert source is not None
        return np.minimum.accumulate(source)
    if code == "ratio":
        p, q = parts
        return _ratio_values(p, np.cumsum(q.astype(np.int64))).astype(dtype).reshape(shape)
    if code == "decimal":
        if number > DECIMALS:
            raise ValueError(f"a decimal column of {number} decimals")
        whole, special = parts
        size = int(np.prod(shape, dtype=np.int64))
        return _decimal_values(number, whole, special, size).astype(dtype).reshape(shape)
    if code == "table":
        kept, index = parts
        bits = np.bitwise_xor.accumulate(kept.astype(np.uint64))
        return bits[index.astype(np.int64)].view(dtype).reshape(shape)
    return _decoded(code, parts[0].reshape(shape), dtype, shape)


def _decoded(code: str, stored: np.ndarray, dtype: np.dtype, shape: tuple) -> np.ndarray:
    """The codes of one stored array (layouts 2 and 3) undone."""
    if code == "ticks":
        return (np.cumsum(stored.astype(np.int64)) * TICK_S).astype(dtype).reshape(shape)
    if code == "int":
        return stored.astype(dtype).reshape(shape)
    if code == "int-delta":
        return np.cumsum(stored.astype(np.int64), axis=0).astype(dtype).reshape(shape)
    if code == "xor":
        bits = np.bitwise_xor.accumulate(stored.view(np.uint64), axis=0)
        return bits.view(dtype).reshape(shape)
    if code != "plain":
        raise ValueError(f"unknown code {code!r}")
    return stored.reshape(shape)


def _decoded_2(code: str, stored: np.ndarray | None, dtype: np.dtype, shape: tuple, out: Mapping):
    """Layout 2's codes undone ("same:NAME" and "cummin:NAME" name an earlier column)."""
    if code.startswith("same:"):
        return out[code[5:]].copy()
    if code.startswith("cummin:"):
        return np.minimum.accumulate(out[code[7:]])
    assert stored is not None
    return _decoded(code, stored, dtype, shape)


def _stored_dtype(code: str, stored: str | None, dtype: np.dtype) -> np.dtype | None:
    if code.startswith(("same:", "cummin:")):
        return None
    if code == "xor":
        return np.dtype("<u8")
    return np.dtype(stored) if stored else dtype


def _read_json(data: bytes, layout: int, names: Collection[str] | None) -> dict[str, np.ndarray]:
    """Layouts 1 and 2 (a JSON header)."""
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
    name = "?"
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
                values = _decoded_2(code, stored, dtype, shape, decoded)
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
