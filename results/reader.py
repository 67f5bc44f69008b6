"""Read a results store (docs/results-schema.md) with plain sqlite3 into plain records.

Only the schema is shared with the harness: nothing here imports a planner or the harness. Paths
and traces are read on demand, because a large store holds far more of them than a report draws.
"""

from __future__ import annotations

import json
import math
import sqlite3
import sys
import zlib
from collections.abc import Iterable, Mapping, Sequence
from contextlib import closing
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from antbench.results.arrays import decode_path, decode_trace, path_from_json, trace_from_json
from antbench.results.catalogue import Catalogue, Metric
from antbench.results.connection import check_schema, connect, has_table
from antbench.results.errors import StoreError
from antbench.results.fields import decode
from antbench.results.labels import (
    LabelRecord,
    complete_declarations,
    installed_iteration,
    iteration_unit,
    read_labels,
    read_report_settings,
)
from antbench.results.schema import SCHEMA_VERSION, damaged

# Trial columns read into every TrialRecord (the metrics come from `trial_metrics`).
_TRIAL_COLUMNS = (
    "trial_key",
    "run_id",
    "suite_name",
    "problem_key",
    "map_key",
    "planner_label",
    "planner_name",
    "params_json",
    "seed",
    "status",
    "success",
    "valid",
    "invalid_reason",
    "finished_at",
    "budget_iterations",
    "budget_seconds",
)


def _json(text: str | None, default: Any) -> Any:
    if text is None or text == "":
        return default
    try:
        return json.loads(text)
    except ValueError:
        return default


def _float(value: Any) -> float:
    """A REAL column as a float; NULL becomes nan so that arrays stay numeric."""
    return math.nan if value is None else float(value)


@dataclass(frozen=True)
class MapRecord:
    map_key: str
    name: str
    family: str
    height: int
    width: int
    connectivity: int
    corner_cutting: bool
    blocked: np.ndarray
    spec: dict[str, Any] = field(default_factory=dict)

    def grid(self) -> Any:
        """The map as an `antbench.maps.grid.GridMap` with its stored motion model."""
        from antbench.maps.grid import GridMap, MotionModel

        motion = MotionModel(connectivity=self.connectivity, corner_cutting=self.corner_cutting)  # type: ignore[arg-type]
        return GridMap(self.blocked, name=self.name, motion=motion)


@dataclass(frozen=True)
class ProblemRecord:
    problem_key: str
    map_key: str
    name: str
    start: tuple[int, int]
    goal: tuple[int, int]
    optimal_cost: float | None
    optimal_source: str | None
    anyangle_cost: float | None = None  # the any-angle optimum (None: unreachable, not computed)
    anyangle_note: str | None = None  # why anyangle_cost is None


@dataclass(frozen=True)
class SuiteRun:
    run_id: int
    suite_name: str
    suite_path: str
    suite_text: str
    suite_hash: str
    antbench_version: str
    versions: dict[str, str]
    python: str
    host: str
    cpu: str
    git_commit: str | None
    started_at: str | None
    ended_at: str | None
    status: str
    # the suite's `[report]` table as stored (`suite_runs.report_json`; {} in an older store)
    report: dict[str, Any] = field(default_factory=dict)


@dataclass
class TrialRecord:
    """One finished trial: its outcome columns and its metrics (absent means unknown)."""

    trial_key: str
    run_id: int
    suite_name: str
    problem_key: str
    map_key: str
    planner_label: str
    planner_name: str
    seed: int
    status: str
    success: bool
    valid: bool | None
    invalid_reason: str | None
    finished_at: str | None
    budget_iterations: float = math.nan
    budget_seconds: float = math.nan
    params_json: str | None = None
    metrics: dict[str, float] = field(default_factory=dict)
    # the suite seeds this trial stands for: its own seed, or every seed for a deterministic
    # planner's one run per problem (`trial_seeds`); pairing uses them
    seeds: tuple[int, ...] = ()

    def __post_init__(self) -> None:
        if not self.seeds:
            self.seeds = (self.seed,)

    @property
    def reused(self) -> bool:
        """The trial stands for seeds it did not run with (a deterministic planner's)."""
        return self.seeds != (self.seed,)

    @cached_property
    def params(self) -> dict[str, Any]:
        return _json(self.params_json, {})

    def value(self, metric: str) -> float:
        """The trial's value of a catalogue metric; nan when it has none."""
        return self.metrics.get(metric, math.nan)


