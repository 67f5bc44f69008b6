"""Exports of a results store: CSV and parquet (one row per trial, with a data dictionary beside
them; `antbench.results.table`) and OMPL's benchmark log format.

OMPL's `ompl_benchmark_statistics` (in the `ompl` wheel) reads one experiment per log file into the
SQLite database that Planner Arena shows; we write one log per (suite, problem), one "planner" per
planner label, one run per seed. The format is the one `ompl::tools::Benchmark` writes.
"""

from __future__ import annotations

import csv
import json
import math
import re
import sqlite3
from collections import defaultdict
from pathlib import Path
from typing import Any

from antbench.results.arrays import decode_trace, trace_from_json
from antbench.results.atomic import not_the_store, replacing, write_text
from antbench.results.catalogue import Metric
from antbench.results.connection import connect_checked
from antbench.results.errors import ExportError, MissingExtraError
from antbench.results.reader import declared_metrics, metric_values
from antbench.results.table import Table, dictionary_path, dictionary_rows, read_table

# status values in the order of the OMPL log's `status` enum
STATUSES = ("solved", "exhausted", "infeasible", "failed", "error", "timeout", "crashed", "memory")

# (OMPL run property, type, trial column): the trial's outcome; the metrics' properties follow,
# as their catalogue declarations name them (`ompl_property`).
OUTCOME_PROPERTIES = (
    ("solved", "BOOLEAN", "success"),
    ("status", "ENUM", "status"),
    ("valid", "BOOLEAN", "valid"),
    ("seed", "INTEGER", "seed"),
)


def run_properties(metrics: list[Metric]) -> list[tuple[str, str, str]]:
    """(OMPL property, type, column or metric name): the outcome, then each exported metric."""
    exported = [(m.ompl_property, m.ompl_type, m.name) for m in metrics if m.ompl_property]
    time_first = sorted(exported, key=lambda p: p[0] != "time")  # OMPL's readers expect time
    return [*time_first[:1], *OUTCOME_PROPERTIES, *time_first[1:]]


def _connect(db_path: str | Path) -> sqlite3.Connection:
    """The store, read-only and checked (`antbench.results.connection`), rows by column name."""
    conn = connect_checked(db_path)
    conn.row_factory = sqlite3.Row
    return conn


