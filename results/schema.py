"""The results store's schema (docs/results-schema.md), shared by its writer and its readers.

Light on purpose: the report and the exports read it without importing the harness.
"""

from __future__ import annotations

import sqlite3
from pathlib import Path
from typing import Any

from antbench.results import metric_layout
from antbench.results.trial_layout import trials_sql

# The schema version this antbench writes; `meta` stores it as text (`STORED_VERSION`), as every
# meta value. Version 3 stores a trial's path and trace as compressed binary arrays (`path`,
# `trace`; `antbench.results.arrays`) where version 2 held JSON text (`path_json`, `trace_json`),
# and its metric values by integer ids (`trial_values`; `trial_metrics` is a view of them, which
# reads and writes as the version-2 table did) where version 2 repeated the 64-character trial
# key and the metric's name in every row. Version 4 writes those arrays in layout 2 (narrower
# integers, derived columns stored once, LZMA2; a trace's wall times to 0.1 us) where version 3
# wrote layout 1; the tables are the same. Version 5 keeps what the trials of a label share
# (parameters, provenance, budgets, counter names) and the problem keys once, each trial
# referring to them (`trial_rows`, `antbench.results.trial_layout`); `trials` is a view of
# version 4's columns, written through its triggers; a trial's metric values are one row of
# `metric_rows` (`antbench.results.metric_layout`), `trial_values` a view of them; pages of
# `PAGE_SIZE` bytes. Version 6 has version 5's tables and writes the path and trace blobs in
# layout 3 (a binary header, a trace's ratios and repeated values coded) where 5 wrote layout 2.
# Version 7 has version 6's tables and writes layout 4 (layout 3 and the "decimal" code), and its
# traces are bounded by the harness to the suite's `trace_rows` (antbench.benchmarks.trace_rows:
# a thinned trial's stats hold the rows the planner reported); version 6 traces hold every row.
SCHEMA_VERSION = 7
STORED_VERSION = str(SCHEMA_VERSION)
# The versions every reader reads (version-2 to -6 stores read as before); only the current one
# is written into (a resume into an older file is refused: its rows would mix two layouts).
READ_VERSIONS = ("2", "3", "4", "5", "6", STORED_VERSION)
# A new store's page size: a colony trial's row (2-4 KB) fills most of a 4 KB page alone and
# leaves the rest unused; larger pages pack several rows (docs/results-schema.md, "Size").
PAGE_SIZE = 16384

# the tables but the trials' (`antbench.results.trial_layout`), which go where `@@TRIALS@@` is
_TABLES = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT);
CREATE TABLE IF NOT EXISTS suite_runs (
    run_id INTEGER PRIMARY KEY,
    suite_name TEXT, suite_path TEXT, suite_text TEXT, suite_hash TEXT,
    antbench_version TEXT, versions_json TEXT, python TEXT, host TEXT, cpu TEXT, git_commit TEXT,
    started_at TEXT, ended_at TEXT, status TEXT,
    backend TEXT, workers INTEGER, trials_planned INTEGER, trials_skipped INTEGER, argv_json TEXT,
    report_json TEXT
);
CREATE TABLE IF NOT EXISTS maps (
    map_key TEXT PRIMARY KEY, name TEXT, family TEXT, height INTEGER, width INTEGER,
    connectivity INTEGER, corner_cutting INTEGER, blocked BLOB, spec_json TEXT
);
CREATE TABLE IF NOT EXISTS problems (
    problem_key TEXT PRIMARY KEY, map_key TEXT REFERENCES maps(map_key), name TEXT,
    start_row INTEGER, start_col INTEGER, goal_row INTEGER, goal_col INTEGER,
    optimal_cost REAL, optimal_source TEXT, anyangle_cost REAL, anyangle_note TEXT
);
@@TRIALS@@
CREATE TABLE IF NOT EXISTS metrics (
    name TEXT PRIMARY KEY, declaration_json TEXT NOT NULL
);
CREATE VIEW IF NOT EXISTS trials_by_seed AS
    SELECT s.seed AS for_seed, s.seed != t.seed AS reused, t.*
    FROM trial_seeds s JOIN trials t ON t.trial_key = s.trial_key;
