"""What a trial costs in a results store's file, by planner: the bytes its rows add.

    python -m studies.store_bytes RESULTS.db [...]   # from the checkout's root
    python -m studies.store_bytes --breakdown RESULTS.db   # and where each trial's bytes are

Per planner: a copy of the store that keeps only that planner's trials (their metrics, seeds and
fields), compacted (`VACUUM`), less a copy that keeps no trial, divided by the planner's trials.
So the figure is what the file grows by per trial, pages, indexes and all, not the length of one
column; the maps, problems, runs and (schema 5) the rows shared by a label's trials are the same in
both copies and cancel. `--breakdown` adds, per planner, the bytes per trial of each table and
index (SQLite's `dbstat`: pages, of them unused) and the stored bytes of each column of the
trial's row (its record: an integer's 0-8 bytes, a real's 8, a text's or blob's length). A file
grows a page at a time, so the figure is exact to a page per table over the planner's trials
(a 16 KB page over 180 trials: 91 B per table). The copies are made in a temporary folder; the
store is only read.

    python -m studies.store_bytes --columns RESULTS.db   # and what each trace column costs
    python -m studies.store_bytes --against ../main RESULTS.db [...]   # this checkout and another
    python -m studies.store_bytes --colonies 50   # every installed colony's trace, no store
    python -m studies.store_bytes --against ../base --thin 200 RESULTS.db   # a bounded trace

`--colonies SIZE` runs every installed colony (`aco-*`) on a random SIZE x SIZE map (density 0.2,
corner to corner, 8-connected, `antbench.planners.testing.random_map`) for 200 iterations (a 5 s
budget), three seeds, and prints the mean bytes of its trace blob as this checkout writes it: for
colonies no suite's store holds.

`--columns` prints, per planner, the mean bytes of its trace blobs as this checkout writes them and
what each column costs in them: the blob's bytes less those of the blob written without it (with
its code: how `antbench.results.arrays` stored it, most often).

`--against CHECKOUT` compares what two versions write for the same trials: each checkout (its
own `.venv`, in a process of its own) copies the store with every path and trace blob decoded and
written again by its own `antbench.results.arrays` (the values are the same, the seconds to the
same ticks; the store must be of a schema both read), and the figures above are printed for both
copies; then, in `--rounds` rounds alternating the two, each checkout's CPU per trial to write
its blobs (`encode_trace`, `encode_path`) and to read its copy (`load_results`, then the paths
and length curves of every trial, as the report does).
`--thin ROWS` (with `--against`): this checkout writes the traces as a run of it would store them,
the colonies' `stagnation` and `mean_ant_cost` to their resolutions
(`antbench.planners.aco.engine.RESOLUTIONS`: the same np.round the colony applies after its run,
on the same values) and every trace through the harness's bounds of ROWS rows and TRACE_BYTES
(`antbench.benchmarks.trace_rows.stored_trace`, a thinned trial's stats saying so); the other
checkout writes them as they are. Its CPU rounds time the bound and the encoding of the whole
traces, as the worker does.
(benchmarks/speed/test_report_scale.py and docs/results-schema.md, "Size".)
"""

from __future__ import annotations

import argparse
import json
import shutil
import sqlite3
import subprocess
import tempfile
from collections import Counter, defaultdict
from dataclasses import dataclass
from pathlib import Path

import numpy as np

# the tables whose rows belong to one trial (by trial_key), besides `trials` and (by trial_id)
# `trial_values` or `metric_rows`
_PER_TRIAL = (
    "trial_metrics", "trial_seeds", "trial_seed_rows", "trial_fields", "superseded_trials",
)  # fmt: skip


def _value_bytes(value: object) -> int:
    """What a value takes in an SQLite record, less its type's header byte."""
    if value is None:
        return 0
    if isinstance(value, bool | int):
        if value in (0, 1):
            return 0
        magnitude = abs(int(value))
        return next(n for n in (1, 2, 3, 4, 6, 8) if magnitude < 2 ** (8 * n - 1))
    if isinstance(value, float):
        return 8
    return len(value.encode() if isinstance(value, str) else value)


