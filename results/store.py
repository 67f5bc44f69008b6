"""The SQLite results store (schema in docs/results-schema.md): one writer, in the parent process.

WAL journal, one transaction per finished trial: an interrupt or a killed machine keeps every
trial committed so far and the file stays consistent. One writer per file: opening a store takes
its lock (`antbench.results.lock`) for as long as it is open. Trial keys are primary
keys: a second row for a stored key is an error naming the trial, never dropped in silence;
`--resume` skips the keys already present. An existing file is checked (`PRAGMA quick_check`)
before anything is written into it. A results file removed or replaced while it is written
(`rm results.db` during a run) is noticed at the next row: the run fails, saying so, and the rows
stored so far are saved to a new file beside it (`StoreGone`), never left in a deleted file.
"""

from __future__ import annotations

import base64
import contextlib
import json
import math
import os
import sqlite3
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from antbench.results import metric_layout
from antbench.results.errors import StoreError
from antbench.results.fields import DEFAULT_POLICY
from antbench.results.lock import StoreLock
from antbench.results.schema import (
    ADDED_COLUMNS,
    INFRASTRUCTURE_CRASH,
    PAGE_SIZE,
    SCHEMA,
    STORED_VERSION,
    WIDE_VIEW,
    damaged,
    integrity_problem,
    statements,
    version_mismatch,
)
from antbench.results.values import canonical_json, now_iso

if TYPE_CHECKING:
    from antbench.results.catalogue import Metric

# the stored rows that are no result: trials the cluster failed to run (schema.INFRASTRUCTURE_CRASH)
_INFRASTRUCTURE_CRASHED = "status = 'crashed' AND substr(error, 1, length(:prefix)) = :prefix"
MAP_COLUMNS = (
    "map_key", "name", "family", "height", "width", "connectivity", "corner_cutting", "blocked",
    "spec_json",
)  # fmt: skip
PROBLEM_COLUMNS = (
    "problem_key", "map_key", "name", "start_row", "start_col", "goal_row", "goal_col",
    "optimal_cost", "optimal_source", "anyangle_cost", "anyangle_note",
)  # fmt: skip


LABEL_COLUMNS = (
    "run_id", "position", "planner_label", "planner_name", "family", "standing", "params_json",
    "defaults", "metrics_json", "iteration",
)  # fmt: skip


def _label_row(run_id: int, position: int, entry: Any) -> tuple[Any, ...]:
    """A suite label's row: what its planner's class declares (family, standing, the names of
    its metrics, what one of its iterations is), and the parameters the suite sets for it (none:
    the planner's defaults)."""
    cls = type(entry.instance)
    params = dict(entry.params)
    return (
        run_id,
        position,
        entry.label,
        entry.planner,
        str(getattr(cls, "family", "") or ""),
        str(getattr(cls, "standing", "") or ""),
        canonical_json(params),
        int(not params),
        json.dumps([spec.name for spec in getattr(cls, "metrics", ())]),
        str(getattr(cls, "iteration", "") or ""),
    )


def _sql_name(text: str) -> str:
    return '"' + text.replace('"', '""') + '"'


def _columns(conn: sqlite3.Connection, table: str) -> list[str]:
    return [row[1] for row in conn.execute(f"PRAGMA table_info({table})")]


class StoreGone(StoreError):
    """The results file was removed or replaced while this process wrote into it."""


