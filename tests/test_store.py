"""The results store: the documented schema, one row per trial key, consistent after interrupts."""

from __future__ import annotations

import json
import re
import sqlite3
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent / "plugins"))
from harness_support import OPEN_MAP, WALL_MAP, parse_trusted, use_plugins

from antbench.benchmarks.execute import run_trial
from antbench.results.errors import StoreError
from antbench.results.schema import SCHEMA_VERSION
from antbench.results.store import ResultStore

use_plugins()
DOC = Path(__file__).resolve().parents[1] / "docs" / "results-schema.md"
SUITE = (
    'name = "s"\nseeds = 2\n' + WALL_MAP + OPEN_MAP + '[[planners]]\nplanner = "misbehaving:Good"\n'
)
ENV = {
    "antbench_version": "0",
    "versions": {"numpy": "x"},
    "python": "3",
    "host": "h",
    "cpu": "c",
    "git_commit": None,
}


def documented_columns() -> dict[str, set[str]]:
    """Table -> column names, read from the `## `table`` sections of docs/results-schema.md."""
    tables: dict[str, set[str]] = {}
    current = None
    for line in DOC.read_text().splitlines():
        heading = re.match(r"## `(\w+)`", line)
        if heading:
            current = tables.setdefault(heading.group(1), set())
        elif line.startswith("## "):  # a section that is no table's ("## Size")
            current = None
        elif current is not None and line.startswith("| ") and not line.startswith("| ---"):
            cell = line.split("|")[1].strip()
            if cell != "column":
                current.update(c.strip() for c in cell.split(","))
    return tables


def test_store_has_every_documented_column(tmp_path):
    documented = documented_columns()
    assert {"meta", "suite_runs", "maps", "problems", "trials", "metrics", "trial_metrics"} <= set(
        documented
    )
    with ResultStore(tmp_path / "r.db") as store:
        for table, columns in documented.items():
            have = {r[1] for r in store.conn.execute(f"PRAGMA table_info({table})")}
            assert columns <= have, (table, columns - have)
        assert store.conn.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
        version = store.conn.execute("SELECT value FROM meta WHERE key='schema_version'")
        assert version.fetchone()[0] == str(SCHEMA_VERSION)


def test_rows_are_written_once_and_maps_round_trip(tmp_path):
    suite = parse_trusted(SUITE)
    trials = suite.trials()
    path = tmp_path / "r.db"
    with ResultStore(path) as store:
        run_id = store.begin_run(
            suite, ENV, backend="local", workers=1, planned=len(trials), skipped=0
        )
        rows = [run_trial(t) for t in trials]
        assert all(store.add_trial(run_id, row) for row in rows)
        with pytest.raises(
            StoreError, match=f"trial {rows[0]['trial_key'][:12]} .* stored already"
        ):
            store.add_trial(run_id, rows[0])  # the same key again: an error, never a silent drop
        assert store.trial_count() == len(trials)
        assert store.trial_keys() == {t.key for t in trials}
        store.end_run(run_id, "finished")
    conn = sqlite3.connect(path)
    for suite_map in suite.maps:
        h, w, blob = conn.execute(
            "SELECT height, width, blocked FROM maps WHERE map_key = ?", (suite_map.grid.key,)
        ).fetchone()
        cells = np.unpackbits(np.frombuffer(blob, dtype=np.uint8), count=h * w).reshape(h, w)
        assert np.array_equal(cells.astype(bool), suite_map.grid.blocked)
    problems = conn.execute("SELECT name, optimal_cost, optimal_source FROM problems").fetchall()
    assert [(n, pytest.approx(c), s) for n, c, s in sorted(problems)] == [
        ("open", 4 + 3 * 2**0.5, "dijkstra"),  # 3 diagonal and 4 straight moves
        ("wall", 7.0, "dijkstra"),
    ]
    status, ended = conn.execute("SELECT status, ended_at FROM suite_runs").fetchone()
    assert status == "finished" and ended
    assert conn.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    orphans = conn.execute(
        "SELECT COUNT(*) FROM trials t LEFT JOIN problems p USING (problem_key) "
        "WHERE p.problem_key IS NULL"
    ).fetchone()[0]
    assert orphans == 0