def _breakdown(conn: sqlite3.Connection) -> tuple[dict[str, int], dict[str, int]]:
    """(table or index -> bytes of its pages, column of the trial's row -> its stored bytes)."""
    pages = dict(conn.execute("SELECT name, SUM(pgsize) FROM dbstat GROUP BY name"))
    tables = {r[0] for r in conn.execute("SELECT name FROM sqlite_master WHERE type='table'")}
    physical = "trial_rows" if "trial_rows" in tables else "trials"
    cursor = conn.execute(f"SELECT * FROM {physical}")
    names = [d[0] for d in cursor.description]
    columns = dict.fromkeys(names, 0)
    for row in cursor:
        for name, value in zip(names, row, strict=True):
            columns[name] += _value_bytes(value)
    return pages, columns


def _kept_bytes(source: Path, folder: Path, planner: str | None, parts: list | None = None) -> int:
    """The compacted size of a copy of `source` holding only `planner`'s trials (none: None);
    `parts` gets its `_breakdown`."""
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
        # schema 3 and 4: `trial_metrics` is a view of `trial_values`; 5: of `metric_rows`
        for values in ("trial_values", "metric_rows", "trial_value_rows"):
            if values in tables:
                conn.execute(
                    f"DELETE FROM {values} WHERE trial_id IN "
                    "(SELECT trial_id FROM trials WHERE planner_name IS NOT ?)",
                    (planner,),
                )
        conn.execute("DELETE FROM trials WHERE planner_name IS NOT ?", (planner,))
        conn.commit()
        conn.execute("VACUUM")
        if parts is not None:
            parts.extend(_breakdown(conn))
    finally:
        conn.close()
    size = copy.stat().st_size
    copy.unlink()
    return size


@dataclass
class PlannerBytes:
    """What one planner's trials add to the file, per trial."""

    trials: int
    size: float  # the bytes each trial adds to the (compacted) file
    pages: dict[str, float]  # of each table and index
    columns: dict[str, float]  # of each column of the trial's row (stored bytes)


def measured(db: str | Path) -> dict[str, PlannerBytes]:
    """Planner name -> what its trials add to the file, per trial, in all and by part."""
    db = Path(db)
    with sqlite3.connect(f"{db.resolve().as_uri()}?mode=ro", uri=True) as conn:
        counts = dict(
            conn.execute("SELECT planner_name, COUNT(*) FROM trials GROUP BY planner_name")
        )
    folder = Path(tempfile.mkdtemp(prefix="store-bytes-"))
    try:
        empty: list = []
        empty_size = _kept_bytes(db, folder, None, empty)
        out = {}
        for name, count in sorted(counts.items()):
            kept: list = []
            size = _kept_bytes(db, folder, name, kept)
            pages = {
                table: (pages - empty[0].get(table, 0)) / count
                for table, pages in kept[0].items()
                if pages != empty[0].get(table, 0)
            }
            columns = {column: size / count for column, size in kept[1].items()}
            out[name] = PlannerBytes(count, (size - empty_size) / count, pages, columns)
        return out
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def bytes_per_trial(db: str | Path) -> dict[str, tuple[int, float]]:
    """Planner name -> (its trials, the bytes each adds to the file)."""
    return {name: (m.trials, m.size) for name, m in measured(db).items()}


def _print_breakdown(name: str, found: PlannerBytes) -> None:
    print(f"  {name}: pages per trial, by table or index")
    for table, size in sorted(found.pages.items(), key=lambda item: -item[1]):
        print(f"    {table:<28} {size:>8,.0f}")
    print(f"  {name}: stored bytes per trial, by column of its row")
    for column, size in sorted(found.columns.items(), key=lambda item: -item[1]):
        if size >= 0.5:
            print(f"    {column:<28} {size:>8,.0f}")


