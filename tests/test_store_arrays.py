"""The compact store (schema 7): paths and traces as binary arrays (layout 4), exact but a
trace's wall times (to `TICK_S`); version-2, -3 (layout 1), -4 (one `trials` table), -5
(layout 2) and -6 (layout 3) stores still read the same; a resume into one is refused in one
line."""

from __future__ import annotations

import hashlib
import json
import lzma
import sqlite3
import zlib
from pathlib import Path

import numpy as np
import pytest

from antbench.maps.grid import MotionModel
from antbench.planners import registry
from antbench.planners.aco.engine import EXTRA_SERIES, RESOLUTIONS
from antbench.planners.api import Budget, Problem, Trace
from antbench.planners.testing import random_map
from antbench.results import arrays
from antbench.results.arrays import (
    DECIMALS,
    DTYPES,
    FILTERS,
    MAGIC,
    MAGIC_1,
    MAGIC_2,
    MAGIC_3,
    NAMES,
    RATIO_LIMIT,
    TICK_S,
    TIMED,
    decode_arrays,
    decode_path,
    decode_trace,
    encode_arrays,
    encode_path,
    encode_trace,
)
from antbench.results.errors import StoreError
from antbench.results.reader import load_results
from antbench.results.store import ResultStore
from antbench.results.table import read_table
from tests.report_fixtures import default_like_trials, write_store


def _same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


@pytest.mark.parametrize("seed", range(20))
def test_every_array_comes_back_bit_for_bit(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(0, 300))
    walk = np.cumsum(rng.random(n))
    columns = {
        "iteration": np.arange(1, n + 1, dtype=np.int64),
        "seconds": walk * 1e-3,
        "cost": np.where(rng.random(n) < 0.2, np.inf, rng.normal(size=n) * 40),
        "counts": np.round(rng.random(n) * 1e6),
        "signs": np.where(rng.random(n) < 0.5, -0.0, 0.0),
        "nan": np.where(rng.random(n) < 0.5, np.nan, 1.5),
        "huge": rng.integers(-(2**62), 2**62, size=n, dtype=np.int64),
        "small": rng.integers(0, 255, size=n).astype(np.uint8),
        "single": rng.random(n).astype(np.float32),
        "grid": rng.random((n, 2)),
        "flags": rng.random(n) < 0.5,
    }
    back = decode_arrays(encode_arrays(columns))
    assert list(back) == list(columns)
    for name, values in columns.items():
        assert _same_bits(back[name], values), name
    some = decode_arrays(encode_arrays(columns), {"seconds", "grid", "absent"})
    assert list(some) == ["seconds", "grid"]
    assert all(_same_bits(some[name], columns[name]) for name in some)


def test_a_timed_column_keeps_its_values_to_the_tick_and_every_other_exactly():
    rng = np.random.default_rng(3)
    seconds = np.cumsum(rng.random(200) * 1e-3) + 12.345
    columns = {"iteration": np.arange(1, 201), "seconds": seconds, "best_cost": seconds * 3}
    back = decode_trace(encode_trace(columns))
    assert back["seconds"].dtype == np.float64
    assert np.max(np.abs(back["seconds"] - seconds)) <= TICK_S / 2 * (1 + 1e-6)
    assert _same_bits(back["best_cost"], columns["best_cost"])
    assert _same_bits(back["iteration"], columns["iteration"])
    # a timing that is not finite is kept exactly, and a column is never derived from a timing
    odd = {"seconds": np.array([0.5, np.nan, np.inf]), "copy": np.array([0.5, np.nan, np.inf])}
    assert all(_same_bits(decode_trace(encode_trace(odd))[n], v) for n, v in odd.items())


def test_a_large_blob_is_zlib_and_reads_back_the_same():
    rng = np.random.default_rng(8)
    n = 300_000
    columns = {
        "iteration": np.arange(1, n + 1),
        "noise": rng.random(n),
        "counts": np.round(rng.random(n) * 9),
    }
    blob = encode_arrays(columns)
    assert blob[:5] == b"ABA4Z"
    back = decode_arrays(blob)
    assert all(_same_bits(back[name], values) for name, values in columns.items())


