"""The scale table (docs/aco.md, "Scale"): per planner label and map, from a store of the `scale`
suite (`python -m studies.scale_suite -o scale.db`), the success, the median gap of the solved
runs, the median runtime, and for the colonies what ended their walks and runs.

    python -m studies.scale_table scale.db [--labels A,B] [--families random,trap]

One row per label, one column per map in the order of its free cells; a cell reads
"solved/trials, gap%, runtime s" and, for a colony, "died D%, cut C, clock K/N" (the median
death rate, the median count of walks the step cap ended, the runs the clock ended).
"""

from __future__ import annotations

import argparse
import math
import statistics

import numpy as np

from antbench.results.reader import Results, TrialRecord, load_results


def _median(values: list[float]) -> float:
    finite = [v for v in values if math.isfinite(v)]
    return statistics.median(finite) if finite else math.nan


def cell(trials: list[TrialRecord]) -> str:
    solved = [t for t in trials if t.success]
    gap = _median([t.value("gap") for t in solved])
    runtime = _median([t.value("runtime_s") for t in trials])
    text = f"{len(solved)}/{len(trials)}"
    text += f", {100 * gap:.1f}%" if math.isfinite(gap) else ", -"
    text += f", {runtime:.2g} s"
    if any(math.isfinite(t.value("ant_steps")) for t in trials):
        died = _median([t.value("death_rate") for t in trials])
        cut = _median([t.value("walks_cut") for t in trials])
        clock = sum(t.value("stopped_by_time") == 1 for t in trials)
        text += f"; died {100 * died:.0f}%, cut {cut:.0f}, clock {clock}/{len(trials)}"
    return text


def table(
    results: Results, labels: list[str] | None = None, families: list[str] | None = None
) -> str:
    free = {k: int((~np.asarray(m.blocked, dtype=bool)).sum()) for k, m in results.maps.items()}
    problems = sorted(
        {t.problem_key for t in results.trials if not families or results.family_of(t) in families},
        key=lambda k: (free[results.problems[k].map_key], results.problems[k].name),
    )
    head = [
        f"{results.maps[results.problems[k].map_key].name} ({free[results.problems[k].map_key]:,})"
        for k in problems
    ]
    rows = ["| label | " + " | ".join(head) + " |", "|" + " --- |" * (len(head) + 1)]
    for label in labels or results.labels:
        by_problem: dict[str, list[TrialRecord]] = {}
        for t in results.trials:
            if t.planner_label == label:
                by_problem.setdefault(t.problem_key, []).append(t)
        cells = [cell(by_problem[k]) if k in by_problem else "" for k in problems]
        rows.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("store")
    parser.add_argument("--labels", help="comma-separated labels (default: all)")
    parser.add_argument("--families", help="comma-separated map families (default: all)")
    args = parser.parse_args(argv)
    labels = args.labels.split(",") if args.labels else None
    families = args.families.split(",") if args.families else None
    print(table(load_results(args.store), labels, families))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
