"""Opening a results store to read it: read-only, checked before a row is read.

Every reader (the report, `compare`, `show`, the exports, `antbench.results.open`) opens a store
here, so that a missing, damaged, foreign or other-schema file is refused with the same one line
wherever it is read, never with a traceback from half-way through.
"""

from __future__ import annotations

import sqlite3
from pathlib import Path

from antbench.results.errors import StoreError
from antbench.results.schema import damaged, integrity_problem, missing_values, version_mismatch

# The tables a store cannot be read without (the others are added later and may be absent).
REQUIRED_TABLES = frozenset(
    {"meta", "suite_runs", "maps", "problems", "trials", "metrics", "trial_metrics"}
)


def connect(db: str | Path, *, check: bool = True) -> sqlite3.Connection:
    """Open read-only, so that reading never creates a file or takes a write lock; `check`
    runs `PRAGMA quick_check` first (a damaged store is one line, not a traceback)."""
    db = Path(db)
    if not db.exists():
        raise StoreError(f"{db}: no such results file")
    if db.is_dir():
        raise StoreError(f"{db}: is a directory, not a results file")
    try:
        conn = sqlite3.connect(f"{db.resolve().as_uri()}?mode=ro", uri=True)
        conn.execute("SELECT 1 FROM sqlite_master LIMIT 1")
    except sqlite3.DatabaseError as error:
        raise StoreError(damaged(db, str(error))) from None
    problem = integrity_problem(conn) if check else None
    if problem is not None:
        conn.close()
        raise StoreError(damaged(db, problem))
    return conn


def check_schema(conn: sqlite3.Connection, db: str | Path) -> None:
    """StoreError unless the file is an antbench store of this schema whose rows have their
    required values."""
    # a view counts: version 3's `trial_metrics` is one
    tables = {
        row[0]
        for row in conn.execute("SELECT name FROM sqlite_master WHERE type IN ('table', 'view')")
    }
    missing = sorted(REQUIRED_TABLES - tables)
    if "meta" not in tables:
        raise StoreError(f"{db}: not an antbench results file (missing tables {missing})")
    mismatch = version_mismatch(conn, db)
    if mismatch:
        raise StoreError(mismatch)
    if missing:
        raise StoreError(f"{db}: not an antbench results file (missing tables {missing})")
    bad_row = missing_values(conn, db)
    if bad_row is not None:
        raise StoreError(bad_row)


def connect_checked(db: str | Path) -> sqlite3.Connection:
    """`connect` then `check_schema`, closing the connection when either refuses the file."""
    conn = connect(db)
    try:
        check_schema(conn, db)
    except sqlite3.DatabaseError as error:
        conn.close()
        raise StoreError(damaged(db, str(error))) from None
    except BaseException:
        conn.close()
        raise
    return conn


def has_table(conn: sqlite3.Connection, name: str) -> bool:
    found = conn.execute("SELECT 1 FROM sqlite_master WHERE type='table' AND name=?", (name,))
    return found.fetchone() is not None