def test_derived_columns_are_stored_once_and_come_back_bit_for_bit():
    rng = np.random.default_rng(5)
    best = rng.normal(size=300) * 10
    columns = {"iteration_best": best, "best": np.minimum.accumulate(best), "again": best.copy()}
    blob = encode_arrays(columns)
    assert len(blob) < len(encode_arrays({"iteration_best": best})) + 60
    back = decode_arrays(blob)
    assert all(_same_bits(back[n], v) for n, v in columns.items())
    assert list(decode_arrays(blob, {"best"})) == ["best"]


def test_ratios_come_back_bit_for_bit_and_take_few_bytes():
    rng = np.random.default_rng(11)
    cells = np.repeat(rng.integers(20, 400, size=8), 25)  # a path's length, kept for a while
    counts = cells * 2 + rng.integers(0, 3 * 20, size=200)
    branching = counts / cells
    branching[:3] = np.nan  # no path yet
    share = rng.integers(0, 26, size=200) / 25
    odd = np.array([np.inf, -np.inf, np.nan, -2.5, 1 / 3, 65535 / 65536, 0.0])
    columns = {"branching": branching, "share": share, "odd": odd}
    blob = encode_arrays(columns)
    back = decode_arrays(blob)
    assert all(_same_bits(back[n], v) for n, v in columns.items())
    # stored as integers: far below the bytes of 200 values with full mantissas
    noise = len(encode_arrays({"noise": rng.random(200)}))
    assert all(len(encode_arrays({n: columns[n]})) < noise / 3 for n in ("branching", "share"))
    # what no small fraction gives back is kept as it is: -0.0, a NaN of another payload, a
    # denominator above the limit, a value past it
    other_nan = np.array([0x7FF8000000000001], np.uint64).view(np.float64)
    for values in (
        np.array([0.5, -0.0, 0.25]),
        np.concatenate([share[:5], other_nan]),
        np.array([1.0, 1 / (RATIO_LIMIT + 1), 0.5]),
        np.array([RATIO_LIMIT + 0.5, 0.5, 0.25]),
    ):
        assert _same_bits(decode_arrays(encode_arrays({"v": values}))["v"], values)


def test_repeated_values_come_back_bit_for_bit():
    rng = np.random.default_rng(12)
    costs = 30 + rng.integers(0, 20, size=40) + rng.integers(0, 20, size=40) * np.sqrt(2)
    columns = {
        "best": np.minimum.accumulate(rng.choice(costs, size=300))[::-1].copy(),
        "found": rng.choice(np.append(costs, [np.inf, -0.0, 0.0, np.nan]), size=300),
    }
    blob = encode_arrays(columns)
    back = decode_arrays(blob)
    assert all(_same_bits(back[n], v) for n, v in columns.items())
    assert len(blob) < 2 * 8 * 44 + 300


def _code_of(values: np.ndarray) -> str:
    return arrays._encoded(np.ascontiguousarray(values), [], False)[0]


def test_decimals_come_back_bit_for_bit_nan_and_infinities_included():
    """A column rounded to k <= DECIMALS decimals is stored as k and whole numbers: far fewer
    bytes than its float64, every value (NaN, +-inf) back bit for bit."""
    rng = np.random.default_rng(21)
    entropy = np.round(np.cumsum(rng.normal(size=600)) * 1e-3 + 0.7, 4)
    entropy[:40] = np.nan  # no path yet
    cost = np.round(400 + np.cumsum(rng.normal(size=600)), 3)
    cost[[5, 9]] = np.inf, -np.inf
    fine = np.round(rng.random(600) * 100, 5)  # five decimals: no ratio of a small denominator
    columns = {"stagnation": entropy, "mean_ant_cost": cost, "fine": fine}
    blob = encode_arrays(columns)
    back = decode_arrays(blob)
    assert all(_same_bits(back[n], v) for n, v in columns.items())
    assert _code_of(fine) == "decimal"
    raw = len(encode_arrays({n: np.nextafter(v, np.inf) for n, v in columns.items()}))
    assert len(blob) < raw / 2
    for values in (np.array([np.nan, 0.5, 0.25]), np.round(rng.random(50), DECIMALS)):
        assert _same_bits(decode_arrays(encode_arrays({"v": values}))["v"], values)