# the trace columns a LengthCurve is made of
CURVE_COLUMNS = frozenset({"iteration", "seconds", "best_cost", "best_length"})


@dataclass(frozen=True)
class LengthCurve:
    """A trial's best path length so far (inf before a first solution) by iteration and time.

    Read from the stored trace (`antbench.planners.api.Trace.to_dict()`), but not that trace: one
    series only, the length, on the same scale for every planner. `best_length` is the trace's
    `best_length` series when the planner records one, else its `best_cost` (the planner's own
    objective, which is the length for most planners).
    """

    iteration: np.ndarray
    seconds: np.ndarray
    best_length: np.ndarray

    @classmethod
    def from_columns(cls, columns: Mapping[str, np.ndarray]) -> LengthCurve:
        """The curve of a trace's columns (`antbench.results.arrays.decode_trace`)."""

        def column(name: str) -> np.ndarray:
            try:
                array = np.asarray(columns.get(name, ()), dtype=float).reshape(-1)
            except (TypeError, ValueError):
                return np.zeros(0)
            return array

        # A planner whose own cost is not the path length (aco-modified counts turns) also
        # records `best_length`; curves use it so that every planner is on the same scale.
        best = column("best_length") if len(columns.get("best_length", ())) else column("best_cost")
        best = best.copy()
        best[np.isnan(best)] = math.inf  # a missing cost is "no path yet"
        iteration, seconds = column("iteration"), column("seconds")
        n = min(len(iteration), len(seconds), len(best))
        return cls(iteration[:n], seconds[:n], best[:n])

    @classmethod
    def from_json(cls, text: str | None) -> LengthCurve:
        """The curve of a trace as JSON (`Trace.to_dict()`, a schema-2 store's `trace_json`)."""
        return cls.from_columns(trace_from_json(text))

    @classmethod
    def from_blob(cls, blob: bytes | None) -> LengthCurve:
        """The curve of a stored trace (`trials.trace`), decoding only the columns it reads."""
        return cls.from_columns(decode_trace(blob, CURVE_COLUMNS))


