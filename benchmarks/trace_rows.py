"""The harness's bound on a stored trace: at most a suite's `trace_rows` rows per trial.

A colony's trace has a row per iteration: 200 rows on the paper's maps, up to 1,800 on a
512x512 MovingAI map in a 1 s budget, about 25 bytes a row even compressed. The harness, not
the planner, stores a bounded trace, as OMPL's benchmarking records progress properties at a
fixed resolution (docs/suites.md, "trace_rows"). It keeps, chosen from the trace alone (the
same seed gives the same stored trace):

- every row where `best_cost` (or `best_length`, the report's curve) differs from the row
  before, so the anytime curve, best cost against seconds and against iteration, is exact as a
  step function;
- the first row and the last;
- every s-th row (row 0, s, 2s, ...), s the smallest stride that keeps the total within the
  bound, filling the rest.

A kept row keeps all its columns as the planner reported them, `iteration` too, so a reader
knows which iterations the trace holds: a per-iteration count is a sample of that iteration, a
cumulative column stays cumulative. The rows that change the best cost are never dropped, so a
trace with more of them than the bound keeps them all (and the first and last) and no others.
A thinned trial's stats say how many rows the planner reported (`REPORTED_ROWS`).

A bound also caps the stored blob at TRACE_BYTES (`stored_trace`): rows are a proxy for bytes,
and a row's bytes vary with what the planner reports (a MAX-MIN run's 200 rows on a MovingAI map
took up to 4.3 KB where a 20x20 run's take 1.5 KB: full-precision costs, noisy counts), so a
trace whose 200 rows encode above it is thinned again, to fewer rows by the same rule, until it
fits or only the rows that change the best and the ends are left. That keeps a stored colony
trial within 4 KB (issue 23) whatever the map; `trace_rows = 0` keeps every row and every byte.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

# Rows a trial's trace keeps by default: the paper's 200-iteration runs keep every row.
DEFAULT_TRACE_ROWS = 200
ALL_ROWS = 0  # `trace_rows = 0`: every row, as the planner reported it
FEWEST_ROWS = 2  # a bound keeps the first row and the last at least
# The stats key of a thinned trial (absent when every row is stored): the rows the planner
# reported. The harness's, written over a planner's counter of the same name.
REPORTED_ROWS = "trace_rows_reported"
# The columns whose every change is kept: the best cost so far, and the best path's length the
# report draws where a planner records it (antbench.results.reader.LengthCurve).
CURVE_COLUMNS = ("best_cost", "best_length")
# The most bytes a bounded trace's blob takes: a colony trial's path, stats, metrics and key take
# about 0.6-1 KB beside it on a 512x512 map, and a trial is to stay within 4 KB (issue 23).
TRACE_BYTES = 3_000


def _changed(values: np.ndarray) -> np.ndarray:
    """Rows whose value differs, bit for bit, from the row before (row 0 included)."""
    flat = np.ascontiguousarray(values, dtype=np.float64).reshape(len(values), -1)
    bits = flat.view(np.uint64)
    out = np.ones(len(values), dtype=bool)
    out[1:] = np.any(bits[1:] != bits[:-1], axis=1)
    return out


def kept_rows(columns: Mapping[str, np.ndarray], limit: int) -> np.ndarray | None:
    """The indices (increasing) of the rows a trace bounded to `limit` rows keeps, or None when
    it keeps every row (`limit` 0, a trace within it, or columns of unequal lengths, which are
    no table of rows to thin)."""
    lengths = {len(np.asarray(values)) for values in columns.values()}
    if limit == ALL_ROWS or len(lengths) != 1:
        return None
    (rows,) = lengths
    if rows <= limit:
        return None
    kept = np.zeros(rows, dtype=bool)
    kept[[0, rows - 1]] = True
    for name in CURVE_COLUMNS:
        if name in columns:
            kept |= _changed(np.asarray(columns[name]))
    free = limit - int(kept.sum())
    if free > 0:
        # the smallest stride whose rows, with those kept already, are within the bound: from
        # the one that fits without counting the rows both keep, down while it still fits
        stride = math.ceil(rows / free)
        while stride > 1 and np.count_nonzero(~kept[:: stride - 1]) <= free:
            stride -= 1
        kept[::stride] = True
    return np.flatnonzero(kept)


def thinned(
    columns: Mapping[str, np.ndarray], limit: int
) -> tuple[dict[str, np.ndarray], int | None]:
    """(the trace's columns bounded to `limit` rows, the rows the planner reported when some
    were dropped, else None)."""
    rows = kept_rows(columns, limit)
    if rows is None:
        return dict(columns), None
    return _taken(columns, rows), len(next(iter(columns.values())))


def _taken(columns: Mapping[str, np.ndarray], rows: np.ndarray) -> dict[str, np.ndarray]:
    """The trace's rows `rows`, every column."""
    return {name: np.asarray(values)[rows] for name, values in columns.items()}


def stored_trace(columns: Mapping[str, np.ndarray], limit: int) -> tuple[bytes, int | None]:
    """(the blob the harness stores for this trace, the rows the planner reported when some
    were dropped, else None): bounded to `limit` rows, then, for a bounded trace, to TRACE_BYTES
    by fewer rows (see the module's docstring). The same trace gives the same blob."""
    from antbench.results.arrays import encode_trace

    trace, reported = thinned(columns, limit)
    blob = encode_trace(trace)
    if limit == ALL_ROWS:
        return blob, reported
    total = len(next(iter(columns.values()), ()))
    kept = len(next(iter(trace.values()), ()))
    while len(blob) > TRACE_BYTES and kept > FEWEST_ROWS:
        fewer = max(FEWEST_ROWS, min(kept - 1, math.floor(kept * TRACE_BYTES / len(blob))))
        rows = kept_rows(columns, fewer)
        if rows is None or len(rows) >= kept:  # only the improvements and the ends are left
            break
        blob, kept, reported = encode_trace(_taken(columns, rows)), len(rows), total
    return blob, reported