def test_values_that_are_not_rounded_fall_back_to_the_other_codes():
    """No k <= DECIMALS gives them back (full mantissas, more decimals, -0.0, a NaN of other
    bits, a magnitude whose whole number is no exact integer): another code, bit for bit."""
    rng = np.random.default_rng(22)
    other_nan = np.array([0x7FF8000000000001], np.uint64).view(np.float64)[0]
    for values in (
        rng.random(200),
        np.round(rng.random(200), DECIMALS + 1),
        np.array([0.5, -0.0, 0.25] * 20),
        np.array([0.5, other_nan, 0.25] * 20),
        np.array([2.0**53 / 10**DECIMALS + 0.5, 0.25] * 20),
    ):
        assert _code_of(values) != "decimal"
        assert _same_bits(decode_arrays(encode_arrays({"v": values}))["v"], values)


def test_the_colony_reports_its_diagnostics_to_their_declared_resolution():
    """stagnation to 1e-4, mean_ant_cost to 1e-3 (RESOLUTIONS), stored as decimals; the best
    cost and the lengths keep every bit (no rounding)."""
    planner = registry.make("aco-mmas")
    result = planner.solve(_problem(0), Budget(iterations=60, seconds=5.0), 0)
    extra = result.trace.extra
    for name, decimals in RESOLUTIONS.items():
        values = extra[name]
        assert np.isfinite(values).any()
        assert values.tobytes() == np.round(values, decimals).tobytes(), name
        assert _code_of(values) in ("decimal", "ratio", "table", "same"), name
    assert not np.array_equal(np.round(extra["best_length"], 3), extra["best_length"])


def test_every_colony_series_has_a_short_name_in_layout_3():
    """A column's name is an index into `NAMES` when it is there; one not there is spelt out."""
    assert {"iteration", "seconds", "best_cost", *EXTRA_SERIES} <= set(NAMES)
    assert set(Trace().columns()) <= set(NAMES)
    values = np.arange(50.0)
    short, spelt = (len(encode_arrays({name: values})) for name in ("branching", "a_new_series"))
    assert spelt >= short + len("a_new_series")
    assert list(decode_arrays(encode_arrays({"a_new_series": values}))) == ["a_new_series"]


@pytest.mark.parametrize(("layout", "magic"), [(2, MAGIC_2), (3, MAGIC_3)])
def test_a_layout_2_or_3_blob_reads_as_that_version_read_it(layout, magic):
    """A colony trace a schema-5 store held (codes ticks, int, int-delta, xor, plain, same and
    cummin) and the same columns as schema 6 wrote them (ratio and table too) read as the
    versions that wrote them (main at 13542e5 and 0c134fc) read them."""
    golden_file = Path(__file__).parent / "golden" / f"layout-{layout}-trace.json"
    golden = json.loads(golden_file.read_text())
    blob = bytes.fromhex(golden["blob"])
    assert blob.startswith(magic)
    back = decode_trace(blob)
    assert list(back) == list(golden["columns"])
    for name, (dtype, shape, digest) in golden["columns"].items():
        values = back[name]
        assert (values.dtype.str, list(values.shape)) == (dtype, shape), name
        assert hashlib.sha256(values.tobytes()).hexdigest() == digest, name


def _problem(seed: int) -> Problem:
    grid = random_map(MotionModel(connectivity=8, corner_cutting=False), 0.2, 16)
    free = np.argwhere(~grid.blocked)
    return Problem(grid, tuple(int(v) for v in free[0]), tuple(int(v) for v in free[-1]))


