"""The MovingAI-scale run's figures (docs/running.md, "The MovingAI-scale suite"): per planner
label and map family, the trials stored, successes, the median gap to the exact optimum of the
solved ones, the median wall time of `solve` and its median CPU time (their ratio is the share of
a core the trial got), and how many ran past their time budget by more than half of it.

    python -m studies.movingai_scale movingai-scale.db

Reads the store's `trials_wide` view (docs/results-schema.md) with the standard library only.
"""

from __future__ import annotations

import argparse
import sqlite3
import statistics
import sys
from collections import defaultdict
from pathlib import Path

QUERY = """
SELECT t.planner_label, m.family, t.status, t.success, t.gap, t.runtime_s, t.cpu_s,
       t.budget_seconds
FROM trials_wide AS t JOIN maps AS m USING (map_key)
"""
OVERRUN = 1.5  # "past the budget": wall time above 1.5 x the trial's time budget


def _median(values: list[float]) -> str:
    return f"{statistics.median(values):.3g}" if values else "-"


def rows(db: Path) -> list[list[str]]:
    """One table row per (label, family), then one per label over every family."""
    with sqlite3.connect(f"file:{db}?mode=ro", uri=True) as connection:
        found = connection.execute(QUERY).fetchall()
    groups: dict[tuple[str, str], list[tuple]] = defaultdict(list)
    for row in found:
        groups[(row[0], row[1])].append(row)
        groups[(row[0], "all")].append(row)
    table = []
    for (label, family), trials in sorted(groups.items()):
        solved = [t for t in trials if t[3]]
        gaps = [t[4] for t in solved if t[4] is not None]
        over = sum(1 for t in trials if t[7] and t[5] is not None and t[5] > OVERRUN * t[7])
        crashed = sum(1 for t in trials if t[2] == "crashed")
        table.append(
            [
                label,
                family,
                str(len(trials)),
                f"{len(solved)} ({100 * len(solved) / len(trials):.1f}%)",
                f"{100 * statistics.median(gaps):.2f}%" if gaps else "-",
                _median([t[5] for t in trials if t[5] is not None]),
                _median([t[6] for t in trials if t[6] is not None]),
                str(over),
                str(crashed),
            ]
        )
    return table


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("db", type=Path, help="the run's results store")
    args = parser.parse_args(argv)
    if not args.db.is_file():
        sys.stderr.write(f"studies.movingai_scale: {args.db}: no such file\n")
        return 2
    head = [
        "label",
        "family",
        "trials",
        "solved",
        "median gap",
        "median wall s",
        "median CPU s",
        f"over {OVERRUN}x budget",
        "crashed",
    ]
    print("| " + " | ".join(head) + " |")
    print("|" + " --- |" * len(head))
    for row in rows(args.db):
        print("| " + " | ".join(row) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
