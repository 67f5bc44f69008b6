"""A results store as one table: a row per trial, the same columns in the same order everywhere.

The CSV and parquet exports, `antbench.results.open(...).to_pandas()` and the store's trial
records are all made from `read_table`, so that they agree row for row. The columns: the map's and
the query's names and optima, the `trials` columns (the path and trace stay in the store),
one `param.NAME` column per planner parameter beside `params_json`, then one column per declared
metric. Every column is declared with its kind, unit and meaning (`Column`): the metrics' from the
store's metric declarations (`antbench.results.catalogue`), the parameters' from the installed
planners' declarations (`antbench.planners.parameters`), the others below. The data dictionary
written beside an export (`dictionary_rows`) is that list.
"""

from __future__ import annotations

import json
import sqlite3
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from antbench.results.catalogue import ITERATIONS, Catalogue, Metric
from antbench.results.connection import connect_checked
from antbench.results.errors import StoreError
from antbench.results.labels import installed_iteration, iteration_unit
from antbench.results.reader import declared_metrics, metric_values
from antbench.results.schema import damaged

# text; integer; real; flag (0 or 1, empty when unknown); boolean (a parameter); json (JSON text)
Kind = Literal["text", "integer", "real", "flag", "boolean", "json"]

PARAM_PREFIX = "param."
# trial columns left out of every table: the path and the trace (they stay in the store; a
# schema-2 store holds them as JSON text), and the row's integer id (the metrics' link to it)
SKIPPED = ("path", "trace", "path_json", "trace_json", "trial_id")
FRACTION_UNIT = "fraction (0.05 = 5 %; the report prints it as a percentage)"
ITERATIONS_UNIT = "the planner's own iterations, counted from 1 (the row's iteration_unit)"


@dataclass(frozen=True)
class Column:
    """One column of the table: its name, kind, unit ('' when it has none) and meaning."""

    name: str
    kind: Kind
    unit: str
    meaning: str


def _declared(name: str, kind: Kind, unit: str, meaning: str) -> tuple[str, Column]:
    return name, Column(name, kind, unit, meaning)


# The query's columns, joined from `problems` and `maps`: (column, SQL expression)
QUERY_SOURCES = (
    ("map_name", "m.name"),
    ("map_family", "m.family"),
    ("problem_name", "p.name"),
    ("optimal_cost", "p.optimal_cost"),
    ("optimal_source", "p.optimal_source"),
    ("anyangle_cost", "p.anyangle_cost"),
)

COLUMNS: dict[str, Column] = dict(
    (
        _declared("map_name", "text", "", "the map's name"),
        _declared(
            "map_family", "text", "", "the map's family (paper, random, trap, ...): the report's "
            "groups of maps",
        ),
        _declared("problem_name", "text", "", "the query's name (a map and its start and goal)"),
        _declared(
            "optimal_cost", "real", "cells", "the exact grid optimum of the query under the map's "
            "motion model (empty: the goal is unreachable); `gap_grid` is measured against it, "
            "and `gap` of a grid planner",
        ),
        _declared(
            "optimal_source", "text", "", "where optimal_cost comes from: `dijkstra` (computed) or "
            "`scen` (a MovingAI scenario that agrees with it)",
        ),
        _declared(
            "anyangle_cost", "real", "cells", "the any-angle optimum of the query (empty: "
            "unreachable or not computed); `gap` of a continuous planner (RRT* and the other OMPL "
            "planners) and `gap_anyangle` are measured against it",
        ),
        _declared(
            "trial_key", "text", "", "the trial's stable key: a hash of suite, map, query, label, "
            "parameters, seed and budget",
        ),
        _declared("run_id", "integer", "", "the `antbench run` invocation that ran the trial"),
        _declared("suite_name", "text", "", "the suite's name"),
        _declared("problem_key", "text", "", "the query's key (a hash of map, start and goal)"),
        _declared("map_key", "text", "", "the map's key (a hash of its cells and motion model)"),
        _declared(
            "planner_label", "text", "", "the suite's label for the planner and its parameters "
            "(one planner can appear under several labels)",
        ),
        _declared("planner_name", "text", "", "the planner's registry name, e.g. aco-modified"),
        _declared(
            "iteration_unit", "text", "", "what the planner's iterations are counted in (colony "
            "iterations, node expansions, RRT* samples: its declared `iteration`); the unit of "
            "budget_iterations, iter_first and iter_best in this row",
        ),
        _declared(
            "params_json", "json", "", "the planner's full parameters as JSON; each is also its "
            "own param.NAME column",
        ),
        _declared(
            "seed", "integer", "", "the seed the planner ran with (a deterministic planner runs "
            "once per query, with the suite's first seed, and stands for every seed)",
        ),
        _declared(
            "budget_iterations", "integer", "the planner's own iterations (the row's "
            "iteration_unit)",
            "the iteration budget; empty for none",
        ),
        _declared("budget_seconds", "real", "s", "the time budget; empty for none"),
        _declared("timeout_s", "real", "s", "the harness's wall-clock timeout of the trial"),
        _declared(
            "memory_mb", "real", "MB", "the worker's address-space limit for the trial; empty "
            "for none",
        ),
        _declared(
            "status", "text", "", "the planner's status (solved, exhausted, infeasible, failed) "
            "or the harness's (error, timeout, crashed, memory)",
        ),
        _declared(
            "success", "flag", "", "1 when the planner said solved and the harness found its "
            "path valid, else 0",
        ),
        _declared(
            "valid", "flag", "", "the harness's verdict on the path: 1 valid, 0 invalid, empty "
            "when there is no path",
        ),
        _declared("invalid_reason", "text", "", "why the path is invalid (valid = 0)"),
        _declared("error", "text", "", "the traceback, signal or timeout text of a failed trial"),
        _declared("stats_json", "json", "", "the planner's own counters, as it reported them"),
        _declared(
            "provenance_json", "json", "", "where the planner came from: name, class, "
            "distribution, version",
        ),
        _declared("worker", "text", "", "host:pid of the worker process that ran the trial"),
        _declared("finished_at", "text", "ISO 8601, UTC", "when the trial finished"),
        _declared(
            "peak_rss_since", "text", "", "`trial` when peak_rss_mb was reset as solve began, "
            "`process` when it is the worker's lifetime peak",
        ),
        _declared(
            "postprocess", "text", "", "the label's post-processing step (shortcut), empty for "
            "none; its results are the *_smoothed metrics",
        ),
    )
)  # fmt: skip