@pytest.mark.parametrize("name", sorted(registry.available()))
def test_every_series_of_every_installed_planner_reads_back_as_written(name):
    """What each planner's trials hand the store (its trace's columns and its path) comes back
    bit for bit, but the trace's wall times, which come back to the tick."""
    planner = registry.make(name)
    for seed in range(3):
        result = planner.solve(_problem(seed), Budget(iterations=30, seconds=0.5), seed)
        columns = result.trace.columns()
        back = decode_trace(encode_trace(columns))
        assert list(back) == list(columns)
        for series, values in columns.items():
            if series in TIMED:
                assert back[series].dtype == values.dtype and back[series].shape == values.shape
                assert np.all(np.abs(back[series] - values) <= TICK_S / 2 * (1 + 1e-6)), series
            else:
                assert _same_bits(back[series], values), series
        if result.path is not None:
            path = np.asarray(result.path, dtype=np.float64).reshape(-1, 2)
            assert _same_bits(decode_path(encode_path(path)), path)


def test_paths_and_traces_round_trip():
    path = np.array([[0, 0], [1, 1], [2.5, 3.25], [np.nan, 4]])
    assert _same_bits(decode_path(encode_path(path)), path)
    assert decode_path(None).shape == (0, 2)
    assert decode_trace(None) == {}


def test_bytes_it_did_not_write_are_a_value_error():
    blobs = (
        b"junk", zlib.compress(b"no header"), zlib.compress(b"ABA1\x00"), b"ABA2junk", b"ABA3junk",
        b"ABA4junk",
    )  # fmt: skip
    cut = encode_arrays({"a": np.arange(100.0) ** 1.5})
    for blob in (*blobs, cut[:-8], b"ABA4X" + cut[5:]):
        with pytest.raises(ValueError, match="not a stored array blob"):
            decode_arrays(blob)
    # layout 3 and 4 headers that promise more than they hold: a name, a code, a part past the
    # end; a decimal code in layout 3, which has none
    decimal = _one_column_body(np.round(np.linspace(0, 1, 40), 2))
    for magic, body in (
        *((m, b) for m in (MAGIC_3, MAGIC) for b in (b"\x05\x01\x00\x10", _body_cut_short())),
        (MAGIC_3, b"\x06\x01\x02\x00\x01\x03\x63"),
        (MAGIC, b"\x06\x01\x02\x00\x01\x03\x63"),
        (MAGIC_3, decimal),
        (MAGIC, decimal.replace(b"\x09\x02", b"\x09\x07", 1)),  # more than DECIMALS decimals
    ):
        blob = magic + b"L" + lzma.compress(body, format=lzma.FORMAT_RAW, filters=FILTERS)
        with pytest.raises(ValueError, match="stored array blob cut short or unknown in column"):
            decode_arrays(blob)
    assert decode_arrays(
        MAGIC + b"L" + lzma.compress(decimal, format=lzma.FORMAT_RAW, filters=FILTERS)
    )


def _one_column_body(values: np.ndarray) -> bytes:
    """The uncompressed body of a one-column blob as this version writes it."""
    return lzma.decompress(
        encode_arrays({"x": values})[5:], format=lzma.FORMAT_RAW, filters=FILTERS
    )


def _body_cut_short() -> bytes:
    """The uncompressed body of a one-column layout-3 blob, less its last stored byte."""
    blob = encode_arrays({"iteration": np.arange(1, 40)})
    return lzma.decompress(blob[5:], format=lzma.FORMAT_RAW, filters=FILTERS)[:-1]


# version 4's `trials` table, as that version created it
_TRIALS_4 = """CREATE TABLE trials (
    trial_key TEXT NOT NULL UNIQUE,
    run_id INTEGER REFERENCES suite_runs(run_id),
    suite_name TEXT, problem_key TEXT REFERENCES problems(problem_key),
    map_key TEXT REFERENCES maps(map_key),
    planner_label TEXT, planner_name TEXT, params_json TEXT, seed INTEGER,
    budget_iterations INTEGER, budget_seconds REAL, timeout_s REAL, memory_mb REAL,
    status TEXT, success INTEGER, valid INTEGER, invalid_reason TEXT, error TEXT,
    path BLOB, trace BLOB, stats_json TEXT, provenance_json TEXT,
    worker TEXT, finished_at TEXT, peak_rss_since TEXT, postprocess TEXT,
    trial_id INTEGER PRIMARY KEY
)"""