# Run by each checkout's own python in its own root: `argv` [source, target or "", trials or ""];
# a copy of source with its blobs written again (when target), then the CPU of writing and reading
_IN_CHECKOUT = r"""
import json, shutil, sqlite3, sys, time
from antbench.results import arrays, reader, schema

source, target, read, thin = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
if thin >= 0:
    from antbench.benchmarks.trace_rows import REPORTED_ROWS, stored_trace
    from antbench.planners.aco.engine import RESOLUTIONS
out = {"encode_s": {}, "trials": {}}
with sqlite3.connect(source) as conn:
    rows = conn.execute(
        "SELECT trial_key, planner_name, path, trace, stats_json FROM trials"
    ).fetchall()
blobs = []
for key, planner, path, trace, stats in rows:
    points = arrays.decode_path(path) if path else None
    columns = arrays.decode_trace(trace) if trace else None
    if thin >= 0 and columns is not None:  # as today's colony reports them (untimed: the run's)
        columns = {n: (v.round(RESOLUTIONS[n]) if n in RESOLUTIONS and planner.startswith("aco-")
                       else v) for n, v in columns.items()}
    started = time.process_time()
    trace = None
    if thin >= 0 and columns is not None:  # the harness's bounds, as the worker applies them
        trace, reported = stored_trace(columns, thin)
        if reported is not None:
            stats = json.dumps({**json.loads(stats), REPORTED_ROWS: reported}, sort_keys=True)
    elif columns is not None:
        trace = arrays.encode_trace(columns)
    path = arrays.encode_path(points) if points is not None else None
    spent = time.process_time() - started
    out["encode_s"][planner] = out["encode_s"].get(planner, 0.0) + spent
    out["trials"][planner] = out["trials"].get(planner, 0) + 1
    blobs.append((path, trace, stats, key))
if target:
    shutil.copyfile(source, target)
    with sqlite3.connect(target) as conn:
        conn.executemany(
            "UPDATE trials SET path = ?, trace = ?, stats_json = ? WHERE trial_key = ?", blobs
        )
        conn.execute(
            "UPDATE meta SET value = ? WHERE key = 'schema_version'", (schema.STORED_VERSION,)
        )
    with sqlite3.connect(target) as conn:
        conn.execute("VACUUM")
started = time.process_time()
results = reader.load_results(read or target)
out["load_s"] = time.process_time() - started
keys = [t.trial_key for t in results.trials]
started = time.process_time()
results.paths(keys)
results.length_curves(keys)
out["paths_curves_s"] = time.process_time() - started
print(json.dumps(out))
"""


def _in_checkout(checkout: Path, *argv: str) -> dict:
    """What `_IN_CHECKOUT` measured, run by `checkout`'s own python."""
    python = checkout / ".venv" / "bin" / "python"
    done = subprocess.run(
        [str(python), "-c", _IN_CHECKOUT, *argv],
        cwd=checkout, capture_output=True, text=True, check=False,
    )  # fmt: skip
    if done.returncode:
        raise SystemExit(f"{checkout}: the measurement failed:\n{done.stderr.strip()}")
    return json.loads(done.stdout.splitlines()[-1])


def _against(store: Path, other: Path, rounds: int, folder: Path, thin: int | None) -> None:
    """`store`'s trials as this checkout and `other` write them (this one through the harness's
    bound of `thin` rows and the colony's resolutions, when given): bytes per trial, then CPU."""
    checkouts = {"this": Path.cwd(), "other": other.resolve()}
    bounds = {"this": -1 if thin is None else thin, "other": -1}
    copies = {name: folder / f"{name}.db" for name in checkouts}
    for name, checkout in checkouts.items():
        _in_checkout(checkout, str(store.resolve()), str(copies[name]), "", str(bounds[name]))
    sizes = {name: measured(copy) for name, copy in copies.items()}
    how = "" if thin is None else f", this one bounded to trace_rows = {thin}"
    print(f"{store}: written again by this checkout ({Path.cwd()}) and by {other}{how}")
    for planner in sizes["this"]:
        mine, theirs = sizes["this"][planner], sizes["other"][planner]
        print(
            f"  {planner:<14} {mine.trials:>6} trials  {theirs.size:>8,.0f} -> {mine.size:>8,.0f} "
            "bytes per trial (other -> this)"
        )
    whole = {name: copy.stat().st_size for name, copy in copies.items()}
    print(f"  whole copy, compacted: {whole['other']:,} -> {whole['this']:,} bytes")
    # each round writes the store's own blobs again (with `thin`, its whole traces through the
    # bound: the worker's work) and reads the checkout's copy
    for round_ in range(rounds):
        for name, checkout in (("other", checkouts["other"]), ("this", checkouts["this"])):
            cpu = _in_checkout(
                checkout, str(store.resolve()), "", str(copies[name]), str(bounds[name])
            )
            encode = ", ".join(
                f"{planner} {1e3 * spent / cpu['trials'][planner]:.2f}"
                for planner, spent in sorted(cpu["encode_s"].items())
            )
            print(
                f"  round {round_ + 1} {name:<5}: writing the blobs, ms of CPU per trial: "
                f"{encode}; load_results {cpu['load_s']:.3f} s, paths and curves "
                f"{cpu['paths_curves_s']:.3f} s"
            )


