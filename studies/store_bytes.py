"""What a trial costs in a results store's file, by planner: the bytes its rows add.

    python -m studies.store_bytes RESULTS.db [...]   # from the checkout's root

Per planner: a copy of the store that keeps only that planner's trials (their metrics, seeds and
fields), compacted (`VACUUM`), less a copy that keeps no trial, divided by the planner's trials.
So the figure is what the file grows by per trial, pages, indexes and all, not the length of one
column; the maps, problems and runs are the same in both copies and cancel. The copies are made in
a temporary folder; the store is only read. (benchmarks/speed/test_report_scale.py and
docs/results-schema.md, "Size".)
"""

from __future__ import annotations

import argparse
import shutil
import sqlite3
import tempfile
from pathlib import Path

# the tables whose rows belong to one trial (by trial_key), besides `trials`
_PER_TRIAL = ("trial_metrics", "trial_seeds", "trial_fields", "superseded_trials")


def _kept_bytes(source: Path, folder: Path, planner: str | None) -> int:
    """The compacted size of a copy of `source` holding only `planner`'s trials (none: None)."""
    copy = folder / "copy.db"
    with sqlite3.connect(source) as conn, sqlite3.connect(copy) as target:
        conn.backup(target)
    conn = sqlite3.connect(copy)
    try:
        tables = {r[0] for r in conn.execute("SELECT name FROM sqlite_master WHERE type='table'")}
        dropped = "SELECT trial_key FROM trials WHERE planner_name IS NOT ?"
        for table in _PER_TRIAL:
            if table in tables:
                conn.execute(f"DELETE FROM {table} WHERE trial_key IN ({dropped})", (planner,))
        conn.execute("DELETE FROM trials WHERE planner_name IS NOT ?", (planner,))
        conn.commit()
        conn.execute("VACUUM")
    finally:
        conn.close()
    size = copy.stat().st_size
    copy.unlink()
    return size


def bytes_per_trial(db: str | Path) -> dict[str, tuple[int, float]]:
    """Planner name -> (its trials, the bytes each adds to the file)."""
    db = Path(db)
    with sqlite3.connect(f"{db.resolve().as_uri()}?mode=ro", uri=True) as conn:
        counts = dict(
            conn.execute("SELECT planner_name, COUNT(*) FROM trials GROUP BY planner_name")
        )
    folder = Path(tempfile.mkdtemp(prefix="store-bytes-"))
    try:
        empty = _kept_bytes(db, folder, None)
        return {
            name: (count, (_kept_bytes(db, folder, name) - empty) / count)
            for name, count in sorted(counts.items())
        }
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("stores", nargs="+", type=Path, metavar="RESULTS.db")
    args = parser.parse_args(argv)
    for store in args.stores:
        print(f"{store}: {store.stat().st_size:,} bytes")
        for name, (count, size) in bytes_per_trial(store).items():
            print(f"  {name:<14} {count:>6} trials  {size:>8,.0f} bytes per trial")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