CREATE TABLE IF NOT EXISTS trial_fields (
    trial_key TEXT NOT NULL REFERENCES trial_rows(trial_key),
    name TEXT NOT NULL, dtype TEXT NOT NULL, shape_json TEXT NOT NULL, data BLOB NOT NULL,
    PRIMARY KEY (trial_key, name)
) WITHOUT ROWID;
CREATE TABLE IF NOT EXISTS run_labels (
    run_id INTEGER NOT NULL REFERENCES suite_runs(run_id),
    position INTEGER NOT NULL,
    planner_label TEXT NOT NULL,
    planner_name TEXT NOT NULL,
    family TEXT NOT NULL,
    standing TEXT NOT NULL,
    params_json TEXT NOT NULL,
    defaults INTEGER NOT NULL,
    metrics_json TEXT NOT NULL,
    iteration TEXT,
    PRIMARY KEY (run_id, planner_label)
) WITHOUT ROWID;
CREATE TABLE IF NOT EXISTS superseded_trials (
    attempt_id INTEGER PRIMARY KEY,
    trial_key TEXT NOT NULL REFERENCES trial_rows(trial_key),
    superseded_at TEXT NOT NULL,
    superseded_by_run INTEGER REFERENCES suite_runs(run_id),
    row_json TEXT NOT NULL,
    metrics_json TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS metric_ids (
    metric_id INTEGER PRIMARY KEY,
    name TEXT NOT NULL UNIQUE REFERENCES metrics(name)
);
CREATE TABLE IF NOT EXISTS metric_rows (
    trial_id INTEGER PRIMARY KEY REFERENCES trial_rows(trial_id)
);
@@VALUES@@
CREATE VIEW IF NOT EXISTS trial_metrics AS
    SELECT t.trial_key AS trial_key, i.name AS metric, v.value AS value
    FROM trial_values v JOIN trial_rows t ON t.trial_id = v.trial_id
    JOIN metric_ids i ON i.metric_id = v.metric_id;
CREATE TRIGGER IF NOT EXISTS trial_metrics_insert INSTEAD OF INSERT ON trial_metrics BEGIN
    INSERT INTO metric_ids (name) SELECT NEW.metric
    WHERE NOT EXISTS (SELECT 1 FROM metric_ids WHERE name = NEW.metric);
    INSERT INTO trial_values VALUES (
        (SELECT trial_id FROM trial_rows WHERE trial_key = NEW.trial_key),
        (SELECT metric_id FROM metric_ids WHERE name = NEW.metric), NEW.value);
END;
CREATE TRIGGER IF NOT EXISTS trial_metrics_delete INSTEAD OF DELETE ON trial_metrics BEGIN
    DELETE FROM trial_values
    WHERE trial_id = (SELECT trial_id FROM trial_rows WHERE trial_key = OLD.trial_key)
    AND metric_id = (SELECT metric_id FROM metric_ids WHERE name = OLD.metric);
END;
CREATE TRIGGER IF NOT EXISTS trial_metrics_update INSTEAD OF UPDATE OF value ON trial_metrics
BEGIN
    UPDATE trial_values SET value = NEW.value
    WHERE trial_id = (SELECT trial_id FROM trial_rows WHERE trial_key = OLD.trial_key)
    AND metric_id = (SELECT metric_id FROM metric_ids WHERE name = OLD.metric);
END;
"""
# `trial_values` as a store without metric columns has it (the writer makes it again with them)
_VALUES = (
    ";\n".join([metric_layout.OTHER_VALUES_TABLE, *metric_layout.views_sql([])[1:]])
    .replace("CREATE VIEW trial_values", "CREATE VIEW IF NOT EXISTS trial_values")
    .replace("CREATE TRIGGER trial_values", "CREATE TRIGGER IF NOT EXISTS trial_values")
)
SCHEMA = _TABLES.replace("@@TRIALS@@", trials_sql()).replace("@@VALUES@@", _VALUES + ";")

WIDE_VIEW = "trials_wide"


def statements(script: str = SCHEMA) -> list[str]:
    """The script's statements one by one (a trigger's body holds semicolons of its own)."""
    out, part = [], ""
    for piece in script.split(";"):
        part += piece + ";"
        if sqlite3.complete_statement(part):
            if part.strip(" \n;"):
                out.append(part.strip())
            part = ""
    return out


# Tables added after schema 2 was first written: `CREATE TABLE IF NOT EXISTS` adds them to an
# older file a writer opens; a reader of a file without them finds no rows there.
ADDED_TABLES = ("trial_fields", "run_labels", "superseded_trials")

# How a trial that the cluster, not its planner, failed to run begins its `error` (status
# `crashed`): a dask task that failed or was lost (antbench.benchmarks.distributed). Such a row is
# no result; `--resume` runs the trial again and keeps the row in `superseded_trials`. The words
# are those antbench always wrote there, so a store from before this rule is mended the same way.
INFRASTRUCTURE_CRASH = "dask task failed: "

# Columns added after schema 2 was first written (a compatible change: a writer adds them to an
# older file it resumes into; readers treat them as NULL where absent).
ADDED_COLUMNS = {
    "suite_runs": (("report_json", "TEXT"),),
    "problems": (("anyangle_cost", "REAL"), ("anyangle_note", "TEXT")),
    "trials": (("postprocess", "TEXT"),),
    "run_labels": (("iteration", "TEXT"),),
}


def stored_version(conn: sqlite3.Connection) -> str | None:
    """The schema version the store's `meta` holds (text), None when it holds none."""
    found = conn.execute("SELECT value FROM meta WHERE key='schema_version'").fetchone()
    return None if found is None else str(found[0])