def _print_columns(db: Path) -> None:
    """Per planner: its traces' mean bytes as written now, and what each column costs in them."""
    from antbench.results import arrays

    with sqlite3.connect(f"{db.resolve().as_uri()}?mode=ro", uri=True) as conn:
        rows = conn.execute(
            "SELECT planner_name, trace FROM trials WHERE trace IS NOT NULL ORDER BY planner_name"
        ).fetchall()
    by_planner: dict[str, list[dict]] = {}
    for planner, blob in rows:
        by_planner.setdefault(planner, []).append(arrays.decode_trace(blob))
    for planner, traces in by_planner.items():
        total, costs, codes = 0, Counter(), defaultdict(Counter)
        for columns in traces:
            size = len(arrays.encode_trace(columns))
            total += size
            before: list = []
            for name, values in columns.items():
                code, _, _ = arrays._encoded(
                    np.ascontiguousarray(values), before, name in arrays.TIMED
                )
                before.append(None if code == "ticks" else values)
                codes[name][code] += 1
                rest = {other: v for other, v in columns.items() if other != name}
                costs[name] += size - len(arrays.encode_trace(rest))
        print(f"  {planner}: trace {total / len(traces):,.0f} bytes on average; each column's cost")
        for name, cost in costs.most_common():
            code = codes[name].most_common(1)[0][0]
            print(f"    {name:<28} {cost / len(traces):>8,.0f}  {code}")


def _print_colonies(size: int) -> None:
    """Each installed colony's trace blob, mean bytes over three seeds on a random map."""
    from antbench.maps.grid import MotionModel
    from antbench.planners import registry
    from antbench.planners.api import Budget, Problem
    from antbench.planners.testing import random_map
    from antbench.results import arrays

    grid = random_map(MotionModel(connectivity=8, corner_cutting=False), 0.2, size)
    problem = Problem(grid, (0, 0), (size - 1, size - 1))
    for name in sorted(n for n in registry.available() if n.startswith("aco-")):
        planner = registry.make(name)
        sizes, lengths = [], []
        for seed in range(3):
            trace = planner.solve(problem, Budget(iterations=200, seconds=5.0), seed).trace
            sizes.append(len(arrays.encode_trace(trace.columns())))
            lengths.append(len(trace))
        print(
            f"  {name:<16} {size}x{size}: trace {np.mean(sizes):>7,.0f} bytes "
            f"({min(lengths)}-{max(lengths)} iterations)"
        )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("stores", nargs="*", type=Path, metavar="RESULTS.db")
    parser.add_argument(
        "--breakdown", action="store_true", help="where each trial's bytes are, by table and column"
    )
    parser.add_argument(
        "--colonies", type=int, metavar="SIZE", help="every installed colony's trace on a map"
    )
    parser.add_argument(
        "--columns", action="store_true", help="what each trace column costs in its blob"
    )
    parser.add_argument(
        "--against", type=Path, metavar="CHECKOUT",
        help="also the same trials as another checkout writes them (its own .venv), and the CPU",
    )  # fmt: skip
    parser.add_argument("--rounds", type=int, default=2, help="CPU rounds with --against")
    parser.add_argument(
        "--thin", type=int, metavar="ROWS",
        help="with --against: this checkout writes the traces through the harness's bound "
        "(trace_rows = ROWS) and the colonies' resolutions, as a run of it would store them",
    )  # fmt: skip
    args = parser.parse_args(argv)
    if args.colonies:
        _print_colonies(args.colonies)
    for store in args.stores:
        print(f"{store}: {store.stat().st_size:,} bytes")
        found = measured(store)
        for name, planner in found.items():
            print(f"  {name:<14} {planner.trials:>6} trials  {planner.size:>8,.0f} bytes per trial")
        if args.breakdown:
            for name, planner in found.items():
                _print_breakdown(name, planner)
        if args.columns:
            _print_columns(store)
        if args.against:
            folder = Path(tempfile.mkdtemp(prefix="store-bytes-"))
            try:
                _against(store, args.against, args.rounds, folder, args.thin)
            finally:
                shutil.rmtree(folder, ignore_errors=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