@dataclass
class Results:
    """Everything a report needs from one store, keyed for quick lookup."""

    path: Path
    runs: list[SuiteRun]
    maps: dict[str, MapRecord]
    problems: dict[str, ProblemRecord]
    trials: list[TrialRecord]
    metrics: Catalogue = field(default_factory=lambda: Catalogue([]))
    # each run's labels in suite order, with what their planners declare (`run_labels`; empty
    # for a store written before the table existed)
    label_records: list[LabelRecord] = field(default_factory=list)

    @cached_property
    def trials_by_problem(self) -> dict[str, list[TrialRecord]]:
        """Problem key -> its trials in store order, built once (figures look problems up by
        the hundred in a large store; `trials` is not changed after loading)."""
        out: dict[str, list[TrialRecord]] = {}
        for trial in self.trials:
            out.setdefault(trial.problem_key, []).append(trial)
        return out

    @cached_property
    def trials_by_map(self) -> dict[str, list[TrialRecord]]:
        """Map key -> its trials in store order, built once (as `trials_by_problem`)."""
        out: dict[str, list[TrialRecord]] = {}
        for trial in self.trials:
            out.setdefault(trial.map_key, []).append(trial)
        return out

    @property
    def labels(self) -> list[str]:
        """Planner labels, sorted (the store's row order is the order trials finished in)."""
        return sorted({t.planner_label for t in self.trials})

    @property
    def families(self) -> list[str]:
        return sorted({self.family_of(t) for t in self.trials})

    def family_of(self, trial: TrialRecord) -> str:
        record = self.maps.get(trial.map_key)
        return record.family if record is not None else "unknown"

    def planner_names(self) -> dict[str, str]:
        """Label -> registry name (the last trial's, if a label was reused)."""
        return {t.planner_label: t.planner_name for t in self.trials}

    def iteration_units(self) -> dict[str, str]:
        """Label -> the unit its planner's iterations are counted in ("colony iterations",
        "node expansions"): from the planner's declaration stored with the run (the latest run's),
        else, for a store written before it was stored, the installed planner's."""
        names = self.planner_names()
        declared: dict[str, str] = {}
        for record in self.label_records:  # runs in order: the latest declaration stands
            if names.get(record.label) == record.planner_name and record.iteration:
                declared[record.label] = record.iteration
        return {
            label: iteration_unit(declared.get(label) or installed_iteration(name))
            for label, name in names.items()
        }

    def paths(self, trial_keys: Iterable[str]) -> dict[str, np.ndarray]:
        """Trial key -> (N, 2) path, read on demand (paths are the bulk of a store)."""
        return _read_arrays(self.path, "path", trial_keys)

    def length_curves(self, trial_keys: Iterable[str]) -> dict[str, LengthCurve]:
        """Trial key -> its LengthCurve, read on demand from the stored traces."""
        return _read_arrays(self.path, "trace", trial_keys)

    def field_trials(self, name: str) -> set[str]:
        """The keys of the trials that have a stored field `name` (none in a store written before
        `trial_fields` existed)."""
        with closing(connect(self.path, check=False)) as conn:
            if not has_table(conn, "trial_fields"):
                return set()
            query = "SELECT trial_key FROM trial_fields WHERE name = ?"
            return {row[0] for row in conn.execute(query, (name,))}

    def fields(self, trial_key: str) -> dict[str, np.ndarray]:
        """A trial's stored fields (`Result.extras`, e.g. "pheromone"), decoded; {} when none."""
        with closing(connect(self.path, check=False)) as conn:
            if not has_table(conn, "trial_fields"):
                return {}
            rows = conn.execute(
                "SELECT name, dtype, shape_json, data FROM trial_fields WHERE trial_key = ?",
                (trial_key,),
            ).fetchall()
        out = {}
        for name, dtype, shape, blob in rows:
            try:
                out[name] = decode(dtype, shape, blob)
            except (ValueError, TypeError, zlib.error) as error:
                raise StoreError(
                    f"{self.path}: the stored field {name!r} of trial {trial_key[:12]} does not "
                    f"decode ({error})"
                ) from None
        return out

    def details(self, trial_key: str) -> dict[str, Any]:
        """A trial's planner counters (`stats`), error message and timeout, read on demand."""
        with closing(connect(self.path)) as conn:
            row = conn.execute(
                "SELECT stats_json, error, timeout_s FROM trials WHERE trial_key = ?", (trial_key,)
            ).fetchone()
        if row is None:
            return {}
        return {"stats": _json(row[0], {}), "error": row[1], "timeout_s": row[2]}


# (binary column of schema 3, its JSON column in schema 2, decode the one, parse the other)
_ARRAY_COLUMNS = {
    "path": ("path", "path_json", decode_path, path_from_json),
    "trace": ("trace", "trace_json", LengthCurve.from_blob, LengthCurve.from_json),
}


def _read_arrays(db: Path, kind: str, keys: Iterable[str]) -> dict[str, Any]:
    """Trial key -> its decoded path or trace (`kind`), from whichever column the store's schema
    has; a blob that does not decode is a StoreError naming the trial."""
    binary, legacy, decode, parse = _ARRAY_COLUMNS[kind]
    wanted = list(dict.fromkeys(keys))
    out: dict[str, Any] = {}
    with closing(connect(db, check=False)) as conn:
        try:
            present = {row[1] for row in conn.execute("PRAGMA table_info(trials)")}
            column, read = (binary, decode) if binary in present else (legacy, parse)
            for start in range(0, len(wanted), 500):
                chunk = wanted[start : start + 500]
                marks = ",".join("?" * len(chunk))
                query = f"SELECT trial_key, {column} FROM trials WHERE trial_key IN ({marks})"
                for key, value in conn.execute(query, chunk):
                    try:
                        out[key] = read(value)
                    except ValueError as error:
                        raise StoreError(
                            f"{db}: the stored {kind} of trial {key[:12]} does not decode ({error})"
                        ) from None
        except sqlite3.DatabaseError as error:
            raise StoreError(damaged(db, str(error))) from None
    return out