def test_only_a_crash_of_the_cluster_is_superseded_and_its_row_is_kept(tmp_path):
    """`supersede_trial` writes a trial run again over its stored crash of the infrastructure,
    moving the old row and its metrics to `superseded_trials` in one transaction; over a result,
    or over a crash of the planner's own, it is an error and the stored row stays."""
    from antbench.benchmarks.distributed import infrastructure_row
    from antbench.benchmarks.execute import CRASHED, failure_row

    suite = parse_trusted(SUITE.replace("misbehaving:Good", "misbehaving:SeededGood"))
    lost, planner_crash, result = suite.trials()[:3]
    with ResultStore(tmp_path / "r.db") as store:
        first = store.begin_run(suite, ENV, backend="dask", workers=1, planned=3, skipped=0)
        store.add_trial(first, infrastructure_row(lost, RuntimeError("KilledWorker")))
        store.add_trial(first, failure_row(planner_crash, CRASHED, "worker process killed"))
        store.add_trial(first, run_trial(result))
        assert store.infrastructure_crashes() == {lost.key}
        second = store.begin_run(suite, ENV, backend="dask", workers=1, planned=3, skipped=2)
        for trial in (planner_crash, result):
            with pytest.raises(StoreError, match=f"{trial.key[:12]} .* not stored as a crash of"):
                store.supersede_trial(second, run_trial(trial))
        again = run_trial(lost)
        store.supersede_trial(second, again)
        assert store.infrastructure_crashes() == set()
        conn = store.conn
        ((status, run_id),) = conn.execute(
            "SELECT status, run_id FROM trials WHERE trial_key = ?", (lost.key,)
        ).fetchall()
        assert (status, run_id) == (again["status"], second)
        stored = dict(
            conn.execute("SELECT metric, value FROM trial_metrics WHERE trial_key = ?", (lost.key,))
        )
        assert stored == pytest.approx(again["metrics"])
        ((key, by, row_json, metrics_json),) = conn.execute(
            "SELECT trial_key, superseded_by_run, row_json, metrics_json FROM superseded_trials"
        ).fetchall()
        old = json.loads(row_json)
        assert (key, by, old["run_id"], old["status"]) == (lost.key, second, first, "crashed")
        assert old["error"] == "dask task failed: RuntimeError('KilledWorker')"
        assert set(json.loads(metrics_json)) <= {"runtime_s", "setup_s"}
        assert store.trial_count() == 3
        assert conn.execute("SELECT COUNT(*) FROM superseded_trials").fetchone()[0] == 1


def test_a_second_run_adds_a_run_row_but_no_map_twice(tmp_path):
    suite = parse_trusted(SUITE)
    with ResultStore(tmp_path / "r.db") as store:
        first = store.begin_run(suite, ENV, backend="local", workers=1, planned=4, skipped=0)
        second = store.begin_run(suite, ENV, backend="local", workers=1, planned=4, skipped=4)
        assert second == first + 1
        assert store.conn.execute("SELECT COUNT(*) FROM maps").fetchone()[0] == 2
        assert store.conn.execute("SELECT COUNT(*) FROM problems").fetchone()[0] == 2


def test_foreign_files_are_refused(tmp_path):
    other = tmp_path / "other.db"
    sqlite3.connect(other).execute("CREATE TABLE x (a)").connection.commit()
    with pytest.raises(StoreError, match="not an antbench results store"):
        ResultStore(other)
    junk = tmp_path / "junk.db"
    junk.write_bytes(b"this is not sqlite" * 100)
    with pytest.raises(StoreError, match="not an SQLite results file"):
        ResultStore(junk)
    newer = tmp_path / "newer.db"
    ResultStore(newer).close()
    conn = sqlite3.connect(newer)
    conn.execute("UPDATE meta SET value = '99' WHERE key = 'schema_version'")
    conn.commit()
    conn.close()
    with pytest.raises(StoreError, match="version 99"):
        ResultStore(newer)


def test_the_schema_page_gives_the_version_the_code_writes():
    page = Path(__file__).resolve().parent.parent / "docs" / "results-schema.md"
    title = page.read_text().splitlines()[0]
    assert title == f"# Results store schema (SQLite, `schema_version` {SCHEMA_VERSION})"