def _as_version_4(source, target) -> None:
    """`source` (written by this schema) rewritten as a version-4 store held it: `trials`,
    `trial_seeds` and `trial_values` tables with every column in their rows, `trial_metrics` a
    view over them."""
    target.write_bytes(source.read_bytes())
    with sqlite3.connect(target) as conn:
        conn.execute("CREATE TEMP TABLE kept AS SELECT * FROM trials")
        conn.execute("CREATE TEMP TABLE kept_seeds AS SELECT * FROM trial_seeds")
        conn.execute("CREATE TEMP TABLE kept_values AS SELECT * FROM trial_values")
        for view in (
            "trials_wide", "trials_by_seed", "trial_metrics", "trials", "trial_seeds",
            "trial_values",
        ):  # fmt: skip
            conn.execute(f"DROP VIEW IF EXISTS {view}")
        for table in (
            "trial_rows", "trial_configs", "problem_ids", "stats_layouts", "trial_seed_rows",
            "metric_rows", "trial_value_rows",
        ):  # fmt: skip
            conn.execute(f"DROP TABLE {table}")
        conn.execute(_TRIALS_4)
        conn.execute("INSERT INTO trials SELECT * FROM kept")
        conn.execute(
            "CREATE TABLE trial_seeds (trial_key TEXT NOT NULL, seed INTEGER NOT NULL, "
            "PRIMARY KEY (trial_key, seed)) WITHOUT ROWID"
        )
        conn.execute("INSERT INTO trial_seeds SELECT * FROM kept_seeds")
        conn.execute(
            "CREATE TABLE trial_values (trial_id INTEGER NOT NULL, metric_id INTEGER NOT NULL, "
            "value REAL NOT NULL, PRIMARY KEY (trial_id, metric_id)) WITHOUT ROWID"
        )
        conn.execute("INSERT INTO trial_values SELECT * FROM kept_values")
        conn.execute(
            "CREATE VIEW trial_metrics AS SELECT t.trial_key AS trial_key, i.name AS metric, "
            "v.value AS value FROM trial_values v JOIN trials t ON t.trial_id = v.trial_id "
            "JOIN metric_ids i ON i.metric_id = v.metric_id"
        )
        conn.execute("UPDATE meta SET value = '4' WHERE key = 'schema_version'")


def _as_version_2(source, target) -> None:
    """`source` (written by this schema) rewritten as a version-2 store held it: the path and
    trace as JSON text (null for inf and NaN), no binary columns."""
    _as_version_4(source, target)
    with sqlite3.connect(target) as conn:
        conn.execute("ALTER TABLE trials ADD COLUMN path_json TEXT")
        conn.execute("ALTER TABLE trials ADD COLUMN trace_json TEXT")
        for key, path, trace in conn.execute(
            "SELECT trial_key, path, trace FROM trials"
        ).fetchall():
            points = [
                [None if not np.isfinite(v) else float(v) for v in p] for p in decode_path(path)
            ]
            series = {
                name: [None if not np.isfinite(v) else v.item() for v in values]
                for name, values in decode_trace(trace).items()
            }
            conn.execute(
                "UPDATE trials SET path_json = ?, trace_json = ? WHERE trial_key = ?",
                (json.dumps(points), json.dumps(series), key),
            )
        conn.execute("ALTER TABLE trials DROP COLUMN path")
        conn.execute("ALTER TABLE trials DROP COLUMN trace")
        conn.execute("UPDATE meta SET value = '2' WHERE key = 'schema_version'")


def _layout_1(columns) -> bytes:
    """A blob as schema 3 wrote it (layout 1: zlib, every column "plain")."""
    header, parts = [], []
    for name, values in columns.items():
        array = np.ascontiguousarray(values)
        header.append([name, array.dtype.str, list(array.shape), "plain"])
        raw = array.view(np.uint8).reshape(-1, array.dtype.itemsize)
        parts.append(raw.T.tobytes())
    head = json.dumps(header).encode()
    return zlib.compress(MAGIC_1 + len(head).to_bytes(4, "little") + head + b"".join(parts))


