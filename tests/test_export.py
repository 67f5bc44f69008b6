"""Exports: CSV, and OMPL benchmark logs that OMPL's own ompl_benchmark_statistics loads."""

from __future__ import annotations

import csv
import shutil
import sqlite3
import subprocess
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent / "plugins"))
from harness_support import OPEN_MAP, WALL_MAP, parse_trusted, store_suite_run, use_plugins

from antbench.benchmarks.cli import main
from antbench.benchmarks.pool import run_local
from antbench.results.errors import StoreError
from antbench.results.export import export_csv, export_ompl_logs
from antbench.results.store import ResultStore

use_plugins()
SUITE = (
    'name = "exp"\nseeds = 3\ntimeout = 5\n'
    + WALL_MAP
    + OPEN_MAP
    + '[[planners]]\nplanner = "misbehaving:Good"\nlabel = "good"\n'
    + '[[planners]]\nplanner = "misbehaving:WallWalker"\nlabel = "walker"\n'
    + '[[planners]]\nplanner = "misbehaving:Raiser"\nlabel = "raiser"\n'
)


@pytest.fixture(scope="module")
def db(tmp_path_factory) -> Path:
    return store_suite_run(tmp_path_factory.mktemp("export") / "r.db", SUITE, workers=2)


# 2 problems x 3 seeds x 2 seed-dependent labels, and the deterministic "good" once per problem
TRIALS = 2 * 3 * 2 + 2


def test_csv_has_a_row_per_trial_with_names(db, tmp_path):
    out = tmp_path / "r.csv"
    assert export_csv(db, out) == TRIALS
    with open(out, newline="") as handle:
        table = list(csv.DictReader(handle))
    assert len(table) == TRIALS
    assert {
        "map_name",
        "problem_name",
        "optimal_cost",
        "planner_label",
        "seed",
        "status",
        "success",
        "length",
        "gap",
        "runtime_s",
    } <= set(table[0])
    assert "path" not in table[0] and "trace" not in table[0]
    good = [r for r in table if r["planner_label"] == "good"]
    assert {r["problem_name"] for r in good} == {"wall", "open"}
    assert all(r["success"] == "1" and float(r["gap"]) == pytest.approx(0) for r in good)
    assert {r["status"] for r in table if r["planner_label"] == "raiser"} == {"error"}


def test_ompl_benchmark_statistics_loads_the_logs(db, tmp_path):
    logs = export_ompl_logs(db, tmp_path / "logs")
    assert len(logs) == 2  # one experiment per problem
    script = shutil.which("ompl_benchmark_statistics", path=str(Path(sys.executable).parent))
    command = [script] if script else [sys.executable, "-m", "ompl.ompl_benchmark_statistics"]
    arena = tmp_path / "arena.db"
    subprocess.run(
        [*command, *map(str, logs), "-d", str(arena)],
        check=True,
        capture_output=True,
        text=True,
        timeout=120,
    )
    conn = sqlite3.connect(arena)
    assert conn.execute("SELECT COUNT(*) FROM runs").fetchone()[0] == TRIALS
    assert sorted(r[0] for r in conn.execute("SELECT name FROM experiments")) == [
        "exp/open",
        "exp/wall",
    ]
    assert {r[0] for r in conn.execute("SELECT version FROM experiments")} == {"antbench 9.9"}
    names = {r[0] for r in conn.execute("SELECT DISTINCT name FROM plannerConfigs")}
    assert names == {"good", "walker", "raiser"}
    solved = dict(
        conn.execute(
            "SELECT c.name, SUM(r.solved) FROM runs r JOIN plannerConfigs c ON c.id = r.plannerid "
            "GROUP BY c.name"
        ).fetchall()
    )
    # good runs once per problem (it is deterministic); the walker's wall runs are invalid
    assert solved == {"good": 2, "walker": 3, "raiser": 0}
    status = dict(
        conn.execute(
            "SELECT c.name, e.description FROM runs r JOIN plannerConfigs c ON c.id = r.plannerid "
            "JOIN enums e ON e.name = 'status' AND e.value = r.status GROUP BY c.name"
        ).fetchall()
    )
    assert status["raiser"] == "error" and status["good"] == "solved"
    lengths = [
        r[0]
        for r in conn.execute(
            "SELECT r.solution_length FROM runs r JOIN plannerConfigs c ON c.id = r.plannerid "
            "JOIN experiments x ON x.id = r.experimentid "
            "WHERE c.name = 'good' AND x.name = 'exp/wall'"
        )
    ]
    assert lengths == [7.0]  # one run, however many seeds it stands for: no rerun is billed
    assert conn.execute("SELECT COUNT(*) FROM progress").fetchone()[0] == 2  # good's traces
    assert conn.execute("SELECT COUNT(*) FROM bestPlannerConfigs").fetchone()[0] >= 1


def test_export_cli(db, tmp_path, capsys):
    out = tmp_path / "x.csv"
    assert main(["export", str(db), "--format", "csv", "-o", str(out)]) == 0
    assert out.is_file()
    assert main(["export", str(db), "--format", "ompl-log", "-o", str(tmp_path / "logs")]) == 0
    assert len(list((tmp_path / "logs").glob("*.log"))) == 2
    assert main(["export", str(tmp_path / "missing.db")]) == 2
    assert "no such results file" in capsys.readouterr().err
    with pytest.raises(StoreError):
        export_csv(tmp_path / "x.csv", tmp_path / "y.csv")