class ResultStore:
    """An open results file. Use as a context manager; every `add_trial` is its own commit."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        if self.path.is_dir():
            raise StoreError(f"{self.path} is a directory; give a results file (e.g. results.db)")
        if self.path.parent and not self.path.parent.exists():
            raise StoreError(f"{self.path}: folder {self.path.parent} does not exist")
        # which trials keep their fields (`Result.extras`): the suite's `[report] pheromone`,
        # set by `begin_run`
        self.field_policy = DEFAULT_POLICY
        self._gone: str | None = None  # set once the file is found removed (check_in_place)
        self.metric_ids: dict[str, int] = {}  # metric name -> its id in `trial_values`
        self._views_stale = False  # a metric column was added since the views were made
        self.lock = StoreLock(self.path).acquire()
        try:
            self._open()
        except BaseException:
            self.lock.release()
            raise

    @staticmethod
    def check_existing(path: str | Path) -> None:
        """Refuse, reading only, what opening `path` as a store would refuse (a damaged file,
        another schema, an SQLite file that is no store), so that a run can say so before it
        reads its suite; a missing or empty file passes (the store will create it)."""
        from antbench.results.connection import connect

        path = Path(path)
        if not path.is_file() or path.stat().st_size == 0:
            return
        conn = connect(path)  # read-only; a damaged file is a StoreError here
        try:
            tables = {
                r[0] for r in conn.execute("SELECT name FROM sqlite_master WHERE type='table'")
            }
            if tables and "meta" not in tables:
                raise StoreError(f"{path}: an SQLite file, but not an antbench results store")
            mismatch = version_mismatch(conn, path, writing=True) if "meta" in tables else None
            if mismatch:
                raise StoreError(mismatch)
        except sqlite3.DatabaseError as error:
            raise StoreError(damaged(path, str(error))) from None
        finally:
            conn.close()

    def _open(self) -> None:
        existed = self.path.is_file() and self.path.stat().st_size > 0
        self.conn = sqlite3.connect(self.path, timeout=30, isolation_level=None)
        try:
            if existed:
                problem = integrity_problem(self.conn)
                if problem is not None:
                    raise StoreError(damaged(self.path, problem))
            else:  # before the first table: a page size is fixed once a page is written
                self.conn.execute(f"PRAGMA page_size={PAGE_SIZE}")
            self.conn.execute("PRAGMA journal_mode=WAL")
            self.conn.execute("PRAGMA synchronous=NORMAL")
            self.conn.execute("PRAGMA foreign_keys=ON")
            self._check_or_create()
            self.trial_columns = _columns(self.conn, "trials")
            self.declared = {r[0] for r in self.conn.execute("SELECT name FROM metrics")}
            self.run_columns = _columns(self.conn, "suite_runs")
        except sqlite3.DatabaseError as error:
            self.conn.close()
            raise StoreError(damaged(self.path, str(error))) from None
        except BaseException:
            self.conn.close()
            raise

    def _check_or_create(self) -> None:
        tables = {
            r[0] for r in self.conn.execute("SELECT name FROM sqlite_master WHERE type='table'")
        }
        if tables and "meta" not in tables:
            raise StoreError(f"{self.path}: an SQLite file, but not an antbench results store")
        if "meta" in tables:
            mismatch = version_mismatch(self.conn, self.path, writing=True)
            if mismatch:
                raise StoreError(mismatch)
        with self.conn:
            self.conn.execute("BEGIN")
            for statement in statements(SCHEMA):
                self.conn.execute(statement)
            for table, added in ADDED_COLUMNS.items():
                present = set(_columns(self.conn, table))
                for name, kind in added:
                    if name not in present:
                        self.conn.execute(f"ALTER TABLE {table} ADD COLUMN {name} {kind}")
            self.conn.execute(
                "INSERT OR IGNORE INTO meta VALUES ('schema_version', ?)", (STORED_VERSION,)
            )
            self.conn.execute("INSERT OR IGNORE INTO meta VALUES ('created_at', ?)", (now_iso(),))
            self._declare_metrics()

    def _declare_metrics(self, metrics: Iterable[Metric] | None = None) -> None:
        """Record metric declarations (so a reader needs no plugin to label a number): the
        installed catalogue's when the file is opened, the suite's planners' in `begin_run`. A
        name declared before keeps its place (the order of the wide view's and the exports'
        columns) and takes the new declaration. Then rebuild the wide view."""
        from antbench.results.catalogue import catalogue

        for metric in catalogue().values() if metrics is None else metrics:
            self.conn.execute(
                "INSERT INTO metrics VALUES (?, ?) ON CONFLICT(name) DO UPDATE "
                "SET declaration_json = excluded.declaration_json",
                (metric.name, canonical_json(metric.declaration())),
            )
            self._metric_id(metric.name)
        self._metric_views()

    def _metric_id(self, name: str) -> int:
        """The metric's integer id in `trial_values` (given on its first use, then kept), with
        its column of `metric_rows` (added on first use; the views follow)."""
        known = self.metric_ids.get(name)
        if known is None:
            self.conn.execute("INSERT OR IGNORE INTO metric_ids (name) VALUES (?)", (name,))
            found = self.conn.execute("SELECT metric_id FROM metric_ids WHERE name = ?", (name,))
            known = self.metric_ids[name] = int(found.fetchone()[0])
            present = set(_columns(self.conn, metric_layout.TABLE))
            if metric_layout.column(known) not in present:
                self.conn.execute(
                    f"ALTER TABLE {metric_layout.TABLE} "
                    f"ADD COLUMN {metric_layout.column(known)} REAL"
                )
                self._views_stale = True  # made again before the transaction commits
        return known

    def _metric_views(self) -> None:
        """`trial_values` and its triggers for the metric columns there are, then the wide view."""
        self._views_stale = False
        present = set(_columns(self.conn, metric_layout.TABLE))
        ids = [
            r[0]
            for r in self.conn.execute("SELECT metric_id FROM metric_ids")
            if metric_layout.column(r[0]) in present
        ]  # an id SQL gave (`trial_metrics`) has its values in `trial_value_rows`
        for statement in metric_layout.views_sql(ids):
            self.conn.execute(statement)
        self._wide_view()

    def _wide_view(self) -> None:
        """The wide view: `trials` with one column per declared metric, for SQL users."""
        names = [r[0] for r in self.conn.execute("SELECT name FROM metrics ORDER BY rowid")]
        columns = "".join(
            f", v.{metric_layout.column(self._metric_id(name))} AS {_sql_name(name)}"
            for name in names
        )
        self.conn.execute(f"DROP VIEW IF EXISTS {WIDE_VIEW}")
        self.conn.execute(
            f"CREATE VIEW {WIDE_VIEW} AS SELECT t.*{columns} FROM trials t "
            f"LEFT JOIN {metric_layout.TABLE} v ON v.trial_id = t.trial_id"
        )

    # -- reading -----------------------------------------------------------------------------------
    def trial_count(self) -> int:
        return int(self.conn.execute("SELECT COUNT(*) FROM trials").fetchone()[0])

    def trial_keys(self) -> set[str]:
        return {r[0] for r in self.conn.execute("SELECT trial_key FROM trials")}

    def infrastructure_crashes(self) -> set[str]:
        """Keys of the stored trials that crashed in the cluster, not in their planner (a lost
        dask task): no result, so `--resume` runs them again (`add_trial(supersede=True)`)."""
        query = f"SELECT trial_key FROM trials WHERE {_INFRASTRUCTURE_CRASHED}"
        return {r[0] for r in self.conn.execute(query, {"prefix": INFRASTRUCTURE_CRASH})}

    def label_configurations(self, suite_name: str) -> list[tuple[str, str, str, str | None]]:
        """Each (label, planner, params_json, postprocess) the suite's stored trials ran with."""
        return [
            tuple(row)
            for row in self.conn.execute(
                "SELECT DISTINCT planner_label, planner_name, params_json, postprocess "
                "FROM trials WHERE suite_name = ? ORDER BY planner_label",
                (suite_name,),
            )
        ]

    # -- writing -----------------------------------------------------------------------------------
    def begin_run(
        self,
        suite: Any,
        environment: Mapping[str, Any],
        *,
        backend: str,
        workers: int,
        planned: int,
        skipped: int,
        argv: list[str] | None = None,
    ) -> int:
        """Record a new invocation (a resume is a new row) with the suite's maps and problems,
        its labels (`run_labels`: each label's planner, family and standing, and the parameters
        the suite sets), its `[report]` table and the metrics its planners declare."""
        import hashlib

        from antbench.results.catalogue import planner_metrics

        self.field_policy = getattr(suite, "pheromone", DEFAULT_POLICY)
        entries = list(getattr(suite, "planners", ()))
        declared = planner_metrics(type(e.instance) for e in entries)
        report = getattr(suite, "report", None)
        settings = report.stored() if report is not None else {"pheromone": self.field_policy}
        row = {
            "suite_name": suite.name,
            "suite_path": str(suite.path) if suite.path is not None else None,
            "suite_text": suite.text,
            "suite_hash": hashlib.sha256(suite.text.encode()).hexdigest(),
            "antbench_version": environment.get("antbench_version"),
            "versions_json": json.dumps(environment.get("versions", {}), sort_keys=True),
            "python": environment.get("python"),
            "host": environment.get("host"),
            "cpu": environment.get("cpu"),
            "git_commit": environment.get("git_commit"),
            "started_at": now_iso(),
            "ended_at": None,
            "status": "running",
            "backend": backend,
            "workers": workers,
            "trials_planned": planned,
            "trials_skipped": skipped,
            "argv_json": json.dumps(argv) if argv is not None else None,
            "report_json": canonical_json(settings),
        }
        with self.conn:
            self.conn.execute("BEGIN")
            cursor = self.conn.execute(
                f"INSERT INTO suite_runs ({', '.join(row)}) VALUES ({', '.join('?' * len(row))})",
                list(row.values()),
            )
            run_id = int(cursor.lastrowid)
            self.conn.executemany(
                f"INSERT INTO run_labels ({', '.join(LABEL_COLUMNS)}) "
                f"VALUES ({', '.join('?' * len(LABEL_COLUMNS))})",
                [_label_row(run_id, position, e) for position, e in enumerate(entries)],
            )
            self._declare_metrics(declared)
            self.declared |= {m.name for m in declared}
            # keys are content hashes (cells and motion model; map, start and goal): a key that
            # is stored already is the same map or query and is kept as it is
            for suite_map in suite.maps:
                grid = suite_map.grid
                self._insert_new(
                    "maps",
                    "map_key",
                    MAP_COLUMNS,
                    (
                        grid.key,
                        suite_map.name,
                        suite_map.family,
                        grid.height,
                        grid.width,
                        grid.motion.connectivity,
                        int(grid.motion.corner_cutting),
                        np.packbits(grid.blocked.ravel()).tobytes(),
                        canonical_json(suite_map.spec),
                    ),
                )
                for problem in suite_map.problems:
                    self._check_optimum(problem)
                    self._insert_new(
                        "problems",
                        "problem_key",
                        PROBLEM_COLUMNS,
                        (
                            problem.key,
                            grid.key,
                            problem.name,
                            *problem.start,
                            *problem.goal,
                            problem.optimal_cost,
                            problem.optimal_source,
                            problem.anyangle_cost,
                            problem.anyangle_note,
                        ),
                    )
        return run_id

    def _insert_new(
        self, table: str, key_column: str, columns: tuple[str, ...], values: tuple[Any, ...]
    ) -> bool:
        """Insert a row unless its key is stored (then the stored row is the same fact). The
        columns are named: a file resumed from an older writer has its added ones at the end."""
        if self.conn.execute(
            f"SELECT 1 FROM {table} WHERE {key_column} = ?", (values[0],)
        ).fetchone():
            return False
        marks = ", ".join("?" * len(values))
        self.conn.execute(f"INSERT INTO {table} ({', '.join(columns)}) VALUES ({marks})", values)
        return True

    def _check_optimum(self, problem: Any) -> None:
        """A stored query with another optimum than this suite's is a conflict, not a skip."""
        from antbench.maps.shortest import disagrees

        found = self.conn.execute(
            "SELECT optimal_cost, optimal_source FROM problems WHERE problem_key = ?",
            (problem.key,),
        ).fetchone()
        if found is not None and disagrees(found[0], problem.optimal_cost):
            raise StoreError(
                f"{self.path}: problem {problem.name!r} is stored with optimum {found[0]} "
                f"({found[1]}), but this suite computes {problem.optimal_cost} "
                f"({problem.optimal_source}); write this suite into another file with -o"
            )

    def check_in_place(self) -> None:
        """Raise StoreGone when the results file is no longer at its path (removed, or another
        file put there): what is committed would go into a file nobody can open. The rows stored
        so far are first saved beside it (`rescued`)."""
        if self._gone is not None:
            raise StoreGone(self._gone)
        what = self.lock.replaced()
        if what is None:
            return
        count = self.trial_count()
        rows = f"the {count} trials stored so far" if count != 1 else "the 1 trial stored so far"
        try:
            saved = f"{rows} {'are' if count != 1 else 'is'} saved in {self.rescued()}"
        except (OSError, sqlite3.Error) as error:
            saved = f"{rows} could not be saved ({error})"
        self._gone = f"{self.path} {what} while this run wrote into it; the run stops: {saved}"
        raise StoreGone(self._gone)

    def rescued(self) -> Path:
        """A copy of the open store in a new file beside its path (`NAME.recovered.db`, or with a
        number when that exists): the rows of a file that was removed under the writer."""
        for number in range(1, 1000):
            suffix = ".recovered" if number == 1 else f".recovered-{number}"
            target = self.path.with_name(self.path.name + suffix + ".db")
            try:
                fd = os.open(target, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
            except FileExistsError:
                continue
            os.close(fd)
            copy = sqlite3.connect(target)
            try:
                self.conn.backup(copy)
            finally:
                copy.close()
            return target
        raise OSError(f"no free name for a copy beside {self.path}")

    def add_trial(self, run_id: int, row: Mapping[str, Any]) -> bool:
        """Commit one finished trial with its metrics. A trial whose key is stored already is an
        error naming it (the single writer never sends one twice: it would be a harness bug)."""
        return self._write_trial(run_id, row, supersede=False)

    def supersede_trial(self, run_id: int, row: Mapping[str, Any]) -> bool:
        """Commit a trial run again over its stored crash of the infrastructure
        (`infrastructure_crashes`): the stored row and its metrics move to `superseded_trials` in
        the same transaction. Any other stored row is an error naming the trial: a result is
        never overwritten."""
        return self._write_trial(run_id, row, supersede=True)

    def _write_trial(self, run_id: int, row: Mapping[str, Any], *, supersede: bool) -> bool:
        """One trial's row, metrics, fields and seeds in one transaction. Raises StoreGone after
        the commit when the file is no longer at its path."""
        values = {k: row[k] for k in self.trial_columns if k in row}
        values["run_id"] = run_id
        metrics = dict(row.get("metrics") or {})
        with self.conn:
            self.conn.execute("BEGIN")
            if supersede:
                trial_id = self._supersede(run_id, values)
            else:
                trial_id = self._insert_trial(values, row)
            for name in metrics.keys() - self.declared:  # a worker with other metric plugins
                self.conn.execute(
                    "INSERT OR IGNORE INTO metrics VALUES (?, ?)",
                    (name, canonical_json({"name": name, "label": name, "better": "neither"})),
                )
                self.declared.add(name)
            self._insert_values(trial_id, metrics)
            if self._views_stale:  # a metric no declaration named (another worker's plugin)
                self._metric_views()
            if self.field_policy != "none":
                self.conn.executemany(
                    "INSERT INTO trial_fields VALUES (?, ?, ?, ?, ?)",
                    [
                        (values["trial_key"], name, dtype, shape, sqlite3.Binary(blob))
                        for name, (dtype, shape, blob) in (row.get("fields") or {}).items()
                    ],
                )
            seeds = row.get("seeds") or [values.get("seed")]
            self.conn.executemany(
                "INSERT OR IGNORE INTO trial_seeds VALUES (?, ?)",
                [(values["trial_key"], int(seed)) for seed in seeds if seed is not None],
            )
        self.check_in_place()
        return True

    def _insert_values(self, trial_id: int, metrics: Mapping[str, Any]) -> None:
        """The trial's metric values, as its row of `metric_rows`. A NaN is refused as
        `trial_values.value` always refused it (SQLite would store it as NULL: no value)."""
        values = {self._metric_id(name): float(v) for name, v in metrics.items()}
        if any(math.isnan(v) for v in values.values()):
            raise sqlite3.IntegrityError("NOT NULL constraint failed: trial_values.value")
        names = ["trial_id", *(metric_layout.column(i) for i in values)]
        self.conn.execute(
            f"INSERT INTO {metric_layout.TABLE} ({', '.join(names)}) "
            f"VALUES ({', '.join('?' * len(names))})",
            [trial_id, *values.values()],
        )

    def _insert_trial(self, values: dict[str, Any], row: Mapping[str, Any]) -> int:
        """Insert the trial's row; returns its `trial_id`."""
        names = list(values)
        try:
            # through the view's trigger (antbench.results.trial_layout): no lastrowid
            self.conn.execute(
                f"INSERT INTO trials ({', '.join(names)}) VALUES ({', '.join('?' * len(names))})",
                [values[n] for n in names],
            )
        except sqlite3.IntegrityError as error:
            if not self.conn.execute(
                "SELECT 1 FROM trials WHERE trial_key = ?", (values.get("trial_key"),)
            ).fetchone():
                raise
            raise StoreError(
                f"{self.path}: trial {self._shown(row)} is stored already; it was not written "
                f"a second time ({error})"
            ) from None
        found = self.conn.execute(
            "SELECT trial_id FROM trial_rows WHERE trial_key = ?", (values["trial_key"],)
        )
        return int(found.fetchone()[0])

    @staticmethod
    def _shown(row: Mapping[str, Any]) -> str:
        return (
            f"{str(row.get('trial_key'))[:12]} (label {row.get('planner_label')!r}, problem "
            f"{str(row.get('problem_key', ''))[:12]}, seed {row.get('seed')})"
        )

    def _supersede(self, run_id: int, values: dict[str, Any]) -> int:
        """Move the stored infrastructure crash of `values`' trial, with its metrics, into
        `superseded_trials` and write `values` over it (in the caller's transaction)."""
        key = values["trial_key"]
        cursor = self.conn.execute(
            f"SELECT * FROM trials WHERE trial_key = :key AND {_INFRASTRUCTURE_CRASHED}",
            {"key": key, "prefix": INFRASTRUCTURE_CRASH},
        )
        old = cursor.fetchone()
        if old is None:
            raise StoreError(
                f"{self.path}: trial {self._shown(values)} is not stored as a crash of the "
                "infrastructure; its stored row was kept and the new one not written"
            )
        stored = dict(zip([d[0] for d in cursor.description], old, strict=True))
        # a BLOB column (the path and trace arrays) as base64 text: JSON holds no bytes
        stored = {
            k: {"base64": base64.b64encode(v).decode("ascii")} if isinstance(v, bytes) else v
            for k, v in stored.items()
        }
        metrics = dict(
            self.conn.execute(
                "SELECT metric, value FROM trial_metrics WHERE trial_key = ?", (key,)
            ).fetchall()
        )
        self.conn.execute(
            "INSERT INTO superseded_trials (trial_key, superseded_at, superseded_by_run, "
            "row_json, metrics_json) VALUES (?, ?, ?, ?, ?)",
            (key, now_iso(), run_id, canonical_json(stored), canonical_json(metrics)),
        )
        trial_id = int(stored["trial_id"])
        self.conn.execute(f"DELETE FROM {metric_layout.TABLE} WHERE trial_id = ?", (trial_id,))
        self.conn.execute("DELETE FROM trial_fields WHERE trial_key = ?", (key,))
        columns = [c for c in self.trial_columns if c not in ("trial_key", "trial_id")]
        self.conn.execute(
            f"UPDATE trials SET {', '.join(f'{c} = ?' for c in columns)} WHERE trial_key = ?",
            [*(values.get(c) for c in columns), key],
        )
        return trial_id

    def add_seeds(self, trials: Any) -> None:
        """Record the seeds stored trials stand for (a deterministic planner's one run per
        problem stands for every seed of the suite; a resume may bring new seeds)."""
        rows = [(t.key, int(seed)) for t in trials for seed in t.seeds]
        if rows:
            with self.conn:
                self.conn.execute("BEGIN")
                self.conn.executemany("INSERT OR IGNORE INTO trial_seeds VALUES (?, ?)", rows)

    def keep_median_fields(self) -> int:
        """Delete the fields of every trial but one per (planner label, problem): the trial with
        the median length among the successful ones that have fields (sorted by length, then
        seed: index (n - 1) // 2, the report's representative path), else the lowest seed.
        Returns the number of trials whose fields were deleted."""
        rows = self.conn.execute(
            "SELECT t.trial_key, t.planner_label, t.problem_key, t.seed, t.success, "
            f"v.{metric_layout.column(self._metric_id('length'))} "
            f"FROM trials t LEFT JOIN {metric_layout.TABLE} v ON v.trial_id = t.trial_id "
            "WHERE t.trial_key IN (SELECT DISTINCT trial_key FROM trial_fields)"
        ).fetchall()
        groups: dict[tuple[str, str], list[tuple[Any, ...]]] = {}
        for key, label, problem, seed, success, length in rows:
            groups.setdefault((label, problem), []).append((key, seed, success, length))
        dropped = []
        for members in groups.values():
            solved = sorted(
                (m for m in members if m[2] and m[3] is not None), key=lambda m: (m[3], m[1])
            )
            chosen = solved[(len(solved) - 1) // 2] if solved else min(members, key=lambda m: m[1])
            dropped += [(m[0],) for m in members if m[0] != chosen[0]]
        if dropped:
            with self.conn:
                self.conn.execute("BEGIN")
                self.conn.executemany("DELETE FROM trial_fields WHERE trial_key = ?", dropped)
        return len(dropped)

    def end_run(self, run_id: int, status: str) -> None:
        self.check_in_place()
        if self.field_policy == "median":
            self.keep_median_fields()
        with self.conn:
            self.conn.execute(
                "UPDATE suite_runs SET ended_at = ?, status = ? WHERE run_id = ?",
                (now_iso(), status, run_id),
            )

    def close(self) -> None:
        try:
            with contextlib.suppress(sqlite3.Error):
                self.conn.execute("PRAGMA wal_checkpoint(TRUNCATE)")
            self.conn.close()
        finally:
            self.lock.release()

    def __enter__(self) -> ResultStore:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