def _layout_2(columns) -> bytes:
    """A blob as schema 4 and 5 wrote it (layout 2: a JSON header, LZMA2; every column
    "plain")."""
    header, parts = [], []
    for name, values in columns.items():
        array = np.ascontiguousarray(values)
        header.append([name, array.dtype.str, list(array.shape), "plain", None])
        parts.append(array.view(np.uint8).reshape(-1, array.dtype.itemsize).T.tobytes())
    head = json.dumps(header).encode()
    body = len(head).to_bytes(4, "little") + head + b"".join(parts)
    return MAGIC_2 + b"L" + lzma.compress(body, format=lzma.FORMAT_RAW, filters=FILTERS)


def _with_blobs_as(target, layout, version: str) -> None:
    """Every path and trace blob of the store `target` written again by `layout` (a function
    of the columns), and its schema version set to `version`."""
    with sqlite3.connect(target) as conn:
        rows = conn.execute("SELECT trial_key, path, trace FROM trials").fetchall()
        for key, path, trace in rows:
            conn.execute(
                "UPDATE trials SET path = ?, trace = ? WHERE trial_key = ?",
                (
                    layout(decode_arrays(path)) if path else path,
                    layout(decode_trace(trace)) if trace else trace,
                    key,
                ),
            )
        conn.execute("UPDATE meta SET value = ? WHERE key = 'schema_version'", (version,))


def _as_version_5(source, target) -> None:
    """`source` (written by this schema) rewritten as a version-5 store held it: the same
    tables, its path and trace blobs in layout 2."""
    target.write_bytes(source.read_bytes())
    _with_blobs_as(target, _layout_2, "5")


def _layout_3(columns) -> bytes:
    """A blob as schema 6 wrote it (layout 3: a binary header, LZMA2; every column "plain")."""

    def number(n: int) -> bytes:
        out = bytearray()
        while n >= 0x80:
            out.append(n & 0x7F | 0x80)
            n >>= 7
        return bytes(out + bytes([n]))

    head, parts = bytearray(number(len(columns))), []
    for name, values in columns.items():
        array = np.ascontiguousarray(values)
        dtype = bytes([DTYPES.index(array.dtype.str)])
        head += number(0) + number(len(name)) + name.encode() + dtype + number(array.ndim)
        head += b"".join(number(n) for n in array.shape) + b"\x00"  # "plain"
        head += dtype + number(array.size)
        parts.append(array.view(np.uint8).reshape(-1, array.dtype.itemsize).T.tobytes())
    body = number(len(head)) + bytes(head) + b"".join(parts)
    return MAGIC_3 + b"L" + lzma.compress(body, format=lzma.FORMAT_RAW, filters=FILTERS)


def _as_version_6(source, target) -> None:
    """`source` (written by this schema) rewritten as a version-6 store held it: the same
    tables, its path and trace blobs in layout 3."""
    target.write_bytes(source.read_bytes())
    _with_blobs_as(target, _layout_3, "6")


def _as_version_3(source, target) -> None:
    """`source` (written by this schema) rewritten as a version-3 store held it: its path and
    trace blobs in layout 1."""
    _as_version_4(source, target)
    _with_blobs_as(target, _layout_1, "3")


def test_layout_1_blobs_read_as_written():
    columns = {"iteration": np.arange(1, 5), "seconds": np.array([0.1, 0.2, np.inf, -0.0])}
    back = decode_arrays(_layout_1(columns))
    assert all(_same_bits(back[n], v) for n, v in columns.items())


def test_a_version_4_store_reads_as_the_same_store_in_version_7(tmp_path):
    new = write_store(tmp_path / "new.db", default_like_trials(seeds=3))
    old = tmp_path / "old.db"
    _as_version_4(new, old)
    with sqlite3.connect(old) as conn:
        kinds = dict(conn.execute("SELECT name, type FROM sqlite_master"))
    assert kinds["trials"] == kinds["trial_values"] == kinds["trial_seeds"] == "table"
    assert "trial_rows" not in kinds and "metric_rows" not in kinds
    ours, theirs = load_results(new), load_results(old)
    keys = [t.trial_key for t in ours.trials]
    assert keys == [t.trial_key for t in theirs.trials]
    assert [t.metrics for t in ours.trials] == [t.metrics for t in theirs.trials]
    assert [t.seeds for t in ours.trials] == [t.seeds for t in theirs.trials]
    assert ours.paths(keys).keys() == theirs.paths(keys).keys()
    assert all(ours.details(k) == theirs.details(k) for k in keys)
    table, old_table = read_table(new), read_table(old)
    assert table.names == old_table.names and table.rows == old_table.rows