def _real(value: Any) -> float | None:
    return None if value is None else float(value)


def _rows(conn: sqlite3.Connection, table: str, columns: Sequence[str]) -> list[dict[str, Any]]:
    """The table's rows in the order they were written: by rowid, or for `trials` by `trial_id`
    where it has one (schema 3 on, its rowid; schema 5's `trials` is a view, which has none)."""
    order = "rowid"
    if table == "trials":
        present = {row[1] for row in conn.execute("PRAGMA table_info(trials)")}
        order = "trial_id" if "trial_id" in present else "rowid"
    cursor = conn.execute(f"SELECT {', '.join(columns)} FROM {table} ORDER BY {order}")
    return [dict(zip(columns, row, strict=True)) for row in cursor]


def _map_record(row: dict[str, Any], db: Path) -> MapRecord:
    height, width = int(row["height"]), int(row["width"])
    bits = np.unpackbits(np.frombuffer(row["blocked"] or b"", dtype=np.uint8), count=height * width)
    if bits.size != height * width:
        raise StoreError(
            f"{db}: map {row['name']!r} has a blocked BLOB shorter than {height}x{width}"
        )
    return MapRecord(
        map_key=row["map_key"],
        name=row["name"] or row["map_key"],
        family=row["family"] or "unknown",
        height=height,
        width=width,
        connectivity=int(row["connectivity"] or 8),
        corner_cutting=bool(row["corner_cutting"]),
        blocked=bits.reshape(height, width).astype(bool),
        spec=_json(row["spec_json"], {}),
    )


def _shared(text: str | None) -> str | None:
    return None if text is None else sys.intern(text)


def _trial_record(
    row: dict[str, Any], metrics: dict[str, float], seeds: tuple[int, ...] = ()
) -> TrialRecord:
    # the strings a label's or a problem's trials repeat, one object each (SQLite returns a new
    # one per row: thousands of copies in a large store, and in every forked drawing worker)
    return TrialRecord(
        trial_key=row["trial_key"],
        run_id=int(row["run_id"] or 0),
        suite_name=_shared(row["suite_name"] or ""),
        problem_key=_shared(row["problem_key"]),
        map_key=_shared(row["map_key"]),
        planner_label=_shared(row["planner_label"]),
        planner_name=_shared(row["planner_name"] or row["planner_label"]),
        seed=int(row["seed"]),
        status=_shared(row["status"] or ""),
        success=bool(row["success"]),
        valid=None if row["valid"] is None else bool(row["valid"]),
        invalid_reason=row["invalid_reason"],
        finished_at=row["finished_at"],
        params_json=_shared(row["params_json"]),
        budget_iterations=_float(row["budget_iterations"]),
        budget_seconds=_float(row["budget_seconds"]),
        metrics=metrics,
        seeds=seeds,
    )


def metric_values(conn: sqlite3.Connection) -> dict[str, dict[str, float]]:
    """trial_key -> {metric: value}, from the long `trial_metrics` table in one pass."""
    out: dict[str, dict[str, float]] = {}
    for key, metric, value in conn.execute("SELECT trial_key, metric, value FROM trial_metrics"):
        out.setdefault(key, {})[sys.intern(metric)] = float(value)
    return out