def test_a_suite_name_with_a_leading_dot_writes_no_hidden_log(tmp_path):
    from antbench.results.export import _safe_name

    assert _safe_name(".hidden-problem") == "hidden-problem"
    assert _safe_name("../..") == "experiment" and _safe_name("a/b") == "a_b"
    path = tmp_path / "dot.db"
    suite = parse_trusted(
        SUITE.replace('name = "exp"', 'name = ".dot"').replace("seeds = 3", "seeds = 1")
    )
    with ResultStore(path) as store:
        run_id = store.begin_run(suite, {}, backend="local", workers=1, planned=6, skipped=0)
        run_local(suite.trials(), lambda row: store.add_trial(run_id, row), workers=1)
    files = export_ompl_logs(path, tmp_path / "logs")
    assert files and not any(f.name.startswith(".") for f in files)
    assert sorted(f.name for f in (tmp_path / "logs").iterdir()) == sorted(f.name for f in files)


# -- one table for every tabular export (antbench.results.table) ---------------------------------
def test_every_parameter_has_its_column_beside_params_json(db, tmp_path):
    import json

    out = tmp_path / "r.csv"
    export_csv(db, out)
    with open(out, newline="") as handle:
        header = next(csv.reader(handle))
        handle.seek(0)
        table = list(csv.DictReader(handle))
    params = {name for row in table for name in json.loads(row["params_json"])}
    assert params  # the test planners have parameters (delay, ...)
    at = header.index("params_json")
    assert header[at + 1 : at + 1 + len(params)] == sorted(f"param.{n}" for n in params)
    for row in table:
        own = json.loads(row["params_json"])
        for name in params:
            expected = "" if own.get(name) is None else str(own[name])
            assert row[f"param.{name}"] == expected, (row["planner_label"], name)


def test_the_data_dictionary_explains_every_column_with_its_unit(db, tmp_path):
    from antbench.results.table import FRACTION_UNIT, dictionary_path

    out = tmp_path / "r.csv"
    export_csv(db, out)
    with open(out, newline="") as handle:
        header = next(csv.reader(handle))
    path = dictionary_path(out)
    assert path == tmp_path / "r.columns.csv"
    with open(path, newline="") as handle:
        entries = {row["column"]: row for row in csv.DictReader(handle)}
    assert list(entries) == header  # every column, in the export's order
    assert all(entry["meaning"].strip() and entry["kind"] for entry in entries.values())
    assert entries["gap"]["unit"] == FRACTION_UNIT and "percentage" in FRACTION_UNIT
    assert entries["length"]["unit"] == "cells" and entries["runtime_s"]["unit"] == "s"
    assert entries["turns"]["unit"] == "count" and entries["turns"]["kind"] == "integer"
    # the columns that look like duplicates say how they differ
    assert "measured_length" in entries["length"]["meaning"]
    assert "valid or not" in entries["measured_length"]["meaning"]
    assert "the same as `gap` for a grid planner" in entries["gap_grid"]["meaning"]
    assert "any-angle" in entries["gap"]["meaning"]
    # and the metrics' wording is the store's own declaration: one source
    from antbench.results.connection import connect_checked
    from antbench.results.reader import declared_metrics

    conn = connect_checked(db)
    declared = declared_metrics(conn)
    conn.close()
    for name, metric in declared.items():
        assert metric.description in entries[name]["meaning"]


def test_a_column_a_newer_writer_added_is_exported_and_described(db, tmp_path):
    copy = tmp_path / "newer.db"
    shutil.copyfile(db, copy)
    with sqlite3.connect(copy) as conn:
        # schema 5: `trials` is a view of `trial_rows`; the newer writer adds the column to both
        (view,) = conn.execute("SELECT sql FROM sqlite_master WHERE name = 'trials'").fetchone()
        conn.execute("ALTER TABLE trial_rows ADD COLUMN energy_j REAL")
        conn.execute("UPDATE trial_rows SET energy_j = 1.5")
        conn.execute("DROP VIEW trials")
        conn.execute(
            view.replace(" FROM trial_rows r", ", r.energy_j AS energy_j FROM trial_rows r")
        )
    from antbench.results.table import read_table

    table = read_table(copy)
    (column,) = [c for c in table.columns if c.name == "energy_j"]
    assert column.kind == "real" and "docs/results-schema.md" in column.meaning
    assert {r["energy_j"] for r in table.records()} == {1.5}


def test_parquet_holds_the_csv_table_with_each_columns_meaning(db, tmp_path):
    pq = pytest.importorskip("pyarrow.parquet")
    from antbench.results.export import export_parquet
    from antbench.results.table import dictionary_path, read_table

    out = tmp_path / "r.parquet"
    assert export_parquet(db, out) == TRIALS
    table = read_table(db)
    stored = pq.read_table(out)
    assert stored.column_names == table.names
    assert stored.to_pylist() == list(table.records())
    gap = stored.schema.field("gap").metadata
    assert b"percentage" in gap[b"unit"] and gap[b"kind"] == b"real"
    assert dictionary_path(out).is_file()


def test_parquet_without_pyarrow_names_the_extra(db, tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "pyarrow", None)  # `import pyarrow` raises ImportError
    out = tmp_path / "r.parquet"
    assert main(["export", str(db), "--format", "parquet", "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert "pip install 'antbench[parquet]'" in err and len(err.strip().splitlines()) == 1
    assert not out.exists()