def metric_column(metric: Metric) -> Column:
    """A metric's column, from its declaration (the one source of its unit and meaning)."""
    if metric.unit == "fraction":
        unit = FRACTION_UNIT
    elif metric.unit == ITERATIONS:
        unit = ITERATIONS_UNIT
    elif metric.unit:
        unit = metric.unit
    else:
        unit = "count" if metric.integer else "none (a pure number)"
    meaning = f"{metric.label}: {metric.description}"
    if metric.over == "successful":
        meaning += "; empty when the trial has no valid path or the number does not exist"
    else:
        meaning += "; empty when the trial did not report it"
    return Column(metric.name, "integer" if metric.integer else "real", unit, meaning)


def param_column(
    name: str, values: Sequence[Any], meanings: Mapping[str, str] | None = None
) -> Column:
    """A parameter's column; its kind is that of its values (ints among floats make it real).
    `meanings`: planner name -> the parameter's declared meaning (`parameter_meanings`)."""
    present = [v for v in values if v is not None]
    if present and all(isinstance(v, bool) for v in present):
        kind: Kind = "boolean"
    elif present and all(isinstance(v, int) and not isinstance(v, bool) for v in present):
        kind = "integer"
    elif present and all(isinstance(v, int | float) and not isinstance(v, bool) for v in present):
        kind = "real"
    else:
        kind = "text"
    by_text: dict[str, list[str]] = {}
    for planner, text in sorted((meanings or {}).items()):
        by_text.setdefault(text, []).append(planner)
    if len(by_text) == 1:
        declared = next(iter(by_text))
    elif by_text:
        declared = "; ".join(f"{', '.join(who)}: {text}" for text, who in by_text.items())
    else:
        declared = "see `antbench planners NAME` and the planner's docs"
    meaning = (
        f"the planner parameter `{name}`: {declared} (from params_json; empty for a planner "
        "without it, or when its value is None)"
    )
    if kind == "text":
        meaning += "; a list or table value is JSON text"
    return Column(PARAM_PREFIX + name, kind, "", meaning)


def parameter_meanings(planner_names: Iterable[str]) -> dict[str, dict[str, str]]:
    """Parameter name -> {planner name: its declared meaning}, from the declarations of those
    planners that are installed under their registry name (`antbench.planners.parameters`; a
    `module:Class` target is never imported to read a store, nor a planner that is missing)."""
    from antbench.planners import registry
    from antbench.planners.parameters import parameters

    try:
        installed = registry.available()
    except Exception:  # a name claimed twice: the meanings are left out, not the table
        return {}
    out: dict[str, dict[str, str]] = {}
    for planner in sorted(set(planner_names) & set(installed)):
        try:
            declared = parameters(registry.load_info(installed[planner]))
        except Exception:  # a plugin that does not import here: its meanings are left out
            continue
        for param in declared:
            if param.meaning:
                out.setdefault(param.name, {})[planner] = param.meaning
    return out


def _param_value(value: Any, kind: Kind) -> Any:
    if value is None:
        return None
    if kind == "real":
        return float(value)
    if kind == "text" and not isinstance(value, str):
        return json.dumps(value)
    return value


def _unknown_column(name: str, values: Sequence[Any]) -> Column:
    """A `trials` column this antbench does not declare (written by a newer one): its kind is
    that of its values, as a parameter's."""
    kind = param_column(name, values).kind
    return Column(name, kind, "", "a column of the store's trials table (docs/results-schema.md)")


@dataclass(frozen=True)
class Table:
    """The store's trials as rows of plain values (None where a value is absent)."""

    path: Path
    columns: tuple[Column, ...]
    rows: tuple[tuple[Any, ...], ...]
    metrics: Catalogue  # the store's metric declarations

    @property
    def names(self) -> list[str]:
        return [c.name for c in self.columns]

    def records(self) -> Iterator[dict[str, Any]]:
        names = self.names
        for row in self.rows:
            yield dict(zip(names, row, strict=True))

    def __len__(self) -> int:
        return len(self.rows)