def _stood_for(conn: sqlite3.Connection) -> dict[str, tuple[int, ...]]:
    """trial_key -> the seeds it stands for, sorted; empty for a store written before
    `trial_seeds` existed (each trial then stands for its own seed)."""
    # a view in schema 5 (antbench.results.trial_layout)
    kinds = ("table", "view")
    tables = {r[0] for r in conn.execute("SELECT name, type FROM sqlite_master") if r[1] in kinds}
    if "trial_seeds" not in tables:
        return {}
    out: dict[str, list[int]] = {}
    for key, seed in conn.execute("SELECT trial_key, seed FROM trial_seeds ORDER BY seed"):
        out.setdefault(key, []).append(int(seed))
    return {key: tuple(seeds) for key, seeds in out.items()}


def declared_metrics(conn: sqlite3.Connection, planner_names: Iterable[str] = ()) -> Catalogue:
    """The metric declarations the writer recorded (plugins need not be installed to read).
    With `planner_names` (the store's), the declarations of an older writer are completed
    from the installed ones (`antbench.results.labels.complete_declarations`)."""
    declared = [
        {**_json(text, {}), "name": name}
        for name, text in conn.execute("SELECT name, declaration_json FROM metrics ORDER BY rowid")
    ]
    if planner_names:
        declared = complete_declarations(declared, planner_names)
    return Catalogue([Metric.from_declaration(values) for values in declared])


def load_results(db: str | Path) -> Results:
    """Load runs, maps, problems and trial metrics; StoreError when the file is not a store."""
    db = Path(db)
    conn = connect(db)
    try:
        try:
            check_schema(conn, db)
            run_columns = [f.name for f in SuiteRun.__dataclass_fields__.values()]
            run_columns[run_columns.index("versions")] = "versions_json"
            run_columns.remove("report")
            settings = read_report_settings(conn)
            runs = [
                SuiteRun(
                    versions=_json(row.pop("versions_json"), {}),
                    report=settings.get(row["run_id"], {}),
                    **row,
                )
                for row in _rows(conn, "suite_runs", run_columns)
            ]
            map_columns = [
                "map_key",
                "name",
                "family",
                "height",
                "width",
                "connectivity",
                "corner_cutting",
                "blocked",
                "spec_json",
            ]
            maps = {r["map_key"]: _map_record(r, db) for r in _rows(conn, "maps", map_columns)}
            problem_columns = [
                "problem_key",
                "map_key",
                "name",
                "start_row",
                "start_col",
                "goal_row",
                "goal_col",
                "optimal_cost",
                "optimal_source",
            ]
            present = {row[1] for row in conn.execute("PRAGMA table_info(problems)")}
            problem_columns += [c for c in ("anyangle_cost", "anyangle_note") if c in present]
            problems = {
                r["problem_key"]: ProblemRecord(
                    problem_key=r["problem_key"],
                    map_key=r["map_key"],
                    name=r["name"] or r["problem_key"],
                    start=(int(r["start_row"]), int(r["start_col"])),
                    goal=(int(r["goal_row"]), int(r["goal_col"])),
                    optimal_cost=None if r["optimal_cost"] is None else float(r["optimal_cost"]),
                    optimal_source=r["optimal_source"],
                    anyangle_cost=_real(r.get("anyangle_cost")),
                    anyangle_note=r.get("anyangle_note"),
                )
                for r in _rows(conn, "problems", problem_columns)
            }
            values = metric_values(conn)
            seeds = _stood_for(conn)
            trials = [
                _trial_record(r, values.get(r["trial_key"], {}), seeds.get(r["trial_key"], ()))
                for r in _rows(conn, "trials", _TRIAL_COLUMNS)
            ]
            metrics = declared_metrics(conn, {t.planner_name for t in trials})
            label_records = read_labels(conn)
        except sqlite3.OperationalError as error:
            raise StoreError(
                f"{db}: does not match results schema {SCHEMA_VERSION} ({error})"
            ) from None
        except sqlite3.DatabaseError as error:
            raise StoreError(damaged(db, str(error))) from None
    finally:
        conn.close()
    return Results(
        path=db,
        runs=runs,
        maps=maps,
        problems=problems,
        trials=trials,
        metrics=metrics,
        label_records=label_records,
    )