def export_csv(db_path: str | Path, out: str | Path) -> int:
    """Write one CSV row per trial (`antbench.results.table`) and its data dictionary beside it
    (`dictionary_path`); returns the row count. Neither may be the store itself."""
    _outputs_spare_the_store(db_path, out)
    table = read_table(db_path)
    with replacing(out, "w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        writer.writerow(table.names)
        for row in table.rows:
            writer.writerow(["" if v is None else v for v in row])
    write_dictionary(table, dictionary_path(out))
    return len(table)


def _outputs_spare_the_store(db_path: str | Path, out: str | Path) -> None:
    """Refuse, before reading anything, an output or data dictionary that is the store."""
    not_the_store(out, db_path)
    not_the_store(dictionary_path(out), db_path)


def write_dictionary(table: Table, path: str | Path) -> Path:
    """The data dictionary: one CSV row per column of the export (column, kind, unit, meaning)."""
    with replacing(path, "w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        writer.writerow(("column", "kind", "unit", "meaning"))
        writer.writerows(dictionary_rows(table))
    return Path(path)


PARQUET_HINT = "pip install 'antbench[parquet]'"
# the pyarrow type of each column kind
_ARROW_TYPES = {
    "text": "string",
    "json": "string",
    "integer": "int64",
    "flag": "int64",
    "real": "float64",
    "boolean": "bool_",
}


def export_parquet(db_path: str | Path, out: str | Path) -> int:
    """Write the same table as the CSV as a parquet file (each column's kind, unit and meaning in
    its field metadata) and its data dictionary beside it; returns the row count."""
    _outputs_spare_the_store(db_path, out)
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError as error:
        raise MissingExtraError(
            f"export --format parquet needs pyarrow ({error}); install it with {PARQUET_HINT}"
        ) from None
    table = read_table(db_path)
    fields, arrays = [], []
    for index, column in enumerate(table.columns):
        kind = getattr(pa, _ARROW_TYPES[column.kind])()
        metadata = {"kind": column.kind, "unit": column.unit, "meaning": column.meaning}
        fields.append(pa.field(column.name, kind, metadata=metadata))
        arrays.append(pa.array([row[index] for row in table.rows], type=kind))
    arrow = pa.Table.from_arrays(arrays, schema=pa.schema(fields))
    with replacing(out, "wb") as handle:
        pq.write_table(arrow, handle)
    write_dictionary(table, dictionary_path(out))
    return len(table)


def _value(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ""
    return str(value)


def _one_line(value: Any) -> str:
    return re.sub(r"\s+", " ", str(value)).strip()


def _safe_name(text: str) -> str:
    """A file name from free text: no path separators, and never hidden (no leading dot)."""
    return re.sub(r"[^A-Za-z0-9._#-]+", "_", text).strip("._") or "experiment"


def export_ompl_logs(db_path: str | Path, out_dir: str | Path) -> list[Path]:
    """Write one OMPL benchmark log per (suite, problem) into `out_dir`; returns the files."""
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ExportError(f"{out}: exists and is not a folder (ompl-log writes a folder of logs)")
    conn = _connect(db_path)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        conn.close()
        raise ExportError(f"{out}: cannot make the folder ({error.strerror or error})") from None
    experiments: dict[tuple[str, str], list[sqlite3.Row]] = defaultdict(list)
    for row in conn.execute(
        "SELECT t.*, p.name AS problem_name, p.optimal_cost AS optimal_cost, p.start_row, "
        "p.start_col, p.goal_row, p.goal_col, m.name AS map_name, m.family AS map_family "
        "FROM trials t JOIN problems p ON p.problem_key = t.problem_key "
        "JOIN maps m ON m.map_key = t.map_key ORDER BY t.planner_label, t.seed"
    ):
        experiments[(row["suite_name"], row["problem_key"])].append(row)
    runs_info = {
        r["suite_name"]: r
        for r in conn.execute("SELECT * FROM suite_runs ORDER BY run_id")  # the latest run wins
    }
    properties = run_properties(list(declared_metrics(conn).values()))
    values = metric_values(conn)
    logs: list[tuple[Path, str]] = []
    used: set[str] = set()
    for (suite_name, _), rows in sorted(
        experiments.items(), key=lambda kv: (kv[0][0], kv[1][0]["problem_name"])
    ):
        info = runs_info.get(suite_name)
        name = _safe_name(f"{suite_name}-{rows[0]['problem_name']}")
        while name in used:
            name += "_"
        used.add(name)
        text = _experiment_log(suite_name, rows, info, properties, values)
        logs.append((out / f"{name}.log", text))
    conn.close()
    for path, _ in logs:  # every name checked before the first is written
        not_the_store(path, db_path)
    return [write_text(path, text) for path, text in logs]


def _experiment_log(
    suite_name: str,
    rows: list[sqlite3.Row],
    info: sqlite3.Row | None,
    properties: list[tuple[str, str, str]],
    values: dict[str, dict[str, float]],
) -> str:
    first = rows[0]
    by_label: dict[str, list[sqlite3.Row]] = defaultdict(list)
    for row in rows:
        by_label[row["planner_label"]].append(row)
    version = info["antbench_version"] if info is not None and info["antbench_version"] else "0"
    props = [
        f"suite TEXT = {_one_line(suite_name)}",
        f"map TEXT = {_one_line(first['map_name'])}",
        f"map_family TEXT = {_one_line(first['map_family'])}",
        f"start TEXT = {first['start_row']},{first['start_col']}",
        f"goal TEXT = {first['goal_row']},{first['goal_col']}",
    ]
    if first["optimal_cost"] is not None:  # the reader cannot take an empty property value
        props.append(f"optimal_cost REAL = {_value(first['optimal_cost'])}")
    lines = [
        f"antbench version {version}",
        f"Experiment {_one_line(suite_name)}/{_one_line(first['problem_name'])}",
        f"{len(props)} experiment properties",
        *props,
        f"Running on {_one_line(info['host']) if info is not None else 'unknown'}",
        f"Starting at {info['started_at'] if info is not None else first['finished_at']}",
        "<<<|",
        *[
            line
            for line in (info["suite_text"] if info is not None else "").splitlines()
            if not line.startswith(("|>>>", "<<<|"))
        ],
        "|>>>",
        "<<<|",
        _one_line(info["cpu"]) if info is not None else "",
        "|>>>",
        f"{first['seed']} is the random seed",
        f"{_value(max((r['timeout_s'] or 0.0) for r in rows))} seconds per run",
        f"{_value(max((r['memory_mb'] or 0.0) for r in rows))} MB per run",
        f"{max(len(v) for v in by_label.values())} runs per planner",
        f"{_value(sum(values.get(r['trial_key'], {}).get('runtime_s', 0.0) for r in rows))} "
        "seconds spent to collect the data",
        "1 enum type",
        "status|" + "|".join(STATUSES),
        f"{len(by_label)} planners",
    ]
    for label, runs in by_label.items():
        params = json.loads(runs[0]["params_json"] or "{}")
        lines.append(_one_line(label))
        lines.append(f"{len(params) + 1} common properties")
        lines.append(f"planner = {_one_line(runs[0]['planner_name'])}")
        lines.extend(f"{_one_line(k)} = {_one_line(json.dumps(v))}" for k, v in params.items())
        lines.append(f"{len(properties)} properties for each run")
        lines.extend(f"{name} {kind}" for name, kind, _ in properties)
        lines.append(f"{len(runs)} runs")
        row_columns = set(runs[0].keys())
        for run in runs:
            own = values.get(run["trial_key"], {})
            cells = []
            for _, kind, column in properties:
                value = run[column] if column in row_columns else own.get(column)
                if kind == "ENUM":
                    value = STATUSES.index(value) if value in STATUSES else ""
                elif kind == "INTEGER" and isinstance(value, float):
                    value = int(value)
                cells.append(_value(value))
            lines.append("".join(f"{v}; " for v in cells))
        lines.append("3 progress properties for each run")
        lines.extend(["time REAL", "best cost REAL", "iterations INTEGER"])
        lines.append(f"{len(runs)} runs")
        for run in runs:
            lines.append(_progress_line(_trace_of(run)))
        lines.append(".")
    return "\n".join(lines) + "\n"


def _trace_of(run: sqlite3.Row) -> dict[str, list]:
    """A trial row's trace columns, from `trace` (schema 3) or `trace_json` (schema 2)."""
    if "trace" in run.keys():  # noqa: SIM118 (a Row's `in` looks at its values)
        columns = decode_trace(run["trace"])
    else:
        columns = trace_from_json(run["trace_json"])
    return {name: values.tolist() for name, values in columns.items()}


def _progress_line(trace: dict[str, list]) -> str:
    """`t,cost,iter,;` per sample, one sample per distinct time (OMPL's progress key is time)."""
    seen: set[float] = set()
    samples = []
    for t, cost, it in zip(
        trace.get("seconds", []),
        trace.get("best_cost", []),
        trace.get("iteration", []),
        strict=False,
    ):
        if t is None or not math.isfinite(t) or t in seen:
            continue
        seen.add(t)
        samples.append(f"{_value(t)},{_value(cost)},{_value(it)},;")
    return "".join(samples)