def version_mismatch(
    conn: sqlite3.Connection, path: str | Path, *, writing: bool = False
) -> str | None:
    """The one-line error when the store's `meta` holds a schema version this antbench cannot
    read (or, `writing`, write into) or none; else None.

    The writer and every reader ask this, so that a version is compared one way only.
    """
    found = stored_version(conn)
    if found == STORED_VERSION or (not writing and found in READ_VERSIONS):
        return None
    return schema_mismatch(path, found, readable=writing and found in READ_VERSIONS)


def schema_mismatch(path: str | Path, found: Any, *, readable: bool = False) -> str:
    """The one-line error for a store of another schema version, with what to do about it
    (`readable`: a version this antbench reads but does not write into)."""
    shown = found if found is not None else "?"
    if readable:
        return (
            f"{path}: results schema version {shown}; this antbench reads it (report, compare, "
            f"export, show) but writes only version {SCHEMA_VERSION}. Run the suite into a new "
            "file (antbench run SUITE -o NEW.db); the old file is left as it is"
        )
    return (
        f"{path}: results schema version {shown}; this antbench reads versions "
        f"{', '.join(READ_VERSIONS[:-1])} and {READ_VERSIONS[-1]} and writes version "
        f"{SCHEMA_VERSION}. Re-run the suite "
        "into a new file (antbench run SUITE -o NEW.db); the old file is left as it is"
    )


# -- a store's health, for its writer and every reader --------------------------------------------
SQLITE_HEADER = b"SQLite format 3\x00"


def damaged(path: str | Path, detail: str) -> str:
    """The one-line error for a results file SQLite cannot read as it should (or, when the file
    does not even start as an SQLite file, for a file that is not one)."""
    detail = " ".join(str(detail).split()) or "unreadable"
    try:
        with open(path, "rb") as handle:
            header = handle.read(len(SQLITE_HEADER))
    except OSError:
        header = SQLITE_HEADER
    if header != SQLITE_HEADER:
        return f"{path}: not an SQLite results file ({detail})"
    return (
        f"{path} is damaged: {detail}. Nothing was written; restore it from a copy, or re-run "
        "the suite into a new file"
    )


def integrity_problem(conn: sqlite3.Connection) -> str | None:
    """None when `PRAGMA quick_check` finds the file sound, else what it (or SQLite) found.

    quick_check reads every page and checks the b-trees and records (not the indexes' content):
    O(file size), a fraction of a second for a store of 10,000 trials.
    """
    try:
        findings = [str(row[0]) for row in conn.execute("PRAGMA quick_check(3)")]
    except sqlite3.DatabaseError as error:
        return str(error)
    if findings == ["ok"]:
        return None
    return "; ".join(findings) or "quick_check gave no answer"


# (table, key column, columns a row cannot do without): NULL there means a hand-edited or foreign
# row, which every reader refuses with the row named rather than guessing
REQUIRED = (
    ("trials", "trial_key", ("trial_key", "planner_label", "seed", "problem_key", "map_key")),
    ("problems", "problem_key", ("map_key", "start_row", "start_col", "goal_row", "goal_col")),
    ("maps", "map_key", ("height", "width", "blocked")),
)
INTEGER_COLUMNS = ("seed", "start_row", "start_col", "goal_row", "goal_col", "height", "width")


def _bad_value_test(column: str) -> str:
    tests = [f"{column} IS NULL"]
    if column in INTEGER_COLUMNS:
        tests.append(f"typeof({column}) != 'integer'")
    if column == "planner_label":
        tests.append(f"{column} = ''")
    return " OR ".join(tests)


def missing_values(conn: sqlite3.Connection, path: str | Path) -> str | None:
    """None when every row has its required values, else a line naming the first bad row."""
    for table, key, columns in REQUIRED:
        tests = " OR ".join(_bad_value_test(c) for c in columns)
        row = conn.execute(
            f"SELECT {key}, {', '.join(columns)} FROM {table} WHERE {tests} LIMIT 1"
        ).fetchone()
        if row is None:
            continue
        name = row[0] if row[0] is not None else "(no key)"
        for column, value in zip(columns, row[1:], strict=True):
            if value is None or value == "":
                problem = f"has no {column} (NULL)"
            elif column in INTEGER_COLUMNS and not isinstance(value, int):
                problem = f"has {column} = {value!r}, not a whole number"
            else:
                continue
            return (
                f"{path}: {table} row {str(name)[:16]} {problem}; the row was edited by hand or "
                "written by another tool. Fix or delete it (SQL), or re-run the suite into a new "
                "file"
            )
    return None