def read_table(db: str | Path) -> Table:
    """The store at `db` as a Table; StoreError when it is not a readable store."""
    db = Path(db)
    conn = connect_checked(db)
    try:
        return _read(conn, db)
    except sqlite3.DatabaseError as error:  # read after the store's check: damaged all the same
        raise StoreError(damaged(db, str(error))) from None
    finally:
        conn.close()


def _read(conn: sqlite3.Connection, db: Path) -> Table:
    trial_columns = [
        row[1] for row in conn.execute("PRAGMA table_info(trials)") if row[1] not in SKIPPED
    ]
    problem_columns = {row[1] for row in conn.execute("PRAGMA table_info(problems)")}
    query_sources = [  # a store written before anyangle_cost existed has NULL there
        (name, "NULL" if source.startswith("p.") and source[2:] not in problem_columns else source)
        for name, source in QUERY_SOURCES
    ]
    selected = [f"{source} AS {name}" for name, source in query_sources]
    selected += [f't."{name}"' for name in trial_columns]
    cursor = conn.execute(
        f"SELECT t.trial_key, {', '.join(selected)} FROM trials t "
        "LEFT JOIN problems p ON p.problem_key = t.problem_key "
        "LEFT JOIN maps m ON m.map_key = t.map_key "
        "ORDER BY t.suite_name, m.name, p.name, t.planner_label, t.seed, t.trial_key"
    )
    base = [*(name for name, _ in query_sources), *trial_columns]
    raw = [(key, list(values)) for key, *values in cursor]
    if "planner_name" in base:  # each row's iteration unit, beside its planner's name
        at = base.index("planner_name")
        declared_iterations = _declared_iterations(conn)
        base.insert(at + 1, "iteration_unit")
        for _, row in raw:
            label = row[base.index("planner_label")] if "planner_label" in base else None
            run = row[base.index("run_id")] if "run_id" in base else None
            text = declared_iterations.get((run, label)) or installed_iteration(str(row[at]))
            row.insert(at + 1, iteration_unit(text))
    declared = declared_metrics(conn)
    metrics = [m for m in declared.values() if m.name not in base]
    values = metric_values(conn)

    params_at = base.index("params_json") if "params_json" in base else None
    params = [_params(row[params_at]) if params_at is not None else {} for _, row in raw]
    names = sorted({name for own in params for name in own})
    at = base.index("planner_name") if "planner_name" in base else None
    meanings = parameter_meanings({row[at] for _, row in raw} if at is not None else ())
    param_columns = [
        param_column(n, [own.get(n) for own in params], meanings.get(n)) for n in names
    ]

    columns = [
        COLUMNS.get(name) or _unknown_column(name, [row[i] for _, row in raw])
        for i, name in enumerate(base)
    ]
    for i, column in enumerate(columns):  # text is text in every export, whatever SQLite held
        if column.kind in ("text", "json"):
            for _, row in raw:
                if row[i] is not None and not isinstance(row[i], str):
                    row[i] = str(row[i])
    cut = params_at + 1 if params_at is not None else len(columns)
    columns[cut:cut] = param_columns
    columns += [metric_column(m) for m in metrics]
    rows = []
    for (key, row), own in zip(raw, params, strict=True):
        cells = [_param_value(own.get(c.name[len(PARAM_PREFIX) :]), c.kind) for c in param_columns]
        measured = values.get(key, {})
        figures = [_metric_value(measured.get(m.name), m) for m in metrics]
        rows.append((*row[:cut], *cells, *row[cut:], *figures))
    return Table(db, tuple(columns), tuple(rows), declared)


def _declared_iterations(conn: sqlite3.Connection) -> dict[tuple[Any, Any], str]:
    """(run id, label) -> the planner's declared `iteration`, from `run_labels` (none for a
    store written before it was stored)."""
    columns = {row[1] for row in conn.execute("PRAGMA table_info(run_labels)")}
    if "iteration" not in columns:
        return {}
    query = "SELECT run_id, planner_label, iteration FROM run_labels WHERE iteration <> ''"
    return {(run, label): text for run, label, text in conn.execute(query)}


def _params(text: str | None) -> dict[str, Any]:
    try:
        value = json.loads(text) if text else {}
    except ValueError:
        return {}
    return value if isinstance(value, dict) else {}


def _metric_value(value: float | None, metric: Metric) -> float | int | None:
    if value is None:
        return None
    return int(value) if metric.integer else value


def dictionary_rows(table: Table) -> list[tuple[str, str, str, str]]:
    """(column, kind, unit, meaning) of every column, in the table's order."""
    return [(c.name, c.kind, c.unit, c.meaning) for c in table.columns]


def dictionary_path(out: str | Path) -> Path:
    """Where the data dictionary of an export at `out` is written: `NAME.columns.csv` beside it."""
    out = Path(out)
    return out.with_name(f"{out.stem}.columns.csv")
