"""The largest colony trials of a store as this checkout would store them, not only the mean.

    python -m studies.trial_sizes RESULTS.db   # from the checkout's root; the store is only read

Per colony label (`aco-*`): each trial's trace decoded, its `stagnation` and `mean_ant_cost` at the
colony's declared resolutions (`antbench.planners.aco.engine.RESOLUTIONS`), bounded as the harness
stores it (`antbench.benchmarks.trace_rows.stored_trace`, 200 rows and TRACE_BYTES) and encoded,
with its path blob encoded again and its stats blob as stored; the largest trace blob and path,
and the median, p99 and largest sum of the three. A trial's metric rows, key and index entries
add about 0.4 KB beside them (`python -m studies.store_bytes --breakdown`). `studies.store_bytes`
gives the mean a trial adds to the file; this gives the worst trial (issue 23: a colony trial at
most 4 KB). docs/results-schema.md, "Size".
"""

from __future__ import annotations

import argparse
import sqlite3
from collections import defaultdict
from pathlib import Path

import numpy as np

from antbench.benchmarks.trace_rows import DEFAULT_TRACE_ROWS, stored_trace
from antbench.planners.aco.engine import RESOLUTIONS
from antbench.results import arrays

QUERY = (
    "SELECT c.planner_label, t.trace, t.path, t.stats FROM trial_rows t "
    "JOIN trial_configs c ON t.config_id = c.config_id WHERE c.planner_name LIKE 'aco-%'"
)


def sizes(store: Path, rows: int = DEFAULT_TRACE_ROWS) -> dict[str, np.ndarray]:
    """label -> (trials, 3) bytes of each trial's trace, path and stats blobs."""
    out: dict[str, list[tuple[int, int, int]]] = defaultdict(list)
    with sqlite3.connect(f"file:{store}?mode=ro", uri=True) as conn:
        for label, trace, path, stats in conn.execute(QUERY):
            blob = b""
            if trace is not None:
                columns = arrays.decode_trace(trace)
                columns = {
                    name: np.round(values, RESOLUTIONS[name]) if name in RESOLUTIONS else values
                    for name, values in columns.items()
                }
                blob, _reported = stored_trace(columns, rows)
            path_blob = arrays.encode_path(arrays.decode_path(path)) if path else b""
            out[label].append((len(blob), len(path_blob), len(stats or b"")))
    return {label: np.array(values) for label, values in out.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("store", type=Path, metavar="RESULTS.db")
    args = parser.parse_args()
    for label, table in sorted(sizes(args.store).items()):
        total = table.sum(axis=1)
        print(
            f"{label:28s} {len(table):6d} trials  trace max {table[:, 0].max():5d} B  "
            f"path max {table[:, 1].max():4d} B  trace+path+stats median {np.median(total):5.0f}"
            f" p99 {np.percentile(total, 99):5.0f} max {total.max():5d} B"
        )


if __name__ == "__main__":
    main()