def _is_layout_1(blob: bytes) -> bool:
    return zlib.decompress(blob).startswith(MAGIC_1)


@pytest.mark.parametrize(
    ("convert", "layout_of"),
    [
        (_as_version_3, _is_layout_1),
        (_as_version_5, lambda blob: blob.startswith(MAGIC_2)),
        (_as_version_6, lambda blob: blob.startswith(MAGIC_3)),
    ],
)
def test_a_version_3_5_or_6_store_reads_as_the_same_store_in_version_7(
    tmp_path, convert, layout_of
):
    """Versions 3, 5 and 6 hold the blobs in layouts 1, 2 and 3."""
    new = write_store(tmp_path / "new.db", default_like_trials(seeds=3))
    old = tmp_path / "old.db"
    convert(new, old)
    with sqlite3.connect(old) as conn:
        traces = [blob for (blob,) in conn.execute("SELECT trace FROM trials") if blob]
    assert traces and all(layout_of(blob) for blob in traces)
    ours, theirs = load_results(new), load_results(old)
    keys = [t.trial_key for t in ours.trials]
    assert keys == [t.trial_key for t in theirs.trials]
    for key, path in ours.paths(keys).items():
        assert _same_bits(theirs.paths([key])[key], path)
    curves, old_curves = ours.length_curves(keys), theirs.length_curves(keys)
    for key, curve in curves.items():
        other = old_curves[key]
        assert _same_bits(curve.iteration, other.iteration)
        assert _same_bits(curve.best_length, other.best_length)
        assert _same_bits(curve.seconds, other.seconds)
    assert all(ours.details(k) == theirs.details(k) for k in keys)
    assert read_table(new).rows == read_table(old).rows


def test_a_version_2_store_reads_as_the_same_store_in_version_7(tmp_path):
    new = write_store(tmp_path / "new.db", default_like_trials(seeds=3))
    old = tmp_path / "old.db"
    _as_version_2(new, old)
    ours, theirs = load_results(new), load_results(old)
    keys = [t.trial_key for t in ours.trials]
    assert keys == [t.trial_key for t in theirs.trials]
    for key, path in ours.paths(keys).items():
        assert np.array_equal(theirs.paths([key])[key], path)
    curves, old_curves = ours.length_curves(keys), theirs.length_curves(keys)
    for key, curve in curves.items():
        other = old_curves[key]
        assert np.array_equal(curve.iteration, other.iteration)
        assert np.array_equal(curve.best_length, other.best_length)
        assert np.allclose(curve.seconds, other.seconds)
    table, old_table = read_table(new), read_table(old)
    assert table.names == old_table.names and table.rows == old_table.rows
    assert "path" not in table.names and "path_json" not in old_table.names


_AS_VERSION = {
    "2": _as_version_2, "3": _as_version_3, "4": _as_version_4, "5": _as_version_5,
    "6": _as_version_6,
}  # fmt: skip


@pytest.mark.parametrize("version", sorted(_AS_VERSION))
def test_a_run_into_an_older_store_is_refused_in_one_line(tmp_path, version):
    new = write_store(tmp_path / "new.db", default_like_trials(seeds=1))
    old = tmp_path / "old.db"
    _AS_VERSION[version](new, old)
    before = read_table(old).rows
    with pytest.raises(StoreError) as refused:
        ResultStore(old)
    message = str(refused.value)
    assert "\n" not in message and f"version {version};" in message
    assert "writes only version 7" in message and "-o NEW.db" in message
    ResultStore.check_existing(tmp_path / "missing.db")  # a new file is fine
    with pytest.raises(StoreError, match="writes only version 7"):
        ResultStore.check_existing(old)  # what `run --resume` asks before it reads its suite
    assert read_table(old).rows == before
