"""The compact store (schema 3): paths and traces as binary arrays, exact; version-2 stores still
read the same; a resume into one is refused in one line."""

from __future__ import annotations

import json
import sqlite3
import zlib

import numpy as np
import pytest

from antbench.results.arrays import (
    decode_arrays,
    decode_path,
    decode_trace,
    encode_arrays,
    encode_path,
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


def test_paths_and_traces_round_trip():
    path = np.array([[0, 0], [1, 1], [2.5, 3.25], [np.nan, 4]])
    assert _same_bits(decode_path(encode_path(path)), path)
    assert decode_path(None).shape == (0, 2)
    assert decode_trace(None) == {}


def test_bytes_it_did_not_write_are_a_value_error():
    for blob in (b"junk", zlib.compress(b"no header"), zlib.compress(b"ABA1\x00")):
        with pytest.raises(ValueError, match="not a stored array blob"):
            decode_arrays(blob)


def _as_version_2(source, target) -> None:
    """`source` (written by this schema) rewritten as a version-2 store held it: the path and
    trace as JSON text (null for inf and NaN), no binary columns."""
    target.write_bytes(source.read_bytes())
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


def test_a_version_2_store_reads_as_the_same_store_in_version_3(tmp_path):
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


def test_a_run_into_a_version_2_store_is_refused_in_one_line(tmp_path):
    new = write_store(tmp_path / "new.db", default_like_trials(seeds=1))
    old = tmp_path / "old.db"
    _as_version_2(new, old)
    before = read_table(old).rows
    with pytest.raises(StoreError) as refused:
        ResultStore(old)
    message = str(refused.value)
    assert "\n" not in message and "version 2" in message and "writes only version 3" in message
    assert "-o NEW.db" in message
    ResultStore.check_existing(tmp_path / "missing.db")  # a new file is fine
    with pytest.raises(StoreError, match="writes only version 3"):
        ResultStore.check_existing(old)  # what `run --resume` asks before it reads its suite
    assert read_table(old).rows == before
